/*
 * bxcan.h - register-level driver for the STM32F4 bxCAN (CAN1), behind the
 * portable rb_can_port_t (firmware/include/rb_can_port.h).
 *
 * Reception is interrupt driven: the RX0/RX1 interrupts move frames from
 * the 3-deep hardware FIFOs into a software ring, because one environment
 * snapshot (paper case: target + 50 obstacles = 52 frames) arrives far
 * faster than a control period drains it. The ring has one producer (the
 * ISR) and one consumer (recv from the main loop), so it needs no lock.
 *
 * Acceptance filters: filter bank 0 takes every 11-bit frame (CANopen) into
 * FIFO0; bank 1 takes the 29-bit frames selected by (ext_id, ext_mask)
 * into FIFO1 (the perception link). Other 29-bit frames never reach the CPU.
 *
 * Transmission uses the three mailboxes in request order (TXFP = 1), so
 * frames leave in the order the CANopen master queued them. Bus-off is not
 * left automatically (ABOM = 0): the master decides, through recover().
 */
#ifndef RB_BXCAN_H
#define RB_BXCAN_H

#include <stdint.h>
#include "rb_can_port.h"
#include "rb_status.h"
#include "stm32f4_regs.h"

#ifndef RB_BXCAN_RX_RING
#define RB_BXCAN_RX_RING 64u /* frames, power of two */
#endif
#if (RB_BXCAN_RX_RING & (RB_BXCAN_RX_RING - 1u)) != 0u
#error "RB_BXCAN_RX_RING must be a power of two"
#endif

/* Spin limit of a wait for the controller to acknowledge a mode change. */
#define RB_BXCAN_SPIN_LIMIT 1000000u

typedef struct {
    bxcan_regs_t *regs;
    rb_can_frame_t ring[RB_BXCAN_RX_RING];
    volatile uint32_t head;     /* next slot the ISR writes (ISR only) */
    volatile uint32_t tail;     /* next slot recv reads (main loop only) */
    volatile uint32_t dropped;  /* frames lost: ring full or hardware FIFO overrun */
    uint32_t btr;               /* bit timing, kept for recover() */
} rb_bxcan_t;

/*
 * Bit timing for pclk_hz (APB1) and bitrate: the most time quanta per bit
 * (16 down to 8) that divide exactly, sample point near 87.5 % (CiA 301),
 * SJW = min(phase 2, 4). Writes the BTR value. RB_ERR_ARG if no exact
 * setting exists. Pure: unit-tested on the host.
 */
rb_status_t rb_bxcan_timing(uint32_t pclk_hz, uint32_t bitrate, uint32_t *btr);

/*
 * Reset the controller, program timing and filters, enable the FIFO
 * interrupts and join the bus. The caller enables the clock, the pins and
 * the NVIC lines. RB_ERR_ARG (timing), RB_ERR_TIMEOUT (the controller did
 * not acknowledge init mode: no clock, or TX stuck dominant).
 */
rb_status_t rb_bxcan_init(rb_bxcan_t *can, bxcan_regs_t *regs, uint32_t pclk_hz, uint32_t bitrate,
                          uint32_t ext_id, uint32_t ext_mask);

/* Fill *port with this driver's callbacks (ctx = can). */
rb_status_t rb_bxcan_port(rb_bxcan_t *can, rb_can_port_t *port);

/* Call from the CAN1_RX0 (fifo 0) and CAN1_RX1 (fifo 1) handlers. */
rb_status_t rb_bxcan_isr(rb_bxcan_t *can, uint8_t fifo);

/* The rb_can_port_t callbacks (ctx is the rb_bxcan_t). */
rb_status_t rb_bxcan_send(void *ctx, const rb_can_frame_t *frame);
rb_status_t rb_bxcan_recv(void *ctx, rb_can_frame_t *frame);
rb_status_t rb_bxcan_bus_state(void *ctx, rb_bus_state_t *state);
rb_status_t rb_bxcan_recover(void *ctx);

#endif /* RB_BXCAN_H */
