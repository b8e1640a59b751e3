/*
 * One co-simulation step through a plain C importer (issue #11): no crate of ours
 * between the master and the FMU, only dlopen and the FMI 2.0 C functions.
 *
 * For every FMU given it creates instances in step mode and measures, per step,
 *   set4_step_get6_vary  one fmi2SetReal of 4 inputs, fmi2DoStep, one fmi2GetReal of
 *                        6 outputs; every input changes every step (the next of
 *                        1024 input sets);
 *   set4_step_get6_held  the same calls, but only the first input (the slip) changes;
 *                        the other three are set to the same values every step (the
 *                        usual case inside one communication step of a master);
 *   step_only            fmi2DoStep alone.
 * Each case runs STEPS steps per round; the rounds of all FMUs and cases are
 * interleaved (round 1 of every FMU and case, then round 2, ...) so that a change of
 * the machine's load hits all of them alike. Per case it prints the fastest, the
 * median and the slowest round in ns per step (CPU time of the thread, see now_ns).
 * Every call's status is checked; the
 * sum of the outputs is printed so that nothing can be optimised away.
 *
 * Usage: step_bench STEPS ROUNDS SPEC [SPEC ...]
 *   SPEC  LABEL|SO|GUID|RESOURCE_URI|VR_IN|VR_OUT|INPUTS
 *         SO            the FMU's binary (binaries/linux64/<modelIdentifier>.so)
 *         RESOURCE_URI  file: URI of the resources folder, or "-" for none
 *         VR_IN, VR_OUT 4 and 6 comma-separated value references
 *         INPUTS        "tyre": slip sweeping -1.1..1.1, load 12-38 kN, speed
 *                       0.5-5.5 m/s, wetness 0..1 (pseudo-random; held: 25.5 kN,
 *                       2.33 m/s, 0.3); "ones": every input 1.0 (for a model whose
 *                       inputs take any value, e.g. Dahlquist's k)
 * Output: one line per FMU and case,
 *   RESULT label=L case=C steps=N rounds=R ns_min=X ns_median=Y ns_max=Z
 * and "CHECKSUM label=L sum=S" per FMU. Exit status 0 when every call returned fmi2OK.
 * The caller pins the process to one core (taskset).
 */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../../../tests/c/fmi2_types.h"

typedef struct {
    fmi2Component (*Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *,
                                 fmi2Boolean, fmi2Boolean);
    void (*FreeInstance)(fmi2Component);
    fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
    fmi2Status (*EnterInitializationMode)(fmi2Component);
    fmi2Status (*ExitInitializationMode)(fmi2Component);
    fmi2Status (*Terminate)(fmi2Component);
    fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
    fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]);
    fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
} Api;

enum { N_IN = 4, N_OUT = 6, N_SETS = 1024, MAX_FMUS = 8, N_CASES = 3, MAX_ROUNDS = 1000 };
static const char *CASE_NAMES[N_CASES] = {"set4_step_get6_vary", "set4_step_get6_held", "step_only"};
static const double H = 1e-3; /* communication step size (s) */

typedef struct {
    char *label, *so, *guid, *uri;
    fmi2ValueReference vr_in[N_IN], vr_out[N_OUT];
    double vary[N_SETS][N_IN], held[N_SETS][N_IN];
    Api api;
    void *lib;
    fmi2Component inst[N_CASES];
    double t[N_CASES];
    double sum;
    double ns[N_CASES][MAX_ROUNDS];
} Fmu;

static Fmu FMUS[MAX_FMUS];
static int g_bad_status;

static void die(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "step_bench: ");
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\n");
    exit(2);
}

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    (void)category;
    if (status == fmi2OK) return;
    va_list ap;
    va_start(ap, message);
    fprintf(stderr, "[%s] status %d: ", name ? name : "?", status);
    vfprintf(stderr, message, ap);
    fprintf(stderr, "\n");
    va_end(ap);
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

static void parse_vrs(const char *text, fmi2ValueReference *out, int n, const char *what) {
    const char *p = text;
    for (int i = 0; i < n; i++) {
        char *end;
        unsigned long v = strtoul(p, &end, 10);
        if (end == p || (i < n - 1 && *end != ',') || (i == n - 1 && *end != '\0'))
            die("%s: expected %d comma-separated value references, got \"%s\"", what, n, text);
        out[i] = (fmi2ValueReference)v;
        p = end + 1;
    }
}

static void fill_inputs(Fmu *f, const char *kind) {
    uint64_t x = 0x2545F4914F6CDD1DULL;
    for (int k = 0; k < N_SETS; k++) {
        double r[3];
        for (int j = 0; j < 3; j++) {
            x = x * 6364136223846793005ULL + 1442695040888963407ULL;
            r[j] = (double)(x >> 11) / 9007199254740992.0;
        }
        if (strcmp(kind, "tyre") == 0) {
            double slip = -1.1 + 2.2 * k / (N_SETS - 1);
            double vary[N_IN] = {slip, 12000.0 + 26000.0 * r[0], 0.5 + 5.0 * r[1], r[2]};
            double held[N_IN] = {slip, 25500.0, 2.33, 0.3};
            memcpy(f->vary[k], vary, sizeof vary);
            memcpy(f->held[k], held, sizeof held);
        } else if (strcmp(kind, "ones") == 0) {
            for (int j = 0; j < N_IN; j++) f->vary[k][j] = f->held[k][j] = 1.0;
        } else {
            die("unknown INPUTS \"%s\" (tyre or ones)", kind);
        }
    }
}

static void *sym(Fmu *f, const char *name) {
    void *p = dlsym(f->lib, name);
    if (!p) die("%s: %s not exported by %s", f->label, name, f->so);
    return p;
}

static void load(Fmu *f, char *spec) {
    char *field[7];
    int n = 0;
    for (char *p = spec; n < 7; n++) {
        field[n] = p;
        char *bar = strchr(p, '|');
        if (!bar) {
            n++;
            break;
        }
        *bar = '\0';
        p = bar + 1;
    }
    if (n != 7) die("a SPEC has 7 fields separated by '|', got %d", n);
    f->label = field[0];
    f->so = field[1];
    f->guid = field[2];
    f->uri = strcmp(field[3], "-") == 0 ? NULL : field[3];
    parse_vrs(field[4], f->vr_in, N_IN, "VR_IN");
    parse_vrs(field[5], f->vr_out, N_OUT, "VR_OUT");
    fill_inputs(f, field[6]);
    f->lib = dlopen(f->so, RTLD_NOW | RTLD_LOCAL);
    if (!f->lib) die("%s: dlopen: %s", f->label, dlerror());
    *(void **)(&f->api.Instantiate) = sym(f, "fmi2Instantiate");
    *(void **)(&f->api.FreeInstance) = sym(f, "fmi2FreeInstance");
    *(void **)(&f->api.SetupExperiment) = sym(f, "fmi2SetupExperiment");
    *(void **)(&f->api.EnterInitializationMode) = sym(f, "fmi2EnterInitializationMode");
    *(void **)(&f->api.ExitInitializationMode) = sym(f, "fmi2ExitInitializationMode");
    *(void **)(&f->api.Terminate) = sym(f, "fmi2Terminate");
    *(void **)(&f->api.GetReal) = sym(f, "fmi2GetReal");
    *(void **)(&f->api.SetReal) = sym(f, "fmi2SetReal");
    *(void **)(&f->api.DoStep) = sym(f, "fmi2DoStep");
    for (int c = 0; c < N_CASES; c++) {
        char name[64];
        snprintf(name, sizeof name, "%s_%d", f->label, c);
        fmi2Component inst = f->api.Instantiate(name, fmi2CoSimulation, f->guid, f->uri, &CALLBACKS, fmi2False, fmi2False);
        if (!inst) die("%s: fmi2Instantiate returned NULL", f->label);
        if (f->api.SetupExperiment(inst, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK ||
            f->api.EnterInitializationMode(inst) != fmi2OK || f->api.ExitInitializationMode(inst) != fmi2OK)
            die("%s: initialisation failed", f->label);
        f->inst[c] = inst;
        f->t[c] = 0.0;
    }
}

/* The CPU time of this thread (ns): on a shared machine the time the thread waits
 * for the core is not counted; on a quiet one it equals the elapsed time. */
static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

/* One round of `steps` steps of case `c`; returns ns per step. */
static double round_of(Fmu *f, int c, long steps) {
    const Api *a = &f->api;
    fmi2Component inst = f->inst[c];
    double t = f->t[c];
    double out[N_OUT] = {0};
    double sum = 0.0;
    int status = 0;
    int k = 0;
    double (*sets)[N_IN] = c == 0 ? f->vary : f->held;
    double start = now_ns();
    if (c == 2) {
        for (long i = 0; i < steps; i++) {
            status |= a->DoStep(inst, t, H, fmi2False);
            t += H;
        }
    } else {
        for (long i = 0; i < steps; i++) {
            status |= a->SetReal(inst, f->vr_in, N_IN, sets[k]);
            status |= a->DoStep(inst, t, H, fmi2False);
            status |= a->GetReal(inst, f->vr_out, N_OUT, out);
            sum += out[0] + out[N_OUT - 1];
            t += H;
            k = (k + 1) & (N_SETS - 1);
        }
    }
    double elapsed = now_ns() - start;
    if (status != fmi2OK) {
        fprintf(stderr, "step_bench: %s %s: a call did not return fmi2OK\n", f->label, CASE_NAMES[c]);
        g_bad_status = 1;
    }
    f->t[c] = t;
    f->sum += sum;
    return elapsed / (double)steps;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    if (argc < 4) {
        fprintf(stderr, "usage: step_bench STEPS ROUNDS LABEL|SO|GUID|RESOURCE_URI|VR_IN|VR_OUT|INPUTS ...\n");
        return 2;
    }
    long steps = atol(argv[1]);
    int rounds = atoi(argv[2]);
    int n = argc - 3;
    if (steps <= 0 || rounds <= 0 || rounds > MAX_ROUNDS) die("STEPS > 0 and ROUNDS in 1..%d", MAX_ROUNDS);
    if (n > MAX_FMUS) die("at most %d FMUs", MAX_FMUS);
    /* STEP_BENCH_CASES=0,2 runs only those cases (for a profiler); the others print 0. */
    int run[N_CASES] = {1, 1, 1};
    const char *only = getenv("STEP_BENCH_CASES");
    if (only) {
        for (int c = 0; c < N_CASES; c++) run[c] = 0;
        for (const char *p = only; *p; p++)
            if (*p >= '0' && *p < '0' + N_CASES) run[*p - '0'] = 1;
    }
    for (int i = 0; i < n; i++) load(&FMUS[i], argv[3 + i]);
    /* Warm-up: one short round of everything (page faults, caches, branch predictors). */
    for (int i = 0; i < n; i++)
        for (int c = 0; c < N_CASES; c++)
            if (run[c]) round_of(&FMUS[i], c, steps / 10 + 1);
    for (int r = 0; r < rounds; r++)
        for (int i = 0; i < n; i++)
            for (int c = 0; c < N_CASES; c++)
                if (run[c]) FMUS[i].ns[c][r] = round_of(&FMUS[i], c, steps);
    for (int i = 0; i < n; i++) {
        Fmu *f = &FMUS[i];
        for (int c = 0; c < N_CASES; c++) {
            double *v = f->ns[c];
            qsort(v, (size_t)rounds, sizeof *v, cmp);
            double median = rounds % 2 ? v[rounds / 2] : 0.5 * (v[rounds / 2 - 1] + v[rounds / 2]);
            printf("RESULT label=%s case=%s steps=%ld rounds=%d ns_min=%.2f ns_median=%.2f ns_max=%.2f\n", f->label,
                   CASE_NAMES[c], steps, rounds, v[0], median, v[rounds - 1]);
        }
        printf("CHECKSUM label=%s sum=%.17g\n", f->label, f->sum);
        for (int c = 0; c < N_CASES; c++) {
            if (f->api.Terminate(f->inst[c]) != fmi2OK) g_bad_status = 1;
            f->api.FreeInstance(f->inst[c]);
        }
    }
    fflush(stdout);
    return g_bad_status ? 1 : 0;
}
