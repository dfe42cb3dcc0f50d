"""Campaign files: a TOML file -> validated cases (sweeps, zips, sampled parameters, realizations).

File layout: sections ``campaign``, ``platform``, ``tether``, ``sea``, ``current``, ``motion``,
``solver``, ``output`` with the dotted names of ``--set`` (``tether.length``, ``sea.peak_period``).
Any case parameter may be

* a scalar: every case takes it;
* a list: a sweep; all sweeps multiply (file order, the last one varying fastest), except those
  grouped by ``campaign.zip = [["tether.length", "tether.tension"], ...]``, which advance together;
* a table ``{distribution = "uniform", low, high}``, ``{distribution = "normal", mean, std}`` or
  ``{distribution = "lognormal", median, sigma}`` (sigma of the logarithm): drawn per case.

``sea.realizations = N`` runs N random seas per combination (innermost): case r of a combination
has ``sea.realization = r`` and ``sea.seed = campaign.seed``, so every combination sees the same N
seas. Keys left out take the paper's values (``tlp_ti.paper_case``).

Naming rule: a swept or sampled key ``section.name`` becomes the case coordinate
``section_name`` (``tether_length``, ``sea_peak_period``, ``sea_realization``,
``tether_drag_coefficient``); the results' attribute ``swept_keys`` lists them. Each case also
has a ``seed``: the integer from which its sampled values are drawn
(``SeedSequence([campaign.seed, case number])``), so any case can be recomputed alone.
"""

from __future__ import annotations

import codecs
import dataclasses
import hashlib
import json
import math
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..physics.case import MODELS, PLATFORM_KEYS, Case, paper_case
from ..dataset import file_digest
from ..errors import ParameterError, did_you_mean
from ..engine.runtime import PRECISIONS

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

CASE_SECTIONS = ("platform", "tether", "sea", "current", "wind", "motion", "solver")
SECTIONS = ("campaign",) + CASE_SECTIONS + ("output", "fatigue", "site")
CAMPAIGN_KEYS = ("name", "seed", "models", "duration", "spinup", "zip")
OUTPUT_KEYS = ("history_interval", "spectral_interval")
# [fatigue]: the section counts the top connection's rainflow cycles; with a curve, the damage too
FATIGUE_KEYS = ("wohler_exponents", "gate", "reference_cycles", "curve", "stress_per_newton", "stress_per_radian", "thickness")
DISTRIBUTIONS = {"uniform": ("low", "high"), "normal": ("mean", "std"), "lognormal": ("median", "sigma")}
# Output sampling when the file asks for statistics only.
STATISTICS_INTERVAL = 0.5
# Set per case from campaign.seed and sea.realizations, so never given in a file.
DERIVED_KEYS = {"sea.seed": "campaign.seed", "sea.realization": "sea.realizations"}
# Every case is built and checked when the file is read, at about 0.35 ms and 6 KB a case on a
# 2-core machine: a million cases already take some 6 minutes and 6 GB before the first chunk
# runs, and the benchmarked campaigns hold a thousand. The count is known from the sweeps' sizes
# alone, so a larger campaign is refused at once instead of after hours of building.
MAX_CASES = 1_000_000
# The deepest value a file needs, a sweep of tables of rows (sea.spectrum_table,
# sea.components, current.profile), is three arrays deep. Deeper values are refused before any
# message formats them: repr() and json.dumps() recurse, and give up after a thousand levels.
MAX_VALUE_DEPTH = 8
# A larger integer has no float value (float() overflows), and no parameter takes one.
LARGEST_NUMBER = sys.float_info.max
# Far above any campaign file (a 1000-value sweep of 3 parameters is some 30 KB); a file read
# whole is held three times over (bytes, text, parsed document).
MAX_FILE_BYTES = 64 * 2**20
# The TOML reader's time grows with the square of a dotted key's parts (10 000 parts take 2 s,
# 100 000 some minutes); a campaign key has two (section.name).
MAX_KEY_PARTS = 64


class CampaignError(ValueError):
    """Bad campaign input: names the file, the key and the reason."""

    def __init__(self, file, key: str, reason: str):
        self.file, self.key, self.reason = str(file), key, reason
        super().__init__(f"{file}: {key}: {reason}")


def _case_keys() -> list[str]:
    case = Case()
    keys = []
    for section in CASE_SECTIONS:
        if section == "platform":
            keys += [f"platform.{name}" for name in PLATFORM_KEYS]
            continue
        keys += [f"{section}.{f.name}" for f in dataclasses.fields(getattr(case, section))]
    keys.append("sea.realizations")
    return keys


CASE_KEYS = _case_keys()
# Keys whose value is a table (a list of rows): a list of tables is a sweep of them.
TABLE_KEYS = ("sea.spectrum_table", "sea.components", "current.profile")


def _is_table_sweep(value) -> bool:
    return bool(value) and all(isinstance(table, list) and table and all(isinstance(row, list) for row in table) for table in value)
# [solver] keys of the whole run, not of a case: Taichi's precision is fixed per process
# (tlp_ti.init), so one campaign runs, with all its workers, in one precision.
SOLVER_RUN_KEYS = ("precision",)
ALL_KEYS = (
    [f"campaign.{k}" for k in CAMPAIGN_KEYS] + CASE_KEYS + [f"solver.{k}" for k in SOLVER_RUN_KEYS]
    + [f"output.{k}" for k in OUTPUT_KEYS] + [f"fatigue.{k}" for k in FATIGUE_KEYS]
)


@dataclass
class Campaign:
    """A parsed, validated campaign file."""

    file: str
    text: str
    name: str
    seed: int
    models: tuple
    duration: float
    spinup: float
    history_interval: float | None
    spectral_interval: float
    fixed: dict = field(default_factory=dict)  # dotted key -> value
    axes: list = field(default_factory=list)  # [(keys tuple, list of value tuples)]
    sampled: dict = field(default_factory=dict)  # dotted key -> distribution table
    realizations: int = 1
    site: "SiteSection | None" = None
    fatigue: dict | None = None  # the [fatigue] section, validated; None: no cycle counting
    # solver.precision: the kernels' float type for every chunk and worker of the run
    precision: str = "float64"
    # The platform files, drift tables and potential-flow databases the cases read, with the digests of what was read
    # (load_campaign fills it): "key value sha256 ..." lines, part of the identity.
    references: str = ""
    # index -> (Case, seed), filled by case(): load_campaign builds every case once to validate
    # them, and the pre-flight check and the serial chunks reuse those. Not pickled (a Dask
    # worker builds the cases of its own chunks).
    _built: dict = field(default_factory=dict, repr=False, compare=False)

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_built"] = {}
        return state

    def cycle_counting(self):
        """The cycle-counting settings of the [fatigue] section, or False."""
        from ..engine.collectors import CycleCounting

        if self.fatigue is None:
            return False
        return CycleCounting(**{k: v for k, v in self.fatigue.items() if k in ("wohler_exponents", "gate", "reference_cycles")})

    @property
    def n_combinations(self) -> int:
        return math.prod(len(values) for _, values in self.axes)

    @property
    def cases_per_combination(self) -> int:
        return self.site.states.n_states * self.site.seeds if self.site else self.realizations

    @property
    def n_cases(self) -> int:
        return self.n_combinations * self.cases_per_combination

    def case_factors(self) -> list[tuple[str, int, str]]:
        """What multiplies into the number of cases: (the key that sets it, its size, what the
        size counts), the sweeps in file order, then the cases of each combination."""
        factors = []
        for keys, values in self.axes:
            what = keys[0] if len(keys) == 1 else f"{keys[0]} (zipped with {', '.join(keys[1:])})"
            factors.append((keys[0], len(values), what))
        if self.site:
            factors += [("site", self.site.states.n_states, "site sea states"), ("site.seeds", self.site.seeds, "site.seeds")]
        elif self.realizations > 1:
            factors.append(("sea.realizations", self.realizations, "sea.realizations"))
        return factors

    def largest_factor(self) -> str:
        """The key whose size contributes most to the number of cases."""
        return max(self.case_factors(), key=lambda factor: factor[1], default=("sea.realizations", 1, ""))[0]

    def count_text(self) -> str:
        """The number of cases and what makes it, for messages."""
        factors = " x ".join(f"{_count(size)} {what}" for _, size, what in self.case_factors()) or "a single case"
        return f"{_count(self.n_cases)} cases ({factors})"

    @property
    def population_keys(self) -> list[str]:
        """Coordinates of the gridded swept parameters: one combination of them is one
        population (the sea's realizations and the sampled parameters vary within it)."""
        return [key.replace(".", "_") for group, _ in self.axes for key in group]

    def site_coordinates(self, start: int, stop: int) -> dict:
        """The site's per-case coordinates of cases [start, stop)."""
        states = (np.arange(start, stop) % self.cases_per_combination) // self.site.seeds
        return self.site.states.coordinates(states)

    @property
    def swept_keys(self) -> list[str]:
        keys = [key for group, _ in self.axes for key in group] + list(self.sampled)
        if self.realizations > 1:
            keys.append("sea.realization")
        return keys

    @property
    def identity(self) -> str:
        """A digest of what the results depend on: the file's content, the site's data, the
        platform files, drift tables and potential-flow databases it names, and the run settings."""
        site = self.site.digest if self.site else ""
        return hashlib.sha256((self.text + site + self.references).encode()).hexdigest()

    def named_values(self, key: str) -> list:
        """The distinct values ``key`` takes over the campaign (fixed and swept), in order."""
        values = [self.fixed[key]] if key in self.fixed else []
        for keys, choices in self.axes:
            if key in keys:
                values.extend(choice[keys.index(key)] for choice in choices)
        return list(dict.fromkeys(v for v in values if isinstance(v, str)))

    def case_values(self, index: int) -> tuple[dict, int]:
        """Dotted values and the sampling seed of case ``index`` (without building the Case)."""
        if not 0 <= index < self.n_cases:
            raise IndexError(index)
        combination, realization = divmod(index, self.cases_per_combination)
        values = dict(self.fixed)
        sizes = [len(v) for _, v in self.axes]
        for (keys, choices), position in zip(self.axes, np.unravel_index(combination, sizes) if sizes else ()):
            values.update(zip(keys, choices[int(position)]))
        seed = int(np.random.SeedSequence([self.seed, index]).generate_state(1)[0])
        rng = np.random.default_rng(seed)
        for key in sorted(self.sampled):
            values[key] = _draw(rng, self.sampled[key], self.file, key, index)
        if self.site:
            # Sea state s, seed k: realization s * seeds + k, independent seas across the states.
            state = realization // self.site.seeds
            values.update(self.site.sea_values(state))
            values["sea.seed"] = self.seed
            values["sea.realization"] = realization
        elif values.get("sea.spectrum", "regular") != "regular" or "sea.realizations" in self.fixed:
            values["sea.seed"] = self.seed
            values["sea.realization"] = realization
        values.pop("sea.realizations", None)
        return values, seed

    def case(self, index: int) -> tuple[Case, int]:
        built = self._built.get(index)
        if built is None:
            built = self._built[index] = self._build_case(index)
        return built

    def _build_case(self, index: int) -> tuple[Case, int]:
        values, seed = self.case_values(index)
        for key in ("platform.file", "platform.drift_file", "platform.hydrodynamics_file"):
            if isinstance(values.get(key), str):
                # a platform file or drift table named in a campaign lies beside it, as its site records do
                values[key] = str(Path(self.file).parent / values[key])
        try:
            if not self.site:
                return paper_case().with_values(values), seed
            from ..reliability.long_term import current_offset, site_state_case

            case = site_state_case(paper_case(), values)
            if "initial.surge" not in values:
                case = case.with_values({"initial.surge": current_offset(case)})
            return case, seed
        except ParameterError as error:
            raise CampaignError(self.file, error.key, f"must be {error.requirement}, got {error.value!r}") from None


SITE_KEYS = (
    "file",
    "scatter",
    "model",
    "state_duration",
    "return_periods",
    "method",
    "seeds",
    "height_step",
    "period_step",
    "relative_left_out",
    "contour_method",
    "contour_points",
    "gamma",
    "steepness_limit",
    "steepness_handling",
    "record_bootstrap",
    "bootstrap_block",
    "wind_step",
)
# Sea parameters a [site] section sets for every case.
SITE_SEA_KEYS = ("sea.spectrum", "sea.significant_height", "sea.peak_period", "sea.gamma", "sea.wave_grid_step", "sea.realizations", "sea.realization", "sea.seed")
# and, with a joint model of wind and waves, the wind speed of every case
SITE_WIND_KEYS = ("wind.speed",)


@dataclass
class SiteSection:
    """A campaign's [site]: the sea states to simulate, with ``seeds`` random seas each."""

    states: object  # reliability.long_term.SiteStates
    seeds: int
    record: object = None  # reliability.site.SeaStates, None for a scatter table
    joint: object = None  # reliability.site.JointModel, None for a scatter table
    digest: str = ""
    settings: dict = field(default_factory=dict)
    # The fitted parameters of the record bootstrap's refits, which planned the grid (the models
    # themselves stay out of the campaign, which is sent to every worker; the report refits).
    refit_parameters: list = field(default_factory=list)

    def sea_values(self, state: int) -> dict:
        from ..reliability.long_term import GRID_STEPS_PER_PEAK_PERIOD

        peak = float(self.states.peak_period[state])
        values = {
            "sea.spectrum": "jonswap",
            "sea.significant_height": float(self.states.significant_height[state]),
            "sea.peak_period": peak,
            "sea.gamma": float(self.states.gamma[state]),
            "sea.wave_grid_step": min(0.5, peak / GRID_STEPS_PER_PEAK_PERIOD),
        }
        if self.states.wind_speed is not None:
            values["wind.speed"] = float(self.states.wind_speed[state])
        return values


def _parse_site(file: str, body, flat: dict, seed: int = 0) -> SiteSection:
    from ..reliability import long_term, record_bootstrap, site

    if not isinstance(body, dict):
        raise CampaignError(file, "site", "must be a table ([site])")
    for name in body:
        if name not in SITE_KEYS:
            raise CampaignError(file, f"site.{name}", "is not a known key" + did_you_mean(name, SITE_KEYS, shown="site.{}"))
    for key in SITE_SEA_KEYS:
        if key in flat:
            raise CampaignError(file, key, "is set by the [site] section for every case: leave it out")
    if ("file" in body) == ("scatter" in body):
        raise CampaignError(file, "site", "needs one of site.file (a record of sea states) or site.scatter (a scatter table)")
    folder = Path(file).parent
    source = folder / str(body.get("file", body.get("scatter")))
    method = body.get("method", "long-term")
    seeds = body.get("seeds", 10)
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 3:
        raise CampaignError(file, "site.seeds", f"must be an integer >= 3 (a Gumbel fit needs three maxima), got {seeds!r}")
    periods = body.get("return_periods", [100.0])
    if not isinstance(periods, list) or not periods:
        raise CampaignError(file, "site.return_periods", f"must be a non-empty list of years, got {periods!r}")
    for period in periods:
        if isinstance(period, bool) or not isinstance(period, (int, float)) or not (math.isfinite(period) and period > 0):
            raise CampaignError(file, "site.return_periods", f"must be a list of numbers of years > 0, got {periods!r}")
    try:
        record = joint = bins = None
        refits = []
        if "file" in body:
            record = site.read_sea_states(source, body.get("state_duration"))
            joint = site.fit_joint_model(record, body.get("model", "omae2020"))
            if "bootstrap_block" in body:
                record_bootstrap.record_blocks(record, body["bootstrap_block"])
            if "record_bootstrap" in body:
                # The refits decide how far the grid reaches; the report refits the same way.
                refits = record_bootstrap.bootstrap_joint_models(joint, body["record_bootstrap"], body.get("bootstrap_block", "month"), seed=seed)
        else:
            if "state_duration" not in body:
                raise CampaignError(file, "site.state_duration", "must be given for a scatter table (e.g. \"3h\")")
            if "record_bootstrap" in body:
                raise CampaignError(file, "site.record_bootstrap", "needs a record (site.file): a scatter table has no record to resample")
            bins = long_term.scatter_bins(site.read_scatter_table(source, body["state_duration"]))
        states = long_term.plan_site_states(
            joint,
            bins,
            method,
            periods,
            body.get("height_step", 0.5),
            body.get("period_step", 0.5),
            body.get("relative_left_out", 0.01),
            body.get("contour_method", "iform"),
            body.get("contour_points", 6),
            body.get("gamma"),
            body.get("steepness_limit", "dnv"),
            body.get("steepness_handling", "move"),
            cover=record_bootstrap.grid_cover(refits, max(float(p) for p in periods)) if refits else (),
            wind_step=_wind_step(file, body, joint),
        )
        if states.wind_speed is not None:
            for key in SITE_WIND_KEYS:
                if key in flat:
                    raise CampaignError(file, key, f"is set by the [site] section for every case (its joint model {joint.kind!r} has the wind): leave it out")
        if refits:
            states.attrs.update(
                {"record_bootstrap": len(refits), "bootstrap_block": str(body.get("bootstrap_block", "month")), "record_bootstrap_seed": seed, "joint_model": joint.kind}
            )
    except ParameterError as error:
        key = error.key if error.key.startswith(("site", "sea")) else f"site.{error.key}"
        raise CampaignError(file, key, f"must be {error.requirement}, got {error.value!r}") from None
    digest = file_digest(source)[1]
    settings = {k: body[k] for k in SITE_KEYS if k in body}
    return SiteSection(states, seeds, record, joint, digest, settings | {"return_periods": [float(p) for p in periods]}, [m.fitted for m in refits])


def _wind_step(file, body: dict, joint) -> float:
    """site.wind_step (m/s): the bins' width in wind speed, for a joint model of wind and waves only."""
    from ..errors import check_number
    from ..reliability.site import WIND_JOINT_MODELS

    if "wind_step" not in body:
        return 2.0
    if joint is None or joint.kind not in WIND_JOINT_MODELS:
        raise CampaignError(file, "site.wind_step", f"is for a joint model of wind and waves (site.model = {', '.join(WIND_JOINT_MODELS)}): leave it out")
    return check_number("site.wind_step", body["wind_step"], unit="m/s", gt=0, le=10)


def _draw(rng, table, file, key, index):
    kind = table["distribution"]
    # A distribution reaching past the float range draws inf (or, a lognormal, 0 by underflow):
    # refused below, whatever numpy's error settings say of the overflow.
    with np.errstate(all="ignore"):
        if kind == "uniform":
            value = float(rng.uniform(table["low"], table["high"]))
        elif kind == "normal":
            value = float(rng.normal(table["mean"], table["std"]))
        else:
            value = float(table["median"] * np.exp(table["sigma"] * rng.standard_normal()))
    if not math.isfinite(value) or (kind == "lognormal" and value <= 0.0):
        parameters = ", ".join(f"{name} = {table[name]!r}" for name in DISTRIBUTIONS[kind])
        raise CampaignError(
            file, key, f"{kind} distribution ({parameters}) drew {value!r} for case {index}: draws must be finite numbers{' > 0' if kind == 'lognormal' else ''}; narrow the distribution"
        )
    return value


def _count(number: int) -> str:
    return f"{number:,}" if number < 10**15 else f"about 10^{_digits(number) - 1}"


def _digits(number: int) -> int:
    try:
        return len(str(abs(number)))
    except ValueError:  # beyond the digits str() converts
        return int(abs(number).bit_length() * math.log10(2)) + 1


def load_campaign(path) -> Campaign:
    """Read and validate a campaign file; every case is built once, so a bad value anywhere in a
    sweep is reported before anything runs. The file is UTF-8 (a byte-order mark is allowed)."""
    path = Path(path)
    try:
        with open(path, "rb") as handle:
            data = handle.read(MAX_FILE_BYTES + 1)
    except OSError as error:
        raise CampaignError(path, "file", f"cannot be read ({error.strerror or error})") from None
    if len(data) > MAX_FILE_BYTES:
        raise CampaignError(path, "file", f"is larger than {MAX_FILE_BYTES // 2**20} MiB: not a campaign file")
    text = _decode(path, data)
    _check_key_lengths(path, text)
    document = _parse_toml(path, text)
    if not document:
        raise CampaignError(path, "file", "holds no settings (it is empty or only comments): a campaign file needs at least a [campaign] section")
    return parse_campaign(document, file=str(path), text=text)


def _decode(path: Path, data: bytes) -> str:
    """The file's text; TOML is UTF-8, and a file in any other encoding is refused by name."""
    for name, marks in (("UTF-32", (codecs.BOM_UTF32_LE, codecs.BOM_UTF32_BE)), ("UTF-16", (codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE))):
        if data.startswith(marks):
            raise CampaignError(path, "file", f"is {name} text (it starts with a {name} byte-order mark); a campaign file is UTF-8 (TOML): save it as UTF-8")
    if b"\0" in data:
        # TOML allows no NUL anywhere; UTF-16 text without a byte-order mark has one in every ASCII character
        raise CampaignError(path, "file", f"holds a NUL byte (offset {data.index(0)}): UTF-16 or binary data, not the UTF-8 text of a campaign file")
    try:
        # Editors on Windows write a UTF-8 byte-order mark: it carries no content, so it is dropped.
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise CampaignError(
            path, "file", f"is not UTF-8 text (byte 0x{data[error.start]:02x} at offset {error.start}); a campaign file is UTF-8 (TOML): save it as UTF-8"
        ) from None
    # Universal newlines, as Path.read_text gives them: a file's identity (the digest of its
    # text) is the same whichever line endings it was saved with.
    return text.replace("\r\n", "\n").replace("\r", "\n")


def _check_key_lengths(path: Path, text: str):
    """Refuse a table header or key of more dotted parts than MAX_KEY_PARTS before the TOML
    reader spends its time on it."""
    for number, line in enumerate(text.split("\n"), start=1):
        if line.count(".") < MAX_KEY_PARTS:
            continue
        head = line.lstrip()
        if head.startswith("#"):
            continue
        if head.startswith("["):
            key = head.lstrip("[").split("]", 1)[0]
        else:
            key = head.split("=", 1)[0] if "=" in head else ""
        # a row of numbers ([1.0, 2.5, ...]) has commas, a key none
        if key.count(".") >= MAX_KEY_PARTS and "," not in key:
            raise CampaignError(
                path, "file", f"line {number} has a key of {key.count('.') + 1} dotted parts, more than {MAX_KEY_PARTS}: a campaign key has two (section.name)"
            )


def _parse_toml(path: Path, text: str) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise CampaignError(path, "file", f"is not valid TOML ({error}{_line_shown(text, str(error))})") from None
    except RecursionError:
        raise CampaignError(
            path, "file", f"nests arrays or inline tables too deeply to be read (a campaign value nests at most {MAX_VALUE_DEPTH} deep)"
        ) from None
    except ValueError as error:
        # int() of a literal beyond Python's limit on digits; the advice to raise the limit is for programmers
        raise CampaignError(path, "file", f"is not valid TOML ({str(error).split(';')[0]})") from None
    except MemoryError:
        raise CampaignError(path, "file", "is too large to be read in this machine's memory") from None


def _line_shown(text: str, message: str) -> str:
    """The line a TOML error points at (a key given twice is named by it)."""
    found = re.search(r"at line (\d+), column \d+", message)
    if not found:
        return ""
    lines = text.split("\n")
    number = int(found.group(1))
    if not 1 <= number <= len(lines) or not lines[number - 1].strip():
        return ""
    line = lines[number - 1].strip()
    return f": {line[:80] + '...' if len(line) > 80 else line!r}"


def _check_value_shapes(file, document: dict):
    """Refuse values nested deeper than any parameter takes, and integers beyond the float range,
    before anything formats or converts them. Iterative: a document may nest thousands deep."""
    # (dotted key, value, how deep the value is nested in the key's: a section's table is 0)
    pending = [(str(section), body, 0) for section, body in document.items()]
    while pending:
        key, value, level = pending.pop()
        if isinstance(value, (dict, list)):
            if level > MAX_VALUE_DEPTH:
                raise CampaignError(
                    file, key, f"nests tables or arrays more than {MAX_VALUE_DEPTH} deep; the deepest value a campaign takes, a sweep of tables of rows, nests 3"
                )
            items = value.items() if isinstance(value, dict) else ((None, item) for item in value)
            for name, item in items:
                # names beyond the section, its key and a distribution's parameter add nothing to a message
                child = key if name is None or key.count(".") >= 2 else f"{key}.{name}"
                pending.append((child, item, level + 1))
        elif isinstance(value, int) and not isinstance(value, bool) and abs(value) > LARGEST_NUMBER:
            raise CampaignError(file, key, f"must be a number between {-LARGEST_NUMBER:.4g} and {LARGEST_NUMBER:.4g}, got an integer of {_digits(value)} digits")


def parse_campaign(document: dict, file: str = "<campaign>", text: str | None = None) -> Campaign:
    if not isinstance(document, dict):
        raise CampaignError(file, "file", f"must be a table of sections ([campaign], [tether], ...), got {type(document).__name__}")
    _check_value_shapes(file, document)
    text = text if text is not None else json.dumps(document, sort_keys=True)
    flat: dict[str, object] = {}
    site_body = document.get("site")
    for section, body in document.items():
        if section == "site":
            continue
        if section not in SECTIONS:
            raise CampaignError(file, section, "is not a section; sections are " + ", ".join(SECTIONS) + did_you_mean(section, ALL_KEYS))
        if not isinstance(body, dict):
            raise CampaignError(file, section, "must be a table ([section])")
        for name, value in body.items():
            key = f"{section}.{name}"
            if key not in ALL_KEYS:
                raise CampaignError(file, key, "is not a known key" + did_you_mean(key, ALL_KEYS))
            if key in DERIVED_KEYS:
                raise CampaignError(file, key, f"is set for each case from {DERIVED_KEYS[key]}: give that instead")
            flat[key] = value

    def setting(name, default, kind, check):
        key = f"campaign.{name}"
        value = flat.pop(key, default)
        if isinstance(value, bool) or not isinstance(value, kind) or not check(value):
            raise CampaignError(file, key, f"must be {check.__doc__}, got {value!r}")
        return value

    def positive(v):
        """a number > 0"""
        return math.isfinite(v) and v > 0

    def non_negative_integer(v):
        """an integer >= 0"""
        return v >= 0

    def text_value(v):
        """a non-empty string"""
        return bool(v.strip())

    name = setting("name", Path(file).stem, str, text_value)
    seed = setting("seed", 0, int, non_negative_integer)
    duration = float(setting("duration", 3600.0, (int, float), positive))
    def before_the_end(v):
        return math.isfinite(v) and 0 <= v < duration

    before_the_end.__doc__ = f">= 0 s and < campaign.duration ({duration:g} s)"
    spinup = float(setting("spinup", 0.0, (int, float), before_the_end))
    models = flat.pop("campaign.models", ["curved", "straight"])
    if isinstance(models, str):
        models = [models]
    if not isinstance(models, list) or not models or any(m not in MODELS for m in models) or len(set(models)) != len(models):
        raise CampaignError(file, "campaign.models", f"must be a non-empty list of distinct models from {', '.join(MODELS)}, got {models!r}")
    zipped = flat.pop("campaign.zip", [])
    if not isinstance(zipped, list) or any(not isinstance(g, list) or len(g) < 2 for g in zipped):
        raise CampaignError(file, "campaign.zip", f"must be a list of lists of at least two keys, got {zipped!r}")

    history_interval = flat.pop("output.history_interval", None)
    spectral_interval = flat.pop("output.spectral_interval", 1.0)
    for key, value in (("output.history_interval", history_interval), ("output.spectral_interval", spectral_interval)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float)) or not positive(value)):
            raise CampaignError(file, key, f"must be a number > 0 s, got {value!r}")
    if history_interval is not None and history_interval > duration:
        raise CampaignError(file, "output.history_interval", f"must be <= campaign.duration = {duration:g} s, got {history_interval!r}")
    if history_interval is None and duration < STATISTICS_INTERVAL:
        raise CampaignError(
            file, "campaign.duration", f"must be >= {STATISTICS_INTERVAL:g} s (the sampling of statistics), got {duration!r}"
        )
    if spectral_interval > duration:
        raise CampaignError(file, "output.spectral_interval", f"must be <= campaign.duration = {duration:g} s, got {spectral_interval!r}")

    fatigue = _check_fatigue(file, {key.partition(".")[2]: flat.pop(key) for key in list(flat) if key.startswith("fatigue.")}, "fatigue" in document)

    precision = flat.pop("solver.precision", "float64")
    if isinstance(precision, list):
        raise CampaignError(
            file, "solver.precision",
            f"must be one of {', '.join(repr(p) for p in PRECISIONS)} for the whole campaign (Taichi's precision is fixed per "
            f"process, and a campaign's chunks and workers share it), not a sweep: got {precision!r}",
        )
    if precision not in PRECISIONS:
        raise CampaignError(file, "solver.precision", f"must be one of {', '.join(repr(p) for p in PRECISIONS)}, got {precision!r}")

    realizations = flat.pop("sea.realizations", 1)
    if isinstance(realizations, bool) or not isinstance(realizations, int) or realizations < 1:
        raise CampaignError(file, "sea.realizations", f"must be an integer >= 1, got {realizations!r}")

    campaign = Campaign(
        file=file,
        text=text,
        name=name,
        seed=seed,
        models=tuple(models),
        duration=duration,
        spinup=spinup,
        history_interval=None if history_interval is None else float(history_interval),
        spectral_interval=float(spectral_interval),
        realizations=realizations,
        fatigue=fatigue,
        precision=precision,
    )
    in_zip = {}
    for group_index, group in enumerate(zipped):
        for key in group:
            if key not in CASE_KEYS:
                raise CampaignError(file, "campaign.zip", f"names {key!r}, not a case parameter" + did_you_mean(str(key), ALL_KEYS))
            if key in in_zip:
                first = in_zip[key]
                where = f"twice in group {first + 1}" if first == group_index else f"in groups {first + 1} and {group_index + 1}"
                groups = f"{zipped[first]!r}" if first == group_index else f"{zipped[first]!r} and {group!r}"
                raise CampaignError(file, key, f"is zipped {where} of campaign.zip ({groups}): a parameter advances with one group, once")
            if not isinstance(flat.get(key), list):
                raise CampaignError(file, key, "is zipped in campaign.zip, so it must be a list")
            if key in TABLE_KEYS and not _is_table_sweep(flat[key]):
                raise CampaignError(file, key, "is zipped in campaign.zip, so it must be a list of tables (a sweep), not a single table")
            in_zip[key] = group_index
    for group in zipped:
        lengths = {len(flat[key]) for key in group}
        if len(lengths) != 1:
            raise CampaignError(file, "campaign.zip", f"zips lists of different lengths: " + ", ".join(f"{k} ({len(flat[k])})" for k in group))
    added_groups = set()
    for key, value in flat.items():
        if isinstance(value, dict):
            campaign.sampled[key] = _check_distribution(file, key, value)
        elif isinstance(value, list) and (key not in TABLE_KEYS or _is_table_sweep(value)):
            if not value:
                raise CampaignError(file, key, "is an empty sweep: give at least one value")
            if key in in_zip:
                group_index = in_zip[key]
                if group_index not in added_groups:
                    group = zipped[group_index]
                    campaign.axes.append((tuple(group), list(zip(*(flat[k] for k in group)))))
                    added_groups.add(group_index)
            else:
                campaign.axes.append(((key,), [(v,) for v in value]))
        else:
            campaign.fixed[key] = value
    if realizations > 1:
        campaign.fixed["sea.realizations"] = realizations
    _check_case_count(campaign)
    if site_body is not None:
        if "sea.realizations" in campaign.fixed:
            raise CampaignError(file, "sea.realizations", "is set by site.seeds in a [site] campaign: leave it out")
        campaign.site = _parse_site(file, site_body, {**flat, **campaign.fixed}, seed=campaign.seed)
        _check_case_count(campaign)
    try:
        for index in range(campaign.n_cases):
            campaign.case(index)
    except MemoryError:
        campaign._built.clear()
        raise CampaignError(file, campaign.largest_factor(), f"gives {campaign.count_text()}, more than this machine's memory holds built") from None
    campaign.references = _references(campaign)
    return campaign


def _references(campaign: Campaign) -> str:
    """One line per platform file, drift table or potential-flow database the campaign names, with the sha256 of its
    bytes, and for a platform file that of the drift table it reads: a resumed run whose
    platform changed on disk is refused like one whose campaign file changed. Empty where the
    campaign names none (its identity is then its text's, as it always was)."""
    from ..physics.platform import load_platform

    folder = Path(campaign.file).parent
    lines = []
    for key in ("platform.file", "platform.drift_file", "platform.hydrodynamics_file"):
        for value in campaign.named_values(key):
            path = folder / Path(value).expanduser()
            lines.append(f"\n{key} {value} sha256 {file_digest(path)[1]}")
            if key == "platform.hydrodynamics_file" and path.suffix.lower() == ".1" and path.with_suffix(".3").is_file():
                lines.append(f" .3 sha256 {file_digest(path.with_suffix('.3'))[1]}")  # WAMIT's excitation beside it
            if key == "platform.file":
                platform = load_platform(path).platform
                table, database = platform.drift_table, platform.hydrodynamic_database
                if table is not None:
                    content = repr((table.omega, table.coefficient)).encode()
                    lines.append(f" drift table sha256 {hashlib.sha256(content).hexdigest()}")
                if database is not None:
                    content = repr((database.omega, database.added_mass, database.radiation_damping, database.excitation)).encode()
                    lines.append(f" potential-flow database sha256 {hashlib.sha256(content).hexdigest()}")
    return "".join(lines)


def _check_case_count(campaign: Campaign):
    """Refuse, from the sweeps' sizes alone, more cases than a campaign may hold."""
    if campaign.n_cases > MAX_CASES:
        raise CampaignError(
            campaign.file,
            campaign.largest_factor(),
            f"gives {campaign.count_text()}, more than the {MAX_CASES:,} a campaign may hold (each is built and checked when "
            "the file is read): at most that many, or split the campaign into several files",
        )


def _check_fatigue(file, values: dict, present: bool):
    """The [fatigue] section checked by the library's own rules, errors named by file and key."""
    from ..engine.collectors import CycleCounting
    from ..reliability.fatigue import sn_curve, stress_factor

    if not present:
        return None
    try:
        CycleCounting(**{k: v for k, v in values.items() if k in ("wohler_exponents", "gate", "reference_cycles")})
        if "curve" in values:
            sn_curve(values["curve"]).for_thickness(values.get("thickness"))
            stress_factor(1.0, values.get("stress_per_radian", 0.0), values.get("stress_per_newton", 0.0))
        elif "stress_per_newton" in values or "stress_per_radian" in values or "thickness" in values:
            raise ParameterError("fatigue.curve", None, "given where a stress factor or a thickness is (an S-N preset name or a table)")
    except ParameterError as error:
        raise CampaignError(file, error.key, f"must be {error.requirement}, got {error.value!r}") from None
    except TypeError as error:
        raise CampaignError(file, "fatigue", f"has a value of the wrong type ({error})") from None
    return dict(values)


def _check_distribution(file, key, table):
    kind = table.get("distribution")
    if kind not in DISTRIBUTIONS:
        raise CampaignError(file, key, f"distribution must be one of {', '.join(DISTRIBUTIONS)}, got {kind!r}")
    names = DISTRIBUTIONS[kind]
    extra = set(table) - {"distribution", *names}
    if extra:
        raise CampaignError(file, key, f"{kind} distribution takes {', '.join(names)}; unknown {', '.join(sorted(extra))}")
    for name in names:
        value = table.get(name)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise CampaignError(file, f"{key}.{name}", f"must be a finite number, got {value!r}")
    if kind == "uniform" and not table["low"] < table["high"]:
        raise CampaignError(file, key, f"uniform distribution needs low < high, got low = {table['low']!r}, high = {table['high']!r}")
    if kind == "uniform" and not math.isfinite(float(table["high"]) - float(table["low"])):
        # numpy draws low + (high - low) u, and refuses a width beyond the float range
        raise CampaignError(
            file, key, f"uniform distribution needs high - low within {LARGEST_NUMBER:.4g}, got low = {table['low']!r}, high = {table['high']!r}"
        )
    if kind in ("normal", "lognormal") and not table[names[1]] > 0:
        raise CampaignError(file, f"{key}.{names[1]}", f"must be > 0, got {table[names[1]]!r}")
    if kind == "lognormal" and not table["median"] > 0:
        raise CampaignError(file, f"{key}.median", f"must be > 0, got {table['median']!r}")
    return dict(table)
