/* FMI 3.0 Co-Simulation API of tendon-cosim's Python-FMU runtime (see python_embed.h).
 *
 * Each instance owns one Python slave object (pythonfmu3-style). fmi3EnterInitializationMode
 * passes the start time to the slave (setup_experiment) before entering initialization. A Python
 * exception in any call is logged and returned as fmi3Error (the instance may be reset or freed);
 * a step result's own status (pythonfmu3's Fmi3StepResult) is passed through. fmi3Fatal is never
 * returned. Float64, Int32, Int64, UInt64, Boolean and String variables are supported (what
 * pythonfmu3 slaves offer); Model Exchange, Scheduled Execution, clocks and binaries are not.
 */
#include "fmi3Functions.h"
#include "python_embed.h"

typedef struct {
  Slave s;
  fmi3InstanceEnvironment env;
  fmi3LogMessageCallback log;
  double time; /* end of the last successful step, s */
} Instance;

typedef struct {
  PyObject* obj;
} StateBox;

static void log_fmi3(void* owner, int status, const char* category, const char* message) {
  Instance* c = (Instance*)owner;
  if (c->log) c->log(c->env, (fmi3Status)status, category, message);
}

static fmi3Status unsupported(fmi3Instance instance, const char* what) {
  char line[200];
  snprintf(line, sizeof line, "%s is not supported by this FMU", what);
  if (instance) log_fmi3(instance, fmi3Error, "logStatusError", line);
  return fmi3Error;
}

const char* fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate) {
  Instance* c;
  int status;
  (void)earlyReturnAllowed; (void)requiredIntermediateVariables;
  (void)nRequiredIntermediateVariables; (void)intermediateUpdate;
  if (eventModeUsed || !instantiationToken || strcmp(instantiationToken, MODEL_GUID) != 0) {
    if (logMessage)
      logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                 eventModeUsed ? "this FMU has no event mode"
                               : "the instantiation token does not match this FMU (" MODEL_GUID
                                 ")");
    return NULL;
  }
  c = (Instance*)calloc(1, sizeof(Instance));
  if (!c) return NULL;
  c->env = instanceEnvironment;
  c->log = logMessage;
  c->s.name = py_strdup(instanceName);
  c->s.resources = py_resource_path(resourcePath);
  c->s.fmi = 3;
  c->s.visible = visible ? 1 : 0;
  c->s.logging_on = loggingOn ? 1 : 0;
  c->s.log = log_fmi3;
  c->s.owner = c;
  {
    PY_ENTER(ok);
    if (!ok) {
      log_fmi3(c, fmi3Error, "logStatusError", py_problem);
      free(c->s.name);
      free(c->s.resources);
      free(c);
      return NULL;
    }
    status = slave_create(&c->s);
    PY_LEAVE(&c->s);
  }
  if (status != ST_OK) {
    fmi3FreeInstance(c);
    return NULL;
  }
  return c;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName,
                                          fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
  (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible;
  (void)loggingOn;
  if (logMessage)
    logMessage(instanceEnvironment, fmi3Error, "logStatusError", "Co-Simulation only");
  return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption) {
  (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible;
  (void)loggingOn; (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
  if (logMessage)
    logMessage(instanceEnvironment, fmi3Error, "logStatusError", "Co-Simulation only");
  return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) {
  Instance* c = (Instance*)instance;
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

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t n,
                               const fmi3String categories[]) {
  (void)n; (void)categories;
  ((Instance*)instance)->s.logging_on = loggingOn ? 1 : 0;
  return fmi3OK;
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
  Instance* c = (Instance*)instance;
  int status;
  PY_ENTER(ok);
  (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
  if (!ok) return fmi3Error;
  c->time = startTime;
  status = slave_call(&c->s, "setup_experiment", py_tuple(1, py.FloatFromDouble(startTime)));
  if (status == ST_OK) status = slave_call(&c->s, "enter_initialization_mode", NULL);
  PY_LEAVE(&c->s);
  return (fmi3Status)status;
}

static fmi3Status call0(fmi3Instance instance, const char* method) {
  Instance* c = (Instance*)instance;
  int status;
  PY_ENTER(ok);
  if (!ok) return fmi3Error;
  status = slave_call(&c->s, method, NULL);
  PY_LEAVE(&c->s);
  return (fmi3Status)status;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance i) {
  return call0(i, "exit_initialization_mode");
}

fmi3Status fmi3Terminate(fmi3Instance i) { return call0(i, "terminate"); }

fmi3Status fmi3Reset(fmi3Instance instance) {
  Instance* c = (Instance*)instance;
  int status;
  PY_ENTER(ok);
  if (!ok) return fmi3Error;
  status = slave_create(&c->s);
  c->time = 0.0;
  PY_LEAVE(&c->s);
  return (fmi3Status)status;
}

fmi3Status fmi3EnterEventMode(fmi3Instance i) { return unsupported(i, "fmi3EnterEventMode"); }

/* -- values ------------------------------------------------------------------------------- */
#define GETTER(NAME, CTYPE, METHOD, KIND)                                                   \
  fmi3Status NAME(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,        \
                  CTYPE values[], size_t nValues) {                                         \
    Instance* c = (Instance*)instance;                                                      \
    int status;                                                                             \
    PY_ENTER(ok);                                                                           \
    if (!ok) return fmi3Error;                                                              \
    status = nValues == nvr ? slave_get(&c->s, METHOD, vr, nvr, values, KIND) : ST_ERROR;   \
    PY_LEAVE(&c->s);                                                                        \
    return (fmi3Status)status;                                                              \
  }

#define SETTER(NAME, CTYPE, METHOD, KIND)                                                   \
  fmi3Status NAME(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,        \
                  const CTYPE values[], size_t nValues) {                                   \
    Instance* c = (Instance*)instance;                                                      \
    int status;                                                                             \
    PY_ENTER(ok);                                                                           \
    if (!ok) return fmi3Error;                                                              \
    status = nValues == nvr ? slave_set(&c->s, METHOD, vr, nvr, values, KIND) : ST_ERROR;   \
    PY_LEAVE(&c->s);                                                                        \
    return (fmi3Status)status;                                                              \
  }

/* Types no pythonfmu3 slave has: only an empty request succeeds. */
#define NO_GETTER(NAME, CTYPE)                                                              \
  fmi3Status NAME(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,        \
                  CTYPE values[], size_t nValues) {                                         \
    (void)vr; (void)values; (void)nValues;                                                  \
    return nvr == 0 ? fmi3OK : unsupported(instance, #NAME);                                \
  }

#define NO_SETTER(NAME, CTYPE)                                                              \
  fmi3Status NAME(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,        \
                  const CTYPE values[], size_t nValues) {                                   \
    (void)vr; (void)values; (void)nValues;                                                  \
    return nvr == 0 ? fmi3OK : unsupported(instance, #NAME);                                \
  }

GETTER(fmi3GetFloat64, fmi3Float64, "get_float64", V_FLOAT64)
GETTER(fmi3GetInt32, fmi3Int32, "get_int32", V_INT32)
GETTER(fmi3GetInt64, fmi3Int64, "get_int64", V_INT64)
GETTER(fmi3GetUInt64, fmi3UInt64, "get_uint64", V_UINT64)
GETTER(fmi3GetBoolean, fmi3Boolean, "get_boolean", V_BOOL_CHAR)
GETTER(fmi3GetString, fmi3String, "get_string", V_STRING)
SETTER(fmi3SetFloat64, fmi3Float64, "set_float64", V_FLOAT64)
SETTER(fmi3SetInt32, fmi3Int32, "set_int32", V_INT32)
SETTER(fmi3SetInt64, fmi3Int64, "set_int64", V_INT64)
SETTER(fmi3SetUInt64, fmi3UInt64, "set_uint64", V_UINT64)
SETTER(fmi3SetBoolean, fmi3Boolean, "set_boolean", V_BOOL_CHAR)
SETTER(fmi3SetString, fmi3String, "set_string", V_STRING)
NO_GETTER(fmi3GetFloat32, fmi3Float32)
NO_GETTER(fmi3GetInt8, fmi3Int8)
NO_GETTER(fmi3GetUInt8, fmi3UInt8)
NO_GETTER(fmi3GetInt16, fmi3Int16)
NO_GETTER(fmi3GetUInt16, fmi3UInt16)
NO_GETTER(fmi3GetUInt32, fmi3UInt32)
NO_SETTER(fmi3SetFloat32, fmi3Float32)
NO_SETTER(fmi3SetInt8, fmi3Int8)
NO_SETTER(fmi3SetUInt8, fmi3UInt8)
NO_SETTER(fmi3SetInt16, fmi3Int16)
NO_SETTER(fmi3SetUInt16, fmi3UInt16)
NO_SETTER(fmi3SetUInt32, fmi3UInt32)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues) {
  (void)vr; (void)valueSizes; (void)values; (void)nValues;
  return nvr == 0 ? fmi3OK : unsupported(instance, "fmi3GetBinary");
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
  (void)vr; (void)valueSizes; (void)values; (void)nValues;
  return nvr == 0 ? fmi3OK : unsupported(instance, "fmi3SetBinary");
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Clock values[]) {
  (void)vr; (void)values;
  return nvr == 0 ? fmi3OK : unsupported(instance, "fmi3GetClock");
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Clock values[]) {
  (void)vr; (void)values;
  return nvr == 0 ? fmi3OK : unsupported(instance, "fmi3SetClock");
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference vr,
                                               size_t* n) {
  (void)vr; (void)n;
  return unsupported(instance, "fmi3GetNumberOfVariableDependencies");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
  (void)dependent; (void)elementIndicesOfDependent; (void)independents;
  (void)elementIndicesOfIndependents; (void)dependencyKinds; (void)nDependencies;
  return unsupported(instance, "fmi3GetVariableDependencies");
}

/* -- FMU state ---------------------------------------------------------------------------- */
fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState* state) {
  Instance* c = (Instance*)instance;
  StateBox* box = (StateBox*)*state;
  PyObject* obj;
  PY_ENTER(ok);
  if (!ok) return fmi3Error;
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
  return obj ? fmi3OK : fmi3Error;
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState state) {
  Instance* c = (Instance*)instance;
  int status = ST_ERROR;
  PY_ENTER(ok);
  if (!ok) return fmi3Error;
  if (state) status = slave_set_state(&c->s, ((StateBox*)state)->obj);
  PY_LEAVE(&c->s);
  return (fmi3Status)status;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState* state) {
  StateBox* box = state ? (StateBox*)*state : NULL;
  (void)instance;
  if (!box) return fmi3OK;
  if (py_loaded && py.IsInitialized()) {
    PyGILState_STATE gil = py.GILEnsure();
    py_drop(box->obj);
    py.GILRelease(gil);
  }
  free(box);
  *state = NULL;
  return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance i, fmi3FMUState state, size_t* size) {
  (void)state; (void)size;
  return unsupported(i, "fmi3SerializedFMUStateSize");
}

fmi3Status fmi3SerializeFMUState(fmi3Instance i, fmi3FMUState state, fmi3Byte out[],
                                 size_t size) {
  (void)state; (void)out; (void)size;
  return unsupported(i, "fmi3SerializeFMUState");
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance i, const fmi3Byte in[], size_t size,
                                   fmi3FMUState* state) {
  (void)in; (void)size; (void)state;
  return unsupported(i, "fmi3DeserializeFMUState");
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance i, const fmi3ValueReference unknowns[],
                                        size_t nUnknowns, const fmi3ValueReference knowns[],
                                        size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                        fmi3Float64 sensitivity[], size_t nSensitivity) {
  (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed;
  (void)sensitivity; (void)nSensitivity;
  return unsupported(i, "fmi3GetDirectionalDerivative");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance i, const fmi3ValueReference unknowns[],
                                    size_t nUnknowns, const fmi3ValueReference knowns[],
                                    size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                    fmi3Float64 sensitivity[], size_t nSensitivity) {
  (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed;
  (void)sensitivity; (void)nSensitivity;
  return unsupported(i, "fmi3GetAdjointDerivative");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance i) {
  return unsupported(i, "fmi3EnterConfigurationMode");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance i) {
  return unsupported(i, "fmi3ExitConfigurationMode");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance i, const fmi3ValueReference vr[], size_t n,
                                  fmi3Float64 intervals[], fmi3IntervalQualifier q[]) {
  (void)vr; (void)n; (void)intervals; (void)q;
  return unsupported(i, "fmi3GetIntervalDecimal");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance i, const fmi3ValueReference vr[], size_t n,
                                   fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier q[]) {
  (void)vr; (void)n; (void)counters; (void)resolutions; (void)q;
  return unsupported(i, "fmi3GetIntervalFraction");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance i, const fmi3ValueReference vr[], size_t n,
                               fmi3Float64 shifts[]) {
  (void)vr; (void)n; (void)shifts;
  return unsupported(i, "fmi3GetShiftDecimal");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance i, const fmi3ValueReference vr[], size_t n,
                                fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
  (void)vr; (void)n; (void)counters; (void)resolutions;
  return unsupported(i, "fmi3GetShiftFraction");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance i, const fmi3ValueReference vr[], size_t n,
                                  const fmi3Float64 intervals[]) {
  (void)vr; (void)n; (void)intervals;
  return unsupported(i, "fmi3SetIntervalDecimal");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance i, const fmi3ValueReference vr[], size_t n,
                                   const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
  (void)vr; (void)n; (void)counters; (void)resolutions;
  return unsupported(i, "fmi3SetIntervalFraction");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance i, const fmi3ValueReference vr[], size_t n,
                               const fmi3Float64 shifts[]) {
  (void)vr; (void)n; (void)shifts;
  return unsupported(i, "fmi3SetShiftDecimal");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance i, const fmi3ValueReference vr[], size_t n,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
  (void)vr; (void)n; (void)counters; (void)resolutions;
  return unsupported(i, "fmi3SetShiftFraction");
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance i) {
  return unsupported(i, "fmi3EvaluateDiscreteStates");
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance i, fmi3Boolean* discreteStatesNeedUpdate,
                                    fmi3Boolean* terminateSimulation,
                                    fmi3Boolean* nominalsOfContinuousStatesChanged,
                                    fmi3Boolean* valuesOfContinuousStatesChanged,
                                    fmi3Boolean* nextEventTimeDefined,
                                    fmi3Float64* nextEventTime) {
  (void)discreteStatesNeedUpdate; (void)terminateSimulation;
  (void)nominalsOfContinuousStatesChanged; (void)valuesOfContinuousStatesChanged;
  (void)nextEventTimeDefined; (void)nextEventTime;
  return unsupported(i, "fmi3UpdateDiscreteStates");
}

/* -- Model Exchange: not offered ------------------------------------------------------------ */
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance i) {
  return unsupported(i, "fmi3EnterContinuousTimeMode");
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance i, fmi3Boolean noSetFMUStatePrior,
                                       fmi3Boolean* enterEventMode,
                                       fmi3Boolean* terminateSimulation) {
  (void)noSetFMUStatePrior; (void)enterEventMode; (void)terminateSimulation;
  return unsupported(i, "fmi3CompletedIntegratorStep");
}

fmi3Status fmi3SetTime(fmi3Instance i, fmi3Float64 time) {
  (void)time;
  return unsupported(i, "fmi3SetTime");
}

fmi3Status fmi3SetContinuousStates(fmi3Instance i, const fmi3Float64 x[], size_t n) {
  (void)x; (void)n;
  return unsupported(i, "fmi3SetContinuousStates");
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance i, fmi3Float64 dx[], size_t n) {
  (void)dx; (void)n;
  return unsupported(i, "fmi3GetContinuousStateDerivatives");
}

fmi3Status fmi3GetEventIndicators(fmi3Instance i, fmi3Float64 z[], size_t n) {
  (void)z; (void)n;
  return unsupported(i, "fmi3GetEventIndicators");
}

fmi3Status fmi3GetContinuousStates(fmi3Instance i, fmi3Float64 x[], size_t n) {
  (void)x; (void)n;
  return unsupported(i, "fmi3GetContinuousStates");
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance i, fmi3Float64 nominals[],
                                             size_t n) {
  (void)nominals; (void)n;
  return unsupported(i, "fmi3GetNominalsOfContinuousStates");
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance i, size_t* n) {
  (void)n;
  return unsupported(i, "fmi3GetNumberOfEventIndicators");
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance i, size_t* n) {
  (void)n;
  return unsupported(i, "fmi3GetNumberOfContinuousStates");
}

/* -- Co-Simulation ------------------------------------------------------------------------ */
fmi3Status fmi3EnterStepMode(fmi3Instance i) { return unsupported(i, "fmi3EnterStepMode"); }

fmi3Status fmi3GetOutputDerivatives(fmi3Instance i, const fmi3ValueReference vr[], size_t n,
                                    const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues) {
  (void)vr; (void)n; (void)orders; (void)values; (void)nValues;
  return unsupported(i, "fmi3GetOutputDerivatives");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 t, fmi3Float64 h,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean* eventHandlingNeeded, fmi3Boolean* terminateSimulation,
                      fmi3Boolean* earlyReturn, fmi3Float64* lastSuccessfulTime) {
  Instance* c = (Instance*)instance;
  int status, terminate = 0;
  (void)noSetFMUStatePriorToCurrentPoint;
  {
    PY_ENTER(ok);
    if (!ok) return fmi3Error;
    status = slave_step(&c->s, t, h, &terminate);
    PY_LEAVE(&c->s);
  }
  if (status == fmi3OK || status == fmi3Warning) c->time = t + h;
  if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
  if (terminateSimulation) *terminateSimulation = terminate ? fmi3True : fmi3False;
  if (earlyReturn) *earlyReturn = fmi3False;
  if (lastSuccessfulTime) *lastSuccessfulTime = c->time;
  return (fmi3Status)status;
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance i, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
  (void)clockReference; (void)activationTime;
  return unsupported(i, "fmi3ActivateModelPartition");
}
