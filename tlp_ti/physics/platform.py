"""The platform hull as Morison volume elements; platforms (hull, mass, tethers, design depth) from TOML files, and the presets.

Each element ``j`` carries the force
``rho Cm_j V_j du/dt + 1/2 rho Cd_j A_j |U_j + u_j - Y'| (U_j + u_j - Y')``
(current ``U``, wave particle velocity ``u``, platform velocity ``Y'``); the part
``(Cm_j - 1) rho V_j Y''`` of the inertia is the surge added mass ``A`` on the left-hand side.

Platforms from TOML files
-------------------------
Platforms from TOML files: the hull, its mass, its tethers and the water depth it was designed for.

A platform file holds

* ``name`` and ``description`` (text);
* ``[platform]``: ``mass`` (kg), ``water_depth`` (m, ``inf`` for deep water), optionally
  ``slices_per_column`` (5), ``check_balance`` (true), ``balance_tolerance`` (0.05) and
  ``diffraction`` (``"none"`` or ``"maccamy-fuchs"``: the columns' wave inertia by MacCamy-Fuchs,
  :mod:`tlp_ti.physics.diffraction`), the wind-exposed part above the water (``wind_area`` m^2,
  the height of its centre ``wind_height`` m and its ``wind_shape_coefficient``), and the wave
  drift (``drift``: ``"none"``, ``"mean"`` or ``"newman"``, and ``drift_file``, a table of the
  mean drift coefficient by frequency, relative to the platform file's folder; see
  :mod:`tlp_ti.physics.drift`), and the columns' drag up to the instantaneous free surface
  (``splash_zone``: ``"none"``, ``"extrapolated"`` or ``"wheeler"``; see :class:`Platform`), and
  the hull's linear hydrodynamics (``hydrodynamics``: ``"morison"`` or ``"potential-flow"``, with
  ``hydrodynamics_file``, a BEM database relative to the platform file's folder; see
  :mod:`tlp_ti.physics.potential_flow`);
* the hull, any mix of ``[[column]]`` (vertical circular columns through the surface: ``x``, ``y``,
  ``diameter``, ``draft``, ``drag_coefficient``, ``inertia_coefficient``), ``[[pontoon]]``
  (horizontal rectangular members: ``start`` and ``end`` = [x, y], ``width``, ``height``,
  ``bottom_depth``, ``drag_coefficient``, ``added_mass_coefficient``, optionally ``slices``) and
  ``[[element]]`` (Morison elements as :class:`~tlp_ti.physics.platform.MorisonElement` takes them);
* ``[tether]``: ``length``, ``mass_per_length``, ``diameter``, ``tension`` (each tether's),
  ``added_mass_coefficient``, ``drag_coefficient``, and ``[[tether.group]]``: ``count`` tethers at
  ``column`` (1-based, in the order of the ``[[column]]`` tables) or at ``x``, ``y``.

x is the surge direction. A pontoon's force follows the cross-flow principle: only the velocity
normal to its axis loads it, so a member at angle theta to x has ``Cd sin^2(theta)`` on the area
``height * length * |sin(theta)|`` and ``Cm = 1 + Ca sin^2(theta)``; along x it keeps only the
Froude-Krylov inertia of its volume.

Every value is checked as it is read (``ParameterError`` naming the file and the field), and so is
the whole: columns that overlap, tethers at a column that does not exist, a tether longer than the
water under the keel, and, unless ``check_balance`` is false, a displacement that does not carry
the mass and the pretension (``rho g V - M g = n T`` within ``balance_tolerance``), which also
catches a mass or a diameter in the wrong unit. The model's tether is an inextensible string under
constant tension: a file's axial stiffness or the tension's change along the tether have no place.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
from dataclasses import dataclass
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from ..errors import ParameterError, check_bool, check_choice, check_integer, check_number, did_you_mean

# How the wave inertia of the columns is taken: Morison's Cm ("none") or MacCamy-Fuchs's
# frequency-dependent coefficient and phase (tlp_ti.physics.diffraction).
DIFFRACTION_MODELS = ("none", "maccamy-fuchs")
# Second-order wave drift on the hull (tlp_ti.physics.drift): none, its mean only, or the mean and
# the slow drift by Newman's approximation.
DRIFT_MODELS = ("none", "mean", "newman")
# The columns' drag in the splash zone: wetted to the still-water level only ("none"), to the
# instantaneous elevation with the kinematics above z = 0 those at z = 0 ("extrapolated",
# DNV-RP-C205's vertical stretching), or with Wheeler's stretching.
SPLASH_ZONE_MODELS = ("none", "extrapolated", "wheeler")
# The hull's linear surge hydrodynamics: Morison's (inertia and added mass of each element) or a
# potential-flow (BEM) database's (tlp_ti.physics.potential_flow), the drag Morison's in both.
HYDRODYNAMICS_MODELS = ("morison", "potential-flow")
# The wind-exposed area's centre, m above still water: where the wind profile is taken.
WIND_HEIGHTS = (1.0, 1000.0)


@dataclass(frozen=True)
class MorisonElement:
    """One volume element of the submerged hull.

    ``x`` is the element centre's horizontal position along the surge direction (m, from the
    platform's reference point), ``depth`` the centre's depth below still water (m, positive down),
    ``height`` the element's vertical extent (m), ``area`` the area projected on a plane normal to
    the current (m^2).
    """

    x: float
    depth: float
    volume: float
    area: float
    drag_coefficient: float
    inertia_coefficient: float
    height: float = 0.0

    def validate(self, key: str) -> "MorisonElement":
        set_ = object.__setattr__
        set_(self, "x", check_number(f"{key}.x", self.x, unit="m"))
        set_(self, "depth", check_number(f"{key}.depth", self.depth, unit="m", ge=0))
        set_(self, "volume", check_number(f"{key}.volume", self.volume, unit="m^3", ge=0))
        set_(self, "area", check_number(f"{key}.area", self.area, unit="m^2", ge=0))
        set_(self, "drag_coefficient", check_number(f"{key}.drag_coefficient", self.drag_coefficient, ge=0))
        set_(
            self,
            "inertia_coefficient",
            check_number(f"{key}.inertia_coefficient", self.inertia_coefficient, ge=1),
        )
        set_(self, "height", check_number(f"{key}.height", self.height, unit="m", ge=0))
        if self.height / 2 > self.depth:
            raise ParameterError(f"{key}.height", self.height, f"<= 2 x depth = {2 * self.depth:g} m (element above the surface)")
        return self

    @property
    def bottom_depth(self) -> float:
        return self.depth + 0.5 * self.height


@dataclass(frozen=True)
class Platform:
    """The hull: its ``mass`` (kg) and Morison ``elements``; ``preset`` names it (the preset's or the
    platform file's ``name``), ``file`` is the platform file it was read from (None for a preset or
    a hull built in Python). ``diffraction``: ``"none"`` (Morison inertia on every element) or
    ``"maccamy-fuchs"`` (the column slices' wave inertia by MacCamy-Fuchs, per wave component;
    pontoons and other elements, the drag and the added mass stay Morison's).

    Above the water: ``wind_area`` (m^2, projected on a plane normal to the wind) whose centre is
    ``wind_height`` m above still water, with ``wind_shape_coefficient``; the wind's force is
    ``0.5 rho_air Cs A |V - Y'| (V - Y')`` (:mod:`tlp_ti.physics.wind`). ``drift``: the
    second-order wave drift, ``"none"``, ``"mean"`` or ``"newman"`` (:mod:`tlp_ti.physics.drift`),
    from ``drift_table`` (a :class:`~tlp_ti.physics.drift.DriftTable`).

    ``splash_zone``: where the columns' drag ends. ``"none"``: at still water (z = 0), the paper's
    model. ``"extrapolated"`` (DNV-RP-C205's vertical stretching): at the instantaneous elevation
    eta(t) at the column's position, the current and wave above z = 0 those at z = 0, and for
    eta < 0 the dry strip [eta, 0] taken off. ``"wheeler"``: Wheeler's stretching, the linear
    kinematics (current included) of z' = (z - eta) d / (d + eta) at z (d the water depth; deep
    water z' = z - eta): the column from the keel -h to eta is (1 + eta/d) times its linear
    integral from z'_b = (-h - eta) d / (d + eta) to 0, its elements times 1 + eta/d and a strip
    of length eta (1 - h/d) with the keel's kinematics. The columns are :meth:`columns`; pontoons
    and other elements keep the linear kinematics at their mean depth and their wetted length.

    ``hydrodynamics``: ``"morison"`` (each element's inertia Cm and added mass (Cm - 1) rho V) or
    ``"potential-flow"``: the wave excitation per frequency, the added mass and the radiation
    damping of the whole hull from ``hydrodynamic_database`` (a
    :class:`~tlp_ti.physics.potential_flow.HydrodynamicDatabase`, e.g. capytaine's output), the
    elements keeping only their drag (see :mod:`tlp_ti.physics.potential_flow` for how the surge
    equation carries the database)."""

    mass: float = 4.5e7
    elements: tuple = ()
    preset: str = "custom"
    file: str | None = None
    diffraction: str = "none"
    wind_area: float = 0.0
    wind_height: float = 10.0
    wind_shape_coefficient: float = 1.0
    drift: str = "none"
    drift_table: object = None
    splash_zone: str = "none"
    hydrodynamics: str = "morison"
    hydrodynamic_database: object = None

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "mass", check_number("platform.mass", self.mass, unit="kg", gt=0))
        elements = tuple(self.elements)
        if not elements:
            raise ParameterError("platform.elements", self.elements, "a non-empty list of Morison elements")
        for index, element in enumerate(elements):
            if not isinstance(element, MorisonElement):
                raise ParameterError(f"platform.elements[{index}]", element, "a MorisonElement")
            element.validate(f"platform.elements[{index}]")
        set_(self, "elements", elements)
        if self.file is not None and not isinstance(self.file, str):
            raise ParameterError("platform.file", self.file, "the path of the platform file, a string, or None")
        check_choice("platform.diffraction", self.diffraction, DIFFRACTION_MODELS)
        set_(self, "wind_area", check_number("platform.wind_area", self.wind_area, unit="m^2", ge=0, le=1e6))
        low, high = WIND_HEIGHTS
        set_(self, "wind_height", check_number("platform.wind_height", self.wind_height, unit="m", ge=low, le=high))
        set_(self, "wind_shape_coefficient", check_number("platform.wind_shape_coefficient", self.wind_shape_coefficient, ge=0, le=5))
        check_choice("platform.drift", self.drift, DRIFT_MODELS)
        check_choice("platform.splash_zone", self.splash_zone, SPLASH_ZONE_MODELS)
        check_choice("platform.hydrodynamics", self.hydrodynamics, HYDRODYNAMICS_MODELS)
        if self.hydrodynamic_database is not None:
            from .potential_flow import HydrodynamicDatabase

            if not isinstance(self.hydrodynamic_database, HydrodynamicDatabase):
                raise ParameterError("platform.hydrodynamic_database", self.hydrodynamic_database, "a tlp_ti.physics.potential_flow.HydrodynamicDatabase or None")
        if self.hydrodynamics == "potential-flow":
            if self.hydrodynamic_database is None:
                raise ParameterError(
                    "platform.hydrodynamics_file", None,
                    "a potential-flow database of the hull (platform.hydrodynamics is 'potential-flow'; the platform has none: name one with platform.hydrodynamics_file)",
                )
            if self.diffraction != "none":
                raise ParameterError(
                    "platform.diffraction", self.diffraction,
                    "'none' where platform.hydrodynamics is 'potential-flow' (the database's excitation holds the diffraction of the whole hull)",
                )
        if self.drift_table is not None:
            from .drift import DriftTable

            if not isinstance(self.drift_table, DriftTable):
                raise ParameterError("platform.drift_table", self.drift_table, "a tlp_ti.physics.drift.DriftTable or None")
        if self.drift != "none" and self.drift_table is None:
            raise ParameterError(
                "platform.drift_file", None, f"a table of mean drift coefficients (platform.drift is {self.drift!r}; the platform has none: name one with platform.drift_file)"
            )

    @property
    def wind_drag(self) -> float:
        """0.5 Cs A (m^2): the wind force per unit air density and squared relative speed."""
        return 0.5 * self.wind_shape_coefficient * self.wind_area

    def added_mass(self, water_density: float) -> float:
        """Surge added mass (kg): Morison's A = sum (Cm - 1) rho V, or with potential flow the
        database's at its lowest frequency (the one the surge equation carries)."""
        if self.hydrodynamics == "potential-flow":
            from .potential_flow import reference_added_mass

            return reference_added_mass(self.hydrodynamic_database)
        return sum((e.inertia_coefficient - 1.0) * water_density * e.volume for e in self.elements)

    @property
    def displaced_volume(self) -> float:
        return sum(e.volume for e in self.elements)

    @property
    def waterplane_area(self) -> float:
        """Area cut by the still-water plane (m^2): the elements that reach the surface, taken as
        vertical prisms (volume / height), as the preset's column slices are."""
        return sum(e.volume / e.height for e in self.elements if e.height > 0 and abs(e.depth - 0.5 * e.height) <= 1e-9 * e.height)

    @property
    def keel_depth(self) -> float:
        return max(e.bottom_depth for e in self.elements)

    def columns(self) -> tuple:
        """The vertical columns through the surface, as (first element, stop element) index
        ranges: runs of consecutive elements at one x, of one width (area / height) and drag
        coefficient, the first reaching still water and each next one beginning where the one
        before ends (as the platform files' [[column]] tables are sliced)."""
        runs = []
        elements = self.elements
        index = 0
        while index < len(elements):
            first = elements[index]
            if not (first.height > 0 and abs(first.depth - 0.5 * first.height) <= 1e-9 * first.height):
                index += 1
                continue
            width = first.area / first.height
            stop = index + 1
            while stop < len(elements):
                below, above = elements[stop], elements[stop - 1]
                if not (
                    below.height > 0
                    and below.x == first.x
                    and below.drag_coefficient == first.drag_coefficient
                    and abs(below.area / below.height - width) <= 1e-9 * max(width, 1e-300)
                    and abs((below.depth - 0.5 * below.height) - above.bottom_depth) <= 1e-9 * above.bottom_depth
                ):
                    break
                stop += 1
            runs.append((index, stop))
            index = stop
        return tuple(runs)


PACKAGED = Path(__file__).resolve().parent / "platforms"
# Sea water (DNV-RP-C205) and standard gravity, for the balance check only: a case's own
# sea.water_density is what the simulation uses.
BALANCE_DENSITY = 1025.0
GRAVITY = 9.80665
# A platform file is a page of text; anything larger is not one.
MAX_FILE_BYTES = 2**20
MAX_MEMBERS = 10000
DEEPEST_WATER = 11000.0
# Horizontal positions, m from the reference point: far beyond any hull, small enough that every
# derived length, area and volume stays finite.
MAX_EXTENT = 1.0e4

TOP_KEYS = ("name", "description", "platform", "column", "pontoon", "element", "tether")
PLATFORM_KEYS = (
    "mass", "water_depth", "slices_per_column", "check_balance", "balance_tolerance", "diffraction",
    "wind_area", "wind_height", "wind_shape_coefficient", "drift", "drift_file", "splash_zone",
    "hydrodynamics", "hydrodynamics_file",
)
COLUMN_KEYS = ("x", "y", "diameter", "draft", "drag_coefficient", "inertia_coefficient")
PONTOON_KEYS = ("start", "end", "width", "height", "bottom_depth", "drag_coefficient", "added_mass_coefficient", "slices")
ELEMENT_KEYS = ("x", "depth", "volume", "area", "drag_coefficient", "inertia_coefficient", "height")
TETHER_KEYS = ("length", "mass_per_length", "diameter", "tension", "added_mass_coefficient", "drag_coefficient", "group")
GROUP_KEYS = ("count", "column", "x", "y")
# The tether values a platform file sets in a case, by their names there.
TETHER_VALUES = ("length", "mass_per_length", "diameter", "tension", "added_mass_coefficient", "drag_coefficient")


@dataclass(frozen=True)
class TetherGroup:
    """``count`` tethers whose tops sit at (x, y) (m), at column ``column`` (1-based) or at none."""

    count: int
    x: float
    y: float
    column: int | None = None


@dataclass(frozen=True)
class PlatformDefinition:
    """What a platform file defines: the hull (``platform``), the tethers and the design depth."""

    name: str
    description: str
    platform: Platform
    tether: dict
    groups: tuple
    water_depth: float

    @property
    def tether_count(self) -> int:
        return sum(group.count for group in self.groups)

    def case_values(self) -> dict:
        """The dotted values a case takes from this platform: its tethers and water depth."""
        values = {f"tether.{name}": self.tether[name] for name in TETHER_VALUES}
        values["tether.count"] = self.tether_count
        values["sea.water_depth"] = self.water_depth
        return values

    def balance(self, water_density: float = BALANCE_DENSITY) -> float:
        """(buoyancy - weight) / (n T): 1 for a platform whose pretension its displacement carries."""
        net = (water_density * self.platform.displaced_volume - self.platform.mass) * GRAVITY
        return net / (self.tether_count * self.tether["tension"])


def _file_key(file, field: str) -> str:
    return f"platform.file {file}: {field}" if field else "platform.file"


def _path(value) -> Path:
    if isinstance(value, bool) or not isinstance(value, (str, os.PathLike)) or not str(value).strip():
        raise ParameterError("platform.file", value, "the path of a platform TOML file (see tlp-ti list presets for the packaged ones)")
    return Path(os.fspath(value)).expanduser()


def _read(path: Path, shown) -> dict:
    requirement = "the path of a readable platform TOML file"
    try:
        size = path.stat().st_size
        regular = path.is_file()
        data = path.read_bytes() if regular and size <= MAX_FILE_BYTES else b""
    except FileNotFoundError:
        raise ParameterError("platform.file", shown, f"{requirement} (no such file)") from None
    except OSError as error:
        raise ParameterError("platform.file", shown, f"{requirement} ({error.strerror or error})") from None
    except ValueError as error:  # a path with a NUL character
        raise ParameterError("platform.file", shown, f"{requirement} ({error})") from None
    if not regular:
        raise ParameterError("platform.file", shown, f"{requirement} (it is not a file)")
    if size > MAX_FILE_BYTES:
        raise ParameterError("platform.file", shown, f"{requirement} of at most {MAX_FILE_BYTES} bytes (it has {size})")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise ParameterError("platform.file", shown, f"{requirement} in UTF-8 (byte {error.start} is not)") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ParameterError("platform.file", shown, f"valid TOML ({error})") from None
    except (RecursionError, ValueError, MemoryError) as error:
        raise ParameterError("platform.file", shown, f"valid TOML ({type(error).__name__})") from None


class _Reader:
    """Checks the fields of one file, naming each by its place in the file."""

    def __init__(self, file):
        self.file = file

    def key(self, field: str) -> str:
        return _file_key(self.file, field)

    def table(self, value, field: str, known, required=()) -> dict:
        if not isinstance(value, dict):
            raise ParameterError(self.key(field), value, "a table of " + ", ".join(known))
        for name in value:
            if name not in known:
                place = f"{field}.{name}" if field else name
                raise ParameterError(
                    self.key(place), value[name], f"a known key of {field or 'a platform file'}: " + ", ".join(known) + did_you_mean(name, known)
                )
        for name in required:
            if name not in value:
                place = f"{field}.{name}" if field else name
                raise ParameterError(self.key(place), None, "given (it is required)")
        return value

    def tables(self, value, field: str) -> list:
        if value is None:
            return []
        if not isinstance(value, list) or not all(isinstance(item, dict) for item in value):
            raise ParameterError(self.key(field), value, f"an array of tables, [[{field}]]")
        if len(value) > MAX_MEMBERS:
            raise ParameterError(self.key(field), f"{len(value)} tables", f"at most {MAX_MEMBERS} tables")
        return value

    def number(self, table: dict, field: str, name: str, default=None, **bounds) -> float:
        value = table.get(name, default)
        return check_number(self.key(f"{field}.{name}"), value, **bounds)

    def text(self, value, field: str) -> str:
        if not isinstance(value, str) or not value.strip() or len(value) > 500:
            raise ParameterError(self.key(field), value, "a non-empty text of at most 500 characters")
        return value

    def point(self, table: dict, field: str, name: str) -> tuple:
        value = table.get(name)
        if not isinstance(value, list) or len(value) != 2:
            raise ParameterError(self.key(f"{field}.{name}"), value, "[x, y] in m")
        return tuple(
            check_number(self.key(f"{field}.{name}[{i}]"), v, unit="m", ge=-MAX_EXTENT, le=MAX_EXTENT) for i, v in enumerate(value)
        )


def _columns(reader: _Reader, columns: list, slices: int) -> tuple[list, list]:
    elements, placed = [], []
    for index, raw in enumerate(columns):
        field = f"column[{index + 1}]"
        column = reader.table(raw, field, COLUMN_KEYS, required=COLUMN_KEYS)
        x = reader.number(column, field, "x", unit="m", ge=-MAX_EXTENT, le=MAX_EXTENT)
        y = reader.number(column, field, "y", unit="m", ge=-MAX_EXTENT, le=MAX_EXTENT)
        diameter = reader.number(column, field, "diameter", unit="m", gt=0, le=1000)
        draft = reader.number(column, field, "draft", unit="m", gt=0, le=1000)
        cd = reader.number(column, field, "drag_coefficient", ge=0, le=10)
        cm = reader.number(column, field, "inertia_coefficient", ge=1, le=10)
        for other, (ox, oy, od) in enumerate(placed):
            distance = math.hypot(x - ox, y - oy)
            if distance < 0.5 * (diameter + od):
                raise ParameterError(
                    reader.key(f"{field}.x"), x,
                    f"a position whose column does not overlap column[{other + 1}] (centres {distance:g} m apart, "
                    f"at least {0.5 * (diameter + od):g} m needed)",
                )
        placed.append((x, y, diameter))
        # the same arithmetic, operation for operation, as the paper's hull was always built with
        radius = diameter / 2
        height = draft / slices
        for piece in range(slices):
            elements.append(
                MorisonElement(
                    x=x,
                    depth=(piece + 0.5) * height,
                    volume=math.pi * radius**2 * height,
                    area=diameter * height,
                    drag_coefficient=cd,
                    inertia_coefficient=cm,
                    height=height,
                )
            )
    return elements, placed


def _pontoons(reader: _Reader, pontoons: list) -> list:
    elements = []
    for index, raw in enumerate(pontoons):
        field = f"pontoon[{index + 1}]"
        pontoon = reader.table(raw, field, PONTOON_KEYS, required=[k for k in PONTOON_KEYS if k != "slices"])
        start = reader.point(pontoon, field, "start")
        end = reader.point(pontoon, field, "end")
        width = reader.number(pontoon, field, "width", unit="m", gt=0, le=1000)
        height = reader.number(pontoon, field, "height", unit="m", gt=0, le=1000)
        bottom = reader.number(pontoon, field, "bottom_depth", unit="m", ge=height, le=2000)
        cd = reader.number(pontoon, field, "drag_coefficient", ge=0, le=10)
        ca = reader.number(pontoon, field, "added_mass_coefficient", ge=0, le=10)
        slices = check_integer(reader.key(f"{field}.slices"), pontoon.get("slices", 1), ge=1, le=1000)
        dx, dy = end[0] - start[0], end[1] - start[1]
        length = math.hypot(dx, dy)
        if not length > 0:
            raise ParameterError(reader.key(f"{field}.end"), list(end), f"a point other than start {list(start)} (a pontoon of length > 0)")
        sine = abs(dy) / length
        piece = length / slices
        for k in range(slices):
            fraction = (k + 0.5) / slices
            elements.append(
                MorisonElement(
                    x=start[0] + fraction * dx,
                    depth=bottom - height / 2,
                    volume=width * height * piece,
                    area=height * piece * sine,
                    drag_coefficient=cd * sine**2,
                    inertia_coefficient=1.0 + ca * sine**2,
                    height=height,
                )
            )
    return elements


def _elements(reader: _Reader, raw_elements: list) -> list:
    elements = []
    for index, raw in enumerate(raw_elements):
        field = f"element[{index + 1}]"
        table = reader.table(raw, field, ELEMENT_KEYS, required=[k for k in ELEMENT_KEYS if k != "height"])
        values = {name: table.get(name, 0.0) for name in ELEMENT_KEYS}
        for name, value in values.items():
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(reader.key(f"{field}.{name}"), value, "a number")
        elements.append(MorisonElement(**values).validate(reader.key(field)))
    return elements


def _groups(reader: _Reader, raw_groups, placed: list) -> tuple:
    raw_groups = reader.tables(raw_groups, "tether.group")
    if not raw_groups:
        raise ParameterError(reader.key("tether.group"), None, "at least one [[tether.group]] (count, and column or x and y)")
    groups = []
    for index, raw in enumerate(raw_groups):
        field = f"tether.group[{index + 1}]"
        group = reader.table(raw, field, GROUP_KEYS, required=("count",))
        count = check_integer(reader.key(f"{field}.count"), group["count"], ge=1, le=10000)
        if "column" in group:
            if "x" in group or "y" in group:
                raise ParameterError(reader.key(f"{field}.x"), group.get("x", group.get("y")), "left out where column is given")
            column = check_integer(reader.key(f"{field}.column"), group["column"], ge=1, le=max(1, len(placed)))
            if not placed:
                raise ParameterError(reader.key(f"{field}.column"), column, "left out: the file has no [[column]] (give x and y)")
            x, y, _ = placed[column - 1]
            groups.append(TetherGroup(count=count, x=x, y=y, column=column))
        else:
            for name in ("x", "y"):
                if name not in group:
                    raise ParameterError(reader.key(f"{field}.{name}"), None, "given, or column")
            x = reader.number(group, field, "x", unit="m", ge=-MAX_EXTENT, le=MAX_EXTENT)
            y = reader.number(group, field, "y", unit="m", ge=-MAX_EXTENT, le=MAX_EXTENT)
            groups.append(TetherGroup(count=count, x=x, y=y))
    total = sum(g.count for g in groups)
    if total > 10000:
        raise ParameterError(reader.key("tether.group"), total, "at most 10000 tethers in all")
    return tuple(groups)


def parse_platform(
    document: dict, file="<platform>", slices_per_column=None, preset: str | None = None, source: str | None = None
) -> PlatformDefinition:
    """A :class:`PlatformDefinition` from a parsed platform file (see the module's description).
    ``file`` names it in errors; ``source`` is the path kept in ``Platform.file`` (default ``file``),
    None with ``preset``, whose name says where it comes from."""
    reader = _Reader(file)
    document = reader.table(document, "", TOP_KEYS, required=("name", "description", "platform", "tether"))
    name = reader.text(document["name"], "name")
    description = reader.text(document["description"], "description")
    section = reader.table(document["platform"], "platform", PLATFORM_KEYS, required=("mass", "water_depth"))
    mass = reader.number(section, "platform", "mass", unit="kg", gt=0)
    water_depth = reader.number(section, "platform", "water_depth", unit="m", gt=0, allow_inf=True)
    if math.isfinite(water_depth) and water_depth > DEEPEST_WATER:
        raise ParameterError(
            reader.key("platform.water_depth"), water_depth, f"> 0 and <= {DEEPEST_WATER:g} m, the deepest ocean's depth, or inf (deep water)"
        )
    if slices_per_column is None:
        slices = check_integer(reader.key("platform.slices_per_column"), section.get("slices_per_column", 5), ge=1, le=1000)
    else:
        slices = check_integer("platform.slices_per_column", slices_per_column, ge=1, le=1000)
    check_balance = check_bool(reader.key("platform.check_balance"), section.get("check_balance", True))
    tolerance = reader.number(section, "platform", "balance_tolerance", default=0.05, gt=0, le=1)
    diffraction = check_choice(reader.key("platform.diffraction"), section.get("diffraction", "none"), DIFFRACTION_MODELS)
    wind = {
        "wind_area": reader.number(section, "platform", "wind_area", default=0.0, unit="m^2", ge=0, le=1e6),
        "wind_height": reader.number(section, "platform", "wind_height", default=10.0, unit="m", ge=WIND_HEIGHTS[0], le=WIND_HEIGHTS[1]),
        "wind_shape_coefficient": reader.number(section, "platform", "wind_shape_coefficient", default=1.0, ge=0, le=5),
    }
    splash_zone = check_choice(reader.key("platform.splash_zone"), section.get("splash_zone", "none"), SPLASH_ZONE_MODELS)
    from .drift import read_drift_table
    from .potential_flow import read_hydrodynamic_database

    drift, drift_table = _model_with_file(
        reader, section, source or file, "drift", DRIFT_MODELS, "drift_file", read_drift_table, "table of mean drift coefficients"
    )
    hydrodynamics, database = _model_with_file(
        reader, section, source or file, "hydrodynamics", HYDRODYNAMICS_MODELS, "hydrodynamics_file", read_hydrodynamic_database,
        "potential-flow database (capytaine NetCDF or WAMIT .1)",
    )

    columns = reader.tables(document.get("column"), "column")
    pontoons = reader.tables(document.get("pontoon"), "pontoon")
    raw_elements = reader.tables(document.get("element"), "element")
    elements, placed = _columns(reader, columns, slices)
    elements += _pontoons(reader, pontoons)
    elements += _elements(reader, raw_elements)
    if not elements:
        raise ParameterError(reader.key("column"), None, "at least one [[column]], [[pontoon]] or [[element]] (the hull)")

    tether_section = reader.table(document["tether"], "tether", TETHER_KEYS, required=TETHER_KEYS)
    tether = {
        "length": reader.number(tether_section, "tether", "length", unit="m", gt=0, le=11000),
        "mass_per_length": reader.number(tether_section, "tether", "mass_per_length", unit="kg/m", gt=0, le=1e5),
        "diameter": reader.number(tether_section, "tether", "diameter", unit="m", gt=0, le=10),
        "tension": reader.number(tether_section, "tether", "tension", unit="N", gt=0),
        "added_mass_coefficient": reader.number(tether_section, "tether", "added_mass_coefficient", ge=0, le=10),
        "drag_coefficient": reader.number(tether_section, "tether", "drag_coefficient", ge=0, le=10),
    }
    groups = _groups(reader, tether_section["group"], placed)

    platform = Platform(
        mass=mass, elements=tuple(elements), preset=preset or name, file=None if preset else (source or str(file)), diffraction=diffraction,
        drift=drift, drift_table=drift_table, splash_zone=splash_zone, hydrodynamics=hydrodynamics, hydrodynamic_database=database, **wind,
    )
    keel = platform.keel_depth
    if not keel < water_depth:
        raise ParameterError(reader.key("platform.water_depth"), water_depth, f"> the hull's keel depth {keel:g} m")
    room = water_depth - keel
    if tether["length"] > room * (1 + 1e-9):
        raise ParameterError(
            reader.key("tether.length"), tether["length"], f"<= water_depth - keel depth = {room:g} m (an anchor below the sea floor)"
        )
    displaced = BALANCE_DENSITY * platform.displaced_volume
    if not mass < displaced:
        raise ParameterError(
            reader.key("platform.mass"), mass,
            f"< the mass of the water the hull displaces, {displaced:.4g} kg (a TLP floats; is the mass or a dimension in the wrong unit?)",
        )
    definition = PlatformDefinition(name, description, platform, tether, groups, water_depth)
    if check_balance:
        balance = definition.balance()
        if abs(balance - 1.0) > tolerance:
            total = definition.tether_count * tether["tension"]
            net = (displaced - mass) * GRAVITY
            raise ParameterError(
                reader.key("tether.tension"), tether["tension"],
                f"such that n T = buoyancy - weight within {tolerance:g}: n T = {total:.4g} N, "
                f"rho g V - M g = {net:.4g} N ({balance:.3f} of n T: is platform.mass, a dimension or the tension in "
                "the wrong unit? platform.check_balance = false skips this check)",
            )
    return definition


def _model_with_file(reader: _Reader, section: dict, platform_file, name: str, choices: tuple, file_name: str, read, what: str):
    """A platform file's model choice ``name`` (its first choice the default) and the file
    ``file_name`` it reads (``read(path, key=...)``), relative to the platform file's folder. A
    file that is not there where the model is the default leaves the platform without one: a
    preset's file copied elsewhere to be edited still loads, and asking for the model then says
    that the platform has none."""
    default = choices[0]
    model = check_choice(reader.key(f"platform.{name}"), section.get(name, default), choices)
    key = reader.key(f"platform.{file_name}")
    if file_name not in section:
        if model != default:
            raise ParameterError(key, None, f"given where platform.{name} is {model!r} (the {what})")
        return model, None
    value = section[file_name]
    if isinstance(value, bool) or not isinstance(value, str) or not value.strip():
        raise ParameterError(key, value, f"the path of a {what}, relative to the platform file")
    path = Path(value).expanduser()
    if not path.is_absolute():
        path = Path(os.fspath(platform_file)).parent / path
    if model == default and not path.is_file():
        return model, None
    loaded = read(path, key=key)
    if path.resolve().parent == PACKAGED:
        # packaged files are named as the package ships them, not by this machine's paths
        loaded = dataclasses.replace(loaded, source=f"{path.name} (packaged with tlp_ti)")
    return model, loaded


def _slices(slices_per_column):
    if slices_per_column is None:
        return None
    return check_integer("platform.slices_per_column", slices_per_column, ge=1, le=1000)


def load_platform(file, slices_per_column=None) -> PlatformDefinition:
    """The platform file at ``file`` (a path, relative to the working directory), with every
    column cut into ``slices_per_column`` slices if given (else the file's own number)."""
    slices_per_column = _slices(slices_per_column)
    path = _path(file)
    try:
        stat = path.stat()
        stamp = (str(path.resolve()), stat.st_mtime_ns, stat.st_size)
    except (OSError, ValueError):
        stamp = (str(path), None, None)
    return _load(stamp, str(file), slices_per_column, None)


def preset_definition(name: str, slices_per_column=None) -> PlatformDefinition:
    """The packaged preset ``name`` (``tlp_ti/physics/platforms/<name>.toml``)."""
    check_choice("platform.preset", name, preset_names())
    path = PACKAGED / f"{name}.toml"
    return _load((str(path), None, None), str(path), _slices(slices_per_column), name)


@functools.lru_cache(maxsize=128)
def _load(stamp, shown, slices_per_column, preset) -> PlatformDefinition:
    # Platforms are frozen, so one parse serves every case built from the same unchanged file.
    path = Path(stamp[0])
    document = _read(path, shown)
    # the absolute path: a case rebuilt later (other slices) finds its file from any folder
    return parse_platform(document, file=shown, slices_per_column=slices_per_column, preset=preset, source=stamp[0])


@functools.cache
def preset_names() -> tuple:
    """The packaged presets, the paper's first."""
    names = sorted(p.stem for p in PACKAGED.glob("*.toml"))
    first = "simiu-carasso-1985"
    return tuple([first] * (first in names) + [n for n in names if n != first])


def _preset_builder(name: str):
    def build(slices_per_column: int = 5) -> Platform:
        return preset_definition(name, slices_per_column).platform

    build.__name__ = build.__qualname__ = name.replace("-", "_")
    build.__doc__ = preset_definition(name).description
    return build


# The presets are the packaged platform files; the paper's comes first.
PRESETS = {name: _preset_builder(name) for name in preset_names()}

# The paper's platform as its file defines it (tlp_ti/physics/platforms/simiu-carasso-1985.toml):
# M = 4.5e7 kg, four 20 m columns of 35 m draft on a 67 m square (docs/model.md says why).
SIMIU_CARASSO_COLUMN_SPACING = 67.0
SIMIU_CARASSO_COLUMN_DIAMETER = 20.0
SIMIU_CARASSO_DRAFT = 35.0


def simiu_carasso_1985(slices_per_column: int = 5) -> Platform:
    """The documented assumption of the paper's platform (docs/model.md), from its platform file."""
    return preset_definition("simiu-carasso-1985", slices_per_column).platform


def platform_preset(name: str, **options) -> Platform:
    check_choice("platform.preset", name, tuple(PRESETS))
    return PRESETS[name](**options)
