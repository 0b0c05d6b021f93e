/* DrillString: the paper's finite-element drill string as a native FMU, its string given as section slots.
 * Glue only: parameters and inputs -> dscore (section slots, FE assembly, Rayleigh damping, stepper, virtual
 * sensors, the well: fe_string.h, shared with DrillingSystem); no model equation lives here (see readme.md).  The
 * string, the mesh and the well are parameters: FMI 2.0 has the slots section[k].* (a slot of length 0 is unused)
 * and the survey text well.survey, FMI 3.0 the arrays section.* of n_sections entries (structural parameter),
 * node_speed of n_nodes entries and survey.* of n_stations entries (0: the profile well.*). */
#include "model_variables.h"

#define DS_SENSORS N_sensor_depth
#define DS_MODEL_EXTRA double sensor_depth[DS_SENSORS];
#include "fe_string.h"

ds_model *model_new(const double *val, double t0, ds_error *e)
{
    ds_model *m = model_alloc(val[VR_h], e);
    return m ? fe_string_new(m, val, t0, NULL, e) : NULL;
}
