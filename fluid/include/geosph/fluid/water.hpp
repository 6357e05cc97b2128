#pragma once
// The u–w–p pore-water module on one backend (method.md §6). It lives on the solid's particle
// set: the soil particles carry n, v_w and p; the skeleton velocity v, positions x, F, material,
// fixed and kinematic are the solid's fields, read and written by name (fluid does not include
// solid). Built only when a scene has water.
//
// One step, in the order coupling/ calls it (coupling/coupled_stepper.hpp):
//   begin_step(t)  porosity n = 1 - (1-n0)/J, current volume V = V0 J, U list, free surface and
//                  Dirichlet zones -> PPE boundary kind and value
//   predict(dt)    v_w* = v_w + dt (g - ((v_w - v) . grad) v_w)       (before the solid's kick)
//   project(dt)    with v = v* (after the kick): q*, K, PPE div(K grad p) = div q*, corrector
//                  for v and v_w, held components (solid `fixed`, water `vw_fixed`)
//
// Mass of a wet soil particle: the grains only, m = (1 - n0) rho_s V0, so the solid's
// a = f_int / m + g is g + div sigma' / ((1-n) rho_s), the skeleton predictor of method.md §6.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "geosph/core/particles/halo.hpp"
#include "geosph/core/particles/particle_set.hpp"
#include "geosph/core/particles/shared_fields.hpp"
#include "geosph/fluid/uwp.hpp"

namespace geosph::fluid {

namespace field {
inline constexpr const char* wet = "wet";                  // Index: 1 carries pore water
inline constexpr const char* porosity = "n";
inline constexpr const char* porosity0 = "n0";
inline constexpr const char* water_velocity = "vw";
inline constexpr const char* pressure = "p";
inline constexpr const char* water_fixed = "vw_fixed";     // Index, bit k: v_w component k held at 0
inline constexpr const char* sealed = "sealed";            // Index, 1: at the surface, an impermeable face (not drained)
inline constexpr const char* ppe_kind = "ppe_kind";        // Index: 0 unknown, 1 Dirichlet, 2 not in the PPE
inline constexpr const char* ppe_value = "ppe_value";      // Dirichlet value
inline constexpr const char* water_velocity_star = "vw_star";
inline constexpr const char* volume = "V";                 // current volume V0 J
inline constexpr const char* velocity_old = "v_old";       // v^n (explicit-drag comparison)
inline constexpr const char* water_velocity_old = "vw_old";
inline constexpr const char* ppe_diffusivity = "ppe_K";
inline constexpr const char* ppe_flux = "q_star";
inline constexpr const char* ppe_source = "ppe_f";
inline constexpr const char* pressure_gradient = "grad_p";
inline constexpr const char* ppe_face = "ppe_face";        // Index: 1 on an impermeable face that moves with the skeleton
inline constexpr const char* ppe_exchange = "ppe_E";       // its exchange coefficient with the outside (uwp.hpp)
// Fields of the solid it reads, declared once in core (core/particles/shared_fields.hpp).
using geosph::field::deformation_gradient;
using geosph::field::external_force;
using geosph::field::fixed;
using geosph::field::kinematic;
using geosph::field::material;
}  // namespace field

struct WaterMaterial {
  Real rho_s = 2650;  // grain density [kg/m^3]
  Real k = 1e-5;      // hydraulic conductivity [m/s]; 0: impermeable
};

/// The PPE solve through linalg's PoissonSolver (docs/linalg.md, docs/fluid.md "PPE").
struct PpeOptions {
  /// linalg backend: "petsc", "hypre", "eigen-cg"; empty: default_ppe_solver(on_device).
  std::string solver;
  /// ||b - A p|| <= max(rtol ||b||, atol); a float build solves with eigen-cg in float only
  /// (cmake/GeosphDependencies.cmake), where 1e-10 is out of reach: 1e-5 there.
  double rtol = sizeof(Real) == sizeof(float) ? 1e-5 : 1e-10;
  double atol = 0;
  int max_iterations = 2000;
  int setup_interval = 1;       // rebuild the AMG hierarchy every k matrices (reuse in between)
  bool warm_start = true;       // start from the last p (else from 0)
  /// Backend options string. petsc: an options-database string without the prefix (e.g.
  /// "-ksp_type cg -pc_hypre_boomeramg_strong_threshold 0.5"). hypre: "-amg_coarsen_type 8
  /// -amg_interp_type 6 -amg_relax_type 18 -amg_pmax 4 -amg_keep_transpose 1
  /// -amg_strong_threshold 0.25 -amg_print_level 0", and the hierarchy's shape: -amg_max_levels,
  /// -amg_agg_num_levels, -amg_coarse_relax_type, -amg_max_coarse_size. eigen-cg: must be empty.
  std::string options;
  int verbosity = 0;
};

/// "petsc" on the host when built, else "hypre", else "eigen-cg"; on the device "hypre" when
/// hypre is CUDA-built, else std::invalid_argument (no silent host solve of a GPU run's PPE:
/// the message names scripts/build-hypre-cuda.sh and the explicit water.ppe.solver way out).
std::string default_ppe_solver(bool on_device);

/// The pressure gradient of the corrector at Dirichlet particles (free surface, zones), docs/fluid.md
/// "Pressure force at Dirichlet particles": `corrected` = the corrected gradient (exact for linear
/// p; pumps energy into a sloped free surface), `pair` = the uncorrected pair form (the PPE
/// divergence's adjoint: stable, but half the hydrostatic support on a flat surface row),
/// `pair_hydrostatic` (default) = the pair form plus the part of the hydrostatic gradient rho_w g
/// that the truncated neighbourhood misses (stable on the slope, exact for a hydrostatic p, V6 and
/// V7 within their marks).
enum class DirichletGradient { pair_hydrostatic, pair, corrected };

/// How the PPE makes the mixture flux divergence-free (docs/fluid.md, "Exact projection").
/// `approximate` (WaterParams' default; a case file's default `auto` picks per case, scene::choose_projection): the compact Morris Laplacian L as the matrix and the corrected gradient G in the corrector; L != D K G, and at b >> 1 the residual spreads pressure by a numerical
/// hyper-diffusion that does not depend on k. `exact`: the operator is G^T V K G itself (matrix-free,
/// G the corrected gradient at every wet particle, D = -V^-1 G^T V its adjoint in the source), so
/// D q^{n+1} = 0 to the solver tolerance, stabilised by beta L applied to the step's pressure
/// change (a checkerboard mode that G does not see); flexible CG preconditioned by AMG on L.
enum class Projection { approximate, exact };

/// The rule behind `water.projection = "auto"` (docs/fluid.md, "Which projection a case runs"):
/// the exact projection where some wet material's b = dt n0 g / k is above this, the approximate
/// one below. Measured on the V7 column (bench/consolidation, d = 0.025 m,
/// T ~ 0.2): the approximate projection's integral of p over the series' is 1.018 / 1.033 / 1.064 /
/// 1.176 at b = 0.52 / 1.04 / 2.6 / 10.4, the exact one's 1.017 / 1.041 / 1.035 / 1.033; they agree
/// to within 1% up to b = 1 and the exact one costs 3.5-4 times the wall time there.
inline constexpr double exact_projection_above_b = 1.0;

/// `auto`'s choice for the largest b of a scene's wet materials. `needs_approximate`: the scene uses
/// what only the approximate projection supports (cavitation, impermeable faces, explicit drag, no
/// PPE warm start).
inline Projection auto_projection(double b_max, bool needs_approximate) {
  return b_max > exact_projection_above_b && !needs_approximate ? Projection::exact : Projection::approximate;
}

template <int D>
struct WaterParams {
  Real spacing = 0;
  Real radius_factor = Real(1.99);
  Real skin_factor = Real(0.25);
  Real rho_w = 1000;
  Real g_ref = Real(9.81);           // gravity in the definition of k (whatever the body force)
  Vec3 gravity = Vec3::Zero();       // body force on the water (the solid's gravity)
  std::vector<WaterMaterial> materials;  // by the solid's material index
  Real surface_shift = Real(0.1);        // free surface: kernel-centre shift above this x d (uwp.hpp)
  bool detect_surface = true;
  // Impermeable faces: a wet particle whose field `sealed` is 1 and which is at the surface (the
  // kernel-centre shift test, computed whatever detect_surface says) is an unknown of the PPE on
  // a face that moves with the skeleton and passes no water relative to it (w . n = 0), instead
  // of a drained (p = 0) surface row or, with detect_surface off, a rigid wall bonded to the
  // mixture (docs/fluid.md, "Impermeable faces"; uwp.hpp). The flag is the particle's, so the face
  // moves with the material. Approximate projection only.
  /// PPE solves per step where there are impermeable faces (fixed-point passes on the face rows'
  /// non-symmetric term, the first from the last step's p). One is enough where p changes little in
  /// a step: a second changed U(T) of the loaded column by < 1e-3 (docs/fluid.md).
  int face_passes = 1;
  std::vector<PressureZone<D>> zones;
  Real eta_factor = Real(0.1);       // Morris eta = 0.1 h
  bool explicit_drag = false;        // stability comparison only (unstable once a + b > 2)
  DirichletGradient dirichlet_gradient = DirichletGradient::pair_hydrostatic;  // approximate only
  Projection projection = Projection::approximate;
  /// exact: weight beta of the compact term beta L (p - p_old): it holds the modes G does not see
  /// and adds a mixture-volume error beta L (p(t) - p(0)) that does not grow with the step count.
  Real projection_stabilisation = Real(0.2);
  /// exact: relative tolerance of the inner AMG-PCG solve on L that preconditions the outer FCG.
  double projection_inner_rtol = 1e-1;
  /// Cavitation limit: when set, no unknown row ends a step below `cavitation_pressure` (gauge, Pa;
  /// about -1e5 for water at atmospheric pressure): rows below it are made Dirichlet at it and the
  /// PPE is solved again, at most `cavitation_passes` times (docs/fluid.md, "Cavitation").
  bool cavitation = false;
  Real cavitation_pressure = Real(-1e5);
  int cavitation_passes = 4;
  PpeOptions ppe;
};

struct PpeReport {
  std::string backend;
  int iterations = 0;
  double relative_residual = 0;
  bool converged = false;
  Index unknowns = 0;        // wet particles that are unknowns (not Dirichlet)
  Index dirichlet = 0;       // wet Dirichlet rows (free surface, zones, cavitated)
  Index cavitated = 0;       // rows held at the cavitation pressure this step
  Index floating = 0;        // rows of wet lumps without a Dirichlet row, held at p = 0 this step
  int outer_iterations = 0;  // exact projection: FCG iterations (iterations = inner PCG ones)
  bool setup_done = false;   // the AMG hierarchy was rebuilt for this solve
  double assembly_seconds = 0;  // filtered wet list + Laplacian assembly + rhs
  double setup_seconds = 0;     // preconditioner setup (0 when reused)
  double solve_seconds = 0;     // set_matrix + iterations
};

/// Add the water fields to a (host) particle set: wet (1 for every deformable particle unless
/// present), n0 = n = porosity, v_w = 0, p = 0, vw_fixed = 0. Call before the solid is made so
/// that the fields travel with it, or on the stepper's set afterwards (make_water adds what is
/// missing).
template <int D>
void add_water_fields(ParticleSet<D>& ps, Real porosity);

template <int D>
class PoreWater {
 public:
  virtual ~PoreWater() = default;
  virtual void begin_step(double t) = 0;
  virtual void predict(Real dt) = 0;
  virtual PpeReport project(Real dt) = 0;
  /// Particles flagged free surface in the last begin_step.
  virtual Index surface_count() const = 0;
  /// Sets v_w = v (water at rest relative to the skeleton), e.g. after a geostatic stage.
  virtual void zero_relative_velocity() = 0;
  virtual const WaterParams<D>& params() const = 0;
  /// Makes the module one rank's part of the scene (docs/parallel.md, "The water on ranks"): the
  /// set is the owned particles followed by the ghosts (the solid's set, on which the solid's
  /// set_halo runs too). After each pass the ghosts get their owners' values of what later passes
  /// read from neighbours; counts and residuals are over the owned particles and the ranks; the
  /// PPE's owned rows in the global numbering are solved by a distributed PoissonSolver (petsc,
  /// hypre). Refused with std::invalid_argument, on every rank alike: eigen-cg on more than one
  /// rank, projection = "exact", cavitation, impermeable faces (sealed particles), a halo of the
  /// wrong size or narrower than the kernel's radius; std::logic_error: a GPU space. While
  /// stepping, a particle that has moved so far since set_halo that the halo may miss a
  /// neighbour (kernel radius + 2 max |x - x_halo| > reach) stops the run (std::runtime_error).
  /// nullptr: one rank. The halo must outlive the module's use of it.
  virtual void set_halo(HaloExchange* halo) {
    (void)halo;
    throw std::logic_error("water: this pore-water module does not run on ranks");
  }
  /// What the module holds (docs/speed-accuracy.md "Bytes per particle"): its particle fields and
  /// arrays ("pore water"), the PPE's list, matrix and vectors ("PPE"); what PETSc or hypre hold
  /// (the solver's copy of the matrix, the AMG hierarchy) is not counted.
  virtual std::vector<exec::MemoryPart> memory_use() const { return {}; }
};

/// The module on `ps` (the solid stepper's particles, in Space's memory; it must outlive the
/// module). Missing water fields are added. Instantiated for Serial, OpenMP and Cuda, 2D and 3D.
template <int D, class Space>
std::unique_ptr<PoreWater<D>> make_pore_water(ParticleSet<D>& ps, const WaterParams<D>& params);

/// Force of a given pore-pressure field on the skeleton, f_ext = -V grad p (V = V0 J), for
/// external seepage models (coupling/seepage.hpp). `apply(true)` uses the field grad_p the model
/// wrote; `apply(false)` takes the corrected gradient of p over the wet neighbours.
template <int D>
class PressureForce {
 public:
  virtual ~PressureForce() = default;
  virtual void apply(bool gradient_given) = 0;
};
template <int D, class Space>
std::unique_ptr<PressureForce<D>> make_pressure_force(ParticleSet<D>& ps, Real spacing, Real radius_factor);

}  // namespace geosph::fluid
