/* hs_kb.c - see hs_kb.h. */
#include "hs_kb.h"

#include <string.h>

const char *const hs_kb_class_names[RB_KB_N_CLASSES] = RB_KB_CLASS_NAMES;
const char *const hs_kb_out_names[RB_KB_N_OUTPUTS] = RB_KB_OUT_NAMES;
const char *const hs_kb_behaviour_names[RB_KB_N_BEHAVIOURS] = RB_KB_BEHAVIOUR_NAMES;
const char *const hs_kb_set_names[RB_KB_N_MFS] = RB_KB_SET_NAMES;
const hs_classes_t hs_kb_classes = { hs_kb_class_names, RB_KB_N_CLASSES, RB_KB_MAX_OBJECTS };

#if RB_KB_MAX_OBJECTS > HS_MAX_OBJECTS
#error "this knowledge base takes more objects per snapshot than host_sim holds (HS_MAX_OBJECTS)"
#endif
#if RB_KB_N_CLASSES > HS_MAX_CLASSES
#error "this knowledge base has more object classes than host_sim holds (HS_MAX_CLASSES)"
#endif

rb_status_t hs_kb_snapshot(const hs_env_t *env, uint32_t seq, rb_snapshot_t *snap)
{
    memset(snap, 0, sizeof *snap);
    snap->seq = seq;
    if (env->count > RB_KB_MAX_OBJECTS)
        return RB_ERR_TOO_MANY_OBJECTS;
    for (uint16_t i = 0; i < env->count; i++) {
        const hs_obj_t *o = &env->obj[i];
        if (o->cls >= RB_KB_N_CLASSES)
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
    memset(out, 0, sizeof *out);
    for (uint16_t i = 0; i < RB_KB_N_OUTPUTS; i++) {
        out->value[i] = rb_kb.outvars[i].default_value;
        out->out_status[i] = RB_OUT_DEFAULT;
    }
}
