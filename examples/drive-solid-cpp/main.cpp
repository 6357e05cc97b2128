// A Brazilian disc built in code and stepped through geosph's scene module: no case file, no
// geosph program. The scene is cases/brazilian/ring-2d-ci.toml (r/R = 0) written as a
// scene::CaseSpec: a Rankine disc of radius 25 mm (E = 50 GPa, nu = 0.25, sigma_t = 6 MPa,
// eps_limit = 1e-4) on a d = 1 mm lattice between two rigid plates closing at 0.1 m/s. Every 20
// steps it reads the contact force on each plate; at the end it checks
//   - the plates' forces balance (equal and opposite within 2% of the peak: the scene is
//     symmetric and the disc's inertia at 0.1 m/s small against the load);
//   - the peak load P gives the tensile strength through the Brazilian formula
//     sigma_t = P / (pi R t) (plane strain, t = 1 m) within 15% of the input 6 MPa
//     (docs/cases/brazilian.md, B1: +12.4% at this resolution, as `geosph run` of the case file);
// the run stops once the load has fallen below half its peak (the disc has split).
// and prints "drive-solid-cpp: OK" (exit 0), or what failed (exit 1).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "geosph/scene/particles.hpp"
#include "geosph/scene/solid_scene.hpp"

using namespace geosph;

int main() {
  const double R = 0.025, d = 1e-3, closing = 0.1, sigma_t = 6e6;
  scene::CaseSpec spec;
  spec.name = "brazilian-disc-in-code";
  spec.dimension = 2;
  spec.demo.spacing = d;

  scene::MaterialSpec rock;
  rock.name = "rock";
  rock.model = "rankine";
  rock.E = 50e9;
  rock.nu = 0.25;
  rock.tensile_strength = sigma_t;
  rock.eps_limit = 1e-4;
  spec.solid.enabled = true;
  spec.solid.materials = {rock};
  spec.solid.gravity = {0.0, 0.0};

  // The disc and the two plates (3 mm thick, 20 mm wide, 0.5 mm clear of the disc).
  spec.in<2>().bodies.push_back({shapes::Round<2>{Vec2(0, 0), Real(R)}, Real(2700), 0, "specimen"});
  spec.in<2>().bodies.push_back({shapes::Box<2>{Vec2(Real(-0.01), Real(0.0255)), Vec2(Real(0.01), Real(0.0285))}, Real(2700), 1, "top_plate"});
  spec.in<2>().bodies.push_back({shapes::Box<2>{Vec2(Real(-0.01), Real(-0.0285)), Vec2(Real(0.01), Real(-0.0255))}, Real(2700), 2, "bottom_plate"});
  spec.body_extra.resize(3);
  for (auto& e : spec.body_extra) e.velocity = {0.0, 0.0};
  spec.body_extra[1].tool = true;
  spec.body_extra[1].velocity = {0.0, -closing / 2};
  spec.body_extra[2].tool = true;
  spec.body_extra[2].velocity = {0.0, closing / 2};

  ParticleSet<2> host = scene::generate_particles<2>(spec);
  scene::SolidScene<2> s = scene::make_solid_scene<2>(spec, host, exec::Backend::openmp);
  const Index top = s.tool("top_plate"), bottom = s.tool("bottom_plate");

  // dt below the stable bound (cfl 0.3 d / c_p = 6.36e-8 s); 16,000 steps close the plates by
  // 0.2% of the diameter, past the peak (at about 0.12%, step 9,500).
  const Real dt = Real(6.25e-8);
  if (!(dt <= s.solid.stable_dt)) {
    std::printf("dt %g above the stable bound %g\n", double(dt), double(s.solid.stable_dt));
    return 1;
  }
  double peak = 0, worst_imbalance = 0;
  for (int n = 1; n <= 16000; ++n) {
    s.step(dt);
    if (n % 20) continue;
    const double f_top = double(s.body_force(top)[1]), f_bottom = double(s.body_force(bottom)[1]);
    const double P = 0.5 * (f_top - f_bottom);  // the disc pushes the top plate up, the bottom one down
    peak = std::max(peak, P);
    worst_imbalance = std::max(worst_imbalance, std::abs(f_top + f_bottom));
    if (P < 0.5 * peak) break;  // split
  }
  const double sigma = peak / (M_PI * R * 1.0);
  const double error = sigma / sigma_t - 1;
  std::printf("particles %d, peak P = %.1f kN/m at t = %.3g s; sigma_t = P / (pi R t) = %.3f MPa (%+.1f%%); "
              "largest |f_top + f_bottom| = %.2f%% of the peak\n",
              int(host.size()), peak / 1e3, s.time(), sigma / 1e6, 100 * error, 100 * worst_imbalance / peak);
  int failed = 0;
  if (!(std::abs(error) <= 0.15)) {
    std::printf("FAIL: the Brazilian strength is %+.1f%% off the input (mark 15%%)\n", 100 * error);
    ++failed;
  }
  if (!(worst_imbalance <= 0.02 * peak)) {
    std::printf("FAIL: the plates' forces do not balance\n");
    ++failed;
  }
  if (failed) return 1;
  std::printf("drive-solid-cpp: OK\n");
  return 0;
}
