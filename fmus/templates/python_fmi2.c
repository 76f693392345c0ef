/* FMI 2.0 Co-Simulation API of tendon-cosim's Python-FMU runtime (see python_embed.h).
 *
 * Each instance owns one Python slave object. A Python exception in any call is logged (type
 * and message) and returned as fmi2Error: the instance may still be reset or freed. do_step
 * returning False is fmi2Discard. fmi2Fatal is never returned. The FMU state is a Python object
 * (the slave's _get_fmu_state) held by a malloc'ed box; it is not serializable.
 */
#include "fmi2Functions.h"
#include "python_embed.h"

typedef struct {
  Slave s;
  const fmi2CallbackFunctions* cb;
  double time; /* end of the last successful step, s */
} Instance;

typedef struct {
  PyObject* obj;
} StateBox;

/* The FMI 2 logger takes a printf format: the message goes as one, its % doubled (importers such
 * as FMPy print the format without applying arguments). */
static void log_fmi2(void* owner, int status, const char* category, const char* message) {
  Instance* c = (Instance*)owner;
  char format[2048];
  size_t n = 0;
  const char* m = message ? message : "";
  if (!c->cb || !c->cb->logger) return;
  for (; *m && n + 2 < sizeof format; ++m) {
    if (*m == '%') format[n++] = '%';
    format[n++] = *m;
  }
  format[n] = 0;
  c->cb->logger(c->cb->componentEnvironment, c->s.name, (fmi2Status)status, category, format);
}

static fmi2Status unsupported(fmi2Component comp, const char* what) {
  Instance* c = (Instance*)comp;
  char line[200];
  snprintf(line, sizeof line, "%s is not supported by this FMU", what);
  if (c) log_fmi2(c, fmi2Error, "logStatusError", line);
  return fmi2Error;
}

const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char* fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions* functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
  Instance* c;
  int status;
  const char* name = instanceName ? instanceName : "";
  if (fmuType != fmi2CoSimulation || !fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
    if (functions && functions->logger)
      functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                        fmuType != fmi2CoSimulation
                            ? "this FMU offers Co-Simulation only"
                            : "the GUID does not match this FMU (" MODEL_GUID ")");
    return NULL;
  }
  c = (Instance*)calloc(1, sizeof(Instance));
  if (!c) return NULL;
  c->cb = functions;
  c->s.name = py_strdup(name);
  c->s.resources = py_resource_path(fmuResourceLocation);
  c->s.fmi = 2;
  c->s.visible = visible ? 1 : 0;
  c->s.logging_on = loggingOn ? 1 : 0;
  c->s.log = log_fmi2;
  c->s.owner = c;
  {
    PY_ENTER(ok);
    if (!ok) {
      log_fmi2(c, fmi2Error, "logStatusError", py_problem);
      free(c->s.name);
      free(c->s.resources);
      free(c);
      return NULL;
    }
    status = slave_create(&c->s);
    PY_LEAVE(&c->s);
  }
  if (status != ST_OK) {
    fmi2FreeInstance(c);
    return NULL;
  }
  return c;
}

void fmi2FreeInstance(fmi2Component comp) {
  Instance* c = (Instance*)comp;
  if (!c) return;
  if (py_loaded && py.IsInitialized()) { /* a finalizing host keeps the objects: never touched */
    PyGILState_STATE gil = py.GILEnsure();
    slave_release(&c->s);
    py.GILRelease(gil);
  }
  slave_free_strings(&c->s);
  free(c->s.name);
  free(c->s.resources);
  free(c);
}

fmi2Status fmi2SetDebugLogging(fmi2Component comp, fmi2Boolean on, size_t n,
                               const fmi2String categories[]) {
  (void)n; (void)categories;
  ((Instance*)comp)->s.logging_on = on ? 1 : 0;
  return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component comp, fmi2Boolean toleranceDefined,
                               fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
  Instance* c = (Instance*)comp;
  int status;
  PY_ENTER(ok);
  if (!ok) return fmi2Error;
  c->time = startTime;
  status = slave_call(&c->s, "setup_experiment",
                      py_tuple(3, py.FloatFromDouble(startTime),
                               stopTimeDefined ? py.FloatFromDouble(stopTime)
                                               : (py_incref(py.None), py.None),
                               toleranceDefined ? py.FloatFromDouble(tolerance)
                                                : (py_incref(py.None), py.None)));
  PY_LEAVE(&c->s);
  return (fmi2Status)status;
}

static fmi2Status call0(fmi2Component comp, const char* method) {
  Instance* c = (Instance*)comp;
  int status;
  PY_ENTER(ok);
  if (!ok) return fmi2Error;
  status = slave_call(&c->s, method, NULL);
  PY_LEAVE(&c->s);
  return (fmi2Status)status;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  return call0(c, "enter_initialization_mode");
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  return call0(c, "exit_initialization_mode");
}

fmi2Status fmi2Terminate(fmi2Component c) { return call0(c, "terminate"); }

fmi2Status fmi2Reset(fmi2Component comp) {
  Instance* c = (Instance*)comp;
  int status;
  PY_ENTER(ok);
  if (!ok) return fmi2Error;
  status = slave_create(&c->s);
  c->time = 0.0;
  PY_LEAVE(&c->s);
  return (fmi2Status)status;
}

/* -- values ------------------------------------------------------------------------------- */
#define GETTER(NAME, CTYPE, METHOD, KIND)                                                   \
  fmi2Status NAME(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,           \
                  CTYPE value[]) {                                                          \
    Instance* c = (Instance*)comp;                                                          \
    int status;                                                                             \
    PY_ENTER(ok);                                                                           \
    if (!ok) return fmi2Error;                                                              \
    status = slave_get(&c->s, METHOD, vr, nvr, value, KIND);                                \
    PY_LEAVE(&c->s);                                                                        \
    return (fmi2Status)status;                                                              \
  }

#define SETTER(NAME, CTYPE, METHOD, KIND)                                                   \
  fmi2Status NAME(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,           \
                  const CTYPE value[]) {                                                    \
    Instance* c = (Instance*)comp;                                                          \
    int status;                                                                             \
    PY_ENTER(ok);                                                                           \
    if (!ok) return fmi2Error;                                                              \
    status = slave_set(&c->s, METHOD, vr, nvr, value, KIND);                                \
    PY_LEAVE(&c->s);                                                                        \
    return (fmi2Status)status;                                                              \
  }

GETTER(fmi2GetReal, fmi2Real, "get_real", V_FLOAT64)
GETTER(fmi2GetInteger, fmi2Integer, "get_integer", V_INT32)
GETTER(fmi2GetBoolean, fmi2Boolean, "get_boolean", V_BOOL_INT)
GETTER(fmi2GetString, fmi2String, "get_string", V_STRING)
SETTER(fmi2SetReal, fmi2Real, "set_real", V_FLOAT64)
SETTER(fmi2SetInteger, fmi2Integer, "set_integer", V_INT32)
SETTER(fmi2SetBoolean, fmi2Boolean, "set_boolean", V_BOOL_INT)
SETTER(fmi2SetString, fmi2String, "set_string", V_STRING)

/* -- FMU state ---------------------------------------------------------------------------- */
fmi2Status fmi2GetFMUstate(fmi2Component comp, fmi2FMUstate* state) {
  Instance* c = (Instance*)comp;
  StateBox* box = (StateBox*)*state;
  PyObject* obj;
  PY_ENTER(ok);
  if (!ok) return fmi2Error;
  obj = slave_get_state(&c->s);
  if (obj && !box) box = (StateBox*)calloc(1, sizeof(StateBox));
  if (obj && box) {
    py_drop(box->obj);
    box->obj = obj;
    *state = box;
  } else {
    py_drop(obj);
    obj = NULL;
  }
  PY_LEAVE(&c->s);
  return obj ? fmi2OK : fmi2Error;
}

fmi2Status fmi2SetFMUstate(fmi2Component comp, fmi2FMUstate state) {
  Instance* c = (Instance*)comp;
  int status;
  PY_ENTER(ok);
  if (!ok || !state) {
    if (ok) PY_LEAVE(&c->s);
    return fmi2Error;
  }
  status = slave_set_state(&c->s, ((StateBox*)state)->obj);
  PY_LEAVE(&c->s);
  return (fmi2Status)status;
}

fmi2Status fmi2FreeFMUstate(fmi2Component comp, fmi2FMUstate* state) {
  StateBox* box = state ? (StateBox*)*state : NULL;
  (void)comp;
  if (!box) return fmi2OK;
  if (py_loaded && py.IsInitialized()) {
    PyGILState_STATE gil = py.GILEnsure();
    py_drop(box->obj);
    py.GILRelease(gil);
  }
  free(box);
  *state = NULL;
  return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t* size) {
  (void)state; (void)size;
  return unsupported(c, "fmi2SerializedFMUstateSize");
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte out[],
                                 size_t size) {
  (void)state; (void)out; (void)size;
  return unsupported(c, "fmi2SerializeFMUstate");
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte in[], size_t size,
                                   fmi2FMUstate* state) {
  (void)in; (void)size; (void)state;
  return unsupported(c, "fmi2DeSerializeFMUstate");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[],
                                        size_t nu, const fmi2ValueReference z[], size_t nz,
                                        const fmi2Real dv[], fmi2Real dz[]) {
  (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
  return unsupported(c, "fmi2GetDirectionalDerivative");
}

/* -- stepping ----------------------------------------------------------------------------- */
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[]) {
  (void)vr; (void)nvr; (void)order; (void)value;
  return unsupported(c, "fmi2SetRealInputDerivatives");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[],
                                        fmi2Real value[]) {
  (void)vr; (void)nvr; (void)order; (void)value;
  return unsupported(c, "fmi2GetRealOutputDerivatives");
}

fmi2Status fmi2DoStep(fmi2Component comp, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
  Instance* c = (Instance*)comp;
  int status;
  (void)noSetPrior;
  {
    PY_ENTER(ok);
    if (!ok) return fmi2Error;
    status = slave_step(&c->s, t, h, NULL);
    PY_LEAVE(&c->s);
  }
  if (status == fmi2OK || status == fmi2Warning) c->time = t + h;
  return (fmi2Status)status;
}

fmi2Status fmi2CancelStep(fmi2Component c) { return unsupported(c, "fmi2CancelStep"); }

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status* v) {
  (void)c; (void)k; (void)v;
  return fmi2Discard;
}

fmi2Status fmi2GetRealStatus(fmi2Component comp, const fmi2StatusKind k, fmi2Real* v) {
  if (k != fmi2LastSuccessfulTime) return fmi2Discard;
  *v = ((Instance*)comp)->time;
  return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer* v) {
  (void)c; (void)k; (void)v;
  return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean* v) {
  (void)c; (void)k; (void)v;
  return fmi2Discard;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String* v) {
  (void)c; (void)k; (void)v;
  return fmi2Discard;
}
