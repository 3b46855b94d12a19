/*
 * test_world.c - the simulated world: robot-centred snapshots against hand
 * geometry, exact arc integration, swept collision and reach checks.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "hs_world.h"

static hs_scenario_t g_sc;
static hs_env_t g_env;

static void setup_world(double heading)
{
    memset(&g_sc, 0, sizeof g_sc);
    g_sc.robot_heading = heading;
    g_sc.robot_radius = 250.0;
    g_sc.reach_distance = 50.0;
    g_sc.n_obj = 2;
    g_sc.target = 0;
    g_sc.obj[0].is_target = 1;
    g_sc.obj[0].cls = 0;
    g_sc.obj[0].x = 0.0;
    g_sc.obj[0].y = 1000.0;
    g_sc.obj[0].radius = 5.0;
    g_sc.obj[1].cls = 1;
    g_sc.obj[1].x = 300.0;
    g_sc.obj[1].y = 400.0;
    g_sc.obj[1].radius = 60.0;
}

static void snapshot_matches_hand_geometry(void **state)
{
    (void)state;
    hs_world_t w;
    setup_world(0.0);
    hs_world_init(&w, &g_sc);
    hs_world_snapshot(&w, &g_env);
    assert_int_equal(g_env.count, 2);
    /* target due north, 1000 mm: heading 0, distance 16000 */
    assert_int_equal(g_env.obj[0].distance, 16000);
    assert_int_equal(g_env.obj[0].heading, 0);
    assert_int_equal(g_env.obj[0].radius, 80);
    /* obstacle (300, 400): 500 mm at atan2(300, 400) = 36.8699 deg -> Q4 590 */
    assert_int_equal(g_env.obj[1].distance, 8000);
    assert_int_equal(g_env.obj[1].heading, 590);
    assert_int_equal(g_env.obj[1].radius, 960);
    /* the same world seen from a robot facing east: the target is at 270 */
    setup_world(90.0);
    hs_world_init(&w, &g_sc);
    hs_world_snapshot(&w, &g_env);
    assert_int_equal(g_env.obj[0].heading, 270 * 16);
    assert_int_equal(g_env.obj[1].heading, 4320 + 590); /* 36.87 - 90 + 360 = 306.87 */
    /* clearances at the start: obstacle 500 - 250 - 60, target 1000 - 5 */
    assert_true(fabs(w.min_clearance - 190.0) < 1e-9);
    assert_true(fabs(w.target_gap - 995.0) < 1e-9);
}

static void straight_and_sideways_motion(void **state)
{
    (void)state;
    hs_world_t w;
    setup_world(90.0);
    g_sc.n_obj = 1; /* target only, far away */
    g_sc.obj[0].y = 100000.0;
    hs_world_init(&w, &g_sc);
    hs_body_t fwd = { 100.0, 0.0, 0.0 };
    assert_int_equal(hs_world_advance(&w, &fwd, 1.0), HS_RUNNING);
    assert_true(fabs(w.pose.x - 100.0) < 1e-9 && fabs(w.pose.y) < 1e-9);
    hs_body_t right = { 0.0, 50.0, 0.0 }; /* facing east, right is south */
    assert_int_equal(hs_world_advance(&w, &right, 2.0), HS_RUNNING);
    assert_true(fabs(w.pose.x - 100.0) < 1e-9 && fabs(w.pose.y + 100.0) < 1e-9);
    assert_true(fabs(w.path_length - 200.0) < 1e-9);
    assert_true(fabs(w.t - 3.0) < 1e-12);
}

static void a_full_turn_on_an_arc_comes_back(void **state)
{
    (void)state;
    hs_world_t w;
    setup_world(0.0);
    g_sc.n_obj = 1;
    g_sc.obj[0].y = 100000.0;
    hs_world_init(&w, &g_sc);
    hs_body_t arc = { 100.0, 0.0, 36.0 }; /* 360 deg in 10 s */
    for (int i = 0; i < 4; i++)
        (void)hs_world_advance(&w, &arc, 2.5);
    assert_true(fabs(w.pose.x) < 1e-6 && fabs(w.pose.y) < 1e-6);
    assert_true(fabs(w.pose.heading) < 1e-9 || fabs(w.pose.heading - 360.0) < 1e-9);
    /* quarter turn, clockwise: centre of the circle is east of the start,
     * radius 100 / (36 deg/s in rad) = 159.155 mm */
    setup_world(0.0);
    g_sc.n_obj = 1;
    g_sc.obj[0].y = 100000.0;
    hs_world_init(&w, &g_sc);
    (void)hs_world_advance(&w, &arc, 2.5);
    double r = 100.0 / (36.0 * 3.14159265358979323846 / 180.0);
    assert_true(fabs(w.pose.x - r) < 1e-9 && fabs(w.pose.y - r) < 1e-9);
    assert_true(fabs(w.pose.heading - 90.0) < 1e-9);
}

static void long_steps_cannot_jump_over_an_obstacle(void **state)
{
    (void)state;
    hs_world_t w;
    setup_world(0.0);
    g_sc.obj[0].y = 3000.0;
    g_sc.obj[1].x = 0.0;
    g_sc.obj[1].y = 500.0;
    g_sc.obj[1].radius = 10.0;
    hs_world_init(&w, &g_sc);
    hs_body_t fast = { 1000.0, 0.0, 0.0 };
    assert_int_equal(hs_world_advance(&w, &fast, 1.0), HS_COLLISION); /* ends at y = 1000, past it */
    assert_int_equal(w.hit, 1);
    assert_true(w.min_clearance < 0.0);
}

static void reaching_is_checked_along_the_step(void **state)
{
    (void)state;
    hs_world_t w;
    setup_world(0.0);
    g_sc.obj[1].x = 2000.0; /* out of the way */
    hs_world_init(&w, &g_sc);
    hs_body_t go = { 940.0, 0.0, 0.0 };
    /* y = 940: gap 1000 - 940 - 5 = 55 > 50 */
    assert_int_equal(hs_world_advance(&w, &go, 1.0), HS_RUNNING);
    assert_true(fabs(w.target_gap - 55.0) < 1e-9);
    /* passing straight through the target in one step still counts */
    hs_body_t through = { 300.0, 0.0, 0.0 };
    assert_int_equal(hs_world_advance(&w, &through, 1.0), HS_REACHED);
}

static void moving_obstacles_move_in_the_snapshot(void **state)
{
    (void)state;
    hs_world_t w;
    setup_world(0.0);
    g_sc.obj[1].x = -1000.0;
    g_sc.obj[1].y = 0.0;
    g_sc.obj[1].vx = 100.0; /* comes from the west */
    hs_world_init(&w, &g_sc);
    hs_body_t still = { 0.0, 0.0, 0.0 };
    for (int i = 0; i < 5; i++)
        assert_int_equal(hs_world_advance(&w, &still, 1.0), HS_RUNNING);
    hs_world_snapshot(&w, &g_env);
    assert_int_equal(g_env.obj[1].distance, 500 * 16);
    assert_int_equal(g_env.obj[1].heading, 270 * 16);
    /* it keeps coming: at t = 6.9 s the gap is 310 - 250 - 60 = 0 */
    assert_int_equal(hs_world_advance(&w, &still, 1.0), HS_RUNNING);
    assert_int_equal(hs_world_advance(&w, &still, 1.0), HS_COLLISION);
}

static void helpers(void **state)
{
    (void)state;
    assert_true(hs_wrap360(-90.0) == 270.0);
    assert_true(hs_wrap360(720.0) == 0.0);
    assert_true(fabs(hs_segment_distance(-5.0, 3.0, 5.0, 3.0) - 3.0) < 1e-12);
    assert_true(fabs(hs_segment_distance(3.0, 4.0, 6.0, 8.0) - 5.0) < 1e-12);
    assert_true(fabs(hs_segment_distance(3.0, 4.0, 3.0, 4.0) - 5.0) < 1e-12);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(snapshot_matches_hand_geometry),
        cmocka_unit_test(straight_and_sideways_motion),
        cmocka_unit_test(a_full_turn_on_an_arc_comes_back),
        cmocka_unit_test(long_steps_cannot_jump_over_an_obstacle),
        cmocka_unit_test(reaching_is_checked_along_the_step),
        cmocka_unit_test(moving_obstacles_move_in_the_snapshot),
        cmocka_unit_test(helpers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
