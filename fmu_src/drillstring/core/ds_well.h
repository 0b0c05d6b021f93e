/* ds_well: the well path and the contact of the string with the borehole wall (part of dscore).
 *
 * C99, libm only, no global state.  SI units, angles in rad.  The string's top (node 0) is at measured
 * depth 0, node i at the measured depth of its distance from the top.
 *
 * * Well path: survey stations (measured depth, inclination, azimuth) interpolated to any depth by minimum
 *   curvature (ds_well_min_curvature), or a parametric J/S profile turned into stations
 *   (ds_well_profile_stations).
 * * Soft-string normal forces (Johancsik, Dawson & Friesen 1984, SPE 11380), per element e from the bit up:
 *       F_n = sqrt((F_t dAzi sin(inc_mean))^2 + (F_t dInc + W sin(inc_mean))^2),  F_t,top = F_t + W cos(inc_mean)
 *   F_t: axial tension at the element's lower end (-WOB at the bit); W: buoyed weight of the element,
 *   rho A L g (1 - rho_mud / rho); inc_mean, dInc = inc_top - inc_bottom, dAzi: mean inclination and the
 *   changes over the element (rotating string: no axial friction).  The static hook load is F_t at node 0.
 * * Contact torque bounds: element e carries mu r F_n (r = contact diameter / 2, mu of the cased hole above
 *   the casing shoe, of the open hole below; by the element's mid depth), lumped half to each of its nodes;
 *   the halves that fall on the driven top node and on the bit node go to their neighbour, so the contact
 *   acts on the interior nodes 1 .. N-1 and the bit keeps its own law.
 * * The step (ds_stepper_set_well, contact solve): at every interior node the set-valued law
 *       stuck (speed exactly 0):  |T_i| <= mu_s r N_i;   sliding:  T_i = mu_k r N_i sgn(speed_i)
 *   solved together with the bit's law (core/README.md: the active-set method and its iterations).
 */
#ifndef DS_WELL_H
#define DS_WELL_H

#include "dscore.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DS_GRAVITY 9.80665        /* standard gravity [m/s2] */
#define DS_N_CONTACT 3            /* state scalars after the stepper's DS_N_SCALARS when a well is set */
enum { DS_IC_DISS = 0, DS_IC_TORQUE, DS_IC_STUCK };   /* contact work, total contact torque, stuck nodes */

/* the hole: mud and wall friction (cased above the shoe, open hole below) */
typedef struct {
    double mud_density, shoe_depth;
    double mu_static_cased, mu_kinetic_cased, mu_static_open, mu_kinetic_open;
} ds_hole;

/* parametric profile in one vertical plane: vertical to kickoff_depth, build at build_rate [rad/m] to
 * hold_inclination, hold; drop_rate > 0: from drop_depth drop at drop_rate to final_inclination */
typedef struct {
    double kickoff_depth, build_rate, hold_inclination, azimuth, drop_depth, drop_rate, final_inclination;
} ds_well_profile;

#define DS_PROFILE_STATIONS 6     /* most stations ds_well_profile_stations writes */

/* the well seen by the string's elements (arrays top -> bit, caller-owned) */
typedef struct {
    const double *inclination, *azimuth;   /* n_nodes: at the nodes [rad] */
    const double *weight;                  /* n_nodes - 1: buoyed weight of each element [N] */
    const double *radius;                  /* n_nodes - 1: contact radius [m] */
    const double *mu_static, *mu_kinetic;  /* n_nodes - 1: wall friction coefficients */
} ds_well;

/* minimum curvature: inclination, azimuth, true vertical depth, north, east at n_points measured depths
 * (any order, within [md[0], md[n_stations - 1]]); stations with increasing md, 0 <= inc <= pi */
DS_API int ds_well_min_curvature(int n_stations, const double *md, const double *inc, const double *azi,
                                 int n_points, const double *md_points, double *inc_out, double *azi_out,
                                 double *tvd, double *north, double *east, ds_error *e);
/* survey text: one station per line, "md inclination azimuth" in m and degrees (the usual survey listing),
 * separated by blanks, tabs, commas or semicolons; '#' starts a comment; blank lines are skipped; a line
 * "units m rad rad" before the first station gives the angles in rad ("units m deg deg": the default).  Writes at most
 * capacity stations (inc, azi in rad) and their number; refuses a line that is not three numbers (naming
 * "survey line <k>") and more stations than capacity; the stations are then checked as by ds_well_min_curvature */
DS_API int ds_well_parse_survey(const char *text, int capacity, double *md, double *inc, double *azi, int *n_out,
                                ds_error *e);
/* the profile's stations up to md_end (at least 2, at most DS_PROFILE_STATIONS); *n_out their number */
DS_API int ds_well_profile_stations(const ds_well_profile *p, double md_end, double *md, double *inc,
                                    double *azi, int *n_out, ds_error *e);
/* per-element buoyed weight, contact radius and wall friction of a string in a hole; contact_diameter per
 * section (NULL or a value 0: the outer diameter) */
DS_API int ds_well_elements(const ds_section *s, int n_sections, const double *contact_diameter,
                            const ds_hole *hole, double *weight, double *radius, double *mu_static,
                            double *mu_kinetic, ds_error *e);
/* everything a string's mesh needs in a surveyed well: inclination and azimuth at its nodes (n_nodes =
 * ds_fe_n_nodes) and the element arrays of ds_well_elements; the survey must start at md 0 and reach the
 * string's length (refused naming survey.md otherwise).  Fill a ds_well with these arrays for the stepper. */
DS_API int ds_well_string(const ds_section *s, int n_sections, const double *contact_diameter, const ds_hole *hole,
                          int n_stations, const double *md, const double *inc, const double *azi,
                          double *inclination, double *azimuth, double *weight, double *radius, double *mu_static,
                          double *mu_kinetic, ds_error *e);
DS_API int ds_well_check(const ds_well *w, int n_nodes, ds_error *e);
/* tension at the nodes (n_nodes, from the bit up; tension[0] is the static hook load) and the normal
 * force of each element (n_nodes - 1) at this weight on bit */
DS_API int ds_well_forces(const ds_well *w, int n_nodes, double wob, double *tension, double *normal,
                          ds_error *e);

/* the stepper in a well (tridiagonal form, prescribed top speed or the top drive; the modal form takes a vertical
 * well, which has no wall contact, for its hook load): copies the well, computes the
 * forces at each new weight on bit (no allocation in the step), resets the state (top speed kept); the state grows
 * by DS_N_CONTACT scalars.  A well without contact (vertical, or mu 0) leaves the step as it was. */
DS_API int    ds_stepper_set_well(ds_stepper *st, const ds_well *w, ds_error *e);
DS_API int    ds_has_well(const ds_stepper *st);
DS_API double ds_hook_load(const ds_stepper *st);            /* static hook load at the last step's wob [N] */
DS_API double ds_contact_torque(const ds_stepper *st);       /* total wall contact torque of the last step */
DS_API int    ds_stuck_contact_nodes(const ds_stepper *st);  /* contact nodes stuck after the last step */
DS_API double ds_contact_dissipated(const ds_stepper *st);   /* work of the contact torques since reset [J] */
DS_API long   ds_contact_iterations(const ds_stepper *st);   /* face solves of the last step's contact solve */
DS_API long   ds_contact_iterations_max(const ds_stepper *st);  /* the most in one step since set_well */
DS_API double ds_contact_iterations_total(const ds_stepper *st); /* face solves since set_well (all steps) */
DS_API double ds_contact_steps(const ds_stepper *st);          /* steps with contact since set_well */
/* per node (n_nodes, top -> bit; 0 at the top and the bit): the last step's contact torques, and the static /
 * kinetic bounds mu r N at the last step's wob */
DS_API void   ds_contact_node_torques(const ds_stepper *st, double *out);
DS_API void   ds_contact_node_bounds(const ds_stepper *st, double *t_static, double *t_kinetic);

/* ---- internal (the stepper's files <-> ds_well.c) */
typedef struct ds_contact ds_contact;
typedef double (*ds__bit_law)(double v_pred, double sigma, double wob, const double *fr, double *mode);
/* the top drive's coupling in motor mode: its law gives the step-average motor torque and the torque on bit for
 * the responses of the quill speed (p0 + c00 T_m - cb0 T_b) and of the bit speed (pn + cb0 T_m - cbb T_b); the
 * solve leaves the final face's responses here (the stepper re-runs the law on them for its controller state) */
typedef struct {
    void (*law)(const void *ctx, double p0, double pn, double c00, double cb0, double cbb, double *tm_avg,
                double *tb, double *mode);
    const void *ctx;
    double p0, pn, c00, cb0, cbb;
} ds__top;
/* off: 1 prescribed top (free rows = nodes 1 .. n-1), 0 motor (free rows = nodes 0 .. n-1); s_diag, s_off: S on
 * the free rows; f_top = L^-1 e_0 of the stepper (motor mode) */
ds_contact *ds__contact_new(const ds_well *w, int n_nodes, int off, const double *s_diag, const double *s_off,
                            const double *f_top, ds_error *e);
void   ds__contact_free(ds_contact *ct);
int    ds__contact_active(ds_contact *ct, double wob);    /* forces at this wob; 1 if any contact */
double ds__contact_solve(ds_contact *ct, double *y, const double *v, const double *sl, const double *sdinv,
                         double cth, double h, double wob, ds__bit_law bit, const double *fr, double *mode,
                         ds__top *top /* NULL: prescribed top */);
void   ds__contact_finish(ds_contact *ct, double *v, double *sc_contact, double th_h);
double ds__contact_hook_load(const ds_contact *ct, double wob);
double ds__contact_count(const ds_contact *ct, int which);   /* 0 last step, 1 max, 2 total, 3 steps */
int    ds__contact_failed(const ds_contact *ct);
int    ds__fail(ds_error *e, const char *variable, double value, const char *message);   /* dscore.c */
unsigned long long ds__fnv1a(unsigned long long h, const void *data, size_t n);           /* dscore.c */
void   ds__contact_torques(const ds_contact *ct, double *out, int n_nodes);
void   ds__contact_bounds(const ds_contact *ct, double *ts, double *tk, int n_nodes);
unsigned long long ds__contact_fingerprint(const ds_contact *ct, unsigned long long h);

#ifdef __cplusplus
}
#endif
#endif /* DS_WELL_H */
