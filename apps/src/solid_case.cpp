#include "solid_case.hpp"

#include <cmath>

#include <fmt/format.h>

#include "geosph/solid/constitutive/constitutive.hpp"
#include "with_backend.hpp"

namespace geosph::app {

namespace {
constexpr double deg = 3.14159265358979323846 / 180.0;

template <int D, class Model>
std::unique_ptr<solid::SolidStepper<D>> with_space(exec::Backend b, const ParticleSet<D>& host, const Model& m,
                                                    const solid::SolidParams& p) {
  return with_backend(b, [&](auto space) { return solid::make_tl_solid<D, decltype(space), Model>(host, m, p); });
}
}  // namespace

template <int D>
SolidCase<D> make_solid_case(const CaseSpec& spec, ParticleSet<D>& host, exec::Backend backend) {
  // Tools and initial velocities.
  auto kin = host.template add<Index>(solid::field::kinematic);
  auto v = host.template get<Vec<D>>(geosph::field::velocity);
  auto body = host.template get<Index>(geosph::field::body);
  SolidCase<D> c;
  const auto& bodies = [&]() -> const auto& {
    if constexpr (D == 2) return spec.bodies2; else return spec.bodies3;
  }();
  for (std::size_t b = 0; b < bodies.size(); ++b)
    if (spec.body_extra[b].tool) c.tools.emplace_back(bodies[b].name, bodies[b].id);
  for (Index i = 0; i < host.size(); ++i) {
    const auto& e = spec.body_extra[std::size_t(body[i])];
    kin[i] = e.tool ? 1 : 0;
    for (int k = 0; k < D; ++k) v[i][k] = Real(e.velocity[std::size_t(k)]);
  }

  const auto& mat = spec.solid.material;
  solid::SolidParams p;
  p.spacing = Real(spec.demo.spacing);
  p.radius_factor = Real(spec.demo.radius_factor);
  p.skin_factor = Real(spec.demo.skin_factor);
  p.hourglass = Real(spec.solid.hourglass);
  p.eps_limit = Real(mat.eps_limit);
  for (int k = 0; k < D; ++k) p.gravity[k] = Real(spec.solid.gravity[std::size_t(k)]);
  const auto el = solid::Elastic::from_E_nu(Real(mat.E), Real(mat.nu));
  if (mat.model == "elastic")
    c.stepper = with_space<D>(backend, host, solid::ElasticOnly{el}, p);
  else if (mat.model == "rankine")
    c.stepper = with_space<D>(backend, host, solid::Rankine::make(el, Real(mat.tensile_strength), Real(mat.softening), Real(mat.residual)), p);
  else if (mat.model == "mohr_coulomb")
    c.stepper = with_space<D>(backend, host,
                              solid::MohrCoulomb::make(el, Real(mat.cohesion), Real(mat.friction_deg * deg),
                                                       Real(mat.dilatancy_deg * deg), Real(mat.softening), Real(mat.residual)), p);
  else
    c.stepper = with_space<D>(backend, host,
                              solid::DruckerPrager::from_mohr_coulomb(el, Real(mat.cohesion), Real(mat.friction_deg * deg),
                                                                      Real(mat.dilatancy_deg * deg), Real(mat.softening), Real(mat.residual)), p);
  c.stable_dt = c.stepper->stable_dt(Real(spec.solid.cfl));
  return c;
}

template SolidCase<2> make_solid_case(const CaseSpec&, ParticleSet<2>&, exec::Backend);
template SolidCase<3> make_solid_case(const CaseSpec&, ParticleSet<3>&, exec::Backend);

}  // namespace geosph::app
