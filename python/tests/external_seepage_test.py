"""A pore-pressure model written in Python, coupled to geosph's soil (ctest python_external_seepage).

The model is hydrostatic water, p = rho_w g (H - y), grad p = (0, -rho_w g), on the saturated
column of geosph.SaturatedColumn (0.3 m, d = 0.01, 4 particles across, particle mass rho_sat V0).
From zero stress a damped geostatic stage (3000 steps, damping 0.02) and 1000 free steps must leave
the skeleton carrying the buoyant weight, sigma'_yy = -(rho_sat - rho_w) g depth, not the total
weight -rho_sat g depth, and at rest. The same column as the C++ package consumer
(tests/package/consumer) and the in-tree test CouplingExternal.*, with the same tolerances: 1% of
rho' g H at mid-depth and 2% over the row-pair profile (the in-tree test measures 0.97% for the
profile; the error comes from the free top's truncated kernel and the supports, docs/coupling.md).

Runs: (1) the model gives p and grad p; (2) it gives p only, geosph takes the SPH gradient; (3) no
model: the check against the buoyant weight must fail and the one against the total weight pass
(the comparison tells the two apart); (4) a short run on the OpenMP space gives the serial result;
(5) a model returning a wrongly shaped p raises ValueError, one returning NaN RuntimeError naming
the particle, with nothing written. Exits 1 on any failed check.
"""
import sys
import time

import numpy as np

import geosph
from checks import check, exit_code


class Hydrostatic:
    """p = rho_w g (H - y); with gradient=False only p (grad_p None: geosph's SPH gradient)."""

    def __init__(self, H, rho_w, g, gradient=True):
        self.H, self.rho_w, self.g, self.gradient = H, rho_w, g, gradient
        self.calls = 0

    def evaluate(self, t, x):
        self.calls += 1
        p = self.rho_w * self.g * (self.H - x[:, 1])
        if not self.gradient:
            return p, None
        grad_p = np.zeros_like(x)
        grad_p[:, 1] = -self.rho_w * self.g
        return p, grad_p


def row_pair_means(col):
    """sigma'_yy averaged over each row of the soil (by reference position), then over pairs of
    adjacent rows: entry k is the stress carried across y = (k + 1) d."""
    d, H = col.spacing, col.height
    rows = int(round(H / d))
    syy = col.effective_stress()[:, 1, 1]
    k = np.floor(col.field("X")[:, 1] / d).astype(int)
    soil = (k >= 0) & (k < rows)
    means = np.bincount(k[soil], weights=syy[soil], minlength=rows) / np.bincount(k[soil], minlength=rows)
    pairs = 0.5 * (means[:-1] + means[1:])
    depth = H - d * np.arange(1, rows)
    return pairs, depth


def run(model, space, stage=3000, rest=1000):
    col = geosph.SaturatedColumn(model=model, space=space)
    dt = col.stable_dt(0.3)
    col.geostatic(stage, dt, 0.02)
    col.step(dt, rest)
    return col, dt


def main():
    print(f"geosph {geosph.__version__} (real={geosph.real}) from {geosph.__file__}")
    tol_mid, tol = 0.01, 0.02
    stage, rest = 3000, 1000
    for label, gradient, space in (("p and grad p", True, "serial"), ("p only", False, "serial")):
        probe = geosph.SaturatedColumn()
        model = Hydrostatic(probe.height, probe.rho_w, probe.g, gradient)
        t0 = time.perf_counter()
        col, dt = run(model, space, stage, rest)
        seconds = time.perf_counter() - t0
        H, g, rho_w, rho_b = col.height, col.g, col.rho_w, col.rho_sat - col.rho_w
        scale = rho_b * g * H
        pairs, depth = row_pair_means(col)
        mid = len(pairs) // 2  # the pair around y = H / 2
        s_mid, want_mid, total_mid = pairs[mid], -rho_b * g * depth[mid], -col.rho_sat * g * depth[mid]
        profile = np.abs(pairs[:-2] - (-rho_b * g * depth[:-2])).max() / scale  # two top rows out
        vmax = np.linalg.norm(col.field("v"), axis=1).max()
        x = col.field("x")
        p_err = np.abs(col.field("p") - rho_w * g * (H - x[:, 1])).max()
        print(f"     {label} ({space}): {col.size} particles, dt {dt:.3g} s, {stage} + {rest} steps in {seconds:.2f} s; "
              f"sigma'_yy(H/2) {s_mid:.1f} Pa (buoyant {want_mid:.1f}, total {total_mid:.1f}); "
              f"profile error {profile:.4f} of rho' g H")
        check(bool(np.isclose(depth[mid], H / 2)), f"{label}: mid-depth pair at H/2", depth[mid], H / 2)
        check(model.calls == stage + rest, f"{label}: evaluate called once per step", model.calls, stage + rest)
        rounding = 1e-10 if geosph.real == "double" else 1e-4
        check(p_err <= rho_w * g * (vmax * dt + rounding * H), f"{label}: p on the particles = the model's", p_err, 0)
        check(abs(s_mid - want_mid) <= tol_mid * scale, f"{label}: sigma'_yy(H/2) / (rho' g H)", s_mid / scale, want_mid / scale)
        check(abs(s_mid - total_mid) > 10 * tol * scale, f"{label}: sigma'_yy(H/2) far from the total weight",
              s_mid / scale, total_mid / scale)
        check(profile <= tol, f"{label}: row-pair profile max error / (rho' g H)", profile, 0)
        check(vmax / (g * rest * dt) <= 0.01, f"{label}: max |v| after the rest steps / (g t_rest)", vmax / (g * rest * dt), 0)

    # No model: the skeleton carries the saturated weight; the buoyant check must fail.
    col, dt = run(None, "serial", stage, rest)
    g, rho_b = col.g, col.rho_sat - col.rho_w
    pairs, depth = row_pair_means(col)
    mid = len(pairs) // 2
    total_err = np.abs(pairs[:-2] - (-col.rho_sat * g * depth[:-2])).max() / (col.rho_sat * g * col.height)
    check(abs(pairs[mid] - (-rho_b * g * depth[mid])) > tol_mid * rho_b * g * col.height,
          "no model: sigma'_yy(H/2) is not the buoyant weight", pairs[mid] / (rho_b * g * col.height),
          -rho_b * g * depth[mid] / (rho_b * g * col.height))
    check(total_err <= tol, "no model: profile within 2% of the total weight", total_err, 0)

    # The OpenMP space gives the serial result (a short stage: OpenMP on 128 particles is slow).
    short = {}
    for space in ("serial", "openmp"):
        col, dt = run(Hydrostatic(H, rho_w, g), space, 200, 100)
        short[space] = (col.effective_stress(), col.field("x"))
    d_sigma = np.abs(short["openmp"][0] - short["serial"][0]).max() / (rho_b * g * H)
    d_x = np.abs(short["openmp"][1] - short["serial"][1]).max() / col.spacing
    check(d_sigma <= 1e-9 and d_x <= 1e-9, "openmp = serial after 200 + 100 steps (stress / rho' g H, x / d)",
          max(d_sigma, d_x), 0)

    # A model that breaks the interface is refused with a Python exception.
    class WrongShape:
        def evaluate(self, t, x):
            return np.zeros(3), None

    try:
        geosph.SaturatedColumn(model=WrongShape()).step(1e-6)
        check(False, "wrong-shape p raises ValueError", 0, 1)
    except ValueError as e:
        check("shape" in str(e), "wrong-shape p raises ValueError", 1, 1)

    # A model that returns NaN at one particle (its second evaluation) stops the run, naming the
    # particle and the evaluation, and p keeps the first evaluation's values (nothing written).
    class NaNAtParticle5:
        calls = 0

        def evaluate(self, t, x):
            self.calls += 1
            p = np.full(len(x), 100.0 * self.calls)
            if self.calls == 2:
                p[5] = np.nan
            return p, np.zeros_like(x)

    col = geosph.SaturatedColumn(model=NaNAtParticle5())
    col.step(1e-6)
    try:
        col.step(1e-6)
        check(False, "NaN p raises RuntimeError naming the particle", 0, 1)
    except RuntimeError as e:
        named = "particle 5 " in str(e) and "evaluation 2" in str(e)
        print(f"     {e}")
        check(named, "NaN p raises RuntimeError naming the particle", 1, 1)
    p_after = col.field("p")
    check(bool(np.all(p_after == 100.0)), "after it, p holds the last good evaluation", float(np.abs(p_after - 100.0).max()), 0)

    return exit_code("python-external-seepage")


if __name__ == "__main__":
    sys.exit(main())
