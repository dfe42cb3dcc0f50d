"""A campaign through ``tlp-ti run`` against ``simulate`` of the same cases, side by side.

    python benchmarks/bench_campaign.py [--cases 1000] [--duration 10800] [--chunk-size 200] [--repeats 3]

The cases of ``bench_ensemble.py`` (JONSWAP Hs 12 m, Tp 14 s, one realization per case, 600 m, 60
segments, curved and straight, statistics only after 300 s) written as a campaign file and run by
``tlp-ti run`` in a fresh process, alternating with ``bench_ensemble.py`` in a fresh process.
Each run's wall time (process start to end, imports included, for both) and peak resident memory
are printed as one JSON line per run, then the medians and their ratio.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent

CAMPAIGN = """
[campaign]
name = "benchmark"
seed = 0
duration = {duration}
spinup = 300.0

[sea]
spectrum = "jonswap"
significant_height = 12.0
peak_period = 14.0
realizations = {cases}

[solver]
nodes = {nodes}
"""


def timed(command, environment) -> tuple[float, int, str]:
    """Wall time and peak resident memory (bytes, GNU time's maximum resident set size) of a
    command run in a fresh process, and its output."""
    started = time.perf_counter()
    done = subprocess.run(["/usr/bin/time", "-f", "peak_kb=%M", *command], capture_output=True, text=True, env=environment)
    wall = time.perf_counter() - started
    if done.returncode != 0:
        raise SystemExit(f"{command[1:3]} failed:\n{done.stderr[-2000:]}")
    peak_kb = int(done.stderr.strip().splitlines()[-1].partition("peak_kb=")[2])
    return wall, peak_kb * 1024, done.stdout


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=1000)
    parser.add_argument("--duration", type=float, default=10800.0)
    parser.add_argument("--nodes", type=int, default=60)
    parser.add_argument("--chunk-size", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join([str(HERE.parent), os.environ.get("PYTHONPATH", "")]))
    runs = {"campaign": [], "simulate": []}
    with tempfile.TemporaryDirectory() as folder:
        campaign = Path(folder) / "benchmark.toml"
        campaign.write_text(CAMPAIGN.format(duration=args.duration, cases=args.cases, nodes=args.nodes))
        for repeat in range(args.repeats):
            out = Path(folder) / f"run-{repeat}"
            command = [sys.executable, "-m", "tlp_ti", "run", str(campaign), "-o", str(out), "--chunk-size", str(args.chunk_size), "--no-progress"]
            wall, peak, _ = timed(command, environment)
            runs["campaign"].append({"wall_s": round(wall, 2), "peak_memory_bytes": peak})
            print(json.dumps({"run": "campaign", "repeat": repeat, **runs["campaign"][-1]}), flush=True)
            command = [sys.executable, str(HERE / "bench_ensemble.py"), "--cases", str(args.cases), "--duration", str(args.duration), "--nodes", str(args.nodes)]
            wall, peak, output = timed(command, environment)
            result = json.loads(output.strip().splitlines()[-1])
            runs["simulate"].append({"wall_s": round(wall, 2), "simulate_s": result["wall_s"], "peak_memory_bytes": peak})
            print(json.dumps({"run": "simulate", "repeat": repeat, **runs["simulate"][-1]}), flush=True)
    campaign_wall = statistics.median(r["wall_s"] for r in runs["campaign"])
    simulate_wall = statistics.median(r["wall_s"] for r in runs["simulate"])
    print(
        json.dumps(
            {
                "cases": args.cases,
                "duration_s": args.duration,
                "chunk_size": args.chunk_size,
                "campaign_wall_s_median": campaign_wall,
                "simulate_process_wall_s_median": simulate_wall,
                "campaign_over_simulate": round(campaign_wall / simulate_wall, 3),
                "campaign_peak_memory_bytes_max": max(r["peak_memory_bytes"] for r in runs["campaign"]),
                "simulate_peak_memory_bytes_max": max(r["peak_memory_bytes"] for r in runs["simulate"]),
            }
        )
    )


if __name__ == "__main__":
    main()
