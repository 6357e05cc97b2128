#pragma once
// Pointwise physics of the solid passes (method.md §2–5), one particle at a time over its
// neighbour rows. No loops over particles and no memory management here: the drivers in
// solid/src/tl call these from exec::for_each on every backend.
//
//   The stress pass, three passes over the particles (each reads only what the earlier ones of
//   the same step wrote for the particle itself, so each is one kernel without races):
//   tl_gather:               the T moments M_T (kept while the joined set is unchanged), L_i,
//                            F^{n+1} = <grad0 x>_i;
//   constitutive_update:     dF = F^{n+1} (F^n)^-1, B_e^trial = dF B_e dF^T, return mapping,
//                            P = tau F^-T, PL = P L;
//   contact_update:          the mixed correction Lc_i (T moment pushed forward and U moment, seed eq. 5), the
//                            contact velocity gradient and the collision stress.
//   update_damage:           D_i = min(1, eps_p / eps_limit), after the stress pass.
//   follow_sample:           a membrane ghost takes the velocity of its nearest sample
//                            particle (seed §5.2).
//   internal_force:          TL pair forces sum_j V0_i V0_j (P_i L_i + P_j L_j) gradW0_ij (PL kept
//                            per particle by constitutive_update), the
//                            hourglass force, and UL contact forces
//                            sum_j V0_i V0_j (tau_c,i Lc_i + tau_c,j Lc_j) gradW_ij: all in equal
//                            and opposite pairs.
//
// Decisions (docs/solid.md): F is the TL gradient of the current positions (exactly orthogonal
// under rigid rotation, equal to F^n + dt <grad0 v^{n+1}> in exact arithmetic), and the TL
// operators use the correction of the T set alone, L_i = M_T^-1, so what touches a body does not
// change its internal deformation measure; the UL (contact) operators use the mixed Lc_i.
#include "geosph/core/exec/coalesced_store.hpp"
#include "geosph/core/exec/memory.hpp"
#include "geosph/core/exec/strided_view.hpp"
#include "geosph/core/kernel/cubic_spline.hpp"
#include "geosph/solid/constitutive/stress_update.hpp"
#include "geosph/solid/contact/collision_stress.hpp"
#include "geosph/solid/contact/friction.hpp"
#include "geosph/core/operators/corrected_gradient.hpp"
#include "geosph/solid/tl/materials.hpp"

namespace geosph::solid {

/// What a particle is (field `kinematic`). Deformable particles carry TL stress and move by
/// their forces; the others carry no internal stress and keep a velocity given from outside.
enum ParticleKind : Index {
  deformable = 0,
  tool = 1,      // rigid tool: prescribed velocity; its load is the contact force on it
  membrane = 2,  // membrane ghost: prescribed collision stress tau_c (-p0 I), follows the sample
};

/// Views of the solid state used by the passes (trivially copyable: captured by kernels).
template <int D>
struct TLState {
  exec::View<const Index> offsets, neighbours;  // T lists (CSR, reference configuration)
  exec::View<const Vec<D>> X, x, v;
  exec::View<const Real> V0, m;
  exec::View<const Index> body, kinematic, material;  // kinematic: a ParticleKind
  exec::View<Mat<D>> L, F, Be, tau, P;
  exec::View<Real> Be_zz, tau_zz, eps_p, damage;  // Be_zz, tau_zz: 2D plane strain only
  exec::View<Index> corrected;  // 1: L_i = M_i^-1; 0: fell back to I; -1: no TL (detached, tool)
  // Kept by the solid between passes, not particle fields (rebuilt at construction):
  exec::View<Mat<D>> M_T;      // T moments of the joined set (tl_gather)
  exec::View<Index> joined;    // size of that set; < 0: not computed yet
  exec::View<Index> correction_ok;  // 1: L = M_T^-1 passed its tests for that set (tl_gather)
  exec::StridedView<Mat<D>> F_next;   // F^{n+1} from tl_gather, for constitutive_update (layout: PL's)
  // P_i L_i, read by every neighbour's force (tl_pair_force), and F as that force reads it of a
  // neighbour: component-major on the GPU (F_j a copy of the field F, written with it by
  // constitutive_update: F_copy), interleaved on the host (the field itself); exec::StridedView.
  exec::StridedView<Mat<D>> PL, F_pair;
  bool F_copy = false;
  // X and x as tl_gather and tl_pair_force read them of a neighbour: on the GPU component-major
  // copies (X made with the kept arrays, x at the start of each stress pass), on the host the
  // fields themselves.
  exec::StridedView<Vec<D>> X_pair, x_pair;
  // The T pairs' reference weights, one per T-list entry (pair_weights), when the
  // solid keeps them (SolidParams::pair_weights); empty: each pass evaluates the kernel.
  exec::View<const Real> T_gradient_factor, T_hourglass_weight;
  bool damage_on = false;                         // some material has eps_limit > 0
  bool one_material = false;  // a single material: a pair's E_j is E_i, no load of material[j]
  // Contact (U set): a Verlet list over current positions; pairs are filtered by ContactPair.
  bool contact = false;
  exec::View<const Index> ul_offsets, ul_neighbours;
  exec::View<Mat<D>> Lc, Bc, tau_c;
  exec::View<Real> Bc_zz;   // 2D plane strain only: out-of-plane contact stretch
  Real touch_distance = 0;  // 1.5 d: no U neighbour this close resets the collision strain
  bool contact_yield = false;          // the contact strain goes through the material's return
  bool detachment_keeps_stress = false; // a detaching particle's contact starts at its stress
  bool detach_fragments = false;       // an intact particle the T set no longer describes detaches
  ElasticTable mats;  // elastic moduli and eps_limit per material
  CubicSpline<D> w;
  GEOSPH_HD const Elastic& el(Index i) const { return mats.el[material[i]]; }
};

/// Pairs of the T set still joined: neither particle fully damaged (method.md §2).
struct Intact {
  exec::View<const Real> damage;
  GEOSPH_HD bool operator()(Index i, Index j) const { return damage[i] < 1 && damage[j] < 1; }
};

/// What makes a pair in reach a contact pair, apart from the distance (ContactPair; the U list's
/// ContactCandidate): different bodies, a fully damaged particle, or far apart in the reference.
template <int D>
GEOSPH_HD bool contact_by_kind(Index i, Index j, exec::View<const Index> body, exec::View<const Real> damage,
                               exec::View<const Vec<D>> X, Real far2) {
  return body[i] != body[j] || damage[i] >= 1 || damage[j] >= 1 || (X[i] - X[j]).squaredNorm() > far2;
}

/// Pairs of the U set: within the kernel radius now, and of different bodies, or with a fully
/// damaged particle, or of one body but more than 2 h_inf apart in the reference configuration
/// (self-contact of parts that were far apart). A pair is never in both sets.
template <int D>
struct ContactPair {
  exec::View<const Vec<D>> X, x;
  exec::View<const Index> body;
  exec::View<const Real> damage;
  Real radius2, far2;
  GEOSPH_HD bool operator()(Index i, Index j) const {
    if ((x[i] - x[j]).squaredNorm() >= radius2) return false;
    return contact_by_kind<D>(i, j, body, damage, X, far2);
  }
};

/// The pairs the U (Verlet) list keeps: those that can be contact pairs (ContactPair) before the
/// list is next built, wherever the particles move meanwhile: of different bodies, far apart in
/// the reference configuration, with a fully damaged particle, or with a membrane ghost
/// (follow_sample looks among a ghost's U neighbours for the closest sample particle). Bodies,
/// kinds and reference positions are fixed and full damage is for good, so only a new detachment
/// adds pairs: the solid rebuilds the list then (TLSolid::update_contact_list). An intact body's
/// own pairs, never contact pairs, stay out: the contact rows of its inside are empty, and the
/// contact passes sum the same pairs in the same order as over every pair in reach.
template <int D>
struct ContactCandidate {
  exec::View<const Vec<D>> X;
  exec::View<const Index> body, kinematic;
  exec::View<const Real> damage;
  Real far2;  // as ContactPair's: (2 h)^2
  GEOSPH_HD bool operator()(Index i, Index j) const {
    return kinematic[i] == membrane || kinematic[j] == membrane || contact_by_kind<D>(i, j, body, damage, X, far2);
  }
};

/// U pairs that strain a particle's contact: every contact pair but those with a membrane ghost.
template <int D>
struct SampleContactPair {
  ContactPair<D> cp;
  exec::View<const Index> kinematic;
  GEOSPH_HD bool operator()(Index i, Index j) const { return kinematic[j] != membrane && cp(i, j); }
};

template <int D>
GEOSPH_HD ContactPair<D> contact_pairs(const TLState<D>& s) {
  const Real h = s.w.radius();
  return {s.X, s.x, s.body, s.damage, h * h, 4 * h * h};
}

/// The solid's uses of correction_is_bounded (core/operators/corrected_gradient.hpp): beyond
/// `limit` sqrt(D) the correction is not used:
/// - contact, limit 3: the uncorrected form instead (benign: the 3D triaxial's detached pairs
///   flew apart at 2.6 km/s without it);
/// - TL, limit 4 (above a 3D corner, since the fallback takes the particle's stress away): no
///   internal stress, as for an ill-conditioned M (an intact particle with |L|_F = 4.5 sqrt(2)
///   beside one it was the last joined neighbour of threw that one out at 48 m/s in the 2D
///   triaxial). docs/solid.md.

/// A particle with D or fewer joined T neighbours (a pair or a triple of intact particles that
/// the damage has cut out of the body) is a fragment: its F is fitted to D vectors or fewer,
/// exactly or not at all, so it measures no deformation of a continuum. A lattice corner has
/// D + 1 (2D) or 7 (3D). With `detach_fragments` a fragment carries no stress and detaches
/// (update_damage). The 2D triaxial at d = 1 mm threw out pairs and triples of intact particles
/// (D 0.54-0.96) at 7-29 m/s, whose two-neighbour corrections stay under the 4 sqrt(D) bound
/// (|L|_F = 2.9 sqrt(2) for two neighbours at right angles). docs/solid.md "Fragments".
template <int D>
GEOSPH_HD bool is_fragment(Index joined) {
  return joined <= D;
}

/// The T pairs of particle i still joined (Intact). Pairs are only ever cut (detachment is for
/// good) and the reference configuration is fixed, so an unchanged count means an unchanged set:
/// this is what lets tl_gather keep the T moments between passes.
template <int D>
GEOSPH_HD Index joined_count(Index i, const Row<D>& row, const Intact& intact) {
  Index joined = 0;
  for (Index k = row.begin; k < row.end; ++k) joined += intact(i, row.nb[k]) ? 1 : 0;
  return joined;
}

/// The reference weights of one T pair at reference distance R = |X_j - X_i| (R^2 given) and
/// mean Young's modulus E_ij: the gradient factor c = -W'(R) / R, so that
/// gradW0_ij = d W(|X_i - X_j|) / d X_i = c X_ij with X_ij = X_j - X_i, and the hourglass weight
/// h = W(R) E_ij / R^2 (tl_pair_force). Both depend on R^2 and E_i + E_j alone, so they are the
/// same from either side of a pair to the last bit; zero for coincident particles. TL pairs keep
/// their reference distance for the run, so the solid can keep them per T-list entry and spare
/// each pass the kernel (a square root, a division and the spline's branches a pair).
struct PairWeights {
  Real gradient_factor = 0, hourglass_weight = 0;
};
template <int D>
GEOSPH_HD PairWeights pair_weights(Real R2, Real E_ij, const CubicSpline<D>& w) {
  if (!(R2 > 0)) return {};
  const Real R = std::sqrt(R2), inv_R = 1 / R;
  return {-w.derivative(R) * inv_R, w.value(R) * E_ij * inv_R * inv_R};
}
/// The gradient factor alone (the stress pass's F needs no hourglass weight), the same number.
template <int D>
GEOSPH_HD Real pair_gradient_factor(Real R2, const CubicSpline<D>& w) {
  if (!(R2 > 0)) return 0;
  const Real R = std::sqrt(R2), inv_R = 1 / R;
  return -w.derivative(R) * inv_R;
}

/// The weights of T-list entry k (neighbour j, X_ij = X_j - X_i, E_i the row particle's Young's
/// modulus): kept (s.T_gradient_factor non-empty) or evaluated now, with the pair's mean modulus
/// (pairs across strata; the hourglass force's stiffness).
template <int D>
GEOSPH_HD PairWeights entry_weights(Index k, Index j, const Vec<D>& X_ij, Real E_i, const TLState<D>& s) {
  if (s.T_gradient_factor.size() > 0) return {s.T_gradient_factor[k], s.T_hourglass_weight[k]};
  // (One material: E_j = E_i without the chain j -> material[j] -> E, which the GPU's force pass
  // waited on; the same number.)
  const Real E_j = s.one_material ? E_i : s.mats.E[s.material[j]];
  return pair_weights<D>(X_ij.squaredNorm(), Real(0.5) * (E_i + E_j), s.w);
}
/// The gradient factor of entry k alone (the stress pass's F needs no hourglass weight).
template <int D>
GEOSPH_HD Real entry_gradient_factor(Index k, const Vec<D>& X_ij, const TLState<D>& s) {
  return s.T_gradient_factor.size() > 0 ? s.T_gradient_factor[k] : pair_gradient_factor<D>(X_ij.squaredNorm(), s.w);
}

/// F^{n+1} = (sum_j V0_j (x_j - x_i) (x) gradW0_ij) L^T over the accepted T pairs of row i, with
/// gradW0_ij = c_ij X_ij (entry_gradient_factor): vector_gradient of core/operators with the
/// reference kernel gradient from the pair's weights.
template <int D, class Accept = EveryNeighbour>
GEOSPH_HD Mat<D> tl_deformation_gradient(Index i, const TLState<D>& s, const Mat<D>& L, const Accept& accept = {}) {
  // The sum in scalars: Eigen's outer product of two temporaries went through the stack and
  // stalled each pair on a store-to-load forward (perf annotate: 80% of the loop on two
  // multiplies after the reload).
  Real G[D][D] = {};
  const Vec<D> Xi = s.X_pair[i], xi = s.x_pair[i];
  for (Index k = s.offsets[i]; k < s.offsets[i + 1]; ++k) {
    const Index j = s.neighbours[k];
    if (!accept(i, j)) continue;
    const Vec<D> X_ij = s.X_pair[j] - Xi;
    const Real c = s.V0[j] * entry_gradient_factor<D>(k, X_ij, s);
    const Vec<D> dx = s.x_pair[j] - xi;
    for (int a = 0; a < D; ++a)
      for (int b = 0; b < D; ++b) G[a][b] += c * dx(a) * X_ij(b);
  }
  Mat<D> M;
  for (int a = 0; a < D; ++a)
    for (int b = 0; b < D; ++b) M(a, b) = G[a][b];
  return M * L.transpose();
}

/// Stress pass, part 1 of 3 (the gather over the T row): the T moments M_T and the correction
/// L_i = M_T^-1 with its tests (both recomputed only when the joined set changed, see
/// joined_count; `joined` < 0 forces it: they depend on the set and the reference configuration
/// alone), and the trial deformation gradient F^{n+1} = <grad0 x>_i into F_next. Split
/// from the constitutive update so that the neighbour walk runs with few registers (many
/// threads in flight to hide the gathers) and the eigen-decomposition without neighbour loads
/// (docs/performance.md, "The solid step on the GPU").
template <int D>
GEOSPH_HD void tl_gather(Index i, const TLState<D>& s) {
  const Intact intact{s.damage};
  const Row<D> row{s.neighbours.data(), s.offsets[i], s.offsets[i + 1], s.X, s.V0};
  Index joined = s.joined[i];
  if (joined < 0 || s.damage_on) {
    const Index now = joined_count<D>(i, row, intact);
    if (now != joined) {
      const Mat<D> M = moment_matrix<D>(i, row, s.w, intact);
      Mat<D> L;
      const bool ok = correction_from_moment<D>(M, L) && correction_is_bounded<D>(L, Real(4)) &&
                      !(s.detach_fragments && is_fragment<D>(now));
      s.M_T[i] = M;
      // A correction that failed its tests is I: its F is not used (no stress), and the inverse
      // of a nearly singular M is round-off (the GPU's and the host's differed by 10 times the
      // largest usable L in TLSolidGpu.SceneFeaturesMatchHost3D).
      s.L[i] = ok ? L : Mat<D>::Identity();
      s.correction_ok[i] = ok ? 1 : 0;
      s.joined[i] = joined = now;
    }
  }
  const Mat<D> L = s.L[i];
  s.corrected[i] = s.correction_ok[i];  // constitutive_update settles the final value
  // A row with every pair joined (all of an undamaged body) needs no damage loads.
  s.F_next.store(i, joined == row.end - row.begin ? tl_deformation_gradient<D>(i, s, L)
                                                   : tl_deformation_gradient<D>(i, s, L, intact));
}

/// Stress pass, part 2 of 3 (pointwise): dF = F^{n+1} (F^n)^-1, B_e^trial = dF B_e dF^T, the
/// return mapping, P = tau F^-T, and PL = P L, the product every neighbour's force reads
/// (internal_force). A particle without a usable F carries no internal stress. `n`: the pass's
/// particle count; the matrices are written once each on every path, at the end, by
/// exec::store_coalesced (on the GPU a warp's 3x3 fields go out as whole sectors).
template <int D, class Model>
GEOSPH_HD void constitutive_update(Index i, const TLState<D>& s, const MaterialTable<Model>& mt, Index n) {
  const Mat<D> F_new = s.F_next[i];
  Mat<D> F_old_inv, F_new_inv;
  invert_small<D>(s.F[i], F_old_inv);
  const Real J = invert_small<D>(F_new, F_new_inv);
  // What the pass writes; by default a particle keeps its F and B_e and carries no stress.
  Mat<D> F_out = s.F[i], Be_out = s.Be[i], tau_out = Mat<D>::Zero(), P_out = Mat<D>::Zero(), PL_out = Mat<D>::Zero();
  // An uncorrected TL gradient over a few neighbours is not a deformation gradient (a particle
  // left with one or two joined neighbours is about to detach): such a particle carries no
  // internal stress rather than a meaningless one. Contact still uses the L = I fallback.
  if (s.damage[i] < 1 && J > 0 && s.corrected[i] == 1 && !s.kinematic[i]) {
    const Mat<D> dF = F_new * F_old_inv;
    const Mat<D> Be_trial = dF * Be_out * dF.transpose();
    const Model& model = mt.model[s.material[i]];
    StressUpdate<D> u;
    if constexpr (D == 2)
      u = stress_update(model, Be_trial, s.Be_zz[i], s.eps_p[i]);  // plane strain: F_zz = 1
    else
      u = stress_update(model, Be_trial, s.eps_p[i]);
    F_out = F_new;
    Be_out = u.Be;
    tau_out = u.tau;
    s.eps_p[i] = u.eps_p;
    if constexpr (D == 2) {
      s.Be_zz[i] = u.Be_zz;
      s.tau_zz[i] = u.tau_zz;
    }
    // Nominal stress relative to the ambient pressure p_a: P = (tau + p_a J I) F^-T (the
    // Kirchhoff form of sigma + p_a I). tau keeps the true stress.
    const Real p_a = mt.ambient_pressure[s.material[i]];
    P_out = (u.tau + p_a * J * Mat<D>::Identity()) * F_new_inv.transpose();
    PL_out = P_out * s.L[i];
  } else {
    // Detached (D = 1), a rigid tool particle, or no measurable deformation (ill-conditioned T
    // moments): a particle without intact T neighbours
    // (isolated, or its neighbours all detached) or one whose F collapsed (J <= 0). It carries no
    // internal stress; F and B_e keep their last values (output, and a later recovery of J).
    // A rigid tool's F is the gradient of its motion (a rotation and translation; it carries no
    // stress): kept so that its T moment can be pushed forward in contact_update. L stays the T
    // set's correction (tl_gather keeps it with the set; I where the moments failed).
    if (s.kinematic[i] == tool && s.corrected[i] == 1 && J > 0) F_out = F_new;
    s.corrected[i] = (s.damage[i] >= 1 || s.kinematic[i]) ? -1 : 0;
    if constexpr (D == 2) s.tau_zz[i] = 0;
  }
  exec::store_coalesced(s.F, i, n, F_out);
  exec::store_coalesced(s.Be, i, n, Be_out);
  exec::store_coalesced(s.tau, i, n, tau_out);
  exec::store_coalesced(s.P, i, n, P_out);
  // (component-major on the GPU: these plain stores are whole sectors already)
  s.PL.store(i, PL_out);
  if (s.F_copy) s.F_pair.store(i, F_out);
}

/// The T moment of particle i pushed to the current configuration, F^-T M_T F^T, so that it can be
/// added to the U moment (current positions): M_T = sum_j V0_j gradW0_ij (x) X_ji is built once
/// from reference positions (tl_gather), and with x_ji = F X_ji and grad_x W = F^-T grad_X W over
/// the same reference volumes V0 that the U moment uses, its current form is F^-T M_T F^T. Without
/// the push the sum mixed two frames: a body rotated by Q in contact got a different contact
/// correction than the same scene rotated as a whole (test ContactObjectivity.ContactOfARotatedBodyIsObjective;
/// review item 1). A particle without a current F (detached: M_T = 0 anyway; a failed correction:
/// its last F) uses the F it has; a tool's F is its rigid motion's (constitutive_update).
template <int D>
GEOSPH_HD Mat<D> current_T_moment(Index i, const TLState<D>& s) {
  const Mat<D> F = s.F[i];
  Mat<D> F_inv;
  if (!(invert_small<D>(F, F_inv) > 0)) return s.M_T[i];
  return F_inv.transpose() * s.M_T[i] * F.transpose();
}

/// Whether particle i has a contact pair in its U row (a walk that stops at the first).
template <int D>
GEOSPH_HD bool has_contact_pair(Index i, const Row<D>& urow, const ContactPair<D>& cp) {
  for (Index k = urow.begin; k < urow.end; ++k)
    if (cp(i, urow.nb[k])) return true;
  return false;
}

/// Stress pass, part 3 of 3 (the gather over the U row; only where the scene has contact): the
/// mixed correction Lc_i from the T moments kept by tl_gather and the U moments, then the
/// collision stress. `dt` drives the collision strain; `friction` limits its shear (off by default).
template <int D, class Model>
GEOSPH_HD void contact_update(Index i, const TLState<D>& s, const MaterialTable<Model>& mt, const ContactFriction& friction,
                              Real dt, Index n) {
  const ContactPair<D> cp = contact_pairs(s);
  const Row<D> urow{s.ul_neighbours.data(), s.ul_offsets[i], s.ul_offsets[i + 1], s.x, s.V0};
  // Lc_i is read only through i's contact pairs (contact_force, this pass's velocity gradient; the
  // pairs are symmetric), so a particle without one (the inside of an intact body: an empty U
  // row, most particles of a contact scene) takes I without its T moment's push-forward and
  // inversion (F and M_T, 144 bytes a particle a step, were read for nothing). The same Lc
  // wherever it is read; in the output, I where a particle has no contact pair.
  Mat<D> Lc = Mat<D>::Identity();
  if (has_contact_pair(i, urow, cp)) {
    correction_from_moment<D>(current_T_moment(i, s) + moment_matrix<D>(i, urow, s.w, cp), Lc);
    if (!correction_is_bounded<D>(Lc, Real(3))) Lc = Mat<D>::Identity();
  }
  // What the pass writes, once each at the end (exec::store_coalesced, as constitutive_update:
  // on the GPU a warp's matrices go out as whole sectors; `n` is the pass's particle count): by
  // default, not touching, no collision strain and no collision stress. (Measured on the H200:
  // the staging's registers cost the pass 0.13 ms at one block an SM; at two, the launch's hint
  // GEOSPH_MIN_BLOCKS_CONTACT, it is 0.08 ms faster than the plain stores were without a hint.
  // Plain stores with the hint are a variant still to time, docs/performance.md.)
  Mat<D> Bc_out = Mat<D>::Identity(), tau_c_out = Mat<D>::Zero();
  Real Bc_zz_out = 1;
  if (s.kinematic[i] == membrane) {
    // Its collision stress is prescribed (-p0 I): kept as it is.
    Bc_out = s.Bc[i];
    tau_c_out = s.tau_c[i];
    if constexpr (D == 2) Bc_zz_out = s.Bc_zz[i];
  } else {
    // The collision strain of a particle is driven by the bodies it meets, not by membrane
    // ghosts: a ghost copies a sample velocity, and that copy must not strain the sample's contact.
    const SampleContactPair<D> scp{cp, s.kinematic};
    // Touching: some contact neighbour within the touch distance. With friction by pair, every
    // touching neighbour's body is looked at: the particle takes the smallest coefficient (friction.hpp).
    bool touching = false;
    Real mu = friction.mu_default;
    bool first = true;
    const Real touch2 = s.touch_distance * s.touch_distance;
    for (Index k = urow.begin; k < urow.end && (friction.by_pair || !touching); ++k) {
      const Index j = urow.nb[k];
      if (!(scp(i, j) && (s.x[i] - s.x[j]).squaredNorm() < touch2)) continue;
      touching = true;
      if (friction.by_pair) {
        const Real m = friction.mu(s.body[i], s.body[j]);
        mu = first ? m : ContactFriction::slipperier(mu, m);
        first = false;
      }
    }
    if (touching) {
      const Mat<D> grad_v = vector_gradient<D>(i, urow, s.v, Lc, s.w, scp);
      const Real Bc_zz = D == 2 ? s.Bc_zz[i] : Real(1);
      CollisionUpdate<D> c;
      const Index k = s.material[i];
      if (s.contact_yield && s.kinematic[i] == deformable) {
        // Contact yield (collision_stress.hpp): the material's return at the particle's plastic
        // strain (softening: debris of a softened material is at its residual strength), then
        // the contact friction's (two returns in turn: admissible for the second, not the
        // closest point of the intersection).
        const Model& model = mt.model[k];
        const Real eps_p = s.eps_p[i];
        c = collision_stress_update<D>(s.Bc[i], Bc_zz, grad_v, dt, s.el(i),
                                       [&](const Vec3& e) { return friction(k, mu, Vec3(model(e, eps_p).eps_e)); });
      } else if (mu >= 0) {
        c = collision_stress_update<D>(s.Bc[i], Bc_zz, grad_v, dt, s.el(i), [&](const Vec3& e) { return friction(k, mu, e); });
      } else {
        c = collision_stress_update<D>(s.Bc[i], Bc_zz, grad_v, dt, s.el(i));
      }
      Bc_out = c.Bc;
      Bc_zz_out = c.Bc_zz;
      tau_c_out = c.tau_c;
    }
  }
  exec::store_coalesced(s.Lc, i, n, Lc);
  exec::store_coalesced(s.Bc, i, n, Bc_out);
  exec::store_coalesced(s.tau_c, i, n, tau_c_out);
  if constexpr (D == 2) s.Bc_zz[i] = Bc_zz_out;
  (void)Bc_zz_out;
}

/// Damage from the accumulated plastic strain, D = min(1, eps_p / eps_limit) (seed §4.2). A
/// pass of its own after the stress pass: its gathers read the damage of neighbours to
/// decide which pairs are joined, so nothing may change it while they run.
///
/// A particle that detaches in this pass takes its elastic state, less its tension, as its
/// contact state (contact_state_at_detachment), so the compression it carried goes on through
/// the collision stress: without it each detachment released the whole stress at once and the
/// release ran through the band as a wave (docs/solid.md "Detachment keeps the compression").
template <int D>
GEOSPH_HD void update_damage(Index i, const TLState<D>& s) {
  const Real limit = s.mats.eps_limit[s.material[i]];
  if (!(limit > 0 && s.kinematic[i] == deformable)) return;
  const Real before = s.damage[i];
  if (before >= 1) return;  // detachment is for good (a fragment's eps_p may be below the limit)
  // With detach_fragments, a particle the TL does not describe detaches: a fragment
  // (is_fragment), an ill-conditioned T set (an isolated particle, a line) or a collapsed F;
  // the stress pass left each of them uncorrected (corrected = 0) and without stress.
  const bool undescribed = s.detach_fragments && s.corrected[i] == 0;
  s.damage[i] = s.eps_p[i] >= limit || undescribed ? Real(1) : s.eps_p[i] / limit;
  if (s.detachment_keeps_stress && s.contact && before < 1 && s.damage[i] >= 1) {
    const CollisionUpdate<D> c = contact_state_at_detachment<D>(s.Be[i], D == 2 ? s.Be_zz[i] : Real(1), s.el(i));
    s.Bc[i] = c.Bc;
    if constexpr (D == 2) s.Bc_zz[i] = c.Bc_zz;
    s.tau_c[i] = c.tau_c;
  }
}

/// A membrane ghost moves with the velocity of the closest sample (deformable) particle among
/// its U neighbours (seed §5.2); without one in reach it keeps its velocity. Reads only
/// deformable particles' velocities and writes only ghosts', so the pass has no race.
template <int D>
GEOSPH_HD void follow_sample(Index i, const TLState<D>& s, exec::View<Vec<D>> v) {
  if (s.kinematic[i] != membrane || !s.contact) return;
  Real best = Real(INFINITY);
  Index nearest = -1;
  for (Index k = s.ul_offsets[i]; k < s.ul_offsets[i + 1]; ++k) {
    const Index j = s.ul_neighbours[k];
    if (s.kinematic[j] != deformable) continue;
    const Real r2 = (s.x[j] - s.x[i]).squaredNorm();
    if (r2 < best) {
      best = r2;
      nearest = j;
    }
  }
  if (nearest >= 0) v[i] = v[nearest];
}

/// The collision stress that enters particle i's contact force: tau_c, relative to the ambient
/// pressure for a detached deformable particle (internal_force).
template <int D>
GEOSPH_HD Mat<D> contact_stress_relative(Index i, const TLState<D>& s) {
  if (s.kinematic[i] != deformable || s.damage[i] < 1) return s.tau_c[i];
  return s.tau_c[i] + s.mats.ambient_pressure[s.material[i]] * Mat<D>::Identity();
}

/// Monaghan's artificial viscosity on the joined T pairs (optional; off by default): alpha for the
/// linear (bulk) term, beta for the quadratic (shock) term, h the smoothing length (the spacing).
struct ArtificialViscosity {
  Real alpha = 0, beta = 0, h = 0;
  bool on() const { return alpha > 0 || beta > 0; }
};

/// The viscous force on i from its pair with j (Monaghan 1992, as TLSPH codes use it: LAMMPS
/// smd/tlsph's Q1, Q2): for an approaching pair (v_ij . x_ij < 0), with mu = h v_ij . x_ij /
/// (|x_ij|^2 + 0.01 h^2), Pi = (-alpha c mu + beta mu^2) / rho and f_i = -m_i m_j Pi gradW(x_ij):
/// central and equal and opposite, so momentum and angular momentum are kept, and zero under
/// any rigid motion (v_ij . x_ij = 0). c and rho are the pair's mean P-wave speed and reference
/// density (small-strain values: the term damps, it measures nothing).
template <int D>
GEOSPH_HD Vec<D> viscous_pair_force(Index i, Index j, const TLState<D>& s, const ArtificialViscosity& av) {
  const Vec<D> x_ij = s.x[i] - s.x[j];
  const Real vx = (s.v[i] - s.v[j]).dot(x_ij);
  if (!(vx < 0)) return Vec<D>::Zero();
  const Real r2 = x_ij.squaredNorm();
  const Real mu = av.h * vx / (r2 + Real(0.01) * av.h * av.h);
  const Real rho_i = s.m[i] / s.V0[i], rho_j = s.m[j] / s.V0[j];
  const Real c = Real(0.5) * (std::sqrt(s.el(i).p_modulus() / rho_i) + std::sqrt(s.el(j).p_modulus() / rho_j));
  const Real Pi = (-av.alpha * c * mu + av.beta * mu * mu) / (Real(0.5) * (rho_i + rho_j));
  return -s.m[i] * s.m[j] * Pi * s.w.gradient(x_ij);
}

/// (A + B) v, in scalars: in the pair loop Eigen formed A + B (and the scaled matrix) through
/// the stack, and the reloads stalled on store-to-load forwards (perf annotate). The sum is
/// symmetric in A and B to the last bit, as the pair force needs.
template <int D>
GEOSPH_HD Vec<D> sum_times(const Mat<D>& A, const Mat<D>& B, const Vec<D>& v) {
  Vec<D> r;
  for (int a = 0; a < D; ++a) {
    Real t = 0;
    for (int b = 0; b < D; ++b) t += (A(a, b) + B(a, b)) * v(b);
    r(a) = t;
  }
  return r;
}

/// What the TL pair force reads of particle i, loaded once for its whole row (tl_pair_force).
template <int D>
struct TLPairSide {
  Index i;
  Vec<D> X, x;
  Mat<D> PL;
  bool current;
  Real E, V0;
  GEOSPH_HD TLPairSide(Index i_, const TLState<D>& s)
      : i(i_), X(s.X_pair[i_]), x(s.x_pair[i_]), PL(s.PL[i_]), current(s.corrected[i_] == 1), E(s.mats.E[s.material[i_]]),
        V0(s.V0[i_]) {}
};

/// The force on particle i from its joined T pair with j: the TL internal force
/// V0_i V0_j (P_i L_i + P_j L_j) gradW0_ij, the hourglass force of strength `hourglass`
/// (Ganzenmüller, CMAME 286, 2015, eq. 23; E the Young's modulus) and, when `Viscous`, the
/// artificial viscosity. Every term is antisymmetric in (i, j): the force on j from the same
/// pair is its negative, to the last bit (what the host's pairs-once pass relies on; the pair's
/// weights are, entry_weights). Zero for a pair no longer joined. k: the pair's entry in i's T row.
template <int D, bool Viscous = false>
GEOSPH_HD Vec<D> tl_pair_force(const TLPairSide<D>& a, Index k, Index j, const TLState<D>& s, Real hourglass,
                               const ArtificialViscosity& av = {}) {
  const Index i = a.i;
  // Whether the pair is joined is applied at the end (a select, not a branch here): the loads of
  // j's data then go out together with damage[j]'s instead of after it (the GPU's force pass
  // spent 10% of its stall samples on this load, ncu source counters, docs/performance.md).
  const bool joined = Intact{s.damage}(i, j);
  const Vec<D> X_ij = s.X_pair[j] - a.X;  // reference separation, from i to j
  const PairWeights pw = entry_weights<D>(k, j, X_ij, a.E, s);
  const Vec<D> gradW = pw.gradient_factor * X_ij;  // d W(|X_i - X_j|) / d X_i (zero if X_i = X_j)
  const Real VV = a.V0 * s.V0[j];
  Vec<D> f = sum_times<D>(a.PL, s.PL[j], VV * gradW);
  if constexpr (Viscous) f += viscous_pair_force<D>(i, j, s, av);
  if (hourglass > 0) {
    // Error of the separation the two deformation gradients predict against the actual one,
    // projected on the pair: a zero-energy mode shows as a nonzero error. Only a current F
    // predicts: a particle whose correction failed keeps its last F (constitutive_update),
    // which would pull the pair towards an old configuration, so the pair then uses the other
    // side's F for both, and no term when neither is current (the same from either side: the
    // pair force stays equal and opposite).
    const bool current_j = s.corrected[j] == 1;
    const Vec<D> x_ij = s.x_pair[j] - a.x;
    const Real r2 = x_ij.squaredNorm();
    if (r2 > 0 && (a.current || current_j)) {
      const Vec<D> e = x_ij * (1 / std::sqrt(r2));
      // (F_i + F_j) X_ij, or twice the current one's. The choice is made on the index, not
      // between a register copy and memory: a reference that chose between the row's copy a.F
      // and s.F[j] put that copy in local memory on the GPU (a 416-byte stack frame; the force
      // pass took 1.15 ms against 0.98).
      const Index a_F = a.current ? i : j, b_F = current_j ? j : i;
      const Real delta = (sum_times<D>(s.F_pair[a_F], s.F_pair[b_F], X_ij) - 2 * x_ij).dot(e);
      // h = W(R) E_ij / R^2, E_ij the pair's mean modulus (pairs across strata).
      f -= (Real(0.5) * hourglass * VV * pw.hourglass_weight * delta) * e;
    }
  }
  return joined ? f : Vec<D>::Zero();
}

/// The UL contact force on particle i, sum_j V0_i V0_j (A_i + A_j) gradW_ij over its contact
/// pairs (zero without contact).
template <int D>
GEOSPH_HD Vec<D> contact_force(Index i, const TLState<D>& s) {
  Vec<D> f = Vec<D>::Zero();
  if (!s.contact) return f;
  // An empty U row (the inside of an intact body: most particles of a contact scene) has no
  // contact force: its own stress A_i is not even read (72 + 72 bytes a particle a step).
  if (s.ul_offsets[i] == s.ul_offsets[i + 1]) return f;
  const ContactPair<D> cp = contact_pairs(s);
  const Vec<D> xi = s.x[i];
  // Detached particles of a material with an ambient pressure carry their contact stress
  // relative to it, A = (tau_c + p_a I) Lc, as intact ones carry P relative to it: the medium's
  // pressure then presses debris at the outside back onto the sample (triaxial C4), and two
  // debris particles at -p_a I are in equilibrium. Intact particles and tools keep the absolute
  // tau_c: a platen carries the deviator only, as for intact faces, and an intact particle beside
  // debris feels the debris' stress relative to p_a, the same as through the T pair it lost.
  // The pair force sums each particle's own A, so it stays equal and opposite.
  const Mat<D> A_i = contact_stress_relative(i, s) * s.Lc[i];
  for (Index k = s.ul_offsets[i]; k < s.ul_offsets[i + 1]; ++k) {
    const Index j = s.ul_neighbours[k];
    if (!cp(i, j)) continue;
    // A membrane ghost's prescribed stress stands for both sides of the pair.
    const Mat<D> Ti = s.kinematic[j] == membrane ? Mat<D>(s.tau_c[j] * s.Lc[i]) : A_i;
    f += s.V0[i] * s.V0[j] * (Ti + contact_stress_relative(j, s) * s.Lc[j]) * s.w.gradient(xi - s.x[j]);
  }
  return f;
}

/// Force on particle i: its T row's pair forces (tl_pair_force) and its contact force, gathered
/// from i's side (every pair computed from both of its sides: no two threads write one particle;
/// the GPU's pass, and the host's on ranks). The host's pairs-once pass sums the same pair forces.
template <int D, bool Viscous = false>
GEOSPH_HD Vec<D> internal_force(Index i, const TLState<D>& s, Real hourglass, const ArtificialViscosity& av = {}) {
  Vec<D> f = Vec<D>::Zero();
  const TLPairSide<D> side(i, s);
  for (Index k = s.offsets[i]; k < s.offsets[i + 1]; ++k)
    f += tl_pair_force<D, Viscous>(side, k, s.neighbours[k], s, hourglass, av);
  return f + contact_force<D>(i, s);
}

/// Elastic energy stored in particle i, V0_i psi(B_e) (hencky_energy; probes). Deformable
/// particles with a TL description only: a detached or uncorrected particle carries no stress.
template <int D>
GEOSPH_HD Real stored_energy(Index i, const TLState<D>& s) {
  if (s.kinematic[i] != deformable || s.corrected[i] != 1) return 0;
  PrincipalState<D> ps;
  if constexpr (D == 2)
    ps = principal_state(Mat<2>(s.Be[i]), s.Be_zz[i]);
  else
    ps = principal_state(Mat<3>(s.Be[i]));
  return s.V0[i] * hencky_energy(ps.eps, s.el(i));
}

/// The pressures of the surface loads (field `surface_load`: the load a particle belongs to, or
/// -1), one per load, captured by value by the load pass.
struct SurfacePressures {
  static constexpr int capacity = 16;
  Real p[capacity] = {};
};

/// J F^-T L of a particle whose TL describes it, else zero: the factor a uniform Cauchy pressure
/// contributes to the TL pair force (Nanson: J F^-T dA is the deformed area vector).
template <int D>
GEOSPH_HD Mat<D> nanson_correction(Index i, const TLState<D>& s) {
  if (s.corrected[i] != 1) return Mat<D>::Zero();
  Mat<D> F_inv;
  const Real J = invert_small<D>(s.F[i], F_inv);
  return J * F_inv.transpose() * s.L[i];
}

/// Force of a surface pressure p (compression positive) on particle i, in the current
/// configuration: f_i = p sum_j V0_i V0_j (C_i + C_j) gradW0_ij, C = J F^-T L (nanson_correction),
/// over the joined T pairs. It is the term the ambient pressure adds to the internal force
/// (P relative to -p_a I, constitutive_update), applied to the particles of one region only: the
/// pair sums cancel inside a body and leave the traction -p n da on its deformed free surface,
/// so a load acts where the region meets the surface (its particles within a kernel radius of
/// it), normal to the surface as it deforms (a follower load). With the region the whole body
/// this equals the ambient pressure to round-off (test SolidLoads.SurfacePressureOnTheWholeBodyIsTheAmbientPressure).
template <int D>
GEOSPH_HD Vec<D> surface_pressure_force(Index i, const TLState<D>& s, Real p) {
  Vec<D> f = Vec<D>::Zero();
  const Intact intact{s.damage};
  const Mat<D> Ci = nanson_correction(i, s);
  const Vec<D> Xi = s.X[i];
  for (Index k = s.offsets[i]; k < s.offsets[i + 1]; ++k) {
    const Index j = s.neighbours[k];
    if (!intact(i, j)) continue;
    const Vec<D> X_ij = s.X[j] - Xi;
    const Real R2 = X_ij.squaredNorm();
    if (R2 <= 0) continue;
    const Real R = std::sqrt(R2);
    const Vec<D> gradW = (-s.w.derivative(R) / R) * X_ij;  // d W(|X_i - X_j|) / d X_i, as internal_force
    f += s.V0[i] * s.V0[j] * (Ci + nanson_correction(j, s)) * gradW;
  }
  return p * f;
}

}  // namespace geosph::solid
