"""Variants of the challenge's SIMD batch kernel for benchmarks/ablate.py (docs/performance.md, Batches):

    .venv/bin/python benchmarks/ablate.py configs/challenge.yaml --lanes 16 benchmarks/simd_ablations.py

Each edits ``kernel_16`` only (the module's ``kernel_1`` is left as it is) and leaves the source
unchanged, so ablate.py skips it, where its text is not found: the slots (``LV[224 + l]``, the
squared weight norm) are the challenge's. The removals change results, on purpose: they measure
what a part costs. ``lanes_literal``, ``slot_views`` and ``row_helper_called`` are rewrites that keep
every result."""

import re

SPLIT = "def kernel_16("


def _in_simd(edit):
    """``edit`` applied to the SIMD kernel's part of the module only."""
    def apply(source: str) -> str:
        head, split, simd = source.partition(SPLIT)
        return head + split + edit(simd) if split else source
    return apply


def _cut(first: str, before: str):
    """Remove from the line that starts with ``first`` up to the line that starts with ``before``."""
    def edit(simd: str) -> str:
        start, end = simd.find(first), simd.find(before, simd.find(first) + 1)
        return simd if start < 0 or end < 0 else simd[:start] + simd[end:]
    return _in_simd(edit)


def _slot_views(simd: str) -> str:
    """Each lane slot ``LV[c + l]`` as its own view ``LV_c[l]`` (fewer integer additions to type and lower)."""
    declared = "    LV = np.zeros("
    if declared not in simd:
        return simd
    slots = sorted({int(c) for c in re.findall(r"LV\[(\d+) \+ l\]", simd)})
    simd = re.sub(r"LV\[(\d+) \+ l\]", r"LV_\1[l]", simd)
    line_end = simd.index("\n", simd.index(declared)) + 1
    return simd[:line_end] + "".join(f"    LV_{c} = LV[{c}:{c + 16}]\n" for c in slots) + simd[line_end:]


VARIANTS = {
    "no_weight_norm": _in_simd(lambda s: s.replace("                        LV[224 + l] += w_new * w_new\n", "")),
    "no_metrics": _cut("                met_error__0 = ", "            if record_count == 0:"),
    "no_bounds_or_stops": _cut("            for l in range(n_lanes):\n                LI[0 + l] = ",
                               "            if sampling:\n                for q in range(ctl1_N):\n                    c = "),
    "no_gust_sine": _cut("            for l in range(n_lanes):\n                if LV[592 + l] != 0.0:",
                         "            for l in range(n_lanes):\n                k1_plant_p__0"),
    "lanes_literal": _in_simd(lambda s: s.replace("range(n_lanes)", "range(16)")),
    "slot_views": _in_simd(_slot_views),
    "row_helper_called": lambda s: s.replace('@njit(cache=False, inline="always")\ndef table_value_row(',
                                             '@njit(cache=False)\ndef table_value_row('),
}
