#!/usr/bin/env python3
"""Pictures of a Selborne run (docs/cases/selborne.md): plastic strain, damage, displacement
since the cut and pore pressure at chosen times, plus the probe histories (kinetic energy,
crest / mid-slope / toe displacement, recharge steps).
Usage: plot_selborne.py OUT_DIR [--times 20 30 35 50] [--png PATH] [--summary] [--first-surface T]
Needs the snapshot fields eps_p, damage, p and X (the case writes them; X = the configuration
at the cut, so x - X is the displacement since the excavation). --summary prints, per snapshot,
the largest displacement, the number of detached particles (damage = 1) and the extent of the
band of eps_p > 0.05 (a slip surface candidate), for the report's tables."""
import argparse
import csv
from pathlib import Path

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(path):
    with h5py.File(path, "r") as f:
        d = {k: f[k][...] for k in f.keys() if k != "connectivity"}
        d["time"] = float(f.attrs["time"])
    return d


def nearest(snaps, t):
    return min(snaps, key=lambda s: abs(s["time"] - t))


def summary(snaps, ground_body=0):
    print("time_s  max_disp_m  detached  band_particles  band_x_range_m  band_y_range_m  p_min_kPa")
    for s in snaps:
        g = s["body"].ravel() == ground_body
        u = np.linalg.norm(s["x"][g] - s["X"][g][:, :s["x"].shape[1]], axis=1) if "X" in s else np.zeros(g.sum())
        e = s["eps_p"].ravel()[g]
        band = e > 0.05
        xs = s["x"][g][band]
        xr = f"{xs[:, 0].min():.1f}-{xs[:, 0].max():.1f}" if band.any() else "-"
        yr = f"{xs[:, 1].min():.1f}-{xs[:, 1].max():.1f}" if band.any() else "-"
        print(f"{s['time']:6.1f}  {u.max():10.3f}  {int((s['damage'].ravel()[g] >= 1).sum()):8d}  "
              f"{int(band.sum()):14d}  {xr:>14}  {yr:>14}  {s['p'].ravel()[g].min() / 1e3:9.1f}")


def first_surface(snaps, after, x_front=37.0, eps=0.01, u_from=0.01, u_to=1.0, ground_body=0):
    """Where the slip surface forms first and how deep it goes (section "The first slip surface").
    Displacement u is counted from the snapshot nearest `after` (the 70 kPa step), particles
    matched by their configuration at the cut X (snapshots may be reordered). From the snapshot in
    which the largest u passes u_from to the one past u_to: the band of particles past eps in
    front of the crest (X < x_front), and the base of the moving mass: in each 1 m column of
    X 22-36 the lowest Y with u > 0.1 m (range over the columns)."""
    def ground(s):  # the ground's X, x and eps_p, in one order of X for every snapshot
        g = s["body"].ravel() == ground_body
        X = s["X"][g][:, :s["x"].shape[1]]
        o = np.lexsort(X.T[::-1])
        return X[o], s["x"][g][o], s["eps_p"].ravel()[g][o]
    ref = nearest(snaps, after)
    _, x_ref, _ = ground(ref)
    print(f"first surface after t = {ref['time']:.2f} s: band = eps_p > {eps} and X < {x_front} m "
          f"(X, Y at the cut); base = lowest Y with u > 0.1 m in 1 m columns of X 22-36")
    print("time_s  max_u_m  band  X_range_m    Y_5%  Y_50%  Y_95%  base_Y")
    for s in snaps:
        if s["time"] <= ref["time"]:
            continue
        X, x, e = ground(s)
        u = np.linalg.norm(x - x_ref, axis=1)
        if u.max() < u_from:
            continue
        b = (e > eps) & (X[:, 0] < x_front)
        moving = X[u > 0.1]
        cols = [moving[(moving[:, 0] >= c) & (moving[:, 0] < c + 1), 1] for c in range(22, 36)]
        lows = [col.min() for col in cols if col.size]
        base = f"{min(lows):.1f}-{max(lows):.1f}" if lows else "-"
        if b.any():
            y = np.percentile(X[b, 1], [5, 50, 95])
            print(f"{s['time']:6.2f}  {u.max():7.3f}  {int(b.sum()):4d}  {X[b, 0].min():5.1f}-{X[b, 0].max():4.1f}  "
                  f"{y[0]:6.2f} {y[1]:6.2f} {y[2]:6.2f}  {base}")
        if u.max() > u_to:
            break


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("out", type=Path)
    ap.add_argument("--times", type=float, nargs="+", default=[20.0, 30.0, 35.0, 50.0])
    ap.add_argument("--png", type=Path, default=None)
    ap.add_argument("--summary", action="store_true")
    ap.add_argument("--first-surface", type=float, metavar="T", default=None,
                    help="print where the slip surface forms first after time T (needs dense snapshots)")
    a = ap.parse_args()
    snaps = [load(p) for p in sorted(a.out.glob("particles_*.h5"))]
    if not snaps:
        raise SystemExit(f"plot_selborne: no particles_*.h5 in {a.out}")
    if a.summary:
        summary(snaps)
    if a.first_surface is not None:
        first_surface(snaps, a.first_surface)
    chosen = [nearest(snaps, t) for t in a.times]
    probes = a.out / "probes.csv"
    if not probes.exists():  # a run still going (or stopped): the history written so far
        probes = a.out / "probes.csv.partial"
    rows = list(csv.DictReader(open(probes)))
    t = np.array([float(r["time"]) for r in rows])

    fig = plt.figure(figsize=(18, 3.2 * len(chosen) + 3.5))
    gs = fig.add_gridspec(len(chosen) + 1, 4, height_ratios=[1.0] * len(chosen) + [1.2])
    panels = [("eps_p", "plastic strain", "magma_r", 0, 0.1),
              ("damage", "damage", "inferno_r", 0, 1),
              ("u", "|x - X| since the cut [m]", "viridis", 0, None),
              ("p", "pore pressure [kPa]", "coolwarm", None, None)]
    for row, s in enumerate(chosen):
        g = s["body"].ravel() == 0
        x = s["x"][g]
        for col, (key, title, cmap, lo, hi) in enumerate(panels):
            ax = fig.add_subplot(gs[row, col])
            if key == "u":
                if "X" not in s:
                    ax.set_axis_off()
                    continue
                c = np.linalg.norm(s["x"][g] - s["X"][g][:, :x.shape[1]], axis=1)
            elif key == "p":
                c = s["p"].ravel()[g] / 1e3
            else:
                c = s[key].ravel()[g]
            sc = ax.scatter(x[:, 0], x[:, 1], c=c, s=2.5, cmap=cmap, vmin=lo, vmax=hi, linewidths=0)
            ax.axhline(12.0, color="k", lw=0.4, ls=":")  # weathered / unweathered interface (case file)
            ax.set_aspect("equal")
            ax.set_xlim(0, 60)  # the cut and 22 m behind the crest (the case files go on to x = 90)
            ax.set_ylim(-0.5, 19)
            ax.set_title(f"{title}, t = {s['time']:.4g} s", fontsize=9)
            fig.colorbar(sc, ax=ax, fraction=0.025)
    ax = fig.add_subplot(gs[-1, :2])
    for name, style in (("crest", "-"), ("midslope", "--"), ("toe", ":")):
        if f"{name}_ux" in rows[0]:
            ux = np.array([float(r[f"{name}_ux"]) for r in rows])
            uy = np.array([float(r[f"{name}_uy"]) for r in rows])
            ax.plot(t, np.hypot(ux - ux[0], uy - uy[0]), "k" + style, label=f"{name} |u - u(0)|")
    ax.set_xlabel("t [s] (0 = first recharge step)")
    ax.set_ylabel("displacement [m]")
    ax.set_yscale("symlog", linthresh=1e-3)
    ax.legend(fontsize=8)
    ax = fig.add_subplot(gs[-1, 2:])
    ax.semilogy(t, np.maximum([float(r["kinetic_energy"]) for r in rows], 1e-12), "k-")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("kinetic energy [J/m]")
    fig.tight_layout()
    png = a.png or a.out / "selborne.png"
    fig.savefig(png, dpi=110)
    print(f"plot_selborne: wrote {png}")


if __name__ == "__main__":
    main()
