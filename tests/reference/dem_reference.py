#!/usr/bin/python3
"""Independent reference implementation of the segdem contact law and integrator.

Written from the documents only (no C++ source was read):
  /work/shared/physics.md        sections 1.1, 1.2, 1.4, 1.5, 1.6, 1.8 and 8 (8 overrides)
  ARCHITECTURE.md                "Integrator and which velocity the contact law sees",
                                 "Contact law (physics.md 1, every open choice)", "Walls",
                                 "One step", "Determinism" (summation order)
  docs/deck-reference.md         the deck format and its defaults

Usage:
  /usr/bin/python3 dem_reference.py DECK.toml [--steps N] --out TRACE.csv [--every K]
                   [--contacts CONTACTS.csv] [--stats]

Output CSV: step,time,id,x,y,z,vx,vy,vz,wx,wy,wz, one row per particle (ascending id) at
step 0 and after every K-th step; v and omega are the full-step values at the end of the step.

INTERPRETATION CHOICES (where the documents leave something open; see README.md as well)
 I1  Pair orientation: i = lower id, j = higher id; n = (x_j - x_i)/|x_j - x_i|; force on j is
     the exact negation of the force on i (ARCHITECTURE "Determinism").
 I2  Contact arm R' is used both for the contact-point velocity u and for the torque r x F_t:
     pairs R' = R - delta/2 for both spheres; walls R' = R - delta/2 ("same" material) or
     R - delta ("rigid"), ARCHITECTURE table. The rolling torque is a pure torque (no arm).
 I3  I_eff = I_i I_j / (I_i + I_j) for a pair (physics.md 1.5: (1/I_i + 1/I_j)^-1), I_i for a wall.
 I4  N_roll = max(1, c_i, c_j) for a pair and max(1, c_i) for a wall contact, where c_p is the
     number of touching contacts of particle p (pairs + walls, i.e. the "coordination" of
     docs/reading-output.md) in the PREVIOUS force pass. The max(1, .) guards a contact whose
     particles had no contact in the previous pass (the documents do not say; 0 would divide
     by zero). The prime pass has no previous pass: all counts are 0 there -> N_roll = 1; the
     counts of the prime pass are the "previous pass" of step 1.
 I5  New contact: stored history is zero, so its first pass gives delta_t = u_t dt
     (physics.md 1.8 with delta_t_old = 0). History is deleted as soon as delta_n <= 0.
 I6  Prime pass (forces before the first step): forces at x(0) with v(0), omega(0); every
     tangential history it writes is reset to zero afterwards; its forces feed the first
     half-kick and its contact counts feed N_roll of step 1.
 I7  Sliding test, friction_normal = "elastic": slide iff |delta_t| >= delta_t,max (>=).
     Sliding force -mu F_cn t_hat, history truncated to delta_t,max t_hat, no damping.
 I8  friction_normal = "clamped": N = max(F_n, 0) with F_n the total normal force after the
     optional clamp. Slide iff |delta_t| >= delta_t,max OR mu F_cn (1 - (1 - x)^1.5) >= mu N.
     Sliding force -mu N t_hat (so it may exceed mu F_cn while F_n > F_cn in compression);
     history truncated to x_eq delta_t,max with x_eq = 1 - (1 - N/F_cn)^(2/3) if N < F_cn,
     else x_eq = 1. The safety clip is at mu N. Spring, damping, delta_t,max and rolling use F_cn.
 I9  Safety clip only in the elastic branch: if |F_ct + F_dt| > mu N, rescale to mu N.
 I10 Zero-length vectors: t_hat = 0 when delta_t = 0; no rolling torque when |w_t| = 0
     (strictly). mu = 0 gives delta_t,max = 0: no tangential force and zero history.
 I11 Tangential damping uses u_t (the half-step slip velocity at the contact), coefficient
     c_t 2 sqrt(m* k_t), k_t = (3/2) mu F_cn sqrt(1 - x) / delta_t,max (physics.md 1.4).
 I12 Walls: fixed (zero velocity, omega_j = 0), R* = R_i, m* = m_i; "same" material:
     E* = E/(2(1-nu^2)), G* = G/(2(2-nu)); "rigid": E* = E/(1-nu^2), G* = G/(2-nu).
     Plane: h = (x - p).n_w, delta = R - h (one-sided face: a centre behind the face still
     gives delta = R - h), contact normal n = -n_w (centre -> wall). For a plane limited to an
     annulus, face contacts need the centre's projection inside [inner, outer]; a contact with
     the rim edge is not specified by the documents and this program stops (exit 3) if one occurs.
 I13 General pair materials: 1/E* = sum (1-nu^2)/E, 1/G* = sum (2-nu)/G, G = E/(2(1+nu));
     delta_t,max = mu E*/(4 G*) delta_n (ARCHITECTURE table).
 I14 Rolling length: pairs coefficient_pp * 4R* ("reduced_diameter") or coefficient_pp *
     (d_i + d_j)/2 ("mean_diameter"); walls coefficient_pw * d_i.
 I15 Summation per particle: pair contacts in ascending partner id, then walls in deck order,
     then gravity m g (ARCHITECTURE "Determinism"); all sums start from +0.
 I16 normal = "hertz": no normal damping (cn ignored). tangential = "off": no tangential force,
     no history; rolling still uses F_cn.
 I17 Particle ids: the [[particle]] entries in deck order, 0, 1, 2, ... (the deck reference only
     says new particles are numbered on from the largest [init] id + 1; with no [init] the
     explicit particles are taken to start at 0).
 I18 time = step * dt. A centre leaving the domain box [lo, hi) stops the run (exit 3), as the
     engine's loss check would; [run], [neighbor], [output], [checkpoint], [balance] are
     accepted and ignored (they do not change the physics); [feed], [pack], [init], cone and
     cylinder walls and dt = "auto" are refused (exit 2).
 I19 contact.wall_arm: "material" = R - delta/2 for wall_material "same", R - delta for
     "rigid" (as before); "r_minus_delta" / "r_minus_half_delta" for any wall. The same arm in
     u and in the torque.
 I20 tangential = "linear": history bookkeeping as for Mindlin (project onto the tangent plane,
     optionally rescale, add u_t dt), F_t = -k_t delta_t - 2 c_t sqrt(m* k_t) u_t with
     k_t = 8 G* sqrt(R* delta_n); if |F_t| > mu N (strict; N = F_cn or max(F_n, 0) by
     friction_normal) F_t is scaled to mu N and delta_t = -(F_t + 2 c_t sqrt(m* k_t) u_t)/k_t.
     No delta_t,max, no separate safety clip. mu = 0 or N = 0: F_t = 0 and delta_t =
     -gamma_t u_t / k_t (the formula taken literally).
 I21 contact.rolling.remove_twist = false: w = omega_i - omega_j whole (direction and the
     magnitude in the cap); normal_force = "clamped": mu_r max(F_n, 0) with F_n after the
     optional clamp_normal (so with clamp_normal = false a tensile F_n gives no rolling torque).

--contacts FILE writes one row per touching contact per force pass (step 0 = the prime pass):
step, i, partner (pJ or wK), delta, F_cn, F_n (after the clamp), x = |delta_t|/delta_t,max,
branch (stick / stick_clipped / slide / frictionless / none), force on i, torque on i, torque
on j (tangential = "linear": x = |F_t|/(mu N) before the cap, "slide" = capped). --stats prints
how often each branch was taken.
"""

import argparse
import math
import sys
import tomllib


class DeckError(Exception):
    pass


# ----------------------------------------------------------------------------- vectors
def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(s, a):
    return (s * a[0], s * a[1], s * a[2])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a):
    return math.sqrt(dot(a, a))


ZERO = (0.0, 0.0, 0.0)


# ----------------------------------------------------------------------------- deck
SECTIONS = {
    "run": {"name", "seed"},
    "domain": {"lo", "hi"},
    "gravity": {"g"},
    "species": {"name", "diameter", "density", "youngs_modulus", "poisson_ratio", "feed_fraction"},
    "contact": {"normal", "cn", "damping_root", "clamp_normal", "tangential", "ct", "mu_pp",
                "mu_pw", "rescale_history", "friction_normal", "wall_material", "wall_arm",
                "rolling"},
    "contact.rolling": {"model", "coefficient_pp", "coefficient_pw", "pair_rule", "normal_force",
                        "remove_twist"},
    "wall": {"name", "type", "point", "normal", "inner_radius", "outer_radius"},
    "particle": {"species", "position", "velocity", "omega", "allow_overlap"},
    "time": {"dt", "rayleigh_fraction", "duration", "allow_large_dt"},
    # sections that do not change the physics (docs: results do not depend on them): accepted
    "neighbor": {"skin", "cell_size"},
    "output": {"progress_interval", "final_state", "snapshot_interval", "snapshot_forces"},
    "checkpoint": {"interval", "wall_interval"},
    "balance": {"method", "threshold", "check_every", "min_interval", "cost_check"},
}
REFUSED = {"feed", "pack", "init"}


def check_keys(table, where, allowed):
    if not isinstance(table, dict):
        raise DeckError(f"{where}: expected a table")
    for k in table:
        if k not in allowed:
            raise DeckError(f"unknown or unsupported key '{where}.{k}'")


def num(table, key, where, default=None, lo=None, hi=None, lo_open=False, hi_open=False):
    if key not in table:
        if default is None:
            raise DeckError(f"{where}: missing required key '{key}'")
        return float(default)
    v = table[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise DeckError(f"{where}.{key} = {v!r}: expected a number")
    v = float(v)
    if not math.isfinite(v):
        raise DeckError(f"{where}.{key} = {v!r}: expected a finite number")
    if lo is not None and (v < lo or (lo_open and v == lo)):
        raise DeckError(f"{where}.{key} = {v!r}: out of range")
    if hi is not None and (v > hi or (hi_open and v == hi)):
        raise DeckError(f"{where}.{key} = {v!r}: out of range")
    return v


def vec(table, key, where, default=None):
    if key not in table:
        if default is None:
            raise DeckError(f"{where}: missing required key '{key}'")
        return tuple(float(c) for c in default)
    v = table[key]
    if not isinstance(v, list) or len(v) != 3 or any(
            isinstance(c, bool) or not isinstance(c, (int, float)) for c in v):
        raise DeckError(f"{where}.{key} = {v!r}: expected a vector of three numbers")
    v = tuple(float(c) for c in v)
    if not all(math.isfinite(c) for c in v):
        raise DeckError(f"{where}.{key} = {v!r}: expected finite numbers")
    return v


def choice(table, key, where, options, default):
    v = table.get(key, default)
    if v not in options or isinstance(v, bool):
        raise DeckError(f"{where}.{key} = {v!r}: expected one of {options}")
    return v


def boolean(table, key, where, default):
    v = table.get(key, default)
    if not isinstance(v, bool):
        raise DeckError(f"{where}.{key} = {v!r}: expected true or false")
    return v


class Species:
    def __init__(self, t, k):
        where = f"species[{k}]"
        check_keys(t, where, SECTIONS["species"])
        if not isinstance(t.get("name"), str) or not t["name"]:
            raise DeckError(f"{where}.name: required non-empty string")
        self.name = t["name"]
        self.d = num(t, "diameter", where, lo=0.0, lo_open=True)
        self.rho = num(t, "density", where, lo=0.0, lo_open=True)
        self.E = num(t, "youngs_modulus", where, lo=0.0, lo_open=True)
        self.nu = num(t, "poisson_ratio", where, lo=0.0, hi=0.5, hi_open=True)
        self.feed_fraction = num(t, "feed_fraction", where, lo=0.0, hi=1.0)
        self.R = self.d / 2.0
        self.G = self.E / (2.0 * (1.0 + self.nu))
        self.m = self.rho * (4.0 / 3.0) * math.pi * self.R ** 3
        self.I = 0.4 * self.m * self.R * self.R
        self.t_rayleigh = math.pi * self.R * math.sqrt(self.rho / self.G) / (0.1631 * self.nu + 0.8766)


class Wall:
    def __init__(self, t, k):
        where = f"wall[{k}]"
        if t.get("type") != "plane":
            raise DeckError(f"{where}.type = {t.get('type')!r}: only plane walls are supported "
                            "by the reference")
        check_keys(t, where, SECTIONS["wall"])
        self.name = t.get("name", f"wall{k}")
        self.point = vec(t, "point", where)
        nrm = vec(t, "normal", where)
        ln = norm(nrm)
        if ln == 0.0:
            raise DeckError(f"{where}.normal: must be non-zero")
        self.normal = scale(1.0 / ln, nrm)
        self.inner = num(t, "inner_radius", where, default=0.0, lo=0.0)
        if t.get("outer_radius") == math.inf:
            self.outer = math.inf
        else:
            self.outer = num(t, "outer_radius", where, default=math.inf)
        if not self.outer > self.inner:
            raise DeckError(f"{where}.outer_radius: must exceed inner_radius")
        self.annulus = self.inner > 0.0 or self.outer != math.inf


class Scene:
    def __init__(self, deck):
        for sec in deck:
            if sec in REFUSED:
                raise DeckError(f"section [{sec}] is not supported by the reference")
            if sec not in SECTIONS:
                raise DeckError(f"unknown section or top-level key '{sec}'")
        for sec in ("domain", "time", "species"):
            if sec not in deck:
                raise DeckError(f"missing required section [{sec}]")
        for sec in ("run", "domain", "gravity", "contact", "time", "neighbor", "output",
                    "checkpoint", "balance"):
            if sec in deck:
                check_keys(deck[sec], sec, SECTIONS[sec])
        dom = deck["domain"]
        self.lo = vec(dom, "lo", "domain")
        self.hi = vec(dom, "hi", "domain")
        if not all(h > l for h, l in zip(self.hi, self.lo)):
            raise DeckError("domain: hi > lo required in every component")
        self.g = vec(deck.get("gravity", {}), "g", "gravity", default=(0.0, 0.0, -9.81))

        sp = deck["species"]
        if not isinstance(sp, list) or not 1 <= len(sp) <= 8:
            raise DeckError("[[species]]: 1 to 8 tables required")
        self.species = [Species(t, k) for k, t in enumerate(sp)]
        names = [s.name for s in self.species]
        if len(set(names)) != len(names):
            raise DeckError("species names must be unique")
        if abs(sum(s.feed_fraction for s in self.species) - 1.0) > 1e-9:
            raise DeckError("species feed_fraction must sum to 1")

        c = deck.get("contact", {})
        self.normal = choice(c, "normal", "contact", ("hertz_damped", "hertz"), "hertz_damped")
        self.cn = num(c, "cn", "contact", default=0.3, lo=0.0, hi=1.0)
        root = c.get("damping_root", 8)
        if isinstance(root, bool) or root not in (6, 8):
            raise DeckError(f"contact.damping_root = {root!r}: expected 8 or 6")
        self.damping_root = float(root)
        self.clamp_normal = boolean(c, "clamp_normal", "contact", True)
        self.tangential = choice(c, "tangential", "contact", ("mindlin", "linear", "off"),
                                 "mindlin")
        self.ct = num(c, "ct", "contact", default=0.3, lo=0.0, hi=1.0)
        self.mu_pp = num(c, "mu_pp", "contact", default=0.6, lo=0.0, hi=2.0)
        self.mu_pw = num(c, "mu_pw", "contact", default=0.6, lo=0.0, hi=2.0)
        self.rescale_history = boolean(c, "rescale_history", "contact", False)
        self.friction_normal = choice(c, "friction_normal", "contact", ("elastic", "clamped"),
                                      "elastic")
        self.wall_material = choice(c, "wall_material", "contact", ("same", "rigid"), "same")
        self.wall_arm = choice(c, "wall_arm", "contact",
                               ("material", "r_minus_delta", "r_minus_half_delta"), "material")
        # I19: the wall arm is R - delta/2 or R - delta; "material" picks it by wall_material
        if self.wall_arm == "material":
            self.wall_arm_half = self.wall_material == "same"
        else:
            self.wall_arm_half = self.wall_arm == "r_minus_half_delta"
        r = c.get("rolling", {})
        check_keys(r, "contact.rolling", SECTIONS["contact.rolling"])
        self.rolling = choice(r, "model", "contact.rolling", ("constant_torque", "off"),
                              "constant_torque")
        self.coef_pp = num(r, "coefficient_pp", "contact.rolling", default=0.025, lo=0.0, hi=0.5)
        self.coef_pw = num(r, "coefficient_pw", "contact.rolling", default=0.025, lo=0.0, hi=0.5)
        self.pair_rule = choice(r, "pair_rule", "contact.rolling",
                                ("reduced_diameter", "mean_diameter"), "reduced_diameter")
        self.rolling_normal = choice(r, "normal_force", "contact.rolling", ("elastic", "clamped"),
                                     "elastic")
        self.remove_twist = boolean(r, "remove_twist", "contact.rolling", True)

        walls = deck.get("wall", [])
        if not isinstance(walls, list):
            raise DeckError("[[wall]] must be an array of tables")
        self.walls = [Wall(t, k) for k, t in enumerate(walls)]
        if len({w.name for w in self.walls}) != len(self.walls):
            raise DeckError("wall names must be unique")

        t = deck["time"]
        if t.get("dt", "auto") == "auto":
            raise DeckError('time.dt = "auto" is not supported by the reference: give a number')
        self.dt = num(t, "dt", "time", lo=0.0, lo_open=True)
        self.duration = num(t, "duration", "time", lo=0.0, lo_open=True)
        allow_large = boolean(t, "allow_large_dt", "time", False)
        t_r = min(s.t_rayleigh for s in self.species)
        if self.dt > 0.5 * t_r and not allow_large:
            raise DeckError(f"time.dt = {self.dt}: above 0.5 t_R(min) = {0.5 * t_r}")

        parts = deck.get("particle", [])
        if not isinstance(parts, list):
            raise DeckError("[[particle]] must be an array of tables")
        self.p_species, self.x0, self.v0, self.w0 = [], [], [], []
        for k, p in enumerate(parts):
            where = f"particle[{k}]"
            check_keys(p, where, SECTIONS["particle"])
            if p.get("species") not in names:
                raise DeckError(f"{where}.species = {p.get('species')!r}: no such species")
            s = names.index(p["species"])
            x = vec(p, "position", where)
            R = self.species[s].R
            if not all(l <= xc - R and xc + R <= h for xc, l, h in zip(x, self.lo, self.hi)):
                raise DeckError(f"{where}.position: the sphere must lie inside the domain")
            allow = boolean(p, "allow_overlap", where, False)
            for q in range(k):
                dq = norm(sub(x, self.x0[q]))
                if dq == 0.0 or (not allow and dq < R + self.species[self.p_species[q]].R):
                    raise DeckError(f"{where}: overlaps particle[{q}]")
            self.p_species.append(s)
            self.x0.append(x)
            self.v0.append(vec(p, "velocity", where, default=ZERO))
            self.w0.append(vec(p, "omega", where, default=ZERO))


def load_scene(path=None, text=None):
    try:
        if text is None:
            with open(path, "rb") as f:
                deck = tomllib.load(f)
        else:
            deck = tomllib.loads(text)
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise DeckError(f"cannot read deck: {e}")
    return Scene(deck)


# ----------------------------------------------------------------------------- pair constants
class PairConst:
    """Constants of one contact type: E*, G*, R*, m*, mu, mu_r, I_eff."""

    def __init__(self, Estar, Gstar, Rstar, mstar, mu, mu_r, Ieff):
        self.Estar, self.Gstar, self.Rstar, self.mstar = Estar, Gstar, Rstar, mstar
        self.mu, self.mu_r, self.Ieff = mu, mu_r, Ieff
        self.sqrtR = math.sqrt(Rstar)
        self.slip_ratio = mu * Estar / (4.0 * Gstar)          # delta_t,max / delta_n


def pair_constants(sc, a, b):
    A, B = sc.species[a], sc.species[b]
    Estar = 1.0 / ((1.0 - A.nu ** 2) / A.E + (1.0 - B.nu ** 2) / B.E)
    Gstar = 1.0 / ((2.0 - A.nu) / A.G + (2.0 - B.nu) / B.G)
    Rstar = A.R * B.R / (A.R + B.R)
    mstar = A.m * B.m / (A.m + B.m)
    d_roll = 4.0 * Rstar if sc.pair_rule == "reduced_diameter" else 0.5 * (A.d + B.d)
    Ieff = A.I * B.I / (A.I + B.I)
    return PairConst(Estar, Gstar, Rstar, mstar, sc.mu_pp, sc.coef_pp * d_roll, Ieff)


def wall_constants(sc, a):
    A = sc.species[a]
    if sc.wall_material == "same":
        Estar = A.E / (2.0 * (1.0 - A.nu ** 2))
        Gstar = A.G / (2.0 * (2.0 - A.nu))
    else:
        Estar = A.E / (1.0 - A.nu ** 2)
        Gstar = A.G / (2.0 - A.nu)
    return PairConst(Estar, Gstar, A.R, A.m, sc.mu_pw, sc.coef_pw * A.d, A.I)


# ----------------------------------------------------------------------------- contact law
def advance_history(hist, n, u_t, dt, rescale):
    """History bookkeeping of both history springs (physics.md 1.4 rule 1): project the stored
    displacement onto the tangent plane, optionally rescale it to its old length, add u_t dt."""
    h = hist if hist is not None else ZERO
    hp = sub(h, scale(dot(h, n), n))
    if rescale:
        l_old, l_new = norm(h), norm(hp)
        if l_new > 0.0:
            hp = scale(l_old / l_new, hp)
    return add(hp, scale(dt, u_t))


def contact_law(sc, c, n, delta, u, w_rel, hist, nroll, stats):
    """One contact, physics.md 1.8 with the ARCHITECTURE choices.

    n: unit normal from i to j (or from the particle centre to the wall), delta > 0,
    u: velocity of i relative to j at the contact point (half-step velocities),
    w_rel: omega_i - omega_j, hist: stored delta_t (tuple) or None for a new contact.
    Returns (F_n_vec, F_t, M_roll, new_hist, info) -- all acting on i.
    """
    dt = sc.dt
    u_n = dot(u, n)
    Fcn = (4.0 / 3.0) * c.Estar * c.sqrtR * delta * math.sqrt(delta)
    if sc.normal == "hertz_damped":
        Fdn = sc.cn * math.sqrt(sc.damping_root * c.mstar * c.Estar * math.sqrt(c.Rstar * delta)) * u_n
    else:
        Fdn = 0.0
    Fn = Fcn + Fdn
    if sc.clamp_normal and Fn < 0.0:
        Fn = 0.0
        stats["normal_clamped"] += 1
    Fn_vec = scale(-Fn, n)
    info = {"Fcn": Fcn, "Fn": Fn, "x": 0.0, "branch": "none"}

    # tangential (Mindlin with slip cap)
    Ft = ZERO
    new_hist = None
    if sc.tangential == "mindlin":
        u_t = sub(u, scale(u_n, n))
        dlt = advance_history(hist, n, u_t, dt, sc.rescale_history)
        N = Fcn if sc.friction_normal == "elastic" else max(Fn, 0.0)
        mu = c.mu
        dmax = c.slip_ratio * delta
        if dmax <= 0.0:                       # mu = 0: frictionless
            dlt = ZERO
            info["branch"] = "frictionless"
        else:
            L = norm(dlt)
            x = L / dmax
            t_hat = scale(1.0 / L, dlt) if L > 0.0 else ZERO
            if sc.friction_normal == "elastic":
                slide = x >= 1.0
            else:
                spring = mu * Fcn * (1.0 - (1.0 - x) ** 1.5) if x < 1.0 else mu * Fcn
                slide = x >= 1.0 or spring >= mu * N
            if slide:
                if x < 1.0:
                    stats["slide_force_test"] += 1
                Ft = scale(-mu * N, t_hat)
                if sc.friction_normal == "elastic" or N >= Fcn:
                    x_eq = 1.0
                else:
                    x_eq = 1.0 - (1.0 - N / Fcn) ** (2.0 / 3.0)
                    stats["slide_truncated_below_max"] += 1
                dlt = scale(x_eq * dmax, t_hat)
                info["branch"] = "slide"
                stats["slide"] += 1
            else:
                Fs = scale(-mu * Fcn * (1.0 - (1.0 - x) ** 1.5), t_hat)
                kt = 1.5 * mu * Fcn * math.sqrt(1.0 - x) / dmax
                Fd = scale(-sc.ct * 2.0 * math.sqrt(c.mstar * kt), u_t)
                Ft = add(Fs, Fd)
                lt = norm(Ft)
                info["branch"] = "stick"
                stats["stick"] += 1
                if lt > mu * N:
                    Ft = scale(mu * N / lt, Ft)
                    info["branch"] = "stick_clipped"
                    stats["safety_clip"] += 1
            info["x"] = x
        new_hist = dlt
    elif sc.tangential == "linear":
        # I20: linear history spring (deck reference, ARCHITECTURE table): the same history
        # bookkeeping as Mindlin (project, optionally rescale, add u_t dt), then
        # F_t = -k_t delta_t - gamma_t u_t, k_t = 8 G* sqrt(R* delta), gamma_t = 2 c_t sqrt(m* k_t);
        # if |F_t| > mu N: F_t <- mu N F_t/|F_t| and delta_t <- -(F_t + gamma_t u_t)/k_t.
        u_t = sub(u, scale(u_n, n))
        dlt = advance_history(hist, n, u_t, dt, sc.rescale_history)
        N = Fcn if sc.friction_normal == "elastic" else max(Fn, 0.0)
        kt = 8.0 * c.Gstar * math.sqrt(c.Rstar * delta)
        gt = sc.ct * 2.0 * math.sqrt(c.mstar * kt)
        Ft = sub(scale(-kt, dlt), scale(gt, u_t))
        lt = norm(Ft)
        cap = c.mu * N
        info["x"] = lt / cap if cap > 0.0 else math.inf
        if lt > cap:
            Ft = scale(cap / lt, Ft)
            dlt = scale(-1.0 / kt, add(Ft, scale(gt, u_t)))
            info["branch"] = "slide"
            stats["slide"] += 1
        else:
            info["branch"] = "stick"
            stats["stick"] += 1
        new_hist = dlt

    # rolling friction, constant torque with the one-step cap
    M = ZERO
    if sc.rolling == "constant_torque":
        # I21: remove_twist = false keeps the whole omega_i - omega_j; normal_force = "clamped"
        # uses max(F_n, 0) (after the optional clamp) instead of F_cn
        w_t = sub(w_rel, scale(dot(w_rel, n), n)) if sc.remove_twist else w_rel
        lw = norm(w_t)
        if lw > 0.0:
            m_full = c.mu_r * (Fcn if sc.rolling_normal == "elastic" else max(Fn, 0.0))
            m_cap = lw * c.Ieff / (dt * nroll)
            if m_cap < m_full:
                stats["rolling_capped"] += 1
                if nroll > 1:
                    stats["rolling_capped_nroll_gt1"] += 1
            else:
                stats["rolling_full"] += 1
            M = scale(-min(m_full, m_cap) / lw, w_t)
    return Fn_vec, Ft, M, new_hist, info


# ----------------------------------------------------------------------------- simulation
class Simulation:
    def __init__(self, sc):
        self.sc = sc
        self.N = len(sc.x0)
        self.x = list(sc.x0)
        self.v = list(sc.v0)
        self.w = list(sc.w0)
        sp = [sc.species[s] for s in sc.p_species]
        self.R = [s.R for s in sp]
        self.m = [s.m for s in sp]
        self.I = [s.I for s in sp]
        ns = len(sc.species)
        self.pc = {(a, b): pair_constants(sc, a, b) for a in range(ns) for b in range(ns)}
        self.wc = {a: wall_constants(sc, a) for a in range(ns)}
        self.hist = {}                  # (i, j) or ('w', i, k) -> delta_t
        self.counts = [0] * self.N      # contacts per particle in the previous force pass
        self.f = [ZERO] * self.N
        self.t = [ZERO] * self.N
        self.step_no = 0
        self.primed = False
        self.stats = {k: 0 for k in ("stick", "slide", "safety_clip", "normal_clamped",
                                     "rolling_full", "rolling_capped", "rolling_capped_nroll_gt1",
                                     "slide_force_test", "slide_truncated_below_max",
                                     "pair_contact_steps",
                                     "wall_contact_steps")}
        self.contact_rows = []          # filled when record_contacts is set
        self.record_contacts = False

    def force_pass(self):
        sc, N = self.sc, self.N
        new_hist, counts = {}, [0] * N
        pair_rec = {}   # (i, j) -> (F_i, T_i, T_j)
        wall_rec = {}   # (i, k) -> (F_i, T_i)
        for i in range(N):
            for j in range(i + 1, N):
                d = sub(self.x[j], self.x[i])
                dist = norm(d)
                delta = self.R[i] + self.R[j] - dist
                if delta <= 0.0:
                    continue
                if dist == 0.0:
                    sys.exit(f"error: particles {i} and {j} coincide (no contact normal)")
                n = scale(1.0 / dist, d)
                ai = self.R[i] - 0.5 * delta
                aj = self.R[j] - 0.5 * delta
                u = add(sub(self.v[i], self.v[j]),
                        cross(add(scale(ai, self.w[i]), scale(aj, self.w[j])), n))
                c = self.pc[(sc.p_species[i], sc.p_species[j])]
                nroll = max(1, self.counts[i], self.counts[j])
                Fn, Ft, M, h, info = contact_law(sc, c, n, delta, u, sub(self.w[i], self.w[j]),
                                                 self.hist.get((i, j)), nroll, self.stats)
                if h is not None:
                    new_hist[(i, j)] = h
                counts[i] += 1
                counts[j] += 1
                self.stats["pair_contact_steps"] += 1
                F = add(Fn, Ft)
                Ti = add(cross(scale(ai, n), Ft), M)
                Tj = sub(cross(scale(-aj, n), scale(-1.0, Ft)), M)
                pair_rec[(i, j)] = (F, Ti, Tj)
                if self.record_contacts:
                    self.contact_rows.append((self.step_no, i, f"p{j}", delta, info, F, Ti, Tj))
        for i in range(N):
            for k, wall in enumerate(sc.walls):
                rel = sub(self.x[i], wall.point)
                hgt = dot(rel, wall.normal)
                delta = self.R[i] - hgt
                if delta <= 0.0:
                    continue
                if wall.annulus:
                    q = sub(rel, scale(hgt, wall.normal))
                    rq = norm(q)
                    if not (wall.inner <= rq <= wall.outer):
                        rim = wall.inner if rq < wall.inner else wall.outer
                        if math.hypot(rq - rim, hgt) < self.R[i]:
                            sys.stderr.write(f"error: particle {i} touches the rim of annulus "
                                             f"wall '{wall.name}' at step {self.step_no}: rim "
                                             "contacts are not specified by the documents\n")
                            sys.exit(3)
                        continue
                n = scale(-1.0, wall.normal)
                ai = self.R[i] - (0.5 * delta if sc.wall_arm_half else delta)
                u = add(self.v[i], cross(scale(ai, self.w[i]), n))
                c = self.wc[sc.p_species[i]]
                nroll = max(1, self.counts[i])
                Fn, Ft, M, h, info = contact_law(sc, c, n, delta, u, self.w[i],
                                                 self.hist.get(("w", i, k)), nroll, self.stats)
                if h is not None:
                    new_hist[("w", i, k)] = h
                counts[i] += 1
                self.stats["wall_contact_steps"] += 1
                F = add(Fn, Ft)
                Ti = add(cross(scale(ai, n), Ft), M)
                wall_rec[(i, k)] = (F, Ti)
                if self.record_contacts:
                    self.contact_rows.append((self.step_no, i, f"w{k}", delta, info, F, Ti, ZERO))
        # gather: partners in ascending id, then walls in deck order, then gravity
        for p in range(N):
            f, t = ZERO, ZERO
            for q in range(N):
                if q < p and (q, p) in pair_rec:
                    F, Ti, Tj = pair_rec[(q, p)]
                    f = add(f, scale(-1.0, F))
                    t = add(t, Tj)
                elif q > p and (p, q) in pair_rec:
                    F, Ti, Tj = pair_rec[(p, q)]
                    f = add(f, F)
                    t = add(t, Ti)
            for k in range(len(sc.walls)):
                if (p, k) in wall_rec:
                    F, Ti = wall_rec[(p, k)]
                    f = add(f, F)
                    t = add(t, Ti)
            f = add(f, scale(self.m[p], sc.g))
            self.f[p], self.t[p] = f, t
        self.hist = new_hist
        self.counts = counts

    def prime(self):
        """Forces of the initial state; the history it writes is zeroed again (I6)."""
        self.force_pass()
        self.hist = {k: ZERO for k in self.hist}
        self.primed = True

    def step(self):
        if not self.primed:
            self.prime()
        dt, h = self.sc.dt, 0.5 * self.sc.dt
        for p in range(self.N):
            self.v[p] = add(self.v[p], scale(h / self.m[p], self.f[p]))
            self.w[p] = add(self.w[p], scale(h / self.I[p], self.t[p]))
            self.x[p] = add(self.x[p], scale(dt, self.v[p]))
        self.step_no += 1
        self.force_pass()
        for p in range(self.N):
            self.v[p] = add(self.v[p], scale(h / self.m[p], self.f[p]))
            self.w[p] = add(self.w[p], scale(h / self.I[p], self.t[p]))
            if not all(l <= xc < hi for xc, l, hi in zip(self.x[p], self.sc.lo, self.sc.hi)):
                sys.stderr.write(f"error: particle {p} left the domain at step {self.step_no}\n")
                sys.exit(3)

    def rows(self):
        t = self.step_no * self.sc.dt
        for p in range(self.N):
            yield (self.step_no, t, p) + self.x[p] + self.v[p] + self.w[p]

    def kinetic_energy(self):
        return sum(0.5 * self.m[p] * dot(self.v[p], self.v[p]) +
                   0.5 * self.I[p] * dot(self.w[p], self.w[p]) for p in range(self.N))


def fmt(v):
    return repr(v) if isinstance(v, float) else str(v)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("deck")
    ap.add_argument("--steps", type=int, default=None,
                    help="number of steps (default: round(duration / dt))")
    ap.add_argument("--out", required=True)
    ap.add_argument("--every", type=int, default=1)
    ap.add_argument("--contacts", default=None,
                    help="also write one row per touching contact per step")
    ap.add_argument("--stats", action="store_true", help="print branch counts to stderr")
    a = ap.parse_args(argv)
    try:
        sc = load_scene(a.deck)
    except DeckError as e:
        sys.stderr.write(f"error: {a.deck}: {e}\n")
        return 2
    if a.every < 1:
        sys.stderr.write("error: --every must be >= 1\n")
        return 2
    steps = a.steps if a.steps is not None else int(round(sc.duration / sc.dt))
    if steps < 0:
        sys.stderr.write("error: --steps must be >= 0\n")
        return 2
    sim = Simulation(sc)
    sim.record_contacts = a.contacts is not None
    header = "step,time,id,x,y,z,vx,vy,vz,wx,wy,wz\n"
    with open(a.out, "w") as out:
        out.write(header)
        for r in sim.rows():
            out.write(",".join(fmt(v) for v in r) + "\n")
        for s in range(1, steps + 1):
            sim.step()
            if s % a.every == 0:
                for r in sim.rows():
                    out.write(",".join(fmt(v) for v in r) + "\n")
    if a.contacts:
        with open(a.contacts, "w") as out:
            out.write("step,i,partner,delta,Fcn,Fn,x,branch,Fx,Fy,Fz,Tix,Tiy,Tiz,Tjx,Tjy,Tjz\n")
            for st, i, pj, delta, info, F, Ti, Tj in sim.contact_rows:
                vals = [st, i, pj, delta, info["Fcn"], info["Fn"], info["x"], info["branch"]]
                out.write(",".join(fmt(v) for v in vals + list(F) + list(Ti) + list(Tj)) + "\n")
    if a.stats:
        sys.stderr.write(f"{a.deck}: {steps} steps; " +
                         ", ".join(f"{k}={v}" for k, v in sim.stats.items()) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
