#!/usr/bin/env python3
"""Brazilian disc / ring runs: measurements (validation.md §B, checks B1-B5) and plots.

Every number is read from the run outputs (run.json with its effective case, probes.csv, the
particles_*.h5 snapshots); nothing is assumed about how the run was started. Used by
scripts/run_brazilian_rings, by the CI test tests/unit/cases/brazilian_rings_test.cpp (which
asserts on the JSON this writes) and to regenerate docs/cases/img/.

  brazilian_analysis.py summary RUN_DIR... [--json FILE] [--markdown FILE]
  brazilian_analysis.py plots   RUN_DIR... --img DIR [--prefix NAME]
  brazilian_analysis.py rate    RUN_DIR... [--json FILE] [--img DIR] [--prefix NAME]

Conventions. P is the load on the plates: the mean of the force the specimen exerts on the top
plate (+y) and on the bottom plate (-y) [N/m in 2D, where the slice has unit thickness; N in
3D]. eps = closing displacement of the plates / D. rho = r / R.
"""
import argparse
import csv
import json
import math
import sys
import tomllib
from pathlib import Path

try:
    import h5py
    import numpy as np
except ImportError as e:  # the CI test relies on a loud failure here
    sys.exit(f"brazilian_analysis.py: missing Python module ({e}); install python3-h5py and python3-numpy "
             "(Debian) and run with /usr/bin/python3")

DETACHED = 1.0 - 1e-9  # damage D = 1: the particle is detached (a crack face)


# ---------------------------------------------------------------------------------------------
# Reading a run
class Run:
    def __init__(self, out: Path):
        self.out = Path(out)
        info = json.loads((self.out / "run.json").read_text())
        self.info = info
        cfg = tomllib.loads(info["case"]["effective_config"])
        self.cfg = cfg
        self.name = cfg["case"]["name"]
        self.dim = int(cfg["case"]["dimension"])
        self.d = float(cfg["particles"]["spacing"])
        bodies = cfg["bodies"]
        spec = [b for b in bodies if not b.get("tool", False)]
        if len(spec) != 1:
            raise ValueError(f"{out}: expected one specimen body, found {len(spec)}")
        self.specimen_id = bodies.index(spec[0])
        shape = spec[0]["shape"]
        self.R = float(shape["radius"])
        self.r = float(shape.get("inner_radius", 0.0))
        self.rho = self.r / self.R
        self.D = 2 * self.R
        self.t = float(shape["length"]) if self.dim == 3 else 1.0  # thickness [m]; 2D: per metre
        self.centre = np.array(shape["centre"][:2], dtype=float)
        mat = cfg["material"]
        self.sigma_t = float(mat["tensile_strength"])
        self.E = float(mat["E"])
        tools = [b for b in bodies if b.get("tool", False)]
        self.tools = {b["name"]: b for b in tools}
        # Closing speed: the two plates' y velocities approaching each other.
        vy = sorted((b["velocity"][1], b["name"]) for b in tools)
        self.bottom, self.top = vy[-1][1], vy[0][1]  # bottom moves up (+), top moves down (-)
        self.closing_speed = vy[-1][0] - vy[0][0]
        # A run the time limit killed leaves probes.csv.partial (geosph renames it when the run
        # ends): read it, and let run.json's status ("running") say the run did not finish.
        probes = self.out / "probes.csv"
        if not probes.exists() and (self.out / "probes.csv.partial").exists():
            probes = self.out / "probes.csv.partial"
        rows = list(csv.DictReader(open(probes)))
        self.time = np.array([float(r["time"]) for r in rows])
        self.P = 0.5 * (np.array([float(r[f"{self.top}_fy"]) for r in rows])
                        - np.array([float(r[f"{self.bottom}_fy"]) for r in rows]))
        self.eps = self.closing_speed * self.time / self.D
        self.snaps = sorted(self.out.glob("particles_*.h5"))
        self.status = info["run"]["status"]
        self.perf = info.get("performance", {})
        self.particles = int(info["run"]["particles"])
        self.steps = int(info["run"].get("steps", 0))
        self.dt = float(info["run"]["dt"])
        self.device = info["run"]["device"]
        self.threads = info["run"].get("threads", 0)
        self.precision = info["geosph"]["precision"]

    # Formulas (validation.md §B): disc sigma_t = P / (pi R t); Hobbs' ring
    # sigma_t = P (6 + 38 rho^2) / (pi R t); Hondros / Hertz centre stress 2 P / (pi D t).
    def P_disc(self):
        return self.sigma_t * math.pi * self.R * self.t

    def P_hobbs(self, rho=None):
        rho = self.rho if rho is None else rho
        return self.sigma_t * math.pi * self.R * self.t / (6 + 38 * rho ** 2)

    def snapshot(self, path):
        with h5py.File(path, "r") as f:
            s = {k: f[k][...] for k in f.keys() if k != "connectivity"}
            s["time"] = float(f.attrs["time"])
            s["step"] = int(f.attrs["step"])
        for k in ("X", "v", "x"):  # 2D vectors are stored padded to 3 components
            if k in s:
                s[k] = s[k][:, :self.dim]
        s["eps"] = self.closing_speed * s["time"] / self.D
        body = s["body"].ravel()
        s["spec"] = body == self.specimen_id
        return s

    def snapshot_near(self, eps):
        """The snapshot whose nominal strain is nearest to eps."""
        times = []
        for p in self.snaps:
            with h5py.File(p, "r") as f:
                times.append(float(f.attrs["time"]))
        k = int(np.argmin(np.abs(self.closing_speed * np.array(times) / self.D - eps)))
        return self.snapshot(self.snaps[k])

    def P_at(self, time):
        return float(np.interp(time, self.time, self.P))


# ---------------------------------------------------------------------------------------------
# Peaks (B1, B3, B5)
def smooth(y, n=5):
    if len(y) < n:
        return y.copy()
    k = np.ones(n) / n
    return np.convolve(np.pad(y, (n // 2, n // 2), mode="edge"), k, mode="valid")


def peaks(run: Run, drop=0.10):
    """First peak: the running maximum of the (5-row smoothed) load at the first moment the load
    has fallen `drop` below it (primary failure). Maximum: the largest load of the run. Second
    peak: the largest local maximum after the first drop that rises again by more than `drop` of
    the first peak above the lowest load between them (B5)."""
    Ps = smooth(run.P)
    kmax = int(np.argmax(run.P))
    first = None
    best = -np.inf
    kbest = 0
    for k, p in enumerate(Ps):
        if p > best:
            best, kbest = p, k
        elif p < (1 - drop) * best and best > 0:
            first = kbest
            break
    res = {"P_max": float(run.P[kmax]), "eps_at_P_max": float(run.eps[kmax]),
           "failed": first is not None}
    if first is None:
        res.update(P_first=float(run.P[kmax]), eps_first=float(run.eps[kmax]), second_peak=None)
        return res
    # Use the unsmoothed value at the top of the smoothed peak's neighbourhood.
    lo, hi = max(0, first - 3), min(len(run.P), first + 4)
    kf = lo + int(np.argmax(run.P[lo:hi]))
    res.update(P_first=float(run.P[kf]), eps_first=float(run.eps[kf]))
    # Second peak after the primary drop.
    after = np.arange(first, len(Ps))
    kdrop = after[np.argmax(Ps[after] < (1 - drop) * Ps[first])]
    second = None
    trough = np.inf
    for k in range(kdrop, len(Ps)):
        trough = min(trough, Ps[k])
        if Ps[k] - trough > drop * Ps[first]:
            # climb to the local maximum
            j = k
            while j + 1 < len(Ps) and Ps[j + 1] >= Ps[j]:
                j += 1
            lo, hi = max(0, j - 3), min(len(run.P), j + 4)
            j = lo + int(np.argmax(run.P[lo:hi]))
            second = {"P": float(run.P[j]), "eps": float(run.eps[j]), "trough": float(trough),
                      "ratio_to_first": float(run.P[j] / run.P[kf])}
            break
    res["second_peak"] = second
    return res


# ---------------------------------------------------------------------------------------------
# Elastic stage centre stress (B2)
def flamant_sigma(x, y, P, R, t):
    """Plane elasticity: disc of radius R, thickness t, two opposite point loads P on the y axis
    (Hertz 1883, Timoshenko & Goodier §41). Returns sigma_xx, sigma_yy (tension positive)."""
    r1s = x ** 2 + (R - y) ** 2
    r2s = x ** 2 + (R + y) ** 2
    c = 2 * P / (math.pi * t)
    sxx = -c * (x ** 2 * (R - y) / r1s ** 2 + x ** 2 * (R + y) / r2s ** 2) + c / (2 * R)
    syy = -c * ((R - y) ** 3 / r1s ** 2 + (R + y) ** 3 / r2s ** 2) + c / (2 * R)
    return sxx, syy


def hondros_axis(y, P, R, t, alpha):
    """Hondros (1959): disc loaded by a uniform radial pressure over two opposite arcs of half
    angle alpha (total load P each); stresses along the loaded diameter at distance y from the
    centre, tension positive: (sigma_xx, sigma_yy). alpha -> 0 gives the point-load values."""
    q = (y / R) ** 2
    p = P / (2 * alpha * R * t)
    a = (1 - q) * math.sin(2 * alpha) / (1 - 2 * q * math.cos(2 * alpha) + q ** 2)
    b = np.arctan((1 + q) / (1 - q) * math.tan(alpha))
    return 2 * p / math.pi * (a - b), -2 * p / math.pi * (a + b)


def contact_half_width(run: Run, s):
    """Half-width of the plate contact on the specimen, from its collision stress: the uniform
    pressure with the same second moment, a = sqrt(3 <x^2>), weighted by |tau_c,yy| over the
    specimen particles of the upper half. None when tau_c was not written."""
    if "tau_c" not in s:
        return None
    x = s["x"][:, 0] - run.centre[0]
    y = s["x"][:, 1] - run.centre[1]
    w = np.where(s["spec"] & (y > 0.5 * run.R), np.abs(s["tau_c"][:, 4]), 0.0)
    if w.sum() <= 0:
        return None
    return float(math.sqrt(3 * np.sum(w * x ** 2) / np.sum(w)))


def centre_stress(run: Run, load_fraction=0.5):
    """The snapshot before the first peak whose load is nearest to load_fraction of it; the mean
    Kirchhoff stress tau_xx (= J sigma_xx, J - 1 ~ 1e-4 here) over the specimen particles within
    1.5 d of the loaded diameter and |y| < R/4, against 2 P / (pi D t) and against the
    point-load solution averaged over the same particles."""
    pk = peaks(run)
    best = None
    for p in run.snaps:
        with h5py.File(p, "r") as f:
            tm = float(f.attrs["time"])
        if run.closing_speed * tm / run.D > pk["eps_first"]:
            break
        Pk = run.P_at(tm)
        if best is None or abs(Pk - load_fraction * pk["P_first"]) < abs(best[1] - load_fraction * pk["P_first"]):
            best = (p, Pk)
    s = run.snapshot(best[0])
    P = best[1]
    x = s["x"][:, 0] - run.centre[0]
    y = s["x"][:, 1] - run.centre[1]
    sel = s["spec"] & (np.abs(x) <= 1.5 * run.d) & (np.abs(y) <= 0.25 * run.R)
    tau = s["tau"]
    sxx_sph = float(np.mean(tau[sel, 0]))
    syy_sph = float(np.mean(tau[sel, 4]))
    sxx_an, syy_an = flamant_sigma(x[sel], y[sel], P, run.R, run.t)
    hondros = 2 * P / (math.pi * run.D * run.t)
    dmg = s["damage"].ravel()[s["spec"]]
    # Finite contact: Hondros' distributed load over the contact width the plates make in SPH.
    a = contact_half_width(run, s)
    hond = {}
    if a:
        alpha = math.asin(min(1.0, a / run.R))
        hx, hy = hondros_axis(y[sel], P, run.R, run.t, alpha)
        hond = {"contact_half_width": a, "contact_half_angle": alpha,
                "sigma_xx_hondros_arc": float(np.mean(hx)), "sigma_yy_hondros_arc": float(np.mean(hy)),
                "error_vs_hondros_arc": sxx_sph / float(np.mean(hx)) - 1,
                "error_yy_vs_hondros_arc": syy_sph / float(np.mean(hy)) - 1}
    # Profile along the loaded diameter for the plot.
    col = s["spec"] & (np.abs(x) <= 1.5 * run.d)
    return {**hond, "eps": s["eps"], "P": P, "P_over_P_first": P / pk["P_first"], "particles": int(sel.sum()),
            "sigma_xx_sph": sxx_sph, "sigma_xx_hondros": hondros,
            "sigma_xx_point_load_mean": float(np.mean(sxx_an)),
            "error_vs_hondros": sxx_sph / hondros - 1,
            "sigma_yy_sph": syy_sph, "sigma_yy_point_load_mean": float(np.mean(syy_an)),
            "error_yy_vs_point_load": syy_sph / float(np.mean(syy_an)) - 1,
            "max_damage": float(dmg.max()) if dmg.size else 0.0,
            "_profile": (y[col], tau[col, 0], tau[col, 4], P, hond.get("contact_half_angle"))}


# ---------------------------------------------------------------------------------------------
# Crack pattern (B4)
def clusters(points, link):
    """Connected components of points (n x 2 or 3) linked within `link` (grid hashing)."""
    n = len(points)
    parent = np.arange(n)

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    cells = {}
    keys = np.floor(points / link).astype(np.int64)
    for i, k in enumerate(map(tuple, keys)):
        cells.setdefault(k, []).append(i)
    dim = points.shape[1]
    offs = np.array(np.meshgrid(*[[-1, 0, 1]] * dim)).reshape(dim, -1).T
    for i, k in enumerate(keys):
        for o in offs:
            for j in cells.get(tuple(k + o), ()):
                if j > i and np.sum((points[i] - points[j]) ** 2) <= link * link:
                    a, b = find(i), find(j)
                    if a != b:
                        parent[a] = b
    roots = np.array([find(i) for i in range(n)])
    return [np.nonzero(roots == u)[0] for u in np.unique(roots)] if n else []


def crack_pattern(run: Run, s, band=0.2, min_size=None):
    """Classify the detached particles (D = 1) of snapshot s, in reference coordinates X (so a
    crack is found where it opened, however far the pieces have moved since).
    Primary crack: detached particles in the band |X| <= band R around the loading diameter;
    its coverage is the fraction of the loaded diameter's ligaments (|Y| in [r, R - 2 d], in bins
    of 2 d) holding one.
    Secondary (horizontal) cracks, the detection B4 uses: per side, per row band of height 2 d
    within 0.3 R of the horizontal diameter, the longest run of occupied d-wide columns (gaps of
    one column allowed) of detached particles with |X| > band R; a side has a horizontal crack
    when such a run spans >= 50% of its ligament (from max(r, band R) to R). Row runs, not
    clusters, because a horizontal crack that meets a vertical one joins its cluster.
    For the pictures and the report, the off-axis detached particles are also grouped into
    connected clusters (link 1.5 d, at least min_size = max(5, R / (5 d)) particles), labelled
    by the principal axis of their particles: 'horizontal' (within 30 deg of the x axis, centroid
    within 0.3 R of the horizontal diameter, spanning 30% of the ligament), 'vertical' (within
    30 deg of the y axis: splitting cracks parallel to the primary one, e.g. from the plate
    edges) or 'oblique'."""
    if min_size is None:
        min_size = max(5, int(round(run.R / (5 * run.d))))
    X = s["X"][:, :2] - run.centre
    full = s["X"] - np.concatenate([run.centre, np.zeros(run.dim - 2)])  # D components
    dmg = s["damage"].ravel()
    det = s["spec"] & (dmg >= DETACHED)
    on_axis = det & (np.abs(X[:, 0]) <= band * run.R)
    # Coverage of the ligament(s) along the loading diameter.
    lo, hi = max(run.r, 0.0), run.R - 2 * run.d
    edges = np.arange(lo, hi + 1e-12, 2 * run.d)
    covered = total = 0
    for sign in (+1, -1):
        ys = sign * X[on_axis, 1]
        for a, b in zip(edges[:-1], edges[1:]):
            total += 1
            covered += bool(np.any((ys >= a) & (ys < b)))
    coverage = covered / total if total else 0.0
    off = det & (np.abs(X[:, 0]) > band * run.R)
    idx = np.nonzero(off)[0]
    ligament = run.R - max(run.r, band * run.R)
    found = []
    for c in clusters(full[idx], 1.5 * run.d):
        if len(c) < min_size:
            continue
        pts = X[idx[c]]
        cen = pts.mean(axis=0)
        w, v = np.linalg.eigh(np.cov(pts.T))
        ax = v[:, np.argmax(w)]
        angle = (math.degrees(math.atan2(ax[1], ax[0])) + 90) % 180 - 90
        span = float(pts[:, 0].max() - pts[:, 0].min())
        if abs(angle) <= 30 and abs(cen[1]) <= 0.3 * run.R and span >= 0.3 * ligament:
            kind = "horizontal"
        elif abs(angle) >= 60:
            kind = "vertical"
        else:
            kind = "oblique"
        found.append({"size": int(len(c)), "centroid": [float(cen[0]), float(cen[1])],
                      "x_range": [float(pts[:, 0].min()), float(pts[:, 0].max())],
                      "y_range": [float(pts[:, 1].min()), float(pts[:, 1].max())],
                      "angle_deg": float(angle), "kind": kind,
                      "particles": idx[c].tolist()})
    # Horizontal cracks by lattice rows (robust when a horizontal crack joins a vertical one in
    # one cluster): per side, per row band of height 2 d within 0.3 R of the horizontal
    # diameter, the longest run of occupied d-wide columns (gaps of one column allowed) of
    # detached off-axis particles; a side has a horizontal crack when a run spans >= 50% of its
    # ligament, from the band (or the hole) to the rim.
    def longest_run(cols):
        if not len(cols):
            return 0
        cols = np.unique(cols)
        best = run = 1
        for a, b in zip(cols[:-1], cols[1:]):
            run = run + 1 + (b - a - 1) if b - a <= 2 else 1
            best = max(best, run)
        return best
    horiz = {}
    x0 = max(run.r, band * run.R)
    for side, sign in (("left", -1), ("right", 1)):
        sel = off & (sign * X[:, 0] > 0) & (np.abs(X[:, 1]) <= 0.3 * run.R)
        best = 0.0
        for y0 in np.arange(-0.3 * run.R, 0.3 * run.R, run.d):
            rows = sel & (X[:, 1] >= y0) & (X[:, 1] < y0 + 2 * run.d)
            cols = np.floor(np.abs(X[rows, 0]) / run.d).astype(int)
            best = max(best, longest_run(cols) * run.d / ligament)
        horiz[side] = min(1.0, best)
    sec = [c for c in found if c["kind"] == "horizontal"]
    return {"eps": s["eps"], "horizontal_span": horiz,
            "horizontal_sides": sorted(k for k, v in horiz.items() if v >= 0.5), "detached": int(det.sum()), "detached_on_axis": int(on_axis.sum()),
            "primary_coverage": coverage, "off_axis_detached": int(off.sum()),
            "horizontal_clusters": len(sec),
            "vertical_clusters": sum(c["kind"] == "vertical" for c in found),
            "oblique_clusters": sum(c["kind"] == "oblique" for c in found), "clusters": found,
            "band": band, "min_size": min_size}


# ---------------------------------------------------------------------------------------------
def summarise(run: Run, eps_snap=1e-3):
    pk = peaks(run)
    out = {"name": run.name, "dir": str(run.out), "dimension": run.dim, "d": run.d, "R": run.R,
           "r": run.r, "rho": run.rho, "thickness": run.t, "closing_speed": run.closing_speed,
           "sigma_t_input": run.sigma_t, "status": run.status, "particles": run.particles,
           "steps": run.steps, "dt": run.dt, "device": run.device, "threads": run.threads,
           "precision": run.precision, "wall_seconds": run.perf.get("wall_seconds"),
           "mips": run.perf.get("mips"), "eps_end": float(run.eps[-1])}
    out.update(pk)
    # B1 / B3: back-computed strengths from the first peak and from the maximum.
    for key in ("P_first", "P_max"):
        out[f"sigma_t_disc_formula_{key}"] = pk[key] / (math.pi * run.R * run.t)
        out[f"sigma_t_hobbs_{key}"] = pk[key] * (6 + 38 * run.rho ** 2) / (math.pi * run.R * run.t)
    out["P_disc_formula"] = run.P_disc()
    out["P_hobbs"] = run.P_hobbs()
    out["hobbs_ratio"] = out["sigma_t_hobbs_P_first"] / run.sigma_t  # sim / Hobbs prediction of the load
    if run.rho == 0:
        out["B2"] = {k: v for k, v in centre_stress(run).items() if not k.startswith("_")}
        # B1 with the finite contact: the centre tension at the peak from Hondros' distributed
        # load over the contact the plates make (last snapshot before the peak).
        before = [p for p in run.snaps if run.snapshot(p)["eps"] <= pk["eps_first"]]
        a = contact_half_width(run, run.snapshot(before[-1])) if before else None
        if a:
            alpha = math.asin(min(1.0, a / run.R))
            out["B1_contact_half_width"] = a
            out["sigma_t_hondros_P_first"] = out["sigma_t_disc_formula_P_first"] * (math.sin(2 * alpha) / alpha - 1)
    snaps = {}
    targets = [("eps_0.1", run.snapshot_near(eps_snap)), ("end", run.snapshot(run.snaps[-1]))]
    # "split": the first snapshot after the first peak in which the primary crack covers 80% of
    # the loaded diameter (the specimen has just split; later cracks form while it unloads).
    for p in run.snaps:
        sp = run.snapshot(p)
        if sp["eps"] >= pk["eps_first"] and crack_pattern(run, sp)["primary_coverage"] >= 0.8:
            targets.append(("split", sp))
            break
    for label, snap in targets:
        cp = crack_pattern(run, snap)
        cp["clusters"] = [{k: v for k, v in c.items() if k != "particles"} for c in cp["clusters"]]
        snaps[label] = cp
    out["B4"] = snaps
    return out


def markdown(rows):
    """B1/B3/B4/B5 table. Hobbs' columns are left empty for the disc (the formula is the limit of
    an infinitesimal hole, not the disc) and marked * beyond its range rho <= 0.3."""
    unit = "kN/m" if rows[0]["dimension"] == 2 else "kN"
    L = [f"| r/R | particles | first peak P [{unit}] | eps at peak | largest P [{unit}] | P / (pi R t) [MPa] | "
         "Hobbs P (6+38 rho^2) / (pi R t) [MPa] | Hobbs / input | second peak (B5) | "
         "primary coverage, eps 0.1% / end | horizontal (secondary) cracks at eps 0.1% / at the split / at the end | "
         "off-axis vertical crack clusters, end |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        sp = r["second_peak"]
        sps = f"{sp['P'] / 1e3:.0f} {unit} at {sp['eps'] * 100:.3f}% ({sp['ratio_to_first']:.2f} of first)" if sp else "none"
        b4a, b4e = r["B4"]["eps_0.1"], r["B4"]["end"]
        b4s = r["B4"].get("split")
        star = "*" if r["rho"] > 0.3 + 1e-9 else ""
        hob = (f"{r['sigma_t_hobbs_P_first'] / 1e6:.2f}{star} | {r['hobbs_ratio']:.2f}{star}" if r["rho"] > 0 else "— | —")
        sides = lambda b: "+".join(b["horizontal_sides"]) or "none"
        L.append(f"| {r['rho']:.1f} | {r['particles']} | {r['P_first'] / 1e3:.1f} | {r['eps_first'] * 100:.3f}% | "
                 f"{r['P_max'] / 1e3:.1f} | {r['sigma_t_disc_formula_P_first'] / 1e6:.2f} | {hob} | {sps} | "
                 f"{b4a['primary_coverage']:.2f} / {b4e['primary_coverage']:.2f} | {sides(b4a)} / "
                 f"{(sides(b4s) + ' (eps ' + format(b4s['eps'] * 100, '.3f') + '%)') if b4s else 'no split'} / {sides(b4e)} | "
                 f"{b4e['vertical_clusters']} |")
    return "\n".join(L)


# ---------------------------------------------------------------------------------------------
# Plots
def plots(runs, img: Path, prefix: str):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    img.mkdir(parents=True, exist_ok=True)
    runs = sorted(runs, key=lambda r: r.rho)
    unit = "kN/m" if runs[0].dim == 2 else "kN"
    res = f"{runs[0].dim}D, d = {runs[0].d * 1e3:g} mm, closing {runs[0].closing_speed:g} m/s"
    cmap = plt.get_cmap("viridis")
    written = []

    # P(eps), all rings.
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for i, r in enumerate(runs):
        ax.plot(r.eps * 100, r.P / 1e3, color=cmap(i / max(1, len(runs) - 1)), label=f"r/R = {r.rho:.1f}")
    ax.set_xlabel("nominal strain eps = closing / D [%]")
    ax.set_ylabel(f"P [{unit}]")
    ax.set_title(f"Brazilian rings: load on the plates ({res})")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    written.append(img / f"{prefix}-P-eps.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)

    # Peak P vs r/R against the disc and Hobbs formulas.
    fig, ax = plt.subplots(figsize=(7, 4.5))
    rho = np.array([r.rho for r in runs])
    pk = [peaks(r) for r in runs]
    ax.plot(rho, [p["P_first"] / 1e3 for p in pk], "ko-", label="SPH, first peak")
    ax.plot(rho, [p["P_max"] / 1e3 for p in pk], "k^--", mfc="none", label="SPH, largest load")
    r0 = runs[0]
    ax.plot([0], [r0.P_disc() / 1e3], "rs", ms=9, label="disc formula P = pi R t sigma_t")
    rr = np.linspace(0.0, 0.3, 50)
    ax.plot(rr[1:], [r0.P_hobbs(x) / 1e3 for x in rr[1:]], "b-", label="Hobbs P = pi R t sigma_t / (6 + 38 rho^2)")
    rr = np.linspace(0.3, 0.5, 20)
    ax.plot(rr, [r0.P_hobbs(x) / 1e3 for x in rr], "b:", label="Hobbs, outside its range (rho > 0.3)")
    ax.set_xlabel("r/R")
    ax.set_ylabel(f"peak P [{unit}]")
    ax.set_ylim(bottom=0)
    ax.set_title(f"peak load vs hole size ({res})")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    written.append(img / f"{prefix}-peak-vs-rho.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)

    # Damage at eps = 0, 0.1 % and at the end; detection overlay on the last row.
    labels = (("eps_0", 0.0), ("eps_0.1", 1e-3), ("end", None))
    fig, axes = plt.subplots(len(labels), len(runs), figsize=(max(7.5, 2.6 * len(runs)), 2.7 * len(labels)), squeeze=False)
    for j, r in enumerate(runs):
        for i, (lab, e) in enumerate(labels):
            s = r.snapshot_near(float(r.eps[-1]) if e is None else e)
            ax = axes[i][j]
            x = s["x"]
            mid = s["spec"]
            if r.dim == 3:  # the mid-thickness layer
                z = s["X"][:, 2]
                zm = 0.5 * (z[mid].min() + z[mid].max())
                mid = mid & (np.abs(z - zm) <= 0.5 * r.d + 1e-12)
            dmg = s["damage"].ravel()
            ax.scatter(x[mid, 0] * 1e3, x[mid, 1] * 1e3, c=dmg[mid], s=1.5, cmap="inferno_r", vmin=0, vmax=1)
            tool = ~s["spec"]
            if r.dim == 3:
                tool = tool & (np.abs(s["X"][:, 2] - zm) <= 0.5 * r.d + 1e-12)
            ax.scatter(x[tool, 0] * 1e3, x[tool, 1] * 1e3, c="grey", s=1.5)
            if lab == "end":
                cp = crack_pattern(r, s)
                for c in cp["clusters"]:
                    pts = c["particles"]
                    col = {"horizontal": "tab:cyan", "vertical": "tab:green", "oblique": "tab:orange"}[c["kind"]]
                    ax.scatter(x[pts, 0] * 1e3, x[pts, 1] * 1e3, s=3, c=col)
                ax.text(0.02, 0.02, f"primary {cp['primary_coverage']:.2f}\nhorizontal: {'+'.join(cp['horizontal_sides']) or 'none'}",
                        transform=ax.transAxes, fontsize=7, va="bottom")
            ax.set_aspect("equal")
            ax.set_xlim(-32, 32)
            ax.set_ylim(-32, 32)
            ax.set_xticks([])
            ax.set_yticks([])
            if i == 0:
                ax.set_title(f"r/R = {r.rho:.1f}", fontsize=9)
            if j == 0:
                ax.set_ylabel(f"eps = {s['eps'] * 100:.3f}%", fontsize=9)
    fig.suptitle(f"damage (black = detached); last row: off-axis crack clusters (cyan = horizontal, green = vertical, "
                 f"orange = oblique), primary-crack coverage and the sides with a horizontal crack — {res}", fontsize=9)
    fig.tight_layout()
    written.append(img / f"{prefix}-damage.png")
    fig.savefig(written[-1], dpi=85)
    plt.close(fig)

    # B2: stress along the loaded diameter vs the point-load solution.
    if runs[0].rho == 0:
        cs = centre_stress(runs[0])
        y, sxx, syy, P, alpha = cs["_profile"]
        order = np.argsort(y)
        yy = np.linspace(-0.95 * r0.R, 0.95 * r0.R, 200)
        ax_, ay_ = flamant_sigma(np.zeros_like(yy), yy, P, r0.R, r0.t)
        fig, ax = plt.subplots(figsize=(7, 4.5))
        ax.plot(y[order] * 1e3, sxx[order] / 1e6, "b.", ms=3, label="SPH tau_xx (|x| <= 1.5 d)")
        ax.plot(y[order] * 1e3, syy[order] / 1e6, "r.", ms=3, label="SPH tau_yy")
        ax.plot(yy * 1e3, ax_ / 1e6, "b-", label="point loads sigma_xx (= 2P/(pi D t) on the diameter)")
        ax.plot(yy * 1e3, ay_ / 1e6, "r-", label="point loads sigma_yy")
        if alpha:
            hx, hy = hondros_axis(yy, P, r0.R, r0.t, alpha)
            ax.plot(yy * 1e3, hx / 1e6, "b--", label=f"Hondros, contact half-width {cs['contact_half_width'] * 1e3:.1f} mm")
            ax.plot(yy * 1e3, hy / 1e6, "r--", label="Hondros sigma_yy")
        ax.axvspan(-0.25 * r0.R * 1e3, 0.25 * r0.R * 1e3, color="grey", alpha=0.15, label="B2 averaging window")
        ax.set_ylim(-8 * cs["sigma_xx_hondros"] / 1e6, 2 * cs["sigma_xx_hondros"] / 1e6)
        ax.set_xlabel("y along the loaded diameter [mm]")
        ax.set_ylabel("stress [MPa]")
        ax.set_title(f"disc, elastic stage: P = {P / 1e3:.0f} {unit} ({cs['P_over_P_first'] * 100:.0f}% of peak), "
                     f"centre sigma_xx error {cs['error_vs_hondros'] * 100:+.1f}%", fontsize=9)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        written.append(img / f"{prefix}-centre-stress.png")
        fig.savefig(written[-1], dpi=110)
        plt.close(fig)
    return written


def rate_study(runs, img=None, prefix="rate"):
    """Peak load against the closing speed, per hole ratio (runs of several r/R may be mixed);
    each is compared with the slowest run of its r/R."""
    runs = sorted(runs, key=lambda r: (r.rho, r.closing_speed))
    rows = []
    for r in runs:
        pk = peaks(r)
        rows.append({"dir": str(r.out), "rho": r.rho, "closing_speed": r.closing_speed, "P_first": pk["P_first"],
                     "eps_first": pk["eps_first"], "P_max": pk["P_max"], "wall_seconds": r.perf.get("wall_seconds"),
                     "steps": r.steps, "particles": r.particles})
    for q in rows:
        ref = min((p for p in rows if abs(p["rho"] - q["rho"]) < 1e-9), key=lambda p: p["closing_speed"])
        q["P_first_vs_slowest"] = q["P_first"] / ref["P_first"] - 1
    if img is not None:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        img.mkdir(parents=True, exist_ok=True)
        rhos = sorted({round(r.rho, 6) for r in runs})
        fig, axes = plt.subplots(1, len(rhos), figsize=(6 * len(rhos), 4.2), squeeze=False)
        for ax, rho in zip(axes[0], rhos):
            for r in runs:
                if abs(r.rho - rho) < 1e-6:
                    ax.plot(r.eps * 100, r.P / 1e3, label=f"closing {r.closing_speed:g} m/s")
            ax.set_xlabel("eps [%]")
            ax.set_ylabel("P [kN/m]" if runs[0].dim == 2 else "P [kN]")
            ax.set_title(f"loading rate, r/R = {rho:.1f}, {runs[0].dim}D, d = {runs[0].d * 1e3:g} mm")
            ax.legend()
            ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(img / f"{prefix}.png", dpi=110)
        plt.close(fig)
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["summary", "plots", "rate"])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--markdown", type=Path)
    ap.add_argument("--img", type=Path)
    ap.add_argument("--prefix", default="brazilian")
    a = ap.parse_args()
    runs = [Run(p) for p in a.runs]
    if a.mode == "summary":
        rows = sorted((summarise(r) for r in runs), key=lambda q: q["rho"])
        text = json.dumps(rows, indent=2)
        if a.json:
            a.json.write_text(text)
        md = markdown(rows)
        if a.markdown:
            a.markdown.write_text(md + "\n")
        print(md)
        for q in rows:
            if "sigma_t_hondros_P_first" in q:
                print(f"B1 (r/R = 0): sigma_t = P/(pi R t) = {q['sigma_t_disc_formula_P_first'] / 1e6:.2f} MPa "
                      f"({q['sigma_t_disc_formula_P_first'] / q['sigma_t_input'] * 100 - 100:+.1f}%); with the contact "
                      f"half-width {q['B1_contact_half_width'] * 1e3:.2f} mm (Hondros): {q['sigma_t_hondros_P_first'] / 1e6:.2f} "
                      f"MPa ({q['sigma_t_hondros_P_first'] / q['sigma_t_input'] * 100 - 100:+.1f}%)")
            if "B2" in q:
                b = q["B2"]
                print(f"B2 (r/R = 0, eps = {b['eps'] * 100:.3f}%, P = {b['P_over_P_first'] * 100:.0f}% of peak, "
                      f"{b['particles']} particles): sigma_xx SPH {b['sigma_xx_sph'] / 1e6:.3f} MPa, 2P/(pi D t) "
                      f"{b['sigma_xx_hondros'] / 1e6:.3f} MPa ({b['error_vs_hondros'] * 100:+.1f}%), point-load mean "
                      f"{b['sigma_xx_point_load_mean'] / 1e6:.3f}; sigma_yy SPH {b['sigma_yy_sph'] / 1e6:.2f} vs "
                      f"{b['sigma_yy_point_load_mean'] / 1e6:.2f} MPa; max damage {b['max_damage']:.2g}")
                if "contact_half_width" in b:
                    print(f"   contact half-width {b['contact_half_width'] * 1e3:.2f} mm (alpha {b['contact_half_angle']:.3f} rad): "
                          f"Hondros sigma_xx {b['sigma_xx_hondros_arc'] / 1e6:.3f} MPa (SPH {b['error_vs_hondros_arc'] * 100:+.1f}%), "
                          f"sigma_yy {b['sigma_yy_hondros_arc'] / 1e6:.2f} MPa (SPH {b['error_yy_vs_hondros_arc'] * 100:+.1f}%)")
    elif a.mode == "plots":
        if not a.img:
            ap.error("plots needs --img DIR")
        for w in plots(runs, a.img, a.prefix):
            print(f"wrote {w}")
    else:
        rows = rate_study(runs, a.img, a.prefix)
        if a.json:
            a.json.write_text(json.dumps(rows, indent=2))
        print("| r/R | closing speed [m/s] | steps | first peak P | eps at peak | vs slowest | wall [s] |")
        print("|---|---|---|---|---|---|---|")
        for q in rows:
            print(f"| {q['rho']:.1f} | {q['closing_speed']:g} | {q['steps']} | {q['P_first'] / 1e3:.1f} | {q['eps_first'] * 100:.3f}% | "
                  f"{q['P_first_vs_slowest'] * 100:+.2f}% | {q['wall_seconds']:.1f} |")


if __name__ == "__main__":
    main()
