/*
 * rb_trig.c - Q15 sine / cosine from a quarter-wave table (see rb_trig.h).
 */
#include "rb_trig.h"

#include <stddef.h>

#define QUARTER ((int32_t)(90 * 16))

/* sin(i deg) * 32768, rounded to nearest, i = 0..90 (computed with
 * round(math.sin(math.radians(i)) * 32768); checked by tests/motion), and
 * 90 deg once more (rb_trig.h). */
const int32_t rb_trig_quarter[92] = {
    0, 572, 1144, 1715, 2286, 2856, 3425, 3993,
    4560, 5126, 5690, 6252, 6813, 7371, 7927, 8481,
    9032, 9580, 10126, 10668, 11207, 11743, 12275, 12803,
    13328, 13848, 14365, 14876, 15384, 15886, 16384, 16877,
    17364, 17847, 18324, 18795, 19261, 19720, 20174, 20622,
    21063, 21498, 21926, 22348, 22763, 23170, 23571, 23965,
    24351, 24730, 25102, 25466, 25822, 26170, 26510, 26842,
    27166, 27482, 27789, 28088, 28378, 28660, 28932, 29197,
    29452, 29698, 29935, 30163, 30382, 30592, 30792, 30983,
    31164, 31336, 31499, 31651, 31795, 31928, 32052, 32166,
    32270, 32365, 32449, 32524, 32588, 32643, 32688, 32723,
    32748, 32763, 32768, 32768,
};

int32_t rb_trig_wrap(int32_t deg_q4)
{
    if ((uint32_t)deg_q4 < (uint32_t)RB_TRIG_TURN) {
        return deg_q4; /* already in [0, 360): the usual case, no division */
    }
    int32_t a = deg_q4 % RB_TRIG_TURN; /* C11: sign of the dividend */
    if (a < 0) {
        a += RB_TRIG_TURN;
    }
    return a;
}

int32_t rb_trig_sin(int32_t deg_q4)
{
    int32_t a = rb_trig_wrap(deg_q4);
    int32_t q = a / QUARTER;
    int32_t r = a - q * QUARTER;
    switch (q) {
    case 0:
        return rb_trig_quarter_sin(r);
    case 1:
        return rb_trig_quarter_sin(QUARTER - r);
    case 2:
        return -rb_trig_quarter_sin(r);
    default:
        return -rb_trig_quarter_sin(QUARTER - r);
    }
}

int32_t rb_trig_cos(int32_t deg_q4)
{
    /* cos(x) = sin(x + 90); wrap first so that the addition cannot overflow */
    return rb_trig_sin(rb_trig_wrap(deg_q4) + QUARTER);
}

rb_status_t rb_trig_sincos(int32_t deg_q4, int32_t *sin_q15, int32_t *cos_q15)
{
    if (sin_q15 == NULL || cos_q15 == NULL) {
        return RB_ERR_NULL;
    }
    rb_trig_sincos_inline(deg_q4, sin_q15, cos_q15);
    return RB_OK;
}
