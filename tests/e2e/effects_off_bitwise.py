#!/usr/bin/python3
"""Effects on demand (issue #11): a law part switched off gives bitwise the state of the full
law with that part's coefficient at zero, where that is the same mathematics:
  rolling.model = "off"      vs  rolling coefficients 0 (particle-particle and wall);
  normal = "hertz"           vs  hertz_damped with cn = 0;
  tangential = "off"         vs  mindlin with mu = 0 (rolling off in both: it needs friction).
A falling, settling pour of 600 particles for 0.05 s, final states compared bit for bit.

usage: effects_off_bitwise.py SEGDEM DECK WORKDIR
"""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

segdem, deck, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
common = ["--set", "pack.count=600", "--set", "time.duration=0.05",
          "--set", "output.snapshot_interval=0"]
pairs = [
    ("rolling off", ["contact.rolling.model=off"],
     ["contact.rolling.coefficient_pp=0", "contact.rolling.coefficient_pw=0"]),
    ("normal damping off", ["contact.normal=hertz"], ["contact.cn=0"]),
    ("tangential off", ["contact.tangential=off", "contact.rolling.model=off"],
     ["contact.mu_pp=0", "contact.mu_pw=0", "contact.rolling.model=off"]),
]


def run(name, sets):
    out = os.path.join(work, name)
    args = [segdem, "run", deck, "--out", out] + common
    for s in sets:
        args += ["--set", s]
    p = subprocess.run(args, capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"{name}: {' '.join(args)} failed:\n{p.stderr}")
    with h5py.File(os.path.join(out, "final.h5")) as f:
        order = np.argsort(f["particles/all/id"][...])
        return {k: f[f"particles/all/{k}"][...][order] for k in ("position", "velocity", "omega")}


failed = 0
for k, (what, off, zero) in enumerate(pairs):
    a, b = run(f"{k}_off", off), run(f"{k}_zero", zero)
    same = all(np.array_equal(a[q].view(np.uint64), b[q].view(np.uint64)) for q in a)
    moving = float(np.abs(a["velocity"]).max())
    print(f"{what}: {'bitwise identical' if same else 'DIFFERENT'} "
          f"(max |v| {moving:.3g} m/s, so the pour was moving)")
    failed += not same
sys.exit(1 if failed else 0)
