/*
 * rb_trig.h - fixed-point sine and cosine without floating point.
 *
 * Angles are degrees in Q4 (rb_fixed.h), any int32_t value (taken modulo
 * 360 deg). Results are Q15 with 1.0 = 32768 (RB_Q15_ONE), in an int32_t so
 * that +1.0 and -1.0 are both exact.
 *
 * Method: a const quarter-wave table of sin at every whole degree
 * (91 entries, rounded from the exact value, and 90 deg once more), with
 * linear interpolation over the 16 Q4 steps in between. Error against the
 * exact value is at most 2 LSB (6.1e-5); tests/motion checks it against libm over all
 * 5760 Q4 angles of a turn. Exact at 0, 90, 180, 270 deg.
 */
#ifndef RB_TRIG_H
#define RB_TRIG_H

#include <stdint.h>
#include "rb_inline.h"
#include "rb_status.h"

#define RB_TRIG_ONE ((int32_t)32768)     /* 1.0 in the Q15 results */
#define RB_TRIG_TURN ((int32_t)(360 * 16)) /* one turn in deg Q4 */

/* sin(deg_q4) in Q15. Never fails. */
int32_t rb_trig_sin(int32_t deg_q4);

/* cos(deg_q4) in Q15. Never fails. */
int32_t rb_trig_cos(int32_t deg_q4);

/* Both at once. RB_ERR_NULL if an output pointer is NULL. */
rb_status_t rb_trig_sincos(int32_t deg_q4, int32_t *sin_q15, int32_t *cos_q15);

/* deg_q4 reduced into [0, RB_TRIG_TURN). Never fails. */
int32_t rb_trig_wrap(int32_t deg_q4);

/* ---- Inline forms, for loops that run them once per object -------------
 * The call costs about as much as the work (the safety envelope takes a
 * sine and a cosine for every near obstacle), so they are always inlined
 * (RB_HOT_INLINE). */

/* The quarter-wave table (rb_trig.c): sin(i deg) in Q15 for i = 0..90, and
 * 90 deg once more, a zero slope past the end (no branch at 90 deg). */
extern const int32_t rb_trig_quarter[92];

/* sin over the first quadrant, a in [0, 90 deg] (Q4): the table
 * interpolated. It is non-decreasing, so the difference is >= 0 and the
 * rounding exact. */
RB_HOT_INLINE int32_t rb_trig_quarter_sin(int32_t a)
{
    const int32_t *t = &rb_trig_quarter[a >> 4];
    return t[0] + (((t[1] - t[0]) * (a & 15) + 8) >> 4);
}

/* rb_trig_sincos without the pointer checks (both must be valid): one
 * reduction and two table reads for both, bit for bit what rb_trig_sin
 * and rb_trig_cos give (cos(x) = sin(x + 90): the next quadrant, same
 * remainder). */
RB_HOT_INLINE void rb_trig_sincos_inline(int32_t deg_q4, int32_t *sin_q15, int32_t *cos_q15)
{
    int32_t a = (uint32_t)deg_q4 < (uint32_t)RB_TRIG_TURN ? deg_q4 : rb_trig_wrap(deg_q4);
    int32_t q = a / (90 * 16);
    int32_t r = a - q * (90 * 16);
    int32_t up = rb_trig_quarter_sin(r);              /* sin of the remainder */
    int32_t down = rb_trig_quarter_sin(90 * 16 - r);  /* its cosine */
    /* quadrant q: (up, down), (down, -up), (-up, -down), (-down, up) */
    int32_t s = up, c = down;
    if ((q & 1) != 0) {
        s = down;
        c = -up;
    }
    if ((q & 2) != 0) {
        s = -s;
        c = -c;
    }
    *sin_q15 = s;
    *cos_q15 = c;
}

#endif /* RB_TRIG_H */
