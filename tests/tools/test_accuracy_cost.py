"""tools/accuracy-cost end to end on a tiny hopper fill (tests/tools/accuracy_tiny.toml, ~280
particles): plan three rows, run them, measure the per-contact errors and the skin table, write
the report. Checked against expectations that do not come from the tool:
- the per-contact errors shrink with dt (velocity Verlet converges: the error at 0.05 t_R is
  below the error at 0.3 t_R for every contact type), and the converged restitution of the
  clamped Table 1 law is physics.md 1.3's 0.4231;
- every skin gives bitwise the same final state (recomputed here with h5py, not read from the
  report), and the report says so;
- bed height and solid fraction recomputed here from one final state match report.json;
- bad input exits 2 with a message naming it, and a second plan adds nothing.

usage: test_accuracy_cost.py REPO BUILD WORKDIR
"""
import json
import os
import pathlib
import shutil
import subprocess
import sys

import h5py
import numpy as np

repo, build, work = pathlib.Path(sys.argv[1]), sys.argv[2], pathlib.Path(sys.argv[3])
tool = [sys.executable, str(repo / "tools" / "accuracy-cost")]
deck = repo / "tests" / "tools" / "accuracy_tiny.toml"
env = dict(os.environ, SEGDEM_BUILD=build)
failures = []


def check(cond, what):
    print(("ok: " if cond else "FAIL: ") + what)
    if not cond:
        failures.append(what)


def run(*args, expect=0):
    r = subprocess.run(tool + [str(a) for a in args], capture_output=True, text=True, env=env)
    if r.returncode != expect:
        print(r.stdout[-3000:], r.stderr[-3000:])
    check(r.returncode == expect, f"accuracy-cost {' '.join(map(str, args))} exits {expect}")
    return r


if work.exists():
    shutil.rmtree(work)
work.mkdir(parents=True)
out = work / "ladder"
doc = work / "doc" / "accuracy-vs-cost.md"

# Bad input first: nothing planned yet, an unknown row, a non-deck.
r = run("report", out, "--doc", doc, expect=2)
check("no plan.json" in r.stderr, "report before plan names the missing plan")
r = run("plan", out, "--deck", deck, "--rows", "b-base,no-such-row", expect=2)
check("no-such-row" in r.stderr and "b-base" in r.stderr and not out.exists(),
      "an unknown row is named with the rows, and nothing is written")
r = run("plan", out, "--deck", repo / "tests" / "hostile" / "two_spheres.toml", expect=2)
check("two_spheres.toml" in r.stderr and "cone" in r.stderr and not out.exists(),
      "a deck without a hopper is refused before anything is written")
r = run("plan", out, "--seeds-a", "2", expect=2)
check("at least 3" in r.stderr, "fewer than 3 seeds is refused")

rows = "a-dt-0.3,b-base,b-rolling-off"
r = run("plan", out, "--deck", deck, "--rows", rows, "--seeds-a", "3", "--seeds-b", "3")
check("3 rows added" in r.stdout, "three rows planned")
r = run("plan", out, "--deck", deck, "--rows", rows)
check("0 rows added" in r.stdout, "a second plan adds nothing")
run("run", out, "--jobs", "2")
run("contacts", out)
run("skin", out, "--repeats", "1", "--jobs", "2")
run("report", out, "--doc", doc, "--reference-count", "300")

text = doc.read_text()
for head in ("## Table A", "## Table B", "## Table C", "## Recommendation"):
    check(head in text, f"the report has {head}")
check((doc.parent / "figures" / "accuracy-vs-cost.png").stat().st_size > 10000,
      "the Pareto figure is written")

# A section another ladder wrote, after the kept marker, survives a new report; the generated
# part is written anew (not appended twice).
kept = ("<!-- kept by tools/accuracy-cost report: a test section -->\n"
        "## Table B, test rows\n\nkept text 7f3a\n")
doc.write_text(text.rstrip() + "\n\n" + kept)
run("report", out, "--doc", doc, "--reference-count", "300")
again = doc.read_text()
check(again.count("kept text 7f3a") == 1 and again.rstrip().endswith("kept text 7f3a"),
      "the kept section is kept once, at the end")
check(again.count("## Table A") == 1, "the generated part is not duplicated")
text = again

# Per-contact errors converge with dt; the converged restitution is the clamped Table 1 value.
contacts = json.loads((out / "contacts.json").read_text())
by_ratio = {round(r["dt_over_t_r"], 3): {c["contact"]: c for c in r["contacts"]}
            for r in contacts["rows"]}
fine, coarse = by_ratio[0.05], by_ratio[0.3]
for label in fine:
    check(abs(fine[label]["e_error_worst"]) < abs(coarse[label]["e_error_worst"]) and
          abs(fine[label]["tc_error_mean"]) < abs(coarse[label]["tc_error_mean"]),
          f"{label}: the errors at 0.05 t_R are below those at 0.3 t_R")
    check(abs(fine[label]["restitution"] - 0.4231) < 5e-4,
          f"{label}: converged e {fine[label]['restitution']:.5f} is physics.md's 0.4231")

# Skin: every final state equals the deck skin's to the bit (recomputed here).
def state(path):
    with h5py.File(path, "r") as f:
        order = np.argsort(f["/particles/all/id"][...])
        return [f[f"/particles/all/{k}"][...][order] for k in ("id", "position", "velocity", "omega")]


skins = sorted((out / "skin").glob("skin-*d-run1"))
check(len(skins) == 4, "four skin runs")
base = state(out / "skin" / "skin-0.25d-run1" / "final.h5")
for s in skins:
    other = state(s / "final.h5")
    check(all(a.shape == b.shape and a.tobytes() == b.tobytes() for a, b in zip(base, other)),
          f"{s.name}: bitwise the state of skin 0.25 d")
table_c = text.split("## Table C")[1].split("## Recommendation")[0]
check(table_c.count("| yes |") == 4 and "**no**" not in table_c, "Table C says bitwise for all four")

# Bed height and solid fraction of one fill, recomputed.
report = json.loads((out / "report.json").read_text())
seed = next(s for s in report["rows"]["b-base"] if s["case"] == "seed1")
with h5py.File(out / "b-base" / "runs" / "seed1" / "final.h5", "r") as f:
    z = f["/particles/all/position"][...][:, 2]
    rad = f["/particles/all/radius"][...]
h = np.percentile(z, 99.0)
check(abs(seed["h_bed"] - 1e3 * h) < 1e-9, f"bed height {seed['h_bed']:.3f} mm recomputed")
z0, z1 = 0.002, 0.5 * h
sel = (z >= z0) & (z < z1)
R = lambda zz: 0.006 + (0.045 - 0.006) * zz / 0.06
v = np.pi * (z1 - z0) * (R(z0) ** 2 + R(z0) * R(z1) + R(z1) ** 2) / 3
phi = np.sum(4 / 3 * np.pi * rad[sel] ** 3) / v
# (0.2 s in, the tiny fill is still pouring: its lower half holds 0.14 ... 0.43 over the seeds.)
check(abs(seed["phi"] - phi) < 1e-12 and 0.1 < phi < 0.7, f"solid fraction {phi:.4f} recomputed")
table_a = text.split("### A.2")[1].split("## Table B")[0]
table_b = text.split("## Table B")[1].split("## Table C")[0]
check("| 0.3 |" in table_a and "| 0.433 |" in table_a, "Table A lists both planned dt rows")
check("| base |" in table_b and "| rolling-off |" in table_b, "Table B lists both planned rows")

print(f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
