"""check_h5md.py RUN.h5: the merged trajectory against the structure H5MD 1.1 requires
(https://www.nongnu.org/h5md/h5md.html), written from the standard, not from segdem-merge:

- /h5md: attribute version = [1, 1]; group author with attribute name; group creator with
  attributes name and version; every `unit` attribute in the file declared by the units
  module (/h5md/modules/units with a version attribute).
- /particles/<group>: a box group with an integer attribute dimension (1..3) and an attribute
  boundary of `dimension` strings, each "none" or "periodic"; the box edges, if present, a
  dataset of `dimension` values (a fixed box) or a time-dependent element.
- every element of a particle group and of /observables: a dataset (time-independent), or a
  group holding the datasets step and value (and optionally time), with value's first axis as
  long as step (time the same length); the particle elements agree on the particle count.
Exit 0 when it conforms; otherwise every violation is printed and the exit is 1.
"""
import sys

import h5py
import numpy as np

problems = []


def fail(msg):
    problems.append(msg)


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def is_string(v):
    return isinstance(v, (str, bytes)) or (isinstance(v, np.ndarray) and v.dtype.kind in "SUO")


def check_time_dependent(path, g):
    """A time-dependent element: step and value, optionally time. Returns (frames, value)."""
    for need in ("step", "value"):
        if need not in g or not isinstance(g[need], h5py.Dataset):
            fail(f"{path}: a time-dependent element needs a dataset '{need}'")
            return None, None
    step, value = g["step"], g["value"]
    if step.dtype.kind not in "iu":
        fail(f"{path}/step: integer steps expected, got {step.dtype}")
    frames = step.shape[0] if step.ndim == 1 else None
    if frames is not None and (value.ndim == 0 or value.shape[0] != frames):
        fail(f"{path}/value: first axis {value.shape[:1]} is not the {frames} steps")
    if frames is not None and np.any(np.diff(step[...]) <= 0):
        fail(f"{path}/step: steps must increase")
    if "time" in g:
        t = g["time"]
        if not isinstance(t, h5py.Dataset) or t.shape != step.shape:
            fail(f"{path}/time: expected a dataset shaped as step {step.shape}")
    return frames, value


def check_element(path, obj):
    if isinstance(obj, h5py.Dataset):
        return None, obj
    if isinstance(obj, h5py.Group):
        return check_time_dependent(path, obj)
    fail(f"{path}: neither a dataset nor a group")
    return None, None


def main(path):
    with h5py.File(path, "r") as f:
        if "h5md" not in f:
            fail("/h5md: missing")
            return
        h = f["h5md"]
        version = h.attrs.get("version")
        if version is None or list(np.asarray(version).ravel()) != [1, 1]:
            fail(f"/h5md@version: expected [1, 1], got {version}")
        if "author" not in h or "name" not in h["author"].attrs:
            fail("/h5md/author: a group with the attribute name is required")
        if "creator" not in h or not {"name", "version"} <= set(h["creator"].attrs):
            fail("/h5md/creator: a group with the attributes name and version is required")

        units = []
        f.visititems(lambda n, o: units.append(n) if "unit" in o.attrs else None)
        for n in units:
            if not is_string(f[n].attrs["unit"]):
                fail(f"/{n}@unit: a string expected")
        if units and ("modules" not in h or "units" not in h["modules"]
                      or "version" not in h["modules"]["units"].attrs):
            fail(f"{len(units)} unit attributes (e.g. /{units[0]}) without /h5md/modules/units")

        if "particles" not in f or not len(f["particles"]):
            fail("/particles: no particle group")
            return
        for gname, g in f["particles"].items():
            base = f"/particles/{gname}"
            if "box" not in g:
                fail(f"{base}/box: missing")
                continue
            box = g["box"]
            dim = box.attrs.get("dimension")
            if dim is None or np.asarray(dim).dtype.kind not in "iu" or not 1 <= int(dim) <= 3:
                fail(f"{base}/box@dimension: an integer 1..3 expected, got {dim}")
                continue
            dim = int(dim)
            boundary = [text(b) for b in np.asarray(box.attrs.get("boundary", [])).ravel()]
            if len(boundary) != dim or any(b not in ("none", "periodic") for b in boundary):
                fail(f"{base}/box@boundary: {dim} of 'none'/'periodic' expected, got {boundary}")
            if "edges" in box:
                frames, edges = check_element(f"{base}/box/edges", box["edges"])
                if isinstance(box["edges"], h5py.Dataset) and box["edges"].shape != (dim,):
                    fail(f"{base}/box/edges: a fixed box has {dim} edges, shape {box['edges'].shape}")
            elif "periodic" in boundary:
                fail(f"{base}/box/edges: required with periodic boundaries")
            counts = {}
            for name, obj in g.items():
                if name == "box":
                    continue
                frames, value = check_element(f"{base}/{name}", obj)
                if value is None:
                    continue
                n = value.shape[1] if isinstance(obj, h5py.Group) and value.ndim >= 2 else (
                    value.shape[0] if value.ndim >= 1 else None)
                if n is not None:
                    counts[name] = n
            if len(set(counts.values())) > 1:
                fail(f"{base}: the elements disagree on the particle count: {counts}")
        for name, obj in f.get("observables", {}).items():
            check_element(f"/observables/{name}", obj)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print("usage: check_h5md.py RUN.h5", file=sys.stderr)
        sys.exit(2)
    main(sys.argv[1])
    for p in problems:
        print("H5MD: " + p)
    print("H5MD 1.1 structure: " + ("OK" if not problems else f"{len(problems)} violation(s)"))
    sys.exit(1 if problems else 0)
