/*
 * FMU states that do not belong to the instance they are passed to (tests/native/test_native_hosts.py: built
 * with -fsanitize=address together with the FMUs' sources, and with mingw-w64 for the win64 DLLs under wine).
 * No Python.
 *
 *   state_host LIB3_A TOKEN_A LIB3_B TOKEN_B LIB2_A TOKEN_A2
 *
 * A: an FMI 3.0 FMU (two instances A1, A2), B: another model's FMI 3.0 FMU, A2': an FMI 2.0 FMU.  Every state
 * function of A1 (get with reuse, set, free, serialized size, serialize) is given: B's state, the FMI 2.0 state, A2's
 * state, a heap block of garbage, and A1's own state with its first bytes overwritten; each call must return
 * fmi3Error (3) and leave A1 working; the FMI 2.0 instance gets A1's state the same way.  Then A1, B and the FMI 2.0
 * instance each make 5 states that the host never frees, and the instances are freed (LeakSanitizer reports the
 * states if the FMU does not free them).  Prints "refused K of N"; exit status 0 when all N were refused and
 * the instances step on afterwards, 1 otherwise, 3 load error, 4 instantiate error.
 */
#ifndef _WIN32
#define _POSIX_C_SOURCE 200809L
#endif
#include "host_common.h"

typedef int (*state_fn)(void *, void *);
typedef int (*pstate_fn)(void *, void **);
typedef int (*size_fn)(void *, void *, size_t *);
typedef int (*ser_fn)(void *, void *, unsigned char *, size_t);

typedef struct {
    int fmi;
    void *lib;
    pstate_fn get, free_;
    state_fn set;
    size_fn size;
    ser_fn ser;
    int (*step2)(void *, double, double, int);
    int (*step3)(void *, double, double, int, int *, int *, int *, double *);
} api;

static void *sym(void *lib, const char *name) { return host_need(lib, name); }

static cb2_t cb2 = {host_log2, calloc, free, NULL, NULL};

static api load(int fmi, const char *path)
{
    api a;
    const char *p = fmi == 2 ? "fmi2" : "fmi3";
    char name[64];
    memset(&a, 0, sizeof a);
    a.fmi = fmi;
    a.lib = host_open(path);
    if (!a.lib) {
        fprintf(stderr, "cannot load %s\n", path);
        exit(3);
    }
#define LOAD(field, type, suffix2, suffix3)                                   \
    snprintf(name, sizeof name, "%s%s", p, fmi == 2 ? suffix2 : suffix3);    \
    a.field = (type)sym(a.lib, name)
    LOAD(get, pstate_fn, "GetFMUstate", "GetFMUState");
    LOAD(free_, pstate_fn, "FreeFMUstate", "FreeFMUState");
    LOAD(set, state_fn, "SetFMUstate", "SetFMUState");
    LOAD(size, size_fn, "SerializedFMUstateSize", "SerializedFMUStateSize");
    LOAD(ser, ser_fn, "SerializeFMUstate", "SerializeFMUState");
    if (fmi == 2) a.step2 = (int (*)(void *, double, double, int))sym(a.lib, "fmi2DoStep");
    else a.step3 = (int (*)(void *, double, double, int, int *, int *, int *, double *))sym(a.lib, "fmi3DoStep");
    return a;
}

static void *start(const api *a, const char *token)
{
    void *c;
    if (a->fmi == 2) {
        void *(*inst)(const char *, int, const char *, const char *, const cb2_t *, int, int) =
            (void *(*)(const char *, int, const char *, const char *, const cb2_t *, int, int))sym(a->lib,
                                                                                                 "fmi2Instantiate");
        int (*setup)(void *, int, double, double, int, double) =
            (int (*)(void *, int, double, double, int, double))sym(a->lib, "fmi2SetupExperiment");
        int (*enter)(void *) = (int (*)(void *))sym(a->lib, "fmi2EnterInitializationMode");
        int (*exit_)(void *) = (int (*)(void *))sym(a->lib, "fmi2ExitInitializationMode");
        c = inst("states", 1, token, "", &cb2, 0, 0);
        if (!c || setup(c, 0, 0.0, 0.0, 0, 0.0) || enter(c) || exit_(c)) exit(4);
    } else {
        void *(*inst)(const char *, const char *, const char *, int, int, int, int, const unsigned *, size_t, void *,
                      void (*)(void *, int, const char *, const char *), void *) =
            (void *(*)(const char *, const char *, const char *, int, int, int, int, const unsigned *, size_t, void *,
                       void (*)(void *, int, const char *, const char *), void *))sym(a->lib,
                                                                                     "fmi3InstantiateCoSimulation");
        int (*enter)(void *, int, double, double, int, double) =
            (int (*)(void *, int, double, double, int, double))sym(a->lib, "fmi3EnterInitializationMode");
        int (*exit_)(void *) = (int (*)(void *))sym(a->lib, "fmi3ExitInitializationMode");
        c = inst("states", token, "", 0, 0, 0, 0, NULL, 0, NULL, host_log3, NULL);
        if (!c || enter(c, 0, 0.0, 0.0, 0, 0.0) || exit_(c)) exit(4);
    }
    return c;
}

static int step(const api *a, void *c, double t)
{
    int ev, ts, er;
    double last;
    return a->fmi == 2 ? a->step2(c, t, 0.01, 1) : a->step3(c, t, 0.01, 1, &ev, &ts, &er, &last);
}

static void free_instance(const api *a, void *c)
{
    void (*f)(void *) = (void (*)(void *))sym(a->lib, a->fmi == 2 ? "fmi2FreeInstance" : "fmi3FreeInstance");
    f(c);
}

static int n_calls, n_refused;

/* every state function of instance c given the foreign state s: each must return Error (3) */
static void refuse_all(const api *a, void *c, void *s, const char *what)
{
    unsigned char buf[64];
    size_t size = 0;
    void *reuse = s, *freed = s;
    int r[5];
    r[0] = a->get(c, &reuse);
    r[1] = a->set(c, s);
    r[2] = a->free_(c, &freed);
    r[3] = a->size(c, s, &size);
    r[4] = a->ser(c, s, buf, sizeof buf);
    for (int i = 0; i < 5; i++) {
        n_calls++;
        if (r[i] == 3) n_refused++;
        else fprintf(stderr, "NOT REFUSED: %s, call %d returned %d\n", what, i, r[i]);
    }
    if (reuse != s || freed != s) fprintf(stderr, "NOT REFUSED: %s: the pointer was changed\n", what);
}

int main(int argc, char **argv)
{
    api a, b, a2;
    void *c1, *c2, *cb, *cf, *s1 = NULL, *s2 = NULL, *sb = NULL, *sf = NULL, *junk;
    unsigned char saved[16];
    int k, ok;
    if (argc != 7) {
        fprintf(stderr, "usage: state_host LIB3_A TOKEN_A LIB3_B TOKEN_B LIB2_A TOKEN_A2\n");
        return 2;
    }
    a = load(3, argv[1]);
    b = load(3, argv[3]);
    a2 = load(2, argv[5]);
    c1 = start(&a, argv[2]);
    c2 = start(&a, argv[2]);
    cb = start(&b, argv[4]);
    cf = start(&a2, argv[6]);
    if (step(&a, c1, 0.0) || step(&a, c2, 0.0) || step(&b, cb, 0.0) || step(&a2, cf, 0.0)) return 1;
    if (a.get(c1, &s1) || a.get(c2, &s2) || b.get(cb, &sb) || a2.get(cf, &sf)) return 1;
    junk = malloc(24);
    memset(junk, 0xab, 24);
    refuse_all(&a, c1, sb, "another model's state");
    refuse_all(&a, c1, sf, "an FMI 2.0 state");
    refuse_all(&a, c1, s2, "another instance's state");
    refuse_all(&a, c1, junk, "garbage");
    refuse_all(&a2, cf, s1, "an FMI 3.0 state in FMI 2.0");
    refuse_all(&a2, cf, junk, "garbage in FMI 2.0");
    memcpy(saved, s1, sizeof saved);   /* the host overwrites the start of its own state */
    memset(s1, 0, sizeof saved);
    n_calls++;
    if (a.set(c1, s1) == 3) n_refused++;
    else fprintf(stderr, "NOT REFUSED: an overwritten state\n");
    memcpy(s1, saved, sizeof saved);
    ok = a.set(c1, s1) == 0 && step(&a, c1, 0.01) == 0 && step(&a2, cf, 0.01) == 0 && step(&b, cb, 0.01) == 0;
    free(junk);
    /* states never freed by the host: the instances free them */
    for (k = 0; k < 5; k++) {
        void *x = NULL, *y = NULL, *z = NULL;
        if (a.get(c1, &x) || b.get(cb, &y) || a2.get(cf, &z)) ok = 0;
    }
    free_instance(&a, c1);
    free_instance(&a, c2);
    free_instance(&b, cb);
    free_instance(&a2, cf);
    printf("refused %d of %d\ninstances step on %s\n", n_refused, n_calls, ok ? "yes" : "no");
    return n_refused == n_calls && ok ? 0 : 1;
}
