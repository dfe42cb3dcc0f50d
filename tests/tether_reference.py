"""Independent reference solutions for a loaded taut tether (numpy / scipy only, no tlp_ti).

The tether is a taut string of length ``L`` (anchor at z = 0, top at z = L), tension ``T``,
mass per metre ``m = m0 + ma`` (structure plus added mass ``ma = Ca rho pi D^2 / 4``):

    m y_tt = T y_zz + f(z, t),        y(0, t) = 0,   y(L, t) = Y(t),

with the hydrodynamic load per metre

    f = c |U(d) + u - y_t| (U(d) + u - y_t) + (1 + Ca) rho pi D^2 / 4 * du/dt,   c = rho Cd D / 2,

``U(d)`` the current at the node's depth ``d(z) = h + L - z`` (``h`` the keel depth the tether
hangs from), ``u`` and ``du/dt`` the Airy wave kinematics there. Sections:

a. static shapes under a distributed load (closed forms and quadrature),
b. the steady harmonic response of the drag-free string to a deep-water wave's inertia load,
c. a method-of-lines solver of the full nonlinear PDE for a prescribed top motion,
d. the static offset of the platform with set-down.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy import integrate, optimize

G = 9.80665


# ---------------------------------------------------------------------------------------------
# a. Static shapes
# ---------------------------------------------------------------------------------------------
def static_uniform(z, length, tension, load, top=0.0):
    """Both ends fixed (y(0) = 0, y(L) = Y), uniform load q:  T y'' = -q, so

        y(z) = q z (L - z) / (2 T) + Y z / L,     y'(L) = Y / L - q L / (2 T).

    Returns (y(z), y'(L))."""
    z = np.asarray(z, dtype=float)
    y = load * z * (length - z) / (2 * tension) + top * z / length
    return y, top / length - load * length / (2 * tension)


def linear_current_coefficients(surface_speed, speed_at_depth, profile_depth, keel_depth, length):
    """U(z) = a + b z over the tether for a current linear in depth, U(d) = Us + (Ud - Us) d / Dp
    (valid where d <= Dp), with d = h + L - z:  a = Us + (Ud - Us)(h + L) / Dp,  b = -(Ud - Us) / Dp."""
    slope = (speed_at_depth - surface_speed) / profile_depth
    return surface_speed + slope * (keel_depth + length), -slope


def static_linear_current(z, length, tension, drag_constant, a, b, top=0.0):
    """Both ends fixed under the drag of a current linear in height, U(z) = a + b z:
    q = c U |U|, T y'' = -q.

    With u = a + b z and the double antiderivative of u |u| (b != 0)

        G(z) = u^3 |u| / (12 b^2)          (G'' = u |u|, valid through a change of sign of u),

    y(z) = Y z / L - (c / T) [G(z) - G(0) - (G(L) - G(0)) z / L] and
    y'(L) = Y / L - (c / T) [G'(L) - (G(L) - G(0)) / L],  G'(z) = u^2 |u| / (3 b).
    Where U keeps one sign s it is the polynomial (used then, no cancellation as b -> 0)

        P(z) = a^2 z^2 / 2 + a b z^3 / 3 + b^2 z^4 / 12,   G - G(0) - G'(0) z = s P,

    y(z) = Y z / L - s (c / T) [P(z) - P(L) z / L],  y'(L) = Y / L - s (c / T) [P'(L) - P(L) / L],
    P'(z) = a^2 z + a b z^2 + b^2 z^3 / 3.

    Returns (y(z), y'(L))."""
    z = np.asarray(z, dtype=float)
    k = drag_constant / tension
    u0, u1 = a, a + b * length
    if u0 * u1 >= 0:  # one sign (or zero at an end) over the whole tether
        s = 1.0 if (u0 + u1) >= 0 else -1.0

        def p(x):
            return a * a * x**2 / 2 + a * b * x**3 / 3 + b * b * x**4 / 12

        def dp(x):
            return a * a * x + a * b * x**2 + b * b * x**3 / 3

        y = top * z / length - s * k * (p(z) - p(length) * z / length)
        slope = top / length - s * k * (dp(length) - p(length) / length)
        return y, slope

    def g(x):
        u = a + b * x
        return u**3 * np.abs(u) / (12 * b * b)

    def dg(x):
        u = a + b * x
        return u * u * np.abs(u) / (3 * b)

    y = top * z / length - k * (g(z) - g(0.0) - (g(length) - g(0.0)) * z / length)
    slope = top / length - k * (dg(length) - (g(length) - g(0.0)) / length)
    return y, slope


def static_quadrature(z, length, tension, load: Callable, top=0.0, points=None):
    """Both ends fixed, any load q(z) (a function of the height), by quadrature of the Green's
    function of T y'' = -q:

        y(z) = Y z / L + (1 / T) [ (z / L) int_0^L (L - s) q ds - int_0^z (z - s) q ds ],
        y'(L) = Y / L - (1 / (T L)) int_0^L s q(s) ds.

    ``points``: heights where q has kinks (profile breakpoints), handed to scipy's quad.
    Returns (y(z), y'(L))."""
    z = np.atleast_1d(np.asarray(z, dtype=float))
    options = dict(epsabs=0.0, epsrel=1e-12, limit=200)

    def quad(function, lo, hi):
        inner = None if points is None else [p for p in points if lo < p < hi]
        return integrate.quad(function, lo, hi, points=inner or None, **options)[0]

    whole = quad(lambda s: (length - s) * load(s), 0.0, length)
    y = np.array([top * x / length + (x / length * whole - quad(lambda s, x=x: (x - s) * load(s), 0.0, x)) / tension for x in z])
    slope = top / length - quad(lambda s: s * load(s), 0.0, length) / (tension * length)
    return y, slope


def straight_top_slope(length, tension, load: Callable, top=0.0, points=None):
    """The straight model's quasi-static top slope, Y / L - (1 / (T L)) int_0^L q(z) z dz: the
    curved tether's static top slope for the same load (see :func:`static_quadrature`)."""
    return static_quadrature([length], length, tension, load, top=top, points=points)[1]


# ---------------------------------------------------------------------------------------------
# b. Harmonic wave load on the drag-free string
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class HarmonicWaveResponse:
    """Steady response of m y_tt = T y_zz + p, y(0) = y(L) = 0, to the inertia load of a regular
    deep-water wave of amplitude ``a`` (frequency w, wave number k = w^2 / g) with the platform at
    x = 0:

        p(z, t) = P(z) sin(-w t),   P(z) = (1 + Ca) rho pi D^2 / 4 * w^2 a exp(-k d(z)),
        d(z) = h + L - z,  so P(z) = P0 exp(k (z - L)),  P0 = (1 + Ca) rho pi D^2/4 w^2 a exp(-k h).

    With y = S(z) sin(-w t):  T S'' + m w^2 S = -P(z), S(0) = S(L) = 0, solved by
    S = A exp(k (z - L)) + B sin(kappa z) + C cos(kappa z),  kappa = w sqrt(m / T):

        A = -P0 / (T k^2 + m w^2),
        C = -A exp(-k L),
        B = -(A + C cos(kappa L)) / sin(kappa L)       (sin(kappa L) != 0: off the string's resonances),

    so  y(z, t) = -S(z) sin(w t),  y_t(z, t) = -w S(z) cos(w t),
    and the top slope y_z(L, t) = -S'(L) sin(w t),  S'(L) = k A + kappa (B cos(kappa L) - C sin(kappa L)).
    """

    length: float
    tension: float
    mass: float  # m0 + ma per metre
    load_top: float  # P0 = P(L), N/m per unit sin(-w t)
    omega: float
    wave_number: float

    @classmethod
    def of(cls, *, length, tension, mass_per_length, diameter, added_mass_coefficient, water_density, wave_amplitude,
           wave_period, keel_depth):
        omega = 2 * math.pi / wave_period
        k = omega**2 / G
        area = math.pi * diameter**2 / 4
        mass = mass_per_length + added_mass_coefficient * water_density * area
        load_top = (1 + added_mass_coefficient) * water_density * area * omega**2 * wave_amplitude * math.exp(-k * keel_depth)
        return cls(length, tension, mass, load_top, omega, k)

    @property
    def kappa(self):
        return self.omega * math.sqrt(self.mass / self.tension)

    @property
    def coefficients(self):
        k, kl = self.wave_number, self.kappa * self.length
        a = -self.load_top / (self.tension * k * k + self.mass * self.omega**2)
        c = -a * math.exp(-k * self.length)
        b = -(a + c * math.cos(kl)) / math.sin(kl)
        return a, b, c

    def load(self, z, t):
        return self.load_top * np.exp(self.wave_number * (np.asarray(z) - self.length)) * np.sin(-self.omega * np.asarray(t))

    def amplitude_shape(self, z):
        """S(z)."""
        a, b, c = self.coefficients
        z = np.asarray(z, dtype=float)
        return a * np.exp(self.wave_number * (z - self.length)) + b * np.sin(self.kappa * z) + c * np.cos(self.kappa * z)

    def displacement(self, z, t):
        return -math.sin(self.omega * t) * self.amplitude_shape(z)

    def velocity(self, z, t):
        return -self.omega * math.cos(self.omega * t) * self.amplitude_shape(z)

    @property
    def top_slope_amplitude(self):
        """S'(L): the top slope is -S'(L) sin(w t)."""
        a, b, c = self.coefficients
        kl = self.kappa * self.length
        return self.wave_number * a + self.kappa * (b * math.cos(kl) - c * math.sin(kl))

    def top_slope(self, t):
        return -self.top_slope_amplitude * np.sin(self.omega * np.asarray(t, dtype=float))


# ---------------------------------------------------------------------------------------------
# c. Method of lines
# ---------------------------------------------------------------------------------------------
@dataclass
class MolResult:
    t: np.ndarray
    top_slope: np.ndarray  # half-cell force balance, second order
    top_slope_one_sided: np.ndarray  # (3 Y - 4 y_{N-1} + y_{N-2}) / (2 dz), second order
    z: np.ndarray
    shapes: np.ndarray  # (len(shape_times), N + 1)
    shape_times: np.ndarray


def method_of_lines(
    *,
    length,
    tension,
    mass_per_length,
    diameter,
    added_mass_coefficient,
    drag_coefficient,
    water_density,
    keel_depth,
    top_motion: Callable,
    top_velocity: Callable,
    top_acceleration: Callable,
    current: Callable | None = None,
    wave_amplitude=0.0,
    wave_period=15.0,
    wave_cutoff=0.0,
    wave_ramp_duration=0.0,
    times,
    shape_times=(),
    segments=240,
    initial_displacement: Callable | None = None,
    initial_velocity: Callable | None = None,
    rtol=1e-9,
    atol=1e-11,
    method="DOP853",
):
    """Integrate m y_tt = T y_zz + f(z, t, y_t) on its own grid of ``segments`` cells (second-order
    central differences, the interior nodes' (y, y_t) as the state) with scipy's solve_ivp.

    ``top_motion(t)``, ``top_velocity(t)``, ``top_acceleration(t)``: Y, Y', Y'' of the prescribed
    top. ``current(depth)``: U(d) (vectorised), None for none. Regular deep-water wave of amplitude
    ``wave_amplitude``: u = w a exp(-k d) cos(k Y(t) - w t), du/dt = w^2 a exp(-k d) sin(k Y(t) - w t)
    (evaluated at the platform position), only at nodes where exp(-k d) >= wave_cutoff exp(-k h),
    both times the smooth ramp (1 - cos(pi t / t_w)) / 2 for t < t_w = ``wave_ramp_duration``.
    Starts from ``initial_displacement(z)`` / ``initial_velocity(z)`` (default: straight from the
    anchor to Y(0), moving as z Y'(0) / L).

    The top slope y_z(L, t) comes from the last half cell's force balance,
    (Y - y_{N-1}) / dz + dz / (2 T) (m Y'' - f(L, t, Y')), and from the one-sided difference
    (3 Y - 4 y_{N-1} + y_{N-2}) / (2 dz); both are O(dz^2)."""
    n = int(segments)
    dz = length / n
    z = np.linspace(0.0, length, n + 1)
    zi = z[1:-1]
    depth = keel_depth + length - z
    area = math.pi * diameter**2 / 4
    mass = mass_per_length + added_mass_coefficient * water_density * area
    c = 0.5 * water_density * drag_coefficient * diameter
    inertia = (1 + added_mass_coefficient) * water_density * area
    current_speed = np.zeros(n + 1) if current is None else np.asarray(current(depth), dtype=float) * np.ones(n + 1)
    omega = 2 * math.pi / wave_period
    k = omega**2 / G
    attenuation = np.exp(-k * depth)
    attenuation = np.where(attenuation >= wave_cutoff * math.exp(-k * keel_depth), attenuation, 0.0)
    waves = wave_amplitude != 0.0

    def load(t, velocity, index):
        relative = current_speed[index] - velocity
        extra = 0.0
        if waves:
            phase = k * top_motion(t) - omega * t
            ramp = 1.0 if t >= wave_ramp_duration else 0.5 * (1 - math.cos(math.pi * t / wave_ramp_duration))
            amplitude = ramp * wave_amplitude
            relative = relative + omega * amplitude * attenuation[index] * math.cos(phase)
            extra = inertia * omega**2 * amplitude * attenuation[index] * math.sin(phase)
        return c * np.abs(relative) * relative + extra

    interior = slice(1, n)
    m = n - 1

    def rhs(t, state):
        y = state[:m]
        v = state[m:]
        top = top_motion(t)
        full = np.empty(n + 1)
        full[0] = 0.0
        full[1:-1] = y
        full[-1] = top
        curvature = (full[:-2] - 2 * full[1:-1] + full[2:]) / dz**2
        acceleration = (tension * curvature + load(t, v, interior)) / mass
        return np.concatenate([v, acceleration])

    y0 = initial_displacement(zi) if initial_displacement is not None else top_motion(0.0) * zi / length
    v0 = initial_velocity(zi) if initial_velocity is not None else top_velocity(0.0) * zi / length
    state0 = np.concatenate([np.asarray(y0, float) * np.ones(m), np.asarray(v0, float) * np.ones(m)])
    times = np.asarray(times, dtype=float)
    shape_times = np.asarray(shape_times, dtype=float)
    evaluation = np.unique(np.concatenate([times, shape_times]))
    solution = integrate.solve_ivp(rhs, (0.0, float(evaluation[-1])), state0, method=method, t_eval=evaluation,
                                   rtol=rtol, atol=atol)
    if not solution.success:
        raise RuntimeError(solution.message)

    def full_shape(column, t):
        return np.concatenate([[0.0], solution.y[:m, column], [top_motion(t)]])

    slopes, one_sided = [], []
    lookup = {}
    for column, t in enumerate(solution.t):
        shape = full_shape(column, t)
        lookup[t] = shape
        top_load = load(t, np.array([top_velocity(t)]), np.array([n]))[0]
        slopes.append((shape[-1] - shape[-2]) / dz + 0.5 * dz / tension * (mass * top_acceleration(t) - top_load))
        one_sided.append((3 * shape[-1] - 4 * shape[-2] + shape[-3]) / (2 * dz))
    slopes, one_sided = np.array(slopes), np.array(one_sided)
    pick = np.searchsorted(solution.t, times)
    shapes = np.array([lookup[solution.t[np.searchsorted(solution.t, s)]] for s in shape_times]) if len(shape_times) else np.zeros((0, n + 1))
    return MolResult(times, slopes[pick], one_sided[pick], z, shapes, shape_times)


def prescribed_motion(mean_offset, amplitude, period, ramp_duration):
    """Y, Y', Y'' of Y(t) = Y0 + a r(t) sin(w t), r = (1 - cos(pi t / tr)) / 2 for t < tr, 1 after."""
    w = 2 * math.pi / period

    def ramp(t):
        if ramp_duration == 0 or t >= ramp_duration:
            return 1.0, 0.0, 0.0
        p = math.pi / ramp_duration
        return 0.5 * (1 - math.cos(p * t)), 0.5 * p * math.sin(p * t), 0.5 * p * p * math.cos(p * t)

    def motion(t):
        r, _, _ = ramp(t)
        return mean_offset + amplitude * r * math.sin(w * t)

    def velocity(t):
        r, dr, _ = ramp(t)
        return amplitude * (dr * math.sin(w * t) + r * w * math.cos(w * t))

    def acceleration(t):
        r, dr, ddr = ramp(t)
        return amplitude * (ddr * math.sin(w * t) + 2 * dr * w * math.cos(w * t) - r * w * w * math.sin(w * t))

    return motion, velocity, acceleration


def table_current(profile):
    """U(d) of a table [[depth, speed], ...]: linear in between, the first speed above the first
    depth, the last speed below the last depth."""
    table = np.asarray(profile, dtype=float)

    def speed(depth):
        return np.interp(depth, table[:, 0], table[:, 1])

    return speed


def harmonic_fit(t, values, period):
    """Mean and first-harmonic amplitude of ``values`` by least squares on [1, cos, sin]."""
    w = 2 * math.pi / period
    basis = np.stack([np.ones_like(t), np.cos(w * t), np.sin(w * t)], axis=1)
    mean, a, b = np.linalg.lstsq(basis, values, rcond=None)[0]
    return mean, math.hypot(a, b)


# ---------------------------------------------------------------------------------------------
# d. Set-down
# ---------------------------------------------------------------------------------------------
def set_down(offset, length):
    """s = L - sqrt(L^2 - Y^2): the top moves on a circle of radius L about the anchor (the chord)."""
    return length - math.sqrt(length**2 - offset**2)


def set_down_tension(offset, *, length, tension, count, waterplane_area, water_density):
    """T(Y) = T0 + rho g A_wp s(Y) / n, uniform along the tether."""
    return tension + water_density * G * waterplane_area * set_down(offset, length) / count


def set_down_offset(force, *, length, tension, count, waterplane_area, water_density):
    """The static offset Y of a platform held by n straight tethers against a steady horizontal
    force F, with set-down: the root of n T(Y) Y / L = F, T(Y) = T0 + rho g A_wp s(Y) / n
    (in [0, F L / (n T0)], the offset without set-down, since T(Y) >= T0).
    Returns (Y, T(Y))."""

    def tension_at(y):
        return set_down_tension(y, length=length, tension=tension, count=count, waterplane_area=waterplane_area,
                                water_density=water_density)

    upper = force * length / (count * tension)
    if upper >= length:
        raise ValueError("the force pulls the tethers past horizontal")
    root = optimize.brentq(lambda y: count * tension_at(y) * y / length - force, 0.0, upper, xtol=1e-14, rtol=1e-15)
    return root, tension_at(root)
