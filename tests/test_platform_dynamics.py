"""Platform-level checks: linear oscillator, static offset under current, quasi-static tethers,
energy conservation of the undamped coupled system."""

import dataclasses
import math

import numpy as np
import pytest

import tlp_ti
from conftest import still_water
from tlp_ti.analysis import harmonic_response


def wave_inertia_force(case, t):
    """Sum of rho Cm V du/dt over the hull at the undisplaced positions (independent of the engine)."""
    rho = case.sea.water_density
    total = np.zeros_like(t)
    for e in case.platform.elements:
        total += rho * e.inertia_coefficient * e.volume * case.sea.acceleration(e.x, e.depth, t)
    return total


def test_straight_model_under_harmonic_force_is_the_linear_oscillator():
    case = still_water(tlp_ti.paper_case(), tether_drag=True)
    case = case.with_values({"sea.wave_height": 25.0, "sea.displaced_kinematics": False})
    ds = tlp_ti.simulate([case], duration=300.0, models=["straight"], history_interval=0.25)
    t = ds.time.values
    omega = case.sea.angular_frequency
    # F(t) = Fc cos(wt) + Fs sin(wt), read off the independent force evaluation
    force = wave_inertia_force(case, t)
    fc, fs = np.linalg.lstsq(np.stack([np.cos(omega * t), np.sin(omega * t)], 1), force, rcond=None)[0]
    assert np.max(np.abs(force - (fc * np.cos(omega * t) + fs * np.sin(omega * t)))) < 1e-6 * np.max(np.abs(force))
    mass = case.platform.mass + case.platform_added_mass
    stiffness = case.tether.straight_stiffness()
    natural = math.sqrt(stiffness / mass)
    denominator = stiffness - mass * omega**2
    exact = (fc * (np.cos(omega * t) - np.cos(natural * t)) + fs * (np.sin(omega * t) - omega / natural * np.sin(natural * t))) / denominator
    surge = ds.surge.sel(case=0, model="straight").values
    assert np.max(np.abs(surge - exact)) < 5e-4 * np.max(np.abs(exact))
    np.testing.assert_allclose(ds.hydrodynamic_force.sel(case=0, model="straight").values, force, rtol=0, atol=1e-9 * np.max(np.abs(force)))


@pytest.mark.parametrize("model", ["curved", "straight"])
def test_steady_current_settles_at_the_static_offset(model):
    case = tlp_ti.paper_case(**{"sea.wave_height": 0.0, "solver.nodes": 30})
    rho = case.sea.water_density
    drag = sum(
        0.5 * rho * e.drag_coefficient * e.area * float(case.current.speed(e.depth, case.keel_depth)) ** 2
        for e in case.platform.elements
    )
    offset = drag / case.tether.straight_stiffness()
    ds = tlp_ti.simulate([case], duration=1500.0, models=[model], history_interval=1.0)
    settled = ds.sel(case=0, model=model, time=slice(1300, 1500))
    assert float(settled.surge.mean()) == pytest.approx(offset, rel=0.005)
    assert float(np.ptp(settled.surge.values)) < 0.005 * offset
    assert float(settled.top_slope.mean()) == pytest.approx(offset / case.tether.length, rel=0.005)
    assert float(settled.restoring_force.mean()) == pytest.approx(drag, rel=0.005)


@pytest.mark.parametrize("period", [100.0, 200.0])
def test_slow_prescribed_motion_keeps_tethers_straight(period):
    case = tlp_ti.paper_case(
        **{"motion.amplitude": 8.0, "motion.period": period, "motion.ramp_duration": period, "solver.nodes": 30}
    )
    ds = tlp_ti.simulate([case], duration=4 * period, models=["prescribed"], history_interval=1.0)
    response = harmonic_response(ds, period, window=(2 * period, 4 * period))
    amplification = float(response.amplification.sel(case=0, model="prescribed"))
    assert amplification == pytest.approx(1.0, abs=0.05)


def test_undamped_coupled_system_conserves_energy():
    case = still_water(tlp_ti.paper_case(**{"solver.nodes": 30, "initial.surge": 10.0}))
    period = 2 * math.pi * math.sqrt((case.platform.mass + case.platform_added_mass) / case.tether.straight_stiffness())
    ds = tlp_ti.simulate([case], duration=20 * period, models=["curved", "straight"], history_interval=0.5)
    for model in ("curved", "straight"):
        energy = ds.mechanical_energy.sel(case=0, model=model).values
        initial = 0.5 * case.tether.straight_stiffness() * 10.0**2
        assert energy[0] == pytest.approx(initial, rel=1e-3)
        drift = np.max(np.abs(energy - energy[0])) / energy[0]
        assert drift < 0.005
        assert drift < 1e-4  # what the scheme actually does (8e-6 when written)
    # it really oscillated: the surge went through zero about 40 times
    surge = ds.surge.sel(case=0, model="curved").values
    crossings = np.count_nonzero(np.diff(np.sign(surge)) != 0)
    assert 36 <= crossings <= 44


def test_tether_drag_only_removes_energy():
    case = still_water(tlp_ti.paper_case(**{"solver.nodes": 30, "initial.surge": 10.0}), tether_drag=True)
    ds = tlp_ti.simulate([case], duration=600.0, models=["curved"], history_interval=0.5)
    energy = ds.mechanical_energy.sel(case=0, model="curved").values
    # leapfrog energy carries an O(dt^2) wobble; beyond it the energy must only go down
    assert np.all(np.diff(energy) < 1e-6 * energy[0])
    assert energy[-1] < 0.99 * energy[0]
