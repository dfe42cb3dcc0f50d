"""Cost per node update of the tether loads and the set-down against the paper's model, side by side.

    python benchmarks/bench_tether_loads.py [--repeats 3] [--cases 500] [--nodes 60] [--duration 300] [--write]

Each measurement is a fresh process running benchmarks/bench_engine.py (the full coupled curved
model); the configurations alternate within each repeat, so that all see the same machine load.
Reported: the median node updates per second of each configuration and its cost per node update
relative to the paper's model (median of the per-repeat ratios). Targets: ``tether.loading =
"current"`` at most 1.3x, ``"current+waves"`` at most 2x. ``--write`` replaces this benchmark's
section of benchmarks/RESULTS.md.
"""

from __future__ import annotations

import argparse
import datetime
import json
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
SECTION = "## Tether loads and set-down (`benchmarks/bench_tether_loads.py`)"
CONFIGURATIONS = {
    "paper model": [],
    "current (deep sheared profile)": ["--loading", "current", "--deep-current"],
    "current+waves, regular wave": ["--loading", "current+waves", "--deep-current"],
    "set-down": ["--tension-model", "setdown"],
    "current+waves + set-down": ["--loading", "current+waves", "--deep-current", "--tension-model", "setdown"],
    "paper model, JONSWAP": ["--sea", "jonswap"],
    "current+waves, JONSWAP": ["--sea", "jonswap", "--loading", "current+waves", "--deep-current"],
    "current+waves, JONSWAP, wave_cutoff 1e-2": ["--sea", "jonswap", "--loading", "current+waves", "--deep-current", "--wave-cutoff", "1e-2"],
}
TARGETS = {"current (deep sheared profile)": 1.3, "current+waves, regular wave": 2.0, "current+waves, JONSWAP": 2.0}
BASELINE = {name: "paper model, JONSWAP" for name in CONFIGURATIONS if "JONSWAP" in name}


def measure(extra, args) -> dict:
    command = [sys.executable, str(HERE / "bench_engine.py"), "--cases", str(args.cases), "--nodes", str(args.nodes), "--duration", str(args.duration), *extra]
    done = subprocess.run(command, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cases", type=int, default=500)
    parser.add_argument("--nodes", type=int, default=60)
    parser.add_argument("--duration", type=float, default=300.0)
    parser.add_argument("--write", action="store_true")
    args = parser.parse_args(argv)
    rates = {name: [] for name in CONFIGURATIONS}
    for repeat in range(args.repeats):
        for name, extra in CONFIGURATIONS.items():
            result = measure(extra, args)
            rates[name].append(result["node_updates_per_s"])
            print(f"repeat {repeat}: {name}: {result['node_updates_per_s']:.3e} node updates/s", file=sys.stderr)
    lines = [
        SECTION,
        "",
        f"{datetime.date.today().isoformat()}, {_cpu()} ({_cores()} cores), {args.cases} cases x {args.nodes} nodes x {args.duration:g} s, "
        f"curved model, f64, {args.repeats} alternating fresh processes per configuration.",
        "",
        "| configuration | node updates/s (median) | cost per node update vs its baseline (median of ratios) | target |",
        "| --- | --- | --- | --- |",
    ]
    for name in CONFIGURATIONS:
        baseline = BASELINE.get(name, "paper model")
        ratios = [base / rate for base, rate in zip(rates[baseline], rates[name])]
        target = TARGETS.get(name)
        verdict = "" if target is None else f"<= {target:g}x: {'met' if statistics.median(ratios) <= target else 'NOT met'}"
        lines.append(f"| {name} (vs {baseline}) | {statistics.median(rates[name]):.3e} | {statistics.median(ratios):.2f}x | {verdict} |")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.write:
        results = HERE / "RESULTS.md"
        current = results.read_text()
        if SECTION in current:
            before, _, after = current.partition(SECTION)
            following = after.find("\n## ")
            current = before + text + (after[following + 1 :] if following >= 0 else "")
        else:
            current = current.rstrip("\n") + "\n\n" + text
        results.write_text(current)


def _cpu() -> str:
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return "unknown CPU"


def _cores() -> int:
    import os

    return len(os.sched_getaffinity(0))


if __name__ == "__main__":
    main()
