/*
 * test_kin.c - fixed-point trig, omniwheel kinematics, saturation and
 * ramps against hand-computed values and a double-precision model of
 * MARMOT (knowledge/marmot/robot.xml: wheels at 0, 120, 240 deg, centre
 * distance 200 mm, wheel radius 50 mm, gear 16, rpm at the motor).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "rb_fixed.h"
#include "rb_kin.h"
#include "rb_trig.h"
#include "robutt_robot.h"

#define PI 3.14159265358979323846
/* rpm of the motor per mm/s of rim speed: gear * 60 / (2 pi r) */
#define K_RPM (16.0 * 60.0 / (2.0 * PI * 50.0))
#define CENTRE 200.0

static const double k_angle[3] = {0.0, 120.0, 240.0};

/* The float model: wheel rpm from speed [mm/s], phy [deg], jog [deg/s]. */
static void model_inverse(double speed, double phy, double jog, double out[3])
{
    double fwd = speed * cos(phy * PI / 180.0);
    double right = speed * sin(phy * PI / 180.0);
    int i;
    for (i = 0; i < 3; i++) {
        double a = k_angle[i] * PI / 180.0;
        out[i] = K_RPM * (-sin(a) * fwd + cos(a) * right + CENTRE * jog * PI / 180.0);
    }
}

static int32_t q4(double x)
{
    return (int32_t)lround(x * 16.0);
}

/* ---- trig --------------------------------------------------------------- */

/* rb_trig_sincos reduces once for both (the envelope's hot path): it must
 * give exactly rb_trig_sin and rb_trig_cos, over four turns either way. */
static void test_sincos_is_sin_and_cos_bit_for_bit(void **state)
{
    (void)state;
    for (int32_t a = -4 * RB_TRIG_TURN; a <= 4 * RB_TRIG_TURN; a++) {
        int32_t s = 0, c = 0;
        assert_int_equal(rb_trig_sincos(a, &s, &c), RB_OK);
        assert_int_equal(s, rb_trig_sin(a));
        assert_int_equal(c, rb_trig_cos(a));
    }
    assert_int_equal(rb_trig_sincos(0, NULL, NULL), RB_ERR_NULL);
}

static void test_trig_matches_libm_over_a_turn(void **state)
{
    int32_t a;
    long worst = 0;
    (void)state;
    for (a = 0; a < RB_TRIG_TURN; a++) {
        double exact_s = sin((double)a / 16.0 * PI / 180.0) * 32768.0;
        double exact_c = cos((double)a / 16.0 * PI / 180.0) * 32768.0;
        long es = labs(lround((double)rb_trig_sin(a) - exact_s));
        long ec = labs(lround((double)rb_trig_cos(a) - exact_c));
        if (es > worst) {
            worst = es;
        }
        if (ec > worst) {
            worst = ec;
        }
    }
    assert_true(worst <= 2); /* the bound rb_trig.h promises */
}

static void test_trig_exact_points_and_wrap(void **state)
{
    int32_t s, c;
    (void)state;
    assert_int_equal(rb_trig_sin(0), 0);
    assert_int_equal(rb_trig_sin(RB_FX(90)), 32768);
    assert_int_equal(rb_trig_sin(RB_FX(180)), 0);
    assert_int_equal(rb_trig_sin(RB_FX(270)), -32768);
    assert_int_equal(rb_trig_cos(0), 32768);
    assert_int_equal(rb_trig_cos(RB_FX(180)), -32768);
    assert_int_equal(rb_trig_sin(RB_FX(30)), 16384);      /* table entry, exact 0.5 */
    assert_int_equal(rb_trig_sin(RB_FX(-90)), -32768);    /* negative angles wrap */
    assert_int_equal(rb_trig_sin(RB_FX(720 + 30)), 16384);
    assert_int_equal(rb_trig_wrap(-1), RB_TRIG_TURN - 1);
    assert_int_equal(rb_trig_wrap(INT32_MIN) >= 0, 1);
    /* half a degree between 0 and 1 deg: (0 + 572) / 2 = 286 */
    assert_int_equal(rb_trig_sin(8), 286);
    assert_int_equal(rb_trig_sincos(RB_FX(60), &s, &c), RB_OK);
    assert_int_equal(c, 16384);
    assert_int_equal(rb_trig_sincos(0, NULL, &c), RB_ERR_NULL);
}

/* ---- inverse kinematics ------------------------------------------------------ */

static void test_pure_rotation_hand_value(void **state)
{
    int32_t w[3];
    (void)state;
    /* 90 deg/s about the centre: rim 200 mm * pi/2 = 314.16 mm/s, times
     * 960 / (100 pi) rpm per mm/s = exactly 960 rpm on every wheel */
    assert_int_equal(rb_kin_inverse(&rb_robot, 0, 0, RB_FX(90), w), RB_OK);
    assert_int_equal(w[0], 960);
    assert_int_equal(w[1], 960);
    assert_int_equal(w[2], 960);
    assert_int_equal(rb_kin_inverse(&rb_robot, 0, 0, RB_FX(-90), w), RB_OK);
    assert_int_equal(w[0], -960);
}

static void test_translation_hand_values(void **state)
{
    int32_t w[3];
    (void)state;
    /* 100 mm/s to the right (phy = 90, E): front wheel's drive direction is
     * +right, so 100 * 3.0558 = 305.58 -> 306; the rear wheels see
     * cos(120) = cos(240) = -0.5 -> -152.79 -> -153 */
    assert_int_equal(rb_kin_inverse(&rb_robot, RB_FX(100), RB_FX(90), 0, w), RB_OK);
    assert_int_equal(w[0], 306);
    assert_int_equal(w[1], -153);
    assert_int_equal(w[2], -153);
    /* 100 mm/s forward (phy = 0): front wheel idle, rear wheels
     * -/+ sin(120) * 305.58 = -/+ 264.63 -> -265 / 265 */
    assert_int_equal(rb_kin_inverse(&rb_robot, RB_FX(100), 0, 0, w), RB_OK);
    assert_int_equal(w[0], 0);
    assert_int_equal(w[1], -265);
    assert_int_equal(w[2], 265);
}

static void test_inverse_matches_float_model(void **state)
{
    double worst = 0.0;
    int s, p, j;
    (void)state;
    for (s = -50; s <= 600; s += 50) {
        for (p = 0; p < 360; p += 7) {
            for (j = -30; j <= 30; j += 10) {
                double ref[3];
                int32_t w[3];
                int i;
                assert_int_equal(rb_kin_inverse(&rb_robot, RB_FX(s), RB_FX(p), RB_FX(j), w), RB_OK);
                model_inverse(s, p, j, ref);
                for (i = 0; i < 3; i++) {
                    double e = fabs((double)w[i] - ref[i]);
                    if (e > worst) {
                        worst = e;
                    }
                }
            }
        }
    }
    /* 0.5 from the final rounding, the rest from Q15 sin/cos and Q16 coefficients */
    assert_true(worst < 1.0);
}

static void test_jog_zero_wheels_sum_to_zero(void **state)
{
    int s, p;
    (void)state;
    for (s = 0; s <= 1000; s += 37) {
        for (p = 0; p < 5760; p += 13) {
            double ref[3];
            int32_t w[3];
            assert_int_equal(rb_kin_inverse(&rb_robot, RB_FX(s), p, 0, w), RB_OK);
            model_inverse(s, p / 16.0, 0.0, ref);
            assert_true(fabs(ref[0] + ref[1] + ref[2]) < 1e-9);   /* the model: exactly 0 */
            assert_true(labs((long)w[0] + w[1] + w[2]) <= 1);      /* fixed point: rounding only */
        }
    }
}

static void test_mirror_symmetry_is_exact(void **state)
{
    int p;
    (void)state;
    /* reversing the motion reverses every wheel exactly (odd rounding) */
    for (p = 0; p < 5760; p += 11) {
        int32_t a[3], b[3];
        assert_int_equal(rb_kin_inverse(&rb_robot, RB_FX(250), p, RB_FX(7), a), RB_OK);
        assert_int_equal(rb_kin_inverse(&rb_robot, RB_FX(-250), p, RB_FX(-7), b), RB_OK);
        assert_int_equal(a[0], -b[0]);
        assert_int_equal(a[1], -b[1]);
        assert_int_equal(a[2], -b[2]);
    }
}

/* ---- saturation ------------------------------------------------------------- */

static void test_saturation_scales_all_wheels_and_keeps_direction(void **state)
{
    int p;
    (void)state;
    for (p = 0; p < 360; p += 5) {
        int32_t w[3];
        uint8_t scaled = 0;
        double ref[3], m = 0.0;
        rb_twist_t t, back;
        int i;
        assert_int_equal(rb_kin_body(RB_FX(1900), RB_FX(p), RB_FX(20), &t), RB_OK);
        assert_int_equal(rb_kin_wheels(&rb_robot, &t, w, &scaled), RB_OK);
        assert_int_equal(scaled, 1);
        model_inverse(1900, p, 20, ref);
        for (i = 0; i < 3; i++) {
            if (fabs(ref[i]) > m) {
                m = fabs(ref[i]);
            }
        }
        for (i = 0; i < 3; i++) {
            /* every wheel within the limit, the largest one at it */
            assert_true(labs(w[i]) <= rb_robot.max_wheel_vel);
            assert_true(fabs((double)w[i] - ref[i] * 4583.0 / m) <= 1.5);
        }
        /* direction of motion kept (forward kinematics of what we send) */
        assert_int_equal(rb_kin_forward(&rb_robot, w, &back), RB_OK);
        {
            double dir = atan2((double)back.right, (double)back.fwd) * 180.0 / PI;
            double diff = fmod(dir - p + 540.0, 360.0) - 180.0;
            assert_true(fabs(diff) < 0.1);
            /* and the ratio of rotation to translation */
            assert_true(fabs((double)back.jog / hypot(back.fwd, back.right) - 20.0 / 1900.0) < 1e-3);
        }
    }
}

static void test_saturate_in_place_and_limit_on_twist(void **state)
{
    int32_t w[3] = {9166, -4583, 0};
    uint8_t scaled = 0;
    rb_twist_t t = {RB_FX(2000), 0, 0};
    int32_t out[3];
    (void)state;
    assert_int_equal(rb_kin_saturate(&rb_robot, w, &scaled), RB_OK);
    assert_int_equal(scaled, 1);
    /* halved: 9166 -> 4583 (the limit) and -4583 -> -2291 or -2292 */
    assert_int_equal(w[0], 4583);
    assert_true(w[1] == -2291 || w[1] == -2292);
    assert_int_equal(w[2], 0);
    /* 2000 mm/s forward needs 2000 * 0.866 * 3.0558 = 5293 rpm on the rear
     * wheels: limited to 4583 / 5293 of it, 1731.8 mm/s */
    assert_int_equal(rb_kin_limit(&rb_robot, &t, &scaled), RB_OK);
    assert_int_equal(scaled, 1);
    assert_true(labs(t.fwd - q4(1731.8)) <= 16);
    assert_int_equal(rb_kin_wheels(&rb_robot, &t, out, &scaled), RB_OK);
    assert_true(labs(out[1]) <= 4583 && labs(out[1]) >= 4580);
    assert_int_equal(scaled, 0); /* already reachable: no second scaling */
}

static void test_out_of_range_is_refused_with_zero_wheels(void **state)
{
    int32_t w[3] = {1, 2, 3};
    rb_twist_t t = {rb_robot.max_speed + 1, 0, 0};
    (void)state;
    assert_int_equal(rb_kin_wheels(&rb_robot, &t, w, NULL), RB_ERR_ARG);
    assert_int_equal(w[0], 0);
    assert_int_equal(w[1], 0);
    assert_int_equal(w[2], 0);
    w[0] = 5;
    assert_int_equal(rb_kin_inverse(&rb_robot, 0, 0, rb_robot.max_jog + 1, w), RB_ERR_ARG);
    assert_int_equal(w[0], 0);
    assert_int_equal(rb_kin_inverse(NULL, 0, 0, 0, w), RB_ERR_NULL);
    assert_int_equal(rb_kin_inverse(&rb_robot, 0, 0, 0, NULL), RB_ERR_NULL);
    {
        int32_t big[3] = {4 * 4583 + 1, 0, 0};
        rb_twist_t o;
        assert_int_equal(rb_kin_forward(&rb_robot, big, &o), RB_ERR_ARG);
    }
    {
        rb_robot_t bad = rb_robot;
        bad.format = 99u;
        assert_int_equal(rb_kin_inverse(&bad, 0, 0, 0, w), RB_ERR_KB);
    }
}

/* ---- forward kinematics ------------------------------------------------------- */

static void test_forward_hand_values_and_round_trip(void **state)
{
    int32_t w[3] = {960, 960, 960};
    rb_twist_t t;
    int p;
    (void)state;
    assert_int_equal(rb_kin_forward(&rb_robot, w, &t), RB_OK);
    assert_int_equal(t.fwd, 0);
    assert_int_equal(t.right, 0);
    assert_int_equal(t.jog, RB_FX(90));
    w[0] = 306;
    w[1] = -153;
    w[2] = -153;
    assert_int_equal(rb_kin_forward(&rb_robot, w, &t), RB_OK);
    /* 306 / 3.0558 * 2/3 + 153 / 3.0558 * 1/3 * 2 = 100.14 mm/s right */
    assert_true(labs(t.right - q4(100.14)) <= 1);
    assert_int_equal(t.fwd, 0);
    assert_int_equal(t.jog, 0);
    for (p = 0; p < 360; p += 9) {
        rb_twist_t in, out;
        int32_t v[3];
        assert_int_equal(rb_kin_body(RB_FX(400), RB_FX(p), RB_FX(-15), &in), RB_OK);
        assert_int_equal(rb_kin_wheels(&rb_robot, &in, v, NULL), RB_OK);
        assert_int_equal(rb_kin_forward(&rb_robot, v, &out), RB_OK);
        /* one rpm of rounding is 0.33 mm/s = 5 Q4 */
        assert_true(labs(out.fwd - in.fwd) <= 6);
        assert_true(labs(out.right - in.right) <= 6);
        assert_true(labs(out.jog - in.jog) <= 2);
    }
}

/* ---- ramps ----------------------------------------------------------------- */

static void test_ramp_accelerates_at_the_limit_along_a_line(void **state)
{
    rb_ramp_t r;
    rb_twist_t tgt = {RB_FX(300), RB_FX(400), 0};
    rb_twist_t out;
    uint32_t t = 5000u;
    int i;
    (void)state;
    assert_int_equal(rb_ramp_init(&r, &rb_robot), RB_OK);
    /* 500 mm/s^2 * 10 ms = 5 mm/s = 80 Q4 per period, split 3:4:5 */
    assert_int_equal(rb_ramp_step(&r, &tgt, t, &out), RB_OK);
    assert_int_equal(out.fwd, 48);
    assert_int_equal(out.right, 64);
    for (i = 1; i < 100; i++) {
        t += 10u;
        assert_int_equal(rb_ramp_step(&r, &tgt, t, &out), RB_OK);
        if (i == 49) {
            /* after 50 periods: 250 mm/s along (3, 4) = (150, 200) mm/s */
            assert_true(labs(out.fwd - RB_FX(150)) <= 2);
            assert_true(labs(out.right - RB_FX(200)) <= 2);
        }
    }
    /* 500 mm/s take 100 periods: reached exactly, then held */
    assert_int_equal(out.fwd, RB_FX(300));
    assert_int_equal(out.right, RB_FX(400));
}

static void test_ramp_decelerates_faster_and_jog_is_limited(void **state)
{
    rb_ramp_t r;
    rb_twist_t cur = {RB_FX(400), 0, 0};
    rb_twist_t stop = {0, 0, RB_FX(90)};
    rb_twist_t out;
    (void)state;
    assert_int_equal(rb_ramp_init(&r, &rb_robot), RB_OK);
    assert_int_equal(rb_ramp_reset(&r, &cur), RB_OK);
    assert_int_equal(rb_ramp_step(&r, &stop, 100u, &out), RB_OK);
    /* 1000 mm/s^2 -> 10 mm/s = 160 Q4; 180 deg/s^2 -> 28.8 -> 28 Q4 */
    assert_int_equal(out.fwd, RB_FX(400) - 160);
    assert_int_equal(out.jog, 28);
    /* a stalled loop (1 s later) only gets two periods' worth */
    assert_int_equal(rb_ramp_step(&r, &stop, 1100u, &out), RB_OK);
    assert_int_equal(out.fwd, RB_FX(400) - 160 - 320);
    assert_int_equal(out.jog, 28 + 57);
    /* time going backwards (wrap) is treated as a long gap, not a jump */
    assert_int_equal(rb_ramp_step(&r, &stop, 0xFFFFFFF0u, &out), RB_OK);
    assert_int_equal(out.fwd, RB_FX(400) - 160 - 640);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_trig_matches_libm_over_a_turn),
        cmocka_unit_test(test_sincos_is_sin_and_cos_bit_for_bit),
        cmocka_unit_test(test_trig_exact_points_and_wrap),
        cmocka_unit_test(test_pure_rotation_hand_value),
        cmocka_unit_test(test_translation_hand_values),
        cmocka_unit_test(test_inverse_matches_float_model),
        cmocka_unit_test(test_jog_zero_wheels_sum_to_zero),
        cmocka_unit_test(test_mirror_symmetry_is_exact),
        cmocka_unit_test(test_saturation_scales_all_wheels_and_keeps_direction),
        cmocka_unit_test(test_saturate_in_place_and_limit_on_twist),
        cmocka_unit_test(test_out_of_range_is_refused_with_zero_wheels),
        cmocka_unit_test(test_forward_hand_values_and_round_trip),
        cmocka_unit_test(test_ramp_accelerates_at_the_limit_along_a_line),
        cmocka_unit_test(test_ramp_decelerates_faster_and_jog_is_limited),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
