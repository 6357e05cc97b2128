// petsc backend: Mat (AIJ from our CSR), Vec, KSP CG + PCHYPRE BoomerAMG, options database.
// With a CUDA-built PETSc (scripts/build-petsc-cuda.sh, -DGEOSPH_PETSC_CUDA_ROOT) a matrix in
// device memory stays there: MATAIJCUSPARSE filled by MatSetValuesCOO from the device CSR values
// (the pattern's COO indices made on the host once per pattern), VECCUDA vectors copied device to
// device, PCHYPRE's BoomerAMG in device memory with the hypre backend's device settings.
//
// PETSc is initialised once per process (PetscRuntime, on first use; it initialises MPI unless the
// program already did) and finalised at exit, after the last solver is gone. Each solver has a
// private options database: our defaults, then everything in the global database (PETSC_OPTIONS,
// a program's command line), then SolverOptions::petsc_options, all under the prefix, so two
// solvers never see each other's options and the user's string overrides the rest.
#include <petscksp.h>

#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

#include "backends.hpp"

// hypre keeps one process-wide error flag that stays set until it is cleared, and every later
// hypre call returns it: one failed BoomerAMG setup or solve (a diverging run, say) would make
// every later PCHYPRE in the process fail at HYPRE_BoomerAMGCreate. PETSc's PCHYPRE does not clear
// it, so this backend does, before each call into hypre and after a failure. Only where PETSc's
// hypre is the hypre this library links: the host build (Debian's libHYPRE for both) and a CUDA
// PETSc built against this build's CUDA hypre (PETSC_HAVE_HYPRE_DEVICE); not the cuda preset with
// Debian's host PETSc beside the CUDA hypre.
#if defined(PETSC_HAVE_HYPRE) && defined(GEOSPH_LINALG_HYPRE) && \
    (!defined(GEOSPH_LINALG_HYPRE_CUDA) || defined(PETSC_HAVE_HYPRE_DEVICE))
#include <HYPRE_utilities.h>
#define GEOSPH_PETSC_CLEARS_HYPRE 1
#endif

#if defined(PETSC_HAVE_CUDA)
#define GEOSPH_PETSC_DEVICE 1
#endif

// A PETSc built with a CUDA hypre (PETSC_HAVE_HYPRE_DEVICE) hands PCHYPRE whatever hypre's
// process-wide memory location says, and that is the device unless someone says otherwise: a host
// solver's AIJ matrix then became a device MATHYPRE and its host vectors were refused ("HYPRE_MEMORY_
// DEVICE expects a device vector", on the H100 in the twenty-fifth session: `--device cpu` runs of
// a build with the CUDA PETSc, and GPU runs whose PPE solver was left at `automatic`, which is the
// host here). So each solver sets hypre's memory location and execution policy for itself
// before every call that reaches hypre, as the hypre backend does (one process may hold both kinds).
#if defined(PETSC_HAVE_HYPRE_DEVICE)
#include <HYPRE_utilities.h>
#define GEOSPH_PETSC_SELECTS_HYPRE_MEMORY 1
#endif

namespace geosph::linalg::detail {

bool petsc_device_built() {
#ifdef GEOSPH_PETSC_DEVICE
  return true;
#else
  return false;
#endif
}

static_assert(std::is_same_v<PetscInt, Index> && std::is_same_v<PetscInt, GlobalIndex>,
              "geosph passes its 32-bit CSR arrays to PETSc directly: PETSc must use 32-bit indices");
static_assert(std::is_same_v<PetscScalar, Real>, "PETSc's scalar must be geosph's Real");

namespace {

void clear_hypre_errors() {
#ifdef GEOSPH_PETSC_CLEARS_HYPRE
  HYPRE_ClearAllErrors();
#endif
}

[[noreturn]] void petsc_fail(PetscErrorCode ierr, const char* call) {
  clear_hypre_errors();
  const char* text = nullptr;
  char* specific = nullptr;
  PetscErrorMessage(ierr, &text, &specific);
  std::string msg = std::string("geosph linalg (petsc): ") + call + " failed: " + (text ? text : "error");
  if (specific && *specific) msg += ": " + std::string(specific);
  throw std::runtime_error(msg);
}

#define GEOSPH_PETSC(call)                       \
  do {                                           \
    PetscErrorCode ierr_ = (call);               \
    if (ierr_) petsc_fail(ierr_, #call);         \
  } while (0)

class PetscRuntime {
 public:
  PetscRuntime() {
    PetscBool done = PETSC_FALSE;
    PetscInitialized(&done);
    if (!done) {
      PetscErrorCode ierr = PetscInitializeNoArguments();
      if (ierr) throw std::runtime_error("geosph linalg (petsc): PetscInitialize failed (" + std::to_string(ierr) + ")");
      owner_ = true;
    }
    // Errors come back as codes (turned into exceptions above) instead of tracebacks on stderr.
    PetscPushErrorHandler(PetscIgnoreErrorHandler, nullptr);
  }
  ~PetscRuntime() {
    PetscPopErrorHandler();
    if (owner_) PetscFinalize();
  }
  static std::shared_ptr<PetscRuntime> get() {
    static std::shared_ptr<PetscRuntime> rt = std::make_shared<PetscRuntime>();
    return rt;
  }

 private:
  bool owner_ = false;
};

/// PCHYPRE's name of a BoomerAMG option code (the integers of SolverOptions::amg_*, hypre's own),
/// for the codes the hypre backend documents; another code is an error here, not a silent default.
std::string boomeramg_name(const char* what, int code, std::initializer_list<std::pair<int, const char*>> names) {
  for (const auto& [c, n] : names)
    if (c == code) return n;
  throw std::invalid_argument(std::string("petsc backend: BoomerAMG ") + what + " " + std::to_string(code) +
                              " has no PCHYPRE name here; use petsc_options (-pc_hypre_boomeramg_...)");
}

std::string hypre_defaults(const SolverOptions& o, bool device) {
  // The hypre backend's host BoomerAMG settings, option for option (docs/linalg.md), so that both
  // backends apply the same preconditioner for the same SolverOptions (review 2026-12-20 item 9;
  // test LinalgSolver.HypreAndPetscReuseTheSameHierarchy). PCHYPRE's own default smoother is
  // symmetric SOR/Jacobi (6) with C/F ordering of the sweeps; hypre's default, which the hypre
  // backend keeps, is lexicographic order (hence -no_CF); both leave Gaussian elimination on the
  // coarsest level. With CF relaxation the two backends' residual histories parted by 1e-3 after
  // one iteration of the test's reused hierarchy, without it they agree to round-off.
  // In device memory the hypre backend's device settings (SolverOptions: PMIS, l1-Jacobi).
  auto pick = [](int v, int dflt) { return v >= 0 ? v : dflt; };
  std::string s = "-ksp_type cg -pc_type hypre -pc_hypre_type boomeramg -ksp_norm_type unpreconditioned";
  s += " -pc_hypre_boomeramg_coarsen_type " +
       boomeramg_name("coarsen type", pick(o.amg_coarsen_type, device ? 8 : 10), {{6, "Falgout"}, {8, "PMIS"}, {10, "HMIS"}});
  s += " -pc_hypre_boomeramg_interp_type " +
       boomeramg_name("interp type", pick(o.amg_interp_type, 6), {{0, "classical"}, {6, "ext+i"}});
  s += " -pc_hypre_boomeramg_relax_type_all " +
       boomeramg_name("relax type", pick(o.amg_relax_type, device ? 18 : 8),
                      {{0, "Jacobi"}, {3, "SOR/Jacobi"}, {6, "symmetric-SOR/Jacobi"}, {8, "l1scaled-SOR/Jacobi"},
                       {18, "l1scaled-Jacobi"}});
  s += " -pc_hypre_boomeramg_no_CF";
  s += " -pc_hypre_boomeramg_P_max " + std::to_string(o.amg_pmax > 0 ? o.amg_pmax : 4);
  s += " -pc_hypre_boomeramg_strong_threshold " + std::to_string(o.amg_strong_threshold);
  if (o.verbosity >= 2) s += " -ksp_monitor";
  return s;
}

/// Where PETSc's hypre is a CUDA hypre, hypre initialised before any hypre call (select_hypre_memory):
/// a hypre call before HYPRE_Initialize initialises it but sets hypre's sticky error flag
/// ("_hypre_handle is not initialized"), and PCHYPRE's HYPRE_BoomerAMGCreate then returned it
/// (error code 1: every petsc PPE of the CUDA PETSc failed on the H100 in the twenty-sixth session
/// when no hypre solver had run before it in the process). A device solver takes the library's
/// hypre runtime (initialised before PETSc, finalised after it, the order of the GPU tests); a
/// host solver initialises hypre without finalising it at exit: PETSc, which then owns the CUDA
/// device, releases it first, and hypre's finalisation after that printed "CUDA ERROR (driver
/// shutting down)" at the end of a host run.
void ensure_hypre_for_petsc(bool device) {
#ifdef GEOSPH_PETSC_SELECTS_HYPRE_MEMORY
#ifdef GEOSPH_LINALG_HYPRE
  if (device) ensure_hypre_runtime();
#endif
  if (!HYPRE_Initialized()) HYPRE_Initialize();
#else
  (void)device;
#endif
}

std::shared_ptr<PetscRuntime> petsc_runtime(bool device) {
  ensure_hypre_for_petsc(device);
  return PetscRuntime::get();
}

class PetscSolver final : public PoissonSolver {
 public:
  explicit PetscSolver(const SolverOptions& o)
      : PoissonSolver(o), rt_(petsc_runtime(petsc_device_built() && o.memory == SolverMemory::device)) {
    if (o.memory == SolverMemory::device && !petsc_device_built())
      throw std::invalid_argument("petsc backend: device memory asked for, but this PETSc is not CUDA-built "
                                  "(scripts/build-petsc-cuda.sh, -DGEOSPH_PETSC_CUDA_ROOT)");
    // Device memory when asked for (the PPE of a GPU run asks: fluid::ppe_memory); `automatic`
    // stays on the host here, since the options below are fixed before the first matrix says
    // where it lives. A device solver takes host matrices too (MatSetValuesCOO copies them).
    device_ = petsc_device_built() && o.memory == SolverMemory::device;
    GEOSPH_PETSC(PetscOptionsCreate(&db_));
    const std::string pre = o.petsc_prefix;
    GEOSPH_PETSC(PetscOptionsPrefixPush(db_, pre.c_str()));
    GEOSPH_PETSC(PetscOptionsInsertString(db_, hypre_defaults(o, device_).c_str()));
    GEOSPH_PETSC(PetscOptionsPrefixPop(db_));
    char* global = nullptr;
    GEOSPH_PETSC(PetscOptionsGetAll(nullptr, &global));
    if (global && *global) GEOSPH_PETSC(PetscOptionsInsertString(db_, global));
    PetscFree(global);
    if (!o.petsc_options.empty()) {
      GEOSPH_PETSC(PetscOptionsPrefixPush(db_, pre.c_str()));
      const PetscErrorCode e = PetscOptionsInsertString(db_, o.petsc_options.c_str());
      PetscOptionsPrefixPop(db_);
      if (e) petsc_fail(e, ("reading the options '" + o.petsc_options + "'").c_str());
    }
    GEOSPH_PETSC(KSPCreate(PETSC_COMM_WORLD, &ksp_));
    GEOSPH_PETSC(PetscObjectSetOptions(reinterpret_cast<PetscObject>(ksp_), db_));
    GEOSPH_PETSC(KSPSetOptionsPrefix(ksp_, pre.c_str()));
    GEOSPH_PETSC(KSPSetTolerances(ksp_, o.rtol, o.atol, PETSC_DEFAULT, o.max_iterations));
    GEOSPH_PETSC(KSPSetInitialGuessNonzero(ksp_, PETSC_TRUE));
    PC pc;
    GEOSPH_PETSC(KSPGetPC(ksp_, &pc));
    GEOSPH_PETSC(PetscObjectSetOptions(reinterpret_cast<PetscObject>(pc), db_));
  }
  ~PetscSolver() override {
    if (ksp_) KSPDestroy(&ksp_);
    if (A_) MatDestroy(&A_);
    if (b_) VecDestroy(&b_);
    if (x_) VecDestroy(&x_);
    if (db_) PetscOptionsDestroy(&db_);
  }
  std::string name() const override { return "petsc"; }
  bool distributed() const override { return true; }

 protected:
  void do_set_matrix(const CsrMatrix& A0) override {
#ifdef GEOSPH_PETSC_DEVICE
    if (device_) {
      set_device_matrix(A0);
      return;
    }
#endif
    const CsrMatrix hcopy = A0.space() == exec::MemorySpace::host ? CsrMatrix{} : copy_to(A0, exec::MemorySpace::host);
    const CsrMatrix& A = A0.space() == exec::MemorySpace::host ? A0 : hcopy;
    const PetscInt m = A.rows.local, M = A.rows.global;
    // A matrix split over ranks is created afresh every time: whether the pattern changed is
    // each rank's own knowledge, and the update and the creation are different collectives.
    if (A_ && A.rows.ranks == 1 && A.structure_revision == structure_ && m == m_) {
      GEOSPH_PETSC(MatUpdateMPIAIJWithArrays(A_, m, m, M, M, A.offsets.data(), A.cols.data(), A.values.data()));
    } else {
      if (A_) GEOSPH_PETSC(MatDestroy(&A_));
      GEOSPH_PETSC(MatCreateMPIAIJWithArrays(PETSC_COMM_WORLD, m, m, M, M, A.offsets.data(), A.cols.data(),
                                             A.values.data(), &A_));
      if (m != m_ || A.rows.ranks > 1) {
        if (b_) VecDestroy(&b_);
        if (x_) VecDestroy(&x_);
        GEOSPH_PETSC(MatCreateVecs(A_, &x_, &b_));
      }
      structure_ = A.structure_revision;
      m_ = m;
    }
    use_matrix();
  }

  void do_setup() override {
    select_hypre_memory();
    GEOSPH_PETSC(KSPSetReusePreconditioner(ksp_, PETSC_FALSE));
    clear_hypre_errors();
    GEOSPH_PETSC(KSPSetUp(ksp_));
    PC pc;
    GEOSPH_PETSC(KSPGetPC(ksp_, &pc));
    GEOSPH_PETSC(PCSetUp(pc));
    // Later matrices keep this preconditioner until the next setup.
    GEOSPH_PETSC(KSPSetReusePreconditioner(ksp_, PETSC_TRUE));
  }

  void do_solve(const exec::Array<Real>& b, exec::Array<Real>& x, SolveReport& r) override {
    put(b_, b);
    put(x_, x);
    PetscReal bn = 0;
    GEOSPH_PETSC(VecNorm(b_, NORM_2, &bn));
    r.rhs_norm = bn;
    PetscInt maxit = 0;
    GEOSPH_PETSC(KSPGetTolerances(ksp_, nullptr, nullptr, nullptr, &maxit));
    GEOSPH_PETSC(KSPSetResidualHistory(ksp_, nullptr, maxit + 1, PETSC_TRUE));
    select_hypre_memory();
    clear_hypre_errors();
    const PetscErrorCode e = KSPSolve(ksp_, b_, x_);
    if (e) petsc_fail(e, "KSPSolve");
    KSPConvergedReason reason;
    GEOSPH_PETSC(KSPGetConvergedReason(ksp_, &reason));
    PetscInt its = 0;
    GEOSPH_PETSC(KSPGetIterationNumber(ksp_, &its));
    r.iterations = int(its);
    const PetscReal* h = nullptr;
    PetscInt nh = 0;
    GEOSPH_PETSC(KSPGetResidualHistory(ksp_, &h, &nh));
    if (opts_.record_history) r.history.assign(h, h + nh);
    r.initial_residual = nh > 0 ? h[0] : 0;
    // The true residual |b - A x| (not the recursive one; the norm type may have been changed).
    ::Vec t;
    GEOSPH_PETSC(VecDuplicate(b_, &t));
    GEOSPH_PETSC(MatMult(A_, x_, t));
    GEOSPH_PETSC(VecAYPX(t, -1.0, b_));
    PetscReal rn = 0;
    GEOSPH_PETSC(VecNorm(t, NORM_2, &rn));
    VecDestroy(&t);
    r.final_residual = rn;
    if (nh == 0) r.initial_residual = rn;
    r.converged = reason > 0;
    r.reason = std::string(reason > 0 ? "" : "PETSc: ") + KSPConvergedReasons[reason];
    if (reason == KSP_DIVERGED_INDEFINITE_MAT || reason == KSP_DIVERGED_INDEFINITE_PC)
      r.reason += " (the matrix or the preconditioner is not positive definite)";
    get(x_, x);
  }

 private:
  /// hypre's memory location and execution policy for this solver (GEOSPH_PETSC_SELECTS_HYPRE_MEMORY).
  void select_hypre_memory() const {
#ifdef GEOSPH_PETSC_SELECTS_HYPRE_MEMORY
    ensure_hypre_for_petsc(device_);  // (before any hypre call: see there)
    HYPRE_SetMemoryLocation(device_ ? HYPRE_MEMORY_DEVICE : HYPRE_MEMORY_HOST);
    HYPRE_SetExecutionPolicy(device_ ? HYPRE_EXEC_DEVICE : HYPRE_EXEC_HOST);
#endif
  }
  // The KSP takes A_; the options database is read once, with the first matrix.
  void use_matrix() {
    GEOSPH_PETSC(KSPSetOperators(ksp_, A_, A_));
    if (!configured_) {
      select_hypre_memory();
      clear_hypre_errors();
      const PetscErrorCode e = KSPSetFromOptions(ksp_);
      if (e) petsc_fail(e, ("KSPSetFromOptions with '" + opts_.petsc_options + "'").c_str());
      configured_ = true;
    }
  }
#ifdef GEOSPH_PETSC_DEVICE
  // The device path (one process: a CUDA PETSc here is MPIUNI). The pattern's COO indices are
  // made on the host once per pattern (row of each entry, its column); each matrix's values are
  // read by PETSc where they are (MatSetValuesCOO takes device pointers), no host copy.
  void set_device_matrix(const CsrMatrix& A0) {
    if (A0.rows.ranks > 1) throw std::invalid_argument("petsc backend: a device matrix on MPI ranks is not built (issue 25)");
    const PetscInt m = A0.rows.local, M = A0.rows.global;
    if (!A_ || A0.structure_revision != structure_ || m != m_) {
      // (the pattern only: offsets and columns to the host, not the values)
      const PetscCount nnz = PetscCount(A0.nnz);
      std::vector<Index> offs(std::size_t(m) + 1);
      std::vector<PetscInt> ci(static_cast<std::size_t>(nnz)), cj(static_cast<std::size_t>(nnz));
      exec::copy_bytes(exec::MemorySpace::host, offs.data(), A0.space(), A0.offsets.data(), sizeof(Index) * offs.size());
      exec::copy_bytes(exec::MemorySpace::host, cj.data(), A0.space(), A0.cols.data(), sizeof(PetscInt) * cj.size());
      for (PetscInt r = 0; r < m; ++r)
        for (Index k = offs[std::size_t(r)]; k < offs[std::size_t(r) + 1]; ++k) ci[std::size_t(k)] = r;
      if (A_) GEOSPH_PETSC(MatDestroy(&A_));
      GEOSPH_PETSC(MatCreate(PETSC_COMM_SELF, &A_));
      GEOSPH_PETSC(MatSetSizes(A_, m, m, M, M));
      GEOSPH_PETSC(MatSetType(A_, MATAIJCUSPARSE));
      GEOSPH_PETSC(MatSetPreallocationCOO(A_, nnz, ci.data(), cj.data()));
      if (b_) VecDestroy(&b_);
      if (x_) VecDestroy(&x_);
      GEOSPH_PETSC(MatCreateVecs(A_, &x_, &b_));  // VECCUDA, as the matrix
      structure_ = A0.structure_revision;
      m_ = m;
    }
    GEOSPH_PETSC(MatSetValuesCOO(A_, A0.values.data(), INSERT_VALUES));  // (host or device values)
    use_matrix();
  }
#endif
  // Vectors are copied from where they live to where PETSc keeps them (the host, or the GPU for
  // VECCUDA): one path, PETSc says which memory its array is in.
  static exec::MemorySpace space_of(PetscMemType mt) {
    return PetscMemTypeHost(mt) ? exec::MemorySpace::host : exec::MemorySpace::device;
  }
  void put(::Vec v, const exec::Array<Real>& a) {
    PetscScalar* p = nullptr;
    PetscMemType mt;
    GEOSPH_PETSC(VecGetArrayWriteAndMemType(v, &p, &mt));
    exec::copy_bytes(space_of(mt), p, a.space(), a.data(), sizeof(Real) * std::size_t(a.size()));
    GEOSPH_PETSC(VecRestoreArrayWriteAndMemType(v, &p));
  }
  void get(::Vec v, exec::Array<Real>& a) {
    const PetscScalar* p = nullptr;
    PetscMemType mt;
    GEOSPH_PETSC(VecGetArrayReadAndMemType(v, &p, &mt));
    exec::copy_bytes(a.space(), a.data(), space_of(mt), p, sizeof(Real) * std::size_t(a.size()));
    GEOSPH_PETSC(VecRestoreArrayReadAndMemType(v, &p));
  }

  std::shared_ptr<PetscRuntime> rt_;
  PetscOptions db_ = nullptr;
  KSP ksp_ = nullptr;
  ::Mat A_ = nullptr;
  ::Vec b_ = nullptr, x_ = nullptr;
  PetscInt m_ = -1;
  std::uint64_t structure_ = 0;
  bool configured_ = false;
  bool device_ = false;  // matrix, vectors and AMG in device memory (a CUDA PETSc)
};

}  // namespace

std::unique_ptr<PoissonSolver> make_petsc_solver(const SolverOptions& o) { return std::make_unique<PetscSolver>(o); }

}  // namespace geosph::linalg::detail
