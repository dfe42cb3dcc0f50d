"""Single precision (``tlp_ti.init(precision="float32")``) against double precision: the
paper's findings, a depth ensemble's statistics, a fatigue damage and runs of 5 min to 3 h; the
pre-flight's word on the runs where single precision loses accuracy (engine.preflight.check_float32);
a campaign's ``[solver] precision``; the Dataset's ``solver_precision``.

Taichi's precision is fixed per process, so each precision runs in a fresh process of this file
(``python tests/test_float32.py PRECISION OUT.npz``), which writes its numbers to an npz file.
"""

import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import tlp_ti
from tlp_ti.engine import preflight as preflight_module
from tlp_ti.engine.preflight import Float32Warning, float32_time_error, preflight
from tlp_ti.errors import ParameterError

REPOSITORY = Path(__file__).resolve().parents[1]

# The paper's findings of the coupled run, float32 against float64: relative, and leads (a fraction
# of a period) absolute. Measured when written: 2.5e-6 at most (amplification 8e-7, lead 4e-7,
# overshoot 8e-7).
FINDINGS_TOLERANCE = 1e-4
# The frequency study (a prescribed motion, 800 s runs): the motion's velocity takes the float32
# clock's rounding (engine.preflight.FLOAT32_PRESCRIBED_WARNING), measured 1.6e-4 at most for the
# amplification and 1.7e-5 of a period for the lead; pre-flight warns of these runs.
FREQUENCY_TOLERANCE = 1e-3
ENSEMBLE_TOLERANCE = 1e-4
ENSEMBLE_LENGTHS = (300.0, 1000.0)
ENSEMBLE_REALIZATIONS = 3
ENSEMBLE_DURATION = 600.0
ENSEMBLE_SPINUP = 120.0


def _findings() -> dict:
    """The numbers behind the paper's findings: amplification, lead and overshoot of the coupled
    run (curved and straight), amplification and lead of the frequency study."""
    import tempfile

    from tlp_ti.paper import PaperOutput, run_paper_study

    with tempfile.TemporaryDirectory() as folder:
        study = run_paper_study(folder, output=PaperOutput(frequency_periods=8, figures=False))
    summary = study.summary.isel(case=0)
    out = {}
    for model in ("curved", "straight"):
        s = summary.sel(model=model)
        for name in ("amplification", "phase_lead", "overshoot", "steady_surge_max", "steady_surge_mean"):
            if name in s:
                out[f"{model}_{name}"] = float(s[name])
    for name in ("amplification", "phase_lead"):
        out[f"frequency_{name}"] = study.frequency[name].values.astype(float)
    return out


def _ensemble() -> dict:
    """A depth ensemble as studies/depth_ensemble.py runs it, small: ensemble means and their
    95 % bootstrap intervals per tether length."""
    from tlp_ti.analysis import ensemble_statistics, random_sea_statistics

    base = tlp_ti.paper_case(
        **{"sea.spectrum": "jonswap", "sea.significant_height": 12.0, "sea.peak_period": 14.0, "sea.seed": 20261213, "solver.node_spacing": 10.0}
    )
    cases = [
        base.with_values({"tether.length": length, "sea.water_depth": length + 35.0, "sea.realization": realization})
        for length in ENSEMBLE_LENGTHS
        for realization in range(ENSEMBLE_REALIZATIONS)
    ]
    statistics = tlp_ti.simulate(cases, duration=ENSEMBLE_DURATION, history_interval=0.5, history=False, spinup=ENSEMBLE_SPINUP)
    ensemble = ensemble_statistics(random_sea_statistics(statistics))
    out = {}
    for name in ("amplification", "amplification_vs_straight", "straight_over_curved_surge_std", "straight_over_curved_surge_max"):
        out[f"ensemble_{name}"] = ensemble[name].values.astype(float)
        out[f"ensemble_{name}_low"] = ensemble[name + "_low"].values.astype(float)
        out[f"ensemble_{name}_high"] = ensemble[name + "_high"].values.astype(float)
    out["solver_precision"] = np.array(statistics.attrs["solver_precision"])
    for name in ("surge_std", "top_slope_std", "surge_max"):
        if name in statistics:
            out[f"cases_{name}"] = statistics[name].values.astype(float)
    return out


def _fatigue() -> dict:
    """Rainflow counting of the top connection over 30 min of a random sea (both models): the
    damage-equivalent ranges per Woehler exponent, and the cycles counted."""
    case = tlp_ti.paper_case(**{"sea.spectrum": "jonswap", "sea.significant_height": 12.0, "sea.peak_period": 14.0, "sea.seed": 7})
    ds = tlp_ti.simulate([case], duration=1800.0, history=False, fatigue=True, spinup=120.0)
    return {f"fatigue_{name}": ds[name].values.astype(float) for name in ("top_slope_equivalent_range", "tether_force_equivalent_range")}


LONG_DURATIONS = (300.0, 3600.0, 10800.0)


def _long_runs() -> dict:
    """The paper's case over 5 min, 1 h and 3 h: the surge and top slope of the last 30 s."""
    out = {}
    for duration in LONG_DURATIONS:
        ds = tlp_ti.simulate([tlp_ti.paper_case()], duration=duration, models=("curved",), history_interval=0.25)
        last = ds.isel(case=0).sel(model="curved").isel(time=slice(-120, None))
        out[f"long_{duration:g}"] = np.stack([last.surge.values, last.top_slope.values], axis=1)
    return out


def _long_term() -> dict:
    """The 100-year connection load of the paper's case at dataset A by the full long-term analysis,
    at a coarse size (bins of 2.5 m x 2.5 s, three 5-minute seas per bin)."""
    from tlp_ti import examples
    from tlp_ti.reliability import long_term as lt
    from tlp_ti.reliability import site

    joint = site.fit_joint_model(site.read_sea_states(examples.path("A")), "omae2020")
    bins = lt.discretise(joint, 100.0, 2.5, 2.5, 0.01)
    base = tlp_ti.paper_case(**{"solver.node_spacing": 20.0, "sea.seed": 11})
    _, analysis = lt.run_long_term(base, bins, seeds=3, pilot_seeds=3, window=300.0, spinup=100.0, return_periods=[100.0], n_bootstrap=10, sea_seed=11)
    return {"long_term_n_year_load": analysis.n_year_load.sel(return_period=100.0).values.astype(float)}


def _worker(precision: str, path: str):
    tlp_ti.init(precision=precision)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", Float32Warning)
        out = {**_findings(), **_ensemble(), **_long_runs(), **_fatigue(), **_long_term()}
    out["frequency_warned"] = np.array(int(any("prescribed motion" in str(w.message) for w in caught if issubclass(w.category, Float32Warning))))
    np.savez(path, **out)


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    """{precision: the worker's numbers}, each from its own fresh process, the two side by side."""
    folder = tmp_path_factory.mktemp("float32")
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPOSITORY), os.environ.get("PYTHONPATH", "")]))
    workers = {}
    for precision in ("float64", "float32"):
        with open(folder / f"{precision}.log", "w") as log:  # a file, not a pipe: neither worker waits on the other's reader
            workers[precision] = subprocess.Popen(
                [sys.executable, __file__, precision, str(folder / f"{precision}.npz")], env=environment, stdout=log, stderr=subprocess.STDOUT
            )
    results = {}
    for precision, worker in workers.items():
        returncode = worker.wait(timeout=1800)
        assert returncode == 0, (folder / f"{precision}.log").read_text()[-4000:]
        results[precision] = dict(np.load(folder / f"{precision}.npz"))
    return results


def _relative(single, double):
    single, double = np.asarray(single, dtype=float), np.asarray(double, dtype=float)
    return np.abs(single - double) / np.maximum(np.abs(double), 1e-300)


def _differences(single, double, names):
    """{name: largest difference}: absolute for leads (fractions of a period), else relative."""
    return {
        name: float(np.max(np.abs(single[name] - double[name]) if "phase_lead" in name else _relative(single[name], double[name])))
        for name in names
    }


@pytest.mark.slow
def test_the_coupled_findings_amplification_lead_and_overshoot_agree_within_1e_4(both):
    single, double = both["float32"], both["float64"]
    names = [name for name in double if name.startswith(("curved_", "straight_"))]
    assert {"curved_amplification", "curved_phase_lead", "curved_overshoot", "straight_overshoot"} <= set(names)
    worst = _differences(single, double, names)
    assert max(worst.values()) < FINDINGS_TOLERANCE, worst


@pytest.mark.slow
def test_the_frequency_study_agrees_within_its_clock_rounding_and_is_warned_about(both):
    single, double = both["float32"], both["float64"]
    worst = _differences(single, double, ["frequency_amplification", "frequency_phase_lead"])
    assert worst["frequency_amplification"] < FREQUENCY_TOLERANCE, worst
    assert worst["frequency_phase_lead"] < FINDINGS_TOLERANCE, worst
    assert int(single["frequency_warned"]) == 1 and int(double["frequency_warned"]) == 0


@pytest.mark.slow
def test_the_dataset_names_its_precision(both):
    assert str(both["float32"]["solver_precision"]) == "float32"
    assert str(both["float64"]["solver_precision"]) == "float64"


@pytest.mark.slow
def test_the_depth_ensemble_agrees_within_1e_4_or_a_hundredth_of_its_sampling_error(both):
    single, double = both["float32"], both["float64"]
    names = [name for name in double if name.startswith("ensemble_") and not name.endswith(("_low", "_high"))]
    assert names
    for name in names:
        # the 95 % bootstrap interval spans about 4 standard errors
        sampling_error = (double[name + "_high"] - double[name + "_low"]) / 4.0
        allowed = np.maximum(ENSEMBLE_TOLERANCE * np.abs(double[name]), sampling_error / 100.0)
        assert np.all(np.abs(single[name] - double[name]) <= allowed), (name, single[name], double[name], allowed)
    for name in [name for name in double if name.startswith("cases_")]:
        assert float(np.nanmax(_relative(single[name], double[name]))) < 10 * ENSEMBLE_TOLERANCE, name


@pytest.mark.slow
def test_the_100_year_load_of_a_long_term_analysis_agrees_within_a_tenth_of_a_percent(both):
    single, double = both["float32"]["long_term_n_year_load"], both["float64"]["long_term_n_year_load"]
    assert np.all(np.isfinite(double)) and double.size == 2  # curved and straight
    assert np.max(_relative(single, double)) < 1e-3


@pytest.mark.slow
def test_a_fatigue_damage_agrees_within_a_tenth_of_a_percent(both):
    """Damage goes as the equivalent range to the Woehler exponent m: its relative difference is
    m times the range's (measured when written: 1.5e-6 of the ranges, a damage within 1e-5)."""
    single, double = both["float32"], both["float64"]
    for name in ("fatigue_top_slope_equivalent_range", "fatigue_tether_force_equivalent_range"):
        assert np.all(np.isfinite(double[name])) and np.all(double[name] > 0), name
        assert float(np.max(_relative(single[name], double[name]))) * 5 < 1e-3, (name, single[name], double[name])


@pytest.mark.slow
def test_a_long_float32_run_drifts_as_its_clock_rounds_and_the_pre_flight_says_when(both):
    """The difference grows with the run as the clock's rounding times the wave frequency
    (measured when written: 1.5e-5, 6.1e-5, 2.4e-4 of the largest value at 5 min, 1 h, 3 h): within
    1e-4 where the pre-flight is silent, beyond it where it warns."""
    single, double = both["float32"], both["float64"]
    case = tlp_ti.paper_case()
    for duration in LONG_DURATIONS:
        name = f"long_{duration:g}"
        difference = float(np.max(np.abs(single[name] - double[name]).max(axis=0) / np.abs(double[name]).max(axis=0)))
        phase = float32_time_error([case], duration, 0.25, models=("curved",))["phase"]
        assert difference < 3.0 * phase + 2e-5, (duration, difference, phase)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", Float32Warning)
            preflight([case], ("curved",), duration, 0.25, precision="float32")
        warned = any(issubclass(w.category, Float32Warning) for w in caught)
        assert warned == (difference > FINDINGS_TOLERANCE), (duration, difference, warned)


# --- the pre-flight's word on single precision ----------------------------------------------


def _paper(**values):
    return tlp_ti.paper_case(**values)


def test_float32_time_error_grows_with_the_clock_and_the_fastest_wave():
    """The phase error of the forcing is the clock's rounding (half an ulp of t in float32) times
    the fastest frequency the kernels evaluate at t."""
    case = _paper()
    short = float32_time_error([case], 300.0, 0.25)
    long = float32_time_error([case], 10800.0, 0.25)
    assert 0 < short["phase"] < long["phase"]
    assert long["phase"] == pytest.approx(short["phase"] * 10800.0 / 300.0, rel=0.2)
    random_sea = _paper(**{"sea.spectrum": "jonswap", "sea.significant_height": 12.0, "sea.peak_period": 14.0})
    assert float32_time_error([random_sea], 300.0, 0.25)["frequency"] > case.sea.angular_frequency


def test_preflight_passes_float64_and_a_paper_length_float32_run_silently():
    case = _paper()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        preflight([case], ("curved",), 10800.0, 0.25, precision="float64")
        preflight([case], ("curved",), 300.0, 0.25, precision="float32")


def test_preflight_warns_of_a_long_float32_run():
    """3 h of the paper's wave: the clock's half ulp (0.5 ms) moves the wave phase by 2e-4 rad,
    beyond the 1e-4 that single precision keeps elsewhere."""
    with pytest.warns(Float32Warning, match="float64"):
        preflight([_paper()], ("curved",), 10800.0, 0.25, precision="float32")


def test_preflight_refuses_a_float32_run_whose_clock_cannot_resolve_its_time_step():
    """A time step below what float32 resolves at the end of the run: t + dt rounds to t, the
    time levels collapse (a 1e-4 s step at 1 h: half an ulp of 3600 s in float32 is 1.2e-4 s)."""
    case = _paper(**{"solver.time_step": 1e-4})
    with pytest.raises(ParameterError, match="precision"):
        preflight([case], ("curved",), 3600.0, 0.25, precision="float32")
    preflight([case], ("curved",), 1.0, 0.25, precision="float32")


def test_preflight_refuses_a_float32_run_beyond_the_step_counter_of_its_clock():
    """t = level * dt with the level converted to float32: exact below 2^24 steps only."""
    case = _paper(**{"solver.time_step": 0.05})
    with pytest.raises(ParameterError, match="2\\^24"):
        preflight_module.check_float32([case], (2**24 + 10) * 0.05, 0.05)
    with pytest.raises(ParameterError, match="clock"):
        preflight_module.check_float32([case], (2**22) * 0.05, 0.05)


def test_preflight_checks_float32_only_when_asked_or_active():
    case = _paper()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # this process runs float64 (conftest): the active precision is the default
        preflight([case], ("curved",), 10800.0, 0.25)


# --- a campaign's precision ---------------------------------------------------------------------


def test_a_campaign_runs_in_one_precision_given_in_its_solver_section():
    from tlp_ti.campaigns.config import CampaignError, parse_campaign

    campaign = parse_campaign({"campaign": {"duration": 10.0}, "solver": {"precision": "float32", "nodes": 30}}, file="c.toml")
    assert campaign.precision == "float32" and campaign.fixed == {"solver.nodes": 30}
    assert parse_campaign({"campaign": {"duration": 10.0}}, file="c.toml").precision == "float64"
    with pytest.raises(CampaignError, match="whole campaign"):
        parse_campaign({"campaign": {"duration": 10.0}, "solver": {"precision": ["float32", "float64"]}}, file="c.toml")
    with pytest.raises(CampaignError, match="solver.precision"):
        parse_campaign({"campaign": {"duration": 10.0}, "solver": {"precision": "double"}}, file="c.toml")



@pytest.mark.slow
def test_the_paper_command_runs_in_float32_and_warns_once_in_its_own_words(tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "tlp_ti", "paper", "--precision", "float32", "--duration", "300", "-o", str(tmp_path / "out")],
        capture_output=True, text=True, cwd=tmp_path, timeout=1800,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    import xarray as xr

    for name in ("paper_1985.nc", "frequency_study.nc"):
        with xr.open_dataset(tmp_path / "out" / name, decode_times=False) as ds:
            assert ds.attrs["solver_precision"] == "float32"
    # the frequency study's prescribed motion is warned about, once, as a line of the command's own
    warned = [line for line in done.stderr.splitlines() if "float32" in line]
    assert len(warned) == 1 and warned[0].startswith("tlp-ti: warning: the frequency study"), done.stderr
    assert "Float32Warning" not in done.stderr and ".py:" not in done.stderr


def test_the_paper_command_refuses_an_unknown_precision(capsys):
    from tlp_ti.cli import main

    with pytest.raises(SystemExit) as exit_:
        main(["paper", "--precision", "float16", "-o", "never"])
    assert exit_.value.code == 2
    assert "--precision" in capsys.readouterr().err
    assert not Path("never").exists()


@pytest.mark.slow
def test_a_float32_campaign_runs_every_chunk_in_float32(tmp_path):
    import xarray as xr

    (tmp_path / "c.toml").write_text(
        '[campaign]\nname = "single"\nduration = 60.0\nspinup = 10.0\n[solver]\nprecision = "float32"\n'
        '[tether]\nlength = [300.0, 600.0, 900.0]\n'
    )
    done = subprocess.run(
        [sys.executable, "-m", "tlp_ti", "run", "c.toml", "-o", "out", "--chunk-size", "2", "--no-progress"],
        capture_output=True, text=True, cwd=tmp_path, timeout=1800,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    with xr.open_dataset(tmp_path / "out" / "results.nc", decode_times=False) as results:
        assert results.attrs["solver_precision"] == "float32"
        assert results.sizes["case"] == 3 and bool(np.isfinite(results.restoring_force_std).all())
    for chunk in sorted((tmp_path / "out" / "chunks").glob("*.nc")):
        with xr.open_dataset(chunk, decode_times=False) as ds:
            assert ds.attrs["solver_precision"] == "float32"

if __name__ == "__main__":
    _worker(sys.argv[1], sys.argv[2])
