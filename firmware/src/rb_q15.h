/*
 * rb_q15.h - degree-of-truth arithmetic in Q15 (1.0 = 32768), private to the
 * engine. The T-norms and T-conorms of paper section IV:
 *   T-norm:   min(x, y) | x * y | max(x + y - 1, 0)
 *   T-conorm: max(x, y) | x + y - x * y | min(x + y, 1)
 * Products round to nearest, so x * 1 == x and x * 0 == 0 exactly.
 */
#ifndef RB_Q15_H
#define RB_Q15_H

#include <stdint.h>
#include "rb_fixed.h"
#include "rb_kb_format.h"

static inline rb_q15_t rb_q15_mul(rb_q15_t a, rb_q15_t b)
{
    return (rb_q15_t)(((uint32_t)a * (uint32_t)b + (1u << 14)) >> RB_Q15_SHIFT);
}

static inline rb_q15_t rb_q15_min(rb_q15_t a, rb_q15_t b) { return a < b ? a : b; }
static inline rb_q15_t rb_q15_max(rb_q15_t a, rb_q15_t b) { return a > b ? a : b; }

static inline rb_q15_t rb_q15_tnorm(uint8_t op, rb_q15_t a, rb_q15_t b)
{
    if (op == (uint8_t)RB_TNORM_MIN) {
        return rb_q15_min(a, b);
    }
    if (op == (uint8_t)RB_TNORM_PRODUCT) {
        return rb_q15_mul(a, b);
    }
    /* Lukasiewicz: a + b - 1, floored at 0 */
    uint32_t s = (uint32_t)a + (uint32_t)b;
    return (rb_q15_t)(s > RB_Q15_ONE ? s - RB_Q15_ONE : 0u);
}

static inline rb_q15_t rb_q15_tconorm(uint8_t op, rb_q15_t a, rb_q15_t b)
{
    if (op == (uint8_t)RB_TCONORM_MAX) {
        return rb_q15_max(a, b);
    }
    if (op == (uint8_t)RB_TCONORM_PROBSUM) {
        return (rb_q15_t)((uint32_t)a + (uint32_t)b - (uint32_t)rb_q15_mul(a, b));
    }
    /* bounded sum: min(a + b, 1) */
    uint32_t s = (uint32_t)a + (uint32_t)b;
    return (rb_q15_t)(s < RB_Q15_ONE ? s : RB_Q15_ONE);
}

#endif /* RB_Q15_H */
