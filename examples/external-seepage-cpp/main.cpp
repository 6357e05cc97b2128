// A seepage model of one's own, coupled to geosph's soil through the public interface
// (geosph/coupling/seepage.hpp, docs/api/seepage.md), checked against geosph's built-in u–w–p
// module on a column where both must give the same steady state.
//
// The model (GridHeadModel, what another group would bring): the steady groundwater head h on a
// finite-difference grid of its own over the column, div(k grad h) = 0 with h given on the base
// and the top rows and no flow through the sides, solved by SOR; the pore pressure at a particle
// is p = rho_w g (h - y), bilinear between grid nodes, with its gradient. It knows nothing of
// particles but their positions.
//
// The column: 0.3 m of soil (E = 50 MPa, nu = 0.3, rho_s = 2650, n = 0.4), d = 0.01 m, 4 particles
// wide, on two dry support rows held in y, x held everywhere (oedometric), gravity. Upward
// seepage: the base row's pressure raised by dp = rho_w g dh (dh = 0.1 m) above hydrostatic, the
// surface row at p = 0 (the built-in module's free surface is the top particle row, y = H - d/2;
// the grid model takes its heads at the same two rows). Steady state: p linear between the two
// rows; the skeleton is stress-free at its top, y = H, where the linear p extrapolates to
// p(H) < 0 (half a row above the surface row), and only grad p acts on it, so
// sigma'_yy(y) = -(rho_sat g (H - y) - (p(y) - p(H))): less compression than without seepage.
//
//   Run 1, the grid model through ExternalSeepage (skeleton mass rho_sat V0, f = -V grad p);
//   Run 2, the built-in module (UwpSeepage: the water a phase of its own, k = 1e-3 m/s, the base
//          row a pressure zone), on the same particles.
// Checks, each a stated tolerance:
//   - the grid model's head is linear between its two given rows to 1e-9 of dh (SOR converged;
//     one k, so the exact discrete solution is linear);
//   - run 2's pore pressure at mid-height against the linear steady profile: within 2% of rho_w g H
//     (the built-in's V6 accuracy, docs/fluid.md);
//   - sigma'_yy of the two runs, compared row pair by row pair below the two surface rows: within 2%
//     of rho' g H (the hydrostatic column is within 1% of its closed form in either model in the
//     in-tree tests, CouplingExternal.* and V6; measured here: 1.1%);
//   - sigma'_yy at mid-height of run 1 against the closed form: 1% of rho' g H (the package
//     consumer's mark for the hydrostatic column; measured here: 0.01%), and the closed form far
//     from the no-seepage value (17% of rho' g H, ten times the mark), so that the check sees the
//     seepage force.
// Prints "external-seepage-cpp: OK" (exit 0) or what failed (exit 1).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "geosph/core/math/tensor.hpp"
#include "geosph/core/particles/generate.hpp"
#include "geosph/coupling/coupled_stepper.hpp"
#include "geosph/coupling/seepage.hpp"
#include "geosph/fluid/water.hpp"
#include "geosph/solid/constitutive/constitutive.hpp"
#include "geosph/solid/constitutive/elastic_only.hpp"
#include "geosph/solid/tl/tl_solid.hpp"

using namespace geosph;

namespace {

int failures = 0;
void check(bool ok, const char* what, double got, double want) {
  std::printf("%-4s %-66s got %.6g want %.6g\n", ok ? "ok" : "FAIL", what, got, want);
  if (!ok) ++failures;
}

/// Steady head on a regular grid (nodes every `h` in x over [0, W], in y over [y0, y1]); the
/// heads are given on the rows y0 and y1, the sides have no flow (mirror nodes).
class GridHeadModel final : public coupling::PorePressureModel<2> {
 public:
  GridHeadModel(double W, double y0, double y1, double h_bottom, double h_top, double spacing, double rho_w, double g)
      : nx_(int(std::lround(W / spacing)) + 1), ny_(int(std::lround((y1 - y0) / spacing)) + 1), y0_(y0),
        dx_(W / (nx_ - 1)), dy_((y1 - y0) / (ny_ - 1)), rho_w_(rho_w), g_(g), h_(std::size_t(nx_ * ny_)) {
    for (int j = 0; j < ny_; ++j)
      for (int i = 0; i < nx_; ++i) at(i, j) = h_bottom + (h_top - h_bottom) * 0.3 * (j == ny_ - 1);  // a poor guess
    for (int i = 0; i < nx_; ++i) at(i, 0) = h_bottom, at(i, ny_ - 1) = h_top;
    // SOR for the 5-point Laplacian (one k: div(k grad h) = k lap h), Neumann sides by mirrors.
    const double w = 1.8, ax = 1 / (dx_ * dx_), ay = 1 / (dy_ * dy_);
    for (sweeps_ = 0; sweeps_ < 200000; ++sweeps_) {
      double change = 0;
      for (int j = 1; j < ny_ - 1; ++j)
        for (int i = 0; i < nx_; ++i) {
          const double l = at(i > 0 ? i - 1 : 1, j), r = at(i < nx_ - 1 ? i + 1 : nx_ - 2, j);
          const double gs = (ax * (l + r) + ay * (at(i, j - 1) + at(i, j + 1))) / (2 * ax + 2 * ay);
          const double d = w * (gs - at(i, j));
          at(i, j) += d;
          change = std::max(change, std::abs(d));
        }
      if (change < 1e-14 * std::max(1.0, std::abs(h_top - h_bottom))) break;
    }
  }
  Provides provides() const override { return Provides::pressure_and_gradient; }
  void evaluate(double, const std::vector<Vec2>& x, std::vector<Real>& p, std::vector<Vec2>& grad_p) override {
    for (std::size_t k = 0; k < x.size(); ++k) {
      // bilinear in the cell holding the point (clamped to the grid: the support rows below y0
      // and the surface row's neighbourhood above y1 take the edge cell's extension)
      const double X = double(x[k](0)), Y = double(x[k](1));
      const double fx = std::clamp(X / dx_, 0.0, double(nx_ - 1) - 1e-12), fy = (Y - y0_) / dy_;
      const int i = int(fx), j = std::clamp(int(std::floor(fy)), 0, ny_ - 2);
      const double s = fx - i, t = fy - j;  // t may lie outside [0, 1]: linear extension
      const double h00 = at(i, j), h10 = at(i + 1, j), h01 = at(i, j + 1), h11 = at(i + 1, j + 1);
      const double h = (1 - s) * (1 - t) * h00 + s * (1 - t) * h10 + (1 - s) * t * h01 + s * t * h11;
      const double dhdx = ((1 - t) * (h10 - h00) + t * (h11 - h01)) / dx_;
      const double dhdy = ((1 - s) * (h01 - h00) + s * (h11 - h10)) / dy_;
      p[k] = Real(rho_w_ * g_ * (h - Y));
      grad_p[k] = Vec2(Real(rho_w_ * g_ * dhdx), Real(rho_w_ * g_ * (dhdy - 1)));
    }
  }
  double head(int i, int j) const { return h_[std::size_t(j * nx_ + i)]; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int sweeps() const { return sweeps_; }

 private:
  double& at(int i, int j) { return h_[std::size_t(j * nx_ + i)]; }
  double at(int i, int j) const { return h_[std::size_t(j * nx_ + i)]; }
  int nx_, ny_;
  double y0_, dx_, dy_, rho_w_, g_;
  std::vector<double> h_;
  int sweeps_ = 0;
};

struct Column {
  double d = 0.01, H = 0.3, width = 0.04, E = 5e7, nu = 0.3, rho_s = 2650, n0 = 0.4, rho_w = 1000, g = 9.81;
  double dh = 0.1;  // base head above hydrostatic [m]
  double rho_sat() const { return (1 - n0) * rho_s + n0 * rho_w; }
  double y_bottom() const { return d / 2; }      // the base row (the built-in's pressure zone)
  double y_top() const { return H - d / 2; }     // the surface row (p = 0)
  double p_bottom() const { return rho_w * g * (y_top() - y_bottom() + dh); }
  /// The steady pore pressure: linear between the two rows.
  double p(double y) const { return p_bottom() * (y_top() - y) / (y_top() - y_bottom()); }
};

/// Particles of the column with the solid's and the water's fields, at the buoyant K0 stress.
ParticleSet<2> particles(const Column& c, double rho) {
  auto ps = generate_bodies<2>({{shapes::Box<2>{Vec2(0, Real(-2 * c.d)), Vec2(Real(c.width), Real(c.H))}, Real(rho), 0, "column"}},
                               Real(c.d));
  auto Be = ps.add<Mat2>(solid::field::elastic_left_cauchy_green);
  auto bzz = ps.add<Real>(solid::field::elastic_left_cauchy_green_zz);
  auto fixed = ps.add<Index>(solid::field::fixed);
  ps.add<Index>(solid::field::material);
  fluid::add_water_fields<2>(ps, Real(c.n0));
  auto wet = ps.get<Index>(fluid::field::wet);
  auto vw_fixed = ps.get<Index>(fluid::field::water_fixed);
  auto X = ps.get<Vec2>(geosph::field::ref_position);
  const auto el = solid::Elastic::from_E_nu(Real(c.E), Real(c.nu));
  for (Index i = 0; i < ps.size(); ++i) {
    const bool support = X[i](1) < 0;
    fixed[i] = support ? 3 : 1;  // x held everywhere, y on the supports
    vw_fixed[i] = 1;             // no water flow through the side walls
    wet[i] = support ? 0 : 1;
    const double syy = -(c.rho_sat() - c.rho_w) * c.g * (c.H - double(X[i](1))), sh = c.nu / (1 - c.nu) * syy;
    const Vec3 e = solid::hencky_principal_strain<Real>(Vec3(Real(sh), Real(syy), Real(sh)), el);
    Be[i] = Mat2::Zero();
    Be[i](0, 0) = std::exp(2 * e[0]), Be[i](1, 1) = std::exp(2 * e[1]);
    bzz[i] = std::exp(2 * e[2]);
  }
  return ps;
}

std::unique_ptr<solid::SolidStepper<2>> solid_of(const Column& c, const ParticleSet<2>& ps) {
  solid::SolidParams p;
  p.spacing = Real(c.d);
  p.gravity = Vec3(0, Real(-c.g), 0);
  return solid::make_tl_solid<2, exec::Serial>(ps, solid::ElasticOnly{solid::Elastic::from_E_nu(Real(c.E), Real(c.nu))}, p);
}

/// Row-pair means of sigma'_yy (Cauchy), pair k = rows k and k + 1 (the section at y = (k + 1) d).
std::vector<double> sigma_profile(const Column& c, solid::SolidStepper<2>& s) {
  const auto h = s.host_copy();
  const auto tau = h.get<Mat2>(solid::field::kirchhoff_stress);
  const auto F = h.get<Mat2>(solid::field::deformation_gradient);
  const auto X = h.get<Vec2>(geosph::field::ref_position);
  const int rows = int(std::lround(c.H / c.d));
  std::vector<double> sum(std::size_t(rows), 0.0), n(std::size_t(rows), 0.0), pair;
  for (Index i = 0; i < h.size(); ++i) {
    const int k = int(std::floor(double(X[i](1)) / c.d));
    if (k < 0 || k >= rows) continue;
    sum[std::size_t(k)] += double(tau[i](1, 1)) / double(math::det<2>(F[i]));
    n[std::size_t(k)] += 1;
  }
  for (int k = 0; k + 1 < rows; ++k)
    pair.push_back(0.5 * (sum[std::size_t(k)] / n[std::size_t(k)] + sum[std::size_t(k + 1)] / n[std::size_t(k + 1)]));
  return pair;
}

}  // namespace

int main() {
  const Column c;
  const int stage = 3000, rest = 2000;
  const double scale_p = c.rho_w * c.g * c.H, scale_s = (c.rho_sat() - c.rho_w) * c.g * c.H;

  // Run 1: the grid model, the skeleton carrying the water's mass (rho_sat V0).
  auto model = std::make_shared<GridHeadModel>(c.width, c.y_bottom(), c.y_top(), c.y_bottom() + c.p_bottom() / (c.rho_w * c.g),
                                               c.y_top(), c.d / 2, c.rho_w, c.g);
  double lin_err = 0;
  for (int j = 0; j < model->ny(); ++j)
    for (int i = 0; i < model->nx(); ++i) {
      const double y = c.y_bottom() + (c.y_top() - c.y_bottom()) * j / (model->ny() - 1);
      lin_err = std::max(lin_err, std::abs(model->head(i, j) - (y + c.p(y) / (c.rho_w * c.g))));
    }
  auto ps1 = particles(c, c.rho_sat());
  auto solid1 = solid_of(c, ps1);
  coupling::ExternalSeepage<2> seep1(solid1->particles(), model,
                                     fluid::make_pressure_force<2, exec::Serial>(solid1->particles(), Real(c.d), Real(1.99)));
  auto run1 = coupling::make_coupled_stepper<2, exec::Serial>(*solid1, &seep1);
  const Real dt = solid1->stable_dt(Real(0.3));
  run1->geostatic(stage, dt, Real(0.02));
  for (int k = 0; k < rest; ++k) run1->step(dt);
  const auto s1 = sigma_profile(c, *solid1);

  // Run 2: the built-in u–w-p module: grains' mass on the skeleton, the water a phase with k.
  auto ps2 = particles(c, (1 - c.n0) * c.rho_s);
  auto solid2 = solid_of(c, ps2);
  fluid::WaterParams<2> wp;
  wp.spacing = Real(c.d);
  wp.rho_w = Real(c.rho_w);
  wp.g_ref = Real(c.g);
  wp.gravity = Vec3(0, Real(-c.g), 0);
  wp.materials = {{Real(c.rho_s), Real(1e-3)}};
  fluid::PressureZone<2> base;  // the base row held at its steady pressure
  base.lo = Vec2(-1, 0);
  base.hi = Vec2(Real(1 + c.width), Real(c.d));
  base.table.count = 1;
  base.table.values[0] = Real(c.p_bottom());
  wp.zones = {base};
  auto water = fluid::make_pore_water<2, exec::Serial>(solid2->particles(), wp);
  coupling::UwpSeepage<2> seep2(*water);
  auto run2 = coupling::make_coupled_stepper<2, exec::Serial>(*solid2, &seep2);
  const Real dt2 = std::min(dt, solid2->stable_dt(Real(0.3)));
  run2->geostatic(stage, dt2, Real(0.02));
  for (int k = 0; k < rest; ++k) run2->step(dt2);
  const auto s2 = sigma_profile(c, *solid2);
  double p_mid = 0, y_mid = 0;
  {
    const auto h = solid2->host_copy();
    const auto p = h.get<Real>(fluid::field::pressure);
    const auto x = h.get<Vec2>(geosph::field::position);
    double best = 1e9;
    for (Index i = 0; i < h.size(); ++i)
      if (std::abs(double(x[i](1)) - c.H / 2) < best) best = std::abs(double(x[i](1)) - c.H / 2), p_mid = double(p[i]), y_mid = double(x[i](1));
  }

  // Compare.
  const int rows = int(std::lround(c.H / c.d)), mid = rows / 2 - 1;  // pair 14: the section at H/2
  double diff = 0;
  for (int k = 0; k + 1 < rows - 2; ++k) diff = std::max(diff, std::abs(s1[std::size_t(k)] - s2[std::size_t(k)]) / scale_s);
  const double y = (mid + 1) * c.d;
  const double want = -(c.rho_sat() * c.g * (c.H - y) - (c.p(y) - c.p(c.H))), hydro = -(c.rho_sat() - c.rho_w) * c.g * (c.H - y);
  std::printf("     grid %d x %d nodes, %d SOR sweeps; %d particles, dt %.3g s, %d + %d steps a run\n", model->nx(),
              model->ny(), model->sweeps(), int(solid1->particles().size()), double(dt), stage, rest);
  std::printf("     sigma'_yy at y = %.3f m: grid model %.1f Pa, built-in %.1f Pa, closed form %.1f Pa (no seepage: %.1f Pa)\n",
              y, s1[std::size_t(mid)], s2[std::size_t(mid)], want, hydro);
  check(lin_err <= 1e-9 * c.dh, "grid model: head linear between its given rows (|dh| error / dh)", lin_err / c.dh, 0);
  check(std::abs(p_mid - c.p(y_mid)) <= 0.02 * scale_p, "built-in: p at mid-height against the steady profile / (rho_w g H)",
        (p_mid - c.p(y_mid)) / scale_p, 0);
  check(diff <= 0.02, "sigma'_yy, grid model against built-in, row pairs / (rho' g H)", diff, 0);
  check(std::abs(s1[std::size_t(mid)] - want) <= 0.01 * scale_s, "grid model: sigma'_yy(H/2) against the closed form / (rho' g H)",
        (s1[std::size_t(mid)] - want) / scale_s, 0);
  check(std::abs(want - hydro) > 0.1 * scale_s, "the seepage force shows: closed form far from no seepage / (rho' g H)",
        (want - hydro) / scale_s, 0);
  if (failures) return 1;
  std::printf("external-seepage-cpp: OK\n");
  return 0;
}
