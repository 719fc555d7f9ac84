"""Online terrain-compliance estimation per foot: recursive least squares on f = K ε + D ε̇.

Per stance foot, every tick, the measured normal force f (force sensor / simulator contact
force) and the foot's height z and vertical velocity ż (kinematics) give one sample of

    f = K (h − z) + D (−ż)    ⇔    f = θ · φ,   φ = [1, −z, −ż],   θ = [K h, K, D]

(h the ground height plus the foot radius, unknown: no ground map and no touchdown needed; with
``known_surface`` the two-parameter model f = K ε + D ε̇ with ε from a given height is used).
θ is fitted by recursive least squares with exponential forgetting λ (memory ≈ 1/(1−λ) samples);
the fit only updates while the foot is loaded (f > ``min_force``) and the sample carries new
information (the regressor moved by more than ``min_motion`` since the last accepted sample, so
a foot standing still does not wind the covariance up). At every touchdown
(:meth:`TerrainEstimator.update` sees a foot enter the stance set) the covariance is inflated by
``touchdown_inflation`` (the foot may have stepped onto another terrain). Estimates are clamped
to [``k_min``, ``k_max``] and [0, ``d_max``]. Defaults (λ = 0.995, inflation 100) were chosen on
a recorded crawl from the rigid floor onto a 10 kN/m patch: within 20 % 0.5 s after entering
the patch (λ = 0.999 without inflation: 2–4 s, with transient under-estimates down to 1 kN/m).

:class:`FootStiffnessEstimator` is one foot; :class:`TerrainEstimator` holds one per foot and can
feed the estimates into a :class:`~wbid.soft.controller.SoftWalkController`
(``set_foot_stiffness``) every ``feed_every`` ticks once an estimate has converged
(``ready``: at least ``min_samples`` accepted samples and a relative standard error of K below
``max_rel_std``).
"""

from __future__ import annotations

import dataclasses
from typing import Iterable, Optional

import numpy as np

__all__ = ["EstimatorParams", "FootStiffnessEstimator", "TerrainEstimator"]


@dataclasses.dataclass(frozen=True)
class EstimatorParams:
    """Parameters of the per-foot RLS (see the module doc).

    Attributes:
        forgetting: λ in (0, 1].
        k0, d0: initial guesses (N/m, N s/m).
        sigma_k, sigma_d, sigma_offset: initial standard deviations of K, D and of the offset
            K h (N): large = the data take over at once.
        min_force: the foot counts as loaded above this normal force (N).
        min_motion: minimum change of the penetration (m) since the last accepted sample.
        k_min, k_max, d_max: clamps of the estimates.
        min_samples, max_rel_std: convergence test of ``ready``.
        estimate_damping: fit D (else D is fixed at d0 and only [K h, K] are fitted).
        touchdown_inflation: the covariance is multiplied by this at every touchdown (the foot
            may have stepped onto another terrain; 1 = no reset).
    """

    forgetting: float = 0.995
    k0: float = 1e5
    d0: float = 500.0
    sigma_k: float = 1e6
    sigma_d: float = 1e4
    sigma_offset: float = 1e6
    min_force: float = 20.0
    min_motion: float = 2e-5
    k_min: float = 1e3
    k_max: float = 1e6
    d_max: float = 1e4
    min_samples: int = 200
    max_rel_std: float = 0.1
    estimate_damping: bool = True
    touchdown_inflation: float = 100.0

    def __post_init__(self):
        if not 0.0 < self.forgetting <= 1.0:
            raise ValueError("forgetting must be in (0, 1]")


class FootStiffnessEstimator:
    """RLS of one foot's terrain stiffness and damping (module doc)."""

    def __init__(self, params: EstimatorParams = EstimatorParams(), known_surface: Optional[float] = None):
        self.p = params
        self.known_surface = known_surface
        self.reset()

    def reset(self) -> None:
        p = self.p
        self.n = 3 if self.known_surface is None else 2
        if not p.estimate_damping:
            self.n -= 1
        # θ ordering: [K h (offset model only), K, D (if estimated)]
        theta, sig = [], []
        if self.known_surface is None:
            theta.append(0.0)
            sig.append(p.sigma_offset)
        theta.append(p.k0)
        sig.append(p.sigma_k)
        if p.estimate_damping:
            theta.append(p.d0)
            sig.append(p.sigma_d)
        self.theta = np.array(theta, float)
        self.P = np.diag(np.array(sig, float) ** 2)
        self.samples = 0
        self.residual_var = 0.0
        self._last_phi = None
        self.weight_sum = 0.0

    def touchdown(self) -> None:
        """The foot touched down (maybe on another terrain): inflate the covariance."""
        self.P = self.P * self.p.touchdown_inflation
        self._last_phi = None

    # ------------------------------------------------------------------ model
    def _regressor(self, z: float, zd: float) -> tuple[np.ndarray, float]:
        """(φ, the part of f explained by known terms)."""
        phi = []
        known = 0.0
        if self.known_surface is None:
            phi.append(1.0)
            phi.append(-z)
        else:
            phi.append(self.known_surface - z)
        if self.p.estimate_damping:
            phi.append(-zd)
        else:
            known = self.p.d0 * (-zd)
        return np.array(phi, float), known

    def update(self, force: float, z: float, zd: float) -> bool:
        """One sample: normal force (N), foot height z (sphere centre, m) and vertical velocity
        (m/s). Returns True if the sample was used."""
        p = self.p
        if not np.isfinite(force) or force < p.min_force:
            self._last_phi = None
            return False
        phi, known = self._regressor(z, zd)
        y = force - known
        ipen = 1 if self.known_surface is None else 0  # index of the penetration regressor
        if self._last_phi is not None and abs(phi[ipen] - self._last_phi[ipen]) < p.min_motion:
            return False
        self._last_phi = phi
        lam = p.forgetting
        Pphi = self.P @ phi
        denom = lam + phi @ Pphi
        gain = Pphi / denom
        err = y - phi @ self.theta
        self.theta = self.theta + gain * err
        self.P = (self.P - np.outer(gain, Pphi)) / lam
        self.P = 0.5 * (self.P + self.P.T)
        self.samples += 1
        self.weight_sum = lam * self.weight_sum + 1.0
        a = 1.0 / max(self.weight_sum, 1.0)
        self.residual_var = (1 - a) * self.residual_var + a * err * err
        return True

    # ------------------------------------------------------------------ results
    @property
    def stiffness(self) -> float:
        i = 1 if self.known_surface is None else 0
        return float(np.clip(self.theta[i], self.p.k_min, self.p.k_max))

    @property
    def damping(self) -> float:
        if not self.p.estimate_damping:
            return float(self.p.d0)
        return float(np.clip(self.theta[-1], 0.0, self.p.d_max))

    @property
    def surface_height(self) -> Optional[float]:
        """Estimated ground height + foot radius (offset model), or the known one."""
        if self.known_surface is not None:
            return self.known_surface
        K = self.theta[1]
        return float(self.theta[0] / K) if abs(K) > 1e-9 else None

    def penetration(self, z: float) -> float:
        h = self.surface_height
        return float("nan") if h is None else h - z

    @property
    def stiffness_std(self) -> float:
        """Standard error of K from the RLS covariance and the residual variance."""
        i = 1 if self.known_surface is None else 0
        return float(np.sqrt(max(self.P[i, i] * self.residual_var, 0.0)))

    @property
    def ready(self) -> bool:
        return (self.samples >= self.p.min_samples
                and self.stiffness_std <= self.p.max_rel_std * abs(self.stiffness))


class TerrainEstimator:
    """One :class:`FootStiffnessEstimator` per foot, optionally feeding a controller.

    Args:
        feet: foot names.
        params: RLS parameters (shared).
        known_surface: foot → known ground height + foot radius (two-parameter model), optional.
        feed_every: ticks between two updates of the controller's K, D.
    """

    def __init__(self, feet: Iterable[str], params: EstimatorParams = EstimatorParams(),
                 known_surface: Optional[dict] = None, feed_every: int = 10):
        self.feet = tuple(feet)
        ks = known_surface or {}
        self.estimators = {f: FootStiffnessEstimator(params, ks.get(f)) for f in self.feet}
        self.feed_every = int(feed_every)
        self._tick = 0
        self._active = set(self.feet)

    def __getitem__(self, foot: str) -> FootStiffnessEstimator:
        return self.estimators[foot]

    def update(self, forces: dict, heights: dict, rates: dict, stance: Optional[Iterable[str]] = None) -> None:
        """One tick: foot → normal force, foot height, vertical velocity. Feet not in ``stance``
        (if given) are skipped."""
        active = set(self.feet if stance is None else stance)
        for f in self.feet:
            e = self.estimators[f]
            if f in active:
                if f not in self._active:
                    e.touchdown()
                e.update(float(forces[f]), float(heights[f]), float(rates[f]))
            else:
                e._last_phi = None
        self._active = active

    def feed(self, controller, force: bool = False) -> list[str]:
        """Every ``feed_every`` calls (or with ``force``), copies the converged estimates into
        ``controller.set_foot_stiffness``; returns the feet updated."""
        self._tick += 1
        if not force and (self._tick % self.feed_every):
            return []
        done = []
        for f, e in self.estimators.items():
            if e.ready:
                controller.set_foot_stiffness(f, e.stiffness, e.damping)
                done.append(f)
        return done

    def stiffness(self) -> dict[str, float]:
        return {f: e.stiffness for f, e in self.estimators.items()}

    def damping(self) -> dict[str, float]:
        return {f: e.damping for f, e in self.estimators.items()}
