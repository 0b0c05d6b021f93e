/* What the drill-string models (DrillString, DrillStringLumped, DrillingSystem) share: the bit friction from their
 * parameters, the string outputs (DrillString, DrillingSystem: the virtual sensors, DS_SENSORS; DrillStringLumped:
 * node_speed) and, for the models whose top speed is the input rotary_speed, the inputs rotary_speed and wob.
 * Included by their model.c after model_variables.h; a model with sensors defines DS_MODEL_EXTRA (its sensor
 * depths) before, a model with a top drive (DrillingSystem) defines DS_TOP_DRIVEN and its own model_step and
 * outputs. */
#ifndef DS_STRING_MODEL_H
#define DS_STRING_MODEL_H

#include "stepper_model.h"

static void string_friction(const double *val, ds_friction *fr)
{
    fr->mu_static = val[VR_mu_static];
    fr->mu_kinetic = val[VR_mu_kinetic];
    fr->decay = val[VR_gamma];
    fr->bit_radius = val[VR_bit_radius];
    fr->friction_speed = (int)val[VR_friction_speed];
}

/* the string's scalar outputs after the last step */
static void string_scalar_outputs(const ds_model *m, double *val)
{
    const ds_stepper *st = m->st;
    val[VR_bit_speed] = ds_bit_speed(st);
    val[VR_bit_torque] = ds_bit_torque(st);
    val[VR_surface_torque] = ds_surface_torque(st);
    val[VR_twist] = ds_twist(st);
    val[VR_bit_mode] = (double)ds_bit_mode(st);
    val[VR_energy_dissipated] = ds_dissipated(st);
#ifdef VR_hook_load
    val[VR_hook_load] = ds_hook_load(st);
    val[VR_contact_torque] = ds_contact_torque(st);
    val[VR_stuck_contact_nodes] = (double)ds_stuck_contact_nodes(st);
#endif
}

#ifndef DS_TOP_DRIVEN
int model_step(ds_model *m, long n, const double *val, ds_error *e)
{
    const double load = 0.0;
    return ds_stepper_advance(m->st, n, &val[VR_rotary_speed], 1, &val[VR_wob], 1, &load, 1, e);
}

void model_scalar_outputs(const ds_model *m, double *val) { string_scalar_outputs(m, val); }

void model_calculated(double *val) { (void)val; }
#endif

/* the array outputs, written when a host reads one (the sensors cost O(n) each in the modal form) */
void model_outputs(const ds_model *m, double *val)
{
    model_scalar_outputs(m, val);
#ifdef DS_SENSORS
    {
        int k;
        for (k = 0; k < DS_SENSORS; k++)   /* the depths were checked when the model was built */
            ds_sensor(m->st, m->sensor_depth[k], &val[VR_sensor_speed + k], &val[VR_sensor_torque + k], NULL);
    }
#endif
#ifdef VR_node_speed
    ds_node_speeds(m->st, &val[VR_node_speed]);
#endif
#ifdef VR_node_contact_torque
    ds_contact_node_torques(m->st, &val[VR_node_contact_torque]);
#endif
}

#endif
