#!/usr/bin/python3
"""Checks tools/paper_size_tables.py on a synthetic paper_study folder made here: the per-case
rows and the per-reading mean and sd are those computed here from the same numbers, the last
frame of each mixing table is used, and a folder without analysed cases exits 2.

usage: test_paper_size_tables.py SCRIPT WORK_DIR
"""
import json
import os
import shutil
import statistics
import subprocess
import sys

script, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def case(reading, seed, seg, axis, wall, radial, height):
    d = os.path.join(work, f"base-{reading}", "analysis", seed)
    os.makedirs(d)
    json.dump({"final": {"n": 81283, "segregation": seg, "c_centre_over_chi": axis,
                         "c_wall_over_chi": wall}}, open(os.path.join(d, "summary.json"), "w"))
    for name, key, values in (("mixing_radial", "annulus", radial),
                              ("mixing_height", "layer", height)):
        with open(os.path.join(d, name + ".csv"), "w") as f:
            f.write(f"frame,{key},psmi_poole\n")
            for k, v in enumerate(values):  # an early frame that must be ignored
                f.write(f"snap_000001,{k},9.99\n")
            for k, v in reversed(list(enumerate(values))):  # out of order on purpose
                f.write(f"final,{k},{v}\n")


case("cone", "seed1", 0.22, 1.19, 0.66, [0.72, 0.48], [0.70, 0.56])
case("cone", "seed2", 0.24, 1.21, 0.62, [0.70, 0.46], [0.74, 0.58])
case("slot", "seed1", 0.23, 1.17, 0.57, [0.71, 0.45], [0.65, 0.60])
r = subprocess.run([script, work], capture_output=True, text=True)
check(r.returncode == 0, f"exit 0 ({r.returncode}: {r.stderr.strip()})")
lines = r.stdout.splitlines()
row = next((l for l in lines if l.startswith("| cone | seed1 |")), "")
check("| 0.220 | 1.19 | 0.66 | 0.72 / 0.48 | 0.70 / 0.56 |" in row, f"cone seed1 row: {row}")
mean = next((l for l in lines if l.startswith("| **cone, mean**")), "")
sd = statistics.stdev([0.22, 0.24])
check(f"| {0.23:.3f} ± {sd:.3f} |" in mean and "2 seeds" in mean, f"cone mean row: {mean}")
check(f"{0.71:.3f} ± {statistics.stdev([0.72, 0.70]):.3f}" in mean, "mean of the axis annulus")
check("9.99" not in r.stdout, "only the last frame")
empty = os.path.join(work, "empty")
os.makedirs(empty)
r = subprocess.run([script, empty], capture_output=True, text=True)
check(r.returncode == 2 and "no analysed base case" in r.stderr, "no case: exit 2")
print("all checks passed" if not failures else f"{len(failures)} checks failed")
sys.exit(1 if failures else 0)
