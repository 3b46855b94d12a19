/*
 * startup.c - vector table of the QEMU mps2-an386 (Cortex-M4) test image.
 * Only the core vectors: the test image uses no interrupts. Reset enters
 * newlib's semihosting crt0 (`_start` from rdimon), which sets up the
 * stack and heap via SYS_HEAPINFO, clears .bss, runs main and passes its
 * return value to SYS_EXIT: QEMU's exit status is main's.
 */
#include <stdint.h>

void _start(void);
void rb_mps2_fault(void);

/* Any fault: a breakpoint, which under semihosting-less QEMU stops the
 * run; the harness treats a timeout or a non-zero status as failure. */
void rb_mps2_fault(void)
{
    for (;;) {
        __asm__ volatile("bkpt #0");
    }
}

typedef void (*rb_vector_t)(void);

__attribute__((section(".vectors"), used)) const rb_vector_t rb_mps2_vectors[15] = {
    [0] = _start,        /* reset */
    [1] = rb_mps2_fault, /* NMI */
    [2] = rb_mps2_fault, /* HardFault */
    [3] = rb_mps2_fault, /* MemManage */
    [4] = rb_mps2_fault, /* BusFault */
    [5] = rb_mps2_fault, /* UsageFault */
};
