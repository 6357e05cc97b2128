"""A seepage model of your own, in Python, carried by geosph's soil skeleton.

Steady downward seepage through a saturated column (drainage towards a lower aquifer): the head
falls by i per metre of depth, so the pore pressure is u = rho_w g (1 - i) (H - y) and the skeleton
carries sigma'_v = (rho' + i rho_w) g z at depth z (rho' = rho_sat - rho_w), more than the buoyant
weight rho' g z of still water. The model below gives geosph u and its gradient; geosph's
SaturatedColumn (0.3 m of soil, d = 0.01 m, plane strain, elastic skeleton) applies f = -V grad u
to every particle, runs a damped geostatic stage and free steps, and we compare sigma'_yy with the
closed form for i = 0 (still water) and i = 0.5.

Tolerance: 2% of (rho' + i rho_w) g H over the row-pair profile (the top two rows left out), the
same as python/tests/external_seepage_test.py, whose hydrostatic column measures 0.97%: the free
top's truncated kernel and the supports (docs/coupling.md). Exits 1 if a check fails.

Run: python3 examples/python/downward_seepage.py   (after `pip install .`, or with
PYTHONPATH=<build>/python)
"""
import sys

import numpy as np

import geosph


class DownwardSeepage:
    """u = rho_w g (1 - i) (H - y) and grad u = (0, -rho_w g (1 - i)): a steady head gradient i."""

    def __init__(self, H, rho_w, g, i):
        self.H, self.rho_w, self.g, self.i = H, rho_w, g, i

    def evaluate(self, t, x):
        u = self.rho_w * self.g * (1 - self.i) * (self.H - x[:, 1])
        grad = np.zeros_like(x)
        grad[:, 1] = -self.rho_w * self.g * (1 - self.i)
        return u, grad


def sigma_v_profile(col):
    """sigma'_yy averaged over each particle row (reference position), then over adjacent pairs:
    entry k is the stress carried across y = (k + 1) d, at depth H - (k + 1) d."""
    d, H = col.spacing, col.height
    rows = int(round(H / d))
    syy = col.effective_stress()[:, 1, 1]
    k = np.floor(col.field("X")[:, 1] / d).astype(int)
    soil = (k >= 0) & (k < rows)
    means = np.bincount(k[soil], weights=syy[soil], minlength=rows) / np.bincount(k[soil], minlength=rows)
    return 0.5 * (means[:-1] + means[1:]), H - d * np.arange(1, rows)


def main():
    print(f"geosph {geosph.__version__} ({geosph.real}) from {geosph.__file__}")
    failed = 0
    mid_values = {}
    for i in (0.0, 0.5):
        probe = geosph.SaturatedColumn()
        model = DownwardSeepage(probe.height, probe.rho_w, probe.g, i)
        col = geosph.SaturatedColumn(model=model)
        dt = col.stable_dt(0.3)
        col.geostatic(3000, dt, 0.02)  # damped stage from zero stress
        col.step(dt, 1000)             # then free steps: the state must hold
        g, H = col.g, col.height
        carried = (col.rho_sat - col.rho_w + i * col.rho_w) * g
        sigma, depth = sigma_v_profile(col)
        err = np.abs(sigma[:-2] - (-carried * depth[:-2])).max() / (carried * H)
        mid = len(sigma) // 2
        mid_values[i] = sigma[mid]
        ok = err <= 0.02
        failed += not ok
        print(f"{'ok' if ok else 'FAIL'}  i = {i}: sigma'_yy at {depth[mid]:.3f} m depth {sigma[mid] / 1e3:.3f} kPa "
              f"(closed form {-carried * depth[mid] / 1e3:.3f}); profile error {100 * err:.2f}% of the scale (mark 2%)")
    # The seepage force i rho_w g z adds to the still-water case: at mid-depth the difference must
    # be i rho_w g z within the same 2% of the larger scale.
    gain = mid_values[0.0] - mid_values[0.5]
    want = 0.5 * 1000 * 9.81 * 0.15
    ok = abs(gain - want) <= 0.02 * (col.rho_sat - 0.5 * col.rho_w) * 9.81 * 0.3
    failed += not ok
    print(f"{'ok' if ok else 'FAIL'}  the seepage force adds {gain / 1e3:.3f} kPa at mid-depth (i rho_w g z = {want / 1e3:.3f})")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
