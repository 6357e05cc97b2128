// Closed-form strain-driven paths through the return mappings (validation.md V3), double.
//
// The material point is driven in principal space (the paths are coaxial, so log strains add):
// the axial strain is prescribed in small steps and the lateral strain increment is solved
// (secant iteration to 1e-12 relative) so that the lateral stress stays at its prescribed value.
//  (a) uniaxial tension, Rankine: the stress is capped at sigma_t; with linear softening the
//      curve follows tau = (sigma_t0 + H' eps)/(1 + H'/E), H' = sqrt(2/3) H (uniaxial stress, flow
//      only axial, so eps_p = sqrt(2/3) eps_p,axial) down to the residual strength.
//  (b) triaxial compression, Mohr-Coulomb, p0 in {50, 100, 200} kPa: elastic q = E |eps_ax|, peak
//      and plateau q = q_f = (2 p0 sin phi + 2 c cos phi) / (1 - sin phi) (left edge); with
//      softening q follows the same formula with c(eps_p).
//  (c) triaxial compression, Drucker-Prager: q_f = (eta p0 + xi c) / (1/sqrt3 - eta/3) for each
//      fit; the outer cone gives the MC value.
//  (d) plane strain compression (eps_zz fixed): associative MC and the plane-strain-fitted
//      associative DP both reach the MC limit q_f (the property the plane-strain fit is built on).
// q is compression positive: q = tau_lat - tau_ax.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "geosph/solid/constitutive/drucker_prager.hpp"
#include "geosph/solid/constitutive/mohr_coulomb.hpp"
#include "geosph/solid/constitutive/rankine.hpp"

namespace {

using namespace geosph;
using namespace geosph::solid;
const double kPi = 3.14159265358979323846;
double deg(double d) { return d * kPi / 180; }

/// One strain-driven material point. Index 2 is axial, index 0 lateral (stress prescribed);
/// index 1 is the second lateral (triaxial / uniaxial: same increment as index 0) or the
/// out-of-plane direction (plane strain: increment 0).
template <class Model>
struct Point {
  const Model& m;
  bool plane_strain;
  Vec3 eps_e;
  double eps_p = 0;
  ReturnResult last{};

  ReturnResult trial(double dlat, double dax) const {
    Vec3 e = eps_e;
    e(0) += dlat;
    e(1) += plane_strain ? 0.0 : dlat;
    e(2) += dax;
    return m(e, eps_p);
  }
  /// Step: axial increment dax, lateral increment solved for tau_0 = target. Returns false if
  /// the secant iteration did not converge.
  bool step(double dax, double target, double scale) {
    const double El = m.el.lambda(), G = m.el.G;
    double x0 = 0, r0 = trial(x0, dax).tau(0) - target;
    const double slope = plane_strain ? El + 2 * G : 2 * El + 2 * G;
    double x1 = -r0 / slope, r1 = trial(x1, dax).tau(0) - target;
    int it = 0;
    while (std::fabs(r1) > 1e-12 * scale && it++ < 60) {
      const double x2 = (r1 == r0) ? x1 : x1 - r1 * (x1 - x0) / (r1 - r0);
      x0 = x1, r0 = r1;
      x1 = x2, r1 = trial(x1, dax).tau(0) - target;
    }
    if (std::fabs(r1) > 1e-12 * scale) return false;
    last = trial(x1, dax);
    eps_e = last.eps_e;
    eps_p += last.deps_p;
    return true;
  }
};

TEST(ConstitutivePaths, UniaxialTensionRankine) {
  const Elastic el = Elastic::from_E_nu(5e10, 0.25);
  const double E = el.E(), st0 = 6e6;
  struct Case {
    double H, st_r;
  } cases[] = {{0, 0}, {-6e9, 0}, {-2e10, 1.5e6}, {4e9, 0}};
  for (const Case& k : cases) {
    const Rankine m = Rankine::make(el, st0, k.H, k.st_r);
    Point<Rankine> pt{m, false, Vec3::Zero()};
    const double de = 1e-6;
    double eps = 0, max_err = 0, max_ep_err = 0;
    int plastic = 0, floor_steps = 0;
    for (int n = 0; n < 2000; ++n) {
      eps += de;
      // axial is index 2; the laterals 0, 1 carry zero stress
      ASSERT_TRUE(pt.step(de, 0.0, st0));
      const double tau = pt.last.tau(2);
      const double Hq = std::sqrt(2.0 / 3.0) * k.H;
      double ref;
      if (eps * E <= st0) {
        ref = E * eps;  // elastic: uniaxial stress, tau = E eps (Hencky, log strain)
        EXPECT_EQ(pt.last.mode, ReturnMode::Elastic);
      } else {
        ref = std::max(k.st_r, (st0 + Hq * eps) / (1 + Hq / E));
        ++plastic;
        if (ref == k.st_r) ++floor_steps;
        EXPECT_EQ(pt.last.mode, ReturnMode::Smooth) << "uniaxial: only the axial plane";
        // eps_p = sqrt(2/3) * axial plastic strain = sqrt(2/3) (eps - tau/E)
        const double ep_ref = std::sqrt(2.0 / 3.0) * (eps - tau / E);
        max_ep_err = std::max(max_ep_err, std::fabs(pt.eps_p - ep_ref));
      }
      max_err = std::max(max_err, std::fabs(tau - ref) / st0);
      EXPECT_LE(std::fabs(pt.last.tau(0)), 1e-12 * st0);
      EXPECT_LE(std::fabs(pt.last.tau(1)), 1e-12 * st0);
    }
    std::printf("  Rankine uniaxial H = %g, sigma_r = %g: max |tau - closed form| / sigma_t = "
                "%.2e, max eps_p err %.2e (%d plastic steps, %d at the floor)\n",
                k.H, k.st_r, max_err, max_ep_err, plastic, floor_steps);
    EXPECT_LE(max_err, 1e-10);
    EXPECT_LE(max_ep_err, 1e-15);
    EXPECT_GT(plastic, 1000);
    if (k.st_r > 0) {
      EXPECT_GT(floor_steps, 100);
    }
  }
}

/// Triaxial compression from the isotropic state -p0: returns the peak q and checks the
/// plateau / softening curve through check(q, eps_p, mode).
template <class Model, class Check>
double triaxial(const Model& m, double p0, double scale, int steps, double dax, Check check,
                bool plane_strain = false) {
  // isotropic initial state -p0 (in plane strain the out-of-plane stress starts at -p0 too)
  Point<Model> pt{m, plane_strain, Vec3::Constant(-p0 / (3 * m.el.K))};
  double qmax = 0, eps = 0;
  for (int n = 0; n < steps; ++n) {
    eps += dax;
    if (!pt.step(dax, -p0, scale)) {
      ADD_FAILURE() << "lateral solve failed at step " << n;
      return 0;
    }
    const double q = pt.last.tau(0) - pt.last.tau(2);
    qmax = std::max(qmax, q);
    check(q, -eps, pt.eps_p, pt.last.mode);
  }
  return qmax;
}

TEST(ConstitutivePaths, TriaxialCompressionMohrCoulomb) {
  const Elastic el = Elastic::from_E_nu(2e7, 0.3);
  const double E = el.E(), c = 1e4, phi = deg(30), sf = std::sin(phi), cf = std::cos(phi);
  for (double psi : {0.0, deg(10), phi}) {
    const MohrCoulomb m = MohrCoulomb::make(el, c, phi, psi);
    for (double p0 : {5e4, 1e5, 2e5}) {
      const double qf = (2 * p0 * sf + 2 * c * cf) / (1 - sf);
      double max_el = 0, max_pl = 0;
      int plastic = 0;
      const double qmax = triaxial(
          m, p0, p0, 2500, -2e-5,
          [&](double q, double eax, double, int mode) {
            if (mode == ReturnMode::Elastic) {
              max_el = std::max(max_el, std::fabs(q - E * eax) / qf);
            } else {
              ++plastic;
              EXPECT_EQ(mode, ReturnMode::LeftEdge) << "triaxial compression: sigma_1 = sigma_2";
              max_pl = std::max(max_pl, std::fabs(q - qf) / qf);
            }
          });
      std::printf("  MC psi = %4.1f deg, p0 = %3.0f kPa: q_peak = %.9f kPa, q_f = %.9f kPa, rel "
                  "err %.1e; elastic branch err %.1e, plateau err %.1e\n",
                  psi * 180 / kPi, p0 / 1e3, qmax / 1e3, qf / 1e3, std::fabs(qmax - qf) / qf,
                  max_el, max_pl);
      EXPECT_NEAR(qmax, qf, 1e-6 * qf);
      EXPECT_LE(max_el, 1e-10);
      EXPECT_LE(max_pl, 1e-10);
      EXPECT_GT(plastic, 1000);
    }
  }
}

TEST(ConstitutivePaths, TriaxialCompressionMohrCoulombSoftening) {
  // c = max(c_r, c0 + H eps_p): on the left edge q = (2 p0 sin phi + 2 c(eps_p) cos phi) /
  // (1 - sin phi) at every plastic step, with eps_p the accumulated sqrt(2/3)|d eps_p|.
  const Elastic el = Elastic::from_E_nu(2e7, 0.3);
  const double c0 = 1e4, H = -2e5, c_r = 2e3, phi = deg(30), sf = std::sin(phi),
               cf = std::cos(phi);
  const MohrCoulomb m = MohrCoulomb::make(el, c0, phi, deg(5), H, c_r);
  for (double p0 : {5e4, 1e5, 2e5}) {
    double max_err = 0, last_ep = 0;
    triaxial(m, p0, p0, 4000, -2e-5, [&](double q, double, double ep, int mode) {
      if (mode == ReturnMode::Elastic) return;
      const double cc = std::max(c_r, c0 + H * ep);
      const double ref = (2 * p0 * sf + 2 * cc * cf) / (1 - sf);
      max_err = std::max(max_err, std::fabs(q - ref) / ref);
      last_ep = ep;
    });
    std::printf("  MC softening p0 = %3.0f kPa: max |q - q(c(eps_p))| / q = %.1e, final eps_p "
                "%.4f (floor reached at %.4f)\n",
                p0 / 1e3, max_err, last_ep, (c0 - c_r) / -H);
    EXPECT_LE(max_err, 1e-10);
    EXPECT_GT(last_ep, (c0 - c_r) / -H) << "the path must reach the residual cohesion";
  }
}

TEST(ConstitutivePaths, TriaxialCompressionDruckerPrager) {
  const Elastic el = Elastic::from_E_nu(2e7, 0.3);
  const double c = 1e4, phi = deg(30), sf = std::sin(phi), cf = std::cos(phi);
  for (DPFit fit : {DPFit::PlaneStrain, DPFit::OuterCone, DPFit::InnerCone}) {
    for (double psi : {0.0, deg(10)}) {
      const DruckerPrager m = DruckerPrager::from_mohr_coulomb(el, c, phi, psi, 0, 0, fit);
      for (double p0 : {5e4, 1e5, 2e5}) {
        const double qf = (m.eta * p0 + m.xi * c) / (1 / std::sqrt(3.0) - m.eta / 3);
        double max_pl = 0;
        const double qmax = triaxial(m, p0, p0, 2500, -2e-5,
                                     [&](double q, double, double, int mode) {
                                       if (mode == ReturnMode::Elastic) return;
                                       EXPECT_EQ(mode, ReturnMode::Smooth);
                                       max_pl = std::max(max_pl, std::fabs(q - qf) / qf);
                                     });
        EXPECT_NEAR(qmax, qf, 1e-6 * qf);
        EXPECT_LE(max_pl, 1e-10);
        if (fit == DPFit::OuterCone) {
          const double qmc = (2 * p0 * sf + 2 * c * cf) / (1 - sf);
          EXPECT_NEAR(qf, qmc, 1e-12 * qmc) << "outer cone = MC in triaxial compression";
        }
        if (psi == 0.0)
          std::printf("  DP fit %d p0 = %3.0f kPa: q_peak = %.9f kPa, closed form %.9f kPa, rel "
                      "err %.1e\n",
                      int(fit), p0 / 1e3, qmax / 1e3, qf / 1e3, std::fabs(qmax - qf) / qf);
      }
    }
  }
}

TEST(ConstitutivePaths, PlaneStrainLimitMohrCoulombAndPlaneStrainFit) {
  // Associative flow, eps_zz fixed: MC (main plane, sigma_zz intermediate) reaches q_f at
  // once; DP with the plane-strain fit approaches the same q_f as the out-of-plane plastic
  // strain rate dies out (sigma_zz settles).
  const Elastic el = Elastic::from_E_nu(2e7, 0.3);
  const double c = 1e4, phi = deg(30), sf = std::sin(phi), cf = std::cos(phi);
  const MohrCoulomb mc = MohrCoulomb::make(el, c, phi, phi);
  const DruckerPrager dp = DruckerPrager::from_mohr_coulomb(el, c, phi, phi);
  for (double p0 : {5e4, 1e5, 2e5}) {
    const double qf = (2 * p0 * sf + 2 * c * cf) / (1 - sf);
    double q_mc = 0, q_dp = 0;
    triaxial(
        mc, p0, p0, 5000, -2e-5, [&](double q, double, double, int) { q_mc = q; }, true);
    triaxial(
        dp, p0, p0, 5000, -2e-5, [&](double q, double, double, int) { q_dp = q; }, true);
    std::printf("  plane strain p0 = %3.0f kPa: q_f %.6f kPa, MC %.6f (err %.1e), DP plane-strain "
                "fit %.6f (err %.1e) at 10%% axial strain\n",
                p0 / 1e3, qf / 1e3, q_mc / 1e3, std::fabs(q_mc - qf) / qf, q_dp / 1e3,
                std::fabs(q_dp - qf) / qf);
    EXPECT_NEAR(q_mc, qf, 1e-10 * qf);
    EXPECT_NEAR(q_dp, qf, 1e-6 * qf);
  }
}

}  // namespace
