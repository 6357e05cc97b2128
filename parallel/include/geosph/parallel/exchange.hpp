#pragma once
// Moving particles between ranks (docs/parallel.md): migration (particles change owner, with
// every field) and ghosts (copies of the particles near another rank's box, refreshed by field).
// Host particle sets; every rank's set has the same fields in the same order (checked).
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "geosph/core/particles/halo.hpp"
#include "geosph/core/particles/particle_set.hpp"
#include "geosph/parallel/communicator.hpp"
#include "geosph/parallel/decomposition.hpp"

namespace geosph::par {

/// The particles of every rank whose `destination` is this rank, with every field bit for bit:
/// those of rank 0 first, then rank 1, ..., each in its sender's order. Collective. Throws
/// std::invalid_argument for a destination outside [0, size) or a wrong length, std::logic_error
/// when the ranks' sets differ in their fields.
template <int D>
ParticleSet<D> migrate(const Communicator& comm, const ParticleSet<D>& host, const std::vector<int>& destination);

/// migrate() to the owners of the particles' positions (field x) under `dec`.
template <int D>
ParticleSet<D> migrate_to_owners(const Communicator& comm, const ParticleSet<D>& host, const Decomposition<D>& dec);

/// Which owned particles go where as ghosts: every owned particle within `radius` of another
/// rank's box is a ghost there. If each rank owns only particles inside its box, a rank's ghosts
/// hold every particle of another rank within `radius` of one of its own.
struct HaloPlan {
  std::vector<std::vector<Index>> send;  // per rank: the owned particles it receives as ghosts
  std::vector<Index> receive;            // per rank: how many ghosts come from it
  Index owned = 0, ghosts = 0;
  Real radius = 0;
};

template <int D>
HaloPlan plan_halo(const Communicator& comm, const Decomposition<D>& dec, const ParticleSet<D>& owned, Real radius);

/// The owned particles followed by the ghosts (by source rank, each in its sender's order), with
/// every field. Collective.
template <int D>
ParticleSet<D> with_ghosts(const Communicator& comm, const ParticleSet<D>& owned, const HaloPlan& plan);

/// Copies the owners' current values of `fields` into the ghosts of `local` (a with_ghosts set:
/// owned particles first, plan.owned of them). Collective.
template <int D>
void refresh_ghosts(const Communicator& comm, ParticleSet<D>& local, const HaloPlan& plan, const std::vector<std::string>& fields);

/// The HaloExchange a driver's passes use on ranks: `plan`'s ghosts refreshed over `comm`. Holds
/// copies of both; the driver's set must be the with_ghosts set of the same plan.
class GhostLayer final : public HaloExchange {
 public:
  GhostLayer(const Communicator& comm, HaloPlan plan);
  Index owned() const override { return plan_.owned; }
  Index local() const override { return plan_.owned + plan_.ghosts; }
  Real reach() const override { return plan_.radius; }
  using HaloExchange::refresh;
  /// refresh_many of one array.
  void refresh(void* data, std::size_t element_bytes, exec::MemorySpace space) override;
  /// Every array in one exchange: a rank's message holds its ghosts' values of each array in
  /// turn. Arrays in device memory go through the host: the send entries of each gathered on the
  /// device into one buffer (exec::gather_bytes), copied down at once, exchanged, and the received
  /// ghosts copied up at once and into each array's ghost block (one block after the owned
  /// particles) on the device: two copies between host and device a pass, sized by the halo.
  void refresh_many(const std::vector<Field>& fields, exec::MemorySpace space) override;
  double sum(double v) override { return comm_.sum(v); }
  double max(double v) override { return comm_.max(v); }
  std::int64_t sum_before(std::int64_t v) override;
  const HaloPlan& plan() const { return plan_; }

 private:
  /// The per-rank send buffers exchanged, what came back checked against the plan's ghost counts.
  std::vector<std::vector<char>> exchange(const std::vector<std::vector<char>>& send, std::size_t element_bytes);

  Communicator comm_;
  HaloPlan plan_;
  // Where each rank's send entries and ghosts start in the plan's concatenated lists (ranks + 1).
  std::vector<std::size_t> first_send_, first_ghost_;
  // For device arrays: the plan's send entries concatenated in rank order, in device memory, and
  // the device buffer they are gathered into (made at the first device refresh; sized by the
  // largest element refreshed so far).
  exec::Array<Index> send_device_;
  exec::Array<char> stage_device_;
  // Host buffers reused by every refresh: the per-rank sends, and a device array's packed sends
  // (then its received ghosts).
  std::vector<std::vector<char>> send_;
  std::vector<char> packed_;
};

/// Global numbers of the particles of a with_ghosts set (the rows of a distributed matrix): owned
/// particle i of rank r is first + i, first = the owned particles of ranks 0 .. r-1; a ghost has
/// its owner's number. Collective.
struct GlobalNumbering {
  std::int64_t first = 0, total = 0;
  std::vector<std::int64_t> of_local;  // owned + ghosts
};
GlobalNumbering number_globally(const Communicator& comm, GhostLayer& layer);

/// One rank's part of a decomposed scene: the bisection of the positions of `share` (this rank's
/// particles, any split), the halo reaching `reach` beyond each box, and the owned particles
/// followed by the ghosts. The halo is held by pointer: a stepper given it (set_halo) keeps its
/// address. Collective.
template <int D>
struct RankPart {
  Decomposition<D> decomposition;
  std::unique_ptr<GhostLayer> halo;
  ParticleSet<D> local;
};
template <int D>
RankPart<D> split_over_ranks(const Communicator& comm, const ParticleSet<D>& share, Real reach);

/// Every size()-th particle of `all`, from the rank()-th on: each rank's share of a set that
/// every rank holds whole (tests, benchmarks; a reader in chunks gives any other split).
template <int D>
ParticleSet<D> strided_share(const Communicator& comm, const ParticleSet<D>& all);

}  // namespace geosph::par
