"""Fatigue of the tether-top connection: S-N curves, Miner's sum and damage-equivalent ranges from
the rainflow counts that ``simulate(..., fatigue=True)`` keeps (Dataset in, Dataset out), and the
same on plain numpy series.

The stress range at the connection's hot spot is taken linear in the two quantities counted:
S = k_theta * (rotation range) + k_F * (horizontal force range per tether), k_theta in MPa per
radian and k_F in MPa per newton. The force per tether is T times the top slope, so both move
together and S = (k_theta + k_F T) * (top-slope range), cycle by cycle.

S-N curves (``SNCurve``): N = a S^-m, or two slopes, N = a1 S^-m1 above the knee stress and
N = a2 S^-m2 below it (S in MPa, N cycles to failure). The presets are DNV-RP-C203 (April 2016),
Table 2-1 (in air; knee at N = 1e7) and Table 2-2 (in seawater with cathodic protection; knee at
N = 1e6), with no thickness correction (t <= t_ref):

======  ====  =======  ====  =======   ==============================
curve   m1    log a1   m2    log a2    in seawater with CP: log a1
======  ====  =======  ====  =======   ==============================
B1      4.0   15.117   5.0   17.146    14.917
C       3.0   12.592   5.0   16.320    12.192
D       3.0   12.164   5.0   15.606    11.764
E       3.0   12.010   5.0   15.350    11.610
F       3.0   11.855   5.0   15.091    11.455
======  ====  =======  ====  =======   ==============================

(the second branch, m2 = 5 and log a2, is the same in air and in seawater with CP; the knee
follows from the two branches and is checked in the tests).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..dataset import attributes
from ..engine.collectors import turning_points
from ..errors import ParameterError, check_number

SECONDS_PER_YEAR = 365.25 * 86400.0


@dataclass(frozen=True)
class SNCurve:
    """An S-N curve, S in MPa: N = 10^log10_a S^-m; with ``m2``, below the knee N = 10^log10_a2
    S^-m2. Give ``log10_a2`` or ``knee_cycles`` (default 1e7) for the second branch."""

    log10_a: float
    m: float
    m2: float | None = None
    log10_a2: float | None = None
    knee_cycles: float | None = None
    name: str = "user"
    source: str = "user-given"

    def __post_init__(self):
        check_number("fatigue.curve.log10_a", self.log10_a)
        check_number("fatigue.curve.m", self.m, gt=0, le=20)
        if self.m2 is None:
            if self.log10_a2 is not None or self.knee_cycles is not None:
                raise ParameterError("fatigue.curve.m2", self.m2, "a number > 0 where log10_a2 or knee_cycles is given")
            return
        check_number("fatigue.curve.m2", self.m2, gt=0, le=20)
        if self.log10_a2 is None:
            knee = check_number("fatigue.curve.knee_cycles", 1e7 if self.knee_cycles is None else self.knee_cycles, unit="cycles", gt=1)
            knee_stress_log = (self.log10_a - math.log10(knee)) / self.m
            object.__setattr__(self, "log10_a2", math.log10(knee) + self.m2 * knee_stress_log)
            object.__setattr__(self, "knee_cycles", knee)
        else:
            check_number("fatigue.curve.log10_a2", self.log10_a2)
            if self.m2 == self.m:
                raise ParameterError("fatigue.curve.m2", self.m2, f"different from m = {self.m} where log10_a2 is given")
            knee_stress_log = (self.log10_a2 - self.log10_a) / (self.m2 - self.m)
            derived = 10.0 ** (self.log10_a - self.m * knee_stress_log)
            if self.knee_cycles is not None and not math.isclose(derived, self.knee_cycles, rel_tol=0.05):
                raise ParameterError(
                    "fatigue.curve.knee_cycles", self.knee_cycles, f"where the two branches meet ({derived:.4g} cycles), or left out"
                )
            object.__setattr__(self, "knee_cycles", derived)

    @property
    def knee_stress(self) -> float:
        """Stress range (MPa) where the branches meet; 0 for a one-slope curve."""
        if self.m2 is None:
            return 0.0
        return 10.0 ** ((self.log10_a - math.log10(self.knee_cycles)) / self.m)

    def cycles_to_failure(self, stress_range) -> np.ndarray:
        """N(S); inf for S = 0."""
        s = np.asarray(stress_range, dtype=float)
        with np.errstate(divide="ignore"):
            log_s = np.log10(s)
            upper = self.log10_a - self.m * log_s
            if self.m2 is None:
                return 10.0**upper
            lower = self.log10_a2 - self.m2 * log_s
            return 10.0 ** np.where(s >= self.knee_stress, upper, lower)

    def attributes(self) -> dict:
        out = {"sn_curve": self.name, "sn_curve_source": self.source, "sn_log10_a": self.log10_a, "sn_m": self.m}
        if self.m2 is not None:
            out.update(sn_m2=self.m2, sn_log10_a2=self.log10_a2, sn_knee_cycles=self.knee_cycles)
        return out


_DNV = "DNV-RP-C203 (2016), Table {}: {}, no thickness correction"
_AIR = {"B1": (4.0, 15.117, 17.146), "C": (3.0, 12.592, 16.320), "D": (3.0, 12.164, 15.606), "E": (3.0, 12.010, 15.350), "F": (3.0, 11.855, 15.091)}
_SEAWATER_CP = {"B1": 14.917, "C": 12.192, "D": 11.764, "E": 11.610, "F": 11.455}

PRESETS: dict[str, SNCurve] = {}
for _name, (_m, _log_a, _log_a2) in _AIR.items():
    PRESETS[f"DNV-{_name}-air"] = SNCurve(_log_a, _m, 5.0, _log_a2, name=f"DNV-{_name}-air", source=_DNV.format("2-1", "in air"))
    PRESETS[f"DNV-{_name}-seawater-cp"] = SNCurve(
        _SEAWATER_CP[_name], _m, 5.0, _log_a2, name=f"DNV-{_name}-seawater-cp", source=_DNV.format("2-2", "in seawater with cathodic protection")
    )


def sn_curve(curve) -> SNCurve:
    """An ``SNCurve`` from a preset name (``PRESETS``), a mapping of its parameters, or itself."""
    if isinstance(curve, SNCurve):
        return curve
    if isinstance(curve, str):
        if curve not in PRESETS:
            raise ParameterError("fatigue.curve", curve, "one of " + ", ".join(repr(name) for name in PRESETS) + " or a user curve")
        return PRESETS[curve]
    if isinstance(curve, dict):
        allowed = {"log10_a", "m", "m2", "log10_a2", "knee_cycles", "name", "source"}
        unknown = sorted(set(curve) - allowed)
        if unknown:
            raise ParameterError(f"fatigue.curve.{unknown[0]}", curve[unknown[0]], "one of the keys " + ", ".join(sorted(allowed)))
        for key in ("log10_a", "m"):
            if key not in curve:
                raise ParameterError(f"fatigue.curve.{key}", None, "given for a user curve")
        return SNCurve(**curve)
    raise ParameterError("fatigue.curve", curve, "a preset name, a table of S-N parameters or a tlp_ti.reliability.fatigue.SNCurve")


def stress_factor(tension, stress_per_radian: float = 0.0, stress_per_newton: float = 0.0) -> np.ndarray:
    """MPa per radian of top-slope range: k_theta + k_F T."""
    k_theta = check_number("fatigue.stress_per_radian", stress_per_radian, unit="MPa/rad", ge=0)
    k_force = check_number("fatigue.stress_per_newton", stress_per_newton, unit="MPa/N", ge=0)
    if k_theta == 0.0 and k_force == 0.0:
        raise ParameterError("fatigue.stress_per_radian", stress_per_radian, "> 0 MPa/rad where stress_per_newton is 0")
    return k_theta + k_force * np.asarray(tension, dtype=float)


def miner_sum(stress_ranges, counts, curve) -> float:
    """Miner's sum sum n_i / N(S_i) of cycles ``counts`` (half cycles 0.5) of ranges ``stress_ranges`` (MPa)."""
    curve = sn_curve(curve)
    counts = np.asarray(counts, dtype=float)
    return float(np.sum(counts / curve.cycles_to_failure(stress_ranges)))


def equivalent_range(ranges, counts, m: float, reference_cycles: float = 1.0e7) -> float:
    """Damage-equivalent range (sum n_i S_i^m / N_ref)^(1/m)."""
    check_number("fatigue.wohler_exponent", m, gt=0, le=20)
    check_number("fatigue.reference_cycles", reference_cycles, gt=0)
    ranges = np.asarray(ranges, dtype=float)
    return float((np.sum(np.asarray(counts, dtype=float) * ranges**m) / reference_cycles) ** (1.0 / m))


def rainflow_cycles(series, gate: float = 0.0):
    """Rainflow cycles (ASTM E1049-85, by the ``rainflow`` package) of a numpy series, from the
    turning points the kernels would find (same gate): (ranges, counts), counts 1 or 0.5."""
    import rainflow

    check_number("fatigue.gate", gate, ge=0)
    cycles = list(rainflow.extract_cycles(turning_points(series, gate)))
    ranges = np.array([c[0] for c in cycles], dtype=float)
    counts = np.array([c[2] for c in cycles], dtype=float)
    return ranges, counts


def narrow_band_damage(std, zero_crossing_rate, duration, m, log10_a) -> float:
    """Closed-form damage of a narrow-band Gaussian stress process (Rayleigh ranges, one-slope
    curve N = a S^-m): D = nu0 T (2 sqrt(2) sigma)^m Gamma(1 + m/2) / a."""
    return float(zero_crossing_rate * duration * (2.0 * math.sqrt(2.0) * std) ** m * math.gamma(1.0 + m / 2.0) / 10.0**log10_a)


def fatigue_damage(ds: xr.Dataset, curve="DNV-D-seawater-cp", stress_per_radian: float = 0.0, stress_per_newton: float = 0.0) -> xr.Dataset:
    """Miner's sum per case and model of the counted record of ``ds`` (a ``simulate(...,
    fatigue=True)`` Dataset), its rate per year, and the stress's damage-equivalent ranges.

    Stress range S = (stress_per_radian + stress_per_newton T) x top-slope range (MPa). A one-slope
    curve whose m was counted gets the exact sum sum n S^m; any other curve is summed over the
    histogram's range bins, each bin's cycles at their mean range: with 20 bins per decade the
    spread within a bin under-states the damage by about 1 % at m = 5 (measured up to 1.05 %
    on 10-minute records; the bound for cycles spread evenly across every bin is 1.1 %)."""
    if "top_slope_cycles" not in ds:
        raise ParameterError("fatigue", "a Dataset without cycle counts", "a Dataset from simulate(..., fatigue=True)")
    curve = sn_curve(curve)
    factor = xr.DataArray(stress_factor(ds["tether_tension"].values, stress_per_radian, stress_per_newton), dims=("case",))
    duration = float(ds.attrs["cycle_counting_duration"])
    reference = float(ds.attrs["cycle_reference_cycles"])
    # each bin's cycles at their mean range (the bin's centre where it holds none)
    mean_range = (ds["top_slope_range_sum"] / ds["top_slope_cycles"]).where(ds["top_slope_cycles"] > 0, ds["top_slope_range"])
    stress = factor * mean_range
    damage = (ds["top_slope_cycles"] / xr.DataArray(curve.cycles_to_failure(stress.values), dims=stress.dims)).sum("top_slope_range", skipna=False)
    exponents = ds["wohler_exponent"].values
    equivalent = factor * ds["top_slope_equivalent_range"]
    if curve.m2 is None and np.any(np.isclose(exponents, curve.m, rtol=0, atol=1e-12)):
        exact = equivalent.sel(wohler_exponent=exponents[np.isclose(exponents, curve.m, rtol=0, atol=1e-12)][0])
        damage = reference * exact**curve.m / 10.0**curve.log10_a
    out = xr.Dataset(
        {
            "fatigue_damage": damage.transpose("case", "model"),
            "fatigue_damage_per_year": (damage * (SECONDS_PER_YEAR / duration)).transpose("case", "model"),
            "stress_equivalent_range": equivalent.transpose("case", "model", "wohler_exponent"),
        },
        coords={name: ds[name] for name in ("case", "model", "wohler_exponent")},
    )
    for name in ds["case"].coords:
        if name != "case" and ds[name].dims == ("case",):
            out.coords[name] = ds[name]
    for name in out.variables:
        out[name].attrs.update(attributes(name))
    out.attrs.update(curve.attributes())
    out.attrs.update(
        stress_per_radian=float(stress_per_radian),
        stress_per_newton=float(stress_per_newton),
        cycle_counting_duration=duration,
        cycle_reference_cycles=reference,
    )
    return out
