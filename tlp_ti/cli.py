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
    paper = commands.add_parser(
        "paper",
        help="reproduce Simiu & Carasso (1985): NetCDF files, figures and the table of findings in DIR",
    )
    paper.add_argument("-o", "--output", default="paper_out", help="output folder (created if missing)")
    paper.add_argument("--duration", type=float, help="simulated time in s (paper: 270), = --set output.duration=")
    paper.add_argument("--history-interval", type=float, help="output sampling interval in s (0.25)")
    paper.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a parameter by dotted name, e.g. --set tether.tension=2e7 or "
        "--set output.analysis_window=[180,270] (sections tether, platform, sea, current, motion, solver, output; repeatable)",
    )
    paper.add_argument("--arch", default="cpu", help="cpu, cuda or auto")
    return parser


def run_paper(args) -> int:
    from .case import paper_case
    from .paper import PaperOutput, format_findings, run_paper_study, split_overrides
    from .runtime import ARCHES, init

    case_values, output_values = split_overrides(parse_overrides(args.set))
    if args.duration is not None:
        output_values["duration"] = args.duration
    if args.history_interval is not None:
        output_values["history_interval"] = args.history_interval
    case = paper_case().with_values(case_values)
    output = PaperOutput(**output_values)
    if args.arch not in ARCHES:
        raise ParameterError("--arch", args.arch, "one of " + ", ".join(ARCHES))
    init(arch=args.arch)
    command = "tlp-ti " + " ".join(sys.argv[1:]) if sys.argv[1:] else "tlp-ti paper"
    study = run_paper_study(args.output, case=case, output=output, history=command)
    for path in study.paths.values():
        print(f"wrote {path}")
    window = study.summary.isel(case=0)
    print(
        f"\nSimiu & Carasso (1985), {output.duration:g} s, steady state "
        f"{float(window.window_start):g}-{float(window.window_stop):g} s:\n"
    )
    print(format_findings(study.findings))
    return 0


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
