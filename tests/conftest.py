"""Shared helpers: short scenarios built in memory, figure hygiene."""

from __future__ import annotations

import copy
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import pytest  # noqa: E402

import typer.testing  # noqa: E402

from fsmrac_cli.config import merge, scenario_from_dict  # noqa: E402

# typer's CliRunner builds the app's click command tree on every invoke (about 45 ms: it evaluates
# the annotations of every command's parameters; 27 of the fuzz test's 33 s); the tree never changes
# within a test session, so it is built once per app and the runner reuses it
_BUILD_COMMAND = typer.testing._get_command
_BUILT: dict[int, tuple] = {}


def _command_built_once(app):
    entry = _BUILT.get(id(app))
    if entry is None or entry[0] is not app:
        entry = _BUILT[id(app)] = (app, _BUILD_COMMAND(app))
    return entry[1]


typer.testing._get_command = _command_built_once

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"

CHALLENGE = {
    "name": "test",
    "duration": 5.0,
    "plant": {"kind": "delta_wing_roll"},
    "command": {"kind": "step_sequence", "amplitude_deg": 5.0, "period": 50.0},
    "disturbance": {"kind": "filtered_gust", "seed": 1},
    "noise": {"kind": "gaussian", "variance": 1.0e-4, "seed": 2},
    "controller": {"kind": "fsmrac", "leakage": "sigma"},
    "output": {"plots": False},
}

CONTROLLERS = {
    "mfc": {"kind": "mfc"},
    "mrac": {"kind": "mrac"},
    "fsmrac": {"kind": "fsmrac", "leakage": "sigma"},
}

QUIET = {"plant": {"wing_rock": "none"}, "disturbance": {"kind": "none"}, "noise": {"kind": "none"}}


#: test files by their time on empty kernel caches, longest first (measured 2026-12-18, 2 workers,
#: 554 s of test time in all): ``make test`` hands whole files to its workers in this order
#: (``--dist loadfile --no-loadscope-reorder``), so the long ones start early and the short ones
#: fill the end; test_reproduce is one test of about 50 s, so it goes early
LONGEST_FIRST = ("test_laws", "test_new_laws", "test_reproduce", "test_literature", "test_faults", "test_study_laws",
                 "test_gp_mrac", "test_lanes", "test_engine", "test_fuzz", "test_figures", "test_open_loop",
                 "test_plugins", "test_peers", "test_bulk", "test_hardening", "test_sweep", "test_install")


def pytest_collection_modifyitems(items):
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(Path(str(item.fspath)).stem, len(rank)))  # stable: file order kept


def make(**changes):
    """A validated scenario: CHALLENGE with ``changes`` merged in (dotted keys not needed)."""
    return scenario_from_dict(merge(copy.deepcopy(CHALLENGE), changes))


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")
