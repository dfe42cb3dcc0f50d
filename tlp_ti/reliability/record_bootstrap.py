"""The joint model's own uncertainty: a block bootstrap of the site record, refitted each time.

The N-year load of a site is decided far beyond its record, by the fitted tail of the joint model
of Hs and Tz (or of wind speed V, Hs and Tz). How well a record of a few years pins that tail down
is found by resampling the record and refitting the model to each resample. Hourly sea states are
not independent -- a storm lasts one to three days, and Hs stays correlated for days -- so a
bootstrap of single states would see ten times more independent information than the record holds
and give intervals far too narrow. Blocks must be long against that correlation:

* ``"month"`` (the default): calendar months, resampled within their calendar month (each
  resample has as many Januaries as the record, drawn from the record's Januaries, and so on).
  A month is ten or more times the correlation time, so only the storms that straddle a month's
  boundary are cut; a ten-year record gives 120 blocks, enough for a stable percentile interval;
  and stratifying by calendar month keeps the record's seasonal mix, which a fit of the joint
  model (a law for a random state of the year) depends on. A record with a single January (or
  any other calendar month: a record under two years) has nothing to draw that month from --
  of a one-year record every resample would be the record itself, and every refit its fit -- so
  there ``"month"`` becomes ``"season"``, with a :class:`ShortRecordWarning`.
* ``"season"``: consecutive blocks of ``SEASON_BLOCK_DAYS`` (10) days within each season
  (December-February, March-May, June-August, September-November), resampled within their
  season. Ten days are three to ten storm lengths and six correlation times of a 40-hour
  correlated Hs (the test ``tests/test_record_bootstrap_wind.py`` finds such blocks see 0.7-1.1
  of the spread of a mean over independent one-year records), and a one-year record holds 36 such
  blocks, 9 per season, where it holds one of each calendar month. What no block rule can give
  a one-year record is the variation from year to year (a stormy winter against a calm one):
  its intervals are those of the storms of that one year, narrower than a longer record's would
  be. The refits say which rule they used and how many blocks it had (:class:`BootstrapRefits`).
* ``"year"``: whole years, which keep every storm and season together but give only as many
  blocks as years (ten for a ten-year record: a coarse bootstrap, whose variance is short by
  the factor (n - 1) / n).
* a number of days: consecutive blocks of that length, resampled with replacement (for records
  without times: blocks of that many days' worth of consecutive states).

The test ``tests/test_record_bootstrap.py`` checks the choice on a synthetic record with a known
serial correlation: the monthly block bootstrap's spread of a statistic matches its spread over
independent records, while the bootstrap of single states is several times too narrow.

Resamples move whole states: each state's wind speed (where the record has one), Hs, Tz and time
go together, so the refits see the record's own joint behaviour of wind and waves.

Refits. Each resample is fitted by the same estimator as the record (virocon's OMAE2020 or DNV
model, or the wind model ``"omae2020-wind"``, :func:`site.fit_joint_model`). For OMAE2020, the
exponentiated Weibull law of Hs is fitted by weighted least squares whose shape delta virocon
finds by a Nelder-Mead search over the whole sample; here the same error is minimised by a bounded
scalar search from the record's own delta, with the sample's constant terms computed once
(:func:`height_delta`), and virocon fits the rest with that delta fixed -- the same estimate to
the search's tolerance, in a fraction of the time. Every refit's least-squares fits of the
dependence functions start from the record's own fit (``start``), which converge to the same
minimum in fewer steps; the wind model's refits take that path alone (its exponentiated Weibull
law of V finds its delta by virocon's own search). A dependence function's fit that virocon stops
at scipy's evaluation limit is carried on along the same path to the tolerance the others stop at
(:data:`site.DEPENDENCE_EVALUATION_FACTOR`): of the wind model's logistic dependence of the Hs
shape on V, about 5.5 % of a one-year record's resamples, those whose shape rises most steeply
with V (and whose N-year Hs is low), which would otherwise be drawn again and left out.
"""

from __future__ import annotations

import logging
import math
import os
import warnings

import numpy as np

from ..errors import check_integer
from .site import JOINT_MODELS, WIND_JOINT_MODELS, SeaStates, SiteError, fit_joint_model

log = logging.getLogger(__name__)

BLOCK_NAMES = ("month", "year", "season")
LARGEST_BOOTSTRAP = 100000
# Long against storms of one to three days, and short enough for 9 blocks per season of a year.
SEASON_BLOCK_DAYS = 10.0
MONTH_NAMES = ("January", "February", "March", "April", "May", "June", "July", "August", "September", "October", "November", "December")


class ShortRecordWarning(UserWarning):
    """A record too short for the block rule asked for, and the rule used instead."""


# Above this share of resamples drawn again, leaving them out may move the refits' spread.
REDRAWN_WARNING_SHARE = 0.01


class RedrawnResamplesWarning(UserWarning):
    """More than REDRAWN_WARNING_SHARE of a bootstrap's resamples could not be fitted."""


class BootstrapRefits(list):
    """The refits of :func:`bootstrap_joint_models`, a list of joint models, with the block rule
    they were resampled by: ``block`` (the rule used: ``"month"``, ``"season"``, ``"year"`` or a
    length in days), ``requested_block`` (the rule asked for), ``n_blocks`` (the record's
    blocks, the independent pieces a resample is made of), ``n_strata`` (the groups they are
    resampled within) and ``blocks_per_stratum`` (the fewest blocks of a group: one group of n
    blocks gives a variance short by the factor (n - 1) / n), ``redrawn`` (resamples the model
    could not be fitted to, each replaced by a draw of its own next stream)."""

    def __init__(self, models=(), block="month", requested_block="month", n_blocks: int = 0, n_strata: int = 0, blocks_per_stratum: int = 0, redrawn: int = 0):
        super().__init__(models)
        self.redrawn = redrawn
        self.block = block
        self.requested_block = requested_block
        self.n_blocks = n_blocks
        self.n_strata = n_strata
        self.blocks_per_stratum = blocks_per_stratum


def parse_block(value, key: str = "site.bootstrap_block"):
    """``"month"``, ``"year"``, ``"season"`` or a block length in days (a positive number)."""
    if isinstance(value, str):
        text = value.strip().lower()
        if text in BLOCK_NAMES:
            return text
        try:
            value = float(text.removesuffix("d").removesuffix("days").strip())
        except ValueError:
            raise SiteError(key, value, "'month', 'year', 'season' or a block length in days > 0") from None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) or not (math.isfinite(float(value)) and float(value) > 0):
        raise SiteError(key, value, "'month', 'year', 'season' or a block length in days > 0")
    return float(value)


def record_blocks(record: SeaStates, block="month", key: str = "site.bootstrap_block") -> tuple[list[np.ndarray], np.ndarray]:
    """The record's states in blocks: (list of index arrays, stratum of each block). Calendar
    months are stratified by month, ten-day blocks by season; years and day-blocks form one
    stratum. ``"month"`` of a record with a single block of some calendar month is
    ``"season"`` (:func:`resolve_blocks`)."""
    return resolve_blocks(record, block, key)[1:]


def resolve_blocks(record: SeaStates, block="month", key: str = "site.bootstrap_block") -> tuple:
    """(the block rule used, the blocks, their strata) of :func:`record_blocks`: the rule is
    ``block`` itself but for ``"month"`` of a record that holds some calendar month once (under
    two years), which resamples ten-day blocks within their season instead and warns
    (:class:`ShortRecordWarning`) with how many blocks that gives."""
    block = parse_block(block, key)
    n = record.n_states
    if isinstance(block, str):
        if record.time is None:
            raise SiteError(key, block, "a block length in days for a record without times")
        if block == "season":
            return (block, *_season_blocks(record, key))
        months = record.time.astype("datetime64[M]").astype(np.int64)
        if block == "month":
            labels, strata = months, months % 12
        else:
            labels = record.time.astype("datetime64[Y]").astype(np.int64)
            strata = np.zeros(n, dtype=np.int64)
        unique, first = np.unique(labels, return_index=True)
        if block == "month":
            calendar, counts = np.unique(strata[first], return_counts=True)
            if counts.min() < 2:
                return ("season", *_short_record_blocks(record, key, calendar[counts < 2]))
        if unique.size < 2:
            raise SiteError(key, block, f"a block shorter than the record (it holds {unique.size} {block})")
        index = np.searchsorted(unique, labels)
        order = np.argsort(index, kind="stable")
        bounds = np.searchsorted(index[order], np.arange(unique.size + 1))
        blocks = [order[bounds[i] : bounds[i + 1]] for i in range(unique.size)]
        return block, blocks, strata[first]
    if record.time is not None:
        hours = (record.time - record.time[0]).astype("timedelta64[s]").astype(np.int64) / 3600.0
        span = float(hours[-1]) + record.state_duration
    else:
        hours = np.arange(n) * record.state_duration
        span = n * record.state_duration
    length = block * 24.0
    if length < record.state_duration:
        raise SiteError(key, block, f"at least one sea state ({record.state_duration / 24.0:.4g} days)")
    if length * 2 > span:
        raise SiteError(key, block, f"at most half the record's span ({span / 48.0:.4g} days), so that it holds two blocks")
    labels = np.floor(hours / length).astype(np.int64)
    unique = np.unique(labels)
    index = np.searchsorted(unique, labels)
    order = np.argsort(index, kind="stable")
    bounds = np.searchsorted(index[order], np.arange(unique.size + 1))
    return block, [order[bounds[i] : bounds[i + 1]] for i in range(unique.size)], np.zeros(unique.size, dtype=np.int64)


def _season_blocks(record: SeaStates, key: str) -> tuple[list[np.ndarray], np.ndarray]:
    """Blocks of about SEASON_BLOCK_DAYS within each season of each year, stratified by season.
    Each season of the record is cut from its first state into as many blocks as the nearest
    whole number of block lengths it spans (at least one), the last taking what is left, so
    that no block is shorter than half a length but for a season the record holds less of."""
    months = record.time.astype("datetime64[M]").astype(np.int64)
    # Seasons counted from December 1969: December, January and February share one.
    seasons = (months + 1) // 3
    hours = (record.time - record.time[0]).astype("timedelta64[s]").astype(np.int64) / 3600.0
    length = SEASON_BLOCK_DAYS * 24.0
    unique, inverse = np.unique(seasons, return_inverse=True)
    start = np.full(unique.size, np.inf)
    end = np.full(unique.size, -np.inf)
    np.minimum.at(start, inverse, hours)
    np.maximum.at(end, inverse, hours + record.state_duration)
    pieces = np.maximum(np.rint((end - start) / length), 1).astype(np.int64)
    piece = np.minimum(np.floor((hours - start[inverse]) / length).astype(np.int64), pieces[inverse] - 1)
    labels = inverse * (int(pieces.max()) + 1) + piece
    blocks_unique, first = np.unique(labels, return_index=True)
    if blocks_unique.size < 2:
        raise SiteError(key, "season", f"a block shorter than the record (it holds one block of {SEASON_BLOCK_DAYS:g} days)")
    index = np.searchsorted(blocks_unique, labels)
    order = np.argsort(index, kind="stable")
    bounds = np.searchsorted(index[order], np.arange(blocks_unique.size + 1))
    blocks = [order[bounds[i] : bounds[i + 1]] for i in range(blocks_unique.size)]
    return blocks, (seasons[first] % 4).astype(np.int64)


def _short_record_blocks(record: SeaStates, key: str, single_months) -> tuple[list[np.ndarray], np.ndarray]:
    blocks, strata = _season_blocks(record, key)
    counts = np.bincount(strata, minlength=4)[np.unique(strata)]
    names = "each calendar month" if len(single_months) == 12 else ", ".join(MONTH_NAMES[int(m)] for m in single_months)
    warnings.warn(
        f"the record {record.source or '(no file)'} ({record.years:.3g} years) holds a single block of {names}: "
        "a calendar month with one block cannot be resampled within its month (of a one-year record every resample "
        f"would be the record itself); resampling blocks of {SEASON_BLOCK_DAYS:g} days within their season instead: "
        f"{len(blocks)} blocks in {counts.size} seasons ({counts.min()} to {counts.max()} each). A bootstrap of so short a "
        "record sees its own storms only, not the variation from year to year",
        ShortRecordWarning,
        stacklevel=4,
    )
    return blocks, strata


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
    weights, plotting positions (i - 0.5) / n), with the sample's constant terms computed once and
    the powers of virocon's expressions taken through logarithms (the same error to rounding)."""

    def __init__(self, heights: np.ndarray):
        x = np.sort(np.asarray(heights, dtype=float))
        n = x.size
        p = (np.arange(1, n + 1) - 0.5) / n
        weights = x**2 / np.sum(x**2)
        keep = np.nonzero(x)
        self.x, self.w = x[keep], weights[keep]
        self.log_p = np.log(p[keep])
        self.x_star = np.log10(self.x)
        self.x_star_bar = np.sum(self.w * self.x_star)

    def alpha_beta(self, delta: float):
        # p ** (1 / delta), then -log(1 - that) as virocon writes them.
        log_q = np.log(-np.log1p(-np.exp(self.log_p / delta)))
        p_star = log_q / math.log(10.0)
        p_star_bar = np.sum(self.w * p_star)
        dividend = np.sum(self.w * p_star * self.x_star) - p_star_bar * self.x_star_bar
        divisor = np.sum(self.w * p_star**2) - p_star_bar**2
        a_hat = self.x_star_bar - dividend / divisor * p_star_bar
        return 10**a_hat, divisor / dividend, log_q

    def __call__(self, delta: float) -> float:
        alpha, beta, log_q = self.alpha_beta(delta)
        return float(np.sum(self.w * (self.x - alpha * np.exp(log_q / beta)) ** 2))


# The refits' delta spreads over a factor of ten and more (the law's shapes trade off against each
# other), so the search runs over ln(delta), this factor either side of the start, and moves out
# if the minimum sits at a bound.
SEARCH_FACTOR = 8.0
# The error is flat about its minimum: 1e-4 in ln(delta) (virocon's own search stops at 1e-4 in
# delta) moves the fitted law far less than any resample does, in 9-11 evaluations.
SEARCH_TOLERANCE = 1e-4


def height_delta(heights: np.ndarray, start: float) -> float:
    """The exponentiated-Weibull shape delta of Hs that minimises virocon's weighted least-squares
    error: a bounded Brent search over ln(delta) within a factor ``SEARCH_FACTOR`` of ``start``
    (to ``SEARCH_TOLERANCE`` in ln(delta)), moved out while the minimum sits at a bound."""
    import scipy.optimize

    error = _HeightError(heights)
    centre, half = math.log(start), math.log(SEARCH_FACTOR)

    def objective(log_delta):
        return error(math.exp(log_delta))

    with np.errstate(all="ignore"):
        for _ in range(8):
            low, high = centre - half, centre + half
            found = scipy.optimize.minimize_scalar(objective, bounds=(low, high), method="bounded", options={"xatol": SEARCH_TOLERANCE})
            log_delta = float(found.x)
            if log_delta < low + 1e-3:
                centre = low
            elif log_delta > high - 1e-3:
                centre = high
            else:
                break
    return math.exp(log_delta)


def resampled_states(record: SeaStates, indices: np.ndarray) -> SeaStates:
    """The states ``indices`` of ``record``, each whole: its Hs, Tz, time and wind speed."""
    return SeaStates(
        record.significant_height[indices],
        record.zero_crossing_period[indices],
        record.state_duration,
        None if record.time is None else record.time[indices],
        record.source,
        wind_speed=None if record.wind_speed is None else record.wind_speed[indices],
        wind_height=record.wind_height,
    )


def refit(record: SeaStates, indices: np.ndarray, kind: str, delta: float | None, start=None):
    """The joint model refitted to the states ``indices`` of ``record`` (``start``: the record's
    own fit, whose coefficients start the refit's least-squares fits)."""
    states = resampled_states(record, indices)
    if kind == "omae2020":
        delta = height_delta(states.significant_height, delta)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = fit_joint_model(states, kind, height_delta=delta, start=start)
    # A refit keeps no copy of its resample (2 MB each for a ten-year record); nothing reads it.
    model.record = None
    return model


def usable_cores() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def bootstrap_joint_models(joint, refits: int = 200, block="month", seed: int = 0, progress=None, workers: int | None = None) -> BootstrapRefits:
    """``refits`` joint models of the same kind as ``joint`` (of Hs and Tz, or of wind and waves),
    each fitted to a block-bootstrap resample of ``joint``'s record (whole states: a state's
    wind speed stays with its Hs and Tz), as a :class:`BootstrapRefits` list that holds the
    block rule used (``"month"`` of a record under two years resamples ten-day blocks within
    their season, :func:`resolve_blocks`) and how many blocks it had. Resample k is drawn from
    its own stream ``[seed, k]``, so the first k refits do not depend on how many follow, nor on
    ``workers`` (threads; default: the usable cores -- the refits' array arithmetic runs outside
    the interpreter lock). A resample the model cannot be fitted to is drawn again from the next
    stream of its own, and counted (``redrawn``; past REDRAWN_WARNING_SHARE of the draws, a
    :class:`RedrawnResamplesWarning`). That is for a rare degenerate draw: leaving resamples out
    biases the refits towards those the fit suits. The wind model's resamples whose logistic fit
    of the Hs shape on V passes virocon's evaluation limit (some 5.5 % of a one-year record's,
    with a lower N-year Hs than the rest) are fitted on (:func:`site.fit_joint_model`), not
    drawn again.
    ``progress``: True, a tqdm bar of the refits with the time left; a function, called with the
    fraction of the refits done; False or None, nothing."""
    from ..simulation import Progress, check_progress

    refits = check_integer("site.record_bootstrap", refits, ge=20, le=LARGEST_BOOTSTRAP)
    check_progress(progress)
    workers = usable_cores() if workers is None else check_integer("workers", workers, ge=1, le=1024)
    record = getattr(joint, "record", None)
    if record is None:
        raise SiteError("site.record_bootstrap", refits, "a joint model fitted to a record (a scatter table has no record to resample)")
    if joint.kind not in JOINT_MODELS + WIND_JOINT_MODELS:
        raise SiteError("joint model", joint.kind, "one of " + ", ".join(JOINT_MODELS + WIND_JOINT_MODELS))
    rule, blocks, strata = resolve_blocks(record, block)
    counts = np.unique(strata, return_counts=True)[1]
    delta = joint.fitted.get("hs_delta") if joint.kind == "omae2020" else None
    log.info(
        "record bootstrap: %d refits of the %s model to resamples of %d blocks (%s, resampled within %d groups of %d to %d) of %s",
        refits, joint.kind, len(blocks), rule, counts.size, counts.min(), counts.max(), record.source,
    )
    described = dict(block=rule, requested_block=block, n_blocks=len(blocks), n_strata=int(counts.size), blocks_per_stratum=int(counts.min()))

    def one(k: int):
        reason = None
        for attempt in range(10):
            rng = np.random.default_rng([seed, k, attempt])
            try:
                return refit(record, resample(blocks, strata, rng), joint.kind, delta, joint), attempt, reason
            except SiteError as error:
                reason = reason or str(error)
                continue
        raise SiteError("site record", record.source, "a record whose block-bootstrap resamples the joint model can be fitted to")

    with Progress(progress, refits, desc="record refits", unit="refit") as tracker:
        results = []
        if workers == 1:
            for k in range(refits):
                results.append(one(k))
                tracker.update()
        else:
            from concurrent.futures import ThreadPoolExecutor

            with warnings.catch_warnings():
                # The fits silence their warnings themselves; doing it once here keeps the threads from
                # racing over the global filters.
                warnings.simplefilter("ignore")
                with ThreadPoolExecutor(max_workers=workers) as pool:
                    for result in pool.map(one, range(refits)):
                        results.append(result)
                        tracker.update()
    redrawn = sum(attempt for _, attempt, _ in results)
    if redrawn:
        first = next(reason for _, attempt, reason in results if attempt)
        drawn = refits + redrawn
        log.info("record bootstrap: %d of %d resamples could not be fitted and were drawn again (the first: %s)", redrawn, drawn, first)
        if redrawn > REDRAWN_WARNING_SHARE * drawn:
            warnings.warn(
                f"{redrawn} of the {drawn} resamples drawn ({redrawn / drawn:.1%}) could not be fitted by the {joint.kind} model "
                f"and were drawn again (the first: {first}): the refits leave such resamples out, and their spread is that of "
                "the resamples the fit converges on",
                RedrawnResamplesWarning,
                stacklevel=2,
            )
    return BootstrapRefits([model for model, _, _ in results], redrawn=redrawn, **described)


def grid_cover(models, return_period: float = 100.0, share: float = 0.97) -> list:
    """The refits a long-term grid should reach: those whose N-year Hs is not above the ``share``
    quantile of the refits'. An interval of 90 % is decided by the refits between its 5 % and 95 %
    quantiles, so the few heaviest tails need not stretch the grid (and the rows simulated) to
    where they alone decide: their probability beyond the grid counts as exceeding every load
    (``long_term_analysis``'s ``record_left_out``), which puts them above the interval's end."""
    from ..errors import check_number
    from .long_term import n_year_heights
    from .site import exceedance_probability

    share = check_number("share", share, gt=0, le=1)
    models = list(models)
    if not models:
        return []
    heights = n_year_heights(models, exceedance_probability(return_period, models[0].state_duration))
    bound = np.quantile(heights, share)
    return [model for model, height in zip(models, heights) if height <= bound]


__all__ = [
    "BLOCK_NAMES",
    "BootstrapRefits",
    "SEASON_BLOCK_DAYS",
    "RedrawnResamplesWarning",
    "ShortRecordWarning",
    "bootstrap_joint_models",
    "grid_cover",
    "height_delta",
    "parse_block",
    "record_blocks",
    "resample",
    "resampled_states",
    "resolve_blocks",
]
