"""Campaign runs that survive faults: damaged chunk files, two runs of one folder, temporary files
of a killed run, SIGTERM, a Dask worker killed from outside, an unreachable scheduler, bad
--workers, -o and damaged manifests."""

import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import cloudpickle
import numpy as np
import pytest

import tlp_ti
from tlp_ti.campaigns import CampaignError, load_campaign, run_campaign, run_chunk
from tlp_ti.campaigns import runner
from tlp_ti.campaigns.runner import CampaignLocked, campaign_status, merge_chunks
from tlp_ti.cli import main

REPOSITORY = Path(__file__).resolve().parents[1]

TINY = """
[campaign]
name = "tiny"
seed = 5
duration = 60.0
spinup = 10.0

[tether]
length = [300.0, 600.0]
drag_coefficient = { distribution = "uniform", low = 1.0, high = 1.5 }

[sea]
spectrum = "jonswap"
significant_height = 8.0
peak_period = 12.0
realizations = 3

[solver]
nodes = 20
"""


def write(folder: Path, text: str, name: str = "tiny.toml") -> Path:
    path = folder / name
    path.write_text(textwrap.dedent(text))
    return path


def environment() -> dict:
    return dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPOSITORY), os.environ.get("PYTHONPATH", "")]))


def tlp_ti_command(*arguments, cwd):
    return subprocess.run([sys.executable, "-m", "tlp_ti", *arguments], cwd=cwd, env=environment(), capture_output=True, text=True, timeout=1200)


def assert_same_results(path: Path, reference):
    results = tlp_ti.open_results(path)
    assert results.sizes == reference.sizes
    for name in list(reference.data_vars) + list(reference.coords):
        np.testing.assert_array_equal(results[name].values, reference[name].values, err_msg=name)


def manifest_of(folder: Path) -> dict:
    return json.loads((folder / "manifest.json").read_text())


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    """The tiny campaign run serially, 3 chunks of 2 cases: the reference every fault is held to."""
    root = tmp_path_factory.mktemp("faults")
    path = write(root, TINY)
    run_campaign(load_campaign(path), root / "serial", chunk_size=2, progress=False)
    return path, root / "serial", tlp_ti.open_results(root / "serial" / "results.nc").drop_attrs()


def copy_of(serial, tmp_path) -> Path:
    _, folder, _ = serial
    copy = tmp_path / "out"
    shutil.copytree(folder, copy)
    return copy


def damage(folder: Path):
    """Chunk 1 cut to half its length, chunk 2 zeroed at its full length."""
    cut = folder / "chunks" / "chunk-00001.nc"
    cut.write_bytes(cut.read_bytes()[: cut.stat().st_size // 2])
    zeroed = folder / "chunks" / "chunk-00002.nc"
    zeroed.write_bytes(bytes(zeroed.stat().st_size))


def test_finished_chunks_record_their_size_and_sha256(serial):
    import hashlib

    _, folder, _ = serial
    for chunk in manifest_of(folder)["chunks"]:
        content = (folder / chunk["file"]).read_bytes()
        assert chunk["done"] is True
        assert chunk["bytes"] == len(content)
        assert chunk["sha256"] == hashlib.sha256(content).hexdigest()


def test_run_computes_damaged_chunks_again_and_says_so(serial, tmp_path):
    path, _, reference = serial
    out = copy_of(serial, tmp_path)
    written = manifest_of(out)["chunks"]
    damage(out)
    untouched = (out / "chunks" / "chunk-00000.nc").stat().st_mtime_ns
    status = tlp_ti_command("status", str(out), cwd=tmp_path)
    assert status.returncode == 0, status.stderr
    assert "chunks done: 1 of 3" in status.stdout and "pending chunks: 1, 2" in status.stdout
    assert "results.nc: not yet written" in status.stdout
    done = tlp_ti_command("run", str(path), "-o", str(out), "--chunk-size", "2", "--no-progress", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    half = written[1]["bytes"] // 2
    assert f"chunk 1 (cases 2-3) was finished but its file has {half} bytes where {written[1]['bytes']} were written; computing it again" in done.stderr
    assert "chunk 2 (cases 4-5) was finished but its file's content differs from what was written (sha256); computing it again" in done.stderr
    assert "chunk 0" not in done.stderr and "Traceback" not in done.stderr
    assert (out / "chunks" / "chunk-00000.nc").stat().st_mtime_ns == untouched
    recomputed = manifest_of(out)["chunks"]
    assert recomputed[0] == written[0]
    assert all(c["done"] and c["bytes"] == (out / c["file"]).stat().st_size for c in recomputed)
    assert_same_results(out / "results.nc", reference)


def test_api_run_and_merge_find_damaged_chunks(serial, tmp_path, capsys):
    path, _, reference = serial
    out = copy_of(serial, tmp_path)
    damage(out)
    (out / "chunks" / "chunk-00000.nc").unlink()
    with pytest.raises(OSError, match=r"chunk-00000.nc: chunk 0 was finished but its file is missing; run the campaign again"):
        merge_chunks(out)
    capsys.readouterr()
    run_campaign(load_campaign(path), out, chunk_size=2, progress=False)
    err = capsys.readouterr().err
    assert "chunk 0 (cases 0-1) was finished but its file is missing; computing it again" in err
    assert "chunk 1 (cases 2-3)" in err and "chunk 2 (cases 4-5)" in err
    assert_same_results(out / "results.nc", reference)


def test_a_chunk_damaged_before_the_merge_is_computed_again(serial, tmp_path, capsys, monkeypatch):
    path, _, reference = serial
    out = tmp_path / "out"
    original = runner._finish_chunk
    cut = []

    def finish_then_cut(folder, manifest, index, ds, campaign):
        original(folder, manifest, index, ds, campaign)
        if index == 1 and not cut:  # disk trouble after the chunk was marked done
            cut.append(index)
            chunk = folder / manifest["chunks"][index]["file"]
            chunk.write_bytes(chunk.read_bytes()[:1000])

    monkeypatch.setattr(runner, "_finish_chunk", finish_then_cut)
    run_campaign(load_campaign(path), out, chunk_size=2, progress=False)
    assert cut == [1]
    assert "chunk 1 (cases 2-3) was finished but its file has 1000 bytes" in capsys.readouterr().err
    assert_same_results(out / "results.nc", reference)


def test_chunks_of_a_manifest_without_checksums_are_opened_to_check_them(serial, tmp_path, capsys):
    path, _, reference = serial
    out = copy_of(serial, tmp_path)
    manifest = manifest_of(out)
    for chunk in manifest["chunks"]:
        del chunk["sha256"], chunk["bytes"]
    (out / "manifest.json").write_text(json.dumps(manifest))
    damage(out)
    untouched = (out / "chunks" / "chunk-00000.nc").stat().st_mtime_ns
    run_campaign(load_campaign(path), out, chunk_size=2, progress=False)
    err = capsys.readouterr().err
    assert "chunk 1 (cases 2-3) was finished but its file does not read as NetCDF" in err
    assert "chunk 2 (cases 4-5) was finished but its file does not read as NetCDF" in err
    assert "chunk 0" not in err
    assert (out / "chunks" / "chunk-00000.nc").stat().st_mtime_ns == untouched
    # the sound chunk has its checksum now
    assert all("sha256" in c for c in manifest_of(out)["chunks"])
    assert_same_results(out / "results.nc", reference)


def write_lock(folder: Path, **changes) -> Path:
    record = {"pid": os.getpid(), "host": socket.gethostname(), "started": "2026-01-02T03:04:05+00:00", "started_at": time.time()}
    record.update(changes)
    path = folder / "run.lock"
    path.write_text(json.dumps(record))
    return path


def test_a_folder_held_by_a_running_run_is_refused_naming_the_holder(serial, tmp_path, capsys):
    path, _, _ = serial
    out = copy_of(serial, tmp_path)
    lock = write_lock(out)
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    with pytest.raises(CampaignLocked, match=rf"is in use by another tlp-ti run \(pid {os.getpid()} on {socket.gethostname()}, started 2026-01-02T03:04:05\+00:00, still running\)"):
        run_campaign(load_campaign(path), out, chunk_size=2, progress=False)
    assert main(["run", str(path), "-o", str(out), "--chunk-size", "2", "--no-progress"]) == 1
    err = capsys.readouterr().err
    assert f"pid {os.getpid()}" in err and f"delete {lock}" in err and "Traceback" not in err
    assert f"running now: pid {os.getpid()} on {socket.gethostname()}" in campaign_status(out)
    # nothing written, nothing removed, the lock left to its holder
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before


def test_a_lock_of_another_machine_is_refused(serial, tmp_path):
    path, _, _ = serial
    out = copy_of(serial, tmp_path)
    write_lock(out, host="elsewhere.example", pid=1)
    with pytest.raises(CampaignLocked, match="pid 1 on elsewhere.example, .*another machine: whether it still runs cannot be seen from here"):
        run_campaign(load_campaign(path), out, chunk_size=2, progress=False)


def ended_pid() -> int:
    process = subprocess.Popen([sys.executable, "-c", "pass"])
    process.wait()
    return process.pid


@pytest.mark.parametrize(
    "lock, said",
    [
        ({"pid": "ended"}, "taking over the lock of a run that no longer runs (pid {pid} on"),
        # this very pid, but the lock was taken before this process started: a pid given again
        ({"started_at": 1.0}, "taking over the lock of a run that no longer runs (pid {pid} on"),
        (None, "taking over the lock of a run that no longer runs (unreadable run.lock)"),
    ],
)
def test_a_lock_whose_run_has_ended_is_taken_over(serial, tmp_path, capsys, lock, said):
    path, _, reference = serial
    out = copy_of(serial, tmp_path)
    (out / "results.nc").unlink()
    if lock is None:
        (out / "run.lock").write_text("")
        old = time.time() - 60
        os.utime(out / "run.lock", (old, old))
        pid = None
    else:
        if lock.get("pid") == "ended":
            lock = {"pid": ended_pid()}
        write_lock(out, **lock)
        pid = lock.get("pid", os.getpid())
    run_campaign(load_campaign(path), out, chunk_size=2, progress=False)
    assert said.format(pid=pid) in capsys.readouterr().err
    assert not (out / "run.lock").exists()
    assert_same_results(out / "results.nc", reference)


KILL_ON_RENAME_TO = """
import os, signal, sys
from pathlib import Path
real_replace = os.replace

def replace(source, target, *args, **kwargs):
    if Path(target).name == sys.argv[3]:
        os.kill(os.getpid(), signal.SIGKILL)
    return real_replace(source, target, *args, **kwargs)

os.replace = replace
from tlp_ti.campaigns import load_campaign, run_campaign
run_campaign(load_campaign(sys.argv[1]), sys.argv[2], chunk_size=2, progress=False)
"""


@pytest.mark.slow
def test_temporary_files_of_a_run_killed_while_writing_are_removed_by_the_next(serial, tmp_path, capsys):
    path, _, reference = serial
    out = tmp_path / "out"
    # killed with the chunk's temporary file written in full, before its rename
    killed = subprocess.run([sys.executable, "-c", KILL_ON_RENAME_TO, str(path), str(out), "chunk-00001.nc"], env=environment(), capture_output=True, text=True, timeout=1200)
    assert killed.returncode == -signal.SIGKILL, killed.stderr
    assert len(list((out / "chunks").glob(".chunk-00001.nc.*.tmp"))) == 1
    # killed again, with the merged file's temporary written
    killed = subprocess.run([sys.executable, "-c", KILL_ON_RENAME_TO, str(path), str(out), "results.nc"], env=environment(), capture_output=True, text=True, timeout=1200)
    assert killed.returncode == -signal.SIGKILL, killed.stderr
    assert "removed 1 temporary file(s) an interrupted run left: chunks/.chunk-00001.nc." in killed.stderr
    assert "taking over the lock of a run that no longer runs" in killed.stderr
    assert not list((out / "chunks").glob(".*.tmp"))
    leftover = list(out.glob(".results.nc.*.tmp"))
    assert len(leftover) == 1
    # names like the temporary ones but not a run's own, or outside the folder, are kept
    keep = [out / "notes.tmp", out / ".results.nc.tmp.old", tmp_path / ".results.nc.abcdefgh.tmp"]
    for other in keep:
        other.write_text("kept")
    run_campaign(load_campaign(path), out, chunk_size=2, progress=False)
    assert f"removed 1 temporary file(s) an interrupted run left: {leftover[0].name}" in capsys.readouterr().err
    assert not leftover[0].exists() and all(other.read_text() == "kept" for other in keep)
    assert_same_results(out / "results.nc", reference)


def wait_for(condition, timeout=1200.0):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if condition():
            return True
        time.sleep(0.05)
    return False


def finished_chunks(folder: Path) -> int:
    try:
        return sum(c["done"] for c in manifest_of(folder)["chunks"])
    except (OSError, ValueError, KeyError):
        return 0


@pytest.mark.slow
def test_a_second_run_is_refused_and_sigterm_stops_the_first_resumably(tmp_path):
    # long enough (400 chunks) to be still running while the second run starts and is refused
    path = write(tmp_path, TINY.replace("duration = 60.0", "duration = 3600.0").replace("realizations = 3", "realizations = 200"))
    out = tmp_path / "out"
    first = subprocess.Popen(
        [sys.executable, "-m", "tlp_ti", "run", str(path), "-o", "out", "--chunk-size", "1", "--no-progress"],
        cwd=tmp_path, env=environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        assert wait_for(lambda: finished_chunks(out) > 0)
        holder = json.loads((out / "run.lock").read_text())
        assert holder["pid"] == first.pid and holder["host"] == socket.gethostname()
        second = tlp_ti_command("run", str(path), "-o", "out", "--chunk-size", "1", "--no-progress", cwd=tmp_path)
        assert first.poll() is None, "the first run ended before the second was refused"
        assert second.returncode == 1
        assert f"is in use by another tlp-ti run (pid {first.pid} on {socket.gethostname()}, started {holder['started']}, still running)" in second.stderr
        assert "Traceback" not in second.stderr
        first.send_signal(signal.SIGTERM)
        _, stderr = first.communicate(timeout=1200)
    finally:
        if first.poll() is None:
            first.kill()
            first.wait()
    assert first.returncode == 143, stderr
    assert "tlp-ti: terminated (SIGTERM); finished chunks are kept, run the same command again to continue" in stderr
    assert "Traceback" not in stderr
    # resumable: the lock released, no temporary file left, finished chunks kept with their files
    assert not (out / "run.lock").exists()
    assert not list(out.rglob("*.tmp"))
    chunks = manifest_of(out)["chunks"]
    finished = [c for c in chunks if c["done"]]
    assert 0 < len(finished) < len(chunks)
    assert all((out / c["file"]).stat().st_size == c["bytes"] for c in finished)
    assert "chunks done: " in campaign_status(out) and "running now" not in campaign_status(out)


def test_sigterm_handler_is_restored_after_the_run(serial, tmp_path):
    path, _, _ = serial
    before = signal.getsignal(signal.SIGTERM)
    assert main(["run", str(path), "-o", str(tmp_path / "out"), "--chunk-size", "2", "--no-progress"]) == 0
    assert signal.getsignal(signal.SIGTERM) is before


STARTED = "started"


def record_then_run(campaign, start, stop, threads=None):
    """A chunk that says which worker process runs it, then takes long enough to be killed mid-way."""
    folder = Path(os.environ["TLP_TI_TEST_FOLDER"])
    (folder / f"{STARTED}-{start}-{os.getpid()}").write_text("")
    time.sleep(1.0)
    return run_chunk(campaign, start, stop, threads)


@pytest.mark.slow
def test_a_dask_worker_killed_from_outside_mid_chunk_changes_nothing(serial, tmp_path, monkeypatch):
    path, _, reference = serial
    markers = tmp_path / "markers"
    markers.mkdir()
    monkeypatch.setenv("TLP_TI_TEST_FOLDER", str(markers))
    killed = []

    def kill_a_running_worker():
        if wait_for(lambda: any(markers.iterdir()), timeout=1200):
            marker = sorted(markers.iterdir())[0]
            pid = int(marker.name.rsplit("-", 1)[1])
            os.kill(pid, signal.SIGKILL)
            killed.append((marker.name, pid))

    killer = threading.Thread(target=kill_a_running_worker)
    killer.start()
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    try:
        merged = run_campaign(load_campaign(path), tmp_path / "out", chunk_size=2, workers=2, progress=False, chunk_runner=record_then_run)
    finally:
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
        killer.join()
    assert killed, "no worker was killed"
    name, pid = killed[0]
    start = name.split("-")[1]
    # the chunk the killed worker was running ran again in another worker process
    again = [m.name for m in markers.iterdir() if m.name.startswith(f"{STARTED}-{start}-") and m.name != name]
    assert again and all(int(m.rsplit("-", 1)[1]) != pid for m in again)
    assert_same_results(merged, reference)


def kill_the_worker(campaign, start, stop, threads=None):
    if start == 2:
        os.kill(os.getpid(), signal.SIGKILL)
    return run_chunk(campaign, start, stop, threads)


@pytest.mark.slow
def test_a_chunk_that_kills_every_worker_is_a_clear_error(serial, tmp_path, monkeypatch, capsys):
    import dask

    path, _, _ = serial
    monkeypatch.setattr(runner, "run_chunk", kill_the_worker)
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    try:
        # the scheduler (in this process) gives up on the chunk at the first death
        with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
            code = main(["run", str(path), "-o", str(tmp_path / "out"), "--chunk-size", "2", "--workers", "2", "--no-progress"])
    finally:
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    err = capsys.readouterr().err
    assert code == 1, err
    assert "chunk 1 (cases 2-3) ended the worker process running it, 1 time(s)" in err and "run the same command again" in err
    assert not (tmp_path / "out" / "run.lock").exists()


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.mark.parametrize(
    "address, message",
    [
        ("tcp://10.0.0.5:notaport", "invalid literal for int()"),
        ("tcp://10.0.0.5", "missing port number"),
        ("nosuch://10.0.0.5:8786", "unknown address scheme 'nosuch'"),
        ("tcp://10.0.0.5:99999", "port 99999 is not from 1 to 65535"),
        ("", "a Dask scheduler address such as tcp://10.0.0.5:8786"),
    ],
)
def test_an_unparsable_scheduler_address_exits_2_writing_nothing(serial, tmp_path, capsys, address, message):
    path, _, _ = serial
    assert main(["run", str(path), "-o", str(tmp_path / "out"), "--scheduler", address, "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "--scheduler must be a Dask scheduler address such as tcp://10.0.0.5:8786" in err and message in err
    with pytest.raises(CampaignError, match="--scheduler: must be a Dask scheduler address"):
        run_campaign(load_campaign(path), tmp_path / "out", scheduler=address, progress=False)
    assert not (tmp_path / "out").exists()


def test_an_unreachable_scheduler_exits_1_naming_it_before_anything_is_written(serial, tmp_path, capsys, monkeypatch):
    path, _, _ = serial
    monkeypatch.setattr(runner, "SCHEDULER_CONNECT_TIMEOUT", 1.0)
    address = f"tcp://127.0.0.1:{free_port()}"
    started = time.perf_counter()
    assert main(["run", str(path), "-o", str(tmp_path / "out"), "--scheduler", address, "--no-progress"]) == 1
    assert time.perf_counter() - started < 60
    err = capsys.readouterr().err
    assert f"tlp-ti: error: --scheduler {address}: no Dask scheduler answered within 1 s" in err
    assert "Traceback" not in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("workers", ["1e10", "10000000000", "0", "-1", "two", "2.5"])
def test_workers_out_of_range_exit_2_naming_workers_and_its_range(serial, tmp_path, capsys, workers):
    path, _, _ = serial
    assert main(["run", str(path), "-o", str(tmp_path / "out"), "--workers", workers, "--no-progress"]) == 2
    err = capsys.readouterr().err
    most = 4 * (os.cpu_count() or 1)
    assert f"tlp-ti: error: --workers must be an integer from 1 to {most} (4 x the {os.cpu_count()} CPU cores of this machine), got '{workers}'" in err
    assert "chunk" not in err and "memory" not in err
    assert not (tmp_path / "out").exists()


def test_workers_out_of_range_through_the_api(serial, tmp_path):
    path, _, _ = serial
    for workers in (0, 10**10, True, 2.0):
        with pytest.raises(CampaignError, match="--workers: must be an integer from 1 to"):
            run_campaign(load_campaign(path), tmp_path / "out", workers=workers, progress=False)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("output", ["", "   "])
def test_an_empty_output_path_is_refused(serial, tmp_path, capsys, monkeypatch, output):
    path, _, _ = serial
    monkeypatch.chdir(tmp_path)
    assert main(["run", str(path), "-o", output, "--no-progress"]) == 2
    assert f"tlp-ti: error: -o/--output must be a folder path, not empty, got {output!r}" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(CampaignError, match="folder: must be a folder path"):
        run_campaign(load_campaign(path), output, progress=False)


@pytest.mark.parametrize(
    "content, key, reason",
    [
        (lambda text: text[: len(text) // 2], "file", "is not valid JSON"),
        (lambda text: "", "file", "is empty"),
        (lambda text: "not json at all", "file", "is not valid JSON"),
        (lambda text: "[1, 2, 3]", "file", "holds an array, not an object"),
        (lambda text: b"\xff\xfe", "file", "is not valid JSON"),
        (lambda text: text.replace('"chunk_size": 2', '"chunk_size": "two"'), "chunk_size", "must be an integer, got 'two'"),
        (lambda text: text.replace('"done": true', '"done": "yes"', 1), r"chunks\[0\].done", "must be true or false, got 'yes'"),
        (lambda text: text.replace('"chunks/chunk-00001.nc"', '"../elsewhere.nc"'), r"chunks\[1\].file", "must be 'chunks/chunk-00001.nc'"),
        (lambda text: text.replace('"start": 2', '"start": 3'), r"chunks\[1\].start", "must be 2"),
        (lambda text: text.replace('"identity"', '"identiti"'), "identity", "is missing"),
    ],
)
def test_a_damaged_manifest_is_named_with_the_way_to_recover(serial, tmp_path, capsys, content, key, reason):
    path, _, reference = serial
    out = copy_of(serial, tmp_path)
    manifest = out / "manifest.json"
    damaged = content(manifest.read_text())
    manifest.write_bytes(damaged if isinstance(damaged, bytes) else damaged.encode())
    for command in (["status", str(out)], ["run", str(path), "-o", str(out), "--chunk-size", "2", "--no-progress"]):
        assert main(command) == 2, command
        err = capsys.readouterr().err
        assert err.startswith(f"tlp-ti: error: {manifest}: ")
        assert reason in err
        assert f"tlp-ti run FILE -o {out} --fresh starts the campaign over (so does deleting the folder)" in err
    with pytest.raises(CampaignError, match=rf"{key}: {re.escape(reason)}"):
        campaign_status(out)
    # the way out the message gives
    assert main(["run", str(path), "-o", str(out), "--chunk-size", "2", "--no-progress", "--fresh"]) == 0
    assert_same_results(out / "results.nc", reference)


def test_status_of_a_missing_folder_or_one_without_campaign_exits_2_like_a_missing_file(tmp_path, capsys):
    assert main(["status", str(tmp_path / "absent")]) == 2
    assert f"{tmp_path / 'absent'}: folder: does not exist" in capsys.readouterr().err
    assert main(["status", str(tmp_path)]) == 2
    assert "folder: holds no campaign (manifest.json not found)" in capsys.readouterr().err
    assert main(["status", " "]) == 2
    assert "folder must be a campaign folder's path, not empty" in capsys.readouterr().err
    # as a missing campaign file
    assert main(["run", str(tmp_path / "absent.toml"), "-o", str(tmp_path / "out")]) == 2


def test_an_interrupt_is_held_while_a_file_is_written_and_raised_when_it_is_done():
    with pytest.raises(KeyboardInterrupt):
        with runner._interrupts_held():
            runner.interrupt(signal.SIGTERM, None)  # kept, not raised, inside
            inside = True
    assert inside
    with runner._interrupts_held():
        with pytest.raises(KeyboardInterrupt):
            with runner._interrupts_allowed():
                runner.interrupt(signal.SIGINT, None)  # computing: at once
    with runner._interrupts_held():
        runner.interrupt(signal.SIGINT, None)
        with pytest.raises(KeyboardInterrupt):
            with runner._interrupts_allowed():  # the kept one, where stopping is safe again
                pytest.fail("the kept interrupt was not raised first")
    assert not runner._Interrupts.pending and runner._Interrupts.holding == 0


def test_ctrl_c_while_a_chunk_is_written_stops_after_it_with_the_chunk_kept(serial, tmp_path, monkeypatch):
    """Ctrl-C landing inside write_netcdf (where xarray holds its file lock) waits for the
    chunk's file and its manifest entry, then stops the run: resumable, nothing half-written."""
    from tlp_ti import dataset

    path, _, reference = serial
    write = dataset.write_netcdf
    signalled = []

    def write_then_signal(ds, target, **options):
        if not signalled and "chunk" in Path(target).name:
            signalled.append(target)
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.2)  # the handler has run by now, in the middle of the write
        return write(ds, target, **options)

    monkeypatch.setattr(dataset, "write_netcdf", write_then_signal)
    # the run installs its handler only over Python's own: put that in place, whatever ran before
    monkeypatch.setattr(runner._Interrupts, "holding", 0)
    monkeypatch.setattr(runner._Interrupts, "pending", False)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    out = tmp_path / "out"
    try:
        with pytest.raises(KeyboardInterrupt):
            run_campaign(load_campaign(path), out, chunk_size=2, progress=False)
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
    chunks = manifest_of(out)["chunks"]
    assert [c["done"] for c in chunks] == [True, False, False]
    assert (out / chunks[0]["file"]).stat().st_size == chunks[0]["bytes"]
    assert not list(out.rglob("*.tmp")) and not (out / "run.lock").exists()
    monkeypatch.setattr(dataset, "write_netcdf", write)
    run_campaign(load_campaign(path), out, chunk_size=2, progress=False)
    assert tlp_ti.open_results(out / "results.nc").drop_attrs().identical(reference)
