"""Command line: ``tlp-ti paper -o DIR``. A thin layer over the Python API.

Exit codes: 0 done, 2 bad input (nothing written), 1 any other failure.
"""

from __future__ import annotations

import argparse
import ast
import math
import sys
from pathlib import Path

from .errors import ParameterError

EXIT_BAD_INPUT = 2


def parse_value(text: str):
    """``--set`` values: numbers, true/false, inf, quoted or bare strings."""
    lowered = text.strip().lower()
    if lowered in ("true", "false"):
        return lowered == "true"
    if lowered in ("inf", "+inf", "infinity"):
        return math.inf
    if lowered in ("nan", "-inf"):
        return float(lowered)
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


def parse_overrides(items) -> dict:
    overrides = {}
    for item in items or ():
        key, separator, value = item.partition("=")
        if not separator or not key.strip():
            raise ParameterError("--set", item, "of the form section.name=value")
        overrides[key.strip()] = parse_value(value)
    return overrides


def _parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = argparse.ArgumentParser(prog="tlp-ti", description="Coupled tether/platform surge of tension-leg platforms.")
    parser.add_argument("--version", action="version", version=f"tlp_ti {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)
    paper = commands.add_parser("paper", help="run the case of Simiu & Carasso (1985) and write DIR/paper_1985.nc")
    paper.add_argument("-o", "--output", default="paper_out", help="output folder (created if missing)")
    paper.add_argument("--duration", type=float, default=270.0, help="simulated time in s (paper: 270)")
    paper.add_argument("--history-interval", type=float, default=0.25, help="output sampling interval in s")
    paper.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a parameter by dotted name, e.g. --set tether.tension=2e7 (repeatable)",
    )
    paper.add_argument("--arch", default="cpu", help="cpu, cuda or auto")
    return parser


def run_paper(args) -> int:
    from .analysis import harmonic_response
    from .case import check_run_settings, paper_case
    from .dataset import write_netcdf
    from .engine import simulate
    from .runtime import ARCHES, init

    overrides = parse_overrides(args.set)
    case = paper_case().with_values(overrides)
    check_run_settings(args.duration, args.history_interval, ())
    if args.arch not in ARCHES:
        raise ParameterError("--arch", args.arch, "one of " + ", ".join(ARCHES))
    output = Path(args.output)
    init(arch=args.arch)
    ds = simulate([case], duration=args.duration, history_interval=args.history_interval, snapshot_times=_snapshot_times(case, args.duration, args.history_interval))
    output.mkdir(parents=True, exist_ok=True)
    command = "tlp-ti " + " ".join(sys.argv[1:]) if sys.argv[1:] else "tlp-ti paper"
    ds.attrs["history"] = ds.attrs["history"].replace("tlp_ti.simulate", command)
    path = write_netcdf(ds, output / "paper_1985.nc")
    period = case.sea.wave_period
    window = (max(0.0, args.duration - 4 * period), args.duration)
    response = harmonic_response(ds, period, window=window)
    curved = response.sel(case=0, model="curved")
    straight = response.sel(case=0, model="straight")
    print(f"wrote {path}")
    print(f"harmonic fit over t = {window[0]:g}-{window[1]:g} s at the wave period {period:g} s:")
    print(f"  amplification of the restoring force (curved slope / (Y/L)): {float(curved.amplification):.2f}")
    print(f"  phase lead of the restoring force over the surge: {float(curved.phase_lead):+.3f} periods")
    length = case.tether.length
    print(
        f"  mean surge: curved {float(curved.surge_ratio_mean) * length:.2f} m, "
        f"straight {float(straight.surge_ratio_mean) * length:.2f} m"
    )
    print(
        f"  surge amplitude: curved {float(curved.surge_ratio_amplitude) * length:.2f} m, "
        f"straight {float(straight.surge_ratio_amplitude) * length:.2f} m"
    )
    return 0


def _snapshot_times(case, duration, interval):
    """Eight tether shapes over the last wave period."""
    period = case.sea.wave_period
    start = max(0.0, duration - period)
    times = sorted({round((start + i * period / 8) / interval) * interval for i in range(8)})
    return [t for t in times if t <= duration]


def main(argv=None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        if args.command == "paper":
            return run_paper(args)
    except ParameterError as error:
        print(f"tlp-ti: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as error:
        print(f"tlp-ti: error: {error}", file=sys.stderr)
        return 1
    parser.error(f"unknown command {args.command!r}")
    return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
