/* TopDrive: the top-drive motor (quill inertia, the speed controller of ds_controller.h: PI with torque limit and
 * anti-windup, torque feedback through a band-pass on load_torque, VFD lag, encoder filter) as a native FMU.  Glue only: parameters and inputs -> dscore (ds_topdrive_gains, stepper with the motor
 * at node 0 of a one-node chain); no model equation lives here (see readme.md). */
#include "model_variables.h"

#define DS_MODEL_EXTRA ds_topdrive td;   /* its parameters: the gains in use are calculated from them */
#include "stepper_model.h"

static void topdrive(const double *val, ds_topdrive *td)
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

ds_model *model_new(const double *val, double t0, ds_error *e)
{
    double zero[1] = {0.0};
    ds_chain c;
    ds_model *m = model_alloc(val[VR_h], e);
    if (!m) return NULL;
    topdrive(val, &m->td);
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

static void gains(const ds_topdrive *td, double *val)
{
    double kp = 0.0, ki = 0.0;
    ds_error e;
    if (ds_topdrive_gains(td, &kp, &ki, &e)) kp = ki = 0.0;
    val[VR_kp_used] = kp;
    val[VR_ki_used] = ki;
}

void model_outputs(const ds_model *m, double *val)
{
    const ds_stepper *st = m->st;
    val[VR_rotary_speed] = ds_rotary_speed(st);
    val[VR_motor_torque] = ds_motor_torque(st);
    val[VR_setpoint_error] = ds_setpoint_error(st);
    gains(&m->td, val);
}

void model_scalar_outputs(const ds_model *m, double *val) { model_outputs(m, val); }

void model_calculated(double *val)
{
    ds_topdrive td;
    topdrive(val, &td);
    gains(&td, val);
}
