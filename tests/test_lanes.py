"""The SIMD batch kernel (simulation/lanes.py): with ``simulation.fused_multiply_add: false`` a batch
runs in groups of SIMD_LANES runs, structure of arrays, and every run stays bit-identical to the run
alone, chunked or not, including runs that diverge inside a group; the default (fused) keeps the
shipped traces and has no SIMD kernel."""

import inspect
import re

import numpy as np
import pytest

from fsmrac_cli.running import prepare, runner, simulate, simulate_batch
from fsmrac_cli.simulation.lanes import SIMD_LANES

from conftest import make
from test_engine import assert_same_run

SEPARATE = {"fused_multiply_add": False}


def _runs(n: int, diverging: tuple[int, ...] = (), **changes) -> list:
    """``n`` challenge runs of 3 s with their own seeds; those in ``diverging`` use the as-written
    gamma-sigma leakage, which drives the aileron past its bound at 2.9 s."""
    out = []
    for i in range(n):
        controller = {"kind": "fsmrac", "leakage": "gamma_sigma"} if i in diverging else {}
        out.append(make(duration=3.0, noise={"seed": 10 + i}, disturbance={"seed": 20 + i},
                        simulation=SEPARATE, **({"controller": controller} if controller else {}), **changes))
    return out


def test_a_batch_on_simd_lanes_equals_each_run_alone_bit_for_bit_with_divergences_inside():
    """SIMD_LANES + 2 runs: one group on the SIMD kernel (runs 2 and 5 diverge inside it), then two
    through kernel_1 (fewer than runner.PARTIAL_GROUP_RUNS); each equals the run alone in every signal,
    weight, metric and status."""
    assert runner.PARTIAL_GROUP_RUNS > 2
    scenarios = _runs(SIMD_LANES + 2, diverging=(2, 5))
    data = runner.run_data(prepare(scenarios[0]))
    assert SIMD_LANES in data.compiled.kernels and f"def kernel_{SIMD_LANES}(" in data.compiled.source
    batch = simulate_batch([prepare(s) for s in scenarios])
    assert [i for i, r in enumerate(batch) if r.status != "ok"] == [2, 5]
    assert batch[2].divergence_reason.startswith("|aileron|")
    for scenario, in_batch in zip(scenarios, batch):
        assert_same_run(simulate(scenario), in_batch)


def test_a_partial_last_group_runs_on_simd_lanes_and_equals_each_run_alone(monkeypatch):
    """SIMD_LANES + 5 runs: a whole group, then a group of 5 lanes (runner.PARTIAL_GROUP_RUNS <= 5) in
    which runs 17 and 19 diverge, and no run through kernel_1; the lanes past the fifth hold the first
    group's values and must neither run nor count as alive."""
    assert runner.PARTIAL_GROUP_RUNS <= 5
    scenarios = _runs(SIMD_LANES + 5, diverging=(3, 17, 19))
    alone = [simulate(s) for s in scenarios]
    kernels = runner.run_data(prepare(scenarios[0])).compiled.kernels
    scalar_runs = []

    def kernel_1(*args):
        scalar_runs.append(args[8].shape[0])  # X
        return scalar(*args)

    scalar = kernels[1]
    monkeypatch.setitem(kernels, 1, kernel_1)
    batch = simulate_batch([prepare(s) for s in scenarios])
    assert scalar_runs == []
    assert [i for i, r in enumerate(batch) if r.status != "ok"] == [3, 17, 19]
    for single, in_batch in zip(alone, batch):
        assert_same_run(single, in_batch)


def test_gust_lookups_of_a_group_on_one_grid_and_of_a_group_on_two_grids_equal_the_runs_alone():
    """Two groups: the first shares the gust table's grid and length (its lookups index once per
    group and load contiguously), the second has one run on a coarser grid (its lookups gather, lane
    by lane); every run equals the run alone."""
    scenarios = _runs(2 * SIMD_LANES)
    scenarios[SIMD_LANES + 3] = make(duration=3.0, noise={"seed": 99}, disturbance={"seed": 98, "grid": 0.02},
                                     simulation=SEPARATE)
    source = runner.run_data(prepare(scenarios[0])).compiled.source
    simd = source[source.index(f"def kernel_{SIMD_LANES}("):]
    flag = re.search(r"\n\s+(table_uniform_0_\d+) = True\n", simd).group(1)
    assert simd.count(f"if {flag}:") == 2  # d(t + h/2) and d(t + h) of every step
    batch = simulate_batch([prepare(s) for s in scenarios])
    for scenario, in_batch in zip(scenarios, batch):
        assert_same_run(simulate(scenario), in_batch)


def test_simd_lanes_across_chunk_boundaries_equal_the_run_alone(monkeypatch):
    """Chunks of 777 samples (the lanes' states go back to the arrays and return at odd places)."""
    scenarios = _runs(SIMD_LANES, diverging=(3,))
    alone = [simulate(s) for s in scenarios]
    monkeypatch.setattr(runner, "CHUNK_SAMPLES", 777)
    for single, in_batch in zip(alone, simulate_batch([prepare(s) for s in scenarios])):
        assert_same_run(single, in_batch)


def test_the_default_fuses_multiply_adds_and_batches_through_the_scalar_kernel():
    data = runner.run_data(prepare(make(duration=1.0)))
    assert set(data.compiled.kernels) == {1}
    assert "FASTMATH = set(['contract'])" in data.compiled.source and "def kernel_16(" not in data.compiled.source
    separate = runner.run_data(prepare(make(duration=1.0, simulation=SEPARATE)))
    assert "FASTMATH = set([])" in separate.compiled.source


def test_separate_rounding_changes_only_the_last_bits():
    """The two roundings differ (so the switch is real) by no more than accumulated round-off."""
    fused = simulate(make(duration=10.0))
    separate = simulate(make(duration=10.0, simulation=SEPARATE))
    difference = np.abs(fused.signals["roll_angle"] - separate.signals["roll_angle"])
    assert 0.0 < difference.max() < 1e-12
    assert fused.metrics["rms_error_deg"] == pytest.approx(separate.metrics["rms_error_deg"], rel=1e-9)


def test_the_lane_loop_is_innermost_and_temporaries_of_one_loop_stay_registers():
    """The rewrite keeps a loop that is the same for every run outside and puts the lane loop inside
    it (so that LLVM vectorises across runs), over a lane count LLVM cannot fold; a load the same for
    every lane is bound before its lane loop; and a per-run temporary read only in its own lane loop
    is a local, not an array element."""
    source = runner.run_data(prepare(make(duration=1.0, simulation=SEPARATE))).compiled.source
    simd = source[source.index(f"def kernel_{SIMD_LANES}("):]
    assert f"        n_lanes = min({SIMD_LANES}, X.shape[0] - base)\n" in simd
    assert f"range({SIMD_LANES})" not in simd
    assert re.search(r"for i in range\([^\n]*, ctl_W__v\.shape\[0\]\):\n\s+lane_u\d+ = ctl_beta__s\[i\]\n"
                     r"\s+for l in range\(n_lanes\):\n\s+w_new = ", simd)  # the iterations past the unrolled blocks
    hoisted = re.search(r"\n\s+(lane_u\d+) = ctl1_hc\[q\]\n\s+(lane_u\d+) = ctl1_hs\[q\]\n\s+for l in range\(n_lanes\):\n"
                        r"\s+LV\[208 \+ l\] \+= ctl_W__v\[0 \+ 1 \+ q, l\] \* \1 \+ ctl_W__v\[0 \+ 1 \+ ctl1_N \+ q, l\] \* \2\n", simd)
    assert hoisted and "ctl1_hc[q]" not in simd[hoisted.end():hoisted.end() + 300]
    assert re.search(r"\n\s+plant_p_2__0 = LV\[0 \+ l\] \+ hh \* LV\[\d+ \+ l\]\n", simd)
    assert "ctl_W__0" not in simd and "run__0" not in simd


def test_a_shared_loop_around_one_lane_loop_is_unrolled_with_its_sums_in_registers_bit_for_bit():
    """simulation.lane_unroll: the weight update's loop over the weights takes UNROLL weights in one
    lane loop, the squared norm summed in a local between them, and the rest one at a time; with
    1 + 2N weights below, at and past a multiple of UNROLL (N = 1, 2, 5: 3, 5, 11 weights) every run
    of a batch equals the run alone."""
    from fsmrac_cli.simulation.lane_unroll import UNROLL

    source = runner.run_data(prepare(make(duration=1.0, simulation=SEPARATE))).compiled.source
    simd = source[source.index(f"def kernel_{SIMD_LANES}("):]
    unrolled = re.search(rf"(i_unrolled\d+) = 0\n\s+while \1 \+ {UNROLL - 1} < ctl_W__v\.shape\[0\]:\n"
                         rf"(?:\s+lane_u\d+ = ctl_beta__s\[\1 \+ \d\]\n){{{UNROLL}}}\s+for l in range\(n_lanes\):\n"
                         r"\s+(sum__u\d+_\d+) = LV\[(\d+) \+ l\]\n", simd)
    assert unrolled, "the weight update is not unrolled"
    block = simd[unrolled.end():simd.index(f"for i in range({unrolled.group(1)}, ", unrolled.end())]
    assert block.count(f"{unrolled.group(2)} += w_new * w_new") == UNROLL
    assert block.rstrip().endswith(f"LV[{unrolled.group(3)} + l] = {unrolled.group(2)}\n"
                                   f"                    {unrolled.group(1)} += {UNROLL}")
    for n in (1, 2, 5):
        scenarios = _runs(SIMD_LANES, controller={"kind": "fsmrac", "N": n})
        batch = simulate_batch([prepare(s) for s in scenarios])
        assert batch[0].weights.shape[1] == 1 + 2 * n
        for scenario, in_batch in zip(scenarios, batch):
            assert_same_run(simulate(scenario), in_batch)


def test_only_plain_loops_whose_copies_may_reorder_are_unrolled():
    """lane_unroll.unrollable: the copies' shared statements all go before the one lane loop, so
    they may not write what the lane loop reads; no calls or branches; and no loop variable whose
    value is read after the loop."""
    import ast

    from fsmrac_cli.simulation.lane_unroll import unrollable

    def verdict(source: str, after: str = "") -> bool:
        loop = ast.parse(source).body[0]
        segment = [loop] + ast.parse(after).body
        return unrollable(loop, loop.body[:-1], loop.body[-1:], [segment], set())

    assert verdict("for i in range(n):\n    b[i] = c[i]\n    s__0 += c[i] * w__0[i]\n")
    assert verdict("for i in range(2, n):\n    x = c[i]\n    s__0 += x * w__0[i]\n")
    assert not verdict("for i in range(n):\n    b[0] = c[i]\n    s__0 += b[0] * w__0[i]\n")  # read by the lanes
    assert not verdict("for i in range(n):\n    s__0 += math.exp(w__0[i])\n")  # a call
    assert not verdict("for i in range(n):\n    s__0 += w__0[i]\n", "k = i\n")  # i read after the loop
    assert not verdict("for i in range(0, n, 2):\n    s__0 += w__0[i]\n")  # a step


def test_the_fourier_regressor_is_kept_once_a_group_and_read_by_every_lane():
    """FS-MRAC's regressor (bias and harmonics of the shared time) is written with the same values in
    every lane, so the SIMD kernel keeps one copy a group (lane_vectors): stored outside the lane
    loops, read by the weight update as one hoisted load, stored as each run's vector state, never
    reset to a lane's chunk-start copy; the weights, which differ across runs, stay per lane."""
    compiled = runner.run_data(prepare(make(duration=1.0, simulation=SEPARATE))).compiled
    simd = compiled.source[compiled.source.index(f"def kernel_{SIMD_LANES}("):]
    assert compiled.batch_wide == (1,) and f"\nBATCH_WIDE_{SIMD_LANES} = (1,)\n" in compiled.source
    assert "ctl_beta__v" not in simd and "ctl_beta__ld" not in simd and "pass\n" not in simd
    assert re.search(r"\n(\s+)for q in range\([^\n]*, ctl1_N\):\n\1    ctl_beta__s\[0 \+ 1 \+ q\] = ctl1_hc\[q\]\n"
                     r"\1    ctl_beta__s\[0 \+ 1 \+ ctl1_N \+ q\] = ctl1_hs\[q\]\n", simd)  # past the unrolled blocks
    update = re.search(r"for i in range\([^\n]*, ctl_W__v\.shape\[0\]\):\n\s+(lane_u\d+) = ctl_beta__s\[i\]\n"
                       r"\s+for l in range\(n_lanes\):\n\s+w_new = LV\[\d+ \+ l\] \* ctl_W__v\[i, l\] \+ LV\[\d+ \+ l\] \* \1\n", simd)
    assert update and simd.count("VS[base + l, VSO[1]:VSO[2]] = ctl_beta__s\n") == 2
    assert "ctl_W__ld__v[:, l] = ctl_W__v[:, l]" in simd


def test_lanes_agree_on_a_batch_wide_vector_bit_for_bit_among_the_runs_still_going():
    """The SIMD kernel's assumption, checked before each call: in every group, the runs not stopped
    hold the same bits (-0.0 is not 0.0; NaN is never equal but to the same NaN's bits)."""
    from fsmrac_cli.simulation.lane_vectors import lanes_agree

    VSO = np.array([0, 2, 5])
    VS = np.tile(np.arange(5.0), (6, 1))
    stop = np.full(6, -1)
    assert lanes_agree(VS, VSO, stop, (1,), 4)
    VS[4, 3] = 9.0      # the second group: its two runs apart
    assert not lanes_agree(VS, VSO, stop, (1,), 4)
    assert lanes_agree(VS, VSO, stop, (0,), 4)   # the other vector still agrees
    stop[4] = 7         # that run stopped: what it holds no longer counts
    assert lanes_agree(VS, VSO, stop, (1,), 4)
    VS[1, 2] = -0.0
    VS[0, 2] = 0.0
    assert not lanes_agree(VS, VSO, stop, (1,), 4)


def test_a_batch_whose_runs_start_apart_in_a_batch_wide_vector_runs_through_kernel_1(monkeypatch):
    """A group whose runs would enter the SIMD kernel with different regressors (a resumed or
    edited state) goes through kernel_1 instead, so each run is still the run alone."""
    scenarios = _runs(SIMD_LANES)
    calls = []
    agree = runner.lanes_agree

    def spy(*args):
        calls.append(agree(*args))
        return calls[-1]

    monkeypatch.setattr(runner, "lanes_agree", spy)
    batch = simulate_batch([prepare(s) for s in scenarios])
    assert calls and all(calls)
    for scenario, in_batch in zip(scenarios[:2], batch):
        assert_same_run(simulate(scenario), in_batch)
    calls.clear()
    monkeypatch.setattr(runner, "lanes_agree", lambda *args: calls.append(False) or False)
    kernels = runner.run_data(prepare(scenarios[0])).compiled.kernels
    scalar_runs = []
    scalar = kernels[1]

    def kernel_1(*args):
        scalar_runs.append(args[8].shape[0])  # X
        return scalar(*args)

    kernel_1.overloads = scalar.overloads  # compiled: Compiled.ready has nothing to do
    monkeypatch.setitem(kernels, 1, kernel_1)
    batch = simulate_batch([prepare(s) for s in scenarios])
    assert calls and scalar_runs and set(scalar_runs) == {SIMD_LANES}
    for scenario, in_batch in zip(scenarios[:2], batch):
        assert_same_run(simulate(scenario), in_batch)


def test_each_rk4_stage_is_a_lane_loop_of_its_own_in_a_batch_and_one_loop_in_a_run_alone():
    """The SIMD kernel gives every RK4 stage its own lane loop (a stage's derivatives, read by the
    update, become LV slots; its states stay registers), and the sensor's sample code a loop apart
    from the controller's, so that the lanes' serial chains overlap; kernel_1 keeps the four stages
    in one piece of straight code, as the shipped traces were made."""
    source = runner.run_data(prepare(make(duration=1.0, simulation=SEPARATE))).compiled.source
    one = source[source.index("def kernel_1("):source.index(f"def kernel_{SIMD_LANES}(")]
    simd = source[source.index(f"def kernel_{SIMD_LANES}("):]
    for stage, factor in ((2, "hh"), (3, "hh"), (4, "h")):
        assert re.search(rf"\n(\s+)for l in range\(n_lanes\):\n\1    plant_p_{stage}__0 = LV\[0 \+ l\] \+ {factor} \* ", simd)
    assert re.search(r"\n(\s+)for l in range\(n_lanes\):\n\1    LV\[0 \+ l\] = LV\[0 \+ l\] \+ h6 \* \(LV\[", simd)
    assert "k1_plant_p__0" not in simd and "pass\n" not in simd
    sensor = re.search(r"\n(\s+)for l in range\(n_lanes\):\n\1    sens_nk__0 = STREAM\[0, base \+ l, j\]\n(\1    .*\n){3}(\s*)\S", simd)
    assert sensor and len(sensor.group(3)) <= len(sensor.group(1))  # the loop ends after the sensor's four lines
    assert re.search(r"\n\s+k1_plant_p__0 = .*\n(\s+k1_\w+ = .*\n)+\s+plant_p_2__0 = plant_p__0 \+ hh \* k1_plant_p__0\n", one)


def test_a_rare_branch_runs_its_lane_loop_only_where_a_lane_takes_it():
    """The divergence check's stop loop and the sine gust's loop (a comparison, a long branch) run
    behind a count of the lanes that take them; a loop on a lane's flag (alive, in most lanes) is
    left as it is. The runs stay bit-identical (the tests above, divergences inside a group)."""
    source = runner.run_data(prepare(make(duration=1.0, simulation=SEPARATE))).compiled.source
    simd = source[source.index(f"def kernel_{SIMD_LANES}("):]
    guard = r"\n(\s+)n_taken = 0\n\1for l in range\(n_lanes\):\n\1    n_taken \+= {test}\n\1if n_taken:\n" \
            r"\1    for l in range\(n_lanes\):\n\1        if {test}:\n"
    assert re.search(guard.format(test=r"LI\[0 \+ l\] >= 0"), simd)
    assert re.search(guard.format(test=r"LV\[\d+ \+ l\] != 0\.0"), simd)
    assert simd.count("n_taken = 0") == 2 and "n_taken += AL[l]" not in simd


def test_a_run_alone_advances_the_harmonics_in_the_loop_that_reads_them_and_a_batch_once_for_its_lanes():
    """The Fourier basis's sample_alone: kernel_1 advances each harmonic right after the basis reads
    it (one pass), the SIMD kernel after all lanes (batch-wide code, once per sample); the batch tests
    above hold the two bit for bit."""
    source = runner.run_data(prepare(make(duration=1.0, simulation=SEPARATE))).compiled.source
    one = source[source.index("def kernel_1("):source.index(f"def kernel_{SIMD_LANES}(")]
    simd = source[source.index(f"def kernel_{SIMD_LANES}("):]
    advance = "ctl1_hc[q] = c * ctl1_rc[q] - sn * ctl1_rs[q]"
    assert one.count(advance) == 1 and simd.count(advance) == 1
    assert re.search(r"ctl_uad__0 \+= ctl_W__0\[0 \+ 1 \+ q\] \* c \+ ctl_W__0\[0 \+ 1 \+ ctl1_N \+ q\] \* sn\n"
                     r"\s+" + re.escape(advance), one)
    assert re.search(r"\n(\s+)for q in range\(ctl1_N\):\n\1    c = ctl1_hc\[q\]\n\1    sn = ctl1_hs\[q\]\n\1    "
                     + re.escape(advance), simd)


def test_a_block_with_sample_alone_but_no_sample_is_refused(monkeypatch):
    from fsmrac_cli.controllers.bases import FourierBasis
    from fsmrac_cli.simulation.generator import Layout, TemplateError, flatten, generate

    code = FourierBasis.code
    monkeypatch.setattr(FourierBasis, "code", lambda self: {k: v for k, v in code(self).items() if k != "sample"})
    layout = Layout.of(flatten(prepare(make(duration=1.0)).blocks()))
    with pytest.raises(TemplateError, match=r"^FourierBasis: sample_alone without sample; the batch kernel runs "
                                            r"sample and shared_sample_end, so give them too$"):
        generate(layout)


def test_the_branch_free_row_lookup_equals_table_value_bit_for_bit():
    """The SIMD kernel's table lookup against the scalar kernel's, inside, at the held end, past it,
    on one-entry and empty tables."""
    from numba import njit

    from fsmrac_cli.simulation import generator, lanes

    scope = {"njit": njit}
    exec(generator.HELPERS + lanes.ROW_HELPERS, scope)
    rng = np.random.default_rng(7)
    tables = np.zeros((2, 3, 50))
    tables[0, 1, :37] = rng.normal(size=37)
    tables[1, 2, :1] = 0.25
    step = 0.013
    for which, row, n in ((0, 1, 37), (1, 2, 1), (0, 0, 0)):
        for t in np.concatenate([rng.uniform(0.0, 0.6, 200), [0.0, 35 * step, 36 * step, 36.5 * step, 10.0]]):
            expected = scope["table_value"](t, tables[which, row].copy(), n, step)
            lane_innermost = np.ascontiguousarray(tables.transpose(0, 2, 1))
            assert scope["table_value_row"](t, lane_innermost, which, row, n, step) == expected, (which, n, t)


def test_a_simd_kernel_that_does_not_compile_falls_back_to_runs_one_after_another(monkeypatch, capsys):
    """A template the rewrite does not foresee may give code numba cannot type: nothing has run
    then, so the batch goes through kernel_1 (same results) and says so once."""
    from numba import njit

    scenarios = _runs(SIMD_LANES)
    compiled = runner.run_data(prepare(scenarios[0])).compiled

    # the kernel's parameters, the first one's (an int's) missing attribute: typing fails on compiling
    names = ", ".join(inspect.signature(compiled.kernels[1].py_func).parameters)
    namespace: dict = {}
    exec(f"def untypable({names}):\n    return n_begin.no_such_attribute", namespace)
    untypable = njit(namespace["untypable"])

    monkeypatch.setitem(compiled.kernels, SIMD_LANES, untypable)
    batch = simulate_batch([prepare(s) for s in scenarios])
    assert SIMD_LANES not in compiled.kernels
    assert "does not compile (TypingError); its batches run one run after another" in capsys.readouterr().err
    for scenario, in_batch in zip(scenarios[:3], batch):
        assert_same_run(simulate(scenario), in_batch)


SOURCE_HASH = """
import hashlib, sys
from fsmrac_cli.config import load_scenario
from fsmrac_cli.running import prepare
from fsmrac_cli.simulation import generator
from fsmrac_cli.simulation.lanes import soa_kernel
for path in sys.argv[1:]:
    scenario = load_scenario(path, ["simulation.fused_multiply_add=false"])
    layout = generator.Layout.of(generator.flatten(prepare(scenario).blocks()))
    print(hashlib.sha256(soa_kernel(layout, scenario.simulation.integrator).encode()).hexdigest())
"""


def test_the_simd_kernel_source_is_the_same_in_every_process():
    """Its LV slots were numbered in a set's order, which follows the per-process string hash: each
    process then wrote and compiled its own module of the same structure (the lane-loop laws'
    temporaries: concurrent learning, GP, the optimal control modification)."""
    import os
    import subprocess
    import sys

    from conftest import CONFIGS

    paths = [str(CONFIGS / "laws" / f"{name}.yaml") for name in ("chowdhary_cl", "gp", "mrac_ocm")]
    seen = [subprocess.run([sys.executable, "-c", SOURCE_HASH, *paths], capture_output=True, text=True, check=True,
                           env={**os.environ, "PYTHONHASHSEED": seed}).stdout.split() for seed in ("1", "2")]
    assert len(seen[0]) == 3 and seen[0] == seen[1]


def test_the_simd_kernel_asks_for_512_bit_vectors_and_the_scalar_kernel_does_not():
    """simulation.vector_width: the batch kernel's lane loops may use 512-bit vectors (AVX-512);
    kernel_1 keeps LLVM's own preference."""
    source = runner.run_data(prepare(make(duration=1.0, simulation=SEPARATE))).compiled.source
    scalar, simd = source.split(f"\ndef kernel_{SIMD_LANES}(")
    assert "prefer_vector_width(512)" not in scalar[scalar.index("\ndef kernel_1("):]
    assert simd.count("\n    prefer_vector_width(512)\n") == 1
    assert simd.index("prefer_vector_width(512)") < simd.index("\n    for ")


def test_prefer_vector_width_sets_its_functions_llvm_attribute_and_changes_no_result():
    """The intrinsic adds "prefer-vector-width"="512" to the LLVM function that calls it, and to no
    other; on a processor with AVX-512 the wide function's loop uses 512-bit registers (zmm), with the
    same numbers as the plain one's."""
    import llvmlite.binding as llvm
    from numba import njit

    from fsmrac_cli.simulation.vector_width import prefer_vector_width

    def body(a, b, out):
        for i in range(a.shape[0]):
            out[i] = a[i] * b[i] + 0.5 * a[i]

    @njit
    def wide(a, b, out):
        prefer_vector_width(512)
        body_wide(a, b, out)

    body_wide = njit(inline="always")(body)
    plain = njit(body)
    a, b = np.linspace(0.1, 3.0, 1003), np.linspace(-2.0, 5.0, 1003)
    out_wide, out_plain = np.zeros_like(a), np.zeros_like(a)
    wide(a, b, out_wide)
    plain(a, b, out_plain)
    assert np.array_equal(out_wide, out_plain)
    signature = wide.signatures[0]
    groups = [line for line in wide.inspect_llvm(signature).splitlines() if line.startswith("attributes #")]
    assert sum('"prefer-vector-width"="512"' in line for line in groups) == 1
    assert '"prefer-vector-width"' not in plain.inspect_llvm(plain.signatures[0])
    if llvm.get_host_cpu_features().get("avx512f"):
        # (the plain function is not checked for zmm: LLVM's tuning for some AVX-512 processors
        # prefers 512-bit vectors already)
        assert "zmm" in wide.inspect_asm(signature)
