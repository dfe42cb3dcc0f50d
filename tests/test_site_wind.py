"""Sites with wind: the coastDat-2 North Sea year read with its wind brought from 90 m to 10 m by
the NPD profile, records in knots and records without wind refused by name, the 3-D joint model
of wind speed, Hs and Tz against the record, its contours, and how far a year of data reaches."""

import gzip
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import norm

import tlp_ti
from tlp_ti.reliability import site

COASTDAT = Path(__file__).resolve().parent / "data" / "site_wind_coastdat2_2014.csv.gz"
KNOTS_PER_METRE_PER_SECOND = 3600.0 / 1852.0  # 1.9438


def npd_at_10m(speed, height):
    """U0 with U0 (1 + 0.0573 sqrt(1 + 0.148 U0) ln(z / 10)) = speed, by bisection (ISO 19901-1)."""
    low, high = 0.0, speed
    for _ in range(200):
        middle = 0.5 * (low + high)
        if middle * (1 + 5.73e-2 * math.sqrt(1 + 0.148 * middle) * math.log(height / 10.0)) < speed:
            low = middle
        else:
            high = middle
    return 0.5 * (low + high)


def coastdat_rows():
    text = gzip.decompress(COASTDAT.read_bytes()).decode()
    header, *rows = text.splitlines()
    return header, [row.split(";") for row in rows]


def write_scaled(path, factor):
    """The coastDat-2 year with its wind speeds times ``factor``, the header unchanged."""
    header, rows = coastdat_rows()
    path.write_text("\n".join([header] + [f"{t};{float(u) * factor:.4f};{h};{z}" for t, u, h, z in rows]) + "\n")
    return path


@pytest.fixture(scope="module")
def record():
    return site.read_sea_states(COASTDAT, require_wind=True)


@pytest.fixture(scope="module")
def joint(record):
    return site.fit_joint_model(record, "omae2020-wind")


def quiet_contour(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", site.ExtrapolationWarning)
        return site.contour(*args, **kwargs)


# Reading ----------------------------------------------------------------------------------------
def test_the_coastdat_year_is_read_with_its_wind_at_10m(record):
    header, rows = coastdat_rows()
    assert record.n_states == 8760 and record.skipped_rows == record.implausible_rows == 0 and record.missing_states == 0
    assert record.state_duration == 1.0 and record.wind_height == 90.0
    assert record.years == pytest.approx(8760 / 8766)
    # the first row: 16.5089 m/s at 90 m
    assert float(rows[0][1]) == 16.5089
    assert record.wind_speed[0] == pytest.approx(npd_at_10m(16.5089, 90.0), rel=1e-12)
    assert record.significant_height[0] == 1.9692 and record.zero_crossing_period[0] == 4.2874
    # the strongest hour, 30.32 m/s at 90 m, is 23.9 m/s at 10 m (the profile adds 27 % over 80 m)
    top = max(float(row[1]) for row in rows)
    assert top == pytest.approx(30.3192)
    assert record.wind_speed.max() == pytest.approx(npd_at_10m(top, 90.0), rel=1e-12)
    assert record.wind_speed.max() == pytest.approx(23.907, abs=1e-3)
    # every speed by the same profile
    raw = np.array([float(row[1]) for row in rows])
    np.testing.assert_allclose(record.wind_speed[::500], [npd_at_10m(u, 90.0) for u in raw[::500]], rtol=1e-12)


def test_the_waves_read_the_same_with_and_without_wind(record):
    waves = site.read_sea_states(COASTDAT, read_wind=False)
    assert waves.wind_speed is None and waves.wind_height is None
    np.testing.assert_array_equal(waves.significant_height, record.significant_height)
    np.testing.assert_array_equal(waves.zero_crossing_period, record.zero_crossing_period)
    np.testing.assert_array_equal(waves.time, record.time)


def test_a_named_wind_column_takes_its_height_from_the_caller(tmp_path):
    header, rows = coastdat_rows()
    lines = ["time,hs,tz,wind_speed"] + [f"{t},{h},{z},{u}" for t, u, h, z in rows[:400]]
    path = tmp_path / "named.csv"
    path.write_text("\n".join(lines) + "\n")
    at_10 = site.read_sea_states(path)
    np.testing.assert_array_equal(at_10.wind_speed, [float(row[1]) for row in rows[:400]])
    assert at_10.wind_height == 10.0
    at_90 = site.read_sea_states(path, wind_height=90)
    assert at_90.wind_height == 90.0 and at_90.wind_speed[0] == pytest.approx(npd_at_10m(16.5089, 90.0), rel=1e-12)
    # u10 is at 10 m by its name; a header's own height cannot be overridden
    path.write_text("\n".join(["time,hs,tz,u10"] + lines[1:]) + "\n")
    assert site.read_sea_states(path).wind_height == 10.0
    with pytest.raises(site.SiteError, match="wind_height"):
        site.read_sea_states(path, wind_height=90)
    with pytest.raises(site.SiteError, match="wind_height"):
        site.read_sea_states(COASTDAT, wind_height=10)


def test_bad_wind_rows_are_skipped_and_counted(tmp_path):
    header, rows = coastdat_rows()
    rows = [list(row) for row in rows[:1000]]
    rows[3][1], rows[7][1], rows[11][1] = "nan", "-2.0", "MM"
    path = tmp_path / "bad.csv"
    path.write_text("\n".join([header] + [";".join(row) for row in rows]) + "\n")
    states = site.read_sea_states(path)
    assert states.n_states == 997 and states.skipped_rows == 3 and states.implausible_rows == 1
    assert np.isfinite(states.wind_speed).all() and (states.wind_speed >= 0).all()
    # a velocity component for a speed: more than 1 % negative
    for row in rows[:20]:
        row[1] = "-" + row[1]
    path.write_text("\n".join([header] + [";".join(row) for row in rows]) + "\n")
    with pytest.raises(site.SiteError, match="negative wind speeds"):
        site.read_sea_states(path)


def test_a_record_in_knots_is_refused_and_the_real_one_has_a_margin(tmp_path, record):
    knots = write_scaled(tmp_path / "knots.csv", KNOTS_PER_METRE_PER_SECOND)
    with pytest.raises(site.SiteError, match=r"knots\?") as error:
        site.read_sea_states(knots)
    message = str(error.value)
    assert "storm winds 2.34 times" in message and str(knots) in message and "read_wind=False" in message
    assert site.read_sea_states(knots, read_wind=False).n_states == 8760
    # the check: the median U10 / sqrt(Hs / 0.0246) over the 1 % of states of highest Hs
    hs, u = record.significant_height, record.wind_speed
    top = np.argsort(hs, kind="stable")[-88:]
    ratio = np.median(u[top] / np.sqrt(hs[top] / 0.0246))
    assert ratio == pytest.approx(1.268, abs=0.001) and ratio < site.LARGEST_STORM_WIND_RATIO / 1.5
    # a third more wind still reads; a wind column in other units is refused by its header
    assert site.read_sea_states(write_scaled(tmp_path / "more.csv", 4 / 3)).n_states == 8760
    header, rows = coastdat_rows()
    path = tmp_path / "kn.csv"
    path.write_text("\n".join([header.replace("(m/s)", "(kn)")] + [";".join(row) for row in rows]) + "\n")
    with pytest.raises(site.SiteError, match="wind speeds in m/s"):
        site.read_sea_states(path)


def test_speeds_above_60_m_s_are_refused_as_knots_or_gusts(tmp_path):
    header, rows = coastdat_rows()
    rows = [list(row) for row in rows[:1000]]
    for row in rows[:50]:
        row[1] = "95.0"
    path = tmp_path / "gusty.csv"
    path.write_text("\n".join([header] + [";".join(row) for row in rows]) + "\n")
    with pytest.raises(site.SiteError, match=r"knots\? gusts\?") as error:
        site.read_sea_states(path)
    assert "50 of 1000 sea states with wind speeds above 60 m/s at 10 m" in str(error.value)
    # one such row is a spike, skipped and counted
    for row in rows[1:50]:
        row[1] = rows[60][1]
    path.write_text("\n".join([header] + [";".join(row) for row in rows]) + "\n")
    states = site.read_sea_states(path)
    assert states.n_states == 999 and states.implausible_rows == 1 and states.wind_speed.max() < 60


def test_a_missing_wind_column_is_named_when_wind_is_asked_for(tmp_path):
    header, rows = coastdat_rows()
    path = tmp_path / "waves.csv"
    path.write_text("\n".join(["time,hs,tz"] + [f"{t},{h},{z}" for t, u, h, z in rows[:400]]) + "\n")
    waves = site.read_sea_states(path)
    assert waves.wind_speed is None
    with pytest.raises(site.SiteError, match="column for wind speed") as error:
        site.read_sea_states(path, require_wind=True)
    assert "'wind_speed'" in str(error.value) and "require_wind" in str(error.value)
    with pytest.raises(site.SiteError, match="wind speeds for the omae2020-wind model"):
        site.fit_joint_model(waves, "omae2020-wind")


# The joint model ------------------------------------------------------------------------------
def test_the_wind_model_knows_its_variables(joint):
    assert joint.variables == ("wind_speed", "significant_height", "zero_crossing_period") and joint.n_dim == 3
    assert joint.model.conditional_on == [None, 0, 1]
    assert set(joint.fitted) >= {"v_alpha", "v_beta", "v_delta", "hs_alpha_a", "hs_beta_d", "tz_mu_a", "tz_sigma_b"}
    assert site.fit_joint_model(site.read_sea_states(COASTDAT), "omae2020").variables == ("significant_height", "zero_crossing_period")


# The record's fit, stored before a dependence fit stopped at virocon's evaluation limit was carried on.
RECORD_FIT = {
    "v_alpha": 11.10792584644149, "v_beta": 2.7719422668372893, "v_delta": 0.7619140624999998,
    "hs_alpha_a": 0.4980052950167149, "hs_alpha_b": 0.0051068727279842355, "hs_alpha_c": 2.2773544389051446,
    "hs_beta_a": 1.0154246823382798, "hs_beta_b": 1.2983896771514247, "hs_beta_c": -0.45646045506810257, "hs_beta_d": 9.520676911387131,
    "tz_mu_a": 1.3096271243496014, "tz_mu_b": 8.055524617167896, "tz_mu_c": 1.0,
    "tz_sigma_a": 1.463527791629929e-14, "tz_sigma_b": 0.23096577500568433, "tz_sigma_c": 0.5343068334942374,
}


def test_the_records_fit_is_virocons_own(joint, record):
    """virocon finishes every dependence fit of the record within its evaluation limit, so the fit
    is virocon's to the bit, and as it was before a fit stopped at the limit was carried on."""
    virocon = site._virocon()
    descriptions, fits = site._wind_wave_descriptions(virocon)
    plain = virocon.GlobalHierarchicalModel(descriptions)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plain.fit(np.column_stack([record.wind_speed, record.significant_height, record.zero_crossing_period]), fits)
    for index in (1, 2):
        for name, dependence in plain.distributions[index].conditional_parameters.items():
            assert joint.model.distributions[index].conditional_parameters[name].parameters == dependence.parameters
    assert set(joint.fitted) == set(RECORD_FIT)
    for name, value in RECORD_FIT.items():
        assert joint.fitted[name] == pytest.approx(value, rel=1e-9, abs=1e-12), name


def test_the_marginal_of_v_follows_the_record(joint, record):
    for level in (0.5, 0.9, 0.99):
        assert joint.wind_quantile(level)[0] == pytest.approx(np.quantile(record.wind_speed, level), rel=0.03)


def test_hs_given_v_follows_the_record_in_each_wind_bin(joint, record):
    """The record's median Hs per 2 m/s bin of V against the model's at the bin's median V,
    within three standard errors of the median (its states counted by days, as a storm's
    hours are one sample rather than many)."""
    days = record.time.astype("datetime64[D]")
    compared = 0
    for low in np.arange(0.0, 30.0, 2.0):
        members = (record.wind_speed >= low) & (record.wind_speed < low + 2)
        if members.sum() < 50:
            continue
        hs = record.significant_height[members]
        error = 1.2533 * hs.std() / math.sqrt(np.unique(days[members]).size)
        model = joint.height_given_wind_quantile(0.5, np.median(record.wind_speed[members]))[0]
        assert abs(model - np.median(hs)) < 3 * error, (low, model, np.median(hs), error)
        compared += 1
    assert compared >= 9


def test_the_marginal_of_hs_agrees_with_the_hs_tz_model(joint, record):
    hs_tz = site.fit_joint_model(site.read_sea_states(COASTDAT, read_wind=False), "omae2020")
    levels = np.array([0.5, 0.9, 0.99, 0.999])
    np.testing.assert_allclose(joint.height_quantile(levels), hs_tz.height_quantile(levels), rtol=0.02)
    np.testing.assert_allclose(joint.height_cdf(joint.height_quantile(levels)), levels, atol=1e-12)
    assert joint.height_quantile(0.5)[0] == pytest.approx(np.median(record.significant_height), rel=0.03)


def test_the_diagnostics_take_the_wind_model(joint, record):
    ds = site.joint_model_diagnostics(joint)
    assert np.isfinite(ds.qq_model_significant_height).all() and np.isfinite(ds.qq_model_wind_speed).all()
    np.testing.assert_allclose(ds.qq_record_wind_speed[-1], record.wind_speed.max())
    # the site file of the wind model: its (V, Hs) contours with Tz beside, the record's wind
    ds = site.site_dataset(record, joint, [100.0])
    assert ds.wind_speed.dims == ("return_period", "contour_point") and ds.record_wind_speed.size == record.wind_speed.size
    assert ds.attrs["joint_variables"] == "wind_speed significant_height zero_crossing_period"
    restored = site.record_from_site_dataset(ds)
    np.testing.assert_array_equal(restored.wind_speed, record.wind_speed)


# Contours ---------------------------------------------------------------------------------------
def test_the_contours_grow_with_the_return_period(joint):
    maxima = [quiet_contour(joint, years).coordinates.max(axis=0) for years in (1, 10, 50, 100)]
    assert all(np.all(np.diff(maxima, axis=0)[:, :2] > 0, axis=1))
    one = quiet_contour(joint, 1)
    assert one.coordinates.shape == (180, 3) and one.variables == joint.variables and not one.surface
    assert "median of Tz given Hs" in one.period_rule
    np.testing.assert_allclose(one.zero_crossing_period, joint.period_quantile(0.5, one.significant_height))
    np.testing.assert_array_equal(np.asarray(one), one.coordinates)


def test_the_1_year_contour_holds_the_expected_share_of_the_year(joint, record):
    """States outside the (V, Hs) IFORM contour are those outside the circle of radius beta in
    standard normal space: exp(-beta^2 / 2) of them, 9.8 of 8760, if the model holds."""
    from matplotlib.path import Path as Polygon

    contour = quiet_contour(joint, 1, n_points=360)
    outside = (~Polygon(contour.coordinates[:, :2]).contains_points(np.column_stack([record.wind_speed, record.significant_height]))).sum()
    beta = norm.ppf(1 - 1 / 8766)
    expected = record.n_states * math.exp(-(beta**2) / 2)
    assert expected / 3 <= outside <= 3 * expected, (outside, expected)


def test_the_3d_surface_reaches_the_plane_contours_extremes(joint):
    plane = quiet_contour(joint, 50)
    surface = quiet_contour(joint, 50, surface=True, n_points=300)
    assert surface.coordinates.shape == (300, 3) and surface.surface and "3-D" in surface.period_rule
    # the largest V and Hs lie where the sphere's Tz coordinate is 0: on the plane contour
    np.testing.assert_allclose(surface.coordinates[:, :2].max(axis=0), plane.coordinates[:, :2].max(axis=0), rtol=0.02)
    assert surface.zero_crossing_period.max() > plane.zero_crossing_period.max()
    with pytest.raises(site.SiteError, match="surface"):
        site.contour(joint, 50, "direct_sampling", surface=True)


# How far a year reaches ---------------------------------------------------------------------------
def test_return_periods_past_three_record_lengths_are_extrapolations(joint, record):
    assert site.record_extrapolation(1.0, 3.0) == ""
    assert site.record_extrapolation(1.0, 100.0).startswith("a 100-year value from 1.0 year of data is an extrapolation by a factor 100")
    assert "by a factor 10:" in site.record_extrapolation(10.0, 100.0)
    assert "by a factor 100" in record.extrapolation(100)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert quiet_contour(joint, 1).extrapolation == "" and site.contour(joint, 2).extrapolation == ""
    with pytest.warns(site.ExtrapolationWarning, match="a 100-year value from 1.0 year of data is an extrapolation by a factor 100"):
        hundred = site.contour(joint, 100)
    assert "factor 100" in hundred.extrapolation and hundred.record_years == pytest.approx(record.years)


def test_the_site_command_fits_the_wind_model_to_the_shipped_north_sea_record(tmp_path):
    from helpers import run_cli

    code, out, err = run_cli(["site", "--example", "north-sea", "--model", "omae2020-wind", "--return-period", "50", "-o", str(tmp_path / "site")])
    assert code == 0, err
    assert "50-year iform contour (omae2020-wind): largest Hs" in out and "m/s (largest V" in out
    assert "extrapolation by a factor 50" in out
    written = tlp_ti.open_results(tmp_path / "site" / "site.nc")
    assert written.attrs["joint_model"] == "omae2020-wind" and float(written.wind_speed.max()) == pytest.approx(27.8, abs=0.5)
    assert sorted(p.name for p in (tmp_path / "site").iterdir()) == ["joint_model.png", "site.nc", "site_contours.png"]
