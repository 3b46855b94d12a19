/*
 * fake_flash.h - an rb_flash_port_t in RAM for tests, with NOR semantics
 * (erase to 0xFF, program clears bits only: programming a byte twice with
 * different values is caught) and a power cut at any byte: after
 * `cut_after` more bytes programmed (or an erase when cut_erase is set),
 * the call that crosses it programs only the bytes before the cut and
 * fails, and every later call fails too (the power is gone). A "reboot" is
 * a new rb_kb_store_init on the same memory after fake_flash_power_on.
 */
#ifndef FAKE_FLASH_H
#define FAKE_FLASH_H

#include <stdint.h>
#include "rb_flash_port.h"

#define FAKE_FLASH_SIZE (2u * 65536u) /* two slots of a knowledge image with table steps (MARMOT: 29,752 B) */
#define FAKE_FLASH_SECTOR 4096u

typedef struct {
    uint8_t mem[FAKE_FLASH_SIZE];
    uint32_t prog_size;
    int64_t cut_after;     /* bytes still programmable; < 0: no cut armed */
    uint8_t cut_erase;     /* 1: the next erase is cut half way */
    uint8_t dead;          /* power is off */
    uint8_t reserved[2];
    uint32_t programmed;   /* bytes programmed since init */
    uint32_t erases;
    uint32_t overwrites;   /* programs that tried to set a 0 bit back to 1 (a store bug) */
    uint32_t misaligned;   /* programs off the prog_size grid (a store bug) */
} fake_flash_t;

void fake_flash_init(fake_flash_t *ff, rb_flash_port_t *port, uint32_t prog_size);
/* Arm a cut after n more programmed bytes. */
void fake_flash_cut_after(fake_flash_t *ff, uint32_t n);
void fake_flash_power_on(fake_flash_t *ff);

#endif /* FAKE_FLASH_H */
