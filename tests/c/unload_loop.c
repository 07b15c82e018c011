/* dlopen / 3 DISCON calls (status 0, 1, -1, ideal actuator, no log) / dlclose, N times. */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
typedef void (*discon_fn)(float *, int *, const char *, char *, char *);
int main(int argc, char **argv) {
    int n = argc > 3 ? atoi(argv[3]) : 1, i, k;
    for (i = 0; i < n; i++) {
        float swap[3300]; char msg[1024]; char name[] = "leak.SrvD"; int fail = 0;
        void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
        union { void *p; discon_fn f; } s;
        if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 1; }
        s.p = dlsym(lib, "DISCON");
        memset(swap, 0, sizeof swap);
        swap[2] = 0.0125f; swap[19] = 122.9f; swap[60] = 3.0f; swap[48] = 1024.0f;
        swap[3] = swap[32] = swap[33] = 0.1f;
        for (k = 0; k < 3; k++) {
            swap[0] = k == 0 ? 0.0f : (k == 1 ? 1.0f : -1.0f);
            swap[1] = 0.0125f * k;
            s.f(swap, &fail, argv[2], name, msg);
            if (fail < 0) { fprintf(stderr, "call %d: %s\n", k, msg); return 1; }
        }
        dlclose(lib);
    }
    return 0;
}
