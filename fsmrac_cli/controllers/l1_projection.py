"""L1 adaptive control with projection-based adaptation (Hovakimyan & Cao, "L1 Adaptive
Control Theory", SIAM 2010, chapter 2, state feedback with matched uncertainty), next to the
piecewise-constant form of :mod:`.l1`: ``controller: {kind: l1, adaptation: projection}``.

With ``u = -Kr x_m + u_l1`` the plant is ``x' = Am x + b (u_l1 + theta' x + sigma)`` (``Am = Ar``,
``b = [1, 0]'``, ``theta' x + sigma`` the wing-rock moment's linear part and the rest).
The book's predictor, adaptive laws and control law (2.2: (2.8)-(2.11))::

    x^'     = Am x^ + b (u_l1 + theta^' x + sigma^),         x^(0) = x(0)
    theta^' = Gamma Proj(theta^, -x~' P b x),                 x~ = x^ - x
    sigma^' = Gamma Proj(sigma^, -x~' P b)
    u_l1    = C(s) (kg r - theta^' x - sigma^),   C(s) = wc / (s + wc),   kg = Kr[1]

``P`` from ``Am' P + P Am = -Q``. ``Proj`` is Lavretsky & Gibson's operator
(``f = ((1 + eps) |t|^2 - tmax^2) / (eps tmax^2)``; LITERATURE.md section 3) on the ball
``|theta^| <= theta_max`` and on ``|sigma^| <= sigma_max``. Only the matched channel is
estimated: this plant has no unmatched uncertainty in its model (``phi' = p``); the
piecewise-constant form's unmatched estimate is the book's chapter 3 (output feedback).

Sampled at the controller period ``Ts`` with everything held over it: the predictor is
stepped by its exact ZOH (``x^+ = e^(Am Ts) x^ + Phi b v``, ``Phi = Am^-1 (e^(Am Ts) - I)``, as
the piecewise-constant form), the adaptive laws by Euler (``theta^+ = theta^ + Ts Gamma Proj(...)``,
with ``x~`` before the step), ``C`` exactly (``y+ = a y + (1 - a) v``, ``a = exp(-wc Ts)``).
``uad = C(theta^' x + sigma^)`` is recorded as ``adaptive_input``; ``theta_hat`` (2) as
the weights; ``sigma_hat`` as the piecewise-constant form records it.

YAML: ``controller: {kind: l1, adaptation: projection, bandwidth: 20, gamma: 1000, theta_max: 5,
sigma_max: 5, epsilon: 0.1, Q: [1, 1]}``.
"""

from __future__ import annotations

import numpy as np

from ..design.l1_margin import delay_margin_bound
from ..design.linalg import expm
from ..design.lyapunov import lyapunov_p
from ..design.models import B_RIGID, adaptive_reference_model, with_angle_integral, zoh_discretise
from ..simulation.blocks import Bound, Signal
from .base import ControllerLaw, DesignContext, LinearNominal, ReferenceModel, matrix_report

HELPER = '''
@njit(cache=True, inline="always")
def l1_projection_rate(t0, t1, y0, y1, bound2, eps):
    """Lavretsky & Gibson's Proj((t0, t1), (y0, y1)) on |t| <= sqrt(bound2), tolerance eps."""
    tt = t0 * t0 + t1 * t1
    f = ((1.0 + eps) * tt - bound2) / (eps * bound2)
    ty = t0 * y0 + t1 * y1
    if f > 0.0 and ty > 0.0:
        scale = ty * f / tt
        return y0 - scale * t0, y1 - scale * t1
    return y0, y1
'''


class L1ProjectionLaw(ControllerLaw):
    """Predictor, projection-based estimates ``theta^`` (vector) and ``sigma^``, two filter states."""

    adaptive = True
    basis_labels = ("theta_p", "theta_phi")
    offers = ("delay_margin",)
    leak_a = None
    leak_c = None
    locals = ("xt0", "xt1", "eta", "g0", "g1", "gs", "v0", "ts0")

    def __init__(self, reference, nominal, report, numbers: dict, config, am: np.ndarray, initial) -> None:
        super().__init__("l1", reference, nominal, report)
        self.numbers, self.config, self.am = numbers, config, am
        self.initial = (float(initial[0]), float(initial[1]))

    def helpers(self) -> str:
        return HELPER

    def params(self):
        return dict(self.numbers)

    def states(self):
        return {**super().states(), "xh0": self.initial[0], "xh1": self.initial[1], "yr": 0.0, "ys": 0.0,
                "sh": 0.0, "sigma_hat": 0.0}

    def vector_states(self):
        return {"th": np.zeros(2)}

    def sample_end(self):
        return (
            "{xt0} = {xh0} - {p_m}\n"
            "{xt1} = {xh1} - {phi_m}\n"
            "{eta} = {th}[0] * {p_m} + {th}[1] * {phi_m} + {sh}\n"
            "{sigma_hat} = {sh}\n"
            "{yr} = {fa} * {yr} + {fb} * ({kg} * {r})\n"
            "{ys} = {fa} * {ys} + {fb} * {eta}\n"
            "{uad} = {ys}\n"
            "{uc} = {u_nom} + {yr} - {uad}\n"
            "{v0} = {yr} - {ys} + {eta}\n"
            # the adaptive laws with x~ before the step: y = -x~' P b [x, 1]
            "{gs} = -({xt0} * {pb0} + {xt1} * {pb1})\n"
            "{g0}, {g1} = l1_projection_rate({th}[0], {th}[1], {gs} * {p_m}, {gs} * {phi_m}, {tb2}, {eps})\n"
            "{th}[0] += {gdt} * {g0}\n"
            "{th}[1] += {gdt} * {g1}\n"
            "{g0}, {g1} = l1_projection_rate({sh}, 0.0, {gs}, 0.0, {sb2}, {eps})\n"
            "{sh} += {gdt} * {g0}\n"
            "{wn2} = {th}[0] * {th}[0] + {th}[1] * {th}[1]\n"
            # the predictor, exact ZOH with v held
            "{ts0} = {e00} * {xh0} + {e01} * {xh1} + {q00} * {v0}\n"
            "{xh1} = {e10} * {xh0} + {e11} * {xh1} + {q10} * {v0}\n"
            "{xh0} = {ts0}"
        )

    def bounds(self):
        return (Bound("{wn2} <= {lim_w2}", "|theta^| > simulation.max_weight_norm (or not finite)"),)

    def signals(self):
        return (*super().signals(),
                Signal("predicted_roll_rate", "rad/s", "L1 state predictor: roll rate", "{xh0}", 24),
                Signal("predicted_roll_angle", "rad", "L1 state predictor: roll angle", "{xh1}", 25),
                Signal("sigma_hat", "rad/s^2", "L1 matched estimate sigma^ (before the filter)", "{sigma_hat}", 26))

    def recorded_vector(self):
        return ("th", self.basis_labels, "1/s, 1/s^2", "L1 estimates theta^ (on p, phi)")

    def delay_margin(self, theta, actuator=None) -> dict:
        """Time-delay-margin lower bound of the LTI reference system (:mod:`fsmrac_cli.design.l1_margin`)."""
        return delay_margin_bound(self.am, theta, self.config.bandwidth, actuator)


def build_l1_projection(config, context: DesignContext) -> L1ProjectionLaw:
    reference = adaptive_reference_model(context.reference_omega, context.reference_zeta)
    am = reference.Ar
    ts = context.sample_time
    e = expm(am * ts)
    phi = np.linalg.solve(am, e - np.eye(2))
    p = lyapunov_p(am, np.diag(config.Q))
    pb = (p @ B_RIGID)[:, 0]
    a_filter = float(np.exp(-config.bandwidth * ts))
    kr = reference.Kr[0]
    numbers = {"kg": float(kr[1]), "fa": a_filter, "fb": 1.0 - a_filter, "pb0": float(pb[0]), "pb1": float(pb[1]),
               "gdt": config.gamma * ts, "tb2": config.theta_max ** 2, "sb2": config.sigma_max ** 2,
               "eps": config.epsilon}
    numbers.update({f"e{i}{j}": float(e[i, j]) for i in range(2) for j in range(2)})
    numbers.update({f"q{i}0": float(phi[i, 0]) for i in range(2)})
    a_aug, b_aug = with_angle_integral(reference.Ar, reference.Br)
    ref_a, ref_b = zoh_discretise(a_aug, b_aug, context.plant_step)
    nominal = LinearNominal([kr[0], kr[1], 0.0, 0.0], np.zeros(3), 0.0, 0.0)
    report = matrix_report(Kr=reference.Kr, Am=am, P=p, PB=pb, predictor_E=e, predictor_Phi=phi,
                           filter_pole=a_filter, bandwidth=config.bandwidth, kg=float(kr[1]),
                           adaptation_rate=config.gamma)
    return L1ProjectionLaw(ReferenceModel(ref_a, ref_b[:, 0], context.initial_state), nominal, report, numbers,
                           config, am, context.initial_state)
