/* ds_mesh: the string's model equations: sections (checks, polar moment), the FE mesh and its assembly,
 * the lumped model, Rayleigh damping, the chain check, the LDL' factorisation of a tridiagonal matrix and the
 * section slots of the FMUs.  See dscore.h. */
#include "ds_internal.h"

int ds_rayleigh_from_ratio(double xi, double omega_i, double omega_j, double *alpha, double *beta, ds_error *e) {
    if (check_finite(e, "xi", xi)) return DS_ERR;
    if (!(xi > 0.0 && xi < 1.0)) return fail(e, "xi", xi, "damping ratio must satisfy 0 < xi < 1");
    if (check_positive(e, "omega_i", omega_i) || check_positive(e, "omega_j", omega_j)) return DS_ERR;
    if (omega_i == omega_j) return fail(e, "omega_j", omega_j, "must differ from omega_i");
    *alpha = xi * 2.0 * omega_i * omega_j / (omega_i + omega_j);
    *beta = xi * 2.0 / (omega_i + omega_j);
    return DS_OK;
}

double ds_section_polar_moment(const ds_section *s) {
    return DS_PI / 32.0 * (pow(s->outer_diameter, 4.0) - pow(s->inner_diameter, 4.0));
}

static int check_section(const ds_section *s, int i, ds_error *e) {
    char name[64];
#define SEC_NAME(field) (snprintf(name, sizeof name, "sections[%d]." field, i), name)
    if (check_positive(e, SEC_NAME("length"), s->length)) return DS_ERR;
    if (check_positive(e, SEC_NAME("outer_diameter"), s->outer_diameter)) return DS_ERR;
    if (check_nonneg(e, SEC_NAME("inner_diameter"), s->inner_diameter)) return DS_ERR;
    if (s->inner_diameter >= s->outer_diameter)
        return fail(e, SEC_NAME("inner_diameter"), s->inner_diameter, "must be smaller than outer_diameter");
    if (check_positive(e, SEC_NAME("density"), s->density)) return DS_ERR;
    if (check_positive(e, SEC_NAME("shear_modulus"), s->shear_modulus)) return DS_ERR;
    if (s->elements < 1) return fail(e, SEC_NAME("elements"), (double)s->elements, "must be >= 1");
#undef SEC_NAME
    return DS_OK;
}

int ds_fe_n_nodes(const ds_section *s, int n_sections) {
    long n = 1;
    if (!s || n_sections < 1) return -1;
    for (int i = 0; i < n_sections; i++) {
        if (s[i].elements < 1) return -1;
        n += s[i].elements;
        if (n > 100000000L) return -1;
    }
    return (int)n;
}

int ds_fe_mesh(const ds_section *s, int n_sections, double *k_el, double *m_el, double *le, double *positions,
               ds_error *e) {
    if (!s || n_sections < 1) return fail(e, "sections", (double)n_sections, "at least one section is needed");
    for (int i = 0; i < n_sections; i++)
        if (check_section(&s[i], i, e)) return DS_ERR;
    int n = ds_fe_n_nodes(s, n_sections);
    if (n < 2) return fail(e, "elements", (double)n, "too many elements");
    double total = 0.0;
    for (int i = 0; i < n_sections; i++) total += s[i].length;
    double depth = 0.0;
    int el = 0;
    positions[0] = total - 0.0;
    for (int i = 0; i < n_sections; i++) {
        double I = ds_section_polar_moment(&s[i]);
        double L = s[i].length / s[i].elements;
        double k = s[i].shear_modulus * I / L;
        double m = s[i].density * I * L;
        for (int j = 0; j < s[i].elements; j++, el++) {
            k_el[el] = k;
            m_el[el] = m;
            le[el] = L;
            depth += L;
            positions[el + 1] = total - depth;
        }
    }
    positions[n - 1] = 0.0;
    return DS_OK;
}

int ds_fe_assemble(const ds_section *s, int n_sections, int mass, double alpha, double beta, ds_chain *out,
                   ds_error *e) {
    if (!s || n_sections < 1) return fail(e, "sections", (double)n_sections, "at least one section is needed");
    for (int i = 0; i < n_sections; i++)
        if (check_section(&s[i], i, e)) return DS_ERR;
    if (mass != DS_MASS_CONSISTENT && mass != DS_MASS_LUMPED && mass != DS_MASS_MIXED)
        return fail(e, "mass", (double)mass, "must be 0 (consistent), 1 (lumped) or 2 (mixed)");
    if (check_nonneg(e, "alpha", alpha) || check_nonneg(e, "beta", beta)) return DS_ERR;
    int n = ds_fe_n_nodes(s, n_sections);
    if (!out || out->n_nodes != n)
        return fail(e, "n_nodes", out ? (double)out->n_nodes : -1.0,
                    "chain arrays must be sized for sum(elements) + 1 nodes");
    double *md = out->m_diag, *mo = out->m_off, *cd = out->c_diag, *co = out->c_off, *kel = out->k_el;
    /* element inertias go to c_off and element lengths to c_diag first (both overwritten below) */
    if (ds_fe_mesh(s, n_sections, kel, co, cd, out->positions, e)) return DS_ERR;
    for (int i = 0; i < n; i++) md[i] = 0.0;
    for (int el = 0; el < n - 1; el++) {
        double m = co[el];
        if (mass == DS_MASS_CONSISTENT) {
            md[el] += m / 3.0; md[el + 1] += m / 3.0; mo[el] = m / 6.0;
        } else if (mass == DS_MASS_LUMPED) {
            md[el] += m / 2.0; md[el + 1] += m / 2.0; mo[el] = 0.0;
        } else {
            md[el] += m * 5.0 / 12.0; md[el + 1] += m * 5.0 / 12.0; mo[el] = m / 12.0;
        }
    }
    for (int i = 0; i < n; i++) {
        double kd = (i < n - 1 ? kel[i] : 0.0) + (i > 0 ? kel[i - 1] : 0.0);
        cd[i] = alpha * md[i] + beta * kd;
        if (i < n - 1) co[i] = alpha * mo[i] - beta * kel[i];
    }
    return DS_OK;
}

int ds_lumped_params(const ds_section *pipe, const ds_section *collars, double c_hat, ds_lumped *out, ds_error *e) {
    if (check_section(pipe, 0, e) || check_section(collars, 1, e)) return DS_ERR;
    if (check_nonneg(e, "c_hat", c_hat)) return DS_ERR;
    if (pipe->density != collars->density)
        return fail(e, "sections[1].density", collars->density, "the paper's lumped model assumes one density");
    double rho = pipe->density, G = pipe->shear_modulus;
    double Ip = ds_section_polar_moment(pipe), Ic = ds_section_polar_moment(collars);
    double Lp = pipe->length, Lc = collars->length;
    out->J_p = rho * Ip * (Lp / 4.0);
    out->J_c = rho * Ic * Lc;
    out->J_b = out->J_c + out->J_p / 2.0;
    out->k_p = G * Ip / (Lp / 4.0);
    out->c_p = c_hat * Lp / 4.0;
    out->c_b = c_hat * Lp / 8.0;
    out->pipe_length = Lp;
    out->collar_length = Lc;
    return DS_OK;
}

int ds_lumped_assemble(const ds_lumped *p, ds_chain *out, ds_error *e) {
    const double v[8] = {p->J_p, p->J_c, p->J_b, p->k_p, p->c_p, p->c_b, p->pipe_length, p->collar_length};
    const char *names[8] = {"J_p", "J_c", "J_b", "k_p", "c_p", "c_b", "pipe_length", "collar_length"};
    for (int i = 0; i < 8; i++)
        if (check_finite(e, names[i], v[i])) return DS_ERR;
    if (!out || out->n_nodes != 5) return fail(e, "n_nodes", out ? (double)out->n_nodes : -1.0, "the lumped model has 5 nodes");
    double Lp = p->pipe_length, Lc = p->collar_length;
    const double md[5] = {0.0, p->J_p, p->J_p, p->J_p, p->J_b};
    const double cd[5] = {0.0, p->c_p, p->c_p, p->c_p, p->c_b};
    const double pos[5] = {Lp + Lc, Lc + 0.75 * Lp, Lc + 0.5 * Lp, Lc + 0.25 * Lp, 0.0};
    for (int i = 0; i < 5; i++) {
        out->m_diag[i] = md[i]; out->c_diag[i] = cd[i]; out->positions[i] = pos[i];
        if (i < 4) { out->m_off[i] = 0.0; out->c_off[i] = 0.0; out->k_el[i] = p->k_p; }
    }
    return DS_OK;
}

int ds_chain_check(const ds_chain *c, ds_error *e) {
    if (!c || c->n_nodes < 1) return fail(e, "n_nodes", c ? (double)c->n_nodes : -1.0, "a chain needs at least one node");
    int n = c->n_nodes;
    struct { const char *name; const double *a; int n; } arr[6] = {
        {"m_diag", c->m_diag, n}, {"m_off", c->m_off, n - 1}, {"c_diag", c->c_diag, n},
        {"c_off", c->c_off, n - 1}, {"k_el", c->k_el, n - 1}, {"positions", c->positions, n}};
    for (int k = 0; k < 6; k++) {
        if (!arr[k].a && arr[k].n > 0) return fail(e, arr[k].name, 0.0, "array missing");
        for (int i = 0; i < arr[k].n; i++) {
            if (!isfin(arr[k].a[i])) {
                char name[64];
                snprintf(name, sizeof name, "%s[%d]", arr[k].name, i);
                return fail(e, name, arr[k].a[i], "must be finite");
            }
        }
    }
    return DS_OK;
}

int ds_ldl_tridiagonal(int n, const double *diag, const double *off, double *l, double *d, const char *variable,
                       ds_error *e) {
    char name[64], msg[256];
    for (int i = 0; i < n; i++) {
        double di;
        if (i == 0) {
            l[0] = 0.0;
            di = diag[0];
        } else {
            l[i] = off[i - 1] / d[i - 1];
            di = diag[i] - l[i] * off[i - 1];
        }
        if (!(di > 0.0) || !isfin(di)) {   /* refuses NaN, inf and non-positive pivots */
            snprintf(name, sizeof name, "%s", variable ? variable : "S");
            snprintf(msg, sizeof msg, "iteration matrix is not positive definite: pivot %d of %d is %.17g "
                     "(a node has no inertia, or a non-finite / negative matrix entry)", i, n, di);
            return fail(e, name, di, msg);
        }
        d[i] = di;
    }
    return DS_OK;
}

/* point inertias (a lab rig's disk, a heavy BHA tool) on an assembled chain: each is split between the two nodes of
 * its element by linear interpolation (the FE shape functions; the total inertia and its centre are kept; on a
 * node all of it goes there) onto the mass diagonal, with its alpha share of the Rayleigh damping alpha M + beta K */
int ds_chain_add_point_inertias(ds_chain *c, int n_points, const double *depth, const double *inertia, double alpha,
                                ds_error *e) {
    int n = c->n_nodes;
    const double *pos = c->positions;   /* distance above the bit, decreasing from the top */
    if (n_points < 0) return fail(e, "n_point_inertias", (double)n_points, "must be >= 0");
    if (check_nonneg(e, "alpha", alpha)) return DS_ERR;
    for (int k = 0; k < n_points; k++) {
        if (check_positive(e, "point_inertia.inertia", inertia[k])) return DS_ERR;
        if (!isfin(depth[k]) || depth[k] < 0.0 || depth[k] > pos[0] * (1.0 + 1e-12)) {
            char why[128];
            snprintf(why, sizeof why, "must lie on the string: 0 <= depth <= %.17g m", pos[0]);
            return fail(e, "point_inertia.depth", depth[k], why);
        }
    }
    for (int k = 0; k < n_points; k++) {
        double x = pos[0] - depth[k];
        x = x < 0.0 ? 0.0 : x;
        int lo = 0, hi = n - 1;   /* the element [lo, lo + 1] holding x */
        while (hi - lo > 1) {
            int mid = (lo + hi) / 2;
            if (pos[mid] >= x) lo = mid; else hi = mid;
        }
        double w = n > 1 ? (pos[lo] - x) / (pos[lo] - pos[lo + 1]) : 0.0;
        double d_lo = (1.0 - w) * inertia[k], d_hi = w * inertia[k];
        c->m_diag[lo] += d_lo;
        c->c_diag[lo] += alpha * d_lo;
        if (n > 1) {
            c->m_diag[lo + 1] += d_hi;
            c->c_diag[lo + 1] += alpha * d_hi;
        }
    }
    return DS_OK;
}

int ds_section_slots(const ds_section *slots, const double *contact_diameter, int n_slots, int max_nodes,
                     ds_error *e) {
    char name[64];
    int used = 0;
    long nodes = 1;
    while (used < n_slots && slots[used].length != 0.0) used++;
    for (int i = used; i < n_slots; i++)
        if (slots[i].length != 0.0) {
            snprintf(name, sizeof name, "sections[%d].length", used);
            return -fail(e, name, slots[used].length, "an unused slot (length 0) above a used one: the sections "
                        "must fill the slots from the top without a gap");
        }
    if (used == 0) return -fail(e, "sections[0].length", 0.0, "at least one section is needed (length > 0)");
    for (int i = 0; i < used; i++) {
        if (check_section(&slots[i], i, e)) return -1;
        double c = contact_diameter ? contact_diameter[i] : 0.0;
        snprintf(name, sizeof name, "sections[%d].contact_diameter", i);
        if (!isfin(c) || (c != 0.0 && c < slots[i].outer_diameter))
            return -fail(e, name, c, "must be >= the section's outer diameter (0: equal to it)");
        nodes += slots[i].elements;
        if (nodes > max_nodes) {
            char why[160];
            snprintf(why, sizeof why, "the mesh would have %ld or more nodes, more than the limit of %d nodes "
                     "(%d elements)", nodes, max_nodes, max_nodes - 1);
            snprintf(name, sizeof name, "sections[%d].elements", i);
            return -fail(e, name, (double)slots[i].elements, why);
        }
    }
    return used;
}
