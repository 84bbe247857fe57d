#!/usr/bin/python3
"""Cross-sections of a fill at several times: one panel per time, the particles of a slab
|y - y0| < SLAB through the hopper axis seen from the side (x-z), each a disc of its radius,
coloured by species. The snapshot nearest each asked time is used, and its time is the title.

  tools/plot_cross_sections.py RUN_DIR OUT.png [--times 0.5,1,2,4.5] [--slab 0.005] [--y0 0]

RUN_DIR holds the run's snap_NNNNNN.h5 (and final.h5). Exit 0, or 2 with a message for a folder
without snapshots or a bad --times. Needs numpy, h5py, matplotlib (Debian's /usr/bin/python3).
"""

import argparse
import glob
import os
import sys


def fail(msg):
    print(f"plot_cross_sections: {msg}", file=sys.stderr)
    sys.exit(2)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("run_dir")
    p.add_argument("out")
    p.add_argument("--times", default="", help="comma-separated simulated times, s (default: "
                   "four evenly spaced over the run)")
    p.add_argument("--slab", type=float, default=0.005, help="half-thickness of the slab, m")
    p.add_argument("--y0", type=float, default=0.0, help="y of the slab's centre, m")
    a = p.parse_args()
    import h5py
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle

    files = sorted(glob.glob(os.path.join(a.run_dir, "snap_*.h5")))
    final = os.path.join(a.run_dir, "final.h5")
    if os.path.exists(final):
        files.append(final)
    if not files:
        fail(f"'{a.run_dir}': no snap_*.h5 or final.h5")
    times = []
    for f in files:
        try:
            with h5py.File(f, "r") as h:
                times.append(float(h.attrs["time"]))
        except (OSError, KeyError) as e:
            fail(f"'{f}': not a segdem snapshot ({e})")
    if a.times:
        try:
            wanted = [float(t) for t in a.times.split(",")]
        except ValueError:
            fail(f"--times '{a.times}': expected comma-separated numbers")
    else:
        wanted = [times[-1] * k / 4 for k in (1, 2, 3, 4)]
    picks = [min(range(len(files)), key=lambda i: abs(times[i] - t)) for t in wanted]
    fig, axes = plt.subplots(1, len(picks), figsize=(4 * len(picks), 4.5), squeeze=False)
    colours = ["tab:orange", "tab:blue", "tab:green", "tab:red"]
    legend = {}
    for ax, i in zip(axes[0], picks):
        with h5py.File(files[i], "r") as h:
            x = h["/particles/all/position"][...]
            r = h["/particles/all/radius"][...]
            sp = h["/particles/all/species"][...]
            names = [n.decode() for n in h["/particles/all/species"].attrs.get("names", [])]
            lo, hi = h["/particles/all/box"].attrs["lo"], h["/particles/all/box"].attrs["hi"]
        keep = abs(x[:, 1] - a.y0) < a.slab
        for k in sorted(set(sp[keep].tolist())):
            sel = keep & (sp == k)
            discs = [Circle((px * 1e3, pz * 1e3), pr * 1e3) for px, pz, pr in
                     zip(x[sel, 0], x[sel, 2], r[sel])]
            colour = colours[k % len(colours)]
            ax.add_collection(PatchCollection(discs, facecolor=colour, edgecolor="none"))
            legend[names[k] if k < len(names) else str(k)] = colour
        ax.set_xlim(lo[0] * 1e3, hi[0] * 1e3)
        ax.set_ylim(lo[2] * 1e3, hi[2] * 1e3)
        ax.set_aspect("equal")
        ax.set_title(f"t = {times[i]:.2f} s, {int(keep.sum())} in |y| < {a.slab * 1e3:g} mm")
        print(f"t = {times[i]:.6g} s ({os.path.basename(files[i])}): {int(keep.sum())} "
              f"particles in the slab")
        ax.set_xlabel("x [mm]")
    axes[0][0].set_ylabel("z [mm]")
    from matplotlib.patches import Patch

    axes[0][0].legend(handles=[Patch(color=c, label=n) for n, c in legend.items()],
                      loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
