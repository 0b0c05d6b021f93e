/* Co-simulation logic shared by fmi2Functions.c and fmi3Functions.c (see ds_cosim.h). */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ds_cosim.h"

#define MV_DEFINE_TABLE
#include "model_variables.h"

const char *const DSI_MODEL_ID = MV_MODEL_ID;
const char *const DSI_TOKEN = MV_TOKEN;

static const char *const PHASE_NAME[] = {"instantiated", "in initialization mode", "in step mode", "terminated",
                                         "in configuration mode"};

/* ------------------------------------------------------------------------------------------ logging */

/* the shortest decimal form of x that reads back as x (error messages show 0.0005, not 0.00050000000000000001) */
static void shortest(char *buf, size_t n, double x)
{
    int p;
    if (isfinite(x) && x == floor(x) && fabs(x) < 1e15) {   /* a whole number in full: 1000, not 1e+03 */
        snprintf(buf, n, "%.0f", x);
        return;
    }
    for (p = 1; p <= 17; p++) {
        snprintf(buf, n, "%.*g", p, x);
        if (!isfinite(x) || strtod(buf, NULL) == x) return;
    }
}

/* vsnprintf with "%.17g" printed as the shortest round-trip form (messages are built here and handed to the
 * host logger as data; the format strings are this file's own) */
static void format_message(char *out, size_t size, const char *fmt, va_list ap)
{
    size_t used = 0;
    const char *f = fmt;
    out[0] = 0;
    while (*f && used + 1 < size) {
        char spec[16], piece[512];
        size_t k = 0;
        int longs = 0;
        if (*f != '%') {
            out[used++] = *f++;
            out[used] = 0;
            continue;
        }
        spec[k++] = *f++;
        if (*f == '%') {
            out[used++] = '%';
            out[used] = 0;
            f++;
            continue;
        }
        while (*f && strchr("0123456789.-+ #*", *f) && k < sizeof spec - 4) spec[k++] = *f++;
        while (*f == 'l' && k < sizeof spec - 3) {
            spec[k++] = *f++;
            longs++;
        }
        spec[k++] = *f;
        spec[k] = 0;
        switch (*f) {
        case 'd': case 'i':
            if (longs >= 2) snprintf(piece, sizeof piece, spec, va_arg(ap, long long));
            else if (longs == 1) snprintf(piece, sizeof piece, spec, va_arg(ap, long));
            else snprintf(piece, sizeof piece, spec, va_arg(ap, int));
            break;
        case 'u': case 'x':
            if (longs >= 2) snprintf(piece, sizeof piece, spec, va_arg(ap, unsigned long long));
            else if (longs == 1) snprintf(piece, sizeof piece, spec, va_arg(ap, unsigned long));
            else snprintf(piece, sizeof piece, spec, va_arg(ap, unsigned));
            break;
        case 'g': case 'e': case 'f':
            if (strcmp(spec, "%.17g") == 0) shortest(piece, sizeof piece, va_arg(ap, double));
            else snprintf(piece, sizeof piece, spec, va_arg(ap, double));
            break;
        case 's': snprintf(piece, sizeof piece, spec, va_arg(ap, const char *)); break;
        case 'p': snprintf(piece, sizeof piece, spec, va_arg(ap, void *)); break;
        default: piece[0] = 0; break;
        }
        if (*f) f++;
        k = strlen(piece);
        if (used + k >= size) k = size - used - 1;
        memcpy(out + used, piece, k);
        used += k;
        out[used] = 0;
    }
}

/* index of a declared log category (MV_LOG_CATEGORIES, also in modelDescription.xml), -1 if undeclared */
static int category_index(const char *category)
{
    int k;
    for (k = 0; category && k < MV_N_LOG_CATEGORIES; k++)
        if (strcmp(category, MV_LOG_CATEGORIES[k]) == 0) return k;
    return -1;
}

static void vlog(ds_inst *inst, int status, const char *category, const char *fmt, va_list ap)
{
    char msg[1024];
    int k = category_index(category);
    if (!inst || !inst->log) return;
    if (status != DSI_ERROR && (k < 0 || !(inst->log_on & (1u << k)))) return;
    format_message(msg, sizeof msg, fmt, ap);
    inst->log(inst, status, category, msg);   /* the wrapper passes msg to the host as data */
}

void dsi_error(ds_inst *inst, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vlog(inst, DSI_ERROR, "logStatusError", fmt, ap);
    va_end(ap);
}

void dsi_event(ds_inst *inst, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vlog(inst, DSI_OK, "logEvents", fmt, ap);
    va_end(ap);
}

int dsi_set_logging(ds_inst *inst, const char *function, int on, size_t n, const char *const categories[])
{
    unsigned mask = 0;
    size_t i;
    if (n == 0) {
        inst->log_on = on ? (1u << MV_N_LOG_CATEGORIES) - 1u : 0u;
        return DSI_OK;
    }
    if (!categories) {
        dsi_error(inst, "%s: categories is NULL with nCategories = %lu", function, (unsigned long)n);
        return DSI_ERROR;
    }
    for (i = 0; i < n; i++) {
        int k = category_index(categories[i]);
        if (k < 0) {
            dsi_error(inst, "%s: categories[%lu] = '%.80s' is not a log category of %s (<LogCategories> in its "
                      "modelDescription.xml)", function, (unsigned long)i, categories[i] ? categories[i] : "(NULL)",
                      MV_MODEL_ID);
            return DSI_ERROR;
        }
        mask |= 1u << k;
    }
    inst->log_on = on ? inst->log_on | mask : inst->log_on & ~mask;
    return DSI_OK;
}

/* The FMU variable a core error names (the core's field -> the FMU's variable, generated from the parameter
 * schema into model_variables.h); a name without an entry is the FMU variable's own. */
static const char *model_variable(const char *core_variable)
{
    int i;
    for (i = 0; MV_FIELD_MAP[i][0]; i++)
        if (strcmp(core_variable, MV_FIELD_MAP[i][0]) == 0) return MV_FIELD_MAP[i][1];
    return core_variable;
}

static void core_error(ds_inst *inst, const char *function, const char *what, const ds_error *e)
{
    const char *var = model_variable(e->variable);
    if (var && var[0])
        dsi_error(inst, "%s: %s: %s = %.17g: %s", function, what, var, e->value, e->message);
    else
        dsi_error(inst, "%s: %s: %s", function, what, e->message);
}

static void label(const mv_var *v, size_t element, char *buf, size_t n);

/* 1 when name is a parameter or an element of an array parameter (section[2].length, section.length[2]) */
static int is_parameter(const char *name)
{
    int i, k;
    char buf[96];
    for (i = 0; i < MV_N_VARS; i++) {
        if (!MV_IS_PARAMETER(MV_VARS[i].causality)) continue;
        for (k = 0; k < MV_VARS[i].count; k++) {
            label(&MV_VARS[i], (size_t)k, buf, sizeof buf);
            if (strcmp(buf, name) == 0) return 1;
        }
    }
    return 0;
}

/* 1 when name is (a part of) the String parameter: "well.survey: station 3 md" */
static int is_string(const char *name)
{
#ifdef MV_STRING_VR
    const char *s = MV_VARS[MV_VR_INDEX[MV_STRING_VR]].name;
    return strncmp(name, s, strlen(s)) == 0;
#else
    (void)name;
    return 0;
#endif
}

/* A refusal of the core that names a derived quantity (an assembled matrix entry, a Table 3 inertia, the
 * iteration matrix): find the parameter responsible by building the model again with one parameter at a time
 * back at its default (error path only).  Logs the refusal naming that parameter and its value. */
static void build_error(ds_inst *inst, const char *function, const char *what, const double *val, double t0,
                        const ds_error *e)
{
    const char *var = model_variable(e->variable);
    double *trial;
    int i;
    if (!var || !var[0] || is_parameter(var) || is_string(var) ||
        !(trial = (double *)malloc(MV_N_VALUES * sizeof(double)))) {
        core_error(inst, function, what, e);
        return;
    }
    for (i = 0; i < MV_N_VALUES; i++) {
        const mv_var *v = &MV_VARS[MV_VR_INDEX[i]];
        ds_error e2;
        ds_model *m;
        char name[96];
        if (MV_VR_INDEX[i] < 0 || !MV_IS_PARAMETER(v->causality) || val[i] == MV_START[i]) continue;
        memcpy(trial, val, MV_N_VALUES * sizeof(double));
        trial[i] = MV_START[i];
        memset(&e2, 0, sizeof e2);
        m = model_new(trial, t0, &e2);
        if (m) {
            model_free(m);
            free(trial);
            label(v, (size_t)(i - (int)v->vr), name, sizeof name);
            dsi_error(inst, "%s: %s: %s = %.17g: the model cannot be built with this value (%s = %.17g: %s)",
                      function, what, name, val[i], var, e->value, e->message);
            return;
        }
    }
    free(trial);
    core_error(inst, function, what, e);
}

/* ------------------------------------------------------------------------------------------ life cycle */

static void set_starts(double *val)
{
    memcpy(val, MV_START, MV_N_VALUES * sizeof(double));   /* every element's own start (section[2].length) */
}

ds_inst *dsi_new(int fmi, const char *name, const char *token, dsi_log_fn log, void *cb_logger, void *cb_env,
                 int logging_on)
{
    ds_inst tmp, *inst;
    memset(&tmp, 0, sizeof tmp);
    tmp.fmi = fmi;
    tmp.name = (char *)(name ? name : "?");
    tmp.log = log;
    tmp.cb_logger = cb_logger;
    tmp.cb_env = cb_env;
    if (!name) {
        dsi_error(&tmp, "instantiate: instanceName is NULL");
        return NULL;
    }
    if (!token || strcmp(token, MV_TOKEN) != 0) {
        dsi_error(&tmp, "instantiate: %s = '%.80s' does not match this FMU (%s, expected %s)",
                  fmi == 2 ? "fmuGUID" : "instantiationToken", token ? token : "(NULL)", MV_MODEL_ID, MV_TOKEN);
        return NULL;
    }
    inst = (ds_inst *)calloc(1, sizeof *inst);
    if (!inst) return NULL;
    *inst = tmp;
    inst->log_on = logging_on ? (1u << MV_N_LOG_CATEGORIES) - 1u : 0u;
    inst->name = (char *)malloc(strlen(name) + 1);
    inst->val = (double *)calloc(MV_N_VALUES, sizeof(double));
    inst->built = (double *)calloc(MV_N_VALUES, sizeof(double));
    if (!inst->name || !inst->val || !inst->built) {
        dsi_error(&tmp, "instantiate: out of memory");
        free(inst->name);
        free(inst->val);
        free(inst->built);
        free(inst);
        return NULL;
    }
    strcpy(inst->name, name);
    set_starts(inst->val);
    inst->phase = PH_INSTANTIATED;
    return inst;
}

static void drop_model(ds_inst *inst)
{
    inst->stale = 0;
    if (inst->m) model_free(inst->m);
    free(inst->backup);
    inst->m = NULL;
    inst->backup = NULL;
    inst->state_n = 0;
}

/* Make m the instance's model (with the backup buffer a refused step rolls back from); on failure m is freed
 * and the instance keeps its old model. */
static int install_model(ds_inst *inst, const char *function, ds_model *m)
{
    long n = model_state_size(m);
    double *backup = (double *)malloc((size_t)(n > 0 ? n : 1) * sizeof(double));
    if (!backup) {
        model_free(m);
        dsi_error(inst, "%s: out of memory", function);
        return DSI_ERROR;
    }
    drop_model(inst);
    inst->m = m;
    inst->backup = backup;
    inst->state_n = n;
    return DSI_OK;
}

static void free_states(ds_inst *inst);

void dsi_free(ds_inst *inst)
{
    if (!inst) return;
    free_states(inst);
    drop_model(inst);
    free(inst->val);
    free(inst->built);
    free(inst->name);
    free(inst->text);
    free(inst);
}

int dsi_check_phase(ds_inst *inst, const char *function, unsigned allowed)
{
    if (allowed & PHB(inst->phase)) return DSI_OK;
    dsi_error(inst, "%s: not allowed when the FMU is %s", function, PHASE_NAME[inst->phase]);
    return DSI_ERROR;
}

double dsi_time(const ds_inst *inst)
{
    return inst->m ? inst->t0 + (double)inst->n * model_h(inst->m) : inst->t0;
}

/* the start time: |t0| <= DSI_START_MAX, and the spacing of doubles there at most DSI_START_SPACING h, so that the grid
 * t0 + n h is represented to a fraction of a step (h: the internal step in use) */
static int check_start(ds_inst *inst, const char *function, const char *what, double t0, double h)
{
    double spacing;
    if (!isfinite(t0) || fabs(t0) > DSI_START_MAX) {
        dsi_error(inst, "%s: %s = %.17g s: must be finite with magnitude <= %g s", function, what, t0, DSI_START_MAX);
        return DSI_ERROR;
    }
    spacing = nextafter(fabs(t0), HUGE_VAL) - fabs(t0);
    if (isfinite(h) && h > 0.0 && spacing > DSI_START_SPACING * h) {
        dsi_error(inst, "%s: %s = %.17g s: doubles there are %.3g s apart, more than %g h = %.3g s (h = %.17g s): "
                  "the grid t0 + n h cannot be represented (use a smaller start time or a larger h)", function,
                  what, t0, spacing, DSI_START_SPACING, DSI_START_SPACING * h, h);
        return DSI_ERROR;
    }
    return DSI_OK;
}

int dsi_setup(ds_inst *inst, const char *function, double start_time, int stop_defined, double stop_time)
{
    if (dsi_check_phase(inst, function, PHB(PH_INSTANTIATED))) return DSI_ERROR;
    if (check_start(inst, function, "startTime", start_time, inst->val[VR_h])) return DSI_ERROR;
    if (stop_defined && !(stop_time >= start_time && isfinite(stop_time))) {
        dsi_error(inst, "%s: stopTime = %.17g s: must be finite and not before startTime = %.17g s", function,
                  stop_time, start_time);
        return DSI_ERROR;
    }
    inst->t0 = start_time;
    inst->host_next = start_time;
    inst->stop_defined = stop_defined != 0;
    inst->stop_time = stop_defined ? stop_time : 0.0;
    return DSI_OK;
}

int dsi_enter_init(ds_inst *inst, const char *function)
{
    if (dsi_check_phase(inst, function, PHB(PH_INSTANTIATED))) return DSI_ERROR;
    inst->phase = PH_INIT;
    return DSI_OK;
}

int dsi_exit_init(ds_inst *inst, const char *function)
{
    ds_error e;
    ds_model *m;
    if (dsi_check_phase(inst, function, PHB(PH_INIT))) return DSI_ERROR;
    if (check_start(inst, function, "startTime", inst->t0, inst->val[VR_h])) return DSI_ERROR;
    memset(&e, 0, sizeof e);
    m = model_new(inst->val, inst->t0, &e);
    if (!m) {
        build_error(inst, function, "bad parameter", inst->val, inst->t0, &e);
        return DSI_ERROR;   /* still in initialization mode: correct the parameter and call again */
    }
    if (install_model(inst, function, m)) return DSI_ERROR;
    memcpy(inst->built, inst->val, MV_N_VALUES * sizeof(double));
    inst->n = 0;
    inst->host_next = inst->t0;
    model_outputs(m, inst->val);
    inst->phase = PH_STEP;
    return DSI_OK;
}

int dsi_enter_config(ds_inst *inst, const char *function)
{
    int i, structural = 0;
    for (i = 0; i < MV_N_VARS; i++) structural |= MV_VARS[i].causality == MV_STRUCTURAL;
    if (!structural) {
        dsi_error(inst, "%s: %s has no structural parameters", function, MV_MODEL_ID);
        return DSI_ERROR;
    }
    if (dsi_check_phase(inst, function, PHB(PH_INSTANTIATED))) return DSI_ERROR;
    inst->phase = PH_CONFIG;
    return DSI_OK;
}

int dsi_exit_config(ds_inst *inst, const char *function)
{
    if (dsi_check_phase(inst, function, PHB(PH_CONFIG))) return DSI_ERROR;
    inst->phase = PH_INSTANTIATED;   /* the arrays now have the sizes the structural parameters give */
    return DSI_OK;
}

int dsi_terminate(ds_inst *inst, const char *function)
{
    if (dsi_check_phase(inst, function, PHB(PH_STEP))) return DSI_ERROR;   /* FMI: only once initialized */
    inst->phase = PH_TERMINATED;
    return DSI_OK;
}

int dsi_reset(ds_inst *inst, const char *function)
{
    (void)function;
    drop_model(inst);
    set_starts(inst->val);
    free(inst->text);
    inst->text = NULL;
    memset(inst->built, 0, MV_N_VALUES * sizeof(double));
    inst->t0 = 0.0;
    inst->n = 0;
    inst->host_next = 0.0;
    inst->stop_defined = 0;
    inst->stop_time = 0.0;
    inst->phase = PH_INSTANTIATED;
    return DSI_OK;
}

/* ------------------------------------------------------------------------------------------ variables */

static const char *const TYPE_NAME[] = {"Real", "Integer", "Boolean", "UInt64", "String"};
static const char *const TYPE_NAME3[] = {"Float64", "Int32", "Boolean", "UInt64", "String"};
static const char *const CAUSALITY_NAME[] = {"parameter", "calculatedParameter", "input", "output", "constant",
                                             "independent", "structuralParameter"};

static void label(const mv_var *v, size_t element, char *buf, size_t n)
{
    if (v->element)   /* this FMU's own format (model_variables.h), never host data */
        snprintf(buf, n, v->element, (unsigned)element + 1);
    else
        snprintf(buf, n, "%s", v->name);
}

const mv_var *dsi_resolve(ds_inst *inst, const char *function, unsigned vr, int type, size_t *slot,
                          size_t *count)
{
    const mv_var *v;
    int k;
    if (vr >= (unsigned)MV_N_VALUES || (k = MV_VR_INDEX[vr]) < 0) {
        dsi_error(inst, "%s: value reference %u is not a variable of %s", function, vr, MV_MODEL_ID);
        return NULL;
    }
    v = &MV_VARS[k];
    if (inst->fmi == 3 && vr != v->vr) {
        dsi_error(inst, "%s: value reference %u is not a variable of %s (%s is one array variable, value "
                  "reference %u)", function, vr, MV_MODEL_ID, v->name, v->vr);
        return NULL;
    }
    if (v->type != type) {
        dsi_error(inst, "%s: value reference %u (%s) is a %s variable, not %s", function, vr, v->name,
                  inst->fmi == 2 ? TYPE_NAME[v->type] : TYPE_NAME3[v->type],
                  inst->fmi == 2 ? TYPE_NAME[type] : TYPE_NAME3[type]);
        return NULL;
    }
    *slot = vr;
    *count = inst->fmi == 2 ? 1 : v->dim >= 0 ? (size_t)inst->val[v->dim] : (size_t)v->count;   /* current size */
    return v;
}

int dsi_check_set(ds_inst *inst, const char *function, const mv_var *v, size_t element, double value)
{
    char name[96];
    label(v, element, name, sizeof name);
    if (v->causality == MV_STRUCTURAL) {
        if (inst->phase != PH_CONFIG) {   /* FMI 3.0: a fixed structural parameter only in Configuration Mode */
            dsi_error(inst, "%s: %s = %.17g: a structural parameter can only be set in configuration mode "
                      "(call fmi3EnterConfigurationMode first)", function, name, value);
            return DSI_ERROR;
        }
    } else if (inst->phase == PH_CONFIG) {
        dsi_error(inst, "%s: %s = %.17g: in configuration mode only structural parameters can be set (call "
                  "fmi3ExitConfigurationMode first)", function, name, value);
        return DSI_ERROR;
    } else if (v->causality == MV_PARAMETER) {
        if (inst->phase != PH_INSTANTIATED && inst->phase != PH_INIT) {
            dsi_error(inst, "%s: %s = %.17g: a fixed parameter can only be set before exitInitializationMode "
                      "(use reset to start over)", function, name, value);
            return DSI_ERROR;
        }
    } else if (v->causality == MV_INPUT) {
        if (inst->phase == PH_TERMINATED) {
            dsi_error(inst, "%s: %s = %.17g: not allowed after terminate", function, name, value);
            return DSI_ERROR;
        }
    } else {
        dsi_error(inst, "%s: %s is not settable (causality %s)", function, name, CAUSALITY_NAME[v->causality]);
        return DSI_ERROR;
    }
    if (!isfinite(value)) {
        dsi_error(inst, "%s: %s = %.17g: must be finite (value not taken)", function, name, value);
        return DSI_ERROR;
    }
    if (v->type == MV_BOOLEAN && value != 0.0 && value != 1.0) {
        dsi_error(inst, "%s: %s = %.17g: a Boolean must be true or false", function, name, value);
        return DSI_ERROR;
    }
    if (value < v->min || value > v->max) {
        dsi_error(inst, "%s: %s = %.17g: outside its range [%.17g, %.17g] (value not taken)", function, name,
                  value, v->min, v->max);
        return DSI_ERROR;
    }
    return DSI_OK;
}

/* a copy of text (NULL: out of memory) */
static char *copy_text(const char *text)
{
    char *c = (char *)malloc(strlen(text) + 1);
    if (c) strcpy(c, text);
    return c;
}

#ifndef MV_STRING_VR
/* a String get/set on a model without String variables */
static int no_strings(ds_inst *inst, const char *function, const unsigned *vr, size_t n)
{
    dsi_error(inst, "%s: value reference %u: %s has no String variables", function, n ? vr[0] : 0u, MV_MODEL_ID);
    return DSI_ERROR;
}
#endif

int dsi_set_strings(ds_inst *inst, const char *function, const unsigned *vr, size_t n, const char *const *value)
{
#ifdef MV_STRING_VR
    size_t i, slot, count;
    double *scratch;
    char *copy;
    for (i = 0; i < n; i++) {
        const mv_var *v = dsi_resolve(inst, function, vr[i], MV_STRING, &slot, &count);
        if (!v) return DSI_ERROR;
        if (!value[i]) {
            dsi_error(inst, "%s: %s: value[%lu] is NULL", function, v->name, (unsigned long)i);
            return DSI_ERROR;
        }
        if (inst->phase != PH_INSTANTIATED && inst->phase != PH_INIT) {
            dsi_error(inst, "%s: %s: a fixed parameter can only be set before exitInitializationMode (use reset to "
                      "start over)", function, v->name);
            return DSI_ERROR;
        }
    }
    if (!(scratch = (double *)malloc(MV_N_VALUES * sizeof(double)))) {
        dsi_error(inst, "%s: out of memory", function);
        return DSI_ERROR;
    }
    memcpy(scratch, inst->val, MV_N_VALUES * sizeof(double));
    for (i = 0; i < n; i++) {   /* every value is read (and must be valid); the last one is taken */
        ds_error e;
        memset(&e, 0, sizeof e);
        if (model_set_string(scratch, value[i], &e)) {
            free(scratch);
            core_error(inst, function, "value not taken", &e);
            return DSI_ERROR;
        }
    }
    if (!(copy = copy_text(value[n - 1]))) {
        free(scratch);
        dsi_error(inst, "%s: out of memory", function);
        return DSI_ERROR;
    }
    memcpy(inst->val, scratch, MV_N_VALUES * sizeof(double));
    free(scratch);
    free(inst->text);
    inst->text = copy;
    return DSI_OK;
#else
    (void)value;
    return no_strings(inst, function, vr, n);
#endif
}

int dsi_get_strings(ds_inst *inst, const char *function, const unsigned *vr, size_t n, const char **value)
{
#ifdef MV_STRING_VR
    size_t i, slot, count;
    for (i = 0; i < n; i++)
        if (!dsi_resolve(inst, function, vr[i], MV_STRING, &slot, &count)) return DSI_ERROR;
    for (i = 0; i < n; i++) value[i] = inst->text ? inst->text : "";
    return DSI_OK;
#else
    (void)value;
    return no_strings(inst, function, vr, n);
#endif
}

void dsi_refresh_arrays(ds_inst *inst)
{
    if (inst->stale && inst->m) model_outputs(inst->m, inst->val);
    inst->stale = 0;
}

void dsi_before_get(ds_inst *inst)
{
    inst->val[MV_TIME_VR] = dsi_time(inst);
    if (!inst->m) model_calculated(inst->val);
}

/* ------------------------------------------------------------------------------------------ stepping */

static int outputs_finite(ds_inst *inst, char *bad, size_t nbad, double *badval)
{
    int i, k;
    for (i = 0; i < MV_N_VARS; i++) {
        const mv_var *v = &MV_VARS[i];
        if (v->causality != MV_OUTPUT || v->count > 1) continue;   /* arrays: covered by the state check */
        for (k = 0; k < v->count; k++)
            if (!isfinite(inst->val[v->vr + k])) {
                label(v, (size_t)k, bad, nbad);
                *badval = inst->val[v->vr + k];
                return 0;
            }
    }
    return 1;
}

/* the communication point t: within DSI_POINT_TOL h of the FMU's time or of the host's clock (host_next) */
static int check_point(ds_inst *inst, const char *function, double t, double now, double h)
{
    double tol = DSI_POINT_TOL * h;
    if (!isfinite(t)) {
        dsi_error(inst, "%s: currentCommunicationPoint = %.17g s: must be finite", function, t);
        return DSI_ERROR;
    }
    if (fabs(t - now) < tol || fabs(t - inst->host_next) < tol) {
        if (fabs(t - now) > DSI_GRID_TOL * h)
            dsi_event(inst, "%s: currentCommunicationPoint = %.17g s taken as the FMU time %.17g s (t0 + n h, n = "
                      "%lld): the host's clock is %.3g h off the grid", function, t, now, inst->n, (t - now) / h);
        return DSI_OK;
    }
    dsi_error(inst, "%s: currentCommunicationPoint = %.17g s does not match the FMU time %.17g s nor the host's "
              "expected point %.17g s (previous point + previous step size; accepted within %g h = %.3g s of "
              "either; restore a saved FMU state to go back in time)", function, t, now, inst->host_next,
              DSI_POINT_TOL, tol);
    return DSI_ERROR;
}

/* the internal steps k >= 0 of a communication step size dt (within DSI_GRID_TOL h + DSI_STEP_REL_TOL dt of k h;
 * k = 0: a rounding remnant of the host's clock, e.g. OMSimulator's last 1e-13 s step); -1 when refused */
static long long internal_steps(ds_inst *inst, const char *function, double dt, double h)
{
    double ratio;
    long long k;
    if (!isfinite(dt) || !(dt > 0.0)) {
        dsi_error(inst, "%s: communicationStepSize = %.17g s: must be finite and > 0 (a multiple of the internal "
                  "step h = %.17g s)", function, dt, h);
        return -1;
    }
    ratio = dt / h;
    if (!(ratio <= (double)DSI_MAX_STEPS + 0.5)) {
        dsi_error(inst, "%s: communicationStepSize = %.17g s needs %.6g internal steps of h = %.17g s: more than "
                  "the %ld allowed in one doStep (split it into several doSteps)", function, dt, ratio, h,
                  DSI_MAX_STEPS);
        return -1;
    }
    k = (long long)floor(ratio + 0.5);
    if (fabs(dt - (double)k * h) > DSI_GRID_TOL * h + DSI_STEP_REL_TOL * dt) {
        dsi_error(inst, "%s: communicationStepSize = %.17g s: must be a multiple of the internal step "
                  "h = %.17g s (parameter 'h', tolerance %g h + %.3g dt)", function, dt, h, DSI_GRID_TOL,
                  DSI_STEP_REL_TOL);
        return -1;
    }
    if ((double)inst->n + (double)k >= DSI_MAX_COUNT) {
        dsi_error(inst, "%s: communicationStepSize = %.17g s: the internal step counter would exceed 2^52",
                  function, dt);
        return -1;
    }
    if (!isfinite(inst->t0 + (double)(inst->n + k) * h)) {
        dsi_error(inst, "%s: communicationStepSize = %.17g s: end time not finite", function, dt);
        return -1;
    }
    return k;
}

int dsi_do_step(ds_inst *inst, const char *function, double t, double dt)
{
    ds_error e;
    double h, now;
    long long steps;
    if (inst->phase == PH_TERMINATED) {
        dsi_error(inst, "%s: doStep after terminate (use reset to start over)", function);
        return DSI_ERROR;
    }
    if (dsi_check_phase(inst, function, PHB(PH_STEP))) return DSI_ERROR;
    h = model_h(inst->m);
    now = dsi_time(inst);
    if (check_point(inst, function, t, now, h)) return DSI_ERROR;
    steps = internal_steps(inst, function, dt, h);
    if (steps < 0) return DSI_ERROR;
    if (inst->stop_defined && t + dt > inst->stop_time + DSI_POINT_TOL * h) {
        dsi_error(inst, "%s: currentCommunicationPoint + communicationStepSize = %.17g s is past stopTime = %.17g s "
                  "(of the set-up; tolerance %g h)", function, t + dt, inst->stop_time, DSI_POINT_TOL);
        return DSI_ERROR;
    }
    if (steps == 0) {   /* a rounding remnant: the host's clock moves, the FMU's time stays on its grid */
        inst->host_next = t + dt;
        return DSI_OK;
    }
    /* a refused step restores the state; the (lazily written) array outputs then follow from it unchanged */
    model_state_get(inst->m, inst->backup);
    memset(&e, 0, sizeof e);
    if (model_step(inst->m, (long)steps, inst->val, &e) != DS_OK) {
        model_state_set(inst->m, inst->backup, NULL);
        core_error(inst, function, "step refused", &e);
        return DSI_ERROR;
    }
    model_scalar_outputs(inst->m, inst->val);
    {
        char bad[96];
        double badval = 0.0;
        int finite_state = model_state_finite(inst->m);
        if (!finite_state || !outputs_finite(inst, bad, sizeof bad, &badval)) {
            if (finite_state) {
                dsi_error(inst, "%s: the step would make output %s = %.17g (non-finite) with the current inputs "
                          "and parameters; step refused, state kept at t = %.17g s", function, bad, badval, now);
            } else {
                dsi_error(inst, "%s: the step would make the model state non-finite with the current inputs and "
                          "parameters; step refused, state kept at t = %.17g s", function, now);
            }
            model_state_set(inst->m, inst->backup, NULL);
            model_scalar_outputs(inst->m, inst->val);
            return DSI_ERROR;
        }
    }
    inst->stale = 1;
    inst->n += steps;
    inst->host_next = t + dt;
    return DSI_OK;
}

/* ------------------------------------------------------------------------------------------ FMU states */

#define STATE_MAGIC 0x4E41544956455354ULL   /* xor-ed with the token hash into the tag of every state */
#define SER_MAGIC "DSNATFMU"
#define SER_VERSION 2u   /* 2: the String parameter's text after the core part */

/* An FMU state belongs to the instance that made it (get or deserialize): it stays in the instance's list until
 * the host frees it, and the instance frees the rest when it is freed.  A pointer that is not in the list is
 * refused without being read (a state of another model, FMI version or instance, or garbage); the tag of one in
 * the list (model and build, FMI version, size) detects contents the host has overwritten. */
struct dsi_state {
    uint64_t tag;            /* token_hash() ^ STATE_MAGIC */
    uint32_t fmi, bytes;     /* FMI version of the instance, sizeof(dsi_state) */
    dsi_state *next;         /* the instance's list */
    int phase;
    double t0;
    long long n;
    double host_next;
    double val[MV_N_VALUES];
    int has_model;
    long core_n;
    double *core;
    char *text;              /* the String parameter's value (NULL: its start value "") */
};

static uint64_t fnv1a(const unsigned char *p, size_t n, uint64_t h)
{
    size_t i;
    for (i = 0; i < n; i++) {
        h ^= p[i];
        h *= 1099511628211ULL;
    }
    return h;
}
#define FNV0 14695981039346656037ULL

static uint64_t token_hash(void)
{
    return fnv1a((const unsigned char *)MV_TOKEN, strlen(MV_TOKEN), FNV0);
}

static int tag_ok(const ds_inst *inst, const dsi_state *s)
{
    return s->tag == (token_hash() ^ STATE_MAGIC) && s->fmi == (uint32_t)inst->fmi && s->bytes == sizeof *s;
}

static dsi_state *new_state(ds_inst *inst, const char *function, long core_n)
{
    dsi_state *s = (dsi_state *)calloc(1, sizeof *s);
    double *core = core_n > 0 ? (double *)malloc((size_t)core_n * sizeof(double)) : NULL;
    if (!s || (core_n > 0 && !core)) {
        free(s);
        free(core);
        dsi_error(inst, "%s: out of memory", function);
        return NULL;
    }
    s->tag = token_hash() ^ STATE_MAGIC;
    s->fmi = (uint32_t)inst->fmi;
    s->bytes = (uint32_t)sizeof *s;
    s->core = core;
    s->core_n = core_n;
    s->next = inst->states;
    inst->states = s;
    return s;
}

/* take s out of the instance's list and free it */
static void drop_state(ds_inst *inst, dsi_state *s)
{
    dsi_state **p;
    for (p = &inst->states; *p; p = &(*p)->next)
        if (*p == s) {
            *p = s->next;
            break;
        }
    s->tag = 0;
    free(s->core);
    free(s->text);
    free(s);
}

static void free_states(ds_inst *inst)
{
    while (inst->states) drop_state(inst, inst->states);
}

static int owned(const ds_inst *inst, const void *p)
{
    const dsi_state *s;
    for (s = inst->states; s; s = s->next)
        if ((const void *)s == p) return 1;
    return 0;
}

static dsi_state *as_state(ds_inst *inst, const char *function, const void *p)
{
    if (!p) {
        dsi_error(inst, "%s: FMUstate is NULL", function);
        return NULL;
    }
    if (!owned(inst, p)) {
        dsi_error(inst, "%s: FMUstate %p was not made by this instance of %s (FMI %d): an FMU state belongs to the "
                  "instance that made it and is valid until freed (serialize it to move it to another instance)",
                  function, p, MV_MODEL_ID, inst->fmi);
        return NULL;
    }
    if (!tag_ok(inst, (const dsi_state *)p)) {
        dsi_error(inst, "%s: FMUstate %p is corrupted: its tag does not match %s (FMI %d, %lu bytes)", function, p,
                  MV_MODEL_ID, inst->fmi, (unsigned long)sizeof(dsi_state));
        return NULL;
    }
    return (dsi_state *)p;
}

int dsi_get_state(ds_inst *inst, const char *function, void **state)
{
    dsi_state *s;
    long n = inst->m ? model_state_size(inst->m) : 0;
    if (!state) {
        dsi_error(inst, "%s: FMUstate pointer is NULL", function);
        return DSI_ERROR;
    }
    if (dsi_check_phase(inst, function, ~PHB(PH_CONFIG))) return DSI_ERROR;   /* not in configuration mode */
    if (*state) {   /* FMI: reuse the state the host passes back */
        s = as_state(inst, function, *state);
        if (!s) return DSI_ERROR;
        if (n > 0 && s->core_n != n) {
            double *core = (double *)malloc((size_t)n * sizeof(double));
            if (!core) {
                dsi_error(inst, "%s: out of memory", function);
                return DSI_ERROR;
            }
            free(s->core);
            s->core = core;
            s->core_n = n;
        }
    } else if (!(s = new_state(inst, function, n))) {
        return DSI_ERROR;
    }
    if (inst->text || s->text) {
        char *text = inst->text ? copy_text(inst->text) : NULL;
        if (inst->text && !text) {
            dsi_error(inst, "%s: out of memory", function);
            return DSI_ERROR;
        }
        free(s->text);
        s->text = text;
    }
    dsi_before_get(inst);
    dsi_refresh_arrays(inst);
    s->phase = inst->phase;
    s->t0 = inst->t0;
    s->n = inst->n;
    s->host_next = inst->host_next;
    memcpy(s->val, inst->val, sizeof s->val);
    s->has_model = inst->m != NULL;
    if (inst->m) model_state_get(inst->m, s->core);
    *state = s;
    return DSI_OK;
}

static int same_parameters(const double *a, const double *b)
{
    int i;
    for (i = 0; i < MV_N_VARS; i++) {
        const mv_var *v = &MV_VARS[i];
        if (MV_IS_PARAMETER(v->causality) && memcmp(&a[v->vr], &b[v->vr], (size_t)v->count * sizeof(double)))
            return 0;
    }
    return memcmp(&a[MV_N_VISIBLE], &b[MV_N_VISIBLE], (size_t)(MV_N_VALUES - MV_N_VISIBLE) * sizeof(double)) == 0;
}

static int refuse_state(ds_inst *inst, const char *function, const char *field, double value, const char *why)
{
    dsi_error(inst, "%s: FMU state rejected: %s = %.17g: %s", function, field, value, why);
    return DSI_ERROR;
}

/* one value of a state's variable table, as strictly as a set call (and outputs, constants as the FMU has them) */
static int check_state_value(ds_inst *inst, const char *function, const dsi_state *s, const mv_var *v, int k)
{
    double x = s->val[v->vr + k];
    char name[96], why[160];
    label(v, (size_t)k, name, sizeof name);
    if (!isfinite(x)) return refuse_state(inst, function, name, x, "must be finite");
    if (v->type == MV_BOOLEAN && x != 0.0 && x != 1.0)
        return refuse_state(inst, function, name, x, "a Boolean must be true or false");
    if ((v->type == MV_INTEGER || v->type == MV_UINT64) && x != floor(x))
        return refuse_state(inst, function, name, x, "an Integer must be a whole number");
    if (x < v->min || x > v->max) {
        snprintf(why, sizeof why, "outside its range [%.17g, %.17g]", v->min, v->max);
        return refuse_state(inst, function, name, x, why);
    }
    if (v->causality == MV_CONSTANT && x != MV_START[v->vr + k]) {
        snprintf(why, sizeof why, "a constant of this FMU (%.17g)", MV_START[v->vr + k]);
        return refuse_state(inst, function, name, x, why);
    }
    if (v->causality == MV_OUTPUT && !s->has_model && x != MV_START[v->vr + k]) {
        snprintf(why, sizeof why, "before exitInitializationMode an output is its start value %.17g",
                 MV_START[v->vr + k]);
        return refuse_state(inst, function, name, x, why);
    }
    return DSI_OK;   /* outputs, calculated parameters and time of a started model are computed from its core */
}

/* everything of a state but its core part (which the core checks, ds_state_set) */
static int check_state(ds_inst *inst, const char *function, const dsi_state *s)
{
    int i, k, started = s->phase == PH_STEP || s->phase == PH_TERMINATED;
    if (s->phase < PH_INSTANTIATED || s->phase > PH_TERMINATED)
        return refuse_state(inst, function, "phase", s->phase, "not a phase of this FMU (0 to 3)");
    if (s->has_model != started)
        return refuse_state(inst, function, "has_model", s->has_model, "inconsistent with its phase");
    if (s->n < 0 || (double)s->n >= DSI_MAX_COUNT || (!started && s->n != 0))
        return refuse_state(inst, function, "n", (double)s->n,
                            "the internal step count must be in [0, 2^52) (0 before exitInitializationMode)");
    for (i = 0; i < MV_N_VARS; i++)
        for (k = 0; k < MV_VARS[i].count; k++)
            if (check_state_value(inst, function, s, &MV_VARS[i], k)) return DSI_ERROR;
    if (check_start(inst, function, "FMU state rejected: t0", s->t0, s->val[VR_h])) return DSI_ERROR;
    if (!isfinite(s->host_next))
        return refuse_state(inst, function, "host_next", s->host_next, "the host's clock must be finite");
    return DSI_OK;
}

/* the core part of a state into m (atomic: refused -> m unchanged) */
static int set_core(ds_inst *inst, const char *function, ds_model *m, const dsi_state *s)
{
    ds_error e;
    char why[96];
    long n = model_state_size(m);
    if (s->core_n != n) {
        snprintf(why, sizeof why, "the model has %ld state values", n);
        return refuse_state(inst, function, "core_n", (double)s->core_n, why);
    }
    if (model_state_steps(m, s->core) != (double)s->n) {
        snprintf(why, sizeof why, "differs from the core's step count %.17g", model_state_steps(m, s->core));
        return refuse_state(inst, function, "n", (double)s->n, why);
    }
    memset(&e, 0, sizeof e);
    if (model_state_set(m, s->core, &e) != DS_OK) {
        core_error(inst, function, "FMU state rejected by the core", &e);
        return DSI_ERROR;
    }
    return DSI_OK;
}

/* apply a state: atomic, every check and allocation before the instance changes */
static int apply_state(ds_inst *inst, const char *function, const dsi_state *s)
{
    char *text = NULL;
    if (check_state(inst, function, s)) return DSI_ERROR;
    if (s->text && !(text = copy_text(s->text))) {
        dsi_error(inst, "%s: out of memory", function);
        return DSI_ERROR;
    }
    if (s->has_model) {
        int reuse = inst->m && same_parameters(s->val, inst->built) && s->core_n == inst->state_n &&
                    inst->t0 == s->t0;
        ds_error e;
        ds_model *m = inst->m;
        memset(&e, 0, sizeof e);
        if (!reuse && !(m = model_new(s->val, s->t0, &e))) {
            build_error(inst, function, "FMU state rejected: its parameters are refused", s->val, s->t0, &e);
            free(text);
            return DSI_ERROR;
        }
        if (set_core(inst, function, m, s)) {
            if (!reuse) model_free(m);
            free(text);
            return DSI_ERROR;
        }
        if (!reuse && install_model(inst, function, m)) {
            free(text);
            return DSI_ERROR;
        }
        memcpy(inst->built, s->val, MV_N_VALUES * sizeof(double));
    } else {
        drop_model(inst);
    }
    memcpy(inst->val, s->val, MV_N_VALUES * sizeof(double));
    free(inst->text);
    inst->text = text;
    inst->phase = s->phase;
    inst->t0 = s->t0;
    inst->n = s->n;
    inst->host_next = s->host_next;
    if (inst->m) model_outputs(inst->m, inst->val);
    return DSI_OK;
}

int dsi_set_state(ds_inst *inst, const char *function, const void *state)
{
    const dsi_state *s = as_state(inst, function, state);
    if (!s) return DSI_ERROR;
    return apply_state(inst, function, s);
}

int dsi_free_state(ds_inst *inst, const char *function, void **state)
{
    dsi_state *s;
    if (!state) {
        dsi_error(inst, "%s: FMUstate pointer is NULL", function);
        return DSI_ERROR;
    }
    if (!*state) return DSI_OK;
    s = as_state(inst, function, *state);
    if (!s) return DSI_ERROR;
    drop_state(inst, s);
    *state = NULL;
    return DSI_OK;
}

/* serialized layout (little-endian host order, x86-64 / win64):
 *   "DSNATFMU" | u32 version | u32 fmi | u32 n_values | u32 has_model | u64 token hash | u64 total size |
 *   i32 phase | i32 0 | f64 t0 | i64 n | f64 host_next | f64 val[n_values] | i64 core_n | f64 core[core_n] |
 *   u64 text_n | text[text_n] (the String parameter's value, no NUL) | u64 FNV-1a checksum of everything before it */
#define SER_HEAD (8 + 4 * 4 + 8 + 8 + 4 * 2 + 8 + 8 + 8)

static size_t ser_size(const dsi_state *s)
{
    return SER_HEAD + 8 * (size_t)MV_N_VALUES + 8 + 8 * (size_t)(s->has_model ? s->core_n : 0) + 8 +
           (s->text ? strlen(s->text) : 0) + 8;
}

int dsi_serialized_size(ds_inst *inst, const char *function, const void *state, size_t *size)
{
    const dsi_state *s = as_state(inst, function, state);
    if (!s) return DSI_ERROR;
    if (!size) {
        dsi_error(inst, "%s: size pointer is NULL", function);
        return DSI_ERROR;
    }
    *size = ser_size(s);
    return DSI_OK;
}

#define PUT(p, x) (memcpy((p), &(x), sizeof(x)), (p) += sizeof(x))
#define GET(p, x) (memcpy(&(x), (p), sizeof(x)), (p) += sizeof(x))

int dsi_serialize(ds_inst *inst, const char *function, const void *state, unsigned char *buf, size_t size)
{
    const dsi_state *s = as_state(inst, function, state);
    unsigned char *p = buf;
    uint32_t version = SER_VERSION, fmi, nv = MV_N_VALUES, hm;
    uint64_t th = token_hash(), total, sum;
    int32_t phase, zero = 0;
    int64_t n, cn;
    uint64_t tn;
    size_t need;
    if (!s) return DSI_ERROR;
    need = ser_size(s);
    if (!buf) {
        dsi_error(inst, "%s: serializedState buffer is NULL", function);
        return DSI_ERROR;
    }
    if (size < need) {
        dsi_error(inst, "%s: size = %lu bytes: the state needs %lu", function, (unsigned long)size,
                  (unsigned long)need);
        return DSI_ERROR;
    }
    fmi = (uint32_t)inst->fmi;
    hm = (uint32_t)s->has_model;
    total = need;
    phase = s->phase;
    n = s->n;
    cn = s->has_model ? s->core_n : 0;
    memcpy(p, SER_MAGIC, 8);
    p += 8;
    PUT(p, version);
    PUT(p, fmi);
    PUT(p, nv);
    PUT(p, hm);
    PUT(p, th);
    PUT(p, total);
    PUT(p, phase);
    PUT(p, zero);
    PUT(p, s->t0);
    PUT(p, n);
    PUT(p, s->host_next);
    memcpy(p, s->val, 8 * (size_t)MV_N_VALUES);
    p += 8 * (size_t)MV_N_VALUES;
    PUT(p, cn);
    if (cn) {
        memcpy(p, s->core, 8 * (size_t)cn);
        p += 8 * (size_t)cn;
    }
    tn = s->text ? strlen(s->text) : 0;
    PUT(p, tn);
    if (tn) {
        memcpy(p, s->text, (size_t)tn);
        p += tn;
    }
    sum = fnv1a(buf, (size_t)(p - buf), FNV0);
    PUT(p, sum);
    return DSI_OK;   /* only `need` bytes written, whatever the buffer's size */
}

/* the envelope of a serialized state (magic, version, FMU, size, checksum); 0 with *total set, or refused */
static int check_envelope(ds_inst *inst, const char *function, const unsigned char *buf, size_t size, uint64_t *total)
{
    const unsigned char *p = buf + 8;
    uint32_t version, fmi, nv;
    uint64_t th, sum;
    if (size < SER_HEAD || memcmp(buf, SER_MAGIC, 8) != 0) {
        dsi_error(inst, "%s: not a serialized %s state (size %lu bytes)", function, MV_MODEL_ID, (unsigned long)size);
        return DSI_ERROR;
    }
    GET(p, version);
    GET(p, fmi);
    GET(p, nv);
    p += 4;   /* has_model: read with the body */
    GET(p, th);
    GET(p, *total);
    if (version != SER_VERSION) {
        dsi_error(inst, "%s: serialized state version %u, this FMU reads version %u", function, version, SER_VERSION);
        return DSI_ERROR;
    }
    if (th != token_hash() || nv != (uint32_t)MV_N_VALUES || fmi != (uint32_t)inst->fmi) {
        dsi_error(inst, "%s: serialized state of another FMU (FMI %u, %u values; this is %s, FMI %d, %d values)",
                  function, fmi, nv, MV_MODEL_ID, inst->fmi, MV_N_VALUES);
        return DSI_ERROR;
    }
    if (*total > size || *total < SER_HEAD + 8 * (uint64_t)MV_N_VALUES + 24) {
        dsi_error(inst, "%s: serialized state truncated: size = %lu bytes, the state has %lu", function,
                  (unsigned long)size, (unsigned long)*total);
        return DSI_ERROR;
    }
    memcpy(&sum, buf + *total - 8, 8);
    if (sum != fnv1a(buf, (size_t)*total - 8, FNV0)) {
        dsi_error(inst, "%s: serialized state corrupted (checksum mismatch)", function);
        return DSI_ERROR;
    }
    return DSI_OK;
}

int dsi_deserialize(ds_inst *inst, const char *function, const unsigned char *buf, size_t size, void **state)
{
    const unsigned char *p = buf;
    uint32_t hm;
    uint64_t total;
    int32_t phase, zero;
    int64_t n, cn;
    uint64_t tn = 0;
    char *text = NULL;
    dsi_state tmp, *s;
    if (!buf || !state) {
        dsi_error(inst, "%s: %s is NULL", function, buf ? "FMUstate pointer" : "serializedState");
        return DSI_ERROR;
    }
    if (check_envelope(inst, function, buf, size, &total)) return DSI_ERROR;
    memset(&tmp, 0, sizeof tmp);
    memcpy(&hm, buf + 8 + 3 * 4, 4);
    p = buf + 8 + 4 * 4 + 8 + 8;   /* phase */
    GET(p, phase);
    GET(p, zero);
    GET(p, tmp.t0);
    GET(p, n);
    GET(p, tmp.host_next);
    memcpy(tmp.val, p, 8 * (size_t)MV_N_VALUES);
    p += 8 * (size_t)MV_N_VALUES;
    GET(p, cn);
    if (cn >= 0 && (uint64_t)cn <= total / 8 && (uint64_t)(p - buf) + 8 * (uint64_t)cn + 16 <= total)
        memcpy(&tn, p + 8 * cn, 8);
    if (zero != 0 || cn < 0 || (uint64_t)cn > total / 8 || hm > 1 || (!hm && cn) || tn > total ||
        (uint64_t)(p - buf) + 8 * (uint64_t)cn + 8 + tn + 8 != total ||
        memchr(p + 8 * cn + 8, 0, (size_t)tn)) {
        dsi_error(inst, "%s: serialized state inconsistent (%lld core values in %lu bytes)", function,
                  (long long)cn, (unsigned long)total);
        return DSI_ERROR;
    }
    tmp.phase = phase;
    tmp.n = n;
    tmp.has_model = (int)hm;
    if (check_state(inst, function, &tmp)) return DSI_ERROR;   /* the core part is checked when it is set */
    if (tn && !(text = (char *)malloc((size_t)tn + 1))) {
        dsi_error(inst, "%s: out of memory", function);
        return DSI_ERROR;
    }
    if (!(s = new_state(inst, function, (long)cn))) {
        free(text);
        return DSI_ERROR;
    }
    if (cn) memcpy(s->core, p, 8 * (size_t)cn);
    if (tn) {
        memcpy(text, p + 8 * cn + 8, (size_t)tn);
        text[tn] = 0;
        s->text = text;
    }
    s->phase = tmp.phase;
    s->t0 = tmp.t0;
    s->n = tmp.n;
    s->host_next = tmp.host_next;
    memcpy(s->val, tmp.val, sizeof s->val);
    s->has_model = tmp.has_model;
    if (*state && owned(inst, *state)) drop_state(inst, (dsi_state *)*state);   /* a state handed back for reuse */
    *state = s;
    return DSI_OK;
}
