/*
 * test_vfh.c - the VFH baseline planner (host_sim/hs_vfh.c) on snapshots
 * whose answer is worked out by hand in each test's comment. CMocka, run
 * under ASan + UBSan by `make test-sweep`.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "hs_vfh.h"
#include "robutt_kb.h"

static hs_env_t g_env;
static hs_scenario_t g_sc;

/* Robot radius 250 mm; object 0 is the target (radius 5 mm). */
static void world(double t_dist, double t_head)
{
    memset(&g_env, 0, sizeof g_env);
    memset(&g_sc, 0, sizeof g_sc);
    g_sc.robot_radius = 250.0;
    g_sc.target = 0;
    g_env.obj[0].distance = (int32_t)(t_dist * 16);
    g_env.obj[0].heading = (int32_t)(t_head * 16);
    g_env.obj[0].radius = 5 * 16;
    g_env.count = g_sc.n_obj = 1;
}

static void obstacle(double dist, double head, double r)
{
    uint16_t i = g_env.count++;
    g_sc.n_obj = g_env.count;
    g_env.obj[i].distance = (int32_t)(dist * 16);
    g_env.obj[i].heading = (int32_t)(head * 16);
    g_env.obj[i].radius = (int32_t)(r * 16);
    g_sc.obj[i].is_obstacle = 1; /* of a class robot.xml lists (issue 22) */
}

static rb_output_t step(rb_status_t want)
{
    rb_output_t out;
    assert_int_equal(hs_vfh_step(&g_env, &g_sc, &out), want);
    assert_int_equal(out.value[RB_KB_ROLE_ROTATION], 0);
    return out;
}

/* Target alone at 30 deg, 2000 mm: straight at it; speed min(600, 0.8 x
 * 1250 free, approach 1.5 x 1995 + 20) = 600 mm/s. */
static void test_open_field(void **s)
{
    (void)s;
    world(2000, 30);
    rb_output_t o = step(RB_OK);
    assert_int_equal(o.value[RB_KB_ROLE_DIRECTION], 30 * 16);
    assert_int_equal(o.value[RB_KB_ROLE_SPEED], 600 * 16);
}

/* An obstacle dead ahead, 400 mm, radius 50: clearance 100 mm; enlarged
 * half-width asin((50 + 330) / 400) = 71.81 deg, so sectors within 74.31 deg
 * are blocked (0..70 and 290..355); the nearest free one to the target
 * (0 deg) is 75 deg (found before 285). The ray at 75 deg passes
 * 400 sin 75 = 386 mm > 300 from the centre: free 1250 mm. Speed
 * min(600, 1000, 4 x 100 + 20 = 420) = 420 mm/s. */
static void test_obstacle_ahead(void **s)
{
    (void)s;
    world(2000, 0);
    obstacle(400, 0, 50);
    rb_output_t o = step(RB_OK);
    assert_int_equal(o.value[RB_KB_ROLE_DIRECTION], 75 * 16);
    assert_int_equal(o.value[RB_KB_ROLE_SPEED], 420 * 16);
}

/* issue 22: the same object dead ahead, but of a class robot.xml does not
 * list: it blocks nothing (the world never counts it as a contact), so the
 * open field's answer: 0 deg at 600 mm/s. */
static void test_non_obstacle_ahead_is_ignored(void **s)
{
    (void)s;
    world(2000, 0);
    obstacle(400, 0, 50);
    g_sc.obj[1].is_obstacle = 0;
    rb_output_t o = step(RB_OK);
    assert_int_equal(o.value[RB_KB_ROLE_DIRECTION], 0);
    assert_int_equal(o.value[RB_KB_ROLE_SPEED], 600 * 16);
}

/* An obstacle behind the target (clearance 700 > 495 to the target) does
 * not block: direction 0; the ray meets its 300 mm enlarged disc at 700 mm,
 * so speed min(600, 0.8 x 700 = 560, 4 x 700 + 20, 1.5 x 495 + 20 = 762.5)
 * = 560 mm/s. */
static void test_obstacle_beyond_target(void **s)
{
    (void)s;
    world(500, 0);
    obstacle(1000, 0, 50);
    rb_output_t o = step(RB_OK);
    assert_int_equal(o.value[RB_KB_ROLE_DIRECTION], 0);
    assert_int_equal(o.value[RB_KB_ROLE_SPEED], 560 * 16);
}

/* Clearance 1150 mm > the 1000 mm look-ahead: no block, direction 0; free
 * distance 1500 - 350 = 1150 -> 920, so 600 mm/s. */
static void test_far_obstacle_ignored(void **s)
{
    (void)s;
    world(3000, 0);
    obstacle(1500, 0, 100);
    rb_output_t o = step(RB_OK);
    assert_int_equal(o.value[RB_KB_ROLE_DIRECTION], 0);
    assert_int_equal(o.value[RB_KB_ROLE_SPEED], 600 * 16);
}

/* Boxed in: eight obstacles 300 mm away, every 45 deg, each closer than its
 * enlarged radius (half-width 90 deg): every sector blocked -> stop. */
static void test_boxed_in_stops(void **s)
{
    (void)s;
    world(2000, 10);
    for (int k = 0; k < 8; k++)
        obstacle(300, 45.0 * k, 100);
    rb_output_t o = step(RB_DEFAULTED);
    assert_int_equal(o.value[RB_KB_ROLE_SPEED], 0);
}

/* Final approach: target 60 mm away (55 to its edge): 1.5 x 55 + 20 = 102.5
 * mm/s -> 1640 in Q4. */
static void test_final_approach(void **s)
{
    (void)s;
    world(60, 200);
    rb_output_t o = step(RB_OK);
    assert_int_equal(o.value[RB_KB_ROLE_DIRECTION], 200 * 16);
    assert_int_equal(o.value[RB_KB_ROLE_SPEED], 1640);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_open_field),          cmocka_unit_test(test_obstacle_ahead),
        cmocka_unit_test(test_non_obstacle_ahead_is_ignored),
        cmocka_unit_test(test_obstacle_beyond_target), cmocka_unit_test(test_far_obstacle_ignored),
        cmocka_unit_test(test_boxed_in_stops),      cmocka_unit_test(test_final_approach),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
