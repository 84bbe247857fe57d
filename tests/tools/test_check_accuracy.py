"""`segdem check` states what the deck's dt costs each contact in accuracy (the Table A
measurement of docs/accuracy-vs-cost.md, for the deck's own dt). Checked against expectations
computed here: the closed-form restitution of physics.md 1.3, the clamped value 0.4231 for the
converged e, a row per contact type, steps per contact = t_c / dt, and a bias that halves when
dt halves (first order, physics.md 8.3).

usage: test_check_accuracy.py SEGDEM REPO
"""
import math
import pathlib
import re
import subprocess
import sys

segdem, repo = sys.argv[1], pathlib.Path(sys.argv[2])
deck = repo / "decks" / "paper-reduced.toml"
failures = []


def check(cond, what):
    print(("ok: " if cond else "FAIL: ") + what)
    if not cond:
        failures.append(what)


def report(*sets):
    args = [segdem, "check", str(deck)] + [x for s in sets for x in ("--set", s)]
    r = subprocess.run(args, capture_output=True, text=True)
    check(r.returncode == 0, f"segdem check {' '.join(sets)} exits 0")
    if "Per-contact accuracy at this dt" not in r.stdout:
        check(False, "the report has the per-contact accuracy section")
        sys.exit(1)
    text = r.stdout.split("Per-contact accuracy at this dt")[1].split("deck OK")[0]
    rows = {}
    for line in text.splitlines():
        m = re.match(r"\s+(\S+-\S+)\s+([0-9.]+)\s+([0-9.]+)\s+(\S+)/(\S+)\s+(\S+)/(\S+)", line)
        if m:
            rows[m.group(1)] = [float(m.group(k)) for k in range(2, 8)]
    return r.stdout, text, rows


out, text, rows = report()
check(set(rows) == {"small-small", "small-large", "large-large", "small-wall", "large-wall"},
      f"one row per contact type: {sorted(rows)}")
zeta = 0.3 * math.sqrt(3 * 8 / 20)
closed = math.exp(-math.pi * zeta / math.sqrt(1 - zeta * zeta))


def clamped_restitution(cn, root, h=1e-5):
    """physics.md 1.3's scale-free equation with the force clamped at >= 0, by RK4 here."""
    z = cn * math.sqrt(0.75 * root)

    def acc(x, v):
        x = max(x, 0.0)
        f = x ** 1.5 + z * x ** 0.25 * v
        return -f if f > 0 else 0.0
    x, v, first = 0.0, 1.0, True
    while True:
        k1 = (v, acc(x, v))
        k2 = (v + h / 2 * k1[1], acc(x + h / 2 * k1[0], v + h / 2 * k1[1]))
        k3 = (v + h / 2 * k2[1], acc(x + h / 2 * k2[0], v + h / 2 * k2[1]))
        k4 = (v + h * k3[1], acc(x + h * k3[0], v + h * k3[1]))
        xn = x + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        vn = v + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        if not first and xn <= 0:
            return -(v + x / (x - xn) * (vn - v))
        x, v, first = xn, vn, False


clamped = clamped_restitution(0.3, 8)
check(abs(clamped - 0.4231) < 1e-4, f"the independent RK4 gives physics.md's 0.4231: {clamped}")
check(f"gives e = {clamped:.4f} with the normal force clamped" in text,
      f"clamped e = {clamped:.4f} printed")
check(f"{closed:.4f} by the closed form without the clamp" in text,
      f"closed-form e = {closed:.4f} printed")
for label, (e, steps, e_mean, e_worst, tc_mean, tc_worst) in rows.items():
    check(abs(e - 0.4231) < 3e-4, f"{label}: converged e {e} is physics.md's clamped 0.4231")
    check(e_mean < 0 and abs(e_worst) >= abs(e_mean), f"{label}: a low bias, worst >= mean")
# small-small at 1.603 m/s: t_c of the damped clamped impact = (delta_0 / v) tau_c, tau_c = 3.678.
E = 1e7 / (2 * (1 - 0.09))
K = 4 / 3 * E * math.sqrt(0.0005)
m = 900 * 4 / 3 * math.pi * 0.001 ** 3 / 2
v = math.sqrt(1.0 + 2 * 9.81 * 0.08)
tc = (m * v * v / K) ** 0.4 / v * 3.678
check(abs(rows["small-small"][1] - tc / 1e-5) < 0.05, f"small-small steps {rows['small-small'][1]} "
      f"= t_c / dt = {tc / 1e-5:.2f}")
_, _, half = report("time.dt=5e-6")
for label in rows:
    ratio = rows[label][2] / half[label][2]
    check(1.6 < ratio < 2.4, f"{label}: halving dt halves the mean e bias (ratio {ratio:.2f})")
print(f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
