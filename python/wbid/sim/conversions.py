"""State and force conversions between MuJoCo and Pinocchio for a floating-base robot.

Conventions
-----------
Pinocchio (used everywhere in wbid):
    q = [p_world (3), quaternion (x, y, z, w), joints]             (nq = 7 + n)
    v = [R^T dp/dt (base linear velocity, LOCAL), omega (LOCAL), dq]  (nv = 6 + n)
MuJoCo (free joint first):
    qpos = [p_world (3), quaternion (w, x, y, z), joints]
    qvel = [dp/dt (WORLD), omega (BODY = LOCAL), dq]

R is the base rotation (body -> world). With T = blkdiag(R, I3, P) (P the joint permutation)
    qvel = T v,   M_pin = T^T M_mj T,   h_pin = T^T qfrc_mj,   J_pin(LOCAL_WORLD_ALIGNED) = J_mj T.

Joints are matched BY NAME: the orders differ (e.g. HyQ MuJoCo lf, rf, lh, rh vs Pinocchio
lf, lh, rf, rh). Only 1-dof joints (revolute, prismatic) are supported besides the free base.
Actuated-joint torques ``tau`` are in Pinocchio's order, i.e. the order of v[6:].
"""

from __future__ import annotations

import dataclasses
import math
from typing import Sequence

import numpy as np

__all__ = [
    "JointMap",
    "base_rpy",
    "quat_wxyz_to_xyzw",
    "quat_xyzw_to_wxyz",
    "quat_xyzw_to_matrix",
]


def quat_wxyz_to_xyzw(quat: np.ndarray) -> np.ndarray:
    """MuJoCo quaternion (w, x, y, z) -> Pinocchio storage (x, y, z, w)."""
    quat = np.asarray(quat, dtype=float)
    return np.array([quat[1], quat[2], quat[3], quat[0]])


def quat_xyzw_to_wxyz(quat: np.ndarray) -> np.ndarray:
    """Pinocchio storage (x, y, z, w) -> MuJoCo quaternion (w, x, y, z)."""
    quat = np.asarray(quat, dtype=float)
    return np.array([quat[3], quat[0], quat[1], quat[2]])


def quat_xyzw_to_matrix(quat: np.ndarray) -> np.ndarray:
    """Rotation matrix (body -> world) of a quaternion stored (x, y, z, w); normalises it."""
    x, y, z, w = np.asarray(quat, dtype=float) / np.linalg.norm(quat)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


@dataclasses.dataclass(frozen=True)
class JointMap:
    """Index maps between Pinocchio's and MuJoCo's vectors, built from joint names.

    For Pinocchio actuated joint k (q index 7 + k, v index 6 + k, tau index k):
        qpos_index[k], qvel_index[k]  MuJoCo addresses of the joint with the same name;
        ctrl_index[k]                 MuJoCo actuator driving it (gear 1 motor), or -1.
    ``nq_mj``/``nv_mj``/``nu_mj`` are MuJoCo's sizes (they may exceed the robot's, e.g. with
    extra free bodies); entries not mapped are left zero when writing MuJoCo vectors.
    """

    joint_names: tuple[str, ...]
    qpos_index: np.ndarray
    qvel_index: np.ndarray
    ctrl_index: np.ndarray
    nq_mj: int
    nv_mj: int
    nu_mj: int
    base_qpos: int = 0
    base_qvel: int = 0

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    @property
    def nq(self) -> int:
        """Pinocchio nq."""
        return 7 + self.n_joints

    @property
    def nv(self) -> int:
        """Pinocchio nv."""
        return 6 + self.n_joints

    # ---------------------------------------------------------------- construction
    @classmethod
    def from_names(
        cls,
        pin_joint_names: Sequence[str],
        mj_joint_names: Sequence[str],
        mj_qpos_adr: Sequence[int],
        mj_dof_adr: Sequence[int],
        mj_actuator_joints: Sequence[str],
        nq_mj: int,
        nv_mj: int,
        base_qpos: int = 0,
        base_qvel: int = 0,
    ) -> "JointMap":
        """Build from plain lists (no library needed).

        pin_joint_names: Pinocchio actuated joints in v[6:] order.
        mj_joint_names / mj_qpos_adr / mj_dof_adr: MuJoCo 1-dof joints and their addresses.
        mj_actuator_joints: joint name driven by each MuJoCo actuator, in ctrl order.
        """
        pos = {n: i for i, n in enumerate(mj_joint_names)}
        act = {n: i for i, n in enumerate(mj_actuator_joints)}
        missing = [n for n in pin_joint_names if n not in pos]
        if missing:
            raise KeyError(f"joints missing in the MuJoCo model: {missing}")
        qpos_index = np.array([mj_qpos_adr[pos[n]] for n in pin_joint_names], dtype=int)
        qvel_index = np.array([mj_dof_adr[pos[n]] for n in pin_joint_names], dtype=int)
        ctrl_index = np.array([act.get(n, -1) for n in pin_joint_names], dtype=int)
        return cls(
            tuple(pin_joint_names), qpos_index, qvel_index, ctrl_index,
            int(nq_mj), int(nv_mj), len(mj_actuator_joints), int(base_qpos), int(base_qvel),
        )

    @classmethod
    def from_models(cls, pin_model, mj_model) -> "JointMap":
        """Build from a Pinocchio model (free-flyer root) and a compiled ``mujoco.MjModel``
        whose first joint is the robot's free joint."""
        import mujoco

        names = []
        for j in range(2, pin_model.njoints):  # 0 universe, 1 root_joint
            if pin_model.joints[j].nq != 1 or pin_model.joints[j].nv != 1:
                raise ValueError(f"joint {pin_model.names[j]} is not a 1-dof joint")
            names.append(pin_model.names[j])
        # keep the v[6:] order even if Pinocchio's idx_v were not increasing
        names = [n for _, n in sorted((pin_model.joints[pin_model.getJointId(n)].idx_v, n) for n in names)]
        free_t = int(mujoco.mjtJoint.mjJNT_FREE)
        one_dof = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
        free = [j for j in range(mj_model.njnt) if int(mj_model.jnt_type[j]) == free_t]
        if not free:
            raise ValueError("MuJoCo model has no free joint")
        base = free[0]
        mj_names, qadr, dadr = [], [], []
        for j in range(mj_model.njnt):
            if int(mj_model.jnt_type[j]) in one_dof:
                mj_names.append(mujoco.mj_id2name(mj_model, mujoco.mjtObj.mjOBJ_JOINT, j))
                qadr.append(int(mj_model.jnt_qposadr[j]))
                dadr.append(int(mj_model.jnt_dofadr[j]))
        act_joints = []
        for a in range(mj_model.nu):
            if int(mj_model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT):
                jid = int(mj_model.actuator_trnid[a, 0])
                act_joints.append(mujoco.mj_id2name(mj_model, mujoco.mjtObj.mjOBJ_JOINT, jid))
            else:
                act_joints.append("")
        return cls.from_names(
            names, mj_names, qadr, dadr, act_joints, mj_model.nq, mj_model.nv,
            int(mj_model.jnt_qposadr[base]), int(mj_model.jnt_dofadr[base]),
        )

    # ---------------------------------------------------------------- configuration
    def qpos_to_q(self, qpos: np.ndarray) -> np.ndarray:
        """MuJoCo qpos -> Pinocchio q."""
        qpos = np.asarray(qpos, dtype=float)
        b = self.base_qpos
        q = np.empty(self.nq)
        q[0:3] = qpos[b:b + 3]
        q[3:7] = quat_wxyz_to_xyzw(qpos[b + 3:b + 7])
        q[7:] = qpos[self.qpos_index]
        return q

    def q_to_qpos(self, q: np.ndarray, qpos: np.ndarray | None = None) -> np.ndarray:
        """Pinocchio q -> MuJoCo qpos (written into ``qpos`` if given, else a zero vector)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.nq,):
            raise ValueError(f"q must have shape ({self.nq},), got {q.shape}")
        out = np.zeros(self.nq_mj) if qpos is None else qpos
        b = self.base_qpos
        out[b:b + 3] = q[0:3]
        out[b + 3:b + 7] = quat_xyzw_to_wxyz(q[3:7])
        out[self.qpos_index] = q[7:]
        return out

    # ---------------------------------------------------------------- velocity
    def velocity_map(self, q: np.ndarray) -> np.ndarray:
        """T (nv_mj x nv) with qvel = T v (Pinocchio q gives the base rotation R)."""
        T = np.zeros((self.nv_mj, self.nv))
        b = self.base_qvel
        T[b:b + 3, 0:3] = quat_xyzw_to_matrix(q[3:7])
        T[b + 3:b + 6, 3:6] = np.eye(3)
        T[self.qvel_index, 6 + np.arange(self.n_joints)] = 1.0
        return T

    def qvel_to_v(self, qvel: np.ndarray, q: np.ndarray) -> np.ndarray:
        """MuJoCo qvel -> Pinocchio v (q: Pinocchio configuration, for the base rotation)."""
        qvel = np.asarray(qvel, dtype=float)
        b = self.base_qvel
        v = np.empty(self.nv)
        v[0:3] = quat_xyzw_to_matrix(q[3:7]).T @ qvel[b:b + 3]
        v[3:6] = qvel[b + 3:b + 6]
        v[6:] = qvel[self.qvel_index]
        return v

    def v_to_qvel(self, v: np.ndarray, q: np.ndarray, qvel: np.ndarray | None = None) -> np.ndarray:
        """Pinocchio v -> MuJoCo qvel (written into ``qvel`` if given, else a zero vector)."""
        v = np.asarray(v, dtype=float)
        if v.shape != (self.nv,):
            raise ValueError(f"v must have shape ({self.nv},), got {v.shape}")
        out = np.zeros(self.nv_mj) if qvel is None else qvel
        b = self.base_qvel
        out[b:b + 3] = quat_xyzw_to_matrix(q[3:7]) @ v[0:3]
        out[b + 3:b + 6] = v[3:6]
        out[self.qvel_index] = v[6:]
        return out

    # ---------------------------------------------------------------- acceleration
    def qacc_to_a(self, qacc: np.ndarray, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """MuJoCo qacc -> Pinocchio a = dv/dt. T depends on q, so a != T^-1 qacc:
        a_lin = R^T qacc_lin - omega x v_lin (v_lin, omega from Pinocchio v)."""
        qacc = np.asarray(qacc, dtype=float)
        b = self.base_qvel
        a = np.empty(self.nv)
        a[0:3] = quat_xyzw_to_matrix(q[3:7]).T @ qacc[b:b + 3] - np.cross(v[3:6], v[0:3])
        a[3:6] = qacc[b + 3:b + 6]
        a[6:] = qacc[self.qvel_index]
        return a

    def a_to_qacc(self, a: np.ndarray, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Pinocchio a -> MuJoCo qacc: qacc_lin = R (a_lin + omega x v_lin)."""
        a = np.asarray(a, dtype=float)
        b = self.base_qvel
        out = np.zeros(self.nv_mj)
        out[b:b + 3] = quat_xyzw_to_matrix(q[3:7]) @ (a[0:3] + np.cross(v[3:6], v[0:3]))
        out[b + 3:b + 6] = a[3:6]
        out[self.qvel_index] = a[6:]
        return out

    # ---------------------------------------------------------------- forces
    def qfrc_to_pin(self, qfrc: np.ndarray, q: np.ndarray) -> np.ndarray:
        """MuJoCo generalised force -> Pinocchio generalised force: T^T qfrc (same power).

        Note: MuJoCo's qfrc_bias is the force at qacc = 0, i.e. T^T qfrc_bias =
        rnea(q, v, qacc_to_a(0, q, v)); rnea(q, v, 0) = T^T (qfrc_bias + M_mj a_to_qacc(0, q, v)).
        """
        qfrc = np.asarray(qfrc, dtype=float)
        b = self.base_qvel
        out = np.empty(self.nv)
        out[0:3] = quat_xyzw_to_matrix(q[3:7]).T @ qfrc[b:b + 3]
        out[3:6] = qfrc[b + 3:b + 6]
        out[6:] = qfrc[self.qvel_index]
        return out

    def tau_to_ctrl(self, tau: np.ndarray, ctrl: np.ndarray | None = None) -> np.ndarray:
        """Actuated torques in Pinocchio order (v[6:]) -> MuJoCo ctrl (gear-1 motors)."""
        tau = np.asarray(tau, dtype=float)
        if tau.shape != (self.n_joints,):
            raise ValueError(f"tau must have shape ({self.n_joints},), got {tau.shape}")
        if np.any(self.ctrl_index < 0):
            raise ValueError("some joints have no actuator")
        out = np.zeros(self.nu_mj) if ctrl is None else ctrl
        out[self.ctrl_index] = tau
        return out

    def ctrl_to_tau(self, ctrl: np.ndarray) -> np.ndarray:
        """MuJoCo ctrl -> actuated torques in Pinocchio order."""
        return np.asarray(ctrl, dtype=float)[self.ctrl_index]


def base_rpy(q: np.ndarray) -> np.ndarray:
    """ZYX Euler angles (roll about x, pitch about y, yaw about z) of the base rotation of a
    free-flyer configuration ``q`` (Pinocchio order: quaternion x, y, z, w in ``q[3:7]``)."""
    x, y, z, w = q[3:7]
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.array([roll, pitch, yaw])
