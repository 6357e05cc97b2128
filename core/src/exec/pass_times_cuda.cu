// The GPU's pass times (pass_times.hpp): two events a kernel on the default stream, resolved
// in batches (a batch's resolve waits for its last event: one wait in 4096 kernels) and at
// collect. The gap from one kernel's end event to the next one's start event is the device's
// time between our passes.
#include <mutex>
#include <vector>

#include "geosph/core/exec/cuda_check.hpp"
#include "geosph/core/exec/pass_times.hpp"

namespace geosph::exec::detail {

namespace {
struct Record {
  int site;
  cudaEvent_t start, stop;
};

struct Events {
  std::mutex m;
  std::vector<Record> pending;
  std::vector<cudaEvent_t> pool;
  cudaEvent_t last_stop = nullptr;  // the previous batch's last end (for the gap to the next start)
};

Events& events() {
  static Events e;
  return e;
}

cudaEvent_t take(Events& e) {
  if (e.pool.empty()) {
    cudaEvent_t ev;
    GEOSPH_CUDA_CHECK(cudaEventCreate(&ev));
    return ev;
  }
  const cudaEvent_t ev = e.pool.back();
  e.pool.pop_back();
  return ev;
}

constexpr std::size_t batch = 4096;

// Adds the pending records' times to the tally. `keep_last`: the last end event stays for the gap
// to the next batch's first start (a batch resolved because it was full); otherwise (collect) the
// next tally starts without a gap.
void resolve(Events& e, bool keep_last) {
  if (!e.pending.empty()) {
    GEOSPH_CUDA_CHECK(cudaEventSynchronize(e.pending.back().stop));
    for (std::size_t k = 0; k < e.pending.size(); ++k) {
      const Record& r = e.pending[k];
      float ms = 0;
      GEOSPH_CUDA_CHECK(cudaEventElapsedTime(&ms, r.start, r.stop));
      add_pass_time(r.site, 1e-3 * double(ms));
      const cudaEvent_t prev = k == 0 ? e.last_stop : e.pending[k - 1].stop;
      if (prev) {
        float gap = 0;
        GEOSPH_CUDA_CHECK(cudaEventElapsedTime(&gap, prev, r.start));
        add_time_between(1e-3 * double(gap));
      }
    }
    if (e.last_stop) e.pool.push_back(e.last_stop);
    for (std::size_t k = 0; k + 1 < e.pending.size(); ++k) e.pool.push_back(e.pending[k].stop);
    for (const Record& r : e.pending) e.pool.push_back(r.start);
    e.last_stop = e.pending.back().stop;
    e.pending.clear();
  }
  if (!keep_last && e.last_stop) {
    e.pool.push_back(e.last_stop);
    e.last_stop = nullptr;
  }
}
}  // namespace

void cuda_pass_begin(int site) {
  Events& e = events();
  std::lock_guard<std::mutex> lock(e.m);
  if (e.pending.size() >= batch) resolve(e, true);
  const Record r{site, take(e), take(e)};
  GEOSPH_CUDA_CHECK(cudaEventRecord(r.start, 0));
  e.pending.push_back(r);
}

void cuda_pass_end() {
  Events& e = events();
  std::lock_guard<std::mutex> lock(e.m);
  GEOSPH_CUDA_CHECK(cudaEventRecord(e.pending.back().stop, 0));
}

void cuda_resolve_pass_events() {
  Events& e = events();
  std::lock_guard<std::mutex> lock(e.m);
  resolve(e, false);
}

}  // namespace geosph::exec::detail
