#include "geosph/core/exec/spaces.hpp"

#include <cstdlib>
#include <stdexcept>
#include <string>

#if defined(GEOSPH_HAVE_CUDA)
#include "device_memory.hpp"
#endif

namespace geosph::exec {

namespace {
bool& phase_fences_flag() {
  static bool on = [] {
    const char* e = std::getenv("GEOSPH_PROFILE");
    return e && *e && std::string(e) != "0";
  }();
  return on;
}
}  // namespace

bool phase_fences() { return phase_fences_flag(); }
void set_phase_fences(bool on) { phase_fences_flag() = on; }

void fence(Backend b) {
#if defined(GEOSPH_HAVE_CUDA)
  if (b == Backend::cuda) fence(Cuda{});
#else
  (void)b;
#endif
}

Backend parse_backend(const std::string& name) {
  if (name == "serial") return Backend::serial;
  if (name == "cpu" || name == "openmp") return Backend::openmp;
  if (name == "cuda" || name == "gpu") return Backend::cuda;
  throw std::invalid_argument("unknown device '" + name + "' (expected cpu, serial or cuda)");
}

std::string to_string(Backend b) {
  switch (b) {
    case Backend::serial: return "serial";
    case Backend::openmp: return "openmp";
    case Backend::cuda: return "cuda";
  }
  return "?";
}

MemorySpace memory_of(Backend b) {
  return b == Backend::cuda ? MemorySpace::device : MemorySpace::host;
}

int select_cuda_device(int index) {
#if defined(GEOSPH_HAVE_CUDA)
  const int n = cuda_detail::device_count();
  if (n <= 0) return -1;
  const int d = ((index % n) + n) % n;
  cuda_detail::set_device(d);
  return d;
#else
  (void)index;
  return -1;
#endif
}

bool cuda_available() {
#if defined(GEOSPH_HAVE_CUDA)
  return cuda_detail::device_count() > 0;
#else
  return false;
#endif
}

}  // namespace geosph::exec
