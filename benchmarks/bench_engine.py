"""Throughput of the coupled engine: one engine per process, one JSON line on stdout.

    python benchmarks/bench_engine.py --engine taichi --cases 2000 --nodes 60 --duration 300

Runs the full coupled ``curved`` model (regular wave, current, Morison force on the platform,
tether drag) for ``--cases`` cases that differ in wave height, wave period and tether drag
coefficient. Node updates per second = interior tether nodes x time steps x cases / wall time
of the run (packing and the first, compiling launch are reported separately).
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time

import numpy as np


def build_cases(count: int, nodes: int):
    import tlp_ti

    rng = np.random.default_rng(20261213)
    base = tlp_ti.paper_case(**{"solver.nodes": nodes})
    return [
        base.with_values(
            {
                "sea.wave_height": float(rng.uniform(15.0, 25.0)),
                "sea.wave_period": float(rng.uniform(12.0, 16.0)),
                "tether.drag_coefficient": float(rng.uniform(1.0, 1.5)),
            }
        )
        for _ in range(count)
    ]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--engine", choices=("taichi", "numpy"), default="taichi")
    parser.add_argument("--cases", type=int, default=2000)
    parser.add_argument("--nodes", type=int, default=60)
    parser.add_argument("--duration", type=float, default=300.0)
    parser.add_argument("--history-interval", type=float, default=1.0)
    parser.add_argument("--arch", default="cpu")
    args = parser.parse_args(argv)

    started = time.perf_counter()
    import tlp_ti
    from tlp_ti import engine

    first_call = None
    cases = build_cases(args.cases, args.nodes)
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
    run_started = time.perf_counter()
    raw = engine.run(packed, args.engine)
    wall = time.perf_counter() - run_started
    assert (raw.status == 0).all(), "a benchmark case diverged"
    updates = (args.nodes - 1) * steps * args.cases
    print(
        json.dumps(
            {
                "engine": args.engine,
                "arch": raw.arch,
                "cases": args.cases,
                "nodes": args.nodes,
                "steps": steps,
                "duration_s": args.duration,
                "time_step_s": float(packed.time_step[0]),
                "wall_s": round(wall, 4),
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
