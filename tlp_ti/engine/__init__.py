"""How cases are advanced: cases packed into rows of arrays, run on the Taichi kernels or the numpy
reference engine, and handed back as numpy arrays with a status per row.

Owns the array layout (``layout``), the Taichi kernels (``kernels``, the only Taichi code; they
see only fields), packing (``batch``), launches (``launch``), the numpy engine, the collectors of
what each launch keeps (histories or running statistics), the check of step counts and memory
before a run (``preflight``) and ``init`` (``runtime``). Imports
``tlp_ti.physics`` and ``tlp_ti.errors``; knows nothing of xarray.
"""

from .batch import STATUS_DIVERGED, STATUS_OK, PackedBatch, RawResult, cases_per_batch, hull_groups, pack
from .collectors import CycleCounting
from .launch import ENGINES, run
from .runtime import init, settings

__all__ = [
    "CycleCounting",
    "ENGINES",
    "STATUS_DIVERGED",
    "STATUS_OK",
    "PackedBatch",
    "RawResult",
    "cases_per_batch",
    "hull_groups",
    "init",
    "pack",
    "run",
    "settings",
]
