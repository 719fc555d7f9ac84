"""Build the MuJoCo model (``mujoco.MjSpec``) of a wbid robot from its cleaned URDF text.

What is added to the URDF import (following the shared simulation notes):
- a free joint on the root body (MuJoCo welds the URDF root to the world), unless the config's
  base is fixed (an arm);
- a site and a collision sphere (``config.foot_radius``) at every foot frame (the sphere centre:
  a config's ``foot_offset`` has already moved the foot frames there in the cleaned URDF, for
  Pinocchio too), or, with ``foot_shape = "urdf"``, the foot link's own URDF collision geom
  (a sphere, a mesh) as the foot's collider; for soles, a thin box whose bottom face is the ``sole_size`` rectangle of the
  controller's SurfaceContact (MuJoCo's box-plane contacts are at its corners, the
  controller's contact points);
- masses and inertias only from the URDF ``<inertial>`` elements (the cleaned URDF's compiler
  has ``inertiafromgeom="false"``); :class:`~wbid.sim.MujocoSim` checks them against Pinocchio's;
- collisions: only the foot spheres and the trunk link's collision geoms touch the ground;
  every other robot geom has contype = conaffinity = 0 (no self-collision either);
- meshes MuJoCo cannot read are passed as vertices/faces: COLLADA with :mod:`.collada`, other
  formats with coal (assimp); meshes neither can read are dropped with their geoms;
- one gear-1 motor per hinge/slide joint, ctrlrange = ±URDF effort (unlimited if absent; a
  config's ``[joints]`` effort is already in the cleaned URDF);
- URDF <dynamics damping> -> dof damping, friction -> dof frictionloss;
- options: implicitfast integrator, elliptic friction cone, impratio 100.
Ground geoms are added by :func:`add_ground` (priority 1: their solref/solimp/friction win).
"""

from __future__ import annotations

import functools
import pathlib
import xml.etree.ElementTree as ET
from typing import Sequence

import mujoco
import numpy as np

from .collada import load_collada
from .ground import DEFAULT_SOLIMP, DEFAULT_SOLREF, GroundParams, GroundPatch, ground_cells

__all__ = ["RobotSpecInfo", "build_robot_spec", "add_ground"]

# Collision bit masks: ground (contype 1, conaffinity 2) <-> robot colliders (2, 1).
GROUND_CONTYPE, GROUND_CONAFFINITY = 1, 2
ROBOT_CONTYPE, ROBOT_CONAFFINITY = 2, 1
# Geom groups (for rendering): 0 ground, 1 URDF visuals, 2 foot spheres, 3 other collision geoms.
GROUP_VISUAL, GROUP_FOOT, GROUP_COLLISION = 1, 2, 3
_MUJOCO_MESH_SUFFIXES = {".stl", ".obj", ".msh"}


class RobotSpecInfo:
    """Names created by :func:`build_robot_spec` (resolved to ids after compiling)."""

    def __init__(self):
        self.root_body: str = ""
        self.foot_sites: dict[str, str] = {}  # foot frame -> site name
        self.foot_geoms: dict[str, str] = {}  # foot frame -> sphere geom name
        self.trunk_geoms: list[str] = []
        self.ground_geoms: list[str] = []
        self.soft_ground: dict[str, GroundParams] = {}  # ground geom name -> params
        self.dropped_meshes: list[str] = []


@functools.lru_cache(maxsize=64)
def _load_mesh(path: str) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (N, 3), faces (M, 3)) of a mesh file MuJoCo cannot read itself."""
    if path.lower().endswith(".dae"):
        try:
            return load_collada(path)
        except Exception:  # noqa: BLE001 - unsupported COLLADA feature: try assimp
            pass
    return _coal_mesh(path)


def _coal_mesh(path: str) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (N, 3), faces (M, 3)) of a mesh file read with coal (assimp)."""
    import coal

    bvh = coal.MeshLoader().load(path)
    verts = np.asarray(bvh.vertices(), dtype=float).reshape(-1, 3)
    faces = np.empty((bvh.num_tris, 3), dtype=int)
    for i in range(bvh.num_tris):
        t = bvh.tri_indices(i)
        faces[i] = (t[0], t[1], t[2])
    return verts, faces


def _urdf_joint_data(urdf_text: str) -> dict[str, dict[str, float]]:
    """Per joint: effort, damping, friction read from the URDF (missing -> absent key)."""
    out: dict[str, dict[str, float]] = {}
    for j in ET.fromstring(urdf_text).iter("joint"):
        info: dict[str, float] = {}
        lim, dyn = j.find("limit"), j.find("dynamics")
        if lim is not None and lim.get("effort") is not None:
            info["effort"] = float(lim.get("effort"))
        if dyn is not None:
            info["damping"] = float(dyn.get("damping", 0.0))
            info["friction"] = float(dyn.get("friction", 0.0))
        out[j.get("name")] = info
    return out


def _fix_meshes(spec: mujoco.MjSpec, info: RobotSpecInfo) -> None:
    """Pass meshes MuJoCo cannot read as vertices/faces; drop (with their geoms) unreadable ones."""
    dropped = set()
    for mesh in list(spec.meshes):
        path = pathlib.Path(mesh.file)
        if path.suffix.lower() in _MUJOCO_MESH_SUFFIXES:
            continue
        try:
            verts, faces = _load_mesh(str(path))
        except Exception:  # noqa: BLE001 - any loader failure: drop the mesh
            dropped.add(mesh.name)
            continue
        mesh.file = ""
        mesh.uservert = verts.ravel().tolist()
        mesh.userface = faces.ravel().tolist()
    for geom in list(spec.geoms):
        if geom.type == mujoco.mjtGeom.mjGEOM_MESH and geom.meshname in dropped:
            spec.delete(geom)
    for mesh in list(spec.meshes):
        if mesh.name in dropped:
            spec.delete(mesh)
    info.dropped_meshes = sorted(dropped)


SOLE_HALF_THICKNESS = 0.005  # m: the sole box's; only its bottom face touches the ground


def _foot_geometry(config) -> dict:
    """type, size, pos of a foot's collision geom in its foot frame: a sphere centred there, or
    a thin box above the sole rectangle."""
    if not config.has_soles:
        return dict(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[config.foot_radius, 0, 0], pos=[0, 0, 0])
    length, width = config.sole_size
    h = SOLE_HALF_THICKNESS
    return dict(type=mujoco.mjtGeom.mjGEOM_BOX, size=[length / 2, width / 2, h], pos=[0, 0, h])


def _urdf_foot_geom(body, foot: str):
    """The foot link's URDF collision geom made the foot's collider (named ``<foot>_sphere`` like
    a generated one). Raises ValueError unless the link has exactly one collision geom."""
    geoms = [g for g in body.geoms if g.group == GROUP_COLLISION]
    if len(geoms) != 1:
        raise ValueError(f"foot_shape = \"urdf\": the foot link {foot!r} has {len(geoms)} collision "
                         "geoms in its URDF, one is needed")
    geom = geoms[0]
    geom.name = f"{foot}_sphere"
    geom.contype, geom.conaffinity, geom.condim, geom.group = ROBOT_CONTYPE, ROBOT_CONAFFINITY, 3, GROUP_FOOT
    return geom


def build_robot_spec(config, urdf_text: str, timestep: float = 1e-3,
                     impratio: float = 100.0) -> tuple[mujoco.MjSpec, RobotSpecInfo]:
    """MjSpec of the robot (no ground yet) from the cleaned URDF text of ``config``."""
    spec = mujoco.MjSpec.from_string(urdf_text)
    info = RobotSpecInfo()
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = impratio
    _fix_meshes(spec, info)

    root = spec.worldbody.first_body()
    if not config.fixed_base:  # MuJoCo welds the URDF root to the world: an arm's base
        root.add_freejoint(name="root_joint")
    info.root_body = root.name

    # Collision filtering: URDF collision geoms collide only if on the trunk link.
    for geom in spec.geoms:
        is_visual = geom.contype == 0 and geom.conaffinity == 0
        if is_visual:
            geom.group = GROUP_VISUAL
            continue
        geom.group = GROUP_COLLISION
        if geom.parent.name == config.trunk_link:
            geom.contype, geom.conaffinity = ROBOT_CONTYPE, ROBOT_CONAFFINITY
            geom.condim = 3
            if not geom.name:
                geom.name = f"{config.trunk_link}_collision_{len(info.trunk_geoms)}"
            info.trunk_geoms.append(geom.name)
        else:
            geom.contype, geom.conaffinity = 0, 0

    for foot in config.foot_frames:
        body = spec.body(foot)
        if body is None:
            raise KeyError(f"foot frame {foot!r} is not a URDF link")
        site = body.add_site(name=f"{foot}", pos=[0, 0, 0], size=[0.005, 0, 0])
        if config.foot_shape == "urdf":  # the foot link's own collision geometry touches the ground
            geom = _urdf_foot_geom(body, foot)
        else:
            geom = body.add_geom(name=f"{foot}_sphere", contype=ROBOT_CONTYPE, conaffinity=ROBOT_CONAFFINITY,
                                 condim=3, group=GROUP_FOOT, rgba=[0.1, 0.1, 0.1, 1], mass=0.0,
                                 **_foot_geometry(config))
        info.foot_sites[foot] = site.name
        info.foot_geoms[foot] = geom.name

    joints = _urdf_joint_data(urdf_text)
    for j in spec.joints:
        if j.type not in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
            continue
        data = joints.get(j.name, {})
        j.damping = [data.get("damping", 0.0), 0.0, 0.0]  # MuJoCo 4: polynomial coefficients
        j.frictionloss = data.get("friction", 0.0)
        act = spec.add_actuator(name=j.name, target=j.name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_motor()
        effort = data.get("effort", 0.0)
        if effort > 0:
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.ctrlrange = [-effort, effort]
        else:
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
    return spec, info


def _ground_material(spec: mujoco.MjSpec) -> str:
    tex = spec.add_texture(
        name="ground_grid", type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, width=300, height=300,
        rgb1=[0.2, 0.3, 0.4], rgb2=[0.1, 0.2, 0.3],
    )
    mat = spec.add_material(name="ground_grid", texrepeat=[2, 2], texuniform=True, reflectance=0.0)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = tex.name
    return mat.name


def add_ground(spec: mujoco.MjSpec, info: RobotSpecInfo, friction: float,
               ground: GroundParams | None = None,
               patches: Sequence[GroundPatch] = ()) -> None:
    """Add the ground geoms (priority 1). Soft geoms are recorded in ``info.soft_ground``; their
    solref/solimp are set after compilation (they need the measured efc_diagA)."""
    material = _ground_material(spec)
    spec.worldbody.add_light(name="sun", pos=[0, 0, 5], dir=[0, 0, -1],
                             type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                             castshadow=0)

    def common(geom, params: GroundParams | None):
        geom.priority = 1
        geom.contype, geom.conaffinity = GROUND_CONTYPE, GROUND_CONAFFINITY
        geom.condim = 3
        mu = friction if params is None or params.friction is None else params.friction
        geom.friction = [mu, 0.005, 0.0001]
        geom.solref, geom.solimp = list(DEFAULT_SOLREF), list(DEFAULT_SOLIMP)
        geom.group = 0
        info.ground_geoms.append(geom.name)
        if params is not None:
            info.soft_ground[geom.name] = params

    if not patches:
        g = spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE,
                                    size=[0, 0, 0.05], material=material)
        common(g, ground)
        return
    half_thickness = 0.25  # deep enough for any soft-patch penetration
    for i, cell in enumerate(ground_cells(patches, ground)):
        g = spec.worldbody.add_geom(
            name=f"ground_{i}", type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[cell.half_size[0], cell.half_size[1], half_thickness],
            pos=[cell.center[0], cell.center[1], -half_thickness],
        )
        if cell.patch_index is None:
            g.material = material
        else:
            g.rgba = [0.55, 0.4, 0.25, 1.0]
        common(g, cell.params)
