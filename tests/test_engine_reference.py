"""Every shipped scenario reproduces the traces of the code before the engine refactor
(fingerprints captured on commit 31626c9 by tests/data/capture_reference.py).

Up to the first 1e-12 rad: the roll angle at every 2500th plant step, every metric
to 1e-9 relative. Diverged runs: the divergence bounds now watch every state
(issue 13), so a run may stop earlier than it did; the traces agree up to there.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from fsmrac_cli.config import load_scenario
from fsmrac_cli.running import simulate

DATA = Path(__file__).parent / "data"
ROOT = Path(__file__).resolve().parents[1]
REFERENCE = json.loads((DATA / "reference_traces.json").read_text())
ARRAYS = np.load(DATA / "reference_traces.npz")
EVERY = REFERENCE["every"]


@pytest.mark.parametrize("path", sorted(REFERENCE["runs"]))
def test_shipped_config_reproduces_its_traces(path):
    ref = REFERENCE["runs"][path]
    result = simulate(load_scenario(ROOT / path, ["output.plots=false"]))
    assert result.status == ref["status"]
    signals = result.signals
    n = signals["time"][::EVERY].size
    ref_time = ARRAYS[f"{path}::time"]
    assert n <= ref_time.size
    np.testing.assert_array_equal(signals["time"][::EVERY], ref_time[:n])
    for name in ("roll_angle", "reference_roll_angle", "measured_roll_angle"):
        np.testing.assert_allclose(signals[name][::EVERY], ARRAYS[f"{path}::{name}"][:n], rtol=0, atol=1e-12, err_msg=name)
    for name in ("roll_rate", "aileron", "aileron_command", "adaptive_input", "wing_rock", "gust"):
        np.testing.assert_allclose(signals[name][::EVERY], ARRAYS[f"{path}::{name}"][:n], rtol=0, atol=1e-10, err_msg=name)
    if ref["status"] == "ok":
        assert result.signals["time"].size == ref["rows"]
        for key, value in ref["metrics"].items():
            if value != value:
                assert result.metrics[key] != result.metrics[key]
            else:
                assert result.metrics[key] == pytest.approx(value, rel=1e-9, abs=1e-15), key
        if f"{path}::weights" in ARRAYS.files:
            np.testing.assert_allclose(result.weights[::EVERY], ARRAYS[f"{path}::weights"], rtol=0, atol=1e-10)
    else:
        assert result.diverged_at <= ref["diverged_at"] + 1e-12
