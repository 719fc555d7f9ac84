"""Plant-side perturbations of a simulated walk: pushes, payloads, floor friction, a step, a slope.

They act on the *simulated* robot and world only (the controller's model and its friction cone
are not told), and plug into :func:`wbid.walk.run_walk` (``disturbances=[...]``) through two
methods: ``setup(sim)``, called once after the settled start, and ``apply(sim, t, ref)``, called
every tick before ``sim.step`` with the planner's :class:`wbid.gait.GaitReference`. Each keeps
what it did in :meth:`record` (a JSON-friendly dict) for the campaign reports.

- :class:`Push`: a force on the trunk (``data.xfrc_applied`` of the root body, at its CoM)
  for ``duration`` s, starting at a time or at a fraction of a foot's n-th swing; direction in
  the world, in the heading frame, or sideways towards / away from a foot.
- :class:`Payload`: extra mass on the trunk, optionally off its CoM (``body_mass``,
  ``body_ipos``, ``body_inertia``, ``body_iquat`` changed consistently).
- :class:`FloorFriction`: the sliding friction coefficient of every foot/ground contact.
- :class:`StepTerrain`: the ground beyond a line x = x0 raised by a height. It needs a
  simulator whose ground is split at x0 (:meth:`StepTerrain.make_sim`).
- :class:`Slope`: an infinite inclined plane rising along a heading direction, built by tilting
  MuJoCo's gravity (``model.opt.gravity``) instead of the ground.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Optional, Sequence, Union

import mujoco
import numpy as np

__all__ = ["Push", "Payload", "FloorFriction", "StepTerrain", "Slope", "set_floor_friction", "ground_geoms",
           "PUSH_DIRECTIONS", "SLOPE_DIRECTIONS"]

# Named push directions in the heading frame (x forward, y left, z up).
_HEADING_DIRECTIONS = {
    "forward": (1.0, 0.0, 0.0), "backward": (-1.0, 0.0, 0.0), "left": (0.0, 1.0, 0.0),
    "right": (0.0, -1.0, 0.0), "up": (0.0, 0.0, 1.0), "down": (0.0, 0.0, -1.0),
}
#: Direction names :class:`Push` accepts (besides a 3-vector).
PUSH_DIRECTIONS = (*_HEADING_DIRECTIONS, "towards_foot", "away_from_foot")


def _base_yaw(sim) -> float:
    """Yaw of the simulated trunk (rad) from its rotation matrix."""
    R = sim.data.xmat[sim.base_body].reshape(3, 3)
    return math.atan2(R[1, 0], R[0, 0])


def _rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclasses.dataclass
class Push:
    """A constant force of ``magnitude`` N on the trunk's CoM for ``duration`` s.

    Trigger: at plan time ``time`` (s), or, with ``foot`` and ``phase`` (0..1), at that fraction
    of the foot's ``swing_index``-th swing (0 = its first), plus ``delay`` s (a campaign's
    timing jitter; may be negative). Exactly one of ``time`` and ``phase`` must be given.

    Direction, fixed when the push starts: a name of :data:`PUSH_DIRECTIONS` — "forward",
    "backward", "left", "right", "up", "down" in the heading frame of the simulated trunk (its
    yaw), or "towards_foot" / "away_from_foot": horizontal, perpendicular to the heading, on the
    side of ``foot`` (the lifted foot's side is where the support triangle is narrowest) — or a
    3-vector in ``frame`` "world" or "heading". ``angle`` (deg) turns it about the vertical
    (a campaign's direction jitter).

    :meth:`record`: triggered, start_tick, start_time, end_time, force (world, N), impulse (N s).
    """

    magnitude: float
    direction: Union[str, Sequence[float]] = "towards_foot"
    duration: float = 0.1
    time: Optional[float] = None
    foot: Optional[str] = None
    phase: Optional[float] = None
    swing_index: int = 0
    frame: str = "heading"
    angle: float = 0.0
    delay: float = 0.0

    def __post_init__(self):
        if not (math.isfinite(self.magnitude) and self.magnitude >= 0):
            raise ValueError(f"push magnitude must be >= 0 N, got {self.magnitude!r}")
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise ValueError(f"push duration must be > 0 s, got {self.duration!r}")
        if (self.time is None) == (self.phase is None):
            raise ValueError("a push needs exactly one trigger: time (s) or phase (0..1 of a foot's swing)")
        if self.phase is not None and not (0.0 <= self.phase <= 1.0 and self.foot):
            raise ValueError(f"a swing-phase push needs a foot and a phase in [0, 1], got "
                             f"foot={self.foot!r}, phase={self.phase!r}")
        if isinstance(self.direction, str):
            if self.direction not in PUSH_DIRECTIONS:
                raise ValueError(f"push direction {self.direction!r}: not one of {PUSH_DIRECTIONS} or a 3-vector")
            if self.direction in ("towards_foot", "away_from_foot") and not self.foot:
                raise ValueError(f"push direction {self.direction!r} needs a foot")
        else:
            vec = np.asarray(self.direction, dtype=float)
            if vec.shape != (3,) or not np.all(np.isfinite(vec)) or np.linalg.norm(vec) == 0:
                raise ValueError(f"push direction must be a nonzero finite 3-vector, got {self.direction!r}")
        if self.frame not in ("world", "heading"):
            raise ValueError(f"push frame must be 'world' or 'heading', got {self.frame!r}")
        self._swings_seen: list[int] = []  # step indices of the foot's swings seen so far
        self._start: Optional[float] = None
        self._force = np.zeros(3)
        self._applied = np.zeros(3)
        self._start_tick: Optional[int] = None

    def setup(self, sim) -> None:
        if self.foot is not None and self.foot not in sim.foot_frames:
            raise ValueError(f"push foot {self.foot!r} is not one of {list(sim.foot_frames)}")

    def _trigger_time(self, t: float, ref) -> Optional[float]:
        """Start time of the push once it is known (None before)."""
        if self.time is not None:
            return self.time + self.delay
        ph = ref.phase
        if ph.kind != "swing" or ref.swing_foot != self.foot:
            return None
        if ph.step not in self._swings_seen:
            self._swings_seen.append(ph.step)
        if self._swings_seen.index(ph.step) != self.swing_index:
            return None
        return ph.t0 + self.phase * ph.duration + self.delay

    def _world_direction(self, sim) -> np.ndarray:
        yaw = _base_yaw(sim)
        if isinstance(self.direction, str) and self.direction in ("towards_foot", "away_from_foot"):
            lateral = _rot_z(yaw) @ np.array([0.0, 1.0, 0.0])
            side = sim.foot_positions()[self.foot] - sim.data.subtree_com[sim.base_body]
            sign = 1.0 if float(side @ lateral) >= 0 else -1.0
            d = sign * lateral * (1.0 if self.direction == "towards_foot" else -1.0)
        elif isinstance(self.direction, str):
            d = _rot_z(yaw) @ np.array(_HEADING_DIRECTIONS[self.direction])
        else:
            d = np.asarray(self.direction, dtype=float)
            d = d / np.linalg.norm(d)
            if self.frame == "heading":
                d = _rot_z(yaw) @ d
        return _rot_z(math.radians(self.angle)) @ d

    def apply(self, sim, t: float, ref) -> None:
        if self._start is None:
            start = self._trigger_time(t, ref)
            # a swing trigger is known only once the swing starts: a start in the past (negative
            # delay) begins now
            if start is None or t < start - 1e-9:
                return
            self._start = t
            self._start_tick = int(round(t / sim.timestep))
            self._force = self.magnitude * self._world_direction(sim)
        on = t < self._start + self.duration - 1e-9
        want = self._force if on else np.zeros(3)
        # add only this push's own contribution: other disturbances may push the trunk too
        sim.data.xfrc_applied[sim.base_body, :3] += want - self._applied
        self._applied = want.copy()

    def record(self) -> dict:
        started = self._start is not None
        return {
            "type": "push", "triggered": started, "start_tick": self._start_tick,
            "start_time": self._start, "end_time": self._start + self.duration if started else None,
            "force": [float(x) for x in self._force] if started else None,
            "impulse": self.magnitude * self.duration if started else 0.0,
            "foot": self.foot, "angle": self.angle, "delay": self.delay,
        }


def _inertia_matrix(model, body: int) -> np.ndarray:
    """Inertia of ``body`` about its CoM, in the body frame (3x3)."""
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, model.body_iquat[body])
    R = R.reshape(3, 3)
    return R @ np.diag(model.body_inertia[body]) @ R.T


def _shifted(inertia: np.ndarray, mass: float, d: np.ndarray) -> np.ndarray:
    """Parallel-axis theorem: inertia about a point at -d from the CoM (d = CoM − point)."""
    return inertia + mass * (float(d @ d) * np.eye(3) - np.outer(d, d))


@dataclasses.dataclass
class Payload:
    """``mass`` kg added to the simulated trunk (the root body) at ``offset`` (m, trunk axes)
    from the trunk's CoM: a point mass, or a solid sphere of ``radius`` m. The trunk's mass,
    CoM (``body_ipos``) and inertia (``body_inertia`` + ``body_iquat``, principal axes) are
    recomputed about the new CoM (parallel-axis theorem), then ``mj_setConst`` updates MuJoCo's
    derived constants. The controller's Pinocchio model is not changed: that is the point."""

    mass: float
    offset: Sequence[float] = (0.0, 0.0, 0.0)
    radius: float = 0.0

    def __post_init__(self):
        if not (math.isfinite(self.mass) and self.mass >= 0):
            raise ValueError(f"payload mass must be >= 0 kg, got {self.mass!r}")
        off = np.asarray(self.offset, dtype=float)
        if off.shape != (3,) or not np.all(np.isfinite(off)):
            raise ValueError(f"payload offset must be a finite 3-vector (m), got {self.offset!r}")
        if not (math.isfinite(self.radius) and self.radius >= 0):
            raise ValueError(f"payload radius must be >= 0 m, got {self.radius!r}")
        self._record: dict = {"type": "payload", "mass": self.mass, "applied": False}

    def setup(self, sim) -> None:
        m, b = sim.model, sim.base_body
        M, c = float(m.body_mass[b]), m.body_ipos[b].copy()
        p = c + np.asarray(self.offset, dtype=float)
        total = M + self.mass
        c_new = (M * c + self.mass * p) / total
        own = (0.4 * self.mass * self.radius**2) * np.eye(3)  # solid sphere about its centre
        inertia = _shifted(_inertia_matrix(m, b), M, c - c_new) + _shifted(own, self.mass, p - c_new)
        values, vectors = np.linalg.eigh(inertia)
        if np.linalg.det(vectors) < 0:  # a rotation, not a reflection
            vectors[:, 0] *= -1
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, vectors.ravel())
        m.body_mass[b] = total
        m.body_ipos[b] = c_new
        m.body_inertia[b] = values
        m.body_iquat[b] = quat
        mujoco.mj_setConst(m, mujoco.MjData(m))  # subtree masses etc.; a scratch data keeps the state
        mujoco.mj_forward(m, sim.data)
        sim.total_mass = float(m.body_subtreemass[b])
        self._record = {"type": "payload", "mass": self.mass, "applied": True,
                        "offset": [float(x) for x in self.offset], "trunk_mass": [M, total],
                        "total_mass": sim.total_mass, "com_shift": [float(x) for x in c_new - c]}

    def apply(self, sim, t: float, ref) -> None:
        pass

    def record(self) -> dict:
        return dict(self._record)


def ground_geoms(model) -> list[int]:
    """Ids of the colliding geoms of the world body (the floor plane or the ground boxes)."""
    return [g for g in range(model.ngeom)
            if model.geom_bodyid[g] == 0 and (model.geom_contype[g] or model.geom_conaffinity[g])]


def set_floor_friction(model, mu: float) -> list[int]:
    """Make every ground contact's sliding friction ``mu``; returns the geoms changed.

    MuJoCo takes a contact's friction from the geom of higher ``priority`` (wbid's ground has
    priority 1), and the element-wise maximum of the two geoms' when the priorities are equal.
    Setting ``mu`` on the ground geoms *and* on every robot geom that collides makes the
    contact's μ exactly ``mu`` under either rule (torsional and rolling friction are kept)."""
    if not (math.isfinite(mu) and mu > 0):
        raise ValueError(f"floor friction must be > 0, got {mu!r}")
    changed = [g for g in range(model.ngeom) if model.geom_contype[g] or model.geom_conaffinity[g]]
    for g in changed:
        model.geom_friction[g, 0] = mu
    return changed


@dataclasses.dataclass
class FloorFriction:
    """The floor's Coulomb coefficient ``mu`` in MuJoCo (see :func:`set_floor_friction`); the
    controller keeps the robot config's ``friction`` for its cones."""

    mu: float

    def __post_init__(self):
        if not (math.isfinite(self.mu) and self.mu > 0):
            raise ValueError(f"floor friction must be > 0, got {self.mu!r}")
        self._geoms: list[int] = []

    def setup(self, sim) -> None:
        self._geoms = set_floor_friction(sim.model, self.mu)

    def apply(self, sim, t: float, ref) -> None:
        pass

    def record(self) -> dict:
        return {"type": "floor_friction", "mu": self.mu, "geoms": len(self._geoms)}


@dataclasses.dataclass
class StepTerrain:
    """The ground at x > ``x0`` (world, m) raised by ``height`` m (negative: a step down).

    The simulator must have its ground split at x0: build it with :meth:`make_sim` (a rigid
    patch for x > x0, so the ground is a grid of boxes, see :mod:`wbid.sim.ground`); ``setup``
    raises the boxes beyond x0. The walk's planner does not know the step (footholds stay at
    the lift-off height): stepping up relies on its early-touchdown detection.
    """

    x0: float
    height: float

    EXTENT = 50.0  # half size of the ground grid (m), as in wbid.sim.ground

    def __post_init__(self):
        if not (math.isfinite(self.x0) and math.isfinite(self.height)):
            raise ValueError(f"step x0 and height must be finite, got {self.x0!r}, {self.height!r}")
        self._raised: list[int] = []

    def make_sim(self, config, **sim_kw):
        """A :class:`~wbid.sim.MujocoSim` of ``config`` with its ground split at x0."""
        from .ground import GroundPatch
        from .mujoco_sim import MujocoSim

        patch = GroundPatch((self.x0, self.EXTENT), (-self.EXTENT, self.EXTENT), None)
        return MujocoSim(config, patches=[patch], **sim_kw)

    def setup(self, sim) -> None:
        m = sim.model
        ground = ground_geoms(m)
        boxes = [g for g in ground if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX]
        beyond = [g for g in boxes if m.geom_pos[g, 0] - m.geom_size[g, 0] >= self.x0 - 1e-9]
        if not beyond or len(beyond) == len(boxes):
            raise ValueError(f"the simulator's ground is not split at x0 = {self.x0} m: build it "
                             "with StepTerrain.make_sim(config)")
        feet_x = max(p[0] for p in sim.foot_positions().values())
        if feet_x + sim.config.foot_radius > self.x0:
            raise ValueError(f"step at x0 = {self.x0} m is under the robot (front foot at {feet_x:.3f} m)")
        for g in beyond:
            m.geom_pos[g, 2] += self.height
        mujoco.mj_forward(m, sim.data)  # geom poses in data (collisions recompute them anyway)
        self._raised = beyond

    def apply(self, sim, t: float, ref) -> None:
        pass

    def record(self) -> dict:
        return {"type": "step", "x0": self.x0, "height": self.height, "boxes": len(self._raised)}


#: Named uphill directions of :class:`Slope` in the heading frame: degrees about the vertical
#: from the trunk's forward axis (counter-clockwise, seen from above).
SLOPE_DIRECTIONS = {"forward": 0.0, "left": 90.0, "backward": 180.0, "right": -90.0}


@dataclasses.dataclass
class Slope:
    """An inclined plane of ``angle`` degrees rising along ``direction``: a name of
    :data:`SLOPE_DIRECTIONS` or an angle (deg) about the vertical from the trunk's heading at
    setup, counter-clockwise (90 = "left"). A negative ``angle`` descends that way.

    Built by rotating MuJoCo's gravity (``sim.model.opt.gravity``) in :meth:`setup` about the
    horizontal axis ẑ × u (u: the uphill direction) by ``angle``, its magnitude kept: on flat
    ground this is physically the same as an infinite inclined plane (the ground, the robot
    and gravity turned together; the floor's friction cone is unchanged), with the simulator's
    world being the slope's frame. It starts at once at setup (after the settled start, at the
    beginning of the initial dwell). Only the plant sees it: the controller's model keeps
    gravity along −z of its world, an unmodelled slope, as for a robot that does not know the
    terrain. On the true state the controller therefore plans and tracks as on level ground
    and its gravity compensation misses the component ``|g| sin(angle)`` along the plane (a
    constant downhill force of ``m |g| sin(angle)`` on the robot). The simulated IMU
    (:mod:`wbid.sim.sensors`) reads MuJoCo's accelerations (``cacc`` includes the gravity set
    here), so its accelerometer measures the tilted gravity. The EKF (gravity along −z of its
    frame) could take the extra horizontal specific force as a roll/pitch of the trunk or as an
    accelerometer bias; with the leg kinematics holding the attitude it takes it as a bias:
    measured on HyQ's EKF crawl up 10° and 20° (``run_walk(estimator="ekf", seed=1)``, 0.15 m),
    the estimated bias takes 98 % of ``|g| sin(angle)`` within 0.5 s and the estimated trunk
    z axis stays within 5° of the simulator's (0.1° on flat ground), so on the estimated state
    too the controller works in the slope's frame, not knowing the slope.

    :meth:`record`: angle, direction, the uphill direction (world) and the gravity vector set.
    """

    angle: float
    direction: Union[str, float] = "forward"

    MAX_ANGLE = 45.0  # deg: |angle| must be below this

    def __post_init__(self):
        if not (isinstance(self.angle, (int, float)) and math.isfinite(self.angle)
                and abs(self.angle) < self.MAX_ANGLE):
            raise ValueError(f"slope angle must be a finite number of degrees with |angle| < {self.MAX_ANGLE:g}, "
                             f"got {self.angle!r}")
        if isinstance(self.direction, str):
            if self.direction not in SLOPE_DIRECTIONS:
                raise ValueError(f"slope direction {self.direction!r}: not one of {tuple(SLOPE_DIRECTIONS)} "
                                 "or an angle (deg)")
        elif isinstance(self.direction, bool) or not (isinstance(self.direction, (int, float))
                                                       and math.isfinite(self.direction)):
            raise ValueError(f"slope direction must be one of {tuple(SLOPE_DIRECTIONS)} or a finite angle (deg), "
                             f"got {self.direction!r}")
        self._uphill: Optional[np.ndarray] = None
        self._gravity: Optional[np.ndarray] = None

    def _heading_angle(self) -> float:
        """The uphill direction in the heading frame (deg)."""
        return SLOPE_DIRECTIONS[self.direction] if isinstance(self.direction, str) else float(self.direction)

    def setup(self, sim) -> None:
        yaw = _base_yaw(sim) + math.radians(self._heading_angle())
        u = np.array([math.cos(yaw), math.sin(yaw), 0.0])  # uphill, horizontal
        axis = np.cross([0.0, 0.0, 1.0], u)
        rot = np.zeros(9)
        quat = np.zeros(4)
        mujoco.mju_axisAngle2Quat(quat, axis, math.radians(self.angle))
        mujoco.mju_quat2Mat(rot, quat)
        g = rot.reshape(3, 3) @ np.asarray(sim.model.opt.gravity, dtype=float)
        sim.model.opt.gravity[:] = g
        mujoco.mj_forward(sim.model, sim.data)
        self._uphill, self._gravity = u, g

    def apply(self, sim, t: float, ref) -> None:
        pass

    def record(self) -> dict:
        applied = self._gravity is not None
        return {"type": "slope", "angle": self.angle, "direction": self.direction, "applied": applied,
                "uphill": [float(x) for x in self._uphill] if applied else None,
                "gravity": [float(x) for x in self._gravity] if applied else None}
