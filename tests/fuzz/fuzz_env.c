/*
 * fuzz_env.c - libFuzzer harness: the environment XML reader (host_sim/hs_env.c)
 * on arbitrary bytes, through hs_env_read_buffer.
 *
 * Invariants: every snapshot is delivered either good (count within the
 * KB limit, every value inside the documented ranges, a known class) or
 * bad (status not RB_OK, empty, so the caller's step is the safe stop);
 * every message names the file; the reader never reports success after
 * an error message.
 */
#include <string.h>

#include "fuzz_common.h"
#include "hs_diag.h"
#include "hs_env.h"
#include "rb_config.h"
#include "rb_fixed.h"

#define MAX_OBJ 64u

static const char *const k_classes[] = { "target", "obstacle" };
static const hs_classes_t k_cls = { k_classes, 2u, MAX_OBJ };
static char g_msg[1024];

static int on_env(void *ctx, const hs_env_t *env, rb_status_t st)
{
    uint32_t *n = ctx;
    (*n)++;
    if (st != RB_OK) {
        FZ_CHECK(env->count == 0u);
        FZ_CHECK(strncmp(g_msg, "fuzz.xml:", 9) == 0);
        FZ_CHECK(strstr(g_msg, ": error: ") != NULL);
        return 0;
    }
    FZ_CHECK(env->count <= MAX_OBJ);
    for (uint16_t i = 0; i < env->count; i++) {
        const hs_obj_t *o = &env->obj[i];
        FZ_CHECK(o->cls < 2u);
        FZ_CHECK(o->distance >= 0 && o->distance <= RB_CFG_MAX_DISTANCE_MM * RB_FIXED_ONE);
        FZ_CHECK(o->radius >= 0 && o->radius <= RB_CFG_MAX_DISTANCE_MM * RB_FIXED_ONE);
        FZ_CHECK(o->heading >= -RB_CFG_MAX_HEADING_DEG * RB_FIXED_ONE &&
                 o->heading <= RB_CFG_MAX_HEADING_DEG * RB_FIXED_ONE);
        FZ_CHECK(memchr(o->name, '\0', sizeof o->name) != NULL);
    }
    FZ_CHECK(!env->has_t || (env->t >= 0.0 && env->t <= 1.0e6));
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    uint32_t n = 0;
    hs_diag_capture(g_msg, sizeof g_msg);
    hs_diag_reset();
    rb_status_t st = hs_env_read_buffer("fuzz.xml", (const char *)data, size, &k_cls, on_env, &n);
    FZ_CHECK(st == RB_OK || st == RB_ERR_ARG);
    if (st == RB_OK)
        FZ_CHECK(hs_diag_count() == 0u && n > 0u);
    else
        FZ_CHECK(hs_diag_count() > 0u);
    return 0;
}
