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
#: Instants per disturbance block (2 * BLOCK + 1 values stay in L1 cache).
BLOCK = 1024

#: Columns of the scalar record, in order.
RECORD_COLUMNS = (
    "time", "command", "roll_rate", "roll_angle", "measured_roll_rate", "measured_roll_angle",
    "reference_roll_rate", "reference_roll_angle", "aileron_command", "aileron",
    "wing_rock", "gust", "adaptive_input",
)
#: Layout of the ``held`` state array: values the controller holds between samples.
HELD = ("command", "aileron_command", "adaptive_input", "measured_roll_rate", "measured_roll_angle",
        "noise_integral", "angle_sum")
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


FASTMATH = {"contract", "arcp", "nsz", "reassoc", "afn"}  # never nnan/ninf: divergence checks need NaN


@njit(cache=True, inline="always", fastmath=FASTMATH)
def rk4(p, phi, u, du, uc, d0, d_half, d1, h, wr, w2, two_zw):
    """One classic RK4 step of (2.7) with ``uc`` held; returns the new ``(p, phi, u, u')``.

    ``d0, d_half, d1`` are delta_ex at t, t + h/2, t + h.
    """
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
    return (
        p + s * (k1p + 2.0 * k2p + 2.0 * k3p + k4p),
        phi + s * (k1f + 2.0 * k2f + 2.0 * k3f + k4f),
        u + s * (k1u + 2.0 * k2u + 2.0 * k3u + k4u),
        du + s * (k1d + 2.0 * k2d + 2.0 * k3d + k4d),
    )


@njit(cache=True)
def rk4_step(x, uc, d0, d_half, d1, h, wr, w2, two_zw):
    """In-place RK4 step on ``x = [p, phi, u, u']`` (for tests and peers)."""
    x[0], x[1], x[2], x[3] = rk4(x[0], x[1], x[2], x[3], uc, d0, d_half, d1, h, wr, w2, two_zw)


@njit(cache=True, fastmath=FASTMATH)
def run_chunk(
    n_begin, n_end, n_final, h, m, decimate,
    x, z, held, W, beta, harmonic_cos, harmonic_sin,
    command, noise, sample_begin,
    wr, omega_c, zeta_c,
    table, table_step, sin_amp, sin_omega, sin_phase,
    ref_A, ref_B, k_plant, k_ref, k_int, k_cmd,
    basis, leak_a, leak_c, pb0, pb1, n_harm, omega0, integrate_angle, max_angle,
    record, weights, record_begin, acc,
):
    """Advance instants ``n_begin <= n < n_end`` (``n_begin`` a multiple of ``m``).

    The reference state ``z`` has 5 entries (smaller models are zero-padded, see
    :func:`fsmrac_cli.simulation.runner.padded_reference`) so that it lives in
    registers.

    At each instant: sample the controller if due, accumulate metrics, record
    every ``decimate``-th instant, then (unless ``n == n_final``) take one RK4
    step. ``x, z, held, W, harmonic_*`` and ``acc`` carry the state between
    calls. Returns ``(instant divergence was detected or -1, next record row)``.

    Harmonic ``q`` of the Fourier basis is advanced by its own rotation
    ``(cos q w0 dt, sin q w0 dt)`` each sample: independent lanes the compiler
    vectorises, no trigonometric call but the exact re-anchoring every
    ``RESYNC_SAMPLES`` samples.
    """
    dt = m * h
    w2 = omega_c * omega_c
    two_zw = 2.0 * zeta_c * omega_c
    inv_step = 1.0 / table_step
    nb = W.shape[0]
    rot_cos = np.empty(n_harm)
    rot_sin = np.empty(n_harm)
    for q in range(n_harm):
        rot_cos[q] = math.cos((q + 1) * omega0 * dt)
        rot_sin[q] = math.sin((q + 1) * omega0 * dt)
    kp0, kp1, kp2, kp3 = k_plant[0], k_plant[1], k_plant[2], k_plant[3]
    kr0, kr1, kr2, kr3, kr4 = k_ref[0], k_ref[1], k_ref[2], k_ref[3], k_ref[4]
    a00, a01, a02, a03, a04 = ref_A[0, 0], ref_A[0, 1], ref_A[0, 2], ref_A[0, 3], ref_A[0, 4]
    a10, a11, a12, a13, a14 = ref_A[1, 0], ref_A[1, 1], ref_A[1, 2], ref_A[1, 3], ref_A[1, 4]
    a20, a21, a22, a23, a24 = ref_A[2, 0], ref_A[2, 1], ref_A[2, 2], ref_A[2, 3], ref_A[2, 4]
    a30, a31, a32, a33, a34 = ref_A[3, 0], ref_A[3, 1], ref_A[3, 2], ref_A[3, 3], ref_A[3, 4]
    a40, a41, a42, a43, a44 = ref_A[4, 0], ref_A[4, 1], ref_A[4, 2], ref_A[4, 3], ref_A[4, 4]
    b0, b1, b2, b3, b4 = ref_B[0], ref_B[1], ref_B[2], ref_B[3], ref_B[4]
    z0, z1, z2, z3, z4 = z[0], z[1], z[2], z[3], z[4]
    small_reference = True
    for i in range(5):
        for q in range(5):
            if (i > 2 or q > 2) and (ref_A[i, q] != 0.0 or ref_B[i] != 0.0):
                small_reference = False

    p, phi, u, du = x[0], x[1], x[2], x[3]
    r, uc, uad, p_m, phi_m, noise_int, angle_sum = held[0], held[1], held[2], held[3], held[4], held[5], held[6]
    sum_e2, max_e, sum_u2, sum_est2, count = acc[0], acc[1], acc[2], acc[3], acc[4]

    sample_count = 0  # instants until the next sample (n_begin is a sample instant)
    k = n_begin // m  # index of the next sample
    j = k - sample_begin
    record_count = (decimate - n_begin % decimate) % decimate
    row = record_begin
    diverged = -1
    # delta_ex at t_n and t_n + h/2 for a block of instants, evaluated in a
    # separate (vectorised) pass so the serial RK4 chain only loads it
    disturbance = np.empty(2 * BLOCK + 1)
    block_begin = n_begin
    while block_begin < n_end and diverged < 0:
        block_end = min(block_begin + BLOCK, n_end)
        for i in range(2 * (block_end - block_begin) + 1):
            disturbance[i] = external((block_begin + 0.5 * i) * h, table, inv_step, sin_amp, sin_omega, sin_phase)
        for n in range(block_begin, block_end):
            if sample_count == 0:
                sample_count = m
                r = command[j]
                nk = noise[j]
                p_m = p + nk
                phi_m = phi + noise_int if integrate_angle else phi
                noise_int += nk * dt
                u_cmd = k_cmd * r + k_int * angle_sum - (kp0 * p_m + kp1 * phi_m + kp2 * u + kp3 * du)
                u_cmd -= kr0 * z0 + kr1 * z1 + kr2 * z2 + kr3 * z3 + kr4 * z4
                angle_sum += phi_m * dt
                if basis == 1:
                    beta[0] = phi_m
                    beta[1] = p_m
                    beta[2] = abs(phi_m) * p_m
                    beta[3] = abs(p_m) * p_m
                    beta[4] = p_m * p_m * p_m
                    cs = leak_c * ((p_m - z0) * pb0 + (phi_m - z1) * pb1)
                    uad = 0.0
                    for i in range(nb):
                        uad += W[i] * beta[i]
                        W[i] = leak_a * W[i] + cs * beta[i]
                elif basis == 2:
                    if k % RESYNC_SAMPLES == 0:
                        for q in range(n_harm):
                            angle = (q + 1) * omega0 * (k * dt)
                            harmonic_cos[q] = math.cos(angle)
                            harmonic_sin[q] = math.sin(angle)
                    # beta = [1, cos(q w0 t) (q = 1..N), sin(q w0 t) (q = 1..N)]
                    cs = leak_c * ((p_m - z0) * pb0 + (phi_m - z1) * pb1)
                    uad = W[0]
                    W[0] = leak_a * W[0] + cs
                    for q in range(n_harm):
                        c = harmonic_cos[q]
                        sn = harmonic_sin[q]
                        wc = W[1 + q]
                        ws = W[1 + n_harm + q]
                        uad += wc * c + ws * sn
                        W[1 + q] = leak_a * wc + cs * c
                        W[1 + n_harm + q] = leak_a * ws + cs * sn
                        harmonic_cos[q] = c * rot_cos[q] - sn * rot_sin[q]
                        harmonic_sin[q] = sn * rot_cos[q] + c * rot_sin[q]
                uc = u_cmd - uad
                k += 1
                j += 1
            sample_count -= 1

            offset = 2 * (n - block_begin)
            d_t = disturbance[offset]
            d_wr = wing_rock(p, phi, wr)
            error = phi - z1
            sum_e2 += error * error
            max_e = max(max_e, abs(error))
            sum_u2 += u * u
            estimation = uad - (d_wr + d_t)
            sum_est2 += estimation * estimation
            count += 1.0

            if record_count == 0:
                record_count = decimate
                record[row, 0] = n * h
                record[row, 1] = r
                record[row, 2] = p
                record[row, 3] = phi
                record[row, 4] = p_m
                record[row, 5] = phi_m
                record[row, 6] = z0
                record[row, 7] = z1
                record[row, 8] = uc
                record[row, 9] = u
                record[row, 10] = d_wr
                record[row, 11] = d_t
                record[row, 12] = uad
                for i in range(nb):
                    weights[row, i] = W[i]
                row += 1
            record_count -= 1

            if n == n_final:
                break
            p, phi, u, du = rk4(p, phi, u, du, uc, d_t, disturbance[offset + 1], disturbance[offset + 2],
                                h, wr, w2, two_zw)
            if small_reference:  # 2-state model + integral: rows/columns 3, 4 are zero
                z0, z1, z2 = (
                    a00 * z0 + a01 * z1 + a02 * z2 + b0 * r,
                    a10 * z0 + a11 * z1 + a12 * z2 + b1 * r,
                    a20 * z0 + a21 * z1 + a22 * z2 + b2 * r,
                )
            else:
                z0, z1, z2, z3, z4 = (
                    a00 * z0 + a01 * z1 + a02 * z2 + a03 * z3 + a04 * z4 + b0 * r,
                    a10 * z0 + a11 * z1 + a12 * z2 + a13 * z3 + a14 * z4 + b1 * r,
                    a20 * z0 + a21 * z1 + a22 * z2 + a23 * z3 + a24 * z4 + b2 * r,
                    a30 * z0 + a31 * z1 + a32 * z2 + a33 * z3 + a34 * z4 + b3 * r,
                    a40 * z0 + a41 * z1 + a42 * z2 + a43 * z3 + a44 * z4 + b4 * r,
                )
            if not (abs(phi) <= max_angle):
                diverged = n + 1
                break

        block_begin = block_end

    x[0], x[1], x[2], x[3] = p, phi, u, du
    z[0], z[1], z[2], z[3], z[4] = z0, z1, z2, z3, z4
    held[0], held[1], held[2], held[3], held[4], held[5], held[6] = r, uc, uad, p_m, phi_m, noise_int, angle_sum
    acc[0], acc[1], acc[2], acc[3], acc[4] = sum_e2, max_e, sum_u2, sum_est2, count
    return diverged, row
