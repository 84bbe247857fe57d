#!/usr/bin/python3
"""Figures from the tables of segdem-analyze (PNG, one file per figure).

  plot_analysis.py ANALYSIS_DIR [--run RUN_DIR] [--times T1,T2,...] [--out DIR]

From the tables (final frame = the last step in them):
  mixing_vs_height.png      particle-scale mixing index per height layer
  mixing_vs_radius.png      the same per annulus of r / R(h)
  mixing_vs_time.png        bed-wide psmi, Lacey index and segregation number over the fill
  concentration_vs_radius.png  c / chi vs r / R(h), one curve per layer and the whole bed
  cn_histogram.png          coordination-number distribution per species (particle contacts)
  velocity_vs_time.png      mean speed, radial and vertical velocity per species
  trajectories.png          tracked particles in the r-h plane (if any were tracked)
With --run (the run folder holding the snapshots):
  cross_section.png         slices |y| < d_large at chosen times, coloured by species

Where a measured reference was given to segdem-analyze, "psmi" is against it; otherwise the
figures show psmi_poole and say so. Run with Debian's /usr/bin/python3 (numpy, h5py, matplotlib).
"""

import argparse
import csv
import glob
import json
import os
import sys

PROG = "plot_analysis.py"


def fail(message):
    print(f"{PROG}: error: {message}", file=sys.stderr)
    sys.exit(2)


def read_table(folder, name):
    path = os.path.join(folder, name + ".csv")
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError as e:
        fail(f"cannot read '{path}': {e.strerror} (is '{folder}' the output of segdem-analyze?)")


def num(s):
    return float(s) if s not in ("", None) else float("nan")


def last_step(rows):
    return max(int(r["step"]) for r in rows) if rows else None


def at_step(rows, step):
    return [r for r in rows if int(r["step"]) == step]


def parse_args(argv):
    p = argparse.ArgumentParser(prog=PROG, description="Figures from segdem-analyze tables.")
    p.add_argument("analysis", help="output folder of segdem-analyze (holds summary.json)")
    p.add_argument("--run", help="run folder with snap_*.h5, for the cross-sections")
    p.add_argument("--times", help="comma-separated times (s) of the cross-sections "
                   "(default: four evenly spaced snapshots with particles)")
    p.add_argument("--out", help="folder for the PNGs (default ANALYSIS/figures)")
    return p.parse_args(argv)


def main(argv):
    a = parse_args(argv)
    summary_path = os.path.join(a.analysis, "summary.json")
    try:
        with open(summary_path) as f:
            summary = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        fail(f"'{summary_path}': {e} (is '{a.analysis}' the output of segdem-analyze?)")
    if summary.get("format") != "segdem-analysis":
        fail(f"'{summary_path}' is not a segdem-analyze summary")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    out = a.out or os.path.join(a.analysis, "figures")
    os.makedirs(out, exist_ok=True)
    written = []
    measured = summary["reference"]["measured"]
    psmi_key = "psmi" if measured else "psmi_poole"
    psmi_label = ("PSMI (measured reference)" if measured
                  else "PSMI (Poole random variance; no measured reference)")
    species = list(summary["deck"]["diameter_m"].keys())
    colours = {s: c for s, c in zip(species, ["tab:orange", "tab:blue", "tab:green", "tab:red"])}

    def save(fig, name):
        path = os.path.join(out, name)
        fig.savefig(path, dpi=120, bbox_inches="tight")
        plt.close(fig)
        written.append(path)

    has_mixture = summary["mixture"].get("small") is not None
    if has_mixture:
        for table, xkey, xlabel, name in (
            ("mixing_height", ("h_lo", "h_hi"), "height above the outlet h (mm)", "mixing_vs_height.png"),
            ("mixing_radial", ("xi_lo", "xi_hi"), "r / R(h)", "mixing_vs_radius.png"),
        ):
            rows = read_table(a.analysis, table)
            step = last_step(rows)
            rows = at_step(rows, step) if step is not None else []
            scale = 1000 if table == "mixing_height" else 1
            x = [scale * 0.5 * (num(r[xkey[0]]) + num(r[xkey[1]])) for r in rows]
            fig, ax = plt.subplots(figsize=(5.5, 4))
            ax.plot(x, [num(r[psmi_key]) for r in rows], "o-", label=psmi_label)
            if measured:
                ax.plot(x, [num(r["psmi_poole"]) for r in rows], "s--", alpha=0.6,
                        label="PSMI (Poole random variance)")
            ax.axhline(1, color="grey", lw=0.8, ls=":")
            ax.set_xlabel(xlabel)
            ax.set_ylabel("mixing index (0 segregated, 1 random)")
            ax.set_title(f"final state (step {step})")
            ax.legend(fontsize=8)
            save(fig, name)

        bed = read_table(a.analysis, "mixing_bed")
        t = [num(r["time"]) for r in bed]
        fig, ax = plt.subplots(figsize=(5.5, 4))
        ax.plot(t, [num(r[psmi_key]) for r in bed], "o-", label=psmi_label)
        ax.plot(t, [num(r["lacey"]) for r in bed], "s-", label="Lacey index")
        ax.plot(t, [num(r["segregation"]) for r in bed], "^-", label="segregation number")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("index")
        ax.legend(fontsize=8)
        save(fig, "mixing_vs_time.png")

        conc = read_table(a.analysis, "concentration")
        step = last_step(conc)
        rows = at_step(conc, step) if step is not None else []
        fig, ax = plt.subplots(figsize=(5.5, 4))
        layers = []
        for r in rows:
            if r["layer"] not in layers:
                layers.append(r["layer"])
        for layer in layers:
            sel = [r for r in rows if r["layer"] == layer]
            x = [0.5 * (num(r["xi_lo"]) + num(r["xi_hi"])) for r in sel]
            y = [num(r["c_over_chi"]) for r in sel]
            if layer == "all":
                ax.plot(x, y, "k-o", lw=2, label="whole bed")
            else:
                h = 0.5 * (num(sel[0]["h_lo"]) + num(sel[0]["h_hi"])) * 1000
                ax.plot(x, y, "-", alpha=0.7, label=f"layer h = {h:.0f} mm")
        ax.axhline(1, color="grey", lw=0.8, ls=":")
        ax.set_xlabel("r / R(h)")
        ax.set_ylabel("c / chi (small-particle volume fraction / feed)")
        ax.set_title(f"chi = {summary['mixture']['chi']:g}, step {step}")
        ax.legend(fontsize=7)
        save(fig, "concentration_vs_radius.png")

    hist = read_table(a.analysis, "cn_histogram")
    step = last_step(hist)
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for k, s in enumerate(species):
        sel = [r for r in at_step(hist, step) if r["species"] == s] if step is not None else []
        cn = np.array([int(r["cn"]) for r in sel])
        n = np.array([int(r["n_by_particle_contacts"]) for r in sel], dtype=float)
        if n.sum() > 0:
            ax.bar(cn + (k - 0.5) * 0.4, n / n.sum(), width=0.4, color=colours.get(s), label=s)
    ax.set_xlabel("contacts with other particles")
    ax.set_ylabel("fraction of the species")
    ax.set_title(f"coordination number, step {step}")
    ax.legend()
    save(fig, "cn_histogram.png")

    vel = read_table(a.analysis, "velocity")
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for s in species:
        sel = [r for r in vel if r["species"] == s and r["n"] != "0"]
        t = [num(r["time"]) for r in sel]
        axes[0].plot(t, [num(r["mean_speed"]) for r in sel], "-o", ms=3, color=colours.get(s), label=s)
        axes[1].plot(t, [num(r["mean_v_radial"]) for r in sel], "-", color=colours.get(s),
                     label=f"{s}: radial")
        axes[1].plot(t, [num(r["mean_v_vertical"]) for r in sel], "--", color=colours.get(s),
                     label=f"{s}: vertical")
    axes[0].set_xlabel("time (s)")
    axes[0].set_ylabel("mean speed (m/s)")
    axes[1].set_xlabel("time (s)")
    axes[1].set_ylabel("mean velocity (m/s)")
    axes[0].legend()
    axes[1].legend(fontsize=7)
    save(fig, "velocity_vs_time.png")

    track = read_table(a.analysis, "trajectories")
    if track:
        fig, ax = plt.subplots(figsize=(5.5, 5))
        ids = sorted({int(r["id"]) for r in track})
        for i in ids:
            sel = [r for r in track if int(r["id"]) == i]
            s = sel[0]["species"]
            r_ = [1000 * num(r["r"]) for r in sel]
            h = [1000 * num(r["h"]) for r in sel]
            ax.plot(r_, h, "-", color=colours.get(s), alpha=0.8)
            ax.plot(r_[-1:], h[-1:], "o", color=colours.get(s))
        for s in species:
            ax.plot([], [], "-o", color=colours.get(s), label=s)
        ax.set_xlabel("distance from the axis r (mm)")
        ax.set_ylabel("height h (mm)")
        ax.set_title("tracked particles (dot: last frame)")
        ax.legend()
        save(fig, "trajectories.png")

    if a.run:
        written += cross_sections(a, summary, species, colours, out, plt, np)
    for w in written:
        print(w)


def cross_sections(a, summary, species, colours, out, plt, np):
    import h5py
    from matplotlib.collections import EllipseCollection

    snaps = sorted(glob.glob(os.path.join(a.run, "snap_*.h5")))
    final = os.path.join(a.run, "final.h5")
    if not snaps and os.path.exists(final):
        snaps = [final]
    if not snaps:
        fail(f"--run '{a.run}': no snap_*.h5 or final.h5")
    states = []
    for path in snaps:
        try:
            with h5py.File(path, "r") as f:
                states.append((float(f.attrs["time"]), path, int(f.attrs["n_particles"])))
        except (OSError, KeyError) as e:
            fail(f"'{path}': not a readable segdem snapshot ({e})")
    states = [s for s in states if s[2] > 0]
    if not states:
        fail(f"--run '{a.run}': every snapshot is empty")
    if a.times:
        try:
            wanted = [float(t) for t in a.times.split(",")]
        except ValueError:
            fail(f"--times '{a.times}': expected comma-separated numbers (seconds)")
        chosen = [min(states, key=lambda s: abs(s[0] - t)) for t in wanted]
    else:
        idx = np.unique(np.linspace(0, len(states) - 1, min(4, len(states))).round().astype(int))
        chosen = [states[i] for i in idx]
    d_large = max(summary["deck"]["diameter_m"].values())
    fig, axes = plt.subplots(1, len(chosen), figsize=(3.6 * len(chosen), 4.2), squeeze=False,
                             sharey=True)
    for ax, (t, path, _) in zip(axes[0], chosen):
        with h5py.File(path, "r") as f:
            x = f["particles/all/position"][...]
            r = f["particles/all/radius"][...]
            sp = f["particles/all/species"][...]
            names = [n.decode() if isinstance(n, bytes) else str(n)
                     for n in f["particles/all/species"].attrs.get("names", species)]
        sel = np.abs(x[:, 1]) < d_large
        for k, name in enumerate(names):
            m = sel & (sp == k)
            ax.add_collection(EllipseCollection(
                2000 * r[m], 2000 * r[m], np.zeros(m.sum()), units="xy",
                offsets=1000 * x[m][:, [0, 2]], transOffset=ax.transData,
                facecolors=colours.get(name, "grey"), edgecolors="none", label=name))
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_xlabel("x (mm)")
        ax.set_title(f"t = {t:.2f} s")
    axes[0][0].set_ylabel("z (mm)")
    axes[0][-1].legend(handles=[plt.Line2D([], [], marker="o", ls="", color=colours.get(n, "grey"),
                                           label=n) for n in species], fontsize=8)
    path = os.path.join(out, "cross_section.png")
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return [path]


if __name__ == "__main__":
    main(sys.argv[1:])
