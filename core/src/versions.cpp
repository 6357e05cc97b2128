#include "geosph/core/versions.hpp"

#include <hdf5.h>
#include <thrust/version.h>

#include <Eigen/Core>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#if defined(GEOSPH_HAVE_CUDA)
#include "exec/device_memory.hpp"
#endif

namespace geosph {

std::vector<std::pair<std::string, std::string>> dependency_versions() {
  unsigned h_major = 0, h_minor = 0, h_rel = 0;
  H5get_libversion(&h_major, &h_minor, &h_rel);
  return {
      {"Eigen", fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
      {"HDF5", fmt::format("{}.{}.{}", h_major, h_minor, h_rel)},
      {"Thrust", fmt::format("{}.{}.{}", THRUST_MAJOR_VERSION, THRUST_MINOR_VERSION, THRUST_SUBMINOR_VERSION)},
      {"fmt", fmt::format("{}.{}.{}", FMT_VERSION / 10000, FMT_VERSION / 100 % 100, FMT_VERSION % 100)},
      {"toml++", fmt::format("{}.{}.{}", TOML_LIB_MAJOR, TOML_LIB_MINOR, TOML_LIB_PATCH)},
      {"nlohmann/json", fmt::format("{}.{}.{}", NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR,
                                    NLOHMANN_JSON_VERSION_PATCH)},
  };
}

std::vector<std::string> cuda_devices() {
#if defined(GEOSPH_HAVE_CUDA)
  return exec::cuda_detail::describe_devices();
#else
  return {};
#endif
}

}  // namespace geosph
