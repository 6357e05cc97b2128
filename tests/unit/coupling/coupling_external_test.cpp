// The seepage-model interface with an external model: a prescribed hydrostatic pore pressure
// p = rho_w g (H - y) on a saturated column (particle mass rho_sat V0) under gravity. Starting
// from zero stress, a damped geostatic stage must build the effective stress of the buoyant
// weight, sigma'_yy = -(rho_sat - rho_w) g depth, not the total weight; afterwards the column
// stays at rest.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "geosph/coupling/coupled_stepper.hpp"
#include "geosph/coupling/seepage.hpp"
#include "geosph_test/soil_column.hpp"

using namespace geosph;
using namespace soil_column;

namespace {

template <int D>
class Hydrostatic final : public coupling::PorePressureModel<D> {
 public:
  Hydrostatic(double H, double rho_w, double g, bool give_gradient, double scale = 1)
      : H_(H), rho_w_(rho_w), g_(g), grad_(give_gradient), scale_(scale) {}
  typename coupling::PorePressureModel<D>::Provides provides() const override {
    return grad_ ? coupling::PorePressureModel<D>::Provides::pressure_and_gradient
                 : coupling::PorePressureModel<D>::Provides::pressure;
  }
  void evaluate(double, const std::vector<Vec<D>>& x, std::vector<Real>& p, std::vector<Vec<D>>& g) override {
    ++calls;
    for (std::size_t i = 0; i < x.size(); ++i) {
      p[i] = Real(scale_ * rho_w_ * g_ * (H_ - double(x[i][1])));
      g[i] = Vec<D>::Zero();
      g[i][1] = Real(-scale_ * rho_w_ * g_);
    }
  }
  int calls = 0;

 private:
  double H_, rho_w_, g_;
  bool grad_;
  double scale_;
};

struct Result {
  double stress_error = 0;  // max |mean sigma'_yy of two adjacent rows - expected| / (rho' g H)
  double speed_ratio = 0;   // max |v| after the rest period / (g t)
};

template <int D, class Space>
Result run(bool give_gradient, double pressure_scale, int geostatic = 3000, int rest = 1000, int initial_stress = 0) {
  Spec s;
  s.saturated_mass = true;
  s.initial_stress = initial_stress;
  auto ps = make_particles<D>(s);
  auto solid = make_solid<D, Space>(ps, s);
  auto& sp = solid->particles();
  auto model = std::make_shared<Hydrostatic<D>>(s.H, s.rho_w, s.g, give_gradient, pressure_scale);
  coupling::ExternalSeepage<D> seep(sp, model, fluid::make_pressure_force<D, Space>(sp, Real(s.d), Real(1.99)));
  auto cs = coupling::make_coupled_stepper<D, Space>(*solid, &seep);
  const Real dt = solid->stable_dt(Real(0.3));
  cs->geostatic(geostatic, dt, Real(0.02));
  for (int n = 0; n < rest; ++n) cs->step(dt);
  EXPECT_EQ(model->calls, geostatic + rest);
  auto h = solid->host_copy();
  auto tau = h.template get<Mat<D>>(solid::field::kirchhoff_stress);
  auto X = h.template get<Vec<D>>(geosph::field::ref_position);
  auto v = h.template get<Vec<D>>(geosph::field::velocity);
  Result r;
  const double scale = (s.rho_sat() - pressure_scale * s.rho_w) * s.g * s.H;
  // Row means of sigma'_yy (rows k = 0 .. H/d - 1 above the supports).
  const int rows = int(std::lround(s.H / s.d));
  std::vector<double> sum(std::size_t(rows), 0.0), cnt(std::size_t(rows), 0.0);
  for (Index i = 0; i < h.size(); ++i) {
    r.speed_ratio = std::max(r.speed_ratio, double(v[i].norm()) / (s.g * rest * dt));
    const int k = int(std::floor(double(X[i][1]) / s.d));
    if (k < 0 || k >= rows) continue;
    sum[std::size_t(k)] += double(tau[i](1, 1));
    cnt[std::size_t(k)] += 1;
  }
  // Pairs of adjacent rows: the odd-even pattern the solid settles into next to its fixed
  // supports cancels in the pair mean, which is the weight carried across the section between
  // them. The two top rows (truncated kernel) are left out.
  for (int k = 0; k + 1 < rows - 2; ++k) {
    const double mean = 0.5 * (sum[std::size_t(k)] / cnt[std::size_t(k)] + sum[std::size_t(k + 1)] / cnt[std::size_t(k + 1)]);
    const double depth = s.H - (k + 1) * s.d;
    const double expect = -(s.rho_sat() - pressure_scale * s.rho_w) * s.g * depth;
    r.stress_error = std::max(r.stress_error, std::abs(mean - expect) / scale);
  }
  std::printf("[ measured ] stress error %.4f of rho' g H, speed ratio %.2e\n", r.stress_error, r.speed_ratio);
  return r;
}

// Tolerance 2% of rho' g H. The SPH boundary error: the TL force at the free top row sees a
// truncated kernel (about the weight of half a row, d / 2H = 1.7%; the two top rows are left
// out), and next to the fixed support rows the solid settles into an odd-even pattern of +-10%
// decaying over ~10 rows (the same without water: a solid-side boundary effect), which the mean
// of two adjacent rows removes (docs/coupling.md).
TEST(CouplingExternal, HydrostaticModelGivesBuoyantEffectiveStress2D) {
  for (bool grad : {false, true}) {
    const Result r = run<2, exec::Serial>(grad, 1.0);
    EXPECT_LT(r.stress_error, 0.02) << "gradient given: " << grad;
    EXPECT_LT(r.speed_ratio, 0.01) << "gradient given: " << grad;
  }
}

// OpenMP: a short run from the buoyant geostatic state (the long relaxation runs serially).
TEST(CouplingExternal, HydrostaticModelKeepsBuoyantEffectiveStress2DOpenMP) {
  const Result r = run<2, exec::OpenMP>(false, 1.0, 0, 300, 1);
  EXPECT_LT(r.stress_error, 0.02);
  EXPECT_LT(r.speed_ratio, 0.01);
}

// The comparison can fail: without pore pressure the skeleton carries the saturated weight,
// rho_w / rho' = 1000 / 990 = 101% of rho' g H away from the buoyant stress at the base. The same run, checked
// against the buoyant stress, is far off; against the total weight it passes.
TEST(CouplingExternal, WithoutPressureTheSkeletonCarriesTheTotalWeight2D) {
  const Result r = run<2, exec::Serial>(true, 0.0);
  EXPECT_LT(r.stress_error, 0.02);
}

TEST(CouplingExternal, HydrostaticModelGivesBuoyantEffectiveStress3D) {
  const Result r = run<3, exec::Serial>(false, 1.0);
  EXPECT_LT(r.stress_error, 0.02);
  EXPECT_LT(r.speed_ratio, 0.01);
}

// Bad models stop the run, named: a model that returns NaN (p, or its gradient) at one particle
// in its third evaluation, and one that resizes its output. The message names the evaluation,
// the particle and its position; the particle field p keeps the second evaluation's values
// (nothing of the bad one is written), so no silent NaN reaches the forces or the output.
class Faulty final : public coupling::PorePressureModel<2> {
 public:
  enum class Fault { nan_p, inf_gradient, resize };
  Faulty(Fault f, std::size_t particle) : fault_(f), particle_(particle) {}
  Provides provides() const override { return Provides::pressure_and_gradient; }
  void evaluate(double, const std::vector<Vec2>& x, std::vector<Real>& p, std::vector<Vec2>& g) override {
    ++calls;
    for (std::size_t i = 0; i < x.size(); ++i) p[i] = Real(calls * 10 + 1), g[i] = Vec2(0, -1);
    if (calls < 3) return;
    if (fault_ == Fault::nan_p) p[particle_] = std::numeric_limits<Real>::quiet_NaN();
    if (fault_ == Fault::inf_gradient) g[particle_](0) = std::numeric_limits<Real>::infinity();
    if (fault_ == Fault::resize) p.pop_back();
  }
  int calls = 0;

 private:
  Fault fault_;
  std::size_t particle_;
};

TEST(CouplingExternal, AModelReturningNaNOrResizingStopsTheRunNamed) {
  for (auto fault : {Faulty::Fault::nan_p, Faulty::Fault::inf_gradient, Faulty::Fault::resize}) {
    Spec s;
    s.saturated_mass = true;
    auto ps = make_particles<2>(s);
    auto solid = make_solid<2, exec::Serial>(ps, s);
    auto& sp = solid->particles();
    const std::size_t bad = 17;
    auto model = std::make_shared<Faulty>(fault, bad);
    coupling::ExternalSeepage<2> seep(sp, model, fluid::make_pressure_force<2, exec::Serial>(sp, Real(s.d), Real(1.99)));
    auto cs = coupling::make_coupled_stepper<2, exec::Serial>(*solid, &seep);
    const Real dt = solid->stable_dt(Real(0.3));
    cs->step(dt);
    cs->step(dt);
    std::string message;
    try {
      cs->step(dt);
    } catch (const std::runtime_error& e) {
      message = e.what();
    }
    ASSERT_FALSE(message.empty()) << "the third evaluation's fault did not stop the run";
    EXPECT_NE(message.find("evaluation 3"), std::string::npos) << message;
    if (fault == Faulty::Fault::resize) {
      EXPECT_NE(message.find("resized p to"), std::string::npos) << message;
    } else {
      EXPECT_NE(message.find("at particle 17 (x = ("), std::string::npos) << message;
      EXPECT_NE(message.find(fault == Faulty::Fault::nan_p ? "returned p = nan" : "returned grad_p = ("), std::string::npos)
          << message;
    }
    EXPECT_EQ(seep.evaluations(), 3);
    const auto h = solid->host_copy();
    const auto p = h.get<Real>(fluid::field::pressure);
    for (Index i = 0; i < h.size(); ++i) ASSERT_EQ(double(p[i]), 21.0) << "particle " << i << " holds a value of the bad evaluation";
  }
}

}  // namespace
