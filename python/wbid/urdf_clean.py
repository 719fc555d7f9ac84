"""The cleaned URDF text that Pinocchio and MuJoCo both load (:func:`clean_urdf`)."""

from __future__ import annotations

import pathlib
import xml.etree.ElementTree as ET

import numpy as np

from .joint_overrides import JointOverrides
from .urdf_edits import add_fixed_frames, add_minimal_masses, move_link_frames, override_joint_limits

__all__ = ["clean_urdf"]

# Minimum principal moment given to a degenerate inertia tensor (kg m^2).
_MIN_INERTIA = 1e-8

# inertiafromgeom="false": MuJoCo's default ("auto") gives a link with collision geoms but no
# <inertial> the mass of its geoms at 1000 kg/m^3 (ANYmal C's base: 81.5 kg in MuJoCo against
# 52.1 kg in Pinocchio); with "false" both read the URDF's <inertial> elements only.
_MUJOCO_COMPILER = {
    "discardvisual": "false",
    "fusestatic": "true",
    "strippath": "false",
    "balanceinertia": "true",
    "inertiafromgeom": "false",
}


def _inertia_ok(m: np.ndarray) -> bool:
    """Positive definite and satisfying the triangle inequality (what MuJoCo requires)."""
    ev = np.linalg.eigvalsh(m)
    return bool(ev[0] > 0.0 and ev[0] + ev[1] >= ev[2] * (1.0 - 1e-12))


def _fix_inertia(inertia: ET.Element, mass: float) -> None:
    keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    a = {k: float(inertia.get(k, "0")) for k in keys}
    if mass <= 0.0 and not any(a.values()):
        return  # massless frame: nothing to simulate
    full = np.array(
        [[a["ixx"], a["ixy"], a["ixz"]], [a["ixy"], a["iyy"], a["iyz"]], [a["ixz"], a["iyz"], a["izz"]]]
    )
    if _inertia_ok(full):
        return
    for k in ("ixy", "ixz", "iyz"):
        inertia.set(k, "0")
    diag = np.array([a["ixx"], a["iyy"], a["izz"]])
    if _inertia_ok(np.diag(diag)):
        return
    # Still degenerate: make it isotropic with a small positive moment.
    val = max(_MIN_INERTIA, float(diag.max()))
    for k in ("ixx", "iyy", "izz"):
        inertia.set(k, repr(val))


def _resolve_package(uri: str, robots_dir: pathlib.Path) -> str:
    if not uri.startswith("package://"):
        return uri
    rest = uri[len("package://"):]
    if rest.startswith("example-robot-data/robots/"):
        return str(robots_dir / rest[len("example-robot-data/robots/"):])
    # package://<pkg>/relative -> <robots_dir>/<pkg>/relative (example-robot-data layout)
    return str(robots_dir / rest)


def clean_urdf(path: str | pathlib.Path, robots_dir: str | pathlib.Path | None = None, *,
               joints: JointOverrides | None = None, foot_frames: tuple[str, ...] = (),
               foot_offset=(0.0, 0.0, 0.0), extra_frames=()) -> str:
    """Return the cleaned URDF text given to *both* Pinocchio and MuJoCo.

    - ``package://example-robot-data/robots/X`` and ``package://<pkg>/X`` mesh URIs become
      absolute paths under ``robots_dir``; relative mesh paths become absolute (URDF folder).
    - Inertia tensors that are not positive definite (or break the triangle inequality) get
      their off-diagonal terms zeroed; if still degenerate, a small isotropic diagonal.
    - A massless moving link gets a tiny inertial (:func:`wbid.urdf_edits.add_minimal_masses`).
    - ``joints``: effort / velocity limits replacing the URDF's (a config's ``[joints]``).
    - ``extra_frames``: ((name, parent, xyz), ...) massless links added on fixed joints
      (:func:`wbid.urdf_edits.add_fixed_frames`), before the foot offset.
    - ``foot_offset``: the ``foot_frames`` links' frames move by it (the foot-sphere centre in
      the foot frame; :func:`wbid.urdf_edits.move_link_frames`).
    - A ``<mujoco><compiler .../></mujoco>`` element keeps visuals, fuses static bodies, keeps
      absolute mesh paths and takes masses from ``<inertial>`` only, never from the collision
      geoms (ignored by Pinocchio).
    - Gazebo/transmission elements are dropped (irrelevant to both libraries).
    """
    path = pathlib.Path(path)
    if robots_dir is None:
        from .robots import example_robot_data_dir

        robots_dir = example_robot_data_dir()
    robots_dir = pathlib.Path(robots_dir)
    root = ET.parse(path).getroot()
    if root.tag != "robot":
        raise ValueError(f"{path}: not a URDF (root <{root.tag}>)")
    for child in list(root):
        if child.tag in ("gazebo", "transmission", "mujoco"):
            root.remove(child)
    for mesh in root.iter("mesh"):
        fn = mesh.get("filename")
        if fn is None:
            continue
        fn = _resolve_package(fn, robots_dir)
        if fn.startswith("file://"):
            fn = fn[len("file://"):]
        if not pathlib.Path(fn).is_absolute():
            fn = str((path.parent / fn).resolve())
        mesh.set("filename", fn)
    for link in root.iter("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        mass_el, inertia = inertial.find("mass"), inertial.find("inertia")
        if inertia is None:
            continue
        mass = float(mass_el.get("value", "0")) if mass_el is not None else 0.0
        _fix_inertia(inertia, mass)
    add_minimal_masses(root)
    if joints:
        override_joint_limits(root, joints.effort, joints.velocity, joints.per_joint_dict())
    add_fixed_frames(root, extra_frames)
    move_link_frames(root, foot_frames, foot_offset)
    mj = ET.Element("mujoco")
    ET.SubElement(mj, "compiler", _MUJOCO_COMPILER)
    root.insert(0, mj)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode")
