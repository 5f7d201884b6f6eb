/*
 * bench_user_force.c: an independent timing host for the plugin's C ABI. It loads the built
 * library at run time (dlopen + dlsym "USER_FORCE", as AQWA does with LoadLibrary), and times
 * MODE 1 calls of a moving ship:
 *
 *   - one structure (the LNG carrier, COG (0, 0, 5.96) m) carrying the units of the
 *     configuration that FUZZYMOOR_CONFIG names (the shipped fis/lng_berth.json: two units,
 *     the 5x5 FIS);
 *   - a sinusoidal sway (0.4 m) and roll (0.02 rad) of period 12 s, with their analytic
 *     velocities, TIME advancing by 0.1 s every second call;
 *   - STAGE 1 and STAGE 2 alternating, as AQWA's predictor-corrector calls them.
 *
 * The inputs are computed before timing, so the figure is the plugin's cost alone.
 *
 * Usage: bench_user_force LIB [CALLS] [CSV]
 *   LIB    path of libuser_force64.so
 *   CALLS  MODE 1 calls to time (default 200000, even)
 *   CSV    "default" (the configuration's logging) or "off" (I_CONTROL(4) = 2: no step CSV)
 * Prints one line: "calls=<n> csv=<mode> wall_ns_per_call=<x> cpu_ns_per_call=<y>".
 * Exit status 0 on success, 1 on a non-zero ERRORFLAG or a non-finite force, 2 on a usage or
 * loading error. Built and run by ci/bench_abi.sh (medians of 3 runs) and, with few calls, by
 * the test tests/abi_bench_host.rs.
 */
#include <dlfcn.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef void (*user_force_fn)(const int32_t *mode, const int32_t *i_control,
                              const float *r_control, const int32_t *nstruc, const float *time,
                              const float *timestep, const int32_t *stage, const float *position,
                              const float *velocity, const float *cog, float *force,
                              float *addmass, int32_t *errorflag);

typedef struct {
    float time;
    int32_t stage;
    float position[6];
    float velocity[6];
} call_in;

static double seconds(clockid_t clock) {
    struct timespec ts;
    clock_gettime(clock, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The sway + roll motion of call k (TIME advances every second call). */
static void motion(long k, call_in *c) {
    const double cog[3] = {0.0, 0.0, 5.96};
    const double w = 2.0 * 3.14159265358979323846 / 12.0;
    const double t = (double)(k / 2) * 0.1;
    const double sway = 0.4, roll = 0.02;
    memset(c, 0, sizeof *c);
    c->time = (float)t;
    c->stage = 1 + (int32_t)(k % 2);
    c->position[0] = (float)cog[0];
    c->position[1] = (float)(cog[1] + sway * sin(w * t));
    c->position[2] = (float)cog[2];
    c->position[3] = (float)(roll * sin(w * t));
    c->velocity[1] = (float)(sway * w * cos(w * t));
    c->velocity[3] = (float)(roll * w * cos(w * t));
}

int main(int argc, char **argv) {
    if (argc < 2 || argc > 4) {
        fprintf(stderr, "usage: bench_user_force LIB [CALLS] [default|off]\n");
        return 2;
    }
    long calls = argc > 2 ? strtol(argv[2], NULL, 10) : 200000;
    const char *csv = argc > 3 ? argv[3] : "default";
    if (calls < 2 || calls % 2 != 0 || (strcmp(csv, "default") != 0 && strcmp(csv, "off") != 0)) {
        fprintf(stderr, "bench_user_force: CALLS must be even and >= 2, CSV default or off\n");
        return 2;
    }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "bench_user_force: %s\n", dlerror());
        return 2;
    }
    user_force_fn uf;
    void *sym = dlsym(lib, "USER_FORCE");
    if (!sym) {
        fprintf(stderr, "bench_user_force: USER_FORCE not exported\n");
        return 2;
    }
    memcpy(&uf, &sym, sizeof uf);

    call_in *in = malloc((size_t)calls * sizeof *in);
    if (!in) {
        fprintf(stderr, "bench_user_force: out of memory\n");
        return 2;
    }
    for (long k = 0; k < calls; k++) motion(k, &in[k]);

    int32_t i_control[100] = {0};
    float r_control[100] = {0};
    if (strcmp(csv, "off") == 0) i_control[3] = 2; /* I_CONTROL(4) = 2: no per-step CSV */
    const int32_t nstruc = 1;
    const float timestep = 0.1f, cog[3] = {0.0f, 0.0f, 5.96f};
    float force[6], addmass[36];
    int32_t errorflag = 0, mode = 0, stage = 1;
    float time0 = 0.0f;
    call_in rest;
    motion(0, &rest);
    memset(rest.velocity, 0, sizeof rest.velocity);
    rest.position[1] = 0.0f;
    rest.position[3] = 0.0f;
    uf(&mode, i_control, r_control, &nstruc, &time0, &timestep, &stage, rest.position,
       rest.velocity, cog, force, addmass, &errorflag);
    if (errorflag != 0) {
        fprintf(stderr, "bench_user_force: MODE 0 returned ERRORFLAG %d\n", errorflag);
        return 1;
    }

    mode = 1;
    int bad = 0;
    double sum = 0.0;
    const double wall0 = seconds(CLOCK_MONOTONIC), cpu0 = seconds(CLOCK_PROCESS_CPUTIME_ID);
    for (long k = 0; k < calls; k++) {
        uf(&mode, i_control, r_control, &nstruc, &in[k].time, &timestep, &in[k].stage,
           in[k].position, in[k].velocity, cog, force, addmass, &errorflag);
        bad |= errorflag != 0;
        sum += force[1];
    }
    const double wall = seconds(CLOCK_MONOTONIC) - wall0;
    const double cpu = seconds(CLOCK_PROCESS_CPUTIME_ID) - cpu0;

    mode = 99;
    uf(&mode, i_control, r_control, &nstruc, &in[calls - 1].time, &timestep, &stage,
       in[calls - 1].position, in[calls - 1].velocity, cog, force, addmass, &errorflag);
    bad |= errorflag != 0;
    if (bad || !isfinite(sum) || sum == 0.0) {
        fprintf(stderr, "bench_user_force: a call failed (ERRORFLAG %d) or the forces are %s\n",
                errorflag, isfinite(sum) ? "all zero" : "not finite");
        return 1;
    }
    printf("calls=%ld csv=%s wall_ns_per_call=%.1f cpu_ns_per_call=%.1f\n", calls, csv,
           1e9 * wall / (double)calls, 1e9 * cpu / (double)calls);
    free(in);
    return 0;
}
