"""Tether with drag off under a prescribed harmonic top motion against the standing-wave solution
y(z, t) = a sin(kz) / sin(kL) sin(wt), k = w / c, whose top slope is a k cot(kL) sin(wt)."""

import math

import numpy as np
import pytest

import tlp_ti
from tlp_ti.analysis import harmonic_fit

AMPLITUDE = 1.0


def string_case(k_l: float, nodes: int = 60):
    base = tlp_ti.paper_case(**{"tether.drag_coefficient": 0.0, "solver.nodes": nodes})
    length = base.tether.length
    speed = base.tether.wave_speed(base.sea.water_density)
    k = k_l / length
    omega = k * speed
    case = base.with_values(
        {
            "motion.amplitude": AMPLITUDE,
            "motion.mean_offset": 0.0,
            "motion.period": 2 * math.pi / omega,
            "motion.ramp_duration": 0.0,
            # Start on the standing wave itself: at t = 0 it is undisplaced and moving.
            "initial.tether_velocity": lambda z: AMPLITUDE * omega * np.sin(k * z) / math.sin(k_l),
        }
    )
    return case, k, omega


@pytest.mark.parametrize("k_l", [1.4, 0.8, 2.2])
def test_top_slope_amplitude_matches_standing_wave(k_l):
    case, k, omega = string_case(k_l)
    period = 2 * math.pi / omega
    ds = tlp_ti.simulate([case], duration=6 * period, models=["prescribed"], history_interval=period / 64)
    t = ds.time.values
    slope = ds.top_slope.sel(case=0, model="prescribed").values
    _, amplitude, phase = harmonic_fit(t, slope, 1.0 / period)
    expected = AMPLITUDE * k / math.tan(k_l)
    assert amplitude == pytest.approx(abs(expected), rel=0.01)
    # sin(wt) is cos(wt - pi/2): in phase with the motion below kL = pi/2, opposite above.
    expected_phase = math.pi / 2 if expected > 0 else -math.pi / 2
    assert abs(np.angle(np.exp(1j * (phase - expected_phase)))) < 0.01
    # and along the whole record, not only in the fit
    analytic = expected * np.sin(omega * t)
    assert np.max(np.abs(slope - analytic)) < 0.01 * abs(expected)


def test_near_quarter_wave_the_dynamic_slope_almost_vanishes():
    """kL = 1.55, next to pi/2: the top slope amplitude is a few percent of the straight value."""
    case, k, omega = string_case(1.55)
    period = 2 * math.pi / omega
    ds = tlp_ti.simulate([case], duration=6 * period, models=["prescribed"], history_interval=period / 64)
    _, amplitude, _ = harmonic_fit(ds.time.values, ds.top_slope.sel(case=0, model="prescribed").values, 1 / period)
    expected = AMPLITUDE * k / math.tan(1.55)
    assert amplitude == pytest.approx(expected, rel=0.01)
    assert amplitude < 0.05 * AMPLITUDE / case.tether.length
