"""Honest, readable peers of the compiled kernel for the FS-MRAC / MRAC / MFC loop.

Both run the same algorithm as the generated kernel (:mod:`fsmrac_cli.simulation.engine`; RK4 at the
plant step with the control held, exact ZOH reference model, exact-leakage
weight update, the same pre-drawn command and noise), so their trajectories
must agree with the kernel's to rounding:

- :func:`numpy_loop`: a plain Python/NumPy loop, one step at a time;
- :func:`python_control_loop`: the closed loop as a discrete-time
  ``control.nlsys`` (update = one controller sample followed by ``m`` RK4 plant
  steps) simulated with ``control.input_output_response``.

They take a :class:`fsmrac_cli.simulation.Prepared` scenario and return
``(time, roll_angle)`` at the controller sample instants.
"""

from __future__ import annotations


import numpy as np

from fsmrac_cli.running.runner import CHUNK_SAMPLES


def _signals(prepared, n_samples):
    """Command and noise per sample, drawn exactly as the runner draws them."""
    scenario = prepared.scenario
    dt = scenario.sample_time
    command = prepared.command.sample(np.arange(n_samples) * dt)
    draw = prepared.noise.stream(dt)
    noise = np.concatenate([draw(min(CHUNK_SAMPLES, n_samples - i)) for i in range(0, n_samples, CHUNK_SAMPLES)])
    return command, noise


def _derivative(x, uc, d, plant, w2, two_zw):
    p, phi, u, du = x
    return np.array([plant.control_effectiveness * u + plant.moment(p, phi) + d, p, du, w2 * (uc - u) - two_zw * du])


def _rk4(x, uc, t, h, disturbance, plant, w2, two_zw):
    d0, d_half, d1 = disturbance.evaluate(np.array([t, t + 0.5 * h, t + h]))
    k1 = _derivative(x, uc, d0, plant, w2, two_zw)
    k2 = _derivative(x + 0.5 * h * k1, uc, d_half, plant, w2, two_zw)
    k3 = _derivative(x + 0.5 * h * k2, uc, d_half, plant, w2, two_zw)
    k4 = _derivative(x + h * k3, uc, d1, plant, w2, two_zw)
    return x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


class _Controller:
    """One controller sample: measurement, nominal law, adaptive law (basis parts evaluated
    exactly, with NumPy trigonometry), for the shipped laws (a linear nominal part, and for
    the adaptive ones basis parts and the sigma update)."""

    def __init__(self, prepared):
        self.law = prepared.law
        nominal = self.law.nominal
        self.k_plant, self.k_ref, self.k_int, self.k_cmd = nominal.k_plant, nominal.k_ref, nominal.k_int, nominal.k_cmd
        self.ref_a, self.ref_b = self.law.reference.A, self.law.reference.B
        self.dt = prepared.scenario.sample_time
        self.integrate = prepared.noise.integrate_angle

    def sample(self, t, x, z, W, noise_int, angle_sum, r, n):
        law = self.law
        p_m = x[0] + n
        phi_m = x[1] + noise_int if self.integrate else x[1]
        u_cmd = self.k_cmd * r + self.k_int * angle_sum - self.k_plant @ np.array([p_m, phi_m, x[2], x[3]]) - self.k_ref @ z
        uad = 0.0
        if law.adaptive:
            beta = np.concatenate([part.evaluate(t, p_m, phi_m) for part in law.basis_parts])
            uad = W @ beta
            s = (p_m - z[0]) * law.pb[0] + (phi_m - z[1]) * law.pb[1]
            W = law.update.a * W + law.update.c * s * beta
        return u_cmd - uad, W, noise_int + n * self.dt, angle_sum + phi_m * self.dt


def numpy_loop(prepared):
    """The closed loop as a plain NumPy loop; returns roll angle at the sample instants."""
    scenario = prepared.scenario
    h, m = scenario.plant_step, scenario.steps_per_sample
    n_samples = scenario.n_steps // m
    command, noise = _signals(prepared, n_samples + 1)
    controller = _Controller(prepared)
    plant, w2, two_zw = prepared.plant, prepared.actuator.omega**2, 2 * prepared.actuator.zeta * prepared.actuator.omega
    x = np.zeros(4)
    z = np.zeros(5)
    W = np.zeros(max(prepared.law.n_basis, 1))
    noise_int = angle_sum = 0.0
    out = np.empty(n_samples + 1)
    for k in range(n_samples + 1):
        out[k] = x[1]
        if k == n_samples:
            break
        t = k * m * h
        uc, W, noise_int, angle_sum = controller.sample(t, x, z, W, noise_int, angle_sum, command[k], noise[k])
        for i in range(m):
            n = k * m + i
            x = _rk4(x, uc, n * h, h, prepared.disturbance, plant, w2, two_zw)
            z = controller.ref_a @ z + controller.ref_b * command[k]
    return np.arange(n_samples + 1) * m * h, out


def python_control_loop(prepared):
    """The closed loop as a discrete-time ``control.nlsys`` at the sample time."""
    import control

    scenario = prepared.scenario
    h, m = scenario.plant_step, scenario.steps_per_sample
    dt = m * h
    n_samples = scenario.n_steps // m
    command, noise = _signals(prepared, n_samples + 1)
    controller = _Controller(prepared)
    nb = max(prepared.law.n_basis, 1)
    plant, w2, two_zw = prepared.plant, prepared.actuator.omega**2, 2 * prepared.actuator.zeta * prepared.actuator.omega

    def update(t, state, inputs, params):
        x, z, W = state[:4], state[4:9], state[9:9 + nb]
        noise_int, angle_sum = state[9 + nb], state[10 + nb]
        r, n = inputs
        uc, W, noise_int, angle_sum = controller.sample(t, x, z, W, noise_int, angle_sum, r, n)
        k = int(round(t / dt))
        for i in range(m):
            x = _rk4(x, uc, (k * m + i) * h, h, prepared.disturbance, plant, w2, two_zw)
            z = controller.ref_a @ z + controller.ref_b * r
        return np.concatenate([x, z, W, [noise_int, angle_sum]])

    system = control.nlsys(update, lambda t, state, inputs, params: state[1:2], inputs=2, outputs=1,
                           states=11 + nb, dt=dt, name="fsmrac_closed_loop")
    times = np.arange(n_samples + 1) * dt
    response = control.input_output_response(system, times, np.vstack([command, noise]), np.zeros(11 + nb))
    return times, np.asarray(response.outputs).reshape(-1)
