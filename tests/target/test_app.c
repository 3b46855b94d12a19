/*
 * test_app.c - the portable main loop (firmware/app/rb_app.c) on the host,
 * with the generated default tables and a fake CAN port: perception frames
 * reach the decoder through the tap, the loop steps once per period, a
 * missing snapshot gives zero velocity, the safety envelope cuts and counts
 * a step, the watchdog rule, and the stop latched after a watchdog reset.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "rb_app.h"
#include "robutt_kb.h"
#include "robutt_robot.h"

#define QLEN 256u
static rb_can_frame_t rxq[QLEN];
static uint32_t rx_head, rx_tail, tx_count;
static rb_app_t app;
static rb_can_port_t bus;

static rb_status_t fake_send(void *ctx, const rb_can_frame_t *f)
{
    (void)ctx;
    (void)f;
    tx_count++;
    return RB_OK;
}
static rb_status_t fake_recv(void *ctx, rb_can_frame_t *f)
{
    (void)ctx;
    if (rx_tail == rx_head) {
        return RB_NO_DATA;
    }
    *f = rxq[rx_tail++ % QLEN];
    return RB_OK;
}
static rb_status_t fake_state(void *ctx, rb_bus_state_t *s)
{
    (void)ctx;
    *s = RB_BUS_ACTIVE;
    return RB_OK;
}

static void push(const rb_can_frame_t *f, uint16_t n)
{
    for (uint16_t i = 0; i < n; i++) {
        rxq[rx_head++ % QLEN] = f[i];
    }
}

static void send_snapshot_with(uint32_t seq, int32_t target_mm, int32_t obstacle_mm, int32_t obstacle_deg)
{
    rb_snapshot_t s;
    memset(&s, 0, sizeof s);
    s.seq = seq;
    s.count = 2;
    s.obj[0] = (rb_object_t){.cls = RB_KB_CLASS_TARGET, .distance = RB_FX(target_mm), .heading = 0, .radius = RB_FX(5)};
    s.obj[1] = (rb_object_t){.cls = RB_KB_CLASS_OBSTACLE, .distance = RB_FX(obstacle_mm),
                             .heading = RB_FX(obstacle_deg), .radius = RB_FX(5)};
    rb_can_frame_t fr[RB_ENVLINK_MAX_FRAMES];
    uint16_t n = 0;
    assert_int_equal(rb_envlink_encode(&s, NULL, fr, RB_ENVLINK_MAX_FRAMES, &n), RB_OK);
    push(fr, n);
}

static void send_snapshot(uint32_t seq)
{
    send_snapshot_with(seq, 999, 300, 40);
}

static int setup(void **state)
{
    (void)state;
    rx_head = rx_tail = tx_count = 0;
    bus = (rb_can_port_t){.ctx = NULL, .send = fake_send, .recv = fake_recv, .bus_state = fake_state, .recover = NULL};
    return rb_app_init(&app, &rb_kb, &rb_robot, &bus, 0, 1000) == RB_OK ? 0 : -1;
}

static void snapshots_arrive_through_the_tap(void **state)
{
    (void)state;
    const uint32_t p = rb_robot.control_period_ms;
    assert_int_equal(rb_app_healthy(&app, 1000), 0); /* no step yet */
    send_snapshot(1);
    (void)rb_app_run(&app, 1000); /* step first (nothing yet), then the master drains */
    assert_int_equal(app.cnt.steps, 1);
    assert_int_equal(app.cnt.stale, 1);
    assert_int_equal(app.link.stats.accepted, 1); /* the tap fed the decoder */
    assert_int_equal(rb_app_healthy(&app, 1000), 1);
    (void)rb_app_run(&app, 1000 + p);
    assert_int_equal(app.cnt.steps, 2);
    assert_int_equal(app.cnt.fresh, 1);
    assert_int_equal(app.last_snapshot_ok, 1);
    assert_true(app.out.value[RB_KB_ROLE_SPEED] > 0); /* a target ahead: it moves */
    assert_true(tx_count > 0);                        /* the master talks (boot-up, NMT) */
}

static void one_step_per_period(void **state)
{
    (void)state;
    const uint32_t p = rb_robot.control_period_ms;
    for (uint32_t t = 0; t < 10u * p; t++) {
        (void)rb_app_run(&app, 1000 + t);
    }
    assert_int_equal(app.cnt.steps, 10);
    assert_int_equal(app.cnt.late, 0);
}

static void stale_world_means_zero_and_watchdog_needs_steps(void **state)
{
    (void)state;
    const uint32_t p = rb_robot.control_period_ms;
    send_snapshot(1);
    (void)rb_app_run(&app, 1000);
    (void)rb_app_run(&app, 1000 + p);
    assert_int_equal(app.cnt.fresh, 1);
    uint32_t t = 1000 + p + rb_robot.env_timeout_ms + p; /* no new snapshot since */
    (void)rb_app_run(&app, t);
    assert_int_equal(app.last_snapshot_ok, 0);
    for (int i = 0; i < RB_ROBOT_N_WHEELS; i++) {
        assert_int_equal(app.wheel_vel[i], 0);
    }
    assert_int_equal(app.cnt.late, 1);
    assert_int_equal(rb_app_healthy(&app, t + 2u * p), 1);
    assert_int_equal(rb_app_healthy(&app, t + 2u * p + 1u), 0); /* loop stalled */
}

/* The safety envelope in the loop. The knowledge steers clear of obstacles
 * by itself, so this robot's envelope also guards the target (a robot
 * that must not bump into its dock): the target 330 mm ahead, its edge
 * 325 mm from the centre, 19.6 mm beyond the reserve (4886 Q4: robot
 * radius 250 + margin 50 + drift). The knowledge asks 250 mm/s ahead
 * (4000 Q4); the drives are not running, so the ramp is at rest: no
 * latency way. Cap: isqrt(160^2 + 32000 * 314) - 160 = 3013; approach
 * 4000 + 1 (trig error) = 4001; cut 988. With the envelope off: none. */
static void envelope_caps_the_step_and_counts_it(void **state)
{
    (void)state;
    const uint32_t p = rb_robot.control_period_ms;
    static rb_robot_t docking;
    docking = rb_robot;
    docking.envelope.classes |= 1u << RB_KB_CLASS_TARGET;
    for (uint8_t on = 1u; on <= 1u; on--) {
        assert_int_equal(rb_app_init(&app, &rb_kb, &docking, &bus, 0, 1000), RB_OK);
        assert_int_equal(rb_envelope_enable(&app.env, on), RB_OK);
        send_snapshot_with(1, 330, 5000, 180);
        (void)rb_app_run(&app, 1000);
        (void)rb_app_run(&app, 1000 + p);
        assert_int_equal(app.cnt.fresh, 1);
        assert_int_equal(app.out.value[RB_KB_ROLE_SPEED], 4000);
        assert_int_equal(app.out.value[RB_KB_ROLE_DIRECTION], 0);
        assert_int_equal(app.cnt.limited, on ? 1u : 0u);
        assert_int_equal(app.env.worst_cut, on ? 988 : 0);
        assert_int_equal(app.env.worst_obj, 0);
        if (on) {
            assert_int_equal(app.env.near[0].cap, 3013);
        }
    }
}

static void watchdog_reset_latches_a_stop(void **state)
{
    (void)state;
    assert_int_equal(rb_app_init(&app, &rb_kb, &rb_robot, &bus, 1, 0), RB_OK);
    rb_co_status_t s;
    assert_int_equal(rb_co_master_status(&app.master, &s), RB_OK);
    assert_int_equal(s.fault, RB_CO_FAULT_APP);
    assert_int_equal(s.fault_detail, RB_APP_STOP_WATCHDOG);
    assert_int_equal(rb_app_run(&app, 0), RB_ERR_FAULT);
    assert_int_equal(rb_app_healthy(&app, 0), 1); /* carrying out the stop is healthy */
    assert_int_equal(rb_app_init(NULL, &rb_kb, &rb_robot, &bus, 0, 0), RB_ERR_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(snapshots_arrive_through_the_tap, setup),
        cmocka_unit_test_setup(one_step_per_period, setup),
        cmocka_unit_test_setup(stale_world_means_zero_and_watchdog_needs_steps, setup),
        cmocka_unit_test_setup(envelope_caps_the_step_and_counts_it, setup),
        cmocka_unit_test_setup(watchdog_reset_latches_a_stop, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
