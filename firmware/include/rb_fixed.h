/*
 * rb_fixed.h - the fixed-point conventions of the whole runtime.
 *
 * Crisp quantities (mm, deg, mm/s, deg/s) are int32_t in Q4: value * 16.
 * One sixteenth of a millimetre or degree is finer than any sensor the
 * engine will see, and Q4 keeps a 4 km distance inside 2^16 * 16.
 *
 * Degrees of truth are rb_q15_t: 0 .. RB_Q15_ONE (= 32768 = 1.0). One is
 * representable exactly so that shoulders and NOT(0) are exact.
 */
#ifndef RB_FIXED_H
#define RB_FIXED_H

#include <stdint.h>

#define RB_FRAC_BITS 4
#define RB_FIXED_ONE ((int32_t)1 << RB_FRAC_BITS)
#define RB_Q15_SHIFT 15
#define RB_Q15_ONE ((uint16_t)32768u)

typedef uint16_t rb_q15_t;

/* Convert whole units to Q4 (compile-time constants only). */
#define RB_FX(units) ((int32_t)(units) * RB_FIXED_ONE)

#endif /* RB_FIXED_H */
