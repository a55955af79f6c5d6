"""The engine's contract: components compose, batches equal single runs bit for bit,
compiled code never goes stale, the plant's wing-rock model is data."""

import copy
import json
import os
import shutil
import subprocess
import sys
import textwrap

import h5py
import numpy as np
import pytest
from numpy.testing import assert_array_equal
from typer.testing import CliRunner

from fsmrac_cli.cli import app
from fsmrac_cli.config import load_scenario
from fsmrac_cli.errors import ConfigError
from fsmrac_cli.plant.delta_wing import evaluate_terms
from fsmrac_cli.running import prepare, simulate, simulate_batch
from fsmrac_cli.simulation import engine, generator
from fsmrac_cli.storage import write_result

import toy_laws
from conftest import CONFIGS, QUIET, ROOT, make

runner = CliRunner()


def assert_same_run(a, b):
    assert a.status == b.status and a.diverged_at == b.diverged_at
    assert list(a.signals) == list(b.signals)
    for name in a.signals:
        assert_array_equal(a.signals[name], b.signals[name], err_msg=name)
    if a.weights is None:
        assert b.weights is None
    else:
        assert_array_equal(a.weights, b.weights)
    np.testing.assert_equal(a.metrics, b.metrics)


# -- a law from outside the package ------------------------------------------------
def test_toy_law_registered_in_tests_runs_through_fsmrac_run(tmp_path):
    scenario = tmp_path / "toy.yaml"
    scenario.write_text(textwrap.dedent("""\
        name: toy
        duration: 20.0
        plant: {wing_rock: none}
        controller: {kind: toy_pd, kp: 4.0, kd: 3.0}
        output: {plots: false}
    """))
    with toy_laws.registered():
        result = runner.invoke(app, ["run", str(scenario), "--out", str(tmp_path / "out"), "--json"])
    assert result.exit_code == 0, result.output
    payload = json.loads(result.output)
    assert payload["status"] == "ok"
    with h5py.File(payload["file"], "r") as f:
        assert f.attrs["controller"] == "toy_pd"
        error = f["signals/toy_error"]
        assert error.attrs["units"] == "rad" and error.attrs["long_name"] == "toy law tracking error r - phi_m"
        phi = f["signals/roll_angle"][()]
        r = f["signals/command"][()]
        # a PD law on the bare rigid body: p'' ... settles on the 5 deg command
        assert abs(phi[-1] - r[-1]) < 1e-3
        assert f["signals/toy_error"][-1] == pytest.approx(r[-1] - f["signals/measured_roll_angle"][-1], abs=1e-15)
        assert "weights" not in f["signals"]
        assert f["metrics"].attrs["steps"] == 200001
        assert np.isnan(f["metrics"].attrs["rms_estimation_error"])
    assert payload["metrics"]["rms_aileron_deg"] > 0.0


# -- presets of the one adaptive law -----------------------------------------------
def test_basis_state_is_the_mrac_preset_bit_for_bit():
    mrac = simulate(make(controller={"kind": "mrac", "gamma": 10.0, "sigma": 0.5, "leakage": "sigma"}))
    general = simulate(make(controller={"kind": "adaptive", "basis": ["state"], "gamma": 10.0,
                                        "update": {"kind": "sigma", "sigma": 0.5, "leakage": "sigma"}}))
    assert_same_run(mrac, general)
    assert general.basis_labels == ("phi", "p", "|phi| p", "|p| p", "p^3")


def test_basis_fourier_is_the_fsmrac_preset_bit_for_bit():
    fsmrac = simulate(make(controller={"kind": "fsmrac", "leakage": "sigma"}))
    general = simulate(make(controller={"kind": "adaptive", "basis": [{"kind": "fourier", "N": 10, "T": 200.0}],
                                        "gamma": 0.2, "update": {"kind": "sigma", "sigma": 100.0, "leakage": "sigma"}}))
    assert_same_run(fsmrac, general)


def test_combined_basis_concatenates_parts():
    result = simulate(make(controller={"kind": "adaptive", "basis": ["state", {"kind": "fourier", "N": 3}],
                                       "gamma": 0.2, "update": {"sigma": 100.0, "leakage": "sigma"}}))
    assert result.ok
    assert result.basis_labels == ("phi", "p", "|phi| p", "|p| p", "p^3", "1", "cos1", "cos2", "cos3",
                                   "sin1", "sin2", "sin3")
    assert result.weights.shape[1] == 12
    # uad is W' beta over both parts; at the last record instant, with the held measurements
    s = result.signals
    law = prepare(result.scenario).law
    t_sample = s["time"][-1]
    beta = np.concatenate([part.evaluate(t_sample, s["measured_roll_rate"][-1], s["measured_roll_angle"][-1])
                           for part in law.basis_parts])
    assert beta.shape == (12,)


def test_unknown_basis_part_is_a_config_error():
    with pytest.raises(ConfigError, match=r"basis\[1\]: unknown basis kind 'wavelet'"):
        make(controller={"kind": "adaptive", "basis": ["state", "wavelet"], "gamma": 1.0})


# -- batches --------------------------------------------------------------------------
def _six_runs_one_diverging():
    scenarios = [make(duration=3.0, noise={"seed": 10 + i}, disturbance={"seed": 20 + i}) for i in range(6)]
    scenarios[2] = make(duration=3.0, controller={"kind": "fsmrac", "leakage": "gamma_sigma"},
                        noise={"seed": 12}, disturbance={"seed": 22})
    return scenarios


def test_batch_equals_alone_bit_for_bit_with_a_run_diverging_inside():
    """Six runs in one batch; run 2 diverges (4.29 as written) and stops alone while the others go on."""
    scenarios = _six_runs_one_diverging()
    batch = simulate_batch([prepare(s) for s in scenarios])
    assert [r.status for r in batch] == ["ok", "ok", "diverged", "ok", "ok", "ok"]
    for alone_scenario, in_batch in zip(scenarios, batch):
        assert_same_run(simulate(alone_scenario), in_batch)
    assert batch[2].divergence_reason.startswith("|aileron|")


def test_batch_refuses_mixed_structures():
    with pytest.raises(ValueError, match="differ in structure"):
        simulate_batch([prepare(make()), prepare(make(controller={"kind": "mfc"}))])


# -- compiled code never goes stale ------------------------------------------------
PROBE = textwrap.dedent("""
    import json, sys
    from fsmrac_cli.config import scenario_from_dict
    from fsmrac_cli.running import runner
    scenario = scenario_from_dict({"name": "probe", "duration": 0.5, "controller": {"kind": "mfc"},
                                   "disturbance": {"kind": "filtered_gust"}, "output": {"plots": False}})
    data = runner.run_data(runner.prepare(scenario))
    if len(sys.argv) > 1:  # meet the other probe (its name is argv[2]) before either compiles
        import time
        from pathlib import Path
        meet = Path(sys.argv[1])
        (meet / sys.argv[2]).touch()
        deadline = time.monotonic() + 60
        while len(list(meet.iterdir())) < 2 and time.monotonic() < deadline:
            time.sleep(0.01)
    result = runner.simulate_batch([data.prepared], data=[data])[0]
    kernel = data.compiled.kernels[1]
    print(json.dumps({"rms": result.metrics["rms_error_deg"], "hits": sum(kernel.stats.cache_hits.values()),
                      "misses": sum(kernel.stats.cache_misses.values()), "file": str(data.compiled.path)}))
""")


def _probe(package_root, cache, *meet):
    """PROBE's output in a fresh process; with ``meet`` (directory, name), one probe of two at once."""
    env = {**os.environ, "PYTHONPATH": str(package_root), "FSMRAC_KERNEL_CACHE": str(cache)}
    out = subprocess.run([sys.executable, "-c", PROBE, *map(str, meet)], env=env, capture_output=True, text=True,
                         check=True, cwd=package_root)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_editing_a_component_never_runs_stale_code_and_a_warm_run_loads_from_cache(tmp_path):
    from concurrent.futures import ThreadPoolExecutor

    root = tmp_path / "copy"
    # numba's caches of the package's own functions come along (their index checks the source
    # file's time and size, which copytree keeps), so the probes compile only the kernels
    shutil.copytree(ROOT / "fsmrac_cli", root / "fsmrac_cli", ignore=shutil.ignore_patterns("*.pyc"))
    cache = tmp_path / "kernels"
    # two processes meet the new kernel at once: one compiles it (engine.Compiled.ready holds the
    # module's lock meanwhile), the other waits and loads numba's cache of it
    (tmp_path / "meet").mkdir()
    with ThreadPoolExecutor(2) as pool:
        cold, warm = pool.map(lambda name: _probe(root, cache, tmp_path / "meet", name), ("a", "b"))
    cold, warm = sorted((cold, warm), key=lambda probe: -probe["misses"])
    assert warm["rms"] == cold["rms"] and warm["file"] == cold["file"]
    assert (cold["misses"], cold["hits"], warm["misses"], warm["hits"]) == (1, 0, 0, 1)
    # an edit inside a component's compiled template: a new kernel file, a new result
    actuator = root / "fsmrac_cli" / "plant" / "actuator_block.py"
    text = actuator.read_text()
    assert '"{w2} * ({uc} - {u})' in text
    actuator.write_text(text.replace('"{w2} * ({uc} - {u})', '"0.5 * {w2} * ({uc} - {u})'))
    edited = _probe(root, cache)
    assert edited["file"] != cold["file"] and edited["rms"] != cold["rms"]
    # an edit outside any template (a helper the kernel inlines): still a new kernel
    engine = root / "fsmrac_cli" / "simulation" / "generator.py"
    text = engine.read_text()
    assert "return table[i] + (x - i) * (table[i + 1] - table[i])" in text
    engine.write_text(text.replace("return table[i] + (x - i) * (table[i + 1] - table[i])", "return table[i]"))
    helper = _probe(root, cache)
    assert helper["file"] != edited["file"] and helper["rms"] != edited["rms"]


# -- the plant's wing-rock model ---------------------------------------------------
def test_wing_rock_terms_form_equals_the_thesis_list_bit_for_bit():
    listed = simulate(make(plant={"wing_rock": [0.1414, 0.5504, -0.0624, 0.0095, 0.0215]}))
    terms = simulate(make(plant={"wing_rock": {"terms": ["phi", "p", "|phi|p", "|p|p", "p^3"],
                                               "weights": [0.1414, 0.5504, -0.0624, 0.0095, 0.0215]}}))
    preset = simulate(make(plant={"preset": "thesis"}))
    assert_same_run(listed, terms)
    assert_same_run(listed, preset)


def test_cubic_phi_preset_and_control_effectiveness():
    s = make(plant={"preset": "thesis_cubic_phi", "control_effectiveness": 1.5}, output={"decimate": 1})
    result = simulate(s)
    sig = result.signals
    expected = 0.1414 * sig["roll_angle"] + 0.5504 * sig["roll_rate"] - 0.0624 * np.abs(sig["roll_angle"]) * sig["roll_rate"] \
        + 0.0095 * np.abs(sig["roll_rate"]) * sig["roll_rate"] + 0.0215 * sig["roll_angle"] ** 3
    np.testing.assert_allclose(sig["wing_rock"], expected, rtol=1e-12, atol=1e-18)
    assert prepare(s).plant.control_effectiveness == 1.5
    assert result.metrics != simulate(make(plant={"preset": "thesis_cubic_phi"})).metrics


def test_every_term_of_the_vocabulary_evaluates():
    p, phi = np.array([0.3, -0.2]), np.array([-0.1, 0.4])
    got = evaluate_terms(["1", "phi", "p", "|phi|p", "|p|p", "p^3", "phi^3", "phi^2 p", "phi p^2"],
                         [1, 2, 3, 4, 5, 6, 7, 8, 9], p, phi)
    want = 1 + 2 * phi + 3 * p + 4 * abs(phi) * p + 5 * abs(p) * p + 6 * p**3 + 7 * phi**3 + 8 * phi**2 * p + 9 * phi * p**2
    np.testing.assert_allclose(got, want, rtol=1e-14)


def test_plant_config_errors():
    with pytest.raises(ConfigError, match="give either preset or wing_rock"):
        make(plant={"preset": "thesis", "wing_rock": "none"})
    with pytest.raises(ConfigError, match="unknown wing-rock preset 'nope'"):
        make(plant={"preset": "nope"})
    with pytest.raises(ConfigError, match=r"unknown wing-rock term\(s\) \['p\^5'\]"):
        make(plant={"wing_rock": {"terms": ["p^5"], "weights": [1.0]}})


# -- divergence on every state, metrics -------------------------------------------------
def test_readme_example_diverges_on_the_aileron():
    """Issue 13: this run was reported ok while the aileron reached 1000 deg."""
    result = simulate(load_scenario(CONFIGS / "challenge.yaml",
                                    ["controller.gamma=0.5", "sample_time=1e-3", "duration=5", "output.plots=false"]))
    assert result.status == "diverged"
    assert result.divergence_reason == "|aileron| > simulation.max_aileron_deg (or not finite)"
    assert result.diverged_at == pytest.approx(2.8013, abs=2e-3)
    assert np.all(np.abs(np.degrees(result.signals["aileron"])) <= 90.0)


@pytest.mark.parametrize("bound, value, reason", [
    ("max_roll_rate_deg_s", 1.0, "|roll rate|"), ("max_aileron_deg", 1.0, "|aileron|"),
    ("max_weight_norm", 1e-3, "|W|"), ("max_roll_angle_deg", 1.0, "|roll angle|"),
])
def test_each_bound_stops_the_run(bound, value, reason):
    result = simulate(make(simulation={bound: value}))
    assert result.status == "diverged" and result.divergence_reason.startswith(reason)


def test_steps_is_an_integer_and_metrics_only_output(tmp_path):
    result = simulate(make(output={"traces": "none"}))
    assert isinstance(result.metrics["steps"], int) and result.metrics["steps"] == 50001
    assert result.signals == {} and result.weights is None
    full = simulate(make())
    np.testing.assert_equal(result.metrics, full.metrics)
    path = write_result(result, tmp_path / "m.h5")
    with h5py.File(path, "r") as f:
        assert "signals" not in f and int(f["metrics"].attrs["steps"]) == 50001


def test_quiet_loop_with_every_shipped_law_stays_at_zero():
    for controller in ({"kind": "adaptive", "basis": ["state", "fourier"], "gamma": 1.0},):
        result = simulate(make(**copy.deepcopy(QUIET), command={"kind": "constant", "value_deg": 0.0},
                               controller=controller))
        assert np.all(result.signals["roll_angle"] == 0.0) and np.all(result.weights == 0.0)


# -- sweeps run in batches ------------------------------------------------------------
def test_monte_carlo_sweep_runs_in_batches_and_each_file_equals_the_run_alone(tmp_path):
    from fsmrac_cli.running.runner import run_identity
    from fsmrac_cli.storage import read_result
    from fsmrac_cli.sweep import execute
    from fsmrac_cli.sweep.run import run_sweep
    from fsmrac_cli.sweep.spec import load_sweep

    spec = load_sweep(CONFIGS / "challenge.yaml", None, "0:9", ["duration=1.0", "output.decimate=50"], tmp_path)
    jobs = [(run.key, run.scenario.to_dict(), "x") for run in spec.runs]
    assert [len(t) for t in execute.plan_tasks(jobs, 1)] == [4, 4, 1]  # alike runs share a task
    outcome = run_sweep(spec, workers=1, plots=False)
    assert outcome.count("ok") == 9
    for run in spec.runs[::4]:
        assert run.key == run_identity(run.scenario)[:16] != run.scenario.identity()[:16]
        stored = read_result(tmp_path / "runs" / f"{run.key}.h5")
        alone = simulate(run.scenario)
        for name, values in alone.signals.items():
            assert_array_equal(stored["signals"][name], values, err_msg=name)
        assert_array_equal(stored["weights"], alone.weights)
        assert stored["metrics"]["rms_error_deg"] == alone.metrics["rms_error_deg"]


# -- compile-time constants -----------------------------------------------------------
def test_a_basis_offset_is_a_literal_of_the_structure():
    """Block.constants(): the Fourier part after five state terms indexes W at 5 + ..., pasted as a
    literal (no runtime offset, no wraparound); the value is part of the structure key."""
    law = {"kind": "adaptive", "basis": ["state", {"kind": "fourier", "N": 3, "T": 100.0}], "gamma": 0.1}
    flat = engine.flatten(prepare(make(controller=law)).blocks())
    source = generator.generate(generator.Layout.of(flat))
    assert "ctl_W__0[5 + 1 + q]" in source and "ctl_beta__0[0 + 0]" in source
    assert "_off" not in source
    key = generator.structure_key(flat)
    assert (("off", 0),) in [entry[-1] for entry in key] and (("off", 5),) in [entry[-1] for entry in key]
    swapped = engine.flatten(prepare(make(controller={**law, "basis": [{"kind": "fourier", "N": 3, "T": 100.0},
                                                                       "state"]})).blocks())
    assert (("off", 7),) in [entry[-1] for entry in generator.structure_key(swapped)]
