/*
 * rb_envelope.c - the safety envelope (rb_envelope.h, docs/safety.md).
 *
 * Rounding: every quantity is rounded in the direction that keeps the
 * robot farther from an obstacle: gaps down, the latency's way up, caps
 * down (isqrt floors, K is rounded up by the generator), approach speeds
 * up (by the bound of rb_trig's error), cuts away from zero.
 */
#include "rb_envelope.h"

#include <stddef.h>

#include "rb_inline.h"
#include "rb_trig.h"

#if RB_CFG_MAX_CLASSES > 32
#error "rb_envelope_cfg_t.classes holds 32 object classes"
#endif

/* RB_HOT_INLINE (rb_inline.h): a helper of a few instructions that each
 * near obstacle runs, and that gcc keeps out of line at -Os: the call
 * costs more than the work. RB_COLD_PATH: a loop over the near obstacles
 * in a function of its own, so that its values stay in registers (inlined
 * into rb_envelope_prepare they were spilled to the stack, about 10
 * instructions per obstacle more; make bench-target, 2026-12-17). */

/* floor(sqrt(v)) by Newton's method. From any start x > 0 the first
 * integer step lands at or above the floor of the root, and from there the
 * iterates fall monotonically to it; a start near the root (guess: the
 * previous step's, 0 for none) takes two or three steps, 2^ceil(bits / 2)
 * at most six. The bound of 24 steps covers any start below 2^16; were it
 * ever reached, the bitwise method below gives the floor. */
static uint32_t isqrt_bitwise(uint32_t v)
{
    uint32_t r = 0u;
    uint32_t bit = 1u << 30;
    while (bit > v) {
        bit >>= 2;
    }
    while (bit != 0u) {
        if (v >= r + bit) {
            v -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    return r;
}

static uint32_t isqrt32(uint32_t v, uint32_t guess)
{
    if (v < 2u) {
        return v;
    }
    uint32_t x = guess;
    if (x == 0u || x > 65535u) {
        /* 2^ceil(bits / 2) >= sqrt(v), bits the bit length of v >= 2 (one
         * instruction on the Cortex-M4; gcc and clang build the runtime) */
        uint32_t bits = 32u - (uint32_t)__builtin_clz(v);
        x = bits >= 31u ? 65535u : (uint32_t)1u << ((bits + 1u) >> 1);
    }
    uint32_t q = v / x;
    x = (x >> 1) + (q >> 1) + (x & q & 1u); /* (x + q) / 2 without overflow: now >= floor(sqrt(v)) */
    if (x > 65535u) {
        x = 65535u; /* sqrt(2^32 - 1) < 65536: still at or above the floor */
    }
    for (uint32_t i = 0u; i < 24u; i++) {
        uint32_t y = (x + v / x) >> 1;
        if (y >= x) {
            return x;
        }
        x = y;
    }
    return isqrt_bitwise(v);
}

static uint32_t mag(int32_t v)
{
    return v < 0 ? (uint32_t)0u - (uint32_t)v : (uint32_t)v;
}

/* ceil(speed * T) in mm Q4 for a speed in mm/s Q4, >= 0. */
static int32_t way_in_period(const rb_robot_t *robot, int32_t speed)
{
    if (speed <= 0) {
        return 0;
    }
    return (int32_t)(((uint32_t)speed * robot->control_period_ms + 999u) / 1000u);
}

/* Upper bound of the true approach speed of (f, r) along n: the Q15
 * product rounded up, + the trig error rounded up (2 LSB per component of
 * u: 2 (|f| + |r|) / 32768). 0 for (0, 0), so a robot at rest is never
 * "limited". */
RB_HOT_INLINE int32_t trig_error(int32_t f, int32_t r)
{
    return (int32_t)((mag(f) + mag(r) + 16383u) >> 14);
}

/* ceil(p / 32768) for |p| < 2^33 (|f|, |r| < 2^17 times a Q15 unit
 * vector), shifting only a non-negative value (portable C, no branch):
 * the bias 2^33 is a multiple of 32768, taken off again after the shift */
static int32_t ceil_q15(int64_t p)
{
    return (int32_t)(((p + 32767 + ((int64_t)1 << 33)) >> 15) - ((int64_t)1 << 18));
}

static int32_t approach_e(int32_t f, int32_t r, int32_t err, const rb_envelope_near_t *n)
{
    return ceil_q15((int64_t)f * n->ux + (int64_t)r * n->uy) + err;
}

/* cut * u / 32768, rounded away from zero. */
static int32_t away(int32_t cut, int32_t u)
{
    int64_t p = (int64_t)cut * u;
    return p >= 0 ? (int32_t)((p + 32767) >> 15) : -(int32_t)((32767 - p) >> 15);
}

/* v * q / 32768 towards zero, 0 <= q < 32768. */
static int32_t shrink(int32_t v, uint32_t q)
{
    uint32_t m = (uint32_t)(((uint64_t)mag(v) * q) >> 15);
    return v < 0 ? -(int32_t)m : (int32_t)m;
}

int32_t rb_envelope_cap(const rb_robot_t *robot, int32_t gap_q4)
{
    if (robot == NULL || gap_q4 <= 0) {
        return 0;
    }
    const rb_envelope_cfg_t *c = &robot->envelope;
    uint32_t k = (uint32_t)c->brake;
    /* rb_envelope_prepare only keeps gaps below its reach, for which this
     * fits (the generator checks (K + 2 vmax)^2 + 2A < 2^32); a larger gap
     * saturates, which only the tests ask for */
    uint32_t g = (uint32_t)gap_q4;
    uint32_t gmax = (0xFFFFFFFFu - k * k) / (uint32_t)c->brake2;
    return (int32_t)(isqrt32(k * k + (uint32_t)c->brake2 * (g < gmax ? g : gmax), 0u) - k);
}

rb_status_t rb_envelope_init(rb_envelope_t *e, const rb_robot_t *robot)
{
    if (e == NULL || robot == NULL) {
        return RB_ERR_NULL;
    }
    const rb_envelope_cfg_t *c = &robot->envelope;
    if (robot->format != RB_ROBOT_FORMAT_VERSION || robot->control_period_ms == 0u || c->brake <= 0 ||
        c->brake2 <= 0 || c->vmax <= 0 || c->vmax > 65535 || c->reserve < 0) {
        return RB_ERR_KB;
    }
    e->robot = robot;
    e->enabled = c->enabled != 0u ? 1u : 0u;
    e->limited = 0u;
    e->n_near = 0u;
    e->vlim = 0;
    e->worst_obj = 0u;
    e->moving_over = 0u;
    e->reserved = 0u;
    e->worst_cut = 0;
    e->limited_steps = 0u;
    return RB_OK;
}

rb_status_t rb_envelope_enable(rb_envelope_t *e, uint8_t on)
{
    if (e == NULL) {
        return RB_ERR_NULL;
    }
    e->enabled = on != 0u ? 1u : 0u;
    e->n_near = 0u;
    return RB_OK;
}

static int exceeds_first(const rb_robot_t *robot, rb_envelope_near_t *n, int32_t w);
RB_HOT_INLINE int exceeds(const rb_robot_t *robot, rb_envelope_near_t *n, int32_t w);

/* 1 if o may bind: x = distance - radius - reserve < reach (lim = reach +
 * reserve), and its class is an obstacle. */
RB_HOT_INLINE int is_near(const rb_object_t *o, int32_t lim, uint32_t classes)
{
    if (o->distance - o->radius >= lim) {
        return 0;
    }
    uint32_t cl = o->cls;
    return cl < RB_CFG_MAX_CLASSES && ((classes >> cl) & 1u) != 0u;
}

/* Each near obstacle's line of sight and usable gap. */
RB_COLD_PATH void near_sight(rb_envelope_near_t *nr, const rb_envelope_near_t *end, const rb_object_t *obj,
                            int32_t reserve)
{
    for (; nr != end; nr++) {
        const rb_object_t *o = &obj[nr->obj];
        rb_trig_sincos_inline(o->heading, &nr->uy, &nr->ux);
        nr->reserved = 0u;
        int32_t x = o->distance - o->radius - reserve;
        nr->gap = x;
        nr->cap = -(int32_t)(x > 0); /* -1: not known yet; 0: inside the reserve */
    }
}

/* The gaps less the way the robot goes towards each obstacle in the
 * period before the command acts (moving, not (0, 0)); 1 if that motion
 * exceeds a cap. */
RB_COLD_PATH uint32_t near_moving(const rb_robot_t *robot, rb_envelope_near_t *nr, const rb_envelope_near_t *end,
                                 const rb_twist_t *moving)
{
    int32_t mf = moving->fwd, mr = moving->right;
    int32_t merr = trig_error(mf, mr);
    uint32_t over = 0u;
    for (; nr != end; nr++) {
        int32_t w = approach_e(mf, mr, merr, nr);
        if (w > 0) {
            int32_t x = nr->gap - way_in_period(robot, w);
            nr->gap = x;
            nr->cap = -(int32_t)(x > 0);
            over |= (uint32_t)exceeds(robot, nr, w);
        }
    }
    return over;
}

static int twist_ok(const rb_robot_t *robot, const rb_twist_t *t)
{
    return mag(t->fwd) <= (uint32_t)robot->max_speed && mag(t->right) <= (uint32_t)robot->max_speed;
}

rb_status_t rb_envelope_prepare(rb_envelope_t *e, const rb_snapshot_t *snap, const rb_twist_t *moving,
                                const rb_twist_t *target)
{
    if (e == NULL || snap == NULL || moving == NULL || target == NULL || e->robot == NULL) {
        return RB_ERR_NULL;
    }
    e->limited = 0u;
    e->worst_cut = 0;
    e->worst_obj = 0u;
    e->n_near = 0u;
    e->moving_over = 0u;
    if (e->enabled == 0u) {
        return RB_OK;
    }
    const rb_robot_t *robot = e->robot;
    const rb_envelope_cfg_t *c = &robot->envelope;
    if (!twist_ok(robot, moving) || !twist_ok(robot, target) || snap->count > RB_CFG_MAX_OBJECTS) {
        e->vlim = 0;
        return RB_ERR_ARG;
    }
    /* the fastest twist of this step: squares fit 32 bits since each
     * component is within max_speed and 2 max_speed^2 <= vmax^2 < 2^32 */
    uint32_t m2 = mag(moving->fwd) * mag(moving->fwd) + mag(moving->right) * mag(moving->right);
    uint32_t t2 = mag(target->fwd) * mag(target->fwd) + mag(target->right) * mag(target->right);
    /* + room for the ramp's rounding, one LSB per period over many periods
     * when robutt-sim runs a time slice of several periods */
    int32_t v = (int32_t)isqrt32(m2 > t2 ? m2 : t2, e->vlim > 64 ? (uint32_t)e->vlim - 64u : 0u) + 64;
    e->vlim = v;
    /* an obstacle whose usable gap is at least D(vr) cannot bind: its cap is
     * at least vr, above any approach (plus error) of a twist within vlim */
    uint32_t vr = (uint32_t)v + ((uint32_t)v >> 13) + 2u;
    uint32_t k = (uint32_t)c->brake;
    uint32_t a = (uint32_t)c->brake2;
    int32_t reach = way_in_period(robot, (int32_t)vr) + (int32_t)((vr * vr + 2u * k * vr + a - 1u) / a);
    /* 1. which objects are near: x = distance - radius - reserve < reach,
     * and of an obstacle class. A loop without calls, in registers, two
     * objects a turn (half the loop's branches); in a cluttered field most
     * objects are beyond the reach, so the distance is asked first (two
     * loads, a subtract, a compare). */
    int32_t lim = reach + c->reserve;
    uint32_t classes = c->classes; /* the bits of classes past the base's own are 0 */
    const rb_object_t *obj = snap->obj;
    uint32_t count = snap->count;
    rb_envelope_near_t *nr = e->near;
    const rb_object_t *o = obj;
    const rb_object_t *end = obj + count;
    if ((count & 1u) != 0u) {
        if (is_near(o, lim, classes)) {
            nr->obj = 0u;
            nr++;
        }
        o++;
    }
    if (o != end) {
        do {
            if (is_near(o, lim, classes)) {
                nr->obj = (uint16_t)(o - obj);
                nr++;
            }
            if (is_near(o + 1, lim, classes)) {
                nr->obj = (uint16_t)(o + 1 - obj);
                nr++;
            }
            o += 2;
        } while (o != end);
    }
    uint32_t n = (uint32_t)(nr - e->near);
    /* 2. their lines of sight and usable gaps; 3. less the way the robot
     * goes towards each in the period before the command acts */
    uint32_t over = 0u;
    if (n != 0u) {
        near_sight(e->near, e->near + n, obj, c->reserve);
        if ((moving->fwd | moving->right) != 0) { /* a robot at rest approaches nothing */
            over = near_moving(robot, e->near, e->near + n, moving);
        }
    }
    e->moving_over = (uint8_t)over;
    e->n_near = (uint16_t)n;
    return RB_OK;
}

static void note(rb_envelope_t *e, const rb_envelope_near_t *n, int32_t cut)
{
    if (e->limited == 0u) {
        e->limited = 1u;
        e->limited_steps++;
    }
    if (cut > e->worst_cut) {
        e->worst_cut = cut;
        e->worst_obj = n->obj;
    }
}

/* 1 if approach speed w > 0 exceeds n's cap, not known yet (cap < 0): it
 * is computed now, if needed. W(x) >= w exactly when K^2 + A x >= (w + K)^2
 * (isqrt floors): two multiplies instead of the root. */
static int exceeds_first(const rb_robot_t *robot, rb_envelope_near_t *n, int32_t w)
{
    uint32_t k = (uint32_t)robot->envelope.brake;
    uint32_t wk = (uint32_t)w + k; /* < 2^16 + 2^16: the generator's bound */
    if (k * k + (uint32_t)robot->envelope.brake2 * (uint32_t)n->gap >= wk * wk) {
        return 0;
    }
    n->cap = rb_envelope_cap(robot, n->gap);
    return w > n->cap;
}

/* 1 if approach speed w > 0 exceeds n's cap; the cap is computed the
 * first time it is needed (the compare inline, the first time a call). */
RB_HOT_INLINE int exceeds(const rb_robot_t *robot, rb_envelope_near_t *n, int32_t w)
{
    return n->cap >= 0 ? w > n->cap : exceeds_first(robot, n, w);
}

rb_status_t rb_envelope_limit(rb_envelope_t *e, rb_twist_t *tw)
{
    if (e == NULL || tw == NULL) {
        return RB_ERR_NULL;
    }
    if (e->enabled == 0u || e->n_near == 0u) {
        return RB_OK;
    }
    uint32_t vl = (uint32_t)e->vlim;
    if (mag(tw->fwd) > vl || mag(tw->right) > vl ||
        (uint64_t)mag(tw->fwd) * mag(tw->fwd) + (uint64_t)mag(tw->right) * mag(tw->right) >
            (uint64_t)vl * vl) {
        tw->fwd = 0;
        tw->right = 0;
        tw->jog = 0;
        return RB_ERR_ARG;
    }
    const rb_robot_t *robot = e->robot;
    int32_t f = tw->fwd, r = tw->right;
    rb_envelope_near_t *cuts = e->near; /* one past the last cut */
    /* 1. remove each excess along its line of sight: the tangential part
     * stays, and the speed never grows (the cut is at most the approach) */
    int32_t err = trig_error(f, r); /* of the twist as it is now */
    rb_envelope_near_t *end = e->near + e->n_near;
    for (rb_envelope_near_t *n = e->near; n != end; n++) {
        int32_t w = approach_e(f, r, err, n);
        if (w > 0 && exceeds(robot, n, w)) {
            int32_t cut = w - n->cap;
            f -= away(cut, n->ux);
            r -= away(cut, n->uy);
            err = trig_error(f, r);
            note(e, n, cut);
            cuts = n + 1;
        }
    }
    /* 2. a later cut may have pushed an earlier obstacle's approach up
     * again (two obstacles on opposite sides): scaling (fwd, right) down
     * towards zero keeps every cap that holds (they are >= 0). Those after
     * the last cut saw the final twist already. */
    for (rb_envelope_near_t *n = e->near; n != cuts; n++) {
        int32_t w = approach_e(f, r, err, n);
        if (w > 0 && exceeds(robot, n, w)) {
            /* cap < w < 2^16 + 2^16: cap << 15 fits 32 bits */
            uint32_t q = ((uint32_t)n->cap << 15) / (uint32_t)w;
            f = shrink(f, q);
            r = shrink(r, q);
            err = trig_error(f, r);
            note(e, n, w - n->cap);
        }
    }
    tw->fwd = f;
    tw->right = r;
    return RB_OK;
}

rb_status_t rb_envelope_command(rb_envelope_t *e, const rb_snapshot_t *snap, const rb_twist_t *moving,
                                const rb_robot_t *robot, rb_twist_t *target)
{
    rb_status_t st = rb_envelope_prepare(e, snap, moving, target);
    if (st == RB_OK) {
        st = rb_envelope_limit(e, target);
    }
    if (st == RB_OK && e->limited != 0u) {
        st = rb_kin_limit(robot, target, NULL);
    }
    if (st != RB_OK && target != NULL) {
        *target = (rb_twist_t){ 0, 0, 0 }; /* unsure: stop */
    }
    return st;
}

rb_status_t rb_envelope_output(rb_envelope_t *e, rb_ramp_t *ramp, rb_twist_t *tw)
{
    if (ramp == NULL) {
        return RB_ERR_NULL;
    }
    rb_status_t st = e != NULL && e->moving_over == 0u ? RB_OK : rb_envelope_limit(e, tw);
    if (st == RB_OK) {
        ramp->cur = *tw;
    } else {
        (void)rb_ramp_reset(ramp, NULL); /* tw is zero: the next start ramps up from rest */
    }
    return st;
}
