"""Published set-ups: the pulse command, the literature presets, an ideal actuator, the reference
model started at the plant's state (issue 17), and configs/literature/ against their sources' numbers."""

import numpy as np
import pytest

from fsmrac_cli.config import load_scenario, scenario_from_dict  # noqa: F401
from fsmrac_cli.errors import ConfigError
from fsmrac_cli.plant.presets import PRESETS
from fsmrac_cli.signals import COMMANDS
from fsmrac_cli.running import simulate

from conftest import CONFIGS, QUIET, make


def test_pulses_are_half_open_intervals_in_degrees():
    scenario = make(command={"kind": "pulses", "pulses": [{"start": 15, "duration": 2, "value_deg": 90.0},
                                                          {"start": 25, "duration": 2, "value_deg": -45.0}]})
    command = COMMANDS.get("pulses").build(scenario.command)
    t = np.array([0.0, 14.999, 15.0, 16.999, 17.0, 25.0, 26.999, 27.0])
    np.testing.assert_array_equal(command.sample(t), np.radians([0, 0, 90, 90, 0, -45, -45, 0]))


def test_a_pulse_needs_a_positive_duration():
    with pytest.raises(ConfigError, match=r"command.pulses\[0\].duration: input should be greater than 0"):
        make(command={"kind": "pulses", "pulses": [{"start": 1, "duration": 0, "value_deg": 1}]})


LITERATURE = sorted((CONFIGS / "literature").glob("*.yaml"))


def test_there_are_the_published_set_ups():
    assert [p.stem for p in LITERATURE] == ["composite_mrac_2018", "concurrent_learning_2011",
                                            "concurrent_learning_acc_2011", "concurrent_learning_acc_2011_cyclic",
                                            "concurrent_learning_acc_2011_static", "gp_mrac_2015", "gp_mrac_rbf_2015"]


@pytest.mark.parametrize("path", LITERATURE, ids=[p.stem for p in LITERATURE])
def test_literature_set_ups_say_what_differs_and_run(path):
    text = path.read_text()
    scenario = load_scenario(path, ["duration=2.0", "output.plots=false"])
    if "extends:" not in text:   # a variant says only what it changes
        assert "# Same:" in text and "# Differs:" in text
        assert scenario.plant.preset in PRESETS or scenario.plant.wing_rock is not None
    assert simulate(scenario).status == "ok"


def test_presets_carry_their_sources_and_the_literature_values():
    for name in ("chowdhary_johnson", "elzebda_nayfeh_mook_25", "elzebda_nayfeh_mook_25_cho", "tarn_hsu_25"):
        assert "LITERATURE.md" in PRESETS[name].source
    tarn = PRESETS["tarn_hsu_25"]
    a, c1, c2 = [-0.05686, 0.03254, 0.07334, -0.35970, 1.46810], 0.354, 0.001
    assert tarn.terms == ("phi", "p", "phi^2 p", "phi p^2", "phi^3")
    np.testing.assert_allclose(tarn.weights, [c1 * a[0], c1 * a[1] - c2, c1 * a[3], c1 * a[4], c1 * a[2]], rtol=1e-15)
    assert "unconfirmed" in tarn.note and tarn.input_limit == 1.75
    cho = PRESETS["elzebda_nayfeh_mook_25_cho"]
    np.testing.assert_allclose(np.array(cho.weights) * 1e-3, PRESETS["elzebda_nayfeh_mook_25"].weights, rtol=1e-15)
    cj = PRESETS["chowdhary_johnson"]
    assert cj.terms[0] == "1" and cj.weights[0] == 0.8 and cj.control_effectiveness == 1.0


def test_ideal_actuator_applies_the_command():
    """``actuator: {kind: ideal}``: the aileron is the held command at every plant step, and the
    rigid roll follows p' = L uc exactly (quiet plant, Ackermann MRAC, one step = one sample)."""
    scenario = make(duration=0.5, actuator={"kind": "ideal"}, controller={"kind": "mrac"}, output={"decimate": 1},
                    plant_step=1e-3, sample_time=1e-3, **QUIET)
    result = simulate(scenario)
    assert result.status == "ok"
    np.testing.assert_array_equal(result.signals["aileron"], result.signals["aileron_command"])
    p, uc = result.signals["roll_rate"], result.signals["aileron_command"]
    # RK4 of p' = uc with uc held over the step is exact: p_{n+1} = p_n + h uc_n
    np.testing.assert_allclose(np.diff(p), 1e-3 * uc[:-1], rtol=0, atol=1e-15)
    assert np.max(np.abs(uc)) > 1e-3


def test_ideal_actuator_refuses_the_mfc_and_a_command_delay():
    with pytest.raises(ConfigError, match=r"controller: kind mfc is designed with the servo's poles"):
        make(actuator={"kind": "ideal"}, controller={"kind": "mfc"})
    with pytest.raises(ConfigError, match=r"an ideal actuator takes no command delay"):
        make(actuator={"kind": "ideal"}, controller={"kind": "mrac"}, delay={"command": 0.001})
    with pytest.raises(ConfigError, match=r"actuator\.omega"):
        make(actuator={"kind": "ideal", "omega": 3.0}, controller={"kind": "mrac"})


@pytest.mark.parametrize("controller", [{"kind": "mrac"}, {"kind": "l1"},
                                        {"kind": "adaptive", "gamma": 10.0, "hedging": {}}])
def test_reference_initial_plant_starts_the_reference_at_the_plant(controller):
    plant = {"initial_roll_angle_deg": 10.0, "initial_roll_rate_deg": -5.0}
    scenario = make(duration=0.2, plant=plant, reference={"initial": "plant"}, controller=controller,
                    output={"decimate": 1})
    result = simulate(scenario)
    assert result.signals["reference_roll_angle"][0] == pytest.approx(np.radians(10.0), abs=1e-15)
    assert result.signals["reference_roll_rate"][0] == pytest.approx(np.radians(-5.0), abs=1e-15)
    rest = simulate(make(duration=0.2, plant=plant, controller=controller, output={"decimate": 1}))
    assert rest.signals["reference_roll_angle"][0] == 0.0
    assert np.max(np.abs(result.signals["roll_angle"] - result.signals["reference_roll_angle"])) < \
        np.max(np.abs(rest.signals["roll_angle"] - rest.signals["reference_roll_angle"]))
    if "hedged_reference_roll_angle" in result.signals:   # recorded before its first step
        assert result.signals["hedged_reference_roll_angle"][0] == pytest.approx(np.radians(10.0), abs=1e-15)
    if "predicted_roll_angle" in result.signals:          # recorded after its first prediction step
        assert result.signals["predicted_roll_angle"][0] == pytest.approx(np.radians(10.0), abs=1e-5)


def test_reference_initial_plant_from_rest_is_the_default_bit_for_bit():
    a = simulate(make(duration=1.0, reference={"initial": "plant"}))
    b = simulate(make(duration=1.0))
    for name in b.signals:
        np.testing.assert_array_equal(a.signals[name], b.signals[name], err_msg=name)


def test_reference_initial_bad_value_is_named():
    with pytest.raises(ConfigError, match=r"reference\.initial"):
        make(reference={"initial": "start"})


# ---------------------------------------------------------------------------
# the configs/literature/ files against their sources' numbers
# ---------------------------------------------------------------------------
LITERATURE_DIR = CONFIGS / "literature"
CL_W_STAR = np.array([0.0, 0.2314, 0.6918, -0.6245, 0.0095, 0.0214])


@pytest.mark.parametrize("suffix, ours, published", [
    ("", 0.5153, 0.3519), ("_static", 0.0240, 0.0265), ("_cyclic", 0.0865, 0.0980)],
    ids=["sv_max", "static", "cyclic"])
def test_concurrent_learning_acc_2011_final_sigma_min(suffix, ours, published):
    """Chowdhary & Johnson ACC 2011: the final sigma_min of the stack per recording strategy.
    Ours within 1e-4 of the numbers stated in the file; the published static and cyclic values
    within 15 %, the singular-value maximising one 46 % above (the reason: docs/laws-new.md)."""
    result = simulate(load_scenario(LITERATURE_DIR / f"concurrent_learning_acc_2011{suffix}.yaml", ["output.plots=false"]))
    assert result.status == "ok"
    final = float(result.signals["stack_sigma_min"][-1])
    assert final == pytest.approx(ours, abs=1e-4)
    ratio = final / published
    assert (0.85 < ratio < 1.0) if suffix else (1.4 < ratio < 1.5)
    t = result.signals["time"]
    miss_at_20 = np.linalg.norm(result.weights[np.searchsorted(t, 20.0)] - CL_W_STAR)
    if not suffix:  # "with the last, the weights converge within 20 s"
        assert miss_at_20 < 0.01
        assert np.linalg.norm(result.weights[-1] - CL_W_STAR) < 1e-4
    else:
        assert miss_at_20 > 0.1


CHO_W_STAR = np.array([-18.59521, 15.162375, -62.45153, 9.54708, 21.45291])


def _miss(result, t_s):
    return float(np.linalg.norm(result.weights[np.searchsorted(result.signals["time"], t_s)] - CHO_W_STAR))


def test_composite_mrac_2018_numbers_stated_in_the_file():
    """Cho et al. 2018's FE-CMRAC numbers: tracking within 0.4 deg RMS, the weights moving
    towards W* (published: they converge), faster than plain MRAC with the same Gamma_1."""
    path = LITERATURE_DIR / "composite_mrac_2018.yaml"
    composite = simulate(load_scenario(path, ["output.plots=false"]))
    assert composite.status == "ok"
    assert composite.metrics["rms_error_deg"] == pytest.approx(0.312, abs=0.002)
    assert _miss(composite, 39.999) == pytest.approx(45.49, abs=0.05)
    assert _miss(composite, 1.0) > _miss(composite, 20.0) > _miss(composite, 39.999)
    plain = simulate(load_scenario(path, ["output.plots=false", "controller.update.gamma_c=0"]))
    assert _miss(plain, 39.999) == pytest.approx(62.63, abs=0.05)


def test_concurrent_learning_cdc_2011_converges_to_w_star():
    result = simulate(load_scenario(LITERATURE_DIR / "concurrent_learning_2011.yaml", ["output.plots=false"]))
    assert result.status == "ok"
    np.testing.assert_allclose(result.weights[-1], [0.8, 0.2314, 0.6918, -0.6245, 0.0095, 0.0214], atol=5e-5)
    assert result.metrics["rms_error_deg"] == pytest.approx(2.257, abs=0.002)
    assert result.signals["stack_sigma_min"][-1] == pytest.approx(0.5643, abs=1e-4)


def test_gp_mrac_2015_rbf_case_numbers_stated_in_the_file():
    result = simulate(load_scenario(LITERATURE_DIR / "gp_mrac_rbf_2015.yaml", ["output.plots=false"]))
    assert result.status == "ok"
    assert result.metrics["rms_error_deg"] == pytest.approx(9.601, abs=0.002)
    assert np.linalg.norm(result.weights[-1]) == pytest.approx(7.122, abs=0.002)


def test_gp_mrac_2015_numbers_stated_in_the_file():
    """GP-MRAC in the RBF case's set-up: RMS 3.98 deg against RBF-MRAC's 9.60 (the paper's claim:
    GP-MRAC tracks better), the dictionary full and never over its budget."""
    result = simulate(load_scenario(LITERATURE_DIR / "gp_mrac_2015.yaml", ["output.plots=false"]))
    assert result.status == "ok"
    assert result.metrics["rms_error_deg"] == pytest.approx(3.984, abs=0.002)
    assert result.metrics["max_error_deg"] == pytest.approx(9.143, abs=0.002)
    assert result.metrics["rms_estimation_error"] == pytest.approx(0.654, abs=0.002)
    size = np.asarray(result.signals["gp_size"])
    assert size.max() == 100 and size[-1] == 100


def test_yaml_key_on_is_a_string(tmp_path):
    """YAML 1.2 booleans only: ``on:`` (the e-modification's and the network part's key) is a key,
    not True (YAML 1.1 read on/off/yes/no as booleans)."""
    path = tmp_path / "on.yaml"
    path.write_text("extends: " + str(CONFIGS / "laws" / "mrac.yaml") + "\nname: on_key\n"
                    "controller: {kind: adaptive, basis: [state], gamma: 10.0,\n"
                    "             update: {kind: e_modification, sigma_e: 0.1, on: error}}\n")
    assert load_scenario(path).controller.update.on == "error"


def test_analyze_with_an_ideal_actuator_says_what_does_not_apply(tmp_path):
    from fsmrac_cli.api import analysis_report

    report = analysis_report(make(actuator={"kind": "ideal"}, controller={"kind": "l1"}), tmp_path)
    assert report["servo_analyses"].startswith("not applicable: actuator kind ideal has no dynamics")
    assert set(report["l1_delay_margin"]) == {"theta_at_origin", "without_actuator"}
    assert report["l1_delay_margin"]["without_actuator"]["delay_margin_lower_bound_s"] > 0
