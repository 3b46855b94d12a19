/*
 * fuzz_sdoserver.c - libFuzzer harness: the controller's SDO server, the
 * CiA 302-3 objects and the two knowledge slots (issue 18 part 3) on a fake
 * flash, fed any sequence of frames on its request COB-ID.
 *
 * Input: byte 0 picks the program unit (bits 0-1: 1, 2, 4, 8 bytes), whether
 * the power may be cut (bit 2) and the sub-block size (1 + (byte >> 3) %
 * 127); then records of [kind, 8 data bytes]: kind & 3 = 0 a request
 * frame, 1 a time step of (data[0] + 1) * 10 ms, 2 a step boundary (the
 * app's activation), 3 a power cut after data[0] * 16 programmed bytes and
 * a reboot on the same flash. Expedited / segmented / block downloads of a
 * fake image format (first 4 bytes "GOOD", robot byte 4) are reachable.
 *
 * Invariants: every answer is one 8-byte frame on 0x580 + id; the active
 * slot's bytes never change while it is active (the store never writes
 * it); no byte is programmed twice (NOR); 0x1F56 reads the active
 * fingerprint; after a reboot the active slot is one whose record is whole.
 */
#include <string.h>

#include "fake_flash.h"
#include "fuzz_common.h"
#include "rb_co_sdo_server.h"
#include "rb_kb_download.h"
#include "rb_kb_store.h"

#define NODE 0x7Fu

static fake_flash_t g_ff;
static rb_flash_port_t g_flash;
static rb_kb_store_cfg_t g_scfg;
static rb_kb_store_t g_store;
static rb_kb_download_t g_dl;
static rb_co_od_t g_od;
static rb_co_sdo_server_cfg_t g_cfg;
static rb_co_sdo_server_t g_srv;
static rb_can_port_t g_port;
static uint8_t g_shadow[FAKE_FLASH_SIZE / 2u]; /* the active slot as it was activated */
static uint8_t g_shadow_slot;
static uint32_t g_answers;

static rb_status_t port_send(void *ctx, const rb_can_frame_t *f)
{
    (void)ctx;
    FZ_CHECK(f->id == 0x580u + NODE && f->dlc == 8u && f->flags == 0u);
    g_answers++;
    return RB_OK;
}

static rb_status_t port_recv(void *ctx, rb_can_frame_t *f)
{
    (void)ctx;
    (void)f;
    return RB_NO_DATA;
}

static rb_status_t port_state(void *ctx, rb_bus_state_t *s)
{
    (void)ctx;
    *s = RB_BUS_ACTIVE;
    return RB_OK;
}

static rb_status_t fake_bind(void *ctx, uint8_t slot, const uint8_t *image, uint32_t length, uint32_t *fp)
{
    (void)ctx;
    (void)slot;
    if (length < 9u || memcmp(image, "GOOD", 4u) != 0) {
        return RB_ERR_KB;
    }
    if (image[4] != 0x42u) {
        return RB_ERR_STATE;
    }
    *fp = (uint32_t)image[5] | ((uint32_t)image[6] << 8) | ((uint32_t)image[7] << 16) | ((uint32_t)image[8] << 24);
    return RB_OK;
}

static void snapshot_active(void)
{
    g_shadow_slot = g_store.active;
    if (g_shadow_slot != RB_KB_SLOT_DEFAULT) {
        memcpy(g_shadow, g_ff.mem + (uint32_t)g_shadow_slot * g_scfg.slot_size, g_scfg.slot_size);
    }
}

static void check_active(void)
{
    if (g_shadow_slot != RB_KB_SLOT_DEFAULT && g_store.active == g_shadow_slot) {
        FZ_CHECK(memcmp(g_shadow, g_ff.mem + (uint32_t)g_shadow_slot * g_scfg.slot_size, g_scfg.slot_size) == 0);
    }
    FZ_CHECK(g_ff.overwrites == 0u && g_ff.misaligned == 0u);
}

static void boot(void)
{
    FZ_CHECK(rb_kb_store_init(&g_store, &g_scfg) == RB_OK);
    FZ_CHECK(rb_kb_download_init(&g_dl, &g_store, 0xDEFA0001u) == RB_OK);
    rb_kb_download_od(&g_dl, &g_od);
    FZ_CHECK(rb_co_sdo_server_init(&g_srv, &g_cfg) == RB_OK);
    snapshot_active();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in_t in = { data, size, 0u };
    uint8_t mode = fz_u8(&in);
    static const uint8_t units[4] = { 1u, 2u, 4u, 8u };
    fake_flash_init(&g_ff, &g_flash, units[mode & 3u]);
    g_port = (rb_can_port_t){ NULL, port_send, port_recv, port_state, NULL };
    g_scfg = (rb_kb_store_cfg_t){ &g_flash, FAKE_FLASH_SIZE / 2u, fake_bind, NULL };
    g_cfg = (rb_co_sdo_server_cfg_t){ &g_port, &g_od, NODE, (uint8_t)(1u + (mode >> 3) % 127u), 100u };
    boot();
    uint32_t now = 0u;
    for (unsigned n = 0u; n < 4096u && fz_more(&in); n++) {
        uint8_t kind = fz_u8(&in);
        rb_can_frame_t f = { 0x600u + NODE, 8u, 0u, { 0 } };
        for (unsigned i = 0u; i < 8u; i++) {
            f.data[i] = fz_u8(&in);
        }
        switch (kind & 3u) {
        case 0: {
            uint32_t before = g_answers;
            FZ_CHECK(rb_co_sdo_server_rx(&g_srv, &f, now) == RB_OK);
            FZ_CHECK(g_answers - before <= 1u);
            break;
        }
        case 1:
            now += ((uint32_t)f.data[0] + 1u) * 10u;
            FZ_CHECK(rb_co_sdo_server_process(&g_srv, now) == RB_OK);
            break;
        case 2: {
            uint8_t slot = 0u;
            rb_status_t st = rb_kb_download_boundary(&g_dl, &slot);
            FZ_CHECK(st == RB_OK || st == RB_NO_DATA);
            if (st == RB_OK) {
                FZ_CHECK(slot == g_store.active);
                snapshot_active();
            }
            break;
        }
        default:
            if ((mode & 4u) != 0u) {
                fake_flash_cut_after(&g_ff, (uint32_t)f.data[0] * 16u);
            } else {
                boot(); /* a plain reset */
            }
            break;
        }
        if (g_ff.dead) {
            fake_flash_power_on(&g_ff);
            boot();
            FZ_CHECK(g_store.active == RB_KB_SLOT_DEFAULT || g_store.valid[g_store.active]);
        }
        check_active();
        FZ_CHECK(rb_kb_store_active_fingerprint(&g_store, 0xDEFA0001u) ==
                 (g_store.active == RB_KB_SLOT_DEFAULT ? 0xDEFA0001u : g_store.fingerprint[g_store.active]));
    }
    return 0;
}
