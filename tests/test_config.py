"""Scenario loading: every shipped file, inheritance, overrides, and bad input."""

from pathlib import Path

import pytest

from fsmrac_cli.config import load_scenario
from fsmrac_cli.errors import ConfigError
from fsmrac_cli.simulation import simulate

from conftest import CONFIGS

SHIPPED = sorted(CONFIGS.glob("*.yaml")) + sorted((CONFIGS / "ci").glob("*.yaml"))


def test_there_is_one_file_per_thesis_scenario():
    names = {p.stem for p in SHIPPED if p.parent == CONFIGS}
    assert {"challenge", "mfc_clean_step", "mfc_wingrock_step", "mfc_wingrock_noise_step",
            "mfc_wingrock_noise_sine", "mfc_challenge_step", "mfc_challenge_sine", "mrac_challenge_step",
            "mrac_challenge_sine", "mrac_wingrock_noise_step", "fsmrac_challenge_step",
            "fsmrac_challenge_sine"} <= names


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_every_shipped_config_validates_and_runs_briefly(path):
    scenario = load_scenario(path, ["duration=0.5", "output.plots=false"])
    assert scenario.name == (path.stem if path.parent == CONFIGS else f"ci_{path.stem}")
    result = simulate(scenario)
    expected = "diverged" if path.stem.endswith(("as_written", "diverges")) else "ok"
    assert result.status in ("ok", expected)
    assert result.signals["time"].size > 1


def test_challenge_uses_the_stable_leakage_and_says_why():
    text = (CONFIGS / "challenge.yaml").read_text()
    scenario = load_scenario(CONFIGS / "challenge.yaml")
    assert scenario.controller.kind == "fsmrac" and scenario.controller.leakage == "sigma"
    assert "diverges" in text and "leakage: sigma" in text


def test_extends_merges_and_a_new_kind_replaces_the_section(tmp_path):
    (tmp_path / "base.yaml").write_text(
        "name: base\ncontroller: {kind: fsmrac, N: 4, gamma: 0.5}\nnoise: {kind: gaussian, seed: 3}\n"
    )
    (tmp_path / "child.yaml").write_text("extends: base.yaml\nname: child\ncontroller: {kind: mfc}\nnoise: {seed: 9}\n")
    (tmp_path / "tweak.yaml").write_text("extends: base.yaml\nname: tweak\ncontroller: {N: 6}\n")
    child = load_scenario(tmp_path / "child.yaml")
    assert child.controller.kind == "mfc" and child.noise.seed == 9 and child.noise.kind == "gaussian"
    tweak = load_scenario(tmp_path / "tweak.yaml")
    assert (tweak.controller.N, tweak.controller.gamma) == (6, 0.5)


def test_overrides_are_parsed_as_yaml():
    scenario = load_scenario(CONFIGS / "challenge.yaml",
                             ["controller.gamma=0.5", "controller.R=[10, 1]", "noise={kind: none}"])
    assert scenario.controller.gamma == 0.5 and scenario.controller.R == (10.0, 1.0)
    assert scenario.noise.kind == "none"


def test_resolved_yaml_round_trips(tmp_path):
    scenario = load_scenario(CONFIGS / "challenge.yaml")
    (tmp_path / "resolved.yaml").write_text(scenario.to_yaml())
    assert load_scenario(tmp_path / "resolved.yaml") == scenario


def _error(tmp_path: Path, text: str, name="bad.yaml") -> str:
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    return str(info.value)


def test_unknown_key_message(tmp_path):
    message = _error(tmp_path, "name: x\ncontroller: {kind: fsmrac, gama: 0.5}\n")
    assert message == (
        f"{tmp_path / 'bad.yaml'}: controller.gama: extra inputs are not permitted, got 0.5. "
        "Fix: remove it or correct the spelling; allowed keys here: N, R, T, gamma, kind, leakage, sigma."
    )


def test_unknown_component_suggests(tmp_path):
    message = _error(tmp_path, "name: x\ncontroller: {kind: fsmarc}\n")
    assert message == (
        f"{tmp_path / 'bad.yaml'}: controller.kind: unknown controller kind 'fsmarc'; did you mean 'fsmrac'? "
        "known kinds: adaptive, fsmrac, mfc, mrac. Fix: use one of the known kinds."
    )


def test_out_of_range_value(tmp_path):
    message = _error(tmp_path, "name: x\ncontroller: {kind: fsmrac, gamma: -1}\n")
    assert message == (
        f"{tmp_path / 'bad.yaml'}: controller.gamma: input should be greater than or equal to 0, got -1. "
        "Fix: use a value >= 0."
    )


@pytest.mark.parametrize("text, field", [
    ("controller: {kind: fsmrac, N: 0}", "controller.N"),
    ("controller: {kind: fsmrac, T: 0}", "controller.T"),
    ("controller: {kind: fsmrac, sigma: -2}", "controller.sigma"),
    ("controller: {kind: mfc}\nduration: -1", "duration"),
    ("controller: {kind: mfc}\nplant_step: 0", "plant_step"),
    ("controller: {kind: mfc}\nactuator: {omega: 0}", "actuator.omega"),
    ("controller: {kind: mfc}\noutput: {decimate: 0}", "output.decimate"),
    ("controller: {kind: mfc}\nnoise: {kind: gaussian, variance: -1}", "noise.variance"),
    ("controller: {kind: mfc, Qz: [1, 1, 1]}", "controller.Qz"),
])
def test_ranges_are_checked_at_load_time(tmp_path, text, field):
    assert f": {field}" in _error(tmp_path, "name: x\n" + text + "\n")


def test_sample_time_must_be_a_multiple_of_the_plant_step(tmp_path):
    message = _error(tmp_path, "name: x\ncontroller: {kind: mfc}\nsample_time: 2.5e-4\n")
    assert message == (
        f"{tmp_path / 'bad.yaml'}: sample_time: must be an integer multiple of plant_step (0.0001 s), "
        "got 0.00025 s. Fix: use e.g. 0.0002."
    )


def test_malformed_yaml(tmp_path):
    message = _error(tmp_path, "name: x\ncontroller: {kind: mfc\n")
    assert message.startswith(f"{tmp_path / 'bad.yaml'}: line 3, column 1: malformed YAML")
    assert "Fix:" in message


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError) as info:
        load_scenario(tmp_path / "nope.yaml")
    assert str(info.value) == f"{tmp_path / 'nope.yaml'}: no such file. Fix: check the path and the file name."


def test_missing_controller(tmp_path):
    message = _error(tmp_path, "name: x\n")
    assert message == (
        f"{tmp_path / 'bad.yaml'}: controller: missing. Fix: add a 'controller:' section with a kind, "
        "one of adaptive, fsmrac, mfc, mrac."
    )


def test_circular_extends(tmp_path):
    (tmp_path / "a.yaml").write_text("extends: b.yaml\n")
    (tmp_path / "b.yaml").write_text("extends: a.yaml\n")
    with pytest.raises(ConfigError, match="circular"):
        load_scenario(tmp_path / "a.yaml")


def test_registry_register_and_unregister_round_trip():
    from fsmrac_cli.signals import COMMANDS
    from fsmrac_cli.signals.commands import ConstantCommandConfig, build_constant

    COMMANDS.register("hold", ConstantCommandConfig, build_constant)
    try:
        assert "hold" in COMMANDS.names()
    finally:
        COMMANDS.unregister("hold")
    assert "hold" not in COMMANDS.names()


def test_unknown_nested_key_lists_the_keys_of_its_own_section(tmp_path):
    message = _error(tmp_path, "name: x\ncontroller: {kind: mfc}\nexpect: {rms_error_deg: {maxx: 2}}\n")
    assert message == (
        f"{tmp_path / 'bad.yaml'}: expect.rms_error_deg.maxx: extra inputs are not permitted, got 2. "
        "Fix: remove it or correct the spelling; allowed keys here: max, min."
    )
