/*
 * mps2.ld - QEMU mps2-an385/an386 test image. QEMU loads the ELF into the
 * 4 MiB SSRAM1 at 0x0 (code, data and bss, no copy needed); the stack is at
 * the top of SSRAM2/3 at 0x20000000. newlib's rdimon crt0 asks the
 * debugger (QEMU) for heap and stack via SYS_HEAPINFO and falls back to
 * `end` and __stack.
 */
MEMORY
{
    SSRAM1 (rwx) : ORIGIN = 0x00000000, LENGTH = 4M
    SSRAM23 (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

ENTRY(_start)

SECTIONS
{
    .text :
    {
        LONG(__stack)
        KEEP(*(.vectors))
        *(.text*)
        KEEP(*(.init))
        KEEP(*(.fini))
        *(.rodata*)
        . = ALIGN(4);
        __preinit_array_start = .;
        KEEP(*(.preinit_array))
        __preinit_array_end = .;
        __init_array_start = .;
        KEEP(*(SORT(.init_array.*)))
        KEEP(*(.init_array))
        __init_array_end = .;
        __fini_array_start = .;
        KEEP(*(.fini_array))
        __fini_array_end = .;
    } > SSRAM1

    .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > SSRAM1

    .data : { *(.data*) . = ALIGN(4); } > SSRAM1

    .bss (NOLOAD) :
    {
        __bss_start__ = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(4);
        __bss_end__ = .;
    } > SSRAM1

    end = .;
    _end = .;
    __end__ = .;
    __stack = ORIGIN(SSRAM23) + LENGTH(SSRAM23);
}
