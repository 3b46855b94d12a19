/*
 * test_faults.c - fault injection end to end: the onboard main loop
 * (rb_app: perception link -> engine -> kinematics -> CANopen master) with
 * three simulated CiA 402 drives on the fault-injecting port (app_bench.h).
 *
 * Each scenario runs the robot to steady motion, injects one fault, then
 * asserts (1) the latched fault, (2) the frames the master sends after it
 * (velocity 0 in every RPDO from the first period after detection, quick
 * stop 0x0002 from the second, its heartbeat going on, no NMT start and no
 * enable controlword), and (3) the control periods until all drives have
 * zero target velocity and are out of operation enabled, measured on the
 * drives. docs/safety.md tabulates the figures these tests print ("# ").
 *
 * Robot: knowledge/marmot/robot.xml (period 10 ms, drive heartbeat
 * 50 ms / timeout 120 ms, master heartbeat 20 ms / drives' timeout 50 ms,
 * TPDO timeout 30 ms, environment timeout 100 ms).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "app_bench.h"
#include "robutt_robot.h"

#define PERIOD 10u

static ab_t g_b; /* large (logs): static */

static ab_t *moving(void)
{
    ab_init(&g_b, &rb_robot);
    assert_true(ab_run_moving(&g_b, 2000u));
    assert_int_equal(g_b.app.master.fault, RB_CO_FAULT_NONE);
    assert_int_equal(g_b.fp.overflow, 0u);
    return &g_b;
}

static uint16_t cw_of(const rb_can_frame_t *f)
{
    return (uint16_t)(f->data[rb_robot.rpdo_cw_off] | (f->data[rb_robot.rpdo_cw_off + 1u] << 8));
}

static int32_t vel_of(const rb_can_frame_t *f)
{
    const uint8_t *p = &f->data[rb_robot.rpdo_vel_off];
    return (int32_t)((uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24));
}

static int is_rpdo(const rb_can_frame_t *f)
{
    return !(f->flags & RB_CAN_FLAG_EFF) && f->id >= rb_robot.rpdo.cob_base + 1u &&
           f->id <= rb_robot.rpdo.cob_base + 3u;
}

/*
 * The frames the master sent from the latch of its fault on: every RPDO
 * carries velocity 0; in the first period after the latch each drive gets
 * one RPDO before the SYNC; from the second period on the controlword is
 * quick stop (0x0002) and stays so; the only other frames are SYNC, its
 * heartbeat (0x77F, every 20 ms) and, after a drive's reboot, that drive's
 * start-up (SDO + NMT start of that node only). Returns the number of
 * periods (SYNCs) until all three drives were sent a quick stop.
 */
static int check_frames_after_fault(const ab_t *b, int allow_restart_of)
{
    uint32_t t = b->app.master.fault_ms;
    int syncs = 0, qs_at = -1;
    unsigned got_qs = 0u, rpdo_in_first = 0u;
    uint32_t last_hb = 0u;
    int first_hb = 1;
    for (uint32_t i = 0; i < b->fp.n_log; i++) {
        const fp_log_t *e = &b->fp.log[i];
        if (e->dir != FP_TX || e->t_ms < t || e->lost)
            continue;
        const rb_can_frame_t *f = &e->f;
        if (f->id == RB_CO_COB_SYNC) {
            syncs++;
            if (syncs == 1)
                assert_int_equal(rpdo_in_first, 3u);
            continue;
        }
        if (is_rpdo(f)) {
            unsigned k = f->id - rb_robot.rpdo.cob_base - 1u;
            assert_int_equal(vel_of(f), 0);
            uint16_t cw = cw_of(f);
            if (syncs == 0)
                rpdo_in_first++;
            if (cw == RB_CW_QUICK_STOP) {
                if (!(got_qs & (1u << k))) {
                    got_qs |= 1u << k;
                    if (got_qs == 7u)
                        qs_at = syncs + 1;
                }
            } else {
                assert_int_equal(got_qs & (1u << k), 0u); /* once quick stop, always */
                assert_true(syncs == 0);                  /* only in the first period */
                assert_true(cw != RB_CW_ENABLE_OP || b->app.master.fault != RB_CO_FAULT_REBOOT ||
                            (int)k + 1 != allow_restart_of);
            }
            continue;
        }
        if (f->id == RB_CO_COB_HB + rb_robot.master_node_id) {
            if (!first_hb)
                assert_int_equal(e->t_ms - last_hb, rb_robot.master_hb_ms);
            first_hb = 0;
            last_hb = e->t_ms;
            continue;
        }
        if (allow_restart_of > 0 && (f->id == RB_CO_COB_SDO_RX + (uint32_t)allow_restart_of ||
                                     (f->id == RB_CO_COB_NMT && f->data[1] == (uint8_t)allow_restart_of &&
                                      (f->data[0] == RB_NMT_CMD_START))))
            continue;
        char buf[32];
        fail_msg("unexpected frame after the fault at %u ms: %s", (unsigned)e->t_ms,
                 fault_port_fmt(f, buf, sizeof buf));
    }
    assert_true(syncs >= 2);
    return qs_at;
}

/* Periods of the stop: from the injection (t_mark) to the drives' state. */
static int periods(int32_t ms)
{
    return ms < 0 ? -1 : (int)(((uint32_t)ms + PERIOD - 1u) / PERIOD);
}

static void report(const char *what, const ab_t *b, int qs_periods)
{
    printf("# fault %-28s latched %-2u after %4u ms; master quick stop in %d period(s); drives zero after %d ms "
           "(%d periods), stopped after %d ms (%d periods)\n",
           what, (unsigned)b->app.master.fault, (unsigned)(b->app.master.fault_ms - b->t_mark), qs_periods,
           (int)b->zero_ms, periods(b->zero_ms), (int)b->stop_ms, periods(b->stop_ms));
}

/* ---- drives ---------------------------------------------------------------------- */

static void test_heartbeat_of_one_drive_lost(void **state)
{
    (void)state;
    ab_t *b = moving();
    ab_mark(b);
    fault_port_rule(&b->fp, FP_RX, FP_DROP, RB_CO_COB_HB + 2u, 0x7FFu, 0u);
    ab_run(b, 400u);
    assert_int_equal(b->app.master.fault, RB_CO_FAULT_HEARTBEAT);
    assert_int_equal(b->app.master.fault_node, 2u);
    /* last heartbeat at most 50 ms before the mark, lost after 120 ms */
    assert_true(b->app.master.fault_ms - b->t_mark <= 121u && b->app.master.fault_ms - b->t_mark >= 71u);
    int qs = check_frames_after_fault(b, 0);
    assert_int_equal(qs, 2);
    assert_true(b->stop_ms >= 0 && periods(b->stop_ms) <= 15);
    report("drive heartbeat lost", b, qs);
}

static void test_one_drive_reboots_mid_run(void **state)
{
    (void)state;
    ab_t *b = moving();
    rb_can_frame_t reset = { 0u, 2u, 0u, { RB_NMT_CMD_RESET_NODE, 3u, 0, 0, 0, 0, 0, 0 } };
    rb_can_frame_t out[4];
    uint8_t n = 0;
    ab_mark(b);
    (void)rb_drive_sim_rx(&b->d[2], &reset, b->now, out, 4u, &n); /* a brown-out of drive 3 */
    ab_run(b, 400u);
    assert_int_equal(b->app.master.fault, RB_CO_FAULT_REBOOT);
    assert_int_equal(b->app.master.fault_node, 3u);
    int qs = check_frames_after_fault(b, 3);
    assert_int_equal(qs, 2);
    assert_int_equal(b->d[2].nmt, RB_NMT_OPERATIONAL);              /* configured and started again */
    assert_int_equal(b->d[2].ds402, RB_DS402_SWITCH_ON_DISABLED);   /* but never enabled */
    assert_true(b->stop_ms >= 0 && periods(b->stop_ms) <= 3);
    report("drive reboots mid-run", b, qs);
}

static void test_emcy(void **state)
{
    (void)state;
    ab_t *b = moving();
    /* an EMCY with an error code while the drive itself keeps running */
    rb_can_frame_t emcy = { RB_CO_COB_EMCY + 1u, 8u, 0u, { 0x10, 0x42, 0x08, 0, 0, 0, 0, 0 } };
    while (b->now % PERIOD != 1u)
        ab_step(b); /* just after a period boundary: the worst case */
    ab_mark(b);
    fault_port_set_time(&b->fp, b->now);
    fault_port_inject(&b->fp, &emcy);
    ab_run(b, 200u);
    assert_int_equal(b->app.master.fault, RB_CO_FAULT_EMCY);
    assert_int_equal(b->app.master.fault_node, 1u);
    assert_int_equal(b->app.master.fault_detail, 0x084210u);
    assert_int_equal(b->app.master.fault_ms, b->t_mark);
    int qs = check_frames_after_fault(b, 0);
    assert_int_equal(qs, 2);
    /* frame by frame: the first two periods after the EMCY */
    static const char *const want[] = {
        "201#0F0000000000", "202#0F0000000000", "203#0F0000000000", "080#",
        "201#020000000000", "202#020000000000", "203#020000000000", "080#",
    };
    unsigned w = 0;
    for (uint32_t i = 0; i < b->fp.n_log && w < 8u; i++) {
        const fp_log_t *e = &b->fp.log[i];
        char buf[32];
        if (e->dir != FP_TX || e->t_ms < b->t_mark || e->f.id == RB_CO_COB_HB + rb_robot.master_node_id)
            continue;
        assert_string_equal(fault_port_fmt(&e->f, buf, sizeof buf), want[w]);
        w++;
    }
    assert_int_equal(w, 8u);
    assert_true(b->stop_ms >= 0 && periods(b->stop_ms) <= 2);
    report("EMCY", b, qs);
}

static void test_drive_enters_fault(void **state)
{
    (void)state;
    ab_t *b = moving();
    rb_can_frame_t out[4];
    uint8_t n = 0;
    ab_mark(b);
    fault_port_set_time(&b->fp, b->now);
    (void)rb_drive_sim_fault(&b->d[1], 0x3210u, b->now, out, 4u, &n);
    for (uint8_t i = 0; i < n; i++)
        fault_port_inject(&b->fp, &out[i]);
    ab_run(b, 200u);
    assert_true(b->app.master.fault == RB_CO_FAULT_EMCY || b->app.master.fault == RB_CO_FAULT_DRIVE);
    assert_int_equal(b->app.master.fault_node, 2u);
    assert_true(b->app.master.fault_ms - b->t_mark <= 1u);
    int qs = check_frames_after_fault(b, 0);
    assert_int_equal(qs, 2);
    assert_int_equal(b->d[1].ds402, RB_DS402_FAULT);
    assert_true(b->stop_ms >= 0 && periods(b->stop_ms) <= 2);
    report("drive enters fault", b, qs);
}

/* ---- bus ------------------------------------------------------------------------- */

static void test_bus_off_then_recovery(void **state)
{
    (void)state;
    ab_t *b = moving();
    ab_mark(b);
    fault_port_set_bus_off(&b->fp, 1);
    ab_run(b, 200u);
    assert_int_equal(b->app.master.fault, RB_CO_FAULT_BUS_OFF);
    assert_int_equal(b->app.master.fault_ms, b->t_mark);
    for (uint32_t i = 0; i < b->fp.n_log; i++) /* nothing gets out while off */
        assert_false(b->fp.log[i].dir == FP_TX && b->fp.log[i].t_ms > b->t_mark && !b->fp.log[i].lost);
    /* the drives lose the master's heartbeat (50 ms) and quick-stop on their own */
    for (unsigned k = 0; k < 3u; k++)
        assert_int_equal(b->d[k].hb_error, 1u);
    assert_true(b->stop_ms >= 0);
    int32_t stop_ms = b->stop_ms;
    uint32_t back = b->fp.n_log;
    fault_port_set_bus_off(&b->fp, 0);
    ab_run(b, 60u);
    assert_int_equal(b->app.master.bus_off, 0u);
    assert_int_equal(b->app.master.cnt.recoveries, 1u);
    assert_int_equal(b->app.master.phase, RB_CO_PHASE_STOP);
    unsigned qs = 0u;
    for (uint32_t i = back; i < b->fp.n_log; i++) {
        const fp_log_t *e = &b->fp.log[i];
        if (e->dir == FP_TX && is_rpdo(&e->f)) {
            assert_int_equal(vel_of(&e->f), 0);
            assert_int_equal(cw_of(&e->f), RB_CW_QUICK_STOP); /* back on the bus: quick stop at once */
            qs++;
        }
        assert_false(e->dir == FP_TX && e->f.id == RB_CO_COB_NMT && e->f.data[0] == RB_NMT_CMD_START);
    }
    assert_true(qs >= 3u);
    assert_true(periods(stop_ms) <= 7);
    printf("# fault %-28s latched %-2u after    0 ms; drives stop on their own (master heartbeat timeout): "
           "zero after %d ms (%d periods), stopped after %d ms (%d periods); after recovery quick stop at once\n",
           "bus-off, then recovery", (unsigned)RB_CO_FAULT_BUS_OFF, (int)b->zero_ms, periods(b->zero_ms),
           (int)stop_ms, periods(stop_ms));
}

static void test_tpdo_late_then_missing_for_two_syncs(void **state)
{
    (void)state;
    ab_t *b = moving();
    /* late: every TPDO of drive 1 arrives 8 ms after its SYNC, for 20 periods */
    int r = fault_port_rule(&b->fp, FP_RX, FP_DELAY, rb_robot.tpdo.cob_base + 1u, 0x7FFu, 20u);
    b->fp.rule[r].delay_ms = 8u;
    ab_run(b, 250u);
    assert_int_equal(b->app.master.fault, RB_CO_FAULT_NONE); /* within the 30 ms TPDO timeout */
    assert_true(ab_all_moving(b));
    /* missing for two SYNCs: tolerated, the timeout is three periods */
    fault_port_rule(&b->fp, FP_RX, FP_DROP, rb_robot.tpdo.cob_base + 1u, 0x7FFu, 2u);
    ab_run(b, 100u);
    assert_int_equal(b->app.master.fault, RB_CO_FAULT_NONE);
    assert_true(ab_all_moving(b));
    /* missing for good: latched once 30 ms have passed without one */
    ab_mark(b);
    fault_port_rule(&b->fp, FP_RX, FP_DROP, rb_robot.tpdo.cob_base + 1u, 0x7FFu, 0u);
    ab_run(b, 200u);
    assert_int_equal(b->app.master.fault, RB_CO_FAULT_PDO_TIMEOUT);
    assert_int_equal(b->app.master.fault_node, 1u);
    assert_true(b->app.master.fault_detail > rb_robot.tpdo_timeout_ms);
    int qs = check_frames_after_fault(b, 0);
    assert_int_equal(qs, 2);
    assert_true(b->stop_ms >= 0 && periods(b->stop_ms) <= 6);
    report("TPDO missing (after late, 2 lost)", b, qs);
}

static void test_corrupted_frames(void **state)
{
    (void)state;
    ab_t *b = moving();
    /* unknown identifiers, and frames of ours with a wrong DLC, now and then: ignored, counted */
    uint32_t mal0 = b->app.master.cnt.malformed, unex0 = b->app.master.cnt.unexpected;
    for (unsigned i = 0; i < 20u; i++) {
        rb_can_frame_t unknown = { 0x3A5u, 8u, 0u, { 1, 2, 3, 4, 5, 6, 7, 8 } };
        rb_can_frame_t short_hb = { RB_CO_COB_HB + 1u, 0u, 0u, { 0 } };
        fault_port_set_time(&b->fp, b->now);
        fault_port_inject(&b->fp, &unknown);
        fault_port_inject(&b->fp, &short_hb);
        ab_run(b, PERIOD);
    }
    assert_int_equal(b->app.master.fault, RB_CO_FAULT_NONE);
    assert_true(ab_all_moving(b));
    assert_true(b->app.master.cnt.malformed - mal0 >= 20u);
    assert_true(b->app.master.cnt.unexpected - unex0 >= 20u);
    /* every TPDO of drive 3 with a wrong DLC: its state is unknown -> stop */
    ab_mark(b);
    int r = fault_port_rule(&b->fp, FP_RX, FP_BAD_DLC, rb_robot.tpdo.cob_base + 3u, 0x7FFu, 0u);
    b->fp.rule[r].dlc = 3u;
    ab_run(b, 200u);
    assert_int_equal(b->app.master.fault, RB_CO_FAULT_PDO_TIMEOUT);
    assert_int_equal(b->app.master.fault_node, 3u);
    int qs = check_frames_after_fault(b, 0);
    assert_int_equal(qs, 2);
    assert_true(b->stop_ms >= 0 && periods(b->stop_ms) <= 6);
    report("TPDO with wrong DLC", b, qs);
}

static void test_flood_of_unrelated_traffic(void **state)
{
    (void)state;
    ab_t *b = moving();
    /* 1 Mbit/s, 8-byte frames of ~125 bits with stuffing: 8 frames per ms fill the bus */
    b->flood_per_ms = 8u;
    b->flood_id = 0x7E5u; /* unrelated, not a CANopen object of ours */
    uint32_t unex0 = b->app.master.cnt.unexpected;
    ab_run(b, 400u);
    assert_int_equal(b->app.master.fault, RB_CO_FAULT_NONE);
    assert_true(ab_all_moving(b));
    assert_int_equal(b->app.master.cnt.unexpected - unex0, b->flood_sent);
    assert_int_equal(b->fp.in_len < 64u, 1); /* the receive path keeps up: no backlog */
    assert_int_equal(b->app.cnt.late, 0u);
    printf("# fault %-28s none: %u frames in 400 ms taken and ignored, no backlog, no stop\n",
           "flood at 100 % bus load", (unsigned)b->flood_sent);
}

/* ---- environment ------------------------------------------------------------------- */

static void test_environment_stale_stops_comes_back_with_jump(void **state)
{
    (void)state;
    ab_t *b = moving();
    /* stale: the perception node stops sending */
    ab_mark(b);
    b->env_on = 0u;
    ab_run(b, 400u);
    assert_int_equal(b->app.master.fault, RB_CO_FAULT_ENV_STALE);
    assert_true(b->app.cnt.stale > 0u);
    int qs = check_frames_after_fault(b, 0);
    assert_int_equal(qs, 2);
    /* wheels zero once the last snapshot is older than 100 ms, and the
     * master latches the stale fault on the same clock: env_timeout_ms after
     * the last snapshot arrived (0..10 ms before the mark), at a period
     * boundary, then stops the drives within two periods */
    assert_true(b->zero_ms >= 90 && b->zero_ms <= 110);
    assert_true(b->app.master.fault_ms - b->t_mark >= 90u && b->app.master.fault_ms - b->t_mark <= 111u);
    assert_true(b->stop_ms >= 0 && periods(b->stop_ms) <= 13);
    report("environment stops", b, qs);
    /* it comes back with a jump in its sequence numbers and in time: the
     * link accepts it (the old one went stale) but nothing moves */
    uint32_t acc = b->app.link.stats.accepted;
    b->env_seq += 100000u;
    b->env_on = 1u;
    b->now += 5000u; /* the loop itself was not called for 5 s */
    ab_run(b, 300u);
    assert_true(b->app.link.stats.accepted > acc);
    assert_int_equal(b->app.master.phase, RB_CO_PHASE_STOP);
    assert_int_equal(b->app.master.fault, RB_CO_FAULT_ENV_STALE);
    for (unsigned k = 0; k < 3u; k++) {
        assert_int_equal(b->d[k].target_vel, 0);
        assert_true(b->d[k].ds402 != RB_DS402_OP_ENABLED);
    }
    assert_true(b->app.cnt.late >= 1u);
}

static void test_environment_stale_jump_while_running(void **state)
{
    (void)state;
    ab_t *b = moving();
    /* the main loop stalls for 300 ms (a jump in time) while perception goes on */
    ab_mark(b);
    b->now += 300u;
    ab_run(b, 200u);
    assert_true(b->app.master.fault == RB_CO_FAULT_ENV_STALE || b->app.master.fault == RB_CO_FAULT_HEARTBEAT ||
                b->app.master.fault == RB_CO_FAULT_PDO_TIMEOUT);
    assert_int_equal(b->app.master.fault_ms, b->t_mark + 300u); /* on the first call after the jump */
    int qs = check_frames_after_fault(b, 0);
    assert_int_equal(qs, 2);
    assert_true(b->stop_ms >= 300 && periods(b->stop_ms - 300) <= 2); /* after the first call */
    b->t_mark += 300u;
    b->zero_ms -= 300;
    b->stop_ms -= 300;
    report("main loop stalls 300 ms", b, qs);
}

static void test_environment_absurd_value(void **state)
{
    (void)state;
    ab_t *b = moving();
    ab_mark(b);
    b->env_absurd = 1u; /* obstacle 1000 km away: RB_ERR_RANGE in rb_engine_step */
    ab_run(b, 400u);
    assert_true(b->app.cnt.engine_errors > 0u);
    assert_int_equal(b->app.master.fault, RB_CO_FAULT_ENV_STALE);
    int qs = check_frames_after_fault(b, 0);
    assert_int_equal(qs, 2);
    /* the first rejected snapshot zeroes the wheels at once */
    assert_true(b->zero_ms >= 0 && periods(b->zero_ms) <= 2);
    assert_true(b->stop_ms >= 0 && periods(b->stop_ms) <= 13);
    report("environment value absurd", b, qs);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_heartbeat_of_one_drive_lost),
        cmocka_unit_test(test_one_drive_reboots_mid_run),
        cmocka_unit_test(test_emcy),
        cmocka_unit_test(test_drive_enters_fault),
        cmocka_unit_test(test_bus_off_then_recovery),
        cmocka_unit_test(test_tpdo_late_then_missing_for_two_syncs),
        cmocka_unit_test(test_corrupted_frames),
        cmocka_unit_test(test_flood_of_unrelated_traffic),
        cmocka_unit_test(test_environment_stale_stops_comes_back_with_jump),
        cmocka_unit_test(test_environment_stale_jump_while_running),
        cmocka_unit_test(test_environment_absurd_value),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
