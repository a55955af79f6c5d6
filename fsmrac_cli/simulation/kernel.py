"""The compiled closed-loop kernel: arrays in, arrays out, nothing allocated per step.

Plant + actuator ``[p, phi, u, u']`` by classic RK4 at ``h`` with the controller
output held (ZOH); the external disturbance is evaluated at the RK4 stage times
(linear interpolation of its table, plus the sinusoid by rotation). The controller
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

from ..caches import njit

RESYNC_SAMPLES = 4096

#: Columns of the scalar record, in order.
RECORD_COLUMNS = (
    "time", "command", "roll_rate", "roll_angle", "measured_roll_rate", "measured_roll_angle",
    "reference_roll_rate", "reference_roll_angle", "aileron_command", "aileron",
    "wing_rock", "gust", "adaptive_input",
)
#: Layouts (documentation) of the ``held`` array (values the controller holds between
#: samples) and of the ``acc`` metric accumulators.
HELD = ("command", "aileron_command", "adaptive_input", "measured_roll_rate", "measured_roll_angle",
        "noise_integral", "angle_sum")
ACC = ("sum_sq_error", "max_abs_error", "sum_sq_aileron", "sum_sq_estimation", "count")


@njit(cache=True, inline="always")
def wing_rock(p, phi, wr):
    """delta_wr (2.4), rad/s^2."""
    return wr[0] * phi + wr[1] * p + wr[2] * abs(phi) * p + wr[3] * abs(p) * p + wr[4] * p * p * p


@njit(cache=True, inline="always")
def table_value(t, table, inv_step):
    """The tabulated part of delta_ex(t), linearly interpolated.

    Written with early returns: this shape compiles to branch-light code and is
    ~30 % faster in the kernel than the nested-if form.
    """
    n = table.shape[0]
    if n == 0:
        return 0.0
    x = t * inv_step
    i = int(x)
    if i >= n - 1:
        return table[n - 1]
    return table[i] + (x - i) * (table[i + 1] - table[i])


FASTMATH = {"contract", "arcp", "nsz", "reassoc", "afn"}  # never nnan/ninf: divergence checks need NaN


@njit(cache=True, inline="always", fastmath=FASTMATH)
def rk4(p, phi, u, du, uc, wing_rock0, d0, d_half, d1, h, wr, w2, two_zw):
    """One classic RK4 step of (2.7) with ``uc`` held; returns the new ``(p, phi, u, u')``.

    ``wing_rock0`` is delta_wr at the current state (the caller has it already);
    ``d0, d_half, d1`` are delta_ex at t, t + h/2, t + h.
    """
    k1p = u + wing_rock0 + d0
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
    x[0], x[1], x[2], x[3] = rk4(x[0], x[1], x[2], x[3], uc, wing_rock(x[0], x[1], wr), d0, d_half, d1,
                                 h, wr, w2, two_zw)


@njit(cache=True, fastmath=FASTMATH)
def run_chunk(
    n_begin, n_end, n_final, h, m, decimate,
    x, z, held, adaptive, n_basis, beta,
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
    step. ``x, z, held, adaptive`` (weights W, then the harmonics' cos and
    sin, then two work rows) and ``acc`` carry the state between calls.
    Returns ``(instant divergence was detected or -1, next record row)``.

    ``z`` (reference model + its angle integral) has 5 entries; smaller models
    are zero-padded (:func:`fsmrac_cli.running.runner.padded_reference`).
    Harmonic ``q`` of the Fourier basis is advanced by its own rotation
    ``(cos q w0 dt, sin q w0 dt)`` each sample, re-anchored exactly every
    ``RESYNC_SAMPLES`` samples; a sinusoidal disturbance likewise by a rotation
    per half step: no trigonometric call per step.
    """
    dt = m * h
    w2 = omega_c * omega_c
    two_zw = 2.0 * zeta_c * omega_c
    inv_step = 1.0 / table_step
    # W, the harmonics and their rotations share one buffer: separate allocations
    # can land a multiple of 4 KiB apart and make the CPU stall on false
    # store-to-load dependencies (seen as a 2x slowdown in some processes)
    nb = n_basis
    W = adaptive[:nb]
    harmonic_cos = adaptive[nb:nb + n_harm]
    harmonic_sin = adaptive[nb + n_harm:nb + 2 * n_harm]
    rot_cos = adaptive[nb + 2 * n_harm:nb + 3 * n_harm]
    rot_sin = adaptive[nb + 3 * n_harm:nb + 4 * n_harm]
    for q in range(n_harm):
        rot_cos[q] = math.cos((q + 1) * omega0 * dt)
        rot_sin[q] = math.sin((q + 1) * omega0 * dt)

    p, phi, u, du = x[0], x[1], x[2], x[3]
    r, uc, uad, p_m, phi_m, noise_int, angle_sum = held[0], held[1], held[2], held[3], held[4], held[5], held[6]
    sum_e2, max_e, sum_u2, sum_est2, count = acc[0], acc[1], acc[2], acc[3], acc[4]

    sample_count = 0  # instants until the next sample (n_begin is a sample instant)
    k = n_begin // m  # index of the next sample
    record_count = (decimate - n_begin % decimate) % decimate
    row = record_begin
    diverged = -1
    # the sinusoidal part sin(w t + phase) advances by a rotation of w h / 2 per half
    # step, re-anchored exactly every RESYNC_SAMPLES steps
    has_sine = sin_amp != 0.0
    half_cos = math.cos(0.5 * sin_omega * h)
    half_sin = math.sin(0.5 * sin_omega * h)
    sine_s = math.sin(sin_omega * (n_begin * h) + sin_phase)
    sine_c = math.cos(sin_omega * (n_begin * h) + sin_phase)
    d_t = table_value(n_begin * h, table, inv_step) + sin_amp * sine_s

    for n in range(n_begin, n_end):
        if sample_count == 0:
            sample_count = m
            j = k - sample_begin
            r = command[j]
            nk = noise[j]
            p_m = p + nk
            phi_m = phi + noise_int if integrate_angle else phi
            noise_int += nk * dt
            u_cmd = k_cmd * r + k_int * angle_sum - (k_plant[0] * p_m + k_plant[1] * phi_m + k_plant[2] * u + k_plant[3] * du)
            u_cmd -= k_ref[0] * z[0] + k_ref[1] * z[1] + k_ref[2] * z[2] + k_ref[3] * z[3] + k_ref[4] * z[4]
            angle_sum += phi_m * dt
            if basis == 1:
                beta[0] = phi_m
                beta[1] = p_m
                beta[2] = abs(phi_m) * p_m
                beta[3] = abs(p_m) * p_m
                beta[4] = p_m * p_m * p_m
                cs = leak_c * ((p_m - z[0]) * pb0 + (phi_m - z[1]) * pb1)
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
                cs = leak_c * ((p_m - z[0]) * pb0 + (phi_m - z[1]) * pb1)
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
        sample_count -= 1

        d_wr = wing_rock(p, phi, wr)
        error = phi - z[1]
        sum_e2 += error * error
        if abs(error) > max_e:
            max_e = abs(error)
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
            record[row, 6] = z[0]
            record[row, 7] = z[1]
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
        d_half = table_value((n + 0.5) * h, table, inv_step)
        d_next = table_value((n + 1) * h, table, inv_step)
        if has_sine:
            sine_s, sine_c = sine_s * half_cos + sine_c * half_sin, sine_c * half_cos - sine_s * half_sin
            d_half += sin_amp * sine_s
            if (n + 1) % RESYNC_SAMPLES == 0:
                angle = sin_omega * ((n + 1) * h) + sin_phase
                sine_s, sine_c = math.sin(angle), math.cos(angle)
            else:
                sine_s, sine_c = sine_s * half_cos + sine_c * half_sin, sine_c * half_cos - sine_s * half_sin
            d_next += sin_amp * sine_s
        p, phi, u, du = rk4(p, phi, u, du, uc, d_wr, d_t, d_half, d_next, h, wr, w2, two_zw)
        d_t = d_next
        z0 = ref_B[0] * r
        z1 = ref_B[1] * r
        z2 = ref_B[2] * r
        z3 = ref_B[3] * r
        z4 = ref_B[4] * r
        for q in range(5):
            zq = z[q]
            z0 += ref_A[0, q] * zq
            z1 += ref_A[1, q] * zq
            z2 += ref_A[2, q] * zq
            z3 += ref_A[3, q] * zq
            z4 += ref_A[4, q] * zq
        z[0], z[1], z[2], z[3], z[4] = z0, z1, z2, z3, z4
        if not (abs(phi) <= max_angle):
            diverged = n + 1
            break

    x[0], x[1], x[2], x[3] = p, phi, u, du
    held[0], held[1], held[2], held[3], held[4], held[5], held[6] = r, uc, uad, p_m, phi_m, noise_int, angle_sum
    acc[0], acc[1], acc[2], acc[3], acc[4] = sum_e2, max_e, sum_u2, sum_est2, count
    return diverged, row
