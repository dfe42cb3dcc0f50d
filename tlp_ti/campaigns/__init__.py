"""Scripted parametric campaigns: a TOML file -> cases (``config``) -> chunks run serially or on
Dask, written with a manifest and resumable (``runner``) -> figures and a markdown summary
(``report``).

Imports everything below it (physics, the simulation, the Dataset adapter, analysis, plots);
nothing but the CLI imports it.
"""

from .config import Campaign, CampaignError, load_campaign, parse_campaign
from .report import make_report
from .runner import RESULTS, campaign_status, merge_chunks, run_campaign, run_chunk

__all__ = [
    "RESULTS",
    "Campaign",
    "CampaignError",
    "campaign_status",
    "load_campaign",
    "make_report",
    "merge_chunks",
    "parse_campaign",
    "run_campaign",
    "run_chunk",
]
