/*
 * test_engine_stages.c - each stage of the inference engine on its own,
 * against values computed by hand from tests/engine/bases/stages (a frozen
 * copy of the first MARMOT base):
 *
 *   distance: touch(0,0,20,60) close(0,0,300,500) near(300,500,700,1000)
 *             far(700,1000,1500,2000) very_far(1500,2000,4000,4000)   [mm]
 *   heading:  N untrapeze(0,45,315,360), NE tri(0,45,90), E tri(45,90,135) ...
 *   speed:    stop tri(-50,0,50) slow tri(0,100,200) medium tri(100,250,400)
 *             fast trap(300,450,600,600)                               [mm/s]
 *   reach_target weight 0.6, trigger NOT(obstacle close) >= 0.05
 *   avoid_obstacles weight 1.0, trigger obstacle close OR near >= 0.1, hyst 0.05
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "rb_engine_internal.h"
#include "rb_q15.h"
#include "snapshot_fixture.h"

#define Q15(x) ((rb_q15_t)((x) * 32768.0 + 0.5))

enum { TOUCH, CLOSE, NEAR, FAR, VERY_FAR, HN, HNE, HE, HSE, HS, HSW, HW, HNW };

static rb_engine_t eng;
static rb_snapshot_t snap;
static rb_output_t out;

static int setup(void **state)
{
    (void)state;
    memset(&snap, 0, sizeof snap);
    memset(&out, 0, sizeof out);
    return rb_engine_init(&eng, &rb_kb) == RB_OK ? 0 : -1;
}

static void add(uint8_t cls, double dist_mm, double heading_deg, double radius_mm)
{
    snapshot_add(&snap, cls, dist_mm, heading_deg, radius_mm);
}

/* index of the map cell of `cls` made of exactly these mfs */
static int cell_of(uint8_t cls, int n, const uint16_t *mf)
{
    for (int c = 0; c < RB_KB_N_CELLS; c++) {
        const rb_cell_t *cell = &rb_kb.cells[c];
        if (cell->cls != cls || cell->n_terms != n) {
            continue;
        }
        int same = 1;
        for (int t = 0; t < n; t++) {
            same &= cell->mf[t] == mf[t];
        }
        if (same) {
            return c;
        }
    }
    fail_msg("no such cell");
    return -1;
}

static void test_mf_names_match_this_test(void **state)
{
    (void)state;
    /* the enum above mirrors the generated order: variable, then set */
    assert_int_equal(RB_KB_N_MFS, 13);
    assert_int_equal(rb_kb.mfs[CLOSE].var, 0);
    assert_int_equal(rb_kb.mfs[HN].var, 1);
    assert_int_equal(rb_kb.mfs[HNW].n, 91); /* 270..360 at 1 deg */
}

static void test_trapezoid_edges(void **state)
{
    (void)state;
    assert_int_equal(rb_fuzzify_degree(&rb_kb, CLOSE, MM(0)), 32768);
    assert_int_equal(rb_fuzzify_degree(&rb_kb, CLOSE, MM(300)), 32768);
    assert_int_equal(rb_fuzzify_degree(&rb_kb, CLOSE, MM(400)), 16384); /* (500-400)/200 */
    assert_int_equal(rb_fuzzify_degree(&rb_kb, CLOSE, MM(500)), 0);
    assert_int_equal(rb_fuzzify_degree(&rb_kb, CLOSE, MM(3000)), 0);
    assert_int_equal(rb_fuzzify_degree(&rb_kb, NEAR, MM(400)), 16384); /* (400-300)/200 */
    assert_int_equal(rb_fuzzify_degree(&rb_kb, NEAR, MM(850)), 16384); /* (1000-850)/300 */
    assert_int_equal(rb_fuzzify_degree(&rb_kb, NEAR, MM(299)), 0);
    assert_int_equal(rb_fuzzify_degree(&rb_kb, VERY_FAR, MM(4000)), 32768); /* right shoulder */
    assert_int_equal(rb_fuzzify_degree(&rb_kb, VERY_FAR, MM(1750)), 16384);
    /* between grid points (step 4 mm): 401 mm -> 99/200 = 0.495 -> 16220.16 */
    int d = (int)rb_fuzzify_degree(&rb_kb, CLOSE, MM(401)) - 16220;
    assert_true(d >= -1 && d <= 1);
}

static void test_untrapeze_wraps_at_0_and_360(void **state)
{
    (void)state;
    assert_int_equal(rb_fuzzify_degree(&rb_kb, HN, MM(0)), 32768);
    assert_int_equal(rb_fuzzify_degree(&rb_kb, HN, MM(22.5)), 16384);  /* 1 - 22.5/45 */
    assert_int_equal(rb_fuzzify_degree(&rb_kb, HN, MM(45)), 0);
    assert_int_equal(rb_fuzzify_degree(&rb_kb, HN, MM(180)), 0);
    assert_int_equal(rb_fuzzify_degree(&rb_kb, HN, MM(337.5)), 16384); /* (337.5-315)/45 */
    /* 359.9375 deg: (359.9375 - 315) / 45 = 0.998611 -> 32722.5; the table
     * interpolates 32039 + (729 * 15 >> 4) = 32722 */
    assert_int_equal(rb_fuzzify_degree(&rb_kb, HN, 5759), 32722);
    assert_int_equal(rb_fuzzify_degree(&rb_kb, HNE, MM(22.5)), 16384);
    assert_int_equal(rb_fuzzify_degree(&rb_kb, HNW, MM(337.5)), 16384);
    /* headings are normalised before the lookup: -90 is 270, 720 is 0 */
    rb_object_t o = { 1u, { 0u, 0u, 0u }, MM(100), MM(-90), 0 };
    assert_int_equal(rb_fuzzify_source(&rb_kb.invars[1], &o), MM(270));
    o.heading = MM(720);
    assert_int_equal(rb_fuzzify_source(&rb_kb.invars[1], &o), 0);
    o.heading = MM(-0.0625);
    assert_int_equal(rb_fuzzify_source(&rb_kb.invars[1], &o), 5759);
}

static void test_clearance_is_distance_minus_radius(void **state)
{
    (void)state;
    rb_object_t o = { 1u, { 0u, 0u, 0u }, MM(450), 0, MM(150) };
    assert_int_equal(rb_fuzzify_source(&rb_kb.invars[0], &o), MM(300));
    o.radius = MM(600); /* inside the object: clearance 0, never negative */
    assert_int_equal(rb_fuzzify_source(&rb_kb.invars[0], &o), 0);
    o.distance = MM(90000);
    o.radius = 0; /* beyond the domain: clamped to 4000 mm */
    assert_int_equal(rb_fuzzify_source(&rb_kb.invars[0], &o), MM(4000));
}

static void test_tnorm_tconorm_identities(void **state)
{
    (void)state;
    for (uint8_t op = 0; op < 3u; op++) {
        for (uint32_t x = 0; x <= 32768u; x += 1024u) {
            rb_q15_t v = (rb_q15_t)x;
            assert_int_equal(rb_q15_tnorm(op, v, RB_Q15_ONE), v);   /* 1 is neutral */
            assert_int_equal(rb_q15_tnorm(op, v, 0u), 0);           /* 0 absorbs */
            assert_int_equal(rb_q15_tconorm(op, v, 0u), v);         /* 0 is neutral */
            assert_int_equal(rb_q15_tconorm(op, v, RB_Q15_ONE), RB_Q15_ONE);
            for (uint32_t y = 0; y <= 32768u; y += 4096u) {
                rb_q15_t w = (rb_q15_t)y;
                assert_int_equal(rb_q15_tnorm(op, v, w), rb_q15_tnorm(op, w, v));
                assert_int_equal(rb_q15_tconorm(op, v, w), rb_q15_tconorm(op, w, v));
            }
        }
    }
    /* hand values: 0.5*0.5, max(0.75+0.5-1,0), 0.5+0.5-0.25, min(0.75+0.5,1) */
    assert_int_equal(rb_q15_tnorm(RB_TNORM_PRODUCT, Q15(0.5), Q15(0.5)), Q15(0.25));
    assert_int_equal(rb_q15_tnorm(RB_TNORM_LUKASIEWICZ, Q15(0.75), Q15(0.5)), Q15(0.25));
    assert_int_equal(rb_q15_tnorm(RB_TNORM_LUKASIEWICZ, Q15(0.25), Q15(0.5)), 0);
    assert_int_equal(rb_q15_tconorm(RB_TCONORM_PROBSUM, Q15(0.5), Q15(0.5)), Q15(0.75));
    assert_int_equal(rb_q15_tconorm(RB_TCONORM_BOUNDED, Q15(0.75), Q15(0.5)), RB_Q15_ONE);
    assert_int_equal(rb_q15_tconorm(RB_TCONORM_BOUNDED, Q15(0.25), Q15(0.5)), Q15(0.75));
    /* ordering: luk <= product <= min and max <= probsum <= bounded */
    rb_q15_t a = Q15(0.6);
    rb_q15_t b = Q15(0.7);
    assert_true(rb_q15_tnorm(2, a, b) <= rb_q15_tnorm(1, a, b));
    assert_true(rb_q15_tnorm(1, a, b) <= rb_q15_tnorm(0, a, b));
    assert_true(rb_q15_tconorm(0, a, b) <= rb_q15_tconorm(1, a, b));
    assert_true(rb_q15_tconorm(1, a, b) <= rb_q15_tconorm(2, a, b));
}

static void test_object_map_keeps_degrees_of_one_object_together(void **state)
{
    (void)state;
    /* one obstacle close but east, one far but north */
    add(RB_KB_CLASS_OBSTACLE, 100, 90, 0);
    add(RB_KB_CLASS_OBSTACLE, 1200, 0, 0);
    rb_fuzzify_cells(&eng, &snap);
    const uint16_t close_n[2] = { CLOSE, HN };
    const uint16_t close_e[2] = { CLOSE, HE };
    const uint16_t near_n[2] = { NEAR, HN };
    const uint16_t close_only[1] = { CLOSE };
    /* close AND N: obstacle 1 is close (1) but not N (0), obstacle 2 is N
     * (1) but not close (0): max(min(1,0), min(0,1)) = 0, never 1 */
    assert_int_equal(eng.cell[cell_of(RB_KB_CLASS_OBSTACLE, 2, close_n)], 0);
    assert_int_equal(eng.cell[cell_of(RB_KB_CLASS_OBSTACLE, 2, close_e)], 32768);
    /* near AND N: obstacle 2 at 1200 mm is not near (near ends at 1000) */
    assert_int_equal(eng.cell[cell_of(RB_KB_CLASS_OBSTACLE, 2, near_n)], 0);
    /* a lone predicate is the OR over the objects */
    assert_int_equal(eng.cell[cell_of(RB_KB_CLASS_OBSTACLE, 1, close_only)], 32768);
    /* no target in the snapshot: every target cell is 0 (OR of nothing) */
    for (int c = rb_kb.classes[RB_KB_CLASS_TARGET].first_cell, k = 0;
         k < rb_kb.classes[RB_KB_CLASS_TARGET].n_cells; c++, k++) {
        assert_int_equal(eng.cell[c], 0);
    }
}

static void test_threshold_skips_a_behaviour_and_its_rules(void **state)
{
    (void)state;
    add(RB_KB_CLASS_TARGET, 3000, 0, 5);
    assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_OK);
    /* no obstacle: avoid's trigger is 0 < 0.1, its 48 rules are skipped */
    assert_int_equal(out.active[RB_KB_BEH_AVOID_OBSTACLES], 0);
    assert_int_equal(out.activation[RB_KB_BEH_AVOID_OBSTACLES], 0);
    assert_int_equal(out.active[RB_KB_BEH_REACH_TARGET], 1);
    assert_int_equal(out.rules_evaluated, rb_kb.behaviours[RB_KB_BEH_REACH_TARGET].n_rules);
    assert_int_equal(out.rules_evaluated, 33);
    add(RB_KB_CLASS_OBSTACLE, 800, 180, 0); /* near = (1000-800)/300 = 0.667 */
    assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_OK);
    assert_int_equal(out.rules_evaluated, 81);
    assert_int_equal(out.activation[RB_KB_BEH_AVOID_OBSTACLES], 21845);
}

static void test_hysteresis_keeps_a_behaviour_on(void **state)
{
    (void)state;
    snap.count = 1;
    snap.obj[0] = (rb_object_t){ RB_KB_CLASS_OBSTACLE, { 0u, 0u, 0u }, MM(964), MM(180), 0 };
    /* near at 964 mm = 36/300 = 0.12: above the 0.1 threshold */
    (void)rb_engine_step(&eng, &snap, &out);
    assert_int_equal(out.active[RB_KB_BEH_AVOID_OBSTACLES], 1);
    /* 979 mm: 0.07, below 0.1 but above 0.1 - 0.05: stays on */
    snap.obj[0].distance = MM(979);
    (void)rb_engine_step(&eng, &snap, &out);
    assert_int_equal(out.active[RB_KB_BEH_AVOID_OBSTACLES], 1);
    /* 988 mm: 0.04, below 0.05: off */
    snap.obj[0].distance = MM(988);
    (void)rb_engine_step(&eng, &snap, &out);
    assert_int_equal(out.active[RB_KB_BEH_AVOID_OBSTACLES], 0);
    /* back at 979 mm it stays off: 0.07 < 0.1 */
    snap.obj[0].distance = MM(979);
    (void)rb_engine_step(&eng, &snap, &out);
    assert_int_equal(out.active[RB_KB_BEH_AVOID_OBSTACLES], 0);
}

static void test_scale_desirability_and_exact_centroid(void **state)
{
    (void)state;
    /* target very far at 22.5 deg: N = NE = 0.5, very_far = 1; reach's
     * desirability 0.6 * 1; scale form: fast clipped at 0.5 * 0.6 = 0.3.
     * Closed form for trap(300,450,600,600) clipped at h:
     *   A = 300h - 75h^2, M(about 300) = 45000h - 3750h^3
     *   h = 0.3: 300 + 13398.75 / 83.25 = 460.946 mm/s -> 7375.1 in Q4 */
    add(RB_KB_CLASS_TARGET, 3005, 22.5, 5);
    assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_OK);
    int speed = (int)out.value[RB_KB_OUT_SPEED];
    assert_true(speed >= 7374 && speed <= 7376);
    /* phy: N and NE, equal triangles, equal heights: 22.5 deg exactly */
    assert_int_equal(out.value[RB_KB_OUT_PHY], MM(22.5));
    assert_int_equal(out.value[RB_KB_OUT_JOG], 0);
}

static void set_alpha(int first, const double *h, int n)
{
    for (int s = 0; s < RB_KB_N_OUTSETS; s++) {
        eng.alpha[s] = 0u;
    }
    for (int j = 0; j < n; j++) {
        eng.alpha[first + j] = Q15(h[j]);
    }
}

static void test_centroid_of_two_sets(void **state)
{
    (void)state;
    /* stop (area 50, centre 0) and fast (area 225, centre 483.33) at 1:
     * 225 * 483.333 / 275 = 395.4545 mm/s -> 6327.3 in Q4 */
    const double h[4] = { 1.0, 0.0, 0.0, 1.0 };
    set_alpha(rb_kb.outvars[RB_KB_OUT_SPEED].first_set, h, 4);
    int32_t v = 0;
    assert_int_equal(rb_defuzz_output(&eng, RB_KB_OUT_SPEED, &v), RB_OUT_FIRED);
    assert_true(v >= 6326 && v <= 6328);
}

static void test_circular_defuzzification(void **state)
{
    (void)state;
    int first = rb_kb.outvars[RB_KB_OUT_PHY].first_set; /* N NE E SE S SW W NW */
    int32_t v = -1;
    const double ne_nw[8] = { 0, 0.5, 0, 0, 0, 0, 0, 0.5 };
    set_alpha(first, ne_nw, 8);
    assert_int_equal(rb_defuzz_output(&eng, RB_KB_OUT_PHY, &v), RB_OUT_FIRED);
    assert_int_equal(v, 0); /* NE + NW is N, never S */
    const double e_s[8] = { 0, 0, 0.8, 0, 0.8, 0, 0, 0 };
    set_alpha(first, e_s, 8);
    (void)rb_defuzz_output(&eng, RB_KB_OUT_PHY, &v);
    assert_int_equal(v, MM(135));
    /* N at 1 and NW at 1: the mean of 0 and -45 is -22.5 = 337.5 */
    const double n_nw[8] = { 1, 0, 0, 0, 0, 0, 0, 1 };
    set_alpha(first, n_nw, 8);
    (void)rb_defuzz_output(&eng, RB_KB_OUT_PHY, &v);
    assert_int_equal(v, MM(337.5));
    /* E and W at equal weight cancel exactly: no mean direction, so no
     * window; unsure, the default (before: the first set, N, 0 deg, a way
     * that no rule chose). So do N, E, S and W all at 0.7. */
    const double e_w[8] = { 0, 0, 1, 0, 0, 0, 1, 0 };
    const double news[8] = { 0.7, 0, 0.7, 0, 0.7, 0, 0.7, 0 };
    const double *cancel[2] = { e_w, news };
    for (int c = 0; c < 2; c++) {
        set_alpha(first, cancel[c], 8);
        v = -1;
        assert_int_equal(rb_defuzz_output(&eng, RB_KB_OUT_PHY, &v), RB_OUT_DEFAULT);
        assert_int_equal(v, rb_kb.outvars[RB_KB_OUT_PHY].default_value);
    }
    /* E at 1 and W at 0.5 do not cancel: the window is E's, and W, exactly
     * opposite it, counts half at each end, at the window's centre */
    const double e_hw[8] = { 0, 0, 1, 0, 0, 0, 0.5, 0 };
    set_alpha(first, e_hw, 8);
    assert_int_equal(rb_defuzz_output(&eng, RB_KB_OUT_PHY, &v), RB_OUT_FIRED);
    assert_int_equal(v, MM(90));
}

static void test_no_rule_fired_is_a_status(void **state)
{
    (void)state;
    /* empty snapshot: reach's trigger NOT(close) = 1 but no target cell is
     * above 0: nothing fires, every output takes its default (stop) */
    assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_DEFAULTED);
    for (int o = 0; o < RB_KB_N_OUTPUTS; o++) {
        assert_int_equal(out.out_status[o], RB_OUT_DEFAULT);
        assert_int_equal(out.value[o], rb_kb.outvars[o].default_value);
    }
    /* below min_activation (1/16): still "no rule fired" */
    const double weak[4] = { 0.0, 0.05, 0.0, 0.0 };
    set_alpha(rb_kb.outvars[RB_KB_OUT_SPEED].first_set, weak, 4);
    int32_t v = 123;
    assert_int_equal(rb_defuzz_output(&eng, RB_KB_OUT_SPEED, &v), RB_OUT_DEFAULT);
    assert_int_equal(v, 0);
}

static void test_bad_snapshots_get_a_status_and_the_safe_outputs(void **state)
{
    (void)state;
    add(RB_KB_CLASS_TARGET, 3000, 0, 5);
    snap.obj[0].cls = RB_KB_N_CLASSES; /* unknown class */
    assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_ERR_BAD_CLASS);
    assert_int_equal(out.value[RB_KB_OUT_SPEED], 0);
    assert_int_equal(out.rules_evaluated, 0);
    snap.obj[0].cls = RB_KB_CLASS_TARGET;
    snap.obj[0].distance = -1;
    assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_ERR_RANGE);
    snap.obj[0].distance = MM(RB_CFG_MAX_DISTANCE_MM) + 1;
    assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_ERR_RANGE);
    snap.obj[0].distance = MM(3000);
    snap.obj[0].heading = MM(RB_CFG_MAX_HEADING_DEG) + 1;
    assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_ERR_RANGE);
    snap.obj[0].heading = 0;
    snap.obj[0].radius = -16;
    assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_ERR_RANGE);
    snap.obj[0].radius = MM(5);
    snap.count = RB_KB_MAX_OBJECTS + 1;
    assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_ERR_TOO_MANY_OBJECTS);
    snap.count = 1;
    assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_OK);
    assert_int_equal(rb_engine_step(NULL, &snap, &out), RB_ERR_NULL);
    assert_int_equal(rb_engine_step(&eng, NULL, &out), RB_ERR_NULL);
    assert_int_equal(rb_engine_step(&eng, &snap, NULL), RB_ERR_NULL);
}

/* rb_fuzzify_cells gathers the limits over its one pass and tests them
 * after it: the status is still that of the first bad object in snapshot
 * order (class first within an object), and a value that only the fast
 * filter doubts (a distance beyond 2^20 - 1 in Q4, a heading near the
 * limit) is still in range. */
static void test_the_first_bad_object_names_the_status(void **state)
{
    (void)state;
    add(RB_KB_CLASS_TARGET, 3000, 0, 5);
    add(RB_KB_CLASS_TARGET, 2000, 30, 5);
    /* out of range before a class beyond the arrays: RB_ERR_RANGE */
    snap.obj[0].distance = -1;
    snap.obj[1].cls = 255u;
    assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_ERR_RANGE);
    assert_int_equal(out.value[RB_KB_OUT_SPEED], 0);
    /* the same two the other way round: RB_ERR_BAD_CLASS */
    snap.obj[0].distance = MM(3000);
    snap.obj[0].cls = 255u;
    snap.obj[1].cls = RB_KB_CLASS_TARGET;
    snap.obj[1].heading = -MM(RB_CFG_MAX_HEADING_DEG) - 1;
    assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_ERR_BAD_CLASS);
    /* a class the base has not, after an object out of range: RB_ERR_RANGE */
    snap.obj[0].cls = RB_KB_CLASS_TARGET;
    snap.obj[0].radius = MM(RB_CFG_MAX_DISTANCE_MM) + 1;
    snap.obj[1].cls = RB_KB_N_CLASSES;
    assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_ERR_RANGE);
    /* a class the base has not, every object in range: RB_ERR_BAD_CLASS,
     * also for one far beyond every gate. In this build the class is at
     * RB_CFG_MAX_CLASSES and stops the pass; in test_engine_stages_max8
     * (RB_CFG_MAX_CLASSES 8) it is below it, listed by its class's
     * all-open gate, and found after the pass by its end[] */
    snap.obj[0].radius = MM(5);
    snap.obj[1].heading = MM(30);
    snap.obj[1].cls = RB_KB_N_CLASSES;
    assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_ERR_BAD_CLASS);
    assert_int_equal(out.value[RB_KB_OUT_SPEED], 0);
    snap.obj[1].distance = MM(RB_CFG_MAX_DISTANCE_MM);
    assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_ERR_BAD_CLASS);
    if ((unsigned)RB_CFG_MAX_CLASSES - 1u > (unsigned)RB_KB_N_CLASSES) {
        /* the last class below the maximum (test_engine_stages_max8) */
        snap.obj[1].cls = (uint8_t)(RB_CFG_MAX_CLASSES - 1u);
        assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_ERR_BAD_CLASS);
    }
    /* the same objects with a class the base has: the step runs */
    snap.obj[1].distance = MM(2000);
    snap.obj[1].cls = RB_KB_CLASS_TARGET;
    const rb_status_t ran = rb_engine_step(&eng, &snap, &out);
    assert_true(ran == RB_OK || ran == RB_DEFAULTED);
    /* out of range only in the last object: RB_ERR_RANGE */
    snap.obj[1].heading = -MM(RB_CFG_MAX_HEADING_DEG) - 1;
    assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_ERR_RANGE);
    /* the limits themselves are in range, the largest distance beyond the
     * fast filter's 2^20 - 1 included: the step runs */
    snap.obj[1].heading = -MM(RB_CFG_MAX_HEADING_DEG);
    snap.obj[1].distance = MM(RB_CFG_MAX_DISTANCE_MM);
    snap.obj[0].heading = MM(RB_CFG_MAX_HEADING_DEG);
    assert_true(MM(RB_CFG_MAX_DISTANCE_MM) > (1 << 20) - 1);
    const rb_status_t st = rb_engine_step(&eng, &snap, &out);
    assert_true(st == RB_OK || st == RB_DEFAULTED);
}

static void test_init_rejects_mismatched_tables(void **state)
{
    (void)state;
    rb_kb_t bad = rb_kb;
    bad.format = RB_KB_FORMAT_VERSION + 1u;
    rb_engine_t e2;
    assert_int_equal(rb_engine_init(&e2, &bad), RB_ERR_KB);
    /* an engine whose init failed refuses to step */
    assert_int_equal(rb_engine_step(&e2, &snap, &out), RB_ERR_NULL);
    bad = rb_kb;
    bad.n_rules = (uint16_t)(bad.n_rules - 1u);
    assert_int_equal(rb_engine_init(&e2, &bad), RB_ERR_KB);
    /* a program that reads a cell past the end is caught at init */
    static uint16_t code[RB_KB_N_CODE];
    memcpy(code, rb_kb.code, sizeof code);
    code[rb_kb.rules[0].ante.code] = RB_OP(RB_OP_CELL, RB_KB_N_CELLS);
    bad = rb_kb;
    bad.code = code;
    assert_int_equal(rb_engine_init(&e2, &bad), RB_ERR_KB);
    assert_int_equal(rb_engine_init(NULL, &rb_kb), RB_ERR_NULL);
}

/* The tables of format 2 that let the step skip its tests (buckets,
 * sentinels, region sets, grids, rule shortcuts, precomputed lengths) are
 * each checked at init: a copy is accepted as it is, and refused with any
 * one entry changed. */
static void test_init_rejects_bad_fast_tables(void **state)
{
    (void)state;
    static uint8_t buckets[RB_KB_N_BUCKETS];
    static int32_t knots[RB_KB_N_KNOTS];
    static rb_rset_t rsets[RB_KB_N_RSETS];
    static uint16_t grid[RB_KB_N_GRID];
    static rb_guarded_t guarded[RB_KB_N_GUARDED];
    static rb_outset_t outsets[RB_KB_N_OUTSETS];
    static rb_class_t classes[RB_KB_N_CLASSES];
    memcpy(buckets, rb_kb.buckets, sizeof buckets);
    memcpy(knots, rb_kb.knots, sizeof knots);
    memcpy(rsets, rb_kb.rsets, sizeof rsets);
    memcpy(grid, rb_kb.grid, sizeof grid);
    memcpy(guarded, rb_kb.guarded, sizeof guarded);
    memcpy(outsets, rb_kb.outsets, sizeof outsets);
    memcpy(classes, rb_kb.classes, sizeof classes);
    rb_kb_t copy = rb_kb;
    copy.buckets = buckets;
    copy.knots = knots;
    copy.rsets = rsets;
    copy.grid = grid;
    copy.guarded = guarded;
    copy.outsets = outsets;
    copy.classes = classes;
    rb_engine_t e2;
    assert_int_equal(rb_engine_init(&e2, &copy), RB_OK);

    /* the stages base has a fast grid class and a two-cell rule shortcut */
    uint16_t fast = RB_KB_N_CLASSES;
    for (uint16_t c = 0; c < RB_KB_N_CLASSES; c++) {
        if (classes[c].map == RB_MAP_GRID && classes[c].fast != 0u) {
            fast = c;
        }
    }
    assert_true(fast < RB_KB_N_CLASSES);
    uint16_t shortcut = RB_KB_N_GUARDED;
    for (uint16_t g = 0; g < RB_KB_N_GUARDED; g++) {
        if (guarded[g].other < RB_KB_N_CELLS) {
            shortcut = g;
        }
    }
    assert_true(shortcut < RB_KB_N_GUARDED);

    buckets[1]++;
    assert_int_equal(rb_engine_init(&e2, &copy), RB_ERR_KB);
    buckets[1]--;
    knots[rb_kb.invars[0].first_knot - 1u] = 0; /* the INT32_MIN sentinel */
    assert_int_equal(rb_engine_init(&e2, &copy), RB_ERR_KB);
    knots[rb_kb.invars[0].first_knot - 1u] = INT32_MIN;
    uint16_t r0 = classes[fast].first_rset_a;
    rsets[r0].base = RB_KB_N_MF_POINTS; /* reads past the degrees */
    assert_int_equal(rb_engine_init(&e2, &copy), RB_ERR_KB);
    rsets[r0] = rb_kb.rsets[r0];
    classes[fast].k_a = RB_CFG_MAX_REGION_SETS + 1u; /* more than the maps' arrays hold */
    assert_int_equal(rb_engine_init(&e2, &copy), RB_ERR_IMG_MAX_REGION_SETS);
    classes[fast] = rb_kb.classes[fast];
    grid[classes[fast].first_grid] = RB_KB_N_CELLS + 1u; /* the constant 1, never a map cell */
    assert_int_equal(rb_engine_init(&e2, &copy), RB_ERR_KB);
    grid[classes[fast].first_grid] = rb_kb.grid[classes[fast].first_grid];
    guarded[shortcut].other = (uint16_t)((guarded[shortcut].other + 1u) % RB_KB_N_CELLS); /* not the rule's */
    assert_int_equal(rb_engine_init(&e2, &copy), RB_ERR_KB);
    guarded[shortcut] = rb_kb.guarded[shortcut];
    outsets[0].len++;
    assert_int_equal(rb_engine_init(&e2, &copy), RB_ERR_KB);
    outsets[0] = rb_kb.outsets[0];
    /* n_guarded is the table's length (an image's section count): the
     * cells' lists must end inside it */
    copy.n_guarded = (uint16_t)(rb_kb.guard_first[RB_KB_N_CELLS] - 1u);
    assert_int_equal(rb_engine_init(&e2, &copy), RB_ERR_KB);
    copy.n_guarded = RB_KB_N_GUARDED;
    assert_int_equal(rb_engine_init(&e2, &copy), RB_OK); /* all restored */
}

/* Which objects the maps need (eng->gate, set at init) is exactly the
 * class's gate applied to the clamped value, for the stages base and for
 * copies whose domains and gates make the clamp matter. A class whose
 * var_a reads neither clearance nor distance maps every object. */
static void check_gates(const rb_kb_t *kb)
{
    rb_engine_t e2;
    memset(&e2, 0, sizeof e2);
    e2.kb = kb;
    rb_fuzzify_plan(&e2);
    for (uint16_t c = 0; c < RB_KB_N_CLASSES; c++) {
        const rb_class_t *cls = &kb->classes[c];
        const rb_gate_t *g = &e2.gate[c];
        for (int32_t r = 0; r <= 400 * 16; r += 100 * 16 + 5) {
            for (int32_t d = 0; d <= 3000 * 16; d++) {
                rb_object_t obj = {.cls = (uint8_t)c, .distance = d, .heading = 0, .radius = r};
                int32_t x = d - (r & g->rmask);
                int listed = x >= g->lo && x <= g->hi;
                if (cls->map != RB_MAP_GRID) {
                    assert_int_equal(listed, cls->n_cells != 0u);
                    continue;
                }
                const rb_invar_t *va = &kb->invars[cls->var_a];
                int32_t xa = rb_fuzzify_source(va, &obj);
                int in_gate = xa >= cls->gate_lo && xa <= cls->gate_hi;
                if (va->source == RB_SRC_CLEARANCE || va->source == RB_SRC_DISTANCE) {
                    if (listed != in_gate) {
                        fail_msg("class %u d=%d r=%d: listed %d, gate %d", (unsigned)c, (int)d, (int)r, listed, in_gate);
                    }
                } else {
                    assert_true(listed);
                }
            }
        }
    }
}

static void test_gates_are_exact(void **state)
{
    (void)state;
    static rb_invar_t invars[RB_KB_N_INVARS];
    static rb_class_t classes[RB_KB_N_CLASSES];
    memcpy(invars, rb_kb.invars, sizeof invars);
    memcpy(classes, rb_kb.classes, sizeof classes);
    rb_kb_t copy = rb_kb;
    copy.invars = invars;
    copy.classes = classes;
    check_gates(&copy);
    uint16_t grid = RB_KB_N_CLASSES;
    for (uint16_t c = 0; c < RB_KB_N_CLASSES; c++) {
        if (classes[c].map == RB_MAP_GRID && invars[classes[c].var_a].source == RB_SRC_CLEARANCE &&
            classes[c].gate_hi < INT32_MAX) {
            grid = c;
        }
    }
    assert_true(grid < RB_KB_N_CLASSES); /* a gated clearance class to vary */
    rb_invar_t *va = &invars[classes[grid].var_a];
    const rb_invar_t va0 = *va;
    const rb_class_t cl0 = classes[grid];
    va->min = 200 * 16; /* a domain that starts above 0: the clamp lifts */
    check_gates(&copy);
    va->min = -100 * 16; /* ... below 0: the clearance's own clamp at 0 counts */
    check_gates(&copy);
    va->min = va0.min;
    va->max = cl0.gate_hi - 50 * 16; /* a domain that ends inside the gate */
    check_gates(&copy);
    va->max = va0.max;
    classes[grid].gate_lo = 300 * 16; /* a gate that starts above the domain's min */
    check_gates(&copy);
    classes[grid].gate_lo = va0.max + 16; /* a gate beyond the domain: nothing is mapped */
    classes[grid].gate_hi = va0.max + 32;
    check_gates(&copy);
    classes[grid] = cl0;
    va->source = RB_SRC_DISTANCE;
    check_gates(&copy);
    va->source = RB_SRC_RADIUS; /* no gate from the distance: every object is mapped */
    check_gates(&copy);
}

/* Every heading the snapshot check lets through, normalised to [0, 360)
 * as the % of a turn would (the maps' copy reduces by a constant divisor,
 * the plain runtime by selects). */
static void test_headings_normalise_over_two_turns(void **state)
{
    (void)state;
    const int32_t turn = MM(360);
    rb_object_t o = { 1u, { 0u, 0u, 0u }, MM(100), 0, 0 };
    for (int32_t h = -MM(RB_CFG_MAX_HEADING_DEG); h <= MM(RB_CFG_MAX_HEADING_DEG); h++) {
        o.heading = h;
        const int32_t want = ((h % turn) + turn) % turn;
        const int32_t got = rb_fuzzify_source(&rb_kb.invars[1], &o);
        if (got != want) {
            fail_msg("heading %d: %d, not %d", (int)h, (int)got, (int)want);
        }
    }
}

/* One object alone through the maps of e; its cells into cell[]. */
static void map_alone(rb_engine_t *e, const rb_object_t *obj, rb_q15_t *cell)
{
    static rb_snapshot_t one;
    one.count = 1;
    one.obj[0] = *obj;
    assert_int_equal(rb_fuzzify_cells(e, &one), RB_OK);
    memcpy(cell, e->cell, RB_KB_N_CELLS * sizeof cell[0]); /* the sink may differ: nothing reads it */
}

/* Compare the maps with their table steps (rb_map_step_t) and without
 * (n_steps 0: the region search, every value) for one object. */
static void same_cells(rb_engine_t *fast, rb_engine_t *plain, const rb_object_t *obj)
{
    rb_q15_t a[RB_KB_N_CELLS];
    rb_q15_t b[RB_KB_N_CELLS];
    map_alone(fast, obj, a);
    map_alone(plain, obj, b);
    if (memcmp(a, b, sizeof a) != 0) {
        for (int c = 0; c < RB_KB_N_CELLS; c++) {
            if (a[c] != b[c]) {
                fail_msg("class %u d=%d h=%d r=%d: cell %d is %u with the steps, %u without", (unsigned)obj->cls,
                         (int)obj->distance, (int)obj->heading, (int)obj->radius, c, (unsigned)a[c], (unsigned)b[c]);
            }
        }
    }
}

/* The maps' table steps (generated: rb_class_t.first_step_a ...) give the
 * cells the region search gives, bit for bit, for every value: every raw
 * clearance from 0 to past the last step (radius 0, and 3 so that some
 * fall below 0), at headings on and off the knots; and every raw heading
 * over two turns either way at each knot of var_a and between. The
 * region search runs on a copy of the tables whose classes have no steps. */
static void test_map_steps_are_exact(void **state)
{
    (void)state;
    static rb_class_t classes[RB_KB_N_CLASSES];
    static rb_engine_t fast;
    static rb_engine_t plain;
    memcpy(classes, rb_kb.classes, sizeof classes);
    static rb_kb_t copy;
    copy = rb_kb;
    copy.classes = classes;
    for (uint16_t c = 0; c < RB_KB_N_CLASSES; c++) {
        classes[c].n_steps_a = 0u;
        classes[c].n_steps_b = 0u;
    }
    assert_int_equal(rb_engine_init(&fast, &rb_kb), RB_OK);
    assert_int_equal(rb_engine_init(&plain, &copy), RB_OK);
    uint32_t tabled = 0u;
    for (uint16_t c = 0; c < RB_KB_N_CLASSES; c++) {
        const rb_class_t *cl = &rb_kb.classes[c];
        if (cl->n_steps_a == 0u) {
            continue;
        }
        tabled++;
        const rb_invar_t *va = &rb_kb.invars[cl->var_a];
        const int32_t a_end = cl->step_lo_a + (int32_t)((uint32_t)cl->n_steps_a << va->shift) + 64;
        const int32_t headings[] = {0, 1, MM(45), MM(100) + 7, MM(359) + 15, -MM(90) - 3};
        for (size_t i = 0; i < sizeof headings / sizeof headings[0]; i++) {
            for (int32_t d = 0; d <= a_end; d++) {
                rb_object_t o = {(uint8_t)c, {0u, 0u, 0u}, d, headings[i], 0};
                same_cells(&fast, &plain, &o);
                o.radius = 3;
                same_cells(&fast, &plain, &o);
            }
        }
        for (uint32_t k = 0; k <= 2u * va->n_knots; k++) {
            /* 1 mm, then each knot of var_a and 5 raw units past it */
            const int32_t d = k == 0u ? MM(1) : rb_kb.knots[va->first_knot + (k - 1u) / 2u] + ((k % 2u) == 0u ? 5 : 0);
            if (d < 0 || d > MM(RB_CFG_MAX_DISTANCE_MM)) {
                continue;
            }
            for (int32_t h = -MM(RB_CFG_MAX_HEADING_DEG); h <= MM(RB_CFG_MAX_HEADING_DEG); h++) {
                rb_object_t o = {(uint8_t)c, {0u, 0u, 0u}, d, h, 0};
                same_cells(&fast, &plain, &o);
            }
        }
    }
    assert_true(tabled > 0u); /* the obstacle class has them */
}

/* Table steps that would read outside the grid or give a degree above 1
 * are refused at init. */
static void test_init_rejects_bad_map_steps(void **state)
{
    (void)state;
    static rb_map_step_t steps[RB_KB_N_STEPS];
    static rb_engine_t e;
    uint16_t c = RB_KB_N_CLASSES;
    for (uint16_t i = 0; i < RB_KB_N_CLASSES; i++) {
        if (rb_kb.classes[i].n_steps_a != 0u) {
            c = i;
        }
    }
    assert_true(c < RB_KB_N_CLASSES);
    const rb_class_t *cl = &rb_kb.classes[c];
    rb_kb_t copy = rb_kb;
    copy.steps = steps;
    memcpy(steps, rb_kb.steps, sizeof steps);
    assert_int_equal(rb_engine_init(&e, &copy), RB_OK);
    steps[cl->first_step_b].at = 0xFFFFu << 16; /* a column far past the grid */
    assert_int_equal(rb_engine_init(&e, &copy), RB_ERR_KB);
    memcpy(steps, rb_kb.steps, sizeof steps);
    steps[cl->first_step_a].k[0] = (uint32_t)(RB_Q15_ONE + 1u) << 16; /* a degree above 1 */
    assert_int_equal(rb_engine_init(&e, &copy), RB_ERR_KB);
    memcpy(steps, rb_kb.steps, sizeof steps);
    copy.n_steps = (uint16_t)(cl->first_step_b + cl->n_steps_b - 1u); /* the pool ends before the class's last */
    assert_int_equal(rb_engine_init(&e, &copy), RB_ERR_KB);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_mf_names_match_this_test, setup),
        cmocka_unit_test_setup(test_trapezoid_edges, setup),
        cmocka_unit_test_setup(test_untrapeze_wraps_at_0_and_360, setup),
        cmocka_unit_test_setup(test_clearance_is_distance_minus_radius, setup),
        cmocka_unit_test_setup(test_tnorm_tconorm_identities, setup),
        cmocka_unit_test_setup(test_object_map_keeps_degrees_of_one_object_together, setup),
        cmocka_unit_test_setup(test_threshold_skips_a_behaviour_and_its_rules, setup),
        cmocka_unit_test_setup(test_hysteresis_keeps_a_behaviour_on, setup),
        cmocka_unit_test_setup(test_scale_desirability_and_exact_centroid, setup),
        cmocka_unit_test_setup(test_centroid_of_two_sets, setup),
        cmocka_unit_test_setup(test_circular_defuzzification, setup),
        cmocka_unit_test_setup(test_no_rule_fired_is_a_status, setup),
        cmocka_unit_test_setup(test_bad_snapshots_get_a_status_and_the_safe_outputs, setup),
        cmocka_unit_test_setup(test_the_first_bad_object_names_the_status, setup),
        cmocka_unit_test_setup(test_init_rejects_mismatched_tables, setup),
        cmocka_unit_test_setup(test_init_rejects_bad_fast_tables, setup),
        cmocka_unit_test_setup(test_gates_are_exact, setup),
        cmocka_unit_test_setup(test_headings_normalise_over_two_turns, setup),
        cmocka_unit_test_setup(test_map_steps_are_exact, setup),
        cmocka_unit_test_setup(test_init_rejects_bad_map_steps, setup),
    };
    return cmocka_run_group_tests_name("engine stages", tests, NULL, NULL);
}
