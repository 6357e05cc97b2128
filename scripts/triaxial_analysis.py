#!/usr/bin/env python3
"""Triaxial compression runs: measurements (validation.md §C, checks C1-C4) and plots.

Every number is read from the run outputs (run.json with its effective case, probes.csv, the
particles_*.h5 snapshots); nothing is assumed about how the run was started. Used by
scripts/run_triaxial, by the CI test tests/unit/cases/triaxial_test.cpp (which asserts on the
JSON this writes) and to regenerate docs/cases/img/triaxial-*.png.

  triaxial_analysis.py summary RUN_DIR... [--json FILE] [--markdown FILE]
  triaxial_analysis.py plots   RUN_DIR... --img DIR [--prefix NAME]

Conventions (compression positive, as the seed's §5.2 and soil mechanics):
  eps_a  = cap displacement / H0 (the seed's eps = h_c / H)
  q      = sigma_a - p0, with sigma_a the axial stress on the sample's top face:
           sigma_a = F_cap / A + p_a, where F_cap is the force the sample exerts on the cap (probe
           column cap_fy / cap_fz), A the current top area (below) and p_a the material's ambient
           pressure (0 when the confinement is applied by membrane ghosts only: then q is the
           seed's "cap force / top area - p0"; with p_a = p0 the cell pressure already acts on the
           top face and q = F_cap / A).
  A      = current area of the top face, from the sample particles now within 1.5 d of the cap's
           lowest particle: A = A0 <|x_perp - c|^2> / <|X_perp - C|^2> (mean squared distance
           from the axis, now over then, for the same particles): exact for a uniform lateral
           stretch, insensitive to one stray particle. In 2D the width scales with the square root.
           The area is measured at every snapshot and interpolated linearly between them.
  q_s    = q averaged over one axial period 2 H0 / sqrt(E / rho) (centred moving average): removes
           the ringing of the start-up wave, which the model does not damp.
"""
import argparse
import json
import math
import sys
import tomllib
from pathlib import Path

try:
    import h5py
    import numpy as np
except ImportError as e:  # the CI test relies on a loud failure here
    sys.exit(f"triaxial_analysis.py: missing Python module ({e}); install python3-h5py and python3-numpy "
             "(Debian) and run with /usr/bin/python3")

DETACHED = 1.0 - 1e-9  # damage D = 1: detached


def q_f_mohr_coulomb(p0, c, phi_deg):
    """Peak deviator of a drained compression at constant lateral p0 (validation.md §C)."""
    s, co = math.sin(math.radians(phi_deg)), math.cos(math.radians(phi_deg))
    return (2 * p0 * s + 2 * c * co) / (1 - s)


# ---------------------------------------------------------------------------------------------
def count_within(points, queries, r):
    """For each query point, how many of `points` lie closer than r (a point itself counts).
    Points are sorted along their longest extent and each query looks only at the slab within r
    of it: O(N sqrt(N)) for a sample, where the all-pairs loop was O(N^2) (hours for the GPU's
    3D cylinders)."""
    ax = int(np.argmax(points.max(axis=0) - points.min(axis=0)))
    order = np.argsort(points[:, ax])
    sp = points[order]
    key = sp[:, ax]
    lo = np.searchsorted(key, queries[:, ax] - r, side="left")
    hi = np.searchsorted(key, queries[:, ax] + r, side="right")
    out = np.empty(len(queries), dtype=int)
    for k in range(len(queries)):
        seg = sp[lo[k]:hi[k]]
        out[k] = int(np.count_nonzero(np.sum((seg - queries[k]) ** 2, axis=1) < r * r))
    return out


class Run:
    def __init__(self, out):
        self.out = Path(out)
        self.info = json.loads((self.out / "run.json").read_text())
        cfg = tomllib.loads(self.info["case"]["effective_config"])
        self.cfg = cfg
        self.name = cfg["case"]["name"]
        self.dim = int(cfg["case"]["dimension"])
        self.ax = self.dim - 1  # axial component: y in 2D, z in 3D
        self.d = float(cfg["particles"]["spacing"])
        bodies = cfg["bodies"]
        kinds = [b.get("kind", "tool" if b.get("tool", False) else "sample") for b in bodies]
        samples = [k for k, kind in enumerate(kinds) if kind == "sample"]
        if len(samples) != 1:
            raise ValueError(f"{out}: expected one sample body, found {len(samples)}")
        self.sample_id = samples[0]
        tools = [k for k, kind in enumerate(kinds) if kind == "tool"]
        moving = [k for k in tools if any(float(v) != 0 for v in bodies[k].get("velocity", [0] * self.dim))]
        if len(moving) != 1:
            raise ValueError(f"{out}: expected one moving tool (the cap), found {len(moving)}")
        self.cap_id = moving[0]
        self.cap_name = bodies[self.cap_id]["name"]
        self.membranes = [k for k, kind in enumerate(kinds) if kind == "membrane"]
        self.p_membrane = max([float(bodies[k].get("pressure", 0)) for k in self.membranes], default=0.0)
        self.v_cap = -float(bodies[self.cap_id]["velocity"][self.ax])  # > 0: moving down
        sample = bodies[self.sample_id]
        sh = sample["shape"]
        if self.dim == 2:
            self.H0 = float(sh["max"][1]) - float(sh["min"][1])
            self.W0 = float(sh["max"][0]) - float(sh["min"][0])
            self.A0 = self.W0  # per metre of thickness
        else:
            self.H0 = float(sh["length"])
            self.W0 = 2 * float(sh["radius"])
            self.A0 = math.pi * float(sh["radius"]) ** 2
        mats = cfg.get("materials") or [dict(cfg["material"], name="default")]
        mname = sample.get("material", mats[0]["name"])
        mat = next(m for m in mats if m["name"] == mname)
        self.mat = mat
        self.E, self.nu = float(mat["E"]), float(mat["nu"])
        self.c, self.phi = float(mat.get("cohesion", 0)), float(mat.get("friction_angle", 0))
        self.psi = float(mat.get("dilatancy_angle", 0))
        self.eps_limit = float(mat.get("eps_limit", 0))
        self.p_a = float(mat.get("ambient_pressure", 0))
        self.rho = float(sample["density"])
        st = sample.get("initial_stress", [0, 0, 0])
        self.p0 = -float(st[0])  # lateral confining stress (compression positive)
        self.q_f = q_f_mohr_coulomb(self.p0, self.c, self.phi)
        # Elastic slope of q(eps_a) at constant lateral stress: 3D E; plane strain E / (1 - nu^2).
        self.slope_ref = self.E if self.dim == 3 else self.E / (1 - self.nu ** 2)
        self.status = self.info["run"]["status"]
        perf = self.info.get("performance", {})
        self.wall = perf.get("wall_seconds")
        self.mips = perf.get("mips")
        self.particles = self.info["run"]["particles"]
        self._probes()
        self.snaps = sorted(self.out.glob("particles_*.h5"))
        self._areas()
        self._q()

    def _probes(self):
        rows = np.genfromtxt(self.out / "probes.csv", delimiter=",", names=True)
        self.t = np.atleast_1d(rows["time"])
        self.ke = np.atleast_1d(rows["kinetic_energy"])
        self.F = np.atleast_1d(rows[f"{self.cap_name}_f{'xyz'[self.ax]}"])
        self.eps = self.v_cap * self.t / self.H0

    def snapshot(self, path):
        with h5py.File(path, "r") as h:
            s = {k: h[k][:] for k in h.keys() if k != "connectivity"}
            s["time"] = float(h.attrs["time"])
            s["step"] = int(h.attrs["step"])
        return s

    def _areas(self):
        ts, As = [], []
        self.X0 = None
        for p in self.snaps:
            s = self.snapshot(p)
            x, b = s["x"], s["body"]
            if self.X0 is None:
                self.X0 = x.copy()
                self.body = b.copy()
            ts.append(s["time"])
            As.append(self._top_area(s))
        self.snap_t = np.array(ts)
        self.snap_A = np.array(As)

    def _top_area(self, s):
        x, b = s["x"], s["body"]
        ax = self.ax
        cap_bottom = x[b == self.cap_id][:, ax].min()
        samp = b == self.sample_id
        top = samp & (x[:, ax] > cap_bottom - 1.5 * self.d)
        if "damage" in s:
            intact = top & (s["damage"] < DETACHED)
            if intact.sum() >= 0.5 * max(1, top.sum()):
                top = intact
        if top.sum() < 3:
            return float("nan")
        lat = [k for k in range(self.dim) if k != ax]
        centre_now = x[samp][:, lat].mean(axis=0)
        centre_ref = self.X0[samp][:, lat].mean(axis=0)
        r2 = ((x[top][:, lat] - centre_now) ** 2).sum(axis=1).mean()
        R2 = ((self.X0[top][:, lat] - centre_ref) ** 2).sum(axis=1).mean()
        ratio = r2 / R2
        return self.A0 * (ratio if self.dim == 3 else math.sqrt(ratio))

    def _q(self):
        ok = np.isfinite(self.snap_A)
        A = np.interp(self.t, self.snap_t[ok], self.snap_A[ok]) if ok.any() else np.full_like(self.t, self.A0)
        self.A = A
        self.sigma_a = self.F / A + self.p_a
        self.q = self.sigma_a - self.p0
        self.period = 2 * self.H0 / math.sqrt(self.E / self.rho)
        dtp = float(np.median(np.diff(self.t))) if len(self.t) > 1 else 1.0
        n = max(1, int(round(self.period / dtp)))
        self.window = n
        if len(self.q) > n:
            kern = np.ones(n) / n
            qs = np.convolve(self.q, kern, mode="same")
            h = n // 2
            qs[:h] = np.nan
            qs[len(qs) - (n - h - 1):] = np.nan if n > 1 else qs[len(qs) - (n - h - 1):]
            self.q_s = qs
        else:
            self.q_s = self.q.copy()

    # -- C1 ------------------------------------------------------------------------------------
    def initial_slope(self):
        """Least-squares slope of q_s(eps_a) over 10% <= q_s <= 50% of q_f, before the peak."""
        qs, e = self.q_s, self.eps
        fin = np.isfinite(qs)
        # the rising segment: from the last point below 10% of q_f before q_s first reaches 50% of
        # q_f, to that point (so a start-up transient near eps_a = 0 is not fitted)
        above = np.where(fin & (qs >= 0.5 * self.q_f))[0]
        if len(above) == 0:
            return None
        i1 = int(above[0])
        below = np.where(fin[:i1] & (qs[:i1] < 0.1 * self.q_f))[0]
        i0 = int(below[-1]) + 1 if len(below) else 0
        sel = np.zeros(len(qs), bool)
        sel[i0:i1 + 1] = True
        sel &= fin
        if sel.sum() < 5:
            return None
        k, b = np.polyfit(e[sel], qs[sel], 1)
        return {"slope": float(k), "slope_ref": self.slope_ref, "error": float(k / self.slope_ref - 1),
                "eps_range": [float(e[sel].min()), float(e[sel].max())], "points": int(sel.sum()),
                "intercept_eps": float(-b / k)}

    # -- C2 ------------------------------------------------------------------------------------
    def peak(self):
        """First peak of q_s: the largest value before q_s first falls 10% below its running
        maximum (after which the curve belongs to the post-failure stage), and the overall max."""
        qs, e = self.q_s, self.eps
        fin = np.isfinite(qs)
        run_max, i_first = -np.inf, None
        for i in np.where(fin)[0]:
            if qs[i] > run_max:
                run_max, i_first = qs[i], i
            elif qs[i] < 0.9 * run_max and run_max > 0.5 * self.q_f:
                break
        imax = int(np.nanargmax(np.where(fin, qs, -np.inf)))
        first = {"q": float(qs[i_first]), "eps_a": float(e[i_first])} if i_first is not None else None
        return {"first": first, "max": {"q": float(qs[imax]), "eps_a": float(e[imax])},
                "q_f": self.q_f, "error_first": float(qs[i_first] / self.q_f - 1) if first else None,
                "raw_max_q": float(np.nanmax(self.q))}

    # -- C3 ------------------------------------------------------------------------------------
    def band_snapshot(self, eps_after_peak=0.005):
        """The snapshot used for the band: the first one at least eps_after_peak past the first
        peak, or the last one."""
        pk = self.peak()["first"]
        target = (pk["eps_a"] if pk else 0) + eps_after_peak
        for p in self.snaps:
            s = self.snapshot(p)
            if self.v_cap * s["time"] / self.H0 >= target - 1e-12:
                return p, s
        p = self.snaps[-1]
        return p, self.snapshot(p)

    def band(self, s):
        """Inclination of the dominant shear band from horizontal, by a Hough transform of the
        most strained sample particles (eps_p >= the 90th percentile and >= 0.2 eps_limit), away
        from the cap and base (axial distance > 2 d): for each orientation, the particles are
        projected on the normal of the line (2D) / plane (3D), binned at 2 d, and the fullest bin
        scores. 2D: line direction theta in [0, 180) deg, 0.5 deg steps; 3D: plane normal at
        polar angle alpha in [0, 89] deg from the axis (= the plane's inclination from horizontal)
        and azimuth beta in [0, 360) deg, 1 and 5 deg steps."""
        x, b, ep = s["x"], s["body"], s["eps_p"]
        samp = b == self.sample_id
        ax = self.ax
        cap_bottom = x[b == self.cap_id][:, ax].min()
        zmin = x[samp][:, ax].min()
        inner = samp & (x[:, ax] < cap_bottom - 2 * self.d) & (x[:, ax] > zmin + 2 * self.d)
        if inner.sum() < 10:
            return None
        thr = max(np.percentile(ep[inner], 90), 0.2 * self.eps_limit if self.eps_limit > 0 else 0)
        sel = inner & (ep >= thr)
        n_sel = int(sel.sum())
        if n_sel < 5:
            return {"found": False, "selected": n_sel, "threshold": float(thr)}
        p = x[sel] - x[sel].mean(axis=0)
        w = 2 * self.d
        best = (-1, None)
        if self.dim == 2:
            for th in np.arange(0, 180, 0.5):
                t = math.radians(th)
                nrm = np.array([-math.sin(t), math.cos(t)])
                proj = p @ nrm
                cnt = np.bincount(np.floor((proj - proj.min()) / w).astype(int)).max()
                if cnt > best[0]:
                    best = (int(cnt), th)
            th = best[1]
            incl = th if th <= 90 else 180 - th
            dirn = "rising to +x" if th <= 90 else "rising to -x"
        else:
            for al in np.arange(0, 90, 1.0):
                for be in np.arange(0, 360, 5.0):
                    a, bb = math.radians(al), math.radians(be)
                    nrm = np.array([math.sin(a) * math.cos(bb), math.sin(a) * math.sin(bb), math.cos(a)])
                    proj = p @ nrm
                    cnt = np.bincount(np.floor((proj - proj.min()) / w).astype(int)).max()
                    if cnt > best[0]:
                        best = (int(cnt), (al, be))
            incl, dirn = best[1][0], f"dip azimuth {best[1][1]:.0f} deg"
        # Band thickness: the particles within +-d of the best line/plane over those selected.
        return {"found": True, "inclination_deg": float(incl), "direction": dirn, "in_band": best[0],
                "selected": n_sel, "fraction_on_band": best[0] / n_sel, "threshold": float(thr),
                "expected_deg": [45.0, 45.0 + self.phi / 2], "roscoe_deg": 45 + self.psi / 2,
                "coulomb_deg": 45 + self.phi / 2, "arthur_deg": 45 + (self.phi + self.psi) / 4,
                "time": s["time"], "eps_a": self.v_cap * s["time"] / self.H0}

    # -- C4 ------------------------------------------------------------------------------------
    def stability(self):
        """No NaN, kinetic energy against the work of the cap, detached particles in contact."""
        F, t = self.F, self.t
        work = np.concatenate([[0.0], np.cumsum(0.5 * (F[1:] + F[:-1]) * self.v_cap * np.diff(t))])
        pk = self.peak()["first"]
        post = self.eps >= (pk["eps_a"] if pk else 0)
        s = self.snapshot(self.snaps[-1])
        x, b, D = s["x"], s["body"], s.get("damage", np.zeros(len(s["x"])))
        samp = b == self.sample_id
        det = samp & (D >= DETACHED)
        finite = bool(np.all(np.isfinite(x)) and np.all(np.isfinite(self.ke)))
        # Sample particles within 1.5 d (the collision stress' reach) of each particle, itself
        # included: detached ones with another in reach are in contact; a sample particle with
        # none is isolated (thrown out of the mass: C4's "stay in contact" for every particle).
        xs = x[samp]
        reach = count_within(xs, xs, 1.5 * self.d)
        in_contact = int(np.sum(reach[det[samp]] > 1))
        isolated = int(np.sum(reach <= 1))
        # past the platens: above the cap's lowest particle or below the base's top (d below 0)
        ax, lat = self.ax, [k for k in range(self.dim) if k != self.ax]
        cap_bottom = x[b == self.cap_id][:, ax].min()
        past = (xs[:, ax] > cap_bottom) | (xs[:, ax] < -self.d)
        # left the cell: past the platens, or beyond 5 d of the initial lateral extent. A wedge
        # sliding out along a band at 45-60 deg moves sideways by up to the cap's travel (15 mm at
        # 15%), so this counts sliding as well as ejection; reported, not a pass mark.
        r = np.sqrt(((xs[:, lat] - self.X0[samp][:, lat].mean(axis=0)) ** 2).sum(axis=1))
        left = (r > self.W0 / 2 + 5 * self.d) | past
        W = work[-1]
        return {"status": self.status, "finite": finite, "eps_end": float(self.eps[-1]),
                "ke_max": float(self.ke.max()), "ke_max_post_peak": float(self.ke[post].max()) if post.any() else None,
                "ke_end": float(self.ke[-1]), "cap_work": float(W),
                "ke_max_over_work": float(self.ke.max() / W) if W > 0 else None,
                "ke_max_over_work_post_peak": float((self.ke[post] / np.maximum(work[post], 1e-300)).max()) if post.any() else None,
                "detached": int(det.sum()), "detached_in_contact": in_contact,
                "detached_in_contact_fraction": in_contact / det.sum() if det.any() else 1.0,
                "left_cell": int(left.sum()), "left_cell_fraction": float(left.mean()),
                "isolated": isolated, "past_platens": int(past.sum()),
                "lateral_growth_max": float(r.max() - self.W0 / 2)}

    def summary(self):
        out = {"name": self.name, "dir": str(self.out), "dim": self.dim, "d": self.d, "p0": self.p0,
               "p_a": self.p_a, "p_membrane": self.p_membrane, "E": self.E, "nu": self.nu, "c": self.c,
               "phi": self.phi, "psi": self.psi, "v_cap": self.v_cap, "H0": self.H0,
               "status": self.status, "particles": self.particles, "steps": self.info["run"].get("steps"),
               "dt": self.info["run"].get("dt"), "wall_seconds": self.wall, "mips": self.mips,
               "device": self.info["run"].get("device"), "precision": self.info["geosph"]["precision"],
               "smoothing_window_s": self.period, "q_f": self.q_f}
        out["C1"] = self.initial_slope()
        out["C2"] = self.peak()
        p, s = self.band_snapshot()
        out["C3"] = self.band(s)
        if out["C3"] is not None:
            out["C3"]["snapshot"] = p.name
        out["C4"] = self.stability()
        return out


# ---------------------------------------------------------------------------------------------
def fmt(v, spec):
    return "n/a" if v is None else format(v, spec)


def cmd_summary(args):
    rows = [Run(d).summary() for d in args.runs]
    rows.sort(key=lambda r: r["p0"])
    text = json.dumps(rows, indent=2)
    if args.json:
        Path(args.json).write_text(text + "\n")
    md = ["| run | p0 [kPa] | C1 slope / ref | C2 first peak q [kPa] | q_f [kPa] | error | C3 band [deg] | "
          "C4 eps_end, KE_max/W, detached in contact, isolated, past platens, lateral growth [mm] | wall [s] | Mip/s |",
          "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        c1 = f"{r['C1']['slope'] / 1e6:.2f} / {r['C1']['slope_ref'] / 1e6:.2f} MPa ({100 * r['C1']['error']:+.1f}%)" if r["C1"] else "n/a"
        pk = r["C2"]["first"]
        c3 = f"{r['C3']['inclination_deg']:.0f}" if r["C3"] and r["C3"].get("found") else "none"
        c4 = r["C4"]
        kew = c4["ke_max_over_work"]
        md.append(f"| {r['name']} | {r['p0'] / 1e3:.0f} | {c1} | {pk['q'] / 1e3:.1f} at {100 * pk['eps_a']:.2f}% | "
                  f"{r['q_f'] / 1e3:.1f} | {100 * r['C2']['error_first']:+.1f}% | {c3} | "
                  f"{100 * c4['eps_end']:.1f}%, {kew if kew is None else f'{kew:.3f}'}, "
                  f"{c4['detached_in_contact']}/{c4['detached']}, {c4['isolated']}, {c4['past_platens']}, "
                  f"{1e3 * c4['lateral_growth_max']:.1f} | "
                  f"{fmt(r['wall_seconds'], '.0f')} | {fmt(r['mips'], '.2f')} |")
    if args.markdown:
        Path(args.markdown).write_text("\n".join(md) + "\n")
    print("\n".join(md))


def cmd_plots(args):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    img = Path(args.img)
    img.mkdir(parents=True, exist_ok=True)
    runs = sorted((Run(d) for d in args.runs), key=lambda r: r.p0)
    prefix = args.prefix
    # q(eps_a) of all runs in one plot
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for k, r in enumerate(runs):
        col = f"C{k}"
        ax.plot(100 * r.eps, r.q / 1e3, color=col, alpha=0.25, lw=0.7)
        ax.plot(100 * r.eps, r.q_s / 1e3, color=col, lw=1.6, label=f"p0 = {r.p0 / 1e3:.0f} kPa")
        ax.axhline(r.q_f / 1e3, color=col, ls="--", lw=0.8)
        e = np.linspace(0, r.q_f / r.slope_ref, 10)
        ax.plot(100 * e, r.slope_ref * e / 1e3, color=col, ls=":", lw=0.8)
    ax.set_xlabel("axial strain eps_a = cap displacement / H [%]")
    ax.set_ylabel("q = sigma_a - p0 [kPa]")
    r0 = runs[0]
    ax.set_title(f"triaxial {r0.dim}D, d = {r0.d * 1e3:g} mm: q (thin: raw; thick: averaged over "
                 f"{r0.period * 1e3:.1f} ms)\ndashed: Mohr-Coulomb q_f; dotted: slope "
                 f"{'E' if r0.dim == 3 else 'E/(1-nu^2)'}", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_xlim(0, 100 * max(r.eps[-1] for r in runs))
    fig.tight_layout()
    fig.savefig(img / f"{prefix}-q-eps.png", dpi=130)
    plt.close(fig)
    # plastic strain snapshots: each run at four strains
    targets = [float(v) for v in args.snap_eps.split(",")]
    fig, axes = plt.subplots(len(runs), len(targets), figsize=(2.2 * len(targets), 3.6 * len(runs)), squeeze=False)
    for i, r in enumerate(runs):
        band = r.band(r.band_snapshot()[1])
        for j, te in enumerate(targets):
            best = min(r.snaps, key=lambda p: abs(r.v_cap * r.snapshot(p)["time"] / r.H0 - te))
            s = r.snapshot(best)
            x, b, ep = s["x"], s["body"], s["eps_p"]
            samp = b == r.sample_id
            if r.dim == 3:  # slice through the axis, |y| < d
                samp = samp & (np.abs(x[:, 1]) < r.d)
                px, pz = x[samp][:, 0], x[samp][:, 2]
            else:
                px, pz = x[samp][:, 0], x[samp][:, 1]
            a = axes[i][j]
            sc = a.scatter(1e3 * px, 1e3 * pz, c=np.minimum(ep[samp], r.eps_limit or 1), s=3 if r.d < 1.5e-3 else 6,
                           cmap="viridis", vmin=0, vmax=r.eps_limit or None, marker="s", linewidths=0)
            det = samp & (s.get("damage", np.zeros(len(x))) >= DETACHED)
            a.set_aspect("equal")
            a.set_title(f"p0 {r.p0 / 1e3:.0f} kPa, eps_a {100 * r.v_cap * s['time'] / r.H0:.1f}%\n"
                        f"detached {int(det.sum())}", fontsize=7)
            a.set_xlim(-45, 45)
            a.set_ylim(-5, 105)
            a.tick_params(labelsize=6)
        if band and band.get("found"):
            axes[i][-1].text(-43, -3, f"band {band['inclination_deg']:.0f} deg", fontsize=6, color="red")
    fig.colorbar(sc, ax=axes, shrink=0.6, label="eps_p (capped at eps_limit)")
    fig.savefig(img / f"{prefix}-eps-p.png", dpi=130)
    plt.close(fig)
    # kinetic energy and cap work
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for k, r in enumerate(runs):
        W = np.concatenate([[0.0], np.cumsum(0.5 * (r.F[1:] + r.F[:-1]) * r.v_cap * np.diff(r.t))])
        ax.semilogy(100 * r.eps, np.maximum(r.ke, 1e-12), color=f"C{k}", label=f"KE, p0 {r.p0 / 1e3:.0f} kPa")
        ax.semilogy(100 * r.eps, np.maximum(W, 1e-12), color=f"C{k}", ls="--", lw=0.8, label="cap work")
    ax.set_xlabel("eps_a [%]")
    ax.set_ylabel("J" if runs[0].dim == 3 else "J/m")
    ax.set_ylim(bottom=1e-5)
    ax.set_title("kinetic energy (solid) and work done by the cap (dashed)", fontsize=9)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(img / f"{prefix}-energy.png", dpi=130)
    plt.close(fig)
    print(f"plots in {img}: {prefix}-q-eps.png, {prefix}-eps-p.png, {prefix}-energy.png")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("summary")
    a.add_argument("runs", nargs="+")
    a.add_argument("--json")
    a.add_argument("--markdown")
    a.set_defaults(fn=cmd_summary)
    b = sub.add_parser("plots")
    b.add_argument("runs", nargs="+")
    b.add_argument("--img", required=True)
    b.add_argument("--prefix", default="triaxial")
    b.add_argument("--snap-eps", default="0.03,0.06,0.1,0.15", help="axial strains of the eps_p panels")
    b.set_defaults(fn=cmd_plots)
    args = ap.parse_args()
    args.fn(args)


if __name__ == "__main__":
    main()
