// End-to-end checks of the geosph program on the demonstration case: outputs exist and are
// complete, a run resumed from a checkpoint ends bit-identical to an uninterrupted one, and bad
// input gives a clear message and the documented exit code, with no output directory left behind.
#include <gtest/gtest.h>

#include <cstring>
#include <algorithm>
#include <map>

#include <cmath>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <tuple>
#include <fstream>
#include <sstream>
#include <utility>

#include <hdf5.h>

#include "geosph/core/io/checkpoint.hpp"
#include "geosph_test/shell.hpp"
#include "geosph/parallel/communicator.hpp"

namespace fs = std::filesystem;

namespace {
const fs::path program = fs::path(GEOSPH_BINARY_DIR) / "apps" / "geosph";

using Result = geosph_test::ShellResult;

/// The program with environment assignments ("NAME=value ") before it.
Result run_env(const std::string& env, const std::string& args) { return geosph_test::run_shell(env + program.string() + " " + args); }
Result run(const std::string& args) { return run_env("", args); }

class ProgramTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("geosph_prog_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path write_case(const std::string& text) {
    const fs::path p = dir / "case.toml";
    std::ofstream(p) << text;
    return p;
  }
  /// Runs case c to its end (full/), to step `half` (half/), and from half's checkpoint to its end
  /// (rest/); expects every field of rest's last checkpoint within rel of its largest value of
  /// full's (index fields equal). Returns {full, rest}.
  std::pair<geosph::io::Checkpoint, geosph::io::Checkpoint> resume_against_uninterrupted(const fs::path& c, int half,
                                                                                         double rel) {
    EXPECT_EQ(run("run " + c.string() + " --out " + (dir / "full").string() + " --quiet --device serial").code, 0);
    EXPECT_EQ(run("run " + c.string() + " --out " + (dir / "half").string() + " --quiet --device serial --set time.steps=" +
                  std::to_string(half)).code,
              0);
    const auto r = run("run " + c.string() + " --out " + (dir / "rest").string() + " --quiet --device serial --resume " +
                       (dir / "half" / "checkpoint.h5").string());
    EXPECT_EQ(r.code, 0) << r.output;
    auto a = geosph::io::read_checkpoint(dir / "full" / "checkpoint.h5");
    auto b = geosph::io::read_checkpoint(dir / "rest" / "checkpoint.h5");
    EXPECT_EQ(a.step, b.step);
    EXPECT_DOUBLE_EQ(a.time, b.time);
    EXPECT_EQ(a.fields.size(), b.fields.size());
    for (std::size_t k = 0; k < std::min(a.fields.size(), b.fields.size()); ++k) {
      EXPECT_EQ(a.fields[k].name, b.fields[k].name);
      EXPECT_EQ(a.fields[k].index, b.fields[k].index) << a.fields[k].name;
      EXPECT_EQ(a.fields[k].real.size(), b.fields[k].real.size()) << a.fields[k].name;
      double scale = 0, diff = 0;
      for (std::size_t j = 0; j < std::min(a.fields[k].real.size(), b.fields[k].real.size()); ++j) {
        scale = std::max(scale, std::abs(a.fields[k].real[j]));
        diff = std::max(diff, std::abs(a.fields[k].real[j] - b.fields[k].real[j]));
      }
      EXPECT_LE(diff, rel * scale) << a.fields[k].name;
    }
    return {std::move(a), std::move(b)};
  }
  fs::path dir;
};

const char* small_case = R"([case]
name = "small"
dimension = 3
[particles]
spacing = 0.01
skin_factor = 0.3
[[bodies]]
name = "block"
density = 2000.0
shape = { type = "box", min = [0.0, 0.0, 0.0], max = [0.1, 0.08, 0.06] }
[[bodies]]
name = "tube"
density = 1000.0
shape = { type = "hollow_cylinder", centre = [0.05, 0.04, 0.07], radius = 0.04, inner_radius = 0.02, length = 0.05 }
[motion]
angular_velocity = 2.0
centre = [0.05, 0.04, 0.0]
velocity = [0.0, 0.0, 0.01]
[time]
dt = 2e-3
steps = 40
[output]
snapshot_every = 10
fields = ["v", "density", "body"]
probe_every = 4
checkpoint_every = 20
)";
}  // namespace

TEST_F(ProgramTest, RunWritesCompleteOutputs) {
  const auto c = write_case(small_case);
  const auto r = run("run " + c.string() + " --out " + (dir / "out").string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"run.json", "probes.csv", "particles.xdmf", "checkpoint.h5", "particles_000004.h5"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  for (const auto& e : fs::directory_iterator(dir / "out"))
    EXPECT_NE(e.path().extension(), ".partial") << "left-over partial file " << e.path();
  const auto j = nlohmann::json::parse(std::ifstream(dir / "out" / "run.json"));
  EXPECT_EQ(j["run"]["status"], "completed");
  EXPECT_EQ(j["run"]["steps"], 40);
  EXPECT_GT(j["performance"]["mips"].get<double>(), 0.0);
  EXPECT_GT(j["neighbours"]["builds"].get<int>(), 1);  // the motion forces Verlet rebuilds
  // Probe rows: header + steps 0, 4, ..., 40.
  std::ifstream probes(dir / "out" / "probes.csv");
  int lines = 0;
  for (std::string l; std::getline(probes, l);) ++lines;
  EXPECT_EQ(lines, 1 + 11);
}

TEST_F(ProgramTest, InteriorKernelDensityEqualsMaterialDensity) {
  // On a regular lattice the cubic-spline sum over 26 neighbours reproduces rho to ~1%: the
  // kernel's lattice quadrature error at h_inf = 1.99 d. A wrong kernel norm or a missing
  // neighbour would be off by far more.
  const auto c = write_case(small_case);
  ASSERT_EQ(run("run " + c.string() + " --out " + (dir / "out").string() + " --quiet --set time.steps=0").code, 0);
  const auto ck = geosph::io::read_checkpoint(dir / "out" / "checkpoint.h5");
  const geosph::io::OwnedField *rho = nullptr, *body = nullptr, *x = nullptr;
  for (const auto& f : ck.fields) {
    if (f.name == "density") rho = &f;
    if (f.name == "body") body = &f;
    if (f.name == "x") x = &f;
  }
  ASSERT_TRUE(rho && body && x);
  int interior = 0;
  for (geosph::Index i = 0; i < rho->n; ++i) {
    const double px = x->real[3 * i], py = x->real[3 * i + 1], pz = x->real[3 * i + 2];
    if (body->index[i] == 0 && px > 0.025 && px < 0.075 && py > 0.025 && py < 0.055 && pz > 0.02 && pz < 0.04) {
      EXPECT_NEAR(rho->real[i] / 2000.0, 1.0, 0.02) << "particle " << i;
      ++interior;
    }
  }
  EXPECT_GT(interior, 0);
}

TEST_F(ProgramTest, ResumedRunMatchesUninterruptedRun) {
  const auto c = write_case(small_case);
  ASSERT_EQ(run("run " + c.string() + " --out " + (dir / "full").string() + " --quiet --device serial").code, 0);
  ASSERT_EQ(run("run " + c.string() + " --out " + (dir / "half").string() + " --quiet --device serial --set time.steps=20").code, 0);
  const auto r = run("run " + c.string() + " --out " + (dir / "rest").string() + " --quiet --device serial --resume " +
                     (dir / "half" / "checkpoint.h5").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto a = geosph::io::read_checkpoint(dir / "full" / "checkpoint.h5");
  const auto b = geosph::io::read_checkpoint(dir / "rest" / "checkpoint.h5");
  EXPECT_EQ(a.step, 40);
  EXPECT_EQ(b.step, 40);
  EXPECT_DOUBLE_EQ(a.time, b.time);
  ASSERT_EQ(a.fields.size(), b.fields.size());
  for (std::size_t k = 0; k < a.fields.size(); ++k) {
    EXPECT_EQ(a.fields[k].name, b.fields[k].name);
    EXPECT_EQ(a.fields[k].real, b.fields[k].real) << a.fields[k].name;  // bit-identical
    EXPECT_EQ(a.fields[k].index, b.fields[k].index) << a.fields[k].name;
  }
}

// --wall-limit: a run stopped on time (here after its first step: the limit is passed before it)
// exits 5 with that step's checkpoint, a snapshot, its probe row and run.json saying where it
// stopped and how long it ran; resumed in place from that checkpoint, it ends bit-identical to
// the uninterrupted run (the kinematic demo: as ResumedRunMatchesUninterruptedRun).
TEST_F(ProgramTest, WallLimitStopsWithACheckpointToGoOnFrom) {
  const auto c = write_case(small_case);
  ASSERT_EQ(run("run " + c.string() + " --out " + (dir / "full").string() + " --quiet --device serial").code, 0);
  const auto w = dir / "w";
  const auto r = run("run " + c.string() + " --out " + w.string() + " --quiet --device serial --wall-limit 1e-6");
  ASSERT_EQ(r.code, 5) << r.output;
  const auto stopped = geosph::io::read_checkpoint(w / "checkpoint.h5");
  EXPECT_EQ(stopped.step, 1);
  {
    const auto j = nlohmann::json::parse(std::ifstream(w / "run.json"));
    EXPECT_NE(j["run"]["status"].get<std::string>().find("stopped at the wall limit"), std::string::npos) << j["run"]["status"];
    EXPECT_EQ(j["run"]["steps"].get<int>(), 1);
    EXPECT_GT(j["performance"]["wall_seconds"].get<double>(), 0.0);
    std::ifstream probes(w / "probes.csv");
    std::string line, last;
    while (std::getline(probes, line))
      if (!line.empty()) last = line;
    const auto after_time = last.substr(last.find(',') + 1);  // (columns: t, step, ...)
    EXPECT_EQ(after_time.substr(0, after_time.find(',')), "1") << "the probe row of the step it stopped at: " << last;
    EXPECT_TRUE(fs::exists(w / "particles_000001.h5"));
  }
  const auto rest = run("run " + c.string() + " --out " + w.string() + " --quiet --device serial --resume " +
                        (w / "checkpoint.h5").string());
  ASSERT_EQ(rest.code, 0) << rest.output;
  const auto a = geosph::io::read_checkpoint(dir / "full" / "checkpoint.h5");
  const auto b = geosph::io::read_checkpoint(w / "checkpoint.h5");
  EXPECT_EQ(b.step, 40);
  EXPECT_DOUBLE_EQ(a.time, b.time);
  ASSERT_EQ(a.fields.size(), b.fields.size());
  for (std::size_t k = 0; k < a.fields.size(); ++k) {
    EXPECT_EQ(a.fields[k].real, b.fields[k].real) << a.fields[k].name;  // bit-identical
    EXPECT_EQ(a.fields[k].index, b.fields[k].index) << a.fields[k].name;
  }
}

// A solid case the resume tests share: a Mohr-Coulomb sample with an initial stress, a supported
// base and a plate moving onto it.
const char* const solid_resume_case = R"([case]
name = "solid-resume"
dimension = 2
[particles]
spacing = 0.01
[material]
model = "mohr_coulomb"
E = 1e7
nu = 0.3
cohesion = 2e4
friction_angle = 30.0
eps_limit = 0.05
[[bodies]]
name = "sample"
density = 2000.0
initial_stress = [-1e4, -1e4, -1e4]
shape = { type = "box", min = [0.0, 0.0], max = [0.1, 0.1] }
[[bodies]]
name = "plate"
density = 2000.0
kind = "tool"
velocity = [0.0, -1.0]
shape = { type = "box", min = [-0.01, 0.115], max = [0.11, 0.135] }
[[constraints]]
body = "sample"
region = { type = "box", min = [0.0, 0.0], max = [0.1, 0.015] }
fix = ["x", "y"]
[time]
steps = 60
[output]
checkpoint_every = 0
)";

// A solid case (Mohr-Coulomb sample with an initial stress, a supported base, a moving tool)
// resumed from its step-20 checkpoint ends where the uninterrupted run ends. Not bit-identical:
// the resumed solid's constructor runs one stress pass at the checkpoint positions, so the next
// push-forward uses dF = F F^-1, the identity to round-off; every field must agree to 1e-9 of
// its largest value (a resume that re-applied the initial stress or the velocities would differ
// at O(1)).
TEST_F(ProgramTest, ResumedSolidRunMatchesUninterruptedRun) {
  const auto c = write_case(solid_resume_case);
  const auto [a, b] = resume_against_uninterrupted(c, 30, 1e-9);
  EXPECT_EQ(b.step, 60);
}

// A coupled case (saturated column on a dry base, geostatic stage, an excavated corner, a pressure
// zone whose table steps between the two halves, two point probes) resumed from its step-30
// checkpoint ends where the uninterrupted run ends. The resumed run must skip the stage and the
// excavation, keep the grains-only mass, continue the zone's clock (reset to 0 it would hold the
// first pressure past t = 0.016 s) and follow the same probe particles. Not bit-identical: the
// resumed water rebuilds its AMG hierarchy at the checkpoint (setup_interval), so each later
// solve converges along another path to the PPE tolerance (rtol 1e-12 here); every field must
// agree to 1e-7 of its largest value, while any of the mistakes above differs at O(1) (the
// zone's step is 20 kPa, the mass a factor 2).
TEST_F(ProgramTest, ResumedWaterRunMatchesUninterruptedRun) {
  const auto c = write_case(R"([case]
name = "water-resume"
dimension = 2
[particles]
spacing = 0.25
[[materials]]
name = "clay"
model = "mohr_coulomb"
E = 20e6
nu = 0.3
cohesion = 2e4
friction_angle = 26
[[materials]]
name = "base"
model = "mohr_coulomb"
E = 20e6
nu = 0.3
cohesion = 1e9
friction_angle = 26
[solid]
gravity = [0.0, -9.81]
[[bodies]]
name = "soil"
density = 2000
material = "clay"
shape = { type = "box", min = [0.0, 0.0], max = [2.0, 3.0] }
[[bodies]]
name = "base"
density = 2000
material = "base"
shape = { type = "box", min = [0.0, -0.5], max = [2.0, 0.0] }
[[constraints]]
body = "base"
region = { type = "box", min = [-1.0, -1.0], max = [3.0, 0.0] }
fix = ["x", "y"]
[[constraints]]
body = "soil"
region = { type = "box", min = [-1.0, -1.0], max = [0.2, 4.0] }
fix = ["x"]
[[constraints]]
body = "soil"
region = { type = "box", min = [1.8, -1.0], max = [3.0, 4.0] }
fix = ["x"]
[water]
porosity = 0.5
permeability = 1e-6
geostatic_iterations = 100
geostatic_permeability = 0.1
excavation_relaxation_iterations = 20
[water.ppe]
rtol = 1e-12
[[water.bodies]]
name = "base"
dry = true
[[water.zones]]
min = [0.9, 0.9]
max = [1.4, 1.4]
times = [0.0, 0.016]
pressures = [10e3, 30e3]
interpolation = "step"
[[excavation]]
region = { type = "box", min = [-1.0, 2.4], max = [0.6, 4.0] }
[[probes]]
name = "mid"
point = [1.125, 1.625]
[[probes]]
name = "top"
point = [1.625, 2.875]
[time]
dt = 4e-4
steps = 60
[output]
probe_every = 10
)");
  const auto [a, b] = resume_against_uninterrupted(c, 30, 1e-7);
  EXPECT_EQ(b.step, 60);
  EXPECT_EQ(a.metadata.at("water.probe_particles"), b.metadata.at("water.probe_particles"));
  bool pressure_seen = false;
  for (const auto& f : a.fields) pressure_seen = pressure_seen || f.name == "p";
  EXPECT_TRUE(pressure_seen);
  // The probes' last rows (t = 0.024 s) agree too: same particles, same state.
  auto last_row = [](const fs::path& f) {
    std::ifstream in(f);
    std::string l, last;
    while (std::getline(in, l))
      if (!l.empty()) last = l;
    std::vector<double> v;
    std::stringstream ss(last);
    for (std::string item; std::getline(ss, item, ',');) v.push_back(std::stod(item));
    return v;
  };
  const auto pa = last_row(dir / "full" / "probes.csv"), pb = last_row(dir / "rest" / "probes.csv");
  ASSERT_EQ(pa.size(), pb.size());
  ASSERT_GT(pa.size(), 10u);
  EXPECT_NEAR(pa[0], 0.024, 1e-12);
  for (std::size_t k = 0; k < pa.size(); ++k) {
    if (k == 4 || k == 5) continue;  // ppe_iterations / residual of the last solve: the solver's path
    EXPECT_NEAR(pa[k], pb[k], 1e-6 * (std::abs(pa[k]) + 1.0)) << "probe column " << k;
  }
  const auto j = nlohmann::json::parse(std::ifstream(dir / "rest" / "run.json"));
  EXPECT_EQ(j["water"]["geostatic_steps"], 0);  // the stage ran once, before the checkpoint
  // A checkpoint without the water's fields (a run of a solid case) is refused, naming the file.
  const fs::path dry = dir / "dry.toml";
  // The same case name and bodies as the water case, so that the resume reaches the field check
  // (a checkpoint of another case or particle set is refused before it:
  // ResumeRefusesACheckpointOfAnotherCase).
  std::ofstream(dry) << R"([case]
name = "water-resume"
dimension = 2
[particles]
spacing = 0.25
[[materials]]
name = "clay"
model = "mohr_coulomb"
E = 20e6
nu = 0.3
cohesion = 2e4
friction_angle = 26
[[materials]]
name = "base"
model = "mohr_coulomb"
E = 20e6
nu = 0.3
cohesion = 1e9
friction_angle = 26
[[bodies]]
name = "soil"
density = 2000
material = "clay"
shape = { type = "box", min = [0.0, 0.0], max = [2.0, 3.0] }
[[bodies]]
name = "base"
density = 2000
material = "base"
shape = { type = "box", min = [0.0, -0.5], max = [2.0, 0.0] }
[time]
dt = 4e-4
steps = 2
)";
  ASSERT_EQ(run("run " + dry.string() + " --out " + (dir / "dry").string() + " --quiet --device serial").code, 0);
  const auto bad = run("run " + c.string() + " --out " + (dir / "bad").string() + " --quiet --device serial --resume " +
                       (dir / "dry" / "checkpoint.h5").string());
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("no pore-water fields"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("checkpoint.h5"), std::string::npos) << bad.output;
}

TEST_F(ProgramTest, OpenMPAndSerialAgree) {
  const auto c = write_case(small_case);
  ASSERT_EQ(run("run " + c.string() + " --out " + (dir / "s").string() + " --quiet --device serial").code, 0);
  ASSERT_EQ(run("run " + c.string() + " --out " + (dir / "o").string() + " --quiet --device cpu --threads 2").code, 0);
  const auto a = geosph::io::read_checkpoint(dir / "s" / "checkpoint.h5");
  const auto b = geosph::io::read_checkpoint(dir / "o" / "checkpoint.h5");
  for (std::size_t k = 0; k < a.fields.size(); ++k) EXPECT_EQ(a.fields[k].real, b.fields[k].real) << a.fields[k].name;
}

TEST_F(ProgramTest, BadInputIsAClearErrorWithExitCode2) {
  struct Bad {
    std::string edit, expect;
  };
  const std::string good = small_case;
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  const std::vector<Bad> cases = {
      {replace("dt = 2e-3", "dt = -2e-3"), "case.toml:20:6: time.dt: expected a number > 0"},
      {replace("snapshot_every", "snapshot_evry"), "output.snapshot_evry: unknown key"},
      {replace("dimension = 3", "dimension = \"three\""), "case.dimension"},
      {replace("\"box\"", "\"sphere\""), "bodies[0].shape.type"},
      {replace("\"density\", \"body\"", "\"density\", \"pressure\""), "no particle field 'pressure'"},
      {replace("max = [0.1, 0.08, 0.06]", "max = [0.1, 0.08]"), "bodies[0].shape.max: expected 3 numbers"},
  };
  for (const auto& b : cases) {
    const auto c = write_case(b.edit);
    const auto r = run("run " + c.string() + " --out " + (dir / "bad").string() + " --quiet");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(b.expect), std::string::npos) << "expected '" << b.expect << "' in: " << r.output;
    EXPECT_FALSE(fs::exists(dir / "bad" / "run.json")) << b.expect;
  }
  const auto missing = run("run " + (dir / "nope.toml").string() + " --quiet");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.output.find("nope.toml"), std::string::npos) << missing.output;
  const auto overrides = run("run " + write_case(small_case).string() + " --set time.dt=abc --quiet --out " + (dir / "bad").string());
  EXPECT_EQ(overrides.code, 2);
  EXPECT_NE(overrides.output.find("--set time.dt=abc"), std::string::npos) << overrides.output;
}

// Issue 26: non-finite numbers (case file and --set, vector components too), a case name that
// is a path, --version, an unknown sub-command and an unbounded --threads: each a clear message,
// exit code 2 (--version: 0), and no output directory.
TEST_F(ProgramTest, NonFiniteValuesNamesAndCommandLineAreCheckedCleanly) {
  const auto c = write_case(small_case);
  struct Bad {
    std::string args, expect;
  };
  const std::vector<Bad> bad = {
      {"check " + c.string() + " --set time.dt=inf", "time.dt: expected a number > 0 (finite), got inf"},
      {"check " + c.string() + " --set time.dt=nan", "time.dt: expected a number > 0 (finite), got nan"},
      {"run " + c.string() + " --quiet --out " + (dir / "bad").string() + " --set time.dt=inf", "(finite)"},
      {"check " + c.string() + " --set 'case.name=\"../up\"'", "case.name: is a name, not a path"},
      {"check " + c.string() + " --set 'case.name=\"\"'", "case.name: must not be empty"},
      {"check " + c.string() + " --set 'case.name=\"a/b\"'", "case.name: is a name, not a path"},
      {"check " + c.string() + " --set 'case.name=\"..\"'", "case.name: is a name, not a path"},
      {"check " + c.string() + " --set 'case.name=\"" + std::string(101, 'a') + "\"'", "case.name: at most 100 characters"},
      {"check " + c.string() + " --set 'case.name=\"two\\nlines\"'", "case.name: must not hold control characters"},
      {"check " + c.string() + " --set 'case.name=\"   \"'", "case.name: must not be blanks only"},
      {"check " + c.string() + " --set 'case.name=\"-rf\"'", "case.name: must not start with '-'"},
      {"frobnicate " + c.string(), "unknown sub-command 'frobnicate'"},
      {"run " + c.string() + " --quiet --threads 100000 --out " + (dir / "bad").string(), "--threads"},
      {"run " + write_case(std::string(small_case) + "[[probes]]\nname = \"a\"\npoint = [0.0, 0.0, 0.0]\n").string() +
           " --quiet --out " + (dir / "bad").string(),
       "[[probes]] need a solid or water case"},
  };
  for (const auto& b : bad) {
    const auto r = run(b.args);
    EXPECT_EQ(r.code, 2) << b.args << ": " << r.output;
    EXPECT_NE(r.output.find(b.expect), std::string::npos) << "expected '" << b.expect << "' in: " << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "bad"));
  const auto v = run("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.output.find("geosph 0.1.0 (git "), std::string::npos) << v.output;
}

// `geosph run` under a launcher (mpirun sets OMPI_COMM_WORLD_SIZE; MPICH PMI_SIZE; srun
// SLURM_STEP_NUM_TASKS) is one run on the ranks MPI gives it (program_ranks_test runs it under
// mpiexec). Where it cannot be (a build without MPI; an MPI that sees another number of ranks
// than the launcher started, as here, where the variables are set without a launcher) it refuses
// before it reads the case: exit code 2, a message from rank 0 only, no output directory. A
// launcher of one rank runs as usual.
TEST_F(ProgramTest, RunUnderALauncherIsOneRunOnItsRanks) {
  const auto c = write_case(small_case);
  for (const std::string env : {"OMPI_COMM_WORLD_SIZE=4 OMPI_COMM_WORLD_RANK=0", "PMI_SIZE=2 PMI_RANK=0",
                                "SLURM_STEP_NUM_TASKS=3 SLURM_PROCID=0"}) {
    const auto r = run_env(env + " ", "run " + c.string() + " --quiet --out " + (dir / "ranks").string());
    if (geosph::par::built_with_mpi()) {
      // MPI sees one rank where the launcher's variables say more (as with an MPI that is not
      // the launcher's): refused, lest N whole runs write one directory
      EXPECT_EQ(r.code, 2) << env << ": " << r.output;
      EXPECT_NE(r.output.find("but this geosph's MPI sees 1"), std::string::npos) << env << ": " << r.output;
      EXPECT_FALSE(fs::exists(dir / "ranks")) << env;
    } else {
      EXPECT_EQ(r.code, 2) << env << ": " << r.output;
      EXPECT_NE(r.output.find("MPI ranks, but this geosph was built without MPI"), std::string::npos) << env << ": " << r.output;
      EXPECT_FALSE(fs::exists(dir / "ranks")) << env;
    }
    fs::remove_all(dir / "ranks");
  }
  {
    const auto quiet_rank = run_env("OMPI_COMM_WORLD_SIZE=4 OMPI_COMM_WORLD_RANK=2 ", "run " + c.string() + " --quiet --out " + (dir / "ranks").string());
    EXPECT_EQ(quiet_rank.code, 2);
    EXPECT_EQ(quiet_rank.output.find("MPI ranks"), std::string::npos) << "only rank 0 speaks: " << quiet_rank.output;
  }
  const auto one = run_env("OMPI_COMM_WORLD_SIZE=1 OMPI_COMM_WORLD_RANK=0 ", "run " + c.string() + " --quiet --out " + (dir / "one").string());
  EXPECT_EQ(one.code, 0) << one.output;
}

// A checkpoint belongs to its case (issue 26): --resume refuses one of another case name,
// dimension, particle spacing or body (shape, density, kind, material), naming what differs, and
// writes nothing; steps may change.
TEST_F(ProgramTest, ResumeRefusesACheckpointOfAnotherCase) {
  const auto c = write_case(small_case);
  ASSERT_EQ(run("run " + c.string() + " --out " + (dir / "a").string() + " --quiet").code, 0);
  const std::string ck = " --resume " + (dir / "a" / "checkpoint.h5").string() + " --quiet --out " + (dir / "b").string();
  const auto other = run("run " + c.string() + ck + " --set 'case.name=\"other\"'");
  EXPECT_EQ(other.code, 2) << other.output;
  EXPECT_NE(other.output.find("belongs to case 'small', not 'other'"), std::string::npos) << other.output;
  const auto spacing = run("run " + c.string() + ck + " --set particles.spacing=0.02");
  EXPECT_EQ(spacing.code, 2) << spacing.output;
  EXPECT_NE(spacing.output.find("particles.spacing is 0.01, the case's 0.02"), std::string::npos) << spacing.output;
  // A changed shape or density would resume the old particles under the new case's name: refused.
  const auto shape = run("run " + c.string() + ck + " --set bodies[0].density=1234");
  EXPECT_EQ(shape.code, 2) << shape.output;
  EXPECT_NE(shape.output.find("the checkpoint's bodies[0].density differs"), std::string::npos) << shape.output;
  EXPECT_FALSE(fs::exists(dir / "b" / "run.json"));
  const auto longer = run("run " + c.string() + ck + " --set time.steps=60");
  EXPECT_EQ(longer.code, 0) << longer.output;
}

namespace {
std::string file_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

// A run resumed in place (--resume names the checkpoint in --out itself) continues that
// directory's snapshot numbering and probe file (issue 26). The directory is made to look like a
// run killed at step 30 after its step-20 checkpoint: outputs to step 30, probes in the .partial
// file, the checkpoint of step 20. The resumed run must drop the rows and snapshots past step
// 20, continue from there without an --overwrite, and end with the uninterrupted run's probe
// file byte for byte (this case is bit-identical on resume) and its snapshot series, step by step.
TEST_F(ProgramTest, ResumedInPlaceContinuesTheSnapshotsAndTheProbeFile) {
  const auto c = write_case(small_case);
  ASSERT_EQ(run("run " + c.string() + " --out " + (dir / "full").string() + " --quiet --device serial").code, 0);
  ASSERT_EQ(run("run " + c.string() + " --out " + (dir / "cut").string() + " --quiet --device serial --set time.steps=30").code, 0);
  ASSERT_EQ(run("run " + c.string() + " --out " + (dir / "h20").string() + " --quiet --device serial --set time.steps=20").code, 0);
  fs::copy_file(dir / "h20" / "checkpoint.h5", dir / "cut" / "checkpoint.h5", fs::copy_options::overwrite_existing);
  fs::rename(dir / "cut" / "probes.csv", dir / "cut" / "probes.csv.partial");
  ASSERT_TRUE(fs::exists(dir / "cut" / "particles_000003.h5"));  // step 30, past the checkpoint

  const auto r = run("run " + c.string() + " --out " + (dir / "cut").string() + " --quiet --device serial --resume " +
                     (dir / "cut" / "checkpoint.h5").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_FALSE(fs::exists(dir / "cut" / "probes.csv.partial"));
  EXPECT_EQ(file_text(dir / "cut" / "probes.csv"), file_text(dir / "full" / "probes.csv"));
  // Snapshots 0-4 at steps 0, 10, 20, 30, 40 as in the uninterrupted run (the XDMF names the
  // same steps and times), and no sixth.
  const std::string xf = file_text(dir / "full" / "particles.xdmf"), xc = file_text(dir / "cut" / "particles.xdmf");
  EXPECT_EQ(xc, xf);
  EXPECT_TRUE(fs::exists(dir / "cut" / "particles_000004.h5"));
  EXPECT_FALSE(fs::exists(dir / "cut" / "particles_000005.h5"));
  const std::string json = file_text(dir / "cut" / "run.json");
  EXPECT_NE(json.find("\"resumed_in_place\": true"), std::string::npos) << json;
  EXPECT_NE(json.find("\"resumed_at_step\": 20"), std::string::npos) << json;
  // The case differs from the checkpoint's (steps = 20 there, 40 here): run.json lists the key.
  EXPECT_NE(json.find("\"resumed_overrides\": \"time.steps\""), std::string::npos) << json;
}

// An output that cannot be written mid-run ends the run with exit code 3 and run.json saying so
// (issue 26). The second snapshot's name is taken by a directory, so its rename fails (as a full
// disk or a vanished directory would make it fail; a directory is used because the tests may run
// as root, whom a read-only mode does not stop). The files written before stay complete.
TEST_F(ProgramTest, AnOutputThatCannotBeWrittenEndsTheRunWithCode3) {
  const auto c = write_case(small_case);
  fs::create_directories(dir / "o" / "particles_000001.h5" / "blocker");
  const auto r = run("run " + c.string() + " --out " + (dir / "o").string() + " --quiet --device serial");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("cannot write the output"), std::string::npos) << r.output;
  const auto json = nlohmann::json::parse(file_text(dir / "o" / "run.json"));
  const std::string status = json["run"]["status"];
  EXPECT_EQ(status.rfind("failed: cannot write the output", 0), 0u) << status;
  EXPECT_EQ(json["run"]["final_step"].get<int>(), 10);  // the step of the snapshot that failed
  EXPECT_TRUE(fs::exists(dir / "o" / "particles_000000.h5"));
  EXPECT_TRUE(fs::exists(dir / "o" / "probes.csv"));  // closed: the rows up to the failure
  EXPECT_FALSE(fs::exists(dir / "o" / "probes.csv.partial"));
}

// Every dataset of an HDF5 file (a snapshot) as doubles, by path: what two runs' snapshots are
// compared by (the files' bytes differ by HDF5's object times).
std::map<std::string, std::vector<double>> h5_datasets(const fs::path& p) {
  std::map<std::string, std::vector<double>> out;
  const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return out;
  H5Ovisit(
      f, H5_INDEX_NAME, H5_ITER_NATIVE,
      [](hid_t loc, const char* name, const H5O_info_t* info, void* data) -> herr_t {
        if (info->type != H5O_TYPE_DATASET) return 0;
        const hid_t d = H5Dopen2(loc, name, H5P_DEFAULT);
        const hid_t sp = H5Dget_space(d);
        std::vector<double> v(std::size_t(H5Sget_simple_extent_npoints(sp)));
        H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
        H5Sclose(sp);
        H5Dclose(d);
        (*static_cast<std::map<std::string, std::vector<double>>*>(data))[name] = std::move(v);
        return 0;
      },
      &out);
  H5Fclose(f);
  return out;
}

// output.overlap (issue 20): snapshots written by a background thread while the next steps run
// hold what the direct writes hold, every dataset of every snapshot equal (the copy is taken at
// the snapshot's step; a copy taken later, or a state shared with the stepping, would differ: the
// tube turns and moves every step), with the same series file and checkpoint; run.json says
// which way the run wrote.
TEST_F(ProgramTest, OverlappedSnapshotsEqualTheDirectOnes) {
  const auto c = write_case(small_case);
  for (const char* mode : {"on", "off"}) {
    const auto r = run("run " + c.string() + " --out " + (dir / mode).string() + " --quiet --device serial --set output.overlap=\"" +
                       mode + "\"");
    ASSERT_EQ(r.code, 0) << r.output;
    const auto j = nlohmann::json::parse(file_text(dir / mode / "run.json"));
    EXPECT_EQ(j["run"]["output_overlap"].get<bool>(), std::string(mode) == "on");
    EXPECT_EQ(j["performance"]["phases"].contains("output_behind_steps"), std::string(mode) == "on");
  }
  for (int k = 0; k <= 4; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "particles_%06d.h5", k);
    const auto a = h5_datasets(dir / "on" / name), b = h5_datasets(dir / "off" / name);
    ASSERT_FALSE(a.empty()) << name;
    EXPECT_EQ(a, b) << name;
  }
  EXPECT_EQ(file_text(dir / "on" / "particles.xdmf"), file_text(dir / "off" / "particles.xdmf"));
  EXPECT_FALSE(fs::exists(dir / "on" / "particles_000005.h5"));
  const auto ck_on = h5_datasets(dir / "on" / "checkpoint.h5");
  ASSERT_FALSE(ck_on.empty());  // (two unreadable files would compare equal)
  EXPECT_EQ(ck_on, h5_datasets(dir / "off" / "checkpoint.h5"));
  // A mode that does not exist is refused, naming the key and the choices.
  const auto bad = run("run " + c.string() + " --out " + (dir / "bad").string() + " --quiet --set output.overlap=\"yes\"");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("overlap"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad" / "run.json"));
}

// An overlapped snapshot that cannot be written is found at the next output point: the run
// stops there with exit code 3, run.json names the snapshot's file, and the files written
// before stay complete (as AnOutputThatCannotBeWrittenEndsTheRunWithCode3 for direct writes).
TEST_F(ProgramTest, AnOverlappedSnapshotThatCannotBeWrittenEndsTheRunAtTheNextOutput) {
  const auto c = write_case(small_case);
  fs::create_directories(dir / "o" / "particles_000001.h5" / "blocker");
  const auto r = run("run " + c.string() + " --out " + (dir / "o").string() + " --quiet --device serial --set output.overlap=\"on\"");
  EXPECT_EQ(r.code, 3) << r.output;
  const auto json = nlohmann::json::parse(file_text(dir / "o" / "run.json"));
  const std::string status = json["run"]["status"];
  EXPECT_EQ(status.rfind("failed: cannot write the output", 0), 0u) << status;
  EXPECT_NE(status.find("particles_000001.h5"), std::string::npos) << status;
  // Step 10's snapshot failed in the background; step 20 (the next snapshot and checkpoint) found it.
  EXPECT_EQ(json["run"]["final_step"].get<int>(), 20);
  EXPECT_TRUE(fs::exists(dir / "o" / "particles_000000.h5"));
  EXPECT_FALSE(fs::exists(dir / "o" / "particles_000002.h5"));  // nothing written after the failure was known
  EXPECT_FALSE(fs::exists(dir / "o" / "checkpoint.h5"));
  EXPECT_TRUE(fs::exists(dir / "o" / "probes.csv"));
  EXPECT_FALSE(fs::exists(dir / "o" / "probes.csv.partial"));
}

// A checkpoint records what it holds (issue 26): the fields, the particle count and a hash of
// its configuration text. A file whose datasets or record were edited is refused on --resume,
// naming what is wrong, exit 2, nothing written; so is one that lacks a field the run keeps.
TEST_F(ProgramTest, ResumeRefusesACheckpointThatDisagreesWithItsRecord) {
  const auto c = write_case(solid_resume_case);

  ASSERT_EQ(run("run " + c.string() + " --out " + (dir / "a").string() + " --quiet --set time.steps=20").code, 0);
  const auto ck = geosph::io::read_checkpoint(dir / "a" / "checkpoint.h5");
  ASSERT_TRUE(ck.metadata.count("fields") && ck.metadata.count("config_hash") && ck.metadata.count("particles"));
  auto rewrite = [&](const fs::path& p, std::vector<geosph::io::OwnedField> fields, std::map<std::string, std::string> meta) {
    std::vector<geosph::io::FieldRef> refs;
    for (const auto& f : fields) refs.push_back(f.ref());
    geosph::io::write_checkpoint(p, ck.time, ck.step, ck.dimension, refs, meta);
  };
  auto resume = [&](const fs::path& p) {
    return run("run " + c.string() + " --quiet --out " + (dir / "b").string() + " --resume " + p.string());
  };
  // A dataset removed, the record left listing it.
  auto less = ck.fields;
  less.erase(std::find_if(less.begin(), less.end(), [](const auto& f) { return f.name == "eps_p"; }));
  rewrite(dir / "cut.h5", less, ck.metadata);
  const auto cut = resume(dir / "cut.h5");
  EXPECT_EQ(cut.code, 2) << cut.output;
  EXPECT_NE(cut.output.find("records the field 'eps_p' but holds no such dataset"), std::string::npos) << cut.output;
  // The configuration record edited (the hash no longer matches).
  auto meta = ck.metadata;
  meta["config"] += "\n# edited";
  rewrite(dir / "edited.h5", ck.fields, meta);
  const auto edited = resume(dir / "edited.h5");
  EXPECT_EQ(edited.code, 2) << edited.output;
  EXPECT_NE(edited.output.find("configuration record does not match its hash"), std::string::npos) << edited.output;
  // No record (an older file) and a field missing: the run would start it from its default.
  meta = ck.metadata;
  meta.erase("fields");
  rewrite(dir / "old.h5", less, meta);
  const auto old = resume(dir / "old.h5");
  EXPECT_EQ(old.code, 2) << old.output;
  EXPECT_NE(old.output.find("has no field 'eps_p', which this case's run keeps"), std::string::npos) << old.output;
  EXPECT_FALSE(fs::exists(dir / "b" / "run.json"));
  // An unsealed file (an HDF5 file, as checkpoints were before the seal) and a text file: refused
  // before HDF5 reads them.
  H5Fclose(H5Fcreate((dir / "unsealed.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  std::ofstream(dir / "text.h5") << "not a checkpoint\n";
  for (const char* f : {"unsealed.h5", "text.h5"}) {
    const auto u = resume(dir / f);
    EXPECT_EQ(u.code, 2) << u.output;
    EXPECT_NE(u.output.find("not a sealed geosph checkpoint"), std::string::npos) << u.output;
  }
  // The file as written resumes (to more steps).
  const auto good = run("run " + c.string() + " --quiet --out " + (dir / "b").string() + " --set time.steps=30 --resume " +
                        (dir / "a" / "checkpoint.h5").string());
  EXPECT_EQ(good.code, 0) << good.output;
}

// A water case checks its output fields before the geostatic stage (2000 iterations on 6840
// particles for Selborne, ~30 s here), not after it: the stage's progress line must not appear.
TEST_F(ProgramTest, WaterCaseRejectsUnknownOutputFieldBeforeTheGeostaticStage) {
  const std::string c = std::string(GEOSPH_SOURCE_DIR) + "/cases/selborne/selborne-2d.toml";
  const auto r = run("run " + c + " --out " + (dir / "bad").string() + " --set 'output.fields=[\"bogus\"]'");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("output.fields: no particle field 'bogus'"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("geostatic stage"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "bad" / "run.json"));
}

TEST_F(ProgramTest, EarlierRunIsNotOverwrittenSilently) {
  const auto c = write_case(small_case);
  ASSERT_EQ(run("run " + c.string() + " --out " + (dir / "o").string() + " --quiet --set time.steps=2").code, 0);
  const auto again = run("run " + c.string() + " --out " + (dir / "o").string() + " --quiet --set time.steps=2");
  EXPECT_EQ(again.code, 3);
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos);
  EXPECT_EQ(run("run " + c.string() + " --out " + (dir / "o").string() + " --quiet --overwrite --set time.steps=2").code, 0);
}

TEST_F(ProgramTest, CudaWithoutCudaBuildExitsWith4) {
#if defined(GEOSPH_HAVE_CUDA)
  GTEST_SKIP() << "CUDA build";
#else
  const auto r = run("run " + write_case(small_case).string() + " --device cuda --quiet --out " + (dir / "g").string());
  EXPECT_EQ(r.code, 4);
  EXPECT_NE(r.output.find("without CUDA"), std::string::npos) << r.output;
#endif
}

TEST_F(ProgramTest, CheckAndInfo) {
  const auto chk = run("check " + write_case(small_case).string());
  EXPECT_EQ(chk.code, 0) << chk.output;
  EXPECT_NE(chk.output.find("particles: "), std::string::npos);
  const auto info = run("info");
  EXPECT_EQ(info.code, 0);
  for (const char* s : {"geosph 0.1.0", "openmp: yes", "Eigen: 3.", "HDF5: 1.", "toml++: 3."})
    EXPECT_NE(info.output.find(s), std::string::npos) << s << " in " << info.output;
}

// `check` prints the run's cost (issue 23): particle-steps from the particle and step counts it
// prints, and a wall-time estimate from steps it times on this machine after a warm-up step,
// consistent with its own ms a step; --sample-steps 0 leaves the timing out.
TEST_F(ProgramTest, CheckPrintsTheRunsCostFromTimedSampleSteps) {
  const std::string disc = std::string(GEOSPH_SOURCE_DIR) + "/cases/brazilian/ring-2d-ci.toml";
  const auto chk = run("check " + disc + " --sample-steps 3");
  ASSERT_EQ(chk.code, 0) << chk.output;
  auto number_after = [&](const std::string& text, const std::string& key) {
    const auto at = text.find(key);
    EXPECT_NE(at, std::string::npos) << key << " in " << text;
    return at == std::string::npos ? std::nan("") : std::stod(text.substr(at + key.size()));
  };
  const double n = number_after(chk.output, "\nparticles: "), steps = number_after(chk.output, "\nsteps: ");
  EXPECT_EQ(n, 2096);
  EXPECT_EQ(steps, 16000);
  EXPECT_NEAR(number_after(chk.output, "\ncost: "), n * steps, 5e-3 * n * steps);  // printed to 3 significant digits
  const auto line = chk.output.find("3 sample steps here after a warm-up step");
  ASSERT_NE(line, std::string::npos) << chk.output;
  const std::string sample = chk.output.substr(line, chk.output.find('\n', line) - line);
  const double per = number_after(sample, "threads): ") * 1e-3, total = number_after(sample, "about ");
  EXPECT_GT(per, 0);
  EXPECT_NEAR(total, per * steps, 0.011 * per * steps) << sample;  // both printed to 3 significant digits
  const auto none = run("check " + disc + " --sample-steps 0");
  ASSERT_EQ(none.code, 0) << none.output;
  EXPECT_NE(none.output.find("\ncost: "), std::string::npos) << none.output;
  EXPECT_EQ(none.output.find("sample steps"), std::string::npos) << none.output;
  EXPECT_EQ(run("check " + disc + " --sample-steps -1").code, 2);
}

// `check`'s bytes per particle (docs/speed-accuracy.md "Bytes per particle"): what the steppers
// hold, by physics, against the estimate a case is admitted with. The estimate counts shape volume
// / d^D particles and an interior particle's neighbours (a body's surface particles have fewer), so
// it cannot be exact; measured 1-8% from what is held on these cases (estimate / held, bytes a
// particle, with the T pair weights the host keeps and the contact list of candidates alone:
// cantilever 583 / 550, 2D ring 730 / 726, drained Selborne 1398 / 1273; with every pair in the
// contact list 799 / 809 and 1467 / 1355; before the weights 451 / 428, 668 / 682, 1335 / 1229). The bound, 15%, fails an estimate that leaves out or
// double counts a physics' fields (contact is about 250 bytes of 680 in 2D). And contact's share
// appears exactly where the scene has contact.
TEST_F(ProgramTest, CheckReportsBytesPerParticleByPhysicsNearTheEstimate) {
  struct Case {
    std::string file;
    bool contact, water;
  };
  for (const Case& c : {Case{"loads/cantilever-mode-2d.toml", false, false}, Case{"brazilian/ring-2d-ci.toml", true, false},
                        Case{"selborne/selborne-2d-drained.toml", true, true}}) {
    const auto chk = run("check " + std::string(GEOSPH_SOURCE_DIR) + "/cases/" + c.file + " --sample-steps 1");
    ASSERT_EQ(chk.code, 0) << chk.output;
    const auto at = chk.output.find("memory held by the steppers: ");
    ASSERT_NE(at, std::string::npos) << chk.output;
    const std::string line = chk.output.substr(at, chk.output.find('\n', at) - at);
    const auto mib = line.find("MiB, ");
    const double held = std::stod(line.substr(mib + 5));
    const auto est_at = chk.output.find("the estimate: ", at);
    ASSERT_NE(est_at, std::string::npos) << chk.output;
    const double estimate = std::stod(chk.output.substr(est_at + 14));
    std::printf("[ measured ] %s: %.0f bytes a particle held, %.0f estimated\n", c.file.c_str(), held, estimate);
    EXPECT_NEAR(estimate / held, 1.0, 0.15) << line;
    EXPECT_EQ(line.find("contact ") != std::string::npos, c.contact) << line;
    EXPECT_EQ(line.find("pore water ") != std::string::npos, c.water) << line;
    EXPECT_EQ(line.find("PPE ") != std::string::npos, c.water) << line;
  }
}

// `check` of a water case: the stable bound is the one `run` uses (grains-only mass (1 - n0) rho_s,
// docs/fluid.md), computed here from the case's numbers; b = dt n g / k is printed per wet
// material with the projection the run will use: water.projection = "auto" takes the exact one at
// Selborne's b = 4.9e5 and the approximate one in the drained variant (b = 0.49, below
// fluid::exact_projection_above_b); the large-b warning comes where the approximate one runs at
// large b (docs/fluid.md, "Consolidation at large b"); a dry case gets none of it.
TEST_F(ProgramTest, CheckOfAWaterCaseGivesTheRunsBoundAndWarnsAtLargeB) {
  const auto chk = run(std::string("check ") + GEOSPH_SOURCE_DIR + "/cases/selborne/selborne-2d.toml");
  ASSERT_EQ(chk.code, 0) << chk.output;
  // Selborne: E 20 MPa, nu 0.4, rho_s 2000, n0 0.5, d 0.5, cfl 0.45, dt 1e-3, k 1e-8.
  const double M = 2e7 * 0.6 / (1.4 * 0.2), bound = 0.45 * 0.5 / std::sqrt(M / (0.5 * 2000));
  const auto at = chk.output.find("stable dt bound: ");
  ASSERT_NE(at, std::string::npos) << chk.output;
  EXPECT_NEAR(std::stod(chk.output.substr(at + 17)), bound, 1e-3 * bound) << chk.output;  // printed to 4 digits
  EXPECT_NE(chk.output.find("material 'unweathered': n0 = 0.5, k = 1e-08 m/s, b = dt n g / k = 4.91e+05"), std::string::npos)
      << chk.output;
  EXPECT_EQ(chk.output.find("material 'support': n0"), std::string::npos) << "the support body is dry\n" << chk.output;
  // The default `auto` keeps the approximate projection for this case, as for every cut slope
  // (docs/fluid.md, "Which projection a case runs").
  EXPECT_NE(chk.output.find("water.projection: approximate (auto: largest b = dt n0 g / k 4.91e+05 > 1, but the "
                            "case has an [[excavation]]"),
            std::string::npos)
      << chk.output;
  EXPECT_NE(chk.output.find("consolidation is not resolved"), std::string::npos) << chk.output;
  const std::string selborne = std::string(GEOSPH_SOURCE_DIR) + "/cases/selborne/";
  // Without the cut (and its relaxation) auto takes the exact projection at this b.
  const auto au = run("check " + selborne + "selborne-2d.toml --set 'excavation=[]' --set water.excavation_relaxation_iterations=0");
  ASSERT_EQ(au.code, 0) << au.output;
  EXPECT_NE(au.output.find("water.projection: exact (auto: largest b = dt n0 g / k 4.91e+05 > 1)"), std::string::npos)
      << au.output;
  EXPECT_NE(au.output.find("b >> 1 with the exact projection"), std::string::npos) << au.output;
  EXPECT_EQ(au.output.find("consolidation is not resolved"), std::string::npos) << au.output;
  const auto ex = run("check " + selborne + "selborne-2d.toml --set 'water.projection=\"exact\"'");
  ASSERT_EQ(ex.code, 0) << ex.output;
  EXPECT_NE(ex.output.find("water.projection: exact (as set; largest b = dt n0 g / k 4.91e+05)"), std::string::npos)
      << ex.output;
  // k = 1e-2: b = 1e-3 * 0.5 * 9.81 / 1e-2 = 0.49.
  const auto dr = run("check " + selborne + "selborne-2d-drained.toml");
  ASSERT_EQ(dr.code, 0) << dr.output;
  EXPECT_NE(dr.output.find("water.projection: approximate (auto: largest b = dt n0 g / k 0.491 <= 1"), std::string::npos)
      << dr.output;
  EXPECT_EQ(dr.output.find("b >> 1"), std::string::npos) << dr.output;
  const auto dry = run("check " + write_case(small_case).string());
  ASSERT_EQ(dry.code, 0) << dry.output;
  EXPECT_EQ(dry.output.find("b = dt n g / k"), std::string::npos) << dry.output;
}

namespace {
const char* solid_case = R"([case]
name = "squeeze"
dimension = 2
[particles]
spacing = 0.002
[material]
model = "elastic"
E = 1e8
nu = 0.3
[[bodies]]
name = "block"
density = 2000.0
shape = { type = "box", min = [0.0, 0.0], max = [0.02, 0.02] }
[[bodies]]
name = "plate"
density = 2000.0
tool = true
velocity = [0.0, -0.5]
shape = { type = "box", min = [0.0, 0.021], max = [0.02, 0.025] }
[[bodies]]
name = "base"
density = 2000.0
tool = true
shape = { type = "box", min = [0.0, -0.005], max = [0.02, -0.001] }
[time]
steps = 200
[output]
probe_every = 20
)";
/// The header's columns and the last row of a probes.csv.
struct LastProbeRow {
  std::string header;
  std::vector<std::string> columns;
  std::vector<double> values;
};
LastProbeRow last_probe_row(const fs::path& csv) {
  LastProbeRow r;
  std::ifstream probes(csv);
  std::string line, last;
  std::getline(probes, r.header);
  while (std::getline(probes, line)) last = line;
  std::stringstream hs(r.header);
  for (std::string cell; std::getline(hs, cell, ',');) r.columns.push_back(cell);
  std::stringstream ls(last);
  for (std::string cell; std::getline(ls, cell, ',');) r.values.push_back(std::stod(cell));
  return r;
}

/// x and X of a checkpoint's fields (nullptr where absent).
std::pair<const geosph::io::OwnedField*, const geosph::io::OwnedField*> positions_of(const geosph::io::Checkpoint& ck) {
  const geosph::io::OwnedField *x = nullptr, *X = nullptr;
  for (const auto& f : ck.fields) {
    if (f.name == "x") x = &f;
    if (f.name == "X") X = &f;
  }
  return {x, X};
}
}  // namespace

// --pass-times (exec/pass_times.hpp): run.json names the time loop's passes by their source line
// (relative to the tree), the sites' times add up to the busy time and lie within the loop's
// wall time (on the host a pass is part of it: a unit slip would break this), the stress pass's
// gather is launched once a step, every pass the steps count (per_step.passes) is among the
// launches, and the table is printed. Without the flag run.json has no such section.
TEST_F(ProgramTest, PassTimesNameTheLoopsPassesBySourceLine) {
  const auto c = write_case(solid_case);
  const auto r = run("run " + c.string() + " --out " + (dir / "pt").string() + " --quiet --device serial --pass-times");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("pass times, ms a step of the time loop (200 steps)"), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "pt" / "run.json"));
  const auto& perf = j.at("performance");
  ASSERT_TRUE(perf.contains("pass_times")) << perf.dump(1);
  const auto& pt = perf.at("pass_times");
  const double steps = j.at("run").at("steps").get<double>();
  ASSERT_EQ(steps, 200);
  double sum = 0, launches = 0, gather_launches = 0;
  for (const auto& [k, s] : pt.at("sites").items()) {
    const std::string site = s.at("site").get<std::string>();
    EXPECT_TRUE(site.rfind("core/", 0) == 0 || site.rfind("solid/", 0) == 0 || site.rfind("scene/", 0) == 0 ||
                site.rfind("apps/", 0) == 0)
        << site << ": not a path in the tree";
    EXPECT_NE(site.find(".hpp:"), std::string::npos) << site;
    sum += s.at("ms_per_step").get<double>();
    launches += s.at("launches").get<double>();
    if (site.rfind("solid/src/tl/tl_solid_impl.hpp:", 0) == 0) gather_launches = std::max(gather_launches, s.at("launches").get<double>());
  }
  EXPECT_NEAR(pt.at("busy_ms_per_step").get<double>(), sum, 1e-9 * sum);
  EXPECT_GT(sum, 0);
  const double loop_ms = 1e3 * (perf.at("wall_seconds").get<double>() - perf.at("phases").at("setup").get<double>()) / steps;
  EXPECT_LE(sum, loop_ms) << "the passes' time a step exceeds the loop's";
  EXPECT_EQ(gather_launches, steps) << "the solid's passes run once a step";
  EXPECT_NEAR(pt.at("launches_per_step").get<double>(), launches / steps, 1e-12);
  EXPECT_GE(launches / steps, perf.at("per_step").at("passes").get<double>());
  EXPECT_EQ(pt.at("between_ms_per_step").get<double>(), 0.0) << "host passes: none between";
  ASSERT_EQ(run("run " + c.string() + " --out " + (dir / "plain").string() + " --quiet --device serial").code, 0);
  const auto plain = nlohmann::json::parse(std::ifstream(dir / "plain" / "run.json"));
  EXPECT_FALSE(plain.at("performance").contains("pass_times"));
}

// Solid cases have point probes (issue 22; [[probes]] was read and ignored): the particle nearest
// to the point at the start, its displacement and Cauchy stress diagonal. Checked against the
// final checkpoint's x - X of the same particle, found independently (exact: the same numbers);
// the plate squeezes the block, so the top probe moves down and is in compression.
TEST_F(ProgramTest, SolidCaseProbesFollowTheirParticle) {
  const auto c = write_case(std::string(solid_case) +
                            "[[probes]]\nname = \"top\"\npoint = [0.01, 0.019]\n[[probes]]\nname = \"mid\"\npoint = [0.01, 0.01]\n");
  const auto r = run("run " + c.string() + " --out " + (dir / "s").string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  const LastProbeRow row = last_probe_row(dir / "s" / "probes.csv");
  const auto& cols = row.columns;
  const auto& v = row.values;
  auto col = [&](const std::string& n) {
    for (std::size_t k = 0; k < cols.size(); ++k)
      if (cols[k] == n) return v.at(k);
    ADD_FAILURE() << "no column " << n << " in " << row.header;
    return 0.0;
  };
  const auto ck = geosph::io::read_checkpoint(dir / "s" / "checkpoint.h5");
  const auto [x, X] = positions_of(ck);
  ASSERT_TRUE(x && X);
  for (const auto& [name, px, py] : {std::tuple<std::string, double, double>{"top", 0.01, 0.019}, {"mid", 0.01, 0.01}}) {
    std::size_t best = 0;
    double d2 = 1e30;
    for (std::size_t i = 0; i < std::size_t(X->n); ++i) {
      const double dx = X->real[2 * i] - px, dy = X->real[2 * i + 1] - py;
      if (dx * dx + dy * dy < d2) d2 = dx * dx + dy * dy, best = i;
    }
    EXPECT_DOUBLE_EQ(col(name + "_ux"), x->real[2 * best] - X->real[2 * best]) << name;
    EXPECT_DOUBLE_EQ(col(name + "_uy"), x->real[2 * best + 1] - X->real[2 * best + 1]) << name;
  }
  EXPECT_LT(col("top_uy"), 0);
  EXPECT_LT(col("top_uy"), col("mid_uy"));  // the top moves more than the middle
  EXPECT_LT(col("top_syy"), 0);             // compression
}

// A 3D water case's probes give every axis (before the twenty-third session they gave the first
// and the last, named _ux/_uy and _sxx_eff/_syy_eff, so a 3D slope with y vertical read u_z as its
// settlement: the
// twenty-third session's 3D Selborne run on the GPU showed a crest that never settled). The column
// stands on a fixed base with gravity along -y and x, z held: it settles in y only, so the y and z
// columns must differ (u_y < 0, u_z = 0 to round-off) and equal the checkpoint's x - X of the
// probe's particle, found independently (exact: the same numbers).
TEST_F(ProgramTest, WaterCaseProbesIn3DGiveEveryAxis) {
  const auto c = write_case(R"([case]
name = "column3d"
dimension = 3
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
gravity = [0.0, -9.81, 0.0]
[[bodies]]
name = "soil"
density = 2000
material = "clay"
shape = { type = "box", min = [0.0, 0.0, 0.0], max = [1.0, 3.0, 1.0] }
[[bodies]]
name = "base"
density = 2000
material = "clay"
shape = { type = "box", min = [0.0, -0.5, 0.0], max = [1.0, 0.0, 1.0] }
[[constraints]]
body = "base"
region = { type = "box", min = [-1.0, -1.0, -1.0], max = [2.0, 0.0, 2.0] }
fix = ["x", "y", "z"]
[[constraints]]
body = "soil"
region = { type = "box", min = [-1.0, -1.0, -1.0], max = [2.0, 4.0, 2.0] }
fix = ["x", "z"]
[water]
porosity = 0.5
permeability = 1e-8
[[water.bodies]]
name = "base"
dry = true
[[water.walls]]
region = { type = "box", min = [-1.0, -1.0, -1.0], max = [2.0, 4.0, 2.0] }
hold = ["x", "z"]
[time]
steps = 40
[output]
probe_every = 20
[[probes]]
name = "top"
point = [0.375, 2.875, 0.625]
)");
  const auto r = run("run " + c.string() + " --out " + (dir / "w3").string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  const LastProbeRow row = last_probe_row(dir / "w3" / "probes.csv");
  const auto& cols = row.columns;
  const auto& v = row.values;
  const auto& header = row.header;
  ASSERT_EQ(cols.size(), v.size()) << header;
  std::size_t first = 0;
  while (first < cols.size() && cols[first] != "top_p") ++first;
  const std::vector<std::string> expected = {"top_p", "top_sxx_eff", "top_syy_eff", "top_szz_eff", "top_ux", "top_uy", "top_uz"};
  ASSERT_LE(first + expected.size(), cols.size()) << header;
  for (std::size_t k = 0; k < expected.size(); ++k) EXPECT_EQ(cols[first + k], expected[k]) << header;
  const auto ck = geosph::io::read_checkpoint(dir / "w3" / "checkpoint.h5");
  const auto [x, X] = positions_of(ck);
  ASSERT_TRUE(x && X);
  std::size_t best = 0;
  double d2 = 1e30;
  for (std::size_t i = 0; i < std::size_t(X->n); ++i) {
    const double dx = X->real[3 * i] - 0.375, dy = X->real[3 * i + 1] - 2.875, dz = X->real[3 * i + 2] - 0.625;
    if (dx * dx + dy * dy + dz * dz < d2) d2 = dx * dx + dy * dy + dz * dz, best = i;
  }
  for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(v[first + 4 + k], x->real[3 * best + k] - X->real[3 * best + k]) << expected[4 + k];
  EXPECT_LT(v[first + 5], 0.0);                             // it settles under gravity
  EXPECT_LT(std::abs(v[first + 6]), 1e-9 * std::abs(v[first + 5]));  // and does not move along z (held)
}

TEST_F(ProgramTest, SolidCaseRunsAndTheToolFeelsTheLoad) {
  const auto c = write_case(solid_case);
  const auto r = run("run " + c.string() + " --out " + (dir / "s").string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream probes(dir / "s" / "probes.csv");
  std::string header, line, last;
  std::getline(probes, header);
  EXPECT_NE(header.find("plate_fy"), std::string::npos) << header;
  while (std::getline(probes, line)) last = line;
  // Columns by name: time, step, kinetic_energy, uncorrected, each tool's force (plate_fx, ...)
  // and travel (plate_ux, ...). The plate squeezes the block onto the fixed base: the block
  // pushes the plate up and the base down, never pulls; the plate has moved at its velocity.
  std::vector<double> v;
  std::vector<std::string> names;
  std::stringstream ls(last), hs(header);
  for (std::string cell; std::getline(ls, cell, ',');) v.push_back(std::stod(cell));
  for (std::string cell; std::getline(hs, cell, ',');) names.push_back(cell);
  ASSERT_EQ(v.size(), names.size()) << last;
  auto col = [&](const std::string& n) {
    for (std::size_t k = 0; k < names.size(); ++k)
      if (names[k] == n) return v[k];
    ADD_FAILURE() << "no column " << n << " in " << header;
    return 0.0;
  };
  EXPECT_GT(col("plate_fy"), 0.0) << last;
  EXPECT_LT(col("base_fy"), 0.0) << last;
  EXPECT_NEAR(col("plate_uy"), -0.5 * col("time"), 1e-9 * 0.5 * col("time")) << last;  // velocity [0, -0.5]
  EXPECT_EQ(col("base_uy"), 0.0) << last;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "s" / "run.json"));
  EXPECT_NE(j["run"]["modules_built"].get<std::string>().find("UL contact"), std::string::npos);
  EXPECT_GT(j["run"]["stable_dt"].get<double>(), 0.0);
}

TEST_F(ProgramTest, TimeStepAboveTheStableBoundIsRefusedUnlessForced) {
  const auto c = write_case(solid_case);
  // c_p = sqrt((K + 4G/3) / rho) = 259 m/s: the bound at cfl 0.3, d = 2 mm is 2.3e-6 s.
  const auto refused = run("run " + c.string() + " --out " + (dir / "r").string() + " --quiet --set time.dt=1e-5");
  EXPECT_EQ(refused.code, 2);
  // check exits as run does (issue 26): refused, and accepted when forced.
  const auto checked = run("check " + c.string() + " --set time.dt=1e-5");
  EXPECT_EQ(checked.code, 2) << checked.output;
  EXPECT_NE(checked.output.find("exceeds the stable bound"), std::string::npos) << checked.output;
  EXPECT_EQ(run("check " + c.string() + " --set time.dt=1e-5 --set time.force_dt=true").code, 0);
  EXPECT_NE(refused.output.find("exceeds the stable bound"), std::string::npos) << refused.output;
  EXPECT_FALSE(fs::exists(dir / "r" / "run.json"));
  const auto ok = run("run " + c.string() + " --out " + (dir / "f").string() +
                      " --quiet --set time.dt=2e-6 --set time.steps=10");
  EXPECT_EQ(ok.code, 0) << ok.output;
  // Forced far beyond the bound, the run blows up and a watchdog stops it with exit code 1. At
  // the probe rows (every 20 steps here) the runaway watchdog sees a particle moving more than a
  // spacing in one step at the first row, before any value is non-finite, and names it:
  const auto runaway = run("run " + c.string() + " --out " + (dir / "y").string() +
                           " --quiet --set time.dt=2e-4 --set time.force_dt=true --set time.steps=2000");
  EXPECT_EQ(runaway.code, 1) << runaway.output;
  EXPECT_NE(runaway.output.find("stopped: particle "), std::string::npos) << runaway.output;
  EXPECT_NE(runaway.output.find("particle spacings in one step at step 20 "), std::string::npos) << runaway.output;
  // with the first row only at step 1000 the state has overflowed by then: the non-finite watchdog.
  const auto forced = run("run " + c.string() + " --out " + (dir / "x").string() +
                          " --quiet --set time.dt=2e-4 --set time.force_dt=true --set time.steps=2000"
                          " --set output.probe_every=1000");
  EXPECT_EQ(forced.code, 1) << forced.output;
  EXPECT_NE(forced.output.find("non-finite"), std::string::npos) << forced.output;
  // The watchdog names the field and the particle (issue 26), not only "the kinetic energy".
  EXPECT_NE(forced.output.find("non-finite value in field '"), std::string::npos) << forced.output;
  EXPECT_NE(forced.output.find("of particle "), std::string::npos) << forced.output;
  // The blown-up state is no restart point: no checkpoint is written for it (this case writes
  // none periodically, so there is none at all).
  EXPECT_FALSE(fs::exists(dir / "x" / "checkpoint.h5"));
}

// issue 26, "check means run will start": check builds the case as run does, so an output field
// the run's particles do not have is refused by both, with the same message, for each kind of
// case (demo, solid, water). Before, check printed its summary and exited 0, and run refused.
TEST_F(ProgramTest, CheckRefusesAnOutputFieldTheRunWouldRefuse) {
  const std::string selborne = std::string(GEOSPH_SOURCE_DIR) + "/cases/selborne/selborne-2d-drained.toml";
  const std::vector<std::string> cases = {write_case(small_case).string(), write_case(solid_case).string(),
                                          selborne + " --set particles.spacing=1.0"};
  for (const auto& c : cases) {
    const auto checked = run("check " + c + " --set 'output.fields=[\"bogus\"]'");
    EXPECT_EQ(checked.code, 2) << c << "\n" << checked.output;
    EXPECT_NE(checked.output.find("output.fields: no particle field 'bogus'"), std::string::npos) << checked.output;
    const auto ran = run("run " + c + " --quiet --out " + (dir / "bogus").string() + " --set 'output.fields=[\"bogus\"]'");
    EXPECT_EQ(ran.code, 2) << c << "\n" << ran.output;
  }
  // A field the water case has (the pore pressure) passes check and says the set-up was built.
  const auto ok = run("check " + selborne + " --set particles.spacing=1.0 --set 'output.fields=[\"p\", \"damage\"]'");
  EXPECT_EQ(ok.code, 0) << ok.output;
  EXPECT_NE(ok.output.find("set-up: built as `run` builds it"), std::string::npos) << ok.output;
}

// A case too large for the machine is refused from its shapes' estimate, before a particle is
// generated or a directory made (issue 26): the Selborne slice at d = 0.5 mm (6.8e9 particles,
// ~5000 GiB by the estimate) and, with GEOSPH_MEMORY_LIMIT_MIB = 1 (a share of a shared machine),
// the slice at its own d (6840 particles, 5 MiB). Both check and run exit 2 and name the estimate
// and the spacing; run leaves no output directory; at d = 0.5 m with no limit the case passes.
// (Without the estimate the generator would try to allocate 6.8e9 particles.)
TEST_F(ProgramTest, CaseTooLargeForTheMachineIsRefusedBeforeAllocating) {
  const std::string selborne = std::string(GEOSPH_SOURCE_DIR) + "/cases/selborne/selborne-2d.toml";
  for (const std::string& how : {std::string("--set particles.spacing=0.0005"), std::string("")}) {
    const std::string env = how.empty() ? "GEOSPH_MEMORY_LIMIT_MIB=1 " : "";
    const auto checked = run_env(env, "check " + selborne + " " + how);
    EXPECT_EQ(checked.code, 2) << checked.output;
    EXPECT_NE(checked.output.find("the case needs about"), std::string::npos) << checked.output;
    EXPECT_NE(checked.output.find("GiB available"), std::string::npos) << checked.output;
    const auto ran = run_env(env, "run " + selborne + " " + how + " --quiet --out " + (dir / "big").string());
    EXPECT_EQ(ran.code, 2) << ran.output;
    EXPECT_NE(ran.output.find("at spacing"), std::string::npos) << ran.output;
    EXPECT_FALSE(fs::exists(dir / "big"));
  }
  const auto fits = run("check " + selborne);
  EXPECT_EQ(fits.code, 0) << fits.output;
  EXPECT_NE(fits.output.find("memory estimate: "), std::string::npos) << fits.output;
}

// What float costs (docs/performance.md): check reports how many float ulps of the largest
// coordinate the fastest given speed moves a particle in one step. The 2D CI ring: plates at
// 0.05 m/s, dt = 6.25e-8 s, the largest coordinate between 0.0255 and 0.0285 m (the plates):
// 3.1e-9 m against 2^-23 x 0.027 m = 3.2e-9 m, so 0.92-1.05 ulps, and check says it is too few
// for a float build (where B1 came out +29%). The 2D CI triaxial's cap (0.1 m/s, dt = 4e-6 s)
// moves tens of ulps: no such note.
TEST_F(ProgramTest, CheckReportsTheStepAgainstAFloatPositionsResolution) {
  auto ulps = [&](const std::string& file, std::string& line) {
    const auto r = run("check " + std::string(GEOSPH_SOURCE_DIR) + "/cases/" + file);
    EXPECT_EQ(r.code, 0) << r.output;
    const auto at = r.output.find("position resolution: the fastest given speed moves ");
    if (at == std::string::npos) return -1.0;
    line = r.output.substr(at, r.output.find('\n', at) - at);
    return std::stod(r.output.substr(at + std::strlen("position resolution: the fastest given speed moves ")));
  };
  std::string ring_line, tri_line;
  const double ring = ulps("brazilian/ring-2d-ci.toml", ring_line), tri = ulps("triaxial/slice-2d-ci.toml", tri_line);
  EXPECT_GT(ring, 0.92) << ring_line;
  EXPECT_LT(ring, 1.05) << ring_line;
  EXPECT_NE(ring_line.find("too few for a float build"), std::string::npos) << ring_line;
  EXPECT_GT(tri, 10.0) << tri_line;
  EXPECT_EQ(tri_line.find("too few"), std::string::npos) << tri_line;
}

// Bodies that overlap on lattices offset by half a spacing (issue 26): the coarse disc's top
// plate moved 8 mm into the disc (its lattice d/2 off the disc's in y, so the nearest particles
// are d/2 apart, which the distance check passes) is refused by `check` and `run` alike, exit
// code 2, naming both bodies, no output directory.
TEST_F(ProgramTest, BodiesOverlappingOnOffsetLatticesAreRefused) {
  const std::string c = (fs::path(GEOSPH_SOURCE_DIR) / "cases" / "brazilian" / "disc-2d-coarse.toml").string();
  const std::string moved = " --set 'bodies[1].shape.min=[-0.01,0.0175]'";
  for (const std::string& cmd : {"check " + c + moved + " --sample-steps 0", "run " + c + moved + " --quiet --out " + (dir / "o").string()}) {
    const auto r = run(cmd);
    EXPECT_EQ(r.code, 2) << cmd << ": " << r.output;
    EXPECT_NE(r.output.find("bodies 'disc' and 'top_plate' overlap at the start"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "o"));
}

// A PPE configuration the solver refuses only when it solves (issue 26: `check` accepted a PETSc
// options string naming an unknown KSP type, and `run` then failed in the geostatic stage, exit
// 1): `check` and `run` refuse it alike, exit code 2, naming the solver and its complaint, and
// the run leaves no output directory.
TEST_F(ProgramTest, APpeConfigurationTheSolverRefusesIsRefusedByCheckAndRun) {
  if (run("info").output.find("petsc") == std::string::npos) GTEST_SKIP() << "no PETSc in this build";
  const std::string c = (fs::path(GEOSPH_SOURCE_DIR) / "cases" / "selborne" / "selborne-2d-drained.toml").string();
  const std::string bad = " --set 'water.ppe.solver=\"petsc\"' --set 'water.ppe.options=\"-ksp_type bogus\"'";
  for (const std::string& cmd : {"check " + c + bad + " --sample-steps 0", "run " + c + bad + " --quiet --out " + (dir / "o").string()}) {
    const auto r = run(cmd);
    EXPECT_EQ(r.code, 2) << cmd << ": " << r.output;
    EXPECT_NE(r.output.find("the PPE solver 'petsc' refuses its configuration"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "o"));
}

// A checkpoint holding a non-finite value (issue 26) is bad input on --resume, whatever field it
// is in: exit code 2 naming the field, component and particle, no output directory (a NaN
// position stopped the set-up in the neighbour search, exit 1, unnamed; NaN in B_e, v or eps_p
// ran and stopped at the first watchdog, exit 1, with an output directory).
TEST_F(ProgramTest, ResumeRefusesACheckpointWithANonFiniteValue) {
  const auto c = write_case(solid_resume_case);
  ASSERT_EQ(run("run " + c.string() + " --out " + (dir / "a").string() + " --quiet --set time.steps=20").code, 0);
  const auto ck = geosph::io::read_checkpoint(dir / "a" / "checkpoint.h5");
  for (const auto& [name, at] : std::vector<std::pair<std::string, std::size_t>>{{"x", 7}, {"Be", 12}, {"v", 1}, {"eps_p", 3}}) {
    auto fields = ck.fields;
    auto f = std::find_if(fields.begin(), fields.end(), [&](const auto& g) { return g.name == name; });
    ASSERT_NE(f, fields.end()) << name;
    f->real[at] = name == "v" ? INFINITY : NAN;
    std::vector<geosph::io::FieldRef> refs;
    for (const auto& g : fields) refs.push_back(g.ref());
    const fs::path p = dir / ("bad-" + name + ".h5");
    geosph::io::write_checkpoint(p, ck.time, ck.step, ck.dimension, refs, ck.metadata);
    const auto r = run("run " + c.string() + " --quiet --out " + (dir / "b").string() + " --resume " + p.string());
    EXPECT_EQ(r.code, 2) << name << ": " << r.output;
    const std::string want = "non-finite value in field '" + name + "' (component " + std::to_string(at % std::size_t(f->components)) +
                             ") of particle " + std::to_string(at / std::size_t(f->components));
    EXPECT_NE(r.output.find(want), std::string::npos) << want << "\n" << r.output;
    EXPECT_FALSE(fs::exists(dir / "b")) << name;
  }
}
