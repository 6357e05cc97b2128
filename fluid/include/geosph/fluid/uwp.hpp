#pragma once
// Pointwise physics of the u–w–p pore water (method.md §6, after Morikawa & Asai 2022), one
// particle at a time. No loops over particles and no memory management: the drivers in
// fluid/src call these from exec::for_each on every backend; the unit tests call them directly.
//
// Unknowns carried on the soil particles: porosity n, water velocity v_w, pressure p. The skeleton
// velocity v is the solid's. Grains and water are incompressible. Per particle (all divided by the
// phase densities, per unit volume of the phase):
//
//   solid  (1-n) rho_s (v^{n+1} - v*)   / dt = -(1-n) grad p + R^{n+1}
//   water     n  rho_w (v_w^{n+1} - v_w*) / dt = -  n   grad p - R^{n+1},   R = n^2 rho_w g / k (v_w - v)
//
// with v* = v^n + dt (g + div sigma' / ((1-n) rho_s)) (the solid's kick) and v_w* from
// water_predictor. Solving the 2x2 system per particle gives the corrector (`correct`), with
//
//   a = dt n^2 rho_w g / ((1-n) rho_s k),   b = dt n g / k           (drag_coefficients)
//
// and the continuity condition div((1-n) v^{n+1} + n v_w^{n+1}) = 0 gives the PPE
//
//   div( K grad p ) = div q*,   q* = ((1-n+b) v* + (n+a) v_w*) / (1+a+b),   K = C / (1+a+b),
//   C = dt ((1-n+b)/rho_s + (n+a)/rho_w)
//
// which is method.md's  lap p = ((1-n+b)/C) div v* + ((n+a)/C) div v_w*  wherever n, a, b are
// uniform (multiply by (1+a+b)/C); the flux form keeps the mixture-flux balance across strata of
// different k or n (docs/fluid.md, "PPE in flux form").
#include "geosph/core/kernel/cubic_spline.hpp"
#include "geosph/core/math/scalar.hpp"
#include "geosph/core/math/time_table.hpp"
#include "geosph/core/types.hpp"

namespace geosph::fluid {

/// The implicit-drag coefficients of one particle for one step (method.md §6).
struct DragCoefficients {
  Real a = 0;  // dt n^2 rho_w g / ((1-n) rho_s k): drag on the skeleton, per its inertia
  Real b = 0;  // dt n g / k: drag on the water, per its inertia
  Real C = 0;  // dt ((1-n+b)/rho_s + (n+a)/rho_w): the PPE's coefficient of lap p
  Real K = 0;  // C / (1+a+b): the PPE diffusivity in flux form, [s m^3 / kg]
  Real ws = 0; // (1-n+b)/(1+a+b): weight of v* in the mixture flux q*
  Real ww = 0; // (n+a)/(1+a+b): weight of v_w* in q*
};

/// a, b, C for porosity n, grain density rho_s, water density rho_w, hydraulic conductivity k
/// [m/s], the reference gravity g of the conductivity (9.81 m/s^2 whatever the scene's body
/// force) and the step dt. k = 0 (impermeable) is the limit a, b -> infinity with a/b fixed: the
/// phases move together, handled without dividing by zero.
GEOSPH_HD inline DragCoefficients drag_coefficients(Real n, Real rho_s, Real rho_w, Real k, Real g, Real dt) {
  DragCoefficients c;
  if (k > 0) {
    c.a = dt * n * n * rho_w * g / ((1 - n) * rho_s * k);
    c.b = dt * n * g / k;
    c.C = dt * ((1 - n + c.b) / rho_s + (n + c.a) / rho_w);
    const Real s = 1 / (1 + c.a + c.b);
    c.K = c.C * s;
    c.ws = (1 - n + c.b) * s;
    c.ww = (n + c.a) * s;
  } else {
    // a = beta b with beta = n rho_w / ((1-n) rho_s); b -> infinity.
    const Real beta = n * rho_w / ((1 - n) * rho_s);
    c.a = Real(INFINITY);
    c.b = Real(INFINITY);
    c.C = Real(INFINITY);
    c.K = dt * (1 / rho_s + beta / rho_w) / (1 + beta);
    c.ws = 1 / (1 + beta);
    c.ww = beta / (1 + beta);
  }
  return c;
}

/// Water predictor (method.md §6, drag not included): v_w* = v_w + dt (g - ((v_w - v) . grad) v_w).
/// grad_vw is the corrected gradient G_ab = d v_w,a / d x_b. **Decision:** the convective term uses
/// the water velocity relative to the particles (which move with the skeleton): the rate of v_w
/// seen on a particle is dv_w/dt + (v . grad) v_w, so the water's material acceleration needs
/// ((v_w - v) . grad) v_w. method.md writes (v . grad) v_w (docs/fluid.md).
template <int D>
GEOSPH_HD Vec<D> water_predictor(const Vec<D>& vw, const Vec<D>& v, const Mat<D>& grad_vw, const Vec<D>& g, Real dt) {
  return vw + dt * (g - grad_vw * (vw - v));
}

/// The predicted mixture volume flux whose divergence drives the PPE: q* = ws v* + ww v_w*.
template <int D>
GEOSPH_HD Vec<D> mixture_flux(const DragCoefficients& c, const Vec<D>& v_star, const Vec<D>& vw_star) {
  return c.ws * v_star + c.ww * vw_star;
}

template <int D>
struct Corrected {
  Vec<D> v, vw;
};

/// The corrector's weights s = 1/(1+a+b), a s, b s (k = 0: their limits, without NaN).
struct CorrectorWeights {
  Real s1 = 0, sa = 0, sb = 0;
};

GEOSPH_HD inline CorrectorWeights corrector_weights(const DragCoefficients& c, Real n, Real rho_s, Real rho_w) {
  CorrectorWeights w;
  if (c.b < Real(INFINITY)) {
    w.s1 = 1 / (1 + c.a + c.b);
    w.sa = c.a * w.s1;
    w.sb = c.b * w.s1;
  } else {
    const Real beta = n * rho_w / ((1 - n) * rho_s);  // a / b
    w.s1 = 0;
    w.sa = beta / (1 + beta);
    w.sb = 1 / (1 + beta);
  }
  return w;
}

/// The skeleton's part of the corrector, v^{n+1} = v_s - M_s grad p:
///   v_s = [(1+b) v* + a v_w*] / (1+a+b),   M_s = dt ((1+b)/rho_s + a/rho_w) / (1+a+b).
/// The mixture flux splits as q^{n+1} = v^{n+1} + w^{n+1} with the relative discharge
/// w = n (v_w - v); an impermeable face that moves with the skeleton passes v and holds w
/// (see the impermeable-face terms below).
template <int D>
struct SkeletonPart {
  Vec<D> v_s;
  Real M_s = 0;
};

template <int D>
GEOSPH_HD SkeletonPart<D> skeleton_part(const DragCoefficients& c, Real n, Real rho_s, Real rho_w, const Vec<D>& v_star,
                                        const Vec<D>& vw_star, Real dt) {
  const CorrectorWeights k = corrector_weights(c, n, rho_s, rho_w);
  return {(k.s1 + k.sb) * v_star + k.sa * vw_star, dt * ((k.s1 + k.sb) / rho_s + k.sa / rho_w)};
}

/// Corrector (method.md §6):
///   v^{n+1}   = [ (1+b) v* + a v_w* - dt ((1+b)/rho_s + a/rho_w) grad p ] / (1+a+b)
///   v_w^{n+1} = [ b v* + (1+a) v_w* - dt (b/rho_s + (1+a)/rho_w) grad p ] / (1+a+b)
/// Written with s = 1/(1+a+b) so that k = 0 (a = b = infinity) gives the common velocity
/// (b v* + a v_w*)/(a+b) - dt (b/rho_s + a/rho_w)/(a+b) grad p without NaN. The skeleton's line
/// is skeleton_part's.
template <int D>
GEOSPH_HD Corrected<D> correct(const DragCoefficients& c, Real n, Real rho_s, Real rho_w, const Vec<D>& v_star,
                               const Vec<D>& vw_star, const Vec<D>& grad_p, Real dt) {
  const CorrectorWeights k = corrector_weights(c, n, rho_s, rho_w);
  const SkeletonPart<D> sk = skeleton_part<D>(c, n, rho_s, rho_w, v_star, vw_star, dt);
  Corrected<D> r;
  r.v = sk.v_s - sk.M_s * grad_p;
  r.vw = k.sb * v_star + (k.s1 + k.sa) * vw_star - dt * (k.sb / rho_s + (k.s1 + k.sa) / rho_w) * grad_p;
  return r;
}

/// Explicit-drag update of the same step (for the stability comparison only): the drag from the
/// old relative velocity, R^n, added to the predictors with the same pressure gradient.
/// v^{n+1} = v* - dt grad p / rho_s + a (v_w^n - v^n),  v_w^{n+1} = v_w* - dt grad p / rho_w - b (v_w^n - v^n).
/// Its amplification of the relative velocity is 1 - a - b: unstable once a + b > 2.
template <int D>
GEOSPH_HD Corrected<D> correct_explicit_drag(const DragCoefficients& c, Real rho_s, Real rho_w, const Vec<D>& v_n,
                                             const Vec<D>& vw_n, const Vec<D>& v_star, const Vec<D>& vw_star,
                                             const Vec<D>& grad_p, Real dt) {
  Corrected<D> r;
  r.v = v_star - dt / rho_s * grad_p + c.a * (vw_n - v_n);
  r.vw = vw_star - dt / rho_w * grad_p - c.b * (vw_n - v_n);
  return r;
}

/// Porosity from the grain-mass balance along the skeleton: (1-n) J = (1-n0), J = det F. This is
/// the exact integral of Dn/Dt = (1-n) div v (method.md writes div((1-n) v), the same up to the
/// convective v . grad n of the Eulerian form); it has no time-integration drift. J <= 0
/// (collapsed particle) keeps n0.
GEOSPH_HD inline Real porosity_from_J(Real n0, Real J) {
  if (!(J > 0)) return n0;
  const Real n = 1 - (1 - n0) / J;
  return n < 0 ? Real(0) : (n > Real(0.999) ? Real(0.999) : n);
}

/// One explicit step of the rate form Dn/Dt = (1-n) div v (tests compare it with porosity_from_J).
GEOSPH_HD inline Real porosity_rate_step(Real n, Real div_v, Real dt) { return n + dt * (1 - n) * div_v; }

/// Mixture momentum change of one corrector step per unit volume:
/// (1-n) rho_s (v - v*) + n rho_w (v_w - v_w*); it must equal -dt grad p (the drag cancels).
template <int D>
GEOSPH_HD Vec<D> mixture_momentum_change(Real n, Real rho_s, Real rho_w, const Corrected<D>& c, const Vec<D>& v_star,
                                         const Vec<D>& vw_star) {
  return (1 - n) * rho_s * (c.v - v_star) + n * rho_w * (c.vw - vw_star);
}

// ---- the particle operators of the PPE ---------------------------------------------------------

/// Morris pair weight F(r) = -r W'(r) / (r^2 + eta^2) >= 0 (the same as linalg/laplacian_pair.hpp).
template <int D>
GEOSPH_HD Real morris_weight(const CubicSpline<D>& w, Real r2, Real eta2) {
  const Real r = math::detail::m_sqrt(r2);
  return -w.derivative(r) * r / (r2 + eta2);
}

/// Divergence of a vector field in the pair form of the Morris Laplacian, normalised by `norm`:
///   D_i(q) = norm sum_j V_j F_ij (q_i + q_j) . (x_j - x_i).
/// The Laplacian's pair flux is norm V_j F_ij (K_i + K_j)(p_j - p_i); for K grad p = q uniform
/// the two agree pair by pair, so a hydrostatic field solves the discrete PPE exactly at every
/// particle, those next to a wall (where both sums are truncated alike) included (docs/fluid.md).
/// On a full lattice with norm = 1/m_lat it is the divergence of a linear field.
template <int D>
GEOSPH_HD Real pair_divergence_term(const Vec<D>& xi, const Vec<D>& xj, const Vec<D>& qi, const Vec<D>& qj, Real Vj,
                                    const CubicSpline<D>& w, Real eta2) {
  const Vec<D> x_ji = xj - xi;
  return Vj * morris_weight<D>(w, x_ji.squaredNorm(), eta2) * (qi + qj).dot(x_ji);
}

/// Pressure gradient in the pair form that is the negative adjoint of `pair_divergence_term`
/// (volume-weighted): G_i(p) = norm sum_j V_j F_ij (p_j - p_i) (x_j - x_i), one term here. Then
/// sum_i V_i u_i . G_i(p) = -sum_i V_i p_i D_i(u) for any u, so the pressure force does no work on a
/// flow the PPE's divergence sees as solenoidal. On a full lattice with norm = 1/m_lat it is exact
/// for linear p; on a truncated neighbourhood it is not corrected (no L). Used at the Dirichlet
/// particles (free surface, pressure zones), where the corrected gradient pumped energy into a
/// sloped free surface (docs/fluid.md, "Pressure force at Dirichlet particles").
template <int D>
GEOSPH_HD Vec<D> pair_gradient_term(const Vec<D>& xi, const Vec<D>& xj, Real pi, Real pj, Real Vj,
                                    const CubicSpline<D>& w, Real eta2) {
  const Vec<D> x_ji = xj - xi;
  return Vj * morris_weight<D>(w, x_ji.squaredNorm(), eta2) * (pj - pi) * x_ji;
}

/// One term of the pair form's moment matrix M_i = sum_j V_j F_ij x_ji x_ji^T: the pair gradient
/// of a linear field with gradient a is norm M_i a (= a on a full lattice with norm = 1/m_lat).
template <int D>
GEOSPH_HD Mat<D> pair_moment_term(const Vec<D>& xi, const Vec<D>& xj, Real Vj, const CubicSpline<D>& w, Real eta2) {
  const Vec<D> x_ji = xj - xi;
  return Vj * morris_weight<D>(w, x_ji.squaredNorm(), eta2) * (x_ji * x_ji.transpose());
}

/// The part of the hydrostatic gradient rho_w g that the pair gradient misses on a truncated
/// neighbourhood (a free-surface row): (I - norm M_i) rho_w g, with norm M_i from pair_moment_term.
/// Added at Dirichlet particles it makes the pair gradient exact for a hydrostatic p, while the
/// dynamic part of p still acts through the adjoint pair form (docs/fluid.md).
template <int D>
GEOSPH_HD Vec<D> missing_hydrostatic_gradient(const Mat<D>& normalised_moment, const Vec<D>& rho_w_g) {
  return (Mat<D>::Identity() - normalised_moment) * rho_w_g;
}

// ---- impermeable faces that move with the skeleton (docs/fluid.md, "Impermeable faces") -------
//
// The pair divergence and the Laplacian's pair form treat every truncated side of a neighbourhood
// as a rigid wall bonded to the mixture (q . n = 0 there). That is right at a support or a domain
// wall, and wrong at a face of the body itself that does not drain: loaded through such a face, a
// column was held by suction from the imaginary wall above (p -> -q) instead of carrying the load
// in its pore water (+q). At an impermeable face the water cannot cross relative to the grains,
// w . n = 0, but the face moves with the skeleton, whose flux through it is driven by the pressure
// difference to the outside (gauge 0; an applied load acts on the skeleton). With the truncation
// vector beta_i = norm sum_j V_j F_ij x_ji (0 inside a full support, pointing inward at a face),
// held components removed, the face row's continuity and pressure force become
//   D_i  = pair divergence of q*  - 2 v_s,i . beta_i          (the wall term kept for w only)
//   L_i(p) - E_i p_i,   E_i = 4 M_s,i |beta_i|^2            (exchange with the outside at 0)
//   G_i  = norm sum_j V_j F_ij (p_j - p_i) x_ji + 2 p_i beta_i (the adjoint of both: -G^T = D)
// so the PPE stays symmetric positive definite (E_i >= 0 adds to the diagonal).

/// One term of the truncation vector beta_i = norm sum_j V_j F_ij x_ji.
template <int D>
GEOSPH_HD Vec<D> truncation_term(const Vec<D>& xi, const Vec<D>& xj, Real Vj, const CubicSpline<D>& w, Real eta2) {
  const Vec<D> x_ji = xj - xi;
  return Vj * morris_weight<D>(w, x_ji.squaredNorm(), eta2) * x_ji;
}

/// The face row's correction of the pair divergence: -2 v_s . beta (beta with held components removed).
template <int D>
GEOSPH_HD Real face_source_correction(const Vec<D>& v_s, const Vec<D>& beta) {
  return -2 * v_s.dot(beta);
}

/// The face row's exchange coefficient with the outside: E = 4 M_s |beta|^2 >= 0.
template <int D>
GEOSPH_HD Real face_exchange(Real M_s, const Vec<D>& beta) {
  return 4 * M_s * beta.squaredNorm();
}

/// The face row's continuity also sees its skeleton move under the pair gradient G_pair p of the
/// corrector: + 2 M_s (G_pair p) . beta on the right-hand side (not symmetric in p: taken from the
/// latest p, fixed-point passes in the driver).
template <int D>
GEOSPH_HD Real face_gradient_term(Real M_s, const Vec<D>& pair_gradient, const Vec<D>& beta) {
  return 2 * M_s * pair_gradient.dot(beta);
}

/// The face row's pressure push toward the outside (gauge 0), added to its pair gradient: 2 p beta.
template <int D>
GEOSPH_HD Vec<D> face_pressure_push(Real p, const Vec<D>& beta) {
  return 2 * p * beta;
}

/// Zero the components whose bit is set in `mask`.
template <int D>
GEOSPH_HD void hold_components_mask(Vec<D>& u, Index mask) {
  for (int k = 0; k < D; ++k)
    if (mask >> k & 1) u[k] = 0;
}

// ---- free surface ------------------------------------------------------------------------------

/// Free-surface test by neighbour count: a particle with fewer than `fraction` of the full-lattice
/// neighbour count within the kernel radius is at the surface (p = 0). On a lattice at
/// h_inf = 1.99 d the full count is 8 (2D) / 26 (3D); a flat surface row has 5 / 17.
GEOSPH_HD inline bool surface_by_count(Index count, Index full_count, Real fraction) {
  return Real(count) < fraction * Real(full_count);
}

/// Divergence of position, div r_i = -sum_j V_j (x_i - x_j) . grad_i W_ij (D inside a full
/// support, smaller at a surface): one term of the sum.
template <int D>
GEOSPH_HD Real position_divergence_term(const Vec<D>& xi, const Vec<D>& xj, Real Vj, const CubicSpline<D>& w) {
  const Vec<D> r_ij = xi - xj;
  return -Vj * r_ij.dot(w.gradient(r_ij));
}

/// Free-surface test used by the driver: the kernel-weighted centre of the neighbourhood,
///   c_i = sum_j V_j W_ij (x_j - x_i) / sum_j V_j W_ij   (self included, every particle counted),
/// is 0 inside a full support and points away from a surface. Components held by an impermeable
/// wall (mask bits) are removed first, so a particle missing neighbours only because of a wall is
/// not at the surface, while a corner of wall and surface is. Surface if |c'| > threshold d
/// (a flat surface row at h_inf = 1.99 d gives 0.19 d in 2D).
template <int D>
GEOSPH_HD bool surface_by_shift(Vec<D> c, Index wall_mask, Real threshold_d) {
  hold_components_mask<D>(c, wall_mask);
  return c.squaredNorm() > threshold_d * threshold_d;
}

// ---- boundary conditions -----------------------------------------------------------------------

/// Impermeable wall, v_w . n = 0 along the axes: water-velocity components whose bit is set in
/// `mask` (bit k: component k) are held at zero.
template <int D>
GEOSPH_HD void hold_components(Vec<D>& u, Index mask) {
  hold_components_mask<D>(u, mask);
}

/// Impermeable wall of any orientation: removes the component along the unit normal nrm.
template <int D>
GEOSPH_HD Vec<D> remove_normal(const Vec<D>& u, const Vec<D>& nrm) {
  return u - u.dot(nrm) * nrm;
}

/// The pressure zones' time table (core/math/time_table.hpp).
using geosph::TimeTable;

/// A Dirichlet pressure zone: wet particles inside the box [lo, hi] hold p = table(t).
template <int D>
struct PressureZone {
  Vec<D> lo = Vec<D>::Zero(), hi = Vec<D>::Zero();
  TimeTable table;
  GEOSPH_HD bool contains(const Vec<D>& x) const {
    for (int k = 0; k < D; ++k)
      if (x[k] < lo[k] || x[k] > hi[k]) return false;
    return true;
  }
};

}  // namespace geosph::fluid
