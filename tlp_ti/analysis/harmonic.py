"""Analysis of simulation Datasets (Dataset in, Dataset out).

Phase convention: a harmonic ``x(t) = mean + amplitude cos(w t - phase)``; ``phase_lead`` of a
signal over another is (their phase difference) / (2 pi) in periods, positive when the first
signal reaches its maximum earlier.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .dataset import attributes


def harmonic_fit(time, signal, frequency: float, axis: int = -1):
    """Least-squares fit of ``mean + a cos(w t) + b sin(w t)`` with ``w = 2 pi frequency``.

    Returns ``(mean, amplitude, phase)`` with ``signal ~ mean + amplitude cos(w t - phase)``;
    works along ``axis`` of an n-d ``signal``.
    """
    time = np.asarray(time, dtype=float)
    signal = np.moveaxis(np.asarray(signal, dtype=float), axis, -1)
    omega = 2.0 * np.pi * frequency
    design = np.stack([np.ones_like(time), np.cos(omega * time), np.sin(omega * time)], axis=1)
    flat = signal.reshape(-1, time.size)
    coefficients, *_ = np.linalg.lstsq(design, flat.T, rcond=None)
    mean, a, b = (c.reshape(signal.shape[:-1]) for c in coefficients)
    return mean, np.hypot(a, b), np.arctan2(b, a)


def phase_lead(phase_signal, phase_reference):
    """Lead of a signal over a reference, in periods, wrapped into (-1/2, 1/2]."""
    from .statistics import wrap_periods

    return wrap_periods(np.subtract(phase_reference, phase_signal) / (2.0 * np.pi))


def _case_windows(ds: xr.Dataset, periods: np.ndarray, window, last_periods):
    """(start, stop) per case: ``window`` for all, or the last ``last_periods`` periods of each
    case, or by default the last third of the run."""
    end = float(ds["time"].values[-1])
    if window is not None and last_periods is not None:
        raise ValueError("give window or last_periods, not both")
    if last_periods is not None:
        return [(max(0.0, end - last_periods * p), end) for p in periods]
    if window is None:
        window = (end * 2.0 / 3.0, end)
    start, stop = float(window[0]), float(window[1])
    if not 0.0 <= start < stop:
        raise ValueError(f"analysis window must satisfy 0 <= start < stop, got {window!r}")
    return [(start, stop)] * len(periods)


def harmonic_response(ds: xr.Dataset, period, window=None, last_periods: float | None = None) -> xr.Dataset:
    """Harmonic fit at ``period`` (s; a number or a per-case DataArray) of ``surge / L`` and of
    ``top_slope`` over the steady-state window: ``window`` (start, stop) in s for every case, or
    the last ``last_periods`` periods of each case; by default the last third of the run.

    Returns per (case, model): ``surge_ratio_mean``, ``surge_ratio_amplitude``, ``top_slope_mean``,
    ``top_slope_amplitude``, ``amplification`` (slope amplitude / (Y/L) amplitude: the restoring
    force over its straight-tether value) and ``phase_lead`` (periods) of the slope, hence of the
    restoring force, over the surge; ``window_start`` and ``window_stop`` per case.
    """
    periods = xr.DataArray(period).broadcast_like(ds["case"]).values.astype(float)
    windows = _case_windows(ds, periods, window, last_periods)
    ratio_all = (ds["surge"] / ds["tether_length"]).transpose("case", "model", "time")
    slope_all = ds["top_slope"].transpose("case", "model", "time")
    shape = (ds.sizes["case"], ds.sizes["model"])
    out = {name: np.full(shape, np.nan) for name in ("rm", "ra", "rp", "sm", "sa", "sp")}
    for index, (p, (start, stop)) in enumerate(zip(periods, windows)):
        ratio = ratio_all.isel(case=index).sel(time=slice(start, stop))
        slope = slope_all.isel(case=index).sel(time=slice(start, stop))
        t = ratio["time"].values
        out["rm"][index], out["ra"][index], out["rp"][index] = harmonic_fit(t, ratio.values, 1.0 / p)
        out["sm"][index], out["sa"][index], out["sp"][index] = harmonic_fit(t, slope.values, 1.0 / p)
    dims = ("case", "model")
    result = xr.Dataset(
        {
            "surge_ratio_mean": (dims, out["rm"]),
            "surge_ratio_amplitude": (dims, out["ra"]),
            "top_slope_mean": (dims, out["sm"]),
            "top_slope_amplitude": (dims, out["sa"]),
            "amplification": (dims, out["sa"] / out["ra"]),
            "phase_lead": (dims, phase_lead(out["sp"], out["rp"])),
            "window_start": ("case", np.array([w[0] for w in windows])),
            "window_stop": ("case", np.array([w[1] for w in windows])),
        },
        coords={"case": ds["case"], "model": ds["model"]},
    )
    return _with_attributes(result)


def _with_attributes(result: xr.Dataset) -> xr.Dataset:
    for name in result.variables:
        result[name].attrs.update(attributes(name))
    return result


def steady_state_summary(ds: xr.Dataset, period, window=None) -> xr.Dataset:
    """The paper's comparisons, curved against straight, over the steady-state window
    (default: the last third of the run).

    Adds to :func:`harmonic_response`: per (case, model) ``surge_max`` over the whole run,
    ``steady_surge_max`` and ``steady_surge_mean`` over the window, ``overshoot`` (their ratio,
    surge_max / steady_surge_max) and ``restoring_force_amplitude``; per case, where both
    models ran, ``straight_over_curved_mean_surge``, ``straight_over_curved_steady_max_surge``
    and ``straight_over_curved_surge_amplitude``.
    """
    result = harmonic_response(ds, period, window=window)
    surge = ds["surge"]
    steady_max = np.full((ds.sizes["case"], ds.sizes["model"]), np.nan)
    steady_mean = np.full_like(steady_max, np.nan)
    for index in range(ds.sizes["case"]):
        steady = surge.isel(case=index).sel(
            time=slice(float(result.window_start[index]), float(result.window_stop[index]))
        )
        steady_max[index] = steady.max("time").values
        steady_mean[index] = steady.mean("time").values
    dims = ("case", "model")
    result["surge_max"] = (dims, surge.max("time").transpose("case", "model").values)
    result["steady_surge_max"] = (dims, steady_max)
    result["steady_surge_mean"] = (dims, steady_mean)
    result["overshoot"] = result["surge_max"] / result["steady_surge_max"]
    result["restoring_force_amplitude"] = ds["tether_count"] * ds["tether_tension"] * result["top_slope_amplitude"]
    models = list(ds["model"].values)
    if "curved" in models and "straight" in models:
        for name, source in (
            ("straight_over_curved_mean_surge", "steady_surge_mean"),
            ("straight_over_curved_steady_max_surge", "steady_surge_max"),
            ("straight_over_curved_surge_amplitude", "surge_ratio_amplitude"),
        ):
            result[name] = result[source].sel(model="straight", drop=True) / result[source].sel(model="curved", drop=True)
    return _with_attributes(result)


def frequency_response(ds: xr.Dataset, last_periods: float = 2.0) -> xr.Dataset:
    """Amplification and phase lead against the period of a ``prescribed``-model batch whose
    cases differ in ``motion.period``: the same fit at each case's own period over its last
    ``last_periods`` periods, with ``period`` as the dimension."""
    if "prescribed" not in list(ds["model"].values):
        raise ValueError("frequency_response needs a run of the 'prescribed' model")
    prescribed = ds.sel(model=["prescribed"])
    response = harmonic_response(prescribed, prescribed["motion_period"], last_periods=last_periods)
    response = response.sel(model="prescribed", drop=True)
    response = response.assign_coords(period=("case", ds["motion_period"].values)).swap_dims(case="period")
    response = response.drop_vars("case").sortby("period")
    response["restoring_force_amplitude"] = (
        ("period",),
        (ds["tether_count"] * ds["tether_tension"]).values[np.argsort(ds["motion_period"].values)]
        * response["top_slope_amplitude"].values,
    )
    return _with_attributes(response)


# Case coordinates that identify a realization rather than a parameter combination.
REALIZATION_COORDINATES = ("sea_realization",)


def random_sea_statistics(ds: xr.Dataset, spinup: float = 0.0, segment_duration: float | None = None) -> xr.Dataset:
    """Per-case statistics of a random-sea run (statistics mode, or histories from ``spinup`` on).

    Per case and model: ``surge_mean``, ``surge_std``, ``surge_max``, ``top_slope_std``,
    ``restoring_force_std``, ``restoring_force_max``. Per case: ``amplification`` = std of the top
    slope / std of Y/L in the curved run; ``amplification_vs_straight`` = curved / straight
    restoring-force std; from the transfer function Y/L -> slope of the curved run (Welch):
    ``phase_lead`` at the surge spectrum's peak and ``phase_lead_energy_weighted`` (periods,
    positive: the restoring force first), ``phase_lead_wave_peak`` at the sea's peak frequency
    1/Tp, ``lag_seconds`` of the cross-correlation (positive: the
    force first); ``straight_over_curved_surge_std`` and ``..._surge_max``; ``status``.
    """
    from . import statistics

    if "surge_std" in ds:
        summary = ds[["surge_mean", "surge_std", "surge_max", "top_slope_std", "restoring_force_std", "restoring_force_max"]]
        surge_series, slope_series = ds["surge_series"], ds["top_slope_series"]
        surge_series = surge_series.rename(spectral_time="time")
        slope_series = slope_series.rename(spectral_time="time")
    else:
        window = ds.sel(time=slice(spinup, None))
        summary = xr.Dataset(
            {
                "surge_mean": window.surge.mean("time"),
                "surge_std": window.surge.std("time", ddof=1),
                "surge_max": window.surge.max("time"),
                "top_slope_std": window.top_slope.std("time", ddof=1),
                "restoring_force_std": window.restoring_force.std("time", ddof=1),
                "restoring_force_max": window.restoring_force.max("time"),
            }
        )
        surge_series, slope_series = window.surge, window.top_slope
    result = summary.copy()
    models = list(ds["model"].values)
    ratio_std = summary.surge_std / ds["tether_length"]
    if "curved" in models:
        curved = dict(model="curved", drop=True)
        result["amplification"] = (summary.top_slope_std / ratio_std).sel(**curved)
        x = (surge_series / ds["tether_length"]).sel(**curved)
        y = slope_series.sel(**curved)
        transfer = statistics.transfer_function(x, y, dim="time", segment_duration=segment_duration)
        result["phase_lead"] = statistics.phase_lead_at_peak(transfer).drop_vars("frequency", errors="ignore")
        result["phase_lead_energy_weighted"] = statistics.energy_weighted_phase_lead(transfer)
        # The surge spectrum of a long record may peak at the platform's slow drift, where the
        # tethers are nearly straight; the lead at the sea's own peak frequency is reported too.
        wave_peak = 1.0 / xr.where(ds["sea_spectrum"] == "regular", ds["sea_wave_period"], ds["sea_peak_period"])
        at_wave_peak = transfer.phase.sel(frequency=wave_peak, method="nearest")
        result["phase_lead_wave_peak"] = statistics.wrap_periods(at_wave_peak / (2.0 * np.pi)).drop_vars("frequency", errors="ignore")
        result["lag_seconds"] = statistics.cross_correlation_lag(x, y, dim="time")
    if "curved" in models and "straight" in models:
        result["amplification_vs_straight"] = summary.restoring_force_std.sel(model="curved", drop=True) / summary.restoring_force_std.sel(
            model="straight", drop=True
        )
        for name in ("surge_std", "surge_max"):
            result[f"straight_over_curved_{name}"] = summary[name].sel(model="straight", drop=True) / summary[name].sel(model="curved", drop=True)
    result["status"] = ds["status"]
    result = result.assign_coords({name: ds[name] for name in ds.coords if ds[name].dims == ("case",)})
    return _with_attributes(result)


def surge_to_slope_transfer(ds: xr.Dataset, model: str = "curved", spinup: float = 0.0, segment_duration: float | None = None) -> xr.Dataset:
    """Transfer function from Y/L to the top slope of ``model`` per case (Welch): ``gain``,
    ``phase`` (positive: the slope, hence the restoring force, leads), ``coherence`` and both
    spectra against ``frequency``; from a statistics-mode run's decimated series or from
    histories after ``spinup``."""
    from . import statistics

    if "surge_series" in ds:
        surge = ds["surge_series"].rename(spectral_time="time")
        slope = ds["top_slope_series"].rename(spectral_time="time")
    else:
        surge = ds["surge"].sel(time=slice(spinup, None))
        slope = ds["top_slope"].sel(time=slice(spinup, None))
    x = (surge / ds["tether_length"]).sel(model=model, drop=True)
    return statistics.transfer_function(x, slope.sel(model=model, drop=True), dim="time", segment_duration=segment_duration)


def parameter_combinations(ds: xr.Dataset):
    """Group cases that differ only in their realization: returns (combination index per case,
    Dataset of the varying parameters per combination)."""
    varying = [
        name
        for name in ds.coords
        if ds[name].dims == ("case",) and name != "case" and name not in REALIZATION_COORDINATES
        and np.unique(ds[name].values.astype(str)).size > 1
    ]
    keys = [tuple(ds[name].values[i].item() for name in varying) for i in range(ds.sizes["case"])]
    unique = list(dict.fromkeys(keys))
    index = np.array([unique.index(key) for key in keys])
    first = [keys.index(key) for key in unique]
    combos = xr.Dataset(coords={name: ("combination", ds[name].values[first]) for name in varying})
    return index, combos.assign_coords(combination=np.arange(len(unique)))


def by_realization(values: xr.DataArray, index: np.ndarray, n_combinations: int) -> xr.DataArray:
    """Rearrange a per-case array into (combination, realization, ...), NaN-padded."""
    counts = np.bincount(index, minlength=n_combinations)
    slots = np.zeros(index.size, dtype=int)
    seen = np.zeros(n_combinations, dtype=int)
    for case, combination in enumerate(index):
        slots[case] = seen[combination]
        seen[combination] += 1
    other = [d for d in values.dims if d != "case"]
    array = np.full((n_combinations, counts.max()) + tuple(values.sizes[d] for d in other), np.nan)
    data = values.transpose("case", *other).values
    array[index, slots] = data
    return xr.DataArray(array, dims=("combination", "realization", *other), coords={d: values[d] for d in other if d in values.coords})


def ensemble_statistics(per_case: xr.Dataset, capacity=None, fractile: float = 0.9, confidence: float = 0.95, seed: int = 0) -> xr.Dataset:
    """Across the realizations of each parameter combination: Gumbel fits of the maxima of the
    restoring force and of the surge per model (most probable maximum, ``fractile`` value and,
    given a connection ``capacity`` in N, its exceedance probability), and the ensemble mean with
    a bootstrap ``confidence`` interval of amplification, phase lead and the straight/curved
    surge ratios."""
    from . import statistics

    index, combos = parameter_combinations(per_case)
    n = combos.sizes["combination"]
    result = combos.copy()
    for name in ("restoring_force_max", "surge_max"):
        fitted = statistics.gumbel_extremes(
            by_realization(per_case[name], index, n), dim="realization", capacity=capacity if name == "restoring_force_max" else None, fractile=fractile
        )
        for variable in fitted.data_vars:
            result[f"{name}_{variable}"] = fitted[variable]
    for name in (
        "amplification",
        "amplification_vs_straight",
        "phase_lead",
        "phase_lead_wave_peak",
        "lag_seconds",
        "straight_over_curved_surge_std",
        "straight_over_curved_surge_max",
    ):
        if name in per_case:
            mean = statistics.bootstrap_mean(by_realization(per_case[name], index, n), dim="realization", confidence=confidence, seed=seed)
            result[name] = mean["mean"]
            result[f"{name}_low"] = mean["mean_low"]
            result[f"{name}_high"] = mean["mean_high"]
    result["realizations"] = ("combination", np.bincount(index, minlength=n))
    result.attrs["confidence"] = confidence
    result.attrs["fractile"] = fractile
    return _with_attributes(result)
