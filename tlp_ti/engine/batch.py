"""Batches cases onto the kernels: sizes, time steps, packing, launches, status flags.

A batch has one row per (case, model), case-major. All rows share the output time grid
``t_s = s * history_interval``; each row's time step divides that interval exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import kernels as K
from .case import Case, check_models, check_run_settings
from .collectors import HistoryCollector, StatisticsCollector
from .errors import ParameterError

# Points per row are padded to a multiple of this many values (one 64-byte cache line of f64) so
# that two threads never write the same cache line.
ROW_PADDING = 8
# Largest sample buffer per launch (bytes); longer runs are cut into several launches.
LAUNCH_BUFFER_BYTES = 32 * 2**20
# Status codes (see dataset.VARIABLES["status"])
STATUS_OK, STATUS_DIVERGED = 0, 1


@dataclass
class PackedBatch:
    """Everything the kernels need, as numpy arrays; built by :func:`pack`."""

    cases: tuple
    models: tuple
    duration: float
    history_interval: float
    n_samples: int
    snapshot_samples: np.ndarray  # sample index of each snapshot
    snapshot_slot: np.ndarray  # (n_samples,) i32, slot or -1
    row_float: np.ndarray
    row_int: np.ndarray
    elements: np.ndarray
    y: np.ndarray  # tether displacement at t = 0
    v: np.ndarray  # tether velocity at t = 0
    platform_state: np.ndarray  # surge, surge velocity at t = 0
    time_step: np.ndarray = field(default=None)  # (case,)
    steps_per_sample: np.ndarray = field(default=None)  # (case,)
    # Random seas: per case, the wave table (kernels.W_* series, grid points) or None, and the
    # elevation at the platform's reference point with its rate on the same grid, or None.
    wave_tables: list = field(default_factory=list)
    elevation_tables: list = field(default_factory=list)

    @property
    def n_rows(self) -> int:
        return self.row_float.shape[0]

    @property
    def times(self) -> np.ndarray:
        return np.arange(self.n_samples) * self.history_interval


@dataclass
class RawResult:
    packed: PackedBatch
    samples: np.ndarray | None  # (row, sample, output); None in statistics mode
    snapshots: np.ndarray  # (row, snapshot, point)
    status: np.ndarray  # (row,)
    engine: str
    arch: str
    wall_seconds: float
    statistics: object = None  # collectors.StatisticsCollector in statistics mode


def _row_time_step(case: Case, history_interval: float) -> tuple[float, int]:
    steps = max(1, math.ceil(history_interval / case.target_time_step * (1 - 1e-12)))
    return history_interval / steps, steps


def pack(cases, models=("curved", "straight"), duration=270.0, history_interval=0.25, snapshot_times=(), dtype=np.float64) -> PackedBatch:
    """Validate a batch and lay it out as arrays, one row per (case, model)."""
    cases = check_cases(cases)
    models = check_models(models)
    duration, history_interval, snapshot_times = check_run_settings(duration, history_interval, snapshot_times)
    n_samples = int(math.floor(duration / history_interval + 1e-9)) + 1
    snapshot_samples = np.array([int(round(t / history_interval)) for t in snapshot_times], dtype=np.int64)
    snapshot_samples = np.minimum(snapshot_samples, n_samples - 1)
    snapshot_slot = np.full(n_samples, -1, dtype=np.int32)
    for slot, sample in enumerate(snapshot_samples):
        if snapshot_slot[sample] >= 0:
            raise ParameterError(
                "output.snapshot_times", list(snapshot_times), f"times at least one history interval ({history_interval:g} s) apart"
            )
        snapshot_slot[sample] = slot

    n_rows = len(cases) * len(models)
    max_nodes = max(case.segments for case in cases)
    n_points = -(-(max_nodes + 1) // ROW_PADDING) * ROW_PADDING
    steps_of = [_row_time_step(case, history_interval) for case in cases]
    constants = [_case_constants(case, dt) for case, (dt, _) in zip(cases, steps_of)]
    max_elements = max(len(table) for _, table in constants)
    max_elements += max_elements % 2  # morison() takes elements in pairs
    row_float = np.zeros((n_rows, K.N_ROW_FLOAT), dtype=dtype)
    row_int = np.zeros((n_rows, K.N_ROW_INT), dtype=np.int32)
    elements = np.zeros((n_rows, max_elements, K.N_ELEMENT), dtype=dtype)
    y = np.zeros((n_rows, n_points), dtype=dtype)
    v = np.zeros((n_rows, n_points), dtype=dtype)
    platform_state = np.zeros((n_rows, K.N_PLATFORM), dtype=dtype)
    time_steps = np.zeros(len(cases))
    steps_per_sample = np.zeros(len(cases), dtype=np.int64)

    for case_index, case in enumerate(cases):
        dt, steps = steps_of[case_index]
        time_steps[case_index] = dt
        steps_per_sample[case_index] = steps
        floats, element_table = constants[case_index]
        nodes = case.segments
        heights = np.linspace(0.0, case.tether.length, nodes + 1)
        for model_index, model in enumerate(models):
            row = case_index * len(models) + model_index
            row_float[row] = floats
            row_int[row] = (K.MODEL_CODES[model], nodes, len(element_table), steps, int(case.sea.is_random))
            elements[row, : len(element_table)] = element_table
            surge = case.motion.mean_offset if model == "prescribed" else case.initial.surge
            shape, velocity = _initial_tether(case, heights, surge)
            y[row, : nodes + 1] = shape
            v[row, : nodes + 1] = velocity
            if model != "prescribed":
                platform_state[row, K.P_SURGE] = surge
                platform_state[row, K.P_VELOCITY] = case.initial.surge_velocity
    waves = [_wave_table(case, duration) for case in cases]
    return PackedBatch(
        cases=cases,
        models=models,
        duration=duration,
        history_interval=history_interval,
        n_samples=n_samples,
        snapshot_samples=snapshot_samples,
        snapshot_slot=snapshot_slot,
        row_float=row_float,
        row_int=row_int,
        elements=elements,
        y=y,
        v=v,
        platform_state=platform_state,
        time_step=time_steps,
        steps_per_sample=steps_per_sample,
        wave_tables=[table for table, _ in waves],
        elevation_tables=[elevation for _, elevation in waves],
    )


def check_cases(cases) -> tuple:
    cases = tuple(cases) if not isinstance(cases, Case) else (cases,)
    if not cases:
        raise ParameterError("cases", cases, "a non-empty list of tlp_ti.Case")
    for index, case in enumerate(cases):
        if not isinstance(case, Case):
            raise ParameterError(f"cases[{index}]", case, "a tlp_ti.Case")
    return cases


def hull_groups(case: Case) -> dict:
    """The hull's Morison elements grouped by position (x, depth): elements side by side feel the
    same current and wave, so their drag constants and inertia weights add up."""
    rho = case.sea.water_density
    elements = case.platform.elements
    keys = sorted({(e.x, e.depth) for e in elements})
    index = {key: i for i, key in enumerate(keys)}
    drag = np.zeros(len(keys))
    inertia = np.zeros(len(keys))
    for e in elements:
        i = index[(e.x, e.depth)]
        drag[i] += 0.5 * rho * e.drag_coefficient * e.area
        inertia[i] += rho * e.inertia_coefficient * e.volume
    x = np.array([k[0] for k in keys])
    depth = np.array([k[1] for k in keys])
    return {"x": x, "depth": depth, "drag": drag, "inertia": inertia, "current": case.current.speed(depth, case.keel_depth)}


def _wave_table(case: Case, duration: float):
    """(wave table (kernels.W_* series, grid points), elevation (value and rate, grid points)) of
    a random sea; (None, None) for the regular wave."""
    if not case.sea.is_random:
        return None, None
    groups = hull_groups(case)
    synthesis = case.sea.synthesis(duration)
    n_grid = int(math.ceil(duration / synthesis.grid_step)) + 2
    (velocity, acceleration), (force, force_rate) = synthesis.kinematics(
        groups["x"], groups["depth"], n_grid, inertia_weight=groups["inertia"]
    )
    n_elements = len(groups["x"]) + len(groups["x"]) % 2
    table = np.zeros((K.W_FIRST_ELEMENT + 2 * n_elements, n_grid))
    table[K.W_INERTIA] = force
    table[K.W_INERTIA_RATE] = force_rate
    table[K.W_FIRST_ELEMENT : K.W_FIRST_ELEMENT + 2 * len(groups["x"]) : 2] = velocity
    table[K.W_FIRST_ELEMENT + 1 : K.W_FIRST_ELEMENT + 2 * len(groups["x"]) : 2] = acceleration
    return table, synthesis.elevation(n_grid)


def _initial_tether(case: Case, heights: np.ndarray, surge: float):
    initial = case.initial
    if initial.tether_displacement is None:
        shape = surge * heights / case.tether.length
    else:
        shape = np.asarray(initial.tether_displacement(heights), dtype=float) * np.ones_like(heights)
    if initial.tether_velocity is None:
        velocity = np.zeros_like(heights)
    else:
        velocity = np.asarray(initial.tether_velocity(heights), dtype=float) * np.ones_like(heights)
    for name, values in (("initial.tether_displacement", shape), ("initial.tether_velocity", velocity)):
        if not np.all(np.isfinite(values)):
            raise ParameterError(name, "a function", "finite at every node")
    shape = shape.copy()
    shape[0] = 0.0  # pinned at the anchor
    shape[-1] = surge
    velocity = velocity.copy()
    velocity[0] = 0.0
    return shape, velocity


def _case_constants(case: Case, dt: float):
    """The per-row constants of one case (see kernels.F_*) and its element table (kernels.E_*)."""
    tether, sea, platform = case.tether, case.sea, case.platform
    rho = sea.water_density
    mass = tether.total_mass_per_length(rho)
    drag = tether.drag_constant(rho)
    dz = case.node_spacing
    groups = hull_groups(case)
    table = np.zeros((len(groups["x"]), K.N_ELEMENT))
    table[:, K.E_DRAG] = groups["drag"]
    table[:, K.E_CURRENT] = groups["current"]
    omega = k = 0.0
    inertia_cos = inertia_sin = 0.0
    if not sea.is_random:
        omega = sea.angular_frequency
        k = sea.wave_number
        velocity_amplitude = omega * sea.amplitude * sea.depth_attenuation(groups["depth"])
        table[:, K.E_WAVE_COS] = velocity_amplitude * np.cos(k * groups["x"])
        table[:, K.E_WAVE_SIN] = velocity_amplitude * np.sin(k * groups["x"])
        inertia_weight = groups["inertia"] * omega
        inertia_cos = np.sum(inertia_weight * table[:, K.E_WAVE_SIN])
        inertia_sin = np.sum(inertia_weight * table[:, K.E_WAVE_COS])
    floats = np.zeros(K.N_ROW_FLOAT)
    floats[K.F_DT] = dt
    floats[K.F_HALF_LAPLACIAN] = dt * tether.tension / (2.0 * mass * dz * dz)
    floats[K.F_FOUR_B] = 2.0 * drag * dt / mass
    floats[K.F_DZ] = dz
    floats[K.F_MASS] = mass
    floats[K.F_DRAG] = drag
    floats[K.F_TENSION] = tether.tension
    floats[K.F_COUNT] = tether.count
    floats[K.F_LENGTH] = tether.length
    floats[K.F_PLATFORM_MASS] = platform.mass + platform.added_mass(rho)
    floats[K.F_TOP_MASS] = tether.count * mass * dz / 2.0
    floats[K.F_TOP_DRAG] = tether.count * drag * dz / 2.0
    floats[K.F_STRAIGHT_STIFFNESS] = tether.straight_stiffness()
    floats[K.F_WAVE_NUMBER] = k if sea.kinematics_displaced else 0.0
    floats[K.F_WAVE_FREQUENCY] = omega
    floats[K.F_WAVE_RAMP] = sea.ramp_duration
    floats[K.F_INERTIA_COS] = inertia_cos
    floats[K.F_INERTIA_SIN] = inertia_sin
    floats[K.F_MOTION_MEAN] = case.motion.mean_offset
    floats[K.F_MOTION_AMPLITUDE] = case.motion.amplitude
    floats[K.F_MOTION_FREQUENCY] = 2.0 * math.pi / case.motion.period
    floats[K.F_MOTION_RAMP] = case.motion.ramp_duration
    floats[K.F_DIVERGENCE_LIMIT] = 100.0 * tether.length
    floats[K.F_TOP_STIFFNESS] = tether.count * tether.tension / dz
    floats[K.F_WAVE_GRID_STEP] = sea.wave_grid_step
    return floats, table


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


def _device_buffers(packed: PackedBatch, ti_float, config) -> dict:
    """The Taichi fields the kernels work on, made once and reused by every batch that fits.

    Kernels see only fields (no external arrays) and loop over the fields' fixed row capacity,
    which lets LLVM vectorise the tether update. A field made after the first launch costs
    ~80 ms and Taichi allows a few hundred, so a batch that does not fit replaces them all, with
    at least twice the rows.
    """
    import taichi as ti

    needed = {
        "rows": packed.n_rows,
        "points": packed.y.shape[1],
        "elements": packed.elements.shape[1],
        "snapshots": max(1, len(packed.snapshot_samples)),
        "wave_series": 1,
        "wave_points": 2,
    }
    random_tables = [table for table in packed.wave_tables if table is not None]
    if random_tables:
        needed["wave_series"] = max(table.shape[0] for table in random_tables)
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
        affordable = WAVE_BUFFER_BYTES // (rows * sizes["wave_series"] * 8)
        sizes["wave_points"] = int(max(sizes["wave_points"], min(whole_launch, affordable)))
    shapes = {
        "row_float": (ti_float, (rows, K.N_ROW_FLOAT)),
        "row_int": (ti.i32, (rows, K.N_ROW_INT)),
        "elements": (ti_float, (rows, sizes["elements"], K.N_ELEMENT)),
        "y": (ti_float, (rows, sizes["points"])),
        "v": (ti_float, (rows, sizes["points"])),
        "platform_state": (ti_float, (rows, K.N_PLATFORM)),
        "status": (ti.i32, (rows,)),
        "samples": (ti_float, (rows, chunk, K.N_OUTPUT)),
        "snapshots": (ti_float, (rows, sizes["snapshots"], sizes["points"])),
        "wave": (ti_float, (rows, sizes["wave_series"], sizes["wave_points"])),
        "wave_origin": (ti.i32, (rows,)),
    }
    builder = ti.FieldsBuilder()
    made = {}
    for name, (kind, shape) in shapes.items():
        made[name] = ti.field(kind)
        builder.dense(ti.axes(*range(len(shape))), shape).place(made[name])
    current = dict(sizes=sizes, generation=config["generation"], dtype=ti_float, chunk=chunk, tree=builder.finalize(), **made)
    _buffers["fields"] = current
    return current


MIN_WAVE_POINTS = 8
WAVE_BUFFER_BYTES = 128 * 2**20


def _samples_per_launch(rows: int) -> int:
    return int(max(16, min(4096, LAUNCH_BUFFER_BYTES // (rows * K.N_OUTPUT * 8))))


def _wave_window(packed: PackedBatch, fields: dict, start: int, stop: int):
    """Wave-table window of every row of the batch for the launch of samples [start, stop):
    (origins (rows,), values (rows, series, points))."""
    _, series, points = fields["wave"].shape
    rows = packed.n_rows
    wave = np.zeros((rows, series, points))
    origins = np.zeros(rows, dtype=np.int32)
    n_models = len(packed.models)
    for case_index, table in enumerate(packed.wave_tables):
        if table is None:
            continue
        case = packed.cases[case_index]
        step = case.sea.wave_grid_step
        dt = packed.time_step[case_index]
        k = packed.steps_per_sample[case_index]
        first_step = 0 if start == 0 else (start - 1) * k + 1
        origin = int(math.floor(first_step * dt / step))
        last_point = int(math.floor((stop - 1) * k * dt / step)) + 1
        if last_point - origin >= points:
            raise RuntimeError("wave window larger than its field: the launch plan must follow the wave grid")
        window = table[:, origin : origin + points]
        selected = slice(case_index * n_models, (case_index + 1) * n_models)
        wave[selected, : window.shape[0], : window.shape[1]] = window
        origins[selected] = origin
    return origins, wave


def _load(field_, values: np.ndarray):
    """Copy ``values`` into the leading corner of a field of at least its shape (rest zero)."""
    padded = np.zeros(field_.shape, dtype=values.dtype)
    padded[tuple(slice(0, n) for n in values.shape)] = values
    field_.from_numpy(padded)


def run_taichi(packed: PackedBatch, progress=None, collector=None) -> RawResult:
    """Advance a packed batch with the Taichi kernels."""
    import time

    import taichi as ti

    from .runtime import settings

    config = settings()
    dtype = config["dtype"]
    ti_float = ti.f64 if dtype == np.float64 else ti.f32
    start_time = time.perf_counter()
    fields = _device_buffers(packed, ti_float, config)
    rows = packed.n_rows
    for name in ("row_float", "elements", "y", "v", "platform_state"):
        _load(fields[name], getattr(packed, name).astype(dtype))
    _load(fields["row_int"], packed.row_int.astype(np.int32))
    fields["status"].fill(0)
    fields["snapshots"].fill(np.nan)
    collector = collector or HistoryCollector(packed, dtype)
    state = [fields[name] for name in ("row_float", "row_int", "elements", "y", "v", "platform_state")]

    chunk = fields["chunk"]
    random_cases = [c for c in packed.cases if c.sea.is_random]
    if random_cases:
        finest = min(c.sea.wave_grid_step for c in random_cases)
        chunk = max(1, min(chunk, int((fields["sizes"]["wave_points"] - 3) * finest / packed.history_interval)))
    plan = _launch_plan(packed, chunk)
    waves = [fields["wave"], fields["wave_origin"]]

    def load_waves(start, stop):
        if random_cases:
            origins, values = _wave_window(packed, fields, start, stop)
            # Only the batch's rows are copied, whatever the fields' capacity.
            K.load_wave_window(values.astype(dtype), origins, fields["wave"], fields["wave_origin"])

    load_waves(*plan[0][:2])
    K.initialise(*state, *waves, rows)
    for start, stop, slot in plan:
        if start > 0:
            load_waves(start, stop)
        fields["samples"].fill(np.nan)
        K.advance(*state, *waves, fields["status"], fields["samples"], fields["snapshots"], rows, start, stop, slot)
        recorded = np.empty((rows, stop - start, K.N_OUTPUT), dtype=dtype)
        K.read_samples(fields["samples"], recorded)
        collector.add(start, stop, recorded)
        if progress is not None:
            progress(stop, packed.n_samples)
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
    )


ENGINES = ("taichi", "numpy")


def run(packed: PackedBatch, engine: str = "taichi", progress=None, collector=None) -> RawResult:
    if engine == "taichi":
        return run_taichi(packed, progress=progress, collector=collector)
    if engine == "numpy":
        from .numpy_engine import run_numpy

        raw = run_numpy(packed, progress=progress)
        if collector is not None:
            collector.add(0, packed.n_samples, raw.samples)
            raw.statistics, raw.samples = collector, None
        return raw
    raise ParameterError("engine", engine, "one of " + ", ".join(repr(e) for e in ENGINES))


# Cases are run in sub-batches whose wave tables and kept outputs fit in this many bytes.
MEMORY_BUDGET = 768 * 2**20


def _bytes_per_case(case: Case, models, n_samples: int, duration: float, history: bool, n_decimated: int) -> int:
    total = 0
    if case.sea.is_random:
        groups = len({(e.x, e.depth) for e in case.platform.elements})
        series = K.W_FIRST_ELEMENT + 2 * (groups + groups % 2)
        # the table, its FFT work arrays and the synthesis' complex spectra
        total += 4 * series * (int(math.ceil(duration / case.sea.wave_grid_step)) + 2) * 8
    if history:
        # the engine's samples and the Dataset built from them
        total += 3 * len(models) * n_samples * K.N_OUTPUT * 8
    else:
        total += len(models) * n_decimated * 2 * 8
    return total


def cases_per_batch(cases, models, duration, history_interval, history=True, spectral_interval=1.0, memory_budget=MEMORY_BUDGET) -> int:
    """How many cases ``simulate`` runs together under ``memory_budget``."""
    n_samples = int(math.floor(duration / history_interval + 1e-9)) + 1
    n_decimated = n_samples // max(1, int(round(spectral_interval / history_interval))) + 1
    per_case = max(_bytes_per_case(c, models, n_samples, duration, history, n_decimated) for c in cases)
    return max(1, int(memory_budget // max(per_case, 1)))


def simulate(
    cases,
    duration: float = 270.0,
    models=("curved", "straight"),
    history_interval: float = 0.25,
    snapshot_times=(),
    engine: str = "taichi",
    progress=None,
    history: bool = True,
    spinup: float = 0.0,
    spectral_interval: float = 1.0,
    memory_budget: int = MEMORY_BUDGET,
):
    """Run cases and return an ``xarray.Dataset`` (see :mod:`tlp_ti.dataset`).

    ``history=True``: full time histories every ``history_interval``. ``history=False``:
    statistics only, over the samples from ``spinup`` on (mean, std, min, max per case and model)
    and the surge and top slope every ``spectral_interval`` for spectral analysis: memory does not
    grow with the duration. Cases are run in sub-batches whose wave tables and outputs fit in
    ``memory_budget`` bytes; results do not depend on how cases are grouped.
    ``progress(fraction)`` is called after each launch.
    """
    from .dataset import build_dataset, concatenate_cases
    from .errors import check_bool, check_number
    from .runtime import settings

    if engine not in ENGINES:
        raise ParameterError("engine", engine, "one of " + ", ".join(repr(e) for e in ENGINES))
    check_bool("history", history)
    cases = check_cases(cases)
    models = check_models(models)
    duration, history_interval, snapshot_times = check_run_settings(duration, history_interval, snapshot_times)
    spinup = check_number("spinup", spinup, unit="s", ge=0, lt=duration)
    spectral_interval = check_number("spectral_interval", spectral_interval, unit="s", ge=history_interval, le=duration)
    dtype = settings()["dtype"] if engine == "taichi" else np.float64
    batch = cases_per_batch(cases, models, duration, history_interval, history, spectral_interval, memory_budget)
    parts = []
    for first in range(0, len(cases), batch):
        chunk = cases[first : first + batch]
        packed = pack(chunk, models, duration, history_interval, snapshot_times, dtype=dtype)
        collector = None if history else StatisticsCollector(packed, spinup, spectral_interval)
        report = None
        if progress is not None:
            done = first / len(cases)

            def report(stop, total, done=done, size=len(chunk)):
                progress(done + size / len(cases) * stop / total)

        parts.append(build_dataset(run(packed, engine=engine, progress=report, collector=collector)))
    return parts[0] if len(parts) == 1 else concatenate_cases(parts)
