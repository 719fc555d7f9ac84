"""Robot descriptions used by wbid: configuration files, URDF cleaning, reference postures.

Conventions (Pinocchio, used throughout wbid):
    q = [p_world (3), quaternion (x, y, z, w), joint angles]
    v = [base linear velocity in the LOCAL (base) frame, base angular velocity LOCAL, joint rates]

Robot configurations live in ``wbid/robot_configs/<name>.toml``; URDF/SRDF paths there are
relative to the example-robot-data ``robots`` folder (see :func:`example_robot_data_dir`). Every
key, and how to add a robot: docs/robot_configs.md.

The single source of truth for the robot model is :func:`clean_urdf`: the same cleaned URDF text
must be given to Pinocchio and to MuJoCo, otherwise their dynamics differ.
"""

from __future__ import annotations

import dataclasses
import pathlib
import sys
import tomllib
import xml.etree.ElementTree as ET
from typing import Any, Optional

import numpy as np

from .checks import RunChecks
from .joint_overrides import JointOverrides
from .urdf_clean import clean_urdf

__all__ = [
    "ControllerGains",
    "GaitParams",
    "RobotConfig",
    "available_configs",
    "build_model",
    "clean_urdf",
    "example_robot_data_dir",
    "load_config",
    "reference_configuration",
    "srdf_state_names",
]

CONFIG_DIR = pathlib.Path(__file__).resolve().parent / "robot_configs"
_ERD_SUBPATH = pathlib.Path("cmeel.prefix", "share", "example-robot-data", "robots")


def example_robot_data_dir() -> pathlib.Path:
    """Folder ``<site-packages>/cmeel.prefix/share/example-robot-data/robots``.

    Searches every ``sys.path`` entry, then ``sys.prefix`` (``lib/pythonX.Y/site-packages`` and
    ``share``). Raises FileNotFoundError with the searched places if absent.
    """
    candidates: list[pathlib.Path] = []
    for entry in sys.path:
        if entry:
            candidates.append(pathlib.Path(entry) / _ERD_SUBPATH)
    prefix = pathlib.Path(sys.prefix)
    pyver = f"python{sys.version_info.major}.{sys.version_info.minor}"
    candidates.append(prefix / "lib" / pyver / "site-packages" / _ERD_SUBPATH)
    candidates.append(prefix / "share" / "example-robot-data" / "robots")
    for c in candidates:
        if c.is_dir():
            return c.resolve()
    raise FileNotFoundError(
        "example-robot-data robots folder not found (install the example-robot-data wheel); "
        "looked in: " + ", ".join(str(c) for c in candidates)
    )


@dataclasses.dataclass(frozen=True)
class ControllerGains:
    """Default weights and PD gains of the whole-body controller tasks.

    Gains are in acceleration units (kp in 1/s^2, kd in 1/s), so they are mass independent.
    """

    w_com: float = 1.0
    kp_com: float = 100.0
    kd_com: float = 20.0
    w_swing: float = 1.0
    kp_swing: float = 400.0
    kd_swing: float = 40.0
    w_trunk: float = 1.0
    kp_trunk: float = 100.0
    kd_trunk: float = 20.0
    w_posture: float = 1e-4
    kp_posture: float = 10.0
    kd_posture: float = 6.3
    # Angular momentum damping (wbid.MomentumTask, angular rows, h_des = 0): 0 = off. What keeps a
    # humanoid's swinging arm from tipping it over its soles (kd in 1/s).
    w_momentum: float = 0.0
    kd_momentum: float = 5.0
    # Upper-body posture (the joints that move no foot: waist, arms, head), at the posture's
    # gains: 0 = off. A walking humanoid's pelvis and arms drift without it (Talos: the pelvis
    # pitched 0.5 rad under an upright torso, the arms at their torque limits), while a whole-
    # body posture strong enough to hold them fights the legs' stepping.
    w_upper_posture: float = 0.0
    # A joint whose URDF Coulomb friction is this fraction of its effort limit or more is left to
    # its friction (not compensated: wbid.walk_controller).
    friction_lock_ratio: float = 0.5
    # Tracking of planned contact forces (an MPC's: wbid.ContactForceTask per stance foot), 0 =
    # off. Its error is the force's per unit mass (N/kg = m/s^2), so w_force = w_com weighs a
    # force error as much as the CoM acceleration error it causes.
    w_force: float = 0.0


@dataclasses.dataclass(frozen=True)
class GaitParams:
    """Gait defaults (metres, seconds): a crawl's (all but double_support_duration) or a biped
    walk's (step_length, step_height, swing_duration as its single support,
    double_support_duration, zmp_offset; :mod:`wbid.walk_planning`)."""

    step_length: float = 0.1
    step_height: float = 0.07
    swing_duration: float = 0.6
    com_margin: float = 0.03
    com_shift_duration: float = 0.6
    double_support_duration: float = 0.2
    zmp_offset: float = 0.0


@dataclasses.dataclass(frozen=True)
class RobotConfig:
    """One robot: model files, feet, contact and controller defaults.

    Attributes:
        name: short name ("hyq", "solo12", "go2").
        urdf: URDF path relative to ``robots_dir``.
        foot_frames: Pinocchio frame names of the feet, in crawl (swing) order (none for a fixed
            base).
        base: "free" (a free-flyer root joint: legged robots) or "fixed" (the URDF root welded to
            the world: arms; no feet, no trunk).
        foot_radius: radius of the foot contact sphere centred at each foot frame (m); for
            soles 0 (the foot frame is on the sole's contact surface).
        trunk_link: URDF link whose collision geometry may touch the ground.
        srdf: SRDF path relative to ``robots_dir``, or None (then ``reference_joints`` gives
            the standing posture).
        reference: name of the SRDF group_state used as the standing posture.
        reference_joints: ((joint name, angle), ...) of the standing posture: over the SRDF
            state, or over the neutral configuration (0) when there is no SRDF.
        foot_offset: centre of the foot sphere (or of the sole) in the URDF foot frame (m), the
            same for every foot; the cleaned URDF moves the foot frames there (see
            :func:`clean_urdf`).
        foot_shape: "sphere" (point feet: a sphere of ``foot_radius`` at each foot frame, a
            :class:`wbid.PointContact`), "urdf" (point feet whose simulated shape is the foot
            link's own URDF collision geometry, a sphere or a mesh; ``foot_radius`` its frame's
            height above the ground it stands on) or "sole" (flat feet: a ``sole_size``
            rectangle in the foot frame's xy plane centred at its origin, the frame's z axis the
            sole's normal, a :class:`wbid.SurfaceContact`).
        sole_size: (length along the foot frame's x, width along its y) of a sole (m).
        extra_frames: ((name, parent link, (x, y, z)), ...) fixed frames the cleaned URDF adds
            (massless links on fixed joints), e.g. a sole frame under an ankle link that carries
            a revolute joint (such a link cannot be moved by ``foot_offset``).
        hand_frames: frames of the hands, the first one the default of ``wbid reach``.
        joints: effort / velocity limits replacing the URDF's (:mod:`wbid.joint_overrides`).
        friction: Coulomb friction coefficient of the foot/ground contact.
        base_height_offset: extra height added to the nominal base height (m), relative to the
            reference configuration with the feet touching the ground.
        controller: task weights and gains.
        walk_controller: the walk's changes to ``controller`` (a ``[walk_controller]`` table of
            its fields): :attr:`walk_gains`.
        gait: gait defaults (a crawl's or a biped walk's).
        trot: a dynamic gait's defaults (a ``[trot]`` table of :class:`wbid.gait.TrotParams` and
            :class:`wbid.trot_mpc.MpcParams` fields, e.g. period, step_height, horizon).
        trot_controller: the dynamic gait's changes to ``controller`` (:attr:`trot_gains`).
        checks: pass/fail thresholds of a simulated walk or stand (:mod:`wbid.checks`).
        trot_checks: those of a dynamic gait (``[trot_checks]``, default :data:`TROT_CHECKS`).
        robots_dir: example-robot-data robots folder the relative paths refer to.
    """

    name: str
    urdf: str
    foot_frames: tuple[str, ...] = ()
    trunk_link: str = ""
    base: str = "free"
    foot_radius: float = 0.0
    srdf: str | None = None
    reference: str = "standing"
    reference_joints: tuple[tuple[str, float], ...] = ()
    foot_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    foot_shape: str = "sphere"
    sole_size: tuple[float, float] | None = None
    extra_frames: tuple[tuple[str, str, tuple[float, float, float]], ...] = ()
    hand_frames: tuple[str, ...] = ()
    joints: JointOverrides = dataclasses.field(default_factory=JointOverrides)
    friction: float = 0.8
    base_height_offset: float = 0.0
    controller: ControllerGains = dataclasses.field(default_factory=ControllerGains)
    walk_controller: tuple[tuple[str, float], ...] = ()
    gait: GaitParams = dataclasses.field(default_factory=GaitParams)
    checks: RunChecks = dataclasses.field(default_factory=RunChecks)
    trot: tuple[tuple[str, Any], ...] = ()
    trot_controller: tuple[tuple[str, float], ...] = ()
    trot_checks: Optional[RunChecks] = None
    robots_dir: pathlib.Path = dataclasses.field(default_factory=example_robot_data_dir)

    @property
    def urdf_path(self) -> pathlib.Path:
        return self.robots_dir / self.urdf

    @property
    def srdf_path(self) -> pathlib.Path | None:
        return self.robots_dir / self.srdf if self.srdf is not None else None

    def urdf_text(self) -> str:
        """Cleaned URDF text (see :func:`clean_urdf`), shared by Pinocchio and MuJoCo, with the
        config's joint-limit overrides and foot offset applied."""
        return clean_urdf(self.urdf_path, self.robots_dir, joints=self.joints,
                          foot_frames=self.foot_frames, foot_offset=self.foot_offset,
                          extra_frames=self.extra_frames)

    @property
    def walk_gains(self) -> ControllerGains:
        """The walk's gains: ``controller`` with the ``walk_controller`` changes (e.g. a humanoid
        walks without the angular momentum damping that steadies its reach)."""
        return dataclasses.replace(self.controller, **dict(self.walk_controller))

    @property
    def trot_gains(self) -> ControllerGains:
        """A dynamic gait's gains: ``controller`` with the ``trot_controller`` changes (e.g. the
        MPC's forces tracked, ``w_force``)."""
        return dataclasses.replace(self.controller, **dict(self.trot_controller))

    @property
    def fixed_base(self) -> bool:
        return self.base == "fixed"

    @property
    def has_soles(self) -> bool:
        return self.foot_shape == "sole"


#: The pass/fail thresholds of a dynamic gait (``wbid trot``) for a config without a
#: ``[trot_checks]`` table: the CoM lags the commanded path by centimetres at speed (the command
#: is tracked in velocity), so the CoM bounds are the walk's × ≈ 15.
TROT_CHECKS = RunChecks(max_com_err_xy_rms=0.05, max_com_err_xy=0.1, max_foot_slip=0.03)


def _trot_table(table, path) -> tuple:
    """The ``[trot]`` table as sorted (key, value) pairs; unknown keys raise ValueError."""
    from .gait.trot import TrotParams
    from .trot_mpc import MpcParams

    known = {f.name for f in dataclasses.fields(TrotParams)} | {f.name for f in dataclasses.fields(MpcParams)}
    unknown = set(table) - known
    if unknown:
        raise ValueError(f"{path}: unknown keys in [trot]: {sorted(unknown)} (known: {sorted(known)})")
    return tuple(sorted((k, tuple(v) if isinstance(v, list) else v) for k, v in table.items()))


def available_configs() -> list[str]:
    """Names of the bundled robot configurations."""
    return sorted(p.stem for p in CONFIG_DIR.glob("*.toml"))


def load_config(name_or_path: str | pathlib.Path) -> RobotConfig:
    """Load a robot configuration by bundled name ("hyq", "solo12", "go2") or TOML path.

    TOML layout: top-level keys of :class:`RobotConfig` (``foot_frames`` a list) plus optional
    ``[controller]``, ``[walk_controller]``, ``[gait]``, ``[trot]``, ``[trot_controller]``, ``[checks]``,
    ``[trot_checks]``, ``[joints]`` and ``[reference_joints]`` tables;
    unknown or missing required keys raise ValueError, a ``reference`` the SRDF does not define
    raises KeyError. Every key: docs/robot_configs.md.
    """
    path = pathlib.Path(name_or_path)
    if not path.suffix and (CONFIG_DIR / f"{name_or_path}.toml").is_file():
        path = CONFIG_DIR / f"{name_or_path}.toml"
    if not path.is_file():
        raise FileNotFoundError(
            f"robot config {name_or_path!r} not found (bundled: {available_configs()})"
        )
    with open(path, "rb") as f:
        data = tomllib.load(f)
    controller = ControllerGains(**data.pop("controller", {}))
    walk_controller = data.pop("walk_controller", {})
    dataclasses.replace(controller, **walk_controller)  # unknown keys: TypeError now
    data["walk_controller"] = tuple(sorted((k, float(v)) for k, v in walk_controller.items()))
    gait = GaitParams(**data.pop("gait", {}))
    trot_controller = data.pop("trot_controller", {})
    dataclasses.replace(controller, **trot_controller)  # unknown keys: TypeError now
    data["trot_controller"] = tuple(sorted((k, float(v)) for k, v in trot_controller.items()))
    data["trot"] = _trot_table(data.pop("trot", {}), path)
    if "trot_checks" in data:
        data["trot_checks"] = RunChecks.from_table(data.pop("trot_checks"), source=path)
    checks = RunChecks.from_table(data.pop("checks", {}), source=path)  # pass/fail thresholds
    joints = JointOverrides.from_table(data.pop("joints", {}), source=path)
    fields = {f.name for f in dataclasses.fields(RobotConfig)}
    unknown = set(data) - fields
    if unknown:
        raise ValueError(f"{path}: unknown keys {sorted(unknown)}")
    base = data.setdefault("base", "free")
    if base not in ("free", "fixed"):
        raise ValueError(f"{path}: base must be \"free\" or \"fixed\", got {base!r}")
    required = _REQUIRED_KEYS if base == "free" else ("urdf",)
    missing = [k for k in required if k not in data]
    if missing:
        raise ValueError(f"{path}: missing required keys {missing}")
    if base == "fixed" and (data.get("foot_frames") or "trunk_link" in data):
        raise ValueError(f"{path}: a fixed base has no foot_frames or trunk_link")
    data.setdefault("name", path.stem)
    data["foot_frames"] = tuple(data.get("foot_frames", ()))
    data["hand_frames"] = tuple(data.get("hand_frames", ()))
    _convert_model_keys(data, path)
    if base == "free":
        _convert_foot_keys(data, path)
    if "robots_dir" in data:
        data["robots_dir"] = pathlib.Path(data["robots_dir"])
    cfg = RobotConfig(controller=controller, gait=gait, checks=checks, joints=joints, **data)
    for p in (cfg.urdf_path, cfg.srdf_path):
        if p is not None and not p.is_file():
            raise FileNotFoundError(f"{path}: model file {p} does not exist")
    if cfg.srdf is not None:
        srdf_state_names(cfg)  # KeyError now, not at the first simulation, for a wrong reference
    elif not cfg.reference_joints:
        raise ValueError(f"{path}: no srdf: give the standing posture as a [reference_joints] table")
    return cfg


_REQUIRED_KEYS = ("urdf", "foot_frames", "trunk_link")
_FOOT_SHAPES = ("sphere", "sole", "urdf")


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _convert_foot_keys(data: dict, path: pathlib.Path) -> None:
    """foot_shape / foot_radius / sole_size / extra_frames: checked, converted (in place)."""
    shape = data.setdefault("foot_shape", "sphere")
    if shape not in _FOOT_SHAPES:
        raise ValueError(f"{path}: foot_shape must be one of {list(_FOOT_SHAPES)}, got {shape!r}")
    if shape in ("sphere", "urdf"):
        if "foot_radius" not in data:
            raise ValueError(f"{path}: missing required key 'foot_radius' (point feet: the frame's "
                             "height above the ground it stands on)")
        if "sole_size" in data:
            raise ValueError(f"{path}: sole_size needs foot_shape = \"sole\"")
    else:
        size = data.get("sole_size")
        if not (isinstance(size, list) and len(size) == 2 and all(_is_number(x) and x > 0 for x in size)):
            raise ValueError(f"{path}: foot_shape = \"sole\" needs sole_size = [length, width] "
                             f"(m, > 0), got {size!r}")
        data["sole_size"] = (float(size[0]), float(size[1]))
        if data.get("foot_radius", 0.0) != 0.0:
            raise ValueError(f"{path}: foot_radius must be 0 (or absent) for soles: the foot frame "
                             "is on the sole's surface")
    table = data.get("extra_frames", {})
    frames = []
    for name, spec in table.items():
        xyz = spec.get("xyz", [0.0, 0.0, 0.0]) if isinstance(spec, dict) else None
        if not (isinstance(spec, dict) and isinstance(spec.get("parent"), str)
                and set(spec) <= {"parent", "xyz"} and isinstance(xyz, list) and len(xyz) == 3
                and all(_is_number(x) for x in xyz)):
            raise ValueError(f"{path}: extra_frames.{name} must be {{ parent = \"link\", "
                             f"xyz = [x, y, z] }}, got {spec!r}")
        frames.append((str(name), spec["parent"], tuple(float(x) for x in xyz)))
    data["extra_frames"] = tuple(frames)


def _convert_model_keys(data: dict, path: pathlib.Path) -> None:
    """TOML values -> RobotConfig field types for reference_joints and foot_offset (in place)."""
    if "reference_joints" in data:
        table = data["reference_joints"]
        if not isinstance(table, dict) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in table.values()):
            raise ValueError(f"{path}: reference_joints must be a table of joint name = angle")
        data["reference_joints"] = tuple((str(k), float(v)) for k, v in table.items())
    if "foot_offset" in data:
        off = data["foot_offset"]
        if not (isinstance(off, list) and len(off) == 3
                and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in off)):
            raise ValueError(f"{path}: foot_offset must be [x, y, z] (m), got {off!r}")
        data["foot_offset"] = tuple(float(x) for x in off)


# --------------------------------------------------------------------------------------------
# Pinocchio model and reference posture
# --------------------------------------------------------------------------------------------


def build_model(config: RobotConfig, urdf_text: str | None = None):
    """Pinocchio model built from the cleaned URDF text (default ``config.urdf_text()``), with a
    free-flyer root joint unless the config's base is fixed."""
    import pinocchio as pin

    text = config.urdf_text() if urdf_text is None else urdf_text
    if config.fixed_base:
        return pin.buildModelFromXML(text)
    return pin.buildModelFromXML(text, pin.JointModelFreeFlyer())


def srdf_state_names(config: RobotConfig) -> list[str]:
    """Names of the SRDF's ``group_state`` elements; KeyError naming them if
    ``config.reference`` is not one (read with ElementTree: cheap enough for load_config)."""
    names = [gs.get("name") for gs in ET.parse(config.srdf_path).getroot().iter("group_state")]
    if config.reference not in names:
        raise KeyError(f"{config.srdf}: no group_state {config.reference!r} (valid: {names})")
    return names


def _set_joint_angles(model, q: np.ndarray, angles, source: str) -> None:
    """q[joint] = angle for each (name, angle); a continuous joint (nq 2) stores cos, sin."""
    for name, angle in angles:
        if not model.existJointName(name):
            raise KeyError(f"{source}: no joint {name!r} in the model")
        joint = model.joints[model.getJointId(name)]
        if joint.nq == 1:
            q[joint.idx_q] = angle
        elif joint.nq == 2 and joint.nv == 1:
            q[joint.idx_q:joint.idx_q + 2] = (np.cos(angle), np.sin(angle))
        else:
            raise ValueError(f"{source}: joint {name!r} is not a 1-dof joint")


def reference_configuration(config: RobotConfig, model=None) -> np.ndarray:
    """Standing configuration q (Pinocchio convention): the SRDF group_state
    ``config.reference`` (the neutral configuration when there is no SRDF) with
    ``config.reference_joints`` written over it, and the base height shifted so that the
    lowest foot sphere touches z = 0 exactly (its centre at z = ``config.foot_radius``), or the
    lowest sole corner.

    ``base_height_offset`` is *not* added (it is a controller target, see RobotConfig).
    Raises KeyError naming the SRDF's states if ``config.reference`` is not one of them.
    """
    import pinocchio as pin

    if model is None:
        model = build_model(config)
    if config.srdf is not None:
        srdf_state_names(config)
        pin.loadReferenceConfigurations(model, str(config.srdf_path), False)
        q = np.array(model.referenceConfigurations[config.reference], dtype=float)
    else:
        q = np.array(pin.neutral(model), dtype=float)
    _set_joint_angles(model, q, config.reference_joints, f"{config.name}: reference_joints")
    if config.fixed_base:
        return q
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    q[2] += config.foot_radius - min(_contact_heights(config, model, data))
    return q


def _contact_heights(config: RobotConfig, model, data) -> list[float]:
    """z of each foot frame, or of each sole corner (its contact points), after framesForwardKinematics."""
    frames = [data.oMf[model.getFrameId(f)] for f in config.foot_frames]
    if not config.has_soles:
        return [M.translation[2] for M in frames]
    half = np.array(config.sole_size) / 2
    corners = [np.array([sx * half[0], sy * half[1], 0.0]) for sx in (-1, 1) for sy in (-1, 1)]
    return [M.act(c)[2] for M in frames for c in corners]
