#!/usr/bin/python3
"""How far apart two runs of a scenario drift when the initial positions differ by ~1 ulp.

  /usr/bin/python3 sensitivity.py scenarios/*.toml

Perturbs every initial position component by a relative 2e-16 (about one ulp) and reports,
over the whole run, the largest difference of position (relative to the largest diameter),
of velocity (relative to the largest speed of the run) and of omega (relative to the largest
spin of the run). Rounding differences between two correct implementations are of this
order, so these numbers are the floor of what a step-by-step comparison can demand.
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dem_reference as ref  # noqa: E402


def run(path, eps):
    sc = ref.load_scene(path)
    sc.x0 = [tuple(c * (1.0 + eps) for c in x) for x in sc.x0]
    sim = ref.Simulation(sc)
    steps = int(round(sc.duration / sc.dt))
    out = []
    for _ in range(steps):
        sim.step()
        out.append((list(sim.x), list(sim.v), list(sim.w)))
    return sc, out


def main():
    for path in sys.argv[1:]:
        sc, a = run(path, 0.0)
        _, b = run(path, 2e-16)
        dmax = max(s.d for s in sc.species)
        vmax = max(ref.norm(v) for st in a for v in st[1])
        wmax = max(ref.norm(w) for st in a for w in st[2]) or 1.0
        ex = ev = ew = 0.0
        for (xa, va, wa), (xb, vb, wb) in zip(a, b):
            for p in range(len(xa)):
                ex = max(ex, ref.norm(ref.sub(xa[p], xb[p])) / dmax)
                ev = max(ev, ref.norm(ref.sub(va[p], vb[p])) / vmax)
                ew = max(ew, ref.norm(ref.sub(wa[p], wb[p])) / wmax)
        print(f"{os.path.basename(path):42s} x/d {ex:.1e}  v/vmax {ev:.1e}  w/wmax {ew:.1e}")


if __name__ == "__main__":
    main()
