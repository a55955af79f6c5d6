"""The compiled closed-loop kernel: arrays in, arrays out, nothing allocated per step.

Plant + actuator ``[p, phi, u, u']`` by classic RK4 at ``h`` with the controller
output held (ZOH); the external disturbance is evaluated at the RK4 stage times
(linear interpolation of its table, plus the exact sinusoid). The controller
runs every ``m`` plant steps (see :mod:`fsmrac_cli.controllers.base` for the
law and its discretisation). The Fourier harmonics come from one rotation per
sample and complex multiplication, re-anchored exactly every
:data:`RESYNC_SAMPLES` samples to keep rounding drift below 1e-12.

Everything random or commanded is drawn in Python beforehand and passed in per
chunk; the kernel is called chunk after chunk with its state arrays carried, so
memory is bounded by the chunk and the decimated record.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

RESYNC_SAMPLES = 4096

#: Columns of the scalar record, in order.
RECORD_COLUMNS = (
    "time", "command", "roll_rate", "roll_angle", "measured_roll_rate", "measured_roll_angle",
    "reference_roll_rate", "reference_roll_angle", "aileron_command", "aileron",
    "wing_rock", "gust", "adaptive_input",
)
#: Layout of the ``held`` state array: values the controller holds between samples.
HELD = ("command", "aileron_command", "adaptive_input", "measured_roll_rate", "measured_roll_angle",
        "noise_integral", "angle_sum", "cos1", "sin1")
#: Layout of the ``acc`` metric accumulators.
ACC = ("sum_sq_error", "max_abs_error", "sum_sq_aileron", "sum_sq_estimation", "count")


@njit(cache=True, inline="always")
def wing_rock(p, phi, wr):
    """delta_wr (2.4), rad/s^2."""
    return wr[0] * phi + wr[1] * p + wr[2] * abs(phi) * p + wr[3] * abs(p) * p + wr[4] * p * p * p


@njit(cache=True, inline="always")
def external(t, table, inv_step, sin_amp, sin_omega, sin_phase):
    """delta_ex(t): table interpolated linearly plus the exact sinusoid."""
    value = 0.0
    n = table.shape[0]
    if n > 0:
        x = t * inv_step
        i = int(x)
        if i >= n - 1:
            value = table[n - 1]
        else:
            value = table[i] + (x - i) * (table[i + 1] - table[i])
    if sin_amp != 0.0:
        value += sin_amp * math.sin(sin_omega * t + sin_phase)
    return value


@njit(cache=True)
def rk4_step(x, uc, d0, d_half, d1, h, wr, w2, two_zw):
    """One RK4 step of (2.7) in place on ``x = [p, phi, u, u']`` with ``uc`` held.

    ``d0, d_half, d1`` are delta_ex at t, t + h/2, t + h.
    """
    p, phi, u, du = x[0], x[1], x[2], x[3]
    k1p = u + wing_rock(p, phi, wr) + d0
    k1f = p
    k1u = du
    k1d = w2 * (uc - u) - two_zw * du

    hh = 0.5 * h
    p2, f2, u2, d2 = p + hh * k1p, phi + hh * k1f, u + hh * k1u, du + hh * k1d
    k2p = u2 + wing_rock(p2, f2, wr) + d_half
    k2f = p2
    k2u = d2
    k2d = w2 * (uc - u2) - two_zw * d2

    p3, f3, u3, d3 = p + hh * k2p, phi + hh * k2f, u + hh * k2u, du + hh * k2d
    k3p = u3 + wing_rock(p3, f3, wr) + d_half
    k3f = p3
    k3u = d3
    k3d = w2 * (uc - u3) - two_zw * d3

    p4, f4, u4, d4 = p + h * k3p, phi + h * k3f, u + h * k3u, du + h * k3d
    k4p = u4 + wing_rock(p4, f4, wr) + d1
    k4f = p4
    k4u = d4
    k4d = w2 * (uc - u4) - two_zw * d4

    s = h / 6.0
    x[0] = p + s * (k1p + 2.0 * k2p + 2.0 * k3p + k4p)
    x[1] = phi + s * (k1f + 2.0 * k2f + 2.0 * k3f + k4f)
    x[2] = u + s * (k1u + 2.0 * k2u + 2.0 * k3u + k4u)
    x[3] = du + s * (k1d + 2.0 * k2d + 2.0 * k3d + k4d)


@njit(cache=True)
def run_chunk(
    n_begin, n_end, n_final, h, m, decimate,
    x, z, z_next, held, W, beta,
    command, noise, sample_begin,
    wr, omega_c, zeta_c,
    table, table_step, sin_amp, sin_omega, sin_phase,
    ref_A, ref_B, k_plant, k_ref, k_int, k_cmd,
    basis, leak_a, leak_c, pb0, pb1, n_harm, omega0, integrate_angle, max_angle,
    record, weights, record_begin, acc,
):
    """Advance instants ``n_begin <= n < n_end`` (``n_begin`` a multiple of ``m``).

    At each instant: sample the controller if due, accumulate metrics, record
    every ``decimate``-th instant, then (unless ``n == n_final``) take one RK4
    step. Returns the instant at which divergence was detected, or -1.
    """
    dt = m * h
    w2 = omega_c * omega_c
    two_zw = 2.0 * zeta_c * omega_c
    inv_step = 1.0 / table_step
    nz = z.shape[0]
    nb = W.shape[0]
    cd = math.cos(omega0 * dt)
    sd = math.sin(omega0 * dt)

    r = held[0]
    uc = held[1]
    uad = held[2]
    p_m = held[3]
    phi_m = held[4]
    noise_int = held[5]
    angle_sum = held[6]
    c1 = held[7]
    s1 = held[8]

    sample_count = 0  # instants until the next sample (n_begin is a sample instant)
    record_count = (decimate - n_begin % decimate) % decimate
    row = record_begin
    d_t = external(n_begin * h, table, inv_step, sin_amp, sin_omega, sin_phase)
    diverged = -1

    for n in range(n_begin, n_end):
        if sample_count == 0:
            sample_count = m
            k = n // m
            j = k - sample_begin
            r = command[j]
            nk = noise[j]
            p_m = x[0] + nk
            phi_m = x[1] + noise_int if integrate_angle else x[1]
            noise_int += nk * dt
            u_cmd = k_cmd * r + k_int * angle_sum
            u_cmd -= k_plant[0] * p_m + k_plant[1] * phi_m + k_plant[2] * x[2] + k_plant[3] * x[3]
            for i in range(nz):
                u_cmd -= k_ref[i] * z[i]
            angle_sum += phi_m * dt
            if basis != 0:
                if basis == 1:
                    beta[0] = phi_m
                    beta[1] = p_m
                    beta[2] = abs(phi_m) * p_m
                    beta[3] = abs(p_m) * p_m
                    beta[4] = p_m * p_m * p_m
                else:
                    if k % RESYNC_SAMPLES == 0:
                        c1 = math.cos(omega0 * (k * dt))
                        s1 = math.sin(omega0 * (k * dt))
                    beta[0] = 1.0
                    ck = c1
                    sk = s1
                    for q in range(n_harm):
                        beta[1 + q] = ck
                        beta[1 + n_harm + q] = sk
                        ck, sk = ck * c1 - sk * s1, sk * c1 + ck * s1
                    c1, s1 = c1 * cd - s1 * sd, s1 * cd + c1 * sd
                s = (p_m - z[0]) * pb0 + (phi_m - z[1]) * pb1
                uad = 0.0
                for i in range(nb):
                    uad += W[i] * beta[i]
                    W[i] = leak_a[i] * W[i] + leak_c[i] * beta[i] * s
            uc = u_cmd - uad
        sample_count -= 1

        d_wr = wing_rock(x[0], x[1], wr)
        error = x[1] - z[1]
        acc[0] += error * error
        if abs(error) > acc[1]:
            acc[1] = abs(error)
        acc[2] += x[2] * x[2]
        estimation = uad - (d_wr + d_t)
        acc[3] += estimation * estimation
        acc[4] += 1.0

        if record_count == 0:
            record_count = decimate
            record[row, 0] = n * h
            record[row, 1] = r
            record[row, 2] = x[0]
            record[row, 3] = x[1]
            record[row, 4] = p_m
            record[row, 5] = phi_m
            record[row, 6] = z[0]
            record[row, 7] = z[1]
            record[row, 8] = uc
            record[row, 9] = x[2]
            record[row, 10] = d_wr
            record[row, 11] = d_t
            record[row, 12] = uad
            for i in range(nb):
                weights[row, i] = W[i]
            row += 1
        record_count -= 1

        if n == n_final:
            break
        d_half = external((n + 0.5) * h, table, inv_step, sin_amp, sin_omega, sin_phase)
        d_next = external((n + 1) * h, table, inv_step, sin_amp, sin_omega, sin_phase)
        rk4_step(x, uc, d_t, d_half, d_next, h, wr, w2, two_zw)
        d_t = d_next
        for i in range(nz):
            v = ref_B[i] * r
            for q in range(nz):
                v += ref_A[i, q] * z[q]
            z_next[i] = v
        for i in range(nz):
            z[i] = z_next[i]
        if not (abs(x[1]) <= max_angle):
            diverged = n + 1
            break

    held[0] = r
    held[1] = uc
    held[2] = uad
    held[3] = p_m
    held[4] = phi_m
    held[5] = noise_int
    held[6] = angle_sum
    held[7] = c1
    held[8] = s1
    return diverged, row
