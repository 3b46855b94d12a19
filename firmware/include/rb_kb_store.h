/*
 * rb_kb_store.h - two flash slots for knowledge images (issue 18 part 3):
 * which one the engine runs, and how a new image gets into the other one
 * without ever putting the running knowledge at risk.
 *
 * Layout: the flash port's area holds slot A at offset 0 and slot B at
 * cfg->slot_size. Each slot is
 *     [record, RB_KB_SLOT_RECORD bytes][image, up to slot_size - RB_KB_SLOT_RECORD]
 * The record (little-endian: magic "RBKS", sequence number, image length,
 * CRC-16/CCITT of those 12 bytes) is programmed last, after the whole image
 * has been programmed, read back and bound. Until its last byte is in, the
 * slot does not count: a power cut at any byte leaves the old knowledge the
 * newest valid one (docs/knowledge-download.md, "Power cuts").
 *
 * Boot (rb_kb_store_init): of the slots whose record is whole and whose
 * image binds, the one with the newest sequence number (wrap-safe) is
 * active; with none, the compiled-in default (RB_KB_SLOT_DEFAULT). A write
 * always goes to a slot that is neither active nor awaiting activation, so
 * the image the engine reads in place is never erased under it.
 *
 * Activation (rb_kb_store_take) is the app's call, between two control
 * steps: a committed image becomes the active one only then.
 *
 * Portable: no OS, no heap, no float; the flash is reached only through
 * rb_flash_port_t, the image format only through the bind callback.
 */
#ifndef RB_KB_STORE_H
#define RB_KB_STORE_H

#include <stdint.h>
#include "rb_flash_port.h"
#include "rb_status.h"

#define RB_KB_SLOT_A 0u
#define RB_KB_SLOT_B 1u
#define RB_KB_SLOT_DEFAULT 0xFFu      /* the compiled-in knowledge */
#define RB_KB_SLOT_RECORD 32u         /* bytes before the image: its start stays 32-byte aligned */
#define RB_KB_SLOT_MAGIC 0x534B4252u  /* "RBKS" little-endian */
#define RB_KB_STORE_PROG_MAX 8u       /* largest prog_size a port may have */

typedef struct {
    const rb_flash_port_t *flash;
    uint32_t slot_size;   /* bytes per slot: a multiple of flash->sector_size, 2 slots fit */
    /* Bind the image of a slot in place (it stays mapped while active).
     * RB_OK with *fingerprint set; RB_ERR_STATE: a valid image of a
     * different robot description (a different robot needs a reflash);
     * any other status: not a valid image (RB_ERR_KB, rb_kb_bind's
     * RB_ERR_IMG_*), passed on by rb_kb_store_finish. The callback keeps
     * whatever it bound, per slot (rb_kb_binder.h): the app runs it once
     * rb_kb_store_take hands over that slot. */
    rb_status_t (*bind)(void *ctx, uint8_t slot, const uint8_t *image, uint32_t length,
                        uint32_t *fingerprint);
    void *bind_ctx;
} rb_kb_store_cfg_t;

typedef struct {
    const rb_kb_store_cfg_t *cfg;
    uint8_t active;        /* RB_KB_SLOT_A, _B or _DEFAULT */
    uint8_t pending;       /* committed, awaiting rb_kb_store_take; RB_KB_SLOT_DEFAULT: none */
    uint8_t target;        /* slot being written; RB_KB_SLOT_DEFAULT: no write open */
    uint8_t buf_len;       /* bytes waiting in buf for a whole program unit */
    uint8_t clean[2];      /* 1: slot known erased since the last write */
    uint8_t valid[2];      /* 1: whole record and the image bound */
    uint32_t seq[2];       /* sequence number of each valid slot */
    uint32_t fingerprint[2];
    uint32_t length[2];    /* image length of each valid slot */
    uint32_t active_seq;   /* 0 for the default */
    uint32_t expect;       /* announced image length, 0: not announced */
    uint32_t written;      /* image bytes accepted so far (programmed or in buf) */
    uint8_t buf[RB_KB_STORE_PROG_MAX];
} rb_kb_store_t;

/*
 * Check the config and pick the boot slot (newest that binds, else the
 * default). RB_OK; RB_ERR_NULL; RB_ERR_ARG for a geometry that does not
 * fit (slot_size not a multiple of the sector, two slots past the area,
 * prog_size not 1/2/4/8); RB_ERR_IO if a record cannot be read.
 */
rb_status_t rb_kb_store_init(rb_kb_store_t *st, const rb_kb_store_cfg_t *cfg);

/* Erase the slot the next write goes to (CiA 302-3 "clear program").
 * RB_OK, RB_ERR_BUSY (an activation is pending), RB_ERR_IO. */
rb_status_t rb_kb_store_clear(rb_kb_store_t *st);

/*
 * Open a write of an image of `length` bytes (0: not known yet) into the
 * free slot, erasing it first unless it is known clean. RB_OK;
 * RB_ERR_BUSY while an activation is pending; RB_ERR_ARG if length does
 * not fit the slot; RB_ERR_IO for a flash failure. An open write is
 * cancelled first.
 */
rb_status_t rb_kb_store_begin(rb_kb_store_t *st, uint32_t length);

/* Append image bytes. RB_OK; RB_ERR_STATE (no write open); RB_ERR_ARG
 * (past the announced length or the slot); RB_ERR_IO. Any error cancels. */
rb_status_t rb_kb_store_write(rb_kb_store_t *st, const uint8_t *data, uint32_t len);

/*
 * Close the write: program the last unit, bind the image as it reads back
 * from flash, then program the record with the next sequence number. RB_OK:
 * committed, pending activation. The bind's refusal (bad image),
 * RB_ERR_STATE (a different robot, or no write open), RB_ERR_ARG (length differs from the
 * announced one), RB_ERR_IO (flash): nothing committed, the active slot
 * and the old knowledge untouched.
 */
rb_status_t rb_kb_store_finish(rb_kb_store_t *st);

/* Forget an open write (abort, timeout). The slot is left dirty. */
void rb_kb_store_cancel(rb_kb_store_t *st);

/* Between two control steps: RB_OK and *slot when a committed image is to
 * become active now (it is the active one from here on); RB_NO_DATA. */
rb_status_t rb_kb_store_take(rb_kb_store_t *st, uint8_t *slot);

/* The image of a valid slot, as mapped. RB_OK; RB_ERR_ARG (not valid). */
rb_status_t rb_kb_store_image(const rb_kb_store_t *st, uint8_t slot, const uint8_t **image, uint32_t *length);

/* Fingerprint of the active slot; the default's is the caller's. */
uint32_t rb_kb_store_active_fingerprint(const rb_kb_store_t *st, uint32_t default_fp);

#endif /* RB_KB_STORE_H */
