"""Robot descriptions used by wbid: configuration files, URDF cleaning, reference postures.

Conventions (Pinocchio, used throughout wbid):
    q = [p_world (3), quaternion (x, y, z, w), joint angles]
    v = [base linear velocity in the LOCAL (base) frame, base angular velocity LOCAL, joint rates]

Robot configurations live in ``wbid/robot_configs/<name>.toml``; URDF/SRDF paths there are
relative to the example-robot-data ``robots`` folder (see :func:`example_robot_data_dir`).

The single source of truth for the robot model is :func:`clean_urdf`: the same cleaned URDF text
must be given to Pinocchio and to MuJoCo, otherwise their dynamics differ.
"""

from __future__ import annotations

import dataclasses
import pathlib
import sys
import tomllib
import xml.etree.ElementTree as ET

import numpy as np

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
]

CONFIG_DIR = pathlib.Path(__file__).resolve().parent / "robot_configs"
_ERD_SUBPATH = pathlib.Path("cmeel.prefix", "share", "example-robot-data", "robots")

# Minimum principal moment given to a degenerate inertia tensor (kg m^2).
_MIN_INERTIA = 1e-8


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


@dataclasses.dataclass(frozen=True)
class GaitParams:
    """Static crawl gait defaults (metres, seconds)."""

    step_length: float = 0.1
    step_height: float = 0.07
    swing_duration: float = 0.6
    com_margin: float = 0.03
    com_shift_duration: float = 0.6


@dataclasses.dataclass(frozen=True)
class RobotConfig:
    """One robot: model files, feet, contact and controller defaults.

    Attributes:
        name: short name ("hyq", "solo12", "go2").
        urdf: URDF path relative to ``robots_dir``.
        srdf: SRDF path relative to ``robots_dir``.
        reference: name of the SRDF group_state used as the standing posture.
        foot_frames: Pinocchio frame names of the feet, in crawl (swing) order.
        foot_radius: radius of the foot contact sphere centred at each foot frame (m).
        trunk_link: URDF link whose collision geometry may touch the ground.
        friction: Coulomb friction coefficient of the foot/ground contact.
        base_height_offset: extra height added to the nominal base height (m), relative to the
            reference configuration with the feet touching the ground.
        controller: task weights and gains.
        gait: crawl gait defaults.
        robots_dir: example-robot-data robots folder the relative paths refer to.
    """

    name: str
    urdf: str
    srdf: str
    reference: str
    foot_frames: tuple[str, ...]
    foot_radius: float
    trunk_link: str
    friction: float = 0.8
    base_height_offset: float = 0.0
    controller: ControllerGains = dataclasses.field(default_factory=ControllerGains)
    gait: GaitParams = dataclasses.field(default_factory=GaitParams)
    robots_dir: pathlib.Path = dataclasses.field(default_factory=example_robot_data_dir)

    @property
    def urdf_path(self) -> pathlib.Path:
        return self.robots_dir / self.urdf

    @property
    def srdf_path(self) -> pathlib.Path:
        return self.robots_dir / self.srdf

    def urdf_text(self) -> str:
        """Cleaned URDF text (see :func:`clean_urdf`), shared by Pinocchio and MuJoCo."""
        return clean_urdf(self.urdf_path, self.robots_dir)


def available_configs() -> list[str]:
    """Names of the bundled robot configurations."""
    return sorted(p.stem for p in CONFIG_DIR.glob("*.toml"))


def load_config(name_or_path: str | pathlib.Path) -> RobotConfig:
    """Load a robot configuration by bundled name ("hyq", "solo12", "go2") or TOML path.

    TOML layout: top-level keys of :class:`RobotConfig` (``foot_frames`` a list) plus optional
    ``[controller]`` and ``[gait]`` tables; unknown keys raise ValueError.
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
    gait = GaitParams(**data.pop("gait", {}))
    fields = {f.name for f in dataclasses.fields(RobotConfig)}
    unknown = set(data) - fields
    if unknown:
        raise ValueError(f"{path}: unknown keys {sorted(unknown)}")
    data.setdefault("name", path.stem)
    data["foot_frames"] = tuple(data["foot_frames"])
    if "robots_dir" in data:
        data["robots_dir"] = pathlib.Path(data["robots_dir"])
    cfg = RobotConfig(controller=controller, gait=gait, **data)
    for p in (cfg.urdf_path, cfg.srdf_path):
        if not p.is_file():
            raise FileNotFoundError(f"{path}: model file {p} does not exist")
    return cfg


# --------------------------------------------------------------------------------------------
# URDF cleaning
# --------------------------------------------------------------------------------------------

_MUJOCO_COMPILER = {
    "discardvisual": "false",
    "fusestatic": "true",
    "strippath": "false",
    "balanceinertia": "true",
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


def clean_urdf(path: str | pathlib.Path, robots_dir: str | pathlib.Path | None = None) -> str:
    """Return the cleaned URDF text given to *both* Pinocchio and MuJoCo.

    - ``package://example-robot-data/robots/X`` and ``package://<pkg>/X`` mesh URIs become
      absolute paths under ``robots_dir``; relative mesh paths become absolute (URDF folder).
    - Inertia tensors that are not positive definite (or break the triangle inequality) get
      their off-diagonal terms zeroed; if still degenerate, a small isotropic diagonal.
    - A ``<mujoco><compiler .../></mujoco>`` element keeps visuals, fuses static bodies and
      keeps absolute mesh paths (ignored by Pinocchio).
    - Gazebo/transmission elements are dropped (irrelevant to both libraries).
    """
    path = pathlib.Path(path)
    robots_dir = pathlib.Path(robots_dir) if robots_dir is not None else example_robot_data_dir()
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
    mj = ET.Element("mujoco")
    ET.SubElement(mj, "compiler", _MUJOCO_COMPILER)
    root.insert(0, mj)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode")


# --------------------------------------------------------------------------------------------
# Pinocchio model and reference posture
# --------------------------------------------------------------------------------------------


def build_model(config: RobotConfig):
    """Pinocchio model with a free-flyer root joint built from the cleaned URDF text."""
    import pinocchio as pin

    return pin.buildModelFromXML(config.urdf_text(), pin.JointModelFreeFlyer())


def reference_configuration(config: RobotConfig, model=None) -> np.ndarray:
    """Standing configuration q (Pinocchio convention) from the SRDF group_state
    ``config.reference``, with the base height shifted so that the lowest foot sphere touches
    z = 0 exactly (its centre at z = ``config.foot_radius``).

    ``base_height_offset`` is *not* added (it is a controller target, see RobotConfig).
    """
    import pinocchio as pin

    if model is None:
        model = build_model(config)
    pin.loadReferenceConfigurations(model, str(config.srdf_path), False)
    if config.reference not in model.referenceConfigurations:
        raise KeyError(
            f"{config.srdf}: no group_state {config.reference!r} "
            f"(have {list(model.referenceConfigurations.keys())})"
        )
    q = np.array(model.referenceConfigurations[config.reference], dtype=float)
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    z = [data.oMf[model.getFrameId(f)].translation[2] for f in config.foot_frames]
    q[2] += config.foot_radius - min(z)
    return q
