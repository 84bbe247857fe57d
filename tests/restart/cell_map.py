#!/usr/bin/python3
"""The cell -> rank map a checkpoint stores (/decomposition/owner), for tests/restart/restart_test.sh.

  cell_map.py shift CKPT            every cell to the next rank: owner = (owner + 1) % n_ranks
  cell_map.py drop CKPT             removes /decomposition (a checkpoint of an older segdem)
  cell_map.py damage CKPT           cell 5 names rank 99
  cell_map.py owners SNAP CKPT      exit 0 when at least 90 % of the particles of snapshot SNAP
                                    were written by the rank CKPT's map gives their cell, and every
                                    rank of the map wrote some (prints the fraction either way)
"""
import sys

import h5py
import numpy as np


def shift(path):
    with h5py.File(path, "r+") as f:
        ds = f["decomposition/owner"]
        n = int(ds.attrs["n_ranks"])
        ds[...] = (ds[...] + 1) % n
    return 0


def drop(path):
    with h5py.File(path, "r+") as f:
        del f["decomposition"]
    return 0


def damage(path):
    with h5py.File(path, "r+") as f:
        ds = f["decomposition/owner"]
        ds[5] = 99
    return 0


def owners(snap, ckpt):
    with h5py.File(ckpt, "r") as f:
        ds = f["decomposition/owner"]
        owner = ds[...]
        dims = [int(d) for d in ds.attrs["dims"]]
        n_ranks = int(ds.attrs["n_ranks"])
    with h5py.File(snap, "r") as f:
        g = f["particles/all"]
        x = g["position"][...]
        written_by = g["owner_rank"][...]
        lo = g["box"].attrs["lo"]
        hi = g["box"].attrs["hi"]
    edge = (hi - lo) / np.array(dims)
    c = np.clip(np.floor((x - lo) / edge).astype(np.int64), 0, np.array(dims) - 1)
    cell = (c[:, 2] * dims[1] + c[:, 1]) * dims[0] + c[:, 0]
    match = float(np.mean(owner[cell] == written_by)) if len(x) else 0.0
    ranks = sorted(set(int(r) for r in written_by))
    print(f"{len(x)} particles, {100 * match:.1f} % written by the rank the map names; ranks {ranks}")
    if match < 0.9:
        print("FAIL: the run did not continue on this map")
        return 1
    if ranks != list(range(n_ranks)):
        print(f"FAIL: not every one of the {n_ranks} ranks wrote particles")
        return 1
    return 0


def main():
    cmd, args = sys.argv[1], sys.argv[2:]
    table = {"shift": shift, "drop": drop, "damage": damage, "owners": owners}
    return table[cmd](*args)


if __name__ == "__main__":
    sys.exit(main())
