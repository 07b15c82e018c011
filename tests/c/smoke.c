/* A C host in miniature: includes the generated header, loads the library with dlopen as a
 * simulator does, and drives DISCON for 400 calls around rated speed, then the final call.
 * Built by tests/header.rs with -std=c99 -Wall -Wextra -Werror -pedantic. */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "hydropitch.h"

typedef void (*discon_fn)(float *, int *, const char *, char *, char *);
typedef const char *(*version_fn)(void);


int main(int argc, char **argv) {
    float swap[3300];
    char msg[8197];
    char outname[] = "c-smoke.SrvD";
    int fail = 0, k, ok = 0;
    void *lib;
    discon_fn discon;
    version_fn version;
    union { void *p; discon_fn f; version_fn v; } sym;

    /* The header's declaration must have exactly the Bladed type: the assignment is
     * type-checked (an incompatible pointer is a warning, so an error here) but, inside
     * sizeof, never evaluated, so nothing is linked. */
    discon = NULL;
    (void)sizeof(discon = &DISCON);
    if (argc < 3) {
        fprintf(stderr, "usage: smoke LIBRARY CONFIG\n");
        return 2;
    }
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 1;
    }
    sym.p = dlsym(lib, "DISCON");
    discon = sym.f;
    sym.p = dlsym(lib, "hydropitch_version");
    version = sym.v;
    if (!discon || !version) {
        fprintf(stderr, "dlsym failed\n");
        return 1;
    }
    printf("hydropitch version %s\n", version());

    /* A null aviFAIL must be survived. */
    discon(swap, NULL, NULL, NULL, NULL);

    memset(swap, 0, sizeof swap);
    swap[2] = 0.0125f;                  /* record 3: DT */
    swap[48] = (float)sizeof msg;       /* record 49 */
    swap[49] = (float)strlen(argv[2]) + 1.0f;
    swap[50] = (float)sizeof outname;
    swap[60] = 3.0f;                    /* record 61: blades */
    swap[128] = 3300.0f;
    for (k = 0; k < 400; ++k) {
        float t = 0.0125f * (float)k;
        swap[0] = k == 0 ? 0.0f : 1.0f;
        swap[1] = t;
        swap[19] = 122.9096f * (1.0f + 0.05f * (float)sin(0.5 * t));
        if (k == 0) {
            swap[3] = swap[32] = swap[33] = 0.1f;
        } else { /* echo the demanded (actual) pitch back, as OpenFAST does */
            swap[3] = swap[41];
            swap[32] = swap[42];
            swap[33] = swap[43];
        }
        discon(swap, &fail, argv[2], outname, msg);
        if (fail < 0) {
            fprintf(stderr, "call %d: aviFAIL %d: %s\n", k, fail, msg);
            return 1;
        }
        if (!(swap[46] > 0.0f && swap[46] < 50000.0f) || !(swap[41] >= 0.0f && swap[41] < 1.6f) ||
            swap[34] != 1.0f) {
            fprintf(stderr, "call %d: implausible outputs torque %g pitch %g\n", k, swap[46], swap[41]);
            return 1;
        }
        ++ok;
    }
    swap[0] = -1.0f;
    discon(swap, &fail, argv[2], outname, msg);
    if (fail != 0) {
        fprintf(stderr, "final call: aviFAIL %d: %s\n", fail, msg);
        return 1;
    }
    printf("calls: %d ok, last pitch %.6f rad, torque %.1f N m\n", ok, swap[41], swap[46]);
    dlclose(lib);
    return 0;
}
