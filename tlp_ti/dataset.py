"""The one place that builds xarray objects: the variable registry, CF attributes and NetCDF I/O.

Every variable and coordinate written by tlp_ti takes ``units``, ``long_name`` and, where CF-1.11
has one, ``standard_name`` from :data:`VARIABLES`. Case parameters are coordinates along ``case``
named ``section_parameter`` after their dotted names (``tether.tension`` -> ``tether_tension``).
"""

from __future__ import annotations

import contextlib
import datetime
import errno
import math
import os
import shlex
import sys
import tempfile
from pathlib import Path

import numpy as np
import xarray as xr

from .engine import layout
from .engine.batch import first_wave_point
from .errors import ParameterError

CONVENTIONS = "CF-1.11"
REFERENCES = (
    "Simiu, E. and Carasso, A. (1985): Interdependence between dynamic surge motions of platform "
    "and tethers for a deep water TLP. Behaviour of Offshore Structures (BOSS '85), Delft."
)

# A run has no calendar date, but CF-1.11 (sections 3.1, 4.4) gives a time coordinate units of the
# form "<unit> since <reference time>". Every simulation starts at this nominal reference time,
# chosen so that no reader takes it for the date of a real storm; the values stay seconds from
# the start (open_results leaves them undecoded). A simulated clock has no leap seconds.
SIMULATION_EPOCH = "0001-01-01 00:00:00"
TIME_UNITS = f"seconds since {SIMULATION_EPOCH}"


def _time_axis(long_name: str) -> dict:
    return {
        "units": TIME_UNITS,
        "long_name": long_name,
        "standard_name": "time",
        "calendar": "proleptic_gregorian",
        "units_metadata": "leap_seconds: none",
        "comment": f"seconds from the start of the simulation, which is placed at the nominal reference time {SIMULATION_EPOCH}",
    }


# name -> attributes. Dimensionless quantities carry units "1"; strings carry none.
VARIABLES: dict[str, dict] = {
    # dimensions and their coordinates
    "case": {"units": "1", "long_name": "case number in the batch"},
    "model": {"long_name": "tether model (curved: tether PDE; straight: slope Y/L; prescribed: given platform motion)"},
    "time": _time_axis("time since the start of the simulation"),
    "snapshot": {"units": "1", "long_name": "tether shape snapshot number"},
    "snapshot_time": _time_axis("time of the tether shape snapshot"),
    "z": {"units": "1", "long_name": "height above the anchor as a fraction of the tether length"},
    "element": {"units": "1", "long_name": "Morison element number"},
    "height_above_anchor": {"units": "m", "long_name": "height above the tether anchor"},
    # results
    "surge": {"units": "m", "long_name": "platform surge displacement Y(t) = y(L, t)"},
    "surge_velocity": {"units": "m s-1", "long_name": "platform surge velocity"},
    "top_slope": {"units": "1", "long_name": "tether slope dy/dz at the top connection (z = L)"},
    "restoring_force": {
        "units": "N",
        "long_name": "horizontal tether force at the top connections, n T dy/dz(L), pulling the platform towards -x",
    },
    "hydrodynamic_force": {
        "units": "N",
        "long_name": "force of the water and the air on the platform: Morison force (current and wave), with the wave drift and the wind where the case has them",
    },
    "wind_force": {
        "units": "N",
        "long_name": "wind force on the platform's exposed area 0.5 rho_air Cs A |V - Y'| (V - Y'), at the recorded surge velocity",
    },
    "drift_force": {"units": "N", "long_name": "second-order wave drift force on the platform: the mean, or the mean and the slow drift (Newman)"},
    "mechanical_energy": {
        "units": "J",
        "long_name": "kinetic and elastic energy of platform and tethers (straight: platform and linear spring)",
    },
    "tether_displacement": {"units": "m", "long_name": "horizontal tether displacement y(z, t)"},
    "tension": {"units": "N", "long_name": "tension of each tether T(t), with the set-down's extra buoyancy"},
    "set_down": {"units": "m", "long_name": "platform set-down L - sqrt(L^2 - Y^2) from the tether chord"},
    "tension_mean": {"units": "N", "long_name": "mean of the tension of each tether over the statistics window"},
    "tension_std": {"units": "N", "long_name": "standard deviation of the tension of each tether over the statistics window"},
    "tension_min": {"units": "N", "long_name": "minimum of the tension of each tether over the statistics window"},
    "tension_max": {"units": "N", "long_name": "maximum of the tension of each tether over the statistics window"},
    "model_status": {
        "units": "1",
        "long_name": "run status of the case with this model",
        "flag_values": np.array([0, 1, 2], dtype=np.int8),
        "flag_meanings": "ok diverged tension_beyond_time_step_stability_limit",
    },
    "status": {
        "units": "1",
        "long_name": "run status of the case (worst over its models)",
        "flag_values": np.array([0, 1, 2], dtype=np.int8),
        "flag_meanings": "ok diverged tension_beyond_time_step_stability_limit",
    },
    "divergence_time": {"units": "s", "long_name": "time of the first sample found diverged (NaN: none)"},
    "sea_beyond_breaking": {
        "units": "1",
        "long_name": "sea beyond breaking, run because sea.breaking is flag (1) or within it (0)",
        "flag_values": np.array([0, 1], dtype=np.int8),
        "flag_meanings": "within_breaking beyond_breaking",
    },
    # analysis
    "surge_ratio_mean": {"units": "1", "long_name": "mean of surge / tether length Y/L"},
    "surge_ratio_amplitude": {"units": "1", "long_name": "first-harmonic amplitude of Y/L"},
    "top_slope_amplitude": {"units": "1", "long_name": "first-harmonic amplitude of the top slope dy/dz(L)"},
    "amplification": {"units": "1", "long_name": "top slope amplitude / (Y/L) amplitude (restoring force over straight-tether value)"},
    "phase_lead": {
        "units": "1",
        "long_name": "lead of the top slope (restoring force) over the surge, in periods; positive: the force peaks first",
    },
    "window_start": {"units": "s", "long_name": "start of the steady-state analysis window"},
    "window_stop": {"units": "s", "long_name": "end of the steady-state analysis window"},
    "steady_surge_max": {"units": "m", "long_name": "largest surge in the steady-state window"},
    "steady_surge_mean": {"units": "m", "long_name": "mean surge in the steady-state window"},
    "overshoot": {"units": "1", "long_name": "largest surge over the run / largest steady-state surge"},
    "restoring_force_amplitude": {"units": "N", "long_name": "first-harmonic amplitude of the restoring force n T dy/dz(L)"},
    "straight_over_curved_mean_surge": {"units": "1", "long_name": "steady mean surge, straight model / curved model"},
    "straight_over_curved_steady_max_surge": {"units": "1", "long_name": "steady maximum surge, straight model / curved model"},
    "straight_over_curved_surge_amplitude": {"units": "1", "long_name": "first-harmonic surge amplitude, straight model / curved model"},
    "period": {"units": "s", "long_name": "period of the prescribed platform motion"},
    # statistics of time series and extremes (tlp_ti.statistics)
    "frequency": {"units": "Hz", "long_name": "frequency of the Welch spectral estimate"},
    "gain": {
        "units": "1",
        "long_name": "transfer function gain |P_xy| / P_xx from input to output "
        "(ratio of the output's units to the input's units)",
    },
    "phase": {
        "units": "rad",
        "long_name": "transfer function phase angle(P_xy), output minus input; positive: the output leads",
    },
    "coherence": {"units": "1", "long_name": "magnitude-squared coherence between input and output"},
    "input_spectrum": {"units": "Hz-1", "long_name": "one-sided power spectral density of the input P_xx"},
    "output_spectrum": {"units": "Hz-1", "long_name": "one-sided power spectral density of the output P_yy"},
    "phase_lead_at_peak": {
        "units": "1",
        "long_name": "lead of the output over the input in periods at the input spectrum peak; "
        "positive: the output peaks first",
    },
    "energy_weighted_phase_lead": {
        "units": "1",
        "long_name": "lead of the output over the input in periods, phasor mean weighted by "
        "input spectrum times coherence; positive: the output peaks first",
    },
    "cross_correlation_lag": {
        "units": "s",
        "long_name": "lag at the normalised cross-correlation maximum; positive: the output leads the input",
    },
    "gumbel_location": {"units": "1", "long_name": "Gumbel location parameter of the maxima (units of the maxima)"},
    "gumbel_scale": {"units": "1", "long_name": "Gumbel scale parameter of the maxima (units of the maxima)"},
    "most_probable_maximum": {
        "units": "1",
        "long_name": "most probable maximum, the mode of the fitted Gumbel law (units of the maxima)",
    },
    "fractile_maximum": {
        "units": "1",
        "long_name": "maximum not exceeded with probability given by the attribute fractile (fitted Gumbel law)",
    },
    "exceedance_probability": {
        "units": "1",
        "long_name": "probability that the maximum exceeds the capacity (fitted Gumbel law)",
    },
    "capacity_for_exceedance": {
        "units": "1",
        "long_name": "capacity exceeded by the maximum with the given probability (fitted Gumbel law)",
    },
    "mean": {"units": "1", "long_name": "sample mean (units of the values)"},
    "mean_low": {"units": "1", "long_name": "lower bound of the bootstrap confidence interval of the mean"},
    "mean_high": {"units": "1", "long_name": "upper bound of the bootstrap confidence interval of the mean"},
    "sea_surface_elevation": {"units": "m", "long_name": "wave elevation at the platform reference point (undisplaced)"},
    "sea_surface_elevation_std": {"units": "m", "long_name": "standard deviation of the wave elevation over the statistics window"},
    "sea_surface_elevation_max": {"units": "m", "long_name": "largest wave elevation over the statistics window"},
    "spectral_time": _time_axis("time of the decimated samples kept for spectral analysis"),
    "surge_series": {"units": "m", "long_name": "platform surge, decimated for spectral analysis"},
    "top_slope_series": {"units": "1", "long_name": "tether top slope, decimated for spectral analysis"},
    "surge_mean": {"units": "m", "long_name": "mean of the platform surge over the statistics window"},
    "surge_std": {"units": "m", "long_name": "standard deviation of the platform surge over the statistics window"},
    "surge_min": {"units": "m", "long_name": "minimum of the platform surge over the statistics window"},
    "surge_max": {"units": "m", "long_name": "maximum of the platform surge over the run (statistics mode: from the spin-up on)"},
    "top_slope_mean": {"units": "1", "long_name": "mean of the tether top slope dy/dz(L) over the analysed window (steady state, or from the spin-up on)"},
    "top_slope_std": {"units": "1", "long_name": "standard deviation of the tether top slope dy/dz(L) over the statistics window"},
    "top_slope_min": {"units": "1", "long_name": "minimum of the tether top slope dy/dz(L) over the statistics window"},
    "top_slope_max": {"units": "1", "long_name": "maximum of the tether top slope dy/dz(L) over the statistics window"},
    "hydrodynamic_force_mean": {"units": "N", "long_name": "mean of the Morison force on the platform over the statistics window"},
    "hydrodynamic_force_std": {"units": "N", "long_name": "standard deviation of the Morison force on the platform over the statistics window"},
    "hydrodynamic_force_min": {"units": "N", "long_name": "minimum of the Morison force on the platform over the statistics window"},
    "hydrodynamic_force_max": {"units": "N", "long_name": "maximum of the Morison force on the platform over the statistics window"},
    "surge_velocity_mean": {"units": "m s-1", "long_name": "mean of the platform surge velocity over the statistics window"},
    "surge_velocity_std": {"units": "m s-1", "long_name": "standard deviation of the platform surge velocity over the statistics window"},
    "surge_velocity_min": {"units": "m s-1", "long_name": "minimum of the platform surge velocity over the statistics window"},
    "surge_velocity_max": {"units": "m s-1", "long_name": "maximum of the platform surge velocity over the statistics window"},
    "restoring_force_mean": {"units": "N", "long_name": "mean of the horizontal tether force at the top connections n T dy/dz(L) over the statistics window"},
    "restoring_force_std": {"units": "N", "long_name": "standard deviation of the horizontal tether force at the top connections n T dy/dz(L) over the statistics window"},
    "restoring_force_min": {"units": "N", "long_name": "minimum of the horizontal tether force at the top connections n T dy/dz(L) over the statistics window"},
    "restoring_force_max": {"units": "N", "long_name": "maximum of the horizontal tether force at the top connections n T dy/dz(L) over the statistics window"},
    "phase_lead_energy_weighted": {
        "units": "1",
        "long_name": "lead of the top slope over Y/L in periods, energy-weighted over frequency; positive: the force peaks first",
    },
    "phase_lead_wave_peak": {
        "units": "1",
        "long_name": "lead of the top slope over Y/L in periods at the sea's peak frequency 1/Tp; positive: the force peaks first",
    },
    "lag_seconds": {"units": "s", "long_name": "cross-correlation lag of the top slope behind Y/L; positive: the force peaks first"},
    "amplification_vs_straight": {"units": "1", "long_name": "restoring-force standard deviation, curved model / straight model"},
    "straight_over_curved_surge_std": {"units": "1", "long_name": "surge standard deviation, straight model / curved model"},
    "straight_over_curved_surge_max": {"units": "1", "long_name": "largest surge, straight model / curved model"},
    "combination": {"units": "1", "long_name": "parameter combination (cases that differ only in their sea realization)"},
    "realization": {"units": "1", "long_name": "realization within a parameter combination"},
    "realizations": {"units": "1", "long_name": "number of realizations of the parameter combination"},
    "sea_significant_height": {"units": "m", "long_name": "significant wave height Hs of the random sea", "standard_name": "sea_surface_wave_significant_height"},
    "sea_peak_period": {"units": "s", "long_name": "peak period Tp of the random sea", "standard_name": "sea_surface_wave_period_at_variance_spectral_density_maximum"},
    "sea_gamma": {"units": "1", "long_name": "JONSWAP peak enhancement factor used"},
    "sea_seed": {"units": "1", "long_name": "random sea seed"},
    "sea_realization": {"units": "1", "long_name": "random sea realization"},
    "sea_random_amplitudes": {"units": "1", "long_name": "Rayleigh-distributed component amplitudes (1) or not (0)"},
    "sea_wave_grid_step": {"units": "s", "long_name": "time step of the synthesised wave kinematics"},
    "sea_components": {"long_name": "listed wave components in words: period, height (crest to trough) and phase of each; empty for other seas"},
    # rainflow cycles at the top connection (simulate(..., fatigue=True))
    "top_slope_range": {
        "units": "rad",
        "long_name": "range bin of the top connection's rotation (top slope dy/dz(L)): its centre",
        "bounds": "top_slope_range_bounds",
    },
    # CF 7.1: a bounds variable takes its meaning from its coordinate; no long name of its own
    "top_slope_range_bounds": {"units": "rad"},
    "tether_force_range": {
        "units": "N",
        "long_name": "range bin of the horizontal force per tether at the connection, T dy/dz(L): its centre",
        "bounds": "tether_force_range_bounds",
    },
    "tether_force_range_bounds": {"units": "N"},
    "wohler_exponent": {"units": "1", "long_name": "S-N (Woehler) exponent m of the damage-equivalent range"},
    "top_slope_cycles": {
        "units": "1",
        "long_name": "rainflow cycles of the top slope per range bin, every time step of the counted record (half cycles count 0.5)",
    },
    "tether_force_cycles": {
        "units": "1",
        "long_name": "rainflow cycles of the horizontal force per tether T dy/dz(L) per range bin (half cycles count 0.5)",
    },
    "top_slope_range_sum": {
        "units": "rad",
        "long_name": "sum of the top-slope ranges of the cycles in each range bin (half cycles weighted 0.5); over top_slope_cycles: their mean",
    },
    "tether_force_range_sum": {
        "units": "N",
        "long_name": "sum of the per-tether force ranges of the cycles in each range bin (half cycles weighted 0.5)",
    },
    "cycle": {"units": "1", "long_name": "rainflow cycle of the counted record, in the order counted"},
    "top_slope_cycle_range": {
        "units": "rad",
        "long_name": "top-slope range of each rainflow cycle of the counted record, in the order counted (NaN past the row's last cycle)",
    },
    "cycle_weight": {"units": "1", "long_name": "weight of each rainflow cycle: 1 for a full cycle, 0.5 for a half cycle (NaN past the row's last cycle)"},
    "full_cycles": {"units": "1", "long_name": "number of full rainflow cycles of the top slope in the counted record"},
    "half_cycles": {"units": "1", "long_name": "number of rainflow half cycles of the top slope in the counted record"},
    "top_slope_equivalent_range": {
        "units": "rad",
        "long_name": "damage-equivalent range of the top slope (sum n S^m / N_ref)^(1/m), N_ref = attribute cycle_reference_cycles",
    },
    "tether_force_equivalent_range": {
        "units": "N",
        "long_name": "damage-equivalent range of the horizontal force per tether (sum n S^m / N_ref)^(1/m)",
    },
    "fatigue_damage": {"units": "1", "long_name": "Miner's sum of the top connection over the counted record (S-N curve in the attributes)"},
    "fatigue_damage_per_year": {"units": "year-1", "long_name": "Miner's sum of the top connection per year of the counted sea state"},
    "stress_equivalent_range": {
        "units": "MPa",
        "long_name": "damage-equivalent hot-spot stress range at the top connection (sum n S^m / N_ref)^(1/m)",
    },
    # per-element hull description
    "element_x": {"units": "m", "long_name": "Morison element position along the surge direction"},
    "element_depth": {"units": "m", "long_name": "Morison element centre depth below still water"},
    "element_volume": {"units": "m3", "long_name": "Morison element volume"},
    "element_area": {"units": "m2", "long_name": "Morison element area projected normal to the flow"},
    "element_drag_coefficient": {"units": "1", "long_name": "Morison element drag coefficient Cd"},
    "element_inertia_coefficient": {"units": "1", "long_name": "Morison element inertia coefficient Cm"},
    # case parameters (coordinates along case)
    "tether_length": {"units": "m", "long_name": "tether length L"},
    "tether_count": {"units": "1", "long_name": "number of tethers n"},
    "tether_mass_per_length": {"units": "kg m-1", "long_name": "tether structural mass per length m0"},
    "tether_diameter": {"units": "m", "long_name": "tether diameter D"},
    "tether_tension": {"units": "N", "long_name": "tether tension T"},
    "tether_added_mass_coefficient": {"units": "1", "long_name": "tether added-mass coefficient Ca"},
    "tether_drag_coefficient": {"units": "1", "long_name": "tether drag coefficient Cd"},
    "tether_wave_speed": {"units": "m s-1", "long_name": "transverse wave speed along the tether sqrt(T/(m0+ma))"},
    "tether_loading": {"long_name": "hydrodynamic loads on the tethers: none, current, or current+waves"},
    "tether_tension_model": {"long_name": "tether tension: constant, or setdown (extra buoyancy of the platform's set-down)"},
    "tether_wave_cutoff": {"units": "1", "long_name": "wave kinematics on the tether down to where they fall to this fraction of their top value"},
    "tether_first_wave_point": {"units": "1", "long_name": "lowest tether point (0 = anchor, N = top) with wave kinematics; N + 1: none"},
    "platform_waterplane_area": {"units": "m2", "long_name": "platform waterplane area A_wp of the columns piercing the surface"},
    "current_shape": {"long_name": "current profile: linear (surface to keel), power-law or table"},
    "current_profile": {"long_name": "current profile in words: the table's depths and speeds, or the power law"},
    "platform_preset": {"long_name": "platform hull preset"},
    "platform_diffraction": {"long_name": "wave inertia of the platform's columns: none (Morison Cm) or maccamy-fuchs"},
    "platform_wind_area": {"units": "m2", "long_name": "platform area exposed to the wind, projected normal to it"},
    "platform_wind_height": {"units": "m", "long_name": "height of the wind-exposed area's centre above still water"},
    "platform_wind_shape_coefficient": {"units": "1", "long_name": "shape coefficient Cs of the wind-exposed area"},
    "platform_drift": {"long_name": "second-order wave drift on the platform: none, mean, or newman (mean and slow drift)"},
    "platform_drift_source": {"long_name": "where the platform's mean drift coefficients come from"},
    "platform_hydrodynamics": {
        "long_name": "the hull's linear surge hydrodynamics: morison (each element's inertia and added mass) or potential-flow (a BEM database's)"
    },
    "platform_hydrodynamics_source": {"long_name": "the potential-flow database the hull's hydrodynamics come from; empty for morison"},
    "platform_splash_zone": {
        "long_name": "columns' drag up to the instantaneous free surface: none (to still water), extrapolated (kinematics above still water those at it) or wheeler (Wheeler stretching)"
    },
    "platform_mass": {"units": "kg", "long_name": "platform mass M"},
    "platform_added_mass": {"units": "kg", "long_name": "platform surge added mass: A = sum (Cm - 1) rho V, or a potential-flow database's at its lowest frequency"},
    "platform_displaced_volume": {"units": "m3", "long_name": "platform displaced volume"},
    "platform_keel_depth": {"units": "m", "long_name": "platform keel depth below still water"},
    "sea_spectrum": {"long_name": "sea state kind"},
    "sea_wave_height": {"units": "m", "long_name": "regular wave height H (crest to trough)"},
    "sea_wave_period": {"units": "s", "long_name": "regular wave period"},
    "sea_wave_number": {"units": "m-1", "long_name": "wave number k (rad per metre)"},
    "sea_water_depth": {
        "units": "m",
        "long_name": "water depth used by the wave kinematics (inf: deep water)",
        "standard_name": "sea_floor_depth_below_sea_surface",
    },
    "sea_water_density": {"units": "kg m-3", "long_name": "water density", "standard_name": "sea_water_density"},
    "sea_ramp_duration": {"units": "s", "long_name": "wave fade-in duration"},
    "sea_displaced_kinematics": {"units": "1", "long_name": "wave kinematics at the displaced platform position (1) or not (0)"},
    "current_surface_speed": {"units": "m s-1", "long_name": "current speed at the surface", "standard_name": "sea_water_speed"},
    "current_keel_speed": {"units": "m s-1", "long_name": "current speed at the keel", "standard_name": "sea_water_speed"},
    "current_keel_depth": {"units": "m", "long_name": "depth below which there is no current"},
    "current_wind_factor": {"units": "1", "long_name": "wind-generated current at the surface per unit 1-hour mean wind speed at 10 m (DNV-RP-C205)"},
    "current_wind_depth": {"units": "m", "long_name": "depth where the wind-generated current has fallen to none"},
    "wind_speed": {"units": "m s-1", "long_name": "1-hour mean wind speed at 10 m above still water", "standard_name": "wind_speed"},
    "wind_spectrum": {"long_name": "wind gust spectrum: none (steady), npd (ISO 19901-1 / Froya) or api (API RP 2A)"},
    "wind_profile": {"long_name": "mean wind profile over the height: npd (logarithmic) or api (power law)"},
    "wind_seed": {"units": "1", "long_name": "seed of the wind's gusts, with the sea's seed and realization"},
    "wind_air_density": {"units": "kg m-3", "long_name": "air density", "standard_name": "air_density"},
    "motion_mean_offset": {"units": "m", "long_name": "prescribed motion: mean surge Y0"},
    "motion_amplitude": {"units": "m", "long_name": "prescribed motion: surge amplitude a"},
    "motion_period": {"units": "s", "long_name": "prescribed motion: period"},
    "motion_ramp_duration": {"units": "s", "long_name": "prescribed motion: fade-in duration"},
    "solver_nodes": {"units": "1", "long_name": "tether segments N"},
    "solver_cfl": {"units": "1", "long_name": "requested Courant number c dt / dz"},
    "solver_time_step": {"units": "s", "long_name": "time step used"},
    "solver_courant_number": {"units": "1", "long_name": "Courant number c dt / dz used"},
    "initial_surge": {"units": "m", "long_name": "surge at t = 0"},
    "seed": {"units": "1", "long_name": "seed of the case's sampled parameters: SeedSequence([campaign seed, case])"},
    "initial_surge_velocity": {"units": "m s-1", "long_name": "surge velocity at t = 0"},
    # sites, contours and the long-term analysis (reliability)
    "significant_height": {"units": "m", "long_name": "significant wave height Hs", "standard_name": "sea_surface_wave_significant_height"},
    "zero_crossing_period": {
        "units": "s",
        "long_name": "zero-up-crossing period Tz",
        "standard_name": "sea_surface_wave_mean_period_from_variance_spectral_density_second_frequency_moment",
    },
    "peak_period": {"units": "s", "long_name": "spectral peak period Tp", "standard_name": "sea_surface_wave_period_at_variance_spectral_density_maximum"},
    "return_period": {"units": "year", "long_name": "return period in years"},
    "contour_point": {"units": "1", "long_name": "point number along the environmental contour"},
    "point": {"units": "1", "long_name": "sea-state number: a bin of the joint model or a point of a contour"},
    "contour_method": {"long_name": "environmental contour method"},
    "record_significant_height": {"units": "m", "long_name": "significant wave height Hs of the site record", "standard_name": "sea_surface_wave_significant_height"},
    "record_wind_speed": {"units": "m s-1", "long_name": "1-hour mean wind speed at 10 m of the site record", "standard_name": "wind_speed"},
    "record_zero_crossing_period": {"units": "s", "long_name": "zero-up-crossing period Tz of the site record"},
    "sea_state": {"units": "1", "long_name": "sea state number in the site record"},
    "truncated_point": {"units": "1", "long_name": "point number along the contour truncated at the steepness limit"},
    "truncated_significant_height": {"units": "m", "long_name": "significant wave height Hs along the contour truncated at the steepness limit", "standard_name": "sea_surface_wave_significant_height"},
    "truncated_zero_crossing_period": {"units": "s", "long_name": "zero-up-crossing period Tz along the contour truncated at the steepness limit"},
    "steepness_limit_significant_height": {"units": "m", "long_name": "significant wave height Hs at which the limiting steepness is given", "standard_name": "sea_surface_wave_significant_height"},
    "steepness_limit_zero_crossing_period": {"units": "s", "long_name": "shortest zero-up-crossing period Tz a sea state of the Hs may have (limiting steepness)"},
    "bin": {"units": "1", "long_name": "sea-state bin number"},
    "bin_significant_height": {"units": "m", "long_name": "significant wave height Hs at the centre of the sea-state bin"},
    "bin_wind_speed": {"units": "m s-1", "long_name": "1-hour mean wind speed at 10 m at the centre of the sea-state bin", "standard_name": "wind_speed"},
    "wind_speed_bin": {"units": "m s-1", "long_name": "centre of a wind-speed bin (1-hour mean at 10 m)", "standard_name": "wind_speed"},
    "bin_zero_crossing_period": {"units": "s", "long_name": "zero-up-crossing period Tz at the centre of the sea-state bin"},
    "bin_probability": {"units": "1", "long_name": "probability of a sea state falling in the bin"},
    "bin_seeds": {"units": "1", "long_name": "seeds (random seas) simulated in the bin"},
    "load": {"units": "N", "long_name": "connection load (largest magnitude of the restoring force in a sea state)"},
    "bootstrap": {"units": "1", "long_name": "bootstrap resample number"},
    "short_term_location": {"units": "N", "long_name": "Gumbel location of the largest connection load per simulated window"},
    "short_term_scale": {"units": "N", "long_name": "Gumbel scale of the largest connection load per simulated window"},
    "bootstrap_location": {"units": "N", "long_name": "Gumbel location refitted to seeds resampled with replacement"},
    "bootstrap_scale": {"units": "N", "long_name": "Gumbel scale refitted to seeds resampled with replacement"},
    "exceedance_per_state": {"units": "1", "long_name": "probability that the largest connection load of a random sea state exceeds the load"},
    "annual_exceedance": {"units": "1", "long_name": "probability that the largest connection load in a year exceeds the load"},
    "exceedance_per_state_low": {"units": "1", "long_name": "lower bootstrap bound of the exceedance probability per sea state"},
    "exceedance_per_state_high": {"units": "1", "long_name": "upper bootstrap bound of the exceedance probability per sea state"},
    "annual_exceedance_low": {"units": "1", "long_name": "lower bootstrap bound of the annual exceedance probability"},
    "annual_exceedance_high": {"units": "1", "long_name": "upper bootstrap bound of the annual exceedance probability"},
    "n_year_load": {"units": "N", "long_name": "connection load with the return period (long-term analysis)"},
    "n_year_load_per_tether": {"units": "N", "long_name": "connection load of one tether with the return period (long-term analysis)"},
    "n_year_load_low": {"units": "N", "long_name": "lower bootstrap bound of the connection load with the return period"},
    "n_year_load_high": {"units": "N", "long_name": "upper bootstrap bound of the connection load with the return period"},
    "exceedance_contribution": {"units": "1", "long_name": "share of the bin in the exceedance probability of the return-period load"},
    "exceedance_contribution_by_wind_speed": {"units": "1", "long_name": "share of the N-year load's exceedance from the sea-state bins of each wind speed"},
    "annual_exceedance_both_low": {"units": "1", "long_name": "lower bound of the annual exceedance probability over the seeds and the refitted joint models together"},
    "annual_exceedance_both_high": {"units": "1", "long_name": "upper bound of the annual exceedance probability over the seeds and the refitted joint models together"},
    "n_year_load_joint_low": {"units": "N", "long_name": "lower bound of the return-period load over joint models refitted to block-bootstrap resamples of the record"},
    "n_year_load_joint_high": {"units": "N", "long_name": "upper bound of the return-period load over joint models refitted to block-bootstrap resamples of the record"},
    "n_year_load_both_low": {"units": "N", "long_name": "lower bound of the return-period load over the seeds and the refitted joint models together"},
    "n_year_load_both_high": {"units": "N", "long_name": "upper bound of the return-period load over the seeds and the refitted joint models together"},
    "joint_model": {"long_name": "joint model of Hs and Tz whose probabilities weight the same simulated bins"},
    "n_year_load_by_joint_model": {"units": "N", "long_name": "return-period load with the same bins weighted by another joint model"},
    "bin_cell": {"units": "1", "long_name": "flat index of the bin's cell in the grid of Hs and Tz it was cut from (-1: none)"},
    "record_time": {
        "units": "seconds since 1970-01-01 00:00:00",
        "standard_name": "time",
        "calendar": "proleptic_gregorian",
        # Counted by numpy's datetime64, which has no leap seconds.
        "units_metadata": "leap_seconds: none",
        "long_name": "time of the sea state in the site record",
    },
    "bin_moved_probability": {"units": "1", "long_name": "part of the bin's probability moved to it along Tz from beyond the steepness limit"},
    "bin_beyond_steepness_limit": {"units": "1", "long_name": "1 where the centre of the bin's cell is steeper than the steepness limit (DNV-RP-C205's when none is in force)"},
    "bin_beyond_record_height": {"units": "1", "long_name": "1 where the bin's Hs is above the largest Hs of the site record"},
    "bin_outside_record_hull": {"units": "1", "long_name": "1 where the bin's (Hs, Tz) lies outside the convex hull of the site record's states"},
    "share_beyond_steepness_limit": {"units": "1", "long_name": "share of the return-period exceedance from bins whose cells' centres are beyond the steepness limit"},
    "share_moved_to_steepness_limit": {"units": "1", "long_name": "share of the return-period exceedance from probability moved to the steepness limit"},
    "share_beyond_record_height": {"units": "1", "long_name": "share of the return-period exceedance from bins above the record's largest Hs"},
    "share_outside_record_hull": {"units": "1", "long_name": "share of the return-period exceedance from bins outside the convex hull of the record's states"},
    "design_load_low": {"units": "N", "long_name": "lower bootstrap bound over the seeds of the contour-method design load"},
    "design_load_high": {"units": "N", "long_name": "upper bootstrap bound over the seeds of the contour-method design load"},
    "design_load_joint_low": {"units": "N", "long_name": "lower bound of the contour-method design load over the refits of the record bootstrap (short-term laws interpolated from the long-term bins)"},
    "design_load_joint_high": {"units": "N", "long_name": "upper bound of the contour-method design load over the refits of the record bootstrap (short-term laws interpolated from the long-term bins)"},
    "design_load_surrogate": {"units": "N", "long_name": "contour-method design load at the contour's own points with the short-term laws interpolated from the long-term bins"},
    "matching_fractile": {"units": "1", "long_name": "fractile of the state maximum at the contour whose design value equals the long-term load"},
    "contour_point_beyond_record_height": {"units": "1", "long_name": "1 where the contour point's Hs is above the largest Hs of the site record"},
    "contour_point_outside_record_hull": {"units": "1", "long_name": "1 where the contour point lies outside the convex hull of the site record's states"},
    "design_point_beyond_record_height": {"units": "1", "long_name": "1 where the contour point that sets the design load lies above the record's largest Hs"},
    "contour_significant_height": {"units": "m", "long_name": "significant wave height Hs at the contour point"},
    "contour_zero_crossing_period": {"units": "s", "long_name": "zero-up-crossing period Tz at the contour point"},
    "contour_location": {"units": "N", "long_name": "Gumbel location of the largest connection load per simulated window at the contour point"},
    "contour_scale": {"units": "N", "long_name": "Gumbel scale of the largest connection load per simulated window at the contour point"},
    "site_method": {"long_name": "what the sea state serves: long-term (a bin) or contour (a contour point)"},
    "population": {"units": "1", "long_name": "population number: one combination of the gridded swept parameters"},
    "fractile_load": {"units": "N", "long_name": "fractile of the largest connection load in a sea state at the contour point"},
    "design_load": {"units": "N", "long_name": "contour-method design load: the largest fractile load over the contour"},
    "annual_failure_probability": {"units": "1", "long_name": "annual probability that the connection load exceeds the capacity"},
    "annual_failure_probability_low": {"units": "1", "long_name": "lower bootstrap bound of the annual probability of failure"},
    "annual_failure_probability_high": {"units": "1", "long_name": "upper bootstrap bound of the annual probability of failure"},
    "reliability_index": {"units": "1", "long_name": "annual reliability index beta = -Phi^-1(annual probability of failure)"},
    "reliability_index_low": {"units": "1", "long_name": "lower bootstrap bound of the reliability index"},
    "reliability_index_high": {"units": "1", "long_name": "upper bootstrap bound of the reliability index"},
    # long-term fatigue over a site's sea states (reliability.fatigue_long_term)
    "quantity": {"long_name": "what the connection's stress range follows: rotation (top slope) or horizontal_load (force per tether)"},
    "bin_finite_seeds": {"units": "1", "long_name": "seeds of the bin that ran to the end without diverging"},
    "fatigue_damage_rate": {"units": "s-1", "long_name": "Miner's sum per second of counted record in the bin: mean over its seeds"},
    "bootstrap_fatigue_damage_rate": {"units": "s-1", "long_name": "bin's damage rate averaged over its seeds resampled with replacement"},
    "fatigue_damage_contribution": {"units": "1", "long_name": "share of the bin in the annual fatigue damage"},
    "annual_fatigue_damage": {"units": "year-1", "long_name": "long-term Miner's sum per year: sum over the bins of probability x damage rate"},
    "annual_fatigue_damage_low": {"units": "year-1", "long_name": "lower bootstrap bound of the long-term Miner's sum per year"},
    "annual_fatigue_damage_high": {"units": "year-1", "long_name": "upper bootstrap bound of the long-term Miner's sum per year"},
    "bootstrap_annual_fatigue_damage": {"units": "year-1", "long_name": "long-term Miner's sum per year from the bins' resampled seeds"},
    "fatigue_life": {"units": "year", "long_name": "fatigue life of the connection: 1 / long-term Miner's sum per year"},
    "fatigue_life_low": {"units": "year", "long_name": "lower bootstrap bound of the fatigue life"},
    "fatigue_life_high": {"units": "year", "long_name": "upper bootstrap bound of the fatigue life"},
    "fatigue_covered_probability": {"units": "1", "long_name": "probability of the bins whose damage enters the annual sum"},
    "fatigue_diverged_probability": {"units": "1", "long_name": "probability of the bins whose seeds all diverged (no damage counted)"},
    "straight_over_curved_fatigue_life": {"units": "1", "long_name": "fatigue life with straight tethers over that with curved tethers"},
    "straight_over_curved_fatigue_life_low": {"units": "1", "long_name": "lower bootstrap bound of the fatigue life ratio straight / curved"},
    "straight_over_curved_fatigue_life_high": {"units": "1", "long_name": "upper bootstrap bound of the fatigue life ratio straight / curved"},
}


def _ensemble_entries():
    """Names made by analysis.ensemble_statistics from the per-case ones."""
    entries = {}
    for name in ("amplification", "amplification_vs_straight", "phase_lead", "phase_lead_wave_peak", "lag_seconds", "straight_over_curved_surge_std", "straight_over_curved_surge_max"):
        base = VARIABLES[name]
        entries[f"{name}_low"] = {"units": base["units"], "long_name": f"lower confidence bound of the ensemble mean of: {base['long_name']}"}
        entries[f"{name}_high"] = {"units": base["units"], "long_name": f"upper confidence bound of the ensemble mean of: {base['long_name']}"}
    for name in ("restoring_force_max", "surge_max"):
        units = "N" if name.startswith("restoring") else "m"
        what = "the largest restoring force" if name.startswith("restoring") else "the largest surge"
        entries[f"{name}_gumbel_location"] = {"units": units, "long_name": f"Gumbel location of {what} per record"}
        entries[f"{name}_gumbel_scale"] = {"units": units, "long_name": f"Gumbel scale of {what} per record"}
        entries[f"{name}_most_probable_maximum"] = {"units": units, "long_name": f"most probable value of {what} per record (Gumbel mode)"}
        entries[f"{name}_fractile_maximum"] = {"units": units, "long_name": f"fractile (see attribute fractile) of {what} per record"}
        entries[f"{name}_exceedance_probability"] = {"units": "1", "long_name": f"probability that {what} per record exceeds the capacity"}
    return entries


VARIABLES.update(_ensemble_entries())


def attributes(name: str) -> dict:
    """Registry attributes of ``name``; unknown names are a programming error."""
    try:
        return dict(VARIABLES[name])
    except KeyError:
        raise KeyError(f"{name!r} is not in tlp_ti.dataset.VARIABLES; add it there with units and long_name") from None


def with_attributes(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` with the registry attributes on every variable and coordinate (in place)."""
    for name in ds.variables:
        ds[name].attrs.update(attributes(name))
    return ds


# How the command line tool shows in sys.argv[0]: its console script, or ``python -m tlp_ti``.
_COMMAND_LINE_PROGRAMS = ("tlp-ti", "tlp-ti.exe", "tlp-ti-script.py")


def command_line(call: str) -> str:
    """What is being run, for a file's history: the ``tlp-ti`` command line as typed (quoted as a
    shell would need it) when the command line tool is the entry point, ``call`` (the API call)
    otherwise."""
    program = sys.argv[0] if sys.argv else ""
    if os.path.basename(program) in _COMMAND_LINE_PROGRAMS or program.replace(os.sep, "/").endswith("tlp_ti/__main__.py"):
        return shlex.join(["tlp-ti", *sys.argv[1:]])
    return call


def history_line(what: str) -> str:
    """One line of a CF ``history`` attribute: ``YYYY-MM-DDTHH:MM:SSZ: what``, in UTC."""
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    return f"{now}: {what}"


def extend_history(previous, what: str) -> str:
    """The ``history`` of a file made from one with ``previous`` history: the old lines kept and
    a line for ``what`` appended (CF 2.6.2: an audit trail, oldest line first)."""
    previous = str(previous).rstrip("\n") if previous else ""
    return f"{previous}\n{history_line(what)}" if previous else history_line(what)


def with_version(what: str) -> str:
    """``what`` with the tlp_ti version that did it, as a history line names it."""
    from ._version import __version__

    return f"{what} (tlp_ti {__version__})"


def provenance(title: str, made_by: str, previous_history=None, references: str = REFERENCES) -> dict:
    """The CF global attributes of a file derived by an analysis: conventions, title, source,
    history and references. ``made_by``: what made it (:func:`command_line` of the API call),
    written with the date and the tlp_ti version as a line appended to ``previous_history``, the
    history of the file it was derived from (None: a line of its own)."""
    from ._version import __version__

    history = extend_history(previous_history, with_version(made_by))
    return {"Conventions": CONVENTIONS, "title": title, "source": f"tlp_ti {__version__}", "history": history, "references": references}


def _case_parameters(cases, packed) -> dict[str, np.ndarray]:
    def column(getter, dtype=float):
        return np.array([getter(c) for c in cases], dtype=dtype)

    speed = np.array([c.tether.wave_speed(c.sea.water_density) for c in cases])
    return {
        "tether_length": column(lambda c: c.tether.length),
        "tether_count": column(lambda c: c.tether.count, np.int32),
        "tether_mass_per_length": column(lambda c: c.tether.mass_per_length),
        "tether_diameter": column(lambda c: c.tether.diameter),
        "tether_tension": column(lambda c: c.tether.tension),
        "tether_added_mass_coefficient": column(lambda c: c.tether.added_mass_coefficient),
        "tether_drag_coefficient": column(lambda c: c.tether.drag_coefficient),
        "tether_wave_speed": speed,
        "tether_loading": column(lambda c: c.tether.loading, object),
        "tether_tension_model": column(lambda c: c.tether.tension_model, object),
        "tether_wave_cutoff": column(lambda c: c.tether.wave_cutoff),
        "tether_first_wave_point": column(first_wave_point, np.int32),
        "platform_waterplane_area": column(lambda c: c.platform.waterplane_area),
        "platform_preset": column(lambda c: c.platform.preset, object),
        "platform_diffraction": column(lambda c: c.platform.diffraction, object),
        "platform_wind_area": column(lambda c: c.platform.wind_area),
        "platform_wind_height": column(lambda c: c.platform.wind_height),
        "platform_wind_shape_coefficient": column(lambda c: c.platform.wind_shape_coefficient),
        "platform_drift": column(lambda c: c.platform.drift, object),
        "platform_drift_source": column(lambda c: c.platform.drift_table.source if c.platform.drift_table is not None else "", object),
        "platform_splash_zone": column(lambda c: c.platform.splash_zone, object),
        "platform_hydrodynamics": column(lambda c: c.platform.hydrodynamics, object),
        "platform_hydrodynamics_source": column(
            lambda c: c.platform.hydrodynamic_database.source if c.platform.hydrodynamics == "potential-flow" else "", object
        ),
        "platform_mass": column(lambda c: c.platform.mass),
        "platform_added_mass": column(lambda c: c.platform_added_mass),
        "platform_displaced_volume": column(lambda c: c.platform.displaced_volume),
        "platform_keel_depth": column(lambda c: c.platform.keel_depth),
        "sea_spectrum": column(lambda c: c.sea.spectrum, object),
        "sea_wave_height": column(lambda c: c.sea.wave_height),
        # listed components: their Hs = 4 sqrt(m0) and the highest one's period, which the statistics read as Tp
        "sea_significant_height": column(lambda c: 4 * math.sqrt(c.sea.spectral_variance) if c.sea.spectrum == "components" else c.sea.significant_height),
        "sea_peak_period": column(lambda c: c.sea.characteristic_period if c.sea.spectrum == "components" else c.sea.peak_period),
        "sea_gamma": column(lambda c: c.sea.resolved_gamma if c.sea.is_random else np.nan),
        "sea_seed": column(lambda c: c.sea.seed, np.int64),
        "sea_realization": column(lambda c: c.sea.realization, np.int64),
        "sea_random_amplitudes": column(lambda c: int(c.sea.random_amplitudes), np.int8),
        "sea_wave_grid_step": column(lambda c: c.sea.wave_grid_step),
        "sea_components": column(lambda c: c.sea.components_description(), object),
        "sea_wave_period": column(lambda c: c.sea.wave_period),
        "sea_wave_number": column(lambda c: c.sea.wave_number),
        "sea_water_depth": column(lambda c: c.sea.water_depth),
        "sea_water_density": column(lambda c: c.sea.water_density),
        "sea_ramp_duration": column(lambda c: c.sea.ramp_duration),
        "sea_displaced_kinematics": column(lambda c: int(c.sea.kinematics_displaced), np.int8),
        "current_surface_speed": column(lambda c: c.current.surface_speed),
        "current_keel_speed": column(lambda c: c.current.keel_speed),
        "current_keel_depth": column(lambda c: c.keel_depth),
        "current_shape": column(lambda c: c.current.resolved_shape, object),
        "current_profile": column(lambda c: c.current.description(), object),
        "current_wind_factor": column(lambda c: c.current.wind_factor),
        "current_wind_depth": column(lambda c: c.current.wind_depth),
        "wind_speed": column(lambda c: c.wind.speed),
        "wind_spectrum": column(lambda c: c.wind.spectrum, object),
        "wind_profile": column(lambda c: c.wind.resolved_profile, object),
        "wind_seed": column(lambda c: c.wind.seed, np.int64),
        "wind_air_density": column(lambda c: c.wind.air_density),
        "motion_mean_offset": column(lambda c: c.motion.mean_offset),
        "motion_amplitude": column(lambda c: c.motion.amplitude),
        "motion_period": column(lambda c: c.motion.period),
        "motion_ramp_duration": column(lambda c: c.motion.ramp_duration),
        "solver_nodes": column(lambda c: c.segments, np.int32),
        "solver_cfl": column(lambda c: c.solver.cfl),
        "solver_time_step": packed.time_step.copy(),
        "solver_courant_number": speed * packed.time_step / column(lambda c: c.node_spacing),
        "initial_surge": column(lambda c: c.initial.surge),
        "initial_surge_velocity": column(lambda c: c.initial.surge_velocity),
    }


def _element_variables(cases) -> dict[str, np.ndarray]:
    n_elements = max(len(c.platform.elements) for c in cases)
    fields = {
        "element_x": "x",
        "element_depth": "depth",
        "element_volume": "volume",
        "element_area": "area",
        "element_drag_coefficient": "drag_coefficient",
        "element_inertia_coefficient": "inertia_coefficient",
    }
    out = {}
    for name, attribute in fields.items():
        table = np.full((len(cases), n_elements), np.nan)
        for index, case in enumerate(cases):
            values = [getattr(e, attribute) for e in case.platform.elements]
            table[index, : len(values)] = values
        out[name] = table
    return out


def _summary(values):
    """A scalar attribute when all cases agree, else the sorted distinct values."""
    distinct = np.unique(np.asarray(values))
    return distinct[0].item() if distinct.size == 1 else distinct


def _history_variables(raw, count_tension) -> dict:
    packed = raw.packed
    n_cases, n_models = len(packed.cases), len(packed.models)
    samples = raw.samples.reshape(n_cases, n_models, packed.n_samples, layout.N_OUTPUT).astype(np.float64)
    row_status = raw.status.reshape(n_cases, n_models)
    diverged_time = np.full((n_cases, n_models), np.nan)
    for case_index, model_index in zip(*np.nonzero(row_status)):
        finite = np.isfinite(samples[case_index, model_index, :, layout.O_SURGE])
        first_bad = int(np.argmin(finite)) if not finite.all() else packed.n_samples - 1
        diverged_time[case_index, model_index] = first_bad * packed.history_interval
    dims = ("case", "model", "time")
    return {
        "surge": (dims, samples[..., layout.O_SURGE]),
        "surge_velocity": (dims, samples[..., layout.O_SURGE_VELOCITY]),
        "top_slope": (dims, samples[..., layout.O_TOP_SLOPE]),
        "restoring_force": (dims, _restoring_force(packed, count_tension, samples)),
        "hydrodynamic_force": (dims, samples[..., layout.O_HYDRODYNAMIC_FORCE]),
        "mechanical_energy": (dims, samples[..., layout.O_ENERGY]),
        "sea_surface_elevation": (
            ("case", "time"),
            np.stack([sea_surface_elevation(c, packed.times, e) for c, e in zip(packed.cases, packed.elevation_tables)]),
        ),
        "divergence_time": (("case", "model"), diverged_time),
        **_setdown_variables(packed, samples),
        **_wind_and_drift_variables(packed, samples),
    }


def _wind_and_drift_variables(packed, samples) -> dict:
    """The wind's and the wave drift's force histories, for batches that have them: the drift as
    the kernels take it (faded in with the sea), the wind's drag on the relative velocity at the
    recorded (mid-step) surge velocity, its gusts as the kernels read them from the wave table."""
    from .engine.batch import gust_series, wind_element
    from .physics.sea import hermite

    cases, times = packed.cases, packed.times
    winds = [wind_element(c) for c in cases]
    drifts = [c.platform.drift != "none" for c in cases]
    out = {}
    if any(w is not None for w in winds):
        force = np.full(samples.shape[:3], np.nan)
        for index, (case, wind) in enumerate(zip(cases, winds)):
            if wind is None:
                force[index] = 0.0
                continue
            drag, mean = wind
            speed = np.full(times.shape, mean)
            table = packed.wave_tables[index]
            if table is not None:
                series = gust_series(case)
                speed = speed + case.sea.ramp(times) * hermite(table[series], table[series + 1], case.sea.wave_grid_step, times)
            for model_index, model in enumerate(packed.models):
                if model != "prescribed":
                    relative = speed - samples[index, model_index, :, layout.O_SURGE_VELOCITY]
                    force[index, model_index] = drag * np.abs(relative) * relative
        out["wind_force"] = (("case", "model", "time"), force)
    if any(drifts):
        force = np.zeros((len(cases), times.size))
        for index, case in enumerate(cases):
            ramp = case.sea.ramp(times)
            drift = packed.drift_tables[index] if packed.drift_tables else None
            if drift is not None:
                force[index] = ramp * hermite(drift[0], drift[1], case.sea.wave_grid_step, times)
            else:
                force[index] = ramp * packed.row_float[index * len(packed.models), layout.F_STEADY_FORCE]
        out["drift_force"] = (("case", "time"), force)
    return out


def _setdown_cases(packed) -> np.ndarray:
    return np.array([c.tether.tension_model == "setdown" for c in packed.cases])


def _restoring_force(packed, count_tension, samples) -> np.ndarray:
    """n T y_z(L): the slope scaled by the constant n T, or with the set-down by n T(t)."""
    force = count_tension[:, None, None] * samples[..., layout.O_TOP_SLOPE]
    setdown = _setdown_cases(packed)
    if setdown.any():
        count = np.array([c.tether.count for c in packed.cases], dtype=float)[:, None, None]
        varying = count * samples[..., layout.O_TENSION] * samples[..., layout.O_TOP_SLOPE]
        force = np.where(setdown[:, None, None], varying, force)
    return force


def _setdown_variables(packed, samples) -> dict:
    """The tension per tether and the set-down over time, for batches with the set-down."""
    if not _setdown_cases(packed).any():
        return {}
    length = np.array([c.tether.length for c in packed.cases], dtype=float)[:, None, None]
    surge = samples[..., layout.O_SURGE]
    setdown = surge * surge / (length + np.sqrt(length * length - surge * surge))
    return {"tension": (("case", "model", "time"), samples[..., layout.O_TENSION]), "set_down": (("case", "model", "time"), setdown)}


def _statistics_variables(raw, count_tension) -> dict:
    from .engine.collectors import STATISTIC_CHANNELS

    packed = raw.packed
    stats = raw.statistics
    n_cases, n_models = len(packed.cases), len(packed.models)
    shape = (n_cases, n_models)
    data = {}
    for index, name in enumerate(STATISTIC_CHANNELS):
        for suffix, values in (("mean", stats.mean), ("std", stats.std), ("min", stats.minimum), ("max", stats.maximum)):
            data[f"{name}_{suffix}"] = (("case", "model"), values[:, index].reshape(shape))
    scale = count_tension[:, None]
    slope = {suffix: data[f"top_slope_{suffix}"][1] for suffix in ("mean", "std", "min", "max")}
    # n T > 0: the restoring force's statistics are the slope's, scaled
    for suffix, values in slope.items():
        data[f"restoring_force_{suffix}"] = (("case", "model"), scale * values)
    if stats.setdown:
        from .engine.collectors import SETDOWN_CHANNELS

        setdown = _setdown_cases(packed)[:, None]
        count = np.array([c.tether.count for c in packed.cases], dtype=float)[:, None]
        first = len(STATISTIC_CHANNELS)
        for suffix, values in (("mean", stats.mean), ("std", stats.std), ("min", stats.minimum), ("max", stats.maximum)):
            tension = values[:, first + SETDOWN_CHANNELS.index("tension")].reshape(shape)
            force = values[:, first + SETDOWN_CHANNELS.index("tether_force")].reshape(shape)
            data[f"tension_{suffix}"] = (("case", "model"), tension)
            data[f"restoring_force_{suffix}"] = (("case", "model"), np.where(setdown, count * force, data[f"restoring_force_{suffix}"][1]))
    dims = ("case", "model", "spectral_time")
    decimated = stats.decimated.reshape(n_cases, n_models, stats.n_decimated, 2)
    data["surge_series"] = (dims, decimated[..., 0])
    data["top_slope_series"] = (dims, decimated[..., 1])
    first_bad = stats.first_bad.reshape(shape)
    data["divergence_time"] = (("case", "model"), np.where(first_bad >= 0, first_bad * packed.history_interval, np.nan))
    first = stats.first
    elevation = [sea_surface_elevation(c, packed.times[first:], e) for c, e in zip(packed.cases, packed.elevation_tables)]
    data["sea_surface_elevation_std"] = (("case",), np.array([np.std(e, ddof=1) for e in elevation]))
    data["sea_surface_elevation_max"] = (("case",), np.array([np.max(e) for e in elevation]))
    return data


def _cycle_variables(raw, tension) -> tuple[dict, dict]:
    """Variables and coordinates of the rainflow counts (engine.collectors.CycleCollector); NaN
    for a row that diverged or whose counting overflowed."""
    packed, cycles = raw.packed, raw.cycles
    n_cases, n_models = len(packed.cases), len(packed.models)
    bad = ((raw.status != 0) | cycles.overflow).reshape(n_cases, n_models)
    data, coords = {}, {}
    for index, name in enumerate(("top_slope", "tether_force")):
        edges = cycles.edges[index]
        centres = np.sqrt(edges[:-1] * edges[1:])
        centres[0], centres[-1] = edges[1] / 2.0, edges[-2]
        coords[f"{name}_range"] = centres
        coords[f"{name}_range_bounds"] = ((f"{name}_range", "range_bound"), np.stack([edges[:-1], edges[1:]], axis=1))
        dims = ("case", "model", f"{name}_range")
        for variable, values in ((f"{name}_cycles", cycles.histograms[:, index]), (f"{name}_range_sum", cycles.histograms[:, 2 + index])):
            data[variable] = (dims, np.where(bad[..., None], np.nan, values.reshape(n_cases, n_models, -1)))
    for name, values in (("full_cycles", cycles.full_cycles), ("half_cycles", cycles.half_cycles)):
        data[name] = (("case", "model"), np.where(bad, np.nan, values.reshape(n_cases, n_models)))
    exponents = cycles.exponents
    moments = cycles.moments.reshape(n_cases, n_models, -1)
    slope = (moments / cycles.counting.reference_cycles) ** (1.0 / exponents)
    slope = np.where(bad[..., None], np.nan, slope)
    coords["wohler_exponent"] = exponents
    dims = ("case", "model", "wohler_exponent")
    data["top_slope_equivalent_range"] = (dims, slope)
    data["tether_force_equivalent_range"] = (dims, tension[:, None, None] * slope)
    # every cycle, for the damage of any S-N curve without binning (reliability.fatigue)
    coords["cycle"] = np.arange(cycles.cycle_ranges.shape[1], dtype=np.int64)
    dims = ("case", "model", "cycle")
    for name, values in (("top_slope_cycle_range", cycles.cycle_ranges), ("cycle_weight", cycles.cycle_weights)):
        data[name] = (dims, np.where(bad[..., None], np.nan, values.reshape(n_cases, n_models, -1)))
    return data, coords


def sea_surface_elevation(case, times, elevation_table=None) -> np.ndarray:
    """Wave elevation (m) at the platform's reference point x = 0 at ``times``: the regular wave's
    ``a r(t) cos(-w t)``, or the random sea's synthesised record (cubic Hermite between its grid
    points, exact on them), with the sea's fade-in ramp. ``elevation_table`` is the record of a
    run (``PackedBatch.elevation_tables``); without it the sea is synthesised for a run that
    ends at the last time."""
    from .physics.sea import hermite

    times = np.asarray(times, dtype=float)
    sea = case.sea
    if not sea.is_random:
        return sea.amplitude * sea.ramp(times) * np.cos(-sea.angular_frequency * times)
    if elevation_table is None:
        synthesis = sea.synthesis(float(times[-1]))
        elevation_table = synthesis.elevation(int(math.ceil(times[-1] / sea.wave_grid_step)) + 2)
    value, rate = elevation_table
    return sea.ramp(times) * hermite(value, rate, sea.wave_grid_step, times)


def build_dataset(raw, history: str | None = None) -> xr.Dataset:
    """Dataset of one batch run (:class:`tlp_ti.engine.RawResult`): time histories, or in
    statistics mode the per-case, per-model statistics and decimated series."""
    import taichi

    from ._version import __version__

    packed = raw.packed
    cases, models = packed.cases, packed.models
    n_cases, n_models = len(cases), len(models)
    row_status = raw.status.reshape(n_cases, n_models).astype(np.int8)
    count_tension = np.array([c.tether.count * c.tether.tension for c in cases], dtype=float)
    statistics_mode = raw.samples is None
    data = _statistics_variables(raw, count_tension) if statistics_mode else _history_variables(raw, count_tension)
    data["model_status"] = (("case", "model"), row_status)
    data["status"] = (("case",), row_status.max(axis=1))
    for name, table in _element_variables(cases).items():
        data[name] = (("case", "element"), table)

    coords = {"case": np.arange(n_cases, dtype=np.int64), "model": np.array(models, dtype=object)}
    if statistics_mode:
        coords["spectral_time"] = raw.statistics.decimated_times
    else:
        coords["time"] = packed.times
    if len(packed.snapshot_samples):
        coords["snapshot"] = np.arange(len(packed.snapshot_samples), dtype=np.int64)
        coords["snapshot_time"] = ("snapshot", packed.snapshot_samples * packed.history_interval)
        data["tether_displacement"] = (("case", "model", "snapshot", "z"), _snapshots_on_common_grid(raw))
        max_nodes = max(c.segments for c in cases)
        z = np.linspace(0.0, 1.0, max_nodes + 1)
        coords["z"] = z
        coords["height_above_anchor"] = (("case", "z"), np.outer([c.tether.length for c in cases], z))
    for name, values in _case_parameters(cases, packed).items():
        coords[name] = ("case", values)
    if raw.cycles is not None:
        cycle_data, cycle_coords = _cycle_variables(raw, np.array([c.tether.tension for c in cases], dtype=float))
        data.update(cycle_data)
        coords.update(cycle_coords)

    ds = xr.Dataset(data, coords=coords)
    for name in list(ds.variables):
        ds[name].attrs.update(attributes(name))

    ds.attrs.update(
        {
            "Conventions": CONVENTIONS,
            "title": "Coupled surge of a tension-leg platform and its tethers",
            "source": f"tlp_ti {__version__} ({raw.engine} engine, Taichi {'.'.join(map(str, taichi.__version__))}, arch {raw.arch})",
            "history": history_line(with_version(history or command_line("tlp_ti.simulate"))),
            "references": REFERENCES,
            "comment": (
                "Surge positive along the wave and current direction x. restoring_force = n T dy/dz(L): "
                "positive values pull the platform towards -x. Depths are positive downwards."
            ),
            "solver_scheme": (
                "leapfrog for tethers with implicit mid-step quadratic drag; top half-cell lumped with the "
                "platform (second-order top slope); platform leapfrog with linearised-implicit Morison drag"
            ),
            "solver_engine": raw.engine,
            "solver_arch": raw.arch,
            "solver_precision": "float64" if raw.packed.row_float.dtype == np.float64 else "float32",
            "history_interval": packed.history_interval,
            "duration": packed.duration,
            "output_mode": "statistics" if statistics_mode else "history",
            "wall_seconds": raw.wall_seconds,
        }
    )
    if statistics_mode:
        ds.attrs["statistics_start"] = raw.statistics.first * packed.history_interval
    if raw.cycles is not None:
        ds.attrs.update(
            cycle_counting_start=raw.cycles.start_time,
            cycle_counting_duration=raw.cycles.duration,
            cycle_gate=raw.cycles.counting.gate,
            cycle_reference_cycles=raw.cycles.counting.reference_cycles,
        )
    return _summarise_solver(ds)


def _summarise_solver(ds: xr.Dataset) -> xr.Dataset:
    ds.attrs["solver_dt"] = _summary(ds["solver_time_step"].values)
    ds.attrs["solver_nodes"] = _summary(ds["solver_nodes"].values)
    ds.attrs["solver_cfl"] = _summary(ds["solver_cfl"].values)
    return ds


# Per-case flags a batch holds only where one of its cases needs them (simulate adds
# sea_beyond_breaking where a case's sea.breaking is "flag"): a part without one has none of its
# cases flagged, so the merged flag is 0 there, whichever cases the parts were cut into.
FLAGS_OF_SOME_BATCHES = ("sea_beyond_breaking",)


def concatenate_cases(parts) -> xr.Dataset:
    """One Dataset from sub-batch Datasets of the same run (or a campaign's chunks), cases
    renumbered in order, attributes from the first part and the registry."""
    parts = list(parts)
    for name in FLAGS_OF_SOME_BATCHES:
        dtype = next((part[name].dtype for part in parts if name in part.variables), None)
        if dtype is not None:
            parts = [part if name in part.variables else part.assign({name: ("case", np.zeros(part.sizes["case"], dtype=dtype))}) for part in parts]
    combined = xr.concat(parts, dim="case", data_vars="minimal", coords="minimal", compat="override", join="outer")
    combined = combined.assign_coords(case=np.arange(combined.sizes["case"], dtype=np.int64))
    combined.attrs = dict(parts[0].attrs)
    combined.attrs["wall_seconds"] = float(sum(p.attrs.get("wall_seconds", 0.0) for p in parts))
    for name in combined.variables:
        combined[name].attrs = dict(attributes(name))
    return _summarise_solver(combined)


def _snapshots_on_common_grid(raw) -> np.ndarray:
    packed = raw.packed
    cases, models = packed.cases, packed.models
    max_nodes = max(c.segments for c in cases)
    common = np.linspace(0.0, 1.0, max_nodes + 1)
    out = np.full((len(cases), len(models), len(packed.snapshot_samples), max_nodes + 1), np.nan)
    for case_index, case in enumerate(cases):
        nodes = case.segments
        own = np.linspace(0.0, 1.0, nodes + 1)
        for model_index in range(len(models)):
            row = case_index * len(models) + model_index
            for slot in range(len(packed.snapshot_samples)):
                values = raw.snapshots[row, slot, : nodes + 1]
                out[case_index, model_index, slot] = values if nodes == max_nodes else np.interp(common, own, values)
    return out


# Written uncompressed even where a file is compressed: a random sea's decimated series are
# noise to zlib (with the shuffle filter it saves 18 % of them at five times the write time, the
# bulk of a campaign's results.nc).
INCOMPRESSIBLE = frozenset({"surge_series", "top_slope_series"})


def _encoding(ds: xr.Dataset, compress: bool = True) -> dict:
    # CF-1.11 section 7.1: a boundary variable has no _FillValue either.
    bounds = {variable.attrs["bounds"] for variable in ds.variables.values() if "bounds" in variable.attrs}
    encoding = {}
    for name, variable in ds.variables.items():
        if variable.dtype.kind in "OUS":
            # Variable-length strings: an encoding inherited from a file read back (a chunk's
            # '<U4') would otherwise cut longer values of a merged file to that width.
            encoding[name] = {"dtype": str}
        if variable.dtype.kind in "fiu" and variable.ndim > 0:
            encoding[name] = {"zlib": True, "complevel": 4} if compress and name not in INCOMPRESSIBLE else {"zlib": False}
            # CF-1.11 section 2.5.1: a coordinate variable has no missing values, so no _FillValue
            # (xarray gives every float variable one unless told not to).
            if name in ds.dims or name in bounds:
                encoding[name]["_FillValue"] = None
    return encoding


class ResultsFileError(ParameterError):
    """A file that is not a NetCDF file tlp_ti can read: not NetCDF at all, damaged, or declaring
    more than can be loaded. Bad input (exit code 2 from the command line), unlike an OSError."""


class NetCDFWriteError(OSError):
    """Writing a NetCDF file failed, in the system or in the netCDF library (which reports a full
    disk as "NetCDF: HDF error", a RuntimeError); the message names the file and no part of it is
    left behind."""


# errno values whose cause the user can fix, and what to look at.
_WRITE_HINTS = {
    errno.ENOSPC: "the disk is full",
    errno.EDQUOT: "the disk quota is used up",
    errno.EACCES: "the folder is not writable",
    errno.EROFS: "the file system is read-only",
}


def file_digest(path) -> tuple[int, str]:
    """Size in bytes and sha256 (hexadecimal) of the file, read a block at a time."""
    import hashlib

    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        while block := handle.read(2**20):
            digest.update(block)
        return handle.tell(), digest.hexdigest()


@contextlib.contextmanager
def atomic_output(path):
    """Yield a temporary path in ``path``'s folder; rename it to ``path`` if the block succeeds,
    remove it if not. A reader never sees a half-written file; a failure leaves none behind."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.exists():
        raise FileNotFoundError(errno.ENOENT, f"output folder {str(folder)!r} does not exist", str(path))
    if not folder.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, f"{str(folder)!r} is a file, not an output folder", str(path))
    if path.is_dir():
        # Found before writing: the rename at the end would fail only after the whole file was written.
        raise IsADirectoryError(errno.EISDIR, "is a folder, not a file that can be written", str(path))
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    os.close(handle)
    try:
        yield temporary
        # mkstemp makes the file private; give it the permissions an ordinary new file would have.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def _is_netcdf_library_error(error: BaseException) -> bool:
    # netCDF4 raises the library's own codes as RuntimeError("NetCDF: ...") or, when opening a
    # file, as OSError with the (negative) netCDF code for errno.
    if isinstance(error, RuntimeError):
        return str(error).startswith("NetCDF:")
    return isinstance(error, OSError) and isinstance(error.errno, int) and error.errno < 0


def write_netcdf(ds: xr.Dataset, path, compress: bool = True) -> Path:
    """Write ``ds`` to ``path`` (netCDF4, zlib-compressed unless ``compress=False``; the random
    sea's decimated series never, see INCOMPRESSIBLE) through a temporary file renamed at the end.

    Raises :class:`NetCDFWriteError` (an OSError) naming ``path`` when the system or the netCDF
    library fails while writing, IsADirectoryError if ``path`` is a folder and FileNotFoundError
    if its folder does not exist; in every case nothing is left at ``path`` or beside it.
    """
    path = Path(path)
    encoding = _encoding(ds, compress)
    with atomic_output(path) as temporary:
        try:
            if any(variable.chunks is not None for variable in ds.variables.values()):
                ds.to_netcdf(temporary, engine="netcdf4", encoding=encoding)
            else:
                _write_loaded(ds, temporary, encoding)
        except (OSError, RuntimeError) as error:
            if isinstance(error, NetCDFWriteError) or not (isinstance(error, OSError) or _is_netcdf_library_error(error)):
                raise
            raise _write_error(path, error) from error
    return path


def _write_error(path: Path, error: OSError | RuntimeError) -> NetCDFWriteError:
    if _is_netcdf_library_error(error):
        detail = error.strerror if isinstance(error, OSError) else str(error)
        return NetCDFWriteError(errno.EIO, f"{path} could not be written: {detail} in the netCDF library (is the disk full?)")
    hint = _WRITE_HINTS.get(error.errno)
    message = f"{path} could not be written: {error.strerror or error}" + (f" ({hint})" if hint else "")
    return NetCDFWriteError(error.errno, message) if error.errno is not None else NetCDFWriteError(message)


def _write_loaded(ds: xr.Dataset, path, encoding: dict):
    """What ``ds.to_netcdf(path, engine="netcdf4", encoding=encoding)`` writes, for variables held
    in memory, through the same xarray store, given its lock: to_netcdf asks Dask which scheduler
    would write, and importing Dask and dask.distributed for that takes longer than writing a
    small file."""
    from xarray.backends import NetCDF4DataStore
    from xarray.backends.netCDF4_ import NETCDF4_PYTHON_LOCK

    store = NetCDF4DataStore.open(str(path), mode="w", format="NETCDF4", lock=NETCDF4_PYTHON_LOCK)
    try:
        ds.dump_to_store(store, encoding=encoding)
    finally:
        store.close()


def _declared_sizes(path: str) -> tuple[dict[str, int], dict[str, int]]:
    """The dimension sizes and each variable's size in bytes as the file's header declares them,
    read without reading any data."""
    import netCDF4

    with netCDF4.Dataset(path, "r") as header:
        sizes = {name: len(dimension) for name, dimension in header.dimensions.items()}
        declared = {}
        for name, variable in header.variables.items():
            # Variable-length strings (and other variable-length types) take at least a pointer
            # per value once loaded.
            itemsize = np.dtype(variable.dtype).itemsize if isinstance(variable.dtype, np.dtype) else 8
            declared[name] = math.prod(variable.shape) * itemsize
    return sizes, declared


def _damaged(path: str, error: BaseException) -> ResultsFileError:
    if isinstance(error, OSError) and error.strerror:
        reason = error.strerror
    else:
        reason = str(error) if _is_netcdf_library_error(error) else f"{type(error).__name__}: {error}"
    return ResultsFileError(path, reason, "a NetCDF file that tlp_ti or xarray can read (the file is not NetCDF or is damaged)")


def open_results(path, lazy: bool = False, max_sizes: dict[str, int] | None = None) -> xr.Dataset:
    """Open a tlp_ti NetCDF file (loaded into memory, file closed). Times stay float seconds from
    the start of the simulation, as :func:`tlp_ti.simulate` returns them, not dates counted from
    the nominal :data:`SIMULATION_EPOCH`. ``lazy=True``: the variables stay in the file as Dask
    arrays, one block per variable, read when computed (the file stays open).

    Before anything is read the header's sizes are checked: a dimension longer than its limit in
    ``max_sizes`` (name -> largest size), or more declared data than the machine's memory (for
    ``lazy``, in the dimension coordinates xarray reads at once), raises
    :class:`ResultsFileError`, as does a file that is not NetCDF or cannot be decoded. A missing
    or unreadable file raises the OSError of the system.
    """
    path = os.fspath(path)
    if os.path.isdir(path):
        raise IsADirectoryError(errno.EISDIR, "is a folder, not a NetCDF file", path)
    try:
        sizes, declared = _declared_sizes(path)
    except OSError as error:
        if not _is_netcdf_library_error(error):
            raise
        raise _damaged(path, error) from None
    for name, limit in (max_sizes or {}).items():
        if sizes.get(name, 0) > limit:
            raise ResultsFileError(f"{path}: dimension {name}", sizes[name], f"at most {limit} long (its header declares more than any campaign holds)")
    loaded = sum(size for name, size in declared.items() if not lazy or name in sizes)
    from .engine.preflight import available_memory

    memory = available_memory()
    if memory is not None and loaded > memory:
        raise ResultsFileError(
            path, f"{loaded / 2**30:.3g} GiB declared", f"at most this machine's memory ({memory / 2**30:.3g} GiB) to be loaded"
        )
    try:
        if lazy:
            return xr.open_dataset(path, engine="netcdf4", decode_times=False, decode_timedelta=False, chunks={})
        with xr.open_dataset(path, engine="netcdf4", decode_times=False, decode_timedelta=False) as ds:
            return ds.load()
    except (OSError, RuntimeError) as error:
        if not _is_netcdf_library_error(error):
            raise
        raise _damaged(path, error) from None
    except (ValueError, TypeError, KeyError, IndexError, OverflowError) as error:
        # xarray's decoding of a header it cannot make sense of (a coordinate named like a
        # dimension it does not span, attributes of the wrong type)
        raise _damaged(path, error) from None
