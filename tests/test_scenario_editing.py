"""Scenarios that switch in one flag (issue 20): ``--set KEY=null`` and ``--unset KEY`` remove
a key before validation; the base names ``preset: thesis``, so ``--set plant.preset=...``
works on every shipped scenario."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from fsmrac_cli.cli import app
from fsmrac_cli.config import Scenario, load_scenario, read_yaml
from fsmrac_cli.errors import ConfigError
from fsmrac_cli.plant.presets import PRESETS, THESIS_TERMS, THESIS_WEIGHTS
from fsmrac_cli.sweep.spec import is_sweep_file, load_sweep

from conftest import CONFIGS

runner = CliRunner()
PRESET = "elzebda_nayfeh_mook_25"
SCENARIO_KEYS = {*Scenario.model_fields, "extends"}
#: every shipped scenario file (not sweep files, not the study protocol)
SCENARIOS = sorted(p for p in CONFIGS.rglob("*.yaml") if set(read_yaml(p, p)) <= SCENARIO_KEYS)
SWEEPS = sorted(p for p in CONFIGS.rglob("*.yaml") if is_sweep_file(read_yaml(p, p)))


def test_every_shipped_scenario_is_covered():
    assert len(SCENARIOS) >= 40 and CONFIGS / "challenge.yaml" in SCENARIOS and len(SWEEPS) >= 10


def test_the_base_names_the_thesis_preset_and_means_the_thesis_weights():
    base = load_scenario(CONFIGS / "base.yaml")
    assert base.plant.preset == "thesis"
    assert base.plant.model() == (THESIS_TERMS, THESIS_WEIGHTS, 1.0)
    assert load_scenario(CONFIGS / "mfc_clean_step.yaml").plant.model() == (THESIS_TERMS, (0.0,) * 5, 1.0)


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: str(p.relative_to(CONFIGS)))
def test_a_preset_switches_in_on_every_shipped_scenario(path):
    scenario = load_scenario(path, [f"plant.preset={PRESET}"])
    preset = PRESETS[PRESET]
    assert scenario.plant.preset == PRESET
    assert scenario.plant.model() == (preset.terms, preset.weights, preset.control_effectiveness)
    plain = load_scenario(path)
    assert scenario.controller == plain.controller and scenario.duration == plain.duration  # nothing else moved


@pytest.mark.parametrize("path", SWEEPS, ids=lambda p: str(p.relative_to(CONFIGS)))
def test_a_preset_switches_in_on_every_shipped_sweep(path):
    spec = load_sweep(path, overrides=[f"plant.preset={PRESET}", "duration=1.0"])
    assert spec.runs and {run.scenario.plant.preset for run in spec.runs} <= {PRESET, "thesis_cubic_phi"}


def test_the_issue_s_command_line_validates():
    result = runner.invoke(app, ["validate", str(CONFIGS / "challenge.yaml"), "--set", f"plant.preset={PRESET}"])
    assert result.exit_code == 0, result.output
    assert result.output.startswith(f"ok: {CONFIGS / 'challenge.yaml'} (challenge, fsmrac; ")


def test_null_removes_a_key_so_its_default_applies():
    scenario = load_scenario(CONFIGS / "challenge.yaml", ["plant.preset=null", "plant.wing_rock=[1, 2, 3, 4, 5]"])
    assert scenario.plant.preset is None and scenario.plant.wing_rock == (1.0, 2.0, 3.0, 4.0, 5.0)
    assert load_scenario(CONFIGS / "challenge.yaml", ["output.dir=null"]).output.dir is None  # was results/challenge
    assert load_scenario(CONFIGS / "challenge.yaml", ["controller.gamma=0.7", "controller.gamma="]).controller.gamma \
        == 0.2  # KEY= is KEY=null: the model's default, not the earlier 0.7
    section = load_scenario(CONFIGS / "challenge.yaml", ["disturbance=null"])
    assert section.disturbance.kind == "none"  # the default section
    assert load_scenario(CONFIGS / "challenge.yaml", ["no.such.key=null"]) == load_scenario(CONFIGS / "challenge.yaml")
    with pytest.raises(ConfigError) as error:
        load_scenario(CONFIGS / "challenge.yaml", ["controller=null"])
    assert str(error.value).startswith(f"{CONFIGS / 'challenge.yaml'}: controller: missing. Fix: add a 'controller:' "
                                       "section with a kind, one of ")


def test_one_source_replaces_the_other_but_one_file_may_not_give_both(tmp_path):
    assert load_scenario(CONFIGS / "challenge.yaml", ["plant.wing_rock=none"]).plant.model()[1] == (0.0,) * 5
    spelled = load_scenario(CONFIGS / "literature" / "concurrent_learning_acc_2011.yaml", ["plant={preset: thesis}"])
    assert spelled.plant.model() == (THESIS_TERMS, THESIS_WEIGHTS, 1.0)
    child = tmp_path / "child.yaml"
    child.write_text(f"extends: {CONFIGS / 'challenge.yaml'}\nplant: {{wing_rock: [1, 2, 3, 4, 5]}}\n")
    assert load_scenario(child).plant.wing_rock == (1.0, 2.0, 3.0, 4.0, 5.0)  # replaces the base's preset
    both = tmp_path / "both.yaml"
    both.write_text(f"extends: {CONFIGS / 'challenge.yaml'}\nplant: {{preset: thesis, wing_rock: none}}\n")
    with pytest.raises(ConfigError) as error:
        load_scenario(both)
    assert str(error.value) == (
        f"{both}: plant: give either preset or wing_rock, not both. Fix: remove one of them (on "
        "the command line: --unset plant.wing_rock or --set plant.preset=null).")


def test_unset_removes_before_every_set_on_each_command(tmp_path):
    args = ["--unset", "plant.preset", "--set", "plant.wing_rock=none", "--set", "duration=0.5"]
    ok = runner.invoke(app, ["validate", str(CONFIGS / "challenge.yaml"), *args])
    assert ok.exit_code == 0, ok.output
    design = runner.invoke(app, ["design", str(CONFIGS / "challenge.yaml"), "--json", *args])
    assert design.exit_code == 0, design.output
    swept = runner.invoke(app, ["validate", str(CONFIGS / "sweeps" / "dryden.yaml"), *args])
    assert swept.exit_code == 0, swept.output
    bad = runner.invoke(app, ["validate", str(CONFIGS / "challenge.yaml"), "--unset", "plant.preset=thesis"])
    assert bad.exit_code == 2
    assert bad.stderr.strip() == ("error: --unset 'plant.preset=thesis': expected a dotted KEY without a value. "
                                  "Fix: e.g. --unset plant.wing_rock")
