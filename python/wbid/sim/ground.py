"""Ground models for the MuJoCo simulator: rigid floor, soft floor, rectangular soft patches.

Soft contact design rule (see shared notes "Soft ground of a chosen stiffness"): in steady contact
MuJoCo's contact acts per contact point as ``f = K_eq pen + B_eq dpen/dt - m_v ddpen``. With a
constant impedance ``d`` the parameters

    solimp = [d, d, 0.001, 0.5, 2]
    solref = [-K_eq (1 - d) diagA, -B_eq (1 - d) diagA]        (direct format)

give the requested K_eq (N/m) and B_eq (N s/m), where ``diagA`` (1/kg) is MuJoCo's ``efc_diagA``
of the normal contact row (≈ 0.50 kg⁻¹ for HyQ feet). d ≈ 0.3 is the recommended value:
d = 0.9 adds a large virtual mass, d = 0.1 makes the friction rows unstable.

Patches are axis-aligned rectangles with their top at z = 0. When patches exist the infinite
floor plane is replaced by a grid of boxes (top at z = 0) so that a foot never touches two
overlapping ground geoms; cells inside a patch use that patch's parameters (first patch wins).
"""

from __future__ import annotations

import dataclasses
from typing import Sequence

import numpy as np

__all__ = ["GroundParams", "GroundPatch", "GroundCell", "soft_contact_params", "ground_cells"]

#: MuJoCo's default solref/solimp (rigid floor, K_eq ≈ 1e5 N/m for HyQ feet).
DEFAULT_SOLREF = (0.02, 1.0)
DEFAULT_SOLIMP = (0.9, 0.95, 0.001, 0.5, 2.0)


@dataclasses.dataclass(frozen=True)
class GroundParams:
    """Compliant ground, per contact point.

    Attributes:
        stiffness: K_eq in N/m (e.g. 2e4 for a soft floor under HyQ).
        damping: B_eq in N s/m.
        impedance: constant solimp impedance d (0 < d < 1), 0.3 recommended.
        friction: Coulomb coefficient; None = the robot config's friction.
        diag_a: efc_diagA of the foot normal rows (1/kg); None = measured on the robot at its
            reference configuration when the simulator is built.
    """

    stiffness: float
    damping: float
    impedance: float = 0.3
    friction: float | None = None
    diag_a: float | None = None

    def __post_init__(self):
        if self.stiffness <= 0 or self.damping < 0:
            raise ValueError("stiffness must be > 0 and damping >= 0")
        if not 0.0 < self.impedance < 1.0:
            raise ValueError("impedance must be in (0, 1)")


@dataclasses.dataclass(frozen=True)
class GroundPatch:
    """Axis-aligned rectangle [x0, x1] x [y0, y1] of ground with its own parameters
    (None = rigid default floor)."""

    x_range: tuple[float, float]
    y_range: tuple[float, float]
    params: GroundParams | None = None

    def __post_init__(self):
        if not (self.x_range[0] < self.x_range[1] and self.y_range[0] < self.y_range[1]):
            raise ValueError("patch ranges must be increasing")

    def contains(self, x: float, y: float) -> bool:
        return self.x_range[0] <= x <= self.x_range[1] and self.y_range[0] <= y <= self.y_range[1]


@dataclasses.dataclass(frozen=True)
class GroundCell:
    """One box of the ground grid: centre (x, y), half sizes, parameters (None = base floor)."""

    center: tuple[float, float]
    half_size: tuple[float, float]
    params: GroundParams | None
    patch_index: int | None


def soft_contact_params(params: GroundParams, diag_a: float) -> tuple[np.ndarray, np.ndarray]:
    """(solref, solimp) in MuJoCo's direct format realising params.stiffness/damping."""
    d = params.impedance
    solref = np.array([-params.stiffness * (1 - d) * diag_a, -params.damping * (1 - d) * diag_a])
    solimp = np.array([d, d, 0.001, 0.5, 2.0])
    return solref, solimp


def ground_cells(
    patches: Sequence[GroundPatch], base: GroundParams | None, extent: float = 50.0
) -> list[GroundCell]:
    """Split the square [-extent, extent]² into boxes along the patch edges.

    Each cell lies in at most one parameter region: the first patch containing its centre, or the
    base floor (``base``). Neighbouring base cells are not merged (a few dozen boxes at most).
    """
    xs = {-extent, extent}
    ys = {-extent, extent}
    for p in patches:
        xs.update(np.clip(p.x_range, -extent, extent))
        ys.update(np.clip(p.y_range, -extent, extent))
    xs_s, ys_s = sorted(xs), sorted(ys)
    cells = []
    for x0, x1 in zip(xs_s[:-1], xs_s[1:]):
        for y0, y1 in zip(ys_s[:-1], ys_s[1:]):
            cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
            idx = next((i for i, p in enumerate(patches) if p.contains(cx, cy)), None)
            params = base if idx is None else patches[idx].params
            cells.append(GroundCell((cx, cy), (0.5 * (x1 - x0), 0.5 * (y1 - y0)), params, idx))
    return cells
