"""The code generator of the engine: lays out the blocks of a run (:class:`Layout`), renders their
templates (:class:`Renderer`) and writes the source of the kernel module (:func:`generate`).

Hashing, writing, compiling and caching the generated module: :mod:`.engine`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Optional

from .blocks import SLOTS, Block, Signal
from .skeleton import loop_source

#: fastmath flags of the generated kernel (``simulation.fused_multiply_add: true``, the default): FMA
#: contraction only. LLVM decides it per basic block and by context (how many uses a product has,
#: what the SLP vectoriser pairs), so a differently shaped kernel (the SIMD one, simulation/lanes.py)
#: may fuse other products: with contraction, batches run through this scalar kernel. Never 'reassoc'
#: (sums reordered) and never nnan/ninf: the divergence checks need NaN.
FASTMATH = {"contract"}
#: ``simulation.fused_multiply_add: false``: no fastmath flag; every operation is rounded on its own
#: (IEEE 754), in every kernel shape alike, so the SIMD batch kernel is bit-identical to a run alone
FASTMATH_SEPARATE: set[str] = set()

#: engine wires usable in every template
ENGINE_WIRES = {"h": "h", "dt": "dt", "n": "n", "k": "k", "j": "j", "r": "r", "n_begin": "n_begin", "run": "run"}

#: signals the engine itself records
ENGINE_SIGNALS = (
    Signal("time", "s", "time", "{n} * {h}", 0),
    Signal("command", "rad", "roll-angle command r, as sampled by the controller", "{r}", 1),
)

HELPERS = '''
@njit(cache=True, inline="always")
def table_value(t, table, n, step):
    """Linear interpolation of ``table`` (``n`` valid entries, grid ``step``) at ``t``, held after the end;
    the index computed as ExternalDisturbance.evaluate computes it (``t / step``).

    Written with early returns: this shape compiles to branch-light code.
    """
    if n == 0:
        return 0.0
    x = t / step
    i = int(x)
    if i >= n - 1:
        return table[n - 1]
    return table[i] + (x - i) * (table[i + 1] - table[i])
'''

_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


class TemplateError(ValueError):
    pass


@dataclass
class Flat:
    """A block with its role, its parent (for ``sample_end``) and its own names."""

    role: str
    block: Block
    depth: int
    own: dict[str, str] = field(default_factory=dict)


def flatten(top: list[tuple[str, Block]]) -> list[Flat]:
    out: list[Flat] = []

    def visit(role: str, block: Block, depth: int) -> None:
        block.role = role
        out.append(Flat(role, block, depth))
        for i, part in enumerate(block.parts()):
            visit(f"{role}{i}", part, depth + 1)

    for role, block in top:
        visit(role, block, 0)
    return out


def structure_key(flat: list[Flat], integrator: str = "rk4", fused: bool = True) -> tuple:
    """What the generated code depends on: the integrator, the rounding of a*b + c, block types and
    their ``structure()``."""
    return ((integrator, fused),) + tuple((f.role, type(f.block).__module__, type(f.block).__qualname__, tuple(f.block.structure()),
                                  tuple(sorted(f.block.constants().items())))
                 for f in flat)


# ---------------------------------------------------------------------------
# layout: where every name lives in the kernel's arrays
# ---------------------------------------------------------------------------
@dataclass
class Layout:
    flat: list[Flat]
    states: list[tuple[str, Flat, str]] = field(default_factory=list)      # (local, block, name)
    params: list[tuple[str, Flat, str]] = field(default_factory=list)
    vstates: list[tuple[str, Flat, str]] = field(default_factory=list)
    sparams: list[tuple[str, Flat, str]] = field(default_factory=list)
    sints: list[tuple[str, Flat, str]] = field(default_factory=list)
    svectors: list[tuple[str, Flat, str]] = field(default_factory=list)
    sstates: list[tuple[str, Flat, str]] = field(default_factory=list)
    tables: list[tuple[str, Flat, str]] = field(default_factory=list)
    streams: list[tuple[str, Flat, str]] = field(default_factory=list)
    wires: dict[str, str] = field(default_factory=dict)                    # wire -> local
    outputs: dict[str, tuple[Flat, str]] = field(default_factory=dict)     # wire -> (block, template)
    continuous: list[tuple[str, Flat, str]] = field(default_factory=list)  # (local, block, derivative)
    signals: list[tuple[Signal, Flat]] = field(default_factory=list)
    recorded: Optional[tuple[str, Flat]] = None                            # (local of the vector, block)

    @classmethod
    def of(cls, flat: list[Flat]) -> "Layout":
        lay = cls(flat)
        for f in flat:
            b = f.block

            def add(kind: list, names) -> None:
                for name in names:
                    local = f"{f.role}_{name}"
                    if name in f.own:
                        raise TemplateError(f"{type(b).__name__}: name {name!r} declared twice")
                    f.own[name] = local
                    kind.append((local, f, name))

            add(lay.states, b.states())
            add(lay.params, b.params())
            add(lay.vstates, b.vector_states())
            add(lay.sparams, b.shared_params())
            constants = b.constants()
            # a shared int that is also a constant (a block written before constants()) is the constant
            add(lay.sints, {name: v for name, v in b.shared_ints().items() if name not in constants})
            for name, value in constants.items():
                if name in f.own:
                    raise TemplateError(f"{type(b).__name__}: name {name!r} declared twice")
                f.own[name] = str(int(value)) if int(value) >= 0 else f"({int(value)})"
            add(lay.svectors, b.shared_vectors())
            add(lay.sstates, b.shared_states())
            add(lay.tables, b.tables())
            for name in b.tables():
                f.own[f"{name}_n"] = f"{f.role}_{name}_n"
            add(lay.streams, b.streams())
            for name in b.locals:
                f.own.setdefault(name, f"{f.role}_{name}")
            for wire, name in b.provides().items():
                if wire in lay.wires or wire in ENGINE_WIRES:
                    raise TemplateError(f"wire {wire!r} provided twice ({type(b).__name__})")
                if name not in f.own:
                    raise TemplateError(f"{type(b).__name__} provides {wire!r} as unknown name {name!r}")
                lay.wires[wire] = f.own[name]
            for wire, template in b.outputs().items():
                lay.outputs[wire] = (f, template)
            for name, derivative in b.derivatives().items():
                if name not in b.states():
                    raise TemplateError(f"{type(b).__name__}: continuous state {name!r} is not in states()")
                lay.continuous.append((f.own[name], f, derivative))
            for signal in b.signals():
                lay.signals.append((signal, f))
            if b.recorded_vector() is not None:
                lay.recorded = (f.own[b.recorded_vector()[0]], f)
        engine = Flat("engine", Block(), 0)
        lay.signals = [(s, engine) for s in ENGINE_SIGNALS] + lay.signals
        lay.signals.sort(key=lambda item: item[0].order)
        names = [s.name for s, _ in lay.signals]
        if len(set(names)) != len(names):
            raise TemplateError(f"a recorded signal name is declared twice: {names}")
        return lay

    @property
    def signal_info(self) -> dict[str, tuple[str, str]]:
        return {s.name: (s.units, s.long_name) for s, _ in self.signals}


# ---------------------------------------------------------------------------
# rendering templates
# ---------------------------------------------------------------------------
_STAGE_D = {1: "d_t", 2: "d_half", 3: "d_half", 4: "d_next"}
_FIELD = re.compile(r"\{([A-Za-z_][A-Za-z0-9_]*)\}")


class Renderer:
    """Renders templates: own names and wires to kernel locals, per lane (``__<l>``) for per-run
    names, at an RK4 stage (``_<stage>``) for continuous states."""

    def __init__(self, lay: Layout) -> None:
        self.lay = lay
        self.continuous = {local for local, _, _ in lay.continuous}
        self.shared = {local for kind in (lay.sparams, lay.sints, lay.svectors, lay.sstates) for local, _, _ in kind}

    def _local(self, local: str, stage: Optional[int], lane: Optional[int]) -> str:
        if not _IDENT.match(local):  # a constant's literal
            return local
        if stage is not None and stage > 1 and local in self.continuous:
            local = f"{local}_{stage}"
        if lane is not None and local not in self.shared:
            local = f"{local}__{lane}"
        return local

    def name(self, f: Flat, name: str, stage: Optional[int], lane: Optional[int]) -> str:
        lay = self.lay
        if stage is not None and stage > 1 and name in lay.outputs:
            owner, template = lay.outputs[name]
            return "(" + self.render(owner, template, stage, lane) + ")"
        if name == "d" and stage is not None:
            return self._local(self.lay.wires[_STAGE_D[stage]], None, lane)
        if name in f.own:
            return self._local(f.own[name], stage, lane)
        if name in lay.wires:
            return self._local(lay.wires[name], stage, lane)
        if name in lay.outputs:
            owner, template = lay.outputs[name]
            text = self.render(owner, template, stage, lane)
            return text if _IDENT.match(text) else "(" + text + ")"
        if name in ENGINE_WIRES:
            return f"run__{lane}" if name == "run" and lane is not None else ENGINE_WIRES[name]
        raise TemplateError(f"{type(f.block).__name__} (role {f.role}): unknown name {{{name}}} in a template; "
                            f"known: own {sorted(f.own)}, wires {sorted(lay.wires) + sorted(lay.outputs)}")

    def render(self, f: Flat, template: str, stage: Optional[int] = None, lane: Optional[int] = None) -> str:
        text = template.replace("{{", "\0").replace("}}", "\1")
        text = _FIELD.sub(lambda m: self.name(f, m.group(1), stage, lane), text)
        if "{" in text or "}" in text:
            raise TemplateError(f"{type(f.block).__name__}: malformed placeholder in {template!r}")
        return text.replace("\0", "{").replace("\1", "}")


# ---------------------------------------------------------------------------
# integrators of the continuous states (uc held over the step)
# ---------------------------------------------------------------------------
def _rk4_step(lay: Layout, rd: "Renderer") -> str:
    """Classic RK4 over every continuous state, for lane 0: the scalar kernel's code, which the SIMD
    kernel rewrites into lane loops (simulation/lanes.py)."""
    rk = []
    cont = lay.continuous

    def deriv(stage: int) -> None:
        for local, f, template in cont:
            rk.append(f"k{stage}_{local}__0 = " + rd.render(f, template, stage, 0))

    deriv(1)
    for stage, factor in ((2, "hh"), (3, "hh"), (4, "h")):
        for local, _, _ in cont:
            rk.append(f"{local}_{stage}__0 = {local}__0 + {factor} * k{stage - 1}_{local}__0")
        deriv(stage)
    for local, _, _ in cont:
        v = f"{local}__0"
        rk.append(f"{v} = {v} + h6 * (k1_{v} + 2.0 * k2_{v} + 2.0 * k3_{v} + k4_{v})")
    return "\n".join(rk)


def _euler_step(lay: Layout, rd: "Renderer") -> str:
    """Explicit (forward) Euler at the plant step, ``x+ = x + h f(x, t)``, as the published codes
    integrate: every derivative at the current state (stage 1, the disturbance at t), then the update
    (lane 0, as :func:`_rk4_step`)."""
    out = [f"k1_{local}__0 = " + rd.render(f, template, 1, 0) for local, f, template in lay.continuous]
    out += [f"{local}__0 = {local}__0 + h * k1_{local}__0" for local, _, _ in lay.continuous]
    return "\n".join(out)


#: ``simulation.integrator`` -> generator of the step of the continuous states
INTEGRATORS = {"rk4": _rk4_step, "euler": _euler_step}

# ---------------------------------------------------------------------------
# the generated kernel
# ---------------------------------------------------------------------------
def generate(lay: Layout, integrator: str = "rk4", fused: bool = True, extra_kernels: str = "") -> str:
    """Source of the kernel module for this layout: ``kernel_1``, the continuous states advanced by
    ``integrator`` (a key of :data:`INTEGRATORS`), compiled with :data:`FASTMATH` if ``fused`` else
    :data:`FASTMATH_SEPARATE`; ``extra_kernels``: source appended (the SIMD batch kernel)."""
    if integrator not in INTEGRATORS:
        raise TemplateError(f"unknown integrator {integrator!r}; known: {sorted(INTEGRATORS)}")
    for f in lay.flat:
        unknown = set(f.block.code()) - set(SLOTS)
        if unknown:
            raise TemplateError(f"{type(f.block).__name__}: unknown slot(s) {sorted(unknown)}; slots: {SLOTS}")
    header = ('"""Generated by fsmrac_cli.simulation.engine: do not edit (the file name is the hash of its\n'
              'sources; an edit to a component gives a new file)."""\n\n'
              "import math\n\nimport numpy as np\nfrom numba import njit\n\n"
              f"FASTMATH = set({sorted(FASTMATH if fused else FASTMATH_SEPARATE)!r})\n")
    extra = "".join(dict.fromkeys(f.block.helpers() for f in lay.flat if f.block.helpers()))
    source = header + HELPERS + extra + _kernel(lay, integrator) + extra_kernels
    # drop the blank lines empty slots leave
    return "\n".join(line for line in source.split("\n") if line.strip()) + "\n"


def slot_code(lay: Layout, rd: Renderer, name: str, lane: Optional[int]) -> str:
    """The per-run code of slot ``name`` for ``lane``: every block's template in block order; for
    ``sample``, sensors and controllers in block order and a block's sample_end after its parts."""
    out = []
    if name == "sample":
        pending: list[tuple[int, Flat]] = []
        for f in lay.flat:
            while pending and pending[-1][0] >= f.depth:
                _, parent = pending.pop()
                out.append(rd.render(parent, parent.block.sample_end(), None, lane))
            code = f.block.code().get("sample", "")
            if code:
                out.append(rd.render(f, code, None, lane))
            if f.block.sample_end():
                pending.append((f.depth, f))
        while pending:
            _, parent = pending.pop()
            out.append(rd.render(parent, parent.block.sample_end(), None, lane))
    else:
        for f in lay.flat:
            code = f.block.code().get(name, "")
            if code:
                out.append(rd.render(f, code, None, lane))
    return "\n".join(t for t in out if t)


def shared_slot_code(lay: Layout, rd: Renderer, name: str) -> str:
    """The batch-wide code of slot ``name`` (once per step or sample, not per run)."""
    return "\n".join(rd.render(f, f.block.code()[name]) for f in lay.flat if f.block.code().get(name))


def load_lines(lay: Layout, l: int, L: int) -> list[str]:
    """Lane ``l`` of group ``g``: its run index, whether it is going, and its states, parameters,
    vector states (views of VS) and tables."""
    return ([f"run__{l} = g * {L} + {l}", f"alive__{l} = stop[run__{l}] < 0"]
            + [f"{local}__{l} = X[run__{l}, {i}]" for i, (local, _, _) in enumerate(lay.states)]
            + [f"{local}__{l} = P[run__{l}, {i}]" for i, (local, _, _) in enumerate(lay.params)]
            + [f"{local}__{l} = VS[run__{l}, VSO[{i}]:VSO[{i + 1}]]" for i, (local, _, _) in enumerate(lay.vstates)]
            + [x for i, (local, _, _) in enumerate(lay.tables)
               for x in (f"{local}__{l} = TAB[{i}, run__{l}]", f"{local}_n__{l} = TABN[{i}, run__{l}]")])


def store_lines(lay: Layout, l: int) -> list[str]:
    """The scalar states of lane ``l`` back into X (its vector states are views of VS)."""
    return [f"X[run__{l}, {i}] = {local}__{l}" for i, (local, _, _) in enumerate(lay.states)]


def shared_lines(lay: Layout) -> list[str]:
    """The batch-wide parameters, integers and vectors, once per kernel call."""
    return ([f"{local} = SP[{i}]" for i, (local, _, _) in enumerate(lay.sparams)]
            + [f"{local} = SI[{i}]" for i, (local, _, _) in enumerate(lay.sints)]
            + [f"{local} = SV[SVO[{i}]:SVO[{i + 1}]]" for i, (local, _, _) in enumerate(lay.svectors)])


def shared_state_lines(lay: Layout) -> list[str]:
    """The batch-wide states of a group (views of its copy ``S`` of SS)."""
    return [f"{local} = S[SSO[{i}]:SSO[{i + 1}]]" for i, (local, _, _) in enumerate(lay.sstates)]


def stream_lines(lay: Layout, l: int) -> list[str]:
    """This sample's value of every random input of lane ``l``."""
    return [f"{local}__{l} = STREAM[{i}, run__{l}, j]" for i, (local, _, _) in enumerate(lay.streams)]


def ordered_bounds(lay: Layout) -> list[tuple[Flat, object]]:
    """Every divergence bound, the limits block's first, in the order the kernel numbers them."""
    bounds = [(f, b) for f in lay.flat if f.role == "lim" for b in f.block.bounds()]
    return bounds + [(f, b) for f in lay.flat if f.role != "lim" for b in f.block.bounds()]


def check_chain(lay: Layout, rd: Renderer, l: int) -> str:
    """Lane ``l`` stops at the first bound that fails (its step and the bound's number recorded)."""
    chain = []
    for i, (f, b) in enumerate(ordered_bounds(lay)):
        chain.append(f"{'if' if i == 0 else 'elif'} not ({rd.render(f, b.expr, None, l)}):")
        chain.append(f"    stop[run__{l}] = n + 1\n    reason[run__{l}] = {i}\n    alive__{l} = False")
    return "\n".join(chain)


def record_lines(lay: Layout, rd: Renderer, l: int) -> list[str]:
    """Row ``row`` of lane ``l``'s record: every signal, the recorded vector, the row count."""
    rec = [f"record[run__{l}, row, {c}] = {rd.render(f, signal.expr, None, l)}"
           for c, (signal, f) in enumerate(lay.signals)]
    if lay.recorded is not None:
        local = f"{lay.recorded[0]}__{l}"
        rec.append(f"for i in range({local}.shape[0]):\n    wrecord[run__{l}, row, i] = {local}[i]")
    rec.append(f"rows[run__{l}] = row + 1")
    return rec


def _kernel(lay: Layout, integrator: str) -> str:
    """``kernel_1``: a run alone, and the runs of a batch one after another (the vectorised batch
    kernel is simulation/lanes.py). A run that stops ends the step loop before its next step, so
    no statement needs a guard."""
    rd = Renderer(lay)
    nl = "\n"

    def slot(name: str) -> str:
        return slot_code(lay, rd, name, 0)

    return loop_source(
        1, decorator="@njit(cache=True, fastmath=FASTMATH)",
        doc="""Advance instants n_begin <= n < n_end of the runs not stopped, one run after another
    (n_begin a multiple of m). Returns the next record row.""",
        setup=nl.join(shared_lines(lay)), load=nl.join(load_lines(lay, 0, 1)), any_alive="(alive__0)",
        shared_state=nl.join(shared_state_lines(lay)), shared_setup=shared_slot_code(lay, rd, "shared_setup"),
        run_setup=slot("run_setup"), shared_sample=shared_slot_code(lay, rd, "shared_sample"),
        sample=nl.join(stream_lines(lay, 0) + [slot("sample")]),
        instant=nl.join([slot("instant"), slot("accumulate")]), record=nl.join(record_lines(lay, rd, 0)),
        step=nl.join([slot("step_pre"), INTEGRATORS[integrator](lay, rd), slot("step_post")]),
        check=check_chain(lay, rd, 0), shared_sample_end=shared_slot_code(lay, rd, "shared_sample_end"),
        shared_step=shared_slot_code(lay, rd, "shared_step"), store=nl.join(store_lines(lay, 0)))


def bound_texts(lay: Layout) -> list[str]:
    """Divergence reasons, in the order the kernel numbers them."""
    return [b.text for _, b in ordered_bounds(lay)]
