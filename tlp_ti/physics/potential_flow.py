"""A platform's linear surge hydrodynamics from a potential-flow (BEM) database.

A :class:`HydrodynamicDatabase` holds, at increasing angular frequencies ``omega`` (rad/s), the surge
added mass ``A(w)`` (kg), the radiation damping ``B(w)`` (N s/m) and the surge excitation force
``X(w)`` per metre of wave amplitude (N/m, complex), of one hull in one water depth, for waves
travelling in +x. The conventions are those of :mod:`tlp_ti.physics.diffraction` and capytaine:
``exp(-i w t)``, ``F(t) = Re(a X exp(-i w t))`` with the incident crest at x = 0 at t = 0.

Where the tables come from (:func:`read_hydrodynamic_database`):

- capytaine's NetCDF (``capytaine.io.xarray.export_dataset`` or ``separate_complex_values`` then
  ``to_netcdf``): the ``complex`` dimension (``re``, ``im``) joined, the surge-surge terms, the
  wave direction 0, the frequency axis whichever of omega, freq, period it was given as, in
  increasing omega whatever order the file holds;
- tlp_ti's own stored layout (``studies/bem_issc.py``: a ``period`` axis, ``added_mass``,
  ``radiation_damping``, ``excitation_amplitude`` and ``excitation_phase``);
- WAMIT's ``.1`` (added mass and damping) and ``.3`` (excitation) files, given as a pair (the
  ``.1`` path; the ``.3`` beside it): WAMIT's non-dimensional values made dimensional with the
  density, gravity and length scale ``ULEN`` (surge-surge: ``A = Abar rho L^3``, ``B = Bbar rho w
  L^3``, ``X = Xbar rho g L^2``) and its ``exp(+i w t)`` phases turned into ``exp(-i w t)`` ones
  (the complex conjugate); the zero- and infinite-period rows (PER = -1 and 0) are kept apart
  (:attr:`HydrodynamicDatabase.limits`).

The frequency response of the surge oscillator with the hull's mass ``M``, the tethers' stiffness
``K`` (``n T / L`` for straight tethers) and a linear damping ``b`` besides the radiation's,

    [ -w^2 (M + A(w)) - i w (B(w) + b) + K ] Y = a X(w),

is :meth:`HydrodynamicDatabase.response_amplitude_operator` (``Y / a``, m/m).

Which radiation model a surge time-domain simulation needs: in a regular wave the motion is at
one frequency, so the added mass and damping at that frequency are exact (no memory is needed).
In a random sea they are not: the radiation force is a convolution of the velocity with the
retardation function ``K(t) = (2/pi) int B(w) cos(w t) dw`` (Cummins' equation, with the
infinite-frequency added mass). :meth:`HydrodynamicDatabase.retardation` gives ``K(t)`` from the
table and :meth:`HydrodynamicDatabase.infinite_frequency_added_mass` ``A(inf)`` by Ogilvie's
relation, so the size of the memory effect can be judged for a hull: for a TLP in surge the
damping ratio the radiation gives at the surge resonance (periods of 60-150 s, where ``B`` is
nearly zero) is tiny, while the added mass across the wave band changes by tens of per cent
(:meth:`HydrodynamicDatabase.surge_resonance_damping_ratio`).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ParameterError

# numpy 2 renamed trapz
_trapezoid = getattr(np, "trapezoid", None) or np.trapz

KEY = "platform.hydrodynamics_file"
REQUIREMENT = (
    "a potential-flow database of the hull's surge added mass, radiation damping and excitation (capytaine's NetCDF, "
    "tlp_ti's stored NetCDF layout, or WAMIT .1 with its .3 beside it) at two or more increasing, positive, finite "
    "frequencies"
)


@dataclass(frozen=True)
class HydrodynamicDatabase:
    """Surge hydrodynamics of one hull at increasing angular frequencies (see the module's text).
    ``limits``: ``{"zero": (A, B), "infinite": (A, B)}`` where the source gave them."""

    omega: tuple
    added_mass: tuple
    radiation_damping: tuple
    excitation: tuple  # complex, N per m of wave amplitude
    water_depth: float = math.inf
    water_density: float = 1025.0
    source: str = ""
    limits: dict = field(default_factory=dict, compare=False)
    key: str = field(default=KEY, compare=False, repr=False)

    def __post_init__(self):
        omega = np.asarray(self.omega, dtype=float)
        columns = {
            "added_mass": np.asarray(self.added_mass, dtype=float),
            "radiation_damping": np.asarray(self.radiation_damping, dtype=float),
            "excitation": np.asarray(self.excitation, dtype=complex),
        }
        if omega.ndim != 1 or omega.size < 2:
            raise ParameterError(self.key, self.source or omega.size, f"{REQUIREMENT}: it has {omega.size} frequencies")
        for name, column in columns.items():
            if column.shape != omega.shape:
                raise ParameterError(self.key, self.source, f"{REQUIREMENT}: {column.size} values of {name} against {omega.size} frequencies")
            if not np.all(np.isfinite(column)):
                row = int(np.flatnonzero(~np.isfinite(column))[0]) + 1
                raise ParameterError(self.key, self.source, f"{REQUIREMENT}: {name} is not finite at row {row}")
        if not np.all(np.isfinite(omega)) or np.any(omega <= 0) or np.any(np.diff(omega) <= 0):
            raise ParameterError(self.key, self.source, f"{REQUIREMENT}: the frequencies are not increasing, positive and finite")
        if np.any(columns["radiation_damping"] < -1e-9 * np.max(np.abs(columns["radiation_damping"]), initial=0.0)):
            raise ParameterError(self.key, self.source, f"{REQUIREMENT}: a negative radiation damping (a body radiating energy in)")
        set_ = object.__setattr__
        set_(self, "omega", tuple(omega.tolist()))
        set_(self, "added_mass", tuple(columns["added_mass"].tolist()))
        set_(self, "radiation_damping", tuple(columns["radiation_damping"].tolist()))
        set_(self, "excitation", tuple(complex(x) for x in columns["excitation"]))

    @property
    def period(self) -> np.ndarray:
        return 2 * math.pi / np.asarray(self.omega)

    def covers(self, omega) -> bool:
        omega = np.asarray(omega, dtype=float)
        return bool(np.all((omega >= self.omega[0] * (1 - 1e-12)) & (omega <= self.omega[-1] * (1 + 1e-12))))

    def _check_range(self, omega):
        if not self.covers(omega):
            outside = np.asarray(omega, dtype=float).ravel()
            outside = outside[(outside < self.omega[0]) | (outside > self.omega[-1])]
            raise ParameterError(
                self.key,
                self.source,
                f"a database covering the wave frequency: it holds {self.omega[0]:.4g} to {self.omega[-1]:.4g} rad/s "
                f"(periods {2 * math.pi / self.omega[-1]:.3g} to {2 * math.pi / self.omega[0]:.3g} s), asked at "
                f"{float(outside[0]):.4g} rad/s (period {2 * math.pi / float(outside[0]):.3g} s)",
            )

    def coefficients(self, omega):
        """``(A, B, X)`` at ``omega`` (rad/s), linear interpolation of each (X in its real and
        imaginary parts); ParameterError outside the table (no extrapolation)."""
        self._check_range(omega)
        w = np.asarray(self.omega)
        added = np.interp(omega, w, self.added_mass)
        damping = np.interp(omega, w, self.radiation_damping)
        x = np.asarray(self.excitation)
        excitation = np.interp(omega, w, x.real) + 1j * np.interp(omega, w, x.imag)
        return added, damping, excitation

    def response_amplitude_operator(self, omega, mass: float, stiffness: float, damping: float = 0.0):
        """Surge per metre of wave amplitude (complex, m/m) of the hull of structural mass
        ``mass`` (kg) on a spring ``stiffness`` (N/m) with a linear damping ``damping`` (N s/m)
        besides the radiation's."""
        added, radiation, excitation = self.coefficients(omega)
        omega = np.asarray(omega, dtype=float)
        return excitation / (-(omega**2) * (mass + added) - 1j * omega * (radiation + damping) + stiffness)

    def retardation(self, t) -> np.ndarray:
        """The retardation function K(t) = (2/pi) int B(w) cos(w t) dw (N s/m per s) of the
        table's damping, trapezoidal over the table with B taken to zero linearly below its first
        frequency (B ~ w^n, n >= 1, as w -> 0 for surge) and nothing beyond its last."""
        w = np.concatenate([[0.0], self.omega])
        b = np.concatenate([[0.0], self.radiation_damping])
        t = np.atleast_1d(np.asarray(t, dtype=float))
        integrand = b[None, :] * np.cos(np.outer(t, w))
        return 2 / math.pi * _trapezoid(integrand, w, axis=1)

    def infinite_frequency_added_mass(self, memory: float = 200.0, step: float = 0.05) -> float:
        """A(inf) by Ogilvie's relation A(w) = A(inf) - (1/w) int_0^inf K(t) sin(w t) dt, averaged
        over the table's frequencies, K truncated at ``memory`` seconds. With the table's damping
        cut at its last frequency this is an estimate: a source's own infinite-frequency value
        (WAMIT's PER = 0 row) is used where it gave one."""
        if "infinite" in self.limits:
            return float(self.limits["infinite"][0])
        t = np.arange(0.0, memory + step / 2, step)
        kernel = self.retardation(t)
        w = np.asarray(self.omega)
        memory_term = _trapezoid(kernel[None, :] * np.sin(np.outer(w, t)), t, axis=1) / w
        return float(np.mean(np.asarray(self.added_mass) + memory_term))

    def surge_resonance_damping_ratio(self, mass: float, stiffness: float) -> tuple[float, float]:
        """The surge natural frequency ``w_n`` (rad/s) with the added mass at the table's lowest
        frequency, and the damping ratio ``B(w_n) / (2 sqrt(K (M + A)))`` the radiation gives
        there (B taken to zero linearly below the table, as :meth:`retardation` does)."""
        added = self.added_mass[0]
        natural = math.sqrt(stiffness / (mass + added))
        b = float(np.interp(natural, [0.0, *self.omega], [0.0, *self.radiation_damping]))
        return natural, b / (2 * math.sqrt(stiffness * (mass + added)))


def read_hydrodynamic_database(path, key: str = KEY, wamit_length: float = 1.0, water_density: float = 1025.0, gravity: float = 9.80665) -> HydrodynamicDatabase:
    """The surge hydrodynamics in ``path`` (see the module's text for the formats). Errors name
    ``key`` and say what the file must be; nothing is guessed from a file that is not one."""
    path = Path(os.fspath(path)).expanduser()
    if not path.is_file():
        raise ParameterError(key, str(path), f"{REQUIREMENT} (no such file)")
    suffix = path.suffix.lower()
    if suffix == ".1":
        return _read_wamit(path, key, wamit_length, water_density, gravity)
    if suffix in (".3", ".2"):
        raise ParameterError(key, str(path), f"{REQUIREMENT}: name the WAMIT .1 file (added mass and damping); its .3 is read beside it")
    return _read_netcdf(path, key)


def _read_netcdf(path: Path, key: str) -> HydrodynamicDatabase:
    import xarray as xr

    try:
        with xr.open_dataset(path) as opened:
            ds = opened.load()
    except (OSError, ValueError, RuntimeError) as error:
        raise ParameterError(key, str(path), f"{REQUIREMENT} (not readable as NetCDF: {error})") from None
    if "excitation_amplitude" in ds and "period" in ds.dims:
        return _from_stored_layout(ds, path, key)
    if "added_mass" in ds and "radiation_damping" in ds:
        return _from_capytaine(ds, path, key)
    raise ParameterError(key, str(path), f"{REQUIREMENT}: it holds {sorted(ds.data_vars)}")


def _from_stored_layout(ds, path: Path, key: str) -> HydrodynamicDatabase:
    order = np.argsort(ds["omega"].values)
    excitation = ds["excitation_amplitude"].values * np.exp(1j * ds["excitation_phase"].values)
    return HydrodynamicDatabase(
        omega=ds["omega"].values[order],
        added_mass=ds["added_mass"].values[order],
        radiation_damping=ds["radiation_damping"].values[order],
        excitation=excitation[order],
        water_depth=float(ds.attrs.get("water_depth_m", math.inf)),
        water_density=float(ds.attrs.get("water_density_kg_m3", 1025.0)),
        source=f"{path.name} ({ds.attrs.get('source', 'tlp_ti stored layout')})",
        key=key,
    )


def _joined(ds, name):
    variable = ds[name]
    if "complex" in variable.dims:
        labels = [str(v) for v in ds["complex"].values]
        if sorted(labels) != ["im", "re"]:
            raise ValueError(f"{name}'s complex dimension is {labels}, not re and im")
        variable = variable.sel(complex="re") + 1j * variable.sel(complex="im")
    return variable


def _surge(variable, path: Path, key: str, name: str):
    for dim in ("influenced_dof", "radiating_dof"):
        if dim in variable.dims:
            names = [str(v) for v in variable[dim].values]
            if "Surge" not in names:
                raise ParameterError(key, str(path), f"{REQUIREMENT}: its {name} has no Surge in {dim} ({names})")
            variable = variable.sel({dim: "Surge"})
    return variable


def _from_capytaine(ds, path: Path, key: str) -> HydrodynamicDatabase:
    frequency_dim = next((d for d in ("omega", "freq", "period", "wavenumber", "wavelength") if d in ds.dims), None)
    if frequency_dim is None or "omega" not in ds.coords:
        raise ParameterError(key, str(path), f"{REQUIREMENT}: no frequency axis (omega, freq or period)")
    try:
        if "excitation_force" in ds:
            excitation = _joined(ds, "excitation_force")
        elif "diffraction_force" in ds and "Froude_Krylov_force" in ds:
            excitation = _joined(ds, "diffraction_force") + _joined(ds, "Froude_Krylov_force")
        else:
            raise ParameterError(key, str(path), f"{REQUIREMENT}: no excitation_force (nor diffraction_force and Froude_Krylov_force)")
    except ValueError as error:
        raise ParameterError(key, str(path), f"{REQUIREMENT}: {error}") from None
    excitation = _surge(excitation, path, key, "excitation_force")
    if "wave_direction" in excitation.dims:
        directions = excitation["wave_direction"].values
        head = np.flatnonzero(np.isclose(np.mod(directions + math.pi, 2 * math.pi) - math.pi, 0.0, atol=1e-9))
        if head.size == 0:
            raise ParameterError(key, str(path), f"{REQUIREMENT}: no wave direction 0 (waves in +x) among {directions.tolist()}")
        excitation = excitation.isel(wave_direction=int(head[0]))
    added = _surge(ds["added_mass"], path, key, "added_mass")
    damping = _surge(ds["radiation_damping"], path, key, "radiation_damping")
    extra = [d for v in (excitation, added, damping) for d in v.dims if d != frequency_dim]
    if extra:
        raise ParameterError(key, str(path), f"{REQUIREMENT}: one hull in one water depth; it varies along {sorted(set(extra))}")
    omega = np.asarray(ds["omega"].values, dtype=float)
    order = np.argsort(omega)

    def scalar(name, default):
        if name in ds.coords or name in ds:
            values = np.asarray(ds[name].values, dtype=float).ravel()
            if values.size == 1:
                return float(values[0])
        return default

    return HydrodynamicDatabase(
        omega=omega[order],
        added_mass=added.values[order],
        radiation_damping=damping.values[order],
        excitation=excitation.values[order],
        water_depth=scalar("water_depth", math.inf),
        water_density=scalar("rho", 1025.0),
        source=f"{path.name} (capytaine {ds.attrs.get('capytaine_version', '')})".replace(" )", ")"),
        key=key,
    )


def _wamit_rows(path: Path, key: str, columns: int) -> np.ndarray:
    """The numeric rows of a WAMIT output file, at least ``columns`` wide; shorter rows (the .1
    file's zero- and infinite-period rows hold no damping) padded with NaN."""
    try:
        text = path.read_text(errors="strict")
    except (OSError, UnicodeDecodeError) as error:
        raise ParameterError(key, str(path), f"{REQUIREMENT} (not readable: {error})") from None
    rows = []
    for number, line in enumerate(text.splitlines(), start=1):
        parts = line.replace("D", "E").replace("d", "e").split()
        if not parts:
            continue
        try:
            values = [float(p) for p in parts]
        except ValueError:
            raise ParameterError(key, str(path), f"{REQUIREMENT}: line {number} is not numbers: {line.strip()[:60]!r}") from None
        if len(values) < columns - 1:
            raise ParameterError(key, str(path), f"{REQUIREMENT}: line {number} has {len(values)} columns, WAMIT's has {columns}")
        rows.append((values + [math.nan])[:columns])
    if not rows:
        raise ParameterError(key, str(path), f"{REQUIREMENT}: it is empty")
    return np.asarray(rows)


def _read_wamit(path: Path, key: str, length: float, density: float, gravity: float) -> HydrodynamicDatabase:
    """WAMIT .1 (PER I J Abar Bbar) and .3 (PER BETA I |X| phase(deg) Re Im), surge = mode 1."""
    excitation_path = path.with_suffix(".3")
    if not excitation_path.is_file():
        raise ParameterError(key, str(path), f"{REQUIREMENT}: the WAMIT .3 file {excitation_path.name} (the excitation) is not beside it")
    radiation = _wamit_rows(path, key, 5)
    surge = radiation[(radiation[:, 1] == 1) & (radiation[:, 2] == 1)]
    limits = {}
    for period, name in ((-1.0, "zero"), (0.0, "infinite")):
        row = surge[surge[:, 0] == period]
        if row.size:
            limits[name] = (float(row[0, 3]) * density * length**3, 0.0)
    surge = surge[surge[:, 0] > 0]
    if surge.size == 0 or np.any(np.isnan(surge[:, 4])):
        raise ParameterError(key, str(path), f"{REQUIREMENT}: no surge-surge rows (I = J = 1) with added mass and damping at positive periods")
    excitation_rows = _wamit_rows(excitation_path, key, 7)
    excitation_rows = excitation_rows[(np.abs(excitation_rows[:, 1]) < 1e-9) & (excitation_rows[:, 2] == 1) & (excitation_rows[:, 0] > 0)]
    if excitation_rows.size == 0 or np.any(np.isnan(excitation_rows)):
        raise ParameterError(key, str(excitation_path), f"{REQUIREMENT}: no complete surge rows (I = 1) at heading 0 in the .3 file")
    periods = surge[:, 0]
    by_period = {float(p): complex(re, im) for p, re, im in zip(excitation_rows[:, 0], excitation_rows[:, 5], excitation_rows[:, 6])}
    missing = [p for p in periods if float(p) not in by_period]
    if missing:
        raise ParameterError(key, str(excitation_path), f"{REQUIREMENT}: the .3 file has no surge excitation at period {missing[0]:g} s of the .1 file")
    omega = 2 * math.pi / periods
    order = np.argsort(omega)
    # WAMIT's exp(+i w t) amplitudes: the conjugate is the exp(-i w t) one
    excitation = np.conj(np.array([by_period[float(p)] for p in periods])) * density * gravity * length**2
    return HydrodynamicDatabase(
        omega=omega[order],
        added_mass=(surge[:, 3] * density * length**3)[order],
        radiation_damping=(surge[:, 4] * density * omega * length**3)[order],
        excitation=excitation[order],
        water_density=density,
        source=f"{path.name} + {excitation_path.name} (WAMIT, ULEN {length:g} m)",
        limits=limits,
        key=key,
    )


class DatabaseRangeWarning(UserWarning):
    """A random sea holds much of its variance at frequencies a potential-flow database does not
    cover (above its highest frequency the excitation is taken as zero)."""


# Above this share of a random sea's elevation variance beyond the database's highest frequency,
# the sea is run with a DatabaseRangeWarning.
UNCOVERED_VARIANCE_WARNING = 0.05


def reference_added_mass(database: HydrodynamicDatabase) -> float:
    """The added mass the time-domain surge equation carries (kg): the database's at its lowest
    frequency, the one nearest the TLP's surge resonance (periods of 60-150 s), where the slow
    surge from wind and drift responds."""
    return float(database.added_mass[0])


def extended_coefficients(database: HydrodynamicDatabase, omega):
    """``(A, B, X)`` at any positive ``omega``: the table's inside its range; below it the
    reference added mass, no radiation damping and the excitation falling as omega^2 (the
    long-wave limit of inertia and Froude-Krylov forces); above it no excitation (the short waves
    the table does not hold are taken to excite nothing)."""
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    w = np.asarray(database.omega)
    inside = (omega >= w[0]) & (omega <= w[-1])
    below = omega < w[0]
    added = np.full(omega.shape, reference_added_mass(database))
    damping = np.zeros(omega.shape)
    excitation = np.zeros(omega.shape, dtype=complex)
    if np.any(inside):
        added[inside], damping[inside], excitation[inside] = database.coefficients(omega[inside])
    excitation[below] = database.excitation[0] * (omega[below] / w[0]) ** 2
    return added, damping, excitation


def equivalent_excitation(database: HydrodynamicDatabase, omega, mass: float, stiffness: float) -> np.ndarray:
    """The excitation (N per m of wave amplitude, complex) that drives the time-domain surge
    equation -- the structural ``mass`` plus :func:`reference_added_mass`, no radiation damping,
    the tethers' ``stiffness`` -- to the frequency domain's response with the database's ``A(w)``
    and ``B(w)`` at each frequency:

        X_eq = X (K - w^2 (M + A_ref)) / (K - w^2 (M + A(w)) - i w B(w)).

    One surge equation then serves a regular wave and every component of a random sea: the
    linear wave-frequency surge is the frequency domain's exactly (straight tethers), the slow
    surge sees the low-frequency added mass and the radiation's nearly zero damping there. What
    this leaves out is the radiation's frequency dependence for the forces that are not the
    first-order excitation: the hull's drag and the second-order drift respond with A_ref."""
    omega = np.asarray(omega, dtype=float)
    added, damping, excitation = extended_coefficients(database, omega)
    reference = reference_added_mass(database)
    model = stiffness - omega**2 * (mass + reference)
    exact = stiffness - omega**2 * (mass + added) - 1j * omega * damping
    result = excitation * model / exact
    return result if np.ndim(omega) else complex(result[0])


def uncovered_variance(database: HydrodynamicDatabase, omega, amplitude) -> float:
    """The share of a sea's elevation variance (components ``omega``, ``amplitude``) above the
    database's highest frequency."""
    omega, amplitude = np.asarray(omega, dtype=float), np.asarray(amplitude, dtype=float)
    total = float(np.sum(amplitude**2))
    return float(np.sum(amplitude[omega > database.omega[-1]] ** 2)) / total if total > 0 else 0.0


def excitation_series(database: HydrodynamicDatabase, synthesis, n_samples: int, mass: float, stiffness: float):
    """The excitation force of a synthesised random sea and its time derivative on the wave grid
    (two arrays of ``n_samples``): each component through :func:`equivalent_excitation`, the
    platform's reference point x = 0. A DatabaseRangeWarning where more than
    UNCOVERED_VARIANCE_WARNING of the sea's variance lies above the database."""
    import warnings

    share = uncovered_variance(database, synthesis.omega, synthesis.amplitude)
    if share > UNCOVERED_VARIANCE_WARNING:
        warnings.warn(
            f"{database.source or 'the potential-flow database'}: {share:.1%} of the sea's variance lies above its highest "
            f"frequency {database.omega[-1]:.4g} rad/s (period {2 * math.pi / database.omega[-1]:.3g} s), where the excitation "
            "is taken as zero: extend the database to shorter periods",
            DatabaseRangeWarning,
            stacklevel=2,
        )
    excitation = equivalent_excitation(database, synthesis.omega, mass, stiffness)
    # the series runs as exp(+i w t): the component a cos(w t - phi) has the amplitude a e^{i phi}
    # in exp(-i w t), and the force Re(X a e^{i phi} e^{-i w t}) = Re(conj(X) a e^{-i phi} e^{i w t})
    base = np.conj(excitation) * synthesis.amplitude * np.exp(-1j * synthesis.phase)
    return synthesis._series(np.stack([base, 1j * synthesis.omega * base]), n_samples)
