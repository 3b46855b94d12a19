/*
 * rb_envlink.c - environment snapshots over CAN (protocol in rb_envlink.h
 * and docs/can-protocol.md, "Environment snapshot frames").
 *
 * The receiver is a small state machine: it accepts object frames only in
 * index order, accumulates a CRC over them, and publishes the snapshot when
 * a matching end frame arrives. Every failure discards the whole snapshot:
 * a partial view of the world is worse than a slightly older complete one,
 * and an old one that grows stale stops the robot.
 */
#include "rb_envlink.h"

#include <stddef.h>

#include "rb_crc16.h"

#define FRAME_DLC 8u

static uint32_t get_u24(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16);
}

static void put_u24(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)((v >> 8) & 0xFFu);
    p[2] = (uint8_t)((v >> 16) & 0xFFu);
}

static void put_u32(uint8_t *p, uint32_t v)
{
    put_u24(p, v);
    p[3] = (uint8_t)((v >> 24) & 0xFFu);
}

static uint32_t get_u32(const uint8_t *p)
{
    return get_u24(p) | ((uint32_t)p[3] << 24);
}

rb_status_t rb_envlink_crc16(uint16_t *crc, const uint8_t *data, uint16_t len)
{
    if (crc == NULL || (data == NULL && len != 0u)) {
        return RB_ERR_NULL;
    }
    *crc = rb_crc16_update(*crc, data, len);
    return RB_OK;
}

/* The CRC covers what identifies and carries an object: id bytes + data. */
static void crc_frame(uint16_t *crc, const rb_can_frame_t *f)
{
    uint8_t idb[4];
    put_u32(idb, f->id);
    (void)rb_envlink_crc16(crc, idb, 4u);
    (void)rb_envlink_crc16(crc, f->data, FRAME_DLC);
}

/* ---- Encoder ------------------------------------------------------------ */

/* 1 if the object's fields fit the frame (see the payload table). */
static uint8_t object_fits(const rb_object_t *o)
{
    return (uint8_t)(o->distance >= 0 && o->distance <= RB_ENVLINK_MAX_U24 && o->radius >= 0 &&
                     o->radius <= RB_ENVLINK_MAX_U24 && o->heading >= RB_ENVLINK_MIN_HEADING &&
                     o->heading <= RB_ENVLINK_MAX_HEADING);
}

static rb_status_t encode_object(uint16_t index, const rb_object_t *o, uint8_t id,
                                 rb_can_frame_t *f)
{
    if (object_fits(o) == 0u) {
        return RB_ERR_RANGE;
    }
    f->id = RB_ENVLINK_ID(index, o->cls, id);
    f->dlc = FRAME_DLC;
    f->flags = RB_CAN_FLAG_EFF;
    put_u24(&f->data[0], (uint32_t)o->distance);
    put_u24(&f->data[3], (uint32_t)o->radius);
    /* two's complement of the int16 heading, built without a signed shift */
    uint16_t h = (uint16_t)(o->heading < 0 ? (uint32_t)(o->heading + 65536L) : (uint32_t)o->heading);
    f->data[6] = (uint8_t)(h & 0xFFu);
    f->data[7] = (uint8_t)(h >> 8);
    return RB_OK;
}

rb_status_t rb_envlink_encode(const rb_snapshot_t *snap, const uint8_t *ids,
                              rb_can_frame_t *frames, uint16_t max_frames, uint16_t *n_frames)
{
    if (n_frames != NULL) {
        *n_frames = 0;
    }
    if (snap == NULL || frames == NULL || n_frames == NULL) {
        return RB_ERR_NULL;
    }
    if (snap->count > RB_KB_MAX_OBJECTS) {
        return RB_ERR_TOO_MANY_OBJECTS;
    }
    if ((uint32_t)max_frames < (uint32_t)snap->count + 1u) {
        return RB_ERR_ARG;
    }
    /* validate first, so that nothing is written on error */
    for (uint16_t i = 0; i < snap->count; i++) {
        if (object_fits(&snap->obj[i]) == 0u) {
            return RB_ERR_RANGE;
        }
    }
    uint16_t crc = RB_ENVLINK_CRC_INIT;
    for (uint16_t i = 0; i < snap->count; i++) {
        uint8_t id = (ids != NULL) ? ids[i] : (uint8_t)i;
        rb_status_t st = encode_object(i, &snap->obj[i], id, &frames[i]);
        if (st != RB_OK) {
            return st; /* unreachable after the check above */
        }
        crc_frame(&crc, &frames[i]);
    }
    rb_can_frame_t *e = &frames[snap->count];
    e->id = RB_ENVLINK_ID_END;
    e->dlc = FRAME_DLC;
    e->flags = RB_CAN_FLAG_EFF;
    put_u32(&e->data[0], snap->seq);
    e->data[4] = (uint8_t)snap->count;
    e->data[5] = (uint8_t)RB_ENVLINK_VERSION;
    e->data[6] = (uint8_t)(crc & 0xFFu);
    e->data[7] = (uint8_t)(crc >> 8);
    *n_frames = (uint16_t)(snap->count + 1u);
    return RB_OK;
}

/* ---- Decoder ------------------------------------------------------------ */

static void clear_snapshot(rb_snapshot_t *s)
{
    s->count = 0;
    s->reserved = 0;
    s->seq = 0;
    for (uint16_t i = 0; i < RB_KB_MAX_OBJECTS; i++) {
        rb_object_t *o = &s->obj[i];
        o->cls = 0;
        o->reserved[0] = 0;
        o->reserved[1] = 0;
        o->reserved[2] = 0;
        o->distance = 0;
        o->heading = 0;
        o->radius = 0;
    }
}

static void restart(rb_envlink_rx_t *rx)
{
    rx->next_index = 0;
    rx->work_crc = RB_ENVLINK_CRC_INIT;
    rx->broken = 0;
}

/* Mark the snapshot in progress as lost (counted once per snapshot). */
static rb_status_t lose(rb_envlink_rx_t *rx, uint32_t *reason, rb_status_t st)
{
    if (rx->broken == 0u) {
        rx->broken = 1;
        rx->stats.discarded++;
        (*reason)++;
    }
    return st;
}

rb_status_t rb_envlink_rx_init(rb_envlink_rx_t *rx, uint32_t stale_ms)
{
    if (rx == NULL) {
        return RB_ERR_NULL;
    }
    if (stale_ms == 0u) {
        return RB_ERR_ARG;
    }
    rx->stale_ms = stale_ms;
    clear_snapshot(&rx->work);
    clear_snapshot(&rx->newest);
    for (uint16_t i = 0; i < RB_KB_MAX_OBJECTS; i++) {
        rx->work_ids[i] = 0;
        rx->newest_ids[i] = 0;
    }
    rx->have_newest = 0;
    rx->reserved[0] = 0;
    rx->reserved[1] = 0;
    rx->newest_ms = 0;
    rx->stats.accepted = 0;
    rx->stats.discarded = 0;
    rx->stats.bad_order = 0;
    rx->stats.bad_end = 0;
    rx->stats.old_seq = 0;
    rx->stats.bad_frame = 0;
    rx->stats.too_many = 0;
    restart(rx);
    return RB_OK;
}

static uint8_t is_fresh(const rb_envlink_rx_t *rx, uint32_t now_ms)
{
    /* unsigned difference: correct across the 49.7-day wrap of now_ms */
    return (uint8_t)(rx->have_newest != 0u && (uint32_t)(now_ms - rx->newest_ms) <= rx->stale_ms);
}

static rb_status_t rx_end(rb_envlink_rx_t *rx, const rb_can_frame_t *f, uint32_t now_ms)
{
    if (rx->broken != 0u) {
        restart(rx); /* already counted when it broke */
        return RB_ERR_STATE;
    }
    if (f->dlc != FRAME_DLC) {
        (void)lose(rx, &rx->stats.bad_frame, RB_ERR_ARG);
        restart(rx);
        return RB_ERR_ARG;
    }
    uint32_t seq = get_u32(&f->data[0]);
    uint16_t count = f->data[4];
    uint16_t crc = (uint16_t)((uint16_t)f->data[6] | (uint16_t)((uint16_t)f->data[7] << 8));
    if (f->data[5] != RB_ENVLINK_VERSION || count != rx->next_index || crc != rx->work_crc) {
        (void)lose(rx, &rx->stats.bad_end, RB_ERR_ARG);
        restart(rx);
        return RB_ERR_ARG;
    }
    /* newer means (seq - last) in 1 .. 2^31-1, wrap-safe; when stale, resync */
    if (is_fresh(rx, now_ms) != 0u) {
        uint32_t ahead = seq - rx->newest.seq;
        if (ahead == 0u || ahead > 0x7FFFFFFFu) {
            (void)lose(rx, &rx->stats.old_seq, RB_ERR_STATE);
            restart(rx);
            return RB_ERR_STATE;
        }
    }
    rx->newest.count = count;
    rx->newest.reserved = 0;
    rx->newest.seq = seq;
    for (uint16_t i = 0; i < count; i++) {
        rx->newest.obj[i] = rx->work.obj[i];
        rx->newest_ids[i] = rx->work_ids[i];
    }
    rx->newest_ms = now_ms;
    rx->have_newest = 1;
    rx->stats.accepted++;
    restart(rx);
    return RB_OK;
}

static rb_status_t rx_object(rb_envlink_rx_t *rx, const rb_can_frame_t *f, uint16_t index)
{
    if (index == 0u) {
        /* a new snapshot begins: one still in progress lost its end frame */
        if (rx->next_index != 0u && rx->broken == 0u) {
            (void)lose(rx, &rx->stats.bad_order, RB_ERR_STATE);
        }
        restart(rx);
    }
    if (rx->broken != 0u) {
        return RB_ERR_STATE;
    }
    if (f->dlc != FRAME_DLC) {
        return lose(rx, &rx->stats.bad_frame, RB_ERR_ARG);
    }
    if (index != rx->next_index) {
        return lose(rx, &rx->stats.bad_order, RB_ERR_STATE);
    }
    if (index >= RB_KB_MAX_OBJECTS) {
        return lose(rx, &rx->stats.too_many, RB_ERR_TOO_MANY_OBJECTS);
    }
    rb_object_t *o = &rx->work.obj[index];
    o->cls = (uint8_t)((f->id >> 8) & 0xFFu);
    o->reserved[0] = 0;
    o->reserved[1] = 0;
    o->reserved[2] = 0;
    o->distance = (int32_t)get_u24(&f->data[0]);
    o->radius = (int32_t)get_u24(&f->data[3]);
    uint16_t h = (uint16_t)((uint16_t)f->data[6] | (uint16_t)((uint16_t)f->data[7] << 8));
    o->heading = ((h & 0x8000u) != 0u) ? (int32_t)h - 65536 : (int32_t)h;
    rx->work_ids[index] = (uint8_t)(f->id & 0xFFu);
    crc_frame(&rx->work_crc, f);
    rx->next_index++;
    return RB_OK;
}

rb_status_t rb_envlink_rx_frame(rb_envlink_rx_t *rx, const rb_can_frame_t *frame, uint32_t now_ms)
{
    if (rx == NULL || frame == NULL) {
        return RB_ERR_NULL;
    }
    if ((frame->flags & RB_CAN_FLAG_EFF) == 0u || (frame->flags & RB_CAN_FLAG_ERR) != 0u ||
        (frame->id & 0xFF000000u) != RB_ENVLINK_FILTER_ID) {
        return RB_NO_DATA; /* not ours */
    }
    if ((frame->flags & RB_CAN_FLAG_RTR) != 0u || frame->dlc > 8u) {
        rb_status_t st = lose(rx, &rx->stats.bad_frame, RB_ERR_ARG);
        if (((frame->id >> 16) & 0xFFu) == RB_ENVLINK_INDEX_END) {
            restart(rx);
        }
        return st;
    }
    uint16_t index = (uint16_t)((frame->id >> 16) & 0xFFu);
    if (index == RB_ENVLINK_INDEX_END) {
        return rx_end(rx, frame, now_ms);
    }
    return rx_object(rx, frame, index);
}

rb_status_t rb_envlink_rx_take(const rb_envlink_rx_t *rx, uint32_t now_ms,
                               rb_snapshot_t *out, uint8_t *ids)
{
    if (rx == NULL || out == NULL) {
        return RB_ERR_NULL;
    }
    if (is_fresh(rx, now_ms) == 0u) {
        out->count = 0;
        out->reserved = 0;
        out->seq = rx->newest.seq;
        return RB_ERR_TIMEOUT;
    }
    out->count = rx->newest.count;
    out->reserved = 0;
    out->seq = rx->newest.seq;
    for (uint16_t i = 0; i < rx->newest.count && i < RB_KB_MAX_OBJECTS; i++) {
        out->obj[i] = rx->newest.obj[i];
        if (ids != NULL) {
            ids[i] = rx->newest_ids[i];
        }
    }
    return RB_OK;
}

rb_status_t rb_envlink_rx_peek(const rb_envlink_rx_t *rx, uint32_t now_ms,
                               const rb_snapshot_t **snap)
{
    if (rx == NULL || snap == NULL) {
        return RB_ERR_NULL;
    }
    if (is_fresh(rx, now_ms) == 0u) {
        *snap = NULL; /* no world at all, not an empty one (rb_envlink.h) */
        return RB_ERR_TIMEOUT;
    }
    *snap = &rx->newest;
    return RB_OK;
}
