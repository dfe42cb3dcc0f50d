"""The joint model's own uncertainty: a block bootstrap of the site record, refitted each time.

The N-year load of a site is decided far beyond its record, by the fitted tail of the joint model
of Hs and Tz. How well a record of a few years pins that tail down is found by resampling the
record and refitting the model to each resample. Hourly sea states are not independent -- a storm
lasts one to three days, and Hs stays correlated for days -- so a bootstrap of single states
would see ten times more independent information than the record holds and give intervals far
too narrow. Blocks must be long against that correlation:

* ``"month"`` (the default): calendar months, resampled within their calendar month (each
  resample has as many Januaries as the record, drawn from the record's Januaries, and so on).
  A month is ten or more times the correlation time, so only the storms that straddle a month's
  boundary are cut; a ten-year record gives 120 blocks, enough for a stable percentile interval;
  and stratifying by calendar month keeps the record's seasonal mix, which a fit of the joint
  model (a law for a random state of the year) depends on.
* ``"year"``: whole years, which keep every storm and season together but give only as many
  blocks as years (ten for a ten-year record: a coarse bootstrap, whose variance is short by
  the factor (n - 1) / n).
* a number of days: consecutive blocks of that length, resampled with replacement (for records
  without times: blocks of that many days' worth of consecutive states).

The test ``tests/test_record_bootstrap.py`` checks the choice on a synthetic record with a known
serial correlation: the monthly block bootstrap's spread of a statistic matches its spread over
independent records, while the bootstrap of single states is several times too narrow.

Refits. Each resample is fitted by the same estimator as the record (virocon's OMAE2020 or DNV
model, :func:`site.fit_joint_model`). For OMAE2020, the exponentiated Weibull law of Hs is fitted
by weighted least squares whose shape delta virocon finds by a Nelder-Mead search over the whole
sample; here the same error is minimised by a bounded scalar search from the record's own delta,
with the sample's constant terms computed once (:func:`height_delta`), and virocon fits the rest
with that delta fixed -- the same estimate to the search's tolerance, in a fraction of the time.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..errors import check_integer
from .site import JOINT_MODELS, SeaStates, SiteError, fit_joint_model

BLOCK_NAMES = ("month", "year")
LARGEST_BOOTSTRAP = 100000


def parse_block(value, key: str = "site.bootstrap_block"):
    """``"month"``, ``"year"`` or a block length in days (a positive number)."""
    if isinstance(value, str):
        text = value.strip().lower()
        if text in BLOCK_NAMES:
            return text
        try:
            value = float(text.removesuffix("d").removesuffix("days").strip())
        except ValueError:
            raise SiteError(key, value, "'month', 'year' or a block length in days > 0") from None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) or not (math.isfinite(float(value)) and float(value) > 0):
        raise SiteError(key, value, "'month', 'year' or a block length in days > 0")
    return float(value)


def record_blocks(record: SeaStates, block="month", key: str = "site.bootstrap_block") -> tuple[list[np.ndarray], np.ndarray]:
    """The record's states in blocks: (list of index arrays, stratum of each block). Calendar
    months are stratified by month; years and day-blocks form one stratum."""
    block = parse_block(block, key)
    n = record.n_states
    if isinstance(block, str):
        if record.time is None:
            raise SiteError(key, block, "a block length in days for a record without times")
        months = record.time.astype("datetime64[M]").astype(np.int64)
        if block == "month":
            labels, strata = months, months % 12
        else:
            labels = record.time.astype("datetime64[Y]").astype(np.int64)
            strata = np.zeros(n, dtype=np.int64)
        unique, first = np.unique(labels, return_index=True)
        if unique.size < 2:
            raise SiteError(key, block, f"a block shorter than the record (it holds {unique.size} {block})")
        index = np.searchsorted(unique, labels)
        order = np.argsort(index, kind="stable")
        bounds = np.searchsorted(index[order], np.arange(unique.size + 1))
        blocks = [order[bounds[i] : bounds[i + 1]] for i in range(unique.size)]
        return blocks, strata[first]
    if record.time is not None:
        hours = (record.time - record.time[0]).astype("timedelta64[s]").astype(np.int64) / 3600.0
        span = float(hours[-1]) + record.state_duration
    else:
        hours = np.arange(n) * record.state_duration
        span = n * record.state_duration
    length = block * 24.0
    if length * 2 > span:
        raise SiteError(key, block, f"at most half the record's span ({span / 48.0:.4g} days), so that it holds two blocks")
    labels = np.floor(hours / length).astype(np.int64)
    unique = np.unique(labels)
    index = np.searchsorted(unique, labels)
    order = np.argsort(index, kind="stable")
    bounds = np.searchsorted(index[order], np.arange(unique.size + 1))
    return [order[bounds[i] : bounds[i + 1]] for i in range(unique.size)], np.zeros(unique.size, dtype=np.int64)


def resample(blocks: list[np.ndarray], strata: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Indices of one block-bootstrap resample: in each stratum, as many blocks as it holds,
    drawn with replacement from it."""
    chosen = []
    for stratum in np.unique(strata):
        members = np.flatnonzero(strata == stratum)
        chosen.append(members[rng.integers(0, members.size, size=members.size)])
    picks = np.concatenate(chosen)
    return np.concatenate([blocks[i] for i in np.sort(picks, kind="stable")])


class _HeightError:
    """virocon's weighted least-squares error of the exponentiated Weibull law of Hs (quadratic
    weights, plotting positions (i - 0.5) / n), with the sample's constant terms computed once.
    The expressions are virocon's, so that the error is the same number."""

    def __init__(self, heights: np.ndarray):
        x = np.sort(np.asarray(heights, dtype=float))
        n = x.size
        p = (np.arange(1, n + 1) - 0.5) / n
        weights = x**2 / np.sum(x**2)
        keep = np.nonzero(x)
        self.x, self.p, self.w = x[keep], p[keep], weights[keep]
        self.x_star = np.log10(self.x)
        self.x_star_bar = np.sum(self.w * self.x_star)

    def alpha_beta(self, delta: float):
        q = -np.log(1 - self.p ** (1 / delta))
        p_star = np.log10(q)
        p_star_bar = np.sum(self.w * p_star)
        dividend = np.sum(self.w * p_star * self.x_star) - p_star_bar * self.x_star_bar
        divisor = np.sum(self.w * p_star**2) - p_star_bar**2
        a_hat = self.x_star_bar - dividend / divisor * p_star_bar
        return 10**a_hat, divisor / dividend, q

    def __call__(self, delta: float) -> float:
        alpha, beta, q = self.alpha_beta(delta)
        return float(np.sum(self.w * (self.x - alpha * q ** (1 / beta)) ** 2))


def height_delta(heights: np.ndarray, start: float, spread: float = 0.5) -> float:
    """The exponentiated-Weibull shape delta of Hs that minimises virocon's weighted least-squares
    error, searched (bounded Brent) within a factor ``1 + spread`` of ``start``; widened when
    the minimum sits at a bound."""
    import scipy.optimize

    error = _HeightError(heights)
    low, high = start / (1 + spread), start * (1 + spread)
    with np.errstate(all="ignore"):
        for _ in range(6):
            found = scipy.optimize.minimize_scalar(error, bounds=(low, high), method="bounded", options={"xatol": 1e-6 * start})
            delta = float(found.x)
            if delta < low * (1 + 1e-3):
                low, high = low / (1 + spread) ** 2, low * (1 + 1e-3)
            elif delta > high * (1 - 1e-3):
                low, high = high * (1 - 1e-3), high * (1 + spread) ** 2
            else:
                break
    return delta


def refit(record: SeaStates, indices: np.ndarray, kind: str, delta: float | None):
    """The joint model refitted to the states ``indices`` of ``record``."""
    states = SeaStates(
        record.significant_height[indices],
        record.zero_crossing_period[indices],
        record.state_duration,
        None if record.time is None else record.time[indices],
        record.source,
    )
    if kind == "omae2020":
        delta = height_delta(states.significant_height, delta)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fit_joint_model(states, kind, height_delta=delta)


def bootstrap_joint_models(joint, refits: int = 200, block="month", seed: int = 0, progress=None) -> list:
    """``refits`` joint models of the same kind as ``joint``, each fitted to a block-bootstrap
    resample of ``joint``'s record; resample k is drawn from its own stream ``[seed, k]``, so
    the first k refits do not depend on how many follow. A resample the model cannot be fitted to
    (a rare degenerate draw) is drawn again from the next stream of its own."""
    refits = check_integer("site.record_bootstrap", refits, ge=20, le=LARGEST_BOOTSTRAP)
    record = getattr(joint, "record", None)
    if record is None:
        raise SiteError("site.record_bootstrap", refits, "a joint model fitted to a record (a scatter table has no record to resample)")
    if joint.kind not in JOINT_MODELS:
        raise SiteError("joint model", joint.kind, "one of " + ", ".join(JOINT_MODELS))
    blocks, strata = record_blocks(record, block)
    delta = joint.fitted.get("hs_delta")
    models = []
    for k in range(refits):
        for attempt in range(10):
            rng = np.random.default_rng([seed, k, attempt])
            try:
                models.append(refit(record, resample(blocks, strata, rng), joint.kind, delta))
                break
            except SiteError:
                continue
        else:
            raise SiteError("site record", record.source, "a record whose block-bootstrap resamples the joint model can be fitted to")
        if progress is not None:
            progress(k + 1, refits)
    return models


def refit_probabilities(bins, models) -> tuple[np.ndarray, np.ndarray]:
    """The same bins' probabilities under each of ``models``: (model, bin), and the probability
    each model puts outside the bins (model,)."""
    from .long_term import reweighted_bins

    probability = np.empty((len(models), bins.n_bins))
    outside = np.empty(len(models))
    for k, model in enumerate(models):
        probability[k], left_out = reweighted_bins(bins, model)
        outside[k] = sum(left_out.values())
    return probability, outside


__all__ = ["BLOCK_NAMES", "bootstrap_joint_models", "height_delta", "parse_block", "record_blocks", "refit_probabilities", "resample"]
