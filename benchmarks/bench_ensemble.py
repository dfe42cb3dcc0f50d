"""Random-sea ensemble in statistics mode: wall time and peak memory, one JSON line.

    python benchmarks/bench_ensemble.py [--cases 1000] [--duration 10800] [--nodes 60] [--engine taichi] [--fatigue]
                                        [--memory-budget MIB] [--statistics]

JONSWAP (Hs 12 m, Tp 14 s) sea, a different realization per case, curved and straight models,
statistics only (no time histories); ``--fatigue`` also counts the top connection's rainflow
cycles at every time step; ``--memory-budget`` sets simulate's ``memory_budget`` (MiB);
``--statistics`` also computes the per-case random-sea statistics a campaign's chunk computes
(``random_sea_statistics(ds, spinup=300)``), inside the timing. Reports the wall time of the
whole ``simulate`` call (with the statistics if asked), the wall time spent synthesising the waves
(FFT; the cases' tables are made on several threads) and the peak resident memory of the process.
"""

from __future__ import annotations

import argparse
import json
import resource
import time


def covered(intervals) -> float:
    """Length of the union of (start, end) intervals."""
    total, reach = 0.0, -float("inf")
    for start, end in sorted(intervals):
        if end > reach:
            total += end - max(start, reach)
            reach = end
    return total


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=1000)
    parser.add_argument("--duration", type=float, default=10800.0)
    parser.add_argument("--nodes", type=int, default=60)
    parser.add_argument("--engine", choices=("taichi", "numpy"), default="taichi")
    parser.add_argument("--fatigue", action="store_true", help="count rainflow cycles of the top slope at every step")
    parser.add_argument("--memory-budget", type=float, help="simulate's memory_budget in MiB (default: simulate's)")
    parser.add_argument("--statistics", action="store_true", help="also the per-case random-sea statistics, as a campaign chunk")
    args = parser.parse_args(argv)
    budget = {} if args.memory_budget is None else {"memory_budget": int(args.memory_budget * 2**20)}

    import tlp_ti
    from tlp_ti import engine
    from tlp_ti.engine import batch as packing

    if args.engine == "taichi":
        tlp_ti.init()
    base = tlp_ti.paper_case(
        **{"sea.spectrum": "jonswap", "sea.significant_height": 12.0, "sea.peak_period": 14.0, "solver.nodes": args.nodes}
    )
    cases = [base.with_values({"sea.realization": r}) for r in range(args.cases)]
    if args.engine == "taichi":
        # Compile for the fields of one sub-batch outside the timing, as a long campaign would.
        batch = engine.cases_per_batch(cases, ("curved", "straight"), args.duration, 0.5, history=False, **budget)
        tlp_ti.simulate(cases[:batch], duration=10.0, history_interval=0.5, history=False, fatigue=args.fatigue)

    # the cases' tables are synthesised on several threads: the wall time they take is the union
    # of the calls' intervals, not their sum
    synthesis_intervals = []
    original = packing._wave_table

    def timed_wave_table(*arguments):
        started = time.perf_counter()
        table = original(*arguments)
        synthesis_intervals.append((started, time.perf_counter()))
        return table

    packing._wave_table = timed_wave_table
    started = time.perf_counter()
    ds = tlp_ti.simulate(
        cases, duration=args.duration, history_interval=0.5, history=False, spinup=300.0, engine=args.engine, fatigue=args.fatigue,
        **budget,
    )
    if args.statistics:
        from tlp_ti.analysis import random_sea_statistics

        random_sea_statistics(ds, spinup=300.0)
    wall = time.perf_counter() - started
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    steps = int(round(args.duration / float(ds.solver_time_step[0])))
    print(
        json.dumps(
            {
                "engine": args.engine,
                "fatigue": args.fatigue,
                "statistics": args.statistics,
                "memory_budget_mib": args.memory_budget,
                "cases": args.cases,
                "models": 2,
                "nodes": args.nodes,
                "duration_s": args.duration,
                "steps": steps,
                "wall_s": round(wall, 2),
                "wave_synthesis_s": round(covered(synthesis_intervals), 2),
                "peak_memory_bytes": peak,
                "diverged": int(ds.status.sum()),
                "node_updates_per_s": (args.nodes - 1) * steps * args.cases / wall,
            }
        )
    )


if __name__ == "__main__":
    main()
