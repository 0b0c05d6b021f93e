/* ds_internal: private to the core's C files (not installed with the API): the stepper's struct, the state
 * accessors, the small checks every file uses, and the helpers that cross files (ds__ prefix).  No global state. */
#ifndef DS_INTERNAL_H
#define DS_INTERNAL_H

#include "dscore.h"
#include "ds_well.h"
#include "ds_controller.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DS_PI 3.141592653589793

/* ---- errors (dscore.c) */
static inline int fail(ds_error *e, const char *variable, double value, const char *message) {
    return ds__fail(e, variable, value, message);
}

static inline int isfin(double x) { return x - x == 0.0; }

static inline int check_finite(ds_error *e, const char *name, double x) {
    return isfin(x) ? DS_OK : fail(e, name, x, "must be finite");
}
static inline int check_positive(ds_error *e, const char *name, double x) {
    if (!isfin(x)) return fail(e, name, x, "must be finite");
    return x > 0.0 ? DS_OK : fail(e, name, x, "must be > 0");
}
static inline int check_nonneg(ds_error *e, const char *name, double x) {
    if (!isfin(x)) return fail(e, name, x, "must be finite");
    return x >= 0.0 ? DS_OK : fail(e, name, x, "must be >= 0");
}

#define FNV_START 14695981039346656037ull
static inline uint64_t fnv1a(uint64_t h, const void *data, size_t n) { return ds__fnv1a(h, data, n); }

/* ---- the stepper (ds_stepper.c) */
struct ds_stepper {
    int n_nodes, nf, motor, has_bit, off;
    double h, t0;
    double fr[4];          /* mu_s, mu_c, gamma per rad/s, R_b */
    double td[DS_TD_N];    /* the controller block (ds_controller.h): kp, ki, torque_limit, lag, total inertia, ... */
    int ctrl;              /* 1: the controller's filters carry DS_N_CTRL state scalars (after the contact's) */
    double sigma_max, wob_checked;
    double theta;          /* 1/2: trapezoidal rule; > 1/2: theta-method with high-frequency dissipation */
    uint64_t fingerprint, fingerprint_plain;   /* plain: without the well */
    /* arrays (one block) */
    double *md, *mo, *cd, *co, *kel, *pos;   /* full system incl. top-drive inertia / bearing damping */
    double *sl, *sdinv, *g_top, *f_top, *y;  /* free rows */
    double *state;                           /* [u (nf), v (nf), sc (DS_N_SCALARS)] */
    double *scratch;                         /* state-size scratch for atomic checks (ds_state_set) */
    /* modal form (modal = 1): state [q, w, sc] = modal coordinates of the angles and speeds relative to
     * the top node; x_rel = Phi q, Phi' M Phi = I, Phi' K Phi = diag(lam) */
    int modal;
    double alpha, beta, J_total;
    double *phi;                             /* n_free x n_free, node-major: phi[i n_free + k] = mode k at free node i */
    double *lam, *inv_s, *gb, *eb, *bb, *pm; /* per mode: lambda, 1/s, phi_k[bit], theta h g/s, b = Phi' m_r,
                                              * pm = Phi' M_f 1 (reset: every node at rest) */
    ds_contact *ct;                          /* wall contact of a well (ds_stepper_set_well), or NULL */
};

#define U(st) ((st)->state)
#define V(st) ((st)->state + (st)->nf)
#define SC(st) ((st)->state + 2 * (st)->nf)

/* S = M + theta h C + theta^2 h^2 K on the free rows (theta = 1/2: M + h/2 C + h^2/4 K) */
void ds__iteration_matrix(const ds_stepper *st, double *Sd, double *So);

/* Subnormal numbers make arithmetic ~100x slower: a decaying state (e.g. the modal coordinates of a string
 * coming to rest) would reach them.  Every 256 steps (counted by the global step count, so the result does
 * not depend on how the steps are split into calls) state entries below 1e-200 in magnitude are set to 0;
 * any such value is ~1e-200 of every physical scale of the model. */
#define DS_FLUSH_EVERY 256
#define DS_FLUSH_BELOW 1e-200
void ds__flush_tiny(ds_stepper *st);

/* ---- the bit's friction (ds_friction.c) */
static inline double gamma_angular(const ds_friction *fr) {
    return fr->decay * (fr->friction_speed == DS_FRICTION_SLIP_RATE ? fr->bit_radius : 1.0);
}

/* set-valued bit friction for v_bit = v_pred - sigma T_b: returns T_b, writes the mode (a ds__bit_law) */
double ds__friction(double v_pred, double sigma, double wob, const double *fr, double *mode);

/* ---- the top drive's step (ds_topdrive.c) */
/* the top drive's step (motor mode): the PI speed controller (torque limit, clamping anti-windup, lag) on the
 * quill, coupled with the bit's law through the affine responses of the quill speed (p0 + c00 T_m - cb0 T_b) and
 * the bit speed (pn + cb0 T_m - cbb T_b) to the step-average motor torque T_m and the torque on bit T_b.
 * Controller filters (ds_controller.h; ks: their state, NULL when off): the band-pass of the measured torque
 * tau_meas (held over the step) is explicit; the encoder's speed is affine in the quill speed w1 (trapezoidal),
 * so the commanded torque stays affine in w1 within the step */
typedef struct {
    const double *td, *sc, *ks;
    double om_set, v0, h, wob, tau_meas;
    int has_bit;
    const double *fr;
} top_in;
typedef struct { double tb, mode, tm_avg, w1, sat, x_i_new, tm_new, tsat_new, err_new, ks_new[DS_N_CTRL]; } top_out;

void ds__topdrive_step(const top_in *in, double p0, double pn, double c00, double cb0, double cbb, top_out *o);
/* the top drive's law for the contact solve (ds__top): the torques of one face's responses */
void ds__top_law(const void *ctx, double p0, double pn, double c00, double cb0, double cbb, double *tm_avg,
                 double *tb, double *mode);

/* ---- the modal form (ds_modal.c) */
int ds__modal_setup(ds_stepper *st, ds_error *e);
void ds__modal_kernel(ds_stepper *st, long n_steps, const double *omega_seq, long n_om, const double *wob_seq,
                      long n_wb);

#endif
