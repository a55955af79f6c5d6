"""Structure-of-arrays kernels for batches: the runs of a group advance in lockstep with the run
index innermost in every per-run array, so that LLVM vectorises each statement across the runs
(SIMD lanes, issue 18).

The per-run code is rendered once, for lane 0, exactly as the scalar kernel's (its names end in
``__0``), and then rewritten statement by statement (:class:`LaneProgram`):

- a maximal sequence of per-run statements becomes one loop ``for l in range(L)``; a loop or an
  ``if`` whose condition is the same for every run (``for q in range({N})``) stays outside and the
  rewrite goes on inside it, so that the lane loop is always the innermost loop;
- a per-run scalar that lives beyond one lane loop (every state and parameter, a temporary read in
  two loops) is an element of one array, ``LV[c + l]`` with ``c`` a literal: one base pointer and
  constant distances, so the vectoriser needs no alias checks between them; a temporary of one lane
  loop stays a register, as in the scalar kernel;
- a per-run vector ``v`` (e.g. the weights) is an ``(n, L)`` array: ``v[i]`` becomes ``v[i, l]``;
- a branch whose condition differs across runs stays a branch inside the lane loop: LLVM turns the
  short ones into masked selects;
- a shared loop around one lane loop (the weight update over the weights) is unrolled, several of its
  iterations in one lane loop, with the sums it adds into kept in locals between them
  (:mod:`.lane_unroll`).

Divergence is per run: a run that fails a bound stops alone (its step, reason, states and vector
states stored at once, as the run alone stores them when it stops), and its lane goes on computing
from the states it had at the start of the chunk, so that its numbers stay finite and harmless;
it is never recorded or stored again.

Every lane does the arithmetic of the scalar kernel, statement by statement and in the same order.
That makes a run in a batch bit-identical to the run alone only if every operation is rounded on its
own: with FMA contraction LLVM fuses a product into a sum by context (how many uses the product has
in its basic block, what the SLP vectoriser pairs in the scalar kernel), so the two shapes of code
fuse different products and differ in the last bits (measured: the wing-rock moment of the challenge
at its third step). The SIMD kernel is therefore generated only for
``simulation.fused_multiply_add: false`` (no fastmath flag in either kernel: IEEE 754 rounding of
each operation, which no vectorisation changes); with the default, batches run through ``kernel_1``.
tests/test_lanes.py checks the identity, with divergences inside a group and across chunks.
"""

from __future__ import annotations

import re

from .generator import (INTEGRATORS, Layout, Renderer, load_lines, ordered_bounds, record_lines, shared_lines,
                        shared_slot_code, shared_state_lines, slot_code, store_lines, stream_lines)
from .lane_rewrite import LOOP_BREAK, LaneProgram
from .lane_vectors import SHARED_SUFFIX
from .skeleton import _indent, loop_source
from .vector_width import WIDE_VECTORS_CALL, WIDE_VECTORS_IMPORT

#: generator.HELPERS' table_value for run ``row`` of table ``which``. The SIMD kernel's tables are
#: lane-innermost, ``TAB[which, point, run]`` (the runner transposes them), read in place (a view per
#: lookup would cost two reference-count calls), written without branches so that the lookups of a
#: lane loop vectorise (gathers and selects): where table_value interpolates, the same expression on
#: the same index; where it holds the end or the table is empty, that value (tests/test_lanes.py
#: compares the two bit for bit, at the ends and on an empty table)
ROW_HELPERS = '''
@njit(cache=True, inline="always")
def table_index(t, n, step):
    """Where t falls in a table of n points spaced step: (x, i, k, k1) as table_value finds them."""
    x = t / step
    i = int(x)
    k = max(0, min(i, n - 2))
    k1 = min(k + 1, max(n - 1, 0))      # k + 1 wherever it is used; never past the table
    return x, i, k, k1


@njit(cache=True, inline="always")
def table_inside(tables, which, row, x, k, k1):
    """The interpolation between points k and k1 of run row's table (x inside the table)."""
    return tables[which, k, row] + (x - k) * (tables[which, k1, row] - tables[which, k, row])


@njit(cache=True, inline="always")
def table_point(tables, which, row, n, x, i, k, k1):
    """table_value's value for run row at the place table_index found."""
    inside = table_inside(tables, which, row, x, k, k1)
    held = tables[which, max(n - 1, 0), row]
    return 0.0 if n == 0 else (held if i >= n - 1 else inside)


@njit(cache=True, inline="always")
def table_value_row(t, tables, which, row, n, step):
    """table_value(t, tables[which, :, row], n, step), branch-free."""
    x, i, k, k1 = table_index(t, n, step)
    return table_point(tables, which, row, n, x, i, k, k1)
'''

#: a lane loop that is one table lookup into a lane's slot (as the rewrite emits a helper call)
_LOOKUP_LOOP = re.compile(
    r"^(?P<ind> *)for l in range\(n_lanes\):\n(?P=ind)    LV\[(?P<target>\d+) \+ l\] = table_value_row\("
    r"(?P<t>[^\n]*), TAB, (?P<which>\d+), base \+ l, TABN\[(?P=which), base \+ l\], LV\[(?P<step>\d+) \+ l\]\)\n",
    re.M)


def uniform_lookups(code: str, flags: dict) -> str:
    """``code`` with each lane loop that is one table lookup given a second form for a group whose
    lanes share the table's length and step (a seed sweep's do): the index is then the same for
    every lane, computed once before the loop, and the loads are contiguous across the lanes instead
    of gathers (measured on the challenge's SIMD kernel: 1.63 -> 1.42 ms a run). The same helpers
    as table_value_row (table_index once, then table_inside or table_point per lane) on the same
    values, so a run rounds alike either way. ``flags`` collects ``(which, step slot) -> flag
    name``; :func:`uniform_flag_lines` sets them per group."""
    def both(m: re.Match) -> str:
        which, step, target, ind = m["which"], m["step"], m["target"], m["ind"]
        flag = flags.setdefault((which, step), f"table_uniform_{which}_{step}")
        original = [line[len(ind):] for line in m[0].rstrip("\n").split("\n")]
        lines = [f"if {flag}:", f"    tn_ = TABN[{which}, base]",
                 f"    tx_, ti_, tk_, tk1_ = table_index({m['t']}, tn_, LV[{step}])",
                 "    if tn_ == 0 or ti_ >= tn_ - 1:  # the table's end, held (or an empty table)",
                 "        for l in range(n_lanes):",
                 f"            LV[{target} + l] = table_point(TAB, {which}, base + l, tn_, tx_, ti_, tk_, tk1_)",
                 "    else:",
                 "        for l in range(n_lanes):",
                 f"            LV[{target} + l] = table_inside(TAB, {which}, base + l, tx_, tk_, tk1_)",
                 "else:", *("    " + x for x in original)]
        return "".join(ind + x + "\n" for x in lines)
    return _LOOKUP_LOOP.sub(both, code)


def uniform_flag_lines(flags: dict) -> list[str]:
    """Source setting each flag of :func:`uniform_lookups` once per group, after its loads: True when
    every lane of the group has the table's length and step of lane 0."""
    lines = []
    for (which, step), flag in flags.items():
        lines += [f"{flag} = True", "for l in range(1, n_lanes):",
                  f"    if LV[{step} + l] != LV[{step}] or TABN[{which}, base + l] != TABN[{which}, base]:",
                  f"        {flag} = False"]
    return lines

#: runs per group of the vectorised batch kernel: four AVX2 vectors of four doubles per statement
SIMD_LANES = 16


# ---------------------------------------------------------------------------
# the vectorised batch kernel
# ---------------------------------------------------------------------------
def _check_source(lay: Layout, rd: Renderer) -> str:
    """Lane-0 source of the divergence check: the first failing bound's number, then (once) the
    run's stop, reason and states stored as a run alone stores them, and its lane restarted from
    the chunk's start so that it stays finite."""
    bounds = ordered_bounds(lay)
    if not bounds:
        return ""
    # the first failing bound's number, as one expression of selects: it vectorises across the lanes
    first = "-1"
    for i, (f, b) in reversed(list(enumerate(bounds))):
        first = f"({i} if not ({rd.render(f, b.expr, None, 0)}) else {first})"
    lines = [f"bad__0 = {first}"]
    lines += ["if bad__0 >= 0:", "    if alive__0:", "        stop[run__0] = n + 1", "        reason[run__0] = bad__0",
              "        alive__0 = False"]
    lines += ["        " + x for x in _store_all(lay)]
    lines += [f"    {local}__0 = {local}__ld__0" for local, _, _ in lay.states]
    lines += [f"    {local}__0[:] = {local}__ld__0" for local, _, _ in lay.vstates]
    return "\n".join(lines)


def _store_all(lay: Layout) -> list[str]:
    """Lane-0 source storing a run's scalar and vector states (vectors are copies in a batch)."""
    return store_lines(lay, 0) + [f"VS[run__0, VSO[{i}]:VSO[{i + 1}]] = {local}__0"
                                  for i, (local, _, _) in enumerate(lay.vstates)]


def soa_kernel(lay: Layout, integrator: str, L: int = SIMD_LANES) -> str:
    """Source of ``kernel_<L>``: groups of ``L`` runs, structure of arrays (see the module doc).
    Same arguments as the scalar ``kernel_1``; any number of runs (the last group may hold fewer
    than ``L``).

    Raises :class:`TemplateError` if a template cannot be rewritten into lane loops (the batch
    then runs its runs one after another through ``kernel_1``).
    """
    rd = Renderer(lay)
    nl = "\n"
    program = LaneProgram(lay, L)
    # the scalar kernel's load (the run index and tables are rewritten away: tables are read in
    # place), then the chunk-start copies a stopped lane restarts from
    load = load_lines(lay, 0, 1)
    load += [f"{local}__ld__0 = {local}__0" for local, _, _ in lay.states]
    load += [f"{local}__ld__0[:] = {local}__0" for local, _, _ in lay.vstates]
    seg = {
        "load": program.add(nl.join(load)),
        "run_setup": program.add(slot_code(lay, rd, "run_setup", 0)),
        "sample": program.add(nl.join(stream_lines(lay, 0) + [slot_code(lay, rd, "sample", 0, block_break=LOOP_BREAK)])),
        "instant": program.add(nl.join(x for x in (slot_code(lay, rd, "instant", 0),
                                                   slot_code(lay, rd, "accumulate", 0)) if x)),
        "record": program.add("if alive__0:" + nl + _indent(nl.join(record_lines(lay, rd, 0)), 1)),
        "step": program.add(nl.join(x for x in (slot_code(lay, rd, "step_pre", 0),
                                                INTEGRATORS[integrator](lay, rd, stage_break=LOOP_BREAK),
                                                slot_code(lay, rd, "step_post", 0)) if x)),
        "check": program.add(_check_source(lay, rd)),
        "store": program.add("if alive__0:" + nl + _indent(nl.join(_store_all(lay)), 1)),
    }
    program.finish()
    flags: dict = {}
    code = {name: uniform_lookups(program.emit(i), flags) for name, i in seg.items()}

    def shared_slot(name: str) -> str:
        return shared_slot_code(lay, rd, name)

    shared = shared_lines(lay)
    shared_state = shared_state_lines(lay)
    arrays = [f"LV = np.zeros({max(1, program.n_slots) * L})", f"AL = np.zeros({L}, dtype=np.bool_)"]
    if program.int_slots:
        arrays.append(f"LI = np.zeros({len(program.int_slots) * L}, dtype=np.int64)")
    # the vector states the kernel keeps once a group, which its caller checks (lane_vectors.lanes_agree)
    shared_vectors = tuple(i for i, (local, _, _) in enumerate(lay.vstates) if local + "__0" in program.batch_wide)
    for i, (local, _, _) in enumerate(lay.vstates):
        if i in shared_vectors:  # one copy a group (lane_vectors)
            arrays.append(f"{local}{SHARED_SUFFIX} = np.zeros(VSO[{i + 1}] - VSO[{i}])")
            continue
        arrays += [f"{local}__v = np.zeros((VSO[{i + 1}] - VSO[{i}], {L}))",
                   f"{local}__ld__v = np.zeros((VSO[{i + 1}] - VSO[{i}], {L}))"]
        if f"{local}__v" in program.helper_columns:  # a lane's column, contiguous, for a helper
            arrays.append(f"{local}__vc = np.zeros(VSO[{i + 1}] - VSO[{i}])")
    # the group's lanes: L, or fewer in the last group; a value LLVM cannot fold either way (see
    # LaneProgram._emit_items); the lanes past them are not alive
    group_start = [f"base = g * {L}", f"n_lanes = min({L}, X.shape[0] - base)",
                   f"for l_unused in range(n_lanes, {L}):", "    AL[l_unused] = False"]
    declared = f"BATCH_WIDE_{L} = {shared_vectors!r}\n" if shared_vectors else ""
    # 512-bit vectors where the processor has them (simulation.vector_width)
    return WIDE_VECTORS_IMPORT + ROW_HELPERS + declared + loop_source(
        L, decorator='@njit(cache=True, fastmath=FASTMATH, error_model="numpy")',
        doc=f"""Advance instants n_begin <= n < n_end of the runs not stopped, in groups of {L} runs in
    lockstep (the last group may hold fewer), structure of arrays (fsmrac_cli.simulation.lanes).
    Returns the next record row.""",
        setup=nl.join([WIDE_VECTORS_CALL] + shared + arrays), load=nl.join(group_start + [code["load"]] + uniform_flag_lines(flags)), any_alive="AL.any()",
        groups=f"(X.shape[0] + {L - 1}) // {L}",
        shared_state=nl.join(shared_state), shared_setup=shared_slot("shared_setup"), run_setup=code["run_setup"],
        shared_sample=shared_slot("shared_sample"), sample=code["sample"], instant=code["instant"],
        record=code["record"], step=code["step"], check=code["check"],
        shared_sample_end=shared_slot("shared_sample_end"), shared_step=shared_slot("shared_step"),
        store=code["store"])
