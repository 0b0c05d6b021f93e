/* FMI 2.0 co-simulation wrapper around one model (model.h) and the shared logic (ds_cosim.c).
 * Written once for every model; the model identifier and GUID come from model_variables.h. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "ds_cosim.h"

#define INST ((ds_inst *)c)
#define GUARD(fn)                       \
    if (!c) return fmi2Error;           \
    const char *const function = fn;    \
    (void)function

/* FMI 2.0's logger takes a printf format.  The message is passed as data: every '%' is doubled, so the
 * format has no conversion at all; a host that formats (as the standard asks) prints the text exactly, and a
 * host that prints the format as it is (fmpy) still shows the text, with "%%" for a '%'. */
static void host_log2(ds_inst *inst, int status, const char *category, const char *message)
{
    const fmi2CallbackFunctions *cb = (const fmi2CallbackFunctions *)inst->cb_logger;
    fmi2Status s = status == DSI_ERROR ? fmi2Error : status == DSI_WARNING ? fmi2Warning : fmi2OK;
    char escaped[2048];
    size_t j = 0;
    if (!cb || !cb->logger) return;
    for (const char *m = message ? message : ""; *m && j + 2 < sizeof escaped; m++) {
        if (*m == '%') escaped[j++] = '%';
        escaped[j++] = *m;
    }
    escaped[j] = '\0';
    cb->logger(cb->componentEnvironment, inst->name, s, category, escaped);
}

static fmi2Status st(int r)
{
    return r == DSI_OK ? fmi2OK : fmi2Error;
}

FMI2_Export const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
FMI2_Export const char *fmi2GetVersion(void) { return fmi2Version; }

typedef struct {
    ds_inst *inst;
    fmi2CallbackFunctions cb;
} inst2;

FMI2_Export fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                          fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn)
{
    ds_inst *inst;
    fmi2CallbackFunctions *cb;
    (void)fmuResourceLocation;   /* the native FMUs need no resources */
    (void)visible;
    cb = (fmi2CallbackFunctions *)calloc(1, sizeof *cb);
    if (!cb) return NULL;
    if (functions) *cb = *functions;
    if (fmuType != fmi2CoSimulation) {
        ds_inst tmp;
        memset(&tmp, 0, sizeof tmp);
        tmp.name = (char *)(instanceName ? instanceName : "?");
        tmp.log = host_log2;
        tmp.cb_logger = cb;
        dsi_error(&tmp, "fmi2Instantiate: fmuType = %d: %s is a co-simulation FMU only (fmi2CoSimulation = 1)",
                  (int)fmuType, DSI_MODEL_ID);
        free(cb);
        return NULL;
    }
    inst = dsi_new(2, instanceName, fmuGUID, host_log2, cb, NULL, loggingOn);
    if (!inst) {
        free(cb);
        return NULL;
    }
    return inst;
}

FMI2_Export void fmi2FreeInstance(fmi2Component c)
{
    void *cb;
    if (!c) return;
    cb = INST->cb_logger;
    dsi_free(INST);
    free(cb);
}

FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                                           const fmi2String categories[])
{
    GUARD("fmi2SetDebugLogging");
    return st(dsi_set_logging(INST, function, loggingOn, nCategories, categories));
}

FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                                           fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    GUARD("fmi2SetupExperiment");
    (void)toleranceDefined;
    (void)tolerance;
    return st(dsi_setup(INST, function, startTime, stopTimeDefined, stopTime));
}

FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    GUARD("fmi2EnterInitializationMode");
    return st(dsi_enter_init(INST, function));
}

FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    GUARD("fmi2ExitInitializationMode");
    return st(dsi_exit_init(INST, function));
}

FMI2_Export fmi2Status fmi2Terminate(fmi2Component c)
{
    GUARD("fmi2Terminate");
    return st(dsi_terminate(INST, function));
}

FMI2_Export fmi2Status fmi2Reset(fmi2Component c)
{
    GUARD("fmi2Reset");
    return st(dsi_reset(INST, function));
}

/* ---------------------------------------------------------------------------------------- get / set */

static fmi2Status get_values(fmi2Component c, const char *function, const fmi2ValueReference vr[], size_t nvr,
                             int type, void *out)
{
    size_t i, slot, count;
    if (nvr == 0) return fmi2OK;
    if (!vr || !out) {
        dsi_error(INST, "%s: %s is NULL with nvr = %lu", function, vr ? "value" : "vr", (unsigned long)nvr);
        return fmi2Error;
    }
    /* FMI 2.0 state machine: no get before fmi2EnterInitializationMode */
    if (dsi_check_phase(INST, function, PHB(PH_INIT) | PHB(PH_STEP) | PHB(PH_TERMINATED))) return fmi2Error;
    dsi_before_get(INST);
    for (i = 0; i < nvr; i++) {
        const mv_var *v = dsi_resolve(INST, function, vr[i], type, &slot, &count);
        if (!v) return fmi2Error;
        if (v->count > 1) dsi_refresh_arrays(INST);
    }
    for (i = 0; i < nvr; i++) {
        double x;
        dsi_resolve(INST, function, vr[i], type, &slot, &count);
        x = INST->val[slot];
        if (type == MV_REAL) ((fmi2Real *)out)[i] = x;
        else if (type == MV_INTEGER) ((fmi2Integer *)out)[i] = (fmi2Integer)x;
        else ((fmi2Boolean *)out)[i] = x != 0.0 ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

static fmi2Status set_values(fmi2Component c, const char *function, const fmi2ValueReference vr[], size_t nvr,
                             int type, const void *in)
{
    size_t i, slot, count;
    const mv_var *v;
    if (nvr == 0) return fmi2OK;
    if (!vr || !in) {
        dsi_error(INST, "%s: %s is NULL with nvr = %lu", function, vr ? "value" : "vr", (unsigned long)nvr);
        return fmi2Error;
    }
    for (int pass = 0; pass < 2; pass++)   /* check every value first: a refused call changes nothing */
        for (i = 0; i < nvr; i++) {
            double x = type == MV_REAL ? ((const fmi2Real *)in)[i]
                     : type == MV_INTEGER ? (double)((const fmi2Integer *)in)[i]
                     : (double)((const fmi2Boolean *)in)[i];
            if (type == MV_BOOLEAN) x = x != 0.0 ? 1.0 : 0.0;
            v = dsi_resolve(INST, function, vr[i], type, &slot, &count);
            if (!v) return fmi2Error;
            if (pass == 0) {
                if (dsi_check_set(INST, function, v, slot - v->vr, x)) return fmi2Error;
            } else {
                INST->val[slot] = x;
            }
        }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    GUARD("fmi2GetReal");
    return get_values(c, function, vr, nvr, MV_REAL, value);
}

FMI2_Export fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      fmi2Integer value[])
{
    GUARD("fmi2GetInteger");
    return get_values(c, function, vr, nvr, MV_INTEGER, value);
}

FMI2_Export fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      fmi2Boolean value[])
{
    GUARD("fmi2GetBoolean");
    return get_values(c, function, vr, nvr, MV_BOOLEAN, value);
}

FMI2_Export fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     fmi2String value[])
{
    GUARD("fmi2GetString");
    if (nvr == 0) return fmi2OK;
    if (!vr || !value) {
        dsi_error(INST, "%s: %s is NULL with nvr = %lu", function, vr ? "value" : "vr", (unsigned long)nvr);
        return fmi2Error;
    }
    if (dsi_check_phase(INST, function, PHB(PH_INIT) | PHB(PH_STEP) | PHB(PH_TERMINATED))) return fmi2Error;
    return st(dsi_get_strings(INST, function, vr, nvr, value));
}

FMI2_Export fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                   const fmi2Real value[])
{
    GUARD("fmi2SetReal");
    return set_values(c, function, vr, nvr, MV_REAL, value);
}

FMI2_Export fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      const fmi2Integer value[])
{
    GUARD("fmi2SetInteger");
    return set_values(c, function, vr, nvr, MV_INTEGER, value);
}

FMI2_Export fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      const fmi2Boolean value[])
{
    GUARD("fmi2SetBoolean");
    return set_values(c, function, vr, nvr, MV_BOOLEAN, value);
}

FMI2_Export fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     const fmi2String value[])
{
    GUARD("fmi2SetString");
    if (nvr == 0) return fmi2OK;
    if (!vr || !value) {
        dsi_error(INST, "%s: %s is NULL with nvr = %lu", function, vr ? "value" : "vr", (unsigned long)nvr);
        return fmi2Error;
    }
    return st(dsi_set_strings(INST, function, vr, nvr, value));
}

/* ---------------------------------------------------------------------------------------- FMU state */

FMI2_Export fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    GUARD("fmi2GetFMUstate");
    return st(dsi_get_state(INST, function, FMUstate));
}

FMI2_Export fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    GUARD("fmi2SetFMUstate");
    return st(dsi_set_state(INST, function, FMUstate));
}

FMI2_Export fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    GUARD("fmi2FreeFMUstate");
    return st(dsi_free_state(INST, function, FMUstate));
}

FMI2_Export fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    GUARD("fmi2SerializedFMUstateSize");
    return st(dsi_serialized_size(INST, function, FMUstate, size));
}

FMI2_Export fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                             size_t size)
{
    GUARD("fmi2SerializeFMUstate");
    return st(dsi_serialize(INST, function, FMUstate, (unsigned char *)serializedState, size));
}

FMI2_Export fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                               fmi2FMUstate *FMUstate)
{
    GUARD("fmi2DeSerializeFMUstate");
    return st(dsi_deserialize(INST, function, (const unsigned char *)serializedState, size, FMUstate));
}

FMI2_Export fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                                    size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                                    size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    GUARD("fmi2GetDirectionalDerivative");
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    dsi_error(INST, "%s: not provided (providesDirectionalDerivative = false)", function);
    return fmi2Error;
}

/* ---------------------------------------------------------------------------------------- co-simulation */

FMI2_Export fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                                   const fmi2Integer order[], const fmi2Real value[])
{
    GUARD("fmi2SetRealInputDerivatives");
    (void)vr; (void)nvr; (void)order; (void)value;
    dsi_error(INST, "%s: not supported (canInterpolateInputs = false)", function);
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                                    const fmi2Integer order[], fmi2Real value[])
{
    GUARD("fmi2GetRealOutputDerivatives");
    (void)vr; (void)nvr; (void)order; (void)value;
    dsi_error(INST, "%s: not supported (maxOutputDerivativeOrder = 0)", function);
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                  fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    GUARD("fmi2DoStep");
    (void)noSetFMUStatePriorToCurrentPoint;
    return st(dsi_do_step(INST, function, currentCommunicationPoint, communicationStepSize));
}

FMI2_Export fmi2Status fmi2CancelStep(fmi2Component c)
{
    GUARD("fmi2CancelStep");
    dsi_error(INST, "%s: doStep is synchronous here; nothing to cancel", function);
    return fmi2Error;
}

static fmi2Status no_status(fmi2Component c, const char *function, int kind)
{
    dsi_error(INST, "%s: status kind %d is not provided (doStep is synchronous)", function, kind);
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    GUARD("fmi2GetStatus");
    (void)value;
    return no_status(c, function, (int)s);
}

FMI2_Export fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    GUARD("fmi2GetRealStatus");
    if (!value) {
        dsi_error(INST, "%s: value is NULL", function);
        return fmi2Error;
    }
    if (s != fmi2LastSuccessfulTime) return no_status(c, function, (int)s);
    if (dsi_check_phase(INST, function, PHB(PH_STEP) | PHB(PH_TERMINATED))) return fmi2Error;
    *value = dsi_time(INST);
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    GUARD("fmi2GetIntegerStatus");
    (void)value;
    return no_status(c, function, (int)s);
}

FMI2_Export fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    GUARD("fmi2GetBooleanStatus");
    if (!value) {
        dsi_error(INST, "%s: value is NULL", function);
        return fmi2Error;
    }
    if (s != fmi2Terminated) return no_status(c, function, (int)s);
    if (dsi_check_phase(INST, function, PHB(PH_STEP) | PHB(PH_TERMINATED))) return fmi2Error;
    *value = fmi2False;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    GUARD("fmi2GetStringStatus");
    (void)value;
    return no_status(c, function, (int)s);
}
