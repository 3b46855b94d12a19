/*
 * rb_drive_sim.h - a minimal simulated CiA 402 drive (one CANopen node in
 * profile velocity mode), so that the master can be tested and host_sim
 * can answer in log mode without real motor controllers.
 *
 * It answers like a real drive: NMT (start, stop, pre-operational, reset
 * with a boot-up message after boot_delay_ms), SDO expedited download and
 * upload into a small object store, RPDO1 (controlword + target velocity),
 * TPDO1 on every SYNC (statusword + velocity actual), its own heartbeat at
 * 0x1017, a consumer of the master's heartbeat per 0x1016 with the
 * reaction of 0x6007 (1 fault, 2 disable voltage, 3 quick stop) and
 * 0x1029 sub 1 (0 pre-operational, 1 no change, 2 stopped), and EMCY.
 * Velocity actual follows the target at the profile acceleration
 * (0x6083); a quick stop follows the quick stop option code (0x605A, 2
 * until written): 0 power off at once, 1 / 5 the profile deceleration
 * (0x6084), 2 / 6 the quick-stop deceleration (0x6085; 3, 4 / 7, 8 as
 * 2 / 6), then 1-4 switch on disabled, 5-8 stay in quick stop active
 * (enable operation resumes once stopped). Rates in drive units per second.
 *
 * Simplification: the PDO layout (COB-ID bases, byte offsets) is taken
 * from the rb_robot_t it is given, not from the mapping SDOs it receives
 * (those are stored and can be read back, but do not reprogram it).
 *
 * Portable like the firmware (no heap, no float, time passed in). Frames
 * the drive sends are appended to the caller's array `out` (capacity
 * `max`); `*n_out` is increased by the number written. If `out` is full the
 * frames are dropped and counted in `dropped`.
 */
#ifndef RB_DRIVE_SIM_H
#define RB_DRIVE_SIM_H

#include <stdint.h>
#include "rb_can_port.h"
#include "rb_robot.h"
#include "rb_status.h"

#define RB_DRIVE_SIM_OD_LEN 48u /* objects the store holds */

typedef struct {
    uint16_t index;
    uint8_t subindex;
    uint8_t size;
    uint32_t value;
} rb_drive_sim_obj_t;

typedef struct {
    const rb_robot_t *robot;
    uint8_t node_id;
    uint8_t nmt;             /* RB_NMT_* state; 0x00 while booting */
    uint8_t ds402;           /* rb_ds402_t */
    uint8_t booting;         /* 1: boot-up message due at boot_at_ms */
    uint32_t boot_at_ms;
    uint16_t controlword;
    uint16_t statusword;
    int32_t target_vel;
    int32_t vel_actual;
    int32_t vel_rem;         /* sub-unit remainder of the velocity ramp, units * ms */
    uint32_t last_tick_ms;
    uint32_t last_hb_ms;
    uint32_t master_hb_ms;   /* last master heartbeat seen */
    uint8_t master_hb_seen;
    uint8_t hb_error;        /* 1 after a master heartbeat loss (until reset) */
    uint8_t reserved[2];
    uint16_t n_obj;
    uint16_t reserved2;
    rb_drive_sim_obj_t od[RB_DRIVE_SIM_OD_LEN];

    /* ---- behaviour knobs and fault injection (set directly) ---------- */
    uint16_t boot_delay_ms;  /* NMT reset -> boot-up message */
    uint8_t mute;            /* 1: dead node, neither answers nor sends anything */
    uint8_t sdo_mute;        /* 1: ignores SDO requests (the master times out) */
    uint16_t abort_index;    /* a download of this object is aborted (0 = none) */
    uint8_t abort_subindex;
    uint8_t reserved3;
    uint32_t abort_code;     /* abort code sent for abort_index */

    /* ---- counters ------------------------------------------------------ */
    uint32_t rx_frames;
    uint32_t rpdos;
    uint32_t syncs;
    uint32_t dropped;
} rb_drive_sim_t;

/* Power on: node booting, boot-up after boot_delay_ms (default 5) from now_ms. */
rb_status_t rb_drive_sim_init(rb_drive_sim_t *d, const rb_robot_t *robot, uint8_t node_id, uint32_t now_ms);

/* One frame from the bus (every frame, the drive filters). RB_ERR_NULL. */
rb_status_t rb_drive_sim_rx(rb_drive_sim_t *d, const rb_can_frame_t *in, uint32_t now_ms,
                            rb_can_frame_t *out, uint8_t max, uint8_t *n_out);

/* Advance time: boot-up, heartbeat, master heartbeat check, velocity ramp. */
rb_status_t rb_drive_sim_tick(rb_drive_sim_t *d, uint32_t now_ms,
                              rb_can_frame_t *out, uint8_t max, uint8_t *n_out);

/* Internal drive fault: state fault reaction -> fault, EMCY with `code`. */
rb_status_t rb_drive_sim_fault(rb_drive_sim_t *d, uint16_t code, uint32_t now_ms,
                               rb_can_frame_t *out, uint8_t max, uint8_t *n_out);

/* Read an object the master wrote. RB_NO_DATA if never written. */
rb_status_t rb_drive_sim_get(const rb_drive_sim_t *d, uint16_t index, uint8_t subindex, uint32_t *value);

#endif /* RB_DRIVE_SIM_H */
