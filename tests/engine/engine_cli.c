/*
 * engine_cli.c - a line-oriented driver of rb_engine_step for the agreement
 * tests (tests/engine/test_agreement.py) and the benchmark.
 *
 * stdin, one environment per line, Q4 integers:
 *   count cls distance heading radius [cls distance heading radius ...]
 * stdout, one line per environment:
 *   status value0 .. valueN-1 out_status0 .. activation0 .. active0 .. rules_evaluated
 * With RB_CFG_TRACE, the rule strengths follow after a '|'.
 * Lines that do not parse are answered with "parse-error" (the tests send
 * none; the driver must still never read past its buffers).
 * --image FILE: the tables come from a knowledge image bound with
 * rb_kb_bind (tests/kbimage: the same bits as the compiled-in rb_kb).
 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rb_engine.h"
#include "rb_kb_image.h"

static rb_engine_t eng;
static rb_snapshot_t snap;
static rb_output_t out;

static int read_env(FILE *in, int *eof)
{
    long count;
    *eof = 0;
    if (fscanf(in, "%ld", &count) != 1) {
        *eof = 1;
        return 0;
    }
    if (count < 0 || count > RB_CFG_MAX_OBJECTS + 1) {
        return 0;
    }
    snap.count = (uint16_t)count;
    for (long k = 0; k < count; k++) {
        long c, d, h, r;
        if (fscanf(in, "%ld %ld %ld %ld", &c, &d, &h, &r) != 4) {
            return 0;
        }
        if (k < RB_CFG_MAX_OBJECTS) {
            snap.obj[k].cls = (uint8_t)c;
            snap.obj[k].distance = (int32_t)d;
            snap.obj[k].heading = (int32_t)h;
            snap.obj[k].radius = (int32_t)r;
        }
    }
    return 1;
}

static _Alignas(8) uint8_t image[1u << 20];
static rb_kb_image_t bound;

int main(int argc, char **argv)
{
    int stateful = 0;
    const rb_kb_t *kb = &rb_kb;
    for (int a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--stateful") == 0) {
            stateful = 1;
        } else if (strcmp(argv[a], "--image") == 0 && a + 1 < argc) {
            FILE *f = fopen(argv[++a], "rb");
            size_t n = f != NULL ? fread(image, 1, sizeof image, f) : 0u;
            rb_status_t st = rb_kb_bind(image, (uint32_t)n, &bound);
            if (f != NULL) {
                fclose(f);
            }
            if (st != RB_OK) {
                fprintf(stderr, "%s: error: %s (%u)\n", argv[a], rb_kb_image_strerror(st),
                        (unsigned)rb_engine_maximum(st));
                return 2;
            }
            kb = &bound.kb;
        }
    }
    if (rb_engine_init(&eng, kb) != RB_OK) {
        fprintf(stderr, "engine_cli: rb_engine_init failed\n");
        return 1;
    }
    for (;;) {
        int eof;
        if (!read_env(stdin, &eof)) {
            if (eof) {
                break;
            }
            printf("parse-error\n");
            return 1;
        }
        if (!stateful) {
            (void)rb_engine_reset(&eng);
        }
        rb_status_t st = rb_engine_step(&eng, &snap, &out);
        printf("%d", (int)st);
        for (int o = 0; o < kb->n_outvars; o++) {
            printf(" %" PRId32, out.value[o]);
        }
        for (int o = 0; o < kb->n_outvars; o++) {
            printf(" %u", (unsigned)out.out_status[o]);
        }
        for (int b = 0; b < kb->n_behaviours; b++) {
            printf(" %u", (unsigned)out.activation[b]);
        }
        for (int b = 0; b < kb->n_behaviours; b++) {
            printf(" %u", (unsigned)out.active[b]);
        }
        printf(" %u", (unsigned)out.rules_evaluated);
#if RB_CFG_TRACE
        printf(" |");
        for (int r = 0; r < kb->n_rules; r++) {
            printf(" %u", (unsigned)out.rule_strength[r]);
        }
#endif
        printf("\n");
    }
    return 0;
}
