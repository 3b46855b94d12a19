/*
 * test_envelope.c - the safety envelope (firmware/src/rb_envelope.c) on
 * MARMOT (knowledge/marmot_paper/robot.xml: period 10 ms, deceleration
 * 1000 mm/s^2, robot radius 250 mm, margin 50 mm, obstacles of class
 * "obstacle"): hand-computed caps and cuts, invariants against a float
 * model on random snapshots, and closed loops that brake and slide past.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "rb_envelope.h"
#include "rb_kin.h"
#include "rb_trig.h"
#include "robutt_robot.h"

#define PI 3.14159265358979323846
#define RESERVE 4886 /* (250 + 50 + drift 5.337) mm * 16, rounded up */

static rb_snapshot_t g_snap;
static rb_envelope_t g_env;

static void add_obj(rb_snapshot_t *s, uint8_t cls, int32_t distance, int32_t heading, int32_t radius)
{
    rb_object_t *o = &s->obj[s->count++];
    memset(o, 0, sizeof *o);
    o->cls = cls;
    o->distance = distance;
    o->heading = heading;
    o->radius = radius;
}

static int setup(void **state)
{
    (void)state;
    memset(&g_snap, 0, sizeof g_snap);
    assert_int_equal(rb_envelope_init(&g_env, &rb_robot), RB_OK);
    return 0;
}

/* ---- configuration, as the generator lowers robot.xml ------------------- */

static void test_config_is_lowered_towards_safety(void **state)
{
    const rb_envelope_cfg_t *c = &rb_robot.envelope;
    (void)state;
    assert_int_equal(c->enabled, 1);
    assert_int_equal(c->classes, 1u << RB_KB_CLASS_OBSTACLE);
    /* drift: 3 periods of frame rotation at the jog limit (360 deg/s) at
     * sqrt(2) * 2000 mm/s: 3 * 2828.4 * 2 pi * 0.01^2 = 5.3314 mm, plus the
     * wheel rounding and the caps' 4 LSB over one period (0.0056 mm) */
    assert_int_equal(c->reserve, RESERVE);
    assert_int_equal(c->brake, 160);     /* 1000 mm/s^2 * 16 * 0.01 s */
    assert_int_equal(c->brake2, 32000);  /* 2 * 1000 * 16 */
    assert_int_equal(c->vmax, 45255);    /* ceil(sqrt(2) * 32000) */
}

/* ---- W(x) = sqrt(K^2 + A x) - K ----------------------------------------- */

static void test_cap_hand_values(void **state)
{
    (void)state;
    assert_int_equal(rb_envelope_cap(&rb_robot, 0), 0);
    assert_int_equal(rb_envelope_cap(&rb_robot, -100), 0);
    /* 1 mm: sqrt(25600 + 32000 * 16) = 733.2 -> 733 - 160 = 573 (35.81 mm/s;
     * exact: sqrt(0.01^2 + 2 * 1 * 0.001) - 0.01 = 0.035826 m/s) */
    assert_int_equal(rb_envelope_cap(&rb_robot, 16), 573);
    /* 100 mm: sqrt(25600 + 51,200,000) = 7157.2 -> 6997 (437.3 mm/s) */
    assert_int_equal(rb_envelope_cap(&rb_robot, 1600), 6997);
    /* 1 m: sqrt(25600 + 512,000,000) = 22627.8 -> 22467 (1404.2 mm/s;
     * exact 1404.25) */
    assert_int_equal(rb_envelope_cap(&rb_robot, 16000), 22467);
}

static void test_cap_never_exceeds_the_stopping_speed(void **state)
{
    (void)state;
    /* the cap w satisfies w^2 / (2 a) + w T <= x at every gap up to 2.5 m,
     * and the next speed up does not (it is the largest, to 1 LSB) */
    for (int32_t x = 1; x < 40000; x += 7) {
        double xm = (double)x / 16.0 / 1000.0;
        int32_t w = rb_envelope_cap(&rb_robot, x);
        double wm = (double)w / 16.0 / 1000.0;
        double wn = (double)(w + 2) / 16.0 / 1000.0;
        assert_true(wm * wm / 2.0 + wm * 0.01 <= xm + 1e-12);
        assert_true(wn * wn / 2.0 + wn * 0.01 > xm);
    }
}

/* ---- one step, by hand -------------------------------------------------- */

static void test_head_on_is_cut_to_the_cap(void **state)
{
    rb_twist_t moving = { 12800, 0, 0 }; /* 800 mm/s ahead */
    rb_twist_t tw = moving;
    (void)state;
    /* radius 100 mm, usable gap before latency 100 mm */
    add_obj(&g_snap, RB_KB_CLASS_OBSTACLE, 1600 + 1600 + RESERVE, 0, 1600);
    assert_int_equal(rb_envelope_prepare(&g_env, &g_snap, &moving, &tw), RB_OK);
    assert_int_equal(g_env.n_near, 1);
    /* approach of moving: 12800 + trig error ceil(12800 / 16384) = 12801;
     * one period of it: ceil(128.01) = 129; x = 1600 - 129 = 1471;
     * cap = isqrt(25600 + 32000 * 1471) - 160 = 6862 - 160 = 6702 */
    assert_int_equal(g_env.near[0].gap, 1471);
    assert_int_equal(g_env.near[0].cap, 6702); /* needed already: moving exceeds it */
    assert_int_equal(g_env.moving_over, 1);
    assert_int_equal(rb_envelope_limit(&g_env, &tw), RB_OK);
    /* cut = 12801 - 6702 = 6099, all of it along fwd */
    assert_int_equal(tw.fwd, 12800 - 6099);
    assert_int_equal(tw.right, 0);
    assert_int_equal(g_env.limited, 1);
    assert_int_equal(g_env.worst_obj, 0);
    assert_int_equal(g_env.worst_cut, 6099);
    assert_int_equal(g_env.limited_steps, 1);
    /* a second call in the same step (after the ramp) counts no new step */
    tw = (rb_twist_t){ 12000, 0, 0 };
    assert_int_equal(rb_envelope_limit(&g_env, &tw), RB_OK);
    assert_int_equal(tw.fwd, 6701);
    assert_int_equal(g_env.limited_steps, 1);
    assert_int_equal(g_env.worst_cut, 6099); /* the larger of the two */
}

static void test_tangential_part_is_kept(void **state)
{
    rb_twist_t moving = { 12800, 0, 0 };
    rb_twist_t tw = { 12800, 8000, 0 }; /* 800 ahead, 500 mm/s towards the obstacle */
    (void)state;
    add_obj(&g_snap, RB_KB_CLASS_OBSTACLE, 1600 + 1600 + RESERVE, 90 * 16, 1600); /* on the right */
    assert_int_equal(rb_envelope_prepare(&g_env, &g_snap, &moving, &tw), RB_OK);
    /* approach of moving: 0 + ceil(12800 / 16384) = 1 -> 1 mm Q4 of latency;
     * cap = isqrt(25600 + 32000 * 1599) - 160 = 7154 - 160 = 6994 */
    assert_int_equal(g_env.near[0].gap, 1599);
    assert_int_equal(g_env.near[0].cap, -1); /* not needed yet: moving runs along it */
    assert_int_equal(g_env.moving_over, 0);
    assert_int_equal(rb_envelope_limit(&g_env, &tw), RB_OK);
    assert_int_equal(g_env.near[0].cap, 6994);
    /* approach of tw: 8000 + ceil(20800 / 16384) = 8002, cut 1008 */
    assert_int_equal(tw.fwd, 12800);
    assert_int_equal(tw.right, 8000 - 1008);
    assert_int_equal(g_env.worst_cut, 1008);
}

static void test_what_cannot_bind_is_left_alone(void **state)
{
    rb_twist_t moving = { 12800, 0, 0 };
    rb_twist_t tw = moving;
    (void)state;
    add_obj(&g_snap, RB_KB_CLASS_TARGET, 1600 + RESERVE, 0, 0);        /* not an obstacle class */
    add_obj(&g_snap, RB_KB_CLASS_OBSTACLE, 1600 + RESERVE, 180 * 16, 0); /* behind */
    add_obj(&g_snap, RB_KB_CLASS_OBSTACLE, 40000 + RESERVE, 0, 0);     /* 2.5 m ahead */
    assert_int_equal(rb_envelope_prepare(&g_env, &g_snap, &moving, &tw), RB_OK);
    /* reach at |v| = 800 + 4: D = 13.5 + 0.3 m-ish, well below 2.5 m: only
     * the one behind is near, and it has nothing to cut */
    assert_int_equal(g_env.n_near, 1);
    assert_int_equal(g_env.near[0].obj, 1);
    assert_int_equal(rb_envelope_limit(&g_env, &tw), RB_OK);
    assert_int_equal(tw.fwd, 12800);
    assert_int_equal(tw.right, 0);
    assert_int_equal(g_env.limited, 0);
    assert_int_equal(g_env.limited_steps, 0);
}

static void test_at_rest_is_never_limited(void **state)
{
    rb_twist_t zero = { 0, 0, 0 };
    rb_twist_t tw = zero;
    (void)state;
    add_obj(&g_snap, RB_KB_CLASS_OBSTACLE, RESERVE - 100, 30 * 16, 0); /* inside the margin */
    assert_int_equal(rb_envelope_prepare(&g_env, &g_snap, &zero, &tw), RB_OK);
    assert_int_equal(g_env.near[0].cap, 0); /* inside: known at once */
    assert_int_equal(rb_envelope_limit(&g_env, &tw), RB_OK);
    assert_int_equal(g_env.limited, 0);
    /* moving away is allowed, moving closer is not */
    tw = (rb_twist_t){ -3200, 0, 0 };
    assert_int_equal(rb_envelope_prepare(&g_env, &g_snap, &zero, &tw), RB_OK);
    assert_int_equal(rb_envelope_limit(&g_env, &tw), RB_OK);
    assert_int_equal(tw.fwd, -3200);
    assert_int_equal(tw.right, 0);
    tw = (rb_twist_t){ 3200, 0, 0 };
    assert_int_equal(rb_envelope_prepare(&g_env, &g_snap, &zero, &tw), RB_OK);
    assert_int_equal(rb_envelope_limit(&g_env, &tw), RB_OK);
    /* heading 30: u = (28378, 16384); approach 3200 * 28378 / 32768 = 2771.3
     * -> 2772 + ceil(3200 / 16384) = 2773, cut along u rounded away from 0:
     * fwd 3200 - ceil(2773 * 28378 / 32768) = 3200 - 2402, right -1387 */
    assert_int_equal(tw.fwd, 3200 - 2402);
    assert_int_equal(tw.right, -1387);
    assert_true((double)tw.fwd * 0.8660254 + (double)tw.right * 0.5 <= 0.0);
    /* a twist faster than the one prepare was given is refused, zeroed */
    tw = (rb_twist_t){ 6400, 0, 0 };
    assert_int_equal(rb_envelope_limit(&g_env, &tw), RB_ERR_ARG);
    assert_int_equal(tw.fwd, 0);
}

static void test_off_and_errors(void **state)
{
    rb_twist_t moving = { 12800, 0, 0 };
    rb_twist_t tw = moving;
    rb_twist_t fast = { rb_robot.max_speed + 1, 0, 0 };
    (void)state;
    add_obj(&g_snap, RB_KB_CLASS_OBSTACLE, RESERVE + 16, 0, 0);
    assert_int_equal(rb_envelope_enable(&g_env, 0), RB_OK);
    assert_int_equal(rb_envelope_prepare(&g_env, &g_snap, &moving, &tw), RB_OK);
    assert_int_equal(rb_envelope_limit(&g_env, &tw), RB_OK);
    assert_int_equal(tw.fwd, 12800); /* off: untouched */
    assert_int_equal(rb_envelope_enable(&g_env, 1), RB_OK);
    assert_int_equal(rb_envelope_prepare(&g_env, &g_snap, &fast, &tw), RB_ERR_ARG);
    assert_int_equal(rb_envelope_prepare(NULL, &g_snap, &moving, &tw), RB_ERR_NULL);
    assert_int_equal(rb_envelope_prepare(&g_env, NULL, &moving, &tw), RB_ERR_NULL);
    assert_int_equal(rb_envelope_limit(&g_env, NULL), RB_ERR_NULL);
    assert_int_equal(rb_envelope_init(NULL, &rb_robot), RB_ERR_NULL);
    g_snap.count = RB_KB_MAX_OBJECTS + 1;
    assert_int_equal(rb_envelope_prepare(&g_env, &g_snap, &moving, &tw), RB_ERR_ARG);
    rb_robot_t bad = rb_robot;
    bad.envelope.brake = 0;
    assert_int_equal(rb_envelope_init(&g_env, &bad), RB_ERR_KB);
}

/* ---- invariants against a float model ------------------------------------ */

static uint32_t g_rng = 12345u;
static uint32_t rnd(void)
{
    g_rng = g_rng * 1103515245u + 12345u;
    return g_rng >> 8;
}
static int32_t urange(int32_t lo, int32_t hi)
{
    return lo + (int32_t)(rnd() % (uint32_t)(hi - lo + 1));
}

static double w_float(double x_mm)
{
    return x_mm <= 0.0 ? 0.0 : sqrt(0.01 * 0.01 + 2.0 * (x_mm / 1000.0)) * 1000.0 - 10.0; /* mm/s */
}

static void test_random_snapshots_keep_every_cap(void **state)
{
    (void)state;
    unsigned limited = 0;
    for (int it = 0; it < 20000; it++) {
        memset(&g_snap, 0, sizeof g_snap);
        int n = urange(1, RB_KB_MAX_OBJECTS < 12 ? RB_KB_MAX_OBJECTS : 12);
        for (int i = 0; i < n; i++)
            add_obj(&g_snap, (uint8_t)urange(0, RB_KB_N_CLASSES - 1), urange(RESERVE - 800, RESERVE + 20000),
                    urange(0, 360 * 16 - 1), urange(0, 2400));
        /* speeds within 1200 mm/s: what rb_kin_limit lets MARMOT do */
        rb_twist_t moving = { urange(-19200, 19200), urange(-19200, 19200), 0 };
        rb_twist_t tw = { urange(-19200, 19200), urange(-19200, 19200), urange(-480, 480) };
        rb_twist_t in = tw;
        assert_int_equal(rb_envelope_prepare(&g_env, &g_snap, &moving, &tw), RB_OK);
        assert_int_equal(rb_envelope_limit(&g_env, &tw), RB_OK);
        limited += g_env.limited;
        assert_int_equal(tw.jog, in.jog);
        double vin = hypot(in.fwd, in.right), vout = hypot(tw.fwd, tw.right);
        assert_true(vout <= vin + 1.5); /* the envelope never speeds up */
        for (int i = 0; i < n; i++) {
            const rb_object_t *o = &g_snap.obj[i];
            if (o->cls != RB_KB_CLASS_OBSTACLE)
                continue;
            double h = (double)o->heading / 16.0 * PI / 180.0;
            double ux = cos(h), uy = sin(h);
            double wprev = ((double)moving.fwd * ux + (double)moving.right * uy) / 16.0;
            double x = (double)(o->distance - o->radius - RESERVE) / 16.0 - (wprev > 0.0 ? wprev * 0.01 : 0.0);
            double w = ((double)tw.fwd * ux + (double)tw.right * uy) / 16.0;
            /* the float cap, less 1/16 mm/s of rounding in its favour */
            double cap = w_float(x);
            if (w > 0.0 || cap > 0.0)
                assert_true(w <= cap + 0.0625);
        }
        if (!g_env.limited) { /* untouched when nothing was limited */
            assert_int_equal(tw.fwd, in.fwd);
            assert_int_equal(tw.right, in.right);
        }
    }
    assert_true(limited > 2000); /* the test does reach the cutting code */
}

/* ---- closed loops: brake at the deceleration, stop before the margin ----- */

typedef struct {
    double x, y;           /* robot in a world frame aligned with its front (x fwd, y right), mm */
    double min_gap;        /* robot rim to obstacle edge, mm */
    double worst_decel;    /* largest drop of the approach speed in one period, mm/s */
} loop_result_t;

/* The robot (heading fixed) wants `want` (mm/s Q4) forever; one obstacle of
 * radius r at (ox, oy). Each period: snapshot from the exact position, the
 * envelope and the ramp as rb_app runs them; the wheels do last period's
 * command during this one (one period of latency). */
static loop_result_t closed_loop(rb_twist_t want, double ox, double oy, double r, int periods)
{
    rb_ramp_t ramp;
    loop_result_t res = { 0.0, 0.0, 1e9, 0.0 };
    rb_twist_t applied = { 0, 0, 0 };
    assert_int_equal(rb_ramp_init(&ramp, &rb_robot), RB_OK);
    for (int k = 0; k < periods; k++) {
        double dx = ox - res.x, dy = oy - res.y;
        memset(&g_snap, 0, sizeof g_snap);
        double head = atan2(dy, dx) * 180.0 / PI;
        if (head < 0.0)
            head += 360.0;
        add_obj(&g_snap, RB_KB_CLASS_OBSTACLE, (int32_t)lround(hypot(dx, dy) * 16.0),
                (int32_t)lround(head * 16.0) % (360 * 16), (int32_t)lround(r * 16.0));
        rb_twist_t tw = want;
        assert_int_equal(rb_kin_limit(&rb_robot, &tw, NULL), RB_OK);
        assert_int_equal(rb_envelope_command(&g_env, &g_snap, &ramp.cur, &rb_robot, &tw), RB_OK);
        assert_int_equal(rb_ramp_step(&ramp, &tw, (uint32_t)(k * 10), &tw), RB_OK);
        assert_int_equal(rb_envelope_output(&g_env, &ramp, &tw), RB_OK);
        assert_int_equal(ramp.cur.fwd, tw.fwd);
        /* this period the wheels still do the previous command */
        double ux = dx / hypot(dx, dy), uy = dy / hypot(dx, dy);
        double w_old = ((double)applied.fwd * ux + (double)applied.right * uy) / 16.0;
        for (int sub = 1; sub <= 10; sub++) { /* 1 ms steps inside the period */
            res.x += (double)applied.fwd / 16.0 * 0.001;
            res.y += (double)applied.right / 16.0 * 0.001;
            double gap = hypot(ox - res.x, oy - res.y) - r - 250.0;
            if (gap < res.min_gap)
                res.min_gap = gap;
        }
        double w_new = ((double)tw.fwd * ux + (double)tw.right * uy) / 16.0;
        if (w_old - w_new > res.worst_decel && w_new > 0.0)
            res.worst_decel = w_old - w_new;
        applied = tw;
    }
    return res;
}

static void test_brakes_in_time_head_on(void **state)
{
    (void)state;
    /* 1200 mm/s straight at an obstacle 1.5 m ahead (rim to edge 1.15 m):
     * the robot stops, never closer than the 50 mm margin, and the envelope
     * never asks for more than the 1000 mm/s^2: 10 mm/s per period, plus
     * at most 8 LSB (0.5 mm/s) that the rounding towards safety takes
     * (docs/safety.md) */
    loop_result_t r = closed_loop((rb_twist_t){ 19200, 0, 0 }, 1500.0, 0.0, 100.0, 400);
    print_message("head on: min gap %.3f mm, worst drop %.3f mm/s per period\n", r.min_gap, r.worst_decel);
    assert_true(r.min_gap >= 50.0);
    assert_true(r.min_gap < 60.0); /* and it does get there, not stop early */
    assert_true(r.worst_decel <= 10.0 + 0.5);
    assert_true(r.worst_decel >= 9.0); /* it did brake at the limit */
}

static void test_slides_past_an_obstacle_off_the_line(void **state)
{
    (void)state;
    /* the obstacle would pass 20 mm from the robot, inside the margin: it is
     * slowed near it and slides along, ending past it, never in the margin */
    loop_result_t r = closed_loop((rb_twist_t){ 9600, 0, 0 }, 1200.0, 370.0, 100.0, 600);
    assert_true(r.min_gap >= 50.0);
    assert_true(r.x > 1600.0); /* past it */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_config_is_lowered_towards_safety, setup),
        cmocka_unit_test_setup(test_cap_hand_values, setup),
        cmocka_unit_test_setup(test_cap_never_exceeds_the_stopping_speed, setup),
        cmocka_unit_test_setup(test_head_on_is_cut_to_the_cap, setup),
        cmocka_unit_test_setup(test_tangential_part_is_kept, setup),
        cmocka_unit_test_setup(test_what_cannot_bind_is_left_alone, setup),
        cmocka_unit_test_setup(test_at_rest_is_never_limited, setup),
        cmocka_unit_test_setup(test_off_and_errors, setup),
        cmocka_unit_test_setup(test_random_snapshots_keep_every_cap, setup),
        cmocka_unit_test_setup(test_brakes_in_time_head_on, setup),
        cmocka_unit_test_setup(test_slides_past_an_obstacle_off_the_line, setup),
    };
    return cmocka_run_group_tests_name("envelope", tests, NULL, NULL);
}
