#!/usr/bin/python3
"""segdem-analyze on real segdem runs.

- the same tables on 1 and 2 ranks (bytes), and from the snapshots or the merged run.h5;
- the run's own coordination column equals the contacts recounted from positions (cn_file_mismatch);
- a random packing scores psmi ~ 1 against another random packing of the same deck (another seed),
  and exactly 1 against itself;
- c(r) of the final state recomputed here with numpy from final.h5;
- tracked trajectories equal the snapshot positions;
- no NaN or inf anywhere; bad input exits 2 with the file named, an earlier analysis is kept.

usage: test_analyze_runs.py SEGDEM ANALYZE MERGE MAKE_REFERENCE DECK WORKDIR MPIEXEC
"""
import csv
import glob
import json
import math
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

segdem, analyze, merge, make_reference, deck, work, mpiexec = sys.argv[1:8]
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def run(cmd, expect=0):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != expect:
        print("command:", " ".join(cmd), "\nstdout:", p.stdout, "\nstderr:", p.stderr)
        raise SystemExit(f"exit {p.returncode}, expected {expect}: {' '.join(cmd)}")
    return p


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
run_a, run_b = os.path.join(work, "a"), os.path.join(work, "b")
run([mpiexec, "-n", "2", segdem, "run", deck, "--out", run_a])
# The reference: tools/make_reference packs the same deck with the next seed and settles it.
env = dict(os.environ, SEGDEM=segdem)
subprocess.run([make_reference, deck, run_b, "--count", "2500", "--settle", "0.2"], env=env,
               check=True, capture_output=True)
ref_b = os.path.join(run_b, "final.h5")

# 1 vs 2 ranks: byte-identical output.
out1, out2 = os.path.join(work, "an1"), os.path.join(work, "an2")
common = ["--reference", ref_b, "--track-sample", "3"]
run([analyze, run_a, "-o", out1] + common)
run([mpiexec, "-n", "2", analyze, run_a, "-o", out2] + common)
names = sorted(os.listdir(out1))
check(len(names) == 12, f"12 output files, got {names}")
check(names == sorted(os.listdir(out2)), "same files on 2 ranks")
for n in names:
    if n == "summary.json":
        continue
    with open(os.path.join(out1, n), "rb") as f1, open(os.path.join(out2, n), "rb") as f2:
        check(f1.read() == f2.read(), f"{n} identical on 1 and 2 ranks")

# Every row of every table has as many fields as its header.
for n in names:
    if n.endswith(".csv"):
        with open(os.path.join(out1, n), newline="") as f:
            table = list(csv.reader(f))
        check(all(len(r) == len(table[0]) for r in table), f"{n}: every row as wide as the header")

# No NaN / inf text anywhere.
for n in names:
    text = open(os.path.join(out1, n)).read().lower()
    check("nan" not in text and "inf," not in text and ",inf" not in text, f"no NaN/inf in {n}")

# The merged file gives the same numbers (the frame column names frames differently).
run([merge, run_a])
out3 = os.path.join(work, "an3")
run([analyze, os.path.join(run_a, "run.h5"), "-o", out3] + common)
for n in names:
    if not n.endswith(".csv") or n == "final_particles.csv":
        continue
    a, m = rows(os.path.join(out1, n)), rows(os.path.join(out3, n))
    strip = lambda rs: [{k: v for k, v in r.items() if k != "frame"} for r in rs]
    check(strip(a) == strip(m), f"{n}: snapshots and merged run.h5 agree")

# The engine's coordination equals the contacts recounted from positions, in every frame.
coord = rows(os.path.join(out1, "coordination.csv"))
check(len(coord) == 2 * 5, f"coordination: 2 species x 5 frames, got {len(coord)}")
check(all(r["cn_file_mismatch"] == "0" for r in coord), "coordination recounted = the run's own")

summary = json.load(open(os.path.join(out1, "summary.json")))
fin = summary["final"]
check(summary["reference"]["measured"], "reference measured")
check(0.85 <= fin["psmi"] <= 1.15, f"random packing vs another one: psmi {fin['psmi']} ~ 1")
check(0.85 <= fin["unlike_ratio"] <= 1.15, f"unlike ratio {fin['unlike_ratio']} ~ 1")
check(fin["n_sampled"] + fin["n_excluded_moving"] + fin["n_excluded_no_contact"] == fin["n"],
      "every particle sampled or counted as excluded")

# The other way round, and against itself (exactly 1 by definition).
out4 = os.path.join(work, "an4")
run([analyze, run_b, "-o", out4, "--reference", os.path.join(run_a, "final.h5")])
f4 = json.load(open(os.path.join(out4, "summary.json")))["final"]
check(0.85 <= f4["psmi"] <= 1.15, f"b against a: psmi {f4['psmi']} ~ 1")
out5 = os.path.join(work, "an5")
run([analyze, os.path.join(run_a, "final.h5"), "-o", out5, "--reference",
     os.path.join(run_a, "final.h5")])
f5 = json.load(open(os.path.join(out5, "summary.json")))["final"]
check(abs(f5["psmi"] - 1) < 1e-12 and abs(f5["unlike_ratio"] - 1) < 1e-12,
      f"a state against itself: psmi {f5['psmi']}, unlike ratio {f5['unlike_ratio']} = 1")

# c(r) of the whole bed recomputed with numpy: a box is a "slot" around x = 0 with R = 0.02 m.
with h5py.File(os.path.join(run_a, "final.h5")) as f:
    x = f["particles/all/position"][...]
    v = f["particles/all/velocity"][...]
    r = f["particles/all/radius"][...]
    sp = f["particles/all/species"][...]
    ids = f["particles/all/id"][...]
rest = np.linalg.norm(v, axis=1) <= 0.05
xi = np.minimum(np.abs(x[:, 0]) / 0.02, 1.0)
ann = np.minimum((xi * 5).astype(int), 4)
vol = 4 / 3 * math.pi * r**3
all_conc = rows(os.path.join(out1, "concentration.csv"))
last = max(int(r_["step"]) for r_ in all_conc)  # final.h5 is the last snapshot's state
conc = [r_ for r_ in all_conc if int(r_["step"]) == last and r_["layer"] == "all"]
check(len(conc) == 5, "5 annuli of the whole bed")
for row in conc:
    k = int(row["annulus"])
    sel = rest & (ann == k)
    vs, vl = vol[sel & (sp == 0)].sum(), vol[sel & (sp == 1)].sum()
    check(int(row["n_small"]) == int((sel & (sp == 0)).sum()), f"annulus {k}: n_small")
    check(abs(float(row["c"]) - vs / (vs + vl)) < 1e-9, f"annulus {k}: c {row['c']} vs {vs / (vs + vl)}")

# Trajectories are the snapshot positions of the tracked ids.
track = rows(os.path.join(out1, "trajectories.csv"))
tracked = sorted({int(t["id"]) for t in track})
check(len(tracked) == 6, f"3 tracked per species, got {tracked}")
snaps = {os.path.basename(p)[:-3]: p for p in glob.glob(os.path.join(run_a, "snap_*.h5"))}
snaps["final"] = os.path.join(run_a, "final.h5")
for t in track:
    with h5py.File(snaps[t["frame"]]) as f:
        sid = f["particles/all/id"][...]
        j = int(np.nonzero(sid == int(t["id"]))[0][0])
        p = f["particles/all/position"][j]
    got = np.array([float(t["x"]), float(t["y"]), float(t["z"])])
    check(np.allclose(got, p, rtol=1e-9, atol=1e-12), f"trajectory of {t['id']} at {t['frame']}")

# The figures of tools/plot_analysis.py from these tables (and the cross-sections from the run).
plot = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                    "tools", "plot_analysis.py")
figs = os.path.join(work, "figs")
run([sys.executable, plot, out1, "--run", run_a, "--out", figs, "--times", "0,0.2"])
for png in ("mixing_vs_height.png", "mixing_vs_radius.png", "mixing_vs_time.png",
            "concentration_vs_radius.png", "cn_histogram.png", "velocity_vs_time.png",
            "trajectories.png", "cross_section.png"):
    path = os.path.join(figs, png)
    check(os.path.exists(path) and os.path.getsize(path) > 1000, f"figure {png}")
p = run([sys.executable, plot, run_a], expect=2)
check("summary.json" in p.stderr, f"plot_analysis on a run folder names what is missing: {p.stderr}")

# Bad input.
before = {n: open(os.path.join(out1, n), "rb").read() for n in names}
p = run([analyze, run_a, "-o", out1], expect=2)
check("exists" in p.stderr and "--overwrite" in p.stderr, f"refuses an existing analysis: {p.stderr}")
check(all(open(os.path.join(out1, n), "rb").read() == before[n] for n in names),
      "the earlier analysis is untouched")
p = run([analyze, os.path.join(work, "nope")], expect=2)
check("nope" in p.stderr, f"missing run named: {p.stderr}")
broken = os.path.join(work, "broken")
os.makedirs(broken)
for s in sorted(glob.glob(os.path.join(run_a, "snap_*.h5"))):
    shutil.copy(s, broken)
victim = sorted(glob.glob(os.path.join(broken, "snap_*.h5")))[1]
with open(victim, "r+b") as f:
    f.truncate(os.path.getsize(victim) // 2)
p = run([analyze, broken, "-o", os.path.join(work, "an-broken")], expect=2)
check(os.path.basename(victim) in p.stderr, f"truncated snapshot named: {p.stderr}")
p = run([analyze, run_a, "-o", os.path.join(work, "an6"), "--track", "123456789"], expect=2)
check("123456789" in p.stderr, f"unknown tracked id named: {p.stderr}")
p = run([analyze, run_a, "-o", os.path.join(work, "an7"), "--layers", "0"], expect=2)
check("layers" in p.stderr, f"bad --layers named: {p.stderr}")
p = run([analyze, run_a, "-o", os.path.join(work, "an8"), "--reference",
         os.path.join(run_a, "deck.resolved.toml")], expect=2)
check("deck.resolved.toml" in p.stderr, f"a reference that is no state is named: {p.stderr}")

init_deck = os.path.join(work, "with-init.toml")
with open(init_deck, "w") as f:
    f.write(open(deck).read() + f'\n[init]\nfrom = "{os.path.join(run_a, "final.h5")}"\n')
p = subprocess.run([make_reference, init_deck, os.path.join(work, "ref-x")], env=env,
                   capture_output=True, text=True)
check(p.returncode == 2 and "[init]" in p.stderr, f"make_reference refuses a deck with [init]: {p.stderr}")
p = subprocess.run([make_reference, deck, os.path.join(work, "ref-y"), "--count", "-3"], env=env,
                   capture_output=True, text=True)
check(p.returncode == 2 and "--count" in p.stderr, f"make_reference: bad --count: {p.stderr}")

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("segdem-analyze on real runs: all checks passed")
