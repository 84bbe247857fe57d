#!/usr/bin/python3
"""Checks tools/plot_final_state.py on tiny synthetic snapshots made here with h5py.

usage: test_plot_final_state.py PLOT_SCRIPT WORK_DIR
"""

import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

FIGURES = ("side_view.png", "concentration_vs_radius.png", "coordination_histogram.png")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


DECK = """
[[species]]
name = "large"
diameter = 0.005
feed_fraction = 0.25

[[species]]
name = "small"
diameter = 0.002
feed_fraction = 0.75
"""


def write_snapshot(path, n_bed=120, n_stream=8, names=("large", "small"), vlen_names=True,
                   fmt=None, deck=None):
    """A small conical heap of two species plus a few falling stream particles above it."""
    rng = np.random.default_rng(7)
    n = n_bed + n_stream
    species = (rng.random(n) < 0.5).astype(np.int32)  # 0 large, 1 small
    radius = np.where(species == 0, 2.5e-3, 1.0e-3)
    r = 0.03 * np.sqrt(rng.random(n))
    phi = 2 * np.pi * rng.random(n)
    z = 0.02 * (1 - r / 0.03) * rng.random(n)
    z[n_bed:] = 0.05 + 0.01 * rng.random(n_stream)  # stream well above the heap
    r[n_bed:] = 0.002 * rng.random(n_stream)
    position = np.column_stack([r * np.cos(phi), r * np.sin(phi), z])
    position[:4, 1] = 0.0  # make sure the side-view slice is not empty
    coordination = rng.integers(2, 8, n).astype(np.int32)
    coordination[n_bed:] = 0
    with h5py.File(path, "w") as f:
        f.attrs["step"] = np.int64(4200)
        f.attrs["time"] = 0.0945
        if fmt is not None:
            f.attrs["format"] = fmt
        if deck is not None:
            f["parameters/deck"] = deck
        g = f.create_group("particles/all")
        g["id"] = np.arange(n, dtype=np.int64)
        ds = g.create_dataset("species", data=species)
        if vlen_names:
            ds.attrs["names"] = np.array(names, dtype=h5py.string_dtype())
        else:
            ds.attrs["names"] = np.array([s.encode() for s in names], dtype="S16")
        g["radius"] = radius
        g["position"] = position
        g["velocity"] = np.zeros((n, 3))
        g["omega"] = np.zeros((n, 3))
        g["coordination"] = coordination
        g["position"].attrs["unit"] = "m"


def run(script, *args):
    return subprocess.run([sys.executable, script, *args], capture_output=True, text=True,
                          stdin=subprocess.DEVNULL)


def check_figures(outdir):
    for name in FIGURES:
        p = os.path.join(outdir, name)
        assert os.path.isfile(p), f"missing {p}"
        assert os.path.getsize(p) > 0, f"empty {p}"
        with open(p, "rb") as fh:
            assert fh.read(8) == PNG_MAGIC, f"{p} is not a PNG"


def expect_failure(result, text, what):
    assert result.returncode != 0, f"{what}: expected failure, got 0\n{result.stdout}"
    assert text in result.stderr, f"{what}: expected {text!r} in stderr, got:\n{result.stderr}"
    assert "Traceback" not in result.stderr, f"{what}: traceback instead of a message:\n" \
        + result.stderr


def main():
    script, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    os.environ["MPLCONFIGDIR"] = os.path.join(work, "mplconfig")

    # 1. A normal snapshot: three non-empty PNGs in --out.
    snap = os.path.join(work, "final.h5")
    write_snapshot(snap)
    out = os.path.join(work, "figures")
    res = run(script, snap, "--out", out)
    assert res.returncode == 0, f"plot failed:\n{res.stdout}\n{res.stderr}"
    check_figures(out)

    # 2. Fixed-length names, default output directory (figures/ beside the file), options.
    sub = os.path.join(work, "fixed")
    os.makedirs(sub)
    snap2 = os.path.join(sub, "snap_000010.h5")
    write_snapshot(snap2, vlen_names=False)
    res = run(script, snap2, "--bins", "4", "--bed-top", "0.03", "--feed-fraction", "0.5")
    assert res.returncode == 0, f"plot failed:\n{res.stdout}\n{res.stderr}"
    check_figures(os.path.join(sub, "figures"))

    # 3. The feed fraction comes from the deck stored in the snapshot when there is one.
    snap4 = os.path.join(work, "with_deck.h5")
    write_snapshot(snap4, fmt="segdem-snapshot", deck=DECK)
    res = run(script, snap4, "--out", os.path.join(work, "deck-figures"))
    assert res.returncode == 0, f"plot failed:\n{res.stdout}\n{res.stderr}"
    assert "small species: small" in res.stdout, res.stdout
    assert "overall fraction 0.7500 (feed, deck)" in res.stdout, res.stdout
    check_figures(os.path.join(work, "deck-figures"))
    assert "(all particles)" in run(script, snap, "--out", out).stdout

    # 4. An empty snapshot (no particles inserted yet) still gives the three figures.
    snap3 = os.path.join(work, "empty.h5")
    write_snapshot(snap3, n_bed=0, n_stream=0)
    res = run(script, snap3, "--out", os.path.join(work, "empty-figures"))
    assert res.returncode == 0, f"plot of empty snapshot failed:\n{res.stdout}\n{res.stderr}"
    check_figures(os.path.join(work, "empty-figures"))

    # 5. Clear errors for a missing file, a non-HDF5 file and an HDF5 file that is no snapshot.
    expect_failure(run(script, os.path.join(work, "nope.h5")), "no such file", "missing file")
    text = os.path.join(work, "deck.toml")
    with open(text, "w") as fh:
        fh.write("[scene]\n")
    expect_failure(run(script, text), "not an HDF5 file", "text file")
    other = os.path.join(work, "other.h5")
    with h5py.File(other, "w") as f:
        f["data"] = np.arange(3)
    expect_failure(run(script, other), "not a segdem snapshot", "foreign HDF5")
    partial = os.path.join(work, "partial.h5")
    with h5py.File(partial, "w") as f:
        f["particles/all/id"] = np.arange(3)
    expect_failure(run(script, partial), "lacks", "incomplete snapshot")
    expect_failure(run(script, snap, "--small-species", "medium"), "is not one of",
                   "unknown species")
    foreign = os.path.join(work, "foreign.h5")
    write_snapshot(foreign, fmt="other-code-dump")
    expect_failure(run(script, foreign), "format attribute", "foreign format")

    print("plot_final_state: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
