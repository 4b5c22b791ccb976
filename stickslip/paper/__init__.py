"""The paper's reproduction (``stickslip reproduce``): tasks, claims and verdicts, summary, report.

Modules: :mod:`.settings` (spans), :mod:`.tasks` (work in the pool), :mod:`.schedule` (the
queue), :mod:`.claims` (what the paper says, verdicts), :mod:`.summary` (``summary.json``),
:mod:`.report` (``report.md``), :mod:`.run` (:func:`reproduce`).
"""
from .run import reproduce
from .settings import FULL, QUICK, Settings

__all__ = ["FULL", "QUICK", "Settings", "reproduce"]
