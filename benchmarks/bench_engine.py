"""Throughput of the coupled engine: one engine per process, one JSON line on stdout.

    python benchmarks/bench_engine.py --engine taichi --cases 2000 --nodes 60 --duration 300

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
import sys
import time

import numpy as np


DEEP_CURRENT = [[0.0, 1.5], [1000.0, 0.2]]


def build_cases(count: int, nodes: int, loading: str = "none", tension_model: str = "constant", deep_current: bool = False, sea: str = "regular", wave_cutoff: float = 1e-3):
    import tlp_ti

    rng = np.random.default_rng(20261213)
    options = {"solver.nodes": nodes, "tether.loading": loading, "tether.tension_model": tension_model, "tether.wave_cutoff": wave_cutoff}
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


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--engine", choices=("taichi", "numpy"), default="taichi")
    parser.add_argument("--cases", type=int, default=2000)
    parser.add_argument("--nodes", type=int, default=60)
    parser.add_argument("--duration", type=float, default=300.0)
    parser.add_argument("--history-interval", type=float, default=1.0)
    parser.add_argument("--arch", default="cpu")
    parser.add_argument("--loading", choices=("none", "current", "current+waves"), default="none")
    parser.add_argument("--tension-model", choices=("constant", "setdown"), default="constant")
    parser.add_argument("--deep-current", action="store_true")
    parser.add_argument("--sea", choices=("regular", "jonswap"), default="regular")
    parser.add_argument("--wave-cutoff", type=float, default=1e-3, help="tether.wave_cutoff")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs of the batch in this process (median reported)")
    args = parser.parse_args(argv)

    started = time.perf_counter()
    import tlp_ti
    from tlp_ti import engine

    first_call = None
    cases = build_cases(args.cases, args.nodes, args.loading, args.tension_model, args.deep_current, args.sea, args.wave_cutoff)
    if args.engine == "taichi":
        tlp_ti.init(arch=args.arch)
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
    for _ in range(max(1, args.repeats)):
        run_started = time.perf_counter()
        raw = engine.run(packed, args.engine)
        walls.append(time.perf_counter() - run_started)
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
                "cases": args.cases,
                "nodes": args.nodes,
                "steps": steps,
                "duration_s": args.duration,
                "time_step_s": float(packed.time_step[0]),
                "wall_s": round(wall, 4),
                "walls_s": [round(w, 4) for w in walls],
                "node_updates_per_s": updates / wall,
                "pack_s": round(packing, 4),
                "first_call_s": None if first_call is None else round(first_call, 4),
                "import_and_init_s": round(import_and_init, 4),
                "python": sys.version.split()[0],
                "machine": platform.machine(),
            }
        )
    )


if __name__ == "__main__":
    main()
