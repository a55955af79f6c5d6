"""Open-loop wing rock: limit cycle, escape and equilibrium against scipy's solve_ivp."""

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from numba import njit
from scipy.integrate import solve_ivp
from typer.testing import CliRunner

from fsmrac_cli.analysis.open_loop import open_loop, open_loop_analysis, origin_linearisation, wing_rock_evaluation
from fsmrac_cli.cli import app
from fsmrac_cli.plant import wing_rock_moment
from fsmrac_cli.plant.delta_wing import THESIS_WING_ROCK

from conftest import CONFIGS, make

def _plant(preset):
    from fsmrac_cli.plant import PLANTS

    scenario = make(plant={"preset": preset})
    return PLANTS.get(scenario.plant.kind).build(scenario.plant)


@njit
def elzebda(p, phi, w):
    """An independent transcription of Elzebda-Nayfeh-Mook (LITERATURE.md section 2), for the
    tests that need a model outside a scenario."""
    return w[0] * phi + w[1] * p + w[2] * abs(phi) * p + w[3] * abs(p) * p + w[4] * phi**3


ELZEBDA = 1e-3 * np.array([-18.59521, 15.162375, -62.45153, 9.54708, 21.45291])


def _reference_cycle(rhs, phi0, t_end):
    """DOP853 at rtol 1e-11 with events on the upward crossings of phi = 0."""
    def crossing(t, x):
        return x[0]
    crossing.direction = 1.0
    sol = solve_ivp(rhs, (0.0, t_end), [phi0, 0.0], method="DOP853", rtol=1e-11, atol=1e-13,
                    events=crossing, dense_output=True)
    times = sol.t_events[0]
    t0, t1 = times[-2], times[-1]
    grid = np.linspace(t0, t1, 200_001)
    x = sol.sol(grid)
    return t1 - t0, np.max(np.abs(x[0])), np.max(np.abs(x[1]))


@pytest.mark.parametrize("preset, amplitude, period", [("elzebda_nayfeh_mook_25", 0.6076, 56.14),
                                                        ("tarn_hsu_25", 0.5979, 56.24)])
def test_literature_limit_cycles_match_an_independent_integration(preset, amplitude, period):
    plant = _plant(preset)
    f, params = wing_rock_evaluation(plant)
    result = open_loop(f, params, 0.1)
    assert result.behaviour == "limit_cycle"
    reference = _reference_cycle(lambda t, x: [x[1], plant.moment(x[1], x[0])], 0.1, result.end_time)
    assert result.period == pytest.approx(reference[0], rel=1e-5)
    assert result.amplitude_roll_angle == pytest.approx(reference[1], rel=1e-5)
    assert result.amplitude_roll_rate == pytest.approx(reference[2], rel=1e-5)
    # LITERATURE.md section 1: "a limit cycle of about 0.6 rad in phi"
    assert result.amplitude_roll_angle == pytest.approx(amplitude, abs=1e-4)
    assert result.period == pytest.approx(period, abs=0.01)


def test_the_preset_is_the_literature_model():
    f, params = wing_rock_evaluation(_plant("elzebda_nayfeh_mook_25"))
    for p, phi in [(0.3, -0.7), (-1.1, 0.4), (0.05, 2.0)]:
        assert f(p, phi, params) == pytest.approx(elzebda(p, phi, ELZEBDA), rel=1e-14)


def test_thesis_model_escapes_in_finite_time_as_solve_ivp_does():
    f, params = wing_rock_evaluation(_plant("thesis"))
    result = open_loop(f, params, 0.1)
    assert result.behaviour == "escape"

    def blowup(t, x):
        return abs(x[1]) - 1000.0
    blowup.terminal = True
    sol = solve_ivp(lambda t, x: [x[1], wing_rock_moment(x[1], x[0], THESIS_WING_ROCK)], (0.0, 50.0), [0.1, 0.0],
                    method="DOP853", rtol=1e-11, atol=1e-12, events=blowup)
    reference = sol.t_events[0][0]
    assert reference == pytest.approx(8.796, abs=1e-3)  # LITERATURE.md §1: "near t = 8.8 s"
    assert abs(result.escape_time - reference) <= result.step


def test_chowdhary_johnson_escapes_too():
    f, params = wing_rock_evaluation(_plant("chowdhary_johnson"))
    result = open_loop(f, params, 0.1)
    assert result.behaviour == "escape" and result.escape_time == pytest.approx(8.109, abs=2e-3)


def _model(terms, weights):
    """The compiled model of a wing-rock term list (as a plant would give it)."""
    return wing_rock_evaluation(SimpleNamespace(terms=terms, weights=weights))


def test_a_damped_model_comes_to_rest_and_the_linearisation_is_exact_for_it():
    damped, weights = _model(["phi", "p"], [-4.0, -2.0])
    result = open_loop(damped, weights, 0.1, step=1e-3, horizon=100.0)
    assert result.behaviour == "equilibrium"
    assert abs(result.equilibrium_roll_angle) < 1e-9
    origin = origin_linearisation(damped, weights)
    assert origin["stiffness"] == pytest.approx(-4.0) and origin["damping"] == pytest.approx(-2.0)
    np.testing.assert_allclose(sorted(e.imag for e in origin["eigenvalues"]), [-math.sqrt(3), math.sqrt(3)])


def test_a_neutral_oscillator_is_a_limit_cycle_of_known_period_and_an_unsettled_one_is_undetermined():
    spring, weights = _model(["phi"], [-4.0])
    result = open_loop(spring, weights, 0.3, step=1e-3, horizon=100.0)
    assert result.behaviour == "limit_cycle"
    assert result.period == pytest.approx(math.pi, rel=1e-8)
    assert result.amplitude_roll_angle == pytest.approx(0.3, rel=1e-6)
    assert result.amplitude_roll_rate == pytest.approx(0.6, rel=1e-6)
    slow = open_loop(*wing_rock_evaluation(_plant("elzebda_nayfeh_mook_25")), 0.1, horizon=200.0)
    assert slow.behaviour == "undetermined" and slow.end_time == pytest.approx(200.0)


def test_only_a_compiled_plant_model_is_integrated():
    with pytest.raises(TypeError, match=r"open_loop integrates a model of wing_rock_evaluation\(plant\) only"):
        open_loop(elzebda, ELZEBDA, 0.1)


PROBE = """
import json
from types import SimpleNamespace
from fsmrac_cli.analysis import open_loop as ol
f, w = ol.wing_rock_evaluation(SimpleNamespace(terms=["phi"], weights=[-4.0]))
result = ol.open_loop(f, w, 0.3, horizon=100.0)
integrate = ol._INTEGRATE[f]
print(json.dumps({"period": result.period, "hits": sum(integrate.stats.cache_hits.values())}))
"""


def test_the_integrator_of_a_term_list_is_compiled_once_and_loaded_by_later_processes(tmp_path):
    """It took the moment as an argument, a type new in every process: numba compiled it in every
    process (1.1-1.6 s) and added an entry to its cache's index each time."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "FSMRAC_KERNEL_CACHE": str(tmp_path)}
    runs = [json.loads(subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True,
                                      check=True).stdout) for _ in range(2)]
    assert runs[0]["hits"] == 0 and runs[1]["hits"] == 1
    assert runs[0]["period"] == runs[1]["period"] == pytest.approx(math.pi, rel=1e-8)
    assert len(list(tmp_path.glob("fsmrac_open_loop_*.py"))) == 1


def test_analysis_states_where_its_initial_state_comes_from():
    scenario = make()
    report = open_loop_analysis(scenario)
    assert report["initial_state_from"].startswith("default") and report["initial_roll_angle"] == 0.1
    assert report["behaviour"] == "escape" and report["escape_time"] == pytest.approx(8.796, abs=2e-3)
    moved = make(plant={"initial_roll_angle_deg": 10.0})
    assert open_loop_analysis(moved)["initial_state_from"] == "scenario plant initial state"
    given = open_loop_analysis(scenario, initial_roll_angle=0.05)
    assert given["initial_state_from"] == "command line" and given["initial_roll_angle"] == 0.05


def test_analyze_cli_reports_the_open_loop(tmp_path):
    out = CliRunner().invoke(app, ["analyze", str(CONFIGS / "base.yaml"), "--json", "--out", str(tmp_path),
                                   "--open-loop-angle-deg", "5.729577951308232"])
    assert out.exit_code == 0, out.output
    report = json.loads(out.output)["open_loop"]
    assert report["behaviour"] == "escape" and report["initial_state_from"] == "command line"
    assert report["initial_roll_angle"] == pytest.approx(0.1, rel=1e-12)
    assert report["origin"]["stiffness"] == pytest.approx(0.1414, rel=1e-6)
