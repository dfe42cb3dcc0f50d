"""Sea state and linear (Airy) wave kinematics: a regular wave, a random sea synthesised
from a spectrum as a sum of components, or a sea of listed components (a bichromatic sea).

Every component travels in the surge direction ``x``: elevation ``eta = a cos(k x - w t + phi)``,
horizontal particle velocity ``u = w a f(d) cos(k x - w t + phi)`` and local acceleration
``du/dt = w^2 a f(d) sin(k x - w t + phi)``, with ``d`` the depth below still water (positive down)
and ``f(d) = exp(-k d)`` in deep water or ``cosh(k (h - d)) / sinh(k h)`` in water of depth ``h``,
where ``w^2 = g k tanh(k h)``. The regular wave is one component with ``a = H / 2``, ``phi = 0``.

Random seas (``spectrum`` "jonswap", "pierson-moskowitz" or "table"): components on the
frequency grid ``w_j = j dw``, ``dw = 2 pi / T_rep``, inside the spectrum's band; amplitudes
``a_j = sqrt(2 S(w_j) dw)`` (or Rayleigh-distributed with that mean square), phases uniform.
``T_rep`` (``repeat_period``, by default the shortest fast FFT length of the wave grid that is
at least the duration plus two grid steps) is the record's repetition period: the synthesised sea
does not repeat within the simulated duration. Where that grid's components would hold a
parametric spectrum's variance to worse than ``GRID_VARIANCE_TOLERANCE`` (a run a few peak
periods long), the grid is lengthened to at least ``RESOLVING_PEAK_PERIODS`` peak periods,
which holds what lies in the band below the Nyquist frequency to 0.1 % for gamma from 1 to 7.
Phases and amplitudes are drawn from
``numpy.random.SeedSequence([seed, realization])``: a case's sea depends only on its sea
parameters, never on the other cases of its batch, so any case can be recomputed alone, and cases
that differ in anything but the sea see the same waves.

A sea is refused when it is built (``ParameterError`` naming the parameter and its limit) if

* it is beyond breaking: a regular wave steeper than ``H / L = 1/7`` (``L`` from the dispersion
  relation at the water depth) or higher than ``0.78`` times the depth; a random sea whose
  significant height is, in the same terms, beyond breaking at its peak period. Real seas stay
  well below that (DNV-RP-C205's limiting average steepness ``2 pi Hs / (g Tp^2)`` is 1/15 to
  1/25, and the site analyses place sea states on that limit), so only seas that cannot exist
  are refused; ``breaking = "flag"`` runs them and marks them;
* its wave grid would cut more than ``NYQUIST_LOSS`` of the spectrum's variance above the
  grid's Nyquist frequency ``pi / wave_grid_step``, or could not hold the repetition period
  that resolves it;
* a ``repeat_period`` it is given is too short for its components to hold the spectrum's
  variance within ``GRID_VARIANCE_TOLERANCE``.

Listed components (``spectrum`` "components", ``components = [[period, height, phase], ...]``,
s, m crest to trough, degrees): component i is ``(H_i / 2) cos(k_i x - w_i t + phi_i)``, the phase
in the convention of the synthesis, so one component of phase 0 is the regular wave of that height
and period, and ``phi_i`` is also the phase of :func:`tlp_ti.physics.drift.bichromatic_force`'s
``a cos(w t - phi)`` at x = 0. They are synthesised like a random sea, on the wave grid and at the
undisplaced hull, each exactly on the frequency grid: the repetition period is a whole number of
every component's period. The periods, as written in decimals, are taken exactly: with the wave
grid step they repeat together after the least common multiple of their periods in grid steps
(12 s and 13 s at 0.5 s: 156 s), and by default the repetition period is the shortest multiple
of it that holds the run (duration plus two grid steps). A ``repeat_period`` given must be such a
multiple. A set of periods that repeats only after more than ``MAX_COMPONENT_REPEAT_POINTS`` grid
steps (periods given to many decimals, or incommensurate with the grid step) is refused, with the
common period named: rounding the periods to 0.1 s or 0.01 s brings it down. Each period must be
at least ``COMPONENT_GRID_STEPS`` wave grid steps, where the kernels' cubic Hermite interpolation of
the wave table holds a component to 0.1 % of its amplitude. Each component is checked against
breaking like a regular wave (their groups, which reach the sum of the heights, are not);
``gamma`` and ``random_amplitudes`` have no meaning here and are refused; ``seed`` and
``realization`` choose only the wind's gusts, and ``wave_height``, ``wave_period``,
``significant_height`` and ``peak_period`` are not read (the results record the components' Hs
``4 sqrt(m0)`` and the highest one's period as ``sea_significant_height`` and ``sea_peak_period``).
Components given with another spectrum are checked and not used, as a ``spectrum_table`` is.

The run's pre-flight check (:func:`tlp_ti.engine.preflight.preflight`) checks the same variance
on the frequency grid of the run's duration. A table is sampled at the grid's frequencies as it
is given (a table may place single components, its density chosen for ``sqrt(2 S dw)``): its
grid is checked only for the Nyquist cut and for sampling the table where it has energy.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from scipy.optimize import brentq

from ..errors import ParameterError, check_bool, check_choice, check_integer, check_number
from . import spectra
from .motion import smooth_ramp

GRAVITY = 9.80665  # m/s^2
SPECTRA = ("regular", "jonswap", "pierson-moskowitz", "table", "components")
RANDOM_SPECTRA = ("jonswap", "pierson-moskowitz", "table")
# Seas synthesised on the wave grid: the random ones and the listed components.
SYNTHESISED_SPECTRA = RANDOM_SPECTRA + ("components",)
PARAMETRIC_SPECTRA = ("jonswap", "pierson-moskowitz")
# Band of the parametric spectra, in multiples of the peak frequency: it holds all but ~0.2 % of the variance.
BAND = (0.2, 5.0)
MAX_SEED = 2**63 - 1
# The kernels index the wave grid with 32-bit integers.
MAX_GRID_POINTS = 2**31 - 1
# A wave breaks when its height exceeds 1/7 of its length (Michell's limiting steepness) or,
# in shallow water, 0.78 of the depth (McCowan).
BREAKING_STEEPNESS = 1.0 / 7.0
BREAKING_DEPTH_RATIO = 0.78
# Deep water is an idealisation of water no deeper than the deepest ocean (the Challenger Deep,
# 10.9 km): a wave that would break there, by its length or its height, breaks everywhere.
DEEPEST_WATER = 11000.0
BREAKING_OPTIONS = ("refuse", "flag")
# The part of a spectrum's variance the wave grid may leave above its Nyquist frequency.
NYQUIST_LOSS = 0.01
# How far the components' variance may be from the spectrum's m0: 2 % of m0 is 1 % of Hs.
GRID_VARIANCE_TOLERANCE = 0.02
# Repetition period, in peak periods, of a frequency grid lengthened to resolve the spectrum.
RESOLVING_PEAK_PERIODS = 20
# Listed components: the fewest wave grid steps a period (cubic Hermite interpolation of a
# sinusoid of 8 steps a period is off by at most 0.09 % of its amplitude, of 4 steps by 1.1 %),
# and the longest common repetition period, in grid steps (2^22 points: some 0.1 GB a series of
# the synthesis' work arrays, 24 days at 0.5 s).
COMPONENT_GRID_STEPS = 8
MAX_COMPONENT_REPEAT_POINTS = 2**22
COMPONENTS_KEY = "sea.components"
COMPONENTS_REQUIREMENT = (
    "[[period, height, phase], ...]: at least one row of three finite numbers, period > 0 (s), height >= 0 (m, crest "
    "to trough), phase in degrees (any finite value), the periods distinct"
)


class SeaStateError(ParameterError):
    """A sea refused for a limit that more than one parameter can meet (a height or a period, a
    peak period or a wave grid step). ``alternatives`` maps each such key to (its value, the
    requirement on it), ``reason`` says why; the error names the first key, :meth:`naming` the
    first of the given keys."""

    def __init__(self, alternatives: dict, reason: str = ""):
        self.alternatives = dict(alternatives)
        self.reason = reason
        key = next(iter(self.alternatives))
        value, requirement = self.alternatives[key]
        others = "".join(f"; or {other} {text}" for other, (_, text) in self.alternatives.items() if other != key)
        super().__init__(key, value, requirement + others + (f" ({reason})" if reason else ""))

    def __reduce__(self):
        return (type(self), (self.alternatives, self.reason))

    def naming(self, keys) -> "SeaStateError":
        """The same error named after the first of ``keys`` (those a user changed) it offers;
        a sea parameter before ``sea.breaking``, which a user who set it to "refuse" meant."""
        keys = list(keys)
        for key in [k for k in keys if k != "sea.breaking"] + [k for k in keys if k == "sea.breaking"]:
            if key in self.alternatives:
                return type(self)({key: self.alternatives[key], **self.alternatives}, self.reason)
        return self


class BreakingError(SeaStateError):
    """A sea beyond breaking (see :class:`Sea`)."""


def _rounded(value: float, up: bool) -> float:
    """``value`` to 4 significant digits, rounded towards the allowed side, so that the bound a
    message states is one that holds when it is typed back in."""
    if value == 0 or not math.isfinite(value):
        return value
    scale = 10.0 ** (math.floor(math.log10(abs(value))) - 3)
    return (math.ceil if up else math.floor)(value / scale) * scale


def _at_least(value: float) -> str:
    return f"{_rounded(value, True):.4g}"


def _at_most(value: float) -> str:
    return f"{_rounded(value, False):.4g}"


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


def wavelength(period: float, water_depth: float = math.inf) -> float:
    """Length (m) of the linear wave of this period at this water depth."""
    return 2 * math.pi / wave_number(2 * math.pi / period, water_depth)


def _breaking_depth(water_depth: float) -> float:
    return min(water_depth, DEEPEST_WATER)


def breaking_height(period: float, water_depth: float = math.inf) -> float:
    """The height (m) beyond which a wave of this period breaks: 1/7 of its length, and at most
    0.78 of the water depth (deep water: of the deepest ocean's, ``DEEPEST_WATER``)."""
    depth = _breaking_depth(water_depth)
    return min(BREAKING_STEEPNESS * wavelength(period, depth), BREAKING_DEPTH_RATIO * depth)


def _first_unbroken(excess_length, start: float) -> float:
    """The least value from ``start`` up at which ``excess_length`` (the wave's length beyond the
    breaking one, growing with the value) is no longer negative."""
    if excess_length(start) >= 0:
        return start
    upper = 2 * start
    while excess_length(upper) < 0:
        upper *= 2
    return brentq(excess_length, start, upper, xtol=1e-300, rtol=1e-12)


def shortest_unbroken_period(height: float, water_depth: float = math.inf) -> float | None:
    """The shortest period at which a wave of this height does not break; None where the
    depth breaks it at every period."""
    if height == 0:
        return 0.0
    depth = _breaking_depth(water_depth)
    if height > BREAKING_DEPTH_RATIO * depth:
        return None
    deep = math.sqrt(2 * math.pi * height / (GRAVITY * BREAKING_STEEPNESS))

    # finite depth shortens the wave: the period is longer than in deep water
    return _first_unbroken(lambda period: wavelength(period, depth) - height / BREAKING_STEEPNESS, deep)


def shallowest_unbroken_depth(height: float, period: float) -> float | None:
    """The least water depth in which a wave of this height and period does not break; None
    where it breaks even in deep water."""
    if height > breaking_height(period):
        return None
    if height == 0:
        return 0.0
    shallowest = height / BREAKING_DEPTH_RATIO

    return _first_unbroken(lambda depth: wavelength(period, depth) - height / BREAKING_STEEPNESS, shallowest)


def _spectral_density(spectrum, significant_height, peak_period, gamma, table, omega):
    omega = np.asarray(omega, dtype=float)
    if spectrum == "jonswap":
        return spectra.jonswap(omega, significant_height, peak_period, gamma)
    if spectrum == "pierson-moskowitz":
        return spectra.pierson_moskowitz(omega, significant_height, peak_period)
    if spectrum == "table":
        table = np.array(table, dtype=float)
        return spectra.tabulated(omega, table[:, 0], table[:, 1])
    raise ValueError("a regular wave has no spectrum")


def _grid_components(spectrum, significant_height, peak_period, gamma, table, step, n_fft):
    """The components of the FFT grid of ``n_fft`` steps: indices j, angular frequencies
    j dw below the Nyquist frequency inside the spectrum's band, their densities (those with
    energy only) and dw. Only the indices near the band are formed: a long grid holds many."""
    d_omega = 2 * math.pi / (n_fft * step)
    if spectrum == "table":
        low, high = table[0][0], table[-1][0]
    else:
        peak = 2 * math.pi / peak_period
        low, high = BAND[0] * peak, BAND[1] * peak
    first = max(1, int(math.floor(low / d_omega)) - 1)
    stop = min((n_fft + 1) // 2, int(math.ceil(high / d_omega)) + 2)  # below the Nyquist frequency
    j = np.arange(first, max(first, stop))
    omega = j * d_omega
    inside = (omega >= low) & (omega <= high)
    j, omega = j[inside], omega[inside]
    density = _spectral_density(spectrum, significant_height, peak_period, gamma, table, omega)
    keep = density > 0
    return j[keep], omega[keep], density[keep], d_omega


@functools.lru_cache(maxsize=1024)
def _grid_variance(spectrum, significant_height, peak_period, gamma, table, step, n_fft) -> float:
    _, _, density, d_omega = _grid_components(spectrum, significant_height, peak_period, gamma, table, step, n_fft)
    return float(np.sum(density) * d_omega)


def hermite_weights(s, step):
    """Cubic Hermite weights at the fraction ``s`` of a grid interval of length ``step``: a
    series with values p0, p1 and time derivatives m0, m1 at its ends is
    ``h00 p0 + h10 m0 + h01 p1 + h11 m1`` (the kernels use the same polynomials)."""
    s2 = s * s
    s3 = s2 * s
    return 2 * s3 - 3 * s2 + 1, (s3 - 2 * s2 + s) * step, 3 * s2 - 2 * s3, (s3 - s2) * step


def hermite(value, rate, step, times):
    """Cubic Hermite interpolation at ``times`` of a series sampled every ``step`` from t = 0,
    with its time derivative ``rate``."""
    position = np.asarray(times, dtype=float) / step
    point = np.minimum(np.floor(position).astype(int), len(value) - 2)
    h00, h10, h01, h11 = hermite_weights(position - point, step)
    return h00 * value[point] + h10 * rate[point] + h01 * value[point + 1] + h11 * rate[point + 1]


def wave_numbers(angular_frequency, water_depth: float = math.inf) -> np.ndarray:
    """``wave_number`` for an array of angular frequencies."""
    return np.array([wave_number(float(w), water_depth) for w in np.ravel(angular_frequency)]).reshape(np.shape(angular_frequency))


@functools.lru_cache(maxsize=32)
def _grid_wave_numbers(n_fft: int, step: float, water_depth: float, first: int, stop: int) -> np.ndarray:
    """``wave_numbers`` of the FFT grid's frequencies j dw, j = first .. stop - 1: the cases of a
    batch share their grid, so each solves the dispersion relation once."""
    d_omega = 2 * math.pi / (n_fft * step)
    k = wave_numbers(np.arange(first, stop) * d_omega, water_depth)
    k.flags.writeable = False
    return k


def depth_attenuation(k, depth, water_depth: float = math.inf):
    """``f(d)`` for wave numbers ``k`` and depths ``d`` (broadcast together)."""
    k = np.asarray(k, dtype=float)
    depth = np.asarray(depth, dtype=float)
    if math.isinf(water_depth):
        return np.exp(-k * depth)
    # cosh(k(h-d))/sinh(kh) written with exponentials that cannot overflow for large k h.
    with np.errstate(over="ignore"):
        return (np.exp(-k * depth) + np.exp(-k * (2 * water_depth - depth))) / (1.0 - np.exp(-2 * k * water_depth))


@dataclass(frozen=True)
class Sea:
    """The sea state and the water it is in.

    Regular wave: ``wave_height`` (crest to trough) and ``wave_period``. Random sea: ``spectrum``
    "jonswap" (``significant_height``, ``peak_period``, ``gamma``: None for the DNV-RP-C205 default
    from Tp/sqrt(Hs)), "pierson-moskowitz", or "table" (``spectrum_table``: [[omega, S], ...] in
    rad/s and m^2 s/rad); or "components" (``components``: [[period, height, phase], ...] in s,
    m crest to trough and degrees, e.g. a bichromatic sea; see the module docstring);
    ``random_amplitudes`` draws Rayleigh amplitudes, ``seed`` and
    ``realization`` choose the phases, ``wave_grid_step`` is the time step of the synthesised
    kinematics (the kernels interpolate them, cubic Hermite), ``repeat_period`` overrides the
    frequency grid's period.

    ``water_depth = inf`` gives deep-water kinematics. ``ramp_duration`` fades the wave in
    smoothly (0: the wave acts at full height from t = 0, as in the paper).
    ``displaced_kinematics`` evaluates the regular wave at the platform's displaced position
    (default for the regular wave); random seas are synthesised at the undisplaced hull.
    ``breaking``: "refuse" a sea beyond breaking (see the module docstring), or "flag" it: run
    it and mark it (``beyond_breaking``; the results' ``sea_beyond_breaking``).
    """

    spectrum: str = "regular"
    wave_height: float = 25.0
    wave_period: float = 15.0
    significant_height: float = 12.0
    peak_period: float = 14.0
    gamma: float | None = None
    spectrum_table: tuple | None = None
    components: tuple | None = None
    random_amplitudes: bool = False
    seed: int = 0
    realization: int = 0
    wave_grid_step: float = 0.5
    repeat_period: float | None = None
    water_depth: float = math.inf
    water_density: float = 1025.0
    ramp_duration: float = 0.0
    displaced_kinematics: bool | None = None
    breaking: str = "refuse"

    def __post_init__(self):
        set_ = object.__setattr__
        check_choice("sea.spectrum", self.spectrum, SPECTRA)
        set_(self, "wave_height", check_number("sea.wave_height", self.wave_height, unit="m", ge=0))
        set_(self, "wave_period", check_number("sea.wave_period", self.wave_period, unit="s", gt=0))
        # the parametric spectra (and the default gamma from Tp / sqrt(Hs)) need a sea
        parametric = self.spectrum in ("jonswap", "pierson-moskowitz")
        set_(
            self,
            "significant_height",
            check_number("sea.significant_height", self.significant_height, unit="m", **({"gt": 0} if parametric else {"ge": 0})),
        )
        set_(self, "peak_period", check_number("sea.peak_period", self.peak_period, unit="s", gt=0))
        if self.gamma is not None:
            set_(self, "gamma", check_number("sea.gamma", self.gamma, ge=1, le=7))  # A_gamma of DNV-RP-C205 holds Hs to 1 % up to 7
        # Seeds are stored as int64 case coordinates.
        set_(self, "seed", check_integer("sea.seed", self.seed, ge=0, le=MAX_SEED))
        set_(self, "realization", check_integer("sea.realization", self.realization, ge=0, le=MAX_SEED))
        check_bool("sea.random_amplitudes", self.random_amplitudes)
        set_(self, "wave_grid_step", check_number("sea.wave_grid_step", self.wave_grid_step, unit="s", gt=0, le=5))
        if self.repeat_period is not None:
            set_(self, "repeat_period", check_number("sea.repeat_period", self.repeat_period, unit="s", gt=0))
            steps = self.repeat_period / self.wave_grid_step
            if abs(steps - round(steps)) > 1e-9 * steps:
                raise ParameterError(
                    "sea.repeat_period", self.repeat_period, f"a whole number of wave grid steps ({self.wave_grid_step:g} s)"
                )
        set_(self, "water_depth", check_number("sea.water_depth", self.water_depth, unit="m", gt=0, allow_inf=True))
        set_(
            self,
            "water_density",
            check_number("sea.water_density", self.water_density, unit="kg/m^3", gt=0),
        )
        set_(self, "ramp_duration", check_number("sea.ramp_duration", self.ramp_duration, unit="s", ge=0))
        if self.displaced_kinematics is not None:
            check_bool("sea.displaced_kinematics", self.displaced_kinematics)
        if self.is_random and self.displaced_kinematics:
            raise ParameterError(
                "sea.displaced_kinematics", True, "false for a random sea (synthesised at the undisplaced hull)"
            )
        if self.spectrum == "table" or self.spectrum_table is not None:
            set_(self, "spectrum_table", _check_table(self.spectrum_table))
        if self.spectrum == "components" or self.components is not None:
            set_(self, "components", _check_components(self.components))
        if self.spectrum == "components":
            if self.gamma is not None:
                raise ParameterError(
                    "sea.gamma", self.gamma, "unset (None) for sea.spectrum 'components': the components are given, not a spectrum"
                )
            if self.random_amplitudes:
                raise ParameterError(
                    "sea.random_amplitudes", True, "false for sea.spectrum 'components': the components' heights are given"
                )
        check_choice("sea.breaking", self.breaking, BREAKING_OPTIONS)
        if self.breaking == "refuse" and self.beyond_breaking:
            raise self._breaking_error()
        if self.is_random:
            self._check_wave_grid()

    # Seas that cannot exist ---------------------------------------------------------------
    @property
    def breaking_state(self) -> tuple[float, float]:
        """(height, period) whose steepness decides breaking: the regular wave's H and T, a
        random sea's Hs and Tp (a table's Hs = 4 sqrt(m0) and the period of its largest density)."""
        if not self.is_random:
            return self.wave_height, self.wave_period
        if self.spectrum == "components":
            return self._steepest_component[1:]
        if self.spectrum == "table":
            return 4.0 * math.sqrt(self.spectral_variance), self.characteristic_period
        return self.significant_height, self.peak_period

    @property
    def beyond_breaking(self) -> bool:
        """Whether this sea cannot exist: its (significant) wave is beyond breaking."""
        height, period = self.breaking_state
        return height > breaking_height(period, self.water_depth)

    def _breaking_error(self) -> BreakingError:
        height, period = self.breaking_state
        depth = self.water_depth
        water = "deep water" if math.isinf(depth) else f"{depth:g} m of water"
        length = wavelength(period, _breaking_depth(depth))
        limit = breaking_height(period, depth)
        if limit < BREAKING_STEEPNESS * length:
            deepest = f" (the deepest ocean's {DEEPEST_WATER:g} m: no water is deeper)" if depth > DEEPEST_WATER else ""
            why = f"depth-limited breaking: H/d = {BREAKING_DEPTH_RATIO:g} in {water}{deepest}"
        else:
            why = f"breaking steepness H/L = 1/7, L = {length:.4g} m at {period:g} s in {water}"
        alternatives = {}
        if self.spectrum == "components":
            row = self._steepest_component[0]
            shortest = shortest_unbroken_period(height, depth)
            longer = "" if shortest is None else f", or a period >= {_at_least(shortest)} s"
            alternatives[COMPONENTS_KEY] = (
                f"row {row + 1}: {height:g} m at {period:g} s",
                f"components each below breaking: row {row + 1}'s height <= {_at_most(limit)} m at {period:g} s{longer}",
            )
        elif not self.is_random:
            alternatives["sea.wave_height"] = (height, f"<= {_at_most(limit)} m at sea.wave_period {period:g} s")
            shortest = shortest_unbroken_period(height, depth)
            if shortest is not None:
                alternatives["sea.wave_period"] = (period, f">= {_at_least(shortest)} s for a {height:g} m wave")
        else:
            why = (
                f"{why}: a sea whose significant wave breaks at its peak period cannot exist; "
                "real seas stay below DNV-RP-C205's limiting steepness 2 pi Hs / (g Tp^2) of 1/15 to 1/25"
            )
            if self.spectrum == "table":
                alternatives["sea.spectrum_table"] = (
                    f"a table of Hs = 4 sqrt(m0) = {height:.4g} m peaking at {period:.4g} s",
                    f"a spectrum of Hs <= {_at_most(limit)} m at its peak period",
                )
            else:
                alternatives["sea.significant_height"] = (height, f"<= {_at_most(limit)} m at sea.peak_period {period:g} s")
                shortest = shortest_unbroken_period(height, depth)
                if shortest is not None:
                    alternatives["sea.peak_period"] = (period, f">= {_at_least(shortest)} s for an Hs of {height:g} m")
        if depth < DEEPEST_WATER:
            if self.spectrum == "components":
                depths = [shallowest_unbroken_depth(h, t) for t, h, _ in self.components]
                shallowest = None if any(d is None for d in depths) else max(depths)
            else:
                shallowest = shallowest_unbroken_depth(height, period)
            if shallowest is not None:
                what = "for every component" if self.spectrum == "components" else f"for a {height:g} m wave of {period:g} s"
                alternatives["sea.water_depth"] = (depth, f">= {_at_least(shallowest)} m {what}")
        alternatives["sea.breaking"] = (self.breaking, "'flag' to run it all the same, marked in the results' sea_beyond_breaking")
        return BreakingError(alternatives, why)

    def components_description(self) -> str:
        """The listed components in words ("12 s 8 m 0 deg; 13 s 6 m 90 deg"), empty for other seas."""
        if self.spectrum != "components":
            return ""
        return "; ".join(f"{t:.10g} s {h:.10g} m {phase:.10g} deg" for t, h, phase in self.components)

    @property
    def _steepest_component(self) -> tuple[int, float, float]:
        """(row, height, period) of the listed component nearest breaking (its height over its
        breaking height the largest)."""
        ratios = [h / breaking_height(t, self.water_depth) for t, h, _ in self.components]
        row = int(np.argmax(ratios))
        period, height, _ = self.components[row]
        return row, height, period

    # Listed components on the frequency grid ------------------------------------------------
    @property
    def component_repeat_points(self) -> int:
        """Wave grid steps after which all listed components repeat together: the least common
        multiple of their periods in grid steps, the periods and the step taken as the decimals
        they are written in."""
        return _common_repeat_points(tuple(row[0] for row in self.components), self.wave_grid_step)[0]

    def component_indices(self, n_fft: int) -> np.ndarray:
        """Each listed component's place j on the frequency grid of ``n_fft`` grid steps
        (``w = 2 pi j / (n_fft wave_grid_step)``), in the order given."""
        _, steps = _common_repeat_points(tuple(row[0] for row in self.components), self.wave_grid_step)
        return np.array([int(n_fft * step.denominator // step.numerator) for step in steps], dtype=np.int64)

    def _check_components_grid(self):
        step = self.wave_grid_step
        shortest = min(row[0] for row in self.components)
        if shortest < COMPONENT_GRID_STEPS * step * (1 - 1e-12):
            row = min(range(len(self.components)), key=lambda i: self.components[i][0])
            raise SeaStateError(
                {
                    COMPONENTS_KEY: (
                        f"row {row + 1}: a period of {shortest:g} s",
                        f"periods >= {_at_least(COMPONENT_GRID_STEPS * step)} s at sea.wave_grid_step {step:g} s",
                    ),
                    "sea.wave_grid_step": (step, f"<= {_at_most(shortest / COMPONENT_GRID_STEPS)} s for a {shortest:g} s component"),
                },
                f"{COMPONENT_GRID_STEPS} wave grid steps a period, for the interpolated wave table to hold each component to 0.1 %",
            )
        points = _common_repeat_points(tuple(row[0] for row in self.components), step)[0]
        if points > MAX_COMPONENT_REPEAT_POINTS:
            raise ParameterError(
                COMPONENTS_KEY,
                [row[0] for row in self.components],
                f"periods that repeat together within {MAX_COMPONENT_REPEAT_POINTS} wave grid steps of {step:g} s "
                f"({MAX_COMPONENT_REPEAT_POINTS * step:.4g} s), for the frequency grid to hold each component exactly: these "
                f"repeat together only after {points * step:.6g} s (the least common multiple of the periods in grid steps); "
                "round the periods, e.g. to 0.1 s",
            )
        if self.repeat_period is not None:
            n_fft = int(round(self.repeat_period / step))
            if n_fft % points:
                common = points * step
                raise ParameterError(
                    "sea.repeat_period",
                    self.repeat_period,
                    f"a whole number of every component's period, i.e. a multiple of {common:.10g} s "
                    f"(e.g. {math.ceil(n_fft / points) * common:.10g} s); or unset, for the shortest such multiple that holds the run",
                )

    # Wave grids that resolve the spectrum ---------------------------------------------------
    @property
    def _spectrum_identity(self) -> tuple:
        """What the spectrum's density depends on."""
        if self.spectrum == "components":
            return ("components", 0.0, 0.0, None, self.components)
        if self.spectrum == "table":
            return ("table", 0.0, 0.0, None, self.spectrum_table)
        return (self.spectrum, self.significant_height, self.peak_period, self.resolved_gamma, None)

    @property
    def spectral_variance(self) -> float:
        """``m0`` (m^2) of the spectrum, integrated over all frequencies (listed components:
        ``sum (H / 2)^2 / 2``)."""
        if self.spectrum == "components":
            return float(sum((h / 2) ** 2 / 2 for _, h, _ in self.components))
        if self.spectrum == "table":
            table = np.array(self.spectrum_table, dtype=float)
            return spectra.table_variance(table[:, 0], table[:, 1])
        return spectra.variance(self.significant_height, self.peak_period, self.resolved_gamma)

    def variance_above(self, omega: float) -> float:
        """The fraction of the spectrum's variance above the angular frequency ``omega``."""
        if self.spectrum == "components":
            total = self.spectral_variance
            above = sum((h / 2) ** 2 / 2 for t, h, _ in self.components if 2 * math.pi / t > omega)
            return float(above / total) if total > 0 else 0.0
        if self.spectrum == "table":
            table = np.array(self.spectrum_table, dtype=float)
            return spectra.table_variance_above(omega, table[:, 0], table[:, 1])
        return spectra.variance_above(omega, self.significant_height, self.peak_period, self.resolved_gamma)

    @property
    def nyquist_frequency(self) -> float:
        """``pi / wave_grid_step`` (rad/s): the components lie below it."""
        return math.pi / self.wave_grid_step

    @property
    def resolving_points(self) -> int:
        """Wave grid steps of ``RESOLVING_PEAK_PERIODS`` peak periods: a frequency grid that
        long resolves the spectrum."""
        return int(math.ceil(RESOLVING_PEAK_PERIODS * self.characteristic_period / self.wave_grid_step))

    def grid_variance(self, n_fft: int) -> float:
        """Variance (m^2) of the components on the frequency grid of ``n_fft`` wave grid steps,
        with their mean-square amplitudes (the Rayleigh draws scatter around it)."""
        return _grid_variance(*self._spectrum_identity, self.wave_grid_step, int(n_fft))

    def grid_variance_ratio(self, n_fft: int) -> float:
        """``grid_variance`` over the spectrum's m0 (1 for a table without energy)."""
        total = self.spectral_variance
        return self.grid_variance(n_fft) / total if total > 0 else 1.0

    def _grid_holds_variance(self, n_fft: int) -> bool:
        if self.spectrum == "table":
            # a table is sampled where the grid's frequencies fall (a table may place single
            # components): it needs only to be sampled where it has energy
            return self.grid_variance(n_fft) > 0 or not self.spectral_variance > 0
        return abs(self.grid_variance_ratio(n_fft) - 1.0) <= GRID_VARIANCE_TOLERANCE

    def _check_wave_grid(self):
        if self.spectrum == "components":
            self._check_components_grid()
            return
        step, period = self.wave_grid_step, self.characteristic_period
        table = self.spectrum == "table"
        if not RESOLVING_PEAK_PERIODS * period / step <= MAX_GRID_POINTS:
            alternatives = {}
            longest = _at_most(MAX_GRID_POINTS * step / RESOLVING_PEAK_PERIODS)
            if table:
                alternatives["sea.spectrum_table"] = (f"a table peaking at {period:.4g} s", f"a spectrum peaking at <= {longest} s")
            else:
                alternatives["sea.peak_period"] = (self.peak_period, f"<= {longest} s at sea.wave_grid_step {step:g} s")
            coarsest = RESOLVING_PEAK_PERIODS * period / MAX_GRID_POINTS
            if coarsest <= 5:
                alternatives["sea.wave_grid_step"] = (step, f">= {_at_least(coarsest)} s")
            raise SeaStateError(
                alternatives,
                f"for the wave grid to resolve the spectrum: {RESOLVING_PEAK_PERIODS} peak periods in at most {MAX_GRID_POINTS} wave grid points",
            )
        if self._nyquist_cuts_too_much():
            raise self._nyquist_error()
        if self.repeat_period is not None:
            n_fft = int(round(self.repeat_period / step))
            # a grid of resolving_points or more holds the variance (checked again in preflight)
            if n_fft < self.resolving_points and not self._grid_holds_variance(n_fft):
                raise self._frequency_grid_error(n_fft)

    def _nyquist_cuts_too_much(self) -> bool:
        if self.spectrum != "table":
            # the tail above a given omega / wp holds the most at gamma = 1
            ratio = self.nyquist_frequency * self.peak_period / (2 * math.pi)
            if ratio >= spectra.cut_off_ratio(1.0, NYQUIST_LOSS):
                return False
        return self.variance_above(self.nyquist_frequency) > NYQUIST_LOSS

    def _nyquist_error(self) -> SeaStateError:
        step = self.wave_grid_step
        loss = self.variance_above(self.nyquist_frequency)
        cut = (
            f"the wave grid's Nyquist frequency pi / sea.wave_grid_step = {self.nyquist_frequency:.4g} rad/s would cut "
            f"{100 * loss:.3g} % of the spectrum's variance; at most {100 * NYQUIST_LOSS:g} % may lie above it"
        )
        if self.spectrum == "table":
            table = np.array(self.spectrum_table, dtype=float)
            omega, density = table[:, 0], table[:, 1]
            highest = brentq(
                lambda w: spectra.table_variance_above(w, omega, density) - NYQUIST_LOSS, omega[0], omega[-1], xtol=1e-14, rtol=1e-12
            )
            return SeaStateError(
                {
                    "sea.wave_grid_step": (step, f"<= {_at_most(math.pi / highest)} s for this spectrum_table"),
                    "sea.spectrum_table": ("a table", f"a table with less of its variance above {self.nyquist_frequency:.4g} rad/s"),
                },
                cut,
            )
        gamma = self.resolved_gamma
        finest = self.peak_period / (2 * spectra.cut_off_ratio(gamma, NYQUIST_LOSS))
        if self.spectrum == "jonswap" and self.gamma is None:
            hs = self.significant_height

            def excess(tp):
                return tp - 2 * step * spectra.cut_off_ratio(spectra.default_gamma(hs, tp), NYQUIST_LOSS)

            # the default gamma lies in [1, 5], where the cut-off ratio is largest at gamma = 1
            low, high = 2 * step * spectra.cut_off_ratio(5.0, NYQUIST_LOSS), 2 * step * spectra.cut_off_ratio(1.0, NYQUIST_LOSS)
            shortest = low if excess(low) >= 0 else brentq(excess, low, high, xtol=1e-14, rtol=1e-12)
        else:
            shortest = 2 * step * spectra.cut_off_ratio(gamma, NYQUIST_LOSS)
        return SeaStateError(
            {
                "sea.peak_period": (self.peak_period, f">= {_at_least(shortest)} s at sea.wave_grid_step {step:g} s"),
                "sea.wave_grid_step": (step, f"<= {_at_most(finest)} s at sea.peak_period {self.peak_period:g} s"),
            },
            cut,
        )

    def _frequency_grid_error(self, n_fft: int) -> ParameterError:
        step = self.wave_grid_step
        ratio = self.grid_variance_ratio(n_fft)
        holds = (
            f"the {n_fft * step:g} s repetition period's components (dw = {2 * math.pi / (n_fft * step):.4g} rad/s) hold "
            f"{100 * ratio:.1f} % of the spectrum's variance; they must hold {100 * (1 - GRID_VARIANCE_TOLERANCE):g} to "
            f"{100 * (1 + GRID_VARIANCE_TOLERANCE):g} %"
        )
        resolving = self.resolving_points * step
        if self.repeat_period is not None and self.repeat_period < resolving and self.spectrum != "table":
            return ParameterError(
                "sea.repeat_period",
                self.repeat_period,
                f"long enough for the frequency grid to hold the spectrum's variance ({resolving:g} s, {RESOLVING_PEAK_PERIODS} peak periods, is; {holds})",
            )
        if self.spectrum == "table":
            return ParameterError(
                "sea.spectrum_table",
                "a table",
                f"a table with energy at a frequency j dw of the run's frequency grid (dw = {2 * math.pi / (n_fft * step):.4g} rad/s: "
                "none falls where it has energy); or a sea.repeat_period that puts one there",
            )
        return ParameterError("sea.peak_period", self.peak_period, f"a peak period the frequency grid resolves ({holds})")

    def check_frequency_grid(self, duration: float):
        """Refuse (``ParameterError``) a run of ``duration`` seconds whose frequency grid's
        components would not hold the spectrum's variance within ``GRID_VARIANCE_TOLERANCE``
        (listed components lie on the grid by its construction)."""
        if self.spectrum == "components":
            self.fft_length(duration)
            return
        n_fft = self.fft_length(duration)
        if not self._grid_holds_variance(n_fft):
            raise self._frequency_grid_error(n_fft)

    @property
    def kinematics_displaced(self) -> bool:
        """Whether the wave is evaluated at the displaced platform: ``displaced_kinematics``, which
        by default (None) is true for the regular wave and false for a random sea."""
        return (not self.is_random) if self.displaced_kinematics is None else self.displaced_kinematics

    @property
    def is_random(self) -> bool:
        """Whether the sea is synthesised on the wave grid: a random sea, or listed components
        (not random, but carried through the same wave table, statistics and drift)."""
        return self.spectrum in SYNTHESISED_SPECTRA

    @property
    def characteristic_period(self) -> float:
        """The regular wave's period, a random sea's peak period, or the period of the
        highest listed component (the first of equal ones)."""
        if self.spectrum == "components":
            return max(self.components, key=lambda row: row[1])[0]
        if self.spectrum == "table":
            omega, density = np.array(self.spectrum_table).T
            return 2 * math.pi / omega[np.argmax(density)]
        return self.peak_period if self.is_random else self.wave_period

    @property
    def resolved_gamma(self) -> float:
        """The JONSWAP gamma used: 1 for Pierson-Moskowitz, NaN where there is no parametric
        spectrum (listed components)."""
        if self.spectrum == "components":
            return math.nan
        if self.spectrum == "pierson-moskowitz":
            return 1.0
        if self.gamma is not None:
            return self.gamma
        return spectra.default_gamma(self.significant_height, self.peak_period)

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
        """``f(d)`` of the regular wave."""
        return depth_attenuation(self.wave_number, depth, self.water_depth)

    def velocity(self, x, depth, t):
        """Horizontal particle velocity (m/s) of the regular wave at ``x``, depth ``d``, time ``t``."""
        phase = self.wave_number * np.asarray(x) - self.angular_frequency * np.asarray(t)
        return self.angular_frequency * self.amplitude * self.depth_attenuation(depth) * np.cos(phase)

    def acceleration(self, x, depth, t):
        """Local horizontal particle acceleration (m/s^2) of the regular wave."""
        phase = self.wave_number * np.asarray(x) - self.angular_frequency * np.asarray(t)
        return self.angular_frequency**2 * self.amplitude * self.depth_attenuation(depth) * np.sin(phase)

    def ramp(self, t):
        """Smooth fade-in factor in [0, 1]."""
        return smooth_ramp(t, self.ramp_duration)

    # Random seas ------------------------------------------------------------------------------
    def spectral_density(self, omega):
        if not self.is_random:
            raise ValueError("a regular wave has no spectrum")
        if self.spectrum == "components":
            raise ValueError("listed components have no spectral density: their variance lies at single frequencies")
        return _spectral_density(*self._spectrum_identity, omega)

    def synthesis(self, duration: float) -> "Synthesis":
        """The components of this random sea, or the listed ones, for a record of ``duration`` seconds."""
        if not self.is_random:
            raise ValueError("sea.spectrum 'regular' is not synthesised")
        return Synthesis.of(self, duration)

    def grid_points(self, duration: float) -> int:
        """Points of the wave grid that a run of ``duration`` seconds reads (the last one
        interpolated towards included)."""
        points = duration / self.wave_grid_step + 2
        if not points <= MAX_GRID_POINTS:
            raise ParameterError(
                "sea.wave_grid_step",
                self.wave_grid_step,
                f">= {duration / (MAX_GRID_POINTS - 2):.3g} s for a {duration:g} s run (at most {MAX_GRID_POINTS} wave grid points)",
            )
        return int(math.ceil(duration / self.wave_grid_step)) + 2

    def fft_length(self, duration: float) -> int:
        """Wave-grid steps in one repetition period of the synthesised record: the shortest fast
        FFT length of at least :meth:`grid_points` (of at least :attr:`resolving_points` where
        the shorter one's components would miss the spectrum's variance), or ``repeat_period``
        in grid steps. Listed components: the shortest multiple of their common repetition
        period (:attr:`component_repeat_points`) of at least :meth:`grid_points`, or
        ``repeat_period`` in grid steps."""
        import scipy.fft

        needed = self.grid_points(duration)
        if self.repeat_period is None and self.spectrum == "components":
            points = self.component_repeat_points
            return points * int(math.ceil(needed / points))
        if self.repeat_period is None:
            n_fft = scipy.fft.next_fast_len(needed, real=True)
            if self.spectrum in PARAMETRIC_SPECTRA and n_fft < self.resolving_points and not self._grid_holds_variance(n_fft):
                n_fft = scipy.fft.next_fast_len(self.resolving_points, real=True)
            return n_fft
        if not self.repeat_period / self.wave_grid_step <= MAX_GRID_POINTS:
            raise ParameterError(
                "sea.repeat_period",
                self.repeat_period,
                f"<= {MAX_GRID_POINTS * self.wave_grid_step:.4g} s ({MAX_GRID_POINTS} wave grid steps of {self.wave_grid_step:g} s)",
            )
        n_fft = int(round(self.repeat_period / self.wave_grid_step))
        if n_fft < needed:
            raise ParameterError(
                "sea.repeat_period", self.repeat_period, f">= the duration plus two wave grid steps ({needed * self.wave_grid_step:g} s)"
            )
        return n_fft


def _check_table(table):
    requirement = "[[omega, S], ...] with omega > 0 strictly increasing and S >= 0, at least 2 rows"
    try:
        array = np.array(table, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError("sea.spectrum_table", table, requirement) from None
    if (
        array.ndim != 2
        or array.shape[1] != 2
        or array.shape[0] < 2
        or not np.all(np.isfinite(array))
        or np.any(array[:, 0] <= 0)
        or np.any(np.diff(array[:, 0]) <= 0)
        or np.any(array[:, 1] < 0)
    ):
        raise ParameterError("sea.spectrum_table", table, requirement)
    return tuple(tuple(row) for row in array.tolist())


def _check_components(components):
    def refuse(why=""):
        return ParameterError(COMPONENTS_KEY, components, COMPONENTS_REQUIREMENT + (f": {why}" if why else ""))

    if isinstance(components, (str, bytes, dict)) or not hasattr(components, "__iter__"):
        raise refuse()
    rows = list(components)
    if not rows:
        raise refuse("none given")
    checked = []
    for number, row in enumerate(rows, start=1):
        if isinstance(row, (str, bytes, dict)) or not hasattr(row, "__iter__"):
            raise refuse(f"row {number} is not a row of three numbers")
        row = list(row)
        if len(row) != 3:
            raise refuse(f"row {number} has {len(row)} values")
        for name, value in zip(("period", "height", "phase"), row):
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise refuse(f"row {number}'s {name} is not a number")
            if not math.isfinite(float(value)):
                raise refuse(f"row {number}'s {name} is not finite")
        period, height, phase = (float(v) for v in row)
        if not period > 0:
            raise refuse(f"row {number}'s period is not > 0")
        if height < 0:
            raise refuse(f"row {number}'s height is negative")
        checked.append((period, height, phase))
    periods = [row[0] for row in checked]
    for number, period in enumerate(periods, start=1):
        first = periods.index(period) + 1
        if first != number:
            raise refuse(f"rows {first} and {number} share the period {period:g} s (one component: give its height and phase once)")
    return tuple(checked)


@functools.lru_cache(maxsize=256)
def _common_repeat_points(periods: tuple, step: float):
    """(least common multiple of the periods in grid steps, each period in grid steps as a
    Fraction), the periods and the step read as the decimals Python writes them in."""
    grid = Fraction(repr(float(step)))
    in_steps = [Fraction(repr(float(period))) / grid for period in periods]
    common = 1
    for steps in in_steps:
        # T = p / q steps (reduced): n steps hold a whole number n q / p of periods where p divides n
        common = common * steps.numerator // math.gcd(common, steps.numerator)
    return common, tuple(in_steps)


@dataclass(frozen=True)
class Synthesis:
    """The discretised random sea of one case: component angular frequencies, amplitudes, phases
    and wave numbers on the FFT grid of ``n_fft`` wave-grid steps."""

    omega: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray
    wave_number: np.ndarray
    index: np.ndarray  # position of each component on the FFT grid
    n_fft: int
    grid_step: float
    water_depth: float

    @classmethod
    def of(cls, sea: Sea, duration: float) -> "Synthesis":
        step = sea.wave_grid_step
        n_fft = sea.fft_length(duration)
        if sea.spectrum == "components":
            return cls._of_components(sea, n_fft)
        j, omega, density, d_omega = _grid_components(*sea._spectrum_identity, step, n_fft)
        rng = np.random.default_rng(np.random.SeedSequence([sea.seed, sea.realization]))
        phase = rng.uniform(0.0, 2 * math.pi, omega.size)
        mean_square = 2.0 * density * d_omega
        if sea.random_amplitudes:
            # Rayleigh amplitude with E[a^2] = 2 S dw: a^2 is exponential with that mean.
            mean_square = mean_square * rng.exponential(1.0, omega.size)
        return cls(
            omega=omega,
            amplitude=np.sqrt(mean_square),
            phase=phase,
            wave_number=_grid_wave_numbers(n_fft, step, sea.water_depth, int(j[0]), int(j[-1]) + 1)[j - j[0]] if j.size else omega.copy(),
            index=j,
            n_fft=n_fft,
            grid_step=step,
            water_depth=sea.water_depth,
        )

    @classmethod
    def _of_components(cls, sea: Sea, n_fft: int) -> "Synthesis":
        step = sea.wave_grid_step
        j = sea.component_indices(n_fft)
        order = np.argsort(j, kind="stable")
        rows = np.array(sea.components, dtype=float)[order]
        j = j[order]
        # the grid's own frequencies: 2 pi j / (n_fft dt) equals 2 pi / T to rounding
        omega = j * (2 * math.pi / (n_fft * step))
        return cls(
            omega=omega,
            amplitude=rows[:, 1] / 2.0,
            phase=np.radians(rows[:, 2]),
            wave_number=wave_numbers(omega, sea.water_depth),
            index=j,
            n_fft=n_fft,
            grid_step=step,
            water_depth=sea.water_depth,
        )

    @property
    def variance(self) -> float:
        """Variance of the synthesised elevation over one repetition period."""
        return float(np.sum(self.amplitude**2) / 2)

    def _series(self, coefficients: np.ndarray, n_samples: int) -> np.ndarray:
        """Real series sum_j Re(c_j exp(i w_j t)) at t = 0, dt, ..., for rows of coefficients."""
        import scipy.fft

        spectrum = np.zeros(coefficients.shape[:-1] + (self.n_fft // 2 + 1,), dtype=complex)
        spectrum[..., self.index] = coefficients * (self.n_fft / 2.0)
        return scipy.fft.irfft(spectrum, n=self.n_fft, axis=-1)[..., :n_samples]

    def elevation(self, n_samples: int, x: float = 0.0):
        """Elevation and its time derivative at ``x`` on the wave grid."""
        # cos(kx - wt + phi) = Re(exp(-i(kx + phi)) exp(iwt)); sin(...) = Re(i exp(-i(kx + phi)) exp(iwt))
        base = self.amplitude * np.exp(-1j * (self.wave_number * x + self.phase))
        return self._series(np.stack([base, 1j * self.omega * base]), n_samples)

    def kinematics(self, x, depth, n_samples: int, inertia_weight=None):
        """Wave particle velocity and acceleration at points (x, depth) on the wave grid, and,
        with ``inertia_weight`` (rho Cm V per point), the inertia force and its time derivative.
        ``inertia_weight`` may also be complex, one weight per point and component (points,
        components), in the ``exp(-i w t)`` convention of :mod:`tlp_ti.physics.diffraction`: a
        coefficient and a phase by frequency (MacCamy-Fuchs), on the same components.

        Returns ``(velocity, acceleration)`` of shape (points, n_samples), and
        ``(force, force_rate)`` of shape (n_samples,) when weights are given."""
        x = np.asarray(x, dtype=float)[:, None]
        depth = np.asarray(depth, dtype=float)[:, None]
        base = (
            self.amplitude
            * self.omega
            * depth_attenuation(self.wave_number, depth, self.water_depth)
            * np.exp(-1j * (self.wave_number * x + self.phase))
        )
        velocity, acceleration = self._series(np.stack([base, 1j * self.omega * base]), n_samples)
        if inertia_weight is None:
            return velocity, acceleration
        if np.ndim(inertia_weight) == 2:
            # this series runs as exp(+i w t): the conjugate carries the weight's phase over
            weights = np.conj(np.asarray(inertia_weight, dtype=complex))
        else:
            weights = np.asarray(inertia_weight, dtype=float)[:, None]
        force_base = np.sum(weights * 1j * self.omega * base, axis=0)
        force, force_rate = self._series(np.stack([force_base, 1j * self.omega * force_base]), n_samples)
        return (velocity, acceleration), (force, force_rate)
