// `mpirun -n N geosph run CASE` (issue 24; docs/parallel.md "The program on ranks"): the same case
// file on 1, 2 and 4 ranks gives one rank's results, its checkpoints resume on any number of
// ranks, and what the program refuses on ranks it refuses before writing anything.
//
// The case: the coarse Brazilian disc (cases/brazilian/disc-2d-coarse.toml, 2,096 disc and plate
// particles; Rankine, damage, contact with the plates, tools driven by their velocity programs),
// its plates closing at 1 m/s so that 600 steps load it (the comparison is of ranks with one rank).
// Tolerance: the ranks sum every neighbour pass and reduction in another order, so the results
// differ by round-off. Its size, measured on one rank with the disc's particles in reverse order
// (the reordering without ranks, through the library; this tree, f578d61 + the ranks program): after 600 steps 8.3e-10 of the
// velocity's scale (the plates' 0.5 m/s), 1.3e-10 of the stress's, 1.5e-10 of the acceleration's,
// 2.7e-12 of the displacement's; 2 and 4 ranks gave 1.1e-10..7.6e-10 of the same scales. The mark
// is 1e-8 of each quantity's scale, ten times the largest of these, and a hundred times below what a
// physical change makes (plates 1e-6 faster move the loads by 1e-6). Scales: each probe column
// against the largest value of its kind (forces against the largest plate force, energies
// against the larger energy, momentum against the largest momentum), each checkpoint field
// against its largest value, the positions as displacements x - X.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geosph/core/io/checkpoint.hpp"
#include "geosph_test/shell.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path program = fs::path(GEOSPH_BINARY_DIR) / "apps" / "geosph";
const fs::path disc = fs::path(GEOSPH_SOURCE_DIR) / "cases" / "brazilian" / "disc-2d-coarse.toml";
const std::string loading = " --set bodies[1].velocity=[0.0,-0.5] --set bodies[2].velocity=[0.0,0.5] --set output.probe_every=20"
                            " --set output.snapshot_every=300 --set output.checkpoint_every=300 --threads 1 --quiet";
constexpr double mark = 1e-8;  // of each quantity's scale: see the file's head

using Result = geosph_test::ShellResult;

/// The program on `ranks` MPI ranks (1: without mpiexec), its output and exit code.
Result run_on(int ranks, const std::string& args) {
  std::string launcher;
#ifdef GEOSPH_MPIEXEC
  // Open MPI refuses root (CI runs as root) unless told; shared memory without the CMA single-copy
  // path, which containers without ptrace rights refuse (as for the mpi tests).
  if (ranks > 1)
    launcher = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none " +
               std::string(GEOSPH_MPIEXEC) + " -n " + std::to_string(ranks) + " --oversubscribe ";
#endif
  return geosph_test::run_shell(launcher + program.string() + " " + args);
}

struct Probes {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
};
Probes read_probes(const fs::path& p) {
  Probes out;
  std::ifstream in(p);
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> row;
    while (std::getline(ss, cell, ',')) {
      if (header) out.columns.push_back(cell);
      else row.push_back(std::stod(cell));
    }
    if (!header) out.rows.push_back(row);
    header = false;
  }
  return out;
}

/// The kind of a probe column: the quantities compared on one scale.
std::string kind_of(const std::string& c) {
  if (c.find("_f") != std::string::npos) return "force";
  if (c.find("energy") != std::string::npos) return "energy";
  if (c.rfind("momentum", 0) == 0) return "momentum";
  return c;  // time, step, tool travel, uncorrected particles: each its own
}

/// Every probe row of `b` equals `a`'s within mark of its kind's scale; the same rows.
void expect_probes_equal(const fs::path& a_dir, const fs::path& b_dir, const std::string& what) {
  const Probes a = read_probes(a_dir / "probes.csv"), b = read_probes(b_dir / "probes.csv");
  ASSERT_EQ(a.columns, b.columns) << what;
  ASSERT_EQ(a.rows.size(), b.rows.size()) << what;
  ASSERT_GT(a.rows.size(), 10u) << what;
  std::map<std::string, double> scale;
  for (const auto& r : a.rows)
    for (std::size_t j = 0; j < a.columns.size(); ++j) scale[kind_of(a.columns[j])] = std::max(scale[kind_of(a.columns[j])], std::abs(r[j]));
  for (std::size_t j = 0; j < a.columns.size(); ++j) {
    double diff = 0;
    for (std::size_t k = 0; k < a.rows.size(); ++k) diff = std::max(diff, std::abs(a.rows[k][j] - b.rows[k][j]));
    EXPECT_LE(diff, mark * scale[kind_of(a.columns[j])]) << what << ": column " << a.columns[j];
  }
}

/// The final checkpoints of two runs: the same fields (index fields equal), every real field
/// within mark of its scale (x as x - X).
void expect_checkpoints_equal(const fs::path& a_dir, const fs::path& b_dir, const std::string& what) {
  const auto a = geosph::io::read_checkpoint(a_dir / "checkpoint.h5");
  const auto b = geosph::io::read_checkpoint(b_dir / "checkpoint.h5");
  EXPECT_EQ(a.step, b.step) << what;
  EXPECT_EQ(a.metadata.at("particles"), b.metadata.at("particles")) << what;
  std::vector<std::string> fa, fb;
  for (const auto& f : a.fields) fa.push_back(f.name);
  for (const auto& f : b.fields) fb.push_back(f.name);
  std::sort(fa.begin(), fa.end());
  std::sort(fb.begin(), fb.end());
  ASSERT_EQ(fa, fb) << what << ": a checkpoint of ranks holds the case's fields, no rank's own";
  const auto& X = a.field("X").real;
  for (const auto& f : a.fields) {
    const auto& g = b.field(f.name);
    if (f.type == geosph::io::FieldRef::Type::index) {
      EXPECT_EQ(f.index, g.index) << what << ": " << f.name;
      continue;
    }
    ASSERT_EQ(f.real.size(), g.real.size()) << f.name;
    const bool positions = f.name == "x";
    double scale = 0, diff = 0;
    for (std::size_t j = 0; j < f.real.size(); ++j) {
      scale = std::max(scale, std::abs(positions ? f.real[j] - X[j] : f.real[j]));
      diff = std::max(diff, std::abs(f.real[j] - g.real[j]));
    }
    EXPECT_LE(diff, mark * scale) << what << ": field " << f.name << " (scale " << scale << ")";
  }
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

nlohmann::json run_json(const fs::path& d) {
  std::ifstream in(d / "run.json");
  return nlohmann::json::parse(in);
}

class ProgramRanksTest : public ::testing::Test {
 protected:
  void SetUp() override {
#ifndef GEOSPH_MPIEXEC
    GTEST_SKIP() << "this build has no MPI or no mpiexec";
#endif
    dir = fs::temp_directory_path() / ("geosph_ranks_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string out(const std::string& name) const { return " --out " + (dir / name).string(); }
  fs::path dir;
};

TEST_F(ProgramRanksTest, TheDiscOnTwoAndFourRanksEqualsOneRank) {
  const std::string c = "run " + disc.string() + loading + " --set time.steps=600";
  ASSERT_EQ(run_on(1, c + out("one")).code, 0);
  for (int ranks : {2, 4}) {
    const std::string name = "ranks" + std::to_string(ranks);
    const auto r = run_on(ranks, c + out(name));
    ASSERT_EQ(r.code, 0) << r.output;
    expect_probes_equal(dir / "one", dir / name, name);
    expect_checkpoints_equal(dir / "one", dir / name, name);
    const auto info = run_json(dir / name);
    EXPECT_EQ(info["run"]["ranks"], ranks);
    EXPECT_EQ(info["run"]["status"], "completed");
    EXPECT_EQ(info["run"]["particles"], run_json(dir / "one")["run"]["particles"]);
    // One series in one rank's order: the same snapshots, listed once in one XDMF file.
    for (const char* f : {"particles_000000.h5", "particles_000001.h5", "particles_000002.h5", "particles.xdmf"})
      EXPECT_TRUE(fs::exists(dir / name / f)) << name << ": " << f;
    EXPECT_FALSE(fs::exists(dir / name / "particles_000003.h5")) << name;
  }
}

// The footing on a slope (cases/loads/footing-on-slope-2d.toml, d = 0.05 m, 5,200 particles:
// Mohr–Coulomb under gravity, a surface load ramped on the crest, a point probe under the
// footing), its self-weight stage shortened to 300 iterations, and a region probe added (the
// V0-weighted means under the footing): the stage, the load's resultant, the point probe and the
// region means on 2 ranks equal one rank's (the mark of the file's head: measured on the disc;
// the footing's probe columns differed by at most 7.3e-10 of their own scales, under_sxx, and
// 2.5e-10 of the stresses' common one).
TEST_F(ProgramRanksTest, TheFootingsStageLoadAndProbesOnTwoRanksEqualOneRank) {
  std::ifstream in(fs::path(GEOSPH_SOURCE_DIR) / "cases" / "loads" / "footing-on-slope-2d.toml");
  std::stringstream text;
  text << in.rdbuf() << "\n[[region_probes]]\nname = \"wedge\"\nregion = { type = \"box\", min = [4.0, 1.5], max = [5.5, 2.5] }\n";
  const fs::path c = dir / "footing.toml";
  std::ofstream(c) << text.str();
  const std::string args = "run " + c.string() + " --set solid.stage_iterations=300 --set time.steps=400 --set output.probe_every=20"
                           " --set output.snapshot_every=200 --threads 1 --quiet";
  ASSERT_EQ(run_on(1, args + out("one")).code, 0);
  const auto two = run_on(2, args + out("two"));
  ASSERT_EQ(two.code, 0) << two.output;
  expect_probes_equal(dir / "one", dir / "two", "footing on 2 ranks");
  expect_checkpoints_equal(dir / "one", dir / "two", "footing on 2 ranks");
  const Probes p = read_probes(dir / "two" / "probes.csv");
  EXPECT_NE(std::find(p.columns.begin(), p.columns.end(), "wedge_mean_syy"), p.columns.end());
  EXPECT_NE(std::find(p.columns.begin(), p.columns.end(), "footing_fy"), p.columns.end());
  EXPECT_LT(p.rows.back()[std::size_t(std::find(p.columns.begin(), p.columns.end(), "wedge_mean_syy") - p.columns.begin())], -1e3)
      << "the wedge should carry its weight and the load";
}

// A checkpoint of ranks is one rank's (its particles in the case's order, the ranks' own fields
// left out): it resumes on one rank, and one rank's on two, each ending as the uninterrupted run.
// Resumed in place on ranks, the run continues the probe file and the snapshot series.
TEST_F(ProgramRanksTest, CheckpointsResumeOnAnotherNumberOfRanks) {
  const std::string c = "run " + disc.string() + loading;
  ASSERT_EQ(run_on(1, c + " --set time.steps=600" + out("full")).code, 0);
  const auto half2 = run_on(2, c + " --set time.steps=300" + out("half2"));
  ASSERT_EQ(half2.code, 0) << half2.output;
  ASSERT_EQ(run_on(1, c + " --set time.steps=300" + out("half1")).code, 0);
  const auto on1 = run_on(1, c + " --set time.steps=600 --resume " + (dir / "half2" / "checkpoint.h5").string() + out("on1"));
  ASSERT_EQ(on1.code, 0) << on1.output;
  expect_checkpoints_equal(dir / "full", dir / "on1", "2-rank checkpoint resumed on 1 rank");
  const auto on2 = run_on(2, c + " --set time.steps=600 --resume " + (dir / "half1" / "checkpoint.h5").string() + out("on2"));
  ASSERT_EQ(on2.code, 0) << on2.output;
  expect_checkpoints_equal(dir / "full", dir / "on2", "1-rank checkpoint resumed on 2 ranks");
  // in place, on 4 ranks: half2's directory goes on to step 600 as one series
  const auto in_place = run_on(4, c + " --set time.steps=600 --resume " + (dir / "half2" / "checkpoint.h5").string() + out("half2"));
  ASSERT_EQ(in_place.code, 0) << in_place.output;
  expect_probes_equal(dir / "full", dir / "half2", "resumed in place on 4 ranks");
  expect_checkpoints_equal(dir / "full", dir / "half2", "resumed in place on 4 ranks");
  EXPECT_TRUE(fs::exists(dir / "half2" / "particles_000002.h5"));
  EXPECT_FALSE(fs::exists(dir / "half2" / "particles_000003.h5")) << "the step-300 snapshot is not written twice";
}

// What runs on one rank only is refused on ranks before anything is written: exit code 2, one
// message (rank 0's), no output directory.
TEST_F(ProgramRanksTest, WhatRanksCannotRunIsRefusedBeforeAnyOutput) {
  const fs::path wet = fs::path(GEOSPH_SOURCE_DIR) / "cases" / "selborne" / "selborne-2d-drained.toml";
  const auto r = run_on(2, "run " + wet.string() + " --quiet" + out("wet"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("started as 2 MPI ranks: a case with [water] runs on one rank"), std::string::npos) << r.output;
  EXPECT_EQ(count(r.output, "geosph: error:"), 1) << "one message: " << r.output;
  EXPECT_FALSE(fs::exists(dir / "wet"));
  // a bad key: every rank meets it, rank 0 alone says it
  const auto bad = run_on(2, "run " + disc.string() + " --quiet --set time.dt=-1" + out("bad"));
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("time.dt"), std::string::npos) << bad.output;
  EXPECT_EQ(count(bad.output, "geosph: error:"), 1) << "one message: " << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad"));
  // an earlier run in the directory: refused on every rank alike
  ASSERT_EQ(run_on(1, "run " + disc.string() + loading + " --set time.steps=20" + out("earlier")).code, 0);
  const auto again = run_on(2, "run " + disc.string() + loading + " --set time.steps=20" + out("earlier"));
  EXPECT_EQ(again.code, 3) << again.output;
  EXPECT_NE(again.output.find("holds an earlier run"), std::string::npos) << again.output;
}

// Faults a rank's part cannot show, and output that cannot be made, on ranks: a region probe
// whose region holds no particle (each rank's part was not checked: 2 ranks ran and wrote zeros);
// a checkpoint of the case with two region probes resumed with one (met by one rank alone inside
// the build, it left the other waiting forever); an output directory below a file (every rank
// made the directory, exit 1). Each exits with one rank's code and message, no rank left waiting.
TEST_F(ProgramRanksTest, FaultsOfTheWholeSetAndTheOutputAreEveryRanks) {
  std::ifstream in(disc);
  std::stringstream text;
  text << in.rdbuf();
  const std::string probe = "\n[[region_probes]]\nname = \"centre\"\nregion = { type = \"box\", min = [-0.005, -0.005], max = [0.005, 0.005] }\n";
  const std::string empty = "\n[[region_probes]]\nname = \"nowhere\"\nregion = { type = \"box\", min = [0.5, 0.5], max = [0.6, 0.6] }\n";
  const fs::path one = dir / "one.toml", two = dir / "two.toml", none = dir / "none.toml";
  std::ofstream(one) << text.str() << probe;
  std::ofstream(two) << text.str() << probe << "\n[[region_probes]]\nname = \"top\"\nregion = { type = \"box\", min = [-0.005, 0.015], max = [0.005, 0.024] }\n";
  std::ofstream(none) << text.str() << empty;
  const auto e = run_on(2, "run " + none.string() + loading + " --set time.steps=20" + out("none"));
  EXPECT_EQ(e.code, 2) << e.output;
  EXPECT_NE(e.output.find("region_probes[0] ('nowhere'): its region holds no sample particle"), std::string::npos) << e.output;
  EXPECT_EQ(count(e.output, "geosph: error:"), 1) << e.output;
  EXPECT_FALSE(fs::exists(dir / "none"));
  ASSERT_EQ(run_on(1, "run " + two.string() + loading + " --set time.steps=20" + out("a")).code, 0);
  const auto r = run_on(2, "run " + one.string() + loading + " --set time.steps=40 --resume " + (dir / "a" / "checkpoint.h5").string() + out("b"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("probe_regions"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "b"));
  std::ofstream(dir / "afile") << "x";
  const auto w = run_on(2, "run " + disc.string() + loading + " --set time.steps=20" + out("afile/sub"));
  EXPECT_EQ(w.code, 3) << w.output;
  EXPECT_EQ(count(w.output, "geosph: error:"), 1) << w.output;
}

// An unstable run on ranks stops every rank, with exit code 1, a message and the stopped state
// written, no later than one rank stops: a forced dt of 30 bounds (2e-6 s) runs away within the
// first probe rows (one rank: the runaway watchdog at step 20). On ranks the particles' motion
// outruns the halo first (the contact guard, decided over the ranks, stops them all at once).
TEST_F(ProgramRanksTest, AnUnstableRunStopsEveryRank) {
  const std::string c = "run " + disc.string() + loading + " --set time.steps=2000 --set time.force_dt=true --set time.dt=2e-6";
  const auto one = run_on(1, c + out("one"));
  const auto two = run_on(2, c + out("two"));
  EXPECT_EQ(one.code, 1) << one.output;
  EXPECT_EQ(two.code, 1) << two.output;
  const auto j1 = run_json(dir / "one"), j2 = run_json(dir / "two");
  const auto s2 = j2["run"]["status"].get<std::string>();
  EXPECT_EQ(s2.rfind("stopped", 0), 0u) << s2;
  // the halo guard (measured: steps 4-5) or the runaway watchdog (one rank's stop), nothing else
  EXPECT_TRUE(s2.find("since the halo was planned") != std::string::npos || s2.find("particle spacings in one step") != std::string::npos)
      << s2;
  EXPECT_LE(j2["run"]["final_step"].get<int>(), j1["run"]["final_step"].get<int>());
  EXPECT_GT(j2["run"]["final_step"].get<int>(), 0);
  // the stopped state, for diagnosis: tagged in the series, gathered from every rank
  std::ifstream xdmf(dir / "two" / "particles.xdmf");
  std::stringstream ss;
  ss << xdmf.rdbuf();
  EXPECT_NE(ss.str().find("failed"), std::string::npos) << ss.str();
}

}  // namespace
