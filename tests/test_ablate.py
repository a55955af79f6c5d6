"""benchmarks/ablate.py, the tool behind docs/performance.md's ablations: each variant replays the
same captured calls from the same state, is compared with the unchanged source, and a variant that
changes nothing is not timed as if it were one. Checked on a plain-Python stand-in for a kernel
module (no compile)."""

import re
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
import ablate  # noqa: E402

#: a stand-in for a generated module: kernel_1 adds its step count to X and counts its calls in rows
SOURCE = """
def kernel_1(*a):
    a[8][0, 0] += (a[1] - a[0]) * a[3] * a[21][0, 0, 0]
    a[26][0] += 1
    return 0
"""


def _calls():
    """Two captured calls in the kernel's argument order (27 arguments): X at 8, the noise at 21."""
    calls = []
    for begin, noise in ((0, 2.0), (10, 3.0)):
        args = [np.zeros(1) for _ in range(27)]
        args[0], args[1], args[3] = begin, begin + 10, 0.5
        args[8], args[26] = np.zeros((1, 3)), np.zeros(1, dtype=np.int64)
        args[21] = np.full((1, 1, 4), noise)
        calls.append((args, {i: args[i].copy() for i in ablate.REFILLED}, {i: args[i].copy() for i in ablate.WRITTEN}))
    # the runner hands the kernel the same state arrays at every call: the second call's X is the first's
    for i in ablate.WRITTEN:
        calls[1][0][i] = calls[0][0][i]
    return calls


def test_each_variant_replays_from_the_first_state_and_is_compared_with_the_unchanged_source():
    calls, said = _calls(), []
    variants = {"base": lambda s: s,
                "half": lambda s: s.replace("* a[3]", "* a[3] * 0.5"),
                "rows only": lambda s: s.replace("a[26][0] += 1", "a[26][0] += 2"),
                "nothing": lambda s: s}
    kernels = ablate.compile_variants(SOURCE, variants, 1, calls, out=said.append)
    assert list(kernels) == ["base", "half", "rows only"]
    timed = r": compile and first replay \d+\.\d s; "
    assert [re.sub(timed, "; ", line) for line in said] == [
        "base; bit-identical to base",
        "half; differs from base: X by 12.5",  # 25 against 12.5
        "rows only; differs from base: rows in 1 places",
        "nothing: leaves the source unchanged, skipped"]
    # every replay starts from the captured state: 10 steps x 0.5 x (2 + 3), however often it runs
    for _ in range(3):
        ablate.replay(kernels["base"], calls)
        assert calls[0][0][8][0, 0] == 25.0 and calls[0][0][26][0] == 2
