#pragma once
// A scalar program of time: values[k] from times[k] on, stepwise or linear in between; before
// times[0] the first value, after the last time the last value. Plain data of fixed capacity, so
// kernels capture it by value. Used by the pore water's pressure zones (recharge steps), the
// solid's surface pressures and its tools' velocity and force programs (docs/case-file.md).
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "geosph/core/types.hpp"

namespace geosph {

struct TimeTable {
  static constexpr int capacity = 16;
  int count = 0;
  bool linear = false;
  Real times[capacity] = {};
  Real values[capacity] = {};

  GEOSPH_HD Real at(Real t) const {
    if (count == 0) return 0;
    if (t <= times[0]) return values[0];
    for (int k = 0; k + 1 < count; ++k) {
      if (t < times[k + 1]) {
        if (!linear) return values[k];
        const Real s = (t - times[k]) / (times[k + 1] - times[k]);
        return values[k] + s * (values[k + 1] - values[k]);
      }
    }
    return values[count - 1];
  }

  /// A table that is the constant v at every time.
  static TimeTable constant(Real v) {
    TimeTable t;
    t.count = 1;
    t.values[0] = v;
    return t;
  }

  /// From parallel lists (times strictly increasing, 1..capacity entries); throws
  /// std::invalid_argument naming what is wrong.
  static TimeTable from(const std::vector<double>& times, const std::vector<double>& values, bool linear) {
    if (times.empty() || times.size() != values.size())
      throw std::invalid_argument("expected as many values as times (at least one)");
    if (times.size() > std::size_t(capacity))
      throw std::invalid_argument("at most " + std::to_string(capacity) + " entries");
    TimeTable t;
    t.count = int(times.size());
    t.linear = linear;
    for (std::size_t k = 0; k < times.size(); ++k) {
      if (k > 0 && !(times[k] > times[k - 1])) throw std::invalid_argument("times must increase strictly");
      t.times[k] = Real(times[k]);
      t.values[k] = Real(values[k]);
    }
    return t;
  }
};

}  // namespace geosph
