#pragma once
// Drivers of the demonstration case, written once for every space.
#include <chrono>
#include <cmath>

#include "geosph/scene/demo_stepper.hpp"
#include "geosph/core/exec/algorithms.hpp"
#include "geosph/core/exec/for_each.hpp"
#include "geosph/core/kernel/summation.hpp"
#include "geosph/core/neighbours/neighbour_list.hpp"
#include "geosph/core/particles/reorder.hpp"

namespace geosph::scene {

/// Rigid motion of one particle over dt: exact rotation about the z axis through c by w dt, then
/// a translation by u dt; the velocity is that of the rigid field at the new position.
template <int D>
GEOSPH_HD void rigid_motion(Vec<D>& x, Vec<D>& v, Real w, const Vec<D>& c, const Vec<D>& u, Real dt) {
  const Real a = w * dt, ca = cos(a), sa = sin(a);
  Vec<D> r = x - c;
  const Real rx = ca * r[0] - sa * r[1], ry = sa * r[0] + ca * r[1];
  r[0] = rx;
  r[1] = ry;
  x = c + r + dt * u;
  v = u;
  v[0] += -w * r[1];
  v[1] += w * r[0];
}

template <int D, class Space>
class DemoStepperImpl final : public DemoStepper<D> {
  using clock = std::chrono::steady_clock;

 public:
  DemoStepperImpl(const ParticleSet<D>& host, const DemoParams& p)
      : ps_(host.copy_to(Space::memory)),
        kernel_(CubicSpline<D>::from_spacing(Real(p.spacing), Real(p.radius_factor))),
        ul_(Real(p.radius_factor * p.spacing), Real(p.skin_factor * p.spacing)),
        motion_(p.motion) {
    if (!ps_.has("density")) ps_.template add<Real>("density");
    // Reorder by cell once so that neighbours are close in memory.
    nbr::CellList<D> cells;
    nbr::build_cell_list<D>(Space{}, exec::View<const Vec<D>>(ps_.template get<Vec<D>>(field::position)),
                            kernel_.radius(), cells);
    reorder_particles(Space{}, ps_, exec::View<const Index>{cells.order.data(), ps_.size()});
    update_neighbours();
    gather();
  }

  void step(double dt) override {
    auto t0 = clock::now();
    auto x = ps_.template get<Vec<D>>(field::position);
    auto v = ps_.template get<Vec<D>>(field::velocity);
    const Real w = Real(motion_.angular_velocity), h = Real(dt);
    Vec<D> c, u;
    for (int k = 0; k < D; ++k) {
      c[k] = Real(motion_.centre[k]);
      u[k] = Real(motion_.velocity[k]);
    }
    exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) { rigid_motion<D>(x[i], v[i], w, c, u, h); });
    exec::fence(Space{});
    times_.motion += seconds(t0);
    update_neighbours();
    gather();
  }

  ParticleSet<D> host_copy() const override { return ps_.to_host(); }

  bool all_finite() const override {
    const auto x = ps_.template get<Vec<D>>(field::position);
    const auto rho = ps_.template get<Real>("density");
    // A sum propagates NaN and inf: finite sums mean finite fields.
    const exec::View<const Real> xs{reinterpret_cast<const Real*>(x.data()), x.size() * D};
    return std::isfinite(exec::reduce_sum(Space{}, xs)) && std::isfinite(exec::reduce_sum(Space{}, rho));
  }
  Index size() const override { return ps_.size(); }
  std::int64_t neighbour_builds() const override { return ul_.builds(); }
  std::int64_t neighbour_entries() const override { return ul_.list().entries; }
  const PhaseTimes& times() const override { return times_; }

  typename DemoStepper<D>::Stats density_stats() override {
    const Index n = ps_.size();
    if (n == 0) return {};
    auto rho = ps_.template get<Real>("density");
    if (work_.size() != n) work_ = exec::Array<Real>(Space::memory, n, "density stats");
    auto w = work_.view();
    exec::for_each(Space{}, n, [=] GEOSPH_HD(Index i) { w[i] = -rho[i]; });
    typename DemoStepper<D>::Stats s;
    s.min = -exec::reduce_max(Space{}, exec::View<const Real>(w));
    s.max = exec::reduce_max(Space{}, exec::View<const Real>(rho));
    s.mean = exec::reduce_sum(Space{}, exec::View<const Real>(rho)) / n;
    return s;
  }

  // Public only because nvcc's extended lambdas may not live in private member functions.
  void update_neighbours() {
    auto t0 = clock::now();
    ul_.update(Space{}, exec::View<const Vec<D>>(ps_.template get<Vec<D>>(field::position)), nbr::AllPairs{});
    exec::fence(Space{});
    times_.neighbours += seconds(t0);
  }
  void gather() {
    auto t0 = clock::now();
    const DensitySummation<D> sum{ps_.template get<Vec<D>>(field::position), ps_.template get<Real>(field::mass), kernel_};
    auto rho = ps_.template get<Real>("density");
    const Index* off = ul_.list().offsets.data();
    const Index* nb = ul_.list().indices.data();
    exec::for_each(Space{}, ps_.size(), [=] GEOSPH_HD(Index i) { rho[i] = sum(i, nb, off[i], off[i + 1]); });
    exec::fence(Space{});
    times_.gather += seconds(t0);
  }

 private:
  static double seconds(clock::time_point t0) {
    return std::chrono::duration<double>(clock::now() - t0).count();
  }

  ParticleSet<D> ps_;
  CubicSpline<D> kernel_;
  nbr::VerletList<D> ul_;
  DemoMotion motion_;
  PhaseTimes times_;
  exec::Array<Real> work_;
};

template <int D, class Space>
std::unique_ptr<DemoStepper<D>> make_demo_stepper(const ParticleSet<D>& host, const DemoParams& p) {
  return std::make_unique<DemoStepperImpl<D, Space>>(host, p);
}

}  // namespace geosph::scene

#define GEOSPH_INSTANTIATE_DEMO(SPACE)                                                          \
  template std::unique_ptr<geosph::scene::DemoStepper<2>> geosph::scene::make_demo_stepper<2, SPACE>( \
      const geosph::ParticleSet<2>&, const geosph::scene::DemoParams&);                          \
  template std::unique_ptr<geosph::scene::DemoStepper<3>> geosph::scene::make_demo_stepper<3, SPACE>( \
      const geosph::ParticleSet<3>&, const geosph::scene::DemoParams&);
