"""The record bootstrap of the wind model: a one-year record resampled in ten-day blocks within
its seasons (its calendar months could only give the record back), whole states moved (a
state's wind with its waves), refits equal to the plain fit, reproducible whatever the threads,
a spread of the N-year V and Hs of a sensible size, and refits the 3-D bins can be re-weighted by."""

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.signal

from tlp_ti.reliability import long_term as lt
from tlp_ti.reliability import record_bootstrap as rb
from tlp_ti.reliability import site

WIND_RECORD = Path(__file__).resolve().parent / "data" / "site_wind_coastdat2_2014.csv.gz"
REFITS = 40
# A resample whose logistic fit of the Hs shape on V virocon stops at its evaluation limit (stream 6
# of the bootstrap fixture's seed 1; so are 7 and 35 of its 40): the shape of its highest V
# interval is 3.8, the record's 2.4.
STOPPED_STREAM = [1, 6, 0]


@pytest.fixture(scope="module")
def record():
    return site.read_sea_states(WIND_RECORD)


@pytest.fixture(scope="module")
def joint(record):
    return site.fit_joint_model(record, "omae2020-wind")


@pytest.fixture(scope="module")
def bootstrap(joint):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        refits = rb.bootstrap_joint_models(joint, REFITS, seed=1, workers=1)
    return refits, [w.category for w in caught]


def _season(time) -> np.ndarray:
    return (time.astype("datetime64[M]").astype(np.int64) % 12 + 1) // 3 % 4


def test_one_year_of_calendar_months_becomes_ten_day_blocks_within_seasons(record):
    with pytest.warns(rb.ShortRecordWarning, match="36 blocks in 4 seasons"):
        rule, blocks, strata = rb.resolve_blocks(record, "month")
    assert rule == "season"
    season_blocks, season_strata = rb.record_blocks(record, "season")
    assert all(np.array_equal(a, b) for a, b in zip(blocks, season_blocks)) and np.array_equal(strata, season_strata)
    assert len(blocks) == 36 and np.bincount(strata).tolist() == [9, 9, 9, 9]
    # The blocks cover the record once, each within one season and 9 to 12 days long.
    assert np.array_equal(np.sort(np.concatenate(blocks)), np.arange(record.n_states))
    for block, stratum in zip(blocks, strata):
        assert set(_season(record.time[block]).tolist()) == {stratum}
        assert 9 * 24 <= block.size <= 12 * 24


def test_a_one_year_record_gives_distinct_resamples(record):
    blocks, strata = rb.record_blocks(record, "season")
    resamples = [rb.resample(blocks, strata, np.random.default_rng([0, k])) for k in range(20)]
    distinct = {index.tobytes() for index in resamples}
    assert len(distinct) == 20
    assert all(not np.array_equal(index, np.arange(record.n_states)) for index in resamples)
    # Each season keeps its count of blocks: about a quarter of the states each.
    for index in resamples:
        assert np.bincount(_season(record.time[index]), minlength=4).min() > 0.2 * index.size


def test_resamples_keep_each_states_wind_with_its_waves(record):
    blocks, strata = rb.record_blocks(record, "season")
    index = rb.resample(blocks, strata, np.random.default_rng(3))
    states = rb.resampled_states(record, index)
    rows = np.column_stack([record.wind_speed, record.significant_height, record.zero_crossing_period])
    drawn = np.column_stack([states.wind_speed, states.significant_height, states.zero_crossing_period])
    known = {row.tobytes() for row in rows}
    assert all(row.tobytes() in known for row in drawn)
    assert states.wind_height == record.wind_height and states.n_states == index.size
    # A resample, not the record: some rows are repeated, others left out.
    assert np.unique(drawn, axis=0).shape[0] < drawn.shape[0]
    assert len({row.tobytes() for row in drawn}) < len(known)


@pytest.mark.parametrize("stream", [0, 2])
def test_wind_refits_equal_the_plain_fit(record, joint, stream):
    """A refit starts its least-squares fits from the record's: the same minimum as the plain fit
    to the optimiser's tolerance (the law of V, which starts from nothing, exactly)."""
    blocks, strata = rb.record_blocks(record, "season")
    index = rb.resample(blocks, strata, np.random.default_rng([0, stream, 0]))
    plain = site.fit_joint_model(rb.resampled_states(record, index), "omae2020-wind")
    fast = rb.refit(record, index, "omae2020-wind", None, joint)
    assert fast.record is None and fast.variables == site.WIND_VARIABLES
    for name in ("v_alpha", "v_beta", "v_delta"):
        assert fast.fitted[name] == plain.fitted[name]
    for name, value in plain.fitted.items():
        assert fast.fitted[name] == pytest.approx(value, rel=1e-3, abs=1e-5), name
    p = 1.0 - site.exceedance_probability(50, record.state_duration)
    assert fast.height_quantile(p)[0] == pytest.approx(plain.height_quantile(p)[0], rel=1e-4)
    assert fast.wind_quantile(p)[0] == pytest.approx(plain.wind_quantile(p)[0], rel=1e-9)


def _shape_error(model, intervals):
    """The weighted least-squares error of ``model``'s logistic Hs shape against the shapes fitted
    to the V intervals of ``intervals`` (a fitted model), as virocon weighs it."""
    fitted = intervals.model.distributions[1]
    speeds = fitted.conditioning_values
    shapes = np.array([parameters["beta"] for parameters in fitted.parameters_per_interval])
    return float(np.sum(((model.model.distributions[1].conditional_parameters["beta"](speeds) - shapes) / shapes) ** 2))


def test_a_resample_virocon_stops_at_its_evaluation_limit_is_fitted(record, joint):
    blocks, strata = rb.record_blocks(record, "season")
    index = rb.resample(blocks, strata, np.random.default_rng(STOPPED_STREAM))
    states = rb.resampled_states(record, index)
    virocon = site._virocon()
    descriptions, fits, _ = virocon.get_OMAE2020_V_Hs()
    with pytest.raises(RuntimeError, match="_logistics4") as stopped, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        virocon.GlobalHierarchicalModel(descriptions).fit(np.column_stack([states.wind_speed, states.significant_height]), fits)
    assert "maximum number of function evaluations" in str(stopped.value.__cause__)
    plain = site.fit_joint_model(states, "omae2020-wind")
    fast = rb.refit(record, index, "omae2020-wind", None, joint)
    # The error falls on along a valley where the logistic's midpoint d and height b run off
    # together: from virocon's start and from the record's coefficients the fits stop at other
    # (b, d), both past 50 m/s, with the same shape over the record's winds and beyond (to 1e-5)
    # and the same N-year Hs, below the record's (leaving such resamples out raised the refits' Hs).
    shapes = [model.model.distributions[1].conditional_parameters["beta"] for model in (plain, fast)]
    speeds = np.linspace(1.0, 32.0, 32)
    np.testing.assert_allclose(shapes[1](speeds), shapes[0](speeds), rtol=1e-4)
    assert min(plain.fitted["hs_beta_d"], fast.fitted["hs_beta_d"]) > 50.0
    assert _shape_error(fast, plain) < 0.5 * _shape_error(joint, plain)
    p = 1.0 - site.exceedance_probability(50, record.state_duration)
    assert fast.height_quantile(p)[0] == pytest.approx(plain.height_quantile(p)[0], rel=1e-4)
    assert fast.height_quantile(p)[0] < 0.97 * joint.height_quantile(p)[0]


def test_refits_say_their_block_rule_and_count_their_redraws(record, joint, bootstrap):
    refits, caught = bootstrap
    assert len(refits) == REFITS and all(m.kind == "omae2020-wind" for m in refits)
    assert (refits.block, refits.requested_block, refits.n_blocks, refits.n_strata, refits.blocks_per_stratum) == ("season", "month", 36, 4, 9)
    assert rb.ShortRecordWarning in caught
    # The resamples whose logistic fit of the Hs shape virocon stops at its evaluation limit are
    # fitted where they were drawn: none is drawn again.
    assert refits.redrawn == 0 and rb.RedrawnResamplesWarning not in caught
    blocks, strata = rb.record_blocks(record, "season")
    index = rb.resample(blocks, strata, np.random.default_rng(STOPPED_STREAM))
    assert refits[STOPPED_STREAM[1]].fitted == rb.refit(record, index, "omae2020-wind", None, joint).fitted


def test_a_resample_that_cannot_be_fitted_is_drawn_again_counted_and_warned_of(joint, monkeypatch):
    refit, drawn = rb.refit, []

    def failing_twice(record, indices, *args):
        drawn.append(indices)
        if len(drawn) <= 2:
            raise site.SiteError("site record", record.source, "a record the omae2020-wind model can be fitted to (made to fail)")
        return refit(record, indices, *args)

    monkeypatch.setattr(rb, "refit", failing_twice)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        refits = rb.bootstrap_joint_models(joint, 20, seed=1, workers=1)
    redrawn = [str(w.message) for w in caught if w.category is rb.RedrawnResamplesWarning]
    assert len(redrawn) == 1 and redrawn[0].startswith("2 of the 22 resamples drawn (9.1%)") and "made to fail" in redrawn[0]
    assert refits.redrawn == 2 and len(refits) == 20 and len(drawn) == 22
    # resample 0 was drawn three times, each from a stream of its own
    assert not np.array_equal(drawn[0], drawn[1]) and not np.array_equal(drawn[1], drawn[2])


def test_same_seed_same_refits_whatever_the_workers(joint, bootstrap):
    refits, _ = bootstrap
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        shared = rb.bootstrap_joint_models(joint, 20, seed=1, workers=2)
        other = rb.bootstrap_joint_models(joint, 20, seed=2, workers=2)
    assert [m.fitted for m in shared] == [m.fitted for m in refits[:20]]
    assert other[0].fitted != shared[0].fitted


def test_the_refits_spread_the_50_year_wind_and_height(joint, bootstrap):
    refits, _ = bootstrap
    p = 1.0 - site.exceedance_probability(50, joint.state_duration)
    speed = np.array([m.wind_quantile(p)[0] for m in refits])
    height = np.array([m.height_quantile(p)[0] for m in refits])
    own_speed, own_height = joint.wind_quantile(p)[0], joint.height_quantile(p)[0]
    # One year of 36 ten-day blocks: measured over 200 refits (seed 0), V50 27.8 m/s with a
    # standard deviation of 1.7 m/s (6 %), Hs50 a median of 13.3 m with 2.2 m (16 %).
    for values, own, low, high in ((speed, own_speed, 0.02, 0.15), (height, own_height, 0.05, 0.35)):
        spread = np.std(values, ddof=1) / own
        assert low < spread < high
        assert values.min() < own < values.max()
        assert abs(np.median(values) / own - 1) < 0.1


def test_refit_weights_takes_the_wind_refits(joint, bootstrap):
    refits, _ = bootstrap
    cover = refits[:5]
    bins = lt.discretise(joint, 50, height_step=1.0, period_step=1.0, wind_step=4.0, cover=cover)
    probability, outside = lt.refit_weights(bins, cover)
    assert probability.shape == (5, bins.n_bins) and np.isfinite(probability).all()
    assert np.allclose(probability.sum(axis=1) + outside, 1.0, rtol=0, atol=1e-9)
    assert (outside < site.exceedance_probability(50, joint.state_duration)).all()
    assert not np.allclose(probability[0], bins.probability)
    own, own_outside = lt.refit_weights(bins, [joint])
    assert np.array_equal(own[0], bins.probability)
    assert own_outside[0] == pytest.approx(bins.total_left_out, rel=1e-6)


def _correlated_year(rng, hours=24 * 365) -> site.SeaStates:
    """A year of hourly ln Hs, an AR(1) process with a 40-hour correlation time (as
    tests/test_record_bootstrap.py's records), times from 2001-01-01."""
    phi = math.exp(-1.0 / 40.0)
    noise = rng.standard_normal(hours) * math.sqrt(1 - phi**2)
    hs = np.exp(scipy.signal.lfilter([1.0], [1.0, -phi], noise, zi=[rng.standard_normal() * phi])[0] * 0.5)
    time = np.datetime64("2001-01-01T00:00:00") + np.arange(hours).astype("timedelta64[h]")
    return site.SeaStates(hs, 4.0 * np.sqrt(hs), 1.0, time.astype("datetime64[s]"), "synthetic")


def test_ten_day_blocks_see_most_of_a_one_year_records_spread():
    """Over independent one-year records the mean Hs spreads by s_true; the seasonal ten-day block
    bootstrap of one of them comes close (short by the storms cut at the blocks' edges and by
    (n - 1) / n of 9 blocks a season), where single hours see a fraction of it."""
    rng = np.random.default_rng(7)
    truth = np.std([np.mean(_correlated_year(rng).significant_height) for _ in range(300)], ddof=1)

    def ratios(block):
        found = []
        for k in range(6):
            year = _correlated_year(np.random.default_rng(100 + k))
            blocks, strata = rb.record_blocks(year, block)
            means = [np.mean(year.significant_height[rb.resample(blocks, strata, np.random.default_rng([k, j]))]) for j in range(200)]
            found.append(np.std(means, ddof=1) / truth)
        return np.array(found)

    # Measured: 0.69-1.07 of the truth per record (mean 0.82); single hours 0.10-0.13.
    seasonal = ratios("season")
    assert 0.65 < seasonal.mean() < 1.1 and seasonal.min() > 0.45
    assert ratios(1.0 / 24.0).max() < 0.25


def test_month_stays_monthly_where_every_calendar_month_has_two_blocks():
    two_years = _correlated_year(np.random.default_rng(1), hours=24 * 731)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rule, blocks, strata = rb.resolve_blocks(two_years, "month")
    assert rule == "month" and len(blocks) == 24 + 1 and np.bincount(strata).min() == 2
    short = _correlated_year(np.random.default_rng(1), hours=24 * 500)
    with pytest.warns(rb.ShortRecordWarning, match="a single block of"):
        rule, _, strata = rb.resolve_blocks(short, "month")
    assert rule == "season" and np.bincount(strata).min() >= 9


def test_season_blocks_need_times_and_two_blocks():
    without_times = site.SeaStates(np.ones(24 * 60), np.full(24 * 60, 5.0), 1.0)
    with pytest.raises(site.SiteError, match="days for a record without times"):
        rb.record_blocks(without_times, "season")
    week = _correlated_year(np.random.default_rng(1), hours=24 * 12)
    with pytest.raises(site.SiteError, match="shorter than the record"):
        rb.record_blocks(week, "season")
    assert rb.parse_block(" Season ") == "season"
