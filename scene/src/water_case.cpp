#include "geosph/scene/water_case.hpp"

#include <functional>
#include "geosph/scene/ranks.hpp"
#include "geosph/fluid/ppe.hpp"
#include "geosph/parallel/communicator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "geosph/core/particles/select.hpp"
#include "geosph/solid/tl/tl_solid.hpp"
#include "geosph/core/math/tensor.hpp"
#include "geosph/core/exec/with_backend.hpp"

namespace geosph::scene {

namespace {
template <int D>
fluid::WaterParams<D> water_params(const CaseSpec& spec) {
  const auto& w = spec.water;
  fluid::WaterParams<D> p;
  p.spacing = Real(spec.demo.spacing);
  p.radius_factor = Real(spec.demo.radius_factor);
  p.skin_factor = Real(spec.demo.skin_factor);
  p.rho_w = Real(w.rho_w);
  p.g_ref = Real(w.g_ref);
  for (int k = 0; k < D; ++k) p.gravity[k] = Real(spec.solid.gravity[std::size_t(k)]);
  p.detect_surface = w.free_surface;
  p.surface_shift = Real(w.surface_shift);
  p.cavitation = w.cavitation;
  p.cavitation_pressure = Real(w.cavitation_pressure);
  p.projection = w.projection == "exact" ? fluid::Projection::exact : fluid::Projection::approximate;  // "auto": make_water_case
  p.projection_stabilisation = Real(w.projection_stabilisation);
  p.projection_inner_rtol = w.projection_inner_rtol;
  p.dirichlet_gradient = w.dirichlet_gradient == "pair_hydrostatic" ? fluid::DirichletGradient::pair_hydrostatic
                         : w.dirichlet_gradient == "pair"             ? fluid::DirichletGradient::pair
                                                                      : fluid::DirichletGradient::corrected;
  // rho_s of a material: the density of the sample bodies that use it (they must agree).
  const auto& bodies = spec.in<D>().bodies;
  for (std::size_t m = 0; m < spec.solid.materials.size(); ++m) {
    double rho = -1;
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      bool uses = spec.body_extra[b].material == Index(m);
      for (const auto& r : spec.in<D>().material_regions) uses = uses || (r.body == Index(b) && r.material == Index(m));
      if (!uses || w.body_dry[b]) continue;
      if (rho > 0 && double(bodies[b].density) != rho)
        throw std::invalid_argument("water: wet bodies of material '" + spec.solid.materials[m].name +
                                    "' have different densities (a body's density is its grain density rho_s)");
      rho = double(bodies[b].density);
    }
    p.materials.push_back({Real(rho > 0 ? rho : 2650), Real(w.material_permeability[m])});
  }
  for (const auto& z : spec.in<D>().zones) {
    fluid::PressureZone<D> pz;
    pz.lo = z.lo;
    pz.hi = z.hi;
    pz.table.count = int(z.times.size());
    pz.table.linear = z.linear;
    for (std::size_t k = 0; k < z.times.size(); ++k) {
      pz.table.times[k] = Real(z.times[k]);
      pz.table.values[k] = Real(z.pressures[k]);
    }
    p.zones.push_back(pz);
  }
  p.ppe.solver = w.ppe_solver;
  p.ppe.options = w.ppe_options;
  p.ppe.rtol = w.ppe_rtol;
  p.ppe.max_iterations = int(w.ppe_max_iterations);
  p.ppe.setup_interval = int(w.ppe_setup_interval);
  p.ppe.warm_start = w.ppe_warm_start;
  return p;
}

template <int D>
void build_water(WaterCase<D>& c) {
  auto& ps = c.solid.stepper->particles();
  c.coupled.reset();
  c.seepage.reset();
  c.water.reset();
  with_backend(c.backend, [&](auto space) {
    using Space = decltype(space);
    c.water = fluid::make_pore_water<D, Space>(ps, c.params);
    c.seepage = std::make_unique<coupling::UwpSeepage<D>>(*c.water);
    c.coupled = coupling::make_coupled_stepper<D, Space>(*c.solid.stepper, c.seepage.get());
    c.coupled->set_loads(c.solid.loads);
    return 0;
  });
  if (c.halo) c.coupled->set_halo(c.halo);  // (the solid's set_halo, then the water's)
}
}  // namespace

template <int D>
void WaterCase<D>::step(Real dt) {
  coupled->step(dt);
  last = seepage->last_ppe();
  ppe_assembly += last.assembly_seconds;
  ppe_setup += last.setup_seconds;
  ppe_solve += last.solve_seconds;
  ppe_iterations += last.iterations;
  ppe_outer_iterations += last.outer_iterations;
  ppe_floating_rows += last.floating;
  ppe_floating_steps += last.floating > 0 ? 1 : 0;
  ppe_setups += last.setup_done ? 1 : 0;
  ++ppe_solves;
}

template <int D>
void prepare_water_host(const CaseSpec& spec, ParticleSet<D>& host) {
  const auto& w = spec.water;
  fluid::add_water_fields<D>(host, Real(w.porosity));
  auto wet = host.template get<Index>(fluid::field::wet);
  auto n0 = host.template get<Real>(fluid::field::porosity0);
  auto n = host.template get<Real>(fluid::field::porosity);
  auto vwf = host.template get<Index>(fluid::field::water_fixed);
  auto m = host.template get<Real>(geosph::field::mass);
  const auto body = host.template get<Index>(geosph::field::body);
  const auto x = host.template get<Vec<D>>(geosph::field::position);
  for (Index i = 0; i < host.size(); ++i) {
    const std::size_t b = std::size_t(body[i]);
    const auto& e = spec.body_extra[b];
    if (w.body_dry[b]) {
      wet[i] = 0;
      n0[i] = n[i] = 0;
      continue;
    }
    wet[i] = 1;
    Index mat = e.material;
    for (const auto& r : spec.in<D>().material_regions)
      if (r.body == Index(b) && shapes::contains(r.region, x[i])) mat = r.material;
    const double por = w.body_porosity[b] >= 0 ? w.body_porosity[b] : w.material_porosity[std::size_t(mat)];
    n0[i] = n[i] = Real(por);
    m[i] *= Real(1 - por);  // grains only: m = (1 - n0) rho_s V0 (docs/fluid.md)
    for (const auto& wall : spec.in<D>().walls)
      if (shapes::contains(wall.region, x[i])) vwf[i] |= wall.mask;
  }
}

namespace {
template <int D>
std::vector<double> water_b_of(const CaseSpec& spec, double dt) {
  const auto& w = spec.water;
  std::vector<double> b(spec.solid.materials.size(), -1.0);
  const auto& bodies = spec.in<D>().bodies;
  auto note = [&](std::size_t body, std::size_t mat) {
    const double n = w.body_porosity[body] >= 0 ? w.body_porosity[body] : w.material_porosity[mat];
    const double k = w.material_permeability[mat];
    b[mat] = std::max(b[mat], k > 0 ? dt * n * w.g_ref / k : std::numeric_limits<double>::infinity());
  };
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    if (w.body_dry[i] || spec.body_extra[i].tool || spec.body_extra[i].membrane) continue;
    note(i, std::size_t(spec.body_extra[i].material));
    for (const auto& r : spec.in<D>().material_regions)
      if (r.body == Index(i)) note(i, std::size_t(r.material));
  }
  return b;
}
}  // namespace

std::vector<double> water_b(const CaseSpec& spec, double dt) {
  return spec.dimension == 2 ? water_b_of<2>(spec, dt) : water_b_of<3>(spec, dt);
}

ProjectionChoice choose_projection(const CaseSpec& spec, double dt) {
  ProjectionChoice c;
  for (double b : water_b(spec, dt)) c.b_max = std::max(c.b_max, b);
  const auto& w = spec.water;
  const bool sealed = spec.dimension == 2 ? !spec.in<2>().sealed.empty() : !spec.in<3>().sealed.empty();
  const std::string b = fmt::format("largest b = dt n0 g / k {:.3g}", c.b_max);
  if (w.projection != "auto") {
    c.projection = w.projection == "exact" ? fluid::Projection::exact : fluid::Projection::approximate;
    c.reason = "as set; " + b;
    return c;
  }
  // A cut slope at b > 1 keeps the approximate projection: after an [[excavation]] the exact one
  // yields the slope's surface rows, relaxed undrained (its odd-even pressure mode) and relaxed
  // drained too (once k drops to the materials' own the surface rows ring and yield the plateau:
  // docs/fluid.md, "Which projection a case runs", measured on the Selborne case).
  const bool cut = spec.dimension == 2 ? !spec.in<2>().excavation.empty() : !spec.in<3>().excavation.empty();
  c.projection = fluid::auto_projection(c.b_max, w.cavitation || sealed || !w.ppe_warm_start || cut);
  const std::string limit = fmt::format("{:g}", fluid::exact_projection_above_b);
  if (c.b_max <= fluid::exact_projection_above_b)
    c.reason = "auto: " + b + " <= " + limit + ", where the approximate projection agrees with the exact one";
  else if (c.projection == fluid::Projection::exact)
    c.reason = "auto: " + b + " > " + limit;
  else if (cut && !w.cavitation && !sealed && w.ppe_warm_start)
    c.reason = "auto: " + b + " > " + limit + ", but the case has an [[excavation]]: after a cut the exact projection yields "
               "the slope's surface rows (docs/fluid.md, \"Which projection a case runs\"): the approximate projection, "
               "whose pressure changes spread by the step and d, not k";
  else
    c.reason = "auto: " + b + " > " + limit + ", but " +
               (w.cavitation ? std::string("cavitation_pressure")
                : sealed     ? std::string("impermeable_faces")
                             : std::string("ppe.warm_start = false")) +
               " needs the approximate projection: pressure changes spread by the step and d, not k "
               "(docs/fluid.md, \"Consolidation at large b\")";
  return c;
}

template <int D>
WaterCase<D> make_water_case(const CaseSpec& spec, ParticleSet<D>& host, exec::Backend backend, HaloExchange* halo) {
  WaterCase<D> c;
  c.backend = backend;
  // A set from a checkpoint (--resume) already holds the water fields and the grains-only mass.
  if (!host.has(fluid::field::porosity0)) prepare_water_host<D>(spec, host);
  // [[water.impermeable_faces]]: by the initial position, so that a resumed run seals the same
  // particles (the flag moves with the material).
  if (!host.has(fluid::field::sealed)) host.template add<Index>(fluid::field::sealed);
  {
    auto sealed = host.template get<Index>(fluid::field::sealed);
    const auto X = host.template get<Vec<D>>(geosph::field::ref_position);
    for (Index i = 0; i < host.size(); ++i) {
      sealed[i] = 0;
      for (const auto& f : spec.in<D>().sealed)
        if (shapes::contains(f.region, X[i])) sealed[i] = 1;
    }
  }
  c.solid = make_solid_case<D>(spec, host, backend, /*whole_set=*/halo == nullptr);
  if (halo) {
    // The solid on the ranks before the water is built: its set_halo agrees what each rank decided
    // alone (contact: a rank without one adds the contact fields), so every rank's set has the
    // same fields in the same order before the water adds its own (migration and the gather on
    // rank 0 need one layout; a min over the stable dt alone left the contact fields after the
    // water's on such a rank). The stable bound is then the ranks', so that every rank chooses
    // the same projection and steps the same dt. (build_water's set_halo then finds
    // the solid's halo already set and leaves it: no second stress pass.)
    c.solid.stepper->set_halo(halo);
    c.solid.stable_dt = c.solid.stepper->stable_dt(Real(spec.solid.cfl));
  }
  c.params = water_params<D>(spec);
  // The solver's configuration, tried on a small system before anything runs (check and run alike).
  // (one process: the test system is not split over ranks, and its solver would be the world's)
  if (par::Communicator::world().size() == 1) fluid::check_ppe_solver(c.params.ppe, backend == exec::Backend::cuda);
  c.projection = choose_projection(spec, spec.solid.dt_given ? spec.time.dt : double(c.solid.stable_dt));
  c.params.projection = c.projection.projection;
  c.halo = halo;
  build_water<D>(c);
  // The point probes: the particle nearest each point (the first in the set's order among equals;
  // on ranks the least global id among the owned particles of every rank, the one one rank picks).
  const auto x = host.template get<Vec<D>>(geosph::field::position);
  const Index searched = halo ? halo->owned() : host.size();
  const exec::View<const Index> gid = halo ? exec::View<const Index>(host.template get<Index>(global_id_field)) : exec::View<const Index>();
  for (const auto& p : spec.in<D>().probes) {
    Index best = -1;
    Real d2 = std::numeric_limits<Real>::max();
    for (Index i = 0; i < searched; ++i) {
      const Real r = (x[i] - p.point).squaredNorm();
      // (a rank's particles are not in global-id order: among equals the least id, as on one rank)
      if (r < d2 || (halo && r == d2 && gid[i] < gid[best])) d2 = r, best = i;
    }
    if (halo) {
      const double here = best >= 0 ? double(d2) : std::numeric_limits<double>::infinity();
      const double nearest = -halo->max(-here);
      const double mine = best >= 0 && here == nearest ? double(gid[best]) : std::numeric_limits<double>::infinity();
      best = Index(-halo->max(-mine));
    }
    c.probe_names.push_back(p.name);
    c.probe_index.push_back(best);
  }
  return c;
}

template <int D>
void rebuild_water_case(const CaseSpec& spec, WaterCase<D>& c, const ParticleSet<D>& host) {
  c.coupled.reset();
  c.seepage.reset();
  c.water.reset();
  c.solid.stepper = make_solid_stepper<D>(spec, host, c.backend);
  build_water<D>(c);
}

template <int D>
std::string probe_particles(const WaterCase<D>& c) {
  std::string s;
  for (std::size_t k = 0; k < c.probe_index.size(); ++k) s += (k ? "," : "") + std::to_string(c.probe_index[k]);
  return s;
}

template <int D>
void set_probe_particles(WaterCase<D>& c, const std::string& list, Index particles) {
  std::vector<Index> idx;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    long long v = 0;
    try {
      v = std::stoll(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    const Index n = particles >= 0 ? particles : c.solid.stepper->particles().size();
    if (used != item.size() || v < -1 || v >= n)
      throw std::invalid_argument("probe particle '" + item + "' is not an index of the checkpoint's " + std::to_string(n) +
                                  " particles");
    idx.push_back(Index(v));
  }
  if (idx.size() != c.probe_names.size())
    throw std::invalid_argument("the checkpoint follows " + std::to_string(idx.size()) + " probe particles, the case has " +
                                std::to_string(c.probe_names.size()) + " [[probes]]");
  c.probe_index = idx;
}

template <int D>
std::vector<Index> excavation_keep(const CaseSpec& spec, const ParticleSet<D>& h, Index n) {
  const auto& regions = spec.in<D>().excavation;
  const auto x = h.template get<Vec<D>>(geosph::field::position);
  std::vector<Index> keep;
  for (Index i = 0; i < n; ++i) {
    bool in = false;
    for (const auto& r : regions) in = in || shapes::contains(r.region, x[i]);
    if (!in) keep.push_back(i);
  }
  return keep;
}

template <int D>
Index excavate(const CaseSpec& spec, WaterCase<D>& c) {
  const auto& regions = spec.in<D>().excavation;
  if (regions.empty()) return 0;
  if (c.halo)  // (the removal renumbers the particles over the ranks: RankedWaterScene::excavate)
    throw std::logic_error("excavate: on MPI ranks the cut is RankedWaterScene's");
  const auto t0 = std::chrono::steady_clock::now();
  ParticleSet<D> h = c.solid.stepper->host_copy();
  const std::vector<Index> keep = excavation_keep<D>(spec, h, h.size());
  std::vector<Index> new_index(std::size_t(h.size()), -1);
  for (std::size_t k = 0; k < keep.size(); ++k) new_index[std::size_t(keep[k])] = Index(k);
  const Index removed = h.size() - Index(keep.size());
  if (removed == 0) return 0;
  ParticleSet<D> kept = select_particles<D>(h, keep);
  re_reference_after_excavation<D>(kept);
  rebuild_water_case<D>(spec, c, kept);
  for (auto& p : c.probe_index) p = p >= 0 ? new_index[std::size_t(p)] : -1;  // -1: excavated
  c.removed += removed;
  c.excavation_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return removed;
}

template <int D>
void re_reference_after_excavation(ParticleSet<D>& kept) {
  // Re-reference the kept particles at their current configuration (X = x, F = I, V0 = J V0,
  // n0 = n): the rebuilt TL list and its kernel corrections then describe no deformation, so the
  // particles next to the new surface keep their stress (with the old X, their corrected F would
  // change where neighbours vanished and their stress jump). B_e, tau, eps_p, damage carry over.
  {
    auto X = kept.template get<Vec<D>>(geosph::field::ref_position);
    const auto xk = kept.template get<Vec<D>>(geosph::field::position);
    auto F = kept.template get<Mat<D>>(solid::field::deformation_gradient);
    auto V0 = kept.template get<Real>(geosph::field::ref_volume);
    const bool water = kept.has(fluid::field::porosity0);
    for (Index i = 0; i < kept.size(); ++i) {
      const Real J = math::det<D>(Mat<D>(F[i]));
      if (!(J > 0)) continue;  // a collapsed particle keeps its reference (it carries no stress)
      X[i] = xk[i];
      V0[i] *= J;
      if (water) {
        auto n0 = kept.template get<Real>(fluid::field::porosity0);
        n0[i] = 1 - (1 - n0[i]) / J;
      }
      F[i] = Mat<D>::Identity();
    }
  }
  // On ranks: the T rows were recorded complete against the old reference (solid's tl_count);
  // the rows built from the new one are recorded afresh (X = x: the halo planned by the current
  // positions holds them).
  if (kept.has(solid::field::tl_row_count)) {
    auto count = kept.template get<Index>(solid::field::tl_row_count);
    for (Index i = 0; i < kept.size(); ++i) count[i] = -1;
  }
}

template <int D>
Index geostatic_and_excavate(const CaseSpec& spec, WaterCase<D>& c, Real dt) {
  return geostatic_and_excavate<D>(spec, c, dt, [&] { return excavate<D>(spec, c); });
}

template <int D>
Index geostatic_and_excavate(const CaseSpec& spec, WaterCase<D>& c, Real dt, const std::function<Index()>& cut) {
  const auto t0 = std::chrono::steady_clock::now();
  const int it = int(spec.water.geostatic_iterations);
  if (it > 0) {
    // A drained stage (geostatic_permeability): the excess pore pressure of the settling skeleton
    // drains within the stage, so the stage ends at hydrostatic p and the buoyant effective stress.
    // The pressure zones (recharge) act from t = 0 of the run, not during the stage: the stage
    // ends at the hydrostatic state under the free surface alone.
    const bool drained = spec.water.geostatic_permeability > 0;
    const auto keep = c.params;
    if (drained)
      for (auto& m : c.params.materials) m.k = Real(spec.water.geostatic_permeability);
    c.params.zones.clear();
    build_water<D>(c);
    c.params = keep;
    c.coupled->geostatic(it, dt, Real(spec.water.geostatic_damping));
    c.water->zero_relative_velocity();
    c.geostatic_steps += it;
    build_water<D>(c);  // the materials' own k and the zones from here on (fields are kept)
  }
  c.geostatic_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Index removed = cut();
  const int relax = int(spec.water.excavation_relaxation_iterations);
  if (removed > 0 && relax > 0) {
    // A quasi-static excavation: damped steps at the materials' own k (undrained, as a fast cut
    // is) or at excavation_relaxation_permeability (a cut that stood long enough to drain the
    // unloading's pore pressures), zones off, then v = v_w = 0 and the clock reset.
    const auto t1 = std::chrono::steady_clock::now();
    const auto keep = c.params;
    if (spec.water.excavation_relaxation_permeability > 0)
      for (auto& m : c.params.materials) m.k = Real(spec.water.excavation_relaxation_permeability);
    c.params.zones.clear();
    build_water<D>(c);
    c.params = keep;
    c.coupled->geostatic(relax, dt, Real(spec.water.geostatic_damping));
    c.water->zero_relative_velocity();
    c.geostatic_steps += relax;
    build_water<D>(c);
    c.excavation_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  }
  return removed;
}

template struct WaterCase<2>;
template struct WaterCase<3>;
template void prepare_water_host(const CaseSpec&, ParticleSet<2>&);
template void prepare_water_host(const CaseSpec&, ParticleSet<3>&);
template WaterCase<2> make_water_case(const CaseSpec&, ParticleSet<2>&, exec::Backend, HaloExchange*);
template WaterCase<3> make_water_case(const CaseSpec&, ParticleSet<3>&, exec::Backend, HaloExchange*);
template std::string probe_particles(const WaterCase<2>&);
template std::string probe_particles(const WaterCase<3>&);
template void set_probe_particles(WaterCase<2>&, const std::string&, Index);
template void set_probe_particles(WaterCase<3>&, const std::string&, Index);
template void rebuild_water_case(const CaseSpec&, WaterCase<2>&, const ParticleSet<2>&);
template void rebuild_water_case(const CaseSpec&, WaterCase<3>&, const ParticleSet<3>&);
template Index excavate(const CaseSpec&, WaterCase<2>&);
template Index excavate(const CaseSpec&, WaterCase<3>&);
template Index geostatic_and_excavate(const CaseSpec&, WaterCase<2>&, Real);
template Index geostatic_and_excavate(const CaseSpec&, WaterCase<3>&, Real);
template Index geostatic_and_excavate(const CaseSpec&, WaterCase<2>&, Real, const std::function<Index()>&);
template Index geostatic_and_excavate(const CaseSpec&, WaterCase<3>&, Real, const std::function<Index()>&);
template std::vector<Index> excavation_keep(const CaseSpec&, const ParticleSet<2>&, Index);
template std::vector<Index> excavation_keep(const CaseSpec&, const ParticleSet<3>&, Index);
template void re_reference_after_excavation(ParticleSet<2>&);
template void re_reference_after_excavation(ParticleSet<3>&);

}  // namespace geosph::scene
