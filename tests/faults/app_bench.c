/*
 * app_bench.c - see app_bench.h.
 */
#include "app_bench.h"

#include <string.h>

#include "rb_envlink.h"
#include "robutt_kb.h"

#define DRIVE_OUT 16u

static void deliver(ab_t *b, const rb_can_frame_t *out, uint8_t n)
{
    for (uint8_t i = 0; i < n; i++)
        fault_port_inject(&b->fp, &out[i]);
}

/* The target 999 mm ahead, one obstacle 600 mm away at 30 deg (Q4). */
static void make_snapshot(ab_t *b)
{
    rb_snapshot_t *s = &b->snap;
    memset(s, 0, sizeof *s);
    s->count = 2u;
    s->seq = b->env_seq;
    s->obj[0].cls = RB_KB_CLASS_TARGET;
    s->obj[0].distance = 999 * 16;
    s->obj[0].radius = 5 * 16;
    s->obj[1].cls = RB_KB_CLASS_OBSTACLE;
    s->obj[1].distance = b->env_absurd ? 0x00F42400 /* 1000 km in Q4 (fits 24 bits) */ : 600 * 16;
    s->obj[1].heading = 30 * 16;
    s->obj[1].radius = 60 * 16;
}

void ab_init(ab_t *b, const rb_robot_t *robot)
{
    memset(b, 0, sizeof *b);
    b->robot = robot;
    fault_port_init(&b->fp, &b->port);
    for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++) {
        rb_can_frame_t out[DRIVE_OUT];
        uint8_t n = 0;
        (void)rb_drive_sim_init(&b->d[i], robot, robot->wheel[i].node_id, 0u);
        (void)rb_drive_sim_tick(&b->d[i], AB_T0 - 1u, out, DRIVE_OUT, &n);
    }
    (void)rb_app_init(&b->app, &rb_kb, robot, &b->port, 0u, AB_T0);
    b->now = AB_T0;
    b->env_on = 1u;
    b->env_seq = 1u;
    b->zero_ms = -1;
    b->stop_ms = -1;
    b->t_mark = UINT32_MAX;
}

static void perception(ab_t *b)
{
    static rb_can_frame_t frames[RB_ENVLINK_MAX_FRAMES];
    if (!b->env_on || b->now % b->robot->control_period_ms != AB_ENV_PHASE)
        return;
    make_snapshot(b);
    uint16_t n = 0;
    if (rb_envlink_encode(&b->snap, NULL, frames, RB_ENVLINK_MAX_FRAMES, &n) != RB_OK)
        return;
    for (uint16_t i = 0; i < n; i++)
        fault_port_inject(&b->fp, &frames[i]);
    b->env_seq++;
    b->env_sent++;
}

static void flood(ab_t *b)
{
    for (uint32_t i = 0; i < b->flood_per_ms; i++) {
        rb_can_frame_t f = { b->flood_id, 8u, 0u, { 0xA5, 0x5A, (uint8_t)i, 0, 0, 0, 0, 0 } };
        fault_port_inject(&b->fp, &f);
        b->flood_sent++;
    }
}

static void measure(ab_t *b)
{
    if (b->t_mark == UINT32_MAX || b->now < b->t_mark)
        return;
    int zero = 1, stopped = 1;
    for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++) {
        if (b->d[i].target_vel != 0)
            zero = 0;
        if (b->d[i].target_vel != 0 || b->d[i].ds402 == RB_DS402_OP_ENABLED)
            stopped = 0;
    }
    if (zero && b->zero_ms < 0)
        b->zero_ms = (int32_t)(b->now - b->t_mark);
    if (stopped && b->stop_ms < 0)
        b->stop_ms = (int32_t)(b->now - b->t_mark);
}

void ab_step(ab_t *b)
{
    rb_can_frame_t f;
    fault_port_set_time(&b->fp, b->now);
    perception(b);
    flood(b);
    b->last = rb_app_run(&b->app, b->now);
    while (fault_port_take(&b->fp, &f)) {
        for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++) {
            rb_can_frame_t out[DRIVE_OUT];
            uint8_t n = 0;
            (void)rb_drive_sim_rx(&b->d[i], &f, b->now, out, DRIVE_OUT, &n);
            deliver(b, out, n);
        }
    }
    for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++) {
        rb_can_frame_t out[DRIVE_OUT];
        uint8_t n = 0;
        (void)rb_drive_sim_tick(&b->d[i], b->now, out, DRIVE_OUT, &n);
        deliver(b, out, n);
    }
    measure(b);
    b->now++;
}

void ab_run(ab_t *b, uint32_t ms)
{
    for (uint32_t i = 0; i < ms; i++)
        ab_step(b);
}

int ab_all_moving(const ab_t *b)
{
    int moving = 0;
    for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++)
        moving += b->d[i].target_vel != 0;
    return moving >= 2; /* with the target straight ahead the front wheel idles */
}

int ab_run_moving(ab_t *b, uint32_t max_ms)
{
    for (uint32_t i = 0; i < max_ms; i++) {
        if (b->app.master.phase == RB_CO_PHASE_RUN && ab_all_moving(b) && i > 200u)
            return 1;
        ab_step(b);
    }
    return 0;
}

void ab_mark(ab_t *b)
{
    b->t_mark = b->now;
    b->zero_ms = -1;
    b->stop_ms = -1;
}

int ab_syncs_between(const ab_t *b, uint32_t from_ms, uint32_t to_ms)
{
    int n = 0;
    for (uint32_t i = 0; i < b->fp.n_log; i++) {
        const fp_log_t *e = &b->fp.log[i];
        if (e->dir == FP_TX && !e->lost && e->f.id == RB_CO_COB_SYNC && e->f.dlc == 0u && e->t_ms >= from_ms &&
            e->t_ms <= to_ms)
            n++;
    }
    return n;
}
