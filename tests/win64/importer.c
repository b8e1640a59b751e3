/* A minimal FMI 2.0 Co-Simulation importer for the portable-binary smoke test
 * (tests/python/test_portable.py). The same source is compiled twice: with gcc
 * for Linux (loads binaries/linux64/<id>.so with dlopen) and with mingw-w64 for
 * Windows (loads binaries/win64/<id>.dll with LoadLibrary; run under wine64).
 * Both drive the same deterministic input sequence, so their outputs can be
 * compared bit for bit.
 *
 *   importer <unpacked FMU dir> <modelIdentifier> <guid> <steps> <h>
 *            <vr slip> <vr load> <vr speed> <vr wetness> <output vr>...
 *
 * Sequence: fmi2Instantiate (Co-Simulation, resource URI of <dir>/resources)
 * -> fmi2SetupExperiment(0) -> fmi2EnterInitializationMode -> inputs of step 0
 * -> fmi2ExitInitializationMode -> per step k: inputs of step k, fmi2DoStep(k*h, h),
 * fmi2GetReal(outputs) -> fmi2Terminate -> fmi2FreeInstance.
 * Prints one line per step: k, then each output as the 16 hex digits of its
 * IEEE 754 bits and as %.17g. Exit status: 0 ok, 2 usage, 3 the library does not
 * load (the message names the loader's error), 4 a missing FMI function, 5 an
 * FMI call that failed.
 */
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#define PLATFORM "win64"
#define EXT "dll"
#else
#include <dlfcn.h>
#include <limits.h>
#define PLATFORM "linux64"
#define EXT "so"
#endif

#include "../c/fmi2_types.h"

typedef const char *(*GetVersionFn)(void);
typedef fmi2Component (*InstantiateFn)(const char *, int, const char *, const char *, const fmi2CallbackFunctions *,
                                     fmi2Boolean, fmi2Boolean);
typedef void (*FreeInstanceFn)(fmi2Component);
typedef fmi2Status (*SetupExperimentFn)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
typedef fmi2Status (*ComponentOnlyFn)(fmi2Component);
typedef fmi2Status (*SetRealFn)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
typedef fmi2Status (*GetRealFn)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*DoStepFn)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);

static void logger(fmi2ComponentEnvironment env, const char *instance, fmi2Status status, const char *category,
                   const char *message, ...)
{
    va_list ap;
    (void)env;
    fprintf(stderr, "[%s] status %d %s: ", instance ? instance : "?", status, category ? category : "");
    va_start(ap, message);
    vfprintf(stderr, message, ap);
    va_end(ap);
    fputc('\n', stderr);
}

static void *lib;

static void *symbol(const char *name)
{
#ifdef _WIN32
    void *f = (void *)GetProcAddress((HMODULE)lib, name);
#else
    void *f = dlsym(lib, name);
#endif
    if (!f) {
        fprintf(stderr, "the library does not export %s\n", name);
        exit(4);
    }
    return f;
}

static void check(const char *what, fmi2Status status)
{
    if (status != 0 && status != 1) {
        fprintf(stderr, "%s failed with status %d\n", what, status);
        exit(5);
    }
}

/* Appends `s` percent-encoded (RFC 3986 unreserved characters, '/' and the
 * drive colon kept) to `out`. */
static void append_encoded(char *out, size_t size, const char *s)
{
    size_t n = strlen(out);
    for (; *s && n + 4 < size; s++) {
        unsigned char c = (unsigned char)*s;
        if ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || strchr("-._~/:", c))
            out[n++] = (char)c;
        else
            n += (size_t)sprintf(out + n, "%%%02X", c);
    }
    out[n] = '\0';
}

/* The next number in [0, 1) of a fixed 64-bit LCG: exact integer arithmetic and
 * an exact conversion, so both platforms see the same inputs. */
static double next_uniform(uint64_t *x)
{
    *x = *x * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*x >> 11) / 9007199254740992.0; /* 2^53 */
}

static void inputs(int k, int steps, uint64_t *x, fmi2Real u[4])
{
    u[0] = -1.1 + 2.2 * (double)k / (double)(steps > 1 ? steps - 1 : 1); /* slip: the whole curve */
    u[1] = 12000.0 + 26000.0 * next_uniform(x);                           /* load [N] */
    u[2] = 0.5 + 5.0 * next_uniform(x);                                   /* speed [m/s] */
    u[3] = next_uniform(x);                                               /* wetness */
}

int main(int argc, char **argv)
{
    char path[4096], uri[8192];
    fmi2ValueReference in_vr[4], out_vr[64];
    fmi2Real u[4], y[64];
    int steps, n_out, i, k;
    double h;
    uint64_t x = 0x2545F4914F6CDD1DULL;

    if (argc < 11 || argc - 10 > 64) {
        fprintf(stderr, "usage: %s <fmu dir> <modelIdentifier> <guid> <steps> <h> <vr slip> <vr load> <vr speed> "
                        "<vr wetness> <output vr>...\n", argv[0]);
        return 2;
    }
    steps = atoi(argv[4]);
    h = strtod(argv[5], NULL);
    for (i = 0; i < 4; i++)
        in_vr[i] = (fmi2ValueReference)strtoul(argv[6 + i], NULL, 10);
    n_out = argc - 10;
    for (i = 0; i < n_out; i++)
        out_vr[i] = (fmi2ValueReference)strtoul(argv[10 + i], NULL, 10);

    /* The library and the resource URI, from the unpacked FMU's directory. */
#ifdef _WIN32
    {
        char full[4096], *p;
        if (!GetFullPathNameA(argv[1], sizeof full, full, NULL)) {
            fprintf(stderr, "GetFullPathName(%s) failed: error %lu\n", argv[1], (unsigned long)GetLastError());
            return 2;
        }
        if (snprintf(path, sizeof path, "%s\\binaries\\" PLATFORM "\\%s." EXT, full, argv[2]) >= (int)sizeof path) {
            fprintf(stderr, "path too long\n");
            return 2;
        }
        for (p = full; *p; p++)
            if (*p == '\\')
                *p = '/';
        strcpy(uri, "file:///");
        append_encoded(uri, sizeof uri, full);
    }
    /* Standard search order: the DLLs the FMU imports are looked for next to
     * this program first, then in the system directories. */
    lib = (void *)LoadLibraryA(path);
    if (!lib) {
        fprintf(stderr, "LoadLibrary(%s) failed: error %lu\n", path, (unsigned long)GetLastError());
        return 3;
    }
#else
    {
        char full[PATH_MAX];
        if (!realpath(argv[1], full)) {
            perror(argv[1]);
            return 2;
        }
        if (snprintf(path, sizeof path, "%s/binaries/" PLATFORM "/%s." EXT, full, argv[2]) >= (int)sizeof path) {
            fprintf(stderr, "path too long\n");
            return 2;
        }
        strcpy(uri, "file://");
        append_encoded(uri, sizeof uri, full);
    }
    lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen(%s) failed: %s\n", path, dlerror());
        return 3;
    }
#endif
    strncat(uri, "/resources/", sizeof uri - strlen(uri) - 1);

    {
        GetVersionFn get_version = (GetVersionFn)symbol("fmi2GetVersion");
        InstantiateFn instantiate = (InstantiateFn)symbol("fmi2Instantiate");
        FreeInstanceFn free_instance = (FreeInstanceFn)symbol("fmi2FreeInstance");
        SetupExperimentFn setup = (SetupExperimentFn)symbol("fmi2SetupExperiment");
        ComponentOnlyFn enter_init = (ComponentOnlyFn)symbol("fmi2EnterInitializationMode");
        ComponentOnlyFn exit_init = (ComponentOnlyFn)symbol("fmi2ExitInitializationMode");
        ComponentOnlyFn terminate = (ComponentOnlyFn)symbol("fmi2Terminate");
        SetRealFn set_real = (SetRealFn)symbol("fmi2SetReal");
        GetRealFn get_real = (GetRealFn)symbol("fmi2GetReal");
        DoStepFn do_step = (DoStepFn)symbol("fmi2DoStep");
        fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
        fmi2Component c;

        if (strcmp(get_version(), "2.0") != 0) {
            fprintf(stderr, "fmi2GetVersion returned %s\n", get_version());
            return 5;
        }
        c = instantiate("smoke", 1 /* fmi2CoSimulation */, argv[3], uri, &callbacks, 0, 0);
        if (!c) {
            fprintf(stderr, "fmi2Instantiate returned NULL (resource location %s)\n", uri);
            return 5;
        }
        check("fmi2SetupExperiment", setup(c, 0, 0.0, 0.0, 0, 0.0));
        check("fmi2EnterInitializationMode", enter_init(c));
        inputs(0, steps, &x, u);
        check("fmi2SetReal", set_real(c, in_vr, 4, u));
        check("fmi2ExitInitializationMode", exit_init(c));
        for (k = 0; k < steps; k++) {
            if (k > 0) {
                inputs(k, steps, &x, u);
                check("fmi2SetReal", set_real(c, in_vr, 4, u));
            }
            check("fmi2DoStep", do_step(c, k * h, h, 1));
            check("fmi2GetReal", get_real(c, out_vr, (size_t)n_out, y));
            printf("%d", k);
            for (i = 0; i < n_out; i++) {
                uint64_t bits;
                memcpy(&bits, &y[i], sizeof bits);
                printf(" %016llx %.17g", (unsigned long long)bits, y[i]);
            }
            printf("\n");
        }
        check("fmi2Terminate", terminate(c));
        free_instance(c);
    }
    return 0;
}
