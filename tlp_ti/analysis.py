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
    lead = (np.asarray(phase_reference) - np.asarray(phase_signal)) / (2.0 * np.pi)
    return -((-lead + 0.5) % 1.0 - 0.5)


def harmonic_response(ds: xr.Dataset, period, window: tuple[float, float] | None = None) -> xr.Dataset:
    """Harmonic fit at ``period`` (s; a number or a per-case DataArray) of ``surge / L`` and of
    ``top_slope`` over ``window`` (start, stop) in s, by default the last third of the run.

    Returns per (case, model): ``surge_ratio_mean``, ``surge_ratio_amplitude``, ``top_slope_mean``,
    ``top_slope_amplitude``, ``amplification`` (slope amplitude / (Y/L) amplitude) and
    ``phase_lead`` (periods) of the slope, hence of the restoring force, over the surge.
    """
    time = ds["time"].values
    if window is None:
        window = (time[-1] * 2.0 / 3.0, time[-1])
    selected = ds.sel(time=slice(*window))
    t = selected["time"].values
    periods = xr.DataArray(period).broadcast_like(ds["case"]).values.astype(float)
    ratio = (selected["surge"] / ds["tether_length"]).transpose("case", "model", "time").values
    slope = selected["top_slope"].transpose("case", "model", "time").values
    out = {name: np.full(ratio.shape[:2], np.nan) for name in ("rm", "ra", "rp", "sm", "sa", "sp")}
    for index, p in enumerate(periods):
        out["rm"][index], out["ra"][index], out["rp"][index] = harmonic_fit(t, ratio[index], 1.0 / p)
        out["sm"][index], out["sa"][index], out["sp"][index] = harmonic_fit(t, slope[index], 1.0 / p)
    dims = ("case", "model")
    result = xr.Dataset(
        {
            "surge_ratio_mean": (dims, out["rm"]),
            "surge_ratio_amplitude": (dims, out["ra"]),
            "top_slope_mean": (dims, out["sm"]),
            "top_slope_amplitude": (dims, out["sa"]),
            "amplification": (dims, out["sa"] / out["ra"]),
            "phase_lead": (dims, phase_lead(out["sp"], out["rp"])),
        },
        coords={"case": ds["case"], "model": ds["model"]},
    )
    for name in result.data_vars:
        result[name].attrs.update(attributes(name))
    result.attrs["analysis_window"] = np.array(window, dtype=float)
    return result
