/* What every model of this package shares: it is one dscore stepper.  Included once per FMU, by its
 * models/<Model>/model.c, which defines DS_MODEL_EXTRA (extra members of ds_model, may be empty) before.
 * Defines the model.h functions that only pass the stepper through (free, h, state get/set/size,
 * finiteness); the model's own file builds the stepper and maps inputs and outputs. */
#ifndef DS_STEPPER_MODEL_H
#define DS_STEPPER_MODEL_H

#include <stdlib.h>
#include <string.h>

#include "model.h"

#ifndef DS_MODEL_EXTRA
#define DS_MODEL_EXTRA
#endif

struct ds_model {
    ds_stepper *st;   /* the core's stepper (owns a copy of the chain) */
    double h;         /* internal step [s] */
    DS_MODEL_EXTRA
};

/* a new model around a stepper (NULL stays NULL, with e filled by the core) */
static ds_model *model_wrap(ds_model *m, ds_stepper *st)
{
    if (!st) {
        free(m);
        return NULL;
    }
    m->st = st;
    return m;
}

static ds_model *model_alloc(double h, ds_error *e)
{
    ds_model *m = (ds_model *)calloc(1, sizeof *m);
    if (!m) {
        strcpy(e->message, "out of memory");
        return NULL;
    }
    m->h = h;
    return m;
}

void model_free(ds_model *m)
{
    if (!m) return;
    ds_stepper_free(m->st);
    free(m);
}

double model_h(const ds_model *m) { return m->h; }
int model_n_nodes(const ds_model *m) { return ds_n_nodes(m->st); }

int model_state_finite(const ds_model *m)
{
    const double *x = ds_state_data((ds_stepper *)m->st);
    long i, n = ds_state_size(m->st);
    double acc = 0.0;
    for (i = 0; i < n; i++) acc += x[i] * 0.0;   /* 0 when every entry is finite, NaN otherwise */
    return acc == 0.0;
}

long model_state_size(const ds_model *m) { return ds_state_size(m->st); }
void model_state_get(const ds_model *m, double *out) { ds_state_get(m->st, out); }

/* the core's state is [u (n_free), v (n_free), scalars (DS_N_SCALARS), contact scalars of a well] (dscore.h) */
double model_state_steps(const ds_model *m, const double *in)
{
    return in[2 * ds_n_free(m->st) + DS_I_N];
}

int model_state_set(ds_model *m, const double *in, ds_error *e)
{
    ds_error scratch;
    return ds_state_set(m->st, in, e ? e : &scratch);
}

#endif
