#include "info.hpp"

#include <omp.h>

#include <fmt/format.h>

#include "build_info.hpp"
#include "geosph/core/exec/spaces.hpp"
#include "geosph/core/versions.hpp"
#include "geosph/fluid/ppe.hpp"

namespace geosph::app {

void print_info(std::ostream& os) {
  os << fmt::format("geosph {} (git {})\n", build_info::version, build_info::git_revision);
  os << fmt::format("build: {} with {}, precision {}\n", build_info::build_type, build_info::compiler,
                    build_info::precision);
  os << "backends:\n";
  os << "  serial: yes\n";
  os << fmt::format("  openmp: yes ({} threads)\n", omp_get_max_threads());
#if defined(GEOSPH_HAVE_CUDA)
  os << fmt::format("  cuda: built (nvcc {}, sm {})\n", build_info::cuda_compiler, build_info::cuda_architectures);
  const auto devices = cuda_devices();
  if (devices.empty()) os << "    no CUDA device visible\n";
  for (const auto& d : devices) os << "    device " << d << "\n";
#else
  os << "  cuda: not in this build\n";
#endif
  os << "dependencies:\n";
  for (const auto& [name, version] : dependency_versions()) os << fmt::format("  {}: {}\n", name, version);
  os << fmt::format("  PETSc: {}\n  hypre: {}\n", build_info::petsc, build_info::hypre);
  // The PPE solver a water case gets when it names none, and where it keeps its data.
  const std::string host = fluid::default_ppe_solver(false);
  os << fmt::format("pore-water PPE (water.ppe.solver = \"default\"):\n  host runs: {} ({} memory)\n", host,
                    fluid::ppe_memory(host, false));
#if defined(GEOSPH_HAVE_CUDA)
  try {
    const std::string dev = fluid::default_ppe_solver(true);
    os << fmt::format("  cuda runs: {} ({} memory)\n", dev, fluid::ppe_memory(dev, true));
  } catch (const std::exception&) {
    os << "  cuda runs: refused (no CUDA-built hypre; scripts/build-hypre-cuda.sh, docs/building.md), "
          "unless the case names a host solver\n";
  }
#endif
}

}  // namespace geosph::app
