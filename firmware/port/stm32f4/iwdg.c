/*
 * iwdg.c - independent watchdog (RM0090 section 21). Prescaler /32 gives
 * one count per ms at the nominal 32 kHz LSI, so the reload value is the
 * timeout in ms.
 */
#include "board.h"

#include "stm32f4_regs.h"

#define SPIN_LIMIT 100000u

rb_status_t rb_iwdg_start(uint32_t timeout_ms)
{
    if (timeout_ms < 1u || timeout_ms > 4095u) {
        return RB_ERR_ARG;
    }
    DBGMCU_APB1_FZ |= DBGMCU_APB1_FZ_IWDG;
    IWDG_KR = IWDG_KEY_ENABLE; /* starts the LSI too */
    IWDG_KR = IWDG_KEY_ACCESS;
    IWDG_PR = 3u; /* /32 */
    IWDG_RLR = timeout_ms;
    for (uint32_t i = 0; i < SPIN_LIMIT; i++) {
        if ((IWDG_SR & (IWDG_SR_PVU | IWDG_SR_RVU)) == 0u) {
            IWDG_KR = IWDG_KEY_RELOAD;
            return RB_OK;
        }
    }
    return RB_ERR_TIMEOUT; /* the watchdog runs anyway, with the old values */
}

rb_status_t rb_iwdg_feed(void)
{
    IWDG_KR = IWDG_KEY_RELOAD;
    return RB_OK;
}

uint8_t rb_board_reset_was_watchdog(void)
{
    uint8_t wdg = (uint8_t)((RCC_CSR & RCC_CSR_IWDGRSTF) != 0u);
    RCC_CSR |= RCC_CSR_RMVF;
    return wdg;
}
