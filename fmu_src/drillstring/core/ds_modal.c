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
    double *blk = (double *)malloc((nn + 7 * (size_t)nf + 8 * (size_t)nf) * sizeof(double));
    if (!blk) return fail(e, "n_nodes", (double)n, "out of memory for the modal basis");
    st->phi = blk;
    st->lam = blk + nn; st->inv_s = st->lam + nf; st->gb = st->inv_s + nf; st->eb = st->gb + nf;
    st->bb = st->eb + nf; st->r1 = st->bb + nf; st->cm = st->r1 + nf;
    double *kd = st->cm + nf, *ko = kd + nf, *md = ko + nf, *mo = md + nf, *x = mo + nf;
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
    double lo_prev = 0.0;
    for (int k = 0; k < nf; k++) {
        double lo = lo_prev, up = hi;
        for (int it = 0; it < 200 && up - lo > 4e-16 * up; it++) {
            double mid = 0.5 * (lo + up);
            if (sturm_count(nf, kd, ko, md, mo, mid) > k) up = mid; else lo = mid;
        }
        double lamk = 0.5 * (lo + up);
        lo_prev = lo;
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
        double *ph = st->phi + (size_t)k * nf;
        for (int i = 0; i < nf; i++) ph[i] = sg * x[i];
    }
    free(tdiag);
    for (int i = 0; i < nf; i++) st->y[i] = 0.0;
    /* m_r = (M_full 1)_free: row sums of the full mass matrix on the free rows */
    const double th = st->theta, h = st->h;
    double sig = 0.0;
    for (int k = 0; k < nf; k++) {
        const double *ph = st->phi + (size_t)k * nf;
        double b = 0.0;
        for (int i = 0; i < nf; i++) {
            int j = i + 1;
            double mr = st->md[j] + st->mo[j - 1] + (j < n - 1 ? st->mo[j] : 0.0);
            b += ph[i] * mr;
        }
        double ck = alpha + beta * st->lam[k];
        double s = 1.0 + th * h * ck + th * th * h * h * st->lam[k];
        st->cm[k] = ck;
        st->inv_s[k] = 1.0 / s;
        st->gb[k] = ph[nf - 1];
        st->eb[k] = th * h * ph[nf - 1] / s;
        st->bb[k] = b;
        st->r1[k] = ph[0];
        double p = 0.0;
        for (int i = 0; i < nf; i++) p += ph[i] * (md[i] + (i > 0 ? mo[i - 1] : 0.0) + (i < nf - 1 ? mo[i] : 0.0));
        st->pm[k] = p;
        sig += ph[nf - 1] * ph[nf - 1] / s;
    }
    st->sigma_max = h * sig;
    return DS_OK;
}

void ds__modal_kernel(ds_stepper *st, long n_steps, const double *omega_seq, long n_om, const double *wob_seq,
                      long n_wb) {
    /* per mode k: vt_k = (w_k - theta h (b_k a_top + lam_k q_k)) / s_k - (theta h g_k / s_k) T_b,
     * w_k <- vt_k / theta - (1-theta)/theta w_k,  q_k <- q_k + h vt_k.  The surface torque follows from
     * the row sums of the full system (1'K = 0, 1'C = alpha 1'M): T_s = T_b + (J dv0 + b'dw)/h
     * + alpha (J vt0 + b'vt), the same discrete identity as row 0 of the tridiagonal form.
     * Sums are split into two accumulators (even/odd modes) so that they pipeline / vectorise. */
    const int nf = st->nf, has_bit = st->has_bit;
    const double h = st->h, theta = st->theta, cth = (1.0 - theta) / theta, inv_th = 1.0 / theta;
    const double th_h = theta * h, cnum = theta - 0.5, alpha = st->alpha, J = st->J_total;
    const double *restrict lam = st->lam, *restrict inv_s = st->inv_s, *restrict gb = st->gb,
                 *restrict eb = st->eb, *restrict bb = st->bb, *restrict cm = st->cm, *fr = st->fr;
    const double sig = st->sigma_max;
    const int hf = theta != 0.5;
    const int n2 = nf & ~1;
    double *restrict q = U(st), *restrict w = V(st), *sc = SC(st), *restrict y = st->y;
    for (long step = 0; step < n_steps; step++) {
        if (((long)sc[DS_I_N] & (DS_FLUSH_EVERY - 1)) == 0) ds__flush_tiny(st);
        double om_b = omega_seq[step < n_om ? step : n_om - 1];
        double wob = wob_seq[step < n_wb ? step : n_wb - 1];
        double om_a = sc[DS_I_OMEGA0], th_a = sc[DS_I_THETA0];
        double vb0 = (1.0 - theta) * om_a + theta * om_b;
        double dv0 = om_b - om_a;
        double c_top = th_h * (dv0 / h + alpha * vb0);
        /* pass 1: free response (no bit torque) and the predicted bit speed */
        double vp0 = 0.0, vp1 = 0.0;
        int k;
#if DS_VEC
        {
            const v2d CT = {c_top, c_top}, THH = {th_h, th_h}, ITH = {inv_th, inv_th}, CTH = {cth, cth};
            v2d VP = {0.0, 0.0};
            for (k = 0; k < n2; k += 2) {
                v2d W = ld2(w + k), V = (W - (ld2(bb + k) * CT + THH * ld2(lam + k) * ld2(q + k))) * ld2(inv_s + k);
                st2(y + k, V);
                VP += ld2(gb + k) * (ITH * V - CTH * W);
            }
            vp0 = VP[0];
            vp1 = VP[1];
        }
#else
        for (k = 0; k < n2; k += 2) {
            double v0 = (w[k] - (bb[k] * c_top + th_h * lam[k] * q[k])) * inv_s[k];
            double v1 = (w[k + 1] - (bb[k + 1] * c_top + th_h * lam[k + 1] * q[k + 1])) * inv_s[k + 1];
            y[k] = v0;
            y[k + 1] = v1;
            vp0 += gb[k] * (inv_th * v0 - cth * w[k]);
            vp1 += gb[k + 1] * (inv_th * v1 - cth * w[k + 1]);
        }
#endif
        for (k = n2; k < nf; k++) {
            double v0 = (w[k] - (bb[k] * c_top + th_h * lam[k] * q[k])) * inv_s[k];
            y[k] = v0;
            vp0 += gb[k] * (inv_th * v0 - cth * w[k]);
        }
        double tb = 0.0, mode = 0.0;
        if (has_bit) tb = ds__friction(om_b + (vp0 + vp1), sig, wob, fr, &mode);
        if (hf) memcpy(st->scratch, w, (size_t)nf * sizeof(double));
        /* pass 2: apply the bit torque and update */
        double sc0 = 0, sc1 = 0, sb0 = 0, sb1 = 0, sg0 = 0, sg1 = 0, sd0 = 0, sd1 = 0;
#if DS_VEC
        {
            const v2d TB = {tb, tb}, ITH = {inv_th, inv_th}, CTH = {cth, cth}, H = {h, h};
            v2d SC = {0.0, 0.0}, SB = {0.0, 0.0}, SG = {0.0, 0.0}, SD = {0.0, 0.0};
            for (k = 0; k < n2; k += 2) {
                v2d V = ld2(y + k) - ld2(eb + k) * TB;
                v2d W = ld2(w + k), W0 = ITH * V - CTH * W, B = ld2(bb + k);
                SD += B * (W0 - W);
                SC += ld2(cm + k) * V * V;
                SB += B * V;
                SG += ld2(gb + k) * V;
                st2(y + k, V);
                st2(w + k, W0);
                st2(q + k, ld2(q + k) + H * V);
            }
            sc0 = SC[0]; sc1 = SC[1]; sb0 = SB[0]; sb1 = SB[1]; sg0 = SG[0]; sg1 = SG[1]; sd0 = SD[0]; sd1 = SD[1];
        }
#else
        for (k = 0; k < n2; k += 2) {
            double v0 = y[k] - eb[k] * tb, v1 = y[k + 1] - eb[k + 1] * tb;
            double w0 = inv_th * v0 - cth * w[k], w1 = inv_th * v1 - cth * w[k + 1];
            sd0 += bb[k] * (w0 - w[k]);
            sd1 += bb[k + 1] * (w1 - w[k + 1]);
            sc0 += cm[k] * v0 * v0;
            sc1 += cm[k + 1] * v1 * v1;
            sb0 += bb[k] * v0;
            sb1 += bb[k + 1] * v1;
            sg0 += gb[k] * v0;
            sg1 += gb[k + 1] * v1;
            y[k] = v0;
            y[k + 1] = v1;
            w[k] = w0;
            w[k + 1] = w1;
            q[k] += h * v0;
            q[k + 1] += h * v1;
        }
#endif
        for (k = n2; k < nf; k++) {
            double v0 = y[k] - eb[k] * tb;
            double w0 = inv_th * v0 - cth * w[k];
            sd0 += bb[k] * (w0 - w[k]);
            sc0 += cm[k] * v0 * v0;
            sb0 += bb[k] * v0;
            sg0 += gb[k] * v0;
            y[k] = v0;
            w[k] = w0;
            q[k] += h * v0;
        }
        double s_bdw = sd0 + sd1, s_c = sc0 + sc1, s_b = sb0 + sb1, s_g = sg0 + sg1;
        if (hf) {   /* numerical dissipation (theta - 1/2)(dv'M dv + h^2 vt'K vt) of the full system */
            double n_m = 0.0, n_k = 0.0;
            const double *w_old = st->scratch;
            for (k = 0; k < nf; k++) {
                double dw = w[k] - w_old[k];
                n_m += dw * dw;
                n_k += lam[k] * y[k] * y[k];
            }
            sc[DS_I_DNUM] += cnum * (n_m + 2.0 * dv0 * s_bdw + J * dv0 * dv0 + h * h * n_k);
        }
        double tsurf = tb + (J * dv0 + s_bdw) / h + alpha * (J * vb0 + s_b);
        double qd = s_c + 2.0 * alpha * vb0 * s_b + alpha * J * vb0 * vb0;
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
}
