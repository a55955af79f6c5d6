"""What every controller is: a compiled law block (see :mod:`fsmrac_cli.simulation.blocks`),
its reference model, its design report and what analyses may ask of it.

Every law shipped so far has a linear nominal part (sampled every ``sample_time``,
held in between)::

    u_nom = -k_plant . [p_m, phi_m, u, u'] - k_ref . z + k_int * S + k_cmd * r
    uc = u_nom - uad

``z`` is the reference-model state with ``∫ phi_r dt`` appended, advanced by its
exact zero-order-hold discretisation at every plant step with ``r`` held
(identical to advancing it at the sample time, and it gives the reference
between samples for the metrics); ``S = sum_j phi_m,j * dt`` is the controller's
integral of the measured roll angle (forward rectangle rule, the measurement
being known only at samples). ``uad = W' beta`` for the adaptive laws
(:mod:`.adaptive`), 0 otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from ..plant import ActuatorModel
from ..registry import Registry
from ..simulation.blocks import Block, Signal
from .updates import leakage_coefficients  # noqa: F401  (historical import place)

#: reference-model state size held by the kernel (MFC: 4 + integral; smaller models are zero-padded)
REFERENCE_SIZE = 5


@dataclass(frozen=True)
class DesignContext:
    """What a controller design may read from the scenario besides its own section."""

    actuator: ActuatorModel
    reference_omega: float
    reference_zeta: float
    sample_time: float
    plant_step: float
    #: ``[p, phi]`` (rad/s, rad) the reference model (and a law's own references and predictors)
    #: start at: the plant's initial state with ``reference: {initial: plant}``, else at rest
    initial_state: tuple[float, float] = (0.0, 0.0)


class ReferenceModel(Block):
    """``z+ = A z + B r`` at every plant step (exact ZOH of the continuous model), batch-wide:
    it depends only on the command and the design, so a batch computes it once."""

    locals = ("t0", "t1", "t2", "t3", "t4")

    def __init__(self, a: np.ndarray, b: np.ndarray, initial=(0.0, 0.0)) -> None:
        n = a.shape[0]
        self.A = np.zeros((REFERENCE_SIZE, REFERENCE_SIZE))
        self.A[:n, :n] = a
        self.B = np.zeros(REFERENCE_SIZE)
        self.B[:n] = np.asarray(b).reshape(-1)
        #: ``z`` at t = 0: ``[p_r, phi_r]`` as given (the integral and any further state at 0)
        self.initial = np.zeros(REFERENCE_SIZE)
        self.initial[:2] = initial

    def shared_vectors(self):
        return {"A": self.A.ravel().copy(), "B": self.B.copy()}

    def shared_states(self):
        return {"z": self.initial.copy()}

    def code(self):
        lines = [f"{{t{i}}} = {{B}}[{i}] * {{r}}" for i in range(REFERENCE_SIZE)]
        lines.append(f"for q in range({REFERENCE_SIZE}):")
        lines.append("    zq = {z}[q]")
        lines += [f"    {{t{i}}} += {{A}}[{REFERENCE_SIZE * i} + q] * zq" for i in range(REFERENCE_SIZE)]
        lines += [f"{{z}}[{i}] = {{t{i}}}" for i in range(REFERENCE_SIZE)]
        return {"shared_step": "\n".join(lines)}

    def provides(self):
        return {"z": "z"}

    def signals(self):
        return (
            Signal("reference_roll_rate", "rad/s", "reference-model roll rate", "{z}[0]", 6),
            Signal("reference_roll_angle", "rad", "reference-model roll angle", "{z}[1]", 7),
        )


class LinearNominal(Block):
    """``u_nom`` above; state ``S`` (``angle_sum``, rad s)."""

    locals = ("u_nom",)

    def __init__(self, k_plant, k_ref, k_int: float, k_cmd: float) -> None:
        self.k_plant = np.zeros(4)
        self.k_plant[:] = k_plant
        self.k_ref = np.zeros(REFERENCE_SIZE)
        self.k_ref[: len(k_ref)] = k_ref
        self.k_int, self.k_cmd = float(k_int), float(k_cmd)

    def params(self):
        out = {f"kp{i}": float(v) for i, v in enumerate(self.k_plant)}
        out.update({f"kr{i}": float(v) for i, v in enumerate(self.k_ref)})
        out.update(k_int=self.k_int, k_cmd=self.k_cmd)
        return out

    def states(self):
        return {"angle_sum": 0.0}

    def code(self):
        return {"sample": (
            "{u_nom} = {k_cmd} * {r} + {k_int} * {angle_sum} - "
            "({kp0} * {p_m} + {kp1} * {phi_m} + {kp2} * {ail} + {kp3} * {ail_rate})\n"
            "{u_nom} -= " + " + ".join(f"{{kr{i}}} * {{z}}[{i}]" for i in range(REFERENCE_SIZE)) + "\n"
            "{angle_sum} += {phi_m} * {dt}"
        )}

    def provides(self):
        return {"u_nom": "u_nom"}


class ControllerLaw(Block):
    """A controller: a compiled block that sets ``uc`` (rad) at every sample.

    Subclasses give :meth:`parts` (e.g. a nominal part, basis parts, an update
    rule) and the code; the base holds ``uc`` and ``uad`` (held between samples,
    recorded) and the design report. Analyses ask, never compare ``kind``:
    :meth:`capabilities` (what an analysis may need: ``adaptive``, ``mfc_design`` and
    what a law :attr:`offers`, e.g. ``delay_margin``), :meth:`linearisation`.
    """

    def __init__(self, kind: str, reference: ReferenceModel, nominal: Optional[Block] = None,
                 report: Optional[dict] = None) -> None:
        self.kind = kind
        self.reference = reference
        self.nominal = nominal
        self.report: dict[str, Any] = report or {}

    # -- capabilities ---------------------------------------------------------
    adaptive = False
    #: the law is the chapter-2 MFC design (its transfer functions apply as they are)
    uses_mfc_design = False
    basis_labels: tuple[str, ...] = ()
    #: further capabilities the law offers analyses (each a method or attribute it defines)
    offers: tuple[str, ...] = ()

    def capabilities(self) -> frozenset[str]:
        """What the law offers analyses (:mod:`fsmrac_cli.analysis.registry` matches it with what each needs)."""
        return frozenset((*(("adaptive",) if self.adaptive else ()), *(("mfc_design",) if self.uses_mfc_design else ()),
                          *self.offers))

    @property
    def n_basis(self) -> int:
        return len(self.basis_labels)

    def linearisation(self) -> Optional[dict]:
        """Data for the linearised adaptive loop (:mod:`fsmrac_cli.analysis.stability`), or None."""
        return None

    # -- block ----------------------------------------------------------------
    def states(self):
        return {"uc": 0.0, "uad": 0.0, "wn2": 0.0}

    def parts(self):
        return [self.nominal] if self.nominal is not None else []

    def sample_end(self):
        return "{uc} = {u_nom} - {uad}"

    def provides(self):
        return {"uc": "uc", "uad": "uad", "wn2": "wn2"}

    def signals(self):
        return (
            Signal("aileron_command", "rad", "commanded aileron uc, held between samples", "{uc}", 8),
            Signal("adaptive_input", "rad", "adaptive input uad = W' beta (0 without adaptation)", "{uad}", 12),
        )

    def kernel_block(self) -> "ControllerLaw":
        return self


def matrix_report(**arrays) -> dict[str, Any]:
    """Design numbers as nested lists for JSON and tables."""
    return {k: (np.asarray(v).tolist() if isinstance(v, np.ndarray) else v) for k, v in arrays.items()}


CONTROLLERS: Registry[ControllerLaw] = Registry("controller")
