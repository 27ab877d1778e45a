"""Verification: a registry of every claim of the paper, each judged from first principles."""

from .registry import REGISTRY, Outcome, claim, load_all, open_claim, run

__all__ = ["REGISTRY", "Outcome", "claim", "load_all", "open_claim", "run"]
