/* DrillingSystem: the top drive and the finite-element drill string in one core stepper (the core's motor mode:
 * the top drive's inertia and PI controller at node 0 of the string), the monolithic truth of the TopDrive +
 * DrillString co-simulation.  Glue only: the string is DrillString's (fe_string.h), the top drive TopDrive's
 * (topdrive_model.h); no model equation lives here (see readme.md). */
#include "model_variables.h"

#define DS_SENSORS N_sensor_depth
#define DS_MODEL_EXTRA double sensor_depth[DS_SENSORS]; ds_topdrive td;
#define DS_TOP_DRIVEN   /* model_step and the scalar outputs are this file's */
#include "fe_string.h"
#include "topdrive_model.h"

ds_model *model_new(const double *val, double t0, ds_error *e)
{
    ds_model *m = model_alloc(val[VR_h], e);
    if (!m) return NULL;
    topdrive_params(val, &m->td);
    return fe_string_new(m, val, t0, &m->td, e);   /* the tridiagonal form: the modal one needs a prescribed top */
}

/* the set-point drives the top drive; the string's surface torque loads it inside the stepper (no external load) */
int model_step(ds_model *m, long n, const double *val, ds_error *e)
{
    const double load = 0.0;
    return ds_stepper_advance(m->st, n, &val[VR_speed_setpoint], 1, &val[VR_wob], 1, &load, 1, e);
}

void model_scalar_outputs(const ds_model *m, double *val)
{
    string_scalar_outputs(m, val);
    topdrive_outputs(m, val, VR_quill_speed);
}
