"""The rewrite of a kernel's per-run code into lane loops (structure of arrays), for the SIMD batch
kernel of :mod:`.lanes` (see there for the layout, the rules and why each run stays bit-identical)."""

from __future__ import annotations

import ast
from dataclasses import dataclass, field
from typing import Callable, Optional, Union

from .generator import Layout, TemplateError
from .lane_ast import assigned as _assigned, copy_expr as _copy_expr, copy_stmt as _copy, names as _names
from .lane_ast import loop_variable_only as _loop_variable_only, names_in_order as _names_in_order
from .lane_branches import branches, guarded, rare_branch
from .lane_unroll import unrolled_lines
from .lane_vectors import SHARED_SUFFIX, batch_wide, drops, floats_before, stored
from .skeleton import _indent

_SUFFIX = "__0"
#: a line of per-run code that ends the lane loop before it (a ``pass``, which the scalar kernel
#: never holds): the SIMD rendering puts it between RK4 stages and between a sample's blocks
LOOP_BREAK = "pass"


@dataclass
class Group:
    """One lane loop: statements every run executes, in order."""

    stmts: list[ast.stmt]
    index: int


@dataclass
class Shared:
    """A loop or branch the same for every run, with its rewritten bodies; or a shared statement."""

    node: ast.stmt
    bodies: list[list["Item"]] = field(default_factory=list)


Item = Union[Group, Shared]


class LaneProgram:
    """The rewrite of a kernel's per-run code into lane loops over ``L`` runs (see the module doc).

    ``segments`` are the pieces of per-run code (lane-0 source), each rewritten on its own; names
    shared between segments (states, parameters, temporaries) get their ``LV`` offsets from all of
    them at once, so :meth:`emit` may only be called after every segment is added.
    """

    def __init__(self, lay: Layout, L: int) -> None:
        self.L = L
        self.vectors = {local + _SUFFIX for local, _, _ in lay.vstates}
        self.vectors |= {local + "__ld" + _SUFFIX for local, _, _ in lay.vstates}
        #: vectors kept once per group, not per lane (lane_vectors), and their chunk-start copies
        self.batch_wide: set[str] = set()
        self.chunk_copies: set[str] = set()
        self._copies = {local + _SUFFIX: local + "__ld" + _SUFFIX for local, _, _ in lay.vstates}
        self.tables = {local + _SUFFIX: i for i, (local, _, _) in enumerate(lay.tables)}
        self.table_sizes = {local + "_n" + _SUFFIX: i for i, (local, _, _) in enumerate(lay.tables)}
        persistent = [local for local, _, _ in lay.states] + [local for local, _, _ in lay.params]
        persistent += [local + "__ld" for local, _, _ in lay.states]
        self.slots: dict[str, int] = {name + _SUFFIX: i for i, name in enumerate(persistent)}
        self.persistent = set(self.slots)
        self.int_slots: dict[str, int] = {}
        #: batch-wide integers the templates may compute indices from (sizes, constants' names)
        self.int_shared = {local for local, _, _ in lay.sints}
        self.raw: set[str] = set()      # template temporaries (no suffix) that differ across runs
        self.helper_columns: set[str] = set()  # vectors (kernel names) passed whole to a helper
        self.segments: list[list[Item]] = []
        self.groups: list[Group] = []
        self.parsed: list[list[ast.stmt]] = []
        self._n_hoisted = 0
        self._n_unrolled = 0

    # -- analysis ---------------------------------------------------------------------------
    def _per_run_name(self, name: str) -> bool:
        return (name.endswith(_SUFFIX) and name not in self.batch_wide) or name in self.raw

    def _mentions_run(self, node: ast.AST) -> bool:
        """Whether ``node`` reads or writes anything that differs across runs (a vector's
        ``.shape`` does not: it is the same for every run of a batch)."""
        shape_of = {id(n.value) for n in ast.walk(node)
                    if isinstance(n, ast.Attribute) and n.attr == "shape" and isinstance(n.value, ast.Name)}
        return any(isinstance(n, ast.Name) and id(n) not in shape_of and self._per_run_name(n.id)
                   for n in ast.walk(node))

    def _is_shared_control(self, stmt: ast.stmt) -> bool:
        if isinstance(stmt, ast.For):
            return not stmt.orelse and isinstance(stmt.target, ast.Name) and not self._mentions_run(stmt.iter) \
                and not self._per_run_name(stmt.target.id)
        if isinstance(stmt, ast.If):
            return not self._mentions_run(stmt.test)
        return False

    def _collect_raw(self, stmts: list[ast.stmt], per_run_branch: bool = False) -> bool:
        """Add the template temporaries whose value differs across runs: set from a per-run value,
        or set inside a branch whose condition differs across runs. A loop variable is per-run
        only if its range is."""
        changed = False
        for stmt in stmts:
            new: set[str] = set()
            if isinstance(stmt, (ast.Assign, ast.AugAssign, ast.AnnAssign)):
                if per_run_branch or self._mentions_run(stmt.value):
                    targets = stmt.targets if isinstance(stmt, ast.Assign) else [stmt.target]
                    new = {n.id for t in targets for n in ast.walk(t)
                           if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}
            elif isinstance(stmt, ast.For):
                if self._mentions_run(stmt.iter):
                    new = {n for n in _assigned(stmt.target)}
                changed |= self._collect_raw(stmt.body, per_run_branch)
            elif isinstance(stmt, ast.If):
                branch = per_run_branch or self._mentions_run(stmt.test)
                changed |= self._collect_raw(stmt.body, branch)
                changed |= self._collect_raw(stmt.orelse, branch)
            elif isinstance(stmt, ast.While):
                changed |= self._collect_raw(stmt.body, True)
            new = {n for n in new if not n.endswith(_SUFFIX)} - self.raw
            if new:
                self.raw |= new
                changed = True
        return changed

    def add(self, source: str) -> int:
        """Add a segment of per-run code (lane-0 source); returns its number for :meth:`emit`."""
        self.parsed.append(ast.parse(source).body if source.strip() else [])
        return len(self.parsed) - 1

    def _split(self, stmts: list[ast.stmt]) -> list[Item]:
        out: list[Item] = []
        for stmt in stmts:
            if self._is_shared_control(stmt):
                bodies = [self._split(stmt.body)] + ([self._split(stmt.orelse)] if isinstance(stmt, ast.If) else [])
                out.append(Shared(stmt, bodies))
            elif self._mentions_run(stmt):
                if branches(stmt):
                    group = Group([stmt], len(self.groups))
                    self.groups.append(group)
                    out.append(group)
                    out.append(Shared(ast.Pass()))   # the next statements start a new lane loop
                elif out and isinstance(out[-1], Group):
                    out[-1].stmts.append(stmt)
                else:
                    group = Group([stmt], len(self.groups))
                    self.groups.append(group)
                    out.append(group)
            elif out and isinstance(out[-1], Group) and floats_before(stmt, out[-1].stmts, self.batch_wide):
                out.insert(len(out) - 1, Shared(stmt))  # a batch-wide store need not end the lane loop
            else:
                out.append(Shared(stmt))
        return out

    def finish(self) -> None:
        """Classify every name of every segment; decide which per-run scalars need an ``LV`` slot."""
        self._find_batch_wide()
        self.segments = [self._split(stmts) for stmts in self.parsed]
        where: dict[str, set[int]] = {}
        for group in self.groups:
            for stmt in group.stmts:
                for name in _names_in_order(stmt):
                    if self._per_run_name(name):
                        where.setdefault(name, set()).add(group.index)
        self._assignments = [n for g in self.groups for st in g.stmts for n in ast.walk(st)
                             if isinstance(n, (ast.Assign, ast.AugAssign))]
        for name, groups in where.items():
            if name in self.vectors or name in self.tables or name in self.table_sizes or name in self.persistent \
                    or name in self.chunk_copies:
                continue
            if name in ("run" + _SUFFIX, "alive" + _SUFFIX):
                continue
            only = next(iter(groups))
            if name in self.raw:
                # a template's own temporary (e.g. a loop's w_new): a register of its one lane loop;
                # a loop variable may be one in several (each loop binds it before every use)
                if len(groups) > 1 and not all(_loop_variable_only(self.groups[g].stmts, name) for g in groups):
                    raise TemplateError(f"the template temporary {name!r} is used in two lane loops: "
                                        "name it in the block's locals")
            elif len(groups) == 1 and self._first_is_store(self.groups[only].stmts, name):
                pass  # a register of its one lane loop
            elif self._is_int(name):
                self.int_slots[name] = len(self.int_slots)
            else:
                self.slots[name] = len(self.slots)

    def _find_batch_wide(self) -> None:
        """The batch-wide vectors (lane_vectors) and the per-run template temporaries: each depends on
        the other (a temporary set from a batch-wide vector is not per-run), so from every vector
        batch-wide down to those that stay so (a vector never stored is per-run data from the start)."""
        self.batch_wide = set(self._copies) & stored(self.parsed)
        seen: dict = {}
        while True:
            self.raw = set()
            while any(self._collect_raw(stmts) for stmts in self.parsed):
                pass
            kept = batch_wide({v: self._copies[v] for v in self.batch_wide}, self.parsed, self._mentions_run, seen)
            if kept == self.batch_wide:
                break
            self.batch_wide = kept
        self.chunk_copies = {self._copies[v] for v in self.batch_wide}
        self.vectors -= self.batch_wide | self.chunk_copies
        self.parsed = [[s for s in stmts if not drops(s, self.chunk_copies)] for stmts in self.parsed]

    def _is_int(self, name: str, seen: frozenset = frozenset()) -> bool:
        """Whether every value assigned to ``name`` is an integer (an index kept across lane loops:
        it goes to the integer array ``LI``, since ``LV`` holds floats)."""
        values = []
        for node in self._assignments:
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            if any(isinstance(t, ast.Name) and t.id == name for t in targets):
                values.append(node.value)
        return bool(values) and all(self._int_expr(v, seen | {name}) for v in values)

    def _int_expr(self, node: ast.expr, seen: frozenset) -> bool:
        if isinstance(node, ast.Constant):
            return isinstance(node.value, int) and not isinstance(node.value, bool)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
            return node.func.id in ("int", "len")
        if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Attribute):
            return node.value.attr == "shape"
        if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub, ast.Mult, ast.FloorDiv, ast.Mod)):
            return self._int_expr(node.left, seen) and self._int_expr(node.right, seen)
        if isinstance(node, ast.IfExp):
            return self._int_expr(node.body, seen) and self._int_expr(node.orelse, seen)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            return self._int_expr(node.operand, seen)
        if isinstance(node, ast.Name):
            return node.id not in seen and self._is_int(node.id, seen) if node.id.endswith(_SUFFIX) \
                else node.id in self.int_shared
        return False

    @staticmethod
    def _first_is_store(stmts: list[ast.stmt], name: str) -> bool:
        """Whether the first statement of a lane loop that mentions ``name`` sets it unconditionally
        without reading it (then the name can be a register of that loop)."""
        for stmt in stmts:
            if name not in _names(stmt):
                continue
            if isinstance(stmt, ast.Assign) and name not in _names(stmt.value):
                return any(isinstance(t, ast.Name) and t.id == name for t in stmt.targets)
            if isinstance(stmt, ast.For) and isinstance(stmt.target, ast.Name) and stmt.target.id == name:
                return name not in _names(stmt.iter)
            return False
        return False

    # -- emission ----------------------------------------------------------------------------
    def emit(self, segment: int) -> str:
        return "\n".join(self._emit_items(self.segments[segment]))

    def _emit_items(self, items: list[Item]) -> list[str]:
        lines: list[str] = []
        for item in items:
            if isinstance(item, Group):
                lines += self.lane_loop(item.stmts)
            elif not item.bodies:
                if not isinstance(item.node, ast.Pass):
                    lines.append(self.shared_line(item.node))
            else:
                node = item.node
                if isinstance(node, ast.For):
                    unrolled = self._unrolled(node, item.bodies[0])
                    if unrolled:
                        lines += unrolled
                        continue
                    lines.append(f"for {ast.unparse(node.target)} in {self.shared_text(node.iter)}:")
                    lines.append(_indent("\n".join(self._emit_items(item.bodies[0]) or ["pass"]), 1).rstrip("\n"))
                else:
                    lines.append(f"if {self.shared_text(node.test)}:")
                    lines.append(_indent("\n".join(self._emit_items(item.bodies[0]) or ["pass"]), 1).rstrip("\n"))
                    if item.bodies[1]:
                        lines.append("else:")
                        lines.append(_indent("\n".join(self._emit_items(item.bodies[1])), 1).rstrip("\n"))
        return lines

    def lane_loop(self, stmts: list[ast.stmt], finish: Optional[Callable] = None) -> list[str]:
        """The lane loop of the per-run statements ``stmts`` (rewritten on copies), its lane-uniform loads
        bound before it (:meth:`_hoisted`); ``finish`` edits the rewritten statements last (lane_unroll's
        sums in registers). [] if nothing is left to run."""
        rewriter = _Rewrite(self)
        parts: list[ast.stmt] = []
        for stmt in stmts:
            done = rewriter.visit(_copy(stmt))
            parts += done if isinstance(done, list) else [done]
        before, parts = self._hoisted([p for p in parts if not isinstance(p, ast.Pass)])
        parts = finish(parts) if finish is not None else parts
        body = [ast.unparse(ast.fix_missing_locations(part)) for part in parts]
        if not body:
            return []
        # the lane count as a run-time value (n_lanes = L): with a literal trip count LLVM unrolls the
        # loop whole, and the SLP vectoriser, unable to prove LV, the vectors and the shared arrays
        # apart, leaves most of it scalar; the loop vectoriser vectorises it behind run-time alias
        # checks (measured on the challenge, with the hoisting below: 2.6x a run alone, against 1.7x
        # with the literal)
        loop = ["for l in range(n_lanes):", _indent("\n".join(body), 1).rstrip("\n")]
        return before + (guarded(parts[0], loop) if rare_branch(parts) else loop)

    def shared_line(self, node: ast.stmt) -> str:
        """A statement the same for every run; a batch-wide vector in it is the group's copy."""
        if _names(node) & self.batch_wide:
            node = ast.fix_missing_locations(_Rewrite(self).visit(_copy(node)))
        return ast.unparse(node)

    def _unrolled(self, node: ast.For, body: list[Item]) -> list[str]:
        """A shared loop of shared statements and then one lane loop, unrolled (lane_unroll); []
        where it does not qualify."""
        if not body or not isinstance(body[-1], Group) or not all(
                isinstance(b, Shared) and not b.bodies and not isinstance(b.node, ast.Pass) for b in body[:-1]):
            return []
        lines = unrolled_lines(node, [b.node for b in body[:-1]], body[-1].stmts, self, self._n_unrolled,
                               lambda: self._emit_items(body))
        self._n_unrolled += bool(lines)
        return lines

    def _hoisted(self, body: list[ast.stmt]) -> tuple[list[str], list[ast.stmt]]:
        """A lane loop's loads that are the same for every lane (``ctl1_hc[q]``, ``ref_z[0]``), read
        unconditionally from an array the loop neither writes nor passes to a call, bound once before
        the loop: otherwise the vectoriser re-reads them per lane and checks on every entry that the
        loop's stores miss them. The same element is read before the same statements, so no value
        changes; loads under a branch or an inner loop stay where they are (they may be guarded)."""
        assigned = set().union(*(_assigned(s) for s in body)) | {"l"}
        barred = assigned | {n.value.id for s in body for n in ast.walk(s) if isinstance(n, ast.Subscript)
                             and isinstance(n.ctx, ast.Store) and isinstance(n.value, ast.Name)}
        barred |= {a.id for s in body for n in ast.walk(s) if isinstance(n, ast.Call)
                   for a in n.args if isinstance(a, ast.Name)}
        before: list[str] = []
        names: dict[str, str] = {}
        program = self

        class Hoist(ast.NodeTransformer):
            def visit_Subscript(self, node: ast.Subscript):
                if isinstance(node.ctx, ast.Load) and isinstance(node.value, ast.Name) \
                        and node.value.id not in barred and not (_names(node.slice) & assigned):
                    key = ast.unparse(node)
                    if key not in names:
                        names[key] = f"lane_u{program._n_hoisted}"
                        program._n_hoisted += 1
                        before.append(f"{names[key]} = {key}")
                    return ast.Name(names[key], ast.Load())
                return self.generic_visit(node)

            def keep(self, node: ast.AST) -> ast.AST:   # read under a condition, or maybe not at all
                return node
            visit_If = visit_For = visit_While = visit_IfExp = visit_BoolOp = keep

        return before, [Hoist().visit(stmt) for stmt in body]

    def shared_text(self, expr: ast.expr) -> str:
        """A condition or range the same for every run (it may read a vector's ``.shape``)."""
        return ast.unparse(ast.fix_missing_locations(_Rewrite(self).visit(_copy_expr(expr))))

    @property
    def n_slots(self) -> int:
        return len(self.slots)


def _lane() -> ast.Name:
    return ast.Name("l", ast.Load())


def _run_index() -> ast.expr:
    return ast.BinOp(ast.Name("base", ast.Load()), ast.Add(), _lane())


class _Rewrite(ast.NodeTransformer):
    """One statement of a lane loop: per-run names to their lane's element."""

    def __init__(self, program: LaneProgram) -> None:
        self.p = program

    def visit_Attribute(self, node: ast.Attribute):
        if node.attr == "shape" and isinstance(node.value, ast.Name) and node.value.id in self.p.vectors:
            return ast.Attribute(ast.Name(_vector(node.value.id), ast.Load()), "shape", node.ctx)
        return self.generic_visit(node)

    def visit_Subscript(self, node: ast.Subscript):
        value = node.value
        if isinstance(value, ast.Name) and value.id in self.p.vectors:
            index = self.visit(node.slice)
            return ast.Subscript(ast.Name(_vector(value.id), ast.Load()), ast.Tuple([index, _lane()], ast.Load()),
                                 node.ctx)
        if isinstance(value, ast.Name) and value.id in self.p.tables:
            index = self.visit(node.slice)
            return ast.Subscript(ast.Name("TAB", ast.Load()),
                                 ast.Tuple([ast.Constant(self.p.tables[value.id]), _run_index(), index], ast.Load()),
                                 node.ctx)
        return self.generic_visit(node)

    def _through_copies(self, stmt: ast.stmt, expressions: list[ast.AST]):
        """A statement that passes a whole per-run vector to a helper: the helper gets the lane's
        column copied into the vector's contiguous buffer ``<v>__vc`` (allocated once per kernel call;
        a compiled helper may need contiguity, e.g. ``reshape``), copied back after the statement
        (the helper may write into it)."""
        vectors: list[str] = []
        for expr in expressions:
            for node in ast.walk(expr):
                if isinstance(node, ast.Call):
                    for i, arg in enumerate(node.args):
                        if isinstance(arg, ast.Name) and arg.id in self.p.vectors:
                            if arg.id not in vectors:
                                vectors.append(arg.id)
                            node.args[i] = ast.Name(_vector(arg.id) + "c", ast.Load())
        if not vectors:
            return None
        self.p.helper_columns |= {_vector(v) for v in vectors}
        targets = stmt.targets if isinstance(stmt, ast.Assign) else [getattr(stmt, "target", None)]
        if any(isinstance(n, ast.Name) and n.id in vectors for t in targets if t is not None for n in ast.walk(t)):
            raise TemplateError("a statement writes a vector it also passes to a helper")
        column = [ast.Slice(), _lane()]
        before = [ast.Assign([ast.Subscript(ast.Name(_vector(v) + "c", ast.Load()), ast.Slice(), ast.Store())],
                             ast.Subscript(ast.Name(_vector(v), ast.Load()), ast.Tuple(list(column), ast.Load()),
                                           ast.Load()))
                  for v in vectors]
        after = [ast.Assign([ast.Subscript(ast.Name(_vector(v), ast.Load()), ast.Tuple(list(column), ast.Load()),
                                           ast.Store())], ast.Name(_vector(v) + "c", ast.Load())) for v in vectors]
        return before + [self.generic_visit(stmt)] + after

    def visit_Expr(self, node: ast.Expr):
        return self._through_copies(node, [node.value]) or self.generic_visit(node)

    def visit_AugAssign(self, node: ast.AugAssign):
        return self._through_copies(node, [node.value]) or self.generic_visit(node)

    def visit_If(self, node: ast.If):
        if self._through_copies(node, [node.test]) is not None:
            raise TemplateError("a condition passes a whole vector to a helper")
        node = self.generic_visit(node)
        node.body = [s for s in node.body if not isinstance(s, ast.Pass)] or [ast.Pass()]  # dropped lines
        return node

    def visit_Call(self, node: ast.Call):
        # the engine's table lookup reads the lane's row in place (a row view per call would cost
        # two reference-count calls per lookup)
        if isinstance(node.func, ast.Name) and node.func.id == "table_value" and len(node.args) == 4 \
                and isinstance(node.args[1], ast.Name) and node.args[1].id in self.p.tables:
            t, table, size, step = node.args
            return ast.Call(ast.Name("table_value_row", ast.Load()),
                            [self.visit(t), ast.Name("TAB", ast.Load()), ast.Constant(self.p.tables[table.id]),
                             _run_index(), self.visit(size), self.visit(step)], [])
        return self.generic_visit(node)

    def visit_Assign(self, node: ast.Assign):
        if drops(node, self.p.chunk_copies):
            return ast.Pass()
        copied = self._through_copies(node, [node.value])
        if copied is not None:
            return copied
        # a table's or vector's binding at load time: tables are read in place, vectors copied below
        if len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            name = node.targets[0].id
            if name in self.p.tables or name in self.p.table_sizes:
                return ast.Pass()
            if name in self.p.batch_wide:  # the group's one copy, from any lane still going (all agree)
                target = ast.Subscript(ast.Name(_shared_vector(name), ast.Load()), ast.Slice(), ast.Store())
                return ast.If(ast.Subscript(ast.Name("AL", ast.Load()), _lane(), ast.Load()),
                              [ast.Assign([target], self.visit(node.value))], [])
            if name in self.p.vectors:
                target = ast.Subscript(ast.Name(_vector(name), ast.Load()),
                                       ast.Tuple([ast.Slice(), _lane()], ast.Load()), ast.Store())
                return ast.Assign([target], self.visit(node.value))
            if name == "run" + _SUFFIX:
                return ast.Pass()
        return self.generic_visit(node)

    def visit_Name(self, node: ast.Name):
        name = node.id
        p = self.p
        if name == "run" + _SUFFIX:
            return _run_index()
        if name == "alive" + _SUFFIX:
            return ast.Subscript(ast.Name("AL", ast.Load()), _lane(), node.ctx)
        if name in p.batch_wide:
            return ast.Name(_shared_vector(name), node.ctx)
        if name in p.vectors:
            if isinstance(node.ctx, ast.Store):
                raise TemplateError(f"a template rebinds the vector {name!r}")
            return ast.Subscript(ast.Name(_vector(name), ast.Load()), ast.Tuple([ast.Slice(), _lane()], ast.Load()),
                                 ast.Load())
        if name in p.tables:
            return ast.Subscript(ast.Name("TAB", ast.Load()),
                                 ast.Tuple([ast.Constant(p.tables[name]), _run_index()], ast.Load()), ast.Load())
        if name in p.table_sizes:
            return ast.Subscript(ast.Name("TABN", ast.Load()),
                                 ast.Tuple([ast.Constant(p.table_sizes[name]), _run_index()], ast.Load()), ast.Load())
        if name in p.slots:
            offset = ast.BinOp(ast.Constant(p.slots[name] * p.L), ast.Add(), _lane())
            return ast.Subscript(ast.Name("LV", ast.Load()), offset, node.ctx)
        if name in p.int_slots:
            offset = ast.BinOp(ast.Constant(p.int_slots[name] * p.L), ast.Add(), _lane())
            return ast.Subscript(ast.Name("LI", ast.Load()), offset, node.ctx)
        return node


def _vector(name: str) -> str:
    return name[: -len(_SUFFIX)] + "__v"


def _shared_vector(name: str) -> str:
    return name[: -len(_SUFFIX)] + SHARED_SUFFIX
