#!/usr/bin/env python3
"""Plot a Brazilian-test run: load P on the plates against the nominal strain eps = closing
displacement / D, and damage at the first snapshot, at the peak and at the end.
Usage: plot_brazilian.py OUT_DIR [--diameter 0.05] [--closing-speed V]
The closing speed (sum of both plate speeds) is read from the run's effective case in run.json
unless given. For the disc and ring series and the checks B1-B5 see scripts/run_brazilian_rings
and scripts/brazilian_analysis.py."""
import argparse
import csv
import json
import tomllib
from pathlib import Path

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("out", type=Path)
    ap.add_argument("--diameter", type=float, default=0.05)
    ap.add_argument("--closing-speed", type=float, default=None,
                    help="sum of both plate speeds [m/s] (default: from run.json)")
    ap.add_argument("--tensile-strength", type=float, default=6e6)
    a = ap.parse_args()
    if a.closing_speed is None:
        cfg = tomllib.loads(json.loads((a.out / "run.json").read_text())["case"]["effective_config"])
        vy = [b["velocity"][1] for b in cfg["bodies"] if b.get("tool", False)]
        a.closing_speed = max(vy) - min(vy)
    rows = list(csv.DictReader(open(a.out / "probes.csv")))
    t = np.array([float(r["time"]) for r in rows])
    # Compression on the bottom plate pushes it down: P = -f_y (per unit thickness in 2D).
    P = -np.array([float(r["bottom_plate_fy"]) for r in rows])
    eps = a.closing_speed * t / a.diameter
    k = int(np.argmax(P))
    P_disc = a.tensile_strength * np.pi * a.diameter / 2  # sigma_t = P / (pi R t)
    snaps = sorted(a.out.glob("particles_*.h5"))
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5), gridspec_kw={"width_ratios": [1.3, 1, 1]})
    ax = axes[0]
    ax.plot(eps * 100, P / 1e3, "k-")
    ax.axhline(P_disc / 1e3, color="r", ls="--", label=f"disc formula, sigma_t = {a.tensile_strength / 1e6:g} MPa")
    ax.plot(eps[k] * 100, P[k] / 1e3, "ro")
    ax.set_xlabel("nominal strain eps [%]")
    ax.set_ylabel("P [kN/m]")
    ax.set_title(f"peak {P[k] / 1e3:.0f} kN/m, sigma_t = P/(pi R) = {P[k] / (np.pi * a.diameter / 2) / 1e6:.2f} MPa")
    ax.legend()
    for ax, path in zip(axes[1:], (snaps[len(snaps) // 2], snaps[-1])):
        with h5py.File(path, "r") as f:
            x, dmg, body, time = f["x"][...], f["damage"][...].ravel(), f["body"][...].ravel(), f.attrs["time"]
        s = body == 0
        sc = ax.scatter(x[s, 0], x[s, 1], c=dmg[s], s=3, cmap="inferno_r", vmin=0, vmax=1)
        ax.scatter(x[~s, 0], x[~s, 1], c="grey", s=3)
        ax.set_aspect("equal")
        ax.set_title(f"damage, eps = {a.closing_speed * float(time) / a.diameter * 100:.3f} %")
        fig.colorbar(sc, ax=ax)
    fig.tight_layout()
    fig.savefig(a.out / "brazilian.png", dpi=110)
    print(f"plot_brazilian: peak P = {P[k] / 1e3:.1f} kN/m at eps = {eps[k] * 100:.3f} %, back-computed sigma_t = "
          f"{P[k] / (np.pi * a.diameter / 2) / 1e6:.2f} MPa; wrote {a.out / 'brazilian.png'}")


if __name__ == "__main__":
    main()
