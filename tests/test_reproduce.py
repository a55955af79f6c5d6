"""fsmrac reproduce --quick: every SPEC §5 experiment gets a section, a picture and verdicts."""

import re

from typer.testing import CliRunner

from fsmrac_cli.cli import app

runner = CliRunner()

SPEC_FIGURES = ["2.2", "2.5", "2.7", "2.11", "2.13", "2.15", "2.17", "2.19", "2.20", "3.2", "3.3", "3.4", "4.2", "4.3",
                "4.5", "4.6", "4.7", "4.8", "4.9", "4.10", "4.11", "4.12", "4.13"]


def test_quick_reproduction_covers_every_experiment(tmp_path):
    result = runner.invoke(app, ["reproduce", "--quick", "--out", str(tmp_path), "--no-progress"])
    assert result.exit_code == 0, result.output
    report = (tmp_path / "REPRODUCTION.md").read_text()
    headings = re.findall(r"^## Figure ([\d., ]+):", report, flags=re.M)
    covered = {f.strip() for h in headings for f in h.split(",")}
    assert set(SPEC_FIGURES) <= covered
    for figure in SPEC_FIGURES:
        assert (tmp_path / f"fig_{figure.replace('.', '_')}.png").exists(), figure
    verdicts = re.findall(r"\*\*(holds|does not hold|cannot tell)\*\* —", report)
    assert len(verdicts) >= 20
    for image in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", report):
        assert (tmp_path / image).exists(), image
    # the leakage question is settled by measurement
    assert "diverges at 0.45 s (step)" in report  # stopped when |aileron| passes 90 deg
