/*
 * test_world.c - the simulated world: robot-centred snapshots against hand
 * geometry, exact arc integration, swept collision and reach checks; issue
 * 22: only obstacles collide, follow and survive do not end at the goal,
 * and the task judge (hs_task.c) on hand-made gaps.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "hs_task.h"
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
    g_sc.obj[0].is_goal = 1;
    g_sc.obj[0].cls = 0;
    g_sc.obj[0].x = 0.0;
    g_sc.obj[0].y = 1000.0;
    g_sc.obj[0].radius = 5.0;
    g_sc.obj[1].cls = 1;
    g_sc.obj[1].is_obstacle = 1;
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

/* target 3000 mm north, a 10 mm post 500 mm north, right in the way */
static void setup_post_in_the_way(void)
{
    setup_world(0.0);
    g_sc.obj[0].y = 3000.0;
    g_sc.obj[1].x = 0.0;
    g_sc.obj[1].y = 500.0;
    g_sc.obj[1].radius = 10.0;
}

static void long_steps_cannot_jump_over_an_obstacle(void **state)
{
    (void)state;
    hs_world_t w;
    setup_post_in_the_way();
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

/* issue 22: an object of a class robot.xml does not list is driven through;
 * a follow goal is never "reached" */
static void only_obstacles_collide_and_follow_never_reaches(void **state)
{
    (void)state;
    hs_world_t w;
    setup_post_in_the_way();
    g_sc.obj[1].is_obstacle = 0; /* e.g. a marker on the floor */
    hs_world_init(&w, &g_sc);
    assert_true(isinf(w.min_clearance));
    hs_body_t fast = { 1000.0, 0.0, 0.0 };
    assert_int_equal(hs_world_advance(&w, &fast, 1.0), HS_RUNNING); /* through it */
    assert_int_equal(w.hit, -1);
    g_sc.goal.task = HS_TASK_FOLLOW;
    /* y = 1000 -> 3000: through the goal, but following is not reaching */
    hs_body_t on = { 2000.0, 0.0, 0.0 };
    assert_int_equal(hs_world_advance(&w, &on, 1.0), HS_RUNNING);
    assert_true(fabs(w.target_gap - (-5.0)) < 1e-9); /* centre 0 mm from its centre, radius 5 */
    /* survive: no goal object at all */
    setup_world(0.0);
    g_sc.obj[0].is_goal = 0;
    g_sc.target = HS_NO_GOAL;
    g_sc.goal.task = HS_TASK_SURVIVE;
    hs_world_init(&w, &g_sc);
    assert_true(isnan(w.target_gap));
}

/* the judge, on gaps set by hand: band [1000, 2000], set point 1500,
 * settle 1 s, loops of 0.5 s */
static void follow_is_judged_after_settle(void **state)
{
    (void)state;
    hs_world_t w;
    hs_judge_t j;
    memset(&g_sc, 0, sizeof g_sc);
    g_sc.goal.task = HS_TASK_FOLLOW;
    g_sc.goal.band_min = 1000.0;
    g_sc.goal.band_max = 2000.0;
    g_sc.goal.set_point = 1500.0;
    g_sc.goal.settle_s = 1.0;
    memset(&w, 0, sizeof w);
    w.sc = &g_sc;
    hs_judge_init(&j, &g_sc);
    static const double gap[] = { 3000.0, 2500.0, 1800.0, 1400.0, 2100.0, 1500.0 };
    for (int i = 0; i < 6; i++) {
        w.t = 0.5 * (i + 1);
        w.target_gap = gap[i];
        hs_judge_loop(&j, &w, 0.5);
    }
    /* t = 0.5 and 1.0 are not judged (settle); 1800, 1400, 2100, 1500 are:
     * errors 300, 100, 600, 0 -> mean 250, max 600; 3 of 4 loops in band */
    assert_int_equal(j.judged, 4);
    assert_int_equal(j.in_band, 3);
    assert_true(fabs(j.judged_s - 2.0) < 1e-12 && fabs(j.in_band_s - 1.5) < 1e-12);
    assert_true(fabs(j.err_sum / j.judged - 250.0) < 1e-9 && j.err_max == 600.0);
    assert_int_equal(hs_judge_end(&j, HS_RUNNING), HS_OUT_OF_BAND);
    assert_int_equal(hs_judge_end(&j, HS_COLLISION), HS_COLLISION);
    assert_false(hs_outcome_success(HS_OUT_OF_BAND));
    /* the same run without the excursion: in band */
    hs_judge_init(&j, &g_sc);
    for (int i = 0; i < 6; i++) {
        w.t = 0.5 * (i + 1);
        w.target_gap = i == 4 ? 1900.0 : gap[i];
        hs_judge_loop(&j, &w, 0.5);
    }
    assert_int_equal(hs_judge_end(&j, HS_RUNNING), HS_IN_BAND);
    assert_true(hs_outcome_success(HS_IN_BAND));
    assert_string_equal(hs_outcome_name(HS_IN_BAND), "in_band");
    /* nothing judged (settle as long as the run) is not in band */
    hs_judge_init(&j, &g_sc);
    assert_int_equal(hs_judge_end(&j, HS_RUNNING), HS_OUT_OF_BAND);
    /* survive and reach at the timeout */
    g_sc.goal.task = HS_TASK_SURVIVE;
    assert_int_equal(hs_judge_end(&j, HS_RUNNING), HS_SURVIVED);
    assert_int_equal(hs_judge_end(&j, HS_COLLISION), HS_COLLISION);
    g_sc.goal.task = HS_TASK_REACH;
    assert_int_equal(hs_judge_end(&j, HS_RUNNING), HS_TIMEOUT);
    assert_int_equal(hs_judge_end(&j, HS_REACHED), HS_REACHED);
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
        cmocka_unit_test(only_obstacles_collide_and_follow_never_reaches),
        cmocka_unit_test(follow_is_judged_after_settle),
        cmocka_unit_test(helpers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
