"""The rules of ``fsmrac study laws`` (no simulation: rows made by hand)."""

import math

from fsmrac_cli.studies.laws import LAWS, TUNINGS, choose, law_path, stability_edge


def _row(gamma, other, status="ok", rms=1.0):
    return {"point": {"controller.gamma": gamma, "controller.update.sigma_e": other}, "status": status,
            "rms_error_deg": rms if status == "ok" else math.nan}


AXES = (("controller.gamma", (1.0, 3.0, 10.0)), ("controller.update.sigma_e", (0.1,)))


def test_choose_keeps_one_grid_step_from_the_edge_and_never_the_top():
    rows = [_row(1.0, 0.1, rms=3.0), _row(3.0, 0.1, rms=2.0), _row(10.0, 0.1, "diverged")]
    # 3 has an unstable neighbour above; 10 is unstable: only 1 qualifies
    assert choose(rows, AXES) == {"point": {"controller.gamma": 1.0, "controller.update.sigma_e": 0.1},
                                  "rms_error_deg": 3.0}
    rows[-1] = _row(10.0, 0.1, rms=0.5)
    # everything stable: 3 (neighbour 10 stable) beats 1; 10 is the top of the grid and is never taken
    assert choose(rows, AXES)["point"]["controller.gamma"] == 3.0


def test_choose_needs_every_tuning_seed_stable_and_averages_them():
    rows = [_row(1.0, 0.1, rms=2.0), _row(1.0, 0.1, rms=4.0), _row(3.0, 0.1, rms=1.0), _row(3.0, 0.1, rms=1.0),
            _row(10.0, 0.1, rms=0.5), _row(10.0, 0.1, "diverged")]
    # 10 fails on one seed, so 3 (its neighbour below) is out too; 1 is stable on both seeds
    chosen = choose(rows, AXES)
    assert chosen["point"]["controller.gamma"] == 1.0 and chosen["rms_error_deg"] == 3.0
    assert choose([_row(1.0, 0.1, "diverged")], AXES) is None


def test_stability_edges():
    rows = [{"point": {"k": v}, "status": s} for v, s in ((1, "diverged"), (2, "ok"), (3, "diverged"), (4, "ok"),
                                                          (5, "ok"))]
    assert stability_edge(rows, "k", lowest=True) == 4    # lowest value from which every higher one is stable
    assert stability_edge(rows, "k", lowest=False) is None  # the smallest value already fails
    rows[0]["status"] = "ok"
    assert stability_edge(rows, "k", lowest=False) == 2


def test_every_law_and_tuning_has_its_config():
    for law in LAWS:
        assert law_path(law).exists(), law
    assert {t.law for t in TUNINGS} <= set(LAWS)
