/* Not part of Reference-FMUs: this build of fmusim has no CVode (SUNDIALS).  CVode is only fmusim's model-exchange
   solver (--solver cvode); co-simulation and model exchange with --solver euler do not use it.  These stand-ins
   of FMICVode.h make --solver cvode fail with a message instead of linking SUNDIALS. */
#include <stddef.h>

#include "FMICVode.h"

FMISolver* FMICVodeCreate(const FMISolverParameters* solverFunctions) {
    if (solverFunctions && solverFunctions->logError) {
        solverFunctions->logError("this fmusim is built without CVode: use --solver euler");
    }
    return NULL;
}

void FMICVodeFree(FMISolver* solver) {
    (void)solver;
}

FMISolverStatus FMICVodeStep(FMISolver* solver, double nextTime, double* timeReached, bool* stateEvent) {
    (void)solver; (void)nextTime; (void)timeReached; (void)stateEvent;
    return FMISolverError;
}

FMISolverStatus FMICVodeReset(FMISolver* solver, double time) {
    (void)solver; (void)time;
    return FMISolverError;
}
