/* MSTFLTDC in f32 through the mstfl C ABI on a Cortex-M4F (thumbv7em-none-eabihf staticlib
 * of crates/mstfl-c), run under QEMU's mps2-an386 board with semihosting: the C twin of
 * examples/firmware-cortex-m.
 *
 * Replays the committed test vectors (examples/firmware-cortex-m/vectors/vectors.bin)
 * through the model-free controller ("mf") and the SREx RNEA nominal ("rnea") as set up in
 * ../c-common/demo.h, printing one line of torque bit patterns per step in the Rust
 * firmware's format, so the same host replay and `compare` check it bit for bit. Each step
 * is timed with the CMSDK APB timer 0 (under -icount it counts guest instructions, see
 * run.sh) and its stack use is measured by painting the stack below the caller before the
 * step. Prints the summary (`# ...` lines) and exits QEMU through semihosting. */
#include <stdalign.h>
#include <stdint.h>

#include "demo.h"

/* ------------------------------------------------------------------ startup */

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _stack_start;
int main(void);
void reset_handler(void);
static void fault_handler(void);

__attribute__((section(".vector_table"), used)) static const void *const vector_table[16] = {
    &_stack_start, (const void *)reset_handler, (const void *)fault_handler, (const void *)fault_handler,
    (const void *)fault_handler, (const void *)fault_handler, (const void *)fault_handler,
};

#define PAINT 0xCCCCCCCCu

static void semihost_exit(int ok);

__attribute__((noreturn)) void reset_handler(void) {
    /* The FPU first (CPACR: CP10, CP11 full access), before any floating-point code. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm volatile("dsb\n isb" ::: "memory");
    for (uint32_t *s = &_sidata, *d = &_sdata; d < &_edata;) *d++ = *s++;
    for (uint32_t *d = &_sbss; d < &_ebss;) *d++ = 0;
    semihost_exit(main() == 0);
    for (;;) __asm volatile("wfi");
}

static void fault_handler(void) {
    semihost_exit(0);
    for (;;) __asm volatile("wfi");
}

/* ------------------------------------------------------------------ semihosting */

static int semihost(int op, const void *arg) {
    register int r0 __asm("r0") = op;
    register const void *r1 __asm("r1") = arg;
    __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

static void semihost_exit(int ok) {
    /* SYS_EXIT with ADP_Stopped_ApplicationExit (QEMU exit 0) or RunTimeErrorUnknown (1). */
    semihost(0x18, (const void *)(uintptr_t)(ok ? 0x20026 : 0x20023));
}

static int out_handle = -1;
static char out_buf[1024];
static size_t out_len;

static void out_flush(void) {
    if (out_handle >= 0 && out_len) {
        const uintptr_t args[3] = {(uintptr_t)out_handle, (uintptr_t)out_buf, out_len};
        semihost(0x05, args); /* SYS_WRITE */
    }
    out_len = 0;
}

static void out_str(const char *s, size_t n) {
    if (out_len + n > sizeof out_buf) out_flush();
    memcpy(out_buf + out_len, s, n);
    out_len += n;
}

/* ------------------------------------------------------------------ instruments */

#define TIMER0_CTRL ((volatile uint32_t *)0x40000000u)
#define TIMER0_VALUE ((volatile uint32_t *)0x40000004u)
#define TIMER0_RELOAD ((volatile uint32_t *)0x40000008u)
/* Board clock of mps2-an386 (25 MHz): nanoseconds per timer tick. */
#define NS_PER_TICK 40u
/* How far below the caller's stack pointer a step probe paints, bytes. */
#define PAINT_DEPTH (8u * 1024u)

static inline uint32_t now(void) { return *TIMER0_VALUE; }

static inline uintptr_t sp(void) {
    uintptr_t s;
    __asm volatile("mov %0, sp" : "=r"(s));
    return s;
}

typedef struct {
    uint32_t steps, ticks_min, ticks_max, stack_max, hash;
    uint64_t ticks_sum;
} stats;

#ifndef MSTFL_NO_CONTROLLER
static uint32_t timer_offset(void) {
    uint32_t best = UINT32_MAX;
    for (int i = 0; i < 8; i++) {
        uint32_t t0 = now(), t1 = now();
        if (t0 - t1 < best) best = t0 - t1;
    }
    return best;
}
#endif

#ifndef MSTFL_NO_CONTROLLER
/* One step with the stack below this frame painted: returns the status and sets the timer
 * ticks (calibration offset removed) and the bytes of stack used below this frame. */
__attribute__((noinline)) static MstflStatus probed_step(MstflControllerF32 *ctl, float x[5][DEMO_N], float dt, float tau[DEMO_N],
                                                         MstflFault *fault, uint32_t offset, uint32_t *ticks, uint32_t *stack) {
    uintptr_t top = sp(), bottom = top - PAINT_DEPTH;
    for (uintptr_t a = bottom; a < top; a += 4) *(volatile uint32_t *)a = PAINT;
    uint32_t t0 = now();
    MstflStatus st = mstfl_f32_step(ctl, DEMO_N, x[0], x[1], x[2], x[3], x[4], dt, tau, fault, NULL);
    uint32_t t1 = now();
    uintptr_t a = bottom;
    while (a < top && *(volatile uint32_t *)a == PAINT) a += 4;
    *ticks = t0 - t1 - offset;
    *stack = (uint32_t)(top - a);
    return st;
}
#endif

static void fnv(uint32_t *h, const float tau[DEMO_N]) {
    for (int i = 0; i < DEMO_N; i++) {
        uint32_t b;
        memcpy(&b, &tau[i], 4);
        for (int j = 0; j < 4; j++) *h = (*h ^ ((b >> (8 * j)) & 0xFFu)) * 0x01000193u;
    }
}

/* ------------------------------------------------------------------ the replay */

extern const uint8_t vectors_bin[], vectors_bin_end[];
__asm__(".section .rodata.vectors,\"a\"\n.balign 4\n.global vectors_bin\nvectors_bin:\n.incbin \"" MSTFL_VECTORS "\"\n"
        ".global vectors_bin_end\nvectors_bin_end:\n.previous\n");

#ifndef MSTFL_NO_CONTROLLER
static alignas(MSTFL_CONTROLLER_F32_ALIGN) unsigned char storage[MSTFL_CONTROLLER_F32_SIZE];
#endif

#ifndef MSTFL_NO_CONTROLLER
static int replay(const char *variant, MstflControllerF32 *ctl, const demo_vectors *v) {
    stats st = {0, UINT32_MAX, 0, 0, 0x811c9dc5u, 0};
    uint32_t offset = timer_offset();
    char line[160];
    for (uint32_t k = 0; k < v->steps; k++) {
        float x[5][DEMO_N], tau[DEMO_N];
        MstflFault fault;
        uint32_t ticks, stack;
        demo_get(v, k, x);
        MstflStatus s = probed_step(ctl, x, v->dt, tau, &fault, offset, &ticks, &stack);
        if (s < 0) return 1;
        if (s == MSTFL_STATUS_FAULT && mstfl_f32_reset(ctl) != MSTFL_STATUS_OK) return 1;
        int n = demo_line_f32(line, sizeof line, variant, k, s, &fault, tau);
        out_str(line, (size_t)n);
        st.steps++;
        if (ticks < st.ticks_min) st.ticks_min = ticks;
        if (ticks > st.ticks_max) st.ticks_max = ticks;
        st.ticks_sum += ticks;
        if (stack > st.stack_max) st.stack_max = stack;
        fnv(&st.hash, tau);
    }
    int n = snprintf(line, sizeof line,
                     "# %s: steps %lu step_ns min %lu mean %lu max %lu (virtual ns = ticks x %u) stack_bytes %lu hash %08lx\n", variant,
                     (unsigned long)st.steps, (unsigned long)(st.ticks_min * NS_PER_TICK),
                     (unsigned long)(st.ticks_sum * NS_PER_TICK / (st.steps ? st.steps : 1)), (unsigned long)(st.ticks_max * NS_PER_TICK),
                     NS_PER_TICK, (unsigned long)st.stack_max, (unsigned long)st.hash);
    out_str(line, (size_t)n);
    return 0;
}
#endif

static void say(const char *s) { out_str(s, strlen(s)); }

int main(void) {
    static const char tt[] = ":tt";
    const uintptr_t open_args[3] = {(uintptr_t)tt, 4 /* "w" */, 3};
    out_handle = semihost(0x01, open_args); /* SYS_OPEN */
    char line[160];
    uint32_t cpacr = *(volatile uint32_t *)0xE000ED88u;
    int ok = ((cpacr >> 20) & 0xFu) == 0xFu;
#ifndef MSTFL_NO_CONTROLLER
    snprintf(line, sizeof line, "# mstfl-firmware-c: cpacr %08lx fpu %s, mstfl ABI %lu\n", (unsigned long)cpacr, ok ? "enabled" : "OFF",
             (unsigned long)mstfl_abi_version());
#else
    snprintf(line, sizeof line, "# mstfl-firmware-c: cpacr %08lx fpu %s\n", (unsigned long)cpacr, ok ? "enabled" : "OFF");
#endif
    say(line);
    demo_vectors v;
    const char *e = demo_parse(vectors_bin, (size_t)(vectors_bin_end - vectors_bin), &v);
    if (e) {
        say("# bad vectors\n");
        out_flush();
        return 1;
    }
    *TIMER0_RELOAD = UINT32_MAX;
    *TIMER0_VALUE = UINT32_MAX;
    *TIMER0_CTRL = 1;
#ifndef MSTFL_NO_CONTROLLER
    MstflControllerF32 *ctl = NULL;
    MstflGainError err;
    if (demo_model_free(storage, sizeof storage, &ctl, &err) != MSTFL_STATUS_OK) ok = 0;
    else ok &= replay("mf", ctl, &v) == 0;
#ifndef MSTFL_NO_RNEA
    if (demo_with_rnea(storage, sizeof storage, &ctl, &err) != MSTFL_STATUS_OK) ok = 0;
    else ok &= replay("rnea", ctl, &v) == 0;
#endif
#else
    /* Size baseline (size.sh): touch the vectors so they are kept, run no controller. */
    uint32_t h = 0x811c9dc5u;
    for (uint32_t k = 0; k < v.steps; k++) {
        float x[5][DEMO_N];
        demo_get(&v, k, x);
        fnv(&h, x[0]);
    }
    snprintf(line, sizeof line, "# no-controller build: hash %08lx\n", (unsigned long)h);
    say(line);
#endif
#ifndef MSTFL_NO_CONTROLLER
    snprintf(line, sizeof line, "# controller storage: %u bytes (MSTFL_CONTROLLER_F32_SIZE), align %u\n", (unsigned)sizeof storage,
             (unsigned)MSTFL_CONTROLLER_F32_ALIGN);
    say(line);
#endif
    say(ok ? "# done: ok\n" : "# done: FAILED\n");
    out_flush();
    return ok ? 0 : 1;
}
