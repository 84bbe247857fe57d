#!/usr/bin/python3
"""The tables of the paper-size section of docs/paper-study.md, from a `tools/paper_study
--paper-size` folder: per base case (reading, seed) the segregation number, c/chi at the axis and
the wall, and the final frame's psmi_poole per annulus of r/R(h) and per height layer; then the
mean +- sd per reading.

  tools/paper_size_tables.py STUDY_DIR      (markdown on standard output)

Exit 2 when STUDY_DIR holds no analysed base case.
"""
import csv
import glob
import json
import os
import statistics
import sys


def final_rows(path, key):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    last = rows[-1]["frame"]
    return [float(r["psmi_poole"]) for r in sorted((r for r in rows if r["frame"] == last),
                                                   key=lambda r: int(r[key]))]


def fmt(values):
    if len(values) == 1:
        return f"{values[0]:.3f}"
    return f"{statistics.mean(values):.3f} ± {statistics.stdev(values):.3f}"


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    study = sys.argv[1]
    cases = []
    for summary in sorted(glob.glob(os.path.join(study, "base-*", "analysis", "*", "summary.json"))):
        folder = os.path.dirname(summary)
        reading = os.path.basename(os.path.dirname(os.path.dirname(folder)))[len("base-"):]
        fin = json.load(open(summary))["final"]
        cases.append({"reading": reading, "seed": os.path.basename(folder), "n": fin["n"],
                      "seg": fin["segregation"], "axis": fin["c_centre_over_chi"],
                      "wall": fin["c_wall_over_chi"],
                      "radial": final_rows(os.path.join(folder, "mixing_radial.csv"), "annulus"),
                      "height": final_rows(os.path.join(folder, "mixing_height.csv"), "layer")})
    if not cases:
        print(f"paper_size_tables: no analysed base case under '{study}'", file=sys.stderr)
        return 2
    n_a = max(len(c["radial"]) for c in cases)
    n_h = max(len(c["height"]) for c in cases)
    print("| reading | seed | particles | segregation | c/χ axis | c/χ wall | psmi_poole per "
          "annulus r/R (axis → wall) | psmi_poole per layer (bottom → top) |")
    print("|---|---|---|---|---|---|---|---|")
    for c in cases:
        print(f"| {c['reading']} | {c['seed']} | {c['n']} | {c['seg']:.3f} | {c['axis']:.2f} | "
              f"{c['wall']:.2f} | {' / '.join(f'{v:.2f}' for v in c['radial'])} | "
              f"{' / '.join(f'{v:.2f}' for v in c['height'])} |")
    for reading in sorted({c["reading"] for c in cases}):
        group = [c for c in cases if c["reading"] == reading]
        radial = [fmt([c["radial"][k] for c in group if k < len(c["radial"])]) for k in range(n_a)]
        height = [fmt([c["height"][k] for c in group if k < len(c["height"])]) for k in range(n_h)]
        print(f"| **{reading}, mean** | {len(group)} seeds | | {fmt([c['seg'] for c in group])} | "
              f"{fmt([c['axis'] for c in group])} | {fmt([c['wall'] for c in group])} | "
              f"{' / '.join(radial)} | {' / '.join(height)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
