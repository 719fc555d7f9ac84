"""Soft-terrain experiments in MuJoCo: standing with a disturbance, rigid vs compliant contacts,
stiffness mismatch, online stiffness estimation, and the crawl on soft ground.

Everything that is scored is measured on the *simulator* (MuJoCo's robot CoM, base pose, foot
sites and contact forces), never on the controller's own output.

Standing protocol (:func:`run_stand`):

1. the robot starts at the reference posture lowered by the static penetration (load share / K of
   the terrain under each foot, the smallest over the feet) and is settled for ``settle`` seconds by the
   plain rigid-contact controller (the same for every variant, so all variants start from the
   same state);
2. the controller under test is started at the settled state (holding its CoM and trunk
   orientation; compliant contacts initialised from the measured normal forces / K) and runs for
   ``duration`` seconds with the disturbance (:class:`Disturbance`: a CoM-reference step or a
   sinusoidal CoM sway);
3. metrics (:func:`stand_metrics`) are taken after ``transient`` seconds.
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Callable, Optional

import numpy as np

from ..robots import load_config, reference_configuration
from ..sim import GroundParams, GroundPatch, MujocoSim
from ..sim.conversions import base_rpy
from .controller import ContactModel, SoftWalkController
from .estimator import EstimatorParams, TerrainEstimator

__all__ = [
    "Disturbance",
    "Terrain",
    "StandRun",
    "make_sim",
    "run_stand",
    "stand_metrics",
    "run_estimation",
    "run_soft_walk",
    "static_penetration",
    "contact_impedance",
    "settle",
]

GRAVITY = 9.81


# ------------------------------------------------------------------------------------------------
# Terrain and disturbances
# ------------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Terrain:
    """Ground of an experiment: ``ground`` everywhere (None = MuJoCo's rigid default floor,
    K_eq ≈ 1e5 N/m for HyQ's feet) and optional rectangular ``patches``."""

    ground: Optional[GroundParams] = None
    patches: tuple = ()

    @staticmethod
    def rigid() -> "Terrain":
        return Terrain()

    @staticmethod
    def soft(stiffness: float = 1e4, damping: float = 200.0, impedance: float = 0.3) -> "Terrain":
        return Terrain(GroundParams(stiffness, damping, impedance=impedance))

    @staticmethod
    def front_soft(stiffness: float = 1e4, damping: float = 200.0, x0: float = 0.0) -> "Terrain":
        """Rigid default floor with a soft patch for x > x0 (HyQ at the origin: front feet soft,
        hind feet rigid)."""
        return Terrain(None, (GroundPatch((x0, 50.0), (-50.0, 50.0), GroundParams(stiffness, damping)),))

    def params_at(self, x: float, y: float) -> Optional[GroundParams]:
        for p in self.patches:
            if p.contains(x, y):
                return p.params
        return self.ground

    def stiffness_at(self, x: float, y: float, rigid: float = 1e5) -> float:
        p = self.params_at(x, y)
        return rigid if p is None else p.stiffness

    def damping_at(self, x: float, y: float, rigid: float = 2e3) -> float:
        p = self.params_at(x, y)
        return rigid if p is None else p.damping


@dataclasses.dataclass(frozen=True)
class Disturbance:
    """CoM-reference disturbance of the standing experiment.

    kind: "none" | "step" (reference jumps by ``amplitude`` along ``axis`` at ``t0``) |
    "sway" (reference ``amplitude · sin(2π frequency (t − t0))`` along ``axis`` from ``t0``, with
    its velocity and acceleration as feed-forward).
    """

    kind: str = "sway"
    amplitude: float = 0.03
    axis: tuple = (0.0, 1.0, 0.0)
    frequency: float = 1.0
    t0: float = 0.0

    def __post_init__(self):
        if self.kind not in ("none", "step", "sway"):
            raise ValueError(f"disturbance kind must be none | step | sway, got {self.kind!r}")

    def offset(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        e = np.asarray(self.axis, float)
        z = np.zeros(3)
        if self.kind == "none" or t < self.t0:
            return z, z, z
        if self.kind == "step":
            return self.amplitude * e, z, z
        w = 2.0 * math.pi * self.frequency
        s = t - self.t0
        return (self.amplitude * math.sin(w * s) * e, self.amplitude * w * math.cos(w * s) * e,
                -self.amplitude * w * w * math.sin(w * s) * e)

    def describe(self) -> str:
        ax = "xyz"[int(np.argmax(np.abs(self.axis)))]
        if self.kind == "step":
            return f"CoM step {1e3 * self.amplitude:+.0f} mm along {ax}"
        if self.kind == "sway":
            return f"CoM sway ±{1e3 * self.amplitude:.0f} mm along {ax} at {self.frequency:g} Hz"
        return "no disturbance"


def make_sim(config="hyq", terrain: Terrain = Terrain(), timestep: float = 1e-3) -> MujocoSim:
    return MujocoSim(config, timestep=timestep, ground=terrain.ground, patches=terrain.patches)


def static_penetration(sim: MujocoSim, terrain: Terrain, q: np.ndarray) -> dict[str, float]:
    """Static penetration of each foot at configuration q: (m g / n_feet) / K of the terrain under
    the foot (rigid default floor: 0, it settles by ≈ 2 mm)."""
    import pinocchio as pin

    data = sim.pin_model.createData()
    pin.framesForwardKinematics(sim.pin_model, data, q)
    share = sim.total_mass * GRAVITY / len(sim.foot_frames)
    out = {}
    for f in sim.foot_frames:
        p = data.oMf[sim.pin_model.getFrameId(f)].translation
        params = terrain.params_at(p[0], p[1])
        out[f] = 0.0 if params is None else share / params.stiffness
    return out


# ------------------------------------------------------------------------------------------------
# Standing
# ------------------------------------------------------------------------------------------------


@dataclasses.dataclass
class StandRun:
    """Logs and metrics of one :func:`run_stand`.

    logs (one row per tick, feet in ``feet`` order): t, com (MuJoCo), com_ref, trunk (trunk frame
    position, controller kinematics of the sim state), trunk_ref, base_pos, rpy (base roll, pitch,
    yaw, rad), pen (sim penetration of the foot spheres, m), pen_model (the compliant contacts'
    propagated ε, NaN when rigid), force (sim normal forces, N), force_qp (the QP's), feet (foot
    sites, world), tau, qp_ok, stiffness / damping (the controller's K, D per foot).
    """

    label: str
    contact_model: ContactModel
    terrain: Terrain
    disturbance: Disturbance
    feet: tuple
    effort_limit: np.ndarray
    logs: dict
    metrics: dict
    transient: float

    def row(self) -> dict:
        return {"label": self.label, **self.metrics}


def settle(sim: MujocoSim, terrain: Terrain, duration: float = 0.5, controller_kw: Optional[dict] = None):
    """Resets the sim to the reference posture lowered by the mean static penetration and runs the
    rigid-contact controller for ``duration``. Returns the posture reference q0."""
    config = sim.config
    q0 = reference_configuration(config, sim.pin_model)
    pen = static_penetration(sim, terrain, q0)
    q0[2] -= float(min(pen.values()))  # no foot starts deeper than its static penetration
    sim.reset(q0)
    wc = SoftWalkController(config, sim.urdf_text, ContactModel("rigid"), **(controller_kw or {}))
    q, v = sim.state()
    wc.start(q, v, q_posture=q0)
    for _ in range(int(round(duration / sim.timestep))):
        q, v = sim.state()
        tau, _ = wc.step(q, v)
        sim.step(tau)
    return q0


def run_stand(
    contact_model: ContactModel,
    terrain: Terrain = Terrain.soft(),
    disturbance: Disturbance = Disturbance(),
    duration: float = 4.0,
    transient: float = 1.0,
    settle_time: float = 0.5,
    config="hyq",
    label: Optional[str] = None,
    position_task: str = "auto",
    estimator: Optional[TerrainEstimator] = None,
    estimator_feed: bool = True,
    controller_kw: Optional[dict] = None,
    sim: Optional[MujocoSim] = None,
    stop_on_fall: bool = True,
    callback: Optional[Callable] = None,
) -> StandRun:
    """Standing experiment (module doc). ``estimator``: a :class:`TerrainEstimator` updated every
    tick from the simulator's normal forces and the controller's foot kinematics; with
    ``estimator_feed`` its converged estimates are fed into the controller's compliant contacts.
    """
    config = load_config(config) if isinstance(config, str) else config
    sim = sim if sim is not None else make_sim(config, terrain)
    ckw = dict(controller_kw or {})
    q0 = settle(sim, terrain, settle_time, {k: v for k, v in ckw.items() if k != "position_task"})
    wc = SoftWalkController(config, sim.urdf_text, contact_model, position_task=position_task,
                            dt=sim.timestep, **ckw)
    q, v = sim.state()
    contacts = sim.foot_contacts()
    com0, _ = wc.start(q, v, q_posture=q0, forces={f: contacts[f][1] for f in wc.feet})
    trunk0 = np.array(wc.ctrl.state.frame_position(wc.trunk_id))
    feet = wc.feet
    r = float(config.foot_radius)
    dt = sim.timestep
    n = int(round(duration / dt))
    names = ("t", "com", "com_ref", "trunk", "trunk_ref", "base_pos", "rpy", "pen", "pen_model",
             "force", "force_qp", "feet", "tau", "qp_ok", "stiffness", "damping", "k_est", "d_est")
    L = {k: [] for k in names}
    nominal = sim.base_height()
    fell = False
    wall0 = time.perf_counter()
    for i in range(n):
        t = i * dt
        dp, dv, da = disturbance.offset(t)
        ref = com0 + dp
        wc.com_task.set_reference(ref, dv, da)
        q, v = sim.state()
        tau, sol = wc.step(q, v)
        cf = wc.ctrl.contact_forces() if sol.ok else {}
        st = wc.ctrl.state  # kinematics at (q, v)
        heights = {f: float(st.frame_position(wc.foot_ids[f])[2]) for f in feet}
        rates = {f: float(st.frame_velocity(wc.foot_ids[f])[2]) for f in feet}
        sim.step(tau)
        # mj_step computes the feet and the contact forces at the state it starts from: (q, v) of
        # this tick (before the step they were the last tick's)
        contacts, fpos = sim.foot_contacts(), sim.foot_positions()
        if estimator is not None:
            estimator.update({f: contacts[f][1][2] for f in feet}, heights, rates)
            if estimator_feed:
                estimator.feed(wc)
        L["t"].append(t)
        L["com_ref"].append(ref)
        L["trunk"].append(np.array(wc.ctrl.state.frame_position(wc.trunk_id)))
        L["trunk_ref"].append(trunk0 + dp)
        L["base_pos"].append(q[:3].copy())
        L["rpy"].append(base_rpy(q))
        L["pen"].append([r - fpos[f][2] for f in feet])
        pm = wc.model_penetrations()
        L["pen_model"].append([pm[f] for f in feet])
        L["force"].append([contacts[f][1][2] for f in feet])
        L["force_qp"].append([cf[f][2] if f in cf else np.nan for f in feet])
        L["feet"].append(np.array([fpos[f] for f in feet]))
        L["tau"].append(tau)
        L["qp_ok"].append(bool(sol.ok))
        L["stiffness"].append([wc.stiffness[f] for f in feet])
        L["damping"].append([wc.damping_coef[f] for f in feet])
        if estimator is not None:
            L["k_est"].append([estimator[f].stiffness for f in feet])
            L["d_est"].append([estimator[f].damping for f in feet])
        L["com"].append(np.array(sim.data.subtree_com[sim.base_body]))
        if callback is not None:
            callback(i, wc, sol, sim)
        h = sim.base_height()
        if not (0.5 * nominal < h < 1.5 * nominal) or sim.non_foot_ground_contact():
            fell = True
            if stop_on_fall:
                break
    logs = {k: np.asarray(val, dtype=float) for k, val in L.items() if len(val)}
    logs["truth"] = contact_impedance(sim)
    logs["wall_time"] = time.perf_counter() - wall0
    metrics = stand_metrics(logs, np.array(wc.robot.effort_limit), transient, fell, wc.failures)
    if label is None:
        label = _label(contact_model)
    return StandRun(label, contact_model, terrain, disturbance, feet, np.array(wc.robot.effort_limit),
                    logs, metrics, transient)


def _label(cm: ContactModel) -> str:
    if not cm.compliant:
        return "rigid"
    T = "1 tick" if cm.horizon is None else f"T={1e3 * cm.horizon:g} ms"
    return f"compliant K={cm.stiffness:.3g} D={cm.damping:.3g} ({cm.sync}, {T})"


def stand_metrics(logs: dict, effort_limit: np.ndarray, transient: float, fell: bool = False,
                  failures: int = 0) -> dict:
    """Metrics of a standing run after ``transient`` seconds (all from the simulator):

    base_z_std / base_z_ptp (m), roll/pitch std and peak-to-peak (deg), com_err_rms / com_err_max
    (|MuJoCo CoM − CoM reference|, m), trunk_err_rms (trunk frame − its reference, m),
    pen_max / pen_mean (sim foot penetration, m), pen_model_err_rms (|propagated − sim|
    penetration, m; NaN when rigid), force_err_rms (|QP − sim| normal force, N), slip_max
    (horizontal displacement of a foot site over the whole run, m), tau_max (N m),
    tau_ratio_max, qp_failures (whole run), fell.
    """
    t = logs["t"]
    k = t >= transient
    if not np.any(k):
        k = np.ones_like(t, dtype=bool)
    m = {}
    z = logs["base_pos"][k, 2]
    rpy = np.degrees(logs["rpy"][k])
    m["base_z_std"] = float(np.std(z))
    m["base_z_ptp"] = float(np.ptp(z))
    m["roll_std"], m["pitch_std"] = float(np.std(rpy[:, 0])), float(np.std(rpy[:, 1]))
    m["roll_ptp"], m["pitch_ptp"] = float(np.ptp(rpy[:, 0])), float(np.ptp(rpy[:, 1]))
    e = np.linalg.norm(logs["com"][k] - logs["com_ref"][k], axis=1)
    m["com_err_rms"] = float(np.sqrt(np.mean(e**2)))
    m["com_err_max"] = float(e.max())
    et = np.linalg.norm(logs["trunk"][k] - logs["trunk_ref"][k], axis=1)
    m["trunk_err_rms"] = float(np.sqrt(np.mean(et**2)))
    pen = logs["pen"][k]
    m["pen_max"] = float(pen.max())
    m["pen_mean"] = float(pen.mean())
    pm = logs["pen_model"][k]
    d = pm - pen
    m["pen_model_err_rms"] = float(np.sqrt(np.nanmean(d**2))) if np.any(np.isfinite(d)) else float("nan")
    fe = logs["force_qp"][k] - logs["force"][k]
    m["force_err_rms"] = float(np.sqrt(np.nanmean(fe**2))) if np.any(np.isfinite(fe)) else float("nan")
    feet = logs["feet"]
    m["slip_max"] = float(np.max(np.linalg.norm(feet[:, :, :2] - feet[0, :, :2], axis=2)))
    tau = logs["tau"]
    m["tau_max"] = float(np.max(np.abs(tau)))
    m["tau_ratio_max"] = float(np.max(np.abs(tau) / effort_limit))
    m["qp_failures"] = int(failures)
    m["fell"] = bool(fell)
    m["duration"] = float(t[-1] + (t[1] - t[0] if len(t) > 1 else 0.0))
    return m


# ------------------------------------------------------------------------------------------------
# Estimation on a rigid → soft transition
# ------------------------------------------------------------------------------------------------


def run_estimation(
    terrain: Terrain = Terrain.front_soft(),
    duration: float = 4.0,
    disturbance: Disturbance = Disturbance("sway", 0.03, (1.0, 0.0, 0.0), 1.0),
    contact_model: Optional[ContactModel] = None,
    params: EstimatorParams = EstimatorParams(),
    feed: bool = True,
    config="hyq",
    **kw,
) -> tuple[StandRun, TerrainEstimator]:
    """Standing with two feet on the rigid floor and two on a soft patch (``terrain``), swaying
    the CoM (the load shifts between the feet: the excitation the fit needs), estimating K and D
    of each foot online. The controller starts with compliant contacts at the estimator's prior
    (K = ``params.k0``, "rigid-like") and, with ``feed``, receives the converged estimates.
    """
    config = load_config(config) if isinstance(config, str) else config
    if contact_model is None:
        contact_model = ContactModel("compliant", params.k0, params.d0, sync="blend")
    est = TerrainEstimator(config.foot_frames, params)
    run = run_stand(contact_model, terrain, disturbance, duration=duration, config=config,
                    estimator=est, estimator_feed=feed, label=f"estimation ({contact_model.kind})", **kw)
    return run, est


def contact_impedance(sim: MujocoSim) -> dict[str, tuple[float, float]]:
    """MuJoCo's actual linear stiffness and damping of each foot's ground contact at the current
    state, foot → (K_eq, B_eq) with K_eq = K·I/R and B_eq = B/R of the normal constraint row
    (``efc_KBIP``, ``efc_R``; see the shared simulation notes). NaN for a foot not in contact.
    The rigid default floor gives K_eq ≈ 9.9e4 N/m, B_eq ≈ 4.0e3 N s/m (beyond its 1 mm
    solimp width); a designed soft floor gives its GroundParams."""
    out = {f: (float("nan"), float("nan")) for f in sim.foot_frames}
    d = sim.data
    for i in range(d.ncon):
        c = d.contact[i]
        a = int(c.efc_address)
        if a < 0:
            continue
        g = {int(c.geom1), int(c.geom2)}
        feet = [f for f, gid in sim._foot_geom.items() if gid in g]
        if not feet:
            continue
        K, B, I, _ = d.efc_KBIP[a]
        R = d.efc_R[a]
        out[feet[0]] = (float(K * I / R), float(B / R))
    return out


# ------------------------------------------------------------------------------------------------
# Walking
# ------------------------------------------------------------------------------------------------


def run_soft_walk(contact_model: ContactModel, terrain: Terrain = Terrain.soft(), distance: float = 0.5,
                  config="hyq", position_task: str = "auto", progress: bool = False,
                  estimator: Optional[TerrainEstimator] = None, estimator_feed: bool = True,
                  **walk_kw):
    """:func:`wbid.walk.run_walk` on ``terrain`` with the stance contacts of ``contact_model``
    (a :class:`SoftWalkController` through ``run_walk(controller_factory=...)``).

    ``estimator``: updated after every tick from the simulator's normal forces of the feet that
    are in stance (controller contact and simulator contact) and the controller's kinematics;
    its converged estimates are fed to the controller (``estimator_feed``). The estimates are
    logged in ``result.logs["k_est"]`` / ``["d_est"]`` (n, nf) and the simulator's actual contact
    stiffness in ``["k_true"]`` (NaN off contact).
    """
    from .. import walk as walk_mod

    config = load_config(config) if isinstance(config, str) else config
    sim = make_sim(config, terrain)

    def factory(cfg, urdf_text=None, **kw):
        return SoftWalkController(cfg, urdf_text, contact_model, position_task=position_task,
                                  dt=sim.timestep, **kw)

    extra = {"k_est": [], "d_est": [], "k_true": []}
    user_cb = walk_kw.pop("callback", None)
    feet = tuple(config.foot_frames)

    def callback(tick, wc, sol):
        if estimator is not None:
            st = wc.ctrl.state  # the state of this tick; the sim's forces are from that state too
            contacts = sim.foot_contacts()
            stance = [f for f in feet if wc.ctrl.has_contact(f) and contacts[f][0]]
            estimator.update({f: contacts[f][1][2] for f in feet},
                             {f: float(st.frame_position(wc.foot_ids[f])[2]) for f in feet},
                             {f: float(st.frame_velocity(wc.foot_ids[f])[2]) for f in feet}, stance)
            if estimator_feed:
                estimator.feed(wc)
            extra["k_est"].append([estimator[f].stiffness for f in feet])
            extra["d_est"].append([estimator[f].damping for f in feet])
            imp = contact_impedance(sim)
            extra["k_true"].append([imp[f][0] for f in feet])
        if user_cb is not None:
            user_cb(tick, wc, sol)

    walk_kw["callback"] = callback

    def finish(result):
        for k, v in extra.items():
            if v:
                result.logs[k] = np.asarray(v, float)
        return result

    return finish(walk_mod.run_walk(config, distance=distance, sim=sim, progress=progress,
                                    controller_factory=factory, **walk_kw))
