"""Every parameter, through every door (``tlp-ti paper --set``, a campaign file run by ``tlp-ti
run``, the Python API), with NaN, infinities, zero, a negative, 1e30, 1e-30, a string, an empty
string, a list, a nested list, a boolean and a plain number: either the value is accepted and the
(short) run finishes, or the answer is exit code 2 / a ParameterError naming the parameter, and
nothing is written. Never a traceback. The tables below say, key by key, which values are
accepted; every other value must be refused."""

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

import tlp_ti
from tlp_ti.campaigns.config import ALL_KEYS, CASE_KEYS
from tlp_ti.paper import OUTPUT_KEYS
from helpers import run_cli

# label: (text for --set, Python value, TOML text)
VALUES = {
    "nan": ("nan", math.nan, "nan"),
    "inf": ("inf", math.inf, "inf"),
    "-inf": ("-inf", -math.inf, "-inf"),
    "zero": ("0", 0, "0"),
    "negative": ("-1", -1, "-1"),
    "huge": ("1e30", 1e30, "1e30"),
    "tiny": ("1e-30", 1e-30, "1e-30"),
    "text": ("abc", "abc", '"abc"'),
    "empty": ("", "", '""'),
    "list": ("[1, 2]", [1, 2], "[1, 2]"),
    "nested": ("[[1, 2]]", [[1, 2]], "[[1, 2]]"),
    "bool": ("true", True, "true"),
    "number": ("3", 3, "3"),
}

POSITIVE = {"huge", "tiny", "number"}
NON_NEGATIVE = POSITIVE | {"zero"}
ANY_FINITE = NON_NEGATIVE | {"negative"}

# Values a case accepts when it is built (Case.with_values, paper_case).
CASE_ACCEPTS = {
    "platform.preset": set(),
    "platform.file": set(),  # no value of the table names a platform file
    "platform.mass": POSITIVE,
    "platform.slices_per_column": {"number"},
    "platform.diffraction": set(),  # only the names none and maccamy-fuchs
    "platform.wind_area": {"zero", "tiny", "number"},  # at most 1e6 m^2
    "platform.wind_height": {"number"},  # 1 to 1000 m
    "platform.wind_shape_coefficient": {"zero", "tiny", "number"},  # at most 5
    "platform.drift": set(),  # only the names none, mean and newman (these need a table)
    "platform.drift_file": set(),  # no value of the table names a drift table
    "platform.splash_zone": set(),  # only the names none, extrapolated and wheeler
    "platform.hydrodynamics": set(),  # only the names morison and potential-flow (this one needs a database)
    "platform.hydrodynamics_file": set(),  # no value of the table names a potential-flow database
    "tether.length": POSITIVE,
    "tether.count": {"number"},
    "tether.mass_per_length": POSITIVE,
    "tether.diameter": POSITIVE,
    "tether.tension": POSITIVE,
    "tether.added_mass_coefficient": NON_NEGATIVE,
    "tether.drag_coefficient": NON_NEGATIVE,
    "tether.loading": set(),
    "tether.tension_model": set(),
    "tether.wave_cutoff": set(),
    "sea.spectrum": set(),
    "sea.wave_height": {"zero", "tiny", "number"},  # 1e30 m breaks at the paper's 15 s
    "sea.wave_period": {"huge"},  # the paper's 25 m wave breaks below 10.6 s
    "sea.significant_height": {"tiny", "number"},  # 1e30 m breaks at 14 s
    "sea.peak_period": set(),  # Hs 12 m breaks below 7.3 s; no wave grid resolves 1e30 s
    "sea.gamma": {"number"},
    "sea.spectrum_table": set(),
    "sea.components": set(),  # [[period, height, phase], ...]: none of the table's values is one
    "sea.random_amplitudes": {"bool"},
    "sea.seed": {"zero", "number"},
    "sea.realization": {"zero", "number"},
    "sea.wave_grid_step": set(),  # 1e-30 s cannot hold 20 peak periods; 3 s cuts 2.8 % of the spectrum
    "sea.repeat_period": {"huge"},  # 3 s cannot resolve the spectrum
    "sea.water_depth": {"inf", "huge"},
    "sea.water_density": POSITIVE,
    "sea.ramp_duration": NON_NEGATIVE,
    "sea.displaced_kinematics": {"bool"},
    "sea.breaking": set(),
    "current.surface_speed": ANY_FINITE,
    "current.keel_speed": ANY_FINITE,
    "current.keel_depth": POSITIVE,
    "current.shape": set(),
    "current.profile": {"nested"},
    "current.profile_depth": POSITIVE,
    "current.exponent": {"tiny", "number"},
    "current.wind_factor": {"zero", "tiny"},  # at most 0.1
    "current.wind_depth": {"tiny", "number"},  # at most 1000 m
    "wind.speed": {"zero", "tiny", "number"},  # at most 100 m/s
    "wind.spectrum": set(),  # only the names none, npd and api
    "wind.profile": set(),
    "wind.seed": {"zero", "number"},
    "wind.air_density": {"tiny", "number"},  # at most 10 kg/m^3
    "motion.mean_offset": ANY_FINITE,
    "motion.amplitude": NON_NEGATIVE,
    "motion.period": POSITIVE,
    "motion.ramp_duration": NON_NEGATIVE,
    "solver.nodes": set(),
    "solver.cfl": {"tiny"},
    "solver.time_step": {"tiny"},
    "solver.node_spacing": {"huge", "number"},
    "initial.surge": ANY_FINITE,
    "initial.surge_velocity": ANY_FINITE,
    "initial.tether_displacement": set(),
    "initial.tether_velocity": set(),
}
# Built, then refused by the pre-flight check of a short run: a time step or wave grid the 32-bit
# counters cannot hold.
SHORT_RUN_REFUSES = {
    "tether.length": {"tiny"},
    "tether.tension": {"huge"},
    "sea.repeat_period": {"huge"},
    "solver.cfl": {"tiny"},
    "solver.time_step": {"tiny"},
}
# The paper study also runs 800 s of the frequency study, which adds the wave period to its
# periods, and needs a repetition period of at least 802 s.
PAPER_REFUSES = {key: set(labels) for key, labels in SHORT_RUN_REFUSES.items()}
PAPER_REFUSES["sea.wave_period"] = {"huge", "tiny"}
PAPER_REFUSES["sea.repeat_period"] = {"huge", "number"}
# Keys that mean something only in a random sea: fuzzed with sea.spectrum = "jonswap".
RANDOM_SEA_KEYS = {
    "sea.significant_height", "sea.peak_period", "sea.gamma", "sea.random_amplitudes", "sea.seed", "sea.realization",
    "sea.wave_grid_step", "sea.repeat_period", "sea.realizations",
}
PAPER_OUTPUT_ACCEPTS = {"duration": {"number"}, "history_interval": set(), "analysis_window": set(), "frequency_periods": {"number"}, "figures": {"bool"}}

# Campaign files: a list is a sweep, accepted where both 1 and 2 are; seeds and realizations are
# the campaign's own (campaign.seed, sea.realizations).
SWEEP_OF_1_AND_2_ACCEPTED = {
    "platform.mass", "platform.slices_per_column", "tether.length", "tether.count", "tether.mass_per_length", "tether.diameter",
    "tether.tension", "tether.added_mass_coefficient", "tether.drag_coefficient", "sea.wave_height",
    "sea.significant_height", "sea.gamma", "sea.wave_grid_step", "sea.water_density", "sea.ramp_duration",
    "current.surface_speed", "current.keel_speed", "current.keel_depth", "motion.mean_offset", "motion.amplitude",
    "motion.period", "motion.ramp_duration", "solver.node_spacing", "current.exponent", "current.profile_depth",
    "platform.wind_area", "platform.wind_height", "platform.wind_shape_coefficient", "current.wind_depth", "wind.speed", "wind.seed",
    "wind.air_density",
}
CAMPAIGN_ACCEPTS = {
    "campaign.name": {"text"},
    "campaign.seed": {"zero", "number"},
    "campaign.models": set(),
    "campaign.duration": {"number"},
    "campaign.spinup": {"zero", "tiny"},
    "campaign.zip": set(),
    "output.history_interval": set(),
    "output.spectral_interval": {"tiny"},
    "sea.realizations": {"number"},
    "fatigue.wohler_exponents": {"list"},
    "fatigue.gate": {"zero", "tiny"},
    "fatigue.reference_cycles": POSITIVE,
    "fatigue.curve": set(),
    "fatigue.stress_per_newton": NON_NEGATIVE,
    "fatigue.stress_per_radian": NON_NEGATIVE,
    "fatigue.thickness": {"tiny"},  # metres: 3 is taken for millimetres and refused
    "solver.precision": set(),  # only the names float64 and float32
}
for _key in CASE_KEYS:
    if _key in CASE_ACCEPTS:
        _accepted = CASE_ACCEPTS[_key] - SHORT_RUN_REFUSES.get(_key, set())
        if _key in SWEEP_OF_1_AND_2_ACCEPTED:
            _accepted = _accepted | {"list"}
        CAMPAIGN_ACCEPTS[_key] = set() if _key in ("sea.seed", "sea.realization") else _accepted
# A campaign's short run: 2 s of statistics.
CAMPAIGN_BASE = {"campaign": {"duration": 2.0}}


def assert_refused(code, err, key, folder):
    assert code == 2, f"exit code {code}, stderr {err!r}"
    assert err.startswith("tlp-ti: error: ") and "Traceback" not in err
    assert key in err, f"{key} not named in {err!r}"
    assert not Path(folder).exists(), "written although refused"


def test_the_tables_cover_every_key_of_every_door():
    assert set(CASE_ACCEPTS) == {k for k in CASE_KEYS if k != "sea.realizations"} | {
        "initial.surge", "initial.surge_velocity", "initial.tether_displacement", "initial.tether_velocity"
    }
    assert set(PAPER_OUTPUT_ACCEPTS) == set(OUTPUT_KEYS)
    assert set(CAMPAIGN_ACCEPTS) == set(ALL_KEYS)
    labels = set(VALUES)
    for table in (CASE_ACCEPTS, PAPER_OUTPUT_ACCEPTS, CAMPAIGN_ACCEPTS, SHORT_RUN_REFUSES, PAPER_REFUSES):
        for accepted in table.values():
            assert accepted <= labels


# The Python API -------------------------------------------------------------------------------


@pytest.mark.parametrize("key", sorted(CASE_ACCEPTS))
def test_api_case_values(key):
    context = {"sea.spectrum": "jonswap"} if key in RANDOM_SEA_KEYS else {}
    for label, (_, value, _) in VALUES.items():
        if label in CASE_ACCEPTS[key]:
            case = tlp_ti.paper_case(**context, **{key: value})
            if label in SHORT_RUN_REFUSES.get(key, ()):
                with pytest.raises(tlp_ti.ParameterError) as error:
                    tlp_ti.simulate([case], duration=1.0, models=("curved",))
                assert key in str(error.value), (label, str(error.value))
            continue
        with pytest.raises(tlp_ti.ParameterError) as error:
            tlp_ti.paper_case(**context, **{key: value})
        assert error.value.key.startswith(key), (label, str(error.value))
        assert key in str(error.value)


RUN_SETTINGS_ACCEPT = {
    "duration": {"number"},
    "history_interval": set(),
    "snapshot_times": set(),
    "models": set(),
    "engine": set(),
    "history": {"bool"},
    "spinup": {"zero", "tiny"},
    "spectral_interval": set(),
    "memory_budget": POSITIVE,
    "progress": {"bool"},
    "fatigue": {"bool"},
}


@pytest.mark.parametrize("setting", sorted(RUN_SETTINGS_ACCEPT))
def test_api_run_settings(setting, capsys):
    case = tlp_ti.paper_case()
    for label, (_, value, _) in VALUES.items():
        options = {"duration": 1.0, "models": ("curved",), setting: value}
        if label in RUN_SETTINGS_ACCEPT[setting]:
            ds = tlp_ti.simulate([case], **options)
            assert ds.status.values.tolist() == [0]
            continue
        with pytest.raises(tlp_ti.ParameterError) as error:
            tlp_ti.simulate([case], **options)
        assert setting in str(error.value), (label, str(error.value))
    assert "Traceback" not in capsys.readouterr().err


@pytest.mark.parametrize("value", [3, None, "abc", [tlp_ti.paper_case(), "abc"], {}])
def test_api_cases_that_are_not_cases(value):
    with pytest.raises(tlp_ti.ParameterError, match=r"^cases"):
        tlp_ti.simulate(value, duration=1.0)


# tlp-ti paper --set KEY=VALUE -----------------------------------------------------------------


def check_paper_run(code, out, err, folder):
    assert code == 0, err
    assert re.search(r"\| finding +\| paper +\| tlp_ti +\|", out) and out.count("\n| ") >= 10
    coupled = tlp_ti.open_results(Path(folder) / "paper_1985.nc")
    frequency = tlp_ti.open_results(Path(folder) / "frequency_study.nc")
    first_row = out.split("| restoring-force amplitude")[1].splitlines()[0]
    if int(coupled.model_status.sel(model="curved")[0]):
        # the table says where the run went wrong, as the file does
        onset = float(coupled.divergence_time.sel(model="curved")[0])
        assert f"curved diverged at t = {onset:g} s" in first_row
    else:
        assert "diverged" not in first_row
    if not (int(coupled.status[0]) or int(frequency.status.max())):
        assert "diverged" not in out


@pytest.mark.parametrize("key", sorted(CASE_ACCEPTS))
def test_paper_set_case_values(tmp_path, key):
    context = ["--set", "sea.spectrum=jonswap"] if key in RANDOM_SEA_KEYS else []
    base = ["--duration", "1", "--set", "output.frequency_periods=2", "--set", "output.figures=false", *context]
    for label, (text, _, _) in VALUES.items():
        folder = tmp_path / label
        code, out, err = run_cli(["paper", "-o", str(folder), *base, "--set", f"{key}={text}"])
        if label in CASE_ACCEPTS[key] - PAPER_REFUSES.get(key, set()):
            check_paper_run(code, out, err, folder)
        else:
            assert_refused(code, err, key, folder)


@pytest.mark.parametrize("name", sorted(PAPER_OUTPUT_ACCEPTS))
def test_paper_set_output_values(tmp_path, name):
    key = f"output.{name}"
    base = [] if name == "duration" else ["--duration", "1"]
    if name != "frequency_periods":
        base += ["--set", "output.frequency_periods=2"]
    if name != "figures":
        base += ["--set", "output.figures=false"]
    for label, (text, _, _) in VALUES.items():
        folder = tmp_path / label
        code, out, err = run_cli(["paper", "-o", str(folder), *base, "--set", f"{key}={text}"])
        if label in PAPER_OUTPUT_ACCEPTS[name]:
            check_paper_run(code, out, err, folder)
        else:
            assert_refused(code, err, key, folder)


@pytest.mark.parametrize("option, name", [("--duration", "output.duration"), ("--history-interval", "output.history_interval")])
def test_paper_options(tmp_path, option, name):
    for label, (text, _, _) in VALUES.items():
        folder = tmp_path / label
        arguments = ["paper", "-o", str(folder), "--set", "output.frequency_periods=2", "--set", "output.figures=false"]
        if option != "--duration":
            arguments += ["--duration", "1"]
        code, out, err = run_cli([*arguments, f"{option}={text}"])
        if option == "--duration" and label == "number":
            check_paper_run(code, out, err, folder)
            continue
        assert code == 2 and "Traceback" not in err and not folder.exists(), (label, err)
        # argparse names the option for what is not a number; the study names its parameter
        assert option in err or name in err, (label, err)


def test_paper_set_without_a_value_or_a_key(tmp_path):
    for item in ("tether.tension", "=3", "tether=3", ".tension=3", "tether.=3"):
        code, _, err = run_cli(["paper", "-o", str(tmp_path / "out"), "--set", item])
        assert code == 2 and "Traceback" not in err and not (tmp_path / "out").exists(), (item, err)


# tlp-ti run FILE (campaigns) -----------------------------------------------------------------


def toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return repr(value)


def write_campaign(folder: Path, sections: dict, name="fuzz.toml") -> Path:
    lines = []
    for section, body in sections.items():
        lines.append(f"[{section}]")
        lines += [f"{key} = {text if isinstance(text, Raw) else toml_value(text)}" for key, text in body.items()]
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text("\n".join(lines) + "\n")
    return path


class Raw(str):
    """TOML text written as it is."""


def campaign_sections(key, toml_text):
    sections = {section: dict(body) for section, body in CAMPAIGN_BASE.items()}
    if key in RANDOM_SEA_KEYS:
        sections.setdefault("sea", {})["spectrum"] = "jonswap"
    if key.startswith(("fatigue.stress_per", "fatigue.thickness")):
        sections.setdefault("fatigue", {})["curve"] = "DNV-D-seawater-cp"
    section, name = key.split(".")
    sections.setdefault(section, {})[name] = Raw(toml_text)
    return sections


@pytest.mark.parametrize("key", sorted(ALL_KEYS))
def test_campaign_values_that_are_refused(tmp_path, key):
    for label, (_, _, toml_text) in VALUES.items():
        if label in CAMPAIGN_ACCEPTS[key]:
            continue
        path = write_campaign(tmp_path / label, campaign_sections(key, toml_text))
        out = tmp_path / label / "out"
        code, _, err = run_cli(["run", str(path), "-o", str(out), "--no-progress"])
        assert_refused(code, err, f"{path}: {key}", out)


def accepted_case_values():
    """(key, value) for every accepted campaign value of a case parameter; a sweep gives two."""
    rows = []
    for key in CASE_KEYS:
        for label in sorted(CAMPAIGN_ACCEPTS.get(key, ())):
            value = VALUES[label][1]
            rows += [(key, v) for v in value] if label == "list" else [(key, value)]
    return rows


# Parameters whose paper value is "not given" (None), which a file cannot write: run as sweeps
# of their own instead of in the zip below.
# Swept, but not written as a case coordinate.
NOT_A_COORDINATE = {"platform.slices_per_column", "current.exponent"}
UNSET_BY_DEFAULT = {"platform.file", "platform.drift_file", "platform.hydrodynamics_file", "wind.profile", "sea.gamma", "sea.spectrum_table", "sea.components", "sea.repeat_period", "sea.displaced_kinematics", "current.keel_depth",
                    "solver.time_step", "solver.node_spacing", "current.shape", "current.profile", "current.profile_depth"}


@pytest.mark.slow
def test_campaign_runs_every_accepted_case_value(tmp_path):
    """All accepted values in one campaign: a zip of every parameter, each case the paper case with
    one value changed (in a random sea for the random-sea parameters). It runs, and every case is
    in the results with its value and a status."""
    base = tlp_ti.paper_case()
    rows = [(key, value) for key, value in accepted_case_values() if key not in UNSET_BY_DEFAULT | {"sea.realizations"}]
    columns = [key for key in CASE_KEYS if key not in UNSET_BY_DEFAULT | {"sea.seed", "sea.realization", "sea.realizations"}]

    def paper_value(key):
        if key == "platform.slices_per_column":
            return 5
        section, name = key.split(".")
        return getattr(getattr(base, section), name)

    sections = {"campaign": {"duration": 2.0, "zip": [columns]}}
    for key in columns:
        values = []
        for changed, value in rows:
            if key == changed:
                values.append(value)
            elif key == "sea.spectrum":
                values.append("jonswap" if changed in RANDOM_SEA_KEYS else "regular")
            else:
                values.append(paper_value(key))
        section, name = key.split(".")
        sections.setdefault(section, {})[name] = values
    path = write_campaign(tmp_path, sections)
    code, out, err = run_cli(["run", str(path), "-o", str(tmp_path / "out"), "--no-progress", "--chunk-size", "100"])
    assert code == 0, err
    results = tlp_ti.open_results(tmp_path / "out" / "results.nc")
    assert results.sizes["case"] == len(rows)
    assert set(np.unique(results.status.values)) <= {0, 1}
    for index, (key, value) in enumerate(rows):
        if key in NOT_A_COORDINATE:
            continue
        stored = results[key.replace(".", "_")].values[index]
        assert stored == value or (isinstance(value, bool) and bool(stored) == value), (key, value, stored)
    # the cases that run away are the ones expected to (slack tethers, absurd loads), and only they
    diverged = {rows[i] for i in np.nonzero(results.status.values)[0]}
    assert diverged == {
        ("tether.tension", 1e-30), ("tether.tension", 1), ("tether.tension", 2), ("tether.drag_coefficient", 1e30),
        ("sea.water_density", 1e30),
        ("current.surface_speed", 1e30), ("current.keel_speed", 1e30),
    }


@pytest.mark.slow
def test_campaign_runs_the_accepted_values_of_the_unset_parameters_and_the_campaign_settings(tmp_path):
    runs = [
        {"campaign": {"duration": 2.0}, "sea": {"spectrum": "jonswap", "gamma": [3], "repeat_period": [300.0]},
         "current": {"keel_depth": [1e30, 1e-30, 3]}, "solver": {"node_spacing": [1e30, 3]}},
        {"campaign": {"duration": 2.0}, "sea": {"displaced_kinematics": True}},
        {"campaign": {"duration": 2.0}, "current": {"profile": [[1, 2]]}},
        {"campaign": {"duration": 2.0}, "current": {"shape": "power-law", "profile_depth": [1e30, 1e-30, 3]}},
        {"campaign": {"name": "abc", "seed": 0, "duration": 3, "spinup": 0}, "output": {"spectral_interval": 1e-30}},
        {"campaign": {"seed": 3, "duration": 2.0, "spinup": 1e-30}, "sea": {"spectrum": "jonswap", "realizations": 3}},
        {"campaign": {"duration": 2.0}, "fatigue": {"wohler_exponents": [1, 2], "gate": 0, "reference_cycles": 1e30}},
        {"campaign": {"duration": 2.0}, "fatigue": {"gate": 1e-30, "reference_cycles": 1e-30, "curve": "DNV-D-seawater-cp",
                                                     "stress_per_newton": 0, "stress_per_radian": 1e30}},
        {"campaign": {"duration": 2.0}, "fatigue": {"reference_cycles": 3, "curve": "DNV-D-seawater-cp",
                                                     "stress_per_newton": 1e-30, "stress_per_radian": 3}},
        {"campaign": {"duration": 2.0}, "fatigue": {"curve": "DNV-D-seawater-cp", "stress_per_newton": 1e30, "stress_per_radian": 0}},
    ]
    expected_cases = [6, 1, 1, 3, 1, 3, 1, 1, 1, 1]
    for number, (sections, cases) in enumerate(zip(runs, expected_cases)):
        path = write_campaign(tmp_path / str(number), sections)
        code, out, err = run_cli(["run", str(path), "-o", str(tmp_path / str(number) / "out"), "--no-progress"])
        assert code == 0, (sections, err)
        assert tlp_ti.open_results(tmp_path / str(number) / "out" / "results.nc").sizes["case"] == cases


@pytest.mark.parametrize("option", ["--chunk-size", "--workers", "-o"])
def test_campaign_options(tmp_path, option):
    path = write_campaign(tmp_path, {"campaign": {"duration": 2.0}})
    for label, (text, _, _) in VALUES.items():
        out = tmp_path / label
        arguments = ["run", str(path), "--no-progress", f"{option}={text}"]
        if option != "-o":
            arguments += ["-o", str(out)]
        elif label != "empty":
            continue  # any other text is a folder's name
        if label == "number":
            if option == "--workers":
                continue  # three worker processes: tests/test_campaign_faults.py runs clusters
            code, _, err = run_cli(arguments)
            assert code == 0, err
            continue
        code, _, err = run_cli(arguments)
        assert code == 2 and "Traceback" not in err and option in err and not out.exists(), (label, err)


# Every option of the other commands, with every value class: argparse's own refusal (exit 2,
# the option named), the command's (exit 2, the option named, nothing written), or a finished run.
OPTION_ACCEPTS = {
    ("report", "--capacity"): POSITIVE,
    ("fatigue", "--curve"): set(),
    ("fatigue", "--stress-per-newton"): NON_NEGATIVE,
    ("fatigue", "--stress-per-radian"): NON_NEGATIVE,
    ("fatigue", "--thickness"): {"tiny"},
    ("site", "--model"): set(),
    ("site", "--method"): set(),
    ("site", "--return-period"): {"number"},
    ("site", "--state-duration"): set(),  # a bare 3 says no unit: "3h" is asked for
    ("site", "--points"): set(),
    ("site", "--steepness-limit"): set(),
    ("paper", "--arch"): set(),
}


@pytest.fixture(scope="module")
def option_inputs(tmp_path_factory):
    """The files each command reads: a short campaign's folder, a results file with cycle counts,
    the first three years of the benchmark record A."""
    import gzip

    folder = tmp_path_factory.mktemp("option_inputs")
    campaign = write_campaign(folder, {"campaign": {"duration": 2.0}, "tether": {"length": [500.0, 600.0]}})
    assert run_cli(["run", str(campaign), "-o", str(folder / "campaign"), "--no-progress"])[0] == 0
    counted = tlp_ti.simulate([tlp_ti.paper_case(**{"solver.nodes": 20})], duration=40.0, history=False, fatigue=True)
    tlp_ti.write_netcdf(counted, folder / "counted.nc")
    lines = gzip.open(Path(__file__).parents[1] / "studies" / "data" / "ec_benchmark_A.txt.gz", "rt").read().splitlines()
    (folder / "record.txt").write_text("\n".join(lines[: 3 * 8766]) + "\n")
    return {"report": [str(folder / "campaign")], "fatigue": [str(folder / "counted.nc")], "site": [str(folder / "record.txt")], "paper": []}


@pytest.mark.parametrize("command, option", sorted(OPTION_ACCEPTS))
def test_command_options(tmp_path, option_inputs, command, option):
    accepted = OPTION_ACCEPTS[(command, option)]
    for label, (text, _, _) in VALUES.items():
        out = tmp_path / (f"{label}.nc" if command == "fatigue" else label)
        arguments = [command, *option_inputs[command], f"{option}={text}"]
        if command == "fatigue":
            # one stress factor given, unless it is the option tried (both zero is refused)
            other = "--stress-per-radian=1000" if option == "--stress-per-newton" else "--stress-per-newton=2e-4"
            arguments += [other, "-o", str(out)]
        if command == "site":
            arguments += ["-o", str(out)]
        if command == "paper":
            arguments += ["-o", str(out), "--no-progress", "--duration", "0.5", "--set", "solver.nodes=10"]
        code, _, err = run_cli(arguments)
        assert "Traceback" not in err, (label, err)
        if label in accepted:
            assert code == 0, (label, err)
        else:
            assert code == 2 and option in err, (label, code, err)
            assert not out.exists(), (label, "written although refused")
