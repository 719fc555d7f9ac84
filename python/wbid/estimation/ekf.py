"""Error-state EKF of a legged robot's base with the stance feet in the state (Bloesch et al.
2013, "State estimation for legged robots: consistent fusion of leg kinematics and IMU").

Nominal state: base position ``p`` and velocity ``v`` (world), orientation ``R`` (base →
world), foot positions ``d_i`` (world), accelerometer and gyro biases ``b_a``, ``b_g`` (IMU
frame). Error state (order of the covariance, 15 + 3 n):
``[δp, δv, δθ, δd_1 … δd_n, δb_a, δb_g]`` with the attitude error local,
``R = R̂ Exp(δθ)``.

Prediction (IMU, the discretisation MuJoCo integrates with: semi-implicit Euler):
``R⁺ = R Exp((ω̃ − b_g) dt)``, ``v⁺ = v + dt (R (f̃ − b_a) + g)``, ``p⁺ = p + dt v⁺``, feet and
biases constant (random walks). Measurement: each stance foot's position in the base frame from
the leg kinematics, ``s_i = Rᵀ (d_i − p) + noise``; its Jacobian is ``−Rᵀ`` on δp,
``[ŝ_i]×`` on δθ, ``Rᵀ`` on δd_i. Yaw and the absolute position are unobservable (they drift);
roll, pitch, the velocity and the gyro bias are observable while feet stand.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

__all__ = ["BaseEKF", "skew"]

GRAVITY = np.array([0.0, 0.0, -9.81])


def skew(w: np.ndarray) -> np.ndarray:
    """[w]×, the matrix of the cross product w × ·."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


try:  # LAPACK's SPD solve without numpy.linalg's per-call overhead (3x faster at 12x12)
    from scipy.linalg.lapack import dposv as _dposv
except ImportError:  # pragma: no cover - scipy is optional
    _dposv = None

# [w]× flattened row-major is w @ _SKEW: (m, 3) vectors -> (m, 9) matrices in one product.
_SKEW = np.zeros((3, 9))
for _i, _j, _k, _sign in ((0, 1, 2, -1), (0, 2, 1, 1), (1, 0, 2, 1), (1, 2, 0, -1), (2, 0, 1, -1), (2, 1, 0, 1)):
    _SKEW[_k, 3 * _i + _j] = _sign


def _spd_solve(S: np.ndarray, B: np.ndarray) -> np.ndarray:
    """S⁻¹ B for a symmetric positive definite S."""
    if _dposv is not None:
        _, x, info = _dposv(S, B)
        if info == 0:
            return x
    return np.linalg.solve(S, B)


class BaseEKF:
    """The filter arithmetic (no sensors, no robot model): see the module docstring.

    Written for numpy's per-call overhead (≈ 1 µs a call here, more than the flops): few
    calls, cached noise diagonals, one gather per block.

    Args:
        n_feet: number of feet in the state.
        noise: dict of continuous noise densities² (units²·s): "gyro", "accel", "gyro_bias",
            "accel_bias", "foot_stance", "foot_swing".
    """

    def __init__(self, n_feet: int, noise: dict):
        self.n = n = int(n_feet)
        self.dim = 15 + 3 * n
        self.noise = dict(noise)
        self.i_p, self.i_v, self.i_th = slice(0, 3), slice(3, 6), slice(6, 9)
        self.i_ba = slice(9 + 3 * n, 12 + 3 * n)
        self.i_bg = slice(12 + 3 * n, 15 + 3 * n)
        self.p = np.zeros(3)
        self.v = np.zeros(3)
        self.R = np.eye(3)
        self.d = np.zeros((n, 3))
        self.ba = np.zeros(3)
        self.bg = np.zeros(3)
        self.P = np.eye(self.dim)
        self._F = np.eye(self.dim)
        self._F_dt = None
        self._q_cache: dict = {}
        self._diag = np.arange(self.dim)
        self._foot_cols = 9 + 3 * np.arange(n)[:, None] + np.arange(3)[None, :]  # (n, 3)

    def i_d(self, i: int) -> slice:
        return slice(9 + 3 * i, 12 + 3 * i)

    def _process_noise(self, dt: float, stance: np.ndarray) -> np.ndarray:
        """Diagonal of the discrete process noise (cached per dt and stance pattern)."""
        key = (dt, stance.tobytes())
        q = self._q_cache.get(key)
        if q is None:
            nz, n = self.noise, self.n
            q = np.zeros(self.dim)
            q[0:3] = nz["accel"] * dt ** 3 / 3.0  # position noise of the integrated velocity
            q[3:6] = nz["accel"] * dt
            q[6:9] = nz["gyro"] * dt
            q[9:9 + 3 * n] = np.repeat(np.where(stance, nz["foot_stance"], nz["foot_swing"]), 3) * dt
            q[self.i_ba] = nz["accel_bias"] * dt
            q[self.i_bg] = nz["gyro_bias"] * dt
            self._q_cache[key] = q
        return q

    # ------------------------------------------------------------------ prediction
    def predict(self, gyro: np.ndarray, accel: np.ndarray, dt: float, stance: np.ndarray) -> None:
        """Propagate the state and covariance by one IMU sample; ``stance`` (n,) bool selects
        the feet whose position random walk is the stance one."""
        w = gyro - self.bg
        f = accel - self.ba
        R0 = self.R
        self.v = self.v + dt * (R0 @ f + GRAVITY)
        self.p = self.p + dt * self.v
        dR = pin.exp3(w * dt)
        self.R = R0 @ dR

        F = self._F  # identity outside the blocks written here (kept between calls)
        if self._F_dt != dt:
            F[0:3, 3:6] = dt * np.eye(3)
            F[6:9, self.i_bg] = -dt * np.eye(3)
            self._F_dt = dt
        Fv_th = (-dt) * (R0 @ skew(f))
        Fv_ba = (-dt) * R0
        F[3:6, 6:9] = Fv_th
        F[3:6, self.i_ba] = Fv_ba
        F[0:3, 6:9] = dt * Fv_th  # p⁺ uses v⁺
        F[0:3, self.i_ba] = dt * Fv_ba
        F[6:9, 6:9] = dR.T
        P = F @ self.P @ F.T
        P[self._diag, self._diag] += self._process_noise(dt, stance)
        self.P = P

    # ------------------------------------------------------------------ feet
    def anchor_foot(self, i: int, s: np.ndarray, cov_s: np.ndarray) -> None:
        """(Re)place foot i at the measured base-frame position ``s`` (covariance ``cov_s``):
        ``d_i = p + R s``, with the covariance this implies (correlated with p and θ)."""
        self.d[i] = self.p + self.R @ s
        G = np.zeros((3, self.dim))  # δd_i = δp − R [s]× δθ + R δs
        G[:, 0:3] = np.eye(3)
        G[:, 6:9] = -self.R @ skew(s)
        di = self.i_d(i)
        P = self.P
        P[di, :] = 0.0
        P[:, di] = 0.0
        GP = G @ P
        P[di, :] = GP
        P[:, di] = GP.T
        P[di, di] = GP @ G.T + self.R @ cov_s @ self.R.T

    def move_feet(self, delta: np.ndarray, mask: np.ndarray) -> None:
        """Shift the feet of ``mask`` (world) by ``delta`` (n, 3): the modelled motion of rolling
        feet."""
        self.d = self.d + np.where(mask[:, None], delta, 0.0)

    # ------------------------------------------------------------------ update
    def update_feet(self, feet: np.ndarray, s: np.ndarray, cov_s: np.ndarray) -> np.ndarray:
        """Fuse the base-frame positions ``s`` (m, 3) of feet ``feet`` (indices, m) with their
        covariances ``cov_s`` (m, 3, 3). Returns the residuals (m, 3) before the update."""
        m = len(feet)
        if m == 0:
            return np.zeros((0, 3))
        Rt = self.R.T
        pred = (self.d[feet] - self.p) @ self.R  # rows: Rᵀ (d_i − p)
        y = (s - pred).reshape(-1)
        H3 = np.zeros((m, 3, self.dim))
        H3[:, :, 0:3] = -Rt
        H3[:, :, 6:9] = (pred @ _SKEW).reshape(m, 3, 3)
        ar = np.arange(m)
        H3[ar[:, None, None], np.arange(3)[None, :, None], self._foot_cols[feet][:, None, :]] = Rt
        H = H3.reshape(3 * m, self.dim)
        N4 = np.zeros((m, 3, m, 3))
        N4[ar, :, ar, :] = cov_s
        PHt = self.P @ H.T
        S = H @ PHt + N4.reshape(3 * m, 3 * m)
        X = _spd_solve(S, PHt.T)  # S⁻¹ H P, i.e. Kᵀ
        dx = y @ X
        P = self.P - PHt @ X
        self.P = 0.5 * (P + P.T)
        self._inject(dx)
        return y.reshape(m, 3)

    def _inject(self, dx: np.ndarray) -> None:
        self.p = self.p + dx[0:3]
        self.v = self.v + dx[3:6]
        self.R = self.R @ pin.exp3(dx[6:9])
        self.d = self.d + dx[9:9 + 3 * self.n].reshape(self.n, 3)
        self.ba = self.ba + dx[self.i_ba]
        self.bg = self.bg + dx[self.i_bg]
