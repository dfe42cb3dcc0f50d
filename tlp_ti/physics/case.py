"""One simulation case: tethers, platform, sea, current, wind, prescribed motion, solver and initial state.

Every parameter may differ from case to case. Parameters have dotted names
(``tether.tension``, ``sea.wave_period``, ``solver.nodes``) used by ``Case.with_values``,
configuration files and ``--set`` overrides.
"""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .current import Current
from ..errors import ParameterError, StabilityError, check_integer, check_number, did_you_mean
from .motion import PrescribedMotion
from .platform import Platform, load_platform, platform_preset, preset_definition, simiu_carasso_1985
from .sea import BreakingError, Sea, SeaStateError
from .tether import Tether
from .wind import Wind, wind_generated_current

MODELS = ("curved", "straight", "prescribed")
MAX_SEGMENTS = 20000


@dataclass(frozen=True)
class Solver:
    """``nodes`` tether segments (``nodes + 1`` grid points, ``nodes - 1`` free interior points),
    or, when ``node_spacing`` (m) is given, as many segments as make the spacing at most that:
    ``ceil(L / node_spacing)``, the rule for batches that mix tether lengths.

    The time step is ``cfl`` times the string's stability limit ``dz / c`` unless ``time_step``
    forces one; either is then reduced so that it divides the output interval exactly.
    """

    nodes: int = 60
    cfl: float = 0.9
    time_step: float | None = None
    node_spacing: float | None = None

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "nodes", check_integer("solver.nodes", self.nodes, ge=4, le=MAX_SEGMENTS))
        if self.node_spacing is not None:
            set_(self, "node_spacing", check_number("solver.node_spacing", self.node_spacing, unit="m", gt=0))
        set_(self, "cfl", check_number("solver.cfl", self.cfl, gt=0, le=1))
        if self.time_step is not None:
            set_(self, "time_step", check_number("solver.time_step", self.time_step, unit="s", gt=0))


@dataclass(frozen=True)
class InitialState:
    """State at t = 0. The tether is straight from the anchor to ``surge`` and at rest unless
    ``tether_displacement`` / ``tether_velocity`` (functions of the height z in metres) are given.
    Ignored by the ``prescribed`` model's platform, whose motion is given."""

    surge: float = 0.0
    surge_velocity: float = 0.0
    tether_displacement: Callable | None = None
    tether_velocity: Callable | None = None

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "surge", check_number("initial.surge", self.surge, unit="m"))
        set_(self, "surge_velocity", check_number("initial.surge_velocity", self.surge_velocity, unit="m/s"))
        for name in ("tether_displacement", "tether_velocity"):
            value = getattr(self, name)
            if value is not None and not callable(value):
                raise ParameterError(f"initial.{name}", value, "a function of the height z (m)")


SECTIONS = ("tether", "platform", "sea", "current", "wind", "motion", "solver", "initial")


@dataclass(frozen=True)
class Case:
    tether: Tether = field(default_factory=Tether)
    platform: Platform = field(default_factory=simiu_carasso_1985)
    sea: Sea = field(default_factory=Sea)
    current: Current = field(default_factory=Current)
    wind: Wind = field(default_factory=Wind)
    motion: PrescribedMotion = field(default_factory=PrescribedMotion)
    solver: Solver = field(default_factory=Solver)
    initial: InitialState = field(default_factory=InitialState)

    def __post_init__(self):
        for name, kind in (
            ("tether", Tether),
            ("platform", Platform),
            ("sea", Sea),
            ("current", Current),
            ("wind", Wind),
            ("motion", PrescribedMotion),
            ("solver", Solver),
            ("initial", InitialState),
        ):
            if not isinstance(getattr(self, name), kind):
                raise ParameterError(name, getattr(self, name), f"a tlp_ti.{kind.__name__}")
        spacing = self.solver.node_spacing
        if spacing is not None and not self.tether.length / spacing <= MAX_SEGMENTS:
            raise ParameterError(
                "solver.node_spacing",
                spacing,
                f">= tether.length / {MAX_SEGMENTS} = {self.tether.length / MAX_SEGMENTS:g} m (at most {MAX_SEGMENTS} segments)",
            )
        keel = self.keel_depth
        if not keel < self.sea.water_depth:
            raise ParameterError(
                "sea.water_depth", self.sea.water_depth, f"> the current's keel depth {keel:g} m"
            )
        if self.platform.keel_depth >= self.sea.water_depth:
            raise ParameterError(
                "sea.water_depth", self.sea.water_depth, f"> the platform's keel depth {self.platform.keel_depth:g} m"
            )
        if self.tether.loaded:
            anchor = self.platform.keel_depth + self.tether.length
            if not self.sea.water_depth >= anchor * (1 - 1e-9):
                raise ParameterError(
                    "sea.water_depth",
                    self.sea.water_depth,
                    f">= the anchor's depth {anchor:g} m (keel depth + tether length) when tether.loading is {self.tether.loading!r}, or inf",
                )
        if self.tether.tension_model == "setdown" and not self.platform.waterplane_area > 0:
            raise ParameterError(
                "tether.tension_model", "setdown", "'constant' for a platform without columns through the surface (no waterplane area)"
            )
        if self.wind.is_gusty and not self.sea.is_random:
            raise ParameterError(
                "wind.spectrum",
                self.wind.spectrum,
                "'none' (a steady wind) with a regular wave: gusts are synthesised on a random sea's wave grid (give sea.spectrum)",
            )
        if self.platform.hydrodynamics == "potential-flow" and not self.sea.is_random:
            # a regular wave's period must lie in the database (a random sea's tails are extended)
            self.platform.hydrodynamic_database.coefficients(self.sea.angular_frequency)
        limit = self.stability_limit
        if self.solver.time_step is not None and self.solver.time_step > limit:
            raise StabilityError(
                "solver.time_step",
                self.solver.time_step,
                f"<= the stability limit {limit:.6g} s (tether node spacing / wave speed)",
            )
        heights = np.linspace(0.0, self.tether.length, self.segments + 1)
        for name in ("tether_displacement", "tether_velocity"):
            function = getattr(self.initial, name)
            if function is not None:
                _check_initial_function(f"initial.{name}", function, heights)

    # Derived quantities -----------------------------------------------------------------
    @property
    def keel_depth(self) -> float:
        """Depth where the current stops: the current's own keel depth, else the platform's."""
        if self.current.keel_depth is not None:
            return self.current.keel_depth
        return self.platform.keel_depth

    def current_speed(self, depth):
        """The current (m/s) at ``depth`` m below still water: the profile, plus the current the
        wind drives where ``current.wind_factor`` asks for it."""
        speed = self.current.speed(depth, self.keel_depth)
        if self.current.wind_factor > 0 and self.wind.speed > 0:
            speed = speed + wind_generated_current(depth, self.wind.speed, self.current.wind_factor, self.current.wind_depth)
        return speed

    @property
    def segments(self) -> int:
        """Tether segments: ``solver.nodes``, or ``ceil(L / solver.node_spacing)``."""
        if self.solver.node_spacing is None:
            return self.solver.nodes
        return max(4, math.ceil(self.tether.length / self.solver.node_spacing * (1 - 1e-12)))

    @property
    def node_spacing(self) -> float:
        return self.tether.length / self.segments

    @property
    def stability_limit(self) -> float:
        """Largest stable time step of the explicit string scheme, dz / c (CFL = 1)."""
        return self.node_spacing / self.tether.wave_speed(self.sea.water_density)

    @property
    def target_time_step(self) -> float:
        if self.solver.time_step is not None:
            return self.solver.time_step
        return self.solver.cfl * self.stability_limit

    @property
    def platform_added_mass(self) -> float:
        return self.platform.added_mass(self.sea.water_density)

    # Changing values by dotted name ------------------------------------------------------
    def with_values(self, values: dict | None = None, **keyword_values) -> "Case":
        """A copy with parameters replaced by dotted name:
        ``case.with_values({"tether.tension": 2e7, "sea.wave_period": 12.0})``.

        ``platform.preset`` (a packaged platform) or ``platform.file`` (a platform TOML file)
        sets the hull and mass and the values the platform was designed with: ``tether.count``,
        ``length``, ``tension``, ``mass_per_length``, ``diameter``, ``added_mass_coefficient``,
        ``drag_coefficient`` and ``sea.water_depth``. Every other value given in the same call
        then overrides those, whatever their order. ``platform.slices_per_column`` alone rebuilds
        the current hull (keeping its mass, ``platform.diffraction`` and its other options). Unknown names raise
        ``ParameterError`` with the known ones.
        """
        try:
            values = dict(values or {})
        except (TypeError, ValueError):
            raise ParameterError("values", values, "a dict of {'section.name': value}") from None
        values.update({key.replace("__", "."): value for key, value in keyword_values.items()})
        definition = _platform_definition(values, self.platform)
        if definition is not None:
            values = {**definition.case_values(), **values}
        by_section: dict[str, dict] = {}
        for key, value in values.items():
            if not isinstance(key, str):
                raise ParameterError(repr(key), value, "a parameter name, a string section.name such as 'sea.peak_period'")
            section, _, name = key.partition(".")
            if section not in SECTIONS or not name:
                raise ParameterError(
                    key, value, "a parameter named section.name with section one of " + ", ".join(SECTIONS) + did_you_mean(key, self.parameter_names())
                )
            by_section.setdefault(section, {})[name] = value
        replaced = {}
        breaking = None
        for section, changes in by_section.items():
            current = getattr(self, section)
            if section == "platform":
                replaced[section] = _replace_platform(current, changes, definition)
                continue
            known = [f.name for f in dataclasses.fields(current)]
            for name in changes:
                if name not in known:
                    raise ParameterError(
                        f"{section}.{name}",
                        changes[name],
                        f"a known parameter of {section}: " + ", ".join(known) + did_you_mean(f"{section}.{name}", [f"{section}.{k}" for k in known]),
                    )
            named = [f"{section}.{name}" for name in changes]
            try:
                replaced[section] = dataclasses.replace(current, **changes)
            except BreakingError as error:
                # the case's own checks (water deeper than the keel) come first
                breaking = error.naming(named)
                try:
                    replaced[section] = dataclasses.replace(current, **{**changes, "breaking": "flag"})
                except SeaStateError:
                    raise breaking from None
            except SeaStateError as error:
                # a limit that the height or the period can meet names the one the user set
                raise error.naming(named) from None
        case = dataclasses.replace(self, **replaced)
        if breaking is not None:
            raise breaking
        return case

    def parameter_names(self) -> list[str]:
        """Every dotted name ``with_values`` knows."""
        names = [f"platform.{name}" for name in PLATFORM_KEYS]
        for section in SECTIONS:
            if section != "platform":
                names += [f"{section}.{f.name}" for f in dataclasses.fields(getattr(self, section))]
        return names


def _check_initial_function(key: str, function, heights: np.ndarray):
    """The initial shape or velocity function, called as a run will call it: with the array of
    the tether's node heights, returning a number or one finite number per node."""
    requirement = f"a function of the height z (m) that takes the array of the {heights.size} node heights and returns a number or {heights.size} finite numbers"
    try:
        values = function(heights)
    except Exception as error:  # noqa: BLE001 - the user's own function: whatever it raises is bad input
        raise ParameterError(key, f"a function that raised {type(error).__name__}: {error}", requirement) from None
    try:
        values = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(key, f"a function that returned {_describe(values)}", requirement) from None
    if values.ndim > 1 or values.size not in (1, heights.size):
        raise ParameterError(key, f"a function that returned {values.size} values of shape {values.shape}", requirement)
    if not np.all(np.isfinite(values)):
        raise ParameterError(key, f"a function that returned {int(np.sum(~np.isfinite(values)))} non-finite values", requirement)


def _describe(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


PLATFORM_KEYS = (
    "preset", "file", "mass", "slices_per_column", "diffraction",
    "wind_area", "wind_height", "wind_shape_coefficient", "drift", "drift_file", "splash_zone",
    "hydrodynamics", "hydrodynamics_file",
)
# What a platform keeps when its hull is rebuilt with other slices.
KEPT_ON_REBUILD = (
    "mass", "diffraction", "wind_area", "wind_height", "wind_shape_coefficient", "drift", "drift_table", "splash_zone",
    "hydrodynamics", "hydrodynamic_database",
)
# The platform values a change names directly (platform.drift_file sets drift_table).
DIRECT_PLATFORM_VALUES = ("mass", "diffraction", "wind_area", "wind_height", "wind_shape_coefficient", "splash_zone", "hydrodynamics")


def _platform_definition(values: dict, platform: Platform):
    """The platform a preset or a file in ``values`` names, with the slices asked for; None if
    neither is given."""
    preset, file = values.get("platform.preset"), values.get("platform.file")
    if "platform.preset" in values and "platform.file" in values:
        raise ParameterError("platform.file", file, "left out where platform.preset is given (one platform at a time)")
    slices = values.get("platform.slices_per_column")
    if "platform.file" in values:
        return load_platform(file, slices)
    if "platform.preset" in values:
        return preset_definition(preset, slices)
    return None


def _replace_platform(platform: Platform, changes: dict, definition=None) -> Platform:
    changes = dict(changes)
    known = PLATFORM_KEYS
    for name in changes:
        if name not in known:
            raise ParameterError(
                f"platform.{name}",
                changes[name],
                "a known parameter of platform: " + ", ".join(known) + did_you_mean(f"platform.{name}", [f"platform.{k}" for k in known]),
            )
    if definition is not None:
        platform = definition.platform
    elif "slices_per_column" in changes:
        slices = changes["slices_per_column"]
        if platform.file is not None:
            rebuilt = load_platform(platform.file, slices).platform
        else:
            rebuilt = platform_preset(platform.preset, slices_per_column=slices)
        platform = dataclasses.replace(rebuilt, **{name: getattr(platform, name) for name in KEPT_ON_REBUILD})
    direct = {name: changes[name] for name in DIRECT_PLATFORM_VALUES if name in changes}
    if "drift_file" in changes:
        from .drift import read_drift_table

        file = changes["drift_file"]
        if isinstance(file, bool) or not isinstance(file, (str, os.PathLike)) or not str(file).strip():
            raise ParameterError("platform.drift_file", file, "the path of a drift-coefficient table (text, WAMIT .8/.9 or NetCDF)")
        direct["drift_table"] = read_drift_table(file, key="platform.drift_file")
    if "drift" in changes:
        direct["drift"] = changes["drift"]
    if "hydrodynamics_file" in changes:
        from .potential_flow import read_hydrodynamic_database

        file = changes["hydrodynamics_file"]
        if isinstance(file, bool) or not isinstance(file, (str, os.PathLike)) or not str(file).strip():
            raise ParameterError("platform.hydrodynamics_file", file, "the path of a potential-flow database (capytaine NetCDF or WAMIT .1)")
        direct["hydrodynamic_database"] = read_hydrodynamic_database(file)
    if direct:
        platform = dataclasses.replace(platform, **direct)
    return platform


def paper_case(**dotted_values) -> Case:
    """The case of Simiu & Carasso (1985): 600 m, 16 tethers, 15 s / 25 m wave, 1.4 -> 0.9 m/s current."""
    case = Case()
    if dotted_values:
        case = case.with_values(**dotted_values)
    return case


def check_models(models) -> tuple[str, ...]:
    if isinstance(models, str):
        models = (models,)
    if not hasattr(models, "__iter__"):
        raise ParameterError("models", models, "a non-empty list of " + ", ".join(MODELS))
    models = tuple(models)
    if not models:
        raise ParameterError("models", models, "a non-empty list of " + ", ".join(MODELS))
    for model in models:
        if model not in MODELS:
            raise ParameterError("models", model, "one of " + ", ".join(MODELS))
    if len(set(models)) != len(models):
        raise ParameterError("models", models, "a list without repeats")
    return models


def check_run_settings(duration, history_interval, snapshot_times):
    duration = check_number("duration", duration, unit="s", gt=0)
    history_interval = check_number("output.history_interval", history_interval, unit="s", gt=0)
    if history_interval > duration:
        raise ParameterError("output.history_interval", history_interval, f"> 0 and <= {duration:g} s (the duration)")
    if snapshot_times is None:
        snapshot_times = ()
    if isinstance(snapshot_times, (str, bytes, dict)) or not hasattr(snapshot_times, "__iter__"):
        raise ParameterError("output.snapshot_times", snapshot_times, "a list of times in s")
    snapshots = []
    for index, value in enumerate(snapshot_times):
        snapshots.append(check_number(f"output.snapshot_times[{index}]", value, unit="s", ge=0, le=duration))
    return duration, history_interval, tuple(snapshots)

