#pragma once
// Execution spaces. A space says where a loop runs and which memory its data lives in.
// Serial: one host thread (deterministic debugging). OpenMP: host threads. Cuda: the GPU.
#include <string>

namespace geosph::exec {

enum class MemorySpace { host, device };

struct Serial {
  static constexpr MemorySpace memory = MemorySpace::host;
  static constexpr const char* name = "serial";
};
struct OpenMP {
  static constexpr MemorySpace memory = MemorySpace::host;
  static constexpr const char* name = "openmp";
};
struct Cuda {
  static constexpr MemorySpace memory = MemorySpace::device;
  static constexpr const char* name = "cuda";
  /// Threads a block of exec::for_each's kernels (what exec::store_coalesced's staging is sized for).
  static constexpr int block = 256;
};

/// Run-time choice of space (command line `--device`, tests).
enum class Backend { serial, openmp, cuda };

Backend parse_backend(const std::string& name);  // throws std::invalid_argument
std::string to_string(Backend b);
MemorySpace memory_of(Backend b);
bool cuda_available();  // built with CUDA and a device is visible
/// Makes GPU `index mod count` this process's current device (one GPU a rank: the node's ranks
/// take its GPUs in turn, several ranks share one where there are fewer); returns the device
/// taken, -1 without CUDA or a device. Before the process's first other CUDA call.
int select_cuda_device(int index);

/// Wait until all work launched in the space has finished (timing, host reads). Host spaces
/// finish their loops before returning, so theirs is a no-op; fence(Cuda) exists in CUDA builds.
inline void fence(Serial) {}
inline void fence(OpenMP) {}
void fence(Cuda);

/// Whether the steppers fence the space at each of their phase timers (`geosph run --profile`,
/// or GEOSPH_PROFILE=1 in the environment), so that a phase's time is the device's time in it.
/// Off by default: on a GPU each fence drains the queue and exposes the next launch's latency
/// and the last wave's tail, which a run without timers overlaps (docs/performance.md, "Phase
/// fences"); the phases are then the host's time in each (launches), not the GPU's. On the host
/// spaces a fence is nothing, and the phases are the same either way.
bool phase_fences();
void set_phase_fences(bool on);
/// fence of the run-time backend's space (the program's output points: the steps' queued work
/// is the steps' time, not the output's).
void fence(Backend b);
/// fence(space) where phase_fences() asks for it.
template <class Space>
void phase_fence(Space space) {
  if (phase_fences()) fence(space);
}

}  // namespace geosph::exec
