// The collision-stress update (solid/contact/collision_stress.hpp; method.md §5): contact yield
// through the material's return mapping, the tension cut-off after it, and the contact state a
// particle takes when it detaches. Every reference is a closed form: the Mohr–Coulomb yield
// function of the returned stress, and Hencky's tau = C : 1/2 ln B_e of the elastic state.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "geosph/solid/constitutive/constitutive.hpp"
#include "geosph/solid/contact/collision_stress.hpp"

using namespace geosph;
using namespace geosph::solid;

namespace {
const Elastic el = Elastic::from_E_nu(Real(1e7), Real(0.3));
const MohrCoulomb mc = MohrCoulomb::make(el, Real(1e4), Real(30 * M_PI / 180), Real(0));
// Stress resolution of a state stored as B_e or B_c (elastic.hpp: ~eps_machine K), with margin.
const Real tol = Real(100) * std::numeric_limits<Real>::epsilon() * el.K;

template <int D>
Vec3 principal(const Mat<D>& t, Real t_zz) {
  Eigen::SelfAdjointEigenSolver<Mat<D>> es(t);
  Vec3 p = Vec3::Zero();
  for (int k = 0; k < D; ++k) p[k] = es.eigenvalues()[k];
  if constexpr (D == 2) p[2] = t_zz;
  return p;
}

struct MaterialYield {
  Real eps_p = 0;
  Vec3 operator()(const Vec3& e) const { return Vec3(mc(e, eps_p).eps_e); }
};

/// A contact strained in compression and shear, one step of dt with the velocity gradient grad_v.
template <int D>
Mat<D> shear_and_squeeze() {
  Mat<D> g = Mat<D>::Zero();
  g(0, 0) = Real(-2e3);  // 2% axial shortening in 1e-5 s
  g(0, 1) = Real(4e3);   // and 4% shear
  return g;
}
}  // namespace

// Contact yield: the same trial contact strain gives a stress outside the Mohr–Coulomb surface
// without it (so the case tests something: f = 1.4e5 Pa) and on or inside it with it. Tolerance
// 100 eps K: the stress is read back from B_c = exp(2 eps), which resolves it to ~eps K
// (elastic.hpp); measured |f| = 3e-10 Pa. The cut-off after the return keeps it admissible:
// removing a positive principal stress lowers f.
template <int D>
void check_contact_yield() {
  const Mat<D> g = shear_and_squeeze<D>();
  const Real dt = Real(1e-5);
  const CollisionUpdate<D> cut_only = collision_stress_update<D>(Mat<D>::Identity(), Real(1), g, dt, el);
  const CollisionUpdate<D> yielded = collision_stress_update<D>(Mat<D>::Identity(), Real(1), g, dt, el, MaterialYield{});
  // The out-of-plane stress of the returned state, from its own strains (D = 2).
  auto tau_principal = [](const CollisionUpdate<D>& c) {
    if constexpr (D == 2) {
      Real t_zz = 0;
      const Mat<D> t = hencky_kirchhoff<Real>(c.Bc, c.Bc_zz, el, t_zz);
      EXPECT_LT((t - c.tau_c).norm(), tol) << "B_c and tau_c disagree";
      return principal<D>(t, t_zz);
    } else {
      const Mat<D> t = hencky_kirchhoff<Real>(c.Bc, el);
      EXPECT_LT((t - c.tau_c).norm(), tol) << "B_c and tau_c disagree";
      return principal<D>(t, 0);
    }
  };
  const Vec3 t_free = tau_principal(cut_only), t_held = tau_principal(yielded);
  EXPECT_GT(mc.yield(t_free, 0), Real(0.1) * mc.c.value(0)) << "the trial state is inside the surface: nothing tested";
  EXPECT_LE(mc.yield(t_held, 0), tol);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(t_free[k], 0) << "tension";
    EXPECT_LE(t_held[k], 0) << "tension";
  }
  // The return keeps compression: the contact still pushes.
  EXPECT_LT(t_held.minCoeff(), Real(-0.1) * mc.c.value(0));
}

// Detachment keeps the compression: a compressive elastic state becomes the same contact stress
// (Hencky's tau of B_e, to the stress resolution of B_e, tol), and a state with
// one tensile principal stress keeps its compressive ones and loses the tensile one.
template <int D>
void check_contact_state_at_detachment() {
  // Elastic state of sigma = (-50, -120, -80) kPa (zz last) rotated by 30 degrees in the plane.
  auto state = [](const Vec3& sigma, Mat<D>& Be, Real& Be_zz) {
    const Vec3 e = hencky_principal_strain<Real>(sigma, el);
    Mat<D> Q = Mat<D>::Identity();
    const Real a = Real(M_PI / 6);
    Q(0, 0) = std::cos(a), Q(0, 1) = -std::sin(a), Q(1, 0) = std::sin(a), Q(1, 1) = std::cos(a);
    Mat<D> Lam = Mat<D>::Zero();
    for (int k = 0; k < D; ++k) Lam(k, k) = std::exp(2 * e[k]);
    Be = Q * Lam * Q.transpose();
    Be_zz = std::exp(2 * e[2]);
  };
  Mat<D> Be;
  Real Be_zz;
  const Vec3 comp(Real(-5e4), Real(-1.2e5), Real(-8e4));
  state(comp, Be, Be_zz);
  const CollisionUpdate<D> c = contact_state_at_detachment<D>(Be, Be_zz, el);
  Mat<D> tau;
  if constexpr (D == 2) {
    Real t_zz;
    tau = hencky_kirchhoff<Real>(Be, Be_zz, el, t_zz);
    EXPECT_NEAR(c.Bc_zz, Be_zz, 1e-12);
  } else {
    tau = hencky_kirchhoff<Real>(Be, el);
  }
  EXPECT_LT((c.tau_c - tau).norm(), tol);
  const Vec3 p = principal<D>(c.tau_c, 0);
  EXPECT_NEAR(p.head<D>().minCoeff(), -1.2e5, tol);
  EXPECT_NEAR(p.head<D>().maxCoeff(), -5e4, tol);

  const Vec3 mixed(Real(2e4), Real(-1.2e5), Real(-8e4));  // tension along the first axis
  state(mixed, Be, Be_zz);
  const CollisionUpdate<D> m = contact_state_at_detachment<D>(Be, Be_zz, el);
  const Vec3 q = principal<D>(m.tau_c, 0);
  EXPECT_NEAR(q.head<D>().maxCoeff(), 0, tol) << "the tensile principal stress is removed";
  EXPECT_NEAR(q.head<D>().minCoeff(), -1.2e5, tol) << "the compressive one is kept";
  if constexpr (D == 3) { EXPECT_NEAR(m.tau_c(2, 2), -8e4, tol) << "the out-of-plane one is kept"; }
}

TEST(CollisionStress, ContactYieldKeepsTheContactOnTheSurface2D) { check_contact_yield<2>(); }
TEST(CollisionStress, ContactYieldKeepsTheContactOnTheSurface3D) { check_contact_yield<3>(); }
TEST(CollisionStress, DetachmentKeepsTheCompression2D) { check_contact_state_at_detachment<2>(); }
TEST(CollisionStress, DetachmentKeepsTheCompression3D) { check_contact_state_at_detachment<3>(); }
