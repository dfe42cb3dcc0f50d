"""A site's sea states: hourly records and scatter tables, joint models of Hs and Tz, contours.

Every quantity carries the duration of the sea state it describes (``state_duration``, hours): a
record of hourly (Hs, Tz) values describes one-hour states, a 3-hour scatter diagram three-hour
states. A return period of N years is an exceedance probability per state of
``state_duration / (N * HOURS_PER_YEAR)``, never "per record".

Records (``read_sea_states``):

* the environmental-contour benchmark format (NDBC buoy data): ``;``-separated, one header line,
  ``time (YYYY-MM-DD-HH); significant wave height (m); zero-up-crossing period (s)``, optionally
  gzip-compressed;
* a plain CSV with named columns: Hs as ``significant_height`` / ``hs`` / ``significant wave
  height (m)``, Tz as ``zero_crossing_period`` / ``tz`` / ``zero-up-crossing period (s)``, and an
  optional ``time`` column (ISO dates or ``YYYY-MM-DD-HH``);
* either, with a wind-speed column: ``wind_speed`` / ``wind speed (m/s)`` / ``u10``, or a header
  that names the height, as the coastDat-2 hindcast's ``1-hour mean wind speed at 90m(m/s)``
  (with its ``significant wave height(m)``, ``zero-up-crossing period(s)`` and
  ``time(YYYY-MM-DD-HH)``). The speeds are 1-hour means in m/s; a record's speeds at another
  height than 10 m are brought to 10 m by the ISO 19901-1 / NPD profile
  (:func:`tlp_ti.physics.wind.speed_at_10m`), the height they were given at kept in
  ``wind_height``. Wind records are checked for knots or gusts (:func:`read_sea_states`).

Files may be plain, gzip, bzip2 or xz, UTF-8 or UTF-16 with a byte-order mark; their text is read
as a stream and refused past ``MAXIMUM_TEXT_BYTES`` (a corrupt or truncated archive is a named
error, as is a file past the limit or a line past ``MAXIMUM_LINE_CHARACTERS``).

Rows with a missing or non-finite value (blank, NaN, ``MM``, NDBC's fill values 99/999/9999) are
skipped and counted; so are gaps in the time axis (buoy outages, counted in missing states).
Unreadable rows (too few cells, text that is neither a number nor a time) and implausible states
(Hs above 30 m, Tz above 25 s, steeper than the breaking limit 1/7) are skipped and counted too,
as long as each is at most ``BAD_ROW_FRACTION`` of the rows: more means mixed separators,
swapped columns or wrong units, and the record is refused, as is a median Tz under a second.
Repeated times are refused (a record appended to itself would count every state twice); rows out
of time order are sorted. Negative or zero heights or periods are an error.

Scatter tables (``read_scatter_table``): a CSV whose first cell names the axes (``hs\\tz`` or
``hs\\tp``), whose first row holds the period bin centres and whose first column the height bin
centres, with occurrence counts inside (blank or NaN for none). At most ``MAXIMUM_TABLE_BINS``
bins along either axis; counts must be finite and not negative, every cell a number or blank;
as a record (``to_sea_states``) a table holds whole occurrences, at most ``MAXIMUM_TABLE_STATES``.

Joint models (``fit_joint_model``) are virocon's global hierarchical models: ``"omae2020"`` (an
exponentiated Weibull Hs and a log-normal Tz given Hs, Haselsteiner et al. 2020) and ``"dnv"``
(a 3-parameter Weibull Hs and a log-normal Tz given Hs, DNV-RP-C205), and of wind and waves
``"omae2020-wind"`` (an exponentiated Weibull wind speed V at 10 m, Hs given V an exponentiated
Weibull with the dependence functions of virocon's OMAE2020 V-Hs model, Tz given Hs the
log-normal of the OMAE2020 Hs-Tz model). Contours (``contour``) are virocon's IFORM, ISORM and
direct-sampling contours; of the wind model, the V-Hs contour with Tz at the median of Tz given
Hs, or the whole 3-D surface.

A record of a year cannot tell a 100-year value: :func:`record_extrapolation` says by how much a
return period passes the record's length, and the wind model's contours carry (and warn of) it.

The JONSWAP spectrum is driven by the peak period: ``peak_period`` converts Tz to Tp with the
DNV-RP-C205 relation for the peak-enhancement factor gamma used (given, or the DNV default from
Tp / sqrt(Hs), solved together with Tp).
"""

from __future__ import annotations

import bz2
import contextlib
import copy
import functools
import gzip
import io
import lzma
import math
import os
import re
import stat
import warnings
import zlib
from array import array
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ParameterError, check_choice, check_integer, check_number
from ..physics.spectra import default_gamma
from .steepness import LARGEST_STEEPNESS, SteepnessLimit, steepness

HOURS_PER_YEAR = 365.25 * 24.0
# Smallest exceedance probability per sea state a model's quantiles resolve in float64 (1 - p must
# still differ from 1 by a few ulps).
SMALLEST_EXCEEDANCE = 1e-13
JOINT_MODELS = ("omae2020", "dnv")
CONTOUR_METHODS = ("iform", "isorm", "direct_sampling")
# A record shorter than this many valid sea states cannot support a fit of the joint model's
# dependence functions (virocon slices Hs into intervals and fits each).
MINIMUM_STATES = 200
# The longest sea state a duration may describe: a month.
LONGEST_STATE_HOURS = 24 * 31

HEIGHT_NAMES = ("significant_height", "hs", "significant wave height (m)", "significant_wave_height", "significant wave height(m)")
PERIOD_NAMES = ("zero_crossing_period", "tz", "zero-up-crossing period (s)", "zero_up_crossing_period", "zero-up-crossing period(s)")
TIME_NAMES = ("time", "time (yyyy-mm-dd-hh)", "date", "time(yyyy-mm-dd-hh)")
WIND_NAMES = ("wind_speed", "wind speed (m/s)", "u10")
# A wind-speed header that may name its height and unit: "1-hour mean wind speed at 90m(m/s)".
_WIND_HEADER = re.compile(
    r"^(?:1-hour mean |hourly mean |mean )?wind[ _]speed(?:[ _]at[ _](?P<height>\d+(?:\.\d+)?) ?m)? ?(?:\((?P<unit>[^)]*)\))?$"
)
_METRES_PER_SECOND = frozenset({"m/s", "m s-1", "m s^-1", "ms-1", "m.s-1"})
# The variables of a joint model, in its order: the 2-D models' and the wind model's.
HS_TZ_VARIABLES = ("significant_height", "zero_crossing_period")
WIND_VARIABLES = ("wind_speed", "significant_height", "zero_crossing_period")
WIND_JOINT_MODELS = ("omae2020-wind",)


class SiteError(ParameterError):
    """Bad site input: a file, a column, a value or a setting, named with what is allowed."""


@dataclass
class SeaStates:
    """A record of sea states, one value each of Hs (m) and Tz (s) per state."""

    significant_height: np.ndarray
    zero_crossing_period: np.ndarray
    state_duration: float  # hours
    time: np.ndarray | None = None  # datetime64[s] per state, if the record has times
    source: str = ""
    skipped_rows: int = 0  # rows left out: a missing or non-finite value, unreadable or implausible
    missing_states: int = 0  # states absent from the time axis (gaps)
    unreadable_rows: int = 0  # of the skipped rows: too few cells, or text that is no number or time
    implausible_rows: int = 0  # of the skipped rows: out of the physical ranges, or beyond breaking
    wind_speed: np.ndarray | None = None  # m/s, the 1-hour mean at 10 m per state; None without wind
    wind_height: float | None = None  # m, the height the record gave its wind speeds at

    @property
    def n_states(self) -> int:
        return int(self.significant_height.size)

    @property
    def years(self) -> float:
        """Years of sea states the record holds (without its gaps)."""
        return self.n_states * self.state_duration / HOURS_PER_YEAR

    def extrapolation(self, return_period) -> str:
        """:func:`record_extrapolation` of this record."""
        return record_extrapolation(self.years, return_period)


# A return period up to this many times the record's length is within reach of the record's own
# extremes (a 30-year value of a 10-year record); past it, the value is the fitted model's tail.
EXTRAPOLATION_FACTOR = 3.0


class ExtrapolationWarning(UserWarning):
    """A return value of a period much longer than the record it was fitted to."""


def record_extrapolation(years, return_period) -> str:
    """A caveat where ``return_period`` (years) passes EXTRAPOLATION_FACTOR times a record of
    ``years``: "a 100-year value from 1.0 year of data is an extrapolation by a factor 100"; ""
    within it."""
    years = check_number("record years", years, unit="years", gt=0)
    return_period = check_number("return_period", return_period, unit="years", gt=0, le=1e6)
    factor = return_period / years
    if factor <= EXTRAPOLATION_FACTOR:
        return ""
    length = f"{years:.1f} year" + ("" if f"{years:.1f}" == "1.0" else "s")
    return (
        f"a {return_period:g}-year value from {length} of data is an extrapolation by a factor {factor:.3g}: "
        "it is the fitted model's tail, not the record's, and moves with the choice of model and fit"
    )


def parse_duration(value, key: str = "state_duration") -> float:
    """A sea-state duration in hours from ``"1h"``, ``"3h"``, ``"180min"``, ``"10800s"`` or a
    number of hours."""
    if isinstance(value, str):
        text = value.strip().lower()
        for suffix, hours in (("min", 1 / 60), ("h", 1.0), ("s", 1 / 3600)):
            if text.endswith(suffix):
                try:
                    number = float(text[: -len(suffix)])
                except ValueError:
                    break
                return check_number(key, number * hours, unit="h", gt=0, le=LONGEST_STATE_HOURS)
        raise SiteError(key, value, 'a duration such as "1h", "3h", "180min" or "10800s"')
    return check_number(key, value, unit="h", gt=0, le=LONGEST_STATE_HOURS)


# Reading is bounded in memory and time: a row costs about 30 bytes of text, 120 bytes of memory
# at the peak of reading and a few microseconds. A century of hourly states is about 30 MB of
# text, thirty years of ten-minute states about 55 MB; 128 MiB of text and 5 million rows (600
# MB at the peak) leave room for both. A compressed file is decompressed as a stream and
# refused as soon as its text passes the same size, so a small file that inflates without end
# (a "gzip bomb") stops there; the row limit keeps a file of very short lines within the same
# memory.
MAXIMUM_TEXT_BYTES = 128 * 2**20
MAXIMUM_RECORD_ROWS = 5_000_000
# A line longer than this is no row of a record or a scatter table (2000 bins of numbers fill
# well under a tenth of it); a file without line breaks stops here instead of being read whole.
MAXIMUM_LINE_CHARACTERS = 2**20
# Bins along either axis of a scatter table, at most (as for long_term's discretised models).
MAXIMUM_TABLE_BINS = 2000
# A scatter table spread as a record (two float64 values a state) takes at most 160 MB.
MAXIMUM_TABLE_STATES = 10_000_000
# Plain physical ranges. The largest Hs measured is 19 m (a North Atlantic buoy, February 2013,
# recognised by the WMO), hindcasts of the worst storms stay near 20 m: 30 m leaves half again.
# Zero-crossing periods of the longest swells stay under 20 s; 25 s leaves a quarter more, and a
# peak period of 35 s is that Tz at the smallest Tz / Tp of a JONSWAP sea (0.716, gamma = 1).
LARGEST_SIGNIFICANT_HEIGHT = 30.0
LARGEST_ZERO_CROSSING_PERIOD = 25.0
LARGEST_PEAK_PERIOD = 35.0
# A median Tz under 1 s (waves 1.6 m long) is no offshore site: the real records' medians are
# 4-5 s, their shortest states 1.7-2.5 s. A median this short means minutes, hours or swapped
# columns.
SMALLEST_MEDIAN_PERIOD = 1.0
# Share of a record's rows that may be unreadable, out of range or steeper than waves can be
# (the breaking limit 1/7) before the record is refused rather than those rows skipped: single
# rows are a sensor's spike or a hand edit, while swapped columns, wrong units or mixed
# separators spoil most of a record. The real NDBC and hindcast records have none of any.
BAD_ROW_FRACTION = 0.01
# Wind speeds are 1-hour means at 10 m. The strongest tropical cyclones' 1-minute winds reach
# about 80 m/s, their 1-hour means at 10 m about 60 m/s; extratropical storms stay under 40 m/s. A
# speed above 60 m/s is a spike, a gust or a speed in knots (1 kn = 0.514 m/s).
LARGEST_WIND_SPEED = 60.0
KNOT = 1852.0 / 3600.0  # m/s
# A fully developed sea (Pierson-Moskowitz) of a 1-hour mean wind U10 has Hs = 0.0246 U10^2: the
# highest sea a wind raises, so that U10 = sqrt(Hs / 0.0246) is the least wind that holds a
# wind sea of height Hs. A site's storm states (its highest Hs) are wind seas near full
# development or still growing under a stronger wind: the median of U10 / sqrt(Hs / 0.0246) over
# them is 1.27 in the coastDat-2 North Sea year. By the JONSWAP fetch law (Hs / Hs_PM = 0.0066
# sqrt(g X) / U10 for a fetch X), the ratio passes 2, storm seas under a quarter of the height
# of a fully developed sea of their wind, only for fetches under 60 km at 20 m/s or 130 km at
# 30 m/s: enclosed waters, not the open sea of a floating platform. Past 2 is a record in knots
# (1.94 times the speeds: 2.34 for the coastDat-2 year; a site whose storms are fully developed,
# ratio 1, would come to 1.9 in knots and pass) or of gusts (3-second gusts are 1.3-1.5 times
# the 1-hour mean: caught only where the storms' ratio is already above 1.4).
PIERSON_MOSKOWITZ_HEIGHT = 0.0246  # s^2/m: Hs = 0.0246 U10^2
STORM_SHARE = 0.01  # the storm states: this share of the states of highest Hs ...
STORM_STATES = 20  # ... and at least this many
LARGEST_STORM_WIND_RATIO = 2.0  # median U10 / sqrt(Hs / 0.0246) over the storm states, at most
# Cells that say "no value" (counted as missing, like NaN) rather than being unreadable text.
MISSING_MARKERS = frozenset({"", "nan", "na", "n/a", "mm", "-", "--", "null", "none", "missing", "nat"})
# NDBC's fill values for a missing height or period (99.00) and other fields (999, 9999): no
# sea state has them, so they are missing values rather than states or implausible rows.
FILL_VALUES = frozenset({99.0, 999.0, 9999.0})
_NOT_A_TIME = int(np.datetime64("NaT", "s").view(np.int64))
_COMPRESSIONS = ((b"\x1f\x8b", "gzip"), (b"BZh", "bzip2"), (b"\xfd7zXZ\x00", "xz"))


def _size_text(count: int) -> str:
    return f"{count / 2**20:g} MiB" if count >= 2**20 else f"{count} bytes"


class _TextTooLong(Exception):
    """The text of a site file has passed MAXIMUM_TEXT_BYTES."""


class _CappedStream(io.RawIOBase):
    """A binary stream that fails once more than ``limit`` bytes have been read from it."""

    def __init__(self, stream, limit: int):
        self._stream, self._left = stream, limit

    def readable(self) -> bool:
        return True

    def readinto(self, buffer) -> int:
        count = self._stream.readinto(buffer)
        self._left -= count
        if self._left < 0:
            raise _TextTooLong
        return count


def _text_lines(path: Path):
    """(line number, line) of each line of a site file that holds something (neither blank nor a
    ``#`` comment): plain, gzip, bzip2 or xz; UTF-8 or UTF-16 with a byte-order mark; read as a
    stream of at most MAXIMUM_TEXT_BYTES, no line longer than MAXIMUM_LINE_CHARACTERS."""
    limit = MAXIMUM_TEXT_BYTES
    requirement = f"at most {_size_text(limit)} of text"
    try:
        handle = open(path, "rb")
    except OSError as error:
        raise SiteError("site file", str(path), f"a readable file ({error.strerror or error})") from None
    kind = "text"
    with contextlib.ExitStack() as stack:
        stack.enter_context(handle)
        try:
            status = os.fstat(handle.fileno())
            if stat.S_ISREG(status.st_mode) and status.st_size > limit:
                raise SiteError("site file", f"{path} ({_size_text(status.st_size)})", requirement)
            magic = handle.peek(6)[:6]
            kind = next((name for prefix, name in _COMPRESSIONS if magic.startswith(prefix)), "text")
            if kind == "gzip":
                stream = stack.enter_context(gzip.GzipFile(fileobj=handle, mode="rb"))
            elif kind == "bzip2":
                stream = stack.enter_context(bz2.BZ2File(handle, mode="rb"))
            elif kind == "xz":
                stream = stack.enter_context(lzma.LZMAFile(handle, mode="rb"))
            else:
                stream = handle
            buffered = io.BufferedReader(_CappedStream(stream, limit), 1 << 16)
            encoding = "utf-16" if buffered.peek(2)[:2] in (b"\xff\xfe", b"\xfe\xff") else "utf-8-sig"
            text = io.TextIOWrapper(buffered, encoding=encoding, newline=None)
            number = 0
            while line := text.readline(MAXIMUM_LINE_CHARACTERS + 1):
                number += 1
                if len(line) > MAXIMUM_LINE_CHARACTERS and not line.endswith("\n"):
                    raise SiteError("site file", f"{path} (line {number} runs past {MAXIMUM_LINE_CHARACTERS} characters)", "a text file of rows (lines of a sea state or of a table's counts)")
                # splitlines as well: the line breaks str.splitlines knows beyond \n and \r end rows too.
                for part in line.splitlines():
                    if part.strip() and not part.lstrip().startswith("#"):
                        yield number, part
        except _TextTooLong:
            raise SiteError("site file", f"{path} (its {kind} text passes {_size_text(limit)})", requirement) from None
        except UnicodeDecodeError as error:
            raise SiteError("site file", f"{path} (undecodable bytes: {error.reason})", "a text file in UTF-8, or UTF-16 with a byte-order mark (save other encodings as UTF-8)") from None
        except (OSError, EOFError, zlib.error, lzma.LZMAError) as error:
            what = "readable file" if kind == "text" else f"complete, uncorrupted {kind} file"
            reason = (error.strerror if isinstance(error, OSError) else None) or str(error) or type(error).__name__
            raise SiteError("site file", str(path), f"a {what} ({reason})") from None


def _separator(line: str) -> str:
    return ";" if line.count(";") >= line.count(",") and ";" in line else ","


def _header(lines, what: str, path: Path, requirement: str) -> tuple[str, list[str]]:
    """The separator and the lower-case cells of a file's first line (a SiteError if it has none)."""
    first = next(lines, None)
    if first is None:
        raise SiteError(what, str(path), requirement)
    separator = _separator(first[1])
    return separator, [cell.strip().lower() for cell in first[1].split(separator)]


def _column(header, names, what: str, path: Path, required: bool = True):
    for index, name in enumerate(header):
        if name in names:
            return index
    if required:
        raise SiteError(f"site file {path} column for {what}", ", ".join(header), "one of " + ", ".join(repr(n) for n in names))
    return None


def _float(cell: str) -> float:
    try:
        return float(cell)
    except ValueError:
        return math.nan


def _number(cell: str) -> tuple[float, bool]:
    """A height or period and whether the cell was readable (a number or a missing-value marker)."""
    text = cell.strip()
    try:
        value = float(text)
    except ValueError:
        return math.nan, text.lower() in MISSING_MARKERS
    return (math.nan if value in FILL_VALUES else value), True


def _seconds(cell: str) -> tuple[int, bool]:
    """Seconds since 1970 (NaT's integer for a missing time) and whether the cell was readable."""
    text = cell.strip()
    if text.lower() in MISSING_MARKERS:
        return _NOT_A_TIME, True
    if len(text) == 13 and text[10] == "-":  # YYYY-MM-DD-HH
        text = text[:10] + "T" + text[11:] + ":00"
    try:
        return int(np.datetime64(text, "s").view(np.int64)), True
    except (ValueError, OverflowError, TypeError):
        return _NOT_A_TIME, False


def _snippet(line: str, length: int = 60) -> str:
    return line if len(line) <= length else line[:length] + "..."


def _refuse_implausible(path: Path, header, hs_column: int, tz_column: int, hs: np.ndarray, tz: np.ndarray, lines: np.ndarray) -> np.ndarray:
    """Which of a record's valid states are implausible (to skip); the record refused where more
    than BAD_ROW_FRACTION of them are, or where its median period is below a second."""
    implausible = np.zeros(hs.size, dtype=bool)
    if hs.size == 0:
        return implausible
    allowed = BAD_ROW_FRACTION * hs.size
    share = f"{BAD_ROW_FRACTION:.0%}"
    hs_key, tz_key = f"site file {path} column {header[hs_column]!r}", f"site file {path} column {header[tz_column]!r}"
    for key, values, largest, unit, what in (
        (hs_key, hs, LARGEST_SIGNIFICANT_HEIGHT, "m", "significant wave heights"),
        (tz_key, tz, LARGEST_ZERO_CROSSING_PERIOD, "s", "zero-crossing periods"),
    ):
        outside = values > largest
        if outside.sum() > allowed:
            first = int(np.argmax(outside))
            raise SiteError(
                key,
                f"{int(outside.sum())} of {values.size} sea states above {largest:g} {unit}, the first {values[first]:g} at line {lines[first]}",
                f"{what} in (0, {largest:g}] {unit} in all but {share} of the sea states (are the columns swapped, or the values not in {unit}?)",
            )
        implausible |= outside
    median = float(np.median(tz[~implausible])) if (~implausible).any() else math.inf
    if median < SMALLEST_MEDIAN_PERIOD:
        raise SiteError(tz_key, f"a median of {median:.3g} s", f"zero-crossing periods in seconds with a median of at least {SMALLEST_MEDIAN_PERIOD:g} s (minutes or hours instead of seconds, or swapped columns?)")
    steep = ~implausible & SteepnessLimit(LARGEST_STEEPNESS).exceeded(hs, tz)
    if steep.sum() > allowed:
        first = int(np.argmax(steep))
        raise SiteError(
            f"site file {path} columns {header[hs_column]!r} and {header[tz_column]!r}",
            f"{int(steep.sum())} of {hs.size} sea states steeper than the breaking limit, the first Hs {hs[first]:g} m with Tz {tz[first]:g} s at line {lines[first]}",
            f"sea states that can exist (average steepness 2 pi Hs / (g Tp^2) under 1/7) in all but {share} of them (are the columns swapped, or the periods not in seconds?)",
        )
    return implausible | steep


def _wind_column(header, path: Path, wind_height, required: bool):
    """(column, height in m) of a record's wind speeds, None where it has none: a column of
    WIND_NAMES, or a ``wind speed [at <z>m] [(m/s)]`` header. The height is the header's
    (``at 90m``; ``u10``: 10 m) or ``wind_height``, 10 m if neither says; a header's unit must
    be m/s."""
    given = None if wind_height is None else check_number("wind_height", wind_height, unit="m", gt=0)
    for index, name in enumerate(header):
        match = _WIND_HEADER.match(name)
        if name not in WIND_NAMES and match is None:
            continue
        unit = match.group("unit") if match else None
        if unit is not None and unit.replace(" ", "") not in {u.replace(" ", "") for u in _METRES_PER_SECOND}:
            raise SiteError(f"site file {path} column {name!r}", f"wind speeds in {unit}", f"wind speeds in m/s (1 kn = {KNOT:.4f} m/s, 1 km/h = 1/3.6 m/s)")
        said = 10.0 if name == "u10" else (float(match.group("height")) if match and match.group("height") else None)
        if said is not None and given is not None and given != said:
            raise SiteError("wind_height", given, f"{said:g} m as the column {name!r} of {path} says, or left out")
        height = said if said is not None else (given if given is not None else 10.0)
        if height != 10.0:
            from ..physics.wind import MAX_HEIGHT, MIN_HEIGHT

            key = "wind_height" if said is None else f"site file {path} column {name!r} height"
            height = check_number(key, height, unit="m", ge=MIN_HEIGHT, le=MAX_HEIGHT)
        return index, height
    if required:
        raise SiteError(
            f"site file {path} column for wind speed",
            ", ".join(header),
            "one of " + ", ".join(repr(n) for n in WIND_NAMES) + " or 'wind speed at <z>m (m/s)' (require_wind=True asks for wind)",
        )
    return None


def _refuse_implausible_wind(path: Path, name: str, speed: np.ndarray, hs: np.ndarray, lines: np.ndarray, height: float) -> np.ndarray:
    """Which of a record's valid states have an implausible wind (to skip): negative, or above
    LARGEST_WIND_SPEED at 10 m. The record is refused where more than BAD_ROW_FRACTION of its
    states are, or where its storm states' winds are more than LARGEST_STORM_WIND_RATIO times
    the wind of a fully developed sea of their height (knots, or gusts)."""
    key = f"site file {path} column {name!r}"
    allowed, share = BAD_ROW_FRACTION * speed.size, f"{BAD_ROW_FRACTION:.0%}"
    implausible = np.zeros(speed.size, dtype=bool)
    for outside, what, hint in (
        (speed < 0, "negative wind speeds", "a speed, not a velocity component"),
        (speed > LARGEST_WIND_SPEED, f"wind speeds above {LARGEST_WIND_SPEED:g} m/s at 10 m", "knots? gusts?"),
    ):
        if outside.sum() > allowed:
            first = int(np.argmax(outside))
            raise SiteError(
                key,
                f"{int(outside.sum())} of {speed.size} sea states with {what}, the first {speed[first]:g} m/s at line {lines[first]}",
                f"1-hour mean wind speeds in [0, {LARGEST_WIND_SPEED:g}] m/s at 10 m in all but {share} of the sea states ({hint}; "
                "read_wind=False reads the waves alone)",
            )
        implausible |= outside
    kept = np.flatnonzero(~implausible)
    storms = max(STORM_STATES, int(math.ceil(STORM_SHARE * kept.size)))
    if kept.size >= storms:
        top = kept[np.argsort(hs[kept], kind="stable")[-storms:]]
        ratio = float(np.median(speed[top] / np.sqrt(hs[top] / PIERSON_MOSKOWITZ_HEIGHT)))
        if ratio > LARGEST_STORM_WIND_RATIO:
            at = "" if height == 10.0 else f" (from speeds given at {height:g} m)"
            raise SiteError(
                key,
                f"storm winds {ratio:.3g} times the wind of a fully developed sea of their height: a median U10 of "
                f"{np.median(speed[top]):.3g} m/s{at} over its {storms} states of highest Hs (median {np.median(hs[top]):.3g} m)",
                f"1-hour mean wind speeds in m/s whose storm states' U10 is at most {LARGEST_STORM_WIND_RATIO:g} times "
                f"sqrt(Hs / {PIERSON_MOSKOWITZ_HEIGHT}), the Pierson-Moskowitz wind of a fully developed sea "
                f"(knots? 1 kn = {KNOT:.4f} m/s; gusts instead of 1-hour means? read_wind=False reads the waves alone)",
            )
    return implausible


def read_sea_states(path, state_duration=None, *, require_wind: bool = False, wind_height=None, read_wind: bool = True) -> SeaStates:
    """Read a record of sea states (the benchmark's format or a CSV with named columns).

    ``state_duration`` (hours, or "1h"/"3h"): the duration each value stands for; by default the
    record's most common time step, which a record without times must then be given. What is
    skipped, counted or refused: the module's description.

    Wind (``wind_speed`` of the result, None for a record without): read where the record has a
    wind-speed column (``read_wind=False`` leaves it out); a record without one is an error with
    ``require_wind``. ``wind_height`` (m): the height of the record's speeds where its header does
    not say (default 10 m); speeds at another height are brought to 10 m by the NPD profile.
    A row with a missing or non-finite speed is skipped and counted; negative speeds and speeds
    above LARGEST_WIND_SPEED at 10 m are implausible, skipped and counted (more than
    BAD_ROW_FRACTION of them refuse the record). Speeds in knots, or gusts for 1-hour means,
    are caught by the joint behaviour of wind and waves, since a record's largest speeds alone
    cannot tell them (a calm site's storms in knots stay under 60): the storm states (the
    STORM_SHARE of states of highest Hs, at least STORM_STATES) are wind seas under a wind near
    the Pierson-Moskowitz wind sqrt(Hs / 0.0246) of a fully developed sea of their height, or
    still growing under a stronger one (1.27 times it in the coastDat-2 North Sea year); a
    median ratio past LARGEST_STORM_WIND_RATIO, seas under a quarter of the height their wind
    would raise, refuses the record ("knots?"). The check holds for open-sea sites; a site
    whose storms are fully developed (ratio near 1) would pass in knots (1.9).
    """
    path = Path(path)
    with contextlib.closing(_text_lines(path)) as lines:
        separator, header = _header(lines, "site file", path, "a record with a header line and sea states")
        hs_column = _column(header, HEIGHT_NAMES, "Hs", path)
        tz_column = _column(header, PERIOD_NAMES, "Tz", path)
        time_column = _column(header, TIME_NAMES, "time", path, required=False)
        wind = _wind_column(header, path, wind_height, require_wind) if (read_wind or require_wind) else None
        wind_column, given_height = wind if wind is not None else (None, None)
        width = max(hs_column, tz_column, time_column if time_column is not None else 0, wind_column if wind_column is not None else 0) + 1
        heights, periods, stamps, numbers = array("d"), array("d"), array("q"), array("q")
        speeds = array("d")
        unreadable, first_unreadable = 0, None
        for number, line in lines:
            if len(numbers) == MAXIMUM_RECORD_ROWS:
                raise SiteError("site file", f"{path} (more than {MAXIMUM_RECORD_ROWS} rows)", f"a record of at most {MAXIMUM_RECORD_ROWS} rows")
            cells = line.split(separator)
            if len(cells) >= width:
                height, height_read = _number(cells[hs_column])
                period, period_read = _number(cells[tz_column])
                stamp, stamp_read = _seconds(cells[time_column]) if time_column is not None else (0, True)
                readable = height_read and period_read and stamp_read
                if wind_column is not None:
                    speed, speed_read = _number(cells[wind_column])
                    readable = readable and speed_read
                    speeds.append(speed)
            else:
                height = period = math.nan
                stamp, readable = _NOT_A_TIME, False
                if wind_column is not None:
                    speeds.append(math.nan)
            if not readable:
                unreadable += 1
                if first_unreadable is None:
                    first_unreadable = (number, line)
            heights.append(height)
            periods.append(period)
            stamps.append(stamp)
            numbers.append(number)
    hs, tz, numbers = np.array(heights, dtype=float), np.array(periods, dtype=float), np.array(numbers, dtype=np.int64)
    times = np.array(stamps, dtype=np.int64).view("datetime64[s]") if time_column is not None else None
    speed = np.array(speeds, dtype=float) if wind_column is not None else None
    del heights, periods, stamps, speeds
    if unreadable > BAD_ROW_FRACTION * hs.size:
        number, line = first_unreadable
        raise SiteError(
            f"site file {path}",
            f"{unreadable} of {hs.size} rows unreadable, the first at line {number}: {_snippet(line)}",
            f"rows of {len(header)} cells separated by {separator!r} as in its header, at most {BAD_ROW_FRACTION:.0%} of them unreadable "
            "(cells that are neither numbers, times nor missing values such as NaN; are separators mixed?)",
        )
    if times is not None:
        stamped = np.flatnonzero(~np.isnat(times))
        _, first_index = np.unique(times[stamped], return_index=True)
        if first_index.size < stamped.size:
            repeated = np.ones(stamped.size, dtype=bool)
            repeated[first_index] = False
            where = stamped[np.argmax(repeated)]
            raise SiteError(
                f"site file {path} column {header[time_column]!r}",
                f"{stamped.size - first_index.size} repeated times, the first {times[where]} at line {numbers[where]}",
                "one sea state per time (is the record appended to itself, or are the hours missing from its times?)",
            )
    valid = np.isfinite(hs) & np.isfinite(tz)
    if times is not None:
        valid &= ~np.isnat(times)
    if speed is not None:
        valid &= np.isfinite(speed)
    index = np.flatnonzero(valid)
    for name, values, unit in (("significant wave height", hs, "m"), ("zero-crossing period", tz, "s")):
        bad = index[values[index] <= 0]
        if bad.size:
            raise SiteError(name, f"{values[bad[0]]:g} at line {numbers[bad[0]]} of {path}", f"> 0 {unit} in every row")
    implausible = _refuse_implausible(path, header, hs_column, tz_column, hs[index], tz[index], numbers[index])
    if speed is not None:
        if given_height != 10.0:
            from ..physics.wind import MAX_SPEED, npd_mean_speed, speed_at_10m

            # Negative speeds stay as they are, and speeds past the profile's range become
            # infinite: both are counted as implausible below.
            at = index[speed[index] >= 0]
            beyond = speed[at] > npd_mean_speed(MAX_SPEED, given_height)
            speed[at[beyond]] = math.inf
            speed[at[~beyond]] = speed_at_10m(speed[at[~beyond]], given_height)
        kept = ~implausible
        wind_implausible = np.zeros(index.size, dtype=bool)
        wind_implausible[kept] = _refuse_implausible_wind(path, header[wind_column], speed[index[kept]], hs[index[kept]], numbers[index[kept]], given_height)
        implausible |= wind_implausible
    valid[index[implausible]] = False
    skipped = int((~valid).sum())
    hs, tz = hs[valid], tz[valid]
    if speed is not None:
        speed = speed[valid]
    if times is not None:
        times = times[valid]
        order = np.argsort(times, kind="stable")
        hs, tz, times = hs[order], tz[order], times[order]
        if speed is not None:
            speed = speed[order]
    if hs.size < MINIMUM_STATES:
        raise SiteError("site record", f"{path} ({hs.size} valid sea states)", f"at least {MINIMUM_STATES} valid sea states")
    step_hours = None
    if times is not None:
        steps = np.diff(times).astype("timedelta64[s]").astype(np.int64) / 3600.0
        positive = steps[steps > 0]
        if positive.size:
            values, counts = np.unique(np.round(positive, 6), return_counts=True)
            step_hours = float(values[np.argmax(counts)])
    if state_duration is None:
        if step_hours is None:
            raise SiteError("state_duration", None, "given (hours) for a record without a time column")
        if not step_hours <= LONGEST_STATE_HOURS:
            raise SiteError(
                f"site file {path} column {header[time_column]!r}",
                f"a most common time step of {step_hours:g} h",
                f"a time step (the sea states' duration) of at most {LONGEST_STATE_HOURS:g} h, or state_duration given",
            )
        state_duration = step_hours
    state_duration = parse_duration(state_duration)
    missing = 0
    if times is not None and step_hours is not None:
        steps = np.diff(times).astype("timedelta64[s]").astype(np.int64) / 3600.0
        missing = int(np.sum(np.maximum(np.round(steps / step_hours) - 1, 0)))
    return SeaStates(hs, tz, state_duration, times, str(path), skipped, missing, unreadable, int(implausible.sum()), speed, given_height)


@dataclass
class ScatterTable:
    """Occurrences of sea states per (Hs, period) bin; bins are given by their centres."""

    height_centres: np.ndarray  # m
    period_centres: np.ndarray  # s
    counts: np.ndarray  # (height, period)
    period_kind: str  # "tz" or "tp"
    state_duration: float  # hours
    source: str = ""

    @property
    def probability(self) -> np.ndarray:
        return self.counts / self.counts.sum()

    @staticmethod
    def edges(centres: np.ndarray) -> np.ndarray:
        middles = 0.5 * (centres[1:] + centres[:-1])
        first = centres[0] - (middles[0] - centres[0]) if centres.size > 1 else centres[0] - 0.5
        last = centres[-1] + (centres[-1] - middles[-1]) if centres.size > 1 else centres[0] + 0.5
        return np.concatenate([[max(first, 0.0)], middles, [last]])

    def to_sea_states(self) -> SeaStates:
        """The table as a record: each bin's occurrences spread evenly over the bin (a
        deterministic sample for fitting a joint model)."""
        occurrences = float(self.counts.sum())
        whole = float(np.round(self.counts).sum())
        if not (whole >= 1 and abs(whole - occurrences) <= 0.01 * occurrences):
            raise SiteError("scatter table counts", f"{occurrences:g} occurrences, {whole:g} when rounded to whole ones", "whole occurrences, at least one (scale a table of probabilities or percentages to counts)")
        if whole > MAXIMUM_TABLE_STATES:
            # Checked before the per-bin samples are allocated: a count of 1e12 would need terabytes.
            raise SiteError("scatter table counts", f"{whole:g} occurrences in all", f"at most {MAXIMUM_TABLE_STATES} occurrences to spread as a record")
        h_edges, t_edges = self.edges(self.height_centres), self.edges(self.period_centres)
        hs, tz = [], []
        for i, j in zip(*np.nonzero(self.counts)):
            n = int(round(self.counts[i, j]))
            side = max(1, int(math.ceil(math.sqrt(n))))
            u = (np.arange(n) % side + 0.5) / side
            v = (np.arange(n) // side + 0.5) / max(1, int(math.ceil(n / side)))
            hs.append(h_edges[i] + u * (h_edges[i + 1] - h_edges[i]))
            tz.append(t_edges[j] + v * (t_edges[j + 1] - t_edges[j]))
        hs, tz = np.maximum(np.concatenate(hs), 1e-3), np.concatenate(tz)
        if self.period_kind == "tp":
            tz = zero_crossing_from_peak(hs, tz)
        return SeaStates(hs, tz, self.state_duration, None, self.source)

    def zero_crossing_centres(self) -> np.ndarray:
        """(height, period) Tz of each bin's centre: the period itself for an Hs x Tz table;
        for an Hs x Tp table, Tz of a JONSWAP sea with DNV's default gamma."""
        hs, period = np.meshgrid(self.height_centres, self.period_centres, indexing="ij")
        return period if self.period_kind == "tz" else zero_crossing_from_peak(hs, period)


def zero_crossing_from_peak(significant_height, peak_period) -> np.ndarray:
    """Tz of JONSWAP seas of these Hs and Tp with DNV's default gamma (DNV-RP-C205's Tz / Tp)."""
    hs, tp = np.broadcast_arrays(np.asarray(significant_height, dtype=float), np.asarray(peak_period, dtype=float))
    ratio = np.array([zero_crossing_ratio(default_gamma(h, t)) for h, t in zip(hs.ravel(), tp.ravel())])
    return tp * ratio.reshape(tp.shape)


def read_scatter_table(path, state_duration) -> ScatterTable:
    """Read a scatter diagram: corner cell ``hs\\tz`` (or ``hs\\tp``), period bin centres along
    the first row, height bin centres down the first column, occurrence counts inside.

    Blank, NaN and missing-value cells are empty bins; any other text, a negative or infinite
    count, more counts on a row than period bins, more than MAXIMUM_TABLE_BINS bins along an
    axis, centres beyond the physical ranges and tables whose occurrences lie mostly beyond the
    breaking limit (swapped axes, wrong units) are refused."""
    path = Path(path)
    with contextlib.closing(_text_lines(path)) as lines:
        separator, header = _header(lines, "scatter table", path, "a header row and at least one row of counts")
        corner = header[0].replace(" ", "")
        kind = next((k for k in ("tz", "tp") if corner.endswith(k) and corner.startswith("hs")), None)
        if kind is None:
            raise SiteError("scatter table corner cell", header[0], "'hs\\tz' or 'hs\\tp'")
        width = len(header) - 1
        if width > MAXIMUM_TABLE_BINS:
            raise SiteError(f"scatter table {path} period bins", width, f"at most {MAXIMUM_TABLE_BINS}")
        heights, counts, numbers = [], [], []
        for number, line in lines:
            if len(heights) == MAXIMUM_TABLE_BINS:
                raise SiteError(f"scatter table {path} height bins", f"more than {MAXIMUM_TABLE_BINS} (line {number})", f"at most {MAXIMUM_TABLE_BINS}")
            cells = line.split(separator)
            if any(cell.strip() for cell in cells[width + 1 :]):
                raise SiteError(f"scatter table {path} line {number}", f"{len(cells) - 1} counts", f"at most {width} counts, one per period bin of its header")
            heights.append(_float(cells[0].strip()))
            row = np.zeros(width)
            for column, cell in enumerate(cells[1 : width + 1]):
                row[column] = _count(cell, path, number, column + 2)
            counts.append(row)
            numbers.append(number)
    if not heights:
        raise SiteError("scatter table", str(path), "a header row and at least one row of counts")
    periods = np.array([_float(cell) for cell in header[1:]])
    heights = np.array(heights)
    counts = np.array(counts).reshape(heights.size, width)
    largest_period = LARGEST_ZERO_CROSSING_PERIOD if kind == "tz" else LARGEST_PEAK_PERIOD
    for name, values, unit, largest in (("period bin centres", periods, "s", largest_period), ("height bin centres", heights, "m", LARGEST_SIGNIFICANT_HEIGHT)):
        if not (np.isfinite(values).all() and (values > 0).all() and (np.diff(values) > 0).all()):
            raise SiteError(f"scatter table {name}", values.tolist(), f"finite, > 0 {unit} and increasing")
        if values.size and values[-1] > largest:
            raise SiteError(f"scatter table {path} {name}", f"up to {values[-1]:g} {unit}", f"at most {largest:g} {unit} (are the axes swapped, or the values not in {unit}?)")
    counts = np.nan_to_num(counts, nan=0.0, posinf=math.inf, neginf=-math.inf)
    if (counts < 0).any() or np.isinf(counts).any():
        i, j = np.argwhere((counts < 0) | np.isinf(counts))[0]
        raise SiteError("scatter table counts", f"{counts[i, j]:g} at Hs {heights[i]:g} m, {kind} {periods[j]:g} s (line {numbers[i]} of {path})", "occurrences >= 0 and finite, not all zero")
    with np.errstate(over="ignore"):
        total = counts.sum()
    if not (total > 0 and math.isfinite(total)):
        raise SiteError("scatter table counts", f"a total of {total:g}", "occurrences >= 0, not all zero, with a finite total")
    _refuse_implausible_table(path, heights, periods, counts, kind, total)
    return ScatterTable(heights, periods, counts, kind, parse_duration(state_duration), str(path))


def _count(cell: str, path: Path, number: int, column: int) -> float:
    """A scatter table's occurrence count (NaN for an empty bin); other text is refused."""
    text = cell.strip()
    try:
        return float(text)
    except ValueError:
        if text.lower() in MISSING_MARKERS:
            return math.nan
        raise SiteError(f"scatter table {path} line {number} column {column}", _snippet(text, 40), "an occurrence count: a number >= 0, or blank for none") from None


def _refuse_implausible_table(path: Path, heights: np.ndarray, periods: np.ndarray, counts: np.ndarray, kind: str, total: float) -> None:
    """A table whose occurrences lie beyond the breaking limit (steepness 1/7), or whose median
    period is under a second, in more than BAD_ROW_FRACTION of them is refused."""
    h_index, t_index = np.nonzero(counts)
    hs, period, weight = heights[h_index], periods[t_index], counts[h_index, t_index] / total
    order = np.argsort(period, kind="stable")
    median = period[order][min(int(np.searchsorted(np.cumsum(weight[order]), 0.5)), weight.size - 1)] if weight.size else math.inf
    if median < SMALLEST_MEDIAN_PERIOD:
        raise SiteError(f"scatter table {path} period bin centres", f"a median of {median:.3g} s", f"periods in seconds with a median of at least {SMALLEST_MEDIAN_PERIOD:g} s (minutes or hours instead of seconds, or swapped axes?)")
    steep = steepness(hs, period) > LARGEST_STEEPNESS if kind == "tp" else SteepnessLimit(LARGEST_STEEPNESS).exceeded(hs, period)
    share = float(weight[steep].sum())
    if share > BAD_ROW_FRACTION:
        first = int(np.argmax(steep))
        raise SiteError(
            f"scatter table {path}",
            f"{share:.1%} of the occurrences in bins steeper than the breaking limit, the first Hs {hs[first]:g} m with {kind} {period[first]:g} s",
            f"sea states that can exist (average steepness 2 pi Hs / (g Tp^2) under 1/7) in all but {BAD_ROW_FRACTION:.0%} of the occurrences (are the axes swapped, or the periods not in seconds?)",
        )


# The marginal of Hs of the wind model, F(h) = E[F(h | V)], integrated over V in standard normal
# space: V = F_V^-1(Phi(z)) on an even grid of z in [-8, 8] (trapezoids, weights phi(z) dz), which
# holds the tail of V to exceedances of 6e-16 (past the model's smallest, 1e-13; Phi(z) of a
# larger z rounds to 1, whose quantile is infinite).
_MARGINAL_NORMAL = np.linspace(-8.0, 8.0, 641)


@dataclass
class JointModel:
    """A fitted joint model for sea states of ``state_duration`` hours: of (Hs, Tz), or of wind
    and waves (V, Hs, Tz); ``variables`` names its dimensions in the model's order."""

    model: object  # virocon.GlobalHierarchicalModel
    kind: str
    state_duration: float
    n_states: int
    source: str = ""
    fitted: dict = field(default_factory=dict)
    record: SeaStates | None = None  # the record it was fitted to
    variables: tuple = HS_TZ_VARIABLES

    @property
    def n_dim(self) -> int:
        return len(self.variables)

    @property
    def years(self) -> float:
        """Years of sea states the model was fitted to."""
        return self.n_states * self.state_duration / HOURS_PER_YEAR

    def dimension(self, variable: str) -> int:
        if variable not in self.variables:
            raise SiteError("joint model variable", variable, f"one of {', '.join(self.variables)} of the {self.kind} model")
        return self.variables.index(variable)

    def _wind_nodes(self):
        """(V at the nodes of _MARGINAL_NORMAL, their weights) for the marginal of Hs."""
        from scipy.stats import norm

        weights = norm.pdf(_MARGINAL_NORMAL)
        weights[[0, -1]] *= 0.5
        weights /= weights.sum()
        wind = self.model.distributions[self.dimension("wind_speed")]
        return np.asarray(wind.icdf(norm.cdf(_MARGINAL_NORMAL)), dtype=float), weights

    def height_cdf(self, hs) -> np.ndarray:
        hs = np.atleast_1d(np.asarray(hs, dtype=float))
        dim = self.dimension("significant_height")
        if self.model.conditional_on[dim] is None:
            return np.asarray(self.model.marginal_cdf(hs, dim=dim), dtype=float)
        speeds, weights = self._wind_nodes()
        h, v = np.meshgrid(hs.ravel(), speeds, indexing="ij")
        conditional = np.asarray(self.model.distributions[dim].cdf(h.ravel(), given=v.ravel()), dtype=float).reshape(h.shape)
        return (conditional @ weights).reshape(hs.shape)

    def height_quantile(self, p) -> np.ndarray:
        p = np.atleast_1d(np.asarray(p, dtype=float))
        dim = self.dimension("significant_height")
        if self.model.conditional_on[dim] is None:
            return np.asarray(self.model.marginal_icdf(p, dim=dim), dtype=float)
        # The mixture's quantile lies between the least and the largest of the conditional ones.
        speeds, _ = self._wind_nodes()
        q, v = np.meshgrid(p.ravel(), speeds, indexing="ij")
        conditional = np.asarray(self.model.distributions[dim].icdf(q.ravel(), given=v.ravel()), dtype=float).reshape(q.shape)
        low, high = conditional.min(axis=1), conditional.max(axis=1)
        target = p.ravel()
        for _ in range(60):
            middle = 0.5 * (low + high)
            below = self.height_cdf(middle) < target
            low, high = np.where(below, middle, low), np.where(below, high, middle)
        return (0.5 * (low + high)).reshape(p.shape)

    def _given_height(self, hs: np.ndarray) -> np.ndarray:
        given = np.full((hs.size, self.n_dim), np.nan)
        given[:, self.dimension("significant_height")] = hs.ravel()
        return given

    def period_cdf(self, tz, hs) -> np.ndarray:
        """P(Tz <= tz | Hs = hs), elementwise."""
        tz, hs = np.broadcast_arrays(np.atleast_1d(np.asarray(tz, dtype=float)), np.atleast_1d(np.asarray(hs, dtype=float)))
        dim = self.dimension("zero_crossing_period")
        return np.asarray(self.model.conditional_cdf(tz.ravel(), dim=dim, given=self._given_height(hs)), dtype=float).reshape(tz.shape)

    def period_quantile(self, p, hs) -> np.ndarray:
        p, hs = np.broadcast_arrays(np.atleast_1d(np.asarray(p, dtype=float)), np.atleast_1d(np.asarray(hs, dtype=float)))
        dim = self.dimension("zero_crossing_period")
        return np.asarray(self.model.conditional_icdf(p.ravel(), dim=dim, given=self._given_height(hs)), dtype=float).reshape(p.shape)

    def wind_cdf(self, speed) -> np.ndarray:
        """P(V <= speed) of the wind model's 1-hour mean wind speed at 10 m."""
        dim = self.dimension("wind_speed")
        return np.asarray(self.model.marginal_cdf(np.atleast_1d(np.asarray(speed, dtype=float)), dim=dim), dtype=float)

    def wind_quantile(self, p) -> np.ndarray:
        dim = self.dimension("wind_speed")
        return np.asarray(self.model.marginal_icdf(np.atleast_1d(np.asarray(p, dtype=float)), dim=dim), dtype=float)

    def height_given_wind_cdf(self, hs, speed) -> np.ndarray:
        """P(Hs <= hs | V = speed), elementwise."""
        hs, speed = np.broadcast_arrays(np.atleast_1d(np.asarray(hs, dtype=float)), np.atleast_1d(np.asarray(speed, dtype=float)))
        dim = self.dimension("significant_height")
        given = np.full((hs.size, self.n_dim), np.nan)
        given[:, self.dimension("wind_speed")] = speed.ravel()
        return np.asarray(self.model.conditional_cdf(hs.ravel(), dim=dim, given=given), dtype=float).reshape(hs.shape)

    def height_given_wind_quantile(self, p, speed) -> np.ndarray:
        p, speed = np.broadcast_arrays(np.atleast_1d(np.asarray(p, dtype=float)), np.atleast_1d(np.asarray(speed, dtype=float)))
        dim = self.dimension("significant_height")
        given = np.full((p.size, self.n_dim), np.nan)
        given[:, self.dimension("wind_speed")] = speed.ravel()
        return np.asarray(self.model.conditional_icdf(p.ravel(), dim=dim, given=given), dtype=float).reshape(p.shape)


def _virocon():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import virocon
    return virocon


def fit_joint_model(states: SeaStates, model: str = "omae2020", height_delta: float | None = None, start: "JointModel | None" = None) -> JointModel:
    """Fit virocon's OMAE2020 or DNV Hs-Tz model to a record.

    ``height_delta``: the OMAE2020 model's exponentiated-Weibull shape delta of Hs, if already
    found (the record bootstrap's refits find it by a faster search of the same weighted
    least-squares error, :func:`record_bootstrap.height_delta`); virocon then fits the rest.
    ``start``: a model of the same kind whose dependence functions' coefficients start the
    least-squares fits of Tz given Hs (a refit starts from the record's own fit, and converges in
    fewer steps to the same minimum).

    ``"omae2020-wind"``: the 3-D model of wind and waves (``variables`` V, Hs, Tz) of a record with
    wind (:func:`read_sea_states`): V the exponentiated Weibull of virocon's OMAE2020 V-Hs model,
    Hs given V its exponentiated Weibull (delta = 5) with alpha and beta as its dependence
    functions of V (2 m/s wide intervals), Tz given Hs the OMAE2020 Hs-Tz model's log-normal
    (0.5 m wide intervals of Hs).

    A least-squares fit of a dependence function that virocon stops at scipy's evaluation limit
    is fitted again from the same start with DEPENDENCE_EVALUATION_FACTOR times the limit (the
    wind model's logistic Hs shape on V needs it for about 5.5 % of a one-year record's
    resamples); every fit that virocon finishes is its own."""
    check_choice("model", model, JOINT_MODELS + WIND_JOINT_MODELS)
    virocon = _virocon()
    variables = HS_TZ_VARIABLES
    if model in WIND_JOINT_MODELS:
        if states.wind_speed is None:
            raise SiteError(
                "site record",
                states.source or "(no file)",
                f"a record with wind speeds for the {model} model (read_sea_states(path, require_wind=True): a column "
                + ", ".join(repr(n) for n in WIND_NAMES)
                + " or 'wind speed at <z>m (m/s)')",
            )
        if height_delta is not None:
            raise SiteError("height_delta", height_delta, f"None for the {model} model (its Hs given V holds delta at 5)")
        descriptions, fit_descriptions = _wind_wave_descriptions(virocon)
        variables = WIND_VARIABLES
    else:
        getter = virocon.get_OMAE2020_Hs_Tz if model == "omae2020" else virocon.get_DNVGL_Hs_Tz
        descriptions, fit_descriptions, _ = getter()
    if height_delta is not None and model == "omae2020":
        descriptions[0]["distribution"] = virocon.ExponentiatedWeibullDistribution(f_delta=float(height_delta))
    if start is not None and start.kind == model:
        for index, description in enumerate(descriptions):
            if "parameters" not in description:
                continue
            fitted_dependences = start.model.distributions[index].conditional_parameters
            for name, dependence in description["parameters"].items():
                dependence.parameters = dict(fitted_dependences[name].parameters)
    for description in descriptions:
        for dependence in description.get("parameters", {}).values():
            _refit_past_evaluation_limit(dependence)
    joint = virocon.GlobalHierarchicalModel(descriptions)
    columns = {"wind_speed": states.wind_speed, "significant_height": states.significant_height, "zero_crossing_period": states.zero_crossing_period}
    data = np.column_stack([columns[name] for name in variables])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            joint.fit(data, fit_descriptions=fit_descriptions)
        except (ValueError, RuntimeError, FloatingPointError) as error:
            raise SiteError("site record", states.source, f"a record the {model} model can be fitted to ({error})") from None
    # The fitted parameters, flat, for the record (Hs marginal: its parameters; Tz given Hs: the
    # coefficients of each parameter's dependence function).
    fitted = {}
    prefixes = {"wind_speed": "v", "significant_height": "hs", "zero_crossing_period": "tz"}
    for index, distribution in enumerate(joint.distributions):
        prefix = prefixes[variables[index]]
        values = dict(getattr(distribution, "conditional_parameters", None) or vars(distribution))
        for name, value in values.items():
            if name.startswith("f_"):
                continue  # a parameter held fixed: its value is the parameter's own
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                fitted[f"{prefix}_{name}"] = float(value)
            elif isinstance(getattr(value, "parameters", None), dict):
                for part, coefficient in value.parameters.items():
                    fitted[f"{prefix}_{name}_{part}"] = float(coefficient)
    return JointModel(joint, model, states.state_duration, states.n_states, states.source, fitted, states, variables)


# virocon fits each dependence function by scipy's curve_fit within its default evaluation limit
# (100 evaluations per coefficient with bounds, 200 per coefficient and one without). The wind
# model's logistic dependence of the Hs shape on V, a + b / (1 + exp(c (V - d))), has no
# least-squares minimum of finite coefficients for a record whose highest V intervals pull the
# shape up steeply: the error keeps falling as the midpoint d and the height b run off together
# (over the data the logistic's foot turns into an exponential), and the optimiser follows that
# valley until its tolerance on the error stops it. Of the one-year North Sea record's seasonal
# resamples, 94 % stop within the limit (d up to 80 m/s among them) and the rest past it, at
# 650-1300 evaluations; those are the resamples whose shape rises most, whose N-year Hs is low.
# A fit stopped by the limit is fitted again from the same start with this many times the limit:
# the same optimiser on the same path, carried on to the tolerance the other fits stop at.
DEPENDENCE_EVALUATION_FACTOR = 20


def _refit_past_evaluation_limit(dependence) -> None:
    """``dependence`` (a virocon DependenceFunction) fitted as virocon fits it, but fitted again
    with DEPENDENCE_EVALUATION_FACTOR times the evaluation limit where virocon's fit stops at
    the limit."""
    if dependence.constraints is None and not isinstance(getattr(dependence, "_fit", None), functools.partial):
        dependence._fit = functools.partial(_fit_dependence, dependence, dependence._fit)


def _fit_dependence(dependence, plain, x, y) -> None:
    try:
        plain(x, y)
        return
    except RuntimeError as error:
        reason = str(error.__cause__ or error)
        if "function evaluations" not in reason and "maxfev" not in reason:
            raise
    from scipy.optimize import curve_fit

    # As virocon's own fit (virocon._fitting.fit_function): the weights as curve_fit's sigma, the
    # bounds with None as unbounded, the coefficients it holds as the start.
    start = tuple(dependence.parameters.values())
    weights = None if dependence.weights is None else dependence.weights(x, y)
    options = {}
    if dependence.bounds is None:
        limit = 200 * (len(start) + 1)
    else:
        low = [-np.inf if lower is None else lower for lower, _ in dependence.bounds]
        high = [np.inf if upper is None else upper for _, upper in dependence.bounds]
        options["bounds"] = (low, high)
        limit = 100 * len(start)
    try:
        fitted, _ = curve_fit(dependence, x, y, start, sigma=weights, maxfev=DEPENDENCE_EVALUATION_FACTOR * limit, **options)
    except RuntimeError as error:
        raise RuntimeError(f"Failed to fit dependence function {dependence} within {DEPENDENCE_EVALUATION_FACTOR * limit} evaluations") from error
    dependence.parameters = dict(zip(dependence.parameters, fitted))
    for dependent in dependence.dependents:
        dependent.callback(dependence)


def _wind_wave_descriptions(virocon):
    """virocon's descriptions and fit descriptions of the 3-D model (V, Hs given V, Tz given Hs):
    OMAE2020's V-Hs model and its Hs-Tz model's Tz, which conditions on dimension 1 and slices
    Hs into the Hs-Tz model's intervals."""
    wind, wind_fits, _ = virocon.get_OMAE2020_V_Hs()
    waves, _, _ = virocon.get_OMAE2020_Hs_Tz()
    height = dict(wind[1], intervals=waves[0]["intervals"])
    period = dict(waves[1], conditional_on=1)
    return [wind[0], height, period], [wind_fits[0], wind_fits[1], None]


def exceedance_probability(return_period, state_duration) -> float:
    """Probability per sea state of ``state_duration`` hours that belongs to ``return_period`` years."""
    return_period = check_number("return_period", return_period, unit="years", gt=0, le=1e6)
    state_duration = parse_duration(state_duration)
    alpha = state_duration / (return_period * HOURS_PER_YEAR)
    if not alpha < 1:
        raise SiteError("return_period", return_period, f"longer than one sea state ({state_duration:g} h)")
    if alpha < SMALLEST_EXCEEDANCE:
        longest = state_duration / (SMALLEST_EXCEEDANCE * HOURS_PER_YEAR)
        raise SiteError("return_period", return_period, f"at most {longest:.3g} years for {state_duration:g}-hour sea states")
    return alpha


# The points of a 3-D contour surface, at most: virocon spreads them on the sphere by pairwise
# repulsion, whose arrays grow with the square of their number (2000 points: 100 MB).
MAXIMUM_SURFACE_POINTS = 2000
MEDIAN_PERIOD_RULE = "Tz at each point is the median of Tz given Hs of the fitted model (the contour is of V and Hs)"
SURFACE_PERIOD_RULE = "the full 3-D surface: V, Hs and Tz of each point from a point of the sphere of radius beta"


@dataclass
class WindWaveContour:
    """A contour of the wind model: ``coordinates`` (n, 3) of (V at 10 m in m/s, Hs in m, Tz in s)
    per point, in ``variables`` order. ``period_rule`` says where its Tz comes from;
    ``extrapolation`` is :func:`record_extrapolation` of the record the model was fitted to ("" where
    the record is long enough). ``np.asarray`` of it is its coordinates."""

    coordinates: np.ndarray
    return_period: float
    method: str
    surface: bool
    period_rule: str
    record_years: float
    extrapolation: str = ""
    variables: tuple = WIND_VARIABLES

    def __array__(self, dtype=None, copy=None):
        return np.asarray(self.coordinates, dtype=dtype)

    def __len__(self) -> int:
        return int(self.coordinates.shape[0])

    @property
    def wind_speed(self) -> np.ndarray:
        return self.coordinates[:, 0]

    @property
    def significant_height(self) -> np.ndarray:
        return self.coordinates[:, 1]

    @property
    def zero_crossing_period(self) -> np.ndarray:
        return self.coordinates[:, 2]


def _wind_contour(joint: JointModel, return_period: float, method: str, n_points: int, seed: int, surface: bool) -> WindWaveContour:
    """The wind model's contour: by default of (V, Hs), the model's first two dimensions as a 2-D
    model of their own, Tz at each point the median of Tz given Hs; with ``surface``, the 3-D
    surface of virocon's IFORM or ISORM (points spread on the sphere of radius beta)."""
    if surface and method == "direct_sampling":
        raise SiteError("surface", surface, "False for direct sampling (the 3-D surface is by iform or isorm)")
    if surface:
        n_points = check_integer("n_points", n_points, ge=8, le=MAXIMUM_SURFACE_POINTS)
    alpha = exceedance_probability(return_period, joint.state_duration)
    virocon = _virocon()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if surface:
            shape = virocon.IFORMContour if method == "iform" else virocon.ISORMContour
            coordinates = np.asarray(shape(joint.model, alpha, n_points=n_points).coordinates, dtype=float)
        else:
            # V and Hs given V as a 2-D model of their own: the same fitted distributions.
            plane = copy.copy(joint.model)
            plane.n_dim = 2
            plane.distributions = list(joint.model.distributions[:2])
            plane.conditional_on = list(joint.model.conditional_on[:2])
            plane.interval_slicers = list(joint.model.interval_slicers[:2])
            if method == "iform":
                points = virocon.IFORMContour(plane, alpha, n_points=n_points).coordinates
            elif method == "isorm":
                points = virocon.ISORMContour(plane, alpha, n_points=n_points).coordinates
            else:
                n = int(min(max(100.0 / alpha, 1e5), 2e7))
                sample = plane.draw_sample(n, random_state=np.random.default_rng(seed))
                points = virocon.DirectSamplingContour(plane, alpha, sample=sample, deg_step=360.0 / n_points).coordinates
            points = np.asarray(points, dtype=float)
            coordinates = np.column_stack([points, joint.period_quantile(np.full(points.shape[0], 0.5), points[:, 1])])
    caveat = record_extrapolation(joint.years, return_period)
    if caveat:
        warnings.warn(f"{joint.kind} contour of {joint.source or 'the record'}: {caveat}", ExtrapolationWarning, stacklevel=3)
    return WindWaveContour(coordinates, float(return_period), method, bool(surface), SURFACE_PERIOD_RULE if surface else MEDIAN_PERIOD_RULE, joint.years, caveat)


def contour(joint: JointModel, return_period, method: str = "iform", n_points: int = 180, seed: int = 0, surface: bool = False):
    """(n_points, 2) coordinates (Hs, Tz) of the ``return_period``-year contour by virocon's IFORM,
    ISORM or direct-sampling method; direct sampling draws its Monte Carlo sample from ``seed``.

    Of the wind model (``"omae2020-wind"``): a :class:`WindWaveContour`, the (V, Hs) contour by the
    same method with Tz at each point the median of Tz given Hs, or with ``surface`` the 3-D
    IFORM or ISORM surface of ``n_points`` (at most MAXIMUM_SURFACE_POINTS); where the return
    period passes EXTRAPOLATION_FACTOR times the record's length, it says so
    (``extrapolation``) and warns (:class:`ExtrapolationWarning`)."""
    check_choice("contour_method", method, CONTOUR_METHODS)
    n_points = check_integer("n_points", n_points, ge=8, le=100000)
    if joint.variables != HS_TZ_VARIABLES:
        return _wind_contour(joint, return_period, method, n_points, seed, surface)
    if surface:
        raise SiteError("surface", surface, f"False for the {joint.kind} model of Hs and Tz (its contour is 2-D)")
    alpha = exceedance_probability(return_period, joint.state_duration)
    virocon = _virocon()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if method == "iform":
            coordinates = virocon.IFORMContour(joint.model, alpha, n_points=n_points).coordinates
        elif method == "isorm":
            coordinates = virocon.ISORMContour(joint.model, alpha, n_points=n_points).coordinates
        else:
            n = int(min(max(100.0 / alpha, 1e5), 2e7))
            sample = joint.model.draw_sample(n, random_state=np.random.default_rng(seed))
            coordinates = virocon.DirectSamplingContour(joint.model, alpha, sample=sample, deg_step=360.0 / n_points).coordinates
    return np.asarray(coordinates, dtype=float)


def design_points(coordinates: np.ndarray, count: int) -> np.ndarray:
    """``count`` points along a contour where Hs is highest: the run of the closed contour around
    its largest Hs where Hs stays above half that value, ``count - 1`` of them at even steps of arc
    length (Hs and Tz each scaled to their span) and the point of largest Hs itself."""
    count = check_integer("contour_points", count, ge=1, le=1000)
    hs = coordinates[:, 0]
    n, top = hs.size, int(np.argmax(hs))
    if count == 1:
        return coordinates[[top]]
    upper = hs >= 0.5 * hs[top]
    start = top
    while upper[(start - 1) % n] and (start - 1) % n != top:
        start -= 1
    run = []
    index = start % n
    while upper[index] and len(run) < n:
        run.append(index)
        index = (index + 1) % n
    points = coordinates[run]
    scale = np.maximum(np.ptp(points, axis=0), 1e-9)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*(np.diff(points, axis=0) / scale).T))])
    targets = np.sort(np.append(np.linspace(0.0, arc[-1], count - 1), arc[run.index(top)]))
    return np.column_stack([np.interp(targets, arc, points[:, 0]), np.interp(targets, arc, points[:, 1])])


# DNV-RP-C205 (2010), section 3.5.5: Tz / Tp of the JONSWAP spectrum as a cubic in gamma.
_TZ_OVER_TP = (0.6673, 0.05037, -0.006230, 0.0003341)


def zero_crossing_ratio(gamma) -> float:
    """Tz / Tp of a JONSWAP spectrum (DNV-RP-C205), for 1 <= gamma <= 7."""
    gamma = check_number("sea.gamma", gamma, ge=1.0, le=7.0)
    a, b, c, d = _TZ_OVER_TP
    return a + b * gamma + c * gamma**2 + d * gamma**3


def peak_period(significant_height, zero_crossing_period, gamma=None) -> tuple[float, float]:
    """(Tp, gamma) of a JONSWAP sea with this Hs and Tz: with ``gamma`` given, Tp = Tz / ratio(gamma);
    without, gamma is DNV's default for Tp / sqrt(Hs), solved together with Tp (the default
    falls as Tp grows while the ratio rises with gamma, so one root exists; bisection)."""
    hs = check_number("significant_height", significant_height, unit="m", gt=0)
    tz = check_number("zero_crossing_period", zero_crossing_period, unit="s", gt=0)
    if gamma is not None:
        gamma = check_number("gamma", gamma, ge=1.0, le=7.0)
        return tz / zero_crossing_ratio(gamma), gamma

    def mismatch(tp):
        return tp * zero_crossing_ratio(default_gamma(hs, tp)) - tz

    # gamma lies in [1, 5], so Tp lies between Tz / ratio(5) and Tz / ratio(1); at either end the
    # default gamma may sit on its bound, which makes that end the root.
    low, high = tz / zero_crossing_ratio(5.0), tz / zero_crossing_ratio(1.0)
    if mismatch(low) >= 0:
        return low, default_gamma(hs, low)
    if mismatch(high) <= 0:
        return high, default_gamma(hs, high)
    for _ in range(80):
        middle = 0.5 * (low + high)
        if mismatch(middle) > 0:
            high = middle
        else:
            low = middle
    tp = 0.5 * (low + high)
    return tp, default_gamma(hs, tp)


__all__ = [
    "CONTOUR_METHODS",
    "ExtrapolationWarning",
    "HOURS_PER_YEAR",
    "JOINT_MODELS",
    "JointModel",
    "ScatterTable",
    "SeaStates",
    "SiteError",
    "WIND_JOINT_MODELS",
    "WindWaveContour",
    "contour",
    "design_points",
    "exceedance_probability",
    "fit_joint_model",
    "parse_duration",
    "peak_period",
    "read_scatter_table",
    "read_sea_states",
    "record_extrapolation",
    "zero_crossing_ratio",
]



# What a site file cites: the software, the joint model's publication, the contour method, the
# steepness limit and, where the record is the benchmark's, the data.
VIROCON_REFERENCE = (
    "Haselsteiner, A. F., Lemkuhl, J., Pape, T., Windmeier, K.-L. and Thoben, K.-D. (2019): ViroCon: A software to "
    "compute multivariate extremes using the environmental contour method. SoftwareX 9, 95-101, doi:10.1016/j.softx.2019.01.003"
)
JOINT_MODEL_REFERENCES = {
    "omae2020": (
        "Haselsteiner, A. F., Sander, A., Ohlendorf, J.-H. and Thoben, K.-D. (2020): Global hierarchical models for wind and "
        "wave contours: physical interpretations of the dependence functions. OMAE2020, doi:10.1115/OMAE2020-18668"
    ),
    "dnv": "DNV GL (2017): DNVGL-RP-C205 Environmental conditions and environmental loads, section 3.6.3 (joint model of Hs and Tz)",
}
# The wind model joins OMAE2020's V-Hs and Hs-Tz models, of the same paper.
JOINT_MODEL_REFERENCES["omae2020-wind"] = JOINT_MODEL_REFERENCES["omae2020"]
CONTOUR_REFERENCES = {
    "iform": (
        "Winterstein, S. R., Ude, T. C., Cornell, C. A., Bjerager, P. and Haver, S. (1993): Environmental parameters for "
        "extreme response: inverse FORM with omission factors. ICOSSAR 93, Innsbruck"
    ),
    "isorm": "Chai, W. and Leira, B. J. (2018): Environmental contours based on inverse SORM. Marine Structures 60, 34-51, doi:10.1016/j.marstruc.2018.03.007",
    "direct_sampling": (
        "Huseby, A. B., Vanem, E. and Natvig, B. (2013): A new approach to environmental contours for ocean engineering "
        "applications based on direct Monte Carlo simulations. Ocean Engineering 60, 124-135, doi:10.1016/j.oceaneng.2012.12.034"
    ),
}
STEEPNESS_REFERENCE = "DNV (2010): DNV-RP-C205 Environmental conditions and environmental loads, section 3.5.5 (limiting wave steepness)"
BENCHMARK_REFERENCE = (
    "Haselsteiner, A. F., Coe, R. G., Manuel, L., Nguyen, P. T. T., Martin, N. and Eckert-Gallup, A. (2019): A benchmarking "
    "exercise on estimating extreme environmental conditions: methodology & baseline results. OMAE2019, doi:10.1115/OMAE2019-96523; "
    "its records are buoy data of NOAA's National Data Buoy Center (NDBC), https://www.ndbc.noaa.gov"
)
# The column names of the benchmark's records (read_sea_states takes other names too).
BENCHMARK_COLUMNS = ("significant wave height (m)", "zero-up-crossing period (s)")

# The fitted parameters of each joint model as the site file's variables: (units, long name).
# The dependence functions of Tz given Hs take Hs in metres as a number (as virocon does).
JOINT_PARAMETERS = {
    "omae2020": {
        "hs_alpha": ("m", "scale alpha of the exponentiated Weibull distribution of Hs"),
        "hs_beta": ("1", "shape beta of the exponentiated Weibull distribution of Hs"),
        "hs_delta": ("1", "exponent delta of the exponentiated Weibull distribution of Hs"),
        "tz_mu_a": ("s", "a of mu(Hs) = ln(a + b sqrt(Hs / 9.81)) of the log-normal distribution of Tz given Hs"),
        "tz_mu_b": ("s", "b of mu(Hs) = ln(a + b sqrt(Hs / 9.81)) of the log-normal distribution of Tz given Hs"),
        "tz_mu_c": ("1", "c of the dependence function of mu of Tz given Hs, which mu(Hs) = ln(a + b sqrt(Hs / 9.81)) does not use"),
        "tz_sigma_a": ("1", "a of sigma(Hs) = a + b / (1 + c Hs) of the log-normal distribution of Tz given Hs"),
        "tz_sigma_b": ("1", "b of sigma(Hs) = a + b / (1 + c Hs) of the log-normal distribution of Tz given Hs"),
        "tz_sigma_c": ("1", "c of sigma(Hs) = a + b / (1 + c Hs) of the log-normal distribution of Tz given Hs"),
    },
    "dnv": {
        "hs_alpha": ("m", "scale alpha of the 3-parameter Weibull distribution of Hs"),
        "hs_beta": ("1", "shape beta of the 3-parameter Weibull distribution of Hs"),
        "hs_gamma": ("m", "location gamma of the 3-parameter Weibull distribution of Hs"),
        "tz_mu_a": ("1", "a of mu(Hs) = a + b Hs^c of the log-normal distribution of Tz given Hs"),
        "tz_mu_b": ("1", "b of mu(Hs) = a + b Hs^c of the log-normal distribution of Tz given Hs"),
        "tz_mu_c": ("1", "c of mu(Hs) = a + b Hs^c of the log-normal distribution of Tz given Hs"),
        "tz_sigma_a": ("1", "a of sigma(Hs) = a + b exp(c Hs) of the log-normal distribution of Tz given Hs"),
        "tz_sigma_b": ("1", "b of sigma(Hs) = a + b exp(c Hs) of the log-normal distribution of Tz given Hs"),
        "tz_sigma_c": ("1", "c of sigma(Hs) = a + b exp(c Hs) of the log-normal distribution of Tz given Hs"),
    },
}
JOINT_PARAMETERS["omae2020-wind"] = {
    "v_alpha": ("m s-1", "scale alpha of the exponentiated Weibull distribution of the 1-hour mean wind speed V at 10 m"),
    "v_beta": ("1", "shape beta of the exponentiated Weibull distribution of V"),
    "v_delta": ("1", "exponent delta of the exponentiated Weibull distribution of V"),
    "hs_alpha_a": ("m", "a of alpha(V) = (a + b V^c) / 2.0445^(1 / beta(V)) of the exponentiated Weibull distribution of Hs given V"),
    "hs_alpha_b": ("m", "b of alpha(V) = (a + b V^c) / 2.0445^(1 / beta(V)) of the exponentiated Weibull distribution of Hs given V"),
    "hs_alpha_c": ("1", "c of alpha(V) = (a + b V^c) / 2.0445^(1 / beta(V)) of the exponentiated Weibull distribution of Hs given V"),
    "hs_beta_a": ("1", "a of beta(V) = a + b / (1 + exp(c (V - d))) of the exponentiated Weibull distribution of Hs given V"),
    "hs_beta_b": ("1", "b of beta(V) = a + b / (1 + exp(c (V - d))) of the exponentiated Weibull distribution of Hs given V"),
    "hs_beta_c": ("1", "c of beta(V) = a + b / (1 + exp(c (V - d))) of the exponentiated Weibull distribution of Hs given V"),
    "hs_beta_d": ("1", "d of beta(V) = a + b / (1 + exp(c (V - d))) of the exponentiated Weibull distribution of Hs given V"),
    # Tz given Hs is the OMAE2020 Hs-Tz model's.
    **{name: described for name, described in JOINT_PARAMETERS["omae2020"].items() if name.startswith("tz_")},
}


def _record_file(states: SeaStates) -> tuple[str, bool] | None:
    """(sha256, whether it is in the benchmark's format) of the file the record was read from,
    None if it is no longer there to be read."""
    from ..dataset import file_digest

    path = Path(states.source) if states.source else None
    if path is None or not path.is_file():
        return None
    try:
        digest = file_digest(path)[1]
        with contextlib.closing(_text_lines(path)) as lines:
            _, header = _header(lines, "site file", path, "a header line")
    except (OSError, SiteError):
        return None
    return digest, all(name in header for name in BENCHMARK_COLUMNS)


def site_references(joint: JointModel, method: str, benchmark: bool) -> str:
    """The ``references`` of a site file: virocon, the joint model's publication, the contour
    method's, DNV-RP-C205's steepness limit (applied, or drawn for reference) and, for a
    record of the environmental-contour benchmark, the benchmark and its buoy data."""
    cited = [VIROCON_REFERENCE, JOINT_MODEL_REFERENCES[joint.kind], CONTOUR_REFERENCES[method], STEEPNESS_REFERENCE]
    if benchmark:
        cited.append(BENCHMARK_REFERENCE)
    return "\n".join(cited)


def joint_parameter_variables(joint: JointModel) -> dict:
    """The fitted parameters of ``joint`` as scalar variables ``fitted_<name>`` with units and
    long names."""
    import xarray as xr

    described = JOINT_PARAMETERS.get(joint.kind, {})
    variables = {}
    for name, value in joint.fitted.items():
        units, long_name = described.get(name, ("1", f"fitted parameter {name}"))
        attrs = {"units": units, "long_name": f"{long_name} ({joint.kind} joint model)"}
        if name.startswith("tz_"):
            attrs["comment"] = "the dependence function takes Hs in metres as a number and gives mu of ln(Tz / 1 s) or sigma"
        variables[f"fitted_{name}"] = xr.Variable((), float(value), attrs)
    return variables


def record_from_site_dataset(ds) -> SeaStates:
    """The record a site Dataset (:func:`site_dataset`) holds, as :class:`SeaStates`."""
    time = None
    if "record_time" in ds:
        values = ds["record_time"].values
        # Seconds since 1970 as written, or datetimes if the file was opened with decoded times.
        time = values.astype("datetime64[s]") if np.issubdtype(values.dtype, np.datetime64) else values.astype(np.int64).astype("datetime64[s]")
    states = SeaStates(
        np.asarray(ds["record_significant_height"].values, dtype=float),
        np.asarray(ds["record_zero_crossing_period"].values, dtype=float),
        float(ds.attrs["state_duration_hours"]),
        time,
        str(ds.attrs.get("site_record", "")),
    )
    if "record_wind_speed" in ds:
        states.wind_speed = np.asarray(ds["record_wind_speed"].values, dtype=float)
        states.wind_height = float(ds.attrs.get("record_wind_height", 10.0))
    return states


def site_dataset(
    states: SeaStates, joint: JointModel, return_periods=(1.0, 100.0), method: str = "iform", n_points: int = 180, seed: int = 0, steepness_limit="dnv", gamma=None
):
    """The site's record and its contours as one Dataset: ``significant_height`` and
    ``zero_crossing_period`` along (``return_period`` in years, ``contour_point``), and the record
    itself as ``record_significant_height`` / ``record_zero_crossing_period`` (and ``record_time``)
    along ``sea_state``. With a steepness limit: the contours truncated at it (``truncated_significant_height`` /
    ``truncated_zero_crossing_period`` along ``truncated_point``, NaN past each contour's end)
    and the limit itself (``steepness_limit_zero_crossing_period``, the shortest Tz, along
    ``steepness_limit_significant_height``)."""
    import xarray as xr

    from ..dataset import command_line, provenance, with_attributes
    from .steepness import DNV_LIMIT, parse_steepness_limit, truncate_contour

    limit = parse_steepness_limit(steepness_limit, "steepness_limit")
    wind = joint.variables == WIND_VARIABLES
    if not wind and joint.variables != HS_TZ_VARIABLES:
        raise SiteError("joint model", joint.kind, f"a model of Hs and Tz ({', '.join(JOINT_MODELS)}) or of wind and waves ({', '.join(WIND_JOINT_MODELS)})")

    if isinstance(return_periods, (int, float)):
        return_periods = [return_periods]
    periods = np.array([check_number("return_period", p, unit="years", gt=0, le=1e6) for p in return_periods], dtype=float)
    if periods.size == 0:
        raise SiteError("return_period", [], "at least one return period")
    with warnings.catch_warnings():
        # a short record's extrapolation is stated in the file (record_extrapolation), not warned per contour
        warnings.simplefilter("ignore", ExtrapolationWarning)
        contours = [contour(joint, period, method, n_points, seed) for period in periods]
    wind_speeds = None
    if wind:
        # (V, Hs, Tz) -> (Hs, Tz) with V beside: a V-Hs contour with the median Tz given Hs, which the
        # steepness limit moves onto itself point by point (it is no closed curve in Hs and Tz)
        wind_speeds = np.array([c.wind_speed for c in contours])
        coordinates = np.array([np.column_stack([c.significant_height, c.zero_crossing_period]) for c in contours])
        truncated = []
        for c in coordinates:
            tz = c[:, 1]
            if limit is not None:
                tz = np.where(limit.exceeded(c[:, 0], tz, gamma), limit.limiting_zero_crossing_period(c[:, 0], gamma), tz)
            truncated.append(np.column_stack([c[:, 0], tz]))
    else:
        coordinates = np.array(contours)
        truncated = [truncate_contour(c, limit, gamma) for c in coordinates]
    padded = np.full((periods.size, max(len(t) for t in truncated), 2), np.nan)
    for index, points in enumerate(truncated):
        padded[index, : len(points)] = points
    reference = limit if limit is not None else DNV_LIMIT
    limit_heights = np.linspace(0.05, 1.25 * float(np.nanmax(coordinates[:, :, 0])), 120)
    ds = xr.Dataset(
        {
            "significant_height": (("return_period", "contour_point"), coordinates[:, :, 0]),
            "zero_crossing_period": (("return_period", "contour_point"), coordinates[:, :, 1]),
            "truncated_significant_height": (("return_period", "truncated_point"), padded[:, :, 0]),
            "truncated_zero_crossing_period": (("return_period", "truncated_point"), padded[:, :, 1]),
            "steepness_limit_zero_crossing_period": ("steepness_limit_significant_height", reference.limiting_zero_crossing_period(limit_heights, gamma)),
            "record_significant_height": ("sea_state", states.significant_height),
            "record_zero_crossing_period": ("sea_state", states.zero_crossing_period),
        },
        coords={"return_period": periods, "steepness_limit_significant_height": limit_heights},
    )
    if states.time is not None:
        # The times let the record be resampled again from this file (calendar-month blocks).
        ds["record_time"] = ("sea_state", states.time.astype("datetime64[s]").astype(np.int64))
    if wind:
        ds["wind_speed"] = (("return_period", "contour_point"), wind_speeds)
        ds["record_wind_speed"] = ("sea_state", np.asarray(states.wind_speed, dtype=float))
    with_attributes(ds)
    ds = ds.assign(joint_parameter_variables(joint))
    record = _record_file(states)
    made_by = command_line("tlp_ti.reliability.site.site_dataset")
    made_by += f": record {Path(states.source).name}" + (f" (sha256 {record[0]})" if record else "")
    ds.attrs.update(
        provenance(
            "Sea states of a site: record, joint model of " + ("wind speed, Hs and Tz" if wind else "Hs and Tz") + ", environmental contours",
            made_by,
            references=site_references(joint, method, benchmark=record is not None and record[1]),
        )
    )
    ds.attrs["source"] += f", virocon {_virocon().__version__}"
    ds.attrs.update(
        {
            "site_record": Path(states.source).name,
            "state_duration_hours": states.state_duration,
            "record_years": states.years,
            "record_skipped_rows": states.skipped_rows,
            "record_missing_states": states.missing_states,
            "joint_model": joint.kind,
            "contour_method": method,
            "steepness_limit": limit.name if limit is not None else "none",
            "steepness_limit_description": (limit or DNV_LIMIT).label + ("" if limit is not None else " (drawn for reference, not applied)"),
            "record_states_beyond_steepness_limit": int(reference.exceeded(states.significant_height, states.zero_crossing_period, gamma).sum()),
            "contour_exceedance_probability_per_state": np.array([exceedance_probability(p, joint.state_duration) for p in periods]),
            "joint_variables": " ".join(joint.variables),
        }
    )
    if wind:
        ds.attrs["record_wind_height"] = float(states.wind_height or 10.0)
        ds.attrs["contour_period_rule"] = contours[0].period_rule
    extrapolation = record_extrapolation(states.years, float(periods.max()))
    if extrapolation:
        ds.attrs["record_extrapolation"] = extrapolation
    return ds


# Hs bins of the conditional diagnostic: equal widths over the record's range, each compared where
# it holds at least this many sea states, and the Tz quantiles compared in each.
DIAGNOSTIC_HEIGHT_BINS = 10
DIAGNOSTIC_BIN_STATES = 30
DIAGNOSTIC_PERIOD_QUANTILES = (0.05, 0.5, 0.95)
# Points of the quantile-quantile curves: every sea state of a short record, else this many
# probabilities spaced evenly in log(1 - F), so that the tail, where contours live, is drawn.
DIAGNOSTIC_QQ_POINTS = 400


def _qq_levels(n: int) -> np.ndarray:
    """Ranks (0-based, ascending) of the quantile-quantile points of a sample of ``n``."""
    if n <= DIAGNOSTIC_QQ_POINTS:
        return np.arange(n)
    from_top = np.unique(np.round(np.geomspace(1.0, n, DIAGNOSTIC_QQ_POINTS)).astype(int))
    return np.unique(np.concatenate([n - from_top, np.linspace(0, n - 1, DIAGNOSTIC_QQ_POINTS // 4).astype(int)]))


def joint_model_diagnostics(joint: JointModel, site=None, states: SeaStates | None = None):
    """How well the fitted joint model describes its record, as a Dataset for
    :func:`tlp_ti.plots.joint_model_diagnostics`:

    * the marginal of Hs: the record's Hs at Gringorten positions F (``qq_probability``) against
      the model's quantile there (``qq_record_significant_height``, ``qq_model_significant_height``);
    * Tz given Hs per bin of Hs (``height_bin``, :data:`DIAGNOSTIC_HEIGHT_BINS` of equal width, the
      top ones merged to :data:`DIAGNOSTIC_BIN_STATES` states; NaN in a bin with fewer): the record's Tz quantiles of :data:`DIAGNOSTIC_PERIOD_QUANTILES` in the bin
      against the model's at the bin's median Hs (``record_period_quantile``,
      ``model_period_quantile``);
    * the probability-integral transform u = F(Tz | Hs) of every state, sorted against uniform
      positions (``pit_position``, ``pit_value``): on the 1:1 line where the conditional model
      holds;
    * with ``site`` (:func:`site_dataset`): the record's states outside each contour
      (``states_outside_contour`` along ``return_period``) and, where the steepness limit was
      applied, outside each truncated contour (``states_outside_truncated_contour``).

    ``states``: the record (default: the one the model was fitted to).

    Of the wind model, also the marginal of V as the marginal of Hs (``qq_record_wind_speed``,
    ``qq_model_wind_speed``); its marginal of Hs is the model's, integrated over V."""
    import xarray as xr
    from matplotlib.path import Path as Polygon

    states = states or joint.record
    if states is None:
        raise SiteError("joint model", joint.kind, "fitted to a record (fit_joint_model) or given one (states=)")
    if "wind_speed" in joint.variables and states.wind_speed is None:
        raise SiteError("site record", states.source or "(no file)", f"a record with wind speeds for the diagnostics of the {joint.kind} model")
    hs, tz = np.asarray(states.significant_height, dtype=float), np.asarray(states.zero_crossing_period, dtype=float)
    n = hs.size
    order = np.sort(hs)
    positions = (np.arange(1, n + 1) - 0.44) / (n + 0.12)
    ranks = _qq_levels(n)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model_hs = joint.height_quantile(positions[ranks])
    # Bins of equal width, as virocon fits the dependence functions, the top ones merged until
    # the highest holds enough states: the tail, where the contours lie, keeps bins of its own.
    edges = np.linspace(float(hs.min()), float(hs.max()), DIAGNOSTIC_HEIGHT_BINS + 1)
    while edges.size > 2 and np.count_nonzero(hs >= edges[-2]) < DIAGNOSTIC_BIN_STATES:
        edges = np.delete(edges, -2)
    which = np.clip(np.searchsorted(edges, hs, side="right") - 1, 0, edges.size - 2)
    levels = np.asarray(DIAGNOSTIC_PERIOD_QUANTILES, dtype=float)
    medians = np.full(edges.size - 1, np.nan)
    record_q = np.full((edges.size - 1, levels.size), np.nan)
    model_q = np.full((edges.size - 1, levels.size), np.nan)
    counts = np.zeros(edges.size - 1, dtype=np.int64)
    for b in range(edges.size - 1):
        members = which == b
        counts[b] = int(members.sum())
        if counts[b] < DIAGNOSTIC_BIN_STATES:
            continue  # too few states for their quantiles to say anything
        medians[b] = float(np.median(hs[members]))
        record_q[b] = np.quantile(tz[members], levels)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            model_q[b] = joint.period_quantile(levels, np.full(levels.size, medians[b]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pit = np.sort(joint.period_cdf(tz, hs))
    ds = xr.Dataset(
        {
            "qq_record_significant_height": ("qq_point", order[ranks], {"units": "m", "long_name": "significant wave height of the record at the plotting position"}),
            "qq_model_significant_height": ("qq_point", model_hs, {"units": "m", "long_name": "significant wave height of the fitted marginal at the plotting position"}),
            "qq_probability": ("qq_point", positions[ranks], {"units": "1", "long_name": "Gringorten plotting position (i - 0.44) / (n + 0.12)"}),
            "bin_median_significant_height": ("height_bin", medians, {"units": "m", "long_name": "median Hs of the record's states in the bin"}),
            "bin_states": ("height_bin", counts, {"units": "1", "long_name": "sea states of the record in the bin"}),
            "record_period_quantile": (("height_bin", "period_quantile"), record_q, {"units": "s", "long_name": "quantile of the record's Tz in the Hs bin"}),
            "model_period_quantile": (("height_bin", "period_quantile"), model_q, {"units": "s", "long_name": "quantile of the fitted Tz given the bin's median Hs"}),
            "pit_position": ("pit_point", positions[ranks], {"units": "1", "long_name": "uniform plotting position"}),
            "pit_value": ("pit_point", pit[ranks], {"units": "1", "long_name": "sorted F(Tz | Hs) of the record's states under the fitted model"}),
        },
        coords={
            "period_quantile": ("period_quantile", levels, {"units": "1"}),
            "height_bin_low": ("height_bin", edges[:-1], {"units": "m"}),
            "height_bin_high": ("height_bin", edges[1:], {"units": "m"}),
        },
        attrs={"joint_model": joint.kind, "record_states": n, "site_record": Path(states.source).name if states.source else ""},
    )
    if "wind_speed" in joint.variables:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            model_v = joint.wind_quantile(positions[ranks])
        ds["qq_record_wind_speed"] = ("qq_point", np.sort(np.asarray(states.wind_speed, dtype=float))[ranks], {"units": "m s-1", "long_name": "1-hour mean wind speed at 10 m of the record at the plotting position"})
        ds["qq_model_wind_speed"] = ("qq_point", model_v, {"units": "m s-1", "long_name": "1-hour mean wind speed at 10 m of the fitted marginal at the plotting position"})
    if site is not None:
        outside = []
        wind_contours = "wind_speed" in site and states.wind_speed is not None
        for index in range(site.sizes["return_period"]):
            if wind_contours:
                # a wind model's contour is a closed curve in (V, Hs), its Tz the median given Hs
                polygon = Polygon(np.column_stack([site.wind_speed.values[index], site.significant_height.values[index]]))
                inside = polygon.contains_points(np.column_stack([np.asarray(states.wind_speed, dtype=float), hs]))
            else:
                polygon = Polygon(np.column_stack([site.zero_crossing_period.values[index], site.significant_height.values[index]]))
                inside = polygon.contains_points(np.column_stack([tz, hs]))
            outside.append(int((~inside).sum()))
        ds["states_outside_contour"] = ("return_period", np.array(outside), {"units": "1", "long_name": "sea states of the record outside the contour"})
        if wind_contours:
            ds.attrs["contour_plane"] = "wind speed and Hs"
        elif "truncated_significant_height" in site and site.attrs.get("steepness_limit", "none") != "none":
            truncated = []
            for index in range(site.sizes["return_period"]):
                hs_t, tz_t = site.truncated_significant_height.values[index], site.truncated_zero_crossing_period.values[index]
                keep = np.isfinite(hs_t) & np.isfinite(tz_t)
                polygon = Polygon(np.column_stack([tz_t[keep], hs_t[keep]]))
                truncated.append(int((~polygon.contains_points(np.column_stack([tz, hs]))).sum()))
            ds["states_outside_truncated_contour"] = (
                "return_period", np.array(truncated), {"units": "1", "long_name": "sea states of the record outside the contour truncated at the steepness limit"}
            )
        ds = ds.assign_coords(return_period=("return_period", site.return_period.values, {"units": "years"}))
        ds.attrs["contour_method"] = str(site.attrs.get("contour_method", ""))
        ds.attrs["state_duration_hours"] = float(site.attrs.get("state_duration_hours", states.state_duration))
    return ds
