"""Every sweep row documented in jobs/ (README.md, the Slurm array's and the PBS script's
headers) must be a case that runs: `segdem check DECK --set key=value ...` with its overrides
accepts the deck. A documented sweep whose every case exits 2 is a broken door.

usage: test_sweep_examples.py SEGDEM REPO
"""
import pathlib
import re
import subprocess
import sys

segdem, repo = sys.argv[1], pathlib.Path(sys.argv[2])
deck = repo / "decks" / "hopper-paper-cone.toml"
# A sweep row: case_id,key=value;key=value (in a csv block or a '#' comment line).
row = re.compile(r"^\s*#?\s*([A-Za-z0-9._-]+),((?:[a-z_\[\]0-9.]+=[^;,\s]+;?)+)\s*$")
sources = [repo / "jobs" / "README.md", repo / "jobs" / "slurm" / "sweep-array.sbatch",
           repo / "jobs" / "pbs" / "run.pbs"]
cases = []
for src in sources:
    for n, line in enumerate(src.read_text().splitlines(), 1):
        m = row.match(line)
        if m:
            cases.append((src.relative_to(repo), n, m.group(1), m.group(2).rstrip(";").split(";")))
failed = 0
for src, n, case, overrides in cases:
    args = [segdem, "check", str(deck)]
    for o in overrides:
        args += ["--set", o]
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        failed += 1
        print(f"FAIL: {src}:{n}: case {case} ({';'.join(overrides)}) exits {r.returncode}:\n"
              f"{(r.stderr or r.stdout).strip()}")
    else:
        print(f"ok: {src}:{n}: case {case}")
if len(cases) < 5:
    print(f"FAIL: found only {len(cases)} documented sweep rows; the pattern no longer matches the docs")
    sys.exit(1)
sys.exit(1 if failed else 0)
