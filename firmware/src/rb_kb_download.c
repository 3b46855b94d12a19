/*
 * rb_kb_download.c - CiA 302-3 program download objects over the knowledge
 * slots (rb_kb_download.h).
 */
#include "rb_kb_download.h"

#include <stddef.h>

static void outcome(rb_kb_download_t *dl, uint8_t code, rb_status_t st)
{
    dl->code = code;
    dl->status = (uint8_t)st;
}

rb_status_t rb_kb_download_init(rb_kb_download_t *dl, rb_kb_store_t *store, uint32_t default_fp)
{
    if (dl == NULL || store == NULL) {
        return RB_ERR_NULL;
    }
    *dl = (rb_kb_download_t){0};
    dl->store = store;
    dl->default_fp = default_fp;
    outcome(dl, store->active == RB_KB_SLOT_DEFAULT ? RB_KB_FLASH_NO_PROGRAM : RB_KB_FLASH_OK, RB_OK);
    return RB_OK;
}

uint32_t rb_kb_download_flash_status(const rb_kb_download_t *dl)
{
    return (uint32_t)dl->in_progress | ((uint32_t)dl->code << 1) | ((uint32_t)dl->status << 8) |
           ((uint32_t)dl->store->active << 16);
}

static int is_ours(uint16_t index)
{
    return index == RB_KB_OBJ_PROGRAM_DATA || index == RB_KB_OBJ_PROGRAM_CONTROL ||
           index == RB_KB_OBJ_SOFTWARE_ID || index == RB_KB_OBJ_FLASH_STATUS;
}

static uint32_t od_read(void *ctx, uint16_t index, uint8_t sub, uint32_t *value, uint8_t *size)
{
    rb_kb_download_t *dl = (rb_kb_download_t *)ctx;
    if (!is_ours(index)) {
        return RB_SDO_AB_NO_OBJECT;
    }
    if (sub == 0u) {
        *value = 1u; /* highest sub-index: one program */
        *size = 1u;
        return 0u;
    }
    if (sub != 1u) {
        return RB_SDO_AB_NO_SUB;
    }
    switch (index) {
    case RB_KB_OBJ_PROGRAM_CONTROL:
        *value = RB_KB_CTRL_START; /* the knowledge always runs */
        *size = 1u;
        return 0u;
    case RB_KB_OBJ_SOFTWARE_ID:
        *value = rb_kb_store_active_fingerprint(dl->store, dl->default_fp);
        *size = 4u;
        return 0u;
    case RB_KB_OBJ_FLASH_STATUS:
        *value = rb_kb_download_flash_status(dl);
        *size = 4u;
        return 0u;
    default:
        return RB_SDO_AB_WRITE_ONLY; /* program data */
    }
}

/* An rb_kb_store status as the SDO abort and the 0x1F57 code. */
static uint32_t store_abort(rb_kb_download_t *dl, rb_status_t st)
{
    switch (st) {
    case RB_OK:
        outcome(dl, RB_KB_FLASH_OK, st);
        return 0u;
    case RB_ERR_STATE:
        outcome(dl, RB_KB_FLASH_ROBOT, st);
        return RB_SDO_AB_INCOMPATIBLE;
    case RB_ERR_BUSY:
        outcome(dl, RB_KB_FLASH_BUSY, st);
        return RB_SDO_AB_DEVICE_STATE;
    case RB_ERR_ARG:
        outcome(dl, RB_KB_FLASH_ADDRESS, st);
        return RB_SDO_AB_TOO_LONG; /* past the slot or the announced length */
    case RB_ERR_IO:
    case RB_ERR_NULL:
        outcome(dl, RB_KB_FLASH_WRITE, st);
        return RB_SDO_AB_HARDWARE;
    default: /* the bind's refusal (RB_ERR_KB, RB_ERR_IMG_*): kept in bits 8..15 */
        if (st >= RB_ERR_IMG_MAX_CLASSES && st <= RB_ERR_IMG_MAX_STACK) {
            outcome(dl, RB_KB_FLASH_TOO_LARGE, st); /* a count above its maximum */
            return RB_KB_AB_TOO_LARGE;
        }
        outcome(dl, RB_KB_FLASH_FORMAT, st);
        return RB_SDO_AB_STORE;
    }
}

/* An erase now would stall the control loop of a driving robot. */
static int erase_would_stall(const rb_kb_download_t *dl, int erase_anyway)
{
    const rb_kb_store_t *st = dl->store;
    uint8_t free_slot = st->active == RB_KB_SLOT_A ? RB_KB_SLOT_B : RB_KB_SLOT_A;
    return st->cfg->flash->erase_stalls_cpu != 0u && dl->driving != 0u &&
           (erase_anyway || st->clean[free_slot] == 0u);
}

static uint32_t od_write_begin(void *ctx, uint16_t index, uint8_t sub, uint32_t size, uint32_t now_ms)
{
    rb_kb_download_t *dl = (rb_kb_download_t *)ctx;
    (void)now_ms;
    dl->index = 0u;
    if (!is_ours(index)) {
        return RB_SDO_AB_NO_OBJECT;
    }
    if (sub != 1u) {
        return sub == 0u ? RB_SDO_AB_READ_ONLY : RB_SDO_AB_NO_SUB;
    }
    if (index == RB_KB_OBJ_SOFTWARE_ID || index == RB_KB_OBJ_FLASH_STATUS) {
        return RB_SDO_AB_READ_ONLY;
    }
    if (index == RB_KB_OBJ_PROGRAM_CONTROL) {
        if (size > 4u) {
            return RB_SDO_AB_LENGTH;
        }
        dl->index = index;
        dl->sub = sub;
        dl->small_len = 0u;
        return 0u;
    }
    if (erase_would_stall(dl, 0)) {
        outcome(dl, RB_KB_FLASH_BUSY, RB_ERR_BUSY);
        dl->refused++;
        return RB_SDO_AB_DEVICE_STATE;
    }
    dl->in_progress = 1u;
    dl->index = index;
    dl->sub = sub;
    uint32_t ab = store_abort(dl, rb_kb_store_begin(dl->store, size));
    if (ab != 0u) {
        dl->in_progress = 0u;
        dl->index = 0u;
        dl->refused++;
    }
    return ab;
}

static uint32_t od_write_data(void *ctx, const uint8_t *data, uint8_t len)
{
    rb_kb_download_t *dl = (rb_kb_download_t *)ctx;
    if (dl->index == RB_KB_OBJ_PROGRAM_CONTROL) {
        for (uint8_t i = 0u; i < len; i++) {
            if (dl->small_len >= sizeof dl->small) {
                return RB_SDO_AB_LENGTH;
            }
            dl->small[dl->small_len] = data[i];
            dl->small_len++;
        }
        return 0u;
    }
    if (dl->index != RB_KB_OBJ_PROGRAM_DATA) {
        return RB_SDO_AB_GENERAL;
    }
    uint32_t ab = store_abort(dl, rb_kb_store_write(dl->store, data, len));
    if (ab != 0u) {
        dl->refused++;
        dl->in_progress = 0u;
    }
    return ab;
}

static uint32_t control(rb_kb_download_t *dl)
{
    if (dl->small_len != 1u) {
        return RB_SDO_AB_LENGTH; /* UNSIGNED8 */
    }
    switch (dl->small[0]) {
    case RB_KB_CTRL_START:
        return 0u;
    case RB_KB_CTRL_RESET:
        dl->reset_request = 1u;
        return 0u;
    case RB_KB_CTRL_CLEAR:
        if (erase_would_stall(dl, 1)) {
            return RB_SDO_AB_DEVICE_STATE;
        }
        return store_abort(dl, rb_kb_store_clear(dl->store));
    case RB_KB_CTRL_STOP:
        return RB_SDO_AB_LOCAL;
    default:
        return RB_SDO_AB_VALUE;
    }
}

static uint32_t od_write_end(void *ctx, uint32_t now_ms)
{
    rb_kb_download_t *dl = (rb_kb_download_t *)ctx;
    (void)now_ms;
    uint16_t index = dl->index;
    dl->index = 0u;
    if (index == RB_KB_OBJ_PROGRAM_CONTROL) {
        return control(dl);
    }
    if (index != RB_KB_OBJ_PROGRAM_DATA) {
        return RB_SDO_AB_GENERAL;
    }
    uint32_t ab = store_abort(dl, rb_kb_store_finish(dl->store));
    dl->in_progress = 0u;
    if (ab == RB_SDO_AB_TOO_LONG) {
        ab = RB_SDO_AB_LENGTH; /* finish's RB_ERR_ARG: empty, or not the announced length */
    }
    if (ab != 0u) {
        dl->refused++;
    }
    return ab;
}

static void od_write_abort(void *ctx)
{
    rb_kb_download_t *dl = (rb_kb_download_t *)ctx;
    if (dl->index == RB_KB_OBJ_PROGRAM_DATA) {
        rb_kb_store_cancel(dl->store);
        dl->in_progress = 0u;
        dl->refused++;
    }
    dl->index = 0u;
}

void rb_kb_download_od(rb_kb_download_t *dl, rb_co_od_t *od)
{
    od->ctx = dl;
    od->read = od_read;
    od->write_begin = od_write_begin;
    od->write_data = od_write_data;
    od->write_end = od_write_end;
    od->write_abort = od_write_abort;
}

rb_status_t rb_kb_download_boundary(rb_kb_download_t *dl, uint8_t *slot)
{
    if (dl == NULL || slot == NULL) {
        return RB_ERR_NULL;
    }
    uint8_t taken = RB_KB_SLOT_DEFAULT;
    rb_status_t st = rb_kb_store_take(dl->store, &taken);
    if (st == RB_OK) {
        dl->activations++;
        dl->reset_request = 0u;
        *slot = taken;
        return RB_OK;
    }
    if (dl->reset_request) {
        dl->reset_request = 0u;
        *slot = dl->store->active;
        return RB_OK;
    }
    return RB_NO_DATA;
}
