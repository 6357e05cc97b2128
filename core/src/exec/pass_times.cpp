#include "geosph/core/exec/pass_times.hpp"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <utility>

namespace geosph::exec {

namespace {
std::atomic<bool>& flag() {
  static std::atomic<bool> on{[] {
    const char* e = std::getenv("GEOSPH_PASS_TIMES");
    return e && *e && std::string(e) != "0";
  }()};
  return on;
}

// The tally. Sites are keyed by the file literal's address and the line (one lookup a pass);
// the same file reached through two translation units may have two addresses, merged by name
// at collect.
struct Tally {
  std::mutex m;
  std::map<std::pair<const char*, int>, int> index;
  std::vector<PassTime> sites;
  double between = 0;
};
Tally& tally() {
  static Tally t;
  return t;
}

// A site named relative to the source tree: __builtin_FILE gives the path the compiler was
// given (absolute in CMake builds).
std::string site_name(const char* file, int line) {
  // (normalised: an include through "../" names the file where it is)
  std::string f = std::filesystem::path(file).lexically_normal().string();
#if defined(GEOSPH_SOURCE_ROOT)
  const std::string root = GEOSPH_SOURCE_ROOT;
  if (!root.empty() && f.compare(0, root.size(), root) == 0) f = f.substr(root.size());
#endif
  return f + ":" + std::to_string(line);
}
}  // namespace

bool pass_times_on() { return flag().load(std::memory_order_relaxed); }
void set_pass_times(bool on) { flag().store(on, std::memory_order_relaxed); }

long long PassTimes::launches() const {
  long long n = 0;
  for (const auto& s : sites) n += s.launches;
  return n;
}

namespace detail {
int pass_site(const char* file, int line) {
  auto& t = tally();
  std::lock_guard<std::mutex> lock(t.m);
  const auto key = std::make_pair(file, line);
  const auto it = t.index.find(key);
  if (it != t.index.end()) return it->second;
  const int i = int(t.sites.size());
  t.sites.push_back({site_name(file, line), 0, 0.0});
  t.index.emplace(key, i);
  return i;
}

void add_pass_time(int site, double seconds) {
  auto& t = tally();
  std::lock_guard<std::mutex> lock(t.m);
  t.sites[std::size_t(site)].launches += 1;
  t.sites[std::size_t(site)].seconds += seconds;
}

void add_time_between(double seconds) {
  auto& t = tally();
  std::lock_guard<std::mutex> lock(t.m);
  t.between += seconds;
}

#if !defined(GEOSPH_HAVE_CUDA)
void cuda_resolve_pass_events() {}
#endif
}  // namespace detail

PassTimes collect_pass_times() {
  detail::cuda_resolve_pass_events();
  auto& t = tally();
  std::lock_guard<std::mutex> lock(t.m);
  PassTimes r;
  std::map<std::string, PassTime> by_name;
  for (const auto& s : t.sites) {
    if (s.launches == 0) continue;
    auto& m = by_name[s.site];
    m.site = s.site;
    m.launches += s.launches;
    m.seconds += s.seconds;
  }
  for (auto& [name, s] : by_name) {
    r.busy_seconds += s.seconds;
    r.sites.push_back(std::move(s));
  }
  std::stable_sort(r.sites.begin(), r.sites.end(), [](const PassTime& a, const PassTime& b) { return a.seconds > b.seconds; });
  r.between_seconds = t.between;
  for (auto& s : t.sites) s.launches = 0, s.seconds = 0;
  t.between = 0;
  return r;
}

void clear_pass_times() { (void)collect_pass_times(); }

}  // namespace geosph::exec
