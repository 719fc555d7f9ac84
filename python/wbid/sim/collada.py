"""Minimal COLLADA (.dae) triangle-mesh reader (MuJoCo 4 reads only STL/OBJ/MSH).

Reads every ``<instance_geometry>`` of the visual scene with its node transforms
(``matrix``, ``translate``, ``rotate``, ``scale``) and the asset unit, and triangulates
``<triangles>``, ``<polylist>`` and ``<polygons>`` (fans). Materials, normals and texture
coordinates are ignored. Only ``Z_UP`` files are supported (all example-robot-data meshes).

Why not coal's loader: for meshes with several materials (e.g. Go2's visuals) coal 3.0.3 returns
triangle indices of the later sub-meshes without their vertex offset (garbled shapes).
"""

from __future__ import annotations

import pathlib
import xml.etree.ElementTree as ET

import numpy as np

__all__ = ["load_collada"]


def _strip_ns(root: ET.Element) -> None:
    for el in root.iter():
        if isinstance(el.tag, str) and "}" in el.tag:
            el.tag = el.tag.split("}", 1)[1]


def _floats(text: str | None) -> np.ndarray:
    return np.array((text or "").split(), dtype=float)


def _ints(text: str | None) -> np.ndarray:
    return np.array((text or "").split(), dtype=np.int64)


def _node_transform(node: ET.Element) -> np.ndarray:
    T = np.eye(4)
    for el in node:
        if el.tag == "matrix":
            M = _floats(el.text).reshape(4, 4)
        elif el.tag == "translate":
            M = np.eye(4)
            M[:3, 3] = _floats(el.text)
        elif el.tag == "scale":
            M = np.diag(np.append(_floats(el.text), 1.0))
        elif el.tag == "rotate":
            x, y, z, deg = _floats(el.text)
            axis = np.array([x, y, z]) / np.linalg.norm([x, y, z])
            a = np.radians(deg)
            K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
            M = np.eye(4)
            M[:3, :3] = np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K
        else:
            continue
        T = T @ M
    return T


def _geometry(geom: ET.Element) -> tuple[np.ndarray, np.ndarray]:
    """(positions (N, 3), triangles (M, 3)) of one <geometry>."""
    mesh = geom.find("mesh")
    if mesh is None:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    sources = {s.get("id"): s for s in mesh.findall("source")}
    vertices = mesh.find("vertices")
    pos_input = next(i for i in vertices.findall("input") if i.get("semantic") == "POSITION")
    src = sources[pos_input.get("source").lstrip("#")]
    acc = src.find("technique_common/accessor")
    stride = int(acc.get("stride", "3")) if acc is not None else 3
    positions = _floats(src.find("float_array").text).reshape(-1, stride)[:, :3]
    tris = []
    for prim in mesh:
        if prim.tag not in ("triangles", "polylist", "polygons"):
            continue
        inputs = prim.findall("input")
        n_in = max(int(i.get("offset", "0")) for i in inputs) + 1
        v_off = next(int(i.get("offset", "0")) for i in inputs if i.get("semantic") == "VERTEX")
        if prim.tag == "triangles":
            idx = _ints(prim.find("p").text).reshape(-1, n_in)[:, v_off]
            tris.append(idx.reshape(-1, 3))
            continue
        if prim.tag == "polylist":
            counts = _ints(prim.find("vcount").text)
            idx = _ints(prim.find("p").text).reshape(-1, n_in)[:, v_off]
            polys = np.split(idx, np.cumsum(counts)[:-1])
        else:
            polys = [_ints(p.text).reshape(-1, n_in)[:, v_off] for p in prim.findall("p")]
        for poly in polys:
            for k in range(1, len(poly) - 1):  # fan triangulation
                tris.append(np.array([[poly[0], poly[k], poly[k + 1]]]))
    faces = np.vstack(tris) if tris else np.zeros((0, 3), dtype=np.int64)
    return positions, faces


def load_collada(path: str | pathlib.Path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (N, 3) in metres and triangle indices (M, 3) of all geometry instances in the
    file's visual scene, node transforms applied. Unreferenced vertices are dropped."""
    root = ET.parse(path).getroot()
    _strip_ns(root)
    asset = root.find("asset")
    unit = 1.0
    if asset is not None:
        if asset.find("unit") is not None:
            unit = float(asset.find("unit").get("meter", "1"))
        up = asset.find("up_axis")
        if up is not None and up.text.strip() != "Z_UP":
            raise NotImplementedError(f"{path}: up_axis {up.text.strip()} not supported")
    geometries = {g.get("id"): g for g in root.iter("geometry")}
    cache: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    all_v, all_f, n = [], [], 0

    def visit(node: ET.Element, parent: np.ndarray) -> None:
        nonlocal n
        T = parent @ _node_transform(node)
        for inst in node.findall("instance_geometry"):
            gid = inst.get("url").lstrip("#")
            if gid not in cache:
                cache[gid] = _geometry(geometries[gid])
            v, f = cache[gid]
            all_v.append(v @ T[:3, :3].T + T[:3, 3])
            all_f.append(f + n)
            n += len(v)
        for child in node.findall("node"):
            visit(child, T)

    scenes = list(root.iter("visual_scene"))
    inst = root.find("scene/instance_visual_scene")
    if inst is not None:
        scenes = [s for s in scenes if s.get("id") == inst.get("url").lstrip("#")] or scenes
    if not scenes:
        raise ValueError(f"{path}: no visual_scene")
    for node in scenes[0].findall("node"):
        visit(node, np.eye(4))
    if not all_f or not sum(len(f) for f in all_f):
        raise ValueError(f"{path}: no triangles")
    verts, faces = np.vstack(all_v) * unit, np.vstack(all_f)
    used, inverse = np.unique(faces, return_inverse=True)
    return verts[used], inverse.reshape(-1, 3)
