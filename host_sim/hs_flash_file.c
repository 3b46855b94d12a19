/* hs_flash_file.c - see hs_flash_file.h. */
#define _POSIX_C_SOURCE 200809L
#include "hs_flash_file.h"

#include <errno.h>
#include <fcntl.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "hs_diag.h"

/* Write [addr, addr + len) of the memory image to the file and sync it. */
static rb_status_t write_through(hs_flash_file_t *ff, uint32_t addr, uint32_t len)
{
    uint32_t done = 0;
    while (done < len) {
        ssize_t n = pwrite(ff->fd, ff->mem + addr + done, len - done, (off_t)(addr + done));
        if (n <= 0) {
            hs_diag_error(ff->path, 0, "cannot write the flash file: %s", strerror(errno));
            return RB_ERR_IO;
        }
        done += (uint32_t)n;
    }
    if (fdatasync(ff->fd) != 0) {
        hs_diag_error(ff->path, 0, "cannot write the flash file: %s", strerror(errno));
        return RB_ERR_IO;
    }
    return RB_OK;
}

static rb_status_t ff_erase(void *ctx, uint32_t addr)
{
    hs_flash_file_t *ff = ctx;
    if (addr % HS_FLASH_SECTOR != 0u || addr >= HS_FLASH_SIZE)
        return RB_ERR_ARG;
    memset(ff->mem + addr, 0xFF, HS_FLASH_SECTOR);
    return write_through(ff, addr, HS_FLASH_SECTOR);
}

static rb_status_t ff_program(void *ctx, uint32_t addr, const uint8_t *data, uint32_t len)
{
    hs_flash_file_t *ff = ctx;
    if (data == NULL || addr % 4u != 0u || len % 4u != 0u || addr > HS_FLASH_SIZE ||
        len > HS_FLASH_SIZE - addr)
        return RB_ERR_ARG;
    for (uint32_t i = 0; i < len; i++)
        ff->mem[addr + i] &= data[i]; /* NOR: programming only clears bits */
    return write_through(ff, addr, len);
}

static rb_status_t ff_read(void *ctx, uint32_t addr, uint8_t *data, uint32_t len)
{
    hs_flash_file_t *ff = ctx;
    if (data == NULL || addr > HS_FLASH_SIZE || len > HS_FLASH_SIZE - addr)
        return RB_ERR_ARG;
    memcpy(data, ff->mem + addr, len);
    return RB_OK;
}

rb_status_t hs_flash_file_open(hs_flash_file_t *ff, const char *path, rb_flash_port_t *port)
{
    ff->path = path;
    ff->fd = open(path, O_RDWR | O_CREAT, 0644);
    if (ff->fd < 0) {
        hs_diag_error(path, 0, "cannot open the flash file: %s", strerror(errno));
        return RB_ERR_IO;
    }
    struct stat sb;
    if (fstat(ff->fd, &sb) != 0) {
        hs_diag_error(path, 0, "cannot open the flash file: %s", strerror(errno));
        hs_flash_file_close(ff);
        return RB_ERR_IO;
    }
    memset(ff->mem, 0xFF, sizeof ff->mem);
    if (sb.st_size == 0) {
        if (write_through(ff, 0, HS_FLASH_SIZE) != RB_OK) { /* a new flash is erased */
            hs_flash_file_close(ff);
            return RB_ERR_IO;
        }
    } else if (sb.st_size != (off_t)HS_FLASH_SIZE) {
        hs_diag_error(path, 0, "not a flash file: %lld bytes, a flash file has %u",
                      (long long)sb.st_size, (unsigned)HS_FLASH_SIZE);
        hs_flash_file_close(ff);
        return RB_ERR_IO;
    } else {
        uint32_t got = 0;
        while (got < HS_FLASH_SIZE) {
            ssize_t n = pread(ff->fd, ff->mem + got, HS_FLASH_SIZE - got, (off_t)got);
            if (n <= 0) {
                hs_diag_error(path, 0, "cannot read the flash file: %s", n == 0 ? "short file" : strerror(errno));
                hs_flash_file_close(ff);
                return RB_ERR_IO;
            }
            got += (uint32_t)n;
        }
    }
    port->ctx = ff;
    port->erase = ff_erase;
    port->program = ff_program;
    port->read = ff_read;
    port->mapped = ff->mem;
    port->size = HS_FLASH_SIZE;
    port->sector_size = HS_FLASH_SECTOR;
    port->prog_size = 4u;
    port->erase_stalls_cpu = 0u;
    return RB_OK;
}

void hs_flash_file_close(hs_flash_file_t *ff)
{
    if (ff != NULL && ff->fd >= 0) {
        close(ff->fd);
        ff->fd = -1;
    }
}
