/* C caller of USER_FORCE, compiled with gcc -Wall -Wextra -Werror against
 * include/user_force.h and linked to the built cdylib (tests/abi_c.rs).
 * Expects FUZZYMOOR_CONFIG to name a valid configuration with one structure. With arguments
 * (e.g. "/nowind RUN.DAT", like aqwa.exe) it only runs MODE 0 and MODE 99.
 * Prints "N passed, M failed" and exits non-zero on any failure. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "user_force.h"

static int passed = 0, failed = 0;

#define CHECK(cond, ...)                                                                   \
    do {                                                                                   \
        if (cond) {                                                                        \
            passed++;                                                                      \
        } else {                                                                           \
            failed++;                                                                      \
            printf("FAIL line %d: ", __LINE__);                                            \
            printf(__VA_ARGS__);                                                           \
            printf("\n");                                                                  \
        }                                                                                  \
    } while (0)

enum { N = 1 };
static int32_t i_control[100];
static float r_control[100];
static float position[6 * N], velocity[6 * N], cog[3 * N] = {0.0f, 0.0f, 5.96f};
static float force[6 * N], addmass[36 * N];

static int32_t call(int32_t mode, int32_t stage, float time) {
    int32_t nstruc = N, errorflag = -7;
    float timestep = 0.1f;
    for (int i = 0; i < 6 * N; i++) force[i] = 123.0f;
    for (int i = 0; i < 36 * N; i++) addmass[i] = 123.0f;
    USER_FORCE(&mode, i_control, r_control, &nstruc, &time, &timestep, &stage, position,
               velocity, cog, force, addmass, &errorflag);
    return errorflag;
}

static int all_zero(void) {
    for (int i = 0; i < 6 * N; i++)
        if (force[i] != 0.0f) return 0;
    for (int i = 0; i < 36 * N; i++)
        if (addmass[i] != 0.0f) return 0;
    return 1;
}

int main(int argc, char **argv) {
    memcpy(position, cog, sizeof cog);
    (void)argv;
    if (argc > 1) {
        /* Started like "aqwa.exe /nowind RUN.DAT": MODE 0 and MODE 99 only, so the test can
         * check where the configuration was found (beside the .DAT on the command line). */
        int32_t e0 = call(0, 0, 0.0f);
        printf("MODE 0 ERRORFLAG = %d\n", (int)e0);
        int32_t e99 = call(99, 0, 0.0f);
        printf("MODE 99 ERRORFLAG = %d\n", (int)e99);
        return e0 == UF_OK && e99 == UF_OK ? 0 : 1;
    }
    int32_t e = call(0, 0, 0.0f);
    CHECK(e == UF_OK, "MODE 0 returned %d", (int)e);
    CHECK(all_zero(), "MODE 0 zeroes FORCE and ADDMASS");
    for (int n = 0; n < 400; n++) {
        float t = 0.1f * (float)n;
        /* 0.2 m sway away from the quay (-Y), holding still. */
        position[1] = -0.2f;
        e = call(1, 1, t);
        CHECK(e == UF_OK, "MODE 1 STAGE 1 at t=%g returned %d", (double)t, (int)e);
        e = call(1, 2, t);
        CHECK(e == UF_OK, "MODE 1 STAGE 2 at t=%g returned %d", (double)t, (int)e);
    }
    /* After the ramp the pads pull the ship back toward the quay (+Y). */
    CHECK(force[1] > 1.0e3f && isfinite(force[1]), "restoring sway force %g N", (double)force[1]);
    int finite = 1;
    for (int i = 0; i < 6 * N; i++) finite &= isfinite(force[i]);
    CHECK(finite, "finite FORCE");
    e = call(5, 1, 40.0f);
    CHECK(e == UF_UNKNOWN_MODE, "unknown MODE gives %d, got %d", UF_UNKNOWN_MODE, (int)e);
    CHECK(all_zero(), "outputs zeroed on error");
    e = call(99, 0, 40.0f);
    CHECK(e == UF_OK, "MODE 99 returned %d", (int)e);
    e = call(1, 1, 40.1f);
    CHECK(e == UF_NOT_INITIALISED, "MODE 1 after MODE 99 gives %d, got %d", UF_NOT_INITIALISED,
          (int)e);
    CHECK(all_zero(), "outputs zeroed after MODE 99");
    printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
