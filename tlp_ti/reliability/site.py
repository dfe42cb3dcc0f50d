"""A site's sea states: hourly records and scatter tables, joint models of Hs and Tz, contours.

Every quantity carries the duration of the sea state it describes (``state_duration``, hours): a
record of hourly (Hs, Tz) values describes one-hour states, a 3-hour scatter diagram three-hour
states. A return period of N years is an exceedance probability per state of
``state_duration / (N * HOURS_PER_YEAR)``, never "per record".

Records (``read_sea_states``):

* the environmental-contour benchmark format (NDBC buoy data): ``;``-separated, one header line,
  ``time (YYYY-MM-DD-HH); significant wave height (m); zero-up-crossing period (s)``, optionally
  gzip-compressed;
* a plain CSV with named columns: Hs as ``significant_height`` / ``hs`` / ``significant wave
  height (m)``, Tz as ``zero_crossing_period`` / ``tz`` / ``zero-up-crossing period (s)``, and an
  optional ``time`` column (ISO dates or ``YYYY-MM-DD-HH``).

Rows with a missing or non-finite value are skipped and counted; so are gaps in the time axis
(buoy outages, counted in missing states). Negative or zero heights or periods are an error.

Scatter tables (``read_scatter_table``): a CSV whose first cell names the axes (``hs\\tz`` or
``hs\\tp``), whose first row holds the period bin centres and whose first column the height bin
centres, with occurrence counts inside.

Joint models (``fit_joint_model``) are virocon's global hierarchical models: ``"omae2020"`` (an
exponentiated Weibull Hs and a log-normal Tz given Hs, Haselsteiner et al. 2020) and ``"dnv"``
(a 3-parameter Weibull Hs and a log-normal Tz given Hs, DNV-RP-C205). Contours (``contour``) are
virocon's IFORM, ISORM and direct-sampling contours.

The JONSWAP spectrum is driven by the peak period: ``peak_period`` converts Tz to Tp with the
DNV-RP-C205 relation for the peak-enhancement factor gamma used (given, or the DNV default from
Tp / sqrt(Hs), solved together with Tp).
"""

from __future__ import annotations

import gzip
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ParameterError, check_choice, check_integer, check_number
from ..physics.spectra import default_gamma

HOURS_PER_YEAR = 365.25 * 24.0
# Smallest exceedance probability per sea state a model's quantiles resolve in float64 (1 - p must
# still differ from 1 by a few ulps).
SMALLEST_EXCEEDANCE = 1e-13
JOINT_MODELS = ("omae2020", "dnv")
CONTOUR_METHODS = ("iform", "isorm", "direct_sampling")
# A record shorter than this many valid sea states cannot support a fit of the joint model's
# dependence functions (virocon slices Hs into intervals and fits each).
MINIMUM_STATES = 200

HEIGHT_NAMES = ("significant_height", "hs", "significant wave height (m)", "significant_wave_height")
PERIOD_NAMES = ("zero_crossing_period", "tz", "zero-up-crossing period (s)", "zero_up_crossing_period")
TIME_NAMES = ("time", "time (yyyy-mm-dd-hh)", "date")


class SiteError(ParameterError):
    """Bad site input: a file, a column, a value or a setting, named with what is allowed."""


@dataclass
class SeaStates:
    """A record of sea states, one value each of Hs (m) and Tz (s) per state."""

    significant_height: np.ndarray
    zero_crossing_period: np.ndarray
    state_duration: float  # hours
    time: np.ndarray | None = None  # datetime64[s] per state, if the record has times
    source: str = ""
    skipped_rows: int = 0  # rows with a missing or non-finite value
    missing_states: int = 0  # states absent from the time axis (gaps)

    @property
    def n_states(self) -> int:
        return int(self.significant_height.size)

    @property
    def years(self) -> float:
        """Years of sea states the record holds (without its gaps)."""
        return self.n_states * self.state_duration / HOURS_PER_YEAR


def parse_duration(value, key: str = "state_duration") -> float:
    """A sea-state duration in hours from ``"1h"``, ``"3h"``, ``"180min"``, ``"10800s"`` or a
    number of hours."""
    if isinstance(value, str):
        text = value.strip().lower()
        for suffix, hours in (("min", 1 / 60), ("h", 1.0), ("s", 1 / 3600)):
            if text.endswith(suffix):
                try:
                    number = float(text[: -len(suffix)])
                except ValueError:
                    break
                return check_number(key, number * hours, unit="h", gt=0, le=24 * 31)
        raise SiteError(key, value, 'a duration such as "1h", "3h", "180min" or "10800s"')
    return check_number(key, value, unit="h", gt=0, le=24 * 31)


def _open_text(path: Path) -> str:
    try:
        raw = path.read_bytes()
    except OSError as error:
        raise SiteError("site file", str(path), f"a readable file ({error.strerror or error})") from None
    if raw[:2] == b"\x1f\x8b":
        try:
            raw = gzip.decompress(raw)
        except (OSError, EOFError) as error:
            raise SiteError("site file", str(path), f"a valid gzip file ({error})") from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise SiteError("site file", str(path), "a text file (UTF-8)") from None


def _split_rows(text: str):
    lines = [line for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        return None, [], ","
    separator = ";" if lines[0].count(";") >= lines[0].count(",") and ";" in lines[0] else ","
    header = [cell.strip().lower() for cell in lines[0].split(separator)]
    rows = [[cell.strip() for cell in line.split(separator)] for line in lines[1:]]
    return header, rows, separator


def _column(header, names, what: str, path: Path, required: bool = True):
    for index, name in enumerate(header):
        if name in names:
            return index
    if required:
        raise SiteError(f"site file column for {what}", ", ".join(header), "one of " + ", ".join(repr(n) for n in names))
    return None


def _float(cell: str) -> float:
    try:
        return float(cell)
    except ValueError:
        return math.nan


def _parse_time(cells) -> np.ndarray:
    values = []
    for cell in cells:
        text = cell.strip()
        if len(text) == 13 and text[10] == "-":  # YYYY-MM-DD-HH
            text = text[:10] + "T" + text[11:] + ":00"
        try:
            values.append(np.datetime64(text, "s"))
        except ValueError:
            values.append(np.datetime64("NaT"))
    return np.array(values, dtype="datetime64[s]")


def read_sea_states(path, state_duration=None) -> SeaStates:
    """Read a record of sea states (the benchmark's format or a CSV with named columns).

    ``state_duration`` (hours, or "1h"/"3h"): the duration each value stands for; by default the
    record's most common time step, which a record without times must then be given.
    """
    path = Path(path)
    header, rows, _ = _split_rows(_open_text(path))
    if header is None:
        raise SiteError("site file", str(path), "a record with a header line and sea states")
    hs_column = _column(header, HEIGHT_NAMES, "Hs", path)
    tz_column = _column(header, PERIOD_NAMES, "Tz", path)
    time_column = _column(header, TIME_NAMES, "time", path, required=False)
    width = max(hs_column, tz_column, time_column if time_column is not None else 0) + 1
    rows = [row for row in rows if len(row) >= width] + [row + [""] * (width - len(row)) for row in rows if len(row) < width]
    hs = np.array([_float(row[hs_column]) for row in rows])
    tz = np.array([_float(row[tz_column]) for row in rows])
    times = _parse_time([row[time_column] for row in rows]) if time_column is not None else None
    valid = np.isfinite(hs) & np.isfinite(tz)
    if times is not None:
        valid &= ~np.isnat(times)
    skipped = int((~valid).sum())
    hs, tz = hs[valid], tz[valid]
    if times is not None:
        times = times[valid]
        order = np.argsort(times, kind="stable")
        hs, tz, times = hs[order], tz[order], times[order]
    if (hs <= 0).any():
        raise SiteError("significant wave height", float(hs[hs <= 0][0]), "> 0 m in every row")
    if (tz <= 0).any():
        raise SiteError("zero-crossing period", float(tz[tz <= 0][0]), "> 0 s in every row")
    if hs.size < MINIMUM_STATES:
        raise SiteError("site record", f"{path} ({hs.size} valid sea states)", f"at least {MINIMUM_STATES} valid sea states")
    step_hours = None
    if times is not None:
        steps = np.diff(times).astype("timedelta64[s]").astype(np.int64) / 3600.0
        positive = steps[steps > 0]
        if positive.size:
            values, counts = np.unique(np.round(positive, 6), return_counts=True)
            step_hours = float(values[np.argmax(counts)])
    if state_duration is None:
        if step_hours is None:
            raise SiteError("state_duration", None, "given (hours) for a record without a time column")
        state_duration = step_hours
    state_duration = parse_duration(state_duration)
    missing = 0
    if times is not None and step_hours is not None:
        steps = np.diff(times).astype("timedelta64[s]").astype(np.int64) / 3600.0
        missing = int(np.sum(np.maximum(np.round(steps / step_hours) - 1, 0)))
    return SeaStates(hs, tz, state_duration, times, str(path), skipped, missing)


@dataclass
class ScatterTable:
    """Occurrences of sea states per (Hs, period) bin; bins are given by their centres."""

    height_centres: np.ndarray  # m
    period_centres: np.ndarray  # s
    counts: np.ndarray  # (height, period)
    period_kind: str  # "tz" or "tp"
    state_duration: float  # hours
    source: str = ""

    @property
    def probability(self) -> np.ndarray:
        return self.counts / self.counts.sum()

    @staticmethod
    def edges(centres: np.ndarray) -> np.ndarray:
        middles = 0.5 * (centres[1:] + centres[:-1])
        first = centres[0] - (middles[0] - centres[0]) if centres.size > 1 else centres[0] - 0.5
        last = centres[-1] + (centres[-1] - middles[-1]) if centres.size > 1 else centres[0] + 0.5
        return np.concatenate([[max(first, 0.0)], middles, [last]])

    def to_sea_states(self) -> SeaStates:
        """The table as a record: each bin's occurrences spread evenly over the bin (a
        deterministic sample for fitting a joint model)."""
        h_edges, t_edges = self.edges(self.height_centres), self.edges(self.period_centres)
        hs, tz = [], []
        for i, j in zip(*np.nonzero(self.counts)):
            n = int(round(self.counts[i, j]))
            side = max(1, int(math.ceil(math.sqrt(n))))
            u = (np.arange(n) % side + 0.5) / side
            v = (np.arange(n) // side + 0.5) / max(1, int(math.ceil(n / side)))
            hs.append(h_edges[i] + u * (h_edges[i + 1] - h_edges[i]))
            tz.append(t_edges[j] + v * (t_edges[j + 1] - t_edges[j]))
        hs, tz = np.maximum(np.concatenate(hs), 1e-3), np.concatenate(tz)
        if self.period_kind == "tp":
            tz = zero_crossing_from_peak(hs, tz)
        return SeaStates(hs, tz, self.state_duration, None, self.source)

    def zero_crossing_centres(self) -> np.ndarray:
        """(height, period) Tz of each bin's centre: the period itself for an Hs x Tz table;
        for an Hs x Tp table, Tz of a JONSWAP sea with DNV's default gamma."""
        hs, period = np.meshgrid(self.height_centres, self.period_centres, indexing="ij")
        return period if self.period_kind == "tz" else zero_crossing_from_peak(hs, period)


def zero_crossing_from_peak(significant_height, peak_period) -> np.ndarray:
    """Tz of JONSWAP seas of these Hs and Tp with DNV's default gamma (DNV-RP-C205's Tz / Tp)."""
    hs, tp = np.broadcast_arrays(np.asarray(significant_height, dtype=float), np.asarray(peak_period, dtype=float))
    ratio = np.array([zero_crossing_ratio(default_gamma(h, t)) for h, t in zip(hs.ravel(), tp.ravel())])
    return tp * ratio.reshape(tp.shape)


def read_scatter_table(path, state_duration) -> ScatterTable:
    """Read a scatter diagram: corner cell ``hs\\tz`` (or ``hs\\tp``), period bin centres along
    the first row, height bin centres down the first column, occurrence counts inside."""
    path = Path(path)
    header, rows, _ = _split_rows(_open_text(path))
    if header is None or not rows:
        raise SiteError("scatter table", str(path), "a header row and at least one row of counts")
    corner = header[0].replace(" ", "")
    kind = next((k for k in ("tz", "tp") if corner.endswith(k) and corner.startswith("hs")), None)
    if kind is None:
        raise SiteError("scatter table corner cell", header[0], "'hs\\tz' or 'hs\\tp'")
    periods = np.array([_float(cell) for cell in header[1:]])
    heights = np.array([_float(row[0]) for row in rows])
    counts = np.array([[_float(cell) for cell in row[1 : periods.size + 1]] + [0.0] * (periods.size + 1 - len(row)) for row in rows])
    for name, values, unit in (("period bin centres", periods, "s"), ("height bin centres", heights, "m")):
        if not (np.isfinite(values).all() and (values > 0).all() and (np.diff(values) > 0).all()):
            raise SiteError(f"scatter table {name}", values.tolist(), f"finite, > 0 {unit} and increasing")
    counts = np.nan_to_num(counts, nan=0.0)
    if (counts < 0).any() or not counts.sum() > 0:
        raise SiteError("scatter table counts", "negative or all zero", "occurrences >= 0, not all zero")
    return ScatterTable(heights, periods, counts, kind, parse_duration(state_duration), str(path))


@dataclass
class JointModel:
    """A fitted joint model of (Hs, Tz) for sea states of ``state_duration`` hours."""

    model: object  # virocon.GlobalHierarchicalModel
    kind: str
    state_duration: float
    n_states: int
    source: str = ""
    fitted: dict = field(default_factory=dict)
    record: SeaStates | None = None  # the record it was fitted to

    def height_cdf(self, hs) -> np.ndarray:
        return np.asarray(self.model.marginal_cdf(np.atleast_1d(np.asarray(hs, dtype=float)), dim=0), dtype=float)

    def height_quantile(self, p) -> np.ndarray:
        return np.asarray(self.model.marginal_icdf(np.atleast_1d(np.asarray(p, dtype=float)), dim=0), dtype=float)

    def period_cdf(self, tz, hs) -> np.ndarray:
        """P(Tz <= tz | Hs = hs), elementwise."""
        tz, hs = np.broadcast_arrays(np.atleast_1d(np.asarray(tz, dtype=float)), np.atleast_1d(np.asarray(hs, dtype=float)))
        given = np.column_stack([hs.ravel(), np.full(hs.size, np.nan)])
        return np.asarray(self.model.conditional_cdf(tz.ravel(), dim=1, given=given), dtype=float).reshape(tz.shape)

    def period_quantile(self, p, hs) -> np.ndarray:
        p, hs = np.broadcast_arrays(np.atleast_1d(np.asarray(p, dtype=float)), np.atleast_1d(np.asarray(hs, dtype=float)))
        given = np.column_stack([hs.ravel(), np.full(hs.size, np.nan)])
        return np.asarray(self.model.conditional_icdf(p.ravel(), dim=1, given=given), dtype=float).reshape(p.shape)


def _virocon():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import virocon
    return virocon


def fit_joint_model(states: SeaStates, model: str = "omae2020", height_delta: float | None = None, start: "JointModel | None" = None) -> JointModel:
    """Fit virocon's OMAE2020 or DNV Hs-Tz model to a record.

    ``height_delta``: the OMAE2020 model's exponentiated-Weibull shape delta of Hs, if already
    found (the record bootstrap's refits find it by a faster search of the same weighted
    least-squares error, :func:`record_bootstrap.height_delta`); virocon then fits the rest.
    ``start``: a model of the same kind whose dependence functions' coefficients start the
    least-squares fits of Tz given Hs (a refit starts from the record's own fit, and converges in
    fewer steps to the same minimum)."""
    check_choice("model", model, JOINT_MODELS)
    virocon = _virocon()
    getter = virocon.get_OMAE2020_Hs_Tz if model == "omae2020" else virocon.get_DNVGL_Hs_Tz
    descriptions, fit_descriptions, _ = getter()
    if height_delta is not None and model == "omae2020":
        descriptions[0]["distribution"] = virocon.ExponentiatedWeibullDistribution(f_delta=float(height_delta))
    if start is not None and start.kind == model:
        fitted_dependences = start.model.distributions[1].conditional_parameters
        for name, dependence in descriptions[1]["parameters"].items():
            dependence.parameters = dict(fitted_dependences[name].parameters)
    joint = virocon.GlobalHierarchicalModel(descriptions)
    data = np.column_stack([states.significant_height, states.zero_crossing_period])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            joint.fit(data, fit_descriptions=fit_descriptions)
        except (ValueError, RuntimeError, FloatingPointError) as error:
            raise SiteError("site record", states.source, f"a record the {model} model can be fitted to ({error})") from None
    # The fitted parameters, flat, for the record (Hs marginal: its parameters; Tz given Hs: the
    # coefficients of each parameter's dependence function).
    fitted = {}
    for index, distribution in enumerate(joint.distributions):
        values = dict(getattr(distribution, "conditional_parameters", None) or vars(distribution))
        for name, value in values.items():
            if name.startswith("f_"):
                continue  # a parameter held fixed: its value is the parameter's own
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                fitted[f"{('hs', 'tz')[index]}_{name}"] = float(value)
            elif isinstance(getattr(value, "parameters", None), dict):
                for part, coefficient in value.parameters.items():
                    fitted[f"{('hs', 'tz')[index]}_{name}_{part}"] = float(coefficient)
    return JointModel(joint, model, states.state_duration, states.n_states, states.source, fitted, states)


def exceedance_probability(return_period, state_duration) -> float:
    """Probability per sea state of ``state_duration`` hours that belongs to ``return_period`` years."""
    return_period = check_number("return_period", return_period, unit="years", gt=0, le=1e6)
    state_duration = parse_duration(state_duration)
    alpha = state_duration / (return_period * HOURS_PER_YEAR)
    if not alpha < 1:
        raise SiteError("return_period", return_period, f"longer than one sea state ({state_duration:g} h)")
    if alpha < SMALLEST_EXCEEDANCE:
        longest = state_duration / (SMALLEST_EXCEEDANCE * HOURS_PER_YEAR)
        raise SiteError("return_period", return_period, f"at most {longest:.3g} years for {state_duration:g}-hour sea states")
    return alpha


def contour(joint: JointModel, return_period, method: str = "iform", n_points: int = 180, seed: int = 0) -> np.ndarray:
    """(n_points, 2) coordinates (Hs, Tz) of the ``return_period``-year contour by virocon's IFORM,
    ISORM or direct-sampling method; direct sampling draws its Monte Carlo sample from ``seed``."""
    check_choice("contour_method", method, CONTOUR_METHODS)
    n_points = check_integer("n_points", n_points, ge=8, le=100000)
    alpha = exceedance_probability(return_period, joint.state_duration)
    virocon = _virocon()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if method == "iform":
            coordinates = virocon.IFORMContour(joint.model, alpha, n_points=n_points).coordinates
        elif method == "isorm":
            coordinates = virocon.ISORMContour(joint.model, alpha, n_points=n_points).coordinates
        else:
            n = int(min(max(100.0 / alpha, 1e5), 2e7))
            sample = joint.model.draw_sample(n, random_state=np.random.default_rng(seed))
            coordinates = virocon.DirectSamplingContour(joint.model, alpha, sample=sample, deg_step=360.0 / n_points).coordinates
    return np.asarray(coordinates, dtype=float)


def design_points(coordinates: np.ndarray, count: int) -> np.ndarray:
    """``count`` points along a contour where Hs is highest: the run of the closed contour around
    its largest Hs where Hs stays above half that value, ``count - 1`` of them at even steps of arc
    length (Hs and Tz each scaled to their span) and the point of largest Hs itself."""
    count = check_integer("contour_points", count, ge=1, le=1000)
    hs = coordinates[:, 0]
    n, top = hs.size, int(np.argmax(hs))
    if count == 1:
        return coordinates[[top]]
    upper = hs >= 0.5 * hs[top]
    start = top
    while upper[(start - 1) % n] and (start - 1) % n != top:
        start -= 1
    run = []
    index = start % n
    while upper[index] and len(run) < n:
        run.append(index)
        index = (index + 1) % n
    points = coordinates[run]
    scale = np.maximum(np.ptp(points, axis=0), 1e-9)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*(np.diff(points, axis=0) / scale).T))])
    targets = np.sort(np.append(np.linspace(0.0, arc[-1], count - 1), arc[run.index(top)]))
    return np.column_stack([np.interp(targets, arc, points[:, 0]), np.interp(targets, arc, points[:, 1])])


# DNV-RP-C205 (2010), section 3.5.5: Tz / Tp of the JONSWAP spectrum as a cubic in gamma.
_TZ_OVER_TP = (0.6673, 0.05037, -0.006230, 0.0003341)


def zero_crossing_ratio(gamma) -> float:
    """Tz / Tp of a JONSWAP spectrum (DNV-RP-C205), for 1 <= gamma <= 7."""
    gamma = check_number("sea.gamma", gamma, ge=1.0, le=7.0)
    a, b, c, d = _TZ_OVER_TP
    return a + b * gamma + c * gamma**2 + d * gamma**3


def peak_period(significant_height, zero_crossing_period, gamma=None) -> tuple[float, float]:
    """(Tp, gamma) of a JONSWAP sea with this Hs and Tz: with ``gamma`` given, Tp = Tz / ratio(gamma);
    without, gamma is DNV's default for Tp / sqrt(Hs), solved together with Tp (the default
    falls as Tp grows while the ratio rises with gamma, so one root exists; bisection)."""
    hs = check_number("significant_height", significant_height, unit="m", gt=0)
    tz = check_number("zero_crossing_period", zero_crossing_period, unit="s", gt=0)
    if gamma is not None:
        gamma = check_number("gamma", gamma, ge=1.0, le=7.0)
        return tz / zero_crossing_ratio(gamma), gamma

    def mismatch(tp):
        return tp * zero_crossing_ratio(default_gamma(hs, tp)) - tz

    # gamma lies in [1, 5], so Tp lies between Tz / ratio(5) and Tz / ratio(1); at either end the
    # default gamma may sit on its bound, which makes that end the root.
    low, high = tz / zero_crossing_ratio(5.0), tz / zero_crossing_ratio(1.0)
    if mismatch(low) >= 0:
        return low, default_gamma(hs, low)
    if mismatch(high) <= 0:
        return high, default_gamma(hs, high)
    for _ in range(80):
        middle = 0.5 * (low + high)
        if mismatch(middle) > 0:
            high = middle
        else:
            low = middle
    tp = 0.5 * (low + high)
    return tp, default_gamma(hs, tp)


__all__ = [
    "CONTOUR_METHODS",
    "HOURS_PER_YEAR",
    "JOINT_MODELS",
    "JointModel",
    "ScatterTable",
    "SeaStates",
    "SiteError",
    "contour",
    "design_points",
    "exceedance_probability",
    "fit_joint_model",
    "parse_duration",
    "peak_period",
    "read_scatter_table",
    "read_sea_states",
    "zero_crossing_ratio",
]



def record_from_site_dataset(ds) -> SeaStates:
    """The record a site Dataset (:func:`site_dataset`) holds, as :class:`SeaStates`."""
    time = None
    if "record_time" in ds:
        values = ds["record_time"].values
        # Seconds since 1970 as written, or datetimes if the file was opened with decoded times.
        time = values.astype("datetime64[s]") if np.issubdtype(values.dtype, np.datetime64) else values.astype(np.int64).astype("datetime64[s]")
    return SeaStates(
        np.asarray(ds["record_significant_height"].values, dtype=float),
        np.asarray(ds["record_zero_crossing_period"].values, dtype=float),
        float(ds.attrs["state_duration_hours"]),
        time,
        str(ds.attrs.get("site_record", "")),
    )


def site_dataset(
    states: SeaStates, joint: JointModel, return_periods=(1.0, 100.0), method: str = "iform", n_points: int = 180, seed: int = 0, steepness_limit="dnv", gamma=None
):
    """The site's record and its contours as one Dataset: ``significant_height`` and
    ``zero_crossing_period`` along (``return_period`` in years, ``contour_point``), and the record
    itself as ``record_significant_height`` / ``record_zero_crossing_period`` (and ``record_time``)
    along ``sea_state``. With a steepness limit: the contours truncated at it (``truncated_significant_height`` /
    ``truncated_zero_crossing_period`` along ``truncated_point``, NaN past each contour's end)
    and the limit itself (``steepness_limit_zero_crossing_period``, the shortest Tz, along
    ``steepness_limit_significant_height``)."""
    import xarray as xr

    from ..dataset import provenance, with_attributes
    from .steepness import DNV_LIMIT, parse_steepness_limit, truncate_contour

    limit = parse_steepness_limit(steepness_limit, "steepness_limit")

    if isinstance(return_periods, (int, float)):
        return_periods = [return_periods]
    periods = np.array([check_number("return_period", p, unit="years", gt=0, le=1e6) for p in return_periods], dtype=float)
    if periods.size == 0:
        raise SiteError("return_period", [], "at least one return period")
    coordinates = np.array([contour(joint, period, method, n_points, seed) for period in periods])
    truncated = [truncate_contour(c, limit, gamma) for c in coordinates]
    padded = np.full((periods.size, max(len(t) for t in truncated), 2), np.nan)
    for index, points in enumerate(truncated):
        padded[index, : len(points)] = points
    reference = limit if limit is not None else DNV_LIMIT
    limit_heights = np.linspace(0.05, 1.25 * float(np.nanmax(coordinates[:, :, 0])), 120)
    ds = xr.Dataset(
        {
            "significant_height": (("return_period", "contour_point"), coordinates[:, :, 0]),
            "zero_crossing_period": (("return_period", "contour_point"), coordinates[:, :, 1]),
            "truncated_significant_height": (("return_period", "truncated_point"), padded[:, :, 0]),
            "truncated_zero_crossing_period": (("return_period", "truncated_point"), padded[:, :, 1]),
            "steepness_limit_zero_crossing_period": ("steepness_limit_significant_height", reference.limiting_zero_crossing_period(limit_heights, gamma)),
            "record_significant_height": ("sea_state", states.significant_height),
            "record_zero_crossing_period": ("sea_state", states.zero_crossing_period),
        },
        coords={"return_period": periods, "steepness_limit_significant_height": limit_heights},
    )
    if states.time is not None:
        # The times let the record be resampled again from this file (calendar-month blocks).
        ds["record_time"] = ("sea_state", states.time.astype("datetime64[s]").astype(np.int64))
    with_attributes(ds)
    ds.attrs.update(provenance("Sea states of a site: record, joint model of Hs and Tz, environmental contours", "tlp_ti.reliability.site.site_dataset"))
    ds.attrs["source"] += f", virocon {_virocon().__version__}"
    ds.attrs.update(
        {
            "site_record": Path(states.source).name,
            "state_duration_hours": states.state_duration,
            "record_years": states.years,
            "record_skipped_rows": states.skipped_rows,
            "record_missing_states": states.missing_states,
            "joint_model": joint.kind,
            "contour_method": method,
            "steepness_limit": limit.name if limit is not None else "none",
            "steepness_limit_description": (limit or DNV_LIMIT).label + ("" if limit is not None else " (drawn for reference, not applied)"),
            "record_states_beyond_steepness_limit": int(reference.exceeded(states.significant_height, states.zero_crossing_period, gamma).sum()),
            "contour_exceedance_probability_per_state": np.array([exceedance_probability(p, joint.state_duration) for p in periods]),
            **{f"fitted_{name}": value for name, value in joint.fitted.items()},
        }
    )
    return ds
