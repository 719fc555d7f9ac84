"""An independent cascade for strict priorities: one generic QP per level (proxsuite's dense
solver), the levels above kept at their optima by constraints on x — equalities E_j x = E_j x_j*
stacked as they come (redundant rows and all), inequality rows within bounds shifted by their
optimal violation; each level's point polished on its active set (the KKT system, least
squares). Nothing of wbid's HierarchySolver (null spaces, proximal terms) is reused."""

from __future__ import annotations

import numpy as np
import proxsuite

BIG = 1e20  # proxsuite's "no bound"


def _clip_inf(v):
    return np.clip(np.asarray(v, float), -BIG, BIG)


def _cost(y, H, g):
    return 0.5 * y @ H @ y + g @ y


def _polish(y, H, g, A, b, C, lc, uc, tol=1e-7):
    """The solver's point refined on its active set: the KKT system of the equality rows and the
    inequality rows at a bound (least squares: flat directions and redundant rows allowed),
    kept when it is feasible to 1e-11 and no worse; an interior-point-like solver stops at
    ≈ 1e-9 of the optimum, the polished point is exact to rounding for the right active set."""
    cy = C @ y
    scale = 1.0 + np.abs(cy)
    at_lo, at_hi = cy - lc <= tol * scale, uc - cy <= tol * scale
    rows = np.vstack([A, C[at_lo], C[at_hi]])
    rhs = np.concatenate([b, lc[at_lo], uc[at_hi]])
    k, m = len(y), rows.shape[0]
    K = np.block([[H, rows.T], [rows, np.zeros((m, m))]])
    sol = np.linalg.lstsq(K, np.concatenate([-g, rhs]), rcond=1e-13)[0]
    z = sol[:k]
    cz = C @ z
    ok = (np.all(np.abs(A @ z - b) <= 1e-11 * (1 + np.abs(b))) and np.all(cz >= lc - 1e-11 * (1 + np.abs(cz)))
          and np.all(cz <= uc + 1e-11 * (1 + np.abs(cz))) and _cost(z, H, g) <= _cost(y, H, g) + 1e-12)
    return z if ok else y


def reference_cascade(hard, levels, eps=1e-11, slack=1e-12, max_iter=2000):
    """Returns (x, costs): the solution and each level's optimal cost ‖E x − e‖² + Σ w s².

    The optima above are kept within ``slack`` (an exact optimal set is often a single point on
    a face, which the interior-point-like solver reports as infeasible)."""
    n = hard.C.shape[1] if hard.C.size else hard.A.shape[1] if hard.A.size else len(hard.g)
    eq_rows = [np.asarray(hard.A, float).reshape(-1, n)]
    eq_rhs = [np.asarray(hard.b, float).ravel()]
    in_rows = [np.asarray(hard.C, float).reshape(-1, n)]
    in_lo = [_clip_inf(hard.l)]
    in_hi = [_clip_inf(hard.u)]
    x = None
    costs = []
    for level in levels:
        E = np.asarray(level.E, float).reshape(-1, n)
        e = np.asarray(level.e, float).ravel()
        D = np.asarray(level.D, float).reshape(-1, n)
        lo, hi, w = _clip_inf(level.lower), _clip_inf(level.upper), np.asarray(level.slack_weight, float)
        p = D.shape[0]
        H = np.zeros((n + p, n + p))
        H[:n, :n] = 2 * E.T @ E
        H[n:, n:] = np.diag(2 * w)
        g = np.concatenate([-2 * E.T @ e, np.zeros(p)])
        A = np.hstack([np.vstack(eq_rows), np.zeros((sum(r.shape[0] for r in eq_rows), p))])
        b = np.concatenate(eq_rhs)
        C = np.vstack([np.hstack([np.vstack(in_rows), np.zeros((sum(r.shape[0] for r in in_rows), p))]),
                       np.hstack([D, -np.eye(p)])])
        lc = np.concatenate(in_lo + [lo])
        uc = np.concatenate(in_hi + [hi])
        qp = proxsuite.proxqp.dense.QP(n + p, A.shape[0], C.shape[0])
        qp.settings.eps_abs = eps
        qp.settings.eps_rel = 0.0
        qp.settings.max_iter = max_iter
        qp.settings.verbose = False
        # Degenerate optimal sets (a point on a face) trip its infeasibility tests: off.
        qp.settings.eps_primal_inf = 1e-30
        qp.settings.eps_dual_inf = 1e-30
        qp.init(H, g, A, b, C, lc, uc)
        if x is None:
            qp.solve()
        else:  # from the levels above's solution: feasible, and near this level's optimum
            # (zero duals: None left them to uninitialised memory, and some solves then ran for minutes)
            qp.solve(np.concatenate([x, D @ x - np.clip(D @ x, level.lower, level.upper)]),
                     np.zeros(A.shape[0]), np.zeros(C.shape[0]))
        if qp.results.info.status != proxsuite.proxqp.PROXQP_SOLVED:
            raise RuntimeError(f"reference QP: {qp.results.info.status}")
        y = _polish(qp.results.x, H, g, A, b, C, lc, uc)
        x = y[:n].copy()
        s = D @ x - np.clip(D @ x, level.lower, level.upper)
        costs.append(float(np.sum((E @ x - e) ** 2) + np.sum(w * s * s)))
        if E.shape[0]:
            in_rows.append(E)
            in_lo.append(E @ x - slack)
            in_hi.append(E @ x + slack)
        if p:
            in_rows.append(D)
            in_lo.append(_clip_inf(np.asarray(level.lower) + s - slack))
            in_hi.append(_clip_inf(np.asarray(level.upper) + s + slack))
    return x, costs
