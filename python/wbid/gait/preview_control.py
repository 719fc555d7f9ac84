"""ZMP preview control on the cart-table (linear inverted pendulum) model (pure numpy).

Per horizontal axis, the CoM ``c`` at constant height ``h`` driven by its jerk ``u``::

    x = (c, ċ, c̈),   x⁺ = A x + B u,   zmp p = C x = c − (h / g) c̈

The CoM plan minimises Σ Q (p_k − r_k)² + R u_k² over an infinite horizon for a ZMP reference
``r`` known ahead (Kajita et al., "Biped walking pattern generation by using preview control of
zero-moment point", ICRA 2003, without the integral action: the plan is computed offline on the
model itself, so there is no model error to integrate). Dynamic programming gives

    u_k = −K x_k + Σ_{j≥1} G_j r_{k+j},   G_j = (R + BᵀPB)⁻¹ Bᵀ (A − BK)ᵀ⁽ʲ⁻¹⁾ Cᵀ Q

summed over the preview's N samples plus, in closed form, the tail beyond it for a reference that
stays at r_{k+N} (Σ_{j>N} G_j = (R + BᵀPB)⁻¹ Bᵀ (A − BK)ᵀᴺ (I − (A − BK)ᵀ)⁻¹ Cᵀ Q): a plan that
ends standing still is then the infinite horizon's optimum exactly; P is the discrete Riccati
equation's solution (solved here by its fixed-point iteration: a
3 × 3 matrix, no scipy needed). Between samples the jerk is constant, so the plan is a
piecewise cubic: C² everywhere (:meth:`PreviewPlan.at`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["cart_table", "preview_gains", "PreviewPlan", "plan_com"]

GRAVITY = 9.81


def cart_table(dt: float, height: float, gravity: float = GRAVITY):
    """(A, B, C) of the cart-table model sampled at ``dt`` (exact for a piecewise-constant jerk)."""
    if not dt > 0.0 or not height > 0.0:
        raise ValueError(f"cart_table: dt and height must be > 0, got {dt}, {height}")
    A = np.array([[1.0, dt, dt * dt / 2.0], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    B = np.array([dt ** 3 / 6.0, dt * dt / 2.0, dt])
    C = np.array([1.0, 0.0, -height / gravity])
    return A, B, C


def preview_gains(A, B, C, n_preview: int, q: float = 1.0, r: float = 1e-6, tol: float = 1e-13,
                  max_iterations: int = 200_000):
    """(K (3,), G (n_preview,), g_tail) of the preview controller
    ``u = −K x + Σ_{j=1..N} G_j r_{k+j} + g_tail r_{k+N}``."""
    P = np.outer(C, C) * q
    Qx = P.copy()
    for _ in range(max_iterations):
        PB = P @ B
        s = r + B @ PB
        P_next = Qx + A.T @ P @ A - np.outer(A.T @ PB, PB @ A) / s
        if np.max(np.abs(P_next - P)) <= tol * max(1.0, np.max(np.abs(P_next))):
            P = P_next
            break
        P = P_next
    else:  # pragma: no cover - the iteration converges for every dt, height, q, r > 0
        raise RuntimeError("preview_gains: the Riccati iteration did not converge")
    s = r + B @ P @ B
    K = (B @ P @ A) / s
    Ac = A - np.outer(B, K)
    G = np.empty(int(n_preview))
    w = C * q  # (Acᵀ)^(j-1) Cᵀ Q
    for j in range(int(n_preview)):
        G[j] = (B @ w) / s
        w = Ac.T @ w
    g_tail = (B @ np.linalg.solve(np.eye(3) - Ac.T, w)) / s  # w = (Acᵀ)ᴺ Cᵀ Q here
    return K, G, g_tail


@dataclass
class PreviewPlan:
    """A CoM plan: the states ``x`` (n + 1, 3, axes) at ``t0 + k dt`` and the jerks ``u`` (n, axes)
    between them; :meth:`at` evaluates it anywhere (clamped to its span)."""

    t0: float
    dt: float
    x: np.ndarray
    u: np.ndarray

    @property
    def t1(self) -> float:
        return self.t0 + self.dt * len(self.u)

    def at(self, t: float):
        """(position, velocity, acceleration) per axis at ``t``: the cubic of the sample's jerk."""
        n = len(self.u)
        s = min(max(float(t) - self.t0, 0.0), self.dt * n)
        k = min(int(s / self.dt), n - 1)
        tau = s - k * self.dt
        c, cd, cdd = self.x[k]
        j = self.u[k]
        return (c + cd * tau + cdd * tau * tau / 2.0 + j * tau ** 3 / 6.0,
                cd + cdd * tau + j * tau * tau / 2.0,
                cdd + j * tau)


def plan_com(zmp_reference: np.ndarray, x0: np.ndarray, dt: float, height: float, preview_time: float,
             q: float = 1.0, r: float = 1e-6, t0: float = 0.0) -> PreviewPlan:
    """The CoM plan following ``zmp_reference`` (m, axes) sampled at ``dt`` from state ``x0``
    (3, axes); the reference is held at its last value beyond its end for the preview."""
    ref = np.asarray(zmp_reference, dtype=float)
    ref = ref.reshape(len(ref), -1)
    A, B, C = cart_table(dt, height)
    n_preview = max(1, int(round(preview_time / dt)))
    K, G, g_tail = preview_gains(A, B, C, n_preview, q, r)
    n = len(ref)
    padded = np.vstack([ref, np.repeat(ref[-1:], n_preview + 1, axis=0)])
    x = np.empty((n + 1, 3, ref.shape[1]))
    x[0] = np.asarray(x0, dtype=float).reshape(3, -1)
    u = np.empty((n, ref.shape[1]))
    for k in range(n):
        u[k] = -K @ x[k] + G @ padded[k + 1:k + 1 + n_preview] + g_tail * padded[k + n_preview]
        x[k + 1] = A @ x[k] + np.outer(B, u[k])
    return PreviewPlan(t0=float(t0), dt=float(dt), x=x, u=u)
