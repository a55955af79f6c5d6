"""Which per-run statements of the SIMD batch kernel get a lane loop of their own, and which of
those loops run only where a lane needs them (used by :mod:`.lane_rewrite`)."""

from __future__ import annotations

import ast

from .skeleton import _indent

#: calls that compile to a branch-free instruction (abs, min, max, sqrt: a select or one
#: instruction; math's transcendental functions are LLVM intrinsics, calls without branches)
_STRAIGHT_CALLS = {"abs", "min", "max", "float", "int", "bool"}
#: statements (the ``if`` itself included) up to which a per-run branch stays inside its lane loop
_SHORT_BRANCH = 6


def rare_branch(parts: list[ast.stmt]) -> bool:
    """Whether a lane loop is one long ``if`` (no ``else``) on a comparison free of calls but
    :data:`_STRAIGHT_CALLS`: a run stopping, a term switched off for the whole batch (a lane's flag,
    such as its being alive, is set in most lanes, and its loop is left as it is)."""
    return len(parts) == 1 and isinstance(parts[0], ast.If) and not parts[0].orelse \
        and isinstance(parts[0].test, ast.Compare) and not any(
        isinstance(n, ast.Call) and not (isinstance(n.func, ast.Name) and n.func.id in _STRAIGHT_CALLS)
        for n in ast.walk(parts[0].test))


def guarded(branch: ast.If, loop: list[str]) -> list[str]:
    """``loop`` run only where a lane takes ``branch``: the lanes that do are counted first, in a
    loop that vectorises, since the branchy loop costs every step even where no lane takes it (the
    stop check: 4 % of the challenge's SIMD kernel). Every lane that takes it does as before."""
    return ["n_taken = 0", "for l in range(n_lanes):", f"    n_taken += {ast.unparse(branch.test)}",
            "if n_taken:", _indent("\n".join(loop), 1).rstrip("\n")]


def branches(stmt: ast.stmt) -> bool:
    """Whether a per-run statement holds control flow the scalar kernel keeps as branches (a loop,
    an ``if`` around calls or loops, a call of a compiled helper, which has its own branches): it
    gets a lane loop of its own, so that the straight code around it vectorises."""
    if isinstance(stmt, (ast.For, ast.While)):
        return True
    if isinstance(stmt, ast.If) and sum(isinstance(n, ast.stmt) for n in ast.walk(stmt)) > _SHORT_BRANCH:
        return True                  # a long branch (e.g. a run stopping): not if-converted either
    for node in ast.walk(stmt):
        if isinstance(node, ast.Call):
            fn = node.func
            if isinstance(fn, ast.Name) and fn.id in _STRAIGHT_CALLS:
                continue
            if isinstance(fn, ast.Name) or isinstance(stmt, ast.If):
                return True          # a helper function, or a call inside a branch (not if-converted)
        if isinstance(node, (ast.For, ast.While)):
            return True
    return False
