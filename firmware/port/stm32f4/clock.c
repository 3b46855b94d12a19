/*
 * clock.c - STM32F4 clock tree: HSE -> PLL -> 168 MHz (see board.h).
 */
#include "board.h"

#include <stddef.h>
#include "stm32f4_regs.h"

#define SPIN_LIMIT 500000u /* > 2 ms of HSE start-up at 16 MHz HSI */

static rb_status_t wait_set(volatile uint32_t *reg, uint32_t mask, uint32_t want)
{
    for (uint32_t i = 0; i < SPIN_LIMIT; i++) {
        if ((*reg & mask) == want) {
            return RB_OK;
        }
    }
    return RB_ERR_TIMEOUT;
}

rb_status_t rb_board_clock_init(rb_clock_t *clk)
{
    if (clk == NULL) {
        return RB_ERR_NULL;
    }
    /* Reset state: HSI 16 MHz, no prescalers. */
    clk->sysclk_hz = 16000000u;
    clk->apb1_hz = 16000000u;
    clk->on_hse = 0;
    clk->reserved[0] = clk->reserved[1] = clk->reserved[2] = 0;

    RCC_CR |= RCC_CR_HSEON;
    if (wait_set(&RCC_CR, RCC_CR_HSERDY, RCC_CR_HSERDY) != RB_OK) {
        RCC_CR &= ~RCC_CR_HSEON;
        return RB_ERR_TIMEOUT;
    }
    /* Voltage scale 1 is required above 144 MHz. */
    RCC_APB1ENR |= RCC_APB1ENR_PWREN;
    PWR_CR |= PWR_CR_VOS_SCALE1;

    RCC_CR &= ~RCC_CR_PLLON;
    RCC_PLLCFGR = RCC_PLLCFGR_VAL(RB_BOARD_HSE_HZ / 1000000u, 336u, 2u, 7u) | RCC_PLLCFGR_SRC_HSE;
    RCC_CR |= RCC_CR_PLLON;
    if (wait_set(&RCC_CR, RCC_CR_PLLRDY, RCC_CR_PLLRDY) != RB_OK) {
        return RB_ERR_TIMEOUT;
    }
    /* Wait states before the clock goes up. */
    FLASH_ACR = FLASH_ACR_PRFTEN | FLASH_ACR_ICEN | FLASH_ACR_DCEN | 5u;
    if ((FLASH_ACR & FLASH_ACR_LATENCY_MASK) != 5u) {
        return RB_ERR_IO;
    }
    RCC_CFGR = RCC_CFGR_HPRE_DIV1 | RCC_CFGR_PPRE1_DIV4 | RCC_CFGR_PPRE2_DIV2 | RCC_CFGR_SW_PLL;
    if (wait_set(&RCC_CFGR, RCC_CFGR_SWS_MASK, RCC_CFGR_SWS_PLL) != RB_OK) {
        /* still on HSI, but APB1 is now /4 */
        clk->apb1_hz = 4000000u;
        return RB_ERR_TIMEOUT;
    }
    clk->sysclk_hz = 168000000u;
    clk->apb1_hz = 42000000u;
    clk->on_hse = 1;
    return RB_OK;
}
