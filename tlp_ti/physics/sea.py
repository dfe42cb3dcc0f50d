"""Sea state and linear (Airy) wave kinematics: a regular wave, or a random sea synthesised
from a spectrum as a sum of components.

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
does not repeat within the simulated duration. Phases and amplitudes are drawn from
``numpy.random.SeedSequence([seed, realization])``: a case's sea depends only on its sea
parameters, never on the other cases of its batch, so any case can be recomputed alone, and cases
that differ in anything but the sea see the same waves.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_bool, check_choice, check_integer, check_number
from .motion import smooth_ramp

GRAVITY = 9.80665  # m/s^2
SPECTRA = ("regular", "jonswap", "pierson-moskowitz", "table")
RANDOM_SPECTRA = ("jonswap", "pierson-moskowitz", "table")
# Band of the parametric spectra, in multiples of the peak frequency: it holds all but ~0.2 % of the variance.
BAND = (0.2, 5.0)
MAX_SEED = 2**63 - 1
# The kernels index the wave grid with 32-bit integers.
MAX_GRID_POINTS = 2**31 - 1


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
    rad/s and m^2 s/rad); ``random_amplitudes`` draws Rayleigh amplitudes, ``seed`` and
    ``realization`` choose the phases, ``wave_grid_step`` is the time step of the synthesised
    kinematics (the kernels interpolate them, cubic Hermite), ``repeat_period`` overrides the
    frequency grid's period.

    ``water_depth = inf`` gives deep-water kinematics. ``ramp_duration`` fades the wave in
    smoothly (0: the wave acts at full height from t = 0, as in the paper).
    ``displaced_kinematics`` evaluates the regular wave at the platform's displaced position
    (default for the regular wave); random seas are synthesised at the undisplaced hull.
    """

    spectrum: str = "regular"
    wave_height: float = 25.0
    wave_period: float = 15.0
    significant_height: float = 12.0
    peak_period: float = 14.0
    gamma: float | None = None
    spectrum_table: tuple | None = None
    random_amplitudes: bool = False
    seed: int = 0
    realization: int = 0
    wave_grid_step: float = 0.5
    repeat_period: float | None = None
    water_depth: float = math.inf
    water_density: float = 1025.0
    ramp_duration: float = 0.0
    displaced_kinematics: bool | None = None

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

    @property
    def kinematics_displaced(self) -> bool:
        """Whether the wave is evaluated at the displaced platform: ``displaced_kinematics``, which
        by default (None) is true for the regular wave and false for a random sea."""
        return (not self.is_random) if self.displaced_kinematics is None else self.displaced_kinematics

    @property
    def is_random(self) -> bool:
        return self.spectrum in RANDOM_SPECTRA

    @property
    def characteristic_period(self) -> float:
        """The regular wave's period, or a random sea's peak period."""
        if self.spectrum == "table":
            omega, density = np.array(self.spectrum_table).T
            return 2 * math.pi / omega[np.argmax(density)]
        return self.peak_period if self.is_random else self.wave_period

    @property
    def resolved_gamma(self) -> float:
        from .spectra import default_gamma

        if self.spectrum == "pierson-moskowitz":
            return 1.0
        if self.gamma is not None:
            return self.gamma
        return default_gamma(self.significant_height, self.peak_period)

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
        from . import spectra

        omega = np.asarray(omega, dtype=float)
        if self.spectrum == "jonswap":
            return spectra.jonswap(omega, self.significant_height, self.peak_period, self.resolved_gamma)
        if self.spectrum == "pierson-moskowitz":
            return spectra.pierson_moskowitz(omega, self.significant_height, self.peak_period)
        if self.spectrum == "table":
            table = np.array(self.spectrum_table, dtype=float)
            return spectra.tabulated(omega, table[:, 0], table[:, 1])
        raise ValueError("a regular wave has no spectrum")

    def synthesis(self, duration: float) -> "Synthesis":
        """The components of this random sea for a record of ``duration`` seconds."""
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
        FFT length of at least :meth:`grid_points`, or ``repeat_period`` in grid steps."""
        import scipy.fft

        needed = self.grid_points(duration)
        if self.repeat_period is None:
            return scipy.fft.next_fast_len(needed, real=True)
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
        d_omega = 2 * math.pi / (n_fft * step)
        j = np.arange(1, (n_fft + 1) // 2)  # below the Nyquist frequency
        omega = j * d_omega
        if sea.spectrum == "table":
            table = np.array(sea.spectrum_table)
            inside = (omega >= table[0, 0]) & (omega <= table[-1, 0])
        else:
            peak = 2 * math.pi / sea.peak_period
            inside = (omega >= BAND[0] * peak) & (omega <= BAND[1] * peak)
        j, omega = j[inside], omega[inside]
        density = sea.spectral_density(omega)
        keep = density > 0
        j, omega, density = j[keep], omega[keep], density[keep]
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
        weights = np.asarray(inertia_weight, dtype=float)[:, None]
        force_base = np.sum(weights * 1j * self.omega * base, axis=0)
        force, force_rate = self._series(np.stack([force_base, 1j * self.omega * force_base]), n_samples)
        return (velocity, acceleration), (force, force_rate)
