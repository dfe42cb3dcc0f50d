"""The N-year horizontal load at the tether-top connection of the paper's TLP at a real site, by
the full long-term analysis and by the environmental-contour method, curved against straight
tethers.

    python studies/long_term_reliability.py -o long_term_out --full         # 600 and 1200 m, full size
    python studies/long_term_reliability.py -o long_term_out                # a quick look (CI size)
    python studies/long_term_reliability.py --site FILE --lengths 600 2000  # any record in the format

The site: an hourly (Hs, Tz) record (default: dataset A of the environmental-contour benchmark,
``studies/data/``), fitted with virocon's OMAE2020 joint model; one-hour sea states throughout.
Long-term: the joint model in bins of 0.5 m x 0.5 s (full size) reaching where the 100-year value
is decided; a pilot of 3 one-hour JONSWAP seas per bin, row by row of Hs from the top down until the
rows below provably add less than 1 % of the 100-year exceedance (if the load grows with Hs), then
10 seas in the bins that carry 99 % of it; Gumbel short-term laws per bin; bootstrap intervals over
the seeds.
Contour: 6 points on the 100-year IFORM contour where Hs is highest, 10 seas each, the 90 %
fractile of the one-hour maximum. The connection load is the largest magnitude of the restoring
force n T dy/dz(L) of all tethers (divide by 16 for one tether); the paper's current acts.
Reliability: a connection whose median capacity is the straight model's 100-year load (lognormal,
CoV 10 %), and its annual failure probability when the tethers curve.

Writes ``site.nc``, ``long_term_<L>m.nc``, ``contour_<L>m.nc``, ``long_term_cases_<L>m.nc``,
``long_term_summary.nc``, ``fig_site.png``, ``fig_long_term.png``, ``fig_contributions_<L>m.png``,
``fig_contour_vs_long_term.png`` and ``long_term_summary.md``, and prints the table.
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import xarray as xr

import tlp_ti
from tlp_ti.dataset import CONVENTIONS, write_netcdf
from tlp_ti.plots import contour_versus_long_term, exceedance_contributions, long_term_exceedance, site_contours
from tlp_ti.reliability import long_term as lt
from tlp_ti.reliability import site

HERE = Path(__file__).resolve().parent
DEFAULT_SITE = HERE / "data" / "ec_benchmark_A.txt.gz"
RETURN_PERIOD = 100.0
CAPACITY_COV = 0.1


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", default="long_term_out")
    parser.add_argument("--site", default=str(DEFAULT_SITE), help="hourly record (benchmark format or a CSV with hs/tz columns)")
    parser.add_argument("--full", action="store_true", help="full size: fine bins, 1-hour seas, 10 seeds")
    parser.add_argument("--lengths", type=float, nargs="+", help="tether lengths in m (water depth = L + 35 m)")
    parser.add_argument("--model", default="omae2020", help="joint model: omae2020 or dnv")
    parser.add_argument("--seed", type=int, default=20261214)
    args = parser.parse_args(argv)
    size = FULL if args.full else SMALL
    lengths = args.lengths or size["lengths"]
    try:
        for length in lengths:
            tlp_ti.paper_case(**{"tether.length": length, "sea.water_depth": length + 35.0})
        states = site.read_sea_states(args.site)
        joint = site.fit_joint_model(states, args.model)
    except tlp_ti.ParameterError as error:
        print(f"long_term_reliability: error: {error}", file=sys.stderr)
        return 2

    tlp_ti.init()
    folder = Path(args.output)
    folder.mkdir(parents=True, exist_ok=True)
    site_ds = site.site_dataset(states, joint, [1.0, RETURN_PERIOD])
    write_netcdf(site_ds, folder / "site.nc")
    bins = lt.discretise(joint, RETURN_PERIOD, size["height_step"], size["period_step"], relative_left_out=size["left_out"])
    design = site.design_points(site.contour(joint, RETURN_PERIOD), size["contour_points"])
    site_contours(site_ds, folder / "fig_site.png", points=design)

    analyses, contours, rows, summaries = {}, {}, [], []
    for length in lengths:
        label = f"{length:g} m"
        base = tlp_ti.paper_case(**{"tether.length": length, "sea.water_depth": length + 35.0, "solver.node_spacing": 10.0, "sea.seed": args.seed})
        started = time.perf_counter()
        results, analysis = lt.run_long_term(
            base,
            bins,
            seeds=size["seeds"],
            pilot_seeds=size["pilot_seeds"],
            window=size["window"],
            spinup=size["spinup"],
            return_periods=[1.0, RETURN_PERIOD],
            n_bootstrap=size["bootstrap"],
            sea_seed=args.seed,
        )
        long_term_seconds = time.perf_counter() - started
        started = time.perf_counter()
        contour_results, contour = lt.run_contour(
            base,
            joint,
            [RETURN_PERIOD],
            points=size["contour_points"],
            seeds=size["seeds"],
            window=size["window"],
            spinup=size["spinup"],
            sea_seed=args.seed + 1,
        )
        contour_seconds = time.perf_counter() - started
        straight_design = float(analysis.n_year_load.sel(model="straight", return_period=RETURN_PERIOD))
        reliability = lt.failure_probability(analysis, capacity_median=straight_design, capacity_cov=CAPACITY_COV)
        # The per-case file keeps the statistics, not the decimated series kept for spectra.
        cases_file = results.drop_vars([name for name in results.data_vars if "spectral_time" in results[name].dims])
        for name, ds in ((f"long_term_{length:g}m.nc", analysis), (f"contour_{length:g}m.nc", contour), (f"long_term_cases_{length:g}m.nc", cases_file)):
            ds.attrs.setdefault("Conventions", CONVENTIONS)
            write_netcdf(ds, folder / name)
        exceedance_contributions(analysis, folder / f"fig_contributions_{length:g}m.png", RETURN_PERIOD)
        analyses[label], contours[label] = analysis, contour
        summaries.append(
            xr.Dataset(
                {
                    name: analysis[name].sel(return_period=RETURN_PERIOD, drop=True)
                    for name in ("n_year_load", "n_year_load_low", "n_year_load_high")
                }
                | {"design_load": contour.design_load.sel(return_period=RETURN_PERIOD, drop=True)}
                | {name: reliability[name] for name in ("annual_failure_probability", "reliability_index")}
            ).expand_dims(configuration=[label])
        )
        cases = int(results.sizes["case"]) + int(contour_results.sizes["case"])
        rows.append(_row(label, analysis, contour, reliability, cases, long_term_seconds, contour_seconds, results))
        print(
            f"{label}: {results.sizes['case']} long-term cases in {long_term_seconds:.0f} s, "
            f"{contour_results.sizes['case']} contour cases in {contour_seconds:.0f} s",
            flush=True,
        )
    summary = xr.concat(summaries, dim="configuration")
    summary.attrs.update(
        {
            "Conventions": CONVENTIONS,
            "title": "N-year connection load: long-term analysis and contour method, curved and straight tethers",
            "return_period_years": RETURN_PERIOD,
            "capacity": f"lognormal, median = the straight model's {RETURN_PERIOD:g}-year load, CoV {CAPACITY_COV:g}",
            "site_record": Path(args.site).name,
        }
    )
    write_netcdf(summary, folder / "long_term_summary.nc")
    long_term_exceedance(analyses, folder / "fig_long_term.png", contours)
    contour_versus_long_term(summary, folder / "fig_contour_vs_long_term.png")
    table = _table(rows, states, bins, size)
    (folder / "long_term_summary.md").write_text(table + "\n")
    print(table)
    return 0


SMALL = {
    "lengths": [300.0],
    "height_step": 2.0,
    "period_step": 2.0,
    "left_out": 0.5,
    "seeds": 4,
    "pilot_seeds": 3,
    "window": 600.0,
    "spinup": 200.0,
    "contour_points": 3,
    "bootstrap": 30,
}
FULL = {
    "lengths": [600.0, 1200.0],
    "height_step": 0.5,
    "period_step": 0.5,
    "left_out": 0.01,
    "seeds": 10,
    "pilot_seeds": 3,
    "window": 3600.0,
    "spinup": 600.0,
    "contour_points": 6,
    "bootstrap": 200,
}


def _mn(value) -> str:
    return f"{float(value) / 1e6:.2f}"


def _row(label, analysis, contour, reliability, cases, long_term_seconds, contour_seconds, results):
    def at(ds, name, model):
        return ds[name].sel(model=model, return_period=RETURN_PERIOD)

    cells = [label]
    for model in ("curved", "straight"):
        cells.append(
            f"{_mn(at(analysis, 'n_year_load', model))} [{_mn(at(analysis, 'n_year_load_low', model))}, {_mn(at(analysis, 'n_year_load_high', model))}]"
        )
    for model in ("curved", "straight"):
        cells.append(_mn(at(contour, "design_load", model)))
    curved_lt, straight_lt = (float(at(analysis, "n_year_load", m)) for m in ("curved", "straight"))
    cells.append(f"{curved_lt / straight_lt:.2f}")
    cells.append(f"{float(at(contour, 'design_load', 'curved')) / curved_lt:.2f}")
    pf = reliability.annual_failure_probability
    beta = reliability.reliability_index
    cells.append(f"{float(pf.sel(model='curved')):.1e} (beta {float(beta.sel(model='curved')):.2f})")
    cells.append(f"{float(pf.sel(model='straight')):.1e} (beta {float(beta.sel(model='straight')):.2f})")
    top = analysis.exceedance_contribution.sel(model="curved", return_period=RETURN_PERIOD)
    where = int(np.nanargmax(top.values))
    cells.append(f"Hs {float(analysis.bin_significant_height[where]):.2f} m, Tz {float(analysis.bin_zero_crossing_period[where]):.2f} s")
    cells.append(f"{cases} cases, {long_term_seconds + contour_seconds:.0f} s")
    diverged = int((results.status.values != 0).sum())
    if diverged:
        cells[-1] += f", {diverged} diverged"
    return cells


def _table(rows, states, bins, size) -> str:
    header = [
        "tether length",
        f"{RETURN_PERIOD:g}-year load, long-term, curved (MN)",
        "long-term, straight (MN)",
        "contour, curved (MN)",
        "contour, straight (MN)",
        "curved / straight (long-term)",
        "contour / long-term (curved)",
        "annual P_f of a straight-designed connection, curved tethers",
        "same, straight tethers",
        "bin with the largest share (curved)",
        "work",
    ]
    lines = [
        f"Site: {Path(states.source).name}, {states.n_states} hourly sea states ({states.years:.1f} years), "
        f"{len(bins.probability)} bins of {size['height_step']:g} m x {size['period_step']:g} s up to Hs {bins.height_edges[-1]:g} m "
        f"(probability left out {bins.total_left_out:.1e} per state, "
        f"{bins.total_left_out / site.exceedance_probability(RETURN_PERIOD, bins.state_duration):.1%} of the {RETURN_PERIOD:g}-year exceedance); "
        f"{size['window']:g} s seas after {size['spinup']:g} s of spin-up; 90 % bootstrap intervals.",
        "",
        "| " + " | ".join(header) + " |",
        "| " + " | ".join("---" for _ in header) + " |",
    ]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
