"""Potential-flow (BEM) databases of a hull's surge hydrodynamics: capytaine's NetCDF, the stored
ISSC TLP layout and WAMIT's .1/.3 files read into one HydrodynamicDatabase, the surge RAO in the
frequency domain, the radiation's memory, and bad databases named."""

import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from tlp_ti.errors import ParameterError
from tlp_ti.physics.potential_flow import HydrodynamicDatabase, read_hydrodynamic_database

DATA = Path(__file__).resolve().parent / "data"
ISSC = DATA / "bem_issc.nc"
CYLINDER = DATA / "capytaine_cylinder.nc"


def test_the_stored_issc_layout_is_read_as_stored():
    db = read_hydrodynamic_database(ISSC)
    with xr.open_dataset(ISSC) as ds:
        order = np.argsort(ds.omega.values)
        assert np.array_equal(db.omega, ds.omega.values[order])
        assert np.array_equal(db.added_mass, ds.added_mass.values[order])
        assert np.array_equal(db.radiation_damping, ds.radiation_damping.values[order])
        x = np.asarray(db.excitation)
        assert np.allclose(np.abs(x), ds.excitation_amplitude.values[order], rtol=1e-15)
        assert np.allclose(np.angle(x), ds.excitation_phase.values[order], atol=1e-15)
    assert np.all(np.diff(db.omega) > 0) and db.water_depth == 450.0 and "capytaine" in db.source


def test_capytaines_layout_joins_the_complex_parts_and_picks_surge_at_heading_zero():
    db = read_hydrodynamic_database(CYLINDER)
    with xr.open_dataset(CYLINDER) as ds:
        surge = dict(influenced_dof="Surge")
        x = ds.excitation_force.sel(wave_direction=0.0, **surge)
        expected = (x.sel(complex="re") + 1j * x.sel(complex="im")).values
        # the reader's own path (excitation_force), and the one a file without it takes
        diffraction = ds.diffraction_force.sel(wave_direction=0.0, **surge)
        froude_krylov = ds.Froude_Krylov_force.sel(wave_direction=0.0, **surge)
        summed = (diffraction + froude_krylov).sel(complex="re").values + 1j * (diffraction + froude_krylov).sel(complex="im").values
        order = np.argsort(ds.omega.values)
        assert np.array_equal(np.asarray(db.excitation), expected[order])
        assert np.allclose(summed, expected, rtol=1e-12)
        assert np.array_equal(db.added_mass, ds.added_mass.sel(radiating_dof="Surge", **surge).values[order])
        heave = ds.added_mass.sel(radiating_dof="Heave", influenced_dof="Heave").values
        assert not np.allclose(heave, db.added_mass)  # surge, not the first dof it finds
    assert db.omega == tuple(sorted(db.omega)) and db.water_depth == 200.0 and db.water_density == 1025.0
    # heading pi/2 excites no surge on an axisymmetric body; heading 0 does
    assert min(abs(x) for x in db.excitation) > 1e5


def test_a_capytaine_file_without_the_summed_excitation_and_in_reverse_order_reads_the_same(tmp_path):
    with xr.open_dataset(CYLINDER) as ds:
        edited = ds.load().drop_vars("excitation_force").isel(omega=slice(None, None, -1))
    path = tmp_path / "reversed.nc"
    edited.to_netcdf(path)
    a, b = read_hydrodynamic_database(CYLINDER), read_hydrodynamic_database(path)
    assert a.omega == b.omega and a.added_mass == b.added_mass
    assert np.allclose(a.excitation, b.excitation, rtol=1e-12, atol=0)


def test_the_capytaine_file_is_what_capytaine_computes(tmp_path):
    pytest.importorskip("capytaine")
    import importlib.util

    spec = importlib.util.spec_from_file_location("capytaine_cylinder", DATA.parent.parent / "studies" / "capytaine_cylinder.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    path = tmp_path / "rerun.nc"
    module.main(["-o", str(path)])
    stored, rerun = read_hydrodynamic_database(CYLINDER), read_hydrodynamic_database(path)
    # capytaine's reruns differ (its finite-depth Green function's fit, threads): by a few 1e-8 at
    # most frequencies, by up to 2.4e-4 at the lowest seen
    assert np.allclose(stored.added_mass, rerun.added_mass, rtol=1e-3)
    assert np.allclose(stored.excitation, rerun.excitation, rtol=1e-3)


def _write_wamit(folder: Path, db: HydrodynamicDatabase, length: float, rho: float = 1025.0, g: float = 9.80665, limits=True) -> Path:
    """WAMIT's files as its manual defines them: .1 rows PER I J Abar Bbar with Abar = A/(rho L^3),
    Bbar = B/(rho w L^3) for surge-surge; .3 rows PER BETA I |Xbar| phase Re Im with Xbar =
    X/(rho g L^2) in WAMIT's exp(+i w t) convention; other modes as noise to be skipped."""
    one, three = [], []
    if limits:
        one += [f"{-1.0:.6e} 1 1 {3.1e7 / (rho * length**3):.9e}", f"{0.0:.6e} 1 1 {2.9e7 / (rho * length**3):.9e}"]
    for w, a, b, x in sorted(zip(db.omega, db.added_mass, db.radiation_damping, db.excitation)):
        period = 2 * math.pi / w
        one.append(f"{period!r} 1 1 {float(a / (rho * length**3))!r} {float(b / (rho * w * length**3))!r}")
        one.append(f"{period!r} 3 3 1.0 2.0")
        xw = np.conj(x) / (rho * g * length**2)
        three.append(f"{period!r} 0.0 1 {float(abs(xw))!r} {math.degrees(float(np.angle(xw)))!r} {float(xw.real)!r} {float(xw.imag)!r}")
        three.append(f"{period!r} 90.0 1 1.0 0.0 1.0 0.0")
        three.append(f"{period!r} 0.0 3 1.0 0.0 1.0 0.0")
    (folder / "hull.1").write_text("\n".join(one) + "\n")
    (folder / "hull.3").write_text("\n".join(three) + "\n")
    return folder / "hull.1"


def test_wamit_files_are_made_dimensional_and_conjugated(tmp_path):
    db = read_hydrodynamic_database(ISSC)
    path = _write_wamit(tmp_path, db, length=10.0)
    read = read_hydrodynamic_database(path, wamit_length=10.0)
    assert np.allclose(read.omega, db.omega, rtol=1e-15)
    assert np.allclose(read.added_mass, db.added_mass, rtol=1e-13)
    assert np.allclose(read.radiation_damping, db.radiation_damping, rtol=1e-13)
    assert np.allclose(read.excitation, db.excitation, rtol=1e-13)
    assert read.limits["zero"][0] == pytest.approx(3.1e7, rel=1e-9) and read.limits["infinite"][0] == pytest.approx(2.9e7, rel=1e-9)
    assert read.infinite_frequency_added_mass() == pytest.approx(2.9e7, rel=1e-9)


def test_the_rao_is_the_oscillator_with_the_tables_coefficients():
    db = read_hydrodynamic_database(ISSC)
    mass, stiffness, extra = 4.05e7, 16 * 8.57e6 / 415.0, 1.0e5
    for w in (db.omega[0], 0.5 * (db.omega[3] + db.omega[4]), db.omega[-1]):
        a, b, x = db.coefficients(w)
        expected = x / (stiffness - w**2 * (mass + a) - 1j * w * (b + extra))
        assert db.response_amplitude_operator(w, mass, stiffness, extra) == pytest.approx(expected, rel=1e-14)
    # above the surge resonance the hull moves against the force: the RAO's phase is the force's + pi
    w = db.omega[10]
    rao, (_, _, x) = db.response_amplitude_operator(w, mass, stiffness), db.coefficients(w)
    assert abs(np.angle(rao / x) - math.pi) < 0.05 or abs(np.angle(rao / x) + math.pi) < 0.05


def test_the_surge_radiation_has_little_memory_at_the_tlps_resonance():
    db = read_hydrodynamic_database(ISSC)
    mass, stiffness = 4.05e7, 16 * 8.57e6 / 415.0
    natural, ratio = db.surge_resonance_damping_ratio(mass, stiffness)
    assert 2 * math.pi / natural > 90.0  # a period far below the table's lowest frequency
    assert 0 <= ratio < 0.01  # (an upper bound: B falls faster than linearly as w -> 0)
    kernel = db.retardation(np.array([0.0, 1.0, 60.0]))
    assert kernel[0] == pytest.approx(2 / math.pi * (getattr(np, "trapezoid", None) or np.trapz)([0.0, *db.radiation_damping], [0.0, *db.omega]), rel=1e-12)
    assert abs(kernel[2]) < 0.05 * kernel[0]  # the memory has faded a minute later
    infinite = db.infinite_frequency_added_mass()
    assert min(db.added_mass) * 0.5 < infinite < max(db.added_mass) * 1.5


def test_coefficients_are_refused_outside_the_table():
    db = read_hydrodynamic_database(ISSC)
    with pytest.raises(ParameterError, match="platform.hydrodynamics_file.*asked at 0.05 rad/s"):
        db.coefficients(0.05)


@pytest.mark.parametrize(
    "change, named",
    [
        (dict(omega=(0.5, 0.4)), "increasing"),
        (dict(omega=(0.5,), added_mass=(1.0,), radiation_damping=(1.0,), excitation=(1.0,)), "1 frequencies"),
        (dict(added_mass=(1.0, math.nan)), "added_mass is not finite at row 2"),
        (dict(radiation_damping=(1.0, -5.0)), "negative radiation damping"),
        (dict(excitation=(1.0,)), "1 values of excitation"),
        (dict(omega=(0.0, 1.0)), "positive"),
    ],
)
def test_bad_tables_are_named(change, named):
    values = dict(omega=(0.4, 0.5), added_mass=(1.0, 2.0), radiation_damping=(1.0, 2.0), excitation=(1.0, 2.0j))
    values.update(change)
    with pytest.raises(ParameterError, match="platform.hydrodynamics_file") as error:
        HydrodynamicDatabase(**values)
    assert named in str(error.value)


def test_files_that_are_not_databases_are_named(tmp_path):
    cases = {
        "missing.nc": ("no such file", None),
        "text.nc": ("not readable as NetCDF", "not a netcdf file\n"),
        "other.nc": ("it holds ['speed']", xr.Dataset({"speed": ("t", [1.0, 2.0])})),
        "hull.1": (".3 file hull.3", "6.0 1 1 0.1 0.2\n"),
        "only.3": ("name the WAMIT .1 file", "6.0 0 1 1 0 1 0\n"),
    }
    for name, (named, content) in cases.items():
        path = tmp_path / name
        if isinstance(content, str):
            path.write_text(content)
        elif content is not None:
            content.to_netcdf(path)
        with pytest.raises(ParameterError, match="platform.hydrodynamics_file") as error:
            read_hydrodynamic_database(path)
        assert named in str(error.value), (name, str(error.value))
    (tmp_path / "bad.1").write_text("6.0 1 1 abc 0.2\n")
    (tmp_path / "bad.3").write_text("6.0 0 1 1 0 1 0\n")
    with pytest.raises(ParameterError, match="line 1 is not numbers"):
        read_hydrodynamic_database(tmp_path / "bad.1")
    (tmp_path / "gap.1").write_text("6.0 1 1 0.1 0.2\n7.0 1 1 0.1 0.2\n")
    (tmp_path / "gap.3").write_text("6.0 0 1 1 0 1 0\n")
    with pytest.raises(ParameterError, match="no surge excitation at period 7"):
        read_hydrodynamic_database(tmp_path / "gap.1")
