"""Per-run vectors that the SIMD batch kernel keeps once per group instead of once per lane (used
by :mod:`.lane_rewrite` and :mod:`.lanes`).

A vector state whose every store writes a value the same for every run, at an index the same for
every run, outside any branch or loop that differs across runs (FS-MRAC's regressor: the bias and
the Fourier harmonics of the shared time, thesis (4.25)), holds in every lane what it holds in
lane 0, as long as the lanes start a chunk with equal values. The batch kernel then keeps it as
one array ``<v>__s`` that every lane reads (a load hoisted out of the lane loop) instead of an
``(n, L)`` array stored lane by lane: on the challenge, 2N + 1 stores a lane a sample and as many
loads in the weight update (the kernel took 0.93x the time, 41 rounds in turn: docs/performance.md).

The start is checked where the kernel is called (:func:`lanes_agree`): where a group's live runs
do not hold bit-equal values of such a vector, the call's runs go through ``kernel_1``, so a run
stays bit-identical to the run alone whatever its batch. A stopped lane is not reset to its chunk-start copy of the
vector (it reads the group's, which keeps it finite as before); its values are never stored again.
"""

from __future__ import annotations

import ast
from typing import Callable

import numpy as np

from .lane_ast import assigned, names

#: the suffix of a batch-wide vector's array in the SIMD kernel
SHARED_SUFFIX = "__s"


def _parents(node: ast.AST) -> dict[int, ast.AST]:
    return {id(child): parent for parent in ast.walk(node) for child in ast.iter_child_nodes(parent)}


def _reads_ok(node: ast.AST, name: str, mentions_run: Callable[[ast.AST], bool]) -> bool:
    """Whether every mention of ``name`` in ``node`` reads one element at an index the same for every
    run (``v[i]``) or the size (``v.shape``): not the whole vector (a helper's argument, a slice)."""
    parents = _parents(node)
    for n in ast.walk(node):
        if not (isinstance(n, ast.Name) and n.id == name):
            continue
        parent = parents.get(id(n))
        if isinstance(parent, ast.Attribute) and parent.attr == "shape":
            continue
        if isinstance(parent, ast.Subscript) and parent.value is n and isinstance(parent.ctx, ast.Load) \
                and not isinstance(parent.slice, ast.Slice) and not mentions_run(parent.slice):
            continue
        return False
    return True


def _is_store(target: ast.AST, name: str) -> bool:
    return isinstance(target, ast.Subscript) and isinstance(target.value, ast.Name) and target.value.id == name


def _stays(stmts: list[ast.stmt], name: str, chunk_copy: str, mentions_run, per_run: bool, seen: dict) -> bool:
    """Whether ``stmts`` (under a per-run branch or loop if ``per_run``) keep vector ``name``
    batch-wide (module doc); ``chunk_copy``: its chunk-start copy, whose statements the batch-wide
    form drops (the copy and a stopped lane's reset); ``seen``: each statement's names, by id (the
    vectors are asked about one after another)."""
    for stmt in stmts:
        mentioned = seen.get(id(stmt))
        if mentioned is None:
            mentioned = seen[id(stmt)] = names(stmt)
        if name not in mentioned or (chunk_copy in mentioned and not isinstance(stmt, (ast.If, ast.For, ast.While))):
            continue
        if isinstance(stmt, (ast.For, ast.While)):
            head = stmt.iter if isinstance(stmt, ast.For) else stmt.test
            inner = per_run or isinstance(stmt, ast.While) or mentions_run(head)
            if not (_reads_ok(head, name, mentions_run) and _stays(stmt.body, name, chunk_copy, mentions_run, inner, seen)
                    and not stmt.orelse):
                return False
        elif isinstance(stmt, ast.If):
            inner = per_run or mentions_run(stmt.test)
            if not (_reads_ok(stmt.test, name, mentions_run)
                    and _stays(stmt.body, name, chunk_copy, mentions_run, inner, seen)
                    and _stays(stmt.orelse, name, chunk_copy, mentions_run, inner, seen)):
                return False
        elif isinstance(stmt, (ast.Assign, ast.AugAssign)):
            targets = stmt.targets if isinstance(stmt, ast.Assign) else [stmt.target]
            value = stmt.value
            if len(targets) == 1 and isinstance(targets[0], ast.Name) and targets[0].id == name:
                if isinstance(stmt, ast.AugAssign) or name in names(value):
                    return False      # the chunk's load binds it (from VS); nothing else may
                continue
            if len(targets) == 1 and _is_store(targets[0], name):
                index = targets[0].slice
                if per_run or isinstance(index, ast.Slice) or mentions_run(index) or mentions_run(value) \
                        or not (_reads_ok(index, name, mentions_run) and _reads_ok(value, name, mentions_run)):
                    return False
                continue
            if isinstance(value, ast.Name) and value.id == name and len(targets) == 1 \
                    and isinstance(targets[0], ast.Subscript) and isinstance(targets[0].value, ast.Name) \
                    and targets[0].value.id == "VS":
                continue              # a run's vector states stored
            if any(name in names(t) for t in targets) \
                    or not _reads_ok(value, name, mentions_run):
                return False
        elif not _reads_ok(stmt, name, mentions_run):
            return False
    return True


def stored(segments: list[list[ast.stmt]]) -> set[str]:
    """The names of the arrays that ``segments`` store an element or a slice of (one walk)."""
    out: set[str] = set()
    for stmt in (stmt for segment in segments for stmt in segment):
        for n in ast.walk(stmt):
            if isinstance(n, (ast.Assign, ast.AugAssign)):
                out.update(t.value.id for t in (n.targets if isinstance(n, ast.Assign) else [n.target])
                           if isinstance(t, ast.Subscript) and isinstance(t.value, ast.Name))
    return out


def batch_wide(candidates: dict[str, str], segments: list[list[ast.stmt]], mentions_run, seen: dict) -> set[str]:
    """The vectors of ``candidates`` (lane-0 name -> its chunk-start copy's name; each one
    :func:`stored` in ``segments``: one never stored holds per-run data) that ``segments`` keep
    batch-wide (module doc), given ``mentions_run`` (whether code differs across runs, with the
    vectors asked about taken as batch-wide); ``seen``: the statements' names, kept between calls."""
    stmts = [stmt for segment in segments for stmt in segment]
    return {name for name, copy in candidates.items() if _stays(stmts, name, copy, mentions_run, False, seen)}


def drops(stmt: ast.stmt, chunk_copies: set[str]) -> bool:
    """Whether the batch-wide form leaves ``stmt`` out: it copies a batch-wide vector to its
    chunk-start copy, or back (a stopped lane's reset)."""
    return bool(chunk_copies) and isinstance(stmt, ast.Assign) and any(
        isinstance(n, ast.Name) and n.id in chunk_copies for n in ast.walk(stmt))


def floats_before(stmt: ast.stmt, group: list[ast.stmt], vectors: set[str]) -> bool:
    """Whether a shared ``stmt`` that stores into a batch-wide vector may go before the open lane
    loop ``group`` instead of ending it: the loop neither mentions the vector nor assigns a name the
    statement reads (``beta[0] = 1.0`` amid a controller's per-run lines)."""
    if not (isinstance(stmt, ast.Assign) and len(stmt.targets) == 1 and isinstance(stmt.targets[0], ast.Subscript)
            and isinstance(stmt.targets[0].value, ast.Name) and stmt.targets[0].value.id in vectors):
        return False
    read = names(stmt)
    return not any(stmt.targets[0].value.id in names(other) or read & assigned(other) for other in group)


def lanes_agree(VS: np.ndarray, VSO: np.ndarray, stop: np.ndarray, vectors: tuple, lanes: int) -> bool:
    """Whether, in every group of ``lanes`` runs, the runs still going hold bit-equal values of each
    batch-wide vector state (indices ``vectors`` of ``VSO``): the SIMD kernel's assumption."""
    for start in range(0, VS.shape[0], lanes):
        going = np.flatnonzero(stop[start:start + lanes] < 0) + start
        if going.size < 2:
            continue
        for i in vectors:
            values = VS[going, VSO[i]:VSO[i + 1]].view(np.int64)
            if not (values == values[0]).all():
                return False
    return True
