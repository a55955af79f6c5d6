"""Small questions about Python syntax trees that the lane rewrite asks (:mod:`.lane_rewrite`,
:mod:`.lane_vectors`): which names a statement mentions or binds, and copies of statements."""

from __future__ import annotations

import ast


def names(node: ast.AST) -> set[str]:
    return {n.id for n in ast.walk(node) if isinstance(n, ast.Name)}


def names_in_order(node: ast.AST) -> list[str]:
    """The names of ``node`` in the order they appear, once each: slots numbered in this order give
    the same source in every process (a set's order follows the string hash, random per process)."""
    return list(dict.fromkeys(n.id for n in ast.walk(node) if isinstance(n, ast.Name)))


def assigned(node: ast.AST) -> set[str]:
    """Names a statement binds anywhere inside it (targets, loop variables)."""
    out: set[str] = set()
    for n in ast.walk(node):
        if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store):
            out.add(n.id)
    return out


def loop_variable_only(stmts: list[ast.stmt], name: str, bound: bool = False) -> bool:
    """Whether every use of ``name`` in ``stmts`` is inside a ``for`` loop that binds it."""
    for stmt in stmts:
        if isinstance(stmt, ast.For):
            binds = isinstance(stmt.target, ast.Name) and stmt.target.id == name
            if not bound and (name in names(stmt.iter) or (not binds and name in names(stmt.target))):
                return False
            if not loop_variable_only(stmt.body, name, bound or binds):
                return False
            if not loop_variable_only(stmt.orelse, name, bound):
                return False
        elif isinstance(stmt, (ast.If, ast.While)):
            if not bound and name in names(stmt.test):
                return False
            if not (loop_variable_only(stmt.body, name, bound) and loop_variable_only(stmt.orelse, name, bound)):
                return False
        elif not bound and name in names(stmt):
            return False
    return True


def copy_stmt(node: ast.AST) -> ast.AST:
    return ast.parse(ast.unparse(node)).body[0]


def copy_expr(node: ast.expr) -> ast.expr:
    return ast.parse(ast.unparse(node), mode="eval").body
