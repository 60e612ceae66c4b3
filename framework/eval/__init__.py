"""Evaluation: campaigns (methods x conditions x objects x trials), result store,
statistics and reports (thesis Fig. 5.9, 5.11)."""

from mantra.eval.campaign import CampaignSpec, TrialKey, load_campaign, run_campaign
from mantra.eval.store import ResultStore

__all__ = ["CampaignSpec", "ResultStore", "TrialKey", "load_campaign", "run_campaign"]
