#pragma once
// Drivers of the TL solid, written once for every space; the physics is in tl/detail/passes.hpp.
#include <chrono>
#include <initializer_list>
#include <string>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "geosph/core/exec/algorithms.hpp"
#include "geosph/core/math/tensor.hpp"
#include "geosph/core/exec/atomic.hpp"
#include "geosph/core/exec/for_each.hpp"
#include "geosph/core/neighbours/neighbour_list.hpp"
// (the U list's builder for the solid's own pair predicate, ContactCandidate)
#include "geosph/core/neighbours/detail/neighbour_list_impl.hpp"
#include "geosph/solid/constitutive/constitutive.hpp"
#include "geosph/solid/tl/detail/passes.hpp"
#include "geosph/solid/tl/tl_solid.hpp"

// Register hints per pass for the CUDA build (exec::MinBlocksPerSM; 0: none). Set at configure
// time (-DGEOSPH_SOLID_REGISTER_HINTS="FORCE=3;UPDATE=2", solid/CMakeLists.txt) to compare
// variants on the GPU machine (scripts/device-prebuild and device-profile VARIANTS); the defaults
// are what docs/performance.md measured best on the H200: the gather at 3 blocks (80 registers,
// 294 us against 347 us at its own 94); the force pass at 2 (3 blocks: 80 registers and spills,
// 1.50 ms against 1.17 ms; 2 blocks keep it at 128 registers without spills, where the pair body
// took 130 unbounded at 05a51fb: one block per SM).
#ifndef GEOSPH_MIN_BLOCKS_GATHER
#define GEOSPH_MIN_BLOCKS_GATHER 3
#endif
#ifndef GEOSPH_MIN_BLOCKS_FORCE
#define GEOSPH_MIN_BLOCKS_FORCE 2
#endif
// The constitutive update: since its stores go through shared memory (exec::store_coalesced) it
// takes 136 registers unbounded, one 256-thread block per SM (12.5% occupancy; ncu at b4f232e
// measured 11.6% at 130). With 2 (128 registers) ptxas here: no spills for the elastic model,
// 112-296 bytes of spill loads for the plastic ones. Timed on the H200 (f28289d, interleaved,
// docs/performance.md "Twenty-ninth session"): 2 blocks take the elastic block's update from
// 0.325 to 0.234 ms (occupancy 11.9 -> 23.3%) and the Mohr-Coulomb contact block's stress pass
// from 1.10 to 0.99 ms a step, spills and all.
#ifndef GEOSPH_MIN_BLOCKS_UPDATE
#define GEOSPH_MIN_BLOCKS_UPDATE 2
#endif
// The contact update (Lc, the collision stress and its return): since its stores go through
// shared memory too (c79dd4f) it took 144 registers unbounded, one block per SM (Nsight Compute,
// thirty-second session, H100: 11.7% occupancy); at 2 blocks (128 registers) it takes 0.254 ms
// a step of the contact block in place against 0.442 (H200, the same call; docs/performance.md
// "Thirty-second session, fourth and fifth calls").
#ifndef GEOSPH_MIN_BLOCKS_CONTACT
#define GEOSPH_MIN_BLOCKS_CONTACT 2
#endif

namespace geosph::solid {

template <int D, class Space, class Model>
class TLSolid final : public SolidStepper<D> {
 public:
  TLSolid(const ParticleSet<D>& host, const std::vector<Material<Model>>& materials, const SolidParams& p)
      : ps_(host.copy_to(Space::memory)), mt_(MaterialTable<Model>::from(materials)), params_(p),
        w_(CubicSpline<D>::from_spacing(p.spacing, p.radius_factor)),
        ul_(w_.radius(), p.skin_factor * p.spacing) {
    if (!(p.spacing > 0)) throw std::invalid_argument("solid: particle spacing must be > 0");
    // Contact only where the scene can have it: several bodies, or damage that detaches. Without
    // it neither the U set nor the contact fields (Bc, tau_c, Lc) exist (issue 23: a scene pays
    // for what it models; 216 bytes a particle in 3D).
    auto body = exec::View<const Index>(ps_.template get<Index>(geosph::field::body));
    contact_ = mt_.any_damage() || (ps_.size() > 0 && exec::reduce_max(Space{}, body) > 0);
    add_fields();
    const Index nmat = ps_.size() > 0 ? exec::reduce_max(Space{}, exec::View<const Index>(ps_.template get<Index>(field::material))) : 0;
    if (nmat >= mt_.count)
      throw std::invalid_argument("solid: a particle has material index " + std::to_string(nmat) + " but only " +
                                  std::to_string(mt_.count) + " material(s) are defined");
    auto X = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::ref_position));
    nbr::CellList<D> cells;
    nbr::build_cell_list<D>(Space{}, X, w_.radius(), cells);
    nbr::build_neighbour_list<D>(Space{}, X, w_.radius(), nbr::SameBody{body}, cells, tl_);
    if (atomic_pairs_once()) partition_rows_by_index();  // (before anything kept per entry)
    // The solid's own per-particle arrays (not particle fields: rebuilt here, so a checkpoint or
    // a new stepper never carries stale moments).
    allocate_kept_arrays();
    friction_ = ContactFriction::from(ElasticTable::from(mt_), mt_.count, p.contact_friction, p.contact_friction_pairs);
    if (ps_.has(field::surface_load) && ps_.size() > 0) {
      loads_ = 1 + exec::reduce_max(Space{}, exec::View<const Index>(ps_.template get<Index>(field::surface_load)));
      if (loads_ > SurfacePressures::capacity)
        throw std::invalid_argument("solid: at most " + std::to_string(SurfacePressures::capacity) + " surface loads");
      if (loads_ > 0) f_load_ = exec::Array<Vec<D>>(Space::memory, ps_.size(), "surface load force");
    }
    update_stress();
  }

  // Public only because nvcc's extended lambdas may not live in private member functions.
  void stress_pass(Real dt) {
    auto t0 = std::chrono::steady_clock::now();
    refresh_ghosts({geosph::field::position, geosph::field::velocity});
    if constexpr (component_major_neighbours) copy_positions_for_neighbours(false);
    if (contact_ && halo_) check_halo_covers_contact();
    if (contact_) {
      update_contact_list();
      t0 = lap(times_.neighbours, t0);
    }
    const TLState<D> s = state();
    const MaterialTable<Model> mt = mt_;
    const ContactFriction friction = friction_;
    // On ranks the passes run over the owned particles alone: what a ghost's neighbours read of
    // it comes from its owner (the refreshes below), so a ghost's own pass would be overwritten.
    // (Until the twenty-third session they ran over the ghosts too: with the program's halo of
    // kernel radius + 3 d a 64,000-particle rank of a 3D block on 16 ranks steps 1.7 times the
    // particles it owns; docs/parallel.md "Scaling".)
    const Index n_pass = owned_count();
    exec::for_each(Space{}, n_pass, [=] GEOSPH_HD(Index i) { tl_gather<D>(i, s); },
                   exec::MinBlocksPerSM<GEOSPH_MIN_BLOCKS_GATHER>{});
    exec::for_each(Space{}, n_pass, [=] GEOSPH_HD(Index i) { constitutive_update<D>(i, s, mt, n_pass); },
                   exec::MinBlocksPerSM<GEOSPH_MIN_BLOCKS_UPDATE>{});
    // What the force pass reads of a neighbour (internal_force: F, P L, corrected) and the state
    // a ghost carries on (its owner's, not what its incomplete neighbourhood gave it).
    // (one exchange for all of them, the kept P L with them)
    refresh_ghosts({field::deformation_gradient, field::nominal_stress, field::correction, field::corrected,
                    field::kirchhoff_stress, field::kirchhoff_stress_zz, field::elastic_left_cauchy_green,
                    field::elastic_left_cauchy_green_zz, field::plastic_strain},
                   halo_ ? kept_for_neighbours() : std::vector<HaloExchange::Field>{});
    if (s.contact)
      exec::for_each(Space{}, n_pass, [=] GEOSPH_HD(Index i) { contact_update<D>(i, s, mt, friction, dt, n_pass); },
                     exec::MinBlocksPerSM<GEOSPH_MIN_BLOCKS_CONTACT>{});
    // The force pass reads a neighbour's contact correction and collision stress.
    if (s.contact)
      refresh_ghosts({field::contact_correction, field::collision_stress, field::contact_left_cauchy_green,
                      field::contact_left_cauchy_green_zz});
    if (params_.damage_before_forces) {
      damage_pass(s);
      if (contact_) update_contact_list();  // (the force pass's contact rows: this step's detachments)
    }
    lap(times_.stress, t0);
  }

  /// The U list of contact candidates (ContactCandidate): built when the particles have moved
  /// half its skin since its last build, and refiltered when particles are newly fully damaged (a
  /// detachment makes the particle's own-body pairs contact pairs): only the rows of the newly
  /// detached particles and of those within reach of them are walked again, from the last build's
  /// cells (VerletList::refilter; a rebuild of the whole list, cell list and all, took 0.8 ms a
  /// step of the contact block on an H200, docs/performance.md). One reduction a step more than
  /// the skin's check; the list of a scene with intact bodies holds only the pairs across their
  /// faces.
  void update_contact_list() {
    const auto x = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::position));
    if (params_.contact_list_all_pairs) {
      ul_.update(Space{}, x, nbr::AllPairs{});
      return;
    }
    const Index n = ps_.size();
    bool rebuild = false;
    if (listed_.size() != n) {  // (first call, or a new particle set on set_halo)
      listed_ = exec::Array<Index>(Space::memory, n, "U list: detached at its build");
      fresh_ = exec::Array<Index>(Space::memory, n, "U list: detached since");
      rebuild = true;
    }
    auto listed = listed_.view();
    auto fresh = fresh_.view();
    const auto damage = exec::View<const Real>(ps_.template get<Real>(field::damage));
    exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) { fresh[i] = damage[i] >= 1 && listed[i] == 0 ? 1 : 0; });
    // (whether any: the lowest Index for an empty set)
    const bool detached_since = exec::reduce_max(Space{}, exec::View<const Index>(fresh)) > 0;
    const Real h = w_.radius();
    const ContactCandidate<D> candidates{exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::ref_position)),
                                         exec::View<const Index>(ps_.template get<Index>(geosph::field::body)),
                                         exec::View<const Index>(ps_.template get<Index>(field::kinematic)), damage,
                                         4 * h * h};
    if (ul_.update(Space{}, x, candidates, rebuild)) {
      exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) { listed[i] = damage[i] >= 1 ? 1 : 0; });
    } else if (detached_since) {
      ul_.refilter(Space{}, candidates, exec::View<const Index>(fresh));
      exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) { listed[i] |= fresh[i]; });
    }
  }

  /// Damage from this step's plastic strain (update_damage). At the end of the step by default, so
  /// that the stress pass and the force pass of one step see one joined set: a detachment takes
  /// effect in the next step's T moments, correction and forces together (review item 6;
  /// docs/solid.md "When a detachment takes effect"). `damage_before_forces` keeps the older
  /// order, in which the force pass already used the new mask with P L built on the old set.
  void damage_pass(const TLState<D>& s) {
    if (s.damage_on) exec::for_each(Space{}, owned_count(), [=] GEOSPH_HD(Index i) { update_damage<D>(i, s); });
    if (s.damage_on) refresh_ghosts({field::damage});
  }

  void set_halo(HaloExchange* halo) override {
    // The halo this stepper already has (a coupled stepper rebuilt around it: the pore water
    // rebuilt after the geostatic stage or for the relaxation after a cut): nothing to agree or
    // refresh, and no stress pass, which one rank would not run there either (measured: it moved
    // the stress at a cut one step ahead of one rank's, 4.6e-6 of the strain energy).
    if (halo && halo == halo_) return;
    if (halo) {
      // Decided over the ranks (a rank alone refusing would leave the others waiting in the
      // stress pass's exchanges): a set of the wrong size or a contact flag that differs.
      const bool contact_anywhere = halo->max(contact_ ? 1.0 : 0.0) > 0;
      if (contact_anywhere != contact_) {
        // A rank whose particles are all of one body, without damage, has no U set of its own:
        // on ranks the U set is built wherever any rank has one.
        contact_ = true;
        add_contact_fields();
      }
      if (halo->max(halo->reach() < w_.radius() ? 1.0 : 0.0) > 0)
        throw CollectiveRefusal("solid: a halo reaching " + std::to_string(halo->reach()) + " m beyond the box, less than the kernel's " +
                                    std::to_string(w_.radius()) + " m");
      if (halo->max(halo->local() != ps_.size() ? 1.0 : 0.0) > 0)
        throw CollectiveRefusal("solid: a halo whose owned + ghosts differ from the particle set's size (here " +
                                    std::to_string(halo->owned()) + " + " + std::to_string(halo->local() - halo->owned()) +
                                    " for " + std::to_string(ps_.size()) + ")");
      // What the constructor decided from this rank's particles alone, agreed over the ranks:
      // surface loads (every rank sets and sums every load) and membranes (the velocity refresh
      // before follow_sample is an exchange).
      const Index loads = Index(halo->max(double(loads_)));
      if (loads != loads_) {
        loads_ = loads;
        if (f_load_.size() != ps_.size()) f_load_ = exec::Array<Vec<D>>(Space::memory, ps_.size(), "surface load force");
      }
      has_membranes_ = halo->max(has_membranes_ ? 1.0 : 0.0) > 0;
    }
    halo_ = halo;
    if (atomic_pairs_once()) size_force_sums();  // (on ranks the owned particles', fewer)
    if (halo) {
      check_tl_rows_complete();
      // The U set's ghosts are those within reach of the box now (check_halo_covers_contact).
      x_halo_ = exec::Array<Vec<D>>(Space::memory, ps_.size(), "x at set_halo");
      exec::copy_bytes(Space::memory, x_halo_.data(), Space::memory, ps_.raw(geosph::field::position).reals.data(),
                       sizeof(Vec<D>) * std::size_t(ps_.size()));
      // The constructor's stress pass ran without the halo: the ghosts' state is what their cut
      // neighbourhoods gave them (damage among it, which the next tl_gather reads). Their
      // owners' values first.
      refresh_ghosts({geosph::field::position, geosph::field::velocity, field::damage, field::deformation_gradient,
                      field::nominal_stress, field::correction, field::corrected, field::kirchhoff_stress, field::kirchhoff_stress_zz,
                      field::elastic_left_cauchy_green, field::elastic_left_cauchy_green_zz, field::plastic_strain,
                      field::contact_correction, field::collision_stress, field::contact_left_cauchy_green,
                      field::contact_left_cauchy_green_zz});
    }
    update_stress();
  }

  /// Every owned particle's T row complete (set_halo): where a particle carries its row length
  /// (field tl_count, from the rank that had it complete) the rebuilt row must have it; where
  /// not, the ghosts were chosen by positions that must lie within the halo's margin of X (kernel
  /// radius + 2 max |x - X| <= reach), and the row's length is recorded. Decided over the ranks.
  void check_tl_rows_complete() {
    const Index n = ps_.size();
    if (!ps_.has(field::tl_row_count)) {
      auto c = ps_.template add<Index>(field::tl_row_count);
      exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) { c[i] = -1; });
    }
    // On the host (a GPU rank's arrays copied down: once a rebuild, not a step's work).
    const Index owned = halo_->owned();
    std::vector<Index> count(static_cast<std::size_t>(owned)), off(static_cast<std::size_t>(owned) + 1);
    exec::copy_bytes(exec::MemorySpace::host, count.data(), Space::memory, ps_.template get<Index>(field::tl_row_count).data(),
                     sizeof(Index) * count.size());
    exec::copy_bytes(exec::MemorySpace::host, off.data(), Space::memory, tl_.offsets.data(), sizeof(Index) * off.size());
    double short_rows = 0, unknown = 0;
    Index first_short = -1;
    for (Index i = 0; i < owned; ++i) {
      if (count[i] < 0) {
        unknown += 1;
      } else if (off[i + 1] - off[i] != count[i]) {
        short_rows += 1;
        if (first_short < 0) first_short = i;
      }
    }
    short_rows = halo_->sum(short_rows);
    unknown = halo_->sum(unknown);
    if (short_rows > 0) {
      HaloExchange* h = halo_;
      halo_ = nullptr;
      throw CollectiveRefusal(
          "solid: " + std::to_string(long(short_rows)) + " owned particles miss reference neighbours on this decomposition" +
          (first_short >= 0 ? " (here particle " + std::to_string(first_short) + ")" : std::string()) +
          ": a halo reaching " + std::to_string(h->reach()) + " m is too narrow for how far their reference neighbours have moved");
    }
    if (unknown > 0) {
      const double moved = displacement_max();
      if (double(w_.radius()) + 2 * moved > double(halo_->reach())) {
        const double reach = halo_->reach();
        halo_ = nullptr;
        throw CollectiveRefusal("solid: the particles have moved up to " + std::to_string(moved) + " m from X; a halo reaching " +
                                    std::to_string(reach) + " m cannot hold every reference neighbour (kernel radius " +
                                    std::to_string(w_.radius()) + " m plus twice that)");
      }
      for (Index i = 0; i < owned; ++i)
        if (count[i] < 0) count[i] = off[i + 1] - off[i];
      exec::copy_bytes(Space::memory, ps_.template get<Index>(field::tl_row_count).data(), exec::MemorySpace::host, count.data(),
                       sizeof(Index) * count.size());
    }
    refresh_ghosts({field::tl_row_count});
  }

  double halo_motion() override {
    if (!halo_) return 0;
    const Index n = ps_.size();
    if (work_.size() != n) work_ = exec::Array<Real>(Space::memory, n, "solid reductions");
    auto w = work_.view();
    auto x = ps_.template get<Vec<D>>(geosph::field::position);
    auto x0 = exec::View<const Vec<D>>(x_halo_.view());
    exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) { w[i] = (x[i] - x0[i]).norm(); });
    return global_max(owned_count() > 0 ? double(exec::reduce_max(Space{}, exec::View<const Real>{w.data(), owned_count()})) : 0.0);
  }

  /// Contact on ranks (docs/parallel.md): the U set of an owned particle must find every particle
  /// now within the kernel's radius among the local ones. The ghosts were chosen by the positions
  /// at set_halo within reach() of the box, so that holds while radius + 2 halo_motion() <=
  /// reach(). Past that the run stops, on every rank alike (the maximum is over the ranks).
  void check_halo_covers_contact() {
    const double moved = halo_motion();
    if (double(w_.radius()) + 2 * moved > double(halo_->reach()))
      throw CollectiveError("solid: on ranks a particle has moved " + std::to_string(moved) + " m since the halo was planned; contact needs " +
                               "the kernel radius (" + std::to_string(w_.radius()) + " m) plus twice that within the halo's reach (" +
                               std::to_string(halo_->reach()) + " m): rebalance before (scene::RankedSolidScene does) or plan the halo "
                               "wider (docs/parallel.md)");
  }

  /// Copies the owners' values of the named fields (those the set has) into the ghosts.
  void refresh_ghosts(std::initializer_list<const char*> names, const std::vector<HaloExchange::Field>& also = {}) {
    refresh_fields<D>(halo_, ps_, names, also);
  }
  /// Particles the reductions sum over: the owned ones on ranks, all on one rank.
  Index owned_count() const { return halo_ ? halo_->owned() : ps_.size(); }
  double global_sum(double v) const { return halo_ ? halo_->sum(v) : v; }
  double global_max(double v) const { return halo_ ? halo_->max(v) : v; }

  /// Adds the time since t0 to `acc` (after a fence where a profile asks: exec::phase_fences);
  /// returns now.
  static std::chrono::steady_clock::time_point lap(double& acc, std::chrono::steady_clock::time_point t0) {
    exec::phase_fence(Space{});
    const auto t1 = std::chrono::steady_clock::now();
    acc += std::chrono::duration<double>(t1 - t0).count();
    return t1;
  }
  const SolidPhaseTimes& times() const override { return times_; }

  void update_stress() override {
    stress_pass(0);
    if (!params_.damage_before_forces) damage_pass(state());
  }

  void step(Real dt) override {
    compute_acceleration(dt);
    kick(dt);
    drift(dt);
  }

  void compute_acceleration(Real dt) override {
    stress_pass(dt);
    const TLState<D> s = state();
    auto a = ps_.template get<Vec<D>>(field::acceleration);
    const Real alpha = params_.hourglass;
    Vec<D> g;
    for (int k = 0; k < D; ++k) g[k] = params_.gravity[k];
    const bool has_ext = ps_.has(field::external_force);
    exec::View<const Vec<D>> f_ext;
    if (has_ext) f_ext = ps_.template get<Vec<D>>(field::external_force);
    auto t0 = std::chrono::steady_clock::now();
    const ArtificialViscosity av{params_.viscosity_alpha, params_.viscosity_beta, params_.spacing};
    const Index n_pass = owned_count();  // a ghost has no force of its own: it does not kick (below)
    // Each pair once: on the GPU by atomic adds (atomic_pairs_once_forces), on the host with one
    // rank within a thread's block (pairs_once_forces); the gather on ranks (a pair with a ghost
    // would owe the ghost's owner its share) or when asked.
    const bool atomic = atomic_pairs_once();
    const bool blocks = !atomic && Space::memory == exec::MemorySpace::host && params_.pairs_once && !halo_;
    if (atomic) {
      if (av.on())
        atomic_pairs_once_forces<true>(s, n_pass, a, alpha, av, g, has_ext, f_ext);
      else
        atomic_pairs_once_forces<false>(s, n_pass, a, alpha, av, g, has_ext, f_ext);
    }
    if constexpr (Space::memory == exec::MemorySpace::host) {
      if (blocks) {
        if (av.on())
          pairs_once_forces<true>(s, n_pass, a, alpha, av, g, has_ext, f_ext);
        else
          pairs_once_forces<false>(s, n_pass, a, alpha, av, g, has_ext, f_ext);
      }
    }
    if (!atomic && !blocks) {
      if (av.on())
        exec::for_each(
            Space{}, n_pass,
            [=] GEOSPH_HD(Index i) {
              Vec<D> f = internal_force<D, true>(i, s, alpha, av);
              if (has_ext) f += f_ext[i];
              a[i] = f / s.m[i] + g;
            },
            exec::MinBlocksPerSM<GEOSPH_MIN_BLOCKS_FORCE>{});
      else
        exec::for_each(
            Space{}, n_pass,
            [=] GEOSPH_HD(Index i) {
              Vec<D> f = internal_force<D>(i, s, alpha);
              if (has_ext) f += f_ext[i];
              a[i] = f / s.m[i] + g;
            },
            exec::MinBlocksPerSM<GEOSPH_MIN_BLOCKS_FORCE>{});
    }
    if (loads_ > 0) add_surface_loads(s, a);
    t0 = lap(times_.forces, t0);
    if (!params_.damage_before_forces) {
      damage_pass(s);
      lap(times_.stress, t0);
    }
  }

  /// The host's force pass with each T pair computed once (params_.pairs_once, one rank): the
  /// particles are cut into one contiguous block a thread (exec::for_each_block); a pair inside a
  /// block is computed from its lower index and written to both particles (tl_pair_force is
  /// antisymmetric), a pair across blocks by each side for itself, so no two threads write one
  /// particle. The T lists are symmetric (one radius, reference positions), so every pair is
  /// summed once into each of its particles, as the gather (internal_force) sums it; particles
  /// kept in cell order put most pairs inside a block. a holds the force until the last loop.
  template <bool Viscous>
  void pairs_once_forces(const TLState<D>& s, Index n, exec::View<Vec<D>> a, Real alpha, const ArtificialViscosity& av,
                         const Vec<D>& g, bool has_ext, exec::View<const Vec<D>> f_ext) {
    exec::for_each_block(Space{}, n, [=](Index begin, Index end) {
      for (Index i = begin; i < end; ++i) a[i] = Vec<D>::Zero();
      for (Index i = begin; i < end; ++i) {
        const TLPairSide<D> side(i, s);
        Vec<D> f = Vec<D>::Zero();
        for (Index k = s.offsets[i]; k < s.offsets[i + 1]; ++k) {
          const Index j = s.neighbours[k];
          const bool inside = j >= begin && j < end;
          if (inside && j <= i) continue;  // computed from j's row (j < i), or i itself
          const Vec<D> f_ij = tl_pair_force<D, Viscous>(side, k, j, s, alpha, av);
          f += f_ij;
          if (inside) a[j] -= f_ij;
        }
        a[i] += f;
      }
      for (Index i = begin; i < end; ++i) {
        Vec<D> f = a[i] + contact_force<D>(i, s);
        if (has_ext) f += f_ext[i];
        a[i] = f / s.m[i] + g;
      }
    });
  }

  /// The pairs-once pass by atomic adds (the GPU's; SolidParams::pairs_once_atomic_on_host runs it
  /// on the host for tests): each particle walks the part of its T row above its own index
  /// (upper_, partition_rows_by_index), computes those pairs and adds each pair's force to
  /// itself and its negative to the neighbour. The T lists are symmetric, so every pair of owned
  /// particles is computed once, from its lower index, and summed into both, as the gather sums it
  /// (a neighbour past the owned ones, a ghost, takes no share: its owner computes its own). Half
  /// the gather's pair work, for D atomic adds a pair.
  /// The sums are kept by component (force_sums_[c n + i]), not as vectors: a warp's lanes are
  /// consecutive particles whose k-th neighbours are mostly consecutive too, so one atomic add of
  /// one component from the 32 lanes covers 256 contiguous bytes (8 sectors of the L2, where the
  /// atomic adds are done) instead of 768 bytes at the vectors' stride (24 sectors).
  template <bool Viscous>
  void atomic_pairs_once_forces(const TLState<D>& s, Index n, exec::View<Vec<D>> a, Real alpha, const ArtificialViscosity& av,
                                const Vec<D>& g, bool has_ext, exec::View<const Vec<D>> f_ext) {
    const auto upper = exec::View<const Index>(upper_.view());
    auto sums = force_sums_.view();  // (sized by size_force_sums: D n reals)
    exec::for_each(Space{}, Index(D) * n, [=] GEOSPH_HD(Index e) { sums[e] = 0; });
    exec::for_each(
        Space{}, n,
        [=] GEOSPH_HD(Index i) {
          const TLPairSide<D> side(i, s);
          Vec<D> f = Vec<D>::Zero();
          for (Index k = upper[i]; k < s.offsets[i + 1]; ++k) {
            const Index j = s.neighbours[k];
            const Vec<D> f_ij = tl_pair_force<D, Viscous>(side, k, j, s, alpha, av);
            f += f_ij;
            if (j < n)
              for (int c = 0; c < D; ++c) exec::atomic_add<Real>(sums[c * n + j], -f_ij[c]);
          }
          for (int c = 0; c < D; ++c) exec::atomic_add<Real>(sums[c * n + i], f[c]);
        },
        exec::MinBlocksPerSM<GEOSPH_MIN_BLOCKS_FORCE>{});
    exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) {
      Vec<D> f = contact_force<D>(i, s);
      for (int c = 0; c < D; ++c) f[c] += sums[c * n + i];
      if (has_ext) f += f_ext[i];
      a[i] = f / s.m[i] + g;
    });
  }

  /// Whether the pairs-once pass is the atomic one (the GPU's, or the host's when a test asks).
  bool atomic_pairs_once() const {
    return params_.pairs_once && (Space::memory != exec::MemorySpace::host || params_.pairs_once_atomic_on_host);
  }

  /// For the atomic pairs-once pass: each T row's neighbours below the particle's index first,
  /// then those above it from upper_[i], each part in the order the list had. A warp's lanes then
  /// walk only their upper parts (about half of each row) instead of skipping the lower entries
  /// one by one, which would keep the warp in the pair body wherever any lane had a pair.
  void partition_rows_by_index() {
    const Index n = tl_.n;
    const Index entries = Index(tl_.entries);
    upper_ = exec::Array<Index>(Space::memory, n, "T rows' first higher neighbour");
    size_force_sums();
    exec::Array<Index> parted(Space::memory, entries, "T list partitioned");
    const auto off = tl_.offsets_view();
    const auto nb = tl_.indices_view();
    auto out = parted.view();
    auto upper = upper_.view();
    exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) {
      Index w = off[i];
      for (Index k = off[i]; k < off[i + 1]; ++k)
        if (nb[k] < i) out[w++] = nb[k];
      upper[i] = w;
      for (Index k = off[i]; k < off[i + 1]; ++k)
        if (nb[k] > i) out[w++] = nb[k];  // (a particle is not its own neighbour)
    });
    exec::copy_bytes(Space::memory, tl_.indices.data(), Space::memory, parted.data(), sizeof(Index) * std::size_t(entries));
  }

  /// The atomic pass's sums: D reals a particle it sums into, the owned ones (set up and set_halo).
  void size_force_sums() {
    force_sums_ = exec::Array<Real>(Space::memory, Index(D) * owned_count(), "pairs-once force sums by component");
  }

  /// The surface loads' forces (surface_pressure_force) into f_load and the acceleration.
  void add_surface_loads(const TLState<D>& s, exec::View<Vec<D>> a) {
    auto load = exec::View<const Index>(ps_.template get<Index>(field::surface_load));
    auto f_load = f_load_.view();
    const SurfacePressures pressures = pressures_;
    exec::for_each(Space{}, owned_count(), [=] GEOSPH_HD(Index i) {
      const Index k = load[i];
      if (k < 0 || s.kinematic[i] != deformable) {
        f_load[i] = Vec<D>::Zero();
        return;
      }
      const Vec<D> f = surface_pressure_force<D>(i, s, pressures.p[k]);
      f_load[i] = f;
      a[i] += f / s.m[i];
    });
  }

  void kick(Real dt) override {
    const TLState<D> s = state();
    auto a = ps_.template get<Vec<D>>(field::acceleration);
    auto v = ps_.template get<Vec<D>>(geosph::field::velocity);
    auto fixed = exec::View<const Index>(ps_.template get<Index>(field::fixed));
    auto t0 = std::chrono::steady_clock::now();
    // Owned particles only: a ghost's x and v are its owner's, refreshed before every pass that
    // reads them (the stress pass; the pore water refreshes its own fluxes).
    exec::for_each(Space{}, owned_count(), [=] GEOSPH_HD(Index i) {
      if (s.kinematic[i] != deformable) return;  // tools: velocity from outside
      v[i] += dt * a[i];
      for (int k = 0; k < D; ++k)
        if (fixed[i] >> k & 1) v[i][k] = 0;
    });
    if (has_membranes_) {
      // On ranks a membrane particle may follow a ghost sample particle: its owner's velocity.
      refresh_ghosts({geosph::field::velocity});
      exec::for_each(Space{}, owned_count(), [=] GEOSPH_HD(Index i) { follow_sample<D>(i, s, v); });
    }
    lap(times_.integrate, t0);
  }

  void drift(Real dt) override {
    auto v = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::velocity));
    auto x = ps_.template get<Vec<D>>(geosph::field::position);
    auto t0 = std::chrono::steady_clock::now();
    exec::for_each(Space{}, owned_count(), [=] GEOSPH_HD(Index i) { x[i] += dt * v[i]; });
    lap(times_.integrate, t0);
  }

  Vec<D> body_force(Index b) override {
    const Index n = ps_.size();
    if (work_.size() != n) work_ = exec::Array<Real>(Space::memory, n, "solid reductions");
    auto w = work_.view();
    auto a = ps_.template get<Vec<D>>(field::acceleration);
    auto m = ps_.template get<Real>(geosph::field::mass);
    auto body = ps_.template get<Index>(geosph::field::body);
    Vec<D> g, f;
    for (int k = 0; k < D; ++k) g[k] = params_.gravity[k];
    for (int k = 0; k < D; ++k) {
      exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) { w[i] = body[i] == b ? m[i] * (a[i][k] - g[k]) : Real(0); });
      f[k] = Real(global_sum(double(exec::reduce_sum(Space{}, exec::View<const Real>{w.data(), owned_count()}))));
    }
    return f;
  }

  double kinetic_energy() override {
    const Index n = ps_.size();
    if (work_.size() != n) work_ = exec::Array<Real>(Space::memory, n, "solid reductions");
    auto w = work_.view();
    auto v = ps_.template get<Vec<D>>(geosph::field::velocity);
    auto m = ps_.template get<Real>(geosph::field::mass);
    exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) { w[i] = Real(0.5) * m[i] * v[i].squaredNorm(); });
    return global_sum(double(exec::reduce_sum(Space{}, exec::View<const Real>{w.data(), owned_count()})));
  }

  std::vector<double> region_mean(Index k) override {
    std::vector<double> out(3 * D + 2, 0.0);
    if (!ps_.has(field::probe_regions)) return out;
    auto mask = exec::View<const Index>(ps_.template get<Index>(field::probe_regions));
    auto kin = ps_.template get<Index>(field::kinematic);
    auto V0 = ps_.template get<Real>(geosph::field::ref_volume);
    auto x = ps_.template get<Vec<D>>(geosph::field::position);
    auto X = ps_.template get<Vec<D>>(geosph::field::ref_position);
    auto tau = ps_.template get<Mat<D>>(field::kirchhoff_stress);
    auto F = ps_.template get<Mat<D>>(field::deformation_gradient);
    auto eps_p = ps_.template get<Real>(field::plastic_strain);
    auto v = ps_.template get<Vec<D>>(geosph::field::velocity);
    auto in = [=] GEOSPH_HD(Index i) { return kin[i] == deformable && (mask[i] >> k & 1); };
    const double V = sum_over([=] GEOSPH_HD(Index i) { return in(i) ? V0[i] : Real(0); });
    out[3 * D + 1] = sum_over([=] GEOSPH_HD(Index i) { return in(i) ? Real(1) : Real(0); });
    if (!(V > 0)) return out;
    for (int c = 0; c < D; ++c) {
      out[std::size_t(c)] = sum_over([=] GEOSPH_HD(Index i) { return in(i) ? V0[i] * (x[i][c] - X[i][c]) : Real(0); }) / V;
      out[std::size_t(D + c)] = sum_over([=] GEOSPH_HD(Index i) {
        if (!in(i)) return Real(0);
        const Real J = math::det<D>(Mat<D>(F[i]));
        return J > 0 ? V0[i] * tau[i](c, c) / J : Real(0);
      }) / V;
    }
    out[2 * D] = sum_over([=] GEOSPH_HD(Index i) { return in(i) ? V0[i] * eps_p[i] : Real(0); }) / V;
    for (int c = 0; c < D; ++c)
      out[std::size_t(2 * D + 1 + c)] = sum_over([=] GEOSPH_HD(Index i) { return in(i) ? V0[i] * v[i][c] : Real(0); }) / V;
    return out;
  }

  double region_field_mean(Index k, const std::string& real_field) override {
    if (!ps_.has(field::probe_regions)) return 0;
    auto mask = exec::View<const Index>(ps_.template get<Index>(field::probe_regions));
    auto kin = ps_.template get<Index>(field::kinematic);
    auto V0 = ps_.template get<Real>(geosph::field::ref_volume);
    auto f = ps_.template get<Real>(real_field);
    auto in = [=] GEOSPH_HD(Index i) { return kin[i] == deformable && (mask[i] >> k & 1); };
    const double V = sum_over([=] GEOSPH_HD(Index i) { return in(i) ? V0[i] : Real(0); });
    if (!(V > 0)) return 0;
    return sum_over([=] GEOSPH_HD(Index i) { return in(i) ? V0[i] * f[i] : Real(0); }) / V;
  }

  double field_max(const std::string& real_field) override {
    const auto f = ps_.template get<Real>(real_field);
    return global_max(double(exec::reduce_max(Space{}, exec::View<const Real>{f.data(), owned_count()})));
  }

  double displacement_max() override {
    const Index n = ps_.size();
    if (work_.size() != n) work_ = exec::Array<Real>(Space::memory, n, "solid reductions");
    auto w = work_.view();
    auto x = ps_.template get<Vec<D>>(geosph::field::position);
    auto X = ps_.template get<Vec<D>>(geosph::field::ref_position);
    exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) { w[i] = (x[i] - X[i]).norm(); });
    return global_max(owned_count() > 0 ? double(exec::reduce_max(Space{}, exec::View<const Real>{w.data(), owned_count()})) : 0.0);
  }

  double speed_max() override {
    const Index n = ps_.size();
    if (work_.size() != n) work_ = exec::Array<Real>(Space::memory, n, "solid reductions");
    auto w = work_.view();
    auto v = ps_.template get<Vec<D>>(geosph::field::velocity);
    exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) { w[i] = v[i].norm(); });
    return global_max(owned_count() > 0 ? double(exec::reduce_max(Space{}, exec::View<const Real>{w.data(), owned_count()})) : 0.0);
  }

  double strain_energy() override {
    const TLState<D> s = state();
    return sum_over([=] GEOSPH_HD(Index i) { return stored_energy<D>(i, s); });
  }

  Vec<D> momentum() override {
    auto m = ps_.template get<Real>(geosph::field::mass);
    auto v = ps_.template get<Vec<D>>(geosph::field::velocity);
    auto kin = ps_.template get<Index>(field::kinematic);
    Vec<D> p;
    for (int c = 0; c < D; ++c) p[c] = sum_over([=] GEOSPH_HD(Index i) { return kin[i] == deformable ? m[i] * v[i][c] : Real(0); });
    return p;
  }

  double body_mass(Index b) override {
    auto m = ps_.template get<Real>(geosph::field::mass);
    auto body = ps_.template get<Index>(geosph::field::body);
    return sum_over([=] GEOSPH_HD(Index i) { return body[i] == b ? m[i] : Real(0); });
  }

  Vec<D> body_displacement(Index b) override {
    auto m = ps_.template get<Real>(geosph::field::mass);
    auto x = ps_.template get<Vec<D>>(geosph::field::position);
    auto X = ps_.template get<Vec<D>>(geosph::field::ref_position);
    auto body = ps_.template get<Index>(geosph::field::body);
    const double M = body_mass(b);
    Vec<D> u = Vec<D>::Zero();
    if (!(M > 0)) return u;
    for (int c = 0; c < D; ++c)
      u[c] = Real(sum_over([=] GEOSPH_HD(Index i) { return body[i] == b ? m[i] * (x[i][c] - X[i][c]) : Real(0); }) / M);
    return u;
  }

  Vec<D> body_momentum(Index b) override {
    auto m = ps_.template get<Real>(geosph::field::mass);
    auto v = ps_.template get<Vec<D>>(geosph::field::velocity);
    auto body = ps_.template get<Index>(geosph::field::body);
    Vec<D> p;
    for (int c = 0; c < D; ++c) p[c] = sum_over([=] GEOSPH_HD(Index i) { return body[i] == b ? m[i] * v[i][c] : Real(0); });
    return p;
  }

  void set_body_velocity(Index b, const Vec<D>& vb) override {
    auto v = ps_.template get<Vec<D>>(geosph::field::velocity);
    auto body = exec::View<const Index>(ps_.template get<Index>(geosph::field::body));
    auto kin = exec::View<const Index>(ps_.template get<Index>(field::kinematic));
    exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) {
      if (body[i] == b && kin[i] == tool) v[i] = vb;
    });
  }

  Index surface_loads() const override { return loads_; }
  void set_surface_pressure(Index k, Real p) override {
    if (k < 0 || k >= loads_) throw std::out_of_range("solid: no surface load " + std::to_string(k));
    pressures_.p[k] = p;
  }
  Vec<D> surface_load_force(Index k) override {
    Vec<D> f = Vec<D>::Zero();
    if (k < 0 || k >= loads_) return f;
    auto load = exec::View<const Index>(ps_.template get<Index>(field::surface_load));
    auto fl = exec::View<const Vec<D>>(f_load_.view());
    for (int c = 0; c < D; ++c) f[c] = sum_over([=] GEOSPH_HD(Index i) { return load[i] == k ? fl[i][c] : Real(0); });
    return f;
  }

  /// Sum over the particles of term(i), on the device (the reduction scratch is kept).
  template <class Term>
  Real sum_over(Term term) {
    const Index n = ps_.size();
    if (work_.size() != n) work_ = exec::Array<Real>(Space::memory, n, "solid reductions");
    auto w = work_.view();
    exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) { w[i] = term(i); });
    return Real(global_sum(double(exec::reduce_sum(Space{}, exec::View<const Real>{w.data(), owned_count()}))));
  }

  ParticleSet<D>& particles() override { return ps_; }
  ParticleSet<D> host_copy() const override { return ps_.to_host(); }

  Real stable_dt(Real cfl) const override {
    // Lightest particle per volume = smallest rho0 gives the fastest wave.
    const Index n = ps_.size();
    if (n == 0 && !halo_) return Real(INFINITY);
    // The fastest wave over the deformable particles: c_i^2 = M_i / rho0_i with M the P-wave
    // modulus of the particle's material (tools and ghosts integrate no forces).
    exec::Array<Real> c2(Space::memory, n, "c_p^2");
    auto c = c2.view();
    auto m = ps_.template get<Real>(geosph::field::mass);
    auto V0 = ps_.template get<Real>(geosph::field::ref_volume);
    auto mat = ps_.template get<Index>(field::material);
    auto kin = ps_.template get<Index>(field::kinematic);
    const ElasticTable et = ElasticTable::from(mt_);
    exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) {
      c[i] = kin[i] == deformable ? et.el[mat[i]].p_modulus() * V0[i] / m[i] : Real(0);
    });
    // (on ranks every rank joins the max, one without particles with 0)
    // With artificial viscosity, Monaghan's bound dt = cfl h / (c + 0.6 alpha c) (its beta term
    // grows with the compression rate, unknown here: a run at large beta may need a lower cfl).
    const double c2_local = n > 0 ? double(exec::reduce_max(Space{}, exec::View<const Real>(c))) : 0.0;
    const Real c_max = std::sqrt(Real(global_max(c2_local))) *
                       (1 + Real(0.6) * params_.viscosity_alpha);
    return c_max > 0 ? cfl * params_.spacing / c_max : Real(INFINITY);
  }

  Index uncorrected_count() const override {
    auto c = ps_.template get<Index>(field::corrected);
    const exec::View<const Index> own{c.data(), owned_count()};
    return Index(global_sum(double(owned_count() - Index(exec::count_nonzero(Space{}, own)))));
  }
  std::int64_t tl_entries() const override { return tl_.entries; }
  bool has_contact() const override { return contact_; }
  std::int64_t ul_builds() const override { return ul_.builds(); }
  std::int64_t ul_refilters() const override { return ul_.refilters(); }

  /// The physics a particle field of the set serves (memory_use); "" for fields the solid did not add.
  static std::string field_physics(const std::string& name) {
    for (const char* f : {geosph::field::position, geosph::field::ref_position, geosph::field::velocity, geosph::field::mass,
                          geosph::field::ref_volume, geosph::field::body, field::kinematic, field::material, field::fixed})
      if (name == f) return "particles";
    for (const char* f : {field::deformation_gradient, field::elastic_left_cauchy_green, field::elastic_left_cauchy_green_zz,
                          field::kirchhoff_stress, field::kirchhoff_stress_zz, field::nominal_stress, field::correction,
                          field::plastic_strain, field::corrected, field::acceleration, field::damage})
      if (name == f) return "solid";
    for (const char* f : {field::contact_left_cauchy_green, field::contact_left_cauchy_green_zz, field::collision_stress,
                          field::contact_correction})
      if (name == f) return "contact";
    if (name == field::surface_load) return "loads";
    if (name == field::probe_regions) return "probes";
    if (name == field::tl_row_count) return "ranks";
    return "";
  }

  std::vector<exec::MemoryPart> memory_use() const override {
    std::vector<exec::MemoryPart> out;
    for (const auto& info : ps_.fields()) {
      const std::string physics = field_physics(info.name);
      if (physics.empty()) continue;
      const auto& f = ps_.raw(info.name);
      out.push_back({physics, info.name, exec::bytes_of(f.reals) + exec::bytes_of(f.indices)});
    }
    out.push_back({"solid", "T list", tl_.bytes() + exec::bytes_of(upper_)});
    if (exec::bytes_of(force_sums_) > 0) out.push_back({"solid", "pairs-once force sums", exec::bytes_of(force_sums_)});
    out.push_back({"solid", "T moments, F^{n+1}, P L (GPU: and F, X, x by component), joined counts and correction flags",
                   exec::bytes_of(M_T_) + exec::bytes_of(F_next_) + exec::bytes_of(PL_) + exec::bytes_of(F_pair_) +
                       exec::bytes_of(X_pair_) + exec::bytes_of(x_pair_) + exec::bytes_of(joined_) +
                       exec::bytes_of(correction_ok_)});
    if (exec::bytes_of(T_gradient_factor_) > 0)
      out.push_back({"solid", "T pair weights", exec::bytes_of(T_gradient_factor_) + exec::bytes_of(T_hourglass_weight_)});
    if (contact_)
      out.push_back({"contact", "U list (Verlet, with its cell list and detachment flags)",
                     ul_.bytes() + exec::bytes_of(listed_) + exec::bytes_of(fresh_)});
    if (exec::bytes_of(f_load_) > 0) out.push_back({"loads", "surface load force", exec::bytes_of(f_load_)});
    if (exec::bytes_of(x_halo_) > 0) out.push_back({"ranks", "x at set_halo", exec::bytes_of(x_halo_)});
    return out;
  }

  /// The GPU's component-major copies of x (each stress pass: the positions of this step, ghosts
  /// refreshed) and, with `reference`, of X (with the kept arrays: X does not change after
  /// construction, a re-referenced set is a new stepper) that tl_gather and tl_pair_force read
  /// (TLState::x_pair, X_pair). (Public: it holds an extended lambda, as allocate_kept_arrays.)
  void copy_positions_for_neighbours(bool reference) {
    const Index n = ps_.size();
    const auto x = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::position));
    const auto X = exec::View<const Vec<D>>(ps_.template get<Vec<D>>(geosph::field::ref_position));
    const auto xc = exec::StridedView<Vec<D>>::component_major(x_pair_.data(), n);
    const auto Xc = exec::StridedView<Vec<D>>::component_major(X_pair_.data(), n);
    exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) {
      xc.store(i, x[i]);
      if (reference) Xc.store(i, X[i]);
    });
  }
  // (A member function, not in the constructor: nvcc's extended lambdas need an enclosing
  // function whose address can be taken.)
  void allocate_kept_arrays() {
    const Index n = ps_.size();
    M_T_ = exec::Array<Mat<D>>(Space::memory, n, "T moments");
    joined_ = exec::Array<Index>(Space::memory, n, "joined T pairs");
    correction_ok_ = exec::Array<Index>(Space::memory, n, "T correction usable");
    F_next_ = exec::Array<Real>(Space::memory, Index(D * D) * n, "F^{n+1}");
    PL_ = exec::Array<Real>(Space::memory, Index(D * D) * n, "P L");
    // The GPU's neighbour passes read F_j, X_j and x_j from component-major copies
    // (TLState::F_pair, X_pair, x_pair).
    if (component_major_neighbours) {
      F_pair_ = exec::Array<Real>(Space::memory, Index(D * D) * n, "F for the force pass");
      X_pair_ = exec::Array<Real>(Space::memory, Index(D) * n, "X for the neighbour passes");
      x_pair_ = exec::Array<Real>(Space::memory, Index(D) * n, "x for the neighbour passes");
      copy_positions_for_neighbours(true);
    }
    auto joined = joined_.view();
    exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) { joined[i] = -1; });  // none computed yet
    if (keeps_pair_weights(params_.pair_weights, Space::memory == exec::MemorySpace::host)) keep_pair_weights();
  }

  /// The T pairs' reference weights (pair_weights), one per T-list entry: the reference
  /// positions, the T lists and the materials are fixed, so they are computed once here and
  /// read by both passes instead of the kernel (SolidParams::pair_weights).
  void keep_pair_weights() {
    const Index entries = Index(tl_.entries);
    T_gradient_factor_ = exec::Array<Real>(Space::memory, entries, "T pair gradient factors");
    T_hourglass_weight_ = exec::Array<Real>(Space::memory, entries, "T pair hourglass weights");
    const TLState<D> s = state();
    auto c = T_gradient_factor_.view();
    auto h = T_hourglass_weight_.view();
    exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) {
      const Real E_i = s.mats.E[s.material[i]];
      for (Index k = s.offsets[i]; k < s.offsets[i + 1]; ++k) {
        const Index j = s.neighbours[k];
        // (the evaluated path's numbers: entry_weights without a table)
        const PairWeights pw = pair_weights<D>((s.X[j] - s.X[i]).squaredNorm(), Real(0.5) * (E_i + s.mats.E[s.material[j]]), s.w);
        c[k] = pw.gradient_factor;
        h[k] = pw.hourglass_weight;
      }
    });
  }

  void add_fields() {
    auto ensure_mat = [&](const char* name, bool identity) {
      if (ps_.has(name)) return;
      auto f = ps_.template add<Mat<D>>(name);
      if (identity) exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) { f[i] = Mat<D>::Identity(); });
    };
    ensure_mat(field::deformation_gradient, true);
    ensure_mat(field::elastic_left_cauchy_green, true);
    ensure_mat(field::kirchhoff_stress, false);
    ensure_mat(field::nominal_stress, false);
    ensure_mat(field::correction, true);
    if (D == 2 && !ps_.has(field::elastic_left_cauchy_green_zz)) {
      auto bzz = ps_.template add<Real>(field::elastic_left_cauchy_green_zz);
      exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) { bzz[i] = 1; });
    }
    if (D == 2 && !ps_.has(field::kirchhoff_stress_zz)) ps_.template add<Real>(field::kirchhoff_stress_zz);
    if (!ps_.has(field::plastic_strain)) ps_.template add<Real>(field::plastic_strain);
    if (!ps_.has(field::corrected)) ps_.template add<Index>(field::corrected);
    if (!ps_.has(field::acceleration)) ps_.template add<Vec<D>>(field::acceleration);
    if (!ps_.has(field::damage)) ps_.template add<Real>(field::damage);
    if (!ps_.has(field::kinematic)) ps_.template add<Index>(field::kinematic);
    if (!ps_.has(field::material)) ps_.template add<Index>(field::material);
    if (!ps_.has(field::fixed)) ps_.template add<Index>(field::fixed);
    if (contact_) add_contact_fields();
    if (ps_.size() > 0) {
      auto kin = exec::View<const Index>(ps_.template get<Index>(field::kinematic));
      has_membranes_ = exec::reduce_max(Space{}, kin) >= membrane;
    }
  }

  /// The contact state (Bc, tau_c, Lc; Bc_zz in 2D), only in scenes with contact.
  void add_contact_fields() {
    auto ensure_mat = [&](const char* name, bool identity) {
      if (ps_.has(name)) return;
      auto f = ps_.template add<Mat<D>>(name);
      if (identity) exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) { f[i] = Mat<D>::Identity(); });
    };
    ensure_mat(field::contact_left_cauchy_green, true);
    if (D == 2 && !ps_.has(field::contact_left_cauchy_green_zz)) {
      auto bzz = ps_.template add<Real>(field::contact_left_cauchy_green_zz);
      exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) { bzz[i] = 1; });
    }
    ensure_mat(field::collision_stress, false);
    ensure_mat(field::contact_correction, true);
  }

  TLState<D> state() {
    TLState<D> s;
    s.offsets = tl_.offsets_view();
    s.neighbours = tl_.indices_view();
    s.X = ps_.template get<Vec<D>>(geosph::field::ref_position);
    s.x = ps_.template get<Vec<D>>(geosph::field::position);
    s.V0 = ps_.template get<Real>(geosph::field::ref_volume);
    s.m = ps_.template get<Real>(geosph::field::mass);
    s.L = ps_.template get<Mat<D>>(field::correction);
    s.F = ps_.template get<Mat<D>>(field::deformation_gradient);
    s.Be = ps_.template get<Mat<D>>(field::elastic_left_cauchy_green);
    s.tau = ps_.template get<Mat<D>>(field::kirchhoff_stress);
    s.P = ps_.template get<Mat<D>>(field::nominal_stress);
    if constexpr (D == 2) {
      s.Be_zz = ps_.template get<Real>(field::elastic_left_cauchy_green_zz);
      s.tau_zz = ps_.template get<Real>(field::kirchhoff_stress_zz);
    }
    s.eps_p = ps_.template get<Real>(field::plastic_strain);
    s.corrected = ps_.template get<Index>(field::corrected);
    s.M_T = M_T_.view();
    s.joined = joined_.view();
    s.correction_ok = correction_ok_.view();

    {
      // (exec::StridedView::in: component-major on the GPU, interleaved on the host; there F,
      // X and x are the fields themselves)
      using MV = exec::StridedView<Mat<D>>;
      using VV = exec::StridedView<Vec<D>>;
      const Index n = ps_.size();
      constexpr auto mem = Space::memory;
      auto reals = [&](const char* field) { return ps_.raw(field).reals.data(); };
      s.PL = MV::in(mem, PL_.data(), n);
      s.F_next = MV::in(mem, F_next_.data(), n);
      s.F_copy = component_major_neighbours;
      s.F_pair = MV::in(mem, component_major_neighbours ? F_pair_.data() : reals(field::deformation_gradient), n);
      s.X_pair = VV::in(mem, component_major_neighbours ? X_pair_.data() : reals(geosph::field::ref_position), n);
      s.x_pair = VV::in(mem, component_major_neighbours ? x_pair_.data() : reals(geosph::field::position), n);
    }
    s.T_gradient_factor = T_gradient_factor_.view();
    s.T_hourglass_weight = T_hourglass_weight_.view();
    s.v = ps_.template get<Vec<D>>(geosph::field::velocity);
    s.body = ps_.template get<Index>(geosph::field::body);
    s.kinematic = ps_.template get<Index>(field::kinematic);
    s.material = ps_.template get<Index>(field::material);
    s.damage = ps_.template get<Real>(field::damage);
    s.damage_on = mt_.any_damage();
    s.one_material = mt_.count == 1;
    s.contact = contact_;
    if (contact_) {
      s.ul_offsets = ul_.list().offsets_view();
      s.ul_neighbours = ul_.list().indices_view();
    }
    if (contact_) {  // (without contact the fields do not exist and no pass reads them)
      s.Lc = ps_.template get<Mat<D>>(field::contact_correction);
      s.Bc = ps_.template get<Mat<D>>(field::contact_left_cauchy_green);
      s.tau_c = ps_.template get<Mat<D>>(field::collision_stress);
      if constexpr (D == 2) s.Bc_zz = ps_.template get<Real>(field::contact_left_cauchy_green_zz);
    }
    s.contact_yield = params_.contact_yield;
    s.detachment_keeps_stress = params_.detachment_keeps_stress;
    s.detach_fragments = params_.detach_fragments;
    s.touch_distance = Real(1.5) * params_.spacing;
    s.mats = ElasticTable::from(mt_);
    s.w = w_;
    return s;
  }

 private:
  ParticleSet<D> ps_;
  MaterialTable<Model> mt_;
  SolidParams params_;
  CubicSpline<D> w_;
  nbr::NeighbourList tl_;
  nbr::VerletList<D> ul_;
  bool contact_ = false;
  bool has_membranes_ = false;
  exec::Array<Real> work_;
  exec::Array<Mat<D>> M_T_;
  // P L, F^{n+1} and (GPU) the copies of F, X and x the neighbour passes read, in the layout of
  // TLState's StridedViews: component-major on the GPU, interleaved on the host.
  exec::Array<Real> PL_, F_pair_, F_next_, X_pair_, x_pair_;
  static constexpr bool component_major_neighbours = Space::memory == exec::MemorySpace::device;
  /// The kept arrays a ghost's neighbours read of it, for the stress pass's refresh on ranks.
  std::vector<HaloExchange::Field> kept_for_neighbours() {
    std::vector<HaloExchange::Field> f;
    if constexpr (component_major_neighbours) {
      const std::size_t n = std::size_t(ps_.size());
      for (int c = 0; c < D * D; ++c) {
        f.push_back({PL_.data() + c * n, sizeof(Real)});
        f.push_back({F_pair_.data() + c * n, sizeof(Real)});
      }
    } else {
      f.push_back({PL_.data(), sizeof(Mat<D>)});
    }
    return f;
  }
  exec::Array<Index> joined_, correction_ok_;
  exec::Array<Index> upper_;  // the atomic pairs-once pass: each T row's first higher neighbour
  exec::Array<Real> force_sums_;  // ... and its force sums, by component (D n reals)
  exec::Array<Index> listed_;  // 1 where a particle was fully damaged at the U list's last build or refilter
  exec::Array<Index> fresh_;   // 1 where it is now and was not then (update_contact_list)
  exec::Array<Real> T_gradient_factor_, T_hourglass_weight_;  // empty unless the weights are kept
  ContactFriction friction_;       // Coulomb friction of contact (off: the seed's rough contact)
  Index loads_ = 0;                // surface loads (field surface_load)
  SurfacePressures pressures_;     // their pressures now
  exec::Array<Vec<D>> f_load_;     // the force each particle got from its load in the last pass
  SolidPhaseTimes times_;
  HaloExchange* halo_ = nullptr;   // on ranks: the ghosts' owners and the reductions over ranks
  exec::Array<Vec<D>> x_halo_;     // on ranks: the positions at set_halo (the U set's guard)
};

template <int D, class Space, class Model>
std::unique_ptr<SolidStepper<D>> make_tl_solid(const ParticleSet<D>& host,
                                               const std::vector<Material<Model>>& materials,
                                               const SolidParams& params) {
  return std::make_unique<TLSolid<D, Space, Model>>(host, materials, params);
}

}  // namespace geosph::solid

#define GEOSPH_INSTANTIATE_TL_SOLID_MODEL(SPACE, D, MODEL)                                        \
  template std::unique_ptr<geosph::solid::SolidStepper<D>>                                      \
  geosph::solid::make_tl_solid<D, SPACE, MODEL>(                                                \
      const geosph::ParticleSet<D>&, const std::vector<geosph::solid::Material<MODEL>>&,         \
      const geosph::solid::SolidParams&);
#define GEOSPH_INSTANTIATE_TL_SOLID(SPACE, D)                                          \
  GEOSPH_INSTANTIATE_TL_SOLID_MODEL(SPACE, D, geosph::solid::ElasticOnly)              \
  GEOSPH_INSTANTIATE_TL_SOLID_MODEL(SPACE, D, geosph::solid::Rankine)                  \
  GEOSPH_INSTANTIATE_TL_SOLID_MODEL(SPACE, D, geosph::solid::MohrCoulomb)              \
  GEOSPH_INSTANTIATE_TL_SOLID_MODEL(SPACE, D, geosph::solid::DruckerPrager)
