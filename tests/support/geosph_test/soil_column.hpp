#pragma once
// A saturated soil column for the coupling tests (oedometric: x held everywhere, z too in 3D;
// two dry support rows below y = 0, held in y). The wet particles carry water with v_w,x held
// (lateral impermeable walls); the bottom of the wet region is impermeable by the PPE's natural
// (zero-flux) condition and v_w,y = 0 is not imposed on it.
#include <cmath>
#include <memory>

#include "geosph/coupling/seepage.hpp"

#include "geosph/core/particles/generate.hpp"
#include "geosph/coupling/coupled_stepper.hpp"
#include "geosph/fluid/water.hpp"
#include "geosph/solid/constitutive/constitutive.hpp"
#include "geosph/solid/tl/detail/passes.hpp"
#include "geosph/solid/tl/tl_solid.hpp"
#include "geosph_test/vec.hpp"

namespace soil_column {
using namespace geosph;

struct Spec {
  double d = 0.01, H = 0.3, width_cells = 4, depth_cells = 2;
  double E = 5e7, nu = 0.3, rho_s = 2650, n0 = 0.4, rho_w = 1000, g = 9.81;
  bool gravity = true;
  /// Particle density: grains only (u–w–p) or saturated (external model: water moves along).
  bool saturated_mass = false;
  /// Initial effective stress: 0 none, 1 buoyant geostatic (K0 = nu/(1-nu)).
  int initial_stress = 0;
  double rho_sat() const { return (1 - n0) * rho_s + n0 * rho_w; }
};

using geosph_test::vec;

template <int D>
ParticleSet<D> make_particles(const Spec& s) {
  const double rho = s.saturated_mass ? s.rho_sat() : (1 - s.n0) * s.rho_s;
  auto ps = generate_bodies<D>({{shapes::Box<D>{vec<D>(0, -2 * s.d, 0), vec<D>(s.width_cells * s.d, s.H, s.depth_cells * s.d)},
                                 Real(rho), 0, "column"}},
                               Real(s.d));
  auto Be = ps.template add<Mat<D>>(solid::field::elastic_left_cauchy_green);
  for (Index i = 0; i < ps.size(); ++i) Be[i] = Mat<D>::Identity();
  if constexpr (D == 2) {
    auto bzz = ps.template add<Real>(solid::field::elastic_left_cauchy_green_zz);
    for (Index i = 0; i < ps.size(); ++i) bzz[i] = 1;
  }
  auto fixed = ps.template add<Index>(solid::field::fixed);
  ps.template add<Index>(solid::field::material);
  fluid::add_water_fields<D>(ps, Real(s.n0));
  auto wet = ps.template get<Index>(fluid::field::wet);
  auto vwf = ps.template get<Index>(fluid::field::water_fixed);
  auto X = ps.template get<Vec<D>>(geosph::field::ref_position);
  const auto el = solid::Elastic::from_E_nu(Real(s.E), Real(s.nu));
  for (Index i = 0; i < ps.size(); ++i) {
    fixed[i] = D == 3 ? 1 | 4 : 1;
    vwf[i] = fixed[i];
    const bool support = X[i][1] < 0;
    if (support) fixed[i] |= 2;
    wet[i] = support ? 0 : 1;
    if (s.initial_stress == 1) {
      const double syy = -(s.rho_sat() - s.rho_w) * s.g * (s.H - double(X[i][1]));
      const double sh = s.nu / (1 - s.nu) * syy;
      const Vec3 e = solid::hencky_principal_strain<Real>(Vec3(Real(sh), Real(syy), Real(sh)), el);
      Be[i] = Mat<D>::Zero();
      for (int k = 0; k < D; ++k) Be[i](k, k) = std::exp(2 * e[k]);
      if constexpr (D == 2) ps.template get<Real>(solid::field::elastic_left_cauchy_green_zz)[i] = std::exp(2 * e[2]);
    }
  }
  return ps;
}

template <int D, class Space>
std::unique_ptr<solid::SolidStepper<D>> make_solid(const ParticleSet<D>& ps, const Spec& s) {
  solid::SolidParams p{Real(s.d)};
  if (s.gravity) p.gravity = Vec3(0, Real(-s.g), 0);
  return solid::make_tl_solid<D, Space, solid::ElasticOnly>(
      ps, {{solid::ElasticOnly{solid::Elastic::from_E_nu(Real(s.E), Real(s.nu))}, 0}}, p);
}

template <int D>
fluid::WaterParams<D> water_params(const Spec& s, double k) {
  fluid::WaterParams<D> w;
  w.spacing = Real(s.d);
  w.rho_w = Real(s.rho_w);
  w.g_ref = Real(s.g);
  if (s.gravity) w.gravity = Vec3(0, Real(-s.g), 0);
  w.materials = {{Real(s.rho_s), Real(k)}};
  return w;
}

/// The recharge zone of the consolidation benchmark (bench/consolidation, docs/fluid.md): the
/// bottom wet row (0 < y < d) held at dp, reached linearly over `ramp` seconds (0: a step at t = 0).
inline fluid::PressureZone<2> bottom_row_zone(const Spec& s, double dp, double ramp) {
  fluid::PressureZone<2> zone;
  zone.lo = Vec<2>(-1, 0);
  zone.hi = Vec<2>(Real(100 * s.H), Real(s.d));
  zone.table.count = 1;
  zone.table.values[0] = Real(dp);
  if (ramp > 0) {
    zone.table.count = 2;
    zone.table.linear = true;
    zone.table.times[1] = Real(ramp);
    zone.table.values[0] = 0;
    zone.table.values[1] = Real(dp);
  }
  return zone;
}

/// A column split into two wet blocks by a dry vertical strip x0 < x < x1 (wider than the kernel
/// radius: no wet pair crosses it), for the PPE's floating-lump test: with free-surface detection
/// off and a zone only on the left block's top row (left_top_row_zone), the right block's water
/// touches no Dirichlet row. Returns the number of wet particles right of the strip.
template <int D>
Index split_by_dry_strip(ParticleSet<D>& ps, double x0, double x1) {
  auto wet = ps.template get<Index>(fluid::field::wet);
  const auto X = ps.template get<Vec<D>>(geosph::field::ref_position);
  Index right = 0;
  for (Index i = 0; i < ps.size(); ++i) {
    if (!wet[i]) continue;
    if (X[i][0] > x0 && X[i][0] < x1) wet[i] = 0;
    else if (X[i][0] >= x1) ++right;
  }
  return right;
}

/// The top wet row left of x_max held at p = 0 (a Dirichlet row standing in for the free surface).
inline fluid::PressureZone<2> left_top_row_zone(const Spec& s, double x_max) {
  fluid::PressureZone<2> zone;
  zone.lo = Vec<2>(-1, Real(s.H - s.d));
  zone.hi = Vec<2>(Real(x_max), Real(s.H + s.d));
  zone.table.count = 1;
  zone.table.values[0] = 0;
  return zone;
}

struct SplitColumnRun {
  std::vector<double> p, x, y;
  std::vector<Index> wet;
  Index floating = 0, right = 0;
  bool converged = true;
};

/// The floating-block set-up (split_by_dry_strip): a 14 d wide column, the dry strip 4 d < x < 10 d
/// (dry particles held in x and y), a p = 0 zone on the left block's top row, free-surface detection
/// off, eigen-cg at rtol 1e-12; `steps` coupled steps on Space. Without the right block (false) its
/// particles are dry as well. Used by the PPE test (host spaces) and the GPU test.
template <class Space>
SplitColumnRun run_split_column(bool with_right_block, int steps) {
  Spec s;
  s.initial_stress = 1;
  s.H = 0.2;
  s.d = 0.01;
  s.width_cells = 14;
  auto ps = make_particles<2>(s);
  SplitColumnRun r;
  r.right = split_by_dry_strip<2>(ps, 4 * s.d, with_right_block ? 10 * s.d : 1e9);
  // Dry particles held still (x and y): the strip, unbuoyed, would otherwise sink and load the
  // left block through the solid. Six columns wide, its particles next to the left block see none
  // of the right block's (kernel radius 2 d), so the left block's solid does not feel it either.
  auto fixed = ps.get<Index>(solid::field::fixed);
  auto wet = ps.get<Index>(fluid::field::wet);
  for (Index i = 0; i < ps.size(); ++i)
    if (!wet[i]) fixed[i] |= 2;
  auto solid = make_solid<2, Space>(ps, s);
  auto wp = water_params<2>(s, 1e-5);
  wp.detect_surface = false;
  wp.zones = {left_top_row_zone(s, 4 * s.d)};
  wp.ppe.solver = "eigen-cg";
  wp.ppe.rtol = 1e-12;
  auto water = fluid::make_pore_water<2, Space>(solid->particles(), wp);
  coupling::UwpSeepage<2> seep(*water);
  auto cs = coupling::make_coupled_stepper<2, Space>(*solid, &seep);
  const Real dt = solid->stable_dt(Real(0.3));
  for (int n = 0; n < steps; ++n) {
    cs->step(dt);
    r.converged = r.converged && seep.last_ppe().converged;
  }
  r.floating = seep.last_ppe().floating;
  ParticleSet<2> h = solid->host_copy();
  auto p = h.get<Real>(fluid::field::pressure);
  auto x = h.get<Vec2>(geosph::field::position);
  auto wet_h = h.get<Index>(fluid::field::wet);
  for (Index i = 0; i < h.size(); ++i) {
    r.p.push_back(p[i]);
    r.x.push_back(x[i][0]);
    r.y.push_back(x[i][1]);
    r.wet.push_back(wet_h[i]);
  }
  return r;
}

/// A 2D column with a vertical traction on its top row of skeleton (traction_y [Pa] over the row's
/// tributary width d: negative loads it, as V7's 10 kPa; positive pulls it), its u–w–p water with
/// the given parameters and the coupled stepper; dt at cfl 0.3. Used by V7 and the cavitation test.
struct LoadedColumn {
  Spec s;
  double p0 = 0;  // |traction_y|
  std::unique_ptr<solid::SolidStepper<2>> solid;
  std::unique_ptr<fluid::PoreWater<2>> water;
  std::unique_ptr<coupling::UwpSeepage<2>> seep;
  std::unique_ptr<coupling::CoupledStepper<2>> cs;
  Real dt = 0;
};

/// `sealed_above`: wet particles with X_y above it are sealed (an impermeable face where they are
/// at the surface; docs/fluid.md "Impermeable faces").
template <class Space>
LoadedColumn make_loaded_column(const Spec& s, double traction_y, const fluid::WaterParams<2>& wp,
                                double sealed_above = 1e30) {
  LoadedColumn c;
  c.s = s;
  c.p0 = std::abs(traction_y);
  // The load and the seal are set on the host set before the solid takes it (any Space).
  auto ps = make_particles<2>(s);
  auto f = ps.template add<Vec<2>>(solid::field::external_force);
  auto X = ps.template get<Vec<2>>(geosph::field::ref_position);
  auto sealed = ps.template get<Index>(fluid::field::sealed);
  for (Index i = 0; i < ps.size(); ++i) {
    if (X[i][1] > s.H - s.d) f[i] = Vec<2>(0, Real(traction_y * s.d));
    sealed[i] = X[i][1] > sealed_above ? 1 : 0;
  }
  c.solid = make_solid<2, Space>(ps, s);
  auto& sp = c.solid->particles();
  c.water = fluid::make_pore_water<2, Space>(sp, wp);
  c.seep = std::make_unique<coupling::UwpSeepage<2>>(*c.water);
  c.cs = coupling::make_coupled_stepper<2, Space>(*c.solid, c.seep.get());
  c.dt = c.solid->stable_dt(Real(0.3));
  return c;
}

}  // namespace soil_column
