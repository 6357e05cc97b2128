// Brazilian disc and ring tests at CI resolution (validation.md §B, issue 4; docs/cases/brazilian.md).
//
// Each test runs the geosph program on cases/brazilian/ring-2d-ci.toml (2D plane strain, d = 1 mm,
// plates closing at 0.1 m/s; r/R set through --set) by way of scripts/run_brazilian_rings, which
// also runs scripts/brazilian_analysis.py on the outputs: that script is the one measurement code
// shared with the report's plots, and this test asserts on the JSON it writes. The material is the
// case file's (E = 50 GPa, nu = 0.25, sigma_t = 6 MPa, Rankine, eps_limit = 1e-4); every reference
// value is a closed-form formula evaluated with those inputs.
//
// Cost on the 2-core development machine, unloaded: disc ~8 s, six rings ~45 s, rate study ~40 s.
// Needs bash and /usr/bin/python3 with numpy and h5py (Debian python3-numpy, python3-h5py); the
// tests fail, saying so, when they are missing.
#include <gtest/gtest.h>

#include "geosph_test/case_driver.hpp"
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "geosph_test/temp_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
const fs::path source = geosph_test::source_dir;
const fs::path program = geosph_test::geosph_program;
constexpr double sigma_t_documented = 6e6;  // ring-2d-ci.toml, material.tensile_strength (docs)

using geosph_test::shell;
using geosph_test::Shell;

/// Runs the listed hole ratios with the driver and returns the analysis' rows (one per run).
json run_rings(const fs::path& out, const std::string& ratios, const std::string& extra = "") {
  if (!geosph_test::case_tools_available()) return json::array();
  // Passive OpenMP waiting: spinning barriers make a shared CI host many times slower.
  const std::string cmd = "OMP_WAIT_POLICY=passive " + (source / "scripts" / "run_brazilian_rings").string() +
                          " --res ci --dim 2 --no-plots --geosph " + program.string() + " --out " + out.string() +
                          " --ratios '" + ratios + "' " + extra;
  const Shell r = shell(cmd);
  if (r.code != 0) {
    ADD_FAILURE() << "run_brazilian_rings failed (exit " << r.code << "):\n" << r.output;
    return json::array();
  }
  std::cout << r.output;
  std::ifstream in(out / "summary.json");
  return json::parse(in);
}

void expect_completed(const json& rows) {
  for (const auto& q : rows) EXPECT_EQ(q["status"], "completed") << q["name"];
}
}  // namespace

// B1 and B2 on the disc (r/R = 0).
TEST(BrazilianCI2D, DiscTensileStrengthAndElasticCentreStress) {
  geosph_test::TempDir dir;
  const json rows = run_rings(dir.path(), "0");
  ASSERT_EQ(rows.size(), 1u);
  const json& disc = rows[0];
  expect_completed(rows);
  ASSERT_TRUE(disc["failed"].get<bool>()) << "the disc never failed (no drop of the load after the peak)";

  // B1: sigma_t = P / (pi R t) within 15% of the input (validation.md's mark). The formula is the
  // tension at the centre of a disc under two point loads; the simulation fails when the Rankine
  // cut-off and eps_limit are reached over a band of particles near the centre, with the load
  // spread over the plate contact, so exact agreement is not expected; at d = R/25 it is +11%.
  const double st = disc["sigma_t_disc_formula_P_first"];
  const double sigma_t_input = disc["sigma_t_input"];
  EXPECT_EQ(sigma_t_input, sigma_t_documented) << "the case file's strength changed: update the docs";
  RecordProperty("B1_sigma_t_MPa", std::to_string(st / 1e6));
  if (disc.contains("sigma_t_hondros_P_first"))
    RecordProperty("B1_sigma_t_hondros_MPa", std::to_string(disc["sigma_t_hondros_P_first"].get<double>() / 1e6));
  EXPECT_NEAR(st / sigma_t_input, 1.0, 0.15) << "B1: back-computed sigma_t " << st / 1e6 << " MPa";

  // B2: elastic stage (about half the peak load, no damage yet). sigma_xx near the centre (mean
  // over |x| <= 1.5 d, |y| <= R/4) against Hertz/Hondros 2P/(pi D t): within 10% (validation.md).
  // The SPH plates load the disc over a finite arc (the kernel reaches 2 d), which lowers the
  // centre tension by (sin 2a / a - 1) (Hondros 1959); with the measured contact half-width that
  // refined reference must hold to 5% (discretisation of the stress field, ~24 particles averaged).
  const json& b2 = disc["B2"];
  EXPECT_EQ(b2["max_damage"].get<double>(), 0.0) << "B2 snapshot is not in the elastic stage";
  EXPECT_GT(b2["P_over_P_first"].get<double>(), 0.3);
  EXPECT_LT(b2["P_over_P_first"].get<double>(), 0.7);
  const double e_point = b2["error_vs_hondros"], e_arc = b2["error_vs_hondros_arc"];
  RecordProperty("B2_error_vs_2P_over_piDt", std::to_string(e_point));
  RecordProperty("B2_error_vs_hondros_arc", std::to_string(e_arc));
  EXPECT_LT(std::abs(e_point), 0.10) << "B2: sigma_xx " << b2["sigma_xx_sph"] << " vs 2P/(pi D t) "
                                     << b2["sigma_xx_hondros"];
  EXPECT_LT(std::abs(e_arc), 0.05) << "B2: sigma_xx " << b2["sigma_xx_sph"] << " vs Hondros (contact half-width "
                                   << b2["contact_half_width"] << " m) " << b2["sigma_xx_hondros_arc"];
  // The vertical stress at the centre, -6P/(pi D t) for point loads, is a second, independent check
  // of the same field (same 5% reason).
  EXPECT_LT(std::abs(b2["error_yy_vs_hondros_arc"].get<double>()), 0.05);
}

// The loading-rate choice of the CI and GPU sets (closing 0.1 m/s): the first peak of the disc
// and of the r/R = 0.3 ring at half that speed is within 3% of the one at 0.1 m/s. Reason for 3%:
// under quasi-static loading the peak does not depend on the rate, and a dynamic overshoot grows
// with it; the measured differences are below 1% (0.2 m/s gives +7% for the ring: too fast, see
// docs/cases/brazilian.md), so 3% leaves room for platform round-off while catching a real effect.
TEST(BrazilianCI2D, PeakLoadInsensitiveToPlateSpeed) {
  geosph_test::TempDir dir;
  std::vector<json> runs;
  for (const char* v : {"0.05", "0.1"}) {
    const json rows = run_rings(dir.path() / v, "0 0.3", std::string("--speed ") + v + " --eps-end 0.0015");
    ASSERT_EQ(rows.size(), 2u);
    expect_completed(rows);
    for (const auto& q : rows) ASSERT_TRUE(q["failed"].get<bool>()) << v << " m/s: " << q["name"] << " did not fail";
    runs.push_back(rows);
  }
  for (std::size_t k = 0; k < 2; ++k) {
    const double slow = runs[0][k]["P_first"], ref = runs[1][k]["P_first"];
    RecordProperty("rate_rho_" + std::to_string(k) + "_P_0.05_over_P_0.1", std::to_string(slow / ref));
    EXPECT_NEAR(slow / ref, 1.0, 0.03) << "r/R = " << runs[1][k]["rho"] << ": peak at 0.05 m/s " << slow
                                       << " N/m vs " << ref << " N/m at 0.1 m/s";
  }
}

// B3, B4 and B5 on the six hole ratios.
TEST(BrazilianCI2D, RingsPeakFallsWithHoleAndCrackPattern) {
  geosph_test::TempDir dir;
  const json rows = run_rings(dir.path(), "0 0.1 0.2 0.3 0.4 0.5");
  ASSERT_EQ(rows.size(), 6u);
  expect_completed(rows);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const json& q = rows[k];
    const double rho = q["rho"];
    ASSERT_TRUE(q["failed"].get<bool>()) << "r/R = " << rho << " never failed";
    // B3: the first peak falls strictly with the hole size (validation.md: monotone fall).
    if (k > 0) {
      EXPECT_LT(q["P_first"].get<double>(), rows[k - 1]["P_first"].get<double>())
          << "B3: peak load does not fall from r/R = " << rows[k - 1]["rho"] << " to " << rho;
    }
    // B3, reported: Hobbs' sigma_t = P (6 + 38 rho^2) / (pi R t) over the input, rho <= 0.3. Only
    // a sanity range is asserted (0.5 to 5): Hobbs' formula is the elastic hole-edge tension at
    // crack initiation, which a d = 1 mm lattice (2.5 to 7.5 particles per hole radius) cannot
    // resolve; the values are in the report and docs/cases/brazilian.md.
    if (rho > 0 && rho <= 0.3 + 1e-9) {
      const double ratio = q["hobbs_ratio"];
      RecordProperty("B3_hobbs_ratio_rho_" + std::to_string(int(std::lround(rho * 10))), std::to_string(ratio));
      EXPECT_GT(ratio, 0.5);
      EXPECT_LT(ratio, 5.0);
    }
    // B4: a primary crack along the loaded diameter for every r/R: detached particles within
    // 0.2 R of the axis in at least 80% of the 2 mm bins of its ligament(s) at the end (eps 0.2%).
    const json& end = q["B4"]["end"];
    EXPECT_GE(end["primary_coverage"].get<double>(), 0.8) << "B4: no primary crack along the loaded diameter, r/R = "
                                                          << rho;
    // B5 (reported): a second peak.
    if (!q["second_peak"].is_null())
      std::cout << "B5: r/R = " << rho << ": second peak " << q["second_peak"]["P"] << " N/m at eps "
                << q["second_peak"]["eps"] << '\n';
  }
  // B4, secondary (horizontal, off-axis) cracks, "only for the larger holes" (validation.md; the
  // seed's Fig. 1 and Li et al. 2016): detected by rows of detached particles spanning >= 50% of
  // the ligament between the loaded diameter's band (or the hole) and the rim, within 0.3 R of
  // the horizontal diameter (brazilian_analysis.py crack_pattern).
  //  - r/R = 0.5: on both sides at the end of the run (eps = 0.2%);
  //  - r/R = 0.3, 0.4: reported, not asserted. Whether they crack horizontally is not a resolved
  //    feature of this discretisation (docs/solid.md "When a detachment takes effect"): at this
  //    d = 1 mm r/R = 0.4 cracks with the damage decided between the stress and the force pass
  //    and does not with it decided at the end of the step (dt x 0.99 and x 0.98 give the same
  //    two answers), and at the seed's d = 0.5 mm neither 0.3 nor 0.4 cracks in either order;
  //  - r/R = 0.1, 0.2: on neither side, at the end either;
  //  - the disc: on neither side when it has just split (first snapshot with the primary crack
  //    across 80% of the diameter). Later, while its two halves fly apart unloaded (P = 0, no
  //    damping in the model), they fragment, horizontal cracks included: a known gap, reported
  //    in docs/cases/brazilian.md and printed here, not asserted.
  for (const auto& q : rows) {
    const double rho = q["rho"];
    const json& end = q["B4"]["end"];
    if (rho >= 0.5 - 1e-9) {
      EXPECT_EQ(end["horizontal_sides"].size(), 2u) << "B4: r/R = " << rho << ": no secondary crack on both sides";
    } else if (rho >= 0.3 - 1e-9) {
      std::cout << "B4: r/R = " << rho << ": horizontal cracks at the end on " << end["horizontal_sides"].dump()
                << " (reported: not resolved at this d)\n";
    } else if (rho > 0) {
      EXPECT_EQ(end["horizontal_sides"].size(), 0u) << "B4: r/R = " << rho << ": a secondary crack was detected";
    } else {
      ASSERT_TRUE(q["B4"].contains("split")) << "B4: the disc never split along its loaded diameter";
      EXPECT_EQ(q["B4"]["split"]["horizontal_sides"].size(), 0u) << "B4: the disc split with horizontal cracks";
      std::cout << "B4: disc at the end of the run (after splitting, unloaded): horizontal cracks on "
                << end["horizontal_sides"].dump() << " (known gap: fragmentation of the free halves)\n";
    }
  }
}
