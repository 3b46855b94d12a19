/*
 * systick.c - the board's millisecond time base. The portable code never
 * reads it: main passes rb_board_now_ms() into every call as now_ms.
 */
#include "board.h"

#include "stm32f4_regs.h"

static volatile uint32_t ms_count;

rb_status_t rb_board_systick_start(uint32_t sysclk_hz)
{
    uint32_t reload = sysclk_hz / 1000u;
    if (reload < 2u || reload > 0x01000000u) {
        return RB_ERR_ARG; /* SysTick is a 24-bit counter */
    }
    ms_count = 0;
    SCB_SHPR3 = (SCB_SHPR3 & 0x00FFFFFFu) | (0x80u << 24); /* mid priority */
    SYST_RVR = reload - 1u;
    SYST_CVR = 0;
    SYST_CSR = SYST_CSR_CLKSOURCE | SYST_CSR_TICKINT | SYST_CSR_ENABLE;
    return RB_OK;
}

void rb_board_systick_tick(void)
{
    ms_count = ms_count + 1u;
}

uint32_t rb_board_now_ms(void)
{
    return ms_count; /* one aligned 32-bit load: atomic on Cortex-M */
}

void rb_board_wait(void)
{
    __asm__ volatile("wfi");
}
