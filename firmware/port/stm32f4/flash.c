/*
 * flash.c - STM32F4 flash program / erase for the knowledge slots
 * (flash.h). RM0090 3.6 (unlock: KEY1 then KEY2 into FLASH_KEYR; a wrong
 * sequence locks until reset), 3.6.3 (sector erase: SER, SNB, STRT, wait
 * BSY), 3.6.4 (programming: PG, one word write, wait BSY), 3.5.5 (the data
 * cache is reset after a change so that reads see the new bytes).
 */
#include "flash.h"

#include <stddef.h>

#include "board.h"
#include "stm32f4_regs.h"

/* Bound of the busy wait: 2 s of erase at 168 MHz is well under 2^31
 * iterations of the loop below (several cycles each). */
#define BUSY_SPIN_LIMIT 0x7FFFFFFFu

/*
 * Runs from RAM (.ramfunc sits in .data, copied there by startup.c): while the flash is
 * busy, fetching from it stalls the CPU, and this loop must keep feeding
 * the watchdog through a long erase. long_call: RAM is out of BL's range.
 */
__attribute__((section(".ramfunc"), noinline, long_call))
static uint32_t wait_not_busy(void)
{
    for (uint32_t i = 0u; i < BUSY_SPIN_LIMIT; i++) {
        if ((FLASH_SR & FLASH_SR_BSY) == 0u) {
            return FLASH_SR;
        }
        IWDG_KR = IWDG_KEY_RELOAD; /* inline: rb_iwdg_feed lives in flash */
    }
    return FLASH_SR | FLASH_SR_OPERR; /* never finished: report it as an error */
}

static rb_status_t unlock(void)
{
    if ((FLASH_CR & FLASH_CR_LOCK) != 0u) {
        FLASH_KEYR = FLASH_KEY1;
        FLASH_KEYR = FLASH_KEY2;
    }
    return (FLASH_CR & FLASH_CR_LOCK) != 0u ? RB_ERR_IO : RB_OK;
}

static void lock_and_reset_dcache(void)
{
    FLASH_CR = FLASH_CR_LOCK;
    uint32_t acr = FLASH_ACR;
    FLASH_ACR = acr & ~FLASH_ACR_DCEN; /* the reset only works with the cache off */
    FLASH_ACR = (acr & ~FLASH_ACR_DCEN) | FLASH_ACR_DCRST;
    FLASH_ACR = acr;
}

static rb_status_t start(void)
{
    if ((wait_not_busy() & FLASH_SR_ERRORS) != 0u) {
        FLASH_SR = FLASH_SR_ERRORS; /* write 1 to clear a previous error */
    }
    FLASH_SR = FLASH_SR_EOP | FLASH_SR_ERRORS;
    return unlock();
}

static rb_status_t f4_erase(void *ctx, uint32_t addr)
{
    (void)ctx;
    if (addr % RB_F4_FLASH_SECTOR_SIZE != 0u || addr >= RB_F4_FLASH_SECTORS * RB_F4_FLASH_SECTOR_SIZE) {
        return RB_ERR_ARG;
    }
    rb_status_t st = start();
    if (st != RB_OK) {
        return st;
    }
    uint32_t snb = RB_F4_FLASH_FIRST_SECTOR + addr / RB_F4_FLASH_SECTOR_SIZE;
    FLASH_CR = FLASH_CR_SER | FLASH_CR_SNB(snb) | FLASH_CR_PSIZE_X32;
    FLASH_CR = FLASH_CR_SER | FLASH_CR_SNB(snb) | FLASH_CR_PSIZE_X32 | FLASH_CR_STRT;
    uint32_t sr = wait_not_busy();
    lock_and_reset_dcache();
    return (sr & FLASH_SR_ERRORS) != 0u ? RB_ERR_IO : RB_OK;
}

static rb_status_t f4_program(void *ctx, uint32_t addr, const uint8_t *data, uint32_t len)
{
    (void)ctx;
    if (data == NULL || addr % 4u != 0u || len % 4u != 0u ||
        addr > RB_F4_FLASH_SECTORS * RB_F4_FLASH_SECTOR_SIZE ||
        len > RB_F4_FLASH_SECTORS * RB_F4_FLASH_SECTOR_SIZE - addr) {
        return RB_ERR_ARG;
    }
    rb_status_t st = start();
    if (st != RB_OK) {
        return st;
    }
    FLASH_CR = FLASH_CR_PG | FLASH_CR_PSIZE_X32;
    for (uint32_t i = 0u; i < len && st == RB_OK; i += 4u) {
        uint32_t word = (uint32_t)data[i] | ((uint32_t)data[i + 1u] << 8) |
                        ((uint32_t)data[i + 2u] << 16) | ((uint32_t)data[i + 3u] << 24);
        RB_REG32(RB_F4_FLASH_AREA + addr + i) = word;
        if ((wait_not_busy() & FLASH_SR_ERRORS) != 0u) {
            st = RB_ERR_IO;
        }
    }
    lock_and_reset_dcache();
    return st;
}

static rb_status_t f4_read(void *ctx, uint32_t addr, uint8_t *data, uint32_t len)
{
    (void)ctx;
    if (data == NULL || addr > RB_F4_FLASH_SECTORS * RB_F4_FLASH_SECTOR_SIZE ||
        len > RB_F4_FLASH_SECTORS * RB_F4_FLASH_SECTOR_SIZE - addr) {
        return RB_ERR_ARG;
    }
    const volatile uint8_t *src = (const volatile uint8_t *)(uintptr_t)(RB_F4_FLASH_AREA + addr);
    for (uint32_t i = 0u; i < len; i++) {
        data[i] = src[i];
    }
    return RB_OK;
}

const rb_flash_port_t rb_f4_flash = {
    .ctx = NULL,
    .erase = f4_erase,
    .program = f4_program,
    .read = f4_read,
    .mapped = (const uint8_t *)RB_F4_FLASH_AREA,
    .size = RB_F4_FLASH_SECTORS * RB_F4_FLASH_SECTOR_SIZE,
    .sector_size = RB_F4_FLASH_SECTOR_SIZE,
    .prog_size = 4u,
    .erase_stalls_cpu = 1u,
};
