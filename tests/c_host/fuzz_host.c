/*
 * A command host for the fuzzer (benchmarks/fuzz_fmus.py, benchmarks/fuzz_wine.py): it loads native FMU libraries
 * (FMI 2.0 or 3.0 co-simulation; LoadLibrary on Windows, so the win64 DLLs run under wine) and executes one FMI
 * call per line read from stdin, so the fuzzer's Python cases drive a DLL exactly as they drive a library loaded
 * into Python.  A crash of the FMU ends this process (the fuzzer counts it and starts a new one).
 *
 * Doubles travel as the 16 hex digits of their IEEE-754 bits (exact, and independent of the C runtime's printf);
 * FMU states as the hex value of their pointer; serialized states as hex bytes ("-" for none).
 *
 *   load PATH                          -> ok L                  load a library
 *   inst L FMI NAME TOKEN              -> ok I | fail           fmi2Instantiate / fmi3InstantiateCoSimulation
 *   call I FUNCTION                    -> s STATUS              a function of the instance only (fmi3Terminate ...)
 *   setup I T0 STOPDEF STOP            -> s STATUS              fmi2SetupExperiment
 *   enter3 I T0 STOPDEF STOP           -> s STATUS              fmi3EnterInitializationMode
 *   set r|i|u|b I NVR NVAL VR... V...  -> s STATUS              fmi2Set / fmi3Set (Real, Int32, UInt64, Boolean)
 *   get r|i|u|b I NVR NVAL VR...       -> s STATUS V...
 *   step I T DT                        -> s STATUS              fmi2DoStep / fmi3DoStep
 *   gstate I H                         -> s STATUS H            get FMU state (H = 0: a new one, else reused)
 *   sstate I H                         -> s STATUS              set FMU state
 *   fstate I H                         -> s STATUS H            free FMU state (H after the call)
 *   ser I H                            -> s STATUS HEX          serialized size + serialize
 *   deser I HEX                        -> s STATUS H            deserialize into a new state
 *   free I                             -> s 0                   fmiXFreeInstance
 * Before its answer a call prints one line per logged message: "log STATUS CATEGORY MESSAGE" (CATEGORY "-" when
 * NULL, newlines in MESSAGE replaced by spaces).
 */
#ifndef _WIN32
#define _POSIX_C_SOURCE 200809L
#endif
#include <stdint.h>
#include "host_common.h"

#define MAXLIB 1024   /* a campaign unzips every FMU per batch: one library per unzip folder */
#define MAXINST 65536   /* slots are not reused: a campaign instantiates thousands per host process */
#define MAXV 4096

typedef int (*fn0)(void *);

static void *libs[MAXLIB];
static int nlibs;
static struct {
    void *lib, *c;
    int fmi;
} insts[MAXINST];
static int ninsts;

static void *sym(void *lib, const char *name) { return host_sym(lib, name); }

static void print_log(int status, const char *category, const char *msg)
{
    char *p, buf[4096];
    snprintf(buf, sizeof buf, "%s", msg ? msg : "");
    for (p = buf; *p; p++)
        if (*p == '\n' || *p == '\r') *p = ' ';
    printf("log %d %s %s\n", status, category && category[0] ? category : "-", buf);
}

static void logger2(void *env, const char *name, int status, const char *category, const char *fmt, ...)
{
    char msg[4096];
    va_list ap;
    (void)env;
    (void)name;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt ? fmt : "", ap);
    va_end(ap);
    print_log(status, category, msg);
}

static void logger3(void *env, int status, const char *category, const char *message)
{
    (void)env;
    print_log(status, category, message);
}

static double dbl(const char *hex)
{
    uint64_t u = (uint64_t)strtoull(hex, NULL, 16);
    double x;
    memcpy(&x, &u, 8);
    return x;
}

static void put_dbl(double x)
{
    uint64_t u;
    memcpy(&u, &x, 8);
    printf(" %016llx", (unsigned long long)u);
}

static void *ptr(const char *hex) { return (void *)(uintptr_t)strtoull(hex, NULL, 16); }
static void put_ptr(const void *p) { printf(" %llx", (unsigned long long)(uintptr_t)p); }

static unsigned char *unhex(const char *hex, size_t *n)
{
    size_t i, len = strcmp(hex, "-") ? strlen(hex) / 2 : 0;
    unsigned char *b = (unsigned char *)malloc(len + 1);
    for (i = 0; i < len; i++) {
        unsigned v;
        sscanf(hex + 2 * i, "%2x", &v);
        b[i] = (unsigned char)v;
    }
    *n = len;
    return b;
}

/* the instance's function NAME, with the FMI prefix chosen by its version ("GetFMUState" -> fmi2GetFMUstate ...) */
static void *fn(int k, const char *fmi2, const char *fmi3)
{
    void *f = sym(insts[k].lib, insts[k].fmi == 2 ? fmi2 : fmi3);
    if (!f) {
        printf("missing %s\n", insts[k].fmi == 2 ? fmi2 : fmi3);
        fflush(stdout);
        exit(3);
    }
    return f;
}

/* the next space-separated token of the line (an empty string at its end) */
static char *next(char **save)
{
    char *p = *save, *start;
    while (*p == ' ') p++;
    start = p;
    while (*p && *p != ' ') p++;
    if (*p) *p++ = 0;
    *save = p;
    return start;
}

static int do_set(int k, char type, char **save)
{
    unsigned nvr = (unsigned)atoi(next(save)), nval = (unsigned)atoi(next(save)), i;
    static unsigned vr[MAXV];
    static double v[MAXV];
    static int iv[MAXV];
    static unsigned char bv[MAXV];
    static unsigned long long uv[MAXV];
    for (i = 0; i < nvr && i < MAXV; i++) vr[i] = (unsigned)strtoul(next(save), NULL, 10);
    for (i = 0; i < nval && i < MAXV; i++) {
        v[i] = dbl(next(save));
        iv[i] = (int)v[i];
        uv[i] = v[i] >= 0.0 && v[i] < 18446744073709551616.0 ? (unsigned long long)v[i] : 0u;
        bv[i] = (unsigned char)(v[i] != 0.0);
    }
    if (insts[k].fmi == 2) {
        int (*f)(void *, const unsigned *, size_t, const void *) =
            fn(k, type == 'r' ? "fmi2SetReal" : type == 'i' ? "fmi2SetInteger" : "fmi2SetBoolean", "");
        return f(insts[k].c, vr, nvr, type == 'r' ? (const void *)v : (const void *)iv);
    } else {
        int (*f)(void *, const unsigned *, size_t, const void *, size_t) =
            fn(k, "", type == 'r' ? "fmi3SetFloat64" : type == 'i' ? "fmi3SetInt32"
                    : type == 'u' ? "fmi3SetUInt64" : "fmi3SetBoolean");
        return f(insts[k].c, vr, nvr, type == 'r' ? (const void *)v : type == 'i' ? (const void *)iv
                 : type == 'u' ? (const void *)uv : (const void *)bv, nval);
    }
}

static void do_get(int k, char type, char **save)
{
    unsigned nvr = (unsigned)atoi(next(save)), nval = (unsigned)atoi(next(save)), i;
    static unsigned vr[MAXV];
    static double v[MAXV];
    static int iv[MAXV];
    static unsigned char bv[MAXV];
    static unsigned long long uv[MAXV];
    int s;
    for (i = 0; i < nvr && i < MAXV; i++) vr[i] = (unsigned)strtoul(next(save), NULL, 10);
    if (insts[k].fmi == 2) {
        int (*f)(void *, const unsigned *, size_t, void *) =
            fn(k, type == 'r' ? "fmi2GetReal" : type == 'i' ? "fmi2GetInteger" : "fmi2GetBoolean", "");
        s = f(insts[k].c, vr, nvr, type == 'r' ? (void *)v : (void *)iv);
    } else {
        int (*f)(void *, const unsigned *, size_t, void *, size_t) =
            fn(k, "", type == 'r' ? "fmi3GetFloat64" : type == 'i' ? "fmi3GetInt32"
                    : type == 'u' ? "fmi3GetUInt64" : "fmi3GetBoolean");
        s = f(insts[k].c, vr, nvr, type == 'r' ? (void *)v : type == 'i' ? (void *)iv : type == 'u' ? (void *)uv
              : (void *)bv, nval);
    }
    printf("s %d", s);
    for (i = 0; s <= 1 && i < nval && i < MAXV; i++)
        put_dbl(type == 'r' ? v[i] : type == 'i' ? (double)iv[i] : type == 'u' ? (double)uv[i]
                : (double)(insts[k].fmi == 2 ? iv[i] != 0 : bv[i]));
    printf("\n");
}

static void do_step(int k, char **save)
{
    double t = dbl(next(save)), dt = dbl(next(save));
    int s;
    if (insts[k].fmi == 2) {
        int (*f)(void *, double, double, int) = fn(k, "fmi2DoStep", "");
        s = f(insts[k].c, t, dt, 1);
    } else {
        unsigned char ev = 0, term = 0, early = 0;
        double last = 0.0;
        int (*f)(void *, double, double, unsigned char, unsigned char *, unsigned char *, unsigned char *, double *) =
            fn(k, "", "fmi3DoStep");
        s = f(insts[k].c, t, dt, 1, &ev, &term, &early, &last);
    }
    printf("s %d\n", s);
}

static void do_serialize(int k, void *h)
{
    int (*size_f)(void *, void *, size_t *) = fn(k, "fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize");
    int (*ser_f)(void *, void *, unsigned char *, size_t) = fn(k, "fmi2SerializeFMUstate", "fmi3SerializeFMUState");
    size_t n = 0, i;
    unsigned char *buf;
    int s = size_f(insts[k].c, h, &n);
    if (s > 1 || n > ((size_t)1 << 28)) {
        printf("s %d -\n", s > 1 ? s : 3);
        return;
    }
    buf = (unsigned char *)calloc(n + 1, 1);
    s = ser_f(insts[k].c, h, buf, n);
    printf("s %d ", s);
    if (s > 1 || n == 0) printf("-");
    for (i = 0; s <= 1 && i < n; i++) printf("%02x", buf[i]);
    printf("\n");
    free(buf);
}

static int instantiate(char **save)
{
    int l = atoi(next(save)), fmi = atoi(next(save));
    const char *name = next(save), *token = next(save);
    void *c;
    if (ninsts >= MAXINST || l < 0 || l >= nlibs) return -1;
    insts[ninsts].lib = libs[l];
    insts[ninsts].fmi = fmi;
    if (fmi == 2) {
        static cb2_t cb = {logger2, calloc, free, NULL, NULL};
        void *(*f)(const char *, int, const char *, const char *, const cb2_t *, int, int) =
            fn(ninsts, "fmi2Instantiate", "");
        c = f(name, 1, token, "file:///", &cb, 0, 0);
    } else {
        void *(*f)(const char *, const char *, const char *, int, int, int, int, const unsigned *, size_t, void *,
                   void (*)(void *, int, const char *, const char *), void *) = fn(ninsts, "", "fmi3InstantiateCoSimulation");
        c = f(name, token, "", 0, 0, 0, 0, NULL, 0, NULL, logger3, NULL);
    }
    if (!c) return -1;
    insts[ninsts].c = c;
    return ninsts++;
}

static void command(char *line)
{
    char *save = line, *cmd = next(&save);
    int k;
    if (!cmd[0]) return;
    if (!strcmp(cmd, "load")) {
        const char *path = next(&save);
        void *l = host_open(path);
        if (l && nlibs < MAXLIB) {
            libs[nlibs] = l;
            printf("ok %d\n", nlibs++);
        } else printf("fail %s\n", l ? "too-many-libraries" : "load-failed");
        return;
    }
    if (!strcmp(cmd, "inst")) {
        k = instantiate(&save);
        if (k < 0) printf("fail\n");
        else printf("ok %d\n", k);
        return;
    }
    if (!strcmp(cmd, "set") || !strcmp(cmd, "get")) {
        char type = next(&save)[0];
        k = atoi(next(&save));
        if (!strcmp(cmd, "set")) printf("s %d\n", do_set(k, type, &save));
        else do_get(k, type, &save);
        return;
    }
    k = atoi(next(&save));
    if (k < 0 || k >= ninsts) {
        printf("fail\n");
    } else if (!strcmp(cmd, "call")) {
        const char *name = next(&save);
        fn0 f = (fn0)fn(k, name, name);
        printf("s %d\n", f(insts[k].c));
    } else if (!strcmp(cmd, "setup")) {
        double t0 = dbl(next(&save));
        int def = atoi(next(&save));
        double stop = dbl(next(&save));
        int (*f)(void *, int, double, double, int, double) = fn(k, "fmi2SetupExperiment", "");
        printf("s %d\n", f(insts[k].c, 0, 0.0, t0, def, stop));
    } else if (!strcmp(cmd, "enter3")) {
        double t0 = dbl(next(&save));
        int def = atoi(next(&save));
        double stop = dbl(next(&save));
        int (*f)(void *, int, double, double, int, double) = fn(k, "", "fmi3EnterInitializationMode");
        printf("s %d\n", f(insts[k].c, 0, 0.0, t0, def, stop));
    } else if (!strcmp(cmd, "step")) {
        do_step(k, &save);
    } else if (!strcmp(cmd, "gstate") || !strcmp(cmd, "fstate")) {
        void *h = ptr(next(&save));
        int (*f)(void *, void **) = !strcmp(cmd, "gstate") ? fn(k, "fmi2GetFMUstate", "fmi3GetFMUState")
                                                            : fn(k, "fmi2FreeFMUstate", "fmi3FreeFMUState");
        int s = f(insts[k].c, &h);
        printf("s %d", s);
        put_ptr(h);
        printf("\n");
    } else if (!strcmp(cmd, "sstate")) {
        int (*f)(void *, void *) = fn(k, "fmi2SetFMUstate", "fmi3SetFMUState");
        printf("s %d\n", f(insts[k].c, ptr(next(&save))));
    } else if (!strcmp(cmd, "ser")) {
        do_serialize(k, ptr(next(&save)));
    } else if (!strcmp(cmd, "deser")) {
        size_t n;
        unsigned char *b = unhex(next(&save), &n);
        void *h = NULL;
        int (*f)(void *, const unsigned char *, size_t, void **) = fn(k, "fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState");
        int s = f(insts[k].c, b, n, &h);
        free(b);
        printf("s %d", s);
        put_ptr(h);
        printf("\n");
    } else if (!strcmp(cmd, "free")) {
        void (*f)(void *) = fn(k, "fmi2FreeInstance", "fmi3FreeInstance");
        f(insts[k].c);
        insts[k].c = NULL;
        printf("s 0\n");
    } else {
        printf("fail\n");
    }
}

int main(void)
{
    static char line[1 << 24];
    while (fgets(line, sizeof line, stdin)) {
        line[strcspn(line, "\r\n")] = 0;
        if (!strcmp(line, "quit")) break;
        command(line);
        fflush(stdout);
    }
    return 0;
}
