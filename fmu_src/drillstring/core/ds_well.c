/* ds_well: the well path, the soft-string normal forces and the set-valued wall contact of the string.
 * See ds_well.h for the equations and core/README.md for the contact solve (method, finiteness, cost).
 * C99, libm only, no global state, no allocation in ds__contact_solve / ds__contact_finish.
 */
#include "ds_well.h"

#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define W_PI 3.141592653589793

static int isfin(double x) { return x - x == 0.0; }

static int indexed(ds_error *e, const char *array, int i, double value, const char *message) {
    char name[64];
    snprintf(name, sizeof name, "%s[%d]", array, i);
    return ds__fail(e, name, value, message);
}

/* ------------------------------------------------------------------------------------------ well path */
static void direction(double inc, double azi, double t[3]) {   /* north, east, down */
    t[0] = sin(inc) * cos(azi);
    t[1] = sin(inc) * sin(azi);
    t[2] = cos(inc);
}

static double dogleg(const double a[3], const double b[3]) {
    double d0 = b[0] - a[0], d1 = b[1] - a[1], d2 = b[2] - a[2];
    double c = 0.5 * sqrt(d0 * d0 + d1 * d1 + d2 * d2);
    return 2.0 * asin(c > 1.0 ? 1.0 : c);
}

/* the minimum-curvature ratio factor 2/b tan(b/2) of an arc with dogleg b (1 for a straight segment) */
static double ratio_factor(double b) { return b < 1e-6 ? 1.0 + b * b / 12.0 : 2.0 / b * tan(0.5 * b); }

/* direction at fraction f of the arc from a to b (dogleg beta): the great-circle interpolation */
static void arc_direction(const double a[3], const double b[3], double beta, double f, double t[3]) {
    double wa = 1.0 - f, wb = f;
    if (beta > 1e-9) {
        wa = sin((1.0 - f) * beta) / sin(beta);
        wb = sin(f * beta) / sin(beta);
    }
    double n = 0.0;
    for (int k = 0; k < 3; k++) {
        t[k] = wa * a[k] + wb * b[k];
        n += t[k] * t[k];
    }
    n = sqrt(n);
    for (int k = 0; k < 3; k++) t[k] /= n;
}

static int check_stations(int n, const double *md, const double *inc, const double *azi, ds_error *e) {
    if (n < 2 || !md || !inc || !azi) return ds__fail(e, "survey", (double)n, "at least two survey stations are needed");
    for (int k = 0; k < n; k++) {
        if (!isfin(md[k])) return indexed(e, "survey.md", k, md[k], "must be finite");
        if (k > 0 && !(md[k] > md[k - 1]))
            return indexed(e, "survey.md", k, md[k], "survey depths must increase from station to station");
        if (!(inc[k] >= 0.0 && inc[k] <= W_PI))
            return indexed(e, "survey.inclination", k, inc[k], "must satisfy 0 <= inclination <= pi rad (180 deg)");
        if (!isfin(azi[k])) return indexed(e, "survey.azimuth", k, azi[k], "must be finite");
    }
    return DS_OK;
}

int ds_well_min_curvature(int n_stations, const double *md, const double *inc, const double *azi, int n_points,
                          const double *md_points, double *inc_out, double *azi_out, double *tvd, double *north,
                          double *east, ds_error *e) {
    if (check_stations(n_stations, md, inc, azi, e)) return DS_ERR;
    for (int k = 0; k + 1 < n_stations; k++) {
        double a[3], b[3];
        direction(inc[k], azi[k], a);
        direction(inc[k + 1], azi[k + 1], b);
        if (dogleg(a, b) > W_PI - 1e-9)
            return indexed(e, "survey.inclination", k + 1, inc[k + 1], "the hole reverses its direction (dogleg 180 deg)");
    }
    for (int p = 0; p < n_points; p++) {
        double m = md_points[p];
        if (!(m >= md[0] && m <= md[n_stations - 1]))
            return indexed(e, "md_points", p, m, "outside the survey (the well path is shorter than the string, "
                           "or the survey does not start at the top)");
    }
    for (int p = 0; p < n_points; p++) {
        double m = md_points[p], pos[3] = {0.0, 0.0, md[0]}, a[3], b[3], t[3];
        int k = 0;
        /* stations before the point's interval: whole arcs */
        while (k + 2 < n_stations && m > md[k + 1]) {
            direction(inc[k], azi[k], a);
            direction(inc[k + 1], azi[k + 1], b);
            double rf = ratio_factor(dogleg(a, b)), dm = md[k + 1] - md[k];
            for (int c = 0; c < 3; c++) pos[c] += 0.5 * dm * (a[c] + b[c]) * rf;
            k++;
        }
        direction(inc[k], azi[k], a);
        direction(inc[k + 1], azi[k + 1], b);
        double beta = dogleg(a, b), f = (m - md[k]) / (md[k + 1] - md[k]);
        arc_direction(a, b, beta, f, t);
        double rf = ratio_factor(f * beta), dm = m - md[k];
        for (int c = 0; c < 3; c++) pos[c] += 0.5 * dm * (a[c] + t[c]) * rf;
        double z = t[2] > 1.0 ? 1.0 : (t[2] < -1.0 ? -1.0 : t[2]);
        if (inc_out) inc_out[p] = acos(z);
        if (azi_out) azi_out[p] = hypot(t[0], t[1]) > 1e-12 ? atan2(t[1], t[0]) : azi[f < 0.5 ? k : k + 1];
        if (north) north[p] = pos[0];
        if (east) east[p] = pos[1];
        if (tvd) tvd[p] = pos[2];
    }
    return DS_OK;
}

int ds_well_parse_survey(const char *text, int capacity, double *md, double *inc, double *azi, int *n_out,
                         ds_error *e) {
    if (!text) return ds__fail(e, "survey", 0.0, "no survey text given");
    int n = 0, line = 0;
    double to_rad = W_PI / 180.0;   /* degrees, unless a first line "units m rad rad" says radians */
    const char *p = text;
    while (*p) {
        const char *end = strchr(p, '\n');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        char buf[512], name[64];
        line++;
        snprintf(name, sizeof name, "survey line %d", line);
        if (len >= sizeof buf) return ds__fail(e, name, (double)len, "line too long (at most 511 characters)");
        memcpy(buf, p, len);
        buf[len] = '\0';
        p += len + (end ? 1 : 0);
        char *hash = strchr(buf, '#');
        if (hash) *hash = '\0';
        const char point = localeconv()->decimal_point[0];   /* strtod reads the host's locale: '.' mapped to it */
        for (char *c = buf; *c; c++) {
            if (*c == ',' || *c == ';' || *c == '\t' || *c == '\r') *c = ' ';
            else if (*c == '.') *c = point;
        }
        double v[3];
        int k = 0;
        char *c = buf;
        while (*c == ' ') c++;
        if (n == 0 && strncmp(c, "units", 5) == 0) {   /* "units m deg deg" (the default) or "units m rad rad" */
            char u[4][16];
            if (sscanf(c, "%15s %15s %15s %15s", u[0], u[1], u[2], u[3]) == 4 && strcmp(u[1], "m") == 0 &&
                strcmp(u[2], u[3]) == 0 && (strcmp(u[2], "deg") == 0 || strcmp(u[2], "rad") == 0)) {
                to_rad = strcmp(u[2], "rad") == 0 ? 1.0 : W_PI / 180.0;
                continue;
            }
            return ds__fail(e, name, 0.0, "a units line must read \"units m deg deg\" or \"units m rad rad\"");
        }
        for (;;) {
            while (*c == ' ') c++;
            if (!*c) break;
            char *stop;
            double x = strtod(c, &stop);
            if (stop == c || k == 3) return ds__fail(e, name, (double)k, "must hold three numbers: md [m], "
                                                     "inclination [deg], azimuth [deg]");
            v[k++] = x;
            c = stop;
        }
        if (k == 0) continue;
        if (k != 3) return ds__fail(e, name, (double)k, "must hold three numbers: md [m], inclination [deg], azimuth [deg]");
        if (n >= capacity) return ds__fail(e, "survey", (double)(n + 1), "more stations than the capacity");
        md[n] = v[0];
        inc[n] = to_rad == 1.0 ? v[1] : v[1] * to_rad;
        azi[n] = to_rad == 1.0 ? v[2] : v[2] * to_rad;
        n++;
    }
    if (check_stations(n, md, inc, azi, e)) return DS_ERR;
    *n_out = n;
    return DS_OK;
}

int ds_well_profile_stations(const ds_well_profile *p, double md_end, double *md, double *inc, double *azi,
                             int *n_out, ds_error *e) {
    double kop = p->kickoff_depth, br = p->build_rate, hold = p->hold_inclination;
    if (!(kop >= 0.0) || !isfin(kop)) return ds__fail(e, "kickoff_depth", kop, "must be finite and >= 0");
    if (!(hold >= 0.0 && hold <= W_PI)) return ds__fail(e, "hold_inclination", hold, "must satisfy 0 <= x <= pi rad");
    if (!isfin(p->azimuth)) return ds__fail(e, "azimuth", p->azimuth, "must be finite");
    if (hold > 0.0 && !(br > 0.0 && isfin(br))) return ds__fail(e, "build_rate", br, "must be finite and > 0");
    if (!(p->drop_rate >= 0.0) || !isfin(p->drop_rate))
        return ds__fail(e, "drop_rate", p->drop_rate, "must be finite and >= 0");
    if (!(md_end > 0.0) || !isfin(md_end)) return ds__fail(e, "md_end", md_end, "must be finite and > 0");
    int n = 0;
#define ADD(m_, i_) (md[n] = (m_), inc[n] = (i_), azi[n] = p->azimuth, n++)
    ADD(0.0, 0.0);
    if (hold > 0.0) {
        if (kop > 0.0) ADD(kop, 0.0);
        double mb = kop + hold / br;
        ADD(mb, hold);
        if (p->drop_rate > 0.0) {
            double fin = p->final_inclination, md_d = p->drop_depth;
            if (!(fin >= 0.0 && fin < hold))
                return ds__fail(e, "final_inclination", fin, "a drop needs 0 <= final_inclination < hold_inclination");
            if (!(md_d >= mb) || !isfin(md_d))
                return ds__fail(e, "drop_depth", md_d, "must lie at or below the end of the build section");
            if (md_d > mb) ADD(md_d, hold);
            ADD(md_d + (hold - fin) / p->drop_rate, fin);
        }
    }
    if (md_end > md[n - 1]) ADD(md_end, inc[n - 1]);
#undef ADD
    *n_out = n;
    return DS_OK;
}

/* ------------------------------------------------------------------------------------------ the string's loads */
int ds_well_elements(const ds_section *s, int n_sections, const double *contact_diameter, const ds_hole *hole,
                     double *weight, double *radius, double *mu_static, double *mu_kinetic, ds_error *e) {
    int n = ds_fe_n_nodes(s, n_sections);
    if (n < 2) return ds__fail(e, "sections", (double)n_sections, "at least one section with elements is needed");
    double *tmp = (double *)malloc((3 * (size_t)(n - 1) + n) * sizeof(double));
    if (!tmp) return ds__fail(e, "n_nodes", (double)n, "out of memory");
    int bad = ds_fe_mesh(s, n_sections, tmp, tmp + (n - 1), tmp + 2 * (n - 1), tmp + 3 * (n - 1), e);
    free(tmp);
    if (bad) return DS_ERR;
    const double rho_m = hole->mud_density, shoe = hole->shoe_depth;
    if (!(rho_m >= 0.0) || !isfin(rho_m)) return ds__fail(e, "mud_density", rho_m, "must be finite and >= 0");
    if (!(shoe >= 0.0) || !isfin(shoe)) return ds__fail(e, "shoe_depth", shoe, "must be finite and >= 0");
    const double mus[2] = {hole->mu_static_cased, hole->mu_static_open};
    const double muk[2] = {hole->mu_kinetic_cased, hole->mu_kinetic_open};
    const char *ns[2] = {"mu_static_cased", "mu_static_open"}, *nk[2] = {"mu_kinetic_cased", "mu_kinetic_open"};
    for (int k = 0; k < 2; k++) {
        if (!(mus[k] >= 0.0) || !isfin(mus[k])) return ds__fail(e, ns[k], mus[k], "must be finite and >= 0");
        if (!(muk[k] >= 0.0) || !isfin(muk[k])) return ds__fail(e, nk[k], muk[k], "must be finite and >= 0");
        if (muk[k] > mus[k]) return ds__fail(e, nk[k], muk[k], "must not exceed the static coefficient");
    }
    for (int i = 0; i < n_sections; i++) {
        double D = s[i].outer_diameter, cd = contact_diameter ? contact_diameter[i] : 0.0;
        if (!isfin(cd) || cd < 0.0 || (cd > 0.0 && cd < D)) {
            char name[64];
            snprintf(name, sizeof name, "sections[%d].contact_diameter", i);
            return ds__fail(e, name, cd, "must be >= the section's outer_diameter (0: the outer diameter)");
        }
        if (!(rho_m < s[i].density)) return ds__fail(e, "mud_density", rho_m, "must be smaller than the string's density");
    }
    double depth = 0.0;
    int el = 0;
    for (int i = 0; i < n_sections; i++) {
        double D = s[i].outer_diameter, d = s[i].inner_diameter, rho = s[i].density;
        double cd = contact_diameter && contact_diameter[i] > 0.0 ? contact_diameter[i] : D;
        double L = s[i].length / s[i].elements, area = 0.25 * W_PI * (D * D - d * d);
        double w = rho * area * L * DS_GRAVITY * (1.0 - rho_m / rho);   /* buoyancy factor 1 - rho_mud / rho */
        for (int j = 0; j < s[i].elements; j++, el++) {
            int open = depth + 0.5 * L >= shoe;
            weight[el] = w;
            radius[el] = 0.5 * cd;
            mu_static[el] = mus[open];
            mu_kinetic[el] = muk[open];
            depth += L;
        }
    }
    return DS_OK;
}

int ds_well_string(const ds_section *s, int n_sections, const double *contact_diameter, const ds_hole *hole,
                   int n_stations, const double *md, const double *inc, const double *azi, double *inclination,
                   double *azimuth, double *weight, double *radius, double *mu_static, double *mu_kinetic,
                   ds_error *e) {
    if (ds_well_elements(s, n_sections, contact_diameter, hole, weight, radius, mu_static, mu_kinetic, e)) return DS_ERR;
    if (check_stations(n_stations, md, inc, azi, e)) return DS_ERR;
    int n = ds_fe_n_nodes(s, n_sections);
    double *tmp = (double *)malloc((3 * (size_t)(n - 1) + n) * sizeof(double));
    if (!tmp) return ds__fail(e, "n_nodes", (double)n, "out of memory");
    double *pos = tmp + 3 * (n - 1);
    ds_fe_mesh(s, n_sections, tmp, tmp + (n - 1), tmp + 2 * (n - 1), pos, NULL);   /* checked above */
    double length = pos[0];
    int bad = DS_OK;
    if (md[0] != 0.0)
        bad = ds__fail(e, "survey.md", md[0], "the first station must be at the string's top (md 0)");
    else if (md[n_stations - 1] < length * (1.0 - 1e-12))
        bad = ds__fail(e, "survey.md", md[n_stations - 1], "the well path is shorter than the string");
    if (!bad) {
        for (int i = 0; i < n; i++) {   /* node depths from the top, within the survey */
            double m = i == n - 1 ? length : length - pos[i];
            pos[i] = m > md[n_stations - 1] ? md[n_stations - 1] : (m < 0.0 ? 0.0 : m);
        }
        bad = ds_well_min_curvature(n_stations, md, inc, azi, n, pos, inclination, azimuth, NULL, NULL, NULL, e);
    }
    free(tmp);
    return bad;
}

int ds_well_check(const ds_well *w, int n_nodes, ds_error *e) {
    if (!w || n_nodes < 2) return ds__fail(e, "n_nodes", (double)n_nodes, "a well needs at least one element");
    if (!w->inclination || !w->azimuth || !w->weight || !w->radius || !w->mu_static || !w->mu_kinetic)
        return ds__fail(e, "well", 0.0, "array missing");
    for (int i = 0; i < n_nodes; i++) {
        if (!(w->inclination[i] >= 0.0 && w->inclination[i] <= W_PI))
            return indexed(e, "inclination", i, w->inclination[i], "must satisfy 0 <= inclination <= pi rad (180 deg)");
        if (!isfin(w->azimuth[i])) return indexed(e, "azimuth", i, w->azimuth[i], "must be finite");
    }
    for (int i = 0; i < n_nodes - 1; i++) {
        if (!(w->weight[i] >= 0.0) || !isfin(w->weight[i]))
            return indexed(e, "weight", i, w->weight[i], "must be finite and >= 0");
        if (!(w->radius[i] > 0.0) || !isfin(w->radius[i]))
            return indexed(e, "radius", i, w->radius[i], "must be finite and > 0");
        if (!(w->mu_static[i] >= 0.0) || !isfin(w->mu_static[i]))
            return indexed(e, "mu_static", i, w->mu_static[i], "must be finite and >= 0");
        if (!(w->mu_kinetic[i] >= 0.0 && w->mu_kinetic[i] <= w->mu_static[i]))
            return indexed(e, "mu_kinetic", i, w->mu_kinetic[i], "must satisfy 0 <= mu_kinetic <= mu_static");
    }
    return DS_OK;
}

/* per element: sin and cos of the mean inclination, the changes of inclination and azimuth (top - bottom) */
static void element_geometry(int n_el, const double *inc, const double *azi, double *si, double *co, double *d_inc,
                             double *d_azi) {
    for (int el = 0; el < n_el; el++) {
        double im = 0.5 * (inc[el] + inc[el + 1]);
        si[el] = sin(im);
        co[el] = cos(im);
        d_inc[el] = inc[el] - inc[el + 1];
        d_azi[el] = remainder(azi[el] - azi[el + 1], 2.0 * W_PI);
    }
}

/* Johancsik's soft-string recursion from the bit up (rotating: dF_t = W cos(inc_mean)) */
static void johancsik(int n_el, const double *si, const double *co, const double *d_inc, const double *d_azi,
                      const double *w, double wob, double *tension, double *normal) {
    double ft = -wob;
    tension[n_el] = ft;
    for (int el = n_el - 1; el >= 0; el--) {
        double a = ft * d_azi[el] * si[el], b = ft * d_inc[el] + w[el] * si[el];
        normal[el] = sqrt(a * a + b * b);
        ft += w[el] * co[el];
        tension[el] = ft;
    }
}

int ds_well_forces(const ds_well *w, int n_nodes, double wob, double *tension, double *normal, ds_error *e) {
    if (ds_well_check(w, n_nodes, e)) return DS_ERR;
    if (!(wob >= 0.0) || !isfin(wob)) return ds__fail(e, "wob", wob, "must be finite and >= 0");
    int ne = n_nodes - 1;
    double *g = (double *)malloc(4 * (size_t)ne * sizeof(double));
    if (!g) return ds__fail(e, "n_nodes", (double)n_nodes, "out of memory");
    element_geometry(ne, w->inclination, w->azimuth, g, g + ne, g + 2 * ne, g + 3 * ne);
    johancsik(ne, g, g + ne, g + 2 * ne, g + 3 * ne, w->weight, wob, tension, normal);
    free(g);
    return DS_OK;
}

/* ------------------------------------------------------------------------------------------ contact in the step */
enum { PAT_STUCK = 0, PAT_FREE = 2 };   /* a row's pattern: stuck, +1 / -1 sliding, free (no contact) */

struct ds_contact {
    int n, nf, nc, off;        /* nodes; free rows n - off (node i on row i - off); contact rows among 0 .. nc - 1
                                * (nc = nf - 1; row 0 is the quill in motor mode, off = 0: no contact there) */
    int active, failed;
    double wob, cth;           /* the wob of the bounds (-1: none yet); (1 - theta)/theta of the last solve */
    /* the solve: stuck rows, rows broken away from a stuck start, sliding rows at speed 0 exactly, any of them
     * at the end; the last face's blocking fraction and row, its contact work (x't) and torque */
    int n_stuck, n_broke, n_zero, any_stuck, bj;
    int reuse, hw_ok;          /* hw = h L^-1 t of the last step's end is valid (hw_ok) and reused (reuse) */
    int fact_ok;               /* dinv, dl are the clamped factors of the stuck rows cl */
    ds__top *top;              /* motor mode: the top drive's law during a solve (NULL: prescribed top) */
    double tm;                 /* motor mode: the last face's step-average motor torque */
    double bs, work, torque;
    double iters, iters_max, iters_total, steps;
    double *inc, *azi, *ften;  /* n */
    double *w, *cs, *ck, *fn;  /* n - 1 elements: weight, mu_s r, mu_k r, normal force */
    double *si, *co, *dinc, *dazi;   /* n - 1 elements: the geometry of element_geometry */
    double *ts, *tk;           /* nc: static / kinetic torque bounds */
    double *sd, *so;           /* S on the free rows */
    /* nf each: the stepper's right-hand side r, the torques t, the face's solution x, its forward sweep z (clamped
     * faces), the current point cur, the speeds at the start vold, the clamped factors dinv, dl, h L^-1 t (hw), the
     * stepper's y at the start (yo), the pivots of S (d); motor mode: S^-1 e_0, S^-1 e_N (g0, gn; of the clamped S:
     * g0c, gnc), L^-1 e_0 (ftop) */
    double *r, *t, *x, *z, *cur, *vold, *dinv, *dl, *hw, *yo, *d, *g0, *gn, *g0c, *gnc, *ftop;
    signed char *pat, *pat_c;  /* the pattern; the pattern hw was made for */
    unsigned char *cl;         /* nf: the stuck rows of the clamped factors */
    unsigned char *stat;       /* 1: the row was stuck at the start of the step (static bound) */
};

/* S^-1 e_k from an LDL' (l, d) of S (rows nf) */
static void unit_response(int nf, const double *l, const double *d, int k, double *out) {
    for (int i = 0; i < nf; i++) out[i] = i < k ? 0.0 : (i == k ? 1.0 : -l[i] * out[i - 1]);
    out[nf - 1] /= d[nf - 1];
    for (int i = nf - 2; i >= 0; i--) out[i] = out[i] / d[i] - l[i + 1] * out[i + 1];
}

ds_contact *ds__contact_new(const ds_well *w, int n_nodes, int off, const double *s_diag, const double *s_off,
                            const double *f_top, ds_error *e) {
    if (ds_well_check(w, n_nodes, e)) return NULL;
    if (n_nodes < 3) {
        ds__fail(e, "n_nodes", (double)n_nodes, "wall contact needs at least two elements (interior nodes)");
        return NULL;
    }
    int n = n_nodes, ne = n - 1, nf = n - off, nc = nf - 1;
    size_t nd = 3 * (size_t)n + 8 * (size_t)ne + 2 * (size_t)nc + 2 * (size_t)nf + 16 * (size_t)nf;
    ds_contact *ct = (ds_contact *)calloc(1, sizeof(ds_contact) + nd * sizeof(double) + 3 * (size_t)nc + (size_t)nf);
    if (!ct) {
        ds__fail(e, "n_nodes", (double)n, "out of memory");
        return NULL;
    }
    double *p = (double *)(ct + 1);
    ct->inc = p; p += n; ct->azi = p; p += n; ct->ften = p; p += n;
    ct->w = p; p += ne; ct->cs = p; p += ne; ct->ck = p; p += ne; ct->fn = p; p += ne;
    ct->si = p; p += ne; ct->co = p; p += ne; ct->dinc = p; p += ne; ct->dazi = p; p += ne;
    ct->ts = p; p += nc; ct->tk = p; p += nc;
    ct->sd = p; p += nf; ct->so = p; p += nf;
    ct->r = p; p += nf; ct->t = p; p += nf; ct->x = p; p += nf; ct->z = p; p += nf;
    ct->cur = p; p += nf; ct->vold = p; p += nf; ct->dinv = p; p += nf; ct->dl = p; p += nf;
    ct->hw = p; p += nf; ct->yo = p; p += nf; ct->d = p; p += nf;
    ct->g0 = p; p += nf; ct->gn = p; p += nf; ct->g0c = p; p += nf; ct->gnc = p; p += nf; ct->ftop = p; p += nf;
    ct->pat = (signed char *)p;
    ct->pat_c = ct->pat + nc;
    ct->stat = (unsigned char *)(ct->pat_c + nc);
    ct->cl = ct->stat + nc;
    ct->n = n; ct->nf = nf; ct->nc = nc; ct->off = off; ct->wob = -1.0;
    memcpy(ct->inc, w->inclination, n * sizeof(double));
    memcpy(ct->azi, w->azimuth, n * sizeof(double));
    memcpy(ct->w, w->weight, ne * sizeof(double));
    element_geometry(ne, ct->inc, ct->azi, ct->si, ct->co, ct->dinc, ct->dazi);
    for (int el = 0; el < ne; el++) {
        ct->cs[el] = w->mu_static[el] * w->radius[el];
        ct->ck[el] = w->mu_kinetic[el] * w->radius[el];
    }
    memcpy(ct->sd, s_diag, nf * sizeof(double));
    memcpy(ct->so, s_off, (nf - 1) * sizeof(double));
    if (ds_ldl_tridiagonal(nf, s_diag, s_off, ct->x, ct->d, "S", e)) {   /* the stepper's pivots (x: l) */
        free(ct);
        return NULL;
    }
    if (off == 0) {   /* motor mode: the responses of every row to the quill's and the bit's torques */
        unit_response(nf, ct->x, ct->d, 0, ct->g0);
        unit_response(nf, ct->x, ct->d, nf - 1, ct->gn);
        memcpy(ct->ftop, f_top, nf * sizeof(double));
    }
    return ct;
}

void ds__contact_free(ds_contact *ct) { free(ct); }

unsigned long long ds__contact_fingerprint(const ds_contact *ct, unsigned long long h) {
    h = ds__fnv1a(h, ct->inc, 2 * (size_t)ct->n * sizeof(double));
    h = ds__fnv1a(h, ct->w, 3 * (size_t)(ct->n - 1) * sizeof(double));   /* w, cs, ck */
    return h;
}

static int contact_row(int node, int n, int off) { return (node < 1 ? 1 : (node > n - 2 ? n - 2 : node)) - off; }

int ds__contact_active(ds_contact *ct, double wob) {
    if (wob == ct->wob) return ct->active;
    int n = ct->n, nc = ct->nc;
    johancsik(n - 1, ct->si, ct->co, ct->dinc, ct->dazi, ct->w, wob, ct->ften, ct->fn);
    for (int i = 0; i < nc; i++) ct->ts[i] = ct->tk[i] = 0.0;
    for (int el = 0; el < n - 1; el++) {
        double hs = 0.5 * ct->cs[el] * ct->fn[el], hk = 0.5 * ct->ck[el] * ct->fn[el];
        int a = contact_row(el, n, ct->off), b = contact_row(el + 1, n, ct->off);
        ct->ts[a] += hs; ct->tk[a] += hk;
        ct->ts[b] += hs; ct->tk[b] += hk;
    }
    ct->active = 0;
    ct->hw_ok = 0;   /* new bounds: new torques */
    for (int i = 0; i < nc; i++)
        if (ct->ts[i] > 0.0) ct->active = 1;
    ct->wob = wob;
    return ct->active;
}

double ds__contact_hook_load(const ds_contact *ct, double wob) {
    if (wob == ct->wob) return ct->ften[0];
    double ft = -wob;
    for (int el = ct->n - 2; el >= 0; el--) ft += ct->w[el] * ct->co[el];
    return ft;
}

static int stuck(const ds_contact *ct, int i) { return i < ct->nc && ct->pat[i] == PAT_STUCK; }
static double bound(const ds_contact *ct, int i) { return ct->stat[i] ? ct->ts[i] : ct->tk[i]; }

/* the sliding rows of the face's solution x, visited bit -> top: the blocking step (the fraction of the way
 * from cur where a row's speed would reach 0, the smallest such; ties: the smallest index), the rows at speed 0
 * exactly, the contact work x't and torque of the step */
#define VISIT(i, xi)                                                              \
    do {                                                                          \
        int p_ = pat[i];                                                          \
        if (p_ == 1 || p_ == -1) {                                                \
            double sv_ = p_ * ((xi) - cth * vold[i]);                             \
            if (sv_ < 0.0) {                                                      \
                double sc_ = p_ * cur[i], f_ = sc_ / (sc_ - sv_);                 \
                if (f_ < 0.0) f_ = 0.0;   /* cur rounded past 0: no backward step */ \
                if (f_ <= bs) { bs = f_; bj = (i); }                              \
            }                                                                     \
            n_zero += sv_ == 0.0;                                                 \
            work += (xi) * t[i];                                                  \
            torque += t[i];                                                       \
        }                                                                         \
    } while (0)

/* the clamped S^-1 e_k (row k not clamped) from the clamped factors */
static void clamped_response(const ds_contact *ct, int k, double *out) {
    const int nf = ct->nf;
    const double *dinv = ct->dinv, *dl = ct->dl;
    const unsigned char *cl = ct->cl;
    for (int i = 0; i < nf; i++) out[i] = cl[i] || i < k ? 0.0 : (i == k ? 1.0 : -dl[i] * out[i - 1]);
    out[nf - 1] *= dinv[nf - 1];
    for (int i = nf - 2; i >= 0; i--) out[i] = cl[i] ? 0.0 : out[i] * dinv[i] - dl[i + 1] * out[i + 1];
}

/* LDL' of S with the stuck rows and columns taken out (those rows: identity); dinv holds 1/D, dl the
 * multipliers (0 across a stuck row); cl the stuck rows it was made for */
static void clamped_factors(ds_contact *ct) {
    const int nf = ct->nf;
    const double *sd = ct->sd, *so = ct->so;
    double *dinv = ct->dinv, *dl = ct->dl, dprev = 1.0;
    for (int i = 0; i < nf; i++) {
        ct->cl[i] = (unsigned char)stuck(ct, i);
        dl[i] = 0.0;
        if (ct->cl[i]) {
            dinv[i] = 1.0;
            continue;
        }
        double d = sd[i];
        if (i > 0 && !ct->cl[i - 1]) {
            dl[i] = so[i - 1] / dprev;
            d -= dl[i] * so[i - 1];
        }
        dinv[i] = 1.0 / d;
        dprev = d;
    }
    if (ct->off == 0) {   /* motor mode: the clamped S^-1 e_0 and S^-1 e_N (0 on the clamped rows) */
        clamped_response(ct, 0, ct->g0c);
        clamped_response(ct, nf - 1, ct->gnc);
    }
    ct->fact_ok = 1;
}

/* one face of the active set: rows stuck are clamped to v_new = 0 (x = cth v_old), sliding rows carry their
 * torque t, the bit (last row) its law on its affine response (in motor mode together with the top drive's law
 * on the quill, row 0).  Writes x; returns the torque on bit.  Without clamped rows it writes the forward-swept
 * right-hand side L^-1 (r - h t) into y and uses the stepper's factors (sl, sdinv) in the stepper's own
 * operations, so that (with a prescribed top) the stepper's back-substitution of y reproduces x. */
static double face(ds_contact *ct, double *restrict y, const double *sl, const double *sdinv, double h, double wob,
                   ds__bit_law bit, const double *fr, double *mode) {
    const int nf = ct->nf, nc = ct->nc, last = nf - 1;
    const double cth = ct->cth, *restrict vold = ct->vold, *restrict t = ct->t, *restrict cur = ct->cur;
    const signed char *restrict pat = ct->pat;
    double *restrict x = ct->x, tb = 0.0, m = 0.0, acc, bs = 1.0, work = 0.0, torque = 0.0;
    int bj = -1, n_zero = 0;
    const double *zv = y, *inv = sdinv, *mul = sl;
    const unsigned char *cl = NULL;
    if (!ct->n_stuck) {
        if (!ct->reuse) {   /* y = yo - h L^-1 t (reused: made by start_pattern from the last step's hw) */
            const double *restrict yo = ct->yo;
            double *restrict hw = ct->hw, wacc = t[0];
            hw[0] = h * wacc;
            y[0] = yo[0] - hw[0];
            for (int i = 1; i < nc; i++) {
                wacc = t[i] - sl[i] * wacc;
                hw[i] = h * wacc;
                y[i] = yo[i] - hw[i];
            }
            for (int i = nc; i < nf; i++) {
                wacc = -sl[i] * wacc;
                hw[i] = h * wacc;
                y[i] = yo[i] - hw[i];
            }
        }
        ct->reuse = 0;
    } else {
        const double *restrict r = ct->r, *restrict so = ct->so, *restrict dl = ct->dl;
        double *restrict z = ct->z;
        if (!ct->fact_ok) clamped_factors(ct);
        cl = ct->cl;
        for (int i = 0; i < nf; i++) {   /* forward sweep, the clamped rows' known speeds moved to the right */
            if (cl[i]) {
                x[i] = cth * vold[i];
                continue;
            }
            double b = r[i] - h * (i < nc ? t[i] : 0.0);
            if (i > 0 && cl[i - 1]) b -= so[i - 1] * x[i - 1];
            if (i < last && cl[i + 1]) b -= so[i] * (cth * vold[i + 1]);
            z[i] = b - dl[i] * (i > 0 ? z[i - 1] : 0.0);
        }
        zv = z;
        inv = ct->dinv;
        mul = dl;
    }
    if (!ct->top) {   /* prescribed top: the bit's law, then the back-substitution */
        if (bit) tb = bit(zv[last] * inv[last] - cth * vold[last], h * inv[last], wob, fr, &m);
        acc = (zv[last] - h * tb) * inv[last];
        if (bit && m == 0.0) acc = cth * vold[last];
        x[last] = acc;
        for (int i = last - 1; i >= 0; i--) {
            if (cl && cl[i]) {   /* its speed is known; the rows above do not couple to it (mul = 0) */
                acc = x[i];
                continue;
            }
            acc = zv[i] * inv[i] - mul[i + 1] * acc;
            x[i] = acc;
            VISIT(i, acc);
        }
    } else {   /* motor mode: the torque-free solution, the top drive's and the bit's laws, their responses */
        ds__top *top = ct->top;
        const double *g0 = cl ? ct->g0c : ct->g0, *gn = cl ? ct->gnc : ct->gn;
        double tm = 0.0;
        acc = zv[last] * inv[last];
        x[last] = acc;
        for (int i = last - 1; i >= 0; i--) {
            if (cl && cl[i]) {
                acc = x[i];
                continue;
            }
            acc = zv[i] * inv[i] - mul[i + 1] * acc;
            x[i] = acc;
        }
        top->p0 = x[0] - cth * vold[0];
        top->pn = x[last] - cth * vold[last];
        top->c00 = h * g0[0];
        top->cb0 = h * g0[last];
        top->cbb = h * gn[last];
        top->law(top->ctx, top->p0, top->pn, top->c00, top->cb0, top->cbb, &tm, &tb, &m);
        ct->tm = tm;
        x[last] += h * tm * g0[last] - h * tb * gn[last];
        if (bit && m == 0.0) x[last] = cth * vold[last];
        for (int i = nc - 1; i >= 0; i--) {
            if (cl && cl[i]) continue;
            x[i] += h * tm * g0[i] - h * tb * gn[i];
            VISIT(i, x[i]);
        }
    }
    ct->bs = bs;
    ct->bj = bj;
    ct->n_zero = n_zero;
    ct->work = work;
    ct->torque = torque;
    *mode = m;
    return tb;
}
#undef VISIT

static int sliding(const ds_contact *ct, int i) { return ct->pat[i] == 1 || ct->pat[i] == -1; }

/* the current point moves the face's fraction bs toward its solution x (bs = 1: onto it) */
static void move(ds_contact *ct) {
    for (int i = 0; i < ct->nc; i++)
        if (sliding(ct, i)) ct->cur[i] += ct->bs * ((ct->x[i] - ct->cth * ct->vold[i]) - ct->cur[i]);
}

static double reaction(const ds_contact *ct, int i, double h) {   /* torque holding clamped row i: S x = r - h t */
    const double *x = ct->x;
    double sx = ct->sd[i] * x[i] + ct->so[i] * x[i + 1];
    if (i > 0) sx += ct->so[i - 1] * x[i - 1];
    return (ct->r[i] - sx) / h;
}

/* stuck rows: their holding torques; the first that exceeds its bound is released toward its torque */
static int release(ds_contact *ct, double h) {
    int j = -1;
    for (int i = 0; i < ct->nc; i++) {
        if (ct->pat[i] != PAT_STUCK) continue;
        ct->t[i] = reaction(ct, i, h);
        ct->work += ct->x[i] * ct->t[i];
        ct->torque += ct->t[i];
        if (j < 0 && fabs(ct->t[i]) > bound(ct, i) * (1.0 + 1e-12)) j = i;
    }
    if (j < 0) return 0;
    move(ct);
    ct->pat[j] = ct->t[j] > 0.0 ? 1 : -1;
    ct->t[j] = ct->pat[j] * bound(ct, j);
    ct->cur[j] = 0.0;
    ct->n_stuck--;
    ct->fact_ok = 0;
    ct->n_broke += ct->stat[j];
    return 1;
}

/* rows that broke away from a stuck start slide with the kinetic bound */
static int to_kinetic(ds_contact *ct) {
    int changed = 0;
    move(ct);
    for (int i = 0; i < ct->nc; i++) {
        if (sliding(ct, i) && ct->stat[i]) {
            ct->stat[i] = 0;
            ct->t[i] = ct->pat[i] * ct->tk[i];
            changed = 1;
        }
    }
    ct->n_broke = 0;
    return changed;
}

/* the pattern at the start of a step: stuck where the speed is 0 (static bound), sliding otherwise (kinetic);
 * the last step's h L^-1 t is reused when no row is stuck and every row slides as in the last step's end */
static void start_pattern(ds_contact *ct, const double *restrict v, double *restrict y) {
    const int nc = ct->nc;
    const double *restrict ts = ct->ts, *restrict tk = ct->tk;
    double *restrict vold = ct->vold, *restrict cur = ct->cur, *restrict t = ct->t;
    signed char *restrict pat = ct->pat;
    const signed char *restrict pat_c = ct->pat_c;
    unsigned char *restrict stat = ct->stat;
    const unsigned char *restrict cl = ct->cl;
    int same = ct->hw_ok, same_stuck = ct->fact_ok, n_stuck = 0;
    for (int i = 0; i < nc; i++) {
        double vi = v[i];
        int p = vi > 0.0 ? 1 : (vi < 0.0 ? -1 : PAT_STUCK);
        if (!(ts[i] > 0.0)) p = PAT_FREE;
        vold[i] = cur[i] = vi;
        stat[i] = vi == 0.0;
        pat[i] = (signed char)p;
        t[i] = p == 1 || p == -1 ? p * tk[i] : 0.0;
        n_stuck += p == PAT_STUCK;
        same &= p == pat_c[i];
        same_stuck &= (p == PAT_STUCK) == cl[i];
    }
    ct->fact_ok = same_stuck;   /* the clamped factors of the last face are this step's start */
    for (int i = nc; i < ct->nf; i++) vold[i] = v[i];
    ct->n_stuck = n_stuck;
    ct->n_broke = 0;
    ct->reuse = same && !n_stuck;
    double *restrict yo = ct->yo;
    const double *restrict hw = ct->hw;
    if (ct->reuse) {
        for (int i = 0; i < ct->nf; i++) {
            yo[i] = y[i];
            y[i] -= hw[i];
        }
    } else {
        memcpy(yo, y, (size_t)ct->nf * sizeof(double));
    }
}

double ds__contact_solve(ds_contact *ct, double *y, const double *v, const double *sl, const double *sdinv, double cth,
                         double h, double wob, ds__bit_law bit, const double *fr, double *mode, ds__top *top) {
    const int nf = ct->nf, nc = ct->nc;
    const double fuse = 100.0 + 4.0 * (double)nc * (double)nc;   /* far above any measured count (README) */
    double tb = 0.0, it = 0.0;
    int have_r = 0;
    ct->cth = cth;
    ct->top = top;
    ct->any_stuck = 0;
    start_pattern(ct, v, y);
    for (;;) {
        if (ct->n_stuck && !have_r) {   /* the right-hand side r = L y of the stepper's forward sweep */
            const double *yo = ct->yo;
            ct->r[0] = yo[0];
            for (int i = 1; i < nf; i++) ct->r[i] = yo[i] + sl[i] * yo[i - 1];
            have_r = 1;
        }
        it += 1.0;
        tb = face(ct, y, sl, sdinv, h, wob, bit, fr, mode);
        if (it > fuse) {
            ct->failed = 1;
            break;
        }
        if (ct->bj >= 0) {   /* blocked: the row whose speed reached 0 is clamped */
            move(ct);
            ct->cur[ct->bj] = 0.0;
            ct->pat[ct->bj] = PAT_STUCK;
            ct->n_stuck++;
            ct->fact_ok = 0;
            continue;
        }
        if (ct->n_stuck && release(ct, h)) continue;
        if (ct->n_broke && to_kinetic(ct)) continue;
        break;
    }
    ct->any_stuck = ct->n_stuck > 0 || ct->n_zero > 0 || top;   /* motor mode: the solve's speeds always */
    ct->hw_ok = !ct->n_stuck;
    if (!ct->n_stuck) memcpy(ct->pat_c, ct->pat, (size_t)nc);
    if (ct->n_stuck) {   /* y = D L' x + h T_b e_N (- h T_m L^-1 e_0): the stepper's sweep then gives x */
        const double *restrict x = ct->x, *restrict d = ct->d;
        for (int i = 0; i < nf - 1; i++) y[i] = (x[i] + sl[i + 1] * x[i + 1]) * d[i];
        y[nf - 1] = x[nf - 1] * d[nf - 1] + h * tb;
        if (top)
            for (int i = 0; i < nf; i++) y[i] -= h * ct->tm * ct->ftop[i];
    }
    ct->iters = it;
    if (it > ct->iters_max) ct->iters_max = it;
    ct->iters_total += it;
    ct->steps += 1.0;
    return tb;
}

void ds__contact_finish(ds_contact *ct, double *v, double *sc_contact, double th_h) {
    double n_stuck = 0.0;
    if (ct->any_stuck) {   /* stuck rows: exactly 0; the others: the solve's speeds (the stepper's to rounding) */
        for (int i = 0; i < ct->nc; i++) {
            if (ct->pat[i] == PAT_FREE) continue;
            double vn = ct->pat[i] == PAT_STUCK ? 0.0 : ct->x[i] - ct->cth * ct->vold[i];
            if (vn == 0.0) {
                ct->pat[i] = PAT_STUCK;
                n_stuck += 1.0;
            }
            v[i] = vn;
        }
    }
    sc_contact[DS_IC_DISS] += th_h * ct->work;
    sc_contact[DS_IC_TORQUE] = ct->torque;
    sc_contact[DS_IC_STUCK] = n_stuck;
}

int ds__contact_failed(const ds_contact *ct) { return ct->failed; }

double ds__contact_count(const ds_contact *ct, int which) {
    const double c[4] = {ct->iters, ct->iters_max, ct->iters_total, ct->steps};
    return which >= 0 && which < 4 ? c[which] : 0.0;
}

void ds__contact_torques(const ds_contact *ct, double *out, int n_nodes) {
    for (int i = 0; i < n_nodes; i++) out[i] = 0.0;
    if (!ct->active) return;
    for (int i = 0; i < ct->nc; i++) out[i + ct->off] = ct->pat[i] == PAT_FREE ? 0.0 : ct->t[i];
}

void ds__contact_bounds(const ds_contact *ct, double *ts, double *tk, int n_nodes) {
    for (int i = 0; i < n_nodes; i++) ts[i] = tk[i] = 0.0;
    if (ct->wob < 0.0) return;
    for (int i = 0; i < ct->nc; i++) {
        ts[i + ct->off] = ct->ts[i];
        tk[i + ct->off] = ct->tk[i];
    }
}
