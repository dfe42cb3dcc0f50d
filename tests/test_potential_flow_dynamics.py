"""platform.hydrodynamics = "potential-flow" in the simulations: the ISSC TLP's hull with the
linear surge hydrodynamics of its BEM database (tests/data/bem_issc.nc, capytaine), the viscous
drag still from its Morison elements. Checked against the frequency domain: the excitation on a
hull held still, the surge RAO at every period of the database (straight tethers, drag off), a
random sea's surge against the components through the RAO; the default "morison" unchanged; bad
input named."""

import dataclasses
import math
import warnings

import numpy as np
import pytest

import tlp_ti
from tlp_ti.engine import layout
from tlp_ti.engine.batch import pack
from tlp_ti.errors import ParameterError
from tlp_ti.physics.potential_flow import (
    DatabaseRangeWarning,
    extended_coefficients,
    read_hydrodynamic_database,
    reference_added_mass,
)
from tlp_ti.physics.sea import Synthesis

from test_potential_flow import ISSC

DATABASE = read_hydrodynamic_database(ISSC)
BEM = {"platform.preset": "issc-tlp", "platform.hydrodynamics": "potential-flow", "platform.hydrodynamics_file": str(ISSC)}
CALM = {"current.surface_speed": 0.0, "current.keel_speed": 0.0, "solver.nodes": 10, "sea.displaced_kinematics": False}


def without_drag(case):
    elements = tuple(dataclasses.replace(e, drag_coefficient=0.0) for e in case.platform.elements)
    return dataclasses.replace(case, platform=dataclasses.replace(case.platform, elements=elements))


def fitted(t, series, omegas):
    """Complex amplitudes (exp(-i w t)) of ``series`` at ``omegas``, fitted together with a mean."""
    basis = [np.ones_like(t)]
    for w in omegas:
        basis += [np.cos(w * t), np.sin(w * t)]
    coefficients, *_ = np.linalg.lstsq(np.stack(basis, axis=1), series, rcond=None)
    return [coefficients[1 + 2 * j] + 1j * coefficients[2 + 2 * j] for j in range(len(omegas))]


def test_the_default_hull_is_morisons_bit_for_bit():
    plain = tlp_ti.paper_case(**{"platform.preset": "issc-tlp"})
    named = plain.with_values({"platform.hydrodynamics": "morison"})
    a, b = pack([plain], duration=20.0), pack([named], duration=20.0)
    assert np.array_equal(a.row_float, b.row_float) and np.array_equal(a.elements, b.elements)


def test_the_packed_hull_carries_the_databases_low_frequency_added_mass_and_its_excitation():
    period = 9.0
    case = tlp_ti.paper_case(**BEM, **CALM, **{"sea.wave_period": period, "sea.wave_height": 2.0})
    packed = pack([case], models=("straight",), duration=20.0)
    row = packed.row_float[0]
    assert row[layout.F_PLATFORM_MASS] == case.platform.mass + reference_added_mass(DATABASE)
    assert case.platform_added_mass == reference_added_mass(DATABASE)
    omega = 2 * math.pi / period
    _, _, x = extended_coefficients(DATABASE, np.array([omega]))
    # a hull of 1e30 kg: the equivalent excitation is the database's
    held = tlp_ti.paper_case(**BEM, **CALM, **{"sea.wave_period": period, "sea.wave_height": 2.0, "platform.mass": 1e30})
    held_row = pack([held], models=("straight",), duration=20.0).row_float[0]
    force = held_row[layout.F_INERTIA_COS] - 1j * held_row[layout.F_INERTIA_SIN]
    assert force / held.sea.amplitude == pytest.approx(complex(x[0]), rel=1e-12)


@pytest.fixture(scope="module")
def rao_runs(taichi_cpu):
    periods = [float(p) for p in DATABASE.period[::-1]]
    # 0.05 s steps: the scheme's phase error (w dt)^2 / 12 is 3e-4 at 5 s
    values = {**BEM, **CALM, "sea.wave_height": 1.0, "solver.time_step": 0.05}
    cases = [without_drag(tlp_ti.paper_case(**values, **{"sea.wave_period": p})) for p in periods]
    return periods, cases, tlp_ti.simulate(cases, duration=900.0, models=("straight",), history_interval=0.25)


def test_the_surge_rao_is_the_frequency_domains_at_every_period_of_the_database(rao_runs):
    periods, cases, ds = rao_runs
    t = ds.time.values
    keep = t >= 300.0
    worst = 0.0
    for index, (period, case) in enumerate(zip(periods, cases)):
        stiffness = case.tether.straight_stiffness()
        natural = math.sqrt(stiffness / (case.platform.mass + reference_added_mass(DATABASE)))
        omega = 2 * math.pi / period
        # the undamped free surge the start leaves is fitted away with the mean
        measured = fitted(t[keep], ds.surge.sel(model="straight").values[index][keep], [omega, natural])[0] / case.sea.amplitude
        expected = DATABASE.response_amplitude_operator(omega, case.platform.mass, stiffness)
        error = abs(measured / expected - 1)
        worst = max(worst, error)
        assert error < 0.02, (period, measured, expected)
    assert worst < 0.002, worst  # (the bound is 2 %)


def test_a_random_seas_surge_is_its_components_through_the_rao(taichi_cpu):
    values = {**BEM, **CALM, "sea.spectrum": "jonswap", "sea.significant_height": 4.0, "sea.peak_period": 11.0, "sea.seed": 5}
    case = without_drag(tlp_ti.paper_case(**values))
    duration = 1200.0
    with warnings.catch_warnings():
        warnings.simplefilter("error", DatabaseRangeWarning)
        ds = tlp_ti.simulate([case], duration=duration, models=("straight",), history_interval=0.5)
    synthesis = Synthesis.of(case.sea, duration)
    stiffness = case.tether.straight_stiffness()
    # the frequency domain, with the database extended as the simulation extends it
    added, damping, x = extended_coefficients(DATABASE, synthesis.omega)
    rao = x / (stiffness - synthesis.omega**2 * (case.platform.mass + added) - 1j * synthesis.omega * damping)
    base = synthesis.amplitude * np.exp(-1j * synthesis.phase)
    n = int(round(duration / synthesis.grid_step)) + 1
    expected = synthesis._series(np.conj(rao) * base, n)
    grid = np.arange(n) * synthesis.grid_step
    t = ds.time.values
    surge = ds.surge.sel(model="straight").values[0]
    keep = t >= 300.0
    natural = math.sqrt(stiffness / (case.platform.mass + reference_added_mass(DATABASE)))
    simulated = surge[keep]
    model = np.interp(t[keep], grid, expected)
    free = fitted(t[keep], simulated - model, [natural])[0]
    residual = simulated - model - (free.real * np.cos(natural * t[keep]) + free.imag * np.sin(natural * t[keep]))
    residual -= residual.mean()
    # 0.2 % measured: the wave table's cubic interpolation and the time step
    assert np.std(residual) < 0.01 * np.std(model), (np.std(residual), np.std(model))


def test_the_morison_drag_stays_and_the_morison_inertia_goes():
    plain = tlp_ti.paper_case(**{"platform.preset": "issc-tlp", "sea.wave_period": 9.0, "sea.wave_height": 5.0})
    bem = plain.with_values({"platform.hydrodynamics": "potential-flow", "platform.hydrodynamics_file": str(ISSC)})
    a, b = pack([plain], duration=20.0), pack([bem], duration=20.0)
    np.testing.assert_array_equal(a.elements, b.elements)
    differ = set(np.nonzero(a.row_float[0] != b.row_float[0])[0].tolist())
    assert differ == {layout.F_PLATFORM_MASS, layout.F_INERTIA_COS, layout.F_INERTIA_SIN}


def test_bad_input_is_named():
    base = tlp_ti.paper_case(**{"platform.preset": "issc-tlp"})
    with pytest.raises(ParameterError, match="platform.hydrodynamics"):
        base.with_values({"platform.hydrodynamics": "bem"})
    with pytest.raises(ParameterError, match="platform.hydrodynamics_file"):
        base.with_values({"platform.hydrodynamics": "potential-flow"})
    with pytest.raises(ParameterError, match="platform.hydrodynamics_file.*no such file"):
        base.with_values({"platform.hydrodynamics": "potential-flow", "platform.hydrodynamics_file": "/nonexistent.nc"})
    with pytest.raises(ParameterError, match="platform.diffraction"):
        base.with_values({**BEM, "platform.diffraction": "maccamy-fuchs"})
    # a regular wave outside the database's periods (5-25 s)
    with pytest.raises(ParameterError, match="platform.hydrodynamics_file.*asked at"):
        base.with_values({**BEM, "sea.wave_period": 30.0})


def test_a_platform_file_and_a_campaign_name_the_database_relative_to_themselves(tmp_path):
    import shutil

    from tlp_ti.campaigns.config import load_campaign
    from tlp_ti.physics.platform import PACKAGED, load_platform

    from helpers import run_cli

    shutil.copy(ISSC, tmp_path / "issc_bem.nc")
    text = (PACKAGED / "issc-tlp.toml").read_text()
    assert "[platform]\n" in text
    (tmp_path / "bem.toml").write_text(text.replace("[platform]\n", '[platform]\nhydrodynamics = "potential-flow"\nhydrodynamics_file = "issc_bem.nc"\n', 1))
    platform = load_platform(tmp_path / "bem.toml").platform
    assert platform.hydrodynamics == "potential-flow" and platform.hydrodynamic_database.excitation == DATABASE.excitation
    campaign = tmp_path / "c.toml"
    campaign.write_text(
        '[campaign]\nduration = 20.0\n[platform]\nfile = "bem.toml"\n[solver]\nnode_spacing = 50.0\n[sea]\nwave_height = 2.0\nwave_period = [8.0, 12.0]\n'
    )
    loaded = load_campaign(campaign)
    assert "potential-flow database sha256" in loaded.references
    out = tmp_path / "out"
    code, _, err = run_cli(["run", str(campaign), "-o", str(out), "--no-progress"])
    assert code == 0, err
    import xarray as xr

    with xr.open_dataset(out / "results.nc", decode_times=False) as ds:
        assert set(ds.platform_hydrodynamics.values) == {"potential-flow"}
        assert all("issc_bem.nc" in str(v) for v in ds.platform_hydrodynamics_source.values)
    # a database named on its own in a campaign, beside it
    plain = tmp_path / "p.toml"
    plain.write_text(
        '[campaign]\nduration = 20.0\n[platform]\npreset = "issc-tlp"\nhydrodynamics = "potential-flow"\nhydrodynamics_file = "issc_bem.nc"\n'
        '[solver]\nnode_spacing = 50.0\n[sea]\nwave_height = 2.0\nwave_period = 30.0\n'
    )
    code, _, err = run_cli(["run", str(plain), "-o", str(tmp_path / "out2"), "--no-progress"])
    assert code == 2 and "platform.hydrodynamics_file" in err and "asked at" in err and "Traceback" not in err
    assert not (tmp_path / "out2").exists()
