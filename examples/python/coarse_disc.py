"""A case file run from Python, with keys overridden: the CI Brazilian disc, coarser.

cases/brazilian/ring-2d-ci.toml (Rankine rock, sigma_t = 6 MPa, R = 25 mm, plates closing at
0.1 m/s) at d = 1.5 mm instead of 1 mm (924 particles against 2,096): geosph.SolidCase builds it
as `geosph run` does, we step it and read the plates' contact force until the disc has split (the
load below half its peak), and turn the peak into a tensile strength with the Brazilian formula
sigma_t = P / (pi R t). Measured: +13.7% with 924 particles in 8 s of one core (2026-12-23; the
speed/accuracy sweep's 1.5 mm row, with the plates placed at d/2, gave +11.7%, and +12.5% at 1 mm:
docs/speed-accuracy.md). The check is validation.md's B1 mark, 15%, with the split and the shape of
the numpy field arrays. Exits 1 if a check fails.

Run from the repository root: python3 examples/python/coarse_disc.py
"""
import math
import pathlib
import sys

import numpy as np

import geosph

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    # the step: 0.9 of the stable bound at 1.5 mm (the case's 6.25e-8 s is 0.98 of it at 1 mm)
    case = geosph.SolidCase(str(ROOT / "cases" / "brazilian" / "ring-2d-ci.toml"),
                            ["particles.spacing=0.0015", "time.dt=8.5e-8"])
    R, t, sigma_t = 0.025, 1.0, 6e6  # 2D: unit thickness
    peak = 0.0
    while case.time < 2e-3:  # eps = 0.8%: far past the split
        case.step(20)
        load = 0.5 * (case.body_force("top_plate")[1] - case.body_force("bottom_plate")[1])
        peak = max(peak, load)
        if load < 0.5 * peak:
            break
    estimate = peak / (math.pi * R * t)
    damage = case.field("damage")
    x = case.field("x")
    print(f"geosph {geosph.__version__}: {case.size} particles, dt {case.dt:.3g} s, split at t = {case.time * 1e3:.3f} ms; "
          f"peak {peak / 1e3:.1f} kN/m -> sigma_t {estimate / 1e6:.2f} MPa ({100 * (estimate / sigma_t - 1):+.1f}%); "
          f"{int(np.count_nonzero(damage >= 1))} particles detached; x is {x.shape}")
    ok = abs(estimate / sigma_t - 1) <= 0.15 and np.count_nonzero(damage >= 1) > 0 and x.shape == (case.size, 2)
    print("ok" if ok else "FAIL", " B1 within 15%, the disc split, fields as (n, 2) arrays")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
