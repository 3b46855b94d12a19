/*
 * rb_flash_port.h - the one interface between the portable knowledge store
 * (rb_kb_store.h) and a flash memory: erase a sector, program bytes, read
 * bytes, through a struct of callbacks plus a context (littlefs-style
 * config struct, like rb_can_port.h).
 *
 * Back ends: the STM32F4 flash controller (firmware/port/stm32f4/flash.c,
 * RM0090 section 3), a file-backed flash for robutt-sim
 * (host_sim/hs_flash_file.c) and a fake flash for tests that fails at a
 * chosen byte (tests/download/fake_flash.c).
 *
 * Semantics every back end keeps (NOR flash, as the STM32F4's):
 *   - addresses are offsets from the start of the flash area the port
 *     serves (the port adds its base address);
 *   - erase sets a whole sector to 0xFF; program can only clear bits, so
 *     the store programs each byte once after an erase;
 *   - a call that fails (RB_ERR_IO) may have changed any byte it was asked
 *     to touch and none other: this is how a power cut looks to the store.
 * Every call blocks until done (the STM32F4 stalls instruction fetches from
 * its only flash bank meanwhile: docs/knowledge-download.md, "Timing").
 */
#ifndef RB_FLASH_PORT_H
#define RB_FLASH_PORT_H

#include <stdint.h>
#include "rb_status.h"

typedef struct {
    void *ctx;
    /* Erase the sector that starts at offset addr (a sector boundary of
     * this port, see sector_size). RB_OK, RB_ERR_ARG, RB_ERR_IO. */
    rb_status_t (*erase)(void *ctx, uint32_t addr);
    /* Program len bytes at addr (aligned to prog_size, len a multiple of
     * it). RB_OK, RB_ERR_ARG, RB_ERR_IO (the bytes did not take). */
    rb_status_t (*program)(void *ctx, uint32_t addr, const uint8_t *data, uint32_t len);
    /* Read len bytes at addr. RB_OK, RB_ERR_ARG, RB_ERR_IO. */
    rb_status_t (*read)(void *ctx, uint32_t addr, uint8_t *data, uint32_t len);
    /* The flash area as the CPU reads it (memory-mapped), so that a bound
     * image is used in place: no copy into RAM. */
    const uint8_t *mapped;
    uint32_t size;        /* bytes of the area */
    uint32_t sector_size; /* erase unit; slots start on a sector boundary */
    uint32_t prog_size;   /* program unit: 1, 2, 4 or 8 bytes */
    /* 1: an erase stalls the CPU for the sector's erase time (one flash
     * bank: STM32F405/F407/F446), so the control loop would miss its
     * periods; the download objects then erase only while the robot is
     * stopped (rb_kb_download.h). 0: host, dual-bank parts, tests. */
    uint8_t erase_stalls_cpu;
} rb_flash_port_t;

#endif /* RB_FLASH_PORT_H */
