/*
 * rb_kb_binder.h - the bind callback of the knowledge slots
 * (rb_kb_store_cfg_t.bind) over rb_kb_bind (rb_kb_image.h): an image in a
 * slot counts only if it binds and describes the robot this controller
 * drives (rb_kb_image_same_robot against the compiled-in description: a
 * different robot needs a reflash, issue 18).
 *
 * RAM (the board has 8 KiB): the callback only checks; the tables of the
 * slot the engine runs (one rb_kb_t, 132 bytes on Cortex-M4, not a whole
 * rb_kb_image_t) are bound again when that slot is activated
 * (rb_kb_binder_activate: one more rb_kb_bind, ~1.1 ms on the M4, once per
 * download and at boot).
 */
#ifndef RB_KB_BINDER_H
#define RB_KB_BINDER_H

#include <stdint.h>
#include "rb_engine.h"
#include "rb_kb_store.h"
#include "rb_robot.h"
#include "rb_status.h"

typedef struct {
    const rb_robot_t *robot;  /* the robot this controller drives */
    rb_kb_t kb;               /* the tables of slot `loaded` */
    uint8_t loaded;           /* RB_KB_SLOT_A / _B, or RB_KB_SLOT_DEFAULT: kb unused */
    uint8_t reserved[3];
    rb_status_t last;         /* why the last image was refused: RB_ERR_IMG_*, RB_ERR_STATE */
} rb_kb_binder_t;

/* RB_OK; RB_ERR_NULL. */
rb_status_t rb_kb_binder_init(rb_kb_binder_t *b, const rb_robot_t *robot);

/* rb_kb_store_cfg_t.bind (ctx = the binder): RB_OK; the rb_kb_bind
 * refusal (RB_ERR_IMG_*); RB_ERR_STATE for another robot's image. */
rb_status_t rb_kb_binder_bind(void *ctx, uint8_t slot, const uint8_t *image, uint32_t length,
                              uint32_t *fingerprint);

/* The tables to run for a slot (the store's active one, at boot or after
 * rb_kb_store_take): default_kb for RB_KB_SLOT_DEFAULT, else the slot's
 * image bound again into b->kb. NULL if it no longer binds (b->kb is then
 * unchanged). Call it only between two steps: b->kb changes under the
 * engine, which must be initialised on the result at once. */
const rb_kb_t *rb_kb_binder_activate(rb_kb_binder_t *b, const rb_kb_store_t *store, uint8_t slot,
                                     const rb_kb_t *default_kb);

#endif /* RB_KB_BINDER_H */
