"""The compiled standard normal draws are NumPy's, bit for bit, and leave the generator where NumPy would."""

import math

import numpy as np
import pytest

from fsmrac_cli.seeding import generator
from fsmrac_cli.signals import normal_draws
from fsmrac_cli.signals.normal_draws import MULTIPLIER, fill_standard_normal


def test_the_multiplier_is_pcg64s_the_words_match_numpys_raw_output():
    bit_generator = np.random.PCG64(7)
    inner = bit_generator.state["state"]
    state, inc = inner["state"], inner["inc"]
    words = []
    for _ in range(5):
        state = (MULTIPLIER * state + inc) % (1 << 128)
        hi, lo, rotation = state >> 64, state & ((1 << 64) - 1), state >> 122
        folded = hi ^ lo
        words.append(((folded >> rotation) | (folded << (64 - rotation))) & ((1 << 64) - 1))
    assert words == [int(w) for w in bit_generator.random_raw(5)]


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 12345])
def test_draws_equal_numpys_in_any_cut_and_the_generator_ends_in_the_same_state(seed):
    fast, numpy_own = generator(seed, "noise"), generator(seed, "noise")
    out = np.empty(500_001)
    start = 0
    for size in (1, 63, 64, 1000, 62_500, 500_001):  # under and over the fast path's minimum
        fill_standard_normal(fast, out[start:start + size])
        start = min(out.size, start + size)
    assert start == out.size
    assert np.array_equal(out, numpy_own.standard_normal(out.size))
    assert fast.bit_generator.state == numpy_own.bit_generator.state
    assert fast.standard_normal() == numpy_own.standard_normal()


def test_every_wedge_test_handed_to_numpy_gives_the_same_draws():
    tables = normal_draws._tables()
    fast, numpy_own = generator(4, "noise"), generator(4, "noise")
    out = np.empty(200_000)
    normal_draws._fill_with(fast, out, tables, margin=2.0)  # every wedge test is NumPy's
    assert np.array_equal(out, numpy_own.standard_normal(out.size))
    assert fast.bit_generator.state == numpy_own.bit_generator.state


def test_the_tables_read_off_numpy_are_marsaglia_and_tsangs_256_level_ziggurat():
    wi, ki, fi, r = normal_draws._tables()
    x = wi * 2.0 ** 52
    assert r == 3.6541528853610088  # Marsaglia & Tsang (2000): the rightmost level, 256 levels
    # the common area of every level: v = r f(r) + tail = 0.00492867323399 (their value, 12 digits)
    assert x[0] * math.exp(-0.5 * r * r) == pytest.approx(0.00492867323399, rel=1e-11)
    assert np.all(np.diff(x[1:]) > 0) and np.all(np.diff(fi) < 0)
    # ki: the part of a level's box wholly under the curve, x[i-1] / x[i] in 2^-52 (the base: r / x[0])
    assert ki[1] == 0
    assert np.all(np.abs(ki[2:] - x[1:-1] / x[2:] * 2.0 ** 52) <= 1.0)
    assert abs(ki[0] - r / x[0] * 2.0 ** 52) <= 1.0
    # a guess that is off falls back to searching every rabs, and finds the same ki
    probe = np.random.Generator(np.random.PCG64(0))
    assert normal_draws._first_refused(probe, 7, 12345) == ki[7]


def test_a_generator_other_than_pcg64_is_drawn_by_numpy():
    fast, numpy_own = np.random.Generator(np.random.MT19937(3)), np.random.Generator(np.random.MT19937(3))
    out = np.empty(1000)
    fill_standard_normal(fast, out)
    assert np.array_equal(out, numpy_own.standard_normal(1000))


def test_held_noise_reads_the_same_draws_as_numpys():
    """fixed_rate noise read every third draw (sample time 3e-4 s, draws every 1e-4 s), in two cuts."""
    from fsmrac_cli.signals.noise import NoiseModel

    stream = NoiseModel(0.01, 5, True, "fixed_rate", 1e-4).stream(sample_time=3e-4)
    values = np.concatenate([stream(400), stream(600)])
    assert np.array_equal(values, 0.01 * generator(5, "noise").standard_normal(2998)[::3])
