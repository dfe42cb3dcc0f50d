"""The limiting wave steepness: DNV-RP-C205's values, the Tz it gives against tlp_ti's own Tz -> Tp
conversion, contours truncated at it, and the discretisation's cut and move against a closed
form."""

import math

import numpy as np
import pytest
import scipy.stats
from matplotlib.path import Path as Polygon

from tlp_ti.errors import ParameterError
from tlp_ti.physics.sea import GRAVITY
from tlp_ti.reliability import long_term as lt
from tlp_ti.reliability import site
from tlp_ti.reliability.steepness import DNV_LIMIT, SteepnessLimit, parse_steepness_limit, steepness, truncate_contour


def test_dnv_limit_values_and_interpolation():
    assert DNV_LIMIT.limit(np.array([4.0, 8.0]))[0] == pytest.approx(1 / 15) and DNV_LIMIT.limit(8.0) == pytest.approx(1 / 15)
    assert DNV_LIMIT.limit(np.array([15.0, 20.0])) == pytest.approx([1 / 25, 1 / 25])
    assert float(DNV_LIMIT.limit(11.5)) == pytest.approx(0.5 * (1 / 15 + 1 / 25))


@pytest.mark.parametrize("limit", [DNV_LIMIT, SteepnessLimit(1 / 18)])
def test_limiting_peak_period_inverts_the_largest_height(limit):
    heights = np.linspace(0.2, 25.0, 300)
    tp = limit.limiting_peak_period(heights)
    assert np.allclose(limit.largest_height(tp), heights, rtol=1e-9)
    assert np.allclose(steepness(heights, tp), limit.limit(tp), rtol=1e-9)


def test_limiting_tz_agrees_with_the_conversion_every_simulated_sea_uses():
    """A state is beyond the limit exactly when the JONSWAP sea that site.peak_period makes of it
    (DNV's Tz/Tp with the default gamma, scalar code) is steeper than the limit."""
    rng = np.random.default_rng(3)
    hs = rng.uniform(0.5, 16.0, 400)
    tz = rng.uniform(2.0, 14.0, 400)
    tp = np.array([site.peak_period(h, t)[0] for h, t in zip(hs, tz)])
    expected = steepness(hs, tp) > DNV_LIMIT.limit(tp)
    assert (DNV_LIMIT.exceeded(hs, tz) == expected).all()
    # On the limit itself, the sea's steepness equals the limit.
    at_limit = DNV_LIMIT.limiting_zero_crossing_period(hs)
    tp_limit = np.array([site.peak_period(h, t)[0] for h, t in zip(hs, at_limit)])
    assert np.allclose(steepness(hs, tp_limit), DNV_LIMIT.limit(tp_limit), rtol=1e-6)


def test_limiting_tz_with_a_given_gamma():
    hs = np.array([2.0, 8.0, 14.0])
    tz = SteepnessLimit(1 / 20).limiting_zero_crossing_period(hs, gamma=3.3)
    tp = np.sqrt(2 * math.pi * hs * 20 / GRAVITY)
    assert np.allclose(tz, tp * site.zero_crossing_ratio(3.3))


@pytest.mark.parametrize("text, value", [("dnv", None), ("DNV", None), (None, None), (0.05, 0.05), ("1/18", 1 / 18), ("0.04", 0.04)])
def test_parse_steepness_limit(text, value):
    limit = parse_steepness_limit(text)
    assert limit.value == (None if value is None else pytest.approx(value))


def test_parse_none_switches_the_limit_off():
    assert parse_steepness_limit("none") is None


@pytest.mark.parametrize("bad", [0, -0.1, math.nan, math.inf, 0.5, "steep", "1/0", True, [], {}])
def test_bad_steepness_limits_are_named_errors(bad):
    with pytest.raises(ParameterError, match="site.steepness_limit"):
        parse_steepness_limit(bad)


def _ellipse(centre, radii, n=180):
    angle = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    return np.column_stack([centre[0] + radii[0] * np.sin(angle), centre[1] + radii[1] * np.cos(angle)])


def test_a_contour_inside_the_limit_comes_back_unchanged():
    contour = _ellipse((3.0, 8.0), (1.0, 1.5))
    assert np.array_equal(truncate_contour(contour, DNV_LIMIT), contour)
    assert np.array_equal(truncate_contour(_ellipse((12.0, 7.0), (6.0, 4.0)), None), _ellipse((12.0, 7.0), (6.0, 4.0)))


def test_truncated_contour_encloses_the_possible_part_of_the_contour():
    contour = _ellipse((9.0, 9.0), (7.0, 4.0))  # its short-period side crosses the limit
    assert DNV_LIMIT.exceeded(contour[:, 0], contour[:, 1]).any()
    truncated = truncate_contour(contour, DNV_LIMIT)
    margin = truncated[:, 1] - DNV_LIMIT.limiting_zero_crossing_period(truncated[:, 0])
    assert margin.min() > -1e-6
    rng = np.random.default_rng(0)
    points = np.column_stack([rng.uniform(1.0, 17.0, 40000), rng.uniform(4.0, 14.0, 40000)])
    inside_both = Polygon(contour).contains_points(points) & ~DNV_LIMIT.exceeded(points[:, 0], points[:, 1])
    inside_truncated = Polygon(truncated).contains_points(points)
    assert inside_both.sum() > 5000
    assert np.mean(inside_both != inside_truncated) < 2e-3
    # The largest Hs of the truncated contour lies on the limit, below the fitted contour's.
    top = truncated[np.argmax(truncated[:, 0])]
    assert top[0] < contour[:, 0].max()
    assert top[1] == pytest.approx(float(DNV_LIMIT.limiting_zero_crossing_period(np.array([top[0]]))[0]), rel=1e-4)


class SqrtModel:
    """Hs Weibull; ln Tz given Hs normal about ln(c sqrt(Hs)), so that with a constant limiting
    steepness and a fixed gamma (limiting Tz = k sqrt(Hs)) the probability beyond the limit at
    every Hs is the same, Phi(ln(k / c) / sigma): a closed form for the whole model."""

    def __init__(self, shape=1.5, scale=2.0, c=3.0, sigma=0.2, state_duration=1.0):
        self.hs = scipy.stats.weibull_min(shape, scale=scale)
        self.c, self.sigma, self.state_duration = c, sigma, state_duration
        self.record = None

    def height_cdf(self, hs):
        return self.hs.cdf(np.atleast_1d(hs))

    def height_quantile(self, p):
        return self.hs.ppf(np.atleast_1d(p))

    def _z(self, tz, hs):
        return (np.log(np.asarray(tz, dtype=float)) - np.log(self.c * np.sqrt(np.asarray(hs, dtype=float)))) / self.sigma

    def period_cdf(self, tz, hs):
        tz, hs = np.broadcast_arrays(np.atleast_1d(tz), np.atleast_1d(hs))
        with np.errstate(divide="ignore"):
            return scipy.stats.norm.cdf(self._z(np.maximum(tz, 1e-300), hs))

    def period_quantile(self, p, hs):
        p, hs = np.broadcast_arrays(np.atleast_1d(p), np.atleast_1d(hs))
        return self.c * np.sqrt(hs) * np.exp(self.sigma * scipy.stats.norm.ppf(p))


GAMMA = 3.3
LIMIT = SteepnessLimit(1 / 16)


def _k():
    return site.zero_crossing_ratio(GAMMA) * math.sqrt(2 * math.pi / (GRAVITY * LIMIT.value))


def test_cut_removes_exactly_the_probability_beyond_the_limit():
    model = SqrtModel()
    beyond = scipy.stats.norm.cdf(math.log(_k() / model.c) / model.sigma)
    assert 0.005 < beyond < 0.2
    bins = lt.discretise(model, 100, 0.5, 0.5, relative_left_out=0.01, steepness_limit=LIMIT, steepness_handling="cut", gamma=GAMMA)
    inside_grid = float(model.height_cdf(bins.height_edges[-1])[0])
    assert bins.left_out["beyond_steepness_limit"] == pytest.approx(beyond * inside_grid, rel=1e-10)
    total = bins.probability.sum() + bins.total_left_out
    assert total == pytest.approx(1.0, abs=1e-12)
    free = lt.discretise(model, 100, 0.5, 0.5, relative_left_out=0.01, steepness_limit="none")
    assert free.probability.sum() - bins.probability.sum() == pytest.approx(beyond * inside_grid, rel=1e-6)


def test_move_keeps_the_law_of_hs_and_puts_the_moved_probability_on_the_limit():
    model = SqrtModel()
    beyond = scipy.stats.norm.cdf(math.log(_k() / model.c) / model.sigma)
    bins = lt.discretise(model, 100, 0.5, 0.5, relative_left_out=0.01, steepness_limit=LIMIT, steepness_handling="move", gamma=GAMMA)
    assert "beyond_steepness_limit" not in bins.left_out
    inside_grid = float(model.height_cdf(bins.height_edges[-1])[0])
    assert bins.moved_probability.sum() == pytest.approx(beyond * inside_grid, rel=1e-6)
    # Row sums are the marginal law of Hs (what the improbable bins left out aside).
    edges = bins.height_edges
    rows = np.searchsorted(edges, bins.significant_height) - 1
    marginal = np.diff(model.height_cdf(edges))
    assert np.abs(np.bincount(rows, bins.probability, minlength=marginal.size) - marginal).sum() <= bins.left_out["improbable_bins"] + bins.left_out["period_beyond_grid"] + 1e-12
    # Every simulated state can exist.
    assert not LIMIT.exceeded(bins.significant_height, bins.zero_crossing_period * (1 + 1e-12), GAMMA).any()
    # The moved probability sits in cells that the limit crosses within their Hs range.
    holding = bins.moved_probability > 0
    assert holding.any()
    nt = bins.period_edges.size - 1
    h, t = bins.cell[holding] // nt, bins.cell[holding] % nt
    lowest = LIMIT.limiting_zero_crossing_period(bins.height_edges[h], GAMMA)
    highest = LIMIT.limiting_zero_crossing_period(bins.height_edges[h + 1], GAMMA)
    assert (bins.period_edges[t] <= highest).all() and (bins.period_edges[t + 1] >= lowest).all()
