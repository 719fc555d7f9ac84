"""Walk/stand controller whose stance contacts are rigid or compliant (STANCE, Fahmi et al. 2020).

:class:`SoftWalkController` is a :class:`wbid.walk.WalkController` whose contacts are created by
:func:`make_contact` from a :class:`ContactModel`:

* ``kind="rigid"``: :class:`wbid.PointContact` (J q̈ + J̇ q̇ = 0), as in the plain walk controller;
* ``kind="compliant"``: :class:`wbid.CompliantContact`: the normal force follows the terrain,
  f_n = K ε + D ε̇, with the penetration ε propagated from the previous ticks by the foot's normal
  acceleration (the tangential motion stays rigid).

The propagated penetration (the contact's internal state) can be handled in three ways
(``ContactModel.sync``):

* ``"open"``: open loop, as in STANCE: ε is initialised once (at start / touchdown) and then only
  propagated by the QP's own accelerations;
* ``"blend"`` (default): open-loop propagation plus a slow correction of ε towards the penetration
  measured from the kinematics, ε ← ε + α (ε_meas − ε) every tick (α = ``blend``, time constant
  dt/α); the propagated rate is kept. It removes the drift of the open loop without feeding the
  measured (noisy, virtual-mass polluted) rate back into the force law;
* ``"resync"``: every tick ε, ε̇ are set from the measurement (foot height and vertical velocity).

The measured penetration is ``ground_height + foot_radius − z_foot`` (foot sphere centre), with
the ground height per foot known (``ContactModel.ground_height``, a terrain map) or taken at the
last touchdown.

The preview horizon (``ContactModel.horizon``, T). The one-tick law (T = dt) leaves the QP
dt² (K + D/dt) ε̈ ≈ 0.2 N of normal force per m/s² of foot acceleration (K = 10 kN/m,
D = 200 N s/m, 1 kHz): the contact forces, hence the CoM acceleration (m c̈ = Σ f + m g), are in
effect fixed by the penetration state. With T the law is imposed at t + T with the foot's normal
acceleration held over T, f_n = K (ε + T ε̇ + T² ε̈) + D (ε̇ + T ε̈), so the QP trades K T² + D T
(8 N at T = 20 ms) per m/s²: T interpolates between the terrain model (T = dt) and the rigid
contact (T → ∞, ε̈ → 0). Default T = 20 ms (docs/soft_terrain.md: horizon scan); None = one tick.

The position task. With the one-tick law an acceleration-level CoM task makes the QP demand
hundreds of m/s² of foot acceleration (torques saturate, the stance becomes unstable). The trunk,
however, is pushed by the legs and stays controllable: ``position_task="trunk"`` replaces the CoM
task by a trunk-position task (same gains, reference = CoM reference + the trunk−CoM offset; the
offset is the current one, re-measured every tick, so the CoM follows its reference at the
position level while the acceleration-level task acts on the trunk; ``"trunk-fixed"`` keeps the
initial offset). Only the vertical CoM acceleration is ill-posed: horizontally the CoM is driven
by the friction forces, which stay free variables (tangential motion rigid); ``"split"`` keeps
the CoM task on x, y (mask) and uses the trunk task (live offset) on z only (measured: worse than
"trunk" in the one-tick crawl, 19.3 vs 3.4 mm CoM RMS). With a horizon of 10 ms or more the CoM
task is well posed again (and tracks better than the trunk task, except in the fastest lateral
sway). ``"auto"`` (default) picks "com" for rigid contacts and compliant ones with T ≥ 10 ms,
"trunk" for shorter horizons.
"""

from __future__ import annotations

import dataclasses
from typing import Optional

import numpy as np

from ..walk import WalkController

__all__ = ["ContactModel", "SoftWalkController", "auto_position_task", "make_contact"]

KINDS = ("rigid", "compliant")
POSITION_TASKS = ("com", "split", "trunk", "trunk-fixed")
SYNCS = ("open", "blend", "resync")


@dataclasses.dataclass(frozen=True)
class ContactModel:
    """How the controller models the stance-foot contacts.

    Attributes:
        kind: "rigid" (PointContact) or "compliant" (CompliantContact).
        stiffness: K of the compliant contacts (N/m per foot).
        damping: D of the compliant contacts (N s/m per foot).
        sync: "open" | "blend" | "resync", handling of the propagated penetration (module doc).
        blend: correction gain α per tick of ``sync="blend"``.
        ground_height: height of the ground surface under the feet (m); None = the foot height at
            the last touchdown / at start (minus the initial penetration estimate).
        init: initial penetration at start: "force" (ε = measured normal force / K, needs
            ``forces`` in :meth:`SoftWalkController.start`; falls back to "static"), "measured"
            (from the kinematics and ``ground_height``) or "static" (the static load share
            m g / n_feet / K).
        relax_accel: the walk's force ramps (normal force ≤ load · f_nominal during load /
            unload) are hard for a compliant contact, whose force is fixed by the penetration
            state: a foot touching down at speed already carries D ε̇. The upper bound of a
            compliant contact is raised to what it can reach this tick with a normal foot
            acceleration of at most ``relax_accel`` (m/s²):
            f_max ← max(f_max, f₀ − T (K T + D) relax_accel), f₀ the force with ε̈ = 0.
        load_task_weight: weight (per N²) of a force task on a compliant foot during the walk's
            load / unload ramps: normal force load(t + T) · m g / n_feet while loading, load(t + T)
            × its force at the start while unloading, tangential 0. A rigid contact's force is a
            free variable that the QP takes to the ramp's bound; a compliant one's follows the
            penetration, which the QP otherwise changes only as far as the other tasks ask (a
            touched-down foot takes its share late and its friction cone binds on a small normal
            force). 0 (default): the bound only. Measured (0.5 m crawl, weight 1e-3): the swing
            error falls 10.6 → 2.7 mm on 10 kN/m and 20.7 → 8.0 mm on 5 kN/m, the CoM error rises
            0.32 → 0.35 and 0.35 → 0.38 mm.
        stance_posture: keep the posture task on the joints of the legs in compliant stance while
            walking (:meth:`SoftWalkController.set_reference`). Off by default: a 3-DoF leg on a
            rigid point contact has no redundancy, the contact fixes its accelerations, but on a
            compliant one the foot's normal motion (the penetration) is free, and the posture
            task then prices the leg accelerations that change the contact force — on 5 kN/m
            the QP let the apex foot of a three-foot stance unload rather than pay them. Measured
            (0.5 m crawl): 1.04 → 0.35 mm CoM RMS on 5 kN/m without it (rigid 0.35), 0.38 →
            0.32 mm on 10 kN/m (rigid 0.30). Standing (no walk reference) keeps the posture task
            on every leg: masked there, the fast lateral sway degraded 9.19 → 38.4 mm.
        horizon: preview horizon T (s) of the compliant force law (``CompliantContact.horizon``,
            module doc); None (or T < dt) = the control period, the exact one-tick model. A longer
            T lets the QP choose the force the terrain will deliver T later (the legs move to
            produce it); T → ∞ is the rigid contact.
    """

    kind: str = "rigid"
    stiffness: float = 1e4
    damping: float = 200.0
    sync: str = "blend"
    blend: float = 0.02
    ground_height: Optional[float] = 0.0
    init: str = "force"
    relax_accel: float = 50.0
    horizon: Optional[float] = 0.02
    load_task_weight: float = 0.0
    stance_posture: bool = False

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"contact kind must be one of {KINDS}, got {self.kind!r}")
        if self.sync not in SYNCS:
            raise ValueError(f"sync must be one of {SYNCS}, got {self.sync!r}")
        if self.init not in ("force", "measured", "static"):
            raise ValueError(f"init must be force | measured | static, got {self.init!r}")
        if self.kind == "compliant" and (self.stiffness <= 0 or self.damping < 0):
            raise ValueError("compliant contacts need stiffness > 0 and damping >= 0")
        if not 0.0 <= self.blend <= 1.0:
            raise ValueError("blend must be in [0, 1]")
        if self.horizon is not None and not self.horizon > 0:
            raise ValueError("horizon must be > 0 (or None)")

    @property
    def compliant(self) -> bool:
        return self.kind == "compliant"

    def horizon_at(self, dt: float) -> float:
        """The horizon the compliant contacts use at control period ``dt`` (at least one tick)."""
        return dt if self.horizon is None else max(dt, self.horizon)

    def scaled(self, k_scale: float = 1.0, d_scale: float = 1.0) -> "ContactModel":
        """The same model with K and D scaled (mismatch studies)."""
        return dataclasses.replace(self, stiffness=self.stiffness * k_scale, damping=self.damping * d_scale)


def auto_position_task(model: ContactModel, dt: float) -> str:
    """The position task ``"auto"`` picks: "com", except "trunk" for compliant contacts with a
    horizon below 10 ms (too little lever on the normal forces for the CoM task, module doc)."""
    return "trunk" if model.compliant and model.horizon_at(dt) < 0.01 else "com"


def make_contact(robot, foot: str, model: ContactModel, mu: float, f_max: float, dt: float = 1e-3):
    """One stance contact of ``foot`` (named after the foot) following ``model``: inner friction
    pyramid (4 facets, μ = ``mu``), normal force in [0, f_max]."""
    import wbid

    if model.compliant:
        c = wbid.CompliantContact(robot, foot, model.stiffness, model.damping, dt=dt, name=foot, mu=mu)
        c.horizon = model.horizon_at(dt)
    else:
        c = wbid.PointContact(robot, foot, name=foot, mu=mu)
    c.friction_cone = wbid.FrictionCone(mu, 4, wbid.ConeApproximation.Inner)
    c.set_normal_force_bounds(0.0, f_max)
    return c


class _TrunkPositionTask:
    """Adapter with the CoMTask ``set_reference(p, v, a)`` interface driving a trunk-position
    FrameTask: reference = p + offset, velocity v + offset rate (offset = trunk − CoM). With
    ``com_task`` (split mode) the CoM task gets the reference too (it is masked to x, y and the
    trunk task to z)."""

    def __init__(self, task, offset=None, com_task=None):
        self.task = task
        self.com_task = com_task
        self.offset = np.zeros(3) if offset is None else np.asarray(offset, float)
        self.offset_rate = np.zeros(3)
        self.name = task.name

    def set_reference(self, p, v=None, a=None):
        z3 = np.zeros(3)
        self._ref = (np.asarray(p, float).copy(), z3 if v is None else np.asarray(v, float).copy(),
                     z3 if a is None else np.asarray(a, float).copy())
        if self.com_task is not None:
            self.com_task.set_reference(*self._ref)
        self._apply()

    def _apply(self):
        z3 = np.zeros(3)
        p, v, a = self._ref
        self.task.set_reference(p + self.offset, None, np.concatenate([v + self.offset_rate, z3]),
                                np.concatenate([a, z3]))

    def update_offset(self, offset, rate=None) -> None:
        """New trunk − CoM offset and its rate (the current ones, from the kinematics): the
        trunk task's position and velocity errors become the CoM's."""
        self.offset = np.asarray(offset, float)
        self.offset_rate = np.zeros(3) if rate is None else np.asarray(rate, float)
        if hasattr(self, "_ref"):
            self._apply()

    @property
    def position_reference(self):
        return np.array(self.task.position_reference) - self.offset


class SoftWalkController(WalkController):
    """:class:`~wbid.walk.WalkController` with rigid or compliant stance contacts.

    Args:
        config, sim_urdf_text, **kwargs: as :class:`~wbid.walk.WalkController`.
        contact_model: :class:`ContactModel` (default rigid).
        position_task: "com" | "trunk" | "trunk-fixed" | "split" | "auto" (module doc).
        dt: control period (s), the compliant contacts' propagation step.

    Per tick: :meth:`step` (or :meth:`control`) as the base class; with compliant contacts and
    ``sync`` "blend"/"resync" it first updates the kinematics and corrects the propagated
    penetrations. :meth:`set_foot_stiffness` changes K, D of one foot online (estimator).
    """

    def __init__(self, config, sim_urdf_text=None, contact_model: Optional[ContactModel] = None,
                 position_task: str = "auto", dt: float = 1e-3, **kwargs):
        self.contact_model = contact_model if contact_model is not None else ContactModel()
        self.dt = float(dt)
        if position_task == "auto":
            position_task = auto_position_task(self.contact_model, self.dt)
        if position_task not in POSITION_TASKS:
            raise ValueError(f"position_task must be one of {POSITION_TASKS} or auto, got {position_task!r}")
        self.position_task = position_task
        super().__init__(config, sim_urdf_text, **kwargs)
        self._com_task_acc = self.com_task
        self.foot_radius = float(self.config.foot_radius)
        self.ground_height = {f: self.contact_model.ground_height for f in self.feet}
        self.stiffness = {f: self.contact_model.stiffness for f in self.feet}
        self.damping_coef = {f: self.contact_model.damping for f in self.feet}
        self.measured_penetration = {f: np.nan for f in self.feet}
        self._fmax_target: dict[str, float] = {}
        self._load_tasks: dict = {}
        self._ramp_from: dict[str, float] = {}

    # ------------------------------------------------------------------ contacts
    def _make_contact(self, foot: str):
        return make_contact(self.robot, foot, self.contact_model, self.mu, self.f_nominal, self.dt)

    @property
    def compliant(self) -> bool:
        return self.contact_model.compliant

    def set_foot_stiffness(self, foot: str, K: float, D: float, keep_force: bool = True) -> None:
        """New terrain stiffness/damping of one foot (compliant contacts; only recorded when
        rigid). With ``keep_force`` an active contact's propagated penetration is rescaled so its
        model force K ε + D ε̇ does not jump (ε̇ kept)."""
        K, D = float(K), float(D)
        self.stiffness[foot], self.damping_coef[foot] = K, D
        if not self.compliant:
            return
        c = self.contacts[foot]
        if keep_force and self.ctrl.has_contact(foot):
            eps, rate = c.penetration, c.penetration_rate
            f = c.model_force(eps, rate)
            c.set_stiffness(K, D)
            c.set_penetration(max(0.0, (f - D * rate) / K), rate)
        else:
            c.set_stiffness(K, D)

    def _foot_height_rate(self, foot: str) -> tuple[float, float]:
        st = self.ctrl.state
        i = self.foot_ids[foot]
        return float(st.frame_position(i)[2]), float(st.frame_velocity(i)[2])

    def _measured(self, foot: str) -> tuple[float, float]:
        """(penetration, rate) from the kinematics of the last update; NaN without a ground
        height."""
        z, zd = self._foot_height_rate(foot)
        h = self.ground_height[foot]
        if h is None:
            return float("nan"), -zd
        return h + self.foot_radius - z, -zd

    # ------------------------------------------------------------------ start / switches
    def start(self, q, v, q_posture=None, heading0: float = 0.0, forces: Optional[dict] = None):
        """As :meth:`WalkController.start`; then, with compliant contacts, initialises each
        foot's penetration (``ContactModel.init``): from ``forces`` (foot → measured normal force
        or force vector) / K, from the kinematics, or from the static load share / K.

        The ground height of a foot without a known one is set so the measured penetration
        equals the initial estimate."""
        com, feet = super().start(q, v, q_posture=q_posture, heading0=heading0)
        if self.position_task != "com":
            self._install_trunk_task(com)
        if self.compliant:
            share = self.mass * 9.81 / len(self.feet)
            for f in self.feet:
                K = self.stiffness[f]
                meas, _ = self._measured(f)
                init = self.contact_model.init
                if init == "force" and forces is not None and f in forces:
                    fz = np.asarray(forces[f], float)
                    eps = float(fz[2] if fz.ndim and fz.size == 3 else fz) / K
                elif init == "measured" and np.isfinite(meas):
                    eps = meas
                else:
                    eps = share / K
                eps = max(0.0, eps)
                self.contacts[f].set_penetration(eps, 0.0)
                if self.ground_height[f] is None:
                    z, _ = self._foot_height_rate(f)
                    self.ground_height[f] = z - self.foot_radius + eps
        return com, feet

    def _install_trunk_task(self, com0) -> None:
        import wbid

        g = self.gains
        split = self.position_task == "split"
        com_task = self._com_task_acc
        if split:
            com_task.mask = np.array([1.0, 1.0, 0.0])
            if not self.ctrl.has_task(com_task.name):
                self.ctrl.add_task(com_task)
        elif self.ctrl.has_task(com_task.name):
            self.ctrl.remove_task(com_task.name)
        if not hasattr(self, "_trunk_pos_task"):
            t = wbid.FrameTask(self.robot, self.config.trunk_link, name="trunk_position",
                               weight=g.w_com, type=wbid.FrameTaskType.Position,
                               kp=g.kp_com, kd=g.kd_com)
            if split:
                t.mask = np.array([0.0, 0.0, 1.0])
            self._trunk_pos_task = _TrunkPositionTask(t, com_task=com_task if split else None)
        if not self.ctrl.has_task("trunk_position"):
            self.ctrl.add_task(self._trunk_pos_task.task)
        trunk = np.array(self.ctrl.state.frame_position(self.trunk_id))
        self._trunk_pos_task.offset = trunk - np.asarray(com0, float)
        self._trunk_pos_task.set_reference(com0)
        self.com_task = self._trunk_pos_task

    def touch_down(self, foot: str, position=None, load: float = 0.0, rotation=None) -> None:
        """As the base class; a compliant contact restarts from ε = max(0, measured) (0 without a
        ground height: the foot just touched) and the measured rate; without a known ground
        height the touchdown height becomes the foot's ground height."""
        was = self.ctrl.has_contact(foot)
        super().touch_down(foot, position, load, rotation)
        if was or not self.compliant:
            return
        if self.contact_model.ground_height is None:
            z, _ = self._foot_height_rate(foot)
            self.ground_height[foot] = z - self.foot_radius
        eps, rate = self._measured(foot)
        eps = 0.0 if not np.isfinite(eps) else max(0.0, eps)
        self.contacts[foot].set_penetration(eps, max(0.0, rate) if eps == 0.0 else rate)

    # ------------------------------------------------------------------ per tick
    def sync_penetrations(self, q, v) -> None:
        """Updates the kinematics at (q, v) and applies ``ContactModel.sync`` to the active
        compliant contacts; records ``measured_penetration``."""
        self.ctrl.update(q, v)
        cm = self.contact_model
        for f in self.feet:
            eps, rate = self._measured(f)
            self.measured_penetration[f] = eps
            if not self.ctrl.has_contact(f) or not np.isfinite(eps):
                continue
            c = self.contacts[f]
            if cm.sync == "resync":
                e = max(0.0, eps)
                c.set_penetration(e, rate if e > 0.0 else max(0.0, rate))
            elif cm.sync == "blend" and cm.blend > 0.0:
                e = max(0.0, c.penetration + cm.blend * (eps - c.penetration))
                c.set_penetration(e, c.penetration_rate)

    def relax_force_bounds(self) -> None:
        """Raises the normal-force upper bound of each compliant stance contact to what it can
        reach this tick (``ContactModel.relax_accel``); the requested bound is the one the walk
        controller set (``load · f_nominal``)."""
        a = self.contact_model.relax_accel
        for f in self.feet:
            if not self.ctrl.has_contact(f):
                continue
            c = self.contacts[f]
            target = self._fmax_target.get(f, c.max_normal_force)
            K, D, T = c.stiffness, c.damping, c.horizon
            e1, rate = c.penetration, c.penetration_rate
            f0 = K * (e1 + T * rate) + D * rate  # force with zero normal foot acceleration
            reach = f0 - T * (K * T + D) * a
            c.set_normal_force_bounds(0.0, max(target, reach))

    def set_reference(self, ref, com_offset=None) -> None:
        super().set_reference(ref, com_offset)
        if self.compliant:  # the ramps bound the force planned for t + T
            for f in self.feet:
                if self.ctrl.has_contact(f):
                    self.contacts[f].set_normal_force_bounds(0.0, self._load_ahead(ref, f) * self.f_nominal)
        self._fmax_target = {f: self.contacts[f].max_normal_force for f in self.feet
                             if self.ctrl.has_contact(f)}
        if self.compliant and self.contact_model.load_task_weight > 0:
            self._update_load_tasks(ref)
        if self.compliant and not self.contact_model.stance_posture:
            self._mask_stance_posture()

    def _mask_stance_posture(self) -> None:
        """Posture task off on the joints of the legs in compliant stance (ContactModel)."""
        if not hasattr(self, "_leg_joints"):  # the actuated joints that move each foot
            J = {f: np.asarray(self.ctrl.state.frame_jacobian(self.foot_ids[f]))[:, 6:] for f in self.feet}
            self._leg_joints = {f: np.nonzero(np.abs(J[f]).sum(axis=0) > 0)[0] for f in self.feet}
        mask = np.ones(self.robot.na)
        for f in self.feet:
            if self.ctrl.has_contact(f):
                mask[self._leg_joints[f]] = 0.0
        if not np.array_equal(mask, np.asarray(self.posture_task.mask)):
            self.posture_task.mask = mask

    def _load_ahead(self, ref, foot: str) -> float:
        """The load factor of ``foot`` at t + T (T its contact's horizon): a compliant contact's
        QP force is the one the terrain delivers T later, so that is the force the walk's
        load / unload ramp bounds (the ramp then asks for no force at lift-off)."""
        from ..gait.trajectories import smooth_ramp

        ph = ref.phase
        if ph is None or ph.foot != foot or ph.kind not in ("load", "unload"):
            return float(ref.load.get(foot, 1.0))
        s = smooth_ramp(ref.t - ph.t0 + self.contacts[foot].horizon, ph.duration)
        return s if ph.kind == "load" else 1.0 - s

    def _update_load_tasks(self, ref) -> None:
        """The normal-force task of each compliant foot in a load / unload ramp (ContactModel)."""
        import wbid

        share = self.mass * 9.81 / len(self.feet)
        unloading = ref.phase is not None and ref.phase.kind == "unload"
        for f in self.feet:
            name = f"load_{f}"
            load_now = float(ref.load.get(f, 1.0))
            if self.ctrl.has_contact(f) and 0.0 < load_now < 1.0:
                task = self._load_tasks.get(f)
                if task is None:
                    task = self._load_tasks[f] = wbid.ContactForceTask(
                        f, 3, name=name, weight=self.contact_model.load_task_weight)
                if not self.ctrl.has_task(name):
                    self.ctrl.add_task(task)
                    # unloading: from the force the foot carries; loading: up to its share
                    self._ramp_from[f] = (float(self.ctrl.contact_force(f)[2]) if unloading
                                          and self.ctrl.solution.ok else share)
                task.set_reference(np.array([0.0, 0.0, self._load_ahead(ref, f) * self._ramp_from[f]]))
            elif self.ctrl.has_task(name):
                self.ctrl.remove_task(name)

    def step(self, q, v):
        if self.compliant:
            self.sync_penetrations(q, v)
            self.relax_force_bounds()
        if self.position_task in ("trunk", "split"):
            if not self.compliant:
                self.ctrl.update(q, v)
            st = self.ctrl.state
            self._trunk_pos_task.update_offset(
                np.array(st.frame_position(self.trunk_id)) - np.array(st.com),
                np.array(st.frame_velocity(self.trunk_id))[:3] - np.array(st.com_velocity))
        return super().step(q, v)

    def model_penetrations(self) -> dict[str, float]:
        """Propagated penetration of each compliant stance contact (NaN when rigid / swinging)."""
        out = {}
        for f in self.feet:
            ok = self.compliant and self.ctrl.has_contact(f)
            out[f] = float(self.contacts[f].penetration) if ok else float("nan")
        return out
