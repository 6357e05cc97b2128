// Cavitation limit (WaterParams::cavitation_pressure, docs/fluid.md "Cavitation"). A saturated
// column pulled up at its top row, nearly undrained (k = 1e-8 m/s), no gravity: the water takes
// the tension, p = -p0 below the drained top row (the undrained response, as V7's loaded column
// gives +p0). Without a limit p reaches about -p0; with the limit at -p0/2 no particle ends a step
// below -p0/2 (to solver round-off: the held rows are written exactly), rows sit at the limit, and
// the run stays finite.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "geosph/coupling/coupled_stepper.hpp"
#include "geosph/coupling/seepage.hpp"
#include "geosph_test/soil_column.hpp"

using namespace geosph;
using namespace soil_column;

namespace {

struct Pulled {
  double p_min = 0;    // / p0
  int at_limit = 0;    // particles with p = the limit (to 1e-9 p0)
  bool finite = true;
};

Pulled pull(bool cavitation, double limit_over_p0, int steps) {
  const double p0 = 1e4;
  Spec s;
  s.d = 0.02;
  s.H = 0.6;
  s.E = 1e7;
  s.nu = 0.3;
  s.n0 = 0.3;
  s.gravity = false;
  auto wp = water_params<2>(s, 1e-8);
  wp.cavitation = cavitation;
  wp.cavitation_pressure = Real(limit_over_p0 * p0);
  LoadedColumn c = make_loaded_column<exec::Serial>(s, +p0, wp);  // pulled upwards: tension
  for (int n = 0; n < steps; ++n) c.cs->step(c.dt);
  Pulled r;
  auto h = c.solid->host_copy();
  auto p = h.template get<Real>(fluid::field::pressure);
  auto v = h.template get<Vec<2>>(geosph::field::velocity);
  for (Index i = 0; i < h.size(); ++i) {
    if (!std::isfinite(p[i]) || !v[i].allFinite()) r.finite = false;
    r.p_min = std::min(r.p_min, double(p[i]) / p0);
    if (cavitation && std::abs(double(p[i]) / p0 - limit_over_p0) < 1e-9) ++r.at_limit;
  }
  return r;
}

TEST(CouplingCavitation, PulledColumnHoldsTheCavitationPressure) {
  const Pulled free = pull(false, 0, 100);
  const Pulled held = pull(true, -0.5, 100);
  std::printf("[ measured ] no limit: p_min %.3f p0 | limit -0.5 p0: p_min %.6f p0, %d particles at the limit\n", free.p_min,
              held.p_min, held.at_limit);
  ASSERT_TRUE(free.finite);
  ASSERT_TRUE(held.finite);
  EXPECT_LT(free.p_min, -0.8) << "the pulled column should put the water in tension: the test would show nothing";
  EXPECT_GE(held.p_min, -0.5 - 1e-9);
  EXPECT_GT(held.at_limit, 0);
}

}  // namespace
