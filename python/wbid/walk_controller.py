"""WalkController: the whole-body controller of a crawling (or standing) quadruped.

:class:`WalkController` wraps a :class:`wbid.Controller` with the tasks of a crawl:

* CoM task (acceleration level :class:`wbid.CoMTask`, or force level :class:`wbid.CoMForceTask`),
* trunk orientation (:class:`wbid.FrameTask`, Orientation type, yaw follows the gait heading),
* swing-foot position (:class:`wbid.FrameTask`, Position type) for the swinging foot only; a
  sole's swing task is a Pose (the sole kept flat, its yaw the planner's ``swing_yaw``),
* posture (:class:`wbid.PostureTask`, the standing configuration, low weight),
* angular momentum damping (:class:`wbid.MomentumTask`) when the gains' ``w_momentum`` > 0
  (the humanoids': it stays at the CoM's level with priorities),
* an upper-body posture (:class:`wbid.PostureTask` on the joints that move no foot) when the
  gains' ``w_upper_posture`` > 0 (a walking humanoid's; the trunk's level with priorities),
* one :class:`wbid.PointContact` per stance foot, linearised friction cone (inner pyramid,
  μ = ``config.friction``), normal force in ``[0, load · f_nominal]``, and torque limits.

Contact switching (per tick, from the planner's :class:`~wbid.gait.GaitReference`):

* "unload": the stepping foot's maximum normal force is ``load · f_nominal`` (``load`` ramps
  smoothly 1 → 0), so its force goes to zero before the contact is removed (no torque jump);
* lift-off (first tick of "swing"): the contact is removed and the swing task added; its
  reference is the planner's swing trajectory plus the offset between the foot and its planned
  foothold at lift-off (a spherical foot rolls a few mm during stance), blended out over the
  swing;
* touchdown: :func:`wbid.walk.run_walk` reports it to the planner as soon as the simulator sees
  the swinging foot touch the ground in the second half of the swing (early touchdown, the plan
  is shifted), otherwise it happens at the planned end of the swing; the swing task is removed
  and the contact added back, its maximum normal force ramping 0 → f_nominal during "load".

The URDF joint damping and Coulomb friction, which MuJoCo applies and the controller's
rigid-body model lacks, are compensated (``D q̇`` and ``F tanh((q̇ + T q̈) / ε)``, ε = 0.05 rad/s,
T = 10 ms, added to the torques; :mod:`wbid.joint_friction` says why it is smoothed and
anticipated).
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from .gait import GaitReference
from .joint_friction import (
    FRICTION_EPS, FRICTION_LEAD, friction_compensation, joint_friction, urdf_joint_dynamics,
)
from .robots import ControllerGains, RobotConfig, load_config

__all__ = ["GRAVITY", "WalkController", "joint_damping"]

GRAVITY = 9.81


def _rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def joint_damping(urdf_text: str, joint_names: Sequence[str]) -> np.ndarray:
    """Viscous damping (N m s/rad) of each named joint from the URDF ``<dynamics damping>``
    (0 where absent). The simulator applies it (MuJoCo ``dof_damping``); the controller's
    rigid-body model does not, so :class:`WalkController` compensates it."""
    return urdf_joint_dynamics(urdf_text, joint_names, "damping")


def _upper_body_joints(urdf_text: str, feet: Sequence[str]) -> list[str]:
    """The actuated 1-DoF joints that move none of the ``feet`` frames (Pinocchio's supports)."""
    import pinocchio as pin

    model = pin.buildModelFromXML(urdf_text, pin.JointModelFreeFlyer())
    legs = {j for f in feet for j in model.supports[model.frames[model.getFrameId(f)].parentJoint]}
    return [model.names[j] for j in range(2, model.njoints) if j not in legs and model.joints[j].nv == 1]


def _formulation(name):
    import wbid

    if isinstance(name, wbid.FormulationType):
        return name
    key = str(name).lower()
    table = {"reduced": wbid.FormulationType.Reduced, "full": wbid.FormulationType.Full}
    if key not in table:
        raise ValueError(f"unknown formulation {name!r} (reduced | full)")
    return table[key]


class WalkController:
    """Whole-body controller of a crawling (or standing) quadruped.

    Args:
        config: robot configuration (or bundled name).
        sim_urdf_text: the cleaned URDF text the simulator uses (``sim.urdf_text``); by default
            ``config.urdf_text()`` (the same text).
        formulation: "reduced" | "full" (or a :class:`wbid.FormulationType`).
        solver: a QP backend of :func:`wbid.available_solvers` (default :func:`wbid.default_solver`).
        com_level: "acceleration" (CoMTask) or "force" (CoMForceTask).
        gains: task weights and gains (default ``config.controller``).
        force_regularization: weight of the contact-force regularisation (dimensionless: forces
            per robot weight, see :class:`wbid.ForceRegularization`). 0.5 lowers the CoM's
            acceleration by ≈ 0.5 / (3 g) = 17 mm/s² on three feet (0.17 mm of CoM height at
            kp = 100) and fixes the internal forces firmly: below ≈ 1e-4 a loaded stance foot
            of HyQ's crawl briefly leaves the ground now and then (569 ticks of 10,600 at 1e-8),
            and the compliant controller on 5 kN/m ground rolls 2.5× more at 0.05 than at 0.7.
        friction_margin: weight of the :class:`wbid.FrictionMarginTask` (0: off): tangential
            forces shared in proportion to the normal ones, so a foot being unloaded does not use
            its friction cone (on HyQ's crawl without it: |f_t|/f_n up to 0.64 on the unloading
            foot, where the motion needs ≈ 0.16).
        relaxation: when the hard QP has no solution, send the relaxed problem's torques
            (:class:`wbid.RelaxationSettings`) instead of the previous ones.
        f_nominal: maximum normal force of a fully loaded foot (N); default m·g.
        torque_limits: enforce the URDF effort limits in the QP (less the compensated Coulomb
            friction, which is added to its torques).
        damping_compensation: add ``D q̇`` (URDF joint damping, see :func:`joint_damping`) to the
            QP torques. The simulator damps the joints, the QP's model does not: uncompensated,
            0.1 N m s/rad on HyQ's light shanks (0.026 kg m²) gives ≈ 5 rad/s² of unmodelled
            knee deceleration during swings (the swing foot lags its reference by ≈ 5 mm and
            lands late).
        friction_compensation: add ``F tanh((q̇ + T q̈) / ε)`` (URDF Coulomb joint friction,
            MuJoCo's ``frictionloss``; q̈ the QP's joint accelerations; see
            :mod:`wbid.joint_friction`) to the QP torques. Uncompensated, Go1's 0.2 N m per
            joint makes the crawl's CoM error 1.8 mm RMS instead of 0.24 mm and the swing-foot
            error 16 mm instead of 0.6 mm.
        friction_eps: ε, velocity (rad/s) below which the friction compensation is ramped down
            (default :data:`wbid.joint_friction.FRICTION_EPS`, 0.05 rad/s).
        friction_lead: T (s), how far ahead the velocity deciding the friction's sign is
            predicted (default :data:`wbid.joint_friction.FRICTION_LEAD`, 10 ms).
        priorities: strict priorities instead of weights between the tasks (docs/hierarchy.md):
            CoM ≻ swing foot ≻ trunk ≻ posture (the stance contacts are hard constraints); the
            angular momentum damping, if any, shares the CoM's level.
        joint_limits: a :class:`wbid.JointLimitSettings` (hard joint position / velocity limits;
            default none, as the crawl needs none).
        hierarchy_tolerance: ``ControllerSettings.hierarchy_tolerance`` (with ``priorities``):
            0 exact, > 0 the levels below may move a level's task values by that much
            (relative), which keeps their solution continuous when a level cannot be met.

    Usage: :meth:`start` once with the initial state, then per tick :meth:`set_reference` with
    the planner's reference and :meth:`step` (or :meth:`control`, both at once).
    """

    def __init__(
        self,
        config: RobotConfig | str,
        sim_urdf_text: Optional[str] = None,
        formulation="reduced",
        solver: Optional[str] = None,
        com_level: str = "acceleration",
        gains: Optional[ControllerGains] = None,
        force_regularization: float = 0.5,
        friction_margin: float = 1.0,
        relaxation: bool = True,
        f_nominal: Optional[float] = None,
        torque_limits: bool = True,
        damping_compensation: bool = True,
        friction_compensation: bool = True,
        friction_eps: float = FRICTION_EPS,
        friction_lead: float = FRICTION_LEAD,
        priorities: bool = False,
        joint_limits=None,
        hierarchy_tolerance: float = 0.0,
    ):
        import wbid

        self.config = load_config(config) if isinstance(config, str) else config
        self.urdf_text = sim_urdf_text if sim_urdf_text is not None else self.config.urdf_text()
        self.robot = wbid.RobotModel.from_urdf_string(self.urdf_text, wbid.BaseType.FreeFlyer)
        self.gains = gains if gains is not None else self.config.controller
        if com_level not in ("acceleration", "force"):
            raise ValueError(f"com_level must be 'acceleration' or 'force', got {com_level!r}")
        self.com_level = com_level

        settings = wbid.ControllerSettings()
        settings.formulation = _formulation(formulation)
        settings.solver = solver or wbid.default_solver()
        settings.force_regularization = force_regularization
        settings.friction_margin = friction_margin
        settings.relaxation.enabled = bool(relaxation)
        settings.torque_limits = torque_limits
        if joint_limits is not None:
            settings.joint_limits = joint_limits
        settings.hierarchy_tolerance = float(hierarchy_tolerance)
        self.settings = settings
        self.ctrl = wbid.Controller(self.robot, settings)

        g = self.gains
        self.mass = float(self.robot.mass)
        self.f_nominal = float(f_nominal) if f_nominal is not None else self.mass * GRAVITY
        self.feet: tuple[str, ...] = tuple(self.config.foot_frames)
        self.foot_ids = {f: self.robot.frame_id(f) for f in self.feet}
        self.mu = float(self.config.friction)

        if com_level == "acceleration":
            self.com_task = wbid.CoMTask(name="com", weight=g.w_com, kp=g.kp_com, kd=g.kd_com)
        else:
            self.com_task = wbid.CoMForceTask(name="com", weight=g.w_com, kp=g.kp_com, kd=g.kd_com)
        self.trunk_task = wbid.FrameTask(
            self.robot, self.config.trunk_link, name="trunk", weight=g.w_trunk,
            type=wbid.FrameTaskType.Orientation, kp=g.kp_trunk, kd=g.kd_trunk,
        )
        self.trunk_id = self.robot.frame_id(self.config.trunk_link)
        self.posture_task = wbid.PostureTask(
            self.robot, name="posture", weight=g.w_posture, kp=g.kp_posture, kd=g.kd_posture
        )
        swing_type = wbid.FrameTaskType.Pose if self.config.has_soles else wbid.FrameTaskType.Position
        self.swing_tasks = {
            f: wbid.FrameTask(
                self.robot, f, name=f"swing_{f}", weight=g.w_swing,
                type=swing_type, kp=g.kp_swing, kd=g.kd_swing,
            )
            for f in self.feet
        }
        self.momentum_task = None
        if g.w_momentum > 0:
            self.momentum_task = wbid.MomentumTask(name="momentum", weight=g.w_momentum, kd=g.kd_momentum,
                                                   mask=[0, 0, 0, 1, 1, 1])
        self.upper_posture_task = None
        if g.w_upper_posture > 0:
            self.upper_posture_task = wbid.PostureTask(
                self.robot, name="upper_posture", weight=g.w_upper_posture,
                joints=_upper_body_joints(self.urdf_text, self.feet), kp=g.kp_posture, kd=g.kd_posture)
        self.contacts = {f: self._make_contact(f) for f in self.feet}
        self.force_tasks: dict = {}  # ContactForceTask per foot, made when a plan has forces
        self.priorities = bool(priorities)
        if self.priorities:
            for level, tasks in enumerate(([self.com_task], self.swing_tasks.values(),
                                           [self.trunk_task, self.upper_posture_task], [self.posture_task])):
                for task in tasks:
                    if task is not None:
                        task.priority = level

        self.effort_limit = np.array(self.robot.effort_limit)
        names = list(self.robot.actuated_joint_names)
        self.damping = joint_damping(self.urdf_text, names) if damping_compensation else np.zeros(len(names))
        friction = joint_friction(self.urdf_text, names)
        self.friction = friction if friction_compensation else np.zeros(len(names))
        # A joint whose friction takes a large share of its effort limit (the gains'
        # friction_lock_ratio, default half) is self-locking (Talos's grippers: 1 N m of friction,
        # 1 N m of torque): the QP's model cannot move it, and compensating its dissipation at the
        # limit makes it run away (a gripper drifted to its stop at 0.5 rad/s). It is left to its
        # friction.
        locked = friction >= self.gains.friction_lock_ratio * self.effort_limit
        self.damping[locked] = 0.0
        self.friction[locked] = 0.0
        if torque_limits and np.any(self.friction > 0):
            # The friction compensation is added to the QP's torques: the QP leaves it the
            # headroom, so the sum is not clipped at the limit (a clip the QP does not know of).
            headroom = self.effort_limit - self.friction
            self.ctrl.torque_limits.set_limits(-headroom, headroom)
        self.friction_eps = float(friction_eps)
        self.friction_lead = float(friction_lead)
        self._swing_offset: dict[str, np.ndarray] = {}
        self.started = False
        self.trunk_rotation0 = np.eye(3)
        self.foot_rotation0: dict[str, np.ndarray] = {}
        self.heading0 = 0.0
        self.tau_prev = np.zeros(self.robot.na)
        self.failures = 0  # ticks whose hard QP failed (relaxed, damping or no command)
        self.relaxed = 0  # ... of which the relaxed problem gave the command
        self.damping_mode = 0  # ... of which the damping mode gave it
        self.stale = 0  # consecutive ticks without a fresh command, now
        self.stale_max = 0  # the longest such run
        self.solution = None

    # ------------------------------------------------------------------ setup
    def _make_contact(self, foot: str):
        import wbid

        if self.config.has_soles:
            length, width = self.config.sole_size
            c = wbid.SurfaceContact(self.robot, foot, length, width, name=foot, mu=self.mu)
        else:
            c = wbid.PointContact(self.robot, foot, name=foot, mu=self.mu)
        c.friction_cone = wbid.FrictionCone(self.mu, 4, wbid.ConeApproximation.Inner)
        c.set_normal_force_bounds(0.0, self.f_nominal)
        return c

    def start(self, q: np.ndarray, v: np.ndarray, q_posture: Optional[np.ndarray] = None,
              heading0: float = 0.0) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Adds the tasks and all four contacts at state (q, v); holds the current CoM and trunk
        orientation. The posture reference is ``q_posture`` (default q).

        Returns (CoM, foot positions) at q.
        """
        ctrl = self.ctrl
        ctrl.update(q, v)
        st = ctrl.state
        com = np.array(st.com)
        feet = {f: np.array(st.frame_position(i)) for f, i in self.foot_ids.items()}
        self.trunk_rotation0 = np.array(st.frame_rotation(self.trunk_id))
        self.foot_rotation0 = {f: np.array(st.frame_rotation(i)) for f, i in self.foot_ids.items()}
        self.heading0 = float(heading0)
        for f in self.feet:
            if not ctrl.has_contact(f):
                ctrl.add_contact(self.contacts[f])
            self.contacts[f].set_normal_force_bounds(0.0, self.f_nominal)
            self.contacts[f].set_reference(feet[f], np.array(st.frame_rotation(self.foot_ids[f])))
        for task in (self.com_task, self.trunk_task, self.posture_task, self.momentum_task,
                     self.upper_posture_task):
            if task is not None and not ctrl.has_task(task.name):
                ctrl.add_task(task)
        self.com_task.set_reference(com, np.zeros(3), np.zeros(3))
        self.trunk_task.set_reference(np.zeros(3), self.trunk_rotation0)
        self.posture_task.set_reference_from_configuration(np.asarray(q if q_posture is None else q_posture))
        if self.upper_posture_task is not None:
            self.upper_posture_task.set_reference_from_configuration(np.asarray(q if q_posture is None else q_posture))
        self.started = True
        return com, feet

    # ------------------------------------------------------------------ per tick
    def in_swing(self, foot: str) -> bool:
        return self.ctrl.has_task(f"swing_{foot}")

    def lift_off(self, foot: str) -> None:
        """Removes the contact of ``foot`` and adds its swing task (no-op if already swinging)."""
        if self.ctrl.has_contact(foot):
            self.ctrl.remove_contact(foot)
        task = self.swing_tasks[foot]
        if not self.ctrl.has_task(task.name):
            self.ctrl.add_task(task)

    def touch_down(self, foot: str, position: Optional[np.ndarray] = None, load: float = 0.0,
                   rotation: Optional[np.ndarray] = None) -> None:
        """Removes the swing task of ``foot`` and adds its contact back (max normal force
        ``load · f_nominal``); the contact's drift reference is ``position`` and ``rotation``
        (a sole's; default: where the foot is at the next step)."""
        name = self.swing_tasks[foot].name
        if self.ctrl.has_task(name):
            self.ctrl.remove_task(name)
        c = self.contacts[foot]
        if not self.ctrl.has_contact(foot):
            if position is not None:
                R = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
                c.set_reference(np.asarray(position, dtype=float), R)
            c.set_normal_force_bounds(0.0, max(0.0, load) * self.f_nominal)
            self.ctrl.add_contact(c)

    def set_reference(self, ref: GaitReference, com_offset=None) -> None:
        """Task references and contact switches from a planner reference.

        ``com_offset``: optional (pos, vel, acc) added to the CoM reference.
        """
        cp, cv, ca = ref.com_pos, ref.com_vel, ref.com_acc
        if com_offset is not None:
            cp, cv, ca = cp + com_offset[0], cv + com_offset[1], ca + com_offset[2]
        self.com_task.set_reference(np.asarray(cp, float), np.asarray(cv, float), np.asarray(ca, float))
        dpsi = ref.heading - self.heading0
        R = _rot_z(dpsi) @ self.trunk_rotation0
        self.trunk_task.set_reference(
            np.zeros(3), R,
            np.array([0, 0, 0, 0, 0, ref.heading_vel], dtype=float),
            np.array([0, 0, 0, 0, 0, ref.heading_acc], dtype=float),
        )
        for f in self.feet:
            if f in ref.stance:
                if self.in_swing(f) or not self.ctrl.has_contact(f):
                    # drift reference: where the foot is (last state the controller saw)
                    st = self.ctrl.state
                    self.touch_down(f, np.array(st.frame_position(self.foot_ids[f])), load=ref.load[f],
                                    rotation=np.array(st.frame_rotation(self.foot_ids[f])))
                self.contacts[f].set_normal_force_bounds(0.0, max(0.0, min(1.0, ref.load[f])) * self.f_nominal)
                if ref.forces is not None and f in ref.forces:
                    self._force_task(f).set_reference(np.asarray(ref.forces[f], dtype=float))
            else:
                if not self.in_swing(f):
                    self.lift_off(f)
                    ph = ref.phase
                    start = ph.foot_start if ph.kind == "swing" and ph.foot_start is not None else None
                    self._swing_offset[f] = (
                        np.array(self.ctrl.state.frame_position(self.foot_ids[f])) - start
                        if start is not None else np.zeros(3)
                    )
                if ref.swings is not None and f in ref.swings:  # several feet swing (a trot)
                    p, v, a = ref.swings[f]
                    self.swing_tasks[f].set_reference(p, None, np.r_[v, 0.0, 0.0, 0.0], np.r_[a, 0.0, 0.0, 0.0])
                elif ref.swing_foot == f and ref.swing_pos is not None:
                    p, v, a = self._swing_reference(f, ref)
                    R, w, dw = None, np.zeros(3), np.zeros(3)
                    if self.config.has_soles:  # flat, turning with the planner's yaw
                        yaw, rate, acc = ref.swing_yaw if ref.swing_yaw is not None else (ref.heading, 0.0, 0.0)
                        R = _rot_z(yaw - self.heading0) @ self.foot_rotation0[f]
                        w, dw = np.array([0.0, 0.0, rate]), np.array([0.0, 0.0, acc])
                    self.swing_tasks[f].set_reference(p, R, np.concatenate([v, w]), np.concatenate([a, dw]))

    def _force_task(self, foot: str):
        """The force task of ``foot``'s contact (added at its first use; void while the foot
        swings). Weight ``w_force / m²``: the error per unit mass, as the CoM's."""
        import wbid

        task = self.force_tasks.get(foot)
        if task is None:
            if self.config.has_soles:
                raise ValueError("planned contact forces are for point feet (a sole's would be a wrench)")
            task = wbid.ContactForceTask(foot, 3, name=f"force_{foot}", weight=self.gains.w_force / self.mass**2)
            self.force_tasks[foot] = task
        if not self.ctrl.has_task(task.name):
            self.ctrl.add_task(task)
        return task

    def _swing_reference(self, foot: str, ref: GaitReference):
        """Planner swing reference plus the lift-off offset (actual foot position at lift-off −
        planned foothold, e.g. the rolling of a spherical foot during stance) blended out with a
        quintic over the swing, so the reference starts at the foot and ends at the target."""
        p = np.asarray(ref.swing_pos, float)
        v = np.asarray(ref.swing_vel, float)
        a = np.asarray(ref.swing_acc, float)
        d = self._swing_offset.get(foot)
        ph = ref.phase
        T = ph.traj_duration if ph.traj_duration > 0 else ph.duration
        if d is None or not np.any(d) or T <= 0:
            return p, v, a
        from .gait import quintic_profile

        sv, dsv, ddsv = quintic_profile((ref.t - ph.t0) / T)
        return p + d * (1.0 - sv), v - d * dsv / T, a - d * ddsv / (T * T)

    def step(self, q: np.ndarray, v: np.ndarray):
        """Solves the QP at (q, v). Returns (tau to send, solution): the QP torques plus the
        joint-damping compensation ``D q̇`` and the friction compensation ``F tanh((q̇ + T q̈) / ε)``,
        clipped to the effort limits. When the hard QP has no solution the controller's relaxed
        problem (``sol.status`` Relaxed) or damping mode (Damping) gives the command, counted in
        ``failures``, ``relaxed`` and ``damping_mode``; only without any command (relaxation disabled)
        are the previous torques sent again (``stale_max`` counts the longest such run)."""
        import wbid

        sol = self.ctrl.step(q, v)
        self.solution = sol
        if not sol.ok:
            self.failures += 1
            self.relaxed += sol.status == wbid.SolveStatus.Relaxed
            self.damping_mode += sol.status == wbid.SolveStatus.Damping
        if sol.has_command:
            tau = np.array(sol.tau)
            if sol.status != wbid.SolveStatus.Damping:  # the damping mode's torques are sent as they are
                qd = np.asarray(v)[6:]
                tau += (self.damping * qd
                        + friction_compensation(self.friction, qd, self.friction_eps,
                                                np.asarray(sol.qdd)[6:], self.friction_lead))
            self.tau_prev = np.clip(tau, -self.effort_limit, self.effort_limit)
            self.stale = 0
        else:
            self.stale += 1
            self.stale_max = max(self.stale_max, self.stale)
        return self.tau_prev.copy(), sol

    def control(self, q, v, ref: GaitReference, com_offset=None):
        """:meth:`set_reference` then :meth:`step`."""
        self.set_reference(ref, com_offset)
        return self.step(q, v)
