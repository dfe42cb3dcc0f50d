"""What the record bootstrap adds to the long-term study's wall time per depth, measured side by side.

    python benchmarks/bench_record_bootstrap.py [--site FILE] [--length 600] [--refits 200] [--repeats 3] [--depths 2]

One process, the engine warmed up first. Alternating, ``--repeats`` times each:

* without: ``run_long_term`` of the study's full-size analysis at one depth (0.5 m x 0.5 s bins,
  3 pilot and 10 seeds of one-hour seas, the DNV model re-weighting the same bins), its grid
  covering the fitted and the DNV model;
* with: the same with ``--refits`` refits of the record bootstrap -- the grid covering them too,
  the bins they need simulated, the three intervals computed -- plus the refits' own time divided
  by the depths that share them (``--depths``: the study runs two per site).

and, once per repeat, the rest of the study's work per depth (the analysis without the steepness
limit and the contour method), the same with or without the bootstrap.

Reports the medians, what the bootstrap adds to the long-term analysis and to the study's wall time
per depth, and writes the "record bootstrap" section of RESULTS.md.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPOSITORY = HERE.parent
sys.path.insert(0, str(REPOSITORY))

import tlp_ti  # noqa: E402
from tlp_ti.engine.runtime import processor_name  # noqa: E402
from tlp_ti.reliability import long_term as lt  # noqa: E402
from tlp_ti.reliability import record_bootstrap, site  # noqa: E402

BEGIN, END = "<!-- record bootstrap: begin -->", "<!-- record bootstrap: end -->"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--site", default=str(REPOSITORY / "studies" / "data" / "ec_benchmark_A.txt.gz"))
    parser.add_argument("--length", type=float, default=600.0)
    parser.add_argument("--refits", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--depths", type=int, default=2)
    parser.add_argument("--no-write", action="store_true", help="print only; leave RESULTS.md alone")
    args = parser.parse_args(argv)

    states = site.read_sea_states(args.site)
    joint = site.fit_joint_model(states, "omae2020")
    dnv = site.fit_joint_model(states, "dnv")
    refit_times = []
    for _ in range(args.repeats):
        started = time.perf_counter()
        models = record_bootstrap.bootstrap_joint_models(joint, args.refits, seed=1)
        refit_times.append(time.perf_counter() - started)
    tlp_ti.init()
    base = tlp_ti.paper_case(**{"tether.length": args.length, "sea.water_depth": args.length + 35.0, "solver.node_spacing": 10.0})
    options = {"seeds": 10, "pilot_seeds": 3, "window": 3600.0, "spinup": 600.0, "return_periods": [1.0, 100.0], "n_bootstrap": 200, "sea_seed": 1}
    plain_bins = lt.discretise(joint, 100.0, 0.5, 0.5, 0.01, cover=[dnv])
    full_bins = lt.discretise(joint, 100.0, 0.5, 0.5, 0.01, cover=[*record_bootstrap.grid_cover(models, 100.0), dnv])
    # Warm-up: compile the kernels for these batch sizes outside the timings.
    lt.run_long_term(base, plain_bins, seeds=3, pilot_seeds=3, window=600.0, spinup=200.0, n_bootstrap=0, rows_per_step=100, relative_bound=1.0)
    free_bins = lt.discretise(joint, 100.0, 0.5, 0.5, 0.01, steepness_limit="none")
    without, with_, rest, cases = [], [], [], {}
    for _ in range(args.repeats):
        started = time.perf_counter()
        results, _ = lt.run_long_term(base, plain_bins, joint_models={"dnv": dnv}, **options)
        without.append(time.perf_counter() - started)
        cases["without"] = int(results.sizes["case"])
        started = time.perf_counter()
        results, _ = lt.run_long_term(base, full_bins, record_models=models, joint_models={"dnv": dnv}, **options)
        with_.append(time.perf_counter() - started)
        cases["with"] = int(results.sizes["case"])
        # The rest of the study's work per depth, the same with or without the bootstrap: the
        # analysis without the steepness limit and the contour method.
        started = time.perf_counter()
        results, _ = lt.run_long_term(base, free_bins, **options)
        lt.run_contour(base, joint, [100.0], points=6, seeds=10, n_bootstrap=200)
        rest.append(time.perf_counter() - started)
        cases["rest"] = int(results.sizes["case"]) + 60
        print(f"without {without[-1]:.1f} s ({cases['without']} cases), with {with_[-1]:.1f} s ({cases['with']} cases), rest {rest[-1]:.1f} s", flush=True)
    refit = statistics.median(refit_times)
    per_depth = refit / args.depths
    base_time, with_time, rest_time = statistics.median(without), statistics.median(with_), statistics.median(rest)
    added = (with_time + per_depth - base_time) / base_time
    added_study = (with_time + per_depth - base_time) / (base_time + rest_time)
    lines = [
        BEGIN,
        f"Measured {datetime.date.today().isoformat()} on {processor_name()}, {os.cpu_count()} cores, Python {platform.python_version()}, Taichi 1.7.4 (CPU, f64). "
        f"Command: `python benchmarks/bench_record_bootstrap.py --length {args.length:g} --refits {args.refits} --repeats {args.repeats} --depths {args.depths}`.",
        "",
        "## Record bootstrap (`benchmarks/bench_record_bootstrap.py`)",
        "",
        f"The long-term analysis of the study at full size for one depth ({Path(args.site).name}, {args.length:g} m tethers, 0.5 m x 0.5 s bins, "
        "3 pilot and 10 one-hour seas, OMAE2020 with DNV beside it), with and without the record bootstrap, alternating in one process, "
        f"medians of {args.repeats}. The refits are made once per site and shared by the study's {args.depths} depths.",
        "",
        "| part | wall (s), median | all runs (s) | cases |",
        "| --- | --- | --- | --- |",
        f"| {args.refits} refits of the joint model (block bootstrap by calendar month) | {refit:.1f} | {', '.join(f'{t:.1f}' for t in refit_times)} | |",
        f"| long-term, without the record bootstrap | {base_time:.1f} | {', '.join(f'{t:.1f}' for t in without)} | {cases['without']} |",
        f"| long-term, with it (grid and bins for the refits, three intervals) | {with_time:.1f} | {', '.join(f'{t:.1f}' for t in with_)} | {cases['with']} |",
        f"| the rest of the study per depth (the analysis without the steepness limit, the contour method) | {rest_time:.1f} | {', '.join(f'{t:.1f}' for t in rest)} | {cases['rest']} |",
        "",
        f"Added per depth: to the long-term analysis ({with_time:.1f} + {refit:.1f} / {args.depths} - {base_time:.1f}) / {base_time:.1f} = **{added:.0%}**; "
        f"to the study's wall time per depth ({with_time:.1f} + {refit:.1f} / {args.depths} - {base_time:.1f}) / ({base_time:.1f} + {rest_time:.1f}) = **{added_study:.0%}** "
        f"(target <= 20 %: {'met' if added_study <= 0.2 else 'not met'} for the study, {'met' if added <= 0.2 else 'not met'} for the long-term analysis alone).",
        END,
    ]
    text = "\n".join(lines)
    print(text)
    if not args.no_write:
        path = HERE / "RESULTS.md"
        current = path.read_text()
        if BEGIN in current:
            head, rest = current.split(BEGIN, 1)
            current = head + text + rest.split(END, 1)[1]
        else:
            current = current.rstrip("\n") + "\n\n" + text + "\n"
        path.write_text(current)
    return 0 if np.isfinite(added) else 1


if __name__ == "__main__":
    sys.exit(main())
