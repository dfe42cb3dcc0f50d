"""The scheme of :mod:`tlp_ti.kernels`, vectorised over rows with numpy.

A reference and a baseline: the same arithmetic as the Taichi kernels, array by array, so that
the two engines can be checked against each other and timed side by side. It needs every case
of the batch to have the same number of tether segments and of steps per output sample.
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import ParameterError
from ..physics.sea import hermite_weights
from . import layout
from .batch import RawResult


def _ramp(t, duration):
    with np.errstate(invalid="ignore", divide="ignore"):
        value = np.where(t < duration, 0.5 * (1.0 - np.cos(np.pi * t / np.where(duration > 0, duration, 1.0))), 1.0)
    value = np.where((duration > 0) & (t <= 0), 0.0, value)
    return np.where(duration > 0, value, 1.0)


def _prescribed_surge(f, t):
    return f[:, layout.F_MOTION_MEAN] + f[:, layout.F_MOTION_AMPLITUDE] * _ramp(t, f[:, layout.F_MOTION_RAMP]) * np.sin(
        f[:, layout.F_MOTION_FREQUENCY] * t
    )


def _morison(f, elements, t, surge, velocity, waves=None, splash=None):
    """As kernels.hull.morison; ``waves`` = (tables (row, series, point), tabled rows mask) for random seas;
    ``splash`` = (each element's index among the tables' value series, whether it has one) with
    platform.splash_zone in a random sea."""
    wave_ramp = _ramp(t, f[:, layout.F_WAVE_RAMP])
    phase = f[:, layout.F_WAVE_NUMBER] * surge - f[:, layout.F_WAVE_FREQUENCY] * t
    cos_phase = wave_ramp * np.cos(phase)
    sin_phase = wave_ramp * np.sin(phase)
    inertia = f[:, layout.F_INERTIA_COS] * cos_phase + f[:, layout.F_INERTIA_SIN] * sin_phase
    wave = elements[:, :, layout.E_WAVE_COS] * cos_phase[:, None] - elements[:, :, layout.E_WAVE_SIN] * sin_phase[:, None]
    if waves is not None:
        tables, tabled = waves
        step = f[:, layout.F_WAVE_GRID_STEP]
        position = np.broadcast_to(t / step, step.shape)
        point = np.floor(position).astype(np.int64)
        h00, h10, h01, h11 = (weight * wave_ramp for weight in hermite_weights(position - point, step))
        rows = np.arange(tables.shape[0])
        now, later = tables[rows, :, point], tables[rows, :, point + 1]
        value = h00[:, None] * now[:, 0::2] + h10[:, None] * now[:, 1::2] + h01[:, None] * later[:, 0::2] + h11[:, None] * later[:, 1::2]
        inertia = np.where(tabled, value[:, layout.W_INERTIA // 2], inertia)
        n_elements = elements.shape[1]
        wave = np.where(tabled[:, None], value[:, 1 : 1 + n_elements], wave)
    inertia = inertia + wave_ramp * f[:, layout.F_STEADY_FORCE]
    relative = elements[:, :, layout.E_CURRENT] + wave - velocity[:, None]
    drag_constant = elements[:, :, layout.E_DRAG]
    if elements.shape[2] > layout.N_ELEMENT:
        stretch = elements[:, :, layout.E_SPLASH_COS] * cos_phase[:, None] - elements[:, :, layout.E_SPLASH_SIN] * sin_phase[:, None]
        if waves is not None:
            index, has_series = splash
            tabled_stretch = np.where(has_series, np.take_along_axis(value, index, axis=1), 0.0)
            stretch = np.where(tabled[:, None], tabled_stretch, stretch)
        drag_constant = drag_constant + stretch
    magnitude = drag_constant * np.abs(relative)
    return inertia, np.sum(magnitude * relative, axis=1), -2.0 * np.sum(magnitude, axis=1)


def run_numpy(packed, progress=None):
    start_time = time.perf_counter()
    if packed.loaded or packed.setdown:
        raise ParameterError(
            "engine",
            "numpy",
            "used only with tether.loading 'none' and tether.tension_model 'constant' (the paper's model); use engine 'taichi'",
        )
    f = packed.row_float.astype(np.float64)
    ints = packed.row_int
    nodes_all = np.unique(ints[:, layout.I_NODES])
    steps_all = np.unique(ints[:, layout.I_STEPS_PER_SAMPLE])
    if nodes_all.size != 1 or steps_all.size != 1:
        raise ParameterError(
            "engine",
            "numpy",
            "used only for batches whose cases share solver.nodes and the steps per output sample",
        )
    nodes = int(nodes_all[0])
    steps_per_sample = int(steps_all[0])
    model = ints[:, layout.I_MODEL]
    curved = model == layout.CURVED
    straight = model == layout.STRAIGHT
    prescribed = model == layout.PRESCRIBED
    tethered = ~straight
    # Element tables are zero-padded: a zero drag constant contributes nothing.
    elements = packed.elements.astype(np.float64)
    waves = None
    if any(table is not None for table in packed.wave_tables):
        n_models = len(packed.models)
        series = max(table.shape[0] for table in packed.wave_tables if table is not None)
        points = max(table.shape[1] for table in packed.wave_tables if table is not None)
        tables = np.zeros((f.shape[0], series, points))
        for case_index, table in enumerate(packed.wave_tables):
            if table is not None:
                tables[case_index * n_models : (case_index + 1) * n_models, : table.shape[0], : table.shape[1]] = table
        waves = (tables, ints[:, layout.I_WAVE_TABLE] != 0)
    splash = None
    if waves is not None and elements.shape[2] > layout.N_ELEMENT:
        # element e's s eta is series I_SPLASH_SERIES + 2 e, value I_SPLASH_SERIES / 2 + e; only
        # the row's own pairs have one
        element = np.arange(elements.shape[1])[None, :]
        first = ints[:, layout.I_SPLASH_SERIES][:, None]
        pairs = (ints[:, layout.I_ELEMENTS][:, None] + 1) // 2
        has_series = (first > 0) & (element < 2 * pairs)
        index = np.where(has_series, first // 2 + element, 0)
        splash = (index, has_series)

    dt = f[:, layout.F_DT]
    dz = f[:, layout.F_DZ]
    mass = f[:, layout.F_MASS]
    drag = f[:, layout.F_DRAG]
    tension = f[:, layout.F_TENSION]
    count = f[:, layout.F_COUNT]
    length = f[:, layout.F_LENGTH]
    platform_mass = f[:, layout.F_PLATFORM_MASS]
    top_mass = f[:, layout.F_TOP_MASS]
    top_drag = f[:, layout.F_TOP_DRAG]
    stiffness = f[:, layout.F_STRAIGHT_STIFFNESS]
    dynamic_mass = platform_mass + np.where(curved, top_mass, 0.0)

    # Tether state only for the rows that have a tether.
    rows_t = np.nonzero(tethered)[0]
    y = packed.y[rows_t, : nodes + 1].astype(np.float64)
    v = packed.v[rows_t, : nodes + 1].astype(np.float64)
    dt_t = dt[rows_t, None]
    half_laplacian = f[rows_t, layout.F_HALF_LAPLACIAN][:, None]
    four_b = f[rows_t, layout.F_FOUR_B][:, None]

    # Staggered start, as kernels.step.initialise.
    surge = packed.platform_state[:, layout.P_SURGE].astype(np.float64).copy()
    velocity = packed.platform_state[:, layout.P_VELOCITY].astype(np.float64).copy()
    zero = np.zeros_like(dt)
    surge = np.where(prescribed, _prescribed_surge(f, zero), surge)
    before = _prescribed_surge(f, -dt)
    velocity_half_prescribed = (surge - before) / dt
    velocity_previous_prescribed = (before - _prescribed_surge(f, -2.0 * dt)) / dt
    y[:, nodes] = surge[rows_t]
    curvature = (y[:, :-2] - 2.0 * y[:, 1:-1] + y[:, 2:]) / (dz[rows_t, None] ** 2)
    acceleration = (tension[rows_t, None] * curvature - drag[rows_t, None] * np.abs(v[:, 1:-1]) * v[:, 1:-1]) / mass[
        rows_t, None
    ]
    v[:, 1:-1] -= 0.5 * dt_t * acceleration
    inertia, platform_drag, _ = _morison(f, elements, zero, surge, velocity, waves, splash)
    below = np.zeros_like(surge)
    below[rows_t] = y[:, nodes - 1]
    force = (
        inertia
        + platform_drag
        - np.where(curved, count * tension * (surge - below) / dz + top_drag * np.abs(velocity) * velocity, 0.0)
        - np.where(straight, stiffness * surge, 0.0)
    )
    acceleration = force / dynamic_mass
    velocity_half = np.where(prescribed, velocity_half_prescribed, velocity - 0.5 * dt * acceleration)
    velocity_previous = np.where(prescribed, velocity_previous_prescribed, velocity - 1.5 * dt * acceleration)

    n_rows = f.shape[0]
    samples = np.full((n_rows, packed.n_samples, layout.N_OUTPUT), np.nan)
    snapshots = np.full((n_rows, len(packed.snapshot_samples), packed.y.shape[1]), np.nan)
    status = np.zeros(n_rows, dtype=np.int32)
    heights_fraction = np.arange(nodes + 1) / nodes

    with np.errstate(all="ignore"):
        for sample in range(packed.n_samples):
            steps = 1 if sample == 0 else steps_per_sample
            first_step = 0 if sample == 0 else (sample - 1) * steps_per_sample + 1
            for step_in_block in range(steps):
                n = first_step + step_in_block
                t = n * dt
                recording = step_in_block == steps - 1
                left = y[:, :-2]
                centre = y[:, 1:-1]
                rhs = v[:, 1:-1] + half_laplacian * (left - 2.0 * centre + y[:, 2:])
                mid = 2.0 * rhs / (1.0 + np.sqrt(1.0 + four_b * np.abs(rhs)))
                below = np.zeros(n_rows)
                below[rows_t] = y[:, nodes - 1]
                if recording:
                    kinetic = np.zeros(n_rows)
                    potential = np.zeros(n_rows)
                    kinetic[rows_t] = np.sum(mid * mid, axis=1)
                    potential[rows_t] = np.sum(np.diff(y, axis=1) ** 2, axis=1)
                    slot = packed.snapshot_slot[sample]
                    if slot >= 0:
                        snapshots[rows_t, slot, : nodes + 1] = y
                new_tether_velocity = 2.0 * mid - v[:, 1:-1]
                v[:, 1:-1] = new_tether_velocity
                y[:, 1:-1] = centre + dt_t * new_tether_velocity

                guess = 1.5 * velocity_half - 0.5 * velocity_previous
                inertia, platform_drag, drag_slope = _morison(f, elements, t, surge, guess, waves, splash)
                top = top_drag * np.abs(guess)
                known = (
                    inertia
                    + platform_drag
                    - drag_slope * guess
                    - np.where(curved, count * tension * (surge - below) / dz - top * guess, 0.0)
                    - np.where(straight, stiffness * surge, 0.0)
                )
                implicit = 2.0 * dynamic_mass / dt - drag_slope + np.where(curved, 2.0 * top, 0.0)
                mid_velocity = (2.0 * dynamic_mass / dt * velocity_half + known) / implicit
                new_velocity = 2.0 * mid_velocity - velocity_half
                new_surge = surge + dt * new_velocity
                hydrodynamic = inertia + platform_drag + drag_slope * (mid_velocity - guess)
                prescribed_surge = _prescribed_surge(f, t + dt)
                new_surge = np.where(prescribed, prescribed_surge, new_surge)
                new_velocity = np.where(prescribed, (prescribed_surge - surge) / dt, new_velocity)
                mid_velocity = np.where(prescribed, 0.5 * (new_velocity + velocity_half), mid_velocity)
                hydrodynamic = np.where(prescribed, np.nan, hydrodynamic)
                if recording:
                    acceleration = (new_velocity - velocity_half) / dt
                    tether_slope = (surge - below) / dz + 0.5 * dz / tension * (
                        mass * acceleration + drag * np.abs(mid_velocity) * mid_velocity
                    )
                    slope = np.where(straight, surge / length, tether_slope)
                    tether_energy = 0.5 * top_mass * mid_velocity**2 + count * (
                        0.5 * mass * dz * kinetic + 0.5 * tension / dz * potential
                    )
                    energy = np.where(
                        straight,
                        0.5 * platform_mass * mid_velocity**2 + 0.5 * stiffness * surge**2,
                        tether_energy + np.where(curved, 0.5 * platform_mass * mid_velocity**2, 0.0),
                    )
                    slot = packed.snapshot_slot[sample]
                    if slot >= 0:
                        straight_rows = np.nonzero(straight)[0]
                        snapshots[straight_rows, slot, : nodes + 1] = surge[straight_rows, None] * heights_fraction
                        snapshots[:, slot, nodes] = surge
                        snapshots[:, slot, 0] = 0.0
                    good = (
                        (status == 0)
                        & (np.abs(surge) < f[:, layout.F_DIVERGENCE_LIMIT])
                        & (np.abs(slope) < layout.SLOPE_DIVERGENCE_LIMIT)
                    )
                    status[(status == 0) & ~good] = 1
                    for column, values in (
                        (layout.O_SURGE, surge),
                        (layout.O_TOP_SLOPE, slope),
                        (layout.O_HYDRODYNAMIC_FORCE, hydrodynamic),
                        (layout.O_ENERGY, energy),
                        (layout.O_SURGE_VELOCITY, mid_velocity),
                        (layout.O_TENSION, tension),
                    ):
                        samples[:, sample, column] = np.where(good, values, np.nan)
                velocity_previous = velocity_half
                velocity_half = new_velocity
                surge = new_surge
                y[:, nodes] = surge[rows_t]
            if progress is not None:
                progress(sample + 1, packed.n_samples)
    return RawResult(
        packed=packed,
        samples=samples,
        snapshots=snapshots,
        status=status,
        engine="numpy",
        arch="cpu",
        wall_seconds=time.perf_counter() - start_time,
    )
