/* ds_controller: the top drive's controller -- parameter check, gains per controller, the filters' step and the
 * impedance C(i omega) (ds_controller.h).  The stepper's coupling of the controller with the string lives in
 * ds_topdrive.c (ds__topdrive_step). */
#include "ds_internal.h"   /* fail, check_positive, check_nonneg, DS_PI */

/* the torque feedback Z in use: 1/zeta for z_torque, 0 otherwise, unless given */
static double feedback(const ds_topdrive *td) {
    if (td->torque_feedback_given) return td->torque_feedback;
    return td->soft == DS_TD_Z_TORQUE ? 1.0 / td->pipe_impedance : 0.0;
}

int ds_topdrive_check(const ds_topdrive *td, ds_error *e) {
    if (check_positive(e, "inertia", td->inertia)) return DS_ERR;
    if (check_nonneg(e, "motor_inertia", td->motor_inertia)) return DS_ERR;
    if (check_positive(e, "gear_ratio", td->gear_ratio)) return DS_ERR;
    if (td->soft < DS_TD_STIFF || td->soft > DS_TD_Z_TORQUE)
        return ds__fail(e, "controller", (double)td->soft,
                        "must be 0 (stiff), 1 (soft_speed), 2 (soft_torque) or 3 (z_torque)");
    if (td->kp_given && check_nonneg(e, "kp", td->kp)) return DS_ERR;
    if (td->ki_given && check_nonneg(e, "ki", td->ki)) return DS_ERR;
    if (check_positive(e, "torque_limit", td->torque_limit)) return DS_ERR;
    if (check_nonneg(e, "lag", td->lag)) return DS_ERR;
    if (check_positive(e, "pipe_impedance", td->pipe_impedance)) return DS_ERR;
    if (check_positive(e, "stick_slip_frequency", td->stick_slip_frequency)) return DS_ERR;
    if (check_positive(e, "stiff_bandwidth", td->stiff_bandwidth)) return DS_ERR;
    if (check_nonneg(e, "bearing_damping", td->bearing_damping)) return DS_ERR;
    if (check_nonneg(e, "encoder_lag", td->encoder_lag)) return DS_ERR;
    if (td->torque_feedback_given && check_nonneg(e, "torque_feedback", td->torque_feedback)) return DS_ERR;
    if (feedback(td) > 0.0) {   /* the band-pass is on */
        if (check_positive(e, "highpass_time", td->highpass_time)) return DS_ERR;
        if (check_positive(e, "lowpass_time", td->lowpass_time)) return DS_ERR;
    }
    return DS_OK;
}

int ds_topdrive_gains(const ds_topdrive *td, double *kp, double *ki, ds_error *e) {
    if (ds_topdrive_check(td, e)) return DS_ERR;
    double J = ds_topdrive_total_inertia(td), zeta = td->pipe_impedance;
    double ws = 2.0 * DS_PI * td->stick_slip_frequency;
    double p, i;
    switch (td->soft) {
    case DS_TD_SOFT_SPEED: p = zeta; i = ws * ws * J; break;
    case DS_TD_SOFT_TORQUE: p = 4.0 * zeta; i = ws * ws * J; break;
    case DS_TD_Z_TORQUE: p = 100.0 * zeta; i = 5.0 * J; break;
    default:
        p = J * td->stiff_bandwidth;
        i = p * td->stiff_bandwidth / 5.0;
    }
    if (td->kp_given) p = td->kp;
    if (td->ki_given) i = td->ki;
    *kp = p;
    *ki = i;
    return DS_OK;
}

int ds_topdrive_controller(const ds_topdrive *td, ds_controller *out, ds_error *e) {
    ds_controller c;
    if (ds_topdrive_gains(td, &c.kp, &c.ki, e)) return DS_ERR;
    c.z = feedback(td);
    c.t_vfd = td->lag;
    c.t_enc = td->encoder_lag;
    c.t_hp = c.z > 0.0 ? td->highpass_time : 0.0;
    c.t_lp = c.z > 0.0 ? td->lowpass_time : 0.0;
    *out = c;
    return DS_OK;
}

void ds__controller_block(const ds_controller *c, const ds_topdrive *td, double *b) {
    b[0] = c->kp; b[1] = c->ki; b[2] = td->torque_limit; b[3] = c->t_vfd; b[4] = ds_topdrive_total_inertia(td);
    b[5] = c->z; b[6] = c->t_enc; b[7] = c->t_hp; b[8] = c->t_lp;
}

int ds__controller_has_state(const double *b) { return b[5] > 0.0 || b[6] > 0.0; }

void ds__lag_affine(double tau, double h, double y0, double u0, double *a, double *b) {
    if (tau > 0.0) {
        *a = (y0 * (tau / h - 0.5) + 0.5 * u0) / (tau / h + 0.5);
        *b = 0.5 / (tau / h + 0.5);
    } else {
        *a = 0.0;
        *b = 1.0;
    }
}

void ds__bandpass_step(const double *b, double h, double u, double *x_hp, double *y) {
    double t_hp = b[7], t_lp = b[8];
    double x0 = *x_hp, x1 = (x0 * (t_hp / h - 0.5) + u) / (t_hp / h + 0.5);
    double hp_mean = u - 0.5 * (x0 + x1);
    *x_hp = x1;
    *y = (*y * (t_lp / h - 0.5) + hp_mean) / (t_lp / h + 0.5);
}

/* ---- C(i omega) in complex arithmetic of its own (C99's complex.h is optional for some compilers) */
typedef struct { double re, im; } cx;
static cx cmul(cx a, cx b) { cx r = {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re}; return r; }
static cx cdiv(cx a, cx b) {
    double d = b.re * b.re + b.im * b.im;
    cx r = {(a.re * b.re + a.im * b.im) / d, (a.im * b.re - a.re * b.im) / d};
    return r;
}
static cx cadd(cx a, cx b) { cx r = {a.re + b.re, a.im + b.im}; return r; }
static cx lag(double tau, double w) { cx one = {1.0, 0.0}, d = {1.0, tau * w}; return cdiv(one, d); }

int ds_topdrive_impedance(const ds_topdrive *td, double omega, double *re, double *im, ds_error *e) {
    ds_controller c;
    if (ds_topdrive_controller(td, &c, e)) return DS_ERR;
    if (!isfin(omega) || omega <= 0.0) return ds__fail(e, "omega", omega, "must be > 0 (finite)");
    cx s = {0.0, omega}, one = {1.0, 0.0};
    cx k = {c.kp, -c.ki / omega};                                   /* kp + ki / s */
    cx vk = cmul(lag(c.t_vfd, omega), k);
    cx num = {td->bearing_damping, ds_topdrive_total_inertia(td) * omega};
    num = cadd(num, cmul(vk, lag(c.t_enc, omega)));
    cx den = one;
    if (c.z > 0.0) {
        cx hp = cdiv(s, cadd(s, (cx){1.0 / c.t_hp, 0.0}));
        cx bp = cmul(hp, lag(c.t_lp, omega));
        cx zvk = {c.z * vk.re, c.z * vk.im};
        den = cadd(one, cmul(zvk, bp));
    }
    cx C = cdiv(num, den);
    *re = C.re;
    *im = C.im;
    return DS_OK;
}
