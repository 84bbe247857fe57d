#!/usr/bin/python3
"""Compares two segdem snapshot files bit for bit after sorting by particle id.

Usage: compare_states.py A.h5 B.h5
Exit 0 when id, species, radius, position, velocity, omega and coordination are identical to the
bit; exit 1 naming the first differing particle and field otherwise."""
import sys

import h5py
import numpy as np

FIELDS = ["species", "radius", "position", "velocity", "omega", "coordination"]


def load(path):
    with h5py.File(path, "r") as f:
        g = f["particles/all"]
        ids = g["id"][...]
        order = np.argsort(ids, kind="stable")
        data = {"id": ids[order]}
        for name in FIELDS:
            data[name] = g[name][...][order]
        return data, int(f.attrs["step"])


def main():
    a, step_a = load(sys.argv[1])
    b, step_b = load(sys.argv[2])
    if step_a != step_b:
        print(f"steps differ: {step_a} vs {step_b}")
        return 1
    if a["id"].shape != b["id"].shape or not np.array_equal(a["id"], b["id"]):
        print(f"particle ids differ ({a['id'].size} vs {b['id'].size} particles)")
        return 1
    for name in FIELDS:
        x, y = np.ascontiguousarray(a[name]), np.ascontiguousarray(b[name])
        if x.shape[0] == 0:
            continue
        same = x.view(np.uint8).reshape(x.shape[0], -1) == y.view(np.uint8).reshape(y.shape[0], -1)
        bad = np.where(~same.all(axis=1))[0]
        if bad.size:
            k = bad[0]
            print(f"{name} differs for {bad.size} particles; first id {a['id'][k]}: "
                  f"{x[k]!r} vs {y[k]!r}")
            return 1
    print(f"identical: {a['id'].size} particles at step {step_a}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
