// hypre backend: IJ matrix and vectors (ParCSR), BoomerAMG, and a PCG loop of ours over hypre's
// ParCSR matvec and ParVector kernels (so every iteration's residual, p.Ap <= 0 and NaN are seen
// the same way on host and device). Written against the IJ interface only, so the same source
// builds with Debian's CPU hypre 2.26 (MPI) and a CUDA-built hypre 2.32 (no MPI), where
// HYPRE_SetMemoryLocation / HYPRE_SetExecutionPolicy choose host or device per solver.
#include <HYPRE.h>
#include <HYPRE_parcsr_ls.h>
#include <HYPRE_parcsr_mv.h>
#include <HYPRE_utilities.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <type_traits>

#include "backends.hpp"
#include "geosph/core/exec/spaces.hpp"

// Not in the public headers of hypre 2.26 (it is in 2.32's): y += alpha x.
extern "C" HYPRE_Int HYPRE_ParVectorAxpy(HYPRE_Complex alpha, HYPRE_ParVector x, HYPRE_ParVector y);

namespace geosph::linalg::detail {

static_assert(std::is_same_v<HYPRE_BigInt, GlobalIndex> && std::is_same_v<HYPRE_Int, Index>,
              "geosph passes its 32-bit CSR arrays to hypre directly: hypre must be built without bigint");
static_assert(std::is_same_v<HYPRE_Complex, Real>, "hypre's scalar must be geosph's Real");

#if defined(HYPRE_USING_GPU) || defined(HYPRE_USING_CUDA)
bool hypre_device_build() { return true; }
#else
bool hypre_device_build() { return false; }
#endif

namespace {

#if defined(HYPRE_SEQUENTIAL)
MPI_Comm comm_world() { return MPI_Comm(0); }
#else
MPI_Comm comm_world() { return MPI_COMM_WORLD; }

/// MPI for the MPI-built (Debian) hypre: initialised here unless the program (or PETSc) did;
/// finalised at exit only if initialised here (after hypre, which was initialised later).
class MpiRuntime {
 public:
  MpiRuntime() {
    int done = 0;
    MPI_Initialized(&done);
    if (!done) {
      int provided = 0;
      MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
      owner_ = true;
    }
  }
  ~MpiRuntime() {
    int fin = 0;
    MPI_Finalized(&fin);
    if (owner_ && !fin) MPI_Finalize();
  }
  static void ensure() { static MpiRuntime rt; }

 private:
  bool owner_ = false;
};
#endif

/// HYPRE_Initialize once per process, HYPRE_Finalize at exit.
class HypreRuntime {
 public:
  HypreRuntime() {
#if !defined(HYPRE_SEQUENTIAL)
    MpiRuntime::ensure();
#endif
#if HYPRE_RELEASE_NUMBER >= 22900
    HYPRE_Initialize();
#else
    HYPRE_Init();
#endif
  }
  ~HypreRuntime() { HYPRE_Finalize(); }
  static void ensure() { static HypreRuntime rt; }
};

std::string hypre_error_text() {
  char buf[256] = {0};
  HYPRE_DescribeError(HYPRE_GetError(), buf);
  return buf;
}

// hypre's error flag is process-wide and sticky (every call returns it until cleared): cleared
// after each call here, and at the start of each entry point so a flag left by someone else's
// failed call (PETSc's PCHYPRE, a user's own hypre) is not taken for ours.
void check(HYPRE_Int e, const char* call) {
  // BoomerAMG as a preconditioner (one cycle, tol 0) reports "not converged": not an error here.
  if (e && !(HYPRE_GetError() == HYPRE_ERROR_CONV)) {
    const std::string what = hypre_error_text();
    HYPRE_ClearAllErrors();
    throw std::runtime_error(std::string("geosph linalg (hypre): ") + call + " failed: " + what);
  }
  HYPRE_ClearAllErrors();
}
#define GEOSPH_HYPRE(call) check((call), #call)

struct Vector {
  HYPRE_IJVector ij = nullptr;
  HYPRE_ParVector par = nullptr;
  ~Vector() {
    if (ij) HYPRE_IJVectorDestroy(ij);
  }
};

struct Matrix {
  HYPRE_IJMatrix ij = nullptr;
  HYPRE_ParCSRMatrix par = nullptr;
  ~Matrix() {
    if (ij) HYPRE_IJMatrixDestroy(ij);
  }
};

class HypreSolver final : public PoissonSolver {
 public:
  explicit HypreSolver(const SolverOptions& o) : PoissonSolver(o) {
    HypreRuntime::ensure();
    if (o.memory == SolverMemory::device && !hypre_device_build())
      throw std::invalid_argument("geosph linalg: hypre in device memory needs a CUDA-built hypre "
                                  "(scripts/build-hypre-cuda.sh, -DGEOSPH_HYPRE_CUDA_ROOT=...); this one is CPU-only");
  }
  ~HypreSolver() override {
    if (amg_) {
      select();
      HYPRE_BoomerAMGDestroy(amg_);
    }
  }
  std::string name() const override { return "hypre"; }
  bool distributed() const override { return true; }

 protected:
  void do_set_matrix(const CsrMatrix& A) override {
    HYPRE_ClearAllErrors();  // a stale flag from any earlier hypre call is not ours (check())
    if (!decided_) {
      device_ = opts_.memory == SolverMemory::device ||
                (opts_.memory == SolverMemory::automatic && A.space() == exec::MemorySpace::device && hypre_device_build());
      decided_ = true;
    }
    select();
    const auto mem = device_ ? exec::MemorySpace::device : exec::MemorySpace::host;
    const CsrMatrix staged = A.space() == mem ? CsrMatrix{} : copy_to(A, mem);
    const CsrMatrix& M = A.space() == mem ? A : staged;
    first_ = M.rows.first;
    last_ = M.rows.last();
    // A fresh IJ matrix each time (values or pattern may have changed). The one the AMG
    // hierarchy was built from stays alive until the next setup: the V-cycle runs on it
    // (do_solve), PCG's products on this one.
    auto m = std::make_unique<Matrix>();
    GEOSPH_HYPRE(HYPRE_IJMatrixCreate(comm_world(), first_, last_, first_, last_, &m->ij));
    GEOSPH_HYPRE(HYPRE_IJMatrixSetObjectType(m->ij, HYPRE_PARCSR));
    if (!device_) GEOSPH_HYPRE(HYPRE_IJMatrixSetRowSizes(m->ij, M.row_nnz.data()));
    GEOSPH_HYPRE(HYPRE_IJMatrixInitialize_v2(m->ij, device_ ? HYPRE_MEMORY_DEVICE : HYPRE_MEMORY_HOST));
    GEOSPH_HYPRE(HYPRE_IJMatrixSetValues(m->ij, M.rows.local, const_cast<HYPRE_Int*>(M.row_nnz.data()),
                                         M.row_ids.data(), M.cols.data(), M.values.data()));
    GEOSPH_HYPRE(HYPRE_IJMatrixAssemble(m->ij));
    void* obj = nullptr;
    GEOSPH_HYPRE(HYPRE_IJMatrixGetObject(m->ij, &obj));
    m->par = static_cast<HYPRE_ParCSRMatrix>(obj);
    if (A_ && A_.get() != setup_A_.get()) A_.reset();
    A_ = std::move(m);
    // Split over ranks the vectors are made afresh with every matrix: vector creation is
    // collective, and a rank's own sizes cannot tell whether another rank's changed.
    if (M.rows.ranks > 1 || !row_ids_.size() || row_ids_.size() != M.rows.local || row_ids_.space() != mem) {
      row_ids_ = exec::Array<GlobalIndex>(mem, M.rows.local, "hypre row ids");
      stage_b_ = exec::Array<Real>(mem, M.rows.local, "hypre b");
      stage_x_ = exec::Array<Real>(mem, M.rows.local, "hypre x");
      for (Vector* v : {&b_, &x_, &r_, &z_, &p_, &q_}) make_vector(*v);
    }
    exec::deep_copy(row_ids_, M.row_ids);
  }

  void do_setup() override {
    HYPRE_ClearAllErrors();  // a stale flag from any earlier hypre call is not ours (check())
    select();
    if (amg_) GEOSPH_HYPRE(HYPRE_BoomerAMGDestroy(amg_));
    GEOSPH_HYPRE(HYPRE_BoomerAMGCreate(&amg_));
    const bool d = device_;
    auto pick = [](int v, int dflt) { return v >= 0 ? v : dflt; };
    GEOSPH_HYPRE(HYPRE_BoomerAMGSetCoarsenType(amg_, pick(opts_.amg_coarsen_type, d ? 8 : 10)));
    GEOSPH_HYPRE(HYPRE_BoomerAMGSetInterpType(amg_, pick(opts_.amg_interp_type, 6)));
    GEOSPH_HYPRE(HYPRE_BoomerAMGSetRelaxType(amg_, pick(opts_.amg_relax_type, d ? 18 : 8)));
    GEOSPH_HYPRE(HYPRE_BoomerAMGSetPMaxElmts(amg_, pick(opts_.amg_pmax, 4)));
    GEOSPH_HYPRE(HYPRE_BoomerAMGSetKeepTranspose(amg_, pick(opts_.amg_keep_transpose, d ? 1 : 0)));
    GEOSPH_HYPRE(HYPRE_BoomerAMGSetStrongThreshold(amg_, opts_.amg_strong_threshold));
    if (opts_.amg_max_levels > 0) GEOSPH_HYPRE(HYPRE_BoomerAMGSetMaxLevels(amg_, opts_.amg_max_levels));
    if (opts_.amg_agg_num_levels >= 0) GEOSPH_HYPRE(HYPRE_BoomerAMGSetAggNumLevels(amg_, opts_.amg_agg_num_levels));
    if (opts_.amg_coarse_relax_type >= 0) GEOSPH_HYPRE(HYPRE_BoomerAMGSetCycleRelaxType(amg_, opts_.amg_coarse_relax_type, 3));
    if (opts_.amg_max_coarse_size > 0) GEOSPH_HYPRE(HYPRE_BoomerAMGSetMaxCoarseSize(amg_, opts_.amg_max_coarse_size));
    GEOSPH_HYPRE(HYPRE_BoomerAMGSetPrintLevel(amg_, opts_.amg_print_level));
    GEOSPH_HYPRE(HYPRE_BoomerAMGSetMaxIter(amg_, 1));  // one V-cycle per PCG iteration
    GEOSPH_HYPRE(HYPRE_BoomerAMGSetTol(amg_, 0.0));
    GEOSPH_HYPRE(HYPRE_ParVectorSetConstantValues(z_.par, 0.0));
    GEOSPH_HYPRE(HYPRE_BoomerAMGSetup(amg_, A_->par, r_.par, z_.par));
    setup_A_ = A_;
    fence();
  }

  void do_solve(const exec::Array<Real>& b, exec::Array<Real>& x, SolveReport& r) override {
    HYPRE_ClearAllErrors();  // a stale flag from any earlier hypre call is not ours (check())
    select();
    upload(b_, b, stage_b_);
    upload(x_, x, stage_x_);
    HYPRE_ParCSRMatrix A = A_->par;
    auto dot = [](Vector& u, Vector& v) {
      HYPRE_Real s = 0;
      GEOSPH_HYPRE(HYPRE_ParVectorInnerProd(u.par, v.par, &s));
      return double(s);
    };
    auto residual = [&](Vector& out) {  // out = b - A x
      GEOSPH_HYPRE(HYPRE_ParVectorCopy(b_.par, out.par));
      GEOSPH_HYPRE(HYPRE_ParCSRMatrixMatvec(-1.0, A, x_.par, 1.0, out.par));
    };
    // z = M^-1 r, M = one V-cycle of the set-up matrix on every level. BoomerAMGSolve takes its
    // level-0 operator from the matrix it is given: handing it the set-up matrix, not this step's,
    // keeps the preconditioner fixed between set-ups (a fixed SPD M, as PCG assumes) and the same
    // as PETSc's PCHYPRE under KSPSetReusePreconditioner, which keeps the matrix it converted at
    // set-up (review 2026-12-20 item 9; test LinalgSolver.HypreAndPetscReuseTheSameHierarchy).
    const HYPRE_ParCSRMatrix A_amg = setup_A_ ? setup_A_->par : A;
    auto precondition = [&]() {
      GEOSPH_HYPRE(HYPRE_ParVectorSetConstantValues(z_.par, 0.0));
      GEOSPH_HYPRE(HYPRE_BoomerAMGSolve(amg_, A_amg, r_.par, z_.par));
    };
    r.rhs_norm = std::sqrt(dot(b_, b_));
    residual(r_);
    double rn = std::sqrt(dot(r_, r_));
    r.initial_residual = rn;
    auto record = [&](double v) {
      if (opts_.record_history) r.history.push_back(v);
      if (opts_.verbosity >= 2) std::fprintf(stderr, "  hypre PCG %3d |r| = %.6e\n", int(r.history.size()) - 1, v);
    };
    record(rn);
    if (!std::isfinite(r.rhs_norm) || !std::isfinite(rn)) {
      r.final_residual = rn;
      return;
    }
    const double tol = std::max(opts_.rtol * r.rhs_norm, opts_.atol);
    bool ok = rn <= tol;
    std::string why;
    if (!ok) {
      precondition();
      double rz = dot(r_, z_);
      GEOSPH_HYPRE(HYPRE_ParVectorCopy(z_.par, p_.par));
      for (int k = 1; k <= opts_.max_iterations; ++k) {
        if (!(rz > 0)) {
          why = std::isfinite(rz) ? "the preconditioner is not positive definite (r.z <= 0)" : "NaN or Inf in the iterations";
          break;
        }
        GEOSPH_HYPRE(HYPRE_ParCSRMatrixMatvec(1.0, A, p_.par, 0.0, q_.par));
        const double pAp = dot(p_, q_);
        if (!(pAp > 0)) {
          why = std::isfinite(pAp) ? "the matrix is not positive definite (p.Ap <= 0)" : "NaN or Inf in the iterations";
          break;
        }
        const double alpha = rz / pAp;
        GEOSPH_HYPRE(HYPRE_ParVectorAxpy(alpha, p_.par, x_.par));
        GEOSPH_HYPRE(HYPRE_ParVectorAxpy(-alpha, q_.par, r_.par));
        rn = std::sqrt(dot(r_, r_));
        r.iterations = k;
        record(rn);
        if (!std::isfinite(rn)) {
          why = "NaN or Inf in the iterations";
          break;
        }
        if (rn <= tol) {
          ok = true;
          break;
        }
        precondition();
        const double rz_new = dot(r_, z_);
        const double beta = rz_new / rz;
        rz = rz_new;
        GEOSPH_HYPRE(HYPRE_ParVectorScale(beta, p_.par));
        GEOSPH_HYPRE(HYPRE_ParVectorAxpy(1.0, z_.par, p_.par));
      }
      if (!ok && why.empty()) why = "no convergence within " + std::to_string(opts_.max_iterations) + " iterations";
    }
    // The true residual of the returned x (the recursive one drifts in long runs).
    residual(q_);
    r.final_residual = std::sqrt(dot(q_, q_));
    r.converged = ok && r.final_residual <= 2 * tol;
    if (ok && !r.converged) why = "the true residual exceeds the tolerance (recursive residual converged)";
    r.reason = why;
    download(x_, x, stage_x_);
    fence();
  }

 private:
  void select() const {
    // hypre's memory location and execution policy are process-wide: set them for this solver.
    HYPRE_SetMemoryLocation(device_ ? HYPRE_MEMORY_DEVICE : HYPRE_MEMORY_HOST);
    HYPRE_SetExecutionPolicy(device_ ? HYPRE_EXEC_DEVICE : HYPRE_EXEC_HOST);
  }
  void fence() const {
#if defined(GEOSPH_HAVE_CUDA)
    if (device_) exec::fence(exec::Cuda{});
#endif
  }
  void make_vector(Vector& v) {
    if (v.ij) HYPRE_IJVectorDestroy(v.ij);
    v.ij = nullptr;
    GEOSPH_HYPRE(HYPRE_IJVectorCreate(comm_world(), first_, last_, &v.ij));
    GEOSPH_HYPRE(HYPRE_IJVectorSetObjectType(v.ij, HYPRE_PARCSR));
    GEOSPH_HYPRE(HYPRE_IJVectorInitialize_v2(v.ij, device_ ? HYPRE_MEMORY_DEVICE : HYPRE_MEMORY_HOST));
    GEOSPH_HYPRE(HYPRE_IJVectorAssemble(v.ij));
    void* obj = nullptr;
    GEOSPH_HYPRE(HYPRE_IJVectorGetObject(v.ij, &obj));
    v.par = static_cast<HYPRE_ParVector>(obj);
  }
  void upload(Vector& v, const exec::Array<Real>& a, exec::Array<Real>& stage) {
    const Real* p = a.data();
    if (a.space() != stage.space()) {
      exec::deep_copy(stage, a);
      p = stage.data();
    }
    GEOSPH_HYPRE(HYPRE_IJVectorSetValues(v.ij, rows_, row_ids_.data(), p));
    GEOSPH_HYPRE(HYPRE_IJVectorAssemble(v.ij));
  }
  void download(Vector& v, exec::Array<Real>& a, exec::Array<Real>& stage) {
    const bool direct = a.space() == stage.space();
    GEOSPH_HYPRE(HYPRE_IJVectorGetValues(v.ij, rows_, row_ids_.data(), direct ? a.data() : stage.data()));
    if (!direct) exec::deep_copy(a, stage);
  }

  bool decided_ = false, device_ = false;
  GlobalIndex first_ = 0, last_ = -1;
  std::shared_ptr<Matrix> A_, setup_A_;
  Vector b_, x_, r_, z_, p_, q_;
  exec::Array<GlobalIndex> row_ids_;
  exec::Array<Real> stage_b_, stage_x_;
  HYPRE_Solver amg_ = nullptr;
};

}  // namespace

void ensure_hypre_runtime() { HypreRuntime::ensure(); }

std::unique_ptr<PoissonSolver> make_hypre_solver(const SolverOptions& o) { return std::make_unique<HypreSolver>(o); }

}  // namespace geosph::linalg::detail
