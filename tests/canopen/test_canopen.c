/*
 * test_canopen.c - the CANopen master against three simulated CiA 402
 * drives on a fault-injecting bus (bench.h), frame by frame.
 *
 * Robot: knowledge/marmot/robot.xml (nodes 1, 2, 3, master 127, period
 * 10 ms, drive heartbeat 50 ms / timeout 120 ms, master heartbeat 20 ms /
 * drives' timeout 50 ms, SDO timeout 50 ms with 2 retries, TPDO timeout
 * 30 ms, environment timeout 100 ms).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "bench.h"
#include "rb_fixed.h"
#include "rb_kin.h"
#include "robutt_robot.h"

static bench_t g_bench; /* large (logs): static, not on the stack */

static bench_t *fresh(void)
{
    bench_init(&g_bench, &rb_robot);
    return &g_bench;
}

static const char *fmt(const fp_log_t *e, char *buf)
{
    return fault_port_fmt(&e->f, buf, 32u);
}

/* Bus log entries that concern node `id` (boot-up but no other heartbeats). */
static unsigned node_frames(const bench_t *b, uint32_t id, uint32_t from, uint32_t to, char out[][32],
                            unsigned max)
{
    unsigned n = 0u;
    uint32_t i;
    for (i = from; i < to && i < b->fp.n_log && n < max; i++) {
        const fp_log_t *e = &b->fp.log[i];
        uint32_t cob = e->f.id;
        int mine = cob == 0x600u + id || cob == 0x580u + id || cob == 0x200u + id || cob == 0x180u + id ||
                   (cob == 0x700u + id && e->f.data[0] == 0u) ||
                   (cob == 0u && (e->f.data[1] == id || e->f.data[1] == 0u));
        if (mine && !e->lost) {
            fmt(e, out[n++]);
        }
    }
    return n;
}

static void boot_to_run(bench_t *b)
{
    assert_true(bench_run_until_phase(b, RB_CO_PHASE_RUN, 300u));
    assert_int_equal(b->m.fault, RB_CO_FAULT_NONE);
}

/* Run to RUN, then drive at a steady non-zero velocity for a while. */
static void moving(bench_t *b, int32_t w[3])
{
    boot_to_run(b);
    assert_int_equal(rb_kin_inverse(&rb_robot, RB_FX(300), RB_FX(30), RB_FX(10), w), RB_OK);
    assert_int_equal(rb_co_master_set_velocity(&b->m, w), RB_OK);
    bench_run(b, 200u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_NONE);
}

/*
 * After a fault: the number of SYNCs (periods) from the one at or after the
 * latch time until all three drives got a quick stop; also the periods
 * until all three got velocity 0. Asserts the order ramp -> quick stop.
 */
typedef struct {
    int zero_periods;
    int qs_periods;
} stop_t;

static stop_t stop_periods(bench_t *b)
{
    stop_t s = {-1, -1};
    uint32_t t_fault = b->m.fault_ms;
    uint32_t i;
    int syncs = 0;
    unsigned k, zero = 0u, qs = 0u;
    uint8_t got_zero[3] = {0u, 0u, 0u}, got_qs[3] = {0u, 0u, 0u};
    bench_run(b, 60u);
    for (i = 0u; i < b->fp.n_log; i++) {
        const fp_log_t *e = &b->fp.log[i];
        if (e->dir != FP_TX || e->t_ms < t_fault || e->lost) {
            continue;
        }
        if (e->f.id >= 0x201u && e->f.id <= 0x203u) {
            uint16_t cw = (uint16_t)(e->f.data[0] | (e->f.data[1] << 8));
            uint32_t v = (uint32_t)e->f.data[2] | ((uint32_t)e->f.data[3] << 8) |
                         ((uint32_t)e->f.data[4] << 16) | ((uint32_t)e->f.data[5] << 24);
            k = e->f.id - 0x201u;
            assert_int_equal(v, 0u); /* never a velocity after the fault */
            if (!got_zero[k]) {
                got_zero[k] = 1u;
                if (++zero == 3u) {
                    s.zero_periods = syncs + 1;
                }
            }
            if (cw == RB_CW_QUICK_STOP) {
                if (!got_qs[k]) {
                    got_qs[k] = 1u;
                    if (++qs == 3u) {
                        s.qs_periods = syncs + 1;
                    }
                }
            } else {
                assert_int_equal(got_qs[k], 0u); /* once quick stop, always quick stop */
                assert_int_equal(cw, RB_CW_ENABLE_OP); /* only to a drive still enabled */
            }
        }
        if (e->f.id == 0x080u) {
            syncs++;
        }
    }
    return s;
}

/* ---- boot --------------------------------------------------------------------- */

static const char *const k_node1_boot[] = {
    "000#8101",
    "701#00",
    "601#2B17100032000000", "581#6017100000000000", /* 0x1017 producer heartbeat 50 ms */
    "601#2316100132007F00", "581#6016100100000000", /* 0x1016:1 master 127, 50 ms */
    "601#2F29100100000000", "581#6029100100000000", /* 0x1029:1 comm error -> pre-op */
    "601#2B07600003000000", "581#6007600000000000", /* 0x6007 abort connection: quick stop */
    "601#2300140101020080", "581#6000140100000000", /* RPDO1 COB-ID 0x201, disabled */
    "601#2F00140201000000", "581#6000140200000000", /* RPDO1 every SYNC */
    "601#2F00160000000000", "581#6000160000000000", /* RPDO1 mapping cleared */
    "601#2300160110004060", "581#6000160100000000", /* 0x6040 controlword, 16 bits */
    "601#230016022000FF60", "581#6000160200000000", /* 0x60FF target velocity, 32 bits */
    "601#2F00160002000000", "581#6000160000000000", /* two objects mapped */
    "601#2300140101020000", "581#6000140100000000", /* RPDO1 COB-ID 0x201, enabled */
    "601#2300180181010080", "581#6000180100000000", /* TPDO1 COB-ID 0x181, disabled */
    "601#2F00180201000000", "581#6000180200000000", /* TPDO1 every SYNC */
    "601#2F001A0000000000", "581#60001A0000000000",
    "601#23001A0110004160", "581#60001A0100000000", /* 0x6041 statusword */
    "601#23001A0220006C60", "581#60001A0200000000", /* 0x606C velocity actual */
    "601#2F001A0002000000", "581#60001A0000000000",
    "601#2300180181010000", "581#6000180100000000", /* TPDO1 enabled */
    "601#2F60600003000000", "581#6060600000000000", /* 0x6060 = 3 profile velocity */
    "601#2383600088130000", "581#6083600000000000", /* 0x6083 5000 rpm/s */
    "601#2384600088130000", "581#6084600000000000", /* 0x6084 5000 rpm/s */
    "601#2385600010270000", "581#6085600000000000", /* 0x6085 10000 rpm/s */
    "601#2B5A600002000000", "581#605A600000000000", /* 0x605A quick stop option 2 */
    "000#0101",                                      /* NMT start node 1 */
    "201#000000000000", "181#400200000000",          /* disable voltage; switch on disabled */
    "201#060000000000", "181#310200000000",          /* shutdown; ready to switch on */
    "201#070000000000", "181#330200000000",          /* switch on; switched on */
    "201#0F0000000000", "181#370200000000",          /* enable operation; operation enabled */
};

static void test_boot_of_three_drives_frame_by_frame(void **state)
{
    bench_t *b = fresh();
    char got[128][32];
    char buf[32];
    unsigned n, i, k;
    const unsigned n_exp = sizeof k_node1_boot / sizeof k_node1_boot[0];
    (void)state;
    boot_to_run(b);
    /* the very first frames on the bus, all nodes, in order */
    {
        static const char *const first[] = {
            "77F#00", "000#8101", "000#8102", "000#8103", "701#00", "702#00", "703#00",
            "601#2B17100032000000", "602#2B17100032000000", "603#2B17100032000000",
            "581#6017100000000000", "582#6017100000000000", "583#6017100000000000",
        };
        for (i = 0u; i < sizeof first / sizeof first[0]; i++) {
            assert_string_equal(fmt(&b->fp.log[i], buf), first[i]);
        }
        assert_int_equal(b->fp.log[0].t_ms, BENCH_T0);
        assert_int_equal(b->fp.log[4].t_ms, BENCH_T0 + 5u); /* boot delay */
        assert_int_equal(b->fp.log[7].t_ms, BENCH_T0 + 6u);
    }
    n = node_frames(b, 1u, 0u, b->fp.n_log, got, 128u);
    assert_true(n >= n_exp);
    for (i = 0u; i < n_exp; i++) {
        assert_string_equal(got[i], k_node1_boot[i]);
    }
    /* nodes 2 and 3 got the same list with their own COB-IDs */
    for (k = 2u; k <= 3u; k++) {
        char e1[32], e2[32];
        n = node_frames(b, k, 0u, b->fp.n_log, got, 128u);
        assert_true(n >= n_exp);
        snprintf(e1, sizeof e1, "60%u#230014010%u020080", k, k);
        snprintf(e2, sizeof e2, "60%u#230018018%u010000", k, k);
        assert_string_equal(got[10], e1);
        assert_string_equal(got[36], e2);
    }
    /* the drives hold what was written */
    {
        uint32_t v = 0u;
        assert_int_equal(rb_drive_sim_get(&b->d[1], 0x6060u, 0u, &v), RB_OK);
        assert_int_equal(v, 3u);
        assert_int_equal(rb_drive_sim_get(&b->d[2], 0x1400u, 1u, &v), RB_OK);
        assert_int_equal(v, 0x203u);
        assert_int_equal(rb_drive_sim_get(&b->d[0], 0x1016u, 1u, &v), RB_OK);
        assert_int_equal(v, 0x007F0032u);
    }
    assert_int_equal(b->m.cnt.unexpected, 0u);
    assert_int_equal(b->m.cnt.malformed, 0u);
    assert_true(bench_never_moves_disabled(b));
}

/* ---- steady state --------------------------------------------------------------- */

static void test_steady_state_sync_and_three_rpdos_per_period(void **state)
{
    bench_t *b = fresh();
    int32_t w[3];
    uint32_t i, start;
    unsigned periods = 0u, rpdo = 0u, tpdo = 0u, mhb = 0u, dhb = 0u;
    char buf[32], exp[32];
    (void)state;
    boot_to_run(b);
    bench_run(b, 100u);
    /* 300 mm/s towards 30 deg, turning 10 deg/s; what rb_kin says, and
     * what the float model says within a unit */
    assert_int_equal(rb_kin_inverse(&rb_robot, RB_FX(300), RB_FX(30), RB_FX(10), w), RB_OK);
    /* front wheel: 3.05577 rpm/(mm/s) * (150 mm/s right + 200 mm * 10 deg/s in rad) = 565.04 */
    assert_int_equal(w[0], 565);
    assert_int_equal(rb_co_master_set_velocity(&b->m, w), RB_OK);
    /* align to a period boundary, then watch 10 periods = 100 ms */
    while (b->now % 10u != 0u) {
        bench_step(b);
    }
    bench_run(b, 200u); /* 810 rpm at 5000 rpm/s take 162 ms */
    start = b->fp.n_log;
    bench_run(b, 100u);
    for (i = start; i < b->fp.n_log; i++) {
        const fp_log_t *e = &b->fp.log[i];
        if (e->f.id == 0x080u) {
            /* a SYNC is preceded by exactly the three RPDOs, in node order */
            unsigned k;
            periods++;
            for (k = 0u; k < 3u; k++) {
                uint32_t v = (uint32_t)w[k];
                snprintf(exp, sizeof exp, "20%u#0F00%02X%02X%02X%02X", k + 1u, v & 0xFFu, (v >> 8) & 0xFFu,
                         (v >> 16) & 0xFFu, v >> 24);
                assert_string_equal(fmt(&b->fp.log[i - 3u + k], buf), exp);
            }
            assert_int_equal(e->f.dlc, 0u);
        }
        if (e->f.id >= 0x201u && e->f.id <= 0x203u) {
            rpdo++;
        }
        if (e->f.id >= 0x181u && e->f.id <= 0x183u) {
            tpdo++;
        }
        if (e->f.id == 0x77Fu) {
            mhb++;
            assert_int_equal(e->f.data[0], RB_NMT_OPERATIONAL);
        }
        if (e->f.id >= 0x701u && e->f.id <= 0x703u) {
            dhb++;
        }
    }
    assert_int_equal(periods, 10u);
    assert_int_equal(rpdo, 30u);
    assert_int_equal(tpdo, 30u);
    assert_int_equal(mhb, 5u);  /* 100 ms / 20 ms */
    assert_int_equal(dhb, 6u);  /* 3 drives * 100 ms / 50 ms */
    /* the drives follow: velocity actual reached the setpoint */
    assert_int_equal(b->d[0].vel_actual, w[0]);
    assert_int_equal(b->m.node[1].vel_actual, w[1]);
    assert_true(bench_never_moves_disabled(b));
}

static void test_set_velocity_errors(void **state)
{
    bench_t *b = fresh();
    int32_t w[3] = {100, 100, 100};
    int32_t big[3] = {4584, 0, 0};
    (void)state;
    assert_int_equal(rb_co_master_set_velocity(&b->m, w), RB_ERR_STATE); /* still booting */
    boot_to_run(b);
    assert_int_equal(rb_co_master_set_velocity(&b->m, big), RB_ERR_ARG);
    assert_int_equal(b->m.setpoint[0], 0);
    assert_int_equal(rb_co_master_set_velocity(&b->m, w), RB_OK);
    assert_int_equal(rb_co_master_stop(&b->m, 7u, b->now), RB_OK);
    assert_int_equal(rb_co_master_set_velocity(&b->m, w), RB_ERR_FAULT);
    assert_int_equal(b->m.setpoint[0], 0);
    assert_int_equal(rb_co_master_set_velocity(NULL, w), RB_ERR_NULL);
    {
        rb_co_master_t m;
        rb_robot_t bad = rb_robot;
        bad.wheel[2].node_id = 1u; /* duplicate node id */
        assert_int_equal(rb_co_master_init(&m, &bad, &b->port), RB_ERR_KB);
        bad = rb_robot;
        bad.format = RB_ROBOT_FORMAT_VERSION + 1u; /* any other layout */
        assert_int_equal(rb_co_master_init(&m, &bad, &b->port), RB_ERR_KB);
        assert_int_equal(rb_co_master_init(&m, &rb_robot, NULL), RB_ERR_NULL);
    }
}

/* ---- faults ------------------------------------------------------------------------ */

static void test_lost_heartbeat_stops_all_three(void **state)
{
    bench_t *b = fresh();
    int32_t w[3];
    uint32_t t0;
    stop_t s;
    (void)state;
    moving(b, w);
    t0 = b->now;
    fault_port_rule(&b->fp, FP_RX, FP_DROP, 0x702u, 0x7FFu, 0u);
    bench_run_until_phase(b, RB_CO_PHASE_STOP, 400u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_HEARTBEAT);
    assert_int_equal(b->m.fault_node, 2u);
    /* detected when 120 ms passed since the last heartbeat seen */
    assert_true(b->m.fault_ms - t0 <= 121u + 50u);
    assert_true(b->m.fault_detail == 121u);
    s = stop_periods(b);
    assert_int_equal(s.zero_periods, 1);
    assert_int_equal(s.qs_periods, 2);
    assert_true(b->d[0].ds402 != RB_DS402_OP_ENABLED && b->d[2].ds402 != RB_DS402_OP_ENABLED);
    assert_true(bench_never_moves_disabled(b));
    printf("# stop latency: heartbeat lost: detected %u ms after the last heartbeat, quick stop in %d periods\n",
           (unsigned)b->m.fault_detail, s.qs_periods);
}

static void test_emcy_stops_all_three_and_latches(void **state)
{
    bench_t *b = fresh();
    int32_t w[3];
    rb_can_frame_t out[4];
    uint8_t n = 0u;
    stop_t s;
    rb_co_status_t st;
    (void)state;
    moving(b, w);
    while (b->now % 10u != 1u) {
        bench_step(b); /* just after a period: the worst case */
    }
    fault_port_set_time(&b->fp, b->now);
    rb_drive_sim_fault(&b->d[1], 0x2310u, b->now, out, 4u, &n);
    fault_port_inject(&b->fp, &out[0]);
    bench_run_until_phase(b, RB_CO_PHASE_STOP, 20u);
    assert_int_equal(rb_co_master_status(&b->m, &st), RB_OK);
    assert_int_equal(st.fault, RB_CO_FAULT_EMCY);
    assert_int_equal(st.fault_node, 2u);
    assert_int_equal(st.fault_detail, 0x012310u); /* error register 1, code 0x2310 */
    s = stop_periods(b);
    assert_int_equal(s.zero_periods, 1);
    assert_int_equal(s.qs_periods, 2);
    /* latched: an "error reset" EMCY and time change nothing */
    bench_run(b, 500u);
    assert_int_equal(b->m.phase, RB_CO_PHASE_STOP);
    assert_int_equal(rb_co_master_process(&b->m, b->now), RB_ERR_FAULT);
    assert_true(bench_never_moves_disabled(b));
    printf("# stop latency: EMCY: quick stop in %d periods after detection\n", s.qs_periods);
}

static void test_drive_fault_without_emcy_seen_in_statusword(void **state)
{
    bench_t *b = fresh();
    int32_t w[3];
    rb_can_frame_t out[4];
    uint8_t n = 0u;
    stop_t s;
    (void)state;
    moving(b, w);
    fault_port_rule(&b->fp, FP_RX, FP_DROP, 0x081u, 0x7FFu, 0u); /* the EMCY is lost */
    fault_port_set_time(&b->fp, b->now);
    rb_drive_sim_fault(&b->d[0], 0x3210u, b->now, out, 4u, &n);
    fault_port_inject(&b->fp, &out[0]);
    bench_run_until_phase(b, RB_CO_PHASE_STOP, 20u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_DRIVE);
    assert_int_equal(b->m.fault_node, 1u);
    assert_int_equal(b->m.fault_detail, 0x021Fu); /* fault reaction active */
    s = stop_periods(b);
    assert_true(s.qs_periods <= 2 && s.qs_periods >= 1);
    assert_true(bench_never_moves_disabled(b));
    printf("# stop latency: drive fault (statusword): quick stop in %d periods after detection\n", s.qs_periods);
}

static void test_rebooted_drive_is_reconfigured_but_stays_disabled(void **state)
{
    bench_t *b = fresh();
    int32_t w[3];
    rb_can_frame_t reset = {0u, 2u, 0u, {RB_NMT_CMD_RESET_NODE, 2u, 0, 0, 0, 0, 0, 0}};
    rb_can_frame_t out[4];
    uint8_t n = 0u;
    uint32_t from, i;
    unsigned sdo = 0u, starts = 0u;
    stop_t s;
    (void)state;
    moving(b, w);
    /* drive 2 resets by itself (brown-out): as if it got an NMT reset */
    rb_drive_sim_rx(&b->d[1], &reset, b->now, out, 4u, &n);
    from = b->fp.n_log;
    bench_run_until_phase(b, RB_CO_PHASE_STOP, 40u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_REBOOT);
    assert_int_equal(b->m.fault_node, 2u);
    s = stop_periods(b);
    assert_true(s.qs_periods <= 2);
    bench_run(b, 300u);
    for (i = from; i < b->fp.n_log; i++) {
        const fp_log_t *e = &b->fp.log[i];
        if (e->dir == FP_TX && e->f.id == 0x602u) {
            sdo++;
        }
        if (e->dir == FP_TX && e->f.id == 0u && e->f.data[0] == 1u && e->f.data[1] == 2u) {
            starts++;
        }
    }
    assert_int_equal(sdo, rb_robot.n_sdo); /* configured again from the start */
    assert_int_equal(starts, 1u);
    assert_int_equal(b->m.node[1].state, RB_CO_NODE_STARTED);
    assert_int_equal(b->d[1].nmt, RB_NMT_OPERATIONAL);
    assert_int_equal(b->d[1].ds402, RB_DS402_SWITCH_ON_DISABLED); /* no motion without a fault reset */
    assert_int_equal(b->m.phase, RB_CO_PHASE_STOP);
    assert_true(bench_never_moves_disabled(b));
}

/* Longest gap between two SYNCs and the master heartbeat states seen in the
 * log from `from` on; also RPDOs to node `id` before its NMT start. */
typedef struct {
    uint32_t max_sync_gap;
    unsigned syncs;
    unsigned hb_not_op;     /* master heartbeats other than 05 */
    unsigned hb;
    unsigned rpdo_before_start; /* RPDOs to the rebooting node before its NMT start */
} cycle_t;

static cycle_t cycle_from(const bench_t *b, uint32_t from, uint32_t id)
{
    cycle_t c = {0u, 0u, 0u, 0u, 0u};
    uint32_t i, last = 0u;
    int started = 0, seen = 0;
    for (i = from; i > 0u && !seen; i--) {
        /* the gap runs from the last SYNC before `from` */
        if (b->fp.log[i - 1u].dir == FP_TX && b->fp.log[i - 1u].f.id == 0x080u) {
            last = b->fp.log[i - 1u].t_ms;
            seen = 1;
        }
    }
    for (i = from; i < b->fp.n_log; i++) {
        const fp_log_t *e = &b->fp.log[i];
        if (e->dir != FP_TX) {
            continue;
        }
        if (e->f.id == 0x080u) {
            if ((seen || c.syncs > 0u) && e->t_ms - last > c.max_sync_gap) {
                c.max_sync_gap = e->t_ms - last;
            }
            last = e->t_ms;
            c.syncs++;
        }
        if (e->f.id == 0x77Fu) {
            c.hb++;
            if (e->f.data[0] != RB_NMT_OPERATIONAL) {
                c.hb_not_op++;
            }
        }
        if (e->f.id == 0u && e->f.data[0] == RB_NMT_CMD_START && e->f.data[1] == id) {
            started = 1;
        }
        if (e->f.id == 0x200u + id && !started) {
            c.rpdo_before_start++;
        }
    }
    return c;
}

/* Issue 22: a node that failed its re-configuration is booted again by the
 * fault reset while the other two are started. The SYNC cycle (10 ms) and
 * the other nodes' RPDOs go on through that partial re-boot, the rebooting
 * node gets no RPDO until it is started again (it is pre-operational), and
 * the master's own heartbeat says 05 throughout: no NMT command changed
 * its state. */
static void test_partial_reboot_after_fault_reset_keeps_sync_and_heartbeat(void **state)
{
    bench_t *b = fresh();
    int32_t w[3];
    rb_can_frame_t reset = {0u, 2u, 0u, {RB_NMT_CMD_RESET_NODE, 2u, 0, 0, 0, 0, 0, 0}};
    rb_can_frame_t out[4];
    uint8_t n = 0u;
    uint32_t from, i;
    unsigned rpdo1 = 0u, rpdo3 = 0u, node2_sdo = 0u;
    cycle_t c;
    (void)state;
    moving(b, w);
    /* drive 2 browns out and, configured again, aborts 0x6083: it fails */
    b->d[1].abort_index = 0x6083u;
    b->d[1].abort_code = 0x06090030u;
    rb_drive_sim_rx(&b->d[1], &reset, b->now, out, 4u, &n);
    bench_run(b, 200u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_REBOOT);
    assert_int_equal(b->m.node[1].state, RB_CO_NODE_FAILED);
    b->d[1].abort_index = 0u; /* repaired */
    from = b->fp.n_log;
    assert_int_equal(rb_co_master_fault_reset(&b->m, b->now), RB_OK);
    assert_int_equal(b->m.phase, RB_CO_PHASE_BOOT);
    assert_true(bench_run_until_phase(b, RB_CO_PHASE_RUN, 300u));
    bench_run(b, 50u);
    for (i = from; i < b->fp.n_log; i++) {
        const fp_log_t *e = &b->fp.log[i];
        rpdo1 += e->dir == FP_TX && e->f.id == 0x201u;
        rpdo3 += e->dir == FP_TX && e->f.id == 0x203u;
        node2_sdo += e->dir == FP_TX && e->f.id == 0x602u;
    }
    c = cycle_from(b, from, 2u);
    assert_int_equal(node2_sdo, rb_robot.n_sdo); /* it was configured again, whole */
    assert_true(c.syncs >= 8u);
    assert_int_equal(c.max_sync_gap, 10u);      /* no pause in the SYNC cycle */
    assert_int_equal(rpdo1, c.syncs);           /* one RPDO per SYNC to the started nodes */
    assert_int_equal(rpdo3, c.syncs);
    assert_int_equal(c.rpdo_before_start, 0u);
    assert_true(c.hb >= 4u);
    assert_int_equal(c.hb_not_op, 0u);          /* 05 throughout, no 7F */
    assert_int_equal(b->m.fault, RB_CO_FAULT_NONE);
    /* and the robot moves again */
    assert_int_equal(rb_co_master_set_velocity(&b->m, w), RB_OK);
    bench_run(b, 250u);
    assert_int_equal(b->d[1].vel_actual, w[1]);
    assert_true(bench_never_moves_disabled(b));
}

/* Issue 22: a start-up that failed leaves the master pre-operational. Its
 * heartbeat says 7F, and, pre-operational, it sends no PDO and no SYNC
 * (CiA 301 7.3.2.2: no PDO communication outside operational); no drive
 * was ever enabled, so there is nothing to stop. */
static void test_failed_start_up_master_heartbeat_stays_preoperational(void **state)
{
    bench_t *b = fresh();
    uint32_t i;
    unsigned hb = 0u, pdo = 0u, sync = 0u;
    (void)state;
    b->d[2].abort_index = 0x6083u;
    b->d[2].abort_code = 0x06090030u;
    bench_run(b, 300u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_SDO_ABORT);
    for (i = 0u; i < b->fp.n_log; i++) {
        const fp_log_t *e = &b->fp.log[i];
        if (e->dir != FP_TX) {
            continue;
        }
        if (e->f.id == 0x77Fu && e->t_ms > BENCH_T0) {
            hb++;
            assert_int_equal(e->f.data[0], RB_NMT_PREOP);
        }
        pdo += e->f.id >= 0x201u && e->f.id <= 0x203u;
        sync += e->f.id == 0x080u;
    }
    assert_true(hb >= 10u);
    assert_int_equal(pdo, 0u);
    assert_int_equal(sync, 0u);
    /* after the repair and a fault reset it boots, and becomes operational */
    b->d[2].abort_index = 0u;
    assert_int_equal(rb_co_master_fault_reset(&b->m, b->now), RB_OK);
    assert_true(bench_run_until_phase(b, RB_CO_PHASE_RUN, 300u));
    bench_run(b, 40u);
    assert_true(b->fp.log[b->fp.n_log - 1u].t_ms > 0u);
    {
        cycle_t c = cycle_from(b, b->fp.n_log > 40u ? b->fp.n_log - 40u : 0u, 0u);
        assert_true(c.hb >= 1u);
        assert_int_equal(c.hb_not_op, 0u);
    }
}

/* A heartbeat queued while the master is pre-operational but held back by
 * busy mailboxes until it is operational says 05: the state it goes out
 * in (CiA 301), not 7F. Found by fuzz_master (corpus
 * regress_heartbeat_queued_preop); before the fix it said 7F. */
static unsigned started_drives(const bench_t *b)
{
    unsigned k, started = 0u;
    for (k = 0u; k < RB_ROBOT_N_WHEELS; k++) {
        started += b->m.node[k].state == RB_CO_NODE_STARTED;
    }
    return started;
}

static void test_heartbeat_held_back_says_the_state_it_goes_out_in(void **state)
{
    bench_t *b = fresh();
    uint32_t from, i, t_started;
    unsigned hb = 0u;
    (void)state;
    /* a first run finds the millisecond the last drive is started in (the
     * bench is deterministic) */
    for (i = 0u; i < 1000u && started_drives(b) < RB_ROBOT_N_WHEELS; i++) {
        bench_step(b);
    }
    assert_int_equal(started_drives(b), RB_ROBOT_N_WHEELS);
    t_started = b->now - 1u;
    /* the second run: mailboxes busy from that millisecond on, and a
     * heartbeat due in it, before the period that makes the master
     * operational */
    b = fresh();
    while (b->now < t_started) {
        bench_step(b);
    }
    b->m.next_hb_ms = t_started;
    b->fp.busy_sends = 100000u;
    from = b->fp.n_log;
    bench_step(b);
    assert_int_equal(started_drives(b), RB_ROBOT_N_WHEELS);
    assert_int_equal(b->m.phase, RB_CO_PHASE_BOOT);
    assert_int_equal(b->m.nmt, RB_NMT_PREOP); /* the heartbeat was queued as 7F */
    assert_true(b->m.txq_len >= 2u);          /* NMT start and the heartbeat */
    assert_true(bench_run_until_phase(b, RB_CO_PHASE_ENABLE, 20u));
    assert_int_equal(b->m.nmt, RB_NMT_OPERATIONAL);
    assert_int_equal(b->fp.n_log, from); /* nothing went out meanwhile */
    b->fp.busy_sends = 0u;
    bench_step(b);
    for (i = from; i < b->fp.n_log; i++) {
        const fp_log_t *e = &b->fp.log[i];
        if (e->dir == FP_TX && e->f.id == 0x77Fu) {
            hb++;
            assert_int_equal(e->f.data[0], RB_NMT_OPERATIONAL);
        }
    }
    assert_true(hb >= 1u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_NONE);
}

static void test_bus_off_stops_and_recovers_without_motion(void **state)
{
    bench_t *b = fresh();
    int32_t w[3];
    uint32_t t_off, i;
    unsigned sent_during = 0u;
    unsigned k;
    (void)state;
    moving(b, w);
    t_off = b->now;
    fault_port_set_bus_off(&b->fp, 1);
    bench_step(b);
    assert_int_equal(b->m.fault, RB_CO_FAULT_BUS_OFF);
    assert_int_equal(b->m.fault_ms, t_off);
    bench_run(b, 200u); /* 50 ms to notice, 81 ms to brake 810 rpm at 10000 rpm/s */
    for (i = 0u; i < b->fp.n_log; i++) {
        if (b->fp.log[i].t_ms > t_off && b->fp.log[i].dir == FP_TX) {
            sent_during++;
        }
    }
    assert_int_equal(sent_during, 0u);
    assert_true(b->fp.recover_calls >= 10u);
    /* the drives lost the master's heartbeat (50 ms) and quick-stopped themselves */
    for (k = 0u; k < 3u; k++) {
        assert_int_equal(b->d[k].hb_error, 1u);
        assert_int_equal(b->d[k].vel_actual, 0);
        assert_true(b->d[k].ds402 != RB_DS402_OP_ENABLED);
    }
    fault_port_set_bus_off(&b->fp, 0);
    i = b->fp.n_log;
    bench_run(b, 30u);
    assert_int_equal(b->m.bus_off, 0u);
    assert_int_equal(b->m.cnt.bus_off, 1u);
    assert_int_equal(b->m.cnt.recoveries, 1u);
    assert_true(bench_find(b, i, FP_TX, 0x201u, RB_CW_QUICK_STOP) >= 0);
    assert_int_equal(bench_find(b, i, FP_TX, 0x201u, RB_CW_ENABLE_OP), -1);
    assert_int_equal(b->m.phase, RB_CO_PHASE_STOP);
    assert_true(bench_never_moves_disabled(b));
    printf("# stop latency: bus-off: drives stop on their own after master_timeout 50 ms (5 periods)\n");
}

static void test_stale_environment_stops(void **state)
{
    bench_t *b = fresh();
    int32_t w[3];
    uint32_t last;
    stop_t s;
    (void)state;
    moving(b, w);
    b->feed_env = 0u;
    last = b->m.last_env_ms;
    bench_run_until_phase(b, RB_CO_PHASE_STOP, 200u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_ENV_STALE);
    assert_int_equal(b->m.fault_ms - last, 101u); /* first ms beyond 100 */
    s = stop_periods(b);
    assert_true(s.qs_periods <= 2);
    printf("# stop latency: stale environment: detected 101 ms after the last snapshot, quick stop in %d periods\n",
           s.qs_periods);
}

static void test_missing_tpdo_stops(void **state)
{
    bench_t *b = fresh();
    int32_t w[3];
    stop_t s;
    (void)state;
    moving(b, w);
    fault_port_rule(&b->fp, FP_RX, FP_DROP, 0x183u, 0x7FFu, 0u);
    bench_run_until_phase(b, RB_CO_PHASE_STOP, 100u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_PDO_TIMEOUT);
    assert_int_equal(b->m.fault_node, 3u);
    assert_int_equal(b->m.fault_detail, 31u);
    s = stop_periods(b);
    assert_true(s.qs_periods <= 2);
    printf("# stop latency: TPDO missing: detected after 31 ms, quick stop in %d periods\n", s.qs_periods);
}

static void test_corrupted_statusword_stops(void **state)
{
    bench_t *b = fresh();
    int32_t w[3];
    int r;
    stop_t s;
    (void)state;
    moving(b, w);
    r = fault_port_rule(&b->fp, FP_RX, FP_CORRUPT, 0x181u, 0x7FFu, 1u);
    b->fp.rule[r].byte = 0u;
    b->fp.rule[r].xor_mask = 0x04u; /* operation enabled -> switched on */
    bench_run_until_phase(b, RB_CO_PHASE_STOP, 30u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_DRIVE);
    assert_int_equal(b->m.fault_detail, 0x0233u);
    s = stop_periods(b);
    assert_true(s.qs_periods <= 2);
}

static void test_delayed_tpdos_stop(void **state)
{
    bench_t *b = fresh();
    int32_t w[3];
    int r;
    (void)state;
    moving(b, w);
    r = fault_port_rule(&b->fp, FP_RX, FP_DELAY, 0x182u, 0x7FFu, 0u);
    b->fp.rule[r].delay_ms = 45u;
    bench_run_until_phase(b, RB_CO_PHASE_STOP, 100u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_PDO_TIMEOUT);
    assert_int_equal(b->m.fault_node, 2u);
}

static void test_busy_mailboxes_delay_then_stop(void **state)
{
    bench_t *b = fresh();
    int32_t w[3];
    uint32_t from;
    char buf[32];
    (void)state;
    moving(b, w);
    while (b->now % 10u != 0u) {
        bench_step(b);
    }
    /* three busy answers (one per call: the master retries the head of its
     * queue on the next call), then the period's frames go out in order */
    b->fp.busy_sends = 3u;
    from = b->fp.n_log;
    bench_run(b, 3u);
    assert_int_equal(b->fp.n_log, from); /* nothing went out yet */
    bench_step(b);
    assert_int_equal(b->m.cnt.tx_busy, 3u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_NONE);
    assert_int_equal(b->fp.log[from].f.id, 0x201u);
    assert_int_equal(b->fp.log[from + 3u].f.id, 0x080u);
    assert_string_equal(fault_port_fmt(&b->fp.log[from + 3u].f, buf, sizeof buf), "080#");
    /* mailboxes full for good: the drives miss SYNC, TPDO1 stops (30 ms),
     * and the queue then overflows (16 frames) */
    b->fp.busy_sends = 100000u;
    bench_run(b, 60u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_PDO_TIMEOUT);
    assert_true(b->m.cnt.tx_dropped > 0u);
}

/* ---- SDO failures ---------------------------------------------------------------- */

static void test_sdo_abort_fails_that_drive_and_stops(void **state)
{
    bench_t *b = fresh();
    uint32_t i;
    long abort_at = -1;
    char buf[32];
    (void)state;
    b->d[1].abort_index = 0x6083u;
    b->d[1].abort_subindex = 0u;
    b->d[1].abort_code = 0x06090030u; /* value range exceeded */
    bench_run(b, 300u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_SDO_ABORT);
    assert_int_equal(b->m.fault_node, 2u);
    assert_int_equal(b->m.fault_detail, 0x06090030u);
    assert_int_equal(b->m.node[1].state, RB_CO_NODE_FAILED);
    for (i = 0u; i < b->fp.n_log; i++) {
        if (b->fp.log[i].f.id == 0x582u && b->fp.log[i].f.data[0] == 0x80u) {
            assert_string_equal(fmt(&b->fp.log[i], buf), "582#8083600030000906");
            abort_at = (long)i;
        }
    }
    assert_true(abort_at > 0);
    assert_int_equal(bench_find(b, (uint32_t)abort_at, FP_TX, 0x602u, -1), -1); /* nothing more asked */
    /* the other two were configured and started, but nobody is enabled */
    assert_int_equal(b->m.node[0].state, RB_CO_NODE_STARTED);
    assert_int_equal(b->m.node[2].state, RB_CO_NODE_STARTED);
    assert_int_equal(bench_find(b, 0u, FP_TX, 0x201u, RB_CW_ENABLE_OP), -1);
    assert_true(bench_never_moves_disabled(b));
}

static void test_sdo_never_answered_retries_then_aborts(void **state)
{
    bench_t *b = fresh();
    uint32_t i;
    uint32_t t[4];
    unsigned n = 0u;
    char buf[32];
    (void)state;
    b->d[2].sdo_mute = 1u;
    bench_run(b, 400u);
    for (i = 0u; i < b->fp.n_log && n < 4u; i++) {
        if (b->fp.log[i].f.id == 0x603u) {
            t[n] = b->fp.log[i].t_ms;
            if (n < 3u) {
                assert_string_equal(fmt(&b->fp.log[i], buf), "603#2B17100032000000");
            } else {
                /* the master aborts the transfer: 0x05040000 SDO protocol timed out */
                assert_string_equal(fmt(&b->fp.log[i], buf), "603#8017100000000405");
            }
            n++;
        }
    }
    assert_int_equal(n, 4u);
    assert_int_equal(t[0], BENCH_T0 + 6u);
    assert_int_equal(t[1], BENCH_T0 + 56u);  /* 50 ms timeout, retry 1 */
    assert_int_equal(t[2], BENCH_T0 + 106u); /* retry 2 */
    assert_int_equal(t[3], BENCH_T0 + 156u); /* give up */
    assert_int_equal(b->m.fault, RB_CO_FAULT_SDO_TIMEOUT);
    assert_int_equal(b->m.fault_node, 3u);
    assert_int_equal(b->m.fault_detail, 0x101700u);
    assert_int_equal(b->m.cnt.sdo_retries, 2u);
    assert_int_equal(bench_find(b, 0u, FP_TX, 0x201u, RB_CW_ENABLE_OP), -1);
}

static void test_no_bootup_times_out(void **state)
{
    bench_t *b = fresh();
    (void)state;
    b->d[0].mute = 1u;
    bench_run(b, 2100u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_BOOT_TIMEOUT);
    assert_int_equal(b->m.fault_node, 1u);
    assert_int_equal(b->m.fault_ms, BENCH_T0 + 2001u);
    assert_int_equal(bench_find(b, 0u, FP_TX, 0x202u, RB_CW_ENABLE_OP), -1);
}

static void test_drive_that_ignores_controlwords_times_out(void **state)
{
    bench_t *b = fresh();
    (void)state;
    fault_port_rule(&b->fp, FP_TX, FP_DROP, 0x203u, 0x7FFu, 0u);
    bench_run(b, 700u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_ENABLE_TIMEOUT);
    assert_int_equal(b->m.fault_node, 3u);
    assert_int_equal(b->m.fault_detail, 0x0240u); /* still switch on disabled */
    assert_true(bench_never_moves_disabled(b));
}

/* ---- fault reset ------------------------------------------------------------------- */

static void test_fault_reset_brings_motion_back(void **state)
{
    bench_t *b = fresh();
    int32_t w[3];
    rb_can_frame_t out[4];
    uint8_t n = 0u;
    uint32_t from;
    (void)state;
    moving(b, w);
    fault_port_set_time(&b->fp, b->now);
    rb_drive_sim_fault(&b->d[1], 0x2310u, b->now, out, 4u, &n);
    fault_port_inject(&b->fp, &out[0]);
    bench_run(b, 200u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_EMCY);
    assert_int_equal(b->d[1].ds402, RB_DS402_FAULT);
    from = b->fp.n_log;
    assert_int_equal(rb_co_master_fault_reset(&b->m, b->now), RB_OK);
    assert_true(bench_run_until_phase(b, RB_CO_PHASE_RUN, 200u));
    /* the faulty drive got a rising edge of bit 7 */
    assert_true(bench_find(b, from, FP_TX, 0x202u, RB_CW_FAULT_RESET) >= 0);
    assert_int_equal(rb_co_master_set_velocity(&b->m, w), RB_OK);
    bench_run(b, 200u);
    assert_int_equal(b->m.fault, RB_CO_FAULT_NONE);
    assert_int_equal(b->d[2].vel_actual, w[2]);
    assert_true(bench_never_moves_disabled(b));
    /* nothing to reset now */
    assert_int_equal(rb_co_master_fault_reset(&b->m, b->now), RB_ERR_STATE);
}

/* Found by fuzz_master: a reset whose own NMT commands cannot be queued
 * (every mailbox busy, the transmit queue full) latches a new fault; the
 * master must stay stopped with it, not go back to ENABLE. */
static void test_fault_reset_that_cannot_send_stays_stopped(void **state)
{
    bench_t *b = fresh();
    int32_t w[3];
    (void)state;
    moving(b, w);
    assert_int_equal(rb_co_master_stop(&b->m, 7u, b->now), RB_OK);
    b->fp.busy_sends = 100000u; /* nothing leaves: the queue fills up */
    bench_run(b, 50u);
    assert_int_equal(b->m.txq_len, RB_CO_TXQ_LEN);
    assert_int_equal(rb_co_master_fault_reset(&b->m, b->now), RB_ERR_FAULT);
    assert_int_equal(b->m.phase, RB_CO_PHASE_STOP);
    assert_int_equal(b->m.fault, RB_CO_FAULT_TX);
    b->fp.busy_sends = 0u;
    bench_run(b, 200u);
    assert_int_equal(b->m.phase, RB_CO_PHASE_STOP); /* latched until the next reset */
    assert_true(bench_never_moves_disabled(b));
}

static void test_fault_reset_refused_when_policy_is_never(void **state)
{
    static rb_robot_t never;
    bench_t *b;
    int32_t w[3];
    (void)state;
    never = rb_robot;
    never.fault_reset = (uint8_t)RB_FAULT_RESET_NEVER;
    bench_init(&g_bench, &never);
    b = &g_bench;
    moving(b, w);
    assert_int_equal(rb_co_master_stop(&b->m, 1u, b->now), RB_OK);
    assert_int_equal(rb_co_master_fault_reset(&b->m, b->now), RB_ERR_STATE);
    assert_int_equal(b->m.fault, RB_CO_FAULT_APP);
    assert_int_equal(b->m.fault_detail, 1u);
}

/* ---- the built-in drive model's quick stop (0x605A) ---------------------------- */

static void drive_frame(rb_drive_sim_t *d, uint32_t id, uint8_t dlc, const uint8_t *data, uint32_t now)
{
    rb_can_frame_t f, out[4];
    uint8_t n = 0u;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = dlc;
    memcpy(f.data, data, dlc);
    assert_int_equal(rb_drive_sim_rx(d, &f, now, out, 4u, &n), RB_OK);
}

static void drive_sdo(rb_drive_sim_t *d, uint16_t index, uint32_t v, uint32_t now)
{
    uint8_t b[8] = {0x23u, (uint8_t)index, (uint8_t)(index >> 8), 0u,
                    (uint8_t)v, (uint8_t)(v >> 8), (uint8_t)(v >> 16), (uint8_t)(v >> 24)};
    drive_frame(d, 0x601u, 8u, b, now);
}

static void drive_cw(rb_drive_sim_t *d, uint16_t cw, int32_t vel, uint32_t now)
{
    uint32_t v = (uint32_t)vel;
    uint8_t b[6] = {(uint8_t)cw, (uint8_t)(cw >> 8), (uint8_t)v, (uint8_t)(v >> 8), (uint8_t)(v >> 16),
                    (uint8_t)(v >> 24)};
    drive_frame(d, 0x201u, 6u, b, now);
}

static uint32_t drive_ms(rb_drive_sim_t *d, uint32_t now, uint32_t ms)
{
    rb_can_frame_t out[8];
    uint32_t k;
    for (k = 0u; k < ms; k++) {
        uint8_t n = 0u;
        now++;
        assert_int_equal(rb_drive_sim_tick(d, now, out, 8u, &n), RB_OK);
    }
    return now;
}

/* Node 1 booted, 0x6084 = 2000 and 0x6085 = 10000 rpm/s, 0x605A = `option`
 * (0xFFFF: not written), enabled and running at 1000 rpm, then quick stop.
 * Returns the time of the quick stop command. */
static uint32_t drive_quick_stop(rb_drive_sim_t *d, uint32_t option)
{
    static const uint8_t start[2] = {RB_NMT_CMD_START, 1u};
    uint32_t now = 0u;
    assert_int_equal(rb_drive_sim_init(d, &rb_robot, 1u, now), RB_OK);
    now = drive_ms(d, now, 10u);
    assert_int_equal(d->nmt, RB_NMT_PREOP);
    drive_sdo(d, 0x6083u, 100000u, now); /* reach 1000 rpm in 10 ms */
    drive_sdo(d, 0x6084u, 2000u, now);
    drive_sdo(d, 0x6085u, 10000u, now);
    if (option != 0xFFFFu) {
        drive_sdo(d, 0x605Au, option, now);
    }
    drive_frame(d, 0x000u, 2u, start, now);
    drive_cw(d, RB_CW_SHUTDOWN, 0, now);
    drive_cw(d, RB_CW_ENABLE_OP, 1000, now);
    assert_int_equal(d->ds402, RB_DS402_OP_ENABLED);
    now = drive_ms(d, now, 20u);
    assert_int_equal(d->vel_actual, 1000);
    drive_cw(d, RB_CW_QUICK_STOP, 0, now);
    return now;
}

/* Issue 22: CiA 402 6.3.2 (0x605A) in profile velocity mode. 1 and 5 ramp
 * on the profile deceleration (0x6084), 2 and 6 on the quick stop
 * deceleration (0x6085); 1-4 then go to switch on disabled by themselves,
 * 5-8 stay in quick stop active (where enable operation, transition 16,
 * takes them back); 0 switches the power stage off at once. */
static void test_drive_model_quick_stop_option_code(void **state)
{
    rb_drive_sim_t d;
    uint32_t t;
    (void)state;
    /* 2, what robot.xml writes: 1000 rpm at 10000 rpm/s = 100 ms, then switch on disabled */
    t = drive_quick_stop(&d, 2u);
    assert_int_equal(d.ds402, RB_DS402_QUICK_STOP);
    t = drive_ms(&d, t, 50u);
    assert_int_equal(d.vel_actual, 500);
    assert_int_equal(d.statusword, 0x0217u);   /* quick stop active: bit 5 clear */
    drive_cw(&d, RB_CW_ENABLE_OP, 0, t);      /* transition 16 is not allowed for 2 */
    assert_int_equal(d.ds402, RB_DS402_QUICK_STOP);
    t = drive_ms(&d, t, 50u);
    assert_int_equal(d.vel_actual, 0);
    assert_int_equal(d.ds402, RB_DS402_SWITCH_ON_DISABLED);
    assert_int_equal(d.statusword, 0x0240u);
    /* not written: 2, the CiA 402 default */
    t = drive_quick_stop(&d, 0xFFFFu);
    t = drive_ms(&d, t, 100u);
    assert_int_equal(d.ds402, RB_DS402_SWITCH_ON_DISABLED);
    /* 1: the slow-down ramp, 2000 rpm/s: 500 ms */
    t = drive_quick_stop(&d, 1u);
    t = drive_ms(&d, t, 100u);
    assert_int_equal(d.vel_actual, 800);
    assert_int_equal(d.ds402, RB_DS402_QUICK_STOP);
    t = drive_ms(&d, t, 400u);
    assert_int_equal(d.vel_actual, 0);
    assert_int_equal(d.ds402, RB_DS402_SWITCH_ON_DISABLED);
    /* 6: quick stop ramp, then stays in quick stop active; enable resumes */
    t = drive_quick_stop(&d, 6u);
    t = drive_ms(&d, t, 150u);
    assert_int_equal(d.vel_actual, 0);
    assert_int_equal(d.ds402, RB_DS402_QUICK_STOP);
    assert_int_equal(d.statusword, 0x0217u);
    drive_cw(&d, RB_CW_ENABLE_OP, 0, t);
    assert_int_equal(d.ds402, RB_DS402_OP_ENABLED);
    /* 5: slow-down ramp, stays */
    t = drive_quick_stop(&d, 5u);
    t = drive_ms(&d, t, 100u);
    assert_int_equal(d.vel_actual, 800);
    t = drive_ms(&d, t, 500u);
    assert_int_equal(d.ds402, RB_DS402_QUICK_STOP);
    /* 0: disable drive function, at once */
    t = drive_quick_stop(&d, 0u);
    assert_int_equal(d.ds402, RB_DS402_SWITCH_ON_DISABLED);
    t = drive_ms(&d, t, 1u);
    assert_int_equal(d.vel_actual, 0);
}

/* ---- junk on the bus -------------------------------------------------------------------- */

static void test_unexpected_and_malformed_frames_are_counted_and_ignored(void **state)
{
    bench_t *b = fresh();
    int32_t w[3];
    rb_can_frame_t f;
    rb_co_status_t st;
    uint32_t unexp, malf;
    (void)state;
    moving(b, w);
    unexp = b->m.cnt.unexpected;
    malf = b->m.cnt.malformed;
    fault_port_set_time(&b->fp, b->now);
    memset(&f, 0, sizeof f);
    f.id = 0x182u; f.dlc = 3u;                 fault_port_inject(&b->fp, &f); /* TPDO too short */
    f.id = 0x702u; f.dlc = 2u;                 fault_port_inject(&b->fp, &f); /* heartbeat, 2 bytes */
    f.id = 0x082u; f.dlc = 4u;                 fault_port_inject(&b->fp, &f); /* EMCY, 4 bytes */
    f.id = 0x181u; f.dlc = 0u; f.flags = RB_CAN_FLAG_RTR; fault_port_inject(&b->fp, &f); /* RTR */
    f.flags = 0u;
    f.id = 0x123u; f.dlc = 8u;                 fault_port_inject(&b->fp, &f); /* not ours */
    f.id = 0x080u; f.dlc = 0u;                 fault_port_inject(&b->fp, &f); /* someone else's SYNC */
    f.id = 0x582u; f.dlc = 8u; f.data[0] = 0x60u; fault_port_inject(&b->fp, &f); /* SDO not asked */
    f.id = 0x181u; f.dlc = 6u; f.flags = RB_CAN_FLAG_EFF; fault_port_inject(&b->fp, &f); /* 29-bit */
    f.id = 0u; f.dlc = 0u; f.flags = RB_CAN_FLAG_ERR; fault_port_inject(&b->fp, &f); /* error frame */
    bench_run(b, 50u);
    assert_int_equal(rb_co_master_status(&b->m, &st), RB_OK);
    assert_int_equal(st.fault, RB_CO_FAULT_NONE);
    assert_int_equal(st.phase, RB_CO_PHASE_RUN);
    assert_int_equal(st.cnt.malformed - malf, 4u);
    assert_int_equal(st.cnt.unexpected - unexp, 4u);
    assert_int_equal(st.cnt.error_frames, 1u);
}

/* ---- figures -------------------------------------------------------------------------- */

/* Bits of a classic base-frame data frame: 47 + 8 * dlc, plus worst-case
 * stuff bits (34 + 8 * dlc - 1) / 4 over the stuffed part. */
static unsigned frame_bits(unsigned dlc, int worst)
{
    unsigned base = 47u + 8u * dlc;
    return worst ? base + (34u + 8u * dlc - 1u) / 4u : base;
}

static void test_bus_load_figure(void **state)
{
    /* per 10 ms period: SYNC (0), 3 RPDO (6), 3 TPDO (6), master heartbeat
     * every 2nd period, 3 drive heartbeats every 5th period (dlc 1) */
    double nominal, worst;
    (void)state;
    nominal = frame_bits(0u, 0) + 6.0 * frame_bits(6u, 0) + (0.5 + 0.6) * frame_bits(1u, 0);
    worst = frame_bits(0u, 1) + 6.0 * frame_bits(6u, 1) + (0.5 + 0.6) * frame_bits(1u, 1);
    assert_int_equal(frame_bits(6u, 0), 95u);
    assert_int_equal(frame_bits(6u, 1), 115u);
    assert_int_equal(frame_bits(0u, 1), 55u);
    printf("# bus load per 10 ms period: %.0f bits nominal, %.0f bits with worst-case stuffing\n", nominal, worst);
    printf("#   1 Mbit/s: %.1f %% .. %.1f %%;  500 kbit/s: %.1f %% .. %.1f %%\n", nominal / 100.0,
           worst / 100.0, nominal / 50.0, worst / 50.0);
    assert_true(worst / 50.0 < 20.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_boot_of_three_drives_frame_by_frame),
        cmocka_unit_test(test_steady_state_sync_and_three_rpdos_per_period),
        cmocka_unit_test(test_set_velocity_errors),
        cmocka_unit_test(test_lost_heartbeat_stops_all_three),
        cmocka_unit_test(test_emcy_stops_all_three_and_latches),
        cmocka_unit_test(test_drive_fault_without_emcy_seen_in_statusword),
        cmocka_unit_test(test_rebooted_drive_is_reconfigured_but_stays_disabled),
        cmocka_unit_test(test_partial_reboot_after_fault_reset_keeps_sync_and_heartbeat),
        cmocka_unit_test(test_failed_start_up_master_heartbeat_stays_preoperational),
        cmocka_unit_test(test_bus_off_stops_and_recovers_without_motion),
        cmocka_unit_test(test_stale_environment_stops),
        cmocka_unit_test(test_missing_tpdo_stops),
        cmocka_unit_test(test_corrupted_statusword_stops),
        cmocka_unit_test(test_delayed_tpdos_stop),
        cmocka_unit_test(test_busy_mailboxes_delay_then_stop),
        cmocka_unit_test(test_heartbeat_held_back_says_the_state_it_goes_out_in),
        cmocka_unit_test(test_sdo_abort_fails_that_drive_and_stops),
        cmocka_unit_test(test_sdo_never_answered_retries_then_aborts),
        cmocka_unit_test(test_no_bootup_times_out),
        cmocka_unit_test(test_drive_that_ignores_controlwords_times_out),
        cmocka_unit_test(test_fault_reset_brings_motion_back),
        cmocka_unit_test(test_fault_reset_that_cannot_send_stays_stopped),
        cmocka_unit_test(test_fault_reset_refused_when_policy_is_never),
        cmocka_unit_test(test_drive_model_quick_stop_option_code),
        cmocka_unit_test(test_unexpected_and_malformed_frames_are_counted_and_ignored),
        cmocka_unit_test(test_bus_load_figure),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
