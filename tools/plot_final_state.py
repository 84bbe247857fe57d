#!/usr/bin/python3
"""Plot the state held in one segdem snapshot file (e.g. a run's final.h5).

Writes three PNG figures:

  side_view.png               x-z projection of a thin slice |y - y_axis| < 2 r_max, each
                              particle a disc of its radius, coloured by species;
  concentration_vs_radius.png volume concentration of the small species vs horizontal distance
                              from the hopper axis (radial bins, all particles below the bed
                              top), with the overall feed fraction as a dashed line (from the
                              deck stored in the snapshot, else over all particles in it);
  coordination_histogram.png  coordination number histogram per species (particles below the
                              bed top).

The bed top is the highest centre among particles with at least two contacts (falling particles
in the feed stream have none or one), unless --bed-top is given. Positions are read as metres
(segdem writes SI) and plotted in millimetres.

Needs numpy, h5py and matplotlib: run it with Debian's /usr/bin/python3 (python3-numpy,
python3-h5py, python3-matplotlib), which tools/setup installs.
"""

import argparse
import os
import sys

try:
    import tomllib  # Python >= 3.11 (Debian 12)
except ImportError:  # pragma: no cover
    tomllib = None

PROG = "plot_final_state.py"
# dataset name -> number of dimensions (N) or (N, 3)
REQUIRED = {"id": 1, "species": 1, "radius": 1, "position": 2, "coordination": 1}
SNAPSHOT_FORMAT = "segdem-snapshot"  # root attribute "format" written by segdem
FIGURES = ("side_view.png", "concentration_vs_radius.png", "coordination_histogram.png")


class SnapshotError(Exception):
    pass


def fail(message):
    print(f"{PROG}: error: {message}", file=sys.stderr)
    sys.exit(1)


def parse_args(argv):
    p = argparse.ArgumentParser(
        prog=PROG,
        description="Plot side view, small-particle concentration vs radius and coordination "
        "histograms from one segdem snapshot (HDF5).",
    )
    p.add_argument("snapshot", help="segdem snapshot file, e.g. demo-out/final.h5")
    p.add_argument(
        "--out",
        default=None,
        help="directory for the PNG files (default: 'figures' beside the snapshot)",
    )
    p.add_argument("--bins", type=int, default=10, help="number of radial bins (default 10)")
    p.add_argument(
        "--axis",
        type=float,
        nargs=2,
        default=(0.0, 0.0),
        metavar=("X", "Y"),
        help="position of the vertical hopper axis in metres (default 0 0)",
    )
    p.add_argument(
        "--bed-top",
        type=float,
        default=None,
        metavar="Z",
        help="height of the bed top in metres (default: estimated from contacts)",
    )
    p.add_argument(
        "--small-species",
        default=None,
        metavar="NAME",
        help="species whose concentration is plotted (default: the one with the smallest "
        "mean radius)",
    )
    p.add_argument(
        "--feed-fraction",
        type=float,
        default=None,
        help="feed volume fraction of the small species for the dashed line (default: from "
        "the deck stored in the snapshot, else its volume fraction among all particles)",
    )
    p.add_argument("--dpi", type=int, default=150, help="resolution of the PNGs (default 150)")
    args = p.parse_args(argv)
    if args.bins < 1:
        p.error("--bins must be at least 1")
    if args.feed_fraction is not None and not 0.0 <= args.feed_fraction <= 1.0:
        p.error("--feed-fraction must be between 0 and 1")
    return args


def _decode(value):
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    return str(value)


def species_names(attr, count, np):
    """Names from the species dataset's "names" attribute, padded to `count` entries."""
    names = []
    if attr is not None:
        if isinstance(attr, (bytes, str)):
            names = [s.strip() for s in _decode(attr).replace(",", " ").split()]
        else:
            names = [_decode(v).strip() for v in np.atleast_1d(np.asarray(attr)).ravel()]
    names = [n if n else f"species {i}" for i, n in enumerate(names)]
    names += [f"species {i}" for i in range(len(names), count)]
    return names


def load_snapshot(path, np, h5py):
    if not os.path.exists(path):
        raise SnapshotError(f"{path}: no such file")
    if not os.path.isfile(path):
        raise SnapshotError(f"{path}: not a regular file")
    if not h5py.is_hdf5(path):
        raise SnapshotError(f"{path}: not an HDF5 file, so not a segdem snapshot")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise SnapshotError(f"{path}: cannot open as HDF5 (truncated or still being written?): {e}")
    with f:
        fmt = f.attrs.get("format")
        if fmt is not None and _decode(np.asarray(fmt).ravel()[0]) != SNAPSHOT_FORMAT:
            raise SnapshotError(f"{path}: not a segdem snapshot (format attribute is "
                                f"{_decode(np.asarray(fmt).ravel()[0])!r})")
        grp = f.get("particles/all")
        if not isinstance(grp, h5py.Group):
            raise SnapshotError(f"{path}: not a segdem snapshot (no /particles/all group)")
        missing = [k for k in REQUIRED if not isinstance(grp.get(k), h5py.Dataset)]
        if missing:
            raise SnapshotError(
                f"{path}: not a segdem snapshot (/particles/all lacks {', '.join(missing)})"
            )
        data = {k: grp[k][()] for k in REQUIRED}
        n = data["id"].shape[0] if data["id"].ndim == 1 else -1
        for k, ndim in REQUIRED.items():
            shape = data[k].shape
            ok = shape == ((n,) if ndim == 1 else (n, 3))
            if not ok:
                raise SnapshotError(
                    f"{path}: /particles/all/{k} has shape {shape}, expected "
                    f"{'[N]' if ndim == 1 else '[N,3]'} with N = {n}"
                )
        species = data["species"].astype(np.int64)
        if n and species.min() < 0:
            raise SnapshotError(f"{path}: negative species index in /particles/all/species")
        if n and data["coordination"].min() < 0:
            raise SnapshotError(f"{path}: negative value in /particles/all/coordination")
        nspecies = int(species.max()) + 1 if n else 0
        names = species_names(grp["species"].attrs.get("names"), nspecies, np)
        step = f.attrs.get("step")
        time = f.attrs.get("time")
        deck = f.get("parameters/deck")
        deck_text = None
        if isinstance(deck, h5py.Dataset) and deck.shape == ():
            deck_text = _decode(deck[()])
    return {
        "n": n,
        "species": species,
        "radius": data["radius"].astype(float),
        "position": data["position"].astype(float),
        "coordination": data["coordination"].astype(np.int64),
        "names": names,
        "step": None if step is None else int(np.asarray(step).ravel()[0]),
        "time": None if time is None else float(np.asarray(time).ravel()[0]),
        "deck_text": deck_text,
    }


def deck_feed_fraction(deck_text, name):
    """Feed volume fraction of species `name` from the deck stored in the snapshot, or None."""
    if not deck_text or tomllib is None:
        return None
    try:
        species = tomllib.loads(deck_text).get("species", [])
        fractions = {sp.get("name"): float(sp["feed_fraction"]) for sp in species}
        total = sum(fractions.values())
        if name in fractions and total > 0:
            return fractions[name] / total
    except (tomllib.TOMLDecodeError, KeyError, TypeError, ValueError, AttributeError):
        pass
    return None


def title_suffix(snap):
    parts = []
    if snap["step"] is not None:
        parts.append(f"step {snap['step']}")
    if snap["time"] is not None:
        parts.append(f"t = {snap['time']:.4g} s")
    return f" ({', '.join(parts)})" if parts else ""


def colours(count, plt):
    cmap = plt.get_cmap("tab10")
    return [cmap(i % 10) for i in range(max(count, 1))]


def bed_top(snap, override, np):
    if override is not None:
        return override
    z = snap["position"][:, 2]
    if snap["n"] == 0:
        return 0.0
    packed = snap["coordination"] >= 2
    return float(z[packed].max() if packed.any() else z.max())


def plot_side_view(snap, axis, path, dpi, np, plt, mcoll, mpatches):
    fig, ax = plt.subplots(figsize=(6.4, 6.4))
    n = snap["n"]
    cols = colours(len(snap["names"]), plt)
    rmax = float(snap["radius"].max()) if n else 0.0
    half = 2.0 * rmax
    if n:
        pos = snap["position"]
        sel = np.abs(pos[:, 1] - axis[1]) < half
        x, z = pos[sel, 0] * 1e3, pos[sel, 2] * 1e3
        r = snap["radius"][sel] * 1e3
        sp = snap["species"][sel]
    else:
        sel = np.zeros(0, dtype=bool)
    if sel.any():
        order = np.argsort(-pos[sel, 1])  # farther (larger y) first, nearer drawn on top
        kwargs = dict(units="xy", offsets=np.column_stack([x, z])[order], linewidths=0.2)
        try:
            discs = mcoll.EllipseCollection(
                2 * r[order], 2 * r[order], np.zeros(len(order)),
                offset_transform=ax.transData, **kwargs)
        except TypeError:  # matplotlib < 3.6
            discs = mcoll.EllipseCollection(
                2 * r[order], 2 * r[order], np.zeros(len(order)),
                transOffset=ax.transData, **kwargs)
        discs.set_facecolor([cols[s] for s in sp[order]])
        discs.set_edgecolor("k")
        ax.add_collection(discs)
        pad = r.max()
        ax.set_xlim(x.min() - pad, x.max() + pad)
        ax.set_ylim(z.min() - pad, z.max() + pad)
        present = sorted(set(int(s) for s in sp))
        ax.legend(
            handles=[mpatches.Patch(color=cols[s], label=snap["names"][s]) for s in present],
            loc="upper right",
        )
    else:
        ax.text(0.5, 0.5, "no particles in the slice", ha="center", va="center",
                transform=ax.transAxes)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("z [mm]")
    ylab = "|y|" if axis[1] == 0 else f"|y - {axis[1] * 1e3:.4g} mm|"
    ax.set_title(f"Side view, {ylab} < {half * 1e3:.3g} mm\n{int(sel.sum())} particles"
                 + title_suffix(snap), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)


def pick_small_species(snap, requested, np):
    names = snap["names"]
    if requested is not None:
        if requested not in names:
            raise SnapshotError(f"--small-species {requested!r} is not one of: {', '.join(names)}")
        return names.index(requested)
    present = np.unique(snap["species"])
    if present.size == 0:
        return None
    means = [snap["radius"][snap["species"] == s].mean() for s in present]
    return int(present[int(np.argmin(means))])


def plot_concentration(snap, args, top, small, path, np, plt):
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    n = snap["n"]
    vol = 4.0 / 3.0 * np.pi * snap["radius"] ** 3
    pos = snap["position"]
    name = snap["names"][small] if small is not None else "small"
    is_small = snap["species"] == small if small is not None else np.zeros(n, dtype=bool)
    bed = pos[:, 2] <= top if n else np.zeros(0, dtype=bool)
    used = int(bed.sum())
    deck_feed = deck_feed_fraction(snap["deck_text"], name) if small is not None else None
    if args.feed_fraction is not None:
        feed, feed_label = args.feed_fraction, "feed, given"
    elif deck_feed is not None:
        feed, feed_label = deck_feed, "feed, deck"
    elif n and vol.sum() > 0:
        feed, feed_label = float(vol[is_small].sum() / vol.sum()), "all particles"
    else:
        feed, feed_label = None, ""
    if used:
        rr = np.hypot(pos[bed, 0] - args.axis[0], pos[bed, 1] - args.axis[1])
        edges = np.linspace(0.0, max(float(rr.max()), 1e-12) * (1 + 1e-9), args.bins + 1)
        total, _ = np.histogram(rr, bins=edges, weights=vol[bed])
        small_vol, _ = np.histogram(rr, bins=edges, weights=np.where(is_small[bed], vol[bed], 0))
        centres = 0.5 * (edges[:-1] + edges[1:]) * 1e3
        filled = total > 0
        conc = np.full(total.shape, np.nan)
        conc[filled] = small_vol[filled] / total[filled]
        ax.plot(centres[filled], conc[filled], "o-", label=f"{name}, below bed top")
        ax.set_xlim(0.0, edges[-1] * 1e3)
    else:
        ax.text(0.5, 0.5, "no particles below the bed top", ha="center", va="center",
                transform=ax.transAxes)
    if feed is not None:
        ax.axhline(feed, color="k", linestyle="--", label=f"overall: {feed:.3f} ({feed_label})")
    ax.set_ylim(0.0, 1.0)
    print(f"small species: {name}; bed top z = {top:.6g} m; {used} of {n} particles below it; "
          + (f"overall fraction {feed:.4f} ({feed_label})" if feed is not None else
             "no overall fraction"))
    ax.set_xlabel("horizontal distance from the axis r [mm]")
    ax.set_ylabel(f"volume concentration of {name}")
    ax.set_title(f"Concentration of {name} vs r\n{used} particles with z <= {top * 1e3:.4g} mm"
                 + title_suffix(snap), fontsize=10)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=args.dpi)
    plt.close(fig)


def plot_coordination(snap, top, path, dpi, np, plt):
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    n = snap["n"]
    bed = snap["position"][:, 2] <= top if n else np.zeros(0, dtype=bool)
    coord = snap["coordination"][bed]
    species = snap["species"][bed]
    present = sorted(set(int(s) for s in species))
    cols = colours(len(snap["names"]), plt)
    if present:
        zmax = int(coord.max())
        values = np.arange(zmax + 1)
        width = 0.8 / len(present)
        for k, s in enumerate(present):
            c = coord[species == s]
            frac = np.bincount(c, minlength=zmax + 1) / c.size
            ax.bar(values - 0.4 + width * (k + 0.5), frac, width=width, color=cols[s],
                   label=f"{snap['names'][s]} (n = {c.size}, mean {c.mean():.2f})")
        ax.set_xticks(values if zmax <= 20 else values[:: max(1, zmax // 10)])
        ax.legend(loc="best")
    else:
        ax.text(0.5, 0.5, "no particles below the bed top", ha="center", va="center",
                transform=ax.transAxes)
    ax.set_xlabel("coordination number")
    ax.set_ylabel("fraction of particles of the species")
    ax.set_title(f"Coordination number per species\nparticles with z <= {top * 1e3:.4g} mm"
                 + title_suffix(snap), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        import numpy as np
        import h5py
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.collections as mcoll
        import matplotlib.patches as mpatches
        import matplotlib.pyplot as plt
    except ImportError as e:
        fail(f"{e}. This script needs numpy, h5py and matplotlib: run it with Debian's "
             f"/usr/bin/python3 (packages python3-numpy python3-h5py python3-matplotlib; "
             f"tools/setup installs them). This interpreter is {sys.executable}.")

    try:
        snap = load_snapshot(args.snapshot, np, h5py)
        small = pick_small_species(snap, args.small_species, np)
    except SnapshotError as e:
        fail(str(e))

    out = args.out or os.path.join(os.path.dirname(os.path.abspath(args.snapshot)), "figures")
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        fail(f"cannot create output directory {out}: {e}")
    top = bed_top(snap, args.bed_top, np)
    paths = [os.path.join(out, name) for name in FIGURES]
    plot_side_view(snap, args.axis, paths[0], args.dpi, np, plt, mcoll, mpatches)
    plot_concentration(snap, args, top, small, paths[1], np, plt)
    plot_coordination(snap, top, paths[2], args.dpi, np, plt)
    for p in paths:
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
