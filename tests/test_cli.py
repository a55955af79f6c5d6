"""The command line: exit codes, JSON output, error messages, nothing written on bad input."""

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from fsmrac_cli.cli import app

from conftest import CONFIGS

runner = CliRunner()
SHORT = ["--set", "duration=1.0"]


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_run_ok_json_and_files(tmp_path):
    result = invoke("run", CONFIGS / "challenge.yaml", *SHORT, "--out", tmp_path, "--json")
    assert result.exit_code == 0, result.output
    payload = json.loads(result.stdout)
    assert payload["status"] == "ok" and payload["diverged_at"] is None
    assert Path(payload["file"]) == tmp_path / "challenge.h5"
    assert set(payload["metrics"]) >= {"rms_error_deg", "max_error_deg", "rms_aileron_deg", "rms_estimation_error"}
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["challenge.h5", "challenge_aileron.png", "challenge_disturbance.png",
                     "challenge_roll_angle.png", "challenge_tracking_error.png", "challenge_weights.png"]


def test_run_table_and_no_plots(tmp_path):
    result = invoke("run", CONFIGS / "mfc_challenge_step.yaml", *SHORT, "--out", tmp_path, "--no-plots")
    assert result.exit_code == 0, result.output
    assert "rms_error_deg" in result.stdout and "status ok" in result.stdout
    assert [p.name for p in tmp_path.iterdir()] == ["mfc_challenge_step.h5"]


def test_run_diverged_exits_1(tmp_path):
    result = invoke("run", CONFIGS / "fsmrac_challenge_step_as_written.yaml", "--set", "duration=3",
                    "--out", tmp_path, "--json", "--no-plots")
    assert result.exit_code == 1
    payload = json.loads(result.stdout)
    assert payload["status"] == "diverged" and 0.4 < payload["diverged_at"] < 3.0


def test_bad_input_exits_2_and_writes_nothing(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\ncontroller: {kind: fsmrac, gamma: -1}\noutput: {dir: out}\n")
    result = invoke("run", bad, "--out", tmp_path / "out")
    assert result.exit_code == 2
    assert "controller.gamma" in result.stderr and "got -1" in result.stderr and "Fix:" in result.stderr
    assert not (tmp_path / "out").exists()


def test_bad_override_exits_2(tmp_path):
    result = invoke("run", CONFIGS / "challenge.yaml", "--set", "controller.N=0", "--out", tmp_path)
    assert result.exit_code == 2
    assert "controller.N: input should be greater than or equal to 1, got 0" in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_missing_file_exits_2(tmp_path):
    result = invoke("run", tmp_path / "none.yaml")
    assert result.exit_code == 2
    assert "no such file" in result.stderr


def test_unwritable_output_exits_2(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    result = invoke("run", CONFIGS / "challenge.yaml", *SHORT, "--out", blocker / "sub")
    assert result.exit_code == 2
    assert f"{blocker / 'sub'}: output directory is not writable" in result.stderr
    assert "Fix:" in result.stderr


def test_validate(tmp_path):
    result = invoke("validate", *sorted(CONFIGS.glob("*.yaml")))
    assert result.exit_code == 0, result.output
    assert result.stdout.count("ok: ") == len(list(CONFIGS.glob("*.yaml")))
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: b\ncontroller: {kind: mfx}\n")
    result = invoke("validate", CONFIGS / "challenge.yaml", bad)
    assert result.exit_code == 2
    assert "did you mean 'mfc'?" in result.stderr


def test_design_json_numbers():
    result = invoke("design", CONFIGS / "mfc_challenge_step.yaml", "--json")
    assert result.exit_code == 0
    design = json.loads(result.stdout)
    assert design["K"][0][0] == pytest.approx(20.87, abs=0.01)
    assert design["K"][0][8] == pytest.approx(-31.62, abs=0.01)
    result = invoke("design", CONFIGS / "challenge.yaml", "--json")
    design = json.loads(result.stdout)
    assert design["PB"] == pytest.approx([884.0722, 0.03125], rel=1e-5)
    assert design["Kr"][0] == pytest.approx([0.5656, 0.16])
    assert len(design["basis"]) == 21
    text = invoke("design", CONFIGS / "challenge.yaml")
    assert text.exit_code == 0 and "PB" in text.stdout and "P =" in text.stdout


def test_compare(tmp_path):
    for name in ("mfc_challenge_step", "challenge"):
        assert invoke("run", CONFIGS / f"{name}.yaml", *SHORT, "--out", tmp_path, "--no-plots").exit_code == 0
    out = tmp_path / "cmp.png"
    result = invoke("compare", tmp_path / "mfc_challenge_step.h5", tmp_path / "challenge.h5", "--out", out)
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    bad = invoke("compare", tmp_path / "missing.h5", "--out", out)
    assert bad.exit_code == 2


def test_help_lists_commands():
    import re

    result = invoke("--help")
    assert result.exit_code == 0
    listing = result.stdout.split("Commands:", 1)[1]
    commands = re.findall(r"^  ([a-z]+)  +\S", listing, flags=re.M)  # the first word of each command line
    assert set(commands) >= {"run", "validate", "design", "compare", "sweep", "batch", "analyze", "rejection",
                             "fourier", "reproduce"}
    assert len(commands) == len(set(commands))
    version = invoke("--version")
    assert version.exit_code == 0 and version.stdout.strip() == "fsmrac 0.1.0"


def test_progress_bar_only_on_a_terminal_and_after_a_second(monkeypatch):
    import sys

    from fsmrac_cli.cli import progress

    clock = [100.0]
    monkeypatch.setattr(progress.time, "perf_counter", lambda: clock[0])
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False, raising=False)
    quiet = progress.RunProgress("x", enabled=True)
    clock[0] += 5.0
    quiet(0.5)
    assert quiet.bar is None  # not a terminal
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    off = progress.RunProgress("x", enabled=False)  # --no-progress
    clock[0] += 5.0
    off(0.5)
    assert off.bar is None
    bar = progress.RunProgress("x", enabled=True)
    clock[0] += 0.5
    bar(0.1)
    assert bar.bar is None  # runs shorter than a second show nothing
    clock[0] += 1.0
    bar(0.6)
    assert bar.bar is not None
    bar.close()
