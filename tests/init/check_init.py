#!/usr/bin/python3
"""Checks for tests/init/init_test.sh.

  check_init.py same-state FILE_A FILE_B      ids, species, position, velocity, omega identical to
                                              the bit (sorted by id; steps may differ; either file
                                              may be a snapshot or a checkpoint)
  check_init.py ids-kept INIT_FILE RUN_FILE   every id of INIT_FILE is in RUN_FILE with its species;
                                              every other id of RUN_FILE is above INIT_FILE's largest
  check_init.py at-rest FILE MAX_SPEED        every particle slower than MAX_SPEED
  check_init.py nofeed DECK OUT               writes DECK without its [feed] section to OUT
  check_init.py position FILE ROW             prints 'x, y, z' of row ROW
  check_init.py corrupt FILE KIND             damages a checkpoint: species | duplicate | nan |
                                              duplicate_far | species_last | next_id (the last
                                              three in the last row); prints last_row=R next_id=N
"""
import sys

import h5py
import numpy as np


def load(path):
    with h5py.File(path, "r") as f:
        g = f["particles/all"] if "particles/all" in f else f["particles"]
        ids = g["id"][...]
        order = np.argsort(ids, kind="stable")
        d = {"id": ids[order]}
        for name in ["species", "position", "velocity", "omega"]:
            d[name] = g[name][...][order]
        return d


def fail(msg):
    print("FAIL: " + msg)
    return 1


def same_state(a_path, b_path):
    a, b = load(a_path), load(b_path)
    if not np.array_equal(a["id"], b["id"]):
        return fail(f"ids differ: {a['id'].size} vs {b['id'].size} particles")
    for name in ["species", "position", "velocity", "omega"]:
        x, y = np.ascontiguousarray(a[name]), np.ascontiguousarray(b[name])
        same = x.view(np.uint8).reshape(x.shape[0], -1) == y.view(np.uint8).reshape(y.shape[0], -1)
        bad = np.where(~same.all(axis=1))[0]
        if bad.size:
            k = bad[0]
            return fail(f"{name} differs for {bad.size} particles; first id {a['id'][k]}: "
                        f"{x[k]!r} vs {y[k]!r}")
    print(f"identical: {a['id'].size} particles")
    return 0


def ids_kept(init_path, run_path):
    a, b = load(init_path), load(run_path)
    pos = np.searchsorted(b["id"], a["id"])
    if np.any(pos >= b["id"].size) or not np.array_equal(b["id"][np.minimum(pos, b["id"].size - 1)], a["id"]):
        return fail("an id of the init file is missing from the run")
    if not np.array_equal(b["species"][pos], a["species"]):
        return fail("an init particle changed species")
    new = np.setdiff1d(b["id"], a["id"])
    if new.size == 0:
        return fail("no new particles were fed")
    if new.min() <= a["id"].max():
        return fail(f"new id {new.min()} not above the init file's largest {a['id'].max()}")
    if np.unique(b["id"]).size != b["id"].size:
        return fail("duplicate ids in the run")
    print(f"ids kept: {a['id'].size} init particles, {new.size} new from id {new.min()}")
    return 0


def at_rest(path, vmax):
    d = load(path)
    v = np.linalg.norm(d["velocity"], axis=1).max()
    if not v < float(vmax):
        return fail(f"max speed {v} >= {vmax}")
    print(f"max speed {v}")
    return 0


def nofeed(deck, out):
    lines, skip = [], False
    for line in open(deck):
        s = line.strip()
        if s.startswith("["):
            skip = s == "[feed]"
        if not skip:
            lines.append(line)
    open(out, "w").write("".join(lines))
    return 0


def position(path, row):
    with h5py.File(path, "r") as f:
        g = f["particles/all"] if "particles/all" in f else f["particles"]
        x = g["position"][int(row)]
    print(", ".join(repr(float(c)) for c in x))
    return 0


def corrupt(path, kind):
    with h5py.File(path, "r+") as f:
        g = f["particles"]
        if kind == "species":
            g["species"][3] = 7
        elif kind == "duplicate":
            g["id"][5] = g["id"][4]
        elif kind == "nan":
            p = g["position"][2]
            p[0] = np.nan
            g["position"][2] = p
        # The last row: read by the last rank of a parallel resume, far from row 0.
        elif kind == "duplicate_far":
            g["id"][-1] = g["id"][0]
        elif kind == "species_last":
            g["species"][-1] = 7
        elif kind == "next_id":
            g["id"][-1] = f.attrs["next_id"]
        else:
            return fail("unknown kind " + kind)
        # What the refusal must name: the last row and the header's next_id.
        print(f"last_row={g['id'].shape[0] - 1} next_id={int(f.attrs['next_id'])}")
    return 0


def main():
    cmd, args = sys.argv[1], sys.argv[2:]
    table = {"same-state": same_state, "ids-kept": ids_kept, "at-rest": at_rest,
             "nofeed": nofeed, "position": position, "corrupt": corrupt}
    return table[cmd](*args)


if __name__ == "__main__":
    sys.exit(main())
