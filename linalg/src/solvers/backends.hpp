#pragma once
// Factories of the optional backends (each in its own translation unit, built when its library
// is in the build).
#include <memory>

#include "geosph/linalg/poisson_solver.hpp"

namespace geosph::linalg::detail {
std::unique_ptr<PoissonSolver> make_petsc_solver(const SolverOptions& o);
std::unique_ptr<PoissonSolver> make_hypre_solver(const SolverOptions& o);
bool hypre_device_build();
// hypre initialised for the process (HYPRE_Initialize once, HYPRE_Finalize at exit): before any
// hypre call, also the petsc backend's (hypre_solver.cpp).
void ensure_hypre_runtime();
bool petsc_device_built();
}  // namespace geosph::linalg::detail
