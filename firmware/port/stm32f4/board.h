/*
 * board.h - STM32F4 board support for the Robutt image: clock tree,
 * SysTick millisecond time base, CAN1 pins, independent watchdog.
 *
 * Board knobs (override with -D, e.g. in the Makefile's FW_BOARD_FLAGS):
 *   RB_BOARD_HSE_HZ      crystal on OSC_IN, whole MHz, 4..26 MHz (default 8 MHz,
 *                        STM32F4DISCOVERY / Olimex E407 use 8 / 12 MHz)
 *   RB_BOARD_CAN_PINS    1: PB8 RX / PB9 TX (default), 2: PA11 / PA12, 3: PD0 / PD1
 *   RB_BOARD_CAN_BITRATE bit/s, default robot.xml's canopen/bitrate; an
 *                        override that differs is a build-time warning (board_can.h)
 *   RB_BOARD_WDG_MS      watchdog timeout, ms at the nominal 32 kHz LSI
 */
#ifndef RB_BOARD_H
#define RB_BOARD_H

#include <stdint.h>
#include "rb_status.h"

#ifndef RB_BOARD_HSE_HZ
#define RB_BOARD_HSE_HZ 8000000u
#endif
#ifndef RB_BOARD_CAN_PINS
#define RB_BOARD_CAN_PINS 1
#endif
#ifndef RB_BOARD_WDG_MS
#define RB_BOARD_WDG_MS 100u
#endif

#if RB_BOARD_HSE_HZ < 4000000u || RB_BOARD_HSE_HZ > 26000000u || (RB_BOARD_HSE_HZ % 1000000u) != 0u
#error "RB_BOARD_HSE_HZ must be a whole number of MHz in 4..26 MHz"
#endif

typedef struct {
    uint32_t sysclk_hz; /* core and SysTick */
    uint32_t apb1_hz;   /* bxCAN kernel clock */
    uint8_t on_hse;     /* 0: the crystal did not start, running on HSI 16 MHz */
    uint8_t reserved[3];
} rb_clock_t;

/*
 * 168 MHz from the crystal: PLLM = HSE/1 MHz, PLLN = 336, PLLP = 2 (168 MHz),
 * PLLQ = 7 (48 MHz USB/SDIO), AHB /1, APB1 /4 (42 MHz), APB2 /2 (84 MHz),
 * 5 flash wait states (RM0090 table 10, 2.7-3.6 V), prefetch and caches on.
 * If the crystal does not start within a bounded wait the board stays on
 * the 16 MHz HSI with every bus at /1 and reports RB_ERR_TIMEOUT; *clk then
 * still describes the clocks in use, so CAN timing remains right.
 */
rb_status_t rb_board_clock_init(rb_clock_t *clk);

/* 1 ms SysTick interrupt at sysclk_hz. */
rb_status_t rb_board_systick_start(uint32_t sysclk_hz);
/* Milliseconds since SysTick started (wraps after 49.7 days). */
uint32_t rb_board_now_ms(void);
/* The SysTick handler body: one more millisecond. */
void rb_board_systick_tick(void);

/* CAN1 clock and pins (RB_BOARD_CAN_PINS), NVIC lines RX0/RX1. */
rb_status_t rb_board_can_pins(void);
rb_status_t rb_board_can_irq_enable(void);

/*
 * Independent watchdog. Once started it cannot be stopped; timeout_ms
 * 1..4095 at the nominal LSI (the LSI is 17..47 kHz over temperature and
 * parts, so the real timeout is 0.68x .. 1.9x of it: choose >= 3 control
 * periods). Frozen while a debugger halts the core.
 */
rb_status_t rb_iwdg_start(uint32_t timeout_ms);
rb_status_t rb_iwdg_feed(void);
/* 1 if the last reset came from the watchdog (flags are then cleared). */
uint8_t rb_board_reset_was_watchdog(void);

/* Sleep until the next interrupt (SysTick at least every ms). */
void rb_board_wait(void);

#endif /* RB_BOARD_H */
