/*
 * fuzz_engine.c - libFuzzer harness: rb_engine_step on arbitrary snapshots
 * (any count, including RB_KB_MAX_OBJECTS + 1 and 65535, any class, any
 * int32 distance / heading / radius), several steps in a row so that the
 * hysteresis state is exercised too.
 *
 * Invariants: a count above RB_KB_MAX_OBJECTS is RB_ERR_TOO_MANY_OBJECTS;
 * a snapshot whose every value is inside the documented limits is never
 * rejected (RB_OK or RB_DEFAULTED); on any error every output holds its KB
 * default (the safe stop), no behaviour is active and the hysteresis state
 * is unchanged; a good result has every non-circular output inside its
 * domain and every activation within [0, 1].
 */
#include <string.h>

#include "fuzz_common.h"
#include "rb_config.h"
#include "rb_engine.h"

#define MAXD ((int32_t)RB_CFG_MAX_DISTANCE_MM * RB_FIXED_ONE)
#define MAXH ((int32_t)RB_CFG_MAX_HEADING_DEG * RB_FIXED_ONE)

static rb_engine_t g_eng;
static rb_snapshot_t g_snap;
static rb_output_t g_out;

static int32_t in_range(uint32_t raw, int32_t lo, int32_t hi)
{
    uint32_t span = (uint32_t)(hi - lo) + 1u;
    return lo + (int32_t)(raw % span);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in_t in = { data, size, 0 };
    FZ_CHECK(rb_engine_init(&g_eng, &rb_kb) == RB_OK);
    for (unsigned step = 0; step < 8u && fz_more(&in); step++) {
        uint8_t mode = fz_u8(&in);
        memset(&g_snap, 0, sizeof g_snap);
        uint16_t count;
        switch (mode & 3u) {
        case 0: count = fz_u16(&in); break;                            /* anything */
        case 1: count = (uint16_t)(RB_KB_MAX_OBJECTS + 1u); break;      /* one too many */
        default: count = (uint16_t)(fz_u8(&in) % (RB_KB_MAX_OBJECTS + 1u)); break;
        }
        g_snap.count = count;
        g_snap.seq = step;
        int valid = count <= RB_KB_MAX_OBJECTS;
        for (uint16_t k = 0; k < count && k < RB_KB_MAX_OBJECTS; k++) {
            rb_object_t *o = &g_snap.obj[k];
            uint8_t cls = fz_u8(&in);
            uint32_t d = fz_u32(&in), h = fz_u32(&in), r = fz_u32(&in);
            if (mode & 4u) { /* raw: out-of-range values, bad classes */
                o->cls = cls;
                o->distance = (int32_t)d;
                o->heading = (int32_t)h;
                o->radius = (int32_t)r;
            } else {         /* inside every limit */
                o->cls = (uint8_t)(cls % RB_KB_N_CLASSES);
                o->distance = in_range(d, 0, (mode & 8u) ? MAXD : 40000);
                o->heading = in_range(h, -MAXH, MAXH);
                o->radius = in_range(r, 0, (mode & 8u) ? MAXD : 8000);
            }
            if (o->cls >= RB_KB_N_CLASSES || o->distance < 0 || o->distance > MAXD || o->radius < 0 ||
                o->radius > MAXD || o->heading < -MAXH || o->heading > MAXH)
                valid = 0;
        }
        uint8_t before[RB_KB_N_BEHAVIOURS];
        memcpy(before, g_eng.active, sizeof before);
        memset(&g_out, 0xA5, sizeof g_out);
        rb_status_t st = rb_engine_step(&g_eng, &g_snap, &g_out);
        if (count > RB_KB_MAX_OBJECTS)
            FZ_CHECK(st == RB_ERR_TOO_MANY_OBJECTS);
        if (valid)
            FZ_CHECK(st == RB_OK || st == RB_DEFAULTED);
        if (st != RB_OK && st != RB_DEFAULTED) {
            FZ_CHECK(st == RB_ERR_TOO_MANY_OBJECTS || st == RB_ERR_BAD_CLASS || st == RB_ERR_RANGE);
            FZ_CHECK(!valid);
            for (uint16_t o = 0; o < RB_KB_N_OUTPUTS; o++) {
                FZ_CHECK(g_out.value[o] == rb_kb.outvars[o].default_value);
                FZ_CHECK(g_out.out_status[o] == RB_OUT_DEFAULT);
            }
            for (uint16_t b = 0; b < RB_KB_N_BEHAVIOURS; b++)
                FZ_CHECK(g_out.active[b] == 0u);
            FZ_CHECK(memcmp(before, g_eng.active, sizeof before) == 0);
            continue;
        }
        for (uint16_t o = 0; o < RB_KB_N_OUTPUTS; o++) {
            const rb_outvar_t *ov = &rb_kb.outvars[o];
            FZ_CHECK(g_out.out_status[o] == RB_OUT_FIRED || g_out.out_status[o] == RB_OUT_DEFAULT);
            if (g_out.out_status[o] == RB_OUT_DEFAULT)
                FZ_CHECK(g_out.value[o] == ov->default_value);
            if (!ov->circular)
                FZ_CHECK(g_out.value[o] >= ov->min && g_out.value[o] <= ov->max);
        }
        for (uint16_t b = 0; b < RB_KB_N_BEHAVIOURS; b++) {
            FZ_CHECK(g_out.activation[b] <= RB_Q15_ONE);
            FZ_CHECK(g_out.active[b] <= 1u);
        }
        FZ_CHECK(g_out.rules_evaluated <= RB_KB_N_RULES);
    }
    return 0;
}
