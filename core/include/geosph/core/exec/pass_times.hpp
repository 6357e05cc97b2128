#pragma once
// Pass times by call site (`geosph run --pass-times`, or GEOSPH_PASS_TIMES=1; issue 20): the time
// of every exec::for_each, summed by the source line that called it, measured where the pass
// runs. On the host a clock around the loop. On the GPU two CUDA events around the kernel, in
// the stream's order: nothing waits for them until the times are collected, so the steps keep
// their overlap of one kernel's launch with the previous one's run (the phase timers' fences,
// exec::phase_fences, drain the queue instead). There the time between one timed kernel's end
// and the next one's start is summed too: the device's other work (reductions, copies, the
// libraries' kernels) and its idle time, what a step spends outside our passes.
//
// Off by default; when off a pass pays one call that loads a flag. A pass's call site comes from
// __builtin_FILE / __builtin_LINE as default arguments of for_each (evaluated where it is called).
#include <chrono>
#include <string>
#include <vector>

namespace geosph::exec {

bool pass_times_on();
void set_pass_times(bool on);

struct PassTime {
  std::string site;  // file:line of the for_each call, relative to the source tree
  long long launches = 0;
  double seconds = 0;
};

struct PassTimes {
  std::vector<PassTime> sites;  // largest time first
  double busy_seconds = 0;      // the passes' times summed
  // GPU: the gaps between consecutive timed kernels summed (other device work and idle time);
  // host: 0 (a host pass starts when the host gets to it).
  double between_seconds = 0;
  long long launches() const;
};

/// The times since the last collect or clear (waits for the device where kernels were timed),
/// and starts a new tally.
PassTimes collect_pass_times();
void clear_pass_times();

namespace detail {
/// A site's index in the tally (registered on first use; thread-safe).
int pass_site(const char* file, int line);
void add_pass_time(int site, double seconds);
void add_time_between(double seconds);

/// Times one host pass (for_each on Serial and OpenMP) when pass times are on.
class HostPassTimer {
 public:
  HostPassTimer(const char* file, int line) : site_(pass_times_on() ? pass_site(file, line) : -1) {
    if (site_ >= 0) start_ = std::chrono::steady_clock::now();
  }
  ~HostPassTimer() {
    if (site_ >= 0) add_pass_time(site_, std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  }
  HostPassTimer(const HostPassTimer&) = delete;
  HostPassTimer& operator=(const HostPassTimer&) = delete;

 private:
  int site_;
  std::chrono::steady_clock::time_point start_;
};

/// The GPU's side (pass_times_cuda.cu, CUDA builds): an event recorded before a kernel's launch
/// and one after, on the default stream; resolved in batches and at collect.
void cuda_pass_begin(int site);
void cuda_pass_end();
/// Waits for the recorded events and adds their times to the tally (collect_pass_times).
void cuda_resolve_pass_events();
}  // namespace detail

}  // namespace geosph::exec
