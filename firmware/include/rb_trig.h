/*
 * rb_trig.h - fixed-point sine and cosine without floating point.
 *
 * Angles are degrees in Q4 (rb_fixed.h), any int32_t value (taken modulo
 * 360 deg). Results are Q15 with 1.0 = 32768 (RB_Q15_ONE), in an int32_t so
 * that +1.0 and -1.0 are both exact.
 *
 * Method: a const quarter-wave table of sin at every whole degree
 * (91 entries, rounded from the exact value), with linear interpolation
 * over the 16 Q4 steps in between. Error against the exact value is at
 * most 2 LSB (6.1e-5); tests/motion checks it against libm over all
 * 5760 Q4 angles of a turn. Exact at 0, 90, 180, 270 deg.
 */
#ifndef RB_TRIG_H
#define RB_TRIG_H

#include <stdint.h>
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

#endif /* RB_TRIG_H */
