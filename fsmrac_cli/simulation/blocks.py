"""The component contract: what a part of the closed loop gives the engine.

A :class:`Block` is one component's compiled side: its parameters (values, per
run), its state (initial values, per run), batch-wide parameters and state
(things that depend only on time, computed once per batch), the named signals
it records, and source templates for the slots of the one generic loop in
:mod:`.engine`. The engine renders the templates into one generated kernel
module (see there for why code generation).

Templates
---------
Python source, indented as a block body (no leading indentation), with
``{name}`` placeholders. A placeholder is, in this order:

- one of the block's own names (params, states, shared ..., temporaries listed
  in :attr:`Block.locals`): rendered as ``<role>_<name>``, unique in the kernel;
  a name of :meth:`Block.constants` is rendered as its integer literal;
- a *wire*: a name another block (or the engine) publishes with
  :meth:`Block.provides`; e.g. ``{p}``, ``{phi}`` (plant), ``{ail}`` (actuator
  output), ``{p_m}``, ``{phi_m}`` (sensor), ``{uc}``, ``{uad}`` (controller),
  ``{z}`` (reference state, a vector), ``{d_t}`` (disturbance at t). Engine
  wires: ``{h}`` plant step (s), ``{dt}`` sample time (s), ``{n}`` plant step
  index, ``{k}`` sample index, ``{j}`` sample index within the chunk,
  ``{n_begin}``, ``{r}`` the command (rad) at a sample, ``{run}`` the run index.

Literal braces are doubled (``{{``). Slots (in loop order):

``shared_setup``      once per kernel call, batch-wide (e.g. harmonic rotations)
``run_setup``         once per kernel call, per run (re-anchors, e.g. a sinusoid)
``shared_sample``     at each sample instant, before the runs (e.g. a basis resync)
``sample``            at each sample instant, per run: sensors, then controller
``instant``           every plant step, per run, before metrics and record
``accumulate``        every plant step, per run still going (metrics), before the record
``step_pre``          every plant step, per run, before the RK4 step (stage inputs)
``step_post``         every plant step, per run, after the RK4 step
``shared_sample_end`` at each sample instant, after the runs (e.g. advance harmonics)
``shared_step``       every plant step, after the runs (e.g. the reference model)

``sample_alone`` (optional) is a block's ``sample`` and ``shared_sample_end`` in one, for the
kernel that runs one run after another (``kernel_1``), where a run's batch-wide states are its own
copy: e.g. the Fourier basis advances each harmonic in the loop that reads it, one pass over them
instead of two. It must compute the same values; only the batch-wide states it leaves after a
run's last instant may differ (advanced once more), and nothing reads those. The batch kernel
keeps the two slots apart (its batch-wide code runs once for all runs).

Continuous states are integrated at the plant step by the scenario's
``simulation.integrator`` (classic RK4, or explicit Euler: one stage, at t): a
block lists them in :meth:`Block.derivatives` (state name -> derivative
template); inside a derivative template the continuous states, ``{ail}``,
``{delta}`` and ``{d}`` (the disturbance at that stage's time) refer to the
stage's values. ``{uc}`` is held over the sample (ZOH).

Adding a component is one module with a config model, a builder returning a
:class:`Block` subclass and one ``register`` line (README, "Adding a component").
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

SLOTS = ("shared_setup", "run_setup", "shared_sample", "sample", "instant", "accumulate", "step_pre",
         "step_post", "shared_sample_end", "shared_step", "sample_alone")


@dataclass(frozen=True)
class Signal:
    """A recorded signal: ``expr`` (a template) is stored every ``decimate`` plant steps.

    ``order`` sorts the record columns (the historical ones keep their order).
    """

    name: str
    units: str
    long_name: str
    expr: str
    order: float = 100.0


@dataclass(frozen=True)
class Bound:
    """A divergence check: the run stops when ``expr`` (a template, a bool) is False after a step."""

    expr: str
    text: str


class Block:
    """Base of every compiled component. Override what the component has; the rest is empty.

    ``role`` is set by the engine (the identifier prefix). Values returned by the
    data methods may differ from run to run in a batch, except the ``shared_*``
    ones, which must be equal in a batch (they enter the batch key).
    """

    role: str = ""
    #: temporaries the templates assign (rendered with the role prefix)
    locals: tuple[str, ...] = ()

    # -- data -------------------------------------------------------------
    def params(self) -> dict[str, float]:
        """Per-run scalar parameters (SI)."""
        return {}

    def states(self) -> dict[str, float]:
        """Per-run scalar states and their initial values."""
        return {}

    def vector_states(self) -> dict[str, np.ndarray]:
        """Per-run vector states (initial values); lengths equal within a batch."""
        return {}

    def shared_params(self) -> dict[str, float]:
        return {}

    def shared_ints(self) -> dict[str, int]:
        return {}

    def constants(self) -> dict[str, int]:
        """Integers pasted into the code as literals (part of the structure: a new value compiles a new
        kernel), for what indexes arrays and seldom varies, e.g. a basis part's offset in ``beta``:
        a literal index lets the compiler drop the negative-index wraparound of every access."""
        return {}

    def shared_vectors(self) -> dict[str, np.ndarray]:
        """Batch-wide constant vectors (e.g. a discretised matrix, flattened row-major)."""
        return {}

    def shared_states(self) -> dict[str, np.ndarray]:
        """Batch-wide state vectors (initial values), carried between chunks."""
        return {}

    def tables(self) -> dict[str, np.ndarray]:
        """Per-run 1-D tables (e.g. a gust); in templates ``{name}`` is the table and ``{name_n}`` its length."""
        return {}

    def streams(self) -> dict[str, Callable[[int], np.ndarray]]:
        """Per-run random inputs, one value per sample: ``draw(n)`` gives the next n; a stream
        with ``fill(out)`` (write the next ``out.size`` into ``out``, e.g.
        :class:`fsmrac_cli.signals.noise.Stream`) is drawn in place, chunk by chunk.
        In ``sample`` templates ``{name}`` is this sample's value."""
        return {}

    # -- code -------------------------------------------------------------
    def code(self) -> dict[str, str]:
        """Slot -> template (see the module docstring)."""
        return {}

    def derivatives(self) -> dict[str, str]:
        """Continuous state -> derivative template (RK4 at the plant step)."""
        return {}

    def outputs(self) -> dict[str, str]:
        """Wire -> expression template that may be evaluated at RK4 stages (``ail``, ``delta``)."""
        return {}

    def provides(self) -> dict[str, str]:
        """Wire -> own name: what other blocks may read."""
        return {}

    def signals(self) -> tuple[Signal, ...]:
        return ()

    def bounds(self) -> tuple[Bound, ...]:
        return ()

    def parts(self) -> list["Block"]:
        """Sub-blocks (a law's nominal part, basis parts, update rule), rendered after this
        block's ``sample`` code and before its ``sample_end`` code."""
        return []

    def sample_end(self) -> str:
        """``sample`` code that runs after the parts (e.g. ``uc = u_nom - uad``)."""
        return ""

    #: the vector state recorded as ``weights`` (with its labels), if any
    def recorded_vector(self) -> Optional[tuple[str, tuple[str, ...], str, str]]:
        """``(state name, labels, units, long name)`` or None."""
        return None

    def helpers(self) -> str:
        """Source of compiled helper functions the templates call (module level of the kernel;
        ``math``, ``np`` and ``njit`` are in scope), or "". Equal texts are emitted once."""
        return ""

    def structure(self) -> tuple:
        """What, besides the templates, the compiled code depends on (default: nothing)."""
        return ()
