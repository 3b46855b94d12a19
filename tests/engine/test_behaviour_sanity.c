/*
 * test_behaviour_sanity.c - what a user expects of the default MARMOT base,
 * checked on the fixed-point engine: head for a far target, slow down at a
 * close one, steer away from an obstacle, and behave the same in a mirror.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "rb_engine.h"
#include "snapshot_fixture.h"

#define SPEED_MAX_Q4 MM(600)

static rb_engine_t eng;
static rb_snapshot_t snap;
static rb_output_t out;

static int setup(void **state)
{
    (void)state;
    memset(&snap, 0, sizeof snap);
    return rb_engine_init(&eng, &rb_kb) == RB_OK ? 0 : -1;
}

static void add(uint8_t cls, double dist_mm, double heading_deg, double radius_mm)
{
    snapshot_add(&snap, cls, dist_mm, heading_deg, radius_mm);
}

/* angular distance in Q4 degrees, 0..180 deg */
static int32_t adiff(int32_t a, int32_t b)
{
    int32_t d = (a - b) % MM(360);
    if (d < 0) {
        d += MM(360);
    }
    return d > MM(180) ? MM(360) - d : d;
}

static void test_far_target_sets_direction_and_speed(void **state)
{
    (void)state;
    for (double h = 0.0; h < 360.0; h += 3.5) {
        snap.count = 0;
        add(RB_KB_CLASS_TARGET, 3000, h, 5);
        assert_int_equal(rb_engine_reset(&eng), RB_OK);
        assert_int_equal(rb_engine_step(&eng, &snap, &out), RB_OK);
        if (adiff(out.value[RB_KB_OUT_PHY], MM(h)) > MM(10)) {
            fail_msg("target at %.1f deg: phy %.2f", h, out.value[RB_KB_OUT_PHY] / 16.0);
        }
        assert_true(out.value[RB_KB_OUT_SPEED] > SPEED_MAX_Q4 / 2);
    }
}

static int32_t speed_at(double dist)
{
    snap.count = 0;
    add(RB_KB_CLASS_TARGET, dist, 0, 5);
    (void)rb_engine_reset(&eng);
    (void)rb_engine_step(&eng, &snap, &out);
    return out.value[RB_KB_OUT_SPEED];
}

static void test_close_target_slows_to_near_stop(void **state)
{
    (void)state;
    assert_true(speed_at(30) <= MM(50));
    assert_true(speed_at(20) <= MM(10));
    /* slower the closer it is */
    assert_true(speed_at(30) < speed_at(300));
    assert_true(speed_at(300) < speed_at(800));
    assert_true(speed_at(800) < speed_at(3000));
}

static void test_obstacle_ahead_turns_direction_away(void **state)
{
    (void)state;
    /* target far north; obstacle a little right of the path (20 deg), its
     * surface 120 mm from MARMOT's skin: phy turns away from it (more than
     * a right angle from its bearing) and to the left, and speed drops */
    add(RB_KB_CLASS_TARGET, 3000, 0, 5);
    add(RB_KB_CLASS_OBSTACLE, 620, 20, 250);
    (void)rb_engine_step(&eng, &snap, &out);
    int32_t phy = out.value[RB_KB_OUT_PHY];
    assert_true(adiff(phy, MM(20)) > MM(90));
    assert_true(phy > MM(180) && phy < MM(360));
    assert_true(out.value[RB_KB_OUT_SPEED] < MM(300));
    /* 300 mm from its skin: still away and to the left, but forward */
    snap.obj[1].distance = MM(800);
    (void)rb_engine_reset(&eng);
    (void)rb_engine_step(&eng, &snap, &out);
    phy = out.value[RB_KB_OUT_PHY];
    assert_true(phy > MM(270) && phy < MM(360));
    assert_true(adiff(phy, MM(20)) > MM(45));
    /* the same obstacle left of the path: phy swings right */
    snap.obj[1].distance = MM(620);
    snap.obj[1].heading = MM(340);
    (void)rb_engine_reset(&eng);
    (void)rb_engine_step(&eng, &snap, &out);
    phy = out.value[RB_KB_OUT_PHY];
    assert_true(adiff(phy, MM(340)) > MM(90));
    assert_true(phy > 0 && phy < MM(180));
}

static uint32_t lcg(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}

static void test_mirrored_headings_mirror_phy(void **state)
{
    (void)state;
    uint32_t seed = 12345u;
    int compared = 0;
    for (int k = 0; k < 2000; k++) {
        rb_snapshot_t a;
        memset(&a, 0, sizeof a);
        a.count = (uint16_t)(1u + lcg(&seed) % 12u);
        for (uint16_t i = 0; i < a.count; i++) {
            a.obj[i].cls = i == 0 ? RB_KB_CLASS_TARGET : RB_KB_CLASS_OBSTACLE;
            a.obj[i].distance = (int32_t)(lcg(&seed) % (uint32_t)MM(3500));
            a.obj[i].heading = (int32_t)(lcg(&seed) % (uint32_t)MM(360));
            a.obj[i].radius = (int32_t)(lcg(&seed) % (uint32_t)MM(300));
        }
        rb_snapshot_t b = a;
        for (uint16_t i = 0; i < b.count; i++) {
            b.obj[i].heading = (MM(360) - a.obj[i].heading) % MM(360);
        }
        rb_output_t oa;
        rb_output_t ob;
        (void)rb_engine_reset(&eng);
        rb_status_t sa = rb_engine_step(&eng, &a, &oa);
        (void)rb_engine_reset(&eng);
        rb_status_t sb = rb_engine_step(&eng, &b, &ob);
        assert_int_equal(sa, sb);
        assert_int_equal(oa.rules_evaluated, ob.rules_evaluated);
        if (sa != RB_OK) {
            continue;
        }
        compared++;
        int32_t mirrored = (MM(360) - oa.value[RB_KB_OUT_PHY]) % MM(360);
        /* the unwrap window may break an exact tie on the other side: allow
         * a quarter degree, far below any set's width */
        if (adiff(ob.value[RB_KB_OUT_PHY], mirrored) > 4) {
            fail_msg("env %d: phy %.4f, mirrored env gives %.4f", k, oa.value[RB_KB_OUT_PHY] / 16.0,
                     ob.value[RB_KB_OUT_PHY] / 16.0);
        }
        assert_true(abs(oa.value[RB_KB_OUT_SPEED] - ob.value[RB_KB_OUT_SPEED]) <= 1);
    }
    assert_true(compared > 1000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_far_target_sets_direction_and_speed, setup),
        cmocka_unit_test_setup(test_close_target_slows_to_near_stop, setup),
        cmocka_unit_test_setup(test_obstacle_ahead_turns_direction_away, setup),
        cmocka_unit_test_setup(test_mirrored_headings_mirror_phy, setup),
    };
    return cmocka_run_group_tests_name("behaviour sanity (marmot)", tests, NULL, NULL);
}
