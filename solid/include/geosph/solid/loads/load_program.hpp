#pragma once
// What drives a scene from outside, as programs of time (docs/solid.md "Loads and tools"):
//   - surface loads: pressure p_k(t) on the particles of load k (field surface_load), applied by
//     the solid's force pass (surface_pressure_force, tl/detail/passes.hpp);
//   - tools: each velocity component either prescribed, v_c(t), or force-driven: the tool moves
//     as one rigid body under the contact force the scene puts on it, its weight and an applied
//     force F_c(t): M dv/dt = F_contact + M g + F(t) (a plate under a given load).
// Host-side control only: it talks to the solid through SolidStepper (set_surface_pressure,
// set_body_velocity, body_force, body_momentum), so it runs unchanged on every backend. The
// time loop (coupling::CoupledStepper) calls it around the solid's passes of each step.
#include <vector>

#include "geosph/core/math/time_table.hpp"
#include "geosph/solid/tl/tl_solid.hpp"

namespace geosph::solid {

/// One tool body's program.
template <int D>
struct ToolProgram {
  Index body = 0;
  TimeTable velocity[D];   // prescribed components [m/s]
  Index force_driven = 0;  // bit k: component k follows from the force balance instead
  TimeTable force[D];      // applied force on the force-driven components [N; N/m in 2D]
};

template <int D>
class LoadProgram {
 public:
  std::vector<TimeTable> pressures;  // surface load k: p_k(t) [Pa], compression positive
  std::vector<ToolProgram<D>> tools;
  Vec<D> gravity = Vec<D>::Zero();

  bool empty() const { return pressures.empty() && tools.empty(); }

  /// Before the step from t to t + dt: the surface pressures at t (the forces are those of
  /// x^n, t^n in the symplectic Euler step); the prescribed tool velocities at the midpoint
  /// t + dt/2, so that the drift x += dt v integrates a linear velocity ramp exactly.
  void before_step(SolidStepper<D>& s, double t, Real dt) {
    for (std::size_t k = 0; k < pressures.size(); ++k) s.set_surface_pressure(Index(k), pressures[k].at(Real(t)));
    const Real t_mid = Real(t + 0.5 * double(dt));
    for (std::size_t k = 0; k < tools.size(); ++k) {
      const auto& tp = tools[k];
      Vec<D> v = tool_velocity(s, k);
      for (int c = 0; c < D; ++c)
        if (!(tp.force_driven >> c & 1)) v[c] = tp.velocity[c].at(t_mid);
      set_tool_velocity(s, k, v);
    }
  }

  /// After the force pass, before the kick: the force-driven components of each tool,
  /// v += dt (F_contact + M g + F(t)) / M (F_contact = SolidStepper::body_force).
  void after_forces(SolidStepper<D>& s, double t, Real dt) {
    for (std::size_t k = 0; k < tools.size(); ++k) {
      const auto& tp = tools[k];
      if (!tp.force_driven) continue;
      const Vec<D> f = s.body_force(tp.body);
      Vec<D> v = tool_velocity(s, k);
      const double M = mass(s, k);
      for (int c = 0; c < D; ++c)
        if (tp.force_driven >> c & 1) v[c] += Real(double(dt) * (double(f[c]) + double(tp.force[c].at(Real(t))) + M * double(gravity[c])) / M);
      set_tool_velocity(s, k, v);
    }
  }

  /// For a stage that is no part of the simulated time (self-weight with dynamic relaxation):
  /// every tool at rest, every surface load at its pressure of t = 0.
  void hold(SolidStepper<D>& s) {
    for (std::size_t k = 0; k < pressures.size(); ++k) s.set_surface_pressure(Index(k), pressures[k].at(Real(0)));
    for (std::size_t k = 0; k < tools.size(); ++k) set_tool_velocity(s, k, Vec<D>::Zero());
  }

 private:
  std::vector<double> mass_;             // per tool, read once (rigid: constant)
  std::vector<Vec<D>> velocity_;         // per tool: the velocity it was last given
  std::vector<char> known_;              // velocity_ valid (else read from the particles once)
  std::vector<char> set_once_;           // the particles were given velocity_ by this program

  double mass(SolidStepper<D>& s, std::size_t k) {
    if (mass_.size() != tools.size()) mass_.assign(tools.size(), -1.0);
    if (mass_[k] < 0) mass_[k] = s.body_mass(tools[k].body);
    return mass_[k];
  }
  /// The tool's velocity: the one last set, or its particles' mean (a run resumed from a
  /// checkpoint carries a force-driven plate's velocity in its particles).
  Vec<D> tool_velocity(SolidStepper<D>& s, std::size_t k) {
    if (velocity_.size() != tools.size()) {
      velocity_.assign(tools.size(), Vec<D>::Zero());
      known_.assign(tools.size(), 0);
      set_once_.assign(tools.size(), 0);
    }
    if (!known_[k]) {
      const double M = mass(s, k);
      velocity_[k] = M > 0 ? Vec<D>(s.body_momentum(tools[k].body) / Real(M)) : Vec<D>::Zero();
      known_[k] = 1;
    }
    return velocity_[k];
  }
  /// Gives the tool velocity v; a pass over the particles only when it changes (a constant tool
  /// is set once, not every step: nothing else writes a tool's velocity).
  void set_tool_velocity(SolidStepper<D>& s, std::size_t k, const Vec<D>& v) {
    if (tool_velocity(s, k) == v && set_once_[k]) return;
    velocity_[k] = v;
    set_once_[k] = 1;
    s.set_body_velocity(tools[k].body, v);
  }
};

}  // namespace geosph::solid
