#!/usr/bin/python3
"""Draw the per-rank work imbalance over a fill, one curve per run, as a PNG.

    tools/plot_balance.py -o imbalance.png static=RUN_A sfc=RUN_B metis=RUN_C

Each RUN is a segdem output directory; its balance.csv (written by every run on more than
one rank: step,imbalance,rank,work_ns, one row per rank and measurement) gives the curve and
its rebalance.csv (one row per repartition) the markers. A step measured twice (a resumed run
redoing steps after its checkpoint) counts once, with its later row. The legend gives each
run's time-averaged imbalance and the number of repartitions. --summary prints the same
figures as a table (one line per run), e.g. for a closing note.

Needs numpy and matplotlib: run it with Debian's /usr/bin/python3.
"""

import argparse
import csv
import os
import sys


def fail(msg):
    print(f"plot_balance.py: error: {msg}", file=sys.stderr)
    sys.exit(2)


def read_imbalance(run):
    path = os.path.join(run, "balance.csv")
    if not os.path.isfile(path):
        fail(f"{path}: no such file (was the run made on more than one rank by a segdem that "
             "writes balance.csv?)")
    by_step = {}
    with open(path, newline="") as f:
        rows = (line for line in f if not line.startswith("#"))
        reader = csv.DictReader(rows)
        for need in ("step", "imbalance", "rank", "work_ns"):
            if need not in (reader.fieldnames or []):
                fail(f"{path}: missing column '{need}' (have {reader.fieldnames})")
        for k, row in enumerate(reader, start=2):
            try:
                by_step[int(row["step"])] = float(row["imbalance"])
            except (TypeError, ValueError):
                fail(f"{path}: line {k}: expected an integer step and a number, got {row}")
    if not by_step:
        fail(f"{path}: no measurements (the run was shorter than balance.check_every?)")
    steps = sorted(by_step)
    return steps, [by_step[s] for s in steps]


def read_rebalances(run):
    path = os.path.join(run, "rebalance.csv")
    if not os.path.isfile(path):
        return []
    with open(path, newline="") as f:
        return [row for row in csv.DictReader(f)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", metavar="LABEL=RUN_DIR")
    ap.add_argument("-o", "--out", required=True, help="PNG to write")
    ap.add_argument("--title", default="per-rank work imbalance during the fill")
    ap.add_argument("--summary", action="store_true", help="also print a table of the runs")
    args = ap.parse_args()

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    table = []
    for spec in args.runs:
        label, sep, run = spec.partition("=")
        if not sep or not label or not run:
            fail(f"'{spec}': expected LABEL=RUN_DIR, e.g. metis=out/fill-metis")
        steps, imb = read_imbalance(run)
        events = read_rebalances(run)
        mean = sum(imb) / len(imb)
        after = [v for s, v in zip(steps, imb) if events and s > int(events[0]["step"])]
        line, = ax.plot(steps, imb, label=f"{label}: mean {mean:.2f}, {len(events)} rebalance(s)")
        for e in events:
            ax.axvline(int(e["step"]), color=line.get_color(), lw=0.6, ls=":")
        migrated = [int(e["particles_migrated"]) for e in events]
        cost = sum(float(e["seconds_graph"]) + float(e["seconds_partition"]) +
                   float(e["seconds_migrate"]) for e in events)
        table.append((label, run, mean, sum(after) / len(after) if after else float("nan"),
                      len(events), sum(migrated) / len(migrated) if migrated else 0.0, cost))
    ax.axhline(1.0, color="grey", lw=0.8)
    ax.set_xlabel("step")
    ax.set_ylabel("imbalance (max / mean work)")
    ax.set_title(args.title)
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    if args.summary:
        print(f"{'run':10} {'mean imb':>9} {'after 1st':>9} {'rebal':>5} {'migr/rebal':>10} "
              f"{'cost s':>8}  dir")
        for label, run, mean, after, n, mig, cost in table:
            print(f"{label:10} {mean:9.3f} {after:9.3f} {n:5d} {mig:10.0f} {cost:8.3f}  {run}")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
