"""Standard normal draws bit for bit those of ``numpy.random.Generator(PCG64).standard_normal``, in
under half the time (measured in turn, docs/performance.md): the roll-rate noise is half a million
draws per 50 s run, most of what a Monte Carlo run costs outside its kernel.

NumPy draws a standard normal with the 256-level ziggurat of Marsaglia & Tsang (2000, J. Stat.
Softw. 5(8)) on 64-bit words of PCG64 (O'Neill 2014: a 128-bit LCG, ``s <- M s + inc``, whose word
is the XSL-RR output of the new state). NumPy's loop calls the bit generator through a function
pointer per word; :func:`fill_standard_normal` runs the same algorithm in one compiled loop with the
LCG inlined, on the same state, and leaves the generator exactly where NumPy would have.

The ziggurat's tables are not computed here but read off the installed NumPy itself
(:func:`_tables`): a PCG64 state is set so that its next word is a chosen one, and what
``standard_normal`` makes of it gives ``wi`` (the word with ``rabs = 1`` returns ``wi[idx]``) and
``ki`` (the first ``rabs`` whose word is not taken at once: the widths' ratio or one more, two
draws a level; 10-20 ms once per process). ``fi``, used only in the rare wedge test, is ``exp(-x^2/2)`` of the levels; it may differ
from NumPy's by an ulp, so a wedge test closer than :data:`WEDGE_MARGIN` to its bound is handed to
NumPy. A check draws :data:`CHECK_DRAWS` values both ways once per process; if they differ (another
NumPy, another libm), every draw goes through NumPy, with one note.
"""

from __future__ import annotations

import math
import sys
from functools import lru_cache
from typing import Optional

import numpy as np
from numba import types
from numba.extending import intrinsic

from ..caches import njit

#: PCG64's 128-bit LCG multiplier (O'Neill 2014, ``PCG_DEFAULT_MULTIPLIER_128``)
MULTIPLIER = 0x2360ED051FC65DA44385DF649FCCF645
_MASK128 = (1 << 128) - 1
_MASK64 = (1 << 64) - 1
_INVERSE = pow(MULTIPLIER, -1, 1 << 128)  # M^-1 mod 2^128: the state before a given one
#: a wedge test whose two sides are closer than this is left to NumPy (``fi`` here is within an
#: ulp of NumPy's, so the sides differ by a few 1e-16 at most)
WEDGE_MARGIN = 1e-13
#: draws compared with NumPy's once per process before the fast loop is used
CHECK_DRAWS = 20_000

_M_HI, _M_LO = np.uint64(MULTIPLIER >> 64), np.uint64(MULTIPLIER & _MASK64)
_U1, _U8, _U9, _U11, _U58, _U63, _U64 = (np.uint64(k) for k in (1, 8, 9, 11, 58, 63, 64))
_BYTE, _MASK52 = np.uint64(0xFF), np.uint64((1 << 52) - 1)
_TO_UNIT = 1.0 / 9007199254740992.0  # a word's top 53 bits as a double in [0, 1), as NumPy's next_double


@intrinsic
def _mul_high(typingctx, a, b):
    """The high 64 bits of the 128-bit product of two uint64 (one ``mul`` instruction)."""
    def codegen(context, builder, signature, args):
        from llvmlite import ir

        wide = ir.IntType(128)
        product = builder.mul(builder.zext(args[0], wide), builder.zext(args[1], wide))
        return builder.trunc(builder.lshr(product, ir.Constant(wide, 64)), ir.IntType(64))
    return types.uint64(types.uint64, types.uint64), codegen


@njit(cache=True, inline="always")
def _next_word(hi, lo, inc_hi, inc_lo):
    """One PCG64 step: the new state ``M s + inc`` (mod 2^128, as hi, lo) and its XSL-RR word."""
    product_lo = lo * _M_LO
    product_hi = hi * _M_LO + lo * _M_HI + _mul_high(lo, _M_LO)
    new_lo = product_lo + inc_lo
    new_hi = product_hi + inc_hi + np.uint64(new_lo < product_lo)
    folded = new_hi ^ new_lo
    rotation = new_hi >> _U58
    return new_hi, new_lo, (folded >> rotation) | (folded << ((_U64 - rotation) & _U63))


@intrinsic
def _sign_flipped(typingctx, x, bit):
    """``x`` with its sign bit xor-ed with ``bit`` (a uint64, 0 or 1): ``-x`` where it is 1, exactly
    (IEEE 754 negation is that bit; -0.0 included), in two integer instructions."""
    def codegen(context, builder, signature, args):
        from llvmlite import ir

        bits = builder.bitcast(args[0], ir.IntType(64))
        sign = builder.shl(args[1], ir.Constant(ir.IntType(64), 63))
        return builder.bitcast(builder.xor(bits, sign), ir.DoubleType())
    return types.float64(types.float64, types.uint64), codegen


@njit(cache=True, inline="always")
def _signed(magnitude, word):
    """``magnitude`` (>= 0) with the sign that bit 8 of ``word`` gives (NumPy's ``if (sign) x = -x``),
    without a branch: the sign is random, so a branch mispredicts on half the draws (the loop took
    0.70x the time without it, docs/performance.md). The sign bit is set directly: the same bits as
    the negation, and 0.83x the time of the product with ``1.0 - 2.0 * bit`` this replaced (its
    integer-to-float conversion, subtraction and multiplication)."""
    return _sign_flipped(magnitude, (word >> _U8) & _U1)


@njit(cache=True)
def _rare_draw(start_hi, start_lo, hi, lo, inc_hi, inc_lo, word, wi, ki, fi, tail_r, margin):
    """The draw whose word ``word`` (drawn from the state ``start``, giving ``hi, lo``) fell outside
    its level's box: NumPy's wedge and tail tests, and new words until one is taken. Returns
    (value, hi, lo, handed): ``handed`` when a wedge test is within ``margin`` of its bound, the
    state then being the one before that try's word (NumPy's loop keeps nothing between tries)."""
    while True:
        level = word & _BYTE
        rabs = np.int64((word >> _U9) & _MASK52)
        magnitude = np.float64(rabs) * wi[level]
        x = _signed(magnitude, word)
        if rabs < ki[level]:
            return x, hi, lo, False
        if level == 0:  # the tail beyond r: Marsaglia's exponential rejection, NumPy's form
            while True:
                hi, lo, first = _next_word(hi, lo, inc_hi, inc_lo)
                xx = -(1.0 / tail_r) * np.log1p(-(np.float64(first >> _U11) * _TO_UNIT))
                hi, lo, second = _next_word(hi, lo, inc_hi, inc_lo)
                yy = -np.log1p(-(np.float64(second >> _U11) * _TO_UNIT))
                if yy + yy > xx * xx:
                    return (-(tail_r + xx) if (rabs >> 8) & 1 else tail_r + xx), hi, lo, False
        hi, lo, uniform = _next_word(hi, lo, inc_hi, inc_lo)
        side = (fi[level - 1] - fi[level]) * (np.float64(uniform >> _U11) * _TO_UNIT) + fi[level]
        bound = np.exp(-0.5 * x * x)
        if abs(side - bound) < margin:
            return 0.0, start_hi, start_lo, True
        if side < bound:
            return x, hi, lo, False
        start_hi, start_lo = hi, lo
        hi, lo, word = _next_word(hi, lo, inc_hi, inc_lo)


@njit(cache=True)
def _fill(state, out, begin, wi, ki, fi, tail_r, margin):
    """Draws into ``out[begin:]`` from ``state`` (hi, lo, inc_hi, inc_lo; updated in place). Returns
    the index of a draw handed to NumPy (``state`` is then before it), or ``out.size``."""
    hi, lo, inc_hi, inc_lo = state[0], state[1], state[2], state[3]
    for i in range(begin, out.size):
        start_hi, start_lo = hi, lo
        hi, lo, word = _next_word(hi, lo, inc_hi, inc_lo)
        level = word & _BYTE
        rabs = np.int64((word >> _U9) & _MASK52)
        magnitude = np.float64(rabs) * wi[level]
        x = _signed(magnitude, word)
        if rabs >= ki[level]:  # 0.7 % of draws
            x, hi, lo, handed = _rare_draw(start_hi, start_lo, hi, lo, inc_hi, inc_lo, word, wi, ki, fi, tail_r,
                                           margin)
            if handed:
                state[0], state[1] = hi, lo
                return i
        out[np.uint64(i)] = x  # an unsigned index: numba tests no negative wraparound
    state[0], state[1] = hi, lo
    return out.size


def _pcg_state(bit_generator) -> tuple[int, int]:
    inner = bit_generator.state["state"]
    return int(inner["state"]), int(inner["inc"])


def _set_pcg_state(bit_generator, state: int, inc: int, full: Optional[dict] = None) -> None:
    """Set the LCG's state; ``full``: the generator's whole state dict to keep the rest of (its
    buffered 32-bit half), else none is buffered."""
    full = dict(full) if full is not None else {"bit_generator": "PCG64", "has_uint32": 0, "uinteger": 0}
    full["state"] = {"state": state, "inc": inc}
    bit_generator.state = full


def _draw_from_word(generator: np.random.Generator, word: int) -> tuple[float, bool]:
    """NumPy's standard normal when PCG64's next word is ``word`` (< 2^64: the state ``word`` itself,
    its high half 0, has that output), and whether that word alone made it."""
    inc = 1
    after = word
    _set_pcg_state(generator.bit_generator, ((after - inc) * _INVERSE) & _MASK128, inc)
    value = float(generator.standard_normal())
    return value, _pcg_state(generator.bit_generator)[0] == after


def _level_word(level: int, rabs: int) -> int:
    """The word NumPy's ziggurat reads as ``level``, sign +, ``rabs``: bits 0-7, 8, 9-60."""
    return level | (rabs << 9)


def _first_refused(generator, level: int, guess: int) -> int:
    """``ki[level]``: the least ``rabs`` whose word is not taken at once (every smaller one is)."""
    def taken(rabs: int) -> bool:
        return _draw_from_word(generator, _level_word(level, rabs))[1]

    # the widths' ratio gives ki or one less (every level here): two draws decide
    if taken(guess):
        if guess + 1 < (1 << 52) and not taken(guess + 1):
            return guess + 1
    elif guess == 0 or taken(guess - 1):
        return guess
    low, high = 0, 1 << 52  # the guess was off: search every rabs
    while low < high:  # least refused in [low, high]
        middle = (low + high) // 2
        if taken(middle):
            low = middle + 1
        else:
            high = middle
    return low


@lru_cache(maxsize=1)
def _tables() -> Optional[tuple[np.ndarray, np.ndarray, np.ndarray, float]]:
    """(wi, ki, fi, r) of the installed NumPy's normal ziggurat, or None if it does not behave as
    this module reads it (then every draw is NumPy's own)."""
    generator = np.random.Generator(np.random.PCG64(0))
    try:
        wi = np.array([_draw_from_word(generator, _level_word(level, 1))[0] for level in range(256)])
        x = wi * 2.0 ** 52  # the levels' right edges; x[0] is the base strip's width v / f(r)
        guesses = [int(x[255] / x[0] * 2.0 ** 52), 0] + [int(x[i - 1] / x[i] * 2.0 ** 52) for i in range(2, 256)]
        ki = np.array([_first_refused(generator, level, guess) for level, guess in enumerate(guesses)],
                      dtype=np.int64)
        fi = np.array([1.0] + [math.exp(-0.5 * x[i] * x[i]) for i in range(1, 256)])
        tables = (wi, ki, fi, float(x[255]))
        probe = np.random.Generator(np.random.PCG64(20261217))
        reference = np.random.Generator(np.random.PCG64(20261217))
        expected = reference.standard_normal(CHECK_DRAWS)
        drawn = np.empty(CHECK_DRAWS)
        _fill_with(probe, drawn, tables)
        same_state = _pcg_state(probe.bit_generator) == _pcg_state(reference.bit_generator)
    except (TypeError, ValueError, KeyError, OverflowError, ZeroDivisionError):
        return None
    if not (same_state and np.array_equal(drawn, expected)):
        print("note: this NumPy's standard_normal is not read as expected; the noise is drawn by NumPy "
              "(same values, slower)", file=sys.stderr)
        return None
    return tables


def _fill_with(generator: np.random.Generator, out: np.ndarray, tables, margin: float = WEDGE_MARGIN) -> None:
    """The draws into ``out`` with ``tables``; a wedge test within ``margin`` of its bound is NumPy's."""
    wi, ki, fi, tail_r = tables
    bit_generator = generator.bit_generator
    full = bit_generator.state
    state, inc = int(full["state"]["state"]), int(full["state"]["inc"])
    words = np.array([state >> 64, state & _MASK64, inc >> 64, inc & _MASK64], dtype=np.uint64)
    begin = 0
    while True:
        begin = _fill(words, out, begin, wi, ki, fi, tail_r, margin)
        if begin == out.size:
            break
        # a wedge test too close to call with these tables: NumPy draws this one
        _set_pcg_state(bit_generator, (int(words[0]) << 64) | int(words[1]), inc, full)
        out[begin] = generator.standard_normal()
        after, _ = _pcg_state(bit_generator)
        words[0], words[1] = after >> 64, after & _MASK64
        begin += 1
    _set_pcg_state(bit_generator, (int(words[0]) << 64) | int(words[1]), inc, full)


def fill_standard_normal(generator: np.random.Generator, out: np.ndarray) -> None:
    """``generator.standard_normal(out=out)``, the same values and the same generator state after,
    faster where the generator is PCG64 (module docstring). ``out``: C-contiguous float64."""
    tables = _tables() if type(generator.bit_generator) is np.random.PCG64 else None
    if tables is None or out.size < 64:
        generator.standard_normal(out=out)
        return
    _fill_with(generator, out, tables)
