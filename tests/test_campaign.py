"""Campaigns: TOML files, sweeps and samples, chunks, resume, Dask, faults, bad input."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import cloudpickle
import numpy as np
import pytest
import xarray as xr

import tlp_ti
from tlp_ti import campaigns
from tlp_ti.campaigns import CampaignError, load_campaign, parse_campaign, run_campaign, run_chunk

REPOSITORY = Path(__file__).resolve().parents[1]
RESULT_VARIABLES = ("surge_std", "restoring_force_max", "amplification", "phase_lead_wave_peak", "status")

SMALL = """
[campaign]
name = "small"
seed = 7
duration = 120.0
spinup = 20.0

[tether]
length = [300.0, 600.0]
drag_coefficient = { distribution = "uniform", low = 1.0, high = 1.5 }

[sea]
spectrum = "jonswap"
significant_height = 10.0
peak_period = [12.0, 14.0]
realizations = 3

[solver]
nodes = 20
"""


def write(tmp_path, text, name="campaign.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def tlp_ti_command(*arguments, cwd, **kwargs):
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPOSITORY), os.environ.get("PYTHONPATH", "")]))
    return subprocess.run([sys.executable, "-m", "tlp_ti", *arguments], cwd=cwd, env=environment, capture_output=True, text=True, timeout=1200, **kwargs)


def assert_same_results(a: xr.Dataset, b: xr.Dataset):
    assert a.sizes == b.sizes
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    for name in a.coords:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    folder = tmp_path_factory.mktemp("serial")
    path = write(folder, SMALL)
    results = run_campaign(load_campaign(path), folder / "out", chunk_size=5, progress=False)
    return path, folder / "out", tlp_ti.open_results(results)


@pytest.mark.slow
def test_the_example_campaign_file_runs_as_it_is(tmp_path):
    done = tlp_ti_command("run", str(REPOSITORY / "studies" / "depth_sweep.toml"), "-o", "out", "--no-progress", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    results = tlp_ti.open_results(tmp_path / "out" / "results.nc")
    assert results.sizes["case"] == 4 * 3 * 10 and results.sizes["time"] == 7201
    assert sorted(set(results.tether_length.values)) == [300.0, 600.0, 1200.0, 2000.0]
    assert sorted(set(results.sea_peak_period.values)) == [12.0, 14.0, 16.0]
    assert sorted(set(results.sea_realization.values)) == list(range(10))
    drag = results.tether_drag_coefficient.values
    assert drag.min() >= 1.0 and drag.max() <= 1.5 and np.unique(drag).size == 120
    assert list(results.attrs["swept_keys"]) == ["tether_length", "sea_peak_period", "tether_drag_coefficient", "sea_realization"]
    for name in ("surge_mean", "surge_std", "surge_max", "top_slope_std", "restoring_force_std", "restoring_force_max", "amplification", "amplification_vs_straight", "phase_lead", "lag_seconds", "status", "seed"):
        assert name in results, name
    assert results.status.values.tolist() == [0] * 120
    # the chunks read together as one dataset too
    with xr.open_mfdataset(str(tmp_path / "out" / "chunks" / "*.nc"), combine="nested", concat_dim="case", data_vars="minimal", coords="minimal", compat="override", decode_times=False) as chunks:
        np.testing.assert_array_equal(chunks.amplification.values, results.amplification.values)


def test_sweeps_multiply_zip_and_sample_reproducibly(tmp_path):
    campaign = parse_campaign(
        {
            "campaign": {"seed": 3, "zip": [["tether.length", "tether.tension"]]},
            "tether": {"length": [300.0, 600.0], "tension": [1e7, 2e7], "drag_coefficient": {"distribution": "normal", "mean": 1.2, "std": 0.1}},
            "sea": {"wave_period": [12.0, 15.0, 18.0], "ramp_duration": {"distribution": "lognormal", "median": 10.0, "sigma": 0.3}},
        }
    )
    assert campaign.n_cases == 6
    values = [campaign.case_values(i)[0] for i in range(6)]
    assert [(v["tether.length"], v["tether.tension"], v["sea.wave_period"]) for v in values] == [
        (300.0, 1e7, 12.0), (300.0, 1e7, 15.0), (300.0, 1e7, 18.0), (600.0, 2e7, 12.0), (600.0, 2e7, 15.0), (600.0, 2e7, 18.0)
    ]
    # sampled values depend on the campaign seed and the case number only
    again = parse_campaign({"campaign": {"seed": 3}, "tether": {"drag_coefficient": {"distribution": "normal", "mean": 1.2, "std": 0.1}, "length": [300.0, 600.0, 900.0]}, "sea": {"ramp_duration": {"distribution": "lognormal", "median": 10.0, "sigma": 0.3}}})
    assert again.case_values(2)[0]["tether.drag_coefficient"] == values[2]["tether.drag_coefficient"]
    assert len({v["tether.drag_coefficient"] for v in values}) == 6
    assert all(v["sea.ramp_duration"] > 0 for v in values)


def test_results_carry_swept_coordinates_seeds_and_statistics(serial):
    _, _, results = serial
    assert results.sizes["case"] == 12
    assert results.case.values.tolist() == list(range(12))
    assert results.tether_length.values.tolist() == [300.0] * 6 + [600.0] * 6
    assert results.sea_realization.values.tolist() == [0, 1, 2] * 4
    assert np.unique(results.seed.values).size == 12
    assert "sea_peak_period" in list(results.attrs["swept_keys"])


def test_cases_are_built_once_and_not_shipped_to_workers(tmp_path):
    campaign = load_campaign(write(tmp_path, SMALL))
    assert len(campaign._built) == campaign.n_cases
    assert campaign.case(1) is campaign.case(1)
    shipped = cloudpickle.loads(cloudpickle.dumps(campaign))
    assert shipped._built == {} and shipped.identity == campaign.identity
    assert shipped.case(1) == campaign.case(1)


def test_chunks_are_written_uncompressed_and_results_compressed_but_for_the_series(serial):
    import netCDF4

    from tlp_ti.dataset import INCOMPRESSIBLE

    _, folder, _ = serial
    chunk = next((folder / "chunks").glob("chunk-*.nc"))
    for path, compressed in ((chunk, False), (folder / "results.nc", True)):
        with netCDF4.Dataset(path) as nc:
            assert nc["surge_std"].filters()["zlib"] is compressed, path
            assert nc["element_x"].filters()["zlib"] is compressed, path
            for name in INCOMPRESSIBLE:
                assert nc[name].filters()["zlib"] is False, (path, name)


def test_any_case_can_be_recomputed_alone(serial):
    path, _, results = serial
    campaign = load_campaign(path)
    alone = run_chunk(campaign, 7, 8)
    for name in RESULT_VARIABLES:
        np.testing.assert_array_equal(alone[name].values, results[name].sel(case=[7]).values, err_msg=name)


def test_rerun_skips_finished_chunks_and_a_changed_file_is_refused(serial, tmp_path):
    path, out, results = serial
    chunk_times = {p.name: p.stat().st_mtime_ns for p in (out / "chunks").iterdir()}
    started = time.perf_counter()
    run_campaign(load_campaign(path), out, chunk_size=5, progress=False)
    assert {p.name: p.stat().st_mtime_ns for p in (out / "chunks").iterdir()} == chunk_times
    assert "chunks done: 3 of 3 (12 of 12 cases" in campaigns.campaign_status(out)
    changed = write(tmp_path, SMALL.replace("seed = 7", "seed = 8"))
    with pytest.raises(CampaignError, match="differs from the one that started .*--fresh"):
        run_campaign(load_campaign(changed), out, chunk_size=5, progress=False)
    with pytest.raises(CampaignError, match="--chunk-size: 4 differs from the 5"):
        run_campaign(load_campaign(path), out, chunk_size=4, progress=False)
    assert time.perf_counter() - started < 30


def test_fresh_run_replaces_the_folder(serial, tmp_path):
    path, _, results = serial
    out = tmp_path / "out"
    run_campaign(load_campaign(path), out, chunk_size=5, progress=False)
    changed = write(tmp_path, SMALL.replace("realizations = 3", "realizations = 2"), "changed.toml")
    fresh = tlp_ti.open_results(run_campaign(load_campaign(changed), out, chunk_size=5, progress=False, fresh=True))
    assert fresh.sizes["case"] == 8
    assert sorted(p.name for p in (out / "chunks").iterdir()) == ["chunk-00000.nc", "chunk-00001.nc"]


def test_status_command(serial):
    _, out, _ = serial
    done = tlp_ti_command("status", str(out), cwd=out)
    assert done.returncode == 0
    assert "campaign 'small'" in done.stdout and "results.nc: written" in done.stdout


@pytest.mark.slow
def test_dask_local_cluster_gives_bit_identical_results(serial, tmp_path):
    path, _, results = serial
    merged = run_campaign(load_campaign(path), tmp_path / "dask", chunk_size=5, workers=2, progress=False)
    assert_same_results(tlp_ti.open_results(merged).drop_attrs(), results.drop_attrs())


KILL_MARKER = "kill-marker"


def kill_worker_once(campaign, start, stop, threads=None):
    """Runs a chunk, except the first time in this folder: then the worker process dies mid-task."""
    marker = Path(os.environ["TLP_TI_TEST_FOLDER"]) / KILL_MARKER
    if start == 5 and not marker.exists():
        marker.write_text("killed")
        os.kill(os.getpid(), signal.SIGKILL)
    return run_chunk(campaign, start, stop, threads)


@pytest.mark.slow
def test_a_killed_worker_does_not_stop_the_campaign(serial, tmp_path, monkeypatch):
    path, _, results = serial
    monkeypatch.setenv("TLP_TI_TEST_FOLDER", str(tmp_path))
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    try:
        merged = run_campaign(load_campaign(path), tmp_path / "out", chunk_size=5, workers=2, progress=False, chunk_runner=kill_worker_once)
    finally:
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    assert (tmp_path / KILL_MARKER).exists()
    assert_same_results(tlp_ti.open_results(merged).drop_attrs(), results.drop_attrs())


def wait_for_a_finished_chunk(manifest: Path, timeout: float = 1200.0):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if manifest.exists() and any(c["done"] for c in json.loads(manifest.read_text())["chunks"]):
            return
        time.sleep(0.05)


@pytest.mark.slow
def test_a_run_killed_with_sigkill_resumes_to_the_same_results(serial, tmp_path):
    path, _, results = serial
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPOSITORY), os.environ.get("PYTHONPATH", "")]))
    command = [sys.executable, "-m", "tlp_ti", "run", str(path), "-o", "out", "--chunk-size", "2", "--no-progress"]
    process = subprocess.Popen(command, cwd=tmp_path, env=environment, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    manifest = tmp_path / "out" / "manifest.json"
    wait_for_a_finished_chunk(manifest)
    process.send_signal(signal.SIGKILL)
    process.wait()
    chunks = json.loads(manifest.read_text())["chunks"]
    assert any(c["done"] for c in chunks) and not all(c["done"] for c in chunks)
    assert not (tmp_path / "out" / "results.nc").exists()
    done = tlp_ti_command("run", str(path), "-o", "out", "--chunk-size", "2", "--no-progress", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert_same_results(tlp_ti.open_results(tmp_path / "out" / "results.nc").drop_attrs(), results.drop_attrs())


def test_interrupt_keeps_finished_chunks(serial, tmp_path):
    path, _, results = serial
    calls = []

    def interrupted(campaign, start, stop, threads=None):
        if calls:
            raise KeyboardInterrupt
        calls.append(start)
        return run_chunk(campaign, start, stop)

    with pytest.raises(KeyboardInterrupt):
        run_campaign(load_campaign(path), tmp_path / "out", chunk_size=5, progress=False, chunk_runner=interrupted)
    assert sorted(p.name for p in (tmp_path / "out" / "chunks").iterdir()) == ["chunk-00000.nc"]
    merged = run_campaign(load_campaign(path), tmp_path / "out", chunk_size=5, progress=False)
    assert_same_results(tlp_ti.open_results(merged).drop_attrs(), results.drop_attrs())


@pytest.mark.slow
def test_ctrl_c_exits_130_with_a_message(tmp_path):
    # 160 chunks: however fast the machine, the run is still going when the signal comes after the first
    path = write(tmp_path, SMALL.replace("duration = 120.0", "duration = 600.0").replace("realizations = 3", "realizations = 40"))
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPOSITORY), os.environ.get("PYTHONPATH", "")]))
    process = subprocess.Popen(
        [sys.executable, "-m", "tlp_ti", "run", str(path), "-o", "out", "--chunk-size", "1", "--no-progress"],
        cwd=tmp_path, env=environment, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        # a child inherits an ignored SIGINT (a test before may leave this process's so): give it the
        # terminal's default, as a shell does for a command in the foreground
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    manifest = tmp_path / "out" / "manifest.json"
    wait_for_a_finished_chunk(manifest)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=1200)
    assert process.returncode == 130, stderr[-2000:]
    assert "interrupted; finished chunks are kept" in stderr
    assert not list((tmp_path / "out" / "chunks").glob("*.tmp"))


def test_a_diverging_case_is_flagged_and_the_others_are_unaffected(tmp_path):
    base = """
    [campaign]
    duration = 60.0
    [current]
    surface_speed = SPEEDS
    [solver]
    nodes = 20
    """
    # a current of 10 km/s drives the platform past a hundred tether lengths: flagged as diverged
    with_runaway = tlp_ti.open_results(run_campaign(load_campaign(write(tmp_path, base.replace("SPEEDS", "[1.4, 1.0e4, 0.5]"), "a.toml")), tmp_path / "a", progress=False))
    without = tlp_ti.open_results(run_campaign(load_campaign(write(tmp_path, base.replace("SPEEDS", "[1.4, 0.5]"), "b.toml")), tmp_path / "b", progress=False))
    assert with_runaway.status.values.tolist() == [0, 1, 0]
    assert np.isnan(with_runaway.surge_std.sel(case=1)).all()
    for name in ("surge_std", "restoring_force_max", "amplification"):
        np.testing.assert_array_equal(with_runaway[name].isel(case=[0, 2]).values, without[name].values)


def test_unwritable_output_folder_is_a_clear_error(tmp_path):
    path = write(tmp_path, SMALL)
    (tmp_path / "a_file").write_text("")
    done = tlp_ti_command("run", str(path), "-o", str(tmp_path / "a_file" / "out"), "--no-progress", cwd=tmp_path)
    assert done.returncode == 1
    assert "cannot be written" in done.stderr and "a_file" in done.stderr


def test_a_full_disk_leaves_no_corrupt_file(serial, tmp_path, monkeypatch):
    path, _, _ = serial

    def full(self, target, *args, **kwargs):
        with open(target, "wb") as handle:
            handle.write(b"CDF\x01 partial")
        raise OSError(28, "No space left on device")

    def full_store(self, store, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", full)
    # write_netcdf's path for data in memory
    monkeypatch.setattr(xr.Dataset, "dump_to_store", full_store)
    with pytest.raises(OSError, match="No space left on device"):
        run_campaign(load_campaign(path), tmp_path / "out", chunk_size=5, progress=False)
    leftovers = [p.name for p in (tmp_path / "out" / "chunks").iterdir()]
    assert leftovers == []
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert not any(c["done"] for c in manifest["chunks"])


@pytest.mark.parametrize(
    "change, message",
    [
        (("peak_period = [12.0, 14.0]", "peak_perod = [12.0, 14.0]"), "sea.peak_perod: is not a known key (did you mean sea.peak_period?)"),
        (("[solver]", "[solvr]"), "solvr: is not a section; sections are campaign, platform"),
        (("nodes = 20", 'nodes = "twenty"'), "solver.nodes: must be an integer >= 4 and <= 20000, got 'twenty'"),
        (("significant_height = 10.0", "significant_height = -10.0"), "sea.significant_height: must be > 0 m, got -10.0"),
        (("length = [300.0, 600.0]", "length = []"), "tether.length: is an empty sweep"),
        (("length = [300.0, 600.0]", "length = [300.0, -600.0]"), "tether.length: must be > 0 m, got -600.0"),
        (("spectrum = \"jonswap\"", "spectrum = \"jonswop\""), "sea.spectrum: must be one of 'regular', 'jonswap'"),
        (("[tether]", "[platform]\npreset = \"hutton\"\n[tether]"), "platform.preset: must be one of 'simiu-carasso-1985', 'issc-tlp', 'mit-nrel-tlp', got 'hutton'"),
        (("low = 1.0, high = 1.5", "low = 1.5, high = 1.0"), "tether.drag_coefficient: uniform distribution needs low < high"),
        (("distribution = \"uniform\"", "distribution = \"weibull\""), "tether.drag_coefficient: distribution must be one of uniform, normal, lognormal"),
        (("realizations = 3", "realizations = 0"), "sea.realizations: must be an integer >= 1, got 0"),
        (("duration = 120.0", "duration = -120.0"), "campaign.duration: must be a number > 0, got -120.0"),
        (("seed = 7", "seed = 7\nmodels = [\"bent\"]"), "campaign.models: must be a non-empty list of distinct models"),
        (("seed = 7", "seed = 7\nzip = [[\"tether.length\", \"sea.peak_period\"]]\n"), None),
        (("[solver]", "[output]\nhistory_interval = 0\n[solver]"), "output.history_interval: must be a number > 0 s, got 0"),
    ],
)
def test_bad_campaign_files_exit_2_naming_file_key_and_reason(tmp_path, change, message):
    path = write(tmp_path, SMALL.replace(*change))
    done = tlp_ti_command("run", str(path), "-o", "out", "--no-progress", cwd=tmp_path)
    if message is None:  # zipping two sweeps of equal length is fine
        assert done.returncode == 0, done.stderr
        return
    assert done.returncode == 2, done.stderr
    assert f"{path}: {message}" in done.stderr
    assert not (tmp_path / "out").exists()


def test_invalid_toml_and_missing_file(tmp_path):
    path = write(tmp_path, "[campaign\nname = 1")
    done = tlp_ti_command("run", str(path), "-o", "out", cwd=tmp_path)
    assert done.returncode == 2 and "is not valid TOML" in done.stderr
    done = tlp_ti_command("run", str(tmp_path / "absent.toml"), "-o", "out", cwd=tmp_path)
    assert done.returncode == 2 and "absent.toml: file: cannot be read" in done.stderr


def test_report_command_makes_figures_and_summary(serial):
    _, out, _ = serial
    done = tlp_ti_command("report", str(out), "--capacity", "5e6", cwd=out)
    assert done.returncode == 0, done.stderr
    for name in ("fig_tether_length.png", "fig_sea_peak_period.png", "fig_extreme_loads.png", "report.md"):
        assert (out / name).exists(), name
    assert not (out / "fig_sea_realization.png").exists()
    text = (out / "report.md").read_text()
    assert "small" in text and "tether_length" in text


def test_report_of_an_unfinished_campaign_is_refused(tmp_path):
    done = tlp_ti_command("report", str(tmp_path), cwd=tmp_path)
    assert done.returncode == 2 and "results.nc" in done.stderr and "Traceback" not in done.stderr


@pytest.mark.slow
def test_an_existing_scheduler_is_used(serial, tmp_path):
    from distributed import LocalCluster

    path, _, results = serial
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        merged = run_campaign(load_campaign(path), tmp_path / "out", chunk_size=6, scheduler=cluster.scheduler_address, progress=False)
    assert_same_results(tlp_ti.open_results(merged).drop_attrs(), results.drop_attrs())
