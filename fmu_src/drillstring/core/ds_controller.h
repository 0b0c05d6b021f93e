/* ds_controller: the top drive's speed controller (addition to dscore.h).
 *
 * One common form covers the controllers (ds_topdrive.soft holds the DS_TD_* code):
 *
 *     e   = w_set - w_meas - Z BP(s) tau_meas,      BP(s) = s / ((s + 1/t_hp)(1 + t_lp s))
 *     T_c = kp e + ki int e dt                       (clamped at +-torque_limit; the integral stops: anti-windup)
 *     t_vfd dT_m/dt = T_c - T_m                      (the drive's lag, ds_topdrive.lag; 0: none)
 *     t_enc dw_meas/dt = w - w_meas                  (the speed encoder's filter; 0: none)
 *
 * tau_meas is the measured string torque: the load input of a stepper without a string (the TopDrive FMU), the
 * string's surface torque of the last step plus the load with a string (motor mode).  Defaults per controller
 * (zeta = pipe_impedance, J the total inertia, w_s = 2 pi stick_slip_frequency), each overridden when given:
 *   stiff        kp = J w_c, ki = kp w_c / 5 (w_c = stiff_bandwidth)    Z = 0
 *   soft_speed   kp = zeta, ki = w_s^2 J                                 Z = 0
 *   soft_torque  kp = 4 zeta, ki = w_s^2 J                               Z = 0
 *   z_torque     kp = 100 zeta, ki = 5 J [1/s^2]                         Z = 1/zeta
 * The impedance the string sees at the quill (torque resisting the string per quill speed, tau = -C w):
 *   C(s) = (J s + c_b + V K E) / (1 + V K Z BP),  K = kp + ki/s, V = 1/(1 + t_vfd s), E = 1/(1 + t_enc s). */
#ifndef DS_CONTROLLER_H
#define DS_CONTROLLER_H

#include "dscore.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { DS_TD_STIFF = 0, DS_TD_SOFT_SPEED = 1, DS_TD_SOFT_TORQUE = 2, DS_TD_Z_TORQUE = 3 };

/* the controller in use: gains, torque feedback and filters (everything the step needs besides the inertia) */
typedef struct { double kp, ki, z, t_vfd, t_enc, t_hp, t_lp; } ds_controller;

DS_API int ds_topdrive_controller(const ds_topdrive *td, ds_controller *out, ds_error *e);
/* C(i omega) of the controller, the filters and the top-drive inertia and bearing damping [N.m.s/rad] */
DS_API int ds_topdrive_impedance(const ds_topdrive *td, double omega, double *re, double *im, ds_error *e);

/* ---- internal (dscore.c <-> ds_controller.c) */
/* state scalars of the filters (after the contact scalars) when the encoder filter or the torque feedback is on */
#define DS_N_CTRL 3
enum { DS_IK_WMEAS = 0, DS_IK_XHP, DS_IK_YBP };   /* measured speed, high-pass's inner state, band-pass output */
/* the stepper's controller block: kp, ki, torque_limit, lag, total inertia (the former layout), z, t_enc, t_hp,
 * t_lp */
#define DS_TD_N 9
void ds__controller_block(const ds_controller *c, const ds_topdrive *td, double *block);
int  ds__controller_has_state(const double *block);
/* a first-order lag tau y' = u - y over one step h (trapezoidal rule): y1 = a + b u1 */
void ds__lag_affine(double tau, double h, double y0, double u0, double *a, double *b);
/* the band-pass BP(s) over one step with its input u held (sample and hold): updates x_hp (the high-pass's
 * low-pass state) and y (the output) */
void ds__bandpass_step(const double *block, double h, double u, double *x_hp, double *y);

#ifdef __cplusplus
}
#endif
#endif /* DS_CONTROLLER_H */
