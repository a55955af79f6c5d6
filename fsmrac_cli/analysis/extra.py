"""The registry of plug-in analyses, under its documented name: it lives in
:mod:`fsmrac_cli.extra_analyses` (low in the house, where the plug-in loader reaches it)."""

from ..extra_analyses import ANALYSES, run_analyses

__all__ = ["ANALYSES", "run_analyses"]
