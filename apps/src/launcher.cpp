#include "launcher.hpp"

#include <cstdlib>
#include <string>

namespace geosph::app {

namespace {
int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  try {
    return std::stoi(v);
  } catch (...) {
    return fallback;
  }
}
}  // namespace

LauncherRanks launcher_ranks() {
  const char* pairs[][2] = {{"OMPI_COMM_WORLD_SIZE", "OMPI_COMM_WORLD_RANK"}, {"PMI_SIZE", "PMI_RANK"},
                            {"SLURM_STEP_NUM_TASKS", "SLURM_PROCID"}};
  for (const auto& p : pairs)
    if (std::getenv(p[0])) return {env_int(p[0], 1), env_int(p[1], 0)};
  return {};
}

}  // namespace geosph::app
