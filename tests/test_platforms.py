"""Platforms from files and the presets: the paper's file rebuilds the built-in hull bit for bit,
each preset holds its published numbers, its surge period and its curved/straight comparison, and
bad platform files are refused by name (exit 2), never with a traceback."""

import hashlib
import math
import re
from pathlib import Path

import numpy as np
import pytest

import tlp_ti
from tlp_ti.analysis import harmonic_response
from tlp_ti.physics.platform import PACKAGED, PRESETS, MorisonElement, load_platform, preset_definition

from helpers import run_cli

RHO = 1025.0
G = 9.80665


def built_in_paper_hull(slices: int):
    """The paper's hull exactly as the package built it in code before platform files existed."""
    radius = 20.0 / 2
    height = 35.0 / slices
    half_spacing = 67.0 / 2
    elements = []
    for x in (-half_spacing, -half_spacing, half_spacing, half_spacing):
        for index in range(slices):
            elements.append(
                MorisonElement(
                    x=x, depth=(index + 0.5) * height, volume=math.pi * radius**2 * height, area=20.0 * height,
                    drag_coefficient=0.6, inertia_coefficient=1.8, height=height,
                )
            )
    return tuple(elements)


@pytest.mark.parametrize("slices", [5, 1, 2, 7, 20])
def test_the_paper_file_rebuilds_the_built_in_hull_bit_for_bit(slices):
    platform = tlp_ti.simiu_carasso_1985(slices_per_column=slices)
    expected = built_in_paper_hull(slices)
    assert len(platform.elements) == len(expected)
    for got, want in zip(platform.elements, expected):
        for name in ("x", "depth", "volume", "area", "drag_coefficient", "inertia_coefficient", "height"):
            assert getattr(got, name).hex() == getattr(want, name).hex(), name
    assert platform.mass == 4.5e7 and platform.preset == "simiu-carasso-1985" and platform.file is None


def test_the_paper_preset_and_its_file_give_the_default_case():
    default = tlp_ti.paper_case()
    assert tlp_ti.paper_case(**{"platform.preset": "simiu-carasso-1985"}) == default
    from_file = tlp_ti.paper_case(**{"platform.file": str(PACKAGED / "simiu-carasso-1985.toml")})
    assert from_file.platform.elements == default.platform.elements and from_file.platform.mass == default.platform.mass
    assert from_file.tether == default.tether and from_file.sea == default.sea
    assert from_file.platform.file == str((PACKAGED / "simiu-carasso-1985.toml").resolve())


def test_the_presets_are_listed_with_the_paper_first():
    assert list(PRESETS) == ["simiu-carasso-1985", "issc-tlp", "mit-nrel-tlp"]
    for name in PRESETS:
        assert (PACKAGED / f"{name}.toml").is_file()
        assert "Not published" in (PACKAGED / f"{name}.toml").read_text() or name == "simiu-carasso-1985"


def test_the_issc_tlp_holds_its_published_numbers():
    definition = preset_definition("issc-tlp")
    platform = definition.platform
    # 54 500 t displacement, 40 500 t mass, 35 m draft in 450 m of water
    assert RHO * platform.displaced_volume / 1e3 == pytest.approx(54500.0, rel=0.002)
    assert platform.mass == 4.05e7
    assert platform.keel_depth == pytest.approx(35.0)
    assert definition.water_depth == 450.0 and definition.tether["length"] == 450.0 - 35.0
    columns = sorted({(e.x) for e in platform.elements if e.height == 7.0})
    assert columns == [-43.125, 43.125]  # 86.25 m apart
    column_volume = sum(e.volume for e in platform.elements if e.height == 7.0)
    assert column_volume == pytest.approx(4 * math.pi * (16.87 / 2) ** 2 * 35.0)
    pontoon_volume = platform.displaced_volume - column_volume
    assert pontoon_volume == pytest.approx(4 * 7.5 * 10.5 * (86.25 - 16.87))
    # Ca = 1 on the columns, 1.595 of the volume on the two pontoons broadside to the surge
    assert platform.added_mass(RHO) == pytest.approx(RHO * (column_volume + 1.595 * pontoon_volume / 2))
    assert definition.tether_count == 16 and [g.count for g in definition.groups] == [4, 4, 4, 4]
    buoyancy_less_weight = (RHO * platform.displaced_volume - platform.mass) * G
    assert buoyancy_less_weight == pytest.approx(16 * definition.tether["tension"], rel=0.001)


def test_the_mit_nrel_tlp_holds_the_openfast_inputs():
    definition = preset_definition("mit-nrel-tlp")
    platform = definition.platform
    assert platform.displaced_volume == pytest.approx(12179.6, rel=0.001)  # HydroDyn PtfmVol0
    assert platform.mass == 8600410.0 + 350000.0 + 347460.0  # platform, rotor-nacelle, tower
    assert platform.keel_depth == pytest.approx(47.89) and definition.water_depth == 200.0
    assert platform.added_mass(RHO) == pytest.approx(RHO * platform.displaced_volume)
    tether = definition.tether
    assert definition.tether_count == 8
    assert {(g.x, g.y) for g in definition.groups} == {(27.0, 0.0), (0.0, -27.0), (-27.0, 0.0), (0.0, 27.0)}
    assert (tether["diameter"], tether["mass_per_length"], tether["tension"]) == (0.127, 116.027, 3.83e6)
    # the stretched length that spans keel to sea floor: 151.73 m unstretched, EA 1.5e9 N
    assert tether["length"] == pytest.approx(200.0 - 47.89)
    assert tether["length"] == pytest.approx(151.73 * (1 + 3.83e6 / 1.5e9), abs=0.01)
    # buoyancy less weight is the fairlead tension, 3.91 MN; the mean along the tendon, 3.83 MN,
    # is what the string carries: the difference is half the tendon's weight in water
    fairlead = (RHO * platform.displaced_volume - platform.mass) * G / 8
    wet_weight = (tether["mass_per_length"] - RHO * math.pi * tether["diameter"] ** 2 / 4) * G * tether["length"]
    assert fairlead == pytest.approx(3.91e6, rel=0.003)
    assert fairlead - wet_weight / 2 == pytest.approx(3.83e6, rel=0.003)


def test_a_preset_sets_the_tethers_and_the_depth_and_later_values_override_them():
    case = tlp_ti.paper_case(**{"platform.preset": "mit-nrel-tlp"})
    assert (case.tether.count, case.tether.length, case.tether.tension, case.sea.water_depth) == (8, 152.11, 3.83e6, 200.0)
    assert case.tether.loading == "none"  # not a platform's property: untouched
    # values given with the preset win, whatever their order
    for values in ({"tether.tension": 4e6, "platform.preset": "mit-nrel-tlp"}, {"platform.preset": "mit-nrel-tlp", "tether.tension": 4e6}):
        assert tlp_ti.paper_case().with_values(values).tether.tension == 4e6
    heavier = tlp_ti.paper_case(**{"platform.preset": "issc-tlp", "platform.mass": 4.1e7})
    assert heavier.platform.mass == 4.1e7 and heavier.tether.count == 16
    # slices alone rebuild the current hull and keep its mass; a new preset resets everything
    sliced = heavier.with_values({"platform.slices_per_column": 2})
    assert sliced.platform.mass == 4.1e7 and sliced.platform.preset == "issc-tlp" and sliced.tether.count == 16
    assert sliced.platform.displaced_volume == pytest.approx(heavier.platform.displaced_volume)
    back = sliced.with_values({"platform.preset": "simiu-carasso-1985"})
    assert back == tlp_ti.paper_case()


def test_a_file_platform_rebuilds_from_its_file(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text((PACKAGED / "issc-tlp.toml").read_text().replace('name = "issc-tlp"', 'name = "mine"'))
    case = tlp_ti.paper_case(**{"platform.file": str(path)})
    assert case.platform.preset == "mine" and case.platform.file == str(path.resolve())
    finer = case.with_values({"platform.slices_per_column": 10})
    assert finer.platform.file == str(path.resolve()) and len(finer.platform.elements) == len(case.platform.elements) + 20


def test_a_preset_and_a_file_together_are_refused():
    with pytest.raises(tlp_ti.ParameterError, match="^platform.file must be left out where platform.preset is given"):
        tlp_ti.paper_case(**{"platform.preset": "issc-tlp", "platform.file": str(PACKAGED / "issc-tlp.toml")})


def _free_decay_cases():
    still = {"sea.wave_height": 0.0, "current.surface_speed": 0.0, "current.keel_speed": 0.0, "initial.surge": 1.0, "solver.nodes": 30}
    return [tlp_ti.paper_case(**{"platform.preset": name, **still}) for name in PRESETS]


def _zero_crossing_period(time, signal):
    sign = np.sign(signal)
    index = np.where((sign[:-1] > 0) & (sign[1:] <= 0))[0]
    crossings = time[index] - signal[index] * (time[index + 1] - time[index]) / (signal[index + 1] - signal[index])
    return float(np.diff(crossings).mean())


def test_the_surge_period_of_each_preset_is_the_straight_model_formula():
    """T = 2 pi sqrt((M + A) L / (n T)) against 3.2 periods of free decay from 1 m in still water;
    the curved tethers' own inertia lengthens it by under 1 %."""
    cases = _free_decay_cases()
    periods = [2 * math.pi * math.sqrt((c.platform.mass + c.platform_added_mass) / c.tether.straight_stiffness()) for c in cases]
    assert [round(p, 1) for p in periods] == [109.6, 104.0, 65.3]
    ds = tlp_ti.simulate(cases, duration=3.2 * max(periods), models=("straight", "curved"), history_interval=0.1)
    for index, period in enumerate(periods):
        straight = _zero_crossing_period(ds.time.values, ds.surge.sel(model="straight").isel(case=index).values)
        curved = _zero_crossing_period(ds.time.values, ds.surge.sel(model="curved").isel(case=index).values)
        assert straight == pytest.approx(period, rel=1e-3)
        assert 1.0 < curved / straight < 1.01


# The design waves (H m, T s): the paper's 25 m / 15 s for the paper's platform and the ISSC TLP
# (which publishes none), and for the MIT/NREL TLP the largest wave to be expected in 3 h of the
# sea of its OpenFAST regression test (Hs 6 m, Tp 10 s): 1.86 Hs at Tp.
DESIGN_WAVES = {"simiu-carasso-1985": (25.0, 15.0), "issc-tlp": (25.0, 15.0), "mit-nrel-tlp": (11.2, 10.0)}


def _design_wave_amplification(nodes=30, duration=270.0):
    cases = [
        tlp_ti.paper_case(**{"platform.preset": name, "sea.wave_height": h, "sea.wave_period": t, "solver.nodes": nodes})
        for name, (h, t) in DESIGN_WAVES.items()
    ]
    periods = [t for _, t in DESIGN_WAVES.values()]
    ds = tlp_ti.simulate(cases, duration=duration, models=("curved", "straight"), history_interval=0.25)
    import xarray as xr

    response = harmonic_response(ds, period=xr.DataArray(periods, dims="case"))
    return cases, periods, response


def test_each_preset_at_its_design_wave_at_reduced_size():
    """The paper study's check, 30 nodes and 270 s: the curved tethers' restoring force over the
    straight model's. The paper's platform keeps its 3.4; the ISSC TLP's shorter tethers give 2.1;
    the MIT/NREL TLP's short stiff tendons are the null test: within 10 % of 1, and where they
    differ it is the tendon's own inertia, the taut string's k L cot(k L) (k = w / c)."""
    cases, periods, response = _design_wave_amplification()
    curved = response.amplification.sel(model="curved").values
    straight = response.amplification.sel(model="straight").values
    np.testing.assert_allclose(straight, 1.0, atol=1e-6)
    paper, issc, mit = curved
    assert paper == pytest.approx(3.39, abs=0.05)
    assert issc == pytest.approx(2.06, abs=0.06)
    assert abs(mit - 1.0) < 0.10
    case, period = cases[2], periods[2]
    kl = 2 * math.pi / period * case.tether.length / case.tether.wave_speed(case.sea.water_density)
    assert mit == pytest.approx(kl / math.tan(kl), rel=0.03)


# Bad platform files ----------------------------------------------------------------------------

ISSC = (PACKAGED / "issc-tlp.toml").read_text()


def _mutations():
    """(description, text, the field the refusal must name)."""
    rows = [
        ("negative diameter", ISSC.replace("diameter = 16.87", "diameter = -16.87", 1), "column[1].diameter"),
        ("diameter in mm: overlapping columns", ISSC.replace("diameter = 16.87", "diameter = 16870.0", 1), "column[1].diameter"),
        ("overlapping columns", ISSC.replace("x = 43.125\ny = -43.125", "x = -40.0\ny = -43.125", 1), "column[3].x"),
        ("mass in tonnes", ISSC.replace("mass = 4.05e7", "mass = 4.05e4"), "tether.tension"),
        ("tension in kN", ISSC.replace("tension = 8.57e6", "tension = 8.57e3"), "tether.tension"),
        ("a column that does not exist", ISSC.replace("column = 4\n", "column = 5\n"), "tether.group[4].column"),
        ("tether longer than the water", ISSC.replace("length = 415.0", "length = 450.0"), "tether.length"),
        ("keel below the sea floor", ISSC.replace("water_depth = 450.0", "water_depth = 30.0"), "platform.water_depth"),
        ("unknown key", ISSC.replace("draft = 35.0", "draught = 35.0", 1), "column[1].draught"),
        ("unknown section", ISSC + "\n[hull]\nx = 1\n", "hull"),
        ("text for a number", ISSC.replace("width = 7.5", 'width = "7.5"', 1), "pontoon[1].width"),
        ("bool for a number", ISSC.replace("mass = 4.05e7", "mass = true"), "platform.mass"),
        ("nan", ISSC.replace("mass = 4.05e7", "mass = nan"), "platform.mass"),
        ("missing draft", ISSC.replace("draft = 35.0\n", "", 1), "column[1].draft"),
        ("missing tethers", ISSC[: ISSC.index("[tether]")], "tether"),
        ("no groups", ISSC[: ISSC.index("[[tether.group]]")], "tether.group"),
        ("zero tethers in a group", ISSC.replace("count = 4", "count = 0", 1), "tether.group[1].count"),
        ("a point of three numbers", ISSC.replace("start = [-43.125,", "start = [0.0, -43.125,", 1), "pontoon[1].start"),
        ("a pontoon of no length", re.sub(r"end = \[-43\.125, 34\.69\]", "end = [-43.125, -34.69]", ISSC, count=1), "pontoon[1].end"),
        ("inertia coefficient below 1", ISSC.replace("inertia_coefficient = 2.0", "inertia_coefficient = 0.5", 1), "column[1].inertia_coefficient"),
        ("check_balance not a bool", ISSC.replace("slices_per_column = 5", "check_balance = 1"), "platform.check_balance"),
        ("bad TOML", ISSC.replace("[platform]", "[platform"), "platform.file"),
        ("not UTF-8", None, "platform.file"),
        ("an element above the surface", ISSC + "\n[[element]]\nx = 0.0\ndepth = 1.0\nvolume = 1.0\narea = 1.0\n"
         "drag_coefficient = 1.0\ninertia_coefficient = 2.0\nheight = 5.0\n", "element[1].height"),
    ]
    return rows


@pytest.mark.parametrize("description, text, field", _mutations(), ids=[row[0] for row in _mutations()])
def test_bad_platform_files_are_refused_naming_the_field(tmp_path, description, text, field):
    path = tmp_path / "bad.toml"
    if text is None:
        path.write_bytes(b'name = "\xff"\n')
    else:
        path.write_text(text)
    with pytest.raises(tlp_ti.ParameterError) as refused:
        tlp_ti.paper_case(**{"platform.file": str(path)})
    assert refused.value.key.startswith("platform.file")
    assert field in refused.value.key, (description, str(refused.value))


def test_unknown_keys_suggest_the_nearest(tmp_path):
    path = tmp_path / "typo.toml"
    path.write_text(ISSC.replace("bottom_depth = 35.0", "bottom_dept = 35.0", 1))
    with pytest.raises(tlp_ti.ParameterError, match=r"pontoon\[1\]\.bottom_dept must be a known key .*did you mean bottom_depth\?"):
        load_platform(path)


@pytest.mark.parametrize("value", ["", "no/such/file.toml", ".", 3, True, ["a"], {"a": 1}, math.nan])
def test_platform_file_values_that_are_no_file(value):
    with pytest.raises(tlp_ti.ParameterError) as refused:
        tlp_ti.paper_case(**{"platform.file": value})
    assert refused.value.key == "platform.file"


def test_fuzzed_platform_files_give_named_errors_never_a_traceback(tmp_path):
    """Values of the ISSC file (numbers, points, names) replaced in turn by values of the wrong sign,
    size or type: accepted or refused by a ParameterError that names the file, never anything else."""
    rng = np.random.default_rng(21)
    numbers = list(re.finditer(r"(?m)^(\w+) = ([^#\n]*[^#\s])", ISSC))
    replacements = ["-1.0", "0", "1e300", "inf", "-inf", "nan", '"x"', "[]", "{}", "false", "1e-300", "[1e308, -1e308]", "[[1]]", "10000000000000000000000"]
    path = tmp_path / "fuzz.toml"
    refused = 0
    for match in rng.permutation(len(numbers))[:60]:
        found = numbers[match]
        for text in rng.choice(replacements, 3, replace=False):
            path.write_text(ISSC[: found.start(2)] + text + ISSC[found.end(2):])
            try:
                tlp_ti.paper_case(**{"platform.file": str(path)})
            except tlp_ti.ParameterError as error:
                assert error.key.startswith("platform.file"), str(error)
                refused += 1
    assert refused > 60


def test_the_command_line_refuses_a_bad_platform_file_with_exit_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(ISSC.replace("mass = 4.05e7", "mass = 4.05e4"))
    out = tmp_path / "out"
    code, _, err = run_cli(["paper", "-o", str(out), "--set", f"platform.file={bad}"])
    assert code == 2 and err.startswith("tlp-ti: error: platform.file ") and "tether.tension" in err
    assert "Traceback" not in err and not out.exists()
    code, _, err = run_cli(["paper", "-o", str(out), "--set", f"platform.file={tmp_path / 'none.toml'}"])
    assert code == 2 and "platform.file must be the path of a readable platform TOML file (no such file)" in err


def test_a_campaign_names_its_platform_file_relative_to_itself(tmp_path):
    folder = tmp_path / "campaign"
    folder.mkdir()
    (folder / "platforms").mkdir()
    (folder / "platforms" / "mine.toml").write_text(ISSC.replace("mass = 4.05e7", "mass = 4.05e4"))
    campaign = folder / "c.toml"
    campaign.write_text('[campaign]\nduration = 2.0\n[platform]\nfile = "platforms/mine.toml"\n')
    out = tmp_path / "out"
    code, _, err = run_cli(["run", str(campaign), "-o", str(out), "--no-progress"])
    assert code == 2 and f"{campaign}: platform.file " in err and "tether.tension" in err and not out.exists()
    (folder / "platforms" / "mine.toml").write_text(ISSC)
    from tlp_ti.campaigns.config import load_campaign

    loaded = load_campaign(campaign)
    case, _ = loaded.case(0)
    assert case.platform.mass == 4.05e7 and case.tether.count == 16 and case.sea.water_depth == 450.0
    assert Path(case.platform.file) == (folder / "platforms" / "mine.toml").resolve()


def test_the_documented_example_file_is_a_valid_platform():
    import tomllib

    from tlp_ti.physics.platform import parse_platform

    page = (Path(__file__).resolve().parents[1] / "docs" / "workflows" / "platforms.md").read_text()
    block, *snippets = re.findall(r"^```toml\n(.*?)^```", page, re.S | re.M)
    definition = parse_platform(tomllib.loads(block), file="platforms.md")
    assert definition.tether_count == 8 and definition.balance() == pytest.approx(1.0, abs=0.01)
    assert len(definition.platform.elements) == 2 * 5 + 4
    # the page's other snippets are [platform] keys a platform file takes
    from tlp_ti.physics.platform import PLATFORM_KEYS

    assert snippets
    for snippet in snippets:
        assert set(tomllib.loads(snippet)["platform"]) <= set(PLATFORM_KEYS), snippet


@pytest.mark.parametrize("preset, low, high", [("issc-tlp", 1.9, 2.2), ("mit-nrel-tlp", 0.9, 1.05)])
def test_the_paper_study_runs_for_each_preset_at_reduced_size(tmp_path, preset, low, high):
    """``tlp-ti paper`` with the preset at reduced size (30 nodes, 4 periods of the frequency study,
    no figures): it runs through, and its first finding is the design-wave comparison above."""
    out = tmp_path / "out"
    code, text, err = run_cli([
        "paper", "-o", str(out), "--set", f"platform.preset={preset}", "--set", "solver.nodes=30",
        "--set", "output.frequency_periods=4", "--set", "output.figures=false",
    ])
    assert code == 0, err
    row = text.split("| restoring-force amplitude")[1].splitlines()[0]
    ratio = float(row.rstrip(" |").rsplit("|", 1)[1])
    assert low < ratio < high
    coupled = tlp_ti.open_results(out / "paper_1985.nc")
    assert str(coupled.platform_preset.values[0]) == preset and float(coupled.sea_water_depth[0]) == preset_definition(preset).water_depth


def test_a_resumed_campaign_whose_platform_file_changed_is_refused(tmp_path):
    from tlp_ti.campaigns.config import load_campaign

    (tmp_path / "mine.toml").write_text(ISSC)
    campaign = tmp_path / "c.toml"
    campaign.write_text('[campaign]\nduration = 2.0\n[platform]\nfile = "mine.toml"\n[solver]\nnode_spacing = 50.0\n')
    plain = tmp_path / "plain.toml"
    plain.write_text("[campaign]\nduration = 2.0\n")
    # a campaign naming no platform file keeps the identity it always had: its text's digest
    assert load_campaign(plain).identity == hashlib.sha256(plain.read_text().encode()).hexdigest()
    before = load_campaign(campaign)
    assert before.references.count("platform.file mine.toml sha256 ") == 1
    out = tmp_path / "out"
    code, _, err = run_cli(["run", str(campaign), "-o", str(out), "--no-progress", "--chunk-size", "1"])
    assert code == 0, err
    code, _, err = run_cli(["run", str(campaign), "-o", str(out), "--no-progress", "--chunk-size", "1"])
    assert code == 0, err  # unchanged: resumes
    # the same platform with a comment added is another file, so another run
    (tmp_path / "mine.toml").write_text(ISSC + "\n# edited\n")
    assert load_campaign(campaign).identity != before.identity
    code, _, err = run_cli(["run", str(campaign), "-o", str(out), "--no-progress", "--chunk-size", "1"])
    assert code == 2 and f"{campaign}: platform.file: mine.toml has changed since it started" in err and "--fresh" in err
    assert "Traceback" not in err
    code, _, err = run_cli(["run", str(campaign), "-o", str(out), "--no-progress", "--chunk-size", "1", "--fresh"])
    assert code == 0, err
