/* A minimal C importer of an FMI 2.0 Co-Simulation FMU (test host of the Python-FMU runtime).
 *
 * Usage: fmi2_host LIBRARY GUID RESOURCE_URI STEPS VR ROUNDS
 * Each round: instantiate, setup (start 0), initialize, STEPS steps of 5 ms, get Real VR, print
 * it with 17 digits, terminate, free. The library is dlclosed at the end. No libpython is linked
 * or preloaded: the FMU must find Python by itself. Exit 0 only if every call returned OK.
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
  va_list ap;
  (void)env;
  va_start(ap, message);
  fprintf(stderr, "[%s %d %s] ", name, (int)status, category);
  vfprintf(stderr, message, ap);
  fprintf(stderr, "\n");
  va_end(ap);
}

#define LOAD(type, name)                                       \
  type* name = (type*)dlsym(lib, #name);                       \
  if (!name) {                                                 \
    fprintf(stderr, "missing %s\n", #name);                    \
    return 2;                                                  \
  }

int main(int argc, char** argv) {
  void* lib;
  int steps, rounds, k, r;
  fmi2ValueReference vr;
  fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
  if (argc != 7) return 64;
  steps = atoi(argv[4]);
  vr = (fmi2ValueReference)atoi(argv[5]);
  rounds = atoi(argv[6]);
  lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
  if (!lib) {
    fprintf(stderr, "dlopen: %s\n", dlerror());
    return 2;
  }
  {
    LOAD(fmi2InstantiateTYPE, fmi2Instantiate)
    LOAD(fmi2SetupExperimentTYPE, fmi2SetupExperiment)
    LOAD(fmi2EnterInitializationModeTYPE, fmi2EnterInitializationMode)
    LOAD(fmi2ExitInitializationModeTYPE, fmi2ExitInitializationMode)
    LOAD(fmi2DoStepTYPE, fmi2DoStep)
    LOAD(fmi2GetRealTYPE, fmi2GetReal)
    LOAD(fmi2TerminateTYPE, fmi2Terminate)
    LOAD(fmi2FreeInstanceTYPE, fmi2FreeInstance)
    for (r = 0; r < rounds; ++r) {
      double y = 0.0;
      fmi2Component c = fmi2Instantiate("unit", fmi2CoSimulation, argv[2], argv[3], &cb,
                                        fmi2False, fmi2False);
      if (!c) return 3;
      if (fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK) return 4;
      if (fmi2EnterInitializationMode(c) != fmi2OK) return 4;
      if (fmi2ExitInitializationMode(c) != fmi2OK) return 4;
      for (k = 0; k < steps; ++k)
        if (fmi2DoStep(c, k * 0.005, 0.005, fmi2True) != fmi2OK) return 5;
      if (fmi2GetReal(c, &vr, 1, &y) != fmi2OK) return 6;
      printf("%.17g\n", y);
      fflush(stdout);
      if (fmi2Terminate(c) != fmi2OK) return 7;
      fmi2FreeInstance(c);
    }
  }
  dlclose(lib);
  return 0;
}
