// A seepage model of one's own, coupled to geosph's soil through the public interface
// (geosph/coupling/seepage.hpp, docs/api/seepage.md), checked against geosph's built-in u–w–p
// module where both must give the same steady state: first a column (with a closed form), then a
// slope (with none: the two models must agree with each other).
//
// The model, GridHeadModel (grid_head_model.hpp, what another group would bring): the steady head
// on a finite-difference grid of its own, p = 0 on the water's surface, no flow through the sides.
// Both runs of a scene use the same particles:
//   Run 1, the grid model through ExternalSeepage (skeleton mass rho_sat V0, f = -V grad p);
//   Run 2, the built-in module (UwpSeepage: the water a phase of its own, k = 1e-3 m/s; grains'
//          mass on the skeleton), its free surface found by the module itself.
// Soil: E = 50 MPa, nu = 0.3, rho_s = 2650, n = 0.4, on two dry support rows held in x and y.
// Where the built-in module puts p = 0: on the outermost particle of each lattice column, whose
// centre lies on average d/2 below the ground; the grid model takes its surface there (the
// ground lowered by d/2).
//
// 1. The column: 0.3 m, d = 0.01 m, 4 particles wide, x held everywhere (oedometric). Upward
//    seepage: the base row's pressure raised by rho_w g dh (dh = 0.1 m) above hydrostatic (run 2: a
//    pressure zone; the grid model: the head held on that row). Steady state: p linear between the
//    base and surface rows; the skeleton is stress-free at its top, y = H, where the linear p
//    extrapolates to p(H) < 0, so sigma'_yy(y) = -(rho_sat g (H - y) - (p(y) - p(H))).
//    Checks: the grid head linear to 1e-9 of dh (one k: the discrete solution is exactly linear);
//    run 2's p at mid-height within 2% of rho_w g H of the profile (the built-in's V6 accuracy,
//    docs/fluid.md); sigma'_yy of the runs, row pair by row pair below the two surface rows,
//    within 2% of rho' g H (either model's hydrostatic column is within 1% of its closed form in
//    the in-tree tests, CouplingExternal.* and V6; measured here 1.1%); run 1's sigma'_yy(H/2)
//    within 1% of rho' g H of the closed form (measured 0.02%) and the closed form far (17%) from
//    the no-seepage value, so that the check sees the seepage force.
//
// 2. The slope: a saturated bench under ponded rain, the water table at the ground everywhere
//    (p = 0 on the whole surface), no flow through the base and the sides: water enters at the
//    crest and leaves through the face and the toe. Ground: crest 0.3 m high over x in [0, 0.3],
//    a 1:1.5 face down to the toe, 0.1 m high, over x in [0.6, 1.0]; d = 0.02 m. Rollers (x held)
//    on the end columns, a no-flow wall (water's x held) there too. Checks, on the wet particles
//    more than 2 d below the ground and 2 d from the ends and the supports (the surface layer,
//    the walls and the dry supports are where the two discretisations of the boundary differ):
//    - the grid solver converged: residual below 1e-10 m of head;
//    - water flows: the base's head falls by more than half the crest-toe drop between x = 0.1 and
//      x = 0.9 (no flow would leave it flat; measured 0.17 m of 0.2 m);
//    - p of the two runs within 2% of rho_w g H, the column's mark for the built-in p (measured
//      0.53%; the grid model's surface put on the ground instead of d/2 below it gives 4.0%);
//    - the effective stresses sigma'_xx, sigma'_yy and sigma'_xy of the two runs within 4% of
//      rho' g H (measured 2.6%, at the toe's inner corner; the column's row pairs agree to 1.1%,
//      and a corner's single particles carry more of the boundaries' difference; the grid model's
//      gradient 10% too large gives 8.1%);
//    - the face's horizontal displacement: the two runs within 10% of the largest (measured 7.5%,
//      the stress mismatch over the small displacement it drives; the 10% gradient error: 12.9%).
//    Both runs are at their steady state: 6000 free steps instead of 2000 change the p difference
//    by 0.04% of rho_w g H and the stress difference by 0.002%.
// Prints "external-seepage-cpp: OK" (exit 0) or what failed (exit 1).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "geosph/core/math/tensor.hpp"
#include "geosph/core/particles/generate.hpp"
#include "geosph/coupling/coupled_stepper.hpp"
#include "geosph/coupling/seepage.hpp"
#include "geosph/fluid/water.hpp"
#include "geosph/solid/constitutive/constitutive.hpp"
#include "geosph/solid/constitutive/elastic_only.hpp"
#include "geosph/solid/tl/tl_solid.hpp"

#include "grid_head_model.hpp"

using namespace geosph;

namespace {

int failures = 0;
void check(bool ok, const char* what, double got, double want) {
  std::printf("%-4s %-72s got %.6g want %.6g\n", ok ? "ok" : "FAIL", what, got, want);
  if (!ok) ++failures;
}

struct Soil {
  double E = 5e7, nu = 0.3, rho_s = 2650, n0 = 0.4, rho_w = 1000, g = 9.81, k = 1e-3;
  double rho_sat() const { return (1 - n0) * rho_s + n0 * rho_w; }
};

/// What a scene says about its particles: the ground's shape (the supports, two dry rows below
/// y = 0, are added), which particles are x-held (rollers) and which hold the water's x (walls).
struct Scene {
  shapes::Shape<2> ground;
  double d, width;
  std::function<bool(const Vec2&)> roller, wall;
  std::vector<fluid::PressureZone<2>> zones;  // run 2 only
};

/// Particles with the solid's and the water's fields; the skeleton's density `rho`.
ParticleSet<2> particles(const Soil& s, const Scene& sc, double rho) {
  auto ps = generate_bodies<2>({{sc.ground, Real(rho), 0, "ground"},
                                {shapes::Box<2>{Vec2(0, Real(-2 * sc.d)), Vec2(Real(sc.width), 0)}, Real(rho), 1, "supports"}},
                               Real(sc.d));
  ps.add<Mat2>(solid::field::elastic_left_cauchy_green);
  ps.add<Real>(solid::field::elastic_left_cauchy_green_zz);
  auto Be = ps.get<Mat2>(solid::field::elastic_left_cauchy_green);
  auto bzz = ps.get<Real>(solid::field::elastic_left_cauchy_green_zz);
  auto fixed = ps.add<Index>(solid::field::fixed);
  ps.add<Index>(solid::field::material);
  fluid::add_water_fields<2>(ps, Real(s.n0));
  auto wet = ps.get<Index>(fluid::field::wet);
  auto vw_fixed = ps.get<Index>(fluid::field::water_fixed);
  auto X = ps.get<Vec2>(geosph::field::ref_position);
  for (Index i = 0; i < ps.size(); ++i) {
    const bool support = X[i](1) < 0;
    Be[i] = Mat2::Identity(), bzz[i] = 1;  // stress-free: the geostatic stage builds the stress
    fixed[i] = support ? 3 : (sc.roller(X[i]) ? 1 : 0);
    wet[i] = support ? 0 : 1;
    vw_fixed[i] = (!support && sc.wall(X[i])) ? 1 : 0;
  }
  return ps;
}

std::unique_ptr<solid::SolidStepper<2>> solid_of(const Soil& s, const Scene& sc, const ParticleSet<2>& ps) {
  solid::SolidParams p;
  p.spacing = Real(sc.d);
  p.gravity = Vec3(0, Real(-s.g), 0);
  return solid::make_tl_solid<2, exec::Serial>(ps, solid::ElasticOnly{solid::Elastic::from_E_nu(Real(s.E), Real(s.nu))}, p);
}

/// A run's end state on the host: x, X, Cauchy effective stress, p.
struct State {
  ParticleSet<2> h;
  std::vector<Mat2> sigma;
  std::vector<double> p;
};
State state_of(solid::SolidStepper<2>& solid) {
  State st{solid.host_copy(), {}, {}};
  const auto tau = st.h.get<Mat2>(solid::field::kirchhoff_stress);
  const auto F = st.h.get<Mat2>(solid::field::deformation_gradient);
  const auto p = st.h.get<Real>(fluid::field::pressure);
  for (Index i = 0; i < st.h.size(); ++i) {
    st.sigma.push_back(tau[i] / math::det<2>(F[i]));
    st.p.push_back(double(p[i]));
  }
  return st;
}

struct Runs {
  State grid, builtin;
  int particles = 0;
  double dt = 0;
};

/// Both runs of a scene: `stage` damped geostatic steps, then `rest` free ones.
Runs run_both(const Soil& s, const Scene& sc, std::shared_ptr<GridHeadModel> model, int stage, int rest) {
  Runs r;
  auto ps1 = particles(s, sc, s.rho_sat());
  auto solid1 = solid_of(s, sc, ps1);
  coupling::ExternalSeepage<2> seep1(solid1->particles(), model,
                                     fluid::make_pressure_force<2, exec::Serial>(solid1->particles(), Real(sc.d), Real(1.99)));
  auto run1 = coupling::make_coupled_stepper<2, exec::Serial>(*solid1, &seep1);
  const Real dt = solid1->stable_dt(Real(0.3));
  run1->geostatic(stage, dt, Real(0.02));
  for (int k = 0; k < rest; ++k) run1->step(dt);
  r.grid = state_of(*solid1);

  auto ps2 = particles(s, sc, (1 - s.n0) * s.rho_s);
  auto solid2 = solid_of(s, sc, ps2);
  fluid::WaterParams<2> wp;
  wp.spacing = Real(sc.d);
  wp.rho_w = Real(s.rho_w);
  wp.g_ref = Real(s.g);
  wp.gravity = Vec3(0, Real(-s.g), 0);
  wp.materials = {{Real(s.rho_s), Real(s.k)}};
  wp.zones = sc.zones;
  auto water = fluid::make_pore_water<2, exec::Serial>(solid2->particles(), wp);
  coupling::UwpSeepage<2> seep2(*water);
  auto run2 = coupling::make_coupled_stepper<2, exec::Serial>(*solid2, &seep2);
  const Real dt2 = std::min(dt, solid2->stable_dt(Real(0.3)));
  run2->geostatic(stage, dt2, Real(0.02));
  for (int k = 0; k < rest; ++k) run2->step(dt2);
  r.builtin = state_of(*solid2);
  r.particles = int(ps1.size());
  r.dt = double(dt);
  return r;
}

// ---- 1. the column ------------------------------------------------------------------------------
void column() {
  const Soil s;
  const double d = 0.01, H = 0.3, width = 0.04, dh = 0.1;
  const double y_bottom = d / 2, y_top = H - d / 2;  // base row (held) and surface row (p = 0)
  const double p_bottom = s.rho_w * s.g * (y_top - y_bottom + dh);
  const auto p_of = [&](double y) { return p_bottom * (y_top - y) / (y_top - y_bottom); };
  const double scale_p = s.rho_w * s.g * H, scale_s = (s.rho_sat() - s.rho_w) * s.g * H;

  Scene sc{shapes::Box<2>{Vec2(0, 0), Vec2(Real(width), Real(H))}, d, width,
           [](const Vec2&) { return true; }, [](const Vec2&) { return true; }, {}};
  fluid::PressureZone<2> base;  // the base row held at its steady pressure
  base.lo = Vec2(-1, 0);
  base.hi = Vec2(Real(1 + width), Real(d));
  base.table.count = 1;
  base.table.values[0] = Real(p_bottom);
  sc.zones = {base};
  auto model = std::make_shared<GridHeadModel>(width, y_bottom, GridHeadModel::Surface{{0, width}, {y_top, y_top}},
                                               y_bottom + p_bottom / (s.rho_w * s.g), d / 2, s.rho_w, s.g);
  double lin_err = 0;
  for (int j = 0; j < model->ny(); ++j)
    for (int i = 0; i < model->nx(); ++i)
      if (model->inside(i, j)) lin_err = std::max(lin_err, std::abs(model->node_head(i, j) - (model->y(j) + p_of(model->y(j)) / (s.rho_w * s.g))));

  const int stage = 3000, rest = 2000;
  const auto r = run_both(s, sc, model, stage, rest);
  // row-pair means of sigma'_yy, pair k = rows k and k + 1 (the section at y = (k + 1) d)
  const auto profile = [&](const State& st) {
    const auto X = st.h.get<Vec2>(geosph::field::ref_position);
    const int rows = int(std::lround(H / d));
    std::vector<double> sum(std::size_t(rows), 0.0), n(std::size_t(rows), 0.0), pair;
    for (Index i = 0; i < st.h.size(); ++i) {
      const int k = int(std::floor(double(X[i](1)) / d));
      if (k < 0 || k >= rows) continue;
      sum[std::size_t(k)] += double(st.sigma[std::size_t(i)](1, 1));
      n[std::size_t(k)] += 1;
    }
    for (int k = 0; k + 1 < rows; ++k)
      pair.push_back(0.5 * (sum[std::size_t(k)] / n[std::size_t(k)] + sum[std::size_t(k + 1)] / n[std::size_t(k + 1)]));
    return pair;
  };
  const auto s1 = profile(r.grid), s2 = profile(r.builtin);
  double p_mid = 0, y_mid = 0;
  {
    const auto x = r.builtin.h.get<Vec2>(geosph::field::position);
    double best = 1e9;
    for (Index i = 0; i < r.builtin.h.size(); ++i)
      if (std::abs(double(x[i](1)) - H / 2) < best) best = std::abs(double(x[i](1)) - H / 2), p_mid = r.builtin.p[std::size_t(i)], y_mid = double(x[i](1));
  }
  const int rows = int(std::lround(H / d)), mid = rows / 2 - 1;  // pair 14: the section at H/2
  double diff = 0;
  for (int k = 0; k + 1 < rows - 2; ++k) diff = std::max(diff, std::abs(s1[std::size_t(k)] - s2[std::size_t(k)]) / scale_s);
  const double y = (mid + 1) * d;
  const double want = -(s.rho_sat() * s.g * (H - y) - (p_of(y) - p_of(H))), hydro = -(s.rho_sat() - s.rho_w) * s.g * (H - y);
  std::printf("== column: grid %d x %d nodes, %d SOR sweeps; %d particles, dt %.3g s, %d + %d steps a run\n", model->nx(),
              model->ny(), model->sweeps(), r.particles, r.dt, stage, rest);
  std::printf("     sigma'_yy at y = %.3f m: grid model %.1f Pa, built-in %.1f Pa, closed form %.1f Pa (no seepage: %.1f Pa)\n",
              y, s1[std::size_t(mid)], s2[std::size_t(mid)], want, hydro);
  check(lin_err <= 1e-9 * dh, "column, grid model: head linear between its given rows (|dh| error / dh)", lin_err / dh, 0);
  check(std::abs(p_mid - p_of(y_mid)) <= 0.02 * scale_p, "column, built-in: p at mid-height against the steady profile / (rho_w g H)",
        (p_mid - p_of(y_mid)) / scale_p, 0);
  check(diff <= 0.02, "column: sigma'_yy, grid model against built-in, row pairs / (rho' g H)", diff, 0);
  check(std::abs(s1[std::size_t(mid)] - want) <= 0.01 * scale_s, "column, grid model: sigma'_yy(H/2) against the closed form / (rho' g H)",
        (s1[std::size_t(mid)] - want) / scale_s, 0);
  check(std::abs(want - hydro) > 0.1 * scale_s, "column: the seepage force shows: closed form far from no seepage / (rho' g H)",
        (want - hydro) / scale_s, 0);
}

// ---- 2. the slope -------------------------------------------------------------------------------
void slope() {
  const Soil s;
  const double d = 0.02, L = 1.0, H = 0.3, h_toe = 0.1, x_crest = 0.3, x_toe = 0.6;
  const double scale_p = s.rho_w * s.g * H, scale_s = (s.rho_sat() - s.rho_w) * s.g * H;
  shapes::Polygon<2> ground;
  ground.vertices = {Vec2(0, 0), Vec2(Real(L), 0), Vec2(Real(L), Real(h_toe)), Vec2(Real(x_toe), Real(h_toe)),
                     Vec2(Real(x_crest), Real(H)), Vec2(0, Real(H))};
  const GridHeadModel::Surface ground_line{{0, x_crest, x_toe, L}, {H, H, h_toe, h_toe}};
  GridHeadModel::Surface water_surface = ground_line;  // p = 0 through the outermost particles' centres
  for (auto& y : water_surface.y) y -= d / 2;
  const auto end_column = [=](const Vec2& X) { return double(X(0)) < d || double(X(0)) > L - d; };
  const Scene sc{ground, d, L, end_column, end_column, {}};
  auto model = std::make_shared<GridHeadModel>(L, 0.0, water_surface, std::nullopt, d / 2, s.rho_w, s.g);

  const int stage = 3000, rest = 2000;
  const auto r = run_both(s, sc, model, stage, rest);

  // Compare at the wet particles more than 2 d below the ground and 2 d from the ends.
  const auto X = r.grid.h.get<Vec2>(geosph::field::ref_position);
  const auto x1 = r.grid.h.get<Vec2>(geosph::field::position), x2 = r.builtin.h.get<Vec2>(geosph::field::position);
  double dp = 0, dp_rms = 0, ds = 0, u_max = 0, du = 0;
  int n = 0, worst_p = -1, worst_s = -1;
  for (Index i = 0; i < r.grid.h.size(); ++i) {
    const double xi = double(X[i](0)), yi = double(X[i](1));
    // the face: the particles of the surface layer on the slope, their outward (x) displacement
    if (yi > 0 && yi > ground_line(xi) - 1.5 * d && xi > x_crest && xi < x_toe) {
      const double u1 = double(x1[i](0) - X[i](0)), u2 = double(x2[i](0) - X[i](0));
      u_max = std::max(u_max, std::abs(u1));
      du = std::max(du, std::abs(u1 - u2));
    }
    if (yi < 2 * d || yi > ground_line(xi) - 2 * d || xi < 2 * d || xi > L - 2 * d) continue;
    const double e = std::abs(r.grid.p[std::size_t(i)] - r.builtin.p[std::size_t(i)]);
    if (e > dp) dp = e, worst_p = int(i);
    dp_rms += e * e;
    ++n;
    const Mat2 dsig = r.grid.sigma[std::size_t(i)] - r.builtin.sigma[std::size_t(i)];
    const double es = std::max({std::abs(double(dsig(0, 0))), std::abs(double(dsig(1, 1))), std::abs(double(dsig(0, 1)))});
    if (es > ds) ds = es, worst_s = int(i);
  }
  dp_rms = std::sqrt(dp_rms / std::max(n, 1));
  const double drop_base = model->head_at(0.1, 0.0) - model->head_at(0.9, 0.0);
  std::printf("== slope: grid %d x %d nodes, %d SOR sweeps; %d particles, dt %.3g s, %d + %d steps a run; %d compared\n",
              model->nx(), model->ny(), model->sweeps(), r.particles, r.dt, stage, rest, n);
  if (worst_p >= 0)
    std::printf("     largest p difference at X = (%.3f, %.3f): grid model %.1f Pa, built-in %.1f Pa (rms over all %.1f Pa)\n",
                double(X[Index(worst_p)](0)), double(X[Index(worst_p)](1)), r.grid.p[std::size_t(worst_p)],
                r.builtin.p[std::size_t(worst_p)], dp_rms);
  if (worst_s >= 0) {
    const auto& a = r.grid.sigma[std::size_t(worst_s)];
    const auto& b = r.builtin.sigma[std::size_t(worst_s)];
    std::printf("     largest sigma' difference at X = (%.3f, %.3f): grid model (%.1f, %.1f, %.1f) Pa, built-in (%.1f, %.1f, %.1f) Pa\n",
                double(X[Index(worst_s)](0)), double(X[Index(worst_s)](1)), double(a(0, 0)), double(a(1, 1)), double(a(0, 1)),
                double(b(0, 0)), double(b(1, 1)), double(b(0, 1)));
  }
  std::printf("     face: largest outward displacement %.3g m (grid model), largest difference between the runs %.3g m\n", u_max, du);
  check(model->residual() <= 1e-10, "slope, grid model: SOR residual [m of head]", model->residual(), 0);
  check(drop_base > 0.5 * (H - h_toe), "slope, grid model: head drop along the base, x = 0.1 to 0.9 [m]", drop_base, 0.5 * (H - h_toe));
  check(n > 100, "slope: particles compared", n, 100);
  check(dp <= 0.02 * scale_p, "slope: p, grid model against built-in, max / (rho_w g H)", dp / scale_p, 0);
  check(ds <= 0.04 * scale_s, "slope: sigma', grid model against built-in, max component / (rho' g H)", ds / scale_s, 0);
  check(u_max > 0 && du <= 0.1 * u_max, "slope: face displacement, the runs' difference / the largest", u_max > 0 ? du / u_max : 1, 0);
}

}  // namespace

int main() {
  column();
  slope();
  if (failures) return 1;
  std::printf("external-seepage-cpp: OK\n");
  return 0;
}
