import numpy as np
import pytest
import scipy.stats
import xarray as xr

from tlp_ti.analysis import statistics as S

DT = 0.5
DURATION = 3 * 3600.0
TIME = np.arange(0.0, DURATION, DT)


def random_sea(shift: float = 0.0, seed: int = 1) -> np.ndarray:
    """Sum of 30 random-phase sinusoids between 0.04 and 0.2 Hz, evaluated at ``TIME + shift``."""
    rng = np.random.default_rng(seed)
    frequencies = rng.uniform(0.04, 0.2, 30)
    phases = rng.uniform(0.0, 2.0 * np.pi, 30)
    amplitudes = rng.uniform(0.5, 1.5, 30)
    t = TIME[:, None] + shift
    return (amplitudes * np.cos(2.0 * np.pi * frequencies * t + phases)).sum(axis=1)


def series(values, **extra_dims) -> xr.DataArray:
    return xr.DataArray(values, dims=(*extra_dims, "time"), coords={"time": TIME, **extra_dims})


@pytest.fixture(scope="module")
def leading():
    """y = 3 x(t + 2.5 s): y leads x by 2.5 s."""
    x = series(random_sea())
    y = series(3.0 * random_sea(shift=2.5))
    return x, y


def value_at_peak(tf, name):
    peak = tf["input_spectrum"].where(tf["frequency"] > 0).argmax("frequency")
    return tf[name].isel(frequency=peak), tf["frequency"].isel(frequency=peak)


def test_transfer_function_recovers_gain_phase_and_coherence(leading):
    x, y = leading
    tf = S.transfer_function(x, y)
    assert set(tf.data_vars) == {"gain", "phase", "coherence", "input_spectrum", "output_spectrum"}
    assert tf.attrs["welch_nperseg"] == TIME.size // 8
    assert tf["frequency"].attrs["units"] == "Hz"
    gain, f_peak = value_at_peak(tf, "gain")
    assert 0.04 <= float(f_peak) <= 0.2
    assert float(gain) == pytest.approx(3.0, rel=0.02)
    coherence, _ = value_at_peak(tf, "coherence")
    assert float(coherence) > 0.99
    # Where the input has real power, the noiseless estimate is nearly perfectly coherent.
    strong = tf["input_spectrum"] > 0.01 * tf["input_spectrum"].max()
    assert float(tf["coherence"].where(strong).min()) > 0.95
    np.testing.assert_allclose(tf["output_spectrum"].where(strong), 9.0 * tf["input_spectrum"].where(strong), rtol=0.05)

    lead = S.phase_lead_at_peak(tf)
    assert float(lead["frequency"]) == float(f_peak)
    assert float(lead) == pytest.approx(2.5 * float(f_peak), rel=0.02)
    assert lead.attrs["units"] == "1"
    assert "peaks first" in lead.attrs["long_name"]

    # A delay's lead grows with frequency; the weighted mean lies within the band's range.
    weighted = float(S.energy_weighted_phase_lead(tf))
    assert 2.5 * 0.04 < weighted < 2.5 * 0.2


def test_lagging_output_gives_negative_leads():
    x = series(random_sea())
    y = series(2.0 * random_sea(shift=-1.5))
    tf = S.transfer_function(x, y)
    _, f_peak = value_at_peak(tf, "gain")
    assert float(S.phase_lead_at_peak(tf)) == pytest.approx(-1.5 * float(f_peak), rel=0.02)
    assert float(S.energy_weighted_phase_lead(tf)) < 0.0
    assert float(S.cross_correlation_lag(x, y)) == pytest.approx(-1.5, rel=0.02)


def test_noise_lowers_coherence(leading):
    x, y = leading
    noise = np.random.default_rng(7).standard_normal(TIME.size) * float(y.std())
    tf_clean = S.transfer_function(x, y)
    tf_noisy = S.transfer_function(x, y + noise)
    band = (tf_clean["frequency"] > 0.05) & (tf_clean["frequency"] < 0.19)
    assert float(tf_clean["coherence"].where(band).median()) > 0.9
    assert float(tf_noisy["coherence"].where(band).median()) < 0.5
    coherence, _ = value_at_peak(tf_noisy, "coherence")
    assert float(coherence) < 0.99
    # The H1 gain stays unbiased by output noise where the input is strong.
    gain, _ = value_at_peak(tf_noisy, "gain")
    assert float(gain) == pytest.approx(3.0, rel=0.1)


def test_cross_correlation_lag(leading):
    x, y = leading
    lag = S.cross_correlation_lag(x, y)
    assert float(lag) == pytest.approx(2.5, rel=0.02)
    assert lag.attrs["units"] == "s"
    # A delay of a fraction of a sample is resolved by the parabolic refinement.
    fractional = S.cross_correlation_lag(x, series(random_sea(shift=1.3)))
    assert float(fractional) == pytest.approx(1.3, rel=0.02)
    assert float(S.cross_correlation_lag(y, x)) == pytest.approx(-2.5, rel=0.02)


def test_vectorised_over_cases():
    gains = np.array([1.0, 2.0, 3.0])
    shifts = np.array([1.0, 2.5, -2.0])
    x = series(random_sea())
    y = series(np.stack([g * random_sea(shift=s) for g, s in zip(gains, shifts)]), case=np.arange(3))
    y["case"].attrs["units"] = "1"
    tf = S.transfer_function(x, y, segment_duration=1200.0)
    assert tf["gain"].dims == ("case", "frequency")
    assert tf.attrs["welch_nperseg"] == 2400
    assert tf.attrs["segment_duration"] == 1200.0
    gain, f_peak = value_at_peak(tf, "gain")
    np.testing.assert_allclose(gain, gains, rtol=0.02)
    np.testing.assert_allclose(S.phase_lead_at_peak(tf), shifts * f_peak.values, rtol=0.02)
    np.testing.assert_allclose(S.cross_correlation_lag(x, y), shifts, rtol=0.02)

    # Both inputs with an extra dimension each: every dimension is kept.
    x2 = x.expand_dims(model=["curved", "straight"])
    tf2 = S.transfer_function(x2, y, segment_duration=1200.0)
    assert set(tf2["gain"].dims) == {"model", "case", "frequency"}
    for model in ("curved", "straight"):
        xr.testing.assert_allclose(tf2["gain"].sel(model=model, drop=True).transpose(*tf["gain"].dims), tf["gain"])


def test_transfer_function_attributes_come_from_registry(leading):
    x, y = leading
    tf = S.transfer_function(x.assign_attrs(units="m"), y)
    for name in tf.data_vars:
        assert tf[name].attrs["long_name"] == S.STATISTICS_VARIABLES[name]["long_name"]
        assert "units" in tf[name].attrs
    assert tf["gain"].attrs["units"] == "1"
    assert "ratio of the output's units to the input's units" in tf["gain"].attrs["long_name"]
    assert tf["input_spectrum"].attrs["units"] == "m2 Hz-1"
    assert tf["output_spectrum"].attrs["units"] == "Hz-1"


def test_irregular_time_raises(leading):
    x, y = leading
    time = TIME.copy()
    time[100] += 0.1
    irregular = x.assign_coords(time=time)
    with pytest.raises(ValueError, match="regular"):
        S.transfer_function(irregular, y.assign_coords(time=time))
    with pytest.raises(ValueError, match="regular"):
        S.cross_correlation_lag(irregular, y.assign_coords(time=time))
    with pytest.raises(ValueError):
        S.transfer_function(x, y, segment_duration=2 * DURATION)


def test_nan_series_gives_nan_lag(leading):
    x, y = leading
    assert np.isnan(float(S.cross_correlation_lag(x.where(x.time != 100.0), y)))


@pytest.fixture(scope="module")
def gumbel_maxima():
    values = scipy.stats.gumbel_r(loc=10.0, scale=2.0).rvs(size=2000, random_state=np.random.default_rng(3))
    return xr.DataArray(values, dims="realization", attrs={"units": "m"})


def test_gumbel_fit_recovers_parameters(gumbel_maxima):
    ds = S.gumbel_extremes(gumbel_maxima, capacity=18.0, fractile=0.9)
    location, scale = float(ds["gumbel_location"]), float(ds["gumbel_scale"])
    assert location == pytest.approx(10.0, rel=0.05)
    assert scale == pytest.approx(2.0, rel=0.05)
    assert float(ds["most_probable_maximum"]) == location
    assert float(ds["fractile_maximum"]) == pytest.approx(scipy.stats.gumbel_r.ppf(0.9, location, scale))
    probability = float(ds["exceedance_probability"])
    assert probability == pytest.approx(scipy.stats.gumbel_r.sf(18.0, location, scale))
    # the fit is the same maximum-likelihood fit scipy gives
    np.testing.assert_allclose((location, scale), scipy.stats.gumbel_r.fit(gumbel_maxima.values))
    assert float(S.capacity_for_exceedance(ds, probability)) == pytest.approx(18.0)
    assert ds["gumbel_location"].attrs["units"] == "m"
    assert ds["exceedance_probability"].attrs["units"] == "1"
    assert ds["fractile_maximum"].attrs["fractile"] == 0.9
    for name in ds.data_vars:
        assert ds[name].attrs["long_name"] == S.STATISTICS_VARIABLES[name]["long_name"]


def test_gumbel_vectorised_nan_and_too_few(gumbel_maxima):
    values = np.stack([gumbel_maxima.values, 2.0 * gumbel_maxima.values, np.full(2000, np.nan)])
    values[0, :10] = np.nan  # failed realizations
    values[2, :2] = [1.0, 2.0]  # only two valid maxima
    maxima = xr.DataArray(values, dims=("case", "realization"), coords={"case": [0, 1, 2]})
    capacity = xr.DataArray([15.0, 30.0], dims="limit")
    ds = S.gumbel_extremes(maxima, capacity=capacity)
    assert set(ds["exceedance_probability"].dims) == {"limit", "case"}
    alone = S.gumbel_extremes(gumbel_maxima[10:])
    assert float(ds["gumbel_location"][0]) == pytest.approx(float(alone["gumbel_location"]))
    assert float(ds["gumbel_scale"][0]) == pytest.approx(float(alone["gumbel_scale"]))
    full_scale = float(S.gumbel_extremes(gumbel_maxima)["gumbel_scale"])
    assert float(ds["gumbel_scale"][1]) == pytest.approx(2.0 * full_scale, rel=1e-4)
    assert np.isnan(ds["gumbel_location"][2]) and np.isnan(ds["fractile_maximum"][2])
    assert ds["exceedance_probability"].sel(case=2).isnull().all()
    probability = xr.DataArray([[1e-2, 1e-3]] * 3, dims=("case", "p"))
    capacity_back = S.capacity_for_exceedance(ds, probability)
    again = S.gumbel_extremes(maxima, capacity=capacity_back)["exceedance_probability"]
    np.testing.assert_allclose(again.isel(case=[0, 1]), probability.isel(case=[0, 1]), rtol=1e-8)


def test_bootstrap_mean_interval():
    rng = np.random.default_rng(11)
    small = xr.DataArray(rng.normal(5.0, 1.0, 40), dims="realization", attrs={"units": "m"})
    large = xr.DataArray(rng.normal(5.0, 1.0, 400), dims="realization")
    ds_small = S.bootstrap_mean(small, "realization")
    ds_large = S.bootstrap_mean(large, "realization", n_resamples=1000)
    for ds, values in ((ds_small, small), (ds_large, large)):
        assert float(ds["mean"]) == pytest.approx(float(values.mean()))
        assert float(ds["mean_low"]) < 5.0 < float(ds["mean_high"])
        assert float(ds["mean_low"]) < float(ds["mean"]) < float(ds["mean_high"])
    width_small = float(ds_small["mean_high"] - ds_small["mean_low"])
    width_large = float(ds_large["mean_high"] - ds_large["mean_low"])
    assert width_large < 0.5 * width_small
    # the normal-theory width 2 * 1.96 sigma / sqrt(n) as a sanity check
    assert width_small == pytest.approx(2 * 1.96 / np.sqrt(40), rel=0.3)
    assert ds_small["mean"].attrs["units"] == "m"
    assert ds_small["mean_low"].attrs["confidence_level"] == 0.95
    # the same seed gives the same interval
    assert float(S.bootstrap_mean(small, "realization")["mean_low"]) == float(ds_small["mean_low"])
    percentile = S.bootstrap_mean(small, "realization", method="percentile")
    assert float(percentile["mean_low"]) < 5.0 < float(percentile["mean_high"])


def test_bootstrap_vectorised_and_nan():
    rng = np.random.default_rng(5)
    values = rng.normal(0.0, 1.0, (3, 60))
    values[1] += 10.0
    values[1, :5] = np.nan
    values[2, 1:] = np.nan  # one valid value only
    da = xr.DataArray(values, dims=("case", "realization"))
    ds = S.bootstrap_mean(da, "realization", n_resamples=500)
    assert ds["mean"].dims == ("case",)
    alone = S.bootstrap_mean(xr.DataArray(values[1, 5:], dims="realization"), "realization", n_resamples=500)
    for name in ("mean", "mean_low", "mean_high"):
        assert float(ds[name][1]) == float(alone[name])
        assert np.isnan(ds[name][2])
    assert float(ds["mean_low"][0]) < 0.0 < float(ds["mean_high"][0])
