// Atomic writes, probe CSV files and run.json.
#include <signal.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "geosph_test/temp_dir.hpp"
#include <nlohmann/json.hpp>

#include "geosph/core/io/atomic_file.hpp"
#include "geosph/core/io/probe_csv.hpp"
#include "geosph/core/io/run_json.hpp"

using namespace geosph::io;
namespace fs = std::filesystem;

namespace {

using geosph_test::TempDir;

// Lowers the file size limit so that writes fail with EFBIG, as on a full disk.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &old_);
    rlimit lim = old_;
    lim.rlim_cur = std::min<rlim_t>(bytes, old_.rlim_max);
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigaction(SIGXFSZ, &ignore, &old_action_);
    setrlimit(RLIMIT_FSIZE, &lim);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &old_);
    sigaction(SIGXFSZ, &old_action_, nullptr);
  }

 private:
  rlimit old_{};
  struct sigaction old_action_ {};
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out(1);
  for (char c : s) {
    if (c == sep)
      out.emplace_back();
    else
      out.back() += c;
  }
  return out;
}

}  // namespace

// ---- atomic writes ------------------------------------------------------------------------------

TEST(IoAtomic, WritesThroughPartialAndRenamesWhenComplete) {
  TempDir tmp;
  const fs::path path = tmp.path() / "a" / "b" / "out.txt";  // parents are created
  write_atomically(path, [&](const fs::path& partial) {
    EXPECT_EQ(partial, partial_path(path));
    EXPECT_EQ(partial.filename(), "out.txt.partial");
    std::ofstream(partial) << "complete";
    EXPECT_FALSE(fs::exists(path));  // nothing under the final name until done
  });
  EXPECT_EQ(slurp(path), "complete");
  EXPECT_FALSE(fs::exists(partial_path(path)));

  write_text_atomically(path, "second", Durability::fsync);
  EXPECT_EQ(slurp(path), "second");
  EXPECT_FALSE(fs::exists(partial_path(path)));
}

TEST(IoAtomic, FailingWriterKeepsTheOldFileAndRemovesThePartial) {
  TempDir tmp;
  const fs::path path = tmp.path() / "out.txt";
  write_text_atomically(path, "old");
  std::ofstream(partial_path(path)) << "stale leftover of a killed run";
  try {
    write_atomically(path, [](const fs::path& partial) {
      EXPECT_FALSE(fs::exists(partial));  // the stale one was cleared first
      std::ofstream(partial) << "half";
      throw std::runtime_error("device on fire");
    });
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), path.string())) << e.what();
    EXPECT_TRUE(contains(e.what(), "device on fire")) << e.what();
  }
  EXPECT_EQ(slurp(path), "old");
  EXPECT_FALSE(fs::exists(partial_path(path)));

  // A writer that "succeeds" without creating the file is a failure too.
  EXPECT_THROW(write_atomically(tmp.path() / "never.txt", [](const fs::path&) {}), std::runtime_error);
  EXPECT_FALSE(fs::exists(tmp.path() / "never.txt"));
}

TEST(IoAtomic, DirectoryThatCannotBeCreatedIsAnErrorNamingThePath) {
  TempDir tmp;
  const fs::path file = tmp.path() / "plain_file";
  std::ofstream(file) << "x";
  const fs::path path = file / "sub" / "out.txt";  // parent chain runs through a regular file
  bool called = false;
  try {
    write_atomically(path, [&](const fs::path&) { called = true; });
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), path.string())) << e.what();
  }
  EXPECT_FALSE(called);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_THROW(write_text_atomically(path, "x"), std::runtime_error);
  EXPECT_THROW(ProbeCsv(file / "probe.csv", {"t"}), std::runtime_error);
  RunJson j;
  EXPECT_THROW(j.write(file / "run.json"), std::runtime_error);
}

TEST(IoAtomic, DiskFullIsAnErrorAndLeavesNoFile) {
  TempDir tmp;
  const fs::path path = tmp.path() / "big.txt";
  const std::string big(1 << 20, 'x');
  {
    FileSizeLimit limit(4096);
    try {
      write_text_atomically(path, big);
      FAIL() << "expected std::runtime_error";
    } catch (const std::runtime_error& e) {
      EXPECT_TRUE(contains(e.what(), path.string())) << e.what();
    }
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(partial_path(path)));
}

TEST(IoAtomic, UncommittedFileIsDiscarded) {
  TempDir tmp;
  const fs::path path = tmp.path() / "log.txt";
  {
    AtomicFile f(path);
    f.write("some");
    f.flush();
    EXPECT_EQ(slurp(partial_path(path)), "some");
  }  // destroyed without commit: the exception path
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(partial_path(path)));

  AtomicFile f(path);
  f.write("all");
  AtomicFile moved = std::move(f);
  EXPECT_FALSE(f.is_open());
  moved.commit();
  EXPECT_FALSE(moved.is_open());
  EXPECT_EQ(slurp(path), "all");
  EXPECT_THROW(moved.write("more"), std::logic_error);
}

// ---- probe CSV ------------------------------------------------------------------------------------

TEST(IoProbeCsv, PartialWhileOpenFinalOnlyAfterClose) {
  TempDir tmp;
  const fs::path path = tmp.path() / "probes" / "p1.csv";
  const std::vector<double> r1 = {0.0, 0.1, 1.0 / 3.0, -0.0};
  const std::vector<double> r2 = {1e-300, 6.02214076e23, std::numeric_limits<double>::denorm_min(), -2.5};
  {
    ProbeCsv csv(path, {"t", "p,a", "say \"hi\"", "u"});
    EXPECT_EQ(csv.columns(), 4u);
    EXPECT_TRUE(csv.is_open());
    csv.row(r1);
    csv.row(r2);
    // Flushed after every row: a killed run leaves all rows so far, under the .partial name.
    EXPECT_TRUE(fs::exists(partial_path(path)));
    EXPECT_FALSE(fs::exists(path));
    EXPECT_EQ(lines_of(slurp(partial_path(path))).size(), 3u);
    csv.close();
    EXPECT_FALSE(csv.is_open());
    csv.close();  // idempotent
    EXPECT_THROW(csv.row(r1), std::logic_error);
  }
  EXPECT_FALSE(fs::exists(partial_path(path)));
  const auto lines = lines_of(slurp(path));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], R"(t,"p,a","say ""hi""",u)");
  for (std::size_t r = 0; r < 2; ++r) {
    const auto& want = r == 0 ? r1 : r2;
    const auto cells = split(lines[r + 1], ',');
    ASSERT_EQ(cells.size(), want.size());
    for (std::size_t c = 0; c < want.size(); ++c) {
      const double got = std::strtod(cells[c].c_str(), nullptr);
      EXPECT_EQ(got, want[c]) << cells[c];  // 17 significant digits read back exactly
      EXPECT_EQ(std::signbit(got), std::signbit(want[c])) << cells[c];
    }
  }
}

TEST(IoProbeCsv, RowSizeMismatchNamesTheFile) {
  TempDir tmp;
  const fs::path path = tmp.path() / "p.csv";
  ProbeCsv csv(path, {"t", "p"});
  try {
    csv.row({1.0});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), path.string())) << e.what();
  }
  csv.row({1.0, 2.0});  // still usable
  csv.close();
  EXPECT_EQ(lines_of(slurp(path)).size(), 2u);
  EXPECT_THROW(ProbeCsv(tmp.path() / "none.csv", {}), std::invalid_argument);
  EXPECT_FALSE(fs::exists(partial_path(tmp.path() / "none.csv")));
}

TEST(IoProbeCsv, DestructorClosesTheFile) {
  TempDir tmp;
  const fs::path path = tmp.path() / "p.csv";
  {
    ProbeCsv csv(path, {"t"});
    csv.row({42.0});
    ProbeCsv moved = std::move(csv);  // the moved-from object must not close anything
  }
  EXPECT_FALSE(fs::exists(partial_path(path)));
  EXPECT_EQ(slurp(path), "t\n42\n");
}

// A run resumed in place continues its probe file: the rows up to the resume step stay, later
// ones (the earlier run went past its checkpoint) and a row the kill cut short go, and a file
// with other columns is refused, naming the column, without touching it.
TEST(IoProbeCsv, ContinuingKeepsTheRowsUpToTheStep) {
  TempDir tmp;
  const fs::path path = tmp.path() / "p.csv";
  // A killed run's .partial: rows at steps 0, 10, 20, 30 and a cut one.
  {
    std::ofstream(partial_path(path)) << "time,step,E\n0,0,1\n0.5,10,2\n1,20,3\n1.5,30,4\n2,4";
  }
  {
    ProbeCsv csv = ProbeCsv::continuing(path, {"time", "step", "E"}, 20);
    EXPECT_EQ(csv.last_step(), 20);
    csv.row({1.5, 30, 40});
    EXPECT_EQ(csv.last_step(), 30);
  }
  EXPECT_EQ(slurp(path), "time,step,E\n0,0,1\n0.5,10,2\n1,20,3\n1.5,30,40\n");
  EXPECT_FALSE(fs::exists(partial_path(path)));
  // A finished run's file, continued from a step between two rows.
  {
    ProbeCsv csv = ProbeCsv::continuing(path, {"time", "step", "E"}, 25);
    EXPECT_EQ(csv.last_step(), 20);
  }
  EXPECT_EQ(slurp(path), "time,step,E\n0,0,1\n0.5,10,2\n1,20,3\n");
  // Other columns: refused, the file as it was.
  try {
    ProbeCsv::continuing(path, {"time", "step", "Ek"}, 20);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "column 3: 'E' there, 'Ek' here")) << e.what();
  }
  EXPECT_EQ(slurp(path), "time,step,E\n0,0,1\n0.5,10,2\n1,20,3\n");
  // Nothing to continue: a new series.
  ProbeCsv fresh = ProbeCsv::continuing(tmp.path() / "new.csv", {"time", "step"}, 20);
  EXPECT_EQ(fresh.last_step(), -1);
}

// ---- run.json -------------------------------------------------------------------------------------

TEST(IoRunJson, NestedKeysRoundTripThroughAParser) {
  TempDir tmp;
  RunJson j;
  j.set("case", "dam_break");
  j.set("name", std::string("run 1"));
  j.set("timings.neighbours", 1.25);
  j.set("timings.forces.total", 3.5);
  j.set("timings.forces.count", 7);
  j.set("steps", std::int64_t(1) << 40);
  j.set("big", std::numeric_limits<std::uint64_t>::max());
  j.set("particles", std::size_t(12345));
  j.set("ok", true);
  j.set("bad", std::nan(""));
  j.set_array("probes.p1", {1.0, 2.5, std::numeric_limits<double>::infinity()});
  j.set("timings.neighbours", 1.5);  // replaces

  const auto parsed = nlohmann::json::parse(j.dump());
  EXPECT_EQ(parsed["case"], "dam_break");
  EXPECT_EQ(parsed["name"], "run 1");
  EXPECT_EQ(parsed["timings"]["neighbours"].get<double>(), 1.5);
  EXPECT_EQ(parsed["timings"]["forces"]["total"].get<double>(), 3.5);
  EXPECT_TRUE(parsed["timings"]["forces"]["count"].is_number_integer());
  EXPECT_EQ(parsed["timings"]["forces"]["count"].get<int>(), 7);
  EXPECT_EQ(parsed["steps"].get<std::int64_t>(), std::int64_t(1) << 40);
  EXPECT_EQ(parsed["big"].get<std::uint64_t>(), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(parsed["particles"].get<int>(), 12345);
  EXPECT_TRUE(parsed["ok"].is_boolean());
  EXPECT_TRUE(parsed["bad"].is_null());
  ASSERT_TRUE(parsed["probes"]["p1"].is_array());
  EXPECT_EQ(parsed["probes"]["p1"][1].get<double>(), 2.5);
  EXPECT_TRUE(parsed["probes"]["p1"][2].is_null());
  EXPECT_EQ(parsed.size(), 9u);
  EXPECT_EQ(parsed["timings"].size(), 2u);

  const fs::path path = tmp.path() / "run.json";
  j.write(path);
  EXPECT_FALSE(fs::exists(partial_path(path)));
  EXPECT_EQ(nlohmann::json::parse(slurp(path)), parsed);

  RunJson copy = j;
  copy.set("case", "other");
  EXPECT_EQ(nlohmann::json::parse(j.dump())["case"], "dam_break");
}

TEST(IoRunJson, BadKeysAreRejected) {
  RunJson j;
  j.set("a", 1.0);
  j.set("obj.x", 1.0);
  EXPECT_THROW(j.set("", 1.0), std::invalid_argument);
  EXPECT_THROW(j.set("x..y", 1.0), std::invalid_argument);
  EXPECT_THROW(j.set(".x", 1.0), std::invalid_argument);
  EXPECT_THROW(j.set("x.", 1.0), std::invalid_argument);
  EXPECT_THROW(j.set("a.b", 1.0), std::invalid_argument);  // "a" is a number
  EXPECT_THROW(j.set("obj", 2.0), std::invalid_argument);  // would drop obj.x
  const auto parsed = nlohmann::json::parse(j.dump());
  EXPECT_EQ(parsed, nlohmann::json::parse(R"({"a": 1.0, "obj": {"x": 1.0}})"));
}
