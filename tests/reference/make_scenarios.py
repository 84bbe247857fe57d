#!/usr/bin/python3
"""Writes the scenario decks of scenarios/ (run it from anywhere; it overwrites them).

Every deck is a complete segdem deck (docs/deck-reference.md): paper material (E = 1e7 Pa,
nu = 0.3, rho = 900 kg/m^3, d = 2 mm 'small' / 5 mm 'large', mu = 0.6, rolling 0.025,
cn = ct = 0.3), explicit [[particle]]s that start with a small gap (no contact at step 0),
plane walls only, numeric dt. `steps` is written into time.duration = steps * dt.
"""

import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "scenarios")
RS, RL = 0.001, 0.0025          # radii of the two species

SPECIES = {
    "small": '[[species]]\nname = "small"\ndiameter = 0.002\ndensity = 900.0\n'
             'youngs_modulus = 1.0e7\npoisson_ratio = 0.3\n',
    "large": '[[species]]\nname = "large"\ndiameter = 0.005\ndensity = 900.0\n'
             'youngs_modulus = 1.0e7\npoisson_ratio = 0.3\n',
}


def v3(a):
    return "[" + ", ".join(repr(float(c)) for c in a) + "]"


def floor(name="floor", point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0)):
    return f'[[wall]]\nname = "{name}"\ntype = "plane"\npoint = {v3(point)}\nnormal = {v3(normal)}\n'


def write(name, comment, particles, walls=(), contact=None, rolling=None, g=(0.0, 0.0, -9.81),
          dt=1e-6, steps=2000, lo=(-0.02, -0.02, -0.005), hi=(0.02, 0.02, 0.03)):
    used = []
    for p in particles:
        if p[0] not in used:
            used.append(p[0])
    text = "".join(f"# {line}\n" for line in comment.strip().splitlines())
    text += f'\n[run]\nname = "{name}"\n\n[domain]\nlo = {v3(lo)}\nhi = {v3(hi)}\n\n'
    text += f"[gravity]\ng = {v3(g)}\n\n"
    for k, s in enumerate(used):
        frac = 1.0 if k == 0 else 0.0
        text += SPECIES[s] + f"feed_fraction = {frac!r}\n\n"
    c = {"normal": '"hertz_damped"', "cn": "0.3", "damping_root": "8", "clamp_normal": "true",
         "tangential": '"mindlin"', "ct": "0.3", "mu_pp": "0.6", "mu_pw": "0.6",
         "rescale_history": "false", "friction_normal": '"elastic"', "wall_material": '"same"'}
    c.update(contact or {})
    text += "[contact]\n" + "".join(f"{k} = {v}\n" for k, v in c.items()) + "\n"
    r = {"model": '"constant_torque"', "coefficient_pp": "0.025", "coefficient_pw": "0.025",
         "pair_rule": '"reduced_diameter"'}
    r.update(rolling or {})
    text += "[contact.rolling]\n" + "".join(f"{k} = {v}\n" for k, v in r.items()) + "\n"
    for w in walls:
        text += w + "\n"
    for k, (s, x, v, w) in enumerate(particles):
        text += (f"# particle id {k}\n[[particle]]\nspecies = \"{s}\"\nposition = {v3(x)}\n"
                 f"velocity = {v3(v)}\nomega = {v3(w)}\n\n")
    text += f"[time]\ndt = {dt!r}\nduration = {dt * steps!r}\n\n"
    text += "[output]\nfinal_state = true\nsnapshot_interval = 0.0\n"
    with open(os.path.join(OUT, name + ".toml"), "w") as f:
        f.write(text)


def wall_impact(name, theta_deg, gap, species="small", speed=1.0, omega=(30.0, -150.0, 60.0),
                contact=None, rolling=None, steps=2000, extra=""):
    R = RS if species == "small" else RL
    th = math.radians(theta_deg)
    twist = "oppose" if (rolling or {}).get("remove_twist") == "false" else "ignore"
    write(name, f"""Oblique impact of a spinning {species} sphere on a plane wall (same material):
{speed} m/s at {theta_deg} deg from the wall normal, initial gap {gap} m, gravity on.
omega has a twist component (z) that the rolling torque must {twist}. {extra}""",
          [(species, (0.0, 0.0, R + gap), (speed * math.sin(th), 0.0, -speed * math.cos(th)),
            omega)], walls=[floor()], contact=contact, rolling=rolling, steps=steps)


def pair_impact(name, sp_i, sp_j, theta_deg, v_i, v_j, w_i, w_j, gap=2.137e-5, phi_deg=30.0,
                g=(0.0, 0.0, 0.0), steps=2000, contact=None, rolling=None, extra=""):
    """Particle 0 moves along +x; particle 1 is offset by the impact parameter
    b = (R_i + R_j) sin(theta), split between y and z by phi."""
    Ri = RS if sp_i == "small" else RL
    Rj = RS if sp_j == "small" else RL
    s = Ri + Rj
    th, ph = math.radians(theta_deg), math.radians(phi_deg)
    b = s * math.sin(th)
    xj = (s * math.cos(th) + gap, b * math.cos(ph), b * math.sin(ph))
    write(name, f"""Oblique pair impact {sp_i}-{sp_j} with spin: impact angle {theta_deg} deg between the
relative velocity and the line of centres at contact, gap {gap} m along the approach. {extra}""",
          [(sp_i, (-0.004, 0.0, 0.01), v_i, w_i),
           (sp_j, (-0.004 + xj[0], xj[1], 0.01 + xj[2]), v_j, w_j)],
          g=g, steps=steps, contact=contact, rolling=rolling)


def main():
    os.makedirs(OUT, exist_ok=True)
    for old in os.listdir(OUT):
        if old.endswith(".toml"):
            os.remove(os.path.join(OUT, old))

    # --- wall impacts: 4 angles x 2 gaps (the gaps put the first touching step at different
    # fractions of a step: gap / (v_n dt) = 10.2 / 13.9 at 10 deg, 38.6 / 52.9 at 75 deg)
    for th in (10, 30, 50, 75):
        for tag, gap in (("a", 1.0e-5), ("b", 1.37e-5)):
            wall_impact(f"wall_{th:02d}{tag}", th, gap)
    wall_impact("wall_50_large", 50, 1.1e-5, species="large", omega=(-20.0, 60.0, 15.0))
    # --- variants of the 50 deg impact (and of 75 deg for the Coulomb normal force)
    wall_impact("wall_50_clamped_friction", 50, 1.0e-5, contact={"friction_normal": '"clamped"'},
                extra='friction_normal = "clamped".')
    wall_impact("wall_75_clamped_friction", 75, 1.0e-5, contact={"friction_normal": '"clamped"'},
                extra='friction_normal = "clamped" (gross sliding: mu max(F_n, 0) > mu F_cn in compression).')
    wall_impact("wall_50_root6", 50, 1.0e-5, contact={"damping_root": "6"}, extra="damping_root = 6.")
    wall_impact("wall_50_rolling_off", 50, 1.0e-5, rolling={"model": '"off"'},
                extra="Rolling friction off.")
    wall_impact("wall_50_rigid", 50, 1.0e-5, contact={"wall_material": '"rigid"'},
                extra='wall_material = "rigid" (E* = E/(1-nu^2), arm R - delta).')
    wall_impact("wall_50_no_clamp", 50, 1.0e-5, contact={"clamp_normal": "false"},
                extra="clamp_normal = false (attractive normal force allowed).")
    wall_impact("wall_50_no_clamp_clamped_friction", 50, 1.0e-5,
                contact={"clamp_normal": "false", "friction_normal": '"clamped"'},
                extra='clamp_normal = false with friction_normal = "clamped" (tensile F_n: no friction).')
    wall_impact("wall_30_undamped", 30, 1.0e-5,
                contact={"normal": '"hertz"', "ct": "0.0"}, extra='normal = "hertz", ct = 0.')
    # The engine supports rolling friction only with tangential friction, so this is normal only.
    wall_impact("wall_30_tangential_off", 30, 1.0e-5, contact={"tangential": '"off"'},
                rolling={"model": '"off"'}, extra='tangential = "off", rolling off (normal force only).')

    # --- the linear history spring (tangential = "linear"): sticks and reaches the Coulomb cap
    wall_impact("wall_30_linear", 30, 1.0e-5, contact={"tangential": '"linear"', "wall_arm": '"material"'},
                rolling={"normal_force": '"elastic"', "remove_twist": "true"},
                extra='tangential = "linear" (linear history spring, cap mu F_cn, history reset at the cap);\n'
                      'the other new keys written out at their defaults.')
    wall_impact("wall_50_linear", 50, 1.37e-5, contact={"tangential": '"linear"'},
                extra='tangential = "linear".')
    wall_impact("wall_75_linear_clamped_friction", 75, 1.0e-5,
                contact={"tangential": '"linear"', "friction_normal": '"clamped"'},
                extra='tangential = "linear" capped at mu max(F_n, 0) (friction_normal = "clamped").')
    wall_impact("wall_50_linear_no_clamp_clamped_friction", 50, 1.0e-5,
                contact={"tangential": '"linear"', "friction_normal": '"clamped"',
                         "clamp_normal": "false"},
                extra='tangential = "linear", friction_normal = "clamped", clamp_normal = false '
                      '(tensile F_n at the end: zero cap).')
    wall_impact("wall_50_linear_large_rescale", 50, 1.1e-5, species="large",
                omega=(-20.0, 60.0, 15.0),
                contact={"tangential": '"linear"', "rescale_history": "true"},
                extra='Large sphere, tangential = "linear", rescale_history = true.')
    # --- wall lever arm chosen independently of the wall material
    wall_impact("wall_50_arm_r_minus_delta", 50, 1.0e-5, omega=(200.0, -600.0, 60.0),
                contact={"wall_arm": '"r_minus_delta"'},
                extra='Same-material wall with wall_arm = "r_minus_delta"; large spin.')
    wall_impact("wall_50_rigid_arm_half", 50, 1.0e-5, omega=(200.0, -600.0, 60.0),
                contact={"wall_material": '"rigid"', "wall_arm": '"r_minus_half_delta"'},
                extra='Rigid wall with wall_arm = "r_minus_half_delta"; large spin.')
    wall_impact("wall_75_rigid_arm_half_linear", 75, 1.37e-5, omega=(200.0, -600.0, 60.0),
                contact={"wall_material": '"rigid"', "wall_arm": '"r_minus_half_delta"',
                         "tangential": '"linear"'},
                extra='Rigid wall, wall_arm = "r_minus_half_delta", tangential = "linear".')
    # --- rolling torque options
    wall_impact("wall_50_keep_twist", 50, 1.0e-5, omega=(30.0, -150.0, 400.0),
                rolling={"remove_twist": "false"},
                extra='rolling.remove_twist = false: the twist (z) spin is opposed too.')
    wall_impact("wall_50_rolling_clamped_no_clamp", 50, 1.0e-5, contact={"clamp_normal": "false"},
                rolling={"normal_force": '"clamped"'},
                extra='rolling.normal_force = "clamped" with clamp_normal = false: while the damped '
                      'contact separates F_n < 0 and the rolling torque vanishes although F_cn > 0.')
    wall_impact("wall_30_rolling_clamped", 30, 1.0e-5, rolling={"normal_force": '"clamped"'},
                extra='rolling.normal_force = "clamped" (clamp_normal = true: mu_r F_n, F_n >= 0).')

    # tilted plane, large sphere, gravity not along the wall normal
    nw = (0.3, -0.2, 1.0)
    ln = math.sqrt(sum(c * c for c in nw))
    nw_u = tuple(c / ln for c in nw)
    t1 = (1.0 / math.sqrt(1.09), 0.0, -0.3 / math.sqrt(1.09))          # a tangent direction
    th = math.radians(40.0)
    v = tuple(0.8 * (math.sin(th) * t1[k] - math.cos(th) * nw_u[k]) for k in range(3))
    x = tuple((RL + 1.2e-5) * nw_u[k] for k in range(3))
    write("wall_tilted_40", """Large sphere hitting a tilted plane (normal [0.3, -0.2, 1]) at 40 deg, 0.8 m/s,
with spin; gravity along -z, so not along the wall normal.""",
          [("large", x, v, (40.0, 25.0, -70.0))], walls=[floor("tilted", normal=nw)], steps=3000)

    # --- pair impacts with spin
    for th in (20, 50, 75):
        pair_impact(f"pair_ss_{th:02d}", "small", "small", th, (0.8, 0.0, 0.0), (-0.2, 0.0, 0.0),
                    (0.0, 50.0, 200.0), (80.0, -100.0, 0.0))
    for th in (20, 55):
        pair_impact(f"pair_sl_{th:02d}", "small", "large", th, (1.0, 0.0, 0.05), (0.0, 0.0, 0.0),
                    (-120.0, 0.0, 300.0), (0.0, 40.0, -20.0), g=(0.0, 0.0, -9.81))
    pair_impact("pair_ls_40_mean_diameter", "large", "small", 40, (0.5, 0.0, 0.0), (-0.5, 0.0, 0.0),
                (10.0, 20.0, 30.0), (-300.0, 100.0, 50.0),
                extra='Large sphere is id 0. pair_rule = "mean_diameter" is set in [contact.rolling].')
    # linear spring in pair impacts: an oblique one that sticks and slides, and a grazing one
    pair_impact("pair_ss_50_linear", "small", "small", 50, (0.8, 0.0, 0.0), (-0.2, 0.0, 0.0),
                (0.0, 50.0, 200.0), (80.0, -100.0, 0.0), contact={"tangential": '"linear"'},
                extra='tangential = "linear".')
    pair_impact("pair_sl_20_linear_clamped_friction", "small", "large", 20, (1.0, 0.0, 0.05),
                (0.0, 0.0, 0.0), (-120.0, 0.0, 300.0), (0.0, 40.0, -20.0), g=(0.0, 0.0, -9.81),
                contact={"tangential": '"linear"', "friction_normal": '"clamped"'},
                extra='tangential = "linear", friction_normal = "clamped".')
    # twist about the line of centres (close to x at 20 deg) with remove_twist = false
    pair_impact("pair_ss_20_keep_twist", "small", "small", 20, (0.8, 0.0, 0.0), (-0.2, 0.0, 0.0),
                (600.0, 50.0, 40.0), (-300.0, -100.0, 0.0), rolling={"remove_twist": "false"},
                extra='Large twist spins about the normal; rolling.remove_twist = false.')
    pair_impact("pair_sl_55_keep_twist_linear", "small", "large", 55, (1.0, 0.0, 0.05),
                (0.0, 0.0, 0.0), (500.0, 0.0, 300.0), (-100.0, 40.0, -20.0), g=(0.0, 0.0, -9.81),
                contact={"tangential": '"linear"'}, rolling={"remove_twist": "false"},
                extra='rolling.remove_twist = false with tangential = "linear".')
    pair_impact("pair_ss_50_rolling_clamped_no_clamp", "small", "small", 50, (0.8, 0.0, 0.0),
                (-0.2, 0.0, 0.0), (0.0, 50.0, 200.0), (80.0, -100.0, 0.0),
                contact={"clamp_normal": "false"}, rolling={"normal_force": '"clamped"'},
                extra='rolling.normal_force = "clamped", clamp_normal = false.')
    # the generic writer puts rolling defaults; patch pair_rule for that one deck
    path = os.path.join(OUT, "pair_ls_40_mean_diameter.toml")
    with open(path) as f:
        txt = f.read()
    with open(path, "w") as f:
        f.write(txt.replace('pair_rule = "reduced_diameter"', 'pair_rule = "mean_diameter"'))

    # --- normal that turns while the contact holds tangential history
    # (a) a small sphere landing off-centre on a large one resting on the floor and sliding
    # over it; (b) the same with rescale_history = true; (c) eccentric grazing collision with
    # large spins.
    a = math.radians(25.0)
    xl = (0.0, 0.0, RL + 1e-6)
    s = RL + RS + 2e-6
    xs = (xl[0] + s * math.sin(a), 0.0, xl[2] + s * math.cos(a))
    vt = (0.08 * math.cos(a), 0.0, -0.08 * math.sin(a))      # tangent to the large sphere
    for tag, resc in (("", "false"), ("_rescale", "true")):
        write(f"normal_turn_over{tag}", f"""A small sphere starting 25 deg off the top of a large sphere that rests on the floor,
moving tangentially at 0.08 m/s with spin, slides/rolls over it under gravity, so the contact
normal turns by tens of degrees while the contact holds tangential history.
rescale_history = {resc}.""",
              [("large", xl, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
               ("small", xs, vt, (0.0, 30.0, 5.0))],
              walls=[floor()], contact={"rescale_history": resc}, dt=2e-6, steps=10000)
    pair_impact("normal_turn_grazing", "small", "large", 80, (2.0, 0.0, 0.0), (-0.5, 0.0, 0.0),
                (0.0, -800.0, 1500.0), (0.0, 200.0, 0.0), gap=2.137e-5, phi_deg=0.0,
                contact={"rescale_history": "true"},
                extra="Eccentric grazing collision (80 deg) with large spins; rescale_history = true.")

    # --- rolling friction
    write("rolling_single", """A small sphere dropped from a 1 um gap, rolling at 3 mm/s (omega = v/R); rolling
friction (0.35 m/s^2) stops it within the run, so the rolling cap acts at the end.""",
          [("small", (0.0, 0.0, RS + 1e-6), (0.003, 0.0, 0.0), (0.0, 3.0, 0.0))],
          walls=[floor()], steps=12000)
    write("rolling_stack", """A small sphere resting on top of a large one that rests on the floor (gaps of 1 um),
both with small spins: the large sphere has 2 contacts, so N_roll = 2 matters for its wall
contact and for the pair; the spins are killed by the capped rolling torque.""",
          [("large", (0.0, 0.0, RL + 1e-6), (2e-5, 0.0, 0.0), (0.0, 0.008, 0.0)),
           ("small", (0.0, 0.0, 2 * RL + RS + 3e-6), (0.0, 1e-5, 0.0), (0.01, -0.03, 0.5))],
          walls=[floor()], steps=10000)
    write("rolling_groove", """A small sphere in the groove between two large spheres on the floor (1 um gaps
everywhere): the small sphere has 2 pair contacts, each large one a wall and a pair contact.
Capped rolling torque with N_roll = 2 on every contact.""",
          [("large", (-(RL + 5e-7), 0.0, RL + 1e-6), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
           ("large", ((RL + 5e-7), 0.0, RL + 1e-6), (0.0, 0.0, 0.0), (0.0, -0.002, 0.0)),
           ("small", (0.0, 1e-4, RL + 1e-6 + math.sqrt((RL + RS + 1e-6) ** 2 - (RL + 5e-7) ** 2)),
            (0.0, 0.0, 0.0), (0.003, 0.0, 0.0))],
          walls=[floor()], steps=10000)
    g6 = (9.81 * math.sin(math.radians(6.0)), 0.0, -9.81 * math.cos(math.radians(6.0)))
    write("rolling_corner", """A small sphere on the floor, 5 um from a vertical side wall, with gravity tilted by 6 deg
towards that wall: it rolls into the corner, bounces and settles there with two wall contacts
(summed in deck order) and N_roll = 2 on both.""",
          [("small", (0.003 - RS - 5e-6, 0.0, RS + 1e-6), (0.0, 0.0, 0.0), (0.0, 0.0, 0.5))],
          walls=[floor(), floor("side", point=(0.003, 0.0, 0.0), normal=(-1.0, 0.0, 0.0))],
          g=g6, steps=12000)

    # --- tangential loading and unloading under gravity
    write("tangential_reversal", """A small sphere dropped (1 um gap) with v_x = +5 mm/s and backspin omega_y = -20 rad/s:
it slides, sticks, the Mindlin spring loads and unloads, and v_x reverses (rigid theory:
final rolling speed (5 v - 2 R omega)/7 = -2.1 mm/s).""",
          [("small", (0.0, 0.0, RS + 1e-6), (0.005, 0.0, 0.0), (0.0, -20.0, 0.0))],
          walls=[floor()], steps=10000)
    write("tangential_small_slip", """A small sphere dropped (1 um gap) with a slip of 0.5 mm/s: the tangential spring loads
below the slip limit and oscillates (loading, unloading, reversal) while damped.""",
          [("small", (0.0, 0.0, RS + 1e-6), (0.0005, 0.0, 0.0), (0.0, 0.0, 0.0))],
          walls=[floor()], steps=5000)
    for deg in (2, 6):
        gg = 9.81
        g = (gg * math.sin(math.radians(deg)), 0.0, -gg * math.cos(math.radians(deg)))
        write(f"incline_{deg}deg", f"""A small sphere released (1 um gap) on a floor with gravity tilted by {deg} deg (an
incline; critical angle atan(mu_r/R) = 2.86 deg): {'held by the capped rolling torque' if deg < 3 else 'rolls'}.""",
              [("small", (0.0, 0.0, RS + 1e-6), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))],
              walls=[floor()], g=g, steps=10000)


if __name__ == "__main__":
    main()
