"""Launches a packed batch on the Taichi kernels (fields made once and reused), or on the numpy
engine: ``run`` is the one entry point both share."""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError
from . import kernels as K
from . import layout
from .batch import PackedBatch, RawResult, field_points
from .collectors import RESIDUE_CAPACITY, CycleCollector, HistoryCollector, StatisticsCollector
from .numpy_engine import run_numpy

# Largest sample buffer per launch (bytes); longer runs are cut into several launches.
LAUNCH_BUFFER_BYTES = 32 * 2**20
# Largest turning-point buffer (bytes). It holds one value per time step of a launch, the most
# turning points a launch can make, so it never overflows; launches are shortened to fit it.
REVERSAL_BUFFER_BYTES = 32 * 2**20


def _launch_plan(packed: PackedBatch, chunk: int):
    """(first, stop, snapshot slot of sample stop - 1 or -1) per launch: at most ``chunk`` samples
    each, and every snapshot sample last in its launch."""
    boundaries = {packed.n_samples}
    boundaries.update(int(sample) + 1 for sample in packed.snapshot_samples)
    plan = []
    start = 0
    for boundary in sorted(boundaries):
        while start < boundary:
            stop = min(start + chunk, boundary)
            plan.append((start, stop, int(packed.snapshot_slot[stop - 1])))
            start = stop
    return plan


_buffers: dict = {}


def _device_buffers(packed: PackedBatch, ti_float, config, cycles: CycleCollector | None = None) -> dict:
    """The Taichi fields the kernels work on, made once and reused by every batch that fits.

    Kernels see only fields (no external arrays) and loop over the fields' fixed row capacity,
    which lets LLVM vectorise the tether update. A field made after the first launch costs
    ~80 ms and Taichi allows a few hundred, so a batch that does not fit replaces them all, with
    at least twice the rows.
    """
    import taichi as ti

    needed = {
        "rows": packed.n_rows,
        "points": field_points(int(packed.row_int[:, layout.I_NODES].max()), K.LaunchConfig.sweep_lanes),
        "elements": packed.elements.shape[1],
        "element_columns": packed.elements.shape[2],
        "snapshots": max(1, len(packed.snapshot_samples)),
        "wave_series": 1,
        "wave_points": 2,
        "node_points": 1,
        # grid points of the tether-point window: the wave window's once a batch has the record
        "node_window": 1,
        # cycle counting: the fields are a single value each while no batch has asked for it
        "reversals": 1,
        "residue": 1,
        "bins": 1,
        "exponents": 1,
    }
    steps_per_sample = int(packed.row_int[:, layout.I_STEPS_PER_SAMPLE].max())
    if cycles is not None:
        needed.update(reversals=steps_per_sample + 2, residue=RESIDUE_CAPACITY, bins=cycles.n_bins, exponents=len(cycles.exponents))
    random_tables = [table for table in packed.wave_tables if table is not None]
    if random_tables:
        needed["wave_series"] = max(table.shape[0] for table in random_tables)
        if packed.node_record is not None:
            needed["node_points"] = packed.node_record.shape[3]
            needed["node_window"] = MIN_WAVE_POINTS
        # a window of a few grid points is enough to run; launch_plan shortens launches to fit it
        needed["wave_points"] = MIN_WAVE_POINTS
    current = _buffers.get("fields")
    if current is not None and (current["generation"] != config["generation"] or current["dtype"] != ti_float):
        current = None  # made under an earlier ti.init, or for another precision
    if current is not None and all(current["sizes"][key] >= value for key, value in needed.items()):
        return current
    sizes = dict(needed)
    if current is not None:
        held = current["sizes"]
        sizes = {key: max(value, held[key]) for key, value in needed.items()}
        if held["rows"] < needed["rows"]:
            sizes["rows"] = max(needed["rows"], 2 * held["rows"])
        current["tree"].destroy()
    rows = sizes["rows"]
    chunk = _samples_per_launch(rows)
    if random_tables:
        # Room for a whole launch of samples of this batch's sea, within a memory budget.
        finest = min(c.sea.wave_grid_step for c in packed.cases if c.sea.is_random)
        whole_launch = int(math.ceil(chunk * packed.history_interval / finest)) + 3
        node_series = layout.NODE_SERIES * sizes["node_points"] if sizes["node_window"] > 1 else 0
        affordable = WAVE_BUFFER_BYTES // (rows * (sizes["wave_series"] + node_series) * 8)
        sizes["wave_points"] = int(max(sizes["wave_points"], min(whole_launch, affordable)))
        if sizes["node_window"] > 1:
            sizes["node_window"] = sizes["wave_points"]
    if cycles is not None:
        affordable = max(1, REVERSAL_BUFFER_BYTES // (rows * steps_per_sample * 8))
        sizes["reversals"] = int(max(sizes["reversals"], steps_per_sample * min(chunk, affordable) + 2))
    shapes = {
        "row_float": (ti_float, (rows, layout.N_ROW_FLOAT)),
        "row_int": (ti.i32, (rows, layout.N_ROW_INT)),
        "elements": (ti_float, (rows, sizes["elements"] // 2, sizes["element_columns"]), 2),  # (even, odd) element
        # the tether shape at even and at odd time levels (kernels.step.step_row)
        "y": (ti_float, (rows, sizes["points"])),
        "y_odd": (ti_float, (rows, sizes["points"])),
        "mid_velocities": (ti_float, (rows, sizes["points"])),  # a recording step's, for the energy
        "v": (ti_float, (rows, sizes["points"])),
        "node_current": (ti_float, (rows, sizes["points"])),
        "node_wave": (ti_float, (rows, sizes["points"])),
        "platform_state": (ti_float, (rows, layout.N_PLATFORM)),
        "status": (ti.i32, (rows,)),
        "samples": (ti_float, (rows, chunk, layout.N_OUTPUT)),
        "snapshots": (ti_float, (rows, sizes["snapshots"], sizes["points"])),
        "wave": (ti_float, (rows, sizes["wave_points"], sizes["wave_series"])),
        "node_table": (ti_float, (rows, sizes["node_window"], layout.NODE_SERIES, sizes["node_points"])),
        "wave_origin": (ti.i32, (rows,)),
        "reversals": (ti_float, (rows, sizes["reversals"])),
        "reversal_count": (ti.i32, (rows,)),
        "cycle_value": (ti_float, (rows,)),
        "cycle_direction": (ti.i32, (rows,)),
        "residue": (ti_float, (rows, sizes["residue"])),
        "residue_size": (ti.i32, (rows,)),
        "range_edges": (ti_float, (2, sizes["bins"] + 1)),
        "histograms": (ti_float, (rows, 4, sizes["bins"])),
        "moments": (ti_float, (rows, sizes["exponents"])),
        "exponents": (ti_float, (sizes["exponents"],)),
        "cycle_totals": (ti_float, (rows, 3)),
        # the cycles one count closes: at most one per turning point of a launch and residue value
        "cycle_ranges": (ti_float, (rows, sizes["reversals"] + sizes["residue"])),
        "cycle_weights": (ti.f32, (rows, sizes["reversals"] + sizes["residue"])),
        "cycle_count": (ti.i32, (rows,)),
    }
    builder = ti.FieldsBuilder()
    made = {}
    for name, (kind, shape, *components) in shapes.items():
        made[name] = ti.Vector.field(components[0], kind) if components else ti.field(kind)
        builder.dense(ti.axes(*range(len(shape))), shape).place(made[name])
    current = dict(sizes=sizes, generation=config["generation"], dtype=ti_float, chunk=chunk, tree=builder.finalize(), **made)
    _buffers["fields"] = current
    return current


MIN_WAVE_POINTS = 8
# Tether node updates per launch at most (a fraction of a second on a CPU core), so that fine
# grids and long time steps still report progress often; launch boundaries never change results.
LAUNCH_WORK = 2**28


def _work_per_sample(packed: PackedBatch) -> int:
    """Tether node updates of all rows between two samples."""
    steps = packed.row_int[:, layout.I_STEPS_PER_SAMPLE].astype(np.int64)
    return max(1, int(np.sum(steps * (packed.row_int[:, layout.I_NODES].astype(np.int64) + 1))))
WAVE_BUFFER_BYTES = 128 * 2**20


def _samples_per_launch(rows: int) -> int:
    return int(max(16, min(4096, LAUNCH_BUFFER_BYTES // (rows * layout.N_OUTPUT * 8))))


def _wave_window(packed: PackedBatch, start: int, stop: int, values: np.ndarray):
    """Wave-table window of every case of the batch for the launch of samples [start, stop),
    written into ``values`` (case, series, point; zero past a table's end and its series): the
    first grid point of each case's window (cases,)."""
    points = values.shape[2]
    origins = np.zeros(len(packed.cases), dtype=np.int32)
    for case_index, table in enumerate(packed.wave_tables):
        if table is None:
            values[case_index] = 0.0
            continue
        step = packed.cases[case_index].sea.wave_grid_step
        dt = packed.time_step[case_index]
        k = packed.steps_per_sample[case_index]
        first_step = 0 if start == 0 else (start - 1) * k + 1
        origin = int(math.floor(first_step * dt / step))
        last_point = int(math.floor((stop - 1) * k * dt / step)) + 1
        if last_point - origin >= points:
            raise RuntimeError("wave window larger than its field: the launch plan must follow the wave grid")
        window = table[:, origin : origin + points]
        values[case_index, : window.shape[0], : window.shape[1]] = window
        values[case_index, window.shape[0] :] = 0.0
        values[case_index, :, window.shape[1] :] = 0.0
        origins[case_index] = origin
    return origins


def _load(field_, values: np.ndarray):
    """Copy ``values`` into the leading corner of a field of at least its shape (rest zero); a
    vector field's components are the last axis."""
    padded = np.zeros(tuple(field_.shape) + ((field_.n,) if hasattr(field_, "n") else ()), dtype=values.dtype)
    padded[tuple(slice(0, n) for n in values.shape)] = values
    field_.from_numpy(padded)


def run_taichi(packed: PackedBatch, progress=None, collector=None, cycles: CycleCollector | None = None) -> RawResult:
    """Advance a packed batch with the Taichi kernels; with ``cycles``, also count the rainflow
    cycles of every row's top slope at every time step."""
    import time

    import taichi as ti

    from .runtime import settings

    config = settings()
    dtype = config["dtype"]
    ti_float = ti.f64 if dtype == np.float64 else ti.f32
    start_time = time.perf_counter()
    fields = _device_buffers(packed, ti_float, config, cycles)
    rows = packed.n_rows
    for name in ("row_float", "v", "platform_state", "node_current", "node_wave"):
        _load(fields[name], getattr(packed, name).astype(dtype))
    shape = packed.y.astype(dtype)
    _load(fields["y"], shape)
    _load(fields["y_odd"], shape)
    # element tables [row, element, E_*] as pairs of elements [row, pair, E_*] x (even, odd)
    pairs = packed.elements.astype(dtype).reshape(rows, -1, 2, packed.elements.shape[2]).transpose(0, 1, 3, 2)
    _load(fields["elements"], pairs)
    _load(fields["row_int"], packed.row_int.astype(np.int32))
    fields["status"].fill(0)
    fields["snapshots"].fill(np.nan)
    collector = collector or HistoryCollector(packed, dtype)
    state = [fields["row_float"], fields["row_int"], fields["elements"], (fields["y"], fields["y_odd"], fields["mid_velocities"]), fields["v"], fields["platform_state"]]

    chunk = fields["chunk"]
    random_cases = [c for c in packed.cases if c.sea.is_random]
    if random_cases:
        finest = min(c.sea.wave_grid_step for c in random_cases)
        chunk = max(1, min(chunk, int((fields["sizes"]["wave_points"] - 3) * finest / packed.history_interval)))
    cycle_fields = [fields[name] for name in ("reversals", "reversal_count", "cycle_value", "cycle_direction")]
    counting = [False, *cycle_fields, 0, 0.0]
    if cycles is not None:
        steps_per_sample = int(packed.row_int[:, layout.I_STEPS_PER_SAMPLE].max())
        chunk = max(1, min(chunk, (fields["sizes"]["reversals"] - 2) // steps_per_sample))
        for name in ("reversal_count", "cycle_value", "residue_size", "histograms", "moments", "cycle_totals"):
            fields[name].fill(0)
        fields["cycle_direction"].fill(K.TRACK_EMPTY)
        edges = np.full(fields["range_edges"].shape, np.inf)
        edges[:, : cycles.edges.shape[1]] = cycles.edges
        fields["range_edges"].from_numpy(edges.astype(dtype))
        _load(fields["exponents"], cycles.exponents.astype(dtype))
        counting = [True, *cycle_fields, cycles.first, cycles.counting.gate]
    chunk = max(1, min(chunk, LAUNCH_WORK // _work_per_sample(packed)))
    plan = _launch_plan(packed, chunk)
    waves = [fields["wave"], fields["wave_origin"], fields["node_current"], fields["node_wave"], fields["node_table"]]
    switches = [bool(packed.loaded), bool(packed.setdown), bool(packed.forced), bool(packed.splash)]

    def count(closing):
        K.count_cycles(
            fields["row_float"], fields["status"], *cycle_fields, fields["residue"], fields["residue_size"],
            fields["range_edges"], fields["histograms"], fields["moments"], fields["exponents"], fields["cycle_totals"],
            fields["cycle_ranges"], fields["cycle_weights"], fields["cycle_count"],
            rows, cycles.n_bins, len(cycles.exponents), closing,
        )
        closed = np.minimum(fields["cycle_count"].to_numpy()[:rows], fields["cycle_ranges"].shape[1])
        if closed.max(initial=0) > 0:
            ranges = np.empty((rows, int(closed.max())), dtype=dtype)
            weights = np.empty(ranges.shape, dtype=np.float32)
            K.read_cycles(fields["cycle_ranges"], fields["cycle_weights"], ranges, weights)
            cycles.add_cycles(closed, ranges, weights)

    def load_waves(start, stop):
        if random_cases:
            origins = _wave_window(packed, start, stop, window)
            # Only the batch's rows are copied, whatever the fields' capacity.
            K.load_wave_window(window, origins, rows, len(packed.models), fields["wave"], fields["wave_origin"])
            if packed.node_record is not None:
                K.load_node_window(node_record, origins, rows, len(packed.models), fields["node_table"].shape[1], fields["node_table"])

    # one case's window per case (both models' rows read it), made once for all launches
    window = np.zeros((len(packed.cases), fields["wave"].shape[2], fields["wave"].shape[1]), dtype=dtype) if random_cases else None
    node_record = None if packed.node_record is None else packed.node_record.astype(dtype, copy=False)
    load_waves(*plan[0][:2])
    K.initialise(*state, *waves, rows, *switches)
    for start, stop, slot in plan:
        if start > 0:
            load_waves(start, stop)
        K.advance(*state, *waves, fields["status"], fields["samples"], fields["snapshots"], rows, start, stop, slot, *counting, *switches)
        if cycles is not None:
            if cycles.keep_reversals:
                cycles.add_reversals(fields["reversal_count"].to_numpy()[:rows], fields["reversals"].to_numpy()[:rows])
            count(0)
        recorded = np.empty((rows, stop - start, layout.N_OUTPUT), dtype=dtype)
        K.read_samples(fields["samples"], recorded)
        collector.add(start, stop, recorded)
        if progress is not None:
            progress(stop, packed.n_samples)
    if cycles is not None:
        if cycles.keep_reversals:
            direction = fields["cycle_direction"].to_numpy()[:rows]
            last = fields["cycle_value"].to_numpy()[:rows, None]
            cycles.add_reversals((np.abs(direction) == 1).astype(int), last)
        count(1)
        cycles.finish(
            fields["histograms"].to_numpy()[:rows, :, : cycles.n_bins].astype(np.float64),
            fields["moments"].to_numpy()[:rows, : len(cycles.exponents)].astype(np.float64),
            fields["cycle_totals"].to_numpy()[:rows].astype(np.float64),
        )
    ti.sync()
    return RawResult(
        packed=packed,
        samples=getattr(collector, "samples", None),
        snapshots=fields["snapshots"].to_numpy()[:rows, : len(packed.snapshot_samples), : packed.y.shape[1]],
        status=fields["status"].to_numpy()[:rows],
        engine="taichi",
        arch=config["arch"],
        wall_seconds=time.perf_counter() - start_time,
        statistics=collector if isinstance(collector, StatisticsCollector) else None,
        cycles=cycles,
    )


ENGINES = ("taichi", "numpy")


def run(packed: PackedBatch, engine: str = "taichi", progress=None, collector=None, cycles: CycleCollector | None = None) -> RawResult:
    if engine == "taichi":
        return run_taichi(packed, progress=progress, collector=collector, cycles=cycles)
    if engine == "numpy":
        if cycles is not None:
            raise ParameterError("fatigue", "on", "used with the taichi engine (the numpy engine keeps no per-step slope)")
        raw = run_numpy(packed, progress=progress)
        if collector is not None:
            collector.add(0, packed.n_samples, raw.samples)
            raw.statistics, raw.samples = collector, None
        return raw
    raise ParameterError("engine", engine, "one of " + ", ".join(repr(e) for e in ENGINES))
