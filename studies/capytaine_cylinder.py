"""A truncated vertical cylinder's surge hydrodynamics by capytaine, written in capytaine's own
NetCDF layout: the stored example of that format for tests/test_potential_flow.py.

    python studies/capytaine_cylinder.py -o tests/data/capytaine_cylinder.nc   # seconds

capytaine (``pip install ".[bem]"``) is needed only here. The cylinder (radius 8 m, draft 30 m,
in 200 m of water) is meshed coarsely: the file checks how tlp_ti reads capytaine's output, not
the hydrodynamics. Its frequencies are given in decreasing order, as a user may give them, and its
headings are 0 and pi/2, so that the reader has to sort and to pick the right ones; surge and
heave are both solved.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

import numpy as np

OMEGA = (1.2, 0.9, 0.6, 0.45, 0.3)


def solve(omega=OMEGA):
    import capytaine as cpt
    import xarray as xr

    logging.getLogger("capytaine").setLevel(logging.ERROR)
    mesh = cpt.mesh_vertical_cylinder(length=30.0, radius=8.0, center=(0, 0, -15.0), resolution=(3, 16, 8)).immersed_part()
    body = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(), center_of_mass=(0, 0, -15.0)).with_only_dofs(["Surge", "Heave"])
    grid = xr.Dataset(coords={"omega": list(omega), "wave_direction": [0.0, np.pi / 2], "radiating_dof": ["Surge", "Heave"], "water_depth": [200.0], "rho": [1025.0]})
    return cpt.BEMSolver().fill_dataset(grid, body)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("-o", "--output", default=str(Path(__file__).resolve().parent.parent / "tests" / "data" / "capytaine_cylinder.nc"))
    args = parser.parse_args(argv)
    import capytaine as cpt

    dataset = solve()
    for name in ("start_of_computation", "creation_of_dataset"):
        dataset.attrs.pop(name, None)  # the stored file does not change when rerun
    cpt.io.xarray.export_dataset(args.output, dataset, format="netcdf")
    print(f"capytaine_cylinder: wrote {args.output}")


if __name__ == "__main__":
    main()
