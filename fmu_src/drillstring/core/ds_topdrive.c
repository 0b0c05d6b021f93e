/* ds_topdrive: the top drive: the total inertia and its step law (the controller of ds_controller.h with torque
 * limit, anti-windup, drive lag and its filters, solved with the bit's law).  See dscore.h. */
#include "ds_internal.h"

double ds_topdrive_total_inertia(const ds_topdrive *td) {
    return td->inertia + pow(td->gear_ratio, 2.0) * td->motor_inertia;
}

/* ds_topdrive_check, ds_topdrive_gains: ds_controller.c */

void ds__topdrive_step(const top_in *in, double p0, double pn, double c00, double cb0, double cbb, top_out *o) {
    const double *td = in->td, *sc = in->sc, *fr = in->fr;
    const double h = in->h, wob = in->wob, om_set = in->om_set;
    const int has_bit = in->has_bit;
    double kp = td[0], ki = td[1], tmax = td[2], tau = td[3], z = td[5];
    const double *ks = in->ks;
    double wm0 = in->v0, wm_a = 0.0, wm_b = 1.0, fb0 = 0.0, fb1 = 0.0, xhp = 0.0, ybp = 0.0;
    if (ks) {   /* measured speed wm1 = wm_a + wm_b w1; torque feedback fb = Z BP tau_meas at both ends */
        wm0 = ks[DS_IK_WMEAS];
        ds__lag_affine(td[6], h, wm0, in->v0, &wm_a, &wm_b);
        xhp = ks[DS_IK_XHP];
        ybp = ks[DS_IK_YBP];
        if (z > 0.0) ds__bandpass_step(td, h, in->tau_meas, &xhp, &ybp);
        fb0 = z * ks[DS_IK_YBP];
        fb1 = z * ybp;
    }
    double e0 = om_set - wm0 - fb0;
    double r1 = om_set - wm_a - fb1;   /* e1 = r1 - wm_b w1 */
    double tm0 = sc[DS_I_TM];
    double a_l, b_l;
    double tb = 0.0, mode = 0.0, tm_avg = 0.0, sat = 0.0;
    double x_i_new = sc[DS_I_XI], tsat_new = sc[DS_I_TSAT];
    if (tau > 0.0) {
        a_l = (tm0 * (tau / h - 0.5) + 0.5 * sc[DS_I_TSAT]) / (tau / h + 0.5);
        b_l = 0.5 / (tau / h + 0.5);
    } else {
        a_l = 0.0;
        b_l = 1.0;
    }
    double a_c = kp * r1 + ki * (sc[DS_I_XI] + 0.5 * h * e0 + 0.5 * h * r1);
    double b_c = (kp + 0.5 * h * ki) * wm_b;
    double w1 = 0.0;
    for (int attempt = 0; attempt < 2; attempt++) {
        double P, Q;
        if (attempt == 0) {
            P = 0.5 * tm0 + 0.5 * (a_l + b_l * a_c);
            Q = -0.5 * b_l * b_c;
        } else {
            P = 0.5 * tm0 + 0.5 * (a_l + b_l * tsat_new);
            Q = 0.0;
        }
        double den = 1.0 - c00 * Q;
        tb = 0.0;
        mode = 0.0;
        if (has_bit) {
            double v_pred = pn + cb0 * P + cb0 * Q * (p0 + c00 * P) / den;
            double sigma = cbb + cb0 * Q * cb0 / den;
            tb = ds__friction(v_pred, sigma, wob, fr, &mode);
        }
        w1 = (p0 + c00 * P - cb0 * tb) / den;
        tm_avg = P + Q * w1;
        if (attempt == 0) {
            double tc = a_c - b_c * w1;
            if (fabs(tc) <= tmax) {
                tsat_new = tc;
                x_i_new = sc[DS_I_XI] + 0.5 * h * (e0 + r1 - wm_b * w1);
                break;
            }
            tsat_new = tc > 0.0 ? tmax : -tmax;
            sat = 1.0;
            x_i_new = sc[DS_I_XI];   /* clamping anti-windup */
        }
    }
    o->tb = tb; o->mode = mode; o->tm_avg = tm_avg; o->w1 = w1; o->sat = sat; o->x_i_new = x_i_new;
    o->tm_new = a_l + b_l * tsat_new; o->tsat_new = tsat_new; o->err_new = r1 - wm_b * w1;
    o->ks_new[DS_IK_WMEAS] = wm_a + wm_b * w1; o->ks_new[DS_IK_XHP] = xhp; o->ks_new[DS_IK_YBP] = ybp;
}

/* the top drive's law for the contact solve (ds__top): the torques of one face's responses */
void ds__top_law(const void *ctx, double p0, double pn, double c00, double cb0, double cbb, double *tm_avg,
                 double *tb, double *mode) {
    top_out o;
    ds__topdrive_step((const top_in *)ctx, p0, pn, c00, cb0, cbb, &o);
    *tm_avg = o.tm_avg;
    *tb = o.tb;
    *mode = o.mode;
}
