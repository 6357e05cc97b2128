// Triaxial compression at CI resolution (validation.md §C, issue 4; docs/cases/triaxial.md).
//
// Each test runs the geosph program on cases/triaxial/slice-2d-ci.toml (2D plane-strain slice,
// 50 mm x 100 mm, d = 2 mm, dt = 4e-6 s, cap at 0.1 m/s, confinement by the material's ambient
// pressure p_a = p0) by way of scripts/run_triaxial, which also runs scripts/triaxial_analysis.py on
// the outputs: that script is the one measurement code shared with the report's plots, and these
// tests assert on the JSON it writes. The material is the case file's (E = 10 MPa, nu = 0.3,
// c = 10 kPa, phi = 30 deg, psi = 0, Mohr-Coulomb, eps_limit = 0.1); every reference is a closed
// form evaluated with those inputs:
//   C1  plane strain at constant lateral stress: d sigma_yy / d eps_yy = E / (1 - nu^2)
//       (eps_zz = 0 gives sigma_zz = nu (sigma_xx + sigma_yy); with d sigma_xx = 0 Hooke's law
//       leaves d eps_yy = (1 - nu^2) d sigma_yy / E). 3D would be E.
//   C2  q_f = (2 p0 sin phi + 2 c cos phi) / (1 - sin phi): Mohr-Coulomb depends on the major and
//       minor principal stresses only, and sigma_zz = p0 + nu q stays intermediate, so the plane-
//       strain peak is the 3D one.
//   C3  shear band inclination between Roscoe's 45 + psi/2 = 45 deg and Coulomb's 45 + phi/2 = 60 deg.
//   C4  finite run to eps_a = 15%, kinetic energy small against the work of the cap; detached
//       particles in contact and none thrown out of the mass.
//
// Cost on the shared 2-core development machine: the three confining pressures to 15% 67-105 s
// (two runs at a time, one thread each), the rate test 27-34 s. Needs bash and /usr/bin/python3
// with numpy and h5py (Debian python3-numpy, python3-h5py); the tests fail, saying so, when they
// are missing.
#include <gtest/gtest.h>

#include "geosph_test/case_driver.hpp"
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "geosph_test/temp_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
const fs::path source = geosph_test::source_dir;
const fs::path program = geosph_test::geosph_program;

using geosph_test::shell;
using geosph_test::Shell;

/// Runs the listed confining pressures [kPa] with the driver; returns the analysis' rows, sorted by p0.
json run_triaxial(const fs::path& out, const std::string& p0s, const std::string& extra = "") {
  if (!geosph_test::case_tools_available()) return json::array();
  const std::string cmd = "OMP_WAIT_POLICY=passive " + (source / "scripts" / "run_triaxial").string() +
                          " --res ci --dim 2 --no-plots --jobs 2 --threads 1 --geosph " + program.string() +
                          " --out " + out.string() + " --p0 '" + p0s + "' " + extra;
  const Shell r = shell(cmd);
  if (r.code != 0) {
    ADD_FAILURE() << "run_triaxial failed (exit " << r.code << "):\n" << r.output;
    return json::array();
  }
  std::cout << r.output;
  std::ifstream in(out / "summary.json");
  return json::parse(in);
}

double q_f(double p0, double c, double phi_deg) {
  const double s = std::sin(phi_deg * M_PI / 180), co = std::cos(phi_deg * M_PI / 180);
  return (2 * p0 * s + 2 * c * co) / (1 - s);
}
}  // namespace

// C1, C2, C3 and C4 for p0 = 50, 100, 200 kPa, to eps_a = 15%.
TEST(TriaxialCI2D, SlopePeakBandAndStability) {
  geosph_test::TempDir dir;
  const json rows = run_triaxial(dir.path(), "50 100 200");
  ASSERT_EQ(rows.size(), 3u);
  const double p0s[] = {50e3, 100e3, 200e3};
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const json& r = rows[k];
    const std::string tag = "p0 = " + std::to_string(int(p0s[k] / 1e3)) + " kPa: ";
    ASSERT_EQ(r["status"], "completed") << tag << r["status"];
    // The inputs the references are evaluated with (a changed case file must change the docs).
    EXPECT_EQ(r["p0"].get<double>(), p0s[k]);
    EXPECT_EQ(r["p_a"].get<double>(), p0s[k]) << tag << "the case is confined by the ambient pressure";
    EXPECT_EQ(r["E"].get<double>(), 10e6);
    EXPECT_EQ(r["nu"].get<double>(), 0.3);
    const double qf = q_f(p0s[k], r["c"], r["phi"]);
    EXPECT_NEAR(r["q_f"].get<double>(), qf, 1e-6 * qf);

    // C1: least-squares slope of the period-averaged q(eps_a) between 10% and 50% of q_f against
    // E / (1 - nu^2) (plane strain), within 5% (validation.md). What can move it: the contact
    // layers at the cap and base, which eps_a (from the cap's displacement) includes, and the
    // top-area estimate; measured -1.2% to +2.1%.
    ASSERT_FALSE(r["C1"].is_null()) << tag << "no elastic segment to fit";
    const double slope_ref = 10e6 / (1 - 0.3 * 0.3);
    EXPECT_NEAR(r["C1"]["slope_ref"].get<double>(), slope_ref, 1e-6 * slope_ref);
    const double e1 = r["C1"]["error"];
    RecordProperty("C1_slope_error_p" + std::to_string(int(p0s[k] / 1e3)), std::to_string(e1));
    EXPECT_LT(std::abs(e1), 0.05) << tag << "C1: slope " << r["C1"]["slope"] << " Pa vs " << slope_ref;

    // C2: the first peak of the averaged q within 10% of the Mohr-Coulomb q_f (validation.md).
    // Measured within 1% for all three; the second, 3% bound guards that agreement (a wrong
    // confinement, area or return mapping moves the peak by more: 2 p0 ghosts instead of the
    // ambient pressure gave +9 to +19%, docs/cases/triaxial.md).
    ASSERT_FALSE(r["C2"]["first"].is_null()) << tag << "no peak";
    const double e2 = r["C2"]["error_first"];
    RecordProperty("C2_peak_error_p" + std::to_string(int(p0s[k] / 1e3)), std::to_string(e2));
    EXPECT_LT(std::abs(e2), 0.10) << tag << "C2: first peak " << r["C2"]["first"]["q"] << " Pa vs q_f " << qf;
    EXPECT_LT(std::abs(e2), 0.03) << tag << "C2: first peak " << r["C2"]["first"]["q"] << " Pa vs q_f " << qf;
    // The peak must come after the elastic stage, not be a start-up spike.
    EXPECT_GT(r["C2"]["first"]["eps_a"].get<double>(), 0.5 * qf / slope_ref) << tag;

    // C3: a band is found 0.5% past the first peak and its inclination from horizontal lies in
    // [45, 45 + phi/2] = [45, 60] deg (validation.md), widened by 3 deg: the Hough measurement
    // on a d = 2 mm lattice resolves a ~35 mm long band to about atan(2 / 35) = 3.3 deg.
    // Measured 46 to 48.5 deg (the X of two conjugate bands, docs/cases/triaxial.md).
    ASSERT_FALSE(r["C3"].is_null()) << tag;
    ASSERT_TRUE(r["C3"]["found"].get<bool>()) << tag << "C3: no shear band";
    const double incl = r["C3"]["inclination_deg"];
    RecordProperty("C3_inclination_p" + std::to_string(int(p0s[k] / 1e3)), std::to_string(incl));
    EXPECT_GE(incl, 45.0 - 3.0) << tag << "C3";
    EXPECT_LE(incl, 45.0 + 30.0 / 2 + 3.0) << tag << "C3";
    // the band carries a good share of the most strained particles (a diffuse field would not)
    EXPECT_GT(r["C3"]["fraction_on_band"].get<double>(), 0.25) << tag << "C3: no localised band";

    // C4 (stability part): the run reaches eps_a = 15% with every field finite, and the kinetic
    // energy never exceeds 10% of the work the cap has done. Reason: a quasi-static test turns
    // the cap's work into elastic and plastic energy; the start-up wave and the detachments put a
    // few percent into motion (measured 1.2% to 5.2%), while an instability creates energy (the
    // ghost-membrane runs of docs/cases/triaxial.md reached 1e6 times the cap's work).
    const json& c4 = r["C4"];
    EXPECT_TRUE(c4["finite"].get<bool>()) << tag;
    EXPECT_NEAR(c4["eps_end"].get<double>(), 0.15, 1e-6) << tag;
    EXPECT_GT(c4["cap_work"].get<double>(), 0.0) << tag;
    RecordProperty("C4_ke_over_work_p" + std::to_string(int(p0s[k] / 1e3)), std::to_string(c4["ke_max_over_work"].get<double>()));
    EXPECT_LT(c4["ke_max_over_work"].get<double>(), 0.10) << tag << "C4: kinetic energy " << c4["ke_max"]
                                                        << " J/m against the cap's work " << c4["cap_work"];

    // C4 (contact part): "detached particles stay in contact via collision stress"
    // (validation.md). At eps_a = 15% every detached particle has another sample particle within
    // 1.5 d (the collision stress' reach), no sample particle at all is isolated (none thrown out
    // of the mass) and none is past the cap or the base. Lateral displacement is not a pass mark:
    // the wedges of an X band slide out sideways by up to the cap's travel (15 mm at 15%, 7.5 d),
    // which is the mechanism, not a loss of contact; it is reported.
    // What holds the debris (docs/solid.md): the contact strain goes through the Mohr-Coulomb
    // return (debris has friction), a detaching particle starts its contact at its own stress,
    // detached particles carry their contact stress relative to the ambient pressure, and a TL
    // correction from a depleted T set is bounded. Without them (p0 = 100 kPa) 319 of 568
    // detached particles were in contact, 250 particles were isolated and 6 past the platens.
    EXPECT_GT(c4["detached"].get<int>(), 0) << tag << "nothing detached: the contact part checks nothing";
    EXPECT_GE(c4["detached_in_contact_fraction"].get<double>(), 0.99) << tag << c4["detached_in_contact"] << " of "
                                                                       << c4["detached"] << " detached in contact";
    EXPECT_EQ(c4["isolated"].get<int>(), 0) << tag;
    EXPECT_EQ(c4["past_platens"].get<int>(), 0) << tag;
    RecordProperty("C4_lateral_growth_mm_p" + std::to_string(int(p0s[k] / 1e3)),
                   std::to_string(1e3 * c4["lateral_growth_max"].get<double>()));
  }
  // The peaks rise with p0 (Mohr-Coulomb friction).
  EXPECT_LT(rows[0]["C2"]["first"]["q"].get<double>(), rows[1]["C2"]["first"]["q"].get<double>());
  EXPECT_LT(rows[1]["C2"]["first"]["q"].get<double>(), rows[2]["C2"]["first"]["q"].get<double>());
}

// The loading-rate choice (cap at 0.1 m/s): at half the speed, the first peak and the initial
// slope of p0 = 100 kPa agree within 2%. Reason: the model is rate independent, so a quasi-static
// test gives the same curve; a dynamic overshoot would grow with the speed. Measured: peak 0.996,
// slope 0.998 (0.05 over 0.1 m/s); 2% leaves room for the different sampling of the ringing.
TEST(TriaxialCI2D, PeakAndSlopeInsensitiveToCapSpeed) {
  geosph_test::TempDir dir;
  const json slow = run_triaxial(dir.path() / "v0.05", "100", "--speed 0.05 --eps-end 0.04");
  const json fast = run_triaxial(dir.path() / "v0.1", "100", "--speed 0.1 --eps-end 0.04");
  ASSERT_EQ(slow.size(), 1u);
  ASSERT_EQ(fast.size(), 1u);
  ASSERT_FALSE(slow[0]["C2"]["first"].is_null());
  ASSERT_FALSE(fast[0]["C2"]["first"].is_null());
  const double peak = slow[0]["C2"]["first"]["q"].get<double>() / fast[0]["C2"]["first"]["q"].get<double>();
  const double slope = slow[0]["C1"]["slope"].get<double>() / fast[0]["C1"]["slope"].get<double>();
  RecordProperty("rate_peak_0.05_over_0.1", std::to_string(peak));
  RecordProperty("rate_slope_0.05_over_0.1", std::to_string(slope));
  EXPECT_NEAR(peak, 1.0, 0.02);
  EXPECT_NEAR(slope, 1.0, 0.02);
}
