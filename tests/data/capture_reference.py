"""Capture reference fingerprints of every shipped config. Run once on the code before the engine refactor
(commit 31626c9); the engine must reproduce them (tests/test_engine_reference.py). Do not rerun to "fix" a test."""
import hashlib, json, sys
from pathlib import Path
import numpy as np
from fsmrac_cli.config import load_scenario
from fsmrac_cli.running import simulate

EVERY = 250
out = {}
arrays = {}
for path in sorted(Path("configs").glob("*.yaml")) + sorted(Path("configs/ci").glob("*.yaml")):
    s = load_scenario(path, ["output.plots=false"])
    r = simulate(s)
    key = str(path)
    entry = {"status": r.status, "diverged_at": r.diverged_at, "metrics": r.metrics, "rows": int(r.signals["time"].size),
             "sha256": {n: hashlib.sha256(np.ascontiguousarray(v).tobytes()).hexdigest() for n, v in r.signals.items()}}
    if r.weights is not None:
        entry["sha256"]["weights"] = hashlib.sha256(np.ascontiguousarray(r.weights).tobytes()).hexdigest()
        arrays[key + "::weights"] = r.weights[::EVERY]
    for n, v in r.signals.items():
        arrays[key + "::" + n] = v[::EVERY]
    out[key] = entry
    print(key, r.status, r.diverged_at, r.metrics["rms_error_deg"])
Path("tests/data/reference_traces.json").write_text(json.dumps({"every": EVERY, "runs": out}, indent=1, sort_keys=True))
np.savez_compressed("tests/data/reference_traces.npz", **arrays)
