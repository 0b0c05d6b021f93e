/* DrillString: the paper's finite-element drill string as a native FMU, its string given as section slots.
 * Glue only: parameters and inputs -> dscore (section slots, FE assembly, Rayleigh damping, stepper, virtual
 * sensors); no model equation lives here (see readme.md).  The string and the mesh are parameters: FMI 2.0 has
 * the slots section[k].* (a slot of length 0 is unused), FMI 3.0 the arrays section.* of n_sections entries
 * (structural parameter) and node_speed of n_nodes entries. */
#include <stdio.h>

#include "model_variables.h"

#define DS_SENSORS N_sensor_depth
#define DS_MODEL_EXTRA double sensor_depth[DS_SENSORS];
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

/* the stepper's form from solver_form (0 auto, 1 tridiagonal, 2 modal) and the node count, as
 * drillstring.model.parameters.solver_modal (the pythonfmu FMU's) decides: auto takes the modal form up to
 * DSI_MODAL_AUTO_MAX_NODES nodes.  The modal form carries friction at the bit only: contact along the string (a
 * well) needs the tridiagonal form. */
static int string_modal(const double *val, int n_nodes)
{
    int form = (int)val[VR_solver_form];
    return form == 2 || (form == 0 && n_nodes <= DSI_MODAL_AUTO_MAX_NODES);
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

ds_model *model_new(const double *val, double t0, ds_error *e)
{
    ds_section s[N_section_length];
    ds_friction fr;
    ds_chain c;
    ds_options opt;
    double alpha, beta, *mem;
    int n, n_sec;
    ds_model *m;
    if ((n_sec = string_sections(val, s, e)) < 0) return NULL;
    if (val[VR_damping_from_ratio] != 0.0) {
        if (ds_rayleigh_from_ratio(val[VR_xi], val[VR_omega_i], val[VR_omega_j], &alpha, &beta, e)) return NULL;
    } else {
        alpha = val[VR_rayleigh_alpha];
        beta = val[VR_rayleigh_beta];
    }
    n = ds_fe_n_nodes(s, n_sec);
    mem = (double *)malloc(6 * (size_t)n * sizeof(double));
    if (!mem) {
        strcpy(e->message, "out of memory");
        return NULL;
    }
    c.n_nodes = n;
    c.m_diag = mem;
    c.m_off = mem + n;
    c.c_diag = mem + 2 * n;
    c.c_off = mem + 3 * n;
    c.k_el = mem + 4 * n;
    c.positions = mem + 5 * n;
    if (ds_fe_assemble(s, n_sec, val[VR_lumped_mass] != 0.0 ? DS_MASS_LUMPED : DS_MASS_CONSISTENT, alpha, beta, &c,
                       e) || !(m = model_alloc(val[VR_h], e))) {
        free(mem);
        return NULL;
    }
    string_friction(val, &fr);
    opt.theta = 0.5;
    opt.modal = string_modal(val, n);
    m = model_wrap(m, ds_stepper_new_opt(&c, &fr, NULL, m->h, t0, &opt, e));   /* the stepper copies the chain */
    free(mem);
    if (m && string_sensors(m, val, e)) {
        model_free(m);
        return NULL;
    }
    return m;
}
