"""The rules of ``fsmrac study laws`` (protocol, tuning rule, grid extension, statistics), and the
quick study end to end (small, cached runs reused)."""

import math

import pytest

from fsmrac_cli.errors import ConfigError
from fsmrac_cli.studies.laws import PROTOCOL, QUICK_OUT, FULL_OUT, default_out, load_protocol
from fsmrac_cli.studies.laws.protocol import (Axis, Constraints, Law, PointScore, choose, edges, extend, extensions,
                                              nearest, overrides, points)
from fsmrac_cli.studies.laws.statistics import (flips, kendall_tau, paired, quantile, ranking, sign_test_ranks,
                                                summarise, wilson, worst_counted)

from conftest import CONFIGS

C = Constraints(diverged_tuning_runs=0, delay_margin_s=0.01, rms_factor=2.0, max_command_gap_deg=5.0)


def _score(rms, diverged=0, delay_ok=True, gap=1.0):
    return PointScore(16, diverged, delay_ok, rms if not diverged else math.nan, gap)


# ---------------------------------------------------------------------------
# protocol
# ---------------------------------------------------------------------------
def test_every_law_config_is_in_the_study_and_seeds_are_disjoint():
    protocol = load_protocol()
    names = {law.name for law in protocol.laws}
    files = {p.stem for p in (CONFIGS / "laws").glob("*.yaml")} - {"chowdhary_cl"}
    assert names == files
    assert [law.name for law in protocol.laws[:4]] == ["mfc", "mrac", "fsmrac", "mrac_hedging"]  # thesis first
    assert all(law.thesis for law in protocol.laws[:4]) and not protocol.law("rbf_emod").thesis
    assert len(protocol.tuning_seeds) >= 16 and len(protocol.evaluation_seeds) >= 32
    assert not set(protocol.tuning_seeds) & set(protocol.evaluation_seeds)
    assert protocol.constraints.delay_margin_s == 0.01 and protocol.constraints.max_command_gap_deg == 5.0
    assert {"challenge", "gust_resonant", "gust_bandpass", "dryden", "flight", "command_20", "wing_rock"} <= set(
        protocol.scenarios)
    flight = protocol.scenarios["flight"][1]
    assert flight == {"actuator.limit_deg": 25.0, "actuator.rate_limit_deg_s": 60.0, "delay.command": 0.01}
    assert all(law.axes for law in protocol.laws)  # every law is tuned, the thesis's too


def test_quick_protocol_is_small_and_the_default_outputs_differ():
    quick = load_protocol(quick=True)
    assert quick.duration == 5.0 and len(quick.tuning_seeds) == 2 and len(quick.evaluation_seeds) == 3
    assert all(len(a.values) <= 3 for law in quick.laws for a in law.axes)
    assert default_out(True) == QUICK_OUT != FULL_OUT == default_out(False)


def test_a_law_outside_the_protocol_gets_the_default_grid(tmp_path):
    laws = tmp_path / "laws"
    (laws / "study").mkdir(parents=True)
    (laws / "new_law.yaml").write_text("extends: ../base.yaml\nname: x\ncontroller: {kind: mrac, gamma: 4.0}\n")
    text = PROTOCOL.read_text().replace("reference: fsmrac", "reference: new_law").replace(
        "thesis: [mfc, mrac, fsmrac, mrac_hedging]", "thesis: []")
    text = text[:text.index("laws:                      #")] + "laws: {}\n"
    (laws / "study" / "protocol.yaml").write_text(text)
    (tmp_path / "base.yaml").write_text((CONFIGS / "base.yaml").read_text())
    protocol = load_protocol(laws / "study" / "protocol.yaml")
    (law,) = protocol.laws
    assert law.axes == (Axis("controller.gamma", (0.4, 1.2, 4.0, 12.0, 40.0)),)
    assert "default grid" in law.why


def test_overlapping_seeds_are_refused_with_the_fix(tmp_path):
    path = tmp_path / "protocol.yaml"
    path.write_text(PROTOCOL.read_text().replace("seeds: \"100:116\"", "seeds: \"20:36\""))
    with pytest.raises(ConfigError, match="share seed 20.*Fix: disjoint"):
        load_protocol(path, config_dir=CONFIGS / "laws")
    path.write_text(PROTOCOL.read_text().replace("budget: 24", "budget: -1"))
    with pytest.raises(ConfigError, match=r"tuning\.budget"):
        load_protocol(path, config_dir=CONFIGS / "laws")


def test_an_index_axis_rebuilds_the_list_key():
    law = load_protocol().law("mfc")
    fixed = overrides(law, (3.0, 300.0))
    assert fixed == {"controller.Qz": [0.1, 100, 1, 1, 300.0, 3.0]}


# ---------------------------------------------------------------------------
# the rule and the extension
# ---------------------------------------------------------------------------
def test_choose_takes_the_best_feasible_point_only():
    scores = {(1.0,): _score(3.0), (3.0,): _score(2.0), (10.0,): _score(0.5, diverged=1),
              (30.0,): _score(0.4, delay_ok=False), (100.0,): _score(0.3, gap=6.0)}
    assert choose(scores, C) == (3.0,)
    assert scores[(10.0,)].failures(C) == ["1 of 16 diverged"]
    assert scores[(30.0,)].failures(C) == ["delay margin < 10 ms"]
    assert scores[(100.0,)].failures(C) == ["RMS(uc − u) 6 > 5 deg"]
    assert choose({(1.0,): _score(1.0, diverged=2)}, C) is None


def test_edges_and_geometric_extension():
    axes = (Axis("g", (1.0, 3.0, 10.0)), Axis("s", (0.01, 0.1, 1.0)))
    assert edges(axes, (3.0, 0.01)) == [(1, -1)]
    assert edges(axes, (10.0, 0.1)) == [(0, +1)]
    assert edges(axes, (3.0, 0.1)) == []
    new = extend(axes, [(0, +1), (1, -1)])
    assert new[0].values == (1.0, 3.0, 10.0, 33.33) and new[1].values == (0.001, 0.01, 0.1, 1.0)


def test_extension_stops_at_interior_and_at_the_budget():
    axes = (Axis("g", (1.0, 3.0, 10.0)), Axis("s", (0.1, 1.0)))
    assert extensions(axes, (3.0, 0.1), 6, 24) is not None  # s on its low edge
    assert extensions((Axis("g", (1.0, 3.0, 10.0)),), (3.0,), 3, 24) is None  # interior
    # both edges would give 4 x 3 = 12 > budget 9: the first axis alone, 4 x 2 = 8
    new = extensions(axes, (10.0, 0.1), 6, 9)
    assert new is not None and len(points(new)) == 8 and new[1] == axes[1]
    assert extensions(axes, (10.0, 0.1), 6, 6) is None  # budget spent
    assert extensions(axes, None, 6, 24) is None


def test_nearest_to_feasible_points_the_way():
    scores = {(1.0,): _score(1.0, gap=7.0), (3.0,): _score(1.0, gap=9.0), (10.0,): _score(1.0, diverged=3, gap=20.0)}
    assert choose(scores, C) is None and nearest(scores, C) == (1.0,)


# ---------------------------------------------------------------------------
# statistics
# ---------------------------------------------------------------------------
def test_wilson_interval_reference_values():
    low, high = wilson(29, 32)
    assert low == pytest.approx(0.7578, abs=1e-4) and high == pytest.approx(0.9676, abs=1e-4)
    assert wilson(32, 32)[1] == 1.0 and wilson(32, 32)[0] == pytest.approx(0.8928, abs=1e-4)
    assert wilson(0, 16)[0] == 0.0


def test_sign_test_ranks_reference_values():
    # binomial(32, 1/2): P(B <= 9) = 0.0100, P(B <= 10) = 0.0251 > 0.025 -> k = 10
    assert sign_test_ranks(32) == 10
    assert sign_test_ranks(16) == 4 and sign_test_ranks(5) is None


def _rows(values):
    return [{"seed": i, "status": "ok" if math.isfinite(v) else "diverged", "rms_error_deg": v}
            for i, v in enumerate(values)]


def test_a_diverged_run_counts_as_worst():
    rows = _rows([1.0] * 28 + [math.inf] * 4)
    assert quantile(worst_counted(rows), 0.5) == 1.0 and math.isinf(quantile(worst_counted(rows), 0.9))
    s = summarise(rows)
    assert (s.ok, s.n, s.stable_mean) == (28, 32, 1.0)
    # the 90th percentile is the 29th of 32 ordered runs: 3 diverged runs leave it finite, 4 do not
    assert summarise(_rows([0.5] * 29 + [math.inf] * 3)).p90 == 0.5
    assert math.isinf(summarise(_rows([0.5] * 28 + [math.inf] * 4)).p90)


def test_paired_verdicts():
    ref = _rows([2.0 + 0.01 * i for i in range(32)])
    better = _rows([1.0 + 0.02 * i for i in range(32)])
    tie = _rows([2.0 + 0.01 * i + (0.05 if i % 2 else -0.05) for i in range(32)])
    assert paired(better, ref).verdict == "better" and paired(ref, better).verdict == "worse"
    assert paired(tie, ref).verdict == "tie"
    diverging = _rows([0.1] * 16 + [math.inf] * 16)  # better on half, diverged on half: no verdict of better
    assert paired(diverging, ref).verdict != "better"
    one = paired(_rows([1.0]), _rows([2.0]))
    assert (one.n, one.median, one.verdict) == (1, -1.0, "better")


def test_ranking_orders_by_median_with_failures_and_agreement():
    ref = _rows([2.0] * 32)
    ranks = ranking({"ref": ref, "a": _rows([1.0] * 32), "b": _rows([0.5] * 15 + [math.inf] * 17)}, "ref")
    assert [r["entry"] for r in ranks] == ["a", "ref", "b"]  # b diverges on most seeds: median infinite
    assert ranks[1]["paired"] is None
    assert kendall_tau(["a", "b", "c"], ["a", "b", "c"]) == 1.0 and kendall_tau(["a", "b"], ["b", "a"]) == -1.0
    assert flips({"x": {"s1": "better", "s2": "worse"}, "y": {"s1": "tie", "s2": "better"}}) == {"x": ["better", "worse"]}


# ---------------------------------------------------------------------------
# the command: a quick run never overwrites the full report
# ---------------------------------------------------------------------------
def _invoke(*args):
    from typer.testing import CliRunner

    from fsmrac_cli.cli import app

    return CliRunner().invoke(app, [str(a) for a in args])


def test_quick_writes_elsewhere_by_default(monkeypatch, tmp_path):
    import fsmrac_cli.studies.laws as study

    calls = []

    def fake(out, **options):
        calls.append((out, options["quick"]))
        return out / "LAWS.md"

    monkeypatch.setattr(study, "study_laws", fake)
    assert _invoke("study", "laws", "--quick").exit_code == 0
    assert _invoke("study", "laws").exit_code == 0
    assert _invoke("study", "laws", "--quick", "--out", tmp_path).exit_code == 0
    from pathlib import Path

    assert calls == [(Path("results/laws-quick"), True), (Path("results/laws"), False), (tmp_path, True)]


def test_a_bad_protocol_exits_2_and_writes_nothing(tmp_path):
    bad = tmp_path / "protocol.yaml"
    bad.write_text(PROTOCOL.read_text().replace("max_command_gap_deg: 5.0", "max_command_gap_deg: -5.0"))
    out = tmp_path / "out"
    result = _invoke("study", "laws", "--quick", "--out", out, "--protocol", bad)
    assert result.exit_code == 2
    assert "constraints.max_command_gap_deg" in result.output and "Fix:" in result.output
    assert not out.exists()


# ---------------------------------------------------------------------------
# the quick study end to end, on three laws
# ---------------------------------------------------------------------------
def test_quick_study_end_to_end_and_cached(tmp_path):
    from fsmrac_cli.studies.laws import study_laws

    names = {p.stem for p in (CONFIGS / "laws").glob("*.yaml")}
    keep = {"mrac", "fsmrac", "l1"}
    text = PROTOCOL.read_text().replace("skip: [chowdhary_cl]", f"skip: [{', '.join(sorted(names - keep))}]")
    text = text.replace("thesis: [mfc, mrac, fsmrac, mrac_hedging]", "thesis: [mrac, fsmrac]")
    protocol = tmp_path / "protocol.yaml"
    protocol.write_text(text)
    out = tmp_path / "out"
    logs = []
    path = study_laws(out, workers=2, quick=True, log=logs.append, protocol_path=protocol)
    report = path.read_text()
    for heading in ("## What holds across the scenarios", "## Protocol", "## How the gains were chosen",
                    "## Trade-offs", "## Scenario matrix: rankings", "### flight-realistic",
                    "## L1 at the thesis's sample time", "**Quick run**"):
        assert heading in report, heading
    for figure in ("laws_tradeoff_delay.png", "laws_tradeoff_activity.png", "laws_scenarios.png"):
        assert (out / figure).stat().st_size > 10_000, figure
    # the thesis laws twice, the others once; the reference named in the paired column
    assert "MRAC (thesis), thesis gains" in report and "MRAC (thesis), tuned" in report
    assert "difference to **FS-MRAC (thesis, σ leakage), thesis gains**" in report
    # flight-realistic: the limits engage (a saturated fraction above 0 in the last column)
    flight = report[report.index("### flight-realistic"):].split("\n\n")[1].splitlines()[2:]
    assert any(float(line.rstrip(" |").rsplit("|", 1)[1]) > 0 for line in flight)
    # a rerun reads every run back
    logs.clear()
    study_laws(out, workers=2, quick=True, log=logs.append, protocol_path=protocol)
    counted = [line for line in logs if "runs to do" in line]
    assert counted and all(" 0 runs to do" in line for line in counted)
    assert not any("delay margins at" in line for line in logs)  # the trade-off margins cached too


def test_a_change_to_the_study_code_keeps_the_run_identity(monkeypatch):
    from pathlib import Path

    from fsmrac_cli.simulation import engine

    real = Path.read_bytes

    def identity(changed: str) -> str:
        def read(path):
            data = real(path)
            return data + b"# changed" if changed in path.parts else data

        monkeypatch.setattr(engine, "_CODE_IDENTITY", [])
        monkeypatch.setattr(Path, "read_bytes", read)
        try:
            return engine.code_identity()
        finally:
            monkeypatch.setattr(Path, "read_bytes", real)

    base = identity("<nothing>")
    assert identity("studies") == base  # report code: complete runs stay valid
    assert identity("simulation") != base  # run code: every run again
