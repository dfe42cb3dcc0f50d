"""Packs a batch of cases into rows of arrays for either engine: sizes, time steps, per-row
constants, initial states, wave tables; the packed batch and the raw result both engines return.

A batch has one row per (case, model), case-major. All rows share the output time grid
``t_s = s * history_interval``; each row's time step divides that interval exactly.
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError
from ..physics.case import Case, check_models, check_run_settings
from ..physics.diffraction import inertia_weights
from ..physics.sea import GRAVITY
from . import layout
from .runtime import worker_threads

# Points per row are padded to a multiple of this many values (one 64-byte cache line of f64) so
# that two threads never write the same cache line.
ROW_PADDING = 8


def padded_points(max_nodes: int) -> int:
    """Points of a batch's (row, point) arrays: the longest tether's N + 1, padded."""
    return -(-(max_nodes + 1) // ROW_PADDING) * ROW_PADDING


def field_points(max_nodes: int, lanes: int = layout.SWEEP_LANES) -> int:
    """Points of the kernels' point fields: the arrays', and room for the ghost points of the
    vectorised tether pass (``lanes`` points per vector: kernels.LaunchConfig.sweep_lanes)."""
    return max(padded_points(max_nodes), max_nodes + lanes)
# Status codes (see dataset.VARIABLES["status"])
STATUS_OK, STATUS_DIVERGED, STATUS_UNSTABLE = 0, 1, 2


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
    # Random seas: per case, the wave table (layout.W_* series, grid points) or None, and the
    # elevation at the platform's reference point with its rate on the same grid, or None.
    wave_tables: list = field(default_factory=list)
    # With wave loads on the tethers in a random sea: every case's tether-point kinematics in one
    # array (case, grid point, K_*, point above the cut-off), zero where a case has none; else None.
    node_record: np.ndarray | None = None
    elevation_tables: list = field(default_factory=list)
    # Random seas with platform.drift "newman": per case, the slow-drift force (mean included) and its
    # rate on the wave grid (also summed into the wave table's inertia force), else None.
    drift_tables: list = field(default_factory=list)
    # Tether loads: the current and the regular wave's velocity amplitude at each tether point
    # (row, point), zero for rows without loads; whether any row has loads or the set-down.
    node_current: np.ndarray = field(default=None)
    node_wave: np.ndarray = field(default=None)
    loaded: bool = False
    setdown: bool = False
    # some rows have a steady force (layout.F_STEADY_FORCE): a compile-time switch of the kernels
    forced: bool = False
    # some rows' columns have drag up to the instantaneous surface (platform.splash_zone; the element
    # table then has the layout.E_SPLASH_* columns): a compile-time switch of the kernels
    splash: bool = False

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
    cycles: object = None  # collectors.CycleCollector when cycles are counted


def _row_time_step(case: Case, history_interval: float) -> tuple[float, int]:
    steps = steps_per_sample(case, history_interval)
    return history_interval / steps, steps


def steps_per_sample(case: Case, history_interval: float) -> int:
    """Time steps between two output samples: the case's step shortened to divide the interval."""
    return max(1, math.ceil(history_interval / case.target_time_step * (1 - 1e-12)))


def count_samples(duration: float, history_interval: float) -> int:
    return int(math.floor(duration / history_interval + 1e-9)) + 1


# The kernels count samples and time steps in 32-bit integers.
MAX_STEPS = 2**31 - 1
# The names of the run settings in messages; callers pass the names their users know.
RUN_KEYS = {"duration": "duration", "history_interval": "output.history_interval", "statistics": "statistics only (history=False)"}
# What sets a case's time step (cfl x node spacing / tether wave speed, or the forced step), and
# which way each must move to lengthen it.
TIME_STEP_KEYS = {
    "tether.tension": "smaller",
    "tether.length": "larger",
    "tether.mass_per_length": "larger",
    "tether.diameter": "larger",
    "tether.added_mass_coefficient": "larger",
    "sea.water_density": "larger",
    "solver.nodes": "smaller",
    "solver.node_spacing": "larger",
    "solver.cfl": "larger",
    "solver.time_step": "larger",
}


def _shortening_the_step(case: Case) -> list:
    """(key, value, direction) of the time-step parameters that ``case`` has moved, from the
    paper case's values, the way that shortens the step."""
    usual_case = Case()
    found = []
    for key, direction in TIME_STEP_KEYS.items():
        section, name = key.split(".")
        value, usual = getattr(getattr(case, section), name), getattr(getattr(usual_case, section), name)
        if value is None or value == usual:
            continue
        if usual is None or (value < usual if direction == "larger" else value > usual):
            found.append((key, value, direction))
    return found


def check_steps(cases, duration: float, history_interval: float, keys=None, label: str = "the run"):
    """Refuse a run whose samples or time steps overflow the kernels' 32-bit counters, naming
    the parameter that makes the time step short (or the duration) and the limit."""
    keys = {**RUN_KEYS, **(keys or {})}
    if not duration / history_interval < MAX_STEPS - 1:
        longest = history_interval * (MAX_STEPS - 2)
        limit = f"{label} ({duration:g} s) may have at most {MAX_STEPS} samples (32-bit counters)"
        if keys["history_interval"] or not keys["duration"]:
            shorter = f", or {keys['duration']} <= {longest:.4g} s" if keys["duration"] else ""
            raise ParameterError(
                keys["history_interval"] or "output.history_interval",
                history_interval,
                f">= {duration / (MAX_STEPS - 2):.3g} s{shorter}: {limit}",
            )
        raise ParameterError(keys["duration"], duration, f"<= {longest:.4g} s: {limit}, one every {history_interval:g} s")
    n_samples = count_samples(duration, history_interval)
    for index, case in enumerate(cases):
        ratio = history_interval / case.target_time_step
        if ratio < MAX_STEPS and (n_samples - 1) * steps_per_sample(case, history_interval) + 1 <= MAX_STEPS:
            continue
        time_step = history_interval / steps_per_sample(case, history_interval) if ratio < MAX_STEPS else case.target_time_step
        shortest = duration / (MAX_STEPS - 1)
        which = f"case {index}'s" if len(cases) > 1 else "the"
        limit = f"{label} ({duration:g} s) may take at most {MAX_STEPS} time steps (32-bit counters)"
        movers = _shortening_the_step(case)
        if movers:
            key, value, direction = movers[0]
            others = "".join(f"; {k} = {v:g} shortens it too" for k, v, _ in movers[1:])
            shorten = f"; or shorten {keys['duration']}" if keys["duration"] else ""
            raise ParameterError(
                key,
                value,
                f"{direction}: it makes {which} time step {time_step:.3g} s, and {limit}, "
                f"a time step of at least {shortest:.3g} s{others}{shorten}",
            )
        raise ParameterError(
            keys["duration"] or "duration",
            duration,
            f"<= {(MAX_STEPS - 1) * time_step:.4g} s: {limit} and {which} time step is {time_step:.3g} s",
        )


def has_wind(case: Case) -> bool:
    """Whether the wind loads the platform: a wind speed, and an exposed area with a shape
    coefficient. Without it the element table and the wave table are the paper's model's."""
    return case.wind.speed > 0 and case.platform.wind_drag > 0


def wind_element(case: Case):
    """(drag constant 0.5 rho_air Cs A, 1-hour mean speed at the area's centre) of the element that
    carries the wind's force, the last of the element table (None without wind): a drag on the
    relative velocity V - Y', as a hull element's in the current, its gusts from the wave table."""
    if not has_wind(case):
        return None
    platform = case.platform
    return case.wind.air_density * platform.wind_drag, float(case.wind.mean_speed(platform.wind_height))


def splashing(case: Case) -> bool:
    """Whether the case's columns carry drag up to the instantaneous surface
    (``platform.splash_zone``, on a hull with columns): a compile-time switch of the kernels."""
    return case.platform.splash_zone != "none" and bool(case.platform.columns())


def _hull_keys(case: Case):
    """(each element's group key, the splash-zone strips as (key, drag constant per metre of
    elevation)). Keys are (x, depth); with ``platform.splash_zone`` (x, depth, role): role 1 for
    the elements of a column whose drag Wheeler's stretching scales by 1 + eta/d (finite depth),
    2 for a strip, 0 for the rest, so that no strip or stretched element shares a group with an
    element that does not stretch."""
    platform = case.platform
    elements = platform.elements
    if not splashing(case):
        return [(e.x, e.depth) for e in elements], []
    keys = [(e.x, e.depth, 0) for e in elements]
    strips = []
    rho = case.sea.water_density
    depth = case.sea.water_depth
    for first, stop in platform.columns():
        top = elements[first]
        per_metre = 0.5 * rho * top.drag_coefficient * top.area / top.height
        if platform.splash_zone == "extrapolated":
            # the strip between z = 0 and eta, with the kinematics at z = 0
            strips.append(((top.x, 0.0, 2), per_metre))
            continue
        # Wheeler: (1 + eta/d) [column + strip of eta (1 - h/d) / (1 + eta/d) at the keel]
        keel = elements[stop - 1].bottom_depth
        if math.isinf(depth):
            strips.append(((top.x, keel, 2), per_metre))
            continue
        strips.append(((top.x, keel, 2), per_metre * (1.0 - keel / depth)))
        for index in range(first, stop):
            keys[index] = (elements[index].x, elements[index].depth, 1)
    return keys, strips


def _group_index(case: Case):
    keys, strips = _hull_keys(case)
    names = sorted(set(keys) | {key for key, _ in strips})
    return keys, strips, names, {key: i for i, key in enumerate(names)}


def hull_positions(case: Case) -> int:
    """The hull's element positions (x, depth; and the splash-zone strips): the groups of
    :func:`hull_groups`."""
    return len(_group_index(case)[2])


def gust_series(case: Case) -> int:
    """The wave-table series of the wind's gust (its rate the next): after the hull positions'."""
    return layout.W_FIRST_ELEMENT + 2 * hull_positions(case)


def _element_series(case: Case) -> int:
    groups = hull_positions(case) + has_wind(case)
    return layout.W_FIRST_ELEMENT + 2 * (groups + groups % 2)


def splash_series(case: Case) -> int:
    """The first of a random sea's splash-zone series in its wave table (layout.I_SPLASH_SERIES),
    0 where it has none."""
    return _element_series(case) if case.sea.is_random and splashing(case) else 0


def hull_series(case: Case) -> int:
    """Series of a random sea's wave table for the hull (layout.W_*): inertia force (with the slow
    drift where platform.drift is "newman") and its rate, velocity and acceleration at each hull
    position and, with wind, the gust and its rate, the positions padded to pairs; with
    ``platform.splash_zone`` each element's drag change with the elevation and its rate."""
    series = _element_series(case)
    if splash_series(case):
        series += series - layout.W_FIRST_ELEMENT
    return series


def wave_points(case: Case) -> int:
    """Tether points with wave kinematics from a random sea's table (0 unless tether.loading is
    "current+waves" in a random sea)."""
    if not case.sea.is_random:
        return 0
    return max(case.segments + 1 - first_wave_point(case), 0)


def wave_series(case: Case) -> int:
    """Series of a random sea's tables, for their memory: the hull's, and with tether.loading
    "current+waves" velocity and acceleration at each tether point above the wave cut-off."""
    return hull_series(case) + layout.NODE_SERIES * wave_points(case)


def point_depths(case: Case) -> np.ndarray:
    """Depth below still water (m) at which the flow of the tether points 0 (anchor) .. N (top)
    is taken: the tether hangs from the keel, so point j at height z_j = j L / N is at keel
    depth + L - z_j; the top point stands for the top half cell, which moves with the platform,
    and takes the flow at that cell's centre, dz / 4 below the keel (a current that stops at the
    keel, as the paper's, then leaves the tether alone)."""
    heights = np.linspace(0.0, case.tether.length, case.segments + 1)
    depths = case.platform.keel_depth + (case.tether.length - heights)
    depths[-1] = case.platform.keel_depth + case.node_spacing / 4.0
    return depths


# Frequencies on which a random sea's velocity spread over the depth is judged for the cut-off.
CUTOFF_FREQUENCIES = 256


def first_wave_point(case: Case) -> int:
    """The lowest tether point whose wave kinematics are evaluated: where the velocity amplitude
    (regular wave) or standard deviation (random sea, from the spectrum) has fallen to
    ``tether.wave_cutoff`` of its value at the top; N + 1 (none) without wave loads. Below it the
    velocity, and the acceleration, which decays faster still, are under that fraction of their
    top values."""
    nodes = case.segments
    if not case.tether.wave_loaded:
        return nodes + 1
    depths = point_depths(case)
    sea = case.sea
    if sea.is_random:
        from ..physics.sea import BAND, depth_attenuation, wave_numbers

        if sea.spectrum == "components":
            rows = np.array(sea.components)
            omega = 2 * math.pi / rows[:, 0]
            weight = (rows[:, 1] / 2) ** 2 * omega**2
        else:
            if sea.spectrum == "table":
                table = np.array(sea.spectrum_table)
                omega = np.linspace(table[0, 0], table[-1, 0], CUTOFF_FREQUENCIES)
            else:
                peak = 2 * math.pi / sea.peak_period
                omega = np.linspace(BAND[0] * peak, BAND[1] * peak, CUTOFF_FREQUENCIES)
            weight = sea.spectral_density(omega) * omega**2
        k = wave_numbers(omega, sea.water_depth)
        spread = np.sqrt(np.sum(weight[None, :] * depth_attenuation(k[None, :], depths[:, None], sea.water_depth) ** 2, axis=1))
    else:
        spread = np.abs(sea.depth_attenuation(depths)) * (sea.wave_height > 0)
    top = spread[-1]
    if not top > 0:
        return nodes + 1
    inside = np.nonzero(spread >= case.tether.wave_cutoff * top)[0]
    return int(max(1, inside[0]))


def pack(cases, models=("curved", "straight"), duration=270.0, history_interval=0.25, snapshot_times=(), dtype=np.float64) -> PackedBatch:
    """Validate a batch and lay it out as arrays, one row per (case, model)."""
    cases = check_cases(cases)
    models = check_models(models)
    duration, history_interval, snapshot_times = check_run_settings(duration, history_interval, snapshot_times)
    check_steps(cases, duration, history_interval)
    n_samples = count_samples(duration, history_interval)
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
    n_points = padded_points(max_nodes)
    steps_of = [_row_time_step(case, history_interval) for case in cases]
    constants = [_case_constants(case, dt, duration) for case, (dt, _) in zip(cases, steps_of)]
    max_elements = max(len(table) for _, table in constants)
    max_elements += max_elements % 2  # morison() takes elements in pairs
    row_float = np.zeros((n_rows, layout.N_ROW_FLOAT), dtype=dtype)
    row_int = np.zeros((n_rows, layout.N_ROW_INT), dtype=np.int32)
    splash = any(splashing(case) for case in cases)
    elements = np.zeros((n_rows, max_elements, layout.N_SPLASH_ELEMENT if splash else layout.N_ELEMENT), dtype=dtype)
    y = np.zeros((n_rows, n_points), dtype=dtype)
    v = np.zeros((n_rows, n_points), dtype=dtype)
    platform_state = np.zeros((n_rows, layout.N_PLATFORM), dtype=dtype)
    time_steps = np.zeros(len(cases))
    steps_per_sample = np.zeros(len(cases), dtype=np.int64)
    node_current = np.zeros((n_rows, n_points), dtype=dtype)
    node_wave = np.zeros((n_rows, n_points), dtype=dtype)
    first_points = [first_wave_point(case) for case in cases]
    current_at_points = [_point_current(case) for case in cases]
    wave_at_points = [_point_wave_amplitude(case, first) for case, first in zip(cases, first_points)]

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
            row_int[row] = (
                layout.MODEL_CODES[model],
                nodes,
                len(element_table),
                steps,
                int(case.sea.is_random),
                layout.LOADING_CODES[case.tether.loading],
                layout.TENSION_CODES[case.tether.tension_model],
                first_points[case_index],
                splash_series(case),
            )
            if case.tether.loaded:
                node_current[row, : nodes + 1] = current_at_points[case_index]
                node_wave[row, : nodes + 1] = wave_at_points[case_index]
            elements[row, : len(element_table), : element_table.shape[1]] = element_table
            surge = case.motion.mean_offset if model == "prescribed" else case.initial.surge
            shape, velocity = _initial_tether(case, heights, surge)
            y[row, : nodes + 1] = shape
            v[row, : nodes + 1] = velocity
            if model != "prescribed":
                platform_state[row, layout.P_SURGE] = surge
                platform_state[row, layout.P_VELOCITY] = case.initial.surge_velocity
    node_points = [wave_points(case) for case in cases]
    node_record = None
    if max(node_points) > 0:
        grid = max(case.sea.grid_points(duration) for case, points in zip(cases, node_points) if points)
        node_record = np.zeros((len(cases), grid, layout.NODE_SERIES, max(node_points)))
    def wave_table(index):
        return _wave_table(cases[index], duration, first_points[index], None if node_record is None else node_record[index])

    # Cases are synthesised on the threads the kernels may use (numpy and the FFTs release the
    # GIL); each case's table depends only on the case.
    threads = min(worker_threads(), sum(case.sea.is_random for case in cases))
    if threads > 1:
        with ThreadPoolExecutor(threads) as pool:
            waves = list(pool.map(wave_table, range(len(cases))))
    else:
        waves = [wave_table(index) for index in range(len(cases))]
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
        wave_tables=[table for table, _, _ in waves],
        elevation_tables=[elevation for _, elevation, _ in waves],
        drift_tables=[drift for _, _, drift in waves],
        node_record=node_record,
        node_current=node_current,
        node_wave=node_wave,
        loaded=any(case.tether.loaded for case in cases),
        setdown=any(case.tether.tension_model == "setdown" for case in cases),
        forced=bool(np.any(row_float[:, layout.F_STEADY_FORCE] != 0)),
        splash=splash,
    )


def _point_current(case: Case) -> np.ndarray:
    """The current at each tether point (zero without tether loads)."""
    if not case.tether.loaded:
        return np.zeros(case.segments + 1)
    return np.asarray(case.current_speed(point_depths(case)), dtype=float)


def _point_wave_amplitude(case: Case, first: int) -> np.ndarray:
    """The regular wave's velocity amplitude omega a f(d) at each tether point from ``first`` up
    (zero below it, and for random seas, whose kinematics come from the wave table)."""
    amplitude = np.zeros(case.segments + 1)
    sea = case.sea
    if case.tether.wave_loaded and not sea.is_random:
        amplitude[first:] = sea.angular_frequency * sea.amplitude * sea.depth_attenuation(point_depths(case)[first:])
    return amplitude


def check_cases(cases) -> tuple:
    if isinstance(cases, Case):
        cases = (cases,)
    if isinstance(cases, (str, bytes, dict)) or not hasattr(cases, "__iter__"):
        raise ParameterError("cases", cases, "a non-empty list of tlp_ti.Case")
    cases = tuple(cases)
    if not cases:
        raise ParameterError("cases", cases, "a non-empty list of tlp_ti.Case")
    for index, case in enumerate(cases):
        if not isinstance(case, Case):
            raise ParameterError(f"cases[{index}]", case, "a tlp_ti.Case")
    return cases


def hull_groups(case: Case) -> dict:
    """The hull's Morison elements grouped by position (x, depth): elements side by side feel the
    same current and wave, so their drag constants and inertia weights add up. ``stretch``: the
    drag constant's change per metre of elevation at x (kg/m^2, ``platform.splash_zone``; the
    splash-zone strips are groups of no drag or inertia of their own)."""
    rho = case.sea.water_density
    elements = case.platform.elements
    element_keys, strips, keys, index = _group_index(case)
    drag = np.zeros(len(keys))
    inertia = np.zeros(len(keys))
    for e, key in zip(elements, element_keys):
        i = index[key]
        drag[i] += 0.5 * rho * e.drag_coefficient * e.area
        inertia[i] += rho * e.inertia_coefficient * e.volume
    # the drag constant's change per metre of elevation at the group's x (platform.splash_zone)
    stretch = np.zeros(len(keys))
    for key, per_metre in strips:
        stretch[index[key]] += per_metre
    stretched = np.array([len(key) == 3 and key[2] == 1 for key in keys], dtype=bool)
    if stretched.any():
        stretch[stretched] = drag[stretched] / case.sea.water_depth
    x = np.array([k[0] for k in keys])
    depth = np.array([k[1] for k in keys])
    return {"x": x, "depth": depth, "drag": drag, "inertia": inertia, "current": case.current_speed(depth), "stretch": stretch}


def group_inertia_weights(case: Case, wave_number) -> np.ndarray:
    """The complex inertia weights of :func:`hull_groups`' positions at each wave number (groups,
    wave numbers), in the convention of :mod:`tlp_ti.physics.diffraction`: the columns' by
    ``platform.diffraction``."""
    elements = case.platform.elements
    element_keys, _, keys, index = _group_index(case)
    per_element = inertia_weights(elements, wave_number, case.sea.water_density, case.platform.diffraction)
    weights = np.zeros((len(keys), per_element.shape[1]), dtype=complex)
    for key, weight in zip(element_keys, per_element):
        weights[index[key]] += weight
    return weights


def _wave_table(case: Case, duration: float, first_point: int, node_record=None):
    """(wave table (layout.W_* series, grid points), elevation (value and rate, grid points), slow
    drift (force and rate, grid points, or None)) of a random sea, (None, None, None) for the
    regular wave; with wave loads on the tether also its
    points' kinematics from ``first_point`` up, written into ``node_record`` (grid points, K_*,
    points)."""
    if not case.sea.is_random:
        return None, None, None
    groups = hull_groups(case)
    synthesis = case.sea.synthesis(duration)
    n_grid = int(math.ceil(duration / synthesis.grid_step)) + 2
    weight = groups["inertia"]
    if case.platform.diffraction != "none":
        weight = group_inertia_weights(case, synthesis.wave_number)
    if case.platform.hydrodynamics == "potential-flow":
        from ..physics.potential_flow import excitation_series

        velocity, acceleration = synthesis.kinematics(groups["x"], groups["depth"], n_grid)
        platform = case.platform
        force, force_rate = excitation_series(platform.hydrodynamic_database, synthesis, n_grid, platform.mass, case.tether.straight_stiffness())
    else:
        (velocity, acceleration), (force, force_rate) = synthesis.kinematics(groups["x"], groups["depth"], n_grid, inertia_weight=weight)
    table = np.zeros((hull_series(case), n_grid))
    table[layout.W_INERTIA] = force
    table[layout.W_INERTIA_RATE] = force_rate
    table[layout.W_FIRST_ELEMENT : layout.W_FIRST_ELEMENT + 2 * len(groups["x"]) : 2] = velocity
    table[layout.W_FIRST_ELEMENT + 1 : layout.W_FIRST_ELEMENT + 2 * len(groups["x"]) : 2] = acceleration
    first = splash_series(case)
    if first:
        for x in np.unique(groups["x"][groups["stretch"] != 0]):
            elevation, rate = synthesis.elevation(n_grid, float(x))
            for group in np.nonzero((groups["x"] == x) & (groups["stretch"] != 0))[0]:
                table[first + 2 * group] = groups["stretch"][group] * elevation
                table[first + 2 * group + 1] = groups["stretch"][group] * rate
    drift_series = None
    if case.platform.drift == "newman":
        from ..physics.drift import newman_force

        drift_series = newman_force(synthesis, case.platform.drift_table, n_grid)
        table[layout.W_INERTIA] += drift_series[0]
        table[layout.W_INERTIA_RATE] += drift_series[1]
    if has_wind(case):
        from ..physics import wind

        gust, gust_rate = wind.gust_series(
            case.wind, case.platform.wind_height, synthesis.grid_step, synthesis.n_fft, n_grid, (case.sea.seed, case.sea.realization)
        )
        series = gust_series(case)
        table[series] = gust
        table[series + 1] = gust_rate
    if wave_points(case):
        depths = point_depths(case)[first_point:]
        velocity, acceleration = synthesis.kinematics(np.zeros(depths.size), depths, n_grid)
        # (points, grid) -> (grid, points): one grid point's values side by side
        node_record[:n_grid, layout.K_VELOCITY, : depths.size] = velocity.T
        node_record[:n_grid, layout.K_ACCELERATION, : depths.size] = acceleration.T
    return table, synthesis.elevation(n_grid), drift_series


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


def _case_constants(case: Case, dt: float, duration: float):
    """The per-row constants of one case (see layout.F_*) and its element table (layout.E_*)."""
    tether, sea, platform = case.tether, case.sea, case.platform
    rho = sea.water_density
    mass = tether.total_mass_per_length(rho)
    drag = tether.drag_constant(rho)
    dz = case.node_spacing
    groups = hull_groups(case)
    wind = wind_element(case)
    table = np.zeros((len(groups["x"]) + (wind is not None), layout.N_SPLASH_ELEMENT if splashing(case) else layout.N_ELEMENT))
    hull = slice(0, len(groups["x"]))
    table[hull, layout.E_DRAG] = groups["drag"]
    table[hull, layout.E_CURRENT] = groups["current"]
    if wind is not None:
        table[-1, layout.E_DRAG], table[-1, layout.E_CURRENT] = wind
    omega = k = 0.0
    inertia_cos = inertia_sin = 0.0
    if not sea.is_random:
        omega = sea.angular_frequency
        k = sea.wave_number
        velocity_amplitude = omega * sea.amplitude * sea.depth_attenuation(groups["depth"])
        table[hull, layout.E_WAVE_COS] = velocity_amplitude * np.cos(k * groups["x"])
        table[hull, layout.E_WAVE_SIN] = velocity_amplitude * np.sin(k * groups["x"])
        if splashing(case):
            # the elevation a cos(k x + phi) at the group's x, in the phase of its velocity
            table[hull, layout.E_SPLASH_COS] = groups["stretch"] * sea.amplitude * np.cos(k * groups["x"])
            table[hull, layout.E_SPLASH_SIN] = groups["stretch"] * sea.amplitude * np.sin(k * groups["x"])
        if platform.hydrodynamics == "potential-flow":
            from ..physics.potential_flow import equivalent_excitation

            # F = Re(a X e^{i phase}) with phase = k Y - omega t (the database's x = 0 is the platform's)
            excitation = equivalent_excitation(platform.hydrodynamic_database, omega, platform.mass, tether.straight_stiffness())
            inertia_cos = sea.amplitude * excitation.real
            inertia_sin = -sea.amplitude * excitation.imag
        elif platform.diffraction == "none":
            inertia_weight = groups["inertia"] * omega
            inertia_cos = np.sum(inertia_weight * table[hull, layout.E_WAVE_SIN])
            inertia_sin = np.sum(inertia_weight * table[hull, layout.E_WAVE_COS])
        else:
            # a weight C_M e^{i delta} turns each position's inertia force omega^2 a f sin(kx + phase)
            # into C_M omega^2 a f sin(kx + delta + phase), phase = k Y - omega t
            turned = group_inertia_weights(case, k)[:, 0] * np.exp(1j * k * groups["x"])
            inertia_cos = np.sum(omega * velocity_amplitude * turned.imag)
            inertia_sin = np.sum(omega * velocity_amplitude * turned.real)
    floats = np.zeros(layout.N_ROW_FLOAT)
    floats[layout.F_DT] = dt
    floats[layout.F_HALF_LAPLACIAN] = dt * tether.tension / (2.0 * mass * dz * dz)
    floats[layout.F_FOUR_B] = 2.0 * drag * dt / mass
    floats[layout.F_DZ] = dz
    floats[layout.F_MASS] = mass
    floats[layout.F_DRAG] = drag
    floats[layout.F_TENSION] = tether.tension
    floats[layout.F_COUNT] = tether.count
    floats[layout.F_LENGTH] = tether.length
    floats[layout.F_PLATFORM_MASS] = platform.mass + platform.added_mass(rho)
    floats[layout.F_TOP_MASS] = tether.count * mass * dz / 2.0
    floats[layout.F_TOP_DRAG] = tether.count * drag * dz / 2.0
    floats[layout.F_STRAIGHT_STIFFNESS] = tether.straight_stiffness()
    floats[layout.F_WAVE_NUMBER] = k if sea.kinematics_displaced else 0.0
    floats[layout.F_WAVE_FREQUENCY] = omega
    floats[layout.F_WAVE_RAMP] = sea.ramp_duration
    floats[layout.F_INERTIA_COS] = inertia_cos
    floats[layout.F_INERTIA_SIN] = inertia_sin
    floats[layout.F_MOTION_MEAN] = case.motion.mean_offset
    floats[layout.F_MOTION_AMPLITUDE] = case.motion.amplitude
    floats[layout.F_MOTION_FREQUENCY] = 2.0 * math.pi / case.motion.period
    floats[layout.F_MOTION_RAMP] = case.motion.ramp_duration
    floats[layout.F_DIVERGENCE_LIMIT] = 100.0 * tether.length
    floats[layout.F_TOP_STIFFNESS] = tether.count * tether.tension / dz
    floats[layout.F_WAVE_GRID_STEP] = sea.wave_grid_step
    fluid = tether.fluid_inertia_per_length(rho)
    floats[layout.F_FLUID_INERTIA] = fluid
    floats[layout.F_INERTIA_STEP] = dt / (2.0 * mass) * fluid
    floats[layout.F_TOP_FLUID_INERTIA] = tether.count * dz / 2.0 * fluid
    floats[layout.F_SETDOWN_STIFFNESS] = rho * GRAVITY * platform.waterplane_area / tether.count
    floats[layout.F_TENSION_LIMIT] = max(tether.tension, mass * dz * dz / (dt * dt))
    floats[layout.F_LAPLACIAN_PER_TENSION] = dt / (2.0 * mass * dz * dz)
    floats[layout.F_STEADY_FORCE] = steady_drift(case, duration)
    return floats, table


def steady_drift(case: Case, duration: float) -> float:
    """The wave drift force that the kernels add as a constant (N): a regular wave's a^2 D(omega)
    (its slow drift is nil), a random sea's mean sum a_j^2 D(omega_j) with platform.drift "mean";
    0 otherwise (a random sea's slow drift, mean included, is in its wave table)."""
    platform, sea = case.platform, case.sea
    if platform.drift == "none":
        return 0.0
    from ..physics import drift

    if not sea.is_random:
        return float(drift.regular_mean_drift(sea.amplitude, sea.angular_frequency, platform.drift_table))
    if platform.drift == "mean":
        return float(drift.mean_drift(sea.synthesis(duration), platform.drift_table))
    return 0.0


# Cases are run in sub-batches whose wave tables and kept outputs fit in this many bytes.
MEMORY_BUDGET = 768 * 2**20


def _bytes_per_case(case: Case, models, n_samples: int, duration: float, history: bool, n_decimated: int) -> int:
    total = 0
    if case.sea.is_random:
        series = wave_series(case)
        # the table, its FFT work arrays and the synthesis' complex spectra
        total += 4 * series * (int(math.ceil(duration / case.sea.wave_grid_step)) + 2) * 8
    if history:
        # the engine's samples and the Dataset built from them
        total += 3 * len(models) * n_samples * layout.N_OUTPUT * 8
    else:
        total += len(models) * n_decimated * 2 * 8
    return total


def cases_per_batch(cases, models, duration, history_interval, history=True, spectral_interval=1.0, memory_budget=MEMORY_BUDGET) -> int:
    """How many cases ``simulate`` runs together under ``memory_budget``."""
    n_samples = int(math.floor(duration / history_interval + 1e-9)) + 1
    n_decimated = n_samples // max(1, int(round(spectral_interval / history_interval))) + 1
    per_case = max(_bytes_per_case(c, models, n_samples, duration, history, n_decimated) for c in cases)
    return max(1, int(memory_budget // max(per_case, 1)))
