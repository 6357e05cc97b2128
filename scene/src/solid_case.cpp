#include "geosph/scene/solid_case.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "geosph/solid/constitutive/constitutive.hpp"
#include "geosph/solid/tl/detail/passes.hpp"
#include "geosph/core/exec/with_backend.hpp"

namespace geosph::scene {

namespace {
constexpr double deg = 3.14159265358979323846 / 180.0;

template <int D, class Model>
std::unique_ptr<solid::SolidStepper<D>> with_space(exec::Backend b, const ParticleSet<D>& host,
                                                    const std::vector<solid::Material<Model>>& m,
                                                    const solid::SolidParams& p) {
  return with_backend(b, [&](auto space) { return solid::make_tl_solid<D, decltype(space), Model>(host, m, p); });
}

/// The case's materials as one model family, in case-file order.
template <class Model, class Make>
std::vector<solid::Material<Model>> materials(const SolidSpec& s, Make make) {
  std::vector<solid::Material<Model>> out;
  for (const auto& m : s.materials)
    out.push_back({make(m, solid::Elastic::from_E_nu(Real(m.E), Real(m.nu))), Real(m.eps_limit), Real(m.ambient_pressure)});
  return out;
}

/// Elastic state of a body at rest under a Cauchy stress sigma (principal along the axes, tension
/// positive, zz out of plane in 2D): with F = I, tau = sigma, so eps_e = C^-1 sigma and
/// B_e = exp(2 eps_e). The stress must lie inside the yield surface (it is not checked here: the
/// first stress pass returns it if it does not).
template <int D>
void set_initial_stress(ParticleSet<D>& host, Index i, const std::vector<double>& sigma, const solid::Elastic& el) {
  const Vec3 t{Real(sigma[0]), Real(sigma[1]), Real(sigma[2])};
  const Vec3 e = solid::hencky_principal_strain<Real>(t, el);
  auto Be = host.template get<Mat<D>>(solid::field::elastic_left_cauchy_green);
  auto tau = host.template get<Mat<D>>(solid::field::kirchhoff_stress);
  Be[i] = Mat<D>::Zero();
  tau[i] = Mat<D>::Zero();
  for (int k = 0; k < D; ++k) {
    Be[i](k, k) = std::exp(2 * e[k]);
    tau[i](k, k) = t[k];
  }
  if constexpr (D == 2) {
    host.template get<Real>(solid::field::elastic_left_cauchy_green_zz)[i] = std::exp(2 * e[2]);
    host.template get<Real>(solid::field::kirchhoff_stress_zz)[i] = t[2];
  }
}
/// The lithostatic stress of a dry body at x (geostatic_stress): sigma_v = -rho |g| (surface - z)
/// on the last axis (z the last coordinate, zero above the surface), K0 sigma_v on the other axes
/// and, in 2D, out of plane. Gravity must point along the last axis.
template <int D>
std::vector<double> geostatic_stress(const CaseSpec& spec, const BodySpec<D>& b, double surface, double k0, const Vec<D>& x) {
  double g = 0, g_other = 0;
  for (int k = 0; k < D; ++k) (k == D - 1 ? g : g_other) += spec.solid.gravity[std::size_t(k)] * spec.solid.gravity[std::size_t(k)];
  if (!(g > 0) || g_other > 0)
    throw std::invalid_argument("bodies '" + b.name + "': geostatic_stress needs solid.gravity along the last axis (" +
                                (D == 2 ? "y" : "z") + ")");
  const double depth = std::max(0.0, surface - double(x[D - 1]));
  const double sv = -double(b.density) * std::sqrt(g) * depth, sh = k0 * sv;
  return D == 2 ? std::vector<double>{sh, sv, sh} : std::vector<double>{sh, sh, sv};
}

/// [[initial_velocity]] on a host set, in order (later tables win).
template <int D>
void set_initial_velocities(const CaseSpec& spec, ParticleSet<D>& host) {
  const auto& tables = spec.in<D>().initial_velocity;
  auto v = host.template get<Vec<D>>(geosph::field::velocity);
  const auto x = host.template get<Vec<D>>(geosph::field::position);
  const auto body = host.template get<Index>(geosph::field::body);
  for (const auto& t : tables)
    for (Index i = 0; i < host.size(); ++i) {
      if (body[i] != t.body || (t.has_region && !shapes::contains(t.region, x[i]))) continue;
      if (!t.velocity.empty()) {
        for (int k = 0; k < D; ++k) v[i][k] = Real(t.velocity[std::size_t(k)]);
        continue;
      }
      const auto u = t.profile.at(double(x[i][t.profile.axis]));
      for (int k = 0; k < D; ++k) v[i][k] = Real(u[std::size_t(k)]);
    }
}

/// A particle set from a checkpoint, checked against the case before anything indexes by it:
/// body ids, particle kinds (the body's), support bits, load and region-probe memberships. A
/// corrupted or foreign checkpoint is bad input naming the field and particle, never a run that
/// treats a particle as a body the case does not have.
template <int D>
void checkpoint_particles_fit(const CaseSpec& spec, const ParticleSet<D>& host) {
  const auto& bodies = spec.in<D>().bodies;
  const auto& loads = spec.in<D>().loads;
  const auto& regions = spec.in<D>().region_probes;
  auto bad = [](const char* field, Index i, long value, const std::string& why) {
    throw std::invalid_argument("the checkpoint's field '" + std::string(field) + "' holds " + std::to_string(value) + " at particle " +
                                std::to_string(i) + ": " + why);
  };
  const auto body = host.template get<Index>(geosph::field::body);
  const auto kin = host.template get<Index>(solid::field::kinematic);
  const Index nb = Index(bodies.size());
  for (Index i = 0; i < host.size(); ++i) {
    if (body[i] < 0 || body[i] >= nb) bad(geosph::field::body, i, body[i], "the case has " + std::to_string(nb) + " bodies");
    const auto& e = spec.body_extra[std::size_t(body[i])];
    const Index want = e.tool ? solid::ParticleKind::tool : e.membrane ? solid::ParticleKind::membrane : solid::ParticleKind::deformable;
    if (kin[i] != want)
      bad(solid::field::kinematic, i, kin[i], "body '" + bodies[std::size_t(body[i])].name + "' is of kind " + std::to_string(want));
  }
  if (host.has(solid::field::fixed)) {
    const auto fixed = host.template get<Index>(solid::field::fixed);
    for (Index i = 0; i < host.size(); ++i)
      if (fixed[i] < 0 || fixed[i] >= (Index(1) << D)) bad(solid::field::fixed, i, fixed[i], "support bits are 0.." + std::to_string((1 << D) - 1));
  }
  if (host.has(solid::field::surface_load)) {
    const auto l = host.template get<Index>(solid::field::surface_load);
    for (Index i = 0; i < host.size(); ++i)
      if (l[i] < -1 || l[i] >= Index(loads.size()))
        bad(solid::field::surface_load, i, l[i], "the case has " + std::to_string(loads.size()) + " [[loads]]");
  }
  if (!regions.empty() && !host.has(solid::field::probe_regions))
    throw std::invalid_argument("the checkpoint has no probe_regions field, the case has [[region_probes]]");
  if (host.has(solid::field::probe_regions)) {
    const auto r = host.template get<Index>(solid::field::probe_regions);
    for (Index i = 0; i < host.size(); ++i)
      if (r[i] < 0 || r[i] >= (Index(1) << regions.size()))
        bad(solid::field::probe_regions, i, r[i], "the case has " + std::to_string(regions.size()) + " [[region_probes]]");
  }
}

/// The case's programs of time: each [[loads]] table's pressure, each tool's velocity (constant,
/// or its velocity_table) and force control.
template <int D>
void set_load_program(const CaseSpec& spec, SolidCase<D>& c) {
  const auto& bodies = spec.in<D>().bodies;
  const auto& loads = spec.in<D>().loads;
  for (int k = 0; k < D; ++k) c.loads.gravity[k] = Real(spec.solid.gravity[std::size_t(k)]);
  for (const auto& l : loads) {
    c.loads.pressures.push_back(TimeTable::from(l.times, l.pressures, l.linear));
    c.load_names.push_back(l.name);
  }
  auto component = [](const VectorTableSpec& t, int k, int dim) {
    std::vector<double> v;
    for (std::size_t i = 0; i < t.times.size(); ++i) v.push_back(t.values[i * std::size_t(dim) + std::size_t(k)]);
    return TimeTable::from(t.times, v, t.linear);
  };
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const auto& e = spec.body_extra[b];
    if (!e.tool) continue;
    solid::ToolProgram<D> tp;
    tp.body = bodies[b].id;
    tp.force_driven = e.force_free;
    for (int k = 0; k < D; ++k) {
      tp.velocity[k] = e.velocity_table.given() ? component(e.velocity_table, k, D) : TimeTable::constant(Real(e.velocity[std::size_t(k)]));
      tp.force[k] = e.force_table.given() ? component(e.force_table, k, D) : TimeTable::constant(0);
    }
    c.loads.tools.push_back(tp);
  }
}
}  // namespace

template <int D>
void check_checkpoint_particles(const CaseSpec& spec, const ParticleSet<D>& host) {
  checkpoint_particles_fit<D>(spec, host);
}
template void check_checkpoint_particles(const CaseSpec&, const ParticleSet<2>&);
template void check_checkpoint_particles(const CaseSpec&, const ParticleSet<3>&);

template <int D>
std::unique_ptr<solid::SolidStepper<D>> make_solid_stepper(const CaseSpec& spec, const ParticleSet<D>& host, exec::Backend backend) {
  std::unique_ptr<solid::SolidStepper<D>> out;
  solid::SolidParams p;
  p.spacing = Real(spec.demo.spacing);
  p.radius_factor = Real(spec.demo.radius_factor);
  p.skin_factor = Real(spec.demo.skin_factor);
  p.hourglass = Real(spec.solid.hourglass);
  p.contact_yield = spec.solid.contact_yield;
  p.detachment_keeps_stress = spec.solid.detachment_keeps_stress;
  p.detach_fragments = spec.solid.detach_fragments;
  p.damage_before_forces = spec.solid.damage_before_forces;
  p.pairs_once = spec.solid.pairs_once;
  p.pair_weights = spec.solid.pair_weights;
  p.contact_friction = Real(spec.solid.contact_friction);
  p.contact_friction_pairs = spec.solid.friction_pairs;
  p.viscosity_alpha = Real(spec.solid.viscosity_alpha);
  p.viscosity_beta = Real(spec.solid.viscosity_beta);
  for (int k = 0; k < D; ++k) p.gravity[k] = Real(spec.solid.gravity[std::size_t(k)]);
  const auto& s = spec.solid;
  const std::string& family = s.model();
  if (family == "elastic") {
    out = with_space<D>(backend, host, materials<solid::ElasticOnly>(s, [](const MaterialSpec&, solid::Elastic el) {
      return solid::ElasticOnly{el};
    }), p);
  } else if (family == "rankine") {
    out = with_space<D>(backend, host, materials<solid::Rankine>(s, [](const MaterialSpec& m, solid::Elastic el) {
      return solid::Rankine::make(el, Real(m.tensile_strength), Real(m.softening), Real(m.residual));
    }), p);
  } else if (family == "mohr_coulomb") {
    out = with_space<D>(backend, host, materials<solid::MohrCoulomb>(s, [](const MaterialSpec& m, solid::Elastic el) {
      return solid::MohrCoulomb::make(el, Real(m.cohesion), Real(m.friction_deg * deg), Real(m.dilatancy_deg * deg),
                                      Real(m.softening), Real(m.residual));
    }), p);
  } else {
    out = with_space<D>(backend, host, materials<solid::DruckerPrager>(s, [](const MaterialSpec& m, solid::Elastic el) {
      return solid::DruckerPrager::from_mohr_coulomb(el, Real(m.cohesion), Real(m.friction_deg * deg),
                                                     Real(m.dilatancy_deg * deg), Real(m.softening), Real(m.residual));
    }), p);
  }
  return out;
}

template <int D>
SolidCase<D> make_solid_case(const CaseSpec& spec, ParticleSet<D>& host, exec::Backend backend, bool whole_set) {
  using solid::ParticleKind;
  // A particle set from a checkpoint (--resume) already holds kinds, materials, supports,
  // velocities, stresses and the membranes' collision stress: it is used as it is.
  const bool restart = host.has(solid::field::kinematic);
  SolidCase<D> c;
  if (restart) {
    const auto& bodies = spec.in<D>().bodies;
    for (std::size_t b = 0; b < bodies.size(); ++b)
      if (spec.body_extra[b].tool) c.tools.emplace_back(bodies[b].name, bodies[b].id);
    set_load_program<D>(spec, c);
    if (!c.loads.pressures.empty() && !host.has(solid::field::surface_load))
      throw std::invalid_argument("the checkpoint has no surface_load field, the case has [[loads]]");
    checkpoint_particles_fit<D>(spec, host);
    c.stepper = make_solid_stepper<D>(spec, host, backend);
    c.stable_dt = c.stepper->stable_dt(Real(spec.solid.cfl));
    return c;
  }
  auto kin = host.template add<Index>(solid::field::kinematic);
  auto mat = host.template add<Index>(solid::field::material);
  auto fixed = host.template add<Index>(solid::field::fixed);
  auto v = host.template get<Vec<D>>(geosph::field::velocity);
  auto body = host.template get<Index>(geosph::field::body);
  const auto x = host.template get<Vec<D>>(geosph::field::position);
  const auto& bodies = spec.in<D>().bodies;
  const auto& constraints = spec.in<D>().constraints;
  const auto& material_regions = spec.in<D>().material_regions;
  bool any_initial_stress = false, any_membrane = false;
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    if (spec.body_extra[b].tool) c.tools.emplace_back(bodies[b].name, bodies[b].id);
    any_initial_stress = any_initial_stress || !spec.body_extra[b].initial_stress.empty() || spec.body_extra[b].geostatic;
    any_membrane = any_membrane || spec.body_extra[b].membrane;
  }
  const auto& region_stress = spec.in<D>().initial_stress;
  any_initial_stress = any_initial_stress || !region_stress.empty();
  if (any_initial_stress) {
    // The solid keeps fields that are present: set B_e and tau before it is made.
    auto Be = host.template add<Mat<D>>(solid::field::elastic_left_cauchy_green);
    host.template add<Mat<D>>(solid::field::kirchhoff_stress);
    for (Index i = 0; i < host.size(); ++i) Be[i] = Mat<D>::Identity();
    if constexpr (D == 2) {
      auto bzz = host.template add<Real>(solid::field::elastic_left_cauchy_green_zz);
      host.template add<Real>(solid::field::kirchhoff_stress_zz);
      for (Index i = 0; i < host.size(); ++i) bzz[i] = 1;
    }
  }
  if (any_membrane) host.template add<Mat<D>>(solid::field::collision_stress);
  const auto& loads = spec.in<D>().loads;
  std::vector<Index> loaded(loads.size(), 0);
  if (!loads.empty()) {
    auto load = host.template add<Index>(solid::field::surface_load);
    for (Index i = 0; i < host.size(); ++i) {
      load[i] = -1;
      for (std::size_t k = 0; k < loads.size(); ++k)  // later tables win
        if (loads[k].body == body[i] && shapes::contains(loads[k].region, x[i])) load[i] = Index(k);
      if (load[i] >= 0) ++loaded[std::size_t(load[i])];
    }
    for (std::size_t k = 0; k < loads.size() && whole_set; ++k)
      if (loaded[k] == 0)
        throw std::invalid_argument("loads[" + std::to_string(k) + "] ('" + loads[k].name + "'): its region holds no particle of body '" +
                                    bodies[std::size_t(loads[k].body)].name + "'");
  }
  for (Index i = 0; i < host.size(); ++i) {
    const auto& e = spec.body_extra[std::size_t(body[i])];
    kin[i] = e.tool ? ParticleKind::tool : e.membrane ? ParticleKind::membrane : ParticleKind::deformable;
    mat[i] = e.material;
    for (const auto& r : material_regions)
      if (r.body == body[i] && shapes::contains(r.region, x[i])) mat[i] = r.material;
    for (int k = 0; k < D; ++k) v[i][k] = Real(e.velocity[std::size_t(k)]);
    if (!e.initial_stress.empty() || e.geostatic) {
      const auto& m = spec.solid.materials[std::size_t(mat[i])];
      const auto sigma = e.geostatic ? geostatic_stress<D>(spec, bodies[std::size_t(body[i])], e.geostatic_surface, e.geostatic_k0, x[i])
                                     : e.initial_stress;
      set_initial_stress<D>(host, i, sigma, solid::Elastic::from_E_nu(Real(m.E), Real(m.nu)));
    }
    for (const auto& r : region_stress)  // [[initial_stress]], in order (later tables win)
      if (r.body == body[i] && shapes::contains(r.region, x[i])) {
        const auto& m = spec.solid.materials[std::size_t(mat[i])];
        const auto sigma = r.geostatic         ? geostatic_stress<D>(spec, bodies[std::size_t(body[i])], r.surface, r.k0, x[i])
                           : !r.profile.empty() ? r.profile.at(double(x[i][r.profile.axis]))
                                                : r.stress;
        set_initial_stress<D>(host, i, sigma, solid::Elastic::from_E_nu(Real(m.E), Real(m.nu)));
      }
    if (e.membrane)  // prescribed collision stress -p0 I (tension positive)
      host.template get<Mat<D>>(solid::field::collision_stress)[i] = -Real(e.membrane_pressure) * Mat<D>::Identity();
    for (const auto& con : constraints)
      if (con.body == body[i] && shapes::contains(con.region, x[i])) fixed[i] |= con.mask;
  }

  const auto& region_probes = spec.in<D>().region_probes;
  if (!region_probes.empty()) {
    auto mask = host.template add<Index>(solid::field::probe_regions);
    for (std::size_t k = 0; k < region_probes.size(); ++k) {
      Index count = 0;
      for (Index i = 0; i < host.size(); ++i)
        if (kin[i] == ParticleKind::deformable && shapes::contains(region_probes[k].region, x[i])) mask[i] |= Index(1) << k, ++count;
      if (count == 0 && whole_set)
        throw std::invalid_argument("region_probes[" + std::to_string(k) + "] ('" + region_probes[k].name + "'): its region holds no sample particle");
    }
  }
  set_initial_velocities<D>(spec, host);
  set_load_program<D>(spec, c);
  c.stepper = make_solid_stepper<D>(spec, host, backend);
  c.stable_dt = c.stepper->stable_dt(Real(spec.solid.cfl));
  return c;
}

template <int D>
bool restore_initial_velocities(const ParticleSet<D>& host0, solid::SolidStepper<D>& stepper) {
  const auto v0 = host0.template get<Vec<D>>(geosph::field::velocity);
  const auto kin = host0.template get<Index>(solid::field::kinematic);
  bool any = false;
  for (Index i = 0; i < host0.size() && !any; ++i) any = kin[i] == solid::ParticleKind::deformable && v0[i] != Vec<D>::Zero();
  if (!any) return false;
  auto& ps = stepper.particles();
  ParticleSet<D> now = ps.to_host();
  auto v = now.template get<Vec<D>>(geosph::field::velocity);
  const auto fixed = now.template get<Index>(solid::field::fixed);
  for (Index i = 0; i < now.size(); ++i) {
    if (kin[i] != solid::ParticleKind::deformable) continue;
    v[i] = v0[i];
    for (int k = 0; k < D; ++k)
      if (fixed[i] >> k & 1) v[i][k] = 0;
  }
  auto& dst = ps.raw(geosph::field::velocity).reals;
  exec::copy_bytes(ps.space(), dst.data(), exec::MemorySpace::host, now.raw(geosph::field::velocity).reals.data(),
                   sizeof(Real) * std::size_t(dst.size()));
  return true;
}

template bool restore_initial_velocities(const ParticleSet<2>&, solid::SolidStepper<2>&);
template bool restore_initial_velocities(const ParticleSet<3>&, solid::SolidStepper<3>&);
template std::unique_ptr<solid::SolidStepper<2>> make_solid_stepper(const CaseSpec&, const ParticleSet<2>&, exec::Backend);
template std::unique_ptr<solid::SolidStepper<3>> make_solid_stepper(const CaseSpec&, const ParticleSet<3>&, exec::Backend);
template SolidCase<2> make_solid_case(const CaseSpec&, ParticleSet<2>&, exec::Backend, bool);
template SolidCase<3> make_solid_case(const CaseSpec&, ParticleSet<3>&, exec::Backend, bool);

}  // namespace geosph::scene
