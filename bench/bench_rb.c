/*
 * bench_rb.c - Robutt's inference step, timed on the host.
 *
 *   bench_rb time N_OBSTACLES        ns/step: median over batches of warm steps
 *   bench_rb count N_OBSTACLES STEPS run STEPS steps for valgrind --tool=callgrind
 *                                    --toggle-collect=rb_engine_step
 *   bench_rb envcount N_OBSTACLES STEPS  the same, each step followed by the
 *                                    motion chain with the safety envelope
 *                                    (tests/target/motion_chain.c; built with
 *                                    -DBENCH_ENVELOPE), for callgrind on
 *                                    rb_envelope_command + rb_envelope_output
 *
 * 256 environments (envgen.h) are prepared first; the steps cycle through
 * them, so the figures include the work of changing inputs but no I/O.
 * Prints "ns_per_step rules_evaluated_mean status_ok_fraction".
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "envgen.h"
#include "rb_engine.h"
#include "rb_kb_image.h"
#ifdef BENCH_ENVELOPE
#include "motion_chain.h"
static motion_chain_t chain;
#endif

#define N_ENVS 256
#define BATCHES 101
#define STEPS_PER_BATCH 2048

static rb_engine_t eng;
static rb_snapshot_t snaps[N_ENVS];
static rb_output_t out;
static double batch_ns[BATCHES];

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : (x > y ? 1 : 0);
}

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    if (argc < 3 || (strcmp(argv[1], "time") != 0 && strcmp(argv[1], "count") != 0 &&
                     strcmp(argv[1], "envcount") != 0)) {
        fprintf(stderr, "usage: bench_rb time N_OBSTACLES | bench_rb count|envcount N_OBSTACLES STEPS\n");
        return 2;
    }
    int n_obs = atoi(argv[2]);
    if (n_obs < 0 || n_obs + 1 > RB_KB_MAX_OBJECTS) {
        fprintf(stderr, "bench/bench_rb.c:%d: error: %d obstacles: the KB allows %d objects\n", __LINE__, n_obs,
                RB_KB_MAX_OBJECTS);
        return 2;
    }
#ifdef BENCH_IMAGE
    /* the tables bound from the knowledge image, as the firmware and
     * robutt-sim run them (bench/run.py builds this way) */
    static rb_kb_image_t img;
    if (rb_kb_bind(rb_kb_default_image, rb_kb_default_image_len, &img) != RB_OK) {
        fprintf(stderr, "bench/bench_rb.c:%d: error: rb_kb_bind failed\n", __LINE__);
        return 1;
    }
    const rb_kb_t *kb = &img.kb;
#else
    const rb_kb_t *kb = &rb_kb; /* the compiled-in struct tables */
#endif
    if (rb_engine_init(&eng, kb) != RB_OK) {
        fprintf(stderr, "bench/bench_rb.c:%d: error: rb_engine_init failed\n", __LINE__);
        return 1;
    }
    envgen_t g = {12345u};
    rbx_obj_t objs[RB_KB_MAX_OBJECTS];
    for (int e = 0; e < N_ENVS; e++) {
        int n = envgen_env(&g, n_obs, objs);
        snaps[e].count = (uint16_t)n;
        snaps[e].seq = (uint32_t)e;
        for (int k = 0; k < n; k++) {
            snaps[e].obj[k].cls = objs[k].cls;
            snaps[e].obj[k].distance = objs[k].distance;
            snaps[e].obj[k].heading = objs[k].heading;
            snaps[e].obj[k].radius = objs[k].radius;
        }
    }
    unsigned long rules = 0, ok = 0, steps = 0;
#ifdef BENCH_ENVELOPE
    if (strcmp(argv[1], "envcount") == 0) {
        long n_steps = argc > 3 ? atol(argv[3]) : 1000;
        unsigned long limited = 0, near = 0;
        if (motion_chain_init(&chain) != RB_OK) {
            fprintf(stderr, "bench/bench_rb.c:%d: error: motion_chain_init failed\n", __LINE__);
            return 1;
        }
        for (long s = 0; s < n_steps; s++) {
            const rb_snapshot_t *sn = &snaps[s % N_ENVS];
            rb_status_t st = rb_engine_step(&eng, sn, &out);
            (void)motion_chain_step(&chain, sn, out.value[RB_KB_ROLE_SPEED], out.value[RB_KB_ROLE_DIRECTION],
                                    out.value[RB_KB_ROLE_ROTATION]);
            limited += chain.env.limited;
            near += chain.env.n_near;
            ok += st == RB_OK;
            steps++;
        }
        printf("%ld %.3f %.3f\n", n_steps, (double)limited / (double)steps, (double)near / (double)steps);
        return 0;
    }
#endif
    if (strcmp(argv[1], "count") == 0) {
        long n_steps = argc > 3 ? atol(argv[3]) : 1000;
        for (long s = 0; s < n_steps; s++) {
            rb_status_t st = rb_engine_step(&eng, &snaps[s % N_ENVS], &out);
            rules += out.rules_evaluated;
            ok += st == RB_OK;
            steps++;
        }
        printf("%ld %.3f %.3f\n", n_steps, (double)rules / (double)steps, (double)ok / (double)steps);
        return 0;
    }
    for (int w = 0; w < 4 * N_ENVS; w++) { /* warm caches and branch predictors */
        (void)rb_engine_step(&eng, &snaps[w % N_ENVS], &out);
    }
    for (int b = 0; b < BATCHES; b++) {
        double t0 = now_ns();
        for (int s = 0; s < STEPS_PER_BATCH; s++) {
            rb_status_t st = rb_engine_step(&eng, &snaps[s % N_ENVS], &out);
            rules += out.rules_evaluated;
            ok += st == RB_OK;
        }
        batch_ns[b] = (now_ns() - t0) / STEPS_PER_BATCH;
        steps += STEPS_PER_BATCH;
    }
    qsort(batch_ns, BATCHES, sizeof batch_ns[0], cmp_double);
    printf("%.1f %.3f %.3f\n", batch_ns[BATCHES / 2], (double)rules / (double)steps, (double)ok / (double)steps);
    return 0;
}
