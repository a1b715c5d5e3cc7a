/* fmi2_host.c: a minimal FMI 2.0 co-simulation master in plain C99 (the C library, libm and libdl only).
 *
 * It couples the FMUs of an already extracted system with one explicit pass per macro step, exactly like
 * the Python master's explicit mode (master/cosim_master/coupling.py, CoSimulation._explicit_step;
 * `thermoflutter run --explicit`):
 *
 *   gauss-seidel: the FMUs step in the listed order, each one after setting its inputs from the latest
 *                 outputs (a later FMU sees the outputs of this step of the earlier ones);
 *   jacobi:       every FMU steps with the others' outputs at t.
 *
 * Initialization also follows the Python master (CoSimulation.setup): in the listed order each FMU is
 * instantiated, set up (no tolerance, no stop time), enters initialization mode, gets its parameters and
 * the current outputs of the FMUs already initialized, and leaves initialization mode.
 *
 * Every listed `rollback_every`-th step exercises fmi2GetFMUstate/fmi2SetFMUstate/fmi2FreeFMUstate (and,
 * with `serialize 1`, fmi2SerializedFMUstateSize/fmi2SerializeFMUstate/fmi2DeSerializeFMUstate): save all
 * states, do the coupled step, restore, do it again, and require every exchanged and recorded value to be
 * equal bit for bit (memcmp) to the first attempt.
 *
 * The host does no XML parsing and no unzipping: the caller extracts the FMUs and writes a config file
 * (whitespace-separated tokens, one directive per line, '#' comments; the last field of `fmu` and `output`
 * is the rest of the line, so paths may contain spaces):
 *
 *   start 0.0                 stop 20.0              step 0.1
 *   scheme gauss-seidel       (or jacobi)
 *   rollback_every 10         (0: no state checks)   serialize 1
 *   quiet 1                   (do not print log messages with status OK)
 *   output <csv path>
 *   fmu <name> <modelIdentifier> <guid> <resources file:// URI> <extracted folder>   (in coupling order)
 *   param <fmu name> real|integer|boolean <value reference> <value>
 *   connect <src fmu> <src vr> <dst fmu> <dst vr>
 *   record <fmu name> <vr> <CSV column label>
 *
 * Output: the CSV (time, then the recorded variables, "%.17g", i.e. exact round trip of a double), and on
 * stdout the lines "ROLLBACK checks=<n> mismatches=<m> max_abs_diff=<d>" and "DONE steps=<n> t=<t>", printed
 * and flushed after the CSV is closed and before the FMUs are terminated and freed, then "FREED" after
 * fmi2FreeInstance of every FMU.
 *
 * Exit status: 0 success; 1 an FMI call returned anything but fmi2OK, an FMU logged an error, or a library or
 * symbol failed to load; 2 bad usage or config; 3 a state round trip was not bit-identical.
 *
 * The thermoflutter FMUs carry their own loader (fmus/native/fmu_loader.c): the host needs no LD_PRELOAD and
 * no Python on PATH, and it exits normally (docs/hosts.md).
 *
 * Build: cc -std=c99 -O2 -Wall -Wextra -pedantic -I ../../fmus/native -o fmi2_host fmi2_host.c -ldl -lm
 * Run: ./fmi2_host cfg
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fmi2_api.h" /* fmus/native/ */

#define MAX_FMUS 8
#define NAME_LEN 256
#define PATH_LEN 4096

typedef struct {
    char name[NAME_LEN];
    char model_id[NAME_LEN];
    char guid[NAME_LEN];
    char uri[PATH_LEN];
    char dir[PATH_LEN];
    void *lib;
    fmi2Component c;
    int instantiated;
    fmi2GetTypesPlatformTYPE *getTypesPlatform;
    fmi2GetVersionTYPE *getVersion;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *freeInstance;
    fmi2SetupExperimentTYPE *setupExperiment;
    fmi2EnterInitializationModeTYPE *enterInitializationMode;
    fmi2ExitInitializationModeTYPE *exitInitializationMode;
    fmi2TerminateTYPE *terminate;
    fmi2GetRealTYPE *getReal;
    fmi2SetRealTYPE *setReal;
    fmi2SetIntegerTYPE *setInteger;
    fmi2SetBooleanTYPE *setBoolean;
    fmi2GetFMUstateTYPE *getFMUstate;
    fmi2SetFMUstateTYPE *setFMUstate;
    fmi2FreeFMUstateTYPE *freeFMUstate;
    fmi2SerializedFMUstateSizeTYPE *serializedFMUstateSize;
    fmi2SerializeFMUstateTYPE *serializeFMUstate;
    fmi2DeSerializeFMUstateTYPE *deSerializeFMUstate;
    fmi2DoStepTYPE *doStep;
    /* exchange: inputs (connections into this FMU), outputs (connections out of it), recorded variables */
    size_t n_in, n_out, n_rec;
    size_t *in_conn, *out_conn, *rec_slot;
    fmi2ValueReference *in_vr, *out_vr, *rec_vr;
    double *in_buf, *out_buf, *rec_buf;
} Fmu;

typedef struct {
    int fmu;
    char type; /* 'r', 'i', 'b' */
    fmi2ValueReference vr;
    double value;
} Param;

typedef struct {
    int src, dst;
    fmi2ValueReference src_vr, dst_vr;
} Conn;

typedef struct {
    int fmu;
    fmi2ValueReference vr;
    char label[NAME_LEN];
} Rec;

/* ------------------------------------------------------------------------------------------ globals */
static Fmu g_fmu[MAX_FMUS];
static int g_nfmu = 0;
static Param *g_param = NULL;
static size_t g_nparam = 0;
static Conn *g_conn = NULL;
static size_t g_nconn = 0;
static Rec *g_rec = NULL;
static size_t g_nrec = 0;
static double g_start = 0.0, g_stop = -1.0, g_step = -1.0;
static char g_start_text[64] = "0", g_step_text[64] = ""; /* as written in the config, for the time grid */
static int g_jacobi = 0;
static long g_rollback_every = 0;
static int g_serialize = 0;
static int g_quiet = 0;
static char g_output[PATH_LEN] = "";
static int g_logged_errors = 0;
static int g_fatal = 0; /* after fmi2Fatal pythonfmu 0.7 has released the instance: never free it again */
static double *g_latest = NULL, *g_old = NULL; /* one value per connection */

static const char *status_name(fmi2Status s)
{
    static const char *names[] = {"OK", "Warning", "Discard", "Error", "Fatal", "Pending"};
    return (s >= fmi2OK && s <= fmi2Pending) ? names[s] : "?";
}

/* ------------------------------------------------------------------------------------------ callbacks */
static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    va_list ap;
    (void)env;
    if (status >= fmi2Error) g_logged_errors++;
    if (g_quiet && status == fmi2OK) return;
    fprintf(stderr, "[%s] %s (%s): ", status_name(status), instance ? instance : "?", category ? category : "");
    va_start(ap, message);
    if (message) vfprintf(stderr, message, ap);
    va_end(ap);
    fputc('\n', stderr);
}

/* must outlive every instance (FMI 2.0: the FMU may keep the pointer) */
static const fmi2CallbackFunctions g_callbacks = {logger, calloc, free, NULL, NULL};

/* ------------------------------------------------------------------------------------------ helpers */
static void *xcalloc(size_t n, size_t size)
{
    void *p = calloc(n ? n : 1, size);
    if (!p) {
        fprintf(stderr, "fmi2_host: out of memory\n");
        exit(1);
    }
    return p;
}

static int find_fmu(const char *name)
{
    int i;
    for (i = 0; i < g_nfmu; i++)
        if (strcmp(g_fmu[i].name, name) == 0) return i;
    return -1;
}

/* fmi2OK or a message and 0 (the host treats fmi2Warning as failure too: it expects clean FMUs) */
static int ok(fmi2Status s, const char *what, const Fmu *f)
{
    if (s == fmi2OK && g_logged_errors == 0) return 1;
    if (s == fmi2Fatal) g_fatal = 1;
    if (s != fmi2OK)
        fprintf(stderr, "fmi2_host: %s of %s returned %s\n", what, f->name, status_name(s));
    else
        fprintf(stderr, "fmi2_host: %s of %s: the FMU logged an error\n", what, f->name);
    return 0;
}

static const char *rest_of_line(const char *line, int skip_tokens)
{
    const char *p = line;
    int i;
    for (i = 0; i < skip_tokens; i++) {
        while (*p == ' ' || *p == '\t') p++;
        while (*p && *p != ' ' && *p != '\t') p++;
    }
    while (*p == ' ' || *p == '\t') p++;
    return p;
}

static int parse_config(const char *path)
{
    FILE *fp = fopen(path, "r");
    char line[3 * PATH_LEN], key[64];
    long lineno = 0;
    if (!fp) {
        fprintf(stderr, "fmi2_host: cannot open config %s\n", path);
        return 0;
    }
    while (fgets(line, sizeof line, fp)) {
        size_t len = strlen(line);
        lineno++;
        while (len && (line[len - 1] == '\n' || line[len - 1] == '\r')) line[--len] = '\0';
        if (sscanf(line, "%63s", key) != 1 || key[0] == '#') continue;
        if (strcmp(key, "start") == 0 && sscanf(line, "%*s %lf", &g_start) == 1) {
            sscanf(line, "%*s %63s", g_start_text);
            continue;
        }
        if (strcmp(key, "stop") == 0 && sscanf(line, "%*s %lf", &g_stop) == 1) continue;
        if (strcmp(key, "step") == 0 && sscanf(line, "%*s %lf", &g_step) == 1) {
            sscanf(line, "%*s %63s", g_step_text);
            continue;
        }
        if (strcmp(key, "rollback_every") == 0 && sscanf(line, "%*s %ld", &g_rollback_every) == 1) continue;
        if (strcmp(key, "serialize") == 0 && sscanf(line, "%*s %d", &g_serialize) == 1) continue;
        if (strcmp(key, "quiet") == 0 && sscanf(line, "%*s %d", &g_quiet) == 1) continue;
        if (strcmp(key, "scheme") == 0) {
            char s[64];
            if (sscanf(line, "%*s %63s", s) == 1 && (strcmp(s, "jacobi") == 0 || strcmp(s, "gauss-seidel") == 0)) {
                g_jacobi = strcmp(s, "jacobi") == 0;
                continue;
            }
        } else if (strcmp(key, "output") == 0) {
            const char *p = rest_of_line(line, 1);
            if (*p && strlen(p) < PATH_LEN) {
                strcpy(g_output, p);
                continue;
            }
        } else if (strcmp(key, "fmu") == 0 && g_nfmu < MAX_FMUS) {
            Fmu *f = &g_fmu[g_nfmu];
            const char *dir = rest_of_line(line, 5);
            if (sscanf(line, "%*s %255s %255s %255s %4095s", f->name, f->model_id, f->guid, f->uri) == 4 && *dir &&
                strlen(dir) < PATH_LEN && find_fmu(f->name) < 0) {
                strcpy(f->dir, dir);
                g_nfmu++;
                continue;
            }
        } else if (strcmp(key, "param") == 0) {
            char fname[NAME_LEN], type[32];
            Param p;
            if (sscanf(line, "%*s %255s %31s %u %lf", fname, type, &p.vr, &p.value) == 4 &&
                (p.fmu = find_fmu(fname)) >= 0 &&
                (strcmp(type, "real") == 0 || strcmp(type, "integer") == 0 || strcmp(type, "boolean") == 0)) {
                p.type = type[0];
                g_param = realloc(g_param, (g_nparam + 1) * sizeof *g_param);
                if (!g_param) exit(1);
                g_param[g_nparam++] = p;
                continue;
            }
        } else if (strcmp(key, "connect") == 0) {
            char a[NAME_LEN], b[NAME_LEN];
            Conn c;
            if (sscanf(line, "%*s %255s %u %255s %u", a, &c.src_vr, b, &c.dst_vr) == 4 &&
                (c.src = find_fmu(a)) >= 0 && (c.dst = find_fmu(b)) >= 0 && c.src != c.dst) {
                g_conn = realloc(g_conn, (g_nconn + 1) * sizeof *g_conn);
                if (!g_conn) exit(1);
                g_conn[g_nconn++] = c;
                continue;
            }
        } else if (strcmp(key, "record") == 0) {
            char fname[NAME_LEN];
            Rec r;
            if (sscanf(line, "%*s %255s %u %255s", fname, &r.vr, r.label) == 3 && (r.fmu = find_fmu(fname)) >= 0) {
                g_rec = realloc(g_rec, (g_nrec + 1) * sizeof *g_rec);
                if (!g_rec) exit(1);
                g_rec[g_nrec++] = r;
                continue;
            }
        }
        fprintf(stderr, "fmi2_host: %s:%ld: cannot parse '%s'\n", path, lineno, line);
        fclose(fp);
        return 0;
    }
    fclose(fp);
    if (g_nfmu < 1 || !(g_step > 0) || !(g_stop > g_start) || !g_output[0] || g_rollback_every < 0) {
        fprintf(stderr, "fmi2_host: %s needs at least one fmu, step > 0, stop > start and an output\n", path);
        return 0;
    }
    return 1;
}

/* per-FMU index lists of inputs, outputs and recorded variables */
static void build_exchange(void)
{
    int k;
    size_t j;
    for (k = 0; k < g_nfmu; k++) {
        Fmu *f = &g_fmu[k];
        f->in_conn = xcalloc(g_nconn, sizeof(size_t));
        f->out_conn = xcalloc(g_nconn, sizeof(size_t));
        f->in_vr = xcalloc(g_nconn, sizeof(fmi2ValueReference));
        f->out_vr = xcalloc(g_nconn, sizeof(fmi2ValueReference));
        f->in_buf = xcalloc(g_nconn, sizeof(double));
        f->out_buf = xcalloc(g_nconn, sizeof(double));
        f->rec_slot = xcalloc(g_nrec, sizeof(size_t));
        f->rec_vr = xcalloc(g_nrec, sizeof(fmi2ValueReference));
        f->rec_buf = xcalloc(g_nrec, sizeof(double));
        for (j = 0; j < g_nconn; j++) {
            if (g_conn[j].dst == k) {
                f->in_conn[f->n_in] = j;
                f->in_vr[f->n_in++] = g_conn[j].dst_vr;
            }
            if (g_conn[j].src == k) {
                f->out_conn[f->n_out] = j;
                f->out_vr[f->n_out++] = g_conn[j].src_vr;
            }
        }
        for (j = 0; j < g_nrec; j++)
            if (g_rec[j].fmu == k) {
                f->rec_slot[f->n_rec] = j;
                f->rec_vr[f->n_rec++] = g_rec[j].vr;
            }
    }
}

static int load(Fmu *f)
{
    char path[2 * PATH_LEN];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", f->dir, f->model_id);
    f->lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!f->lib) {
        fprintf(stderr, "fmi2_host: dlopen failed: %s\n", dlerror());
        return 0;
    }
#define SYM(field, name)                                                                       \
    do {                                                                                       \
        *(void **)(&f->field) = dlsym(f->lib, name);                                           \
        if (!f->field) {                                                                       \
            fprintf(stderr, "fmi2_host: %s: symbol %s not found: %s\n", path, name, dlerror()); \
            return 0;                                                                          \
        }                                                                                      \
    } while (0)
    SYM(getTypesPlatform, "fmi2GetTypesPlatform");
    SYM(getVersion, "fmi2GetVersion");
    SYM(instantiate, "fmi2Instantiate");
    SYM(freeInstance, "fmi2FreeInstance");
    SYM(setupExperiment, "fmi2SetupExperiment");
    SYM(enterInitializationMode, "fmi2EnterInitializationMode");
    SYM(exitInitializationMode, "fmi2ExitInitializationMode");
    SYM(terminate, "fmi2Terminate");
    SYM(getReal, "fmi2GetReal");
    SYM(setReal, "fmi2SetReal");
    SYM(setInteger, "fmi2SetInteger");
    SYM(setBoolean, "fmi2SetBoolean");
    SYM(getFMUstate, "fmi2GetFMUstate");
    SYM(setFMUstate, "fmi2SetFMUstate");
    SYM(freeFMUstate, "fmi2FreeFMUstate");
    SYM(serializedFMUstateSize, "fmi2SerializedFMUstateSize");
    SYM(serializeFMUstate, "fmi2SerializeFMUstate");
    SYM(deSerializeFMUstate, "fmi2DeSerializeFMUstate");
    SYM(doStep, "fmi2DoStep");
#undef SYM
    if (strcmp(f->getVersion(), "2.0") != 0 || strcmp(f->getTypesPlatform(), "default") != 0) {
        fprintf(stderr, "fmi2_host: %s reports version %s, types platform %s (need 2.0, default)\n", f->name,
                f->getVersion(), f->getTypesPlatform());
        return 0;
    }
    printf("LOADED %s %s (FMI %s, types platform %s)\n", f->name, path, f->getVersion(), f->getTypesPlatform());
    return 1;
}

/* gather: the FMU's outputs into g_latest */
static int get_outputs(Fmu *f)
{
    size_t j;
    if (!f->n_out) return 1;
    if (!ok(f->getReal(f->c, f->out_vr, f->n_out, f->out_buf), "fmi2GetReal", f)) return 0;
    for (j = 0; j < f->n_out; j++) g_latest[f->out_conn[j]] = f->out_buf[j];
    return 1;
}

static int set_inputs(Fmu *f, const double *source)
{
    size_t j;
    if (!f->n_in) return 1;
    for (j = 0; j < f->n_in; j++) f->in_buf[j] = source[f->in_conn[j]];
    return ok(f->setReal(f->c, f->in_vr, f->n_in, f->in_buf), "fmi2SetReal", f);
}

static int sample(double *row)
{
    int k;
    size_t j;
    for (k = 0; k < g_nfmu; k++) {
        Fmu *f = &g_fmu[k];
        if (!f->n_rec) continue;
        if (!ok(f->getReal(f->c, f->rec_vr, f->n_rec, f->rec_buf), "fmi2GetReal", f)) return 0;
        for (j = 0; j < f->n_rec; j++) row[f->rec_slot[j]] = f->rec_buf[j];
    }
    return 1;
}

static int setup(void)
{
    int k;
    size_t j;
    for (k = 0; k < g_nfmu; k++) {
        Fmu *f = &g_fmu[k];
        f->c = f->instantiate(f->name, fmi2CoSimulation, f->guid, f->uri, &g_callbacks, fmi2False, fmi2True);
        if (!f->c) {
            fprintf(stderr, "fmi2_host: fmi2Instantiate of %s returned NULL\n", f->name);
            return 0;
        }
        f->instantiated = 1;
        if (!ok(f->setupExperiment(f->c, fmi2False, 0.0, g_start, fmi2False, 0.0), "fmi2SetupExperiment", f)) return 0;
        if (!ok(f->enterInitializationMode(f->c), "fmi2EnterInitializationMode", f)) return 0;
        for (j = 0; j < g_nparam; j++) {
            const Param *p = &g_param[j];
            fmi2Status s;
            if (p->fmu != k) continue;
            if (p->type == 'r') {
                fmi2Real v = p->value;
                s = f->setReal(f->c, &p->vr, 1, &v);
            } else if (p->type == 'i') {
                fmi2Integer v = (fmi2Integer)p->value;
                s = f->setInteger(f->c, &p->vr, 1, &v);
            } else {
                fmi2Boolean v = p->value != 0.0 ? fmi2True : fmi2False;
                s = f->setBoolean(f->c, &p->vr, 1, &v);
            }
            if (!ok(s, "setting a parameter", f)) return 0;
        }
        /* inputs from the FMUs already initialized (earlier in the order); the others keep their start values */
        for (j = 0; j < f->n_in; j++) {
            const Conn *c = &g_conn[f->in_conn[j]];
            if (c->src < k) {
                Fmu *src = &g_fmu[c->src];
                fmi2Real v;
                if (!ok(src->getReal(src->c, &c->src_vr, 1, &v), "fmi2GetReal", src)) return 0;
                if (!ok(f->setReal(f->c, &c->dst_vr, 1, &v), "fmi2SetReal", f)) return 0;
            }
        }
        if (!ok(f->exitInitializationMode(f->c), "fmi2ExitInitializationMode", f)) return 0;
    }
    for (k = 0; k < g_nfmu; k++)
        if (!get_outputs(&g_fmu[k])) return 0;
    return 1;
}

/* one explicit coupled step [t, t + h] */
static int coupled_step(double t, double h)
{
    int k;
    if (g_jacobi) memcpy(g_old, g_latest, g_nconn * sizeof(double));
    for (k = 0; k < g_nfmu; k++) {
        Fmu *f = &g_fmu[k];
        if (!set_inputs(f, g_jacobi ? g_old : g_latest)) return 0;
        if (!ok(f->doStep(f->c, t, h, fmi2False), "fmi2DoStep", f)) return 0;
        if (!g_jacobi && !get_outputs(f)) return 0;
    }
    if (g_jacobi)
        for (k = 0; k < g_nfmu; k++)
            if (!get_outputs(&g_fmu[k])) return 0;
    return 1;
}

static long g_checks = 0, g_mismatches = 0;
static int g_free_note[MAX_FMUS];
static double g_max_diff = 0.0;

static void compare(const double *a, const double *b, size_t n, const char *what, long step)
{
    size_t j;
    if (memcmp(a, b, n * sizeof(double)) == 0) return;
    g_mismatches++;
    for (j = 0; j < n; j++) {
        double d = fabs(a[j] - b[j]);
        if (d > g_max_diff || d != d) g_max_diff = d;
    }
    fprintf(stderr, "fmi2_host: step %ld: %s after the state round trip differ from the first attempt\n", step, what);
}

/* the step with a state round trip: attempt, restore, attempt again (and from a deserialized copy) */
static int rollback_step(double t, double h, long step, double *row, double *row_a, double *latest_a,
                         double *saved)
{
    fmi2FMUstate st[MAX_FMUS];
    int k, good = 1;
    for (k = 0; k < g_nfmu; k++) st[k] = NULL; /* NULL: a fresh state (pythonfmu leaks a reused handle) */
    for (k = 0; k < g_nfmu; k++)
        if (!ok(g_fmu[k].getFMUstate(g_fmu[k].c, &st[k]), "fmi2GetFMUstate", &g_fmu[k])) return 0;
    memcpy(saved, g_latest, g_nconn * sizeof(double));
    if (!coupled_step(t, h) || !sample(row_a)) return 0;
    memcpy(latest_a, g_latest, g_nconn * sizeof(double));

    for (k = 0; k < g_nfmu; k++)
        if (!ok(g_fmu[k].setFMUstate(g_fmu[k].c, st[k]), "fmi2SetFMUstate", &g_fmu[k])) return 0;
    memcpy(g_latest, saved, g_nconn * sizeof(double));
    if (!coupled_step(t, h) || !sample(row)) return 0;
    g_checks++;
    compare(latest_a, g_latest, g_nconn, "exchanged values", step);
    compare(row_a, row, g_nrec, "recorded values", step);

    if (g_serialize) {
        for (k = 0; k < g_nfmu && good; k++) {
            Fmu *f = &g_fmu[k];
            size_t size = 0;
            fmi2Byte *buf;
            fmi2FMUstate copy = NULL;
            if (!ok(f->serializedFMUstateSize(f->c, st[k], &size), "fmi2SerializedFMUstateSize", f)) return 0;
            buf = xcalloc(size, 1);
            good = ok(f->serializeFMUstate(f->c, st[k], buf, size), "fmi2SerializeFMUstate", f) &&
                   ok(f->deSerializeFMUstate(f->c, buf, size, &copy), "fmi2DeSerializeFMUstate", f) &&
                   ok(f->setFMUstate(f->c, copy), "fmi2SetFMUstate (deserialized)", f) &&
                   ok(f->freeFMUstate(f->c, &copy), "fmi2FreeFMUstate", f);
            free(buf);
            if (good && step == g_rollback_every) printf("STATE %s serialized_bytes=%zu\n", f->name, size);
        }
        if (!good) return 0;
        memcpy(g_latest, saved, g_nconn * sizeof(double));
        if (!coupled_step(t, h) || !sample(row)) return 0;
        g_checks++;
        compare(latest_a, g_latest, g_nconn, "exchanged values (deserialized state)", step);
        compare(row_a, row, g_nrec, "recorded values (deserialized state)", step);
    }
    for (k = 0; k < g_nfmu; k++) {
        if (!ok(g_fmu[k].freeFMUstate(g_fmu[k].c, &st[k]), "fmi2FreeFMUstate", &g_fmu[k])) return 0;
        if (st[k] != NULL) {
            /* FMI 2.0 (2.1.8): "The function returns a null pointer in argument FMUstate." pythonfmu 0.7 does
               not; the state is released all the same (Py_XDECREF), so note it once and drop the pointer */
            if (!g_free_note[k])
                printf("NOTE fmi2FreeFMUstate of %s left the state pointer non-NULL\n", g_fmu[k].name);
            g_free_note[k] = 1;
            st[k] = NULL;
        }
    }
    return 1;
}

/* The time grid of the Python master (cosim_master.timegrid.TimeGrid): t_k = start + k step from the step
 * count, the double nearest to the exact decimal value of the start and step as written (0.1 is 1/10), so three
 * steps of 0.1 end at 0.3, not at the accumulated 0.30000000000000004. Both decimals are read as integers over
 * one power of ten, t_k = (a + k c) / den; while a + k c and den are below 2^53 they are exact doubles and the
 * one division is correctly rounded. Otherwise (more than 15 significant digits) t_k = start + k step. */
#define GRID_EXACT_LIMIT 9007199254740992.0 /* 2^53 */
static double g_grid_a = 0.0, g_grid_c = 0.0, g_grid_den = 0.0; /* g_grid_den 0: the fallback */

/* "-12.5e-3" -> *num / 10^*dec_places exactly (num an integer below 2^53, dec_places >= 0); 0 if it does not fit */
static int decimal_ratio(const char *text, double *num, int *dec_places)
{
    double m = 0.0;
    int neg = 0, frac = 0, seen_dot = 0, digits = 0, e = 0;
    const char *p = text;
    if (*p == '+' || *p == '-') neg = *p++ == '-';
    for (; *p; p++) {
        if (*p == '.' && !seen_dot) {
            seen_dot = 1;
        } else if (*p >= '0' && *p <= '9') {
            m = 10.0 * m + (*p - '0');
            if (m >= GRID_EXACT_LIMIT) return 0;
            frac += seen_dot;
            digits++;
        } else {
            break;
        }
    }
    if (!digits) return 0;
    if (*p == 'e' || *p == 'E') {
        char *end;
        long x = strtol(p + 1, &end, 10);
        if (*end || x < -40 || x > 40) return 0;
        e = (int)x;
    } else if (*p) {
        return 0;
    }
    e -= frac; /* value = m 10^e */
    for (; e > 0; e--) {
        m *= 10.0;
        if (m >= GRID_EXACT_LIMIT) return 0;
    }
    *num = neg ? -m : m;
    *dec_places = -e;
    return 1;
}

static void setup_grid(void)
{
    double a, c, den = 1.0;
    int pa, pc, p;
    g_grid_den = 0.0;
    if (!decimal_ratio(g_start_text, &a, &pa) || !decimal_ratio(g_step_text, &c, &pc)) return;
    p = pa > pc ? pa : pc;
    for (; pa < p; pa++) a *= 10.0; /* to the common denominator 10^p */
    for (; pc < p; pc++) c *= 10.0;
    for (; p > 0; p--) den *= 10.0;
    if (fabs(a) >= GRID_EXACT_LIMIT || fabs(c) >= GRID_EXACT_LIMIT || den >= GRID_EXACT_LIMIT) return;
    if (a / den != g_start || c / den != g_step) return; /* not the decimals of the doubles read */
    g_grid_a = a;
    g_grid_c = c;
    g_grid_den = den;
}

static double grid_time(long k)
{
    if (k == 0) return g_start;
    if (g_grid_den > 0.0) {
        double num = g_grid_a + (double)k * g_grid_c; /* exact while below 2^53 */
        if (fabs(g_grid_a) + (double)k * fabs(g_grid_c) < GRID_EXACT_LIMIT) return num / g_grid_den;
    }
    return g_start + (double)k * g_step;
}

static void write_row(FILE *csv, double t, const double *row)
{
    size_t j;
    fprintf(csv, "%.17g", t);
    for (j = 0; j < g_nrec; j++) fprintf(csv, ",%.17g", row[j]);
    fputc('\n', csv);
}

int main(int argc, char **argv)
{
    FILE *csv = NULL;
    double *row, *row_a, *latest_a, *saved, t;
    long n, k;
    size_t j;
    int i, rc, failed = 0, whole;

    if (argc != 2) {
        fprintf(stderr, "usage: %s CONFIG\n", argv[0]);
        return 2;
    }
    if (!parse_config(argv[1])) return 2;
    build_exchange();
    g_latest = xcalloc(g_nconn, sizeof(double));
    g_old = xcalloc(g_nconn, sizeof(double));
    saved = xcalloc(g_nconn, sizeof(double));
    latest_a = xcalloc(g_nconn, sizeof(double));
    row = xcalloc(g_nrec, sizeof(double));
    row_a = xcalloc(g_nrec, sizeof(double));

    for (i = 0; i < g_nfmu; i++)
        if (!load(&g_fmu[i])) return 1;
    csv = fopen(g_output, "w");
    if (!csv) {
        fprintf(stderr, "fmi2_host: cannot write %s\n", g_output);
        return 2;
    }
    fprintf(csv, "time [s]");
    for (j = 0; j < g_nrec; j++) fprintf(csv, ",%s", g_rec[j].label);
    fputc('\n', csv);

    /* the steps of the Python master (cosim_master.CoSimulation.run, TimeGrid.steps, grid_step): n steps, the
     * last ending at stop, each of the size t_(k+1) - t_k of its grid points (an exact subtraction, so that
     * t_k + h_k == t_(k+1)) */
    setup_grid();
    {
        double span = (g_stop - g_start) / g_step, nearest = floor(span + 0.5);
        whole = nearest >= 1.0 && fabs(span - nearest) <= 1e-9 * nearest;
        n = whole ? (long)nearest : (long)ceil(span);
        if (n < 1) n = 1;
    }
    t = g_start;
    if (!setup() || !sample(row)) {
        failed = 1;
    } else {
        write_row(csv, t, row);
        for (k = 0; k < n; k++) {
            int last = k == n - 1;
            double t_next = last ? g_stop : grid_time(k + 1);
            double h = t_next - t;
            if (g_rollback_every > 0 && (k + 1) % g_rollback_every == 0) {
                if (!rollback_step(t, h, k + 1, row, row_a, latest_a, saved)) {
                    failed = 1;
                    break;
                }
            } else if (!coupled_step(t, h) || !sample(row)) {
                failed = 1;
                break;
            }
            t = t_next;
            write_row(csv, t, row);
        }
        if (failed) fprintf(stderr, "fmi2_host: stopped in macro step %ld at t = %.17g s\n", k + 1, t);
    }
    if (fclose(csv) != 0) failed = 1;
    printf("ROLLBACK checks=%ld mismatches=%ld max_abs_diff=%.3g\n", g_checks, g_mismatches, g_max_diff);
    if (!failed) printf("DONE steps=%ld t=%.17g\n", n, t);
    fflush(stdout);
    fflush(stderr);

    for (i = 0; i < g_nfmu; i++) {
        Fmu *f = &g_fmu[i];
        if (!f->instantiated || g_fatal) continue;
        if (!failed && !ok(f->terminate(f->c), "fmi2Terminate", f)) failed = 1;
        f->freeInstance(f->c);
        f->instantiated = 0;
    }
    printf("FREED\n");
    fflush(stdout);
    rc = failed ? 1 : (g_mismatches ? 3 : 0);
    return rc;
}
