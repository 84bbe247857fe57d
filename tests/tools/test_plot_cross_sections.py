#!/usr/bin/python3
"""Checks tools/plot_cross_sections.py on synthetic snapshots made here with h5py: it picks the
snapshot nearest each asked time, counts the particles of the slab as counted here, writes a
PNG, and refuses a folder without snapshots and bad --times with exit 2.

usage: test_plot_cross_sections.py SCRIPT WORK_DIR
"""

import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

script, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


rng = np.random.default_rng(3)
expected = {}
for k, t in enumerate((0.1, 0.2, 0.3)):
    n = 50 * (k + 1)
    x = np.column_stack([rng.uniform(-0.02, 0.02, n), rng.uniform(-0.02, 0.02, n),
                         rng.uniform(0, 0.05, n)])
    expected[k] = int((np.abs(x[:, 1]) < 0.004).sum())
    with h5py.File(os.path.join(work, f"snap_{k:06d}.h5"), "w") as f:
        f.attrs["time"] = t
        g = f.create_group("particles/all")
        g["position"] = x
        g["radius"] = np.full(n, 1e-3)
        g["species"] = (np.arange(n) % 2).astype(np.int32)
        g["species"].attrs["names"] = np.array([b"small", b"large"])
        box = g.create_group("box")
        box.attrs["lo"] = np.array([-0.025, -0.025, 0.0])
        box.attrs["hi"] = np.array([0.025, 0.025, 0.06])

out = os.path.join(work, "xs.png")
r = subprocess.run([script, work, out, "--times", "0.12,0.29", "--slab", "0.004"],
                   capture_output=True, text=True)
check(r.returncode == 0, f"exit 0 ({r.returncode}: {r.stderr.strip()})")
lines = [l for l in r.stdout.splitlines() if "particles in the slab" in l]
check(len(lines) == 2, "one line per panel")
check(len(lines) == 2 and "snap_000000.h5" in lines[0] and "snap_000002.h5" in lines[1],
      "the snapshots nearest 0.12 and 0.29 s")
check(len(lines) == 2 and f": {expected[0]} particles" in lines[0] and
      f": {expected[2]} particles" in lines[1], f"slab counts {expected[0]}, {expected[2]}")
check(os.path.exists(out) and open(out, "rb").read(8) == b"\x89PNG\r\n\x1a\n", "a PNG")
empty = os.path.join(work, "empty")
os.makedirs(empty)
r = subprocess.run([script, empty, out], capture_output=True, text=True)
check(r.returncode == 2 and "no snap_*.h5" in r.stderr, "a folder without snapshots: exit 2")
r = subprocess.run([script, work, out, "--times", "soon"], capture_output=True, text=True)
check(r.returncode == 2 and "--times 'soon'" in r.stderr, "bad --times: exit 2")
print("all checks passed" if not failures else f"{len(failures)} checks failed")
sys.exit(1 if failures else 0)
