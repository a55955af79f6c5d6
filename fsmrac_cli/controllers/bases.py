"""Basis parts of the adaptive laws, ``basis: [part, ...]``; their outputs are concatenated.

- ``state``: measured-state terms (3.11), by default the thesis wing-rock basis
  ``[phi, p, |phi| p, |p| p, p^3]``; the term formulas are the plant's
  (:data:`fsmrac_cli.plant.delta_wing.TERMS`) evaluated at ``(phi_m, p_m)``.
- ``fourier``: (4.38) ``[1, cos(k w0 t) (k = 1..N), sin(k w0 t) (k = 1..N)]``,
  ``w0 = 2 pi / T``; it depends only on time, so a batch computes it once per
  sample: one rotation per harmonic and sample, re-anchored exactly every
  :data:`RESYNC_SAMPLES` samples (rounding drift below 1e-12).

A part fills ``beta[off:off + n]`` and adds its share of ``uad = W' beta``.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, field_validator

from ..plant.delta_wing import TERMS, term_expr
from ..plant.presets import THESIS_TERMS
from ..registry import Registry
from ..schema import ComponentConfig
from ..simulation.blocks import Block

RESYNC_SAMPLES = 4096


class BasisPart(Block):
    """A basis part: ``size`` entries from offset ``off`` (set by the law), ``labels``."""

    offset = 0
    labels: tuple[str, ...] = ()

    @property
    def size(self) -> int:
        return len(self.labels)

    def constants(self):
        return {"off": self.offset}

    #: sum of beta_i^2 at zero state and all t, when constant (for the linearised loop), else None
    def norm2_at_zero_state(self):
        return None


def known_terms(value: tuple[str, ...], what: str) -> tuple[str, ...]:
    """``value`` if it is a non-empty list of wing-rock terms of :data:`TERMS`, else the message
    a term list of a basis part gives (the state basis, the network's inputs)."""
    unknown = [t for t in value if t not in TERMS]
    if unknown or not value:
        raise ValueError(f"unknown or no {what} {unknown}; fix: use terms from {list(TERMS)}")
    return value


class StateConfig(ComponentConfig):
    """``{kind: state, terms: [phi, p, |phi|p, |p|p, p^3]}`` (3.11)."""

    kind: Literal["state"] = "state"
    terms: tuple[str, ...] = THESIS_TERMS

    @field_validator("terms")
    @classmethod
    def _known(cls, value):
        return known_terms(value, "basis terms")


class StateBasis(BasisPart):
    def __init__(self, config: StateConfig) -> None:
        self.terms = tuple(config.terms)
        self.labels = tuple(t.replace("|p|p", "|p| p").replace("|phi|p", "|phi| p") for t in self.terms)

    def structure(self):
        return self.terms

    def code(self):
        lines = []
        for i, term in enumerate(self.terms):
            lines.append(f"{{beta}}[{{off}} + {i}] = " + term_expr(term, "{phi_m}", "{p_m}"))
        lines.append(f"for i in range({{off}}, {{off}} + {len(self.terms)}):")
        lines.append("    {uad} += {W}[i] * {beta}[i]")
        return {"sample": "\n".join(lines)}

    def norm2_at_zero_state(self):
        return 0.0 if "1" not in self.terms else 1.0

    def evaluate(self, t, p_m, phi_m):
        """beta of this part with NumPy (peers, analyses)."""
        from ..plant.delta_wing import evaluate_terms

        return np.array([evaluate_terms([term], [1.0], p_m, phi_m) for term in self.terms], dtype=float)


class FourierConfig(ComponentConfig):
    """``{kind: fourier, N: 10, T: 200}`` (4.38): N harmonics of the period T (s)."""

    kind: Literal["fourier"] = "fourier"
    N: int = Field(10, ge=1, le=500)
    T: float = Field(200.0, gt=0, description="s, period of the longest harmonic")


def fourier_basis_labels(n: int) -> tuple[str, ...]:
    return ("1",) + tuple(f"cos{k}" for k in range(1, n + 1)) + tuple(f"sin{k}" for k in range(1, n + 1))


#: one sample's advance of every harmonic by its rotation (cos, sin of (q + 1) omega0 dt), exact
#: in exact arithmetic; re-anchored every RESYNC_SAMPLES samples (shared_sample)
_ADVANCE = ("    {hc}[q] = c * {rc}[q] - sn * {rs}[q]\n"
            "    {hs}[q] = sn * {rc}[q] + c * {rs}[q]")


def _evaluate(cos: str, sin: str, before: str = "", after: str = "") -> str:
    """The Fourier part of beta and its share of uad = W' beta (4.38), with the harmonics' values
    read as ``cos`` and ``sin`` (``before`` binds them, ``after`` runs at the end of the loop)."""
    return ("{beta}[{off}] = 1.0\n"
            "{uad} += {W}[{off}]\n"
            "for q in range({N}):\n" + before +
            f"    {{beta}}[{{off}} + 1 + q] = {cos}\n"
            f"    {{beta}}[{{off}} + 1 + {{N}} + q] = {sin}\n"
            f"    {{uad}} += {{W}}[{{off}} + 1 + q] * {cos} + {{W}}[{{off}} + 1 + {{N}} + q] * {sin}" + after)


class FourierBasis(BasisPart):
    def __init__(self, config: FourierConfig) -> None:
        import math

        self.N = config.N
        self.omega0 = 2.0 * math.pi / config.T
        self.labels = fourier_basis_labels(config.N)

    def shared_ints(self):
        return {"N": self.N}

    def shared_params(self):
        return {"omega0": self.omega0}

    def shared_states(self):
        return {"hc": np.zeros(self.N), "hs": np.zeros(self.N), "rc": np.zeros(self.N), "rs": np.zeros(self.N)}

    def code(self):
        return {
            "shared_setup": (
                "for q in range({N}):\n"
                "    {rc}[q] = math.cos((q + 1) * {omega0} * {dt})\n"
                "    {rs}[q] = math.sin((q + 1) * {omega0} * {dt})"
            ),
            "shared_sample": (
                f"if {{k}} % {RESYNC_SAMPLES} == 0:\n"
                "    for q in range({N}):\n"
                "        angle = (q + 1) * {omega0} * ({k} * {dt})\n"
                "        {hc}[q] = math.cos(angle)\n"
                "        {hs}[q] = math.sin(angle)"
            ),
            "sample": _evaluate("{hc}[q]", "{hs}[q]"),
            "shared_sample_end": "for q in range({N}):\n    c = {hc}[q]\n    sn = {hs}[q]\n" + _ADVANCE,
            # a run alone (kernel_1) advances each harmonic in the loop that reads it: one pass over
            # them instead of two, about 6 % of the challenge's kernel (docs/performance.md)
            "sample_alone": _evaluate("c", "sn", "    c = {hc}[q]\n    sn = {hs}[q]\n", "\n" + _ADVANCE),
        }

    def norm2_at_zero_state(self):
        return float(self.N + 1)

    def evaluate(self, t, p_m, phi_m):
        """beta of this part with exact NumPy trigonometry (peers, analyses)."""
        k = np.arange(1, self.N + 1)
        return np.concatenate([[1.0], np.cos(k * self.omega0 * t), np.sin(k * self.omega0 * t)])


BASES: Registry[BasisPart] = Registry("basis")
BASES.register("state", StateConfig, StateBasis, "measured-state terms (3.11)")
BASES.register("fourier", FourierConfig, FourierBasis, "Fourier series in time (4.38)")
