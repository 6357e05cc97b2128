#!/usr/bin/env python3
"""Compare two geosph checkpoints field by field (e.g. a GPU and a CPU run of the same case).
Prints the largest absolute and relative difference of every field; exits 1 if any field differs
by more than --rtol relative to that field's largest magnitude. Usage:
  compare_checkpoints.py A.h5 B.h5 [--rtol 1e-12]"""
import argparse
import sys

import h5py
import numpy as np


def fields(path):
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[...]
        f.visititems(visit)
    return out


def main():
    p = argparse.ArgumentParser()
    p.add_argument("a")
    p.add_argument("b")
    p.add_argument("--rtol", type=float, default=1e-12)
    args = p.parse_args()
    fa, fb = fields(args.a), fields(args.b)
    if sorted(fa) != sorted(fb):
        sys.exit(f"different fields: {sorted(fa)} vs {sorted(fb)}")
    worst = 0.0
    for name in sorted(fa):
        a, b = fa[name].astype(float), fb[name].astype(float)
        if a.shape != b.shape:
            sys.exit(f"{name}: shapes {a.shape} vs {b.shape}")
        diff = float(np.max(np.abs(a - b))) if a.size else 0.0
        scale = float(np.max(np.abs(a))) if a.size else 0.0
        rel = diff / scale if scale > 0 else diff
        worst = max(worst, rel)
        print(f"{name:>24}: max |a-b| = {diff:.3e}, relative to max |a| = {rel:.3e}")
    print(f"worst relative difference {worst:.3e} (tolerance {args.rtol:g})")
    sys.exit(0 if worst <= args.rtol else 1)


if __name__ == "__main__":
    main()
