/* ds_stepper: the stepper (construction, accessors, the tridiagonal kernel, the step, virtual sensors).
 * See dscore.h.
 *
 * The trapezoidal rule in velocity form (Moreau-Jean with theta = 1/2).  Over one step h,
 * with v_bar = (v_n + v_{n+1})/2 and u_{n+1} = u_n + h v_bar,
 *     M (v_{n+1} - v_n) = h (F_bar - C v_bar - K (u_n + u_{n+1})/2)
 * F_bar: step average of the boundary forces (set-valued bit friction, motor torque).  Per step one
 * LDL' tridiagonal sweep pair with S = M + h/2 C + h^2/4 K (factorised once) and a scalar friction
 * problem solved exactly from v_bit = v_pred - sigma T_b, sigma = h [S^-1]_NN.
 * C99, libm only, no global state, no allocation in ds_stepper_advance.
 */
#include "ds_internal.h"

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

/* S = M + theta h C + theta^2 h^2 K on the free rows (theta = 1/2: M + h/2 C + h^2/4 K) */
void ds__iteration_matrix(const ds_stepper *st, double *Sd, double *So) {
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
    ds__iteration_matrix(st, Sd, So);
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
    if (modal && ds__modal_setup(st, e)) {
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

/* relative value at free node i; even and odd modes summed apart, in the order modal_sensor sums them, so a sensor
 * on a node equals the node's value exactly */
static double modal_node(const ds_stepper *st, const double *coord, int i) {
    const int nf = st->nf;
    const double *ph = st->phi + (size_t)i * nf;
    double s0 = 0.0, s1 = 0.0;
    int k;
    for (k = 0; k + 1 < nf; k += 2) {
        s0 += ph[k] * coord[k];
        s1 += ph[k + 1] * coord[k + 1];
    }
    if (k < nf) s0 += ph[k] * coord[k];
    return s0 + s1;
}
/* ds_sensor between free nodes i and i + 1 in the modal form: both rows in one pass, in four independent sums
 * (speed (1 - w) v_i + w v_{i+1}, torque k (u_i - u_{i+1}); a sensor is read after every communication step) */
static void modal_sensor(const ds_stepper *st, int i, double w, double *speed, double *torque) {
    const int nf = st->nf;
    const double *a = st->phi + (size_t)i * nf, *b = a + nf, *q = U(st), *v = V(st);
    double sv0 = 0.0, sv1 = 0.0, su0 = 0.0, su1 = 0.0, wa = 1.0 - w;
    int k;
    for (k = 0; k + 1 < nf; k += 2) {
        sv0 += (wa * a[k] + w * b[k]) * v[k];
        sv1 += (wa * a[k + 1] + w * b[k + 1]) * v[k + 1];
        su0 += (a[k] - b[k]) * q[k];
        su1 += (a[k + 1] - b[k + 1]) * q[k + 1];
    }
    if (k < nf) {
        sv0 += (wa * a[k] + w * b[k]) * v[k];
        su0 += (a[k] - b[k]) * q[k];
    }
    *speed = SC(st)[DS_I_OMEGA0] + (sv0 + sv1);
    *torque = st->kel[i + 1] * (su0 + su1);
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

/* subnormals to 0 every DS_FLUSH_EVERY steps (why: ds_internal.h) */
void ds__flush_tiny(ds_stepper *st) {
    double *x = st->state;
    long n = 2L * st->nf;
    for (long i = 0; i < n; i++)
        if (fabs(x[i]) < DS_FLUSH_BELOW) x[i] = 0.0;
}

/* ---- the kernel */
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
        if (((long)sc[DS_I_N] & (DS_FLUSH_EVERY - 1)) == 0) ds__flush_tiny(st);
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
            ds__top top = {ds__top_law, &ti, 0.0, 0.0, 0.0, 0.0, 0.0};
            tb = ds__contact_solve(ct, y, v, sl, sdinv, cth, h, wob, has_bit ? ds__friction : NULL, fr, &mode,
                                   motor ? &top : NULL);
            if (motor) ds__topdrive_step(&ti, top.p0, top.pn, top.c00, top.cb0, top.cbb, &to);   /* the final face's */
        } else if (motor == 0) {
            if (has_bit) tb = ds__friction(s_last_free - cth * v[last], sig_bit, wob, fr, &mode);
        } else {
            top_in ti = {td, sc, ks, omega_in, v[0], h, wob, load + string_meas * sc[DS_I_TSURF], has_bit, fr};
            ds__topdrive_step(&ti, dot_top - v[0], s_last_free - v[last], h * g_top[0], h * g_top[last], sig_bit, &to);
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
        ds__modal_kernel(st, n_steps, omega, n_omega, wob, n_wob);
    else
        advance_kernel(st, n_steps, omega, n_omega, wob, n_wob, load, n_load);
    if (st->ct && ds__contact_failed(st->ct))
        return fail(e, "contact", ds__contact_count(st->ct, 0), "the wall-contact solve did not finish within its "
                    "bound of face solves (a defect: please report the case)");
    return DS_OK;
}

int ds_stepper_advance_sampled(ds_stepper *st, long n_samples, long k, const double *omega, const double *wob,
                               const double *load, double *block, ds_error *e) {
    /* exactly n_samples - 1 calls of ds_stepper_advance of k steps each (inputs offset by k per call), the live
     * state after u copied into a row of block after each: the per-sample loop of the recording, in C */
    if (n_samples < 1) return fail(e, "n_samples", (double)n_samples, "must be >= 1");
    if (k < 1) return fail(e, "steps_per_sample", (double)k, "must be >= 1");
    if (!block) return fail(e, "block", 0.0, "no output block");
    long w = ds_state_size(st) - st->nf;
    const double *live = st->state + st->nf;
    memcpy(block, live, (size_t)w * sizeof(double));
    for (long i = 1; i < n_samples; i++) {
        long o = (i - 1) * k;
        if (ds_stepper_advance(st, k, omega + o, k, wob + o, k, load + o, k, e)) return DS_ERR;
        memcpy(block + i * w, live, (size_t)w * sizeof(double));
    }
    return DS_OK;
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
    if (st->modal && lo > 0 && !(lo + 1 == n - 1 && SC(st)[DS_I_MODE] == 0.0)) {
        modal_sensor(st, lo - 1, w, speed, torque);   /* both nodes free, the bit not held */
        return DS_OK;
    }
    *speed = (1.0 - w) * node_speed(st, lo) + w * node_speed(st, lo + 1);
    *torque = st->kel[lo] * (node_angle(st, lo) - node_angle(st, lo + 1));
    return DS_OK;
}
