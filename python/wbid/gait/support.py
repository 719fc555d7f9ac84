"""2-D support-polygon geometry (pure numpy).

Conventions
-----------
* A *polygon* is an ``(k, 2)`` array of vertices of a convex polygon in
  counter-clockwise (CCW) order, without repeating the first vertex, as
  returned by :func:`support_polygon`. Functions taking a polygon accept any
  point set (``(n, 2)`` or ``(n, 3)``, extra columns ignored) and first
  canonicalize it with :func:`support_polygon`, so the vertex order does not
  matter.
* Edge ``i`` goes from vertex ``i`` to vertex ``i + 1`` (cyclically).
* Edge distances are *signed* distances to the edge lines, positive inside.
  For a convex polygon, ``min(edge_distances(p, poly))`` is the distance of an
  inside point to the boundary (and negative outside).
"""

from __future__ import annotations

import itertools

import numpy as np

__all__ = [
    "support_polygon",
    "edge_distances",
    "inside_with_margin",
    "chebyshev_center",
    "safe_com_target",
]

_EPS = 1e-12


def _as_xy(points) -> np.ndarray:
    pts = np.asarray(points, dtype=float)
    if pts.ndim == 1:
        pts = pts.reshape(1, -1)
    if pts.ndim != 2 or pts.shape[1] < 2:
        raise ValueError(f"expected an (n, 2) or (n, 3) point array, got shape {pts.shape}")
    return pts[:, :2]


def support_polygon(points_xy) -> np.ndarray:
    """Convex hull of the given points, as CCW-ordered ``(k, 2)`` vertices.

    Uses Andrew's monotone chain; collinear and duplicate points are dropped.
    The first vertex is the lowest-x (then lowest-y) point. Fewer than three
    non-collinear points give a degenerate hull (a segment or a single point).
    """
    pts = _as_xy(points_xy)
    uniq = sorted({(float(x), float(y)) for x, y in pts})
    if len(uniq) <= 2:
        return np.array(uniq, dtype=float).reshape(-1, 2)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in uniq:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= _EPS:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(uniq):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= _EPS:
            upper.pop()
        upper.append(p)
    hull = lower[:-1] + upper[:-1]
    return np.array(hull, dtype=float).reshape(-1, 2)


def _halfplanes(polygon) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Canonical polygon plus inward unit normals ``n`` and offsets ``b``.

    A point ``p`` is inside iff ``n @ p - b >= 0`` for all edges; ``n @ p - b``
    is the signed distance to each edge line.
    """
    poly = support_polygon(polygon)
    if len(poly) < 3:
        raise ValueError(f"degenerate support polygon with {len(poly)} vertices")
    edges = np.roll(poly, -1, axis=0) - poly
    lengths = np.linalg.norm(edges, axis=1)
    # inward normal of a CCW polygon = edge direction rotated by +90 deg
    normals = np.stack([-edges[:, 1], edges[:, 0]], axis=1) / lengths[:, None]
    offsets = np.einsum("ij,ij->i", normals, poly)
    return poly, normals, offsets


def edge_distances(point, polygon) -> np.ndarray:
    """Signed distances (positive inside) from ``point`` (xy) to each edge line.

    Entry ``i`` corresponds to edge ``i`` of ``support_polygon(polygon)``.
    Raises ``ValueError`` for degenerate polygons (fewer than 3 hull vertices).
    """
    _, n, b = _halfplanes(polygon)
    p = np.asarray(point, dtype=float).reshape(-1)[:2]
    return n @ p - b


def inside_with_margin(point, polygon, margin: float, tol: float = 1e-9) -> bool:
    """True if ``point`` (xy) is inside ``polygon`` with distance >= ``margin``
    (minus a numerical tolerance ``tol``) to every edge."""
    return bool(np.min(edge_distances(point, polygon)) >= margin - tol)


def chebyshev_center(polygon) -> tuple[np.ndarray, float]:
    """Center and radius of the largest inscribed circle of a convex polygon.

    For a triangle this is the incenter and the inradius. Solved exactly by
    enumerating the vertices of the 3-variable LP
    ``max r  s.t.  n_i . p - r >= b_i`` (fine for the small polygons of legged
    robots).
    """
    poly, n, b = _halfplanes(polygon)
    k = len(poly)
    best_c, best_r = poly.mean(axis=0), -np.inf
    A = np.zeros((3, 3))
    for idx in itertools.combinations(range(k), 3):
        A[:, :2] = n[list(idx)]
        A[:, 2] = -1.0
        if abs(np.linalg.det(A)) < 1e-12:
            continue
        sol = np.linalg.solve(A, b[list(idx)])
        c, r = sol[:2], sol[2]
        if r > best_r and np.all(n @ c - r - b >= -1e-9):
            best_c, best_r = c, r
    return np.array(best_c, dtype=float), float(best_r)


def safe_com_target(polygon, preferred_xy, margin: float) -> np.ndarray:
    """Closest point to ``preferred_xy`` whose distance to every edge of the
    convex ``polygon`` is at least ``margin``.

    The feasible set is the polygon shrunk inward by ``margin`` (intersection
    of the half-planes ``n_i . p >= b_i + margin``), a convex polygon. If the
    preferred point is feasible it is returned unchanged; otherwise the
    Euclidean projection lies either on one shrunk edge (orthogonal projection
    onto that line) or on a vertex of the shrunk polygon (intersection of two
    shrunk edge lines): all those candidates are enumerated and the closest
    feasible one is returned.

    Raises ``ValueError`` if the polygon's inradius is smaller than ``margin``
    (no point satisfies the margin) or the polygon is degenerate.
    """
    poly, n, b = _halfplanes(polygon)
    center, radius = chebyshev_center(poly)
    if radius < margin - 1e-12:
        raise ValueError(
            f"support polygon inradius {radius:.4f} is smaller than the margin {margin:.4f}"
        )
    bm = b + margin
    p = np.asarray(preferred_xy, dtype=float).reshape(-1)[:2]
    tol = 1e-10

    def feasible(q):
        return bool(np.all(n @ q - bm >= -tol))

    if feasible(p):
        return p.copy()
    if radius - margin <= 1e-12:  # shrunk polygon reduced to (about) a point
        return center

    best, best_d = None, np.inf
    k = len(poly)
    for i in range(k):  # projections onto each shrunk edge line
        q = p - (n[i] @ p - bm[i]) * n[i]
        d = float(np.linalg.norm(q - p))
        if d < best_d and feasible(q):
            best, best_d = q, d
    for i, j in itertools.combinations(range(k), 2):  # shrunk vertices
        A = n[[i, j]]
        if abs(np.linalg.det(A)) < 1e-12:
            continue
        q = np.linalg.solve(A, bm[[i, j]])
        d = float(np.linalg.norm(q - p))
        if d < best_d and feasible(q):
            best, best_d = q, d
    if best is None:  # numerically marginal case; the center is always feasible
        return center
    return best
