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

/// The sample material (one per case for now) and the solid's numerical parameters. Present
/// only when the case file has a [material] table; without it the case is the kinematic demo.
struct MaterialSpec {
  std::string model;  // elastic, rankine, mohr_coulomb, drucker_prager
  double E = 0, nu = 0;
  double tensile_strength = 0;          // rankine
  double cohesion = 0, friction_deg = 0, dilatancy_deg = 0;  // mohr_coulomb, drucker_prager
  double softening = 0, residual = 0;   // H and the floor of the softened strength
  double eps_limit = 0;                 // damage; 0: none
};

struct SolidSpec {
  bool enabled = false;
  MaterialSpec material;
  double hourglass = 0.1, cfl = 0.3;
  std::vector<double> gravity;
  bool force_dt = false;
  bool dt_given = false;
};

struct BodyExtra {
  bool tool = false;
  std::vector<double> velocity;  // initial (sample) or prescribed (tool)
};

struct CaseSpec {
  std::string name;
  int dimension = 3;
  DemoParams demo;
  TimeSpec time;
  OutputSpec output;
  std::vector<BodySpec<2>> bodies2;  // dimension == 2
  std::vector<BodySpec<3>> bodies3;  // dimension == 3
  std::vector<BodyExtra> body_extra;  // per body, in order
  SolidSpec solid;
};

/// Reads the whole case; every unknown key, wrong type, missing key or out-of-range value is a
/// config::ConfigError naming file:line:column.
CaseSpec read_case(const config::Document& doc);

}  // namespace geosph::app
