// PoissonSolver front end (checks, timing, failure reports), the eigen-cg reference backend and
// the factory.
#include "geosph/linalg/poisson_solver.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "backends.hpp"

namespace geosph::linalg {

namespace {

std::string fmt_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string history_text(const std::vector<double>& h) {
  if (h.empty()) return "not recorded";
  std::ostringstream s;
  const std::size_t n = h.size();
  auto put = [&](std::size_t k) { s << (k ? ", " : "") << k << ": " << fmt_g(h[k]); };
  if (n <= 12) {
    for (std::size_t k = 0; k < n; ++k) put(k);
  } else {
    for (std::size_t k = 0; k < 6; ++k) put(k);
    s << ", ...";
    for (std::size_t k = n - 6; k < n; ++k) put(k);
  }
  return s.str();
}

}  // namespace

std::string SolveReport::summary() const {
  std::ostringstream s;
  s << backend << ": " << (converged ? "converged" : "FAILED (" + reason + ")") << " in " << iterations
    << " iterations, |r|/|b| = " << fmt_g(relative_residual()) << " (|r0| = " << fmt_g(initial_residual)
    << ", |b| = " << fmt_g(rhs_norm) << "; setup " << fmt_g(setup_seconds) << " s" << (setup_done ? "" : " (reused)")
    << ", solve " << fmt_g(solve_seconds) << " s)";
  return s.str();
}

void PoissonSolver::set_matrix(const CsrMatrix& A) {
  if (A.rows.ranks != 1 && !distributed())
    throw std::invalid_argument("geosph linalg: " + name() + " solves on one rank only; a matrix split over " +
                                std::to_string(A.rows.ranks) + " ranks needs petsc or hypre");
  rows_ = A.local_rows();
  bad_row_ = -1;
  // SPD needs a positive diagonal; checked here for host matrices on one rank (device ones and
  // split ones: the backend's PCG sees p.Ap <= 0 instead, on every rank alike; a rank refusing
  // alone would leave the others waiting in the solve).
  if (A.space() == exec::MemorySpace::host && A.rows.ranks == 1)
    for (Index i = 0; i < rows_ && bad_row_ < 0; ++i)
      for (Index k = A.offsets.host(i); k < A.offsets.host(i + 1); ++k)
        if (A.cols.host(k) == A.rows.first + i && !(A.values.host(k) > 0)) {
          bad_row_ = i;
          bad_value_ = A.values.host(k);
        }
  do_set_matrix(A);
  have_matrix_ = true;
  ++since_setup_;
  if (since_setup_ >= std::max(1, opts_.setup_interval)) need_setup_ = true;
}

SolveReport PoissonSolver::solve(const exec::Array<Real>& b, exec::Array<Real>& x) {
  SolveReport r;
  r.backend = name();
  if (!have_matrix_) throw std::logic_error("geosph linalg: " + name() + ": solve before set_matrix");
  if (b.size() != rows_ || x.size() != rows_)
    throw std::invalid_argument("geosph linalg: " + name() + ": b (" + std::to_string(b.size()) + ") and x (" +
                                std::to_string(x.size()) + ") must have one entry per matrix row (" +
                                std::to_string(rows_) + ")");
  using clock = std::chrono::steady_clock;
  if (bad_row_ >= 0) {
    r.reason = "the matrix is not positive definite: diagonal entry " + fmt_g(bad_value_) + " <= 0 in row " +
               std::to_string(bad_row_);
  } else {
    if (need_setup_) {
      const auto t0 = clock::now();
      do_setup();
      r.setup_seconds = std::chrono::duration<double>(clock::now() - t0).count();
      r.setup_done = true;
      need_setup_ = false;
      since_setup_ = 0;
    }
    const auto t0 = clock::now();
    do_solve(b, x, r);
    r.solve_seconds = std::chrono::duration<double>(clock::now() - t0).count();
    if (!std::isfinite(r.rhs_norm)) {
      r.converged = false;
      r.reason = "the right-hand side holds NaN or Inf";
    } else if (!std::isfinite(r.initial_residual)) {
      r.converged = false;
      r.reason = "the initial guess or the matrix holds NaN or Inf";
    } else if (!std::isfinite(r.final_residual)) {
      r.converged = false;
      if (r.reason.empty() || r.reason == "converged") r.reason = "NaN or Inf in the iterations";
    }
  }
  if (r.converged) r.reason = "converged";
  if (opts_.verbosity >= 1) std::fprintf(stderr, "geosph: PPE %s\n", r.summary().c_str());
  if (!r.converged && opts_.throw_on_failure) {
    std::ostringstream m;
    m << "geosph: the Poisson solve with '" << name() << "' failed: " << r.reason << " after " << r.iterations
      << " iterations; |r| = " << fmt_g(r.final_residual) << ", |b| = " << fmt_g(r.rhs_norm) << " (rtol "
      << fmt_g(opts_.rtol) << ", atol " << fmt_g(opts_.atol) << ", max " << opts_.max_iterations
      << " iterations); residual history: " << history_text(r.history);
    throw SolveError(m.str(), r);
  }
  return r;
}

// ---- eigen-cg: Eigen's ConjugateGradient with its diagonal preconditioner, on the host --------
namespace {

class EigenCG final : public PoissonSolver {
 public:
  using PoissonSolver::PoissonSolver;
  std::string name() const override { return "eigen-cg"; }

 protected:
  void do_set_matrix(const CsrMatrix& A) override {
    host_ = copy_to(A, exec::MemorySpace::host);
    const Index n = host_.rows.local;
    mat_ = Eigen::Map<const Eigen::SparseMatrix<Real, Eigen::RowMajor, GlobalIndex>>(
        n, n, Index(host_.nnz), host_.offsets.data(), host_.cols.data(), host_.values.data());
    // Eigen's solver keeps a view of mat_'s storage, which the assignment above may have moved:
    // re-bind every time (the diagonal preconditioner is cheap; setup_interval means nothing here).
    cg_.compute(mat_);
  }
  void do_setup() override {}
  void do_solve(const exec::Array<Real>& b, exec::Array<Real>& x, SolveReport& r) override {
    const Index n = rows_;
    exec::Array<Real> hb = exec::Array<Real>(exec::MemorySpace::host, n, "eigen-cg b");
    exec::Array<Real> hx = exec::Array<Real>(exec::MemorySpace::host, n, "eigen-cg x");
    exec::deep_copy(hb, b);
    exec::deep_copy(hx, x);
    Eigen::Map<const Eigen::Matrix<Real, Eigen::Dynamic, 1>> vb(hb.data(), n);
    Eigen::Map<Eigen::Matrix<Real, Eigen::Dynamic, 1>> vx(hx.data(), n);
    r.rhs_norm = vb.norm();
    r.initial_residual = (vb - mat_ * vx).norm();
    if (opts_.record_history) r.history.push_back(r.initial_residual);
    if (!std::isfinite(r.rhs_norm) || !std::isfinite(r.initial_residual)) return;
    const double tol = std::max(opts_.rtol, r.rhs_norm > 0 ? opts_.atol / r.rhs_norm : 0.0);
    cg_.setTolerance(Real(tol));
    cg_.setMaxIterations(opts_.max_iterations);
    Eigen::Matrix<Real, Eigen::Dynamic, 1> sol = cg_.solveWithGuess(vb, vx);
    vx = sol;
    r.iterations = int(cg_.iterations());
    r.final_residual = (vb - mat_ * vx).norm();
    if (opts_.record_history && r.iterations > 0) r.history.push_back(r.final_residual);  // Eigen keeps no history
    r.converged = cg_.info() == Eigen::Success && r.final_residual <= std::max(opts_.rtol * r.rhs_norm, opts_.atol) * 1.0001;
    if (!r.converged) r.reason = cg_.info() == Eigen::NoConvergence ? "no convergence within the iteration limit" : "Eigen CG failed";
    exec::deep_copy(x, hx);
  }

 private:
  CsrMatrix host_;
  Eigen::SparseMatrix<Real, Eigen::RowMajor, GlobalIndex> mat_;
  // Lower: the symmetric product reads one triangle, single-threaded (Lower|Upper takes Eigen's OpenMP
  // product path, which crawls on a busy 2-core machine).
  Eigen::ConjugateGradient<Eigen::SparseMatrix<Real, Eigen::RowMajor, GlobalIndex>, Eigen::Lower> cg_;
};

}  // namespace

std::vector<std::string> available_poisson_solvers() {
  std::vector<std::string> v;
#if defined(GEOSPH_LINALG_PETSC)
  v.push_back("petsc");
#endif
#if defined(GEOSPH_LINALG_HYPRE)
  v.push_back("hypre");
#endif
  v.push_back("eigen-cg");
  return v;
}

bool poisson_solver_available(const std::string& name) {
  const auto v = available_poisson_solvers();
  return std::find(v.begin(), v.end(), name) != v.end();
}

bool hypre_has_device() {
#if defined(GEOSPH_LINALG_HYPRE)
  return detail::hypre_device_build();
#else
  return false;
#endif
}

bool petsc_has_device() {
#if defined(GEOSPH_LINALG_PETSC)
  return detail::petsc_device_built();
#else
  return false;
#endif
}

std::unique_ptr<PoissonSolver> make_poisson_solver(const std::string& name, const SolverOptions& o) {
  if (!(o.rtol >= 0) || !(o.atol >= 0) || o.max_iterations < 0 || o.setup_interval < 1)
    throw std::invalid_argument("geosph linalg: solver options need rtol >= 0, atol >= 0, max_iterations >= 0 and "
                                "setup_interval >= 1");
  if (name == "eigen-cg") return std::make_unique<EigenCG>(o);
#if defined(GEOSPH_LINALG_PETSC)
  if (name == "petsc") return detail::make_petsc_solver(o);
#endif
#if defined(GEOSPH_LINALG_HYPRE)
  if (name == "hypre") return detail::make_hypre_solver(o);
#endif
  std::string have;
  for (const auto& s : available_poisson_solvers()) have += (have.empty() ? "" : ", ") + s;
  throw std::invalid_argument("geosph linalg: no Poisson solver '" + name + "' in this build (available: " + have + ")");
}

}  // namespace geosph::linalg
