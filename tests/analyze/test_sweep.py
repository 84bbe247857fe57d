#!/usr/bin/python3
"""tools/sweep end to end on tiny cases, and every job template in jobs/ rendered and run dry.

- generate: a 2 x 2 mu_s x mu_r grid gives four decks that each pass `segdem check` and carry
  their values; a second generate into the same folder, and a grid with a bad value, are refused
  and write nothing;
- run --local runs the four cases (resumable: a second call runs nothing), status says done;
- collect analyses them: collected.csv with one row per case and the contour PNG;
- run --slurm / --pbs write array scripts that pass `bash -n`; the Slurm array script, the PBS
  script (as one run and as an array task) and the single-run Slurm script are executed with
  stand-in srun/mpirun that record the command, which must be the segdem run of the right case.

usage: test_sweep.py REPO SEGDEM ANALYZE DECK WORKDIR
"""
import csv
import os
import shutil
import signal
import stat
import subprocess
import sys

repo, segdem, analyze, deck, work = sys.argv[1:6]
sweep = os.path.join(repo, "tools", "sweep")
failures = []
env = dict(os.environ, SEGDEM=segdem, SEGDEM_ANALYZE=analyze, MPLBACKEND="Agg")


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def sh(args, expect=0, **kw):
    p = subprocess.run(args, capture_output=True, text=True, env=kw.pop("env", env), **kw)
    if p.returncode != expect:
        print("command:", " ".join(args), "\nstdout:", p.stdout, "\nstderr:", p.stderr)
        raise SystemExit(f"exit {p.returncode}, expected {expect}")
    return p


shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
root = os.path.join(work, "grid")
# 300 particles packed low in the box come to rest within the 0.15 s of each case.
tiny = ["--set", "pack.count=300", "--set", "pack.hi=[0.02, 0.02, 0.03]",
        "--set", "time.duration=0.15", "--set", "output.snapshot_interval=0.05"]
sh([sweep, "generate", deck, root, "--mu-s", "0.3,0.6", "--mu-r", "0.01,0.1"] + tiny)
with open(os.path.join(root, "manifest.csv")) as f:
    manifest = list(csv.DictReader(f))
check(len(manifest) == 4, f"4 cases, got {len(manifest)}")
for r in manifest:
    d = os.path.join(root, r["deck"])
    sh([segdem, "check", d])
    text = open(d).read()
    check(f"mu_pp = {r['mu_s']}" in text and f"mu_pw = {r['mu_s']}" in text,
          f"{r['case_id']}: mu_s {r['mu_s']} in the deck")
    check(f"coefficient_pp = {r['mu_r']}" in text, f"{r['case_id']}: mu_r {r['mu_r']} in the deck")
    check("count = 300" in text, f"{r['case_id']}: --set applied")

# Never overwrite; nothing written for a bad grid.
before = open(os.path.join(root, "manifest.csv")).read()
p = sh([sweep, "generate", deck, root, "--mu-s", "0.2"], expect=2)
check("never replaced" in p.stderr, f"second generate refused: {p.stderr}")
check(open(os.path.join(root, "manifest.csv")).read() == before, "manifest untouched")
bad = os.path.join(work, "bad")
p = sh([sweep, "generate", deck, bad, "--mu-s", "0.3,-1"], expect=2)
check("mu_pp" in p.stderr and not os.path.exists(bad), f"bad value named, nothing written: {p.stderr}")
p = sh([sweep, "generate", deck, bad, "--chi", "1.5"], expect=2)
check("chi" in p.stderr and not os.path.exists(bad), f"bad chi refused: {p.stderr}")

# Run here, resumably.
sh([sweep, "run", root, "--local", "--ranks", "1"])
p = sh([sweep, "status", root])
check("4 done" in p.stdout, f"status: {p.stdout}")
p = sh([sweep, "run", root, "--local", "--ranks", "1"])
check(p.stdout.count(": done") == 4 and "running:" not in p.stdout, f"second run does nothing: {p.stdout}")

# Collect: tables and the contour map.
sh([sweep, "collect", root, "--reference", "none", "--ranks", "1"])
with open(os.path.join(root, "collected.csv")) as f:
    collected = list(csv.DictReader(f))
check(len(collected) == 4, f"collected.csv has 4 rows, got {len(collected)}")
check(all(r["segregation"] not in ("", "nan") for r in collected), "a segregation number per case")
check(os.path.getsize(os.path.join(root, "figures", "contour_segregation.png")) > 1000,
      "contour PNG written")
for r in manifest:
    check(os.path.exists(os.path.join(root, "analysis", r["case_id"], "summary.json")),
          f"{r['case_id']} analysed")

# Array scripts from the templates: syntax, then a dry run with stand-in launchers.
sh([sweep, "run", root, "--slurm", "--ranks", "4", "--time", "01:00:00"])
sh([sweep, "run", root, "--pbs", "--ranks", "4", "--time", "01:00:00"])
p = sh([sweep, "run", root, "--slurm"], expect=2)
check("not replaced" in p.stderr, "array script never replaced")
fake = os.path.join(work, "fakebin")
os.makedirs(fake)
record = os.path.join(work, "launched.txt")
for name in ("srun", "mpirun", "mpiexec"):
    path = os.path.join(fake, name)
    with open(path, "w") as f:
        f.write(f'#!/bin/bash\necho "{name} $*" >> "{record}"\n')
    os.chmod(path, os.stat(path).st_mode | stat.S_IEXEC)
dry = dict(env, PATH=fake + os.pathsep + env["PATH"], SEGDEM="/opt/segdem")
templates = [os.path.join(repo, "jobs", "slurm", "run.sbatch"),
             os.path.join(repo, "jobs", "slurm", "sweep-array.sbatch"),
             os.path.join(repo, "jobs", "pbs", "run.pbs"),
             os.path.join(root, "sweep-array.sbatch"), os.path.join(root, "sweep-array.pbs")]
for t in templates:
    sh(["bash", "-n", t])
check("#SBATCH --ntasks=4" in open(templates[3]).read(), "rendered Slurm ranks")
check("walltime=01:00:00" in open(templates[4]).read(), "rendered PBS walltime")
case1 = manifest[1]
cwd = os.path.join(work, "submit")
os.makedirs(cwd)
runs = [
    (templates[3], dict(SLURM_ARRAY_TASK_ID="1", SLURM_SUBMIT_DIR=cwd, DECK=f"{root}/base.toml",
                        SWEEP=f"{root}/sweep.csv", OUTDIR=os.path.join(cwd, "out"))),
    (templates[4], dict(PBS_ARRAY_INDEX="1", PBS_O_WORKDIR=cwd, NP="4", DECK=f"{root}/base.toml",
                        SWEEP=f"{root}/sweep.csv", OUTDIR=os.path.join(cwd, "out"), WALLTIME="01:00:00")),
    (templates[2], dict(PBS_O_WORKDIR=cwd, NP="4", DECK="my.toml", OUT=os.path.join(cwd, "one"),
                        WALLTIME="01:00:00")),
    (templates[0], dict(SLURM_SUBMIT_DIR=cwd, DECK="my.toml", OUT=os.path.join(cwd, "one"))),
]
for script, extra in runs:
    if os.path.exists(record):
        os.remove(record)
    # In a process group of its own, removed afterwards: nothing of the dry run may linger.
    proc = subprocess.Popen(["bash", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=dict(dry, **extra), cwd=cwd, start_new_session=True)
    try:
        _, err = proc.communicate(timeout=60)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    launched = open(record).read() if os.path.exists(record) else ""
    check(proc.returncode == 0, f"{os.path.basename(script)} dry run exits 0: {err}")
    check("/opt/segdem run" in launched, f"{os.path.basename(script)} launches segdem run: {launched!r}")
    if "SWEEP" in extra:
        for o in case1["overrides"].split(";"):
            check(f"--set {o}" in launched, f"{os.path.basename(script)}: override {o} of row 1")
        check(os.path.join(cwd, "out", case1["case_id"]) in launched,
              f"{os.path.basename(script)}: output folder of case {case1['case_id']}")

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("tools/sweep and the job templates: all checks passed")
