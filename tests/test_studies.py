"""The random-sea studies, run small: files, figures, and the robust part of their findings."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import tlp_ti

REPOSITORY = Path(__file__).resolve().parents[1]


def _environment():
    return dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPOSITORY), os.environ.get("PYTHONPATH", "")]))


def run_study(name, *arguments):
    return subprocess.run(
        [sys.executable, str(REPOSITORY / "studies" / name), *arguments], capture_output=True, text=True, env=_environment(), timeout=1200
    )


def run_studies(name, *argument_lists):
    """run_study for each list of arguments, the processes side by side: each a refusal, whose time
    is the interpreter's start and the imports. Completed processes in the order given."""
    processes = [
        subprocess.Popen(
            [sys.executable, str(REPOSITORY / "studies" / name), *arguments], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_environment()
        )
        for arguments in argument_lists
    ]
    done = []
    for process in processes:
        stdout, stderr = process.communicate(timeout=1200)
        done.append(subprocess.CompletedProcess(process.args, process.returncode, stdout, stderr))
    return done


SITE_A = str(REPOSITORY / "studies" / "data" / "ec_benchmark_A.txt.gz")
# The studies at small size, per test: the script and its arguments after -o FOLDER.
STUDIES = {
    "test_depth_ensemble_small": ("depth_ensemble.py", "--lengths", "300", "1200", "--realizations", "3", "--duration", "900", "--spinup", "200"),
    "test_random_sea_reliability_small": ("random_sea_reliability.py", "--realizations", "5", "--duration", "900", "--spinup", "200"),
    "test_long_term_reliability_small": ("long_term_reliability.py",),
    "test_connection_fatigue_over_a_site_small": (
        "connection_fatigue.py", "--site", SITE_A, "--node-spacing", "25",
        "--lengths", "300", "--seeds", "2", "--duration", "300", "--spinup", "100", "--height-step", "3", "--period-step", "3",
    ),
    "test_connection_fatigue_by_length_keeps_the_range_bins_bounds": (
        "connection_fatigue.py", "--lengths", "300", "--realizations", "1", "--duration", "300", "--spinup", "50"
    ),
    "test_tether_loads_small": ("tether_loads.py", "--small"),
    "test_real_platforms_small": ("real_platforms.py", "--small", "-q"),
    "test_wind_and_drift_small": ("wind_and_drift.py", "-q"),
}


class _Started:
    """A study's process, its output in ``folder`` and its stdout and stderr in files beside it
    (not pipes: a study that prints more than a pipe holds must not wait on a reader)."""

    def __init__(self, folder, logs, script, *arguments):
        self.folder, self.stdout, self.stderr = folder, logs / "stdout", logs / "stderr"
        with open(self.stdout, "w") as stdout, open(self.stderr, "w") as stderr:
            self.process = subprocess.Popen(
                [sys.executable, str(REPOSITORY / "studies" / script), "-o", str(folder), *arguments], stdout=stdout, stderr=stderr, env=_environment()
            )

    def finish(self):
        returncode = self.process.wait(timeout=1200)
        return subprocess.CompletedProcess(self.process.args, returncode, self.stdout.read_text(), self.stderr.read_text())


@pytest.fixture(scope="module")
def started(request, tmp_path_factory):
    """The selected tests' studies, started side by side when the first of them runs: most of a
    small study's time is one core's (imports, kernel compilation, analysis), so two cores run two
    at once. Each test then waits for its own; the results are the same, the seeds fixed."""
    selected = [item.originalname for item in request.session.items if item.module is request.module]
    processes = {test: _Started(tmp_path_factory.mktemp(test), tmp_path_factory.mktemp(f"{test}_logs"), *STUDIES[test]) for test in STUDIES if test in selected}
    yield processes
    for study in processes.values():
        if study.process.poll() is None:
            study.process.kill()
            study.process.wait()


@pytest.fixture
def study(request, started):
    """(output folder, completed process) of this test's study in STUDIES."""
    run = started[request.node.originalname]
    return run.folder, run.finish()


@pytest.mark.slow
def test_depth_ensemble_small(study):
    tmp_path, done = study
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["depth_cases.nc", "depth_ensemble.nc", "depth_summary.md", "fig_depth.png"]
    ensemble = tlp_ti.open_results(tmp_path / "depth_ensemble.nc")
    assert ensemble.tether_length.values.tolist() == [300.0, 1200.0]
    assert ensemble.realizations.values.tolist() == [3, 3]
    # deeper water, more curvature: the restoring force grows against the straight model's
    assert float(ensemble.amplification_vs_straight[1]) > float(ensemble.amplification_vs_straight[0])
    assert np.all(ensemble.amplification_low <= ensemble.amplification) and np.all(ensemble.amplification <= ensemble.amplification_high)
    assert "| 1200 |" in done.stdout


@pytest.mark.slow
def test_random_sea_reliability_small(study):
    tmp_path, done = study
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "fig_extreme_loads.png",
        "reliability.nc",
        "reliability_cases.nc",
        "reliability_summary.md",
    ]
    result = tlp_ti.open_results(tmp_path / "reliability.nc")
    curved = float(result.restoring_force_max_most_probable_maximum.sel(model="curved").values.ravel()[0])
    straight = float(result.restoring_force_max_most_probable_maximum.sel(model="straight").values.ravel()[0])
    assert curved > straight  # the curved tethers load the connection more
    assert "needs" in done.stdout and "x the capacity" in done.stdout


def test_reliability_refuses_a_bad_probability(tmp_path):
    done = run_study("random_sea_reliability.py", "-o", str(tmp_path / "out"), "--probability", "1.5")
    assert done.returncode == 2
    assert "--probability must be in (0, 1)" in done.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_long_term_reliability_small(study):
    tmp_path, done = study
    assert done.returncode == 0, done.stderr
    names = {p.name for p in tmp_path.iterdir()}
    expected = {"site_A.nc", "long_term_A_300m.nc", "long_term_no_limit_A_300m.nc", "contour_A_300m.nc", "long_term_summary.nc", "long_term_summary.md"}
    assert expected | {"fig_long_term.png", "fig_site_A.png", "fig_contour_vs_long_term.png"} <= names
    analysis = tlp_ti.open_results(tmp_path / "long_term_A_300m.nc")
    assert np.isfinite(analysis.n_year_load).all()
    for low, high in (("n_year_load_low", "n_year_load_high"), ("n_year_load_both_low", "n_year_load_both_high")):
        assert (analysis[low] <= analysis.n_year_load).all() and (analysis.n_year_load <= analysis[high]).all()
    # the 100-year load lies above the 1-year load, for both models
    assert (analysis.n_year_load.sel(return_period=100.0) > analysis.n_year_load.sel(return_period=1.0)).all()
    assert analysis.attrs["steepness_limit"] == "dnv" and analysis.attrs["record_refits"] == 20
    assert analysis.joint_model.values.tolist() == ["dnv"]
    # every simulated sea state can exist
    from tlp_ti.reliability.steepness import DNV_LIMIT

    simulated = analysis.bin_seeds.values > 0
    hs, tz = analysis.bin_significant_height.values[simulated], analysis.bin_zero_crossing_period.values[simulated]
    assert not DNV_LIMIT.exceeded(hs, tz * (1 + 1e-9)).any()
    summary = tlp_ti.open_results(tmp_path / "long_term_summary.nc")
    for name in ("share_beyond_steepness_limit", "share_beyond_record_height", "share_outside_record_hull", "matching_fractile", "design_load_low"):
        assert np.isfinite(summary[name]).all(), name
    assert "| A | 300 m | curved |" in done.stdout


@pytest.mark.slow
def test_long_term_reliability_refuses_a_bad_site(tmp_path):
    (tmp_path / "bad.csv").write_text("hs,tz\n1,5\n")
    refusals = (("--steepness-limit", "-1", "--steepness-limit"), ("--refits", "0", "--refits"), ("--refits", "1000000000", "--refits"), ("--block", "40000", "--block"))
    first, *rest = run_studies(
        "long_term_reliability.py",
        ["-o", str(tmp_path / "out"), "--site", str(tmp_path / "bad.csv")],
        *(["-o", str(tmp_path / "out"), flag, value] for flag, value, _ in refusals),
    )
    assert first.returncode == 2 and "at least 200 valid sea states" in first.stderr
    for (flag, value, message), done in zip(refusals, rest, strict=True):
        assert done.returncode == 2 and message in done.stderr, (flag, value, done.stderr)
        assert "Traceback" not in done.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_connection_fatigue_over_a_site_small(study):
    tmp_path, done = study
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["connection_fatigue_site.md", "fatigue_long_term_300m.nc", "fatigue_long_term_cases_300m.nc"]
    analysis = tlp_ti.open_results(tmp_path / "fatigue_long_term_300m.nc")
    assert analysis.quantity.values.tolist() == ["rotation", "horizontal_load"]
    assert (analysis.bin_seeds == 2).all()  # every bin simulated, the calm ones too
    damage = analysis.annual_fatigue_damage
    assert (damage.sel(model="curved") > damage.sel(model="straight")).all()
    np.testing.assert_allclose(analysis.fatigue_life.values, 1.0 / damage.values, rtol=1e-12)
    assert "| 300 | rotation |" in done.stdout and "| 300 | horizontal load |" in done.stdout
    assert "probability left out" in done.stdout


@pytest.mark.slow
def test_connection_fatigue_refuses_a_bad_site_or_seed_count(tmp_path):
    (tmp_path / "bad.csv").write_text("hs,tz\n1,5\n")
    bad_site, no_seeds, negative_stress = run_studies(
        "connection_fatigue.py",
        ["-o", str(tmp_path / "out"), "--site", str(tmp_path / "bad.csv")],
        ["-o", str(tmp_path / "out"), "--site", SITE_A, "--seeds", "0"],
        ["-o", str(tmp_path / "out"), "--site", SITE_A, "--stress-per-radian", "-5"],
    )
    assert bad_site.returncode == 2 and "at least 200 valid sea states" in bad_site.stderr
    assert no_seeds.returncode == 2 and "--seeds must be an integer >= 1" in no_seeds.stderr
    assert negative_stress.returncode == 2 and "--stress-per-radian must be > 0" in negative_stress.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_connection_fatigue_by_length_keeps_the_range_bins_bounds(study):
    tmp_path, done = study
    assert done.returncode == 0, done.stderr
    counted = tlp_ti.open_results(tmp_path / "connection_fatigue.nc")
    for name in ("top_slope_range", "tether_force_range"):
        bounds = counted[f"{name}_bounds"].values
        assert counted[name].attrs["bounds"] == f"{name}_bounds" and (bounds[:, 0] < bounds[:, 1]).all()
    assert "| 300 |" in done.stdout


@pytest.mark.slow
def test_tether_loads_small(study):
    tmp_path, done = study
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "fig_tether_loads.png",
        "tether_loads_random.nc",
        "tether_loads_regular.nc",
        "tether_loads_summary.md",
    ]
    regular = tlp_ti.open_results(tmp_path / "tether_loads_regular.nc")
    random = tlp_ti.open_results(tmp_path / "tether_loads_random.nc")
    assert (regular.status == 0).all() and (random.status == 0).all()

    def value(ds, name, variant, length, model="curved"):
        chosen = (ds.variant.values == variant) & (ds.tether_length.values == length)
        return float(ds[name].sel(model=model).isel(case=np.flatnonzero(chosen)).mean())

    # the paper's model at 600 m in the paper's sea: its amplification 3.39
    assert abs(value(regular, "amplification", 1, 600.0) / 3.39 - 1.0) < 0.01
    for ds in (regular, random):
        for length in (600.0, 2000.0):
            for model in ("curved", "straight"):
                # the deep sheared current pushes the platform further than the paper's
                assert value(ds, "surge_mean", 2, length, model) > value(ds, "surge_mean", 1, length, model)
                # the set-down lowers the mean offset against its own constant-tension variant
                assert value(ds, "surge_mean", 5, length, model) < value(ds, "surge_mean", 4, length, model)
                assert value(ds, "surge_mean", 6, length, model) < value(ds, "surge_mean", 1, length, model)
    # ... and raises the tension above T0, which the constant-tension variants keep
    setdown = regular.tether_tension_model.values == "setdown"
    assert (regular.tension_max.isel(case=np.flatnonzero(setdown)) > regular.tether_tension.isel(case=np.flatnonzero(setdown))).all()
    assert (regular.tension.isel(case=np.flatnonzero(~setdown)) == regular.tether_tension.isel(case=np.flatnonzero(~setdown))).all()
    random_setdown = random.tether_tension_model.values == "setdown"
    assert (random.tension_max.isel(case=np.flatnonzero(random_setdown)) > random.tether_tension.isel(case=np.flatnonzero(random_setdown))).all()
    # fatigue counted for the constant-tension variants only
    assert np.isfinite(random.force_range_m3.isel(case=np.flatnonzero(~random_setdown))).all()
    assert np.isnan(random.force_range_m3.isel(case=np.flatnonzero(random_setdown))).all()
    table = (tmp_path / "tether_loads_summary.md").read_text()
    assert "| 600 | 1. paper model |" in table and "| 2000 | 6. set-down alone |" in table
    assert "n/a (fatigue counting assumes constant tension)" in table
    assert "| 600 | 1. paper model |" in done.stdout


@pytest.mark.slow
def test_real_platforms_small(study):
    tmp_path, done = study
    assert done.returncode == 0, done.stderr
    presets = ["simiu-carasso-1985", "issc-tlp", "mit-nrel-tlp"]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["fig_real_platforms.png", "real_platforms_regular.nc", "real_platforms_summary.md", "real_platforms_summary.nc"]
        + [f"{kind}_{preset}.nc" for kind in ("long_term", "fatigue") for preset in presets]
    )
    regular = tlp_ti.open_results(tmp_path / "real_platforms_regular.nc")
    assert dict(regular.amplification.sizes) == {"platform": 3, "period": 5, "model": 2}
    assert regular.platform.values.tolist() == presets and regular.period.values.tolist() == [5.0, 10.0, 15.0, 20.0, 25.0]
    assert (regular.status == 0).all()
    np.testing.assert_allclose(regular.amplification.sel(model="straight"), 1.0, atol=1e-6)
    # no wave of the study steeper than L/14, none above the paper's 25 m
    assert regular.sea_wave_height.max() == 25.0 and float(regular.sea_wave_height.sel(platform="issc-tlp", period=5.0)) < 3.0
    curved = regular.amplification.sel(model="curved")
    assert float(curved.sel(platform="simiu-carasso-1985", period=15.0)) > 2.5  # the paper's 3.39 at its design wave
    assert abs(float(curved.sel(platform="issc-tlp", period=15.0)) - 2.06) < 0.06
    # The MIT/NREL TLP's short stiff tendons, the null test: their difference from the straight
    # model is the taut string's own inertia, (Y/L) kL cot kL, which leaves 1 behind only in short waves.
    mit = tlp_ti.paper_case(**{"platform.preset": "mit-nrel-tlp"})
    for period in regular.period.values:
        kl = 2 * np.pi / period * mit.tether.length / mit.tether.wave_speed(mit.sea.water_density)
        value = float(curved.sel(platform="mit-nrel-tlp", period=period))
        assert value == pytest.approx(kl / np.tan(kl), rel=0.05), period
        if period >= 10.0:
            assert abs(value - 1.0) < 0.15, period
    summary = tlp_ti.open_results(tmp_path / "real_platforms_summary.nc")
    assert dict(summary.n_year_load.sizes) == {"platform": 3, "model": 2}
    assert (summary.n_year_load_both_low <= summary.n_year_load).all() and (summary.n_year_load <= summary.n_year_load_both_high).all()
    load = summary.n_year_load
    assert float(load.sel(platform="simiu-carasso-1985", model="curved") / load.sel(platform="simiu-carasso-1985", model="straight")) > 1.3
    assert abs(float(load.sel(platform="mit-nrel-tlp", model="curved") / load.sel(platform="mit-nrel-tlp", model="straight")) - 1.0) < 0.15
    life = summary.fatigue_life_horizontal_load
    for preset in presets[:2]:
        assert float(life.sel(platform=preset, model="straight")) > 10 * float(life.sel(platform=preset, model="curved")), preset
    assert (summary.diverged_cases == 0).all()
    assert "| the paper's | curved |" in done.stdout and "| MIT/NREL TLP | straight |" in done.stdout

    (tmp_path / "bad.csv").write_text("hs,tz\n1,5\n")
    refusals = (
        (["--platforms", "issc"], "--platforms"),
        (["--platforms", "issc-tlp", "issc-tlp"], "each preset once"),
        (["--periods", "1"], "--periods"),
        (["--site", str(tmp_path / "bad.csv")], "at least 200 valid sea states"),
        (["--diffraction", "wamit"], "--diffraction"),
    )
    refused = run_studies("real_platforms.py", *(["-o", str(tmp_path / "out"), *arguments] for arguments, _ in refusals))
    for (arguments, message), done in zip(refusals, refused, strict=True):
        assert done.returncode == 2 and message in done.stderr, (arguments, done.stderr)
        assert "Traceback" not in done.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_wind_and_drift_small(study):
    tmp_path, done = study
    assert done.returncode == 0, done.stderr
    names = {p.name for p in tmp_path.iterdir()}
    configurations = ("waves", "wind", "drift", "both")
    expected = {"wind_and_drift_summary.nc", "wind_and_drift_summary.md", "surge_spectrum.nc", "fig_surge_spectrum.png", "fig_n_year_loads.png"}
    for length in ("600m", "1200m"):
        expected |= {f"long_term_cases_{length}.nc"} | {f"{kind}_{c}_{length}.nc" for kind in ("long_term", "fatigue") for c in configurations}
    assert expected <= names, expected - names
    summary = tlp_ti.open_results(tmp_path / "wind_and_drift_summary.nc")
    assert summary.tether_length.values.tolist() == [600.0, 1200.0]
    assert summary.configuration.values.tolist() == list(configurations)
    load = summary.n_year_load
    assert np.isfinite(load).all() and (load > 0).all()
    assert (load.sel(return_period=100.0) >= load.sel(return_period=50.0)).all()
    hundred = load.sel(return_period=100.0)
    # the same seas with the mean wind on top load the connection more
    assert float(hundred.sel(tether_length=600.0, model="curved", configuration="wind")) >= float(hundred.sel(tether_length=600.0, model="curved", configuration="waves"))
    assert (hundred.sel(configuration="both") > hundred.sel(configuration="waves")).all()
    # the gusts and the slow drift move the load to low frequencies
    share = summary.low_frequency_share
    assert ((share >= 0) & (share <= 1)).all()
    assert (share.sel(configuration="both") > share.sel(configuration="waves")).all()
    assert np.isfinite(summary.fatigue_life).all() and (summary.fatigue_life_over_waves_only > 0).all()
    spectrum = tlp_ti.open_results(tmp_path / "surge_spectrum.nc")
    natural = float(spectrum.natural_period)
    assert natural == pytest.approx(110.0, rel=0.05)
    peak = spectrum.low_frequency_peak_period.sel(configuration="both", model="curved")
    # lightly damped, the resonance stands at the natural period; a storm's damping moves it longer
    assert float(peak.sel(state="common")) == pytest.approx(natural, rel=0.2)
    assert 0.9 * natural <= float(peak.sel(state="severe")) <= 1.4 * natural
    assert (spectrum.wave_frequency_peak_period < 20.0).all()
    low = spectrum.frequency < 0.03
    power = spectrum.surge_spectral_density.where(low, 0.0).sum("frequency")
    assert (power.sel(configuration="both") > power.sel(configuration="waves")).all()
    assert "| 600 m | curved |" in done.stdout and "| 1200 m | straight |" in done.stdout
    assert "extrapolation" in (tmp_path / "wind_and_drift_summary.md").read_text()
