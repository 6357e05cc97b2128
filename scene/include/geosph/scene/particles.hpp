#pragma once
// The particles of a case: its bodies on the lattice of spacing particles.spacing, checked for
// placement. What every run starts from (a resumed run starts from its checkpoint instead).
#include <string>
#include <vector>

#include "geosph/core/particles/generate.hpp"
#include "geosph/core/particles/particle_set.hpp"
#include "geosph/scene/case_spec.hpp"

namespace geosph::scene {

/// The case's bodies of dimension D: spec.in<D>().bodies.
template <int D>
const std::vector<BodySpec<D>>& bodies_of(const CaseSpec& spec) {
  return spec.in<D>().bodies;
}

/// The bodies' names, in order (body id k is names[k]).
template <int D>
std::vector<std::string> body_names(const CaseSpec& spec) {
  std::vector<std::string> names;
  for (const auto& b : spec.in<D>().bodies) names.push_back(b.name);
  return names;
}

/// Every body generated on the lattice (x, X, v, m, V0, body), then check_body_placement:
/// bodies that overlap, or one far from the others unless case.allow_distant_bodies.
/// std::invalid_argument naming the bodies; D must be spec.dimension (std::invalid_argument).
template <int D>
ParticleSet<D> generate_particles(const CaseSpec& spec);

}  // namespace geosph::scene
