// The TL solid: objectivity (V2), exact homogeneous stretch, momentum conservation of the
// pairwise force form, and the first longitudinal mode of a free bar (V5).
#include "geosph/solid/tl/tl_solid.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include <omp.h>

#include "geosph/core/exec/counters.hpp"
#include "geosph/core/kernel/cubic_spline.hpp"
#include "geosph/core/operators/corrected_gradient.hpp"
#include "geosph/core/particles/generate.hpp"
#include "geosph/solid/constitutive/constitutive.hpp"

using namespace geosph;
using namespace geosph::solid;

namespace {
constexpr double pi = 3.14159265358979323846;
const Elastic steel = Elastic::from_E_nu(Real(200e9), Real(0.3));

template <int D>
ParticleSet<D> block(int nx, int ny, int nz, double d, double rho) {
  Vec<D> hi;
  hi[0] = Real(nx * d);
  hi[1] = Real(ny * d);
  if constexpr (D == 3) hi[2] = Real(nz * d);
  return generate_bodies<D>({{shapes::Box<D>{Vec<D>::Zero(), hi}, Real(rho), 0, "block"}}, Real(d));
}

template <int D>
Mat<D> rotation(double theta) {
  Mat<D> R = Mat<D>::Identity();
  R(0, 0) = Real(std::cos(theta));
  R(0, 1) = Real(-std::sin(theta));
  R(1, 0) = Real(std::sin(theta));
  R(1, 1) = Real(std::cos(theta));
  return R;
}

template <int D>
void set_positions(SolidStepper<D>& s, const Mat<D>& A, const Vec<D>& c) {
  auto& ps = s.particles();
  auto X = ps.template get<Vec<D>>(geosph::field::ref_position);
  auto x = ps.template get<Vec<D>>(geosph::field::position);
  for (Index i = 0; i < ps.size(); ++i) x[i] = A * X[i] + c;
}

template <int D>
double max_stress(SolidStepper<D>& s) {
  auto& ps = s.particles();
  auto tau = ps.template get<Mat<D>>(solid::field::kirchhoff_stress);
  double m = 0;
  for (Index i = 0; i < ps.size(); ++i) m = std::max(m, double(tau[i].norm()));
  if constexpr (D == 2) {
    auto tzz = ps.template get<Real>(solid::field::kirchhoff_stress_zz);
    for (Index i = 0; i < ps.size(); ++i) m = std::max(m, std::abs(double(tzz[i])));
  }
  return m;
}

template <int D>
void check_rigid_rotation() {
  auto solid = make_tl_solid<D, exec::Serial>(block<D>(10, 6, 4, 0.01, 7800), ElasticOnly{steel}, {Real(0.01)});
  for (double deg : {10.0, 90.0, 180.0}) {
    // Reach the angle in 20 increments, as a rotating body would: B_e is pushed forward each time.
    for (int k = 1; k <= 20; ++k) {
      set_positions<D>(*solid, rotation<D>(deg * pi / 180 * k / 20), Vec<D>::Constant(Real(0.3)));
      solid->update_stress();
    }
    // validation.md V2: relative 1e-10 of the stiffness in double. A strain of 1e-10 is what
    // the patch-exact F leaves after 20 increments of round-off (~1e-15 each, amplified by L).
    EXPECT_LT(max_stress<D>(*solid), 1e-10 * double(steel.E())) << deg << " degrees";
  }
  EXPECT_EQ(solid->uncorrected_count(), 0);
}

template <int D>
void check_homogeneous_stretch() {
  // x = diag(1 + e, 1, 1) X: eps_xx = ln(1 + e), every particle, boundary included (corrected
  // gradients are exact for linear fields): tau_xx = (lambda + 2G) eps, tau_yy = lambda eps.
  auto solid = make_tl_solid<D, exec::Serial>(block<D>(10, 6, 4, 0.01, 7800), ElasticOnly{steel}, {Real(0.01)});
  Mat<D> A = Mat<D>::Identity();
  const double e = 1e-3;
  A(0, 0) = Real(1 + e);
  set_positions<D>(*solid, A, Vec<D>::Zero());
  solid->update_stress();
  const double eps = std::log1p(e), lam = steel.lambda(), G = steel.G;
  auto& ps = solid->particles();
  auto tau = ps.template get<Mat<D>>(solid::field::kirchhoff_stress);
  for (Index i = 0; i < ps.size(); ++i) {
    ASSERT_NEAR(tau[i](0, 0), (lam + 2 * G) * eps, 1e-9 * (lam + 2 * G) * eps) << i;
    ASSERT_NEAR(tau[i](1, 1), lam * eps, 1e-9 * (lam + 2 * G) * eps) << i;
    ASSERT_NEAR(tau[i](0, 1), 0.0, 1e-9 * (lam + 2 * G) * eps) << i;
  }
}

template <int D>
void check_momentum_conservation() {
  auto ps = block<D>(8, 5, 3, 0.01, 2000);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  auto v = ps.template get<Vec<D>>(geosph::field::velocity);
  for (Index i = 0; i < ps.size(); ++i)
    for (int k = 0; k < D; ++k) v[i][k] = Real(u(rng));
  SolidParams p{Real(0.01)};
  p.hourglass = Real(1.0);
  auto solid = make_tl_solid<D, exec::Serial>(ps, ElasticOnly{Elastic::from_E_nu(Real(1e7), Real(0.3))}, p);
  auto momentum = [&] {
    auto& s = solid->particles();
    auto m = s.template get<Real>(geosph::field::mass);
    auto vv = s.template get<Vec<D>>(geosph::field::velocity);
    Eigen::Matrix<double, D, 1> P = Eigen::Matrix<double, D, 1>::Zero();
    double scale = 0;
    for (Index i = 0; i < s.size(); ++i) {
      P += (m[i] * vv[i]).template cast<double>();
      scale += m[i] * vv[i].norm();
    }
    return std::make_pair(P, scale);
  };
  const auto [P0, scale] = momentum();
  const Real dt = solid->stable_dt(Real(0.3));
  for (int k = 0; k < 50; ++k) solid->step(dt);
  const auto [P1, s1] = momentum();
  // Pair forces are equal and opposite: the total changes only by round-off of the sums.
  EXPECT_LT((P1 - P0).norm(), 1e-12 * scale);
  EXPECT_GT(s1, 0.0);
}

/// The host's pairs-once force pass (SolidParams::pairs_once, tl_solid_impl.hpp) against the
/// gather every other path runs: the accelerations of one state, deformed (random x), moving
/// (random v, with the artificial viscosity on), with hourglass control and a few fully damaged
/// particles (joined pairs cut, contact pairs in their place), on the serial space (one block)
/// and on OpenMP threads (pairs across blocks). The two sum the same pair forces in another
/// order, so they agree to round-off of the sums: 1e-12 of the largest acceleration (double), where
/// a pair missed or counted twice changes a particle's by a pair's share, ~1e-2 of it.
/// With `weights`, the same for the T pairs' reference weights kept per T-list entry
/// (SolidParams::pair_weights) against evaluated by each pass, in both force passes: the
/// stress pass's F and the pair forces from the table must be those of the kernel, entry by
/// entry (a weight read from another entry moves a force by a pair's share).
/// With `atomic`, the pairs-once pass is the GPU's (atomic adds over each row's higher
/// neighbours, its rows partitioned by index: SolidParams::pairs_once_atomic_on_host), against
/// the gather in the same way; on threads the adds land in another order on every run.
template <int D, class Space>
void check_pairs_once_equals_the_gather(int threads, bool weights = false, bool atomic = false) {
  auto ps = block<D>(9, 7, D == 3 ? 5 : 0, 0.01, 2000);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  auto x = ps.template get<Vec<D>>(geosph::field::position);
  auto v = ps.template get<Vec<D>>(geosph::field::velocity);
  for (Index i = 0; i < ps.size(); ++i)
    for (int k = 0; k < D; ++k) {
      x[i][k] += Real(1e-4 * u(rng));
      v[i][k] = Real(u(rng));
    }
  SolidParams p{Real(0.01)};
  p.hourglass = Real(0.3);
  p.viscosity_alpha = Real(0.5);
  p.viscosity_beta = Real(0.5);
  p.eps_limit = Real(0.5);  // damage on: the cut pairs are skipped, contact pairs form
  const int keep_threads = omp_get_max_threads();
  omp_set_num_threads(threads);
  auto accelerations = [&](bool pairs_once, bool keep_weights = true) {
    p.pairs_once = pairs_once;
    p.pairs_once_atomic_on_host = atomic;
    p.pair_weights = keep_weights ? solid::PairWeightStorage::kept : solid::PairWeightStorage::evaluated;
    auto solid = make_tl_solid<D, Space>(ps, ElasticOnly{Elastic::from_E_nu(Real(1e7), Real(0.3))}, p);
    auto& s = solid->particles();
    auto damage = s.template get<Real>(solid::field::damage);
    for (Index i = 3; i < s.size(); i += 17) damage[i] = 1;
    solid->compute_acceleration(Real(1e-7));
    const auto a = s.template get<Vec<D>>(solid::field::acceleration);
    return std::vector<Vec<D>>(a.data(), a.data() + s.size());
  };
  // (weights: kept against evaluated, in the pairs-once pass and in the gather)
  const auto once = accelerations(true), gathered = weights ? accelerations(true, false) : accelerations(false);
  const auto gathered_kept = weights ? accelerations(false) : once;
  const auto gathered_evaluated = weights ? accelerations(false, false) : once;
  omp_set_num_threads(keep_threads);
  double scale = 0;
  for (const auto& a : gathered) scale = std::max(scale, double(a.norm()));
  ASSERT_GT(scale, 0.0);
  for (std::size_t i = 0; i < once.size(); ++i)
    EXPECT_LT((once[i] - gathered[i]).norm(), 1e-12 * scale) << "particle " << i << " of " << once.size();
  if (weights)
    for (std::size_t i = 0; i < once.size(); ++i)
      EXPECT_LT((gathered_kept[i] - gathered_evaluated[i]).norm(), 1e-12 * scale) << "gather, particle " << i;
}

/// First longitudinal mode of a free-free bar, nu = 0 so there is no lateral coupling:
/// c = sqrt(E / rho), T = 2 L / c. Returns the measured period over the analytic one.
double bar_period_ratio(int particles_along, double hourglass) {
  const double L = 0.4, d = L / particles_along, E = 1e9, rho = 1000, c = std::sqrt(E / rho);
  auto ps = generate_bodies<2>({{shapes::Box<2>{Vec2(0, 0), Vec2(Real(L), Real(4 * d))}, Real(rho), 0, "bar"}}, Real(d));
  auto v = ps.get<Vec2>(geosph::field::velocity);
  auto X = ps.get<Vec2>(geosph::field::ref_position);
  const double v0 = 1e-3 * c;  // strain amplitude 1e-3: linear regime
  for (Index i = 0; i < ps.size(); ++i) v[i] = Vec2(Real(v0 * std::cos(pi * X[i].x() / L)), 0);
  SolidParams p{Real(d)};
  p.hourglass = Real(hourglass);
  auto solid = make_tl_solid<2, exec::OpenMP>(ps, ElasticOnly{Elastic::from_E_nu(Real(E), Real(0))}, p);
  const double T = 2 * L / c;
  const Real dt = solid->stable_dt(Real(0.3));
  // Right-end displacement u(t) = A sin(2 pi t / T): find its second zero crossing (t = T).
  auto end_displacement = [&] {
    auto& s = solid->particles();
    auto x = s.get<Vec2>(geosph::field::position);
    auto XX = s.get<Vec2>(geosph::field::ref_position);
    double sum = 0;
    int n = 0;
    for (Index i = 0; i < s.size(); ++i)
      if (XX[i].x() > L - d) {
        sum += x[i].x() - XX[i].x();
        ++n;
      }
    return sum / n;
  };
  double t = 0, u_prev = end_displacement();
  int crossings = 0;
  while (t < 1.5 * T) {
    solid->step(dt);
    t += double(dt);
    const double u = end_displacement();
    if (t > 0.1 * T && ((u_prev < 0) != (u < 0))) {
      if (++crossings == 2) {
        const double t_cross = t - double(dt) * u / (u - u_prev);  // linear interpolation
        return t_cross / T;
      }
    }
    u_prev = u;
  }
  return 0;
}

}  // namespace

TEST(TLSolid, RigidRotationLeavesNoStress2D) { check_rigid_rotation<2>(); }
TEST(TLSolid, RigidRotationLeavesNoStress3D) { check_rigid_rotation<3>(); }
TEST(TLSolid, HomogeneousStretchIsExactEverywhere2D) { check_homogeneous_stretch<2>(); }
TEST(TLSolid, HomogeneousStretchIsExactEverywhere3D) { check_homogeneous_stretch<3>(); }
TEST(TLSolid, PairwiseForcesConserveMomentum2D) { check_momentum_conservation<2>(); }
TEST(TLSolid, PairwiseForcesConserveMomentum3D) { check_momentum_conservation<3>(); }
TEST(TLSolid, PairsOnceForcesEqualTheGather2D) {
  check_pairs_once_equals_the_gather<2, exec::Serial>(1);
  check_pairs_once_equals_the_gather<2, exec::OpenMP>(3);
}
TEST(TLSolid, PairsOnceForcesEqualTheGather3D) {
  check_pairs_once_equals_the_gather<3, exec::Serial>(1);
  check_pairs_once_equals_the_gather<3, exec::OpenMP>(4);
}
TEST(TLSolid, AtomicPairsOnceForcesEqualTheGather2D) {
  check_pairs_once_equals_the_gather<2, exec::Serial>(1, false, true);
  check_pairs_once_equals_the_gather<2, exec::OpenMP>(3, false, true);
}
TEST(TLSolid, AtomicPairsOnceForcesEqualTheGather3D) {
  check_pairs_once_equals_the_gather<3, exec::Serial>(1, false, true);
  check_pairs_once_equals_the_gather<3, exec::OpenMP>(4, false, true);
}
TEST(TLSolid, KeptPairWeightsEqualEvaluatedOnes2D) { check_pairs_once_equals_the_gather<2, exec::OpenMP>(3, true); }
TEST(TLSolid, KeptPairWeightsEqualEvaluatedOnes3D) { check_pairs_once_equals_the_gather<3, exec::OpenMP>(4, true); }

TEST(TLSolid, FreeBarPeriodWithinThreePercent) {
  // validation.md V5 at CI resolution (40 particles along the bar); the convergence table in
  // docs/solid.md comes from bench-free runs of the same function at 20, 40 and 80.
  const double r = bar_period_ratio(40, 0.1);
  EXPECT_NEAR(r, 1.0, 0.03) << "measured period / 2L/c";
}

TEST(TLSolid, FreeBarPeriodConvergesWithResolution) {
  // The period error must not grow as d falls (V5 "converging with d"); the values are printed
  // for the table in docs/solid.md.
  const double e20 = std::abs(bar_period_ratio(20, 0.1) - 1), e40 = std::abs(bar_period_ratio(40, 0.1) - 1),
               e80 = std::abs(bar_period_ratio(80, 0.1) - 1);
  std::printf("free bar period error: L/d=20 %.4f  40 %.4f  80 %.4f\n", e20, e40, e80);
  std::printf("without hourglass control: L/d=40 %.4f\n", std::abs(bar_period_ratio(40, 0.0) - 1));
  EXPECT_LE(e80, e20);
  EXPECT_LT(e80, 0.03);
}

TEST(TLSolid, KeptMomentsFollowADetachment) {
  // The stress pass keeps the T moments between steps and rebuilds a particle's only when its
  // joined set shrank (tl/detail/passes.hpp tl_gather). Detach one particle inside a block and compare
  // every particle's L with the inverse of its moment matrix summed here, directly from the
  // kernel over the particles still joined: a kept moment that missed the detachment would
  // differ by the pair it lost (an O(1e-2) change of L for a neighbour, against round-off).
  const double d = 0.01;
  auto ps = block<2>(12, 10, 0, d, 2000);
  SolidParams p{Real(d)};
  p.eps_limit = Real(0.5);  // damage on: the solid watches the joined sets
  auto solid = make_tl_solid<2, exec::Serial>(ps, ElasticOnly{Elastic::from_E_nu(Real(1e7), Real(0.3))}, p);
  auto& s = solid->particles();
  const auto X = s.get<Vec2>(geosph::field::ref_position);
  const auto V0 = s.get<Real>(geosph::field::ref_volume);
  Index cut = 0;  // the particle nearest the block's centre
  for (Index i = 0; i < s.size(); ++i)
    if ((X[i] - Vec2(0.06, 0.05)).norm() < (X[cut] - Vec2(0.06, 0.05)).norm()) cut = i;
  const auto w = CubicSpline<2>::from_spacing(Real(d), p.radius_factor);
  auto direct_L = [&](Index i, bool without_cut) {
    Mat2 M = Mat2::Zero();
    for (Index j = 0; j < s.size(); ++j) {
      if (j == i || (without_cut && j == cut)) continue;
      const Vec2 r = X[i] - X[j];
      if (r.norm() >= w.radius()) continue;
      M -= V0[j] * w.gradient(r) * r.transpose();
    }
    return Mat2(M.inverse());
  };
  const auto L = s.get<Mat2>(solid::field::correction);
  std::vector<Index> neighbours_of_cut;
  for (Index i = 0; i < s.size(); ++i) {
    ASSERT_LT((L[i] - direct_L(i, false)).norm(), 1e-9 * L[i].norm()) << "before the cut, particle " << i;
    if (i != cut && (X[i] - X[cut]).norm() < w.radius()) neighbours_of_cut.push_back(i);
  }
  ASSERT_GE(neighbours_of_cut.size(), 8u);
  s.get<Real>(solid::field::damage)[cut] = 1;
  solid->update_stress();
  for (Index i : neighbours_of_cut) {
    const Mat2 expected = direct_L(i, true);
    EXPECT_GT((expected - direct_L(i, false)).norm(), 1e-3 * expected.norm()) << "the cut must matter, particle " << i;
    EXPECT_LT((L[i] - expected).norm(), 1e-9 * expected.norm()) << "after the cut, particle " << i;
  }
}

TEST(TLSolid, AStepOfOneUndamagedBodyMakesNoHostRoundTrip) {
  // issue 20: no host synchronisation or copy inside the time loop except the reductions a step
  // needs, and a solid step of one body without damage needs none. Its passes: the T gather,
  // the constitutive update, the force pass, kick and drift (tl_solid_impl.hpp), each one kernel
  // on a GPU. A new pass or round trip in the step shows here first.
  auto solid = make_tl_solid<3, exec::Serial>(block<3>(6, 5, 4, 0.01, 2000), ElasticOnly{steel}, {Real(0.01)});
  const Real dt = solid->stable_dt(Real(0.3));
  const exec::CounterValues before = exec::counter_values();
  for (int k = 0; k < 10; ++k) solid->step(dt);
  const exec::CounterValues d = exec::counter_values() - before;
  EXPECT_EQ(d.host_results, 0);
  EXPECT_EQ(d.copies, 0);
  EXPECT_EQ(d.passes, 10 * 5);
  // The GPU's force pass (atomic pairs once) is three kernels: the forces zeroed, the pairs, then
  // contact, external forces and the division by the mass once every pair has landed.
  SolidParams atomic{Real(0.01)};
  atomic.pairs_once_atomic_on_host = true;
  auto gpu_like = make_tl_solid<3, exec::Serial>(block<3>(6, 5, 4, 0.01, 2000), ElasticOnly{steel}, atomic);
  const exec::CounterValues before_atomic = exec::counter_values();
  for (int k = 0; k < 10; ++k) gpu_like->step(dt);
  const exec::CounterValues da = exec::counter_values() - before_atomic;
  EXPECT_EQ(da.host_results, 0);
  EXPECT_EQ(da.copies, 0);
  EXPECT_EQ(da.passes, 10 * 7);
}

TEST(TLSolid, HourglassIgnoresTheStaleFOfAFailedCorrection) {
  // review-2026-12-20 item 4 (ii): an intact particle whose correction failed carries no stress
  // and keeps its last F. Its hourglass pairs must not use that F: here one particle hangs off a
  // block's corner with a single T neighbour (a rank-1 moment matrix), at rest with x = X. Its F
  // is set to 1.5 I, as left from an earlier deformation; a pair using it would see a separation
  // error of 0.5 |X_ij| and push. The accelerations must equal those with F = I to round-off.
  const double d = 0.01;
  auto box = [&](double x0, double y0, double x1, double y1) {
    return shapes::Box<2>{Vec2(Real(x0), Real(y0)), Vec2(Real(x1), Real(y1))};
  };
  // The hanging particle sits at (-0.35 d, -0.35 d): 1.2 d from the corner particle at
  // (0.5 d, 0.5 d), more than the kernel radius 1.99 d from every other one.
  auto ps = generate_bodies<2>({{box(0, 0, 8 * d, 6 * d), Real(2000), 0, "block"},
                                {box(-0.85 * d, -0.85 * d, 0.15 * d, 0.15 * d), Real(2000), 0, "block"}},
                               Real(d));
  const auto X0 = ps.get<Vec2>(geosph::field::ref_position);
  Index hanging = -1;
  for (Index i = 0; i < ps.size(); ++i)
    if (X0[i].x() < 0) hanging = i;
  ASSERT_GE(hanging, 0);
  ASSERT_NEAR(X0[hanging].x(), -0.35 * d, 1e-12);
  SolidParams p{Real(d)};
  p.hourglass = Real(1.0);
  auto acceleration = [&](Real stale) {
    auto solid = make_tl_solid<2, exec::Serial>(ps, ElasticOnly{Elastic::from_E_nu(Real(1e7), Real(0.3))}, p);
    auto& s = solid->particles();
    EXPECT_EQ(s.get<Index>(solid::field::corrected)[hanging], 0) << "the hanging particle's correction must fail";
    s.get<Mat2>(solid::field::deformation_gradient)[hanging] = stale * Mat2::Identity();
    solid->compute_acceleration(Real(1e-7));
    const auto a = s.get<Vec2>(solid::field::acceleration);
    return std::vector<Vec2>(a.data(), a.data() + s.size());
  };
  const auto a_current = acceleration(Real(1)), a_stale = acceleration(Real(1.5));
  // The scale a wrong pair would reach: alpha V0^2 W(1.2 d) E / R^2 * (0.5 R) / m, about 1e4 m/s^2
  // here; round-off of the at-rest block leaves < 1e-6 m/s^2.
  for (Index i = 0; i < ps.size(); ++i)
    EXPECT_LT((a_stale[i] - a_current[i]).norm(), 1e-3) << "particle " << i << (i == hanging ? " (hanging)" : "");
}
