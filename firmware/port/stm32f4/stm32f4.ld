/*
 * stm32f4.ld - Robutt image for STM32F405/F407/F446: code in flash at
 * 0x08000000, data and stack in SRAM1 at 0x20000000. The lengths are the
 * smallest parts of the family (F446RC: 256 KiB flash, 128 KiB RAM); the
 * image's own budget is 32 KiB / 8 KiB, checked by `make size`.
 * Unused interrupt vectors stay 0 and would fault: only the ones enabled
 * by the board code are filled in (startup.c).
 */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 256K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

ENTRY(rb_reset_handler)

STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 1792; /* worst path 1,360 B with both interrupts nested (make size): 432 B to spare */

SECTIONS
{
    .isr_vector ORIGIN(FLASH) :
    {
        LONG(__stack_top)
        KEEP(*(.vectors))
    } > FLASH

    .text :
    {
        *(.text*)
        *(.rodata*)
        . = ALIGN(4);
    } > FLASH

    .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

    .data : ALIGN(4)
    {
        __data_start = .;
        *(.ramfunc*) /* code that must run while the flash is busy (flash.c) */
        *(.data*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM AT > FLASH
    __data_load = LOADADDR(.data);

    .bss (NOLOAD) : ALIGN(4)
    {
        __bss_start = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > RAM

    /* The stack is a section of its own, so `make size` counts it as RAM. */
    .stack (NOLOAD) : ALIGN(8)
    {
        . += STACK_SIZE;
        __stack_top = .;
    } > RAM

    /DISCARD/ : { *(.init) *(.fini) *(.init_array*) *(.fini_array*) }
}
