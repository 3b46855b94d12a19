/*
 * test_bxcan.c - the STM32F4 bxCAN driver against a register block in RAM.
 *
 * The hardware does not run here, so the tests check what the driver writes
 * (mailbox words in the RM0090 layout, worked out by hand) and how it reads
 * FIFO words and status bits that the test puts there, plus the bit timing
 * arithmetic for the clocks the board really uses.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "bxcan.h"

static bxcan_regs_t regs;
static rb_bxcan_t can;
static rb_can_port_t port;

static int setup(void **state)
{
    (void)state;
    memset(&regs, 0, sizeof regs);
    memset(&can, 0, sizeof can);
    can.regs = &regs; /* as after a successful init; init itself needs hardware */
    return rb_bxcan_port(&can, &port) == RB_OK ? 0 : -1;
}

static void timing_for_the_board_clocks(void **state)
{
    (void)state;
    uint32_t btr = 0;
    /* 42 MHz APB1, 500 kbit/s: 84 clocks per bit = prescaler 6 x 14 tq;
     * sample after 12 tq (85.7 %): seg1 11, seg2 2, SJW 2 */
    assert_int_equal(rb_bxcan_timing(42000000u, 500000u, &btr), RB_OK);
    assert_int_equal(btr, (1u << 24) | (1u << 20) | (10u << 16) | 5u);
    /* 1 Mbit/s: prescaler 3 x 14 tq */
    assert_int_equal(rb_bxcan_timing(42000000u, 1000000u, &btr), RB_OK);
    assert_int_equal(btr, 0x011A0002u);
    /* 125 kbit/s: 336 clocks = 21 x 16 tq, sample after 14 tq (87.5 %) */
    assert_int_equal(rb_bxcan_timing(42000000u, 125000u, &btr), RB_OK);
    assert_int_equal(btr, (1u << 24) | (1u << 20) | (12u << 16) | 20u);
    /* HSI fallback, 16 MHz: 500 kbit/s = 2 x 16 tq */
    assert_int_equal(rb_bxcan_timing(16000000u, 500000u, &btr), RB_OK);
    assert_int_equal(btr, 0x011C0001u);
    /* the resulting bit rate, recomputed from the fields */
    assert_int_equal(rb_bxcan_timing(42000000u, 250000u, &btr), RB_OK);
    uint32_t tq = 1u + ((btr >> 16) & 0xFu) + 1u + ((btr >> 20) & 7u) + 1u;
    assert_int_equal(42000000u / (((btr & 0x3FFu) + 1u) * tq), 250000u);
    /* no exact setting, nonsense input */
    assert_int_equal(rb_bxcan_timing(42000000u, 333333u, &btr), RB_ERR_ARG);
    assert_int_equal(rb_bxcan_timing(42000000u, 0u, &btr), RB_ERR_ARG);
    assert_int_equal(rb_bxcan_timing(42000000u, 2000000u, &btr), RB_ERR_ARG);
    assert_int_equal(rb_bxcan_timing(42000000u, 500000u, NULL), RB_ERR_NULL);
}

static void send_fills_the_free_mailbox(void **state)
{
    (void)state;
    /* all three empty, CODE says mailbox 2 is next */
    regs.TSR = CAN_TSR_TME_ALL | (2u << 24);
    rb_can_frame_t f = {.id = 0x1E010203u, .dlc = 8, .flags = RB_CAN_FLAG_EFF,
                        .data = {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88}};
    assert_int_equal(port.send(port.ctx, &f), RB_OK);
    assert_int_equal(regs.tx[2].TIR, (0x1E010203u << 3) | CAN_IR_IDE | CAN_IR_TXRQ);
    assert_int_equal(regs.tx[2].TDTR, 8u);
    assert_int_equal(regs.tx[2].TDLR, 0x44332211u);
    assert_int_equal(regs.tx[2].TDHR, 0x88776655u);
    assert_int_equal(regs.tx[0].TIR, 0u);

    /* 11-bit SYNC 0x080, no data, into mailbox 0 */
    regs.TSR = CAN_TSR_TME0;
    rb_can_frame_t s = {.id = 0x080, .dlc = 0, .flags = 0, .data = {0}};
    assert_int_equal(port.send(port.ctx, &s), RB_OK);
    assert_int_equal(regs.tx[0].TIR, (0x080u << 21) | CAN_IR_TXRQ);
    assert_int_equal(regs.tx[0].TDTR, 0u);

    /* remote frame */
    rb_can_frame_t r = {.id = 0x705, .dlc = 1, .flags = RB_CAN_FLAG_RTR, .data = {0}};
    assert_int_equal(port.send(port.ctx, &r), RB_OK);
    assert_int_equal(regs.tx[0].TIR, (0x705u << 21) | CAN_IR_RTR | CAN_IR_TXRQ);
}

static void send_refuses_when_it_must(void **state)
{
    (void)state;
    rb_can_frame_t f = {.id = 0x201, .dlc = 4, .flags = 0, .data = {1, 2, 3, 4}};
    regs.TSR = 0; /* no mailbox empty */
    assert_int_equal(port.send(port.ctx, &f), RB_ERR_BUSY);
    regs.TSR = CAN_TSR_TME_ALL;
    regs.ESR = CAN_ESR_BOFF;
    assert_int_equal(port.send(port.ctx, &f), RB_ERR_IO);
    regs.ESR = 0;
    f.dlc = 9;
    assert_int_equal(port.send(port.ctx, &f), RB_ERR_ARG);
    assert_int_equal(regs.tx[0].TIR, 0u); /* nothing was requested */
    assert_int_equal(port.send(port.ctx, NULL), RB_ERR_NULL);
}

static void isr_moves_fifo_frames_into_the_ring(void **state)
{
    (void)state;
    rb_can_frame_t f;
    assert_int_equal(port.recv(port.ctx, &f), RB_NO_DATA);
    /* FIFO1 holds one 29-bit frame (the fake FIFO shows the same words for
     * each read, so FMP = 2 yields the frame twice) */
    regs.RF1R = 2u;
    regs.rx[1].RIR = (0x1EFF0000u << 3) | CAN_IR_IDE;
    regs.rx[1].RDTR = 8u | (1u << 8);
    regs.rx[1].RDLR = 0x04030201u;
    regs.rx[1].RDHR = 0x08070605u;
    assert_int_equal(rb_bxcan_isr(&can, 1), RB_OK);
    assert_int_equal(regs.RF1R, CAN_RFR_RFOM); /* released */
    for (int k = 0; k < 2; k++) {
        assert_int_equal(port.recv(port.ctx, &f), RB_OK);
        assert_int_equal(f.id, 0x1EFF0000u);
        assert_int_equal(f.flags, RB_CAN_FLAG_EFF);
        assert_int_equal(f.dlc, 8);
        const uint8_t want[8] = {1, 2, 3, 4, 5, 6, 7, 8};
        assert_memory_equal(f.data, want, 8);
    }
    assert_int_equal(port.recv(port.ctx, &f), RB_NO_DATA);

    /* FIFO0: an 11-bit heartbeat 0x701 with one byte, and a hardware overrun */
    regs.RF0R = 1u | CAN_RFR_FOVR;
    regs.rx[0].RIR = 0x701u << 21;
    regs.rx[0].RDTR = 1u;
    regs.rx[0].RDLR = 0x05u;
    regs.rx[0].RDHR = 0u;
    assert_int_equal(rb_bxcan_isr(&can, 0), RB_OK);
    assert_int_equal(can.dropped, 1u);
    assert_int_equal(port.recv(port.ctx, &f), RB_OK);
    assert_int_equal(f.id, 0x701u);
    assert_int_equal(f.flags, 0);
    assert_int_equal(f.dlc, 1);
    assert_int_equal(f.data[0], 5);
    assert_int_equal(rb_bxcan_isr(&can, 2), RB_ERR_ARG);
}

static void ring_full_drops_and_counts(void **state)
{
    (void)state;
    regs.rx[0].RIR = 0x181u << 21;
    regs.rx[0].RDTR = 2u;
    /* capacity is RING - 1 frames; fill with 3 per ISR call */
    uint32_t calls = (RB_BXCAN_RX_RING + 2u) / 3u + 1u;
    for (uint32_t i = 0; i < calls; i++) {
        regs.RF0R = 3u;
        (void)rb_bxcan_isr(&can, 0);
    }
    uint32_t got = 0;
    rb_can_frame_t f;
    while (port.recv(port.ctx, &f) == RB_OK && got < 1000u) {
        got++;
    }
    assert_int_equal(got, RB_BXCAN_RX_RING - 1u);
    assert_int_equal(can.dropped, calls * 3u - (RB_BXCAN_RX_RING - 1u));
    /* and it works again after draining */
    regs.RF0R = 1u;
    (void)rb_bxcan_isr(&can, 0);
    assert_int_equal(port.recv(port.ctx, &f), RB_OK);
    assert_int_equal(f.id, 0x181u);
}

static void bus_state_follows_esr(void **state)
{
    (void)state;
    rb_bus_state_t s = RB_BUS_OFF;
    regs.ESR = 0;
    assert_int_equal(port.bus_state(port.ctx, &s), RB_OK);
    assert_int_equal(s, RB_BUS_ACTIVE);
    regs.ESR = CAN_ESR_EWGF | (96u << 16);
    (void)port.bus_state(port.ctx, &s);
    assert_int_equal(s, RB_BUS_WARNING);
    regs.ESR = CAN_ESR_EWGF | CAN_ESR_EPVF;
    (void)port.bus_state(port.ctx, &s);
    assert_int_equal(s, RB_BUS_PASSIVE);
    regs.ESR = CAN_ESR_EWGF | CAN_ESR_EPVF | CAN_ESR_BOFF;
    (void)port.bus_state(port.ctx, &s);
    assert_int_equal(s, RB_BUS_OFF);
}

static void init_times_out_without_hardware(void **state)
{
    (void)state;
    /* INAK never rises in RAM: init must give up (bounded), not hang */
    memset(&regs, 0, sizeof regs);
    assert_int_equal(rb_bxcan_init(&can, &regs, 42000000u, 500000u, 0x1E000000u, 0x1F000000u),
                     RB_ERR_TIMEOUT);
    /* the filters were programmed before: bank 0 all 11-bit to FIFO0,
     * bank 1 the link prefix (29-bit) to FIFO1, both 32-bit mask mode */
    assert_int_equal(regs.FS1R & 3u, 3u);
    assert_int_equal(regs.FM1R & 3u, 0u);
    assert_int_equal(regs.FFA1R & 3u, 2u);
    assert_int_equal(regs.FA1R & 3u, 3u);
    assert_int_equal(regs.FMR & CAN_FMR_FINIT, 0u);
    assert_int_equal(regs.filter[0].FR1, 0u);
    assert_int_equal(regs.filter[0].FR2, CAN_IR_IDE);
    assert_int_equal(regs.filter[1].FR1, 0xF0000000u | CAN_IR_IDE);
    assert_int_equal(regs.filter[1].FR2, 0xF8000000u | CAN_IR_IDE);
    assert_int_equal(rb_bxcan_init(&can, &regs, 42000000u, 333333u, 0, 0), RB_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(timing_for_the_board_clocks, setup),
        cmocka_unit_test_setup(send_fills_the_free_mailbox, setup),
        cmocka_unit_test_setup(send_refuses_when_it_must, setup),
        cmocka_unit_test_setup(isr_moves_fifo_frames_into_the_ring, setup),
        cmocka_unit_test_setup(ring_full_drops_and_counts, setup),
        cmocka_unit_test_setup(bus_state_follows_esr, setup),
        cmocka_unit_test_setup(init_times_out_without_hardware, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
