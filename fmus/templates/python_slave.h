/* One FMU instance of tendon-cosim's Python-FMU runtime: a Python slave object (a pythonfmu-style
 * Fmi2Slave / Fmi3Slave subclass, built by the entry module from the FMU's resources) behind the
 * FMI calls, shared by python_fmi2.c and python_fmi3.c. Statuses are the FMI ones (OK 0 ...
 * Fatal 4, equal in FMI 2 and 3). Every function here is called with the GIL held.
 */
#ifndef TENDON_COSIM_PYTHON_SLAVE_H
#define TENDON_COSIM_PYTHON_SLAVE_H

enum { ST_OK = 0, ST_WARNING = 1, ST_DISCARD = 2, ST_ERROR = 3, ST_FATAL = 4 };
enum { V_FLOAT64, V_INT32, V_INT64, V_UINT64, V_BOOL_INT, V_BOOL_CHAR, V_STRING };

typedef void (*SlaveLog)(void* owner, int status, const char* category, const char* message);

typedef struct {
  PyObject* obj;   /* the slave object (one reference) */
  PyObject* queue; /* its log_queue list (one reference) */
  char* name;
  char* resources;
  int fmi;
  int visible;
  int logging_on;
  SlaveLog log;
  void* owner;
  char** strings; /* strings returned by the last get_string, valid until the next one */
  size_t nstrings;
} Slave;

static void slave_log(Slave* s, int status, const char* category, const char* message) {
  if (s->log && (s->logging_on || status != ST_OK)) s->log(s->owner, status, category, message);
}

/* Log the pending Python exception as an Error of ``where`` and return ST_ERROR. */
static int slave_fail(Slave* s, const char* where) {
  char why[1024], line[1200];
  py_describe_error(why, sizeof why);
  snprintf(line, sizeof line, "%s: %s", where, why);
  slave_log(s, ST_ERROR, "logStatusError", line);
  return ST_ERROR;
}

/* Forward the slave's queued log messages (pythonfmu's LogMsg) to the importer's logger. */
static void slave_flush_log(Slave* s) {
  PyObject* entries;
  Py_ssize_t n, i;
  if (!s->queue || py.SeqSize(s->queue) <= 0) {
    if (py.ErrOccurred()) py.ErrClear();
    return;
  }
  entries = py_call_entry("drain_log", py_tuple(1, (s->obj ? (py_incref(s->obj), s->obj) : NULL)));
  if (!entries) {
    slave_fail(s, "log");
    return;
  }
  n = py.SeqSize(entries);
  for (i = 0; i < n; ++i) {
    PyObject* e = py.SeqGetItem(entries, i);
    PyObject *st = e ? py.SeqGetItem(e, 0) : NULL, *cat = e ? py.SeqGetItem(e, 1) : NULL;
    PyObject* msg = e ? py.SeqGetItem(e, 2) : NULL;
    if (st && cat && msg) {
      const char *c = py.UnicodeAsUTF8(cat), *m = py.UnicodeAsUTF8(msg);
      slave_log(s, (int)py.LongAsLongLong(st), c ? c : "logAll", m ? m : "");
    }
    py_drop(st);
    py_drop(cat);
    py_drop(msg);
    py_drop(e);
  }
  py_drop(entries);
  if (py.ErrOccurred()) py.ErrClear();
}

static void slave_release(Slave* s) {
  py_drop(s->queue);
  py_drop(s->obj);
  s->queue = s->obj = NULL;
}

/* Build the slave object (again, for a reset). */
static int slave_create(Slave* s) {
  PyObject* obj;
  slave_release(s);
  obj = py_call_entry("instantiate", py_tuple(4, py.UnicodeFromString(s->resources),
                                              py.UnicodeFromString(s->name),
                                              py.BoolFromLong(s->visible),
                                              py.LongFromLongLong(s->fmi)));
  if (!obj) return slave_fail(s, "instantiate");
  s->obj = obj;
  s->queue = py.GetAttrString(obj, "log_queue");
  if (!s->queue) py.ErrClear();
  return ST_OK;
}

static void slave_free_strings(Slave* s) {
  size_t i;
  for (i = 0; i < s->nstrings; ++i) free(s->strings[i]);
  free(s->strings);
  s->strings = NULL;
  s->nstrings = 0;
}

/* obj.method(*args) with args stolen; the result is dropped. */
static int slave_call(Slave* s, const char* method, PyObject* args) {
  PyObject* result = py_call_method(s->obj, method, args);
  if (!result) return slave_fail(s, method);
  py_drop(result);
  return ST_OK;
}

static PyObject* slave_vr_list(const unsigned int* vrs, size_t n) {
  PyObject* list;
  PY_LIST_OF(list, n, py.LongFromLongLong((long long)vrs[i_]));
  return list;
}

static int slave_get(Slave* s, const char* method, const unsigned int* vrs, size_t n, void* out,
                     int kind) {
  PyObject* values;
  size_t i;
  if (n == 0) return ST_OK;
  values = py_call_method(s->obj, method, py_tuple(1, slave_vr_list(vrs, n)));
  if (!values) return slave_fail(s, method);
  if (py.SeqSize(values) != (Py_ssize_t)n) {
    py_drop(values);
    slave_log(s, ST_ERROR, "logStatusError", "a getter returned the wrong number of values");
    return ST_ERROR;
  }
  if (kind == V_STRING) {
    slave_free_strings(s);
    s->strings = (char**)calloc(n, sizeof(char*));
    s->nstrings = s->strings ? n : 0;
  }
  for (i = 0; i < n; ++i) {
    PyObject* v = py.SeqGetItem(values, (Py_ssize_t)i);
    if (!v) break;
    switch (kind) {
      case V_FLOAT64: ((double*)out)[i] = py.FloatAsDouble(v); break;
      case V_INT32: ((int*)out)[i] = (int)py.LongAsLongLong(v); break;
      case V_INT64: ((long long*)out)[i] = py.LongAsLongLong(v); break;
      case V_UINT64: ((unsigned long long*)out)[i] = py.LongAsUnsignedLongLong(v); break;
      case V_BOOL_INT: ((int*)out)[i] = py.IsTrue(v) > 0; break;
      case V_BOOL_CHAR: ((char*)out)[i] = py.IsTrue(v) > 0; break;
      default: {
        const char* text = py.UnicodeAsUTF8(v);
        if (s->strings) s->strings[i] = py_strdup(text ? text : "");
        ((const char**)out)[i] = s->strings ? s->strings[i] : "";
      }
    }
    py_drop(v);
  }
  py_drop(values);
  if (py.ErrOccurred()) return slave_fail(s, method);
  return ST_OK;
}

static PyObject* slave_value(const void* in, size_t i, int kind) {
  switch (kind) {
    case V_FLOAT64: return py.FloatFromDouble(((const double*)in)[i]);
    case V_INT32: return py.LongFromLongLong(((const int*)in)[i]);
    case V_INT64: return py.LongFromLongLong(((const long long*)in)[i]);
    case V_UINT64: return py.LongFromUnsignedLongLong(((const unsigned long long*)in)[i]);
    case V_BOOL_INT: return py.BoolFromLong(((const int*)in)[i] != 0);
    case V_BOOL_CHAR: return py.BoolFromLong(((const char*)in)[i] != 0);
    default: {
      const char* text = ((const char* const*)in)[i];
      return py.UnicodeFromString(text ? text : "");
    }
  }
}

static int slave_set(Slave* s, const char* method, const unsigned int* vrs, size_t n,
                     const void* in, int kind) {
  PyObject* values;
  if (n == 0) return ST_OK;
  PY_LIST_OF(values, n, slave_value(in, i_, kind));
  return slave_call(s, method, py_tuple(2, slave_vr_list(vrs, n), values));
}

/* do_step through the entry module: the status, and whether the slave asks to terminate. */
static int slave_step(Slave* s, double t, double h, int* terminate) {
  PyObject* result = py_call_entry("step", py_tuple(3, (py_incref(s->obj), s->obj),
                                                    py.FloatFromDouble(t),
                                                    py.FloatFromDouble(h)));
  PyObject *status, *stop;
  int code;
  if (!result) return slave_fail(s, "do_step");
  status = py.SeqGetItem(result, 0);
  stop = py.SeqGetItem(result, 1);
  code = status ? (int)py.LongAsLongLong(status) : ST_ERROR;
  if (terminate) *terminate = stop ? py.IsTrue(stop) > 0 : 0;
  py_drop(status);
  py_drop(stop);
  py_drop(result);
  if (py.ErrOccurred()) return slave_fail(s, "do_step");
  return code;
}

/* The slave's state object (a new reference kept by the importer's FMU state) or NULL. */
static PyObject* slave_get_state(Slave* s) {
  PyObject* state = py_call_method(s->obj, "_get_fmu_state", NULL);
  if (!state) slave_fail(s, "_get_fmu_state");
  return state;
}

static int slave_set_state(Slave* s, PyObject* state) {
  py_incref(state);
  return slave_call(s, "_set_fmu_state", py_tuple(1, state));
}

/* Take the GIL (the runtime loaded first); ok is 0 when Python is not available. */
#define PY_ENTER(ok) \
  PyGILState_STATE gil_ = 0; \
  int ok = py_ready(); \
  if (ok) gil_ = py.GILEnsure()

#define PY_LEAVE(s) \
  do { slave_flush_log(s); py.GILRelease(gil_); } while (0)

#endif
