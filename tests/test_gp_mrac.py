"""GP-MRAC (Chowdhary, Kingravi, How & Vela, IEEE TNNLS 2015): the compiled sparse online GP of
fsmrac_cli/controllers/gp.py against the NumPy reference of tests/reference_gp.py on the record of
closed-loop runs, the compiled helper's exact properties (full GP regression, budget, deletion,
repeated points), composition with other basis parts, and bad input."""

import sys

import numpy as np
import pytest

from fsmrac_cli.controllers.gp import HELPER
from fsmrac_cli.errors import ConfigError
from fsmrac_cli.running import prepare, runner, simulate
from fsmrac_cli.simulation import engine, generator

from conftest import make
from reference_gp import SparseOnlineGP, replay


def _compiled():
    """The helper functions the kernels call: their module, which every GP kernel of the separate
    rounding imports (called from Python, with no caller's fastmath flags to inherit)."""
    digest, source = generator.helper_module(HELPER, fused=False)
    module, _ = engine.load_generated(source, digest, generator.HELPER_PREFIX)
    return module.gp_update, module.gp_mean


GP_UPDATE, GP_MEAN = _compiled()


def test_every_gp_kernel_calls_the_one_compiled_helper_of_its_rounding():
    """Two structures with a GP part: their kernels import the same compiled functions (one compile
    of the update, whatever the laws around it); a fused kernel imports another module, since a
    helper numba compiles for a fused caller inherits its fastmath flags."""
    part = {"kind": "gp", "budget": 10, "bandwidth": [0.002, 0.01]}
    separate = {"fused_multiply_add": False}
    kernels = [runner.run_data(prepare(make(simulation=rounding, controller=law))).compiled
               for rounding in (separate, {})
               for law in ({"kind": "adaptive", "gamma": 0.0, "basis": [part]},
                           {"kind": "adaptive", "gamma": 0.001, "basis": ["bias", part]})]
    assert len({compiled.path for compiled in kernels}) == 4
    modules = [sys.modules[compiled.path.stem] for compiled in kernels]
    for module in modules[:2]:
        assert module.gp_update is GP_UPDATE and module.gp_mean is GP_MEAN
    assert modules[2].gp_update is modules[3].gp_update and modules[2].gp_update is not GP_UPDATE
    assert all("def gp_update" not in compiled.source for compiled in kernels)


class Compiled:
    """The compiled helper driven point by point, its state as the kernel holds it."""

    def __init__(self, budget, width, noise, tol, delete="score", inverse="exact"):
        cap = budget + 1
        self.budget, self.cap = budget, cap
        self.args = (1.0 / width ** 2, 1.0 / width ** 2, noise, tol, delete == "oldest", inverse == "exact")
        self.bv, self.alpha = np.zeros(2 * cap), np.zeros(cap)
        self.c, self.q, self.k = np.zeros(cap * cap), np.zeros(cap * cap), np.zeros(cap * cap)
        self.stamp = np.zeros(cap)
        self.work = [np.zeros(cap) for _ in range(4)]
        self.n, self.count = 0, 0.0

    def update(self, x, y):
        iw0, iw1, noise, tol, oldest, exact = self.args
        self.n, self.gamma, self.s2 = GP_UPDATE(self.bv, self.alpha, self.c, self.q, self.k, self.stamp, *self.work,
                                                self.n, self.budget, x[0], x[1], y, iw0, iw1, noise, tol, oldest,
                                                exact, self.count)
        self.count += 1.0

    def mean(self, x):
        return GP_MEAN(self.bv, self.alpha, self.n, x[0], x[1], self.args[0], self.args[1])

    def points(self):
        return self.bv[:2 * self.n].reshape(-1, 2)


def _gram(a, b, width):
    d = a[:, None, :] - b[None, :, :]
    return np.exp(-0.5 * (d * d).sum(-1) / width ** 2)


TOY_X = np.array([[0.0, 0.0], [0.5, -0.2], [-0.4, 0.3], [0.9, 0.8], [-1.0, -0.7], [0.2, 1.1], [1.3, -0.9]])
TOY_Y = np.sin(TOY_X[:, 0]) + 0.5 * TOY_X[:, 1] ** 2


@pytest.mark.parametrize("inverse", ["exact", "rank_one"])
@pytest.mark.parametrize("noise", [0.01, 0.3])
def test_tolerance_zero_and_a_large_budget_is_the_full_gp_regression(inverse, noise):
    width = 0.6
    gp = Compiled(20, width, noise, 0.0, inverse=inverse)
    ref = SparseOnlineGP(20, (width, width), noise, 0.0, inverse=inverse)
    for x, y in zip(TOY_X, TOY_Y):
        gp.update(x, y)
        ref.update(x, y)
    assert gp.n == len(TOY_X)
    np.testing.assert_array_equal(gp.points(), TOY_X)
    k = _gram(TOY_X, TOY_X, width)
    closed = k @ np.linalg.solve(k + noise * np.eye(len(TOY_X)), TOY_Y)
    means = np.array([gp.mean(x) for x in TOY_X])
    np.testing.assert_allclose(means, closed, rtol=0, atol=1e-9)
    np.testing.assert_allclose([ref.mean(x) for x in TOY_X], closed, rtol=0, atol=1e-9)
    # the posterior variance of the last point before its update is the GP's at that point
    n = len(TOY_X) - 1
    k6 = _gram(TOY_X[:n], TOY_X[n:], width)[:, 0]
    s2 = 1.0 - k6 @ np.linalg.solve(_gram(TOY_X[:n], TOY_X[:n], width) + noise * np.eye(n), k6)
    assert gp.s2 == pytest.approx(s2, abs=1e-12)
    # Q is K^-1 of the dictionary
    np.testing.assert_allclose(gp.q.reshape(21, 21)[:7, :7] @ k, np.eye(7), rtol=0, atol=1e-9)


def test_a_repeated_point_is_projected_and_the_mean_is_the_full_gp_with_the_repeat():
    width, noise = 0.6, 0.1
    gp = Compiled(20, width, noise, 1e-6)
    for x, y in zip(TOY_X, TOY_Y):
        gp.update(x, y)
    gp.update(TOY_X[2], 0.7)   # the same input again, another target
    assert gp.n == len(TOY_X) and abs(gp.gamma) < 1e-12
    x_all, y_all = np.vstack([TOY_X, TOY_X[2:3]]), np.append(TOY_Y, 0.7)
    k = _gram(x_all, x_all, width)
    closed = k @ np.linalg.solve(k + noise * np.eye(len(y_all)), y_all)
    np.testing.assert_allclose([gp.mean(x) for x in TOY_X], closed[:-1], rtol=0, atol=1e-9)


@pytest.mark.parametrize("inverse", ["exact", "rank_one"])
def test_the_oldest_rule_keeps_the_last_budget_points(inverse):
    rng = np.random.default_rng(4)
    xs = rng.uniform(-3, 3, size=(40, 2))
    gp = Compiled(6, 0.5, 0.1, 0.0, delete="oldest", inverse=inverse)
    for x in xs:
        gp.update(x, float(np.sin(x[0])))
        assert gp.n <= 6
    assert sorted(map(tuple, gp.points())) == sorted(map(tuple, xs[-6:]))
    q = gp.q.reshape(7, 7)[:6, :6]
    np.testing.assert_allclose(q @ _gram(gp.points(), gp.points(), 0.5), np.eye(6), rtol=0, atol=1e-9)


def test_the_score_rule_drops_the_least_score_and_never_exceeds_the_budget():
    rng = np.random.default_rng(5)
    xs = rng.uniform(-2, 2, size=(60, 2))
    gp = Compiled(8, 0.7, 0.05, 1e-3)
    ref = SparseOnlineGP(8, (0.7, 0.7), 0.05, 1e-3)
    for x in xs:
        gp.update(x, float(np.cos(x[1]) + x[0]))
        ref.update(x, float(np.cos(x[1]) + x[0]))
        assert gp.n <= 8 and gp.n == len(ref.alpha)
        np.testing.assert_allclose(gp.mean([0.1, -0.2]), ref.mean([0.1, -0.2]), rtol=0, atol=1e-9)
    assert sorted(map(tuple, gp.points())) == sorted(map(tuple, ref.bv))
    assert ref.arrivals == 60 and gp.n == 8


def _run(part, duration=2.0, **changes):
    scenario = make(duration=duration, plant_step=1e-3, sample_time=1e-3, output={"decimate": 1, "plots": False},
                    noise={"kind": "none"}, controller={"kind": "adaptive", "gamma": 0.0, "basis": [part]}, **changes)
    result = simulate(scenario)
    assert result.ok
    return result, {k: np.asarray(v) for k, v in result.signals.items()}


@pytest.mark.parametrize("delete, inverse, window, ideal", [
    ("score", "exact", None, False), ("oldest", "rank_one", None, False), ("score", "rank_one", 0.003, True)],
    ids=["score-exact", "oldest-rank_one", "window-ideal"])
def test_gp_against_reference_on_the_record(delete, inverse, window, ideal):
    """The thesis testbed without its noise (the wing rock and the gust: the difference quotient of
    a noisy roll rate at 1 ms would swamp the GP), a dictionary that fills and swaps points."""
    part = {"kind": "gp", "budget": 12, "bandwidth": [0.002, 0.01], "noise_variance": 0.01, "tolerance": 0.05,
            "delete": delete, "inverse": inverse, "window": window}
    changes = {"actuator": {"kind": "ideal"}} if ideal else {}
    result, sig = _run(part, **changes)
    m = 1 if window is None else 3
    ref = SparseOnlineGP(12, (0.002, 0.01), 0.01, 0.05, delete, inverse)
    means, sizes = replay(sig, ref, 1e-3, window=m, ideal=ideal)
    got = sig["gp_adaptive_input"]
    np.testing.assert_array_equal(sig["gp_size"], sizes)
    np.testing.assert_allclose(got, means, rtol=0, atol=1e-9 * max(1.0, np.max(np.abs(got))))
    assert sizes.max() == 12 and ref.arrivals > 12 * 5          # the budget filled and points were swapped
    assert np.max(np.abs(got)) > 1e-4                            # it learned something
    np.testing.assert_allclose(sig["adaptive_input"], got, rtol=0, atol=0)   # alone, uad is the GP
    np.testing.assert_allclose(sig["gp_alpha_norm"][-1], np.linalg.norm(ref.alpha), rtol=1e-9)


def test_beside_a_bias_the_gp_learns_what_the_bias_leaves():
    """The target of the GP is the model error minus the share of the parts listed before it
    (here the bias, whose share at a sample is W before that sample's update)."""
    part = {"kind": "gp", "budget": 10, "bandwidth": [0.002, 0.01], "noise_variance": 0.01, "tolerance": 0.05}
    scenario = make(duration=1.0, plant_step=1e-3, sample_time=1e-3, output={"decimate": 1, "plots": False},
                    noise={"kind": "none"}, controller={"kind": "adaptive", "gamma": 0.001, "basis": ["bias", part]})
    result = simulate(scenario)
    assert result.ok and result.weights.shape[1] == 1
    sig = {k: np.asarray(v) for k, v in result.signals.items()}
    bias = np.concatenate([[0.0], result.weights[:-1, 0]])
    assert np.max(np.abs(bias)) > 1e-4
    np.testing.assert_allclose(sig["adaptive_input"], bias + sig["gp_adaptive_input"], rtol=0, atol=1e-15)
    means, _ = replay(sig, SparseOnlineGP(10, (0.002, 0.01), 0.01, 0.05), 1e-3, ideal=False, others=bias)
    got = sig["gp_adaptive_input"]
    np.testing.assert_allclose(got, means, rtol=0, atol=1e-9 * np.max(np.abs(got)))
    alone, _ = replay(sig, SparseOnlineGP(10, (0.002, 0.01), 0.01, 0.05), 1e-3, ideal=False)
    assert np.max(np.abs(alone - got)) > 1e-6      # without subtracting the bias it would differ


@pytest.mark.parametrize("part, message", [
    ({"budget": 0}, r"basis\[0\]\.budget: Input should be greater than or equal to 1, got 0"),
    ({"bandwidth": 0.0}, r"basis\[0\]\.bandwidth: must be > 0 and finite, got 0.0\. Fix: e\.g\. bandwidth: 0\.3"),
    ({"bandwidth": [0.3, -1.0]}, r"basis\[0\]\.bandwidth: must be > 0 and finite, got \(0\.3, -1\.0\)"),
    ({"noise_variance": 0.0}, r"basis\[0\]\.noise_variance: must be > 0 and finite, got 0\.0\. Fix: e\.g\. "
                              r"noise_variance: 0\.01 \(rad\^2\)"),
    ({"tolerance": 1.0}, r"basis\[0\]\.tolerance: must be in \[0, 1\): the novelty gamma is at most k\(x, x\) = 1, "
                         r"got 1\.0\. Fix: e\.g\. tolerance: 1\.0e-4"),
    ({"tolerance": -0.1}, r"basis\[0\]\.tolerance: must be in \[0, 1\)"),
    ({"window": 0.0015}, r"controller\.basis: gp window: must be a positive multiple of sample_time \(0\.001 s\), "
                         r"got 0\.0015 s; fix: use e\.g\. 0\.002"),
    ({"delete": "kl"}, r"basis\[0\]\.delete: Input should be 'score' or 'oldest', got 'kl'"),
])
def test_bad_gp_input_is_named(part, message):
    with pytest.raises(ConfigError, match=message):
        make(plant_step=1e-3, sample_time=1e-3,
             controller={"kind": "adaptive", "gamma": 0.0, "basis": [{"kind": "gp", **part}]})


def test_bad_gp_input_in_a_file_names_the_file_and_the_cli_exits_2(tmp_path):
    from typer.testing import CliRunner

    from fsmrac_cli.cli import app
    from conftest import CONFIGS

    path = tmp_path / "bad_gp.yaml"
    path.write_text(f"extends: {CONFIGS / 'laws' / 'mrac.yaml'}\nname: bad_gp\n"
                    "controller: {kind: adaptive, gamma: 0.0, basis: [{kind: gp, tolerance: 1.5}]}\n")
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["run", str(path), "--out", str(out)])
    assert result.exit_code == 2
    assert f"{path}: basis[0].tolerance: must be in [0, 1)" in result.output
    assert not out.exists()


def test_a_basis_entry_field_is_set_by_its_index_and_a_bad_index_is_named():
    """``--set controller.basis.0.noise_variance=...`` (what the laws study's GP grid sets)."""
    from fsmrac_cli.config import load_scenario
    from conftest import CONFIGS

    path = CONFIGS / "laws" / "gp.yaml"
    scenario = load_scenario(path, ["controller.basis.0.noise_variance=0.3", "controller.basis.0.bandwidth=[0.1, 0.2]"])
    part = scenario.controller.basis[0]
    assert (part.kind, part.noise_variance, part.bandwidth, part.budget) == ("gp", 0.3, (0.1, 0.2), 30)
    with pytest.raises(ConfigError, match=r"--set controller\.basis\.1\.budget=3: controller\.basis has 1 entries, "
                                          r"no entry 1\. Fix: an index from 0 to 0, e\.g\. controller\.basis\.0$"):
        load_scenario(path, ["controller.basis.1.budget=3"])
    with pytest.raises(ConfigError, match=r"controller\.basis\.0\.tolerance: must be in \[0, 1\)|"
                                          r"basis\[0\]\.tolerance: must be in \[0, 1\)"):
        load_scenario(path, ["controller.basis.0.tolerance=2"])


def test_alone_chunked_and_batched_runs_are_bit_identical(monkeypatch):
    """The dictionary, alpha, C, Q and the window sums carry across chunks and lanes of a batch."""
    from fsmrac_cli.running import runner
    from fsmrac_cli.running import prepare, simulate_batch

    def scenario(noise_variance):
        part = {"kind": "gp", "budget": 12, "bandwidth": [0.002, 0.01], "noise_variance": noise_variance,
                "tolerance": 0.05, "window": 0.002}
        return make(duration=1.0, plant_step=1e-3, sample_time=1e-3, output={"decimate": 1, "plots": False},
                    noise={"kind": "none"}, controller={"kind": "adaptive", "gamma": 0.0, "basis": [part]})

    alone = [simulate(scenario(v)) for v in (0.01, 0.1)]
    batch = simulate_batch([prepare(scenario(v)) for v in (0.01, 0.1)])
    monkeypatch.setattr(runner, "CHUNK_SAMPLES", 77)
    chunked = simulate(scenario(0.01))
    assert np.max(np.abs(alone[0].signals["gp_adaptive_input"] - alone[1].signals["gp_adaptive_input"])) > 1e-6
    for a, b in [(alone[0], batch[0]), (alone[1], batch[1]), (alone[0], chunked)]:
        for name in a.signals:
            np.testing.assert_array_equal(a.signals[name], b.signals[name], err_msg=name)


def test_the_gp_law_runs_through_run_sweep_batch_and_margins(tmp_path):
    import json

    from typer.testing import CliRunner

    from fsmrac_cli.cli import app
    from conftest import CONFIGS

    runner = CliRunner()
    law = tmp_path / "gp_short.yaml"
    law.write_text(f"extends: {CONFIGS / 'laws' / 'gp.yaml'}\nname: gp_short\nduration: 1.0\n"
                   "output: {plots: false, decimate: 100}\nexpect: {status: ok}\n")
    run = runner.invoke(app, ["run", str(law), "--out", str(tmp_path / "run"), "--json"])
    assert run.exit_code == 0, run.output
    assert json.loads(run.stdout)["status"] == "ok"
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(f"base: {law}\ngrid:\n  controller.basis.0.noise_variance: [0.1, 1.0]\n")
    swept = runner.invoke(app, ["sweep", str(sweep), "--out", str(tmp_path / "sweep"), "--workers", "1", "--json",
                                "--no-progress"])
    assert swept.exit_code == 0, swept.output
    assert json.loads(swept.stdout)["ok"] == 2
    batch = runner.invoke(app, ["batch", str(law), "--out", str(tmp_path / "batch"), "--workers", "1",
                                "--no-progress"])
    assert batch.exit_code == 0, batch.output
    margins = runner.invoke(app, ["margins", str(law), "--only", "effectiveness_up", "--workers", "1", "--json",
                                  "--no-progress"])
    assert margins.exit_code == 0, margins.output
    measured = json.loads(margins.stdout)["margins"]["effectiveness_up"]  # a data value: no new kernel
    assert 0.0 < measured["bracket"][0] <= measured["margin"] < measured["bracket"][1]
    assert measured["margin"] == pytest.approx(4.04, abs=0.05)  # x L_delta, over this 1 s run
