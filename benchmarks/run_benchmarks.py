"""Run the engine benchmarks side by side and write benchmarks/RESULTS.md.

    python benchmarks/run_benchmarks.py [--repeats 3] [--cases 2000] [--nodes 60] [--duration 300]

Each measurement is a fresh process (one engine per process). Taichi and numpy runs alternate,
so that both see the same machine load; the report gives medians and the ratio of medians.
Compile time is measured twice: with an empty Taichi offline cache (first process) and with the
cache that process left (second process).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent


def measure(engine: str, args, environment) -> dict:
    command = [
        sys.executable,
        str(HERE / "bench_engine.py"),
        "--engine",
        engine,
        "--cases",
        str(args.cases),
        "--nodes",
        str(args.nodes),
        "--duration",
        str(args.duration),
    ]
    done = subprocess.run(command, capture_output=True, text=True, env=environment, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cases", type=int, default=2000)
    parser.add_argument("--nodes", type=int, default=60)
    parser.add_argument("--duration", type=float, default=300.0)
    parser.add_argument("--output", default=str(HERE / "RESULTS.md"))
    args = parser.parse_args(argv)

    with tempfile.TemporaryDirectory() as cache:
        environment = dict(os.environ, TI_OFFLINE_CACHE_FILE_PATH=cache)
        taichi_runs, numpy_runs = [], []
        for _ in range(args.repeats):
            taichi_runs.append(measure("taichi", args, environment))
            numpy_runs.append(measure("numpy", args, environment))
            print(taichi_runs[-1], numpy_runs[-1], sep="\n", flush=True)
    cold, warm = taichi_runs[0]["first_call_s"], taichi_runs[1]["first_call_s"] if len(taichi_runs) > 1 else None
    taichi_rate = statistics.median(r["node_updates_per_s"] for r in taichi_runs)
    numpy_rate = statistics.median(r["node_updates_per_s"] for r in numpy_runs)
    taichi_wall = statistics.median(r["wall_s"] for r in taichi_runs)
    numpy_wall = statistics.median(r["wall_s"] for r in numpy_runs)
    today = datetime.date.today().isoformat()
    run = taichi_runs[0]
    lines = [
        "# Benchmark results",
        "",
        f"Measured {today} on {cpu_name()}, {os.cpu_count()} cores, Python {run['python']}, "
        f"Taichi 1.7.4 (CPU, f64), numpy {__import__('numpy').__version__}. Command: "
        f"`python benchmarks/run_benchmarks.py --repeats {args.repeats} --cases {args.cases} --nodes {args.nodes} "
        f"--duration {args.duration:g}`.",
        "",
        "## Coupled engine (`benchmarks/bench_engine.py`)",
        "",
        f"Full coupled `curved` model: {args.cases} cases (wave height 15-25 m, period 12-16 s, tether Cd 1.0-1.5), "
        f"{args.nodes} segments, {args.duration:g} s simulated, {run['steps']} steps of {run['time_step_s']:.4f} s, "
        "regular wave, current, Morison drag and inertia on 10 platform elements, tether drag. "
        "Node updates = interior nodes x steps x cases. "
        f"Medians of {args.repeats} runs per engine, Taichi and numpy alternating in fresh processes.",
        "",
        "| engine | wall (s), median | node updates / s, median | all runs (node updates / s) |",
        "| --- | --- | --- | --- |",
        f"| taichi (cpu, 2 threads) | {taichi_wall:.2f} | {taichi_rate:.3g} | "
        + ", ".join(f"{r['node_updates_per_s']:.3g}" for r in taichi_runs)
        + " |",
        f"| numpy (vectorised over cases) | {numpy_wall:.2f} | {numpy_rate:.3g} | "
        + ", ".join(f"{r['node_updates_per_s']:.3g}" for r in numpy_runs)
        + " |",
        "",
        f"Taichi / numpy: **{taichi_rate / numpy_rate:.1f}x** (ratio of medians). Targets: >= 3e8 node updates/s "
        f"and >= 10x numpy: {'met' if taichi_rate >= 3e8 and taichi_rate / numpy_rate >= 10 else 'NOT met'}.",
        "",
        "Start-up of a Taichi process (the first launch, which compiles the kernels for the batch's field sizes):",
        "",
        f"- empty offline cache (first process): {cold:.2f} s",
        f"- second process, kernels from the offline cache: {warm:.2f} s" if warm is not None else "",
        f"- import of tlp_ti and `tlp_ti.init()`: {run['import_and_init_s']:.2f} s; packing {args.cases} cases: {run['pack_s']:.2f} s",
        "",
        "CUDA: no GPU machine was lent for this measurement; CI and these figures are CPU only.",
        "",
    ]
    Path(args.output).write_text("\n".join(line for line in lines if line is not None) + "\n")
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
