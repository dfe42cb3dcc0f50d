"""The platform hull as Morison volume elements, and the preset hull of Simiu & Carasso (1985).

Each element ``j`` carries the force
``rho Cm_j V_j du/dt + 1/2 rho Cd_j A_j |U_j + u_j - Y'| (U_j + u_j - Y')``
(current ``U``, wave particle velocity ``u``, platform velocity ``Y'``); the part
``(Cm_j - 1) rho V_j Y''`` of the inertia is the surge added mass ``A`` on the left-hand side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ParameterError, check_choice, check_integer, check_number


@dataclass(frozen=True)
class MorisonElement:
    """One volume element of the submerged hull.

    ``x`` is the element centre's horizontal position along the surge direction (m, from the
    platform's reference point), ``depth`` the centre's depth below still water (m, positive down),
    ``height`` the element's vertical extent (m), ``area`` the area projected on a plane normal to
    the current (m^2).
    """

    x: float
    depth: float
    volume: float
    area: float
    drag_coefficient: float
    inertia_coefficient: float
    height: float = 0.0

    def validate(self, key: str) -> "MorisonElement":
        set_ = object.__setattr__
        set_(self, "x", check_number(f"{key}.x", self.x, unit="m"))
        set_(self, "depth", check_number(f"{key}.depth", self.depth, unit="m", ge=0))
        set_(self, "volume", check_number(f"{key}.volume", self.volume, unit="m^3", ge=0))
        set_(self, "area", check_number(f"{key}.area", self.area, unit="m^2", ge=0))
        set_(self, "drag_coefficient", check_number(f"{key}.drag_coefficient", self.drag_coefficient, ge=0))
        set_(
            self,
            "inertia_coefficient",
            check_number(f"{key}.inertia_coefficient", self.inertia_coefficient, ge=1),
        )
        set_(self, "height", check_number(f"{key}.height", self.height, unit="m", ge=0))
        if self.height / 2 > self.depth:
            raise ParameterError(f"{key}.height", self.height, f"<= 2 x depth = {2 * self.depth:g} m (element above the surface)")
        return self

    @property
    def bottom_depth(self) -> float:
        return self.depth + 0.5 * self.height


@dataclass(frozen=True)
class Platform:
    mass: float = 4.5e7
    elements: tuple = ()
    preset: str = "custom"

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "mass", check_number("platform.mass", self.mass, unit="kg", gt=0))
        elements = tuple(self.elements)
        if not elements:
            raise ParameterError("platform.elements", self.elements, "a non-empty list of Morison elements")
        for index, element in enumerate(elements):
            if not isinstance(element, MorisonElement):
                raise ParameterError(f"platform.elements[{index}]", element, "a MorisonElement")
            element.validate(f"platform.elements[{index}]")
        set_(self, "elements", elements)

    def added_mass(self, water_density: float) -> float:
        """Surge added mass A = sum (Cm - 1) rho V (kg)."""
        return sum((e.inertia_coefficient - 1.0) * water_density * e.volume for e in self.elements)

    @property
    def displaced_volume(self) -> float:
        return sum(e.volume for e in self.elements)

    @property
    def waterplane_area(self) -> float:
        """Area cut by the still-water plane (m^2): the elements that reach the surface, taken as
        vertical prisms (volume / height), as the preset's column slices are."""
        return sum(e.volume / e.height for e in self.elements if e.height > 0 and abs(e.depth - 0.5 * e.height) <= 1e-9 * e.height)

    @property
    def keel_depth(self) -> float:
        return max(e.bottom_depth for e in self.elements)


# The paper gives M = 4.5e7 kg, Cd = 0.6, Cm = 1.8, A = 3.6e7 kg and one dimension, 67 m.
# A = (Cm - 1) rho V fixes the displaced volume at 3.6e7 / (0.8 * 1025) = 43 900 m^3, so rho V = M.
# Assumed hull: four vertical circular columns, centres on a 67 m square (two at x = -33.5 m, two at
# x = +33.5 m), diameter 20 m, draft 35 m, no pontoons. Then V = 4 pi 10^2 35 = 43 982 m^3,
# A = 3.607e7 kg (+0.2 %), rho V = 4.51e7 kg, and the keel (where the paper's current reaches
# 0.9 m/s) is 35 m deep. Each column is cut into horizontal slices so that the depth variation of
# current and wave kinematics is integrated by the midpoint rule.
SIMIU_CARASSO_COLUMN_SPACING = 67.0
SIMIU_CARASSO_COLUMN_DIAMETER = 20.0
SIMIU_CARASSO_DRAFT = 35.0


def simiu_carasso_1985(slices_per_column: int = 5) -> Platform:
    """The documented assumption of the paper's platform (see module comment)."""
    slices = check_integer("platform.slices_per_column", slices_per_column, ge=1, le=1000)
    radius = SIMIU_CARASSO_COLUMN_DIAMETER / 2
    height = SIMIU_CARASSO_DRAFT / slices
    half_spacing = SIMIU_CARASSO_COLUMN_SPACING / 2
    elements = []
    for x in (-half_spacing, -half_spacing, half_spacing, half_spacing):
        for index in range(slices):
            elements.append(
                MorisonElement(
                    x=x,
                    depth=(index + 0.5) * height,
                    volume=math.pi * radius**2 * height,
                    area=SIMIU_CARASSO_COLUMN_DIAMETER * height,
                    drag_coefficient=0.6,
                    inertia_coefficient=1.8,
                    height=height,
                )
            )
    return Platform(mass=4.5e7, elements=tuple(elements), preset="simiu-carasso-1985")


PRESETS = {"simiu-carasso-1985": simiu_carasso_1985}


def platform_preset(name: str, **options) -> Platform:
    check_choice("platform.preset", name, tuple(PRESETS))
    return PRESETS[name](**options)
