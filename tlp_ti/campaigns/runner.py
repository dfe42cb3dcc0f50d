"""Running campaigns: cases -> chunks -> NetCDF, with a manifest, resumable, serial or on Dask.

Each chunk is one Taichi batch, written to a temporary name and renamed, then marked done in
``manifest.json`` with its size and sha256; ``results.nc`` merges the chunks along ``case``.
One run at a time holds a folder (``run.lock``); a finished chunk whose file no longer matches
its checksum is computed again.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import math
import os
import re
import shutil
import socket
import threading
import time
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

import numpy as np

from .config import STATISTICS_INTERVAL, Campaign, CampaignError
from ..dataset import file_digest
from ..errors import ParameterError

log = logging.getLogger(__name__)

MANIFEST = "manifest.json"
RESULTS = "results.nc"
SITE = "site.nc"
CHUNKS = "chunks"
LOCK = "run.lock"
# A remote scheduler must answer within this before anything is written.
SCHEDULER_CONNECT_TIMEOUT = 10.0
# More local workers than this only divide the machine's memory and cores further.
WORKERS_PER_CPU = 4

# simulate's memory budget for a chunk's sub-batches (wave tables and outputs): half of
# simulate's default, since a campaign's process also holds the chunk's results and merges them.
# Results do not depend on it (nor on how cases are grouped); measured no slower
# (benchmarks/RESULTS.md).
CHUNK_MEMORY_BUDGET = 384 * 2**20


def chunk_ranges(n_cases: int, chunk_size: int) -> list[tuple[int, int]]:
    return [(start, min(start + chunk_size, n_cases)) for start in range(0, n_cases, chunk_size)]


@dataclass(frozen=True)
class RunPlan:
    """What :func:`check_run` sized: the output interval the chunks run with, each chunk's
    pre-flight size (:class:`tlp_ti.engine.preflight.RunSize`) and the bytes one case adds to
    the merged results."""

    interval: float
    chunks: tuple
    results_per_case: int


def check_run(campaign: Campaign, chunk_size: int, workers: int | None = None, scheduler: str | None = None) -> RunPlan:
    """Every chunk through the pre-flight check (step counts, memory; see
    :mod:`tlp_ti.engine.preflight`) before anything is written; errors name the file and the key.
    Memory is checked against this machine's, shared by ``workers`` local workers; not at all for
    a remote ``scheduler``. The merged results, which this machine holds whatever runs the chunks
    (``tlp-ti report`` reads them whole), are checked against its memory from one case's size
    times the number of cases, after the first chunk and before the cases past it are looked at.
    Returns the sizes."""
    from collections.abc import Sequence

    from ..engine.batch import check_steps
    from ..engine.preflight import available_memory, format_bytes, preflight, run_size
    from ..errors import ParameterError

    if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1:
        raise CampaignError(campaign.file, "--chunk-size", f"must be an integer >= 1, got {chunk_size!r}")
    history = campaign.history_interval is not None
    interval = campaign.history_interval if history else STATISTICS_INTERVAL
    keys = {
        "duration": "campaign.duration",
        "history_interval": "output.history_interval" if history else None,
        "statistics": "statistics only (no [output] history_interval)",
    }
    local = available_memory()
    available = None if scheduler is not None else local
    if available is not None and workers:
        available //= workers
    settings = {
        "history": history, "spectral_interval": max(campaign.spectral_interval, interval), "memory_budget": CHUNK_MEMORY_BUDGET,
        "fatigue": campaign.fatigue is not None,
    }

    class CampaignCases(Sequence):
        """The campaign's cases, each built when first looked at (parse_campaign builds them all
        as it reads a file; a campaign without them, e.g. one sent to a worker, builds only those
        checked); check_steps numbers them within the campaign."""

        def __len__(self):
            return campaign.n_cases

        def __getitem__(self, index):
            if isinstance(index, slice):
                return [campaign.case(i)[0] for i in range(*index.indices(campaign.n_cases))]
            return campaign.case(index)[0]

    cases = CampaignCases()
    ranges = chunk_ranges(campaign.n_cases, chunk_size)

    def check_chunk(number, start, stop):
        return preflight(
            cases[start:stop], campaign.models, campaign.duration, interval, **settings,
            available=available, keys=keys, label=f"chunk {number} ({stop - start} cases)", precision=campaign.precision,
        )

    try:
        # The first chunk's refusals come first, then what the merge needs, then the other chunks'.
        first_start, first_stop = ranges[0]
        check_steps(cases[first_start:first_stop], campaign.duration, interval, keys=keys, label="the campaign")
        sizes = [check_chunk(0, first_start, first_stop)]
        # Every case keeps the same outputs, so one case gives the size of all.
        per_case = run_size(cases[0:1], campaign.models, campaign.duration, interval, **settings).parts["results"]
        merged = per_case * campaign.n_cases
        if local is not None and merged > local:
            advice = "statistics only (no [output] history_interval)" if history else "a larger output.spectral_interval"
            raise CampaignError(
                campaign.file,
                campaign.largest_factor(),
                f"gives {campaign.count_text()}, whose merged results take {format_bytes(merged)} ({format_bytes(per_case)} a case) "
                f"and {format_bytes(local)} is available on this machine, which merges them: at most {local // per_case:,} cases "
                f"fit; fewer cases, {advice} or a shorter campaign.duration",
            )
        # numbered within the campaign (the first chunk's cases pass again)
        check_steps(cases, campaign.duration, interval, keys=keys, label="the campaign")
        sizes += [check_chunk(number, start, stop) for number, (start, stop) in enumerate(ranges[1:], start=1)]
    except ParameterError as error:
        raise CampaignError(campaign.file, error.key, f"must be {error.requirement}, got {error.value!r}") from None
    return RunPlan(interval, tuple(sizes), per_case)


def run_chunk(campaign: Campaign, start: int, stop: int, threads: int | None = None, progress=None):
    """Simulate cases [start, stop) and return their Dataset (statistics per case and model,
    the random-sea statistics per case, and histories if the campaign asks for them). Starts
    Taichi in this process on first use: once per Dask worker. ``progress``: as
    :func:`tlp_ti.simulate` takes it (a function is called with the fraction of the chunk's
    time steps done, after each launch); results do not depend on it."""
    from ..engine.runtime import init
    from ..analysis.ensemble import random_sea_statistics
    from ..dataset import attributes
    from ..simulation import simulate

    # [solver] precision: every chunk of the run, on whichever worker, in the campaign's one precision
    init(arch="cpu", threads=threads, precision=campaign.precision)
    built = [campaign.case(index) for index in range(start, stop)]
    cases = [case for case, _ in built]
    history = campaign.history_interval is not None
    interval = campaign.history_interval if history else STATISTICS_INTERVAL
    ds = simulate(
        cases,
        duration=campaign.duration,
        models=campaign.models,
        history_interval=interval,
        history=history,
        spinup=campaign.spinup,
        spectral_interval=max(campaign.spectral_interval, interval),
        fatigue=campaign.cycle_counting(),
        memory_budget=CHUNK_MEMORY_BUDGET,
        progress=progress,
    )
    per_case = random_sea_statistics(ds, spinup=campaign.spinup)
    ds = ds.merge(per_case[[name for name in per_case.data_vars if name not in ds]])
    if campaign.fatigue is not None and "curve" in campaign.fatigue:
        from ..reliability.fatigue import fatigue_damage

        settings = campaign.fatigue
        damage = fatigue_damage(
            ds, settings["curve"], settings.get("stress_per_radian", 0.0), settings.get("stress_per_newton", 0.0), settings.get("thickness")
        )
        ds = ds.merge(damage[["fatigue_damage", "fatigue_damage_per_year", "stress_equivalent_range"]])
        ds.attrs.update({name: value for name, value in damage.attrs.items() if name.startswith(("sn_", "stress_per_"))})
    ds = ds.assign_coords(
        case=("case", np.arange(start, stop, dtype=np.int64), attributes("case")),
        seed=("case", np.array([s for _, s in built], dtype=np.int64), attributes("seed")),
    )
    if campaign.site:
        site = campaign.site
        ds = ds.assign_coords({name: ("case", values, attributes(name)) for name, values in campaign.site_coordinates(start, stop).items()})
        ds.attrs.update(
            {
                "simulated_window": campaign.duration - campaign.spinup,
                "state_duration_hours": site.states.state_duration,
                "site_return_periods": np.asarray(site.settings["return_periods"], dtype=float),
                "site_seeds": site.seeds,
                **site.states.attrs,
            }
        )
    return ds.load()


def check_workers(value) -> int:
    """``--workers`` as an int: an integer (or its text) from 1 to WORKERS_PER_CPU x this machine's
    cores; ParameterError otherwise."""
    cpus = os.cpu_count() or 1
    most = WORKERS_PER_CPU * cpus
    requirement = f"an integer from 1 to {most} ({WORKERS_PER_CPU} x the {cpus} CPU cores of this machine)"
    number = value
    if isinstance(value, str):
        try:
            number = int(value.strip())
        except ValueError:
            raise ParameterError("--workers", value, requirement) from None
    if isinstance(number, bool) or not isinstance(number, int) or not 1 <= number <= most:
        raise ParameterError("--workers", value, requirement)
    return number


def check_scheduler_address(address) -> str:
    """``--scheduler`` as Dask parses it (``tcp://HOST:PORT``, ``tls://...``); ParameterError
    for one it cannot. Whether a scheduler answers there is for :func:`run_campaign` to find."""
    from distributed.comm.addressing import parse_address, parse_host_port
    from distributed.comm.registry import get_backend

    requirement = "a Dask scheduler address such as tcp://10.0.0.5:8786"
    if not isinstance(address, str) or not address.strip():
        raise ParameterError("--scheduler", address, requirement)
    try:
        scheme, location = parse_address(address.strip(), strict=False)
        get_backend(scheme)
        if scheme in ("tcp", "tls", "ws", "wss"):
            host, port = parse_host_port(location)
            if not host or re.search(r"\s", host):
                raise ValueError(f"no host name in {address!r}")
            if not 1 <= port <= 65535:
                raise ValueError(f"port {port} is not from 1 to 65535")
    except (ValueError, ImportError) as error:
        raise ParameterError("--scheduler", address, f"{requirement} ({error})") from None
    return address.strip()


def _connect(address: str):
    """A Client of the scheduler at ``address``; OSError naming the address when none answers
    within SCHEDULER_CONNECT_TIMEOUT, ValueError when Dask cannot parse it."""
    import asyncio
    from concurrent.futures import ThreadPoolExecutor

    from distributed import Client
    from distributed.comm import connect

    timeout = SCHEDULER_CONNECT_TIMEOUT
    unreachable = f"--scheduler {address}: no Dask scheduler answered within {timeout:g} s"

    async def probe():
        comm = await connect(address, timeout=timeout)
        await comm.close()

    # A Client that fails to connect prints a traceback when it is collected; a bare connection
    # does not. Its own thread and event loop: the caller may be running one (a notebook).
    with ThreadPoolExecutor(1) as pool:
        try:
            pool.submit(asyncio.run, probe()).result()
        except OSError as error:
            raise OSError(f"{unreachable} ({error}); is it running, and is the address right?") from None
    try:
        return Client(address, timeout=timeout)
    except OSError as error:
        raise OSError(f"{unreachable} ({error})") from None


def _atomic_json(path: Path, content: dict):
    from ..dataset import atomic_output

    with atomic_output(path) as temporary:
        with open(temporary, "w") as handle:
            json.dump(content, handle, indent=1)


class CampaignLocked(OSError):
    """Another run holds the campaign folder."""


class ChunkFailed(RuntimeError):
    """A chunk could not be computed (the worker processes running it died each time); the
    finished chunks are kept."""


_JSON_TYPES = {dict: "an object", list: "an array", str: "a string", int: "an integer", float: "a number", bool: "true or false", type(None): "null"}


def _damaged_manifest(path: Path, key: str, reason: str):
    recovery = f"the manifest is damaged: tlp-ti run FILE -o {path.parent} --fresh starts the campaign over (so does deleting the folder)"
    raise CampaignError(path, key, f"{reason}; {recovery}")


def _check_manifest(path: Path, manifest) -> dict:
    """``manifest`` if it has every field a run writes, each of its type, and chunks that cover
    the cases in order; CampaignError naming the file and the field otherwise."""

    def field(owner, name, kind, key, least=None):
        if name not in owner:
            _damaged_manifest(path, key, "is missing")
        value = owner[name]
        if isinstance(value, bool) != (kind is bool) or not isinstance(value, kind):
            _damaged_manifest(path, key, f"must be {_JSON_TYPES[kind]}, got {value!r}")
        if least is not None and value < least:
            _damaged_manifest(path, key, f"must be >= {least}, got {value!r}")
        return value

    if not isinstance(manifest, dict):
        _damaged_manifest(path, "file", f"holds {_JSON_TYPES.get(type(manifest), 'a number')}, not an object")
    for name in ("campaign", "file", "identity"):
        field(manifest, name, str, name)
    cases = field(manifest, "cases", int, "cases", 1)
    chunk_size = field(manifest, "chunk_size", int, "chunk_size", 1)
    stop = 0
    for index, chunk in enumerate(field(manifest, "chunks", list, "chunks")):
        key = f"chunks[{index}]"
        if not isinstance(chunk, dict):
            _damaged_manifest(path, key, f"must be an object, got {chunk!r}")
        # The one name a run gives it: nothing outside the folder's chunks is ever read or replaced.
        expected = f"{CHUNKS}/chunk-{index:05d}.nc"
        if field(chunk, "file", str, f"{key}.file") != expected:
            _damaged_manifest(path, f"{key}.file", f"must be {expected!r}, got {chunk['file']!r}")
        start = field(chunk, "start", int, f"{key}.start")
        if start != stop:
            _damaged_manifest(path, f"{key}.start", f"must be {stop} (where the chunk before it stops), got {start!r}")
        stop = field(chunk, "stop", int, f"{key}.stop")
        if not start < stop <= start + chunk_size:
            _damaged_manifest(path, f"{key}.stop", f"must be from {start + 1} to {start + chunk_size}, got {stop!r}")
        field(chunk, "done", bool, f"{key}.done")
        if "sha256" in chunk or "bytes" in chunk:
            if not re.fullmatch(r"[0-9a-f]{64}", field(chunk, "sha256", str, f"{key}.sha256")):
                _damaged_manifest(path, f"{key}.sha256", f"must be 64 hexadecimal digits, got {chunk['sha256']!r}")
            field(chunk, "bytes", int, f"{key}.bytes", 0)
    if stop != cases:
        _damaged_manifest(path, "chunks", f"must cover the campaign's {cases} cases, cover {stop}")
    return manifest


def read_manifest(folder) -> dict | None:
    """The folder's manifest, None if it has none. One that is empty, cut short, not JSON or has
    wrong fields raises CampaignError naming the file and the field."""
    path = Path(folder) / MANIFEST
    try:
        text = path.read_bytes()
    except FileNotFoundError:
        return None
    if not text.strip():
        _damaged_manifest(path, "file", "is empty")
    try:
        manifest = json.loads(text)
    except (ValueError, RecursionError) as error:  # JSONDecodeError and UnicodeDecodeError are ValueErrors
        _damaged_manifest(path, "file", f"is not valid JSON ({error})")
    return _check_manifest(path, manifest)


def _lock_record() -> dict:
    now = time.time()
    return {
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "started": datetime.fromtimestamp(now).astimezone().isoformat(timespec="seconds"),
        "started_at": now,
    }


def _read_lock(path: Path) -> tuple[bytes, dict] | None:
    """The lock file's bytes and holder ({} if they do not read as one); None if there is no lock."""
    try:
        text = path.read_bytes()
    except FileNotFoundError:
        return None
    try:
        holder = json.loads(text)
    except ValueError:
        holder = {}
    complete = isinstance(holder, dict) and all(isinstance(holder.get(name), kind) for name, kind in (("pid", int), ("host", str), ("started", str), ("started_at", (int, float))))
    complete = complete and not isinstance(holder["pid"], bool) and holder["pid"] >= 1
    return text, holder if complete else {}


def _holder_ended(holder: dict) -> bool:
    """Whether the run that took the lock has certainly ended: knowable on its own host only."""
    import psutil

    if holder.get("host") != socket.gethostname():
        return False
    try:
        process = psutil.Process(holder["pid"])
        if process.status() == psutil.STATUS_ZOMBIE:
            return True
        # the pid now belongs to a process started after the lock was taken
        return process.create_time() > holder["started_at"] + 2.0
    except psutil.NoSuchProcess:
        return True
    except (psutil.AccessDenied, ValueError):
        return False


def _describe_holder(holder: dict) -> str:
    return f"pid {holder['pid']} on {holder['host']}, started {holder['started']}"


# A lock file this young that does not read yet is one a starting run is writing.
LOCK_WRITE_GRACE = 2.0


def _acquire_lock(folder: Path) -> dict:
    """Create ``folder/run.lock`` holding this run (pid, host, start time) with O_CREAT|O_EXCL,
    so that only one run takes it; take over one whose run has ended (a logged warning); raise
    CampaignLocked naming the holder otherwise."""
    path = folder / LOCK
    record = _lock_record()
    deadline = time.time() + 3 * LOCK_WRITE_GRACE
    while time.time() < deadline:
        try:
            descriptor = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            held = _read_lock(path)
            if held is None:
                continue
            text, holder = held
            if holder and not _holder_ended(holder):
                same_host = holder["host"] == socket.gethostname()
                raise CampaignLocked(
                    f"{folder} is in use by another tlp-ti run ({_describe_holder(holder)}"
                    + (", still running" if same_host else ", another machine: whether it still runs cannot be seen from here")
                    + f"); wait for it to end (tlp-ti status {folder} shows how far it is), or, if it certainly no longer runs, delete {path}"
                ) from None
            if not holder:
                try:
                    if time.time() - path.stat().st_mtime < LOCK_WRITE_GRACE:
                        time.sleep(0.1)
                        continue
                except FileNotFoundError:
                    continue
            log.warning(f"{folder}: taking over the lock of a run that no longer runs (" + (_describe_holder(holder) if holder else f"unreadable {LOCK}") + ")")
            _remove_stale_lock(path, text)
            continue
        except OSError as error:
            raise OSError(f"output folder {str(folder)!r} cannot be written: {error.strerror or error}") from None
        with os.fdopen(descriptor, "w") as handle:
            json.dump(record, handle)
        return record
    raise CampaignLocked(f"{folder}: its lock {path} keeps being taken by other runs")


def _remove_stale_lock(path: Path, text: bytes):
    """Remove the lock file if it still holds ``text``: moved aside first, so that a lock another
    run has just taken in its place is put back rather than removed."""
    aside = path.with_name(f".{LOCK}.{os.getpid()}.stale")
    try:
        os.replace(path, aside)
    except FileNotFoundError:
        return
    if aside.read_bytes() != text:
        try:
            os.link(aside, path)
        except OSError:
            pass
    aside.unlink(missing_ok=True)


def _release_lock(folder: Path, record: dict):
    held = _read_lock(folder / LOCK)
    if held is not None and held[1] == record:
        (folder / LOCK).unlink(missing_ok=True)


def _remove_temporaries(folder: Path):
    """Remove the temporary files a killed run (SIGKILL, a power cut) left: only the names
    atomic_output gives the files a run writes here (``.results.nc.XXXX.tmp``, ...), and with the
    lock held, so never a file another run is writing."""
    patterns = [(folder, f".{name}.*.tmp") for name in (MANIFEST, RESULTS, SITE)]
    patterns += [(folder / CHUNKS, ".chunk-*.nc.*.tmp"), (folder, ".tlp-ti-write-test")]
    leftovers = [path for where, pattern in patterns for path in where.glob(pattern) if path.is_file()]
    # a lock being taken over is moved aside for an instant
    leftovers += [path for path in folder.glob(f".{LOCK}.*.stale") if time.time() - path.stat().st_mtime > 60]
    for path in leftovers:
        path.unlink(missing_ok=True)
    if leftovers:
        log.warning(f"{folder}: removed {len(leftovers)} temporary file(s) an interrupted run left: " + ", ".join(str(p.relative_to(folder)) for p in leftovers))


def _prepare_folder(folder: Path, campaign: Campaign, chunk_size: int, fresh: bool) -> dict:
    """Reuse the folder's manifest or write a new one; refuse a manifest of another file.
    ``fresh``: discard what a run left, readable or not."""
    if fresh and (folder / MANIFEST).exists():
        log.info("%s: --fresh, discarding the results of an earlier run", folder)
        shutil.rmtree(folder / CHUNKS, ignore_errors=True)
        for name in (MANIFEST, RESULTS, SITE):
            (folder / name).unlink(missing_ok=True)
    manifest = read_manifest(folder)
    if manifest is not None:
        if manifest["identity"] != campaign.identity:
            started = manifest.get("references")
            if isinstance(started, str) and started != campaign.references:
                changed = sorted(set(campaign.references.split("\n")) - set(started.split("\n")) - {""})
                key, _, value = (changed[0].split(" sha256 ")[0] if changed else "file ").partition(" ")
                raise CampaignError(
                    campaign.file,
                    key,
                    f"{value} has changed since it started {folder} (campaign {manifest['campaign']!r}): its results "
                    "are of the platform as it was; rerun with --fresh to discard them and start over",
                )
            raise CampaignError(
                campaign.file,
                "file",
                f"differs from the one that started {folder} (campaign {manifest['campaign']!r}); "
                "rerun with --fresh to discard its results and start over",
            )
        if manifest["chunk_size"] != chunk_size:
            raise CampaignError(
                campaign.file,
                "--chunk-size",
                f"{chunk_size} differs from the {manifest['chunk_size']} that {folder} was started with; keep it or use --fresh",
            )
        return manifest
    ranges = chunk_ranges(campaign.n_cases, chunk_size)
    manifest = {
        "campaign": campaign.name,
        "file": str(campaign.file),
        "identity": campaign.identity,
        "references": campaign.references,
        "cases": campaign.n_cases,
        "chunk_size": chunk_size,
        "chunks": [{"file": f"{CHUNKS}/chunk-{i:05d}.nc", "start": a, "stop": b, "done": False} for i, (a, b) in enumerate(ranges)],
    }
    (folder / CHUNKS).mkdir(exist_ok=True)
    _atomic_json(folder / MANIFEST, manifest)
    return manifest


def _chunk_fault(folder: Path, chunk: dict) -> str | None:
    """Why a chunk marked done cannot be merged, or None if its file is the one written."""
    path = folder / chunk["file"]
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        return "its file is missing"
    if "sha256" not in chunk:
        # recorded before chunks had checksums: the file must at least read whole
        from ..dataset import open_results

        try:
            open_results(path).close()
        except Exception as error:  # any of the errors netCDF4/HDF5 give a damaged file
            return f"its file does not read as NetCDF ({type(error).__name__}: {error})"
        return None
    if size != chunk["bytes"]:
        return f"its file has {size} bytes where {chunk['bytes']} were written"
    if file_digest(path)[1] != chunk["sha256"]:
        return "its file's content differs from what was written (sha256)"
    return None


def _chunk_faults(folder: Path, manifest: dict) -> dict[int, str]:
    return {
        index: fault
        for index, chunk in enumerate(manifest["chunks"])
        if chunk["done"] and (fault := _chunk_fault(folder, chunk)) is not None
    }


def _cases_text(chunk: dict) -> str:
    return f"cases {chunk['start']}-{chunk['stop'] - 1}" if chunk["stop"] - chunk["start"] > 1 else f"case {chunk['start']}"


def _unfinished(folder: Path, manifest: dict) -> list[int]:
    """The chunks to compute: those not done and those done whose file is missing or no longer
    the one written (each a logged warning, and marked not done in the manifest). Chunks done
    before checksums were kept get theirs if their file reads."""
    pending, changed = [], False
    for index, chunk in enumerate(manifest["chunks"]):
        if not chunk["done"]:
            pending.append(index)
            continue
        fault = _chunk_fault(folder, chunk)
        if fault is not None:
            log.warning(f"{folder}: chunk {index} ({_cases_text(chunk)}) was finished but {fault}; computing it again")
            chunk["done"] = False
            chunk.pop("sha256", None), chunk.pop("bytes", None)
            pending.append(index)
            changed = True
        elif "sha256" not in chunk:
            chunk["bytes"], chunk["sha256"] = file_digest(folder / chunk["file"])
            changed = True
    if changed:
        _atomic_json(folder / MANIFEST, manifest)
    return pending


def run_description(folder, campaign: Campaign, chunk_size: int) -> str:
    """What a campaign run is, for the history of its files: the command (``tlp-ti run FILE -o
    DIR ...`` from the command line, the call from the API) and the campaign file with the sha256
    of its text (its identity in the manifest when it has no [site]; the site's record has its own)."""
    from ..dataset import command_line

    call = f"tlp_ti.campaigns.run_campaign(load_campaign({str(campaign.file)!r}), {str(folder)!r}, chunk_size={chunk_size})"
    text = f"{command_line(call)}: campaign {campaign.name!r} from {Path(campaign.file).name} (sha256 {hashlib.sha256(campaign.text.encode()).hexdigest()})"
    if campaign.site:
        source = campaign.site.settings.get("file", campaign.site.settings.get("scatter"))
        text += f", site {'record' if 'file' in campaign.site.settings else 'scatter table'} {Path(str(source)).name} (sha256 {campaign.site.digest})"
    return text


def _finish_chunk(folder: Path, manifest: dict, index: int, ds, campaign: Campaign):
    from ..dataset import history_line, with_version, write_netcdf

    chunk = manifest["chunks"][index]
    ds.attrs.update(
        {"campaign_name": campaign.name, "swept_keys": _coordinate_names(campaign.swept_keys), "population_keys": campaign.population_keys}
    )
    # The run's line in place of simulate's: the chunk is one step of that run.
    ds.attrs["history"] = history_line(with_version(f"{run_description(folder, campaign, manifest['chunk_size'])}; chunk {index}, {_cases_text(chunk)}"))
    # Uncompressed: a chunk is read once, by merge_chunks, which compresses results.nc.
    write_netcdf(ds, folder / chunk["file"], compress=False)
    chunk["bytes"], chunk["sha256"] = file_digest(folder / chunk["file"])
    chunk["done"] = True
    _atomic_json(folder / MANIFEST, manifest)


def _coordinate_names(keys) -> list[str]:
    return [key.replace(".", "_") for key in keys]


# Rounds of computing chunks whose files are found damaged just after being written, before
# the run gives up on the disk.
COMPUTE_ROUNDS = 3


def run_campaign(
    campaign: Campaign,
    folder,
    chunk_size: int = 50,
    workers: int | None = None,
    scheduler: str | None = None,
    fresh: bool = False,
    progress=True,
    chunk_runner=None,
) -> Path:
    """Run every chunk not yet done, then merge them into ``folder/results.nc``.

    Serial by default; ``workers`` starts a dask.distributed LocalCluster of that many worker
    processes (one thread each, Taichi started once per worker), ``scheduler`` uses an existing
    cluster, connected to (within SCHEDULER_CONNECT_TIMEOUT) before anything is written. A
    chunk is written (to a temporary name, then renamed) and marked done in the manifest, with
    its size and sha256, as soon as it finishes, so an interrupted run resumes where it stopped.

    The run holds ``folder/run.lock`` (its pid, host and start time): another run of the folder
    stops with CampaignLocked naming it; a lock whose run has ended on this host is taken over.
    It first removes the temporary files a killed run left, and computes again the finished
    chunks whose file no longer matches its checksum (cut short, zeroed, missing), on resume and
    before the merge; each logged as a warning (on stderr where no handler is set up for the
    ``tlp_ti`` loggers).

    ``progress``: True, a tqdm bar of the cases on stderr with the time left; a function, called
    with the fraction of the campaign's cases done (from 0 to 1, never decreasing); False or None,
    nothing. Either moves within a chunk, as its time steps advance (from the Dask workers too,
    at most every PROGRESS_EVENT_INTERVAL seconds each, through scheduler events), and counts a
    chunk run again (after its worker died, or found damaged) once. ``chunk_runner``: a function
    ``(campaign, start, stop, threads)`` in place of :func:`run_chunk`, given ``progress=`` too if
    it takes it. What the run does (resumed, chunks finished, merge) is logged on the
    ``tlp_ti.campaigns.runner`` logger."""
    if isinstance(folder, str) and not folder.strip():
        raise CampaignError(campaign.file, "folder", f"must be a folder path, got {folder!r}")
    folder = Path(folder)
    try:
        workers = None if workers is None else check_workers(workers)
        scheduler = None if scheduler is None else check_scheduler_address(scheduler)
    except ParameterError as error:
        raise CampaignError(campaign.file, error.key, f"must be {error.requirement}, got {error.value!r}") from None
    from ..simulation import check_progress

    check_progress(progress)
    runner = chunk_runner or run_chunk
    check_run(campaign, chunk_size, workers, scheduler)
    client = None  # a running scheduler's, connected to before anything is written
    if scheduler is not None:
        try:
            client = _connect(scheduler)
            log.info("connected to the Dask scheduler at %s", scheduler)
        except ValueError as error:
            raise CampaignError(campaign.file, "--scheduler", f"must be a Dask scheduler address such as tcp://10.0.0.5:8786, got {scheduler!r} ({error})") from None
    try:
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise OSError(f"output folder {str(folder)!r} cannot be written: {error.strerror or error}") from None
        lock = _acquire_lock(folder)
        try:
            with _ctrl_c_deferred(), _interrupts_held():
                return _run_locked(campaign, folder, chunk_size, workers, scheduler, fresh, progress, runner, client)
        finally:
            _release_lock(folder, lock)
    finally:
        _close(client, None)


def _run_locked(campaign, folder, chunk_size, workers, scheduler, fresh, progress, runner, client):
    """run_campaign's work once it holds the folder, interrupts held but while chunks compute.
    ``client``: a running scheduler's (closed by the caller), or None for a local cluster of
    ``workers`` started here, closed before the merge."""
    cluster = None
    try:
        _remove_temporaries(folder)
        manifest = _prepare_folder(folder, campaign, chunk_size, fresh)
        if campaign.site and campaign.site.joint is not None and not (folder / SITE).exists():
            from ..dataset import write_netcdf
            from ..reliability.site import site_dataset

            settings = campaign.site.settings
            site = site_dataset(
                campaign.site.record, campaign.site.joint, settings["return_periods"], settings.get("contour_method", "iform"),
                steepness_limit=settings.get("steepness_limit", "dnv"), gamma=settings.get("gamma"),
            )
            write_netcdf(site, folder / SITE)
            log.info("%s: wrote %s (the site's joint model and contours)", folder, SITE)
        pending = _unfinished(folder, manifest)
        chunks = manifest["chunks"]
        if len(pending) < len(chunks):
            log.info(
                "%s: campaign %r resumed with %d of %d chunks done (%d of %d cases)", folder, campaign.name,
                len(chunks) - len(pending), len(chunks), campaign.n_cases - _cases_in(chunks, pending), campaign.n_cases,
            )
        else:
            log.info("%s: campaign %r, %d cases in %d chunk(s) of at most %d", folder, campaign.name, campaign.n_cases, len(chunks), chunk_size)
        tracker = _ChunkProgress(progress, chunks, pending, campaign.name)
        try:
            for _ in range(COMPUTE_ROUNDS):
                if not pending:
                    break
                if workers is None and scheduler is None:
                    reports = _takes_progress(runner)
                    for index in pending:
                        chunk = chunks[index]
                        log.debug("chunk %d (%s) started", index, _cases_text(chunk))
                        report = tracker.part(index) if reports else None
                        with _interrupts_allowed():
                            if report is None:
                                ds = runner(campaign, chunk["start"], chunk["stop"])
                            else:
                                ds = runner(campaign, chunk["start"], chunk["stop"], progress=report)
                        _finish_chunk(folder, manifest, index, ds, campaign)
                        tracker.finished(index)
                        log.info("chunk %d (%s) finished, written to %s", index, _cases_text(chunk), chunk["file"])
                else:
                    if client is None:
                        cluster, client = _local_cluster(workers)
                        log.info("started a local Dask cluster of %d worker process(es)", workers)
                    _run_on_dask(campaign, folder, manifest, pending, client, workers, runner, tracker)
                # every chunk again, just before the merge reads them
                pending = _unfinished(folder, manifest)
            if pending:
                raise OSError(f"{folder}: chunk files were found damaged just after being written, {COMPUTE_ROUNDS} times: check the disk")
            tracker.finish()
        finally:
            tracker.close()
        if cluster is not None:
            # the local workers' memory back before the merge
            _close(client, cluster)
            cluster = None
        _release_free_memory()
        log.info("%s: merging %d chunk file(s) into %s", folder, len(chunks), RESULTS)
        merged = merge_chunks(folder, campaign, verify=False, history=run_description(folder, campaign, chunk_size))
        log.info("%s: wrote %s (%d cases)", folder, RESULTS, campaign.n_cases)
        return merged
    finally:
        if cluster is not None:
            _close(client, cluster)


def _cases_in(chunks, indices) -> int:
    return sum(chunks[i]["stop"] - chunks[i]["start"] for i in indices)


def _takes_progress(function) -> bool:
    """Whether a chunk runner accepts ``progress=`` (run_chunk does; a caller's may not)."""
    import inspect

    try:
        parameters = inspect.signature(function).parameters.values()
    except (TypeError, ValueError):
        return False
    return any(p.name == "progress" or p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters)


class _ChunkProgress:
    """The campaign's progress in cases: each chunk's cases times the largest fraction of it
    seen done, so that a chunk run again (its worker died, its file was damaged) neither moves
    the count back nor counts twice."""

    def __init__(self, progress, chunks, pending, name):
        from ..simulation import Progress

        self.sizes = [chunk["stop"] - chunk["start"] for chunk in chunks]
        waiting = set(pending)
        self.fraction = [0.0 if index in waiting else 1.0 for index in range(len(chunks))]
        self.progress = Progress(progress, sum(self.sizes), desc=name, unit="case", initial=self._done())
        self._lock = threading.Lock()

    def _done(self) -> float:
        return sum(size * fraction for size, fraction in zip(self.sizes, self.fraction))

    @property
    def shown(self) -> bool:
        return self.progress.shown

    def advance(self, index: int, fraction: float) -> bool:
        """Chunk ``index`` is ``fraction`` done; False if it was further along before (a rerun)."""
        with self._lock:
            fraction = min(max(float(fraction), 0.0), 1.0)
            if fraction < self.fraction[index]:
                return False
            self.fraction[index] = fraction
            done = self._done()
        self.progress.advance_to(done)
        return True

    def part(self, index: int):
        """A ``progress(fraction)`` for chunk ``index``, None when nothing is shown."""
        if not self.shown:
            return None
        return lambda fraction: self.advance(index, fraction)

    def finished(self, index: int):
        self.advance(index, 1.0)

    def finish(self):
        self.progress.finish()

    def close(self):
        self.progress.close()


class _Interrupts:
    """Ctrl-C (and, from the command line, SIGTERM) stop a run only where stopping leaves nothing
    behind: while chunks compute or the run waits for them. Raised while a file is written or
    read, a KeyboardInterrupt can land between a lock's acquire and the block that releases it
    (xarray's netCDF lock, tqdm's), and the run then hangs in its own cleanup; there the signal is
    kept and raised as soon as the file is done."""

    holding = 0
    pending = False


def interrupt(number=None, frame=None):
    """A signal handler: KeyboardInterrupt now, or when the file being written is done."""
    if _Interrupts.holding:
        _Interrupts.pending = True
        return
    raise KeyboardInterrupt


def _raise_pending():
    if _Interrupts.pending:
        _Interrupts.pending = False
        raise KeyboardInterrupt


@contextlib.contextmanager
def _interrupts_held():
    _Interrupts.holding += 1
    try:
        yield
    finally:
        _Interrupts.holding -= 1
    if not _Interrupts.holding:
        _raise_pending()


@contextlib.contextmanager
def _interrupts_allowed():
    held, _Interrupts.holding = _Interrupts.holding, 0
    try:
        _raise_pending()
        yield
    finally:
        _Interrupts.holding = held


@contextlib.contextmanager
def _ctrl_c_deferred():
    """Ctrl-C through :func:`interrupt` for the run, where Python's own handler is in place (the
    main thread, nobody else's handler installed)."""
    import signal
    import threading

    installing = threading.current_thread() is threading.main_thread() and signal.getsignal(signal.SIGINT) is signal.default_int_handler
    if installing:
        signal.signal(signal.SIGINT, interrupt)
    try:
        yield
    finally:
        if installing:
            signal.signal(signal.SIGINT, signal.default_int_handler)


def _release_free_memory():
    """Give the heap the chunks freed back to the system (glibc keeps it otherwise), so that the
    merge's blocks do not come on top of it in the peak memory. Nothing where there is no glibc."""
    import ctypes

    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass


def _local_cluster(workers: int):
    from distributed import Client, LocalCluster

    # Worker processes are spawned, never forked: a child forked after ti.init hangs.
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    return cluster, Client(cluster)


def _close(client, cluster):
    if client is not None:
        client.close()
    if cluster is not None:
        cluster.close()


# A worker sends how far its chunk is at most this often (seconds): a few messages a second from
# each worker, whatever the launch rate.
PROGRESS_EVENT_INTERVAL = 0.5


def run_chunk_reporting(runner, topic: str, index: int, campaign: Campaign, start: int, stop: int, threads: int | None = None):
    """``runner(campaign, start, stop, threads)`` on a Dask worker, sending how far the chunk is
    as scheduler events of ``topic`` ({"chunk", "fraction", "worker"}): the first at once, then at
    most every PROGRESS_EVENT_INTERVAL seconds (the chunk's end comes with its result). Results
    do not depend on it."""
    from distributed import get_worker

    if not _takes_progress(runner):
        return runner(campaign, start, stop, threads)
    worker = get_worker()
    last = [-math.inf]

    def report(fraction):
        now = time.monotonic()
        if now - last[0] >= PROGRESS_EVENT_INTERVAL:
            last[0] = now
            worker.log_event(topic, {"chunk": index, "fraction": float(fraction), "worker": worker.address})

    return runner(campaign, start, stop, threads, progress=report)


def _run_on_dask(campaign, folder, manifest, pending, client, workers, runner, tracker):
    import uuid

    import dask
    from distributed import KilledWorker, as_completed

    threads = max(1, (os.cpu_count() or 1) // workers) if workers else None
    futures = {}
    topic = None
    if tracker.shown and _takes_progress(runner):
        topic = f"tlp-ti-progress-{uuid.uuid4().hex}"
        running_on = {}

        def on_event(event):
            message = event[1]
            index = int(message["chunk"])
            where = message.get("worker")
            if running_on.setdefault(index, where) != where:
                running_on[index] = where
                log.info("chunk %d (%s) runs again, on worker %s (the one running it ended)", index, _cases_text(manifest["chunks"][index]), where)
            tracker.advance(index, float(message["fraction"]))

        # before the chunks are submitted, so that no event comes before the subscription
        client.subscribe_topic(topic, on_event)
    try:
        for index in pending:
            chunk = manifest["chunks"][index]
            key = f"{campaign.name}-chunk-{index}-{campaign.identity[:12]}"
            if topic is None:
                future = client.submit(runner, campaign, chunk["start"], chunk["stop"], threads, key=key, pure=False)
            else:
                future = client.submit(run_chunk_reporting, runner, topic, index, campaign, chunk["start"], chunk["stop"], threads, key=key, pure=False)
            futures[future] = index
        log.debug("%d chunk(s) submitted to Dask", len(futures))
        # A worker that dies is replaced and its chunks rerun elsewhere (results do not depend
        # on where a chunk runs); a chunk that ends every worker it is given is reported.
        completed = iter(as_completed(futures))
        while True:
            with _interrupts_allowed():
                future = next(completed, None)
                if future is None:
                    break
                index = futures[future]
                chunk = manifest["chunks"][index]
                try:
                    ds = future.result()
                except KilledWorker:
                    tries = 1 + int(dask.config.get("distributed.scheduler.allowed-failures"))
                    raise ChunkFailed(
                        f"{folder}: chunk {index} ({_cases_text(chunk)}) ended the worker process running it, {tries} time(s) "
                        "(out of memory? a smaller --chunk-size needs less); the finished chunks are kept, run the same command again to continue"
                    ) from None
            _finish_chunk(folder, manifest, index, ds, campaign)
            tracker.finished(index)
            log.info("chunk %d (%s) finished, written to %s", index, _cases_text(chunk), chunk["file"])
    except BaseException:
        for future in futures:
            future.cancel()
        raise
    finally:
        if topic is not None:
            with contextlib.suppress(Exception):
                client.unsubscribe_topic(topic)


# Chunk files larger than this in all are merged a block at a time (Dask arrays read from the
# chunk files as results.nc is written) instead of loaded whole: the merge then holds a few
# chunks' variables rather than every case twice (the chunks and their concatenation).
STREAM_MERGE_BYTES = 128 * 2**20


def merge_chunks(folder, campaign: Campaign | None = None, verify: bool = True, history: str | None = None) -> Path:
    """Concatenate the chunk files along ``case`` into ``results.nc`` (chunks are in case order,
    so the merged case numbers are the campaign's). ``verify``: first check that every chunk is
    done and its file the one written (OSError naming it otherwise). ``history``: what made the
    results, for their history line (by default this call, and the campaign file and its
    identity as the manifest records them)."""
    from ..dataset import command_line, concatenate_cases, history_line, open_results, with_version, write_netcdf

    folder = Path(folder)
    manifest = read_manifest(folder)
    if manifest is None:
        raise CampaignError(folder, "folder", f"holds no campaign ({MANIFEST} not found)")
    if verify:
        unfinished = [index for index, chunk in enumerate(manifest["chunks"]) if not chunk["done"]]
        if unfinished:
            raise OSError(f"{folder}: {len(unfinished)} chunk(s) not finished (the first: chunk {unfinished[0]}); run the campaign to the end first")
        for index, fault in _chunk_faults(folder, manifest).items():
            raise OSError(f"{folder / manifest['chunks'][index]['file']}: chunk {index} was finished but {fault}; run the campaign again (tlp-ti run) to compute it again")
    files = [folder / chunk["file"] for chunk in manifest["chunks"]]
    lazy = sum(path.stat().st_size for path in files) > STREAM_MERGE_BYTES
    parts = [open_results(path, lazy=lazy) for path in files]
    try:
        merged = concatenate_cases(parts)
        if campaign is not None:
            merged.attrs["campaign_file"] = campaign.text
        if history is None:
            call = command_line(f"tlp_ti.campaigns.runner.merge_chunks({str(folder)!r})")
            history = f"{call}: campaign {manifest['campaign']!r} from {Path(manifest['file']).name} (identity sha256 {manifest['identity']})"
        # One line for the whole campaign, whichever chunks (and runs) computed its cases.
        merged.attrs["history"] = history_line(with_version(history))
        if not lazy:
            return write_netcdf(merged, folder / RESULTS)
        import dask

        # One block per variable, written one variable at a time: each HDF5 chunk of results.nc
        # is then compressed once, as in the eager path (blocks cut at the campaign's chunks
        # would rewrite, and recompress, the HDF5 chunks they share).
        merged = merged.chunk({dim: -1 for dim in merged.dims})
        with dask.config.set(scheduler="synchronous"):
            return write_netcdf(merged, folder / RESULTS)
    finally:
        for part in parts:
            part.close()


def campaign_status(folder) -> str:
    """What the folder holds: chunks done and pending, damaged chunk files, the run holding it."""
    folder = Path(folder)
    if not folder.is_dir():
        raise CampaignError(folder, "folder", "is not a folder" if folder.exists() else "does not exist (tlp-ti run FILE -o FOLDER makes it)")
    manifest = read_manifest(folder)
    if manifest is None:
        raise CampaignError(folder, "folder", f"holds no campaign ({MANIFEST} not found)")
    chunks = manifest["chunks"]
    faults = _chunk_faults(folder, manifest)
    pending = {i for i, chunk in enumerate(chunks) if not chunk["done"]} | set(faults)
    done = [c for i, c in enumerate(chunks) if i not in pending]
    cases_done = sum(c["stop"] - c["start"] for c in done)
    lines = [
        f"campaign {manifest['campaign']!r} from {manifest['file']}",
        f"chunks done: {len(done)} of {len(chunks)} ({cases_done} of {manifest['cases']} cases, chunk size {manifest['chunk_size']})",
    ]
    if pending:
        lines.append("pending chunks: " + ", ".join(str(i) for i in sorted(pending)))
    for index, fault in faults.items():
        lines.append(f"chunk {index} was finished but {fault}: the next run computes it again")
    lines.append(f"{RESULTS}: " + ("written" if (folder / RESULTS).exists() and not pending else "not yet written"))
    held = _read_lock(folder / LOCK)
    if held is not None:
        holder = held[1]
        if holder and not _holder_ended(holder):
            lines.append(f"running now: {_describe_holder(holder)}")
        else:
            lines.append(f"{LOCK}: left by a run that no longer runs (the next run takes it over)")
    return "\n".join(lines)
