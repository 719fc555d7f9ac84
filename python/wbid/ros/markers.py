"""RViz markers of the controller's last tick (``visualization_msgs/MarkerArray`` on ``markers``):
contact forces (arrows, namespace ``forces``), friction pyramids (``friction``), the support
polygon (``support``), the CoM and its reference (``com``, ``com_ref``), and the active
constraints (``active``: a text above the CoM naming the inequality rows that bind, e.g.
``torque_limits[3]+``, ``friction:lf_foot``).

:func:`marker_geometry` computes the shapes (numpy, testable without ROS); :class:`MarkerSet`
writes them into messages made once, published a few per control tick.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

__all__ = ["FORCE_SCALE", "PYRAMID_HEIGHT", "marker_geometry", "MarkerSet", "marker_array"]

#: arrow length per newton (m/N): HyQ's weight (≈ 900 N) shows as 0.45 m over four feet
FORCE_SCALE = 2e-3
#: height of a friction pyramid (m)
PYRAMID_HEIGHT = 0.08


def _pyramid(p: np.ndarray, mu: float, h: float) -> list:
    """Line segments (pairs of points) of a friction pyramid with apex ``p``, axis +z (flat
    ground): its four edges at slope ``mu`` and its top square."""
    corners = [p + h * np.array([sx * mu, sy * mu, 1.0]) for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
    segs = [(p, c) for c in corners]
    segs += [(corners[i], corners[(i + 1) % 4]) for i in range(4)]
    return segs


def marker_geometry(wc, ref, offset=None) -> dict:
    """The shapes of the controller ``wc``'s last solution (world frame): forces {foot: (start,
    end)}, pyramids {foot: segments}, support (k, 3) closed polygon, com (3,), com_ref (3,) or
    None, active [labels]."""
    st = wc.ctrl.state
    forces, pyramids = {}, {}
    sol_forces = wc.ctrl.contact_forces() if wc.solution is not None and wc.solution.has_command else {}
    ground = []
    for f, fi in wc.foot_ids.items():
        if f not in sol_forces:
            continue
        p = np.array(st.frame_position(fi))
        force = np.asarray(sol_forces[f], dtype=float)[:3]
        forces[f] = (p, p + FORCE_SCALE * force)
        pyramids[f] = _pyramid(p, wc.mu, PYRAMID_HEIGHT)
        ground.append(p[2])
    support = np.zeros((0, 3))
    com_ref = None
    if ref is not None:
        poly = np.asarray(ref.support_polygon, dtype=float).reshape(-1, 2)
        z = float(np.mean(ground)) if ground else 0.0
        if len(poly):
            support = np.column_stack([np.vstack([poly, poly[:1]]), np.full(len(poly) + 1, z)])
        com_ref = np.asarray(ref.com_pos, dtype=float) + (0.0 if offset is None else np.asarray(offset[0]))
    active = [f"{a.block}[{a.row}]{'+' if a.upper else '-'}" for a in wc.ctrl.active_constraints()]
    return dict(forces=forces, pyramids=pyramids, support=support, com=np.array(st.com), com_ref=com_ref,
                active=active)


class MarkerSet:
    """The markers of a robot's feet, made once and updated in place (a ``Marker`` costs ≈ 30 µs
    to make in rclpy: the whole set ≈ 0.7 ms, more than the control step), published a few at a
    time (:meth:`publish_next`) so no control tick carries the whole set's serialisation."""

    CHUNK = 4

    def __init__(self, feet, frame: str = "odom"):
        from visualization_msgs.msg import Marker

        self.feet = tuple(feet)
        self.frame = frame
        self.markers = []

        def marker(ns, mid, kind, rgba, scale, points=0):
            from geometry_msgs.msg import Point

            m = Marker()
            m.header.frame_id = frame
            m.ns, m.id, m.type, m.action = ns, mid, kind, Marker.ADD
            m.pose.orientation.w = 1.0
            m.scale.x, m.scale.y, m.scale.z = scale
            m.color.r, m.color.g, m.color.b, m.color.a = rgba
            m.points = [Point() for _ in range(points)]
            self.markers.append(m)
            return m

        self.force = [marker("forces", i, Marker.ARROW, (0.9, 0.2, 0.1, 1.0), (0.01, 0.02, 0.03), 2)
                      for i in range(len(self.feet))]
        self.friction = [marker("friction", i, Marker.LINE_LIST, (0.2, 0.6, 0.9, 0.8), (0.003, 0.0, 0.0), 16)
                         for i in range(len(self.feet))]
        self.support = marker("support", 0, Marker.LINE_STRIP, (0.1, 0.8, 0.2, 1.0), (0.005, 0.0, 0.0))
        self.com = marker("com", 0, Marker.SPHERE, (1.0, 0.8, 0.0, 1.0), (0.04, 0.04, 0.04))
        self.com_ref = marker("com_ref", 0, Marker.SPHERE, (0.5, 0.5, 0.5, 0.6), (0.04, 0.04, 0.04))
        self.active = marker("active", 0, Marker.TEXT_VIEW_FACING, (1.0, 1.0, 1.0, 1.0), (0.0, 0.0, 0.04))
        self._next = len(self.markers)  # nothing to publish yet

    @staticmethod
    def _set(point, x) -> None:
        point.x, point.y, point.z = float(x[0]), float(x[1]), float(x[2])

    def update(self, geometry: dict, stamp) -> None:
        """Write :func:`marker_geometry`'s shapes; the set is then published anew."""
        from geometry_msgs.msg import Point
        from visualization_msgs.msg import Marker

        g = geometry
        for m in self.markers:
            m.header.stamp = stamp
        for i, f in enumerate(self.feet):
            shown = f in g["forces"]
            for m in (self.force[i], self.friction[i]):
                m.action = Marker.ADD if shown else Marker.DELETE
            if shown:
                for pt, x in zip(self.force[i].points, g["forces"][f]):
                    self._set(pt, x)
                pts = self.friction[i].points
                for k, seg in enumerate(g["pyramids"][f]):
                    self._set(pts[2 * k], seg[0])
                    self._set(pts[2 * k + 1], seg[1])
        if len(g["support"]) != len(self.support.points):
            self.support.points = [Point() for _ in g["support"]]
        for pt, x in zip(self.support.points, g["support"]):
            self._set(pt, x)
        self._set(self.com.pose.position, g["com"])
        self.com_ref.action = Marker.ADD if g["com_ref"] is not None else Marker.DELETE
        if g["com_ref"] is not None:
            self._set(self.com_ref.pose.position, g["com_ref"])
        self._set(self.active.pose.position, g["com"] + np.array([0.0, 0.0, 0.3]))
        self.active.text = ", ".join(g["active"]) if g["active"] else "no active constraint"
        self._next = 0

    def array(self, start: int = 0, stop: Optional[int] = None):
        from visualization_msgs.msg import MarkerArray

        return MarkerArray(markers=self.markers[start:stop])

    def publish_next(self, publisher) -> None:
        """Publish the next :attr:`CHUNK` markers of the last update (nothing when all were)."""
        if self._next < len(self.markers):
            publisher.publish(self.array(self._next, self._next + self.CHUNK))
            self._next += self.CHUNK


def marker_array(wc, ref, offset, stamp, frame: str = "odom"):
    """All the markers of :func:`marker_geometry` as one ``MarkerArray`` (ids stable per
    namespace and foot, so RViz updates them in place; a foot in the air has its markers deleted)."""
    markers = MarkerSet(wc.feet, frame)
    markers.update(marker_geometry(wc, ref, offset), stamp)
    return markers.array()
