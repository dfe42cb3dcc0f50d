"""Throughput of the coupled engine: one engine per process, one JSON line on stdout.

    python benchmarks/bench_engine.py --engine taichi --cases 2000 --nodes 60 --duration 300
    python benchmarks/bench_engine.py --precision float32 (or float64, the default)
    python benchmarks/bench_engine.py --precision both --pairs 5 --sea regular jonswap
    python benchmarks/bench_engine.py --sea jonswap --forcing both --repeats 7
    python benchmarks/bench_engine.py --sea jonswap --forcing splash-both --repeats 7

``--precision both``: single against double precision, side by side. Taichi's precision is
fixed per process (``tlp_ti.init``), so each measurement is a fresh process of this script,
float32 and float64 alternating (the order swapped every pair, so that neither always runs
first), ``--pairs`` of each per sea; the JSON line gives every run, the medians and the ratio
of the medians (float32 node updates/s over float64's), and a table goes to stderr.

``--forcing wind+drift``: the same cases with a 30 m/s NPD wind on the platform and Newman's slow
drift (the platform's packaged drift table; a random sea). ``--forcing both``: the batch with and
without them in one process, their timed runs alternating, and the ratio of the medians of their
node updates per second. ``--forcing wheeler``: the columns' drag to the instantaneous surface
(``platform.splash_zone = "wheeler"``); ``--forcing splash-both``: with against without it, as
``both`` does.

Runs the full coupled ``curved`` model (regular wave, current, Morison force on the platform,
tether drag) for ``--cases`` cases that differ in wave height, wave period and tether drag
coefficient. ``--loading`` / ``--tension-model`` switch on the tether loads and the set-down
(with ``--deep-current``: 1.5 m/s at the surface falling linearly to 0.2 m/s at 1000 m, constant
below); ``--sea jonswap`` runs a random sea (Hs 12 m, Tp 14 s) instead of the regular wave. Node updates per second = interior tether nodes x time steps x cases / wall time
of the run, the median of ``--repeats`` runs of the same packed batch in this process (packing
and the first, compiling launch are reported separately).
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np


DEEP_CURRENT = [[0.0, 1.5], [1000.0, 0.2]]


WIND_AND_DRIFT = {"wind.speed": 30.0, "wind.spectrum": "npd", "platform.drift": "newman"}
FORCINGS = {"wind+drift": WIND_AND_DRIFT, "wheeler": {"platform.splash_zone": "wheeler"}}
# --forcing X-both: the forcing each side-by-side run compares with none
SIDE_BY_SIDE = {"both": "wind+drift", "splash-both": "wheeler"}


def build_cases(
    count: int, nodes: int, loading: str = "none", tension_model: str = "constant", deep_current: bool = False, sea: str = "regular",
    wave_cutoff: float = 1e-3, forcing: str = "none",
):
    import tlp_ti

    rng = np.random.default_rng(20261213)
    options = {"solver.nodes": nodes, "tether.loading": loading, "tether.tension_model": tension_model, "tether.wave_cutoff": wave_cutoff}
    options.update(FORCINGS.get(forcing, {}))
    if deep_current:
        options["current.profile"] = DEEP_CURRENT
    if sea != "regular":
        options.update({"sea.spectrum": sea, "sea.significant_height": 12.0, "sea.peak_period": 14.0})
    base = tlp_ti.paper_case(**options)
    cases = []
    for realization in range(count):
        values = {
            "sea.wave_height": float(rng.uniform(15.0, 25.0)),
            "sea.wave_period": float(rng.uniform(12.0, 16.0)),
            "tether.drag_coefficient": float(rng.uniform(1.0, 1.5)),
        }
        if sea != "regular":
            values["sea.realization"] = realization
        cases.append(base.with_values(values))
    return cases


def _cpu_seconds() -> float:
    import resource

    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--engine", choices=("taichi", "numpy"), default="taichi")
    parser.add_argument("--cases", type=int, default=2000)
    parser.add_argument("--nodes", type=int, default=60)
    parser.add_argument("--duration", type=float, default=300.0)
    parser.add_argument("--history-interval", type=float, default=1.0)
    parser.add_argument("--arch", default="cpu")
    parser.add_argument(
        "--precision", choices=("float64", "float32", "both"), default="float64",
        help="tlp_ti.init's precision; both: float32 against float64 in alternating fresh processes",
    )
    parser.add_argument("--pairs", type=int, default=3, help="with --precision both: processes of each precision per sea")
    parser.add_argument("--loading", choices=("none", "current", "current+waves"), default="none")
    parser.add_argument("--tension-model", choices=("constant", "setdown"), default="constant")
    parser.add_argument("--deep-current", action="store_true")
    parser.add_argument("--sea", choices=("regular", "jonswap"), nargs="+", default=["regular"], help="one sea; several with --precision both")
    parser.add_argument("--wave-cutoff", type=float, default=1e-3, help="tether.wave_cutoff")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs of the batch in this process (median reported)")
    parser.add_argument(
        "--forcing", choices=("none", *FORCINGS, *SIDE_BY_SIDE), default="none",
        help="wind and slow drift on the platform (a random sea), or wheeler (the splash zone); both / splash-both: with against without, in one process",
    )
    args = parser.parse_args(argv)
    if args.precision == "both":
        return side_by_side(args, argv if argv is not None else sys.argv[1:])
    if len(args.sea) > 1:
        parser.error("several --sea values need --precision both")
    args.sea = args.sea[0]
    if args.forcing in ("wind+drift", "both") and args.sea == "regular":
        parser.error("--forcing wind+drift needs --sea jonswap (gusts ride a random sea's wave table)")
    if args.forcing in SIDE_BY_SIDE:
        return forcing_side_by_side(args, SIDE_BY_SIDE[args.forcing])

    started = time.perf_counter()
    import tlp_ti
    from tlp_ti import engine

    first_call = None
    cases = build_cases(args.cases, args.nodes, args.loading, args.tension_model, args.deep_current, args.sea, args.wave_cutoff, args.forcing)
    if args.engine == "taichi":
        tlp_ti.init(arch=args.arch, precision=args.precision)
        # The first launch compiles the kernels for fields of this batch's size (or loads them
        # from Taichi's offline cache); a short run of the same batch takes that out of the timing.
        warm = time.perf_counter()
        engine.run(engine.pack(cases, ("curved",), args.history_interval, args.history_interval))
        first_call = time.perf_counter() - warm
    import_and_init = time.perf_counter() - started - (first_call or 0.0)

    packing = time.perf_counter()
    packed = engine.pack(cases, ("curved",), args.duration, args.history_interval)
    packing = time.perf_counter() - packing
    steps_per_sample = int(packed.steps_per_sample[0])
    steps = (packed.n_samples - 1) * steps_per_sample + 1
    walls = []
    cpus = []
    for _ in range(max(1, args.repeats)):
        run_started = time.perf_counter()
        cpu_started = _cpu_seconds()
        raw = engine.run(packed, args.engine)
        walls.append(time.perf_counter() - run_started)
        cpus.append(_cpu_seconds() - cpu_started)
        assert (raw.status == 0).all(), "a benchmark case diverged"
    wall = statistics.median(walls)
    updates = (args.nodes - 1) * steps * args.cases
    print(
        json.dumps(
            {
                "engine": args.engine,
                "loading": args.loading,
                "tension_model": args.tension_model,
                "deep_current": args.deep_current,
                "sea": args.sea,
                "wave_cutoff": args.wave_cutoff,
                "arch": raw.arch,
                "precision": args.precision if args.engine == "taichi" else "float64",
                "cases": args.cases,
                "nodes": args.nodes,
                "steps": steps,
                "duration_s": args.duration,
                "time_step_s": float(packed.time_step[0]),
                "wall_s": round(wall, 4),
                "walls_s": [round(w, 4) for w in walls],
                "node_updates_per_s": updates / wall,
                # per second of CPU time of all the process's threads: what a shared machine's
                # other load changes least
                "cpu_s": [round(c, 4) for c in cpus],
                "node_updates_per_cpu_s": updates / statistics.median(cpus),
                "pack_s": round(packing, 4),
                "first_call_s": None if first_call is None else round(first_call, 4),
                "import_and_init_s": round(import_and_init, 4),
                "python": sys.version.split()[0],
                "machine": platform.machine(),
            }
        )
    )


def forcing_side_by_side(args, forced: str = "wind+drift"):
    """The batch with and without the forcing ``forced`` (wind and slow drift, or the splash
    zone), packed once each, their timed runs alternating in one process."""
    import tlp_ti
    from tlp_ti import engine
    from tlp_ti.engine.runtime import processor_name

    tlp_ti.init(arch=args.arch, precision=args.precision)
    batches, packing = {}, {}
    for forcing in ("none", forced):
        cases = build_cases(args.cases, args.nodes, args.loading, args.tension_model, args.deep_current, args.sea, args.wave_cutoff, forcing)
        engine.run(engine.pack(cases, ("curved",), args.history_interval, args.history_interval))
        started = time.perf_counter()
        batches[forcing] = engine.pack(cases, ("curved",), args.duration, args.history_interval)
        packing[forcing] = time.perf_counter() - started
    packed = batches["none"]
    steps = (packed.n_samples - 1) * int(packed.steps_per_sample[0]) + 1
    updates = (args.nodes - 1) * steps * args.cases
    rates = {"none": [], forced: []}
    for repeat in range(max(1, args.repeats)):
        order = ("none", forced) if repeat % 2 == 0 else (forced, "none")
        for forcing in order:
            started = time.perf_counter()
            raw = engine.run(batches[forcing], args.engine)
            rates[forcing].append(updates / (time.perf_counter() - started))
            assert (raw.status == 0).all(), "a benchmark case diverged"
    medians = {forcing: statistics.median(values) for forcing, values in rates.items()}
    report = {
        "mode": f"{forced} against none", "processor": processor_name(), "sea": args.sea, "cases": args.cases,
        "nodes": args.nodes, "duration_s": args.duration, "precision": args.precision, "node_updates_per_s": rates,
        "median": medians, "cost_ratio": medians["none"] / medians[forced], "pack_s": packing,
        "elements": {forcing: int(batch.elements.shape[1]) for forcing, batch in batches.items()},
    }
    print(
        f"{args.sea}: without {medians['none']:.3g}, with {forced} {medians[forced]:.3g} node updates/s "
        f"(medians of {len(rates['none'])}); cost per node update with / without = {report['cost_ratio']:.3f}; "
        f"packing {packing['none']:.2f} s / {packing[forced]:.2f} s",
        file=sys.stderr,
    )
    print(json.dumps(report))


def _child_arguments(argv, precision: str, sea: str) -> list[str]:
    """This run's command line for one fresh process: one precision, one sea, no --pairs."""
    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("--precision")
    parser.add_argument("--pairs")
    parser.add_argument("--sea", nargs="+")
    unused, rest = parser.parse_known_args(argv)
    return [*rest, "--precision", precision, "--sea", sea]


def side_by_side(args, argv):
    from tlp_ti.engine.runtime import processor_name

    script = str(Path(__file__).resolve())
    report = {"mode": "float32 against float64", "processor": processor_name(), "cases": args.cases, "nodes": args.nodes, "duration_s": args.duration, "seas": {}}
    for sea in args.sea:
        runs = {"float32": [], "float64": []}
        for pair in range(max(1, args.pairs)):
            order = ("float32", "float64") if pair % 2 == 0 else ("float64", "float32")
            for precision in order:
                done = subprocess.run([sys.executable, script, *_child_arguments(argv, precision, sea)], capture_output=True, text=True, check=True)
                runs[precision].append(json.loads(done.stdout.strip().splitlines()[-1]))
        medians = {p: statistics.median(r["node_updates_per_s"] for r in runs[p]) for p in runs}
        cpu_medians = {p: statistics.median(r["node_updates_per_cpu_s"] for r in runs[p]) for p in runs}
        report["seas"][sea] = {
            "node_updates_per_s": {p: [r["node_updates_per_s"] for r in runs[p]] for p in runs},
            "median": medians,
            "ratio": medians["float32"] / medians["float64"],
            "node_updates_per_cpu_s": {p: [r["node_updates_per_cpu_s"] for r in runs[p]] for p in runs},
            "cpu_median": cpu_medians,
            "cpu_ratio": cpu_medians["float32"] / cpu_medians["float64"],
            # each pair's two processes ran back to back, under much the same load
            "pair_ratios": [a["node_updates_per_s"] / b["node_updates_per_s"] for a, b in zip(runs["float32"], runs["float64"])],
            "first_call_s": {p: [r["first_call_s"] for r in runs[p]] for p in runs},
        }
        print(
            f"{sea}: float32 {medians['float32']:.3g}, float64 {medians['float64']:.3g} node updates/s (medians of "
            f"{len(runs['float32'])}); float32 / float64 = {medians['float32'] / medians['float64']:.2f} "
            f"(per CPU second: {cpu_medians['float32'] / cpu_medians['float64']:.2f})",
            file=sys.stderr,
        )
    print(json.dumps(report))


if __name__ == "__main__":
    main()
