/*
 * bitexact_main.c - run the test vectors through rb_engine_step and print
 * every result, one line per vector, then a hash line. Built twice, for
 * the host (gcc) and for the Cortex-M4 test image (mps2-an386, output by
 * semihosting); run_bitexact.sh compares the two outputs byte for byte.
 *
 * Usage (host): bitexact [N]   N vectors, default 10000.
 * Line: index status seq | values | out_status | activation | active | rules
 *       || motion status | twist | wheels | envelope limited object cut near
 * The motion part runs the step's outputs through the motion chain as
 * rb_app does (motion_chain.c: kinematics, the safety envelope, the ramp),
 * and then once more a fast synthetic command in a direction of the
 * vector's own, so that the envelope's cuts are exercised in every vector
 * whatever the knowledge answers.
 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>

#include "motion_chain.h"
#include "rb_engine.h"
#include "rb_kb_image.h"
#include "vectors.h"

#define DEFAULT_N 10000u
#define RESET_EVERY 97u /* now and then start from a clean hysteresis state */

static uint32_t fnv(uint32_t h, const char *s)
{
    for (uint32_t i = 0; s[i] != '\0' && i < 4096u; i++) {
        h = (h ^ (uint8_t)s[i]) * 16777619u;
    }
    return h;
}

static rb_engine_t eng;
static rb_snapshot_t snap;
static rb_output_t out;
static motion_chain_t chain;

static int motion_fields(char *line, size_t size, rb_status_t st)
{
    const rb_envelope_t *e = &chain.env;
    return snprintf(line, size, " || %d %" PRId32 " %" PRId32 " %" PRId32 " %" PRId32 " %" PRId32 " %" PRId32
                    " %u %u %" PRId32 " %u", (int)st, chain.tw.fwd, chain.tw.right, chain.tw.jog, chain.wheel[0],
                    chain.wheel[1], chain.wheel[2], (unsigned)e->limited, (unsigned)e->worst_obj, e->worst_cut,
                    (unsigned)e->n_near);
}

int main(int argc, char **argv)
{
    uint32_t n = DEFAULT_N;
    if (argc > 1 && argv[1] != NULL) {
        n = (uint32_t)strtoul(argv[1], NULL, 10);
    }
#if BX_BOUND_IMAGE
    /* the Cortex-M4 side runs the tables bound from the knowledge image,
     * the host side the compiled-in ones: equal outputs show the image
     * path bit-exact on the target too (docs/knowledge-image.md) */
    static rb_kb_image_t img;
    if (rb_kb_bind(rb_kb_default_image, rb_kb_default_image_len, &img) != RB_OK) {
        printf("bitexact_main.c:%d: error: rb_kb_bind failed\n", __LINE__);
        return 1;
    }
    const rb_kb_t *kb = &img.kb;
#else
    const rb_kb_t *kb = &rb_kb;
#endif
    if (rb_engine_init(&eng, kb) != RB_OK || motion_chain_init(&chain) != RB_OK) {
        printf("bitexact_main.c:%d: error: rb_engine_init or motion_chain_init failed\n", __LINE__);
        return 1;
    }
    printf("robutt bit-exact vectors kb=%s n=%" PRIu32 " edge=%" PRIu32 "\n", RB_KB_NAME, n,
           vec_n_edge(kb));
    uint32_t h = 2166136261u;
    uint32_t errors = 0;
    char line[768];
    for (uint32_t i = 0; i < n; i++) {
        if (i % RESET_EVERY == 0u) {
            (void)rb_engine_reset(&eng);
        }
        vec_make(kb, i, &snap);
        rb_status_t st = rb_engine_step(&eng, &snap, &out);
        if (st != RB_OK && st != RB_DEFAULTED) {
            errors++;
        }
        int len = snprintf(line, sizeof line, "%" PRIu32 " %d %u |", i, (int)st, (unsigned)snap.count);
        for (uint16_t o = 0; o < RB_KB_N_OUTPUTS && len > 0 && (size_t)len < sizeof line; o++) {
            len += snprintf(line + len, sizeof line - (size_t)len, " %" PRId32 "/%u", out.value[o],
                            (unsigned)out.out_status[o]);
        }
        for (uint16_t b = 0; b < RB_KB_N_BEHAVIOURS && len > 0 && (size_t)len < sizeof line; b++) {
            len += snprintf(line + len, sizeof line - (size_t)len, " %u/%u",
                            (unsigned)out.activation[b], (unsigned)out.active[b]);
        }
        if (len > 0 && (size_t)len < sizeof line) {
            len += snprintf(line + len, sizeof line - (size_t)len, " | %u", (unsigned)out.rules_evaluated);
        }
        rb_status_t mst = motion_chain_step(&chain, &snap, out.value[RB_KB_ROLE_SPEED],
                                            out.value[RB_KB_ROLE_DIRECTION], out.value[RB_KB_ROLE_ROTATION]);
        if (len > 0 && (size_t)len < sizeof line) {
            len += motion_fields(line + len, sizeof line - (size_t)len, mst);
        }
        /* up to 1500 mm/s (within MARMOT's wheel limit in every direction)
         * in one of 5760 directions, from the vector's index */
        uint32_t x = (i + 1u) * 2654435761u;
        mst = motion_chain_step(&chain, &snap, (int32_t)((x >> 8) % 24000u), (int32_t)(x % 5760u), 0);
        if (len > 0 && (size_t)len < sizeof line) {
            (void)motion_fields(line + len, sizeof line - (size_t)len, mst);
        }
        puts(line);
        h = fnv(h, line);
    }
    printf("vectors=%" PRIu32 " rejected=%" PRIu32 " hash=%08" PRIx32 "\n", n, errors, h);
    return 0;
}
