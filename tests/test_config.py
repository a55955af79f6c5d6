"""Scenario loading: every shipped file, inheritance, overrides, and bad input."""

from pathlib import Path

import pytest

from fsmrac_cli.config import load_scenario
from fsmrac_cli.errors import ConfigError
from fsmrac_cli.running import simulate
from fsmrac_cli.signals.commands import ConstantCommandConfig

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
    """A file meant to diverge must diverge (it does within 1.3 s: 2 s is run), the others stay ok for 0.5 s."""
    diverges = path.stem.endswith(("as_written", "diverges"))
    scenario = load_scenario(path, ["duration=2.0" if diverges else "duration=0.5", "output.plots=false"])
    assert scenario.name == (path.stem if path.parent == CONFIGS else f"ci_{path.stem}")
    result = simulate(scenario)
    assert result.status == ("diverged" if diverges else "ok")
    assert (result.diverged_at is not None) == diverges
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
        "known kinds: adaptive, fsmrac, l1, mfc, mrac. Fix: use one of the known kinds."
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
        "one of adaptive, fsmrac, l1, mfc, mrac."
    )


def test_circular_extends(tmp_path):
    (tmp_path / "a.yaml").write_text("extends: b.yaml\n")
    (tmp_path / "b.yaml").write_text("extends: a.yaml\n")
    with pytest.raises(ConfigError, match="circular"):
        load_scenario(tmp_path / "a.yaml")


class HoldOutsideConfig(ConstantCommandConfig):
    """A command config of a module outside the package (the code identity test)."""


def test_registry_register_and_unregister_round_trip():
    from fsmrac_cli.signals import COMMANDS
    from fsmrac_cli.signals.commands import ConstantCommandConfig, build_constant

    COMMANDS.register("hold", ConstantCommandConfig, build_constant)
    try:
        assert "hold" in COMMANDS.names()
    finally:
        COMMANDS.unregister("hold")
    assert "hold" not in COMMANDS.names()


def test_the_code_identity_follows_the_components_registered_from_outside():
    """engine.code_identity() is kept between calls (a sweep asks once a run) until a registry
    changes: a kind registered from another module adds that module's source, and unregistered
    it is gone again."""
    from fsmrac_cli.signals import COMMANDS
    from fsmrac_cli.signals.commands import build_constant
    from fsmrac_cli.simulation import engine

    before = engine.code_identity()
    assert engine.code_identity() == before
    COMMANDS.register("hold_outside", HoldOutsideConfig, build_constant)
    try:
        assert HoldOutsideConfig.__module__ == __name__ and engine.code_identity() != before
    finally:
        COMMANDS.unregister("hold_outside")
    assert engine.code_identity() == before


def test_unknown_nested_key_lists_the_keys_of_its_own_section(tmp_path):
    message = _error(tmp_path, "name: x\ncontroller: {kind: mfc}\nexpect: {rms_error_deg: {maxx: 2}}\n")
    assert message == (
        f"{tmp_path / 'bad.yaml'}: expect.rms_error_deg.maxx: extra inputs are not permitted, got 2. "
        "Fix: remove it or correct the spelling; allowed keys here: max, min."
    )


# ---------------------------------------------------------------------------
# hardening: one test per class of bad input (tests/test_fuzz.py generates the cases)
# ---------------------------------------------------------------------------
def _bytes_error(tmp_path: Path, data: bytes, name="bad.yaml") -> str:
    path = tmp_path / name
    path.write_bytes(data)
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    return str(info.value)


@pytest.mark.parametrize("value, message", [
    (".nan", "duration: input should be a finite number, got nan. Fix: use a finite number (NaN and infinities "
             "are not values of any field)."),
    (".inf", "duration: input should be a finite number, got inf. Fix: use a finite number (NaN and infinities "
             "are not values of any field)."),
    ("1.0e400", "duration: input should be a finite number, got inf. Fix: use a finite number (NaN and infinities "
                "are not values of any field)."),
    ("true", "duration: input should be a number, not true or false, got true. Fix: write a number (e.g. 0.5 or "
             "1e-4), without quotes."),
    ("'5'", "duration: input should be a number, not text, got '5'. Fix: write a number (e.g. 0.5 or 1e-4), "
            "without quotes."),
])
def test_numbers_are_strict_and_finite(tmp_path, value, message):
    assert _error(tmp_path, f"name: x\ncontroller: {{kind: mfc}}\nduration: {value}\n") == f"{tmp_path / 'bad.yaml'}: {message}"


def test_a_number_annotation_is_read_alike_whether_its_parts_are_kept_or_unhashable():
    """schema._number_problem keeps each annotation's origin and arguments; an annotation that cannot
    be a key (metadata without a hash) is read each time, with the same answers."""
    from typing import Annotated, Optional

    from fsmrac_cli.schema import _OTHER, _number_problem

    for metadata in ("kept", {"unhashable": True}):
        annotation = Annotated[Optional[float], metadata]
        assert _number_problem(True, annotation) == "not true or false"
        assert _number_problem("5", annotation) == "not text"
        assert _number_problem(None, annotation) is None and _number_problem(0.5, annotation) is None
    assert _number_problem(2**63, int) == "a whole number within ±2**63" and _number_problem(2**63 - 1, int) is None
    assert _number_problem([1.0, "x"], tuple[float, ...]) == "not text"
    assert _number_problem(3.0, type(None)) is _OTHER


@pytest.mark.parametrize("text, field", [
    ("controller: {kind: mfc, Qz: [.nan, .nan, .nan, .nan, .nan, .nan]}", "controller.Qz[0]"),
    ("controller: {kind: fsmrac, T: .inf}", "controller.T"),
    ("controller: {kind: fsmrac, sigma: .inf}", "controller.sigma"),
    ("controller: {kind: mfc}\nactuator: {omega: .inf}", "actuator.omega"),
    ("controller: {kind: mfc}\nnoise: {kind: gaussian, variance: .inf}", "noise.variance"),
    ("controller: {kind: mfc}\nplant: {wing_rock: [.nan, 0, 0, 0, 0]}", "plant.wing_rock"),
    ("controller: {kind: mfc}\ncommand: {kind: step_sequence, amplitude_deg: .nan}", "command.amplitude_deg"),
    ("controller: {kind: mfc}\nexpect: {rms_error_deg: {max: .nan}}", "expect.rms_error_deg.max"),
    ("controller: {kind: mfc}\noutput: {decimate: true}", "output.decimate"),
    ("controller: {kind: mfc}\ndisturbance: {kind: filtered_gust, seed: 18446744073709551616}", "disturbance.seed"),
])
def test_nan_anywhere_and_meaningless_infinities_are_input_errors(tmp_path, text, field):
    assert f": {field}" in _error(tmp_path, "name: x\n" + text + "\n")


def test_duplicate_keys_are_rejected_with_both_lines(tmp_path):
    message = _error(tmp_path, "name: x\ncontroller: {kind: mfc}\nduration: 5\nduration: 6\n")
    assert message.startswith(f"{tmp_path / 'bad.yaml'}: line 4, column 1: malformed YAML (duplicate key 'duration' "
                              "(first at line 3))")
    nested = _error(tmp_path, "name: x\ncontroller:\n  kind: mfc\n  kind: mfc\n")
    assert "line 4, column 3" in nested and "duplicate key 'kind'" in nested


def test_yaml_1_2_exponents_are_numbers(tmp_path):
    (tmp_path / "s.yaml").write_text("name: x\ncontroller: {kind: mfc}\nplant_step: 1e-4\nsample_time: 2E-4\n")
    scenario = load_scenario(tmp_path / "s.yaml", ["duration=1e1"])
    assert (scenario.plant_step, scenario.sample_time, scenario.duration) == (1e-4, 2e-4, 10.0)


@pytest.mark.parametrize("data, expected", [
    (b"name: x\ndescription: caf\xe9\ncontroller: {kind: mfc}\n",
     "line 2, column 17: byte 0xe9 is not UTF-8 (the file looks Latin-1 or Windows-1252 encoded). Fix: save the file "
     "as UTF-8 (e.g. iconv -f LATIN1 -t UTF-8 FILE > NEW)."),
    ("name: x\ncontroller: {kind: mfc}\n".encode("utf-16"),
     "is UTF-16 encoded, not UTF-8. Fix: save the file as UTF-8 (e.g. iconv -f UTF-16 -t UTF-8 FILE > NEW)."),
    ("name: x\ncontroller: {kind: mfc}\n".encode("utf-16-le"),
     "looks UTF-16 or UTF-32 encoded (NUL bytes), not UTF-8. Fix: save the file as UTF-8 (e.g. iconv -f UTF-16 -t "
     "UTF-8 FILE > NEW)."),
])
def test_encodings_get_a_message_that_names_them(tmp_path, data, expected):
    assert _bytes_error(tmp_path, data) == f"{tmp_path / 'bad.yaml'}: {expected}"


def test_a_non_utf8_parent_is_named_with_its_child(tmp_path):
    (tmp_path / "parent.yaml").write_bytes(b"name: p\ndescription: caf\xe9\ncontroller: {kind: mfc}\n")
    message = _error(tmp_path, "extends: parent.yaml\nname: child\n")
    assert message.startswith(f"{tmp_path / 'parent.yaml'} (extended from {tmp_path / 'bad.yaml'}): line 2, column 17: "
                              "byte 0xe9 is not UTF-8")


def test_only_regular_files_of_bounded_size_are_read(tmp_path):
    import os

    os.symlink("b.yaml", tmp_path / "a.yaml")
    os.symlink("a.yaml", tmp_path / "b.yaml")
    os.mkfifo(tmp_path / "pipe.yaml")
    (tmp_path / "big.yaml").write_bytes(b"name: x\n# " + b"x" * (1 << 20) + b"\n")
    expected = {
        "a.yaml": "cannot be read (a loop of symbolic links). Fix: check the path.",
        "pipe.yaml": "is a named pipe (FIFO), not a regular file. Fix: pass a scenario YAML file.",
        "big.yaml": f"is {(1 << 20) + 11} bytes, more than the 1048576 bytes a scenario file may have. Fix: pass a "
                    "scenario YAML file (they are a few hundred bytes).",
    }
    for name, text in expected.items():
        with pytest.raises(ConfigError) as info:
            load_scenario(tmp_path / name)
        assert str(info.value) == f"{tmp_path / name}: {text}"
    with pytest.raises(ConfigError) as info:
        load_scenario("/dev/zero")
    assert str(info.value) == "/dev/zero: is a character device, not a regular file. Fix: pass a scenario YAML file."
    (tmp_path / "child.yaml").write_text("extends: /dev/zero\nname: c\n")
    with pytest.raises(ConfigError, match=r"^/dev/zero: is a character device, not a regular file \(extended from "):
        load_scenario(tmp_path / "child.yaml")


def test_nesting_aliases_and_extends_chains_are_bounded(tmp_path):
    deep = _error(tmp_path, "name: x\ncontroller: {kind: mfc}\ndescription: " + "[" * 1000 + "]" * 1000 + "\n")
    assert deep.endswith("line 3: nested deeper than 32 levels. Fix: flatten the structure; scenario files nest 3 levels.")
    laughs = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]'] + [
        f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 9)]
    bomb = _error(tmp_path, "name: x\ncontroller: {kind: mfc}\n" + "\n".join(laughs) + "\ndescription: *a8\n")
    assert "line 8: more than 100000 values once aliases are expanded (a YAML alias bomb, or a huge list)" in bomb
    for i in range(40):
        (tmp_path / f"c{i}.yaml").write_text(f"extends: c{i + 1}.yaml\n")
    (tmp_path / "c40.yaml").write_text("name: end\ncontroller: {kind: mfc}\n")
    with pytest.raises(ConfigError, match=r"extends: the chain is longer than 16 files .* Fix: flatten the chain\."):
        load_scenario(tmp_path / "c0.yaml")
    (tmp_path / "c24.yaml").write_text("name: end\ncontroller: {kind: mfc}\n")
    assert load_scenario(tmp_path / "c10.yaml").name == "end"  # 15 files: within the limit


def test_long_values_are_cut_in_messages(tmp_path):
    message = _error(tmp_path, "name: x\ncontroller: {kind: mfc}\nduration: '" + "x" * 100000 + "'\n")
    assert len(message) < 400 and "..." in message and message.startswith(f"{tmp_path / 'bad.yaml'}: duration:")


@pytest.mark.parametrize("text, expected", [
    ("duration: 1e308", "duration: 1e+308 s at plant_step 0.0001 s is inf plant steps, more than limits.steps "
                        "(1e+09). Fix: shorten duration, raise plant_step, or raise the limit with --set limits.steps=N."),
    ("plant_step: 1e-308", "duration: 50 s at plant_step 1e-308 s is inf plant steps, more than limits.steps "
                           "(1e+09). Fix: shorten duration, raise plant_step, or raise the limit with --set limits.steps=N."),
    ("duration: 5.0e-5", "duration: 5e-05 s is shorter than one plant_step (0.0001 s). Fix: use e.g. 0.0001 or more."),
    ("sample_time: 1e308", "sample_time: 1e+308 s is longer than the run (50 s): the controller would act once. "
                           "Fix: use a sample_time of at most duration, e.g. 0.0001."),
    ("reference: {omega: 1e-308}", "reference.omega, reference.zeta: the reference poles (1e-308 rad/s, damping "
                                   "0.707; fastest 1e-308 rad/s) must lie in [1e-06, pi / sample_time = 3.142e+04) "
                                   "rad/s for a sampled reference model to mean something. Fix: use e.g. omega 0.4, "
                                   "zeta 0.707."),
])
def test_step_relations_never_overflow(tmp_path, text, expected):
    assert _error(tmp_path, f"name: x\ncontroller: {{kind: mfc}}\n{text}\n") == f"{tmp_path / 'bad.yaml'}: {expected}"


@pytest.mark.parametrize("text, field", [
    ("controller: {kind: fsmrac, R: [0, 1]}", "controller.R[0]: input should be greater than 0"),
    ("controller: {kind: mfc, Qz: [1e308, 1e308, 1e308, 1e308, 1e308, 1e308]}", "controller.Qz: weights must be >= 0, at most 1e12"),
    ("controller: {kind: mfc, Qz: [1, 1, 1, 1, 1, 1e-30]}", "controller, reference, actuator: the controller design fails"),
    ("controller: {kind: fsmrac, N: 10, T: 0.001}", "controller.T: the highest harmonic"),
    ("controller: {kind: mfc}\ndisturbance: {kind: filtered_gust, grid: 0.01, corner: 400}", "disturbance.corner, "
                                                                                              "disturbance.grid:"),
    ("controller: {kind: mfc}\ndisturbance: {kind: sine, omega: 1e308}", "disturbance.omega: 1e+308 rad/s is not below"),
    ("controller: {kind: mfc}\ncommand: {kind: sine, frequency_hz: 1e308}", "command.frequency_hz: 1e+308 Hz is not below"),
    ("controller: {kind: mfc}\nactuator: {omega: 1e308}", "actuator.omega: the actuator's fastest pole"),
    ('controller: {kind: mfc}\noutput: {dir: "a\\0b"}', "output.dir: must be a directory name"),
])
def test_what_would_fail_in_the_run_is_refused_by_the_validator(tmp_path, text, field):
    message = _error(tmp_path, "name: x\n" + text + "\n")
    assert f"{tmp_path / 'bad.yaml'}: {field}" in message and "Fix: " in message


def test_a_name_too_long_for_a_file_name_is_refused(tmp_path):
    message = _error(tmp_path, "name: " + "n" * 240 + "\ncontroller: {kind: mfc}\n")
    assert message.startswith(f"{tmp_path / 'bad.yaml'}: name: string should have at most 100 characters, got 'nnnn")
    assert message.endswith("Fix: use a short name of letters, digits, '_', '-' or '.'.") and len(message) < 400


@pytest.mark.parametrize("text, fields, estimate", [
    ("duration: 3000\noutput: {decimate: 1}", "duration, plant_step, output.decimate",
     "about 3.36 GB (3e+07 rows x 14 columns of traces)"),
    ("plant_step: 1.0e-9\nsample_time: 1.0e-9\nduration: 0.2\noutput: {decimate: 1}",
     "duration, plant_step, output.decimate", "about 22.4 GB (2e+08 rows x 14 columns of traces)"),
    ("disturbance: {kind: filtered_gust, grid: 1.0e-8}", "disturbance.grid, disturbance.peak_window",
     "about 120 GB (its disturbance table of 5e+09 samples)"),
    ("disturbance: {kind: filtered_gust, peak_window: 1.0e9}", "disturbance.grid, disturbance.peak_window",
     "about 2.4 TB (its disturbance table of 1e+11 samples)"),
])
def test_memory_is_estimated_before_allocating_and_the_limit_can_be_raised(tmp_path, text, fields, estimate):
    message = _error(tmp_path, "name: x\ncontroller: {kind: mfc}\n" + text + "\n")
    assert message.startswith(f"{tmp_path / 'bad.yaml'}: {fields}: the run would hold {estimate}, more than "
                              "limits.memory_mb (2048 MiB). Fix: ")
    assert message.endswith("or raise the limit with --set limits.memory_mb=N.")


def test_raising_the_memory_limit_admits_the_run_and_does_not_change_its_identity(tmp_path):
    from fsmrac_cli.config import footprint

    (tmp_path / "big.yaml").write_text("name: x\ncontroller: {kind: mfc}\nduration: 3000\noutput: {decimate: 1}\n")
    scenario = load_scenario(tmp_path / "big.yaml", ["limits.memory_mb=4000"])
    estimate = footprint(scenario)
    assert (estimate["rows"], estimate["columns"], estimate["file_bytes"]) == (30_000_001, 14, 8 * 30_000_001 * 13)
    small = load_scenario(tmp_path / "big.yaml", ["limits.memory_mb=4000", "duration=1", "limits.steps=100000"])
    assert small.identity() == load_scenario(tmp_path / "big.yaml", ["duration=1"]).identity()
