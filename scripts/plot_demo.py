#!/usr/bin/env python3
"""Plot the demonstration case: particle positions coloured by kernel density at the first and
last snapshot, and the neighbour-list statistics over time. Usage: plot_demo.py OUT_DIR"""
import csv
import sys
from pathlib import Path

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(out: Path) -> None:
    snaps = sorted(out.glob("particles_*.h5"))
    if not snaps:
        sys.exit(f"plot_demo: no snapshots in {out}")
    rows = list(csv.DictReader(open(out / "probes.csv")))
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for ax, path in zip(axes[:2], (snaps[0], snaps[-1])):
        with h5py.File(path, "r") as f:
            x = f["x"][...]
            rho = f["density"][...]
            t = f.attrs["time"]
        sc = ax.scatter(x[:, 0], x[:, 1], c=rho.ravel(), s=0.3, cmap="viridis")
        ax.set_aspect("equal")
        ax.set_title(f"kernel density, t = {float(t):.3f} s")
        fig.colorbar(sc, ax=ax, label="kg/m³")
    t = [float(r["time"]) for r in rows]
    ax = axes[2]
    ax.plot(t, [float(r["neighbour_builds"]) for r in rows], label="Verlet-list builds")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("builds")
    ax2 = ax.twinx()
    ax2.plot(t, [float(r["density_max"]) for r in rows], "r--", label="max density")
    ax2.set_ylabel("max kernel density [kg/m³]")
    ax.set_title("neighbour rebuilds and density over time")
    fig.tight_layout()
    fig.savefig(out / "demo.png", dpi=110)
    print(f"plot_demo: wrote {out / 'demo.png'}")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "out/demo"))
