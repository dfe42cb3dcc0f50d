"""tlp_ti: coupled surge dynamics of tension-leg platforms and their tethers, many cases at once.

    import tlp_ti
    tlp_ti.init(arch="cpu")
    cases = [tlp_ti.paper_case(**{"tether.tension": t}) for t in (1e7, 2e7)]
    ds = tlp_ti.simulate(cases, duration=270.0)
    tlp_ti.write_netcdf(ds, "runs.nc")
"""

__version__ = "0.1.0"

import os as _os  # noqa: E402

# Taichi prints a banner when imported and asks the network for its latest version in ti.init;
# neither belongs in a library's output. Users can still switch both on in their environment.
_os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "False")
_os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")

from .case import Case, InitialState, Solver, paper_case  # noqa: E402
from .current import Current  # noqa: E402
from .dataset import VARIABLES, open_results, write_netcdf  # noqa: E402
from .engine import pack, run, simulate  # noqa: E402
from .errors import ParameterError, StabilityError  # noqa: E402
from .motion import PrescribedMotion  # noqa: E402
from .platform import MorisonElement, Platform, platform_preset, simiu_carasso_1985  # noqa: E402
from .runtime import init  # noqa: E402
from .sea import Sea  # noqa: E402
from .tether import Tether  # noqa: E402

__all__ = [
    "Case",
    "Current",
    "InitialState",
    "MorisonElement",
    "ParameterError",
    "Platform",
    "PrescribedMotion",
    "Sea",
    "Solver",
    "StabilityError",
    "Tether",
    "VARIABLES",
    "init",
    "open_results",
    "pack",
    "paper_case",
    "platform_preset",
    "run",
    "simiu_carasso_1985",
    "simulate",
    "write_netcdf",
]
