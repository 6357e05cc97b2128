#pragma once
// The probe half of the run's watchdog (issue 26): a probe row whose value is NaN or infinite
// stops the run like a non-finite field does, except the columns that read NaN by design (a point
// probe whose particle was excavated: Runnable::vanished_probe_columns).
#include <cmath>
#include <string>
#include <vector>

#include <algorithm>

namespace geosph::app {

/// The first probe column (by `names`, "<index>" past their end) whose value is not finite and is
/// not among `vanished`; "" when every value is finite or vanished.
inline std::string first_non_finite_probe(const std::vector<double>& values, const std::vector<std::string>& names,
                                          const std::vector<std::string>& vanished) {
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (std::isfinite(values[k])) continue;
    const std::string name = k < names.size() ? names[k] : std::to_string(k);
    if (std::find(vanished.begin(), vanished.end(), name) == vanished.end()) return name;
  }
  return "";
}

}  // namespace geosph::app
