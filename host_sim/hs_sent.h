/*
 * hs_sent.h - what the bus carries, for the reports.
 *
 * Every report of robutt-sim (step XML, trace, result JSON, exit code) shows
 * what the master actually sent and whether it holds a latched stop, never
 * the command the engine asked for: after ENV_STALE, a PDO timeout or a
 * truncated --can-in log the bus carries quick stop and velocity 0, and so
 * must the reports.
 */
#ifndef HS_SENT_H
#define HS_SENT_H

#include <stdint.h>

#include "hs_motion.h"

typedef struct {
    int32_t wheel[RB_ROBOT_N_WHEELS];        /* target velocity of the last RPDO1, drive units */
    uint16_t controlword[RB_ROBOT_N_WHEELS]; /* of the last RPDO1 */
    uint8_t stopped;                         /* the master holds a latched stop */
    uint32_t stop_ms;                        /* master time it latched (stopped only) */
    char master[96];                         /* "RUN", "STOP (fault 13 node 0 detail 0x6E)" */
    char reason[160];                        /* stopped: "CANopen stop: environment stale (...)" */
} hs_sent_t;

void hs_sent_read(const hs_motion_t *m, hs_sent_t *s);

/* If the master ended in a stop, say so once (`canopen: error: the master
 * stopped the robot at T ms: ...`) and return 1; else 0. */
int hs_sent_report_stop(const hs_sent_t *s);

/* Short name of a latched fault (rb_co_fault_t): "environment stale". */
const char *hs_sent_fault_name(uint8_t fault);

#endif /* HS_SENT_H */
