/*
 * A C host for the native FMUs (FMI 2.0 or 3.0 co-simulation), used by tests/native and benchmarks/native_fmu.py.
 * No Python anywhere: it loads the FMU's shared library (dlopen / LoadLibrary) and calls the FMI functions.
 *
 *   native_host 2|3 LIBRARY TOKEN STOP STEP [r:VR=V | i:VR=V | b:VR=V | u:VR=V | s:VR=FILE | ramp:VR=V:T]...
 *               [o:VR[:N]]... [n:VR]... [--series] [--maps]
 *
 * r: and i: take a comma-separated list V1,V2,... (an FMI 3.0 array of that size; FMI 2.0: the variables VR,
 * VR + 1, ...).  u:VR=V (FMI 3.0) sets a UInt64 structural parameter in Configuration Mode, before
 * initialization.  s:VR=FILE (FMI 2.0) sets a String parameter to the text of FILE.  n:VR reads an Integer (FMI 3.0 Int32)
 * output at the end.  The set values are applied in initialization mode (parameters and inputs), then the FMU is stepped from 0 to
 * STOP with STEP, as a tool drives it: before every step the ramp inputs are set (V min(1, t / T)), after every
 * step the o: outputs are read.  Prints "out VR = value" for every o: at the end (N values for an FMI 3.0 array), with
 * --series every step "t v1 v2 ..." of the o: outputs, then "timing instantiate_to_first_step_s=.. run_s=..
 * steps=..".  --maps prints every line of /proc/self/maps that names python and their count (Linux).
 * Exit status: 0 ok, 2 usage, 3 load error, 4 instantiate error, 5 FMI call error.
 */
#ifndef _WIN32
#define _POSIX_C_SOURCE 200809L
#endif
#include "host_common.h"

#define MAXV 64
#define MAXA 256   /* values of one r: / i: list */

static void *lib;
static void *sym(const char *name) { return host_need(lib, name); }

/* ---- FMI types used here (ABI of the FMI 2.0 / 3.0 headers, without including them) */
typedef void *inst_t;

static void print_maps(void)
{
#ifndef _WIN32
    FILE *f = fopen("/proc/self/maps", "r");
    char line[1024];
    int n = 0;
    if (!f) {
        printf("maps unavailable\n");
        return;
    }
    while (fgets(line, sizeof line, f)) {
        char low[1024];
        size_t i;
        for (i = 0; line[i] && i < sizeof low - 1; i++) low[i] = (char)((line[i] >= 'A' && line[i] <= 'Z') ? line[i] + 32 : line[i]);
        low[i] = 0;
        if (strstr(low, "python")) {
            printf("maps_python: %s", line);
            n++;
        }
    }
    fclose(f);
    printf("maps_python_count %d\n", n);
#else
    printf("maps unavailable\n");
#endif
}

#define CHECK(call, what)                                                       \
    do {                                                                        \
        int s_ = (call);                                                        \
        if (s_ != 0) {                                                          \
            fprintf(stderr, "%s returned status %d\n", what, s_);              \
            return 5;                                                           \
        }                                                                       \
    } while (0)

int main(int argc, char **argv)
{
    int fmi, i, nset = 0, nout = 0, series = 0, maps = 0, nramp = 0;
    unsigned ramp_vr[MAXV];
    double ramp_v[MAXV], ramp_t[MAXV];
    char set_t[MAXV];
    unsigned set_vr[MAXV], set_n[MAXV], out_vr[MAXV], out_n[MAXV], u_vr[MAXV];
    unsigned long long u_v[MAXV];
    int nu = 0, nint = 0, nstr = 0;
    unsigned int_vr[MAXV], str_vr[MAXV];
    char *str_v[MAXV];
    double set_v[MAXV][MAXA], stop, step, t0, t1 = 0.0, t2, vals[4096];
    long k, nsteps;
    inst_t c;
    if (argc < 6) {
        fprintf(stderr, "usage: native_host 2|3 LIBRARY TOKEN STOP STEP [r:VR=V|i:VR=V|b:VR=V]... [o:VR[:N]]... "
                        "[--series] [--maps]\n");
        return 2;
    }
    fmi = atoi(argv[1]);
    stop = atof(argv[4]);
    step = atof(argv[5]);
    for (i = 6; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--series")) series = 1;
        else if (!strcmp(a, "--maps")) maps = 1;
        else if (!strncmp(a, "ramp:", 5) && strchr(a, '=') && strchr(strchr(a, '=') + 1, ':') && nramp < MAXV) {
            ramp_vr[nramp] = (unsigned)strtoul(a + 5, NULL, 10);
            ramp_v[nramp] = atof(strchr(a, '=') + 1);
            ramp_t[nramp++] = atof(strchr(strchr(a, '=') + 1, ':') + 1);
        } else if (a[0] == 'o' && a[1] == ':' && nout < MAXV) {
            unsigned n = 1;
            out_vr[nout] = (unsigned)strtoul(a + 2, NULL, 10);
            if (strchr(a + 2, ':')) n = (unsigned)strtoul(strchr(a + 2, ':') + 1, NULL, 10);
            out_n[nout++] = n;
        } else if (a[0] == 'n' && a[1] == ':' && nint < MAXV) {
            int_vr[nint++] = (unsigned)strtoul(a + 2, NULL, 10);
        } else if (a[0] == 's' && a[1] == ':' && strchr(a, '=') && nstr < MAXV) {
            FILE *f = fopen(strchr(a, '=') + 1, "rb");
            long len;
            if (!f) {
                fprintf(stderr, "cannot read %s\n", strchr(a, '=') + 1);
                return 2;
            }
            fseek(f, 0, SEEK_END);
            len = ftell(f);
            fseek(f, 0, SEEK_SET);
            str_v[nstr] = (char *)calloc((size_t)len + 1, 1);
            if (!str_v[nstr] || fread(str_v[nstr], 1, (size_t)len, f) != (size_t)len) return 2;
            fclose(f);
            str_vr[nstr++] = (unsigned)strtoul(a + 2, NULL, 10);
        } else if (a[0] == 'u' && a[1] == ':' && strchr(a, '=') && nu < MAXV) {
            u_vr[nu] = (unsigned)strtoul(a + 2, NULL, 10);
            u_v[nu++] = strtoull(strchr(a, '=') + 1, NULL, 10);
        } else if ((a[0] == 'r' || a[0] == 'i' || a[0] == 'b') && a[1] == ':' && strchr(a, '=') && nset < MAXV) {
            const char *p = strchr(a, '=');
            set_t[nset] = a[0];
            set_vr[nset] = (unsigned)strtoul(a + 2, NULL, 10);
            set_n[nset] = 0;
            do {
                set_v[nset][set_n[nset]++] = atof(p + 1);
                p = strchr(p + 1, ',');
            } while (p && set_n[nset] < MAXA);
            nset++;
        } else {
            fprintf(stderr, "bad argument %s\n", a);
            return 2;
        }
    }
    lib = host_open(argv[2]);
    if (!lib) {
        fprintf(stderr, "cannot load %s\n", argv[2]);
        return 3;
    }
    nsteps = (long)(stop / step + 0.5);
    if (fmi == 2) {
        static cb2_t cb = {host_log2, calloc, free, NULL, NULL};
        inst_t (*inst)(const char *, int, const char *, const char *, const cb2_t *, int, int) = sym("fmi2Instantiate");
        int (*setup)(inst_t, int, double, double, int, double) = sym("fmi2SetupExperiment");
        int (*enter)(inst_t) = sym("fmi2EnterInitializationMode");
        int (*exit_)(inst_t) = sym("fmi2ExitInitializationMode");
        int (*setR)(inst_t, const unsigned *, size_t, const double *) = sym("fmi2SetReal");
        int (*setI)(inst_t, const unsigned *, size_t, const int *) = sym("fmi2SetInteger");
        int (*setB)(inst_t, const unsigned *, size_t, const int *) = sym("fmi2SetBoolean");
        int (*getR)(inst_t, const unsigned *, size_t, double *) = sym("fmi2GetReal");
        int (*getI)(inst_t, const unsigned *, size_t, int *) = sym("fmi2GetInteger");
        int (*setS)(inst_t, const unsigned *, size_t, const char *const *) = sym("fmi2SetString");
        int (*doStep)(inst_t, double, double, int) = sym("fmi2DoStep");
        int (*term)(inst_t) = sym("fmi2Terminate");
        void (*freeI)(inst_t) = sym("fmi2FreeInstance");
        t0 = host_now();
        c = inst("host", 1, argv[3], "file:///", &cb, 0, 0);
        if (!c) return 4;
        CHECK(setup(c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
        CHECK(enter(c), "fmi2EnterInitializationMode");
        for (i = 0; i < nset; i++) {
            unsigned j;
            for (j = 0; j < set_n[i]; j++) {
                unsigned vr = set_vr[i] + j;
                int iv = (int)set_v[i][j];
                if (set_t[i] == 'r') CHECK(setR(c, &vr, 1, &set_v[i][j]), "fmi2SetReal");
                else if (set_t[i] == 'i') CHECK(setI(c, &vr, 1, &iv), "fmi2SetInteger");
                else CHECK(setB(c, &vr, 1, &iv), "fmi2SetBoolean");
            }
        }
        for (i = 0; i < nstr; i++) CHECK(setS(c, &str_vr[i], 1, (const char *const *)&str_v[i]), "fmi2SetString");
        CHECK(exit_(c), "fmi2ExitInitializationMode");
        for (k = 0; k < nsteps; k++) {
            for (i = 0; i < nramp; i++) {
                double x = k * step / ramp_t[i], u = ramp_v[i] * (x < 1.0 ? x : 1.0);
                CHECK(setR(c, &ramp_vr[i], 1, &u), "fmi2SetReal");
            }
            CHECK(doStep(c, k * step, step, 1), "fmi2DoStep");
            if (k == 0) t1 = host_now();
            if (series) printf("%.17g", (k + 1) * step);
            for (i = 0; i < nout; i++) {
                unsigned j;
                for (j = 0; j < out_n[i]; j++) {
                    unsigned vr = out_vr[i] + j;
                    CHECK(getR(c, &vr, 1, vals), "fmi2GetReal");
                    if (series) printf(" %.17g", vals[0]);
                }
            }
            if (series) printf("\n");
        }
        t2 = host_now();
        for (i = 0; i < nout; i++) {
            unsigned j;
            for (j = 0; j < out_n[i]; j++) {
                unsigned vr = out_vr[i] + j;
                CHECK(getR(c, &vr, 1, vals), "fmi2GetReal");
                printf("out %u = %.17g\n", vr, vals[0]);
            }
        }
        for (i = 0; i < nint; i++) {
            int iv;
            CHECK(getI(c, &int_vr[i], 1, &iv), "fmi2GetInteger");
            printf("out %u = %d\n", int_vr[i], iv);
        }
        if (maps) print_maps();
        CHECK(term(c), "fmi2Terminate");
        freeI(c);
    } else {
        inst_t (*inst)(const char *, const char *, const char *, int, int, int, int, const unsigned *, size_t, void *,
                       void (*)(void *, int, const char *, const char *), void *) = sym("fmi3InstantiateCoSimulation");
        int (*enter)(inst_t, int, double, double, int, double) = sym("fmi3EnterInitializationMode");
        int (*exit_)(inst_t) = sym("fmi3ExitInitializationMode");
        int (*setR)(inst_t, const unsigned *, size_t, const double *, size_t) = sym("fmi3SetFloat64");
        int (*setI)(inst_t, const unsigned *, size_t, const int *, size_t) = sym("fmi3SetInt32");
        int (*setB)(inst_t, const unsigned *, size_t, const int *, size_t) = sym("fmi3SetBoolean");
        int (*getR)(inst_t, const unsigned *, size_t, double *, size_t) = sym("fmi3GetFloat64");
        int (*getI)(inst_t, const unsigned *, size_t, int *, size_t) = sym("fmi3GetInt32");
        int (*doStep)(inst_t, double, double, int, int *, int *, int *, double *) = sym("fmi3DoStep");
        int (*term)(inst_t) = sym("fmi3Terminate");
        void (*freeI)(inst_t) = sym("fmi3FreeInstance");
        t0 = host_now();
        c = inst("host", argv[3], "", 0, 0, 0, 0, NULL, 0, NULL, host_log3, NULL);
        if (!c) return 4;
        if (nu) {   /* the structural parameters, in Configuration Mode */
            int (*enterC)(inst_t) = sym("fmi3EnterConfigurationMode");
            int (*exitC)(inst_t) = sym("fmi3ExitConfigurationMode");
            int (*setU)(inst_t, const unsigned *, size_t, const unsigned long long *, size_t) = sym("fmi3SetUInt64");
            CHECK(enterC(c), "fmi3EnterConfigurationMode");
            for (i = 0; i < nu; i++) CHECK(setU(c, &u_vr[i], 1, &u_v[i], 1), "fmi3SetUInt64");
            CHECK(exitC(c), "fmi3ExitConfigurationMode");
        }
        CHECK(enter(c, 0, 0.0, 0.0, 0, 0.0), "fmi3EnterInitializationMode");
        for (i = 0; i < nset; i++) {
            int iv[MAXA];
            unsigned j;
            unsigned char bv = (unsigned char)set_v[i][0];
            for (j = 0; j < set_n[i]; j++) iv[j] = (int)set_v[i][j];
            if (set_t[i] == 'r') CHECK(setR(c, &set_vr[i], 1, set_v[i], set_n[i]), "fmi3SetFloat64");
            else if (set_t[i] == 'i') CHECK(setI(c, &set_vr[i], 1, iv, set_n[i]), "fmi3SetInt32");
            else CHECK(setB(c, &set_vr[i], 1, (const int *)(void *)&bv, 1), "fmi3SetBoolean");
        }
        CHECK(exit_(c), "fmi3ExitInitializationMode");
        for (k = 0; k < nsteps; k++) {
            int ev = 0, ts = 0, er = 0;
            double last = 0.0;
            for (i = 0; i < nramp; i++) {
                double x = k * step / ramp_t[i], u = ramp_v[i] * (x < 1.0 ? x : 1.0);
                CHECK(setR(c, &ramp_vr[i], 1, &u, 1), "fmi3SetFloat64");
            }
            CHECK(doStep(c, k * step, step, 1, &ev, &ts, &er, &last), "fmi3DoStep");
            if (k == 0) t1 = host_now();
            if (series) printf("%.17g", (k + 1) * step);
            for (i = 0; i < nout; i++) {
                unsigned j;
                CHECK(getR(c, &out_vr[i], 1, vals, out_n[i]), "fmi3GetFloat64");
                if (series)
                    for (j = 0; j < out_n[i]; j++) printf(" %.17g", vals[j]);
            }
            if (series) printf("\n");
        }
        t2 = host_now();
        for (i = 0; i < nout; i++) {
            unsigned j;
            CHECK(getR(c, &out_vr[i], 1, vals, out_n[i]), "fmi3GetFloat64");
            for (j = 0; j < out_n[i]; j++) printf("out %u = %.17g\n", out_vr[i] + j, vals[j]);
        }
        for (i = 0; i < nint; i++) {
            int iv;
            CHECK(getI(c, &int_vr[i], 1, &iv, 1), "fmi3GetInt32");
            printf("out %u = %d\n", int_vr[i], iv);
        }
        if (maps) print_maps();
        CHECK(term(c), "fmi3Terminate");
        freeI(c);
    }
    if (nsteps < 1) t1 = host_now();
    printf("timing instantiate_to_first_step_s=%.9f run_s=%.9f steps=%ld\n", t1 - t0, t2 - t0, nsteps);
    return 0;
}
