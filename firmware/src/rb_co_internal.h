/*
 * rb_co_internal.h - shared between the files of the CANopen master
 * (rb_co_master.c, rb_co_sdo.c, rb_co_frames.c) and with the SDO server
 * (rb_co_sdo_server.c). Not a public API.
 */
#ifndef RB_CO_INTERNAL_H
#define RB_CO_INTERNAL_H

#include <stdint.h>
#include "rb_co_master.h"

/* a - b on a wrapping ms clock (>= 0: a is at or after b). */
int32_t rb_co_elapsed(uint32_t a, uint32_t b);

/* Latch the first fault, go to STOP, zero the setpoints. */
void rb_co_latch(rb_co_master_t *m, rb_co_fault_t code, uint8_t node_id, uint32_t detail, uint32_t now_ms);

void rb_co_node_enter(rb_co_node_t *n, rb_co_node_state_t st, uint32_t now_ms);

/* Queue a frame (dropped while bus-off; overflow latches RB_CO_FAULT_TX). */
void rb_co_send(rb_co_master_t *m, const rb_can_frame_t *f, uint32_t now_ms);

/* NMT command to one node (0 = all). */
void rb_co_nmt(rb_co_master_t *m, uint8_t cmd, uint8_t node_id, uint32_t now_ms);

/* Boot-up message (0x700 + id, data 0x00) from a drive. */
void rb_co_on_bootup(rb_co_master_t *m, rb_co_node_t *n, uint32_t now_ms);

/* SDO server -> client frame (0x580 + id). */
void rb_co_on_sdo(rb_co_master_t *m, rb_co_node_t *n, const rb_can_frame_t *f, uint32_t now_ms);

/* NMT resets, boot timeouts, SDO requests, timeouts and retries. */
void rb_co_boot_service(rb_co_master_t *m, uint32_t now_ms);

/* RPDO1 of one drive from the robot's mapping. */
void rb_co_rpdo_frame(const rb_robot_t *r, uint8_t node_id, uint16_t cw, int32_t vel, rb_can_frame_t *f);

/* SDO command bytes both sides use (CiA 301). */
#define RB_CO_SDO_SCS_DOWNLOAD_OK 0x60u /* server: initiate download response */
#define RB_CO_SDO_ABORT 0x80u           /* abort transfer, either side */

/* An 8-byte SDO frame on cob: cmd, index, subindex, then value (LE) in 4..7. */
void rb_co_sdo_frame(uint32_t cob, uint8_t cmd, uint16_t index, uint8_t sub, uint32_t value,
                     rb_can_frame_t *f);

/* Little-endian access (CANopen byte order), independent of the CPU's. */
uint16_t rb_co_get_u16(const uint8_t *p, uint32_t off);
uint32_t rb_co_get_u32(const uint8_t *p, uint32_t off);
void rb_co_put_u16(uint8_t *p, uint32_t off, uint16_t v);
void rb_co_put_u32(uint8_t *p, uint32_t off, uint32_t v);

#endif /* RB_CO_INTERNAL_H */
