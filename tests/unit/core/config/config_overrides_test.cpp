// geosph::config overrides (`--set key.path=value`) and dump_toml.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "geosph/core/config/document.hpp"

namespace cfg = geosph::config;
using cfg::Bound;
using cfg::ConfigError;
using cfg::Document;

namespace {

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

constexpr const char* kCase = R"(title = "dam"
[run]
dt = 1e-6
steps = 100
[output]
fields = ["rho", "p"]
[[bodies]]
name = "soil"
density = 2000
[[bodies]]
name = "water"
density = 1000
)";

Document with(const std::vector<std::string>& overrides) {
  return Document::parse(kCase, "case.toml", overrides);
}

}  // namespace

TEST(ConfigOverrides, SetExistingKey) {
  auto d = with({"run.dt=2e-6", "run.steps = 7"});
  const auto run = d.root().table("run");
  EXPECT_EQ(run.get<double>("dt"), 2e-6);
  EXPECT_EQ(run.get<int>("steps"), 7);
  EXPECT_EQ(cfg::to_string(run.location("dt")), "--set run.dt=2e-6");
  EXPECT_TRUE(cfg::is_override(run.location("dt")));
  EXPECT_EQ(cfg::to_string(run.location()), "case.toml:2:1");  // the table is still the file's
}

TEST(ConfigOverrides, CreatesNewNestedTables) {
  auto d = with({"solver.poisson.tol=1e-8", "run.threads=4"});
  const auto solver = d.root().table("solver");
  const auto poisson = solver.table("poisson");
  EXPECT_EQ(poisson.get<double>("tol"), 1e-8);
  EXPECT_EQ(poisson.path(), "solver.poisson");
  EXPECT_EQ(cfg::to_string(poisson.location()), "--set solver.poisson.tol=1e-8");
  EXPECT_EQ(d.root().table("run").get<int>("threads"), 4);
  EXPECT_EQ(d.root().table("run").get<double>("dt"), 1e-6);  // siblings untouched
}

TEST(ConfigOverrides, ArrayOfTablesElement) {
  auto d = with({"bodies[1].density=2500", "bodies[0].friction=0.6"});
  const auto bodies = d.root().tables("bodies");
  ASSERT_EQ(bodies.size(), 2u);
  EXPECT_EQ(bodies[0].get<double>("density"), 2000.0);
  EXPECT_EQ(bodies[1].get<double>("density"), 2500.0);
  EXPECT_EQ(bodies[0].get<double>("friction"), 0.6);
  EXPECT_EQ(cfg::to_string(bodies[1].location("density")), "--set bodies[1].density=2500");
}

TEST(ConfigOverrides, ArrayElementOfValues) {
  auto d = with({"output.fields[1]=\"u\""});
  EXPECT_EQ(d.root().table("output").get<std::vector<std::string>>("fields"),
            (std::vector<std::string>{"rho", "u"}));
}

TEST(ConfigOverrides, BadIndex) {
  EXPECT_EQ(error_of([] { (void)with({"bodies[2].density=1"}); }),
            "--set bodies[2].density=1: bodies[2].density: index 2 is out of range (bodies has "
            "2 elements)");
  EXPECT_EQ(error_of([] { (void)with({"probes[0].x=1"}); }),
            "--set probes[0].x=1: probes[0].x: cannot set probes[0]: probes is not set (an "
            "override can only address existing array elements)");
  EXPECT_EQ(error_of([] { (void)with({"run[0].dt=1"}); }),
            "--set run[0].dt=1: run[0].dt: cannot set run[0]: run holds table, not an array");
  EXPECT_EQ(error_of([] { (void)with({"output.fields[0].x=1"}); }),
            "--set output.fields[0].x=1: output.fields[0].x: cannot set output.fields[0].x: "
            "output.fields[0] holds string \"rho\", not a table");
  try {
    (void)with({"bodies[9].density=1"});
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().line, 0);
    EXPECT_EQ(e.where().file, "--set bodies[9].density=1");
    EXPECT_EQ(e.key(), "bodies[9].density");
  }
}

TEST(ConfigOverrides, BadPath) {
  EXPECT_EQ(error_of([] { (void)with({"run.dt.x=1"}); }),
            "--set run.dt.x=1: run.dt.x: cannot set run.dt.x: run.dt holds floating-point "
            "number 1e-6, not a table");
  EXPECT_EQ(error_of([] { (void)with({"title.sub=1"}); }),
            "--set title.sub=1: title.sub: cannot set title.sub: title holds string \"dam\", not "
            "a table");
  EXPECT_EQ(error_of([] { (void)with({"run..dt=1"}); }),
            "--set run..dt=1: run..dt: bad key path (expected bare keys separated by '.', each "
            "optionally followed by [index], e.g. run.dt=1e-6 or bodies[0].density=2500)");
  EXPECT_EQ(error_of([] {
              (void)with({"bodies[x].density=1"});
            }).rfind("--set bodies[x].density=1: bodies[x].density: bad key path", 0),
            0u);
  EXPECT_EQ(error_of([] { (void)with({"=3"}); }).rfind("--set =3: bad key path", 0), 0u);
  EXPECT_EQ(error_of([] { (void)with({"run.dt"}); }),
            "--set run.dt: expected key.path=value (e.g. run.dt=1e-6 or "
            "bodies[0].density=2500)");
}

TEST(ConfigOverrides, ValueParsedAsTomlOrBareString) {
  auto d = with({"output.dir=results/a", "output.label=\"quoted text\"", "output.flag=true",
                 "output.every=[1,2,3]", "output.sub={a=1}", "output.date=2024-01-01",
                 "output.word=hello world", "output.empty="});
  const auto out = d.root().table("output");
  EXPECT_EQ(out.get<std::string>("dir"), "results/a");
  EXPECT_EQ(out.get<std::string>("label"), "quoted text");
  EXPECT_EQ(out.get<bool>("flag"), true);
  EXPECT_EQ(out.get<std::vector<std::int64_t>>("every"), (std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_EQ(out.table("sub").get<int>("a"), 1);
  EXPECT_EQ(out.get<std::string>("date"), "2024-01-01");
  EXPECT_EQ(out.get<std::string>("word"), "hello world");
  EXPECT_EQ(out.get<std::string>("empty"), "");
}

TEST(ConfigOverrides, ValueIsTypeCheckedLikeAFileValue) {
  auto d = with({"run.dt=abc", "run.steps=2.5", "bodies[0].density=-3"});
  const auto run = d.root().table("run");
  EXPECT_EQ(error_of([&] { (void)run.get<double>("dt"); }),
            "--set run.dt=abc: run.dt: expected a number, got string \"abc\"");
  EXPECT_EQ(error_of([&] { (void)run.get<int>("steps"); }),
            "--set run.steps=2.5: run.steps: expected an integer, got floating-point number 2.5");
  const auto bodies = d.root().tables("bodies");
  EXPECT_EQ(error_of([&] { (void)bodies[0].get("density", Bound<double>::positive()); }),
            "--set bodies[0].density=-3: bodies[0].density: expected a number > 0, got -3");
}

TEST(ConfigOverrides, LaterOverrideWins) {
  auto d = with({"run.dt=1", "run.dt=3"});
  EXPECT_EQ(d.root().table("run").get<double>("dt"), 3.0);
  EXPECT_EQ(cfg::to_string(d.root().table("run").location("dt")), "--set run.dt=3");
}

TEST(ConfigOverrides, UnknownKeyFromOverrideIsReported) {
  auto d = with({"run.dtt=1"});
  const auto r = d.root();
  (void)r.get<std::string>("title");
  const auto run = r.table("run");
  (void)run.get<double>("dt");
  (void)run.get<int>("steps");
  (void)r.table("output").get<std::vector<std::string>>("fields");
  for (const auto& b : r.tables("bodies")) {
    (void)b.get<std::string>("name");
    (void)b.get<double>("density");
  }
  try {
    d.check_no_unknown_keys();
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "--set run.dtt=1: run.dtt: unknown key (known keys here: dt, steps)");
  }
}

TEST(ConfigOverrides, FileUnknownKeysReportedBeforeOverrideOnes) {
  auto d = Document::parse("[run]\ndt = 1\nbogus = 2\n", "case.toml", {"run.also=1"});
  (void)d.root().table("run").get<double>("dt");
  const auto all = d.unknown_keys();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_STREQ(all[0].what(), "case.toml:3:1: run.bogus: unknown key (known keys here: dt)");
  EXPECT_STREQ(all[1].what(), "--set run.also=1: run.also: unknown key (known keys here: dt)");
}

TEST(ConfigOverrides, DumpTomlHoldsEffectiveConfiguration) {
  auto d = with(
      {"bodies[1].density=2500", "output.dir=results/a", "run.dt=2e-6", "solver.poisson.tol=1e-8"});
  const std::string dump = d.dump_toml();
  EXPECT_NE(dump.find("density = 2500\n"), std::string::npos) << dump;
  EXPECT_NE(dump.find("dir = \"results/a\"\n"), std::string::npos) << dump;
  EXPECT_NE(dump.find("dt = 2e-6\n"), std::string::npos) << dump;
  EXPECT_NE(dump.find("[solver.poisson]\ntol = 1e-8\n"), std::string::npos) << dump;
  EXPECT_EQ(dump.find("density = 1000"), std::string::npos) << dump;
  // The dump is valid TOML holding the effective values.
  auto back = Document::parse(dump, "dump.toml");
  EXPECT_EQ(back.root().table("run").get<double>("dt"), 2e-6);
  EXPECT_EQ(back.root().table("run").get<int>("steps"), 100);
  EXPECT_EQ(back.root().table("solver").table("poisson").get<double>("tol"), 1e-8);
  EXPECT_EQ(back.root().table("output").get<std::string>("dir"), "results/a");
  const auto bodies = back.root().tables("bodies");
  ASSERT_EQ(bodies.size(), 2u);
  EXPECT_EQ(bodies[1].get<double>("density"), 2500.0);
  EXPECT_EQ(bodies[1].get<std::string>("name"), "water");
}

TEST(ConfigOverrides, DumpTomlRoundTripsEveryKindOfValue) {
  const char* text = R"(title = "say \"hi\"\tnow"
ratio = 0.1
count = -3
flag = false
when = 1979-05-27T07:32:00Z
empty = []
nested = [[1, 2], [3.5]]
shape = { kind = "box", size = [1.0, 2.0], inner = { a = 1 } }
fluids = [{ name = "water" }, { name = "oil" }]
[empty_table]
[a.b.c]
x = 1
[[bodies]]
name = "soil"
  [bodies.shape]
  r = 0.5
  [[bodies.probes]]
  at = [0.0, 1.0]
[[bodies]]
name = "water"
)";
  const auto d = Document::parse(text, "case.toml", {"a.b.c.y=2.5"});
  const std::string dump = d.dump_toml();
  const auto back = Document::parse(dump, "dump.toml");
  EXPECT_EQ(back.dump_toml(), dump);  // a fixed point: nothing lost or reordered
  const auto r = back.root();
  EXPECT_EQ(r.get<std::string>("title"), "say \"hi\"\tnow");
  EXPECT_EQ(r.get<double>("ratio"), 0.1);
  EXPECT_EQ(r.get<int>("count"), -3);
  EXPECT_TRUE(r.get<std::vector<double>>("empty").empty());
  EXPECT_EQ(r.table("shape").table("inner").get<int>("a"), 1);
  EXPECT_EQ(r.tables("fluids").at(1).get<std::string>("name"), "oil");
  EXPECT_TRUE(r.has("empty_table"));
  EXPECT_EQ(r.table("a").table("b").table("c").get<double>("y"), 2.5);
  const auto bodies = r.tables("bodies");
  ASSERT_EQ(bodies.size(), 2u);
  EXPECT_EQ(bodies[0].table("shape").get<double>("r"), 0.5);
  EXPECT_EQ((bodies[0].tables("probes").at(0).get<std::array<double, 2>>("at")),
            (std::array<double, 2>{0.0, 1.0}));
  EXPECT_EQ(bodies[1].get<std::string>("name"), "water");
  EXPECT_NE(dump.find("ratio = 0.1\n"), std::string::npos) << dump;
}
