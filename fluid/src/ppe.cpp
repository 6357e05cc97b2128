// PPE solver selection and options (fluid/ppe.hpp).
#include "geosph/fluid/ppe.hpp"

#include <sstream>

#include "geosph/core/exec/memory.hpp"
#include "geosph/linalg/csr.hpp"
#include <stdexcept>

namespace geosph::fluid {

std::string default_ppe_solver(bool on_device) {
  // On the device the PPE belongs in device memory. Without a CUDA-built hypre the only solver
  // left would be eigen-cg on one host core, with every PPE vector copied there and back each
  // step: a GPU run many times slower than it looks. That is refused, never chosen silently; a
  // host solver stays available when it is named (tests, small cases).
  if (on_device) {
    if (linalg::hypre_has_device()) return "hypre";
    throw std::invalid_argument(
        "water: this CUDA build has no hypre in device memory, so the PPE of a GPU run would be solved "
        "on one host core. Build the CUDA hypre (scripts/build-hypre-cuda.sh fetch, then build TARBALL "
        "PREFIX; docs/building.md) and configure with -DGEOSPH_HYPRE_CUDA_ROOT=PREFIX, or name a host "
        "solver explicitly: water.ppe.solver = \"eigen-cg\" (or --set water.ppe.solver=eigen-cg)");
  }
  for (const char* s : {"petsc", "hypre"})
    if (linalg::poisson_solver_available(s)) return s;
  return "eigen-cg";
}

std::string ppe_backend(const PpeOptions& o, bool on_device) {
  const std::string name = o.solver.empty() ? default_ppe_solver(on_device) : o.solver;
  if (!linalg::poisson_solver_available(name)) {
    std::string have;
    for (const auto& s : linalg::available_poisson_solvers()) have += (have.empty() ? "" : ", ") + s;
    throw std::invalid_argument("water: PPE solver '" + name + "' is not in this build (available: " + have + ")");
  }
  return name;
}

std::string ppe_memory(const std::string& backend, bool on_device) {
  if (!on_device) return "host";
  if (backend == "hypre") return linalg::hypre_has_device() ? "device" : "host";
  if (backend == "petsc") return linalg::petsc_has_device() ? "device" : "host";  // (a CUDA PETSc)
  return "host";
}

linalg::SolverOptions ppe_solver_options(const PpeOptions& o, const std::string& backend, bool on_device) {
  linalg::SolverOptions s;
  s.memory = ppe_memory(backend, on_device) == "device" ? linalg::SolverMemory::device : linalg::SolverMemory::host;
  s.rtol = o.rtol;
  s.atol = o.atol;
  s.max_iterations = o.max_iterations;
  s.setup_interval = o.setup_interval;
  s.verbosity = o.verbosity;
  if (!(o.rtol > 0) && !(o.atol > 0)) throw std::invalid_argument("water: PPE rtol or atol must be > 0");
  if (o.max_iterations < 1) throw std::invalid_argument("water: PPE max_iterations must be >= 1");
  if (o.setup_interval < 1) throw std::invalid_argument("water: PPE setup_interval must be >= 1");
  if (backend == "petsc") {
    s.petsc_options = o.options;
  } else if (backend == "hypre") {
    std::istringstream in(o.options);
    std::string key, val;
    while (in >> key) {
      if (!(in >> val)) throw std::invalid_argument("water: PPE hypre option '" + key + "' has no value");
      try {
        if (key == "-amg_coarsen_type") s.amg_coarsen_type = std::stoi(val);
        else if (key == "-amg_interp_type") s.amg_interp_type = std::stoi(val);
        else if (key == "-amg_relax_type") s.amg_relax_type = std::stoi(val);
        else if (key == "-amg_pmax") s.amg_pmax = std::stoi(val);
        else if (key == "-amg_keep_transpose") s.amg_keep_transpose = std::stoi(val);
        else if (key == "-amg_max_levels") s.amg_max_levels = std::stoi(val);
        else if (key == "-amg_agg_num_levels") s.amg_agg_num_levels = std::stoi(val);
        else if (key == "-amg_coarse_relax_type") s.amg_coarse_relax_type = std::stoi(val);
        else if (key == "-amg_max_coarse_size") s.amg_max_coarse_size = std::stoi(val);
        else if (key == "-amg_strong_threshold") s.amg_strong_threshold = std::stod(val);
        else if (key == "-amg_print_level") s.amg_print_level = std::stoi(val);
        else
          throw std::invalid_argument("water: unknown PPE hypre option '" + key +
                                      "' (known: -amg_coarsen_type -amg_interp_type -amg_relax_type -amg_pmax "
                                      "-amg_keep_transpose -amg_max_levels -amg_agg_num_levels -amg_coarse_relax_type "
                                      "-amg_max_coarse_size -amg_strong_threshold -amg_print_level)");
      } catch (const std::invalid_argument&) {
        throw;
      } catch (const std::exception&) {
        throw std::invalid_argument("water: PPE hypre option '" + key + "' has a bad value '" + val + "'");
      }
    }
  } else if (!o.options.empty()) {
    throw std::invalid_argument("water: the PPE solver '" + backend + "' takes no options string");
  }
  return s;
}

void check_ppe_solver(const PpeOptions& o, bool on_device) {
  const std::string backend = ppe_backend(o, on_device);
  const linalg::SolverOptions opts = ppe_solver_options(o, backend, on_device);
  const Index n = 4;
  linalg::CsrMatrix A;
  A.rows = linalg::RowPartition::serial(n);
  A.row_ids = exec::Array<linalg::GlobalIndex>(exec::MemorySpace::host, n, "ppe check rows");
  A.row_nnz = exec::Array<Index>(exec::MemorySpace::host, n, "ppe check nnz");
  A.offsets = exec::Array<Index>(exec::MemorySpace::host, n + 1, "ppe check offsets");
  A.cols = exec::Array<linalg::GlobalIndex>(exec::MemorySpace::host, 3 * n, "ppe check cols");
  A.values = exec::Array<Real>(exec::MemorySpace::host, 3 * n, "ppe check values");
  Index k = 0;
  for (Index i = 0; i < n; ++i) {
    A.row_ids.data()[i] = i;
    A.offsets.data()[i] = k;
    for (Index j = i - 1; j <= i + 1; ++j) {
      if (j < 0 || j >= n) continue;
      A.cols.data()[k] = j;
      A.values.data()[k] = j == i ? Real(2) : Real(-1);
      ++k;
    }
    A.row_nnz.data()[i] = k - A.offsets.data()[i];
  }
  A.offsets.data()[n] = k;
  A.nnz = k;
  exec::Array<Real> b(exec::MemorySpace::host, n, "ppe check b"), x(exec::MemorySpace::host, n, "ppe check x");
  for (Index i = 0; i < n; ++i) b.data()[i] = 1, x.data()[i] = 0;
  try {
    auto solver = linalg::make_poisson_solver(backend, opts);
    if (opts.memory == linalg::SolverMemory::device) {
      const linalg::CsrMatrix Ad = linalg::copy_to(A, exec::MemorySpace::device);
      exec::Array<Real> bd(exec::MemorySpace::device, n, "ppe check b"), xd(exec::MemorySpace::device, n, "ppe check x");
      exec::deep_copy(bd, b);
      exec::deep_copy(xd, x);
      solver->set_matrix(Ad);
      solver->solve(bd, xd);
    } else {
      solver->set_matrix(A);
      solver->solve(b, x);
    }
  } catch (const std::exception& e) {
    throw std::invalid_argument("water.ppe: the PPE solver '" + backend + "' refuses its configuration (solver, options " +
                                (o.options.empty() ? std::string("none") : "'" + o.options + "'") +
                                ") on a four-row test system: " + e.what());
  }
}

}  // namespace geosph::fluid
