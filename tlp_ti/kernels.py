"""The Taichi kernels: every case of a batch advanced together, many time steps per launch.

They see only arrays. One *row* is one case run with one model; rows are independent, so the
row loop is the only parallel loop and each row's time steps and tether nodes run serially
inside it.

Scheme (per row, time level n, staggered velocities v^{n-1/2}):

* tether interior nodes: central differences in space and time (leapfrog). The drag
  ``c |v| v`` is evaluated at the mid-step velocity ``w = (v^{n+1/2} + v^{n-1/2}) / 2``, which
  makes it implicit; ``w + b |w| w = r`` has the closed-form root ``w = 2 r / (1 + sqrt(1 + 4 b |r|))``,
  and the drag can only remove energy, whatever the step.
* top boundary: the tether's last half cell (mass ``m dz / 2``, drag ``c dz / 2``) moves with the
  platform. This is the second-order top slope
  ``y_z(L) = (Y - y_{N-1}) / dz + dz / (2 T) (m Y'' + c |Y'| Y')`` written into the platform equation.
* platform: the same leapfrog; the Morison drag on the relative velocity is linearised about the
  extrapolated mid-step velocity (one Newton step, second order, unconditionally stable).

Array layout (all f64 unless stated):
  ``row_float[row, F_*]``, ``row_int[row, I_*]`` (i32) per-row parameters;
  ``elements[row, element, E_*]`` Morison element constants;
  ``y``, ``v`` [row, point]: tether displacement y^n and velocity v^{n-1/2}, point N = platform;
  ``platform_state[row, P_*]``: Y^n, V^{n-1/2}, V^{n-3/2};
  ``status[row]`` (i32): 0 running, 1 diverged;
  ``samples[row, sample - first_sample, O_*]`` outputs; ``snapshots[row, slot, point]`` tether shapes;
  ``snapshot_slot[sample]`` (i32): slot to fill at that sample, -1 for none.
"""


import math

import taichi as ti

# Models (row_int[:, I_MODEL])
CURVED, STRAIGHT, PRESCRIBED = 0, 1, 2
MODEL_CODES = {"curved": CURVED, "straight": STRAIGHT, "prescribed": PRESCRIBED}

# row_float columns
F_DT = 0  # time step (s)
F_HALF_LAPLACIAN = 1  # dt T / (2 m dz^2)
F_FOUR_B = 2  # 4 b with b = c dt / (2 m)
F_DZ = 3  # node spacing (m)
F_MASS = 4  # m = m0 + ma (kg/m)
F_DRAG = 5  # c (kg/m^2)
F_TENSION = 6  # T (N)
F_COUNT = 7  # n, number of tethers
F_LENGTH = 8  # L (m)
F_PLATFORM_MASS = 9  # M + A (kg)
F_TOP_MASS = 10  # n m dz / 2 (kg)
F_TOP_DRAG = 11  # n c dz / 2 (kg/m)
F_STRAIGHT_STIFFNESS = 12  # n T / L (N/m)
F_WAVE_NUMBER = 13  # k (rad/m), 0 for kinematics at the undisplaced position
F_WAVE_FREQUENCY = 14  # omega (rad/s)
F_WAVE_RAMP = 15  # wave fade-in duration (s)
F_INERTIA_COS = 16  # sum rho Cm V omega^2 a f sin(k x): inertia force = ramp (cos(phi) F_C + sin(phi) F_S)
F_INERTIA_SIN = 17  # sum rho Cm V omega^2 a f cos(k x)
F_MOTION_MEAN = 18
F_MOTION_AMPLITUDE = 19
F_MOTION_FREQUENCY = 20
F_MOTION_RAMP = 21
F_DIVERGENCE_LIMIT = 22  # |Y| beyond this (m) counts as diverged
N_ROW_FLOAT = 23

# row_int columns
I_MODEL = 0
I_NODES = 1  # N segments; points 0..N, point N is the platform
I_ELEMENTS = 2
I_STEPS_PER_SAMPLE = 3
N_ROW_INT = 4

# elements columns
E_DRAG = 0  # rho Cd A / 2
E_CURRENT = 1  # U at the element (m/s)
E_WAVE_COS = 2  # omega a f(d) cos(k x): wave velocity = ramp (E_WAVE_COS cos(phi) - E_WAVE_SIN sin(phi))
E_WAVE_SIN = 3  # omega a f(d) sin(k x)
N_ELEMENT = 4

# platform_state columns
P_SURGE = 0
P_VELOCITY = 1  # V^{n-1/2}
P_PREVIOUS_VELOCITY = 2  # V^{n-3/2}
N_PLATFORM = 3

# samples columns
O_SURGE = 0
O_TOP_SLOPE = 1
O_HYDRODYNAMIC_FORCE = 2
O_ENERGY = 3
O_SURGE_VELOCITY = 4
N_OUTPUT = 5

# A row that has not diverged keeps |slope| below this: a tether slope of 1e3 is far past anything physical.
SLOPE_DIVERGENCE_LIMIT = 1.0e3


class LaunchConfig:
    """Compile-time settings, fixed by ``tlp_ti.init`` before the first launch."""

    # Rows per scheduling block: small blocks balance cheap (straight) and dear (curved) rows on the
    # CPU; on a GPU a block is a group of threads and must be larger.
    block_dim = 4


@ti.func
def ramp(t, duration):
    value = 1.0
    if duration > 0.0:
        if t <= 0.0:
            value = 0.0
        elif t < duration:
            value = 0.5 * (1.0 - ti.cos(math.pi * t / duration))
    return value


@ti.func
def prescribed_surge(row_float: ti.template(), row, t):
    return row_float[row, F_MOTION_MEAN] + row_float[row, F_MOTION_AMPLITUDE] * ramp(
        t, row_float[row, F_MOTION_RAMP]
    ) * ti.sin(row_float[row, F_MOTION_FREQUENCY] * t)


@ti.func
def morison(row_float: ti.template(), elements: ti.template(), row, n_elements, t, surge, velocity):
    """Wave inertia and platform drag at time t, with the drag's derivative in the platform velocity.

    Returns (inertia force, drag force, d drag / d velocity)."""
    wave_ramp = ramp(t, row_float[row, F_WAVE_RAMP])
    phase = row_float[row, F_WAVE_NUMBER] * surge - row_float[row, F_WAVE_FREQUENCY] * t
    cos_phase = wave_ramp * ti.cos(phase)
    sin_phase = wave_ramp * ti.sin(phase)
    inertia = row_float[row, F_INERTIA_COS] * cos_phase + row_float[row, F_INERTIA_SIN] * sin_phase
    drag = 0.0
    drag_slope = 0.0
    for e in range(n_elements):
        relative = (
            elements[row, e, E_CURRENT]
            + elements[row, e, E_WAVE_COS] * cos_phase
            - elements[row, e, E_WAVE_SIN] * sin_phase
            - velocity
        )
        magnitude = elements[row, e, E_DRAG] * ti.abs(relative)
        drag += magnitude * relative
        drag_slope -= 2.0 * magnitude
    return inertia, drag, drag_slope


@ti.kernel
def initialise(
    row_float: ti.types.ndarray(),
    row_int: ti.types.ndarray(),
    elements: ti.types.ndarray(),
    y: ti.types.ndarray(),
    v: ti.types.ndarray(),
    platform_state: ti.types.ndarray(),
):
    """Turn the state at t = 0 (y, v and Y, Y' synchronous) into the staggered start
    v^{-1/2} = v^0 - dt/2 a^0 (V^{-3/2} likewise), so that the scheme starts at second order."""
    ti.loop_config(block_dim=LaunchConfig.block_dim)
    for row in range(y.shape[0]):
        model = row_int[row, I_MODEL]
        nodes = row_int[row, I_NODES]
        dt = row_float[row, F_DT]
        dz = row_float[row, F_DZ]
        mass = row_float[row, F_MASS]
        drag = row_float[row, F_DRAG]
        tension = row_float[row, F_TENSION]
        if model == PRESCRIBED:
            surge = prescribed_surge(row_float, row, 0.0)
            before = prescribed_surge(row_float, row, -dt)
            platform_state[row, P_SURGE] = surge
            platform_state[row, P_VELOCITY] = (surge - before) / dt
            platform_state[row, P_PREVIOUS_VELOCITY] = (before - prescribed_surge(row_float, row, -2.0 * dt)) / dt
            y[row, nodes] = surge
        if model != STRAIGHT:
            for j in range(1, nodes):
                curvature = (y[row, j - 1] - 2.0 * y[row, j] + y[row, j + 1]) / (dz * dz)
                velocity = v[row, j]
                acceleration = (tension * curvature - drag * ti.abs(velocity) * velocity) / mass
                v[row, j] = velocity - 0.5 * dt * acceleration
        if model != PRESCRIBED:
            surge = platform_state[row, P_SURGE]
            velocity = platform_state[row, P_VELOCITY]
            inertia, platform_drag, unused_slope = morison(
                row_float, elements, row, row_int[row, I_ELEMENTS], 0.0, surge, velocity
            )
            force = inertia + platform_drag
            dynamic_mass = row_float[row, F_PLATFORM_MASS]
            if model == CURVED:
                force -= row_float[row, F_COUNT] * tension * (surge - y[row, nodes - 1]) / dz
                force -= row_float[row, F_TOP_DRAG] * ti.abs(velocity) * velocity
                dynamic_mass += row_float[row, F_TOP_MASS]
            else:
                force -= row_float[row, F_STRAIGHT_STIFFNESS] * surge
            acceleration = force / dynamic_mass
            platform_state[row, P_VELOCITY] = velocity - 0.5 * dt * acceleration
            platform_state[row, P_PREVIOUS_VELOCITY] = velocity - 1.5 * dt * acceleration


@ti.kernel
def advance(
    row_float: ti.types.ndarray(),
    row_int: ti.types.ndarray(),
    elements: ti.types.ndarray(),
    y: ti.types.ndarray(),
    v: ti.types.ndarray(),
    platform_state: ti.types.ndarray(),
    status: ti.types.ndarray(),
    samples: ti.types.ndarray(),
    snapshot_slot: ti.types.ndarray(),
    snapshots: ti.types.ndarray(),
    first_sample: ti.i32,
    stop_sample: ti.i32,
):
    """Advance every row from sample ``first_sample`` to just past ``stop_sample - 1``.

    Sample s is recorded during the step that starts at t = s k dt (k steps per sample), because
    the top slope at time n needs the platform acceleration, known only once that step is taken.
    """
    ti.loop_config(block_dim=LaunchConfig.block_dim)
    for row in range(y.shape[0]):
        if status[row] == 0:
            model = row_int[row, I_MODEL]
            nodes = row_int[row, I_NODES]
            n_elements = row_int[row, I_ELEMENTS]
            steps_per_sample = row_int[row, I_STEPS_PER_SAMPLE]
            dt = row_float[row, F_DT]
            half_laplacian = row_float[row, F_HALF_LAPLACIAN]
            four_b = row_float[row, F_FOUR_B]
            dz = row_float[row, F_DZ]
            mass = row_float[row, F_MASS]
            drag = row_float[row, F_DRAG]
            tension = row_float[row, F_TENSION]
            count = row_float[row, F_COUNT]
            length = row_float[row, F_LENGTH]
            platform_mass = row_float[row, F_PLATFORM_MASS]
            top_mass = row_float[row, F_TOP_MASS]
            top_drag = row_float[row, F_TOP_DRAG]
            stiffness = row_float[row, F_STRAIGHT_STIFFNESS]
            divergence_limit = row_float[row, F_DIVERGENCE_LIMIT]
            dynamic_mass = platform_mass
            if model == CURVED:
                dynamic_mass += top_mass
            surge = platform_state[row, P_SURGE]
            velocity_half = platform_state[row, P_VELOCITY]
            velocity_previous = platform_state[row, P_PREVIOUS_VELOCITY]
            for sample in range(first_sample, stop_sample):
                steps = steps_per_sample
                first_step = (sample - 1) * steps_per_sample + 1
                if sample == 0:
                    steps = 1
                    first_step = 0
                diverged = False
                for step_in_block in range(steps):
                    n = first_step + step_in_block
                    t = n * dt
                    recording = step_in_block == steps - 1
                    slot = -1
                    if recording:
                        slot = snapshot_slot[sample]
                    # -- tether: leapfrog with implicit mid-step drag, in place, one sweep --
                    below_top = 0.0
                    kinetic = 0.0
                    potential = 0.0
                    if model != STRAIGHT:
                        left = 0.0
                        centre = y[row, 1]
                        for j in range(1, nodes):
                            right = y[row, j + 1]
                            old_velocity = v[row, j]
                            rhs = old_velocity + half_laplacian * (left - 2.0 * centre + right)
                            mid_velocity = 2.0 * rhs / (1.0 + ti.sqrt(1.0 + four_b * ti.abs(rhs)))
                            new_velocity = 2.0 * mid_velocity - old_velocity
                            v[row, j] = new_velocity
                            y[row, j] = centre + dt * new_velocity
                            kinetic += mid_velocity * mid_velocity
                            potential += (centre - left) * (centre - left)
                            if slot >= 0:
                                snapshots[row, slot, j] = centre
                            left = centre
                            centre = right
                        below_top = left
                        potential += (surge - below_top) * (surge - below_top)
                    # -- platform --
                    new_surge = 0.0
                    new_velocity = 0.0
                    mid_velocity = 0.0
                    hydrodynamic_force = ti.math.nan
                    if model == PRESCRIBED:
                        new_surge = prescribed_surge(row_float, row, t + dt)
                        new_velocity = (new_surge - surge) / dt
                        mid_velocity = 0.5 * (new_velocity + velocity_half)
                    else:
                        guess = 1.5 * velocity_half - 0.5 * velocity_previous
                        inertia, platform_drag, drag_slope = morison(
                            row_float, elements, row, n_elements, t, surge, guess
                        )
                        known = inertia + platform_drag - drag_slope * guess
                        implicit = 2.0 * dynamic_mass / dt - drag_slope
                        if model == CURVED:
                            known -= count * tension * (surge - below_top) / dz
                            top = top_drag * ti.abs(guess)
                            known += top * guess  # -(top |g| g) + (2 top |g|) g, linearised top-cell drag
                            implicit += 2.0 * top
                        else:
                            known -= stiffness * surge
                        mid_velocity = (2.0 * dynamic_mass / dt * velocity_half + known) / implicit
                        new_velocity = 2.0 * mid_velocity - velocity_half
                        new_surge = surge + dt * new_velocity
                        hydrodynamic_force = inertia + platform_drag + drag_slope * (mid_velocity - guess)
                    acceleration = (new_velocity - velocity_half) / dt
                    if recording:
                        slope = surge / length
                        energy = 0.5 * platform_mass * mid_velocity * mid_velocity + 0.5 * stiffness * surge * surge
                        if model != STRAIGHT:
                            slope = (surge - below_top) / dz + 0.5 * dz / tension * (
                                mass * acceleration + drag * ti.abs(mid_velocity) * mid_velocity
                            )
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
                        if ti.abs(surge) < divergence_limit and ti.abs(slope) < SLOPE_DIVERGENCE_LIMIT:
                            samples[row, out, O_SURGE] = surge
                            samples[row, out, O_TOP_SLOPE] = slope
                            samples[row, out, O_HYDRODYNAMIC_FORCE] = hydrodynamic_force
                            samples[row, out, O_ENERGY] = energy
                            samples[row, out, O_SURGE_VELOCITY] = mid_velocity
                        else:
                            diverged = True
                    velocity_previous = velocity_half
                    velocity_half = new_velocity
                    surge = new_surge
                    y[row, nodes] = surge
                if diverged:
                    status[row] = 1
                    break
            platform_state[row, P_SURGE] = surge
            platform_state[row, P_VELOCITY] = velocity_half
            platform_state[row, P_PREVIOUS_VELOCITY] = velocity_previous
