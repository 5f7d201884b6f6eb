/*
 * host.c — a stand-in for ANSYS AQWA that loads the fuzzymoor plugin at run time and drives it
 * through AQWA's USER_FORCE call sequence (../shared/specs/aqwa-user-force.md §1–§2).
 *
 * One source, two builds:
 *   - Windows (MinGW, run under Wine in CI): LoadLibraryA + GetProcAddress("USER_FORCE"),
 *     exactly what aqwa.exe does with ...\aqwa\bin\winx64\user_force64.dll.
 *   - Linux (gcc): dlopen + dlsym of libuser_force64.so. This build makes the reference trace
 *     the Windows DLL must reproduce.
 *
 * Subcommands
 *   host gen     MOTION [--steps N] [--dt S] [--nstruc N] [--cog X,Y,Z] [--iufc K=V]...
 *                [--rufc K=V]...
 *       Write a deterministic moving-ship input sequence (MODE 0, N x (MODE 1 STAGE 1, STAGE 2),
 *       MODE 99) to the text file MOTION; --iufc/--rufc set I_CONTROL(K)/R_CONTROL(K) (1-based,
 *       as the IUFC/RUFC records of the .DAT would). All reals are stored as the bit patterns of
 *       the f32 values AQWA would pass, so every host (C, Fortran, Linux, Windows) feeds the
 *       plugin bit-identical inputs and a trace comparison measures the plugin alone.
 *   host run     LIB MOTION TRACE
 *       Load LIB, call USER_FORCE once per record of MOTION, write every output to TRACE and check
 *       the contract: ERRORFLAG = 0, every FORCE/ADDMASS element written (the buffers are
 *       pre-filled with a NaN pattern before each call) and finite, some non-zero force while
 *       the ship moves.
 *   host error   LIB MOTION CODE0 CODE1
 *       Expect a failed initialisation (the caller points FUZZYMOOR_CONFIG at a bad file): MODE 0
 *       must return ERRORFLAG = CODE0 with finite outputs, and the two following MODE 1 calls
 *       must not crash and must return ERRORFLAG = CODE1.
 *   host panic   LIB MOTION CODE
 *       The panic boundary: MOTION sets the plugin's panic self-test (I_CONTROL(100) = 999). MODE 0
 *       must succeed, the first MODE 1 call must return ERRORFLAG = CODE with all outputs zero
 *       (the panic was caught inside the library), and the host must live on: the following
 *       calls must not crash and must not return ERRORFLAG = 0.
 *   host compare REF TRACE MAXULPS
 *       Compare two traces: same call sequence and ERRORFLAGs, every f32 output within MAXULPS
 *       units in the last place. A one-structure REF may be compared with an N-structure TRACE
 *       (structure 1 the same ship): structure 1 is compared, structures 2..N must be all zero.
 *
 * Exit status 0 on success, 1 on a failed check, 2 on a usage or I/O error.
 * File formats (whitespace-separated decimal integers; reals as the int32 bit pattern of the f32):
 *   MOTION: "fuzzymoor-motion 1" / NSTRUC NCALLS / I_CONTROL[100] / R_CONTROL[100] / COG[3*NSTRUC]
 *           then per call: MODE STAGE TIME TIMESTEP POSITION[6*NSTRUC] VELOCITY[6*NSTRUC]
 *   TRACE:  "fuzzymoor-trace 1" / NSTRUC NCALLS
 *           then per call: MODE STAGE TIME ERRORFLAG FORCE[6*NSTRUC] ADDMASS[36*NSTRUC]
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#define UF_CALL __stdcall /* ignored on x64 (one convention); what 32-bit AQWA would use */
#else
#include <dlfcn.h>
#define UF_CALL
#endif

/* USER_FORCE as AQWA's Intel Fortran declares it: 13 arguments, all by reference, INTEGER(4) and
 * REAL(4), arrays column-major (spec §1.1, §1.3). */
typedef void(UF_CALL *user_force_fn)(const int32_t *mode, const int32_t *i_control,
                                     const float *r_control, const int32_t *nstruc,
                                     const float *time, const float *timestep,
                                     const int32_t *stage, const float *position,
                                     const float *velocity, const float *cog, float *force,
                                     float *addmass, int32_t *errorflag);

#define NCONTROL 100
#define MAX_NSTRUC 16
/* A quiet NaN with a recognisable payload: any element still holding it after a call was not
 * written by the plugin (spec §6 checklist item 3: write every element on every call). */
#define GARBAGE_BITS 0x7fc0dead

typedef struct {
    int32_t mode, stage;
    float time, timestep;
    float position[6 * MAX_NSTRUC], velocity[6 * MAX_NSTRUC];
} call_rec;

typedef struct {
    int32_t nstruc, ncalls;
    int32_t i_control[NCONTROL];
    float r_control[NCONTROL];
    float cog[3 * MAX_NSTRUC];
    call_rec *calls;
} motion;

static float bits_to_f(int32_t b) {
    float f;
    memcpy(&f, &b, sizeof f);
    return f;
}

static int32_t f_to_bits(float f) {
    int32_t b;
    memcpy(&b, &f, sizeof b);
    return b;
}

static int read_i32(FILE *fp, int32_t *out) {
    long v;
    if (fscanf(fp, "%ld", &v) != 1) return 0;
    *out = (int32_t)v;
    return 1;
}

static int read_f32(FILE *fp, float *out) {
    int32_t b;
    if (!read_i32(fp, &b)) return 0;
    *out = bits_to_f(b);
    return 1;
}

static int read_header(FILE *fp, const char *path, const char *magic) {
    char word[64];
    int version;
    if (fscanf(fp, "%63s %d", word, &version) != 2 || strcmp(word, magic) != 0 || version != 1) {
        fprintf(stderr, "%s: not a '%s 1' file\n", path, magic);
        return 0;
    }
    return 1;
}

static int load_motion(const char *path, motion *m) {
    FILE *fp = fopen(path, "r");
    if (!fp) {
        fprintf(stderr, "%s: cannot open\n", path);
        return 0;
    }
    int ok = read_header(fp, path, "fuzzymoor-motion") && read_i32(fp, &m->nstruc) &&
             read_i32(fp, &m->ncalls);
    if (ok && (m->nstruc < 1 || m->nstruc > MAX_NSTRUC || m->ncalls < 1)) {
        fprintf(stderr, "%s: NSTRUC %d or NCALLS %d out of range\n", path, m->nstruc, m->ncalls);
        ok = 0;
    }
    for (int i = 0; ok && i < NCONTROL; i++) ok = read_i32(fp, &m->i_control[i]);
    for (int i = 0; ok && i < NCONTROL; i++) ok = read_f32(fp, &m->r_control[i]);
    for (int i = 0; ok && i < 3 * m->nstruc; i++) ok = read_f32(fp, &m->cog[i]);
    if (ok) {
        m->calls = calloc((size_t)m->ncalls, sizeof *m->calls);
        ok = m->calls != NULL;
    }
    for (int c = 0; ok && c < m->ncalls; c++) {
        call_rec *r = &m->calls[c];
        ok = read_i32(fp, &r->mode) && read_i32(fp, &r->stage) && read_f32(fp, &r->time) &&
             read_f32(fp, &r->timestep);
        for (int i = 0; ok && i < 6 * m->nstruc; i++) ok = read_f32(fp, &r->position[i]);
        for (int i = 0; ok && i < 6 * m->nstruc; i++) ok = read_f32(fp, &r->velocity[i]);
    }
    if (!ok) fprintf(stderr, "%s: truncated or malformed\n", path);
    fclose(fp);
    return ok;
}

/* ---------------------------------------------------------------------------------------- gen */

/* Deterministic ship motion: a sum of sinusoids per DOF about the definition position, with
 * analytic velocities. Magnitudes are those of a berthed LNG carrier in a moderate beam sea,
 * ../shared/specs/hydro-model.md §5.3: significant wave-frequency sway 0.39 m, heave 0.20 m,
 * roll 0.25 deg at Hs 1.42 m, Tp 9 s (roll period 14.92 s), plus slow-drift oscillations at the
 * 40-55 s sway/surge mooring periods and beyond (§5.1, §5.3: 52-148 s for large tankers). Roll,
 * pitch and yaw are taken larger than that table so the rotations clearly matter. */
typedef struct {
    double amp, period, phase;
} wave;

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

static const wave MOTION_WAVES[6][2] = {
    /* {amplitude, period s, phase rad}: a wave-frequency and a slow-drift component */
    {{0.30, 95.0, 0.0}, {0.08, 11.0, 0.4}},           /* surge, m */
    {{0.30, 10.0, 0.5}, {0.15, 70.0, 1.3}},           /* sway, m */
    {{0.20, 9.0, 1.0}, {0.03, 14.0, 0.0}},            /* heave, m */
    {{0.8 * DEG, 14.92, 0.3}, {0.2 * DEG, 9.0, 2.0}}, /* roll, rad */
    {{0.2 * DEG, 8.5, 0.7}, {0.0, 1.0, 0.0}},         /* pitch, rad */
    {{0.3 * DEG, 60.0, 0.2}, {0.1 * DEG, 10.0, 1.1}}, /* yaw, rad */
};

/* Offset of DOF k and its time derivative at time t (s). */
static void dof_motion(int k, double t, double *x, double *xdot) {
    *x = 0.0;
    *xdot = 0.0;
    for (int j = 0; j < 2; j++) {
        const wave *w = &MOTION_WAVES[k][j];
        double om = 2.0 * PI / w->period;
        *x += w->amp * sin(om * t + w->phase);
        *xdot += w->amp * om * cos(om * t + w->phase);
    }
}

/* POSITION (COG in FRA, finite Euler angles) and VELOCITY (COG velocity, angular velocity vector
 * in FRA, not Euler-angle rates, spec §3) of structure s at time t. Structure s > 0 moves with a
 * time shift so that every column differs. */
static void ship_state(const float *cog, int s, double t, float *pos, float *vel) {
    double x[6], xd[6];
    for (int k = 0; k < 6; k++) dof_motion(k, t + 7.0 * s, &x[k], &xd[k]);
    for (int k = 0; k < 3; k++) {
        pos[k] = (float)((double)cog[k] + x[k]);
        vel[k] = (float)xd[k];
    }
    for (int k = 3; k < 6; k++) pos[k] = (float)x[k];
    /* R = Rz(psi) Ry(theta) Rx(phi) (spec §3): omega = psidot e_z + thetadot Rz e_y
     * + phidot Rz Ry e_x. */
    double phid = xd[3], thd = xd[4], psd = xd[5];
    double cth = cos(x[4]), sth = sin(x[4]), cps = cos(x[5]), sps = sin(x[5]);
    vel[3] = (float)(phid * cps * cth - thd * sps);
    vel[4] = (float)(phid * sps * cth + thd * cps);
    vel[5] = (float)(psd - phid * sth);
}

static int parse_cog(const char *arg, float *cog) {
    double x, y, z;
    if (sscanf(arg, "%lf,%lf,%lf", &x, &y, &z) != 3) return 0;
    cog[0] = (float)x;
    cog[1] = (float)y;
    cog[2] = (float)z;
    return 1;
}

static void write_floats(FILE *fp, const float *v, int n) {
    for (int i = 0; i < n; i++) fprintf(fp, " %ld", (long)f_to_bits(v[i]));
}

static void write_call(FILE *fp, int32_t mode, int32_t stage, float time, float dt, int nstruc,
                       const float *pos, const float *vel) {
    fprintf(fp, "%d %d %ld %ld", mode, stage, (long)f_to_bits(time), (long)f_to_bits(dt));
    write_floats(fp, pos, 6 * nstruc);
    write_floats(fp, vel, 6 * nstruc);
    fputc('\n', fp);
}

static int cmd_gen(int argc, char **argv) {
    if (argc < 1) return -1;
    const char *path = argv[0];
    int32_t i_control[NCONTROL] = {0};
    float r_control[NCONTROL] = {0};
    int steps = 500, nstruc = 1;
    double dt = 0.2;
    /* Default COG: that of the shipped fis/lng_berth.json (its notes): midship on the centre
     * line, KG 17.96 m - T 12 m = 5.96 m above the waterline (hydro-model.md §2.1), with the
     * definition position at the berth. */
    float cog0[3] = {0.0f, 0.0f, 5.96f};
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--steps") && i + 1 < argc) steps = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--dt") && i + 1 < argc) dt = atof(argv[++i]);
        else if (!strcmp(argv[i], "--nstruc") && i + 1 < argc) nstruc = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--cog") && i + 1 < argc) {
            if (!parse_cog(argv[++i], cog0)) return -1;
        } else if ((!strcmp(argv[i], "--iufc") || !strcmp(argv[i], "--rufc")) && i + 1 < argc) {
            int k;
            double v;
            int is_int = argv[i][2] == 'i';
            if (sscanf(argv[++i], "%d=%lf", &k, &v) != 2 || k < 1 || k > NCONTROL) return -1;
            if (is_int) i_control[k - 1] = (int32_t)v;
            else r_control[k - 1] = (float)v;
        } else return -1;
    }
    if (steps < 1 || !(dt > 0.0) || nstruc < 1 || nstruc > MAX_NSTRUC) return -1;
    float cog[3 * MAX_NSTRUC];
    for (int s = 0; s < nstruc; s++)
        for (int k = 0; k < 3; k++) cog[3 * s + k] = cog0[k] + (k == 0 ? 60.0f * (float)s : 0.0f);

    FILE *fp = fopen(path, "w");
    if (!fp) {
        fprintf(stderr, "%s: cannot create\n", path);
        return 2;
    }
    fprintf(fp, "fuzzymoor-motion 1\n%d %d\n", nstruc, 2 * steps + 2);
    /* I_CONTROL / R_CONTROL: zero unless set, as AQWA passes undefined IUFC/RUFC (spec §4). */
    for (int i = 0; i < NCONTROL; i++) fprintf(fp, "%s%d", i ? " " : "", i_control[i]);
    fputc('\n', fp);
    write_floats(fp, r_control, NCONTROL);
    fputc('\n', fp);
    write_floats(fp, cog, 3 * nstruc);
    fputc('\n', fp);

    float pos[6 * MAX_NSTRUC], vel[6 * MAX_NSTRUC];
    float fdt = (float)dt;
    for (int s = 0; s < nstruc; s++) ship_state(cog + 3 * s, s, 0.0, pos + 6 * s, vel + 6 * s);
    write_call(fp, 0, 0, 0.0f, fdt, nstruc, pos, vel); /* MODE 0: initial state, STAGE undefined */
    for (int n = 0; n < steps; n++) {
        double t = n * dt; /* an integer step count, never an accumulated float (spec §6 item 4) */
        for (int st = 1; st <= 2; st++) {
            /* STAGE 1: state at t. STAGE 2: predicted state at t + dt, TIME still t (spec §2). */
            double ts = st == 1 ? t : t + dt;
            for (int s = 0; s < nstruc; s++)
                ship_state(cog + 3 * s, s, ts, pos + 6 * s, vel + 6 * s);
            write_call(fp, 1, st, (float)t, fdt, nstruc, pos, vel);
        }
    }
    write_call(fp, 99, 1, (float)(steps * dt), fdt, nstruc, pos, vel);
    if (fclose(fp) != 0) {
        fprintf(stderr, "%s: write failed\n", path);
        return 2;
    }
    printf("host gen: %s: %d steps of %.3f s, NSTRUC %d, %d calls\n", path, steps, dt, nstruc,
           2 * steps + 2);
    return 0;
}

/* ---------------------------------------------------------------------------- load the plugin */

static user_force_fn load_plugin(const char *lib) {
#ifdef _WIN32
    HMODULE h = LoadLibraryA(lib);
    if (!h) {
        fprintf(stderr, "LoadLibrary(%s) failed: error %lu\n", lib, (unsigned long)GetLastError());
        return NULL;
    }
    FARPROC p = GetProcAddress(h, "USER_FORCE");
    if (!p) {
        fprintf(stderr, "GetProcAddress(USER_FORCE) failed: error %lu\n",
                (unsigned long)GetLastError());
        return NULL;
    }
    user_force_fn f;
    memcpy(&f, &p, sizeof f);
    return f;
#else
    void *h = dlopen(lib, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        fprintf(stderr, "dlopen(%s) failed: %s\n", lib, dlerror());
        return NULL;
    }
    void *p = dlsym(h, "USER_FORCE");
    if (!p) {
        fprintf(stderr, "dlsym(USER_FORCE) failed: %s\n", dlerror());
        return NULL;
    }
    user_force_fn f;
    memcpy(&f, &p, sizeof f);
    return f;
#endif
}

typedef struct {
    float force[6 * MAX_NSTRUC];
    float addmass[36 * MAX_NSTRUC];
    int32_t errorflag;
} outputs;

static void call_plugin(user_force_fn uf, const motion *m, const call_rec *r, outputs *o) {
    float garbage = bits_to_f(GARBAGE_BITS);
    for (int i = 0; i < 6 * m->nstruc; i++) o->force[i] = garbage;
    for (int i = 0; i < 36 * m->nstruc; i++) o->addmass[i] = garbage;
    o->errorflag = -7777; /* AQWA passes 0 [spec §2, I]; a sentinel shows the plugin wrote it */
    uf(&r->mode, m->i_control, m->r_control, &m->nstruc, &r->time, &r->timestep, &r->stage,
       r->position, r->velocity, m->cog, o->force, o->addmass, &o->errorflag);
}

/* Number of FORCE/ADDMASS elements that are not finite (or still hold the garbage pattern). */
static int count_bad(const motion *m, const outputs *o) {
    int bad = 0;
    for (int i = 0; i < 6 * m->nstruc; i++) bad += !isfinite(o->force[i]);
    for (int i = 0; i < 36 * m->nstruc; i++) bad += !isfinite(o->addmass[i]);
    return bad;
}

static int cmd_run(int argc, char **argv) {
    if (argc != 3) return -1;
    motion m;
    if (!load_motion(argv[1], &m)) return 2;
    user_force_fn uf = load_plugin(argv[0]);
    if (!uf) return 1;
    FILE *fp = fopen(argv[2], "w");
    if (!fp) {
        fprintf(stderr, "%s: cannot create\n", argv[2]);
        return 2;
    }
    fprintf(fp, "fuzzymoor-trace 1\n%d %d\n", m.nstruc, m.ncalls);
    int failures = 0, nonzero = 0;
    double fmax = 0.0;
    outputs o;
    for (int c = 0; c < m.ncalls; c++) {
        const call_rec *r = &m.calls[c];
        call_plugin(uf, &m, r, &o);
        fprintf(fp, "%d %d %ld %d", r->mode, r->stage, (long)f_to_bits(r->time), o.errorflag);
        write_floats(fp, o.force, 6 * m.nstruc);
        write_floats(fp, o.addmass, 36 * m.nstruc);
        fputc('\n', fp);
        int bad = count_bad(&m, &o);
        if (o.errorflag != 0 || bad) {
            if (failures < 10)
                fprintf(stderr, "call %d (MODE %d STAGE %d TIME %g): ERRORFLAG %d, %d elements "
                        "not written or not finite\n", c, r->mode, r->stage, r->time, o.errorflag,
                        bad);
            failures++;
        }
        if (r->mode == 1)
            for (int i = 0; i < 6 * m.nstruc; i++) {
                if (o.force[i] != 0.0f && isfinite(o.force[i])) nonzero++;
                if (isfinite(o.force[i]) && fabs(o.force[i]) > fmax) fmax = fabs(o.force[i]);
            }
    }
    if (fclose(fp) != 0) {
        fprintf(stderr, "%s: write failed\n", argv[2]);
        return 2;
    }
    if (nonzero == 0) {
        fprintf(stderr, "every MODE 1 FORCE element was zero although the ship moves\n");
        failures++;
    }
    printf("host run: %d calls, %d failed, %d non-zero MODE 1 force elements, max |FORCE| %.6g\n",
           m.ncalls, failures, nonzero, fmax);
    return failures ? 1 : 0;
}

static int cmd_error(int argc, char **argv) {
    if (argc != 4) return -1;
    int32_t code0 = (int32_t)atol(argv[2]), code1 = (int32_t)atol(argv[3]);
    motion m;
    if (!load_motion(argv[1], &m)) return 2;
    user_force_fn uf = load_plugin(argv[0]);
    if (!uf) return 1;
    int failures = 0;
    outputs o;
    const call_rec *init = &m.calls[0];
    if (init->mode != 0) {
        fprintf(stderr, "motion file does not start with MODE 0\n");
        return 2;
    }
    call_plugin(uf, &m, init, &o);
    int bad = count_bad(&m, &o);
    printf("host error: MODE 0 with the bad configuration: ERRORFLAG %d (want %d), %d bad "
           "outputs\n", o.errorflag, code0, bad);
    if (o.errorflag != code0 || bad) failures++;
    /* AQWA aborts after a non-zero ERRORFLAG; a careless caller might still go on. The plugin must
     * keep refusing (no forces from an unconfigured system) without crashing. */
    for (int c = 1; c < m.ncalls && c < 3; c++) {
        call_plugin(uf, &m, &m.calls[c], &o);
        bad = count_bad(&m, &o);
        printf("host error: MODE %d STAGE %d after the failed MODE 0: ERRORFLAG %d (want %d), %d "
               "bad outputs\n", m.calls[c].mode, m.calls[c].stage, o.errorflag, code1, bad);
        if (o.errorflag != code1 || bad) failures++;
    }
    return failures ? 1 : 0;
}

static int all_zero(const motion *m, const outputs *o) {
    for (int i = 0; i < 6 * m->nstruc; i++)
        if (o->force[i] != 0.0f) return 0;
    for (int i = 0; i < 36 * m->nstruc; i++)
        if (o->addmass[i] != 0.0f) return 0;
    return 1;
}

static int cmd_panic(int argc, char **argv) {
    if (argc != 3) return -1;
    int32_t code = (int32_t)atol(argv[2]);
    motion m;
    if (!load_motion(argv[1], &m)) return 2;
    if (m.ncalls < 4 || m.calls[0].mode != 0 || m.calls[1].mode != 1) {
        fprintf(stderr, "motion file too short or not MODE 0, MODE 1, ...\n");
        return 2;
    }
    user_force_fn uf = load_plugin(argv[0]);
    if (!uf) return 1;
    int failures = 0;
    outputs o;
    call_plugin(uf, &m, &m.calls[0], &o);
    printf("host panic: MODE 0 with I_CONTROL(100) = %d: ERRORFLAG %d\n", m.i_control[99],
           o.errorflag);
    if (o.errorflag != 0) failures++;
    call_plugin(uf, &m, &m.calls[1], &o);
    int zero = all_zero(&m, &o);
    printf("host panic: first MODE 1: ERRORFLAG %d (want %d), outputs %s\n", o.errorflag, code,
           zero ? "all zero" : "NOT all zero");
    if (o.errorflag != code || !zero) failures++;
    for (int c = 2; c < m.ncalls; c++) {
        call_plugin(uf, &m, &m.calls[c], &o);
        if (m.calls[c].mode == 1 && (o.errorflag == 0 || count_bad(&m, &o))) {
            fprintf(stderr, "call %d after the panic: ERRORFLAG %d, %d bad outputs\n", c,
                    o.errorflag, count_bad(&m, &o));
            failures++;
            break;
        }
    }
    printf("host panic: the host survived %d calls after the panic\n", m.ncalls - 2);
    return failures ? 1 : 0;
}

/* ------------------------------------------------------------------------------------ compare */

/* Distance in units in the last place between two f32 bit patterns: map the sign-magnitude
 * patterns onto a monotonic integer line (+0 and -0 coincide) and subtract. */
static int64_t ulp_distance(int32_t a, int32_t b) {
    int64_t oa = a >= 0 ? (int64_t)a : (int64_t)INT32_MIN - (int64_t)a;
    int64_t ob = b >= 0 ? (int64_t)b : (int64_t)INT32_MIN - (int64_t)b;
    return oa > ob ? oa - ob : ob - oa;
}

/* Reads one trace record: MODE STAGE TIME ERRORFLAG, then FORCE[6N] and ADDMASS[36N]. */
static int read_record(FILE *fp, int n, int32_t head[4], int32_t *force, int32_t *addmass) {
    for (int k = 0; k < 4; k++)
        if (!read_i32(fp, &head[k])) return 0;
    for (int i = 0; i < 6 * n; i++)
        if (!read_i32(fp, &force[i])) return 0;
    for (int i = 0; i < 36 * n; i++)
        if (!read_i32(fp, &addmass[i])) return 0;
    return 1;
}

typedef struct {
    long compared, exact, mismatches;
    int64_t worst;
    double worst_abs;
} compare_stats;

static void compare_value(compare_stats *st, long maxulps, int call, const int32_t head[4],
                          const char *what, int index, int32_t a, int32_t b) {
    float fa = bits_to_f(a), fb = bits_to_f(b);
    st->compared++;
    int64_t d = a == b ? 0 : (isnan(fa) || isnan(fb)) ? INT64_MAX : ulp_distance(a, b);
    if (d == 0) {
        st->exact++;
        return;
    }
    if (d > st->worst) st->worst = d;
    double ad = fabs((double)fa - (double)fb);
    if (isfinite(ad) && ad > st->worst_abs) st->worst_abs = ad;
    if (d > maxulps) {
        if (st->mismatches < 10)
            fprintf(stderr, "call %d (MODE %d STAGE %d) %s[%d]: %.9g vs %.9g (%lld ulps)\n", call,
                    head[0], head[1], what, index, fa, fb, (long long)d);
        st->mismatches++;
    }
}

/* REF and TRACE must have the same calls. With equal NSTRUC every output is compared. With a
 * one-structure REF and an N-structure TRACE (the same ship as structure 1 plus other
 * structures that carry no platform), structure 1 of TRACE is compared with REF and every
 * output of structures 2..N must be exactly zero: a check of the column-major layout. */
static int cmd_compare(int argc, char **argv) {
    if (argc != 3) return -1;
    long maxulps = atol(argv[2]);
    FILE *fa = fopen(argv[0], "r"), *fb = fopen(argv[1], "r");
    if (!fa || !fb) {
        fprintf(stderr, "cannot open %s or %s\n", argv[0], argv[1]);
        return 2;
    }
    int32_t na, ca, nb, cb;
    if (!read_header(fa, argv[0], "fuzzymoor-trace") ||
        !read_header(fb, argv[1], "fuzzymoor-trace") ||
        !read_i32(fa, &na) || !read_i32(fa, &ca) || !read_i32(fb, &nb) || !read_i32(fb, &cb))
        return 2;
    if ((na != nb && na != 1) || ca != cb || na < 1 || nb < 1 || nb > MAX_NSTRUC) {
        fprintf(stderr, "traces differ in shape: NSTRUC %d/%d, calls %d/%d\n", na, nb, ca, cb);
        return 1;
    }
    static int32_t fra[6 * MAX_NSTRUC], ama[36 * MAX_NSTRUC], frb[6 * MAX_NSTRUC],
        amb[36 * MAX_NSTRUC];
    compare_stats st = {0, 0, 0, 0, 0.0};
    long nonzero_other = 0;
    for (int c = 0; c < ca; c++) {
        int32_t ha[4], hb[4];
        if (!read_record(fa, na, ha, fra, ama) || !read_record(fb, nb, hb, frb, amb)) {
            fprintf(stderr, "trace truncated at call %d\n", c);
            return 2;
        }
        if (memcmp(ha, hb, sizeof ha) != 0) {
            fprintf(stderr, "call %d: MODE/STAGE/TIME/ERRORFLAG %d %d %g %d vs %d %d %g %d\n", c,
                    ha[0], ha[1], bits_to_f(ha[2]), ha[3], hb[0], hb[1], bits_to_f(hb[2]), hb[3]);
            st.mismatches++;
        }
        /* FORCE(k,s) at (s-1)*6+(k-1), ADDMASS(i,j,s) at (s-1)*36+(j-1)*6+(i-1) (spec §1.3). */
        for (int i = 0; i < 6 * na; i++)
            compare_value(&st, maxulps, c, ha, "FORCE", i, fra[i], frb[i]);
        for (int i = 0; i < 36 * na; i++)
            compare_value(&st, maxulps, c, ha, "ADDMASS", i, ama[i], amb[i]);
        for (int i = 6 * na; i < 6 * nb; i++) nonzero_other += bits_to_f(frb[i]) != 0.0f;
        for (int i = 36 * na; i < 36 * nb; i++) nonzero_other += bits_to_f(amb[i]) != 0.0f;
    }
    fclose(fa);
    fclose(fb);
    if (nonzero_other)
        fprintf(stderr, "%ld non-zero outputs on structures 2..%d\n", nonzero_other, nb);
    int bad = st.mismatches > 0 || nonzero_other > 0;
    const char *others = nb == na ? ""
                         : nonzero_other ? ", other structures NOT all zero"
                                         : ", other structures all zero";
    printf("host compare: %d calls, %ld values, %ld bit-identical, worst %lld ulps (|diff| %.3g), "
           "tolerance %ld ulps%s: %s\n", ca, st.compared, st.exact, (long long)st.worst,
           st.worst_abs, maxulps, others, bad ? "MISMATCH" : "equal");
    return bad ? 1 : 0;
}

int main(int argc, char **argv) {
    int rc = -1;
    if (argc >= 2) {
        if (!strcmp(argv[1], "gen")) rc = cmd_gen(argc - 2, argv + 2);
        else if (!strcmp(argv[1], "run")) rc = cmd_run(argc - 2, argv + 2);
        else if (!strcmp(argv[1], "error")) rc = cmd_error(argc - 2, argv + 2);
        else if (!strcmp(argv[1], "panic")) rc = cmd_panic(argc - 2, argv + 2);
        else if (!strcmp(argv[1], "compare")) rc = cmd_compare(argc - 2, argv + 2);
    }
    if (rc < 0) {
        fprintf(stderr, "usage: host gen MOTION [--steps N] [--dt S] [--nstruc N] [--cog X,Y,Z]\n"
                        "                [--iufc K=V]... [--rufc K=V]...\n"
                        "       host run LIB MOTION TRACE\n"
                        "       host error LIB MOTION CODE0 CODE1\n"
                        "       host panic LIB MOTION CODE\n"
                        "       host compare REF TRACE MAXULPS\n");
        return 2;
    }
    return rc;
}
