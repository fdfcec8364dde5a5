/* FMI 2.0 co-simulation entry points for the Python slaves of fmu-gearbox.
 *
 * Why our own wrapper (pythonfmu 0.7's prebuilt one is the fallback):
 *   - every failure reaches the host as fmi2Error with the reason in its log (pythonfmu turns a
 *     Python exception into fmi2Fatal and a refused step into fmi2Discard);
 *   - Real, Integer and Boolean values live in arrays the slave owns (SafeSlave.bridge_reals,
 *     bridge_integers, bridge_booleans, indexed by value reference), so the getters and setters
 *     of these types are C loops over
 *     memory: no Python call per value (pythonfmu: about 1.2 us per value, measured) and no
 *     Python call at all unless outputs are out of date;
 *   - one instance is one Python object and nothing else: no module-namespace juggling.
 *
 * The slave side of the contract is documented in fmu_gearbox/fmu/slave.py ("Bridge protocol").
 * Outputs are refreshed lazily: any call that can change them (a setter, doStep, a state
 * restore, initialization) marks them stale, and the first getter that reads an output then
 * calls slave.bridge_refresh() once, which writes every output into the arrays.
 *
 * Python: in a Python host (fmpy, libcosimpy) the interpreter is already running and every call
 * takes the GIL (a host may step instances from other threads).  In a host without Python the
 * first fmi2Instantiate starts an interpreter and puts the paths listed in
 * resources/bridge_paths.txt (the build environment's site-packages) on sys.path.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

enum { KIND_NONE = 0, KIND_SETTABLE = 1, KIND_OUTPUT = 2 };
enum { MODE_INSTANTIATED, MODE_INITIALIZATION, MODE_STEP, MODE_TERMINATED, MODE_FAILED };

typedef struct {
    char *name;
    char *resources;              /* decoded path of the resources folder */
    fmi2CallbackFunctions cb;
    int log_ok_messages;          /* fmi2SetDebugLogging(on): also pass fmi2OK messages on */
    int mode;
    PyObject *slave;
    PyObject *log_queue;          /* the slave's list of LogMsg, drained after every call */
    Py_buffer reals, integers, booleans;
    const unsigned char *real_kind, *integer_kind, *boolean_kind;   /* KIND_* per value reference */
    size_t n_real, n_integer, n_boolean;
    PyObject *kinds_owner[3];
    int stale;                    /* outputs need slave.bridge_refresh() before a read */
    PyObject *strings;            /* fmi2GetString's last values: their UTF-8 must outlive the call */
} Instance;

typedef struct { PyObject *state; } SavedState;

static const char *CATEGORY[] = {"logStatusOK", "logStatusWarning", "logStatusDiscard", "logStatusError",
                                 "logStatusFatal", "logStatusPending"};

/* -- logging ------------------------------------------------------------------------------ */
static void emit(Instance *in, fmi2Status status, const char *category, const char *msg) {
    if (in->cb.logger == NULL) return;
    if (status == fmi2OK && !in->log_ok_messages) return;
    /* The message is a printf format for the host (FMI 2.0, 2.1.5); hosts that print it as it
     * is -- many do -- would show a "%s", so it is passed as the format with '%' doubled. */
    char buf[2048];
    size_t o = 0;
    for (const char *p = msg; *p && o + 2 < sizeof buf; p++) {
        if (*p == '%') buf[o++] = '%';
        buf[o++] = *p;
    }
    buf[o] = 0;
    in->cb.logger(in->cb.componentEnvironment, in->name, status, category, buf);
}

static void emitf(Instance *in, fmi2Status status, const char *fmt, ...) {
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    emit(in, status, CATEGORY[status], buf);
}

/* Pass on what the slave logged (SafeSlave.log appends LogMsg(status, category, msg)). */
static void drain_log(Instance *in) {
    if (in->log_queue == NULL || PyList_GET_SIZE(in->log_queue) == 0) return;
    Py_ssize_t n = PyList_GET_SIZE(in->log_queue);
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *m = PyList_GET_ITEM(in->log_queue, i);
        PyObject *st = PyObject_GetAttrString(m, "status");
        PyObject *cat = PyObject_GetAttrString(m, "category");
        PyObject *msg = PyObject_GetAttrString(m, "msg");
        long status = st ? PyLong_AsLong(st) : fmi2Error;
        const char *c = cat ? PyUnicode_AsUTF8(cat) : NULL;
        const char *s = msg ? PyUnicode_AsUTF8(msg) : NULL;
        if (status < fmi2OK || status > fmi2Pending) status = fmi2Error;
        if (PyErr_Occurred()) PyErr_Clear();
        emit(in, (fmi2Status)status, c ? c : CATEGORY[status], s ? s : "(unreadable log message)");
        Py_XDECREF(st);
        Py_XDECREF(cat);
        Py_XDECREF(msg);
    }
    PyList_SetSlice(in->log_queue, 0, n, NULL);
}

/* A Python exception -> one fmi2Error log line "<what>: <Type>: <message>"; returns fmi2Error. */
static fmi2Status python_failure(Instance *in, const char *what) {
    PyObject *type, *value, *tb;
    PyErr_Fetch(&type, &value, &tb);
    PyErr_NormalizeException(&type, &value, &tb);
    const char *tname = type ? ((PyTypeObject *)type)->tp_name : "error";
    PyObject *text = value ? PyObject_Str(value) : NULL;
    const char *s = text ? PyUnicode_AsUTF8(text) : NULL;
    if (PyErr_Occurred()) PyErr_Clear();
    drain_log(in);   /* what the slave logged first explains the failure best */
    if (!(value && PyObject_HasAttrString(value, "already_logged")))   /* slave.LoggedError */
        emitf(in, fmi2Error, "%s: %s: %s", what, tname, s ? s : "(no message)");
    Py_XDECREF(text);
    Py_XDECREF(type);
    Py_XDECREF(value);
    Py_XDECREF(tb);
    return fmi2Error;
}

/* -- helpers --------------------------------------------------------------------------------- */
static char *copy_string(const char *s) {
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

/* file:///a/b%20c -> /a/b c (RFC 8089; also file:/a and a plain path) */
static char *uri_to_path(const char *uri) {
    const char *p = uri;
    if (strncmp(p, "file://", 7) == 0) {
        p += 7;
        if (*p != '/') { p = strchr(p, '/'); if (!p) return NULL; }   /* file://host/path */
    } else if (strncmp(p, "file:", 5) == 0) {
        p += 5;
    }
    char *out = malloc(strlen(p) + 1), *o = out;
    if (!out) return NULL;
    for (; *p; p++) {
        if (*p == '%' && p[1] && p[2]) {
            char hex[3] = {p[1], p[2], 0};
            *o++ = (char)strtol(hex, NULL, 16);
            p += 2;
        } else {
            *o++ = *p;
        }
    }
    *o = 0;
    size_t n = strlen(out);
    while (n > 1 && out[n - 1] == '/') out[--n] = 0;
    return out;
}

static int read_text(const char *folder, const char *file, char *buf, size_t size) {
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", folder, file);
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    size_t n = fread(buf, 1, size - 1, f);
    fclose(f);
    buf[n] = 0;
    while (n && (buf[n - 1] == '\n' || buf[n - 1] == '\r' || buf[n - 1] == ' ')) buf[--n] = 0;
    return 0;
}

static int take_buffer(Instance *in, const char *attr, Py_buffer *view, const char *format, size_t itemsize) {
    PyObject *obj = PyObject_GetAttrString(in->slave, attr);
    if (!obj) return -1;
    int rc = PyObject_GetBuffer(obj, view, PyBUF_WRITABLE | PyBUF_C_CONTIGUOUS | PyBUF_FORMAT);
    Py_DECREF(obj);
    if (rc) return -1;
    if ((size_t)view->itemsize != itemsize || view->format == NULL || strcmp(view->format, format) != 0) {
        PyBuffer_Release(view);
        view->obj = NULL;
        PyErr_Format(PyExc_TypeError, "%s must be a C-contiguous array of '%s' (got '%s')", attr, format,
                     view->format ? view->format : "?");
        return -1;
    }
    return 0;
}

static const unsigned char *take_kinds(Instance *in, const char *attr, int slot, size_t n) {
    PyObject *obj = PyObject_GetAttrString(in->slave, attr);
    if (!obj) return NULL;
    if (!PyBytes_Check(obj) || (size_t)PyBytes_GET_SIZE(obj) != n) {
        PyErr_Format(PyExc_TypeError, "%s must be bytes of length %zu", attr, n);
        Py_DECREF(obj);
        return NULL;
    }
    in->kinds_owner[slot] = obj;
    return (const unsigned char *)PyBytes_AS_STRING(obj);
}

static void release_slave(Instance *in) {
    if (in->reals.obj) PyBuffer_Release(&in->reals);
    if (in->integers.obj) PyBuffer_Release(&in->integers);
    if (in->booleans.obj) PyBuffer_Release(&in->booleans);
    in->reals.obj = in->integers.obj = in->booleans.obj = NULL;
    for (int k = 0; k < 3; k++) Py_CLEAR(in->kinds_owner[k]);
    Py_CLEAR(in->log_queue);
    Py_CLEAR(in->strings);
    Py_CLEAR(in->slave);
}

/* Import resources/slavemodule.txt's module, make the instance, take its arrays. */
static int create_slave(Instance *in, int visible) {
    char module_name[512], class_name[512];
    if (read_text(in->resources, "slavemodule.txt", module_name, sizeof module_name)) {
        emitf(in, fmi2Error, "cannot read %s/slavemodule.txt (the FMU's resources folder)", in->resources);
        return -1;
    }
    if (read_text(in->resources, "slaveclass.txt", class_name, sizeof class_name))
        snprintf(class_name, sizeof class_name, "%s", module_name);   /* the project's builds name both alike */
    PyObject *sys_path = PySys_GetObject("path");   /* borrowed */
    PyObject *folder = PyUnicode_DecodeFSDefault(in->resources);
    if (sys_path && folder && !PySequence_Contains(sys_path, folder)) PyList_Insert(sys_path, 0, folder);
    Py_XDECREF(folder);
    PyObject *module = PyImport_ImportModule(module_name);
    if (!module) return python_failure(in, "fmi2Instantiate: import of the FMU's Python module failed"), -1;
    PyObject *cls = PyObject_GetAttrString(module, class_name);
    Py_DECREF(module);
    if (!cls) return python_failure(in, "fmi2Instantiate: the FMU's Python class is missing"), -1;
    PyObject *kwargs = Py_BuildValue("{s:s,s:s,s:O}", "instance_name", in->name, "resources", in->resources,
                                     "visible", visible ? Py_True : Py_False);
    PyObject *args = PyTuple_New(0);
    in->slave = kwargs && args ? PyObject_Call(cls, args, kwargs) : NULL;
    Py_DECREF(cls);
    Py_XDECREF(kwargs);
    Py_XDECREF(args);
    if (!in->slave) return python_failure(in, "fmi2Instantiate: the FMU's Python class failed"), -1;
    in->log_queue = PyObject_GetAttrString(in->slave, "log_queue");
    if (!in->log_queue || !PyList_Check(in->log_queue)) {
        if (!PyErr_Occurred()) PyErr_SetString(PyExc_TypeError, "log_queue must be a list");
        return python_failure(in, "fmi2Instantiate: the slave does not follow the bridge protocol"), -1;
    }
    if (take_buffer(in, "bridge_reals", &in->reals, "d", sizeof(double)) ||
        take_buffer(in, "bridge_integers", &in->integers, "i", sizeof(int)) ||
        take_buffer(in, "bridge_booleans", &in->booleans, "i", sizeof(int)))
        return python_failure(in, "fmi2Instantiate: the slave does not follow the bridge protocol"), -1;
    in->n_real = (size_t)(in->reals.len / (Py_ssize_t)sizeof(double));
    in->n_integer = (size_t)(in->integers.len / (Py_ssize_t)sizeof(int));
    in->n_boolean = (size_t)(in->booleans.len / (Py_ssize_t)sizeof(int));
    in->real_kind = take_kinds(in, "bridge_real_kinds", 0, in->n_real);
    in->integer_kind = in->real_kind ? take_kinds(in, "bridge_integer_kinds", 1, in->n_integer) : NULL;
    in->boolean_kind = in->integer_kind ? take_kinds(in, "bridge_boolean_kinds", 2, in->n_boolean) : NULL;
    if (!in->real_kind || !in->integer_kind || !in->boolean_kind)
        return python_failure(in, "fmi2Instantiate: the slave does not follow the bridge protocol"), -1;
    drain_log(in);
    in->stale = 1;
    return 0;
}

/* Call slave.<method>(*args) under the GIL's protection (held by the caller).  A False result
 * is a refusal the slave has already explained in its log; an exception is reported here. */
static fmi2Status call(Instance *in, const char *what, const char *method, PyObject *args, PyObject **result) {
    PyObject *fn = PyObject_GetAttrString(in->slave, method);
    PyObject *r = fn ? PyObject_CallObject(fn, args) : NULL;
    Py_XDECREF(fn);
    if (!r) return python_failure(in, what);
    drain_log(in);
    if (result) { *result = r; return fmi2OK; }
    fmi2Status status = (r == Py_False) ? fmi2Error : fmi2OK;
    Py_DECREF(r);
    return status;
}

#define ENTER(c, what)                                                                          \
    Instance *in = (Instance *)(c);                                                              \
    if (in == NULL) return fmi2Error;                                                            \
    if (in->slave == NULL) { emitf(in, fmi2Error, "%s: the instance has no model (instantiation failed)", what); return fmi2Error; } \
    PyGILState_STATE gil_ = PyGILState_Ensure()
#define LEAVE(status) do { fmi2Status s_ = (status); PyGILState_Release(gil_); return s_; } while (0)

static int refresh(Instance *in) {
    if (!in->stale) return 0;
    PyObject *r = NULL;
    if (call(in, "refreshing the outputs", "bridge_refresh", NULL, &r) != fmi2OK) return -1;
    Py_DECREF(r);
    in->stale = 0;
    return 0;
}

/* -- inquiry ---------------------------------------------------------------------------------- */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories, const fmi2String categories[]) {
    Instance *in = (Instance *)c;
    (void)nCategories;
    (void)categories;
    if (in == NULL) return fmi2Error;
    in->log_ok_messages = loggingOn ? 1 : 0;   /* warnings and errors are always passed on */
    return fmi2OK;
}

/* -- life cycle ------------------------------------------------------------------------------ */

/* A host without Python: start an interpreter whose home is the build's Python installation
 * (resources/bridge_home.txt, unless PYTHONHOME is set) with the build environment's packages
 * on sys.path (resources/bridge_paths.txt).  Signal handlers stay the host's. */
static void start_python(const char *resources) {
#ifdef BRIDGE_LIBPYTHON
    /* libpython came in as this library's dependency, its symbols local to it; Python's own
     * extension modules (math, _ctypes, ...) need them global */
    dlopen(BRIDGE_LIBPYTHON, RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL);
#endif
    PyConfig config;
    PyConfig_InitPythonConfig(&config);
    config.install_signal_handlers = 0;
    char home[4096];
    if (getenv("PYTHONHOME") == NULL && read_text(resources, "bridge_home.txt", home, sizeof home) == 0 && home[0])
        PyConfig_SetBytesString(&config, &config.home, home);
    PyStatus status = Py_InitializeFromConfig(&config);
    PyConfig_Clear(&config);
    if (PyStatus_Exception(status)) return;   /* fmi2Instantiate reports that Python is missing */
    /* never finalized: numpy and numba do not support a restarted interpreter */
    char paths[8192];
    if (read_text(resources, "bridge_paths.txt", paths, sizeof paths) == 0) {
        PyObject *sys_path = PySys_GetObject("path");
        for (char *line = strtok(paths, "\n"); line && sys_path; line = strtok(NULL, "\n")) {
            PyObject *p = PyUnicode_DecodeFSDefault(line);
            if (p) { PyList_Append(sys_path, p); Py_DECREF(p); }
        }
    }
    PyEval_SaveThread();   /* every entry point takes the GIL with PyGILState_Ensure */
}

/* Free what fmi2Instantiate allocated besides the slave (after a logged failure, or at the end). */
static fmi2Component discard(Instance *in) {
    free(in->resources);
    free(in->name);
    free(in);
    return NULL;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)fmuGUID;
    Instance *in = calloc(1, sizeof *in);
    if (!in) return NULL;
    if (functions) in->cb = *functions;
    in->name = copy_string(instanceName ? instanceName : "");
    in->log_ok_messages = loggingOn ? 1 : 0;
    if (fmuType != fmi2CoSimulation) {
        emitf(in, fmi2Error, "fmi2Instantiate: this FMU supports co-simulation only");
        return discard(in);
    }
    in->resources = fmuResourceLocation ? uri_to_path(fmuResourceLocation) : NULL;
    if (!in->resources) {
        emitf(in, fmi2Error, "fmi2Instantiate: fmuResourceLocation %s is not a file URI",
              fmuResourceLocation ? fmuResourceLocation : "(null)");
        return discard(in);
    }
    /* built against one Python's headers: another one in the host would crash on the first
     * object touched, so refuse it with a message instead */
    char built_for[16];
    snprintf(built_for, sizeof built_for, "%d.%d.", PY_MAJOR_VERSION, PY_MINOR_VERSION);
    if (Py_IsInitialized() && strncmp(Py_GetVersion(), built_for, strlen(built_for)) != 0) {
        emitf(in, fmi2Error, "fmi2Instantiate: this FMU was built for Python %s and the host runs Python %.20s; "
              "rebuild it with fmu-gearbox build under the host's Python", PY_VERSION, Py_GetVersion());
        return discard(in);
    }
    if (!Py_IsInitialized()) start_python(in->resources);
    if (!Py_IsInitialized()) {
        emitf(in, fmi2Error, "fmi2Instantiate: could not start Python (set PYTHONHOME to a Python %s installation)",
              PY_VERSION);
        return discard(in);
    }
    PyGILState_STATE gil = PyGILState_Ensure();
    int rc = create_slave(in, visible);
    if (rc) release_slave(in);
    PyGILState_Release(gil);
    if (rc) return discard(in);
    in->mode = MODE_INSTANTIATED;
    return in;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *in = (Instance *)c;
    if (in == NULL) return;
    if (in->slave) {
        PyGILState_STATE gil = PyGILState_Ensure();
        release_slave(in);
        PyGILState_Release(gil);
    }
    discard(in);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    ENTER(c, "fmi2SetupExperiment");
    PyObject *start = PyFloat_FromDouble(startTime);
    PyObject *stop = stopTimeDefined ? PyFloat_FromDouble(stopTime) : (Py_INCREF(Py_None), Py_None);
    PyObject *tol = toleranceDefined ? PyFloat_FromDouble(tolerance) : (Py_INCREF(Py_None), Py_None);
    PyObject *args = (start && stop && tol) ? PyTuple_Pack(3, start, stop, tol) : NULL;
    Py_XDECREF(start);
    Py_XDECREF(stop);
    Py_XDECREF(tol);
    fmi2Status s = args ? call(in, "fmi2SetupExperiment", "setup_experiment", args, NULL) : python_failure(in, "fmi2SetupExperiment");
    Py_XDECREF(args);
    LEAVE(s);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    ENTER(c, "fmi2EnterInitializationMode");
    fmi2Status s = call(in, "fmi2EnterInitializationMode", "enter_initialization_mode", NULL, NULL);
    in->stale = 1;
    if (s == fmi2OK) in->mode = MODE_INITIALIZATION;
    LEAVE(s);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    ENTER(c, "fmi2ExitInitializationMode");
    fmi2Status s = call(in, "fmi2ExitInitializationMode", "exit_initialization_mode", NULL, NULL);
    in->stale = 1;
    in->mode = (s == fmi2OK) ? MODE_STEP : MODE_FAILED;
    LEAVE(s);
}

fmi2Status fmi2Terminate(fmi2Component c) {
    ENTER(c, "fmi2Terminate");
    fmi2Status s = call(in, "fmi2Terminate", "terminate", NULL, NULL);
    in->mode = MODE_TERMINATED;
    LEAVE(s);
}

fmi2Status fmi2Reset(fmi2Component c) {
    ENTER(c, "fmi2Reset");
    release_slave(in);
    int rc = create_slave(in, 0);
    if (rc) release_slave(in);
    in->mode = MODE_INSTANTIATED;
    LEAVE(rc ? fmi2Error : fmi2OK);
}

/* -- values ------------------------------------------------------------------------------------ */
static fmi2Status bad_reference(Instance *in, const char *fn, fmi2ValueReference vr, const char *why) {
    emitf(in, fmi2Error, "%s: value reference %u %s", fn, (unsigned)vr, why);
    return fmi2Error;
}

/* Before a getter reads an output: refresh the outputs once if anything changed them. */
static int refresh_for_read(Instance *in, const unsigned char *kind, size_t n, const fmi2ValueReference vr[], size_t nvr) {
    if (!in->stale) return 0;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] < n && kind[vr[i]] == KIND_OUTPUT) {
            PyGILState_STATE gil = PyGILState_Ensure();
            int rc = refresh(in);
            PyGILState_Release(gil);
            return rc;
        }
    }
    return 0;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Instance *in = (Instance *)c;
    if (in == NULL || in->slave == NULL) return fmi2Error;
    if (refresh_for_read(in, in->real_kind, in->n_real, vr, nvr)) return fmi2Error;
    const double *R = (const double *)in->reals.buf;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] >= in->n_real || in->real_kind[vr[i]] == KIND_NONE)
            return bad_reference(in, "fmi2GetReal", vr[i], "is not a Real variable of this FMU");
        value[i] = R[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Instance *in = (Instance *)c;
    if (in == NULL || in->slave == NULL) return fmi2Error;
    double *R = (double *)in->reals.buf;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] >= in->n_real || in->real_kind[vr[i]] != KIND_SETTABLE)
            return bad_reference(in, "fmi2SetReal", vr[i], "is not a settable Real variable of this FMU");
    }
    for (size_t i = 0; i < nvr; i++) R[vr[i]] = value[i];   /* non-finite inputs are refused by the next doStep */
    if (nvr) in->stale = 1;
    return fmi2OK;
}

/* Integer and Boolean values: both C ints in arrays of their own. */
static fmi2Status get_ints(Instance *in, const char *fn, const char *type, const Py_buffer *buf, const unsigned char *kind,
                           size_t n, const fmi2ValueReference vr[], size_t nvr, int value[]) {
    if (refresh_for_read(in, kind, n, vr, nvr)) return fmi2Error;
    const int *I = (const int *)buf->buf;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] >= n || kind[vr[i]] == KIND_NONE) {
            emitf(in, fmi2Error, "%s: value reference %u is not an %s variable of this FMU", fn, (unsigned)vr[i], type);
            return fmi2Error;
        }
        value[i] = I[vr[i]];
    }
    return fmi2OK;
}

static fmi2Status set_ints(Instance *in, const char *fn, const char *type, const Py_buffer *buf, const unsigned char *kind,
                           size_t n, const fmi2ValueReference vr[], size_t nvr, const int value[], int booleans) {
    int *I = (int *)buf->buf;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] >= n || kind[vr[i]] != KIND_SETTABLE) {
            emitf(in, fmi2Error, "%s: value reference %u is not a settable %s variable of this FMU", fn, (unsigned)vr[i], type);
            return fmi2Error;
        }
    }
    for (size_t i = 0; i < nvr; i++) I[vr[i]] = booleans ? (value[i] != fmi2False) : value[i];
    if (nvr) in->stale = 1;
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    Instance *in = (Instance *)c;
    if (in == NULL || in->slave == NULL) return fmi2Error;
    return get_ints(in, "fmi2GetInteger", "Integer", &in->integers, in->integer_kind, in->n_integer, vr, nvr, value);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    Instance *in = (Instance *)c;
    if (in == NULL || in->slave == NULL) return fmi2Error;
    return set_ints(in, "fmi2SetInteger", "Integer", &in->integers, in->integer_kind, in->n_integer, vr, nvr, value, 0);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    Instance *in = (Instance *)c;
    if (in == NULL || in->slave == NULL) return fmi2Error;
    return get_ints(in, "fmi2GetBoolean", "Boolean", &in->booleans, in->boolean_kind, in->n_boolean, vr, nvr, value);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    Instance *in = (Instance *)c;
    if (in == NULL || in->slave == NULL) return fmi2Error;
    return set_ints(in, "fmi2SetBoolean", "Boolean", &in->booleans, in->boolean_kind, in->n_boolean, vr, nvr, value, 1);
}

/* Strings are parameters here: through the slave's pythonfmu-style methods. */
static PyObject *reference_list(const fmi2ValueReference vr[], size_t nvr) {
    PyObject *l = PyList_New((Py_ssize_t)nvr);
    for (size_t i = 0; l && i < nvr; i++) PyList_SET_ITEM(l, (Py_ssize_t)i, PyLong_FromUnsignedLong(vr[i]));
    return l;
}

static fmi2Status get_values(Instance *in, const char *fn, const char *method, const fmi2ValueReference vr[],
                             size_t nvr, PyObject **out) {
    PyObject *refs = reference_list(vr, nvr);
    PyObject *args = refs ? PyTuple_Pack(1, refs) : NULL;
    Py_XDECREF(refs);
    if (!args) return python_failure(in, fn);
    fmi2Status s = call(in, fn, method, args, out);
    Py_DECREF(args);
    if (s == fmi2OK && (!PyList_Check(*out) || (size_t)PyList_GET_SIZE(*out) != nvr)) {
        Py_DECREF(*out);
        emitf(in, fmi2Error, "%s: the slave returned a wrong number of values", fn);
        return fmi2Error;
    }
    return s;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    ENTER(c, "fmi2GetString");
    PyObject *out = NULL;
    fmi2Status s = get_values(in, "fmi2GetString", "get_string", vr, nvr, &out);
    if (s != fmi2OK) LEAVE(s);
    for (size_t i = 0; i < nvr; i++) {
        value[i] = PyUnicode_Check(PyList_GET_ITEM(out, i)) ? PyUnicode_AsUTF8(PyList_GET_ITEM(out, i)) : NULL;
        if (value[i] == NULL) {
            if (PyErr_Occurred()) PyErr_Clear();
            Py_DECREF(out);
            emitf(in, fmi2Error, "fmi2GetString: value reference %u is not a String", (unsigned)vr[i]);
            LEAVE(fmi2Error);
        }
    }
    Py_XSETREF(in->strings, out);   /* the UTF-8 buffers live as long as the list */
    LEAVE(fmi2OK);
}

static fmi2Status set_values(Instance *in, const char *fn, const char *method, const fmi2ValueReference vr[],
                             size_t nvr, PyObject *values) {
    PyObject *refs = reference_list(vr, nvr);
    PyObject *args = (refs && values) ? PyTuple_Pack(2, refs, values) : NULL;
    Py_XDECREF(refs);
    Py_XDECREF(values);
    if (!args) return python_failure(in, fn);
    fmi2Status s = call(in, fn, method, args, NULL);
    Py_DECREF(args);
    in->stale = 1;
    return s;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    ENTER(c, "fmi2SetString");
    PyObject *l = PyList_New((Py_ssize_t)nvr);
    for (size_t i = 0; l && i < nvr; i++) {
        PyObject *s = PyUnicode_FromString(value[i] ? value[i] : "");
        if (!s) { Py_CLEAR(l); break; }
        PyList_SET_ITEM(l, (Py_ssize_t)i, s);
    }
    LEAVE(set_values(in, "fmi2SetString", "set_string", vr, nvr, l));
}

/* -- stepping ---------------------------------------------------------------------------------- */
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    (void)noSetFMUStatePriorToCurrentPoint;
    ENTER(c, "fmi2DoStep");
    if (in->mode != MODE_STEP) {
        emitf(in, fmi2Error, "fmi2DoStep: %s", in->mode == MODE_FAILED ? "initialization failed; the instance cannot step"
                                                : "called outside step mode (after fmi2ExitInitializationMode, before fmi2Terminate)");
        LEAVE(fmi2Error);
    }
    PyObject *args = Py_BuildValue("(dd)", currentCommunicationPoint, communicationStepSize);
    fmi2Status s = args ? call(in, "fmi2DoStep", "do_step", args, NULL) : python_failure(in, "fmi2DoStep");
    Py_XDECREF(args);
    in->stale = 1;
    LEAVE(s);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    Instance *in = (Instance *)c;
    if (in) emitf(in, fmi2Error, "fmi2CancelStep: steps are never pending in this FMU");
    return fmi2Error;
}

static fmi2Status no_status(fmi2Component c, const char *fn) {
    Instance *in = (Instance *)c;
    if (in) emitf(in, fmi2Discard, "%s: this FMU finishes every step at once; no asynchronous status", fn);
    return fmi2Discard;
}
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) { (void)s; (void)value; return no_status(c, "fmi2GetStatus"); }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) { (void)s; (void)value; return no_status(c, "fmi2GetRealStatus"); }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) { (void)s; (void)value; return no_status(c, "fmi2GetIntegerStatus"); }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) { (void)s; (void)value; return no_status(c, "fmi2GetBooleanStatus"); }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) { (void)s; (void)value; return no_status(c, "fmi2GetStringStatus"); }

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    Instance *in = (Instance *)c;
    (void)vr; (void)nvr; (void)order; (void)value;
    if (in) emitf(in, fmi2Error, "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs is false)");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    Instance *in = (Instance *)c;
    (void)vr; (void)nvr; (void)order; (void)value;
    if (in) emitf(in, fmi2Error, "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder is 0)");
    return fmi2Error;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) {
    Instance *in = (Instance *)c;
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    if (in) emitf(in, fmi2Error, "fmi2GetDirectionalDerivative: not supported");
    return fmi2Error;
}

/* -- state ------------------------------------------------------------------------------------- */
/* Put ``state`` (a new reference, taken over) into *FMUstate, allocating it if the host gave none. */
static fmi2Status store_state(fmi2FMUstate *FMUstate, PyObject *state) {
    SavedState *saved = (SavedState *)*FMUstate;
    if (saved == NULL) {
        saved = calloc(1, sizeof *saved);
        if (!saved) { Py_DECREF(state); return fmi2Error; }
        *FMUstate = saved;
    }
    Py_XSETREF(saved->state, state);
    return fmi2OK;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    ENTER(c, "fmi2GetFMUstate");
    PyObject *state = NULL;
    fmi2Status s = call(in, "fmi2GetFMUstate", "_get_fmu_state", NULL, &state);
    if (s != fmi2OK) LEAVE(s);
    LEAVE(store_state(FMUstate, state));
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    ENTER(c, "fmi2SetFMUstate");
    SavedState *saved = (SavedState *)FMUstate;
    if (saved == NULL || saved->state == NULL) {
        emitf(in, fmi2Error, "fmi2SetFMUstate: no state given");
        LEAVE(fmi2Error);
    }
    PyObject *args = PyTuple_Pack(1, saved->state);
    fmi2Status s = args ? call(in, "fmi2SetFMUstate", "_set_fmu_state", args, NULL) : python_failure(in, "fmi2SetFMUstate");
    Py_XDECREF(args);
    in->stale = 1;
    LEAVE(s);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *in = (Instance *)c;
    if (in == NULL || FMUstate == NULL) return fmi2Error;
    SavedState *saved = (SavedState *)*FMUstate;
    if (saved) {
        PyGILState_STATE gil = PyGILState_Ensure();
        Py_CLEAR(saved->state);
        PyGILState_Release(gil);
        free(saved);
    }
    *FMUstate = NULL;
    return fmi2OK;
}

static PyObject *state_bytes(Instance *in, SavedState *saved, const char *fn) {
    if (saved == NULL || saved->state == NULL) { emitf(in, fmi2Error, "%s: no state given", fn); return NULL; }
    PyObject *args = PyTuple_Pack(1, saved->state), *data = NULL;
    if (!args || call(in, fn, "_fmu_state_to_bytes", args, &data) != fmi2OK) data = NULL;
    Py_XDECREF(args);
    if (data && !PyBytes_Check(data)) {
        Py_CLEAR(data);
        emitf(in, fmi2Error, "%s: the slave's serialized state is not bytes", fn);
    }
    return data;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    ENTER(c, "fmi2SerializedFMUstateSize");
    PyObject *data = state_bytes(in, (SavedState *)FMUstate, "fmi2SerializedFMUstateSize");
    if (!data) LEAVE(fmi2Error);
    *size = (size_t)PyBytes_GET_SIZE(data);
    Py_DECREF(data);
    LEAVE(fmi2OK);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    ENTER(c, "fmi2SerializeFMUstate");
    PyObject *data = state_bytes(in, (SavedState *)FMUstate, "fmi2SerializeFMUstate");
    if (!data) LEAVE(fmi2Error);
    size_t n = (size_t)PyBytes_GET_SIZE(data);
    if (n > size) {
        Py_DECREF(data);
        emitf(in, fmi2Error, "fmi2SerializeFMUstate: buffer of %zu bytes, the state needs %zu", size, n);
        LEAVE(fmi2Error);
    }
    memcpy(serializedState, PyBytes_AS_STRING(data), n);
    Py_DECREF(data);
    LEAVE(fmi2OK);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size, fmi2FMUstate *FMUstate) {
    ENTER(c, "fmi2DeSerializeFMUstate");
    PyObject *data = PyBytes_FromStringAndSize(serializedState, (Py_ssize_t)size);
    PyObject *args = data ? PyTuple_Pack(1, data) : NULL, *state = NULL;
    Py_XDECREF(data);
    fmi2Status s = args ? call(in, "fmi2DeSerializeFMUstate", "_fmu_state_from_bytes", args, &state)
                        : python_failure(in, "fmi2DeSerializeFMUstate");
    Py_XDECREF(args);
    if (s != fmi2OK) LEAVE(s);
    LEAVE(store_state(FMUstate, state));
}
