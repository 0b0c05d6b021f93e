/* The co-simulation logic shared by the FMI 2.0 and FMI 3.0 wrappers (one instance type, one set of
 * checks; the wrappers only translate types, statuses and the logger).
 *
 * Rules (documented in docs/fmu.md, "Communication steps", and docs/native_fmus.md):
 * - the FMU's time is always t0 + n h (n internal steps); a communication step size dt is accepted within
 *   DSI_GRID_TOL * h + DSI_STEP_REL_TOL * dt of a multiple k >= 1 of h and advances exactly k steps;
 * - a communication point t is accepted within DSI_POINT_TOL * h of the FMU's time or of the host's clock
 *   (host_next: the previous accepted point plus the previous step size), so a host that accumulates its
 *   time in float64 or float32 runs on; a real jump back or forward is refused;
 * - with a stop time, a step whose end t + dt lies beyond stopTime + DSI_POINT_TOL * h is refused;
 * - one doStep runs at most DSI_MAX_STEPS internal steps;
 * - every refused call logs a message naming the variable/argument and its value (passed to the host
 *   logger as data, category logStatusError, always logged) and leaves the instance as it was.
 */
#ifndef DS_COSIM_H
#define DS_COSIM_H

#include <stddef.h>

#include "model.h"

/* DSI_GRID_TOL, DSI_POINT_TOL, DSI_START_SPACING (relative to h), DSI_STEP_REL_TOL (relative to dt) and
 * DSI_MAX_STEPS (internal steps per doStep) are generated into model_variables.h from the parameter schema
 * (drillstring.model.parameters); so are the log categories MV_LOG_CATEGORIES. */
#define DSI_MAX_COUNT 4503599627370496.0  /* 2^52: internal step counter limit (t0 + n h stays exact in n) */

enum { DSI_OK = 0, DSI_WARNING = 1, DSI_ERROR = 2 };
enum { PH_INSTANTIATED = 0, PH_INIT, PH_STEP, PH_TERMINATED, PH_CONFIG };   /* PH_CONFIG: FMI 3.0 Configuration Mode */

struct ds_inst;
typedef void (*dsi_log_fn)(struct ds_inst *inst, int status, const char *category, const char *message);

typedef struct ds_inst {
    int fmi;                     /* 2 or 3 */
    char *name;
    dsi_log_fn log;              /* set by the wrapper */
    void *cb_logger, *cb_env;    /* host logger and its environment (used by log) */
    unsigned log_on;             /* bit k: MV_LOG_CATEGORIES[k] enabled (errors are logged whatever it says) */
    int phase;
    double t0;
    long long n;                 /* internal steps since t0 */
    double host_next;            /* the host's clock: last accepted point + its step size (initially t0) */
    int stop_defined;            /* stop time of the experiment (set-up; not part of an FMU state) */
    double stop_time;
    double *val;                 /* value of every variable, by value reference */
    double *built;               /* copy of val the model was built from (parameters compared on state set) */
    ds_model *m;
    double *backup;              /* scratch: the model state before a step */
    long state_n;
    int stale;                   /* array outputs not yet written after the last step */
    struct dsi_state *states;    /* FMU states made by this instance and not freed yet (freed with it) */
    char *text;                  /* the String parameter's value (MV_STRING_VR), NULL: its start value "" */
} ds_inst;

ds_inst *dsi_new(int fmi, const char *name, const char *token, dsi_log_fn log, void *cb_logger, void *cb_env,
                 int logging_on);
void dsi_free(ds_inst *inst);   /* frees the FMU states the host did not free too */
void dsi_error(ds_inst *inst, const char *fmt, ...);   /* category logStatusError: always logged */
void dsi_event(ds_inst *inst, const char *fmt, ...);   /* category logEvents: when enabled */
/* fmi2SetDebugLogging / fmi3SetDebugLogging: nCategories = 0 switches every category */
int dsi_set_logging(ds_inst *inst, const char *function, int on, size_t n, const char *const categories[]);
int dsi_check_phase(ds_inst *inst, const char *function, unsigned allowed);   /* allowed: bit mask of PH_* */
#define PHB(p) (1u << (p))

int dsi_setup(ds_inst *inst, const char *function, double start_time, int stop_defined, double stop_time);
int dsi_enter_init(ds_inst *inst, const char *function);
int dsi_exit_init(ds_inst *inst, const char *function);
int dsi_terminate(ds_inst *inst, const char *function);
int dsi_enter_config(ds_inst *inst, const char *function);   /* FMI 3.0: Instantiated -> Configuration Mode */
int dsi_exit_config(ds_inst *inst, const char *function);    /* Configuration Mode -> Instantiated */
int dsi_reset(ds_inst *inst, const char *function);
double dsi_time(const ds_inst *inst);   /* t0 + n h: also lastSuccessfulTime */

/* variables: resolve a value reference for a get/set of the given type; on success *slot is the index
 * into val and *count the number of values (FMI 3.0 arrays, else 1) */
const mv_var *dsi_resolve(ds_inst *inst, const char *function, unsigned vr, int type, size_t *slot,
                          size_t *count);
int dsi_check_set(ds_inst *inst, const char *function, const mv_var *var, size_t element, double value);
void dsi_before_get(ds_inst *inst);
void dsi_refresh_arrays(ds_inst *inst);   /* write the array outputs (node speeds) after a step, on demand */

/* the String parameter (FMI 2.0 DrillString's well.survey): set checks every value (the model reads the text into
 * value slots, model_set_string) and takes all or none; get gives the text (valid until the next set) */
int dsi_set_strings(ds_inst *inst, const char *function, const unsigned *vr, size_t n, const char *const *value);
int dsi_get_strings(ds_inst *inst, const char *function, const unsigned *vr, size_t n, const char **value);

int dsi_do_step(ds_inst *inst, const char *function, double t, double dt);

/* FMU states */
typedef struct dsi_state dsi_state;
int dsi_get_state(ds_inst *inst, const char *function, void **state);
int dsi_set_state(ds_inst *inst, const char *function, const void *state);
int dsi_free_state(ds_inst *inst, const char *function, void **state);
int dsi_serialized_size(ds_inst *inst, const char *function, const void *state, size_t *size);
int dsi_serialize(ds_inst *inst, const char *function, const void *state, unsigned char *buf, size_t size);
int dsi_deserialize(ds_inst *inst, const char *function, const unsigned char *buf, size_t size, void **state);

extern const char *const DSI_MODEL_ID;
extern const char *const DSI_TOKEN;

#endif
