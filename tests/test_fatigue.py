"""Fatigue of the top connection: rainflow counting (ASTM E1049-85) of every time step, turning
points in the kernels equal to the host's, S-N curves and Miner's sum, closed forms."""

import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import rainflow

import tlp_ti
from tlp_ti import engine
from tlp_ti.engine import launch, layout
from tlp_ti.engine.collectors import CycleCollector, CycleCounting, range_edges, turning_points
from tlp_ti.reliability import fatigue

REPOSITORY = Path(__file__).resolve().parents[1]


def jonswap(**values):
    return tlp_ti.paper_case(**{"sea.spectrum": "jonswap", "solver.nodes": 30, **values})


def histogram(ranges, counts, edges):
    out = np.zeros(len(edges) - 1)
    np.add.at(out, np.searchsorted(edges, ranges, side="right") - 1, counts)
    return out


# --- counting on the host --------------------------------------------------------------------


def test_astm_e1049_worked_example():
    """ASTM E1049-85 (2011), Fig. 6 and Table 4: rainflow counts of -2, 1, -3, 5, -1, 3, -4, 4, -2."""
    series = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0]
    ranges, counts = fatigue.rainflow_cycles(series)
    table = {}
    for r, n in zip(ranges, counts):
        table[r] = table.get(r, 0.0) + n
    assert table == {3.0: 0.5, 4.0: 1.5, 6.0: 0.5, 8.0: 1.0, 9.0: 0.5}
    # the same as the package counts from the raw series: the points are already turning points
    assert sorted(rainflow.count_cycles(series)) == sorted(table.items())
    assert turning_points(series).tolist() == series


def test_turning_points_follow_the_reversals_of_the_rainflow_package_and_the_gate_removes_only_small_cycles():
    rng = np.random.default_rng(3)
    series = np.cumsum(rng.standard_normal(5000))
    ours = turning_points(series)
    theirs = np.array([value for _, value in rainflow.reversals(series)])
    # the same points, but the record ends at its last extreme rather than its last value
    np.testing.assert_array_equal(ours, theirs[: len(ours)])
    assert len(theirs) - len(ours) in (0, 1)
    gate = 2.0
    all_ranges, all_counts = fatigue.rainflow_cycles(series)
    gated_ranges, gated_counts = fatigue.rainflow_cycles(series, gate=gate)
    big = all_ranges > gate
    assert big.sum() > 200 and (~big).sum() > 900
    # the gate takes out the cycles up to its size; every larger one, full or half, keeps its range
    for weight in (1.0, 0.5):
        np.testing.assert_array_equal(np.sort(gated_ranges[gated_counts == weight]), np.sort(all_ranges[big & (all_counts == weight)]))


def test_a_sine_gives_one_cycle_per_period_of_twice_its_amplitude():
    amplitude, periods, per_period = 0.013, 40, 64
    t = np.arange(periods * per_period + 1) / per_period
    ranges, counts = fatigue.rainflow_cycles(amplitude * np.cos(2.0 * np.pi * t))
    assert counts.sum() == periods
    for m in (3.0, 4.0, 5.0):
        assert fatigue.equivalent_range(ranges, counts, m, reference_cycles=periods) == pytest.approx(2.0 * amplitude, rel=1e-12)


def test_narrow_band_gaussian_damage_matches_the_rayleigh_closed_form():
    """D = nu0 T (2 sqrt 2 sigma)^m Gamma(1 + m/2) / a for a narrow-band process (bandwidth 4 % of
    the centre frequency), within three standard errors estimated from 20 blocks of the record."""
    rng = np.random.default_rng(11)
    f0, step = 0.1, 0.5  # Hz, s
    n = 2**20
    frequencies = np.fft.rfftfreq(n, step)
    band = np.abs(frequencies - f0) < 0.02 * f0
    spectrum = np.zeros(frequencies.size, complex)
    spectrum[band] = np.exp(2j * np.pi * rng.random(band.sum()))
    series = np.fft.irfft(spectrum, n)
    sigma = series.std()
    nu0 = math.sqrt(np.sum(frequencies[band] ** 2) / band.sum())
    duration = n * step
    curve = fatigue.SNCurve(log10_a=12.0, m=3.0)
    blocks = np.array_split(series, 20)
    damages = []
    for block in blocks:
        ranges, counts = fatigue.rainflow_cycles(block)
        damages.append(fatigue.miner_sum(ranges * 1e3, counts, curve))
    damage = np.sum(damages)
    standard_error = np.std(damages, ddof=1) * math.sqrt(len(blocks))
    expected = fatigue.narrow_band_damage(sigma * 1e3, nu0, duration, 3.0, 12.0)
    assert standard_error < 0.05 * expected
    assert abs(damage - expected) < 3.0 * standard_error


# --- S-N curves ------------------------------------------------------------------------------


def test_dnv_presets_meet_at_their_knees():
    for name, curve in fatigue.PRESETS.items():
        knee = 1e7 if name.endswith("-air") else 1e6
        assert curve.knee_cycles == pytest.approx(knee, rel=0.01), name
        below, above = curve.knee_stress * (1 - 1e-9), curve.knee_stress * (1 + 1e-9)
        assert curve.cycles_to_failure(below) == pytest.approx(curve.cycles_to_failure(above), rel=1e-6)
    # DNV-RP-C203 Table 2-1: the D curve's fatigue limit at 1e7 cycles is 52.63 MPa
    assert fatigue.PRESETS["DNV-D-air"].knee_stress == pytest.approx(52.63, abs=0.05)
    assert fatigue.PRESETS["DNV-F-air"].cycles_to_failure(100.0) == pytest.approx(10**11.855 / 100.0**3)
    assert fatigue.PRESETS["DNV-F-seawater-cp"].cycles_to_failure(10.0) == pytest.approx(10**15.091 / 10.0**5)
    user = fatigue.sn_curve({"log10_a": 12.0, "m": 3.0, "m2": 5.0})
    assert user.knee_cycles == 1e7 and user.cycles_to_failure(user.knee_stress) == pytest.approx(1e7)


@pytest.mark.parametrize(
    "call, key",
    [
        (lambda: fatigue.sn_curve("DNV-Z-air"), "fatigue.curve"),
        (lambda: fatigue.sn_curve({"log10_a": 12.0, "m": 0.0}), "fatigue.curve.m"),
        (lambda: fatigue.sn_curve({"log10_a": 12.0, "m": 3.0, "m2": -5.0}), "fatigue.curve.m2"),
        (lambda: fatigue.sn_curve({"log10_a": 12.0}), "fatigue.curve.m"),
        (lambda: fatigue.sn_curve({"log10_a": 12.0, "m": 3.0, "slope": 3}), "fatigue.curve.slope"),
        (lambda: fatigue.stress_factor(1e7, stress_per_newton=-1e-4), "fatigue.stress_per_newton"),
        (lambda: fatigue.stress_factor(1e7, stress_per_radian=-5.0), "fatigue.stress_per_radian"),
        (lambda: fatigue.stress_factor(1e7), "fatigue.stress_per_radian"),
        (lambda: CycleCounting(wohler_exponents=[3.0, 0.0]), "fatigue.wohler_exponents[1]"),
        (lambda: CycleCounting(wohler_exponents=[]), "fatigue.wohler_exponents"),
        (lambda: CycleCounting(gate=-1.0), "fatigue.gate"),
        (lambda: tlp_ti.simulate([tlp_ti.paper_case()], duration=5.0, fatigue="yes"), "fatigue"),
        (lambda: tlp_ti.simulate([tlp_ti.paper_case()], duration=5.0, fatigue=True, engine="numpy"), "fatigue"),
    ],
)
def test_bad_fatigue_input_is_named(call, key):
    with pytest.raises(tlp_ti.ParameterError) as error:
        call()
    assert error.value.key == key


# --- counting in the kernels -----------------------------------------------------------------


def run_with_turning_points(cases, models, duration, interval, spinup=0.0, counting=None):
    packed = engine.pack(cases, models, duration, interval)
    cycles = CycleCollector(packed, counting or CycleCounting(), spinup, keep_reversals=True)
    return engine.run(packed, cycles=cycles), cycles


def test_kernel_turning_points_equal_the_host_extraction_of_every_step_bit_for_bit():
    """Every step recorded (history interval = time step): the kernels' turning points are the
    host's from the recorded slope, and their rainflow counts the rainflow package's."""
    cases = [
        tlp_ti.paper_case(**{"solver.nodes": 24, "sea.ramp_duration": 20.0}),
        jonswap(**{"sea.realization": 4, "tether.length": 1000.0, "sea.water_depth": 1035.0}),
    ]
    dts = [engine.pack([c], ("curved",), 1.0, 0.25).time_step[0] for c in cases]
    for case, dt in zip(cases, dts):
        raw, cycles = run_with_turning_points([case], ("curved", "straight", "prescribed"), 240.0, dt, spinup=40.0)
        edges = cycles.edges
        for row in range(raw.packed.n_rows):
            series = raw.samples[row, cycles.first :, layout.O_TOP_SLOPE]
            host = turning_points(series, cycles.counting.gate)
            assert len(host) > 20
            np.testing.assert_array_equal(np.array(cycles.reversals[row]), host)
            reference = list(rainflow.extract_cycles(host))
            ranges = np.array([c[0] for c in reference])
            counts = np.array([c[2] for c in reference])
            assert cycles.full_cycles[row] == np.sum(counts == 1.0)
            assert cycles.half_cycles[row] == np.sum(counts == 0.5)
            np.testing.assert_array_equal(cycles.histograms[row, 0], histogram(ranges, counts, edges[0]))
            tension = case.tether.tension
            np.testing.assert_array_equal(cycles.histograms[row, 1], histogram(tension * ranges, counts, edges[1]))
            np.testing.assert_allclose(cycles.histograms[row, 2], histogram(ranges, counts * ranges, edges[0]), rtol=1e-12)
            for e, m in enumerate(cycles.exponents):
                assert cycles.moments[row, e] == pytest.approx(np.sum(counts * ranges**m), rel=1e-12)


def test_counts_do_not_depend_on_the_output_interval_the_launch_length_or_the_batch(monkeypatch):
    """A random sea (the wave phase is not carried between steps): counting every step gives the
    same turning points whether the step is recorded or not, in launches of any length, alone or
    in a mixed batch."""
    target = jonswap(**{"sea.realization": 7})
    dt = engine.pack([target], ("curved",), 1.0, 0.5).time_step[0]
    _, every_step = run_with_turning_points([target], ("curved", "straight"), 300.0, dt, spinup=50.0)
    _, statistics = run_with_turning_points([target], ("curved", "straight"), 300.0, 0.5, spinup=50.0)
    monkeypatch.setattr(launch, "REVERSAL_BUFFER_BYTES", 1)
    monkeypatch.setitem(launch._buffers, "fields", None)
    others = [tlp_ti.paper_case(**{"solver.nodes": 17}), jonswap(**{"tether.length": 300.0, "sea.water_depth": 335.0})]
    raw, short_launches = run_with_turning_points([others[0], target, others[1]], ("curved", "straight"), 300.0, 0.5, spinup=50.0)
    assert raw.packed.n_samples == 601  # one sample per launch
    for row in range(2):
        np.testing.assert_array_equal(statistics.reversals[row], every_step.reversals[row])
        np.testing.assert_array_equal(short_launches.reversals[2 + row], every_step.reversals[row])
    for name in ("histograms", "moments", "full_cycles", "half_cycles"):
        np.testing.assert_array_equal(getattr(statistics, name), getattr(every_step, name), err_msg=name)
        np.testing.assert_array_equal(getattr(short_launches, name)[2:4], getattr(every_step, name), err_msg=name)


def test_counting_every_step_beats_a_decimated_series():
    """The damage-equivalent range at m = 5 from the counts equals the rainflow count of the
    every-step series; a 0.5 s or 1 s series of the same run gives less."""
    case = jonswap(**{"sea.realization": 5})
    dt = engine.pack([case], ("curved",), 1.0, 0.5).time_step[0]
    every = tlp_ti.simulate([case], duration=900.0, history_interval=dt, spinup=100.0, fatigue=True, models=["curved"])
    counted = tlp_ti.simulate([case], duration=900.0, history_interval=0.5, spinup=100.0, history=False, fatigue=True, models=["curved"])
    ours = float(counted.top_slope_equivalent_range.sel(case=0, model="curved", wohler_exponent=5.0))
    series = every.top_slope.sel(case=0, model="curved").sel(time=slice(100.0, None)).values
    errors = {}
    for interval in (dt, 0.5, 1.0):
        ranges, counts = fatigue.rainflow_cycles(series[:: int(round(interval / dt))])
        errors[interval] = fatigue.equivalent_range(ranges, counts, 5.0) / ours - 1.0
    assert abs(errors[dt]) < 1e-12
    assert errors[0.5] < -1e-4 and errors[1.0] < errors[0.5]


def test_a_periodic_response_counts_one_cycle_per_period():
    """Prescribed surge (a = 8 m, 15 s) in steady state: the top slope cycles once per period, its
    equivalent range at every m is the slope's peak-to-peak value."""
    case = tlp_ti.paper_case(**{"motion.ramp_duration": 10.0, "solver.nodes": 30})
    ds = tlp_ti.simulate([case], duration=600.0, models=["prescribed"], spinup=300.0, history_interval=0.25, fatigue=True)
    row = ds.sel(case=0, model="prescribed")
    slope = row.top_slope.sel(time=slice(300.0, None)).values
    assert float(row.full_cycles + 0.5 * row.half_cycles) == pytest.approx(300.0 / 15.0, abs=1.0)
    peak_to_peak = slope.max() - slope.min()
    periods = 300.0 / 15.0
    for m in (3.0, 5.0):
        equivalent = float(row.top_slope_equivalent_range.sel(wohler_exponent=m)) * (1e7 / periods) ** (1 / m)
        assert equivalent == pytest.approx(peak_to_peak, rel=0.02)
    assert float(row.tether_force_equivalent_range.sel(wohler_exponent=3.0)) == pytest.approx(
        1e7 * float(row.top_slope_equivalent_range.sel(wohler_exponent=3.0)), rel=1e-12
    )


def test_damage_grows_linearly_with_the_duration_of_a_stationary_sea():
    """The same seas (fixed repeat period) counted over 1800 s and 3600 s: the damage doubles,
    within three standard errors of the mean ratio over six seas."""
    base = jonswap(**{"sea.repeat_period": 4000.0})
    cases = [base.with_values({"sea.realization": r}) for r in range(6)]
    damage = {}
    for duration in (1800.0, 3600.0):
        ds = tlp_ti.simulate(cases, duration=duration + 200.0, history_interval=0.5, spinup=200.0, history=False, fatigue=True)
        assert ds.attrs["cycle_counting_duration"] == duration
        damage[duration] = fatigue.fatigue_damage(ds, fatigue.SNCurve(log10_a=12.0, m=3.0), stress_per_newton=1e-4).fatigue_damage
    ratio = (damage[3600.0] / damage[1800.0]).values.ravel()
    error = ratio.std(ddof=1) / math.sqrt(ratio.size)
    assert error < 0.1
    assert abs(ratio.mean() - 2.0) < 3.0 * error


def test_fatigue_damage_from_a_dataset_and_its_netcdf_file(tmp_path):
    cases = [jonswap(**{"sea.realization": r}) for r in range(2)]
    ds = tlp_ti.simulate(cases, duration=700.0, history_interval=0.5, spinup=100.0, history=False, fatigue=True)
    path = tlp_ti.write_netcdf(ds, tmp_path / "cycles.nc")
    reread = tlp_ti.dataset.open_results(path)
    k = 1e-4  # MPa per N
    for m in (3.0, 5.0):
        one_slope = fatigue.fatigue_damage(reread, fatigue.SNCurve(log10_a=12.0, m=m), stress_per_newton=k)
        # the exact sums: D = sum n (k T S)^m / a
        exact = 1e7 * (k * 1e7 * ds.top_slope_equivalent_range.sel(wohler_exponent=m)) ** m / 1e12
        np.testing.assert_allclose(one_slope.fatigue_damage.values, exact.values, rtol=1e-12)
        # a curve the sums do not cover goes through the histogram: each bin's cycles at their
        # mean range, which can only under-state sum S^m (Jensen), here by at most 1.5 %
        binned = fatigue.fatigue_damage(reread, fatigue.SNCurve(log10_a=12.0, m=m, m2=m + 1e-9, knee_cycles=1e30), stress_per_newton=k)
        np.testing.assert_allclose(binned.fatigue_damage.values, exact.values, rtol=0.015)
        assert (binned.fatigue_damage <= exact * (1 + 1e-12)).all()
    d = fatigue.fatigue_damage(reread, "DNV-D-seawater-cp", stress_per_newton=k, stress_per_radian=5.0)
    assert d.fatigue_damage.dims == ("case", "model") and (d.fatigue_damage > 0).all()
    assert d.attrs["sn_curve"] == "DNV-D-seawater-cp"
    np.testing.assert_allclose(d.fatigue_damage_per_year, d.fatigue_damage * 365.25 * 86400 / 600.0)
    assert (ds.top_slope_cycles.sum("top_slope_range") == ds.full_cycles + 0.5 * ds.half_cycles).all()
    for name in ("top_slope_cycles", "tether_force_cycles", "top_slope_equivalent_range", "full_cycles", "top_slope_range"):
        assert reread[name].attrs["units"] == tlp_ti.dataset.VARIABLES[name]["units"]
    with pytest.raises(tlp_ti.ParameterError, match="fatigue=True"):
        fatigue.fatigue_damage(tlp_ti.simulate(cases[:1], duration=10.0), "DNV-D-air", stress_per_newton=k)


def test_the_bins_cover_their_limits():
    edges = range_edges(1e-8, 1.0)
    assert edges[0] == 0 and edges[-1] == np.inf and len(edges) == 8 * 20 + 3
    np.testing.assert_allclose(edges[1:-1:20], 10.0 ** np.arange(-8, 1))


def tlp_ti_command(*arguments, cwd):
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPOSITORY), os.environ.get("PYTHONPATH", "")]))
    return subprocess.run([sys.executable, "-m", "tlp_ti", *arguments], cwd=cwd, env=environment, capture_output=True, text=True, timeout=300)


def test_fatigue_command_writes_the_damage_and_refuses_bad_input_with_code_2(tmp_path):
    ds = tlp_ti.simulate([jonswap()], duration=300.0, history_interval=0.5, spinup=50.0, history=False, fatigue=True)
    tlp_ti.write_netcdf(ds, tmp_path / "cycles.nc")
    for arguments, key in (
        (["--curve", "DNV-Z-air", "--stress-per-newton", "1e-4"], "fatigue.curve"),
        (["--stress-per-newton=-1e-4"], "fatigue.stress_per_newton"),
    ):
        done = tlp_ti_command("fatigue", "cycles.nc", "-o", "damage.nc", *arguments, cwd=tmp_path)
        assert done.returncode == 2, done.stderr
        assert key in done.stderr
        assert not (tmp_path / "damage.nc").exists()
    done = tlp_ti_command("fatigue", "cycles.nc", "-o", "damage.nc", "--curve", "DNV-E-air", "--stress-per-newton", "1e-4", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    written = tlp_ti.dataset.open_results(tmp_path / "damage.nc")
    expected = fatigue.fatigue_damage(ds, "DNV-E-air", stress_per_newton=1e-4)
    np.testing.assert_allclose(written.fatigue_damage.values, expected.fatigue_damage.values, rtol=1e-12)


def test_cycle_counting_stays_in_bounds_under_taichi_debug_mode():
    script = textwrap.dedent(
        """
        import numpy as np, tlp_ti
        tlp_ti.init(arch="cpu", debug=True)
        cases = [tlp_ti.paper_case(**{"tether.length": 300.0, "solver.nodes": 7}),
                 tlp_ti.paper_case(**{"sea.spectrum": "jonswap", "solver.nodes": 13})]
        ds = tlp_ti.simulate(cases, duration=60.0, models=["curved", "straight", "prescribed"], history=False,
                             history_interval=0.5, spinup=10.0, fatigue=True)
        np.save("out.npy", ds.top_slope_cycles.values)
        """
    )
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        environment = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPOSITORY), os.environ.get("PYTHONPATH", "")]))
        subprocess.run([sys.executable, "-c", script], cwd=folder, check=True, timeout=300, env=environment)
        checked = np.load(os.path.join(folder, "out.npy"))
    cases = [
        tlp_ti.paper_case(**{"tether.length": 300.0, "solver.nodes": 7}),
        tlp_ti.paper_case(**{"sea.spectrum": "jonswap", "solver.nodes": 13}),
    ]
    ds = tlp_ti.simulate(
        cases, duration=60.0, models=["curved", "straight", "prescribed"], history=False, history_interval=0.5, spinup=10.0, fatigue=True
    )
    np.testing.assert_array_equal(checked, ds.top_slope_cycles.values)


CAMPAIGN = """
[campaign]
duration = 400.0
spinup = 100.0
[sea]
spectrum = "jonswap"
realizations = 2
[solver]
nodes = 20
[fatigue]
wohler_exponents = [3, 5]
curve = CURVE
stress_per_newton = FACTOR
"""


def test_a_campaign_with_a_fatigue_section_counts_cycles_and_sums_the_damage(tmp_path):
    from tlp_ti.campaigns.config import load_campaign
    from tlp_ti.campaigns.runner import run_campaign

    path = tmp_path / "fatigue.toml"
    path.write_text(CAMPAIGN.replace("CURVE", '"DNV-F-air"').replace("FACTOR", "1e-4"))
    campaign = load_campaign(path)
    results = tlp_ti.open_results(run_campaign(campaign, tmp_path / "out", chunk_size=1, progress=False))
    assert results.wohler_exponent.values.tolist() == [3.0, 5.0]
    direct = tlp_ti.simulate(
        [campaign.case(i)[0] for i in range(2)], duration=400.0, history_interval=0.5, history=False, spinup=100.0,
        fatigue=CycleCounting(wohler_exponents=[3, 5]),
    )
    np.testing.assert_array_equal(results.top_slope_cycles.values, direct.top_slope_cycles.values)
    expected = fatigue.fatigue_damage(direct, "DNV-F-air", stress_per_newton=1e-4)
    np.testing.assert_allclose(results.fatigue_damage.values, expected.fatigue_damage.values, rtol=1e-12)
    assert results.attrs["sn_curve"] == "DNV-F-air"


@pytest.mark.parametrize(
    "curve, factor, key",
    [('"DNV-Z-air"', "1e-4", "fatigue.curve"), ('{log10_a = 12.0, m = -3.0}', "1e-4", "fatigue.curve.m"), ('"DNV-D-air"', "-1e-4", "fatigue.stress_per_newton")],
)
def test_bad_fatigue_input_in_a_campaign_exits_2_and_writes_nothing(tmp_path, curve, factor, key):
    path = tmp_path / "bad.toml"
    path.write_text(CAMPAIGN.replace("CURVE", curve).replace("FACTOR", factor))
    done = tlp_ti_command("run", str(path), "-o", "out", "--no-progress", cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert f"bad.toml: {key}: must be" in done.stderr
    assert not (tmp_path / "out").exists()


def test_connection_fatigue_study_small(tmp_path):
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPOSITORY), os.environ.get("PYTHONPATH", "")]))
    study = [sys.executable, str(REPOSITORY / "studies" / "connection_fatigue.py"), "-o", str(tmp_path / "out")]
    small = ["--lengths", "300", "900", "--realizations", "2", "--duration", "600", "--spinup", "100"]
    done = subprocess.run(study + small, capture_output=True, text=True, env=environment, timeout=600)
    assert done.returncode == 0, done.stderr
    result = tlp_ti.open_results(tmp_path / "out" / "connection_fatigue.nc")
    ratio = result.fatigue_damage.sel(model="curved") / result.fatigue_damage.sel(model="straight")
    # deeper water, more curvature: the straight model misses more of the damage
    assert float(ratio.isel(case=slice(2, 4)).mean()) > float(ratio.isel(case=slice(0, 2)).mean())
    assert "| 900 |" in done.stdout
    bad = subprocess.run(study + ["--curve", "DNV-Q-air"], capture_output=True, text=True, env=environment, timeout=600)
    assert bad.returncode == 2 and "fatigue.curve" in bad.stderr


def test_counts_do_not_depend_on_the_sub_batches():
    cases = [jonswap(**{"sea.realization": r}) for r in range(3)] + [tlp_ti.paper_case(**{"solver.nodes": 30})]
    options = dict(duration=400.0, history_interval=0.5, spinup=100.0, history=False, fatigue=True)
    together = tlp_ti.simulate(cases, **options)
    one_by_one = tlp_ti.simulate(cases, memory_budget=1, **options)
    for name in ("top_slope_cycles", "tether_force_cycles", "top_slope_range_sum", "full_cycles", "half_cycles", "top_slope_equivalent_range"):
        np.testing.assert_array_equal(one_by_one[name].values, together[name].values, err_msg=name)
    np.testing.assert_array_equal(one_by_one.top_slope_range_bounds.values, together.top_slope_range_bounds.values)
