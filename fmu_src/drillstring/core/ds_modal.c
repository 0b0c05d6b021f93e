/* ds_modal: the modal form of the stepper (prescribed top speed): the mode shapes of the free rows by Sturm
 * bisection and inverse iteration, and the step in modal coordinates.  See dscore.h (ds_options.modal). */
#include "ds_internal.h"

/* The modal kernel works on pairs of modes.  With GCC/Clang it uses their 2 x double vector extension
 * (SSE2 on x86-64, NEON on arm64); elsewhere the same operations in the same order in scalar code, so both
 * give identical numbers.  -DDS_NO_VECTOR_EXT forces the scalar code. */
#if (defined(__GNUC__) || defined(__clang__)) && !defined(DS_NO_VECTOR_EXT)
#define DS_VEC 1
typedef double v2d __attribute__((vector_size(16)));
static inline v2d ld2(const double *p) { v2d v; memcpy(&v, p, sizeof v); return v; }
static inline void st2(double *p, v2d v) { memcpy(p, &v, sizeof v); }
#else
#define DS_VEC 0
#endif

/* the pencil (K_f, M_f) of the free rows (top node clamped): K_f diag kd, off -kel; M_f diag md, off mo */
static int sturm_count(int nf, const double *kd, const double *ko, const double *md, const double *mo, double s) {
    int neg = 0;
    double d = 1.0;
    for (int i = 0; i < nf; i++) {
        double a = kd[i] - s * md[i];
        if (i > 0) {
            double b = ko[i - 1] - s * mo[i - 1];
            a -= b * b / d;
        }
        if (a == 0.0) a = -1e-300;
        if (a < 0.0) neg++;
        d = a;
    }
    return neg;
}

/* sturm_count at DS_NB shifts s[j] at once (independent recurrences, interleaved so that their divisions
 * overlap: the set-up's bisection is latency-bound); neg[j] as sturm_count(..., s[j]) */
#define DS_NB 4
#define STURM_STEP(dj, sj, nj)                                   \
    do {                                                         \
        double a_ = kd[i] - (sj) * md[i], b_ = ko[i - 1] - (sj) * mo[i - 1]; \
        a_ -= b_ * b_ / (dj);                                    \
        a_ = a_ == 0.0 ? -1e-300 : a_;                           \
        (nj) += a_ < 0.0;                                        \
        (dj) = a_;                                               \
    } while (0)
static void sturm_counts(int nf, const double *kd, const double *ko, const double *md, const double *mo,
                         const double *s, int *neg) {
    const double s0 = s[0], s1 = s[1], s2 = s[2], s3 = s[3];
    double d0 = kd[0] - s0 * md[0], d1 = kd[0] - s1 * md[0], d2 = kd[0] - s2 * md[0], d3 = kd[0] - s3 * md[0];
    d0 = d0 == 0.0 ? -1e-300 : d0; d1 = d1 == 0.0 ? -1e-300 : d1;
    d2 = d2 == 0.0 ? -1e-300 : d2; d3 = d3 == 0.0 ? -1e-300 : d3;
    int n0 = d0 < 0.0, n1 = d1 < 0.0, n2 = d2 < 0.0, n3 = d3 < 0.0;
    for (int i = 1; i < nf; i++) {
        STURM_STEP(d0, s0, n0);
        STURM_STEP(d1, s1, n1);
        STURM_STEP(d2, s2, n2);
        STURM_STEP(d3, s3, n3);
    }
    neg[0] = n0; neg[1] = n1; neg[2] = n2; neg[3] = n3;
}
#undef STURM_STEP

/* eigenvalues k0 .. k0 + DS_NB - 1 (those < nf) of the pencil, each bisected in [lo, hi] to 4e-16 relative;
 * lam_lo[j]: the final lower end of each bracket */
static void bisect_group(int nf, const double *kd, const double *ko, const double *md, const double *mo, int k0,
                         double lo, double hi, double *lam, double *lam_lo) {
    double l[DS_NB], u[DS_NB], mid[DS_NB];
    int cnt[DS_NB];
    for (int j = 0; j < DS_NB; j++) { l[j] = lo; u[j] = hi; }
    for (int it = 0; it < 200; it++) {
        int open = 0;
        for (int j = 0; j < DS_NB; j++) {
            mid[j] = 0.5 * (l[j] + u[j]);
            open |= k0 + j < nf && u[j] - l[j] > 4e-16 * u[j];
        }
        if (!open) break;
        sturm_counts(nf, kd, ko, md, mo, mid, cnt);
        for (int j = 0; j < DS_NB; j++) {
            if (!(u[j] - l[j] > 4e-16 * u[j])) continue;   /* converged: its bracket stays */
            if (cnt[j] > k0 + j) u[j] = mid[j]; else l[j] = mid[j];
        }
    }
    for (int j = 0; j < DS_NB; j++) { lam[j] = 0.5 * (l[j] + u[j]); lam_lo[j] = l[j]; }
}

/* solve the tridiagonal T x = r (sub = super = off, diag) by Gaussian elimination with partial pivoting;
 * work: 4 nf doubles */
static void tri_gepp(int n, const double *diag, const double *off, double *r, double *work) {
    double *d = work, *du = work + n, *du2 = work + 2 * n, *dl = work + 3 * n;
    double tiny = 0.0;   /* a zero pivot is replaced by eps ||T|| (inverse iteration at an exact shift) */
    for (int i = 0; i < n; i++) {
        double a = fabs(diag[i]) + (i < n - 1 ? 2.0 * fabs(off[i]) : 0.0);
        if (a > tiny) tiny = a;
    }
    tiny *= 2.220446049250313e-16;
    for (int i = 0; i < n; i++) {
        d[i] = diag[i];
        du[i] = i < n - 1 ? off[i] : 0.0;
        dl[i] = i < n - 1 ? off[i] : 0.0;
        du2[i] = 0.0;
    }
    for (int i = 0; i < n - 1; i++) {
        if (fabs(d[i]) >= fabs(dl[i])) {
            if (fabs(d[i]) < tiny) d[i] = d[i] < 0.0 ? -tiny : tiny;
            double f = dl[i] / d[i];
            dl[i] = f;
            d[i + 1] -= f * du[i];
            r[i + 1] -= f * r[i];
        } else {  /* swap rows i and i+1 */
            double f = d[i] / dl[i];
            d[i] = dl[i];
            double t = d[i + 1];
            d[i + 1] = du[i] - f * t;
            if (i < n - 2) {
                du2[i] = du[i + 1];
                du[i + 1] = -f * du2[i];
            }
            du[i] = t;
            double tr = r[i];
            r[i] = r[i + 1];
            r[i + 1] = tr - f * r[i + 1];
            dl[i] = f;
        }
    }
    for (int i = 0; i < n; i++)
        if (fabs(d[i]) < tiny) d[i] = d[i] < 0.0 ? -tiny : tiny;
    r[n - 1] /= d[n - 1];
    if (n > 1) r[n - 2] = (r[n - 2] - du[n - 2] * r[n - 1]) / d[n - 2];
    for (int i = n - 3; i >= 0; i--) r[i] = (r[i] - du[i] * r[i + 1] - du2[i] * r[i + 2]) / d[i];
}

static void tri_mul(int n, const double *diag, const double *off, const double *x, double *y) {
    for (int i = 0; i < n; i++) {
        double s = diag[i] * x[i];
        if (i > 0) s += off[i - 1] * x[i - 1];
        if (i < n - 1) s += off[i] * x[i + 1];
        y[i] = s;
    }
}

int ds__modal_setup(ds_stepper *st, ds_error *e) {
    const int n = st->n_nodes, nf = st->nf;
    /* Rayleigh fit C = alpha M + beta K (full system), then checked on every entry */
    double s11 = 0, s12 = 0, s22 = 0, t1 = 0, t2 = 0, cmax = 0, mmax = 0;
    for (int i = 0; i < n; i++) {
        double kd = (i < n - 1 ? st->kel[i] : 0.0) + (i > 0 ? st->kel[i - 1] : 0.0);
        double wm = 1.0, a1 = st->md[i] * wm, a2 = kd * wm;
        s11 += a1 * a1; s12 += a1 * a2; s22 += a2 * a2; t1 += a1 * st->cd[i]; t2 += a2 * st->cd[i];
        if (fabs(st->cd[i]) > cmax) cmax = fabs(st->cd[i]);
        if (fabs(st->md[i]) > mmax) mmax = fabs(st->md[i]);
        if (i < n - 1) {
            a1 = st->mo[i]; a2 = -st->kel[i];
            s11 += a1 * a1; s12 += a1 * a2; s22 += a2 * a2; t1 += a1 * st->co[i]; t2 += a2 * st->co[i];
        }
    }
    /* scale-aware 2x2 solve (M and K entries differ by many orders of magnitude) */
    double det = s11 * s22 - s12 * s12;
    double alpha = 0.0, beta = 0.0;
    if (cmax > 0.0) {
        if (!(fabs(det) > 1e-14 * s11 * s22)) return fail(e, "c_diag", cmax, "the modal form needs Rayleigh damping C = alpha M + beta K");
        alpha = (t1 * s22 - t2 * s12) / det;
        beta = (s11 * t2 - s12 * t1) / det;
    }
    for (int i = 0; i < n; i++) {
        double kd = (i < n - 1 ? st->kel[i] : 0.0) + (i > 0 ? st->kel[i - 1] : 0.0);
        double r = st->cd[i] - (alpha * st->md[i] + beta * kd);
        double r2 = i < n - 1 ? st->co[i] - (alpha * st->mo[i] - beta * st->kel[i]) : 0.0;
        if (fabs(r) > 1e-9 * cmax || fabs(r2) > 1e-9 * cmax)
            return fail(e, "c_diag", st->cd[i], "the modal form needs Rayleigh damping C = alpha M + beta K "
                        "(mass- and stiffness-proportional); this chain's damping is not");
    }
    st->alpha = alpha;
    st->beta = beta;
    size_t nn = (size_t)nf * nf;
    double *blk = (double *)malloc((nn + 5 * (size_t)nf + 6 * (size_t)nf) * sizeof(double));
    if (!blk) return fail(e, "n_nodes", (double)n, "out of memory for the modal basis");
    st->phi = blk;
    st->lam = blk + nn; st->inv_s = st->lam + nf; st->gb = st->inv_s + nf; st->eb = st->gb + nf;
    st->bb = st->eb + nf;
    double *kd = st->bb + nf, *ko = kd + nf, *md = ko + nf, *mo = md + nf, *x = mo + nf;
    st->pm = x + nf;
    double *mx = st->y;
    for (int i = 0; i < nf; i++) {
        int j = i + 1;
        kd[i] = (j < n - 1 ? st->kel[j] : 0.0) + st->kel[j - 1];
        md[i] = st->md[j];
        if (i < nf - 1) { ko[i] = -st->kel[j]; mo[i] = st->mo[j]; }
    }
    double J = 0.0;
    for (int i = 0; i < n; i++) J += st->md[i] + (i < n - 1 ? 2.0 * st->mo[i] : 0.0);
    st->J_total = J;
    /* eigenvalues by bisection on the Sturm count, eigenvectors by inverse iteration */
    double hi = 1.0;
    while (sturm_count(nf, kd, ko, md, mo, hi) < nf) hi *= 2.0;
    double *tdiag = (double *)malloc(2 * (size_t)nf * sizeof(double) + 4 * (size_t)nf * sizeof(double));
    if (!tdiag) return fail(e, "n_nodes", (double)n, "out of memory for the modal basis");
    double *toff = tdiag + nf, *gw = toff + nf;
    double lo_prev = 0.0, grp[DS_NB], grp_lo[DS_NB];
    for (int k = 0; k < nf; k++) {
        if (k % DS_NB == 0) {
            bisect_group(nf, kd, ko, md, mo, k, lo_prev, hi, grp, grp_lo);
            lo_prev = grp_lo[DS_NB - 1 < nf - 1 - k ? DS_NB - 1 : nf - 1 - k];
        }
        double lamk = grp[k % DS_NB];
        for (int i = 0; i < nf; i++) {
            tdiag[i] = kd[i] - lamk * md[i];
            if (i < nf - 1) toff[i] = ko[i] - lamk * mo[i];
            x[i] = 1.0 + 0.1 * sin(1.0 + 7.3 * i + 0.37 * k);
        }
        for (int it = 0; it < 3; it++) {
            tri_mul(nf, md, mo, x, mx);
            for (int i = 0; i < nf; i++) x[i] = mx[i];
            tri_gepp(nf, tdiag, toff, x, gw);
            /* M-normalise */
            tri_mul(nf, md, mo, x, mx);
            double nm = 0.0;
            for (int i = 0; i < nf; i++) nm += x[i] * mx[i];
            nm = 1.0 / sqrt(nm);
            for (int i = 0; i < nf; i++) x[i] *= nm;
        }
        /* sign: positive at the bit; Rayleigh quotient from element twists (accurate for the low modes) */
        double sg = x[nf - 1] < 0.0 ? -1.0 : 1.0;
        double xk = st->kel[0] * x[0] * x[0], xm = 0.0;
        for (int i = 0; i < nf - 1; i++) xk += st->kel[i + 1] * (x[i + 1] - x[i]) * (x[i + 1] - x[i]);
        tri_mul(nf, md, mo, x, mx);
        for (int i = 0; i < nf; i++) xm += x[i] * mx[i];
        st->lam[k] = xk / xm;
        double b = 0.0, p = 0.0;   /* b = phi_k' m_r, m_r = (M_full 1)_free; p = phi_k' M_f 1 */
        for (int i = 0; i < nf; i++) {
            int j = i + 1;
            double xi = sg * x[i];
            st->phi[(size_t)i * nf + k] = xi;
            b += xi * (st->md[j] + st->mo[j - 1] + (j < n - 1 ? st->mo[j] : 0.0));
            p += xi * (md[i] + (i > 0 ? mo[i - 1] : 0.0) + (i < nf - 1 ? mo[i] : 0.0));
        }
        st->bb[k] = b;
        st->pm[k] = p;
        st->gb[k] = sg * x[nf - 1];
    }
    free(tdiag);
    for (int i = 0; i < nf; i++) st->y[i] = 0.0;
    const double th = st->theta, h = st->h;
    double sig = 0.0;
    for (int k = 0; k < nf; k++) {
        double s = 1.0 + th * h * (alpha + beta * st->lam[k]) + th * th * h * h * st->lam[k];
        st->inv_s[k] = 1.0 / s;
        st->eb[k] = th * h * st->gb[k] / s;
        sig += st->gb[k] * st->gb[k] / s;
    }
    st->sigma_max = h * sig;
    return DS_OK;
}

/* the energy of the relative motion in modal coordinates, 1/2 (w'w + q' diag(lam) q) */
static double modal_energy(const ds_stepper *st) {
    const double *q = U(st), *w = V(st), *lam = st->lam;
    double e = 0.0;
    for (int k = 0; k < st->nf; k++) e += w[k] * w[k] + lam[k] * q[k] * q[k];
    return 0.5 * e;
}

void ds__modal_kernel(ds_stepper *st, long n_steps, const double *omega_seq, long n_om, const double *wob_seq,
                      long n_wb) {
    /* per mode k: vt_k = (w_k - theta h (b_k a_top + lam_k q_k)) / s_k - (theta h g_k / s_k) T_b,
     * w_k <- vt_k / theta - (1-theta)/theta w_k,  q_k <- q_k + h vt_k.  The surface torque follows from
     * the row sums of the full system (1'K = 0, 1'C = alpha 1'M): T_s = T_b + (J dv0 + b'dw)/h
     * + alpha (J vt0 + b'vt), the same discrete identity as row 0 of the tridiagonal form, with
     * b'dw = (b'vt - b'w) / theta.
     * Damping work: the modal damping part h sum_k c_k vt_k^2 is not summed per step.  Per mode the step
     * satisfies exactly  dE_k = -h (c_k vt_k^2 + vt_k (b_k a_top + g_k T_b)) - (theta - 1/2)(dw_k^2 + h^2 lam_k vt_k^2)
     * (E_k = (w_k^2 + lam_k q_k^2) / 2), so over a call  h sum c_k vt_k^2 = -(E_end - E_start)
     * - sum over the steps of h (a_top b'vt + T_b g'vt) + the modal numerical dissipation: two O(n) energy sums
     * per call instead of one per step (tests compare it with the tridiagonal form's element-wise booking).
     * Sums are split into two accumulators (even/odd modes) so that they pipeline / vectorise. */
    const int nf = st->nf, has_bit = st->has_bit;
    const double h = st->h, theta = st->theta, cth = (1.0 - theta) / theta, inv_th = 1.0 / theta;
    const double th_h = theta * h, cnum = theta - 0.5, alpha = st->alpha, J = st->J_total;
    const double *restrict lam = st->lam, *restrict inv_s = st->inv_s, *restrict gb = st->gb,
                 *restrict eb = st->eb, *restrict bb = st->bb, *fr = st->fr;
    const double sig = st->sigma_max, geb = theta * sig;   /* sum_k gb_k eb_k */
    const int hf = theta != 0.5;
    const int n2 = nf & ~1;
    double *restrict q = U(st), *restrict w = V(st), *sc = SC(st), *restrict y = st->y;
    const double e_start = modal_energy(st);
    for (long step = 0; step < n_steps; step++) {
        if (((long)sc[DS_I_N] & (DS_FLUSH_EVERY - 1)) == 0) ds__flush_tiny(st);
        double om_b = omega_seq[step < n_om ? step : n_om - 1];
        double wob = wob_seq[step < n_wb ? step : n_wb - 1];
        double om_a = sc[DS_I_OMEGA0], th_a = sc[DS_I_THETA0];
        double vb0 = (1.0 - theta) * om_a + theta * om_b;
        double dv0 = om_b - om_a;
        double c_top = th_h * (dv0 / h + alpha * vb0);
        /* pass 1: free response (no bit torque); g'vt, g'w (the predicted bit speed) and b'w */
        double gv0 = 0.0, gv1 = 0.0, gw0 = 0.0, gw1 = 0.0, bw0 = 0.0, bw1 = 0.0;
        int k;
#if DS_VEC
        {
            const v2d CT = {c_top, c_top}, THH = {th_h, th_h};
            v2d GV = {0.0, 0.0}, GW = {0.0, 0.0}, BW = {0.0, 0.0};
            for (k = 0; k < n2; k += 2) {
                v2d W = ld2(w + k), B = ld2(bb + k), G = ld2(gb + k);
                v2d V = (W - (B * CT + THH * ld2(lam + k) * ld2(q + k))) * ld2(inv_s + k);
                st2(y + k, V);
                GV += G * V;
                GW += G * W;
                BW += B * W;
            }
            gv0 = GV[0]; gv1 = GV[1]; gw0 = GW[0]; gw1 = GW[1]; bw0 = BW[0]; bw1 = BW[1];
        }
#else
        for (k = 0; k < n2; k += 2) {
            double v0 = (w[k] - (bb[k] * c_top + th_h * lam[k] * q[k])) * inv_s[k];
            double v1 = (w[k + 1] - (bb[k + 1] * c_top + th_h * lam[k + 1] * q[k + 1])) * inv_s[k + 1];
            y[k] = v0;
            y[k + 1] = v1;
            gv0 += gb[k] * v0;
            gv1 += gb[k + 1] * v1;
            gw0 += gb[k] * w[k];
            gw1 += gb[k + 1] * w[k + 1];
            bw0 += bb[k] * w[k];
            bw1 += bb[k + 1] * w[k + 1];
        }
#endif
        for (k = n2; k < nf; k++) {
            double v0 = (w[k] - (bb[k] * c_top + th_h * lam[k] * q[k])) * inv_s[k];
            y[k] = v0;
            gv0 += gb[k] * v0;
            gw0 += gb[k] * w[k];
            bw0 += bb[k] * w[k];
        }
        const double s_gv = gv0 + gv1, s_bw = bw0 + bw1;
        double tb = 0.0, mode = 0.0;
        if (has_bit) tb = ds__friction(om_b + (inv_th * s_gv - cth * (gw0 + gw1)), sig, wob, fr, &mode);
        if (hf) memcpy(st->scratch, w, (size_t)nf * sizeof(double));
        /* pass 2: apply the bit torque and update (y keeps the free response) */
        double sb0 = 0, sb1 = 0;
#if DS_VEC
        {
            const v2d TB = {tb, tb}, ITH = {inv_th, inv_th}, CTH = {cth, cth}, H = {h, h};
            v2d SB = {0.0, 0.0};
            for (k = 0; k < n2; k += 2) {
                v2d V = ld2(y + k) - ld2(eb + k) * TB;
                SB += ld2(bb + k) * V;
                st2(w + k, ITH * V - CTH * ld2(w + k));
                st2(q + k, ld2(q + k) + H * V);
            }
            sb0 = SB[0]; sb1 = SB[1];
        }
#else
        for (k = 0; k < n2; k += 2) {
            double v0 = y[k] - eb[k] * tb, v1 = y[k + 1] - eb[k + 1] * tb;
            sb0 += bb[k] * v0;
            sb1 += bb[k + 1] * v1;
            w[k] = inv_th * v0 - cth * w[k];
            w[k + 1] = inv_th * v1 - cth * w[k + 1];
            q[k] += h * v0;
            q[k + 1] += h * v1;
        }
#endif
        for (k = n2; k < nf; k++) {
            double v0 = y[k] - eb[k] * tb;
            sb0 += bb[k] * v0;
            w[k] = inv_th * v0 - cth * w[k];
            q[k] += h * v0;
        }
        double s_b = sb0 + sb1, s_g = s_gv - geb * tb, s_bdw = inv_th * (s_b - s_bw);
        double qd = 2.0 * alpha * vb0 * s_b + alpha * J * vb0 * vb0 - (c_top / th_h) * s_b - tb * s_g;
        if (hf) {   /* numerical dissipation (theta - 1/2)(dv'M dv + h^2 vt'K vt) of the full system */
            double n_m = 0.0, n_k = 0.0;
            const double *w_old = st->scratch;
            for (k = 0; k < nf; k++) {
                double dw = w[k] - w_old[k], v0 = y[k] - eb[k] * tb;
                n_m += dw * dw;
                n_k += lam[k] * v0 * v0;
            }
            sc[DS_I_DNUM] += cnum * (n_m + 2.0 * dv0 * s_bdw + J * dv0 * dv0 + h * h * n_k);
            qd -= cnum * (n_m + h * h * n_k) / h;   /* the modal part, which dE_k carries */
        }
        double tsurf = tb + (J * dv0 + s_bdw) / h + alpha * (J * vb0 + s_b);
        sc[DS_I_WIN] += h * vb0 * tsurf;
        sc[DS_I_THETA0] = th_a + h * vb0;
        sc[DS_I_OMEGA0] = om_b;
        sc[DS_I_TSURF] = tsurf;
        sc[DS_I_DDAMP] += h * qd;
        if (has_bit) sc[DS_I_DFRIC] += h * (vb0 + s_g) * tb;
        sc[DS_I_TBIT] = tb;
        sc[DS_I_MODE] = mode;
        sc[DS_I_WOB] = wob;
        sc[DS_I_N] += 1.0;
    }
    sc[DS_I_DDAMP] -= modal_energy(st) - e_start;   /* h sum_k c_k vt_k^2 over the call (see above) */
}
