"""Leg kinematics and foot forces in the base frame, from the joint encoders (Pinocchio).

Everything here is expressed in the base frame: the model is evaluated with the base at the
identity pose, so a foot's frame translation is the foot position relative to the base and
the LOCAL_WORLD_ALIGNED Jacobians are base-frame Jacobians.

Foot force from the joint torques (quasi-static: the leg's inertia and Coriolis terms are
neglected, which a crawl's slow swings allow). Pinocchio's dynamics
``M a + h = τ + Σ Jᵢᵀ fᵢ`` reduced to a leg's 3 joint rows at ``a = v = 0`` give
``g_leg = τ_leg + J_legᵀ f``, so ``f = J_leg⁻ᵀ (g_leg − τ_leg)`` (the force the ground exerts
on the foot, base frame). ``g`` depends on the gravity direction in the base frame, which the
estimator passes in.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

__all__ = ["LegKinematics"]

_MAX_FORCE = 1e5  # N: a larger estimate means a (near-)singular leg Jacobian


class LegKinematics:
    """Foot positions, leg Jacobians and quasi-static foot forces in the base frame.

    Args:
        model: Pinocchio model with a free-flyer root (nq = 7 + n, nv = 6 + n).
        feet: foot frame names; each foot's parent chain must hold exactly 3 joints.

    After :meth:`update`: ``positions`` (n_feet, 3), ``jac_lin`` / ``jac_ang`` (n_feet, 3, 3)
    (columns: the leg's joints, in ``leg_joints[i]`` order of v[6:]), ``forces`` (n_feet, 3),
    ``singular`` (n_feet,) bool (a near-singular leg: force set to zero).
    """

    def __init__(self, model: pin.Model, feet):
        if model.nq != model.nv + 1 or model.joints[1].nq != 7:
            raise ValueError("LegKinematics needs a model with a free-flyer root joint")
        self.model = pin.Model(model)  # own copy: update() changes its gravity
        self.data = self.model.createData()
        self.feet = tuple(feet)
        self.frame_ids = []
        self.leg_joints = []  # per foot: indices into v[6:] (the joint vector)
        for f in self.feet:
            if not self.model.existFrame(f):
                raise ValueError(f"foot frame {f!r} is not in the model")
            fid = self.model.getFrameId(f)
            chain = [j for j in self.model.supports[self.model.frames[fid].parentJoint] if j > 1]
            idx = [self.model.joints[j].idx_v - 6 for j in chain]
            if len(idx) != 3 or any(self.model.joints[j].nv != 1 for j in chain):
                raise ValueError(f"foot {f!r}: its leg must have 3 one-dof joints, found {len(idx)} dof")
            self.frame_ids.append(fid)
            self.leg_joints.append(np.array(idx, dtype=int))
        self.n = len(self.feet)
        self._leg_index = np.array(self.leg_joints)  # (n, 3) into v[6:]
        self._gather_n = np.arange(self.n)[:, None, None]
        self._gather_r = np.arange(3)[None, :, None]
        self._gather_c = (6 + self._leg_index)[:, None, :]
        self.q = pin.neutral(self.model)  # base at the identity pose
        nf = self.n
        self.positions = np.zeros((nf, 3))
        self.jac_lin = np.zeros((nf, 3, 3))
        self.jac_ang = np.zeros((nf, 3, 3))
        self.forces = np.zeros((nf, 3))
        self.singular = np.zeros(nf, dtype=bool)

    def update(self, q_joints: np.ndarray, tau: np.ndarray | None = None,
               gravity_base: np.ndarray | None = None) -> None:
        """Kinematics at the joint positions ``q_joints``; with ``tau`` (measured joint torques)
        and ``gravity_base`` (gravity vector in the base frame, m/s²) also the foot forces."""
        m, d = self.model, self.data
        self.q[7:] = q_joints
        pin.computeJointJacobians(m, d, self.q)
        pin.updateFramePlacements(m, d)
        # one fancy-indexing gather per quantity: numpy calls, not flops, are the cost here
        J = np.array([pin.getFrameJacobian(m, d, fid, pin.LOCAL_WORLD_ALIGNED) for fid in self.frame_ids])
        self.positions = np.array([d.oMf[fid].translation for fid in self.frame_ids])
        self.jac_lin = J[self._gather_n, self._gather_r, self._gather_c]
        self.jac_ang = J[self._gather_n, self._gather_r + 3, self._gather_c]
        if tau is None or gravity_base is None:
            return
        m.gravity.linear = np.asarray(gravity_base, dtype=float)
        g = pin.computeGeneralizedGravity(m, d, self.q)[6:]
        rhs = (g - tau)[self._leg_index]  # (n, 3)
        JT = np.transpose(self.jac_lin, (0, 2, 1))
        try:
            forces = np.linalg.solve(JT, rhs[..., None])[..., 0]
            bad = ~np.isfinite(forces).all(axis=1) | (np.abs(forces).max(axis=1) > _MAX_FORCE)
        except np.linalg.LinAlgError:  # an exactly singular (stretched) leg
            forces, bad = np.zeros((self.n, 3)), np.ones(self.n, dtype=bool)
        # a near-singular leg gives no force estimate (zero), never inf / NaN
        self.singular = bad
        self.forces = np.where(bad[:, None], 0.0, forces)

    def foot_angular_velocity(self, omega_base: np.ndarray, dq_joints: np.ndarray) -> np.ndarray:
        """(n_feet, 3) angular velocity of each foot frame in the base frame (uses the last
        :meth:`update`): ω_base + J_ang,leg q̇_leg."""
        rates = dq_joints[self._leg_index]
        return omega_base + (self.jac_ang @ rates[..., None])[..., 0]

    def position_covariances(self, encoder_sigma: float, extra_sigma: float) -> np.ndarray:
        """(n_feet, 3, 3) covariance of the kinematic foot positions: encoder noise through the
        leg Jacobian, σ_e² J Jᵀ, plus an isotropic model error σ_x² I."""
        J = self.jac_lin
        return encoder_sigma ** 2 * (J @ np.transpose(J, (0, 2, 1))) + extra_sigma ** 2 * np.eye(3)
