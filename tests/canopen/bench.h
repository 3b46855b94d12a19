/*
 * bench.h - the master, the fault-injecting port and three simulated
 * CiA 402 drives on one simulated bus, stepped one millisecond at a time.
 */
#ifndef BENCH_H
#define BENCH_H

#include <stdint.h>
#include "fault_port.h"
#include "rb_co_master.h"
#include "rb_drive_sim.h"

#define BENCH_T0 1000u /* the drives were powered on at 0 and sit in pre-operational */

typedef struct {
    const rb_robot_t *robot;
    fault_port_t fp;
    rb_can_port_t port;
    rb_co_master_t m;
    rb_drive_sim_t d[RB_ROBOT_N_WHEELS];
    uint32_t now;
    uint8_t feed_env;        /* 1: call rb_co_master_env_fresh every period */
    uint8_t master_dead;     /* 1: the master is not called any more */
    uint8_t reserved[2];
    rb_status_t last;        /* last rb_co_master_process result */
} bench_t;

void bench_init(bench_t *b, const rb_robot_t *robot);
void bench_step(bench_t *b);               /* one millisecond */
void bench_run(bench_t *b, uint32_t ms);
/* Run until the master reaches `phase`; returns 1 if it did within max_ms. */
int bench_run_until_phase(bench_t *b, rb_co_phase_t phase, uint32_t max_ms);
/* Index in the bus log of the first entry at or after `from` that is
 * `dir` with this id and, if cw >= 0, this controlword (RPDO). -1 if none. */
long bench_find(const bench_t *b, uint32_t from, fp_dir_t dir, uint32_t id, long cw);
/* 1 if no RPDO ever carried a non-zero velocity to a drive whose last
 * statusword seen on the bus was not operation enabled. */
int bench_never_moves_disabled(const bench_t *b);

#endif /* BENCH_H */
