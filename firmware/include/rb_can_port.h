/*
 * rb_can_port.h - the one interface between the portable CANopen master and
 * a CAN controller: classic CAN frames, non-blocking, through a struct of
 * callbacks plus a context (littlefs-style config struct).
 *
 * Back ends: SocketCAN and candump-log writer/reader (host_sim/), bxCAN
 * (firmware/port/stm32f4/), and a fault-injecting test port (tests/).
 */
#ifndef RB_CAN_PORT_H
#define RB_CAN_PORT_H

#include <stdint.h>
#include "rb_status.h"

#define RB_CAN_FLAG_RTR 0x01u /* remote frame */
#define RB_CAN_FLAG_EFF 0x02u /* 29-bit identifier */
#define RB_CAN_FLAG_ERR 0x04u /* error frame reported by the controller */

typedef struct {
    uint32_t id;      /* 11-bit unless RB_CAN_FLAG_EFF */
    uint8_t dlc;      /* 0..8 */
    uint8_t flags;
    uint8_t data[8];
} rb_can_frame_t;

typedef enum {
    RB_BUS_ACTIVE = 0,
    RB_BUS_WARNING = 1,
    RB_BUS_PASSIVE = 2,
    RB_BUS_OFF = 3
} rb_bus_state_t;

typedef struct {
    void *ctx;
    /* Queue one frame. RB_OK, RB_ERR_BUSY (no free mailbox: retry later),
     * RB_ERR_IO (controller failure or bus off). Never blocks. */
    rb_status_t (*send)(void *ctx, const rb_can_frame_t *frame);
    /* Take one received frame. RB_OK, RB_NO_DATA, RB_ERR_IO. Never blocks. */
    rb_status_t (*recv)(void *ctx, rb_can_frame_t *frame);
    /* Current error state of the controller. */
    rb_status_t (*bus_state)(void *ctx, rb_bus_state_t *state);
    /* Ask the controller to leave bus-off (may be NULL if automatic). */
    rb_status_t (*recover)(void *ctx);
} rb_can_port_t;

#endif /* RB_CAN_PORT_H */
