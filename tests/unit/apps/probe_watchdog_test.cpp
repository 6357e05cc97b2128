// The probe half of the run's watchdog (apps/src/probe_watchdog.hpp, issue 26): a probe value
// that is NaN or infinite names its column, and the run stops on it as on a non-finite field
// (runner.cpp's loop: the same stop, snapshot and exit code 1 that geosph_program_test checks for
// fields). A probe cannot turn non-finite while every field is finite in a healthy run (each is a
// sum or a ratio of finite fields over a positive volume or J, guarded), so the rule is tested
// here, on the values, and the columns that read NaN by design (a point probe whose particle was
// excavated) pass, as they do in a run (CaseLoads.ExcavatedProbeReadsNaNAndTheRunGoesOn).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "probe_watchdog.hpp"

using geosph::app::first_non_finite_probe;

TEST(ProbeWatchdog, NamesTheFirstNonFiniteColumn) {
  const std::vector<std::string> names{"kinetic_energy", "cap_fy", "mid_sxx"};
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(first_non_finite_probe({1.0, 2.0, 3.0}, names, {}), "");
  EXPECT_EQ(first_non_finite_probe({1.0, nan, 3.0}, names, {}), "cap_fy");
  EXPECT_EQ(first_non_finite_probe({1.0, 2.0, -inf}, names, {}), "mid_sxx");
  EXPECT_EQ(first_non_finite_probe({inf, nan, 3.0}, names, {}), "kinetic_energy") << "the first in the row";
}

TEST(ProbeWatchdog, ColumnsThatVanishedByDesignPass) {
  const std::vector<std::string> names{"kinetic_energy", "toe_p", "toe_ux"};
  const double nan = std::nan("");
  EXPECT_EQ(first_non_finite_probe({1.0, nan, nan}, names, {"toe_p", "toe_ux"}), "");
  EXPECT_EQ(first_non_finite_probe({nan, nan, nan}, names, {"toe_p", "toe_ux"}), "kinetic_energy")
      << "a vanished probe does not hide another column";
  EXPECT_EQ(first_non_finite_probe({1.0, 2.0, 3.0, nan}, names, {}), "3") << "a value past the names is named by its index";
}
