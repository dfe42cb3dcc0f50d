"""Command line: ``tlp-ti paper | run | status | report | site | fatigue | list``. A thin layer over the
Python API.

Exit codes: 0 done, 2 bad input (nothing written), 1 any other failure.
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import logging
import math
import os
import sys
from pathlib import Path

from . import examples
from .errors import ParameterError, did_you_mean

EXIT_BAD_INPUT = 2

log = logging.getLogger(__name__)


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
    from ._version import __version__
    from .engine.runtime import ARCHES, PRECISIONS
    from .reliability.site import CONTOUR_METHODS, JOINT_MODELS, WIND_JOINT_MODELS

    parser = argparse.ArgumentParser(
        prog="tlp-ti",
        description="Coupled tether/platform surge of tension-leg platforms.",
        epilog="Exit codes: 0 done, 2 bad input (nothing written), 1 any other failure. "
        "tlp-ti list parameters|presets|curves|examples shows what the options accept.",
    )
    parser.add_argument("--version", action="version", version=f"tlp_ti {__version__}")
    _verbosity_options(parser, argparse.SUPPRESS)
    parser.set_defaults(quiet=False, verbose=0)  # given before the command, after it, or not at all
    commands = parser.add_subparsers(dest="command", required=True, metavar="{" + ",".join(COMMANDS) + "}")
    paper = commands.add_parser(
        "paper",
        help="reproduce Simiu & Carasso (1985): NetCDF files, figures and the table of findings in DIR",
        description="Reproduce Simiu & Carasso (1985): NetCDF files, figures and the table of findings.",
    )
    paper.add_argument("-o", "--output", default="paper_out", metavar="DIR", help="output folder, created if missing (default: %(default)s)")
    paper.add_argument("--duration", type=float, help="simulated time in s (default: 270, the paper's), = --set output.duration=")
    paper.add_argument("--history-interval", type=float, help="output sampling interval in s, > 0 and <= 1 (default: 0.25)")
    paper.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a parameter by dotted name, e.g. --set tether.tension=2e7 or "
        "--set output.analysis_window=[180,270] (sections tether, platform, sea, current, motion, solver, initial, output; "
        "repeatable; tlp-ti list parameters shows every key, its default and range)",
    )
    paper.add_argument("--arch", default="cpu", help=f"Taichi backend: {', '.join(ARCHES)} (default: %(default)s)")
    paper.add_argument(
        "--precision", default="float64", choices=PRECISIONS,
        help="the kernels' floating-point type; float32 runs about twice as fast, within 1e-4 on the paper's findings (default: %(default)s)",
    )
    paper.add_argument("--no-progress", action="store_true", help="no progress bars (shown only on a terminal anyway)")

    run = commands.add_parser(
        "run",
        help="run a campaign file (TOML) into DIR, resuming what is done",
        description="Run a campaign file (TOML) into DIR, resuming what is done. --dry-run prints the plan and writes nothing.",
    )
    run.add_argument("file", nargs="?", help="campaign file, e.g. studies/depth_sweep.toml (or --example NAME)")
    run.add_argument(
        "--example", metavar="NAME", help=f"a shipped campaign instead of FILE: {', '.join(examples.names(examples.CAMPAIGN))} (tlp-ti list examples)"
    )
    run.add_argument(
        "-o", "--output", metavar="DIR",
        help="output folder: chunks/, manifest.json, results.nc (one run at a time: run.lock); required unless --dry-run",
    )
    run.add_argument("--chunk-size", type=int, default=50, metavar="N", help="cases per chunk (one Taichi batch, one Dask task), >= 1 (default: %(default)s)")
    where = run.add_mutually_exclusive_group()
    # checked by run_campaign_command, whose message gives the allowed range
    where.add_argument("--workers", metavar="N", help="start a local Dask cluster of N worker processes (1 to 4 x the CPU cores; default: none, serial)")
    where.add_argument("--scheduler", metavar="ADDRESS", help="address of a running Dask scheduler, e.g. tcp://10.0.0.5:8786 (connected to first, within 10 s)")
    run.add_argument("--fresh", action="store_true", help="discard the folder's results and start over")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.add_argument(
        "--dry-run", action="store_true",
        help="check the campaign as a run would, print the cases, sweeps, chunks, memory and time steps, and write nothing",
    )

    status = commands.add_parser("status", help="what a campaign folder holds", description="What a campaign folder holds.")
    status.add_argument("folder", help="a campaign's output folder (tlp-ti run -o)")

    site = commands.add_parser(
        "site",
        help="fit a joint Hs-Tz model to a site's sea states and write its contours to DIR",
        description="Fit a joint Hs-Tz model to a site's sea states and write its environmental contours.",
    )
    site.add_argument("file", nargs="?", help="hourly record (the NDBC benchmark format or a CSV with hs/tz columns), or a scatter table with --scatter")
    site.add_argument("--example", metavar="NAME", help=f"a shipped record instead of FILE: {', '.join(examples.names(examples.RECORD))} (tlp-ti list examples)")
    site.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder: site.nc and site_contours.png")
    site.add_argument(
        "--model", default="omae2020",
        help=f"joint model: {', '.join(JOINT_MODELS)}, or of wind and waves {', '.join(WIND_JOINT_MODELS)} (a record with wind speeds) (default: %(default)s)",
    )
    site.add_argument("--return-period", type=float, action="append", metavar="YEARS", help="years > 0 (repeatable; default: 1 and 100)")
    site.add_argument("--state-duration", help="hours per sea state, e.g. 1h or 3h (default: the record's time step)")
    site.add_argument("--method", default="iform", help=f"contour method: {', '.join(CONTOUR_METHODS)} (default: %(default)s)")
    site.add_argument("--points", type=int, default=180, help="points per contour, >= 8 (default: %(default)s)")
    site.add_argument("--scatter", action="store_true", help="FILE is a scatter table (occurrences per Hs x Tz bin)")
    site.add_argument(
        "--steepness-limit", default="dnv",
        help="contours truncated at this limiting steepness: dnv (DNV-RP-C205), none, or a steepness such as 1/18 (default: %(default)s)",
    )

    report = commands.add_parser(
        "report", help="figures and a markdown summary of a finished campaign", description="Figures and a markdown summary of a finished campaign."
    )
    report.add_argument("folder", help="a finished campaign's folder, or its results.nc")
    report.add_argument("--capacity", type=float, help="connection capacity (N), > 0, for exceedance probabilities (default: none)")
    report.add_argument(
        "--law", default="gumbel",
        help="extreme-value law of the largest restoring force: gumbel, gev, weibull or pot (peaks over threshold) (default: %(default)s)",
    )

    fatigue = commands.add_parser(
        "fatigue",
        help="Miner's sum of the top connection from a results file with cycle counts",
        description="Miner's sum of the top connection from a results file with cycle counts.",
    )
    fatigue.add_argument("file", help="NetCDF file of simulate(..., fatigue=True) or a campaign's results.nc")
    fatigue.add_argument("-o", "--output", required=True, metavar="FILE", help="NetCDF file to write (fatigue_damage per case and model)")
    fatigue.add_argument(
        "--curve", default="DNV-D-seawater-cp",
        help="S-N preset DNV-<category>-<air|seawater-cp|free-corrosion> (tlp-ti list curves; default: %(default)s)",
    )
    fatigue.add_argument("--stress-per-newton", type=float, default=0.0, help="hot-spot stress per newton of horizontal force per tether, MPa/N, >= 0 (default: %(default)s)")
    fatigue.add_argument("--stress-per-radian", type=float, default=0.0, help="hot-spot stress per radian of rotation, MPa/rad, >= 0 (default: %(default)s)")
    fatigue.add_argument("--thickness", type=float, help="tether wall thickness (m) for the S-N curve's thickness correction (default: none)")

    listing = commands.add_parser(
        "list",
        help="what the options and files accept: " + ", ".join(LIST_TOPICS),
        description="What the options and files accept, as plain-text columns.",
    )
    listing.add_argument(
        "topic", nargs="?", help="; ".join(f"{name}: {what}" for name, what in LIST_TOPICS.items()) + " (default: the topics)"
    )
    for command in commands.choices.values():
        _verbosity_options(command, argparse.SUPPRESS)
    return parser


COMMANDS = ("paper", "run", "status", "report", "site", "fatigue", "list")


def _verbosity_options(parser, default):
    """-q/-v, before the command or after it (``default`` SUPPRESS: a sub-command's own default
    would otherwise overwrite what was given before the command)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument(
        "-q", "--quiet", action="store_true", default=default,
        help="only warnings and errors on stderr, no progress bars (default: also what the run does, and its progress)",
    )
    group.add_argument("-v", "--verbose", action="count", default=default, help="also the details of each step on stderr (debug lines)")


def _verbosity(args) -> int:
    """-1 for --quiet, 1 for -v, 0 otherwise (what a run does, on stderr)."""
    return -1 if args.quiet else min(1, args.verbose)


LIST_TOPICS = {
    "parameters": "every dotted key of a case, a campaign file and paper --set, with its default and allowed values",
    "presets": "the platform presets (platform.preset)",
    "curves": "the S-N curve presets (--curve, fatigue.curve)",
    "examples": "the shipped campaign files and site records, with their installed paths",
}


def run_paper(args) -> int:
    from .physics.case import paper_case
    from .paper import PaperOutput, format_findings, run_paper_study, split_overrides
    from .engine.runtime import ARCHES, init

    case_values, output_values = split_overrides(parse_overrides(args.set))
    if args.duration is not None:
        output_values["duration"] = args.duration
    if args.history_interval is not None:
        output_values["history_interval"] = args.history_interval
    case = paper_case().with_values(case_values)
    output = PaperOutput(**output_values)
    if args.arch not in ARCHES:
        raise ParameterError("--arch", args.arch, "one of " + ", ".join(ARCHES))
    init(arch=args.arch, precision=args.precision)
    progress = not args.no_progress and not args.quiet and sys.stderr.isatty()
    # the files' history names the command as typed (dataset.command_line)
    study = run_paper_study(args.output, case=case, output=output, progress=progress)
    for path in study.paths.values():
        print(f"wrote {path}")
    window = study.summary.isel(case=0)
    print(
        f"\nSimiu & Carasso (1985), {output.duration:g} s, steady state "
        f"{float(window.window_start):g}-{float(window.window_stop):g} s:\n"
    )
    print(format_findings(study.findings))
    return 0


def _input_file(args, kind: str) -> str:
    """FILE or the installed file of ``--example NAME``, exactly one of them."""
    if args.file is None and args.example is None:
        raise ParameterError("FILE", None, f"given, or else --example NAME (a shipped {kind})")
    if args.file is not None and args.example is not None:
        raise ParameterError("--example", args.example, f"left out where FILE is given ({args.file!r}): one of the two")
    if args.example is None:
        return args.file
    with _named_as_options({"example": "--example"}):
        return str(examples.path(args.example, kind))


def run_campaign_command(args) -> int:
    """Exit codes beside 0/1/2: 130 after Ctrl-C, 143 after SIGTERM (finished chunks kept, the
    same command resumes); a folder another run holds is 1 (CampaignLocked, an OSError)."""
    import signal
    import threading

    from .campaigns.config import load_campaign
    from .campaigns.runner import ChunkFailed, check_scheduler_address, check_workers, interrupt, run_campaign

    if args.output is None and not args.dry_run:
        raise ParameterError("-o/--output", None, "given (the output folder), unless --dry-run")
    if args.output is not None and not args.output.strip():
        raise ParameterError("-o/--output", args.output, "a folder path, not empty")
    file = _input_file(args, examples.CAMPAIGN)
    workers = None if args.workers is None else check_workers(args.workers)
    scheduler = None if args.scheduler is None else check_scheduler_address(args.scheduler)
    if args.dry_run:
        print(campaign_plan(load_campaign(file), args.chunk_size, workers, scheduler, args.output))
        return 0
    terminated = []

    def terminate(number, frame):
        terminated.append(number)
        # one clean stop: a second SIGTERM must not break into the cleanup of the first
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        interrupt(number, frame)  # now, or once the file being written is done

    # SIGTERM (kill, a batch system's end of job) stops the run as Ctrl-C does: chunks kept,
    # temporary files removed, the lock released.
    installed = threading.current_thread() is threading.main_thread()  # signal handlers live there only
    previous = signal.signal(signal.SIGTERM, terminate) if installed else None
    try:
        campaign = load_campaign(file)
        results = run_campaign(
            campaign,
            args.output,
            chunk_size=args.chunk_size,
            workers=workers,
            scheduler=scheduler,
            fresh=args.fresh,
            progress=not (args.no_progress or args.quiet),
        )
        print(f"wrote {results} ({campaign.n_cases} cases)")
        return 0
    except KeyboardInterrupt:
        from .campaigns.runner import campaign_status

        how = "terminated (SIGTERM)" if terminated else "interrupted"
        print(f"\ntlp-ti: {how}; finished chunks are kept, run the same command again to continue", file=sys.stderr)
        try:
            print(campaign_status(args.output), file=sys.stderr)
        except (OSError, ValueError):
            pass
        return 143 if terminated else 130
    except ChunkFailed as error:
        print(f"tlp-ti: error: {error}", file=sys.stderr)
        return 1
    finally:
        if installed:
            signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)


def status_command(args) -> int:
    from .campaigns.runner import campaign_status

    if not args.folder.strip():
        raise ParameterError("folder", args.folder, "a campaign folder's path, not empty")
    print(campaign_status(args.folder))
    return 0


def site_command(args) -> int:
    from .plots import joint_model_diagnostics, site_contours
    from .reliability import site

    from .reliability.steepness import parse_steepness_limit

    site.check_choice("--model", args.model, site.JOINT_MODELS + site.WIND_JOINT_MODELS)
    site.check_choice("--method", args.method, site.CONTOUR_METHODS)
    with _named_as_options(SITE_OPTIONS):
        file = _input_file(args, examples.RECORD)
        log.info("reading %s %s", "the scatter table" if args.scatter else "the record", file)
        if args.scatter:
            if args.state_duration is None:
                raise ParameterError("--state-duration", None, "given for a scatter table (e.g. 3h)")
            states = site.read_scatter_table(file, args.state_duration).to_sea_states()
        else:
            states = site.read_sea_states(file, args.state_duration)
        limit = parse_steepness_limit(args.steepness_limit, "--steepness-limit")
        log.info("fitting the %s joint model to %d sea states", args.model, states.n_states)
        joint = site.fit_joint_model(states, args.model)
        log.info("%s contours for return periods of %s years", args.method, ", ".join(f"{p:g}" for p in (args.return_period or [1.0, 100.0])))
        ds = site.site_dataset(states, joint, args.return_period or [1.0, 100.0], args.method, args.points, steepness_limit=limit or "none")
    folder = Path(args.output)
    folder.mkdir(parents=True, exist_ok=True)
    from .dataset import write_netcdf

    written = [write_netcdf(ds, folder / "site.nc"), site_contours(ds, folder / "site_contours.png")]
    written.append(joint_model_diagnostics(site.joint_model_diagnostics(joint, ds), folder / "joint_model.png", joint, ds))
    print(
        f"{states.source}: {states.n_states} sea states of {states.state_duration:g} h ({states.years:.1f} years), "
        f"{states.skipped_rows} rows skipped, {states.missing_states} states missing in gaps"
    )
    for index, (period, hs, tz) in enumerate(zip(ds.return_period.values, ds.significant_height.values, ds.zero_crossing_period.values)):
        top = int(hs.argmax())
        wind = f", V {float(ds.wind_speed.values[index][top]):.1f} m/s (largest V {float(ds.wind_speed.values[index].max()):.1f} m/s)" if "wind_speed" in ds else ""
        print(f"{period:g}-year {args.method} contour ({args.model}): largest Hs {hs[top]:.2f} m at Tz {tz[top]:.2f} s{wind}")
    if ds.attrs.get("record_extrapolation"):
        print(f"note: {ds.attrs['record_extrapolation']}")
    for item in written:
        print(f"wrote {item}")
    return 0


def report_command(args) -> int:
    from .campaigns.report import make_report, open_campaign_results
    from .campaigns.runner import RESULTS

    # A campaign folder, or a results file: the report goes beside the file.
    given = Path(args.folder)
    path = given / RESULTS if given.is_dir() else given
    if not path.exists():
        # a path the user typed that holds nothing is bad input (exit 2), as for `status` and `run`
        hint = f"run the campaign to the end first (tlp-ti status {given})" if given.is_dir() else "a campaign folder or its results.nc"
        raise ParameterError("report folder", str(given), f"an existing {hint}" if not given.is_dir() else f"a folder holding {RESULTS}: {hint}")
    if args.capacity is not None and not (math.isfinite(args.capacity) and args.capacity > 0):
        raise ParameterError("--capacity", args.capacity, "> 0 N")
    from .analysis.statistics import check_law

    check_law(args.law, "--law")
    written = make_report(open_campaign_results(path), path.parent, capacity=args.capacity, law=args.law)
    for item in written.values():
        print(f"wrote {item}")
    return 0


@contextlib.contextmanager
def _named_as_options(options: dict):
    """A parameter the library refuses is named as the user typed it, by the command's option
    (``--stress-per-radian``, not ``fatigue.stress_per_radian``), in the key and in the text."""
    try:
        yield
    except ParameterError as error:
        option = options.get(error.key) or options.get(".".join(error.key.split(".")[:2]))
        if option is None:
            raise
        requirement = error.requirement
        for key, name in options.items():
            requirement = requirement.replace(key, name)
            short = key.rsplit(".", 1)[-1]
            if "_" in short:
                requirement = requirement.replace(short, name)
        raise ParameterError(option, error.value, requirement) from None


SITE_OPTIONS = {
    "n_points": "--points",
    "return_period": "--return-period",
    "state_duration": "--state-duration",
}
FATIGUE_OPTIONS = {
    "fatigue.curve": "--curve",
    "fatigue.stress_per_newton": "--stress-per-newton",
    "fatigue.stress_per_radian": "--stress-per-radian",
    "fatigue.thickness": "--thickness",
}


def fatigue_command(args) -> int:
    from .dataset import open_results, write_netcdf
    from .reliability.fatigue import fatigue_damage, sn_curve

    with _named_as_options(FATIGUE_OPTIONS):
        curve = sn_curve(args.curve).for_thickness(args.thickness)
        if not Path(args.file).is_file():
            raise ParameterError("fatigue file", args.file, "an existing results file (NetCDF from simulate, tlp-ti paper or tlp-ti run)")
        damage = fatigue_damage(open_results(args.file), curve, stress_per_radian=args.stress_per_radian, stress_per_newton=args.stress_per_newton)
    print(f"wrote {write_netcdf(damage, args.output)}")
    return 0


def campaign_plan(campaign, chunk_size, workers=None, scheduler=None, folder=None) -> str:
    """What ``tlp-ti run`` would do with ``campaign``, after the same checks as a run (every chunk
    through the pre-flight check), as text; nothing is written."""
    from .campaigns.runner import check_run, chunk_ranges
    from .engine.batch import count_samples, steps_per_sample
    from .engine.preflight import available_memory, format_bytes

    plan = check_run(campaign, chunk_size, workers, scheduler)
    history = campaign.history_interval is not None
    interval = plan.interval
    cases = [campaign.case(index)[0] for index in range(campaign.n_cases)]
    ranges = chunk_ranges(campaign.n_cases, chunk_size)
    chunk_bytes = max(size.bytes for size in plan.chunks)
    per_case = plan.results_per_case
    samples = count_samples(campaign.duration, interval)
    steps = sorted({(samples - 1) * steps_per_sample(case, interval) + 1 for case in cases})
    sizes = sorted({stop - start for start, stop in ranges}, reverse=True)
    chunk_text = f"{len(ranges)} of {sizes[0]} cases" + (f" (the last {sizes[-1]})" if len(sizes) > 1 else "")
    factors = ", ".join(f"{what} {size}" for _, size, what in campaign.case_factors()) or "none"
    sampled = ", ".join(f"{key} ({table['distribution']})" for key, table in campaign.sampled.items())
    output = f"histories every {interval:g} s" if history else "statistics only"
    available = available_memory()
    if scheduler is not None:
        where = f"on the cluster at {scheduler} (not connected to by --dry-run)"
    elif workers:
        where = f"on {workers} local worker processes"
    else:
        where = "in this process"
    lines = [
        f"campaign {campaign.name!r} ({campaign.file})",
        f"cases: {campaign.count_text()}",
        f"swept keys (size): {factors}",
        *([f"sampled per case: {sampled}"] if sampled else []),
        f"models: {', '.join(campaign.models)}; {campaign.duration:g} s per case ({campaign.spinup:g} s spin-up), {output}",
        f"time steps per case: {steps[0]:,}" + (f" to {steps[-1]:,}" if len(steps) > 1 else "") + f" ({samples:,} samples)",
        f"chunks: {chunk_text}, run {where}",
        f"memory: {format_bytes(chunk_bytes)} per chunk at most, {format_bytes(per_case * campaign.n_cases)} of merged results"
        + (f" ({format_bytes(available)} available here)" if available is not None else ""),
        f"nothing written (--dry-run){'' if folder is None else f'; the run would write to {folder}'}",
    ]
    return "\n".join(lines)


def list_command(args) -> int:
    topics = {"parameters": parameter_rows, "presets": preset_rows, "curves": curve_rows, "examples": example_rows}
    if args.topic is None:
        print(columns([(name, what) for name, what in LIST_TOPICS.items()], ("topic", "what")))
        return 0
    if args.topic not in topics:
        raise ParameterError("list topic", args.topic, f"one of {', '.join(topics)}{did_you_mean(args.topic, topics, cutoff=0.5)}")
    header, rows = topics[args.topic]()
    print(columns(rows, header))
    return 0


def columns(rows, header) -> str:
    """Plain-text columns, left-aligned, the last one unpadded."""
    table = [tuple(header)] + [tuple(str(cell) for cell in row) for row in rows]
    widths = [max(len(row[i]) for row in table) for i in range(len(header) - 1)]
    return "\n".join("  ".join([cell.ljust(width) for cell, width in zip(row, widths)] + [row[-1]]).rstrip() for row in table)


def _shown(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_shown(item) for item in value) + "]"
    return str(value)


def _refusal(reason: str) -> str:
    """``must be X, got Y`` -> ``X``."""
    text = reason[len("must be ") :] if reason.startswith("must be ") else reason
    return text.rsplit(", got ", 1)[0]


def parameter_rows():
    """Every dotted key with its default and what it must be. The allowed values are the code's
    own: each key is given NaN, which no parameter takes, and the refusal's requirement is shown,
    so this list cannot drift from the checks."""
    import inspect

    from .campaigns.config import ALL_KEYS, CASE_KEYS, DERIVED_KEYS, SITE_KEYS, CampaignError, parse_campaign
    from .engine.collectors import CycleCounting
    from .paper import OUTPUT_KEYS, PaperOutput
    from .physics.case import paper_case
    from .physics.platform import PRESETS as PLATFORM_PRESETS
    from .reliability.fatigue import stress_factor

    case = paper_case()
    rows = []
    for key in case.parameter_names():
        section, name = key.split(".", 1)
        if key == "platform.preset":
            default = case.platform.preset
        elif key == "platform.file":
            default = "-"
        elif key == "platform.drift_file":
            table = case.platform.drift_table
            default = "-" if table is None else table.source
        elif key == "platform.hydrodynamics_file":
            database = case.platform.hydrodynamic_database
            default = "-" if database is None else database.source
        elif key == "platform.slices_per_column":
            default = inspect.signature(PLATFORM_PRESETS[case.platform.preset]).parameters[name].default
        else:
            default = getattr(getattr(case, section), name)
        try:
            case.with_values({key: math.nan})
            allowed = "-"
        except ParameterError as error:
            allowed = error.requirement
        used = "case, paper" + (", campaign" if key in CASE_KEYS and key not in DERIVED_KEYS else "")
        if key in DERIVED_KEYS:
            allowed += f" (a campaign sets it per case from {DERIVED_KEYS[key]})"
        rows.append((key, _shown(default), allowed, used))

    defaults = PaperOutput()
    for name in OUTPUT_KEYS:
        try:
            PaperOutput(**{name: math.nan})
            allowed = "-"
        except ParameterError as error:
            allowed = error.requirement
        rows.append((f"output.{name}", _shown(getattr(defaults, name)), allowed, "paper"))

    # A campaign's own settings take the values an empty file gives them.
    empty = parse_campaign({}, file="<file name>")
    counting = inspect.signature(CycleCounting.__init__).parameters
    stresses = inspect.signature(stress_factor).parameters
    campaign_defaults = {
        "campaign.name": empty.name, "campaign.seed": empty.seed, "campaign.models": empty.models, "campaign.duration": empty.duration,
        "campaign.spinup": empty.spinup, "campaign.zip": [], "output.history_interval": empty.history_interval,
        "output.spectral_interval": empty.spectral_interval, "sea.realizations": empty.realizations, "solver.precision": empty.precision,
        **{f"fatigue.{name}": counting[name].default for name in ("wohler_exponents", "gate", "reference_cycles")},
        **{f"fatigue.{name}": stresses[name].default for name in ("stress_per_newton", "stress_per_radian")},
    }
    for key in [key for key in ALL_KEYS if key not in CASE_KEYS] + ["sea.realizations"]:
        section, name = key.split(".", 1)
        document = {section: {name: math.nan}}
        if key in ("fatigue.stress_per_newton", "fatigue.stress_per_radian", "fatigue.thickness"):
            document[section]["curve"] = "DNV-D-seawater-cp"  # these are refused without a curve
        try:
            parse_campaign(document, file="<file name>")
            allowed = "-"
        except CampaignError as error:
            allowed = _refusal(error.reason)
        rows.append((key, _shown(campaign_defaults.get(key)), allowed, "campaign"))
    rows += [(f"site.{name}", "-", "-", "campaign [site]") for name in SITE_KEYS]
    return ("key", "default", "allowed", "used by"), rows


def preset_rows():
    from .physics.platform import PRESETS, PACKAGED, preset_definition

    rows = []
    for name, build in PRESETS.items():
        platform = build()
        definition = preset_definition(name)
        summary = (build.__doc__ or "").strip().splitlines()[0] if build.__doc__ else ""
        tethers = f"{definition.tether_count} x {definition.tether['length']:g} m at {definition.tether['tension']:.4g} N"
        rows.append((
            name, f"{platform.mass:g}", str(len(platform.elements)), f"{platform.keel_depth:g}", f"{platform.waterplane_area:.1f}",
            tethers, f"{definition.water_depth:g}", summary, str(PACKAGED / f"{name}.toml"),
        ))
    header = ("platform.preset", "mass (kg)", "elements", "keel depth (m)", "waterplane area (m^2)", "tethers", "water depth (m)", "description", "file")
    return header, rows


def curve_rows():
    from .reliability.fatigue import PRESETS

    rows = []
    for name, curve in PRESETS.items():
        knee = "-" if curve.m2 is None else f"{curve.knee_cycles:.3g} cycles at {curve.knee_stress:.4g} MPa"
        second = "-" if curve.m2 is None else f"{curve.m2:g}"
        second_a = "-" if curve.m2 is None else f"{curve.log10_a2:.3f}"
        rows.append((name, f"{curve.m:g}", f"{curve.log10_a:.3f}", second, second_a, knee, curve.source))
    return ("curve", "m", "log10 a", "m2", "log10 a2", "knee", "source"), rows


def example_rows():
    rows = [(name, example.kind, example.description, str(examples.path(name))) for name, example in examples.EXAMPLES.items()]
    return ("example", "kind", "description", "path"), rows


def main(argv=None) -> int:
    from .campaigns.config import CampaignError
    from .simulation import console_logging

    parser = _parser()
    args = parser.parse_args(argv)
    commands = {
        "paper": run_paper,
        "run": run_campaign_command,
        "status": status_command,
        "report": report_command,
        "site": site_command,
        "fatigue": fatigue_command,
        "list": list_command,
    }
    try:
        with console_logging(_verbosity(args)):
            return commands[args.command](args)
    except (ParameterError, CampaignError) as error:
        print(f"tlp-ti: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        # the reader went away (`tlp-ti list parameters | head`): nothing to say, and nothing more
        # to write to the closed pipe when Python flushes stdout at exit
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except OSError as error:
        print(f"tlp-ti: error: {error}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
