"""Command-line conventions: help everywhere, `tlp-ti list`, "did you mean" for --set keys,
`run --dry-run` (which writes nothing) and the examples shipped as package data."""

import hashlib
from pathlib import Path

import pytest

from tlp_ti import examples
from tlp_ti.campaigns.config import ALL_KEYS, SITE_KEYS, load_campaign
from tlp_ti.cli import COMMANDS, main, parameter_rows
from tlp_ti.errors import ParameterError
from tlp_ti.physics.case import paper_case
from tlp_ti.reliability.fatigue import PRESETS as CURVES

REPOSITORY = Path(__file__).resolve().parents[1]


def run(arguments, capsys):
    code = main(arguments)
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code, out, err


@pytest.mark.parametrize("command", [None, *COMMANDS])
def test_help_of_every_command_exits_0_and_shows_defaults(command, capsys):
    with pytest.raises(SystemExit) as done:
        main(["--help"] if command is None else [command, "--help"])
    assert done.value.code == 0
    text = capsys.readouterr().out
    assert "usage: tlp-ti" in text
    assert "%(default)s" not in text  # every placeholder was filled
    if command in ("paper", "run", "site", "fatigue"):
        assert "(default: " in text


def test_help_lists_the_choices_from_the_registries(capsys):
    from tlp_ti.engine.runtime import ARCHES
    from tlp_ti.reliability.site import CONTOUR_METHODS, JOINT_MODELS

    for command, choices in (("paper", ARCHES), ("site", JOINT_MODELS + CONTOUR_METHODS), ("run", tuple(examples.names(examples.CAMPAIGN)))):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        text = " ".join(capsys.readouterr().out.split())
        assert all(choice in text for choice in choices), (command, text)


def table(out: str) -> dict:
    """First column -> the rest of the line's columns, of `tlp-ti list` output."""
    lines = out.splitlines()
    rows = {}
    for line in lines[1:]:
        cells = [cell for cell in line.split("  ") if cell.strip()]
        rows.setdefault(cells[0].strip(), []).append([cell.strip() for cell in cells[1:]])
    return rows


def test_list_parameters_shows_every_key_with_its_default_and_range(capsys):
    code, out, _ = run(["list", "parameters"], capsys)
    assert code == 0
    rows = table(out)
    for key in paper_case().parameter_names() + ALL_KEYS + [f"site.{name}" for name in SITE_KEYS]:
        assert key in rows, key
    (length,) = rows["tether.length"]
    assert length[:2] == ["600", "a finite number > 0 m"] and "campaign" in length[2]
    assert rows["solver.cfl"][0][:2] == ["0.9", "a finite number > 0 and <= 1"]
    assert rows["sea.spectrum"][0][1] == "one of 'regular', 'jonswap', 'pierson-moskowitz', 'table', 'components'"
    assert rows["campaign.duration"][0][0] == "3600" and rows["campaign.models"][0][0] == "[curved, straight]"
    # the paper's and a campaign's output sections differ: both are listed
    assert sorted(row[0] for row in rows["output.history_interval"]) == ["-", "0.25"]
    # a campaign sets the sea's seed itself: not a key of a campaign file
    assert "campaign" not in rows["sea.seed"][0][-1]


def test_the_listed_ranges_are_the_checks_themselves():
    """Each listed requirement is what the library says when it refuses a value."""
    rows = {(key, used): (default, allowed) for key, default, allowed, used in parameter_rows()[1]}
    with pytest.raises(ParameterError) as refused:
        paper_case().with_values({"tether.count": 0})
    assert rows[("tether.count", "case, paper, campaign")][1] == refused.value.requirement
    with pytest.raises(ParameterError) as refused:
        paper_case().with_values({"sea.gamma": 9.0})
    assert rows[("sea.gamma", "case, paper, campaign")][1] == "a finite number " + refused.value.requirement
    assert rows[("tether.tension", "case, paper, campaign")][0] == f"{paper_case().tether.tension:g}"


def test_list_curves_and_presets(capsys):
    code, out, _ = run(["list", "curves"], capsys)
    assert code == 0
    rows = table(out)
    assert set(rows) == set(CURVES)
    m, log_a, m2, log_a2, knee, source = rows["DNV-D-seawater-cp"][0]
    assert (m, log_a, m2, log_a2) == ("3", "11.764", "5", "15.606")
    assert knee == "1e+06 cycles at 83.37 MPa" and source.startswith("DNV-RP-C203")
    assert rows["DNV-D-free-corrosion"][0][2:5] == ["-", "-", "-"]
    code, out, _ = run(["list", "presets"], capsys)
    assert code == 0
    (hull,) = table(out)["simiu-carasso-1985"]
    assert hull[:3] == ["4.5e+07", "20", "35"]


def test_list_examples_gives_installed_paths_that_exist(capsys):
    code, out, _ = run(["list", "examples"], capsys)
    assert code == 0
    rows = table(out)
    assert set(rows) == set(examples.EXAMPLES) == {"depth_sweep", "site_campaign", "A", "C", "north-sea"}
    for name, ((kind, _, path),) in rows.items():
        assert kind == examples.EXAMPLES[name].kind
        assert Path(path) == examples.path(name) and Path(path).is_file()


@pytest.mark.parametrize("topic, hint", [("paramters", "did you mean parameters?"), ("curve", "did you mean curves?"), ("zzz", "")])
def test_an_unknown_list_topic_exits_2(topic, hint, capsys):
    code, _, err = run(["list", topic], capsys)
    assert code == 2
    assert "list topic must be one of parameters, presets, curves, examples" in err and hint in err


def test_list_without_a_topic_names_the_topics(capsys):
    code, out, _ = run(["list"], capsys)
    assert code == 0 and list(table(out)) == ["parameters", "presets", "curves", "examples"]


@pytest.mark.parametrize(
    "setting, suggestion",
    [
        ("tether.lenght=500", "did you mean tether.length?"),
        ("sea.peak_perod=3", "did you mean sea.peak_period?"),
        ("output.duraton=30", "did you mean output.duration?"),
        ("platform.mas=1e7", "did you mean platform.mass?"),
    ],
)
def test_a_mistyped_set_key_gets_the_nearest_key(tmp_path, capsys, setting, suggestion):
    code, _, err = run(["paper", "-o", str(tmp_path / "out"), "--set", setting], capsys)
    assert code == 2
    assert setting.split("=")[0] in err and suggestion in err
    assert not (tmp_path / "out").exists()


def test_dry_run_prints_the_plan_and_writes_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "sweep"
    code, text, _ = run(["run", str(REPOSITORY / "studies" / "depth_sweep.toml"), "-o", str(out), "--chunk-size", "40", "--dry-run"], capsys)
    assert code == 0
    assert not out.exists() and list(tmp_path.iterdir()) == []
    assert "cases: 120 cases (4 tether.length x 3 sea.peak_period x 10 sea.realizations)" in text
    assert "swept keys (size): tether.length 4, sea.peak_period 3, sea.realizations 10" in text
    assert "sampled per case: tether.drag_coefficient (uniform)" in text
    assert "chunks: 3 of 40 cases," in text
    # 3600 s at 0.5 s: 7201 samples; the 300 m tether steps 3 times a sample, the 2000 m one 18 times
    assert "time steps per case: 21,601 to 129,601 (7,201 samples)" in text
    assert "per chunk at most" in text and "of merged results" in text
    code, text, _ = run(["run", str(REPOSITORY / "studies" / "depth_sweep.toml"), "--chunk-size", "50", "--dry-run"], capsys)
    assert code == 0 and "chunks: 3 of 50 cases (the last 20)," in text
    assert list(tmp_path.iterdir()) == []


def test_dry_run_memory_is_preflights_estimate(tmp_path, capsys):
    from tlp_ti.campaigns.config import STATISTICS_INTERVAL
    from tlp_ti.campaigns.runner import CHUNK_MEMORY_BUDGET
    from tlp_ti.engine.preflight import format_bytes, run_size

    campaign = tmp_path / "small.toml"
    campaign.write_text('[campaign]\nduration = 60.0\n[tether]\nlength = [300.0, 600.0, 900.0]\n[solver]\nnodes = 20\n')
    code, text, _ = run(["run", str(campaign), "--chunk-size", "2", "--dry-run"], capsys)
    assert code == 0
    cases = [case for case, _ in map(load_campaign(campaign).case, range(3))]
    settings = dict(history=False, spectral_interval=1.0, memory_budget=CHUNK_MEMORY_BUDGET, fatigue=False)
    chunk = max(run_size(part, ("curved", "straight"), 60.0, STATISTICS_INTERVAL, **settings).bytes for part in (cases[:2], cases[2:]))
    merged = 3 * run_size(cases[:1], ("curved", "straight"), 60.0, STATISTICS_INTERVAL, **settings).parts["results"]
    assert f"memory: {format_bytes(chunk)} per chunk at most, {format_bytes(merged)} of merged results" in text
    assert "chunks: 2 of 2 cases (the last 1)" in text and "statistics only" in text
    assert sorted(path.name for path in tmp_path.iterdir()) == ["small.toml"]


@pytest.mark.parametrize(
    "arguments, named",
    [
        (["--chunk-size", "0"], "--chunk-size: must be an integer >= 1"),
        (["--workers", "0"], "--workers must be an integer from 1"),
        (["--scheduler", "nowhere://x"], "--scheduler must be a Dask scheduler address"),
        (["-o", ""], "-o/--output must be a folder path"),
    ],
)
def test_dry_run_refuses_bad_input_as_a_run_does(tmp_path, capsys, arguments, named):
    code, _, err = run(["run", str(REPOSITORY / "studies" / "depth_sweep.toml"), "--dry-run", *arguments], capsys)
    assert code == 2 and named in err


def test_dry_run_refuses_a_bad_campaign_file_and_a_run_that_cannot_fit(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[tether]\nlenght = 500.0\n")
    code, _, err = run(["run", str(bad), "--dry-run"], capsys)
    assert code == 2 and "tether.lenght: is not a known key (did you mean tether.length?)" in err
    huge = tmp_path / "huge.toml"
    huge.write_text("[campaign]\nduration = 1e9\n[output]\nhistory_interval = 0.01\n")
    code, _, err = run(["run", str(huge), "--dry-run"], capsys)
    assert code == 2 and "output.history_interval" in err
    assert sorted(path.name for path in tmp_path.iterdir()) == ["bad.toml", "huge.toml"]


def test_run_needs_an_output_folder_unless_dry_run(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(["run", "--example", "depth_sweep"], capsys)
    assert code == 2 and "-o/--output must be given" in err
    assert list(tmp_path.iterdir()) == []


def test_examples_path_names_the_allowed_names():
    assert examples.path("depth_sweep").name == "depth_sweep.toml"
    assert examples.path("A", examples.RECORD).name == "ec_benchmark_A.txt.gz"
    with pytest.raises(ParameterError) as refused:
        examples.path("depth_swep")
    assert refused.value.key == "example"
    assert "one of depth_sweep, site_campaign, A, C, north-sea (did you mean depth_sweep?)" in str(refused.value)
    with pytest.raises(ParameterError, match="a shipped campaign: one of depth_sweep, site_campaign, got 'A'"):
        examples.path("A", examples.CAMPAIGN)


def test_the_studies_use_the_shipped_files_themselves():
    """One copy: studies/ links to the package's examples."""
    for name, study in (("depth_sweep", "depth_sweep.toml"), ("site_campaign", "site_campaign.toml"), ("A", "data/ec_benchmark_A.txt.gz"), ("C", "data/ec_benchmark_C.txt.gz")):
        assert (REPOSITORY / "studies" / study).resolve() == examples.path(name).resolve()
    # a campaign's identity is its text's digest: the same file read by either path resumes the same run
    assert load_campaign(REPOSITORY / "studies" / "depth_sweep.toml").identity == load_campaign(examples.path("depth_sweep")).identity


def test_the_shipped_site_campaign_finds_its_record_beside_it(capsys):
    campaign = load_campaign(examples.path("site_campaign"))
    assert campaign.site.digest == hashlib.sha256(examples.path("A").read_bytes()).hexdigest()
    code, text, _ = run(["run", "--example", "site_campaign", "--dry-run"], capsys)
    assert code == 0 and f"({examples.path('site_campaign')})" in text
    assert "x 141 site sea states x 5 site.seeds" in text


@pytest.mark.parametrize(
    "arguments, named",
    [
        (["--example", "depth_swep"], "--example must be the name of a shipped campaign: one of depth_sweep, site_campaign (did you mean depth_sweep?)"),
        (["--example", "A"], "--example must be the name of a shipped campaign"),
        ([], "FILE must be given, or else --example NAME"),
        (["studies/depth_sweep.toml", "--example", "depth_sweep"], "--example must be left out where FILE is given"),
    ],
)
def test_run_example_names_are_checked(tmp_path, capsys, arguments, named):
    code, _, err = run(["run", *arguments, "-o", str(tmp_path / "out")], capsys)
    assert code == 2 and named in err
    assert not (tmp_path / "out").exists()


def test_site_example_fits_the_shipped_record(tmp_path, capsys):
    code, text, _ = run(["site", "--example", "A", "--return-period", "100", "--points", "16", "-o", str(tmp_path / "A")], capsys)
    assert code == 0
    assert str(examples.path("A")) in text and "100-year iform contour (omae2020): largest Hs 11." in text
    assert (tmp_path / "A" / "site.nc").is_file()
    code, _, err = run(["site", "--example", "depth_sweep", "-o", str(tmp_path / "B")], capsys)
    assert code == 2 and "--example must be the name of a shipped site record: one of A, C" in err
    assert not (tmp_path / "B").exists()


def test_package_data_is_declared_for_every_example():
    """What the wheel ships: pyproject's package-data patterns match every example's file."""
    import fnmatch
    import sys

    if sys.version_info >= (3, 11):
        import tomllib
    else:
        import tomli as tomllib
    patterns = tomllib.loads((REPOSITORY / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["tlp_ti.examples"]
    for example in examples.EXAMPLES.values():
        assert any(fnmatch.fnmatch(example.file, pattern) for pattern in patterns), example.file


def test_a_reader_that_stops_early_gets_no_error_message():
    """``tlp-ti list parameters | head -1``: the closed pipe ends the command quietly. The pipe is
    made smaller than the listing (Linux: F_SETPIPE_SZ), so the command does write to it closed."""
    import fcntl
    import os
    import subprocess
    import sys

    read_end, write_end = os.pipe()
    fcntl.fcntl(write_end, getattr(fcntl, "F_SETPIPE_SZ", 1031), 4096)
    process = subprocess.Popen([sys.executable, "-m", "tlp_ti", "list", "parameters"], stdout=write_end, stderr=subprocess.PIPE)
    os.close(write_end)
    with os.fdopen(read_end, "rb") as reader:
        assert reader.readline().startswith(b"key")
    error = process.stderr.read().decode()
    process.wait(timeout=600)
    assert "Traceback" not in error and "Broken pipe" not in error, error
