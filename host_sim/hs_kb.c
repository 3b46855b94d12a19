/* hs_kb.c - see hs_kb.h. */
#include "hs_kb.h"

#include <stdio.h>
#include <string.h>

#include "hs_diag.h"

#if RB_CFG_MAX_OBJECTS > HS_MAX_OBJECTS
#error "RB_CFG_MAX_OBJECTS is above the objects per snapshot host_sim holds (HS_MAX_OBJECTS)"
#endif
#if RB_CFG_MAX_CLASSES > HS_MAX_CLASSES
#error "RB_CFG_MAX_CLASSES is above the object classes host_sim holds (HS_MAX_CLASSES)"
#endif

static rb_kb_image_t g_img;
static uint8_t g_bound;              /* g_img holds a bound image (default or --kb) */
static char g_fp_hex[2u * RB_KB_IMAGE_HASH_LEN + 1u];

static rb_kb_names_t g_names;        /* of g_img (rb_kb_image_names) */
static hs_classes_t g_classes = { g_names.cls, RB_KB_N_CLASSES, RB_KB_MAX_OBJECTS }; /* set by after_bind */

static void after_bind(void)
{
    static const char hex[] = "0123456789abcdef";
    for (uint32_t i = 0; i < RB_KB_IMAGE_HASH_LEN; i++) {
        uint8_t b = g_img.header != NULL ? g_img.header->hash[i] : 0u;
        g_fp_hex[2u * i] = hex[b >> 4];
        g_fp_hex[2u * i + 1u] = hex[b & 15u];
    }
    g_fp_hex[2u * RB_KB_IMAGE_HASH_LEN] = '\0';
    if (rb_kb_image_names(&g_img, &g_names) != RB_OK)
        memset(&g_names, 0, sizeof g_names); /* nothing bound: no names */
    g_classes.n = g_img.kb.n_classes;
    g_classes.max_objects = g_img.kb.max_objects;
    g_bound = 1u;
}

const rb_kb_image_t *hs_kb_image(void)
{
    if (!g_bound) {
        (void)rb_kb_bind(rb_kb_default_image, rb_kb_default_image_len, &g_img); /* zeroed if refused */
        after_bind();
    }
    return &g_img;
}

const rb_kb_names_t *hs_kb_names(void)
{
    (void)hs_kb_image();
    return &g_names;
}

const hs_classes_t *hs_kb_class_set(void)
{
    (void)hs_kb_image();
    return &g_classes;
}

const rb_kb_t *hs_kb_tables(void)
{
    return &hs_kb_image()->kb;
}

const rb_robot_t *hs_kb_robot(void)
{
    return hs_kb_image()->robot;
}

const char *hs_kb_fingerprint(void)
{
    (void)hs_kb_image();
    return g_fp_hex;
}

rb_status_t hs_kb_use(const uint8_t *image, uint32_t len, const char *what)
{
    rb_kb_image_t img;
    rb_status_t st = rb_kb_bind(image, len, &img);
    if (st == RB_OK && img.robot == NULL)
        st = RB_ERR_IMG_ROBOT;
    if (st != RB_OK) {
        if (st == RB_ERR_IMG_ROBOT && img.robot == NULL && img.header != NULL)
            hs_diag_error(what, 0, "the knowledge image has no robot description: robutt-sim drives a robot");
        else if (rb_engine_maximum(st) != 0u)
            hs_diag_error(what, 0, "not a usable knowledge image: %s (%u in this robutt-sim)", rb_kb_image_strerror(st),
                          (unsigned)rb_engine_maximum(st));
        else
            hs_diag_error(what, 0, "not a usable knowledge image: %s", rb_kb_image_strerror(st));
        return st;
    }
    g_img = img;
    after_bind();
    return RB_OK;
}

rb_status_t hs_kb_snapshot(const hs_env_t *env, uint32_t seq, rb_snapshot_t *snap)
{
    const rb_kb_t *kb = hs_kb_tables();
    memset(snap, 0, sizeof *snap);
    snap->seq = seq;
    if (env->count > kb->max_objects)
        return RB_ERR_TOO_MANY_OBJECTS;
    for (uint16_t i = 0; i < env->count; i++) {
        const hs_obj_t *o = &env->obj[i];
        if (o->cls >= kb->n_classes)
            return RB_ERR_BAD_CLASS;
        snap->obj[i].cls = o->cls;
        snap->obj[i].distance = o->distance;
        snap->obj[i].heading = o->heading;
        snap->obj[i].radius = o->radius;
    }
    snap->count = env->count;
    return RB_OK;
}

void hs_kb_safe_output(rb_output_t *out)
{
    const rb_kb_t *kb = hs_kb_tables();
    memset(out, 0, sizeof *out);
    for (uint16_t i = 0; i < kb->n_outvars; i++) {
        out->value[i] = kb->outvars != NULL ? kb->outvars[i].default_value : 0;
        out->out_status[i] = RB_OUT_DEFAULT;
    }
}

int32_t hs_kb_role(const rb_output_t *out, uint8_t role)
{
    return rb_output_role(hs_kb_tables(), out, role);
}

void hs_kb_role_set(rb_output_t *out, uint8_t role, int32_t value)
{
    if (role < hs_kb_tables()->n_outvars)
        out->value[role] = value;
}
