/* The finite-element string of DrillString's parameters, shared by DrillString and DrillingSystem: the section
 * slots (FMI 2.0: section[k].*, a slot of length 0 unused; FMI 3.0: the arrays section.* of n_sections entries and
 * node_speed of n_nodes), Rayleigh damping, mass matrix with the point inertias (point_inertia[k].*, inertia 0
 * unused), bit friction, the well, the virtual sensors' depths, and the
 * core's stepper of it (prescribed top speed, or driven by a top drive).  Glue only: every equation is in dscore.
 * The well: the hole and the profile well.*, or survey stations: FMI 2.0 the text well.survey (read at
 * fmi2SetString into the value slots VS_survey, model_set_string), FMI 3.0 the arrays survey.* of n_stations
 * entries (0: the profile); the wall contact needs the tridiagonal form.  Included by the model.c after
 * model_variables.h, with DS_SENSORS and DS_MODEL_EXTRA (the sensor depths) defined. */
#ifndef DS_FE_STRING_H
#define DS_FE_STRING_H

#include <math.h>
#include <stdio.h>

#include "ds_well.h"
#include "string_model.h"

#ifdef VR_n_sections
#define N_SLOTS(val) ((int)(val)[VR_n_sections])   /* FMI 3.0: the current size of the section arrays */
#else
#define N_SLOTS(val) N_section_length              /* FMI 2.0: every slot; unused ones have length 0 */
#endif

static int refuse(ds_error *e, const char *variable, double value, const char *message)
{
    snprintf(e->variable, sizeof e->variable, "%s", variable);
    e->value = value;
    snprintf(e->message, sizeof e->message, "%s", message);
    return -1;
}

/* the used sections of the slots (s: N_section_length entries): their number, or -1 with e filled */
static int string_sections(const double *val, ds_section *s, ds_error *e)
{
    double contact[N_section_length];
    int k, used, n_slots = N_SLOTS(val);
    for (k = 0; k < n_slots; k++) {
        s[k].length = val[VR_section_length + k];
        s[k].outer_diameter = val[VR_section_outer_diameter + k];
        s[k].inner_diameter = val[VR_section_inner_diameter + k];
        s[k].density = val[VR_section_density + k];
        s[k].shear_modulus = val[VR_section_shear_modulus + k];
        s[k].elements = (int)val[VR_section_elements + k];
        contact[k] = val[VR_section_contact_diameter + k];
    }
    used = ds_section_slots(s, contact, n_slots, DSI_MAX_NODES, e);
#ifdef VR_n_sections
    if (used >= 0 && used < n_slots) {
        char name[64];
        snprintf(name, sizeof name, "sections[%d].length", used);
        return refuse(e, name, 0.0, "must be > 0: each of the n_sections sections needs a length");
    }
    if (used >= 0 && ds_fe_n_nodes(s, used) != (int)val[VR_n_nodes]) {
        char why[160];
        snprintf(why, sizeof why, "must equal 1 + the sum of section.elements = %d (the size of node_speed)",
                 ds_fe_n_nodes(s, used));
        return refuse(e, "n_nodes", val[VR_n_nodes], why);
    }
#endif
    return used;
}

/* the sensor depths into m, each checked on the string (ds_sensor); DS_ERR naming sensors[k].depth */
static int string_sensors(ds_model *m, const double *val, ds_error *e)
{
    int k;
    for (k = 0; k < DS_SENSORS; k++) {
        double speed, torque;
        m->sensor_depth[k] = val[VR_sensor_depth + k];
        if (ds_sensor(m->st, m->sensor_depth[k], &speed, &torque, e)) {
            char name[64];
            snprintf(name, sizeof name, "sensors[%d].depth", k);
            snprintf(e->variable, sizeof e->variable, "%s", name);
            return DS_ERR;
        }
    }
    return DS_OK;
}

/* the point inertias of the used slots (inertia not 0) onto the assembled chain c with the Rayleigh alpha, slot by
 * slot (the core's arithmetic in the slots' order); DS_ERR naming point_inertias[k].<field> (k 0-based, as the
 * sections and sensors: the variable table maps it to the slot's FMU name) */
static int string_point_inertias(ds_chain *c, const double *val, double alpha, ds_error *e)
{
    int k;
    for (k = 0; k < N_point_inertia_depth; k++) {
        const double *depth = &val[VR_point_inertia_depth + k], *inertia = &val[VR_point_inertia_inertia + k];
        if (*inertia != 0.0 && ds_chain_add_point_inertias(c, 1, depth, inertia, alpha, e)) {
            const char *field = strncmp(e->variable, "point_inertia.", 14) == 0 ? e->variable + 14 : NULL;
            if (field) {
                char name[64];
                snprintf(name, sizeof name, "point_inertias[%d].%.16s", k, field);
                snprintf(e->variable, sizeof e->variable, "%s", name);
            }
            return DS_ERR;
        }
    }
    return DS_OK;
}

/* a core error on the survey stations as this FMU names them: FMI 2.0 "well.survey: station k md" (k 1-based),
 * "well.survey: survey line k", "well.survey: stations" (their count); FMI 3.0 "survey.md[k]" (the array element,
 * 1-based) and "n_stations" for too few stations */
static void survey_variable(ds_error *e)
{
    char field[32], name[64];
    unsigned k;
    if (strncmp(e->variable, "survey", 6) != 0) return;
    if (sscanf(e->variable, "survey.%31[a-z][%u]", field, &k) == 2) {
#ifdef VS_survey
        snprintf(name, sizeof name, "well.survey: station %u %s", k + 1, field);
#else
        snprintf(name, sizeof name, "survey.%s[%u]", field, k + 1);
#endif
    } else {
#ifdef VS_survey
        snprintf(name, sizeof name, "well.survey: %.48s", strcmp(e->variable, "survey") == 0 ? "stations" : e->variable);
#else
        snprintf(name, sizeof name, "%s", strcmp(e->variable, "survey") == 0 ? "n_stations" : e->variable);
#endif
    }
    snprintf(e->variable, sizeof e->variable, "%s", name);
}

#ifdef VS_survey
/* an empty text (blanks only): no survey, the profile */
static int blank(const char *text)
{
    for (; *text; text++)
        if (*text != ' ' && *text != '\t' && *text != '\r' && *text != '\n') return 0;
    return 1;
}

int model_set_string(double *val, const char *text, ds_error *e)
{
    double st[3 * DSI_SURVEY_STATIONS];
    int n = 0, k;
    if (!blank(text) &&
        ds_well_parse_survey(text, DSI_SURVEY_STATIONS, st, st + DSI_SURVEY_STATIONS, st + 2 * DSI_SURVEY_STATIONS, &n,
                             e)) {
        if (strcmp(e->variable, "survey") == 0 && e->value > DSI_SURVEY_STATIONS)
            snprintf(e->message, sizeof e->message, "more than %d stations (the FMU's limit)", DSI_SURVEY_STATIONS);
        survey_variable(e);   /* every parse error names "survey ..." (a line, a station, the count) */
        return DS_ERR;
    }
    val[VS_survey] = (double)n;
    for (k = 0; k < DSI_SURVEY_STATIONS; k++) {   /* unused slots 0: equal texts give equal values */
        val[VS_survey + 1 + k] = k < n ? st[k] : 0.0;
        val[VS_survey + 1 + DSI_SURVEY_STATIONS + k] = k < n ? st[DSI_SURVEY_STATIONS + k] : 0.0;
        val[VS_survey + 1 + 2 * DSI_SURVEY_STATIONS + k] = k < n ? st[2 * DSI_SURVEY_STATIONS + k] : 0.0;
    }
    return DS_OK;
}
#endif

/* the survey stations in val (FMI 2.0: those of the text well.survey; FMI 3.0: the arrays survey.*): their number
 * (0: none, the profile), or -1 with e filled */
static int well_stations(const double *val, const double **md, const double **inc, const double **azi, ds_error *e)
{
#ifdef VS_survey
    double n = val[VS_survey];
    *md = &val[VS_survey + 1];
#else
    double n = val[VR_n_stations];
    *md = &val[VR_survey_md];
#endif
    *inc = *md + DSI_SURVEY_STATIONS;
    *azi = *inc + DSI_SURVEY_STATIONS;
    if (!(n >= 0.0 && n <= DSI_SURVEY_STATIONS && n == floor(n)))   /* a state's values (a set checks them) */
        return refuse(e, "n_stations", n, "the number of survey stations must be a whole number 0 .. the limit");
    return (int)n;
}

/* the stepper's form from solver_form (0 auto, 1 tridiagonal, 2 modal), as drillstring.model.parameters.solver_modal
 * (the pythonfmu FMUs') decides: the modal form carries friction at the bit only with a prescribed top speed, so auto
 * takes it up to DSI_MODAL_AUTO_MAX_NODES nodes in a vertical well (w) without a top drive (td), and modal is refused
 * where it cannot apply (-1, e naming solver_form) */
static int string_modal(const double *val, int n_nodes, const ds_well *w, const ds_topdrive *td, ds_error *e)
{
    int i, form = (int)val[VR_solver_form], deviated = 0;
    for (i = 0; i < n_nodes; i++) deviated |= w->inclination[i] != 0.0;
    if (form == 2 && (deviated || td))
        return refuse(e, "solver_form", 2.0, td ? "modal: the modal form needs a prescribed top speed (use auto or "
                      "tridiagonal with a top drive)" : "modal: the modal form needs a vertical well (use auto or "
                      "tridiagonal in a deviated well)");
    if (deviated || td) return 0;
    return form == 2 || (form == 0 && n_nodes <= DSI_MODAL_AUTO_MAX_NODES);
}

/* the well of the parameters in val at the nodes of the string s (ds_well_string) into w, its arrays in *mem
 * (6 n doubles, the caller frees them; NULL on refusal); *n_stations: the survey's stations (0: the profile);
 * DS_ERR with e naming the FMU variable */
static int string_well(const ds_section *s, int n_sec, const double *val, ds_well *w, double **mem, int *n_stations,
                       ds_error *e)
{
    ds_hole hole = {val[VR_well_mud_density], val[VR_well_shoe_depth], val[VR_well_mu_static_cased],
                    val[VR_well_mu_kinetic_cased], val[VR_well_mu_static_open], val[VR_well_mu_kinetic_open]};
    ds_well_profile prof = {val[VR_well_kickoff_depth], val[VR_well_build_rate], val[VR_well_hold_inclination],
                            val[VR_well_azimuth], val[VR_well_drop_depth], val[VR_well_drop_rate],
                            val[VR_well_final_inclination]};
    double pmd[DS_PROFILE_STATIONS], pinc[DS_PROFILE_STATIONS], pazi[DS_PROFILE_STATIONS], contact[N_section_length];
    double length = 0.0, *a;
    const double *md, *inc, *azi;
    int k, n = ds_fe_n_nodes(s, n_sec), ns = well_stations(val, &md, &inc, &azi, e);
    *mem = NULL;
    if ((*n_stations = ns) < 0) return DS_ERR;
    for (k = 0; k < n_sec; k++) {
        length += s[k].length;   /* in the order of the Python core's StringGeometry.length */
        contact[k] = val[VR_section_contact_diameter + k];
    }
    if (ns == 0) {
        if (ds_well_profile_stations(&prof, length, pmd, pinc, pazi, &ns, e)) return DS_ERR;
        md = pmd;
        inc = pinc;
        azi = pazi;
    }
    if (!(a = (double *)malloc((6 * (size_t)n) * sizeof(double)))) return refuse(e, "n_nodes", n, "out of memory");
    if (ds_well_string(s, n_sec, contact, &hole, ns, md, inc, azi, a, a + n, a + 2 * n, a + 3 * n, a + 4 * n,
                       a + 5 * n, e)) {
        free(a);
        survey_variable(e);
        return DS_ERR;
    }
    w->inclination = a;
    w->azimuth = a + n;
    w->weight = a + 2 * n;
    w->radius = a + 3 * n;
    w->mu_static = a + 4 * n;
    w->mu_kinetic = a + 5 * n;
    *mem = a;
    return DS_OK;
}

/* the string of the parameters in val, in its well, as m's stepper, its top driven by td (NULL: the top speed
 * prescribed), in the form string_modal gives; m (from model_alloc) is returned, or freed and NULL with e filled */
static ds_model *fe_string_new(ds_model *m, const double *val, double t0, const ds_topdrive *td, ds_error *e)
{
    ds_section s[N_section_length];
    ds_friction fr;
    ds_chain c;
    ds_options opt;
    ds_well w;
    double alpha, beta, *mem, *well_mem;
    int n, n_sec, n_stations, modal;
    if ((n_sec = string_sections(val, s, e)) < 0) return model_wrap(m, NULL);
    if (val[VR_damping_from_ratio] != 0.0) {
        if (ds_rayleigh_from_ratio(val[VR_xi], val[VR_omega_i], val[VR_omega_j], &alpha, &beta, e))
            return model_wrap(m, NULL);
    } else {
        alpha = val[VR_rayleigh_alpha];
        beta = val[VR_rayleigh_beta];
    }
    n = ds_fe_n_nodes(s, n_sec);
    if (string_well(s, n_sec, val, &w, &well_mem, &n_stations, e)) return model_wrap(m, NULL);
    if ((modal = string_modal(val, n, &w, td, e)) < 0) {
        free(well_mem);
        return model_wrap(m, NULL);
    }
    mem = (double *)malloc(6 * (size_t)n * sizeof(double));
    if (!mem) {
        free(well_mem);
        strcpy(e->message, "out of memory");
        return model_wrap(m, NULL);
    }
    c.n_nodes = n;
    c.m_diag = mem;
    c.m_off = mem + n;
    c.c_diag = mem + 2 * n;
    c.c_off = mem + 3 * n;
    c.k_el = mem + 4 * n;
    c.positions = mem + 5 * n;
    if (ds_fe_assemble(s, n_sec, val[VR_lumped_mass] != 0.0 ? DS_MASS_LUMPED : DS_MASS_CONSISTENT, alpha, beta, &c,
                       e) || string_point_inertias(&c, val, alpha, e)) {
        free(mem);
        free(well_mem);
        return model_wrap(m, NULL);
    }
    string_friction(val, &fr);
    opt.theta = 0.5;
    opt.modal = modal;
    m = model_wrap(m, ds_stepper_new_opt(&c, &fr, td, m->h, t0, &opt, e));   /* the stepper copies the chain */
    free(mem);
    if (m && ds_stepper_set_well(m->st, &w, e)) {   /* copies the arrays */
        survey_variable(e);
        model_free(m);
        m = NULL;
    }
    if (m && string_sensors(m, val, e)) {
        model_free(m);
        m = NULL;
    }
    free(well_mem);
    return m;
}

#endif
