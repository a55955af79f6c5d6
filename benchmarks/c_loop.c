/* The FS-MRAC closed loop of fsmrac's kernel as a plain C loop, for the benchmark only.
 *
 * Same algorithm and order of operations as the kernel fsmrac_cli/simulation/engine.py generates
 * (RK4 at the plant step, control held, gust table interpolated at the stage
 * times, exact-ZOH reference model, exact-leakage update, per-harmonic rotations
 * re-anchored every 4096 samples, metric sums on every step); it records the
 * roll angle at every sample instant. Built by bench.py with `cc -O3 -march=native`.
 */
#include <math.h>

static inline double wing_rock(double p, double phi, const double *wr) {
    return wr[0] * phi + wr[1] * p + wr[2] * fabs(phi) * p + wr[3] * fabs(p) * p + wr[4] * p * p * p;
}

static inline double external(double t, const double *table, long n, double inv_step) {
    if (n == 0) return 0.0;
    double x = t * inv_step;
    long i = (long)x;
    if (i >= n - 1) return table[n - 1];
    return table[i] + (x - i) * (table[i + 1] - table[i]);
}

double fsmrac_loop(long n_final, double h, long m, const double *command, const double *noise,
                   const double *wr, double wc, double zc, const double *table, long table_n, double table_step,
                   const double *A, const double *B, const double *kp, const double *kr, double k_int, double k_cmd,
                   double leak_a, double leak_c, double pb0, double pb1, long n_harm, double omega0,
                   double *roll_out, double *W, double *hc, double *hs, double *rc, double *rs) {
    double dt = m * h, w2 = wc * wc, tzw = 2.0 * zc * wc, inv = 1.0 / table_step;
    double p = 0, phi = 0, u = 0, du = 0, z[5] = {0, 0, 0, 0, 0}, zn[5];
    double r = 0, uc = 0, uad = 0, p_m = 0, phi_m = 0, noise_int = 0, angle_sum = 0;
    double sum_e2 = 0, max_e = 0, sum_u2 = 0, sum_est2 = 0;
    for (long q = 0; q < n_harm; q++) { rc[q] = cos((q + 1) * omega0 * dt); rs[q] = sin((q + 1) * omega0 * dt); }
    long k = 0, count = 0;
    for (long n = 0; n <= n_final; n++) {
        if (count == 0) {
            count = m;
            r = command[k];
            double nk = noise[k];
            p_m = p + nk;
            phi_m = phi + noise_int;
            noise_int += nk * dt;
            double u_cmd = k_cmd * r + k_int * angle_sum - (kp[0] * p_m + kp[1] * phi_m + kp[2] * u + kp[3] * du);
            u_cmd -= kr[0] * z[0] + kr[1] * z[1] + kr[2] * z[2] + kr[3] * z[3] + kr[4] * z[4];
            angle_sum += phi_m * dt;
            if (k % 4096 == 0)
                for (long q = 0; q < n_harm; q++) { hc[q] = cos((q + 1) * omega0 * (k * dt)); hs[q] = sin((q + 1) * omega0 * (k * dt)); }
            double cs = leak_c * ((p_m - z[0]) * pb0 + (phi_m - z[1]) * pb1);
            uad = W[0];
            W[0] = leak_a * W[0] + cs;
            for (long q = 0; q < n_harm; q++) {
                double c = hc[q], s = hs[q], wcq = W[1 + q], wsq = W[1 + n_harm + q];
                uad += wcq * c + wsq * s;
                W[1 + q] = leak_a * wcq + cs * c;
                W[1 + n_harm + q] = leak_a * wsq + cs * s;
                hc[q] = c * rc[q] - s * rs[q];
                hs[q] = s * rc[q] + c * rs[q];
            }
            uc = u_cmd - uad;
            roll_out[k] = phi;
            k++;
        }
        count--;
        double d0 = external(n * h, table, table_n, inv);
        double dwr = wing_rock(p, phi, wr), e = phi - z[1];
        sum_e2 += e * e; if (fabs(e) > max_e) max_e = fabs(e);
        sum_u2 += u * u; double est = uad - (dwr + d0); sum_est2 += est * est;
        if (n == n_final) break;
        double dh = external((n + 0.5) * h, table, table_n, inv), d1 = external((n + 1) * h, table, table_n, inv);
        double hh = 0.5 * h;
        double k1p = u + dwr + d0, k1f = p, k1u = du, k1d = w2 * (uc - u) - tzw * du;
        double p2 = p + hh * k1p, f2 = phi + hh * k1f, u2 = u + hh * k1u, d2 = du + hh * k1d;
        double k2p = u2 + wing_rock(p2, f2, wr) + dh, k2f = p2, k2u = d2, k2d = w2 * (uc - u2) - tzw * d2;
        double p3 = p + hh * k2p, f3 = phi + hh * k2f, u3 = u + hh * k2u, d3 = du + hh * k2d;
        double k3p = u3 + wing_rock(p3, f3, wr) + dh, k3f = p3, k3u = d3, k3d = w2 * (uc - u3) - tzw * d3;
        double p4 = p + h * k3p, f4 = phi + h * k3f, u4 = u + h * k3u, d4 = du + h * k3d;
        double k4p = u4 + wing_rock(p4, f4, wr) + d1, k4f = p4, k4u = d4, k4d = w2 * (uc - u4) - tzw * d4;
        double s6 = h / 6.0;
        p += s6 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
        phi += s6 * (k1f + 2.0 * k2f + 2.0 * k3f + k4f);
        u += s6 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
        du += s6 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d);
        for (int i = 0; i < 5; i++) {
            double v = B[i] * r;
            for (int q = 0; q < 5; q++) v += A[5 * i + q] * z[q];
            zn[i] = v;
        }
        for (int i = 0; i < 5; i++) z[i] = zn[i];
        if (!(fabs(phi) <= 3.14159)) return -1.0;
    }
    return sum_e2 + max_e + sum_u2 + sum_est2;
}

/* The same closed loop with everything else the generated kernel does at each step, for a
 * comparison of equal work: the squared weight norm, the kernel's metrics (the squared and largest
 * tracking error, aileron, estimation error, command rate and command gap, the largest weight norm),
 * its four divergence bounds, the gust table indexed as t / step (as ExternalDisturbance), the
 * aileron effectiveness L_delta, the sensor's noise-integration switch and the record: 13 signals
 * and the weights every `decimate` steps. Returns the step after a failed bound, or -1. */
static inline double external_div(double t, const double *table, long n, double step) {
    if (n == 0) return 0.0;
    double x = t / step;
    long i = (long)x;
    if (i >= n - 1) return table[n - 1];
    return table[i] + (x - i) * (table[i + 1] - table[i]);
}

long fsmrac_loop_full(long n_final, double h, long m, long decimate, const double *command, const double *noise,
                      double L, const double *wr, double wc, double zc, const double *table, long table_n,
                      double table_step, const double *A, const double *B, const double *kp, const double *kr,
                      double k_int, double k_cmd, double leak_a, double leak_c, double pb0, double pb1,
                      double integrate, long n_harm, double omega0, const double *limits,
                      double *metrics, double *record, double *wrecord,
                      double *W, double *beta, double *hc, double *hs, double *rc, double *rs) {
    double dt = m * h, w2 = wc * wc, tzw = 2.0 * zc * wc;
    double p = 0, phi = 0, u = 0, du = 0, z[5] = {0, 0, 0, 0, 0}, zn[5];
    double r = 0, uc = 0, uad = 0, p_m = 0, phi_m = 0, noise_int = 0, angle_sum = 0, wn2 = 0;
    double sum_e2 = 0, max_e = 0, sum_u2 = 0, sum_est2 = 0, count = 0, max_u = 0, max_w2 = 0;
    double sum_rate2 = 0, max_rate = 0, sum_gap2 = 0, uc_prev = 0;
    long nw = 1 + 2 * n_harm, stop = -1;
    for (long q = 0; q < n_harm; q++) { rc[q] = cos((q + 1) * omega0 * dt); rs[q] = sin((q + 1) * omega0 * dt); }
    long k = 0, sample_count = 0, record_count = 0, row = 0;
    double d_t = external_div(0.0, table, table_n, table_step);
    for (long n = 0; n <= n_final; n++) {
        if (sample_count == 0) {
            sample_count = m;
            r = command[k];
            if (k % 4096 == 0)
                for (long q = 0; q < n_harm; q++) { hc[q] = cos((q + 1) * omega0 * (k * dt)); hs[q] = sin((q + 1) * omega0 * (k * dt)); }
            double nk = noise[k];
            p_m = p + nk;
            phi_m = integrate != 0.0 ? phi + noise_int : phi;
            noise_int += nk * dt;
            double s = (p_m - z[0]) * pb0 + (phi_m - z[1]) * pb1;
            double u_nom = k_cmd * r + k_int * angle_sum - (kp[0] * p_m + kp[1] * phi_m + kp[2] * u + kp[3] * du);
            u_nom -= kr[0] * z[0] + kr[1] * z[1] + kr[2] * z[2] + kr[3] * z[3] + kr[4] * z[4];
            angle_sum += phi_m * dt;
            double cs = leak_c * s;
            uad = W[0];
            beta[0] = 1.0;
            W[0] = leak_a * W[0] + cs;
            wn2 = W[0] * W[0];
            for (long q = 0; q < n_harm; q++) {
                double c = hc[q], sn = hs[q], wcq = W[1 + q], wsq = W[1 + n_harm + q];
                beta[1 + q] = c;
                beta[1 + n_harm + q] = sn;
                uad += wcq * c + wsq * sn;
                W[1 + q] = leak_a * wcq + cs * c;
                W[1 + n_harm + q] = leak_a * wsq + cs * sn;
                hc[q] = c * rc[q] - sn * rs[q];
                hs[q] = sn * rc[q] + c * rs[q];
            }
            /* the norm in the kernel's order (0, the cosines, the sines) */
            for (long i = 1; i < nw; i++) wn2 += W[i] * W[i];
            uc = u_nom - uad;
            k++;
        }
        sample_count--;
        double dwr = wing_rock(p, phi, wr), e = phi - z[1];
        sum_e2 += e * e; if (fabs(e) > max_e) max_e = fabs(e);
        sum_u2 += u * u;
        double est = uad - (dwr + d_t); sum_est2 += est * est;
        count += 1.0;
        if (fabs(u) > max_u) max_u = fabs(u);
        if (wn2 > max_w2) max_w2 = wn2;
        double rate = (uc - uc_prev) / dt;
        uc_prev = uc;
        sum_rate2 += rate * rate * (dt / h);
        if (fabs(rate) > max_rate) max_rate = fabs(rate);
        double gap = uc - u; sum_gap2 += gap * gap;
        if (record_count == 0) {
            double *out = record + 13 * row;
            out[0] = n * h; out[1] = r; out[2] = p; out[3] = phi; out[4] = p_m; out[5] = phi_m; out[6] = z[0];
            out[7] = z[1]; out[8] = uc; out[9] = u; out[10] = dwr; out[11] = d_t; out[12] = uad;
            for (long i = 0; i < nw; i++) wrecord[nw * row + i] = W[i];
            record_count = decimate;
            row++;
        }
        record_count--;
        if (n == n_final) break;
        double dh = external_div((n + 0.5) * h, table, table_n, table_step);
        double d1 = external_div((n + 1) * h, table, table_n, table_step);
        double hh = 0.5 * h;
        double k1p = L * u + dwr + d_t, k1f = p, k1u = du, k1d = w2 * (uc - u) - tzw * du;
        double p2 = p + hh * k1p, f2 = phi + hh * k1f, u2 = u + hh * k1u, d2 = du + hh * k1d;
        double k2p = L * u2 + wing_rock(p2, f2, wr) + dh, k2f = p2, k2u = d2, k2d = w2 * (uc - u2) - tzw * d2;
        double p3 = p + hh * k2p, f3 = phi + hh * k2f, u3 = u + hh * k2u, d3 = du + hh * k2d;
        double k3p = L * u3 + wing_rock(p3, f3, wr) + dh, k3f = p3, k3u = d3, k3d = w2 * (uc - u3) - tzw * d3;
        double p4 = p + h * k3p, f4 = phi + h * k3f, u4 = u + h * k3u, d4 = du + h * k3d;
        double k4p = L * u4 + wing_rock(p4, f4, wr) + d1, k4f = p4, k4u = d4, k4d = w2 * (uc - u4) - tzw * d4;
        double s6 = h / 6.0;
        p += s6 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
        phi += s6 * (k1f + 2.0 * k2f + 2.0 * k3f + k4f);
        u += s6 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
        du += s6 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d);
        d_t = d1;
        if (!(fabs(phi) <= limits[0]) || !(fabs(p) <= limits[1]) || !(fabs(u) <= limits[2]) || !(wn2 <= limits[3])) {
            stop = n + 1;
            break;
        }
        for (int i = 0; i < 5; i++) {
            double v = B[i] * r;
            for (int q = 0; q < 5; q++) v += A[5 * i + q] * z[q];
            zn[i] = v;
        }
        for (int i = 0; i < 5; i++) z[i] = zn[i];
    }
    metrics[0] = sum_e2; metrics[1] = max_e; metrics[2] = sum_u2; metrics[3] = sum_est2; metrics[4] = count;
    metrics[5] = max_u; metrics[6] = max_w2; metrics[7] = sum_rate2; metrics[8] = max_rate; metrics[9] = sum_gap2;
    return stop;
}
