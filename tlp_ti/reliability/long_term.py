"""The N-year connection load: the full long-term analysis over a site's sea states, and the
environmental-contour shortcut.

Long-term analysis. The joint model (or a scatter table) is cut into bins of (Hs, Tz) with their
probability per sea state ``p_b`` (``discretise``). In each bin S seeds of a JONSWAP sea give the
maxima of the connection load over the simulated window; a Gumbel law fitted to them by maximum
likelihood is the bin's short-term distribution ``G_b``. Gumbel, because the largest of the many
load peaks of a stationary record is in the domain of attraction of the Gumbel law for every peak
distribution with an exponential-type tail (Rayleigh, Weibull, Gaussian), and two parameters are
what a handful of seeds can support. A simulated window of ``d_sim`` seconds stands for a sea state
of ``d_state`` seconds through ``G_state = G_b ** (d_state / d_sim)`` (independent maxima of
stationary windows; for a Gumbel law a shift of the location by ``scale ln(d_state / d_sim)``).
The long-term distribution of the largest load in a random sea state is

    F_LT(x) = sum_b p_b G_state,b(x)

and the N-year load solves ``1 - F_LT(x) = d_state / (N years)``. The probability outside the
bins (Hs beyond the grid, Tz tails, bins too improbable to simulate) is bounded, stated and kept
below a fraction of the N-year exceedance probability, so that it can change the N-year
exceedance by at most that fraction. Each bin's share of the N-year exceedance says where the
risk comes from; a bootstrap over the seeds of every bin gives its sampling interval.

Wind and waves. A joint model of (V, Hs, Tz) is cut into bins of all three, ``p_b = P(V bin)
P(Hs bin | V) P(Tz bin | Hs)``; each bin's seas run under its 1-hour mean wind V (steady, or with
gusts), from the static offset under current, wind and mean wave drift (:func:`static_offset`).

Contour method. S seeds at K points of the N-year contour; the design value is the largest over
the points of the ``fractile`` of the state-duration maximum.

Reliability. With a lognormal connection capacity R (median or mean, coefficient of variation),
the annual probability of failure is ``P_f = E_R[1 - F_LT(R) ** n]`` with n sea states per year,
and the reliability index ``beta = -Phi^-1(P_f)``.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.optimize
import scipy.stats
import xarray as xr

from ..analysis import by_realization, group_cases
from ..dataset import attributes, command_line, provenance, with_attributes
from ..errors import check_choice, check_integer, check_number
from ..physics.sea import BreakingError
from .site import HOURS_PER_YEAR, SMALLEST_EXCEEDANCE, WIND_VARIABLES, JointModel, ScatterTable, SiteError, exceedance_probability, peak_period

log = logging.getLogger(__name__)

EULER_GAMMA = 0.5772156649015329


@dataclass
class SeaStateBins:
    """Bins of (Hs, Tz), or of (V, Hs, Tz) with ``wind_speed``, with their probability per sea
    state of ``state_duration`` hours.

    Per bin, besides its centre and probability: ``moved_probability``, the part of it moved
    there from beyond the steepness limit (``steepness_handling = "move"``);
    ``beyond_steepness_limit``, whether the centre of the bin's cell is steeper than the limit
    (the limit in force, DNV-RP-C205's when it is off; such a bin is simulated on the limit at
    its Hs while a limit is in force); ``beyond_record_height``, whether its Hs is above the
    record's largest; ``outside_record_hull``, whether its (Hs, Tz) lies outside the convex hull
    of the record's states."""

    significant_height: np.ndarray  # (bin,) centre, m
    zero_crossing_period: np.ndarray  # (bin,) s: the centre, or on the steepness limit
    probability: np.ndarray  # (bin,)
    height_edges: np.ndarray
    period_edges: np.ndarray
    state_duration: float  # hours
    left_out: dict = field(default_factory=dict)  # probability outside the bins, by reason
    moved_probability: np.ndarray | None = None
    beyond_steepness_limit: np.ndarray | None = None
    beyond_record_height: np.ndarray | None = None
    outside_record_hull: np.ndarray | None = None
    attrs: dict = field(default_factory=dict)  # steepness limit and handling, record extent
    grid: object = None  # the BinGrid the bins were cut from (None: a scatter table's bins)
    cell: np.ndarray | None = None  # (bin,) flat index of the bin's cell in the grid
    wind_speed: np.ndarray | None = None  # (bin,) centre, m/s at 10 m (1-hour mean); None: bins of the waves alone
    wind_edges: np.ndarray | None = None

    def __post_init__(self):
        n = self.probability.size
        if self.moved_probability is None:
            self.moved_probability = np.zeros(n)
        for name in ("beyond_steepness_limit", "beyond_record_height", "outside_record_hull"):
            if getattr(self, name) is None:
                setattr(self, name, np.zeros(n, dtype=bool))

    @property
    def n_bins(self) -> int:
        return int(self.probability.size)

    @property
    def total_left_out(self) -> float:
        return float(sum(self.left_out.values()))

    @property
    def has_wind(self) -> bool:
        return self.wind_speed is not None


STEEPNESS_HANDLINGS = ("move", "cut")


@dataclass
class BinGrid:
    """The cells of a discretisation: Hs and Tz edges (and V edges for the wind model), the
    slices each probability integrates over, and the steepness limit with its handling
    (``limit`` None: no limit). Cells are numbered flat over (Hs, Tz), or (V, Hs, Tz)."""

    height_edges: np.ndarray
    period_edges: np.ndarray
    sub_steps: int
    limit: object = None  # steepness.SteepnessLimit or None
    handling: str = "move"
    gamma: float | None = None
    wind_edges: np.ndarray | None = None  # m/s at 10 m; None: cells of (Hs, Tz)

    def slices(self):
        """(hbin, sub) Hs at the middle of each slice, and (hbin, sub + 1) slice edges."""
        edges = np.linspace(self.height_edges[:-1], self.height_edges[1:], self.sub_steps + 1, axis=1)
        return 0.5 * (edges[:, 1:] + edges[:, :-1]), edges

    def wind_slices(self):
        """(vbin, sub) V at the middle of each slice, and (vbin, sub + 1) slice edges."""
        edges = np.linspace(self.wind_edges[:-1], self.wind_edges[1:], self.sub_steps + 1, axis=1)
        return 0.5 * (edges[:, 1:] + edges[:, :-1]), edges

    @property
    def shape(self) -> tuple:
        cells = (self.height_edges.size - 1, self.period_edges.size - 1)
        return cells if self.wind_edges is None else (self.wind_edges.size - 1, *cells)


def _limited_periods(joint, grid: BinGrid, slice_height: np.ndarray, slice_probability: np.ndarray) -> tuple:
    """The conditional probabilities of Tz with the steepness limit, moved or cut as ``grid``
    says, of both cell_probabilities paths: (the CDF of Tz given Hs at the middle of each slice
    (``slice_height``, (hbin, sub)) at the period edges, raised to its value at the slice's
    limiting Tz: (hbin, sub, edge); the probability moved to the cell that holds the limiting
    Tz, (..., hbin, tbin); the probability cut). ``slice_probability``: (..., hbin, sub), each
    slice's probability, with a leading V bin axis for the wind model."""
    edges = grid.period_edges
    n_height = slice_height.shape[0]
    heights = np.repeat(slice_height.ravel(), edges.size)
    periods = np.tile(edges, slice_height.size)
    conditional = joint.period_cdf(periods, heights).reshape(*slice_height.shape, edges.size)
    leading = slice_probability.shape[:-2]
    moved = np.zeros((*leading, n_height, edges.size - 1))
    cut = 0.0
    if grid.limit is not None:
        limiting = grid.limit.limiting_zero_crossing_period(slice_height.ravel(), grid.gamma).reshape(slice_height.shape)
        below = joint.period_cdf(limiting.ravel(), slice_height.ravel()).reshape(slice_height.shape)
        conditional = np.maximum(conditional, below[..., None])
        if grid.handling == "move":
            # The cell that holds the limiting Tz (the first cell if the limit lies below the
            # grid); a limit above the grid's top moves the probability out of the grid.
            cell = np.clip(np.searchsorted(edges, limiting, side="right") - 1, 0, edges.size - 1)
            inside = (cell < edges.size - 1).ravel()
            rows = np.repeat(np.arange(n_height), grid.sub_steps)[inside]
            for index in np.ndindex(leading):
                np.add.at(moved[index], (rows, cell.ravel()[inside]), (slice_probability[index] * below).ravel()[inside])
        else:
            cut = float((slice_probability * below).sum())
    return conditional, moved, cut


def cell_probabilities(joint, grid: BinGrid) -> dict:
    """The probability per sea state of every (Hs, Tz) cell of ``grid`` under ``joint``, with the
    steepness limit applied, and what lies outside the cells.

    Each Hs bin is integrated over ``sub_steps`` slices, each slice with the conditional law of
    Tz at its middle. Below the slice's limiting Tz the states cannot exist: ``"cut"`` removes
    that probability (``beyond_steepness_limit``), ``"move"`` adds it to the cell that holds the
    limiting Tz, so that the law of Hs is unchanged. Returns ``probability`` and ``moved``
    (hbin, tbin) and the scalars ``height_beyond_grid``, ``period_beyond_grid``,
    ``beyond_steepness_limit`` (probability cut).

    With wind edges (a model of V, Hs, Tz): each V bin is integrated over ``sub_steps`` slices
    too, Hs given V at each V slice's middle, Tz given Hs as above (the wind model's Tz depends
    on Hs alone, so the steepness limit acts within each V bin as it does without wind);
    ``probability`` and ``moved`` are (vbin, hbin, tbin), and ``wind_beyond_grid`` is added."""
    if grid.wind_edges is not None:
        return _wind_cell_probabilities(joint, grid)
    slice_height, slice_edges = grid.slices()
    slice_cdf = joint.height_cdf(slice_edges.ravel()).reshape(slice_edges.shape)
    slice_probability = np.diff(slice_cdf, axis=1)
    conditional, moved, cut = _limited_periods(joint, grid, slice_height, slice_probability)
    probability = (slice_probability[:, :, None] * np.diff(conditional, axis=2)).sum(axis=1) + moved
    inside_height = float(slice_cdf[-1, -1] - slice_cdf[0, 0])
    return {
        "probability": probability,
        "moved": moved,
        "height_beyond_grid": float(1.0 - slice_cdf[-1, -1]),
        "period_beyond_grid": float(max(inside_height - cut - probability.sum(), 0.0)),
        "beyond_steepness_limit": cut,
    }


def _wind_cell_probabilities(joint, grid: BinGrid) -> dict:
    slice_height, slice_edges = grid.slices()
    wind_middle, wind_slice_edges = grid.wind_slices()
    n_wind, n_height = wind_middle.shape[0], slice_height.shape[0]
    wind_cdf = joint.wind_cdf(wind_slice_edges.ravel()).reshape(wind_slice_edges.shape)
    wind_probability = np.diff(wind_cdf, axis=1).ravel()  # (vbin * sub,)
    speeds = wind_middle.ravel()
    given = joint.height_given_wind_cdf(slice_edges.ravel()[None, :], speeds[:, None]).reshape(speeds.size, *slice_edges.shape)
    # P(V slice) P(Hs slice | V at its middle), summed over each V bin's slices: (vbin, hbin, sub)
    slice_probability = (wind_probability[:, None, None] * np.diff(given, axis=2)).reshape(n_wind, grid.sub_steps, n_height, grid.sub_steps).sum(axis=1)
    conditional, moved, cut = _limited_periods(joint, grid, slice_height, slice_probability)
    probability = np.einsum("vhs,hst->vht", slice_probability, np.diff(conditional, axis=2)) + moved
    inside_height = float((wind_probability * (given[:, -1, -1] - given[:, 0, 0])).sum())
    return {
        "probability": probability,
        "moved": moved,
        "wind_beyond_grid": float(1.0 - wind_cdf[-1, -1] + wind_cdf[0, 0]),
        "height_beyond_grid": float((wind_probability * (1.0 - given[:, -1, -1])).sum()),
        "period_beyond_grid": float(max(inside_height - cut - probability.sum(), 0.0)),
        "beyond_steepness_limit": cut,
    }


def discretise(
    joint: JointModel,
    return_period=100.0,
    height_step=0.5,
    period_step=0.5,
    relative_left_out=0.01,
    sub_steps: int = 8,
    steepness_limit="dnv",
    steepness_handling: str = "move",
    gamma=None,
    cover=(),
    wind_step=2.0,
) -> SeaStateBins:
    """Bins of the fitted joint model, extended beyond the data to where the ``return_period``
    value is decided.

    The probability outside the bins is at most ``relative_left_out`` times the exceedance
    probability per state of the return period, a third each for: Hs above the grid (from the
    marginal quantile), Tz outside the grid (conditional quantiles at every Hs), and the least
    probable bins, which are dropped. Bin probabilities integrate the conditional Tz law over
    ``sub_steps`` slices of each Hs bin.

    ``steepness_limit`` ("dnv", "none" or a constant Sp, :mod:`.steepness`) and
    ``steepness_handling``: the probability of states steeper than the limit is moved along Tz
    to the limit at the same Hs ("move", the default) or removed and reported as left out
    ("cut"). Moving is the right default for a load extreme: the record constrains how often an
    Hs occurs far better than the fitted tail of Tz given Hs, and a sea cannot be steeper than
    breaking allows, so a state of that Hs occurs at the limit -- the law of Hs, and the N-year
    Hs, stay those of the fitted model, and the probability sits at the steepest seas that can
    exist, which load a TLP at least as hard as longer seas of the same Hs. Cutting also removes
    probability of Hs itself, which nothing in the record supports. Bins whose centre is beyond
    the limit are simulated on the limit at their Hs.

    ``cover``: other joint models (refits of a bootstrap, another model family) whose N-year
    region the grid must reach as well; a bin is kept if any of the models needs it.

    A joint model of wind and waves (``variables`` V, Hs, Tz: ``"omae2020-wind"``) gives bins of
    (V, Hs, Tz), V in ``wind_step`` (m/s) bins from 0, with ``P(V bin) P(Hs bin | V) P(Tz bin |
    Hs)`` integrated over slices of V and Hs. What is left out is then bounded a quarter each: V
    above the grid (the marginal quantile of V), Hs above it (the marginal quantile of Hs, V
    integrated out), Tz outside it, and the least probable bins. The steepness limit acts on Hs
    and Tz as without wind, within each V bin (the model's Tz depends on Hs alone).
    """
    from .steepness import parse_steepness_limit

    alpha = exceedance_probability(return_period, joint.state_duration)
    height_step = check_number("height_step", height_step, unit="m", gt=0, le=5)
    period_step = check_number("period_step", period_step, unit="s", gt=0, le=5)
    relative_left_out = check_number("relative_left_out", relative_left_out, gt=0, lt=1)
    sub_steps = check_integer("sub_steps", sub_steps, ge=1, le=64)
    limit = parse_steepness_limit(steepness_limit, "steepness_limit")
    steepness_handling = check_choice("steepness_handling", steepness_handling, STEEPNESS_HANDLINGS)
    if gamma is not None:
        gamma = check_number("gamma", gamma, ge=1.0, le=7.0)
    models = [joint, *cover]
    wind = _is_wind_model(joint)
    if any(_is_wind_model(model) != wind for model in cover):
        raise SiteError("cover", [getattr(m, "kind", m) for m in cover], f"joint models of the same variables as the {getattr(joint, 'kind', 'fitted')} model ({', '.join(getattr(joint, 'variables', ()))})")
    parts = 4 if wind else 3
    budget = relative_left_out * alpha / parts
    if budget < SMALLEST_EXCEEDANCE:
        raise SiteError("relative_left_out", relative_left_out, f">= {parts * SMALLEST_EXCEEDANCE / alpha:.3g} for a {return_period:g}-year value")
    height_max = max(float(model.height_quantile(1.0 - budget)[0]) for model in models)
    if not math.isfinite(height_max):
        raise SiteError("return_period", return_period, "a return period whose Hs the joint model can give (its quantile is not finite)")
    _check_grid_size("height_step", height_step, height_max, "m")
    height_edges = np.arange(0.0, math.ceil(height_max / height_step) * height_step + 0.5 * height_step, height_step)
    grid = BinGrid(height_edges, np.zeros(0), sub_steps, limit, steepness_handling, gamma)
    slice_height = grid.slices()[0].ravel()
    lows, highs = [], []
    for model in models:
        lows.append(model.period_quantile(np.full(slice_height.size, budget / 2.0), slice_height))
        highs.append(model.period_quantile(np.full(slice_height.size, 1.0 - budget / 2.0), slice_height))
    low, high = np.concatenate(lows), np.concatenate(highs)
    if not (np.isfinite(low).all() and np.isfinite(high).all()):
        raise SiteError("relative_left_out", relative_left_out, "a fraction whose Tz quantiles the joint model can give")
    top = float(np.max(high))
    if limit is not None:
        # The grid reaches the limit at every Hs, so that the probability moved to it stays inside.
        top = max(top, float(np.max(limit.limiting_zero_crossing_period(slice_height, gamma))) + period_step)
    _check_grid_size("period_step", period_step, top - float(np.min(low)), "s")
    period_edges = np.arange(
        math.floor(np.nanmin(low) / period_step) * period_step,
        math.ceil(top / period_step) * period_step + 0.5 * period_step,
        period_step,
    )
    grid.period_edges = period_edges[period_edges >= 0.0]
    if wind:
        wind_step = check_number("wind_step", wind_step, unit="m/s", gt=0, le=10)
        wind_max = max(float(model.wind_quantile(1.0 - budget)[0]) for model in models)
        if not math.isfinite(wind_max):
            raise SiteError("return_period", return_period, "a return period whose wind speed the joint model can give (its quantile is not finite)")
        _check_grid_size("wind_step", wind_step, wind_max, "m/s")
        grid.wind_edges = np.arange(0.0, math.ceil(wind_max / wind_step) * wind_step + 0.5 * wind_step, wind_step)
    cells = [cell_probabilities(model, grid) for model in models]
    probability = cells[0]["probability"]
    left_out = {key: cells[0][key] for key in (("wind_beyond_grid",) if wind else ()) + ("height_beyond_grid", "period_beyond_grid")}
    if limit is not None and steepness_handling == "cut":
        left_out["beyond_steepness_limit"] = cells[0]["beyond_steepness_limit"]
    keep = np.zeros(probability.size, dtype=bool)
    for cell in cells:
        flat = cell["probability"].ravel()
        order = np.argsort(flat, kind="stable")
        dropped = order[np.cumsum(flat[order]) <= budget]
        needed = flat > 0
        needed[dropped] = False
        keep |= needed
    # A bin another model needs stays even where the fitted model's probability underflows to 0.
    flat = probability.ravel()
    left_out["improbable_bins"] = float(flat[~keep].sum())
    if wind:
        v_index, h_index, t_index = np.unravel_index(np.nonzero(keep)[0], probability.shape)
        return _bins_on_grid(joint, grid, h_index, t_index, flat[keep], cells[0]["moved"].ravel()[keep], left_out, v_index)
    h_index, t_index = np.unravel_index(np.nonzero(keep)[0], probability.shape)
    return _bins_on_grid(joint, grid, h_index, t_index, flat[keep], cells[0]["moved"].ravel()[keep], left_out)


def _is_wind_model(joint) -> bool:
    return tuple(getattr(joint, "variables", ())) == WIND_VARIABLES


def _bins_on_grid(joint, grid: BinGrid, h_index, t_index, probability, moved, left_out, v_index=None) -> SeaStateBins:
    from .steepness import DNV_LIMIT

    height_edges, period_edges = grid.height_edges, grid.period_edges
    hs = 0.5 * (height_edges[h_index] + height_edges[h_index + 1])
    centre_tz = 0.5 * (period_edges[t_index] + period_edges[t_index + 1])
    reference = grid.limit if grid.limit is not None else DNV_LIMIT
    beyond = reference.exceeded(hs, centre_tz, grid.gamma)
    tz = np.where(beyond, grid.limit.limiting_zero_crossing_period(hs, grid.gamma), centre_tz) if grid.limit is not None else centre_tz
    extent = record_extent(getattr(joint, "record", None))
    cell = h_index * (period_edges.size - 1) + t_index
    wind_speed, wind_attrs = None, {}
    if v_index is not None:
        wind_edges = grid.wind_edges
        wind_speed = 0.5 * (wind_edges[v_index] + wind_edges[v_index + 1])
        cell = v_index * ((height_edges.size - 1) * (period_edges.size - 1)) + cell
        wind_attrs = {"wind_step": float(wind_edges[1] - wind_edges[0]), "wind_grid_top": float(wind_edges[-1])}
        record = getattr(joint, "record", None)
        if record is not None and getattr(record, "wind_speed", None) is not None:
            wind_attrs["record_largest_wind_speed"] = float(np.max(record.wind_speed))
    attrs = {
        "steepness_limit": grid.limit.name if grid.limit is not None else "none",
        "steepness_limit_description": grid.limit.label if grid.limit is not None else "none (DNV-RP-C205's limit is the reference for the share beyond it)",
        "steepness_handling": grid.handling if grid.limit is not None else "none",
        **extent.attrs(),
    }
    return SeaStateBins(
        significant_height=hs,
        zero_crossing_period=tz,
        probability=probability,
        height_edges=height_edges,
        period_edges=period_edges,
        state_duration=joint.state_duration,
        left_out=left_out,
        moved_probability=moved,
        beyond_steepness_limit=beyond,
        beyond_record_height=extent.beyond_height(hs),
        outside_record_hull=extent.outside_hull(hs, centre_tz),
        attrs=attrs | {"gamma": grid.gamma if grid.gamma is not None else "DNV default"} | wind_attrs,
        grid=grid,
        cell=cell,
        wind_speed=wind_speed,
        wind_edges=grid.wind_edges,
    )


@dataclass
class RecordExtent:
    """Where a record's sea states lie: its largest Hs and the convex hull of its (Hs, Tz)."""

    largest_height: float = math.inf
    hull: object = None  # scipy.spatial.Delaunay of the hull's vertices, or None

    def beyond_height(self, hs) -> np.ndarray:
        return np.asarray(hs, dtype=float) > self.largest_height

    def outside_hull(self, hs, tz) -> np.ndarray:
        hs = np.asarray(hs, dtype=float)
        if self.hull is None:
            return np.zeros(hs.shape, dtype=bool)
        return self.hull.find_simplex(np.column_stack([hs.ravel(), np.asarray(tz, dtype=float).ravel()])).reshape(hs.shape) < 0

    def attrs(self) -> dict:
        return {"record_largest_significant_height": self.largest_height} if math.isfinite(self.largest_height) else {}


def record_extent(record) -> RecordExtent:
    """The extent of a record of sea states (None: no record, nothing is beyond it)."""
    if record is None:
        return RecordExtent()
    import scipy.spatial

    points = np.column_stack([record.significant_height, record.zero_crossing_period])
    hull = scipy.spatial.ConvexHull(points)
    return RecordExtent(float(points[:, 0].max()), scipy.spatial.Delaunay(points[hull.vertices]))


def reweighted_bins(bins: SeaStateBins, joint) -> tuple[np.ndarray, dict]:
    """The probability of the *same* bins under another joint model (a refit, another model
    family), on the grid and with the steepness handling the bins were made with: (bin,)
    probabilities and what that model puts outside them (by reason, as ``left_out``)."""
    grid = bins.grid
    if grid is None:
        raise SiteError("bins", "bins without their grid", "bins made by long_term.discretise (a scatter table's bins cannot be re-weighted)")
    cells = cell_probabilities(joint, grid)
    index = bins.cell
    flat = cells["probability"].ravel()
    probability = np.zeros(bins.n_bins)
    valid = index >= 0
    probability[valid] = flat[index[valid]]
    # Bins are kept once each: the probability of cells that are not bins is outside them.
    left_out = {key: cells[key] for key in ("height_beyond_grid", "period_beyond_grid", "beyond_steepness_limit")}
    if "wind_beyond_grid" in cells:
        left_out["wind_beyond_grid"] = cells["wind_beyond_grid"]
    left_out["outside_bins"] = float(max(flat.sum() - probability.sum(), 0.0))
    return probability, left_out


# Bins along one axis of the discretised joint model, at most.
MAXIMUM_BINS_PER_AXIS = 2000


def _check_grid_size(key: str, step: float, span: float, unit: str):
    if span / step > MAXIMUM_BINS_PER_AXIS:
        raise SiteError(key, step, f">= {span / MAXIMUM_BINS_PER_AXIS:.3g} {unit} (at most {MAXIMUM_BINS_PER_AXIS} bins over {span:.3g} {unit})")


def scatter_bins(table: ScatterTable) -> SeaStateBins:
    """A scatter table's occupied bins as long-term bins (nothing left out inside the table; the
    table says nothing beyond itself). An Hs x Tp table's bins get the Tz of their centre
    (:meth:`ScatterTable.zero_crossing_centres`); their period edges stay those of Tp."""
    from .steepness import DNV_LIMIT

    probability = table.probability
    h_index, t_index = np.nonzero(probability > 0)
    hs = table.height_centres[h_index]
    tz = table.zero_crossing_centres()[h_index, t_index]
    return SeaStateBins(
        significant_height=hs,
        zero_crossing_period=tz,
        probability=probability[h_index, t_index],
        height_edges=ScatterTable.edges(table.height_centres),
        period_edges=ScatterTable.edges(table.period_centres),
        state_duration=table.state_duration,
        left_out={"beyond_table": 0.0},
        # Occurred states are not cut: the flag only says which bins' centres are steeper than
        # DNV-RP-C205's limit.
        beyond_steepness_limit=DNV_LIMIT.exceeded(hs, tz),
        attrs={"steepness_limit": "none", "steepness_handling": "none", "steepness_limit_description": "none: a scatter table holds states that occurred"},
    )


# Short-term distributions ------------------------------------------------------------------
def gumbel_fit(maxima: np.ndarray, iterations: int = 60) -> tuple[np.ndarray, np.ndarray]:
    """Maximum-likelihood Gumbel (location, scale) along the last axis, vectorised; NaN entries
    are left out; fewer than 3 valid values, or all equal, give NaN.

    The scale solves ``scale = mean(x) - sum(x w) / sum(w)``, ``w = exp(-(x - max x) / scale)``
    (Newton steps from the moment estimate), and ``location = -scale ln(mean(exp(-x / scale)))``:
    the same optimum as ``scipy.stats.gumbel_r.fit``, for many populations at once.
    """
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        return _gumbel_fit(np.asarray(maxima, dtype=float), iterations)


def _gumbel_fit(x: np.ndarray, iterations: int):
    valid = np.isfinite(x)
    count = valid.sum(axis=-1)
    filled = np.where(valid, x, 0.0)
    n = np.maximum(count, 1)
    mean = filled.sum(axis=-1) / n
    spread = np.sqrt(np.where(valid, (x - mean[..., None]) ** 2, 0.0).sum(axis=-1) / np.maximum(n - 1, 1))
    top = np.where(valid, x, -np.inf).max(axis=-1)
    degenerate = (count < 3) | ~(spread > 0)
    scale = np.where(degenerate, 1.0, spread * math.sqrt(6.0) / math.pi)
    centred = np.where(valid, x - top[..., None], 0.0)
    for _ in range(iterations):
        weight = np.where(valid, np.exp(-centred / scale[..., None]), 0.0)
        s0 = weight.sum(axis=-1)
        s1 = (weight * centred).sum(axis=-1)
        s2 = (weight * centred**2).sum(axis=-1)
        mean_centred = mean - top
        residual = scale - mean_centred + s1 / s0
        derivative = 1.0 + (s2 / s0 - (s1 / s0) ** 2) / scale**2
        step = residual / derivative
        scale = np.maximum(scale - step, 0.1 * scale)
    weight = np.where(valid, np.exp(-centred / scale[..., None]), 0.0)
    location = top - scale * np.log(weight.sum(axis=-1) / n)
    location = np.where(degenerate, np.nan, location)
    scale = np.where(degenerate, np.nan, scale)
    return location, scale


def bootstrap_fits(maxima: np.ndarray, location: np.ndarray, scale: np.ndarray, n_bootstrap: int, streams) -> tuple[np.ndarray, np.ndarray]:
    """Gumbel fits of ``n_bootstrap`` resamples of each population's maxima (``maxima`` (population,
    seed), NaN-padded): population i resamples its own seeds with replacement from
    ``default_rng(streams[i])``, whatever the other populations hold. Returns (resample,
    population) locations and scales."""
    resampled = np.full((n_bootstrap,) + maxima.shape, np.nan)
    for i, stream in enumerate(streams):
        valid = maxima[i][np.isfinite(maxima[i])]
        if valid.size:
            picks = np.random.default_rng(stream).integers(0, valid.size, size=(n_bootstrap, valid.size))
            resampled[:, i, : valid.size] = valid[picks]
    boot_location, boot_scale = gumbel_fit(resampled)
    # A resample of a few seeds may repeat one value, which has no Gumbel fit; such a resample
    # keeps the population's own fit rather than the "exceeds everything" bound.
    degenerate = ~np.isfinite(boot_location)
    return np.where(degenerate, location, boot_location), np.where(degenerate, scale, boot_scale)


def state_location(location, scale, power):
    """Location of the Gumbel law of the maximum over ``power`` independent windows."""
    return np.asarray(location) + np.asarray(scale) * np.log(power)


def survival(x, location, scale, power=1.0) -> np.ndarray:
    """Per bin (last axis), the probability that a sea state's largest load exceeds ``x``; a bin
    with a NaN fit exceeds every ``x`` (the conservative bound)."""
    z = (np.asarray(x, dtype=float)[..., None] - state_location(location, scale, power)) / scale
    # -expm1(-exp(-z)) is the Gumbel survival function, accurate far in its tail.
    return np.where(np.isfinite(z), -np.expm1(-np.exp(-np.clip(z, -700.0, 700.0))), 1.0)


def exceedance(x, probability, location, scale, power=1.0) -> np.ndarray:
    """``1 - F_LT(x)``: the probability that a random sea state's largest load exceeds ``x``."""
    return (np.asarray(probability) * survival(x, location, scale, power)).sum(axis=-1)


def n_year_value(probability, location, scale, target, power=1.0, beyond: float = 0.0) -> float:
    """The load whose exceedance per sea state is ``target`` (probability per state); NaN when
    the bins cannot reach it (their total is below it). ``beyond``: probability outside the bins
    counted as exceeding every load (a refit's mass beyond the grid); +inf when it alone reaches
    the target."""
    probability, location, scale = (np.asarray(a, dtype=float) for a in (probability, location, scale))
    if beyond >= target:
        return math.inf
    if beyond:
        target = target - beyond
    if not probability.sum() > target:
        return math.nan
    finite = np.isfinite(location) & np.isfinite(scale)
    if not finite.any():
        return math.nan
    shifted = state_location(location[finite], scale[finite], power)
    low = float(np.min(shifted - 5.0 * scale[finite]))
    high = float(np.max(shifted + scale[finite] * (-math.log(target) + 40.0)))

    def gap(x):
        return math.log(max(exceedance(x, probability, location, scale, power), 1e-300)) - math.log(target)

    if gap(low) < 0 or gap(high) > 0:
        return math.nan
    return float(scipy.optimize.brentq(gap, low, high, xtol=1e-10 * max(abs(high), 1.0), rtol=1e-13))


def annual(per_state, states_per_year):
    """Probability per year from the probability per sea state: 1 - (1 - p) ** n."""
    return -np.expm1(states_per_year * np.log1p(-np.minimum(np.asarray(per_state, dtype=float), 1 - 1e-16)))


def connection_load(results: xr.Dataset) -> xr.DataArray:
    """Largest magnitude of the restoring force at the connection per case and model (N): the
    larger of ``|max|`` and ``|min|`` over the analysed window."""
    return np.maximum(np.abs(results["restoring_force_max"]), np.abs(results["restoring_force_min"]))


def long_term_analysis(
    results: xr.Dataset,
    bins: SeaStateBins,
    return_periods=(1.0, 100.0),
    n_bootstrap: int = 200,
    confidence: float = 0.9,
    seed: int = 0,
    load_points: int = 200,
    loads=None,
    record_probabilities=None,
    joint_model_probabilities=None,
    record_left_out=None,
) -> xr.Dataset:
    """The long-term distribution of the connection load from a statistics-mode run whose cases
    carry the coordinate ``bin`` (index into ``bins``); ``simulated_window`` (s) must be an
    attribute of ``results`` (the duration analysed per case, after the spin-up).

    ``record_probabilities`` (refit, bin): the same bins' probabilities under joint models
    refitted to bootstrap resamples of the record (:func:`refit_weights`),
    and ``record_left_out`` (refit,): what each puts outside the bins, counted as exceeding every
    load (a refit whose tail reaches beyond the grid gets an N-year load at least as large as it
    would have; +inf if that probability alone reaches the N-year exceedance).
    With them, each N-year load has three intervals: over the seeds only (``n_year_load_low`` /
    ``_high``), over the joint model only (``n_year_load_joint_low`` / ``_high``: the bins' fits,
    the refits' weights) and over both (``n_year_load_both_low`` / ``_high``: refit k's weights
    with seed resample k, cycling through the seed resamples). ``joint_model_probabilities``
    (name -> (bin,)): other joint models re-weighting the same bins, side by side in
    ``n_year_load_by_joint_model``.

    Every N-year load also carries the share of its exceedance that comes from bins beyond the
    steepness limit (their cells' centres; DNV-RP-C205's limit when none is in force), from
    probability moved to the limit, from bins above the record's largest Hs and from bins
    outside the convex hull of the record's states.

    Returns per model: the Gumbel fit of every bin, the exceedance curve per sea state and per
    year against load, the N-year load per return period with a bootstrap interval over the
    seeds of each bin, and each bin's share of the N-year exceedance.
    """
    n_bootstrap = check_integer("n_bootstrap", n_bootstrap, ge=0, le=100000)
    confidence = check_number("confidence", confidence, gt=0, lt=1)
    window = float(results.attrs["simulated_window"])
    power = bins.state_duration * 3600.0 / window
    states_per_year = HOURS_PER_YEAR / bins.state_duration
    case_bins = results["bin"].values.astype(np.int64)
    load = connection_load(results)
    models = [str(m) for m in results["model"].values]
    return_periods = np.asarray(return_periods, dtype=float)
    targets = np.array([exceedance_probability(period, bins.state_duration) for period in return_periods])
    n = bins.n_bins
    simulated = np.bincount(case_bins, minlength=n) > 0
    probability = np.where(simulated, bins.probability, 0.0)
    not_simulated = float(bins.probability[~simulated].sum())
    shape = (len(models), n)
    location, scale, seeds = np.full(shape, np.nan), np.full(shape, np.nan), np.zeros(n, dtype=np.int64)
    values_n_year = np.full((len(models), return_periods.size), np.nan)
    low, high = np.full_like(values_n_year, np.nan), np.full_like(values_n_year, np.nan)
    contribution = np.full((len(models), return_periods.size, n), np.nan)
    bootstrap_location = np.full((len(models), n_bootstrap, n), np.nan)
    bootstrap_scale = np.full_like(bootstrap_location, np.nan)
    for m, model in enumerate(models):
        maxima = by_realization(load.sel(model=model, drop=True), case_bins, n).values
        seeds = np.isfinite(maxima).sum(axis=1)
        location[m], scale[m] = gumbel_fit(maxima)
        for r, target in enumerate(targets):
            value = n_year_value(probability, location[m], scale[m], target, power)
            values_n_year[m, r] = value
            if math.isfinite(value):
                share = probability * survival(value, location[m], scale[m], power)
                contribution[m, r] = share / share.sum()
        if n_bootstrap:
            boot_location, boot_scale = bootstrap_fits(maxima, location[m], scale[m], n_bootstrap, [[seed, b] for b in range(n)])
            bootstrap_location[m], bootstrap_scale[m] = boot_location, boot_scale
            for r, target in enumerate(targets):
                draws = np.array([n_year_value(probability, boot_location[k], boot_scale[k], target, power) for k in range(n_bootstrap)])
                draws = draws[np.isfinite(draws)]
                if draws.size:
                    low[m, r], high[m, r] = np.quantile(draws, [(1 - confidence) / 2, (1 + confidence) / 2])
    flags = {
        "share_beyond_steepness_limit": bins.beyond_steepness_limit.astype(float),
        "share_moved_to_steepness_limit": np.divide(bins.moved_probability, bins.probability, out=np.zeros(n), where=bins.probability > 0),
        "share_beyond_record_height": bins.beyond_record_height.astype(float),
        "share_outside_record_hull": bins.outside_record_hull.astype(float),
    }
    shares = {name: np.nansum(contribution * weight, axis=-1) for name, weight in flags.items()}
    for name in shares:
        shares[name] = np.where(np.isfinite(values_n_year), shares[name], np.nan)
    interval = {name: np.full_like(values_n_year, np.nan) for name in ("joint_low", "joint_high", "both_low", "both_high")}
    record_refits = 0
    if record_probabilities is not None:
        refits = np.asarray(record_probabilities, dtype=float) * simulated
        record_refits = refits.shape[0]
        outside = np.zeros(record_refits) if record_left_out is None else np.asarray(record_left_out, dtype=float)
        quantiles = [(1 - confidence) / 2, (1 + confidence) / 2]
        for m in range(len(models)):
            for r, target in enumerate(targets):
                joint_draws = np.array([n_year_value(refits[k], location[m], scale[m], target, power, outside[k]) for k in range(record_refits)])
                joint_draws = joint_draws[~np.isnan(joint_draws)]
                if joint_draws.size:
                    interval["joint_low"][m, r], interval["joint_high"][m, r] = _quantiles(joint_draws, quantiles)
                if n_bootstrap:
                    both_draws = np.array(
                        [
                            n_year_value(refits[k], bootstrap_location[m, k % n_bootstrap], bootstrap_scale[m, k % n_bootstrap], target, power, outside[k])
                            for k in range(record_refits)
                        ]
                    )
                    both_draws = both_draws[~np.isnan(both_draws)]
                    if both_draws.size:
                        interval["both_low"][m, r], interval["both_high"][m, r] = _quantiles(both_draws, quantiles)
    alternatives = dict(joint_model_probabilities or {})
    by_joint_model = np.full((len(models), len(alternatives), return_periods.size), np.nan)
    for a, weights in enumerate(alternatives.values()):
        weights = np.asarray(weights, dtype=float) * simulated
        for m in range(len(models)):
            for r, target in enumerate(targets):
                by_joint_model[m, a, r] = n_year_value(weights, location[m], scale[m], target, power)
    if loads is None:
        top = np.nanmax(values_n_year) if np.isfinite(values_n_year).any() else float(np.nanmax(load.values))
        loads = np.linspace(float(np.nanmin(load.values)), 1.3 * top, load_points)
    loads = np.asarray(loads, dtype=float)
    per_state = np.array([exceedance(loads, probability, location[m], scale[m], power) for m in range(len(models))])
    band = np.full((2,) + per_state.shape, np.nan)
    if n_bootstrap:
        for m in range(len(models)):
            draws = np.array([exceedance(loads, probability, bootstrap_location[m, k], bootstrap_scale[m, k], power) for k in range(n_bootstrap)])
            band[:, m] = np.quantile(draws, [(1 - confidence) / 2, (1 + confidence) / 2], axis=0)
    both_band = None
    if record_probabilities is not None and n_bootstrap:
        # The exceedance curve over seeds and joint model together, paired as the N-year loads are.
        both_band = np.full((2,) + per_state.shape, np.nan)
        for m in range(len(models)):
            draws = np.array(
                [
                    np.minimum(exceedance(loads, refits[k], bootstrap_location[m, k % n_bootstrap], bootstrap_scale[m, k % n_bootstrap], power) + outside[k], 1.0)
                    for k in range(record_refits)
                ]
            )
            both_band[:, m] = np.quantile(draws, [(1 - confidence) / 2, (1 + confidence) / 2], axis=0)
    ds = xr.Dataset(
        {
            "bin_significant_height": ("bin", bins.significant_height),
            "bin_zero_crossing_period": ("bin", bins.zero_crossing_period),
            "bin_probability": ("bin", bins.probability),
            "bin_seeds": ("bin", seeds),
            "short_term_location": (("model", "bin"), location),
            "short_term_scale": (("model", "bin"), scale),
            "exceedance_per_state": (("model", "load"), per_state),
            "exceedance_per_state_low": (("model", "load"), band[0]),
            "exceedance_per_state_high": (("model", "load"), band[1]),
            "annual_exceedance": (("model", "load"), annual(per_state, states_per_year)),
            "annual_exceedance_low": (("model", "load"), annual(band[0], states_per_year)),
            "annual_exceedance_high": (("model", "load"), annual(band[1], states_per_year)),
            "n_year_load": (("model", "return_period"), values_n_year),
            "n_year_load_low": (("model", "return_period"), low),
            "n_year_load_high": (("model", "return_period"), high),
            "exceedance_contribution": (("model", "return_period", "bin"), contribution),
            "bootstrap_location": (("model", "bootstrap", "bin"), bootstrap_location),
            "bootstrap_scale": (("model", "bootstrap", "bin"), bootstrap_scale),
            "bin_moved_probability": ("bin", bins.moved_probability),
            "bin_beyond_steepness_limit": ("bin", bins.beyond_steepness_limit.astype(np.int8)),
            "bin_beyond_record_height": ("bin", bins.beyond_record_height.astype(np.int8)),
            "bin_outside_record_hull": ("bin", bins.outside_record_hull.astype(np.int8)),
            **{name: (("model", "return_period"), value) for name, value in shares.items()},
        },
        coords={"model": models, "return_period": return_periods, "bin": np.arange(n), "load": loads, "bootstrap": np.arange(n_bootstrap)},
    )
    if record_probabilities is not None:
        for name, value in interval.items():
            ds[f"n_year_load_{name}"] = (("model", "return_period"), value)
    if both_band is not None:
        ds["annual_exceedance_both_low"] = (("model", "load"), annual(both_band[0], states_per_year))
        ds["annual_exceedance_both_high"] = (("model", "load"), annual(both_band[1], states_per_year))
    if alternatives:
        ds = ds.assign_coords(joint_model=("joint_model", np.array(list(alternatives), dtype=str)))
        ds["n_year_load_by_joint_model"] = (("model", "joint_model", "return_period"), by_joint_model)
    ds.attrs.update(provenance("Long-term distribution of the tether-top connection load", command_line("tlp_ti.reliability.long_term.long_term_analysis"), results.attrs.get("history")))
    ds.attrs.update(
        {
            "method": "long-term",
            "short_term_distribution": "Gumbel, maximum likelihood per bin",
            "state_duration_hours": bins.state_duration,
            "simulated_window_s": window,
            "window_to_state_power": power,
            "confidence": confidence,
            "n_bootstrap": n_bootstrap,
            "left_out_not_simulated": not_simulated,
            **{f"left_out_{reason}": value for reason, value in bins.left_out.items()},
            **{key: value for key, value in bins.attrs.items() if value is not None},
            "record_refits": record_refits,
        }
    )
    if "tether_count" in results.coords and np.unique(results["tether_count"].values).size == 1:
        # The connection load of one tether: the tethers share the restoring force equally.
        ds["n_year_load_per_tether"] = ds["n_year_load"] / float(results["tether_count"].values[0])
    ds = with_attributes(ds)
    ds["n_year_load"].attrs["exceedance_probability_per_state"] = targets
    if bins.wind_speed is not None:
        _add_wind_variables(ds, bins, contribution)
    return ds


# Variables of the analysis over bins with wind, with their attributes where tlp_ti.dataset's
# registry does not hold them yet.
WIND_BIN_VARIABLES = ("bin_wind_speed", "wind_speed_bin", "exceedance_contribution_by_wind_speed")


def _add_wind_variables(ds: xr.Dataset, bins: SeaStateBins, contribution: np.ndarray):
    """Each bin's wind speed and the share of the exceedance by wind speed (the bins' shares
    summed over Hs and Tz at each V)."""
    speeds, row = np.unique(bins.wind_speed, return_inverse=True)
    by_wind = np.zeros(contribution.shape[:-1] + (speeds.size,))
    for k in range(speeds.size):
        by_wind[..., k] = np.nansum(np.where(row == k, contribution, 0.0), axis=-1)
    by_wind = np.where(np.isfinite(contribution).any(axis=-1, keepdims=True), by_wind, np.nan)
    ds["bin_wind_speed"] = ("bin", np.asarray(bins.wind_speed, dtype=float))
    ds.coords["wind_speed_bin"] = ("wind_speed_bin", speeds)
    ds["exceedance_contribution_by_wind_speed"] = (("model", "return_period", "wind_speed_bin"), by_wind)
    for name in WIND_BIN_VARIABLES:
        ds[name].attrs.update(attributes(name))


def _quantiles(draws: np.ndarray, quantiles) -> np.ndarray:
    """Quantiles of draws some of which are +inf (refits beyond the grid): a quantile that
    reaches into them is +inf (numpy's interpolation between two infinities would give NaN)."""
    largest = np.finfo(float).max
    values = np.quantile(np.where(np.isinf(draws), largest, draws), quantiles)
    return np.where(values > 1e300, np.inf, values)


def contour_analysis(results: xr.Dataset, state_duration, fractile: float = 0.9, n_bootstrap: int = 200, confidence: float = 0.9, seed: int = 0) -> xr.Dataset:
    """Design loads by the contour method from a statistics-mode run whose cases carry the
    coordinates ``contour_point`` and ``return_period``: per point and model, the Gumbel fit of
    the maxima and its ``fractile`` for a sea state of ``state_duration`` hours; the design value
    is the largest over the points of each return period. ``design_load_low`` / ``_high``: its
    interval over the seeds (each point's seeds resampled with replacement from a stream of its
    own, the fits and the largest fractile recomputed; ``n_bootstrap`` resamples)."""
    fractile = check_number("fractile", fractile, gt=0, lt=1)
    n_bootstrap = check_integer("n_bootstrap", n_bootstrap, ge=0, le=100000)
    confidence = check_number("confidence", confidence, gt=0, lt=1)
    window = float(results.attrs["simulated_window"])
    power = float(state_duration) * 3600.0 / window
    load = connection_load(results)
    periods = np.unique(results["return_period"].values)
    models = [str(m) for m in results["model"].values]
    points = int(results["contour_point"].values.max()) + 1
    location = np.full((len(models), periods.size, points), np.nan)
    scale = np.full_like(location, np.nan)
    hs = np.full((periods.size, points), np.nan)
    tz = np.full_like(hs, np.nan)
    design_low = np.full((len(models), periods.size), np.nan)
    design_high = np.full_like(design_low, np.nan)
    for r, period in enumerate(periods):
        cases = results["return_period"].values == period
        index = results["contour_point"].values[cases].astype(np.int64)
        hs[r, index] = results["significant_height"].values[cases]
        tz[r, index] = results["zero_crossing_period"].values[cases]
        for m, model in enumerate(models):
            maxima = by_realization(load.sel(model=model, drop=True).isel(case=np.flatnonzero(cases)), index, points).values
            location[m, r], scale[m, r] = gumbel_fit(maxima)
            if n_bootstrap:
                boot_location, boot_scale = bootstrap_fits(maxima, location[m, r], scale[m, r], n_bootstrap, [[seed, r, k] for k in range(points)])
                boot_fractile = state_location(boot_location, boot_scale, power) - boot_scale * np.log(-np.log(fractile))
                boot_design = np.nanmax(np.where(np.isfinite(boot_fractile), boot_fractile, -np.inf), axis=1)
                boot_design = boot_design[np.isfinite(boot_design)]
                if boot_design.size:
                    design_low[m, r], design_high[m, r] = np.quantile(boot_design, [(1 - confidence) / 2, (1 + confidence) / 2])
    fractile_load = state_location(location, scale, power) - scale * np.log(-np.log(fractile))
    design = np.nanmax(np.where(np.isfinite(fractile_load), fractile_load, -np.inf), axis=2)
    design = np.where(np.isfinite(design), design, np.nan)
    ds = xr.Dataset(
        {
            "significant_height": (("return_period", "contour_point"), hs),
            "zero_crossing_period": (("return_period", "contour_point"), tz),
            "short_term_location": (("model", "return_period", "contour_point"), location),
            "short_term_scale": (("model", "return_period", "contour_point"), scale),
            "fractile_load": (("model", "return_period", "contour_point"), fractile_load),
            "design_load": (("model", "return_period"), design),
            "design_load_low": (("model", "return_period"), design_low),
            "design_load_high": (("model", "return_period"), design_high),
        },
        coords={"model": models, "return_period": periods, "contour_point": np.arange(points)},
    )
    ds.attrs.update(provenance("Contour-method design load of the tether-top connection", command_line("tlp_ti.reliability.long_term.contour_analysis"), results.attrs.get("history")))
    ds.attrs.update(
        {
            "method": "contour",
            "fractile": fractile,
            "state_duration_hours": float(state_duration),
            "simulated_window_s": window,
            "n_bootstrap": n_bootstrap,
            "confidence": confidence,
        }
    )
    return with_attributes(ds)


def matching_fractile(contour: xr.Dataset, long_term: xr.Dataset) -> xr.DataArray:
    """Per model and return period, the fractile of the state maximum at which the contour
    method's design value equals the long-term N-year load: the design value at fractile p is
    ``max_k q_k(p)`` over the contour points, which stays below x exactly while p stays below
    ``min_k G_k(x)`` (G_k the state-maximum law at point k), so the matching fractile is
    ``min_k G_k(x_LT)``. Published comparisons state the contour method this way: a fractile
    above the one used means the contour design was unconservative."""
    power = float(contour.attrs["state_duration_hours"]) * 3600.0 / float(contour.attrs["simulated_window_s"])
    periods = [p for p in contour["return_period"].values if p in long_term["return_period"].values]
    values = np.full((contour.sizes["model"], len(periods)), np.nan)
    for m, model in enumerate(contour["model"].values):
        for r, period in enumerate(periods):
            x = float(long_term["n_year_load"].sel(model=model, return_period=period))
            location = contour["short_term_location"].sel(model=model, return_period=period).values
            scale = contour["short_term_scale"].sel(model=model, return_period=period).values
            z = (x - state_location(location, scale, power)) / scale
            cdf = np.exp(-np.exp(-z[np.isfinite(z)]))
            if cdf.size and math.isfinite(x):
                values[m, r] = float(cdf.min())
    coords = {"model": contour["model"], "return_period": contour["return_period"].sel(return_period=periods)}
    return xr.DataArray(values, dims=("model", "return_period"), coords=coords, name="matching_fractile", attrs=attributes("matching_fractile"))


def contour_record_interval(contour: xr.Dataset, long_term: xr.Dataset, record_models, method: str = "iform", steepness_limit="dnv", gamma=None) -> xr.Dataset:
    """The contour method's design value over the record bootstrap: each refit's contour
    (truncated at the steepness limit) and its design points, the state-maximum law at each point
    interpolated from the long-term bins' Gumbel fits (linear over the simulated bins' (Hs, Tz),
    the nearest bin outside them), the largest fractile load over the points. The surrogate's
    relative spread is applied to the simulated design value (refit k gives ``design_load x
    D_k / D_own``, D the surrogate's design value, D_own at the contour's own points), so that the
    interpolation's bias cancels. Returns, per model and return period, ``design_load_joint_low``
    / ``_high`` (the contour's ``confidence``) and ``design_load_surrogate`` (D_own: how far the
    interpolated law is from the simulated one)."""
    import scipy.interpolate

    from .site import contour as site_contour
    from .site import design_points
    from .steepness import parse_steepness_limit, truncate_contour

    limit = parse_steepness_limit(steepness_limit, "steepness_limit")
    power = float(contour.attrs["state_duration_hours"]) * 3600.0 / float(long_term.attrs["simulated_window_s"])
    fractile = float(contour.attrs["fractile"])
    confidence = float(contour.attrs.get("confidence", 0.9))
    points = contour.sizes["contour_point"]
    simulated = long_term["bin_seeds"].values > 0
    where = np.column_stack([long_term["bin_significant_height"].values, long_term["bin_zero_crossing_period"].values])[simulated]
    models = list(contour["model"].values)
    periods = contour["return_period"].values
    low, high, surrogate = (np.full((len(models), periods.size), np.nan) for _ in range(3))
    chosen = {period: [design_points(truncate_contour(site_contour(model, period, method), limit, gamma), points) for model in record_models] for period in periods}
    for m, model in enumerate(models):
        location = long_term["short_term_location"].sel(model=model).values[simulated]
        scale = long_term["short_term_scale"].sel(model=model).values[simulated]
        finite = np.isfinite(location) & np.isfinite(scale)
        values = np.column_stack([location[finite], scale[finite]])
        linear = scipy.interpolate.LinearNDInterpolator(where[finite], values)
        nearest = scipy.interpolate.NearestNDInterpolator(where[finite], values)

        def design(at):
            law = linear(at)
            missing = ~np.isfinite(law).all(axis=1)
            law[missing] = nearest(at[missing])
            loads = state_location(law[:, 0], law[:, 1], power) - law[:, 1] * np.log(-np.log(fractile))
            return float(np.nanmax(loads))

        for r, period in enumerate(periods):
            own = np.column_stack([contour["significant_height"].sel(return_period=period).values, contour["zero_crossing_period"].sel(return_period=period).values])
            surrogate[m, r] = design(own)
            simulated_design = float(contour["design_load"].sel(model=model, return_period=period))
            draws = np.array([design(at) for at in chosen[period]]) * simulated_design / surrogate[m, r]
            draws = draws[np.isfinite(draws)]
            if draws.size:
                low[m, r], high[m, r] = np.quantile(draws, [(1 - confidence) / 2, (1 + confidence) / 2])
    ds = xr.Dataset(
        {
            "design_load_joint_low": (("model", "return_period"), low),
            "design_load_joint_high": (("model", "return_period"), high),
            "design_load_surrogate": (("model", "return_period"), surrogate),
        },
        coords={"model": contour["model"], "return_period": contour["return_period"]},
    )
    ds.attrs["record_refits"] = len(record_models)
    return with_attributes(ds)


def failure_probability(
    long_term: xr.Dataset, capacity_median=None, capacity_mean=None, capacity_cov=0.1, points: int = 2001
) -> xr.Dataset:
    """Annual probability of failure and reliability index per model for a lognormal capacity
    (give its median or its mean, and its coefficient of variation), with their interval over
    the bootstrap fits of :func:`long_term_analysis` (the seeds' sampling uncertainty)."""
    capacity_cov = check_number("capacity_cov", capacity_cov, gt=0, le=3)
    sigma = math.sqrt(math.log1p(capacity_cov**2))
    if (capacity_median is None) == (capacity_mean is None):
        raise SiteError("capacity", (capacity_median, capacity_mean), "given as a median or as a mean, one of them")
    if capacity_mean is not None:
        capacity_median = check_number("capacity_mean", capacity_mean, unit="N", gt=0) / math.exp(0.5 * sigma**2)
    median = check_number("capacity_median", capacity_median, unit="N", gt=0)
    states_per_year = HOURS_PER_YEAR / float(long_term.attrs["state_duration_hours"])
    power = float(long_term.attrs["window_to_state_power"])
    confidence = float(long_term.attrs["confidence"])
    u = np.linspace(-8.0, 8.0, points)
    capacities = median * np.exp(sigma * u)
    weights = scipy.stats.norm.pdf(u)
    weights /= weights.sum()
    probability = long_term["bin_probability"].values * (long_term["bin_seeds"].values > 0)

    def annual_failure(location, scale):
        return float((weights * annual(exceedance(capacities, probability, location, scale, power), states_per_year)).sum())

    def index(pf):
        return float(-scipy.stats.norm.ppf(pf)) if 0 < pf < 1 else math.nan

    result = {name: [] for name in ("pf", "pf_low", "pf_high", "beta", "beta_low", "beta_high")}
    for model in long_term["model"].values:
        pf = annual_failure(long_term["short_term_location"].sel(model=model).values, long_term["short_term_scale"].sel(model=model).values)
        draws = np.array(
            [
                annual_failure(location, scale)
                for location, scale in zip(
                    long_term["bootstrap_location"].sel(model=model).values, long_term["bootstrap_scale"].sel(model=model).values
                )
            ]
        )
        low, high = np.quantile(draws, [(1 - confidence) / 2, (1 + confidence) / 2]) if draws.size else (math.nan, math.nan)
        result["pf"].append(pf)
        result["pf_low"].append(float(low))
        result["pf_high"].append(float(high))
        result["beta"].append(index(pf))
        result["beta_low"].append(index(high))
        result["beta_high"].append(index(low))
    ds = xr.Dataset(
        {
            "annual_failure_probability": ("model", result["pf"]),
            "annual_failure_probability_low": ("model", result["pf_low"]),
            "annual_failure_probability_high": ("model", result["pf_high"]),
            "reliability_index": ("model", result["beta"]),
            "reliability_index_low": ("model", result["beta_low"]),
            "reliability_index_high": ("model", result["beta_high"]),
        },
        coords={"model": long_term["model"].values},
    )
    ds.attrs.update(provenance("Annual reliability of the tether-top connection", command_line("tlp_ti.reliability.long_term.failure_probability"), long_term.attrs.get("history")))
    ds.attrs.update({"capacity_median": median, "capacity_cov": capacity_cov, "capacity_distribution": "lognormal", "confidence": confidence})
    return with_attributes(ds)


# Cases ------------------------------------------------------------------------------------
# The wave table's time step relative to the peak period: 0.5 s at Tp = 14 s, where the table's
# interpolation error was measured (5e-4 of the Morison force's standard deviation), and the same
# number of grid points per peak period in shorter seas.
GRID_STEPS_PER_PEAK_PERIOD = 28.0


# The record a random sea's mean drift is summed over where the run's length is not given.
DRIFT_RECORD = 3600.0


def static_offset(case, duration=None) -> float:
    """The platform's static offset (m): the steady forces over the tethers' straight stiffness
    nT/L. Random-sea runs start there, so that the spin-up need not wait for the platform's slow
    transient from zero offset to die out.

    The steady forces: the current's drag on the hull (``case.current_speed``, the wind-driven
    current included), the steady wind's drag ``0.5 rho_air Cs A V(z)^2`` at the exposed area's
    centre (none without wind; the gusts' variance is left out: at the NPD spectrum's turbulence
    it adds about 1 % of that drag), and with ``platform.drift`` the mean wave drift: a regular
    wave's ``a^2 D(w)``, a random sea's ``sum a_j^2 D(w_j)`` over the components of its synthesis
    for a run of ``duration`` s (DRIFT_RECORD where None). That sum rather than the spectral
    integral ``2 int S D dw``: it is the constant the kernels add (``"mean"``) and the mean of
    Newman's series (``"newman"``), and with random amplitudes it is the realization's own, so the
    run starts at its own equilibrium."""
    from ..engine.batch import wind_element

    rho = case.sea.water_density
    force = sum(0.5 * rho * e.drag_coefficient * e.area * float(case.current_speed(e.depth)) ** 2 for e in case.platform.elements)
    wind = wind_element(case)
    if wind is not None:
        drag, speed = wind
        force = force + drag * speed**2
    if case.platform.drift != "none":
        from ..physics import drift

        sea, table = case.sea, case.platform.drift_table
        if sea.is_random:
            force = force + drift.mean_drift(sea.synthesis(DRIFT_RECORD if duration is None else float(duration)), table)
        else:
            force = force + float(drift.regular_mean_drift(sea.amplitude, sea.angular_frequency, table))
    return force / case.tether.straight_stiffness()


def current_offset(case) -> float:
    """The platform's static offset, :func:`static_offset` (under its first name, from when the
    current was the only steady force)."""
    return static_offset(case)


def site_state_case(base, values: dict):
    """``base`` with a site's sea state: the steepness limit the states were placed with decides
    which exist ("none": every state of the fitted model), so a state beyond breaking runs, marked
    (``sea.breaking`` "flag", the results' ``sea_beyond_breaking``), rather than being refused."""
    try:
        return base.with_values(values)
    except BreakingError:
        return base.with_values({**values, "sea.breaking": "flag"})


def sea_state_cases(
    base, significant_height, zero_crossing_period, seeds: int, sea_seed: int = 0, gamma=None, points=None, stride=None, skip: int = 0,
    wind_speed=None, wind_spectrum=None, duration=None,
):
    """JONSWAP cases of ``base`` for each (Hs, Tz) point, seeds ``skip..seeds-1`` of each.

    Point p's seed r is the sea realization ``p * stride + r`` of ``sea_seed`` (``stride``
    defaults to ``seeds``; ``points`` numbers the points, by default 0, 1, ...), so the points'
    seas are independent and a point given more seeds later keeps the ones it had. Each case
    starts at its static offset (:func:`static_offset`, a random sea's mean drift over a run of
    ``duration`` s); the wave grid step keeps 28 steps per peak period (0.5 s at most).

    ``wind_speed``: per point, the 1-hour mean wind at 10 m (``wind.speed``; None keeps the
    base's wind), with ``wind_spectrum`` (None: the base's ``wind.spectrum``). The gusts' stream
    is the base's ``wind.seed`` beside the sea's seed and realization, so each case's gusts are
    its own.

    Returns the cases and their per-case coordinates: ``point``, ``significant_height``,
    ``zero_crossing_period`` and ``peak_period`` (from Tz for the gamma used), and ``wind_speed``
    where the points have one."""
    seeds = check_integer("seeds", seeds, ge=1, le=100000)
    skip = check_integer("skip", skip, ge=0, le=seeds - 1)
    stride = seeds if stride is None else check_integer("stride", stride, ge=seeds)
    heights = np.atleast_1d(np.asarray(significant_height, dtype=float))
    periods = np.atleast_1d(np.asarray(zero_crossing_period, dtype=float))
    points = np.arange(heights.size) if points is None else np.asarray(points, dtype=np.int64)
    speeds = None if wind_speed is None else np.broadcast_to(np.atleast_1d(np.asarray(wind_speed, dtype=float)), heights.shape)
    wind_values = {} if wind_spectrum is None else {"wind.spectrum": str(wind_spectrum)}
    # Without drift the static offset depends on the wind alone, not on the sea.
    by_wind = {}
    if speeds is None and base.platform.drift == "none" and not wind_values:
        by_wind[base.wind.speed] = static_offset(base)
    cases, point, peaks = [], [], []
    for index, (number, height, period) in enumerate(zip(points, heights, periods)):
        peak, resolved = peak_period(height, period, gamma)
        step = min(0.5, peak / GRID_STEPS_PER_PEAK_PERIOD)
        wind = dict(wind_values) if speeds is None else {"wind.speed": float(speeds[index]), **wind_values}
        for realization in range(skip, seeds):
            values = {
                "sea.spectrum": "jonswap",
                "sea.significant_height": float(height),
                "sea.peak_period": float(peak),
                "sea.gamma": float(resolved),
                "sea.seed": int(sea_seed),
                "sea.realization": int(number * stride + realization),
                "sea.wave_grid_step": float(step),
                **wind,
            }
            case = site_state_case(base, values)
            offset = by_wind.get(case.wind.speed) if case.platform.drift == "none" else None
            if offset is None:
                offset = static_offset(case, duration)
                if case.platform.drift == "none":
                    by_wind[case.wind.speed] = offset
            cases.append(case.with_values({"initial.surge": offset}))
            point.append(number)
            peaks.append(peak)
    point = np.array(point, dtype=np.int64)
    position = {int(p): i for i, p in enumerate(points)}
    rows = np.array([position[int(p)] for p in point], dtype=np.int64)
    coordinates = {
        "point": point,
        "significant_height": heights[rows] if rows.size else np.zeros(0),
        "zero_crossing_period": periods[rows] if rows.size else np.zeros(0),
        "peak_period": np.array(peaks),
    }
    if speeds is not None:
        coordinates["wind_speed"] = speeds[rows] if rows.size else np.zeros(0)
    return cases, coordinates


def simulate_sea_states(cases, coordinates, window=3600.0, spinup=600.0, models=("curved", "straight"), **options) -> xr.Dataset:
    """Statistics-mode runs of ``spinup + window`` seconds, the per-case coordinates attached and
    ``simulated_window`` recorded (the analysed duration after the spin-up). ``options`` go to
    :func:`tlp_ti.simulate`, ``progress`` among them (None, False, True or a function of the
    fraction done)."""
    from ..simulation import simulate

    window = check_number("window", window, unit="s", gt=0, le=1e6)
    spinup = check_number("spinup", spinup, unit="s", ge=0, le=1e6)
    ds = simulate(cases, duration=spinup + window, models=models, history_interval=options.pop("history_interval", 0.5), history=False, spinup=spinup, **options)
    ds = ds.assign_coords({name: ("case", values, attributes(name)) for name, values in coordinates.items()})
    ds.attrs["simulated_window"] = window
    return ds


def _weighted_contributions(long_term: xr.Dataset, weights) -> list:
    """Per model, each bin's share of the longest return period's exceedance with the bins
    weighted by ``weights`` (another joint model's probabilities) instead of their own."""
    power = float(long_term.attrs["window_to_state_power"])
    target = float(np.atleast_1d(long_term["n_year_load"].attrs["exceedance_probability_per_state"])[-1])
    weights = np.asarray(weights, dtype=float) * (long_term["bin_seeds"].values > 0)
    rows = []
    for model in long_term["model"].values:
        location = long_term["short_term_location"].sel(model=model).values
        scale = long_term["short_term_scale"].sel(model=model).values
        value = n_year_value(weights, location, scale, target, power)
        if math.isfinite(value):
            part = weights * survival(value, location, scale, power)
            rows.append(part / part.sum())
    return rows


def important_bins(long_term: xr.Dataset, share: float = 0.99, weight_sets=()) -> np.ndarray:
    """Bins that together make ``share`` of the exceedance of the longest return period's load,
    for any model (the bins ranked by their share, largest first), and their neighbours in Hs
    and Tz: a pilot of a few seeds can miss a bin whose seeds happened to agree (a small fitted
    scale, a tail too light), but not its whole neighbourhood (in V too, for bins with wind).
    ``weight_sets``: other weights
    of the same bins (refits of the joint model, another model) whose important bins count too."""
    contribution = list(long_term["exceedance_contribution"].isel(return_period=-1).values)
    contribution += [row for weights in weight_sets for row in _weighted_contributions(long_term, weights)]
    chosen = set()
    for row in contribution:
        if not np.isfinite(row).any():
            continue
        order = np.argsort(-np.nan_to_num(row, nan=0.0), kind="stable")
        cumulative = np.cumsum(np.nan_to_num(row[order], nan=0.0))
        chosen.update(order[: int(np.searchsorted(cumulative, share)) + 1].tolist())
    hs = long_term["bin_significant_height"].values
    tz = long_term["bin_zero_crossing_period"].values
    simulated = long_term["bin_seeds"].values > 0
    steps = [np.min(np.diff(np.unique(v))) if np.unique(v).size > 1 else np.inf for v in (hs, tz)]
    core = np.array(sorted(chosen), dtype=np.int64)
    near = np.zeros(hs.size, dtype=bool)
    speed = long_term["bin_wind_speed"].values if "bin_wind_speed" in long_term else None
    if speed is not None:
        unique = np.unique(speed)
        steps.append(np.min(np.diff(unique)) if unique.size > 1 else np.inf)
    for b in core:
        close = (np.abs(hs - hs[b]) <= 1.01 * steps[0]) & (np.abs(tz - tz[b]) <= 1.01 * steps[1])
        if speed is not None:
            close &= np.abs(speed - speed[b]) <= 1.01 * steps[2]
        near |= close
    return np.flatnonzero(near & simulated)


def lower_rows_bound(analysis: xr.Dataset, bins: SeaStateBins, simulated: np.ndarray, weight_sets=(), threshold: float | None = None) -> float:
    """An upper bound on the exceedance probability per state, at each model's N-year load
    (longest return period), that the bins not yet simulated can add, all of them below the
    lowest simulated Hs row: if the largest load of a sea state does not decrease with Hs at a
    given Tz, a lower bin exceeds that load no more often than the simulated bin above it at
    its Tz, or, where the row has no bin at that Tz, than the row's most exceeded bin. Bins with
    wind: at a given Tz and V, the bin above at its (Tz, V), else the row's most exceeded. Largest
    over the models, and over ``weight_sets`` (other weights of the same bins, each at its own
    N-year load). With a ``threshold``, the weight sets are looked at only if the bins' own
    weights keep the bound at or below it (otherwise it is above the threshold already)."""
    remaining = ~simulated
    if not remaining.any():
        return 0.0
    lowest = bins.significant_height[simulated].min()
    row = simulated & (bins.significant_height == lowest)
    power = float(analysis.attrs["window_to_state_power"])
    target = float(np.atleast_1d(analysis["n_year_load"].attrs["exceedance_probability_per_state"])[-1])

    def one(weights, location, scale, value=None):
        weights = np.asarray(weights, dtype=float)
        if value is None:
            value = n_year_value(weights * simulated, location, scale, target, power)
        if not math.isfinite(value):
            return math.inf
        exceeded = survival(value, location[row], scale[row], power)
        worst = float(exceeded.max())
        if bins.wind_speed is None:
            by_period = dict(zip(bins.zero_crossing_period[row], exceeded))
            above = np.array([by_period.get(t, worst) for t in bins.zero_crossing_period[remaining]])
        else:
            by_state = dict(zip(zip(bins.zero_crossing_period[row], bins.wind_speed[row]), exceeded))
            above = np.array([by_state.get(key, worst) for key in zip(bins.zero_crossing_period[remaining], bins.wind_speed[remaining])])
        return float((weights[remaining] * above).sum())

    fits = [(analysis["short_term_location"].sel(model=m).values, analysis["short_term_scale"].sel(model=m).values) for m in analysis["model"].values]
    own = [float(analysis["n_year_load"].sel(model=m).isel(return_period=-1)) for m in analysis["model"].values]
    bound = max(one(bins.probability, location, scale, value) for (location, scale), value in zip(fits, own))
    if threshold is not None and bound > threshold:
        return bound
    for weights in weight_sets:
        for location, scale in fits:
            bound = max(bound, one(weights, location, scale))
            if threshold is not None and bound > threshold:
                return bound
    return bound


# The refits whose bins get the full seeds: the central share of them by their N-year Hs, a margin
# beyond the 90 % intervals reported.
CENTRAL_REFITS = 0.95


def n_year_heights(models, alpha: float) -> np.ndarray:
    """Each joint model's Hs exceeded with probability ``alpha`` per sea state."""
    return np.array([float(model.height_quantile(1.0 - alpha)[0]) for model in models])


def _central_refits(models, outside, target) -> np.ndarray:
    """Indices of the refits whose N-year Hs lies in the central ``CENTRAL_REFITS`` of all
    refits', among those the grid reaches."""
    heights = n_year_heights(models, target)
    low, high = np.quantile(heights, [(1 - CENTRAL_REFITS) / 2, (1 + CENTRAL_REFITS) / 2])
    return np.flatnonzero((heights >= low) & (heights <= high) & (np.asarray(outside) < target))


def refit_weights(bins: SeaStateBins, models):
    """(model, bin) probabilities of the same bins under each model, and (model,) the
    probability each puts outside them: beyond the grid in Hs or Tz, or in cells that are not
    bins (what the steepness limit cuts is not outside: it cannot occur); (None, None) without
    models."""
    models = list(models)
    if not models:
        return None, None
    pairs = [reweighted_bins(bins, model) for model in models]
    outside = [left["outside_bins"] + left["height_beyond_grid"] + left["period_beyond_grid"] + left.get("wind_beyond_grid", 0.0) for _, left in pairs]
    return np.array([p for p, _ in pairs]), np.array(outside)


def _as_bins(ds: xr.Dataset) -> xr.Dataset:
    ds = ds.rename({"point": "bin"})
    ds["bin"].attrs = attributes("bin")
    return ds


def run_long_term(
    base,
    bins: SeaStateBins,
    seeds: int = 10,
    pilot_seeds: int = 3,
    share: float = 0.99,
    window: float = 3600.0,
    spinup: float = 600.0,
    return_periods=(1.0, 100.0),
    models=("curved", "straight"),
    n_bootstrap: int = 200,
    sea_seed: int = 0,
    rows_per_step: int = 4,
    relative_bound: float = 0.01,
    progress=None,
    record_models=(),
    joint_models=None,
    record_weights=None,
    wind_spectrum=None,
):
    """The full long-term analysis of ``base`` over ``bins``, spending cases where they matter.

    Bins with wind (:func:`discretise` of a model of V, Hs and Tz): each bin's cases get its V
    as ``wind.speed``, with ``wind_spectrum`` as ``wind.spectrum`` (None: the base's; "npd" or
    "api" for gusts, "none" for a steady wind), and start at their static offset under current,
    wind and drift. A pilot step takes whole Hs rows, every V bin of them; the stopping bound
    assumes the largest load does not decrease with Hs at a given Tz and V.

    ``record_models``: joint models refitted to block-bootstrap resamples of the record
    (:func:`record_bootstrap.bootstrap_joint_models`), and ``joint_models`` (name -> fitted
    model): other joint models, each re-weighting the same bins (make ``bins`` with
    ``discretise(..., cover=[*record_models, *joint_models.values()])`` so that the grid reaches
    where each of them decides the N-year load). The pilot's stopping rule and the choice of
    bins for the full seeds count these weightings (the refits inside the central 95 % by their
    N-year Hs, which decide the 90 % intervals), so a refit whose tail reaches further gets its
    bins simulated too. ``record_weights``: the refits' weights of these bins,
    ``refit_weights(bins, record_models)``, when several runs over the same bins share them.

    Pilot: ``pilot_seeds`` random seas per bin, row by row of Hs from the top down
    (``rows_per_step`` rows at a time), until the bins below can add at most ``relative_bound``
    of the longest return period's exceedance (:func:`lower_rows_bound`; it assumes the largest
    load does not decrease with Hs at a given Tz) -- those bins are skipped and the bound is
    recorded. Then ``seeds`` seas in the bins that carry ``share`` of that exceedance (the rest
    keep their pilot seeds: together they carry at most ``1 - share`` of it). Returns (the
    per-case results, the long-term Dataset).

    ``progress``: True, a tqdm bar of the cases (bins x seeds) with the time left, moving as the
    time steps advance; a function, called with the fraction done (never decreasing: the count
    starts from every bin at ``seeds`` seeds and drops to what is needed once the pilot stops);
    False or None, nothing. Each step (pilot rows, stopping, full seeds, the analysis) is logged on
    ``tlp_ti.reliability.long_term``."""
    from ..dataset import concatenate_cases
    from ..simulation import Progress, check_progress

    seeds = check_integer("seeds", seeds, ge=3, le=100000)
    pilot_seeds = check_integer("pilot_seeds", pilot_seeds, ge=3, le=seeds)
    share = check_number("share", share, gt=0, le=1)
    rows_per_step = check_integer("rows_per_step", rows_per_step, ge=1, le=10000)
    relative_bound = check_number("relative_bound", relative_bound, gt=0, le=1)
    check_progress(progress)
    heights, periods = bins.significant_height, bins.zero_crossing_period
    target = exceedance_probability(float(np.max(return_periods)), bins.state_duration)
    joint_models = dict(joint_models or {})
    record_probabilities, record_outside = record_weights if record_weights is not None else refit_weights(bins, record_models)
    alternative_probabilities = {name: reweighted_bins(bins, model)[0] for name, model in joint_models.items()}
    # A refit whose tail reaches beyond the grid by the N-year exceedance itself is +inf in the
    # intervals whatever is simulated: it takes no part in choosing bins.
    reachable = [] if record_probabilities is None else [p for p, out in zip(record_probabilities, record_outside) if out < target]
    weight_sets = [*reachable, *alternative_probabilities.values()]
    # Full seeds go to the bins that the refits inside the intervals need: a refit beyond the
    # interval's quantiles decides nothing but its own rank, which its pilot seeds settle.
    central = [] if record_probabilities is None else [record_probabilities[k] for k in _central_refits(record_models, record_outside, target)]
    seed_sets = [*central, *alternative_probabilities.values()]
    rows = np.unique(heights)[::-1]
    simulated = np.zeros(bins.n_bins, dtype=bool)
    parts, bound = [], math.inf

    def wind_of(chosen):
        wind = {"duration": float(window) + float(spinup)}
        if wind_spectrum is not None:
            wind["wind_spectrum"] = wind_spectrum
        if bins.wind_speed is not None:
            wind["wind_speed"] = bins.wind_speed[chosen]
        return wind

    log.info(
        "long-term analysis: %d bins in %d rows of Hs, pilot of %d seas per bin, %d rows at a time, then %d seas where %.3g of the exceedance is",
        bins.n_bins, rows.size, pilot_seeds, rows_per_step, seeds, share,
    )
    tracker = Progress(progress, bins.n_bins * seeds, desc="long-term pilot", unit="case")
    done = 0
    try:
        for first in range(0, rows.size, rows_per_step):
            step_rows = rows[first : first + rows_per_step]
            chosen = np.flatnonzero(np.isin(heights, step_rows))
            cases, coordinates = sea_state_cases(base, heights[chosen], periods[chosen], pilot_seeds, sea_seed, points=chosen, stride=seeds, **wind_of(chosen))
            log.info(
                "long-term pilot: Hs rows %g to %g m (%d of %d rows), %d bins x %d seas = %d cases",
                step_rows[0], step_rows[-1], first + step_rows.size, rows.size, chosen.size, pilot_seeds, len(cases),
            )
            parts.append(_as_bins(simulate_sea_states(cases, coordinates, window, spinup, models, progress=tracker.part(done, len(cases)))))
            done += len(cases)
            tracker.advance_to(done)
            simulated[chosen] = True
            results = parts[0] if len(parts) == 1 else concatenate_cases(parts)
            analysis = long_term_analysis(results, bins, return_periods, n_bootstrap=0)
            bound = lower_rows_bound(analysis, bins, simulated, weight_sets, threshold=relative_bound * target)
            log.debug("long-term pilot: the rows below Hs %g m can add at most %.3g of the exceedance", step_rows[-1], bound / target)
            if bound <= relative_bound * target:
                if first + step_rows.size < rows.size:
                    log.info(
                        "long-term pilot stopped: the %d row(s) below Hs %g m add at most %.3g of the %g-year exceedance (allowed %.3g), not simulated",
                        rows.size - first - step_rows.size, step_rows[-1], bound / target, float(np.max(return_periods)), relative_bound,
                    )
                break
        extra = 0
        if seeds > pilot_seeds:
            chosen = important_bins(analysis, share, seed_sets)
            extra = chosen.size * (seeds - pilot_seeds)
        tracker.shrink_total(done + extra)
        if seeds > pilot_seeds:
            cases, coordinates = sea_state_cases(base, heights[chosen], periods[chosen], seeds, sea_seed, points=chosen, skip=pilot_seeds, **wind_of(chosen))
            log.info("long-term full seeds: %d bins x %d more seas = %d cases", chosen.size, seeds - pilot_seeds, len(cases))
            tracker.describe("long-term seeds")
            parts.append(_as_bins(simulate_sea_states(cases, coordinates, window, spinup, models, progress=tracker.part(done, len(cases)))))
        tracker.finish()
    finally:
        tracker.close()
    results = parts[0] if len(parts) == 1 else concatenate_cases(parts)
    order = np.lexsort((results["sea_realization"].values, results["bin"].values))
    results = results.isel(case=order).assign_coords(case=("case", np.arange(results.sizes["case"]), attributes("case")))
    log.info(
        "long-term analysis of %d cases: Gumbel fits per bin, %d bootstrap resamples%s",
        results.sizes["case"], n_bootstrap, "" if record_probabilities is None else f", {len(record_probabilities)} record refits",
    )
    analysis = long_term_analysis(
        results,
        bins,
        return_periods,
        n_bootstrap=n_bootstrap,
        record_probabilities=record_probabilities,
        joint_model_probabilities=alternative_probabilities or None,
        record_left_out=record_outside,
    )
    bound = lower_rows_bound(analysis, bins, simulated, weight_sets)
    if record_probabilities is not None:
        analysis.attrs["record_refits_left_out_relative_median"] = float(np.median(record_outside) / target)
        analysis.attrs["record_refits_left_out_relative_largest"] = float(record_outside.max() / target)
        analysis.attrs["record_refits_beyond_the_grid"] = int((record_outside >= target).sum())
    analysis.attrs.update(
        {
            "pilot_seeds": pilot_seeds,
            "seeds": seeds,
            "share": share,
            "skipped_rows_below_hs": float(heights[simulated].min()),
            "skipped_rows_exceedance_bound": bound,
            "skipped_rows_relative_bound": bound / target,
            "skipped_rows_assumption": "the largest load in a sea state does not decrease with Hs at a given Tz"
            + (" and wind speed" if bins.wind_speed is not None else ""),
        }
    )
    if bins.wind_speed is not None:
        analysis.attrs["wind_spectrum"] = str(wind_spectrum if wind_spectrum is not None else base.wind.spectrum)
    return results, analysis


def run_contour(
    base,
    joint: JointModel,
    return_periods=(100.0,),
    points: int = 6,
    seeds: int = 10,
    fractile: float = 0.9,
    method: str = "iform",
    window: float = 3600.0,
    spinup: float = 600.0,
    models=("curved", "straight"),
    sea_seed: int = 1,
    progress=None,
    steepness_limit="dnv",
    gamma=None,
    n_bootstrap: int = 200,
    wind_spectrum=None,
):
    """The contour method: ``points`` design sea states on each return period's contour (where
    Hs is highest, :func:`site.design_points`), ``seeds`` random seas each. The contour is
    truncated at the steepness limit first (:func:`steepness.truncate_contour`; "none" keeps
    virocon's contour whole). Returns (the per-case results, the contour Dataset of
    :func:`contour_analysis`, with the design value's interval over the seeds). ``progress``:
    None, False, True (a bar of the cases) or a function of the fraction done, as
    :func:`run_long_term` takes it.

    A joint model of wind and waves: the points are taken along its (V, Hs) contour where Hs is
    highest, each with Tz the median of Tz given its Hs (the contour's own rule) and on the
    steepness limit where that is steeper; the cases get the point's V as ``wind.speed`` (with
    ``wind_spectrum``, None: the base's), and the Dataset its ``wind_speed`` per point."""
    from ..dataset import concatenate_cases
    from ..simulation import Progress, check_progress
    from .site import contour, design_points
    from .steepness import DNV_LIMIT, parse_steepness_limit, truncate_contour

    limit = parse_steepness_limit(steepness_limit, "steepness_limit")
    check_progress(progress)
    parts, truncated_share = [], []
    periods = np.atleast_1d(np.asarray(return_periods, dtype=float))
    wind = _is_wind_model(joint)
    speeds = np.full((periods.size, points), np.nan)
    with Progress(progress, periods.size * points * seeds, desc="contour", unit="case") as tracker:
        for index, period in enumerate(periods):
            fitted = contour(joint, period, method)
            options = {"duration": float(window) + float(spinup)}
            if wind:
                fitted = np.asarray(fitted, dtype=float)
                truncated_share.append(float((limit or DNV_LIMIT).exceeded(fitted[:, 1], fitted[:, 2], gamma).mean()))
                chosen, speeds[index] = _wind_design_points(joint, fitted, points, limit, gamma)
                options.update({"wind_speed": speeds[index]} | ({} if wind_spectrum is None else {"wind_spectrum": wind_spectrum}))
            else:
                truncated_share.append(float((limit or DNV_LIMIT).exceeded(fitted[:, 0], fitted[:, 1], gamma).mean()))
                chosen = design_points(truncate_contour(fitted, limit, gamma), points)
            cases, coordinates = sea_state_cases(base, chosen[:, 0], chosen[:, 1], seeds, sea_seed, stride=seeds, points=index * points + np.arange(points), **options)
            log.info("contour method: %g-year %s contour, %d design points x %d seas = %d cases", period, method, len(chosen), seeds, len(cases))
            done = tracker.done
            ds = simulate_sea_states(cases, coordinates, window, spinup, models, progress=tracker.part(done, len(cases)))
            tracker.advance_to(done + len(cases))
            ds = ds.assign_coords(
                contour_point=("case", ds["point"].values - index * points, attributes("contour_point")),
                return_period=("case", np.full(ds.sizes["case"], period), attributes("return_period")),
            )
            parts.append(ds.drop_vars("point"))
        tracker.finish()
    results = parts[0] if len(parts) == 1 else concatenate_cases(parts)
    analysis = contour_analysis(results, joint.state_duration, fractile, n_bootstrap=n_bootstrap)
    extent = record_extent(getattr(joint, "record", None))
    hs, tz = analysis["significant_height"].values, analysis["zero_crossing_period"].values
    analysis["contour_point_beyond_record_height"] = (("return_period", "contour_point"), extent.beyond_height(hs).astype(np.int8))
    analysis["contour_point_outside_record_hull"] = (("return_period", "contour_point"), extent.outside_hull(hs, tz).astype(np.int8))
    governing = np.nanargmax(np.where(np.isfinite(analysis["fractile_load"].values), analysis["fractile_load"].values, -np.inf), axis=2)
    analysis["design_point_beyond_record_height"] = (("model", "return_period"), np.take_along_axis(analysis["contour_point_beyond_record_height"].values[None], governing[..., None], axis=2)[..., 0])
    for name in ("contour_point_beyond_record_height", "contour_point_outside_record_hull", "design_point_beyond_record_height"):
        analysis[name].attrs = attributes(name)
    if wind:
        analysis["wind_speed"] = (("return_period", "contour_point"), speeds, attributes("wind_speed"))
        analysis.attrs["contour_period_rule"] = "Tz the median of Tz given Hs of the fitted model, on the steepness limit where that is steeper"
        analysis.attrs["wind_spectrum"] = str(wind_spectrum if wind_spectrum is not None else base.wind.spectrum)
    analysis.attrs.update(
        {
            "contour_method": method,
            "seeds": seeds,
            "steepness_limit": limit.name if limit is not None else "none",
            # The fitted contour's points beyond the limit (DNV's, when none is in force), per return period.
            "contour_share_beyond_steepness_limit": np.array(truncated_share),
            **extent.attrs(),
        }
    )
    return results, analysis


def _wind_design_points(joint, coordinates: np.ndarray, count: int, limit, gamma):
    """(count, 2) (Hs, Tz) and (count,) V of the design points of a wind model's contour (V, Hs,
    Tz): along its (V, Hs) curve where Hs is highest (:func:`site.design_points`), Tz the median
    of Tz given Hs, on the steepness limit where that median is steeper."""
    from .site import design_points

    chosen = design_points(np.column_stack([coordinates[:, 1], coordinates[:, 0]]), count)
    hs, speed = chosen[:, 0], chosen[:, 1]
    tz = joint.period_quantile(np.full(hs.size, 0.5), hs)
    if limit is not None:
        tz = np.where(limit.exceeded(hs, tz, gamma), limit.limiting_zero_crossing_period(hs, gamma), tz)
    return np.column_stack([hs, tz]), speed


SITE_METHODS = ("long-term", "contour", "both")


@dataclass
class SiteStates:
    """The sea states a site campaign simulates: the long-term bins and/or the contour points,
    each with its coordinates (``bin`` / ``contour_point`` are -1 where they do not apply)."""

    method: np.ndarray  # "long-term" or "contour" per state
    bin: np.ndarray
    contour_point: np.ndarray
    return_period: np.ndarray  # years, NaN for bins
    significant_height: np.ndarray
    zero_crossing_period: np.ndarray
    peak_period: np.ndarray
    gamma: np.ndarray
    probability: np.ndarray  # per sea state, NaN for contour points
    state_duration: float
    attrs: dict = field(default_factory=dict)
    # Per state, the bin's steepness and record flags (BIN_FLAGS; 0 for contour points).
    flags: dict = field(default_factory=dict)
    # Per state, the 1-hour mean wind speed at 10 m of a joint model of wind and waves (None:
    # a model of Hs and Tz, whose cases keep the campaign's wind).
    wind_speed: np.ndarray | None = None

    @property
    def n_states(self) -> int:
        return int(self.significant_height.size)

    def coordinates(self, states: np.ndarray) -> dict:
        """Per-case coordinates for cases of the given state numbers."""
        return {name: values[states] for name, values in self.flags.items()} | {
            "site_method": self.method[states],
            "bin": self.bin[states],
            "contour_point": self.contour_point[states],
            "return_period": self.return_period[states],
            "significant_height": self.significant_height[states],
            "zero_crossing_period": self.zero_crossing_period[states],
            "bin_probability": self.probability[states],
        }


def plan_site_states(
    joint: JointModel | None = None,
    bins: SeaStateBins | None = None,
    method: str = "long-term",
    return_periods=(100.0,),
    height_step=0.5,
    period_step=0.5,
    relative_left_out=0.01,
    contour_method: str = "iform",
    contour_points: int = 6,
    gamma=None,
    steepness_limit="dnv",
    steepness_handling: str = "move",
    cover=(),
    wind_step=2.0,
) -> SiteStates:
    """The sea states of a site campaign: the bins of the joint model (or the given ``bins`` of a
    scatter table) for the long-term analysis, the design points of each return period's contour
    (truncated at the steepness limit) for the contour method, or both. A joint model of wind and
    waves gives (V, Hs, Tz) bins, V in ``wind_step`` m/s, and design points along its (V, Hs)
    contour with the median Tz given Hs; each state then carries its wind speed."""
    from .site import contour, design_points
    from .steepness import parse_steepness_limit, truncate_contour

    limit = parse_steepness_limit(steepness_limit)

    check_choice("site.method", method, SITE_METHODS)
    periods = np.atleast_1d(np.asarray(return_periods, dtype=float))
    parts = []
    speeds = []
    attrs = {}
    wind = joint is not None and _is_wind_model(joint)
    if method in ("long-term", "both"):
        if bins is None:
            bins = discretise(
                joint, float(periods.max()), height_step, period_step, relative_left_out, steepness_limit=limit or "none", steepness_handling=steepness_handling, gamma=gamma, cover=cover,
                wind_step=wind_step,
            )
        n = bins.n_bins
        parts.append(("long-term", np.arange(n), np.full(n, -1), np.full(n, np.nan), bins.significant_height, bins.zero_crossing_period, bins.probability))
        speeds.append(bins.wind_speed if bins.has_wind else np.full(n, np.nan))
        attrs.update({f"left_out_{reason}": value for reason, value in bins.left_out.items()})
        attrs.update({key: value for key, value in bins.attrs.items() if value is not None})
    if method in ("contour", "both"):
        if joint is None:
            raise SiteError("site.method", method, "'long-term' for a scatter table (a contour needs a fitted joint model)")
        for period in periods:
            if wind:
                chosen, speed = _wind_design_points(joint, np.asarray(contour(joint, period, contour_method)), contour_points, limit, gamma)
            else:
                chosen = design_points(truncate_contour(contour(joint, period, contour_method), limit, gamma), contour_points)
                speed = np.full(chosen.shape[0], np.nan)
            k = chosen.shape[0]
            parts.append(("contour", np.full(k, -1), np.arange(k), np.full(k, period), chosen[:, 0], chosen[:, 1], np.full(k, np.nan)))
            speeds.append(speed)
        attrs["contour_method"] = contour_method
    if wind:
        attrs["site_joint_variables"] = " ".join(WIND_VARIABLES)
    method_column = np.concatenate([np.full(len(p[1]), p[0], dtype=object) for p in parts]).astype(str)
    columns = [np.concatenate([p[i] for p in parts]) for i in range(1, 7)]
    peaks = [peak_period(h, t, gamma) for h, t in zip(columns[3], columns[4])]
    state_duration = bins.state_duration if bins is not None else joint.state_duration
    flags = {}
    if bins is not None:
        contour_count = method_column.size - bins.n_bins
        for name, attribute in BIN_FLAGS.items():
            values = getattr(bins, attribute)
            flags[name] = np.concatenate([values, np.zeros(contour_count, dtype=values.dtype)]).astype(float if values.dtype.kind == "f" else np.int8)
        if bins.cell is not None:
            flags["bin_cell"] = np.concatenate([bins.cell, np.full(contour_count, -1)]).astype(np.int64)
            attrs.update(grid_attributes(bins))
    return SiteStates(
        method_column,
        columns[0].astype(np.int64),
        columns[1].astype(np.int64),
        columns[2].astype(float),
        columns[3].astype(float),
        columns[4].astype(float),
        np.array([p[0] for p in peaks]),
        np.array([p[1] for p in peaks]),
        columns[5].astype(float),
        state_duration,
        attrs,
        flags,
        np.concatenate(speeds).astype(float) if wind else None,
    )


# Case coordinate -> SeaStateBins attribute, for the bins' flags that travel with a campaign's cases.
BIN_FLAGS = {
    "bin_moved_probability": "moved_probability",
    "bin_beyond_steepness_limit": "beyond_steepness_limit",
    "bin_beyond_record_height": "beyond_record_height",
    "bin_outside_record_hull": "outside_record_hull",
}
# Attribute names of the grid a site campaign's bins were cut from (to re-weight them later).
GRID_ATTRIBUTES = ("bin_grid_height_edges", "bin_grid_period_edges", "bin_grid_sub_steps", "bin_grid_gamma")
# and, for bins of wind and waves, the wind speed's edges (m/s at 10 m)
WIND_GRID_ATTRIBUTE = "bin_grid_wind_edges"


def grid_attributes(bins: SeaStateBins) -> dict:
    """The grid of ``bins`` as attributes (none for a scatter table's bins)."""
    grid = bins.grid
    if grid is None:
        return {}
    attributes = {
        "bin_grid_height_edges": grid.height_edges,
        "bin_grid_period_edges": grid.period_edges,
        "bin_grid_sub_steps": grid.sub_steps,
        "bin_grid_gamma": math.nan if grid.gamma is None else grid.gamma,
    }
    if grid.wind_edges is not None:
        attributes[WIND_GRID_ATTRIBUTE] = grid.wind_edges
    return attributes


def _grid_from_attributes(attrs: dict):
    from .steepness import parse_steepness_limit

    if not all(name in attrs for name in GRID_ATTRIBUTES):
        return None
    limit = parse_steepness_limit(str(attrs.get("steepness_limit", "none")), "steepness_limit")
    gamma = float(attrs["bin_grid_gamma"])
    handling = str(attrs.get("steepness_handling", "move"))
    return BinGrid(
        np.asarray(attrs["bin_grid_height_edges"], dtype=float),
        np.asarray(attrs["bin_grid_period_edges"], dtype=float),
        int(attrs["bin_grid_sub_steps"]),
        limit,
        handling if handling in STEEPNESS_HANDLINGS else "move",
        None if math.isnan(gamma) else gamma,
        **({"wind_edges": np.asarray(attrs[WIND_GRID_ATTRIBUTE], dtype=float)} if WIND_GRID_ATTRIBUTE in attrs else {}),
    )


def bins_from_results(results: xr.Dataset) -> SeaStateBins:
    """The long-term bins a site campaign's results were run over, from their case coordinates
    (every bin with at least one case) and the attributes that state what was left out."""
    long_term_cases = results["site_method"].values == "long-term"
    numbers = results["bin"].values[long_term_cases]
    unique, first = np.unique(numbers, return_index=True)
    hs = results["significant_height"].values[long_term_cases][first]
    tz = results["zero_crossing_period"].values[long_term_cases][first]
    probability = results["bin_probability"].values[long_term_cases][first]
    size = int(unique.max()) + 1 if unique.size else 0
    full = {name: np.full(size, fill) for name, fill in (("hs", np.nan), ("tz", np.nan), ("p", 0.0))}
    full["hs"][unique], full["tz"][unique], full["p"][unique] = hs, tz, probability
    left_out = {key[len("left_out_") :]: float(value) for key, value in results.attrs.items() if key.startswith("left_out_")}
    flags = {}
    for name, attribute in BIN_FLAGS.items():
        values = np.zeros(size)
        if name in results.coords or name in results:
            values[unique] = results[name].values[long_term_cases][first]
        flags[attribute] = values if attribute == "moved_probability" else values.astype(bool)
    attrs = {key: results.attrs[key] for key in ("steepness_limit", "steepness_limit_description", "steepness_handling", "record_largest_significant_height") if key in results.attrs}
    grid = _grid_from_attributes(results.attrs) if "bin_cell" in results.coords else None
    cell = None
    if grid is not None:
        cell = np.full(size, -1, dtype=np.int64)
        cell[unique] = results["bin_cell"].values[long_term_cases][first]
    wind = {}
    if str(results.attrs.get("site_joint_variables", "")) == " ".join(WIND_VARIABLES):
        # the bins' wind speed is their cases' wind.speed
        speed = np.full(size, np.nan)
        speed[unique] = results["wind_speed"].values[long_term_cases][first]
        wind = {"wind_speed": speed, "wind_edges": None if grid is None else grid.wind_edges}
    return SeaStateBins(
        full["hs"], full["tz"], full["p"], np.array([]) if grid is None else grid.height_edges, np.array([]) if grid is None else grid.period_edges,
        float(results.attrs["state_duration_hours"]), left_out, attrs=attrs, grid=grid, cell=cell, **flags, **wind,
    )


def site_campaign_analysis(results: xr.Dataset, n_bootstrap: int = 200, confidence: float = 0.9, fractile: float = 0.9, seed: int = 0, record_models=()) -> xr.Dataset:
    """A site campaign's results -> per population (one combination of the gridded swept
    parameters, attribute ``population_keys``): the long-term analysis of its bins and the
    contour method at its contour points, along ``population``. ``record_models``: the refits
    of the campaign's record bootstrap, which re-weight each population's bins (the intervals over
    the joint model and over both)."""
    keys = [str(k) for k in np.atleast_1d(results.attrs.get("population_keys", [])) if str(k)]
    index, groups = group_cases(results, keys, dim="population")
    long_term_periods = np.atleast_1d(np.asarray(results.attrs["site_return_periods"], dtype=float))
    # One load axis for every population, so that their exceedance curves share it.
    observed = connection_load(results).values
    loads = np.linspace(float(np.nanmin(observed)), 1.6 * float(np.nanmax(observed)), 200)
    parts = []
    for number in range(groups.sizes["population"]):
        population = results.isel(case=np.flatnonzero(index == number))
        log.info("site analysis: population %d of %d (%d cases)", number + 1, groups.sizes["population"], population.sizes["case"])
        pieces = []
        in_long_term = population["site_method"].values == "long-term"
        if in_long_term.any():
            subset = population.isel(case=np.flatnonzero(in_long_term))
            bins = bins_from_results(subset)
            weights, outside = refit_weights(bins, record_models) if record_models and bins.grid is not None else (None, None)
            analysis = long_term_analysis(
                subset, bins, long_term_periods, n_bootstrap=n_bootstrap, confidence=confidence, seed=seed, loads=loads, record_probabilities=weights, record_left_out=outside
            )
            pieces.append(analysis)
        in_contour = population["site_method"].values == "contour"
        if in_contour.any():
            contour = contour_analysis(population.isel(case=np.flatnonzero(in_contour)), float(results.attrs["state_duration_hours"]), fractile)
            pieces.append(
                contour.rename(
                    {
                        "significant_height": "contour_significant_height",
                        "zero_crossing_period": "contour_zero_crossing_period",
                        "short_term_location": "contour_location",
                        "short_term_scale": "contour_scale",
                    }
                )
            )
        part = xr.merge(pieces, join="outer", compat="override", combine_attrs="override")
        parts.append(part.expand_dims(population=[number]).assign_coords({k: ("population", groups[k].values[[number]]) for k in keys}))
    combined = xr.concat(parts, dim="population", join="outer", combine_attrs="override")
    combined.attrs.update(provenance("N-year connection load per population of a site campaign", command_line("tlp_ti.reliability.long_term.site_campaign_analysis"), results.attrs.get("history")))
    combined.attrs.update({"method": "site campaign", "population_keys": keys})
    for name in combined.variables:
        combined[name].attrs.update(dict(results[name].attrs) if name in keys else attributes(name))
    return combined
