/* Replays the recorded closed-loop trajectory of examples/firmware-cortex-m (vectors.bin)
 * through the mstfl C ABI on the host:
 *
 *   replay VECTORS OUT_F32 OUT_F64
 *
 * OUT_F32: the Rust firmware's two f32 variants ("mf", "rnea"; see ../c-common/demo.h) in its
 * line format, compared bit for bit with the Rust host replay of that firmware.
 * OUT_F64: every law in double with the model-free nominal ("f64-MSTFLTDC", ..., "f64-PID"),
 * compared bit for bit with crates/mstfl-c/examples/expected_f64.rs (the Rust API).
 * Also checks a few refusals of the ABI (NULL, misalignment, NaN gain) and exits non-zero on
 * any unexpected status. */
#include <stdalign.h>
#include <stdlib.h>

#include "demo.h"

static alignas(MSTFL_CONTROLLER_F64_ALIGN) unsigned char storage[MSTFL_CONTROLLER_F64_SIZE];

static int fail(const char *what, MstflStatus st) {
    fprintf(stderr, "replay: %s: %s (%d)\n", what, mstfl_status_str(st), (int)st);
    return 1;
}

static uint8_t *read_file(const char *path, size_t *len) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    uint8_t *buf = n > 0 ? malloc((size_t)n) : NULL;
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    *len = buf ? (size_t)n : 0;
    return buf;
}

static int replay_f32(FILE *out, const char *variant, MstflControllerF32 *ctl, const demo_vectors *v) {
    char line[256];
    for (uint32_t k = 0; k < v->steps; k++) {
        float x[5][DEMO_N], tau[DEMO_N];
        MstflFault fault;
        demo_get(v, k, x);
        MstflStatus st = mstfl_f32_step(ctl, DEMO_N, x[0], x[1], x[2], x[3], x[4], v->dt, tau, &fault, NULL);
        if (st < 0) return fail("mstfl_f32_step", st);
        if (st == MSTFL_STATUS_FAULT && mstfl_f32_reset(ctl) != MSTFL_STATUS_OK) return fail("mstfl_f32_reset", st);
        demo_line_f32(line, sizeof line, variant, k, st, &fault, tau);
        fputs(line, out);
    }
    return 0;
}

/* The five laws in double, model-free nominal, the "mf" limits. */
static MstflStatus create_f64(uint32_t law, MstflControllerF64 **ctl, MstflGainError *err) {
    MstflConfigF64 config;
    MstflNominalF64 nominal = {.kind = MSTFL_NOMINAL_CONSTANT_INERTIA};
    mstfl_f64_config_default(&config);
    for (int i = 0; i < DEMO_N; i++) {
        config.limits.tau_max[i] = DEMO_TAU_MAX[i];
        config.limits.tau_rate_max[i] = DEMO_TAU_RATE_MAX[i];
        nominal.m_bar[i] = DEMO_M_BAR[i];
    }
    switch (law) {
    case MSTFL_LAW_MSTFLTDC: {
        MstflMstfltdcGainsF64 g;
        mstfl_f64_mstfltdc_gains_paper(&g);
        return mstfl_f64_create_mstfltdc(storage, sizeof storage, DEMO_N, &g, &config, &nominal, ctl, err);
    }
    case MSTFL_LAW_STSMC: {
        MstflStsmcGainsF64 g;
        mstfl_f64_stsmc_gains_paper(&g);
        return mstfl_f64_create_stsmc(storage, sizeof storage, DEMO_N, &g, &config, &nominal, ctl, err);
    }
    case MSTFL_LAW_TDC:
    case MSTFL_LAW_CTC: {
        MstflPdGainsF64 g;
        mstfl_f64_pd_gains_default(&g);
        if (law == MSTFL_LAW_TDC) return mstfl_f64_create_tdc(storage, sizeof storage, DEMO_N, &g, &config, &nominal, ctl, err);
        return mstfl_f64_create_ctc(storage, sizeof storage, DEMO_N, &g, &config, &nominal, ctl, err);
    }
    default: {
        MstflPidGainsF64 g;
        for (int i = 0; i < MSTFL_MAX_JOINTS; i++) {
            g.kp[i] = 60.0;
            g.ki[i] = 5.0;
            g.kd[i] = 4.0;
        }
        return mstfl_f64_create_pid(storage, sizeof storage, DEMO_N, &g, &config, &nominal, ctl, err);
    }
    }
}

static int replay_f64(FILE *out, uint32_t law, const demo_vectors *v) {
    MstflControllerF64 *ctl = NULL;
    MstflGainError err;
    MstflStatus st = create_f64(law, &ctl, &err);
    if (st != MSTFL_STATUS_OK) return fail("create (f64)", st);
    char variant[32], line[512];
    snprintf(variant, sizeof variant, "f64-%s", mstfl_law_name(law));
    for (uint32_t k = 0; k < v->steps; k++) {
        float x[5][DEMO_N];
        double y[5][DEMO_N], tau[DEMO_N];
        MstflFault fault;
        demo_get(v, k, x);
        for (int j = 0; j < 5; j++)
            for (int i = 0; i < DEMO_N; i++) y[j][i] = (double)x[j][i];
        st = mstfl_f64_step(ctl, DEMO_N, y[0], y[1], y[2], y[3], y[4], (double)v->dt, tau, &fault, NULL);
        if (st < 0) return fail("mstfl_f64_step", st);
        if (st == MSTFL_STATUS_FAULT && mstfl_f64_reset(ctl) != MSTFL_STATUS_OK) return fail("mstfl_f64_reset", st);
        demo_line_f64(line, sizeof line, variant, k, st, &fault, tau);
        fputs(line, out);
    }
    return mstfl_f64_destroy(ctl) == MSTFL_STATUS_OK ? 0 : fail("destroy", st);
}

/* The refusals a C caller relies on. */
static int refusals(void) {
    MstflControllerF32 *ctl = NULL;
    MstflGainError err;
    MstflMstfltdcGainsF32 gains;
    MstflConfigF32 config;
    MstflNominalF32 nominal = {.kind = MSTFL_NOMINAL_CONSTANT_INERTIA};
    mstfl_f32_mstfltdc_gains_paper(&gains);
    mstfl_f32_config_default(&config);
    for (int i = 0; i < MSTFL_MAX_JOINTS; i++) nominal.m_bar[i] = 1.0f;
    MstflStatus st = mstfl_f32_create_mstfltdc(NULL, sizeof storage, 7, &gains, &config, &nominal, &ctl, &err);
    if (st != MSTFL_STATUS_NULL_POINTER) return fail("NULL storage accepted", st);
    st = mstfl_f32_create_mstfltdc(storage + 4, sizeof storage - 4, 7, &gains, &config, &nominal, &ctl, &err);
    if (st != MSTFL_STATUS_MISALIGNED) return fail("misaligned storage accepted", st);
    st = mstfl_f32_create_mstfltdc(storage, sizeof storage, 17, &gains, &config, &nominal, &ctl, &err);
    if (st != MSTFL_STATUS_BAD_JOINT_COUNT) return fail("17 joints accepted", st);
    gains.lambda2[3] = 0.0f / 0.0f;
    st = mstfl_f32_create_mstfltdc(storage, sizeof storage, 7, &gains, &config, &nominal, &ctl, &err);
    if (st != MSTFL_STATUS_INVALID_PARAMETER || err.parameter != MSTFL_PARAM_LAMBDA2 || err.joint != 3) return fail("NaN lambda2 accepted", st);
    printf("# refusals: NULL, misaligned, 17 joints, NaN gain -> \"%s\": %s of joint %d %s\n", mstfl_status_str(st),
           mstfl_parameter_name(err.parameter), (int)err.joint, err.reason);
    return 0;
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: replay VECTORS OUT_F32 OUT_F64\n");
        return 2;
    }
    if (mstfl_abi_version() != MSTFL_ABI_VERSION) {
        fprintf(stderr, "replay: library ABI %u, header ABI %u\n", (unsigned)mstfl_abi_version(), (unsigned)MSTFL_ABI_VERSION);
        return 1;
    }
    size_t len;
    uint8_t *bytes = read_file(argv[1], &len);
    if (!bytes) {
        fprintf(stderr, "replay: cannot read %s\n", argv[1]);
        return 1;
    }
    demo_vectors v;
    const char *e = demo_parse(bytes, len, &v);
    if (e) {
        fprintf(stderr, "replay: %s: %s\n", argv[1], e);
        return 1;
    }
    FILE *o32 = fopen(argv[2], "w"), *o64 = fopen(argv[3], "w");
    if (!o32 || !o64) {
        fprintf(stderr, "replay: cannot write the outputs\n");
        return 1;
    }
    int rc = refusals();
    MstflControllerF32 *ctl = NULL;
    MstflGainError err;
    fprintf(o32, "# c-host replay: %u steps through the C ABI\n", (unsigned)v.steps);
    MstflStatus st = demo_model_free(storage, sizeof storage, &ctl, &err);
    if (st != MSTFL_STATUS_OK) return fail("demo_model_free", st);
    rc |= replay_f32(o32, "mf", ctl, &v);
    st = demo_with_rnea(storage, sizeof storage, &ctl, &err);
    if (st != MSTFL_STATUS_OK) return fail("demo_with_rnea", st);
    rc |= replay_f32(o32, "rnea", ctl, &v);
    for (uint32_t law = MSTFL_LAW_MSTFLTDC; law <= MSTFL_LAW_PID; law++) rc |= replay_f64(o64, law, &v);
    fprintf(o32, rc ? "# done: FAILED\n" : "# done: ok\n");
    fclose(o32);
    fclose(o64);
    free(bytes);
    printf("# c-host: %u steps x (2 f32 + 5 f64 controllers) replayed: %s\n", (unsigned)v.steps, rc ? "FAILED" : "ok");
    return rc;
}
