/*
 * rb_kin.c - three-omniwheel kinematics, saturation and ramps (rb_kin.h).
 *
 * The generator folds geometry, gear, polarity and drive unit into Q16
 * (inverse) and Q24 (forward) coefficients, so a wheel velocity is three
 * 64-bit multiply-adds and one rounding shift. Scaling by a ratio uses a
 * Q30 factor computed with two 32-bit divisions (no 64-bit division: it
 * is a library call costing hundreds of cycles on Cortex-M).
 */
#include "rb_kin.h"

#include <stddef.h>

#include "rb_trig.h"

/* x / 2^s rounded to nearest, halves away from zero: odd-symmetric, so the
 * wheel velocities of a mirrored motion are exactly mirrored. s in 1..62. */
static int64_t round_shift(int64_t x, unsigned s)
{
    int64_t half = (int64_t)1 << (s - 1u);
    if (x < 0) {
        return -((-x + half) >> s);
    }
    return (x + half) >> s;
}

static int64_t abs64(int64_t x)
{
    return x < 0 ? -x : x;
}

/*
 * num / den in Q30 for 0 <= num <= den, den > 0, rounded down, with two
 * 32-bit divisions (long division in base 2^15): both are first shifted
 * down together until den < 2^16, which adds a relative error below 2^-15
 * only when den was that large.
 */
static uint32_t ratio_q30(uint64_t num, uint64_t den)
{
    uint32_t n, d, hi, lo;
    unsigned i;
    for (i = 0u; i < 64u && den >= 65536u; i++) {
        num >>= 1;
        den >>= 1;
    }
    if (den == 0u) {
        return 0u;
    }
    n = (uint32_t)num;
    d = (uint32_t)den;
    hi = (n << 15) / d;             /* n <= d < 2^16: no overflow */
    lo = (((n << 15) % d) << 15) / d; /* remainder < 2^16 */
    return (hi << 15) | lo;
}

/* x * q / 2^30, rounded towards zero (a scaled value never grows). */
static int64_t scale_trunc(int64_t x, uint32_t q)
{
    if (x < 0) {
        return -((-x * (int64_t)q) >> 30);
    }
    return (x * (int64_t)q) >> 30;
}

/* x * q / 2^30, rounded to nearest. */
static int64_t scale_round(int64_t x, uint32_t q)
{
    return round_shift(x * (int64_t)q, 30u);
}

/* floor(sqrt(x)), bit by bit: 32 bounded iterations. */
static uint64_t isqrt64(uint64_t x)
{
    uint64_t res = 0u;
    uint64_t bit = (uint64_t)1 << 62;
    unsigned i;
    for (i = 0u; i < 32u; i++) {
        if (x >= res + bit) {
            x -= res + bit;
            res = (res >> 1) + bit;
        } else {
            res >>= 1;
        }
        bit >>= 2;
    }
    return res;
}

static rb_status_t check_robot(const rb_robot_t *robot)
{
    if (robot == NULL) {
        return RB_ERR_NULL;
    }
    if (robot->format != RB_ROBOT_FORMAT_VERSION || robot->max_wheel_vel <= 0 ||
        robot->max_speed <= 0 || robot->max_jog <= 0) {
        return RB_ERR_KB;
    }
    return RB_OK;
}

static int twist_in_range(const rb_robot_t *robot, const rb_twist_t *t)
{
    return t->fwd >= -robot->max_speed && t->fwd <= robot->max_speed &&
           t->right >= -robot->max_speed && t->right <= robot->max_speed &&
           t->jog >= -robot->max_jog && t->jog <= robot->max_jog;
}

/* Unrounded wheel velocities, drive units << RB_KIN_INV_SHIFT. */
static void wheels_raw(const rb_robot_t *robot, const rb_twist_t *t, int64_t raw[RB_ROBOT_N_WHEELS])
{
    unsigned i;
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        const rb_wheel_t *w = &robot->wheel[i];
        raw[i] = (int64_t)w->inv_fwd * t->fwd + (int64_t)w->inv_right * t->right +
                 (int64_t)w->inv_jog * t->jog;
    }
}

static void zero3(int32_t v[RB_ROBOT_N_WHEELS])
{
    unsigned i;
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        v[i] = 0;
    }
}

/* Scale three values together into +-limit; returns 1 if scaled. */
static uint8_t saturate64(int64_t v[RB_ROBOT_N_WHEELS], int64_t limit)
{
    int64_t maxabs = 0;
    uint32_t q;
    unsigned i;
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        if (abs64(v[i]) > maxabs) {
            maxabs = abs64(v[i]);
        }
    }
    if (maxabs <= limit) {
        return 0u;
    }
    q = ratio_q30((uint64_t)limit, (uint64_t)maxabs);
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        v[i] = scale_trunc(v[i], q);
        /* the shift in ratio_q30 may leave one unit over: clamp (it moves
         * the direction by less than one drive unit) */
        if (v[i] > limit) {
            v[i] = limit;
        } else if (v[i] < -limit) {
            v[i] = -limit;
        }
    }
    return 1u;
}

rb_status_t rb_kin_body(int32_t speed, int32_t phy, int32_t jog, rb_twist_t *out)
{
    int32_t s, c;
    if (out == NULL) {
        return RB_ERR_NULL;
    }
    out->fwd = 0;
    out->right = 0;
    out->jog = 0;
    (void)rb_trig_sincos(phy, &s, &c);
    out->fwd = (int32_t)round_shift((int64_t)speed * c, 15);
    out->right = (int32_t)round_shift((int64_t)speed * s, 15);
    out->jog = jog;
    return RB_OK;
}

rb_status_t rb_kin_wheels(const rb_robot_t *robot, const rb_twist_t *twist,
                          int32_t wheel_vel[RB_ROBOT_N_WHEELS], uint8_t *scaled)
{
    int64_t v[RB_ROBOT_N_WHEELS];
    uint8_t sc;
    unsigned i;
    rb_status_t st;
    if (wheel_vel == NULL || twist == NULL) {
        return RB_ERR_NULL;
    }
    zero3(wheel_vel);
    if (scaled != NULL) {
        *scaled = 0u;
    }
    st = check_robot(robot);
    if (st != RB_OK) {
        return st;
    }
    if (!twist_in_range(robot, twist)) {
        return RB_ERR_ARG;
    }
    wheels_raw(robot, twist, v);
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        v[i] = round_shift(v[i], RB_KIN_INV_SHIFT);
    }
    sc = saturate64(v, robot->max_wheel_vel);
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        wheel_vel[i] = (int32_t)v[i]; /* |v| <= max_wheel_vel: fits */
    }
    if (scaled != NULL) {
        *scaled = sc;
    }
    return RB_OK;
}

rb_status_t rb_kin_inverse(const rb_robot_t *robot, int32_t speed, int32_t phy, int32_t jog,
                           int32_t wheel_vel[RB_ROBOT_N_WHEELS])
{
    rb_twist_t t;
    rb_status_t st;
    if (wheel_vel == NULL) {
        return RB_ERR_NULL;
    }
    zero3(wheel_vel);
    st = rb_kin_body(speed, phy, jog, &t);
    if (st != RB_OK) {
        return st;
    }
    return rb_kin_wheels(robot, &t, wheel_vel, NULL);
}

rb_status_t rb_kin_limit(const rb_robot_t *robot, rb_twist_t *twist, uint8_t *scaled)
{
    int64_t v[RB_ROBOT_N_WHEELS];
    int64_t maxabs = 0;
    int64_t limit;
    uint32_t q;
    unsigned i;
    rb_status_t st;
    if (twist == NULL) {
        return RB_ERR_NULL;
    }
    if (scaled != NULL) {
        *scaled = 0u;
    }
    st = check_robot(robot);
    if (st != RB_OK) {
        return st;
    }
    if (!twist_in_range(robot, twist)) {
        twist->fwd = 0;
        twist->right = 0;
        twist->jog = 0;
        return RB_ERR_ARG;
    }
    wheels_raw(robot, twist, v);
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        if (abs64(v[i]) > maxabs) {
            maxabs = abs64(v[i]);
        }
    }
    limit = (int64_t)robot->max_wheel_vel << RB_KIN_INV_SHIFT;
    if (maxabs <= limit) {
        return RB_OK;
    }
    q = ratio_q30((uint64_t)limit, (uint64_t)maxabs);
    twist->fwd = (int32_t)scale_trunc(twist->fwd, q);
    twist->right = (int32_t)scale_trunc(twist->right, q);
    twist->jog = (int32_t)scale_trunc(twist->jog, q);
    if (scaled != NULL) {
        *scaled = 1u;
    }
    return RB_OK;
}

rb_status_t rb_kin_forward(const rb_robot_t *robot, const int32_t wheel_vel[RB_ROBOT_N_WHEELS],
                           rb_twist_t *out)
{
    int64_t acc[3];
    int64_t lim;
    unsigned r, j;
    rb_status_t st;
    if (wheel_vel == NULL || out == NULL) {
        return RB_ERR_NULL;
    }
    out->fwd = 0;
    out->right = 0;
    out->jog = 0;
    st = check_robot(robot);
    if (st != RB_OK) {
        return st;
    }
    lim = 4 * (int64_t)robot->max_wheel_vel;
    for (j = 0u; j < RB_ROBOT_N_WHEELS; j++) {
        if (abs64(wheel_vel[j]) > lim) {
            return RB_ERR_ARG;
        }
    }
    for (r = 0u; r < 3u; r++) {
        acc[r] = 0;
        for (j = 0u; j < RB_ROBOT_N_WHEELS; j++) {
            acc[r] += (int64_t)robot->fwd[r][j] * wheel_vel[j];
        }
        acc[r] = round_shift(acc[r], RB_KIN_FWD_SHIFT);
    }
    /* |wheel| <= 4 max and the generator bounds fwd[][] so that 4 max maps
     * inside 8 * max_speed / max_jog: the casts cannot overflow */
    out->fwd = (int32_t)acc[0];
    out->right = (int32_t)acc[1];
    out->jog = (int32_t)acc[2];
    return RB_OK;
}

rb_status_t rb_kin_saturate(const rb_robot_t *robot, int32_t wheel_vel[RB_ROBOT_N_WHEELS],
                            uint8_t *scaled)
{
    int64_t v[RB_ROBOT_N_WHEELS];
    uint8_t sc;
    unsigned i;
    rb_status_t st;
    if (wheel_vel == NULL) {
        return RB_ERR_NULL;
    }
    st = check_robot(robot);
    if (st != RB_OK) {
        return st;
    }
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        v[i] = wheel_vel[i];
    }
    sc = saturate64(v, robot->max_wheel_vel);
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        wheel_vel[i] = (int32_t)v[i];
    }
    if (scaled != NULL) {
        *scaled = sc;
    }
    return RB_OK;
}

/* ---- Ramp ------------------------------------------------------------- */

rb_status_t rb_ramp_init(rb_ramp_t *r, const rb_robot_t *robot)
{
    rb_status_t st;
    if (r == NULL) {
        return RB_ERR_NULL;
    }
    st = check_robot(robot);
    if (st != RB_OK) {
        return st;
    }
    if (robot->control_period_ms == 0u || robot->lin_accel <= 0 || robot->lin_decel <= 0 ||
        robot->ang_accel <= 0) {
        return RB_ERR_KB;
    }
    r->robot = robot;
    return rb_ramp_reset(r, NULL);
}

rb_status_t rb_ramp_reset(rb_ramp_t *r, const rb_twist_t *cur)
{
    if (r == NULL) {
        return RB_ERR_NULL;
    }
    r->cur.fwd = cur != NULL ? cur->fwd : 0;
    r->cur.right = cur != NULL ? cur->right : 0;
    r->cur.jog = cur != NULL ? cur->jog : 0;
    r->last_ms = 0u;
    r->started = 0u;
    return RB_OK;
}

/* Largest change allowed in dt_ms at `rate` units per second. */
static int64_t ramp_budget(int32_t rate, uint32_t dt_ms)
{
    /* floor(rate * dt / 1000) exactly, in 32-bit operations: rate < 2^24
     * (generator check) and dt <= 2 periods <= 2000 ms */
    uint32_t r = (uint32_t)rate;
    return (int64_t)((r / 1000u) * dt_ms + ((r % 1000u) * dt_ms) / 1000u);
}

rb_status_t rb_ramp_step(rb_ramp_t *r, const rb_twist_t *target, uint32_t now_ms, rb_twist_t *out)
{
    const rb_robot_t *robot;
    uint32_t dt, cap;
    int64_t dx, dy, dj, step, stepj;
    uint64_t dist, cur_sq, tgt_sq;
    if (r == NULL || target == NULL || out == NULL || r->robot == NULL) {
        return RB_ERR_NULL;
    }
    robot = r->robot;
    if (!twist_in_range(robot, target)) {
        return RB_ERR_ARG;
    }
    cap = 2u * (uint32_t)robot->control_period_ms;
    dt = r->started ? (uint32_t)(now_ms - r->last_ms) : (uint32_t)robot->control_period_ms;
    if (dt > cap) {
        dt = cap;
    }
    r->started = 1u;
    r->last_ms = now_ms;

    dx = (int64_t)target->fwd - r->cur.fwd;
    dy = (int64_t)target->right - r->cur.right;
    cur_sq = (uint64_t)((int64_t)r->cur.fwd * r->cur.fwd + (int64_t)r->cur.right * r->cur.right);
    tgt_sq = (uint64_t)((int64_t)target->fwd * target->fwd +
                        (int64_t)target->right * target->right);
    step = ramp_budget(tgt_sq < cur_sq ? robot->lin_decel : robot->lin_accel, dt);
    dist = isqrt64((uint64_t)(dx * dx + dy * dy));
    if ((int64_t)dist > step) {
        uint32_t q = ratio_q30((uint64_t)step, dist);
        dx = scale_round(dx, q);
        dy = scale_round(dy, q);
    }
    dj = (int64_t)target->jog - r->cur.jog;
    stepj = ramp_budget(robot->ang_accel, dt);
    if (dj > stepj) {
        dj = stepj;
    } else if (dj < -stepj) {
        dj = -stepj;
    }
    r->cur.fwd = (int32_t)(r->cur.fwd + dx);
    r->cur.right = (int32_t)(r->cur.right + dy);
    r->cur.jog = (int32_t)(r->cur.jog + dj);
    *out = r->cur;
    return RB_OK;
}
