#!/usr/bin/python3
"""Sanity checks of dem_reference.py against the closed forms of physics.md.

  /usr/bin/python3 sanity_checks.py            # prints one line per check, exits 1 on failure

Material: the paper's (E = 1e7, nu = 0.3, rho = 900, d = 2 / 5 mm). No gravity unless stated.
"""

import math
import sys
import os

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dem_reference as ref  # noqa: E402

E, NU, RHO = 1.0e7, 0.3, 900.0
FAILED = []


def deck(particles, contact="", rolling="", walls="", g=(0.0, 0.0, 0.0), dt=1e-6, steps=1000,
         species=(("small", 0.002),)):
    sp = ""
    for k, (name, d) in enumerate(species):
        frac = 1.0 if len(species) == 1 else (1.0 if k == 0 else 0.0)
        sp += (f'[[species]]\nname = "{name}"\ndiameter = {d!r}\ndensity = {RHO}\n'
               f'youngs_modulus = {E}\npoisson_ratio = {NU}\nfeed_fraction = {frac}\n\n')
    parts = ""
    for name, x, v, w in particles:
        parts += (f'[[particle]]\nspecies = "{name}"\nposition = {list(x)}\n'
                  f'velocity = {list(v)}\nomega = {list(w)}\n\n')
    return (f"[domain]\nlo = [-1.0, -1.0, -1.0]\nhi = [1.0, 1.0, 1.0]\n\n"
            f"[gravity]\ng = {list(g)}\n\n{sp}[contact]\n{contact}\n\n[contact.rolling]\n"
            f"{rolling}\n\n{walls}\n{parts}[time]\ndt = {dt!r}\nduration = {dt * steps!r}\n"
            f"allow_large_dt = true\n")


def check(name, value, expected, rel_tol):
    ok = abs(value - expected) <= rel_tol * abs(expected)
    print(f"{'ok  ' if ok else 'FAIL'} {name}: {value:.6g} (expected {expected:.6g}, "
          f"tol {rel_tol:.1%})")
    if not ok:
        FAILED.append(name)


def check_below(name, value, limit):
    ok = value <= limit
    print(f"{'ok  ' if ok else 'FAIL'} {name}: {value:.3g} (limit {limit:.3g})")
    if not ok:
        FAILED.append(name)


def report(name, value):
    print(f"info {name}: {value:.6g}")


def run_until_separated(sim, max_steps, pair=True):
    """Run until the contact has formed and opened again; returns peak overlap, peak force,
    contact duration, and the energy drift relative to the initial energy (Hertz, no damping)."""
    touched, t0, t1 = False, None, None
    dmax = fmax = 0.0
    e0 = sim.kinetic_energy()
    drift = 0.0
    for s in range(max_steps):
        sim.step()
        if pair:
            delta = sim.R[0] + sim.R[1] - ref.norm(ref.sub(sim.x[1], sim.x[0]))
            c = sim.pc[(sim.sc.p_species[0], sim.sc.p_species[1])]
        else:
            delta = sim.R[0] - dot_wall(sim)
            c = sim.wc[sim.sc.p_species[0]]
        if delta > 0:
            if not touched:
                touched, t0 = True, sim.step_no * sim.sc.dt
            dmax = max(dmax, delta)
            fmax = max(fmax, (4.0 / 3.0) * c.Estar * math.sqrt(c.Rstar) * delta ** 1.5)
            u_n = (8.0 / 15.0) * c.Estar * math.sqrt(c.Rstar) * delta ** 2.5
            drift = max(drift, abs(sim.kinetic_energy() + u_n - e0) / e0)
        elif touched:
            t1 = sim.step_no * sim.sc.dt
            break
    return dmax, fmax, (t1 - t0 if t1 else float("nan")), drift


def dot_wall(sim):
    w = sim.sc.walls[0]
    return ref.dot(ref.sub(sim.x[0], w.point), w.normal)


WALL = '[[wall]]\ntype = "plane"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n'


def head_on(pair, v, contact, dt, gap=1e-6, steps=200000):
    """Head-on impact; returns (restitution, peak overlap, peak force, duration, drift)."""
    if pair == "S-S":
        sp, (a, b) = (("small", 0.002),), ("small", "small")
        Ra = Rb = 0.001
    elif pair == "L-S":
        sp, (a, b) = (("large", 0.005), ("small", 0.002)), ("large", "small")
        Ra, Rb = 0.0025, 0.001
    if pair in ("S-S", "L-S"):
        x1 = Ra + Rb + gap
        text = deck([(a, (0, 0, 0), (0.5 * v, 0, 0), (0, 0, 0)),
                     (b, (x1, 0, 0), (-0.5 * v, 0, 0), (0, 0, 0))],
                    contact=contact, rolling='model = "off"', dt=dt, species=sp)
        sim = ref.Simulation(ref.load_scene(text=text))
        dmax, fmax, tc, drift = run_until_separated(sim, steps)
        e = (sim.v[1][0] - sim.v[0][0]) / v
    else:
        sp = (("large", 0.005),) if pair == "L-wall" else (("small", 0.002),)
        R = sp[0][1] / 2
        text = deck([(sp[0][0], (0, 0, R + gap), (0, 0, -v), (0, 0, 0))], contact=contact,
                    rolling='model = "off"', walls=WALL, dt=dt, species=sp)
        sim = ref.Simulation(ref.load_scene(text=text))
        dmax, fmax, tc, drift = run_until_separated(sim, steps, pair=False)
        e = sim.v[0][2] / v
    return e, dmax, fmax, tc, drift


def main():
    # (a) undamped head-on: physics.md 3(a) table, S-S and L-wall at 1 m/s; energy through contact
    el = 'normal = "hertz"\ntangential = "off"'
    for pair, ref_vals in (("S-S", (46.04e-6, 0.0512, 1.355e-4)),
                           ("L-S", (55.18e-6, 0.0803, 1.624e-4)),
                           ("L-wall", (132.22e-6, 0.557, 3.892e-4))):
        e, dmax, fmax, tc, drift = head_on(pair, 1.0, el, dt=5e-7)
        check(f"3(a) {pair} v=1 undamped e", e, 1.0, 1e-3)
        check(f"3(a) {pair} delta_max", dmax, ref_vals[0], 0.01)
        check(f"3(a) {pair} F_max", fmax, ref_vals[1], 0.01)
        check(f"3(a) {pair} t_c", tc, ref_vals[2], 0.01)
        check_below(f"3(a) {pair} max |dE|/E through the contact", drift, 1e-3)

    # (b) restitution, cn = 0.3: 0.4231 clamp / 0.3352 no clamp (C = 8); C = 6: 0.467 / 0.394.
    # Extrapolated from two step sizes (first order in dt, physics.md 8.3).
    cases = (("clamp, root 8", "", 0.4231), ("no clamp, root 8", "clamp_normal = false", 0.3352),
             ("clamp, root 6", "damping_root = 6", 0.467),
             ("no clamp, root 6", "damping_root = 6\nclamp_normal = false", 0.394))
    for label, extra, e_ref in cases:
        contact = 'tangential = "off"\n' + extra
        for pair in ("S-S", "L-S", "L-wall"):
            for v in (0.05, 0.5, 3.0):
                # dt about t_c / 400 of the undamped contact
                tc = {"S-S": 1.355e-4, "L-S": 1.624e-4, "L-wall": 3.892e-4}[pair] * v ** -0.2
                dt1 = tc / 400.0
                e1 = head_on(pair, v, contact, dt1)[0]
                e2 = head_on(pair, v, contact, dt1 / 2)[0]
                e_x = 2 * e2 - e1
                check(f"3(b) {label} {pair} v={v} e (dt=t_c/800: {e2:.5f})", e_x, e_ref, 0.01)

    # 8.1: small sphere on a same-material wall, 1 m/s at 75 deg, no spin, defaults
    th = math.radians(75.0)
    for label, contact, rolling, et_ref, w_ref, tol in (
            ("8.1 defaults", "", "", 0.786, 469.0, 0.003),
            # rigid-body formulas hold when the Coulomb limit uses the total normal force and
            # there is no rolling friction (the arm R - delta/2 changes the spin by ~1 %)
            ("8.1 friction_normal=clamped, rolling off (rigid formula)",
             'friction_normal = "clamped"', 'model = "off"', 1 - 0.6 * (1 + 0.4231) / math.tan(th),
             2.5 * 0.6 * (1 + 0.4231) * math.cos(th) / 0.001, 0.02)):
        for dt in (1e-6, 5e-7):
            text = deck([("small", (0, 0, 0.001 + 1e-6), (math.sin(th), 0, -math.cos(th)),
                          (0, 0, 0))], contact=contact, rolling=rolling, walls=WALL, dt=dt)
            sim = ref.Simulation(ref.load_scene(text=text))
            run_until_separated(sim, 100000, pair=False)
            e_t = sim.v[0][0] / math.sin(th)
            e_n = sim.v[0][2] / math.cos(th)
            check(f"{label} dt={dt} e_t", e_t, et_ref, tol)
            check(f"{label} dt={dt} |omega'|", ref.norm(sim.w[0]), w_ref, tol * 2)
            report(f"{label} dt={dt} e_n", e_n)

    # angular and linear momentum of an oblique spinning L-S pair impact (arm R - delta/2)
    text = deck([("large", (0, 0, 0), (0.6, 0.1, 0), (10, -40, 25)),
                 ("small", (0.0035 * math.cos(0.7) + 2e-6, 0.0035 * math.sin(0.7), 0.0003),
                  (-0.4, 0, 0.05), (-100, 30, 60))],
                species=(("large", 0.005), ("small", 0.002)), dt=5e-7)
    sim = ref.Simulation(ref.load_scene(text=text))

    def momenta(s):
        p = ZERO3 = (0.0, 0.0, 0.0)
        L = ZERO3
        for q in range(s.N):
            p = ref.add(p, ref.scale(s.m[q], s.v[q]))
            L = ref.add(L, ref.add(ref.cross(s.x[q], ref.scale(s.m[q], s.v[q])),
                                   ref.scale(s.I[q], s.w[q])))
        return p, L
    p0, L0 = momenta(sim)
    run_until_separated(sim, 100000)
    p1, L1 = momenta(sim)
    dp = ref.norm(ref.sub(p1, p0)) / ref.norm(p0)
    dL = ref.norm(ref.sub(L1, L0)) / ref.norm(L0)
    check_below("oblique L-S pair: relative linear momentum change", dp, 1e-13)
    check_below("oblique L-S pair: relative angular momentum change (about the origin)", dL, 1e-12)
    report("oblique L-S pair: sliding+sticking contact steps", sim.stats["slide"] + sim.stats["stick"])

    # 3(c)/(d): sliding -> rolling with rolling friction on, then the rolling deceleration
    for name, d in (("small", 0.002), ("large", 0.005)):
        R = d / 2
        m = RHO * 4 / 3 * math.pi * R ** 3
        kc = ref.wall_constants(ref.load_scene(text=deck([], walls=WALL, species=((name, d),))), 0)
        delta_s = (m * 9.81 / ((4 / 3) * kc.Estar * math.sqrt(R))) ** (2 / 3)
        text = deck([(name, (0, 0, R - delta_s), (1.0, 0, 0), (0, 0, 0))], walls=WALL,
                    g=(0, 0, -9.81), dt=1e-5, species=((name, d),))
        sim = ref.Simulation(ref.load_scene(text=text))
        t_star = 1.0 / (9.81 * (3.5 * 0.6 - 2.5 * 0.05))
        while sim.step_no * 1e-5 < t_star * 1.2:
            sim.step()
        v_a, t_a = sim.v[0][0], sim.step_no * 1e-5
        for _ in range(5000):
            sim.step()
        v_b, t_b = sim.v[0][0], sim.step_no * 1e-5
        slip = sim.v[0][0] - sim.w[0][1] * R
        # after t*: v = v* - 0.35 (t - t*)
        v_star = v_a + 0.35 * (t_a - t_star)
        check(f"3(c) {name}: v* / v0 with rolling friction", v_star, 0.6962, 0.01)
        check(f"3(d) {name}: rolling deceleration, m/s^2", (v_a - v_b) / (t_b - t_a), 0.350, 0.015)
        report(f"3(d) {name}: slip velocity after rolling established, m/s", slip)

    # energy with damping off: sticking oblique impact (mu = 2, normal "hertz", ct = 0, no
    # rolling friction); only the "ratcheting" of physics.md 1.4 item 5 may change it
    th = math.radians(10.0)
    for mu in ("2.0", "0.6"):
        text = deck([("small", (0, 0, 0.001 + 1e-6), (math.sin(th), 0, -math.cos(th)), (0, 0, 0))],
                    contact=f'normal = "hertz"\nct = 0.0\nmu_pw = {mu}', rolling='model = "off"',
                    walls=WALL, dt=2.5e-7)
        sim = ref.Simulation(ref.load_scene(text=text))
        e0 = sim.kinetic_energy()
        run_until_separated(sim, 100000, pair=False)
        report(f"undamped 10 deg wall impact, mu = {mu}: E_after/E_before "
               f"(slide steps {sim.stats['slide']}, stick steps {sim.stats['stick']})",
               sim.kinetic_energy() / e0)

    # swapping i and j (ids) gives the same motion
    def ls_pair(order):
        a = ("large", (0, 0, 0), (0.6, 0.1, 0), (10, -40, 25))
        b = ("small", (0.0035 * math.cos(0.7) + 2e-6, 0.0035 * math.sin(0.7), 0.0003),
             (-0.4, 0, 0.05), (-100, 30, 60))
        ps = [a, b] if order == 0 else [b, a]
        s = ref.Simulation(ref.load_scene(text=deck(ps, species=(("large", 0.005), ("small", 0.002)),
                                                    dt=5e-7)))
        for _ in range(1500):
            s.step()
        return s
    s0, s1 = ls_pair(0), ls_pair(1)
    dv = max(ref.norm(ref.sub(s0.v[0], s1.v[1])) / ref.norm(s0.v[0]),
             ref.norm(ref.sub(s0.w[1], s1.w[0])) / ref.norm(s0.w[1]))
    check_below("i <-> j swap: relative difference of v and omega after the impact", dv, 1e-12)

    # the same wall impact in a rotated frame (tilted plane) gives the same local rebound
    def local_rebound(normal, t1):
        ln = ref.norm(normal)
        nw = ref.scale(1 / ln, normal)
        t2 = ref.cross(nw, t1)
        th = math.radians(50.0)
        v = ref.add(ref.scale(math.sin(th), t1), ref.scale(-math.cos(th), nw))
        w = ref.add(ref.scale(-150.0, t2), ref.scale(60.0, nw))
        wall = f'[[wall]]\ntype = "plane"\npoint = [0.0, 0.0, 0.0]\nnormal = {list(normal)}\n'
        s = ref.Simulation(ref.load_scene(text=deck(
            [("small", ref.scale(0.001 + 1e-5, nw), v, w)], walls=wall)))
        for _ in range(600):
            s.step()
        return (ref.dot(s.v[0], t1), ref.dot(s.v[0], t2), ref.dot(s.v[0], nw),
                ref.dot(s.w[0], t1), ref.dot(s.w[0], t2), ref.dot(s.w[0], nw))
    a = local_rebound((0.0, 0.0, 1.0), (1.0, 0.0, 0.0))
    n2 = (0.3, -0.2, 1.0)
    t = ref.sub((1.0, 0.0, 0.0), ref.scale(ref.dot((1.0, 0.0, 0.0), n2) / ref.dot(n2, n2), n2))
    b = local_rebound(n2, ref.scale(1 / ref.norm(t), t))
    dmax = max(abs(p - q) / (abs(p) + 1e-3) for p, q in zip(a, b))
    check_below("rotated frame: relative difference of the local rebound v, omega", dmax, 1e-9)

    print(f"{len(FAILED)} failed" + (": " + ", ".join(FAILED) if FAILED else ""))
    return 1 if FAILED else 0


if __name__ == "__main__":
    sys.exit(main())
