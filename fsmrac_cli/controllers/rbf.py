"""Gaussian radial-basis-function basis on (phi, p) (RBF-MRAC, LITERATURE.md section 2).

With centres ``c_i = (phi_i, p_i)`` (rad, rad/s) and widths ``w = (w_phi, w_p)``
(rad, rad/s; a single number means the same width on both axes)::

    beta_i(phi, p) = exp(-((phi - phi_i)^2 / w_phi^2 + (p - p_i)^2 / w_p^2) / 2)

plus, with ``bias: true``, a constant ``1`` as the first element (Chowdhary's
RBF-MRAC set-ups carry one). The width is the standard deviation of the Gaussian
(``exp(-|x - c|^2 / (2 w^2))``).

YAML (one part of an adaptive law's ``basis:`` list)::

    {kind: rbf, grid: {phi: [-2, 2, 5], p: [-2, 2, 5]}, width: 1.0, bias: true}
    {kind: rbf, centres: [[0.0, 0.0], [0.1, -0.2]], width: [0.1, 0.2]}

``grid`` axes are ``[low, high, count]`` (``numpy.linspace``); the grid is the
Cartesian product, phi varying slowest. :func:`rbf_features` is the one NumPy
form of the formula (the approximation study and the tests use it); the compiled
basis block (:mod:`.extra_bases`) renders the same expression, and a test checks
that the two agree.
"""

from __future__ import annotations

from typing import Literal, Optional, Union

import numpy as np
from pydantic import ConfigDict, Field, field_validator, model_validator

from ..schema import ComponentConfig, Section


class RbfGrid(Section):
    """``{phi: [low, high, count], p: [low, high, count]}`` (rad, rad/s)."""

    phi: tuple[float, float, int]
    p: tuple[float, float, int]

    @field_validator("phi", "p")
    @classmethod
    def _axis(cls, value):
        low, high, count = value
        if count < 1:
            raise ValueError(f"an axis needs at least one centre, got count {count}; fix: e.g. [-2, 2, 5]")
        if count > 1 and not high > low:
            raise ValueError(f"high must be > low, got [{low}, {high}, {count}]; fix: e.g. [-2, 2, 5]")
        return value


class RbfBasisConfig(ComponentConfig):
    """``{kind: rbf, grid: {...} | centres: [[phi, p], ...], width: w | [w_phi, w_p], bias: false}``."""

    model_config = ConfigDict(title="RBF")

    kind: Literal["rbf"] = "rbf"
    grid: Optional[RbfGrid] = None
    centres: Optional[tuple[tuple[float, float], ...]] = Field(None, description="[[phi (rad), p (rad/s)], ...]")
    width: Union[float, tuple[float, float]] = Field(1.0, description="rad, rad/s: Gaussian standard deviation")
    bias: bool = Field(False, description="prepend a constant 1 to the basis")

    @field_validator("width")
    @classmethod
    def _positive(cls, value):
        widths = (value,) if isinstance(value, (int, float)) else value
        if min(widths) <= 0:
            raise ValueError(f"widths must be > 0, got {value}; fix: e.g. width: 1.0")
        return value

    @model_validator(mode="after")
    def _one_layout(self):
        if (self.grid is None) == (self.centres is None):
            raise ValueError("give exactly one of grid and centres; fix: e.g. grid: {phi: [-2, 2, 5], p: [-2, 2, 5]}")
        if self.centres is not None and len(self.centres) == 0:
            raise ValueError("centres is empty; fix: list at least one [phi, p] pair")
        return self

    def centre_array(self) -> np.ndarray:
        """``(n, 2)`` array of centres ``[phi, p]`` (rad, rad/s)."""
        return rbf_centres(self.grid, self.centres)

    def width_pair(self) -> tuple[float, float]:
        """``(w_phi, w_p)`` in rad, rad/s."""
        if isinstance(self.width, (int, float)):
            return float(self.width), float(self.width)
        return float(self.width[0]), float(self.width[1])

    def labels(self) -> tuple[str, ...]:
        names = tuple(f"rbf({c[0]:.3g},{c[1]:.3g})" for c in self.centre_array())
        return (("1",) if self.bias else ()) + names


def rbf_centres(grid: Optional[RbfGrid], centres=None) -> np.ndarray:
    """Centres ``(n, 2)`` from a grid (phi slowest) or an explicit list."""
    if centres is not None:
        return np.asarray(centres, dtype=float).reshape(-1, 2)
    phi = np.linspace(grid.phi[0], grid.phi[1], int(grid.phi[2]))
    p = np.linspace(grid.p[0], grid.p[1], int(grid.p[2]))
    mesh_phi, mesh_p = np.meshgrid(phi, p, indexing="ij")
    return np.column_stack([mesh_phi.ravel(), mesh_p.ravel()])


def gaussian_text(d_phi: str, d_p: str, iw_phi: str, iw_p: str) -> str:
    """Source text of the Gaussian above, ``exp(-(d_phi^2 / w_phi^2 + d_p^2 / w_p^2) / 2)``, from the
    texts of the offsets and inverse squared widths: the compiled rbf basis and the GP kernel
    (:mod:`.gp`) render this one expression."""
    return f"math.exp(-0.5 * ({d_phi} * {d_phi} * {iw_phi} + {d_p} * {d_p} * {iw_p}))"


def rbf_features(roll_angle, roll_rate, centres: np.ndarray, widths: tuple[float, float], bias: bool) -> np.ndarray:
    """The basis at points: ``(..., n [+1])`` for arrays ``roll_angle`` (rad), ``roll_rate`` (rad/s)."""
    phi = np.asarray(roll_angle, dtype=float)[..., None]
    p = np.asarray(roll_rate, dtype=float)[..., None]
    centres = np.asarray(centres, dtype=float)
    inv_phi, inv_p = 1.0 / (widths[0] * widths[0]), 1.0 / (widths[1] * widths[1])
    d_phi, d_p = phi - centres[:, 0], p - centres[:, 1]
    out = np.exp(-0.5 * (d_phi * d_phi * inv_phi + d_p * d_p * inv_p))
    if bias:
        out = np.concatenate([np.ones(out.shape[:-1] + (1,)), out], axis=-1)
    return out

