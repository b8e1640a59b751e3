/*
 * An adversarial FMI 2.0 Co-Simulation importer for the QualityRail FMU (issue #12).
 *
 * It dlopens the FMU's binaries/linux64/QualityRail.so and drives it the way a
 * hostile or buggy master would:
 *   rows    - every case of issue #12 (huge, denormal loads and speeds; FMU states
 *             left to fmi2FreeInstance; status kinds without an answer;
 *             fmi2FreeFMUstate(c, NULL); a white-space instance name; a partly
 *             invalid fmi2SetReal; an image of another FMU);
 *   nulls   - every function with a NULL component;
 *   matrix  - the FMI 2.0 call-order matrix: each function in each reachable state
 *             (instantiated, initializationMode, stepComplete, terminated, error):
 *             allowed -> its answer (fmi2OK, or fmi2Discard / fmi2Error for what this
 *             FMU does not support), not allowed -> fmi2Error with a message;
 *   fuzz    - seeded random inputs (the full f64 range: denormals, +-huge, random bit
 *             patterns, realistic values), step sizes and call sequences, once with
 *             the default parameters and once with every effect on;
 *   leaks   - instantiate/free cycles with FMU states left unfreed (run alone under
 *             valgrind; the sanitized build checks them with LeakSanitizer at exit).
 *
 * Invariants checked on every call: no crash; a status >= fmi2Discard comes with a
 * logged message of that severity; fmi2GetReal / fmi2GetDirectionalDerivative with
 * fmi2OK return only finite numbers. A failure prints the call sequence of the
 * instance since fmi2Instantiate (and the seed), enough to replay it.
 *
 * Usage: adversarial MODE SO URI GUID EFFECTS_URI EFFECTS_GUID OTHER_GUID SEED STEPS VRS
 *   MODE  "suite" (everything) or "leaks" (the leak cycles only)
 *   VRS   "name=vr,name=vr,..." for slip, load, speed, wetness and the outputs
 * The last line is "SUMMARY key=value ..."; the exit status is 0 when nothing failed.
 */
#include <dlfcn.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../c/fmi2_types.h"

typedef struct {
    const char *(*GetTypesPlatform)(void);
    const char *(*GetVersion)(void);
    fmi2Status (*SetDebugLogging)(fmi2Component, fmi2Boolean, size_t, const fmi2String[]);
    fmi2Component (*Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
    void (*FreeInstance)(fmi2Component);
    fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
    fmi2Status (*EnterInitializationMode)(fmi2Component);
    fmi2Status (*ExitInitializationMode)(fmi2Component);
    fmi2Status (*Terminate)(fmi2Component);
    fmi2Status (*Reset)(fmi2Component);
    fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
    fmi2Status (*GetInteger)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Integer[]);
    fmi2Status (*GetBoolean)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Boolean[]);
    fmi2Status (*GetString)(fmi2Component, const fmi2ValueReference[], size_t, fmi2String[]);
    fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]);
    fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Integer[]);
    fmi2Status (*SetBoolean)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Boolean[]);
    fmi2Status (*SetString)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2String[]);
    fmi2Status (*GetFMUstate)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*SetFMUstate)(fmi2Component, fmi2FMUstate);
    fmi2Status (*FreeFMUstate)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*SerializedFMUstateSize)(fmi2Component, fmi2FMUstate, size_t *);
    fmi2Status (*SerializeFMUstate)(fmi2Component, fmi2FMUstate, fmi2Byte[], size_t);
    fmi2Status (*DeSerializeFMUstate)(fmi2Component, const fmi2Byte[], size_t, fmi2FMUstate *);
    fmi2Status (*GetDirectionalDerivative)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2ValueReference[], size_t, const fmi2Real[], fmi2Real[]);
    fmi2Status (*SetRealInputDerivatives)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Integer[], const fmi2Real[]);
    fmi2Status (*GetRealOutputDerivatives)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Integer[], fmi2Real[]);
    fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    fmi2Status (*CancelStep)(fmi2Component);
    fmi2Status (*GetStatus)(fmi2Component, fmi2StatusKind, fmi2Status *);
    fmi2Status (*GetRealStatus)(fmi2Component, fmi2StatusKind, fmi2Real *);
    fmi2Status (*GetIntegerStatus)(fmi2Component, fmi2StatusKind, fmi2Integer *);
    fmi2Status (*GetBooleanStatus)(fmi2Component, fmi2StatusKind, fmi2Boolean *);
    fmi2Status (*GetStringStatus)(fmi2Component, fmi2StatusKind, fmi2String *);
} Api;

static Api F;

/* ---- configuration ---- */
typedef struct {
    const char *name, *uri, *guid;
} Config;
static Config CFG[2];
static const char *OTHER_GUID;
enum { N_IN = 4, N_OUT = 7 };
static fmi2ValueReference VR_IN[N_IN];   /* slip, load, speed, wetness */
static fmi2ValueReference VR_OUT[N_OUT]; /* force, mu, slip_stiffness, x1, y1, y2, x0 */
static const char *IN_NAMES[N_IN] = {"slip", "load", "speed", "wetness"};
static const char *OUT_NAMES[N_OUT] = {"force", "mu", "slip_stiffness", "x1", "y1", "y2", "x0"};
static const fmi2ValueReference VR_UNKNOWN = 4242;

/* ---- the log: messages per call, for "an error status always has a message" ---- */
static long g_messages;        /* all messages */
static long g_severe_messages; /* messages with status >= fmi2Discard */
static char g_last_message[2048];
static char g_last_severe[2048]; /* the last message with status >= fmi2Discard */

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    (void)name;
    (void)category;
    va_list ap;
    va_start(ap, message);
    vsnprintf(g_last_message, sizeof g_last_message, message, ap);
    va_end(ap);
    g_messages++;
    if (status >= fmi2Discard) {
        g_severe_messages++;
        memcpy(g_last_severe, g_last_message, sizeof g_last_severe);
    }
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

/* ---- the record of calls of the current instance, printed on failure ---- */
typedef struct {
    const char *fn;
    int status, n;
    fmi2ValueReference vr[N_OUT];
    double v[N_OUT];
    double a, b;
} Rec;
enum { MAX_RECS = 8192 };
static Rec g_recs[MAX_RECS];
static int g_nrec;
static int g_truncated;
static char g_context[256];

static void rec_reset(const char *fmt, ...) {
    g_nrec = 0;
    g_truncated = 0;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(g_context, sizeof g_context, fmt, ap);
    va_end(ap);
}

static Rec *rec(const char *fn, int status) {
    if (g_nrec >= MAX_RECS) {
        g_truncated = 1;
        return &g_recs[MAX_RECS - 1];
    }
    Rec *r = &g_recs[g_nrec++];
    memset(r, 0, sizeof *r);
    r->fn = fn;
    r->status = status;
    return r;
}

static void print_sequence(void) {
    fprintf(stdout, "  context: %s\n  call sequence (%d calls%s):\n", g_context, g_nrec,
            g_truncated ? ", truncated" : "");
    for (int i = 0; i < g_nrec; i++) {
        const Rec *r = &g_recs[i];
        fprintf(stdout, "    %s(", r->fn);
        for (int k = 0; k < r->n; k++) fprintf(stdout, "%s%u=%.17g", k ? ", " : "", r->vr[k], r->v[k]);
        if (r->n == 0 && (r->a != 0 || r->b != 0)) fprintf(stdout, "%.17g, %.17g", r->a, r->b);
        fprintf(stdout, ") -> %d\n", r->status);
    }
    fprintf(stdout, "  last message: %s\n  last error message: %s\n", g_last_message, g_last_severe);
}

/* ---- results ---- */
static int g_cases, g_failures;
static long g_nonfinite_ok, g_errors_without_message, g_unexpected, g_guard_errors;
static long g_fuzz_steps[2], g_fuzz_instances[2], g_fuzz_expected_errors[2];
static const char *g_case = "?";

static void fail(const char *fmt, ...) {
    g_failures++;
    va_list ap;
    va_start(ap, fmt);
    fprintf(stdout, "FAIL %s: ", g_case);
    vfprintf(stdout, fmt, ap);
    va_end(ap);
    fprintf(stdout, "\n");
    print_sequence();
    fflush(stdout);
}

static void begin(const char *name) {
    g_case = name;
    g_cases++;
    fprintf(stdout, "CASE %s\n", name);
    fflush(stdout);
}

/* A call's result: a status >= fmi2Discard must come with a severe message. */
static long g_mark;
static void mark(void) { g_mark = g_severe_messages; }
static int done(const char *fn, int status) {
    if (status >= fmi2Discard && g_severe_messages == g_mark) {
        g_errors_without_message++;
        rec(fn, status);
        fail("%s returned %d without logging a message", fn, status);
    }
    return status;
}

static void expect(const char *what, int status, int want) {
    if (status != want) fail("%s returned %d, expected %d", what, status, want);
}

static void expect_message(const char *needle) {
    if (!strstr(g_last_severe, needle)) fail("the last error message does not mention \"%s\"", needle);
}

/* ---- wrapped calls (recorded, message-checked) ---- */
static fmi2Component inst_new(const Config *cfg, const char *name, int quiet) {
    mark();
    fmi2Component c = F.Instantiate(name, fmi2CoSimulation, cfg->guid, cfg->uri, &CALLBACKS, fmi2False, fmi2True);
    rec("fmi2Instantiate", c ? 0 : 3);
    if (!c) {
        if (g_severe_messages == g_mark) g_errors_without_message++;
        fail("fmi2Instantiate(%s) returned NULL", name);
        return NULL;
    }
    if (quiet) {
        /* Errors are always passed on; keep warnings and discards, drop the events. */
        fmi2String keep[2] = {"logStatusWarning", "logStatusDiscard"};
        expect("fmi2SetDebugLogging(off)", F.SetDebugLogging(c, fmi2False, 0, NULL), fmi2OK);
        expect("fmi2SetDebugLogging(on)", F.SetDebugLogging(c, fmi2True, 2, keep), fmi2OK);
    }
    return c;
}

static int setup(fmi2Component c) {
    mark();
    return done("fmi2SetupExperiment", F.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
}
static int enter_init(fmi2Component c) {
    mark();
    int s = done("fmi2EnterInitializationMode", F.EnterInitializationMode(c));
    rec("fmi2EnterInitializationMode", s);
    return s;
}
static int exit_init(fmi2Component c) {
    mark();
    int s = done("fmi2ExitInitializationMode", F.ExitInitializationMode(c));
    rec("fmi2ExitInitializationMode", s);
    return s;
}
static int reset(fmi2Component c) {
    mark();
    int s = done("fmi2Reset", F.Reset(c));
    rec("fmi2Reset", s);
    return s;
}
static int set_real(fmi2Component c, const fmi2ValueReference *vr, int n, const double *v) {
    mark();
    int s = done("fmi2SetReal", F.SetReal(c, vr, (size_t)n, v));
    Rec *r = rec("fmi2SetReal", s);
    r->n = n > N_OUT ? N_OUT : n;
    for (int k = 0; k < r->n; k++) {
        r->vr[k] = vr[k];
        r->v[k] = v[k];
    }
    return s;
}
static int do_step(fmi2Component c, double t, double h) {
    mark();
    int s = done("fmi2DoStep", F.DoStep(c, t, h, fmi2True));
    Rec *r = rec("fmi2DoStep", s);
    r->a = t;
    r->b = h;
    return s;
}

/* fmi2GetReal of every output: fmi2OK must mean finite values. Returns the status. */
static int get_outputs(fmi2Component c, double *out) {
    for (int k = 0; k < N_OUT; k++) out[k] = NAN;
    mark();
    int s = done("fmi2GetReal", F.GetReal(c, VR_OUT, N_OUT, out));
    Rec *r = rec("fmi2GetReal", s);
    r->n = N_OUT;
    for (int k = 0; k < N_OUT; k++) {
        r->vr[k] = VR_OUT[k];
        r->v[k] = out[k];
    }
    if (s == fmi2OK) {
        for (int k = 0; k < N_OUT; k++) {
            if (!isfinite(out[k])) {
                g_nonfinite_ok++;
                fail("fmi2GetReal returned %s = %g with fmi2OK", OUT_NAMES[k], out[k]);
                break;
            }
        }
    } else if (strstr(g_last_severe, "non-finite")) {
        g_guard_errors++;
    }
    return s;
}

/* ---- inputs for the rows and the fuzz ---- */
static uint64_t g_rng;
static uint64_t splitmix(uint64_t *x) {
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}
static uint64_t rnd(void) { return splitmix(&g_rng); }
static double uni(double lo, double hi) { return lo + (hi - lo) * ((double)(rnd() >> 11) * 0x1.0p-53); }

static const double SPECIALS[] = {
    0.0, -0.0, 4.9406564584124654e-324, -4.9406564584124654e-324, DBL_MIN, -DBL_MIN, 1e-300, -1e-300,
    1e-12, 1e-3, -1e-3, 0.5, 1.0, -1.0, 1.0000000000000002, -0.9999999999999999, 100.0, -100.0,
    2e4, 1e6, -1e6, 1e7, 1e15, 1e300, -1e300, 1e308, -1e308, DBL_MAX, -DBL_MAX, 3.0e5, 360.0, -360.0};
enum { N_SPECIALS = sizeof SPECIALS / sizeof SPECIALS[0] };

static double random_bits(void) {
    for (;;) {
        uint64_t u = rnd();
        double d;
        memcpy(&d, &u, sizeof d);
        if (isfinite(d)) return d;
    }
}

/* A value for input k over the whole f64 range (wetness within its declared [0, 1]). */
static double fuzz_input(int k) {
    static const double realistic[N_IN][2] = {{-1.5, 1.5}, {-2000.0, 40000.0}, {-6.0, 6.0}, {0.0, 1.0}};
    unsigned r = (unsigned)(rnd() % 100);
    if (k == 3) {
        static const double wet[] = {0.0, 4.9406564584124654e-324, DBL_MIN, 1e-300, 0.5, 0.9999999999999999, 1.0};
        if (r < 70) return uni(0.0, 1.0);
        if (r < 90) return wet[rnd() % (sizeof wet / sizeof wet[0])];
        double b = fabs(random_bits());
        return b > 1.0 ? uni(0.0, 1.0) : b;
    }
    if (r < 50) return uni(realistic[k][0], realistic[k][1]);
    if (r < 80) return SPECIALS[rnd() % N_SPECIALS];
    if (r < 90) return uni(-1.0, 1.0) * pow(10.0, uni(-320.0, 308.0));
    return random_bits();
}

/* A step size: mostly ordinary, sometimes denormal, tiny or huge (the end stays finite). */
static double fuzz_step(void) {
    static const double odd[] = {4.9406564584124654e-324, DBL_MIN, 1e-300, 1e-12, 1e-9, 0.5, 10.0, 1e6, 1e100};
    unsigned r = (unsigned)(rnd() % 100);
    if (r < 70) return 1e-3;
    if (r < 90) return uni(1e-6, 0.1);
    if (r < 97) return odd[rnd() % (sizeof odd / sizeof odd[0])];
    double h = fabs(random_bits());
    return h > 0.0 && h < 1e100 ? h : 1e-3;
}

/* ---- driving an instance into a state ---- */
enum { ST_INSTANTIATED, ST_INIT, ST_STEP_COMPLETE, ST_TERMINATED, ST_ERROR, N_ST };
static const char *ST_NAMES[N_ST] = {"instantiated", "initializationMode", "stepComplete", "terminated", "error"};

static fmi2Component drive(const Config *cfg, int st, const char *name) {
    fmi2Component c = inst_new(cfg, name, 0);
    if (!c || st == ST_INSTANTIATED) return c;
    expect("setup", setup(c), fmi2OK);
    expect("enter", enter_init(c), fmi2OK);
    if (st == ST_INIT) return c;
    expect("exit", exit_init(c), fmi2OK);
    expect("step", do_step(c, 0.0, 1e-3), fmi2OK);
    if (st == ST_TERMINATED) {
        mark();
        expect("terminate", done("fmi2Terminate", F.Terminate(c)), fmi2OK);
    } else if (st == ST_ERROR) {
        double nan = NAN;
        expect("set NaN", set_real(c, &VR_IN[0], 1, &nan), fmi2Error);
    }
    return c;
}

/* ---- rows: the cases of issue #12 ---- */
static void run_to_outputs(const Config *cfg, const char *name, const double in[N_IN], double *out, int steps) {
    rec_reset("row %s, parameters %s", name, cfg->name);
    fmi2Component c = inst_new(cfg, name, 0);
    if (!c) return;
    expect("setup", setup(c), fmi2OK);
    expect("enter", enter_init(c), fmi2OK);
    expect("exit", exit_init(c), fmi2OK);
    double t = 0.0;
    double start[N_IN] = {-0.3, 30000.0, 3.0, 0.0};
    expect("set start", set_real(c, VR_IN, N_IN, start), fmi2OK);
    expect("step", do_step(c, t, 1e-3), fmi2OK);
    t += 1e-3;
    expect("set inputs", set_real(c, VR_IN, N_IN, in), fmi2OK);
    for (int k = 0; k < steps; k++) {
        expect("step", do_step(c, t, 1e-3), fmi2OK);
        t += 1e-3;
        /* The wanted behaviour: finite and fmi2OK (an error would need a message). */
        expect("get outputs", get_outputs(c, out), fmi2OK);
    }
    F.FreeInstance(c);
}

static void rows(void) {
    double out[N_OUT];
    struct {
        const char *name;
        int cfg;
        double in[N_IN];
    } cases[] = {
        {"load=1e308", 0, {-0.2, 1e308, 2.0, 0.0}},
        {"load=DBL_MAX", 0, {-0.2, DBL_MAX, 2.0, 0.0}},
        {"load=1e308,effects", 1, {-0.2, 1e308, 2.0, 0.0}},
        {"load=DBL_MAX,effects", 1, {0.4, DBL_MAX, -2.0, 1.0}},
        {"load=denormal,effects", 1, {-0.5, 4.9406564584124654e-324, 3.0, 0.0}},
        {"load=denormal", 0, {-0.5, 4.9406564584124654e-324, 3.0, 0.0}},
        {"load=-DBL_MAX,effects", 1, {-0.5, -DBL_MAX, 3.0, 0.5}},
        {"speed=1e308,effects", 1, {-0.5, 25000.0, 1e308, 0.0}},
        {"speed=-1e308,effects", 1, {-0.5, 25000.0, -1e308, 0.0}},
        {"speed=1e308", 0, {-0.5, 25000.0, 1e308, 0.0}},
        {"slip=+-DBL_MAX,effects", 1, {DBL_MAX, 25000.0, 2.0, 0.3}},
        {"slip=-DBL_MAX,effects", 1, {-DBL_MAX, DBL_MAX, -DBL_MAX, 1.0}},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char name[96];
        snprintf(name, sizeof name, "row:%s", cases[i].name);
        begin(name);
        /* At the row's slip, and at 0 and -0.05, where the slope (slip stiffness) is largest. */
        const double slips[3] = {cases[i].in[0], 0.0, -0.05};
        for (int j = 0; j < 3; j++) {
            double in[N_IN];
            memcpy(in, cases[i].in, sizeof in);
            in[0] = slips[j];
            run_to_outputs(&CFG[cases[i].cfg], name, in, out, 20);
        }
    }

    for (int k = 0; k < 2; k++) {
        begin(k ? "row:GetFMUstate-then-FreeInstance,effects" : "row:GetFMUstate-then-FreeInstance");
        rec_reset("%s", g_case);
        fmi2Component c = drive(&CFG[k], ST_STEP_COMPLETE, "states-left");
        if (!c) continue;
        fmi2FMUstate s1 = NULL, s2 = NULL, s3 = NULL;
        mark();
        expect("get state", done("fmi2GetFMUstate", F.GetFMUstate(c, &s1)), fmi2OK);
        expect("get state", done("fmi2GetFMUstate", F.GetFMUstate(c, &s2)), fmi2OK);
        size_t n = 0;
        expect("size", done("fmi2SerializedFMUstateSize", F.SerializedFMUstateSize(c, s1, &n)), fmi2OK);
        char *buf = malloc(n);
        expect("serialize", done("fmi2SerializeFMUstate", F.SerializeFMUstate(c, s1, buf, n)), fmi2OK);
        expect("deserialize", done("fmi2DeSerializeFMUstate", F.DeSerializeFMUstate(c, buf, n, &s3)), fmi2OK);
        free(buf);
        /* None freed: fmi2FreeInstance must release them (LeakSanitizer / valgrind check). */
        F.FreeInstance(c);
    }

    begin("row:status-kinds-discard");
    for (int st = ST_STEP_COMPLETE; st <= ST_TERMINATED; st++) {
        rec_reset("%s in %s", g_case, ST_NAMES[st]);
        fmi2Component c = drive(&CFG[0], st, "status");
        if (!c) continue;
        for (int kind = -1; kind <= 4; kind++) {
            fmi2Status vs;
            fmi2Real vr;
            fmi2Integer vi;
            fmi2Boolean vb;
            fmi2String vstr = NULL;
            mark();
            int s = done("fmi2GetStatus", F.GetStatus(c, kind, &vs));
            expect("fmi2GetStatus", s, fmi2Discard);
            mark();
            s = done("fmi2GetRealStatus", F.GetRealStatus(c, kind, &vr));
            expect("fmi2GetRealStatus", s, kind == fmi2LastSuccessfulTime ? fmi2OK : fmi2Discard);
            if (s == fmi2OK && !isfinite(vr)) fail("fmi2LastSuccessfulTime is %g", vr);
            mark();
            expect("fmi2GetIntegerStatus", done("fmi2GetIntegerStatus", F.GetIntegerStatus(c, kind, &vi)), fmi2Discard);
            mark();
            s = done("fmi2GetBooleanStatus", F.GetBooleanStatus(c, kind, &vb));
            expect("fmi2GetBooleanStatus", s, kind == fmi2Terminated ? fmi2OK : fmi2Discard);
            mark();
            expect("fmi2GetStringStatus", done("fmi2GetStringStatus", F.GetStringStatus(c, kind, &vstr)), fmi2Discard);
        }
        /* The instance is unharmed. */
        double out[N_OUT];
        expect("get after discards", get_outputs(c, out), fmi2OK);
        if (st == ST_STEP_COMPLETE) expect("step after discards", do_step(c, 1e-3, 1e-3), fmi2OK);
        F.FreeInstance(c);
    }

    begin("row:FreeFMUstate(c,NULL)");
    {
        rec_reset("%s", g_case);
        fmi2Component c = drive(&CFG[0], ST_STEP_COMPLETE, "free-null");
        if (c) {
            mark();
            expect("fmi2FreeFMUstate(c, NULL)", done("fmi2FreeFMUstate", F.FreeFMUstate(c, NULL)), fmi2OK);
            fmi2FMUstate s = NULL;
            expect("fmi2FreeFMUstate(c, &NULL)", done("fmi2FreeFMUstate", F.FreeFMUstate(c, &s)), fmi2OK);
            expect("step after", do_step(c, 1e-3, 1e-3), fmi2OK);
            F.FreeInstance(c);
        }
    }

    begin("row:Instantiate-white-space-name");
    {
        rec_reset("%s", g_case);
        const char *names[] = {"   \t", "", " ", "\n\r\v\f"};
        for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
            long before = g_severe_messages;
            fmi2Component c =
                F.Instantiate(names[i], fmi2CoSimulation, CFG[0].guid, CFG[0].uri, &CALLBACKS, fmi2False, fmi2True);
            if (c) {
                fail("fmi2Instantiate(\"%s\") returned an instance", names[i]);
                F.FreeInstance(c);
            } else if (g_severe_messages == before) {
                g_errors_without_message++;
                fail("fmi2Instantiate(\"%s\") returned NULL without a message", names[i]);
            }
        }
        fmi2Component c = F.Instantiate(NULL, fmi2CoSimulation, CFG[0].guid, CFG[0].uri, &CALLBACKS, 0, 1);
        if (c) fail("fmi2Instantiate(NULL name) returned an instance");
        c = F.Instantiate(" x ", fmi2CoSimulation, CFG[0].guid, CFG[0].uri, &CALLBACKS, 0, 1);
        if (!c) fail("fmi2Instantiate(\" x \") was refused");
        F.FreeInstance(c);
        c = F.Instantiate("wrong-guid", fmi2CoSimulation, OTHER_GUID, CFG[0].uri, &CALLBACKS, 0, 1);
        if (c) fail("fmi2Instantiate with another FMU's GUID returned an instance");
        c = F.Instantiate("no-callbacks", fmi2CoSimulation, CFG[0].guid, CFG[0].uri, NULL, 0, 1);
        if (c) fail("fmi2Instantiate without callbacks returned an instance");
    }

    begin("row:SetReal-valid-and-unknown");
    for (int st = ST_INSTANTIATED; st <= ST_STEP_COMPLETE; st++) {
        rec_reset("%s in %s", g_case, ST_NAMES[st]);
        fmi2Component c = drive(&CFG[0], st, "atomic");
        if (!c) continue;
        fmi2ValueReference vrs[3] = {VR_IN[0], VR_UNKNOWN, VR_IN[1]};
        double before[N_IN] = {0}, after[N_IN] = {0};
        double v[3] = {-0.77, 1.0, 12345.0};
        int pre = st == ST_INSTANTIATED ? fmi2Error : F.GetReal(c, VR_IN, N_IN, before);
        expect("set valid+unknown", set_real(c, vrs, 3, v), fmi2Error);
        expect_message("unknown value reference 4242");
        /* The error state allows reading: nothing of the call was written. */
        if (pre == fmi2OK) {
            mark();
            expect("get inputs", done("fmi2GetReal", F.GetReal(c, VR_IN, N_IN, after)), fmi2OK);
            if (memcmp(before, after, sizeof before) != 0)
                fail("fmi2SetReal with an unknown reference wrote slip=%g load=%g", after[0], after[1]);
        }
        /* Same with a non-finite and an out-of-range value second. */
        expect("reset", reset(c), fmi2OK);
        F.FreeInstance(c);
    }

    begin("row:DeSerialize-image-of-another-FMU");
    {
        rec_reset("%s", g_case);
        /* An image from the effects FMU (another parameter file, so another GUID). */
        fmi2Component a = drive(&CFG[1], ST_STEP_COMPLETE, "image-source");
        fmi2Component b = drive(&CFG[0], ST_STEP_COMPLETE, "image-target");
        if (a && b) {
            fmi2FMUstate s = NULL, d = NULL;
            size_t n = 0;
            mark();
            expect("get", done("fmi2GetFMUstate", F.GetFMUstate(a, &s)), fmi2OK);
            expect("size", done("fmi2SerializedFMUstateSize", F.SerializedFMUstateSize(a, s, &n)), fmi2OK);
            char *buf = malloc(n);
            expect("serialize", done("fmi2SerializeFMUstate", F.SerializeFMUstate(a, s, buf, n)), fmi2OK);
            mark();
            expect("deserialize foreign", done("fmi2DeSerializeFMUstate", F.DeSerializeFMUstate(b, buf, n, &d)),
                   fmi2Error);
            expect_message("GUID");
            if (d) fail("a state was created from a foreign image");
            /* Its own instance takes it back. */
            mark();
            expect("deserialize own", done("fmi2DeSerializeFMUstate", F.DeSerializeFMUstate(a, buf, n, &d)), fmi2OK);
            /* A state of one instance is refused by another. */
            mark();
            expect("set foreign state", done("fmi2SetFMUstate", F.SetFMUstate(b, s)), fmi2Error);
            free(buf);
        }
        F.FreeInstance(a);
        F.FreeInstance(b);
    }
}

/* ---- nulls: every function with a NULL component ---- */
static void nulls(void) {
    begin("nulls");
    rec_reset("%s", g_case);
    fmi2ValueReference vr = VR_OUT[0];
    double d = 0;
    int i = 0;
    fmi2String str = NULL;
    fmi2FMUstate s = NULL;
    size_t n = 0;
    char buf[8] = {0};
    fmi2Status st;
    int r[] = {
        F.SetDebugLogging(NULL, 1, 0, NULL), F.SetupExperiment(NULL, 0, 0, 0, 0, 0),
        F.EnterInitializationMode(NULL), F.ExitInitializationMode(NULL), F.Terminate(NULL), F.Reset(NULL),
        F.GetReal(NULL, &vr, 1, &d), F.GetInteger(NULL, &vr, 1, &i), F.GetBoolean(NULL, &vr, 1, &i),
        F.GetString(NULL, &vr, 1, &str), F.SetReal(NULL, &vr, 1, &d), F.SetInteger(NULL, &vr, 1, &i),
        F.SetBoolean(NULL, &vr, 1, &i), F.SetString(NULL, &vr, 1, &str), F.GetFMUstate(NULL, &s),
        F.SetFMUstate(NULL, s), F.FreeFMUstate(NULL, &s), F.SerializedFMUstateSize(NULL, s, &n),
        F.SerializeFMUstate(NULL, s, buf, 8), F.DeSerializeFMUstate(NULL, buf, 8, &s),
        F.GetDirectionalDerivative(NULL, &vr, 1, &vr, 1, &d, &d), F.SetRealInputDerivatives(NULL, &vr, 1, &i, &d),
        F.GetRealOutputDerivatives(NULL, &vr, 1, &i, &d), F.DoStep(NULL, 0, 1e-3, 1), F.CancelStep(NULL),
        F.GetStatus(NULL, 0, &st), F.GetRealStatus(NULL, fmi2LastSuccessfulTime, &d),
        F.GetIntegerStatus(NULL, 0, &i), F.GetBooleanStatus(NULL, fmi2Terminated, &i),
        F.GetStringStatus(NULL, 0, &str)};
    for (size_t k = 0; k < sizeof r / sizeof r[0]; k++)
        if (r[k] != fmi2Error) fail("function %zu with a NULL component returned %d", k, r[k]);
    F.FreeInstance(NULL);
    if (strcmp(F.GetVersion(), "2.0") != 0) fail("fmi2GetVersion is %s", F.GetVersion());
    if (strcmp(F.GetTypesPlatform(), "default") != 0) fail("fmi2GetTypesPlatform is %s", F.GetTypesPlatform());
}

/* ---- matrix: each function in each state ---- */
enum { OK = 1, DISCARD = 2, UNSUPPORTED = 4 };
#define ANY ((1 << N_ST) - 1)
#define B(s) (1 << (s))
#define SETTABLE (B(ST_INSTANTIATED) | B(ST_INIT) | B(ST_STEP_COMPLETE))
#define GETTABLE (B(ST_INIT) | B(ST_STEP_COMPLETE) | B(ST_TERMINATED) | B(ST_ERROR))
#define STATUS (B(ST_STEP_COMPLETE) | B(ST_TERMINATED))

typedef struct {
    fmi2Component c;
    fmi2FMUstate s;
    char *image;
    size_t size;
    double t;
} Cell;

typedef int (*CellCall)(Cell *);
typedef struct {
    const char *name;
    CellCall call;
    int allowed; /* states (FMI 2.0 Co-Simulation state machine) */
    int answer;  /* when allowed: OK, DISCARD or UNSUPPORTED (fmi2Error: capability off) */
} Entry;

static double g_out;
static fmi2FMUstate g_extra;
static int c_debug(Cell *x) { return F.SetDebugLogging(x->c, fmi2True, 0, NULL); }
static int c_setup(Cell *x) { return F.SetupExperiment(x->c, fmi2False, 0, 0, fmi2False, 0); }
static int c_enter(Cell *x) { return F.EnterInitializationMode(x->c); }
static int c_exit(Cell *x) { return F.ExitInitializationMode(x->c); }
static int c_term(Cell *x) { return F.Terminate(x->c); }
static int c_reset(Cell *x) { return F.Reset(x->c); }
static int c_get_real(Cell *x) { return F.GetReal(x->c, VR_OUT, 1, &g_out); }
static int c_get_int(Cell *x) { int v; return F.GetInteger(x->c, VR_OUT, 0, &v); }
static int c_get_bool(Cell *x) { int v; return F.GetBoolean(x->c, VR_OUT, 0, &v); }
static int c_get_str(Cell *x) { fmi2String v; return F.GetString(x->c, VR_OUT, 0, &v); }
static int c_set_real(Cell *x) { double v = -0.1; return F.SetReal(x->c, VR_IN, 1, &v); }
static int c_set_int(Cell *x) { int v = 0; return F.SetInteger(x->c, VR_IN, 0, &v); }
static int c_set_bool(Cell *x) { int v = 0; return F.SetBoolean(x->c, VR_IN, 0, &v); }
static int c_set_str(Cell *x) { fmi2String v = "x"; return F.SetString(x->c, VR_IN, 0, &v); }
static int c_get_state(Cell *x) { g_extra = NULL; return F.GetFMUstate(x->c, &g_extra); }
static int c_set_state(Cell *x) { return F.SetFMUstate(x->c, x->s); }
static int c_free_state(Cell *x) { return F.FreeFMUstate(x->c, &x->s); }
static int c_size(Cell *x) { size_t n; return F.SerializedFMUstateSize(x->c, x->s, &n); }
static int c_serialize(Cell *x) {
    char *b = malloc(x->size);
    int s = F.SerializeFMUstate(x->c, x->s, b, x->size);
    free(b);
    return s;
}
static int c_deserialize(Cell *x) { g_extra = NULL; return F.DeSerializeFMUstate(x->c, x->image, x->size, &g_extra); }
static int c_dir(Cell *x) { double seed = 1.0; return F.GetDirectionalDerivative(x->c, VR_OUT, 1, VR_IN, 1, &seed, &g_out); }
static int c_in_der(Cell *x) { int o = 1; double v = 0; return F.SetRealInputDerivatives(x->c, VR_IN, 1, &o, &v); }
static int c_out_der(Cell *x) { int o = 1; return F.GetRealOutputDerivatives(x->c, VR_OUT, 1, &o, &g_out); }
static int c_step(Cell *x) { return F.DoStep(x->c, x->t, 1e-3, fmi2True); }
static int c_cancel(Cell *x) { return F.CancelStep(x->c); }
static int c_status(Cell *x) { fmi2Status v; return F.GetStatus(x->c, fmi2DoStepStatus, &v); }
static int c_rstatus(Cell *x) { double v; return F.GetRealStatus(x->c, fmi2LastSuccessfulTime, &v); }
static int c_istatus(Cell *x) { int v; return F.GetIntegerStatus(x->c, fmi2DoStepStatus, &v); }
static int c_bstatus(Cell *x) { int v; return F.GetBooleanStatus(x->c, fmi2Terminated, &v); }
static int c_sstatus(Cell *x) { fmi2String v; return F.GetStringStatus(x->c, fmi2PendingStatus, &v); }

static const Entry MATRIX[] = {
    {"fmi2SetDebugLogging", c_debug, ANY, OK},
    {"fmi2SetupExperiment", c_setup, B(ST_INSTANTIATED), OK},
    {"fmi2EnterInitializationMode", c_enter, B(ST_INSTANTIATED), OK},
    {"fmi2ExitInitializationMode", c_exit, B(ST_INIT), OK},
    {"fmi2Terminate", c_term, B(ST_STEP_COMPLETE), OK},
    {"fmi2Reset", c_reset, ANY, OK},
    {"fmi2GetReal", c_get_real, GETTABLE, OK},
    {"fmi2GetInteger", c_get_int, GETTABLE, OK},
    {"fmi2GetBoolean", c_get_bool, GETTABLE, OK},
    {"fmi2GetString", c_get_str, GETTABLE, OK},
    {"fmi2SetReal", c_set_real, SETTABLE, OK},
    {"fmi2SetInteger", c_set_int, SETTABLE, OK},
    {"fmi2SetBoolean", c_set_bool, SETTABLE, OK},
    {"fmi2SetString", c_set_str, SETTABLE, OK},
    {"fmi2GetFMUstate", c_get_state, ANY, OK},
    {"fmi2SetFMUstate", c_set_state, ANY, OK},
    {"fmi2FreeFMUstate", c_free_state, ANY, OK},
    {"fmi2SerializedFMUstateSize", c_size, ANY, OK},
    {"fmi2SerializeFMUstate", c_serialize, ANY, OK},
    {"fmi2DeSerializeFMUstate", c_deserialize, ANY, OK},
    {"fmi2GetDirectionalDerivative", c_dir, GETTABLE, OK},
    {"fmi2SetRealInputDerivatives", c_in_der, SETTABLE, UNSUPPORTED},
    {"fmi2GetRealOutputDerivatives", c_out_der, B(ST_STEP_COMPLETE) | B(ST_TERMINATED) | B(ST_ERROR), UNSUPPORTED},
    {"fmi2DoStep", c_step, B(ST_STEP_COMPLETE), OK},
    {"fmi2CancelStep", c_cancel, 0, UNSUPPORTED},
    {"fmi2GetStatus", c_status, STATUS, DISCARD},
    {"fmi2GetRealStatus", c_rstatus, STATUS, OK},
    {"fmi2GetIntegerStatus", c_istatus, STATUS, DISCARD},
    {"fmi2GetBooleanStatus", c_bstatus, STATUS, OK},
    {"fmi2GetStringStatus", c_sstatus, STATUS, DISCARD},
};

static void matrix(void) {
    begin("matrix");
    int cells = 0;
    for (size_t f = 0; f < sizeof MATRIX / sizeof MATRIX[0]; f++) {
        for (int st = 0; st < N_ST; st++) {
            const Entry *e = &MATRIX[f];
            rec_reset("matrix: %s in state %s", e->name, ST_NAMES[st]);
            Cell x = {0};
            x.c = drive(&CFG[0], st, "matrix");
            if (!x.c) continue;
            x.t = 1e-3;
            mark();
            expect("fmi2GetFMUstate (matrix set-up)", done("fmi2GetFMUstate", F.GetFMUstate(x.c, &x.s)), fmi2OK);
            expect("size", done("fmi2SerializedFMUstateSize", F.SerializedFMUstateSize(x.c, x.s, &x.size)), fmi2OK);
            x.image = malloc(x.size);
            expect("serialize", done("fmi2SerializeFMUstate", F.SerializeFMUstate(x.c, x.s, x.image, x.size)), fmi2OK);
            int allowed = (e->allowed >> st) & 1;
            int want = !allowed ? fmi2Error : e->answer == OK ? fmi2OK : e->answer == DISCARD ? fmi2Discard : fmi2Error;
            long before = g_severe_messages;
            g_last_severe[0] = 0;
            mark();
            int s = done(e->name, e->call(&x));
            rec(e->name, s);
            cells++;
            if (s != want) {
                fail("%s in state %s returned %d, expected %d", e->name, ST_NAMES[st], s, want);
            } else if (!allowed && (g_severe_messages == before || !strstr(g_last_severe, "must not be called in state"))) {
                fail("%s in state %s: the error message does not name the state: %s", e->name, ST_NAMES[st],
                     g_last_severe);
            }
            free(x.image);
            F.FreeInstance(x.c); /* frees x.s and g_extra when they were not freed */
        }
    }
    /* fmi2FreeInstance in each state (the last call on an instance). */
    for (int st = 0; st < N_ST; st++) {
        rec_reset("matrix: fmi2FreeInstance in state %s", ST_NAMES[st]);
        fmi2Component c = drive(&CFG[0], st, "matrix-free");
        F.FreeInstance(c);
        cells++;
    }
    fprintf(stdout, "matrix: %d cells (%zu functions x %d states + fmi2FreeInstance)\n", cells,
            sizeof MATRIX / sizeof MATRIX[0], N_ST);
}

/* ---- fuzz ---- */
static fmi2Component fuzz_start(int cfg, long instance, double *t) {
    fmi2Component c = inst_new(&CFG[cfg], "fuzz", 1);
    if (!c) return NULL;
    *t = 0.0;
    if (setup(c) != fmi2OK || enter_init(c) != fmi2OK) fail("initialisation failed");
    if (rnd() % 2) {
        double v[N_IN];
        for (int k = 0; k < N_IN; k++) v[k] = fuzz_input(k);
        if (set_real(c, VR_IN, N_IN, v) != fmi2OK) fail("setting inputs in initializationMode failed");
    }
    if (exit_init(c) != fmi2OK) fail("fmi2ExitInitializationMode failed");
    (void)instance;
    return c;
}

static void restart(fmi2Component c, double *t) {
    if (reset(c) != fmi2OK) fail("fmi2Reset failed");
    *t = 0.0;
    if (setup(c) != fmi2OK || enter_init(c) != fmi2OK || exit_init(c) != fmi2OK) fail("re-initialisation failed");
}

/* Deliberately bad calls; each must be fmi2Error with a message (checked by done()). */
static void bad_call(fmi2Component c, double t) {
    int which = (int)(rnd() % 6);
    double v;
    fmi2ValueReference vr;
    int s;
    switch (which) {
    case 0: v = NAN; vr = VR_IN[rnd() % N_IN]; s = set_real(c, &vr, 1, &v); break;
    case 1: v = (rnd() % 2) ? INFINITY : -INFINITY; vr = VR_IN[rnd() % N_IN]; s = set_real(c, &vr, 1, &v); break;
    case 2: v = (rnd() % 2) ? 1.0000000000000002 : -4.9406564584124654e-324; s = set_real(c, &VR_IN[3], 1, &v); break;
    case 3: {
        fmi2ValueReference vrs[2] = {VR_IN[0], (fmi2ValueReference)(rnd() % 2 ? VR_UNKNOWN : VR_OUT[0])};
        double vs[2] = {0.1, 1.0};
        s = set_real(c, vrs, 2, vs);
        break;
    }
    case 4: s = do_step(c, t, (rnd() % 2) ? 0.0 : -1e-3); break;
    default: s = do_step(c, 2.0 * t + 1.0, 1e-3); break;
    }
    if (s != fmi2Error) fail("a bad call (kind %d) returned %d", which, s);
}

static void fuzz(int cfg, uint64_t seed, long target_steps) {
    char name[64];
    snprintf(name, sizeof name, "fuzz:%s", CFG[cfg].name);
    begin(name);
    clock_t t0 = clock();
    long steps = 0, instance = 0, expected_errors = 0;
    const long per_instance = 2000;
    while (steps < target_steps) {
        uint64_t iseed = seed ^ (0x100000001b3ULL * (uint64_t)(instance + 1) + (uint64_t)cfg);
        g_rng = iseed;
        rec_reset("fuzz parameters %s, seed %#llx, instance %ld (instance seed %#llx)", CFG[cfg].name,
                  (unsigned long long)seed, instance, (unsigned long long)iseed);
        double t;
        fmi2Component c = fuzz_start(cfg, instance, &t);
        if (!c) return;
        int failures_before = g_failures;
        fmi2FMUstate saved = NULL;
        double saved_t = 0.0;
        for (long k = 0; k < per_instance && steps < target_steps && g_failures == failures_before; k++) {
            unsigned op = (unsigned)(rnd() % 100);
            double in[N_IN], out[N_OUT];
            if (op < 80) {
                /* Set all or some inputs (in random order), step, read the outputs. */
                fmi2ValueReference vrs[N_IN];
                int n = op < 65 ? N_IN : 1 + (int)(rnd() % N_IN);
                for (int j = 0; j < n; j++) {
                    int idx = op < 65 ? j : (int)(rnd() % N_IN);
                    vrs[j] = VR_IN[idx];
                    in[j] = fuzz_input(idx);
                }
                if (set_real(c, vrs, n, in) != fmi2OK) {
                    g_unexpected++;
                    fail("fmi2SetReal of finite in-bounds inputs failed: %s", g_last_severe);
                    break;
                }
                double h = op < 75 ? 1e-3 : fuzz_step();
                if (do_step(c, t, h) != fmi2OK) {
                    g_unexpected++;
                    fail("fmi2DoStep failed: %s", g_last_severe);
                    break;
                }
                t += h;
                steps++;
                if (get_outputs(c, out) != fmi2OK) {
                    g_unexpected++;
                    fail("fmi2GetReal of the outputs failed: %s", g_last_severe);
                    break;
                }
            } else if (op < 85) {
                /* Directional derivatives of every output w.r.t. every input. */
                double seedv[N_IN], d[N_OUT];
                for (int j = 0; j < N_IN; j++) seedv[j] = uni(-2.0, 2.0);
                mark();
                int s = done("fmi2GetDirectionalDerivative",
                             F.GetDirectionalDerivative(c, VR_OUT, N_OUT, VR_IN, N_IN, seedv, d));
                Rec *r = rec("fmi2GetDirectionalDerivative", s);
                r->n = N_OUT;
                for (int j = 0; j < N_OUT; j++) {
                    r->vr[j] = VR_OUT[j];
                    r->v[j] = d[j];
                }
                if (s != fmi2OK) {
                    g_unexpected++;
                    fail("fmi2GetDirectionalDerivative failed: %s", g_last_severe);
                    break;
                }
                for (int j = 0; j < N_OUT; j++)
                    if (!isfinite(d[j])) {
                        g_nonfinite_ok++;
                        fail("directional derivative of %s is %g with fmi2OK", OUT_NAMES[j], d[j]);
                    }
            } else if (op < 89) {
                /* Take a state, or go back to it (and sometimes free it). */
                mark();
                if (!saved || rnd() % 2) {
                    int s = done("fmi2GetFMUstate", F.GetFMUstate(c, &saved));
                    rec("fmi2GetFMUstate", s);
                    saved_t = t;
                    if (s != fmi2OK) fail("fmi2GetFMUstate failed");
                } else {
                    int s = done("fmi2SetFMUstate", F.SetFMUstate(c, saved));
                    rec("fmi2SetFMUstate", s);
                    t = saved_t;
                    if (s != fmi2OK) fail("fmi2SetFMUstate failed");
                    if (rnd() % 3 == 0) {
                        mark();
                        s = done("fmi2FreeFMUstate", F.FreeFMUstate(c, &saved));
                        rec("fmi2FreeFMUstate", s);
                        if (s != fmi2OK || saved) fail("fmi2FreeFMUstate failed");
                    }
                }
            } else if (op < 91) {
                /* Serialise the current state, read it back as a new state, restore it. */
                fmi2FMUstate s = NULL, d = NULL;
                size_t n = 0;
                mark();
                int ok = done("fmi2GetFMUstate", F.GetFMUstate(c, &s)) == fmi2OK &&
                         done("fmi2SerializedFMUstateSize", F.SerializedFMUstateSize(c, s, &n)) == fmi2OK;
                char *buf = malloc(n ? n : 1);
                ok = ok && done("fmi2SerializeFMUstate", F.SerializeFMUstate(c, s, buf, n)) == fmi2OK &&
                     done("fmi2DeSerializeFMUstate", F.DeSerializeFMUstate(c, buf, n, &d)) == fmi2OK &&
                     done("fmi2SetFMUstate", F.SetFMUstate(c, d)) == fmi2OK;
                rec("fmi2Get/Serialize/DeSerialize/SetFMUstate", ok ? 0 : 3);
                if (!ok) fail("the serialisation round trip failed: %s", g_last_message);
                free(buf);
                if (rnd() % 2) {
                    F.FreeFMUstate(c, &s);
                    F.FreeFMUstate(c, &d);
                } /* else: left for fmi2FreeInstance */
            } else if (op < 92) {
                bad_call(c, t);
                expected_errors++;
                restart(c, &t);
                saved = NULL; /* states survive a reset; this one is left to fmi2FreeInstance */
            } else if (op < 93) {
                mark();
                if (done("fmi2Terminate", F.Terminate(c)) != fmi2OK) fail("fmi2Terminate failed");
                rec("fmi2Terminate", 0);
                restart(c, &t);
                saved = NULL;
            } else {
                /* Odd step sizes with unchanged inputs. */
                double h = fuzz_step();
                if (do_step(c, t, h) != fmi2OK) {
                    g_unexpected++;
                    fail("fmi2DoStep(h = %g) failed: %s", h, g_last_severe);
                    break;
                }
                t += h;
                steps++;
                if (get_outputs(c, out) != fmi2OK) {
                    g_unexpected++;
                    fail("fmi2GetReal failed: %s", g_last_severe);
                    break;
                }
            }
        }
        F.FreeInstance(c);
        instance++;
        if (g_failures > 20) break;
    }
    g_fuzz_steps[cfg] = steps;
    g_fuzz_instances[cfg] = instance;
    g_fuzz_expected_errors[cfg] = expected_errors;
    fprintf(stdout, "fuzz %s: seed %#llx, %ld steps in %ld instances, %ld deliberate errors, %.1f s\n",
            CFG[cfg].name, (unsigned long long)seed, steps, instance, expected_errors,
            (double)(clock() - t0) / CLOCKS_PER_SEC);
}

/* ---- leaks: instantiate/free cycles, FMU states left unfreed ---- */
static void leaks(int cycles) {
    begin("leaks");
    for (int i = 0; i < cycles; i++) {
        int cfg = i % 2;
        rec_reset("leak cycle %d", i);
        fmi2Component c = drive(&CFG[cfg], i % N_ST, "leaks");
        if (!c) continue;
        fmi2FMUstate a = NULL, b = NULL, d = NULL;
        size_t n = 0;
        F.GetFMUstate(c, &a);
        F.GetFMUstate(c, &b);
        F.GetFMUstate(c, &b); /* overwrites b in place */
        if (F.SerializedFMUstateSize(c, a, &n) == fmi2OK) {
            char *buf = malloc(n);
            F.SerializeFMUstate(c, a, buf, n);
            F.DeSerializeFMUstate(c, buf, n, &d);
            free(buf);
        }
        if (i % 3 == 0) F.FreeFMUstate(c, &a);
        F.FreeInstance(c);
        /* Refused instantiations allocate nothing that stays. */
        c = F.Instantiate(" \t ", fmi2CoSimulation, CFG[0].guid, CFG[0].uri, &CALLBACKS, 0, 1);
        c = F.Instantiate("bad-guid", fmi2CoSimulation, OTHER_GUID, CFG[0].uri, &CALLBACKS, 0, 1);
        (void)c;
    }
}

/* ---- set-up ---- */
#define LOAD(name)                                                                                         \
    do {                                                                                                   \
        *(void **)(&F.name) = dlsym(lib, "fmi2" #name);                                                    \
        if (!F.name) {                                                                                     \
            fprintf(stdout, "FAIL load: fmi2%s is not exported\n", #name);                                  \
            return 2;                                                                                      \
        }                                                                                                  \
    } while (0)

static int parse_vrs(const char *spec) {
    int found = 0;
    const char *p = spec;
    while (*p) {
        char name[64];
        unsigned vr;
        int used = 0;
        if (sscanf(p, "%63[^=]=%u%n", name, &vr, &used) != 2) break;
        for (int k = 0; k < N_IN; k++)
            if (!strcmp(name, IN_NAMES[k])) VR_IN[k] = vr, found++;
        for (int k = 0; k < N_OUT; k++)
            if (!strcmp(name, OUT_NAMES[k])) VR_OUT[k] = vr, found++;
        p += used;
        if (*p == ',') p++;
    }
    return found == N_IN + N_OUT;
}

int main(int argc, char **argv) {
    if (argc != 11) {
        fprintf(stderr, "usage: %s suite|leaks SO URI GUID EFFECTS_URI EFFECTS_GUID OTHER_GUID SEED STEPS VRS\n", argv[0]);
        return 2;
    }
    const char *mode = argv[1];
    CFG[0] = (Config){"default", argv[3], argv[4]};
    CFG[1] = (Config){"effects", argv[5], argv[6]};
    OTHER_GUID = argv[7];
    uint64_t seed = strtoull(argv[8], NULL, 0);
    long steps = strtol(argv[9], NULL, 10);
    if (!parse_vrs(argv[10])) {
        fprintf(stdout, "FAIL set-up: cannot read the value references \"%s\"\n", argv[10]);
        return 2;
    }
    void *lib = dlopen(argv[2], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stdout, "FAIL load: %s\n", dlerror());
        return 2;
    }
    LOAD(GetTypesPlatform); LOAD(GetVersion); LOAD(SetDebugLogging); LOAD(Instantiate); LOAD(FreeInstance);
    LOAD(SetupExperiment); LOAD(EnterInitializationMode); LOAD(ExitInitializationMode); LOAD(Terminate);
    LOAD(Reset); LOAD(GetReal); LOAD(GetInteger); LOAD(GetBoolean); LOAD(GetString); LOAD(SetReal);
    LOAD(SetInteger); LOAD(SetBoolean); LOAD(SetString); LOAD(GetFMUstate); LOAD(SetFMUstate);
    LOAD(FreeFMUstate); LOAD(SerializedFMUstateSize); LOAD(SerializeFMUstate); LOAD(DeSerializeFMUstate);
    LOAD(GetDirectionalDerivative); LOAD(SetRealInputDerivatives); LOAD(GetRealOutputDerivatives);
    LOAD(DoStep); LOAD(CancelStep); LOAD(GetStatus); LOAD(GetRealStatus); LOAD(GetIntegerStatus);
    LOAD(GetBooleanStatus); LOAD(GetStringStatus);

    if (!strcmp(mode, "leaks")) {
        leaks(24);
    } else {
        rows();
        nulls();
        matrix();
        leaks(12);
        fuzz(0, seed, steps);
        fuzz(1, seed, steps);
    }
    /* The library stays loaded: LeakSanitizer scans its statics at exit. */
    fprintf(stdout,
            "SUMMARY cases=%d failures=%d fuzz_steps_default=%ld fuzz_steps_effects=%ld fuzz_instances=%ld "
            "deliberate_errors=%ld nonfinite_ok=%ld errors_without_message=%ld unexpected_errors=%ld "
            "guard_errors=%ld messages=%ld seed=%#llx\n",
            g_cases, g_failures, g_fuzz_steps[0], g_fuzz_steps[1], g_fuzz_instances[0] + g_fuzz_instances[1],
            g_fuzz_expected_errors[0] + g_fuzz_expected_errors[1], g_nonfinite_ok, g_errors_without_message,
            g_unexpected, g_guard_errors, g_messages, (unsigned long long)seed);
    fflush(stdout);
    return g_failures ? 1 : 0;
}
