"""The check made before a run allocates anything: every case's step count within the kernels'
32-bit counters (:func:`tlp_ti.engine.batch.check_steps`), the memory that the outputs, wave
tables and fields will take within the memory available, and every random sea's components on
the frequency grid of the run holding its spectrum's variance (:meth:`Sea.check_frequency_grid`:
within 2 %, Hs within 1 %), and, in single precision, the kernels' clock
(:func:`check_float32`). ``simulate``, the paper study and
campaign runs call :func:`preflight` first, so that a run that cannot finish is refused with the
parameter to change before anything is allocated or written."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

import scipy.fft

from ..errors import ParameterError
from ..physics.sea import RESOLVING_PEAK_PERIODS
from . import layout
from .batch import (
    MEMORY_BUDGET,
    RUN_KEYS,
    cases_per_batch,
    check_steps,
    count_samples,
    field_points,
    padded_points,
    steps_per_sample,
    wave_series,
)
from .launch import LAUNCH_BUFFER_BYTES, REVERSAL_BUFFER_BYTES, WAVE_BUFFER_BYTES, _samples_per_launch

# The Dataset's (case, model, time) variables of a history run: surge, surge velocity, top
# slope, restoring force, Morison force, mechanical energy.
HISTORY_VARIABLES = 6
# Planning rate of the rainflow cycles a fatigue count keeps per row: one per 2 s. Counted at every
# step, the paper's tether closes one per 6.5-9.5 s in a broad-band sea of Hs 12 m, Tp 12 s
# (gamma 1, curved and straight) and one per 13 s in its regular 15 s wave, so this leaves a
# factor of three or more (tests/test_preflight.py).
CYCLE_ALLOWANCE_SECONDS = 2.0


@dataclass(frozen=True)
class RunSize:
    """What a run will take: samples, the most time steps of any case, how many cases run
    together, and the bytes of each part of its peak memory."""

    n_cases: int
    n_models: int
    n_samples: int
    max_steps: int
    cases_per_batch: int
    parts: dict = field(default_factory=dict)  # "results", "batch", "wave synthesis", "fields"

    @property
    def bytes(self) -> int:
        return int(sum(self.parts.values()))


def format_bytes(count: float) -> str:
    for unit, size in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if count >= size:
            return f"{count / size:.1f} {unit}"
    return f"{int(count)} B"


def available_memory() -> int | None:
    """Bytes this process can still allocate: the system's available memory, within the
    container's (cgroup) limit where there is one; None where neither can be read."""
    found = []
    try:
        import psutil

        found.append(int(psutil.virtual_memory().available))
    except Exception:  # noqa: BLE001 - psutil missing or unsupported here: fall back to /proc
        try:
            with open("/proc/meminfo") as handle:
                for line in handle:
                    if line.startswith("MemAvailable:"):
                        found.append(int(line.split()[1]) * 1024)
        except (OSError, ValueError, IndexError):
            pass
    for limit_path, usage_path in (
        ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
        ("/sys/fs/cgroup/memory/memory.limit_in_bytes", "/sys/fs/cgroup/memory/memory.usage_in_bytes"),
    ):
        try:
            with open(limit_path) as limit, open(usage_path) as usage:
                text = limit.read().strip()
                if text != "max" and int(text) < 2**60:
                    found.append(max(0, int(text) - int(usage.read().strip())))
        except (OSError, ValueError):
            pass
    return min(found) if found else None


def run_size(
    cases, models, duration, history_interval, snapshot_times=(), history=True, spectral_interval=1.0,
    memory_budget=MEMORY_BUDGET, fatigue=False,
) -> RunSize:
    """The peak memory of ``simulate`` with these settings, estimated from the sizes alone.

    Counted: the results kept (twice when sub-batches are concatenated), the largest sub-batch's
    engine samples and wave tables, one case's wave synthesis (FFT work arrays over the
    repetition period) and the Taichi fields with their host copies."""
    n_cases, n_models = len(cases), len(models)
    n_samples = count_samples(duration, history_interval)
    random = [case for case in cases if case.sea.is_random]
    # refuses wave grids beyond the kernels' 32-bit indices before any size is computed from them
    tables = max((wave_series(case) * case.sea.grid_points(duration) * 8 for case in random), default=0)
    # complex half spectrum, inverse FFT output and work array over one repetition period
    synthesis = max((3 * wave_series(case) * case.sea.fft_length(duration) * 8 for case in random), default=0)
    n_snapshots = len(snapshot_times)
    longest = max(case.segments for case in cases)
    points = padded_points(longest)
    stride = max(1, int(round(spectral_interval / history_interval)))
    n_decimated = n_samples // stride + 1
    if history:
        # the Dataset's variables (the surge, slope, ... are views of one float64 copy of the
        # engine's samples) and the elevation record
        kept_per_case = (n_models * HISTORY_VARIABLES + 1) * n_samples * 8
        # the engine's samples
        working_per_case = n_models * n_samples * layout.N_OUTPUT * 8
    else:
        kept_per_case = n_models * n_decimated * 2 * 8
        # the sea-surface elevation record the statistics are taken from
        working_per_case = 2 * n_samples * 8
    kept_per_case += n_models * n_snapshots * points * 8
    if fatigue:
        # every counted cycle is kept (range and weight, float64 each): an allowance of one cycle per
        # CYCLE_ALLOWANCE_SECONDS of the run, several times the rate counted in random seas
        kept_per_case += n_models * int(duration / CYCLE_ALLOWANCE_SECONDS + 1) * 16
    batch = min(n_cases, cases_per_batch(cases, models, duration, history_interval, history, spectral_interval, memory_budget))
    n_batches = -(-n_cases // batch)
    rows = batch * n_models
    chunk = _samples_per_launch(rows)
    # the shape at even and odd time levels, v, the mid-step velocities, the current and the wave
    # amplitude at each point, and the snapshots
    fields = rows * field_points(longest) * 8 * (6 + n_snapshots) + min(LAUNCH_BUFFER_BYTES, rows * chunk * layout.N_OUTPUT * 8)
    if random:
        finest = min(case.sea.wave_grid_step for case in random)
        series = max(wave_series(case) for case in random)
        fields += min(WAVE_BUFFER_BYTES, rows * series * 8 * (int(chunk * history_interval / finest) + 3))
    if fatigue:
        steps = max(steps_per_sample(case, history_interval) for case in cases)
        # the turning points of a launch, and as many cycles a count may close (f64 range, f32 weight)
        fields += 5 * max(min(REVERSAL_BUFFER_BYTES, rows * steps * chunk * 8), rows * (steps + 2) * 8) // 2
    parts = {
        "results": n_cases * kept_per_case * (2 if n_batches > 1 else 1),
        # with the sample-slot table and the time coordinate
        "batch": batch * working_per_case + n_samples * 12,
        "wave tables": batch * tables,
        "wave synthesis": synthesis,
        # each field has a host copy while it is loaded or read back
        "fields": 2 * fields,
    }
    max_steps = max((n_samples - 1) * steps_per_sample(case, history_interval) + 1 for case in cases)
    return RunSize(n_cases, n_models, n_samples, max_steps, batch, parts)


def preflight(
    cases,
    models,
    duration,
    history_interval,
    snapshot_times=(),
    history=True,
    spectral_interval=1.0,
    memory_budget=MEMORY_BUDGET,
    fatigue=False,
    available="system",
    keys=None,
    label="the run",
    precision=None,
) -> RunSize:
    """Refuse, with a ``ParameterError`` naming the parameter to change and the limit, a run
    whose step counts overflow the kernels' 32-bit counters or whose memory (:func:`run_size`)
    exceeds ``available`` bytes (default: :func:`available_memory`; None: not checked).

    ``keys`` names the run settings as the caller's user knows them
    (``{"duration": "output.duration"}``; None for a setting the user cannot change), ``label``
    names the run in messages. Arguments are validated ones (see ``simulate``). ``precision``:
    "float64" or "float32" (None: the precision of ``tlp_ti.init`` in this process, float64
    before it); a float32 run goes through :func:`check_float32`."""
    keys = {**RUN_KEYS, **(keys or {})}
    check_steps(cases, duration, history_interval, keys=keys, label=label)
    if precision is None:
        from .runtime import active_precision

        precision = active_precision()
    if precision == "float32":
        check_float32(cases, duration, history_interval, keys=keys, label=label, models=models)
    if fatigue and any(case.tether.tension_model == "setdown" for case in cases):
        raise ParameterError(
            "tether.tension_model",
            "setdown",
            "'constant' when fatigue cycles are counted (the counts take the force per tether as the constant tension times the slope)",
        )
    size = run_size(cases, models, duration, history_interval, snapshot_times, history, spectral_interval, memory_budget, fatigue)
    if available == "system":
        available = available_memory()
    if available is not None and size.bytes > available:
        statistics = None
        if history and keys.get("statistics"):
            statistics = run_size(cases, models, duration, history_interval, snapshot_times, False, spectral_interval, memory_budget, fatigue)
        raise _memory_error(size, available, cases, duration, history_interval, history, keys, label, statistics)
    # after the memory check: a grid that fits in memory has components that do
    check_frequency_grids(cases, duration)
    return size


# Single precision -------------------------------------------------------------------------------
# The kernels compute a time level's clock as t = level * dt in the solver's precision. In float32
# t carries a rounding error of up to half an ulp, 2^-24 t, which grows with the run. Everything
# the kernels evaluate at t takes it: the regular wave's phase k Y - w t (|w t| of thousands of
# radians after an hour), a random sea's position in its wave table, a prescribed motion. The
# error of the forcing is the frequency times that time error; where it exceeds what float32
# keeps elsewhere (the paper's findings within 3e-6 of float64 over 270 s) the run is warned
# about, and where the clock no longer resolves the time step (t + dt rounds to t, or far off dt)
# it is refused. Measured on the paper's case (tests/test_float32.py): the last 30 s of float32
# differ from float64 by 1.5e-5, 6.1e-5 and 2.4e-4 of their largest value after 5 min, 1 h and
# 3 h, where this phase error is 6e-6, 5e-5 and 2e-4 rad.

# Largest phase error of the forcing (rad) a float32 run is let through without a warning.
FLOAT32_PHASE_WARNING = 1e-4
# Largest clock rounding, as a fraction of the time step, of a float32 run: beyond it t + dt
# lands more than an eighth of a step off (the run is past 2^21 steps).
FLOAT32_STEP_LIMIT = 1.0 / 8.0
# A prescribed motion's velocity is a difference of positions at two rounded times, off by the
# clock's rounding over the time step: measured on the paper's frequency study (tests/test_float32.py),
# float32's amplification is 0.2 of that ratio off float64's (1.3e-5 at 100 s, 1.2e-4 at 800 s of
# 0.05 s steps). Beyond this ratio the error passes 1e-4 and the run is warned about.
FLOAT32_PRESCRIBED_WARNING = 5e-4
# The spectrum's variance above the frequency taken as a random sea's fastest.
FLOAT32_VARIANCE_ABOVE = 1e-4


class Float32Warning(UserWarning):
    """A float32 run whose clock rounds its forcing beyond float32's accuracy elsewhere."""


def _fastest_random_frequency(sea) -> float:
    """The angular frequency above which ``sea``'s spectrum holds FLOAT32_VARIANCE_ABOVE of its
    variance (bisection between the peak and the wave grid's Nyquist frequency)."""
    low, high = 2.0 * math.pi / sea.characteristic_period, sea.nyquist_frequency
    if not low < high or sea.variance_above(high) >= FLOAT32_VARIANCE_ABOVE:
        return high
    for _ in range(60):
        middle = 0.5 * (low + high)
        if sea.variance_above(middle) > FLOAT32_VARIANCE_ABOVE:
            low = middle
        else:
            high = middle
    return high


def _fastest_frequency(case, models=("curved", "straight", "prescribed")) -> float:
    frequencies = [0.0]
    sea = case.sea
    if sea.is_random:
        frequencies.append(_fastest_random_frequency(sea))
    elif sea.wave_height > 0:
        frequencies.append(sea.angular_frequency)
    if "prescribed" in models:
        frequencies.append(2.0 * math.pi / case.motion.period)
    return max(frequencies)


def float32_time_error(cases, duration, history_interval, models=("curved", "straight", "prescribed")) -> dict:
    """What float32's clock does to a run: ``time``, the largest rounding of t (s, half an ulp at
    the end of the run); ``frequency``, the fastest angular frequency evaluated at t (rad/s: the
    regular wave's, a random sea's above which its spectrum holds 1e-4 of the variance, a
    prescribed motion's); ``phase``, their product (rad), the forcing's phase error; ``step``, the
    rounding as a fraction of the shortest time step; ``steps``, the most time steps of a case."""
    time_error = float(np.spacing(np.float32(duration))) / 2.0
    shortest = min(history_interval / steps_per_sample(case, history_interval) for case in cases)
    frequency = max(_fastest_frequency(case, models) for case in cases)
    steps = max(int(round(duration / history_interval)) * steps_per_sample(case, history_interval) + 1 for case in cases)
    return {"time": time_error, "frequency": frequency, "phase": frequency * time_error, "step": time_error / shortest, "steps": steps}


def check_float32(cases, duration, history_interval, keys=None, label="the run", models=("curved", "straight", "prescribed")) -> dict:
    """Refuse (``ParameterError`` on ``solver.precision``) a float32 run whose clock no longer
    resolves its time step: rounded by more than FLOAT32_STEP_LIMIT of the shortest step at its
    end (past 2^21 steps; at 2^24 the step counter itself is no longer exact in float32). Warn
    (:class:`Float32Warning`) of one whose forcing's phase error exceeds FLOAT32_PHASE_WARNING
    rad: long runs, fast waves. Returns :func:`float32_time_error`."""
    keys = {**RUN_KEYS, **(keys or {})}
    error = float32_time_error(cases, duration, history_interval, models)
    change = f"; or {keys['duration']} shorter" if keys.get("duration") else ""
    if error["steps"] >= 2**24:
        raise ParameterError(
            "solver.precision",
            "float32",
            f"'float64' for {label}: {error['steps']} time steps, and float32 counts exactly only 2^24 = {2**24}{change}",
        )
    if error["step"] > FLOAT32_STEP_LIMIT:
        longest = duration * FLOAT32_STEP_LIMIT / error["step"]
        raise ParameterError(
            "solver.precision",
            "float32",
            f"'float64' for {label}: float32's clock t = level * dt rounds by up to {error['time']:.2g} s at t = {duration:g} s, "
            f"{error['step']:.2g} of the time step (t + dt no longer lands on the next time level; at most "
            f"{FLOAT32_STEP_LIMIT:g} of it, {keys['duration'] or 'a duration'} <= {longest:.4g} s)",
        )
    if "prescribed" in models and error["step"] > FLOAT32_PRESCRIBED_WARNING:
        warnings.warn(
            f"{label} in float32: its clock rounds by up to {error['time']:.2g} s at t = {duration:g} s, {error['step']:.1e} of the "
            f"time step, and the prescribed motion's velocity, a difference of positions at two rounded times, takes that "
            f"(its amplification and lead off float64's by about a fifth of it); use solver.precision = 'float64' for results "
            f"within rounding of double precision",
            Float32Warning,
            stacklevel=3,
        )
    if error["phase"] > FLOAT32_PHASE_WARNING:
        warnings.warn(
            f"{label} in float32: its clock rounds by up to {error['time']:.2g} s at t = {duration:g} s, which moves the phase "
            f"of its fastest forcing ({error['frequency']:.3g} rad/s) by up to {error['phase']:.1e} rad, beyond the "
            f"{FLOAT32_PHASE_WARNING:g} float32 keeps elsewhere; use solver.precision = 'float64' for results within rounding "
            f"of double precision",
            Float32Warning,
            stacklevel=3,
        )
    return error


def check_frequency_grids(cases, duration):
    """Refuse a random sea whose components on the frequency grid of a ``duration`` second run
    miss its spectrum's variance (see :meth:`tlp_ti.physics.sea.Sea.check_frequency_grid`);
    cases that differ only in their seeds share one check."""
    checked = set()
    for case in cases:
        sea = case.sea
        if not sea.is_random:
            continue
        identity = (sea._spectrum_identity, sea.wave_grid_step, sea.repeat_period)
        if identity not in checked:
            sea.check_frequency_grid(duration)
            checked.add(identity)


def _memory_error(size: RunSize, available: int, cases, duration, history_interval, history, keys, label, statistics=None) -> ParameterError:
    parts = ", ".join(f"{name} {format_bytes(value)}" for name, value in size.parts.items() if value)
    needs = f"{label} needs {format_bytes(size.bytes)} ({parts}) and {format_bytes(available)} is available"
    # results and sub-batch samples shrink in proportion to the samples kept
    scaling = size.parts["results"] + size.parts["batch"]
    fixed = size.bytes - scaling
    if fixed < available:
        scale = scaling / (available - fixed)
        advice = [keys["statistics"]] if statistics is not None and statistics.bytes <= available else []
        if keys.get("duration") and (history or keys.get("history_interval") is None):
            advice.append(f"{keys['duration']} <= {duration / scale:.4g} s")
        fits = int(size.n_cases / scale)
        if size.n_cases > 1 and fits >= 1:
            advice.append(f"at most {fits} of the {size.n_cases} cases per run (campaign chunks)")
        if keys.get("history_interval"):
            text = f">= {history_interval * scale:.3g} s for the {'histories' if history else 'statistics'} to fit: {needs}"
            return ParameterError(keys["history_interval"], history_interval, text + "".join(f"; or {a}" for a in advice))
        if keys.get("duration"):
            return ParameterError(keys["duration"], duration, f"<= {duration / scale:.4g} s to fit: {needs}" + "".join(f"; or {a}" for a in advice[1:]))
    random = [case for case in cases if case.sea.is_random]
    if random and size.parts["wave tables"] + size.parts["wave synthesis"] >= size.parts["fields"]:
        case = max(random, key=lambda c: c.sea.fft_length(duration))
        sea = case.sea
        if size.parts["wave synthesis"] >= size.parts["wave tables"]:
            if sea.repeat_period is not None:
                return ParameterError("sea.repeat_period", sea.repeat_period, f"shorter for the wave synthesis to fit: {needs}")
            if sea.spectrum == "components" and sea.component_repeat_points > sea.grid_points(duration):
                # the components' common period, not the run, sets the synthesis
                return ParameterError(
                    "sea.components",
                    [row[0] for row in sea.components],
                    f"periods that repeat together sooner than after {sea.component_repeat_points * sea.wave_grid_step:g} s "
                    f"(round them, e.g. to 0.1 s) for the wave synthesis to fit: {needs}",
                )
            if sea.fft_length(duration) > scipy.fft.next_fast_len(sea.grid_points(duration), real=True):
                # the grid was lengthened to resolve the spectrum: its peak period sets the synthesis
                return ParameterError(
                    "sea.peak_period",
                    sea.characteristic_period,
                    f"shorter for the wave synthesis (a repetition period of {sea.resolving_points * sea.wave_grid_step:g} s, "
                    f"the {RESOLVING_PEAK_PERIODS} peak periods that resolve the spectrum) to fit: {needs}",
                )
        return ParameterError("sea.wave_grid_step", case.sea.wave_grid_step, f"larger for the wave tables to fit: {needs}")
    return ParameterError("cases", size.n_cases, f"fewer per run (campaign chunks), with fewer snapshots or tether nodes: {needs}")
