"""MuJoCo simulator of a wbid robot, driven and read in Pinocchio conventions.

    q = [p_world, quaternion (x, y, z, w), joints]          (Pinocchio)
    v = [base linear velocity LOCAL, angular LOCAL, joint rates]
    tau = actuated joint torques in Pinocchio's v[6:] order

Example::

    cfg = load_config("hyq")
    sim = MujocoSim(cfg)
    sim.reset(reference_configuration(cfg))
    for _ in range(1000):
        q, v = sim.state()
        sim.step(controller(q, v))
"""

from __future__ import annotations

from typing import Sequence

import mujoco
import numpy as np

from ..robots import RobotConfig, build_model, load_config, reference_configuration
from .conversions import JointMap
from .fixed_base import FixedBaseJointMap
from .ground import GroundParams, GroundPatch, soft_contact_params
from .model_check import check_inertias
from .spec import add_ground, build_robot_spec

__all__ = ["MujocoSim"]


class MujocoSim:
    """Robot + ground in MuJoCo, stepped with torques.

    Args:
        config: robot configuration (or bundled name, e.g. "hyq").
        timestep: physics step (s).
        ground: None = rigid default floor (MuJoCo solref 0.02 1, K_eq ≈ 1e5 N/m); or
            GroundParams for a compliant floor everywhere.
        patches: rectangular regions with their own GroundParams (None = rigid).
        impratio: MuJoCo friction-to-normal impedance ratio (100: no foot creep).

    Raises ValueError when MuJoCo's masses or inertias differ from Pinocchio's (total, or per
    moving body, see :mod:`.model_check`): the simulator would test another robot.

    Attributes:
        config, urdf_text (the cleaned URDF also used by Pinocchio), pin_model, model (MjModel),
        data (MjData), joint_map (JointMap), foot_frames, diag_a (measured efc_diagA of the foot
        normal rows at the reference configuration, 1/kg; None on a rigid floor).
    """

    def __init__(self, config: RobotConfig | str, timestep: float = 1e-3,
                 ground: GroundParams | None = None,
                 patches: Sequence[GroundPatch] = (), impratio: float = 100.0):
        self.config = load_config(config) if isinstance(config, str) else config
        self.urdf_text = self.config.urdf_text()
        self.pin_model = build_model(self.config, self.urdf_text)
        spec, info = build_robot_spec(self.config, self.urdf_text, timestep, impratio)
        add_ground(spec, info, self.config.friction, ground, patches)
        self.spec = spec
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.joint_map = (FixedBaseJointMap if self.config.fixed_base else JointMap).from_models(
            self.pin_model, self.model)
        self.foot_frames = tuple(self.config.foot_frames)

        m = self.model
        name2id = lambda obj, n: mujoco.mj_name2id(m, obj, n)  # noqa: E731
        self.base_body = name2id(mujoco.mjtObj.mjOBJ_BODY, info.root_body)
        self._foot_site = {f: name2id(mujoco.mjtObj.mjOBJ_SITE, s) for f, s in info.foot_sites.items()}
        self._foot_geom = {f: name2id(mujoco.mjtObj.mjOBJ_GEOM, g) for f, g in info.foot_geoms.items()}
        self._geom_to_foot = {g: f for f, g in self._foot_geom.items()}
        self._ground = {name2id(mujoco.mjtObj.mjOBJ_GEOM, g) for g in info.ground_geoms}
        self.trunk_geoms = [name2id(mujoco.mjtObj.mjOBJ_GEOM, g) for g in info.trunk_geoms]
        self.dropped_meshes = info.dropped_meshes
        # The simulated robot must be the controller's: masses and inertias per moving body.
        check_inertias(self.pin_model, m, None if self.config.fixed_base else self.base_body)
        self.total_mass = float(m.body_subtreemass[self.base_body])

        self.diag_a = None
        if info.soft_ground:
            self._set_soft_ground(info.soft_ground)
        self.reset(reference_configuration(self.config, self.pin_model))

    # ------------------------------------------------------------------ setup helpers
    def _measure_diag_a(self) -> float:
        """Mean efc_diagA of the foot normal contact rows, feet 0.5 mm into the floor at the
        reference configuration (the floor's solref does not change diagA)."""
        q = reference_configuration(self.config, self.pin_model)
        q[2] -= 5e-4
        self.reset(q)
        rows = [
            self.data.efc_diagA[c.efc_address]
            for c in self.data.contact[: self.data.ncon]
            if c.efc_address >= 0 and (c.geom1 in self._geom_to_foot or c.geom2 in self._geom_to_foot)
        ]
        if not rows:
            raise RuntimeError("could not measure efc_diagA: no foot contact at the reference pose")
        return float(np.mean(rows))

    def _set_soft_ground(self, soft: dict[str, GroundParams]) -> None:
        need = any(p.diag_a is None for p in soft.values())
        self.diag_a = self._measure_diag_a() if need else None
        for name, params in soft.items():
            gid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, name)
            diag_a = params.diag_a if params.diag_a is not None else self.diag_a
            solref, solimp = soft_contact_params(params, diag_a)
            self.model.geom_solref[gid] = solref
            self.model.geom_solimp[gid] = solimp

    # ------------------------------------------------------------------ state
    @property
    def time(self) -> float:
        return float(self.data.time)

    @property
    def timestep(self) -> float:
        return float(self.model.opt.timestep)

    def reset(self, q: np.ndarray, v: np.ndarray | None = None) -> None:
        """Set the state (Pinocchio convention), zero controls and time, run mj_forward."""
        mujoco.mj_resetData(self.model, self.data)
        self.joint_map.q_to_qpos(q, self.data.qpos)
        if v is not None:
            self.joint_map.v_to_qvel(v, q, self.data.qvel)
        mujoco.mj_forward(self.model, self.data)

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """(q, v) in Pinocchio convention, read from MuJoCo's data (fresh copies)."""
        q = self.joint_map.qpos_to_q(self.data.qpos)
        v = self.joint_map.qvel_to_v(self.data.qvel, q)
        return q, v

    def step(self, tau: np.ndarray) -> None:
        """Apply actuated torques (Pinocchio order, length nv - 6) and advance one timestep.

        MuJoCo clamps them to the URDF effort limits (actuator ctrlrange)."""
        self.joint_map.tau_to_ctrl(tau, self.data.ctrl)
        mujoco.mj_step(self.model, self.data)

    def base_height(self) -> float:
        """z of the base (root joint) frame origin in the world (m); a fixed base's: 0."""
        if self.config.fixed_base:
            return 0.0
        return float(self.data.qpos[self.joint_map.base_qpos + 2])

    def com_velocity(self) -> np.ndarray:
        """The robot's CoM velocity (world, m/s) at the state of the positions and velocities
        MuJoCo last computed (after :meth:`step`: the state the step started from, like
        ``subtree_com``)."""
        mujoco.mj_subtreeVel(self.model, self.data)
        return self.data.subtree_linvel[self.base_body].copy()

    # ------------------------------------------------------------------ feet and contacts
    def foot_positions(self) -> dict[str, np.ndarray]:
        """World position of each foot frame (sphere centre), from the MuJoCo sites."""
        return {f: self.data.site_xpos[s].copy() for f, s in self._foot_site.items()}

    def foot_angular_velocities(self) -> np.ndarray:
        """(n_feet, 3) world angular velocity of each foot (its site's body), in foot_frames order."""
        out = np.zeros((len(self.foot_frames), 3))
        res = np.zeros(6)
        for k, f in enumerate(self.foot_frames):
            mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_SITE, self._foot_site[f], res, 0)
            out[k] = res[:3]
        return out

    def _contact_force(self, i: int) -> tuple[float, np.ndarray]:
        """(normal force, force exerted by geom1 on geom2 in the world frame) of contact i.

        MuJoCo's contact frame rows are (normal, tangent1, tangent2), the normal pointing from
        geom1 to geom2; mj_contactForce gives the force on geom2 in that frame."""
        f6 = np.zeros(6)
        mujoco.mj_contactForce(self.model, self.data, i, f6)
        frame = self.data.contact[i].frame.reshape(3, 3)
        return float(f6[0]), frame.T @ f6[:3]

    def foot_contacts(self) -> dict[str, tuple[bool, np.ndarray]]:
        """Per foot frame: (in_contact, force exerted by the ground on the foot, world frame).

        in_contact: MuJoCo has an active contact between the foot sphere and a ground geom with a
        positive normal force. Forces of several contacts (e.g. at a patch seam) are summed."""
        out = {f: [False, np.zeros(3)] for f in self.foot_frames}
        for i in range(self.data.ncon):
            c = self.data.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            if g2 in self._geom_to_foot and g1 in self._ground:
                foot, sign = self._geom_to_foot[g2], 1.0
            elif g1 in self._geom_to_foot and g2 in self._ground:
                foot, sign = self._geom_to_foot[g1], -1.0
            else:
                continue
            if c.efc_address < 0:
                continue
            fn, f = self._contact_force(i)
            out[foot][1] += sign * f
            if fn > 0.0:
                out[foot][0] = True
        return {k: (bool(a), b) for k, (a, b) in out.items()}

    def non_foot_ground_contact(self) -> bool:
        """True if any robot geom other than a foot sphere touches a ground geom."""
        for i in range(self.data.ncon):
            c = self.data.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            if g1 in self._ground and g2 not in self._ground and g2 not in self._geom_to_foot:
                return True
            if g2 in self._ground and g1 not in self._ground and g1 not in self._geom_to_foot:
                return True
        return False
