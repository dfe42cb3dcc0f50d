"""Seas of listed components (sea.spectrum = "components"): one component is the regular wave,
in the synthesis and in a coupled run; a bichromatic sea's Newman slow drift in the time domain
is the closed form of tlp_ti.physics.drift.bichromatic_force, its mean sum a^2 D; a case gives
the same results alone and in a batch; bad components are refused by name."""

import math
from pathlib import Path

import numpy as np
import pytest

import tlp_ti
from conftest import still_water
from tlp_ti.cli import parse_overrides
from tlp_ti.campaigns.config import parse_campaign
from tlp_ti.errors import ParameterError
from tlp_ti.physics import drift
from tlp_ti.physics.sea import COMPONENT_GRID_STEPS, MAX_COMPONENT_REPEAT_POINTS, BreakingError, Sea

BICHROMATIC = [[12.0, 6.0, 30.0], [13.0, 5.0, -45.0]]
DATA = Path(__file__).resolve().parent / "data"


def closed_form(rows, table, t):
    (t1, h1, p1), (t2, h2, p2) = rows
    return drift.bichromatic_force(h1 / 2, 2 * math.pi / t1, math.radians(p1), h2 / 2, 2 * math.pi / t2, math.radians(p2), table, t)


# The synthesis ---------------------------------------------------------------------------------


def test_one_component_of_phase_zero_is_the_regular_wave_in_the_synthesis():
    regular = Sea(wave_height=10.0, wave_period=15.0, water_depth=450.0)
    listed = Sea(spectrum="components", components=[[15.0, 10.0, 0.0]], water_depth=450.0)
    synthesis = listed.synthesis(600.0)
    assert synthesis.omega.tolist() == pytest.approx([regular.angular_frequency], rel=1e-15)
    assert synthesis.wave_number.tolist() == pytest.approx([regular.wave_number], rel=1e-14)
    n = 1202
    t = np.arange(n) * listed.wave_grid_step
    elevation, rate = synthesis.elevation(n, x=20.0)
    k, w, a = regular.wave_number, regular.angular_frequency, regular.amplitude
    np.testing.assert_allclose(elevation, a * np.cos(k * 20.0 - w * t), rtol=0, atol=1e-12 * a)
    np.testing.assert_allclose(rate, a * w * np.sin(k * 20.0 - w * t), rtol=0, atol=1e-12 * a * w)
    x, depth = np.array([-33.5, 33.5, 0.0]), np.array([3.5, 17.5, 31.5])
    velocity, acceleration = synthesis.kinematics(x, depth, n)
    scale = w * a
    np.testing.assert_allclose(velocity, regular.velocity(x[:, None], depth[:, None], t), rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(acceleration, regular.acceleration(x[:, None], depth[:, None], t), rtol=0, atol=1e-12 * scale * w)


def test_the_phase_is_that_of_cos_kx_minus_wt_plus_phi_and_the_grid_holds_every_component():
    sea = Sea(spectrum="components", components=BICHROMATIC)
    # 12 s and 13 s are 24 and 26 grid steps of 0.5 s: together they repeat after 312 steps, 156 s
    assert sea.component_repeat_points == 312
    duration = 600.0
    synthesis = sea.synthesis(duration)
    assert synthesis.n_fft == 1248 and synthesis.n_fft * sea.wave_grid_step == 4 * 156.0
    n = synthesis.n_fft
    t = np.arange(n) * sea.wave_grid_step
    expected = sum(h / 2 * np.cos(-2 * math.pi / period * t + math.radians(phase)) for period, h, phase in BICHROMATIC)
    np.testing.assert_allclose(synthesis.elevation(n)[0], expected, rtol=0, atol=1e-12)
    assert synthesis.variance == pytest.approx(sea.spectral_variance, rel=1e-14)
    assert sea.spectral_variance == pytest.approx((3.0**2 + 2.5**2) / 2, rel=1e-15)
    # a repeat period given must be a multiple of 156 s; one that is, is taken
    assert Sea(spectrum="components", components=BICHROMATIC, repeat_period=1092.0).fft_length(duration) == 2184
    with pytest.raises(ParameterError, match=r"multiple of 156 s \(e.g. 1092 s\)") as error:
        Sea(spectrum="components", components=BICHROMATIC, repeat_period=1000.0)
    assert error.value.key == "sea.repeat_period"
    # periods given to a tenth of a second fit too: 12.3 s and 13.7 s are 123/5 and 137/5 steps
    tenths = Sea(spectrum="components", components=[[12.3, 2.0, 0.0], [13.7, 2.0, 0.0]])
    assert tenths.component_repeat_points == 123 * 137
    n_fft = tenths.fft_length(600.0)
    assert n_fft == 123 * 137
    # each a whole number of periods in the repetition period
    assert (tenths.component_indices(n_fft) * np.array([12.3, 13.7])).tolist() == pytest.approx([n_fft * 0.5] * 2, rel=1e-15)


# Coupled runs ----------------------------------------------------------------------------------


def harmonic(series, t, period):
    """Amplitude and phase of the harmonic of ``period`` in ``series`` (least squares with a mean)."""
    w = 2 * math.pi / period
    design = np.column_stack([np.ones_like(t), np.cos(w * t), np.sin(w * t)])
    _, c, s = np.linalg.lstsq(design, series, rcond=None)[0]
    return math.hypot(c, s), math.atan2(s, c)


def test_one_listed_component_gives_the_regular_wave_run():
    """The regular wave's kinematics are closed forms in the kernels, the component's are read
    from the wave table by cubic Hermite interpolation, off by at most (w h)^4 / 384 = 5.0e-6 of
    their amplitude at 15 s and h = 0.5 s: the responses may differ by a few times that."""
    base = tlp_ti.paper_case(**{"solver.nodes": 20})
    regular = base.with_values({"sea.wave_height": 10.0, "sea.wave_period": 15.0, "sea.displaced_kinematics": False})
    listed = base.with_values({"sea.spectrum": "components", "sea.components": [[15.0, 10.0, 0.0]]})
    ds = tlp_ti.simulate([regular, listed], duration=330.0, models=["curved", "straight"], history_interval=0.5)
    bound = (2 * math.pi / 15.0 * 0.5) ** 4 / 384
    assert bound == pytest.approx(5.0e-6, rel=0.01)
    for name in ("surge", "restoring_force", "top_slope", "hydrodynamic_force"):
        a, b = ds[name].sel(case=0).values, ds[name].sel(case=1).values
        assert np.max(np.abs(a - b)) <= 4 * bound * np.max(np.abs(a)), name
    window = ds.sel(time=slice(180.0, 330.0))
    t = window.time.values
    for model in ("curved", "straight"):
        amplitude, phase = harmonic(window.surge.sel(case=0, model=model).values, t, 15.0)
        other_amplitude, other_phase = harmonic(window.surge.sel(case=1, model=model).values, t, 15.0)
        assert other_amplitude == pytest.approx(amplitude, rel=4 * bound)
        assert abs(other_phase - phase) < 4 * bound
    assert ds.sea_components.values.tolist() == ["", "15 s 10 m 0 deg"]
    assert ds.sea_peak_period.values[1] == 15.0 and ds.sea_significant_height.values[1] == pytest.approx(10.0 * math.sqrt(2), rel=1e-15)
    assert math.isnan(ds.sea_gamma.values[1])


@pytest.fixture(scope="module")
def bichromatic_runs():
    """A bichromatic sea on the paper platform with Newman's drift from its packaged table, in
    still water without drag (the hydrodynamic force is then the wave inertia, plus the drift);
    the same without drift, a JONSWAP sea and a regular wave in one batch, and the drifting case
    alone."""
    calm = still_water(tlp_ti.paper_case(**{"solver.nodes": 10}))
    plain = calm.with_values({"sea.spectrum": "components", "sea.components": BICHROMATIC})
    newman = plain.with_values({"platform.drift": "newman"})
    mean = plain.with_values({"platform.drift": "mean"})
    others = [
        tlp_ti.paper_case(**{"solver.nodes": 10, "sea.spectrum": "jonswap", "sea.significant_height": 4.0, "sea.peak_period": 10.0}),
        tlp_ti.paper_case(**{"solver.nodes": 10}),
    ]
    settings = {"duration": 624.0, "models": ["curved", "straight"], "history_interval": 0.5}
    batch = tlp_ti.simulate([newman, plain, mean, *others], **settings)
    alone = tlp_ti.simulate([newman], **settings)
    return newman, batch, alone


def test_newman_drift_of_a_bichromatic_sea_is_the_closed_form(bichromatic_runs):
    case, ds, _ = bichromatic_runs
    table = case.platform.drift_table
    assert "simiu-carasso-1985" in table.source
    t = ds.time.values
    exact = closed_form(BICHROMATIC, table, t)
    scale = np.max(np.abs(exact))
    # the slow part swings by 2 a1 a2 (D1 + D2) / 2 about the mean: a real test of the difference term
    assert np.ptp(exact) > 0.5 * scale
    # drift_force, the Hermite interpolant of the wave table's drift series at the output times
    error = np.max(np.abs(ds.drift_force.sel(case=0).values - exact)) / scale
    assert error < 1e-9
    # and what the kernels add to the hull's force: the difference with the drift-free run
    for model in ("curved", "straight"):
        added = (ds.hydrodynamic_force.sel(case=0, model=model) - ds.hydrodynamic_force.sel(case=1, model=model)).values
        assert np.max(np.abs(added - exact)) / scale < 1e-9, model
    # the drift pushes the platform downstream
    assert float((ds.surge.sel(case=0) - ds.surge.sel(case=1)).mean()) > 0.0


def test_newman_drift_in_finite_depth_from_a_drift_file_is_the_closed_form_after_the_ramp():
    """450 m of water (the ISSC TLP's), the ISSC TLP's drift table of tests/data read from its
    NetCDF, a wave ramp of 100 s: the drift fades in with the ramp and is the closed form once
    it is done."""
    rows = [[14.0, 8.0, 0.0], [15.5, 6.0, 120.0]]
    case = tlp_ti.paper_case(
        **{
            "solver.nodes": 10, "sea.water_depth": 450.0, "sea.spectrum": "components", "sea.components": rows,
            "sea.ramp_duration": 100.0, "platform.drift": "newman", "platform.drift_file": str(DATA / "drift_issc-tlp.nc"),
        }
    )
    assert case.platform.drift_table.source.endswith("drift_issc-tlp.nc")
    assert case.sea.component_repeat_points == 868  # 28 and 31 grid steps: 434 s
    ds = tlp_ti.simulate([case], duration=500.0, models=["curved", "straight"], history_interval=0.5)
    t = ds.time.values
    exact = closed_form(rows, case.platform.drift_table, t)
    force = ds.drift_force.sel(case=0).values
    after = t >= 100.0
    assert np.max(np.abs(force[after] - exact[after])) < 1e-9 * np.max(np.abs(exact))
    np.testing.assert_allclose(force[~after], case.sea.ramp(t[~after]) * exact[~after], rtol=1e-9)
    assert force[0] == 0.0


def test_the_mean_drift_of_a_bichromatic_sea_is_the_sum_of_a2_d(bichromatic_runs):
    case, ds, _ = bichromatic_runs
    table = case.platform.drift_table
    (t1, h1, _), (t2, h2, _) = BICHROMATIC
    expected = (h1 / 2) ** 2 * table(2 * math.pi / t1) + (h2 / 2) ** 2 * table(2 * math.pi / t2)
    assert drift.mean_drift(case.sea.synthesis(624.0), table) == pytest.approx(expected, rel=1e-14)
    # the slow drift's time average over whole difference periods (156 s, 312 samples)
    force = ds.drift_force.sel(case=0).values
    assert np.mean(force[: 4 * 312]) == pytest.approx(expected, rel=1e-12)
    # platform.drift = "mean" applies that mean as a constant
    np.testing.assert_allclose(ds.drift_force.sel(case=2).values, expected, rtol=1e-13)


def test_a_bichromatic_case_gives_the_same_results_alone_and_in_a_batch(bichromatic_runs):
    _, batch, alone = bichromatic_runs
    for name in ("surge", "restoring_force", "top_slope", "hydrodynamic_force", "drift_force", "wave_elevation"):
        if name in alone:
            np.testing.assert_array_equal(batch[name].sel(case=0).values, alone[name].sel(case=0).values, err_msg=name)
    assert np.all(batch.status.values == 0)


# Parameters ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "components, why",
    [
        ([], "none given"),
        ("12 6 0", ""),
        (3.0, ""),
        ([12.0, 6.0, 0.0], "row 1 is not a row"),
        ([[12.0, 6.0]], "row 1 has 2 values"),
        ([[12.0, 6.0, 0.0, 1.0]], "row 1 has 4 values"),
        ([[math.nan, 6.0, 0.0]], "period is not finite"),
        ([[12.0, math.inf, 0.0]], "height is not finite"),
        ([[12.0, 6.0, -math.inf]], "phase is not finite"),
        ([[-12.0, 6.0, 0.0]], "period is not > 0"),
        ([[0.0, 6.0, 0.0]], "period is not > 0"),
        ([[12.0, -1.0, 0.0]], "height is negative"),
        ([["12", 6.0, 0.0]], "period is not a number"),
        ([[12.0, True, 0.0]], "height is not a number"),
        ([[12.0, 6.0, 0.0], [13.0, 5.0, 0.0], [12.0, 1.0, 90.0]], "rows 1 and 3 share the period 12 s"),
    ],
)
def test_bad_components_are_refused_by_name(components, why):
    with pytest.raises(ParameterError) as error:
        tlp_ti.paper_case(**{"sea.spectrum": "components", "sea.components": components})
    assert error.value.key == "sea.components"
    assert "[[period, height, phase], ...]" in str(error.value) and why in str(error.value)
    # checked also where the sea is not made of them, as sea.spectrum_table is
    with pytest.raises(ParameterError) as error:
        tlp_ti.paper_case(**{"sea.components": components})
    assert error.value.key == "sea.components"


def test_seas_of_components_that_cannot_be_run_are_refused_with_what_would_do():
    # 30 m at 10 s is steeper than 1/7 of its 156 m length
    with pytest.raises(BreakingError) as error:
        tlp_ti.paper_case(**{"sea.spectrum": "components", "sea.components": [[12.0, 5.0, 0.0], [10.0, 30.0, 0.0]]})
    assert error.value.key == "sea.components" and "row 2's height <= 22.29 m at 10 s" in str(error.value) and "sea.breaking" in str(error.value)
    flagged = tlp_ti.paper_case(**{"sea.spectrum": "components", "sea.components": [[12.0, 5.0, 0.0], [10.0, 30.0, 0.0]], "sea.breaking": "flag"})
    assert flagged.sea.beyond_breaking
    # a period of fewer than 8 wave grid steps
    with pytest.raises(ParameterError) as error:
        tlp_ti.paper_case(**{"sea.spectrum": "components", "sea.components": [[3.0, 0.5, 0.0]]})
    assert error.value.key == "sea.components" and f"periods >= {COMPONENT_GRID_STEPS * 0.5:g} s" in str(error.value)
    assert "sea.wave_grid_step <= 0.375 s" in str(error.value)
    assert tlp_ti.paper_case(**{"sea.spectrum": "components", "sea.components": [[3.0, 0.5, 0.0]], "sea.wave_grid_step": 0.375})
    # periods that repeat together only after years of grid steps
    with pytest.raises(ParameterError) as error:
        tlp_ti.paper_case(**{"sea.spectrum": "components", "sea.components": [[12.345678, 1.0, 0.0], [13.87654321, 1.0, 0.0]]})
    assert error.value.key == "sea.components" and f"within {MAX_COMPONENT_REPEAT_POINTS} wave grid steps" in str(error.value)
    assert "round the periods" in str(error.value)
    # what has no meaning for given components
    for key, value in (("sea.gamma", 3.3), ("sea.random_amplitudes", True), ("sea.displaced_kinematics", True)):
        with pytest.raises(ParameterError) as error:
            tlp_ti.paper_case(**{"sea.spectrum": "components", "sea.components": BICHROMATIC, key: value})
        assert error.value.key == key
    with pytest.raises(ParameterError) as error:
        tlp_ti.paper_case(**{"sea.spectrum": "components"})
    assert error.value.key == "sea.components"


def test_components_come_through_set_and_campaign_files():
    values = parse_overrides(["sea.spectrum=components", "sea.components=[[12, 6, 30], [13, 5, -45]]"])
    case = tlp_ti.paper_case(**values)
    assert case.sea.components == tuple(tuple(float(v) for v in row) for row in BICHROMATIC)
    # in a file: one table is a fixed value, a list of tables a sweep
    fixed = parse_campaign({"campaign": {"duration": 2.0}, "sea": {"spectrum": "components", "components": BICHROMATIC}})
    assert fixed.n_cases == 1 and fixed.case(0)[0].sea.components == case.sea.components
    swept = parse_campaign({"campaign": {"duration": 2.0}, "sea": {"spectrum": "components", "components": [BICHROMATIC, [[14.0, 8.0, 0.0]]]}})
    assert swept.n_cases == 2
    assert [swept.case(i)[0].sea.components for i in range(2)] == [case.sea.components, ((14.0, 8.0, 0.0),)]


def test_a_synthesis_too_large_for_memory_names_the_components_whose_common_period_sets_it():
    from tlp_ti.engine import preflight

    # 12.3 s and 13.77 s repeat together after 56457 grid steps, 28228.5 s: far beyond a 20 s run
    case = tlp_ti.paper_case(**{"sea.spectrum": "components", "sea.components": [[12.3, 2.0, 0.0], [13.77, 2.0, 0.0]], "solver.nodes": 10})
    assert case.sea.component_repeat_points == 56457 and case.sea.fft_length(20.0) == 56457
    size = preflight.preflight([case], ["curved"], 20.0, 0.5, available=None)
    with pytest.raises(ParameterError, match=r"repeat together sooner than after 28228.5 s \(round them") as error:
        preflight.preflight([case], ["curved"], 20.0, 0.5, available=size.bytes // 2)
    assert error.value.key == "sea.components"


@pytest.mark.slow
def test_wave_loads_on_the_tethers_from_one_component_are_the_regular_wave_s():
    from tlp_ti.engine.batch import first_wave_point

    base = tlp_ti.paper_case(**{"solver.nodes": 20, "tether.loading": "current+waves", "tether.wave_cutoff": 0.05})
    regular = base.with_values({"sea.wave_height": 10.0, "sea.wave_period": 15.0, "sea.displaced_kinematics": False})
    listed = base.with_values({"sea.spectrum": "components", "sea.components": [[15.0, 10.0, 0.0]]})
    # the cut-off falls where the velocity amplitude has fallen to 5 % of the top's, as for the regular wave
    assert first_wave_point(listed) == first_wave_point(regular) < 20
    ds = tlp_ti.simulate([regular, listed], duration=120.0, models=["curved"], history_interval=0.5)
    bound = (2 * math.pi / 15.0 * 0.5) ** 4 / 384
    for name in ("surge", "restoring_force"):
        a, b = ds[name].sel(case=0).values, ds[name].sel(case=1).values
        assert np.max(np.abs(a - b)) <= 4 * bound * np.max(np.abs(a)), name
