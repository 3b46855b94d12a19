/*
 * rb_co_master.h - CANopen (CiA 301) master for the three CiA 402 drives of
 * a three-omniwheel base, in profile velocity mode. Portable: no OS, no
 * heap, no float; time is passed in (now_ms), never read; the CAN
 * controller is reached only through rb_can_port_t. Frames: docs/can-protocol.md.
 *
 * Life of the master (phases, rb_co_phase_t):
 *   BOOT    own boot-up 0x700+id, NMT reset of each drive, wait for its
 *           boot-up, then the robot description's start-up SDO list
 *           (expedited downloads, timeout + retries, abort = fault), then
 *           NMT start of that drive
 *   ENABLE  every period: RPDO1 (controlword by CiA 402 state, velocity 0)
 *           to each drive and SYNC, until all three report operation enabled
 *   RUN     every period: RPDO1 (0x000F, the set velocity) and SYNC
 *   STOP    a fault is latched: period 1 velocity 0 (the drive ramps with
 *           its profile deceleration), period 2 and later quick stop
 *           (controlword 0x0002, velocity 0). Nothing re-enables by itself.
 * Heartbeat production (0x700 + master id) runs in every phase and carries
 * the master's own NMT state: pre-operational (7F) from its boot-up until
 * every drive is started for the first time, operational (05) from then on
 * (no NMT command reaches the master, so nothing takes it back). Only an
 * operational master produces SYNC and RPDOs (CiA 301: no PDOs in
 * pre-operational): a start-up that fails sends none (no drive was ever
 * enabled), and a partial re-boot after a fault reset (BOOT while some
 * drives are started) keeps the SYNC cycle, with RPDO1 quick stop and
 * velocity 0 to each started drive, none to those still booting.
 *
 * Supervision, each a latched fault (first one wins, rb_co_fault_t): drive
 * heartbeat lost, drive NMT state not operational, EMCY with an error code,
 * a drive that leaves operation enabled (or reports fault), a boot-up from a
 * drive already configured (it is configured again from the start, but stays
 * disabled), TPDO1 missing, bus-off, transmit queue overflow, boot / SDO /
 * enable timeouts, SDO abort, and a stale environment.
 *
 * Environment freshness (the brief's "environment fresh" input): the app
 * calls rb_co_master_env_fresh(m, now_ms) each time a fresh, valid
 * environment snapshot was used for the current setpoint. In RUN, no call
 * for more than robot->env_timeout_ms latches RB_CO_FAULT_ENV_STALE. The
 * app can also stop the robot itself with rb_co_master_stop() (for example
 * when rb_engine_step fails), which latches RB_CO_FAULT_APP.
 *
 * Call rb_co_master_process() at least once per control period (period
 * work is done when now_ms reaches the next period boundary); calling it
 * more often (e.g. every ms) services receive and SDOs sooner.
 */
#ifndef RB_CO_MASTER_H
#define RB_CO_MASTER_H

#include <stdint.h>
#include "rb_can_port.h"
#include "rb_robot.h"
#include "rb_status.h"

#define RB_CO_RX_PER_CALL 32u   /* frames taken from the port per process call (bound) */
#define RB_CO_TXQ_LEN 16u       /* frames queued while the port is busy */

/* CANopen function codes (11-bit COB-ID = function code + node id). */
#define RB_CO_COB_NMT 0x000u
#define RB_CO_COB_SYNC 0x080u
#define RB_CO_COB_EMCY 0x080u   /* + node id */
#define RB_CO_COB_SDO_TX 0x580u /* server -> client (drive answers) */
#define RB_CO_COB_SDO_RX 0x600u /* client -> server (master requests) */
#define RB_CO_COB_HB 0x700u

/* NMT commands and states. */
#define RB_NMT_CMD_START 0x01u
#define RB_NMT_CMD_STOP 0x02u
#define RB_NMT_CMD_PREOP 0x80u
#define RB_NMT_CMD_RESET_NODE 0x81u
#define RB_NMT_CMD_RESET_COMM 0x82u
#define RB_NMT_BOOTUP 0x00u
#define RB_NMT_STOPPED 0x04u
#define RB_NMT_OPERATIONAL 0x05u
#define RB_NMT_PREOP 0x7Fu

/* CiA 402 controlword commands. */
#define RB_CW_DISABLE_VOLTAGE 0x0000u
#define RB_CW_QUICK_STOP 0x0002u
#define RB_CW_SHUTDOWN 0x0006u
#define RB_CW_SWITCH_ON 0x0007u
#define RB_CW_ENABLE_OP 0x000Fu
#define RB_CW_FAULT_RESET 0x0080u

/* SDO abort code the master sends when a drive does not answer in time. */
#define RB_SDO_ABORT_TIMEOUT 0x05040000u

typedef enum {
    RB_CO_PHASE_BOOT = 0,
    RB_CO_PHASE_ENABLE = 1,
    RB_CO_PHASE_RUN = 2,
    RB_CO_PHASE_STOP = 3
} rb_co_phase_t;

typedef enum {
    RB_CO_FAULT_NONE = 0,
    RB_CO_FAULT_BOOT_TIMEOUT = 1,  /* no boot-up after NMT reset; detail 0 */
    RB_CO_FAULT_SDO_ABORT = 2,     /* detail: the abort code */
    RB_CO_FAULT_SDO_TIMEOUT = 3,   /* detail: index << 8 | subindex */
    RB_CO_FAULT_ENABLE_TIMEOUT = 4,/* detail: statusword of the late drive */
    RB_CO_FAULT_HEARTBEAT = 5,     /* drive heartbeat lost; detail: ms since last */
    RB_CO_FAULT_NMT_STATE = 6,     /* heartbeat says not operational; detail: NMT state */
    RB_CO_FAULT_EMCY = 7,          /* detail: error code | error register << 16 */
    RB_CO_FAULT_DRIVE = 8,         /* left operation enabled / CiA 402 fault; detail: statusword */
    RB_CO_FAULT_REBOOT = 9,        /* boot-up from a configured drive */
    RB_CO_FAULT_PDO_TIMEOUT = 10,  /* no TPDO1; detail: ms since last */
    RB_CO_FAULT_BUS_OFF = 11,
    RB_CO_FAULT_TX = 12,           /* transmit queue overflow or port I/O error */
    RB_CO_FAULT_ENV_STALE = 13,    /* detail: ms since the last fresh snapshot */
    RB_CO_FAULT_APP = 14           /* rb_co_master_stop(); detail: the app's reason */
} rb_co_fault_t;

/* Per drive: where its start-up stands. */
typedef enum {
    RB_CO_NODE_RESET = 0,     /* NMT reset to be sent */
    RB_CO_NODE_WAIT_BOOT = 1, /* waiting for its boot-up message */
    RB_CO_NODE_CONFIG = 2,    /* start-up SDOs in progress */
    RB_CO_NODE_STARTED = 3,   /* configured, NMT start sent */
    RB_CO_NODE_FAILED = 4     /* boot or SDO failure: waits for a fault reset */
} rb_co_node_state_t;

/* CiA 402 state decoded from the statusword. */
typedef enum {
    RB_DS402_UNKNOWN = 0,
    RB_DS402_NOT_READY = 1,
    RB_DS402_SWITCH_ON_DISABLED = 2,
    RB_DS402_READY = 3,
    RB_DS402_SWITCHED_ON = 4,
    RB_DS402_OP_ENABLED = 5,
    RB_DS402_QUICK_STOP = 6,
    RB_DS402_FAULT_REACTION = 7,
    RB_DS402_FAULT = 8
} rb_ds402_t;

typedef struct {
    uint8_t node_id;
    uint8_t state;          /* rb_co_node_state_t */
    uint8_t nmt;            /* last heartbeat state byte, 0xFF before any */
    uint8_t ds402;          /* rb_ds402_t of the last statusword */
    uint16_t statusword;
    uint16_t controlword;   /* last one sent */
    int32_t vel_actual;     /* last velocity actual (drive units), 0 if not mapped */
    int32_t vel_sent;       /* last target velocity sent */
    uint32_t t_state_ms;    /* when `state` was entered */
    uint32_t last_hb_ms;
    uint32_t last_tpdo_ms;
    uint16_t sdo_step;      /* next entry of robot->sdo */
    uint8_t sdo_pending;    /* 1: request sent, answer awaited */
    uint8_t sdo_tries;
    uint32_t sdo_sent_ms;
    uint32_t sdo_abort;     /* last abort code received, 0 if none */
} rb_co_node_t;

typedef struct {
    uint32_t rx_frames;
    uint32_t tx_frames;     /* accepted by the port */
    uint32_t unexpected;    /* COB-ID not ours, SDO answer not awaited, ... (ignored) */
    uint32_t malformed;     /* our COB-ID with wrong DLC, RTR or bad content (ignored) */
    uint32_t error_frames;  /* RB_CAN_FLAG_ERR frames from the controller */
    uint32_t tx_busy;       /* port said RB_ERR_BUSY; frame kept in the queue */
    uint32_t tx_dropped;    /* queue overflow */
    uint32_t bus_off;       /* bus-off events */
    uint32_t recoveries;    /* returns from bus-off */
    uint32_t sdo_retries;
    uint32_t overruns;      /* process called more than a period late */
    uint32_t periods;
} rb_co_counters_t;

typedef struct {
    uint8_t phase;          /* rb_co_phase_t */
    uint8_t fault;          /* rb_co_fault_t, latched */
    uint8_t fault_node;     /* node id concerned, 0 for none / the bus */
    uint8_t bus_off;        /* 1 while the port reports bus-off */
    uint32_t fault_detail;
    uint32_t fault_ms;      /* now_ms when the fault latched */
    uint8_t stop_step;      /* 0 fault just latched, 1 velocity 0 sent, 2 quick stop sent */
    uint8_t nmt;            /* the master's own NMT state, as its heartbeat says */
    uint8_t reserved[2];
    rb_co_counters_t cnt;
    rb_co_node_t node[RB_ROBOT_N_WHEELS];
} rb_co_status_t;

typedef struct {
    const rb_robot_t *robot;
    const rb_can_port_t *port;
    uint8_t phase;
    uint8_t begun;           /* first process call done */
    uint8_t bus_off;
    uint8_t stop_step;
    uint8_t fault;
    uint8_t fault_node;
    uint8_t env_seen;
    uint8_t resetting;       /* ENABLE after an explicit fault reset: CiA 402 faults may be cleared */
    uint32_t fault_detail;
    uint32_t fault_ms;
    uint32_t next_period_ms;
    uint32_t next_hb_ms;
    uint32_t phase_ms;
    uint32_t last_env_ms;
    int32_t setpoint[RB_ROBOT_N_WHEELS];
    rb_co_node_t node[RB_ROBOT_N_WHEELS];
    rb_can_frame_t txq[RB_CO_TXQ_LEN];
    uint8_t txq_head;
    uint8_t txq_len;
    uint8_t nmt;             /* own NMT state: RB_NMT_PREOP, then RB_NMT_OPERATIONAL */
    uint8_t reserved2;
    rb_co_counters_t cnt;
} rb_co_master_t;

/*
 * Bind to a robot description and a port, all state cleared (phase BOOT,
 * nothing sent yet). RB_ERR_NULL; RB_ERR_KB if the robot table fails its
 * self-check (format version, node ids, PDO layout, periods).
 */
rb_status_t rb_co_master_init(rb_co_master_t *m, const rb_robot_t *robot, const rb_can_port_t *port);

/*
 * Receive, supervise, service SDOs, and at each period boundary send the
 * RPDOs and SYNC; heartbeat when due; flush the transmit queue.
 * RB_OK, or RB_ERR_FAULT while a fault is latched (the stop is still being
 * carried out by this call). RB_ERR_NULL.
 */
rb_status_t rb_co_master_process(rb_co_master_t *m, uint32_t now_ms);

/*
 * Wheel velocities (drive units, rb_kin.h) for the next RPDOs. Stored only
 * in RUN with no fault: RB_ERR_STATE before RUN and RB_ERR_FAULT after a
 * fault (zero is stored then), RB_ERR_ARG if |v| > max_wheel_vel (zero
 * stored). A drive that is not in operation enabled always gets 0.
 */
rb_status_t rb_co_master_set_velocity(rb_co_master_t *m, const int32_t wheel_vel[RB_ROBOT_N_WHEELS]);

/* A fresh environment snapshot was taken at now_ms. RB_ERR_NULL. */
rb_status_t rb_co_master_env_fresh(rb_co_master_t *m, uint32_t now_ms);

/* Stop the robot on the app's behalf: latches RB_CO_FAULT_APP (detail = reason). */
rb_status_t rb_co_master_stop(rb_co_master_t *m, uint32_t reason, uint32_t now_ms);

/*
 * Explicit fault reset (robot->fault_reset must be MANUAL, else
 * RB_ERR_STATE; RB_ERR_STATE too if no fault is latched or the bus is off).
 * Clears the latched fault; drives that failed to boot are reset again,
 * every configured drive gets NMT start and a CiA 402 fault reset
 * (controlword 0x0080) if it is in fault, then the normal ENABLE phase.
 * While a failed drive boots again (phase BOOT), an operational master
 * keeps its SYNC cycle and holds the started drives in quick stop.
 * RB_ERR_FAULT if sending those commands latched a new fault: the master
 * then stays stopped, with that fault.
 */
rb_status_t rb_co_master_fault_reset(rb_co_master_t *m, uint32_t now_ms);

/* Snapshot of phase, latched fault, counters and per-drive state. */
rb_status_t rb_co_master_status(const rb_co_master_t *m, rb_co_status_t *out);

/* CiA 402 state from a statusword (exposed for tests and the simulator). */
rb_ds402_t rb_co_ds402_state(uint16_t statusword);

#endif /* RB_CO_MASTER_H */
