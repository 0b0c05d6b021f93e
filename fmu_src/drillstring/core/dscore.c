/* dscore: the one C core of the drill-string model.  See dscore.h and README.md beside it.
 *
 * The stepper: the trapezoidal rule in velocity form (Moreau-Jean with theta = 1/2).  Over one step h,
 * with v_bar = (v_n + v_{n+1})/2 and u_{n+1} = u_n + h v_bar,
 *     M (v_{n+1} - v_n) = h (F_bar - C v_bar - K (u_n + u_{n+1})/2)
 * F_bar: step average of the boundary forces (set-valued bit friction, motor torque).  Per step one
 * LDL' tridiagonal sweep pair with S = M + h/2 C + h^2/4 K (factorised once) and a scalar friction
 * problem solved exactly from v_bit = v_pred - sigma T_b, sigma = h [S^-1]_NN.
 * C99, libm only, no global state, no allocation in ds_stepper_advance.
 */
#include "dscore.h"
#include "ds_well.h"
#include "ds_controller.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DS_PI 3.141592653589793
#define DS_MAGIC 0x31435344u /* "DSC1" little-endian */

/* ------------------------------------------------------------------------------------------ errors */
static int fail(ds_error *e, const char *variable, double value, const char *message) {
    if (e) {
        size_t n = strlen(variable);
        if (n > sizeof e->variable - 1) n = sizeof e->variable - 1;
        memcpy(e->variable, variable, n);
        e->variable[n] = '\0';
        e->value = value;
        n = strlen(message);
        if (n > sizeof e->message - 1) n = sizeof e->message - 1;
        memcpy(e->message, message, n);
        e->message[n] = '\0';
    }
    return DS_ERR;
}

static int isfin(double x) { return x - x == 0.0; }

static int check_finite(ds_error *e, const char *name, double x) {
    return isfin(x) ? DS_OK : fail(e, name, x, "must be finite");
}
static int check_positive(ds_error *e, const char *name, double x) {
    if (!isfin(x)) return fail(e, name, x, "must be finite");
    return x > 0.0 ? DS_OK : fail(e, name, x, "must be > 0");
}
static int check_nonneg(ds_error *e, const char *name, double x) {
    if (!isfin(x)) return fail(e, name, x, "must be finite");
    return x >= 0.0 ? DS_OK : fail(e, name, x, "must be >= 0");
}

int ds__fail(ds_error *e, const char *variable, double value, const char *message) {
    return fail(e, variable, value, message);
}

const char *ds_version(void) { return "dscore 1.0"; }

/* ------------------------------------------------------------------------------------------ equations */
int ds_rayleigh_from_ratio(double xi, double omega_i, double omega_j, double *alpha, double *beta, ds_error *e) {
    if (check_finite(e, "xi", xi)) return DS_ERR;
    if (!(xi > 0.0 && xi < 1.0)) return fail(e, "xi", xi, "damping ratio must satisfy 0 < xi < 1");
    if (check_positive(e, "omega_i", omega_i) || check_positive(e, "omega_j", omega_j)) return DS_ERR;
    if (omega_i == omega_j) return fail(e, "omega_j", omega_j, "must differ from omega_i");
    *alpha = xi * 2.0 * omega_i * omega_j / (omega_i + omega_j);
    *beta = xi * 2.0 / (omega_i + omega_j);
    return DS_OK;
}

double ds_section_polar_moment(const ds_section *s) {
    return DS_PI / 32.0 * (pow(s->outer_diameter, 4.0) - pow(s->inner_diameter, 4.0));
}

static int check_section(const ds_section *s, int i, ds_error *e) {
    char name[64];
#define SEC_NAME(field) (snprintf(name, sizeof name, "sections[%d]." field, i), name)
    if (check_positive(e, SEC_NAME("length"), s->length)) return DS_ERR;
    if (check_positive(e, SEC_NAME("outer_diameter"), s->outer_diameter)) return DS_ERR;
    if (check_nonneg(e, SEC_NAME("inner_diameter"), s->inner_diameter)) return DS_ERR;
    if (s->inner_diameter >= s->outer_diameter)
        return fail(e, SEC_NAME("inner_diameter"), s->inner_diameter, "must be smaller than outer_diameter");
    if (check_positive(e, SEC_NAME("density"), s->density)) return DS_ERR;
    if (check_positive(e, SEC_NAME("shear_modulus"), s->shear_modulus)) return DS_ERR;
    if (s->elements < 1) return fail(e, SEC_NAME("elements"), (double)s->elements, "must be >= 1");
#undef SEC_NAME
    return DS_OK;
}

int ds_fe_n_nodes(const ds_section *s, int n_sections) {
    long n = 1;
    if (!s || n_sections < 1) return -1;
    for (int i = 0; i < n_sections; i++) {
        if (s[i].elements < 1) return -1;
        n += s[i].elements;
        if (n > 100000000L) return -1;
    }
    return (int)n;
}

int ds_fe_mesh(const ds_section *s, int n_sections, double *k_el, double *m_el, double *le, double *positions,
               ds_error *e) {
    if (!s || n_sections < 1) return fail(e, "sections", (double)n_sections, "at least one section is needed");
    for (int i = 0; i < n_sections; i++)
        if (check_section(&s[i], i, e)) return DS_ERR;
    int n = ds_fe_n_nodes(s, n_sections);
    if (n < 2) return fail(e, "elements", (double)n, "too many elements");
    double total = 0.0;
    for (int i = 0; i < n_sections; i++) total += s[i].length;
    double depth = 0.0;
    int el = 0;
    positions[0] = total - 0.0;
    for (int i = 0; i < n_sections; i++) {
        double I = ds_section_polar_moment(&s[i]);
        double L = s[i].length / s[i].elements;
        double k = s[i].shear_modulus * I / L;
        double m = s[i].density * I * L;
        for (int j = 0; j < s[i].elements; j++, el++) {
            k_el[el] = k;
            m_el[el] = m;
            le[el] = L;
            depth += L;
            positions[el + 1] = total - depth;
        }
    }
    positions[n - 1] = 0.0;
    return DS_OK;
}

int ds_fe_assemble(const ds_section *s, int n_sections, int mass, double alpha, double beta, ds_chain *out,
                   ds_error *e) {
    if (!s || n_sections < 1) return fail(e, "sections", (double)n_sections, "at least one section is needed");
    for (int i = 0; i < n_sections; i++)
        if (check_section(&s[i], i, e)) return DS_ERR;
    if (mass != DS_MASS_CONSISTENT && mass != DS_MASS_LUMPED && mass != DS_MASS_MIXED)
        return fail(e, "mass", (double)mass, "must be 0 (consistent), 1 (lumped) or 2 (mixed)");
    if (check_nonneg(e, "alpha", alpha) || check_nonneg(e, "beta", beta)) return DS_ERR;
    int n = ds_fe_n_nodes(s, n_sections);
    if (!out || out->n_nodes != n)
        return fail(e, "n_nodes", out ? (double)out->n_nodes : -1.0,
                    "chain arrays must be sized for sum(elements) + 1 nodes");
    double *md = out->m_diag, *mo = out->m_off, *cd = out->c_diag, *co = out->c_off, *kel = out->k_el;
    /* element inertias go to c_off and element lengths to c_diag first (both overwritten below) */
    if (ds_fe_mesh(s, n_sections, kel, co, cd, out->positions, e)) return DS_ERR;
    for (int i = 0; i < n; i++) md[i] = 0.0;
    for (int el = 0; el < n - 1; el++) {
        double m = co[el];
        if (mass == DS_MASS_CONSISTENT) {
            md[el] += m / 3.0; md[el + 1] += m / 3.0; mo[el] = m / 6.0;
        } else if (mass == DS_MASS_LUMPED) {
            md[el] += m / 2.0; md[el + 1] += m / 2.0; mo[el] = 0.0;
        } else {
            md[el] += m * 5.0 / 12.0; md[el + 1] += m * 5.0 / 12.0; mo[el] = m / 12.0;
        }
    }
    for (int i = 0; i < n; i++) {
        double kd = (i < n - 1 ? kel[i] : 0.0) + (i > 0 ? kel[i - 1] : 0.0);
        cd[i] = alpha * md[i] + beta * kd;
        if (i < n - 1) co[i] = alpha * mo[i] - beta * kel[i];
    }
    return DS_OK;
}

int ds_lumped_params(const ds_section *pipe, const ds_section *collars, double c_hat, ds_lumped *out, ds_error *e) {
    if (check_section(pipe, 0, e) || check_section(collars, 1, e)) return DS_ERR;
    if (check_nonneg(e, "c_hat", c_hat)) return DS_ERR;
    if (pipe->density != collars->density)
        return fail(e, "sections[1].density", collars->density, "the paper's lumped model assumes one density");
    double rho = pipe->density, G = pipe->shear_modulus;
    double Ip = ds_section_polar_moment(pipe), Ic = ds_section_polar_moment(collars);
    double Lp = pipe->length, Lc = collars->length;
    out->J_p = rho * Ip * (Lp / 4.0);
    out->J_c = rho * Ic * Lc;
    out->J_b = out->J_c + out->J_p / 2.0;
    out->k_p = G * Ip / (Lp / 4.0);
    out->c_p = c_hat * Lp / 4.0;
    out->c_b = c_hat * Lp / 8.0;
    out->pipe_length = Lp;
    out->collar_length = Lc;
    return DS_OK;
}

int ds_lumped_assemble(const ds_lumped *p, ds_chain *out, ds_error *e) {
    const double v[8] = {p->J_p, p->J_c, p->J_b, p->k_p, p->c_p, p->c_b, p->pipe_length, p->collar_length};
    const char *names[8] = {"J_p", "J_c", "J_b", "k_p", "c_p", "c_b", "pipe_length", "collar_length"};
    for (int i = 0; i < 8; i++)
        if (check_finite(e, names[i], v[i])) return DS_ERR;
    if (!out || out->n_nodes != 5) return fail(e, "n_nodes", out ? (double)out->n_nodes : -1.0, "the lumped model has 5 nodes");
    double Lp = p->pipe_length, Lc = p->collar_length;
    const double md[5] = {0.0, p->J_p, p->J_p, p->J_p, p->J_b};
    const double cd[5] = {0.0, p->c_p, p->c_p, p->c_p, p->c_b};
    const double pos[5] = {Lp + Lc, Lc + 0.75 * Lp, Lc + 0.5 * Lp, Lc + 0.25 * Lp, 0.0};
    for (int i = 0; i < 5; i++) {
        out->m_diag[i] = md[i]; out->c_diag[i] = cd[i]; out->positions[i] = pos[i];
        if (i < 4) { out->m_off[i] = 0.0; out->c_off[i] = 0.0; out->k_el[i] = p->k_p; }
    }
    return DS_OK;
}

double ds_topdrive_total_inertia(const ds_topdrive *td) {
    return td->inertia + pow(td->gear_ratio, 2.0) * td->motor_inertia;
}

/* ds_topdrive_check, ds_topdrive_gains: ds_controller.c */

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

static double gamma_angular(const ds_friction *fr) {
    return fr->decay * (fr->friction_speed == DS_FRICTION_SLIP_RATE ? fr->bit_radius : 1.0);
}

double ds_friction_max_slope(const ds_friction *fr, double wob) {
    return (fr->mu_static - fr->mu_kinetic) * gamma_angular(fr) * fr->bit_radius * wob;
}

int ds_chain_check(const ds_chain *c, ds_error *e) {
    if (!c || c->n_nodes < 1) return fail(e, "n_nodes", c ? (double)c->n_nodes : -1.0, "a chain needs at least one node");
    int n = c->n_nodes;
    struct { const char *name; const double *a; int n; } arr[6] = {
        {"m_diag", c->m_diag, n}, {"m_off", c->m_off, n - 1}, {"c_diag", c->c_diag, n},
        {"c_off", c->c_off, n - 1}, {"k_el", c->k_el, n - 1}, {"positions", c->positions, n}};
    for (int k = 0; k < 6; k++) {
        if (!arr[k].a && arr[k].n > 0) return fail(e, arr[k].name, 0.0, "array missing");
        for (int i = 0; i < arr[k].n; i++) {
            if (!isfin(arr[k].a[i])) {
                char name[64];
                snprintf(name, sizeof name, "%s[%d]", arr[k].name, i);
                return fail(e, name, arr[k].a[i], "must be finite");
            }
        }
    }
    return DS_OK;
}

int ds_ldl_tridiagonal(int n, const double *diag, const double *off, double *l, double *d, const char *variable,
                       ds_error *e) {
    char name[64], msg[256];
    for (int i = 0; i < n; i++) {
        double di;
        if (i == 0) {
            l[0] = 0.0;
            di = diag[0];
        } else {
            l[i] = off[i - 1] / d[i - 1];
            di = diag[i] - l[i] * off[i - 1];
        }
        if (!(di > 0.0) || !isfin(di)) {   /* refuses NaN, inf and non-positive pivots */
            snprintf(name, sizeof name, "%s", variable ? variable : "S");
            snprintf(msg, sizeof msg, "iteration matrix is not positive definite: pivot %d of %d is %.17g "
                     "(a node has no inertia, or a non-finite / negative matrix entry)", i, n, di);
            return fail(e, name, di, msg);
        }
        d[i] = di;
    }
    return DS_OK;
}

/* ------------------------------------------------------------------------------------------ stepper */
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
    double *phi;                             /* nf x nf, mode k at phi + k nf (free nodes top -> bit) */
    double *lam, *inv_s, *gb, *eb, *bb, *r1, *cm, *pm;  /* pm = Phi' M_f 1 (reset: every node at rest) */  /* per mode: lambda, 1/s, phi_k[bit], theta h g/s, b = Phi' m_r, phi_k[node 1], c_k */
    ds_contact *ct;                          /* wall contact of a well (ds_stepper_set_well), or NULL */
};

static uint64_t fnv1a(uint64_t h, const void *data, size_t n) {
    const unsigned char *p = (const unsigned char *)data;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}
#define FNV_START 14695981039346656037ull
unsigned long long ds__fnv1a(unsigned long long h, const void *data, size_t n) { return fnv1a(h, data, n); }

static void tri_solve(int n, const double *l, const double *dinv, const double *r, double *x) {
    double acc = r[0];
    x[0] = acc;
    for (int i = 1; i < n; i++) {
        acc = r[i] - l[i] * acc;
        x[i] = acc;
    }
    acc = x[n - 1] * dinv[n - 1];
    x[n - 1] = acc;
    for (int i = n - 2; i >= 0; i--) {
        acc = x[i] * dinv[i] - l[i + 1] * acc;
        x[i] = acc;
    }
}

static int modal_setup(ds_stepper *st, ds_error *e);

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
static void modal_kernel(ds_stepper *st, long n_steps, const double *omega_seq, long n_om, const double *wob_seq,
                         long n_wb);

/* S = M + theta h C + theta^2 h^2 K on the free rows (theta = 1/2: M + h/2 C + h^2/4 K) */
static void iteration_matrix(const ds_stepper *st, double *Sd, double *So) {
    const int n = st->n_nodes, nf = st->nf, off = st->off;
    double a = st->theta * st->h, b = st->theta * st->theta * st->h * st->h;
    for (int i = 0; i < nf; i++) {
        int j = i + off;
        double kd = (j < n - 1 ? st->kel[j] : 0.0) + (j > 0 ? st->kel[j - 1] : 0.0);
        Sd[i] = st->md[j] + a * st->cd[j] + b * kd;
        if (i < nf - 1) So[i] = st->mo[j] + a * st->co[j] + b * (-st->kel[j]);
    }
}

ds_stepper *ds_stepper_new(const ds_chain *sys, const ds_friction *fr, const ds_topdrive *td, double h, double t0,
                           ds_error *e) {
    return ds_stepper_new_opt(sys, fr, td, h, t0, NULL, e);
}

ds_stepper *ds_stepper_new_opt(const ds_chain *sys, const ds_friction *fr, const ds_topdrive *td, double h, double t0,
                               const ds_options *opt, ds_error *e) {
    double theta = opt ? opt->theta : 0.5;
    int modal = opt ? opt->modal : 0;
    if (check_positive(e, "h", h) || check_finite(e, "t0", t0)) return NULL;
    if (!(theta >= 0.5 && theta <= 1.0)) {
        fail(e, "theta", theta, "must satisfy 0.5 <= theta <= 1 (0.5: trapezoidal rule)");
        return NULL;
    }
    if (modal != 0 && modal != 1) {
        fail(e, "modal", (double)modal, "must be 0 (tridiagonal) or 1 (modal)");
        return NULL;
    }
    if (modal && (td || !fr)) {
        fail(e, "modal", (double)modal, "the modal form needs a prescribed top speed and a bit (no top drive)");
        return NULL;
    }
    if (td && theta != 0.5) {
        fail(e, "theta", theta, "high-frequency dissipation (theta > 0.5) is available with a prescribed top speed "
             "only (not with the top drive)");
        return NULL;
    }
    if (ds_chain_check(sys, e)) return NULL;
    if (fr && ds_friction_check(fr, e)) return NULL;
    ds_controller ctl;
    if (td && ds_topdrive_controller(td, &ctl, e)) return NULL;
    int motor = td ? 1 : 0, off = 1 - motor, n = sys->n_nodes;
    if (n < 1 + off) {
        fail(e, "system", (double)n, "needs at least one free node");
        return NULL;
    }
    int nf = n - off;
    size_t nd = (size_t)6 * n + (size_t)5 * nf + 2 * ((size_t)2 * nf + DS_N_SCALARS + DS_N_CONTACT + DS_N_CTRL);
    ds_stepper *st = (ds_stepper *)calloc(1, sizeof(ds_stepper) + nd * sizeof(double));
    if (!st) {
        fail(e, "n_nodes", (double)n, "out of memory");
        return NULL;
    }
    double *p = (double *)(st + 1);
    st->md = p; p += n; st->mo = p; p += n; st->cd = p; p += n; st->co = p; p += n;
    st->kel = p; p += n; st->pos = p; p += n;
    st->sl = p; p += nf; st->sdinv = p; p += nf; st->g_top = p; p += nf; st->f_top = p; p += nf; st->y = p; p += nf;
    st->state = p; p += 2 * nf + DS_N_SCALARS + DS_N_CONTACT + DS_N_CTRL;
    st->scratch = p;
    memcpy(st->md, sys->m_diag, n * sizeof(double));
    memcpy(st->cd, sys->c_diag, n * sizeof(double));
    memcpy(st->pos, sys->positions, n * sizeof(double));
    if (n > 1) {
        memcpy(st->mo, sys->m_off, (n - 1) * sizeof(double));
        memcpy(st->co, sys->c_off, (n - 1) * sizeof(double));
        memcpy(st->kel, sys->k_el, (n - 1) * sizeof(double));
    }
    st->n_nodes = n; st->nf = nf; st->motor = motor; st->off = off; st->h = h; st->t0 = t0; st->theta = theta;
    if (motor) {
        double J = ds_topdrive_total_inertia(td);
        st->md[0] += J;
        st->cd[0] += td->bearing_damping;
        ds__controller_block(&ctl, td, st->td);
        st->ctrl = ds__controller_has_state(st->td);
    }
    st->has_bit = fr ? 1 : 0;
    if (fr) {
        st->fr[0] = fr->mu_static; st->fr[1] = fr->mu_kinetic; st->fr[2] = gamma_angular(fr); st->fr[3] = fr->bit_radius;
    }
    double *Sd = st->g_top, *So = st->f_top;   /* temporaries, overwritten below */
    iteration_matrix(st, Sd, So);
    if (ds_ldl_tridiagonal(nf, Sd, So, st->sl, st->sdinv, "S", e)) {
        free(st);
        return NULL;
    }
    for (int i = 0; i < nf; i++) st->sdinv[i] = 1.0 / st->sdinv[i];
    for (int i = 0; i < nf; i++) st->y[i] = i == 0 ? 1.0 : 0.0;
    tri_solve(nf, st->sl, st->sdinv, st->y, st->g_top);
    st->f_top[0] = 1.0;
    for (int i = 1; i < nf; i++) st->f_top[i] = -st->sl[i] * st->f_top[i - 1];
    for (int i = 0; i < nf; i++) st->y[i] = 0.0;
    st->sigma_max = h * st->sdinv[nf - 1];
    st->wob_checked = -1.0;
    st->modal = modal;
    if (modal && modal_setup(st, e)) {
        ds_stepper_free(st);
        return NULL;
    }
    /* parameter fingerprint: everything the trajectory depends on except t0 */
    uint64_t f = FNV_START;
    int ints[4] = {n, nf, motor, st->has_bit};
    f = fnv1a(f, ints, sizeof ints);
    f = fnv1a(f, &st->h, sizeof(double));
    f = fnv1a(f, &st->theta, sizeof(double));
    f = fnv1a(f, &st->modal, sizeof(int));
    f = fnv1a(f, st->md, (size_t)5 * n * sizeof(double));   /* md, mo, cd, co, kel */
    f = fnv1a(f, st->fr, sizeof st->fr);
    f = fnv1a(f, st->td, 5 * sizeof(double));
    if (st->ctrl) f = fnv1a(f, st->td + 5, (DS_TD_N - 5) * sizeof(double));
    st->fingerprint = f;
    ds_stepper_reset(st, 0.0);
    return st;
}

void ds_stepper_free(ds_stepper *st) {
    if (st) {
        free(st->phi);
        ds__contact_free(st->ct);
    }
    free(st);
}

int ds_n_nodes(const ds_stepper *st) { return st->n_nodes; }
int ds_n_free(const ds_stepper *st) { return st->nf; }
double *ds_state_data(ds_stepper *st) { return st->state; }
double ds_sigma_bit(const ds_stepper *st) { return st->sigma_max; }
double ds_theta(const ds_stepper *st) { return st->theta; }
int ds_is_modal(const ds_stepper *st) { return st->modal; }
double ds_modal_frequency(const ds_stepper *st, int k) {
    return st->modal && k >= 0 && k < st->nf ? sqrt(st->lam[k]) : -1.0;
}
double ds_numerical_dissipated(const ds_stepper *st) { return st->state[2 * st->nf + DS_I_DNUM]; }

#define U(st) ((st)->state)
#define V(st) ((st)->state + (st)->nf)
#define SC(st) ((st)->state + 2 * (st)->nf)

static double modal_node(const ds_stepper *st, const double *coord, int i) {  /* relative value at free node i */
    double s = 0.0;
    for (int k = 0; k < st->nf; k++) s += st->phi[(size_t)k * st->nf + i] * coord[k];
    return s;
}
static double node_speed(const ds_stepper *st, int i) {
    if (st->modal) {
        if (i == 0) return SC(st)[DS_I_OMEGA0];
        if (i == st->n_nodes - 1 && SC(st)[DS_I_MODE] == 0.0) return 0.0;
        return SC(st)[DS_I_OMEGA0] + modal_node(st, V(st), i - 1);
    }
    return st->motor ? V(st)[i] : (i == 0 ? SC(st)[DS_I_OMEGA0] : V(st)[i - 1]);
}
static double node_angle(const ds_stepper *st, int i) {
    if (st->modal) return SC(st)[DS_I_THETA0] + (i == 0 ? 0.0 : modal_node(st, U(st), i - 1));
    return st->motor ? U(st)[i] : (i == 0 ? SC(st)[DS_I_THETA0] : U(st)[i - 1]);
}

void ds_node_speeds(const ds_stepper *st, double *out) {
    const double *v = V(st);
    if (st->modal) {
        for (int i = 0; i < st->n_nodes; i++) out[i] = node_speed(st, i);
        return;
    }
    if (st->motor) {
        memcpy(out, v, st->nf * sizeof(double));
    } else {
        out[0] = SC(st)[DS_I_OMEGA0];
        memcpy(out + 1, v, st->nf * sizeof(double));
    }
}

void ds_node_angles(const ds_stepper *st, double *out) {
    const double *u = U(st);
    if (st->modal) {
        for (int i = 0; i < st->n_nodes; i++) out[i] = node_angle(st, i);
        return;
    }
    if (st->motor) {
        memcpy(out, u, st->nf * sizeof(double));
    } else {
        out[0] = SC(st)[DS_I_THETA0];
        memcpy(out + 1, u, st->nf * sizeof(double));
    }
}

double ds_kinetic_energy(const ds_stepper *st) {
    double a = 0.0, b = 0.0;
    if (st->modal) {   /* 1/2 (w'w + 2 w0 b'w + J w0^2) */
        const double *w = V(st);
        double w0 = SC(st)[DS_I_OMEGA0];
        for (int k = 0; k < st->nf; k++) {
            a += w[k] * w[k];
            b += st->bb[k] * w[k];
        }
        return 0.5 * (a + 2.0 * w0 * b + st->J_total * w0 * w0);
    }
    int n = st->n_nodes;
    for (int i = 0; i < n; i++) {
        double v = node_speed(st, i);
        a += v * (st->md[i] * v);
        if (i < n - 1) b += v * (st->mo[i] * node_speed(st, i + 1));
    }
    return 0.5 * (a + 2.0 * b);
}

double ds_strain_energy(const ds_stepper *st) {
    double s = 0.0;
    if (st->modal) {
        for (int k = 0; k < st->nf; k++) s += st->lam[k] * U(st)[k] * U(st)[k];
        return 0.5 * s;
    }
    for (int i = 0; i < st->n_nodes - 1; i++) {
        double du = node_angle(st, i + 1) - node_angle(st, i);
        s += st->kel[i] * (du * du);
    }
    return 0.5 * s;
}

void ds_stepper_reset(ds_stepper *st, double rotary_speed) {
    memset(st->state, 0, (size_t)ds_state_size(st) * sizeof(double));
    SC(st)[DS_I_OMEGA0] = isfin(rotary_speed) ? rotary_speed : 0.0;
    if (st->modal)   /* every node at rest: relative speeds -omega0 */
        for (int k = 0; k < st->nf; k++) V(st)[k] = -SC(st)[DS_I_OMEGA0] * st->pm[k];
    SC(st)[DS_I_E0] = ds_kinetic_energy(st) + ds_strain_energy(st);
}

double ds_time(const ds_stepper *st) { return st->t0 + SC(st)[DS_I_N] * st->h; }
long ds_step_count(const ds_stepper *st) { return (long)SC(st)[DS_I_N]; }
double ds_bit_speed(const ds_stepper *st) {
    return st->modal ? node_speed(st, st->n_nodes - 1) : V(st)[st->nf - 1];
}
double ds_bit_torque(const ds_stepper *st) { return SC(st)[DS_I_TBIT]; }
int ds_bit_mode(const ds_stepper *st) { return (int)SC(st)[DS_I_MODE]; }
double ds_surface_torque(const ds_stepper *st) { return SC(st)[DS_I_TSURF]; }
double ds_rotary_speed(const ds_stepper *st) { return st->motor ? V(st)[0] : SC(st)[DS_I_OMEGA0]; }
double ds_twist(const ds_stepper *st) {
    if (st->modal) {
        double s = 0.0;
        for (int k = 0; k < st->nf; k++) s += st->gb[k] * U(st)[k];
        return -s;
    }
    double top = st->motor ? U(st)[0] : SC(st)[DS_I_THETA0];
    return top - U(st)[st->nf - 1];
}
double ds_dissipated(const ds_stepper *st) {
    return SC(st)[DS_I_DDAMP] + SC(st)[DS_I_DFRIC] + ds_contact_dissipated(st);
}
double ds_motor_torque(const ds_stepper *st) { return SC(st)[DS_I_TM]; }
double ds_setpoint_error(const ds_stepper *st) { return SC(st)[DS_I_ERR]; }
int ds_saturated(const ds_stepper *st) { return SC(st)[DS_I_SAT] != 0.0; }

void ds_energy_get(const ds_stepper *st, ds_energy *out) {
    const double *sc = SC(st);
    out->input_work = sc[DS_I_WIN];
    out->load_work = sc[DS_I_WLOAD];
    out->damping_dissipated = sc[DS_I_DDAMP];
    out->friction_dissipated = sc[DS_I_DFRIC];
    out->kinetic = ds_kinetic_energy(st);
    out->strain = ds_strain_energy(st);
    out->balance_residual = out->kinetic + out->strain - sc[DS_I_E0] -
                            (out->input_work - out->load_work - out->damping_dissipated - out->friction_dissipated
                             - sc[DS_I_DNUM] - ds_contact_dissipated(st));
}

int ds_stepper_check_wob(ds_stepper *st, double wob, ds_error *e) {
    if (check_nonneg(e, "wob", wob)) return DS_ERR;
    if (!st->has_bit || wob <= st->wob_checked) return DS_OK;
    double slope = (st->fr[0] - st->fr[1]) * st->fr[2] * st->fr[3] * wob;
    double q = st->sigma_max * slope;
    if (!(q < 1.0)) {
        char msg[256];
        snprintf(msg, sizeof msg, "internal step too large for the velocity weakening at wob = %.17g N "
                 "(needs h [S^-1]_NN * max|dT/dw| < 1, have %.3g)", wob, q);
        return fail(e, "h", st->h, msg);
    }
    st->wob_checked = wob;  /* the condition is monotone in wob: every smaller wob passes too */
    return DS_OK;
}

/* ---- the kernel */
/* Subnormal numbers make arithmetic ~100x slower: a decaying state (e.g. the modal coordinates of a string
 * coming to rest) would reach them.  Every 256 steps (counted by the global step count, so the result does
 * not depend on how the steps are split into calls) state entries below 1e-200 in magnitude are set to 0;
 * any such value is ~1e-200 of every physical scale of the model. */
#define DS_FLUSH_EVERY 256
#define DS_FLUSH_BELOW 1e-200
static void flush_tiny(ds_stepper *st) {
    double *x = st->state;
    long n = 2L * st->nf;
    for (long i = 0; i < n; i++)
        if (fabs(x[i]) < DS_FLUSH_BELOW) x[i] = 0.0;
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
static double friction(double v_pred, double sigma, double wob, const double *fr, double *mode) {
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

static void topdrive_step(const top_in *in, double p0, double pn, double c00, double cb0, double cbb, top_out *o) {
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
            tb = friction(v_pred, sigma, wob, fr, &mode);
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
static void top_law(const void *ctx, double p0, double pn, double c00, double cb0, double cbb, double *tm_avg,
                    double *tb, double *mode) {
    top_out o;
    topdrive_step((const top_in *)ctx, p0, pn, c00, cb0, cbb, &o);
    *tm_avg = o.tm_avg;
    *tb = o.tb;
    *mode = o.mode;
}

static void advance_kernel(ds_stepper *st, long n_steps, const double *omega_seq, long n_om, const double *wob_seq,
                           long n_wb, const double *load_seq, long n_ld) {
    const int motor = st->motor, has_bit = st->has_bit, off = st->off;
    const int last = st->nf - 1;
    const double h = st->h;
    const double *md = st->md, *mo = st->mo, *cd = st->cd, *co = st->co, *kel = st->kel;
    const double *sl = st->sl, *sdinv = st->sdinv, *f_top = st->f_top, *g_top = st->g_top;
    const double *fr = st->fr, *td = st->td;
    double *u = U(st), *v = V(st), *sc = SC(st), *y = st->y;
    const double sig_bit = h * sdinv[last];
    const double theta = st->theta, inv_th = 1.0 / theta, cth = (1.0 - theta) / theta, th_h = theta * h;
    const double thth_h = theta * theta * h, cnum = theta - 0.5, hh = h * h;
    const int hf = theta != 0.5;
    ds_contact *ct = st->ct;
    double *ks = st->ctrl ? sc + DS_N_SCALARS + (ct ? DS_N_CONTACT : 0) : NULL;   /* controller filter states */
    const double string_meas = st->n_nodes > 1 ? 1.0 : 0.0;   /* measured torque: the string's, else the load */
    for (long step = 0; step < n_steps; step++) {
        if (((long)sc[DS_I_N] & (DS_FLUSH_EVERY - 1)) == 0) flush_tiny(st);
        double omega_in = omega_seq[step < n_om ? step : n_om - 1];
        double wob = wob_seq[step < n_wb ? step : n_wb - 1];
        double load = load_seq[step < n_ld ? step : n_ld - 1];
        double dv0 = 0.0, vb0 = 0.0, ub0 = 0.0, th_b = 0.0, om_b = 0.0;
        if (motor == 0) {
            double om_a = sc[DS_I_OMEGA0];
            double th_a = sc[DS_I_THETA0];
            om_b = omega_in;
            vb0 = (1.0 - theta) * om_a + theta * om_b;      /* step-weighted top speed (theta = 1/2: mean) */
            th_b = th_a + h * vb0;
            dv0 = om_b - om_a;
            ub0 = (1.0 - theta) * th_a + theta * th_b;
        }
        /* pass 1 */
        int j = off;
        double mv = md[j] * v[0];
        double fs = 0.0;
        if (off == 1) fs = kel[0] * (u[0] - ub0);
        if (last > 0) {
            mv += mo[j] * v[1];
            fs += kel[j] * (u[0] - u[1]);
        }
        double ri = inv_th * mv - h * fs;
        if (motor == 0)
            ri -= mo[0] * dv0 + h * co[0] * vb0;
        else
            ri -= h * load;
        double acc = ri;
        y[0] = acc;
        double dot_top = g_top[0] * ri;
        for (int i = 1; i < last; i++) {
            j = i + off;
            ri = inv_th * (mo[j - 1] * v[i - 1] + md[j] * v[i] + mo[j] * v[i + 1])
                 - h * (kel[j - 1] * (u[i] - u[i - 1]) + kel[j] * (u[i] - u[i + 1]));
            acc = ri - sl[i] * acc;
            y[i] = acc;
            dot_top += g_top[i] * ri;
        }
        if (last > 0) {
            j = last + off;
            ri = inv_th * (mo[j - 1] * v[last - 1] + md[j] * v[last]) - h * kel[j - 1] * (u[last] - u[last - 1]);
            acc = ri - sl[last] * acc;
            y[last] = acc;
            dot_top += g_top[last] * ri;
        }
        double s_last_free = y[last] * sdinv[last];
        /* boundary laws */
        double tb = 0.0, mode = 0.0, tm_avg = 0.0, sat = 0.0;
        double x_i_new = sc[DS_I_XI], tm_new = sc[DS_I_TM], tsat_new = sc[DS_I_TSAT], err_new = 0.0;
        top_out to;
        int contact = ct && ds__contact_active(ct, wob);
        if (contact) {   /* the bit and the wall contact of every node together; y gets the contact torques */
            top_in ti = {td, sc, ks, omega_in, v[0], h, wob, load + string_meas * sc[DS_I_TSURF], has_bit, fr};
            ds__top top = {top_law, &ti, 0.0, 0.0, 0.0, 0.0, 0.0};
            tb = ds__contact_solve(ct, y, v, sl, sdinv, cth, h, wob, has_bit ? friction : NULL, fr, &mode,
                                   motor ? &top : NULL);
            if (motor) topdrive_step(&ti, top.p0, top.pn, top.c00, top.cb0, top.cbb, &to);   /* the final face's */
        } else if (motor == 0) {
            if (has_bit) tb = friction(s_last_free - cth * v[last], sig_bit, wob, fr, &mode);
        } else {
            top_in ti = {td, sc, ks, omega_in, v[0], h, wob, load + string_meas * sc[DS_I_TSURF], has_bit, fr};
            topdrive_step(&ti, dot_top - v[0], s_last_free - v[last], h * g_top[0], h * g_top[last], sig_bit, &to);
        }
        if (motor) {
            tb = to.tb; mode = to.mode; tm_avg = to.tm_avg; sat = to.sat;
            x_i_new = to.x_i_new; tm_new = to.tm_new; tsat_new = to.tsat_new; err_new = to.err_new;
        }
        /* pass 2 */
        double ht = h * tb, hm = h * tm_avg;
        double u0_old = u[0], v0_old = v[0];
        double ylast = y[last] - ht;
        if (motor == 1) ylast += hm * f_top[last];
        acc = ylast * sdinv[last];
        if (has_bit && mode == 0.0) acc = cth * v[last];   /* exact stick: v_{n+1} = 0 */
        double s_last = acc;
        double vb_prev = theta * acc;
        double qd = cd[last + off] * vb_prev * vb_prev;
        double qn = 0.0, dv_prev = 0.0;   /* numerical dissipation (theta > 1/2) */
        u[last] += th_h * acc;
        if (hf) {
            double vn = acc - cth * v[last];
            if (has_bit && mode == 0.0) vn = 0.0;
            dv_prev = vn - v[last];
            qn = md[last + off] * dv_prev * dv_prev;
            v[last] = vn;
        } else {
            v[last] = acc - v[last];
        }
        for (int i = last - 1; i >= 0; i--) {
            double yi = y[i];
            if (motor == 1) yi += hm * f_top[i];
            acc = yi * sdinv[i] - sl[i + 1] * acc;
            j = i + off;
            double vb = theta * acc;
            qd += cd[j] * vb * vb + 2.0 * co[j] * vb * vb_prev;
            if (hf) {
                double dv = (acc - cth * v[i]) - v[i];
                double dw = vb_prev - vb;
                qn += md[j] * dv * dv + 2.0 * mo[j] * dv * dv_prev + hh * kel[j] * dw * dw;
                dv_prev = dv;
                v[i] = acc - cth * v[i];
            } else {
                v[i] = acc - v[i];
            }
            vb_prev = vb;
            u[i] += th_h * acc;
        }
        if (has_bit && mode == 0.0) v[last] = 0.0;
        if (contact) ds__contact_finish(ct, v, sc + DS_N_SCALARS, th_h);
        else if (ct) sc[DS_N_SCALARS + DS_IC_TORQUE] = sc[DS_N_SCALARS + DS_IC_STUCK] = 0.0;
        double s0 = acc;
        double dv1 = s0 - (1.0 + cth) * v0_old;
        double tsurf;
        if (motor == 0) {
            double vb1 = theta * s0;
            double ub1 = u0_old + thth_h * s0;
            if (hf) {
                double dw = vb1 - vb0;
                qn += md[0] * dv0 * dv0 + 2.0 * mo[0] * dv0 * dv1 + hh * kel[0] * dw * dw;
                sc[DS_I_DNUM] += cnum * qn;
            }
            tsurf = (md[0] * dv0 + mo[0] * dv1) / h + cd[0] * vb0 + co[0] * vb1 + kel[0] * (ub0 - ub1);
            qd += cd[0] * vb0 * vb0 + 2.0 * co[0] * vb0 * vb1;
            sc[DS_I_WIN] += h * vb0 * tsurf;
            sc[DS_I_THETA0] = th_b;
            sc[DS_I_OMEGA0] = om_b;
        } else {
            tsurf = tm_avg - load - td[4] * dv1 / h;
            sc[DS_I_WIN] += h * 0.5 * s0 * tm_avg;
            sc[DS_I_WLOAD] += h * 0.5 * s0 * load;
            sc[DS_I_TM] = tm_new;
            sc[DS_I_TSAT] = tsat_new;
            sc[DS_I_XI] = x_i_new;
            sc[DS_I_TMAVG] = tm_avg;
            sc[DS_I_ERR] = err_new;
            sc[DS_I_SAT] = sat;
            if (ks) memcpy(ks, to.ks_new, sizeof to.ks_new);
        }
        sc[DS_I_TSURF] = tsurf;
        sc[DS_I_DDAMP] += h * qd;
        if (has_bit) sc[DS_I_DFRIC] += th_h * s_last * tb;
        sc[DS_I_TBIT] = tb;
        sc[DS_I_MODE] = mode;
        sc[DS_I_WOB] = wob;
        sc[DS_I_N] += 1.0;
    }
}

int ds_stepper_advance(ds_stepper *st, long n_steps, const double *omega, long n_omega, const double *wob, long n_wob,
                       const double *load, long n_load, ds_error *e) {
    const char *om_name = st->motor ? "speed_setpoint" : "rotary_speed";
    if (n_steps < 0) return fail(e, "n_steps", (double)n_steps, "must be >= 0");
    if (n_steps == 0) return DS_OK;
    if (!omega || n_omega < 1) return fail(e, om_name, (double)n_omega, "input sequence is empty");
    if (!wob || n_wob < 1) return fail(e, "wob", (double)n_wob, "input sequence is empty");
    if (!load || n_load < 1) return fail(e, "load_torque", (double)n_load, "input sequence is empty");
    long m = n_steps < n_omega ? n_steps : n_omega;
    for (long k = 0; k < m; k++)
        if (!isfin(omega[k])) return fail(e, om_name, omega[k], "must be finite");
    m = n_steps < n_load ? n_steps : n_load;
    for (long k = 0; k < m; k++)
        if (!isfin(load[k])) return fail(e, "load_torque", load[k], "must be finite");
    m = n_steps < n_wob ? n_steps : n_wob;
    double wmax = 0.0;
    for (long k = 0; k < m; k++) {
        if (check_nonneg(e, "wob", wob[k])) return DS_ERR;
        if (wob[k] > wmax) wmax = wob[k];
    }
    if (ds_stepper_check_wob(st, wmax, e)) return DS_ERR;
    if (st->modal)
        modal_kernel(st, n_steps, omega, n_omega, wob, n_wob);
    else
        advance_kernel(st, n_steps, omega, n_omega, wob, n_wob, load, n_load);
    if (st->ct && ds__contact_failed(st->ct))
        return fail(e, "contact", ds__contact_count(st->ct, 0), "the wall-contact solve did not finish within its "
                    "bound of face solves (a defect: please report the case)");
    return DS_OK;
}

/* ------------------------------------------------------------------------------------------ state */
long ds_state_size(const ds_stepper *st) {
    return 2L * st->nf + DS_N_SCALARS + (st->ct ? DS_N_CONTACT : 0) + (st->ctrl ? DS_N_CTRL : 0);
}

void ds_state_get(const ds_stepper *st, double *out) {
    memcpy(out, st->state, (size_t)ds_state_size(st) * sizeof(double));
}

/* Every entry of a state (angles, speeds, torques, energy counters, ...) lies within +-DS_STATE_BOUND.  A run
 * reaches nowhere near it (|angle| <= |speed| t: 1e2 rad/s over 2^52 steps of 0.1 s is 5e16 rad; energies
 * torque x angle ~ 1e24 J), and it keeps every quantity computed from a state finite: outputs are entries,
 * sums of two, or (modal form) sums of n_free mode-shape multiples of entries, and the energies are squares
 * (<= 1e200) times the chain's coefficients. */
#define DS_STATE_BOUND 1e100

static const char *state_role(const ds_stepper *st, long i) {   /* what entry i of a state is */
    static const char *const scalar[DS_N_SCALARS] = {
        "the step count", "the top angle", "the top speed", "the bit torque", "the bit mode", "the surface torque",
        "the input work", "the damping dissipated energy", "the friction dissipated energy", "the motor torque",
        "the PI integral", "the mean motor torque", "the load work", "the set-point error", "the commanded torque",
        "the weight on bit", "the saturation flag", "the initial energy", "the numerically dissipated energy"};
    if (i < st->nf) return st->modal ? "a modal angle coordinate" : "an angle";
    if (i < 2L * st->nf) return st->modal ? "a modal speed coordinate" : "a speed";
    if (i < 2L * st->nf + DS_N_SCALARS) return scalar[i - 2L * st->nf];
    if (st->ct && i < 2L * st->nf + DS_N_SCALARS + DS_N_CONTACT) return "a wall-contact scalar";
    return "a controller filter state";
}

static int check_state(const ds_stepper *st, const double *in, ds_error *e) {
    long n = ds_state_size(st);
    char name[64], why[160];
    for (long i = 0; i < n; i++) {
        if (!isfin(in[i]) || fabs(in[i]) > DS_STATE_BOUND) {
            snprintf(name, sizeof name, "state[%ld]", i);
            snprintf(why, sizeof why, "%s: %s", state_role(st, i), isfin(in[i]) ? "must lie within +-1e100 (no run "
                     "comes near it; it keeps every output finite)" : "must be finite");
            return fail(e, name, in[i], why);
        }
    }
    const double *sc = in + 2 * st->nf;
    double steps = sc[DS_I_N];
    if (steps < 0.0 || steps != floor(steps) || steps > 9.0e15)
        return fail(e, "state.step_count", steps, "must be a whole number >= 0");
    double mode = sc[DS_I_MODE];
    if (mode != -1.0 && mode != 0.0 && mode != 1.0) return fail(e, "state.bit_mode", mode, "must be -1, 0 or 1");
    if (sc[DS_I_SAT] != 0.0 && sc[DS_I_SAT] != 1.0) return fail(e, "state.saturated", sc[DS_I_SAT], "must be 0 or 1");
    if (sc[DS_I_DNUM] < 0.0 || (st->theta == 0.5 && sc[DS_I_DNUM] != 0.0))
        return fail(e, "state.numerical_dissipated", sc[DS_I_DNUM], "must be >= 0 (and 0 for the trapezoidal rule)");
    if (sc[DS_I_WOB] < 0.0) return fail(e, "state.wob", sc[DS_I_WOB], "must be >= 0");
    if (st->has_bit && !st->modal && mode == 0.0 && in[2 * st->nf - 1] != 0.0)
        return fail(e, "state.bit_speed", in[2 * st->nf - 1], "must be 0 while the bit is stuck");
    return DS_OK;
}

int ds_state_set(ds_stepper *st, const double *in, ds_error *e) {
    if (!in) return fail(e, "state", 0.0, "no state given");
    if (check_state(st, in, e)) return DS_ERR;
    memmove(st->state, in, (size_t)ds_state_size(st) * sizeof(double));
    return DS_OK;
}

/* ---- serialisation: little header of fixed-width fields (host byte order, detected by the magic) */
#define HDR_BYTES (6 * 4 + 8 + 8)

size_t ds_serialized_size(const ds_stepper *st) {
    return HDR_BYTES + (size_t)ds_state_size(st) * 8 + 8;
}

int ds_serialize(const ds_stepper *st, unsigned char *buf, size_t size, ds_error *e) {
    size_t need = ds_serialized_size(st);
    if (!buf || size < need) return fail(e, "size", (double)size, "buffer smaller than ds_serialized_size");
    uint32_t hdr[6] = {DS_MAGIC, DS_SERIAL_VERSION, (uint32_t)st->n_nodes, (uint32_t)st->motor,
                       (uint32_t)st->has_bit, (uint32_t)ds_state_size(st)};
    unsigned char *p = buf;
    memcpy(p, hdr, sizeof hdr); p += sizeof hdr;
    memcpy(p, &st->h, 8); p += 8;
    memcpy(p, &st->fingerprint, 8); p += 8;
    memcpy(p, st->state, (size_t)ds_state_size(st) * 8); p += (size_t)ds_state_size(st) * 8;
    uint64_t c = fnv1a(FNV_START, buf, (size_t)(p - buf));
    memcpy(p, &c, 8);
    return DS_OK;
}

int ds_deserialize(ds_stepper *st, const unsigned char *buf, size_t size, ds_error *e) {
    size_t need = ds_serialized_size(st);
    if (!buf) return fail(e, "state", 0.0, "no serialized state given");
    if (size < HDR_BYTES) return fail(e, "size", (double)size, "serialized state truncated (shorter than the header)");
    uint32_t hdr[6];
    memcpy(hdr, buf, sizeof hdr);
    if (hdr[0] != DS_MAGIC) return fail(e, "magic", (double)hdr[0], "not a dscore serialized state (bad magic or byte order)");
    if (hdr[1] != DS_SERIAL_VERSION) return fail(e, "version", (double)hdr[1], "unsupported serialized state version (expected 1)");
    if (hdr[2] != (uint32_t)st->n_nodes) return fail(e, "n_nodes", (double)hdr[2], "serialized state is for a different number of nodes");
    if (hdr[3] != (uint32_t)st->motor) return fail(e, "motor", (double)hdr[3], "serialized state is for a different top boundary (motor flag)");
    if (hdr[4] != (uint32_t)st->has_bit) return fail(e, "has_bit", (double)hdr[4], "serialized state is for a different bit boundary");
    if (hdr[5] != (uint32_t)ds_state_size(st)) return fail(e, "state_size", (double)hdr[5], "serialized state has a different size");
    if (size != need) return fail(e, "size", (double)size, "serialized state has the wrong length (truncated or padded)");
    double h;
    uint64_t fp, c;
    memcpy(&h, buf + 24, 8);
    memcpy(&fp, buf + 32, 8);
    if (memcmp(&h, &st->h, 8) != 0) return fail(e, "h", h, "serialized state was saved with a different internal step");
    if (fp != st->fingerprint) return fail(e, "fingerprint", (double)(fp >> 11), "serialized state was saved with different model parameters");
    memcpy(&c, buf + need - 8, 8);
    if (c != fnv1a(FNV_START, buf, need - 8)) return fail(e, "checksum", (double)(c >> 11), "serialized state is corrupted (checksum mismatch)");
    double *tmp = st->scratch;
    memcpy(tmp, buf + HDR_BYTES, (size_t)ds_state_size(st) * 8);
    return ds_state_set(st, tmp, e);
}

long ds_count_single_step_alternations(const int *mode, long n) {
    long c = 0;
    for (long k = 1; k + 1 < n; k++)
        if (mode[k] != mode[k - 1] && mode[k] != mode[k + 1]) c++;
    return c;
}

void ds_stepper_chain(const ds_stepper *st, ds_chain *out) {
    int n = st->n_nodes;
    memcpy(out->m_diag, st->md, n * sizeof(double));
    memcpy(out->c_diag, st->cd, n * sizeof(double));
    memcpy(out->positions, st->pos, n * sizeof(double));
    if (n > 1) {
        memcpy(out->m_off, st->mo, (n - 1) * sizeof(double));
        memcpy(out->c_off, st->co, (n - 1) * sizeof(double));
        memcpy(out->k_el, st->kel, (n - 1) * sizeof(double));
    }
}

void ds_stepper_factors(const ds_stepper *st, double *l, double *dinv, double *g_top, double *f_top) {
    size_t b = (size_t)st->nf * sizeof(double);
    if (l) memcpy(l, st->sl, b);
    if (dinv) memcpy(dinv, st->sdinv, b);
    if (g_top) memcpy(g_top, st->g_top, b);
    if (f_top) memcpy(f_top, st->f_top, b);
}

/* ------------------------------------------------------------------------------------------ modal form */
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

static int modal_setup(ds_stepper *st, ds_error *e) {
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

static void modal_kernel(ds_stepper *st, long n_steps, const double *omega_seq, long n_om, const double *wob_seq,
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
        if (((long)sc[DS_I_N] & (DS_FLUSH_EVERY - 1)) == 0) flush_tiny(st);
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
        if (has_bit) tb = friction(om_b + (vp0 + vp1), sig, wob, fr, &mode);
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

/* ------------------------------------------------------------------------------------------ well and contact */
int ds_stepper_set_well(ds_stepper *st, const ds_well *w, ds_error *e) {
    if (st->modal) return fail(e, "modal", 1.0, "wall contact needs the tridiagonal form (modal = 0)");
    double *Sd = (double *)malloc(2 * (size_t)st->nf * sizeof(double));
    if (!Sd) return fail(e, "n_nodes", (double)st->n_nodes, "out of memory");
    iteration_matrix(st, Sd, Sd + st->nf);
    ds_contact *ct = ds__contact_new(w, st->n_nodes, st->off, Sd, Sd + st->nf, st->f_top, e);
    free(Sd);
    if (!ct) return DS_ERR;
    if (st->ct) {   /* a second well replaces the first: the fingerprint restarts from the stepper's own */
        ds__contact_free(st->ct);
        st->fingerprint = st->fingerprint_plain;
    }
    st->fingerprint_plain = st->fingerprint;
    st->ct = ct;
    st->fingerprint = ds__contact_fingerprint(ct, st->fingerprint);
    ds_stepper_reset(st, SC(st)[DS_I_OMEGA0]);
    return DS_OK;
}

int ds_has_well(const ds_stepper *st) { return st->ct != NULL; }
double ds_hook_load(const ds_stepper *st) {
    return st->ct ? ds__contact_hook_load(st->ct, SC(st)[DS_I_WOB]) : 0.0;
}
double ds_contact_torque(const ds_stepper *st) { return st->ct ? SC(st)[DS_N_SCALARS + DS_IC_TORQUE] : 0.0; }
int ds_stuck_contact_nodes(const ds_stepper *st) { return st->ct ? (int)SC(st)[DS_N_SCALARS + DS_IC_STUCK] : 0; }
double ds_contact_dissipated(const ds_stepper *st) { return st->ct ? SC(st)[DS_N_SCALARS + DS_IC_DISS] : 0.0; }
long ds_contact_iterations(const ds_stepper *st) { return st->ct ? (long)ds__contact_count(st->ct, 0) : 0; }
long ds_contact_iterations_max(const ds_stepper *st) { return st->ct ? (long)ds__contact_count(st->ct, 1) : 0; }
double ds_contact_iterations_total(const ds_stepper *st) { return st->ct ? ds__contact_count(st->ct, 2) : 0.0; }
double ds_contact_steps(const ds_stepper *st) { return st->ct ? ds__contact_count(st->ct, 3) : 0.0; }
void ds_contact_node_torques(const ds_stepper *st, double *out) {
    if (st->ct) ds__contact_torques(st->ct, out, st->n_nodes);
    else memset(out, 0, (size_t)st->n_nodes * sizeof(double));
}
void ds_contact_node_bounds(const ds_stepper *st, double *t_static, double *t_kinetic) {
    if (st->ct) {
        ds__contact_bounds(st->ct, t_static, t_kinetic, st->n_nodes);
        return;
    }
    memset(t_static, 0, (size_t)st->n_nodes * sizeof(double));
    memset(t_kinetic, 0, (size_t)st->n_nodes * sizeof(double));
}

/* ------------------------------------------------------------------------------------------ section slots */

int ds_section_slots(const ds_section *slots, const double *contact_diameter, int n_slots, int max_nodes,
                     ds_error *e) {
    char name[64];
    int used = 0;
    long nodes = 1;
    while (used < n_slots && slots[used].length != 0.0) used++;
    for (int i = used; i < n_slots; i++)
        if (slots[i].length != 0.0) {
            snprintf(name, sizeof name, "sections[%d].length", used);
            return -fail(e, name, slots[used].length, "an unused slot (length 0) above a used one: the sections "
                        "must fill the slots from the top without a gap");
        }
    if (used == 0) return -fail(e, "sections[0].length", 0.0, "at least one section is needed (length > 0)");
    for (int i = 0; i < used; i++) {
        if (check_section(&slots[i], i, e)) return -1;
        double c = contact_diameter ? contact_diameter[i] : 0.0;
        snprintf(name, sizeof name, "sections[%d].contact_diameter", i);
        if (!isfin(c) || (c != 0.0 && c < slots[i].outer_diameter))
            return -fail(e, name, c, "must be >= the section's outer diameter (0: equal to it)");
        nodes += slots[i].elements;
        if (nodes > max_nodes) {
            char why[160];
            snprintf(why, sizeof why, "the mesh would have %ld or more nodes, more than the limit of %d nodes "
                     "(%d elements)", nodes, max_nodes, max_nodes - 1);
            snprintf(name, sizeof name, "sections[%d].elements", i);
            return -fail(e, name, (double)slots[i].elements, why);
        }
    }
    return used;
}

/* ------------------------------------------------------------------------------------------ virtual sensors */

int ds_sensor(const ds_stepper *st, double depth, double *speed, double *torque, ds_error *e) {
    const double *pos = st->pos;
    int n = st->n_nodes;
    double x = pos[0] - depth;   /* distance above the bit */
    if (!isfin(depth) || depth < 0.0 || x < 0.0) {
        char why[128];
        snprintf(why, sizeof why, "a measured depth must lie on the string: 0 <= depth <= %.17g m", pos[0]);
        return fail(e, "sensor_depth", depth, why);
    }
    int lo = 0, hi = n - 1;   /* pos decreases from the top: find the element [lo, lo + 1] holding x */
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (pos[mid] >= x) lo = mid; else hi = mid;
    }
    double w = (pos[lo] - x) / (pos[lo] - pos[lo + 1]);
    *speed = (1.0 - w) * node_speed(st, lo) + w * node_speed(st, lo + 1);
    *torque = st->kel[lo] * (node_angle(st, lo) - node_angle(st, lo + 1));
    return DS_OK;
}
