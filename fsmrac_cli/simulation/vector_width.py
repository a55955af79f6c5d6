"""The vector width LLVM may use in one compiled function: 512-bit vectors for the SIMD batch kernel.

On a processor with AVX-512 (Skylake-SP and later Xeons, Zen 4) LLVM's x86 back end prefers
256-bit vectors all the same (its ``prefer-256-bit`` tuning: wide vectors lower the clock of some
of those processors), so a lane loop of 16 runs becomes four vectors of four doubles. The SIMD
kernel spends its time in such loops, and with ``"prefer-vector-width"="512"`` on its function
LLVM uses two vectors of eight instead: measured on the Intel Xeon (AVX-512) of 18 Dec, the
challenge's batch of 16 runs took 0.83x the time (41 rounds in turn, benchmarks/ablate.py), and
bit for bit the same results (each lane's operations are the same IEEE 754 operations whatever
the vector width; no fastmath flag lets LLVM reorder them). The scalar kernel is left as it is:
``kernel_1`` with the same preference ran the challenge in 1.30x the time (31 rounds in turn): its
short loops over the weights (21 of them) then run one wide vector and a long remainder.

The preference is a string attribute of the LLVM function, read by the x86 back end only;
elsewhere (no AVX-512, another architecture) it changes nothing. numba has no option for it, so
:func:`prefer_vector_width` is an intrinsic: called anywhere in a kernel's body (the SIMD kernel
calls it in its set-up, before any loop), it adds the attribute to the function being compiled
(``builder.function``), and emits no instruction.
"""

from __future__ import annotations

from numba.core import types
from numba.extending import intrinsic

#: the call the SIMD kernel's set-up makes (simulation.lanes)
WIDE_VECTORS_CALL = "prefer_vector_width(512)"
#: the import the generated module makes for it
WIDE_VECTORS_IMPORT = "from fsmrac_cli.simulation.vector_width import prefer_vector_width\n"


@intrinsic
def prefer_vector_width(typingctx, bits):
    """``prefer_vector_width(512)`` in a compiled function: its LLVM function prefers vectors of
    that many bits. ``bits`` must be a literal integer (it is read at compile time)."""
    if not isinstance(bits, types.IntegerLiteral):
        return None

    def codegen(context, builder, signature, args):
        # llvmlite's FunctionAttributes accepts only enum attributes by name; a string attribute
        # is written into the function's IR text as it is given (set.add, past that check). If a
        # later llvmlite stores attributes otherwise, the kernel compiles without the preference.
        # (LLVM LangRef, function attribute "prefer-vector-width")
        try:
            set.add(builder.function.attributes, f'"prefer-vector-width"="{int(bits.literal_value)}"')
        except TypeError:
            pass
        return context.get_dummy_value()

    return types.none(bits), codegen
