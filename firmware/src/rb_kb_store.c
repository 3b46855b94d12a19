/*
 * rb_kb_store.c - two flash slots for knowledge images (rb_kb_store.h).
 *
 * The order of flash operations is the whole power-cut argument:
 *   1. erase the free slot (record and image become 0xFF: not valid);
 *   2. program the image, unit by unit, at RB_KB_SLOT_RECORD onwards;
 *   3. bind the image as it reads back from flash (what a reboot would see);
 *   4. program the record (magic, sequence, length, CRC) in one unit run.
 * A cut before 4 completes leaves a record that is erased or partly
 * programmed: its magic or CRC fails, the slot does not count, and the old
 * slot (never touched) is still the newest valid one.
 */
#include "rb_kb_store.h"

#include <stddef.h>

#include "rb_co_internal.h" /* little-endian helpers */
#include "rb_crc16.h"

#define REC_LEN 16u /* magic, seq, length, crc (u32 each) */

/* a is newer than b on a wrapping sequence counter */
static int seq_newer(uint32_t a, uint32_t b)
{
    return (int32_t)(a - b) > 0;
}

static uint32_t slot_base(const rb_kb_store_t *st, uint8_t slot)
{
    return (uint32_t)slot * st->cfg->slot_size;
}

static uint32_t capacity(const rb_kb_store_t *st)
{
    return st->cfg->slot_size - RB_KB_SLOT_RECORD;
}

static uint16_t record_crc(const uint8_t *rec)
{
    return rb_crc16_update(0u, rec, 12u);
}

/* Read a slot's record; 1 and its fields if whole, else 0. */
static int read_record(const rb_kb_store_t *st, uint8_t slot, uint32_t *seq, uint32_t *length,
                       rb_status_t *io)
{
    const rb_flash_port_t *f = st->cfg->flash;
    uint8_t rec[REC_LEN];
    *io = f->read(f->ctx, slot_base(st, slot), rec, REC_LEN);
    if (*io != RB_OK) {
        return 0;
    }
    if (rb_co_get_u32(rec, 0u) != RB_KB_SLOT_MAGIC ||
        rb_co_get_u32(rec, 12u) != (uint32_t)record_crc(rec)) {
        return 0;
    }
    *seq = rb_co_get_u32(rec, 4u);
    *length = rb_co_get_u32(rec, 8u);
    return *length != 0u && *length <= capacity(st);
}

static const uint8_t *image_of(const rb_kb_store_t *st, uint8_t slot)
{
    return st->cfg->flash->mapped + slot_base(st, slot) + RB_KB_SLOT_RECORD;
}

rb_status_t rb_kb_store_init(rb_kb_store_t *st, const rb_kb_store_cfg_t *cfg)
{
    if (st == NULL || cfg == NULL || cfg->flash == NULL || cfg->bind == NULL ||
        cfg->flash->erase == NULL || cfg->flash->program == NULL || cfg->flash->read == NULL ||
        cfg->flash->mapped == NULL) {
        return RB_ERR_NULL;
    }
    const rb_flash_port_t *f = cfg->flash;
    if (f->sector_size == 0u || cfg->slot_size == 0u || cfg->slot_size % f->sector_size != 0u ||
        cfg->slot_size > f->size / 2u || cfg->slot_size <= RB_KB_SLOT_RECORD ||
        (f->prog_size != 1u && f->prog_size != 2u && f->prog_size != 4u && f->prog_size != 8u)) {
        return RB_ERR_ARG;
    }
    st->cfg = cfg;
    st->active = RB_KB_SLOT_DEFAULT;
    st->pending = RB_KB_SLOT_DEFAULT;
    st->target = RB_KB_SLOT_DEFAULT;
    st->buf_len = 0u;
    st->active_seq = 0u;
    st->expect = 0u;
    st->written = 0u;
    for (uint8_t s = 0u; s < 2u; s++) {
        uint32_t seq = 0u;
        uint32_t length = 0u;
        rb_status_t io = RB_OK;
        st->clean[s] = 0u;
        st->valid[s] = 0u;
        st->seq[s] = 0u;
        st->fingerprint[s] = 0u;
        st->length[s] = 0u;
        if (!read_record(st, s, &seq, &length, &io)) {
            if (io != RB_OK) {
                return io;
            }
            continue;
        }
        uint32_t fp = 0u;
        if (cfg->bind(cfg->bind_ctx, s, image_of(st, s), length, &fp) != RB_OK) {
            continue; /* whole record, bad image (or another robot's): not a candidate */
        }
        st->valid[s] = 1u;
        st->seq[s] = seq;
        st->fingerprint[s] = fp;
        st->length[s] = length;
    }
    for (uint8_t s = 0u; s < 2u; s++) {
        if (st->valid[s] &&
            (st->active == RB_KB_SLOT_DEFAULT || seq_newer(st->seq[s], st->active_seq))) {
            st->active = s;
            st->active_seq = st->seq[s];
        }
    }
    return RB_OK;
}

/* The slot a write goes to: the one not active. With the default active
 * no slot is valid (a valid slot always outranks the default): A. */
static uint8_t free_slot(const rb_kb_store_t *st)
{
    return st->active == RB_KB_SLOT_A ? RB_KB_SLOT_B : RB_KB_SLOT_A;
}

static rb_status_t erase_slot(rb_kb_store_t *st, uint8_t slot)
{
    const rb_flash_port_t *f = st->cfg->flash;
    uint32_t n = st->cfg->slot_size / f->sector_size;
    st->valid[slot] = 0u;
    st->clean[slot] = 0u;
    /* the record's sector first: from here on the slot is not valid */
    for (uint32_t i = 0u; i < n; i++) {
        rb_status_t s = f->erase(f->ctx, slot_base(st, slot) + i * f->sector_size);
        if (s != RB_OK) {
            return s;
        }
    }
    st->clean[slot] = 1u;
    return RB_OK;
}

rb_status_t rb_kb_store_clear(rb_kb_store_t *st)
{
    if (st == NULL || st->cfg == NULL) {
        return RB_ERR_NULL;
    }
    if (st->pending != RB_KB_SLOT_DEFAULT) {
        return RB_ERR_BUSY;
    }
    rb_kb_store_cancel(st);
    return erase_slot(st, free_slot(st));
}

void rb_kb_store_cancel(rb_kb_store_t *st)
{
    if (st == NULL) {
        return;
    }
    if (st->target != RB_KB_SLOT_DEFAULT && st->written != 0u) {
        st->clean[st->target] = 0u;
    }
    st->target = RB_KB_SLOT_DEFAULT;
    st->buf_len = 0u;
    st->expect = 0u;
    st->written = 0u;
}

rb_status_t rb_kb_store_begin(rb_kb_store_t *st, uint32_t length)
{
    if (st == NULL || st->cfg == NULL) {
        return RB_ERR_NULL;
    }
    rb_kb_store_cancel(st);
    if (st->pending != RB_KB_SLOT_DEFAULT) {
        return RB_ERR_BUSY;
    }
    if (length > capacity(st)) {
        return RB_ERR_ARG;
    }
    uint8_t slot = free_slot(st);
    if (!st->clean[slot]) {
        rb_status_t s = erase_slot(st, slot);
        if (s != RB_OK) {
            return s;
        }
    }
    st->target = slot;
    st->expect = length;
    return RB_OK;
}

/* Program the buffered unit at the next image offset. */
static rb_status_t flush_unit(rb_kb_store_t *st)
{
    const rb_flash_port_t *f = st->cfg->flash;
    uint8_t unit = (uint8_t)f->prog_size;
    for (uint8_t i = st->buf_len; i < unit; i++) {
        st->buf[i] = 0xFFu; /* the tail of the last unit stays erased */
    }
    uint32_t at = st->written - st->buf_len; /* offset of buf[0] in the image */
    st->clean[st->target] = 0u;
    rb_status_t s = f->program(f->ctx, slot_base(st, st->target) + RB_KB_SLOT_RECORD + at, st->buf, unit);
    st->buf_len = 0u;
    return s;
}

rb_status_t rb_kb_store_write(rb_kb_store_t *st, const uint8_t *data, uint32_t len)
{
    if (st == NULL || st->cfg == NULL || (data == NULL && len != 0u)) {
        return RB_ERR_NULL;
    }
    if (st->target == RB_KB_SLOT_DEFAULT) {
        return RB_ERR_STATE;
    }
    uint32_t limit = st->expect != 0u ? st->expect : capacity(st);
    if (len > limit - st->written) {
        rb_kb_store_cancel(st);
        return RB_ERR_ARG;
    }
    for (uint32_t i = 0u; i < len; i++) {
        st->buf[st->buf_len] = data[i];
        st->buf_len++;
        st->written++;
        if (st->buf_len == st->cfg->flash->prog_size) {
            rb_status_t s = flush_unit(st);
            if (s != RB_OK) {
                rb_kb_store_cancel(st);
                return s;
            }
        }
    }
    return RB_OK;
}

static rb_status_t program_record(rb_kb_store_t *st, uint8_t slot, uint32_t seq, uint32_t length)
{
    const rb_flash_port_t *f = st->cfg->flash;
    uint8_t rec[REC_LEN];
    rb_co_put_u32(rec, 0u, RB_KB_SLOT_MAGIC);
    rb_co_put_u32(rec, 4u, seq);
    rb_co_put_u32(rec, 8u, length);
    rb_co_put_u32(rec, 12u, (uint32_t)record_crc(rec));
    return f->program(f->ctx, slot_base(st, slot), rec, REC_LEN); /* 16: a multiple of every prog_size */
}

rb_status_t rb_kb_store_finish(rb_kb_store_t *st)
{
    if (st == NULL || st->cfg == NULL) {
        return RB_ERR_NULL;
    }
    if (st->target == RB_KB_SLOT_DEFAULT) {
        return RB_ERR_STATE;
    }
    uint8_t slot = st->target;
    uint32_t length = st->written;
    rb_status_t s = RB_OK;
    if (length == 0u || (st->expect != 0u && length != st->expect)) {
        s = RB_ERR_ARG;
    }
    if (s == RB_OK && st->buf_len != 0u) {
        s = flush_unit(st);
    }
    uint32_t fp = 0u;
    if (s == RB_OK) {
        s = st->cfg->bind(st->cfg->bind_ctx, slot, image_of(st, slot), length, &fp);
    }
    /* newer than everything in flash, so a reboot picks it */
    uint32_t seq = st->active_seq;
    for (uint8_t i = 0u; i < 2u; i++) {
        if (st->valid[i] && seq_newer(st->seq[i], seq)) {
            seq = st->seq[i];
        }
    }
    seq++;
    if (s == RB_OK) {
        s = program_record(st, slot, seq, length);
    }
    rb_kb_store_cancel(st);
    if (s != RB_OK) {
        return s;
    }
    st->valid[slot] = 1u;
    st->seq[slot] = seq;
    st->fingerprint[slot] = fp;
    st->length[slot] = length;
    st->pending = slot;
    return RB_OK;
}

rb_status_t rb_kb_store_take(rb_kb_store_t *st, uint8_t *slot)
{
    if (st == NULL || slot == NULL) {
        return RB_ERR_NULL;
    }
    if (st->pending == RB_KB_SLOT_DEFAULT) {
        return RB_NO_DATA;
    }
    st->active = st->pending;
    st->active_seq = st->seq[st->pending];
    st->pending = RB_KB_SLOT_DEFAULT;
    *slot = st->active;
    return RB_OK;
}

rb_status_t rb_kb_store_image(const rb_kb_store_t *st, uint8_t slot, const uint8_t **image, uint32_t *length)
{
    if (st == NULL || st->cfg == NULL || image == NULL || length == NULL) {
        return RB_ERR_NULL;
    }
    if (slot > RB_KB_SLOT_B || !st->valid[slot]) {
        return RB_ERR_ARG;
    }
    *image = image_of(st, slot);
    *length = st->length[slot];
    return RB_OK;
}

uint32_t rb_kb_store_active_fingerprint(const rb_kb_store_t *st, uint32_t default_fp)
{
    if (st == NULL || st->active == RB_KB_SLOT_DEFAULT) {
        return default_fp;
    }
    return st->fingerprint[st->active];
}
