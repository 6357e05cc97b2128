#pragma once
// PoissonSolver: one interface for the SPD particle Poisson systems (docs/linalg.md "Solvers").
//
//   auto s = make_poisson_solver("hypre", opts);   // "petsc", "hypre", "eigen-cg"
//   s->set_matrix(sys.A);                          // every step (values and/or pattern changed)
//   SolveReport r = s->solve(b, p);                // p in/out: the previous p is the warm start
//
// Vectors and the matrix may live in host or device memory; a backend copies what it needs to
// where it works (eigen-cg: host; hypre: host or device memory, SolverOptions::memory; petsc:
// host, or device memory with a CUDA-built PETSc and SolverOptions::memory = device).
// A failed solve (no convergence, indefinite operator, NaN/Inf in b, x or the residual) raises
// SolveError carrying the SolveReport (iterations, residual history), unless
// options.throw_on_failure is false: then the report says converged = false and why.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "geosph/core/collective_error.hpp"
#include "geosph/core/exec/memory.hpp"
#include "geosph/linalg/csr.hpp"

namespace geosph::linalg {

enum class SolverMemory { automatic, host, device };  // automatic: where the matrix lives

struct SolverOptions {
  double rtol = 1e-8;         // stop when ||b - A x||_2 <= max(rtol ||b||_2, atol)
  double atol = 0;
  int max_iterations = 1000;
  /// Rebuild the AMG hierarchy only every `setup_interval` set_matrix calls (1: every matrix).
  /// In between, PCG runs with the new matrix and the old preconditioner. A pattern change
  /// (another neighbour list) keeps the hierarchy too: rows are the same particles.
  int setup_interval = 1;
  int verbosity = 0;          // 0 quiet, 1 one line per solve, 2 every iteration (backend monitor)
  bool record_history = true; // keep ||r_k|| per iteration in the report (cheap)
  bool throw_on_failure = true;
  SolverMemory memory = SolverMemory::automatic;  // hypre, petsc: where matrix, vectors and AMG live (petsc: automatic = host)

  // petsc: options database string (e.g. "-ksp_rtol 1e-10 -ksp_monitor
  // -pc_hypre_boomeramg_strong_threshold 0.5"), inserted under `petsc_prefix` before
  // KSPSetFromOptions, so it overrides the settings above. Options given to PetscInitialize
  // through PETSC_OPTIONS or a program's command line apply as well (with the prefix).
  std::string petsc_options;
  std::string petsc_prefix = "ppe_";

  // hypre BoomerAMG; -1 picks the default for the memory in use: on the device PMIS (8),
  // ext+i (6), l1-Jacobi (18), Pmax 4, keepTranspose 1 (gpu-and-performance.md); on the host
  // HMIS (10), ext+i (6), l1-Gauss-Seidel (8), Pmax 4, keepTranspose 0.
  int amg_coarsen_type = -1;
  int amg_interp_type = -1;
  int amg_relax_type = -1;
  int amg_pmax = -1;
  int amg_keep_transpose = -1;
  // The hierarchy's shape (hypre backend; -1: hypre's own defaults, 25 levels, no aggressive
  // coarsening, Gaussian elimination on a coarsest level of at most 9 rows). On the GPU a small
  // system's V-cycle is launch latency level by level (docs/performance.md "The coupled step on
  // the GPU"): fewer levels and a smoother on the coarsest trade iterations against launches.
  int amg_max_levels = -1;
  int amg_agg_num_levels = -1;
  int amg_coarse_relax_type = -1;
  int amg_max_coarse_size = -1;
  double amg_strong_threshold = 0.25;  // 0.25 suits 2D/3D Laplacians on lattices; 0.5 often better in 3D
  int amg_print_level = 0;
};

struct SolveReport {
  std::string backend;
  bool converged = false;
  std::string reason;          // "converged", or what went wrong
  int iterations = 0;
  double initial_residual = 0; // ||b - A x0||_2
  double final_residual = 0;   // ||b - A x||_2 (as the backend measured it)
  double rhs_norm = 0;         // ||b||_2
  std::vector<double> history; // ||r_k||_2, k = 0..iterations (when record_history)
  bool setup_done = false;     // the preconditioner was (re)built for this solve
  double setup_seconds = 0;    // preconditioner setup in this solve (0 when reused)
  double solve_seconds = 0;    // iterations only
  double relative_residual() const { return rhs_norm > 0 ? final_residual / rhs_norm : final_residual; }
  /// One line, e.g. "hypre: converged in 12 iterations, |r|/|b| = 3.1e-09 (setup 0.31 s, solve 0.02 s)".
  std::string summary() const;
};

// (A CollectiveError: a distributed solve's verdict is global, so every rank throws it alike.)
class SolveError : public CollectiveError {
 public:
  SolveError(const std::string& what, SolveReport report) : CollectiveError(what), report_(std::move(report)) {}
  const SolveReport& report() const { return report_; }

 private:
  SolveReport report_;
};

class PoissonSolver {
 public:
  explicit PoissonSolver(SolverOptions o) : opts_(std::move(o)) {}
  virtual ~PoissonSolver() = default;
  PoissonSolver(const PoissonSolver&) = delete;
  PoissonSolver& operator=(const PoissonSolver&) = delete;

  virtual std::string name() const = 0;
  /// Solves matrices split over MPI ranks (CsrMatrix::rows.ranks > 1; docs/parallel.md): petsc
  /// (MPIAIJ) and hypre (ParCSR) on MPI_COMM_WORLD, collectively; eigen-cg does not.
  virtual bool distributed() const { return false; }
  const SolverOptions& options() const { return opts_; }

  /// A new matrix (first call, or values and/or pattern changed). Checks that the rows have a
  /// positive diagonal (necessary for SPD). Counts towards options().setup_interval.
  void set_matrix(const CsrMatrix& A);

  /// Solves A x = b; x holds the initial guess on entry. Same size and any memory space as b.
  SolveReport solve(const exec::Array<Real>& b, exec::Array<Real>& x);

  /// Forces a preconditioner rebuild at the next solve (e.g. after a large change).
  void invalidate_setup() { need_setup_ = true; }
  /// set_matrix calls since the hierarchy was last built.
  int matrices_since_setup() const { return since_setup_; }

 protected:
  /// Backend: take the matrix (copy it where it works).
  virtual void do_set_matrix(const CsrMatrix& A) = 0;
  /// Backend: (re)build the preconditioner for the current matrix.
  virtual void do_setup() = 0;
  /// Backend: run the iterations from x, fill iterations/residuals/history/reason/converged.
  virtual void do_solve(const exec::Array<Real>& b, exec::Array<Real>& x, SolveReport& r) = 0;

  SolverOptions opts_;
  Index rows_ = 0;

 private:
  bool have_matrix_ = false;
  Index bad_row_ = -1;  // first row with a diagonal <= 0 (host matrices)
  double bad_value_ = 0;
  bool need_setup_ = true;
  int since_setup_ = 0;
};

/// "petsc", "hypre", "eigen-cg" (those in this build: available_poisson_solvers()). Throws
/// std::invalid_argument for an unknown or absent backend, naming the ones there are.
std::unique_ptr<PoissonSolver> make_poisson_solver(const std::string& name, const SolverOptions& options = {});
std::vector<std::string> available_poisson_solvers();
bool poisson_solver_available(const std::string& name);
/// hypre in this build can run in device memory (a CUDA-built hypre).
bool hypre_has_device();
/// The petsc backend is a CUDA-built PETSc (scripts/build-petsc-cuda.sh): with
/// SolverOptions::memory = device it assembles MATAIJCUSPARSE from device CSR arrays and runs
/// PCHYPRE in device memory.
bool petsc_has_device();

}  // namespace geosph::linalg
