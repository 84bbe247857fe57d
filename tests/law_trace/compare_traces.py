#!/usr/bin/python3
"""The engine (law-trace) against the independent Python reference (tests/reference) on every
scenario deck: the same deck, traced step by step by both, must agree to TOL relative to each
quantity's scale over the run (positions: the largest |x| of a particle's path plus its diameter;
velocities and spins: the largest |v|, |w| reached), at every step.

usage: compare_traces.py LAW_TRACE REFERENCE_DIR WORKDIR [--tol 1e-10] [--only NAME]
"""
import argparse
import csv
import glob
import os
import subprocess
import sys
import tomllib

import numpy as np


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    cols = ["x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"]
    steps = np.array([int(r["step"]) for r in rows])
    ids = np.array([int(r["id"]) for r in rows])
    data = np.array([[float(r[c]) for c in cols] for r in rows])
    return steps, ids, data


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("law_trace")
    ap.add_argument("reference_dir")
    ap.add_argument("work")
    ap.add_argument("--tol", type=float, default=1e-10)
    ap.add_argument("--only")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    decks = sorted(glob.glob(os.path.join(a.reference_dir, "scenarios", "*.toml")))
    if a.only:
        decks = [d for d in decks if a.only in os.path.basename(d)]
    if not decks:
        print(f"no scenario decks in {a.reference_dir}/scenarios")
        return 1
    worst_all, failed = 0.0, []
    for deck in decks:
        name = os.path.basename(deck)[:-5]
        with open(deck, "rb") as f:
            d = tomllib.load(f)
        steps = int(round(d["time"]["duration"] / d["time"]["dt"]))
        cpp, py = os.path.join(a.work, name + ".cpp.csv"), os.path.join(a.work, name + ".py.csv")
        for cmd in ([a.law_trace, deck, "--steps", str(steps), "--out", cpp],
                    ["/usr/bin/python3", os.path.join(a.reference_dir, "dem_reference.py"), deck,
                     "--steps", str(steps), "--out", py]):
            p = subprocess.run(cmd, capture_output=True, text=True)
            if p.returncode != 0:
                print(f"{name}: {' '.join(cmd)} failed:\n{p.stderr}")
                return 1
        s1, i1, x1 = load(cpp)
        s2, i2, x2 = load(py)
        if not (np.array_equal(s1, s2) and np.array_equal(i1, i2)):
            failed.append(name)
            print(f"{name}: the traces have different rows")
            continue
        err = np.zeros(3)
        first_bad = None
        for g, cols in enumerate((slice(0, 3), slice(3, 6), slice(6, 9))):
            for pid in np.unique(i1):
                m = i1 == pid
                scale = max(np.abs(x1[m, cols]).max(), np.abs(x2[m, cols]).max(), 1e-300)
                if g == 0:
                    scale += 0.01  # positions: a centimetre, the size of the scene
                diff = np.abs(x1[m, cols] - x2[m, cols]).max(axis=1) / scale
                err[g] = max(err[g], diff.max())
                bad = np.nonzero(diff > a.tol)[0]
                if bad.size and (first_bad is None or s1[m][bad[0]] < first_bad[0]):
                    first_bad = (s1[m][bad[0]], pid, ("position", "velocity", "spin")[g])
        worst = err.max()
        worst_all = max(worst_all, worst)
        status = "ok" if worst <= a.tol else "FAIL"
        print(f"{name:<40} {steps:>6} steps  max rel. diff: x {err[0]:.1e}  v {err[1]:.1e}  "
              f"w {err[2]:.1e}  {status}" +
              (f"  (first above tol: step {first_bad[0]}, particle {first_bad[1]}, {first_bad[2]})"
               if first_bad else ""))
        if worst > a.tol:
            failed.append(name)
    print(f"{len(decks)} scenarios, worst relative difference {worst_all:.2e}, tolerance {a.tol:g}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
