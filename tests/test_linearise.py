"""``fsmrac analyze --run FILE --at T``: the compiled loop linearised about a run's state and weights
(fsmrac_cli/analysis/run_linearisation.py) against loops whose linearisation is known."""

from __future__ import annotations

import json
import math

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from fsmrac_cli.analysis import run_linearisation as rl
from fsmrac_cli.analysis.stability import adaptive_loop, adaptive_loop_analysis
from fsmrac_cli.cli import app
from fsmrac_cli.config import load_scenario
from fsmrac_cli.design.linalg import expm
from fsmrac_cli.running import runner
from fsmrac_cli.storage import write_result

from conftest import CONFIGS

QUIET = ["plant.preset=null", "plant.wing_rock=none", "disturbance={kind: none}", "noise={kind: none}"]
#: the laws study's MRAC + e-mod at its tuned gains on the 20 deg step, seed 7: diverges at 6.5624 s
EMOD = ["controller.gamma=3", "controller.update.sigma_e=0.001", "command.amplitude_deg=20",
        "disturbance.seed=7", "noise.seed=7"]


def _run_file(path, config, overrides):
    scenario = load_scenario(CONFIGS / config, overrides)
    return write_result(runner.simulate(scenario), path / f"{scenario.name}.h5"), scenario


def _pause(scenario, step):
    """The engine paused at plant step ``step`` of ``scenario``: (Pause, state names, plant rows)."""
    prepared = runner.prepare(scenario)
    data = runner.run_data(prepared)
    got = []
    runner.simulate_batch([prepared], data=[data], pause_at=[step], on_pause=got.append)
    lay = data.compiled.layout
    names = rl.state_names(lay, got[0].VSO, prepared.law.basis_labels)
    return got[0], names, [i for i, (_, f, _) in enumerate(lay.states) if f.role == "plant"], prepared


@pytest.fixture(scope="module")
def emod(tmp_path_factory):
    return _run_file(tmp_path_factory.mktemp("emod"), "laws/mrac_emod.yaml", EMOD)


def _zoh(a, b, dt):
    n = a.shape[0]
    block = np.zeros((n + b.shape[1], n + b.shape[1]))
    block[:n, :n], block[:n, n:] = a, b
    phi = expm(block * dt)
    return phi[:n, :n], phi[:n, n:]


def test_mfc_on_the_linear_plant_is_the_discretised_closed_loop(tmp_path):
    """No adaptation, wing rock zero: the loop is linear, and its sample map is the ZOH of plant and
    actuator over dt with uc = -k.x + k_int S, S+ = S + phi dt (controllers/base.py)."""
    path, scenario = _run_file(tmp_path, "laws/mfc.yaml", QUIET + ["duration=1.0", "sample_time=0.0005"])
    report = rl.linearise_run(path, [0.5])
    entry = report["times"][0]
    assert list(entry["state"]) == ["plant p", "plant phi", "actuator u", "actuator du",
                                    "controller LinearNominal angle_sum"]
    law = runner.prepare(scenario).law
    nominal, dt = law.nominal, scenario.sample_time
    w, z = scenario.actuator.omega, scenario.actuator.zeta
    a = np.array([[0, 0, 1, 0], [1, 0, 0, 0], [0, 0, 0, 1], [0, 0, -w * w, -2 * z * w]], dtype=float)
    b = np.array([[0], [0], [0], [w * w]], dtype=float)
    phi, gamma = _zoh(a, b, dt)
    m = np.zeros((5, 5))
    m[:4, :4] = phi - gamma @ nominal.k_plant[None, :]
    m[:4, 4] = gamma[:, 0] * nominal.k_int
    m[4, 1], m[4, 4] = dt, 1.0
    expected = np.log(np.linalg.eigvals(m).astype(complex)) / dt
    got = np.array(entry["eigenvalues_1_s"])
    assert got.size == 5
    assert np.sort_complex(got) == pytest.approx(np.sort_complex(expected), rel=1e-7, abs=1e-6)
    assert entry["spectral_radius"] == pytest.approx(max(abs(np.linalg.eigvals(m))), abs=1e-12)
    assert entry["unstable_modes"] == 0
    # held inputs of the loop: the integral of the (zero) noise, and uad, which no MFC sample sets
    assert entry["exogenous_states"] == ["sensor noise_int", "controller uad"]
    pause, names, plant, _ = _pause(scenario, 5000)
    x, jacobian, _ = rl.sample_jacobian(pause)
    loop = np.flatnonzero(rl.classify(jacobian, plant)["loop"])
    assert jacobian[np.ix_(loop, loop)] == pytest.approx(m, abs=1e-8)


def test_adaptive_law_at_zero_weights_has_the_nominal_loop_of_stability(tmp_path):
    """MRAC at t = 0 (W = 0, the plant off the origin so beta(x) != 0): the block of the plant and
    actuator states is the nominal loop of analysis/stability.py, sampled."""
    scenario = load_scenario(CONFIGS / "laws/mrac.yaml", QUIET + ["duration=0.5", "plant.initial_roll_angle_deg=5"])
    pause, names, plant, prepared = _pause(scenario, 0)
    x, jacobian, _ = rl.sample_jacobian(pause)
    assert not np.any(pause.VS[0][:prepared.law.n_basis])  # W = 0
    rows = [names.index(n) for n in ("plant p", "plant phi", "actuator u", "actuator du")]
    block = jacobian[np.ix_(rows, rows)]
    weights = [i for i, n in enumerate(names) if " W[" in n]
    assert np.abs(jacobian[np.ix_(weights, rows)]).max() > 1e-6  # the weights do see the state
    a, b, c = adaptive_loop(scenario.actuator.omega, scenario.actuator.zeta, scenario.reference.omega,
                            scenario.reference.zeta, prepared.law.r_diag, 0.0, 1.0)
    phi, gamma = _zoh(a[:4, :4], b[:4], scenario.sample_time)
    assert block == pytest.approx(phi - gamma @ c[:, :4], abs=1e-8)
    sampled = np.log(np.linalg.eigvals(block).astype(complex)) / scenario.sample_time
    nominal = adaptive_loop_analysis(scenario)["nominal"]["closed_loop_poles"]
    plant_poles = [p for p in nominal if abs(p + 1.0) > 1e-9]  # w, the adaptive filter, is idle at gain 0
    assert np.sort_complex(sampled) == pytest.approx(np.sort_complex(np.array(plant_poles)), rel=5e-3)


def test_the_jacobian_predicts_a_perturbed_sample_to_first_order(emod):
    """F(x + d) - F(x) = J d + O(|d|^2) on the e-mod run at 6 s (weights grown, the loop unstable)."""
    _, scenario = emod
    pause, names, plant, _ = _pause(scenario, 60000)
    x, jacobian, image = rl.sample_jacobian(pause)
    loop = rl.classify(jacobian, plant)["loop"]
    direction = np.where(loop, np.random.default_rng(3).standard_normal(x.size), 0.0) * np.maximum(1.0, np.abs(x))
    residuals = []
    for size in (1e-3, 5e-4):
        d = size * direction
        X, VS, stop = pause.advance((x + d)[None, :pause.X.shape[1]], (x + d)[None, pause.X.shape[1]:], 1)
        change = (np.concatenate([X[0], VS[0]]) - image)[loop]
        predicted = (jacobian @ d)[loop]  # the loop's rows: outputs (metrics) are no part of it
        residuals.append(np.linalg.norm(change - predicted))
        assert residuals[-1] < 1e-3 * np.linalg.norm(predicted)
    assert 3.0 < residuals[0] / residuals[1] < 5.0  # second order: half the step, a quarter of the error


def test_the_diverging_emod_run_has_an_unstable_oscillation_in_p_and_the_weights(emod):
    path, _ = emod
    report = rl.linearise_run(path, [1.0, 6.0])
    early, late = report["times"]
    assert report["status"] == "diverged" and report["diverged_at_s"] == pytest.approx(6.5624)
    assert report["reproduced"] == {"bit_for_bit": True, "code_hash_matches": True}
    assert early["unstable_modes"] == 0 and early["spectral_radius"] < 1.0
    mode = late["fastest_mode"]
    assert mode["unstable"] and 0.5 < mode["growth_rate_1_s"] < 3.0 and 2.0 < mode["frequency_hz"] < 3.0
    assert late["spectral_radius"] == pytest.approx(abs(mode["eigenvalue"]))
    assert math.exp(mode["growth_rate_1_s"] * 1e-4) == pytest.approx(late["spectral_radius"], abs=1e-12)
    taking_part = [p["state"] for p in mode["participation"][:2]]
    assert "plant p" in taking_part and any(" W[" in s for s in taking_part)
    assert sum(p["share"] for p in mode["participation"]) <= 1.0 + 1e-9
    assert late["exogenous_states"] == ["sensor noise_int"]


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_analyze_at_json_keys(emod):
    path, _ = emod
    result = invoke("analyze", "--run", path, "--at", "2,5", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert set(data) == {"run", "scenario", "controller", "status", "diverged_at_s", "reproduced", "sample_map_s",
                         "unstable_rate_1_s", "times"}
    assert [t["time_s"] for t in data["times"]] == [2.0, 5.0]
    assert set(data["times"][0]) == {"requested_s", "time_s", "loop_states", "exogenous_states", "output_states",
                                     "inert_states", "spectral_radius", "unstable_modes", "fastest_mode",
                                     "eigenvalues_1_s", "state"}
    assert set(data["times"][0]["fastest_mode"]) == {"growth_rate_1_s", "frequency_hz", "unstable", "eigenvalue",
                                                     "participation", "eigenvector"}
    assert len(data["times"][1]["eigenvalues_1_s"][0]) == 2  # complex as [re, im]


def test_bad_input_messages(emod, tmp_path):
    path, _ = emod
    reason = "|aileron| > simulation.max_aileron_deg (or not finite)"
    cases = [
        (["--run", path, "--at", "60"], f"{path}: --at 60: outside the run, which can be linearised from 0 to 49.9999 s "
         "(its duration 50 s less one 0.0001 s sample map). Fix: choose --at between 0 and 49.9999."),
        (["--run", path, "--at=-0.5"], f"{path}: --at -0.5: outside the run, which can be linearised from 0 to 49.9999 s "
         "(its duration 50 s less one 0.0001 s sample map). Fix: choose --at between 0 and 49.9999."),
        (["--run", path, "--at", "6.6"], f"{path}: --at 6.6: the run diverged at 6.5624 s ({reason}); its loop can be "
         "linearised up to 6.5622 s. Fix: choose --at of at most 6.5622."),
        (["--run", CONFIGS / "base.yaml", "--at", "1"], f"{CONFIGS / 'base.yaml'}: --run: not a readable fsmrac run file "
         "(OSError). Fix: pass a .h5 written by 'fsmrac run'."),
        ([], "analyze: missing FILE (a scenario YAML file). Fix: fsmrac analyze configs/challenge.yaml, or linearise "
         "a run with fsmrac analyze --run RUN.h5 --at T."),
        (["--at", "1"], "--at: needs the run to linearise. Fix: fsmrac analyze --run RUN.h5 --at T (RUN.h5 written by "
         "'fsmrac run')."),
        (["--run", path, "--at", "soon"], "--at soon: not a time in seconds. Fix: e.g. --at 2.5 (repeatable, or --at 1,2,3)."),
        (["--run", path, "--at", "1", "--set", "duration=2"], "--set/--unset: change a scenario FILE; --run FILE --at T "
         "linearises the run's own stored scenario. Fix: drop --set, or run the changed scenario with 'fsmrac run' and "
         "analyse that file."),
    ]
    before = sorted(p.name for p in tmp_path.iterdir())
    for args, message in cases:
        result = invoke("analyze", *args)
        assert result.exit_code == 2, (args, result.output)
        assert result.stderr.strip() == f"error: {message}"
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_a_run_file_that_no_longer_reproduces_is_refused(tmp_path):
    path, _ = _run_file(tmp_path, "laws/mrac.yaml", ["duration=0.5", "output.decimate=100"])
    with h5py.File(path, "r+") as f:
        f["signals/roll_angle"][20] += 1e-15
        code_hash = f.attrs["code_hash"][:12]
    result = invoke("analyze", "--run", path, "--at", "0.1")
    assert result.exit_code == 2
    assert result.stderr.strip() == (
        f"error: {path}: --run: running its scenario again does not reproduce the file (signal roll_angle first "
        f"differs at t = 0.2 s; code hash {code_hash} in the file, {code_hash} now). Fix: run the scenario again "
        "with 'fsmrac run' and analyse the new file.")


def test_the_laws_report_holds_the_section_its_generator_writes_from_the_committed_numbers():
    """LAWS.md was edited by hand with the section studies/laws/report.py writes from linearisation.json."""
    from fsmrac_cli.studies.laws.linearisation import section

    from conftest import ROOT

    lines = section(ROOT / "results/laws")
    assert lines[0] == "## Why e-mod and projection diverge: the loop linearised along a run"
    assert "\n".join(lines) in (ROOT / "results/laws/LAWS.md").read_text()
    cases = json.loads((ROOT / "results/laws/linearisation.json").read_text())["cases"]
    assert [c["label"] for c in cases] == ["MRAC + e-mod", "MRAC + projection"]
    assert all(c["reproduced"]["bit_for_bit"] and c["status"] == "diverged" for c in cases)


def test_a_scenario_file_with_run_and_at_adds_the_section_to_its_report(emod, tmp_path):
    path, _ = emod
    result = invoke("analyze", CONFIGS / "laws/mrac_emod.yaml", "--run", path, "--at", "6", "--out", tmp_path / "a",
                    "--json")
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert "lyapunov_bounds" not in report and "adaptive_loop_linearised" in report
    assert [t["time_s"] for t in report["run_linearisation"]["times"]] == [6.0]
    assert report["run_linearisation"]["times"][0]["fastest_mode"]["unstable"]


def test_a_run_without_traces_is_checked_by_its_metrics(tmp_path):
    path, _ = _run_file(tmp_path, "laws/mrac.yaml", ["duration=0.5", "output.traces=none"])
    report = rl.linearise_run(path, [0.25])
    assert report["reproduced"]["bit_for_bit"] and report["times"][0]["time_s"] == 0.25
    with h5py.File(path, "r+") as f:
        f["metrics"].attrs["rms_error_deg"] = np.nextafter(f["metrics"].attrs["rms_error_deg"], np.inf)  # one ulp
    with pytest.raises(rl.LinearisationError, match=r"\(metric rms_error_deg is .* in the file, .* now; code hash"):
        rl.linearise_run(path, [0.25])
