/*
 * hs_motion.h - the firmware's motion chain on the host, unchanged:
 *
 *   crisp (speed, phy, jog) -> rb_kin_body -> rb_kin_limit -> rb_envelope
 *   -> rb_ramp_step -> rb_envelope -> rb_kin_wheels -> rb_co_master_set_velocity -> rb_co_master_process
 *   -> rb_can_port_t: [candump log writer] -> simulated bus with three
 *      rb_drive_sim CiA 402 drives (log mode) | SocketCAN | a replayed log
 *
 * Time is a simulated millisecond clock. The control-period work (ramp,
 * wheels, master) runs at every period boundary of robot->control_period_ms;
 * between boundaries the wheel velocities the master last sent are constant,
 * so the caller integrates the world in chunks (hs_motion_chunk_ms).
 */
#ifndef HS_MOTION_H
#define HS_MOTION_H

#include <stdint.h>
#include <stdio.h>

#include "hs_canlog.h"
#include "hs_download.h"
#include "hs_envgate.h"
#include "hs_socketcan.h"
#include "hs_world.h"
#include "rb_co_master.h"
#include "rb_drive_sim.h"
#include "rb_envelope.h"
#include "rb_kin.h"

#define HS_BUS_QUEUE 256u

typedef enum {
    HS_BUS_SIM = 0,     /* built-in drive models answer */
    HS_BUS_SOCKETCAN,   /* a real interface */
    HS_BUS_REPLAY       /* recorded drive frames (--can-in) */
} hs_bus_kind_t;

typedef struct {
    hs_bus_kind_t kind;
    const char *iface;      /* HS_BUS_SOCKETCAN */
    const char *can_in;     /* HS_BUS_REPLAY: candump log */
    FILE *can_log;          /* NULL: no log */
    uint8_t log_rx;         /* also log received frames */
    uint32_t fault_reset_at_ms; /* 0: never; else one explicit fault reset at this master time */
    uint8_t envelope;       /* HS_ENVELOPE_*: robot.xml's setting or --envelope */
    hs_download_t *download; /* --flash: the controller's SDO server taps the bus; NULL: none */
} hs_motion_cfg_t;

#define HS_ENVELOPE_ROBOT 0u /* as robot.xml says */
#define HS_ENVELOPE_ON 1u
#define HS_ENVELOPE_OFF 2u

typedef struct {
    const rb_robot_t *robot;
    hs_motion_cfg_t cfg;
    uint64_t now_us;         /* the simulated clock (CAN log time stamps) */
    uint32_t now_ms;
    /* the bus */
    rb_drive_sim_t drive[RB_ROBOT_N_WHEELS];
    rb_can_frame_t q[HS_BUS_QUEUE];
    uint16_t q_head, q_len;
    uint32_t q_dropped;
    rb_can_port_t sim_port;
    hs_socketcan_t sc;
    hs_canlog_reader_t replay;
    rb_can_port_t inner_port;
    hs_canlog_writer_t logw;
    rb_can_port_t port;      /* what the master uses */
    /* the chain */
    rb_co_master_t master;
    rb_ramp_t ramp;
    rb_envelope_t env;       /* the safety envelope, as on the board (rb_app) */
    rb_twist_t target;       /* limited target twist of the current step */
    rb_twist_t twist;        /* ramped twist at the last period */
    int32_t wheel_cmd[RB_ROBOT_N_WHEELS];
    uint8_t env_fresh;       /* current step came from a valid snapshot */
    hs_envgate_t gate;       /* arrival of the newest snapshot, as the board sees it */
    uint8_t scaled;          /* last rb_kin_limit scaled the command */
    rb_status_t last_kin;
    uint32_t startup_ms;
    uint32_t periods;
    uint32_t reanchored; /* times the SocketCAN pacing fell a period behind and re-anchored */
    uint8_t fault_reset_done;
    rb_status_t fault_reset_status; /* what the --fault-reset-at request returned */
} hs_motion_t;

/* Bind everything; nothing sent yet. RB_ERR_IO if the SocketCAN interface
 * or the replay log cannot be opened (message printed). */
rb_status_t hs_motion_init(hs_motion_t *m, const rb_robot_t *robot, const hs_motion_cfg_t *cfg);
void hs_motion_close(hs_motion_t *m);

/* Run the CANopen start-up until the master is in RUN (1 ms steps, at most
 * limit_ms). RB_OK, RB_ERR_TIMEOUT, RB_ERR_FAULT (message printed). */
rb_status_t hs_motion_startup(hs_motion_t *m, uint32_t limit_ms);

/* New crisp command (Q4 speed, phy, jog) for the next step, and the
 * snapshot it came from (the envelope's obstacles; NULL: none). valid = 0:
 * the step is a safe stop (the command must then be the KB defaults). */
rb_status_t hs_motion_command(hs_motion_t *m, int32_t speed, int32_t phy, int32_t jog, int valid,
                              const rb_snapshot_t *snap);

/* The snapshot behind the current command arrives now (m->now_ms): from
 * here on it is fresh for robot->env_timeout_ms, as on the board (rb_app).
 * Call it for valid snapshots only, before or after hs_motion_command. */
rb_status_t hs_motion_snapshot(hs_motion_t *m, const rb_snapshot_t *snap);

/* Milliseconds until the next period boundary, at most max_ms (>= 1). */
uint32_t hs_motion_chunk_ms(const hs_motion_t *m, uint32_t max_ms);

/* Advance the clock by ms (<= hs_motion_chunk_ms); at a period boundary do
 * the period's work. */
rb_status_t hs_motion_advance(hs_motion_t *m, uint32_t ms);

/* The body motion the wheels make now (forward kinematics of the velocities
 * the master sent). */
rb_status_t hs_motion_body(const hs_motion_t *m, hs_body_t *body, int32_t wheel[RB_ROBOT_N_WHEELS]);

/* Printable master state: "RUN", "STOP (fault 5 node 2 detail 120)". */
void hs_motion_describe(const hs_motion_t *m, char *buf, size_t size);

#endif /* HS_MOTION_H */
