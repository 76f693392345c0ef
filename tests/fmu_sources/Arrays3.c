/* A hand-written FMI 3.0 FMU (Co-Simulation and Model Exchange) for tests: array variables,
 * a Binary and a Clock variable, and a run it ends itself.
 *
 *   der(x[i]) = -k[i] x[i] + u[i],  x(0) = (1, 1, 1),  k = (1, 2, 4)   (arrays of 3, Dimension)
 *   interface = 1 when instantiated for Co-Simulation, 2 for Model Exchange
 *   CS: fmi3DoStep advances x exactly (exponential); once t + h passes t_stop it advances to
 *       t_stop only and returns terminateSimulation = earlyReturn = true, lastSuccessfulTime.
 *   ME: fmi3CompletedIntegratorStep asks to terminate once the time reaches t_stop.
 *   blob (Binary) and tick (Clock) exist to be declared; their getters answer with fixed values.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "fmi3Functions.h"

#define N 3
enum { VR_TIME, VR_K, VR_U, VR_X, VR_DER_X, VR_INTERFACE, VR_T_STOP, VR_BLOB, VR_TICK };

typedef struct {
    fmi3Float64 time, k[N], u[N], x[N], t_stop;
    fmi3Int32 interface;
} Model;

static const fmi3Byte BLOB[2] = {0x0a, 0x0b};

static void start_values(Model *m) {
    int i;
    m->time = 0.0;
    m->t_stop = 1e30;
    for (i = 0; i < N; i++) {
        m->k[i] = (double)(1 << i);
        m->u[i] = 0.0;
        m->x[i] = 1.0;
    }
}

static Model *make(int interface) {
    Model *m = (Model *)calloc(1, sizeof(Model));
    if (!m) return NULL;
    start_values(m);
    m->interface = interface;
    return m;
}

/* the Float64 storage of value reference vr, its element count in *n; NULL if none */
static fmi3Float64 *float64_of(Model *m, fmi3ValueReference vr, size_t *n, fmi3Float64 *scratch) {
    int i;
    *n = N;
    switch (vr) {
    case VR_TIME: *n = 1; return &m->time;
    case VR_K: return m->k;
    case VR_U: return m->u;
    case VR_X: return m->x;
    case VR_DER_X:
        for (i = 0; i < N; i++) scratch[i] = -m->k[i] * m->x[i] + m->u[i];
        return scratch;
    case VR_T_STOP: *n = 1; return &m->t_stop;
    default: return NULL;
    }
}

const char *fmi3GetVersion(void) { return fmi3Version; }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n,
                               const fmi3String categories[]) { return fmi3OK; }

fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token,
                                          fmi3String resources, fmi3Boolean visible,
                                          fmi3Boolean logging, fmi3InstanceEnvironment env,
                                          fmi3LogMessageCallback log) { return make(2); }
fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources,
                                         fmi3Boolean visible, fmi3Boolean logging,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturn,
                                         const fmi3ValueReference required[], size_t nRequired,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback update) {
    return make(1);
}
fmi3Instance fmi3InstantiateScheduledExecution(fmi3String name, fmi3String token,
                                               fmi3String resources, fmi3Boolean visible,
                                               fmi3Boolean logging, fmi3InstanceEnvironment env,
                                               fmi3LogMessageCallback log,
                                               fmi3ClockUpdateCallback clock,
                                               fmi3LockPreemptionCallback lock,
                                               fmi3UnlockPreemptionCallback unlock) {
    return NULL;
}
void fmi3FreeInstance(fmi3Instance c) { free(c); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolDefined, fmi3Float64 tol,
                                       fmi3Float64 start, fmi3Boolean stopDefined,
                                       fmi3Float64 stop) {
    ((Model *)c)->time = start;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3EnterEventMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance c) {
    Model *m = (Model *)c;
    int interface = m->interface;
    start_values(m);
    m->interface = interface;
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Float64 v[], size_t nv) {
    fmi3Float64 scratch[N];
    size_t i, n, at = 0;
    for (i = 0; i < nvr; i++) {
        fmi3Float64 *src = float64_of((Model *)c, vr[i], &n, scratch);
        if (!src || at + n > nv) return fmi3Error;
        memcpy(v + at, src, n * sizeof *v);
        at += n;
    }
    return at == nv ? fmi3OK : fmi3Error;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 v[], size_t nv) {
    fmi3Float64 scratch[N];
    size_t i, n, at = 0;
    for (i = 0; i < nvr; i++) {
        fmi3Float64 *dst = float64_of((Model *)c, vr[i], &n, scratch);
        if (!dst || dst == scratch || vr[i] == VR_TIME || at + n > nv) return fmi3Error;
        memcpy(dst, v + at, n * sizeof *v);
        at += n;
    }
    return at == nv ? fmi3OK : fmi3Error;
}
fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Int32 v[], size_t nv) {
    size_t i;
    if (nvr != nv) return fmi3Error;
    for (i = 0; i < nvr; i++) {
        if (vr[i] != VR_INTERFACE) return fmi3Error;
        v[i] = ((Model *)c)->interface;
    }
    return fmi3OK;
}
fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Int32 v[], size_t nv) { return nvr ? fmi3Error : fmi3OK; }
fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                         size_t sizes[], fmi3Binary v[], size_t nv) {
    size_t i;
    for (i = 0; i < nvr; i++) {
        if (vr[i] != VR_BLOB) return fmi3Error;
        sizes[i] = sizeof BLOB;
        v[i] = BLOB;
    }
    return fmi3OK;
}
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                         const size_t sizes[], const fmi3Binary v[], size_t nv) {
    return nvr ? fmi3Error : fmi3OK;
}
fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Clock v[]) {
    size_t i;
    for (i = 0; i < nvr; i++) v[i] = fmi3ClockInactive;
    return fmi3OK;
}
fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Clock v[]) { return fmi3OK; }

/* typed accessors of types this model has no variables of */
#define NO_VALUES(T)                                                                         \
    fmi3Status fmi3Get##T(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,         \
                          fmi3##T v[], size_t nv) { return nvr ? fmi3Error : fmi3OK; }     \
    fmi3Status fmi3Set##T(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,         \
                          const fmi3##T v[], size_t nv) { return nvr ? fmi3Error : fmi3OK; }
NO_VALUES(Float32)
NO_VALUES(Int8)
NO_VALUES(UInt8)
NO_VALUES(Int16)
NO_VALUES(UInt16)
NO_VALUES(UInt32)
NO_VALUES(Int64)
NO_VALUES(UInt64)
NO_VALUES(Boolean)
NO_VALUES(String)

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference vr,
                                               size_t *n) { return fmi3Error; }
fmi3Status fmi3GetVariableDependencies(fmi3Instance c, fmi3ValueReference dependent,
                                       size_t ei[], fmi3ValueReference independents[],
                                       size_t eii[], fmi3DependencyKind kinds[], size_t n) {
    return fmi3Error;
}
fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *s) { return fmi3Error; }
fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState s) { return fmi3Error; }
fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *s) { return fmi3Error; }
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState s, size_t *n) {
    return fmi3Error;
}
fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState s, fmi3Byte b[], size_t n) {
    return fmi3Error;
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte b[], size_t n,
                                   fmi3FMUState *s) { return fmi3Error; }
fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference u[], size_t nu,
                                        const fmi3ValueReference k[], size_t nk,
                                        const fmi3Float64 seed[], size_t ns,
                                        fmi3Float64 sens[], size_t nsens) { return fmi3Error; }
fmi3Status fmi3GetAdjointDerivative(fmi3Instance c, const fmi3ValueReference u[], size_t nu,
                                    const fmi3ValueReference k[], size_t nk,
                                    const fmi3Float64 seed[], size_t ns,
                                    fmi3Float64 sens[], size_t nsens) { return fmi3Error; }
fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) { return fmi3Error; }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) { return fmi3Error; }
fmi3Status fmi3GetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                                  fmi3Float64 intervals[], fmi3IntervalQualifier q[]) {
    return fmi3Error;
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                                   fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier q[]) { return fmi3Error; }
fmi3Status fmi3GetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                               fmi3Float64 shifts[]) { return fmi3Error; }
fmi3Status fmi3GetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                                fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    return fmi3Error;
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                                  const fmi3Float64 intervals[]) { return fmi3Error; }
fmi3Status fmi3SetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                                   const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) { return fmi3Error; }
fmi3Status fmi3SetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                               const fmi3Float64 shifts[]) { return fmi3Error; }
fmi3Status fmi3SetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    return fmi3Error;
}
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *needsUpdate,
                                    fmi3Boolean *terminate, fmi3Boolean *nominalsChanged,
                                    fmi3Boolean *valuesChanged, fmi3Boolean *timeDefined,
                                    fmi3Float64 *nextTime) {
    *needsUpdate = fmi3False;
    *terminate = fmi3False;
    *nominalsChanged = fmi3False;
    *valuesChanged = fmi3False;
    *timeDefined = fmi3False;
    *nextTime = 0.0;
    return fmi3OK;
}

/* -- Model Exchange -------------------------------------------------------------------------- */
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean noPrior,
                                       fmi3Boolean *enterEvent, fmi3Boolean *terminate) {
    *enterEvent = fmi3False;
    *terminate = ((Model *)c)->time >= ((Model *)c)->t_stop;
    return fmi3OK;
}
fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 t) { ((Model *)c)->time = t; return fmi3OK; }
fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t n) {
    if (n != N) return fmi3Error;
    memcpy(((Model *)c)->x, x, N * sizeof *x);
    return fmi3OK;
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 dx[], size_t n) {
    Model *m = (Model *)c;
    size_t i;
    if (n != N) return fmi3Error;
    for (i = 0; i < N; i++) dx[i] = -m->k[i] * m->x[i] + m->u[i];
    return fmi3OK;
}
fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 z[], size_t n) {
    return n ? fmi3Error : fmi3OK;
}
fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
    if (n != N) return fmi3Error;
    memcpy(x, ((Model *)c)->x, N * sizeof *x);
    return fmi3OK;
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
    size_t i;
    for (i = 0; i < n; i++) x[i] = 1.0;
    return fmi3OK;
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) { *n = 0; return fmi3OK; }
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) { *n = N; return fmi3OK; }

/* -- Co-Simulation --------------------------------------------------------------------------- */
fmi3Status fmi3EnterStepMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Int32 orders[], fmi3Float64 v[], size_t nv) {
    return fmi3Error;
}
fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noPrior,
                      fmi3Boolean *eventNeeded, fmi3Boolean *terminate, fmi3Boolean *early,
                      fmi3Float64 *lastTime) {
    Model *m = (Model *)c;
    int i;
    fmi3Boolean stop = t + h > m->t_stop + 1e-12;
    fmi3Float64 end = stop ? m->t_stop : t + h;
    for (i = 0; i < N; i++) {
        fmi3Float64 rest = m->u[i] / m->k[i];
        m->x[i] = rest + (m->x[i] - rest) * exp(-m->k[i] * (end - t));
    }
    m->time = end;
    *eventNeeded = fmi3False;
    *terminate = stop;
    *early = stop;
    *lastTime = end;
    return fmi3OK;
}
fmi3Status fmi3ActivateModelPartition(fmi3Instance c, fmi3ValueReference clock,
                                      fmi3Float64 t) { return fmi3Error; }
