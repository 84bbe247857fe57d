#!/usr/bin/env python3
"""segdem-partition on a small real state, checked against an independent recount.

Usage: test_partition_tool.py SEGDEM SEGDEM_PARTITION DECK WORKDIR

1. `segdem run DECK` makes the state: a loose heap in one end of a flat box (few seconds).
2. segdem-partition --json on it, with an explicit cost model.
3. From the state file alone (h5py + numpy), this script recounts the touching pairs and, for
   the static slabs, every figure of the table: work imbalance, ghosts, neighbour ranks, edge
   cut, split contacts, predicted efficiency. Every rank count must list all three methods with
   sane values, and METIS must balance at least as well as the static slabs.
4. The same figures with --deck, and from a deck whose [init] from names the state.
5. Bad input: a missing file, a file that is not a state, a deck without [init], --ranks 0:
   exit status 2 and a message naming the culprit.
"""
import itertools
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

segdem, tool, deck, work = sys.argv[1:5]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           HDF5_USE_FILE_LOCKING="FALSE")
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def run(args, expect_rc=0):
    p = subprocess.run(args, capture_output=True, text=True, env=env)
    if p.returncode != expect_rc:
        print(p.stdout, p.stderr, sep="\n")
        sys.exit(f"{' '.join(args)}: exit status {p.returncode}, expected {expect_rc}")
    return p


run_dir = os.path.join(work, "run")
run([segdem, "run", deck, "--out", run_dir, "--overwrite"])
state = os.path.join(run_dir, "final.h5")

MODEL = dict(cell_ns=2.0, particle_ns=100.0, contact_ns=50.0, ghost_ns=20.0, message_ns=1000.0)
RANKS = [2, 3, 4, 8]
model_args = [f"--{k.replace('_', '-')}={v}" for k, v in MODEL.items()]
out_json = os.path.join(work, "p.json")
table = run([tool, state, "--ranks", ",".join(map(str, RANKS)), "--json", out_json] + model_args)
print(table.stdout)
d = json.load(open(out_json))

# --- the state, recounted -------------------------------------------------------------------
with h5py.File(state, "r") as f:
    x = f["particles/all/position"][...]
    r = f["particles/all/radius"][...]
n = len(r)
check(d["particles"] == n, f"particles {d['particles']} != {n} in the file")
for k, v in MODEL.items():
    check(abs(d["model"][k] - v) < 1e-12, f"model {k} = {d['model'][k]}, asked for {v}")

dims = np.array(d["grid"]["dims"])
lo = np.array(d["grid"]["lo_m"])
edge = np.array(d["grid"]["cell_edge_m"])
coords = np.clip(np.floor((x - lo) / edge).astype(int), 0, dims - 1)
cell = (coords[:, 2] * dims[1] + coords[:, 1]) * dims[0] + coords[:, 0]
n_cells = int(dims.prod())
per_cell = np.bincount(cell, minlength=n_cells).astype(float)

# Touching pairs by brute force over all pairs.
pairs = []
for i in range(n):
    dist = np.linalg.norm(x[i + 1:] - x[i], axis=1)
    for j in np.nonzero(dist < r[i + 1:] + r[i])[0]:
        pairs.append((i, i + 1 + j))
check(d["contacts"] == len(pairs), f"contacts {d['contacts']} != {len(pairs)} by brute force")
check(len(pairs) > 10, f"the test state should have contacts, has {len(pairs)}")
contacts_cell = np.zeros(n_cells)
for i, j in pairs:
    contacts_cell[cell[i]] += 0.5
    contacts_cell[cell[j]] += 0.5
work_cell = MODEL["cell_ns"] + MODEL["particle_ns"] * per_cell + MODEL["contact_ns"] * contacts_cell

offsets = [o for o in itertools.product((-1, 0, 1), repeat=3) if o != (0, 0, 0)]


def cell_coords(c):
    return c % dims[0], (c // dims[0]) % dims[1], c // (dims[0] * dims[1])


def neighbours(c):
    cx, cy, cz = cell_coords(c)
    for dx, dy, dz in offsets:
        nx, ny, nz = cx + dx, cy + dy, cz + dz
        if 0 <= nx < dims[0] and 0 <= ny < dims[1] and 0 <= nz < dims[2]:
            yield (nz * dims[1] + ny) * dims[0] + nx


nbr = [list(neighbours(c)) for c in range(n_cells)]


def static_owner(P):
    axis = 1 if dims[1] > dims[0] else 0
    return np.array([min(P - 1, cell_coords(c)[axis] * P // dims[axis]) for c in range(n_cells)])


def figures(owner, P):
    load = np.bincount(owner, weights=work_cell, minlength=P)
    owned = np.bincount(owner, weights=per_cell, minlength=P)
    ghosts = np.zeros(P)
    adj = np.zeros((P, P), bool)
    cut = 0
    for c in range(n_cells):
        others = {owner[m] for m in nbr[c]} - {owner[c]}
        for q in others:
            ghosts[q] += per_cell[c]
            adj[owner[c], q] = True
        cut += sum(1 for m in nbr[c] if m > c and owner[m] != owner[c])
    split = np.zeros(P)
    for i, j in pairs:
        a, b = owner[cell[i]], owner[cell[j]]
        if a != b:
            split[a] += 1
            split[b] += 1
    nbrs = adj.sum(1)
    step = load + MODEL["ghost_ns"] * ghosts + 0.5 * MODEL["contact_ns"] * split + \
        MODEL["message_ns"] * nbrs
    has = owned > 0
    per_rank = dict(work_ns=load, owned=owned, ghosts=ghosts, neighbours=nbrs, split=split,
                    step_ns=step)
    return per_rank, dict(imbalance=load.max() / load.mean(), empty_ranks=int((~has).sum()),
                ghost_ratio=ghosts.sum() / n, ghost_ratio_max=(ghosts[has] / owned[has]).max(),
                ghosts_max=int(ghosts.max()), neighbours_mean=nbrs.mean(),
                neighbours_max=int(nbrs.max()), edge_cut=cut, split_contacts=int(split.sum() // 2),
                efficiency=load.sum() / P / step.max())


rows = {(row["ranks"], row["method"]): row for row in d["rows"]}
FIELDS = ["imbalance", "particle_imbalance", "empty_ranks", "ghost_ratio", "ghost_ratio_max",
          "ghosts_max", "neighbours_mean", "neighbours_max", "edge_cut", "split_contacts",
          "efficiency", "seconds"]
for P in RANKS:
    for method in ("static", "sfc", "metis", "metis-halo"):
        row = rows.get((P, method))
        check(row is not None, f"no row for {method} at {P} ranks")
        if row is None:
            continue
        check(row["ok"], f"{method} at {P} ranks failed: {row['note']}")
        missing = [k for k in FIELDS if k not in row]
        check(not missing, f"{method} at {P} ranks lacks {missing}")
        if missing:
            continue
        check(row["imbalance"] >= 1 - 1e-12, f"{method} {P}: imbalance {row['imbalance']} < 1")
        check(0 < row["efficiency"] <= 1 + 1e-12, f"{method} {P}: efficiency {row['efficiency']}")
        check(row["ghost_ratio"] >= 0 and row["neighbours_max"] <= P - 1,
              f"{method} {P}: ghost ratio / neighbours out of range")
    per_rank, expected = figures(static_owner(P), P)
    for k, v in expected.items():
        got = rows[(P, "static")][k]
        check(abs(got - v) <= 1e-9 * max(1.0, abs(v)), f"static {P} ranks: {k} = {got}, recount {v}")
    for k, v in per_rank.items():
        got = np.array(rows[(P, "static")]["per_rank"][k], dtype=float)
        check(got.shape == v.shape and np.allclose(got, v, rtol=1e-9, atol=1e-9),
              f"static {P} ranks: per-rank {k} = {got}, recount {v}")
    check(rows[(P, "metis")]["imbalance"] <= rows[(P, "static")]["imbalance"] + 1e-9,
          f"{P} ranks: METIS imbalance {rows[(P, 'metis')]['imbalance']} above static "
          f"{rows[(P, 'static')]['imbalance']}")
check(rows[(4, "static")]["imbalance"] > 1.3,
      "the heap in one end should unbalance the static slabs (is the test state right?)")
for col in ("imbalance", "ghost/own", "nbrs", "edge cut", "eff."):
    check(col in table.stdout, f"table lacks the column '{col}'")


def same_rows(other_json, what):
    o = json.load(open(other_json))
    strip = [{k: v for k, v in row.items() if k != "seconds"} for row in o["rows"]]
    base = [{k: v for k, v in row.items() if k != "seconds"} for row in d["rows"]]
    check(strip == base, f"{what}: figures differ from the stored-deck run")


# --- the same state through --deck and through a deck's [init] from ----------------------------
j2 = os.path.join(work, "p_deck.json")
run([tool, state, "--deck", deck, "--ranks", ",".join(map(str, RANKS)), "--json", j2] + model_args)
same_rows(j2, "--deck")
init_deck = os.path.join(work, "from_state.toml")
with open(init_deck, "w") as f:
    f.write(open(deck).read() + f'\n[init]\nfrom = "{state}"\n')
j3 = os.path.join(work, "p_init.json")
run([tool, init_deck, "--ranks", ",".join(map(str, RANKS)), "--json", j3] + model_args)
same_rows(j3, "deck with [init] from")

# --- scaling_table.py --best: the best balancing map per rank count --------------------------
table_py = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools",
                        "partition", "scaling_table.py")
best = subprocess.run([sys.executable, table_py, "--best", f"tiny bed={out_json}"],
                      capture_output=True, text=True)
check(best.returncode == 0, f"scaling_table.py --best: rc {best.returncode}, {best.stderr!r}")
row = [l for l in best.stdout.splitlines() if l.startswith("| tiny bed (")]
check(len(row) == 1, f"scaling_table.py --best: one row expected, got {best.stdout!r}")
if row:
    got = [c.strip().split(" ")[0] for c in row[0].strip("|").split("|")[1:]]
    for n, text in zip(sorted({r["ranks"] for r in d["rows"]}), got):
        want = max(r["efficiency"] for r in d["rows"]
                   if r["ranks"] == n and r["method"] in ("sfc", "metis-halo") and r["ok"])
        check(text == f"{want:.2f}", f"--best at {n} ranks: {text}, expected {want:.2f}")

# --- bad input ---------------------------------------------------------------------------------
missing = os.path.join(work, "no_such_state.h5")
p = run([tool, missing], expect_rc=2)
check(missing in p.stderr and "no such file" in p.stderr, f"missing file: stderr {p.stderr!r}")
p = run([tool, state, "--deck", missing], expect_rc=2)
check(missing in p.stderr, f"missing --deck: stderr {p.stderr!r}")
not_state = os.path.join(work, "not_a_state.h5")
with open(not_state, "w") as f:
    f.write("plain text\n")
p = run([tool, not_state], expect_rc=2)
check(not_state in p.stderr, f"not a state: stderr {p.stderr!r}")
p = run([tool, deck], expect_rc=2)
check("[init]" in p.stderr and deck in p.stderr, f"deck without [init]: stderr {p.stderr!r}")
p = run([tool, state, "--ranks", "4,0"], expect_rc=2)
check("--ranks" in p.stderr, f"--ranks 0: stderr {p.stderr!r}")

if failures:
    sys.exit(f"{len(failures)} check(s) failed")
print("segdem-partition: all checks passed")
