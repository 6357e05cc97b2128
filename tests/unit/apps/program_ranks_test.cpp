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
#include <cstdio>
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

/// The PPE solver's own columns: its iterations and where it stopped are the distributed solver's
/// (its preconditioner on a split matrix takes other iterates), not the state's; compared apart.
bool solver_column(const std::string& c) { return c == "ppe_iterations" || c == "ppe_relative_residual"; }

/// Every probe row of `b` equals `a`'s within `within` of its kind's scale (the PPE solver's own
/// columns apart); the same rows.
/// `floor`: the least scale of a kind (a physical one where the run's own values are the solver's
/// noise, as a column's momentum at rest); `from_row`: the first row compared.
void expect_probes_equal(const fs::path& a_dir, const fs::path& b_dir, const std::string& what, double within = mark,
                         const std::map<std::string, double>& floor = {}, std::size_t from_row = 0) {
  const Probes a = read_probes(a_dir / "probes.csv"), b = read_probes(b_dir / "probes.csv");
  ASSERT_EQ(a.columns, b.columns) << what;
  ASSERT_EQ(a.rows.size(), b.rows.size()) << what;
  ASSERT_GT(a.rows.size(), 10u) << what;
  std::map<std::string, double> scale;
  for (const auto& r : a.rows)
    for (std::size_t j = 0; j < a.columns.size(); ++j) scale[kind_of(a.columns[j])] = std::max(scale[kind_of(a.columns[j])], std::abs(r[j]));
  for (const auto& [kind, least] : floor) scale[kind] = std::max(scale[kind], least);
  double worst = 0;
  std::string at;
  for (std::size_t j = 0; j < a.columns.size(); ++j) {
    if (solver_column(a.columns[j])) continue;
    double diff = 0;
    for (std::size_t k = from_row; k < a.rows.size(); ++k) diff = std::max(diff, std::abs(a.rows[k][j] - b.rows[k][j]));
    EXPECT_LE(diff, within * scale[kind_of(a.columns[j])]) << what << ": column " << a.columns[j];
    if (scale[kind_of(a.columns[j])] > 0 && diff / scale[kind_of(a.columns[j])] > worst) worst = diff / scale[kind_of(a.columns[j])], at = a.columns[j];
  }
  std::printf("[ measured ] %s: probe columns within %.2e of their scales (largest: %s)\n", what.c_str(), worst, at.c_str());
}

/// The final checkpoints of two runs: the same fields (index fields equal), every real field
/// within mark of its scale (x as x - X).
/// `floor`: the least scale of a field (as for the probes).
void expect_checkpoints_equal(const fs::path& a_dir, const fs::path& b_dir, const std::string& what, double within = mark,
                              const std::map<std::string, double>& floor = {}) {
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
  double worst = 0;
  std::string at;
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
    if (const auto it = floor.find(f.name); it != floor.end()) scale = std::max(scale, it->second);
    EXPECT_LE(diff, within * scale) << what << ": field " << f.name << " (scale " << scale << ")";
    if (scale > 0 && diff / scale > worst) worst = diff / scale, at = f.name;
  }
  std::printf("[ measured ] %s: checkpoint fields within %.2e of their scales (largest: %s)\n", what.c_str(), worst, at.c_str());
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

/// A run refused on ranks before any output: exit `code`, one message (rank 0's) holding `text`,
/// no output directory `absent`.
void expect_refused_once(const Result& r, int code, const std::string& text, const fs::path& absent) {
  EXPECT_EQ(r.code, code) << r.output;
  EXPECT_NE(r.output.find(text), std::string::npos) << r.output;
  EXPECT_EQ(count(r.output, "geosph: error:"), 1) << "one message: " << r.output;
  EXPECT_FALSE(fs::exists(absent)) << absent;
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
  const fs::path demo = fs::path(GEOSPH_SOURCE_DIR) / "cases" / "demo" / "lattice-demo.toml";
  const auto r = run_on(2, "run " + demo.string() + " --quiet" + out("demo"));
  expect_refused_once(r, 2, "started as 2 MPI ranks: the kinematic demo (no [solid]) runs on one rank", dir / "demo");
  // a bad key: every rank meets it, rank 0 alone says it
  const auto bad = run_on(2, "run " + disc.string() + " --quiet --set time.dt=-1" + out("bad"));
  expect_refused_once(bad, 2, "time.dt", dir / "bad");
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
  expect_refused_once(e, 2, "region_probes[0] ('nowhere'): its region holds no sample particle", dir / "none");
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

// ---- Wet cases on ranks (docs/parallel.md "Wet cases on ranks") ----
//
// Terzaghi's column as a case file (cases/consolidation/terzaghi-column-2d-ci.toml: validation.md's
// V7 column, 208 particles, 10 kPa on the top at t = 0, the PPE by petsc to |r| <= 1e-11 |b|), run
// to T = 0.1. On ranks the PPE's matrix is split between them and its default preconditioner
// (BoomerAMG) takes other iterates on the split matrix: the difference from one rank is where each
// solve stops, about rtol of p0 (the library's column on ranks, tests/mpi/water_mpi_test.cpp:
// 1.2e-11 to 2e-11 p0 at rtol 1e-11), not the neighbour sums' round-off, which is below it. The
// mark for the wet cases is 1e-9 of each quantity's scale: 50 times that stop, and 300 times
// below what k changed by 1e-6 does to p at T = 0.1 (dp/dk k ~ 0.3 p0 there: 3e-7 p0). The solver's own
// columns (iterations, residual) are not the state's: each row's residual is checked against the
// case's rtol instead. Velocities (of the skeleton and the water, the fluxes, the accelerations)
// come from the pressure's gradient, so they carry the solve's stop amplified by H / d (measured on
// the column: 1.1e-9 of v's own largest value at T = 0.1, where the column has nearly stopped), and
// in a state near rest their own values are that noise: they are compared on the scale of the
// speed the case's loading gives, p0 / (rho c_p) = 1e4 / (1855 * 85.2) = 0.063 m/s for the
// column's step load (rho the grains' (1 - n0) rho_s, c_p the p-wave speed), the momentum on M
// times that (M = 148 kg/m), the accelerations on that speed a step (0.063 m/s / 7.04e-5 s), the
// PPE's source (the flux's divergence) on that speed over a spacing.
const fs::path terzaghi_case = fs::path(GEOSPH_SOURCE_DIR) / "cases" / "consolidation" / "terzaghi-column-2d-ci.toml";
const std::string wet_args = " --set output.probe_every=26 --threads 1 --quiet";
constexpr double wet_mark = 1e-9;
/// Least scales of the velocity-like fields and probe kinds for a case whose loading gives speed
/// `v_ref` over steps of `dt` to a mass `mass`, at spacing `d` (the PPE's source, the divergence
/// of the flux q*, on v_ref / d).
std::map<std::string, double> speed_floor(double v_ref, double dt, double mass, double d) {
  std::map<std::string, double> f;
  for (const char* n : {"v", "v_old", "vw", "vw_old", "vw_star", "q_star"}) f[n] = v_ref;
  f["a"] = v_ref / dt;
  f["ppe_f"] = v_ref / d;
  f["momentum"] = mass * v_ref;
  return f;
}
/// The column's floors: the speeds above, and the mid-depth effective stresses on p0's scale. Those
/// are the small difference of the total stress and p (both about p0 = 10 kPa; at most 110 and
/// 256 Pa themselves), so they carry the solve's stop on p0's scale: measured with the exact
/// projection, one rank against four, 1.1e-7 and 2.6e-7 Pa (1.0e-9 of their own largest values,
/// 1e-11 of p0), and one rank's gather force pass against its pairs-once pass 4.4e-10 of their
/// own values (the same sums in another order, solved to the same rtol).
std::map<std::string, double> column_floors() {
  auto f = speed_floor(1e4 / (1855 * 85.19), 7.043e-5, 1855 * 0.08, 0.02);
  f["mid_sxx_eff"] = f["mid_syy_eff"] = 1e4;
  return f;
}
const std::map<std::string, double> column_floor = column_floors();

/// The L2 error of the checkpoint's pore pressure against Terzaghi's series, over the wet
/// particles: p0 = 10 kPa, c_v = k M / (rho_w g), drained at the surface row (Hd = H - d / 2).
double terzaghi_l2(const fs::path& d) {
  const auto ck = geosph::io::read_checkpoint(d / "checkpoint.h5");
  const auto& p = ck.field("p").real;
  const auto& X = ck.field("X").real;
  const auto& wet = ck.field("wet").index;
  const double E = 1e7, nu = 0.3, k = 1e-3, H = 1.0, dx = 0.02, p0 = 1e4, pi = 3.14159265358979323846;
  const double M = E * (1 - nu) / ((1 + nu) * (1 - 2 * nu)), cv = k * M / (1000 * 9.81), Hd = H - dx / 2;
  const double T = cv * ck.time / (Hd * Hd);
  double e2 = 0, r2 = 0;
  for (std::size_t i = 0; i < wet.size(); ++i) {
    if (!wet[i]) continue;
    const double z = std::max(Hd - X[2 * i + 1], 0.0);
    double series = 0;
    for (int m = 0; m < 200; ++m) {
      const double Mm = (2 * m + 1) * pi / 2;
      series += 2 / Mm * std::sin(Mm * z / Hd) * std::exp(-Mm * Mm * T);
    }
    e2 += (p[i] - p0 * series) * (p[i] - p0 * series);
    r2 += p0 * series * p0 * series;
  }
  return std::sqrt(e2 / r2);
}

/// Every row's PPE residual at or below `rtol` (the solve met the case's tolerance on ranks too).
void expect_solves_converged(const fs::path& d, double rtol, const std::string& what) {
  const Probes p = read_probes(d / "probes.csv");
  const auto col = std::size_t(std::find(p.columns.begin(), p.columns.end(), "ppe_relative_residual") - p.columns.begin());
  ASSERT_LT(col, p.columns.size());
  for (const auto& r : p.rows) EXPECT_LE(r[col], rtol) << what << " at t = " << r[0];
}

TEST_F(ProgramRanksTest, TheTerzaghiColumnOnTwoAndFourRanksEqualsOneRank) {
  const std::string c = "run " + terzaghi_case.string() + wet_args;
  ASSERT_EQ(run_on(1, c + out("one")).code, 0);
  const double l2 = terzaghi_l2(dir / "one");
  std::printf("[ measured ] Terzaghi column from its case file, one rank: L2 against the series %.4f at T = 0.1\n", l2);
  EXPECT_LT(l2, 0.05) << "V7's mark (validation.md)";
  for (int ranks : {2, 4}) {
    const std::string name = "ranks" + std::to_string(ranks);
    const auto r = run_on(ranks, c + out(name));
    ASSERT_EQ(r.code, 0) << r.output;
    expect_probes_equal(dir / "one", dir / name, "Terzaghi column on " + std::to_string(ranks) + " ranks", wet_mark, column_floor);
    expect_checkpoints_equal(dir / "one", dir / name, "Terzaghi column on " + std::to_string(ranks) + " ranks", wet_mark, column_floor);
    expect_solves_converged(dir / name, 1e-11, name);
    const auto info = run_json(dir / name);
    EXPECT_EQ(info["run"]["ranks"], ranks);
    EXPECT_EQ(info["run"]["status"], "completed");
    EXPECT_EQ(info["water"]["ppe_solver"], "petsc");
    EXPECT_EQ(info["water"]["ppe_solves"], 1014);
  }
}

// The saturated column under gravity (tests/data/saturated-column-2d.toml: 6 m of clay on a dry
// base, d = 0.25 m) with its drained geostatic stage (1500 iterations at k = 0.1 m/s, then the
// clay's own k = 1e-8), then 300 steps: the stage on the ranks, the rebalance after it (the run's
// halo planned by the settled positions) and the steps equal one rank's (the wet mark, above; the
// column is at rest, so its velocities are compared on the speed gravity gives it in one step,
// g dt = 9.81 * 4.57e-4 s = 4.5e-3 m/s, its momentum on its mass, 6000 kg/m, times that). The
// first row (the settled state, t = 0) is not compared: one rank reports there the stress of the
// stage's last stress pass, at the positions one step before, while the ranks' rebuild after the
// stage ran the pass at the settled positions (measured: 4.6e-6 of the strain energy, its one-step
// change); from the first step's pass on both are of the same positions.
TEST_F(ProgramRanksTest, TheGeostaticStageOnTwoRanksEqualsOneRank) {
  const fs::path column = fs::path(GEOSPH_SOURCE_DIR) / "tests" / "data" / "saturated-column-2d.toml";
  const std::string c = "run " + column.string() + " --set time.steps=300 --set water.ppe.solver=petsc --set water.ppe.rtol=1e-11" +
                        " --set output.probe_every=20" + wet_args;
  ASSERT_EQ(run_on(1, c + out("one")).code, 0);
  const auto two = run_on(2, c + out("two"));
  ASSERT_EQ(two.code, 0) << two.output;
  const auto floor = speed_floor(9.81 * 4.57e-4, 4.57e-4, 6000, 0.25);
  expect_probes_equal(dir / "one", dir / "two", "saturated column with its stage on 2 ranks", wet_mark, floor, 1);
  expect_checkpoints_equal(dir / "one", dir / "two", "saturated column with its stage on 2 ranks", wet_mark, floor);
  const auto info = run_json(dir / "two");
  EXPECT_EQ(info["water"]["geostatic_steps"], 1500);
  EXPECT_GE(info["run"]["rebalances"].get<int>(), 1) << "the halo planned again after the stage";
  // the stage settled the column under its buoyant weight and it stays at rest (k = 1e-8): p_max
  // at the first step's row and at the end (step 300) is the hydrostatic 6 m
  const Probes p = read_probes(dir / "two" / "probes.csv");
  const auto col = std::size_t(std::find(p.columns.begin(), p.columns.end(), "p_max") - p.columns.begin());
  ASSERT_LT(col, p.columns.size());
  for (const std::size_t row : {std::size_t(1), p.rows.size() - 1})
    EXPECT_NEAR(p.rows[row][col], 1000 * 9.81 * 6.0, 0.1 * 1000 * 9.81 * 6.0) << "p_max at t = " << p.rows[row][0] << ": about rho_w g H";
}

// An excavation on ranks (the twenty-third session; refused before): the saturated column of the
// test above with its stage, then its upper left corner cut away (0.5 m x 1 m: 8 particles) and
// 200 damped relaxation steps, then 300 steps. Each rank removes its owned particles in the region
// and the kept ones are numbered in the order one rank keeps them, so the gathered checkpoint is
// one rank's particle by particle: within the wet mark (above) on the same floors, the probe at
// the cut's foot too (it follows the same particle: renumbered, not searched again).
TEST_F(ProgramRanksTest, AnExcavationOnTwoRanksEqualsOneRank) {
  std::ifstream in(fs::path(GEOSPH_SOURCE_DIR) / "tests" / "data" / "saturated-column-2d.toml");
  std::stringstream text;
  text << in.rdbuf() << "\n[[excavation]]\nregion = { type = \"box\", min = [-1.0, 5.0], max = [0.5, 7.0] }\n"
       << "[[probes]]\nname = \"foot\"\npoint = [0.375, 4.875]\n";
  const fs::path cut = dir / "cut.toml";
  std::ofstream(cut) << text.str();
  const std::string c = "run " + cut.string() + " --set time.steps=300 --set water.ppe.solver=petsc --set water.ppe.rtol=1e-11" +
                        " --set water.excavation_relaxation_iterations=200 --set output.probe_every=20" + wet_args;
  const auto one = run_on(1, c + out("one"));
  ASSERT_EQ(one.code, 0) << one.output;
  const auto two = run_on(2, c + out("two"));
  ASSERT_EQ(two.code, 0) << two.output;
  const auto a = run_json(dir / "one"), b = run_json(dir / "two");
  EXPECT_EQ(a["water"]["excavated_particles"], 8);
  EXPECT_EQ(b["water"]["excavated_particles"], 8);
  EXPECT_EQ(a["run"]["particles"], b["run"]["particles"]);
  EXPECT_EQ(b["water"]["geostatic_steps"], 1700) << "the stage and the relaxation after the cut";
  const auto floor = speed_floor(9.81 * 4.57e-4, 4.57e-4, 6000, 0.25);
  expect_probes_equal(dir / "one", dir / "two", "saturated column cut on 2 ranks", wet_mark, floor, 1);
  expect_checkpoints_equal(dir / "one", dir / "two", "saturated column cut on 2 ranks", wet_mark, floor);
}

// Impermeable faces on ranks (the twenty-third session; refused before): Terzaghi's column with its
// loaded top sealed (the surface rows become impermeable faces that move with the skeleton
// instead of drained rows at p = 0: the column is then undrained), 300 steps, on 2 and 4 ranks
// equals one rank within the wet mark. The top probe shows the faces act: sealed, the top row carries the
// load's pore pressure (measured 1.8e4 Pa at t = 0.021 s, the step load's dynamic overshoot);
// drained, as in the case file, it holds p = 0 (measured: 0, 4 Dirichlet rows).
TEST_F(ProgramRanksTest, ImpermeableFacesOnTwoAndFourRanksEqualOneRank) {
  std::ifstream in(terzaghi_case);
  std::stringstream text;
  text << in.rdbuf() << "\n[[water.impermeable_faces]]\nregion = { type = \"box\", min = [-1.0, 0.98], max = [1.0, 2.0] }\n"
       << "[[probes]]\nname = \"top\"\npoint = [0.03, 0.99]\n";
  const fs::path sealed = dir / "sealed.toml";
  std::ofstream(sealed) << text.str();
  const std::string c = "run " + sealed.string() + " --set time.steps=300" + wet_args;
  const auto one = run_on(1, c + out("one"));
  ASSERT_EQ(one.code, 0) << one.output;
  const auto two = run_on(2, c + out("two"));
  ASSERT_EQ(two.code, 0) << two.output;
  const auto four = run_on(4, c + out("four"));
  ASSERT_EQ(four.code, 0) << four.output;
  // Undrained, the skeleton carries almost none of the load (mid-column effective stress about
  // 24-57 Pa of the 1e4): the effective stresses are compared on the load they carry drained, p0,
  // as the collision stress where the base touches the support (a few Pa).
  auto floor = column_floor;
  for (const char* k : {"tau_c", "mid_sxx_eff", "mid_syy_eff", "top_sxx_eff", "top_syy_eff"}) floor[k] = 1e4;
  expect_probes_equal(dir / "one", dir / "two", "sealed Terzaghi column on 2 ranks", wet_mark, floor);
  expect_checkpoints_equal(dir / "one", dir / "two", "sealed Terzaghi column on 2 ranks", wet_mark, floor);
  expect_probes_equal(dir / "one", dir / "four", "sealed Terzaghi column on 4 ranks", wet_mark, floor);
  expect_checkpoints_equal(dir / "one", dir / "four", "sealed Terzaghi column on 4 ranks", wet_mark, floor);
  expect_solves_converged(dir / "two", 1e-11, "sealed on 2 ranks");
  const Probes p = read_probes(dir / "two" / "probes.csv");
  const auto col = std::size_t(std::find(p.columns.begin(), p.columns.end(), "top_p") - p.columns.begin());
  ASSERT_LT(col, p.columns.size());
  std::printf("[ measured ] sealed Terzaghi column: top p %.4g Pa at t = %.4g s (load 1e4 Pa)\n", p.rows.back()[col], p.rows.back()[0]);
  EXPECT_GT(p.rows.back()[col], 0.5e4) << "the sealed top carries the load's pore pressure (a drained row holds 0)";
  EXPECT_EQ(run_json(dir / "two")["run"]["status"], "completed");
}

// Cavitation on ranks (the twenty-third session; refused before): Terzaghi's column pulled at its
// top (the surcharge reversed: -1e4 Pa) with water.cavitation_pressure = -5e3 Pa, so that the rows
// whose suction passes the limit are held at it and the PPE solved again, 300 steps, on 2 and 4
// ranks equals one rank within the wet mark. The pass count is agreed over the ranks (a rank whose
// rows all stay above the limit still takes every re-solve). The least p shows the limit acts.
TEST_F(ProgramRanksTest, CavitationOnTwoAndFourRanksEqualsOneRank) {
  std::ifstream in(terzaghi_case);
  std::stringstream text;
  text << in.rdbuf();
  std::string t = text.str();
  const auto load = t.find("pressure = 1e4");
  ASSERT_NE(load, std::string::npos);
  t.replace(load, 14, "pressure = -1e4");
  const auto water = t.find("projection = \"approximate\"");
  ASSERT_NE(water, std::string::npos);
  t.insert(water, "cavitation_pressure = -5e3\n");
  const fs::path pulled = dir / "pulled.toml";
  std::ofstream(pulled) << t;
  const std::string c = "run " + pulled.string() + " --set time.steps=300" + wet_args;
  const auto one = run_on(1, c + out("one"));
  ASSERT_EQ(one.code, 0) << one.output;
  for (int ranks : {2, 4}) {
    const std::string name = "ranks" + std::to_string(ranks);
    const auto r = run_on(ranks, c + out(name));
    ASSERT_EQ(r.code, 0) << r.output;
    expect_probes_equal(dir / "one", dir / name, "pulled Terzaghi column with cavitation on " + std::to_string(ranks) + " ranks",
                        wet_mark, column_floor);
    expect_checkpoints_equal(dir / "one", dir / name, "pulled Terzaghi column with cavitation on " + std::to_string(ranks) + " ranks",
                             wet_mark, column_floor);
  }
  const auto ck = geosph::io::read_checkpoint(dir / "ranks2" / "checkpoint.h5");
  double p_min = 0;
  for (const auto& f : ck.fields)
    if (f.name == "p")
      for (double v : f.real) p_min = std::min(p_min, v);
  std::printf("[ measured ] pulled column with cavitation at -5e3 Pa: least p %.6g Pa\n", p_min);
  EXPECT_GE(p_min, -5e3 * (1 + 1e-9)) << "no row below the limit";
  EXPECT_LT(p_min, -4.9e3) << "rows held at the limit: the pull's suction reaches it";
}

// A wet checkpoint of ranks is one rank's too: Terzaghi's column stopped at step 500 on 2 ranks
// resumes on 1 rank, and one rank's on 4, each ending as the uninterrupted run (its point probe
// follows the same particle: the checkpoint names it by its index in the gathered set).
TEST_F(ProgramRanksTest, AWetCheckpointResumesOnAnotherNumberOfRanks) {
  const std::string c = "run " + terzaghi_case.string() + wet_args;
  ASSERT_EQ(run_on(1, c + out("full")).code, 0);
  const auto half2 = run_on(2, c + " --set time.steps=500" + out("half2"));
  ASSERT_EQ(half2.code, 0) << half2.output;
  ASSERT_EQ(run_on(1, c + " --set time.steps=500" + out("half1")).code, 0);
  const auto on1 = run_on(1, c + " --resume " + (dir / "half2" / "checkpoint.h5").string() + out("on1"));
  ASSERT_EQ(on1.code, 0) << on1.output;
  expect_checkpoints_equal(dir / "full", dir / "on1", "wet 2-rank checkpoint resumed on 1 rank", wet_mark, column_floor);

  const auto on4 = run_on(4, c + " --resume " + (dir / "half1" / "checkpoint.h5").string() + out("on4"));
  ASSERT_EQ(on4.code, 0) << on4.output;
  expect_checkpoints_equal(dir / "full", dir / "on4", "wet 1-rank checkpoint resumed on 4 ranks", wet_mark, column_floor);
  // the point probe's last row: the same particle's pore pressure (the ranks' checkpoint names it
  // by its global id, resumed on 1 rank; one rank's by its index, resumed on 4)
  const Probes f = read_probes(dir / "full" / "probes.csv");
  const auto col = std::size_t(std::find(f.columns.begin(), f.columns.end(), "mid_p") - f.columns.begin());
  ASSERT_LT(col, f.columns.size());
  for (const char* name : {"on1", "on4"}) {
    const Probes r = read_probes(dir / name / "probes.csv");
    ASSERT_EQ(f.columns, r.columns) << name;
    EXPECT_NEAR(r.rows.back()[col], f.rows.back()[col], wet_mark * 1e4) << name;
  }
}

// An unstable wet run on ranks stops every rank as one rank stops: exit code 1, the reason said once,
// the stopped state written. A forced dt of 30 bounds (2.1e-3 s) on Terzaghi's column; whatever
// stops it first (the runaway watchdog, a non-finite value, a PPE solve that fails: its verdict is
// the distributed solver's, so every rank's, or the halo guard) is decided over the ranks.
TEST_F(ProgramRanksTest, AnUnstableWetRunStopsEveryRank) {
  const std::string c = "run " + terzaghi_case.string() + " --quiet --threads 1 --set time.force_dt=true --set time.dt=2.1e-3";
  const auto one = run_on(1, c + out("one"));
  const auto two = run_on(2, c + out("two"));
  EXPECT_EQ(one.code, 1) << one.output;
  EXPECT_EQ(two.code, 1) << two.output;
  EXPECT_EQ(count(two.output, "geosph: "), 1) << "one message: " << two.output;
  EXPECT_EQ(two.output.find("MPI_ABORT"), std::string::npos) << "stopped, not aborted: " << two.output;
  const auto s2 = run_json(dir / "two")["run"]["status"].get<std::string>();
  EXPECT_EQ(s2.rfind("stopped", 0), 0u) << s2;
  std::ifstream xdmf(dir / "two" / "particles.xdmf");
  std::stringstream ss;
  ss << xdmf.rdbuf();
  EXPECT_NE(ss.str().find("failed"), std::string::npos) << "the stopped state, tagged in the series";
  std::printf("[ measured ] unstable Terzaghi column: one rank %s; two ranks %s\n",
              run_json(dir / "one")["run"]["status"].get<std::string>().c_str(), s2.c_str());
}

// What the pore water does not do on ranks is refused before any output, naming it: a PPE solver
// of one process.
TEST_F(ProgramRanksTest, WhatTheWaterCannotDoOnRanksIsRefused) {
  expect_refused_once(run_on(2, "run " + terzaghi_case.string() + " --quiet --set water.ppe.solver=eigen-cg" + out("x")), 2,
                      "water.ppe.solver", dir / "x");
  // the pore water on GPU ranks (issue 25: a dry case's solid runs there, the water's ranked path
  // is host memory's): refused from the case, before the device is asked for (so a build
  // without CUDA says the same)
  expect_refused_once(run_on(2, "run " + terzaghi_case.string() + " --quiet --device cuda" + out("g")), 2,
                      "--device cuda on ranks runs dry cases only", dir / "g");
  // the exact projection with impermeable faces: the water's builder refuses the pair where it
  // finds sealed particles, which on ranks only some ranks hold (the others would wait for them);
  // the case reader refuses it first, from the file, on every rank alike: said once
  std::ifstream in(terzaghi_case);
  std::stringstream text;
  text << in.rdbuf() << "\n[[water.impermeable_faces]]\nregion = { type = \"box\", min = [-1.0, 0.98], max = [1.0, 2.0] }\n";
  const fs::path sealed = dir / "sealed.toml";
  std::ofstream(sealed) << text.str();
  expect_refused_once(run_on(2, "run " + sealed.string() + " --quiet --set water.projection=exact" + out("y")), 2,
                      "impermeable faces work with projection = \"approximate\" only", dir / "y");
}

// The exact projection on ranks (the twenty-third session; refused before): its flexible CG's dot
// products over the owned rows and the ranks, the matrix-free operator's direction, fluxes and
// corrections refreshed on the ghosts, the preconditioner's AMG-PCG the distributed one. Terzaghi's
// column with `auto` at k = 1e-5 (b = dt n0 g / k = 21: auto takes the exact projection), 300
// steps, on 2 and 4 ranks equals one rank within the wet mark.
TEST_F(ProgramRanksTest, TheExactProjectionOnTwoAndFourRanksEqualsOneRank) {
  const std::string c = "run " + terzaghi_case.string() + " --set water.projection=auto --set water.permeability=1e-5" +
                        " --set time.steps=300" + wet_args;
  const auto one = run_on(1, c + out("one"));
  ASSERT_EQ(one.code, 0) << one.output;
  EXPECT_EQ(run_json(dir / "one")["water"]["projection"], "exact");
  for (int ranks : {2, 4}) {
    const std::string name = "ranks" + std::to_string(ranks);
    const auto r = run_on(ranks, c + out(name));
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(run_json(dir / name)["water"]["projection"], "exact");
    expect_probes_equal(dir / "one", dir / name, "Terzaghi column, exact projection, on " + std::to_string(ranks) + " ranks", wet_mark,
                        column_floor);
    expect_checkpoints_equal(dir / "one", dir / name, "Terzaghi column, exact projection, on " + std::to_string(ranks) + " ranks",
                             wet_mark, column_floor);
    expect_solves_converged(dir / name, 1e-11, name);
  }
}

}  // namespace
