/*
 * rb_kb_binder.c - binding slot images for the knowledge store
 * (rb_kb_binder.h).
 */
#include "rb_kb_binder.h"

#include <stddef.h>

#include "rb_kb_image.h"
#include "rb_kb_store.h"

rb_status_t rb_kb_binder_init(rb_kb_binder_t *b, const rb_robot_t *robot)
{
    if (b == NULL || robot == NULL) {
        return RB_ERR_NULL;
    }
    *b = (rb_kb_binder_t){0};
    b->robot = robot;
    b->last = RB_OK;
    return RB_OK;
}

rb_status_t rb_kb_binder_bind(void *ctx, uint8_t slot, const uint8_t *image, uint32_t length,
                              uint32_t *fingerprint)
{
    rb_kb_binder_t *b = (rb_kb_binder_t *)ctx;
    if (b == NULL || fingerprint == NULL || slot > RB_KB_SLOT_B) {
        return RB_ERR_NULL;
    }
    rb_kb_image_t img;   /* on the stack: only its tables are kept */
    rb_kb_image_t mine;  /* the running robot, for the comparison */
    rb_status_t st = rb_kb_bind(image, length, &img);
    if (st == RB_OK) {
        mine = (rb_kb_image_t){0};
        mine.robot = b->robot;
        if (!rb_kb_image_same_robot(&mine, &img)) {
            st = RB_ERR_STATE;
        }
    }
    if (st != RB_OK) {
        b->last = st;
        return st;
    }
    b->kb[slot] = img.kb;
    *fingerprint = img.fingerprint;
    return RB_OK;
}

const rb_kb_t *rb_kb_binder_kb(const rb_kb_binder_t *b, uint8_t slot, const rb_kb_t *default_kb)
{
    if (b == NULL || slot > RB_KB_SLOT_B) {
        return default_kb;
    }
    return &b->kb[slot];
}
