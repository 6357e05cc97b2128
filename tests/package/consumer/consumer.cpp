// Uses geosph only through its installed headers and libraries, and checks what it computes
// against closed-form values. Built by CMake (find_package(GeoSPH)) and by pkg-config (geosph.pc);
// prints "geosph-consumer: OK" and exits 0 when every check passes, names the check otherwise.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "geosph/core/particles/generate.hpp"
#include "geosph/core/math/tensor.hpp"
#include "geosph/core/versions.hpp"
#include "geosph/coupling/coupled_stepper.hpp"
#include "geosph/coupling/seepage.hpp"
#include "geosph/fluid/water.hpp"
#include "geosph/linalg/poisson_solver.hpp"
#include "geosph/solid/constitutive/elastic.hpp"
#include "geosph/solid/constitutive/elastic_only.hpp"
#include "geosph/solid/tl/tl_solid.hpp"

using namespace geosph;

namespace {
int failures = 0;

void check(bool ok, const std::string& what, double got, double want) {
  std::printf("%-4s %-58s got %.12g want %.12g\n", ok ? "ok" : "FAIL", what.c_str(), got, want);
  if (!ok) ++failures;
}
void check_near(const std::string& what, double got, double want, double tol) {
  check(std::abs(got - want) <= tol, what, got, want);
}

const double tol_real = std::is_same_v<Real, float> ? 1e-5 : 1e-10;  // relative

// 1. Hencky elasticity (header-only): a rotated principal stretch B_e = Q diag(b) Q^T gives
//    tau = Q diag(lambda tr(eps) + 2 G eps_i) Q^T with eps_i = ln(b_i) / 2.
void hencky_closed_form() {
  const auto el = solid::Elastic::from_E_nu(Real(10e6), Real(0.25));
  check_near("Elastic::from_E_nu -> E()", el.E(), 10e6, 10e6 * tol_real);
  const double b[3] = {1.02, 0.99, 0.97}, th = 0.3;
  Mat3 Q = Mat3::Identity();
  Q(0, 0) = Real(std::cos(th)), Q(0, 1) = Real(-std::sin(th));
  Q(1, 0) = Real(std::sin(th)), Q(1, 1) = Real(std::cos(th));
  Mat3 D = Mat3::Zero();
  for (int i = 0; i < 3; ++i) D(i, i) = Real(b[i]);
  const Mat3 Be = Q * D * Q.transpose();
  const Mat3 tau = solid::hencky_kirchhoff(Be, el);
  double eps[3], tr = 0;
  for (int i = 0; i < 3; ++i) tr += eps[i] = 0.5 * std::log(b[i]);
  const double lam = double(el.K) - 2.0 / 3.0 * double(el.G);
  Mat3 Dt = Mat3::Zero();
  for (int i = 0; i < 3; ++i) Dt(i, i) = Real(lam * tr + 2 * double(el.G) * eps[i]);
  const Mat3 want = Q * Dt * Q.transpose();
  const double scale = (lam + 2 * double(el.G)) * 0.05;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      check_near("hencky_kirchhoff tau(" + std::to_string(i) + "," + std::to_string(j) + ")",
                 tau(i, j), want(i, j), 100 * tol_real * scale);
}

// 2. TL solid (geosph_solid, geosph_core): a homogeneous stretch x = A X of a plane-strain block
//    gives tau_xx = (lambda + 2G) ln(1 + e), tau_yy = lambda ln(1 + e) at every particle; a free
//    block with random velocities keeps its momentum (pairwise forces) over 20 steps.
ParticleSet<2> block() {
  const Real d = Real(0.01);
  return generate_bodies<2>({{shapes::Box<2>{Vec2::Zero(), Vec2(Real(8 * d), Real(5 * d))}, Real(2000), 0, "block"}}, d);
}

void tl_solid_stretch_and_momentum() {
  const auto el = solid::Elastic::from_E_nu(Real(10e6), Real(0.3));
  solid::SolidParams p;
  p.spacing = Real(0.01);
  {
    auto s = solid::make_tl_solid<2, exec::Serial>(block(), solid::ElasticOnly{el}, p);
    const double e = 1e-3;
    auto& ps = s->particles();
    auto X = ps.get<Vec2>(field::ref_position);
    auto x = ps.get<Vec2>(field::position);
    for (Index i = 0; i < ps.size(); ++i) x[i] = Vec2(Real((1 + e) * X[i](0)), X[i](1));
    s->update_stress();
    auto tau = ps.get<Mat2>(solid::field::kirchhoff_stress);
    const double eps = std::log1p(e), lam = el.lambda(), G = el.G, ref = (lam + 2 * G) * eps;
    double err_xx = 0, err_yy = 0;
    for (Index i = 0; i < ps.size(); ++i) {
      err_xx = std::max(err_xx, std::abs(tau[i](0, 0) - ref));
      err_yy = std::max(err_yy, std::abs(tau[i](1, 1) - lam * eps));
    }
    check(ps.size() == 40, "particles of the 8 x 5 block", ps.size(), 40);
    check_near("stretch: max |tau_xx - (lambda+2G) ln(1+e)|", err_xx, 0, 1e3 * tol_real * ref);
    check_near("stretch: max |tau_yy - lambda ln(1+e)|", err_yy, 0, 1e3 * tol_real * ref);
  }
  {
    auto ps = block();
    auto v = ps.get<Vec2>(field::velocity);
    for (Index i = 0; i < ps.size(); ++i)  // deterministic "random" field
      v[i] = Vec2(Real(std::sin(1.7 * i + 0.3)), Real(std::cos(2.3 * i)));
    auto s = solid::make_tl_solid<2, exec::Serial>(ps, solid::ElasticOnly{el}, p);
    const Vec2 P0 = s->momentum();
    double scale = 0;
    auto m = ps.get<Real>(field::mass);
    for (Index i = 0; i < ps.size(); ++i) scale += double(m[i]) * double(v[i].norm());
    const Real dt = s->stable_dt(Real(0.3));
    for (int k = 0; k < 20; ++k) s->step(dt);
    const Vec2 P1 = s->momentum();
    check(s->kinetic_energy() > 0, "free block: kinetic energy after 20 steps > 0", s->kinetic_energy(), 0);
    check_near("free block: momentum x after 20 steps", P1(0), P0(0), 100 * tol_real * scale);
    check_near("free block: momentum y after 20 steps", P1(1), P0(1), 100 * tol_real * scale);
  }
}

// 3. linalg: the 1D Dirichlet Laplacian tridiag(-1, 2, -1) with b = A x* for x*_i = sin(i): every
//    backend of this build returns x*.
void poisson_solvers() {
  const Index n = 50;
  linalg::CsrMatrix A;
  A.rows = linalg::RowPartition::serial(n);
  const auto host = exec::MemorySpace::host;
  A.row_ids = exec::Array<linalg::GlobalIndex>(host, n);
  A.row_nnz = exec::Array<Index>(host, n);
  A.offsets = exec::Array<Index>(host, n + 1);
  A.cols = exec::Array<linalg::GlobalIndex>(host, 3 * n);
  A.values = exec::Array<Real>(host, 3 * n);
  exec::Array<Real> xs(host, n), b(host, n);
  for (Index i = 0; i < n; ++i) xs.host(i) = Real(std::sin(double(i)));
  Index k = 0;
  for (Index i = 0; i < n; ++i) {
    A.row_ids.host(i) = i;
    A.offsets.host(i) = k;
    double bi = 0;
    for (Index j = i - 1; j <= i + 1; ++j) {
      if (j < 0 || j >= n) continue;
      const Real a = j == i ? Real(2) : Real(-1);
      A.cols.host(k) = j;
      A.values.host(k++) = a;
      bi += double(a) * double(xs.host(j));
    }
    A.row_nnz.host(i) = k - A.offsets.host(i);
    b.host(i) = Real(bi);
  }
  A.offsets.host(n) = k;
  A.nnz = k;
  linalg::validate(A);
  const auto names = linalg::available_poisson_solvers();
  check(!names.empty() && linalg::poisson_solver_available("eigen-cg"), "eigen-cg among the solvers",
        double(names.size()), 1);
  for (const auto& name : names) {
    if (name == "hypre" && linalg::hypre_has_device()) continue;  // needs a GPU
    linalg::SolverOptions o;
    o.rtol = std::is_same_v<Real, float> ? 1e-6 : 1e-12;
    auto s = linalg::make_poisson_solver(name, o);
    s->set_matrix(A);
    exec::Array<Real> x(host, n);
    const auto r = s->solve(b, x);
    double err = 0;
    for (Index i = 0; i < n; ++i) err = std::max(err, std::abs(double(x.host(i)) - double(xs.host(i))));
    check(r.converged, name + ": converged", r.iterations, 0);
    check_near(name + ": max |x - x*|", err, 0, std::is_same_v<Real, float> ? 1e-2 : 1e-7);
  }
}

// 4. An external seepage model (geosph/coupling/seepage.hpp), written here as another group would
//    write theirs: hydrostatic pore water p = rho_w g (H - y), grad p = (0, -rho_w g), on a
//    saturated 2D column (oedometric: x held everywhere; two dry support rows below y = 0, held
//    in y), particle mass = the saturated mass rho_sat V0 (the water moves with the skeleton,
//    docs/coupling.md). ExternalSeepage turns p into f_ext = -V grad p, the coupled stepper runs
//    a damped geostatic stage from zero stress, then 1000 free steps. At rest the skeleton must
//    carry the buoyant weight, sigma'_yy = -(rho_sat - rho_w) g depth, not the total weight
//    -rho_sat g depth (the two differ by rho_w g depth, ~50% of rho' g H at mid-depth).
class HydrostaticPorePressure final : public coupling::PorePressureModel<2> {
 public:
  HydrostaticPorePressure(double H, double rho_w, double g) : H_(H), rho_w_(rho_w), g_(g) {}
  Provides provides() const override { return Provides::pressure_and_gradient; }
  void evaluate(double /*t*/, const std::vector<Vec2>& x, std::vector<Real>& p, std::vector<Vec2>& grad_p) override {
    ++calls;
    for (std::size_t i = 0; i < x.size(); ++i) {
      p[i] = Real(rho_w_ * g_ * (H_ - double(x[i](1))));
      grad_p[i] = Vec2(0, Real(-rho_w_ * g_));
    }
  }
  int calls = 0;

 private:
  double H_, rho_w_, g_;
};

void external_seepage_column() {
  const double d = 0.01, H = 0.3, width = 4 * d, E = 5e7, nu = 0.3;
  const double rho_s = 2650, n0 = 0.4, rho_w = 1000, g = 9.81;
  const double rho_sat = (1 - n0) * rho_s + n0 * rho_w, rho_b = rho_sat - rho_w;  // 1990, 990
  const int stage = 3000, rest = 1000;

  // Particles (core), saturated mass, water fields (fluid), supports, then the solid.
  auto ps = generate_bodies<2>({{shapes::Box<2>{Vec2(0, Real(-2 * d)), Vec2(Real(width), Real(H))}, Real(rho_sat), 0, "column"}},
                               Real(d));
  fluid::add_water_fields<2>(ps, Real(n0));  // wet = 1, n = n0, p = 0, v_w = 0
  auto fixed = ps.add<Index>(solid::field::fixed);
  auto wet = ps.get<Index>(fluid::field::wet);
  auto X0 = ps.get<Vec2>(geosph::field::ref_position);
  for (Index i = 0; i < ps.size(); ++i) {
    fixed[i] = 1;           // bit 0: v_x held (lateral walls)
    if (X0[i](1) < 0) {     // support rows: v_y held too, dry
      fixed[i] |= 2;
      wet[i] = 0;
    }
  }
  solid::SolidParams sp;
  sp.spacing = Real(d);
  sp.gravity = Vec3(0, Real(-g), 0);
  auto solid = solid::make_tl_solid<2, exec::Serial>(ps, solid::ElasticOnly{solid::Elastic::from_E_nu(Real(E), Real(nu))}, sp);

  // The external model, coupled: ExternalSeepage on the solid's particles, then the stepper.
  auto& particles = solid->particles();
  auto model = std::make_shared<HydrostaticPorePressure>(H, rho_w, g);
  coupling::ExternalSeepage<2> seepage(particles, model, fluid::make_pressure_force<2, exec::Serial>(particles, Real(d), Real(1.99)));
  auto stepper = coupling::make_coupled_stepper<2, exec::Serial>(*solid, &seepage);
  const Real dt = solid->stable_dt(Real(0.3));
  stepper->geostatic(stage, dt, Real(0.02));  // dynamic relaxation, then v = 0
  for (int k = 0; k < rest; ++k) stepper->step(dt);

  auto h = solid->host_copy();
  auto tau = h.get<Mat2>(solid::field::kirchhoff_stress);
  auto F = h.get<Mat2>(solid::field::deformation_gradient);
  auto X = h.get<Vec2>(geosph::field::ref_position);
  auto x = h.get<Vec2>(geosph::field::position);
  auto v = h.get<Vec2>(geosph::field::velocity);
  auto p = h.get<Real>(fluid::field::pressure);
  const int rows = int(std::lround(H / d));
  std::vector<double> sum(std::size_t(rows), 0.0), cnt(std::size_t(rows), 0.0);
  double vmax = 0, p_err = 0;
  for (Index i = 0; i < h.size(); ++i) {
    vmax = std::max(vmax, double(v[i].norm()));
    p_err = std::max(p_err, std::abs(double(p[i]) - rho_w * g * (H - double(x[i](1)))));
    const int k = int(std::floor(double(X[i](1)) / d));
    if (k < 0 || k >= rows) continue;
    sum[std::size_t(k)] += double(tau[i](1, 1)) / double(math::det<2>(F[i]));  // Cauchy sigma'_yy
    cnt[std::size_t(k)] += 1;
  }
  // Mean of two adjacent rows = the stress carried across the section between them (it cancels
  // the odd-even pattern the solid settles into next to its fixed supports). Rows k, k + 1 meet
  // at y = (k + 1) d: depth H - (k + 1) d. The two top rows (truncated kernel) are left out of
  // the profile.
  auto pair_mean = [&](int k) {
    return 0.5 * (sum[std::size_t(k)] / cnt[std::size_t(k)] + sum[std::size_t(k + 1)] / cnt[std::size_t(k + 1)]);
  };
  const double scale = rho_b * g * H;  // rho' g H, the buoyant stress at the base
  const int mid = rows / 2 - 1;        // rows 14, 15: depth H / 2
  const double depth_mid = H - (mid + 1) * d;
  const double s_mid = pair_mean(mid), want_mid = -rho_b * g * depth_mid, total_mid = -rho_sat * g * depth_mid;
  double profile_err = 0;
  for (int k = 0; k + 1 < rows - 2; ++k)
    profile_err = std::max(profile_err, std::abs(pair_mean(k) - (-rho_b * g * (H - (k + 1) * d))) / scale);
  // Tolerances from the in-tree test of the same column (CouplingExternal.*, docs/coupling.md
  // "Measured"): its row-pair profile is within 0.97% of rho' g H of the buoyant stress (bounded
  // there at 2%), the error set by the boundaries, not the coupling: the truncated kernel at the
  // free top (about half a row's weight, d / 2H = 1.7%) and the supports' odd-even pattern. The
  // mid-depth pair is one of that profile's pairs, 14 rows from either boundary: 1% (the measured
  // profile maximum) for it, 2% for the whole profile. The total weight lies 50% of rho' g H away
  // at mid-depth, so the checks tell the two apart.
  const double tol_mid = 0.01, tol = 0.02;
  std::printf("     external seepage column: %d particles, dt %.3g s, %d + %d steps; sigma'_yy(H/2) %.1f Pa "
              "(buoyant %.1f, total %.1f); profile error %.4f of rho' g H\n",
              int(h.size()), double(dt), stage, rest, s_mid, want_mid, total_mid, profile_err);
  check(model->calls == stage + rest, "seepage: model evaluated once per step", model->calls, stage + rest);
  // p was evaluated at the start of the last step; its drift has moved x by at most vmax dt since.
  check_near("seepage: max |p - rho_w g (H - y)| on the particles", p_err, 0,
             rho_w * g * (vmax * double(dt) + 100 * tol_real * H));
  check_near("seepage: sigma'_yy at H/2 / (rho' g H)", s_mid / scale, want_mid / scale, tol_mid);
  check(std::abs(s_mid - total_mid) > 10 * tol * scale, "seepage: sigma'_yy at H/2 far from the total weight",
        s_mid / scale, total_mid / scale);
  check_near("seepage: row-pair profile max |sigma'_yy - buoyant| / (rho' g H)", profile_err, 0, tol);
  // At rest: after `rest` free steps the speeds are below 1% of a free fall's g t over them.
  check_near("seepage: max |v| after the rest steps / (g t_rest)", vmax / (g * rest * double(dt)), 0, 0.01);
}
}  // namespace

int main() {
  try {
    for (const auto& [lib, version] : dependency_versions())
      std::printf("built with %s %s\n", lib.c_str(), version.c_str());
    hencky_closed_form();
    tl_solid_stretch_and_momentum();
    poisson_solvers();
    external_seepage_column();
  } catch (const std::exception& e) {
    std::printf("FAIL exception: %s\n", e.what());
    return 2;
  }
  if (failures) {
    std::printf("geosph-consumer: %d check(s) FAILED\n", failures);
    return 1;
  }
  std::printf("geosph-consumer: OK\n");
  return 0;
}
