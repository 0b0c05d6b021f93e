/*
 * Minimal FMI 2.0 co-simulation host used by the tests.
 *
 *   fmu_host STOP_TIME STEP  FMU DIR MODEL_ID GUID [r:VR=VALUE | i:VR=VALUE]... [get r:VR | get i:VR]...  [FMU ...]
 *
 * DIR is an unzipped FMU. Every FMU block is dlopen()ed (RTLD_NOW | RTLD_LOCAL, like most importers),
 * instantiated, given its start values, initialised and stepped in lockstep with the others up to
 * STOP_TIME; the requested outputs are printed as "MODEL_ID r:VR = VALUE", then every instance is
 * terminated and freed. No LD_PRELOAD, no Python: whatever the FMU needs it must find on its own.
 * Exit status: 0 on success, 2 usage, 3 load error, 4 instantiate error, 5 FMI call error.
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define MAX_FMUS 8
#define MAX_VARS 64

typedef struct {
    const char *dir, *id, *guid;
    void *lib;
    fmi2Component c;
    int nset, nget;
    char set_type[MAX_VARS];
    fmi2ValueReference set_vr[MAX_VARS];
    double set_val[MAX_VARS];
    char get_type[MAX_VARS];
    fmi2ValueReference get_vr[MAX_VARS];
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *freeInstance;
    fmi2SetupExperimentTYPE *setupExperiment;
    fmi2EnterInitializationModeTYPE *enterInit;
    fmi2ExitInitializationModeTYPE *exitInit;
    fmi2TerminateTYPE *terminate;
    fmi2SetRealTYPE *setReal;
    fmi2SetIntegerTYPE *setInteger;
    fmi2GetRealTYPE *getReal;
    fmi2GetIntegerTYPE *getInteger;
    fmi2DoStepTYPE *doStep;
} Fmu;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env;
    fprintf(stderr, "[%s] status=%d category=%s: %s\n", name ? name : "?", (int)status,
            category ? category : "", message ? message : "");
}

static void *sym(Fmu *f, const char *name)
{
    void *p = dlsym(f->lib, name);
    if (!p) {
        fprintf(stderr, "missing symbol %s in %s: %s\n", name, f->id, dlerror());
        exit(3);
    }
    return p;
}

static int check(fmi2Status s, const char *what, Fmu *f)
{
    if (s != fmi2OK) {
        fprintf(stderr, "%s(%s) returned status %d\n", what, f->id, (int)s);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    Fmu fmus[MAX_FMUS];
    int n = 0;
    if (argc < 4) {
        fprintf(stderr, "usage: fmu_host STOP STEP FMU DIR ID GUID [r:VR=VAL]... [get r:VR]... [FMU ...]\n");
        return 2;
    }
    double stop = atof(argv[1]), step = atof(argv[2]);
    memset(fmus, 0, sizeof fmus);
    for (int a = 3; a < argc; a++) {
        if (strcmp(argv[a], "FMU") == 0) {
            if (n == MAX_FMUS || a + 3 >= argc) return 2;
            fmus[n].dir = argv[a + 1];
            fmus[n].id = argv[a + 2];
            fmus[n].guid = argv[a + 3];
            n++;
            a += 3;
        } else if (n > 0 && strcmp(argv[a], "get") == 0 && a + 1 < argc) {
            Fmu *f = &fmus[n - 1];
            f->get_type[f->nget] = argv[a + 1][0];
            f->get_vr[f->nget++] = (fmi2ValueReference)strtoul(argv[a + 1] + 2, NULL, 10);
            a++;
        } else if (n > 0 && strlen(argv[a]) > 2 && argv[a][1] == ':' && strchr(argv[a], '=')) {
            Fmu *f = &fmus[n - 1];
            f->set_type[f->nset] = argv[a][0];
            f->set_vr[f->nset] = (fmi2ValueReference)strtoul(argv[a] + 2, NULL, 10);
            f->set_val[f->nset++] = atof(strchr(argv[a], '=') + 1);
        } else {
            fprintf(stderr, "bad argument %s\n", argv[a]);
            return 2;
        }
    }

    static fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    for (int k = 0; k < n; k++) {
        Fmu *f = &fmus[k];
        char path[4096], uri[4096];
        snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", f->dir, f->id);
        f->lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
        if (!f->lib) {
            fprintf(stderr, "dlopen %s failed: %s\n", path, dlerror());
            return 3;
        }
        f->instantiate = (fmi2InstantiateTYPE *)sym(f, "fmi2Instantiate");
        f->freeInstance = (fmi2FreeInstanceTYPE *)sym(f, "fmi2FreeInstance");
        f->setupExperiment = (fmi2SetupExperimentTYPE *)sym(f, "fmi2SetupExperiment");
        f->enterInit = (fmi2EnterInitializationModeTYPE *)sym(f, "fmi2EnterInitializationMode");
        f->exitInit = (fmi2ExitInitializationModeTYPE *)sym(f, "fmi2ExitInitializationMode");
        f->terminate = (fmi2TerminateTYPE *)sym(f, "fmi2Terminate");
        f->setReal = (fmi2SetRealTYPE *)sym(f, "fmi2SetReal");
        f->setInteger = (fmi2SetIntegerTYPE *)sym(f, "fmi2SetInteger");
        f->getReal = (fmi2GetRealTYPE *)sym(f, "fmi2GetReal");
        f->getInteger = (fmi2GetIntegerTYPE *)sym(f, "fmi2GetInteger");
        f->doStep = (fmi2DoStepTYPE *)sym(f, "fmi2DoStep");
        snprintf(uri, sizeof uri, "file://%s/resources", f->dir);
        f->c = f->instantiate(f->id, fmi2CoSimulation, f->guid, uri, &callbacks, fmi2False, fmi2False);
        if (!f->c) {
            fprintf(stderr, "fmi2Instantiate(%s) returned NULL\n", f->id);
            return 4;
        }
        for (int i = 0; i < f->nset; i++) {
            fmi2Status s;
            if (f->set_type[i] == 'i') {
                fmi2Integer v = (fmi2Integer)f->set_val[i];
                s = f->setInteger(f->c, &f->set_vr[i], 1, &v);
            } else {
                s = f->setReal(f->c, &f->set_vr[i], 1, &f->set_val[i]);
            }
            if (check(s, "fmi2Set", f)) return 5;
        }
        if (check(f->setupExperiment(f->c, fmi2False, 0.0, 0.0, fmi2True, stop), "fmi2SetupExperiment", f) ||
            check(f->enterInit(f->c), "fmi2EnterInitializationMode", f) ||
            check(f->exitInit(f->c), "fmi2ExitInitializationMode", f))
            return 5;
    }

    long nsteps = (long)(stop / step + 0.5);
    for (long j = 0; j < nsteps; j++) {
        for (int k = 0; k < n; k++) {
            if (check(fmus[k].doStep(fmus[k].c, j * step, step, fmi2True), "fmi2DoStep", &fmus[k])) return 5;
        }
    }

    for (int k = 0; k < n; k++) {
        Fmu *f = &fmus[k];
        for (int i = 0; i < f->nget; i++) {
            if (f->get_type[i] == 'i') {
                fmi2Integer v;
                if (check(f->getInteger(f->c, &f->get_vr[i], 1, &v), "fmi2GetInteger", f)) return 5;
                printf("%s i:%u = %d\n", f->id, f->get_vr[i], (int)v);
            } else {
                fmi2Real v;
                if (check(f->getReal(f->c, &f->get_vr[i], 1, &v), "fmi2GetReal", f)) return 5;
                printf("%s r:%u = %.17g\n", f->id, f->get_vr[i], v);
            }
        }
    }
    for (int k = 0; k < n; k++) {
        if (check(fmus[k].terminate(fmus[k].c), "fmi2Terminate", &fmus[k])) return 5;
        fmus[k].freeInstance(fmus[k].c);
    }
    if (getenv("FMU_HOST_DLCLOSE")) /* unload the binaries too, as importers that reload FMUs do */
        for (int k = 0; k < n; k++) dlclose(fmus[k].lib);
    printf("done\n");
    fflush(stdout);
    return 0;
}
