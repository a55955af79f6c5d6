"""Pure-NumPy reference implementations of the update-law modifications
(LITERATURE.md section 3), written for clarity, not speed, to test the compiled
components against.

Discrete-time semantics shared with the compiled rules (one update per
controller sample ``dt``, ``beta`` and ``s = e' P B`` held over the sample):

- leakage (sigma- and e-modification) ``W' = -lam W + gamma beta s`` is stepped
  exactly: ``W+ = a W + c beta s``, ``a = exp(-lam dt)``,
  ``c = gamma (1 - a) / lam`` (``gamma dt`` if ``lam = 0``);
  e-modification has ``lam = gamma sigma_e |s|``, recomputed every sample;
- projection: ``W+ = W + dt Proj(W, gamma beta s)``, then, if the step left the
  ball ``|W| <= bound_max`` (the O(dt^2) overshoot of an Euler step along the
  boundary), ``W+`` scaled back onto it;
- dead zone: no update while ``|s| < threshold``;
- concurrent learning: ``W+ = W + c beta s + dt gamma_cl sum_j beta_j eps_j``,
  ``eps_j = Delta_j - W' beta_j`` with the current ``W``.
"""

from __future__ import annotations

import math

import numpy as np


# ---------------------------------------------------------------------------
# projection operator
# ---------------------------------------------------------------------------
def projection_chowdhary(theta, y, bound: float, epsilon: float) -> np.ndarray:
    """Chowdhary's ``projop.m``: ``f = (|t|^2 - tmax^2) / (eps tmax^2)``, ``grad f = 2 t / (eps tmax^2)``;
    ``Proj = y`` if ``f < 0`` or ``grad f' y <= 0``, else ``y - grad f (grad f' y) f / |grad f|^2``.
    ``f = 1`` on ``|theta| = bound sqrt(1 + eps)``."""
    theta, y = np.asarray(theta, float), np.asarray(y, float)
    f = (theta @ theta - bound**2) / (epsilon * bound**2)
    grad = 2.0 * theta / (epsilon * bound**2)
    if f < 0.0 or grad @ y <= 0.0:
        return y.copy()
    return y - grad * (grad @ y) * f / (grad @ grad)


def projection_lavretsky(theta, y, bound: float, epsilon: float) -> np.ndarray:
    """Lavretsky & Gibson's form: ``f = ((1 + eps) |t|^2 - tmax^2) / (eps tmax^2)``,
    ``grad f = 2 (1 + eps) t / (eps tmax^2)``; same switching; ``f = 1`` on ``|theta| = bound``."""
    theta, y = np.asarray(theta, float), np.asarray(y, float)
    f = ((1.0 + epsilon) * (theta @ theta) - bound**2) / (epsilon * bound**2)
    grad = 2.0 * (1.0 + epsilon) * theta / (epsilon * bound**2)
    if f < 0.0 or grad @ y <= 0.0:
        return y.copy()
    return y - grad * (grad @ y) * f / (grad @ grad)


def projection_radius(bound: float, epsilon: float, form: str) -> float:
    """The norm ``f = 1`` sets: ``bound sqrt(1 + eps)`` (Chowdhary) or ``bound`` (Lavretsky)."""
    return bound * math.sqrt(1.0 + epsilon) if form == "chowdhary" else bound


def projection_step(w, beta, s, gamma, dt, bound, epsilon, form="chowdhary") -> np.ndarray:
    operator = projection_chowdhary if form == "chowdhary" else projection_lavretsky
    w_next = w + dt * operator(w, gamma * np.asarray(beta) * s, bound, epsilon)
    radius = projection_radius(bound, epsilon, form)
    norm = float(np.linalg.norm(w_next))
    return w_next * (radius / norm) if norm > radius else w_next


# ---------------------------------------------------------------------------
# leakage, e-modification, dead zone
# ---------------------------------------------------------------------------
def leakage_step(w, beta, s, gamma, rate, dt) -> np.ndarray:
    """Exact step of ``W' = -rate W + gamma beta s`` with ``beta s`` held."""
    a = math.exp(-rate * dt)
    c = gamma * (1.0 - a) / rate if rate > 0.0 else gamma * dt
    return a * np.asarray(w) + c * (np.asarray(beta) * s)


def e_modification_step(w, beta, s, gamma, sigma_e, dt, error_norm=None) -> np.ndarray:
    """``W' = gamma (beta s - sigma_e |s| W)`` (Narendra & Annaswamy); ``error_norm`` in place of
    ``|s|`` gives Chowdhary's variant (``|e|``)."""
    size = abs(s) if error_norm is None else error_norm
    return leakage_step(w, beta, s, gamma, gamma * sigma_e * size, dt)


def dead_zone_step(w, beta, s, gamma, threshold, dt, measure=None) -> np.ndarray:
    """No adaptation while ``|s|`` (or ``measure``, e.g. ``|e|``) is below ``threshold``."""
    size = abs(s) if measure is None else measure
    if size < threshold:
        return np.asarray(w, float).copy()
    return leakage_step(w, beta, s, gamma, 0.0, dt)


# ---------------------------------------------------------------------------
# concurrent learning
# ---------------------------------------------------------------------------
def sigma_min(stack: np.ndarray) -> float:
    """Smallest singular value of the ``n_basis x size`` stack matrix (0 for an empty stack)."""
    if stack.shape[1] == 0:
        return 0.0
    return float(np.linalg.svd(stack, compute_uv=False).min())


class HistoryStack:
    """Chowdhary & Johnson's history stack of ``(beta_j, Delta_j)``.

    A candidate is recorded when the stack is empty or
    ``|beta - beta_last| / |beta| >= threshold``; when the stack is full the
    candidate replaces the point whose replacement gives the largest
    ``sigma_min`` of the stack, if that beats the current one (else it is dropped).
    """

    def __init__(self, n_basis: int, max_size: int, threshold: float, recording: str = "sv_max") -> None:
        self.beta = np.zeros((n_basis, 0))
        self.delta = np.zeros(0)
        self.max_size, self.threshold = max_size, threshold
        self.last = None
        self.recording = recording   # full stack: sv_max (swap), static (keep), cyclic (replace the oldest)
        self.oldest = 0

    @property
    def size(self) -> int:
        return self.beta.shape[1]

    def offer(self, beta, delta) -> bool:
        beta = np.asarray(beta, float)
        norm = float(np.linalg.norm(beta))
        if self.max_size == 0 or norm == 0.0:
            return False
        if self.last is not None and np.linalg.norm(beta - self.last) / norm < self.threshold:
            return False
        self.last = beta.copy()
        if self.size < self.max_size:
            self.beta = np.column_stack([self.beta, beta])
            self.delta = np.append(self.delta, delta)
            return True
        if self.recording == "static":
            return False
        if self.recording == "cyclic":
            self.beta[:, self.oldest], self.delta[self.oldest] = beta, delta
            self.oldest = (self.oldest + 1) % self.max_size
            return True
        best, best_j = sigma_min(self.beta), -1
        for j in range(self.size):
            trial = self.beta.copy()
            trial[:, j] = beta
            value = sigma_min(trial)
            if value > best:
                best, best_j = value, j
        if best_j < 0:
            return False
        self.beta[:, best_j] = beta
        self.delta[best_j] = delta
        return True

    def gradient(self, w) -> np.ndarray:
        """``sum_j beta_j eps_j``, ``eps_j = Delta_j - W' beta_j``."""
        if self.size == 0:
            return np.zeros(self.beta.shape[0])
        eps = self.delta - self.beta.T @ np.asarray(w)
        return self.beta @ eps


class WindowEstimate:
    """The target of ``uad`` at past samples from the measured roll rate: over a window
    of ``m`` samples ending at sample ``k``,
    ``Delta_hat = (p_k - p_{k-m}) / (m dt L) - mean_trap(u)`` (``Delta / L``) paired with
    ``beta_bar = mean_trap(beta)`` (trapezoid means over the ``m + 1`` samples),
    since ``p_k - p_{k-m} = int (L u + Delta) dt``. Candidates every ``m`` samples."""

    def __init__(self, m: int, dt: float, effectiveness: float = 1.0, pairing: str = "trapezoid") -> None:
        self.m, self.dt, self.effectiveness, self.pairing = m, dt, effectiveness, pairing
        self.window = None

    def sample(self, p, u, beta):
        """Feed sample ``k``; return ``(beta_bar, Delta_hat)`` at a window end, else None.
        ``pairing: forward``: ``beta`` at the window's start, ``u`` averaged over its last ``m`` samples."""
        beta = np.asarray(beta, float)
        if self.window is None:
            self.window = [(p, u, beta)]
            return None
        self.window.append((p, u, beta))
        if len(self.window) < self.m + 1:
            return None
        ps, us, bs = zip(*self.window)
        if self.pairing == "forward":
            beta_bar, u_bar = bs[0], float(np.mean(us[1:]))
        else:
            weights = np.ones(self.m + 1)
            weights[0] = weights[-1] = 0.5
            beta_bar = (weights[:, None] * np.array(bs)).sum(axis=0) / self.m
            u_bar = float(weights @ np.array(us)) / self.m
        delta = (ps[-1] - ps[0]) / (self.m * self.dt * self.effectiveness) - u_bar
        self.window = [self.window[-1]]
        return beta_bar, delta


def concurrent_learning_step(w, beta, s, gamma, gamma_cl, dt, stack: HistoryStack) -> np.ndarray:
    return np.asarray(w) + gamma * dt * (np.asarray(beta) * s) + dt * gamma_cl * stack.gradient(w)


# ---------------------------------------------------------------------------
# optimal control modification (Nguyen 2012)
# ---------------------------------------------------------------------------
def ocm_coefficient(a, p) -> float:
    """``c = B' P A^-1 B`` with ``B = [1, 0]'`` (states ``[p, phi]``)."""
    b = np.array([1.0, 0.0])
    return float(b @ np.asarray(p) @ np.linalg.solve(np.asarray(a), b))


def ocm_step(w, beta, s, gamma, nu, c, dt) -> np.ndarray:
    """Exact step of ``W' = gamma beta (s + nu c W' beta)`` with ``beta``, ``s`` held: the linear
    ODE ``[W; 1]' = [[gamma nu c beta beta', gamma s beta], [0, 0]] [W; 1]`` by the matrix exponential."""
    from scipy.linalg import expm

    beta = np.asarray(beta, float)
    n = beta.size
    m = np.zeros((n + 1, n + 1))
    m[:n, :n] = gamma * nu * c * np.outer(beta, beta)
    m[:n, n] = gamma * s * beta
    return (expm(m * dt) @ np.append(np.asarray(w, float), 1.0))[:n]


# ---------------------------------------------------------------------------
# composite MRAC (Slotine & Li; Cho, Shin, Kim & Tsourdos 2018)
# ---------------------------------------------------------------------------
class CompositeReference:
    """The sampled composite law of fsmrac_cli/controllers/composite.py, written plainly.

    ``sample(w, beta, s, p, u)`` returns ``W+``; ``p`` the measured roll rate and ``u`` the
    actuated aileron read at this sample; the model error over the sample before it is
    ``Delta = (p - p_prev) / dt - L u``.
    """

    def __init__(self, n, gamma, gamma_c, tau, dt, effectiveness=1.0, memory="instant", k_low=1.0, k_high=10.0,
                 theta=0.1, norm_eps=1e-10):
        self.gamma, self.gamma_c, self.tau, self.dt, self.L = gamma, gamma_c, tau, dt, effectiveness
        self.memory, self.k_low, self.k_high, self.theta, self.norm_eps = memory, k_low, k_high, theta, norm_eps
        self.a = math.exp(-dt / tau)
        self.bf = np.zeros(n)
        self.y = 0.0
        self.prev = None
        self.omega, self.m = np.zeros((n, n)), np.zeros(n)
        self.omega_a, self.m_a, self.saved = np.zeros((n, n)), np.zeros(n), 0.0
        self.eps = 0.0

    def sample(self, w, beta, s, p, u):
        w, beta = np.asarray(w, float), np.asarray(beta, float)
        if self.prev is not None:
            p_prev, beta_prev = self.prev
            delta = (p - p_prev) / self.dt - self.L * u      # the model error Delta
            self.y = self.a * self.y + (1 - self.a) * delta
            self.bf = self.a * self.bf + (1 - self.a) * beta_prev
        self.eps = float(w @ self.bf - self.y)
        if self.memory == "instant":
            grad = self.bf * self.eps
        else:
            norm = np.linalg.norm(self.bf) + self.norm_eps
            rate = np.linalg.norm((beta - self.bf) / self.tau) / norm
            k = self.k_low + (self.k_high - self.k_low) * math.tanh(self.theta * rate)
            decay = math.exp(-k * self.dt)
            gain = (1 - decay) / k if k > 0 else self.dt
            b, yn = self.bf / norm, self.y / norm
            self.omega = decay * self.omega + gain * np.outer(b, b)
            self.m = decay * self.m + gain * b * yn
            low = float(np.linalg.eigvalsh(self.omega)[0])
            if low <= 1e-12 * np.trace(self.omega):      # rank-deficient: exactly 0, not rounding
                low = 0.0
            if low >= self.saved:
                self.saved, self.omega_a, self.m_a = low, self.omega.copy(), self.m.copy()
            grad = self.omega_a @ w - self.m_a
        self.prev = (p, beta)
        return w + self.gamma * self.dt * beta * s - self.gamma_c * self.dt * grad


# ---------------------------------------------------------------------------
# closed-loop reference model (Gibson, Annaswamy & Lavretsky 2013)
# ---------------------------------------------------------------------------
def crm_discretisation(ar, h):
    """``(e^(Ar h), int_0^h e^(Ar t) dt)`` by the matrix exponential of ``[[Ar, I], [0, 0]]``."""
    from scipy.linalg import expm

    m = np.zeros((4, 4))
    m[:2, :2], m[:2, 2:] = ar, np.eye(2)
    big = expm(m * h)
    return big[:2, :2], big[:2, 2:]


def crm_replay(x_m, x_r, ell, ad, bd):
    """``x_c = x_r + d`` at every sample (one sample per plant step): ``v = l (x_m - x_c)`` held,
    ``d+ = Ad d + Bd v``; rows of ``x_m``, ``x_r`` are ``[p, phi]``."""
    d = np.zeros(2)
    out = np.zeros_like(np.asarray(x_r, float))
    for k in range(len(x_r)):
        out[k] = x_r[k] + d
        d = ad @ d + bd @ (ell * (x_m[k] - out[k]))
    return out


# ---------------------------------------------------------------------------
# single-hidden-layer network, both layers adapted (Lewis et al. 1996; Calise & Rysdyk 1998)
# ---------------------------------------------------------------------------
def shl_features(v, x, activation="sigmoid"):
    """``(sigma, sigma', z)`` at ``z = V' x``."""
    z = np.asarray(v).T @ np.asarray(x)
    if activation == "sigmoid":
        sig = 1.0 / (1.0 + np.exp(-z))
        return sig, sig * (1.0 - sig), z
    sig = np.tanh(z)
    return sig, 1.0 - sig * sig, z


def shl_hidden_step(v, x, w_hidden, s, gamma_v, kappa, size, dt, activation="sigmoid"):
    """Euler step of ``V' = gamma_v (x s (W' sigma') - kappa m V)``; ``w_hidden`` the outer weights
    of the hidden units (without the bias weight), ``size`` = m (|s|, |e| or 1)."""
    _, slope, _ = shl_features(v, x, activation)
    return v + dt * gamma_v * (np.outer(x, s * np.asarray(w_hidden) * slope) - kappa * size * v)


# ---------------------------------------------------------------------------
# L1 with projection-based adaptation (Hovakimyan & Cao 2010, chapter 2)
# ---------------------------------------------------------------------------
def projection_lavretsky_rate(theta, y, bound, epsilon):
    """``Proj(theta, y)`` in Lavretsky & Gibson's form (``projection_lavretsky`` above) for a
    vector or a scalar ``theta``."""
    theta, y = np.atleast_1d(np.asarray(theta, float)), np.atleast_1d(np.asarray(y, float))
    if not theta.any():
        return y.copy()
    return projection_lavretsky(theta, y, bound, epsilon)


class L1ProjectionReference:
    """The sampled L1 controller with projection-based adaptation: ``sample(x_m, r)`` returns
    ``uc`` and advances the predictor, the estimates and the filter (everything held over ``ts``)."""

    def __init__(self, am, pb, kr, ts, bandwidth, gamma, theta_max, sigma_max, epsilon, x0=(0.0, 0.0)):
        from scipy.linalg import expm

        self.e = expm(np.asarray(am) * ts)
        self.phi = np.linalg.solve(np.asarray(am), self.e - np.eye(2))
        self.pb, self.kr, self.ts = np.asarray(pb, float), np.asarray(kr, float), ts
        self.a = math.exp(-bandwidth * ts)
        self.gamma, self.theta_max, self.sigma_max, self.epsilon = gamma, theta_max, sigma_max, epsilon
        self.xh = np.asarray(x0, float).copy()
        self.theta, self.sigma = np.zeros(2), 0.0
        self.yr = self.ys = 0.0

    def sample(self, x_m, r):
        x_m = np.asarray(x_m, float)
        x_tilde = self.xh - x_m
        eta = self.theta @ x_m + self.sigma
        self.yr = self.a * self.yr + (1 - self.a) * self.kr[1] * r
        self.ys = self.a * self.ys + (1 - self.a) * eta
        uc = -self.kr @ x_m + self.yr - self.ys
        v = self.yr - self.ys + eta
        g = -(x_tilde @ self.pb)
        self.theta = self.theta + self.ts * self.gamma * projection_lavretsky_rate(self.theta, g * x_m,
                                                                                  self.theta_max, self.epsilon)
        self.sigma = self.sigma + self.ts * self.gamma * float(
            projection_lavretsky_rate(self.sigma, g, self.sigma_max, self.epsilon)[0])
        self.xh = self.e @ self.xh + self.phi[:, 0] * v
        return uc
