/*
 * rb_defuzz.c - defuzzification, exact for piecewise-linear sets.
 *
 * Centroid: the centroid of the sum of the output sets, each clipped at its
 * aggregated activation h. For a trapezoid (a, b, c, d), r = b - a,
 * f = d - c, L = d - a, the clipped set min(h, mu) has, in closed form,
 *   area   A(h) = h L - h^2 (r + f) / 2
 *   moment M(h) = h L^2 / 2 - h^2 L f / 2 + h^3 (f^2 - r^2) / 6   (about a)
 * so no sampling is needed: integer arithmetic in 64 bits, then a single
 * 32-bit division. Height: the activation-weighted mean of set centres.
 *
 * Circular outputs (phy): every set is unwrapped into the half turn around
 * the mean direction before the mean is taken, so NE + NW gives N, never S.
 * The mean direction is the weighted vector sum of the set centres; the
 * unwrap window is centred on the set whose centre is closest to it, found
 * with dot products of precomputed cos/sin (no trigonometry at run time).
 * Unlike "the heaviest set", this choice does not jump when two distant
 * sets swap places by a rounding error.
 */
#include "rb_engine_internal.h"
#include "rb_q15.h"

#define HALF ((uint64_t)1 << 14)

/* Shift num and den right together until den < 2^bits, then divide with
 * rounding. den > 0. One shift by the excess bit length: the same as
 * shifting a bit at a time, since floor shifts compose. */
static uint32_t div_norm(uint64_t num, uint64_t den, uint8_t bits)
{
    uint32_t len = den == 0u ? 0u : 64u - (uint32_t)__builtin_clzll(den);
    if (len > bits) {
        num >>= len - bits;
        den >>= len - bits;
    }
    uint32_t d = (uint32_t)den;
    if (d == 0u) {
        return 0u;
    }
    return ((uint32_t)num + d / 2u) / d;
}

/* The set of the n whose centre is closest to the direction (vc, vs):
 * the largest dot product, the first of equals. */
static uint8_t closest_set(const rb_outset_t *set, uint8_t n, int64_t vc, int64_t vs)
{
    uint8_t best = 0;
    int64_t best_dot = INT64_MIN;
    for (uint32_t j = 0; j < n; j++) {
        int64_t dot = vc * set[j].cos_q15 + vs * set[j].sin_q15;
        if (dot > best_dot) {
            best_dot = dot;
            best = (uint8_t)j;
        }
    }
    return best;
}

/* window_set's answer when the weighted directions cancel exactly */
#define NO_WINDOW 0xFFu

/* The set whose centre is closest to the weighted mean direction. The
 * mean only needs the sets with weight; the closest centre is sought over
 * every set. NO_WINDOW when the resultant is exactly zero (E and W at
 * equal weight): then every set is equally close, the first (N, say)
 * would win by its place in the file, and the robot would go a way that
 * no rule chose. */
static uint8_t window_set(const rb_outset_t *set, uint8_t n, const uint64_t *weight, const uint8_t *act, uint8_t n_act,
                          uint64_t heaviest)
{
    uint8_t sh = 0;
    if (heaviest >= ((uint64_t)1 << 20)) {
        sh = (uint8_t)(64u - (uint32_t)__builtin_clzll(heaviest) - 20u); /* heaviest >> sh < 2^20 */
    }
    int64_t vc = 0;
    int64_t vs = 0;
    for (uint32_t k = 0; k < n_act; k++) {
        uint8_t j = act[k];
        int64_t w = (int64_t)(weight[k] >> sh);
        vc += w * set[j].cos_q15;
        vs += w * set[j].sin_q15;
    }
    if (vc == 0 && vs == 0) {
        return NO_WINDOW;
    }
    return closest_set(set, n, vc, vs);
}

void rb_defuzz_plan(rb_engine_t *eng)
{
    const rb_kb_t *kb = eng->kb;
    for (uint16_t s = 0; s < kb->n_outsets; s++) {
        eng->own_window[s] = 0u;
    }
    for (uint16_t o = 0; o < kb->n_outvars; o++) {
        const rb_outvar_t *ov = &kb->outvars[o];
        const rb_outset_t *set = &kb->outsets[ov->first_set];
        for (uint8_t j = 0; j < ov->n_sets && ov->circular != 0u; j++) {
            /* alone with weight w >= 1 (heaviest >> sh is), the mean
             * direction is w (cos_j, sin_j): a positive factor changes no
             * dot product's order, so window_set would answer this */
            eng->own_window[ov->first_set + j] = closest_set(set, ov->n_sets, set[j].cos_q15, set[j].sin_q15) == j;
        }
    }
}

/* The weight of set j at activation h > 0: its clipped area (twice it,
 * exactly) under the centroid, h itself for the height method. */
static inline uint64_t set_weight(const rb_outset_t *set, uint64_t h, uint8_t centroid)
{
    if (!centroid) {
        return h;
    }
    uint64_t hh = (h * h + HALF) >> 15;
    uint64_t a2 = 2u * h * (uint64_t)set->len; /* twice the area: exact, no halving */
    uint64_t cut = hh * (uint64_t)set->rf;
    return a2 > cut ? a2 - cut : 0u;
}

/* The moment of set j (weight w, activation h) about base, shifted by
 * `shift` (an unwrapped circular set): twice the clipped set's moment
 * under the centroid, w times its centre for the height method. */
static inline uint64_t set_moment(const rb_outset_t *set, uint64_t h, uint64_t w, int64_t shift, int64_t base,
                                  uint8_t centroid)
{
    if (!centroid) {
        int64_t off = (int64_t)set->centre + shift - base;
        return off > 0 ? (uint64_t)off * w : 0u;
    }
    int64_t L = set->len;
    int64_t f = set->f;
    int64_t off = (int64_t)set->a + shift - base;
    int64_t m2;
    if (set->sym != 0u) {
        /* symmetric (r = f): twice the moment about a is exactly
         * L * weight / 2, and weight is even */
        m2 = L * (int64_t)(w / 2u);
    } else {
        uint64_t hh = (h * h + HALF) >> 15;
        uint64_t hhh = (hh * h + HALF) >> 15;
        /* twice the moment about a, then moved to base */
        m2 = (int64_t)h * L * L - (int64_t)hh * L * f + 2 * (int64_t)hhh * set->c3;
    }
    m2 += off * (int64_t)w;
    return m2 > 0 ? (uint64_t)m2 : 0u;
}

/* A linear output: one pass, moments about the domain's min. */
RB_COLD_PATH uint8_t defuzz_linear(const rb_engine_t *eng, uint16_t o, int32_t *value)
{
    const rb_kb_t *kb = eng->kb;
    const rb_outvar_t *ov = &kb->outvars[o];
    const rb_outset_t *set = &kb->outsets[ov->first_set];
    const rb_q15_t *alpha = &eng->alpha[ov->first_set];
    const uint8_t centroid = ov->defuzz == (uint8_t)RB_DEFUZZ_CENTROID;
    const int64_t base = ov->min;
    rb_q15_t top = 0u;
    uint64_t sum_w = 0u;
    uint64_t sum_m = 0u;
    for (uint32_t j = 0; j < ov->n_sets; j++) {
        const uint64_t h = alpha[j];
        if (h == 0u) {
            continue;
        }
        top = alpha[j] > top ? alpha[j] : top;
        const uint64_t w = set_weight(&set[j], h, centroid);
        if (w == 0u) {
            continue; /* a singleton under the centroid: no area */
        }
        sum_w += w;
        sum_m += set_moment(&set[j], h, w, 0, base, centroid);
    }
    if (top < kb->min_activation || sum_w == 0u) {
        *value = ov->default_value;
        return RB_OUT_DEFAULT;
    }
    /* base + quotient lies within the span: int32 is enough */
    int32_t v = (int32_t)(base + (int64_t)div_norm(sum_m, sum_w, eng->div_bits[o]));
    if (v < ov->min) {
        v = ov->min;
    } else if (v > ov->max) {
        v = ov->max;
    }
    *value = v;
    return RB_OUT_FIRED;
}

/* A circular output: the weights first, then the unwrap window, then the
 * moments of the sets unwrapped into it. */
RB_COLD_PATH uint8_t defuzz_circular(const rb_engine_t *eng, uint16_t o, int32_t *value)
{
    const rb_kb_t *kb = eng->kb;
    const rb_outvar_t *ov = &kb->outvars[o];
    const rb_outset_t *set = &kb->outsets[ov->first_set];
    const rb_q15_t *alpha = &eng->alpha[ov->first_set];
    const int32_t turn = ov->max - ov->min;
    const uint8_t centroid = ov->defuzz == (uint8_t)RB_DEFUZZ_CENTROID;
    /* the sets with weight, in order: act[k] is the set, weight[k] its weight */
    uint64_t weight[RB_CFG_MAX_OUTSETS]; /* n_sets <= n_outsets <= RB_CFG_MAX_OUTSETS */
    uint8_t act[RB_CFG_MAX_OUTSETS];
    uint8_t n_act = 0u;
    rb_q15_t top = 0u;
    uint64_t heaviest = 0u;

    /* pass 1: the weight of every set above 0, and the heaviest one */
    for (uint32_t j = 0; j < ov->n_sets; j++) {
        uint64_t h = alpha[j];
        if (h == 0u) {
            continue;
        }
        if (alpha[j] > top) {
            top = alpha[j];
        }
        const uint64_t w = set_weight(&set[j], h, centroid);
        if (w == 0u) {
            continue; /* a singleton under the centroid: no area */
        }
        heaviest = w > heaviest ? w : heaviest;
        weight[n_act] = w;
        act[n_act] = (uint8_t)j;
        n_act++;
    }
    if (top < kb->min_activation || heaviest == 0u) {
        *value = ov->default_value;
        return RB_OUT_DEFAULT;
    }

    /* one set with weight: the window is its own when its centre is the
     * closest to its own direction (eng->own_window, set at init), which
     * saves the mean's dot products over every set */
    const uint8_t win = n_act == 1u && eng->own_window[ov->first_set + act[0]] != 0u
                            ? act[0]
                            : window_set(set, ov->n_sets, weight, act, n_act, heaviest);
    if (win == NO_WINDOW) {
        /* no mean direction: unsure, so the direction takes its default
         * and the robot stops (rb_engine.c: the speed follows it) */
        *value = ov->default_value;
        return RB_OUT_DEFAULT;
    }
    const int32_t ref = set[win].centre;

    /* pass 2: moments about `base`, a point left of every contribution */
    const int64_t base = (int64_t)ref - turn;
    uint64_t sum_w = 0u;
    uint64_t sum_m = 0u;
    for (uint32_t k = 0; k < n_act; k++) {
        uint8_t j = act[k];
        int64_t shift = 0;
        const int32_t delta = set[j].centre - ref;
        /* |delta| against half a turn: two compares, where delta against
         * both ends took four */
        const uint32_t ad = delta < 0 ? 0u - (uint32_t)delta : (uint32_t)delta;
        if (ad == (uint32_t)(turn / 2)) {
            /* exactly opposite the window: half a turn either way is
             * equally right, so it counts half at each end, which places
             * it at the window's centre. Any one-sided choice would break
             * the mirror symmetry of a symmetric base. */
            sum_w += weight[k];
            sum_m += weight[k] * (uint64_t)((int64_t)ref - base);
            continue;
        }
        if (ad > (uint32_t)(turn / 2)) {
            shift = delta > 0 ? -turn : turn;
        }
        const uint64_t m = set_moment(&set[j], alpha[j], weight[k], shift, base, centroid);
        sum_w += weight[k];
        sum_m += m;
    }
    /* base + quotient lies within two turns: int32 is enough, and 32-bit
     * modulo keeps 64-bit division helpers out of the image */
    int32_t v = (int32_t)(base + (int64_t)div_norm(sum_m, sum_w, eng->div_bits[o]));
    v -= ov->min;
    /* v is within a turn of [0, turn): a turn added or taken, as selects,
     * costs less than a division; % only if that did not do */
    v += v < 0 ? turn : 0;
    v -= v >= turn ? turn : 0;
    if (v < 0 || v >= turn) {
        v %= turn;
        v += v < 0 ? turn : 0;
    }
    *value = v + ov->min;
    return RB_OUT_FIRED;
}

/* defuzz_linear and defuzz_circular are kept out of line (RB_COLD_PATH
 * is gcc's noinline): inlined here, every output paid the circular one's
 * register saves (make bench-target and make bench, 2026-12-17: 22 to 41
 * Cortex-M4 instructions a step, for 64 B of flash). */
uint8_t rb_defuzz_output(const rb_engine_t *eng, uint16_t o, int32_t *value)
{
    return eng->kb->outvars[o].circular != 0u ? defuzz_circular(eng, o, value) : defuzz_linear(eng, o, value);
}
