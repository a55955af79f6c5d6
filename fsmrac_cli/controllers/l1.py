"""L1 adaptive control (Cao & Hovakimyan; LITERATURE.md section 3) for the roll plant,
piecewise-constant adaptation, first-order low-pass ``C(s) = wc / (s + wc)``.

With the nominal feedback of the reference model (3.5), ``u = -Kr x_m + u_l1``,
the plant is ``x' = Am x + b (u_l1 + sigma)``, ``Am = Ar``, ``b = [1, 0]'``,
``sigma = Delta + delta_ex`` (plus the actuator's lag). At every sample
``k`` (period ``Ts``, states ``[p, phi]``, measured ``x_m``)::

    x~_k     = x^_k - x_m,k                                      prediction error
    sigma^_k = -Phi(Ts)^-1 e^(Am Ts) x~_k,  Phi = Am^-1 (e^(Am Ts) - I)    (2 entries:
               matched sigma^_1 and unmatched sigma^_2)
    u_l1,k   = C(kg r)_k - C(sigma^_1)_k,   kg = Kr[1]  (unit DC gain r -> phi)
    x^_k+1   = e^(Am Ts) x^_k + Phi (b (u_l1,k + sigma^_1,k) + e2 sigma^_2,k)       predictor

``C`` is discretised exactly for a held input: ``y_k = a y_k-1 + (1 - a) v_k``,
``a = exp(-wc Ts)``. The recorded ``adaptive_input`` is ``uad = C(sigma^_1)``,
the estimate of the moment it cancels (``uc = -Kr x_m + C(kg r) - uad``), so the
metric ``rms_estimation_error`` compares it with ``Delta + delta_ex``.
:func:`fsmrac_cli.design.l1_margin.delay_margin_bound` gives the
time-delay-margin lower bound (``fsmrac analyze``).

YAML: ``controller: {kind: l1, bandwidth: 20.0}`` (rad/s). The projection-based form of
Hovakimyan & Cao's chapter 2 is ``adaptation: projection`` (:mod:`.l1_projection`).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import ConfigDict, Field, PositiveFloat

from ..design.l1_margin import delay_margin_bound
from ..design.linalg import expm
from ..design.models import adaptive_reference_model, with_angle_integral, zoh_discretise
from ..schema import ComponentConfig
from ..simulation.blocks import Signal
from .base import CONTROLLERS, ControllerLaw, DesignContext, LinearNominal, ReferenceModel, matrix_report
from .l1_projection import build_l1_projection


class L1Config(ComponentConfig):
    """``controller: {kind: l1, bandwidth: 20.0}``."""

    model_config = ConfigDict(title="L1")

    kind: Literal["l1"] = "l1"
    bandwidth: float = Field(20.0, gt=0, description="rad/s, corner wc of the low-pass filter C(s)")
    adaptation: Literal["piecewise_constant", "projection"] = Field(
        "piecewise_constant", description="piecewise constant (this module) or projection-based (.l1_projection)")
    gamma: float = Field(1000.0, gt=0, description="projection form: adaptation rate Gamma")
    theta_max: float = Field(5.0, gt=0, description="projection form: bound of |theta^| (1/s, 1/s^2)")
    sigma_max: float = Field(5.0, gt=0, description="projection form: bound of |sigma^| (rad/s^2)")
    epsilon: float = Field(0.1, gt=0, description="projection form: tolerance of the projection operator")
    Q: tuple[PositiveFloat, PositiveFloat] = Field((1.0, 1.0), description="projection form: diag Q of Am'P + PAm = -Q")


class L1Law(ControllerLaw):
    """The L1 controller's compiled side: predictor, piecewise-constant estimate, two filter states."""

    adaptive = True
    offers = ("delay_margin",)
    basis_labels: tuple[str, ...] = ()
    leak_a = None
    leak_c = None
    locals = ("xt0", "xt1", "sg0", "sg1", "v0", "v1")

    def __init__(self, kind, reference, nominal, report, numbers: dict, config: L1Config, am: np.ndarray,
                 initial=(0.0, 0.0)) -> None:
        super().__init__(kind, reference, nominal, report)
        #: the predictor starts at the reference model's initial state ([p, phi])
        self.initial = (float(initial[0]), float(initial[1]))
        self.numbers = numbers
        self.config = config
        self.am = am

    def params(self):
        return dict(self.numbers)

    def states(self):
        return {**super().states(), "xh0": self.initial[0], "xh1": self.initial[1], "yr": 0.0, "ys": 0.0, "sigma_hat": 0.0}

    def sample_end(self):
        return (
            "{xt0} = {xh0} - {p_m}\n"
            "{xt1} = {xh1} - {phi_m}\n"
            "{sg0} = {g00} * {xt0} + {g01} * {xt1}\n"
            "{sg1} = {g10} * {xt0} + {g11} * {xt1}\n"
            "{sigma_hat} = {sg0}\n"
            "{yr} = {fa} * {yr} + {fb} * ({kg} * {r})\n"
            "{ys} = {fa} * {ys} + {fb} * {sg0}\n"
            "{uad} = {ys}\n"
            "{uc} = {u_nom} + {yr} - {uad}\n"
            "{v0} = {yr} - {ys} + {sg0}\n"
            "{v1} = {sg1}\n"
            "{xt0} = {e00} * {xh0} + {e01} * {xh1} + {q00} * {v0} + {q01} * {v1}\n"
            "{xt1} = {e10} * {xh0} + {e11} * {xh1} + {q10} * {v0} + {q11} * {v1}\n"
            "{xh0} = {xt0}\n"
            "{xh1} = {xt1}"
        )

    def signals(self):
        return (*super().signals(),
                Signal("predicted_roll_rate", "rad/s", "L1 state predictor: roll rate", "{xh0}", 24),
                Signal("predicted_roll_angle", "rad", "L1 state predictor: roll angle", "{xh1}", 25),
                Signal("sigma_hat", "rad/s^2", "L1 matched estimate sigma^_1 (before the filter)", "{sigma_hat}", 26))

    def delay_margin(self, theta, actuator=None) -> dict:
        """Time-delay-margin lower bound of the LTI reference system (:mod:`fsmrac_cli.design.l1_margin`)."""
        return delay_margin_bound(self.am, theta, self.config.bandwidth, actuator)


def build_l1(config: L1Config, context: DesignContext) -> ControllerLaw:
    if config.adaptation == "projection":
        return build_l1_projection(config, context)
    reference = adaptive_reference_model(context.reference_omega, context.reference_zeta)
    am = reference.Ar
    ts = context.sample_time
    e = expm(am * ts)
    phi = np.linalg.solve(am, e - np.eye(2))
    gain = -np.linalg.solve(phi, e)
    a_filter = float(np.exp(-config.bandwidth * ts))
    kr = reference.Kr[0]
    numbers = {"kg": float(kr[1]), "fa": a_filter, "fb": 1.0 - a_filter}
    numbers.update({f"g{i}{j}": float(gain[i, j]) for i in range(2) for j in range(2)})
    numbers.update({f"e{i}{j}": float(e[i, j]) for i in range(2) for j in range(2)})
    numbers.update({f"q{i}{j}": float(phi[i, j]) for i in range(2) for j in range(2)})
    a_aug, b_aug = with_angle_integral(reference.Ar, reference.Br)
    ref_a, ref_b = zoh_discretise(a_aug, b_aug, context.plant_step)
    nominal = LinearNominal([kr[0], kr[1], 0.0, 0.0], np.zeros(3), 0.0, 0.0)
    report = matrix_report(Kr=reference.Kr, Am=am, adaptation_gain=gain, predictor_E=e, predictor_Phi=phi,
                           filter_pole=a_filter, bandwidth=config.bandwidth, kg=float(kr[1]))
    return L1Law("l1", ReferenceModel(ref_a, ref_b[:, 0], context.initial_state), nominal, report, numbers, config, am,
                 context.initial_state)


CONTROLLERS.register("l1", L1Config, build_l1,
                     "L1 adaptive control, piecewise-constant or projection-based adaptation (Cao & Hovakimyan)")
