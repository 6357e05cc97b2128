#pragma once
// The case file (TOML) as typed structs. docs/case-file.md documents every key.
#include <filesystem>
#include <string>
#include <vector>

#include "demo_stepper.hpp"
#include "geosph/core/config/document.hpp"
#include "geosph/core/particles/generate.hpp"

namespace geosph::app {

struct TimeSpec {
  double dt = 0;
  std::int64_t steps = 0;
};

struct OutputSpec {
  std::int64_t snapshot_every = 0;    // steps between snapshots (0: first and last only)
  std::vector<std::string> fields;    // particle fields written besides x
  std::int64_t probe_every = 1;       // steps between probe rows
  std::int64_t checkpoint_every = 0;  // steps between checkpoints (0: last only)
};

struct CaseSpec {
  std::string name;
  int dimension = 3;
  DemoParams demo;
  TimeSpec time;
  OutputSpec output;
  std::vector<BodySpec<2>> bodies2;  // dimension == 2
  std::vector<BodySpec<3>> bodies3;  // dimension == 3
};

/// Reads the whole case; every unknown key, wrong type, missing key or out-of-range value is a
/// config::ConfigError naming file:line:column.
CaseSpec read_case(const config::Document& doc);

}  // namespace geosph::app
