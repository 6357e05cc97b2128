#pragma once
// A layer of ghost particles that something outside the physics keeps current (docs/parallel.md).
//
// On ranks, a driver's particle set holds this rank's particles first (owned()) and after them
// copies of other ranks' particles near its box (ghosts), so that every owned particle's
// neighbourhood is complete. The physics passes run over the whole set as on one rank; after a
// pass that wrote what a later pass reads from neighbours, the driver asks the halo to copy the
// owners' values into the ghosts, and it sums or maxes its reductions over the ranks. The
// parallel module implements it (par::GhostLayer) over MPI; the physics never sees MPI.
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <vector>

#include "geosph/core/collective_error.hpp"
#include "geosph/core/particles/particle_set.hpp"
#include "geosph/core/types.hpp"

namespace geosph {

class HaloExchange {
 public:
  virtual ~HaloExchange() = default;
  /// Owned particles (the first ones of the set); the rest are ghosts.
  virtual Index owned() const = 0;
  /// Owned + ghosts: the size the particle set must have.
  virtual Index local() const = 0;
  /// How far beyond this rank's box (in the positions the ghosts were chosen by) every particle
  /// is present as a ghost.
  virtual Real reach() const = 0;
  /// Copies the owners' values into the ghost entries of a per-particle array in `space`
  /// (a stepper's device arrays on a GPU rank): local() elements of element_bytes each, the
  /// ghosts after the owned ones. Collective.
  virtual void refresh(void* data, std::size_t element_bytes, exec::MemorySpace space) = 0;
  /// The same for an array in host memory.
  void refresh(void* data, std::size_t element_bytes) { refresh(data, element_bytes, exec::MemorySpace::host); }
  /// One array of a refresh_many: local() elements of element_bytes each.
  struct Field {
    void* data;
    std::size_t element_bytes;
  };
  /// Refreshes several arrays of one space at once: an implementation may send them as one
  /// exchange (GhostLayer: one message a rank, on a GPU rank one download and one upload for all
  /// of them). Here: one refresh each. Collective.
  virtual void refresh_many(const std::vector<Field>& fields, exec::MemorySpace space) {
    for (const auto& f : fields) refresh(f.data, f.element_bytes, space);
  }
  /// Reductions over the ranks. Collective.
  virtual double sum(double v) = 0;
  virtual double max(double v) = 0;
  /// The sum of v over the ranks before this one (0 on rank 0): where this rank's block of a
  /// global numbering starts (the PPE's rows, fluid/). Collective.
  virtual std::int64_t sum_before(std::int64_t v) = 0;
};

/// Copies the owners' values of the named fields of `ps` (those the set has), and of the driver's
/// own arrays `also` (in the set's space, one element a local particle), into its ghosts; does
/// nothing without a halo (one rank). The drivers' refresh after a pass (solid, pore water), as one
/// refresh_many.
template <int D>
void refresh_fields(HaloExchange* halo, ParticleSet<D>& ps, std::initializer_list<const char*> names,
                    const std::vector<HaloExchange::Field>& also = {}) {
  if (!halo) return;
  std::vector<HaloExchange::Field> fields;
  for (const char* name : names) {
    if (!ps.has(name)) continue;
    auto& f = ps.raw(name);
    if (f.info.type == FieldType::real)
      fields.push_back({f.reals.data(), sizeof(Real) * std::size_t(f.info.components)});
    else
      fields.push_back({f.indices.data(), sizeof(Index) * std::size_t(f.info.components)});
  }
  fields.insert(fields.end(), also.begin(), also.end());
  halo->refresh_many(fields, ps.space());  // (collective: every rank calls it, with or without fields)
}

}  // namespace geosph
