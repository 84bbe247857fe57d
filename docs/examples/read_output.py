#!/usr/bin/python3
"""Reading segdem output with h5py and numpy (Debian: apt install python3-h5py).

    read_output.py FILE.h5 [FILE.h5 ...]

Each FILE is a snapshot (snap_NNNNNN.h5, format "segdem-snapshot") or a merged run (run.h5 from
segdem-merge, format "segdem-run"). For a snapshot it prints N, the time and the particles sorted
by id; for a run, N, the time axis and the trajectory of one particle. See docs/reading-output.md.
"""
import sys

import h5py
import numpy as np


def text(value):
    """segdem stores strings as fixed-length UTF-8; h5py returns them as bytes."""
    return value.decode("utf-8") if isinstance(value, (bytes, np.bytes_)) else str(value)


def read_snapshot(path):
    with h5py.File(path, "r") as f:
        all_ = f["particles/all"]
        order = np.argsort(all_["id"][...])  # files are in rank order; sort by id
        snap = {name: all_[name][...][order] for name in
                ("id", "species", "radius", "position", "velocity", "omega", "coordination")}
        snap["species_names"] = [text(s) for s in all_["species"].attrs.get("names", [])]
        snap["step"] = int(f.attrs["step"])
        snap["time"] = float(f.attrs["time"])
        snap["observables"] = {k: float(v[()]) for k, v in f["observables"].items()}
        snap["deck"] = text(f["parameters/deck"][()])
    return snap


def show_snapshot(path):
    s = read_snapshot(path)
    n = len(s["id"])
    print(f"{path}: snapshot at step {s['step']}, t = {s['time']:.6g} s, N = {n}")
    print(f"  species: {s['species_names']}  observables: {s['observables']}")
    for j in range(min(n, 3)):
        print(f"  id {s['id'][j]}: species {s['species'][j]}, r = {s['radius'][j]:.4g} m, "
              f"x = {s['position'][j]}, contacts = {s['coordination'][j]}")


def show_run(path):
    with h5py.File(path, "r") as f:
        all_ = f["particles/all"]
        ids = all_["id"][...]                  # every particle of the run, ascending
        radius = all_["radius"][...]
        time = all_["position/time"][...]      # [T]
        step = all_["position/step"][...]
        pos = all_["position/value"]           # [T][N][3], NaN where a particle is absent
        print(f"{path}: merged run, N = {len(ids)} particles over {len(time)} frames")
        print(f"  time axis (s): {np.array2string(time, precision=6)}")
        print(f"  steps: {step.tolist()}")
        # Pick the particle present in the most frames (padding is NaN in position).
        present = ~np.isnan(pos[:, :, 0])      # reads [T][N]; fine for a demo
        counts = present.sum(axis=0)
        j = int(np.argmax(counts))
        track = pos[:, j, :]                   # one particle: a [T][3] slice
        print(f"  trajectory of id {ids[j]} (r = {radius[j]:.4g} m), "
              f"present in {counts[j]} of {len(time)} frames:")
        for t in range(len(time)):
            where = "not in the domain" if np.isnan(track[t, 0]) else str(track[t])
            print(f"    t = {time[t]:.6g} s: {where}")
        if "observables" in f:
            for name, g in f["observables"].items():
                print(f"  observable {name}: {g['value'][...]}")


def main(paths):
    if not paths:
        print(__doc__, file=sys.stderr)
        return 2
    for path in paths:
        with h5py.File(path, "r") as f:
            fmt = text(f.attrs.get("format", b"?"))
        if fmt == "segdem-snapshot":
            show_snapshot(path)
        elif fmt == "segdem-run":
            show_run(path)
        else:
            print(f"{path}: not a segdem file (format {fmt!r})", file=sys.stderr)
            return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
