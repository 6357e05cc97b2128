#pragma once
// Versions of the libraries this build of geosph::core was compiled against, and the devices it
// can see (for `geosph info` and run metadata).
#include <string>
#include <utility>
#include <vector>

namespace geosph {
std::vector<std::pair<std::string, std::string>> dependency_versions();
/// One line per visible CUDA device ("0: NVIDIA H100 80GB HBM3, sm_90, 79.2 GiB"); empty
/// without CUDA or without a device.
std::vector<std::string> cuda_devices();
}  // namespace geosph
