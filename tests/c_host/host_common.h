/*
 * What the C test hosts native_host, clock_host, state_host and fuzz_host share: loading an FMU's shared library
 * and its symbols (dlopen, or LoadLibrary for the win64 DLLs under wine), a monotonic clock, the layout of FMI
 * 2.0's callback struct, and the loggers that print a message to stderr as data.  Header-only (each host is one
 * translation unit); a host defines _POSIX_C_SOURCE before including it.
 */
#ifndef HOST_COMMON_H
#define HOST_COMMON_H

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#include <time.h>
#endif

#ifdef __GNUC__
#define HOST_UNUSED __attribute__((unused))
#else
#define HOST_UNUSED
#endif

/* fmi2CallbackFunctions (the ABI of the FMI 2.0 header, without including it) */
typedef struct {
    void (*logger)(void *, const char *, int, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void *stepFinished;
    void *componentEnvironment;
} cb2_t;

/* the library at path, or NULL */
static HOST_UNUSED void *host_open(const char *path)
{
#ifdef _WIN32
    return (void *)LoadLibraryA(path);
#else
    return dlopen(path, RTLD_NOW | RTLD_LOCAL);
#endif
}

/* the symbol name of lib, or NULL */
static HOST_UNUSED void *host_sym(void *lib, const char *name)
{
#ifdef _WIN32
    return (void *)GetProcAddress((HMODULE)lib, name);
#else
    return dlsym(lib, name);
#endif
}

/* the symbol name of lib; a missing one ends the host with exit status 3 (load error) */
static HOST_UNUSED void *host_need(void *lib, const char *name)
{
    void *p = host_sym(lib, name);
    if (!p) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(3);
    }
    return p;
}

/* seconds of a monotonic clock */
static HOST_UNUSED double host_now(void)
{
#ifdef _WIN32
    LARGE_INTEGER f, c;
    QueryPerformanceFrequency(&f);
    QueryPerformanceCounter(&c);
    return (double)c.QuadPart / (double)f.QuadPart;
#else
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
#endif
}

/* FMI 3.0's logMessage: "status=S CATEGORY: MESSAGE" on stderr */
static HOST_UNUSED void host_log3(void *env, int status, const char *category, const char *message)
{
    (void)env;
    fprintf(stderr, "status=%d %s: %s\n", status, category ? category : "", message ? message : "");
}

/* FMI 2.0's logger: the message is a format (the native FMUs double every '%', so it prints as the text) */
static HOST_UNUSED void host_log2(void *env, const char *name, int status, const char *category, const char *fmt, ...)
{
    char msg[4096];
    va_list ap;
    (void)name;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt ? fmt : "", ap);
    va_end(ap);
    host_log3(env, status, category, msg);
}

#endif
