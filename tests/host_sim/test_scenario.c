/*
 * test_scenario.c - scenario files: a good one read back to the last field,
 * object motion (constant velocity, waypoints) at hand-computed times, and
 * the bad-input corpus with every exact message (ASan + UBSan). Issue 22:
 * the <goal> element and its tasks, obstacles from the robot description's
 * class mask, and a knowledge base without a class named "target".
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "hs_diag.h"
#include "hs_scenario.h"

static const char *const k_names[] = { "target", "obstacle" };
static const hs_classes_t k_classes = { k_names, 2, 4 };
#define K_OBSTACLES 0x2u /* robot.xml: <obstacle_class>obstacle</obstacle_class> */
static hs_scenario_t g_sc;

/* Load a corpus file, capturing every message, one per line. */
static char g_msgs[2048];
static rb_status_t load(const char *name)
{
    char path[512], one[512];
    (void)snprintf(path, sizeof path, "%s/scenario/%s", HS_CORPUS_DIR, name);
    g_msgs[0] = '\0';
    hs_diag_reset();
    /* hs_diag_capture keeps only the last message: load twice if needed */
    hs_diag_capture(one, sizeof one);
    rb_status_t st = hs_scenario_load(path, &k_classes, K_OBSTACLES, &g_sc);
    hs_diag_capture(NULL, 0);
    (void)snprintf(g_msgs, sizeof g_msgs, "%s", one);
    return st;
}

static void good_scenario_reads_every_field(void **state)
{
    (void)state;
    assert_int_equal(load("good.xml"), RB_OK);
    assert_int_equal(hs_diag_count(), 0);
    assert_string_equal(g_sc.name, "good");
    assert_true(g_sc.robot_heading == 90.0);
    assert_true(g_sc.robot_radius == 250.0);
    assert_int_equal(g_sc.n_obj, 3);
    assert_int_equal(g_sc.target, 0);
    assert_true(g_sc.obj[0].is_goal);
    assert_false(g_sc.obj[0].is_obstacle);
    assert_true(g_sc.obj[1].is_obstacle && g_sc.obj[2].is_obstacle);
    assert_false(g_sc.obj[1].is_goal);
    /* no <goal>: the target, task reach, as before issue 22 */
    assert_int_equal(g_sc.goal.task, HS_TASK_REACH);
    assert_false(g_sc.goal.given);
    assert_int_equal(g_sc.obj[1].cls, 1);
    assert_string_equal(g_sc.obj[2].name, "O2");
    assert_int_equal(g_sc.obj[2].n_wp, 2);
    assert_true(g_sc.time_slice == 0.10);
    assert_int_equal(g_sc.timeout_loops, 33);
    assert_true(g_sc.reach_distance == 40.0);
    double x, y;
    /* target: (0, 999) + (10, -20) mm/s * 1.5 s = (15, 969) */
    hs_scenario_position(&g_sc.obj[0], 1.5, &x, &y);
    assert_true(x == 15.0 && y == 969.0);
    /* O2: (-500,600) -> (500,600) over 2 s, then -> (500,1600) by 4 s, held */
    hs_scenario_position(&g_sc.obj[2], 0.5, &x, &y);
    assert_true(x == -250.0 && y == 600.0);
    hs_scenario_position(&g_sc.obj[2], 3.0, &x, &y);
    assert_true(x == 500.0 && y == 1100.0);
    hs_scenario_position(&g_sc.obj[2], 9.0, &x, &y);
    assert_true(x == 500.0 && y == 1600.0);
    /* still obstacle */
    hs_scenario_position(&g_sc.obj[1], 7.0, &x, &y);
    assert_true(x == 300.0 && y == 600.0);
}

typedef struct {
    const char *file;
    unsigned errors;
    const char *last; /* exact text of the last message */
} bad_t;

static const bad_t k_bad[] = {
    { "absurd_coord.xml", 1, "absurd_coord.xml:4: error: <target y=\"5e6\">: out of range [-1000000, 1000000] mm" },
    { "bad_name.xml", 1, "bad_name.xml:2: error: <scenario name=\"two words\">: a name is 1 to 63 characters of A-Z a-z 0-9 _ - ." },
    { "bad_time_slice.xml", 1, "bad_time_slice.xml:5: error: <time_slice>: 0.0005 is out of range [0.001, 1] s" },
    { "bad_timeout.xml", 1, "bad_timeout.xml:5: error: <timeout_loops>: 12.5 is not a whole number in [1, 1000000]" },
    { "doctype.xml", 1, "doctype.xml:2: error: DOCTYPE is not allowed: scenario files never use DTDs or entities" },
    { "duplicate_name.xml", 1, "duplicate_name.xml:5: error: duplicate object name 'A' (first on line 4)" },
    { "duplicate_robot.xml", 1, "duplicate_robot.xml:4: error: duplicate <robot>" },
    { "fractional_ms.xml", 1, "fractional_ms.xml:5: error: <time_slice>: 0.0125 is not a whole number of milliseconds" },
    { "malformed.xml", 1, "malformed.xml:4: error: malformed XML: mismatched tag" },
    { "missing_attr.xml", 1, "missing_attr.xml:4: error: <target> needs the attribute 'y'" },
    { "nan_coord.xml", 1, "nan_coord.xml:3: error: <robot y=\"nan\">: 'nan' is not a finite number" },
    { "no_robot.xml", 1, "no_robot.xml:2: error: <scenario> has no <robot>" },
    { "no_target.xml", 1, "no_target.xml:2: error: <scenario> has no <target>" },
    { "overlap_start.xml", 1, "overlap_start.xml:5: error: obstacle 'O1' overlaps the robot at the start (centres 223.6 mm apart, radii 250.0 + 50.0)" },
    { "text_in_scenario.xml", 1, "text_in_scenario.xml:3: error: unexpected text in <scenario>" },
    { "three_errors.xml", 3, "three_errors.xml:5: error: <obstacle radius=\"-4\">: out of range [0, 100000] mm" },
    { "two_targets.xml", 1, "two_targets.xml:5: error: a scenario has exactly one <target>; this is the second" },
    { "unknown_attr.xml", 1, "unknown_attr.xml:3: error: <robot> has no attribute 'colour' (allowed: x, y, heading, radius)" },
    { "unknown_element.xml", 1, "unknown_element.xml:5: error: unknown element <wall> in <scenario> (expected <robot>, <goal>, <target>, <obstacle>, <time_slice>, <timeout_loops>, <reach_distance>, <description>)" },
    { "velocity_and_waypoints.xml", 1, "velocity_and_waypoints.xml:6: error: <obstacle O1> has vx/vy: give either a velocity or waypoints, not both" },
    { "waypoint_order.xml", 1, "waypoint_order.xml:7: error: waypoint t=\"1\" must be later than 2 s" },
    /* issue 21: text and elements inside the elements that hold nothing, references in numbers */
    { "text_in_robot.xml", 1, "text_in_robot.xml:3: error: unexpected text in <robot>" },
    { "element_in_robot.xml", 1, "element_in_robot.xml:3: error: unknown element <wheel> in <robot> (it holds nothing)" },
    { "text_in_waypoint.xml", 1, "text_in_waypoint.xml:6: error: unexpected text in <waypoint>" },
    { "element_in_waypoint.xml", 1, "element_in_waypoint.xml:6: error: unknown element <speed> in <waypoint> (it holds nothing)" },
    { "char_ref_text.xml", 1, "char_ref_text.xml:5: error: <timeout_loops>: a number is written in digits, not with character or entity references" },
    { "char_ref_attr.xml", 1, "char_ref_attr.xml:4: error: <target>: attribute values are written out, not with character or entity references" },
    { "wrong_root.xml", 1, "wrong_root.xml:2: error: unknown root element <object> (expected <scenario>)" },
    /* issue 22: the goal and its task */
    { "goal_no_such_object.xml", 1, "goal_no_such_object.xml:5: error: <goal object=\"T2\">: no object of this scenario is named 'T2'" },
    { "goal_unknown_task.xml", 1, "goal_unknown_task.xml:5: error: <goal task=\"chase\">: unknown task (reach, follow or survive)" },
    { "goal_empty_band.xml", 1, "goal_empty_band.xml:5: error: <goal min=\"1200\" max=\"900\">: the band is empty (min must be below max)" },
    { "goal_follow_needs_band.xml", 1, "goal_follow_needs_band.xml:5: error: <goal task=\"follow\"> needs the attribute 'max'" },
    { "goal_distance_outside_band.xml", 1, "goal_distance_outside_band.xml:5: error: <goal distance=\"1000\">: outside the band [500, 900] mm" },
    { "goal_band_on_reach.xml", 1, "goal_band_on_reach.xml:5: error: <goal task=\"reach\"> has no attribute 'max' (the distance band is for task follow)" },
    { "goal_survive_object.xml", 1, "goal_survive_object.xml:5: error: <goal task=\"survive\"> takes no object: the task is to touch no obstacle until the timeout" },
    { "goal_reach_needs_object.xml", 1, "goal_reach_needs_object.xml:5: error: <goal task=\"reach\"> needs the attribute 'object'" },
    { "goal_reach_distance_on_follow.xml", 1, "goal_reach_distance_on_follow.xml:6: error: <reach_distance> is for task reach; this scenario's task is follow" },
    { "duplicate_goal.xml", 1, "duplicate_goal.xml:6: error: duplicate <goal>" },
    { "element_in_goal.xml", 1, "element_in_goal.xml:5: error: unknown element <band> in <goal> (it holds nothing)" },
    { "goal_four_errors.xml", 4, "goal_four_errors.xml:6: error: <reach_distance> is for task reach; this scenario's task is follow" },
};

static void bad_scenarios_report_every_error_exactly(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof k_bad / sizeof k_bad[0]; i++) {
        char want[600];
        (void)snprintf(want, sizeof want, "%s/scenario/%s", HS_CORPUS_DIR, k_bad[i].last);
        rb_status_t st = load(k_bad[i].file);
        if (strcmp(g_msgs, want) != 0 || hs_diag_count() != k_bad[i].errors)
            print_error("case %s (%u errors)\n  got:  %s\n  want: %s\n", k_bad[i].file, hs_diag_count(), g_msgs,
                        want);
        assert_int_equal(st, RB_ERR_ARG);
        assert_string_equal(g_msgs, want);
        assert_int_equal(hs_diag_count(), k_bad[i].errors);
    }
}

/* load_text's knowledge base and obstacle mask (MARMOT's unless a test says) */
static const hs_classes_t *g_text_classes = &k_classes;
static uint32_t g_text_obstacles = K_OBSTACLES;

/* Load text written to a temporary file (cases too big, or good ones, that
 * do not belong in the bad-input corpus). */
static rb_status_t load_text(const char *text)
{
    char path[] = "/tmp/test_scenario_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    g_msgs[0] = '\0';
    hs_diag_reset();
    hs_diag_capture(g_msgs, sizeof g_msgs);
    rb_status_t st = hs_scenario_load(path, g_text_classes, g_text_obstacles, &g_sc);
    hs_diag_capture(NULL, 0);
    remove(path);
    return st;
}

/* issue 21: 300 objects gave "too many objects" twice (at the KB's limit and
 * at the reader's 256) and a false "has no <target>" (the target came after
 * the limit) */
static void too_many_objects_is_one_error(void **state)
{
    (void)state;
    static char text[40000];
    size_t n = (size_t)snprintf(text, sizeof text, "<scenario name=\"many\">\n<robot x=\"0\" y=\"0\" radius=\"100\"/>\n");
    for (int i = 0; i < 300; i++)
        n += (size_t)snprintf(text + n, sizeof text - n, "<obstacle x=\"%d\" y=\"0\" radius=\"10\"/>\n", 1000 + 300 * i);
    (void)snprintf(text + n, sizeof text - n, "<target x=\"0\" y=\"5000\" radius=\"5\"/>\n</scenario>\n");
    assert_int_equal(load_text(text), RB_ERR_ARG);
    assert_int_equal(hs_diag_count(), 1);
    assert_non_null(strstr(g_msgs, ":7: error: too many objects: the knowledge base takes at most 4 per snapshot"));
}

/* issue 21: an unnamed object's default name (O2) clashed with a given one;
 * 1e-400 (an underflow) was "not a finite number" */
static void default_names_never_clash(void **state)
{
    (void)state;
    assert_int_equal(load_text("<scenario name=\"x\">\n<robot x=\"0\" y=\"0\" radius=\"250\"/>\n"
                               "<target x=\"0\" y=\"999\" radius=\"5\"/>\n"
                               "<obstacle name=\"O2\" x=\"900\" y=\"900\" radius=\"20\"/>\n"
                               "<obstacle x=\"-900\" y=\"900\" radius=\"1e-400\"/>\n"
                               "<obstacle name=\"O2.1\" x=\"-900\" y=\"1900\" radius=\"2\"/>\n</scenario>\n"),
                     RB_OK);
    assert_int_equal(hs_diag_count(), 0);
    assert_int_equal(g_sc.n_obj, 4);
    assert_string_equal(g_sc.obj[0].name, "T0");
    assert_string_equal(g_sc.obj[1].name, "O2");
    assert_string_equal(g_sc.obj[2].name, "O2.2"); /* O2 and O2.1 are given names */
    assert_string_equal(g_sc.obj[3].name, "O2.1");
    assert_true(g_sc.obj[2].radius == 0.0);
}

/* issue 22: no class name is built in. A knowledge base of person, wall and
 * marker, a robot that lists wall only: the goal is the object <goal> names,
 * a marker is neither goal nor obstacle (it may even overlap the robot at
 * the start), a wall is an obstacle. */
static const char *const k_names3[] = { "person", "wall", "marker" };
static const hs_classes_t k_classes3 = { k_names3, 3, 8 };

static void goal_names_the_object_and_robot_xml_the_obstacles(void **state)
{
    (void)state;
    g_text_classes = &k_classes3;
    g_text_obstacles = 0x2u; /* wall */
    rb_status_t st = load_text("<scenario name=\"f\">\n<robot x=\"0\" y=\"0\" radius=\"250\"/>\n"
                               "<marker x=\"100\" y=\"0\" radius=\"50\"/>\n"
                               "<person name=\"P\" x=\"0\" y=\"1500\" radius=\"200\" vx=\"0\" vy=\"250\"/>\n"
                               "<wall x=\"900\" y=\"900\" radius=\"100\"/>\n"
                               "<goal object=\"P\" task=\"follow\" min=\"800\" max=\"2200\" settle=\"2.5\"/>\n"
                               "</scenario>\n");
    assert_int_equal(st, RB_OK);
    assert_int_equal(hs_diag_count(), 0);
    assert_int_equal(g_sc.target, 1);
    assert_true(g_sc.goal.given);
    assert_int_equal(g_sc.goal.task, HS_TASK_FOLLOW);
    assert_true(g_sc.goal.band_min == 800.0 && g_sc.goal.band_max == 2200.0);
    assert_true(g_sc.goal.set_point == 1500.0); /* the band's middle */
    assert_true(g_sc.goal.settle_s == 2.5);
    assert_true(g_sc.obj[1].is_goal && !g_sc.obj[1].is_obstacle);
    assert_true(!g_sc.obj[0].is_goal && !g_sc.obj[0].is_obstacle);
    assert_true(g_sc.obj[2].is_obstacle);
    assert_string_equal(g_sc.obj[0].name, "O0");
    assert_string_equal(g_sc.obj[2].name, "O2");

    /* the person listed as an obstacle too: following it, touching it is a
     * collision (and it must not overlap the robot at the start) */
    g_text_obstacles = 0x3u;
    st = load_text("<scenario name=\"f\">\n<robot x=\"0\" y=\"0\" radius=\"250\"/>\n"
                   "<person name=\"P\" x=\"0\" y=\"300\" radius=\"200\"/>\n"
                   "<goal object=\"P\" task=\"follow\" min=\"800\" max=\"2200\"/>\n</scenario>\n");
    assert_int_equal(st, RB_ERR_ARG);
    assert_non_null(strstr(g_msgs, ":3: error: person 'P' overlaps the robot at the start"));

    /* survive: no goal object, the target gap is undefined */
    st = load_text("<scenario name=\"s\">\n<robot x=\"0\" y=\"0\" radius=\"250\"/>\n"
                   "<wall x=\"900\" y=\"900\" radius=\"100\"/>\n<goal task=\"survive\"/>\n</scenario>\n");
    assert_int_equal(st, RB_OK);
    assert_int_equal(g_sc.target, HS_NO_GOAL);
    assert_int_equal(g_sc.goal.task, HS_TASK_SURVIVE);

    /* without <goal> such a knowledge base has no goal: one error that says
     * how to name it */
    st = load_text("<scenario name=\"s\">\n<robot x=\"0\" y=\"0\" radius=\"250\"/>\n"
                   "<person x=\"0\" y=\"900\" radius=\"100\"/>\n</scenario>\n");
    assert_int_equal(st, RB_ERR_ARG);
    assert_int_equal(hs_diag_count(), 2);
    assert_non_null(strstr(g_msgs, ":1: error: the knowledge base has no object class 'target' for the goal: "
                                   "name the goal with <goal object=\"...\" task=\"...\"/>"));
    g_text_classes = &k_classes;
    g_text_obstacles = K_OBSTACLES;
}

/* issue 22: the goal of a reach is never an obstacle, whatever its class; a
 * target that is not the goal is an ordinary object (not an obstacle either) */
static void reach_goal_of_an_obstacle_class(void **state)
{
    (void)state;
    rb_status_t st = load_text("<scenario name=\"r\">\n<robot x=\"0\" y=\"0\" radius=\"250\"/>\n"
                               "<target name=\"T1\" x=\"0\" y=\"400\" radius=\"5\"/>\n"
                               "<obstacle name=\"O1\" x=\"0\" y=\"1500\" radius=\"50\"/>\n"
                               "<goal object=\"O1\"/>\n</scenario>\n");
    assert_int_equal(st, RB_OK);
    assert_int_equal(g_sc.target, 1);
    assert_int_equal(g_sc.goal.task, HS_TASK_REACH);
    assert_true(g_sc.obj[1].is_goal && !g_sc.obj[1].is_obstacle);
    assert_true(!g_sc.obj[0].is_goal && !g_sc.obj[0].is_obstacle);
    assert_string_equal(g_sc.obj[0].name, "T1");
}

static void missing_file_is_an_io_error(void **state)
{
    (void)state;
    char msg[256];
    hs_diag_capture(msg, sizeof msg);
    assert_int_equal(hs_scenario_load("no/such/file.xml", &k_classes, K_OBSTACLES, &g_sc), RB_ERR_IO);
    hs_diag_capture(NULL, 0);
    assert_string_equal(msg, "no/such/file.xml: error: cannot open: No such file or directory");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(good_scenario_reads_every_field),
        cmocka_unit_test(bad_scenarios_report_every_error_exactly),
        cmocka_unit_test(missing_file_is_an_io_error),
        cmocka_unit_test(too_many_objects_is_one_error),
        cmocka_unit_test(default_names_never_clash),
        cmocka_unit_test(goal_names_the_object_and_robot_xml_the_obstacles),
        cmocka_unit_test(reach_goal_of_an_obstacle_class),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
