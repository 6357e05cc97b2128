#pragma once
// The run's watchdog (issue 26): the first non-finite value among a particle set's real fields
// (positions, velocities, stresses, B_e, plastic strain, damage, pore pressure, water velocity,
// ...), found where the set lives. One sum per field on its space (a NaN or an infinity makes the
// sum non-finite); only a field whose sum is not finite is copied to the host to name the
// particle and component, so a healthy GPU run moves no particle data for it.
#include <string>

#include "geosph/core/particles/particle_set.hpp"

namespace geosph {

struct NonFiniteValue {
  std::string field;   // empty: every value is finite
  Index particle = -1;
  int component = 0;
  explicit operator bool() const { return particle >= 0; }
};

/// The lowest particle index with a non-finite component in the first real field (in insertion
/// order) that has one; none when every real value is finite.
template <int D>
NonFiniteValue first_non_finite(const ParticleSet<D>& ps);

}  // namespace geosph
