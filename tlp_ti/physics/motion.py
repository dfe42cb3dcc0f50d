"""Prescribed platform surge for the ``prescribed`` model: the tether responds, the platform does not.

``Y(t) = Y0 + a r(t) sin(2 pi t / P)`` with the smooth ramp ``r(t) = (1 - cos(pi t / t_r)) / 2``
for ``t < t_r`` (1 afterwards), so that the tether is not struck by a velocity jump at t = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import check_number


def smooth_ramp(t, duration: float):
    """``(1 - cos(pi t / duration)) / 2`` on [0, duration], 0 before, 1 after.

    ``duration == 0`` means no ramp at all: 1 at every time, also before t = 0, so that a
    prescribed harmonic motion is taken to have been going on for ever (steady state).
    """
    t = np.asarray(t, dtype=float)
    if duration == 0.0:
        return np.ones_like(t)
    return np.where(t >= duration, 1.0, 0.5 * (1 - np.cos(np.pi * np.clip(t, 0, None) / duration)))


@dataclass(frozen=True)
class PrescribedMotion:
    mean_offset: float = 0.0
    amplitude: float = 8.0
    period: float = 15.0
    ramp_duration: float = 30.0

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "mean_offset", check_number("motion.mean_offset", self.mean_offset, unit="m"))
        set_(self, "amplitude", check_number("motion.amplitude", self.amplitude, unit="m", ge=0))
        set_(self, "period", check_number("motion.period", self.period, unit="s", gt=0))
        set_(self, "ramp_duration", check_number("motion.ramp_duration", self.ramp_duration, unit="s", ge=0))

    def surge(self, t):
        t = np.asarray(t, dtype=float)
        ramp = smooth_ramp(t, self.ramp_duration)
        return self.mean_offset + self.amplitude * ramp * np.sin(2 * np.pi * t / self.period)
