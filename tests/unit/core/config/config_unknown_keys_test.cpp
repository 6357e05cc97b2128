// geosph::config: check_no_unknown_keys reports keys that were never read, with their location.
#include <gtest/gtest.h>

#include <string>

#include "geosph/core/config/document.hpp"

namespace cfg = geosph::config;
using cfg::ConfigError;
using cfg::Document;

namespace {

std::string unknown_of(const Document& d) {
  try {
    d.check_no_unknown_keys();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError";
  return {};
}

}  // namespace

TEST(ConfigUnknownKeys, NoneWhenEverythingIsRead) {
  auto d = Document::parse(R"(title = "x"
[run]
dt = 1e-6
)",
                           "case.toml");
  (void)d.root().get<std::string>("title");
  (void)d.root().table("run").get<double>("dt");
  EXPECT_NO_THROW(d.check_no_unknown_keys());
  EXPECT_TRUE(d.unknown_keys().empty());
}

TEST(ConfigUnknownKeys, TopLevel) {
  auto d = Document::parse(R"(title = "x"
titel = "y"
)",
                           "case.toml");
  (void)d.root().get<std::string>("title");
  (void)d.root().optional_table("run");
  EXPECT_EQ(unknown_of(d), "case.toml:2:1: titel: unknown key (known keys here: title, run)");
}

TEST(ConfigUnknownKeys, NestedListsKnownKeysInReadOrder) {
  auto d = Document::parse(R"([output]
every = 10
evry = 5
)",
                           "case.toml");
  const auto out = d.root().table("output");
  (void)out.get<int>("every");
  (void)out.get_or<std::vector<std::string>>("fields", {});
  (void)out.get_or("directory", "out");
  EXPECT_EQ(unknown_of(d),
            "case.toml:3:1: output.evry: unknown key (known keys here: every, fields, directory)");
}

TEST(ConfigUnknownKeys, InsideArrayOfTables) {
  auto d = Document::parse(R"([[bodies]]
name = "soil"
density = 2000
[[bodies]]
name = "water"
  densty = 1000
)",
                           "case.toml");
  for (const auto& b : d.root().tables("bodies")) {
    (void)b.get<std::string>("name");
    (void)b.get_or("density", 1.0);
  }
  EXPECT_EQ(unknown_of(d),
            "case.toml:6:3: bodies[1].densty: unknown key (known keys here: name, density)");
}

TEST(ConfigUnknownKeys, InsideInlineTable) {
  auto d = Document::parse(R"(shape = { kind = "box", sise = [1, 2] }
)",
                           "case.toml");
  (void)d.root().table("shape").get<std::string>("kind");
  EXPECT_EQ(unknown_of(d), "case.toml:1:25: shape.sise: unknown key (known keys here: kind)");
}

TEST(ConfigUnknownKeys, UnreadTableIsReportedAsAWhole) {
  auto d = Document::parse(R"(title = "x"
[extra]
a = 1
b = 2
)",
                           "case.toml");
  (void)d.root().get<std::string>("title");
  EXPECT_EQ(unknown_of(d), "case.toml:2:2: extra: unknown key (known keys here: title)");
  EXPECT_EQ(d.unknown_keys().size(), 1u);
}

TEST(ConfigUnknownKeys, NothingReadInTable) {
  auto d = Document::parse(R"([solver]
tol = 1e-8
)",
                           "case.toml");
  (void)d.root().table("solver");
  EXPECT_EQ(unknown_of(d), "case.toml:2:1: solver.tol: unknown key (no keys are known here)");
}

TEST(ConfigUnknownKeys, FirstInSourceOrderNotAlphabetical) {
  auto d = Document::parse(R"([zeta]
unknown1 = 1
[alpha]
unknown2 = 2
)",
                           "case.toml");
  (void)d.root().table("zeta");
  (void)d.root().table("alpha");
  EXPECT_EQ(unknown_of(d), "case.toml:2:1: zeta.unknown1: unknown key (no keys are known here)");
  const auto all = d.unknown_keys();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[1].key(), "alpha.unknown2");
  EXPECT_EQ(all[1].where().line, 4);
}

TEST(ConfigUnknownKeys, HasDoesNotCountAsReading) {
  auto d = Document::parse("restart = \"a.h5\"\n", "case.toml");
  EXPECT_TRUE(d.root().has("restart"));
  EXPECT_EQ(unknown_of(d), "case.toml:1:1: restart: unknown key (no keys are known here)");
}

TEST(ConfigUnknownKeys, GetOrOfAbsentKeyIsKnown) {
  auto d = Document::parse("[run]\nsteps = 3\n", "case.toml");
  const auto run = d.root().table("run");
  (void)run.get_or("dt", 1.0);
  EXPECT_EQ(unknown_of(d), "case.toml:2:1: run.steps: unknown key (known keys here: dt)");
}

TEST(ConfigUnknownKeys, ArrayOfTablesNeverRead) {
  auto d = Document::parse(R"(title = "x"
[[probes]]
x = 1
)",
                           "case.toml");
  (void)d.root().get<std::string>("title");
  EXPECT_EQ(unknown_of(d), "case.toml:2:3: probes: unknown key (known keys here: title)");
}
