"""Bad input is refused when a case or batch is built, with the parameter, the value and the range."""

import math

import pytest

import tlp_ti
from tlp_ti import engine

BAD_VALUES = [
    ("tether.length", 0.0, "tether.length must be > 0 m"),
    ("tether.count", 2.5, "tether.count must be an integer >= 1"),
    ("tether.count", 0, "tether.count must be an integer >= 1"),
    ("tether.mass_per_length", -300.0, "tether.mass_per_length must be > 0 kg/m"),
    ("tether.diameter", math.nan, "tether.diameter must be a finite number > 0 m"),
    ("tether.tension", -1e7, "tether.tension must be > 0 N, got -10000000.0"),
    ("tether.tension", math.inf, "tether.tension must be a finite number > 0 N"),
    ("tether.added_mass_coefficient", -0.5, "tether.added_mass_coefficient must be >= 0"),
    ("tether.drag_coefficient", "high", "tether.drag_coefficient must be a number >= 0"),
    ("platform.mass", 0.0, "platform.mass must be > 0 kg"),
    ("platform.preset", "hutton", "platform.preset must be one of 'simiu-carasso-1985'"),
    ("platform.slices_per_column", 0, "platform.slices_per_column must be an integer >= 1"),
    ("sea.spectrum", "jonswap-ish", "sea.spectrum must be one of 'regular', 'jonswap'"),
    ("sea.wave_height", -1.0, "sea.wave_height must be >= 0 m"),
    ("sea.wave_period", 0.0, "sea.wave_period must be > 0 s"),
    ("sea.water_depth", -600.0, "sea.water_depth must be > 0 m (or inf)"),
    ("sea.water_depth", 30.0, "sea.water_depth must be > the current's keel depth 35 m"),
    ("sea.water_density", math.nan, "sea.water_density must be a finite number > 0 kg/m^3"),
    ("sea.ramp_duration", -1.0, "sea.ramp_duration must be >= 0 s"),
    ("sea.displaced_kinematics", 1, "sea.displaced_kinematics must be true or false"),
    ("current.surface_speed", math.inf, "current.surface_speed must be a finite number m/s"),
    ("current.keel_depth", 0.0, "current.keel_depth must be > 0 m"),
    ("motion.period", -15.0, "motion.period must be > 0 s"),
    ("motion.amplitude", -8.0, "motion.amplitude must be >= 0 m"),
    ("solver.nodes", 2, "solver.nodes must be an integer >= 4 and <= 20000"),
    ("solver.cfl", 1.2, "solver.cfl must be > 0 and <= 1"),
    ("solver.time_step", 0.0, "solver.time_step must be > 0 s"),
    ("initial.surge", math.nan, "initial.surge must be a finite number m"),
    ("tether.tensoin", 1e7, "tether.tensoin must be a known parameter of tether: length, count"),
    ("tension", 1e7, "tension must be a parameter named section.name"),
]


@pytest.mark.parametrize("key, value, message", BAD_VALUES, ids=[f"{k}={v!r}" for k, v, _ in BAD_VALUES])
def test_bad_parameter_is_refused_with_its_name_value_and_range(key, value, message):
    with pytest.raises(tlp_ti.ParameterError) as error:
        tlp_ti.paper_case().with_values({key: value})
    assert message in str(error.value)
    assert error.value.key.startswith(key.split(".")[0])


def test_forced_time_step_beyond_stability_is_refused_with_the_limit():
    case = tlp_ti.paper_case()
    limit = case.stability_limit
    assert limit == pytest.approx(10.0 / case.tether.wave_speed(1025.0))
    with pytest.raises(tlp_ti.StabilityError) as error:
        case.with_values({"solver.time_step": 1.01 * limit})
    assert f"stability limit {limit:.6g} s" in str(error.value)
    # at the limit itself the step is accepted
    assert case.with_values({"solver.time_step": limit}).target_time_step == limit


def test_a_stable_forced_step_is_used_or_shortened_to_divide_the_output_interval():
    case = tlp_ti.paper_case(**{"solver.time_step": 0.03})
    packed = engine.pack([case], ("curved",), 10.0, 0.25)
    assert packed.time_step[0] == pytest.approx(0.25 / 9)
    assert packed.time_step[0] <= 0.03


@pytest.mark.parametrize(
    "settings, message",
    [
        ({"duration": -1.0}, "duration must be > 0 s"),
        ({"duration": math.nan}, "duration must be a finite number > 0 s"),
        ({"history_interval": 0.0}, "output.history_interval must be > 0"),
        ({"history_interval": 500.0}, "output.history_interval must be > 0 and <= 270"),
        ({"models": ["bent"]}, "models must be one of curved, straight, prescribed"),
        ({"models": []}, "models must be a non-empty list"),
        ({"models": ["curved", "curved"]}, "models must be a list without repeats"),
        ({"snapshot_times": [300.0]}, "output.snapshot_times[0] must be >= 0 and <= 270 s"),
        ({"snapshot_times": [10.0, 10.1]}, "output.snapshot_times must be times at least one history interval"),
        ({"engine": "fortran"}, "engine must be one of 'taichi', 'numpy'"),
    ],
)
def test_bad_run_settings_are_refused(settings, message):
    with pytest.raises(tlp_ti.ParameterError) as error:
        tlp_ti.simulate([tlp_ti.paper_case()], **settings)
    assert message in str(error.value)


def test_cases_must_be_cases():
    with pytest.raises(tlp_ti.ParameterError, match=r"cases\[1\] must be a tlp_ti.Case"):
        tlp_ti.simulate([tlp_ti.paper_case(), {"tether.tension": 1e7}])
    with pytest.raises(tlp_ti.ParameterError, match="cases must be a non-empty list"):
        tlp_ti.simulate([])


def test_bad_morison_element_is_named_by_its_index():
    element = tlp_ti.MorisonElement(x=0.0, depth=10.0, volume=100.0, area=10.0, drag_coefficient=0.6, inertia_coefficient=0.5)
    with pytest.raises(tlp_ti.ParameterError, match=r"platform.elements\[1\].inertia_coefficient must be >= 1"):
        tlp_ti.Platform(mass=1e6, elements=(tlp_ti.simiu_carasso_1985().elements[0], element))
