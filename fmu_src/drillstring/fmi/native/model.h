/* The interface between the generic FMI 2.0 / 3.0 co-simulation layer (ds_cosim.c, fmi2Functions.c,
 * fmi3Functions.c) and one model (fmu_src/drillstring/fmi/models/<Model>/model.c).
 *
 * The variable table (value references, names, types, causalities, start values, min/max) is generated
 * per build by fmu_src/drillstring/fmi/native_build.py into model_variables.h, from the same declarations
 * as the modelDescription.xml.  The layer keeps every variable's value in one array of doubles indexed by
 * value reference (Integer and Boolean values stored as exact doubles); an array variable (FMI 3.0
 * node_speed, section.length) occupies `count` consecutive slots starting at its value reference, and in FMI 2.0
 * each element is its own scalar variable (node_speed[i], section[i].length) with value reference vr + i - 1.
 *
 * A model owns no global state; every function is reentrant (many instances per process, any thread).
 */
#ifndef DS_NATIVE_MODEL_H
#define DS_NATIVE_MODEL_H

#include <stddef.h>

#include "dscore.h"

enum { MV_REAL = 0, MV_INTEGER = 1, MV_BOOLEAN = 2, MV_UINT64 = 3, MV_STRING = 4 };   /* UInt64: FMI 3.0 structural
                                                                            * parameters; String: FMI 2.0 well.survey */
enum { MV_PARAMETER = 0, MV_CALCULATED = 1, MV_INPUT = 2, MV_OUTPUT = 3, MV_CONSTANT = 4, MV_INDEPENDENT = 5,
       MV_STRUCTURAL = 6 };
#define MV_IS_PARAMETER(c) ((c) == MV_PARAMETER || (c) == MV_STRUCTURAL)

typedef struct {
    unsigned vr;        /* value reference (first element of an array) */
    int count;          /* 1 for a scalar, n for an array (its value slots: the largest size) */
    int dim;            /* FMI 3.0 array sized by a structural parameter: that parameter's value reference (the
                         * current size is its value); -1: the size is count */
    const char *name;   /* FMI 3.0 name (an array: section.length, node_speed) */
    const char *element;   /* an array: the printf format of element k's name (1-based) in this FMI version:
                            * section[%u].length (2.0), section.length[%u] (3.0), node_speed[%u]; 0 for a scalar */
    int type;           /* MV_REAL, MV_INTEGER, MV_BOOLEAN */
    int causality;      /* MV_PARAMETER ... MV_STRUCTURAL */
    double start;
    double min, max;    /* inclusive bounds; -HUGE_VAL / HUGE_VAL when none is declared */
} mv_var;

typedef struct ds_model ds_model;

/* Build the model from the parameter values in val (indexed by value reference), start time t0.
 * NULL on refusal with e filled (e->variable: an FMU variable name, see model_variable). */
ds_model *model_new(const double *val, double t0, ds_error *e);
void model_free(ds_model *m);
double model_h(const ds_model *m);                      /* internal step [s] */
int model_n_nodes(const ds_model *m);                   /* work per internal step (for the docs) */
/* advance n internal steps with the inputs held at their values in val; atomic on refusal */
int model_step(ds_model *m, long n, const double *val, ds_error *e);
/* write every output (and calculated parameter) into val */
void model_outputs(const ds_model *m, double *val);
/* the scalar outputs only (after every step; the array outputs, node speeds and sensors, are written by
 * model_outputs when a host reads them, since the modal form computes node speeds in O(n^2), sensors in O(n)) */
void model_scalar_outputs(const ds_model *m, double *val);
/* 1 when the complete hidden state is finite */
int model_state_finite(const ds_model *m);
/* calculated parameters from the parameters in val, before the model is built (0 when they cannot be
 * computed from the current values) */
void model_calculated(double *val);
/* the complete hidden state, bit for bit */
long model_state_size(const ds_model *m);
void model_state_get(const ds_model *m, double *out);
int model_state_set(ds_model *m, const double *in, ds_error *e);   /* atomic: refused -> unchanged */
double model_state_steps(const ds_model *m, const double *in);   /* the step count a state vector holds */
/* a model with a String parameter (MV_STRING_VR in model_variables.h): read its text into the value slots after the
 * variables' (VS_survey ..) of val; DS_ERR with e filled (val unchanged) when the text is refused */
int model_set_string(double *val, const char *text, ds_error *e);

#endif
