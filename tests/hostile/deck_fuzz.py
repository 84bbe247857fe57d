#!/usr/bin/python3
"""Deck fuzzer: random mutations of the shipped decks and of TOML syntax, with a fixed seed and a
fixed count, through the real `segdem check` and `segdem run`.

Every mutant must give exit 0 or 2, never a signal (a crash) and never a hang (a time bound per
call). Exit 2 must come with an `error:` message on stderr, and `segdem run` on such a deck must
leave no output folder behind. A mutant that `check` accepts is also run for a few steps
(`--set time.duration=...`): whatever `check` accepts, `run` must start without a crash; if
`run` refuses it, the refusal has to be a clean exit 2 with a message, and the case is
reported, because `check` should have caught it.

usage: deck_fuzz.py SEGDEM DECKS_DIR WORKDIR [--count N] [--seed S]
"""
import argparse
import math
import os
import random
import shutil
import subprocess
import sys
import tomllib
from concurrent.futures import ThreadPoolExecutor

HOSTILE_VALUES = [0, -1, 1, 2**63 - 1, -(2**63), 1e308, -1e308, 1e-308, 5e-324, math.nan,
                  math.inf, -math.inf, "", "x", "auto", True, False, [], [0], [1.0, 2.0],
                  [1e308, 0, 0], [math.nan, 0, 0], {"a": 1}, 0.5, 1e30, -1e-30, 3]
SYNTAX_CHARS = list("[]=\"'{},.\n#\\") + ["\x00", "é", "\t", "[[", "]]", "=="]
TIME_BOUND_S = 20


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def dump(doc):
    """A TOML writer for decks: tables, arrays of tables and inline values."""
    out = []

    def table(prefix, t):
        scalars = {k: v for k, v in t.items()
                   if not isinstance(v, dict) and not (isinstance(v, list) and v and all(isinstance(x, dict) for x in v))}
        for k, v in scalars.items():
            out.append(f"{k} = {toml_value(v)}")
        for k, v in t.items():
            if k in scalars:
                continue
            name = f"{prefix}.{k}" if prefix else k
            if isinstance(v, dict):
                out.append(f"\n[{name}]")
                table(name, v)
            else:
                for item in v:
                    out.append(f"\n[[{name}]]")
                    table(name, item)

    table("", doc)
    return "\n".join(out) + "\n"


def leaves(doc, path=()):
    """Paths to every value that is not a table."""
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from leaves(v, path + (k,))
    elif isinstance(doc, list) and doc and all(isinstance(x, dict) for x in doc):
        for i, x in enumerate(doc):
            yield from leaves(x, path + (i,))
    else:
        yield path


def get_parent(doc, path):
    for p in path[:-1]:
        doc = doc[p]
    return doc


def mutate(rng, text, doc):
    kind = rng.choice(["value", "value", "value", "delete_key", "delete_table", "unknown_key",
                       "syntax", "truncate"])
    if kind in ("syntax", "truncate"):
        if kind == "truncate":
            return kind, text[: rng.randrange(len(text))]
        pos = rng.randrange(len(text))
        if rng.random() < 0.5:
            return kind, text[:pos] + rng.choice(SYNTAX_CHARS) + text[pos:]
        return kind, text[:pos] + text[pos + 1:]
    import copy

    d = copy.deepcopy(doc)
    paths = list(leaves(d))
    if kind == "delete_table":
        top = rng.choice(list(d.keys()))
        del d[top]
        return f"delete [{top}]", dump(d)
    path = rng.choice(paths)
    parent = get_parent(d, path)
    if kind == "delete_key":
        del parent[path[-1]]
        return f"delete {path}", dump(d)
    if kind == "unknown_key":
        parent[path[-1] + "_x" if isinstance(path[-1], str) else "x"] = 1
        return f"unknown key near {path}", dump(d)
    v = rng.choice(HOSTILE_VALUES)
    if isinstance(parent[path[-1]], list) and parent[path[-1]] and rng.random() < 0.5:
        parent[path[-1]] = list(parent[path[-1]])
        parent[path[-1]][rng.randrange(len(parent[path[-1]]))] = v
    else:
        parent[path[-1]] = v
    return f"{path} = {toml_value(v)}", dump(d)


def call(args):
    try:
        p = subprocess.run(args, capture_output=True, text=True, timeout=TIME_BOUND_S,
                           errors="replace")
        return p.returncode, p.stderr, False
    except subprocess.TimeoutExpired:
        return None, "", True


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("segdem")
    ap.add_argument("decks")
    ap.add_argument("work")
    ap.add_argument("--count", type=int, default=160)
    ap.add_argument("--seed", type=int, default=20261217)
    ap.add_argument("--runs", type=int, default=20, help="accepted mutants also run, at most")
    a = ap.parse_args()
    rng = random.Random(a.seed)
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    sources = []
    for name in sorted(os.listdir(a.decks)):
        if name.endswith(".toml"):
            path = os.path.join(a.decks, name)
            text = open(path).read()
            with open(path, "rb") as f:
                doc = tomllib.load(f)
            if "init" in doc:  # starts from a bed file that CI does not have
                continue
            sources.append((name, text, doc))
    # The mutants first (one random stream, so the set is fixed by the seed), then the calls,
    # two at a time (each call is mostly MPI start-up latency).
    mutants = []
    for k in range(a.count):
        name, text, doc = rng.choice(sources)
        what, mutant = mutate(rng, text, doc)
        deck = os.path.join(a.work, f"mutant_{k:04d}.toml")
        with open(deck, "w", errors="replace") as f:
            f.write(mutant)
        mutants.append((k, f"mutant {k} of {name} ({what})", deck, os.path.join(a.work, f"out_{k:04d}")))
    failures, run_refusals = [], []
    with ThreadPoolExecutor(max_workers=2) as pool:
        checks = list(pool.map(lambda m: call([a.segdem, "check", m[2]]), mutants))
        accepted, refused_runs = [], []
        for m, (code, err, hung) in zip(mutants, checks):
            k, label = m[0], m[1]
            if hung:
                failures.append(f"{label}: check did not finish within {TIME_BOUND_S} s")
            elif code < 0:
                failures.append(f"{label}: check killed by signal {-code}: {err[-500:]}")
            elif code not in (0, 2):
                failures.append(f"{label}: check exit {code}, expected 0 or 2: {err[-500:]}")
            elif code == 2:
                if "error:" not in err:
                    failures.append(f"{label}: exit 2 without an 'error:' message: {err[-300:]!r}")
                if k % 8 == 0:  # a sample of the refused decks goes through run as well
                    refused_runs.append(m)
            else:
                accepted.append(m)
        short = ["--set", "time.duration=2e-4", "--set", "output.snapshot_interval=0"]
        tried = accepted[: a.runs]
        results = list(pool.map(lambda m: call([a.segdem, "run", m[2], "--out", m[3]] + short), tried))
        for m, (rcode, rerr, rhung) in zip(tried, results):
            label, out = m[1], m[3]
            if rhung:
                failures.append(f"{label}: a short run did not finish within {TIME_BOUND_S} s")
            elif rcode < 0:
                failures.append(f"{label}: run killed by signal {-rcode}: {rerr[-500:]}")
            elif rcode == 2:
                run_refusals.append(f"{label}: check accepts, run refuses: {rerr.strip()[-200:]}")
                if os.path.exists(out):
                    failures.append(f"{label}: run exit 2 left the output folder {out}")
            elif rcode not in (0, 3):
                failures.append(f"{label}: run exit {rcode}: {rerr[-500:]}")
        results = list(pool.map(lambda m: call([a.segdem, "run", m[2], "--out", m[3]]), refused_runs))
        for m, (rcode, rerr, rhung) in zip(refused_runs, results):
            label, out = m[1], m[3]
            if rhung or rcode != 2 or "error:" not in rerr:
                failures.append(f"{label}: run of a refused deck: exit {rcode}, hung {rhung}: {rerr[-300:]}")
            if os.path.exists(out):
                failures.append(f"{label}: run exit 2 left the output folder {out}")
    runs = len(tried)
    accepted = len(accepted)
    print(f"{a.count} mutants of {len(sources)} decks: {accepted} accepted by check "
          f"({runs} of them run briefly), {a.count - accepted} refused")
    for r in run_refusals:
        print("note:", r)
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
