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
std::string ppe_backend(const PpeOptions& o, bool on_device);

/// linalg options for `backend`: tolerances, setup interval, and the options string (petsc:
/// options database; hypre: -amg_* keys; eigen-cg: none). Throws std::invalid_argument with the
/// offending token for a malformed hypre string or a string given to eigen-cg.
linalg::SolverOptions ppe_solver_options(const PpeOptions& o, const std::string& backend);

}  // namespace geosph::fluid
