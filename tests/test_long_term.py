"""The long-term analysis: Gumbel fits, the long-term integral against an independent quadrature,
the state-duration bookkeeping, the discretisation's truncation bound, invariance to case order,
the contour method and the reliability index; one small end-to-end run."""

import math
from pathlib import Path

import numpy as np
import pytest
import scipy.integrate
import scipy.optimize
import scipy.stats
import xarray as xr

import tlp_ti
from tlp_ti.reliability import long_term as lt
from tlp_ti.reliability import site

SITE_A = Path(__file__).resolve().parents[1] / "studies" / "data" / "ec_benchmark_A.txt.gz"


@pytest.mark.parametrize("n", [3, 10, 200])
def test_the_vectorised_gumbel_fit_is_the_maximum_likelihood_one(n):
    rng = np.random.default_rng(n)
    samples = scipy.stats.gumbel_r.rvs(loc=5.0, scale=0.7, size=(6, n), random_state=rng)
    location, scale = lt.gumbel_fit(samples)
    for row, mu, beta in zip(samples, location, scale):
        reference = scipy.stats.gumbel_r.fit(row)
        assert mu == pytest.approx(reference[0], rel=1e-6) and beta == pytest.approx(reference[1], rel=1e-5)


def test_gumbel_fits_leave_nan_out_and_refuse_what_has_no_fit():
    samples = np.array([[1.0, 2.0, np.nan, 4.0, 3.0], [1.0, 1.0, 1.0, 1.0, 1.0], [1.0, 2.0, np.nan, np.nan, np.nan]])
    location, scale = lt.gumbel_fit(samples)
    reference = scipy.stats.gumbel_r.fit([1.0, 2.0, 4.0, 3.0])
    assert location[0] == pytest.approx(reference[0], rel=1e-6) and scale[0] == pytest.approx(reference[1], rel=1e-5)
    assert np.isnan(location[1:]).all() and np.isnan(scale[1:]).all()


# A closed case: Weibull Hs (one Tz), Gumbel short-term maxima with location and scale linear in Hs.
WEIBULL_SCALE, WEIBULL_SHAPE = 1.8, 1.4


def short_term(hs):
    return 1.0e6 + 3.0e5 * hs, 4.0e4 + 1.0e4 * hs


def quadrature_exceedance(x, power=1.0):
    def integrand(h):
        location, scale = short_term(h)
        location = location + scale * math.log(power)
        return scipy.stats.weibull_min.pdf(h, WEIBULL_SHAPE, scale=WEIBULL_SCALE) * scipy.stats.gumbel_r.sf(x, location, scale)

    return scipy.integrate.quad(integrand, 0.0, 40.0, limit=400, epsabs=0, epsrel=1e-10, points=[5, 10, 15])[0]


def weibull_bins(step=0.1, top=25.0):
    edges = np.arange(0.0, top + step / 2, step)
    centres = 0.5 * (edges[1:] + edges[:-1])
    probability = np.diff(scipy.stats.weibull_min.cdf(edges, WEIBULL_SHAPE, scale=WEIBULL_SCALE))
    return centres, probability


@pytest.mark.parametrize("power", [1.0, 6.0])
def test_the_long_term_integral_and_the_n_year_value_against_an_independent_quadrature(power):
    centres, probability = weibull_bins()
    location, scale = short_term(centres)
    target = site.exceedance_probability(100, 1.0)
    for x in (3e6, 5e6, 7e6):
        assert lt.exceedance(x, probability, location, scale, power) == pytest.approx(quadrature_exceedance(x, power), rel=0.01)
    value = lt.n_year_value(probability, location, scale, target, power)
    exact = scipy.optimize.brentq(lambda x: math.log(quadrature_exceedance(x, power)) - math.log(target), 2e6, 2e7, xtol=1.0)
    assert value == pytest.approx(exact, rel=0.01)


def test_a_simulated_window_stands_for_a_longer_state_through_the_power_of_its_law():
    location, scale = np.array([2.0e6]), np.array([1.0e5])
    x = np.array([2.3e6])
    six = lt.exceedance(x, [1.0], location, scale, power=6.0)
    assert six == pytest.approx(1.0 - scipy.stats.gumbel_r.cdf(x, location, scale) ** 6, rel=1e-12)


def test_hourly_states_and_their_return_period():
    """One bin, a Gumbel law: the 100-year value from 1-hour states is where the law's exceedance
    is one in 100 * 8766 states; from 3-hour states, one in 100 * 2922."""
    target_1h, target_3h = site.exceedance_probability(100, "1h"), site.exceedance_probability(100, "3h")
    value_1h = lt.n_year_value([1.0], [1.0e6], [1.0e5], target_1h)
    value_3h = lt.n_year_value([1.0], [1.0e6], [1.0e5], target_3h)
    assert value_1h == pytest.approx(scipy.stats.gumbel_r.isf(1 / (100 * 8766), 1.0e6, 1.0e5), rel=1e-9)
    assert value_3h == pytest.approx(scipy.stats.gumbel_r.isf(1 / (100 * 2922), 1.0e6, 1.0e5), rel=1e-9)


@pytest.fixture(scope="module")
def fitted_a():
    return site.fit_joint_model(site.read_sea_states(SITE_A), "omae2020")


def test_the_discretisation_integrates_the_joint_model_and_bounds_what_it_leaves_out(fitted_a):
    bins = lt.discretise(fitted_a, return_period=100, height_step=0.5, period_step=0.5)
    alpha = site.exceedance_probability(100, 1.0)
    assert bins.total_left_out <= 0.01 * alpha
    assert bins.probability.sum() + bins.total_left_out == pytest.approx(1.0, abs=1e-12)
    assert bins.left_out["height_beyond_grid"] == pytest.approx(1.0 - fitted_a.height_cdf(bins.height_edges[-1])[0], rel=1e-9)
    # the grid reaches beyond the data and the 100-year contour, into the region that decides the value
    assert bins.height_edges[-1] > 1.5 * site.contour(fitted_a, 100)[:, 0].max()
    # row sums are the marginal probabilities of Hs, but for the Tz tails and the dropped bins
    rows = np.digitize(bins.significant_height, bins.height_edges) - 1
    marginal = np.diff(fitted_a.height_cdf(bins.height_edges))
    np.testing.assert_allclose(np.bincount(rows, bins.probability, minlength=marginal.size), marginal, atol=2 * bins.total_left_out)


def fake_results(bins_hs, seeds, seed=0, window=3600.0):
    """A statistics-mode-like result: per case the largest restoring force drawn from a known
    Gumbel law per bin (the closed case above), the straight model 20 % lower."""
    rng = np.random.default_rng(seed)
    index = np.repeat(np.arange(bins_hs.size), seeds)
    location, scale = short_term(bins_hs[index])
    curved = scipy.stats.gumbel_r.rvs(loc=location, scale=scale, random_state=rng)
    data = np.stack([curved, 0.8 * curved], axis=1)
    ds = xr.Dataset(
        {"restoring_force_max": (("case", "model"), data), "restoring_force_min": (("case", "model"), -0.1 * data)},
        coords={"case": np.arange(index.size), "model": ["curved", "straight"], "bin": ("case", index)},
    )
    ds.attrs["simulated_window"] = window
    return ds


def weibull_sea_state_bins(step=0.25, top=20.0):
    centres, probability = weibull_bins(step, top)
    return lt.SeaStateBins(centres, np.full(centres.size, 8.0), probability, np.arange(0, top + step / 2, step), np.array([7.5, 8.5]), 1.0)


def test_the_long_term_analysis_recovers_a_known_n_year_value_within_its_interval():
    bins = weibull_sea_state_bins()
    results = fake_results(bins.significant_height, seeds=12)
    analysis = lt.long_term_analysis(results, bins, return_periods=[100.0], n_bootstrap=100, confidence=0.95)
    exact = lt.n_year_value(bins.probability, *short_term(bins.significant_height), site.exceedance_probability(100, 1.0))
    curved = analysis.sel(model="curved", return_period=100.0)
    assert float(curved.n_year_load_low) < exact < float(curved.n_year_load_high)
    assert float(curved.n_year_load) == pytest.approx(exact, rel=0.05)
    straight = analysis.sel(model="straight", return_period=100.0)
    assert float(straight.n_year_load) == pytest.approx(0.8 * float(curved.n_year_load), rel=1e-6)
    share = curved.exceedance_contribution.values
    assert share.sum() == pytest.approx(1.0) and share[bins.significant_height < 2.0].sum() < 1e-6
    assert analysis.attrs["window_to_state_power"] == 1.0


def test_each_bins_fits_do_not_depend_on_the_other_bins():
    """Populations are the bins: a bin's fit and its bootstrap resamples are the same whatever
    else was simulated, and the result is the same however the cases are ordered between bins."""
    bins = weibull_sea_state_bins(step=1.0)
    results = fake_results(bins.significant_height, seeds=5)
    first = lt.long_term_analysis(results, bins, n_bootstrap=20)
    fewer = lt.long_term_analysis(results.isel(case=results["bin"].values != 3), bins, n_bootstrap=20)
    others = [b for b in range(bins.n_bins) if b != 3]
    for name in ("short_term_location", "short_term_scale", "bootstrap_location", "bootstrap_scale"):
        np.testing.assert_array_equal(first[name].sel(bin=others).values, fewer[name].sel(bin=others).values)
    interleaved = results.isel(case=np.argsort(np.arange(results.sizes["case"]) % 5, kind="stable"))
    reordered = lt.long_term_analysis(interleaved, bins, n_bootstrap=20)
    # the history attribute stamps the second each analysis was made: everything else must match
    for analysis in (first, reordered):
        del analysis.attrs["history"]
    xr.testing.assert_identical(first, reordered)


def test_bins_left_unsimulated_are_stated_and_fits_that_failed_are_bounded():
    bins = weibull_sea_state_bins(step=1.0)
    results = fake_results(bins.significant_height, seeds=4)
    results = results.isel(case=results["bin"].values != 0)
    analysis = lt.long_term_analysis(results, bins, n_bootstrap=0)
    assert analysis.attrs["left_out_not_simulated"] == pytest.approx(bins.probability[0])
    # a bin whose seeds all diverged has no fit: it counts as exceeding every load
    broken = results.copy(deep=True)
    broken["restoring_force_max"][broken["bin"].values == 18] = np.nan
    bound = lt.long_term_analysis(broken, bins, n_bootstrap=0)
    assert np.isnan(bound.short_term_location.sel(model="curved", bin=18))
    assert (bound.exceedance_per_state.values >= bins.probability[18] - 1e-15).all()


def test_the_contour_design_value_is_the_largest_fractile_over_the_points():
    rng = np.random.default_rng(2)
    points, seeds = 4, 30
    index = np.repeat(np.arange(points), seeds)
    location = np.array([2.0e6, 3.0e6, 2.5e6, 1.0e6])[index]
    maxima = scipy.stats.gumbel_r.rvs(loc=location, scale=1e5, random_state=rng)
    ds = xr.Dataset(
        {"restoring_force_max": (("case", "model"), maxima[:, None]), "restoring_force_min": (("case", "model"), np.zeros((index.size, 1)))},
        coords={
            "model": ["curved"],
            "contour_point": ("case", index),
            "return_period": ("case", np.full(index.size, 100.0)),
            "significant_height": ("case", np.array([8.0, 11.0, 10.0, 6.0])[index]),
            "zero_crossing_period": ("case", np.array([8.0, 10.0, 11.0, 12.0])[index]),
        },
        attrs={"simulated_window": 1800.0},
    )
    result = lt.contour_analysis(ds, state_duration=1.0, fractile=0.9)
    fractiles = result.fractile_load.sel(model="curved", return_period=100.0).values
    assert np.argmax(fractiles) == 1
    assert float(result.design_load.sel(model="curved", return_period=100.0)) == fractiles.max()
    location_1, scale_1 = lt.gumbel_fit(maxima[index == 1][None])
    expected = location_1[0] + scale_1[0] * math.log(2.0) - scale_1[0] * math.log(-math.log(0.9))
    assert fractiles[1] == pytest.approx(expected, rel=1e-12)


def test_the_failure_probability_of_a_nearly_certain_capacity_is_the_annual_exceedance():
    bins = weibull_sea_state_bins(step=0.5)
    results = fake_results(bins.significant_height, seeds=8)
    analysis = lt.long_term_analysis(results, bins, n_bootstrap=30)
    capacity = float(analysis.n_year_load.sel(model="curved", return_period=100.0))
    reliability = lt.failure_probability(analysis, capacity_median=capacity, capacity_cov=1e-4)
    # a capacity equal to the 100-year load is exceeded in a year with probability 1 - (1 - 1/(100 n))^n
    assert float(reliability.annual_failure_probability.sel(model="curved")) == pytest.approx(-math.expm1(-0.01), rel=0.01)
    assert float(reliability.reliability_index.sel(model="curved")) == pytest.approx(-scipy.stats.norm.ppf(-math.expm1(-0.01)), rel=0.01)
    per_state = lt.exceedance(
        capacity, bins.probability, analysis.short_term_location.sel(model="straight").values, analysis.short_term_scale.sel(model="straight").values
    )
    straight = float(reliability.annual_failure_probability.sel(model="straight"))
    assert straight == pytest.approx(float(lt.annual(per_state, 8766.0)), rel=0.01) and straight < 1e-3
    low, high = (float(reliability[f"annual_failure_probability_{side}"].sel(model="curved")) for side in ("low", "high"))
    assert low < float(reliability.annual_failure_probability.sel(model="curved")) < high
    with pytest.raises(tlp_ti.ParameterError, match="capacity"):
        lt.failure_probability(analysis)


def test_sea_state_cases_give_independent_seas_and_keep_seeds_when_more_are_added():
    base = tlp_ti.paper_case()
    cases, coordinates = lt.sea_state_cases(base, [2.0, 6.0], [6.0, 8.0], seeds=3, stride=5)
    assert [c.sea.realization for c in cases] == [0, 1, 2, 5, 6, 7]
    more, more_coordinates = lt.sea_state_cases(base, [6.0], [8.0], seeds=5, points=[1], skip=3)
    assert [c.sea.realization for c in more] == [8, 9] and more_coordinates["point"].tolist() == [1, 1]
    case = cases[3]
    assert case.sea.spectrum == "jonswap" and case.sea.significant_height == 6.0
    assert case.sea.peak_period * site.zero_crossing_ratio(case.sea.gamma) == pytest.approx(8.0)
    assert case.sea.wave_grid_step == pytest.approx(min(0.5, case.sea.peak_period / 28))
    assert case.initial.surge == pytest.approx(lt.current_offset(base)) and 4.0 < case.initial.surge < 4.7


def test_a_small_long_term_run_end_to_end(fitted_a):
    tlp_ti.init()
    bins = lt.discretise(fitted_a, return_period=100, height_step=3.0, period_step=3.0, relative_left_out=0.5)
    base = tlp_ti.paper_case(**{"tether.length": 300.0, "sea.water_depth": 335.0, "solver.node_spacing": 20.0})
    results, analysis = lt.run_long_term(base, bins, seeds=4, pilot_seeds=3, window=300.0, spinup=100.0, return_periods=[100.0], n_bootstrap=20)
    assert (results.status.values == 0).all()
    assert set(np.unique(analysis.bin_seeds.values)) <= {0, 3, 4} and (analysis.bin_seeds.values == 4).any()
    skipped = analysis.bin_seeds.values == 0
    assert (bins.significant_height[skipped] < analysis.attrs["skipped_rows_below_hs"]).all()
    assert analysis.attrs["skipped_rows_relative_bound"] <= 0.01
    values = analysis.n_year_load.sel(return_period=100.0)
    assert np.isfinite(values).all()
    assert (analysis.n_year_load_low <= analysis.n_year_load).all() and (analysis.n_year_load <= analysis.n_year_load_high).all()
    assert analysis.attrs["window_to_state_power"] == 12.0


def test_the_bound_on_unsimulated_lower_rows_holds_for_a_load_growing_with_hs():
    """Bins whose loads grow with Hs: the bound from the lowest simulated row is at least the
    exceedance the lower rows really add at the N-year load."""
    bins = weibull_sea_state_bins(step=0.5)
    results = fake_results(bins.significant_height, seeds=40)
    simulated = bins.significant_height >= 4.0
    partial = results.isel(case=np.flatnonzero(simulated[results["bin"].values]))
    analysis = lt.long_term_analysis(partial, bins, [100.0], n_bootstrap=0)
    bound = lt.lower_rows_bound(analysis, bins, simulated)
    value = float(analysis.n_year_load.sel(model="curved", return_period=100.0))
    location, scale = short_term(bins.significant_height[~simulated])
    true = float((bins.probability[~simulated] * scipy.stats.gumbel_r.sf(value, location, scale)).sum())
    assert true <= bound < 1e-3 * site.exceedance_probability(100, 1.0)
    assert lt.lower_rows_bound(analysis, bins, np.ones(bins.n_bins, dtype=bool)) == 0.0
