/* A host without Python (tests/fmu/test_native_wrapper.py): loads an FMU binary, runs 100
 * steps of 1 ms and prints two Real outputs.  argv: library, resource URI, two value refs. */
#include <dlfcn.h>
#include <stdio.h>
#include <stdarg.h>
#include <stdlib.h>
#include "fmi2Functions.h"
static void logger(fmi2ComponentEnvironment e, fmi2String name, fmi2Status s, fmi2String cat, fmi2String msg, ...) {
    va_list ap; va_start(ap, msg); printf("[%d] %s: ", s, name); vprintf(msg, ap); printf("\n"); va_end(ap);
}
int main(int argc, char **argv) {
    void *h = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!h) { printf("dlopen: %s\n", dlerror()); return 2; }
    fmi2InstantiateTYPE *inst = dlsym(h, "fmi2Instantiate");
    fmi2SetupExperimentTYPE *setup = dlsym(h, "fmi2SetupExperiment");
    fmi2EnterInitializationModeTYPE *enter = dlsym(h, "fmi2EnterInitializationMode");
    fmi2ExitInitializationModeTYPE *exit_ = dlsym(h, "fmi2ExitInitializationMode");
    fmi2DoStepTYPE *step = dlsym(h, "fmi2DoStep");
    fmi2GetRealTYPE *get = dlsym(h, "fmi2GetReal");
    fmi2FreeInstanceTYPE *freei = dlsym(h, "fmi2FreeInstance");
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = inst("c-host", fmi2CoSimulation, "", argv[2], &cb, fmi2False, fmi2False);
    if (!c) { printf("instantiate failed\n"); return 3; }
    setup(c, fmi2False, 0, 0, fmi2False, 0);
    enter(c);
    if (exit_(c) != fmi2OK) return 4;
    for (int k = 0; k < 100; k++) if (step(c, k * 1e-3, 1e-3, fmi2True) != fmi2OK) return 5;
    fmi2ValueReference vr[2] = {atoi(argv[3]), atoi(argv[4])}; double v[2];
    if (get(c, vr, 2, v) != fmi2OK) return 6;
    printf("after 0.1 s: %.9g %.9g\n", v[0], v[1]);
    freei(c);
    return 0;
}
