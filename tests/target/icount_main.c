/*
 * icount_main.c - the paper's four cases (Table IV: target alone, + 5, + 9,
 * + 50 obstacles) through rb_engine_step on the Cortex-M4 test image, each
 * step between two marker calls. icount.py runs it under QEMU with one
 * instruction per translation block and counts the executed instructions
 * between the markers (minus an empty marker pair).
 *
 * Then, per case, the motion side of the step (motion_chain.c: kinematics,
 * the safety envelope, the ramp, the wheels) on the step's outputs, once
 * with the envelope on and once off from the same state: the difference
 * is the envelope's cost. The chain first runs 100 periods on the case, so
 * the robot moves at the commanded speed, as in a real step.
 *
 * The engine runs on the tables bound from the knowledge image (the
 * firmware's one path); -DICOUNT_COMPILED_IN=1 runs the struct tables
 * instead (the figure before issue 18). Last, one rb_kb_bind of the
 * default image: the bind time at boot.
 */
#include <inttypes.h>
#include <stdio.h>

#include "motion_chain.h"
#include "rb_engine.h"
#include "rb_kb_image.h"
#include "vectors.h"

/* Markers: never inlined, never merged, found by name in QEMU's exec log. */
__attribute__((noinline)) void bench_mark_begin(uint32_t id);
__attribute__((noinline)) void bench_mark_end(uint32_t id);
__attribute__((noinline)) void bench_mark_begin(uint32_t id)
{
    __asm__ volatile("" : : "r"(id) : "memory");
}
__attribute__((noinline)) void bench_mark_end(uint32_t id)
{
    __asm__ volatile("" : : "r"(id) : "memory");
}

static rb_engine_t eng;
static rb_snapshot_t snap;
static rb_output_t out;
static motion_chain_t chain, saved;
static rb_output_t outs[4];

int main(void)
{
#if ICOUNT_COMPILED_IN
    const rb_kb_t *kb = &rb_kb; /* the struct tables, as before issue 18 */
#else
    /* the tables bound from the knowledge image, as the firmware runs them */
    static rb_kb_image_t img;
    if (rb_kb_bind(rb_kb_default_image, rb_kb_default_image_len, &img) != RB_OK) {
        printf("icount_main.c:%d: error: rb_kb_bind failed\n", __LINE__);
        return 1;
    }
    const rb_kb_t *kb = &img.kb;
#endif
    if (rb_engine_init(&eng, kb) != RB_OK) {
        printf("icount_main.c:%d: error: rb_engine_init failed\n", __LINE__);
        return 1;
    }
    /* calibration: an empty marker pair */
    bench_mark_begin(99u);
    bench_mark_end(99u);
    for (uint32_t c = 0; c < 4u; c++) {
        vec_paper_case(c, &snap);
        (void)rb_engine_reset(&eng);
        (void)rb_engine_step(&eng, &snap, &out); /* settle the hysteresis state */
        bench_mark_begin(c);
        rb_status_t st = rb_engine_step(&eng, &snap, &out);
        bench_mark_end(c);
        printf("case %" PRIu32 " objects %u status %d speed %" PRId32 " phy %" PRId32 " jog %" PRId32
               " rules %u\n", c, (unsigned)snap.count, (int)st, out.value[0], out.value[1],
               out.value[2], (unsigned)out.rules_evaluated);
        outs[c] = out;
    }
    for (uint32_t c = 0; c < 4u; c++) {
        const int32_t *v = outs[c].value;
        vec_paper_case(c, &snap);
        if (motion_chain_init(&chain) != RB_OK) {
            printf("icount_main.c:%d: error: motion_chain_init failed\n", __LINE__);
            return 1;
        }
        for (uint32_t k = 0; k < 100u; k++) {
            (void)motion_chain_step(&chain, &snap, v[RB_KB_ROLE_SPEED], v[RB_KB_ROLE_DIRECTION],
                                    v[RB_KB_ROLE_ROTATION]);
        }
        saved = chain;
        for (uint8_t on = 1u; on <= 1u; on--) { /* on, then off */
            chain = saved;
            (void)rb_envelope_enable(&chain.env, on);
            bench_mark_begin(10u + c);
            rb_status_t st = motion_chain_step(&chain, &snap, v[RB_KB_ROLE_SPEED], v[RB_KB_ROLE_DIRECTION],
                                               v[RB_KB_ROLE_ROTATION]);
            bench_mark_end(10u + c);
            printf("motion %" PRIu32 " envelope %s status %d fwd %" PRId32 " right %" PRId32 " near %u limited %u\n",
                   c, on ? "on" : "off", (int)st, chain.tw.fwd, chain.tw.right, (unsigned)chain.env.n_near,
                   (unsigned)chain.env.limited);
        }
    }
    /* last: one rb_kb_bind of the default image (its cost at boot) */
    static rb_kb_image_t again;
    bench_mark_begin(20u);
    rb_status_t bst = rb_kb_bind(rb_kb_default_image, rb_kb_default_image_len, &again);
    bench_mark_end(20u);
    printf("bind status %d bytes %" PRIu32 "\n", (int)bst, rb_kb_default_image_len);
    return 0;
}
