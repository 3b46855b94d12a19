/*
 * flash.h - the STM32F4 flash controller behind rb_flash_port_t (RM0090
 * section 3: sector erase, 32-bit programming), for the two knowledge slots.
 *
 * The area: sectors 6 and 7 (128 KiB each, 0x08040000..0x0807FFFF), so
 * parts with at least 512 KiB of flash (F405/F407, F446RE); the firmware
 * itself stays below 64 KiB in sectors 0..3. One slot per sector.
 *
 * Timing (datasheet, x32): a 128 KiB sector erase takes 1 s typical, 2 s
 * at most; a word 16 us typical. The F405/F407/F446 have one flash bank:
 * the CPU cannot fetch from flash meanwhile, so the busy-wait runs from
 * RAM and feeds the watchdog, but the control loop and the CAN interrupts
 * wait: an erase is only done while the robot is stopped
 * (erase_stalls_cpu, see rb_kb_download.h).
 */
#ifndef RB_STM32F4_FLASH_H
#define RB_STM32F4_FLASH_H

#include <stdint.h>
#include "rb_flash_port.h"

#define RB_F4_FLASH_AREA 0x08040000u
#define RB_F4_FLASH_FIRST_SECTOR 6u
#define RB_F4_FLASH_SECTOR_SIZE (128u * 1024u)
#define RB_F4_FLASH_SECTORS 2u

/* The port for the two-sector area (const: no RAM). */
extern const rb_flash_port_t rb_f4_flash;

#endif /* RB_STM32F4_FLASH_H */
