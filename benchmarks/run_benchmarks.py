"""Run the benchmarks side by side and write their sections of benchmarks/RESULTS.md.

    python benchmarks/run_benchmarks.py --suite engine [--repeats 3] [--cases 2000] [--nodes 60] [--duration 300]
    python benchmarks/run_benchmarks.py --suite ensemble [--repeats 3]

Each measurement is a fresh process (one engine per process). Taichi and numpy runs alternate,
so that both see the same machine load; the report gives medians and the ratio of medians.
Engine suite: compile time is measured twice, with an empty Taichi offline cache (first process)
and with the cache that process left (second process). Ensemble suite: 1000 cases x 3 h of
JONSWAP sea, both models, statistics only, against the targets (120 s, 2 GB), and Taichi against
numpy on the same sea for 1000 cases x 15 min.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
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
        # a Taichi run lasts about a second, so each process times it several times; numpy's ten
        # seconds once
        "--repeats",
        str(args.runs_per_process if engine == "taichi" else 1),
    ]
    done = subprocess.run(command, capture_output=True, text=True, env=environment, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def cpu_name() -> str:
    sys.path.insert(0, str(HERE.parent))
    from tlp_ti.engine.runtime import processor_name

    return processor_name()


def measure_ensemble(engine: str, cases: int, duration: float) -> dict:
    command = [sys.executable, str(HERE / "bench_ensemble.py"), "--engine", engine, "--cases", str(cases), "--duration", str(duration)]
    done = subprocess.run(command, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def write_section(path: Path, name: str, lines: list[str]):
    """Replace the section between this suite's markers in RESULTS.md (other sections stay)."""
    begin, end = f"<!-- {name}: begin -->", f"<!-- {name}: end -->"
    text = path.read_text() if path.exists() else "# Benchmark results\n"
    block = "\n".join([begin, *lines, end])
    if begin in text and end in text:
        text = text[: text.index(begin)] + block + text[text.index(end) + len(end) :]
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    path.write_text(text)


def ensemble_suite(args):
    today = datetime.date.today().isoformat()
    target = [measure_ensemble("taichi", 1000, 10800.0) for _ in range(args.repeats)]
    for run in target:
        print(run, flush=True)
    pairs = []
    for _ in range(args.repeats):
        pairs.append((measure_ensemble("taichi", 1000, 900.0), measure_ensemble("numpy", 1000, 900.0)))
        print(*pairs[-1], sep="\n", flush=True)
    wall = statistics.median(r["wall_s"] for r in target)
    memory = statistics.median(r["peak_memory_bytes"] for r in target) / 2**30
    synthesis = statistics.median(r["wave_synthesis_s"] for r in target)
    taichi_wall = statistics.median(p[0]["wall_s"] for p in pairs)
    numpy_wall = statistics.median(p[1]["wall_s"] for p in pairs)
    lines = [
        "## Random-sea ensemble (`benchmarks/bench_ensemble.py`)",
        "",
        f"Measured {today} on {cpu_name()}, {os.cpu_count()} cores. JONSWAP Hs 12 m, Tp 14 s, one realization per case, "
        "curved and straight models, 60 segments, statistics only (history_interval 0.5 s, statistics after 300 s), "
        f"Taichi CPU f64. Medians of {args.repeats} runs, each a fresh process; the kernels were compiled before the timing.",
        "",
        "| run | wall (s), median | peak memory (GiB), median | wave synthesis (s) | all walls (s) |",
        "| --- | --- | --- | --- | --- |",
        f"| taichi, 1000 cases x 3 h | {wall:.1f} | {memory:.2f} | {synthesis:.1f} | "
        + ", ".join(f"{r['wall_s']:.1f}" for r in target)
        + " |",
        f"| taichi, 1000 cases x 15 min | {taichi_wall:.1f} | {statistics.median(p[0]['peak_memory_bytes'] for p in pairs) / 2**30:.2f} | "
        f"{statistics.median(p[0]['wave_synthesis_s'] for p in pairs):.1f} | " + ", ".join(f"{p[0]['wall_s']:.1f}" for p in pairs) + " |",
        f"| numpy, 1000 cases x 15 min, same sea | {numpy_wall:.1f} | {statistics.median(p[1]['peak_memory_bytes'] for p in pairs) / 2**30:.2f} | "
        f"{statistics.median(p[1]['wave_synthesis_s'] for p in pairs):.1f} | " + ", ".join(f"{p[1]['wall_s']:.1f}" for p in pairs) + " |",
        "",
        f"Targets for 1000 cases x 3 h: <= 120 s wall and <= 2 GB peak memory: "
        f"{'met' if wall <= 120 and memory * 2**30 <= 2e9 else 'NOT met'} ({wall:.1f} s, {memory * 2**30 / 1e9:.2f} GB). "
        f"The wave synthesis (FFT of every case's sea) takes {100 * synthesis / wall:.0f} % of the run. "
        f"Taichi / numpy on the same sea: {numpy_wall / taichi_wall:.1f}x (ratio of median walls).",
        "",
    ]
    write_section(Path(args.output), "ensemble", lines)
    print(f"wrote {args.output}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", choices=("engine", "ensemble"), default="engine")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cases", type=int, default=2000)
    parser.add_argument("--nodes", type=int, default=60)
    parser.add_argument("--duration", type=float, default=300.0)
    parser.add_argument("--runs-per-process", type=int, default=3, help="timed Taichi runs in each process (their median counts)")
    parser.add_argument("--output", default=str(HERE / "RESULTS.md"))
    args = parser.parse_args(argv)
    if args.suite == "ensemble":
        return ensemble_suite(args)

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
        f"Measured {today} on {cpu_name()}, {os.cpu_count()} cores, Python {run['python']}, "
        f"Taichi 1.7.4 (CPU, f64), numpy {__import__('numpy').__version__}. Command: "
        f"`python benchmarks/run_benchmarks.py --repeats {args.repeats} --runs-per-process {args.runs_per_process} --cases {args.cases} --nodes {args.nodes} "
        f"--duration {args.duration:g}`.",
        "",
        "## Coupled engine (`benchmarks/bench_engine.py`)",
        "",
        f"Full coupled `curved` model: {args.cases} cases (wave height 15-25 m, period 12-16 s, tether Cd 1.0-1.5), "
        f"{args.nodes} segments, {args.duration:g} s simulated, {run['steps']} steps of {run['time_step_s']:.4f} s, "
        "regular wave, current, Morison drag and inertia on 10 platform elements, tether drag. "
        "Node updates = interior nodes x steps x cases. "
        f"Medians of {args.repeats} fresh processes per engine, Taichi and numpy alternating; each Taichi process "
        f"times the batch {args.runs_per_process} times and reports the median.",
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
        f"Taichi / numpy: **{taichi_rate / numpy_rate:.1f}x** (ratio of medians). Targets: >= 1e9 node updates/s: "
        f"{'met' if taichi_rate >= 1e9 else 'NOT met'}; >= 20x numpy: {'met' if taichi_rate / numpy_rate >= 20 else 'NOT met'} "
        f"(the first targets, 3e8 and 10x: {'met' if taichi_rate >= 3e8 and taichi_rate / numpy_rate >= 10 else 'NOT met'}).",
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
    write_section(Path(args.output), "engine", [line for line in lines if line is not None])
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
