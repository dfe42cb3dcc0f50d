"""Self-checks of the independent tether references in tether_reference.py (no tlp_ti needed):
closed forms against quadrature, the method-of-lines solver against the closed forms."""

import math

import numpy as np
import pytest

import tether_reference as ref

# The paper's tether (Simiu & Carasso 1985), written out here so that nothing comes from tlp_ti.
L, T, M0, D, CA, CD, RHO, KEEL = 600.0, 1.0e7, 300.0, 0.48, 0.5, 1.25, 1025.0, 35.0
C = 0.5 * RHO * CD * D
TETHER = dict(length=L, tension=T, mass_per_length=M0, diameter=D, added_mass_coefficient=CA, water_density=RHO, keel_depth=KEEL)
ZERO = lambda t: 0.0  # noqa: E731


def test_uniform_closed_form_matches_quadrature():
    z = np.linspace(0, L, 41)
    q = C * 1.4**2
    y, slope = ref.static_uniform(z, L, T, q, top=3.0)
    yq, slope_q = ref.static_quadrature(z, L, T, lambda s: q, top=3.0)
    np.testing.assert_allclose(y, yq, rtol=0, atol=1e-12 * np.max(np.abs(y)))
    assert slope == pytest.approx(slope_q, rel=1e-12)
    assert slope == pytest.approx(3.0 / L - q * L / (2 * T), rel=1e-14)
    assert ref.straight_top_slope(L, T, lambda s: q) == pytest.approx(-q * L / (2 * T), rel=1e-12)


@pytest.mark.parametrize(
    "a, b",
    [
        (0.6745, 0.0013),  # 1.5 m/s at the surface to 0.2 m/s at 1000 m, over the tether from 35 m to 635 m
        (1.2, -0.0015),  # decreasing upwards, positive throughout
        (-0.4, 0.002),  # changes sign at z = 200 m
        (0.5, -0.002),  # changes sign at z = 250 m the other way
        (-0.7, -0.0001),  # negative throughout
    ],
)
def test_linear_current_closed_form_matches_quadrature(a, b):
    z = np.linspace(0, L, 61)
    y, slope = ref.static_linear_current(z, L, T, C, a, b, top=2.0)
    kinks = [-a / b] if 0 < -a / b < L else None

    def load(s):
        u = a + b * s
        return C * abs(u) * u

    yq, slope_q = ref.static_quadrature(z, L, T, load, top=2.0, points=kinks)
    scale = np.max(np.abs(y - 2.0 * z / L))
    np.testing.assert_allclose(y, yq, rtol=0, atol=1e-10 * scale)
    assert slope == pytest.approx(slope_q, rel=1e-10, abs=1e-14)


def test_linear_current_coefficients():
    a, b = ref.linear_current_coefficients(1.5, 0.2, 1000.0, KEEL, L)
    speed = ref.table_current([[0, 1.5], [1000, 0.2]])
    for z in (0.0, 123.0, L):
        assert a + b * z == pytest.approx(float(speed(KEEL + L - z)), rel=1e-13)


def mol(**options):
    return ref.method_of_lines(**TETHER, drag_coefficient=options.pop("drag_coefficient", CD), top_motion=ZERO,
                               top_velocity=ZERO, top_acceleration=ZERO, **options)


def test_mol_settles_on_the_uniform_current_bow():
    """Central differences are exact for the quadratic bow; the drag (linearised rate 2 c U / m =
    2.2 s^-1, the slowest overdamped mode decays at 0.39 s^-1) leaves nothing after 80 s."""
    result = mol(current=lambda d: 1.4 + 0 * d, times=[60.0, 80.0], shape_times=[80.0], segments=60)
    y, slope = ref.static_uniform(result.z, L, T, C * 1.4**2)
    np.testing.assert_allclose(result.shapes[0], y, rtol=0, atol=1e-8 * np.max(y))
    np.testing.assert_allclose(result.top_slope, slope, rtol=1e-8)
    np.testing.assert_allclose(result.top_slope_one_sided, slope, rtol=1e-8)


def test_mol_settles_on_the_sheared_current_bow_at_second_order():
    """The sheared bow is a quartic: the grid error is dz^2 / 12 y'''' in the shape (2e-5 of the
    bow at 60 cells) and dz^2 / 6 y''' in the half-cell top slope (1.3e-4 at 60 cells)."""
    speed = ref.table_current([[0, 1.5], [1000, 0.2]])
    a, b = ref.linear_current_coefficients(1.5, 0.2, 1000.0, KEEL, L)
    errors = []
    for segments in (60, 120):
        result = mol(current=speed, times=[80.0], shape_times=[80.0], segments=segments)
        y, slope = ref.static_linear_current(result.z, L, T, C, a, b)
        shape_error = np.max(np.abs(result.shapes[0] - y)) / np.max(np.abs(y))
        slope_error = abs(result.top_slope[0] / slope - 1)
        errors.append((shape_error, slope_error))
    (shape60, slope60), (shape120, slope120) = errors
    assert shape120 < 1e-5 and slope120 < 5e-5, errors
    assert 3.5 < shape60 / shape120 < 4.5, errors
    assert 3.5 < slope60 / slope120 < 4.5, errors


def harmonic():
    return ref.HarmonicWaveResponse.of(length=L, tension=T, mass_per_length=M0, diameter=D, added_mass_coefficient=CA,
                                       water_density=RHO, wave_amplitude=12.5, wave_period=15.0, keel_depth=KEEL)


def test_harmonic_closed_form_solves_its_equation():
    h = harmonic()
    z = np.linspace(0, L, 6001)
    s = h.amplitude_shape(z)
    dz = z[1] - z[0]
    second = (s[:-2] - 2 * s[1:-1] + s[2:]) / dz**2
    load = h.load_top * np.exp(h.wave_number * (z[1:-1] - L))
    residual = T * second + h.mass * h.omega**2 * s[1:-1] + load
    assert np.max(np.abs(residual)) < 1e-5 * np.max(load)
    assert abs(s[0]) < 1e-15 and abs(s[-1]) < 1e-15
    assert h.top_slope_amplitude == pytest.approx((3 * s[-1] - 4 * s[-2] + s[-3]) / (2 * dz), rel=1e-5)


def test_mol_without_drag_follows_the_harmonic_closed_form():
    """Started on the closed-form steady state, four periods; the top slope's error is O(dz^2):
    3e-3 of its amplitude at 60 cells (k dz = 0.18, (k dz)^2 / 12 = 2.7e-3), 6e-4 at 120."""
    h = harmonic()
    t = np.linspace(0, 60, 241)
    errors = []
    for segments in (120, 240):
        result = mol(drag_coefficient=0.0, wave_amplitude=12.5, wave_period=15.0, times=t, segments=segments,
                     initial_displacement=lambda z: h.displacement(z, 0.0), initial_velocity=lambda z: h.velocity(z, 0.0))
        errors.append(np.max(np.abs(result.top_slope - h.top_slope(t))) / abs(h.top_slope_amplitude))
    assert errors[0] < 1.5e-3 and errors[1] < 4e-4, errors
    assert errors[0] / errors[1] > 3.0, errors


def test_set_down_offset_closed_form():
    area = 4 * math.pi * 10.0**2
    force = 9.0e6
    offset, tension = ref.set_down_offset(force, length=L, tension=T, count=16, waterplane_area=area, water_density=RHO)
    assert 16 * tension * offset / L == pytest.approx(force, rel=1e-12)
    s = L - math.sqrt(L**2 - offset**2)
    assert tension == pytest.approx(T + RHO * ref.G * area * s / 16, rel=1e-14)
    assert s == pytest.approx(offset**2 / (2 * L), rel=offset**2 / L**2)
    no_set_down = force * L / (16 * T)
    assert 0.9 * no_set_down < offset < 0.97 * no_set_down  # a few per cent at ~30 m
    small, small_tension = ref.set_down_offset(1.0, length=L, tension=T, count=16, waterplane_area=area, water_density=RHO)
    assert small == pytest.approx(L / (16 * T), rel=1e-9)
