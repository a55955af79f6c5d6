"""fsmrac reproduce --quick: every SPEC §5 experiment gets a section, a picture and
verdicts; claims a reading can change carry a reading x result table."""

import re

import pytest
from typer.testing import CliRunner

from fsmrac_cli.cli import app
from fsmrac_cli.reproduce import FAILS, HOLDS, UNSURE, overall

runner = CliRunner()

SPEC_FIGURES = ["2.2", "2.5", "2.7", "2.11", "2.13", "2.15", "2.17", "2.18", "2.19", "2.20", "3.2", "3.3", "3.4", "4.2",
                "4.3", "4.5", "4.6", "4.7", "4.8", "4.9", "4.10", "4.11", "4.12", "4.13"]
VERDICT = r"\*\*(holds|does not hold|cannot tell|depends on [^*]+)\*\* —"


def test_quick_reproduction_covers_every_experiment(tmp_path):
    from fsmrac_cli.plotting import recording
    from test_figures import UNITLESS, look

    with recording() as figures:
        result = runner.invoke(app, ["reproduce", "--quick", "--out", str(tmp_path), "--no-progress"])
    assert result.exit_code == 0, result.output
    for _, figure in figures:  # the look test over every figure of the report
        look(figure, unitless=UNITLESS)
    report = (tmp_path / "REPRODUCTION.md").read_text()
    headings = re.findall(r"^## Figure ([\d., ]+):", report, flags=re.M)
    covered = {f.strip() for h in headings for f in h.split(",")}
    assert set(SPEC_FIGURES) <= covered
    for figure in SPEC_FIGURES:
        assert (tmp_path / f"fig_{figure.replace('.', '_')}.png").exists(), figure
    assert len(re.findall(VERDICT, report)) >= 22
    for image in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", report):
        assert (tmp_path / image).exists(), image
    # the leakage question is settled by measurement: the number, not the sentence (the as-printed law diverges
    # at 0.4522 s when |aileron| passes simulation.max_aileron_deg, configs/ci/fsmrac_as_written_diverges.yaml); the unstable pair is printed with its own imaginary part
    step, sine = map(float, re.search(r"diverges at ([\d.]+) s \(step\) and ([\d.]+) s \(sine\)", report).groups())
    assert step == pytest.approx(0.4522, abs=0.006) and 0.0 < sine < 50.0
    assert "+7.57 +- 32.6j 1/s" in report and "40.1j" not in report
    # reading tables: every gust shape, both update laws, every noise reading
    for row in ("| lowpass | sigma form |", "| resonant | (4.29) as printed |", "| bandpass | sigma form |",
                "| density | resonant |", "| fixed_rate | lowpass |", "| diagnostic: noise off | bandpass |"):
        assert row in report, row
    # the per-part check of Figure 4.9's limit claim, the gust study and the closing note
    assert "| gust shape | diverged at 8-20 Hz | lowest stable (Hz), per seed |" in report
    assert "## Gust-spectrum study" in report and (tmp_path / "gust_spectrum.png").exists()
    assert "crossover" in report
    assert "## Verdicts that changed since the previous report" in report


def test_overall_verdict_names_the_readings_it_depends_on():
    assert overall([("lowpass", HOLDS), ("resonant", HOLDS)], "gust shape") == HOLDS
    assert overall([("lowpass", FAILS), ("resonant", FAILS), ("(4.29) as printed, lowpass", HOLDS)], "gust shape") == FAILS
    assert overall([("lowpass", FAILS), ("resonant", HOLDS), ("bandpass", HOLDS)], "gust shape") == \
        "depends on gust shape: holds under resonant, bandpass"
    assert overall([("lowpass", FAILS), ("resonant", UNSURE)], "gust shape") == UNSURE
    two = [(("per_sample", "lowpass"), FAILS), (("per_sample", "resonant"), FAILS),
           (("density", "lowpass"), HOLDS), (("density", "resonant"), HOLDS),
           (("diagnostic: noise off", "lowpass"), FAILS)]
    assert overall(two, "noise reading / gust shape") == "depends on noise reading: holds under density"
    mixed = [(("per_sample", "lowpass"), FAILS), (("density", "lowpass"), HOLDS), (("density", "resonant"), FAILS)]
    assert overall(mixed, "noise reading / gust shape") == \
        "depends on noise reading / gust shape: holds under density + lowpass"
