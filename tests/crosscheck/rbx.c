/*
 * rbx.c - rbx.h over rb_engine_step for the tables in -I<gen dir>.
 */
#include "rbx.h"

#include <stddef.h>

#include "rb_engine.h"

static rb_engine_t eng;
static rb_snapshot_t snap;
static rb_output_t out;

int rbx_init(void)
{
    return rb_engine_init(&eng, &rb_kb) == RB_OK ? 0 : 1;
}

int rbx_n_outputs(void) { return RB_KB_N_OUTPUTS; }

int rbx_max_objects(void) { return RB_KB_MAX_OBJECTS; }

int rbx_step(const rbx_obj_t *objs, int n, int32_t *values, uint8_t *fired, uint16_t *rules_evaluated)
{
    if (objs == NULL || values == NULL || fired == NULL || n < 0 || n > RB_KB_MAX_OBJECTS) {
        return (int)RB_ERR_ARG;
    }
    snap.count = (uint16_t)n;
    for (int k = 0; k < n; k++) {
        snap.obj[k].cls = objs[k].cls;
        snap.obj[k].distance = objs[k].distance;
        snap.obj[k].heading = objs[k].heading;
        snap.obj[k].radius = objs[k].radius;
    }
    (void)rb_engine_reset(&eng);
    rb_status_t st = rb_engine_step(&eng, &snap, &out);
    for (int o = 0; o < RB_KB_N_OUTPUTS; o++) {
        values[o] = out.value[o];
        fired[o] = out.out_status[o] == RB_OUT_FIRED ? 1u : 0u;
    }
    if (rules_evaluated != NULL) {
        *rules_evaluated = out.rules_evaluated;
    }
    return (int)st;
}

int rbx_role_speed(void)
{
    return rb_kb.role_speed == RB_NO_ROLE ? -1 : (int)rb_kb.role_speed;
}

int rbx_role_direction(void)
{
    return rb_kb.role_direction == RB_NO_ROLE ? -1 : (int)rb_kb.role_direction;
}
