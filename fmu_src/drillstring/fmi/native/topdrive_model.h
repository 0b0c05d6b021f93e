/* What the models with a top drive (TopDrive, DrillingSystem) share: the ds_topdrive of their parameters, the gains
 * in use (calculated parameters kp_used, ki_used) and the top drive's outputs.  Included by their model.c after
 * stepper_model.h, with `ds_topdrive td;` (its parameters) in DS_MODEL_EXTRA.  Glue only: every equation is in
 * dscore (ds_topdrive.c). */
#ifndef DS_TOPDRIVE_MODEL_H
#define DS_TOPDRIVE_MODEL_H

#include <string.h>

#include "model.h"

static void topdrive_params(const double *val, ds_topdrive *td)
{
    memset(td, 0, sizeof *td);
    td->inertia = val[VR_inertia];
    td->motor_inertia = val[VR_motor_inertia];
    td->gear_ratio = val[VR_gear_ratio];
    /* the controller's code (0..3; ds_topdrive_check refuses others by name); the former soft_mode = true with
     * controller 0 (stiff) is soft_speed */
    td->soft = val[VR_controller] != 0.0 ? (int)val[VR_controller] : (val[VR_soft_mode] != 0.0);
    td->kp_given = td->ki_given = td->torque_feedback_given = val[VR_gains_from_mode] == 0.0;
    td->kp = val[VR_kp];
    td->ki = val[VR_ki];
    td->torque_limit = val[VR_torque_limit];
    td->lag = val[VR_lag];
    td->pipe_impedance = val[VR_pipe_impedance];
    td->stick_slip_frequency = val[VR_stick_slip_frequency];
    td->stiff_bandwidth = val[VR_stiff_bandwidth];
    td->bearing_damping = val[VR_bearing_damping];
    td->encoder_lag = val[VR_encoder_lag];
    td->torque_feedback = val[VR_torque_feedback];
    td->highpass_time = val[VR_highpass_time];
    td->lowpass_time = val[VR_lowpass_time];
}

static void topdrive_gains(const ds_topdrive *td, double *val)
{
    double kp = 0.0, ki = 0.0;
    ds_error e;
    if (ds_topdrive_gains(td, &kp, &ki, &e)) kp = ki = 0.0;
    val[VR_kp_used] = kp;
    val[VR_ki_used] = ki;
}

/* the top drive's outputs after the last step: its quill speed into val[vr_speed] */
static void topdrive_outputs(const ds_model *m, double *val, unsigned vr_speed)
{
    const ds_stepper *st = m->st;
    val[vr_speed] = ds_rotary_speed(st);
    val[VR_motor_torque] = ds_motor_torque(st);
    val[VR_setpoint_error] = ds_setpoint_error(st);
    topdrive_gains(&m->td, val);
}

void model_calculated(double *val)
{
    ds_topdrive td;
    topdrive_params(val, &td);
    topdrive_gains(&td, val);
}

#endif
