"""GP-MRAC: the adaptive input is the posterior mean of a budgeted sparse online Gaussian process
(Chowdhary, Kingravi, How & Vela, "Bayesian nonparametric adaptive control using Gaussian
processes", IEEE TNNLS 26(3), 2015, algorithms 1 and 2; the sparse online GP of Csató & Opper,
"Sparse on-line Gaussian processes", Neural Computation 14(3), 2002, as Kingravi & Chowdhary's
``onlineGP.m`` codes it, the code the paper's wing-rock script calls; LITERATURE.md section 2)::

    uad += nu_gp(x) = alpha' k(BV, x),   k(c, x) = exp(-((phi - c_phi)^2 / mu_phi^2 + (p - c_p)^2 / mu_p^2) / 2)

over the measured ``x = (phi_m, p_m)`` (rad, rad/s; the rbf basis's Gaussian, bandwidth ``mu`` its
standard deviation, one number or ``[mu_phi, mu_p]``), ``BV`` the dictionary of at most ``p_max``
points, ``alpha`` (rad) and ``C`` (the posterior's natural parameters; the prior variance
``k(x, x) = 1`` rad^2, the kernel's amplitude fixed at 1 as in ``onlineGP.m``) and ``Q = K^-1``
(``K`` the dictionary's Gram matrix) its state.

**Data.** A point ``(x, y)`` enters once per window of ``m`` samples (``window``; one sample by
default). ``y`` is the model error the adaptive input must cancel, ``Delta / L`` (``p' = L u +
Delta``: ``L uad = Delta`` cancels it), estimated from the measured roll rate as concurrent
learning's ``pairing: forward`` does (:func:`.concurrent_learning.window_estimate`)::

    y = (p_m,k - p_m,k-m) / (m dt L) - mean(u_k-m+1 .. u_k) - mean(uo_k-m .. uo_k-1),   x = mean(x_m,k-m .. x_m,k-1)

``u`` the actuated aileron read at a sample (with an ideal actuator the command held over the
sample before it), ``L`` the designer's ``control_effectiveness``, ``uo`` the adaptive input of
the basis parts listed *before* this one (so the GP learns what they leave; list it last). For
an Euler plant, an ideal actuator and a one-sample window, ``y = Delta(x_k-1) / L - uo_k-1``
exactly: the paper's ``y = x2_dot - nu`` (algorithm 1) with the derivative known. (The paper's
script trains on the true ``Delta`` at the measured state, which no controller knows.)

**Update** (Csató & Opper 2002 eqs. (9)-(11), (16), (23), (25); numbered after ``onlineGP.m``'s
comments, the paper's own equation numbers were not at hand), ``k = k(BV, x)``,
``k(x, x) = 1``, ``omega_n^2`` the ``noise_variance`` (rad^2)::

    m = alpha' k,   s2 = 1 + k' C k,   q = (y - m) / (omega_n^2 + s2),   r = -1 / (omega_n^2 + s2)
    e = Q k,   gamma = 1 - k' e                                  (kernel linear-independence test)
    gamma <  tol:  s = C k + e,  eta = 1 / (1 + gamma r),  alpha += q eta s,  C += r eta s s'
    gamma >= tol:  s = [C k; 1],  alpha = [alpha; 0] + q s,  C = [C 0; 0 0] + r s s',
                   Q = [Q + e e'/gamma, -e/gamma; -e'/gamma, 1/gamma],  BV = [BV, x]

with ``Q`` inverted anew from the dictionary's Gram matrix when a point enters (``inverse:
exact``, as ``onlineGP.m`` does: ``Q = inv(K)``) or updated by the rank-one form above
(``inverse: rank_one``, Csató & Opper's; cheaper, but its rounding grows with the condition
of ``K``: on ``configs/literature/gp_mrac_2015.yaml`` without noise ``K`` reaches a condition
number of 1e10 in the first second and the rank-one ``Q`` lost all accuracy there). When the
dictionary then holds ``p_max + 1`` points, point ``j`` leaves (Csató & Opper eq. (25),
``a = alpha_j``, ``c = C_jj``, ``q = Q_jj``, ``Q*``/``C*`` column ``j`` without ``j``)::

    alpha -= (a / q) Q*,   C += (c / q^2) Q* Q*' - (Q* C*' + C* Q*') / q,   Q -= Q* Q*' / q

with ``j`` the point of least score ``|alpha_j| / Q_jj`` (``delete: score``, the paper's
KL-based rule as ``onlineGP.m`` scores it; the new point competes too) or the oldest
(``delete: oldest``, the paper's OP rule). ``tol = 0`` and ``p_max`` at least the number of
data points give the full GP regression, ``nu_gp(BV) = K (K + omega_n^2 I)^-1 y`` (tested).
Differs from ``onlineGP.m``: the noise variance is counted once (the code adds it to ``s2``
*and* to the denominator of ``q`` and ``r``, i.e. uses ``2 omega_n^2``), and the GP starts
empty (the code seeds it with the true ``Delta`` at ``x0``).

**Cost per data point** (``p`` the dictionary size, at most ``p_max``; flops counted from the
loops of :data:`HELPER`): ``p`` kernel evaluations (one ``exp`` each) and ``4 p^2`` for ``C k``
and ``Q k``; then ``2 p^2`` more when only ``alpha`` and ``C`` change (**6 p^2 in all: 60 000
flops at p_max = 100**); when a point enters, ``2 p^2`` for ``C`` and ``2 p^2`` for a rank-one
``Q`` or about ``2 p^3`` for ``inverse: exact`` (LU and inverse: 2 million at p = 100); when one
then leaves, ``11 p^2``: so a point in and one out costs ``19 p^2`` (190 000 flops at 100) by
rank one, ``17 p^2 + 2 p^3`` (2.2 million) exact. The prediction at every sample: ``p``
kernel evaluations and ``2 p`` flops. Memory: ``3 (p_max + 1)^2`` numbers per run.

**Why a basis part.** The GP replaces the adaptive law's ``W' beta``, not its update rule: as a
part of ``basis:`` it adds its posterior mean to ``uad`` and keeps everything the adaptive law
composes around ``uad`` (nominal law, hedging, the closed-loop reference, limits, delays, the
divergence check). It fills no ``beta`` entries; beside other parts (``basis: [bias, {kind:
gp}]``) their weights follow ``gamma`` and ``update:`` as usual, and the GP learns the rest.
Alone, the law's ``W`` is empty and ``gamma`` / ``update:`` do nothing. No existing law is a special case
bit for bit (no parameter value makes the posterior mean vanish exactly). It is nonlinear in the
state and its dictionary, so no linearisation is offered (``analyze`` reports the nominal loop only, as
for the network; ``margins`` measures by simulation as for every law).
Records ``gp_size`` (dictionary size), ``gp_novelty`` (``gamma`` of the last point),
``gp_variance`` (``s2`` at the last point, before its update), ``gp_adaptive_input`` and
``gp_alpha_norm``; ``|alpha|`` is checked against ``simulation.max_weight_norm``.

YAML (one part of ``basis:``)::

    basis: [{kind: gp, budget: 100, bandwidth: 0.3, noise_variance: 0.01, tolerance: 1.0e-4, delete: score}]
"""

from __future__ import annotations

from typing import Literal, Optional, Union

import numpy as np
from pydantic import ConfigDict, Field, field_validator

from ..schema import ComponentConfig
from ..simulation.blocks import Bound, Signal
from .bases import BASES, BasisPart
from .concurrent_learning import window_estimate, window_samples
from .rbf import gaussian_text

_KERNEL = gaussian_text("(x0 - bv[2 * i])", "(x1 - bv[2 * i + 1])", "iw0", "iw1")

HELPER = '''
@njit(cache=True)
def gp_mean(bv, alpha, n, x0, x1, iw0, iw1):
    """Posterior mean alpha' k(BV, x) of the first n dictionary points."""
    total = 0.0
    for i in range(n):
        total += alpha[i] * ''' + _KERNEL + '''
    return total


@njit(cache=True)
def gp_update(bv, alpha, c, q, kk, stamp, kv, cv, ev, sv, n, budget, x0, x1, y, iw0, iw1, noise, tol, oldest,
              exact, now):
    """One data point (x, y) into the sparse online GP (Csato & Opper 2002; gp.py's docstring).
    C, Q and K are (budget + 1)^2 row-major; returns (n, gamma, s2)."""
    cap = budget + 1
    m = 0.0
    for i in range(n):
        kv[i] = ''' + _KERNEL + '''
        m += alpha[i] * kv[i]
    s2 = 1.0
    gam = 1.0
    for i in range(n):
        a = 0.0
        b = 0.0
        for j in range(n):
            a += c[i * cap + j] * kv[j]
            b += q[i * cap + j] * kv[j]
        cv[i] = a
        ev[i] = b
        s2 += kv[i] * a
        gam -= kv[i] * b
    qq = (y - m) / (noise + s2)
    rr = -1.0 / (noise + s2)
    if n > 0 and gam < tol:
        eta = 1.0 / (1.0 + gam * rr)
        for i in range(n):
            sv[i] = cv[i] + ev[i]
        for i in range(n):
            alpha[i] += qq * eta * sv[i]
            f = rr * eta * sv[i]
            for j in range(n):
                c[i * cap + j] += f * sv[j]
        return n, gam, s2
    for i in range(n):
        sv[i] = cv[i]
    sv[n] = 1.0
    alpha[n] = 0.0
    for i in range(n + 1):
        c[i * cap + n] = 0.0
        c[n * cap + i] = 0.0
    for i in range(n + 1):
        alpha[i] += qq * sv[i]
        f = rr * sv[i]
        for j in range(n + 1):
            c[i * cap + j] += f * sv[j]
    for i in range(n):
        kk[i * cap + n] = kv[i]
        kk[n * cap + i] = kv[i]
    kk[n * cap + n] = 1.0
    if exact:   # Q = K^-1 anew, as onlineGP.m does (O(p^3))
        g = np.empty((n + 1, n + 1))
        for i in range(n + 1):
            for j in range(n + 1):
                g[i, j] = kk[i * cap + j]
        g = np.linalg.inv(g)
        for i in range(n + 1):
            for j in range(n + 1):
                q[i * cap + j] = g[i, j]
    else:       # the rank-one form (O(p^2))
        for i in range(n):
            f = ev[i] / gam
            for j in range(n):
                q[i * cap + j] += f * ev[j]
            q[i * cap + n] = -f
            q[n * cap + i] = -f
        q[n * cap + n] = 1.0 / gam
    bv[2 * n] = x0
    bv[2 * n + 1] = x1
    stamp[n] = now
    n += 1
    if n <= budget:
        return n, gam, s2
    # the dictionary holds budget + 1 points: one leaves (Csato & Opper eq. 25)
    out = 0
    for i in range(1, n):
        if oldest:
            if stamp[i] < stamp[out]:
                out = i
        elif abs(alpha[i]) / q[i * cap + i] < abs(alpha[out]) / q[out * cap + out]:
            out = i
    last = n - 1
    if out != last:   # swap the leaving point into the last slot (a permutation: the GP is unchanged)
        for mat in (c, q, kk):
            for i in range(n):
                t = mat[i * cap + out]
                mat[i * cap + out] = mat[i * cap + last]
                mat[i * cap + last] = t
            for i in range(n):
                t = mat[out * cap + i]
                mat[out * cap + i] = mat[last * cap + i]
                mat[last * cap + i] = t
        alpha[out], alpha[last] = alpha[last], alpha[out]
        stamp[out], stamp[last] = stamp[last], stamp[out]
        bv[2 * out], bv[2 * last] = bv[2 * last], bv[2 * out]
        bv[2 * out + 1], bv[2 * last + 1] = bv[2 * last + 1], bv[2 * out + 1]
    a_s = alpha[last]
    c_s = c[last * cap + last]
    q_s = q[last * cap + last]
    for i in range(last):
        alpha[i] -= a_s / q_s * q[i * cap + last]
    for i in range(last):
        qi = q[i * cap + last]
        ci = c[i * cap + last]
        for j in range(last):
            qj = q[j * cap + last]
            c[i * cap + j] += c_s / (q_s * q_s) * qi * qj - (qi * c[j * cap + last] + ci * qj) / q_s
            q[i * cap + j] -= qi * qj / q_s
    return last, gam, s2
'''


class GpConfig(ComponentConfig):
    """``{kind: gp, budget, bandwidth, noise_variance, tolerance, delete, window, control_effectiveness}``."""

    model_config = ConfigDict(title="GP-MRAC")

    kind: Literal["gp"] = "gp"
    budget: int = Field(100, ge=1, le=400, description="p_max, the most dictionary points")
    bandwidth: Union[float, tuple[float, float]] = Field(
        0.3, description="mu (rad, rad/s): standard deviation of the Gaussian kernel on (phi, p), or [mu_phi, mu_p]")
    noise_variance: float = Field(0.01, description="omega_n^2 (rad^2): noise variance of the target y = Delta / L")
    tolerance: float = Field(1.0e-4, description="eps_tol: a point with novelty gamma >= tolerance enters the "
                                                 "dictionary (0 <= tolerance < 1)")
    delete: Literal["score", "oldest"] = Field(
        "score", description="a full dictionary drops the least |alpha_j| / Q_jj (score) or the oldest point")
    inverse: Literal["exact", "rank_one"] = Field(
        "exact", description="Q = K^-1 inverted anew when a point enters (onlineGP.m, O(p^3)) or by the rank-one "
                             "form (O(p^2), loses accuracy when K is ill-conditioned)")
    window: Optional[float] = Field(None, gt=0, description="s, one data point per window (a multiple of "
                                                            "sample_time; absent: every sample)")
    control_effectiveness: float = Field(1.0, gt=0, description="L, (rad/s^2)/rad, the designer's estimate")

    @field_validator("bandwidth")
    @classmethod
    def _bandwidth(cls, value):
        widths = (value,) if isinstance(value, (int, float)) else value
        if not all(w > 0 and np.isfinite(w) for w in widths):
            raise ValueError(f"must be > 0 and finite, got {value}; fix: e.g. bandwidth: 0.3 (rad, rad/s)")
        return value

    @field_validator("noise_variance")
    @classmethod
    def _noise(cls, value):
        if not (value > 0 and np.isfinite(value)):
            raise ValueError(f"must be > 0 and finite, got {value}; fix: e.g. noise_variance: 0.01 (rad^2)")
        return value

    @field_validator("tolerance")
    @classmethod
    def _tolerance(cls, value):
        if not 0 <= value < 1:
            raise ValueError(f"must be in [0, 1): the novelty gamma is at most k(x, x) = 1, got {value}; "
                             "fix: e.g. tolerance: 1.0e-4")
        return value

    def width_pair(self) -> tuple[float, float]:
        """``(mu_phi, mu_p)`` in rad, rad/s."""
        if isinstance(self.bandwidth, (int, float)):
            return float(self.bandwidth), float(self.bandwidth)
        return float(self.bandwidth[0]), float(self.bandwidth[1])


class GpBasis(BasisPart):
    locals = ("nu", "nn", "gg", "vv", "ym")
    labels = ()

    def __init__(self, config: GpConfig) -> None:
        self.config = config
        self.cap = config.budget + 1

    #: the sample time (s), set by :meth:`bind_sample_time` before the layout is built
    sample_time: Optional[float] = None

    def bind_sample_time(self, sample_time: float) -> None:
        self.sample_time = sample_time
        self.m = 1 if self.config.window is None else window_samples(self.config.window, sample_time, "controller.basis: gp window")

    def structure(self):
        return (self.config.delete, self.config.inverse)

    def shared_ints(self):
        return {"budget": self.config.budget, "m": self.m}

    def params(self):
        c = self.config
        w_phi, w_p = c.width_pair()
        return {"iw0": 1.0 / (w_phi * w_phi), "iw1": 1.0 / (w_p * w_p), "noise": c.noise_variance,
                "tol": c.tolerance, "inv_m": 1.0 / self.m,
                "inv_mdtl": 1.0 / (self.m * self.sample_time * c.control_effectiveness)}

    def states(self):
        return {"n": 0.0, "started": 0.0, "count": 0.0, "p_start": 0.0, "usum": 0.0, "osum": 0.0, "xs0": 0.0,
                "xs1": 0.0, "gam": 0.0, "s2": 0.0, "ad": 0.0, "an2": 0.0, "stamp_k": 0.0}

    def vector_states(self):
        cap = self.cap
        return {"bv": np.zeros(2 * cap), "alpha": np.zeros(cap), "cm": np.zeros(cap * cap), "qm": np.zeros(cap * cap), "km": np.zeros(cap * cap),
                "stamp": np.zeros(cap), "kv": np.zeros(cap), "cv": np.zeros(cap), "ev": np.zeros(cap),
                "sv": np.zeros(cap)}

    def helpers(self):
        return HELPER

    def code(self):
        update = (
            "{nn}, {gg}, {vv} = gp_update({bv}, {alpha}, {cm}, {qm}, {km}, {stamp}, {kv}, {cv}, {ev}, {sv}, int({n}), "
            "{budget}, {xs0} * {inv_m}, {xs1} * {inv_m}, {ym}, {iw0}, {iw1}, {noise}, {tol}, "
            + str(self.config.delete == "oldest") + ", " + str(self.config.inverse == "exact") + ", {stamp_k})\n"
        )
        return {"sample": (
            "if {started} != 0.0:\n"
            "    {count} += 1.0\n"
            "    {usum} += {ail}\n"
            "    if {count} >= {m}:\n"
            "        {ym} = " + window_estimate("{usum}") + " - {osum} * {inv_m}\n"
            "        " + update.replace("\n", "\n        ").rstrip() + "\n"
            "        {n} = float({nn})\n"
            "        {gam} = {gg}\n"
            "        {s2} = {vv}\n"
            "        {stamp_k} += 1.0\n"
            "        {an2} = 0.0\n"
            "        for i in range(int({n})):\n"
            "            {an2} += {alpha}[i] * {alpha}[i]\n"
            "        {count} = 0.0\n"
            "if {count} == 0.0:\n"
            "    {started} = 1.0\n"
            "    {p_start} = {p_m}\n"
            "    {usum} = 0.0\n"
            "    {osum} = 0.0\n"
            "    {xs0} = 0.0\n"
            "    {xs1} = 0.0\n"
            "{xs0} += {phi_m}\n"
            "{xs1} += {p_m}\n"
            "{osum} += {uad}\n"
            "{nu} = gp_mean({bv}, {alpha}, int({n}), {phi_m}, {p_m}, {iw0}, {iw1})\n"
            "{ad} = {nu}\n"
            "{uad} += {nu}"
        )}

    def bounds(self):
        return (Bound("{an2} <= {lim_w2}", "|alpha| of the GP > simulation.max_weight_norm (or not finite)"),)

    def signals(self):
        return (
            Signal("gp_size", "1", "GP dictionary size", "{n}", 30),
            Signal("gp_novelty", "1", "kernel linear-independence gamma of the last data point", "{gam}", 30.1),
            Signal("gp_variance", "rad^2", "GP predictive variance k** + k'Ck at the last data point, before its update",
                   "{s2}", 30.2),
            Signal("gp_adaptive_input", "rad", "the GP's share of uad: its posterior mean at the measured state",
                   "{ad}", 30.3),
            Signal("gp_alpha_norm", "rad", "norm of the GP's alpha", "math.sqrt({an2})", 30.4),
        )


BASES.register("gp", GpConfig, GpBasis,
               "budgeted sparse online Gaussian process on (phi, p) (Chowdhary et al. 2015)")
