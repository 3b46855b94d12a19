/*
 * fuzz_envlink.c - libFuzzer harness: the perception-link decoder
 * (firmware/src/rb_envlink.c).
 *
 * The input is a list of records; each is either a raw frame (any id, any
 * flags, any DLC 0..15, the wire allows 9..15), a time step, or a whole
 * snapshot encoded by rb_envlink_encode from fuzz bytes (so the decoder
 * also sees long valid runs it would rarely reach by chance).
 *
 * Invariants: non-link frames are passed on (RB_NO_DATA); a published
 * snapshot never holds more than RB_KB_MAX_OBJECTS objects; take() is
 * RB_OK only within stale_ms of a publication, else RB_ERR_TIMEOUT with an
 * empty snapshot; a snapshot that went through encode -> decode intact
 * comes out identical.
 */
#include <string.h>

#include "fuzz_common.h"
#include "rb_envlink.h"

#define STALE_MS 100u

static rb_envlink_rx_t g_rx;
static rb_snapshot_t g_snap, g_out;
static rb_can_frame_t g_frames[RB_ENVLINK_MAX_FRAMES];

static void check_take(uint32_t now)
{
    rb_status_t st = rb_envlink_rx_take(&g_rx, now, &g_out, NULL);
    FZ_CHECK(st == RB_OK || st == RB_ERR_TIMEOUT);
    FZ_CHECK(g_out.count <= RB_KB_MAX_OBJECTS);
    if (st == RB_OK) {
        FZ_CHECK(g_rx.have_newest);
        FZ_CHECK((uint32_t)(now - g_rx.newest_ms) <= STALE_MS);
    } else {
        FZ_CHECK(g_out.count == 0u);
    }
    const rb_snapshot_t *p = NULL;
    FZ_CHECK(rb_envlink_rx_peek(&g_rx, now, &p) == st);
    FZ_CHECK(st == RB_OK ? p != NULL && p->count == g_out.count : p == NULL);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in_t in = { data, size, 0 };
    uint32_t now = fz_u32(&in);
    FZ_CHECK(rb_envlink_rx_init(&g_rx, STALE_MS) == RB_OK);
    uint32_t seq = fz_u32(&in);
    for (uint32_t step = 0; step < 4096u && fz_more(&in); step++) {
        uint8_t op = fz_u8(&in);
        switch (op % 4u) {
        case 0:
        case 1: { /* a raw frame */
            rb_can_frame_t f;
            memset(&f, 0, sizeof f);
            f.flags = (uint8_t)(fz_u8(&in) & 0x07u);
            f.id = fz_u32(&in);
            if (op & 0x10u) /* steer towards link identifiers */
                f.id = RB_ENVLINK_FILTER_ID | (f.id & 0x00FFFFFFu);
            f.id &= (f.flags & RB_CAN_FLAG_EFF) ? 0x1FFFFFFFu : 0x7FFu;
            f.dlc = (uint8_t)(fz_u8(&in) & 0x0Fu);
            for (unsigned k = 0; k < 8u; k++)
                f.data[k] = fz_u8(&in);
            rb_status_t st = rb_envlink_rx_frame(&g_rx, &f, now);
            FZ_CHECK(st == RB_OK || st == RB_NO_DATA || st == RB_ERR_STATE || st == RB_ERR_ARG ||
                     st == RB_ERR_TOO_MANY_OBJECTS);
            if (!(f.flags & RB_CAN_FLAG_EFF))
                FZ_CHECK(st == RB_NO_DATA);
            break;
        }
        case 2: /* time passes */
            now += (uint32_t)fz_u8(&in) * ((op & 0x10u) ? 16u : 1u);
            break;
        default: { /* a whole snapshot through the encoder */
            memset(&g_snap, 0, sizeof g_snap);
            uint16_t count = (uint16_t)(fz_u8(&in) % (RB_KB_MAX_OBJECTS + 2u));
            g_snap.count = count;
            g_snap.seq = (op & 0x10u) ? fz_u32(&in) : ++seq;
            for (uint16_t k = 0; k < count && k < RB_KB_MAX_OBJECTS; k++) {
                g_snap.obj[k].cls = (uint8_t)(fz_u8(&in) % 3u);
                g_snap.obj[k].distance = (int32_t)(fz_u32(&in) & 0x00FFFFFFu);
                g_snap.obj[k].radius = (int32_t)(fz_u16(&in));
                g_snap.obj[k].heading = (int16_t)fz_u16(&in);
            }
            uint16_t n = 0;
            rb_status_t st = rb_envlink_encode(&g_snap, NULL, g_frames, RB_ENVLINK_MAX_FRAMES, &n);
            if (count > RB_KB_MAX_OBJECTS) {
                FZ_CHECK(st == RB_ERR_TOO_MANY_OBJECTS && n == 0u);
                break;
            }
            FZ_CHECK(st == RB_OK && n == count + 1u);
            uint32_t before = g_rx.stats.accepted;
            int stale = rb_envlink_rx_take(&g_rx, now, &g_out, NULL) != RB_OK;
            uint32_t newest_seq = g_rx.newest.seq;
            rb_status_t last = RB_OK;
            for (uint16_t k = 0; k < n; k++)
                last = rb_envlink_rx_frame(&g_rx, &g_frames[k], now);
            /* a fresh start, a stale link or a newer seq: must be accepted intact */
            int newer = (int32_t)(g_snap.seq - newest_seq) > 0;
            if (stale || newer || before == 0u) {
                if (last == RB_OK && g_rx.stats.accepted == before + 1u) {
                    FZ_CHECK(rb_envlink_rx_take(&g_rx, now, &g_out, NULL) == RB_OK);
                    FZ_CHECK(g_out.count == g_snap.count && g_out.seq == g_snap.seq);
                    FZ_CHECK(memcmp(g_out.obj, g_snap.obj, count * sizeof g_snap.obj[0]) == 0);
                }
            }
            break;
        }
        }
        check_take(now);
    }
    return 0;
}
