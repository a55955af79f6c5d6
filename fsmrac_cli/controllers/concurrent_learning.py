"""Concurrent learning (Chowdhary & Johnson; LITERATURE.md sections 2 and 3).

A history stack of recorded points ``(beta_j, Delta_j)`` adds to the plain
update a term that drives the model error at the recorded points to zero::

    W' = gamma beta s + gamma_cl sum_j beta_j eps_j,     eps_j = Delta_j - W' beta_j

stepped once per sample: ``W+ = W + gamma dt beta s + dt gamma_cl sum_j beta_j eps_j``
(``eps_j`` with the weights before the step).

What ``Delta_j`` is (the documented derivative estimate). The target of
``uad = W' beta`` is ``Delta / L`` (``p' = L u + Delta``: ``L uad = Delta``
cancels it). Over a window of ``m`` samples ending at sample ``k``
(``m = window / dt``), ``p_k - p_{k-m} = int (L u + Delta) dt``, so::

    Delta_j = (p_k - p_{k-m}) / (m dt L) - mean(u),     beta_j = mean(beta)

with trapezoid means over the ``m + 1`` samples (``pairing: forward``: ``beta_j`` the basis at
the window's start and ``mean(u)`` the mean of ``u`` read at the window's last ``m`` samples:
with an ideal actuator the aileron read at a sample is the command held over the sample
before it, so for a one-sample window and an Euler plant ``Delta_j = Delta(x_{k-1})``
exactly), ``p`` the measured roll rate,
``u`` the actuated aileron and ``L`` the designer's ``control_effectiveness``.
It is exact for a constant ``Delta`` and second order in the window otherwise;
noise on ``p`` enters divided by the window (choose it long against the noise,
short against the motion). One candidate per window.

Recording (the novelty test): a candidate is kept when the stack is empty or
``|beta_j - beta_last| / |beta_j| >= threshold``; when the stack is full it
replaces the point whose replacement gives the largest ``sigma_min`` (smallest
singular value of the ``n_basis x size`` stack matrix, from the eigenvalues of
the smaller Gram matrix), if that beats the current one (``recording: sv_max``,
Chowdhary & Johnson, "A singular value maximizing data recording algorithm for
concurrent learning", ACC 2011). The two baselines of that paper:
``recording: static`` keeps the first full stack, ``recording: cyclic`` replaces
the oldest point (a ring). Recorded signals:
``stack_size`` and ``stack_sigma_min``. An empty stack (``max_size: 0``) is the
plain law.
"""

from __future__ import annotations

from typing import Literal

from pydantic import ConfigDict, Field

import numpy as np

from ..schema import ComponentConfig
from ..simulation.blocks import Block, Signal
from .updates import UPDATES, leakage_coefficients

HELPER = '''
@njit(cache=True)
def stack_sigma_min(stack, size, nb, replace, candidate):
    """Smallest singular value of the nb x size matrix of stack columns (column ``replace`` -> candidate)."""
    if size == 0:
        return 0.0
    z = np.empty((nb, size))
    for j in range(size):
        for i in range(nb):
            z[i, j] = candidate[i] if j == replace else stack[j * nb + i]
    if size <= nb:
        g = z.T @ z
    else:
        g = z @ z.T
    values = np.linalg.eigvalsh(g)
    return math.sqrt(max(values[0], 0.0))
'''


def window_estimate(u_sum: str) -> str:
    """Source text of the window estimate of ``Delta / L`` above,
    ``(p_k - p_k-m) / (m dt L) - (sum of u) / m``, given the text of the sum of ``u`` over the
    window (also the GP's data target, :mod:`.gp`)."""
    return "({p_m} - {p_start}) * {inv_mdtl} - " + u_sum + " * {inv_m}"


def window_samples(window: float, sample_time: float, where: str) -> int:
    """``m = window / sample_time`` samples, or the message naming ``where`` if it is no positive multiple."""
    m = window / sample_time
    if abs(m - round(m)) > 1e-9 * m or round(m) < 1:
        raise ValueError(f"{where}: must be a positive multiple of sample_time ({sample_time:g} s), "
                         f"got {window:g} s; fix: use e.g. {max(1, round(m)) * sample_time:g}")
    return int(round(m))


class ConcurrentLearningConfig(ComponentConfig):
    """``update: {kind: concurrent_learning, gamma_cl: 1, max_size: 30, threshold: 0.081, window: 0.05,
    control_effectiveness: 1}``."""

    model_config = ConfigDict(title="CL")

    kind: Literal["concurrent_learning"] = "concurrent_learning"
    gamma_cl: float = Field(1.0, ge=0, description="learning rate of the recorded data (1/s per unit beta^2)")
    max_size: int = Field(30, ge=0, le=500, description="history-stack size (0: the plain law)")
    threshold: float = Field(0.081, ge=0, description="novelty test |beta - beta_last| / |beta| >= threshold")
    window: float = Field(0.05, gt=0, description="s, the window of the Delta estimate (a multiple of sample_time)")
    control_effectiveness: float = Field(1.0, gt=0, description="L, the designer's estimate, (rad/s^2)/rad")
    pairing: Literal["trapezoid", "forward"] = Field(
        "trapezoid", description="(beta_j, Delta_j) from trapezoid means over the window, or beta at its start and "
                                 "u read at its last samples (exact: Euler plant, ideal actuator, one-sample window)")
    recording: Literal["sv_max", "static", "cyclic"] = Field(
        "sv_max", description="a full stack: swap to maximise sigma_min, keep it (static), or replace the oldest (cyclic)")


class ConcurrentLearning(Block):
    locals = ("cs", "eps", "nb2", "dd", "dhat", "best", "best_j", "v", "jj")

    #: set by the adaptive law (the basis size) before the layout is built
    n_basis = 0

    def __init__(self, config: ConcurrentLearningConfig, gamma: float, sample_time: float) -> None:
        self.config = config
        self.a, self.c = leakage_coefficients(gamma, 0.0, "sigma", sample_time)
        self.sample_time = sample_time
        self.m = window_samples(config.window, sample_time, "update.window")
        self.report = {"window_samples": self.m, "history_stack_max_size": config.max_size}

    def helpers(self) -> str:
        return HELPER

    def params(self):
        cfg = self.config
        return {"a": self.a, "c": self.c, "dtg": self.sample_time * cfg.gamma_cl, "thr2": cfg.threshold ** 2,
                "inv_m": 1.0 / self.m, "inv_mdtl": 1.0 / (self.m * self.sample_time * cfg.control_effectiveness),
                **self._pairing()}

    def _pairing(self) -> dict:
        """Weights of the window's samples: trapezoid means of beta and u (start, interior, end),
        or ``forward``: beta at the window's start and the mean of u read at its last m samples."""
        if self.config.pairing == "forward":
            return {"hs": 1.0, "hi": 0.0, "he": 0.0, "bm": 1.0, "us": 0.0, "ue": 1.0}
        return {"hs": 0.5, "hi": 1.0, "he": 0.5, "bm": 1.0 / self.m, "us": 0.5, "ue": 0.5}

    def shared_ints(self):
        return {"nb": self.n_basis, "ms": self.config.max_size, "m": self.m}

    def structure(self):
        return (self.config.recording,)

    def states(self):
        return {"ring": 0.0, "size": 0.0, "sigma_min": 0.0, "count": 0.0, "started": 0.0, "p_start": 0.0, "usum": 0.0}

    def vector_states(self):
        nb, ms = self.n_basis, self.config.max_size
        return {"SB": np.zeros(max(ms, 1) * nb), "SD": np.zeros(max(ms, 1)), "last": np.zeros(nb),
                "bsum": np.zeros(nb), "grad": np.zeros(nb)}

    def code(self):
        return {"sample": (
            # the recorded-data term with the weights before the step
            "for i in range({nb}):\n"
            "    {grad}[i] = 0.0\n"
            "for jj in range(int({size})):\n"
            "    {eps} = {SD}[jj]\n"
            "    for i in range({nb}):\n"
            "        {eps} -= {W}[i] * {SB}[jj * {nb} + i]\n"
            "    for i in range({nb}):\n"
            "        {grad}[i] += {SB}[jj * {nb} + i] * {eps}\n"
            "{cs} = {c} * {s}\n"
            "{wn2} = 0.0\n"
            "for i in range({nb}):\n"
            "    w_new = {a} * {W}[i] + {cs} * {beta}[i]\n"
            "    if {size} > 0.0:\n"
            "        w_new += {dtg} * {grad}[i]\n"
            "    {W}[i] = w_new\n"
            "    {wn2} += w_new * w_new\n"
            # the window estimate of Delta and the history stack
            "if {ms} > 0:\n"
            "    if {started} == 0.0:\n"
            "        {started} = 1.0\n"
            "        {p_start} = {p_m}\n"
            "        {usum} = {us} * {ail}\n"
            "        {count} = 0.0\n"
            "        for i in range({nb}):\n"
            "            {bsum}[i] = {hs} * {beta}[i]\n"
            "    else:\n"
            "        {count} += 1.0\n"
            "        if {count} < {m}:\n"
            "            for i in range({nb}):\n"
            "                {bsum}[i] += {hi} * {beta}[i]\n"
            "            {usum} += {ail}\n"
            "        else:\n"
            "            {nb2} = 0.0\n"
            "            {dd} = 0.0\n"
            "            for i in range({nb}):\n"
            "                {bsum}[i] = ({bsum}[i] + {he} * {beta}[i]) * {bm}\n"
            "                {nb2} += {bsum}[i] * {bsum}[i]\n"
            "                {dd} += ({bsum}[i] - {last}[i]) * ({bsum}[i] - {last}[i])\n"
            "            {dhat} = " + window_estimate("({usum} + {ue} * {ail})") + "\n"
            "            if {nb2} > 0.0 and ({size} == 0.0 or {dd} >= {thr2} * {nb2}):\n"
            "                for i in range({nb}):\n"
            "                    {last}[i] = {bsum}[i]\n"
            "                if {size} < {ms}:\n"
            "                    {jj} = int({size})\n"
            "                    for i in range({nb}):\n"
            "                        {SB}[{jj} * {nb} + i] = {bsum}[i]\n"
            "                    {SD}[{jj}] = {dhat}\n"
            "                    {size} += 1.0\n"
            "                    {sigma_min} = stack_sigma_min({SB}, {jj} + 1, {nb}, -1, {bsum})\n"
            + self._full_stack() +
            "            {p_start} = {p_m}\n"
            "            {usum} = {us} * {ail}\n"
            "            {count} = 0.0\n"
            "            for i in range({nb}):\n"
            "                {bsum}[i] = {hs} * {beta}[i]"
        )}

    def _full_stack(self) -> str:
        """The template of a candidate offered to a full stack (by ``recording``)."""
        if self.config.recording == "static":
            return ""
        if self.config.recording == "cyclic":
            return (
                "                else:\n"
                "                    {jj} = int({ring})\n"
                "                    for i in range({nb}):\n"
                "                        {SB}[{jj} * {nb} + i] = {bsum}[i]\n"
                "                    {SD}[{jj}] = {dhat}\n"
                "                    {ring} = float(({jj} + 1) % {ms})\n"
                "                    {sigma_min} = stack_sigma_min({SB}, {ms}, {nb}, -1, {bsum})\n"
            )
        return (
            "                else:\n"
            "                    {best} = {sigma_min}\n"
            "                    {best_j} = -1\n"
            "                    for {jj} in range({ms}):\n"
            "                        {v} = stack_sigma_min({SB}, {ms}, {nb}, {jj}, {bsum})\n"
            "                        if {v} > {best}:\n"
            "                            {best} = {v}\n"
            "                            {best_j} = {jj}\n"
            "                    if {best_j} >= 0:\n"
            "                        for i in range({nb}):\n"
            "                            {SB}[{best_j} * {nb} + i] = {bsum}[i]\n"
            "                        {SD}[{best_j}] = {dhat}\n"
            "                        {sigma_min} = {best}\n"
        )

    def signals(self):
        return (
            Signal("stack_size", "1", "concurrent-learning history-stack size", "{size}", 20),
            Signal("stack_sigma_min", "units of beta", "smallest singular value of the history stack", "{sigma_min}", 21),
        )


def build_concurrent_learning(config: ConcurrentLearningConfig, gamma: float, sample_time: float) -> ConcurrentLearning:
    return ConcurrentLearning(config, gamma, sample_time)


UPDATES.register("concurrent_learning", ConcurrentLearningConfig, build_concurrent_learning,
                 "concurrent learning with a history stack (Chowdhary & Johnson)")
