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

/// A material ([material], or each of [[materials]]) and the solid's numerical parameters.
/// Present only when the case file has materials; without them the case is the kinematic demo.
struct MaterialSpec {
  std::string name;   // "default" for a single [material] table
  std::string model;  // elastic, rankine, mohr_coulomb, drucker_prager
  double E = 0, nu = 0;
  double tensile_strength = 0;          // rankine
  double cohesion = 0, friction_deg = 0, dilatancy_deg = 0;  // mohr_coulomb, drucker_prager
  double softening = 0, residual = 0;   // H and the floor of the softened strength
  double eps_limit = 0;                 // damage; 0: none
  double ambient_pressure = 0;          // confining pressure of the medium around the body [Pa]
};

struct SolidSpec {
  bool enabled = false;
  std::vector<MaterialSpec> materials;  // one model family per case (docs/solid.md)
  /// The family every material shares: the first material's model.
  const std::string& model() const { return materials.front().model; }
  bool any_damage() const {
    for (const auto& m : materials)
      if (m.eps_limit > 0) return true;
    return false;
  }
  double hourglass = 0.1, cfl = 0.3;
  std::vector<double> gravity;
  bool force_dt = false;
  bool dt_given = false;
};

struct BodyExtra {
  bool tool = false;       // kind = "tool": rigid, prescribed velocity
  bool membrane = false;   // kind = "membrane": ghosts at a fixed collision stress
  double membrane_pressure = 0;   // p0 [Pa] of a membrane (compression positive)
  Index material = 0;             // index into SolidSpec::materials
  std::vector<double> velocity;   // initial (sample) or prescribed (tool)
  std::vector<double> initial_stress;  // Cauchy stress along the axes [Pa] (xx, yy, zz), or empty
};

/// Velocity components held at zero for the deformable particles of a body inside a region
/// (supports, rollers): [[constraints]].
template <int D>
struct ConstraintSpec {
  Index body = 0;
  shapes::Shape<D> region;
  Index mask = 0;  // bit k: component k fixed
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
  std::vector<ConstraintSpec<2>> constraints2;
  std::vector<ConstraintSpec<3>> constraints3;
  SolidSpec solid;
};

/// Reads the whole case; every unknown key, wrong type, missing key or out-of-range value is a
/// config::ConfigError naming file:line:column.
CaseSpec read_case(const config::Document& doc);

}  // namespace geosph::app
