/* ds_topdrive: the top drive: its parameter check, the PI gains, the total inertia, and its step law
 * (the PI speed controller with torque limit, anti-windup and lag, solved with the bit's law).  See dscore.h. */
#include "ds_internal.h"

int ds_topdrive_check(const ds_topdrive *td, ds_error *e) {
    if (check_positive(e, "inertia", td->inertia)) return DS_ERR;
    if (check_nonneg(e, "motor_inertia", td->motor_inertia)) return DS_ERR;
    if (check_positive(e, "gear_ratio", td->gear_ratio)) return DS_ERR;
    if (td->soft != 0 && td->soft != 1) return fail(e, "mode", (double)td->soft, "must be 0 (stiff) or 1 (soft)");
    if (td->kp_given && check_nonneg(e, "kp", td->kp)) return DS_ERR;
    if (td->ki_given && check_nonneg(e, "ki", td->ki)) return DS_ERR;
    if (check_positive(e, "torque_limit", td->torque_limit)) return DS_ERR;
    if (check_nonneg(e, "lag", td->lag)) return DS_ERR;
    if (check_positive(e, "pipe_impedance", td->pipe_impedance)) return DS_ERR;
    if (check_positive(e, "stick_slip_frequency", td->stick_slip_frequency)) return DS_ERR;
    if (check_positive(e, "stiff_bandwidth", td->stiff_bandwidth)) return DS_ERR;
    if (check_nonneg(e, "bearing_damping", td->bearing_damping)) return DS_ERR;
    return DS_OK;
}

double ds_topdrive_total_inertia(const ds_topdrive *td) {
    return td->inertia + pow(td->gear_ratio, 2.0) * td->motor_inertia;
}

int ds_topdrive_gains(const ds_topdrive *td, double *kp, double *ki, ds_error *e) {
    if (ds_topdrive_check(td, e)) return DS_ERR;
    double J = ds_topdrive_total_inertia(td);
    double p, i;
    if (td->soft) {
        double ws = 2.0 * DS_PI * td->stick_slip_frequency;
        p = td->pipe_impedance;
        i = ws * ws * J;
    } else {
        p = J * td->stiff_bandwidth;
        i = p * td->stiff_bandwidth / 5.0;
    }
    if (td->kp_given) p = td->kp;
    if (td->ki_given) i = td->ki;
    *kp = p;
    *ki = i;
    return DS_OK;
}

void ds__topdrive_step(const top_in *in, double p0, double pn, double c00, double cb0, double cbb, top_out *o) {
    const double *td = in->td, *sc = in->sc, *fr = in->fr;
    const double h = in->h, wob = in->wob, om_set = in->om_set;
    const int has_bit = in->has_bit;
    double kp = td[0], ki = td[1], tmax = td[2], tau = td[3];
    double e0 = om_set - in->v0;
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
    double a_c = kp * om_set + ki * (sc[DS_I_XI] + 0.5 * h * e0 + 0.5 * h * om_set);
    double b_c = kp + 0.5 * h * ki;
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
                x_i_new = sc[DS_I_XI] + 0.5 * h * (e0 + om_set - w1);
                break;
            }
            tsat_new = tc > 0.0 ? tmax : -tmax;
            sat = 1.0;
            x_i_new = sc[DS_I_XI];   /* clamping anti-windup */
        }
    }
    o->tb = tb; o->mode = mode; o->tm_avg = tm_avg; o->w1 = w1; o->sat = sat; o->x_i_new = x_i_new;
    o->tm_new = a_l + b_l * tsat_new; o->tsat_new = tsat_new; o->err_new = om_set - w1;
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
