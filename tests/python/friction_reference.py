"""The least friction a contact wrench needs, by brute force (an independent reference for the
friction margin): for point contacts at ``points`` (world z normal) and a net contact wrench,
the smallest slope ρ for which forces with that net wrench and |f_t| <= ρ f_n at every point
exist — bisection on linear feasibility problems, scipy's HiGHS.

The cone is a pyramid: ``facets=4`` is |f_x|, |f_y| <= ρ f_n; more facets (a regular polygon
around the disk |f_t| <= ρ f_n) approach the Euclidean cone from outside, so the slope found
is at most the Euclidean one and at least cos(π / facets) times it.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog


def net_wrench_rows(points: np.ndarray) -> np.ndarray:
    """6 x 3n map from the stacked point forces to their net force and moment about the origin."""
    A = np.zeros((6, 3 * len(points)))
    for i, p in enumerate(points):
        A[:3, 3 * i:3 * i + 3] = np.eye(3)
        A[3:, 3 * i:3 * i + 3] = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    return A


def min_friction(points: np.ndarray, wrench: np.ndarray, fmax=None, facets: int = 4,
                 rho_max: float = 2.0, iterations: int = 30) -> float:
    """Smallest ρ (to rho_max / 2**iterations) for which forces with this net wrench,
    0 <= f_n <= fmax (per point, default unbounded) and the pyramid of slope ρ exist."""
    points = np.asarray(points, float)
    n = len(points)
    A_eq = net_wrench_rows(points)
    fmax = [None] * n if fmax is None else list(fmax)
    angles = 2 * np.pi * np.arange(facets) / facets
    bounds = [b for i in range(n) for b in ((None, None), (None, None), (0.0, fmax[i]))]

    def feasible(rho):
        rows = np.zeros((n * facets, 3 * n))
        for i in range(n):
            for k, a in enumerate(angles):
                rows[i * facets + k, 3 * i:3 * i + 3] = np.cos(a), np.sin(a), -rho
        res = linprog(np.zeros(3 * n), A_ub=rows, b_ub=np.zeros(len(rows)), A_eq=A_eq,
                      b_eq=wrench, bounds=bounds, method="highs")
        return res.status == 0

    lo, hi = 0.0, rho_max
    assert feasible(hi), "the wrench needs more than rho_max"
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if feasible(mid) else (mid, hi)
    return hi


def friction_used(logs: dict, weight: float) -> np.ndarray:
    """Per logged tick of a walk: the largest |f_t| / f_n of the controller's forces over the
    planned stance feet carrying at least 5 % of ``weight`` (N), 0 when none does."""
    f, on = logs["ctrl_forces"], logs["stance"]
    loaded = on & (f[..., 2] >= 0.05 * weight)
    return np.where(loaded, np.hypot(f[..., 0], f[..., 1]) / np.maximum(f[..., 2], 1e-9), 0).max(axis=1)


def worst_friction_ticks(logs: dict, weight: float, top: int) -> list[tuple[int, float, float]]:
    """The ``top`` ticks of most friction used, largest first: (tick, used, need), need the least
    friction any distribution of that tick's net contact wrench over its stance feet needs
    (a 16-facet pyramid around the cone: a lower bound of the Euclidean need)."""
    used = friction_used(logs, weight)
    out = []
    for k in np.argsort(-used)[:top]:
        on = logs["stance"][k]
        points, forces = logs["feet"][k][on], logs["ctrl_forces"][k][on]
        need = min_friction(points, net_wrench_rows(points) @ forces.ravel(), facets=16, iterations=20)
        out.append((int(k), float(used[k]), need))
    return out
