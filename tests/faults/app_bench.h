/*
 * app_bench.h - the whole onboard controller on a simulated bus, for the
 * fault-injection scenarios: rb_app (perception link -> engine ->
 * kinematics -> CANopen master, firmware/app/rb_app.c), the
 * fault-injecting port (tests/canopen/fault_port.c, reused unchanged),
 * three rb_drive_sim CiA 402 drives and a perception node that sends one
 * snapshot per period with rb_envlink_encode. Stepped 1 ms at a time.
 *
 * The stop is measured on the drives' side, end to end: a drive is
 * "zero" once its target velocity is 0, and "stopped" once it is also out
 * of operation enabled (quick stop active, switched off or disabled).
 */
#ifndef APP_BENCH_H
#define APP_BENCH_H

#include <stdint.h>
#include "fault_port.h"
#include "rb_app.h"
#include "rb_drive_sim.h"

#define AB_T0 1000u          /* drives powered on at 0, waiting in pre-operational */
#define AB_ENV_PHASE 5u      /* the perception node sends at 5 ms into each period */

typedef struct {
    const rb_robot_t *robot;
    fault_port_t fp;
    rb_can_port_t port;
    rb_app_t app;
    rb_drive_sim_t d[RB_ROBOT_N_WHEELS];
    uint32_t now;
    /* the perception node */
    uint8_t env_on;          /* 1: a snapshot every period */
    uint8_t env_absurd;      /* 1: the obstacle's distance is 1000 km (rejected by the engine) */
    uint8_t reserved[2];
    uint32_t env_seq;
    uint32_t env_sent;
    rb_snapshot_t snap;
    /* flood of unrelated traffic: frames per ms (0 = off) and their id */
    uint32_t flood_per_ms;
    uint32_t flood_id;
    uint32_t flood_sent;
    /* the stop, measured on the drives */
    uint32_t t_mark;         /* when the fault was injected */
    int32_t zero_ms;         /* ms from t_mark until all drives have target 0; -1 not yet */
    int32_t stop_ms;         /* ... and are out of operation enabled; -1 not yet */
    rb_status_t last;
} ab_t;

void ab_init(ab_t *b, const rb_robot_t *robot);
void ab_step(ab_t *b);
void ab_run(ab_t *b, uint32_t ms);
/* Run until the master is in RUN and the wheels turn (ramped up). 1 on success. */
int ab_run_moving(ab_t *b, uint32_t max_ms);
/* Start measuring the stop from now. */
void ab_mark(ab_t *b);
/* Periods (SYNCs the master sent) between t_mark and t_mark + ms. */
int ab_syncs_between(const ab_t *b, uint32_t from_ms, uint32_t to_ms);
/* 1 if every drive turns (non-zero target velocity). */
int ab_all_moving(const ab_t *b);

#endif /* APP_BENCH_H */
