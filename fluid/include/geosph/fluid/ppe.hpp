#pragma once
// The PPE's solver set-up: PpeOptions (water.hpp) -> linalg::SolverOptions. The operator is
// linalg's (assemble_laplacian, morris_lattice_normalised) over the wet pairs only; see
// docs/fluid.md "PPE".
#include <string>

#include "geosph/fluid/water.hpp"
#include "geosph/linalg/poisson_solver.hpp"

namespace geosph::fluid {

/// The backend PpeOptions::solver names, or default_ppe_solver(on_device) when empty; throws
/// std::invalid_argument naming the backends of this build when it is not available.
/// On the device (on_device) with no CUDA-built hypre the default is refused (throws, naming the
/// missing piece and how to build it) rather than falling back to a host solve; a host solver
/// named in `o.solver` is still taken.
std::string ppe_backend(const PpeOptions& o, bool on_device);

/// Where `backend` keeps the PPE's matrix, vectors and AMG hierarchy in a run on the device
/// (on_device) or the host: "device" on the device for hypre with a CUDA-built hypre and for petsc
/// with a CUDA-built PETSc, else "host" (eigen-cg always solves in host memory; the device arrays
/// are copied).
std::string ppe_memory(const std::string& backend, bool on_device);

/// linalg options for `backend`: tolerances, setup interval, the options string (petsc:
/// options database; hypre: -amg_* keys; eigen-cg: none) and the memory ppe_memory names for a run
/// on the device (on_device) or the host (a petsc solver left at `automatic` solves on the host,
/// so a GPU run must say device). Throws std::invalid_argument with the offending token for a
/// malformed hypre string or a string given to eigen-cg.
linalg::SolverOptions ppe_solver_options(const PpeOptions& o, const std::string& backend, bool on_device = false);

/// Builds the PPE's solver as a run would and solves a four-row test system with it (a 1D
/// Dirichlet Laplacian, in the memory the run would use), so that a configuration the backend
/// refuses only when it first solves (a PETSc options string naming an unknown KSP or PC type,
/// say) is bad input before anything runs: `geosph check` and `run` then refuse it alike.
/// Throws std::invalid_argument naming the backend and its complaint. One process only (the
/// test system is not split over ranks).
void check_ppe_solver(const PpeOptions& o, bool on_device);

}  // namespace geosph::fluid
