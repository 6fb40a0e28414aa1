/* The set-up shared by the C host example and the C firmware: the test-vector format of
 * examples/firmware-cortex-m (vectors/vectors.bin), the controllers of that firmware built
 * through the C ABI, the firmware's fault policy and its output line format. Header-only,
 * C11, no allocation.
 *
 * Vector file (little endian): "MSTV", u32 version = 1, u32 steps K, u32 joints = 7, f32 dt
 * (s), then per step q, qd, q_d, qd_d, qdd_d, each 7 x f32 (rad, rad/s, rad/s^2).
 *
 * Controllers (as fw-common's model_free() and with_rnea() in the Rust firmware):
 *   "mf":   MSTFLTDC, Table 1 gains, constant nominal inertia DEMO_M_BAR, torque limits
 *           DEMO_TAU_MAX (N.m) and DEMO_TAU_RATE_MAX (N.m/s), otherwise mstfl-core's defaults;
 *   "rnea": MSTFLTDC, Table 1 gains, the SREx RNEA nominal, limits DEMO_RNEA_TAU_MAX and a
 *           10 000 N.m/s rate limit, gravity-holding safe torque.
 * Policy per step: on MSTFL_STATUS_FAULT apply the safe torque written to tau and reset the
 * controller (it restarts at the next sample); MSTFL_STATUS_OK and MSTFL_STATUS_EVENT apply
 * the torque written.
 * Line: "<variant> <k> ok|fault:<Signal>:<joint|->:<Kind> <tau_0> ... <tau_6>", each torque
 * the 8 (f32) or 16 (f64) hex digits of its bit pattern. */
#ifndef MSTFL_DEMO_H
#define MSTFL_DEMO_H

#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "mstfl.h"

#define DEMO_N 7
#define DEMO_HEADER_LEN 20
#define DEMO_RECORD_FLOATS (5 * DEMO_N)

static const float DEMO_M_BAR[DEMO_N] = {0.96f, 0.8f, 0.64f, 0.4f, 0.24f, 0.16f, 0.08f};
static const float DEMO_TAU_MAX[DEMO_N] = {14.0f, 10.0f, 7.0f, 5.0f, 3.0f, 2.0f, 1.0f};
static const float DEMO_TAU_RATE_MAX[DEMO_N] = {4000.0f, 4000.0f, 3000.0f, 2000.0f, 1500.0f, 1000.0f, 600.0f};
static const float DEMO_RNEA_TAU_MAX[DEMO_N] = {40.0f, 40.0f, 25.0f, 25.0f, 8.0f, 8.0f, 4.0f};

typedef struct {
    const uint8_t *body;
    uint32_t steps;
    float dt;
} demo_vectors;

static inline uint32_t demo_u32(const uint8_t *p) {
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static inline float demo_f32(const uint8_t *p) {
    uint32_t u = demo_u32(p);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

/* Checks the header and the length; 0 on success, else a message. */
static inline const char *demo_parse(const uint8_t *bytes, size_t len, demo_vectors *v) {
    if (len < DEMO_HEADER_LEN || memcmp(bytes, "MSTV", 4) != 0) return "bad magic";
    if (demo_u32(bytes + 4) != 1) return "bad version";
    if (demo_u32(bytes + 12) != DEMO_N) return "joint count is not 7";
    v->steps = demo_u32(bytes + 8);
    v->dt = demo_f32(bytes + 16);
    v->body = bytes + DEMO_HEADER_LEN;
    if ((len - DEMO_HEADER_LEN) != (size_t)v->steps * DEMO_RECORD_FLOATS * 4) return "length does not match the step count";
    return 0;
}

/* The inputs of step k: x[0..5] = q, qd, q_d, qd_d, qdd_d. */
static inline void demo_get(const demo_vectors *v, uint32_t k, float x[5][DEMO_N]) {
    const uint8_t *rec = v->body + (size_t)k * DEMO_RECORD_FLOATS * 4;
    for (int j = 0; j < 5; j++)
        for (int i = 0; i < DEMO_N; i++) x[j][i] = demo_f32(rec + (size_t)(j * DEMO_N + i) * 4);
}

/* The "mf" controller in `storage`; returns the status of the create call. */
static inline MstflStatus demo_model_free(void *storage, size_t size, MstflControllerF32 **ctl, MstflGainError *err) {
    MstflMstfltdcGainsF32 gains;
    MstflConfigF32 config;
    MstflNominalF32 nominal = {.kind = MSTFL_NOMINAL_CONSTANT_INERTIA};
    mstfl_f32_mstfltdc_gains_paper(&gains);
    mstfl_f32_config_default(&config);
    for (int i = 0; i < DEMO_N; i++) {
        config.limits.tau_max[i] = DEMO_TAU_MAX[i];
        config.limits.tau_rate_max[i] = DEMO_TAU_RATE_MAX[i];
        nominal.m_bar[i] = DEMO_M_BAR[i];
    }
    return mstfl_f32_create_mstfltdc(storage, size, DEMO_N, &gains, &config, &nominal, ctl, err);
}

/* The "rnea" controller in `storage`. */
static inline MstflStatus demo_with_rnea(void *storage, size_t size, MstflControllerF32 **ctl, MstflGainError *err) {
    MstflMstfltdcGainsF32 gains;
    MstflConfigF32 config;
    MstflNominalF32 nominal = {.kind = MSTFL_NOMINAL_SREX_RNEA};
    mstfl_f32_mstfltdc_gains_paper(&gains);
    mstfl_f32_config_default(&config);
    for (int i = 0; i < DEMO_N; i++) {
        config.limits.tau_max[i] = DEMO_RNEA_TAU_MAX[i];
        config.limits.tau_rate_max[i] = 10000.0f;
    }
    config.safe_torque = MSTFL_SAFE_TORQUE_HOLD_GRAVITY;
    return mstfl_f32_create_mstfltdc(storage, size, DEMO_N, &gains, &config, &nominal, ctl, err);
}

/* The status field of a line: "ok" (MSTFL_STATUS_OK or _EVENT) or "fault:<Signal>:<j>:<Kind>". */
static inline int demo_status(char *buf, size_t cap, MstflStatus st, const MstflFault *f) {
    if (st != MSTFL_STATUS_FAULT) return snprintf(buf, cap, "ok");
    if (f->joint < 0) return snprintf(buf, cap, "fault:%s:-:%s", mstfl_signal_str(f->signal), mstfl_fault_kind_str(f->kind));
    return snprintf(buf, cap, "fault:%s:%d:%s", mstfl_signal_str(f->signal), (int)f->joint, mstfl_fault_kind_str(f->kind));
}

/* One f32 line into buf (NUL-terminated, newline included); returns its length. */
static inline int demo_line_f32(char *buf, size_t cap, const char *variant, uint32_t k, MstflStatus st, const MstflFault *f, const float tau[DEMO_N]) {
    char status[96];
    demo_status(status, sizeof status, st, f);
    int len = snprintf(buf, cap, "%s %" PRIu32 " %s", variant, k, status);
    for (int i = 0; i < DEMO_N && len > 0 && (size_t)len < cap; i++) {
        uint32_t bits;
        memcpy(&bits, &tau[i], sizeof bits);
        len += snprintf(buf + len, cap - (size_t)len, " %08" PRIx32, bits);
    }
    if (len > 0 && (size_t)len + 1 < cap) {
        buf[len++] = '\n';
        buf[len] = 0;
    }
    return len;
}

/* One f64 line into buf; returns its length. */
static inline int demo_line_f64(char *buf, size_t cap, const char *variant, uint32_t k, MstflStatus st, const MstflFault *f, const double tau[DEMO_N]) {
    char status[96];
    demo_status(status, sizeof status, st, f);
    int len = snprintf(buf, cap, "%s %" PRIu32 " %s", variant, k, status);
    for (int i = 0; i < DEMO_N && len > 0 && (size_t)len < cap; i++) {
        uint64_t bits;
        memcpy(&bits, &tau[i], sizeof bits);
        /* Two 32-bit halves: newlib-nano's printf has no 64-bit conversions. */
        len += snprintf(buf + len, cap - (size_t)len, " %08" PRIx32 "%08" PRIx32, (uint32_t)(bits >> 32), (uint32_t)bits);
    }
    if (len > 0 && (size_t)len + 1 < cap) {
        buf[len++] = '\n';
        buf[len] = 0;
    }
    return len;
}

#endif
