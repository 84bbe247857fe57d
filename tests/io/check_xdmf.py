#!/usr/bin/python3
"""check_xdmf.py FILE.xdmf N_FRAMES

Checks an XDMF index written by segdem (snapshot series or merged run) against the HDF5 files it
points at: every referenced dataset exists, with the stated Dimensions, NumberType and Precision;
HyperSlab selections lie inside their datasets; each grid is a Polyvertex point cloud with XYZ
geometry and the radius/species/id/velocity/omega/coordination attributes; times increase.
"""
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np

REQUIRED = {"radius", "species", "id", "velocity", "omega", "coordination"}
TYPES = {("Float", 8): np.float64, ("Int", 4): np.int32, ("Int", 8): np.int64}


def fail(msg):
    print("check_xdmf: " + msg, file=sys.stderr)
    sys.exit(1)


def dims_of(item):
    return tuple(int(x) for x in item.get("Dimensions").split())


class Checker:
    def __init__(self, xdmf_path):
        self.base = os.path.dirname(os.path.abspath(xdmf_path))
        self.files = {}
        self.datasets = 0

    def dataset(self, item):
        ref = item.text.strip()
        fname, _, path = ref.partition(":")
        full = os.path.join(self.base, fname)
        if not os.path.exists(full):
            fail(f"{ref}: file {full} does not exist")
        if full not in self.files:
            self.files[full] = h5py.File(full, "r")
        f = self.files[full]
        if path not in f or not isinstance(f[path], h5py.Dataset):
            fail(f"{ref}: no such dataset")
        ds = f[path]
        if tuple(ds.shape) != dims_of(item):
            fail(f"{ref}: Dimensions {dims_of(item)} but the dataset has shape {ds.shape}")
        key = (item.get("NumberType"), int(item.get("Precision")))
        if key not in TYPES or ds.dtype != TYPES[key]:
            fail(f"{ref}: NumberType/Precision {key} but the dataset is {ds.dtype}")
        self.datasets += 1
        return ds

    def item(self, item):
        """Checks a DataItem; returns the shape of the data it yields."""
        if item.get("ItemType") == "HyperSlab":
            sel, data = list(item)
            ds = self.dataset(data)
            rank = len(ds.shape)
            if dims_of(sel) != (3, rank):
                fail(f"HyperSlab selection must be 3 x {rank}")
            v = np.array([int(x) for x in sel.text.split()]).reshape(3, rank)
            start, stride, count = v
            last = start + stride * (count - 1)
            if (start < 0).any() or (last >= np.array(ds.shape)).any():
                fail(f"HyperSlab {v.tolist()} outside {ds.name} of shape {ds.shape}")
            if int(np.prod(count)) != int(np.prod(dims_of(item))):
                fail(f"HyperSlab count {count} does not match Dimensions {dims_of(item)}")
            if (item.get("NumberType"), item.get("Precision")) != (
                data.get("NumberType"), data.get("Precision")):
                fail("HyperSlab and its data disagree on the number type")
            return dims_of(item)
        if item.get("Format") != "HDF":
            fail("a DataItem that is neither HDF nor HyperSlab")
        return tuple(self.dataset(item).shape)


def main():
    if len(sys.argv) != 3:
        fail("usage: check_xdmf.py FILE.xdmf N_FRAMES")
    path, frames = sys.argv[1], int(sys.argv[2])
    root = ET.parse(path).getroot()
    if root.tag != "Xdmf":
        fail("root element is not Xdmf")
    series = root.find("Domain/Grid")
    if series.get("GridType") != "Collection" or series.get("CollectionType") != "Temporal":
        fail("the top grid must be a Temporal Collection")
    grids = series.findall("Grid")
    if len(grids) != frames:
        fail(f"{len(grids)} grids, expected {frames}")
    check = Checker(path)
    last_time = -np.inf
    for g in grids:
        name = g.get("Name")
        if g.get("GridType") != "Uniform":
            fail(f"grid {name} is not Uniform")
        t = float(g.find("Time").get("Value"))
        if not t > last_time:
            fail(f"grid {name}: time {t} does not increase")
        last_time = t
        topo = g.find("Topology")
        if topo.get("TopologyType") != "Polyvertex":
            fail(f"grid {name}: topology is not Polyvertex")
        n = int(topo.get("NumberOfElements"))
        geom = g.find("Geometry")
        if geom.get("GeometryType") != "XYZ":
            fail(f"grid {name}: geometry is not XYZ")
        if check.item(geom.find("DataItem")) != (n, 3):
            fail(f"grid {name}: geometry is not {n} x 3")
        names = set()
        for a in g.findall("Attribute"):
            shape = check.item(a.find("DataItem"))
            want = (n, 3) if a.get("AttributeType") == "Vector" else (n,)
            if a.get("Center") != "Node" or shape != want:
                fail(f"grid {name}: attribute {a.get('Name')} has shape {shape}, expected {want}")
            names.add(a.get("Name"))
        if not REQUIRED <= names:
            fail(f"grid {name}: missing attributes {sorted(REQUIRED - names)}")
    print(f"check_xdmf: {path}: {len(grids)} grids, {check.datasets} dataset references ok")


if __name__ == "__main__":
    main()
