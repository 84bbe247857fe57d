#!/usr/bin/env python3
"""Markdown tables for docs/scaling.md from segdem-partition --json files.

Usage: scaling_table.py [--best] LABEL=FILE.json [LABEL=FILE.json ...]   (split at the last "=")

One table per file: a row per rank count, and per method the work imbalance (max/mean), the
ghosts per owned particle, the neighbour ranks (mean) and the predicted parallel efficiency.
--best: one table, a row per file, the best balancing map's (sfc or metis-halo) efficiency at
each rank count with the particles per rank.
"""
import json
import sys

METHODS = ["static", "sfc", "metis", "metis-halo"]


def cell(row):
    if row is None:
        return "-"
    if not row["ok"]:
        return "failed"
    return (f"{row['imbalance']:.2f} / {row['ghost_ratio']:.2f} / {row['neighbours_mean']:.1f} / "
            f"**{row['efficiency']:.2f}**")


def table(label, path):
    d = json.load(open(path))
    rows = {(r["ranks"], r["method"]): r for r in d["rows"]}
    ranks = sorted({r["ranks"] for r in d["rows"]})
    m = d["model"]
    print(f"**{label}**: `{d['state']}`, step {d['step']}, {d['particles']} particles, "
          f"{d['contacts']} touching pairs, grid {' x '.join(map(str, d['grid']['dims']))} cells. "
          f"Model: {m['particle_ns']:g} ns/particle, {m['contact_ns']:g} ns/contact, "
          f"{m['ghost_ns']:g} ns/ghost, {m['message_ns']:g} ns/neighbour, {m['cell_ns']:g} ns/cell."
          "\n")
    print("| ranks | particles/rank | " + " | ".join(METHODS) + " |")
    print("|---:|---:|" + "---|" * len(METHODS))
    for n in ranks:
        cells = [cell(rows.get((n, meth))) for meth in METHODS]
        print(f"| {n} | {d['particles'] / n:.0f} | " + " | ".join(cells) + " |")
    notes = [f"{r['method']} at {r['ranks']}: {r['note']}" for r in d["rows"] if r["note"]]
    if notes:
        print("\nNotes: " + "; ".join(notes) + ".")
    print()


def best_table(args):
    files = []
    for arg in args:
        label, _, path = arg.rpartition("=")
        files.append((label, json.load(open(path))))
    ranks = sorted({r["ranks"] for _, d in files for r in d["rows"]})
    print("| state (particles) | " + " | ".join(str(n) for n in ranks) + " |")
    print("|---|" + "---:|" * len(ranks))
    for label, d in files:
        cells = []
        for n in ranks:
            ok = [r["efficiency"] for r in d["rows"]
                  if r["ranks"] == n and r["method"] in ("sfc", "metis-halo") and r["ok"]]
            cells.append(f"{max(ok):.2f} ({d['particles'] / n:,.0f})" if ok else "-")
        print(f"| {label} ({d['particles']:,}) | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    if sys.argv[1] == "--best":
        best_table(sys.argv[2:])
        sys.exit(0)
    print("Each cell: work imbalance / ghosts per owned particle / neighbour ranks (mean) / "
          "**predicted efficiency**.\n")
    for arg in sys.argv[1:]:
        label, _, path = arg.rpartition("=")
        table(label, path)
