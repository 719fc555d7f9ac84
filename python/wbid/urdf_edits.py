"""Edits applied to the cleaned URDF tree (see :func:`wbid.robots.clean_urdf`).

Every edit here changes the URDF *text* that both Pinocchio and MuJoCo load, so the two models
agree by construction (the controller's torque limits, Pinocchio's ``effortLimit`` and MuJoCo's
actuator ``ctrlrange`` all come from the same ``<limit effort>``; a mass added here is seen by
both libraries):

- :func:`override_joint_limits`: ``<limit effort/velocity>`` from a robot config's ``[joints]``;
- :func:`add_minimal_masses`: a tiny inertial on massless moving links (MuJoCo rejects them);
- :func:`move_link_frames`: move foot link frames (e.g. to the centre of a foot sphere that is
  not centred on the URDF's foot frame).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import Mapping, Sequence

import numpy as np

__all__ = [
    "add_fixed_frames",
    "MINIMAL_INERTIA",
    "MINIMAL_MASS",
    "MOVABLE_JOINT_TYPES",
    "add_minimal_masses",
    "move_link_frames",
    "override_joint_limits",
]

MOVABLE_JOINT_TYPES = ("revolute", "continuous", "prismatic")

# Mass and isotropic moment given to a massless moving link: the values example-robot-data's own
# dummy links use (ANYmal's drive-output links: 0.001 kg, 1e-6 kg m^2). Large enough for the
# simulator's numerics, small enough not to matter (1 g on robots of several kg).
MINIMAL_MASS = 1e-3
MINIMAL_INERTIA = 1e-6


def _float(el: ET.Element | None, attr: str, default: float = 0.0) -> float:
    if el is None or el.get(attr) is None:
        return default
    return float(el.get(attr))


def override_joint_limits(root: ET.Element, effort: float | None = None,
                          velocity: float | None = None,
                          per_joint: Mapping[str, Mapping[str, float]] | None = None) -> None:
    """Overwrite ``<limit effort>`` / ``<limit velocity>`` of the movable joints.

    ``effort`` / ``velocity`` apply to every movable joint (revolute, continuous, prismatic);
    ``per_joint[name]`` (keys "effort", "velocity") wins over them for that joint. A missing
    ``<limit>`` element is created (continuous joints may have none). Raises ValueError for an
    unknown or fixed joint name, or a non-positive value.
    """
    per_joint = dict(per_joint or {})
    joints = {j.get("name"): j for j in root.iter("joint")}
    for name, values in per_joint.items():
        if name not in joints:
            raise ValueError(f"[joints.{name}]: no such URDF joint")
        if joints[name].get("type") not in MOVABLE_JOINT_TYPES:
            raise ValueError(f"[joints.{name}]: joint is {joints[name].get('type')}, not movable")
    for name, joint in joints.items():
        if joint.get("type") not in MOVABLE_JOINT_TYPES:
            continue
        values = {"effort": effort, "velocity": velocity}
        values.update({k: v for k, v in per_joint.get(name, {}).items() if v is not None})
        values = {k: v for k, v in values.items() if v is not None}
        if not values:
            continue
        limit = joint.find("limit")
        if limit is None:
            limit = ET.SubElement(joint, "limit")
        for key, val in values.items():
            if not float(val) > 0.0:
                raise ValueError(f"joint {name}: {key} limit must be > 0, got {val}")
            limit.set(key, repr(float(val)))


def _link_mass(link: ET.Element) -> float:
    return _float(link.find("inertial/mass"), "value")


def add_minimal_masses(root: ET.Element) -> list[str]:
    """Give a massless moving link a tiny inertial (:data:`MINIMAL_MASS`, :data:`MINIMAL_INERTIA`).

    A link is "moving" when a movable joint is its parent; it is massless when neither it nor any
    link welded to it by fixed joints has mass (what both Pinocchio and MuJoCo's ``fusestatic``
    lump into one body). MuJoCo rejects such a body ("mass and inertia of moving bodies must be
    larger than mjMINVAL"), Pinocchio accepts it but its mass matrix is singular. Returns the
    names of the links given a mass.
    """
    links = {l.get("name"): l for l in root.iter("link")}
    children: dict[str, list[tuple[str, str]]] = {}
    for j in root.iter("joint"):
        parent, child = j.find("parent"), j.find("child")
        if parent is not None and child is not None:
            children.setdefault(parent.get("link"), []).append((child.get("link"), j.get("type")))

    def group_mass(name: str) -> float:
        m = _link_mass(links[name]) if name in links else 0.0
        for child, jtype in children.get(name, []):
            if jtype == "fixed":
                m += group_mass(child)
        return m

    added = []
    for j in root.iter("joint"):
        if j.get("type") not in MOVABLE_JOINT_TYPES or j.find("child") is None:
            continue
        name = j.find("child").get("link")
        if name not in links or group_mass(name) > 0.0:
            continue
        link = links[name]
        old = link.find("inertial")
        if old is not None:
            link.remove(old)
        inertial = ET.SubElement(link, "inertial")
        ET.SubElement(inertial, "origin", xyz="0 0 0", rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=repr(MINIMAL_MASS))
        i = repr(MINIMAL_INERTIA)
        ET.SubElement(inertial, "inertia", ixx=i, iyy=i, izz=i, ixy="0", ixz="0", iyz="0")
        added.append(name)
    return added


def _rpy_matrix(rpy: Sequence[float]) -> np.ndarray:
    """URDF rotation R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _vec(el: ET.Element | None, attr: str) -> np.ndarray:
    if el is None or el.get(attr) is None:
        return np.zeros(3)
    return np.array([float(x) for x in el.get(attr).split()])


def _shift_origin(parent: ET.Element, delta: np.ndarray) -> None:
    """Add ``delta`` to the xyz of ``parent``'s ``<origin>`` (created if absent)."""
    origin = parent.find("origin")
    if origin is None:
        origin = ET.Element("origin", xyz="0 0 0", rpy="0 0 0")
        parent.insert(0, origin)
    xyz = _vec(origin, "xyz") + delta
    origin.set("xyz", " ".join(repr(float(x)) for x in xyz))


def move_link_frames(root: ET.Element, link_names: Sequence[str], offset: Sequence[float]) -> None:
    """Move the frame of each named link by ``offset`` (m, expressed in the link's own frame),
    leaving the physics unchanged.

    The link's parent joint origin moves by ``R_joint @ offset``; the link's visual, collision
    and inertial origins and its child joints' origins move by ``-offset``, so every body stays
    where it was. The parent joint must be fixed (moving a revolute joint's origin would move its
    axis). Used for feet whose contact sphere is not centred on the URDF foot frame: afterwards
    the foot frame is the sphere centre, in Pinocchio and in MuJoCo alike.
    """
    d = np.asarray(offset, dtype=float).reshape(3)
    if not np.any(d):
        return
    links = {l.get("name"): l for l in root.iter("link")}
    parent_joint = {j.find("child").get("link"): j for j in root.iter("joint") if j.find("child") is not None}
    for name in link_names:
        if name not in links:
            raise ValueError(f"foot_offset: {name!r} is not a URDF link")
        joint = parent_joint.get(name)
        if joint is None or joint.get("type") != "fixed":
            kind = "the root link" if joint is None else f"attached by a {joint.get('type')} joint"
            raise ValueError(f"foot_offset: link {name!r} is {kind}; it must hang on a fixed joint")
        origin = joint.find("origin")
        _shift_origin(joint, _rpy_matrix(_vec(origin, "rpy")) @ d)
        link = links[name]
        for tag in ("visual", "collision", "inertial"):
            for el in link.findall(tag):
                _shift_origin(el, -d)
        for j in root.iter("joint"):
            if j.find("parent") is not None and j.find("parent").get("link") == name:
                _shift_origin(j, -d)


def add_fixed_frames(root: ET.Element, frames: Sequence[tuple[str, str, Sequence[float]]]) -> None:
    """Add a massless link ``name`` on a fixed joint ``<name>_joint`` at ``xyz`` (m, in the
    parent link's frame, no rotation) for each (name, parent, xyz): a frame for both Pinocchio
    and MuJoCo (e.g. a sole under an ankle link that carries a revolute joint). ValueError for
    an unknown parent or a name already in use."""
    links = {l.get("name") for l in root.iter("link")}
    joints = {j.get("name") for j in root.iter("joint")}
    for name, parent, xyz in frames:
        if parent not in links:
            raise ValueError(f"extra_frames.{name}: parent {parent!r} is not a URDF link")
        if name in links or f"{name}_joint" in joints:
            raise ValueError(f"extra_frames.{name}: the URDF already has a link or joint of that name")
        ET.SubElement(root, "link", name=name)
        joint = ET.SubElement(root, "joint", name=f"{name}_joint", type="fixed")
        ET.SubElement(joint, "parent", link=parent)
        ET.SubElement(joint, "child", link=name)
        ET.SubElement(joint, "origin", xyz=" ".join(repr(float(x)) for x in xyz), rpy="0 0 0")
        links.add(name)
