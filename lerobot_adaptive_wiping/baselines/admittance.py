"""The paper's admittance law, Eq. (8), as written: a discretised M x'' + B x' + K x = F.

    x_t = (F_t T^2 + B T x_{t-1} + M (2 x_{t-1} - x_{t-2})) / (M + B T + K T^2)

x_t (the paper's dh) is the admittance displacement along the surface's outward normal (positive = away
from the surface) and F_t the force error, pressing force minus target (positive = pressing too hard), so
a constant error settles at x = F / K. With the force measured one control period after the position was
commanded, pressing a contact of stiffness k_c gives the characteristic polynomial
    z^2 - (b - a k_c) z + M / D,   D = M + B T + K T^2, a = T^2 / D, b = (B T + 2 M) / D,
which is stable only for k_c < (b + 1 + M / D) / a (Jury). With the paper's M = 0.5 kg, B = 5 N s/m,
K = 15 N/m and T = 0.4 s that is 52.5 N/m, far below this scene's sponges (hundreds of N/m): as written,
the law bounces (FEASIBILITY.md). ``stability_limit`` computes the bound for any gains.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class AdmittanceGains:
    """Desired inertia (kg), damping (N s/m), stiffness (N/m) and the sampling period (s); the paper's values."""

    mass: float = 0.5
    damping: float = 5.0
    stiffness: float = 15.0
    period: float = 0.4

    def __post_init__(self) -> None:
        for name in ("mass", "damping", "stiffness", "period"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise ValueError(f"admittance {name} must be a finite number >= 0, got {value!r}")
        if self.period <= 0 or self.mass + self.damping * self.period + self.stiffness * self.period**2 <= 0:
            raise ValueError(f"admittance gains give a zero denominator: {self}")

    @property
    def denominator(self) -> float:
        return self.mass + self.damping * self.period + self.stiffness * self.period**2


class AdmittanceLaw:
    """Stateful Eq. (8): ``step(force_error)`` returns the new displacement x_t (m).

    ``force_error`` is a float or an array (one independent law per element, e.g. per env of a batch).
    """

    def __init__(self, gains: AdmittanceGains | None = None):
        self.gains = gains or AdmittanceGains()
        self.reset()

    def reset(self) -> None:
        self.x1 = 0.0  # x_{t-1}
        self.x2 = 0.0  # x_{t-2}

    def step(self, force_error):
        g = self.gains
        if not np.all(np.isfinite(force_error)):
            raise ValueError(f"force_error must be finite, got {force_error}")
        x = (force_error * g.period**2 + g.damping * g.period * self.x1 + g.mass * (2 * self.x1 - self.x2)) / (
            g.denominator
        )
        self.x2, self.x1 = self.x1, x
        return x


def stability_limit(gains: AdmittanceGains | None = None) -> float:
    """Largest contact stiffness (N/m) for which the loop with a one-period measurement delay is stable."""
    g = gains or AdmittanceGains()
    d = g.denominator
    a, b, c = g.period**2 / d, (g.damping * g.period + 2 * g.mass) / d, g.mass / d
    return (b + 1 + c) / a
