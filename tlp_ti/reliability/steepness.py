"""Sea states that can exist: the limiting wave steepness, and contours truncated at it.

A fitted joint model of (Hs, Tz) has no notion of breaking: its conditional law of Tz given Hs
keeps a tail towards short periods at every Hs, so that far beyond the data it assigns
probability to seas steeper than any that occurs. DNV-RP-C205 (October 2010, and DNVGL-RP-C205
September 2019, section 3.5.5, "wave steepness") gives the limiting average steepness of a
sea state, ``Sp = 2 pi Hs / (g Tp**2)``:

* ``Sp <= 1/15`` for ``Tp <= 8 s``,
* ``Sp <= 1/25`` for ``Tp >= 15 s``,
* linear interpolation of the limit in Tp between.

The limit is stated in Tp; the joint models are in Tz. The conversion is the one every simulated
sea of tlp_ti uses (:func:`site.peak_period`): DNV-RP-C205's Tz / Tp of a JONSWAP spectrum for its
gamma, with DNV's default gamma from ``Tp / sqrt(Hs)`` unless a gamma is given. So a state is
beyond the limit exactly when the JONSWAP sea tlp_ti would simulate for it is steeper than the
limit. ``Hs * (limit at Tp) g Tp**2 / (2 pi)`` grows with Tp on every branch, so each Hs has one
limiting Tp, and with it one limiting Tz below which its states cannot exist.

A user's own limit is a constant ``Sp`` (for example ``1/18``); ``"none"`` switches the limit off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..physics.sea import GRAVITY

STEEPNESS_NAMES = ("dnv", "none")
# DNV-RP-C205, section 3.5.5: (Tp, limiting Sp) at the ends of the interpolated range.
DNV_SHORT = (8.0, 1.0 / 15.0)
DNV_LONG = (15.0, 1.0 / 25.0)
# DNV-RP-C205 (2010), section 3.5.5: Tz / Tp of the JONSWAP spectrum as a cubic in gamma (the same
# coefficients as site.zero_crossing_ratio, vectorised here).
_TZ_OVER_TP = (0.6673, 0.05037, -0.006230, 0.0003341)
# The range of average steepness a user may state: individual waves break near H / lambda = 1/7,
# and a sea state's average is well below its steepest waves; below 1/200 even swell is steeper,
# so a smaller limit would forbid every sea that occurs.
LARGEST_STEEPNESS = 1.0 / 7.0
SMALLEST_STEEPNESS = 1.0 / 200.0


REQUIREMENT = "'dnv', 'none' or a steepness Sp = 2 pi Hs / (g Tp^2) in [1/200, 1/7] (a number or a fraction such as 1/18)"


class SteepnessError(ParameterError):
    """A steepness limit that is neither a known name nor a positive number."""


def steepness(significant_height, peak_period) -> np.ndarray:
    """Average wave steepness ``Sp = 2 pi Hs / (g Tp**2)``."""
    hs, tp = np.asarray(significant_height, dtype=float), np.asarray(peak_period, dtype=float)
    return 2.0 * math.pi * hs / (GRAVITY * tp**2)


def _ratio(gamma) -> np.ndarray:
    a, b, c, d = _TZ_OVER_TP
    gamma = np.asarray(gamma, dtype=float)
    return a + b * gamma + c * gamma**2 + d * gamma**3


def _default_gamma(hs, tp) -> np.ndarray:
    r = tp / np.sqrt(hs)
    return np.where(r <= 3.6, 5.0, np.where(r < 5.0, np.exp(5.75 - 1.15 * r), 1.0))


@dataclass(frozen=True)
class SteepnessLimit:
    """A limiting average steepness: DNV-RP-C205's (``value`` None) or a constant ``value``."""

    value: float | None = None

    @property
    def label(self) -> str:
        return "DNV-RP-C205 (1/15 at Tp <= 8 s, 1/25 at Tp >= 15 s)" if self.value is None else f"Sp <= {self.value:.4g}"

    @property
    def name(self) -> str:
        return "dnv" if self.value is None else f"{self.value:.6g}"

    def limit(self, peak_period) -> np.ndarray:
        """The largest average steepness Sp allowed at this Tp."""
        tp = np.asarray(peak_period, dtype=float)
        if self.value is not None:
            return np.full(tp.shape, self.value)
        (t0, s0), (t1, s1) = DNV_SHORT, DNV_LONG
        return np.interp(tp, [t0, t1], [s0, s1])

    def largest_height(self, peak_period) -> np.ndarray:
        """The largest Hs a sea of this Tp may have (m)."""
        tp = np.asarray(peak_period, dtype=float)
        return self.limit(tp) * GRAVITY * tp**2 / (2.0 * math.pi)

    def limiting_peak_period(self, significant_height) -> np.ndarray:
        """The shortest Tp a sea of this Hs may have (s)."""
        hs = np.asarray(significant_height, dtype=float)
        if self.value is not None:
            return np.sqrt(2.0 * math.pi * hs / (GRAVITY * self.value))
        (t0, s0), (t1, s1) = DNV_SHORT, DNV_LONG
        short = np.sqrt(2.0 * math.pi * hs / (GRAVITY * s0))
        long = np.sqrt(2.0 * math.pi * hs / (GRAVITY * s1))
        # Between 8 and 15 s the largest Hs is a cubic in Tp that grows monotonically: bisection.
        low, high = np.full(hs.shape, t0), np.full(hs.shape, t1)
        for _ in range(60):
            middle = 0.5 * (low + high)
            below = self.largest_height(middle) < hs
            low, high = np.where(below, middle, low), np.where(below, high, middle)
        between = 0.5 * (low + high)
        return np.where(short <= t0, short, np.where(long >= t1, long, between))

    def limiting_zero_crossing_period(self, significant_height, gamma=None) -> np.ndarray:
        """The shortest Tz a sea of this Hs may have (s): the Tz of the JONSWAP sea at the
        limiting Tp, for ``gamma`` or DNV's default gamma at that Tp."""
        hs = np.asarray(significant_height, dtype=float)
        tp = self.limiting_peak_period(hs)
        g = _default_gamma(hs, tp) if gamma is None else np.full(hs.shape, float(gamma))
        return tp * _ratio(g)

    def exceeded(self, significant_height, zero_crossing_period, gamma=None) -> np.ndarray:
        """True where a state (Hs, Tz) is steeper than the limit."""
        hs, tz = np.broadcast_arrays(np.asarray(significant_height, dtype=float), np.asarray(zero_crossing_period, dtype=float))
        return tz < self.limiting_zero_crossing_period(hs, gamma)


DNV_LIMIT = SteepnessLimit()


def parse_steepness_limit(value, key: str = "site.steepness_limit") -> SteepnessLimit | None:
    """``"dnv"`` (or None: the default), ``"none"`` (no limit, returns None) or a number (or a
    fraction such as ``"1/18"``): a constant limiting steepness ``1/200 <= Sp <= 1/7``."""
    if value is None:
        return DNV_LIMIT
    if isinstance(value, SteepnessLimit):
        return value
    if isinstance(value, str):
        text = value.strip().lower()
        if text == "dnv":
            return DNV_LIMIT
        if text == "none":
            return None
        try:
            numerator, _, denominator = text.partition("/")
            value = float(numerator) / float(denominator) if denominator else float(text)
        except (ValueError, ZeroDivisionError):
            raise SteepnessError(key, value, REQUIREMENT) from None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise SteepnessError(key, value, REQUIREMENT)
    value = float(value)
    if not (math.isfinite(value) and SMALLEST_STEEPNESS <= value <= LARGEST_STEEPNESS):
        raise SteepnessError(key, value, REQUIREMENT)
    return SteepnessLimit(value)


def truncate_contour(coordinates: np.ndarray, limit: SteepnessLimit | None, gamma=None, points_per_arc: int = 40) -> np.ndarray:
    """A closed contour (n, 2) of (Hs, Tz) truncated at the steepness limit: the boundary of the
    part of the contour's interior that can exist. Each run of points beyond the limit is
    replaced by the limit curve between the two places where the contour crosses it (found on
    the contour's segments by bisection), ``points_per_arc`` points along it. A contour wholly
    inside the limit comes back unchanged."""
    coordinates = np.asarray(coordinates, dtype=float)
    if limit is None:
        return coordinates
    hs, tz = coordinates[:, 0], coordinates[:, 1]
    beyond = limit.exceeded(hs, tz, gamma)
    if not beyond.any():
        return coordinates
    if beyond.all():
        raise ParameterError("contour", f"{coordinates.shape[0]} points", "a contour with at least one point inside the steepness limit")
    n = hs.size
    start = int(np.flatnonzero(~beyond)[0])
    order = [(start + i) % n for i in range(n)] + [start]

    def margins(points):
        return points[:, 1] - limit.limiting_zero_crossing_period(points[:, 0], gamma)

    def crossing(inside, outside):
        # Where the segment meets the limit: three rounds of 32 sub-segments, one vectorised
        # evaluation each, then the straight line through the last bracket's margins.
        a, b = np.array(inside, dtype=float), np.array(outside, dtype=float)
        for _ in range(3):
            along = a + np.linspace(0.0, 1.0, 33)[:, None] * (b - a)
            first_out = int(np.argmax(margins(along) < 0))
            a, b = along[first_out - 1], along[first_out]
        ma, mb = margins(np.array([a, b]))
        return a + (b - a) * (ma / (ma - mb) if ma != mb else 0.0)

    result, exit_point = [], None
    for previous, current in zip(order[:-1], order[1:]):
        if not beyond[previous]:
            result.append(coordinates[previous])
        if beyond[previous] != beyond[current]:
            if not beyond[previous]:
                exit_point = crossing(coordinates[previous], coordinates[current])
                result.append(exit_point)
            else:
                entry = crossing(coordinates[current], coordinates[previous])
                arc = np.linspace(exit_point[0], entry[0], points_per_arc + 2)[1:-1]
                result.extend(np.column_stack([arc, limit.limiting_zero_crossing_period(arc, gamma)]))
                result.append(entry)
    return np.array(result)


__all__ = [
    "DNV_LIMIT",
    "STEEPNESS_NAMES",
    "SteepnessError",
    "SteepnessLimit",
    "parse_steepness_limit",
    "steepness",
    "truncate_contour",
]
