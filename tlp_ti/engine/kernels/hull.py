"""The platform: the Morison force on its hull (wave inertia, drag on the relative velocity,
linearised about the extrapolated mid-step velocity), its step, and the prescribed motion."""

import taichi as ti

from ..layout import (
    CURVED,
    E_CURRENT,
    E_DRAG,
    E_SPLASH_COS,
    E_SPLASH_SIN,
    E_WAVE_COS,
    E_WAVE_SIN,
    F_COUNT,
    F_DT,
    F_INERTIA_COS,
    F_INERTIA_SIN,
    F_LENGTH,
    F_MOTION_AMPLITUDE,
    F_MOTION_FREQUENCY,
    F_MOTION_MEAN,
    F_MOTION_RAMP,
    F_STEADY_FORCE,
    F_TOP_DRAG,
    F_TOP_FLUID_INERTIA,
    F_WAVE_RAMP,
    I_ELEMENTS,
    I_LOADING,
    I_NODES,
    I_SPLASH_SERIES,
    I_WAVE_TABLE,
    LOAD_NONE,
    PRESCRIBED,
    W_FIRST_ELEMENT,
    W_INERTIA,
    W_INERTIA_RATE,
)
from .waves import ramp, table_weights
from .tether_loads import straight_load


@ti.func
def prescribed_surge(constants: ti.template(), t):
    return constants[F_MOTION_MEAN] + constants[F_MOTION_AMPLITUDE] * ramp(
        t, constants[F_MOTION_RAMP]
    ) * ti.sin(constants[F_MOTION_FREQUENCY] * t)


@ti.func
def pair_drag(elements: ti.template(), row, pair, wave_pair, velocity, drag_pair, slope_pair):
    """A pair of hull elements' drag on the relative velocity, added to the running sums."""
    relative = elements[row, pair, E_CURRENT] + wave_pair - velocity
    magnitude = elements[row, pair, E_DRAG] * ti.abs(relative)
    return drag_pair + magnitude * relative, slope_pair - 2.0 * magnitude


@ti.func
def stretched_pair_drag(elements: ti.template(), row, pair, wave_pair, stretch_pair, velocity, drag_pair, slope_pair):
    """:func:`pair_drag` with the drag constants changed by ``stretch_pair`` (the splash zone's
    s eta, which does not depend on the platform's velocity: drag and slope scale alike)."""
    relative = elements[row, pair, E_CURRENT] + wave_pair - velocity
    magnitude = (elements[row, pair, E_DRAG] + stretch_pair) * ti.abs(relative)
    return drag_pair + magnitude * relative, slope_pair - 2.0 * magnitude


@ti.func
def morison(constants: ti.template(), codes: ti.template(), elements: ti.template(), wave: ti.template(), wave_origin: ti.template(), row, t, cos_phase, sin_phase, velocity, forced: ti.template(), splash: ti.template()):
    """Wave inertia and platform drag at time t, with the drag's derivative in the platform velocity.

    Regular wave: from ``cos_phase``, ``sin_phase`` of the wave phase k Y - w t. Random sea: cubic
    Hermite interpolation of the wave table. ``forced`` (compile-time): some rows of the batch have
    a steady force (F_STEADY_FORCE, the wave drift of a regular wave), faded in with the wave and
    added to the inertia force. ``splash`` (compile-time): some rows' drag constants follow the
    elevation at their elements (platform.splash_zone: E_SPLASH_* of a regular wave, the table's
    series from I_SPLASH_SERIES of a random sea). Returns (inertia force, drag force,
    d drag / d velocity)."""
    wave_ramp = ramp(t, constants[F_WAVE_RAMP])
    inertia = 0.0
    # Two partial sums per quantity (elements come in pairs, zero-padded): the per-step platform
    # update is a chain of dependent operations, and one running sum would make it longer. The
    # loops run over the field's capacity (a compile-time bound); padding pairs add exact zeros.
    drag_pair = ti.Vector([0.0, 0.0])
    slope_pair = ti.Vector([0.0, 0.0])
    if codes[I_WAVE_TABLE] != 0:
        point, h00, h10, h01, h11 = table_weights(constants, wave_origin, row, t, wave_ramp)
        splash_first = 0
        splash_pairs = 0
        if ti.static(splash):
            # the row's own pairs only: past them the window holds another series, or none
            splash_first = codes[I_SPLASH_SERIES]
            splash_pairs = (codes[I_ELEMENTS] + 1) // 2
        inertia = (
            h00 * wave[row, point, W_INERTIA]
            + h10 * wave[row, point, W_INERTIA_RATE]
            + h01 * wave[row, point + 1, W_INERTIA]
            + h11 * wave[row, point + 1, W_INERTIA_RATE]
        )
        for pair in range(elements.shape[1]):
            u = W_FIRST_ELEMENT + 4 * pair
            wave_pair = ti.Vector([
                h00 * wave[row, point, u] + h10 * wave[row, point, u + 1] + h01 * wave[row, point + 1, u] + h11 * wave[row, point + 1, u + 1],
                h00 * wave[row, point, u + 2] + h10 * wave[row, point, u + 3] + h01 * wave[row, point + 1, u + 2] + h11 * wave[row, point + 1, u + 3],
            ])
            if ti.static(splash):
                stretch_pair = ti.Vector([0.0, 0.0])
                if splash_first > 0 and pair < splash_pairs:
                    s = splash_first + 4 * pair
                    stretch_pair = ti.Vector([
                        h00 * wave[row, point, s] + h10 * wave[row, point, s + 1] + h01 * wave[row, point + 1, s] + h11 * wave[row, point + 1, s + 1],
                        h00 * wave[row, point, s + 2] + h10 * wave[row, point, s + 3] + h01 * wave[row, point + 1, s + 2] + h11 * wave[row, point + 1, s + 3],
                    ])
                drag_pair, slope_pair = stretched_pair_drag(elements, row, pair, wave_pair, stretch_pair, velocity, drag_pair, slope_pair)
            else:
                drag_pair, slope_pair = pair_drag(elements, row, pair, wave_pair, velocity, drag_pair, slope_pair)
    else:
        if wave_ramp < 1.0:  # after the fade-in the ramp is exactly 1: no multiplication on the chain
            cos_phase *= wave_ramp
            sin_phase *= wave_ramp
        inertia = constants[F_INERTIA_COS] * cos_phase + constants[F_INERTIA_SIN] * sin_phase
        for pair in range(elements.shape[1]):
            wave_pair = elements[row, pair, E_WAVE_COS] * cos_phase - elements[row, pair, E_WAVE_SIN] * sin_phase
            if ti.static(splash):
                stretch_pair = elements[row, pair, E_SPLASH_COS] * cos_phase - elements[row, pair, E_SPLASH_SIN] * sin_phase
                drag_pair, slope_pair = stretched_pair_drag(elements, row, pair, wave_pair, stretch_pair, velocity, drag_pair, slope_pair)
            else:
                drag_pair, slope_pair = pair_drag(elements, row, pair, wave_pair, velocity, drag_pair, slope_pair)
    if ti.static(forced):
        inertia += wave_ramp * constants[F_STEADY_FORCE]
    drag = drag_pair[0] + drag_pair[1]
    drag_slope = slope_pair[0] + slope_pair[1]
    return inertia, drag, drag_slope


@ti.func
def platform_forces(constants: ti.template(), codes: ti.template(), elements: ti.template(), wave: ti.template(), wave_origin: ti.template(), row, model, t, cos_phase, sin_phase, velocity_half, velocity_previous, forced: ti.template(), splash: ti.template()):
    """The first half of :func:`platform_step`: the extrapolated mid-step velocity (the guess)
    and the Morison force at t linearised about it (none for a prescribed motion)."""
    guess = 1.5 * velocity_half - 0.5 * velocity_previous
    inertia = 0.0
    platform_drag = 0.0
    drag_slope = 0.0
    if model != PRESCRIBED:
        inertia, platform_drag, drag_slope = morison(
            constants, codes, elements, wave, wave_origin, row, t, cos_phase, sin_phase, guess, forced, splash
        )
    return guess, inertia, platform_drag, drag_slope


@ti.func
def platform_advance(
    constants: ti.template(), codes: ti.template(), row, model, t, surge, velocity_half, below_top, dynamic_mass, top_stiffness, straight_stiffness,
    loaded: ti.template(), node_current: ti.template(), node_wave: ti.template(), node_table: ti.template(), point, h00, h10, h01, h11, d00, d10, d01, d11, cw, sw, top_shift, top_acceleration,
    guess, inertia, platform_drag, drag_slope,
):
    """The second half of :func:`platform_step`: the platform's new state from the forces of
    :func:`platform_forces`."""
    dt = constants[F_DT]
    new_surge = 0.0
    new_velocity = 0.0
    mid_velocity = 0.0
    hydrodynamic_force = ti.math.nan
    load_moment = 0.0
    if model == PRESCRIBED:
        new_surge = prescribed_surge(constants, t + dt)
        new_velocity = (new_surge - surge) / dt
        mid_velocity = 0.5 * (new_velocity + velocity_half)
    else:
        known = inertia + platform_drag - drag_slope * guess
        implicit = 2.0 * dynamic_mass / dt - drag_slope
        is_loaded = 0
        if ti.static(loaded):
            if codes[I_LOADING] != LOAD_NONE:
                is_loaded = 1
        if model == CURVED:
            known -= top_stiffness * (surge - below_top)
            if is_loaded != 0:
                # the top half-cells' drag on the relative velocity e = s - V, linearised about
                # the guess, and their wave inertia
                relative = top_shift - guess
                top = constants[F_TOP_DRAG] * ti.abs(relative)
                known += top * relative + 2.0 * top * guess + constants[F_TOP_FLUID_INERTIA] * top_acceleration
                implicit += 2.0 * top
            else:
                top = constants[F_TOP_DRAG] * ti.abs(guess)
                known += top * guess  # -(top |g| g) + (2 top |g|) g: the top half-cell's drag, linearised
                implicit += 2.0 * top
        else:
            known -= straight_stiffness * surge
            if is_loaded != 0:
                load_moment = straight_load(constants, codes, node_current, node_wave, node_table, row, codes[I_NODES], point, h00, h10, h01, h11, d00, d10, d01, d11, cw, sw)
                known += constants[F_COUNT] / constants[F_LENGTH] * load_moment
        mid_velocity = (2.0 * dynamic_mass / dt * velocity_half + known) / implicit
        new_velocity = 2.0 * mid_velocity - velocity_half
        new_surge = surge + dt * new_velocity
        hydrodynamic_force = inertia + platform_drag + drag_slope * (mid_velocity - guess)
    return new_surge, new_velocity, mid_velocity, hydrodynamic_force, load_moment


@ti.func
def platform_step(
    constants: ti.template(), codes: ti.template(), elements: ti.template(), wave: ti.template(), wave_origin: ti.template(), row, model, t, cos_phase, sin_phase, surge, velocity_half, velocity_previous, below_top, dynamic_mass,
    top_stiffness, straight_stiffness, loaded: ti.template(), node_current: ti.template(), node_wave: ti.template(), node_table: ti.template(), point, h00, h10, h01, h11, d00, d10, d01, d11, cw, sw, top_shift, top_acceleration,
    forced: ti.template(), splash: ti.template(),
):
    """Advance the platform over one step. Returns (Y^{n+1}, V^{n+1/2}, V^n, hydrodynamic force
    at n, the straight model's load moment I at n (loaded rows, else 0))."""
    guess, inertia, platform_drag, drag_slope = platform_forces(constants, codes, elements, wave, wave_origin, row, model, t, cos_phase, sin_phase, velocity_half, velocity_previous, forced, splash)
    return platform_advance(
        constants, codes, row, model, t, surge, velocity_half, below_top, dynamic_mass, top_stiffness, straight_stiffness,
        loaded, node_current, node_wave, node_table, point, h00, h10, h01, h11, d00, d10, d01, d11, cw, sw, top_shift, top_acceleration,
        guess, inertia, platform_drag, drag_slope,
    )
