#pragma once
// Factories of the optional backends (each in its own translation unit, built when its library
// is in the build).
#include <memory>

#include "geosph/linalg/poisson_solver.hpp"

namespace geosph::linalg::detail {
std::unique_ptr<PoissonSolver> make_petsc_solver(const SolverOptions& o);
std::unique_ptr<PoissonSolver> make_hypre_solver(const SolverOptions& o);
bool hypre_device_build();
bool petsc_device_built();
}  // namespace geosph::linalg::detail
