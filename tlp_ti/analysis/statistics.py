"""Statistics of simulated time series and extremes (xarray in, xarray out).

Spectral estimates are Welch averages from :mod:`scipy.signal` (Hann window, 50 % overlap,
``detrend="constant"``, one-sided densities) along a regularly sampled ``time`` dimension given
in seconds; every other dimension is kept and computed element by element.

Every per-series estimate is computed from a fresh contiguous 1-D copy of that series alone
(:func:`per_series`). Batched FFT and reduction paths round differently with the shape and memory
layout of the batch, so a case's statistics would otherwise change in the last bits with the other
cases computed beside it (a campaign's chunk size, a Dask worker's share).

Conventions
-----------
* Transfer function from an input ``x`` to an output ``y``: ``gain = |P_xy| / P_xx`` (the H1
  estimator) and ``phase = angle(P_xy)`` in radians with ``P_xy = scipy.signal.csd(x, y)``
  ``~ conj(X) Y``. The phase is therefore the phase of ``y`` minus the phase of ``x``:
  **positive means y leads x**. For ``y(t) = x(t + tau)`` the phase is ``+2 pi f tau``.
* Phase leads are expressed in periods (phase / 2 pi), wrapped into (-1/2, 1/2], with the same
  sign convention as :func:`tlp_ti.analysis.phase_lead`: positive when ``y`` peaks first.
* Lags from the cross-correlation are in seconds, positive when ``y`` leads ``x`` (``y`` reaches
  a feature earlier), so ``y(t) = x(t + tau)`` gives ``+tau``.
* Extremes follow a Gumbel (maximum) law ``scipy.stats.gumbel_r``, fitted by maximum likelihood;
  the most probable maximum is its mode, the location parameter.

Every returned variable takes ``units`` and ``long_name`` from :data:`STATISTICS_VARIABLES`.
"""

from __future__ import annotations

import numbers

import numpy as np
import scipy.signal
import scipy.stats
import xarray as xr

from ..dataset import VARIABLES

# name -> attributes. Dimensionless quantities carry units "1". The registry's units are those
# for dimensionless inputs (such as Y/L or the top slope); see _INPUT_UNITS for the exceptions.
# The single registry of names, units and long names lives in tlp_ti.dataset.
STATISTICS_VARIABLES = VARIABLES

# Variables whose units follow the input's when it carries a ``units`` attribute: the registry
# value is only right for dimensionless inputs, and a location in metres must say so.
_INPUT_UNITS = {
    "gumbel_location",
    "gumbel_scale",
    "most_probable_maximum",
    "fractile_maximum",
    "capacity_for_exceedance",
    "mean",
    "mean_low",
    "mean_high",
}


def _attributes(name: str, input_units: str | None = None) -> dict:
    attrs = dict(STATISTICS_VARIABLES[name])
    if input_units is not None and name in _INPUT_UNITS:
        attrs["units"] = input_units
    return attrs


def _spectrum_units(units) -> str:
    if units in (None, "", "1"):
        return STATISTICS_VARIABLES["input_spectrum"]["units"]
    units = str(units)
    return f"{units}2 Hz-1" if units.isalpha() else f"({units})2 Hz-1"


def _sampling_interval(da: xr.DataArray, dim: str) -> float:
    """The sampling interval in seconds of ``dim``; spectral estimates assume it is constant."""
    if dim not in da.dims:
        raise ValueError(f"{dim!r} is not a dimension of {da.name or 'the input'} (dims {da.dims})")
    if dim not in da.coords:
        raise ValueError(f"{dim!r} has no coordinate to take the sampling interval from")
    t = da[dim].values
    if np.issubdtype(t.dtype, np.timedelta64) or np.issubdtype(t.dtype, np.datetime64):
        t = (t - t[0]) / np.timedelta64(1, "s")
    t = np.asarray(t, dtype=float)
    if t.size < 2:
        raise ValueError(f"{dim!r} needs at least 2 samples, got {t.size}")
    steps = np.diff(t)
    dt = (t[-1] - t[0]) / (t.size - 1)
    # Relative tolerance well above float round-off of i * dt but far below any real resampling.
    if not (dt > 0 and np.all(np.abs(steps - dt) <= 1e-6 * dt)):
        raise ValueError(
            f"{dim!r} coordinate is not regularly spaced (steps from {steps.min()} to {steps.max()}); "
            "resample it onto a regular grid first"
        )
    return float(dt)


def per_series(function, *inputs: xr.DataArray, dim: str, output_core_dims=((),), output_dtypes=None):
    """``function`` applied to each series along ``dim`` of the broadcast ``inputs``, one call per
    series on fresh contiguous float64 copies, so that a series' result depends on its own values
    only: never on the batch's shape, its memory layout or the other series in it. Returns one
    DataArray per entry of ``output_core_dims`` (a tuple when there are several)."""
    output_core_dims = [list(core) for core in output_core_dims]

    def one(*series):
        return function(*(np.array(values, dtype=np.float64, order="C", copy=True) for values in series))

    return xr.apply_ufunc(
        one,
        *(x.astype(np.float64) for x in inputs),
        input_core_dims=[[dim]] * len(inputs),
        output_core_dims=output_core_dims,
        vectorize=True,
        output_dtypes=output_dtypes,
        keep_attrs=False,
    )


# ------------------------------------------------------------------------------------------------
# transfer functions


def transfer_function(
    x: xr.DataArray, y: xr.DataArray, dim: str = "time", segment_duration: float | None = None
) -> xr.Dataset:
    """Welch estimate of the transfer function from input ``x`` to output ``y`` along ``dim``.

    ``x`` and ``y`` are broadcast against each other (their ``dim`` coordinates must agree), so
    e.g. one surge record per case can drive the top slope of every model. ``segment_duration``
    (s) sets the Welch segment length ``nperseg``; by default 1/8 of the record, at least 64
    samples (and at most the record). Segments overlap by 50 %, take a Hann window and have
    their mean removed.

    Returns a Dataset along a new dimension ``frequency`` (Hz) with

    * ``gain`` = |P_xy| / P_xx,
    * ``phase`` = angle(P_xy) in radians, where ``P_xy = scipy.signal.csd(x, y) ~ conj(X) Y``:
      the phase of ``y`` minus that of ``x``, **positive when y leads x**
      (``y(t) = x(t + tau)`` gives ``+2 pi f tau``),
    * ``coherence`` (magnitude squared), ``input_spectrum`` (P_xx), ``output_spectrum`` (P_yy).

    Raises ValueError if ``dim`` is not regularly sampled or the segment does not fit the record.
    """
    dt = _sampling_interval(x, dim)
    dt_y = _sampling_interval(y, dim)
    if not np.isclose(dt, dt_y, rtol=1e-6, atol=0.0):
        raise ValueError(f"x and y are sampled at different intervals along {dim!r}: {dt} s and {dt_y} s")
    n = x.sizes[dim]
    if segment_duration is None:
        nperseg = min(n, max(64, n // 8))
    else:
        nperseg = int(round(float(segment_duration) / dt))
        if not 2 <= nperseg <= n:
            raise ValueError(
                f"segment_duration {segment_duration} s is {nperseg} samples; it must be between 2 and the record's {n}"
            )
    fs = 1.0 / dt
    welch_options = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2, detrend="constant", axis=-1)
    frequency = np.fft.rfftfreq(nperseg, dt)

    def estimate(xv, yv):
        _, pxy = scipy.signal.csd(xv, yv, **welch_options)
        _, pxx = scipy.signal.welch(xv, **welch_options)
        _, pyy = scipy.signal.welch(yv, **welch_options)
        # Bins without input power have no defined gain; NaN says so without a warning per bin.
        with np.errstate(divide="ignore", invalid="ignore"):
            gain = np.abs(pxy) / pxx
            # scipy.signal.coherence's own formula, from the spectra already at hand
            coherence = np.abs(pxy) ** 2 / pxx / pyy
        return gain, np.angle(pxy), coherence, pxx, pyy

    names = ("gain", "phase", "coherence", "input_spectrum", "output_spectrum")
    results = per_series(estimate, x, y, dim=dim, output_core_dims=[["frequency"]] * len(names), output_dtypes=[float] * len(names))
    ds = xr.Dataset(dict(zip(names, results)))
    ds = ds.assign_coords(frequency=("frequency", frequency, _attributes("frequency")))
    for name in names:
        ds[name].attrs = _attributes(name)
    ds["input_spectrum"].attrs["units"] = _spectrum_units(x.attrs.get("units"))
    ds["output_spectrum"].attrs["units"] = _spectrum_units(y.attrs.get("units"))
    ds.attrs.update(
        welch_nperseg=nperseg,
        welch_noverlap=nperseg // 2,
        welch_window="hann",
        welch_detrend="constant",
        segment_duration=nperseg * dt,
        sampling_interval=dt,
        phase_convention="phase = angle(P_xy) = phase(y) - phase(x); positive: y leads x",
    )
    return ds


def wrap_periods(lead):
    """Wrap a lead in periods into (-1/2, 1/2] (numbers, arrays or DataArrays)."""
    return -((-lead + 0.5) % 1.0 - 0.5)


def phase_lead_at_peak(tf: xr.Dataset) -> xr.DataArray:
    """Lead of the output over the input in periods at the frequency where ``input_spectrum`` peaks.

    ``phase / (2 pi)`` wrapped into (-1/2, 1/2]; positive when the output leads. The zero
    frequency bin is left out: its phase is only 0 or pi and says nothing about a lead. The
    peak frequency is kept as the coordinate ``frequency`` of the result.
    """
    spectrum, phase = tf["input_spectrum"], tf["phase"]
    valid = tf["frequency"] > 0
    # argmax refuses all-NaN slices; -inf lets those pick a bin whose phase is NaN anyway.
    peak = spectrum.where(valid).fillna(-np.inf).argmax("frequency")
    lead = wrap_periods(phase.isel(frequency=peak) / (2.0 * np.pi))
    lead = lead.where(np.isfinite(spectrum.isel(frequency=peak)))
    lead.name = "phase_lead_at_peak"
    lead.attrs = _attributes("phase_lead_at_peak")
    return lead


def energy_weighted_phase_lead(tf: xr.Dataset) -> xr.DataArray:
    """Lead of the output over the input in periods, averaged over frequency.

    The unit phasors ``exp(i phase)`` are averaged with weights ``input_spectrum * coherence``
    and the angle of the mean is taken, so leads near +-1/2 period do not cancel as a plain mean
    of wrapped phases would. Weights where the estimate is undefined (NaN) count as zero, and
    the zero frequency bin is left out; no weight at all gives NaN.
    """
    positive = (tf["frequency"] > 0).astype(float)

    def lead_of(spectrum, coherence, phase, positive):
        weight = spectrum * coherence
        weight[~(positive > 0) | np.isnan(weight)] = 0.0
        phase = np.where(np.isnan(phase), 0.0, phase)
        if not weight.sum() > 0:
            return np.nan
        return np.angle(np.sum(weight * np.exp(1j * phase))) / (2.0 * np.pi)

    lead = wrap_periods(
        per_series(lead_of, tf["input_spectrum"], tf["coherence"], tf["phase"], positive, dim="frequency", output_dtypes=[float])
    )
    lead.name = "energy_weighted_phase_lead"
    lead.attrs = _attributes("energy_weighted_phase_lead")
    return lead


# ------------------------------------------------------------------------------------------------
# cross-correlation


def _correlation_peak_lag(x: np.ndarray, y: np.ndarray) -> float:
    """Lag in samples of the normalised cross-correlation maximum; positive when y leads x."""
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        return np.nan
    x = x - x.mean()
    y = y - y.mean()
    # Not np.dot: a BLAS may split a long dot product between threads, and their number differs
    # between a serial run and a Dask worker.
    norm = np.sqrt(np.sum(x * x) * np.sum(y * y))
    if norm == 0.0:
        return np.nan
    # correlate(x, y)[k] = sum_n x[n + k] y[n]: for y[n] = x[n + m] it peaks at k = +m.
    c = scipy.signal.correlate(x, y, mode="full", method="fft") / norm
    lags = scipy.signal.correlation_lags(x.size, y.size, mode="full")
    k = int(np.argmax(c))
    shift = 0.0
    if 0 < k < c.size - 1:
        left, centre, right = c[k - 1], c[k], c[k + 1]
        curvature = left - 2.0 * centre + right
        # A vertex through the three samples around the maximum places it between samples.
        if curvature < 0.0:
            shift = 0.5 * (left - right) / curvature
    return float(lags[k] + shift)


def cross_correlation_lag(x: xr.DataArray, y: xr.DataArray, dim: str = "time") -> xr.DataArray:
    """Lag in seconds at the maximum of the normalised cross-correlation of ``x`` and ``y``.

    Both series have their mean removed; the maximum (not the largest magnitude: an inverted
    copy is not a lead) is refined by a parabola through the three correlation values around it,
    so the lag resolves fractions of a sample. Positive when ``y`` leads ``x`` (``y`` reaches a
    feature earlier): ``y(t) = x(t + tau)`` gives ``+tau``. Series with NaN or no variance give NaN.
    """
    dt = _sampling_interval(x, dim)
    dt_y = _sampling_interval(y, dim)
    if not np.isclose(dt, dt_y, rtol=1e-6, atol=0.0):
        raise ValueError(f"x and y are sampled at different intervals along {dim!r}: {dt} s and {dt_y} s")
    lag = per_series(_correlation_peak_lag, x, y, dim=dim, output_dtypes=[float]) * dt
    lag.name = "cross_correlation_lag"
    lag.attrs = _attributes("cross_correlation_lag")
    return lag


# ------------------------------------------------------------------------------------------------
# extremes


def _gumbel_fit(maxima: np.ndarray) -> tuple[float, float]:
    valid = maxima[np.isfinite(maxima)]
    # Three points are the fewest that give a scale with any meaning; equal maxima have none and
    # make the likelihood degenerate (scale -> 0).
    if valid.size < 3 or np.ptp(valid) == 0.0:
        return np.nan, np.nan
    location, scale = scipy.stats.gumbel_r.fit(valid)
    return float(location), float(scale)


def gumbel_extremes(maxima: xr.DataArray, dim: str = "realization", capacity=None, fractile: float = 0.9) -> xr.Dataset:
    """Gumbel (``scipy.stats.gumbel_r``) maximum-likelihood fit to ``maxima`` along ``dim``.

    One fit per element of the other dimensions. NaN maxima (failed realizations) are left out;
    fewer than 3 valid maxima, or all equal, give NaN. Returns ``gumbel_location``,
    ``gumbel_scale``, ``most_probable_maximum`` (the mode, equal to the location),
    ``fractile_maximum`` = ``gumbel_r.ppf(fractile)`` and, if ``capacity`` (a number or a
    DataArray broadcastable against the result) is given, ``exceedance_probability`` =
    ``gumbel_r.sf(capacity)``.
    """
    if dim not in maxima.dims:
        raise ValueError(f"{dim!r} is not a dimension of the maxima (dims {maxima.dims})")
    if not 0.0 < fractile < 1.0:
        raise ValueError(f"fractile must be in (0, 1), got {fractile}")
    location, scale = xr.apply_ufunc(
        _gumbel_fit,
        maxima.astype(float),
        input_core_dims=[[dim]],
        output_core_dims=[[], []],
        vectorize=True,
        output_dtypes=[float, float],
        keep_attrs=False,
    )
    units = maxima.attrs.get("units")
    ds = xr.Dataset(
        {
            "gumbel_location": location,
            "gumbel_scale": scale,
            "most_probable_maximum": location.copy(),
            "fractile_maximum": xr.apply_ufunc(scipy.stats.gumbel_r.ppf, fractile, location, scale),
        }
    )
    if capacity is not None:
        ds["exceedance_probability"] = xr.apply_ufunc(scipy.stats.gumbel_r.sf, capacity, location, scale)
    for name in ds.data_vars:
        ds[name].attrs = _attributes(name, units)
    ds["fractile_maximum"].attrs["fractile"] = float(fractile)
    if capacity is not None and isinstance(capacity, numbers.Real):
        ds["exceedance_probability"].attrs["capacity"] = float(capacity)
    return ds


def capacity_for_exceedance(ds: xr.Dataset, probability) -> xr.DataArray:
    """Capacity exceeded with ``probability`` under the fitted Gumbel law: ``gumbel_r.isf``.

    ``ds`` is a result of :func:`gumbel_extremes`; ``probability`` a number or a DataArray
    broadcastable against it. The inverse of ``exceedance_probability``.
    """
    location, scale = ds["gumbel_location"], ds["gumbel_scale"]
    capacity = xr.apply_ufunc(scipy.stats.gumbel_r.isf, probability, location, scale)
    capacity.name = "capacity_for_exceedance"
    capacity.attrs = _attributes("capacity_for_exceedance", location.attrs.get("units"))
    if isinstance(probability, numbers.Real):
        capacity.attrs["exceedance_probability"] = float(probability)
    return capacity


# ------------------------------------------------------------------------------------------------
# bootstrap


def bootstrap_mean(
    values: xr.DataArray,
    dim: str,
    confidence: float = 0.95,
    n_resamples: int = 2000,
    seed: int = 0,
    method: str = "BCa",
) -> xr.Dataset:
    """Mean along ``dim`` with a bootstrap confidence interval from ``scipy.stats.bootstrap``.

    Returns ``mean``, ``mean_low`` and ``mean_high``, one per element of the other dimensions.
    NaN values are left out; fewer than 2 valid values give NaN. ``method`` is ``"BCa"`` or
    ``"percentile"`` (or ``"basic"``). Each element is resampled with its own
    ``numpy.random.default_rng(seed)``, so its interval does not depend on which other
    elements are in the same call. Equal values give a zero-width interval at the mean.
    """
    if dim not in values.dims:
        raise ValueError(f"{dim!r} is not a dimension of the values (dims {values.dims})")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")

    def estimate(sample: np.ndarray) -> tuple[float, float, float]:
        sample = sample[np.isfinite(sample)]
        if sample.size < 2:
            return np.nan, np.nan, np.nan
        mean = float(sample.mean())
        # BCa divides by the spread of the jackknife means: no spread, no interval to estimate.
        if np.ptp(sample) == 0.0:
            return mean, mean, mean
        result = scipy.stats.bootstrap(
            (sample,),
            np.mean,
            n_resamples=n_resamples,
            confidence_level=confidence,
            method=method,
            vectorized=True,
            rng=np.random.default_rng(seed),
        )
        interval = result.confidence_interval
        return mean, float(interval.low), float(interval.high)

    mean, low, high = xr.apply_ufunc(
        estimate,
        values.astype(float),
        input_core_dims=[[dim]],
        output_core_dims=[[], [], []],
        vectorize=True,
        output_dtypes=[float, float, float],
        keep_attrs=False,
    )
    units = values.attrs.get("units")
    ds = xr.Dataset({"mean": mean, "mean_low": low, "mean_high": high})
    for name in ds.data_vars:
        ds[name].attrs = _attributes(name, units)
    for name in ("mean_low", "mean_high"):
        ds[name].attrs.update(confidence_level=float(confidence), bootstrap_method=method, n_resamples=int(n_resamples))
    return ds
