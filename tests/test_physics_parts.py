"""The physical parts on their own: the assumed hull, tether constants, dispersion, current."""

import math

import numpy as np
import pytest

import tlp_ti
from tlp_ti.physics.sea import GRAVITY, Sea, wave_number


def test_preset_hull_matches_the_paper_data():
    platform = tlp_ti.simiu_carasso_1985()
    rho = 1025.0
    assert platform.added_mass(rho) == pytest.approx(3.6e7, rel=0.01)
    assert rho * platform.displaced_volume == pytest.approx(platform.mass, rel=0.01)
    assert platform.mass == 4.5e7
    assert platform.keel_depth == pytest.approx(35.0)
    xs = sorted({e.x for e in platform.elements})
    assert xs == [-33.5, 33.5]  # columns on the paper's 67 m square
    assert {e.drag_coefficient for e in platform.elements} == {0.6}
    assert {e.inertia_coefficient for e in platform.elements} == {1.8}
    # slicing changes the integration, not the hull
    fine = tlp_ti.simiu_carasso_1985(slices_per_column=20)
    assert fine.displaced_volume == pytest.approx(platform.displaced_volume)
    assert sum(e.area for e in fine.elements) == pytest.approx(sum(e.area for e in platform.elements))


def test_tether_constants_of_the_paper():
    tether = tlp_ti.Tether()
    assert tether.total_mass_per_length(1025.0) == pytest.approx(392.7, abs=0.1)
    assert tether.wave_speed(1025.0) == pytest.approx(159.6, abs=0.1)
    assert tether.drag_constant(1025.0) == pytest.approx(0.5 * 1025 * 1.25 * 0.48)
    assert tether.straight_stiffness() == pytest.approx(16 * 1e7 / 600)


@pytest.mark.parametrize("depth", [10.0, 50.0, 351.0, 600.0, math.inf])
def test_dispersion_relation(depth):
    omega = 2 * math.pi / 15
    k = wave_number(omega, depth)
    tanh = 1.0 if math.isinf(depth) else math.tanh(k * depth)
    assert omega**2 == pytest.approx(GRAVITY * k * tanh, rel=1e-12)
    if math.isinf(depth):
        assert 2 * math.pi / k == pytest.approx(GRAVITY * 15**2 / (2 * math.pi), rel=1e-12)  # 351.2 m


def test_finite_depth_kinematics_approach_deep_water_and_obey_cosh():
    shallow = Sea(water_depth=50.0)
    k = shallow.wave_number
    depths = np.array([0.0, 10.0, 35.0, 50.0])
    expected = np.cosh(k * (50.0 - depths)) / np.sinh(k * 50.0)
    np.testing.assert_allclose(shallow.depth_attenuation(depths), expected, rtol=1e-12)
    deep = Sea()
    np.testing.assert_allclose(Sea(water_depth=5000.0).depth_attenuation(depths), deep.depth_attenuation(depths), rtol=1e-12)
    # u = w a f cos(kx - wt), du/dt = w^2 a f sin(kx - wt)
    t = 3.0
    assert deep.velocity(0.0, 0.0, t) == pytest.approx(deep.angular_frequency * 12.5 * math.cos(-deep.angular_frequency * t))
    assert deep.acceleration(0.0, 0.0, t) == pytest.approx(deep.angular_frequency**2 * 12.5 * math.sin(-deep.angular_frequency * t))


def test_current_profile():
    current = tlp_ti.Current()
    speeds = current.speed([0.0, 17.5, 35.0, 35.1, 100.0], keel_depth=35.0)
    np.testing.assert_allclose(speeds, [1.4, 1.15, 0.9, 0.0, 0.0])
    case = tlp_ti.paper_case()
    assert case.keel_depth == 35.0
