/*
 * rb_crc16.h - CRC-16/CCITT (poly 0x1021, MSB first, no reflection, no
 * final xor), the one CRC-16 of the runtime: the perception link starts it
 * at 0xFFFF (CCITT-FALSE, rb_envlink.c), the SDO block transfer of CiA 301
 * and the knowledge slot records at 0x0000 (XMODEM). Header-only so that
 * each user links nothing more. Not a public API.
 */
#ifndef RB_CRC16_H
#define RB_CRC16_H

#include <stdint.h>

/* Continue crc over len bytes (bitwise: 8 bounded shifts per byte). */
static inline uint16_t rb_crc16_update(uint16_t crc, const uint8_t *data, uint32_t len)
{
    uint16_t c = crc;
    for (uint32_t i = 0; i < len; i++) {
        c = (uint16_t)(c ^ (uint16_t)((uint16_t)data[i] << 8));
        for (uint8_t b = 0; b < 8u; b++) {
            if ((c & 0x8000u) != 0u) {
                c = (uint16_t)((uint16_t)(c << 1) ^ 0x1021u);
            } else {
                c = (uint16_t)(c << 1);
            }
        }
    }
    return c;
}

#endif /* RB_CRC16_H */
