/*
 * fake_flash.c - RAM flash with power cuts for tests (fake_flash.h).
 */
#include "fake_flash.h"

#include <string.h>

static rb_status_t ff_erase(void *ctx, uint32_t addr)
{
    fake_flash_t *ff = (fake_flash_t *)ctx;
    if (addr % FAKE_FLASH_SECTOR != 0u || addr >= FAKE_FLASH_SIZE) {
        return RB_ERR_ARG;
    }
    if (ff->dead) {
        return RB_ERR_IO;
    }
    ff->erases++;
    if (ff->cut_erase) {
        memset(&ff->mem[addr], 0xFF, FAKE_FLASH_SECTOR / 2u); /* the cut stops it half way */
        ff->dead = 1u;
        return RB_ERR_IO;
    }
    memset(&ff->mem[addr], 0xFF, FAKE_FLASH_SECTOR);
    return RB_OK;
}

static rb_status_t ff_program(void *ctx, uint32_t addr, const uint8_t *data, uint32_t len)
{
    fake_flash_t *ff = (fake_flash_t *)ctx;
    if (addr > FAKE_FLASH_SIZE || len > FAKE_FLASH_SIZE - addr) {
        return RB_ERR_ARG;
    }
    if (addr % ff->prog_size != 0u || len % ff->prog_size != 0u) {
        ff->misaligned++;
        return RB_ERR_ARG;
    }
    if (ff->dead) {
        return RB_ERR_IO;
    }
    for (uint32_t i = 0u; i < len; i++) {
        if (ff->cut_after == 0) {
            ff->dead = 1u;
            return RB_ERR_IO;
        }
        if (ff->cut_after > 0) {
            ff->cut_after--;
        }
        if ((uint8_t)(ff->mem[addr + i] & data[i]) != data[i]) {
            ff->overwrites++;
        }
        ff->mem[addr + i] &= data[i];
        ff->programmed++;
    }
    return RB_OK;
}

static rb_status_t ff_read(void *ctx, uint32_t addr, uint8_t *data, uint32_t len)
{
    fake_flash_t *ff = (fake_flash_t *)ctx;
    if (addr > FAKE_FLASH_SIZE || len > FAKE_FLASH_SIZE - addr) {
        return RB_ERR_ARG;
    }
    if (ff->dead) {
        return RB_ERR_IO;
    }
    memcpy(data, &ff->mem[addr], len);
    return RB_OK;
}

void fake_flash_init(fake_flash_t *ff, rb_flash_port_t *port, uint32_t prog_size)
{
    memset(ff, 0, sizeof *ff);
    memset(ff->mem, 0xFF, sizeof ff->mem);
    ff->prog_size = prog_size;
    ff->cut_after = -1;
    port->ctx = ff;
    port->erase = ff_erase;
    port->program = ff_program;
    port->read = ff_read;
    port->mapped = ff->mem;
    port->size = FAKE_FLASH_SIZE;
    port->sector_size = FAKE_FLASH_SECTOR;
    port->prog_size = prog_size;
    port->erase_stalls_cpu = 0u;
}

void fake_flash_cut_after(fake_flash_t *ff, uint32_t n)
{
    ff->cut_after = (int64_t)n;
}

void fake_flash_power_on(fake_flash_t *ff)
{
    ff->dead = 0u;
    ff->cut_after = -1;
    ff->cut_erase = 0u;
}
