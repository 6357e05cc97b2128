#!/usr/bin/env python3
"""Error against wall time from a scripts/sweep CSV, the Pareto front marked (docs/speed-accuracy.md).
Usage: plot_sweep.py SWEEP.csv --png OUT.png [--title T] [--labels KEY,KEY] [--time wall_s|cpu_s]
                    [--tie E] [--ylim LO,HI]
A point is on the front when no other run is both faster and at least as accurate (|error|).
--time cpu_s ranks by the run's CPU time instead of its wall time (a machine under varying load).
--tie E: errors within E of each other (absolute, as a fraction: 0.001 = 0.1 points) count as equal,
so a slower run whose error differs in the seventh digit is not put on the front (default 0).
Prints the front as a table (markdown)."""
import argparse
import csv

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("csv")
    ap.add_argument("--png", required=True)
    ap.add_argument("--title", default="")
    ap.add_argument("--labels", default="variant,dt_fraction", help="columns that name a point")
    ap.add_argument("--ylim", help="LO,HI of the error axis [%%] (e.g. 0,100 for a pass/fail metric)")
    ap.add_argument("--tie", type=float, default=0.0, help="errors closer than this count as equal")
    ap.add_argument("--time", default="wall_s", help="the column of the cost axis (wall_s or cpu_s)")
    a = ap.parse_args()
    rows = [r for r in csv.DictReader(open(a.csv)) if r.get("rc") == "0" and r.get("error") not in ("", None)]
    keys = [k for k in a.labels.split(",") if rows and k in rows[0]]
    for r in rows:
        r["_err"] = abs(float(r["error"]))
        r["_wall"] = float(r[a.time])
        r["_name"] = " ".join(f"{r[k]}" for k in keys)
    front = [r for r in rows if not any(o["_wall"] < r["_wall"] and o["_err"] <= r["_err"] + a.tie for o in rows if o is not r)]
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    ax.scatter([r["_wall"] for r in rows], [100 * r["_err"] for r in rows], c="0.6", s=22, label="runs")
    f = sorted(front, key=lambda r: r["_wall"])
    ax.plot([r["_wall"] for r in f], [100 * r["_err"] for r in f], "o-", color="C3", label="Pareto front")
    for r in rows:
        ax.annotate(r["_name"], (r["_wall"], 100 * r["_err"]), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.set_xscale("log")
    if a.ylim:
        ax.set_ylim(*[float(v) for v in a.ylim.split(",")])
    ax.set_xlabel("wall time of the run [s]" if a.time == "wall_s" else f"{a.time} of the run [s]")
    ax.set_ylabel("|error| against the reference [%]")
    ax.set_title(a.title, fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.png, dpi=130)
    print("| " + " | ".join(keys) + f" | particles | {a.time} [s] | Mip/s | error |")
    print("|" + "---|" * (len(keys) + 4))
    for r in f:
        print("| " + " | ".join(r[k] for k in keys) + f" | {r['particles']} | {r['_wall']:.2f} | {float(r['mips']):.2f} | {100 * float(r['error']):+.1f}% |")


if __name__ == "__main__":
    main()
