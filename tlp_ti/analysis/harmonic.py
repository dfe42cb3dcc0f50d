"""Analysis of simulation Datasets (Dataset in, Dataset out).

Phase convention: a harmonic ``x(t) = mean + amplitude cos(w t - phase)``; ``phase_lead`` of a
signal over another is (their phase difference) / (2 pi) in periods, positive when the first
signal reaches its maximum earlier.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..dataset import with_attributes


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
    return with_attributes(result)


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
    return with_attributes(result)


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
    return with_attributes(response)
