#pragma once
// Assembly of the particle Poisson system  div(kappa grad p) = f  (docs/linalg.md "Operator").
//
// Morris-type symmetric SPH Laplacian with variable coefficient kappa:
//   (div kappa grad p)_i ~ L_i(p) = sum_j V_j (kappa_i + kappa_j) (x_ij . grad_i W_ij) / (r_ij^2 + eta^2) (p_i - p_j)
// with x_ij = x_i - x_j, r_ij = |x_ij|, eta = eta_factor * h. x_ij . grad_i W_ij = r W'(r) <= 0, so
// the pair weight F_ij = -r W'(r) / (r^2 + eta^2) >= 0 and L_i(p) = -sum_j V_j (kappa_i+kappa_j) F_ij (p_i - p_j).
// The solver gets the *negative* Laplacian scaled by V_i, which is symmetric positive (semi)definite:
//   A p = b,  A_ij = -c_ij (j != i),  A_ii = sum_j c_ij,  c_ij = n_ij V_i V_j (kappa_i + kappa_j) F_ij = c_ji,
//   b_i = -V_i f_i + sum_{j Dirichlet} c_ij g_j,
// where n_ij is the normalisation of the chosen LaplacianForm. Every particle is one unknown:
//   interior  : the row above;
//   dirichlet : p_i = g_i. The row is decoupled (A_ii = sum_j c_ij, or 1 without neighbours;
//               b_i = A_ii g_i) and its column is eliminated from the other rows (g_j moves to
//               their right-hand side), so A stays symmetric and the solution holds g_i there;
//   exchange  : an unknown row may also exchange with an outside at 0 (LaplacianInputs::exchange):
//               A_ii += V_i E_i, b unchanged;
//   neumann   : treated like interior. The sum runs over the particles that exist, so no flux
//               leaves through a wall: the natural (zero normal flux) condition. A prescribed
//               nonzero flux would enter through f.
// A is SPD when every connected set of particles contains a Dirichlet particle.
#include <cstdint>

#include "geosph/core/exec/memory.hpp"
#include "geosph/core/kernel/cubic_spline.hpp"
#include "geosph/core/neighbours/neighbour_list.hpp"
#include "geosph/linalg/csr.hpp"

namespace geosph::linalg {

enum class BoundaryKind : Index { interior = 0, dirichlet = 1, neumann = 2 };

/// How the pair weights are normalised (n_ij above). See docs/linalg.md for what each achieves.
enum class LaplacianForm {
  /// n_ij = 1: Morris et al. (1997). Not consistent at h_inf = 1.99 d even on a lattice: its
  /// lattice sum differs from the continuous integral, so the discrete operator approximates
  /// c * Laplacian with c != 1 (c = 1 / lattice_factor below).
  morris,
  /// n_ij = 1 / m_lat, m_lat the second moment (1/D) sum_k V F(r_k) r_k^2 of the operator on the
  /// ideal lattice of the given spacing (1 for the continuous integral). Second order on lattices,
  /// interior and natural-Neumann walls alike. The default.
  morris_lattice_normalised,
  /// n_ij = 2 / (m_i + m_j), m_i the same second moment over particle i's actual neighbours.
  /// Adapts to local disorder; wrong next to walls (a truncated support has a smaller m_i), so
  /// use it only where every unknown has a full support (Dirichlet frames).
  morris_local_normalised,
};

const char* to_string(LaplacianForm f);
LaplacianForm parse_laplacian_form(const std::string& name);  // throws std::invalid_argument

template <int D>
struct LaplacianInputs {
  exec::View<const Vec<D>> x;                // positions
  exec::View<const Real> volume;             // V_i
  exec::View<const Real> kappa;              // kappa_i (e.g. 1 / rho_i)
  exec::View<const Index> kind;              // BoundaryKind per particle
  exec::View<const Real> dirichlet_value;    // g_i (read only where kind == dirichlet)
  /// Optional (empty: none), one entry per particle: E_i >= 0, an exchange of unknown row i with an
  /// outside held at 0, the row's equation L_i(p) - E_i p_i = f_i (A_ii += V_i E_i, so A stays
  /// SPD and a component with such a row is not floating). The pore water's impermeable faces
  /// (fluid/uwp.hpp, "impermeable faces"). Ignored on Dirichlet rows.
  exec::View<const Real> exchange;
  const nbr::NeighbourList* neighbours = nullptr;  // symmetric CSR list (e.g. the UL list)
  CubicSpline<D> kernel;
  Real eta_factor = Real(0.1);               // eta = eta_factor * h, eta^2 = 0.01 h^2 (Morris)
  LaplacianForm form = LaplacianForm::morris_lattice_normalised;
  Real spacing = 0;                          // lattice spacing d for morris_lattice_normalised
};

/// The assembled system: A, the Dirichlet lift and the source scale (b = -scale * f + lift).
struct PoissonSystem {
  CsrMatrix A;
  exec::Array<Real> lift;          // sum_{j Dirichlet} c_ij g_j, or A_ii g_i on Dirichlet rows
  exec::Array<Real> source_scale;  // V_i on unknown rows, 0 on Dirichlet rows
  exec::Array<Real> moment;        // m_i (morris_local_normalised only)
  exec::Array<Index> row_hash;     // row-pattern hashes of the last assembly (change detection)
  exec::Array<Index> hash_scratch, flags;  // scratch of the assembly (kept: no allocation per step)
  bool hash_valid = false;
  Real lattice_factor = 1;         // m_lat used (morris_lattice_normalised), else 1
  Index dirichlet_rows = 0;
  std::size_t bytes() const {
    return A.bytes() + exec::bytes_of(lift) + exec::bytes_of(source_scale) + exec::bytes_of(moment) + exec::bytes_of(row_hash) +
           exec::bytes_of(hash_scratch) + exec::bytes_of(flags);
  }
};

/// m_lat of the ideal lattice (square/cubic) of spacing d: (1/D) sum_{k != 0} d^D F(|k| d) |k|^2 d^2.
template <int D>
Real lattice_second_moment(const CubicSpline<D>& w, Real spacing, Real eta_factor);

/// Assembles A, lift and source_scale on `Space` (arrays in Space's memory: device arrays in the
/// CUDA build). Rows count first, then an exclusive scan, then the fill; no host round trip.
/// Reuses the arrays of `out` when they are large enough; bumps A.revision, and A.structure_revision
/// when the pattern changed.
template <int D, class Space>
void assemble_laplacian(Space, const LaplacianInputs<D>& in, PoissonSystem& out);

/// b = -source_scale * f + lift, on Space.
template <class Space>
void build_rhs(Space, const PoissonSystem& sys, exec::View<const Real> f, exec::View<Real> b);

}  // namespace geosph::linalg
