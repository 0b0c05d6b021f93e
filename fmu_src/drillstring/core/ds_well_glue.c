/* ds_well_glue: the stepper's side of the well and the wall contact (ds_stepper_set_well and the contact
 * outputs); the well path and the contact solve themselves are in ds_well.c.  See dscore.h and ds_well.h. */
#include "ds_internal.h"

int ds_stepper_set_well(ds_stepper *st, const ds_well *w, ds_error *e) {
    if (st->modal)   /* a vertical well has no wall contact (F_n = 0 at every wob): its hook load only */
        for (int i = 0; i < st->n_nodes; i++)
            if (w->inclination[i] != 0.0)
                return fail(e, "modal", 1.0, "wall contact needs the tridiagonal form (modal = 0): the modal form "
                            "takes a vertical well only");
    double *Sd = (double *)malloc(2 * (size_t)st->nf * sizeof(double));
    if (!Sd) return fail(e, "n_nodes", (double)st->n_nodes, "out of memory");
    ds__iteration_matrix(st, Sd, Sd + st->nf);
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
