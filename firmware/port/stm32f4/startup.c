/*
 * startup.c - STM32F4 reset handler and vector table. No C library start
 * files: copy .data, clear .bss, then main(). The initial stack pointer is
 * the first word of the table, placed by the linker script (stm32f4.ld).
 */
#include <stdint.h>
#include "stm32f4_regs.h"

extern uint32_t __data_load, __data_start, __data_end, __bss_start, __bss_end;
int main(void);

void rb_reset_handler(void);
void rb_default_handler(void);
void rb_systick_handler(void);
void rb_can1_rx0_handler(void);
void rb_can1_rx1_handler(void);

void rb_reset_handler(void)
{
    /* bounded by the linker symbols: one word per step */
    uint32_t *src = &__data_load;
    for (uint32_t *dst = &__data_start; dst < &__data_end; dst++) {
        *dst = *src++;
    }
    for (uint32_t *dst = &__bss_start; dst < &__bss_end; dst++) {
        *dst = 0;
    }
    (void)main();
    /* main never returns; if it does, let the watchdog reset the board */
    for (;;) {
        __asm__ volatile("wfi");
    }
}

/* An unexpected interrupt or fault: stop feeding the watchdog and wait
 * for it (a debugger sees the core parked here). */
void rb_default_handler(void)
{
    for (;;) {
        __asm__ volatile("nop");
    }
}

typedef void (*rb_vector_t)(void);

/* Entries 1..15 (core) and the 82 STM32F4 interrupts; the stack pointer
 * word 0 comes from the linker script. */
__attribute__((section(".vectors"), used)) const rb_vector_t rb_vectors[15u + STM32F4_N_IRQ] = {
    [0] = rb_reset_handler,
    [1] = rb_default_handler,  /* NMI */
    [2] = rb_default_handler,  /* HardFault */
    [3] = rb_default_handler,  /* MemManage */
    [4] = rb_default_handler,  /* BusFault */
    [5] = rb_default_handler,  /* UsageFault */
    [10] = rb_default_handler, /* SVCall */
    [11] = rb_default_handler, /* DebugMonitor */
    [13] = rb_default_handler, /* PendSV */
    [14] = rb_systick_handler,
    [15u + IRQ_CAN1_RX0] = rb_can1_rx0_handler,
    [15u + IRQ_CAN1_RX1] = rb_can1_rx1_handler,
};
