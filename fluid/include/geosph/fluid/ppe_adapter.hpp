#pragma once
// The PPE solve behind one small interface, until linalg's PoissonSolver (issue 5) is usable:
// assembles the Morris-type Laplacian of div(K grad p) = f over the given CSR rows on the host
// with the Dirichlet rows eliminated (the operator of linalg/laplacian.hpp,
// morris_lattice_normalised), and solves it with Eigen's ConjugateGradient (incomplete Cholesky).
// Pointing this at linalg means: assemble_laplacian + build_rhs + PoissonSolver::solve.
#include <vector>

#include "geosph/core/kernel/cubic_spline.hpp"
#include "geosph/core/types.hpp"
#include "geosph/fluid/water.hpp"

namespace geosph::fluid {

/// Host views of one PPE. Rows: the CSR list (offsets, indices); a pair enters when both ends
/// have kind != 2. kind: 0 unknown, 1 Dirichlet (value), 2 not in the system (p = 0).
template <int D>
struct PpeHostProblem {
  Index n = 0;
  const Index* offsets = nullptr;
  const Index* indices = nullptr;
  const Vec<D>* x = nullptr;
  const Real* V = nullptr;
  const Real* K = nullptr;
  const Index* kind = nullptr;
  const Real* value = nullptr;
  const Real* f = nullptr;  // source, already in the operator's normalisation
  CubicSpline<D> w;
  Real eta2 = 0;
  Real norm = 1;  // n_ij = 1 / m_lat
};

/// Solves; p holds the warm start on entry and the solution on exit (Dirichlet values set,
/// kind 2 zero).
template <int D>
PpeReport solve_ppe_host(const PpeHostProblem<D>& prob, const PpeOptions& opts, Real* p);

/// m_lat = (1/D) sum_{k != 0} d^D F(|k| d) |k|^2 d^2 over the ideal lattice of spacing d.
template <int D>
Real lattice_second_moment(const CubicSpline<D>& w, Real spacing, Real eta2);

}  // namespace geosph::fluid
