/*
 * rb_co_frames.c - CANopen frame encoding for the master: byte order,
 * SDO frames (both the client and the server side), NMT commands and RPDO1
 * from the robot description's mapping.
 */
#include "rb_co_internal.h"

uint16_t rb_co_get_u16(const uint8_t *p, uint32_t off)
{
    return (uint16_t)((uint16_t)p[off] | (uint16_t)((uint16_t)p[off + 1u] << 8));
}

uint32_t rb_co_get_u32(const uint8_t *p, uint32_t off)
{
    return (uint32_t)p[off] | ((uint32_t)p[off + 1u] << 8) | ((uint32_t)p[off + 2u] << 16) |
           ((uint32_t)p[off + 3u] << 24);
}

void rb_co_put_u16(uint8_t *p, uint32_t off, uint16_t v)
{
    p[off] = (uint8_t)(v & 0xFFu);
    p[off + 1u] = (uint8_t)(v >> 8);
}

void rb_co_put_u32(uint8_t *p, uint32_t off, uint32_t v)
{
    p[off] = (uint8_t)(v & 0xFFu);
    p[off + 1u] = (uint8_t)((v >> 8) & 0xFFu);
    p[off + 2u] = (uint8_t)((v >> 16) & 0xFFu);
    p[off + 3u] = (uint8_t)(v >> 24);
}

static void clear(rb_can_frame_t *f)
{
    unsigned i;
    f->flags = 0u;
    for (i = 0u; i < 8u; i++) {
        f->data[i] = 0u;
    }
}

void rb_co_sdo_frame(uint32_t cob, uint8_t cmd, uint16_t index, uint8_t sub, uint32_t value,
                     rb_can_frame_t *f)
{
    clear(f);
    f->id = cob;
    f->dlc = 8u;
    f->data[0] = cmd;
    rb_co_put_u16(f->data, 1u, index);
    f->data[3] = sub;
    rb_co_put_u32(f->data, 4u, value);
}

void rb_co_nmt(rb_co_master_t *m, uint8_t cmd, uint8_t node_id, uint32_t now_ms)
{
    rb_can_frame_t f;
    clear(&f);
    f.id = RB_CO_COB_NMT;
    f.dlc = 2u;
    f.data[0] = cmd;
    f.data[1] = node_id;
    rb_co_send(m, &f, now_ms);
}

void rb_co_rpdo_frame(const rb_robot_t *r, uint8_t node_id, uint16_t cw, int32_t vel, rb_can_frame_t *f)
{
    clear(f);
    f->id = (uint32_t)r->rpdo.cob_base + node_id;
    f->dlc = r->rpdo.dlc;
    rb_co_put_u16(f->data, r->rpdo_cw_off, cw);
    rb_co_put_u32(f->data, r->rpdo_vel_off, (uint32_t)vel); /* two's complement, as CiA 301 */
}
