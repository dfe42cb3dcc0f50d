"""Running campaigns: cases -> chunks -> NetCDF, with a manifest, resumable, serial or on Dask.

Each chunk is one Taichi batch, written to a temporary name and renamed, then marked done in
``manifest.json``; ``results.nc`` merges the chunks along ``case``.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np

from .config import STATISTICS_INTERVAL, Campaign, CampaignError
MANIFEST = "manifest.json"
RESULTS = "results.nc"
SITE = "site.nc"
CHUNKS = "chunks"

# simulate's memory budget for a chunk's sub-batches (wave tables and outputs): half of
# simulate's default, since a campaign's process also holds the chunk's results and merges them.
# Results do not depend on it (nor on how cases are grouped); measured no slower
# (benchmarks/RESULTS.md).
CHUNK_MEMORY_BUDGET = 384 * 2**20


def chunk_ranges(n_cases: int, chunk_size: int) -> list[tuple[int, int]]:
    return [(start, min(start + chunk_size, n_cases)) for start in range(0, n_cases, chunk_size)]


def check_run(campaign: Campaign, chunk_size: int, workers: int | None = None, scheduler: str | None = None):
    """Every chunk through the pre-flight check (step counts, memory; see
    :mod:`tlp_ti.engine.preflight`) before anything is written; errors name the file and the key.
    Memory is checked against this machine's, shared by ``workers`` local workers; not at all for
    a remote ``scheduler``."""
    from ..engine.batch import check_steps
    from ..engine.preflight import available_memory, preflight
    from ..errors import ParameterError

    history = campaign.history_interval is not None
    interval = campaign.history_interval if history else STATISTICS_INTERVAL
    keys = {
        "duration": "campaign.duration",
        "history_interval": "output.history_interval" if history else None,
        "statistics": "statistics only (no [output] history_interval)",
    }
    available = None if scheduler is not None else available_memory()
    if available is not None and workers:
        available //= workers
    try:
        cases = [campaign.case(index)[0] for index in range(campaign.n_cases)]
        check_steps(cases, campaign.duration, interval, keys=keys, label="the campaign")
        for number, (start, stop) in enumerate(chunk_ranges(campaign.n_cases, chunk_size)):
            preflight(
                cases[start:stop], campaign.models, campaign.duration, interval, history=history,
                spectral_interval=max(campaign.spectral_interval, interval), memory_budget=CHUNK_MEMORY_BUDGET,
                fatigue=campaign.fatigue is not None, available=available, keys=keys, label=f"chunk {number} ({stop - start} cases)",
            )
    except ParameterError as error:
        raise CampaignError(campaign.file, error.key, f"must be {error.requirement}, got {error.value!r}") from None


def run_chunk(campaign: Campaign, start: int, stop: int, threads: int | None = None):
    """Simulate cases [start, stop) and return their Dataset (statistics per case and model,
    the random-sea statistics per case, and histories if the campaign asks for them). Starts
    Taichi in this process on first use: once per Dask worker."""
    from ..engine.runtime import init
    from ..analysis.ensemble import random_sea_statistics
    from ..dataset import attributes
    from ..simulation import simulate

    init(arch="cpu", threads=threads)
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
    )
    per_case = random_sea_statistics(ds, spinup=campaign.spinup)
    ds = ds.merge(per_case[[name for name in per_case.data_vars if name not in ds]])
    if campaign.fatigue is not None and "curve" in campaign.fatigue:
        from ..reliability.fatigue import fatigue_damage

        settings = campaign.fatigue
        damage = fatigue_damage(
            ds, settings["curve"], settings.get("stress_per_radian", 0.0), settings.get("stress_per_newton", 0.0)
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


def _atomic_json(path: Path, content: dict):
    from ..dataset import atomic_output

    with atomic_output(path) as temporary:
        with open(temporary, "w") as handle:
            json.dump(content, handle, indent=1)


def read_manifest(folder) -> dict | None:
    path = Path(folder) / MANIFEST
    if not path.exists():
        return None
    return json.loads(path.read_text())


def _prepare_folder(folder: Path, campaign: Campaign, chunk_size: int, fresh: bool) -> dict:
    """Create or reuse the output folder and its manifest; refuse a manifest of another file."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / ".tlp-ti-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as error:
        raise OSError(f"output folder {str(folder)!r} cannot be written: {error.strerror or error}") from None
    manifest = read_manifest(folder)
    if manifest is not None and fresh:
        shutil.rmtree(folder / CHUNKS, ignore_errors=True)
        for name in (MANIFEST, RESULTS, SITE):
            (folder / name).unlink(missing_ok=True)
        manifest = None
    if manifest is not None:
        if manifest["identity"] != campaign.identity:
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
        "cases": campaign.n_cases,
        "chunk_size": chunk_size,
        "chunks": [{"file": f"{CHUNKS}/chunk-{i:05d}.nc", "start": a, "stop": b, "done": False} for i, (a, b) in enumerate(ranges)],
    }
    (folder / CHUNKS).mkdir(exist_ok=True)
    _atomic_json(folder / MANIFEST, manifest)
    return manifest


def _pending(folder: Path, manifest: dict) -> list[int]:
    return [i for i, chunk in enumerate(manifest["chunks"]) if not (chunk["done"] and (folder / chunk["file"]).exists())]


def _finish_chunk(folder: Path, manifest: dict, index: int, ds, campaign: Campaign):
    from ..dataset import write_netcdf

    ds.attrs.update(
        {"campaign_name": campaign.name, "swept_keys": _coordinate_names(campaign.swept_keys), "population_keys": campaign.population_keys}
    )
    # Uncompressed: a chunk is read once, by merge_chunks, which compresses results.nc.
    write_netcdf(ds, folder / manifest["chunks"][index]["file"], compress=False)
    manifest["chunks"][index]["done"] = True
    _atomic_json(folder / MANIFEST, manifest)


def _coordinate_names(keys) -> list[str]:
    return [key.replace(".", "_") for key in keys]


def run_campaign(
    campaign: Campaign,
    folder,
    chunk_size: int = 50,
    workers: int | None = None,
    scheduler: str | None = None,
    fresh: bool = False,
    progress: bool = True,
    chunk_runner=None,
) -> Path:
    """Run every chunk not yet done, then merge them into ``folder/results.nc``.

    Serial by default; ``workers`` starts a dask.distributed LocalCluster of that many worker
    processes (one thread each, Taichi started once per worker), ``scheduler`` uses an existing
    cluster. A chunk is written (to a temporary name, then renamed) and marked done in the
    manifest as soon as it finishes, so an interrupted run resumes where it stopped."""
    from tqdm import tqdm

    folder = Path(folder)
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1:
        raise CampaignError(campaign.file, "--chunk-size", f"must be an integer >= 1, got {chunk_size!r}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise CampaignError(campaign.file, "--workers", f"must be an integer >= 1, got {workers!r}")
    runner = chunk_runner or run_chunk
    check_run(campaign, chunk_size, workers, scheduler)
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
    pending = _pending(folder, manifest)
    done_cases = campaign.n_cases - sum(manifest["chunks"][i]["stop"] - manifest["chunks"][i]["start"] for i in pending)
    bar = tqdm(total=campaign.n_cases, initial=done_cases, unit="case", disable=not progress, desc=campaign.name, smoothing=0.1)
    try:
        if pending and workers is None and scheduler is None:
            for index in pending:
                chunk = manifest["chunks"][index]
                ds = runner(campaign, chunk["start"], chunk["stop"])
                _finish_chunk(folder, manifest, index, ds, campaign)
                bar.update(chunk["stop"] - chunk["start"])
        elif pending:
            _run_on_dask(campaign, folder, manifest, pending, workers, scheduler, runner, bar)
    finally:
        bar.close()
    _release_free_memory()
    return merge_chunks(folder, campaign)


def _release_free_memory():
    """Give the heap the chunks freed back to the system (glibc keeps it otherwise), so that the
    merge's blocks do not come on top of it in the peak memory. Nothing where there is no glibc."""
    import ctypes

    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass


def _run_on_dask(campaign, folder, manifest, pending, workers, scheduler, runner, bar):
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        # Worker processes are spawned, never forked: a child forked after ti.init hangs.
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster if cluster is not None else scheduler)
    threads = max(1, (os.cpu_count() or 1) // workers) if workers else None
    try:
        futures = {}
        for index in pending:
            chunk = manifest["chunks"][index]
            future = client.submit(runner, campaign, chunk["start"], chunk["stop"], threads, key=f"{campaign.name}-chunk-{index}-{campaign.identity[:12]}", pure=False)
            futures[future] = index
        for future in as_completed(futures):
            index = futures[future]
            chunk = manifest["chunks"][index]
            _finish_chunk(folder, manifest, index, future.result(), campaign)
            bar.update(chunk["stop"] - chunk["start"])
    except BaseException:
        for future in futures:
            future.cancel()
        raise
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


# Chunk files larger than this in all are merged a block at a time (Dask arrays read from the
# chunk files as results.nc is written) instead of loaded whole: the merge then holds a few
# chunks' variables rather than every case twice (the chunks and their concatenation).
STREAM_MERGE_BYTES = 128 * 2**20


def merge_chunks(folder, campaign: Campaign | None = None) -> Path:
    """Concatenate the chunk files along ``case`` into ``results.nc`` (chunks are in case order,
    so the merged case numbers are the campaign's)."""
    from ..dataset import concatenate_cases, open_results, write_netcdf

    folder = Path(folder)
    manifest = read_manifest(folder)
    files = [folder / chunk["file"] for chunk in manifest["chunks"]]
    lazy = sum(path.stat().st_size for path in files) > STREAM_MERGE_BYTES
    parts = [open_results(path, lazy=lazy) for path in files]
    try:
        merged = concatenate_cases(parts)
        if campaign is not None:
            merged.attrs["campaign_file"] = campaign.text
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
    folder = Path(folder)
    manifest = read_manifest(folder)
    if manifest is None:
        raise FileNotFoundError(f"{folder} holds no campaign ({MANIFEST} not found)")
    pending = set(_pending(folder, manifest))
    chunks = manifest["chunks"]
    done = [c for i, c in enumerate(chunks) if i not in pending]
    cases_done = sum(c["stop"] - c["start"] for c in done)
    lines = [
        f"campaign {manifest['campaign']!r} from {manifest['file']}",
        f"chunks done: {len(done)} of {len(chunks)} ({cases_done} of {manifest['cases']} cases, chunk size {manifest['chunk_size']})",
    ]
    if pending:
        lines.append("pending chunks: " + ", ".join(str(i) for i in sorted(pending)))
    lines.append(f"{RESULTS}: " + ("written" if (folder / RESULTS).exists() and not pending else "not yet written"))
    return "\n".join(lines)
