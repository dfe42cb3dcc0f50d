"""The step of one row and the launches that run many of them: ``initialise`` (the staggered
start) and ``advance`` (rows in parallel, their time steps serially)."""

import taichi as ti

from ..layout import (
    CURVED,
    F_COUNT,
    F_DIVERGENCE_LIMIT,
    F_DRAG,
    F_DT,
    F_DZ,
    F_FLUID_INERTIA,
    F_FOUR_B,
    F_INERTIA_STEP,
    F_LENGTH,
    F_MASS,
    F_PLATFORM_MASS,
    F_TENSION_LIMIT,
    F_TOP_DRAG,
    F_TOP_FLUID_INERTIA,
    F_TOP_MASS,
    I_LOADING,
    I_MODEL,
    I_NODES,
    I_STEPS_PER_SAMPLE,
    LOAD_NONE,
    N_OUTPUT,
    N_ROW_FLOAT,
    N_ROW_INT,
    O_ENERGY,
    O_HYDRODYNAMIC_FORCE,
    O_SURGE,
    O_SURGE_VELOCITY,
    O_TENSION,
    O_TOP_SLOPE,
    PRESCRIBED,
    P_PREVIOUS_VELOCITY,
    P_SURGE,
    P_VELOCITY,
    SLOPE_DIVERGENCE_LIMIT,
    STRAIGHT,
)
from .settings import LaunchConfig, MID_VELOCITIES, PASS_STAGES, SHAPE_EVEN, SHAPE_ODD
from .waves import (
    PHASE_ANEW,
    PHASE_KEEP,
    PHASE_ROTATE,
    next_wave_phase,
    row_wave_phase,
    wave_phase,
)
from .tether import (
    loaded_top_slope,
    pass_end,
    speed_sum,
    stage_point,
    store_snapshot,
    store_top,
    stretch_levels,
    sweep_levels,
    tension_state,
    top_slope,
)
from .tether_loads import flow_context, loaded_sweep, no_flow, point_flow, straight_load
from .hull import (
    morison,
    platform_advance,
    platform_forces,
    platform_step,
    prescribed_surge,
)
from .cycles import track_turning_point


@ti.func
def row_parameters(row_float: ti.template(), row_int: ti.template(), row):
    """A row's constants and codes as local vectors, loaded once per row: the fields may alias
    the ones the steps write, so LLVM could not keep their loads out of the step loop."""
    constants = ti.Vector([row_float[row, column] for column in ti.static(range(N_ROW_FLOAT))])
    codes = ti.Vector([row_int[row, column] for column in ti.static(range(N_ROW_INT))])
    return constants, codes


@ti.kernel
def initialise(
    row_float: ti.template(),
    row_int: ti.template(),
    elements: ti.template(),
    tether: ti.template(),
    v: ti.template(),
    platform_state: ti.template(),
    wave: ti.template(),
    wave_origin: ti.template(),
    node_current: ti.template(),
    node_wave: ti.template(),
    node_table: ti.template(),
    n_rows: ti.i32,
    loaded: ti.template(),
    setdown: ti.template(),
    forced: ti.template(),
    splash: ti.template(),
):
    """Turn the state at t = 0 (y, v and Y, Y' synchronous) into the staggered start
    v^{-1/2} = v^0 - dt/2 a^0 (V^{-3/2} likewise), so that the scheme starts at second order."""
    ti.loop_config(block_dim=LaunchConfig.block_dim)
    for row in range(row_float.shape[0]):
        if row >= n_rows:
            continue
        constants, codes = row_parameters(row_float, row_int, row)
        model = codes[I_MODEL]
        nodes = codes[I_NODES]
        dt = constants[F_DT]
        dz = constants[F_DZ]
        mass = constants[F_MASS]
        drag = constants[F_DRAG]
        if model == PRESCRIBED:
            surge = prescribed_surge(constants, 0.0)
            before = prescribed_surge(constants, -dt)
            platform_state[row, P_SURGE] = surge
            platform_state[row, P_VELOCITY] = (surge - before) / dt
            platform_state[row, P_PREVIOUS_VELOCITY] = (before - prescribed_surge(constants, -2.0 * dt)) / dt
            tether[SHAPE_EVEN][row, nodes] = surge
        surge = platform_state[row, P_SURGE]
        tension, unused_laplacian, unused_top_stiffness, straight_stiffness = tension_state(constants, codes, surge, setdown)
        cos_phase, sin_phase = wave_phase(constants, 0.0, surge)
        point, h00, h10, h01, h11, d00, d10, d01, d11, cw, sw = no_flow()
        is_loaded = 0
        if ti.static(loaded):
            if codes[I_LOADING] != LOAD_NONE:
                is_loaded = 1
                point, h00, h10, h01, h11, d00, d10, d01, d11, cw, sw = flow_context(constants, codes, wave_origin, row, 0.0, cos_phase, sin_phase)
        if model != STRAIGHT:
            for j in range(1, nodes):
                curvature = (tether[SHAPE_EVEN][row, j - 1] - 2.0 * tether[SHAPE_EVEN][row, j] + tether[SHAPE_EVEN][row, j + 1]) / (dz * dz)
                velocity = v[row, j]
                load = -drag * ti.abs(velocity) * velocity
                if ti.static(loaded):
                    if is_loaded != 0:
                        shift, wave_acceleration = point_flow(codes, node_current, node_wave, node_table, row, j, point, h00, h10, h01, h11, d00, d10, d01, d11, cw, sw)
                        load = drag * ti.abs(shift - velocity) * (shift - velocity) + constants[F_FLUID_INERTIA] * wave_acceleration
                acceleration = (tension * curvature + load) / mass
                v[row, j] = velocity - 0.5 * dt * acceleration
        if model != PRESCRIBED:
            velocity = platform_state[row, P_VELOCITY]
            inertia, platform_drag, unused_slope = morison(
                constants, codes, elements, wave, wave_origin, row, 0.0, cos_phase, sin_phase, velocity, forced, splash
            )
            force = inertia + platform_drag
            dynamic_mass = constants[F_PLATFORM_MASS]
            if model == CURVED:
                force -= constants[F_COUNT] * tension * (surge - tether[SHAPE_EVEN][row, nodes - 1]) / dz
                if is_loaded != 0:
                    top_shift, top_acceleration = point_flow(codes, node_current, node_wave, node_table, row, nodes, point, h00, h10, h01, h11, d00, d10, d01, d11, cw, sw)
                    relative = top_shift - velocity
                    force += constants[F_TOP_DRAG] * ti.abs(relative) * relative + constants[F_TOP_FLUID_INERTIA] * top_acceleration
                else:
                    force -= constants[F_TOP_DRAG] * ti.abs(velocity) * velocity
                dynamic_mass += constants[F_TOP_MASS]
            else:
                force -= straight_stiffness * surge
                if is_loaded != 0:
                    force += constants[F_COUNT] / constants[F_LENGTH] * straight_load(
                        constants, codes, node_current, node_wave, node_table, row, nodes, point, h00, h10, h01, h11, d00, d10, d01, d11, cw, sw
                    )
            acceleration = force / dynamic_mass
            platform_state[row, P_VELOCITY] = velocity - 0.5 * dt * acceleration
            platform_state[row, P_PREVIOUS_VELOCITY] = velocity - 1.5 * dt * acceleration


@ti.func
def step_row(
    constants: ti.template(), codes: ti.template(), elements: ti.template(), tether: ti.template(), v: ti.template(), snapshots: ti.template(),
    wave: ti.template(), wave_origin: ti.template(), node_current: ti.template(), node_wave: ti.template(), node_table: ti.template(),
    row, model, nodes, level, t, cos_phase, sin_phase, surge, velocity_half, velocity_previous, dynamic_mass, slot, next_phase,
    diagnostics: ti.template(), loaded: ti.template(), setdown: ti.template(), forced: ti.template(), splash: ti.template(),
):
    """One time step of a row from time t: the platform and the tether (unless straight), and the
    wave phase of the next step (``next_phase``). Returns the new platform state, the top slope at
    t, what the recording step stores and the next step's wave phase."""
    dt = constants[F_DT]
    four_b = constants[F_FOUR_B]
    tension, half_laplacian, top_stiffness, straight_stiffness = tension_state(constants, codes, surge, setdown)
    point, h00, h10, h01, h11, d00, d10, d01, d11, cw, sw = no_flow()
    top_shift = 0.0
    top_acceleration = 0.0
    is_loaded = 0
    if ti.static(loaded):
        if codes[I_LOADING] != LOAD_NONE:
            is_loaded = 1
            point, h00, h10, h01, h11, d00, d10, d01, d11, cw, sw = flow_context(constants, codes, wave_origin, row, t, cos_phase, sin_phase)
            top_shift, top_acceleration = point_flow(codes, node_current, node_wave, node_table, row, nodes, point, h00, h10, h01, h11, d00, d10, d01, d11, cw, sw)
    below_top = ti.select((level & 1) == 0, tether[SHAPE_EVEN][row, nodes - 1], tether[SHAPE_ODD][row, nodes - 1])
    kinetic = 0.0
    potential = 0.0
    end = pass_end(nodes)
    new_surge = 0.0
    new_velocity = 0.0
    mid_velocity = 0.0
    hydrodynamic_force = 0.0
    load_moment = 0.0
    new_cos = cos_phase
    new_sin = sin_phase
    if is_loaded == 0:
        # The platform's step is a chain of dependent operations (wave phase -> Morison force ->
        # new state -> next phase) and the tether pass is bound by the divide/square-root unit;
        # neither reads what the other writes within the step. The pass is therefore cut into
        # four pieces with one link of the chain (and, in recording steps, a piece of each energy
        # sum, in order) after each, so that the core works on both at once: a curved row-step in
        # a regular wave takes 0.93-0.95 of the time of one with the whole platform step in one
        # place (side by side in one process; benchmarks/RESULTS.md).
        has_pass = model != STRAIGHT
        first_stage = stage_point(end, PASS_STAGES[0])
        second_stage = stage_point(end, PASS_STAGES[1])
        third_stage = stage_point(end, PASS_STAGES[2])
        if ti.static(diagnostics):
            if has_pass:
                if (level & 1) == 0:
                    store_snapshot(tether[SHAPE_EVEN], snapshots, row, nodes, slot)
                else:
                    store_snapshot(tether[SHAPE_ODD], snapshots, row, nodes, slot)
        if has_pass:
            sweep_levels(tether, v, row, 1, first_stage, level, half_laplacian, four_b, dt, diagnostics)
            if ti.static(diagnostics):
                potential = stretch_levels(tether, row, 1, first_stage, level, potential)
        guess, inertia, platform_drag, drag_slope = platform_forces(constants, codes, elements, wave, wave_origin, row, model, t, cos_phase, sin_phase, velocity_half, velocity_previous, forced, splash)
        if has_pass:
            sweep_levels(tether, v, row, first_stage, second_stage, level, half_laplacian, four_b, dt, diagnostics)
            if ti.static(diagnostics):
                potential = stretch_levels(tether, row, first_stage, second_stage, level, potential)
                kinetic = speed_sum(tether[MID_VELOCITIES], row, 1, ti.min(first_stage, nodes), kinetic)
        new_surge, new_velocity, mid_velocity, hydrodynamic_force, load_moment = platform_advance(
            constants, codes, row, model, t, surge, velocity_half, below_top, dynamic_mass, top_stiffness, straight_stiffness,
            loaded, node_current, node_wave, node_table, point, h00, h10, h01, h11, d00, d10, d01, d11, cw, sw, top_shift, top_acceleration,
            guess, inertia, platform_drag, drag_slope,
        )
        if has_pass:
            sweep_levels(tether, v, row, second_stage, third_stage, level, half_laplacian, four_b, dt, diagnostics)
            if ti.static(diagnostics):
                potential = stretch_levels(tether, row, second_stage, third_stage, level, potential)
                kinetic = speed_sum(tether[MID_VELOCITIES], row, ti.min(first_stage, nodes), ti.min(second_stage, nodes), kinetic)
        new_cos, new_sin = next_wave_phase(constants, codes, next_phase, level, t, cos_phase, sin_phase, surge, new_surge)
        if has_pass:
            sweep_levels(tether, v, row, third_stage, end, level, half_laplacian, four_b, dt, diagnostics)
            if ti.static(diagnostics):
                potential = stretch_levels(tether, row, third_stage, nodes + 1, level, potential)
                kinetic = speed_sum(tether[MID_VELOCITIES], row, ti.min(second_stage, nodes), nodes, kinetic)
    else:
        if ti.static(loaded):
            new_surge, new_velocity, mid_velocity, hydrodynamic_force, load_moment = platform_step(
                constants, codes, elements, wave, wave_origin, row, model, t, cos_phase, sin_phase, surge, velocity_half, velocity_previous, below_top, dynamic_mass,
                top_stiffness, straight_stiffness, loaded, node_current, node_wave, node_table, point, h00, h10, h01, h11, d00, d10, d01, d11, cw, sw, top_shift, top_acceleration, forced, splash,
            )
            if model != STRAIGHT:
                if (level & 1) == 0:
                    kinetic, potential = loaded_sweep(
                        codes, tether[SHAPE_EVEN], tether[SHAPE_ODD], v, tether[MID_VELOCITIES], snapshots, node_current, node_wave, node_table, row, nodes, half_laplacian, four_b, constants[F_INERTIA_STEP], dt, slot,
                        point, h00, h10, h01, h11, d00, d10, d01, d11, cw, sw, diagnostics,
                    )
                else:
                    kinetic, potential = loaded_sweep(
                        codes, tether[SHAPE_ODD], tether[SHAPE_EVEN], v, tether[MID_VELOCITIES], snapshots, node_current, node_wave, node_table, row, nodes, half_laplacian, four_b, constants[F_INERTIA_STEP], dt, slot,
                        point, h00, h10, h01, h11, d00, d10, d01, d11, cw, sw, diagnostics,
                    )
            new_cos, new_sin = next_wave_phase(constants, codes, next_phase, level, t, cos_phase, sin_phase, surge, new_surge)
    acceleration = (new_velocity - velocity_half) / dt
    slope = 0.0
    if is_loaded != 0:
        slope = loaded_top_slope(constants, model, surge, below_top, tension, acceleration, mid_velocity, top_shift, top_acceleration, load_moment)
    else:
        slope = top_slope(
            model, surge, below_top, constants[F_LENGTH], constants[F_DZ], tension, constants[F_MASS], constants[F_DRAG], acceleration, mid_velocity
        )
    return new_surge, new_velocity, mid_velocity, hydrodynamic_force, slope, below_top, kinetic, potential, tension, straight_stiffness, new_cos, new_sin


@ti.kernel
def advance(
    row_float: ti.template(),
    row_int: ti.template(),
    elements: ti.template(),
    tether: ti.template(),
    v: ti.template(),
    platform_state: ti.template(),
    wave: ti.template(),
    wave_origin: ti.template(),
    node_current: ti.template(),
    node_wave: ti.template(),
    node_table: ti.template(),
    status: ti.template(),
    samples: ti.template(),
    snapshots: ti.template(),
    n_rows: ti.i32,
    first_sample: ti.i32,
    stop_sample: ti.i32,
    last_snapshot_slot: ti.i32,
    cycles: ti.template(),
    reversals: ti.template(),
    reversal_count: ti.template(),
    cycle_value: ti.template(),
    cycle_direction: ti.template(),
    cycle_first_sample: ti.i32,
    gate: float,
    loaded: ti.template(),
    setdown: ti.template(),
    forced: ti.template(),
    splash: ti.template(),
):
    """Advance rows 0..n_rows-1 from sample ``first_sample`` to just past ``stop_sample - 1``,
    storing the tether shapes of the last sample in snapshot ``last_snapshot_slot`` (-1: none).

    Sample s is recorded during the step that starts at t = s k dt (k steps per sample), because
    the top slope at time n needs the platform acceleration, known only once that step is taken.

    ``cycles`` (compile-time): the top slope of every step from sample ``cycle_first_sample`` on
    also goes to the row's turning-point tracker, whose turning points fill ``reversals``
    (emptied by :func:`count_cycles` after each launch); off, none of it is compiled.
    ``loaded``, ``setdown``, ``forced``, ``splash`` (compile-time): some rows of the batch have
    tether loads, the set-down, a steady force on the platform or drag in the splash zone; off,
    the paper's model alone is compiled.
    """
    ti.loop_config(block_dim=LaunchConfig.block_dim)
    # The loop runs over the fields' fixed capacity: with a compile-time bound LLVM knows the
    # rows of y and v never overlap, and vectorises the tether passes.
    for row in range(row_float.shape[0]):
        # The row's steps write samples first_sample .. recorded - 1; the rest of the launch's
        # samples (a row that had diverged, or diverges now) are NaN, written below.
        recorded = first_sample
        if row < n_rows and status[row] == 0:
            constants, codes = row_parameters(row_float, row_int, row)
            model = codes[I_MODEL]
            nodes = codes[I_NODES]
            steps_per_sample = codes[I_STEPS_PER_SAMPLE]
            dt = constants[F_DT]
            dz = constants[F_DZ]
            mass = constants[F_MASS]
            count = constants[F_COUNT]
            platform_mass = constants[F_PLATFORM_MASS]
            top_mass = constants[F_TOP_MASS]
            divergence_limit = constants[F_DIVERGENCE_LIMIT]
            tension_limit = constants[F_TENSION_LIMIT]
            dynamic_mass = platform_mass
            if model == CURVED:
                dynamic_mass += top_mass
            surge = platform_state[row, P_SURGE]
            velocity_half = platform_state[row, P_VELOCITY]
            velocity_previous = platform_state[row, P_PREVIOUS_VELOCITY]
            # The wave phase of the next step, evaluated here and then carried by rotation.
            next_step = 0
            if first_sample > 0:
                next_step = (first_sample - 1) * steps_per_sample + 1
            cos_phase, sin_phase = row_wave_phase(constants, codes, next_step * dt, surge)
            direction = 0
            candidate = 0.0
            n_reversals = 0
            if ti.static(cycles):
                direction = cycle_direction[row]
                candidate = cycle_value[row]
                n_reversals = reversal_count[row]
            for sample in range(first_sample, stop_sample):
                # Plain steps: the k - 1 steps between two recorded samples (none before sample 0).
                first_plain = (sample - 1) * steps_per_sample + 1
                plain_steps = steps_per_sample - 1
                if sample == 0:
                    plain_steps = 0
                for step_in_block in range(plain_steps):
                    level = first_plain + step_in_block
                    t = level * dt
                    new_surge, new_velocity, plain_mid, unused_force, plain_slope, unused_below, unused_kinetic, unused_potential, unused_tension, unused_stiffness, cos_next, sin_next = step_row(
                        constants, codes, elements, tether, v, snapshots, wave, wave_origin, node_current, node_wave, node_table,
                        row, model, nodes, level, t, cos_phase, sin_phase, surge, velocity_half, velocity_previous, dynamic_mass, -1, PHASE_ROTATE,
                        False, loaded, setdown, forced, splash,
                    )
                    if ti.static(cycles):
                        if sample > cycle_first_sample:
                            tracked = track_turning_point(reversals, row, plain_slope, gate, direction, candidate, n_reversals)
                            direction = ti.cast(tracked[0], ti.i32)
                            candidate = tracked[1]
                            n_reversals = ti.cast(tracked[2], ti.i32)
                    cos_phase = cos_next
                    sin_phase = sin_next
                    velocity_previous = velocity_half
                    velocity_half = new_velocity
                    surge = new_surge
                    store_top(tether, row, nodes, level + 1, surge)
                # The recording step, starting at t = sample * k * dt, with the wave phase evaluated
                # anew. It evaluates the next plain step's phase anew too, exactly as a launch that
                # starts at the next sample does: results do not depend on where a run is cut into
                # launches.
                level = sample * steps_per_sample
                t = level * dt
                cos_phase, sin_phase = row_wave_phase(constants, codes, t, surge)
                slot = -1
                if sample == stop_sample - 1:
                    slot = last_snapshot_slot
                next_phase = PHASE_KEEP
                if steps_per_sample > 1:
                    next_phase = PHASE_ANEW
                new_surge, new_velocity, mid_velocity, hydrodynamic_force, slope, below_top, kinetic, potential, tension, stiffness, cos_next, sin_next = step_row(
                    constants, codes, elements, tether, v, snapshots, wave, wave_origin, node_current, node_wave, node_table,
                    row, model, nodes, level, t, cos_phase, sin_phase, surge, velocity_half, velocity_previous, dynamic_mass, slot, next_phase,
                    True, loaded, setdown, forced, splash,
                )
                cos_phase = cos_next
                sin_phase = sin_next
                energy = 0.5 * platform_mass * mid_velocity * mid_velocity + 0.5 * stiffness * surge * surge
                if model != STRAIGHT:
                    energy = 0.5 * top_mass * mid_velocity * mid_velocity + count * (
                        0.5 * mass * dz * kinetic + 0.5 * tension / dz * potential
                    )
                    if model == CURVED:
                        energy += 0.5 * platform_mass * mid_velocity * mid_velocity
                if slot >= 0:
                    snapshots[row, slot, 0] = 0.0
                    snapshots[row, slot, nodes] = surge
                    if model == STRAIGHT:
                        for j in range(1, nodes):
                            snapshots[row, slot, j] = surge * j / nodes
                out = sample - first_sample
                diverged = not (ti.abs(surge) < divergence_limit and ti.abs(slope) < SLOPE_DIVERGENCE_LIMIT)
                unstable = False
                if ti.static(setdown):
                    unstable = not tension <= tension_limit
                if ti.static(cycles):
                    if sample >= cycle_first_sample and not diverged:
                        tracked = track_turning_point(reversals, row, slope, gate, direction, candidate, n_reversals)
                        direction = ti.cast(tracked[0], ti.i32)
                        candidate = tracked[1]
                        n_reversals = ti.cast(tracked[2], ti.i32)
                if not diverged and not unstable:
                    samples[row, out, O_SURGE] = surge
                    samples[row, out, O_TOP_SLOPE] = slope
                    samples[row, out, O_HYDRODYNAMIC_FORCE] = hydrodynamic_force
                    samples[row, out, O_ENERGY] = energy
                    samples[row, out, O_SURGE_VELOCITY] = mid_velocity
                    samples[row, out, O_TENSION] = tension
                    recorded = sample + 1
                velocity_previous = velocity_half
                velocity_half = new_velocity
                surge = new_surge
                store_top(tether, row, nodes, level + 1, surge)
                if diverged:
                    status[row] = 1
                    break
                if unstable:
                    status[row] = 2
                    break
            platform_state[row, P_SURGE] = surge
            platform_state[row, P_VELOCITY] = velocity_half
            platform_state[row, P_PREVIOUS_VELOCITY] = velocity_previous
            if ti.static(cycles):
                cycle_direction[row] = direction
                cycle_value[row] = candidate
                reversal_count[row] = n_reversals
        if row < n_rows:
            for sample in range(recorded, stop_sample):
                for output in ti.static(range(N_OUTPUT)):
                    samples[row, sample - first_sample, output] = ti.math.nan
