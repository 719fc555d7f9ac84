"""Finite-difference machinery for the test_fd_* files: every task's and contact's analytic rows
(Jacobian, drift J̇ q̇, gains) against central differences of its own error function.

The error functions are evaluated with Pinocchio's Python bindings on the same URDF
(``wbid_helpers.pin_model``); the independence from wbid's C++ (which calls Pinocchio too) is
the differentiation: wbid's analytic Jacobians and drifts against numerical derivatives.

- Configurations live on a manifold: q ⊕ δ is ``pin.integrate(model, q, δ)`` (δ in the tangent
  space, v's convention: the free-flyer's twist in LOCAL axes), so the Jacobian of f is
  ∂f(q ⊕ δ)/∂δ at δ = 0, one central difference per column.
- q̈ = 0 is the curve q(t) = q ⊕ t v with v held constant (for the free flyer: a constant body
  twist, Pinocchio's SE(3) exponential), so the drift J̇ q̇ is d²/dt² f(q ⊕ t v) at t = 0: a
  second central difference, and ẋ = J v is its first.
- Rotations: f = log3(R(q) R₀ᵀ), R₀ = R(q) at the evaluation point, is a chart of SO(3) at R₀
  whose derivatives at t = 0 are the world angular velocity and its rate: φ(t) = t ω + t²/2 ω̇ +
  O(t³) (the O(t²) term of Ṙ Rᵀ = J_l(φ) φ̇ is φ × φ̇ / 2 = O(t²)), so the position formulas apply.

Tolerances (measured on Panda, HyQ and Talos at the fixed-seed random states: |q_base| ≤ 1 m,
uniformly random base rotation, |v_i| ≤ 1): a central difference has truncation error O(ε²) and
round-off O(u |f| / ε) (u = 2.2e-16), u |f| / ε² for a second difference.
- Jacobians, ε = 1e-6: measured ≤ 5e-10 relative to max |J|; checked at JAC_RTOL = 1e-7.
- Drifts, second differences with h = 1e-4: round-off u |p| / h² ≈ 2e-8 for positions of ~1 m;
  measured ≤ 3.4e-7 relative to max |J̇ q̇|; checked at DRIFT_RTOL = 1e-5 (also for targets b
  that contain a drift). First differences (velocities, the momentum rate Ȧ_g q̇), h = 1e-6:
  ≤ 1e-9.
A relative error of 1e-4 in a Jacobian or 1e-3 in a drift fails every test that checks it (the
files were run against such mutated references), and `check` asserts that the reference is not
trivially small, so a dropped term or a flipped sign cannot pass.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

import wbid
from wbid_helpers import pin_model

JAC_EPS = 1e-6  # step of the Jacobian's central differences
DRIFT_H = 1e-4  # step of the second differences along q ⊕ t v
RATE_H = 1e-6  # step of first differences along q ⊕ t v (velocities, momentum rate)
JAC_RTOL = 1e-7  # relative to the largest entry of the FD reference
DRIFT_RTOL = 1e-5
N_STATES = 3  # random states per robot

# The three kinds of robot, and a frame of each to track.
ROBOTS = {
    "panda": "panda_hand_tcp",  # fixed-base arm, 7 revolute + 2 prismatic joints
    "hyq": "lf_foot",  # floating-base quadruped
    "talos": "arm_left_7_link",  # floating-base humanoid
}


@dataclass
class Robot:
    name: str
    robot: wbid.RobotModel
    model: pin.Model
    data: pin.Data
    q0: np.ndarray

    @property
    def nv(self):
        return self.model.nv

    @property
    def floating(self):
        return self.model.joints[1].nq == 7

    def frame(self, name):
        fid = self.model.getFrameId(name)
        assert fid < self.model.nframes and self.robot.frame_id(name) == fid
        return fid

    def controller(self, *tasks):
        ctrl = wbid.Controller(self.robot)
        for task in tasks:
            ctrl.add_task(task)
        return ctrl


@functools.lru_cache(maxsize=None)
def load(name: str) -> Robot:
    robot = wbid.load_robot(name)
    model = pin_model(name)
    assert (model.nq, model.nv) == (robot.nq, robot.nv)
    q0 = robot.reference_configuration(robot.reference_configuration_names()[0])
    return Robot(name, robot, model, model.createData(), np.asarray(q0))


def random_states(r: Robot, seed: int = 0, n: int = N_STATES, joint_spread=0.3):
    """(q, v) around the reference configuration: joints within their limits, for a floating
    base a base position in [-1, 1]³ m and a uniformly random orientation (far from the
    identity, so world and local axes differ); every velocity in [-1, 1]."""
    rng = np.random.default_rng(seed)
    m = r.model
    states = []
    for _ in range(n):
        q = r.q0.copy()
        j0 = 7 if r.floating else 0
        if r.floating:
            q[:3] = rng.uniform(-1, 1, 3)
            quat = rng.normal(size=4)
            q[3:7] = quat / np.linalg.norm(quat)
        dq = joint_spread * rng.uniform(-1, 1, m.nq - j0)
        q[j0:] = np.clip(q[j0:] + dq, m.lowerPositionLimit[j0:], m.upperPositionLimit[j0:])
        states.append((q, rng.uniform(-1, 1, m.nv)))
    return states


def integrate(r: Robot, q, dv):
    return pin.integrate(r.model, q, dv)


def jacobian_fd(f, r: Robot, q, eps=JAC_EPS):
    """∂f(q ⊕ δ)/∂δ at δ = 0 (len(f) x nv), central differences."""
    cols = []
    for i in range(r.nv):
        d = np.zeros(r.nv)
        d[i] = eps
        cols.append((f(integrate(r, q, d)) - f(integrate(r, q, -d))) / (2 * eps))
    return np.array(cols).T


def rate_fd(f, r: Robot, q, v, h=RATE_H):
    """d/dt f(q ⊕ t v) at t = 0: ẋ = J v."""
    return (f(integrate(r, q, h * v)) - f(integrate(r, q, -h * v))) / (2 * h)


def drift_fd(f, r: Robot, q, v, h=DRIFT_H):
    """d²/dt² f(q ⊕ t v) at t = 0: the drift J̇ q̇ (the acceleration at q̈ = 0)."""
    return (f(integrate(r, q, h * v)) - 2 * f(q) + f(integrate(r, q, -h * v))) / h**2


# --- error functions (Pinocchio) ---------------------------------------------------------------

def placement(r: Robot, fid, q):
    pin.forwardKinematics(r.model, r.data, q)
    pin.updateFramePlacements(r.model, r.data)
    M = r.data.oMf[fid]
    return M.translation.copy(), M.rotation.copy()


def frame_chart(r: Robot, fid, q0):
    """q ↦ [p(q); log3(R(q) R(q0)ᵀ)]: its derivatives at q0 are the frame's velocity and
    classical acceleration [linear; angular] in world axes at the frame origin."""
    _, R0 = placement(r, fid, q0)

    def f(q):
        p, R = placement(r, fid, q)
        return np.concatenate([p, pin.log3(R @ R0.T)])

    return f


def point_function(r: Robot, fid, offset):
    """q ↦ world position of the point `offset` (frame coordinates) of a frame."""

    def f(q):
        p, R = placement(r, fid, q)
        return p + R @ offset

    return f


def com_function(r: Robot):
    return lambda q: pin.centerOfMass(r.model, r.data, q).copy()


def momentum(r: Robot, q, v):
    """Centroidal momentum [linear; angular] about the CoM, world axes."""
    return pin.computeCentroidalMomentum(r.model, r.data, q, v).vector.copy()


# --- rows and comparisons ----------------------------------------------------------------------

def rows_at(ctrl, task, q, v):
    ctrl.update(q, v)
    return task.compute_rows(ctrl)


def dense_qdd(rows, nv):
    """The q̈ block of a task's rows as a dense rows x nv matrix (unit rows of a selection task
    expanded: row i is e_{selection[i]}, or 0 for -1)."""
    A = np.asarray(rows.A_qdd)
    if A.shape == (rows.rows, nv):
        return A
    assert A.shape[1] == 0 and hasattr(rows, "selection"), (
        f"q̈ block of shape {A.shape}: expected {rows.rows} x {nv}, or a selection")
    sel = np.asarray(rows.selection)
    A = np.zeros((rows.rows, nv))
    for i, j in enumerate(sel):
        if j >= 0:
            A[i, j] = 1.0
    return A


def relative_error(analytic, reference):
    analytic, reference = np.asarray(analytic), np.asarray(reference)
    assert analytic.shape == reference.shape, (analytic.shape, reference.shape)
    scale = np.abs(reference).max()
    return np.abs(analytic - reference).max() / scale, scale


def check(analytic, reference, rtol, what, floor=1e-3):
    """Asserts analytic ≈ reference to rtol relative to max |reference|, and that the test can
    fail: the reference is not trivially small (> floor), so a zero, a sign flip or a dropped
    term would miss by ~100 %. Returns the relative error (for the record)."""
    err, scale = relative_error(analytic, reference)
    assert scale > floor, f"{what}: the reference is trivially small ({scale:.2e}): nothing tested"
    assert err < rtol, f"{what}: relative error {err:.2e} > {rtol:.0e} (max |reference| {scale:.3g})"
    assert relative_error(-np.asarray(analytic), reference)[0] > 1.0  # a flipped sign is caught
    return err


def assert_terms_matter(b_reference, rtol, **terms):
    """Every term of a target b is larger than the tolerance of the b check, so dropping it or
    flipping its sign would fail that check."""
    scale = np.abs(b_reference).max()
    for name, term in terms.items():
        size = np.abs(term).max()
        assert size > 100 * rtol * scale, f"the {name} term ({size:.2e}) is lost in b's tolerance"


def block_rotate(R, x):
    """Rows [linear; angular] (6 x n or 6) re-expressed with Rᵀ on each 3-block."""
    x = np.asarray(x, dtype=float)
    out = x.copy()
    out[:3] = R.T @ x[:3]
    out[3:6] = R.T @ x[3:6]
    return out


def random_rotation(rng, angle):
    axis = rng.normal(size=3)
    return pin.exp3(angle * axis / np.linalg.norm(axis))
