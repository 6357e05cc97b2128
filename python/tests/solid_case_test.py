"""A case file run from Python through the scene module (ctest python_solid_case).

geosph.SolidCase loads cases/brazilian/ring-2d-ci.toml (the CI Brazilian disc: Rankine, sigma_t =
6 MPa, R = 25 mm, d = 1 mm, plates closing at 0.1 m/s) as `geosph run` builds it, steps it from
Python and reads the plates' contact forces every 20 steps until the load has fallen below half its
peak (the disc has split). Checks:
  (1) the peak load gives the tensile strength through the Brazilian formula sigma_t = P / (pi R t)
      within 15% of the input (validation.md B1; the program gives +12.4% at this resolution);
  (2) the two plates' forces are equal and opposite within 2% of the peak (a symmetric scene);
  (3) fields come back with the shapes their kinds say: x (n, 2), tau (n, 2, 2), damage (n,), and
      the disc has detached particles (damage 1) once it has split;
  (4) an override reaches the case (time.dt = 5e-8 is the step taken);
  (5) bad use raises: a coupled case (ValueError), an unknown field (KeyError), an unknown tool
      (KeyError), a dt above the stable bound (ValueError).
Exits 1 on any failed check.
"""
import math
import pathlib
import sys

import numpy as np

import geosph
from checks import check, exit_code, raises

root = pathlib.Path(__file__).resolve().parents[2]
case = str(root / "cases/brazilian/ring-2d-ci.toml")
c = geosph.SolidCase(case, ["output.snapshot_every=0"])
check(c.dimension == 2 and c.size == 2096, "the disc and plates: 2D, 2096 particles", (c.dimension, c.size), (2, 2096))
check(sorted(c.tools) == ["bottom_plate", "top_plate"], "tools", sorted(c.tools), ["bottom_plate", "top_plate"])
check(c.dt == 6.25e-8, "dt is the case's time.dt", c.dt, 6.25e-8)

peak, worst = 0.0, 0.0
for chunk in range(800):  # at most 16,000 steps (eps = 0.2%)
    c.step(20)
    top, bottom = c.body_force("top_plate"), c.body_force("bottom_plate")
    P = 0.5 * (top[1] - bottom[1])
    peak = max(peak, P)
    worst = max(worst, abs(top[1] + bottom[1]))
    if P < 0.5 * peak:
        break
R, sigma_in = 0.025, 6e6
sigma = peak / (math.pi * R * 1.0)
print(f"peak P = {peak / 1e3:.1f} kN/m at t = {c.time:.3g} s: sigma_t = {sigma / 1e6:.3f} MPa ({100 * (sigma / sigma_in - 1):+.1f}%)")
check(abs(sigma / sigma_in - 1) <= 0.15, "B1: sigma_t = P / (pi R t) within 15% of 6 MPa", round(sigma / 1e6, 3), 6.0)
check(worst <= 0.02 * peak, "plate forces balance within 2% of the peak", worst / peak, 0.02)

x, tau, damage = c.field("x"), c.field("tau"), c.field("damage")
check(x.shape == (c.size, 2) and tau.shape == (c.size, 2, 2) and damage.shape == (c.size,), "field shapes",
      (x.shape, tau.shape, damage.shape), ((c.size, 2), (c.size, 2, 2), (c.size,)))
check(int(np.sum(damage >= 1)) > 0, "the split disc has detached particles", int(np.sum(damage >= 1)), "> 0")

c2 = geosph.SolidCase(case, ["time.dt=5e-8"])
t0 = c2.time
c2.step(4)
check(abs(c2.time - t0 - 4 * 5e-8) < 1e-15, "override time.dt = 5e-8 is the step", c2.time - t0, 4 * 5e-8)

check(raises(ValueError, lambda: geosph.SolidCase(str(root / "cases/selborne/selborne-2d-drained.toml"))),
      "a coupled case is refused (ValueError)", "raised", "raised")
check(raises(KeyError, lambda: c.field("no_such_field")), "an unknown field (KeyError)", "raised", "raised")
check(raises(KeyError, lambda: c.body_force("no_such_tool")), "an unknown tool (KeyError)", "raised", "raised")
check(raises(ValueError, lambda: geosph.SolidCase(case, ["time.dt=1e-6"])), "dt above the bound (ValueError)",
      "raised", "raised")

sys.exit(exit_code("python solid case"))
