"""Dataset in, Dataset out: what the runs say.

Owns harmonic fits of regular-wave runs (amplification, phase lead, steady state, frequency
response: ``harmonic``), per-case random-sea statistics and statistics over realizations per
parameter combination (``ensemble``), and the scipy-based spectral and extreme-value tools they
use (``statistics``). Imports ``tlp_ti.dataset`` (for the variable registry) and
``tlp_ti.errors``; never runs a simulation.
"""

from . import statistics
from .ensemble import (
    REALIZATION_COORDINATES,
    by_realization,
    ensemble_statistics,
    group_cases,
    parameter_combinations,
    random_sea_statistics,
    surge_to_slope_transfer,
)
from .harmonic import frequency_response, harmonic_fit, harmonic_response, phase_lead, steady_state_summary

__all__ = [
    "REALIZATION_COORDINATES",
    "by_realization",
    "ensemble_statistics",
    "frequency_response",
    "group_cases",
    "harmonic_fit",
    "harmonic_response",
    "parameter_combinations",
    "phase_lead",
    "random_sea_statistics",
    "statistics",
    "steady_state_summary",
    "surge_to_slope_transfer",
]
