#!/usr/bin/python3
"""Checks a segdem-bench --json file: check_bench_json.py FILE RANKS STEPS SETTLE_STEPS"""
import json
import math
import sys

PHASES = ["feed", "integrate", "rebuild?", "migrate", "ghost build", "lists", "halo refresh",
          "pair forces", "wall forces", "gather", "output", "balance"]


def main():
    path, ranks, steps, settle = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
    d = json.load(open(path))
    problems = []

    def need(cond, what):
        if not cond:
            problems.append(what)

    need(d["ranks"] == ranks and d["settle_steps"] == settle, "ranks / settle_steps")
    for window, n_steps in (("timed", steps), ("settle", settle)):
        t = d[window]
        need(t["ranks"] == ranks, f"{window}.ranks")
        need(t["steps"] == n_steps, f"{window}.steps = {t['steps']}")
        need(t["particles"] > 0, f"{window}.particles")
        for k in ("ns_per_particle_step_wall", "ns_per_particle_step_core", "bytes_per_particle",
                  "wall_seconds"):
            need(isinstance(t[k], (int, float)) and math.isfinite(t[k]) and t[k] > 0,
                 f"{window}.{k} = {t[k]}")
        need(abs(t["ns_per_particle_step_core"] - ranks * t["ns_per_particle_step_wall"]) <=
             1e-6 * t["ns_per_particle_step_core"], f"{window}: core = ranks x wall")
        need(t["rebuilds"] >= 0 and abs(t["rebuilds_per_1000_steps"] - 1000 * t["rebuilds"] /
                                        n_steps) < 1e-6, f"{window}.rebuilds_per_1000_steps")
        need(t["full_rebuilds"] >= 0 and t["relists"] >= 0 and
             t["rebuilds"] == t["full_rebuilds"] + t["relists"],
             f"{window}: rebuilds = full_rebuilds + relists")
        cost = t["rebuild_cost_force_passes"]
        need(cost is not None and cost >= 0 and (t["rebuilds"] == 0 or cost > 0),
             f"{window}.rebuild_cost_force_passes = {cost}")
        need(t["pair_contacts"] >= 0 and t["wall_contacts"] >= 0, f"{window}.contacts")
        need(sorted(t["phase_ns_per_particle_step"]) == sorted(PHASES),
             f"{window} phases: {sorted(t['phase_ns_per_particle_step'])}")
        need(all(v >= 0 for v in t["phase_ns_per_particle_step"].values()), f"{window} phase >= 0")
    # The settle window of this deck fills from empty: rebuilds happen.
    need(d["settle"]["rebuilds"] > 0, "no rebuild while filling")
    if problems:
        print("FAIL: " + "; ".join(problems))
        return 1
    print("bench JSON ok:", json.dumps(d["timed"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
