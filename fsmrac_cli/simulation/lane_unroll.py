"""A shared loop around one lane loop, unrolled: ``UNROLL`` of its iterations in one lane loop, a
lane's running sums kept in registers between them (the SIMD batch kernel, :mod:`.lane_rewrite`).

A template's loop over a vector, e.g. the weight update ``for i in range(W.shape[0])`` with the
squared norm summed in it, becomes in the SIMD kernel a loop over ``i`` around a lane loop, and the
lane loop adds into the norm's ``LV`` slot: a load, an add and a store per weight and lane group,
each load waiting for the store before it (numba's arrays may alias, so LLVM keeps the sum in
memory), and the lane loop's set-up (trip count, alias checks) paid per weight. Unrolled, the
lane loop takes ``UNROLL`` weights at once and the sum stays in a register between them. The
challenge's SIMD kernel, in ``benchmarks/ablate.py`` against the code before (this VM swings, so
the runs disagree): 0.920x the time by hand (41 rounds), 0.969x as generated (101 rounds),
bit-identical; unrolled by 7 (its 21 weights in three blocks) about 2 % less again, not taken, as
that fits one ``N``.

Each run's arithmetic is unchanged, in the same order: the lanes are independent (a lane loop's
iterations share nothing), so lane ``l`` doing iterations ``i, i + 1, ...`` before lane ``l + 1``
computes what the loops one after another computed, and a lane's sum still adds its terms in order
of ``i``. Only plain loops qualify (:func:`unrollable`); the iterations past the last whole block
run as before.
"""

from __future__ import annotations

import ast
from typing import Callable, Optional

from .lane_ast import assigned, copy_stmt, loop_variable_only, names
from .skeleton import _indent

#: iterations of a shared loop in one lane loop
UNROLL = 4


def _range_bounds(node: ast.For) -> Optional[tuple[ast.expr, ast.expr]]:
    """(start, stop) of ``for name in range(stop)`` or ``range(start, stop)``, else None."""
    call = node.iter
    if not (isinstance(node.target, ast.Name) and isinstance(call, ast.Call) and isinstance(call.func, ast.Name)
            and call.func.id == "range" and not call.keywords and 1 <= len(call.args) <= 2):
        return None
    return (ast.Constant(0), call.args[0]) if len(call.args) == 1 else (call.args[0], call.args[1])


def unrollable(node: ast.For, shared: list[ast.stmt], lane: list[ast.stmt], segments: list[list[ast.stmt]],
               batch_wide: set[str]) -> bool:
    """Whether the shared loop ``node``, whose body is the shared statements ``shared`` then one lane
    loop of the per-run statements ``lane``, can be unrolled: a ``range`` loop whose variable is used
    only inside loops that bind it (no value is left after it); plain assignments only (no call, no
    branch, no inner loop), none rebinding the loop variable or a batch-wide vector; and the shared
    statements set names (renamed in each copy) or elements of arrays the lane loop never reads, so
    that the copies' shared statements may all go before the one lane loop."""
    if _range_bounds(node) is None or node.orelse:
        return False
    variable = node.target.id
    if not all(loop_variable_only(stmts, variable) for stmts in segments):
        return False
    for stmt in shared + lane:
        if not isinstance(stmt, (ast.Assign, ast.AugAssign)) or variable in assigned(stmt):
            return False
        if any(isinstance(n, (ast.Call, ast.Lambda, ast.NamedExpr)) for n in ast.walk(stmt)):
            return False
    if any(isinstance(t, ast.Name) and t.id in batch_wide
           for stmt in lane for t in (stmt.targets if isinstance(stmt, ast.Assign) else [stmt.target])):
        return False
    read_by_lanes = set().union(*(names(stmt) for stmt in lane))
    for stmt in shared:
        targets = stmt.targets if isinstance(stmt, ast.Assign) else [stmt.target]
        for target in targets:
            if isinstance(target, ast.Subscript) and isinstance(target.value, ast.Name):
                if target.value.id in read_by_lanes:
                    return False
            elif not isinstance(target, ast.Name):
                return False
    return True


class _Substitute(ast.NodeTransformer):
    def __init__(self, mapping: dict[str, Callable[[], ast.expr]]) -> None:
        self.mapping = mapping

    def visit_Name(self, node: ast.Name):
        make = self.mapping.get(node.id)
        if make is None:
            return node
        new = make()
        if isinstance(new, ast.Name):
            return ast.Name(new.id, node.ctx)
        return new


def copies(node: ast.For, shared: list[ast.stmt], lane: list[ast.stmt], block: str,
           suffix: str) -> tuple[list[ast.stmt], list[ast.stmt]]:
    """The shared and lane statements of ``UNROLL`` iterations: in copy ``j`` the loop variable is
    ``block + j`` and each name the shared statements set is renamed ``<name><suffix>_<j>``."""
    variable = node.target.id
    renamed = set().union(*(assigned(stmt) for stmt in shared))
    out_shared: list[ast.stmt] = []
    out_lane: list[ast.stmt] = []
    for j in range(UNROLL):
        mapping: dict[str, Callable[[], ast.expr]] = {
            variable: lambda j=j: ast.BinOp(ast.Name(block, ast.Load()), ast.Add(), ast.Constant(j))}
        mapping.update({name: (lambda name=name, j=j: ast.Name(f"{name}{suffix}_{j}", ast.Load())) for name in renamed})
        out_shared += [_Substitute(mapping).visit(copy_stmt(stmt)) for stmt in shared]
        out_lane += [_Substitute(mapping).visit(copy_stmt(stmt)) for stmt in lane]
    return out_shared, out_lane


def _slot_offset(node: ast.AST) -> Optional[int]:
    """``c`` of a lane slot ``LV[c + l]``, else None."""
    if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name) and node.value.id == "LV":
        index = node.slice
        if isinstance(index, ast.BinOp) and isinstance(index.op, ast.Add) and isinstance(index.left, ast.Constant) \
                and isinstance(index.right, ast.Name) and index.right.id == "l":
            return int(index.left.value)
    return None


def sums_in_registers(body: list[ast.stmt], suffix: str) -> list[ast.stmt]:
    """``body`` (rewritten lane statements) with every ``LV`` slot it adds into (``LV[c + l] += ...``)
    read once into a local before it and stored once after: the same values, without a round trip
    through memory per term."""
    sums = sorted({_slot_offset(stmt.target) for stmt in body if isinstance(stmt, ast.AugAssign)} - {None})
    if not sums:
        return body

    class Local(ast.NodeTransformer):
        def visit_Subscript(self, node: ast.Subscript):
            offset = _slot_offset(node)
            if offset in sums:
                return ast.Name(f"sum{suffix}_{offset}", node.ctx)
            return self.generic_visit(node)

    def slot(offset: int, ctx) -> ast.Subscript:
        return ast.Subscript(ast.Name("LV", ast.Load()),
                             ast.BinOp(ast.Constant(offset), ast.Add(), ast.Name("l", ast.Load())), ctx)

    load = [ast.Assign([ast.Name(f"sum{suffix}_{c}", ast.Store())], slot(c, ast.Load())) for c in sums]
    store = [ast.Assign([slot(c, ast.Store())], ast.Name(f"sum{suffix}_{c}", ast.Load())) for c in sums]
    return load + [Local().visit(stmt) for stmt in body] + store


def block_bounds(node: ast.For, text: Callable[[ast.expr], str], block: str) -> tuple[list[str], str, str]:
    """The unrolled loop's set-up and header, the statement that ends its body, and the loop's stop,
    as source (``text`` renders a shared expression): whole blocks of ``UNROLL`` iterations from the
    start, counted by ``block``, where the remainder then starts (a ``while`` loop: numba's ``range``
    with a step measured slower here)."""
    start, stop = (text(e) for e in _range_bounds(node))
    return [f"{block} = {start}", f"while {block} + {UNROLL - 1} < {stop}:"], f"{block} += {UNROLL}", stop


def unrolled_lines(node: ast.For, shared: list[ast.stmt], lane: list[ast.stmt], program, number: int,
                   rest: Callable[[], list[str]]) -> list[str]:
    """Source of the shared loop ``node`` (shared statements ``shared``, then one lane loop of the
    per-run statements ``lane``) unrolled, or [] where it does not qualify (:func:`unrollable`).
    ``program``: the lane rewrite's :class:`~.lane_rewrite.LaneProgram` (its parsed segments and
    batch-wide vectors; it renders shared expressions and statements and lane loops); ``number``
    names this loop's locals; ``rest`` gives the loop's body as it was (the remainder)."""
    if not unrollable(node, shared, lane, program.parsed, program.batch_wide):
        return []
    suffix, block = f"__u{number}", f"i_unrolled{number}"
    header, step, stop = block_bounds(node, program.shared_text, block)
    shared_copies, lane_copies = copies(node, shared, lane, block, suffix)
    inner = [program.shared_line(stmt) for stmt in shared_copies]
    inner += program.lane_loop(lane_copies, lambda parts: sums_in_registers(parts, suffix)) + [step]
    return header + [_indent("\n".join(inner), 1).rstrip("\n"), f"for {node.target.id} in range({block}, {stop}):",
                     _indent("\n".join(rest() or ["pass"]), 1).rstrip("\n")]


__all__ = ["UNROLL", "unrolled_lines"]
