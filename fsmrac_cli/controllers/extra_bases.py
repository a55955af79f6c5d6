"""Basis parts beyond the thesis's two (:mod:`.bases`): ``bias`` and ``rbf``.

- ``bias``: ``beta = [1]``, a learned offset of the adaptive input
  (``basis: [bias, {kind: state, terms: [...]}]`` gives Chowdhary's wing-rock
  basis ``[1, phi, p, |phi| p, |p| p, phi^3]``, LITERATURE.md section 2).
- ``rbf``: Gaussian radial basis functions on the measured ``(phi_m, p_m)``,
  :mod:`.rbf` (the formula, its NumPy form and the YAML keys).
"""

from __future__ import annotations

from typing import Literal

from pydantic import ConfigDict

from ..schema import ComponentConfig
from .bases import BASES, BasisPart
from .rbf import RbfBasisConfig, gaussian_text


class BiasConfig(ComponentConfig):
    """``{kind: bias}`` (or just ``bias`` in a basis list)."""

    model_config = ConfigDict(title="bias")

    kind: Literal["bias"] = "bias"


class BiasBasis(BasisPart):
    labels = ("1",)

    def __init__(self, config: BiasConfig) -> None:
        self.config = config

    def code(self):
        return {"sample": "{beta}[{off}] = 1.0\n{uad} += {W}[{off}]"}

    def norm2_at_zero_state(self):
        return 1.0


class RbfBasis(BasisPart):
    """Fills ``beta[off:off + n]`` with :func:`rbf_features` at the measured ``(phi_m, p_m)``
    and adds its share of ``uad``. Centres and widths are batch-wide data; the
    count and the bias are structure."""

    locals = ("d_phi", "d_p", "b")

    def __init__(self, config: RbfBasisConfig) -> None:
        self.config = config
        self.centres = config.centre_array()
        self.widths = config.width_pair()
        self.bias = bool(config.bias)
        self.labels = config.labels()

    def structure(self):
        return (self.bias,)

    def shared_ints(self):
        return {"nc": int(self.centres.shape[0])}

    def shared_params(self):
        return {"iw_phi": 1.0 / (self.widths[0] * self.widths[0]), "iw_p": 1.0 / (self.widths[1] * self.widths[1])}

    def shared_vectors(self):
        return {"c_phi": self.centres[:, 0].copy(), "c_p": self.centres[:, 1].copy()}

    def code(self):
        first = 1 if self.bias else 0
        lines = ["{beta}[{off}] = 1.0", "{uad} += {W}[{off}]"] if self.bias else []
        lines += [
            "for q in range({nc}):",
            "    {d_phi} = {phi_m} - {c_phi}[q]",
            "    {d_p} = {p_m} - {c_p}[q]",
            "    {b} = " + gaussian_text("{d_phi}", "{d_p}", "{iw_phi}", "{iw_p}"),
            f"    {{beta}}[{{off}} + {first} + q] = {{b}}",
            f"    {{uad}} += {{W}}[{{off}} + {first} + q] * {{b}}",
        ]
        return {"sample": "\n".join(lines)}

    def norm2_at_zero_state(self):
        # depends on the state: no constant linearisation (bias alone would be 1)
        return None


BASES.register("bias", BiasConfig, BiasBasis, "constant 1 (a learned offset)")
BASES.register("rbf", RbfBasisConfig, RbfBasis, "Gaussian radial basis functions on (phi, p), optional bias")
