#pragma once
// The neighbour/I-O demonstration case (until the solid module provides real physics): bodies
// move rigidly with a prescribed angular and linear velocity, the updated-Lagrangian Verlet list
// follows them, and each step gathers a kernel-summation density. It exercises particles,
// neighbours, reordering, output and restart end to end on every backend.
#include <memory>

#include "geosph/core/particles/particle_set.hpp"

namespace geosph::scene {

struct DemoMotion {
  double angular_velocity = 0;        // rad/s, about the z axis through `centre`
  Vec3 centre = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();       // m/s, added to the rotation
};

struct DemoParams {
  double spacing = 0;
  double radius_factor = 1.99;
  double skin_factor = 0.25;
  DemoMotion motion;
};

struct PhaseTimes {
  double neighbours = 0;  // seconds in list updates (cell sort, count, fill)
  double motion = 0;      // prescribed kinematics
  double gather = 0;      // density summation pass
};

/// One backend's state of the demo; made by make_demo_stepper for a space.
template <int D>
class DemoStepper {
 public:
  virtual ~DemoStepper() = default;
  /// Advance positions by dt, update the neighbour list if needed, gather the density.
  virtual void step(double dt) = 0;
  /// Copy of every field on the host (for output and checkpoints).
  virtual ParticleSet<D> host_copy() const = 0;
  /// False when any position or density is NaN or infinite.
  virtual bool all_finite() const = 0;
  virtual Index size() const = 0;
  virtual std::int64_t neighbour_builds() const = 0;
  virtual std::int64_t neighbour_entries() const = 0;
  virtual const PhaseTimes& times() const = 0;
  /// Minimum, mean and maximum of the gathered density (device reductions, no copy).
  struct Stats {
    double min = 0, mean = 0, max = 0;
  };
  virtual Stats density_stats() = 0;
};

/// `host` must hold x, v, m (and any other fields: they are carried along); the stepper adds
/// "density" if missing. Instantiated for Serial, OpenMP (demo_host.cpp) and Cuda (demo_cuda.cu).
template <int D, class Space>
std::unique_ptr<DemoStepper<D>> make_demo_stepper(const ParticleSet<D>& host, const DemoParams& p);

}  // namespace geosph::scene
