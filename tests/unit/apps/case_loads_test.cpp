// The case format's loads, stages and initial fields, through the geosph program (docs/case-file.md
// "[[loads]]", "Tools", "[solid] stage", "geostatic_stress", "[[initial_velocity]]"): each key does
// what the page says, checked against a closed-form value, and each misuse is a located error.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geosph/core/io/checkpoint.hpp"
#include "geosph_test/case_driver.hpp"
#include "geosph_test/temp_dir.hpp"

namespace fs = std::filesystem;
using geosph_test::shell;

namespace {

/// probes.csv as columns by name.
std::map<std::string, std::vector<double>> read_probes(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::size_t k = 0;
    for (std::string c; std::getline(ls, c, ',') && k < names.size(); ++k) cols[names[k]].push_back(std::stod(c));
  }
  return cols;
}

// A dry ground 0.2 m x 0.1 m (d = 5 mm, 800 particles) on a fixed base between lateral rollers,
// under gravity. E = 10 MPa, nu = 0.25, rho = 2000: c_p = 77.5 m/s, dt = 1.94e-5 s at cfl 0.3.
std::string ground(const std::string& body_extra, const std::string& tail) {
  return R"([case]
name = "ground"
dimension = 2
[particles]
spacing = 0.005
[material]
model = "elastic"
E = 1e7
nu = 0.25
[solid]
gravity = [0.0, -9.81]
)" + tail.substr(0, tail.find("#BODIES")) + R"(
[[bodies]]
name = "ground"
density = 2000
shape = { type = "box", min = [0.0, 0.0], max = [0.2, 0.1] }
)" + body_extra + R"(
[[constraints]]
body = "ground"
region = { type = "box", min = [-1.0, -1.0], max = [0.005, 1.0] }
fix = ["x"]
[[constraints]]
body = "ground"
region = { type = "box", min = [0.195, -1.0], max = [1.0, 1.0] }
fix = ["x"]
[[constraints]]
body = "ground"
region = { type = "box", min = [-1.0, -1.0], max = [1.0, 0.005] }
fix = ["x", "y"]
[[probes]]
name = "mid"
point = [0.1, 0.0476]
)" + (tail.find("#BODIES") == std::string::npos ? std::string() : tail.substr(tail.find("#BODIES") + 7));
}

struct Run {
  geosph_test::Shell r;
  std::map<std::string, std::vector<double>> probes;
  nlohmann::json info;
};

Run run_case(const fs::path& dir, const std::string& text, const std::string& args = "") {
  std::ofstream(dir / "case.toml") << text;
  Run out;
  out.r = shell(geosph_test::geosph_program.string() + " run " + (dir / "case.toml").string() + " --out " +
                (dir / "out").string() + " --overwrite --quiet --device serial " + args);
  if (out.r.code == 0) {
    out.probes = read_probes(dir / "out" / "probes.csv");
    out.info = nlohmann::json::parse(std::ifstream(dir / "out" / "run.json"));
  }
  return out;
}

double max_of(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// The probe "mid" follows the particle at (0.0975, 0.0475): depth 0.0525 m, continuum
// sigma_yy = -rho g 0.0525 = -1030 Pa. The discrete ground's equilibrium differs from the continuum
// by about the weight of one particle layer at its free surface, rho g d = 98 Pa (the top row's
// stress cannot vanish in the kernel sums): that is the resolution the tolerances below state.
constexpr double rho_g = 2000 * 9.81, mid_depth = 0.1 - 0.0475, layer = rho_g * 0.005;

// geostatic_stress: the ground starts in its lithostatic state (sigma_v = -rho g depth, sigma_h =
// K0 sigma_v with the elastic K0 = nu / (1 - nu)). Released without it, the ground rings about
// its static state at full amplitude; with it, only the surface layer's imbalance moves anything:
// measured, the kinetic energy over 300 steps peaks at 0.034 of the released ground's (asserted
// below 0.1), and the probe stays at the continuum stress to 0.6% (asserted 1.5%).
TEST(CaseLoads, GeostaticStressStartsTheGroundAtRest) {
  geosph_test::TempDir dir;
  const std::string time = "[time]\nsteps = 300\n[output]\nprobe_every = 10\n";
  const auto at_rest = run_case(dir.path(), ground("geostatic_stress = { surface = 0.1, k0 = 0.3333333333333333 }\n", time));
  ASSERT_EQ(at_rest.r.code, 0) << at_rest.r.output;
  const auto released = run_case(dir.path(), ground("", time));
  ASSERT_EQ(released.r.code, 0) << released.r.output;
  const double ke_rest = max_of(at_rest.probes.at("kinetic_energy")), ke_free = max_of(released.probes.at("kinetic_energy"));
  const double s_mid = at_rest.probes.at("mid_syy").back(), s_exact = -rho_g * mid_depth;
  std::printf("kinetic energy: at rest %.3g J/m, released %.3g J/m; mid sigma_yy %.5g Pa (exact %.5g)\n", ke_rest, ke_free,
              s_mid, s_exact);
  EXPECT_GT(ke_free, 0.0);
  EXPECT_LT(ke_rest, 0.1 * ke_free);
  EXPECT_NEAR(s_mid, s_exact, 0.015 * std::abs(s_exact));
}

// [solid] stage_iterations: the self-weight stage (damped steps, then v = 0 and t = 0) brings the
// released ground to its static state before the run: at the run's first row the clock and the
// kinetic energy are zero and the probe is at the discrete equilibrium, within half a surface
// layer's weight of the continuum stress (measured 0.16 layer, 1.5%; without the stage the first
// row is at zero stress, 10.5 layers off).
TEST(CaseLoads, SelfWeightStageBringsTheGroundToRest) {
  geosph_test::TempDir dir;
  const auto r = run_case(dir.path(), ground("", "stage_iterations = 800\n[time]\nsteps = 20\n[output]\nprobe_every = 10\n"));
  ASSERT_EQ(r.r.code, 0) << r.r.output;
  const double s_exact = -rho_g * mid_depth;
  std::printf("after the stage: t = %g, KE %.3g J/m, mid sigma_yy %.5g Pa (exact %.5g)\n", r.probes.at("time")[0],
              r.probes.at("kinetic_energy")[0], r.probes.at("mid_syy")[0], s_exact);
  EXPECT_EQ(r.probes.at("time")[0], 0.0);
  EXPECT_EQ(r.probes.at("kinetic_energy")[0], 0.0);
  EXPECT_NEAR(r.probes.at("mid_syy")[0], s_exact, 0.5 * layer);
  EXPECT_EQ(r.info["solid"]["stage_iterations"].get<int>(), 800);
}

// [[loads]]: a pressure on the middle of the surface, 8 particle columns (0.04 m) wide, ramped
// linearly: its resultant (probe footing_fy) is -p(t) x 0.04 m at each row to 0.5% (the column test
// of tests/unit/solid/loads measures 1e-5), and the point under it settles.
TEST(CaseLoads, SurfaceLoadResultantFollowsItsTable) {
  geosph_test::TempDir dir;
  const auto r = run_case(dir.path(), ground("geostatic_stress = { surface = 0.1, k0 = 0.3333333333333333 }\n",
                                             "[time]\nsteps = 200\n[output]\nprobe_every = 50\n#BODIES"
                                             "[[loads]]\nname = \"footing\"\nbody = \"ground\"\n"
                                             "region = { type = \"box\", min = [0.08, 0.085], max = [0.12, 0.2] }\n"
                                             "times = [0.0, 0.01]\npressures = [0.0, 5e4]\n"));
  ASSERT_EQ(r.r.code, 0) << r.r.output;
  const auto& t = r.probes.at("time");
  const auto& f = r.probes.at("footing_fy");
  ASSERT_GE(t.size(), 4u);
  for (std::size_t k = 1; k < t.size(); ++k) {
    // The load of a step is that of its start (t - dt): the row at t shows p(t - dt).
    const double dt = r.info["run"]["dt"].get<double>();
    const double p = 5e4 * std::min(1.0, (t[k] - dt) / 0.01);
    EXPECT_NEAR(f[k], -p * 0.04, 0.005 * p * 0.04 + 1e-9) << "t = " << t[k];
  }
  EXPECT_LT(r.probes.at("mid_uy").back(), 0.0);
}

// [[initial_velocity]] with a profile: v_y linear in x from 0 at x = 0 to 0.2 m/s at x = 0.2 m.
// The first row's kinetic energy is sum 1/2 m v^2 over the lattice (x_i = (i + 1/2) d), exactly.
TEST(CaseLoads, InitialVelocityProfileSetsTheModeShape) {
  geosph_test::TempDir dir;
  const auto r = run_case(dir.path(), ground("", "[time]\nsteps = 1\n#BODIES[[initial_velocity]]\nbody = \"ground\"\n"
                                                 "profile = { axis = \"x\", coordinates = [0.0, 0.2], velocities = [0.0, 0.0, 0.0, 0.2] }\n"));
  ASSERT_EQ(r.r.code, 0) << r.r.output;
  double ke = 0;
  const double d = 0.005, m = 2000 * d * d;
  for (int i = 0; i < 40; ++i) {  // 20 particles in each column, all at v_y(x_i)
    const double v = 0.2 * (i + 0.5) * d / 0.2;
    ke += 20 * 0.5 * m * v * v;
  }
  EXPECT_NEAR(r.probes.at("kinetic_energy")[0], ke, 1e-9 * ke);
}

// A force-controlled plate (free in y) set on the ground with a constant applied load W plus its
// weight: it settles and ends, averaged over its last rows, carried by the ground (contact force
// -(W + M g) in y) to 3%; a velocity-table tool travels its table's integral.
TEST(CaseLoads, ForceControlledPlateIsCarriedByTheGround) {
  geosph_test::TempDir dir;
  const std::string plate = R"(
[[bodies]]
name = "plate"
kind = "tool"
density = 2000
shape = { type = "box", min = [0.06, 0.1], max = [0.14, 0.11] }
force_control = { free = ["y"], times = [0.0, 0.02], forces = [0.0, 0.0, 0.0, -2000.0] }
)";
  const auto r = run_case(dir.path(), ground("geostatic_stress = { surface = 0.1, k0 = 0.3333333333333333 }\n",
                                             "stage_iterations = 0\n[time]\nsteps = 2500\n[output]\nprobe_every = 25\n#BODIES" + plate));
  ASSERT_EQ(r.r.code, 0) << r.r.output;
  const auto& fy = r.probes.at("plate_fy");
  const double Mg = 2000 * 0.08 * 0.01 * 9.81;
  double mean = 0;
  const std::size_t n = fy.size(), last = n / 4;
  for (std::size_t k = n - last; k < n; ++k) mean += fy[k];
  mean /= double(last);
  std::printf("plate: contact force %.5g N/m over the last quarter (W + M g = %.5g), settlement %.4g m\n", mean, 2000 + Mg,
              r.probes.at("plate_uy").back());
  EXPECT_NEAR(mean, 2000 + Mg, 0.03 * (2000 + Mg));
  EXPECT_LT(r.probes.at("plate_uy").back(), 0.0);
}

// [[region_probes]]: the means over a region, device reductions. The ground in its K0 state: at
// the first row (before any step) the lower half's mean sigma_yy is -rho g times the mean depth of
// its particles (0.075 m) and sigma_xx K0 = 1/3 of it, exactly (the prescribed state; 1e-9);
// 20 steps later within 3% (the surface layer's imbalance moving the ground: measured 1.5%, 1.9%).
TEST(CaseLoads, RegionProbeMeansTheStateOfItsParticles) {
  geosph_test::TempDir dir;
  const auto r = run_case(dir.path(), ground("geostatic_stress = { surface = 0.1, k0 = 0.3333333333333333 }\n",
                                             "[time]\nsteps = 20\n[output]\nprobe_every = 10\n#BODIES[[region_probes]]\nname = \"lower\"\n"
                                             "region = { type = \"box\", min = [-1.0, -1.0], max = [1.0, 0.05] }\n"));
  ASSERT_EQ(r.r.code, 0) << r.r.output;
  const double s_v = -rho_g * 0.075, s_h = s_v / 3;
  const auto& syy = r.probes.at("lower_mean_syy");
  const auto& sxx = r.probes.at("lower_mean_sxx");
  std::printf("lower half: mean sigma_yy %.6g then %.5g Pa (-rho g 0.075 = %.6g), mean sigma_xx %.6g then %.5g\n", syy.front(),
              syy.back(), s_v, sxx.front(), sxx.back());
  EXPECT_NEAR(syy.front(), s_v, 1e-9 * std::abs(s_v));
  EXPECT_NEAR(sxx.front(), s_h, 1e-9 * std::abs(s_h));
  EXPECT_NEAR(syy.back(), s_v, 0.03 * std::abs(s_v));
  EXPECT_NEAR(sxx.back(), s_h, 0.03 * std::abs(s_h));
  EXPECT_EQ(r.probes.at("lower_mean_eps_p").back(), 0.0);
  EXPECT_LT(std::abs(r.probes.at("lower_mean_uy").back()), 1e-5);
}

// [[initial_stress]] by region: the lower half of the ground given its K0 state, the upper half an
// axis stress: the first row's region means are exactly what the tables say (later tables win).
TEST(CaseLoads, InitialStressByRegion) {
  geosph_test::TempDir dir;
  const auto r = run_case(dir.path(), ground("", "[time]\nsteps = 1\n#BODIES"
      "[[initial_stress]]\nbody = \"ground\"\nregion = { type = \"box\", min = [-1.0, -1.0], max = [1.0, 0.05] }\n"
      "geostatic = { surface = 0.1, k0 = 0.5 }\n"
      "[[initial_stress]]\nbody = \"ground\"\nregion = { type = \"box\", min = [-1.0, 0.05], max = [1.0, 1.0] }\n"
      "stress = [-300.0, -700.0, -300.0]\n"
      "[[region_probes]]\nname = \"lower\"\nregion = { type = \"box\", min = [-1.0, -1.0], max = [1.0, 0.05] }\n"
      "[[region_probes]]\nname = \"upper\"\nregion = { type = \"box\", min = [-1.0, 0.05], max = [1.0, 1.0] }\n"));
  ASSERT_EQ(r.r.code, 0) << r.r.output;
  EXPECT_NEAR(r.probes.at("lower_mean_syy").front(), -rho_g * 0.075, 1e-9 * rho_g * 0.075);
  EXPECT_NEAR(r.probes.at("lower_mean_sxx").front(), -0.5 * rho_g * 0.075, 1e-9 * rho_g * 0.075);
  EXPECT_NEAR(r.probes.at("upper_mean_syy").front(), -700.0, 1e-9 * 700);
  EXPECT_NEAR(r.probes.at("upper_mean_sxx").front(), -300.0, 1e-9 * 300);
}

// [[initial_stress]] by a profile (a measured in-situ stress by depth): sigma linear in y from
// (-600, -2000, -600) Pa at y = 0 to zero at y = 0.1. The mean over a half of uniformly spaced
// particles is the profile at the half's mean height (0.025, 0.075 m), and the probe particle
// (y = 0.0475) has the profile's value there: exact but for round-off (1e-9).
TEST(CaseLoads, InitialStressByProfile) {
  geosph_test::TempDir dir;
  const auto r = run_case(dir.path(), ground("", "[time]\nsteps = 1\n#BODIES"
      "[[initial_stress]]\nbody = \"ground\"\nregion = { type = \"box\", min = [-1.0, -1.0], max = [1.0, 1.0] }\n"
      "profile = { axis = \"y\", coordinates = [0.0, 0.1], stresses = [-600.0, -2000.0, -600.0, 0.0, 0.0, 0.0] }\n"
      "[[region_probes]]\nname = \"lower\"\nregion = { type = \"box\", min = [-1.0, -1.0], max = [1.0, 0.05] }\n"
      "[[region_probes]]\nname = \"upper\"\nregion = { type = \"box\", min = [-1.0, 0.05], max = [1.0, 1.0] }\n"));
  ASSERT_EQ(r.r.code, 0) << r.r.output;
  EXPECT_NEAR(r.probes.at("lower_mean_syy").front(), -1500.0, 1e-9 * 1500);
  EXPECT_NEAR(r.probes.at("lower_mean_sxx").front(), -450.0, 1e-9 * 450);
  EXPECT_NEAR(r.probes.at("upper_mean_syy").front(), -500.0, 1e-9 * 500);
  EXPECT_NEAR(r.probes.at("mid_syy").front(), -2000.0 * (1 - 0.475), 1e-9 * 1050);
  EXPECT_NEAR(r.probes.at("mid_sxx").front(), -600.0 * (1 - 0.475), 1e-9 * 315);
}

// A point probe's `fields`: any particle field read at its particle, one column per component.
// The ground released under gravity: its particle's v_y is 0 at the first row and negative once it
// falls, F starts at the identity, eps_p stays 0 in an elastic ground, the kind is deformable (0),
// and a field the case lacks is a located error.
TEST(CaseLoads, PointProbeFieldsAreReadAtTheParticle) {
  geosph_test::TempDir dir;
  std::string text = ground("", "[time]\nsteps = 40\n[output]\nprobe_every = 20\n");
  text.replace(text.find("point = [0.1, 0.0476]"), 21, "point = [0.1, 0.0476]\nfields = [\"v\", \"F\", \"eps_p\", \"kinematic\"]");
  const auto r = run_case(dir.path(), text);
  ASSERT_EQ(r.r.code, 0) << r.r.output;
  EXPECT_EQ(r.probes.at("mid_F_xx").front(), 1.0);
  EXPECT_EQ(r.probes.at("mid_F_xy").front(), 0.0);
  EXPECT_EQ(r.probes.at("mid_v_y").front(), 0.0);
  EXPECT_LT(r.probes.at("mid_v_y").back(), 0.0);  // falling under gravity
  EXPECT_EQ(r.probes.at("mid_eps_p").back(), 0.0);
  EXPECT_EQ(r.probes.at("mid_kinematic").back(), 0.0);
  std::string bad = text;
  bad.replace(bad.find("\"eps_p\""), 7, "\"bogus\"");
  const auto b = run_case(dir.path(), bad);
  EXPECT_EQ(b.r.code, 2) << b.r.output;
  EXPECT_NE(b.r.output.find("probes 'mid'.fields: no particle field 'bogus'"), std::string::npos) << b.r.output;
}

// `check` reports what each load's region loads, its resultant at 1 Pa on the initial surface:
// the 8 particle columns of the footing, (0, -0.04) m (the resultant test above: to 0.5%). And
// check's dt bound is the run's with artificial viscosity (c_p (1 + 0.6 alpha)), to the 4 digits
// it prints.
TEST(CaseLoads, CheckReportsEachLoadsAreaAndTheRunsBound) {
  geosph_test::TempDir dir;
  const std::string text = ground("", "artificial_viscosity = { alpha = 1.0 }\n[time]\nsteps = 2\n#BODIES"
                                      "[[loads]]\nname = \"footing\"\nbody = \"ground\"\n"
                                      "region = { type = \"box\", min = [0.08, 0.085], max = [0.12, 0.2] }\npressure = 1e4\n");
  std::ofstream(dir.path() / "case.toml") << text;
  const auto c = shell(geosph_test::geosph_program.string() + " check " + (dir.path() / "case.toml").string());
  ASSERT_EQ(c.code, 0) << c.output;
  const auto at = c.output.find("load 'footing': 24 particles; resultant at 1 Pa: (");
  ASSERT_NE(at, std::string::npos) << c.output;
  double fx = 0, fy = 0;
  ASSERT_EQ(std::sscanf(c.output.c_str() + at, "load 'footing': 24 particles; resultant at 1 Pa: (%lf, %lf)", &fx, &fy), 2);
  EXPECT_NEAR(fx, 0.0, 1e-6);
  EXPECT_NEAR(fy, -0.04, 0.005 * 0.04);
  const auto b = c.output.find("stable dt bound: ");
  ASSERT_NE(b, std::string::npos);
  const double bound = std::stod(c.output.substr(b + 17));
  const auto r = run_case(dir.path(), text);
  ASSERT_EQ(r.r.code, 0) << r.r.output;
  EXPECT_NEAR(r.info["run"]["stable_dt"].get<double>(), bound, 1e-3 * bound);
  EXPECT_NEAR(bound, 0.3 * 0.005 / (std::sqrt(1.2e7 / 2000) * 1.6), 1e-3 * bound);  // M = K + 4G/3 = 12 MPa at nu = 0.25
}

// A checkpoint whose particles do not fit the case (a body id out of range, a particle kind that
// is not its body's, support bits beyond D, a load index the case lacks) is refused on --resume with
// exit 2, naming the field and the particle; before, the first three ran to "completed".
TEST(CaseLoads, ResumeRefusesCheckpointParticlesThatDoNotFitTheCase) {
  if (!geosph_test::case_tools_available()) return;
  geosph_test::TempDir dir;
  const std::string text = ground("", "[time]\nsteps = 2\n#BODIES[[loads]]\nname = \"top\"\nbody = \"ground\"\n"
                                      "region = { type = \"box\", min = [-1.0, 0.085], max = [1.0, 1.0] }\npressure = 1e3\n");
  const auto first = run_case(dir.path(), text);
  ASSERT_EQ(first.r.code, 0) << first.r.output;
  const fs::path ck = dir.path() / "out" / "checkpoint.h5", bad = dir.path() / "bad.h5";
  for (const auto& [field, value] : std::vector<std::pair<std::string, int>>{
           {"body", 99}, {"body", -1}, {"kinematic", 7}, {"fixed", 9}, {"surface_load", 4}}) {
    // The value edited through the checkpoint writer, so the file is sealed and its record holds:
    // what is refused is the particle that does not fit, not a damaged file.
    geosph::io::Checkpoint c = geosph::io::read_checkpoint(ck);
    for (auto& f : c.fields)
      if (f.name == field) f.index.at(5) = value;
    std::vector<geosph::io::FieldRef> refs;
    for (const auto& f : c.fields) refs.push_back(f.ref());
    geosph::io::write_checkpoint(bad, c.time, c.step, c.dimension, refs, c.metadata);
    std::ofstream(dir.path() / "case.toml") << text;
    const auto r = shell(geosph_test::geosph_program.string() + " run " + (dir.path() / "case.toml").string() + " --out " +
                         (dir.path() / "resumed").string() + " --overwrite --quiet --device serial --resume " + bad.string());
    EXPECT_EQ(r.code, 2) << field << " = " << value << ": " << r.output;
    EXPECT_NE(r.output.find("field '" + field + "' holds " + std::to_string(value) + " at particle 5"), std::string::npos) << r.output;
  }
}

// The worked cases of cases/loads pass `check` (built as `run` builds them): the format they show
// a user stays the format the program reads. Their results are in docs/cases/loads.md.
TEST(CaseLoads, WorkedCasesPassCheck) {
  for (const char* name : {"plate-load-test-2d.toml", "footing-on-slope-2d.toml", "cantilever-mode-2d.toml"}) {
    const auto r = shell(geosph_test::geosph_program.string() + " check " + (geosph_test::source_dir / "cases" / "loads" / name).string());
    EXPECT_EQ(r.code, 0) << name << "\n" << r.output;
    EXPECT_NE(r.output.find("set-up: built as `run` builds it"), std::string::npos) << name << "\n" << r.output;
  }
  const auto footing = shell(geosph_test::geosph_program.string() + " check " +
                             (geosph_test::source_dir / "cases" / "loads" / "footing-on-slope-2d.toml").string());
  EXPECT_NE(footing.output.find("load 'footing': "), std::string::npos) << footing.output;
}

// [[solid.friction_pairs]]: two blocks (40 x 20 mm, d = 2 mm) slide at 0.5 m/s over one rigid
// floor under 10 g, the default coefficient 0.3, the pair of the floor with the block "slippery"
// given mu = 0, after a self-weight stage that settles them on it (the run then starts from the
// bodies' velocities). From the region probes' mean velocities after 10 ms, the difference of the
// two mean decelerations must be mu g: 15% as in the solver's own test (friction_test.cpp: the
// increment is resolution-dependent, 0.30 g at this d).
TEST(CaseLoads, FrictionPairsSlipOnTheirPairAlone) {
  geosph_test::TempDir dir;
  const double g = 98.1;
  const std::string block = R"(density = 2000
velocity = [0.5, 0.0]
)";
  const auto r = run_case(dir.path(), R"([case]
name = "pairs"
dimension = 2
[particles]
spacing = 0.002
[material]
model = "elastic"
E = 1e7
nu = 0.3
[solid]
gravity = [0.0, -98.1]
contact_friction = 0.3
stage_iterations = 800
[[solid.friction_pairs]]
bodies = ["floor", "slippery"]
mu = 0.0
[[bodies]]
name = "floor"
kind = "tool"
density = 7800
shape = { type = "box", min = [0.0, 0.0], max = [0.3, 0.006] }
[[bodies]]
name = "slippery"
)" + block + R"(shape = { type = "box", min = [0.02, 0.006], max = [0.06, 0.026] }
[[bodies]]
name = "frictional"
)" + block + R"(shape = { type = "box", min = [0.14, 0.006], max = [0.18, 0.026] }
[[region_probes]]
name = "s"
region = { type = "box", min = [0.0, 0.006], max = [0.1, 0.1] }
[[region_probes]]
name = "f"
region = { type = "box", min = [0.12, 0.006], max = [0.3, 0.1] }
[time]
steps = 1400
[output]
probe_every = 1400
)");
  ASSERT_EQ(r.r.code, 0) << r.r.output;
  const double t1 = 1400 * r.info["run"]["dt"].get<double>();  // the dt bound, 7.3e-6 s
  const double vs = r.probes.at("s_mean_vx").back(), vf = r.probes.at("f_mean_vx").back();
  const double da = (vs - vf) / t1;
  std::printf("mean velocity after %.4g s: slippery %.6g m/s, frictional %.6g m/s (v0 = 0.5); deceleration difference %.4f g\n", t1, vs,
              vf, da / g);
  EXPECT_NEAR(da, 0.3 * g, 0.15 * 0.3 * g);
  const double us = r.probes.at("s_mean_ux").back(), uf = r.probes.at("f_mean_ux").back();
  EXPECT_LT(uf, us);
}

/// The saturated column of WaterCaseWritesTheSceneProbes, with `extra` appended.
std::string wet_column(const std::string& extra) {
  return R"([case]
name = "wet-column"
dimension = 2
[particles]
spacing = 0.25
[material]
model = "elastic"
E = 20e6
nu = 0.3
[solid]
gravity = [0.0, -9.81]
[[bodies]]
name = "soil"
density = 2000
shape = { type = "box", min = [0.0, 0.0], max = [2.0, 3.0] }
[[constraints]]
body = "soil"
region = { type = "box", min = [-1.0, -1.0], max = [3.0, 0.25] }
fix = ["x", "y"]
[[constraints]]
body = "soil"
region = { type = "box", min = [-1.0, -1.0], max = [0.25, 4.0] }
fix = ["x"]
[[constraints]]
body = "soil"
region = { type = "box", min = [1.75, -1.0], max = [3.0, 4.0] }
fix = ["x"]
[water]
porosity = 0.5
permeability = 1e-6
geostatic_iterations = 400
geostatic_permeability = 0.1
[[water.impermeable_faces]]
region = { type = "box", min = [-1.0, -1.0], max = [0.25, 4.0] }
[[water.impermeable_faces]]
region = { type = "box", min = [1.75, -1.0], max = [3.0, 4.0] }
[[water.impermeable_faces]]
region = { type = "box", min = [-1.0, -1.0], max = [3.0, 0.25] }
[[water.walls]]
region = { type = "box", min = [-1.0, -1.0], max = [0.25, 4.0] }
hold = ["x"]
[[water.walls]]
region = { type = "box", min = [1.75, -1.0], max = [3.0, 4.0] }
hold = ["x"]
[[water.walls]]
region = { type = "box", min = [-1.0, -1.0], max = [3.0, 0.25] }
hold = ["x", "y"]
[[probes]]
name = "mid"
point = [1.125, 1.625]
fields = ["v", "eps_p"]
[[region_probes]]
name = "lower"
region = { type = "box", min = [-1.0, -1.0], max = [3.0, 1.5] }
[[region_probes]]
name = "upper"
region = { type = "box", min = [-1.0, 1.5], max = [3.0, 4.0] }
[time]
steps = 20
[output]
probe_every = 10
)" + extra;
}

// A case with [water] writes the scene probes too (issue 22, "Probes in every case"): a saturated
// column 2 m x 3 m (d = 0.25 m; sides and base sealed, impermeable walls) after a drained
// geostatic stage is hydrostatic, so the region probes' mean pore pressure is
// rho_w g (y_s - y_mean), y_s = H - d/2 the surface row (docs/fluid.md V6: the surface row holds
// p = 0); tolerance 1% of rho_w g H, the discretisation's at this d (measured 0.2% and 0.5%). A point probe's `fields` read at its particle, and the strain energy of the
// settled skeleton is positive.
TEST(CaseLoads, WaterCaseWritesTheSceneProbes) {
  geosph_test::TempDir dir;
  const auto r = run_case(dir.path(), wet_column(""));
  ASSERT_EQ(r.r.code, 0) << r.r.output;
  const double rho_w_g = 1000 * 9.81, ys = 3.0 - 0.125;
  const double lower = r.probes.at("lower_mean_p").back(), upper = r.probes.at("upper_mean_p").back();
  std::printf("mean pore pressure: lower %.6g Pa (hydrostatic %.6g), upper %.6g Pa (%.6g); mid v_y %.3g m/s\n", lower,
              rho_w_g * (ys - 0.75), upper, rho_w_g * (ys - 2.25), r.probes.at("mid_v_y").back());
  EXPECT_NEAR(lower, rho_w_g * (ys - 0.75), 0.01 * rho_w_g * 3.0);
  EXPECT_NEAR(upper, rho_w_g * (ys - 2.25), 0.01 * rho_w_g * 3.0);
  EXPECT_GT(r.probes.at("strain_energy").back(), 0.0);
  EXPECT_LT(std::abs(r.probes.at("mid_v_y").back()), 1e-3);  // at rest after the stage
  EXPECT_EQ(r.probes.at("mid_eps_p").back(), 0.0);            // elastic
  EXPECT_LT(r.probes.at("lower_mean_syy").back(), 0.0);       // the effective stress carries the buoyant weight
}

// A point probe whose particle is excavated reads NaN by design (docs/case-file.md), in its fixed
// columns and its fields; the watchdog passes over those columns: the run completes (exit 0) and
// the other probes stay finite.
TEST(CaseLoads, ExcavatedProbeReadsNaNAndTheRunGoesOn) {
  geosph_test::TempDir dir;
  const auto r = run_case(dir.path(), wet_column(R"([[excavation]]
region = { type = "box", min = [-1.0, 2.5], max = [1.0, 4.0] }
[[probes]]
name = "gone"
point = [0.375, 2.875]
fields = ["v"]
)"));
  ASSERT_EQ(r.r.code, 0) << r.r.output;
  EXPECT_TRUE(std::isnan(r.probes.at("gone_p").back()));
  EXPECT_TRUE(std::isnan(r.probes.at("gone_v_x").back()));
  EXPECT_TRUE(std::isfinite(r.probes.at("mid_p").back()));
  EXPECT_TRUE(std::isfinite(r.probes.at("lower_mean_p").back()));
}

// Misuse is a located error (exit 2) naming the key.
TEST(CaseLoads, MisuseIsALocatedError) {
  geosph_test::TempDir dir;
  const std::string time = "[time]\nsteps = 1\n";
  const std::vector<std::pair<std::string, std::string>> bad = {
      {ground("velocity_table = { times = [0.0], velocities = [0.0, 0.0] }\n", time), "velocity_table"},
      {ground("", time + "#BODIES[[loads]]\nname = \"a\"\nbody = \"ground\"\nregion = { type = \"box\", min = [5.0, 5.0], max = [6.0, 6.0] }\npressure = 1e3\n"),
       "holds no particle"},
      {ground("", time + "#BODIES[[loads]]\nname = \"a\"\nbody = \"ground\"\nregion = { type = \"box\", min = [0.0, 0.0], max = [1.0, 1.0] }\npressure = 1e3\ntimes = [0.0]\n"),
       "pressure"},
      {ground("", time + "#BODIES[[loads]]\nname = \"a\"\nbody = \"ground\"\nregion = { type = \"box\", min = [0.0, 0.0], max = [1.0, 1.0] }\ntimes = [0.0, 0.0]\npressures = [1.0, 2.0]\n"),
       "increase strictly"},
      {ground("", time + "#BODIES[[initial_velocity]]\nbody = \"ground\"\nprofile = { axis = \"x\", coordinates = [0.0, 0.2], velocities = [0.0, 0.0, 0.0] }\n"),
       "velocities"},
      {ground("geostatic_stress = { surface = 0.1 }\n", time), "k0"},
      {ground("", time + "#BODIES[[initial_stress]]\nbody = \"ground\"\nregion = { type = \"box\", min = [-1.0, -1.0], max = [1.0, 1.0] }\n"
                         "profile = { axis = \"y\", coordinates = [0.0, 0.1], stresses = [-600.0, -2000.0, -600.0] }\n"),
       "stresses"},
      {ground("", time + "#BODIES[[region_probes]]\nname = \"r\"\nregion = { type = \"box\", min = [5.0, 5.0], max = [6.0, 6.0] }\n"),
       "holds no sample particle"},
      {ground("", time + "#BODIES[[solid.friction_pairs]]\nbodies = [\"ground\", \"nobody\"]\nmu = 0.1\n"), "no body named 'nobody'"},
      {ground("", time + "#BODIES[[solid.friction_pairs]]\nbodies = [\"ground\", \"ground\"]\nmu = 1.5\n"), "below 1"},
      {ground("", time + "#BODIES[[solid.friction_pairs]]\nbodies = [\"ground\", \"ground\"]\n"), "either `mu`"},
      {ground("", time + "#BODIES[[solid.friction_pairs]]\nbodies = [\"ground\"]\nmu = 0.1\n"), "two body names"},
      {ground("", time + "#BODIES[[region_probes]]\nname = \"mid\"\nregion = { type = \"box\", min = [0.0, 0.0], max = [1.0, 1.0] }\n"
                         "[[loads]]\nname = \"mid_mean\"\nbody = \"ground\"\nregion = { type = \"box\", min = [0.0, 0.09], max = [1.0, 1.0] }\n"
                         "pressure = 1e3\n[[probes]]\nname = \"mid_mean\"\npoint = [0.1, 0.05]\n"),
       "two columns 'mid_mean_"},
      {ground("", time + "#BODIES[motion]\nangular_velocity = 1.0\n"), "kinematic demo"},
      {"[case]\nname = \"demo\"\ndimension = 2\n[particles]\nspacing = 0.01\n[[bodies]]\nname = \"a\"\ndensity = 1000\n"
       "velocity = [1.0, 0.0]\nshape = { type = \"box\", min = [0.0, 0.0], max = [0.1, 0.1] }\n" + time + "dt = 0.001\n",
       "bodies[0].velocity: needs a solid case"},
      {ground("", time + "[water]\nporosity = 0.3\npermeability = 1e-5\n[[excavation]]\nregion = { type = \"box\", min = [0.0, 0.09], max = [1.0, 1.0] }\n"
                         "[[initial_velocity]]\nbody = \"ground\"\nvelocity = [0.1, 0.0]\n"),
       "not kept across an excavation"},
  };
  for (const auto& [text, key] : bad) {
    const auto r = run_case(dir.path(), text);
    EXPECT_EQ(r.r.code, 2) << r.r.output;
    EXPECT_NE(r.r.output.find(key), std::string::npos) << r.r.output;
    EXPECT_NE(r.r.output.find("case.toml"), std::string::npos) << r.r.output;
  }
}

}  // namespace
