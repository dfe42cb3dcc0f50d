"""Batch mechanics: independence of cases, divergence flags, the two engines agree,
bounds-checked kernels."""

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import tlp_ti
from tlp_ti import engine
from tlp_ti.engine import layout

REPOSITORY = Path(__file__).resolve().parents[1]
OUTPUTS = ("surge", "surge_velocity", "top_slope", "restoring_force", "hydrodynamic_force", "mechanical_energy")


def mixed_cases():
    return [
        tlp_ti.paper_case(**{"tether.length": 300.0, "solver.nodes": 24}),
        tlp_ti.paper_case(**{"sea.wave_period": 12.0, "tether.drag_coefficient": 1.0}),
        tlp_ti.paper_case(**{"tether.length": 1200.0, "tether.tension": 2e7, "solver.nodes": 90, "sea.water_depth": 1300.0}),
    ]


def test_a_case_gives_bit_identical_results_whatever_shares_its_batch():
    target = tlp_ti.paper_case(**{"sea.wave_height": 20.0, "current.surface_speed": 1.0})
    alone = tlp_ti.simulate([target], duration=60.0, models=["curved", "straight"], snapshot_times=[30.0])
    others = mixed_cases()
    batch = tlp_ti.simulate(
        [others[0], others[1], target, others[2]], duration=60.0, models=["curved", "straight"], snapshot_times=[30.0]
    )
    in_batch = batch.sel(case=2)
    for name in OUTPUTS:
        np.testing.assert_array_equal(in_batch[name].values, alone[name].sel(case=0).values, err_msg=name)
    # Snapshots of the batch lie on its finest grid (90 segments); compare where the grids meet.
    np.testing.assert_allclose(
        in_batch.tether_displacement.isel(z=slice(0, None, 3)).values,
        alone.tether_displacement.sel(case=0).isel(z=slice(0, None, 2)).values,
        rtol=1e-13,
        atol=1e-12,
    )


def test_model_order_and_companions_do_not_change_a_row():
    case = tlp_ti.paper_case()
    both = tlp_ti.simulate([case], duration=30.0, models=["straight", "curved", "prescribed"])
    curved = tlp_ti.simulate([case], duration=30.0, models=["curved"])
    np.testing.assert_array_equal(both.surge.sel(model="curved").values, curved.surge.sel(model="curved").values)


@pytest.mark.parametrize("launch_work", [None, 20000])
def test_a_diverging_case_is_flagged_and_the_others_finish(launch_work, monkeypatch):
    """Also with launches of a few samples each: the kernels write NaN for every sample of a row
    from its divergence on, in the launch where it diverges and in every later one."""
    if launch_work is not None:
        from tlp_ti.engine import launch

        monkeypatch.setattr(launch, "LAUNCH_WORK", launch_work)
    cases = mixed_cases()
    packed = engine.pack(cases, ("curved", "straight"), 60.0, 0.25)
    reference = tlp_ti.dataset.build_dataset(engine.run(packed))
    # Force case 1's tether past its stability limit (Courant number 0.9 * 1.5): the scheme must blow up.
    sabotaged = engine.pack(cases, ("curved", "straight"), 60.0, 0.25)
    curved_row = 1 * 2 + 0
    sabotaged.row_float[curved_row, layout.F_HALF_LAPLACIAN] *= 1.5**2
    ds = tlp_ti.dataset.build_dataset(engine.run(sabotaged))
    assert ds.status.values.tolist() == [0, 1, 0]
    assert ds.model_status.sel(case=1).values.tolist() == [1, 0]
    diverged = ds.surge.sel(case=1, model="curved")
    onset = float(ds.divergence_time.sel(case=1, model="curved"))
    assert 0 < onset < 60
    for name in OUTPUTS:
        series = ds[name].sel(case=1, model="curved")
        assert np.all(np.isnan(series.sel(time=slice(onset, None)).values)), name
        assert np.all(np.isfinite(series.sel(time=slice(None, onset - 1)).values)), name
    assert np.isnan(ds.divergence_time.sel(case=0)).all()
    for name in OUTPUTS:
        for case in (0, 2):
            np.testing.assert_array_equal(ds[name].sel(case=case).values, reference[name].sel(case=case).values)
        # the straight model of the sabotaged case does not use the tether and is untouched
        np.testing.assert_array_equal(
            ds[name].sel(case=1, model="straight").values, reference[name].sel(case=1, model="straight").values
        )


def test_numpy_engine_reproduces_the_taichi_kernels():
    cases = [
        tlp_ti.paper_case(),
        tlp_ti.paper_case(**{"tether.drag_coefficient": 0.8, "sea.wave_period": 12.0, "sea.water_depth": 300.0, "sea.ramp_duration": 20.0}),
        tlp_ti.paper_case(**{"sea.wave_height": 0.0, "initial.surge": 5.0}),
        tlp_ti.paper_case(**{"sea.spectrum": "jonswap", "sea.realization": 2, "sea.ramp_duration": 10.0}),
    ]
    packed = engine.pack(cases, ("curved", "straight", "prescribed"), 90.0, 0.25, snapshot_times=[45.0])
    by_taichi = engine.run(packed, "taichi")
    by_numpy = engine.run(packed, "numpy")
    assert np.array_equal(np.isnan(by_taichi.samples), np.isnan(by_numpy.samples))
    scale = np.nanmax(np.abs(by_taichi.samples), axis=(0, 1))
    assert np.nanmax(np.abs(by_taichi.samples - by_numpy.samples) / scale) < 1e-10
    np.testing.assert_allclose(by_taichi.snapshots, by_numpy.snapshots, rtol=0, atol=1e-9)


def test_numpy_engine_refuses_mixed_grids():
    packed = engine.pack(mixed_cases(), ("curved",), 10.0, 0.25)
    with pytest.raises(tlp_ti.ParameterError, match="share solver.nodes"):
        engine.run(packed, "numpy")


@pytest.mark.slow
def test_kernels_stay_in_bounds_under_taichi_debug_mode():
    """Mixed grids, element counts, models and snapshots with bounds checking on, and the tether
    loads and set-down (random and regular seas, from one wave point above the cut-off to all);
    the results must equal the unchecked run's."""
    script = LOADED_CASES + textwrap.dedent(
        """
        import dataclasses, numpy as np, tlp_ti
        from tlp_ti.physics.platform import simiu_carasso_1985
        tlp_ti.init(arch="cpu", debug=True)
        cases = [tlp_ti.paper_case(**{"tether.length": 300.0, "solver.nodes": 7}),
                 tlp_ti.paper_case(**{"platform.slices_per_column": 2, "solver.nodes": 13})]
        ds = tlp_ti.simulate(cases, duration=5.0, models=["curved", "straight", "prescribed"],
                             snapshot_times=[0.0, 2.5, 5.0])
        np.save("out.npy", ds.surge.values)
        # alone, the first case's batch has a single tether point above the cut-off (and finds
        # the fields of a batch without any)
        alone = tlp_ti.simulate(LOADED[:1], duration=5.0, models=["curved"])
        np.save("alone.npy", alone.top_slope.values)
        loaded = tlp_ti.simulate(LOADED, duration=5.0, models=["curved", "straight", "prescribed"], snapshot_times=[5.0])
        np.save("loaded.npy", loaded.top_slope.values)
        """
    )
    import os
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        environment = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPOSITORY), os.environ.get("PYTHONPATH", "")]))
        # the checked run in its own process, while this one makes the unchecked run beside it
        checked_run = subprocess.Popen([sys.executable, "-c", script], cwd=folder, env=environment)
        try:
            cases = [
                tlp_ti.paper_case(**{"tether.length": 300.0, "solver.nodes": 7}),
                tlp_ti.paper_case(**{"platform.slices_per_column": 2, "solver.nodes": 13}),
            ]
            ds = tlp_ti.simulate(cases, duration=5.0, models=["curved", "straight", "prescribed"], snapshot_times=[0.0, 2.5, 5.0])
            namespace = {}
            exec(LOADED_CASES, namespace)
            loaded = tlp_ti.simulate(namespace["LOADED"], duration=5.0, models=["curved", "straight", "prescribed"], snapshot_times=[5.0])
            assert checked_run.wait(timeout=1200) == 0, "the run under Taichi's debug mode failed (its stderr above)"
        finally:
            if checked_run.poll() is None:
                checked_run.kill()
                checked_run.wait()
        checked = np.load(os.path.join(folder, "out.npy"))
        checked_loaded = np.load(os.path.join(folder, "loaded.npy"))
        checked_alone = np.load(os.path.join(folder, "alone.npy"))
    np.testing.assert_array_equal(checked, ds.surge.values)
    np.testing.assert_array_equal(checked_loaded, loaded.top_slope.values)
    assert int(loaded.tether_first_wave_point.isel(case=0)) == namespace["LOADED"][0].segments
    np.testing.assert_array_equal(checked_alone, loaded.top_slope.isel(case=[0], model=[0]).values)


LOADED_CASES = textwrap.dedent(
    """
    import tlp_ti
    _deep = {"current.profile": [[0.0, 1.5], [1000.0, 0.2]], "solver.nodes": 9}
    LOADED = [
        tlp_ti.paper_case(**_deep, **{"tether.loading": "current+waves", "sea.spectrum": "jonswap", "tether.wave_cutoff": 0.999}),
        tlp_ti.paper_case(**{**_deep, "tether.loading": "current+waves", "sea.spectrum": "jonswap", "solver.nodes": 12}),
        tlp_ti.paper_case(**_deep, **{"tether.loading": "current+waves", "tether.tension_model": "setdown"}),
        tlp_ti.paper_case(**_deep, **{"tether.loading": "current"}),
    ]
    """
)


def test_results_do_not_depend_on_where_a_run_is_cut_into_launches(monkeypatch):
    from tlp_ti.engine import launch

    cases = [tlp_ti.paper_case(), tlp_ti.paper_case(**{"sea.wave_period": 11.0, "solver.nodes": 40})]
    whole = tlp_ti.simulate(cases, duration=60.0, snapshot_times=[30.0])
    fractions = []
    # a few samples per launch: dozens of launches where the default makes one
    monkeypatch.setattr(launch, "LAUNCH_WORK", 3000)
    cut = tlp_ti.simulate(cases, duration=60.0, snapshot_times=[30.0], progress=fractions.append)
    assert len(fractions) > 40
    assert fractions == sorted(fractions) and fractions[-1] == 1.0
    for name in OUTPUTS + ("tether_displacement",):
        np.testing.assert_array_equal(cut[name].values, whole[name].values, err_msg=name)


def test_running_statistics_do_not_depend_on_where_a_run_is_cut_into_launches(monkeypatch):
    """Statistics mode folds samples in fixed blocks counted from the spin-up, so launch sizes
    (which follow the batch, the fields' capacity and the threads) never change a bit."""
    from tlp_ti.engine import launch

    cases = [tlp_ti.paper_case(**{"sea.spectrum": "jonswap", "sea.significant_height": 8.0, "sea.peak_period": 12.0, "solver.nodes": 30})]
    run = dict(duration=700.0, history_interval=0.5, history=False, spinup=100.0)
    whole = tlp_ti.simulate(cases, **run)
    monkeypatch.setattr(launch, "LAUNCH_WORK", 20000)
    cut = tlp_ti.simulate(cases, **run)
    names = [name for name in whole.data_vars if name.endswith(("_mean", "_std", "_min", "_max"))]
    assert len(names) >= 10
    for name in names:
        np.testing.assert_array_equal(cut[name].values, whole[name].values, err_msg=name)
    # and the blocks are the ordinary statistics of the samples
    history = tlp_ti.simulate(cases, duration=700.0, history_interval=0.5).sel(time=slice(100.0, None))
    np.testing.assert_allclose(whole.surge_mean.values, history.surge.mean("time").values, rtol=1e-12)
    np.testing.assert_allclose(whole.surge_std.values, history.surge.std("time", ddof=1).values, rtol=1e-10)
