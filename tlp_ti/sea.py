"""Sea state and linear (Airy) wave kinematics.

The regular wave travels in the surge direction ``x``:
elevation ``eta = a cos(k x - w t)``, horizontal particle velocity
``u = w a f(d) cos(k x - w t)`` and local acceleration ``du/dt = w^2 a f(d) sin(k x - w t)``,
with ``a = H / 2``, ``d`` the depth below still water (positive down) and
``f(d) = exp(-k d)`` in deep water or ``cosh(k (h - d)) / sinh(k h)`` in water of depth ``h``,
where ``w^2 = g k tanh(k h)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import check_bool, check_choice, check_number
from .motion import smooth_ramp

GRAVITY = 9.80665  # m/s^2
SPECTRA = ("regular",)


def wave_number(angular_frequency: float, water_depth: float = math.inf) -> float:
    """Wave number (rad/m) of the linear dispersion relation ``w^2 = g k tanh(k h)``."""
    deep = angular_frequency**2 / GRAVITY
    if math.isinf(water_depth) or deep * water_depth > 20.0:
        # tanh(20) = 1 - 8e-18: the deep-water value is exact in double precision.
        return deep
    # Newton on F(k) = k tanh(k h) - w^2/g, started from the shallow/deep blend of Fenton (1988).
    x0 = deep * water_depth
    k = deep / math.sqrt(math.tanh(x0)) if x0 > 0 else deep
    for _ in range(50):
        tanh_kh = math.tanh(k * water_depth)
        residual = k * tanh_kh - deep
        slope = tanh_kh + k * water_depth * (1.0 - tanh_kh**2)
        step = residual / slope
        k -= step
        if abs(step) < 1e-15 * k:
            break
    return k


@dataclass(frozen=True)
class Sea:
    """A regular Airy wave and the water it travels in.

    ``water_depth = inf`` gives deep-water kinematics. ``ramp_duration`` fades the wave in
    smoothly (0: the wave acts at full height from t = 0, as in the paper).
    ``displaced_kinematics`` evaluates the wave at the platform's displaced position.
    """

    spectrum: str = "regular"
    wave_height: float = 25.0
    wave_period: float = 15.0
    water_depth: float = math.inf
    water_density: float = 1025.0
    ramp_duration: float = 0.0
    displaced_kinematics: bool = True

    def __post_init__(self):
        set_ = object.__setattr__
        check_choice("sea.spectrum", self.spectrum, SPECTRA)
        set_(self, "wave_height", check_number("sea.wave_height", self.wave_height, unit="m", ge=0))
        set_(self, "wave_period", check_number("sea.wave_period", self.wave_period, unit="s", gt=0))
        set_(self, "water_depth", check_number("sea.water_depth", self.water_depth, unit="m", gt=0, allow_inf=True))
        set_(
            self,
            "water_density",
            check_number("sea.water_density", self.water_density, unit="kg/m^3", gt=0),
        )
        set_(self, "ramp_duration", check_number("sea.ramp_duration", self.ramp_duration, unit="s", ge=0))
        check_bool("sea.displaced_kinematics", self.displaced_kinematics)

    @property
    def angular_frequency(self) -> float:
        return 2.0 * math.pi / self.wave_period

    @property
    def amplitude(self) -> float:
        return 0.5 * self.wave_height

    @property
    def wave_number(self) -> float:
        return wave_number(self.angular_frequency, self.water_depth)

    def depth_attenuation(self, depth):
        """``f(d)``: particle-velocity amplitude at depth ``d`` over its value ``w a`` in deep water at the surface."""
        depth = np.asarray(depth, dtype=float)
        k = self.wave_number
        if math.isinf(self.water_depth) or k * self.water_depth > 20.0:
            return np.exp(-k * depth)
        h = self.water_depth
        # cosh(k(h-d))/sinh(kh) written with exponentials that cannot overflow for large k h.
        return (np.exp(-k * depth) + np.exp(-k * (2 * h - depth))) / (1.0 - np.exp(-2 * k * h))

    def velocity(self, x, depth, t):
        """Horizontal particle velocity (m/s) at position ``x``, depth ``d`` and time ``t``."""
        phase = self.wave_number * np.asarray(x) - self.angular_frequency * np.asarray(t)
        return self.angular_frequency * self.amplitude * self.depth_attenuation(depth) * np.cos(phase)

    def acceleration(self, x, depth, t):
        """Local horizontal particle acceleration (m/s^2)."""
        phase = self.wave_number * np.asarray(x) - self.angular_frequency * np.asarray(t)
        return self.angular_frequency**2 * self.amplitude * self.depth_attenuation(depth) * np.sin(phase)

    def ramp(self, t):
        """Smooth fade-in factor in [0, 1]."""
        return smooth_ramp(t, self.ramp_duration)
