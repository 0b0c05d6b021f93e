/* TopDrive: the top-drive motor (quill inertia, the speed controller of ds_controller.h: PI with torque limit and
 * anti-windup, torque feedback through a band-pass on load_torque, VFD lag, encoder filter) as a native FMU.  Glue
 * only: parameters and inputs -> dscore (topdrive_model.h, shared with DrillingSystem; stepper with the motor at
 * node 0 of a one-node chain); no model equation lives here (see readme.md). */
#include "model_variables.h"

#define DS_MODEL_EXTRA ds_topdrive td;   /* its parameters: the gains in use are calculated from them */
#include "stepper_model.h"
#include "topdrive_model.h"

ds_model *model_new(const double *val, double t0, ds_error *e)
{
    double zero[1] = {0.0};
    ds_chain c;
    ds_model *m = model_alloc(val[VR_h], e);
    if (!m) return NULL;
    topdrive_params(val, &m->td);
    /* one node without inertia of its own: the stepper adds the top drive's inertia and bearing damping */
    c.n_nodes = 1;
    c.m_diag = c.c_diag = c.positions = zero;
    c.m_off = c.c_off = c.k_el = zero;
    return model_wrap(m, ds_stepper_new(&c, NULL, &m->td, m->h, t0, e));
}

int model_step(ds_model *m, long n, const double *val, ds_error *e)
{
    const double wob = 0.0;
    return ds_stepper_advance(m->st, n, &val[VR_speed_setpoint], 1, &wob, 1, &val[VR_load_torque], 1, e);
}

void model_outputs(const ds_model *m, double *val) { topdrive_outputs(m, val, VR_rotary_speed); }

void model_scalar_outputs(const ds_model *m, double *val) { model_outputs(m, val); }
