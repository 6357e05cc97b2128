// Loading through a face that does not drain (issue 22; docs/fluid.md "Impermeable faces").
// A column (V7's: 1 m, E = 10 MPa, nu = 0.3, rho_s = 2650, n0 = 0.3, no gravity) drained only at
// its base (a p = 0 zone on the bottom wet row), loaded by 10 kPa on its top row of skeleton, the
// top an impermeable face that moves with the skeleton. Before the fix the top was a rigid wall
// bonded to the mixture and held the load by suction (p -> -q under it, diffusing down); now the
// pore water carries the load (+q, undrained) and consolidates towards the base as Terzaghi's
// series with the drainage length from the base zone to the top face.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "geosph_test/soil_column.hpp"
#include "geosph_test/terzaghi.hpp"

using namespace geosph;
using namespace soil_column;

namespace {

Spec column_spec() { return terzaghi::v7_spec(0.02); }

// k = 1e-4: b = dt n g / k = 2.1, and the consolidation (H^2 / c_v = 7 s) is 600 times slower than
// the column's elastic transit (12 ms), so the quasi-static series applies from T = 0.05 on (at
// k = 1e-3 the first 0.1 of T is within three transits and the column still rings).
constexpr double k = 1e-4;

double cv(const Spec& s) {
  const double M = s.E * (1 - s.nu) / ((1 + s.nu) * (1 - 2 * s.nu));
  return k * M / (s.rho_w * s.g);
}

enum class Top { impermeable, drained };

/// The column drained at its base, its top impermeable (the case under test) or drained too (the
/// reference for what the drained base and the approximate projection cost by themselves).
LoadedColumn make(Top top) {
  const Spec s = column_spec();
  auto wp = water_params<2>(s, k);
  wp.zones = {bottom_row_zone(s, 0, 0)};
  if (top == Top::drained) return make_loaded_column<exec::Serial>(s, -1e4, wp);
  wp.detect_surface = false;  // no drained surface anywhere; the top rows are sealed
  return make_loaded_column<exec::Serial>(s, -1e4, wp, s.H - 2 * s.d);
}

struct Profile {
  double l2 = 0;        // ||p - p_ref|| / ||p_ref|| over the wet rows below the loaded top row
  double U = 0, U_ref = 0;
  double upper_mean = 0;  // mean p / p0 over the upper half, loaded row excluded
};

/// Runs to T (drainage length Hd from the drained end) and compares with the series; z is measured
/// from the drained end (the base zone's centre, y = d/2) and, with both ends drained, by symmetry.
Profile run_to(LoadedColumn& c, double Hd, bool both, double T) {
  const Spec& s = c.s;
  const double t = T * Hd * Hd / cv(s);
  while (c.cs->time() + 0.5 * double(c.dt) < t) c.cs->step(c.dt);
  auto h = c.solid->host_copy();
  auto p = h.get<Real>(fluid::field::pressure);
  auto X = h.get<Vec<2>>(geosph::field::ref_position);
  auto wet = h.get<Index>(fluid::field::wet);
  double e2 = 0, r2 = 0, sp = 0, sr = 0, su = 0;
  int n = 0, nu = 0;
  for (Index i = 0; i < h.size(); ++i) {
    // The top row carries the load onto the pore water (and is the drained row with both ends
    // drained): it is left out, as V7 leaves its drained surface row out of U.
    if (!wet[i] || X[i][1] > s.H - s.d) continue;
    double z = double(X[i][1]) - s.d / 2;
    if (both && z > Hd) z = 2 * Hd - z;
    const double ref = c.p0 * terzaghi::series(std::max(z, 0.0), Hd, T);
    e2 += (p[i] - ref) * (p[i] - ref);
    r2 += ref * ref;
    sp += p[i];
    sr += ref;
    ++n;
    if (X[i][1] > s.H / 2) {
      su += p[i];
      ++nu;
    }
  }
  Profile r;
  r.l2 = std::sqrt(e2 / r2);
  r.U = 1 - sp / (n * c.p0);
  r.U_ref = 1 - sr / (n * c.p0);
  r.upper_mean = su / (nu * c.p0);
  std::printf("[ measured ] base-drained column, top %s, T = %.2f: L2 %.4f, U %.4f (series %.4f), upper-half p %.3f p0\n",
              both ? "drained" : "impermeable", T, r.l2, r.U, r.U_ref, r.upper_mean);
  return r;
}

// At loading the pore water takes the load: in the upper half, far from the drained base, the
// series gives p > 0.97 p0 at T = 0.05; the bonded-wall top gave p < 0 there and -q under the top.
// 10%: the column's first-transit overshoot is still in the profile at T = 0.05 (seen 1.02-1.08 p0).
TEST(CouplingImpermeableFace, TheLoadedTopIsCarriedByThePoreWater) {
  LoadedColumn c = make(Top::impermeable);
  const double Hd = c.s.H - c.s.d / 2;
  const Profile a = run_to(c, Hd, false, 0.05);
  EXPECT_GT(a.upper_mean, 0.9);
  EXPECT_LT(a.upper_mean, 1.1);
}

// Terzaghi at T = 0.1, 0.3, 0.5 (issue 22). Marks: U within V7's 0.03 of the series; the profile's
// L2 within 0.04 of what the same column drained at both ends gives at the same T (that column has
// no face: its error, 2.8-6.1% here, is the drained base's and the approximate projection's own;
// the face adds -0.5 to +3.7 points at T = 0.1, 0.3, 0.5).
TEST(CouplingImpermeableFace, TerzaghiDrainedAtTheBaseOnly) {
  LoadedColumn face = make(Top::impermeable);
  LoadedColumn both = make(Top::drained);
  const double Hd_face = face.s.H - face.s.d / 2;    // from the base zone to the top face
  const double Hd_both = (both.s.H - both.s.d) / 2;  // half the distance between the drained rows
  for (double T : {0.1, 0.3, 0.5}) {
    const Profile f = run_to(face, Hd_face, false, T);
    const Profile b = run_to(both, Hd_both, true, T);
    EXPECT_NEAR(f.U, f.U_ref, 0.03) << "T = " << T;
    EXPECT_LT(f.l2, b.l2 + 0.04) << "T = " << T;
  }
}

// Under gravity a column with an impermeable top and its bottom wet row held at the hydrostatic
// value stays hydrostatic and at rest (V6 with the face): the face row's closure shifts p by a
// few Pa (measured max |p - rho_w g (H - y)| = 0.30% of rho_w g H, |v| < 4e-7 m/s after 2000
// steps); 1% and 1e-5 m/s leave room for that offset, not for a face that drives a flow.
TEST(CouplingImpermeableFace, HydrostaticStateHoldsUnderAnImpermeableTop) {
  Spec s;
  s.d = 0.02;
  s.H = 0.4;
  s.initial_stress = 1;
  auto ps = make_particles<2>(s);
  auto sealed = ps.get<Index>(fluid::field::sealed);
  auto X = ps.get<Vec2>(geosph::field::ref_position);
  for (Index i = 0; i < ps.size(); ++i) sealed[i] = X[i][1] > s.H - 2 * s.d ? 1 : 0;
  auto solid = make_solid<2, exec::Serial>(ps, s);
  auto wp = water_params<2>(s, 1e-4);
  wp.detect_surface = false;
  wp.zones = {bottom_row_zone(s, s.rho_w * s.g * (s.H - s.d / 2), 0)};
  auto water = fluid::make_pore_water<2, exec::Serial>(solid->particles(), wp);
  coupling::UwpSeepage<2> seep(*water);
  auto cs = coupling::make_coupled_stepper<2, exec::Serial>(*solid, &seep);
  const Real dt = solid->stable_dt(Real(0.3));
  for (int n = 0; n < 2000; ++n) cs->step(dt);
  auto h = solid->host_copy();
  auto p = h.get<Real>(fluid::field::pressure);
  auto x = h.get<Vec2>(geosph::field::position);
  auto v = h.get<Vec2>(geosph::field::velocity);
  auto wet = h.get<Index>(fluid::field::wet);
  auto face = h.get<Index>(fluid::field::ppe_face);
  double emax = 0, vmax = 0;
  Index faces = 0;
  for (Index i = 0; i < h.size(); ++i) {
    if (!wet[i]) continue;
    emax = std::max(emax, std::abs(double(p[i]) - s.rho_w * s.g * (s.H - double(x[i][1]))));
    vmax = std::max(vmax, double(v[i].norm()));
    faces += face[i];
  }
  std::printf("[ measured ] hydrostatic column under an impermeable top: max |p - ref| %.2e rho_w g H, max |v| %.2e m/s, %lld face rows\n",
              emax / (s.rho_w * s.g * s.H), vmax, (long long)faces);
  EXPECT_EQ(faces, Index(s.width_cells));
  EXPECT_LT(emax, 0.01 * s.rho_w * s.g * s.H);
  EXPECT_LT(vmax, 1e-5);
}

}  // namespace
