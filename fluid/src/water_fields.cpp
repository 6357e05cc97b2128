// add_water_fields: the water fields on a host particle set before the solid is made.
#include <stdexcept>

#include "geosph/fluid/water.hpp"

namespace geosph::fluid {

template <int D>
void add_water_fields(ParticleSet<D>& ps, Real porosity) {
  if (!(porosity > 0 && porosity < 1)) throw std::invalid_argument("water: porosity must lie in (0, 1)");
  if (ps.space() != exec::MemorySpace::host) throw std::invalid_argument("water: add_water_fields needs a host set");
  if (!ps.has(field::wet)) {
    auto wet = ps.template add<Index>(field::wet);
    for (Index i = 0; i < ps.size(); ++i) wet[i] = 1;
  }
  auto n0 = ps.has(field::porosity0) ? ps.template get<Real>(field::porosity0) : ps.template add<Real>(field::porosity0);
  auto n = ps.has(field::porosity) ? ps.template get<Real>(field::porosity) : ps.template add<Real>(field::porosity);
  for (Index i = 0; i < ps.size(); ++i) n0[i] = n[i] = porosity;
  if (!ps.has(field::water_velocity)) ps.template add<Vec<D>>(field::water_velocity);
  if (!ps.has(field::pressure)) ps.template add<Real>(field::pressure);
  if (!ps.has(field::water_fixed)) ps.template add<Index>(field::water_fixed);
  if (!ps.has(field::sealed)) ps.template add<Index>(field::sealed);
}

template void add_water_fields<2>(ParticleSet<2>&, Real);
template void add_water_fields<3>(ParticleSet<3>&, Real);

}  // namespace geosph::fluid
