/*
 * envgen.h - the benchmark's environments: a target anywhere within 4.5 m
 * and N obstacles spread around the robot (the cross-check's distribution),
 * from a fixed seed so that every engine sees the same steps. Q4 values.
 */
#ifndef ENVGEN_H
#define ENVGEN_H

#include <stdint.h>

#include "rbx.h"

typedef struct {
    uint64_t s;
} envgen_t;

static inline uint64_t envgen_next(envgen_t *g)
{
    uint64_t z = (g->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static inline int32_t envgen_q4(envgen_t *g, double lo, double hi)
{
    double v = lo + (hi - lo) * (double)(envgen_next(g) >> 11) / 9007199254740992.0;
    double r = v >= 0 ? (double)(int64_t)(v * 16 + 0.5) : -(double)(int64_t)(-v * 16 + 0.5);
    return (int32_t)r;
}

/* objs[0] is the target (class 0), objs[1..n] obstacles (class 1). */
static inline int envgen_env(envgen_t *g, int n_obstacles, rbx_obj_t *objs)
{
    objs[0].cls = 0;
    objs[0].distance = envgen_q4(g, 0, 4500);
    objs[0].heading = envgen_q4(g, 0, 360);
    objs[0].radius = 5 * 16;
    for (int k = 1; k <= n_obstacles; k++) {
        objs[k].cls = 1;
        objs[k].distance = envgen_q4(g, 0, 3000);
        objs[k].heading = envgen_q4(g, -180, 540);
        objs[k].radius = envgen_q4(g, 0, 300);
    }
    return n_obstacles + 1;
}

#endif /* ENVGEN_H */
