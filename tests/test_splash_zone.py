"""platform.splash_zone: the columns' drag up to the instantaneous free surface. The default is the
old model bit for bit; a single column held still (a mass of 1e30 kg on the straight tethers, no
current) in a regular wave has the mean splash-zone force of the closed form (extrapolated) and
of a quadrature of the stretched integrand (Wheeler, deep and finite depth); in a random sea the
Taichi and numpy engines agree and a case's results do not depend on the cases beside it; bad
values are refused by name."""

import dataclasses
import math

import numpy as np
import pytest
from scipy import integrate

import tlp_ti
from tlp_ti.engine import layout
from tlp_ti.engine.batch import hull_groups, pack, splashing
from tlp_ti.physics.platform import MorisonElement, Platform, SPLASH_ZONE_MODELS
from tlp_ti.physics.sea import depth_attenuation
from helpers import run_cli

RHO = 1025.0
DIAMETER, DRAFT, SLICES, CD, CM = 20.0, 35.0, 5, 0.6, 1.8
HELD = {"current.surface_speed": 0.0, "current.keel_speed": 0.0, "solver.nodes": 10}
PERIOD = 15.0


def column(x=0.0):
    height = DRAFT / SLICES
    return tuple(
        MorisonElement(
            x=x, depth=(i + 0.5) * height, volume=math.pi * DIAMETER**2 / 4 * height, area=DIAMETER * height,
            drag_coefficient=CD, inertia_coefficient=CM, height=height,
        )
        for i in range(SLICES)
    )


def held_column(mode, wave_height, water_depth=math.inf):
    values = {**HELD, "sea.wave_height": wave_height, "sea.wave_period": PERIOD, "sea.water_depth": water_depth}
    if math.isfinite(water_depth):
        values["tether.length"] = water_depth - DRAFT - 5.0
    case = tlp_ti.paper_case(**values)
    return dataclasses.replace(case, platform=Platform(mass=1e30, elements=column(), splash_zone=mode))


def mean_force(ds, index, periods=4):
    """The recorded hydrodynamic force averaged over the last whole wave periods."""
    force = ds.hydrodynamic_force.sel(model="straight").values[index]
    t = ds.time.values
    keep = t >= t[-1] - periods * PERIOD + 1e-9
    assert keep.sum() == round(periods * PERIOD / (t[1] - t[0]))
    return float(np.mean(force[keep]))


def run_held(cases):
    return tlp_ti.simulate(cases, duration=6 * PERIOD, models=("straight",), history_interval=0.25)


def model_integrand(mode, case):
    """The drag the option puts on the column at time t (velocity 0): its slices by the midpoint
    rule and the strip, from the linear wave at x = 0."""
    sea = case.sea
    a, omega, k, d = sea.amplitude, sea.angular_frequency, sea.wave_number, sea.water_depth
    per_metre = 0.5 * RHO * CD * DIAMETER
    height = DRAFT / SLICES
    depths = (np.arange(SLICES) + 0.5) * height

    def force(t):
        phase = math.cos(omega * t)
        eta = a * phase
        u = a * omega * depth_attenuation(k, depths, d) * phase
        slices = per_metre * height * float(np.sum(u * np.abs(u)))
        if mode == "none":
            return slices
        if mode == "extrapolated":
            top = a * omega * float(depth_attenuation(k, 0.0, d)) * phase
            return slices + per_metre * eta * top * abs(top)
        keel = a * omega * float(depth_attenuation(k, DRAFT, d)) * phase
        ratio = 0.0 if math.isinf(d) else 1.0 / d
        return (1.0 + eta * ratio) * slices + per_metre * eta * (1.0 - DRAFT * ratio) * keel * abs(keel)

    return force


def wheeler_continuum(case):
    """The drag on the column from the keel to eta with the kinematics of z' = (z - eta) d / (d + eta),
    integrated over depth by quad: the stretched integrand itself, no slices or strip."""
    sea = case.sea
    a, omega, k, d = sea.amplitude, sea.angular_frequency, sea.wave_number, sea.water_depth
    per_metre = 0.5 * RHO * CD * DIAMETER

    def force(t):
        phase = math.cos(omega * t)
        eta = a * phase

        def integrand(z):
            stretched = z - eta if math.isinf(d) else (z - eta) * d / (d + eta)
            u = a * omega * float(depth_attenuation(k, -stretched, d)) * phase
            return per_metre * u * abs(u)

        return integrate.quad(integrand, -DRAFT, eta, epsabs=1e-9, epsrel=1e-12)[0]

    return force


def period_mean(force):
    # the integrand's kinks (where the velocity changes sign) as break points
    kinks = [PERIOD / 4, 3 * PERIOD / 4]
    return integrate.quad(force, 0.0, PERIOD, points=kinks, limit=400, epsabs=1e-6, epsrel=1e-10)[0] / PERIOD


# 1. The default is the old model ----------------------------------------------------------------


def test_none_is_the_model_without_the_option_bit_for_bit():
    base = tlp_ti.paper_case(**{"solver.nodes": 16})
    explicit = base.with_values({"platform.splash_zone": "none"})
    assert base.platform.splash_zone == "none" and not splashing(base)
    packed = pack([base, explicit], duration=10.0)
    assert not packed.splash and packed.elements.shape[2] == layout.N_ELEMENT
    assert np.all(packed.row_int[:, layout.I_SPLASH_SERIES] == 0)
    old = tlp_ti.simulate([base], duration=40.0, models=("curved", "straight", "prescribed"), snapshot_times=[20.0])
    new = tlp_ti.simulate([explicit], duration=40.0, models=("curved", "straight", "prescribed"), snapshot_times=[20.0])
    compared = [name for name in old.data_vars if old[name].dtype.kind in "fiu"]
    assert len(compared) >= 10
    for name in compared:
        assert np.array_equal(old[name].values, new[name].values, equal_nan=True), name


def test_the_columns_are_found_and_pontoons_are_not():
    paper = tlp_ti.paper_case().platform
    assert paper.columns() == tuple((5 * i, 5 * i + 5) for i in range(4))
    issc = tlp_ti.paper_case(**{"platform.preset": "issc-tlp"}).platform
    runs = issc.columns()
    assert len(runs) == 4 and all(stop - first == 5 for first, stop in runs)
    in_columns = {i for first, stop in runs for i in range(first, stop)}
    assert all(issc.elements[i].depth - issc.elements[i].height / 2 > 1.0 for i in range(len(issc.elements)) if i not in in_columns)
    pontoons = Platform(mass=1e30, elements=tuple(e for i, e in enumerate(issc.elements) if i not in in_columns), splash_zone="wheeler")
    assert pontoons.columns() == ()
    case = dataclasses.replace(tlp_ti.paper_case(**{"platform.preset": "issc-tlp"}), platform=pontoons)
    assert not splashing(case)


def test_the_strips_and_the_stretched_elements():
    deep = held_column("wheeler", 1.0)
    groups = hull_groups(deep)
    strip = groups["drag"] == 0
    # one strip at the keel with the column's drag per metre; the slices unchanged in deep water
    assert strip.sum() == 1 and groups["depth"][strip][0] == DRAFT
    assert groups["stretch"][strip][0] == pytest.approx(0.5 * RHO * CD * DIAMETER, rel=1e-15)
    assert np.all(groups["stretch"][~strip] == 0)
    finite = hull_groups(held_column("wheeler", 1.0, water_depth=100.0))
    strip = finite["drag"] == 0
    assert finite["stretch"][strip][0] == pytest.approx(0.5 * RHO * CD * DIAMETER * (1 - DRAFT / 100.0), rel=1e-15)
    np.testing.assert_allclose(finite["stretch"][~strip], finite["drag"][~strip] / 100.0, rtol=1e-15)
    extrapolated = hull_groups(held_column("extrapolated", 1.0))
    strip = extrapolated["drag"] == 0
    assert strip.sum() == 1 and extrapolated["x"][strip][0] == 0.0 and extrapolated["depth"][strip][0] == 0.0


# 2. The mean splash-zone force on a column held still -------------------------------------------


@pytest.fixture(scope="module")
def held_regular():
    cases = [held_column(mode, 10.0) for mode in SPLASH_ZONE_MODELS] + [held_column(mode, 10.0, water_depth=100.0) for mode in ("none", "wheeler")]
    ds = run_held(cases)
    assert np.all(np.abs(ds.surge.values) < 1e-12)
    return cases, ds


def test_extrapolated_adds_the_closed_form_mean_force(held_regular):
    cases, ds = held_regular
    sea = cases[0].sea
    a, omega = sea.amplitude, sea.angular_frequency
    expected = 0.5 * RHO * CD * DIAMETER * a * (a * omega) ** 2 * 4 / (3 * math.pi)
    increase = mean_force(ds, 1) - mean_force(ds, 0)
    assert increase == pytest.approx(expected, rel=1e-2)
    # the 1 % is the check's; the run's mean is the closed form's much closer
    assert abs(increase / expected - 1) < 1e-4


def test_wheeler_matches_the_quadrature_of_its_integrand_deep_and_finite(held_regular):
    cases, ds = held_regular
    for index in (0, 1, 2, 3, 4):
        case = cases[index]
        expected = period_mean(model_integrand(case.platform.splash_zone, case))
        scale = 0.5 * RHO * CD * DIAMETER * case.sea.amplitude * (case.sea.amplitude * case.sea.angular_frequency) ** 2
        assert abs(mean_force(ds, index) - expected) < 1e-4 * scale, (index, mean_force(ds, index), expected)
    # the option against the stretched integrand itself (no slices, no strip): the strip's keel
    # kinematics are first order in eta, which this wave's k a = 0.09 makes a few 0.1 %
    for index in (2, 4):
        continuum = period_mean(wheeler_continuum(cases[index]))
        assert mean_force(ds, index) == pytest.approx(continuum, rel=1e-2), index
    # Wheeler's deep-water mean: the keel's kinematics over eta, a fraction exp(-2 k h) of the extrapolated one
    k = cases[2].sea.wave_number
    assert mean_force(ds, 2) - mean_force(ds, 0) == pytest.approx(math.exp(-2 * k * DRAFT) * (mean_force(ds, 1) - mean_force(ds, 0)), rel=1e-6)


# 3. Random seas: the engines agree, batches do not matter ---------------------------------------

RANDOM = {"sea.spectrum": "jonswap", "sea.significant_height": 8.0, "sea.peak_period": 12.0, "solver.nodes": 16}


def test_taichi_and_numpy_agree_with_each_option_in_a_random_sea_and_a_regular_wave():
    random = [tlp_ti.paper_case(**RANDOM, **{"platform.splash_zone": mode}) for mode in SPLASH_ZONE_MODELS]
    regular = [tlp_ti.paper_case(**{"solver.nodes": 16, "platform.splash_zone": mode}) for mode in ("extrapolated", "wheeler")]
    cases = random + regular
    options = dict(duration=60.0, models=("curved", "straight"), history_interval=0.5)
    taichi = tlp_ti.simulate(cases, **options)
    numpy = tlp_ti.simulate(cases, engine="numpy", **options)
    for name in ("surge", "top_slope", "hydrodynamic_force", "surge_velocity"):
        a, b = taichi[name].values, numpy[name].values
        assert np.all(np.isfinite(a))
        scale = np.max(np.abs(a), axis=-1, keepdims=True)
        assert np.max(np.abs(a - b) / scale) < 1e-12, name
    # the options do change the random sea's force
    force = taichi.hydrodynamic_force.sel(model="curved").values
    assert np.mean(force[1]) > np.mean(force[2]) > np.mean(force[0])
    # finite depth: Wheeler's 1 + eta/d on the columns, not on the pontoons beside them
    issc = tlp_ti.paper_case(**RANDOM, **{"platform.preset": "issc-tlp", "platform.splash_zone": "wheeler"})
    assert np.any(hull_groups(issc)["stretch"][hull_groups(issc)["drag"] > 0] > 0)
    taichi = tlp_ti.simulate([issc], **options)
    numpy = tlp_ti.simulate([issc], engine="numpy", **options)
    for name in ("surge", "top_slope", "hydrodynamic_force"):
        a, b = taichi[name].values, numpy[name].values
        assert np.max(np.abs(a - b)) < 1e-12 * np.max(np.abs(a)), name


@pytest.mark.slow
def test_a_case_gives_the_same_results_alone_and_in_any_batch():
    paper_random = tlp_ti.paper_case(**RANDOM, **{"platform.splash_zone": "wheeler"})
    issc = tlp_ti.paper_case(**RANDOM, **{"platform.preset": "issc-tlp", "platform.splash_zone": "wheeler"})
    regular = tlp_ti.paper_case(**{"solver.nodes": 16, "platform.splash_zone": "extrapolated"})
    plain = tlp_ti.paper_case(**RANDOM, **{"sea.seed": 3})
    cases = [paper_random, issc, regular, plain]
    options = dict(duration=40.0, models=("curved", "straight"), history_interval=0.5)
    together = tlp_ti.simulate(cases, **options)
    assert list(together.platform_splash_zone.values) == ["wheeler", "wheeler", "extrapolated", "none"]
    assert together.platform_splash_zone.attrs["long_name"]
    for index, case in enumerate(cases):
        alone = tlp_ti.simulate([case], **options)
        compared = [name for name in alone.data_vars if alone[name].dtype.kind == "f" and "case" in alone[name].dims and "element" not in alone[name].dims]
        assert {"surge", "top_slope", "hydrodynamic_force", "restoring_force"} <= set(compared)
        for name in compared:
            assert np.array_equal(alone[name].isel(case=0).values, together[name].isel(case=index).values, equal_nan=True), (index, name)


# 4. Bad input ------------------------------------------------------------------------------------


@pytest.mark.parametrize("value", ["stretched", "", "Wheeler", 1, None, ["wheeler"]])
def test_an_unknown_value_is_refused_by_name(value):
    with pytest.raises(tlp_ti.ParameterError) as error:
        tlp_ti.paper_case(**{"platform.splash_zone": value})
    assert error.value.key == "platform.splash_zone"
    assert "'extrapolated'" in str(error.value) and "'wheeler'" in str(error.value)


def test_the_command_line_refuses_an_unknown_value_with_exit_code_2(tmp_path):
    folder = tmp_path / "out"
    code, _, err = run_cli(["paper", "-o", str(folder), "--duration", "1", "--set", "platform.splash_zone=stretched"])
    assert code == 2 and err.startswith("tlp-ti: error: ") and "Traceback" not in err
    assert "platform.splash_zone" in err and "'wheeler'" in err
    assert not folder.exists()


def test_the_platform_file_key_and_the_options_kept_on_rebuild(tmp_path):
    from tlp_ti.physics.platform import PACKAGED

    text = (PACKAGED / "simiu-carasso-1985.toml").read_text()
    path = tmp_path / "splash.toml"
    path.write_text(text.replace("[platform]\n", '[platform]\nsplash_zone = "wheeler"\n', 1))
    case = tlp_ti.paper_case(**{"platform.file": str(path)})
    assert case.platform.splash_zone == "wheeler"
    assert case.with_values({"platform.slices_per_column": 3}).platform.splash_zone == "wheeler"
    set_ = tlp_ti.paper_case(**{"platform.splash_zone": "extrapolated"})
    assert set_.with_values({"platform.slices_per_column": 3}).platform.splash_zone == "extrapolated"
    assert set_.with_values({"platform.preset": "issc-tlp"}).platform.splash_zone == "none"
    path.write_text(text.replace("[platform]\n", '[platform]\nsplash_zone = "stretched"\n', 1))
    with pytest.raises(tlp_ti.ParameterError) as error:
        tlp_ti.paper_case(**{"platform.file": str(path)})
    assert "platform.splash_zone" in str(error.value) and str(path) in str(error.value)
