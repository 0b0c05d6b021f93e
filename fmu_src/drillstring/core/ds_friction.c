/* ds_friction: the bit's set-valued friction law (stick, velocity-weakening slip) and its parameter check.
 * See dscore.h. */
#include "ds_internal.h"

int ds_friction_check(const ds_friction *fr, ds_error *e) {
    if (check_positive(e, "mu_static", fr->mu_static)) return DS_ERR;
    if (check_positive(e, "mu_kinetic", fr->mu_kinetic)) return DS_ERR;
    if (fr->mu_kinetic > fr->mu_static) return fail(e, "mu_kinetic", fr->mu_kinetic, "must not exceed mu_static");
    if (check_nonneg(e, "decay", fr->decay)) return DS_ERR;
    if (check_positive(e, "bit_radius", fr->bit_radius)) return DS_ERR;
    if (fr->friction_speed != DS_FRICTION_ANGULAR && fr->friction_speed != DS_FRICTION_SLIP_RATE)
        return fail(e, "friction_speed", (double)fr->friction_speed, "must be 0 (angular) or 1 (slip_rate)");
    return DS_OK;
}

double ds_friction_max_slope(const ds_friction *fr, double wob) {
    return (fr->mu_static - fr->mu_kinetic) * gamma_angular(fr) * fr->bit_radius * wob;
}

static double slip_speed(double a, double sigma, double rw, double mu_c, double dmu, double gam) {
    /* w > 0 solving w = a - sigma T_sl(w): g convex increasing, Newton from the upper bound */
    double w = a - sigma * rw * mu_c;
    for (int it = 0; it < 60; it++) {
        double ex = exp(-gam * w);
        double g = w - a + sigma * rw * (mu_c + dmu * ex);
        double dg = 1.0 - sigma * rw * dmu * gam * ex;
        double dw = g / dg;
        w -= dw;
        if (fabs(dw) <= 1e-15 * (1.0 + fabs(w))) break;
    }
    if (w < 0.0) w = 0.0;
    return w;
}

/* set-valued bit friction for v_bit = v_pred - sigma T_b: returns T_b, writes the mode */
double ds__friction(double v_pred, double sigma, double wob, const double *fr, double *mode) {
    double mu_s = fr[0], mu_c = fr[1], gam = fr[2];
    double rw = fr[3] * wob;
    double t0 = mu_s * rw;
    if (fabs(v_pred) <= sigma * t0) {
        *mode = 0.0;
        return v_pred / sigma;
    }
    if (v_pred > 0.0) {
        double w = slip_speed(v_pred, sigma, rw, mu_c, mu_s - mu_c, gam);
        *mode = 1.0;
        return rw * (mu_c + (mu_s - mu_c) * exp(-gam * w));
    }
    double w = slip_speed(-v_pred, sigma, rw, mu_c, mu_s - mu_c, gam);
    *mode = -1.0;
    return -rw * (mu_c + (mu_s - mu_c) * exp(-gam * w));
}
