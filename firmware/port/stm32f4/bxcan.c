/*
 * bxcan.c - STM32F4 bxCAN driver (see bxcan.h). RM0090 section 32.
 */
#include "bxcan.h"

#include <stddef.h>

/* The register block must match the reference manual's offsets exactly. */
_Static_assert(offsetof(bxcan_regs_t, BTR) == 0x01Cu, "bxCAN BTR offset");
_Static_assert(offsetof(bxcan_regs_t, tx) == 0x180u, "bxCAN TX mailbox offset");
_Static_assert(offsetof(bxcan_regs_t, rx) == 0x1B0u, "bxCAN RX FIFO offset");
_Static_assert(offsetof(bxcan_regs_t, FMR) == 0x200u, "bxCAN FMR offset");
_Static_assert(offsetof(bxcan_regs_t, FS1R) == 0x20Cu, "bxCAN FS1R offset");
_Static_assert(offsetof(bxcan_regs_t, FFA1R) == 0x214u, "bxCAN FFA1R offset");
_Static_assert(offsetof(bxcan_regs_t, FA1R) == 0x21Cu, "bxCAN FA1R offset");
_Static_assert(offsetof(bxcan_regs_t, filter) == 0x240u, "bxCAN filter bank offset");

#define RING_MASK (RB_BXCAN_RX_RING - 1u)

rb_status_t rb_bxcan_timing(uint32_t pclk_hz, uint32_t bitrate, uint32_t *btr)
{
    if (btr == NULL) {
        return RB_ERR_NULL;
    }
    if (bitrate == 0u || pclk_hz == 0u || bitrate > 1000000u) {
        return RB_ERR_ARG;
    }
    for (uint32_t tq = 16u; tq >= 8u; tq--) {
        uint32_t per_bit = bitrate * tq; /* <= 16 MHz, no overflow */
        if (pclk_hz % per_bit != 0u) {
            continue;
        }
        uint32_t presc = pclk_hz / per_bit;
        if (presc < 1u || presc > 1024u) {
            continue;
        }
        uint32_t sample = (tq * 7u + 4u) / 8u; /* tq before the sample point, incl. sync */
        uint32_t seg2 = tq - sample;
        uint32_t seg1 = sample - 1u;
        uint32_t sjw = seg2 < 4u ? seg2 : 4u;
        *btr = ((sjw - 1u) << 24) | ((seg2 - 1u) << 20) | ((seg1 - 1u) << 16) | (presc - 1u);
        return RB_OK;
    }
    return RB_ERR_ARG;
}

static rb_status_t wait_msr(const bxcan_regs_t *r, uint32_t mask, uint32_t want)
{
    for (uint32_t i = 0; i < RB_BXCAN_SPIN_LIMIT; i++) {
        if ((r->MSR & mask) == want) {
            return RB_OK;
        }
    }
    return RB_ERR_TIMEOUT;
}

/* Leave sleep, enter init mode, set timing, join the bus again. */
static rb_status_t restart_controller(bxcan_regs_t *r, uint32_t btr)
{
    r->MCR = (r->MCR & ~CAN_MCR_SLEEP) | CAN_MCR_INRQ;
    if (wait_msr(r, CAN_MSR_INAK | CAN_MSR_SLAK, CAN_MSR_INAK) != RB_OK) {
        return RB_ERR_TIMEOUT;
    }
    /* TXFP: chronological TX order; ABOM = 0: bus-off waits for recover();
     * DBF: freeze while the debugger halts the core. */
    r->MCR = CAN_MCR_INRQ | CAN_MCR_TXFP | CAN_MCR_DBF;
    r->BTR = btr;
    r->MCR = CAN_MCR_TXFP | CAN_MCR_DBF; /* leave init: joins after 11 recessive bits */
    return wait_msr(r, CAN_MSR_INAK, 0u);
}

rb_status_t rb_bxcan_init(rb_bxcan_t *can, bxcan_regs_t *regs, uint32_t pclk_hz, uint32_t bitrate,
                          uint32_t ext_id, uint32_t ext_mask)
{
    if (can == NULL || regs == NULL) {
        return RB_ERR_NULL;
    }
    uint32_t btr = 0;
    rb_status_t st = rb_bxcan_timing(pclk_hz, bitrate, &btr);
    if (st != RB_OK) {
        return st;
    }
    can->regs = regs;
    can->head = 0;
    can->tail = 0;
    can->dropped = 0;
    can->btr = btr;

    /* Filters (filter init mode works in any controller mode). Banks 0/1
     * in 32-bit mask mode; the mask/ID words use the RIR layout. */
    regs->FMR |= CAN_FMR_FINIT;
    regs->FA1R &= ~3u;
    regs->FS1R |= 3u;
    regs->FM1R &= ~3u;
    regs->FFA1R = (regs->FFA1R & ~3u) | 2u; /* bank 1 -> FIFO1 */
    regs->filter[0].FR1 = 0u;               /* IDE = 0: every 11-bit frame */
    regs->filter[0].FR2 = CAN_IR_IDE;
    regs->filter[1].FR1 = ((ext_id & 0x1FFFFFFFu) << 3) | CAN_IR_IDE;
    regs->filter[1].FR2 = ((ext_mask & 0x1FFFFFFFu) << 3) | CAN_IR_IDE;
    regs->FA1R |= 3u;
    regs->FMR &= ~CAN_FMR_FINIT;

    st = restart_controller(regs, btr);
    if (st != RB_OK) {
        return st;
    }
    regs->IER = CAN_IER_FMPIE0 | CAN_IER_FMPIE1;
    return RB_OK;
}

rb_status_t rb_bxcan_port(rb_bxcan_t *can, rb_can_port_t *port)
{
    if (can == NULL || port == NULL) {
        return RB_ERR_NULL;
    }
    port->ctx = can;
    port->send = rb_bxcan_send;
    port->recv = rb_bxcan_recv;
    port->bus_state = rb_bxcan_bus_state;
    port->recover = rb_bxcan_recover;
    return RB_OK;
}

rb_status_t rb_bxcan_isr(rb_bxcan_t *can, uint8_t fifo)
{
    if (can == NULL || can->regs == NULL) {
        return RB_ERR_NULL;
    }
    if (fifo > 1u) {
        return RB_ERR_ARG;
    }
    bxcan_regs_t *r = can->regs;
    volatile uint32_t *rfr = (fifo == 0u) ? &r->RF0R : &r->RF1R;
    volatile bxcan_rxfifo_t *mb = &r->rx[fifo];
    uint32_t pending = *rfr & CAN_RFR_FMP_MASK; /* at most 3 */
    if ((*rfr & CAN_RFR_FOVR) != 0u) {
        *rfr = CAN_RFR_FOVR; /* write 1 to clear; a frame was lost in hardware */
        can->dropped++;
    }
    for (uint32_t i = 0; i < pending; i++) {
        uint32_t rir = mb->RIR;
        uint32_t rdtr = mb->RDTR;
        uint32_t lo = mb->RDLR;
        uint32_t hi = mb->RDHR;
        *rfr = CAN_RFR_RFOM; /* release the output mailbox */
        uint32_t head = can->head;
        if (((head + 1u) & RING_MASK) == (can->tail & RING_MASK)) {
            can->dropped++;
            continue;
        }
        rb_can_frame_t *f = &can->ring[head & RING_MASK];
        if ((rir & CAN_IR_IDE) != 0u) {
            f->id = rir >> 3;
            f->flags = RB_CAN_FLAG_EFF;
        } else {
            f->id = rir >> 21;
            f->flags = 0;
        }
        if ((rir & CAN_IR_RTR) != 0u) {
            f->flags |= RB_CAN_FLAG_RTR;
        }
        uint8_t dlc = (uint8_t)(rdtr & 0xFu);
        f->dlc = dlc > 8u ? 8u : dlc;
        for (uint32_t b = 0; b < 4u; b++) {
            f->data[b] = (uint8_t)((lo >> (8u * b)) & 0xFFu);
            f->data[4u + b] = (uint8_t)((hi >> (8u * b)) & 0xFFu);
        }
        can->head = (head + 1u) & RING_MASK; /* publish after the frame is complete */
    }
    return RB_OK;
}

rb_status_t rb_bxcan_send(void *ctx, const rb_can_frame_t *frame)
{
    rb_bxcan_t *can = (rb_bxcan_t *)ctx;
    if (can == NULL || can->regs == NULL || frame == NULL) {
        return RB_ERR_NULL;
    }
    if (frame->dlc > 8u) {
        return RB_ERR_ARG;
    }
    bxcan_regs_t *r = can->regs;
    if ((r->ESR & CAN_ESR_BOFF) != 0u) {
        return RB_ERR_IO;
    }
    uint32_t tsr = r->TSR;
    if ((tsr & CAN_TSR_TME_ALL) == 0u) {
        return RB_ERR_BUSY;
    }
    uint32_t n = (tsr >> 24) & 3u; /* CODE: the next free mailbox */
    if (n > 2u) {
        return RB_ERR_IO;
    }
    volatile bxcan_txmb_t *mb = &r->tx[n];
    uint32_t tir;
    if ((frame->flags & RB_CAN_FLAG_EFF) != 0u) {
        tir = ((frame->id & 0x1FFFFFFFu) << 3) | CAN_IR_IDE;
    } else {
        tir = (frame->id & 0x7FFu) << 21;
    }
    if ((frame->flags & RB_CAN_FLAG_RTR) != 0u) {
        tir |= CAN_IR_RTR;
    }
    uint32_t lo = 0;
    uint32_t hi = 0;
    for (uint32_t b = 0; b < 4u; b++) {
        lo |= (uint32_t)frame->data[b] << (8u * b);
        hi |= (uint32_t)frame->data[4u + b] << (8u * b);
    }
    mb->TDTR = frame->dlc;
    mb->TDLR = lo;
    mb->TDHR = hi;
    mb->TIR = tir | CAN_IR_TXRQ; /* last: requests transmission */
    return RB_OK;
}

rb_status_t rb_bxcan_recv(void *ctx, rb_can_frame_t *frame)
{
    rb_bxcan_t *can = (rb_bxcan_t *)ctx;
    if (can == NULL || frame == NULL) {
        return RB_ERR_NULL;
    }
    uint32_t tail = can->tail;
    if ((tail & RING_MASK) == (can->head & RING_MASK)) {
        return RB_NO_DATA;
    }
    *frame = can->ring[tail & RING_MASK];
    can->tail = (tail + 1u) & RING_MASK;
    return RB_OK;
}

rb_status_t rb_bxcan_bus_state(void *ctx, rb_bus_state_t *state)
{
    rb_bxcan_t *can = (rb_bxcan_t *)ctx;
    if (can == NULL || can->regs == NULL || state == NULL) {
        return RB_ERR_NULL;
    }
    uint32_t esr = can->regs->ESR;
    if ((esr & CAN_ESR_BOFF) != 0u) {
        *state = RB_BUS_OFF;
    } else if ((esr & CAN_ESR_EPVF) != 0u) {
        *state = RB_BUS_PASSIVE;
    } else if ((esr & CAN_ESR_EWGF) != 0u) {
        *state = RB_BUS_WARNING;
    } else {
        *state = RB_BUS_ACTIVE;
    }
    return RB_OK;
}

rb_status_t rb_bxcan_recover(void *ctx)
{
    rb_bxcan_t *can = (rb_bxcan_t *)ctx;
    if (can == NULL || can->regs == NULL) {
        return RB_ERR_NULL;
    }
    /* Through init mode and back: the controller then waits for 128 x 11
     * recessive bits (CAN spec) before it takes part in the bus again. */
    rb_status_t st = restart_controller(can->regs, can->btr);
    return st == RB_OK ? RB_OK : RB_ERR_IO;
}
