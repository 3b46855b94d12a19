/*
 * test_download_app.c - the download path inside the board's main loop
 * (firmware/app/rb_app.c, as firmware/port/stm32f4/main.c wires it), frame
 * by frame: the tap hands SDO requests for the master's node id to the
 * server while everything else goes on, and a downloaded image becomes the
 * engine's only at the next control-step boundary (hysteresis reset: the
 * engine is initialised again). argv[1]: kb-slow.rbk.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "rb_app.h"
#include "rig.h"
#include "robutt_kb.h"
#include "robutt_robot.h"

#define IMG_MAX 65536u

static const char *g_path;
static uint8_t g_img[IMG_MAX];
static uint32_t g_len;
static rig_t g_rig;
static rb_app_t g_app;
static rb_app_download_t g_dl;
static rb_kb_binder_t g_binder;
static rb_kb_store_cfg_t g_scfg;
static rb_kb_store_t g_store;

static void app_ms(void *ctx)
{
    rig_t *r = ctx;
    rb_status_t st = rb_app_run(&g_app, r->now);
    assert_true(st == RB_OK || st == RB_ERR_FAULT);
}

/* The board's boot: app, slots on the (fake) flash, download attached. */
static rig_t *boot_board(int erase)
{
    rig_t *r = &g_rig;
    if (erase) {
        memset(r, 0, sizeof *r);
        fake_flash_init(&r->ff, &r->flash, 4u);
        r->now = 1000u;
    }
    fault_port_init(&r->fp, &r->port);
    r->node = app_ms;
    r->blksize = RB_APP_SDO_BLKSIZE;
    assert_int_equal(rb_app_init(&g_app, &rb_kb, &rb_robot, &r->port, 0u, r->now), RB_OK);
    assert_int_equal(rb_kb_binder_init(&g_binder, &rb_robot), RB_OK);
    g_scfg = (rb_kb_store_cfg_t){ &r->flash, FAKE_FLASH_SIZE / 2u, rb_kb_binder_bind, &g_binder };
    assert_int_equal(rb_kb_store_init(&g_store, &g_scfg), RB_OK);
    assert_int_equal(rb_app_attach_download(&g_app, &g_dl, &g_store, &g_binder, &rb_kb), RB_OK);
    return r;
}

static int setup(void **state)
{
    (void)state;
    FILE *f = fopen(g_path, "rb");
    assert_non_null(f);
    g_len = (uint32_t)fread(g_img, 1, IMG_MAX, f);
    assert_true(feof(f));
    fclose(f);
    return 0;
}

static void test_activation_waits_for_the_step_boundary(void **state)
{
    (void)state;
    rig_t *r = boot_board(1);
    uint32_t slow_fp = get32(&g_img[24]);
    assert_ptr_equal(g_app.eng.kb, &rb_kb);
    assert_int_equal(read_u32(r, 0x1F56u), rb_kb.fingerprint);
    /* clear while stopped, then the block download (sub-blocks of 32) */
    assert_int_equal(write_u8(r, 0x1F51u, 1u, 3u), 0u);
    /* the download runs over many control steps (one ms a frame here) */
    uint32_t period = rb_robot.control_period_ms;
    blk_opts_t o = { 0 };
    assert_int_equal(blk_download(r, g_img, g_len, &o), 0u);
    assert_int_equal(o.subblocks, (g_len + 7u * 32u - 1u) / (7u * 32u));
    uint32_t steps = g_app.cnt.steps;
    uint32_t next_step = g_app.next_step_ms;
    assert_true(next_step >= r->now); /* the step that would take it has not run */
    /* committed, not yet the engine's */
    assert_ptr_equal(g_app.eng.kb, &rb_kb);
    assert_int_equal(g_store.pending, RB_KB_SLOT_A);
    while (r->now < next_step) {
        tick(r);
        assert_ptr_equal(g_app.eng.kb, &rb_kb);
    }
    tick(r); /* now == next_step: the boundary, then the step */
    assert_int_equal(g_app.cnt.steps, steps + 1u);
    assert_int_equal(g_app.eng.kb->fingerprint, slow_fp);
    assert_int_equal(g_dl.activations, 1u);
    assert_int_equal(read_u32(r, 0x1F56u), slow_fp);
    /* the master kept its work meanwhile: its boot frames went out */
    assert_true(r->other_frames > 0u);
    /* reset (0x1F51 = 2): the engine is initialised again at the next boundary */
    assert_int_equal(write_u8(r, 0x1F51u, 1u, 2u), 0u);
    for (uint32_t i = 0u; i <= period; i++) {
        tick(r);
    }
    assert_int_equal(g_dl.activations, 2u);
    assert_int_equal(g_app.eng.kb->fingerprint, slow_fp);
    /* a reboot of the board runs it from the start */
    r = boot_board(0);
    assert_int_equal(g_app.eng.kb->fingerprint, slow_fp);
    assert_int_equal(read_u32(r, 0x1F56u), slow_fp);
}

static void test_stop_refused(void **state)
{
    (void)state;
    rig_t *r = boot_board(1);
    assert_int_equal(write_u8(r, 0x1F51u, 1u, 0u), RB_SDO_AB_LOCAL);
    assert_int_equal(read_u32(r, 0x1F51u) & 0xFFu, 1u);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: %s KB-SLOW.rbk\n", argv[0]);
        return 2;
    }
    g_path = argv[1];
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_activation_waits_for_the_step_boundary),
        cmocka_unit_test(test_stop_refused),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
