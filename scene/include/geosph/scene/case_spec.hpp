#pragma once
// The case file (TOML) as typed structs. docs/case-file.md documents every key.
#include <filesystem>
#include <string>
#include <vector>

#include "geosph/scene/demo_stepper.hpp"
#include "geosph/core/config/document.hpp"
#include "geosph/core/particles/generate.hpp"
#include "geosph/solid/contact/friction.hpp"
#include "geosph/solid/tl/pair_weight_storage.hpp"

namespace geosph::scene {

struct TimeSpec {
  double dt = 0;
  std::int64_t steps = 0;
};

struct OutputSpec {
  std::int64_t snapshot_every = 0;    // steps between snapshots (0: first and last only)
  std::vector<std::string> fields;    // particle fields written besides x
  std::int64_t probe_every = 1;       // steps between probe rows
  std::int64_t checkpoint_every = 0;  // steps between checkpoints (0: last only)
  /// Snapshots written by a background thread while the next steps run: "auto" (on where the
  /// state lives in device memory), "on", "off" (apps/src/overlapped_output.hpp).
  std::string overlap = "auto";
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
  bool contact_yield = false;           // collision strain through the material's return (docs/solid.md)
  bool detachment_keeps_stress = false;  // a detaching particle's contact starts at its stress
  bool detach_fragments = false;         // a particle left with <= D joined T neighbours detaches
  bool damage_before_forces = false;     // solid.damage_update = "before_forces" (the order before review item 6)
  bool pairs_once = true;                // solid.force_pass = "pairs_once" (host blocks, GPU atomic adds) or "gather"
  solid::PairWeightStorage pair_weights = solid::PairWeightStorage::automatic;  // solid.pair_weights
  double contact_friction = -1;          // Coulomb coefficient of contact; < 0: none (rough)
  std::vector<solid::ContactFrictionPair> friction_pairs;  // [[solid.friction_pairs]]
  double viscosity_alpha = 0, viscosity_beta = 0;  // Monaghan's artificial viscosity (none by default)
  std::vector<double> gravity;
  std::int64_t stage_iterations = 0;  // dry cases: self-weight stage (dynamic relaxation) before t = 0
  double stage_damping = 0.02;        // velocities scaled by (1 - damping) after each stage step
  bool force_dt = false;
  bool dt_given = false;
};

/// A vector program of time: values holds D numbers per time (flat, as polygon vertices).
struct VectorTableSpec {
  std::vector<double> times, values;
  bool linear = true;
  bool given() const { return !times.empty(); }
};

struct BodyExtra {
  bool tool = false;       // kind = "tool": rigid, prescribed velocity
  bool membrane = false;   // kind = "membrane": ghosts at a fixed collision stress
  double membrane_pressure = 0;   // p0 [Pa] of a membrane (compression positive)
  Index material = 0;             // index into SolidSpec::materials
  std::vector<double> velocity;   // initial (sample) or prescribed (tool)
  VectorTableSpec velocity_table; // tool: prescribed velocity by time (replaces `velocity`)
  Index force_free = 0;           // tool, force_control: bit k: component k follows the force balance
  VectorTableSpec force_table;    // tool, force_control: the applied force by time [N; N/m in 2D]
  std::vector<double> initial_stress;  // Cauchy stress along the axes [Pa] (xx, yy, zz), or empty
  // geostatic_stress: sigma_v = -rho |g| (surface - y) on the last axis, K0 sigma_v on the others.
  bool geostatic = false;
  double geostatic_surface = 0, geostatic_k0 = 0;
};

/// A piecewise-linear profile along one axis, `width` values per coordinate (flat), constant
/// beyond the ends: a mode shape ([[initial_velocity]]), a measured in-situ stress by depth
/// ([[initial_stress]]).
struct ProfileSpec {
  int axis = 0;
  std::size_t width = 0;
  std::vector<double> coordinates, values;
  bool empty() const { return coordinates.empty(); }
  /// The `width` values at coordinate c.
  std::vector<double> at(double c) const;
};

/// Initial stress of the sample particles of a body inside a region ([[initial_stress]], applied
/// after the bodies' own, in order): along the axes, or lithostatic by depth.
template <int D>
struct InitialStressSpec {
  Index body = 0;
  shapes::Shape<D> region;
  std::vector<double> stress;  // xx, yy, zz, or empty with geostatic or a profile
  bool geostatic = false;
  double surface = 0, k0 = 0;
  ProfileSpec profile;         // xx, yy, zz per coordinate
};

/// Initial velocity of the sample particles of a body inside a region: constant, or a
/// piecewise-linear profile along one axis (a mode shape) ([[initial_velocity]], applied in order).
template <int D>
struct InitialVelocitySpec {
  Index body = 0;
  bool has_region = false;
  shapes::Shape<D> region;
  std::vector<double> velocity;  // D numbers, or empty with a profile
  ProfileSpec profile;           // D values per coordinate
};

/// Velocity components held at zero for the deformable particles of a body inside a region
/// (supports, rollers): [[constraints]].
template <int D>
struct ConstraintSpec {
  Index body = 0;
  shapes::Shape<D> region;
  Index mask = 0;  // bit k: component k fixed
};

/// Deformable particles of a body inside a region take another material (strata within one
/// body, bonded by the TL list): [[material_regions]], applied in order (later wins).
template <int D>
struct MaterialRegionSpec {
  Index body = 0;
  shapes::Shape<D> region;
  Index material = 0;
};

/// A surface load: pressure p(t) (compression positive) on the surface of a sample body where
/// the particles whose initial position lies in `region` meet it ([[loads]]).
template <int D>
struct SurfaceLoadSpec {
  std::string name;
  Index body = 0;
  shapes::Shape<D> region;
  std::vector<double> times, pressures;
  bool linear = true;
};

/// A Dirichlet pressure zone of the pore water: wet particles in the box hold p = table(t).
template <int D>
struct PressureZoneSpec {
  Vec<D> lo, hi;
  std::vector<double> times, pressures;
  bool linear = false;
};

/// Wet particles in a region get water-velocity components held (impermeable walls, v_w . n = 0).
template <int D>
struct WallSpec {
  shapes::Shape<D> region;
  Index mask = 0;
};

/// Wet particles whose initial position lies in a region are sealed: where they are at the
/// surface it is an impermeable face that moves with the skeleton, not a drained (p = 0) one.
template <int D>
struct SealedFaceSpec {
  shapes::Shape<D> region;
};

/// Particles removed after the geostatic stage (excavation).
template <int D>
struct ExcavationSpec {
  shapes::Shape<D> region;
};

/// A point probe: the particle nearest to the point at the start (followed by index).
template <int D>
struct PointProbeSpec {
  std::string name;
  Vec<D> point;
  std::vector<std::string> fields;  // solid cases: particle fields read at the probe's particle
};

/// A region probe: means over the deformable particles whose initial position lies in a region.
template <int D>
struct RegionProbeSpec {
  std::string name;
  shapes::Shape<D> region;
};

/// [water]: the pore water (u-w-p, docs/fluid.md) and the coupled run. Absent: no water.
struct WaterSpec {
  bool enabled = false;
  double rho_w = 1000;
  double g_ref = 9.81;
  double porosity = 0;                  // default n0
  double permeability = 0;              // default k [m/s]
  std::vector<double> material_porosity;     // per SolidSpec::materials (filled with the default)
  std::vector<double> material_permeability;
  std::vector<double> body_porosity;         // per body (-1: the material's)
  std::vector<bool> body_dry;                // per body: no pore water (supports)
  bool free_surface = true;
  double surface_shift = 0.1;
  std::string dirichlet_gradient = "pair_hydrostatic";  // pressure force at Dirichlet particles (fluid::DirichletGradient)
  std::string projection = "auto";          // "approximate", "exact" or "auto" (choose_projection)
  double projection_stabilisation = 0.2;     // exact: beta of beta L (p - p_old)
  double projection_inner_rtol = 0.1;        // exact: the preconditioner's AMG-PCG tolerance
  bool cavitation = false;                   // water.cavitation_pressure given
  double cavitation_pressure = -1e5;         // gauge [Pa]: no unknown row ends a step below it
  std::int64_t geostatic_iterations = 0;     // I_init
  double geostatic_damping = 0.02;
  double geostatic_permeability = -1;        // k of every material during the stage (-1: their own)
  double excavation_relaxation_permeability = -1;  // k of every material while a cut relaxes (-1: their own)
  std::int64_t excavation_relaxation_iterations = 0;  // damped steps after the excavation (own k or the one above, no zones)
  std::string ppe_solver;                    // empty: the build's default
  std::string ppe_options;
  double ppe_rtol = 0;  // read_water: [water.ppe] rtol, else fluid::PpeOptions{}.rtol (1e-5 in a float build)
  std::int64_t ppe_max_iterations = 2000;
  std::int64_t ppe_setup_interval = 1;
  bool ppe_warm_start = true;
};

/// The parts of a case whose geometry has the case's dimension (CaseSpec::in<D>()); only the
/// case's own dimension is filled, the other stays empty.
template <int D>
struct SceneLists {
  std::vector<BodySpec<D>> bodies;                         // [[bodies]], in order (body id k is bodies[k])
  std::vector<ConstraintSpec<D>> constraints;              // [[constraints]]
  std::vector<InitialStressSpec<D>> initial_stress;        // [[initial_stress]]
  std::vector<InitialVelocitySpec<D>> initial_velocity;    // [[initial_velocity]]
  std::vector<SurfaceLoadSpec<D>> loads;                   // [[loads]]
  std::vector<MaterialRegionSpec<D>> material_regions;     // [[material_regions]]
  std::vector<PressureZoneSpec<D>> zones;                  // [[water.zones]]
  std::vector<WallSpec<D>> walls;                          // [[water.walls]]
  std::vector<SealedFaceSpec<D>> sealed;                   // [[water.impermeable_faces]]
  std::vector<ExcavationSpec<D>> excavation;               // [[excavation]]
  std::vector<PointProbeSpec<D>> probes;                   // [[probes]]
  std::vector<RegionProbeSpec<D>> region_probes;           // [[region_probes]]
};

struct CaseSpec {
  std::string name;
  int dimension = 3;
  bool allow_distant_bodies = false;  // case.allow_distant_bodies: no refusal of a far body
  DemoParams demo;
  TimeSpec time;
  OutputSpec output;
  std::vector<BodyExtra> body_extra;  // per body, in order
  SolidSpec solid;
  WaterSpec water;
  SceneLists<2> lists2;  // dimension == 2
  SceneLists<3> lists3;  // dimension == 3

  /// The lists of dimension D (spec.in<D>().bodies): code templated on D reads its own without a
  /// branch on the dimension. The lists of the dimension the case does not have stay empty.
  template <int D>
  SceneLists<D>& in() {
    static_assert(D == 2 || D == 3);
    if constexpr (D == 2) return lists2; else return lists3;
  }
  template <int D>
  const SceneLists<D>& in() const {
    static_assert(D == 2 || D == 3);
    if constexpr (D == 2) return lists2; else return lists3;
  }
};

/// Reads the whole case; every unknown key, wrong type, missing key or out-of-range value is a
/// config::ConfigError naming file:line:column.
CaseSpec read_case(const config::Document& doc);

}  // namespace geosph::scene
