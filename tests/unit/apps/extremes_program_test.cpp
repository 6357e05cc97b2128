// Stability at the extremes through the program (validation.md section E; issue 23): each row
// runs `geosph` on a small scene at an edge of its range and must end in one of three verdicts,
// never in a NaN, a hang or a crash: "stable" (exit 0, run.json completed, every probe finite,
// the kinetic energy within a bound stated per row), "refused with message" (exit 2 before any
// step, the message naming the key or the reason) or "stopped with message" (exit 1, run.json and
// the message naming the step and the particle). The solid-level ranges of E, nu and eps_limit
// under a crushing plate are tests/unit/solid/tl/extremes_test.cpp; docs/speed-accuracy.md
// ("The extremes") has the table, with the rows that are not cheap enough for CI.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "geosph_test/shell.hpp"

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {

const fs::path program = fs::path(GEOSPH_BINARY_DIR) / "apps" / "geosph";

// A 0.1 m Mohr-Coulomb block (d = 0.01 m, 100 particles) on a fixed base, under gravity; its
// stable bound is 1.156e-5 s (cfl 0.3, c_p 259 m/s); 300 steps.
const char* kBlock = R"([case]
name = "extreme-block"
dimension = 2
[particles]
spacing = 0.01
[[materials]]
name = "soil"
model = "mohr_coulomb"
E = 1e8
nu = 0.3
cohesion = 5e4
friction_angle = 30
eps_limit = 0.001
[[materials]]
name = "base"
model = "mohr_coulomb"
E = 1e8
nu = 0.3
cohesion = 1e9
friction_angle = 30
[solid]
gravity = [0.0, -9.81]
[[bodies]]
name = "block"
density = 2000
material = "soil"
shape = { type = "box", min = [0.0, 0.0], max = [0.1, 0.1] }
[[bodies]]
name = "base"
density = 2000
material = "base"
shape = { type = "box", min = [-0.02, -0.03], max = [0.12, 0.0] }
[[constraints]]
body = "base"
region = { type = "box", min = [-1.0, -1.0], max = [1.0, 0.0] }
fix = ["x", "y"]
[time]
steps = 300
[output]
snapshot_every = 0
probe_every = 10
)";

// A saturated column 1 m wide, 3 m deep (d = 0.25 m) on a dry fixed base, lateral walls.
const char* kColumn = R"(
[case]
name = "extreme-column"
dimension = 2
[particles]
spacing = 0.25
[[materials]]
name = "clay"
model = "mohr_coulomb"
E = 20e6
nu = 0.3
cohesion = 1e6
friction_angle = 26
[solid]
gravity = [0.0, -9.81]
[[bodies]]
name = "soil"
density = 2000
shape = { type = "box", min = [0.0, 0.0], max = [1.0, 3.0] }
[[bodies]]
name = "base"
density = 2000
shape = { type = "box", min = [0.0, -0.5], max = [1.0, 0.0] }
[[constraints]]
body = "base"
region = { type = "box", min = [-1.0, -1.0], max = [2.0, 0.0] }
fix = ["x", "y"]
[[constraints]]
body = "soil"
region = { type = "box", min = [-1.0, -1.0], max = [2.0, 7.0] }
fix = ["x"]
[water]
porosity = 0.5
permeability = 1e-8
[[water.bodies]]
name = "base"
dry = true
[[water.walls]]
region = { type = "box", min = [-1.0, -1.0], max = [2.0, 7.0] }
hold = ["x"]
[time]
steps = 200
[output]
snapshot_every = 0
)";

struct Outcome {
  int code = -1;
  std::string output, status;
  double ke_max = NAN;  // largest kinetic energy of the probe rows
  bool probes_finite = false;
};

class Extremes : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() / ("geosph_extremes_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  Outcome run(const std::string& text, const std::string& args, const std::string& env = "") {
    const fs::path c = dir / "case.toml", out = dir / "out";
    std::ofstream(c) << text;
    fs::remove_all(out);  // each run's own outputs only
    const auto r = geosph_test::run_shell(env + program.string() + " run " + c.string() + " --out " + out.string() +
                                          " --overwrite --quiet --device serial " + args);
    Outcome o;
    o.code = r.code;
    o.output = r.output;
    if (fs::exists(out / "run.json")) o.status = nlohmann::json::parse(std::ifstream(out / "run.json"))["run"]["status"];
    std::ifstream p(out / "probes.csv");
    std::string line, header;
    while (std::getline(p, header) && header.rfind('#', 0) == 0) {
    }
    std::vector<std::string> cols;
    for (std::stringstream hs(header); std::getline(hs, line, ',');) cols.push_back(line);
    const auto ke = std::find(cols.begin(), cols.end(), "kinetic_energy") - cols.begin();
    o.probes_finite = !cols.empty();
    o.ke_max = 0;
    while (std::getline(p, line)) {
      std::stringstream ls(line);
      std::string v;
      for (std::ptrdiff_t k = 0; std::getline(ls, v, ','); ++k) {
        const double x = std::strtod(v.c_str(), nullptr);
        if (!std::isfinite(x)) o.probes_finite = false;
        if (k == ke) o.ke_max = std::max(o.ke_max, x);
      }
    }
    return o;
  }
};

std::string replace(std::string s, const std::string& a, const std::string& b) {
  const auto k = s.find(a);
  if (k != std::string::npos) s.replace(k, a.size(), b);
  return s;
}

// The block's stable dt: 1.15635e-5 s as the refusal prints it; 1.1563e-5 is just below it.
constexpr double bound = 1.1563e-5;

std::string num(double v) {  // all the digits (std::to_string keeps six decimals: 1.2e-05)
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

// The largest kinetic energy the block can reach settling under its own weight from rest: the
// work of gravity over twice its static settlement (a load applied at once overshoots to twice
// the static displacement), with the unconfined modulus (the sides are free, so the settlement is
// at most rho g H^2 / (2 E) at the top): m g * rho g H^2 / E = m rho g^2 H^2 / E (m = rho H^2 per
// metre, H = 0.1 m). For E = 100 MPa: 3.8e-4 J/m, against 7.3e-5 measured; a forced dt of 4
// bounds rings at 0.4-1.3 J/m (the energy watchdog stops it: DtForcedAtFourBoundsIsStoppedByTheEnergyWatchdog).
double settling_bound(double E) {
  const double rho = 2000, H = 0.1, g = 9.81, m = rho * H * H;
  return m * rho * g * g * H * H / E;
}

void expect_stable(const Outcome& o, double ke_limit, const std::string& what) {
  std::printf("[ measured ] %s: exit %d, %s, largest kinetic energy %.3g J/m (bound %.3g)\n", what.c_str(), o.code,
              o.status.c_str(), o.ke_max, ke_limit);
  EXPECT_EQ(o.code, 0) << what << "\n" << o.output;
  EXPECT_EQ(o.status, "completed") << what;
  EXPECT_TRUE(o.probes_finite) << what;
  EXPECT_LE(o.ke_max, ke_limit) << what;
}

}  // namespace

TEST_F(Extremes, DtUpToTheBoundIsStableAndAboveItRefused) {
  for (double f : {0.5, 0.9, 1.0})
    expect_stable(run(kBlock, "--set time.dt=" + num(f * bound)), settling_bound(1e8), "dt = " + num(f) + " bound");
  const Outcome o = run(kBlock, "--set time.dt=" + num(1.1 * bound));
  EXPECT_EQ(o.code, 2) << o.output;
  EXPECT_NE(o.output.find("exceeds the stable bound"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("time.force_dt"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "run.json")) << "nothing written for a refused case";
}

// Forced far above the bound (10 bounds: c_p dt = 3 d) the block blows up within ten steps; the
// runaway watchdog stops it when a particle moves more than one spacing in a step, naming the
// particle and the step, before any NaN.
TEST_F(Extremes, DtForcedFarAboveTheBoundIsStopped) {
  const Outcome o = run(kBlock, "--set time.dt=" + num(10 * bound) + " --set time.force_dt=true --set time.steps=3000");
  EXPECT_EQ(o.code, 1) << o.output;
  EXPECT_NE(o.status.find("particle spacings in one step at step"), std::string::npos) << o.status;
  EXPECT_NE(o.output.find("stopped: particle "), std::string::npos) << o.output;
  EXPECT_TRUE(o.probes_finite);
  // forced just above the bound it is still stable
  expect_stable(run(kBlock, "--set time.dt=" + num(1.1 * bound) + " --set time.force_dt=true"), settling_bound(1e8),
                "1.1 forced");
}

// Forced at 4 bounds the block rings at 1e4 times the stable kinetic energy without a NaN or a
// runaway (3000 steps "completed" before the energy watchdog). The watchdog (apps/src/runner.cpp
// EnergyWatchdog) stops it when its kinetic + elastic energy has grown by more than the work of
// gravity and its initial energy allow; run.json names the step, the energy and the fastest
// particle. The stable runs' largest gain is recorded as run.energy_gain_ratio_max: measured
// 9e-5 (0.5 bound) to 0.015 (3 bounds, forced) of the allowance, against 478 when stopped.
TEST_F(Extremes, DtForcedAtFourBoundsIsStoppedByTheEnergyWatchdog) {
  const Outcome o = run(kBlock, "--set time.dt=" + num(4 * bound) + " --set time.force_dt=true --set time.steps=3000");
  EXPECT_EQ(o.code, 1) << o.output;
  EXPECT_NE(o.status.find("the scene made energy"), std::string::npos) << o.status;
  EXPECT_NE(o.status.find("at step"), std::string::npos) << o.status;
  EXPECT_NE(o.status.find("the fastest particle is"), std::string::npos) << o.status;
  EXPECT_TRUE(o.probes_finite);
  // The stable runs stay far inside the allowance: at the bound, and forced at 2 bounds.
  for (double f : {1.0, 2.0}) {
    const Outcome s = run(kBlock, "--set time.dt=" + num(f * bound) + " --set time.force_dt=true --set time.steps=3000");
    EXPECT_EQ(s.code, 0) << f << " bounds\n" << s.output;
    const auto info = nlohmann::json::parse(std::ifstream(dir / "out" / "run.json"));
    EXPECT_EQ(info["run"]["energy_watchdog"], "on");
    // (a tenth of the allowance: the measured 0.002 and 0.0065 with room for other machines' round-off)
    EXPECT_LT(info["run"]["energy_gain_ratio_max"].get<double>(), 0.1) << f << " bounds";
  }
}

TEST_F(Extremes, MaterialRangesAreStable) {
  struct Row {
    std::string what, args;
    double E;  // the block's modulus, for its settling bound
  };
  const std::vector<Row> rows = {
      {"E = 1 kPa", "--set materials[0].E=1e3", 1e3},
      {"E = 100 GPa", "--set materials[0].E=1e11", 1e11},
      {"nu = 0.49", "--set materials[0].nu=0.49", 1e8},
      {"nu = 0.499", "--set materials[0].nu=0.499", 1e8},
      {"stiffness contrast 1e4 (block 1 MPa on a 10 GPa base)", "--set materials[0].E=1e6 --set materials[1].E=1e10", 1e6},
      {"eps_limit = 1e-12: every yielding particle detaches at once", "--set materials[0].eps_limit=1e-12", 1e8},
      {"eps_limit = 1", "--set materials[0].eps_limit=1.0", 1e8},
  };
  for (const auto& r : rows) expect_stable(run(kBlock, r.args), settling_bound(r.E), r.what);
}

TEST_F(Extremes, OneAndTwoParticlesAndAFastBodyAreStable) {
  // a single particle (and a 2-particle pair) in free fall: no neighbour, no correction; the
  // kinetic energy is the free fall's, m g^2 t^2 / 2 (0.2 kg/m, t = 300 dt) within 1%
  for (const auto& [shape, m] : {std::pair{"max = [0.01, 0.01]", 0.2}, std::pair{"max = [0.02, 0.01]", 0.4}}) {
    std::string text = replace(kBlock, "max = [0.1, 0.1]", shape);
    text = text.substr(0, text.find("[[bodies]]\nname = \"base\"")) + text.substr(text.find("[time]"));
    const Outcome o = run(text, "");
    const double t = 300 * 1.15635e-5, ke = 0.5 * m * 9.81 * 9.81 * t * t;
    expect_stable(o, 1.01 * ke, shape);
    EXPECT_NEAR(o.ke_max, ke, 0.01 * ke) << shape;
  }
  // A body thrown at 300 m/s (above its own c_p of 259 m/s) leaves the scene: 0.35 d a step,
  // under the runaway limit; it flies on, intact.
  expect_stable(run(kBlock, "--set 'solid.gravity=[0.0,0.0]' --set 'bodies[0].velocity=[300.0,0.0]' --set time.steps=2000"),
                0.5 * 20 * 300 * 300 * 1.001, "a fast body");
}

TEST_F(Extremes, PermeabilityFrom1e12To1IsStable) {
  // 200 steps from rest of a column whose pore pressure starts at zero: the water settles the
  // skeleton; the bound on the kinetic energy is the column's potential energy m g H / 2 =
  // 2000 * 3 * 9.81 * 1.5 = 88 kJ/m (no state reached from rest by gravity exceeds it).
  for (const char* k : {"1e-12", "1e-6", "1.0"})
    expect_stable(run(kColumn, std::string("--set water.permeability=") + k), 8.8e4, std::string("k = ") + k);
}

TEST_F(Extremes, TenMillionParticlesBeyondTheMemoryAreRefusedBeforeAllocating) {
  // 1.6e7 particles (8.1 GiB estimated) against a 100 MiB limit: refused from the estimate, before
  // a particle is made (the run takes well under a second).
  const Outcome o = run(kBlock, "--set particles.spacing=3e-5", "GEOSPH_MEMORY_LIMIT_MIB=100 ");
  EXPECT_EQ(o.code, 2) << o.output;
  EXPECT_NE(o.output.find("more than the 0.0977 GiB available"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("1.58e+07 particles"), std::string::npos) << o.output;
}
