#pragma once
// Body of the pass-times tests (exec/pass_times.hpp), templated on the space: host spaces in
// pass_times_test.cpp, Cuda in tests/gpu/pass_times_gpu_test.cu (a .cu: it launches for_each).
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>

#include "geosph/core/exec/for_each.hpp"
#include "geosph/core/exec/memory.hpp"
#include "geosph/core/exec/pass_times.hpp"

namespace geosph_test {

/// Waits `ns` nanoseconds where it runs: on the GPU by the global timer, on the host by the clock.
GEOSPH_HD inline void spin_for_ns(long long ns) {
#if defined(__CUDA_ARCH__)
  unsigned long long t0, t;
  asm volatile("mov.u64 %0, %%globaltimer;" : "=l"(t0));
  do {
    asm volatile("mov.u64 %0, %%globaltimer;" : "=l"(t));
  } while ((long long)(t - t0) < ns);
#else
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::nanoseconds(ns)) {
  }
#endif
}

inline const geosph::exec::PassTime* find_site(const geosph::exec::PassTimes& t, int line) {
  const std::string tail = "pass_times_test_body.hpp:" + std::to_string(line);
  for (const auto& s : t.sites)
    if (s.site.size() >= tail.size() && s.site.compare(s.site.size() - tail.size(), tail.size(), tail) == 0) return &s;
  return nullptr;
}

/// Two call sites, one launched three times: each is named by its file and line (relative to
/// the source tree) with its launch count; a pass that waits 20 ms where it runs is timed at
/// least that (and below 2 s: a stray second would be a unit error); the passes' sum is the
/// busy time; a collect starts a new tally; with the times off nothing is recorded. On the GPU
/// the device's idle time between two kernels the host held 30 ms apart is the time between.
template <class Space>
void check_pass_times() {
  using namespace geosph;
  using namespace geosph::exec;
  const bool was_on = pass_times_on();
  set_pass_times(true);
  clear_pass_times();
  Array<Index> a(Space::memory, 1000, "pass times");
  auto v = a.view();
  const int line_short = __LINE__ + 2;
  for (int r = 0; r < 3; ++r)
    for_each(Space{}, 1000, [=] GEOSPH_HD(Index i) { v[i] = i; });
  fence(Space{});
  std::this_thread::sleep_for(std::chrono::milliseconds(30));  // the device idles (GPU: "between")
  const int line_wait = __LINE__ + 1;
  for_each(Space{}, 1, [=] GEOSPH_HD(Index) { spin_for_ns(20000000); });
  const PassTimes t = collect_pass_times();
  set_pass_times(was_on);
  const PassTime* s = find_site(t, line_short);
  const PassTime* w = find_site(t, line_wait);
  ASSERT_NE(s, nullptr) << "no site at line " << line_short;
  ASSERT_NE(w, nullptr) << "no site at line " << line_wait;
  EXPECT_EQ(s->launches, 3);
  EXPECT_EQ(w->launches, 1);
  EXPECT_EQ(s->site.rfind("tests/unit/core/exec/", 0), 0u) << s->site << ": not relative to the source tree";
  EXPECT_GE(w->seconds, 0.020);
  EXPECT_LT(w->seconds, 2.0);
  EXPECT_EQ(t.sites.front().site, w->site) << "largest first";
  double sum = 0;
  for (const auto& x : t.sites) sum += x.seconds;
  EXPECT_DOUBLE_EQ(t.busy_seconds, sum);
  if (Space::memory == MemorySpace::device) {
    EXPECT_GE(t.between_seconds, 0.025);  // the host's 30 ms sleep, on the device's clock
  } else {
    EXPECT_EQ(t.between_seconds, 0.0);
  }
  EXPECT_TRUE(collect_pass_times().sites.empty()) << "a collect starts a new tally";
  set_pass_times(false);
  for_each(Space{}, 1000, [=] GEOSPH_HD(Index i) { v[i] = 2 * i; });
  fence(Space{});
  EXPECT_TRUE(collect_pass_times().sites.empty()) << "off: nothing recorded";
  set_pass_times(was_on);
}

}  // namespace geosph_test
