/*
 * bench.c - see bench.h.
 */
#include "bench.h"

#include <string.h>

#define DRIVE_OUT 16u

static void deliver(bench_t *b, const rb_can_frame_t *out, uint8_t n)
{
    uint8_t i;
    for (i = 0u; i < n; i++) {
        fault_port_inject(&b->fp, &out[i]);
    }
}

void bench_init(bench_t *b, const rb_robot_t *robot)
{
    unsigned i;
    memset(b, 0, sizeof *b);
    b->robot = robot;
    fault_port_init(&b->fp, &b->port);
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        rb_can_frame_t out[DRIVE_OUT];
        uint8_t n = 0u;
        (void)rb_drive_sim_init(&b->d[i], robot, robot->wheel[i].node_id, 0u);
        (void)rb_drive_sim_tick(&b->d[i], BENCH_T0 - 1u, out, DRIVE_OUT, &n); /* their boot-up, before us */
    }
    (void)rb_co_master_init(&b->m, robot, &b->port);
    b->now = BENCH_T0;
    b->feed_env = 1u;
}

void bench_step(bench_t *b)
{
    rb_can_frame_t f;
    unsigned i;
    fault_port_set_time(&b->fp, b->now);
    if (!b->master_dead) {
        if (b->feed_env && b->now % b->robot->control_period_ms == 0u) {
            (void)rb_co_master_env_fresh(&b->m, b->now);
        }
        b->last = rb_co_master_process(&b->m, b->now);
    }
    /* what the master sent reaches every drive, in order */
    while (fault_port_take(&b->fp, &f)) {
        for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
            rb_can_frame_t out[DRIVE_OUT];
            uint8_t n = 0u;
            (void)rb_drive_sim_rx(&b->d[i], &f, b->now, out, DRIVE_OUT, &n);
            deliver(b, out, n);
        }
    }
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        rb_can_frame_t out[DRIVE_OUT];
        uint8_t n = 0u;
        (void)rb_drive_sim_tick(&b->d[i], b->now, out, DRIVE_OUT, &n);
        deliver(b, out, n);
    }
    b->now++;
}

void bench_run(bench_t *b, uint32_t ms)
{
    uint32_t i;
    for (i = 0u; i < ms; i++) {
        bench_step(b);
    }
}

int bench_run_until_phase(bench_t *b, rb_co_phase_t phase, uint32_t max_ms)
{
    uint32_t i;
    for (i = 0u; i < max_ms; i++) {
        if (b->m.phase == (uint8_t)phase) {
            return 1;
        }
        bench_step(b);
    }
    return b->m.phase == (uint8_t)phase;
}

long bench_find(const bench_t *b, uint32_t from, fp_dir_t dir, uint32_t id, long cw)
{
    uint32_t i;
    for (i = from; i < b->fp.n_log; i++) {
        const fp_log_t *e = &b->fp.log[i];
        if (e->dir != (uint8_t)dir || e->f.id != id || e->lost) {
            continue;
        }
        if (cw >= 0 && (long)(e->f.data[b->robot->rpdo_cw_off] |
                              (e->f.data[b->robot->rpdo_cw_off + 1u] << 8)) != cw) {
            continue;
        }
        return (long)i;
    }
    return -1;
}

int bench_never_moves_disabled(const bench_t *b)
{
    const rb_robot_t *r = b->robot;
    uint16_t sw[RB_ROBOT_N_WHEELS] = {0u, 0u, 0u};
    uint32_t i;
    unsigned k;
    for (i = 0u; i < b->fp.n_log; i++) {
        const fp_log_t *e = &b->fp.log[i];
        for (k = 0u; k < RB_ROBOT_N_WHEELS; k++) {
            uint8_t id = r->wheel[k].node_id;
            if (e->dir == (uint8_t)FP_RX && !e->lost && e->f.id == (uint32_t)r->tpdo.cob_base + id &&
                e->f.dlc == r->tpdo.dlc) {
                sw[k] = (uint16_t)(e->f.data[r->tpdo_sw_off] | (e->f.data[r->tpdo_sw_off + 1u] << 8));
            }
            if (e->dir == (uint8_t)FP_TX && e->f.id == (uint32_t)r->rpdo.cob_base + id) {
                const uint8_t *p = &e->f.data[r->rpdo_vel_off];
                uint32_t v = (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) |
                             ((uint32_t)p[3] << 24);
                if (v != 0u && rb_co_ds402_state(sw[k]) != RB_DS402_OP_ENABLED) {
                    return 0;
                }
            }
        }
    }
    return 1;
}
