/* dscore: the one C core of the drill-string model (torsional stick-slip).
 *
 * C99, libm only, no global state, no allocation inside ds_stepper_advance.  All quantities SI.
 * Functions return DS_OK (0) on success and DS_ERR (nonzero) on refusal, filling a ds_error
 * (variable name, value, message) -- they never print and never abort.  A refused call leaves
 * every object it was given unchanged.
 *
 * Contract: this header (names are never removed or renamed; additions are marked "addition" below);
 * fmu_src/drillstring/core/README.md describes its users, docs/core_api.md the Python API built on it.
 */
#ifndef DSCORE_H
#define DSCORE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(_WIN32) && defined(DS_BUILD_DLL)
#define DS_API __declspec(dllexport)
#else
#define DS_API
#endif

#define DS_OK 0
#define DS_ERR 1
#define DS_SERIAL_VERSION 1u       /* addition: version written by ds_serialize */

typedef struct { char variable[64]; double value; char message[256]; } ds_error;

typedef struct {            /* one uniform tubular section, top to bit */
    double length, outer_diameter, inner_diameter, density, shear_modulus;  /* m, m, m, kg/m3, Pa */
    int elements;           /* >= 1 */
} ds_section;

enum { DS_MASS_CONSISTENT = 0, DS_MASS_LUMPED = 1, DS_MASS_MIXED = 2 };
enum { DS_FRICTION_ANGULAR = 0, DS_FRICTION_SLIP_RATE = 1 };

typedef struct {            /* full-node tridiagonal chain, nodes 0..N from the top; caller-owned arrays */
    int n_nodes;
    double *m_diag, *m_off, *c_diag, *c_off, *k_el, *positions;  /* N+1, N, N+1, N, N, N+1 */
} ds_chain;

/* decay: gamma in s/rad (angular) or s/m (slip_rate, multiplied by bit_radius internally) */
typedef struct { double mu_static, mu_kinetic, decay, bit_radius; int friction_speed; } ds_friction;

typedef struct {
    double inertia, motor_inertia, gear_ratio;
    int soft;                          /* the controller (ds_controller.h): 0 stiff, 1 soft (soft_speed), 2 soft_torque,
                                        * 3 z_torque */
    double kp, ki;                     /* used when kp_given / ki_given */
    int kp_given, ki_given;
    double torque_limit, lag, pipe_impedance, stick_slip_frequency, stiff_bandwidth, bearing_damping;
    /* additions (ds_controller.h): encoder filter t_enc [s] (0: none); torque feedback Z [rad/(N.m.s)] (used when
     * torque_feedback_given, else 1/pipe_impedance for z_torque and 0 otherwise); band-pass t_hp, t_lp [s] */
    double encoder_lag, torque_feedback;
    int torque_feedback_given;
    double highpass_time, lowpass_time;
} ds_topdrive;

typedef struct { double J_p, J_c, J_b, k_p, c_p, c_b, pipe_length, collar_length; } ds_lumped;

/* ---------------------------------------------------------------- model equations */
DS_API int ds_rayleigh_from_ratio(double xi, double omega_i, double omega_j, double *alpha, double *beta,
                                  ds_error *e);
DS_API int ds_fe_n_nodes(const ds_section *s, int n_sections);               /* sum(elements) + 1; -1 if bad */
DS_API int ds_fe_assemble(const ds_section *s, int n_sections, int mass, double alpha, double beta,
                          ds_chain *out, ds_error *e);
DS_API int ds_lumped_params(const ds_section *pipe, const ds_section *collars, double c_hat, ds_lumped *out,
                            ds_error *e);
DS_API int ds_lumped_assemble(const ds_lumped *p, ds_chain *out, ds_error *e);  /* 5 nodes */
DS_API int ds_topdrive_gains(const ds_topdrive *td, double *kp, double *ki, ds_error *e);

/* additions */
DS_API double ds_section_polar_moment(const ds_section *s);        /* pi/32 (D^4 - d^4) [m^4] */
DS_API double ds_topdrive_total_inertia(const ds_topdrive *td);    /* inertia + gear_ratio^2 motor_inertia */
DS_API int ds_friction_check(const ds_friction *fr, ds_error *e);  /* parameter validation */
DS_API double ds_friction_max_slope(const ds_friction *fr, double wob); /* (mu_s-mu_c) gamma R_b W */
DS_API int ds_topdrive_check(const ds_topdrive *td, ds_error *e);  /* parameter validation */
DS_API int ds_chain_check(const ds_chain *c, ds_error *e);         /* finite arrays, n_nodes >= 1 */
/* LDL' of a symmetric tridiagonal matrix (diag n, off n-1): l[0] = 0, l[i] = off[i-1]/d[i-1];
 * refuses NaN / inf / non-positive pivots, naming variable and the pivot value */
DS_API int ds_ldl_tridiagonal(int n, const double *diag, const double *off, double *l, double *d,
                              const char *variable, ds_error *e);

/* ---------------------------------------------------------------- the stepper
 * trapezoidal velocity form with exact set-valued bit friction */
typedef struct ds_stepper ds_stepper;   /* opaque */
DS_API ds_stepper *ds_stepper_new(const ds_chain *sys, const ds_friction *fr /* NULL: no bit */,
                                  const ds_topdrive *td /* NULL: node 0 speed prescribed */,
                                  double h, double t0, ds_error *e);   /* NULL on refusal, e filled */
DS_API void ds_stepper_free(ds_stepper *st);
DS_API void ds_stepper_reset(ds_stepper *st, double rotary_speed);   /* non-finite speed -> 0 (check before) */
DS_API int  ds_stepper_check_wob(ds_stepper *st, double wob, ds_error *e);   /* step condition for this wob */
DS_API int  ds_stepper_advance(ds_stepper *st, long n_steps,
                               const double *omega, long n_omega,   /* rotary speed or speed set-point per step, */
                               const double *wob, long n_wob,       /* element min(k, n-1) used at step k */
                               const double *load, long n_load, ds_error *e);
/* n_samples - 1 calls of ds_stepper_advance of k steps (omega, wob, load: (n_samples - 1) k values each, element
 * (i - 1) k + j at step j of call i); row 0 of block and row i after call i: the live state after u ([v, scalars],
 * ds_state_size - n_free doubles per row), exactly what reading ds_state_data after each call gives */
DS_API int  ds_stepper_advance_sampled(ds_stepper *st, long n_samples, long k, const double *omega,
                                       const double *wob, const double *load, double *block, ds_error *e);
/* outputs (after the last step) */
DS_API double ds_time(const ds_stepper *st);            /* t0 + n h */
DS_API long   ds_step_count(const ds_stepper *st);
DS_API double ds_bit_speed(const ds_stepper *st);
DS_API double ds_bit_torque(const ds_stepper *st);
DS_API int    ds_bit_mode(const ds_stepper *st);        /* -1 backward, 0 stuck, 1 forward */
DS_API double ds_surface_torque(const ds_stepper *st);
DS_API double ds_rotary_speed(const ds_stepper *st);
DS_API double ds_twist(const ds_stepper *st);
DS_API double ds_dissipated(const ds_stepper *st);
DS_API double ds_motor_torque(const ds_stepper *st);
DS_API double ds_setpoint_error(const ds_stepper *st);
DS_API int    ds_saturated(const ds_stepper *st);
DS_API int    ds_n_nodes(const ds_stepper *st);
DS_API void   ds_node_speeds(const ds_stepper *st, double *out);   /* n_nodes values, top -> bit */
DS_API void   ds_node_angles(const ds_stepper *st, double *out);
typedef struct { double input_work, load_work, damping_dissipated, friction_dissipated,
                 kinetic, strain, balance_residual; } ds_energy;
DS_API void   ds_energy_get(const ds_stepper *st, ds_energy *out);
/* complete hidden state, bit for bit: [u (n_free), v (n_free), scalars (DS_N_SCALARS)] */
DS_API long   ds_state_size(const ds_stepper *st);                  /* number of doubles */
DS_API void   ds_state_get(const ds_stepper *st, double *out);
DS_API int    ds_state_set(ds_stepper *st, const double *in, ds_error *e);   /* atomic: refused -> unchanged */
/* serialisation: header (magic, version, n_nodes, motor, has_bit, h, parameter fingerprint), body, checksum */
DS_API size_t ds_serialized_size(const ds_stepper *st);
DS_API int    ds_serialize(const ds_stepper *st, unsigned char *buf, size_t size, ds_error *e);
DS_API int    ds_deserialize(ds_stepper *st, const unsigned char *buf, size_t size, ds_error *e);  /* atomic */

/* additions ------------------------------------------------------------------------------------ */
#define DS_N_SCALARS 19
/* indices into the scalar part of the state (the former Python kernel's layout, plus DS_I_DNUM) */
enum { DS_I_N = 0, DS_I_THETA0, DS_I_OMEGA0, DS_I_TBIT, DS_I_MODE, DS_I_TSURF, DS_I_WIN, DS_I_DDAMP,
       DS_I_DFRIC, DS_I_TM, DS_I_XI, DS_I_TMAVG, DS_I_WLOAD, DS_I_ERR, DS_I_TSAT, DS_I_WOB, DS_I_SAT, DS_I_E0,
       DS_I_DNUM };
/* scheme options.  theta = 1/2 (default, ds_stepper_new): the trapezoidal rule, energy-conserving, which
 * leaves modes with omega h >> 1 undamped (spectral radius -> 1) and lets the bit chatter between stick
 * and slip on single steps at fine meshes.  theta in (1/2, 1]: the theta-method u_{n+1} = u_n + h v_t,
 * v_t = (1-theta) v_n + theta v_{n+1}, with numerical damping ratio ~ (theta - 1/2) omega h / 2 for
 * omega h << 1 and spectral radius (1-theta)/theta for omega h -> infinity; the dissipated energy
 * (theta - 1/2)(dv' M dv + h^2 v_t' K v_t) per step is booked exactly (ds_numerical_dissipated).
 * Prescribed top speed only (refused with the top drive). */
typedef struct {
    double theta;
    int modal;   /* 1: modal form (addition): Rayleigh damping diagonalises with M and K, per mode a 2x2 affine
                  * update plus the rank-one bit and top terms, the friction still solved exactly; needs a
                  * prescribed top speed and a bit.  Setup O(n^2) (Sturm bisection + inverse iteration),
                  * memory n^2 doubles; node outputs O(n^2) per call.  0: tridiagonal LDL' form */
} ds_options;
DS_API ds_stepper *ds_stepper_new_opt(const ds_chain *sys, const ds_friction *fr, const ds_topdrive *td,
                                      double h, double t0, const ds_options *opt /* NULL: theta 1/2 */, ds_error *e);
DS_API double ds_theta(const ds_stepper *st);
DS_API int    ds_is_modal(const ds_stepper *st);
DS_API double ds_modal_frequency(const ds_stepper *st, int k);  /* omega_k [rad/s] of the modal form, -1 otherwise */
DS_API double ds_numerical_dissipated(const ds_stepper *st);   /* J, 0 for theta = 1/2 */
DS_API int    ds_n_free(const ds_stepper *st);          /* free DOFs: n_nodes - 1 (prescribed) or n_nodes (motor) */
DS_API double *ds_state_data(ds_stepper *st);           /* the live state block [u, v, sc] (ds_state_size doubles);
                                                           for zero-copy bindings: writes bypass validation */
DS_API double ds_sigma_bit(const ds_stepper *st);       /* h [S^-1]_NN, the bit's compliance over a step */
DS_API double ds_kinetic_energy(const ds_stepper *st);
DS_API double ds_strain_energy(const ds_stepper *st);
/* count of single-step stick/slip alternations in a bit-mode sequence: steps k with
 * mode[k-1] != mode[k] and mode[k+1] != mode[k] (a mode held for exactly one step) */
DS_API long   ds_count_single_step_alternations(const int *mode, long n);
DS_API const char *ds_version(void);
/* per-element arrays of the FE mesh: k_el (element stiffness G I / L_e), m_el (element inertia rho I L_e),
 * le (element length), positions (N+1 node distances above the bit); sizes from ds_fe_n_nodes */
DS_API int ds_fe_mesh(const ds_section *s, int n_sections, double *k_el, double *m_el, double *le, double *positions,
                      ds_error *e);
/* copy of the stepper's full system (with the top-drive inertia and bearing damping at node 0 in motor
 * mode); out arrays sized for ds_n_nodes */
DS_API void ds_stepper_chain(const ds_stepper *st, ds_chain *out);
/* LDL' factors of S on the free rows (l[0] = 0), 1/diag(D), g_top = S^-1 e_0, f_top = L^-1 e_0 (each n_free);
 * any pointer may be NULL */
DS_API void ds_stepper_factors(const ds_stepper *st, double *l, double *dinv, double *g_top, double *f_top);

/* addition: an FMU's fixed section slots.  Slot i is used when its length is not 0; the used slots fill the
 * slots from the top without a gap; each used one passes the section checks, its contact diameter (tool-joint
 * OD; NULL: none given) is 0 (= the outer diameter) or >= the outer diameter, and the mesh has at most max_nodes
 * nodes.  Returns the number of used slots (>= 1), or -1 with e naming sections[i].<field> */
/* point inertias [kg.m2] at measured depths [m] from the top added to an assembled chain (positions set): split
 * between the two nodes of each one's element by linear interpolation, with alpha * inertia on the damping diagonal;
 * refuses an inertia <= 0 or a depth off the string, naming point_inertia.<field> */
DS_API int ds_chain_add_point_inertias(ds_chain *c, int n_points, const double *depth, const double *inertia,
                                       double alpha, ds_error *e);
DS_API int ds_section_slots(const ds_section *slots, const double *contact_diameter, int n_slots, int max_nodes,
                            ds_error *e);
/* addition: a virtual sensor at measured depth `depth` from the top [m] (0 <= depth <= string length):
 * speed interpolated linearly between the two nodes of the element the depth falls in; torque the elastic
 * torque k_e (theta_i - theta_{i+1}) that element transmits (> 0 when the top leads; at a node between two
 * elements, the element below it; at the bit, the last element) */
DS_API int ds_sensor(const ds_stepper *st, double depth, double *speed, double *torque, ds_error *e);

#ifdef __cplusplus
}
#endif
#endif /* DSCORE_H */
