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
    b->loaded = RB_KB_SLOT_DEFAULT;
    b->last = RB_OK;
    return RB_OK;
}

/* Bind and compare the robot: RB_OK and *img, or the refusal. */
static rb_status_t check(rb_kb_binder_t *b, const uint8_t *image, uint32_t length, rb_kb_image_t *img)
{
    rb_kb_image_t mine; /* the running robot, for the comparison */
    rb_status_t st = rb_kb_bind(image, length, img);
    if (st == RB_OK) {
        mine = (rb_kb_image_t){0};
        mine.robot = b->robot;
        if (!rb_kb_image_same_robot(&mine, img)) {
            st = RB_ERR_STATE;
        }
    }
    if (st != RB_OK) {
        b->last = st;
    }
    return st;
}

rb_status_t rb_kb_binder_bind(void *ctx, uint8_t slot, const uint8_t *image, uint32_t length,
                              uint32_t *fingerprint)
{
    rb_kb_binder_t *b = (rb_kb_binder_t *)ctx;
    if (b == NULL || fingerprint == NULL || slot > RB_KB_SLOT_B) {
        return RB_ERR_NULL;
    }
    rb_kb_image_t img; /* on the stack: the slot is only checked here */
    rb_status_t st = check(b, image, length, &img);
    if (st == RB_OK) {
        *fingerprint = img.fingerprint;
    }
    return st;
}

const rb_kb_t *rb_kb_binder_activate(rb_kb_binder_t *b, const rb_kb_store_t *store, uint8_t slot,
                                     const rb_kb_t *default_kb)
{
    if (b == NULL || store == NULL || slot == RB_KB_SLOT_DEFAULT) {
        return default_kb;
    }
    const uint8_t *image = NULL;
    uint32_t length = 0u;
    rb_kb_image_t img;
    if (rb_kb_store_image(store, slot, &image, &length) != RB_OK || check(b, image, length, &img) != RB_OK) {
        return NULL;
    }
    b->kb = img.kb;
    b->loaded = slot;
    return &b->kb;
}
