/* thermoflutter FMU loader: the binaries/linux64/<modelIdentifier>.so of every thermoflutter FMU.
 *
 * pythonfmu's native library (installed beside this loader as libpythonfmu-export.so) runs the FMU's Python
 * class in an embedded interpreter. Used directly, it has two defects (docs/hosts.md, "Why a loader"):
 *
 *  (A) it does not link libpython, so a host without Python fails to load it (undefined symbol
 *      _Py_NoneStruct), and extension modules such as numpy need libpython loaded process-wide; and its bare
 *      Py_Initialize() finds the Python installation from `python3` on PATH;
 *  (B) at process exit, its global shared_ptr<PyState> is destroyed by a static destructor and afterwards
 *      assigned nullptr by its library destructor (through finalizePythonInterpreter()), which writes into
 *      freed memory and corrupts the heap.
 *
 * This loader, in front of the unchanged stock library:
 *  - answers fmi2GetVersion and fmi2GetTypesPlatform itself and forwards every other FMI 2.0 function to
 *    the stock library, resolved on its own handle;
 *  - loads everything lazily in the first fmi2Instantiate: when the host has no Python (no Py_IsInitialized
 *    in the process), libpython RTLD_GLOBAL and the program name of the Python environment the FMU was built
 *    for (python-environment.cfg beside this file, overridable by THERMOFLUTTER_LIBPYTHON and
 *    THERMOFLUTTER_PYTHON); then the stock library by absolute path, RTLD_LOCAL (every copy has the same
 *    soname);
 *  - registers an atexit handler right after loading the stock library. Exit handlers run last in, first
 *    out, so it runs before the stock library's static destructor (registered when that library was
 *    initialized, i.e. earlier) and releases the PyState while the shared_ptr is still alive: the static
 *    destructor and the later library destructor then see an empty pointer and touch nothing. The loader is
 *    linked with -z nodelete so that the handler stays valid after a host's dlclose;
 *  - keeps the host's SIGINT, SIGPIPE and SIGXFSZ dispositions across the interpreter's initialization (a
 *    C host stays interruptible with Ctrl-C);
 *  - serves fmi2GetReal/fmi2SetReal of the plain input and output variables without entering Python: the FMU's
 *    facade shares its flat store of Real values with the loader while it is instantiated (the value table,
 *    fmus/common/fmu_support/value_table.py, the one place of its layout besides this file) and marks which
 *    values are current; every other call (parameters, on-demand outputs not computed yet, inputs whose setting
 *    has a side effect, unknown references) goes to the stock library unchanged. The values are the same
 *    doubles either way. The component handed to the host is the loader's own (`instance`), which holds the
 *    stock library's component and the table.
 *
 * Failures are reported through the host's logger (and stderr when it has none), and fmi2Instantiate
 * returns NULL.
 *
 * Build: cc -std=c11 -O2 -fPIC -shared -fvisibility=hidden -Wl,-z,nodelete -o X.so fmu_loader.c -ldl -lpthread
 * (thermoflutter build does this: src/thermoflutter/native_loader.py).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <link.h>
#include <pthread.h>
#include <signal.h>
#include <stdint.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <wchar.h>

#include "fmi2_api.h"

#define EXPORT __attribute__((visibility("default")))

#define STOCK_LIBRARY "libpythonfmu-export.so"
#define CONFIG_FILE "python-environment.cfg"
#define ENV_LIBPYTHON "THERMOFLUTTER_LIBPYTHON"
#define ENV_PYTHON "THERMOFLUTTER_PYTHON"

/* not exported (only FMI functions are), but in the binary: thermoflutter validate looks for it to report
   which binary an FMU carries */
__attribute__((used)) static const char LOADER_ID[] = "thermoflutter-fmu-loader 1";

/* ------------------------------------------------------------------ the stock library's functions */
#define FMI2_FORWARDED(X)                                                                                     \
    X(fmi2SetDebugLogging) X(fmi2Instantiate) X(fmi2FreeInstance) X(fmi2SetupExperiment)                      \
    X(fmi2EnterInitializationMode) X(fmi2ExitInitializationMode) X(fmi2Terminate) X(fmi2Reset)                \
    X(fmi2GetReal) X(fmi2GetInteger) X(fmi2GetBoolean) X(fmi2GetString)                                       \
    X(fmi2SetReal) X(fmi2SetInteger) X(fmi2SetBoolean) X(fmi2SetString)                                       \
    X(fmi2GetFMUstate) X(fmi2SetFMUstate) X(fmi2FreeFMUstate) X(fmi2SerializedFMUstateSize)                   \
    X(fmi2SerializeFMUstate) X(fmi2DeSerializeFMUstate) X(fmi2GetDirectionalDerivative)                       \
    X(fmi2SetRealInputDerivatives) X(fmi2GetRealOutputDerivatives) X(fmi2DoStep) X(fmi2CancelStep)            \
    X(fmi2GetStatus) X(fmi2GetRealStatus) X(fmi2GetIntegerStatus) X(fmi2GetBooleanStatus)                     \
    X(fmi2GetStringStatus)

static struct {
#define DECLARE_POINTER(name) name##TYPE *name;
    FMI2_FORWARDED(DECLARE_POINTER)
#undef DECLARE_POINTER
    void (*finalize)(void); /* finalizePythonInterpreter: releases the stock library's PyState */
} stock;

static pthread_mutex_t load_lock = PTHREAD_MUTEX_INITIALIZER;
/* the stock library's functions are in `stock`: set once under load_lock, read with acquire semantics */
static int loaded = 0;
#define LOADED() __atomic_load_n(&loaded, __ATOMIC_ACQUIRE)

/* ------------------------------------------------------------------ reporting */
static void report(const fmi2CallbackFunctions *functions, fmi2String instance, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void report(const fmi2CallbackFunctions *functions, fmi2String instance, const char *fmt, ...) {
    char message[2048];
    va_list args;
    va_start(args, fmt);
    vsnprintf(message, sizeof message, fmt, args);
    va_end(args);
    if (functions != NULL && functions->logger != NULL) {
        /* the message goes as an argument, never as the format: a path may contain '%' */
        functions->logger(functions->componentEnvironment, instance ? instance : "", fmi2Error, "logStatusError",
                          "%s", message);
    } else {
        fprintf(stderr, "thermoflutter FMU loader: %s\n", message);
    }
}

/* ------------------------------------------------------------------ configuration */
typedef struct {
    char folder[PATH_MAX];    /* binaries/linux64 of this FMU copy */
    char libpython[PATH_MAX]; /* shared libpython to load RTLD_GLOBAL in a host without Python */
    char python[PATH_MAX];    /* interpreter (venv bin/python) whose environment the FMU runs in */
} loader_config;

/* the folder of this loader: the origin the dynamic linker recorded when it loaded us (absolute even when
 * the host loaded us by a relative path and changed directory since), else our file name resolved now */
static int this_folder(char *out, size_t size) {
    Dl_info info;
    struct link_map *self = NULL;
    if (dladdr1((void *)&this_folder, &info, (void **)&self, RTLD_DL_LINKMAP) == 0) return -1;
    char origin[PATH_MAX];
    if (self != NULL && dlinfo(self, RTLD_DI_ORIGIN, origin) == 0 && origin[0] == '/') {
        return (size_t)snprintf(out, size, "%s", origin) < size ? 0 : -1;
    }
    char resolved[PATH_MAX];
    if (info.dli_fname == NULL || realpath(info.dli_fname, resolved) == NULL) return -1;
    char *slash = strrchr(resolved, '/');
    if (slash == NULL) return -1;
    *slash = '\0';
    return (size_t)snprintf(out, size, "%s", resolved) < size ? 0 : -1;
}

static void strip(char *s) {
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == '\r' || s[n - 1] == ' ' || s[n - 1] == '\t')) s[--n] = '\0';
    size_t k = 0;
    while (s[k] == ' ' || s[k] == '\t') k++;
    if (k) memmove(s, s + k, n - k + 1);
}

/* `key = value` lines, '#' comments; unknown keys are ignored */
static void read_config(loader_config *cfg) {
    char path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/%s", cfg->folder, CONFIG_FILE);
    FILE *f = fopen(path, "r");
    if (f == NULL) return;
    char line[PATH_MAX + 64];
    while (fgets(line, sizeof line, f) != NULL) {
        if (line[0] == '#') continue;
        char *eq = strchr(line, '=');
        if (eq == NULL) continue;
        *eq = '\0';
        char *key = line, *value = eq + 1;
        strip(key);
        strip(value);
        if (strcmp(key, "libpython") == 0) snprintf(cfg->libpython, sizeof cfg->libpython, "%s", value);
        if (strcmp(key, "python") == 0) snprintf(cfg->python, sizeof cfg->python, "%s", value);
    }
    fclose(f);
}

static void override_from_environment(loader_config *cfg) {
    const char *v = getenv(ENV_LIBPYTHON);
    if (v != NULL && v[0] != '\0') snprintf(cfg->libpython, sizeof cfg->libpython, "%s", v);
    v = getenv(ENV_PYTHON);
    if (v != NULL && v[0] != '\0') snprintf(cfg->python, sizeof cfg->python, "%s", v);
}

/* ------------------------------------------------------------------ Python in a host without it */
typedef void set_program_name_fn(const wchar_t *);
typedef wchar_t *decode_locale_fn(const char *, size_t *);
typedef int is_initialized_fn(void);

static int host_has_python(void) { return dlsym(RTLD_DEFAULT, "Py_IsInitialized") != NULL; }

/* libpython RTLD_GLOBAL (extension modules resolve their Py* symbols process-wide), then the program name of
 * the configured interpreter: Python derives sys.prefix, the standard library and a venv's site-packages
 * (pyvenv.cfg) from it exactly as when that interpreter is run. */
static int load_python(const loader_config *cfg, const fmi2CallbackFunctions *functions, fmi2String instance) {
    if (cfg->libpython[0] == '\0') {
        report(functions, instance,
               "the host has no Python and no libpython is configured (%s/%s has no 'libpython =' line and %s is "
               "not set); this FMU needs a shared libpython (Python built with --enable-shared)",
               cfg->folder, CONFIG_FILE, ENV_LIBPYTHON);
        return -1;
    }
    if (cfg->python[0] == '\0' || access(cfg->python, X_OK) != 0) {
        report(functions, instance,
               "the Python interpreter '%s' this FMU was built for is not an executable file here (%s); "
               "set %s to the bin/python of an environment with numpy and scipy (and %s to its libpython)",
               cfg->python, cfg->python[0] ? strerror(errno) : "not configured", ENV_PYTHON, ENV_LIBPYTHON);
        return -1;
    }
    void *lib = dlopen(cfg->libpython, RTLD_NOW | RTLD_GLOBAL);
    if (lib == NULL) {
        report(functions, instance, "cannot load libpython '%s': %s (set %s to the right file)", cfg->libpython,
               dlerror(), ENV_LIBPYTHON);
        return -1;
    }
    is_initialized_fn *is_initialized = (is_initialized_fn *)dlsym(lib, "Py_IsInitialized");
    set_program_name_fn *set_program_name = (set_program_name_fn *)dlsym(lib, "Py_SetProgramName");
    decode_locale_fn *decode_locale = (decode_locale_fn *)dlsym(lib, "Py_DecodeLocale");
    if (is_initialized == NULL || set_program_name == NULL || decode_locale == NULL) {
        report(functions, instance, "'%s' is not a usable libpython (no Py_IsInitialized, Py_SetProgramName or "
               "Py_DecodeLocale)", cfg->libpython);
        return -1;
    }
    if (!is_initialized()) {
        /* Python keeps the pointer for the life of the process: never freed */
        wchar_t *program = decode_locale(cfg->python, NULL);
        if (program == NULL) {
            report(functions, instance, "cannot decode the interpreter path '%s'", cfg->python);
            return -1;
        }
        set_program_name(program);
    }
    return 0;
}

/* ------------------------------------------------------------------ exit */
static void release_python_state(void) {
    /* runs before the stock library's static destructors (see the header); in a C host this ends the
       interpreter (Py_Finalize on the stock library's own worker thread) while everything is still alive */
    if (stock.finalize != NULL) stock.finalize();
}

/* ------------------------------------------------------------------ loading */
static int load_stock(const fmi2CallbackFunctions *functions, fmi2String instance) {
    loader_config cfg;
    memset(&cfg, 0, sizeof cfg);
    if (this_folder(cfg.folder, sizeof cfg.folder) != 0) {
        report(functions, instance, "cannot find the folder of the FMU's loader library");
        return -1;
    }
    if (!host_has_python()) {
        read_config(&cfg);
        override_from_environment(&cfg);
        if (load_python(&cfg, functions, instance) != 0) return -1;
    }
    char path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/%s", cfg.folder, STOCK_LIBRARY);
    void *handle = dlopen(path, RTLD_NOW | RTLD_LOCAL); /* never closed: it cannot be unloaded anyway */
    if (handle == NULL) {
        report(functions, instance, "cannot load the FMU's pythonfmu library '%s': %s", path, dlerror());
        return -1;
    }
#define RESOLVE(name)                                                                                         \
    stock.name = (name##TYPE *)dlsym(handle, #name);                                                          \
    if (stock.name == NULL) {                                                                                 \
        report(functions, instance, "'%s' does not export %s", path, #name);                                 \
        return -1;                                                                                            \
    }
    FMI2_FORWARDED(RESOLVE)
#undef RESOLVE
    stock.finalize = (void (*)(void))dlsym(handle, "finalizePythonInterpreter");
    if (stock.finalize == NULL) {
        report(functions, instance, "'%s' does not export finalizePythonInterpreter: not a pythonfmu 0.6.7-0.7 "
               "library, whose exit order this loader repairs", path);
        return -1;
    }
    if (atexit(release_python_state) != 0) {
        report(functions, instance, "cannot register the exit handler that ends Python safely");
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------------ the value table shared by the facade
 * Layout (ABI 2) mirrored by fmu_support.value_table.ValueTable. The facade owns the memory; it fills the
 * pointers and sets `enabled` once its store exists, and keeps `fresh` up to date as its on-demand outputs go
 * stale and are recomputed. All FMI calls on one instance come from one thread at a time (FMI 2.0 §2.1.5), and
 * the facade changes the table only inside such calls: no locking is needed. */
#define VALUE_TABLE_ABI 2
enum { KIND_PYTHON = 0, KIND_CURRENT = 1, KIND_GROUP = 2 }; /* get_kind: KIND_GROUP + g for group g */

typedef struct {
    uint64_t abi;             /* VALUE_TABLE_ABI */
    uint64_t enabled;         /* 0: every call goes to the stock library */
    uint64_t n;               /* value references 0 .. n - 1 */
    uint64_t n_groups;        /* entries of fresh */
    double *values;           /* values[vr] */
    const uint8_t *get_kind;  /* KIND_PYTHON, KIND_CURRENT or KIND_GROUP + g (current while fresh[g] != 0) */
    const uint8_t *set_plain; /* 1: an input the loader may write (setting it has no side effect in Python) */
    const uint8_t *fresh;     /* fresh[g] != 0: the values of group g are current */
    uint64_t call_status;     /* the worst fmi2Status the facade logged in the present call (reset before it) */
} value_table;

/* the component the host holds */
typedef struct {
    fmi2Component stock;
    value_table *table; /* NULL: no table shared, or dropped after fmi2Fatal (Python may have freed it) */
} instance;

#define STOCK(c) (((instance *)(c))->stock)

/* the instance being created by fmi2Instantiate (under load_lock) and the thread creating it: the facade's
 * __init__ runs inside the stock fmi2Instantiate on that thread and shares its table then */
static instance *pending = NULL;
static pthread_t pending_thread;

/* Called by the facade (through ctypes) while it is instantiated; 1 if the table was taken. */
EXPORT int thermoflutter_share_values(value_table *table) {
    if (table == NULL || table->abi != VALUE_TABLE_ABI) return 0;
    if (pending == NULL || !pthread_equal(pending_thread, pthread_self())) return 0;
    pending->table = table;
    return 1;
}

static int table_ready(const value_table *t) { return t != NULL && t->enabled && t->values != NULL; }

static int all_current(const value_table *t, const fmi2ValueReference vr[], size_t n) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= t->n) return 0;
        uint8_t kind = t->get_kind[vr[i]];
        if (kind == KIND_CURRENT) continue;
        if (kind < KIND_GROUP || (uint64_t)(kind - KIND_GROUP) >= t->n_groups || !t->fresh[kind - KIND_GROUP]) return 0;
    }
    return 1;
}

static int all_plain(const value_table *t, const fmi2ValueReference vr[], size_t n) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= t->n || !t->set_plain[vr[i]]) return 0;
    }
    return 1;
}

/* a forwarded call's status; after fmi2Fatal the stock library may have released the Python instance, and with
 * it the table's memory: the table is dropped */
static fmi2Status checked(instance *inst, fmi2Status status) {
    if (status == fmi2Fatal) {
        inst->table = NULL;
        return status;
    }
    /* pythonfmu returns fmi2OK from setters, initialization and the state calls, and fmi2Discard from every
       refused doStep, whatever the facade logged: the call returns the worst status the facade reported in it
       (a refused parameter, call or state is fmi2Error at that call; a step the solver could not take stays
       fmi2Discard) */
    value_table *t = inst->table;
    if (t != NULL && t->call_status > (uint64_t)status && t->call_status <= (uint64_t)fmi2Error)
        status = (fmi2Status)t->call_status;
    return status;
}

/* before a call goes to the stock library: no status reported yet */
static instance *calling(fmi2Component c) {
    instance *inst = (instance *)c;
    if (inst->table != NULL) inst->table->call_status = fmi2OK;
    return inst;
}

static const int KEPT_SIGNALS[] = {SIGINT, SIGPIPE, SIGXFSZ};
#define N_KEPT_SIGNALS (sizeof KEPT_SIGNALS / sizeof KEPT_SIGNALS[0])

EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                     fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                                     fmi2Boolean visible, fmi2Boolean loggingOn) {
    pthread_mutex_lock(&load_lock);
    if (!loaded) {
        if (load_stock(functions, instanceName) != 0) {
            memset(&stock, 0, sizeof stock);
            pthread_mutex_unlock(&load_lock);
            return NULL;
        }
        __atomic_store_n(&loaded, 1, __ATOMIC_RELEASE);
    }
    /* the first instantiation in a host without Python initializes the interpreter, which installs its own
       SIGINT handler and ignores SIGPIPE and SIGXFSZ: the host's dispositions are put back afterwards */
    int python_before = host_has_python() && ((is_initialized_fn *)dlsym(RTLD_DEFAULT, "Py_IsInitialized"))();
    struct sigaction saved[N_KEPT_SIGNALS];
    if (!python_before) {
        for (size_t i = 0; i < N_KEPT_SIGNALS; i++) sigaction(KEPT_SIGNALS[i], NULL, &saved[i]);
    }
    instance *inst = (instance *)calloc(1, sizeof *inst);
    if (inst == NULL) {
        pthread_mutex_unlock(&load_lock);
        report(functions, instanceName, "out of memory");
        return NULL;
    }
    pending = inst;
    pending_thread = pthread_self();
    fmi2Component c = stock.fmi2Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, functions,
                                            visible, loggingOn);
    pending = NULL;
    if (!python_before) {
        for (size_t i = 0; i < N_KEPT_SIGNALS; i++) sigaction(KEPT_SIGNALS[i], &saved[i], NULL);
    }
    pthread_mutex_unlock(&load_lock);
    if (c == NULL) {
        free(inst);
        return NULL;
    }
    inst->stock = c;
    return inst;
}

EXPORT const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
EXPORT const char *fmi2GetVersion(void) { return fmi2Version; }

/* ------------------------------------------------------------------ forwarding
 * A component exists only after a successful fmi2Instantiate, which loaded the stock library: a call before
 * that has no valid component and is an error. */
#define NOT_LOADED fmi2Error

EXPORT void fmi2FreeInstance(fmi2Component c) {
    if (LOADED() && c != NULL) {
        instance *inst = (instance *)c;
        inst->table = NULL;
        stock.fmi2FreeInstance(inst->stock);
        free(inst);
    }
}

/* every other function: the stock library's, on its own component */
#define FORWARD(name, params, args)                                                                           \
    EXPORT fmi2Status name params {                                                                           \
        if (!LOADED() || c == NULL) return NOT_LOADED;                                                        \
        instance *inst = calling(c); /* before the call: the order of a call's arguments is unspecified */    \
        fmi2Status status = stock.name args;                                                                  \
        return checked(inst, status);                                                                         \
    }

/* pythonfmu's reset creates a new Python instance of the FMU class: the old table goes (its memory may go with
 * the old instance), and the new instance shares its own while it is created, as in fmi2Instantiate */
EXPORT fmi2Status fmi2Reset(fmi2Component c) {
    if (!LOADED() || c == NULL) return NOT_LOADED;
    instance *inst = (instance *)c;
    inst->table = NULL;
    pthread_mutex_lock(&load_lock);
    pending = inst;
    pending_thread = pthread_self();
    fmi2Status status = stock.fmi2Reset(inst->stock);
    pending = NULL;
    pthread_mutex_unlock(&load_lock);
    return checked(inst, status);
}

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    if (!LOADED() || c == NULL) return NOT_LOADED;
    instance *inst = (instance *)c;
    const value_table *t = inst->table;
    if (n > 0 && table_ready(t) && all_current(t, vr, n)) {
        for (size_t i = 0; i < n; i++) v[i] = t->values[vr[i]];
        return fmi2OK;
    }
    calling(c);
    fmi2Status status = stock.fmi2GetReal(inst->stock, vr, n, v);
    return checked(inst, status);
}

EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    if (!LOADED() || c == NULL) return NOT_LOADED;
    instance *inst = (instance *)c;
    value_table *t = inst->table;
    if (n > 0 && table_ready(t) && all_plain(t, vr, n)) {
        for (size_t i = 0; i < n; i++) t->values[vr[i]] = v[i];
        return fmi2OK;
    }
    calling(c);
    fmi2Status status = stock.fmi2SetReal(inst->stock, vr, n, v);
    return checked(inst, status);
}

FORWARD(fmi2SetDebugLogging, (fmi2Component c, fmi2Boolean on, size_t n, const fmi2String categories[]),
        (STOCK(c), on, n, categories))
FORWARD(fmi2SetupExperiment,
        (fmi2Component c, fmi2Boolean tolerance_defined, fmi2Real tolerance, fmi2Real start,
         fmi2Boolean stop_defined, fmi2Real stop),
        (STOCK(c), tolerance_defined, tolerance, start, stop_defined, stop))
FORWARD(fmi2EnterInitializationMode, (fmi2Component c), (STOCK(c)))
FORWARD(fmi2ExitInitializationMode, (fmi2Component c), (STOCK(c)))
FORWARD(fmi2Terminate, (fmi2Component c), (STOCK(c)))
FORWARD(fmi2GetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]),
        (STOCK(c), vr, n, v))
FORWARD(fmi2GetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]),
        (STOCK(c), vr, n, v))
FORWARD(fmi2GetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]), (STOCK(c), vr, n, v))
FORWARD(fmi2SetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]),
        (STOCK(c), vr, n, v))
FORWARD(fmi2SetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]),
        (STOCK(c), vr, n, v))
FORWARD(fmi2SetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]),
        (STOCK(c), vr, n, v))
FORWARD(fmi2GetFMUstate, (fmi2Component c, fmi2FMUstate *s), (STOCK(c), s))
FORWARD(fmi2SetFMUstate, (fmi2Component c, fmi2FMUstate s), (STOCK(c), s))
FORWARD(fmi2FreeFMUstate, (fmi2Component c, fmi2FMUstate *s), (STOCK(c), s))
FORWARD(fmi2SerializedFMUstateSize, (fmi2Component c, fmi2FMUstate s, size_t *size), (STOCK(c), s, size))
FORWARD(fmi2SerializeFMUstate, (fmi2Component c, fmi2FMUstate s, fmi2Byte bytes[], size_t size),
        (STOCK(c), s, bytes, size))
FORWARD(fmi2DeSerializeFMUstate, (fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *s),
        (STOCK(c), bytes, size, s))
FORWARD(fmi2GetDirectionalDerivative,
        (fmi2Component c, const fmi2ValueReference unknown[], size_t n_unknown, const fmi2ValueReference known[],
         size_t n_known, const fmi2Real dv_known[], fmi2Real dv_unknown[]),
        (STOCK(c), unknown, n_unknown, known, n_known, dv_known, dv_unknown))
FORWARD(fmi2SetRealInputDerivatives,
        (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer order[], const fmi2Real v[]),
        (STOCK(c), vr, n, order, v))
FORWARD(fmi2GetRealOutputDerivatives,
        (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer order[], fmi2Real v[]),
        (STOCK(c), vr, n, order, v))
FORWARD(fmi2DoStep, (fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_set_state), (STOCK(c), t, h, no_set_state))
FORWARD(fmi2CancelStep, (fmi2Component c), (STOCK(c)))
FORWARD(fmi2GetStatus, (fmi2Component c, const fmi2StatusKind s, fmi2Status *v), (STOCK(c), s, v))
FORWARD(fmi2GetRealStatus, (fmi2Component c, const fmi2StatusKind s, fmi2Real *v), (STOCK(c), s, v))
FORWARD(fmi2GetIntegerStatus, (fmi2Component c, const fmi2StatusKind s, fmi2Integer *v), (STOCK(c), s, v))
FORWARD(fmi2GetBooleanStatus, (fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v), (STOCK(c), s, v))
FORWARD(fmi2GetStringStatus, (fmi2Component c, const fmi2StatusKind s, fmi2String *v), (STOCK(c), s, v))
