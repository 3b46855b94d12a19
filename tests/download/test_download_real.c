/*
 * test_download_real.c - the download path with real knowledge images
 * (robutt-gen pack) and the real bind (rb_kb_binder.c over rb_kb_bind),
 * frame by frame through the CAN port (rig.h):
 *   argv[1]  kb-slow.rbk    MARMOT with every "fast" rule made "slow"
 *                           (same robot, another knowledge base)
 *   argv[2]  kb-robot2.rbk  MARMOT with centre_distance 210 mm, not 200:
 *                           another robot description
 *   argv[3]  kb-fewer.rbk   MARMOT without its first rule: another shape
 *                           (240 rules), within the board's maxima
 *   argv[4]  kb-more.rbk    MARMOT with its first rule twice: 242 rules, one
 *                           above RB_CFG_MAX_RULES (the board's: MARMOT's 241)
 * The default knowledge is the compiled-in build/gen tables.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "rb_engine.h"
#include "rb_kb_binder.h"
#include "rb_kb_image.h"
#include "rig.h"
#include "robutt_kb.h"
#include "robutt_robot.h"

#define IMG_MAX 65536u

static const char *g_paths[4];
static uint8_t g_slow[IMG_MAX];
static uint32_t g_slow_len;
static uint8_t g_robot2[IMG_MAX];
static uint32_t g_robot2_len;
static uint8_t g_bad[IMG_MAX];
static uint8_t g_fewer[IMG_MAX];
static uint32_t g_fewer_len;
static uint8_t g_more[IMG_MAX];
static uint32_t g_more_len;
static rig_t g_rig;
static rb_kb_binder_t g_binder;

static uint32_t load(const char *path, uint8_t *buf)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    size_t n = fread(buf, 1, IMG_MAX, f);
    assert_true(feof(f));
    fclose(f);
    assert_true(n > 96u);
    return (uint32_t)n;
}

static int setup(void **state)
{
    (void)state;
    g_slow_len = load(g_paths[0], g_slow);
    g_robot2_len = load(g_paths[1], g_robot2);
    g_fewer_len = load(g_paths[2], g_fewer);
    g_more_len = load(g_paths[3], g_more);
    return 0;
}

static rig_t *fresh(void)
{
    rig_t *r = &g_rig;
    assert_int_equal(rb_kb_binder_init(&g_binder, &rb_robot), RB_OK);
    r->bind = rb_kb_binder_bind;
    r->bind_ctx = &g_binder;
    r->slot_size = FAKE_FLASH_SIZE / 2u;
    r->default_fp = rb_kb.fingerprint;
    rig_fresh(r, 4u);
    return r;
}

/* The crisp speed with the target 3 m straight ahead and nothing else:
 * reach_target's t_far rules decide it. */
static int32_t speed_far_ahead(const rb_kb_t *kb)
{
    static rb_engine_t eng;
    rb_snapshot_t snap;
    rb_output_t out;
    memset(&snap, 0, sizeof snap);
    snap.count = 1u;
    snap.obj[0].cls = RB_KB_CLASS_TARGET;
    snap.obj[0].distance = 3000 * 16;
    snap.obj[0].heading = 0;
    assert_int_equal(rb_engine_init(&eng, kb), RB_OK);
    rb_status_t st = rb_engine_step(&eng, &snap, &out);
    assert_true(st == RB_OK || st == RB_DEFAULTED);
    return out.value[RB_KB_OUT_SPEED];
}

static void test_other_knowledge_runs_after_boundary(void **state)
{
    (void)state;
    rig_t *r = fresh();
    uint32_t want = get32(&g_slow[24]); /* header fingerprint */
    assert_int_not_equal(want, rb_kb.fingerprint);
    assert_int_equal(read_u32(r, 0x1F56u), rb_kb.fingerprint);
    blk_opts_t o = { 0 };
    assert_int_equal(blk_download(r, g_slow, g_slow_len, &o), 0u);
    assert_int_equal(read_u32(r, 0x1F56u), rb_kb.fingerprint); /* not before the boundary */
    uint8_t slot = boundary(r);
    assert_int_equal(slot, RB_KB_SLOT_A);
    assert_int_equal(read_u32(r, 0x1F56u), want);
    const rb_kb_t *kb = rb_kb_binder_activate(&g_binder, &r->store, slot, &rb_kb);
    assert_non_null(kb);
    assert_int_equal(kb->fingerprint, want);
    /* the tables are read in place, in slot A of the flash */
    assert_true((const uint8_t *)kb->invars > r->ff.mem && (const uint8_t *)kb->invars < r->ff.mem + r->slot_size);
    /* and they drive differently: fast (default) against slow (downloaded) */
    int32_t v_default = speed_far_ahead(&rb_kb);
    int32_t v_slow = speed_far_ahead(kb);
    assert_true(v_slow < v_default);
    /* the same knowledge after a reboot */
    rig_boot(r);
    assert_int_equal(r->store.active, RB_KB_SLOT_A);
    assert_int_equal(read_u32(r, 0x1F56u), want);
    assert_int_equal(speed_far_ahead(rb_kb_binder_activate(&g_binder, &r->store, RB_KB_SLOT_A, &rb_kb)), v_slow);
}

static void test_corrupted_image_refused(void **state)
{
    (void)state;
    rig_t *r = fresh();
    memcpy(g_bad, g_slow, g_slow_len);
    g_bad[g_slow_len / 2u] ^= 0x40u; /* one bit, in the tables */
    assert_int_equal(seg_download(r, g_bad, g_slow_len, 0u), RB_SDO_AB_STORE);
    uint32_t fs = read_u32(r, 0x1F57u);
    assert_int_equal((fs >> 1) & 0x7Fu, RB_KB_FLASH_FORMAT);
    assert_int_equal((fs >> 8) & 0xFFu, RB_ERR_IMG_CRC);
    assert_int_equal(boundary(r), 0xEEu);
    assert_int_equal(read_u32(r, 0x1F56u), rb_kb.fingerprint);
    /* an image 100 bytes short (the client announces what it sends) */
    blk_opts_t o = { 0 };
    assert_int_equal(blk_download(r, g_slow, g_slow_len - 100u, &o), RB_SDO_AB_STORE);
    assert_int_equal((read_u32(r, 0x1F57u) >> 8) & 0xFFu, RB_ERR_IMG_TRUNCATED);
    rig_boot(r);
    assert_int_equal(r->store.active, RB_KB_SLOT_DEFAULT);
}

static void test_other_robot_refused(void **state)
{
    (void)state;
    rig_t *r = fresh();
    blk_opts_t o = { 0 };
    assert_int_equal(blk_download(r, g_robot2, g_robot2_len, &o), RB_SDO_AB_INCOMPATIBLE);
    assert_int_equal((read_u32(r, 0x1F57u) >> 1) & 0x7Fu, RB_KB_FLASH_ROBOT);
    assert_int_equal(g_binder.last, RB_ERR_STATE);
    assert_int_equal(boundary(r), 0xEEu);
    assert_int_equal(read_u32(r, 0x1F56u), rb_kb.fingerprint);
    /* the compiled-in default image itself is accepted (same robot) */
    extern const uint8_t rb_kb_default_image[];
    extern const uint32_t rb_kb_default_image_len;
    assert_int_equal(seg_download(r, rb_kb_default_image, rb_kb_default_image_len, 0u), 0u);
    assert_int_equal(boundary(r), RB_KB_SLOT_A);
    assert_int_equal(read_u32(r, 0x1F56u), rb_kb.fingerprint);
}

/* A base of another shape that fits the maxima is downloaded, activated
 * and driven by, as any other; its engine state is the same rb_engine_t. */
static void test_other_shape_within_the_maxima(void **state)
{
    (void)state;
    rig_t *r = fresh();
    uint32_t want = get32(&g_fewer[24]);
    blk_opts_t o = { 0 };
    assert_int_equal(blk_download(r, g_fewer, g_fewer_len, &o), 0u);
    uint8_t slot = boundary(r);
    assert_int_equal(slot, RB_KB_SLOT_A);
    assert_int_equal(read_u32(r, 0x1F56u), want);
    const rb_kb_t *kb = rb_kb_binder_activate(&g_binder, &r->store, slot, &rb_kb);
    assert_non_null(kb);
    assert_int_equal(kb->n_rules, RB_KB_N_RULES - 1u);
    assert_true(kb->n_code < RB_KB_N_CODE);
    /* the first rule (stop at the target) is gone: far from the target
     * it drives as MARMOT does */
    assert_int_equal(speed_far_ahead(kb), speed_far_ahead(&rb_kb));
}

/* A base above a maximum: refused with its own abort code, the reason in
 * 0x1F57, and the old knowledge keeps driving. */
static void test_base_above_a_maximum_refused(void **state)
{
    (void)state;
    rig_t *r = fresh();
    blk_opts_t o = { 0 };
    assert_int_equal(blk_download(r, g_more, g_more_len, &o), RB_KB_AB_TOO_LARGE);
    uint32_t fs = read_u32(r, 0x1F57u);
    assert_int_equal((fs >> 1) & 0x7Fu, RB_KB_FLASH_TOO_LARGE);
    assert_int_equal((fs >> 8) & 0xFFu, RB_ERR_IMG_MAX_RULES);
    assert_int_equal(g_binder.last, RB_ERR_IMG_MAX_RULES);
    assert_int_equal(boundary(r), 0xEEu);
    assert_int_equal(read_u32(r, 0x1F56u), rb_kb.fingerprint);
    assert_int_equal(seg_download(r, g_more, g_more_len, 0u), RB_KB_AB_TOO_LARGE); /* segmented too */
    rig_boot(r);
    assert_int_equal(r->store.active, RB_KB_SLOT_DEFAULT);
}

int main(int argc, char **argv)
{
    if (argc != 5) {
        fprintf(stderr, "usage: %s KB-SLOW.rbk KB-ROBOT2.rbk KB-FEWER.rbk KB-MORE.rbk\n", argv[0]);
        return 2;
    }
    for (int i = 0; i < 4; i++) {
        g_paths[i] = argv[i + 1];
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_other_knowledge_runs_after_boundary),
        cmocka_unit_test(test_corrupted_image_refused),
        cmocka_unit_test(test_other_robot_refused),
        cmocka_unit_test(test_other_shape_within_the_maxima),
        cmocka_unit_test(test_base_above_a_maximum_refused),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
