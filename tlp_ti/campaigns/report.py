"""A campaign report: one figure per swept parameter, the extreme-load figure and ``report.md``.

    results = tlp_ti.open_results("results.nc")
    paths = make_report(results, "report", capacity=8e6)

Every statistic pools the cases of a campaign: the response for one value of a swept parameter
is the mean over all cases with that value, whatever the other parameters and the realization,
with a bootstrap interval (:func:`tlp_ti.statistics.bootstrap_mean`); the extreme restoring
force is one Gumbel law per model fitted to every case (:func:`tlp_ti.statistics.gumbel_extremes`).
Cases whose ``status`` is not 0 (diverged) are left out of all of them.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import xarray as xr

from ..plots import CURVED_COLOUR, STRAIGHT_COLOUR, _pyplot, _save

# Per-case responses summarised against each swept parameter, with their labels in tables and legends.
RESPONSES = {
    "amplification": "amplification std(slope) / std(Y/L), curved",
    "amplification_vs_straight": "amplification std(restoring force), curved / straight",
    "phase_lead_wave_peak": "phase lead at 1/Tp (periods)",
}
TABLE_HEADERS = {
    "amplification": "`amplification` (-)",
    "amplification_vs_straight": "`amplification_vs_straight` (-)",
    "phase_lead_wave_peak": "`phase_lead_wave_peak` (periods)",
}
REQUIRED_VARIABLES = (*RESPONSES, "restoring_force_max", "status")

# Case coordinates that are never parameters of their own: the realization counter and seed, and
# quantities the case builder derives from the parameters (an exact function of a swept one).
NOT_SWEPT = ("case", "sea_realization", "sea_seed")
DERIVED_PREFIXES = ("solver_", "sea_wave_number", "sea_water_depth", "platform_", "tether_wave_speed")

# More distinct float values than this mark a sampled (not gridded) parameter: one point per value
# would have one or two cases behind it, so the cases are binned instead.
SAMPLED_DISTINCT_VALUES = 8
SAMPLED_BINS = 6
FRACTILE = 0.9

_OTHER_COLOURS = ("tab:green", "tab:red", "tab:purple", "tab:brown")


# ------------------------------------------------------------------------------------------------
# inputs


def _check_results(results: xr.Dataset) -> None:
    if "case" not in results.dims:
        raise ValueError(f"results have no 'case' dimension (dims {tuple(results.dims)})")
    missing = [name for name in REQUIRED_VARIABLES if name not in results.variables]
    if missing:
        raise ValueError(f"results lack the variables the report needs: {', '.join(missing)}")
    for name in (*RESPONSES, "status"):
        if results[name].dims != ("case",):
            raise ValueError(f"{name!r} must be per case (dims ('case',)), got {results[name].dims}")
    maxima = results["restoring_force_max"]
    if "case" not in maxima.dims or "model" not in maxima.dims or maxima.ndim != 2:
        raise ValueError(f"'restoring_force_max' must have dims ('case', 'model'), got {maxima.dims}")


def _case_coordinates(results: xr.Dataset) -> list[str]:
    return [name for name in results.coords if results[name].dims == ("case",) and name != "case"]


def _codes(values: np.ndarray) -> np.ndarray:
    return np.unique(values.astype(str), return_inverse=True)[1].ravel()


def _is_function_of(b: np.ndarray, a: np.ndarray) -> bool:
    """Whether every value of ``a`` comes with a single value of ``b``."""
    pairs = np.unique(np.stack([a, b], axis=1), axis=0)
    return pairs.shape[0] == np.unique(a).size


def infer_swept_keys(results: xr.Dataset) -> list[str]:
    """Case coordinates that vary across cases and are parameters of their own.

    Left out: the realization and seed, names the case builder derives (``solver_*``,
    ``platform_*``, ``sea_wave_number``, ``sea_water_depth``, ``tether_wave_speed``) and a
    coordinate in one-to-one correspondence with an earlier one while both take few values (a
    derived quantity such as the default JONSWAP gamma of a swept peak period). Two sampled
    parameters are one-to-one by chance whenever every case draws its own values, so many-valued
    coordinates are never dropped for that.
    """
    keys: list[str] = []
    codes: dict[str, np.ndarray] = {}
    for name in _case_coordinates(results):
        if name in NOT_SWEPT or name.startswith(DERIVED_PREFIXES):
            continue
        code = _codes(results[name].values)
        distinct = np.unique(code).size
        if distinct < 2:
            continue
        if distinct <= SAMPLED_DISTINCT_VALUES and any(
            np.unique(codes[k]).size == distinct and _is_function_of(code, codes[k]) and _is_function_of(codes[k], code)
            for k in keys
        ):
            continue
        keys.append(name)
        codes[name] = code
    return keys


REALIZATION_KEYS = ("sea_realization", "sea_seed", "seed")


def _swept_keys(results: xr.Dataset, swept_keys) -> list[str]:
    if swept_keys is None:
        swept_keys = results.attrs.get("swept_keys")
        if swept_keys is None:
            return infer_swept_keys(results)
    if isinstance(swept_keys, str):
        # A NetCDF attribute holds a list of strings as an array, but a single name or a JSON list
        # written by hand comes back as one string.
        text = swept_keys.strip()
        swept_keys = json.loads(text) if text.startswith("[") else text.replace(",", " ").split()
    keys = [str(k) for k in np.atleast_1d(np.asarray(swept_keys, dtype=object)).tolist()]
    known = set(_case_coordinates(results))
    unknown = [k for k in keys if k not in known]
    if unknown:
        raise ValueError(f"swept keys are not coordinates along 'case': {', '.join(unknown)}")
    # Realizations are samples of the sea, not a parameter: the responses pool over them.
    return [k for k in dict.fromkeys(keys) if k not in REALIZATION_KEYS]


def _valid(results: xr.Dataset) -> np.ndarray:
    return results["status"].values == 0


def _is_sampled(values: np.ndarray) -> bool:
    return np.issubdtype(values.dtype, np.floating) and np.unique(values[np.isfinite(values)]).size > SAMPLED_DISTINCT_VALUES


# ------------------------------------------------------------------------------------------------
# statistics


def response_by_key(results: xr.Dataset, key: str, confidence: float = 0.95, seed: int = 0) -> xr.Dataset:
    """Mean of each response over the valid cases sharing a value of ``key`` (gridded) or
    falling into one of :data:`SAMPLED_BINS` quantile bins of ``key`` (sampled), with its
    bootstrap ``confidence`` interval.

    Returns, along a dimension ``group``: for each name of :data:`RESPONSES` the mean, its
    ``_low``/``_high`` bounds (NaN where fewer than 2 cases have a value) and ``_count``;
    ``valid_cases`` and ``cases`` (all, diverged included); the coordinate ``value`` (the key's
    value; for bins, the mean of the key over the bin's valid cases) and, for a sampled key,
    ``bin_low`` and ``bin_high``. The attribute ``sampled`` says which.
    """
    from ..analysis import statistics

    _check_results(results)
    if key not in _case_coordinates(results):
        raise ValueError(f"{key!r} is not a coordinate along 'case'")
    values = results[key].values
    valid = _valid(results)
    sampled = _is_sampled(values)
    coords: dict = {}
    if sampled:
        usable = valid & np.isfinite(values)
        if not usable.any():
            raise ValueError(f"no valid case has a finite {key!r}")
        edges = np.unique(np.quantile(values[usable], np.linspace(0.0, 1.0, SAMPLED_BINS + 1)))
        group_of = np.searchsorted(edges[1:-1], values, side="right").astype(float)
        group_of[~np.isfinite(values)] = np.nan
        n_groups = edges.size - 1
        members = [np.flatnonzero(group_of == g) for g in range(n_groups)]
        centres = [values[m[valid[m]]].mean() if valid[m].any() else np.nan for m in members]
        coords.update(
            value=("group", np.array(centres)),
            bin_low=("group", edges[:-1]),
            bin_high=("group", edges[1:]),
        )
    else:
        labels = values.astype(str)
        order = np.unique(values)
        members = [np.flatnonzero(labels == str(v)) for v in order]
        coords["value"] = ("group", order)
    n_groups = len(members)
    width = max(1, max(m.size for m in members))
    data: dict = {
        "cases": ("group", np.array([m.size for m in members])),
        "valid_cases": ("group", np.array([int(valid[m].sum()) for m in members])),
    }
    for name in RESPONSES:
        per_case = np.where(valid, results[name].values.astype(float), np.nan)
        padded = np.full((n_groups, width), np.nan)
        for g, m in enumerate(members):
            padded[g, : m.size] = per_case[m]
        count = np.isfinite(padded).sum(axis=1)
        with np.errstate(invalid="ignore"):
            mean = np.where(count > 0, np.nansum(padded, axis=1) / np.maximum(count, 1), np.nan)
        interval = statistics.bootstrap_mean(
            xr.DataArray(padded, dims=("group", "member")), dim="member", confidence=confidence, seed=seed
        )
        data[name] = ("group", mean)
        data[f"{name}_low"] = ("group", interval["mean_low"].values)
        data[f"{name}_high"] = ("group", interval["mean_high"].values)
        data[f"{name}_count"] = ("group", count)
    summary = xr.Dataset(data, coords=coords)
    summary["value"].attrs = dict(results[key].attrs)
    summary.attrs.update(key=key, sampled=int(sampled), confidence=float(confidence))
    return summary


def populations(results: xr.Dataset, swept_keys=None) -> tuple[np.ndarray, xr.Dataset]:
    """The populations of a campaign: its cases grouped by the values of the swept (gridded)
    parameters, so that only realizations of the sea and sampled (uncertain) parameters vary
    within one. Returns each case's population number and the populations' key values along
    ``population``."""
    if swept_keys is None and "population_keys" in results.attrs:
        keys = [str(k) for k in np.atleast_1d(results.attrs["population_keys"]) if str(k)]
    else:
        keys = [key for key in _swept_keys(results, swept_keys) if not _is_sampled(results[key].values)]
    from ..analysis import group_cases

    index, groups = group_cases(results, keys, dim="population")
    for key in keys:
        groups[key].attrs = dict(results[key].attrs)
    return index, groups


def extreme_load_fit(results: xr.Dataset, capacity=None, fractile: float = FRACTILE, swept_keys=None) -> xr.Dataset:
    """A Gumbel law per population (see :func:`populations`) and model, fitted to
    ``restoring_force_max`` of its valid cases (:func:`tlp_ti.analysis.statistics.gumbel_extremes`),
    with ``valid_cases`` per population and model: cases of different tether lengths or sea
    states are never pooled."""
    from ..analysis import by_realization, statistics

    _check_results(results)
    index, groups = populations(results, swept_keys)
    maxima = results["restoring_force_max"].where(results["status"] == 0)
    by_population = by_realization(maxima, index, groups.sizes["population"]).rename(combination="population", realization="member")
    by_population.attrs = dict(results["restoring_force_max"].attrs)
    fit = statistics.gumbel_extremes(by_population, dim="member", capacity=capacity, fractile=fractile)
    fit["valid_cases"] = np.isfinite(by_population).sum("member")
    return fit.assign_coords(groups.coords)


def _population_label(fit: xr.Dataset, p: int) -> str:
    keys = [name for name in fit.coords if fit[name].dims == ("population",) and name != "population"]
    return ", ".join(f"{key} = {_number(fit[key].values[p].item())}" for key in keys) or "all cases"


# ------------------------------------------------------------------------------------------------
# formatting


def _label(da: xr.DataArray, name: str) -> str:
    long_name = da.attrs.get("long_name", name)
    units = da.attrs.get("units")
    if units in (None, ""):
        return long_name
    # CF writes "1" for dimensionless; on an axis that reads as a factor, "-" does not.
    return f"{long_name} ({'-' if units == '1' else units})"


def _number(x, digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    if isinstance(x, (np.floating, float)):
        return f"{float(x):.{digits}g}"
    if isinstance(x, (np.integer, int)):
        return str(int(x))
    return str(x)


def _force_scale(units) -> tuple[float, str]:
    # Connection loads of a TLP are millions of newtons; MN keeps the numbers short.
    return (1e-6, "MN") if units == "N" else (1.0, units or "")


def _model_colour(model: str, index: int) -> str:
    return {"curved": CURVED_COLOUR, "straight": STRAIGHT_COLOUR}.get(model, _OTHER_COLOURS[index % len(_OTHER_COLOURS)])


# ------------------------------------------------------------------------------------------------
# figures


def _draw_response(axis, x, summary, name, colour, label, categorical: bool, shift: float = 0.0):
    if categorical:
        # Error bars of several responses at one category would hide each other.
        x = x + shift
    mean = summary[name].values
    low, high = summary[f"{name}_low"].values, summary[f"{name}_high"].values
    banded = np.isfinite(low) & np.isfinite(high)
    single = (summary[f"{name}_count"].values == 1) & np.isfinite(mean)
    if not categorical:
        axis.plot(x, mean, "-", color=colour, lw=1.2)
    axis.plot(x[~single], mean[~single], "o", color=colour, ms=5, label=label)
    if categorical:
        below, above = np.where(banded, mean - low, 0.0), np.where(banded, high - mean, 0.0)
        axis.errorbar(x[banded], mean[banded], yerr=[below[banded], above[banded]], fmt="none", ecolor=colour, capsize=4)
    else:
        axis.fill_between(x, np.where(banded, low, np.nan), np.where(banded, high, np.nan), color=colour, alpha=0.2, lw=0)
    if single.any():
        axis.plot(x[single], mean[single], "o", ms=6, markerfacecolor="white", markeredgecolor=colour, label=f"{label}: single case, no band")


def key_figure(results: xr.Dataset, key: str, path, confidence: float = 0.95, summary: xr.Dataset | None = None) -> Path:
    """Amplification and phase lead against ``key``: means with bootstrap bands, and for a
    sampled key the per-case values behind the binned means."""
    plt = _pyplot()
    if summary is None:
        summary = response_by_key(results, key, confidence=confidence)
    sampled = bool(summary.attrs["sampled"])
    values = summary["value"].values
    categorical = not np.issubdtype(values.dtype, np.number)
    x = np.arange(values.size, dtype=float) if categorical else values.astype(float)
    valid = _valid(results)
    figure, axes = plt.subplots(2, 1, figsize=(7.5, 7), sharex=True)
    panels = (
        (axes[0], (("amplification", CURVED_COLOUR, -0.05), ("amplification_vs_straight", "tab:green", 0.05))),
        (axes[1], (("phase_lead_wave_peak", CURVED_COLOUR, 0.0),)),
    )
    for axis, names in panels:
        for name, colour, shift in names:
            label = RESPONSES[name]
            if sampled:
                axis.plot(
                    results[key].values[valid], results[name].values[valid], ".", color=colour, alpha=0.35, ms=5, label=f"{label}: cases"
                )
                label = f"{label}: mean per bin"
            _draw_response(axis, x, summary, name, colour, label, categorical, shift)
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    axes[0].axhline(1.0, color="0.5", lw=0.8, ls="--")
    axes[0].set_ylabel("amplification (-)")
    axes[0].set_title("(a) amplification of the restoring force", loc="left", fontsize=10)
    axes[1].axhline(0.0, color="0.5", lw=0.8, ls="--")
    axes[1].set_ylabel("phase lead of the restoring force\nover Y/L at 1/Tp (periods)")
    axes[1].set_title("(b) phase lead", loc="left", fontsize=10)
    if categorical:
        axes[1].set_xticks(x, [str(v) for v in values])
        axes[1].set_xlim(-0.5, values.size - 0.5)
    axes[1].set_xlabel(_label(results[key], key))
    how = f"means over {SAMPLED_BINS} quantile bins" if sampled else "means over the cases of each value"
    figure.suptitle(
        f"{key}: {how}, {confidence:.0%} bootstrap bands ({int(valid.sum())} of {valid.size} cases valid)", fontsize=10
    )
    figure.tight_layout()
    return _save(figure, path)


# Populations drawn in the extreme-load figure, one panel each; the table lists them all.
FIGURE_POPULATIONS = 12


def extreme_loads_figure(results: xr.Dataset, path, capacity=None, fit: xr.Dataset | None = None) -> Path:
    """Per population (one panel each, at most :data:`FIGURE_POPULATIONS`): the empirical
    non-exceedance probability (Gringorten positions) of the largest restoring force of its valid
    cases and the Gumbel law fitted to them, per model."""
    import scipy.stats

    plt = _pyplot()
    if fit is None:
        fit = extreme_load_fit(results, capacity=capacity)
    index, _ = populations(results, [k for k in fit.coords if fit[k].dims == ("population",) and k != "population"] or [])
    units = results["restoring_force_max"].attrs.get("units")
    scale_factor, shown_units = _force_scale(units)
    maxima_all = results["restoring_force_max"].where(results["status"] == 0)
    models = [str(m) for m in maxima_all["model"].values]
    n_populations = fit.sizes["population"]
    shown = min(n_populations, FIGURE_POPULATIONS)
    columns = min(shown, 3)
    rows = int(math.ceil(shown / columns))
    figure, axes = plt.subplots(rows, columns, figsize=(4.6 * columns, 3.9 * rows + 0.8), squeeze=False)
    for p in range(shown):
        axis = axes.flat[p]
        members = index == p
        samples = {m: np.sort(v[np.isfinite(v)]) for m, v in ((m, maxima_all.sel(model=m).values[members]) for m in models)}
        laws = {m: (float(fit["gumbel_location"].sel(model=m, population=p)), float(fit["gumbel_scale"].sel(model=m, population=p))) for m in models}
        fitted = {m: bool(np.isfinite(laws[m][0]) and np.isfinite(laws[m][1])) for m in models}
        lows = [samples[m][0] for m in models if samples[m].size] + [laws[m][0] - 2.0 * laws[m][1] for m in models if fitted[m]]
        highs = [samples[m][-1] for m in models if samples[m].size] + [laws[m][0] + 5.0 * laws[m][1] for m in models if fitted[m]]
        grid = np.linspace(min(lows), max(highs), 300) if lows else np.array([])
        for number, model in enumerate(models):
            colour = _model_colour(model, number)
            maxima = samples[model]
            empirical = (np.arange(1, maxima.size + 1) - 0.44) / (maxima.size + 0.12)  # Gringorten positions
            axis.plot(maxima * scale_factor, empirical, "o", color=colour, ms=4, label=f"{model} (n = {maxima.size})")
            if fitted[model]:
                location, scale = laws[model]
                axis.plot(grid * scale_factor, scipy.stats.gumbel_r.cdf(grid, location, scale), color=colour, lw=1.2)
        if capacity is not None:
            axis.axvline(float(capacity) * scale_factor, color="0.3", ls=":", lw=1.2)
        axis.set_title(_population_label(fit, p), fontsize=8)
        axis.set_ylim(0.0, 1.0)
        axis.grid(alpha=0.3)
        axis.legend(fontsize=7, loc="lower right")
        axis.set_xlabel(f"largest restoring force per case ({shown_units})", fontsize=8)
        axis.set_ylabel("non-exceedance", fontsize=8)
    for axis in list(axes.flat)[shown:]:
        axis.set_visible(False)
    more = f" (the first {shown} of {n_populations})" if shown < n_populations else ""
    capacity_text = f"; dotted: capacity {float(capacity) * scale_factor:.3g} {shown_units}" if capacity is not None else ""
    figure.suptitle(f"Extreme horizontal load at the tether-top connection: Gumbel fits per population{more}{capacity_text}", fontsize=10)
    figure.tight_layout()
    return _save(figure, path)


# ------------------------------------------------------------------------------------------------
# report


def _interval_cell(summary: xr.Dataset, name: str, g: int) -> str:
    mean = float(summary[name].values[g])
    if not math.isfinite(mean):
        return "n/a"
    low, high = float(summary[f"{name}_low"].values[g]), float(summary[f"{name}_high"].values[g])
    if not (math.isfinite(low) and math.isfinite(high)):
        return f"{_number(mean)} (single case)"
    return f"{_number(mean)} [{_number(low)}, {_number(high)}]"


def _key_table(results: xr.Dataset, key: str, summary: xr.Dataset) -> list[str]:
    sampled = bool(summary.attrs["sampled"])
    head = _label(results[key], key)
    if sampled:
        head = f"{head}, bin"
    lines = [
        f"| {head} | valid / all cases | " + " | ".join(TABLE_HEADERS.values()) + " |",
        "|" + " --- |" * (2 + len(RESPONSES)),
    ]
    for g in range(summary.sizes["group"]):
        if sampled:
            value = f"{_number(summary['bin_low'].values[g])} to {_number(summary['bin_high'].values[g])}"
        else:
            value = _number(summary["value"].values[g].item(), 6)
        cells = [_interval_cell(summary, name, g) for name in RESPONSES]
        counts = f"{int(summary['valid_cases'].values[g])} / {int(summary['cases'].values[g])}"
        lines.append(f"| {value} | {counts} | " + " | ".join(cells) + " |")
    return lines


def _key_description(results: xr.Dataset, key: str) -> str:
    values = results[key].values
    label = _label(results[key], key)
    distinct = np.unique(values)
    if _is_sampled(values):
        finite = values[np.isfinite(values)]
        return f"- `{key}`, {label}: sampled, {_number(finite.min())} to {_number(finite.max())} ({distinct.size} distinct values)"
    shown = ", ".join(_number(v.item(), 6) for v in distinct)
    if distinct.size < 2:
        return f"- `{key}`, {label}: {shown} (a single value, no figure)"
    return f"- `{key}`, {label}: {shown}"


def _extreme_table(results: xr.Dataset, fit: xr.Dataset, capacity) -> list[str]:
    scale_factor, units = _force_scale(results["restoring_force_max"].attrs.get("units"))
    head = [
        "population",
        "model",
        "valid cases",
        f"Gumbel location ({units})",
        f"Gumbel scale ({units})",
        f"most probable maximum ({units})",
        f"{FRACTILE:.0%} fractile ({units})",
    ]
    if capacity is not None:
        head.append(f"P(maximum > {_number(float(capacity) * scale_factor)} {units})")
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for p in range(fit.sizes["population"]):
        for model in fit["model"].values:
            row = fit.sel(model=model, population=p)
            cells = [_population_label(fit, p), str(model), str(int(row["valid_cases"]))]
            cells += [_number(float(row[name]) * scale_factor) for name in ("gumbel_location", "gumbel_scale", "most_probable_maximum", "fractile_maximum")]
            if capacity is not None:
                cells.append(_number(float(row["exceedance_probability"]), 6))
            lines.append("| " + " | ".join(cells) + " |")
    return lines


def make_report(results: xr.Dataset, folder, swept_keys=None, capacity=None, confidence: float = 0.95) -> dict[str, Path]:
    """Write the campaign report into ``folder`` (which must exist): ``fig_<key>.png`` for each
    swept key with at least 2 distinct values, ``fig_extreme_loads.png`` and ``report.md``.

    ``swept_keys``: the parameters to report against; by default the ``swept_keys`` attribute
    of ``results`` or, without one, :func:`infer_swept_keys`. ``capacity``: a connection
    capacity in the units of ``restoring_force_max`` (N), drawn in the extreme-load figure and
    turned into an exceedance probability per model. ``confidence``: of the bootstrap intervals.

    Returns the written paths by name: ``fig_<key>``, ``fig_extreme_loads`` and ``report``.
    Raises ValueError if variables the report needs are missing (all of them named) or a swept
    key is not a coordinate along ``case``.
    """
    _check_results(results)
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"report folder {str(folder)!r} does not exist")
    keys = _swept_keys(results, swept_keys)
    if "site_method" in results.coords:
        return _site_report(results, folder, keys, capacity)
    paths: dict[str, Path] = {}
    summaries: dict[str, xr.Dataset] = {}
    for key in keys:
        if np.unique(results[key].values.astype(str)).size < 2:
            continue
        summaries[key] = response_by_key(results, key, confidence=confidence)
        paths[f"fig_{key}"] = key_figure(results, key, folder / f"fig_{key}.png", confidence=confidence, summary=summaries[key])
    fit = extreme_load_fit(results, capacity=capacity, swept_keys=keys)
    paths["fig_extreme_loads"] = extreme_loads_figure(results, folder / "fig_extreme_loads.png", capacity=capacity, fit=fit)

    status = results["status"].values
    name = results.attrs.get("campaign_name")
    lines = [f"# Campaign report: {name}" if name else "# Campaign report", ""]
    lines += [
        f"- cases: {status.size}",
        f"- diverged: {int((status != 0).sum())} (left out of every statistic below)",
        f"- intervals: {confidence:.0%} bootstrap confidence intervals of the mean over the cases",
        "",
        "## Swept parameters",
        "",
    ]
    lines += [_key_description(results, key) for key in keys] if keys else ["- none"]
    if summaries:
        lines += [
            "",
            f"Responses below: means over the valid cases with their {confidence:.0%} bootstrap intervals, "
            "all other parameters and realizations pooled; `amplification` = std(top slope) / std(Y/L) of "
            "the curved model, `amplification_vs_straight` = std(restoring force) curved / straight, "
            "`phase_lead_wave_peak` = lead of the restoring force over Y/L at 1/Tp (positive: the force first).",
        ]
    for key, summary in summaries.items():
        how = f"{SAMPLED_BINS} quantile bins of the sampled values" if summary.attrs["sampled"] else "each value"
        lines += [
            "",
            f"## Response against `{key}`",
            "",
            f"Means over the valid cases of {how}.",
            "",
            *_key_table(results, key, summary),
            "",
            f"![response against {key}]({paths[f'fig_{key}'].name})",
        ]
    lines += [
        "",
        "## Extreme restoring force",
        "",
        "Gumbel law of `restoring_force_max` per population and model, fitted to the valid cases of that population "
        "(one combination of the swept parameters: only the sea's realizations and sampled parameters vary within it).",
        "",
        *_extreme_table(results, fit, capacity),
        "",
        f"![extreme loads]({paths['fig_extreme_loads'].name})",
        "",
    ]
    paths["report"] = _write_report(folder, lines)
    return paths


# ------------------------------------------------------------------------------------------------
# site campaigns


def _site_report(results: xr.Dataset, folder: Path, keys, capacity) -> dict[str, Path]:
    """The report of a [site] campaign: per population, the long-term exceedance of the
    connection load curved against straight with bootstrap bands, each bin's share of the N-year
    exceedance, and the contour method beside it; the site's record and contours if the campaign
    folder holds ``site.nc``."""
    from ..dataset import open_results, write_netcdf
    from ..plots import contour_versus_long_term, exceedance_contributions, long_term_exceedance, site_contours
    from ..reliability.long_term import failure_probability, site_campaign_analysis

    analysis = site_campaign_analysis(results)
    paths: dict[str, Path] = {"site_analysis": write_netcdf(analysis, folder / "site_analysis.nc")}
    labels = [_population_label(analysis, p) for p in range(analysis.sizes["population"])]
    has_long_term = "n_year_load" in analysis
    has_contour = "design_load" in analysis
    if (folder / "site.nc").exists():
        site = open_results(folder / "site.nc")
        points = None
        if has_contour:
            first = analysis.isel(population=0)
            points = np.column_stack([first.contour_significant_height.values.ravel(), first.contour_zero_crossing_period.values.ravel()])
        paths["fig_site"] = site_contours(site, folder / "fig_site.png", points=points)
    if has_long_term:
        per_population = {label: analysis.isel(population=p) for p, label in enumerate(labels)}
        paths["fig_long_term"] = long_term_exceedance(per_population, folder / "fig_long_term.png", per_population if has_contour else None)
        for p, label in enumerate(labels[:FIGURE_POPULATIONS]):
            paths[f"fig_contributions_{p}"] = exceedance_contributions(analysis.isel(population=p), folder / f"fig_contributions_{p}.png")
    if has_long_term and has_contour:
        longest = float(analysis.return_period.values[-1])
        summary = xr.Dataset(
            {
                name: analysis[name].sel(return_period=longest, drop=True)
                for name in ("n_year_load", "n_year_load_low", "n_year_load_high", "design_load")
            }
        ).rename(population="configuration").assign_coords(configuration=labels)
        paths["fig_contour_vs_long_term"] = contour_versus_long_term(summary, folder / "fig_contour_vs_long_term.png")

    status = results["status"].values
    name = results.attrs.get("campaign_name")
    state = float(results.attrs["state_duration_hours"])
    lines = [f"# Campaign report: {name}" if name else "# Campaign report", ""]
    lines += [
        f"- cases: {status.size}; diverged: {int((status != 0).sum())}",
        f"- sea states of {state:g} h; {int(results.attrs.get('site_seeds', 0))} random seas each, "
        f"{float(results.attrs['simulated_window']):g} s analysed after the spin-up",
        f"- populations (one combination of {', '.join(f'`{k}`' for k in analysis.attrs['population_keys']) or 'the gridded parameters'}): "
        f"{analysis.sizes['population']}; every fit below uses the cases of one bin or contour point of one population",
        "",
    ]
    lines += [_key_description(results, key) for key in keys if key not in ("significant_height", "zero_crossing_period")]
    head = ["population", "model"]
    periods = analysis.return_period.values
    if has_long_term:
        head += [f"{p:g}-year load, long-term (MN)" for p in periods]
    if has_contour:
        head += [f"{p:g}-year load, contour (MN)" for p in periods]
    if has_long_term:
        head.append("bin with the largest share (longest return period)")
    if capacity is not None and has_long_term:
        head.append(f"annual P_f, capacity {float(capacity) / 1e6:g} MN (CoV 10 %)")
    lines += ["", "## N-year connection load", "", "| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for p, label in enumerate(labels):
        one = analysis.isel(population=p)
        reliability = failure_probability(one, capacity_median=float(capacity), capacity_cov=0.1) if capacity is not None and has_long_term else None
        for model in one.model.values:
            cells = [label, str(model)]
            if has_long_term:
                for period in periods:
                    row = one.sel(model=model, return_period=period)
                    cells.append(f"{_number(float(row.n_year_load) / 1e6)} [{_number(float(row.n_year_load_low) / 1e6)}, {_number(float(row.n_year_load_high) / 1e6)}]")
            if has_contour:
                cells += [_number(float(one.design_load.sel(model=model, return_period=period)) / 1e6) for period in periods]
            if has_long_term:
                share = one.exceedance_contribution.sel(model=model, return_period=periods[-1]).values
                if np.isfinite(share).any():
                    where = int(np.nanargmax(share))
                    cells.append(f"Hs {float(one.bin_significant_height[where]):.2f} m, Tz {float(one.bin_zero_crossing_period[where]):.2f} s ({share[where]:.0%})")
                else:
                    cells.append("n/a")
            if reliability is not None:
                cells.append(f"{float(reliability.annual_failure_probability.sel(model=model)):.2e}")
            lines.append("| " + " | ".join(cells) + " |")
    lines += [""]
    lines += [f"![{key}]({path.name})" for key, path in paths.items() if key.startswith("fig_")]
    lines += [
        "",
        "The long-term values are 90 % bootstrap intervals over the seeds of each bin; `site_analysis.nc` holds the bins' Gumbel "
        "fits, the exceedance curves, the contributions and the contour method's fractile loads.",
        "",
    ]
    paths["report"] = _write_report(folder, lines)
    return paths


def _write_report(folder: Path, lines: list[str]) -> Path:
    """``folder/report.md`` from its lines, written to a temporary name and renamed."""
    from ..dataset import atomic_output

    report = folder / "report.md"
    with atomic_output(report) as temporary:
        Path(temporary).write_text("\n".join(lines), encoding="utf-8")
    return report
