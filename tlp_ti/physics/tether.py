"""Tethers: a taut string loaded by its own inertia, added mass and quadratic drag.

Each of the ``count`` identical tethers obeys
``(m0 + ma) y_tt + c |y_t| y_t = T y_zz`` with ``ma = Ca rho pi D^2 / 4`` and
``c = rho Cd D / 2``, pinned at the anchor (``y(0, t) = 0``) and moving with the
platform at the top (``y(L, t) = Y(t)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import check_choice, check_integer, check_number

LOADINGS = ("none", "current", "current+waves")
TENSION_MODELS = ("constant", "setdown")


@dataclass(frozen=True)
class Tether:
    length: float = 600.0
    count: int = 16
    mass_per_length: float = 300.0
    diameter: float = 0.48
    tension: float = 1.0e7
    added_mass_coefficient: float = 0.5
    drag_coefficient: float = 1.25
    loading: str = "none"
    tension_model: str = "constant"
    wave_cutoff: float = 1.0e-3

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "length", check_number("tether.length", self.length, unit="m", gt=0))
        set_(self, "count", check_integer("tether.count", self.count, ge=1, le=10000))
        set_(self, "mass_per_length", check_number("tether.mass_per_length", self.mass_per_length, unit="kg/m", gt=0))
        set_(self, "diameter", check_number("tether.diameter", self.diameter, unit="m", gt=0))
        set_(self, "tension", check_number("tether.tension", self.tension, unit="N", gt=0))
        set_(
            self,
            "added_mass_coefficient",
            check_number("tether.added_mass_coefficient", self.added_mass_coefficient, ge=0),
        )
        set_(self, "drag_coefficient", check_number("tether.drag_coefficient", self.drag_coefficient, ge=0))
        check_choice("tether.loading", self.loading, LOADINGS)
        check_choice("tether.tension_model", self.tension_model, TENSION_MODELS)
        set_(self, "wave_cutoff", check_number("tether.wave_cutoff", self.wave_cutoff, ge=1e-12, lt=1))

    @property
    def loaded(self) -> bool:
        """Whether the current (and perhaps the waves) load the tether."""
        return self.loading != "none"

    @property
    def wave_loaded(self) -> bool:
        return self.loading == "current+waves"

    def added_mass_per_length(self, water_density: float) -> float:
        return self.added_mass_coefficient * water_density * math.pi * self.diameter**2 / 4.0

    def total_mass_per_length(self, water_density: float) -> float:
        """Structural plus added mass per metre, the inertia in the string equation."""
        return self.mass_per_length + self.added_mass_per_length(water_density)

    def fluid_inertia_per_length(self, water_density: float) -> float:
        """``(1 + Ca) rho pi D^2 / 4``: the wave's inertia load per unit du/dt (kg/m)."""
        return (1.0 + self.added_mass_coefficient) * water_density * math.pi * self.diameter**2 / 4.0

    def drag_constant(self, water_density: float) -> float:
        """``c`` in ``c |y_t| y_t`` (kg/m^2)."""
        return 0.5 * water_density * self.drag_coefficient * self.diameter

    def wave_speed(self, water_density: float) -> float:
        """Speed of transverse waves along the tether, sqrt(T / m)."""
        return math.sqrt(self.tension / self.total_mass_per_length(water_density))

    def straight_stiffness(self) -> float:
        """Surge stiffness of all tethers when they stay straight, n T / L (N/m)."""
        return self.count * self.tension / self.length
