/*
 * hs_flash_file.h - a file-backed flash for robutt-sim (--flash FILE):
 * the knowledge slots (rb_kb_store.h) survive from one run to the next, as
 * on the board. The file is the whole area, read into memory at open (the
 * mapped view the bound image is used from); every erase and program is
 * written through to the file and synced before the call returns, so a
 * killed robutt-sim leaves what a power cut would.
 *
 * Geometry as on the STM32F4 (firmware/port/stm32f4/flash.h): two sectors
 * of 128 KiB, programmed in 4-byte units; a new file is created erased.
 */
#ifndef HS_FLASH_FILE_H
#define HS_FLASH_FILE_H

#include <stdint.h>
#include "rb_flash_port.h"

#define HS_FLASH_SECTOR (128u * 1024u)
#define HS_FLASH_SIZE (2u * HS_FLASH_SECTOR)

typedef struct {
    int fd;
    const char *path;
    uint8_t mem[HS_FLASH_SIZE];
} hs_flash_file_t;

/* Open (or create, erased) the file and fill in port. RB_OK; RB_ERR_IO
 * with the message printed (`FILE: error: ...`). */
rb_status_t hs_flash_file_open(hs_flash_file_t *ff, const char *path, rb_flash_port_t *port);
void hs_flash_file_close(hs_flash_file_t *ff);

#endif /* HS_FLASH_FILE_H */
