// geosph::config reader: typed reads, wrong types, missing keys, bounds, choices, files, syntax.
// Every error test asserts the whole message: file:line:column, key path and expected form.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "geosph/core/config/document.hpp"

namespace cfg = geosph::config;
using cfg::Bound;
using cfg::ConfigError;
using cfg::Document;

namespace {

/// what() of the ConfigError that f throws ("" and a test failure when it throws none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError";
  return {};
}

Document doc(const char* text) { return Document::parse(text, "case.toml"); }

std::filesystem::path temp_dir() {
  auto dir =
      std::filesystem::temp_directory_path() /
      ("geosph_config_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
       "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

// ---- Location and ConfigError ---------------------------------------------------------------

TEST(ConfigError, FormatsLocationKeyAndMessage) {
  EXPECT_EQ(cfg::to_string(cfg::Location{"case.toml", 12, 5}), "case.toml:12:5");
  EXPECT_EQ(cfg::to_string(cfg::Location{"--set bodies[0].density=3", 0, 0}),
            "--set bodies[0].density=3");
  EXPECT_TRUE(cfg::is_override(cfg::Location{"--set a=1", 0, 0}));
  EXPECT_FALSE(cfg::is_override(cfg::Location{"case.toml", 1, 1}));
  EXPECT_FALSE(cfg::is_override(cfg::Location{"case.toml", 0, 0}));

  const ConfigError e(cfg::Location{"case.toml", 12, 5}, "bodies[0].density",
                      "expected a number > 0, got -3");
  EXPECT_STREQ(e.what(), "case.toml:12:5: bodies[0].density: expected a number > 0, got -3");
  EXPECT_EQ(e.key(), "bodies[0].density");
  EXPECT_EQ(e.where().line, 12);
  EXPECT_EQ(e.where().column, 5);
  EXPECT_EQ(e.message(), "expected a number > 0, got -3");
  const ConfigError no_key(cfg::Location{"case.toml", 2, 3}, "", "TOML syntax error: x");
  EXPECT_STREQ(no_key.what(), "case.toml:2:3: TOML syntax error: x");
}

// ---- typed reads ------------------------------------------------------------------------------

TEST(ConfigReader, ReadsEveryValueType) {
  auto d = doc(R"(x = 2.5
f = 0.25
i = -7
n = 3
flag = true
name = "soil"
reals = [1.5, 2.0]
ints = [1, 2, 3]
names = ["rho", "p"]
g2 = [0.0, -9.81]
g3 = [0.0, 0.0, -9.81]
)");
  const auto r = d.root();
  EXPECT_EQ(r.get<double>("x"), 2.5);
  EXPECT_EQ(r.get<float>("f"), 0.25f);
  EXPECT_EQ(r.get<std::int64_t>("i"), -7);
  EXPECT_EQ(r.get<int>("n"), 3);
  EXPECT_EQ(r.get<bool>("flag"), true);
  EXPECT_EQ(r.get<std::string>("name"), "soil");
  EXPECT_EQ(r.get<std::vector<double>>("reals"), (std::vector<double>{1.5, 2.0}));
  EXPECT_EQ(r.get<std::vector<std::int64_t>>("ints"), (std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_EQ(r.get<std::vector<std::string>>("names"), (std::vector<std::string>{"rho", "p"}));
  EXPECT_EQ((r.get<std::array<double, 2>>("g2")), (std::array<double, 2>{0.0, -9.81}));
  EXPECT_EQ((r.get<std::array<double, 3>>("g3")), (std::array<double, 3>{0.0, 0.0, -9.81}));
  EXPECT_NO_THROW(d.check_no_unknown_keys());
}

// inf and nan are TOML literals but no quantity: rejected in scalars, vector and array components,
// with or without a bound, with the key's location (issue 26).
TEST(ConfigReader, NonFiniteNumbersAreRejectedEverywhere) {
  auto d = doc(R"(E = inf
nu = nan
low = -inf
g2 = [0.0, nan]
reals = [1.0, inf]
)");
  const auto r = d.root();
  EXPECT_EQ(error_of([&] { (void)r.get<double>("E"); }), "case.toml:1:5: E: expected a number (finite), got inf");
  EXPECT_NE(error_of([&] { (void)r.get("E", Bound<double>::positive()); }).find("case.toml:1:5: E: expected a number > 0 (finite)"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)r.get<double>("nu"); }).find("case.toml:2:6: nu: expected a number (finite)"), std::string::npos);
  EXPECT_NE(error_of([&] { (void)r.get<float>("low"); }).find("low: expected a number (finite)"), std::string::npos);
  EXPECT_NE(error_of([&] { (void)r.get<std::array<double, 2>>("g2"); }).find("g2[1]: expected a number (finite), got nan"), std::string::npos);
  EXPECT_NE(error_of([&] { (void)r.get<std::vector<double>>("reals"); }).find("reals[1]: expected a number (finite)"),
            std::string::npos);
}

TEST(ConfigReader, IntegerAcceptedWhereDoubleExpected) {
  auto d = doc(R"(dt = 1
density = 2500
reals = [1, 2.5]
origin = [0, 1, 2]
)");
  const auto r = d.root();
  EXPECT_EQ(r.get<double>("dt"), 1.0);
  EXPECT_EQ(r.get<float>("density"), 2500.0f);
  EXPECT_EQ(r.get("density", Bound<double>::positive()), 2500.0);
  EXPECT_EQ(r.get<std::vector<double>>("reals"), (std::vector<double>{1.0, 2.5}));
  EXPECT_EQ((r.get<std::array<double, 3>>("origin")), (std::array<double, 3>{0.0, 1.0, 2.0}));
}

TEST(ConfigReader, WrongTypeStringForNumber) {
  auto d = doc(R"(title = "x"
[case]
dimension = "three"
)");
  const auto c = d.root().table("case");
  EXPECT_EQ(error_of([&] { (void)c.get<int>("dimension"); }),
            "case.toml:3:13: case.dimension: expected an integer, got string \"three\"");
  EXPECT_EQ(error_of([&] { (void)c.get<double>("dimension"); }),
            "case.toml:3:13: case.dimension: expected a number, got string \"three\"");
  EXPECT_EQ(error_of([&] { (void)c.get("dimension", Bound<double>::positive()); }),
            "case.toml:3:13: case.dimension: expected a number > 0, got string \"three\"");
}

TEST(ConfigReader, WrongTypeDoubleForInteger) {
  auto d = doc(R"(steps = 2.5
count = 2.0
)");
  const auto r = d.root();
  EXPECT_EQ(error_of([&] { (void)r.get<int>("steps"); }),
            "case.toml:1:9: steps: expected an integer, got floating-point number 2.5");
  EXPECT_EQ(error_of([&] { (void)r.get<std::int64_t>("count"); }),
            "case.toml:2:9: count: expected an integer, got floating-point number 2.0");
  EXPECT_EQ(error_of([&] { (void)r.get<std::vector<std::int64_t>>("steps"); }),
            "case.toml:1:9: steps: expected an array of integers, got floating-point number 2.5");
}

TEST(ConfigReader, WrongTypeTableForArray) {
  auto d = doc(R"([output]
every = 10
[output.fields]
rho = true
)");
  const auto out = d.root().table("output");
  EXPECT_EQ(error_of([&] { (void)out.get<std::vector<std::string>>("fields"); }),
            "case.toml:3:1: output.fields: expected an array of strings, got table");
  EXPECT_EQ(error_of([&] { (void)out.get<std::array<double, 3>>("fields"); }),
            "case.toml:3:1: output.fields: expected an array of 3 numbers, got table");
}

TEST(ConfigReader, WrongTypeOfArrayElement) {
  auto d = doc(R"(fields = ["rho", 3]
reals = [1.0, "two"]
)");
  const auto r = d.root();
  EXPECT_EQ(error_of([&] { (void)r.get<std::vector<std::string>>("fields"); }),
            "case.toml:1:18: fields[1]: expected a string, got integer 3");
  EXPECT_EQ(error_of([&] { (void)r.get<std::vector<double>>("reals"); }),
            "case.toml:2:15: reals[1]: expected a number, got string \"two\"");
}

TEST(ConfigReader, WrongTypeBoolStringAndTable) {
  auto d = doc(R"(flag = "yes"
name = 3
run = 1
)");
  const auto r = d.root();
  EXPECT_EQ(error_of([&] { (void)r.get<bool>("flag"); }),
            "case.toml:1:8: flag: expected a boolean (true or false), got string \"yes\"");
  EXPECT_EQ(error_of([&] { (void)r.get<std::string>("name"); }),
            "case.toml:2:8: name: expected a string, got integer 3");
  EXPECT_EQ(error_of([&] { (void)r.table("run"); }),
            "case.toml:3:7: run: expected a table, got integer 1");
  EXPECT_EQ(error_of([&] { (void)r.optional_table("run"); }),
            "case.toml:3:7: run: expected a table, got integer 1");
}

TEST(ConfigReader, WrongTypeForArrayOfTables) {
  auto d = doc(R"(solids = 3
fluids = [{ name = "water" }, 2]
[bodies]
name = "soil"
)");
  const auto r = d.root();
  EXPECT_EQ(error_of([&] { (void)r.tables("bodies"); }),
            "case.toml:3:1: bodies: expected an array of tables (write [[bodies]] for each "
            "element, not [bodies]), got table");
  EXPECT_EQ(error_of([&] { (void)r.tables("solids"); }),
            "case.toml:1:10: solids: expected an array of tables ([[solids]]), got integer 3");
  EXPECT_EQ(error_of([&] { (void)r.tables("fluids"); }),
            "case.toml:2:31: fluids[1]: expected a table (element of the array of tables "
            "fluids), got integer 2");
}

TEST(ConfigReader, StdArrayOfWrongLength) {
  auto d = doc(R"(origin = [1.0, 2.0]
gravity = [0.0, 0.0, -9.81]
)");
  const auto r = d.root();
  EXPECT_EQ(error_of([&] { (void)r.get<std::array<double, 3>>("origin"); }),
            "case.toml:1:10: origin: expected an array of 3 numbers, got array of 2 elements");
  EXPECT_EQ(error_of([&] { (void)r.get<std::array<double, 2>>("gravity"); }),
            "case.toml:2:11: gravity: expected an array of 2 numbers, got array of 3 elements");
}

TEST(ConfigReader, IntegerOutOfIntRange) {
  auto d = doc("n = 3000000000\n");
  EXPECT_EQ(d.root().get<std::int64_t>("n"), 3000000000LL);
  EXPECT_EQ(error_of([&] { (void)d.root().get<int>("n"); }),
            "case.toml:1:5: n: expected an integer in the 32-bit range [-2147483648, "
            "2147483647], got 3000000000");
}

// ---- missing keys -----------------------------------------------------------------------------

TEST(ConfigReader, MissingKeyReportedAtItsTable) {
  auto d = doc(R"(title = "x"

[run]
steps = 1
)");
  const auto run = d.root().table("run");
  EXPECT_EQ(error_of([&] { (void)run.get("dt", Bound<double>::positive()); }),
            "case.toml:3:1: run.dt: missing key (expected a number > 0, e.g. dt = 1.0)");
  EXPECT_EQ(error_of([&] { (void)run.get<int>("n"); }),
            "case.toml:3:1: run.n: missing key (expected an integer, e.g. n = 1)");
  EXPECT_EQ(error_of([&] { (void)d.root().get<std::string>("name"); }),
            "case.toml:1:1: name: missing key (expected a string, e.g. name = \"...\")");
  EXPECT_EQ(error_of([&] { (void)run.get<std::array<double, 3>>("origin"); }),
            "case.toml:3:1: run.origin: missing key (expected an array of 3 numbers, e.g. "
            "origin = [0.0, 0.0, 0.0])");
  EXPECT_EQ(error_of([&] { (void)run.get("ratio", Bound<double>::in_open(0.0, 1.0)); }),
            "case.toml:3:1: run.ratio: missing key (expected a number in (0, 1), e.g. ratio = "
            "0.5)");
}

TEST(ConfigReader, MissingTable) {
  auto d = doc(R"(title = "x"
[[bodies]]
name = "soil"
)");
  EXPECT_EQ(error_of([&] { (void)d.root().table("run"); }),
            "case.toml:1:1: run: missing key (expected a table, e.g. [run])");
  const auto bodies = d.root().tables("bodies");
  ASSERT_EQ(bodies.size(), 1u);
  EXPECT_EQ(error_of([&] { (void)bodies[0].table("shape"); }),
            "case.toml:2:1: bodies[0].shape: missing key (expected a table, e.g. shape = { ... "
            "})");
  EXPECT_FALSE(d.root().optional_table("run").has_value());
  EXPECT_TRUE(d.root().tables("fluids").empty());
}

TEST(ConfigReader, MissingKeyInArrayOfTables) {
  auto d = doc(R"([[bodies]]
density = 2000
[[bodies]]
name = "water"
)");
  const auto bodies = d.root().tables("bodies");
  ASSERT_EQ(bodies.size(), 2u);
  EXPECT_EQ(bodies[0].get<double>("density"), 2000.0);
  EXPECT_EQ(error_of([&] { (void)bodies[1].get("density", Bound<double>::positive()); }),
            "case.toml:3:1: bodies[1].density: missing key (expected a number > 0, e.g. density "
            "= 1.0)");
}

// ---- bounds -----------------------------------------------------------------------------------

TEST(ConfigBound, DescribeAndOk) {
  EXPECT_EQ(Bound<double>::positive().describe(), "> 0");
  EXPECT_EQ(Bound<double>::non_negative().describe(), ">= 0");
  EXPECT_EQ(Bound<int>::at_least(1).describe(), ">= 1");
  EXPECT_EQ(Bound<double>::greater_than(1e-6).describe(), "> 1e-6");
  EXPECT_EQ(Bound<double>::in(0.0, 1.0).describe(), "in [0, 1]");
  EXPECT_EQ(Bound<double>::in_open(0.0, 0.5).describe(), "in (0, 0.5)");
  EXPECT_EQ(Bound<float>::at_most(0.1f).describe(), "<= 0.1");
  EXPECT_EQ(Bound<std::int64_t>::less_than(10).describe(), "< 10");
  EXPECT_EQ(Bound<double>::any().describe(), "");

  EXPECT_TRUE(Bound<double>::positive().ok(1e-300));
  EXPECT_FALSE(Bound<double>::positive().ok(0.0));
  EXPECT_TRUE(Bound<double>::non_negative().ok(0.0));
  EXPECT_FALSE(Bound<double>::non_negative().ok(-1e-300));
  EXPECT_TRUE(Bound<int>::at_least(1).ok(1));
  EXPECT_FALSE(Bound<int>::at_least(1).ok(0));
  EXPECT_FALSE(Bound<double>::greater_than(2.0).ok(2.0));
  EXPECT_TRUE(Bound<double>::in(0.0, 1.0).ok(0.0));
  EXPECT_TRUE(Bound<double>::in(0.0, 1.0).ok(1.0));
  EXPECT_FALSE(Bound<double>::in(0.0, 1.0).ok(1.0000001));
  EXPECT_FALSE(Bound<double>::in_open(0.0, 1.0).ok(0.0));
  EXPECT_FALSE(Bound<double>::in_open(0.0, 1.0).ok(1.0));
  EXPECT_TRUE(Bound<double>::in_open(0.0, 1.0).ok(0.5));
  EXPECT_FALSE(Bound<double>::positive().ok(std::numeric_limits<double>::quiet_NaN()));
}

TEST(ConfigBound, PositiveRejectsNegativeAndZero) {
  auto d = doc(R"([[bodies]]
name = "soil"
density = -3
[[bodies]]
density = 0.0
[[bodies]]
density = 1e-300
)");
  const auto b = d.root().tables("bodies");
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(error_of([&] { (void)b[0].get("density", Bound<double>::positive()); }),
            "case.toml:3:11: bodies[0].density: expected a number > 0, got -3");
  EXPECT_EQ(error_of([&] { (void)b[1].get("density", Bound<double>::positive()); }),
            "case.toml:5:11: bodies[1].density: expected a number > 0, got 0.0");
  EXPECT_EQ(b[2].get("density", Bound<double>::positive()), 1e-300);
}

TEST(ConfigBound, NonNegative) {
  auto d = doc("a = -0.5\nb = 0\n");
  EXPECT_EQ(error_of([&] { (void)d.root().get("a", Bound<double>::non_negative()); }),
            "case.toml:1:5: a: expected a number >= 0, got -0.5");
  EXPECT_EQ(d.root().get("b", Bound<int>::non_negative()), 0);
}

TEST(ConfigBound, AtLeast) {
  auto d = doc("threads = 0\nsteps = 1\n");
  EXPECT_EQ(error_of([&] { (void)d.root().get("threads", Bound<int>::at_least(1)); }),
            "case.toml:1:11: threads: expected an integer >= 1, got 0");
  EXPECT_EQ(d.root().get("steps", Bound<std::int64_t>::at_least(1)), 1);
}

TEST(ConfigBound, GreaterThan) {
  auto d = doc("h = 0.5\nk = 0.75\n");
  EXPECT_EQ(error_of([&] { (void)d.root().get("h", Bound<double>::greater_than(0.5)); }),
            "case.toml:1:5: h: expected a number > 0.5, got 0.5");
  EXPECT_EQ(d.root().get("k", Bound<double>::greater_than(0.5)), 0.75);
}

TEST(ConfigBound, ClosedInterval) {
  auto d = doc("phi = 1.5\nlo = 0\nhi = 1\norder = 5\n");
  const auto r = d.root();
  EXPECT_EQ(error_of([&] { (void)r.get("phi", Bound<double>::in(0.0, 1.0)); }),
            "case.toml:1:7: phi: expected a number in [0, 1], got 1.5");
  EXPECT_EQ(r.get("lo", Bound<double>::in(0.0, 1.0)), 0.0);
  EXPECT_EQ(r.get("hi", Bound<double>::in(0.0, 1.0)), 1.0);
  EXPECT_EQ(error_of([&] { (void)r.get("order", Bound<int>::in(1, 3)); }),
            "case.toml:4:9: order: expected an integer in [1, 3], got 5");
}

TEST(ConfigBound, OpenInterval) {
  auto d = doc("nu = 0.5\nc = 1.0\nz = 0\n");
  const auto r = d.root();
  EXPECT_EQ(error_of([&] { (void)r.get("nu", Bound<double>::in_open(0.0, 0.5)); }),
            "case.toml:1:6: nu: expected a number in (0, 0.5), got 0.5");
  EXPECT_EQ(error_of([&] { (void)r.get("c", Bound<float>::in_open(0.0f, 1.0f)); }),
            "case.toml:2:5: c: expected a number in (0, 1), got 1.0");
  EXPECT_EQ(error_of([&] { (void)r.get("z", Bound<double>::in_open(0.0, 1.0)); }),
            "case.toml:3:5: z: expected a number in (0, 1), got 0");
  EXPECT_EQ(r.get("c", Bound<double>::in_open(0.0, 2.0)), 1.0);
}

TEST(ConfigBound, AtMostAndLessThan) {
  auto d = doc("cfl = 0.5\nlevel = 10\n");
  EXPECT_EQ(error_of([&] { (void)d.root().get("cfl", Bound<double>::at_most(0.4)); }),
            "case.toml:1:7: cfl: expected a number <= 0.4, got 0.5");
  EXPECT_EQ(error_of([&] { (void)d.root().get("level", Bound<int>::less_than(10)); }),
            "case.toml:2:9: level: expected an integer < 10, got 10");
}

TEST(ConfigBound, GetOrWithBound) {
  auto d = doc("cfl = -1\n");
  const auto r = d.root();
  EXPECT_EQ(r.get_or("dt", 1e-6, Bound<double>::positive()), 1e-6);
  EXPECT_EQ(r.get_or("steps", 10, Bound<int>::at_least(1)), 10);
  EXPECT_EQ(r.get_or("h", 2, Bound<double>::positive()), 2.0);  // int fallback for a double
  EXPECT_EQ(error_of([&] { (void)r.get_or("cfl", 0.3, Bound<double>::in_open(0.0, 1.0)); }),
            "case.toml:1:7: cfl: expected a number in (0, 1), got -1");
}

// ---- get_or -----------------------------------------------------------------------------------

TEST(ConfigReader, GetOrFallbackOnlyWhenAbsent) {
  auto d = doc(R"(steps = 5
name = 3
)");
  const auto r = d.root();
  EXPECT_EQ(r.get_or("dt", 1e-6), 1e-6);
  EXPECT_EQ(r.get_or("steps", 10), 5);
  EXPECT_EQ(r.get_or("threads", 4), 4);
  EXPECT_EQ(r.get_or("flag", true), true);
  EXPECT_EQ(r.get_or("directory", "out"), std::string("out"));
  EXPECT_EQ(r.get_or<std::vector<std::string>>("fields", {"rho", "p"}),
            (std::vector<std::string>{"rho", "p"}));
  EXPECT_EQ((r.get_or("g", std::array<double, 3>{0, 0, -9.81})),
            (std::array<double, 3>{0, 0, -9.81}));
  // Present but of the wrong type: an error, never the fallback.
  EXPECT_EQ(error_of([&] { (void)r.get_or<std::string>("name", "x"); }),
            "case.toml:2:8: name: expected a string, got integer 3");
  EXPECT_EQ(error_of([&] { (void)r.get_or("name", "x"); }),
            "case.toml:2:8: name: expected a string, got integer 3");
}

// ---- choices ----------------------------------------------------------------------------------

TEST(ConfigReader, BadChoiceListsChoices) {
  auto d = doc(R"(kernel = "cubic"
scheme = 2
)");
  const auto r = d.root();
  EXPECT_EQ(error_of([&] {
              (void)r.get_choice("kernel", {"wendland", "quintic"});
            }),
            "case.toml:1:10: kernel: expected one of \"wendland\", \"quintic\", got \"cubic\"");
  EXPECT_EQ(error_of([&] {
              (void)r.get_choice("scheme", {"explicit", "implicit"});
            }),
            "case.toml:2:10: scheme: expected one of \"explicit\", \"implicit\", got integer 2");
  EXPECT_EQ(error_of([&] {
              (void)r.get_choice("model", {"elastic", "drucker-prager"});
            }),
            "case.toml:1:1: model: missing key (expected one of \"elastic\", \"drucker-prager\", "
            "e.g. model = \"elastic\")");
  EXPECT_EQ(r.get_choice_or("model", "elastic", {"elastic", "drucker-prager"}), "elastic");
  EXPECT_EQ(error_of([&] { (void)r.get_choice_or("kernel", "wendland", {"wendland"}); }),
            "case.toml:1:10: kernel: expected one of \"wendland\", got \"cubic\"");
  EXPECT_EQ(r.get_choice("kernel", {"wendland", "cubic"}), "cubic");
}

// ---- Node API ---------------------------------------------------------------------------------

TEST(ConfigReader, NodePathsKeysLocationAndFail) {
  auto d = doc(R"(zeta = 1
alpha = 2
[[bodies]]
name = "soil"
  [bodies.shape]
  kind = "box"
)");
  const auto r = d.root();
  EXPECT_EQ(r.path(), "");
  EXPECT_EQ(r.keys(), (std::vector<std::string>{"zeta", "alpha", "bodies"}));
  EXPECT_TRUE(r.has("zeta"));
  EXPECT_FALSE(r.has("beta"));
  const auto bodies = r.tables("bodies");
  ASSERT_EQ(bodies.size(), 1u);
  EXPECT_EQ(bodies[0].path(), "bodies[0]");
  EXPECT_EQ(cfg::to_string(bodies[0].location()), "case.toml:3:1");
  const auto shape = bodies[0].table("shape");
  EXPECT_EQ(shape.path(), "bodies[0].shape");
  EXPECT_EQ(cfg::to_string(shape.location()), "case.toml:5:3");
  EXPECT_EQ(cfg::to_string(shape.location("kind")), "case.toml:6:10");
  EXPECT_EQ(error_of([&] { shape.fail("kind", "boxes need a size"); }),
            "case.toml:6:10: bodies[0].shape.kind: boxes need a size");
  EXPECT_EQ(error_of([&] { shape.fail("size", "boxes need a size"); }),
            "case.toml:5:3: bodies[0].shape.size: boxes need a size");
  EXPECT_EQ(error_of([&] { shape.fail("shape is empty"); }),
            "case.toml:5:3: bodies[0].shape: shape is empty");
  EXPECT_EQ(d.source_name(), "case.toml");
}

TEST(ConfigReader, NodeOutlivesDocument) {
  std::optional<cfg::Node> run;
  {
    auto d = doc("[run]\ndt = 0.5\n");
    run = d.root().table("run");
  }
  EXPECT_EQ(run->get<double>("dt"), 0.5);
}

TEST(ConfigReader, QuotedKeysInPaths) {
  auto d = doc(R"([materials."dense sand"]
phi = "thirty"
)");
  const auto m = d.root().table("materials").table("dense sand");
  EXPECT_EQ(m.path(), "materials.\"dense sand\"");
  EXPECT_EQ(
      error_of([&] { (void)m.get<double>("phi"); }),
      "case.toml:2:7: materials.\"dense sand\".phi: expected a number, got string \"thirty\"");
}

// ---- syntax errors and files ------------------------------------------------------------------

TEST(ConfigLoad, SyntaxErrorHasTomlPosition) {
  const std::string e = error_of([] { (void)Document::parse("a = 1\nb = = 2\n", "case.toml"); });
  EXPECT_EQ(e.rfind("case.toml:2:5: TOML syntax error: ", 0), 0u) << e;
  EXPECT_NE(e.find("could not determine value type"), std::string::npos) << e;

  const std::string dup =
      error_of([] { (void)Document::parse("[run]\ndt = 1\ndt = 2\n", "case.toml"); });
  EXPECT_EQ(dup.rfind("case.toml:3:", 0), 0u) << dup;
  EXPECT_NE(dup.find("TOML syntax error: "), std::string::npos) << dup;
  EXPECT_NE(dup.find("dt"), std::string::npos) << dup;

  try {
    (void)Document::parse("x = [1, 2\n", "case.toml");
    FAIL() << "no error";
  } catch (const ConfigError& err) {
    EXPECT_EQ(err.where().file, "case.toml");
    EXPECT_GE(err.where().line, 1);
    EXPECT_EQ(err.key(), "");
  }
}

TEST(ConfigLoad, LoadsFileAndReportsItsPath) {
  const auto dir = temp_dir();
  const auto file = dir / "case.toml";
  std::ofstream(file) << "[run]\ndt = -1.0\n";
  auto d = Document::load(file);
  EXPECT_EQ(d.source_name(), file.string());
  EXPECT_EQ(error_of([&] { (void)d.root().table("run").get("dt", Bound<double>::positive()); }),
            file.string() + ":2:6: run.dt: expected a number > 0, got -1.0");
  std::filesystem::remove_all(dir);
}

TEST(ConfigLoad, SyntaxErrorInFileNamesFile) {
  const auto dir = temp_dir();
  const auto file = dir / "broken.toml";
  std::ofstream(file) << "[run\ndt = 1\n";
  const std::string e = error_of([&] { (void)Document::load(file); });
  EXPECT_EQ(e.rfind(file.string() + ":1:", 0), 0u) << e;
  EXPECT_NE(e.find("TOML syntax error"), std::string::npos) << e;
  std::filesystem::remove_all(dir);
}

TEST(ConfigLoad, NonexistentFileNamesFileAndReason) {
  const auto file = std::filesystem::temp_directory_path() / "geosph_no_such_dir" / "case.toml";
  try {
    (void)Document::load(file);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 (file.string() + ": cannot read the configuration file: No such file or directory")
                     .c_str());
    EXPECT_EQ(e.where().file, file.string());
    EXPECT_EQ(e.where().line, 0);
  }
}

TEST(ConfigLoad, DirectoryIsNotAFile) {
  const auto dir = temp_dir();
  EXPECT_EQ(error_of([&] { (void)Document::load(dir); }),
            dir.string() + ": cannot read the configuration file: Is a directory");
  std::filesystem::remove_all(dir);
}

TEST(ConfigLoad, UnreadableFileNamesReason) {
  const auto dir = temp_dir();
  const auto file = dir / "secret.toml";
  std::ofstream(file) << "a = 1\n";
  std::filesystem::permissions(file, std::filesystem::perms::none);
  if (std::ifstream(file).good()) {
    std::filesystem::remove_all(dir);
    GTEST_SKIP() << "running with privileges that ignore file permissions";
  }
  EXPECT_EQ(error_of([&] { (void)Document::load(file); }),
            file.string() + ": cannot read the configuration file: Permission denied");
  std::filesystem::remove_all(dir);
}
