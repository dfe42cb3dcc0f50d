"""Current: linear from the surface speed to the keel speed, none below the keel."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import check_number


@dataclass(frozen=True)
class Current:
    """``keel_depth`` None means: the keel of the platform the current acts on."""

    surface_speed: float = 1.4
    keel_speed: float = 0.9
    keel_depth: float | None = None

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "surface_speed", check_number("current.surface_speed", self.surface_speed, unit="m/s"))
        set_(self, "keel_speed", check_number("current.keel_speed", self.keel_speed, unit="m/s"))
        if self.keel_depth is not None:
            set_(self, "keel_depth", check_number("current.keel_depth", self.keel_depth, unit="m", gt=0))

    def speed(self, depth, keel_depth: float | None = None):
        """Current speed (m/s) at ``depth`` metres below the still-water level (positive down)."""
        keel = self.keel_depth if self.keel_depth is not None else keel_depth
        if keel is None:
            raise ValueError("current.keel_depth is needed: give it, or the platform's keel depth")
        depth = np.asarray(depth, dtype=float)
        fraction = np.clip(depth / keel, 0.0, None)
        profile = self.surface_speed + (self.keel_speed - self.surface_speed) * fraction
        # Exactly at the keel the speed is the keel speed; only strictly below it is there none.
        return np.where(depth <= keel * (1 + 1e-12), profile, 0.0)
