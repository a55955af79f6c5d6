"""A plain NumPy reference of GP-MRAC's budgeted sparse online GP (Csató & Opper 2002 in the
form of fsmrac_cli/controllers/gp.py's docstring), written for clarity, not speed: arrays grow
and shrink with ``np.append`` / ``np.delete`` (the compiled helper keeps fixed slots and swaps
the leaving point into the last one), matrix products by NumPy."""

from __future__ import annotations

import numpy as np


class SparseOnlineGP:
    """``update(x, y)`` one data point; ``mean(x)`` the posterior mean; ``bv``, ``alpha``, ``C``, ``Q``."""

    def __init__(self, budget: int, widths, noise_variance: float, tolerance: float, delete: str = "score",
                 inverse: str = "exact"):
        self.budget = budget
        self.inv_w2 = 1.0 / np.asarray(widths, dtype=float) ** 2
        self.noise = noise_variance
        self.tol = tolerance
        self.delete = delete
        self.inverse = inverse
        self.bv = np.zeros((0, 2))
        self.alpha = np.zeros(0)
        self.C = np.zeros((0, 0))
        self.Q = np.zeros((0, 0))
        self.order = np.zeros(0)   # arrival number of each point
        self.arrivals = 0
        self.gamma = 0.0
        self.s2 = 0.0

    def kernel(self, x) -> np.ndarray:
        d = self.bv - np.asarray(x, dtype=float)
        return np.exp(-0.5 * (d * d) @ self.inv_w2)

    def gram(self) -> np.ndarray:
        d = self.bv[:, None, :] - self.bv[None, :, :]
        return np.exp(-0.5 * (d * d) @ self.inv_w2)

    def mean(self, x) -> float:
        return float(self.alpha @ self.kernel(x)) if len(self.alpha) else 0.0

    def update(self, x, y) -> None:
        k = self.kernel(x)
        m = float(self.alpha @ k)
        s2 = 1.0 + float(k @ self.C @ k)
        q = (y - m) / (self.noise + s2)
        r = -1.0 / (self.noise + s2)
        e = self.Q @ k
        gamma = 1.0 - float(k @ e)
        self.gamma, self.s2 = gamma, s2
        self.arrivals += 1
        if len(k) and gamma < self.tol:       # project onto the dictionary
            s = self.C @ k + e
            eta = 1.0 / (1.0 + gamma * r)
            self.alpha = self.alpha + q * eta * s
            self.C = self.C + r * eta * np.outer(s, s)
            return
        s = np.append(self.C @ k, 1.0)
        n = len(k)
        self.alpha = np.append(self.alpha, 0.0) + q * s
        grown = np.zeros((n + 1, n + 1))
        grown[:n, :n] = self.C
        self.C = grown + r * np.outer(s, s)
        self.bv = np.vstack([self.bv, np.asarray(x, dtype=float)[None, :]])
        if self.inverse == "exact":
            self.Q = np.linalg.inv(self.gram())
        else:
            self.Q = np.block([[self.Q + np.outer(e, e) / gamma, -e[:, None] / gamma],
                               [-e[None, :] / gamma, np.array([[1.0 / gamma]])]])
        self.order = np.append(self.order, self.arrivals)
        if len(self.alpha) > self.budget:
            if self.delete == "oldest":
                j = int(np.argmin(self.order))
            else:
                j = int(np.argmin(np.abs(self.alpha) / np.diag(self.Q)))
            self._remove(j)

    def _remove(self, j: int) -> None:
        a, c, q = self.alpha[j], self.C[j, j], self.Q[j, j]
        qs = np.delete(self.Q[:, j], j)
        cs = np.delete(self.C[:, j], j)
        keep = lambda mat: np.delete(np.delete(mat, j, axis=0), j, axis=1)  # noqa: E731
        self.alpha = np.delete(self.alpha, j) - (a / q) * qs
        self.C = keep(self.C) + (c / q ** 2) * np.outer(qs, qs) - (np.outer(qs, cs) + np.outer(cs, qs)) / q
        self.Q = keep(self.Q) - np.outer(qs, qs) / q
        self.bv = np.delete(self.bv, j, axis=0)
        self.order = np.delete(self.order, j)


def replay(signals, gp: SparseOnlineGP, dt: float, L: float = 1.0, window: int = 1, ideal: bool = True,
           others=None):
    """The compiled part's data stream from the record of a run whose record holds every sample:
    one point per ``window`` samples, then the mean at the sample's measured state. The aileron a
    sample reads: with an ideal actuator the command recorded one row before (held since), else
    the recorded aileron of its row. ``others``: the adaptive input of the parts before the GP at
    each sample (subtracted from the target), default none."""
    phi = np.asarray(signals["measured_roll_angle"])
    p = np.asarray(signals["measured_roll_rate"])
    u = np.asarray(signals["aileron"])
    if ideal:
        u = np.concatenate([[0.0], u[:-1]])
    means, sizes = [], []
    start = 0
    for k in range(len(p)):
        if k - start == window:
            y = (p[k] - p[start]) / (window * dt * L) - np.mean(u[start + 1:k + 1])
            if others is not None:
                y -= np.mean(others[start:k])
            gp.update([np.mean(phi[start:k]), np.mean(p[start:k])], y)
            start = k
        means.append(gp.mean([phi[k], p[k]]))
        sizes.append(len(gp.alpha))
    return np.asarray(means), np.asarray(sizes)
