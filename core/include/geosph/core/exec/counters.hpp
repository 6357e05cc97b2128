#pragma once
// What the backends do that costs a GPU step its latency, counted process-wide: passes launched
// (exec::for_each: one kernel on the Cuda space, one parallel loop on the host), results brought
// back to the host (reductions, counts, scans: each waits for the device), and copies between
// memory spaces. The runner reports them per step of the time loop (run.json
// performance.per_step); tests hold a step to the round trips its algorithm needs. Work inside
// libraries (hypre's and PETSc's kernels and their own synchronisations) is not counted.
#include <atomic>
#include <cstdint>

namespace geosph::exec {

struct CounterValues {
  std::int64_t passes = 0;      // for_each calls
  std::int64_t host_results = 0;  // reduce_*, count_nonzero, exclusive_scan (a host round trip each)
  std::int64_t copies = 0;      // copy_bytes between spaces, or within device memory
  CounterValues operator-(const CounterValues& o) const {
    return {passes - o.passes, host_results - o.host_results, copies - o.copies};
  }
  CounterValues& operator+=(const CounterValues& o) {
    passes += o.passes;
    host_results += o.host_results;
    copies += o.copies;
    return *this;
  }
};

namespace detail {
struct Counters {
  std::atomic<std::int64_t> passes{0}, host_results{0}, copies{0};
};
Counters& counters();
}  // namespace detail

inline void count_pass() { detail::counters().passes.fetch_add(1, std::memory_order_relaxed); }
inline void count_host_result() { detail::counters().host_results.fetch_add(1, std::memory_order_relaxed); }
inline void count_copy() { detail::counters().copies.fetch_add(1, std::memory_order_relaxed); }

/// The counts since the process started (take differences around what you measure).
inline CounterValues counter_values() {
  auto& c = detail::counters();
  return {c.passes.load(std::memory_order_relaxed), c.host_results.load(std::memory_order_relaxed),
          c.copies.load(std::memory_order_relaxed)};
}

}  // namespace geosph::exec
