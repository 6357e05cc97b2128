#pragma once
// The mixed TL/UL elastoplastic solid on one backend: the state (particle fields), the T lists
// (built once), the U list (Verlet, current positions), and the step (stress pass, force pass,
// symplectic Euler). The U set and the collision stress exist only when the scene needs them:
// several bodies, or damage (eps_limit > 0).
//
// Particle kinds (field `kinematic`, tl/detail/passes.hpp ParticleKind): deformable, rigid tool
// (prescribed velocity), membrane ghost (prescribed collision stress, follows the sample).
// Deformable particles may have velocity components held at zero (field `fixed`, bit k for
// component k): supports and rollers of a body that still carry its stress.
#include <stdexcept>

#include "geosph/core/particles/halo.hpp"
#include <memory>
#include <string>
#include <vector>

#include "geosph/core/particles/particle_set.hpp"
#include "geosph/core/particles/shared_fields.hpp"
#include "geosph/solid/contact/friction.hpp"
#include "geosph/solid/tl/materials.hpp"
#include "geosph/solid/tl/pair_weight_storage.hpp"

namespace geosph::solid {

struct SolidParams {
  Real spacing = 0;
  Real radius_factor = Real(1.99);
  Real hourglass = Real(0.1);       // Ganzenmüller's alpha; 0 switches hourglass control off
  Vec3 gravity = Vec3::Zero();      // m/s^2 (first D components used)
  Real eps_limit = 0;               // single-material overload only: the material's damage limit
  Real skin_factor = Real(0.25);    // Verlet skin of the contact (U) list, in units of d
  // Contact of detached material (docs/solid.md "Contact yield", "Detachment keeps the
  // compression"), both off by default (the seed's elastic, tension-free contact from zero):
  // the collision strain goes through the material's return mapping, and a particle that
  // detaches starts its contact at its own stress less the tension instead of at zero.
  bool contact_yield = false;
  bool detachment_keeps_stress = false;
  // A particle the damage has left with D or fewer joined T neighbours (a fragment) detaches
  // (docs/solid.md "Fragments"); off by default.
  bool detach_fragments = false;
  // When the damage of a step is decided: false (the default), at the end of the step, after the
  // forces, so that both passes of a step use one joined set (review item 6); true, between the
  // stress and the force pass (the order up to 2026-12-23: the forces used the new mask with
  // P L built on the old T set). Case key solid.damage_update.
  bool damage_before_forces = false;
  // Coulomb friction coefficient mu of contact, in [0, 1) (contact/friction.hpp); < 0: none, the
  // seed's contact, whose shear nothing limits (perfectly rough platens).
  Real contact_friction = -1;
  // Pairs of bodies with their own coefficient (mu < 0: rough), the rest take contact_friction.
  std::vector<ContactFrictionPair> contact_friction_pairs{};
  // Monaghan's artificial viscosity on the joined T pairs (tl/detail/passes.hpp viscous_pair_force):
  // linear (alpha) and quadratic (beta) coefficients; both 0 (the default): none.
  Real viscosity_alpha = 0, viscosity_beta = 0;
  // Each T pair's force computed once and written to both particles (tl_solid_impl.hpp, the
  // pairs-once pass): on the host with one rank within a thread's block of particles, on the GPU
  // by atomic adds over each row's pairs with a higher index; false, or on host ranks: every
  // particle gathers its row's pairs itself. They differ by the order of the sums only (the atomic adds'
  // order changes from run to run; the gather's and the blocks' do not).
  bool pairs_once = true;
  // Tests: the GPU's pairs-once pass (atomic adds) on a host space, so that CI runs its code.
  bool pairs_once_atomic_on_host = false;
  // Tests: the U (contact) list with every pair in reach, as before the twenty-seventh session,
  // instead of the contact candidates alone (tl/detail/passes.hpp ContactCandidate).
  bool contact_list_all_pairs = false;
  // Each T pair's reference weights (the kernel gradient's factor and the hourglass weight,
  // tl/detail/passes.hpp pair_weights) kept per T-list entry, 2 reals an entry (416 bytes a
  // particle in a 3D lattice at 1.99 d), or evaluated by each pass (pair_weight_storage.hpp says
  // which automatic takes). Case key solid.pair_weights.
  PairWeightStorage pair_weights = PairWeightStorage::automatic;
};

/// Fields the solid adds to a particle set (besides x, X, v, m, V0, body).
namespace field {
using geosph::field::deformation_gradient;  // (core/particles/shared_fields.hpp: read by the fluid)
inline constexpr const char* elastic_left_cauchy_green = "Be";
inline constexpr const char* elastic_left_cauchy_green_zz = "Be_zz";  // 2D plane strain
inline constexpr const char* kirchhoff_stress = "tau";
inline constexpr const char* kirchhoff_stress_zz = "tau_zz";          // 2D plane strain
inline constexpr const char* nominal_stress = "P";
inline constexpr const char* correction = "L";
inline constexpr const char* plastic_strain = "eps_p";
inline constexpr const char* corrected = "corrected";
/// On ranks only (set_halo adds it): the length of the particle's T row (its reference
/// neighbours) found where the row was known complete, carried with the particle when it
/// migrates, so that a rebuilt rank's rows can be checked for a neighbour missing. -1: not known.
inline constexpr const char* tl_row_count = "tl_count";
inline constexpr const char* acceleration = "a";
inline constexpr const char* damage = "damage";
inline constexpr const char* contact_left_cauchy_green = "Bc";
inline constexpr const char* contact_left_cauchy_green_zz = "Bc_zz";  // 2D plane strain
inline constexpr const char* collision_stress = "tau_c";
inline constexpr const char* contact_correction = "Lc";
using geosph::field::kinematic;  // ParticleKind: 0 deformable, 1 tool, 2 membrane
using geosph::field::material;   // index into the solid's material table
using geosph::field::fixed;      // bit k: velocity component k held at zero
/// Optional: bit k set when the particle belongs to region probe k (region_mean). Present only in
/// scenes with region probes.
inline constexpr const char* probe_regions = "probe_regions";
/// Optional: the surface load (index < SurfacePressures::capacity) a deformable particle belongs
/// to, or -1 (docs/solid.md "Surface loads"). Present only in scenes with loads.
inline constexpr const char* surface_load = "surface_load";
/// Optional force per particle [N] added to the internal force (seepage force, pore-pressure
/// gradient, an external model's load): present only when a caller adds it.
using geosph::field::external_force;
}  // namespace field

/// Seconds spent per phase since construction (each phase ends with a fence of the space).
struct SolidPhaseTimes {
  double neighbours = 0;  // U-list (Verlet) updates
  double stress = 0;      // corrections, F, return mapping, collision stress, damage
  double forces = 0;      // TL + UL pair forces
  double integrate = 0;   // symplectic Euler
};

template <int D>
class SolidStepper {
 public:
  virtual ~SolidStepper() = default;
  /// One step of dt: stress at x^n, forces, v^{n+1} = v^n + dt a, x^{n+1} = x^n + dt v^{n+1}.
  /// The same as compute_acceleration(dt); kick(dt); drift(dt).
  virtual void step(Real dt) = 0;
  /// The first half of a step, for couplings that change the velocity between the parts:
  /// stress pass at x^n, then a = (f_int + f_contact + f_ext) / m + g in field `a`.
  virtual void compute_acceleration(Real dt) = 0;
  /// v += dt a for deformable particles (fixed components stay zero); ghosts follow the sample.
  virtual void kick(Real dt) = 0;
  /// x += dt v for every particle.
  virtual void drift(Real dt) = 0;
  /// The stress pass alone at the current positions (prescribed-motion tests, output).
  virtual void update_stress() = 0;
  /// The particle fields, in the stepper's memory space.
  virtual ParticleSet<D>& particles() = 0;
  virtual ParticleSet<D> host_copy() const = 0;
  /// Largest stable dt: cfl * d / c_p with c_p = sqrt((K + 4G/3) / rho0) (method.md §7).
  virtual Real stable_dt(Real cfl) const = 0;
  /// Particles whose correction matrix fell back to the identity in the last stress pass
  /// (detached particles and tool particles, which have no TL operators, are not counted; with
  /// detach_fragments a fragment is counted in the pass that finds it, then detaches).
  virtual Index uncorrected_count() const = 0;
  virtual std::int64_t tl_entries() const = 0;
  /// Whether the U set (contact) was built for this scene.
  virtual bool has_contact() const = 0;
  virtual std::int64_t ul_builds() const = 0;
  /// How often the U list was refiltered for new detachments (VerletList::refilter) between builds.
  virtual std::int64_t ul_refilters() const = 0;
  /// Sum of the forces (internal + contact, without gravity) on the particles of one body: the
  /// load a rigid tool feels. Device reductions, no copy of the particle set.
  virtual Vec<D> body_force(Index body) = 0;
  /// Total kinetic energy (watchdog, stability checks).
  virtual double kinetic_energy() = 0;
  /// Means over the deformable particles with bit k of field `probe_regions`, weighted by V0:
  /// displacement x - X (D), Cauchy stress diagonal tau_aa / J (D), plastic strain eps_p,
  /// velocity (D: a sliding mass's speed); and the particle count last. Device reductions.
  virtual std::vector<double> region_mean(Index k) = 0;
  /// V0-weighted mean of a scalar particle field (any Real field of the set, e.g. the pore
  /// pressure of a coupled scene: dry particles of the region count with their p = 0) over region
  /// probe k's deformable particles; 0 for an empty region or a set without region probes. Device
  /// reductions. Throws std::logic_error for a field the set lacks (where it has region probes).
  virtual double region_field_mean(Index k, const std::string& real_field) = 0;
  /// Largest value of a scalar particle field over every particle (device reduction).
  virtual double field_max(const std::string& real_field) = 0;
  /// Largest displacement |x - X| over every particle (device reduction).
  virtual double displacement_max() = 0;
  /// Largest speed |v| over every particle (device reduction; the run's runaway watchdog).
  virtual double speed_max() = 0;
  /// Elastic energy stored in the deformable particles, sum V0 psi(B_e) (Hencky; probes).
  virtual double strain_energy() = 0;
  /// Momentum sum m v of the deformable particles (tools' and ghosts' velocities are given).
  virtual Vec<D> momentum() = 0;
  /// Mass of one body (a force-driven tool's inertia).
  virtual double body_mass(Index body) = 0;
  /// Mass-weighted mean displacement x - X of one body (a tool's travel, a plate's settlement).
  virtual Vec<D> body_displacement(Index body) = 0;
  /// Momentum sum m v of one body (probes; a force-driven tool's velocity on a resume).
  virtual Vec<D> body_momentum(Index body) = 0;
  /// Sets the velocity of every tool particle of one body (a tool's velocity program; the
  /// motion of a force-driven plate). Particles of other kinds keep theirs.
  virtual void set_body_velocity(Index body, const Vec<D>& v) = 0;
  /// Number of surface loads in the scene: 1 + the largest index of field `surface_load` (0
  /// without the field).
  virtual Index surface_loads() const = 0;
  /// Sets the pressure [Pa, compression positive] of surface load k from the next force pass on.
  virtual void set_surface_pressure(Index k, Real p) = 0;
  /// The total force [N] surface load k applied in the last force pass (device reduction).
  virtual Vec<D> surface_load_force(Index k) = 0;
  virtual const SolidPhaseTimes& times() const = 0;
  /// What this stepper holds, by the physics it serves (docs/speed-accuracy.md "Bytes per
  /// particle"): the particle fields it knows ("particles" for x, X, v, m, V0, body, kinematic,
  /// material, fixed; "solid"; "contact" for Bc, tau_c, Lc; "loads"; "probes"; "ranks"), its own
  /// arrays and the T list ("solid"), the U list ("contact"). Fields another module added to the
  /// set (the pore water's) are that module's to report.
  virtual std::vector<exec::MemoryPart> memory_use() const { return {}; }
  /// Runs this stepper as one rank's part of a decomposed scene (docs/parallel.md): its set is
  /// the owned particles followed by the ghosts (halo->local() in all); after each pass the
  /// ghosts get their owners' values of what later passes read from neighbours, and the
  /// reductions (kinetic and strain energy, momentum, body force, mass, displacement and
  /// momentum, surface-load force, maxima, stable_dt, uncorrected_count) are over the owned
  /// particles of every rank. The stress pass is run again. The T rows (reference neighbours)
  /// must be complete for the owned particles: checked against field tl_count where a particle
  /// carries it (set on an earlier rank), else by kernel radius + 2 max |x - X| <= reach (ghosts
  /// chosen by positions near X); std::invalid_argument on every rank when not. With contact,
  /// each stress pass checks that the halo still holds every U neighbour (kernel radius +
  /// 2 halo_motion() <= reach) and throws std::runtime_error on every rank when not: rebalance
  /// (scene::RankedSolidScene) or plan the halo wider.
  /// Refused with std::logic_error: GPU spaces, the region means (probes). The halo must outlive
  /// the stepper's use of it; nullptr: one rank.
  virtual void set_halo(HaloExchange* halo) {
    (void)halo;
    throw std::logic_error("solid: this stepper does not run on ranks");
  }
  /// On ranks: the largest distance a particle has moved since set_halo, over the ranks (the U
  /// set's ghosts were chosen by the positions then); 0 on one rank.
  virtual double halo_motion() { return 0; }
};

/// `host` holds x, X, v, m, V0, body (and optionally material, kinematic, fixed); the solid
/// adds its fields (F = I, Be = I, zero stress) unless they are present (restart, or an
/// initial stress set by the caller). Particles with kinematic = 1 belong to rigid tools: they
/// keep their velocity (the prescribed one), carry no internal stress, and meet the other bodies
/// only through the U set, so a tool's load is the contact force on its particles. Instantiated for the host spaces and Cuda, and for the
/// models ElasticOnly, Rankine, MohrCoulomb and DruckerPrager.
template <int D, class Space, class Model>
std::unique_ptr<SolidStepper<D>> make_tl_solid(const ParticleSet<D>& host,
                                               const std::vector<Material<Model>>& materials,
                                               const SolidParams& params);

/// One material for every particle, damage limit params.eps_limit.
template <int D, class Space, class Model>
std::unique_ptr<SolidStepper<D>> make_tl_solid(const ParticleSet<D>& host, const Model& model,
                                               const SolidParams& params) {
  return make_tl_solid<D, Space, Model>(host, std::vector<Material<Model>>{{model, params.eps_limit}}, params);
}

}  // namespace geosph::solid
