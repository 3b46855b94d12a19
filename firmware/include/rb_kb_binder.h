/*
 * rb_kb_binder.h - the bind callback of the knowledge slots
 * (rb_kb_store_cfg_t.bind) over rb_kb_bind (rb_kb_image.h): an image in a
 * slot counts only if it binds and describes the robot this controller
 * drives (rb_kb_image_same_robot against the compiled-in description: a
 * different robot needs a reflash, issue 18).
 *
 * Only the tables (rb_kb_t, 132 bytes on Cortex-M4) are kept per slot, not
 * the whole rb_kb_image_t: the board has 8 KiB of RAM.
 */
#ifndef RB_KB_BINDER_H
#define RB_KB_BINDER_H

#include <stdint.h>
#include "rb_engine.h"
#include "rb_robot.h"
#include "rb_status.h"

typedef struct {
    const rb_robot_t *robot;  /* the robot this controller drives */
    rb_kb_t kb[2];            /* tables of each bound slot (valid while the slot is) */
    rb_status_t last;         /* why the last image was refused: RB_ERR_IMG_*, RB_ERR_STATE */
} rb_kb_binder_t;

/* RB_OK; RB_ERR_NULL. */
rb_status_t rb_kb_binder_init(rb_kb_binder_t *b, const rb_robot_t *robot);

/* rb_kb_store_cfg_t.bind (ctx = the binder): RB_OK; the rb_kb_bind
 * refusal (RB_ERR_IMG_*); RB_ERR_STATE for another robot's image. */
rb_status_t rb_kb_binder_bind(void *ctx, uint8_t slot, const uint8_t *image, uint32_t length,
                              uint32_t *fingerprint);

/* The tables to run for a slot (rb_kb_store_take): RB_KB_SLOT_DEFAULT
 * gives default_kb. */
const rb_kb_t *rb_kb_binder_kb(const rb_kb_binder_t *b, uint8_t slot, const rb_kb_t *default_kb);

#endif /* RB_KB_BINDER_H */
