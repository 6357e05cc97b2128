// Uses geosph only through its installed headers and libraries, and checks what it computes
// against closed-form values. Built by CMake (find_package(GeoSPH)) and by pkg-config (geosph.pc);
// prints "geosph-consumer: OK" and exits 0 when every check passes, names the check otherwise.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>
#include <vector>

#include "geosph/core/particles/generate.hpp"
#include "geosph/core/versions.hpp"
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
}  // namespace

int main() {
  try {
    for (const auto& [lib, version] : dependency_versions())
      std::printf("built with %s %s\n", lib.c_str(), version.c_str());
    hencky_closed_form();
    tl_solid_stretch_and_momentum();
    poisson_solvers();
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
