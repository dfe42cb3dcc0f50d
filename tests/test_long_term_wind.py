"""The long-term analysis over wind and waves: the static offset under current, wind and drift,
the bins of the 3-D joint model (V, Hs, Tz) against its marginals, the 2-D bins unchanged, the
stopping bound with wind, a small run with and without wind, and seeds that are the bins' own."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.stats
import xarray as xr

import tlp_ti
from tlp_ti.physics.drift import DriftTable
from tlp_ti.reliability import long_term as lt
from tlp_ti.reliability import site
from tlp_ti.reliability.steepness import DNV_LIMIT

COASTDAT = Path(__file__).resolve().parent / "data" / "site_wind_coastdat2_2014.csv.gz"
SMALL = {"tether.length": 300.0, "sea.water_depth": 335.0, "solver.nodes": 10}
TINY_RUN = {"window": 300.0, "spinup": 200.0, "return_periods": [100.0]}
# A drift coefficient held at one value: a random sea's mean drift is then D sum a_j^2 = D Hs^2 / 8.
CONSTANT_DRIFT = DriftTable(omega=(0.2, 2.0), coefficient=(5.0e4, 5.0e4), source="constant")


@pytest.fixture(scope="module")
def records():
    return site.read_sea_states(COASTDAT)


@pytest.fixture(scope="module")
def wind_model(records):
    return site.fit_joint_model(records, "omae2020-wind")


@pytest.fixture(scope="module")
def wave_model(records):
    return site.fit_joint_model(records, "omae2020")


def with_drift(case, table=CONSTANT_DRIFT):
    return dataclasses.replace(case, platform=dataclasses.replace(case.platform, drift="mean", drift_table=table))


# Static offset -------------------------------------------------------------------------------
def test_the_static_offset_is_current_wind_and_drift_over_the_straight_stiffness():
    case = tlp_ti.paper_case(
        **{
            "sea.spectrum": "jonswap", "sea.significant_height": 8.0, "sea.peak_period": 12.0,
            "wind.speed": 25.0, "wind.spectrum": "npd", "current.wind_factor": 0.02, "current.wind_depth": 50.0, "solver.nodes": 10,
        }
    )
    case = with_drift(case)
    rho = case.sea.water_density
    current = sum(
        0.5 * rho * e.drag_coefficient * e.area * (float(case.current.speed(e.depth, case.keel_depth)) + 0.02 * 25.0 * max(1.0 - e.depth / 50.0, 0.0)) ** 2
        for e in case.platform.elements
    )
    profile = 1.0 + 5.73e-2 * math.sqrt(1.0 + 0.148 * 25.0) * math.log(case.platform.wind_height / 10.0)
    wind = 0.5 * case.wind.air_density * case.platform.wind_shape_coefficient * case.platform.wind_area * (25.0 * profile) ** 2
    synthesis = case.sea.synthesis(800.0)
    drift = 5.0e4 * float(np.sum(synthesis.amplitude**2))
    assert drift == pytest.approx(5.0e4 * 8.0**2 / 8.0, rel=0.03)
    stiffness = case.tether.count * case.tether.tension / case.tether.length
    assert lt.static_offset(case, 800.0) == pytest.approx((current + wind + drift) / stiffness, rel=1e-12)
    # each force moves the platform, the wind most: tens of metres in all
    calm = tlp_ti.paper_case(**{"solver.nodes": 10})
    assert lt.static_offset(calm) == pytest.approx(4.334596875, rel=1e-12)
    assert lt.static_offset(case, 800.0) > lt.static_offset(case.with_values({"platform.drift": "none"})) > lt.static_offset(calm) + 5.0
    # the older name is the same offset
    assert lt.current_offset(case) == lt.static_offset(case)
    # a regular wave's drift is a^2 D
    regular = with_drift(tlp_ti.paper_case(**{"solver.nodes": 10}))
    assert lt.static_offset(regular) - lt.static_offset(calm) == pytest.approx(5.0e4 * regular.sea.amplitude**2 / stiffness, rel=1e-12)


def test_site_cases_start_at_their_own_static_offset():
    base = with_drift(tlp_ti.paper_case(**{"solver.nodes": 10}))
    cases, coordinates = lt.sea_state_cases(base, [4.0, 8.0], [7.0, 9.0], seeds=2, wind_speed=[10.0, 30.0], wind_spectrum="npd", duration=500.0)
    assert coordinates["wind_speed"].tolist() == [10.0, 10.0, 30.0, 30.0]
    assert [c.wind.speed for c in cases] == [10.0, 10.0, 30.0, 30.0] and {c.wind.spectrum for c in cases} == {"npd"}
    for case in cases:
        assert case.initial.surge == lt.static_offset(case, 500.0)
    # the offset grows with the wind; the drift is the realization's own mean, the same for every
    # seed of a spectrum's amplitudes, not for Rayleigh ones
    assert cases[2].initial.surge > cases[0].initial.surge + 5.0
    assert cases[0].initial.surge == cases[1].initial.surge
    rayleigh, _ = lt.sea_state_cases(base.with_values({"sea.random_amplitudes": True}), [4.0], [7.0], seeds=2, wind_speed=10.0, duration=500.0)
    assert rayleigh[0].initial.surge != rayleigh[1].initial.surge
    assert rayleigh[0].initial.surge == pytest.approx(cases[0].initial.surge, rel=0.05)


# Bins of wind and waves ------------------------------------------------------------------------
def test_the_wind_bins_integrate_the_3d_model_and_bound_what_they_leave_out(wind_model, wave_model):
    bins = lt.discretise(wind_model, return_period=100)
    alpha = site.exceedance_probability(100, 1.0)
    assert bins.has_wind and bins.n_bins > 1000
    assert set(bins.left_out) == {"wind_beyond_grid", "height_beyond_grid", "period_beyond_grid", "improbable_bins"}
    assert bins.total_left_out <= 0.01 * alpha
    assert bins.probability.sum() + bins.total_left_out == pytest.approx(1.0, abs=1e-12)
    edges = bins.wind_edges
    assert edges[0] == 0.0 and np.allclose(np.diff(edges), 2.0) and edges[-1] >= float(wind_model.wind_quantile(1 - 0.0025 * alpha)[0])
    assert bins.left_out["wind_beyond_grid"] == pytest.approx(1.0 - float(wind_model.wind_cdf(edges[-1])[0]), rel=1e-9)
    # a V row holds P(V bin), but for what is left out
    rows = np.digitize(bins.wind_speed, edges) - 1
    np.testing.assert_allclose(np.bincount(rows, bins.probability, minlength=edges.size - 1), np.diff(wind_model.wind_cdf(edges)), atol=bins.total_left_out)
    # an Hs row holds the model's marginal of Hs (V integrated out), and near the 2-D fit's
    he = bins.height_edges
    by_height = np.bincount(np.digitize(bins.significant_height, he) - 1, bins.probability, minlength=he.size - 1)
    np.testing.assert_allclose(by_height, np.diff(wind_model.height_cdf(he)), atol=1e-4)
    wave_marginal = np.diff(wave_model.height_cdf(he))
    body = (he[:-1] >= 1.0) & (by_height > 1e-3)
    assert body.sum() >= 8
    np.testing.assert_allclose(by_height[body], wave_marginal[body], rtol=0.05)
    # a bin's cell is its place in the (V, Hs, Tz) grid
    assert np.unique(bins.cell).size == bins.n_bins and bins.grid.shape == (edges.size - 1, he.size - 1, bins.period_edges.size - 1)
    probability, left = lt.reweighted_bins(bins, wind_model)
    np.testing.assert_array_equal(probability, bins.probability)
    assert left["outside_bins"] == pytest.approx(bins.left_out["improbable_bins"], rel=1e-6)


def test_a_wind_bin_is_p_of_v_times_p_of_hs_given_v_times_p_of_tz_given_hs(wind_model):
    bins = lt.discretise(wind_model, return_period=10, height_step=1.0, period_step=1.0, wind_step=3.0, sub_steps=1, steepness_limit="none", relative_left_out=0.5)
    ve, he, te = bins.wind_edges, bins.height_edges, bins.period_edges
    for b in np.argsort(-bins.probability)[:3].tolist() + [int(np.argmax(bins.wind_speed))]:
        v, h, t = bins.wind_speed[b], bins.significant_height[b], bins.zero_crossing_period[b]
        i, k, m = (int(np.searchsorted(e, x)) - 1 for e, x in ((ve, v), (he, h), (te, t)))
        p_wind = float(np.diff(wind_model.wind_cdf(ve[i : i + 2]))[0])
        p_height = float(np.diff(wind_model.height_given_wind_cdf(he[k : k + 2], v))[0])
        p_period = float(np.diff(wind_model.period_cdf(te[m : m + 2], h))[0])
        assert bins.probability[b] == pytest.approx(p_wind * p_height * p_period, rel=1e-9)


def test_the_steepness_limit_acts_on_hs_and_tz_within_each_wind_bin(wind_model):
    options = {"return_period": 100, "height_step": 1.0, "period_step": 1.0, "wind_step": 4.0}
    moved = lt.discretise(wind_model, **options)
    free = lt.discretise(wind_model, steepness_limit="none", **options)
    cut = lt.discretise(wind_model, steepness_handling="cut", **options)
    assert moved.moved_probability.sum() > 0 and cut.left_out["beyond_steepness_limit"] > 0
    beyond = moved.beyond_steepness_limit
    assert beyond.any()
    np.testing.assert_allclose(moved.zero_crossing_period[beyond], DNV_LIMIT.limiting_zero_crossing_period(moved.significant_height[beyond]), rtol=1e-12)
    # moving along Tz keeps the law of (V, Hs): each (V, Hs) row sums alike with and without the limit
    for bins in (moved, free):
        assert bins.probability.sum() + bins.total_left_out == pytest.approx(1.0, abs=1e-12)
    key_moved = np.digitize(moved.wind_speed, moved.wind_edges) * 1000 + np.digitize(moved.significant_height, moved.height_edges)
    key_free = np.digitize(free.wind_speed, free.wind_edges) * 1000 + np.digitize(free.significant_height, free.height_edges)
    common = np.intersect1d(key_moved, key_free)
    sums_moved = np.array([moved.probability[key_moved == k].sum() for k in common])
    sums_free = np.array([free.probability[key_free == k].sum() for k in common])
    np.testing.assert_allclose(sums_moved, sums_free, atol=moved.total_left_out + free.total_left_out)
    # what the limit cuts is the share the moved bins took
    assert cut.left_out["beyond_steepness_limit"] == pytest.approx(moved.moved_probability.sum(), rel=0.02)


def test_the_wind_bins_summed_over_v_are_the_marginal_model_of_hs_and_tz(wind_model):
    bins = lt.discretise(wind_model, return_period=100, height_step=1.0, period_step=1.0, wind_step=2.0)
    three = lt.cell_probabilities(wind_model, bins.grid)
    two = lt.cell_probabilities(wind_model, dataclasses.replace(bins.grid, wind_edges=None))
    assert three["probability"].shape == bins.grid.shape and two["probability"].ndim == 2
    np.testing.assert_allclose(three["probability"].sum(axis=0), two["probability"], atol=2e-5)
    np.testing.assert_allclose(three["moved"].sum(axis=0), two["moved"], atol=2e-5)


def _separate_cell_probabilities(joint, grid):
    """cell_probabilities as it was while the 2-D and the 3-D paths each applied the steepness
    limit to Tz given Hs themselves: the reference the shared helper must equal to the bit."""
    slice_height, slice_edges = grid.slices()
    edges = grid.period_edges
    heights = np.repeat(slice_height.ravel(), edges.size)
    periods = np.tile(edges, slice_height.size)
    conditional = joint.period_cdf(periods, heights).reshape(*slice_height.shape, edges.size)
    if grid.limit is not None:
        limiting = grid.limit.limiting_zero_crossing_period(slice_height.ravel(), grid.gamma).reshape(slice_height.shape)
        below = joint.period_cdf(limiting.ravel(), slice_height.ravel()).reshape(slice_height.shape)
        conditional = np.maximum(conditional, below[..., None])
        cell = np.clip(np.searchsorted(edges, limiting, side="right") - 1, 0, edges.size - 1)
    cut = 0.0
    if grid.wind_edges is None:
        slice_cdf = joint.height_cdf(slice_edges.ravel()).reshape(slice_edges.shape)
        slice_probability = np.diff(slice_cdf, axis=1)
        moved = np.zeros((slice_height.shape[0], edges.size - 1))
        if grid.limit is not None and grid.handling == "move":
            inside = cell < edges.size - 1
            weight = slice_probability * below * inside
            np.add.at(moved, (np.repeat(np.arange(slice_height.shape[0]), grid.sub_steps)[inside.ravel()], cell.ravel()[inside.ravel()]), weight.ravel()[inside.ravel()])
        elif grid.limit is not None:
            cut = float((slice_probability * below).sum())
        probability = (slice_probability[:, :, None] * np.diff(conditional, axis=2)).sum(axis=1) + moved
        return probability, moved, cut
    wind_middle, wind_slice_edges = grid.wind_slices()
    n_wind, n_height = wind_middle.shape[0], slice_height.shape[0]
    wind_cdf = joint.wind_cdf(wind_slice_edges.ravel()).reshape(wind_slice_edges.shape)
    wind_probability = np.diff(wind_cdf, axis=1).ravel()
    speeds = wind_middle.ravel()
    given = joint.height_given_wind_cdf(slice_edges.ravel()[None, :], speeds[:, None]).reshape(speeds.size, *slice_edges.shape)
    slice_probability = (wind_probability[:, None, None] * np.diff(given, axis=2)).reshape(n_wind, grid.sub_steps, n_height, grid.sub_steps).sum(axis=1)
    moved = np.zeros((n_wind, n_height, edges.size - 1))
    if grid.limit is not None and grid.handling == "move":
        inside = (cell < edges.size - 1).ravel()
        rows = np.repeat(np.arange(n_height), grid.sub_steps)[inside]
        for v in range(n_wind):
            np.add.at(moved[v], (rows, cell.ravel()[inside]), (slice_probability[v] * below).ravel()[inside])
    elif grid.limit is not None:
        cut = float((slice_probability * below[None]).sum())
    probability = np.einsum("vhs,hst->vht", slice_probability, np.diff(conditional, axis=2)) + moved
    return probability, moved, cut


@pytest.mark.parametrize("limit", ["dnv", "none", 0.05])
@pytest.mark.parametrize("handling", ["move", "cut"])
def test_one_steepness_handling_serves_the_2d_and_3d_cells_as_before(wind_model, wave_model, limit, handling):
    options = {"return_period": 50, "height_step": 1.0, "period_step": 1.0, "steepness_limit": limit, "steepness_handling": handling}
    wind_grid = lt.discretise(wind_model, wind_step=4.0, **options).grid
    grids = [(wind_model, wind_grid), (wind_model, dataclasses.replace(wind_grid, wind_edges=None)), (wave_model, lt.discretise(wave_model, **options).grid)]
    for joint, grid in grids:
        shared = lt.cell_probabilities(joint, grid)
        probability, moved, cut = _separate_cell_probabilities(joint, grid)
        assert np.array_equal(shared["probability"], probability) and np.array_equal(shared["moved"], moved)
        assert shared["beyond_steepness_limit"] == cut
        assert (moved.sum() > 0) == (limit != "none" and handling == "move") and (cut > 0) == (limit != "none" and handling == "cut")


def test_bins_of_a_2d_model_are_unchanged(wave_model):
    """Stored from the code before wind bins existed (identical there to the last bit)."""
    bins = lt.discretise(wave_model, return_period=100)
    assert not bins.has_wind and bins.wind_speed is None and bins.grid.wind_edges is None
    assert bins.n_bins == 260
    assert set(bins.left_out) == {"height_beyond_grid", "period_beyond_grid", "improbable_bins"}
    assert bins.left_out["height_beyond_grid"] == pytest.approx(3.765848410886008e-09, rel=1e-12)
    assert bins.left_out["improbable_bins"] == pytest.approx(3.783519350408327e-09, rel=1e-12)
    assert bins.left_out["period_beyond_grid"] == 0.0
    top = np.argsort(-bins.probability)[:3]
    assert top.tolist() == [20, 21, 36]
    np.testing.assert_allclose(bins.probability[top], [0.07572631159007286, 0.07307075660500388, 0.07274190527503609], rtol=1e-12)
    assert float(bins.probability.sum()) == pytest.approx(0.9999999924506323, rel=1e-14)
    assert float((bins.probability * bins.significant_height).sum()) == pytest.approx(1.5271172998207083, rel=1e-12)
    assert float((bins.probability * bins.zero_crossing_period).sum()) == pytest.approx(4.363017426440001, rel=1e-12)
    assert float(bins.moved_probability.sum()) == pytest.approx(0.0012111474235958284, rel=1e-12)
    assert int(bins.beyond_steepness_limit.sum()) == 30 and int(bins.cell.sum()) == 95908


def test_2d_site_cases_are_built_as_before():
    """Without wind the cases are those the code built before: the current's offset, one dict."""
    base = tlp_ti.paper_case(**{"solver.nodes": 10})
    cases, coordinates = lt.sea_state_cases(base, [2.0, 6.0], [6.0, 8.0], seeds=2, stride=5)
    assert "wind_speed" not in coordinates
    rho = base.sea.water_density
    drag = sum(0.5 * rho * e.drag_coefficient * e.area * float(base.current.speed(e.depth, base.keel_depth)) ** 2 for e in base.platform.elements)
    offset = drag / base.tether.straight_stiffness()
    expected = []
    for point, (hs, tz) in enumerate([(2.0, 6.0), (6.0, 8.0)]):
        peak, gamma = site.peak_period(hs, tz)
        for r in range(2):
            expected.append(
                base.with_values(
                    {
                        "sea.spectrum": "jonswap", "sea.significant_height": hs, "sea.peak_period": float(peak), "sea.gamma": float(gamma),
                        "sea.seed": 0, "sea.realization": point * 5 + r, "sea.wave_grid_step": min(0.5, peak / 28.0), "initial.surge": offset,
                    }
                )
            )
    assert cases == expected


# Analysis and stopping bound with wind ----------------------------------------------------------
def closed_wind_bins():
    """(V, Hs) bins of a closed case, one Tz: V Weibull, Hs given V Weibull with a scale growing
    with V."""
    v_edges, h_edges = np.arange(0.0, 41.0, 4.0), np.arange(0.0, 20.5, 0.5)
    v_centres, h_centres = 0.5 * (v_edges[1:] + v_edges[:-1]), 0.5 * (h_edges[1:] + h_edges[:-1])
    p_wind = np.diff(scipy.stats.weibull_min.cdf(v_edges, 2.0, scale=10.0))
    speed, height = np.meshgrid(v_centres, h_centres, indexing="ij")
    p_height = np.diff(scipy.stats.weibull_min.cdf(h_edges[None, :], 1.5, scale=0.5 + 0.1 * v_centres[:, None]), axis=1)
    probability = (p_wind[:, None] * p_height).ravel()
    keep = probability > 0
    return lt.SeaStateBins(
        height.ravel()[keep], np.full(keep.sum(), 8.0), probability[keep], h_edges, np.array([7.5, 8.5]), 1.0,
        wind_speed=speed.ravel()[keep], wind_edges=v_edges,
    )


def closed_short_term(hs, speed):
    return 1.0e6 + 3.0e5 * hs + 2.0e3 * speed**2, 4.0e4 + 1.0e4 * hs


def closed_results(bins, seeds, seed=0):
    rng = np.random.default_rng(seed)
    index = np.repeat(np.arange(bins.n_bins), seeds)
    location, scale = closed_short_term(bins.significant_height[index], bins.wind_speed[index])
    curved = scipy.stats.gumbel_r.rvs(loc=location, scale=scale, random_state=rng)
    ds = xr.Dataset(
        {"restoring_force_max": (("case", "model"), curved[:, None]), "restoring_force_min": (("case", "model"), -0.1 * curved[:, None])},
        coords={"case": np.arange(index.size), "model": ["curved"], "bin": ("case", index)},
    )
    ds.attrs["simulated_window"] = 3600.0
    return ds


def test_the_analysis_over_wind_bins_records_v_and_the_share_by_v():
    bins = closed_wind_bins()
    results = closed_results(bins, seeds=10)
    analysis = lt.long_term_analysis(results, bins, [100.0], n_bootstrap=0)
    np.testing.assert_array_equal(analysis.bin_wind_speed.values, bins.wind_speed)
    assert analysis.bin_wind_speed.attrs["units"] == "m s-1"
    share = analysis.exceedance_contribution_by_wind_speed.sel(model="curved", return_period=100.0)
    np.testing.assert_array_equal(analysis.wind_speed_bin.values, np.unique(bins.wind_speed))
    assert float(share.sum()) == pytest.approx(1.0)
    contribution = analysis.exceedance_contribution.sel(model="curved", return_period=100.0).values
    for v in (10.0, 30.0):
        assert float(share.sel(wind_speed_bin=v)) == pytest.approx(contribution[bins.wind_speed == v].sum(), rel=1e-12)
    # the storms carry the exceedance
    assert float(share.sel(wind_speed_bin=slice(20.0, None)).sum()) > 0.5
    exact = lt.n_year_value(bins.probability, *closed_short_term(bins.significant_height, bins.wind_speed), site.exceedance_probability(100, 1.0))
    assert float(analysis.n_year_load.sel(model="curved", return_period=100.0)) == pytest.approx(exact, rel=0.05)
    # the bins' cases in another order (each bin's seeds in theirs) give the same analysis
    rank = np.random.default_rng(3).permutation(bins.n_bins)[results["bin"].values]
    shuffled = results.isel(case=np.argsort(rank, kind="stable"))
    again = lt.long_term_analysis(shuffled, bins, [100.0], n_bootstrap=0)
    for ds in (analysis, again):
        del ds.attrs["history"]
    xr.testing.assert_identical(analysis, again)


def test_the_bound_on_lower_rows_holds_with_wind():
    bins = closed_wind_bins()
    results = closed_results(bins, seeds=40)
    simulated = bins.significant_height >= 4.0
    partial = results.isel(case=np.flatnonzero(simulated[results["bin"].values]))
    analysis = lt.long_term_analysis(partial, bins, [100.0], n_bootstrap=0)
    bound = lt.lower_rows_bound(analysis, bins, simulated)
    value = float(analysis.n_year_load.sel(model="curved", return_period=100.0))
    location, scale = closed_short_term(bins.significant_height[~simulated], bins.wind_speed[~simulated])
    true = float((bins.probability[~simulated] * scipy.stats.gumbel_r.sf(value, location, scale)).sum())
    assert true <= bound < 1e-3 * site.exceedance_probability(100, 1.0)
    # the bound takes each lower bin's V: against the row's worst bin for all, it is tighter
    row = simulated & (bins.significant_height == bins.significant_height[simulated].min())
    fit = analysis.short_term_location.sel(model="curved").values, analysis.short_term_scale.sel(model="curved").values
    worst = float(lt.survival(value, fit[0][row], fit[1][row]).max())
    assert bound < worst * bins.probability[~simulated].sum()


# Runs ----------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def small_wind_runs(wind_model):
    tlp_ti.init()
    bins = lt.discretise(wind_model, return_period=100, height_step=2.0, period_step=3.0, wind_step=6.0, relative_left_out=0.5)
    base = tlp_ti.paper_case(**SMALL)
    runs = {"npd": lt.run_long_term(base, bins, seeds=3, pilot_seeds=3, n_bootstrap=10, wind_spectrum="npd", rows_per_step=1, **TINY_RUN)}
    calm = dataclasses.replace(bins, wind_speed=np.zeros(bins.n_bins))
    runs["calm"] = lt.run_long_term(base, calm, seeds=3, pilot_seeds=3, n_bootstrap=10, wind_spectrum="npd", rows_per_step=1, **TINY_RUN)
    return bins, runs


def test_a_small_long_term_run_over_wind_and_waves(small_wind_runs):
    bins, runs = small_wind_runs
    results, analysis = runs["npd"]
    assert (results.status.values == 0).all()
    # each case ran at its bin's wind, from its static offset
    np.testing.assert_array_equal(results.wind_speed.values, bins.wind_speed[results.bin.values])
    assert set(results.wind_spectrum.values.tolist()) == {"npd"}
    np.testing.assert_array_equal(analysis.bin_wind_speed.values, bins.wind_speed)
    values = analysis.n_year_load.sel(return_period=100.0)
    assert np.isfinite(values).all() and (analysis.n_year_load_low <= values).all() and (values <= analysis.n_year_load_high).all()
    # the pilot stopped above the lowest rows: every V bin of a row or none of them
    skipped = analysis.bin_seeds.values == 0
    assert skipped.any() and (bins.significant_height[skipped] < analysis.attrs["skipped_rows_below_hs"]).all()
    assert (analysis.bin_seeds.values[bins.significant_height >= analysis.attrs["skipped_rows_below_hs"]] == 3).all()
    assert 0 < analysis.attrs["skipped_rows_relative_bound"] <= 0.01
    assert analysis.attrs["skipped_rows_assumption"].endswith("at a given Tz and wind speed")
    assert analysis.attrs["left_out_wind_beyond_grid"] == bins.left_out["wind_beyond_grid"]
    assert analysis.attrs["wind_spectrum"] == "npd"
    share = analysis.exceedance_contribution_by_wind_speed.sel(model="curved", return_period=100.0)
    assert float(share.sum()) == pytest.approx(1.0) and float(share.sel(wind_speed_bin=slice(15.0, None)).sum()) > 0.5


def test_wind_raises_the_n_year_load_of_the_paper_platform(small_wind_runs):
    """The wind's steady drag moves the platform 10-15 m further in a storm (2700 m^2 at 33 m),
    and the gusts swing it about that offset: the connection load, n T sin(theta) at the top,
    grows with both."""
    _, runs = small_wind_runs
    windy, calm = runs["npd"][1], runs["calm"][1]
    assert (calm.bin_wind_speed.values == 0).all()
    for model in ("curved", "straight"):
        with_wind = float(windy.n_year_load.sel(model=model, return_period=100.0))
        without = float(calm.n_year_load.sel(model=model, return_period=100.0))
        assert with_wind > 1.1 * without


def test_same_seeds_give_the_same_loads_whatever_the_order_of_the_bins(wind_model):
    tlp_ti.init()
    bins = lt.discretise(wind_model, return_period=100, height_step=3.0, period_step=3.0, wind_step=8.0, relative_left_out=0.5)
    chosen = np.argsort(-bins.significant_height, kind="stable")[:3]
    base = tlp_ti.paper_case(**SMALL)

    def run(order):
        picked = chosen[order]
        cases, coordinates = lt.sea_state_cases(base, bins.significant_height[picked], bins.zero_crossing_period[picked], 3, points=picked, wind_speed=bins.wind_speed[picked], wind_spectrum="npd", duration=400.0)
        ds = lt.simulate_sea_states(cases, coordinates, window=200.0, spinup=200.0, models=("curved",))
        return ds.isel(case=np.lexsort((ds.sea_realization.values, ds.point.values)))

    forward, backward = run(np.arange(3)), run(np.arange(3)[::-1])
    for name in ("restoring_force_max", "restoring_force_min", "surge_mean"):
        np.testing.assert_array_equal(forward[name].values, backward[name].values)
    np.testing.assert_array_equal(forward.wind_speed.values, backward.wind_speed.values)


# Contour ------------------------------------------------------------------------------------------
@pytest.mark.filterwarnings("ignore::tlp_ti.reliability.site.ExtrapolationWarning")
def test_the_contour_method_over_the_wind_models_v_hs_contour(wind_model):
    tlp_ti.init()
    base = tlp_ti.paper_case(**SMALL)
    results, analysis = lt.run_contour(base, wind_model, [100.0], points=3, seeds=3, n_bootstrap=10, wind_spectrum="npd", window=300.0, spinup=200.0)
    contour = site.contour(wind_model, 100.0)
    speeds = analysis.wind_speed.sel(return_period=100.0).values
    hs = analysis.significant_height.sel(return_period=100.0).values
    # the point of largest Hs, at its V
    top = int(np.argmax(contour.significant_height))
    assert hs.max() == pytest.approx(contour.significant_height[top], rel=1e-9)
    assert speeds[np.argmax(hs)] == pytest.approx(contour.wind_speed[top], rel=1e-9)
    np.testing.assert_array_equal(np.sort(np.unique(results.wind_speed.values)), np.sort(speeds))
    assert np.isfinite(analysis.design_load.values).all()
