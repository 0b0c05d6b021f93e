/*
 * A host that keeps its own clock, as fixed-step tools do: t += dt in float64, or in float32 with dt itself a
 * float32 (tests/native/test_native_clock.py).  No Python; loads the FMU's shared library and calls FMI 2.0 or 3.0.
 *
 *   clock_host 2|3 LIBRARY TOKEN TIME_VR f64|f32 DT STEPS START H [probe:OFFSET]...
 *
 * Instantiates, initializes at START (no stop time), then STEPS doSteps at the host's clock with step size DT.
 * After every step the FMU's time (FMI 3.0: the variable `time`, value reference TIME_VR; FMI 2.0:
 * fmi2GetRealStatus(fmi2LastSuccessfulTime)) must equal START + n H exactly, n the internal steps so far (DT/H
 * rounded per step).  Then each probe calls doStep at the host's clock + OFFSET and prints its status.
 * Prints "accepted K", "time_checks K", "time_mismatches K", "max_clock_offset_h X" (largest |host clock - FMU
 * time| / H), "host_clock T", "fmu_time T", "probe OFFSET status S".  FMU messages go to stderr.
 * Exit status: 0 (whatever the probes return), 2 usage, 3 load error, 4 instantiate error, 5 a step refused.
 */
#ifndef _WIN32
#define _POSIX_C_SOURCE 200809L
#endif
#include <math.h>
#include "host_common.h"

static void *lib;
static void *sym(const char *name) { return host_need(lib, name); }

static int fmi;
static void *c;
static unsigned time_vr;

static int do_step(double t, double dt)
{
    if (fmi == 2) {
        static int (*f)(void *, double, double, int);
        if (!f) f = (int (*)(void *, double, double, int))sym("fmi2DoStep");
        return f(c, t, dt, 1);
    } else {
        static int (*f)(void *, double, double, int, int *, int *, int *, double *);
        int ev, ts, er;
        double last;
        if (!f) f = (int (*)(void *, double, double, int, int *, int *, int *, double *))sym("fmi3DoStep");
        return f(c, t, dt, 1, &ev, &ts, &er, &last);
    }
}

static double fmu_time(void)
{
    double t = NAN;
    if (fmi == 2) {
        static int (*f)(void *, int, double *);
        if (!f) f = (int (*)(void *, int, double *))sym("fmi2GetRealStatus");
        if (f(c, 2 /* fmi2LastSuccessfulTime */, &t)) return NAN;
    } else {
        static int (*f)(void *, const unsigned *, size_t, double *, size_t);
        if (!f) f = (int (*)(void *, const unsigned *, size_t, double *, size_t))sym("fmi3GetFloat64");
        if (f(c, &time_vr, 1, &t, 1)) return NAN;
    }
    return t;
}

static void *instantiate(const char *token, double start)
{
    void *inst;
    if (fmi == 2) {
        static cb2_t cb = {host_log2, calloc, free, NULL, NULL};
        void *(*f)(const char *, int, const char *, const char *, const cb2_t *, int, int) =
            (void *(*)(const char *, int, const char *, const char *, const cb2_t *, int, int))sym("fmi2Instantiate");
        int (*setup)(void *, int, double, double, int, double) =
            (int (*)(void *, int, double, double, int, double))sym("fmi2SetupExperiment");
        int (*enter)(void *) = (int (*)(void *))sym("fmi2EnterInitializationMode");
        int (*exit_)(void *) = (int (*)(void *))sym("fmi2ExitInitializationMode");
        inst = f("clock", 1, token, "", &cb, 0, 0);
        if (!inst || setup(inst, 0, 0.0, start, 0, 0.0) || enter(inst) || exit_(inst)) return NULL;
    } else {
        void *(*f)(const char *, const char *, const char *, int, int, int, int, const unsigned *, size_t, void *,
                   void (*)(void *, int, const char *, const char *), void *) =
            (void *(*)(const char *, const char *, const char *, int, int, int, int, const unsigned *, size_t, void *,
                       void (*)(void *, int, const char *, const char *), void *))sym("fmi3InstantiateCoSimulation");
        int (*enter)(void *, int, double, double, int, double) =
            (int (*)(void *, int, double, double, int, double))sym("fmi3EnterInitializationMode");
        int (*exit_)(void *) = (int (*)(void *))sym("fmi3ExitInitializationMode");
        inst = f("clock", token, "", 0, 0, 0, 0, NULL, 0, NULL, host_log3, NULL);
        if (!inst || enter(inst, 0, 0.0, start, 0, 0.0) || exit_(inst)) return NULL;
    }
    return inst;
}

int main(int argc, char **argv)
{
    int f32, i;
    long k, steps, mismatches = 0, checks = 0;
    long long n = 0, per_step;
    double dt, start, h, t64, max_off = 0.0, host_dt;
    float t32, dt32;
    if (argc < 10) {
        fprintf(stderr, "usage: clock_host 2|3 LIBRARY TOKEN TIME_VR f64|f32 DT STEPS START H [probe:OFFSET]...\n");
        return 2;
    }
    fmi = atoi(argv[1]);
    time_vr = (unsigned)strtoul(argv[4], NULL, 10);
    f32 = strcmp(argv[5], "f32") == 0;
    dt = strtod(argv[6], NULL);
    steps = strtol(argv[7], NULL, 10);
    start = strtod(argv[8], NULL);
    h = strtod(argv[9], NULL);
    lib = host_open(argv[2]);
    if (!lib) {
        fprintf(stderr, "cannot load %s\n", argv[2]);
        return 3;
    }
    c = instantiate(argv[3], start);
    if (!c) return 4;
    dt32 = (float)dt;
    host_dt = f32 ? (double)dt32 : dt;
    per_step = (long long)floor(host_dt / h + 0.5);
    t64 = start;
    t32 = (float)start;
    for (k = 0; k < steps; k++) {
        double t = f32 ? (double)t32 : t64, now;
        if (do_step(t, host_dt)) {
            fprintf(stderr, "step %ld at t = %.17g refused\n", k, t);
            printf("accepted %ld\n", k);
            return 5;
        }
        n += per_step;
        now = fmu_time();
        checks++;
        if (now != start + (double)n * h) mismatches++;
        if (fabs(t - (start + (double)(n - per_step) * h)) / h > max_off)
            max_off = fabs(t - (start + (double)(n - per_step) * h)) / h;
        if (f32) t32 += dt32;
        else t64 += dt;
    }
    printf("accepted %ld\ntime_checks %ld\ntime_mismatches %ld\nmax_clock_offset_h %.6g\n", steps, checks,
           mismatches, max_off);
    printf("host_clock %.17g\nfmu_time %.17g\nexpected_time %.17g\n", f32 ? (double)t32 : t64, fmu_time(),
           start + (double)n * h);
    for (i = 10; i < argc; i++) {
        double off;
        if (strncmp(argv[i], "probe:", 6) != 0) {
            fprintf(stderr, "bad argument %s\n", argv[i]);
            return 2;
        }
        off = strtod(argv[i] + 6, NULL);
        printf("probe %s status %d\n", argv[i] + 6, do_step((f32 ? (double)t32 : t64) + off, host_dt));
    }
    fflush(stdout);
    return 0;
}
