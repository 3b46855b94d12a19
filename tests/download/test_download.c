/*
 * test_download.c - the program download path of issue 18 part 3, frame by
 * frame through the CAN port abstraction (tests/canopen/fault_port.c): the
 * SDO server (rb_co_sdo_server.c), the CiA 302-3 objects
 * (rb_kb_download.c) and the two flash slots (rb_kb_store.c) on a fake
 * flash that loses power at a chosen byte (fake_flash.c).
 *
 * The image format is not this suite's: a fake bind checks a small test
 * format (magic "FAKI", length, fingerprint, robot id, payload, CRC-16 at
 * the end), so that every frame and every byte count here is computed by
 * hand from the lengths below. test_download_real.c binds real images.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "fake_flash.h"
#include "fault_port.h"
#include "rb_co_sdo_server.h"
#include "rb_crc16.h"
#include "rb_kb_download.h"
#include "rb_kb_store.h"

#define NODE 0x7Fu
#define REQ (0x600u + NODE)
#define ANS (0x580u + NODE)
#define TIMEOUT_MS 500u
#define BLKSIZE 127u
#define ROBOT_ID 0x0B07u
#define DEFAULT_FP 0xDEFA0001u
#define SLOT_SIZE 16384u

/* ---- Fake images ------------------------------------------------------ */

#define FAKE_MAGIC 0x494B4146u /* "FAKI" */

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* len bytes: header 16, payload from a seed, CRC-16 in the last 2. */
static void make_image(uint8_t *img, uint32_t len, uint32_t fp, uint32_t robot, uint8_t seed)
{
    put32(img, FAKE_MAGIC);
    put32(img + 4, len);
    put32(img + 8, fp);
    put32(img + 12, robot);
    for (uint32_t i = 16u; i < len - 2u; i++) {
        img[i] = (uint8_t)(seed + i * 7u + (i >> 8));
    }
    uint16_t crc = rb_crc16_update(0u, img, len - 2u);
    img[len - 2u] = (uint8_t)crc;
    img[len - 1u] = (uint8_t)(crc >> 8);
}

typedef struct {
    uint32_t calls;
    uint32_t fp[2];
} fake_bind_t;

static rb_status_t fake_bind(void *ctx, uint8_t slot, const uint8_t *image, uint32_t length, uint32_t *fp)
{
    fake_bind_t *b = (fake_bind_t *)ctx;
    b->calls++;
    if (length < 18u || get32(image) != FAKE_MAGIC || get32(image + 4) != length) {
        return RB_ERR_KB;
    }
    uint16_t crc = rb_crc16_update(0u, image, length - 2u);
    if (image[length - 2u] != (uint8_t)crc || image[length - 1u] != (uint8_t)(crc >> 8)) {
        return RB_ERR_KB;
    }
    if (get32(image + 12) != ROBOT_ID) {
        return RB_ERR_STATE;
    }
    *fp = get32(image + 8);
    b->fp[slot] = *fp;
    return RB_OK;
}

/* ---- The rig: flash, slots, objects, server, port ---------------------- */

typedef struct {
    fake_flash_t ff;
    rb_flash_port_t flash;
    fake_bind_t fb;
    rb_kb_store_cfg_t scfg;
    rb_kb_store_t store;
    rb_kb_download_t dl;
    rb_co_od_t od;
    rb_co_sdo_server_cfg_t cfg;
    rb_co_sdo_server_t srv;
    fault_port_t fp;
    rb_can_port_t port;
    uint32_t now;
} rig_t;

static rig_t g_rig; /* large (the port's log): static */

/* Boot: store, objects and server on the flash as it is (a reboot). */
static void boot(rig_t *r)
{
    r->fb = (fake_bind_t){0};
    r->scfg = (rb_kb_store_cfg_t){ &r->flash, SLOT_SIZE, fake_bind, &r->fb };
    assert_int_equal(rb_kb_store_init(&r->store, &r->scfg), RB_OK);
    assert_int_equal(rb_kb_download_init(&r->dl, &r->store, DEFAULT_FP), RB_OK);
    rb_kb_download_od(&r->dl, &r->od);
    fault_port_init(&r->fp, &r->port);
    r->cfg = (rb_co_sdo_server_cfg_t){ &r->port, &r->od, NODE, BLKSIZE, TIMEOUT_MS };
    assert_int_equal(rb_co_sdo_server_init(&r->srv, &r->cfg), RB_OK);
}

static rig_t *fresh(uint32_t prog_size)
{
    rig_t *r = &g_rig;
    memset(r, 0, sizeof *r);
    fake_flash_init(&r->ff, &r->flash, prog_size);
    r->now = 1000u;
    boot(r);
    return r;
}

/* What the node does in one ms: read the bus, service the server. */
static void tick(rig_t *r)
{
    rb_can_frame_t f;
    fault_port_set_time(&r->fp, r->now);
    while (r->port.recv(r->port.ctx, &f) == RB_OK) {
        rb_status_t st = rb_co_sdo_server_rx(&r->srv, &f, r->now);
        assert_true(st == RB_OK || st == RB_NO_DATA);
    }
    assert_int_equal(rb_co_sdo_server_process(&r->srv, r->now), RB_OK);
    r->now++;
}

static void inject(rig_t *r, const uint8_t d[8])
{
    rb_can_frame_t f = { REQ, 8u, 0u, { 0 } };
    memcpy(f.data, d, 8u);
    fault_port_inject(&r->fp, &f);
}

/* Send a request, run a ms; 1 and the answer if the node sent one. */
static int xchg(rig_t *r, const uint8_t d[8], rb_can_frame_t *ans)
{
    inject(r, d);
    tick(r);
    if (!fault_port_take(&r->fp, ans)) {
        return 0;
    }
    assert_int_equal(ans->id, ANS);
    assert_int_equal(ans->dlc, 8u);
    rb_can_frame_t extra;
    assert_false(fault_port_take(&r->fp, &extra)); /* one answer per request */
    return 1;
}

static uint32_t abort_code(const rb_can_frame_t *a)
{
    return a->data[0] == 0x80u ? get32(&a->data[4]) : 0u;
}

/* Expedited upload: the value, or fail with the abort. */
static uint32_t upload(rig_t *r, uint16_t index, uint8_t sub, uint32_t *abort_out)
{
    uint8_t q[8] = { 0x40u, (uint8_t)index, (uint8_t)(index >> 8), sub, 0, 0, 0, 0 };
    rb_can_frame_t a;
    assert_true(xchg(r, q, &a));
    assert_int_equal(a.data[1] | (a.data[2] << 8), index);
    assert_int_equal(a.data[3], sub);
    *abort_out = abort_code(&a);
    return *abort_out != 0u ? 0u : get32(&a.data[4]);
}

static uint32_t read_u32(rig_t *r, uint16_t index)
{
    uint32_t ab = 1u;
    uint32_t v = upload(r, index, 1u, &ab);
    assert_int_equal(ab, 0u);
    return v;
}

/* Expedited download of one byte: 0 or the abort code. */
static uint32_t write_u8(rig_t *r, uint16_t index, uint8_t sub, uint8_t v)
{
    uint8_t q[8] = { 0x2Fu, (uint8_t)index, (uint8_t)(index >> 8), sub, v, 0, 0, 0 };
    rb_can_frame_t a;
    assert_true(xchg(r, q, &a));
    if (a.data[0] == 0x80u) {
        return abort_code(&a);
    }
    assert_int_equal(a.data[0], 0x60u);
    return 0u;
}

/* Segmented download of data to 0x1F50 sub 1, every answer checked:
 * 0 or the abort code. toggle_error_at: segment number that carries the
 * wrong toggle bit (0: none). */
static uint32_t seg_download(rig_t *r, const uint8_t *data, uint32_t len, uint32_t toggle_error_at)
{
    uint8_t q[8] = { 0x21u, 0x50u, 0x1Fu, 1u, 0, 0, 0, 0 };
    rb_can_frame_t a;
    put32(&q[4], len);
    assert_true(xchg(r, q, &a));
    if (a.data[0] == 0x80u) {
        return abort_code(&a);
    }
    assert_memory_equal(a.data, ((uint8_t[8]){ 0x60u, 0x50u, 0x1Fu, 1u, 0, 0, 0, 0 }), 8u);
    uint8_t t = 0u;
    uint32_t seg = 0u;
    for (uint32_t off = 0u; off < len; off += 7u) {
        uint32_t n = len - off < 7u ? len - off : 7u;
        uint8_t last = off + 7u >= len;
        seg++;
        uint8_t tt = seg == toggle_error_at ? (uint8_t)(t ^ 1u) : t;
        memset(q, 0, 8u);
        q[0] = (uint8_t)(((uint32_t)tt << 4) | ((7u - n) << 1) | last);
        memcpy(&q[1], data + off, n);
        assert_true(xchg(r, q, &a));
        if (a.data[0] == 0x80u) {
            return abort_code(&a);
        }
        assert_int_equal(a.data[0], 0x20u | ((uint32_t)t << 4)); /* the toggle comes back */
        t ^= 1u;
    }
    return 0u;
}

typedef struct {
    uint8_t drop_seq;     /* this sequence number of the first sub-block is lost once (0: none) */
    uint8_t bad_crc;      /* the end request carries a wrong CRC */
    uint8_t stop_after;   /* give up silently after this many segments (0: no) */
    uint32_t subblocks;   /* out: acknowledgements received */
    uint32_t resent;      /* out: segments sent again */
} blk_opts_t;

/* Block download (CiA 301 7.2.4.3.10, with CRC) of data to 0x1F50 sub 1:
 * 0 or the abort code; every acknowledgement checked. */
static uint32_t blk_download(rig_t *r, const uint8_t *data, uint32_t len, blk_opts_t *o)
{
    uint8_t q[8] = { 0xC6u, 0x50u, 0x1Fu, 1u, 0, 0, 0, 0 }; /* cc = 1, s = 1 */
    rb_can_frame_t a;
    put32(&q[4], len);
    assert_true(xchg(r, q, &a));
    if (a.data[0] == 0x80u) {
        return abort_code(&a);
    }
    assert_memory_equal(a.data, ((uint8_t[8]){ 0xA4u, 0x50u, 0x1Fu, 1u, BLKSIZE, 0, 0, 0 }), 8u);
    uint32_t blksize = a.data[4];
    uint32_t off = 0u;    /* first byte of the sub-block */
    uint32_t sent = 0u;
    int dropped = 0;
    for (uint32_t guard = 0u; guard < 10000u; guard++) {
        uint32_t seq;
        int answered = 0;
        for (seq = 1u; seq <= blksize; seq++) {
            uint32_t at = off + (seq - 1u) * 7u;
            uint32_t n = len - at < 7u ? len - at : 7u;
            uint8_t last = at + 7u >= len;
            memset(q, 0, 8u);
            q[0] = (uint8_t)(((uint32_t)last << 7) | seq);
            memcpy(&q[1], data + at, n);
            sent++;
            if (o->stop_after != 0u && sent > o->stop_after) {
                return 0xFFFFFFFFu; /* the client went silent */
            }
            if (o->drop_seq != 0u && seq == o->drop_seq && !dropped) {
                dropped = 1; /* lost on the bus: the node never sees it */
                tick(r);
                assert_false(fault_port_take(&r->fp, &a));
            } else {
                inject(r, q);
                tick(r);
                answered = fault_port_take(&r->fp, &a);
            }
            if (answered || last) {
                break;
            }
        }
        if (!answered) {
            tick(r);
            answered = fault_port_take(&r->fp, &a);
        }
        assert_true(answered);
        if (a.data[0] == 0x80u) {
            return abort_code(&a);
        }
        assert_int_equal(a.data[0], 0xA2u);
        o->subblocks++;
        uint32_t ackseq = a.data[1];
        assert_true(ackseq <= seq);
        o->resent += seq - ackseq;
        blksize = a.data[2];
        assert_int_equal(blksize, BLKSIZE);
        off += ackseq * 7u;
        if (off >= len) {
            break; /* every byte acknowledged */
        }
    }
    uint16_t crc = rb_crc16_update(0u, data, len);
    if (o->bad_crc) {
        crc ^= 0x0100u;
    }
    uint32_t unused = (7u - len % 7u) % 7u;
    memset(q, 0, 8u);
    q[0] = (uint8_t)(0xC1u | (unused << 2));
    q[1] = (uint8_t)crc;
    q[2] = (uint8_t)(crc >> 8);
    assert_true(xchg(r, q, &a));
    if (a.data[0] == 0x80u) {
        return abort_code(&a);
    }
    assert_int_equal(a.data[0], 0xA1u);
    return 0u;
}

/* Activation as the app does it, between two steps: the slot or 0xEE. */
static uint8_t boundary(rig_t *r)
{
    uint8_t slot = 0xEEu;
    rb_status_t st = rb_kb_download_boundary(&r->dl, &slot);
    assert_true(st == RB_OK || st == RB_NO_DATA);
    return st == RB_OK ? slot : 0xEEu;
}

/* 0x1F57's value as the objects hold it (no request: inside a sub-block
 * every frame is taken as a segment). */
static uint32_t read_u32_raw_bits(rig_t *r)
{
    return rb_kb_download_flash_status(&r->dl) & 1u;
}

static uint8_t g_img[6000];
static uint8_t g_img2[6000];

/* ---- Tests ------------------------------------------------------------ */

static void test_boot_default_and_reads(void **state)
{
    (void)state;
    rig_t *r = fresh(4u);
    uint32_t ab;
    assert_int_equal(r->store.active, RB_KB_SLOT_DEFAULT);
    assert_int_equal(read_u32(r, 0x1F56u), DEFAULT_FP);
    /* nothing in flash: code 1 (no valid program) in bits 1..7, slot 0xFF */
    assert_int_equal(read_u32(r, 0x1F57u), (1u << 1) | (0xFFu << 16));
    assert_int_equal(upload(r, 0x1F51u, 1u, &ab), 1u);
    assert_int_equal(ab, 0u);
    assert_int_equal(upload(r, 0x1F50u, 0u, &ab), 1u); /* highest sub-index */
    upload(r, 0x1F50u, 1u, &ab);
    assert_int_equal(ab, RB_SDO_AB_WRITE_ONLY);
    upload(r, 0x1F56u, 2u, &ab);
    assert_int_equal(ab, RB_SDO_AB_NO_SUB);
    upload(r, 0x1000u, 0u, &ab);
    assert_int_equal(ab, RB_SDO_AB_NO_OBJECT);
    /* the expedited answer for 4 bytes is 0x43 */
    uint8_t q[8] = { 0x40u, 0x56u, 0x1Fu, 1u, 0, 0, 0, 0 };
    rb_can_frame_t a;
    assert_true(xchg(r, q, &a));
    assert_memory_equal(a.data, ((uint8_t[8]){ 0x43u, 0x56u, 0x1Fu, 1u, 0x01u, 0x00u, 0xFAu, 0xDEu }), 8u);
    /* 1 byte: 0x4F */
    q[1] = 0x51u;
    assert_true(xchg(r, q, &a));
    assert_memory_equal(a.data, ((uint8_t[8]){ 0x4Fu, 0x51u, 0x1Fu, 1u, 1u, 0, 0, 0 }), 8u);
    /* frames for other nodes are not the server's */
    rb_can_frame_t other = { 0x601u, 8u, 0u, { 0x40u, 0x56u, 0x1Fu, 1u, 0, 0, 0, 0 } };
    assert_int_equal(rb_co_sdo_server_rx(&r->srv, &other, r->now), RB_NO_DATA);
}

static void test_segmented_download_activates_at_boundary(void **state)
{
    (void)state;
    rig_t *r = fresh(4u);
    make_image(g_img, 3001u, 0x11112222u, ROBOT_ID, 1u);
    assert_int_equal(seg_download(r, g_img, 3001u, 0u), 0u);
    /* 3001 bytes = 428 full segments + 5: 429 segments, 430 answers */
    assert_int_equal(r->srv.cnt.requests, 430u);
    assert_int_equal(r->srv.cnt.downloads, 1u);
    /* committed into slot A, not active before the step boundary */
    assert_int_equal(r->store.active, RB_KB_SLOT_DEFAULT);
    assert_int_equal(read_u32(r, 0x1F56u), DEFAULT_FP);
    assert_memory_equal(&r->ff.mem[RB_KB_SLOT_RECORD], g_img, 3001u);
    assert_int_equal(boundary(r), RB_KB_SLOT_A);
    assert_int_equal(boundary(r), 0xEEu); /* once */
    assert_int_equal(read_u32(r, 0x1F56u), 0x11112222u);
    assert_int_equal(read_u32(r, 0x1F57u), (0u << 1) | (0u << 16));
    assert_int_equal(r->ff.overwrites, 0u);
    assert_int_equal(r->ff.misaligned, 0u);
    /* a reboot takes the newest slot that binds */
    boot(r);
    assert_int_equal(r->store.active, RB_KB_SLOT_A);
    assert_int_equal(r->store.seq[0], 1u);
    assert_int_equal(read_u32(r, 0x1F56u), 0x11112222u);
}

static void test_block_download_and_alternation(void **state)
{
    (void)state;
    rig_t *r = fresh(8u);
    blk_opts_t o = { 0 };
    make_image(g_img, 5000u, 0xAAAA0001u, ROBOT_ID, 2u);
    assert_int_equal(blk_download(r, g_img, 5000u, &o), 0u);
    /* 5000 bytes = 715 segments (714 full + 2 bytes): sub-blocks of 127 -> 6 */
    assert_int_equal(o.subblocks, 6u);
    assert_int_equal(o.resent, 0u);
    assert_int_equal(boundary(r), RB_KB_SLOT_A);
    assert_int_equal(read_u32(r, 0x1F56u), 0xAAAA0001u);
    /* the next one goes to B, the one after to A again (the older) */
    make_image(g_img2, 4999u, 0xBBBB0002u, ROBOT_ID, 3u);
    o = (blk_opts_t){ 0 };
    assert_int_equal(blk_download(r, g_img2, 4999u, &o), 0u);
    assert_int_equal(boundary(r), RB_KB_SLOT_B);
    assert_int_equal(read_u32(r, 0x1F56u), 0xBBBB0002u);
    assert_int_equal(r->store.seq[1], 2u);
    o = (blk_opts_t){ 0 };
    make_image(g_img, 700u, 0xAAAA0003u, ROBOT_ID, 4u);
    assert_int_equal(blk_download(r, g_img, 700u, &o), 0u); /* 100 segments: one sub-block */
    assert_int_equal(o.subblocks, 1u);
    assert_int_equal(boundary(r), RB_KB_SLOT_A);
    assert_int_equal(r->store.seq[0], 3u);
    boot(r);
    assert_int_equal(r->store.active, RB_KB_SLOT_A);
    assert_int_equal(read_u32(r, 0x1F56u), 0xAAAA0003u);
    assert_int_equal(r->ff.overwrites, 0u);
    assert_int_equal(r->ff.misaligned, 0u);
}

static void test_block_lost_segment_is_sent_again(void **state)
{
    (void)state;
    rig_t *r = fresh(4u);
    blk_opts_t o = { .drop_seq = 5u };
    make_image(g_img, 2000u, 0x51u, ROBOT_ID, 5u);
    assert_int_equal(blk_download(r, g_img, 2000u, &o), 0u);
    /* segments 6..127 of the first sub-block were out of sequence: ackseq 4,
     * the client sends from the 5th again */
    assert_int_equal(o.resent, 127u - 4u);
    assert_int_equal(r->srv.cnt.resent_segments, 127u - 5u);
    assert_int_equal(boundary(r), RB_KB_SLOT_A);
    assert_memory_equal(&r->ff.mem[RB_KB_SLOT_RECORD], g_img, 2000u);
}

static void test_block_crc_error_keeps_old(void **state)
{
    (void)state;
    rig_t *r = fresh(4u);
    blk_opts_t o = { .bad_crc = 1u };
    make_image(g_img, 1500u, 0x52u, ROBOT_ID, 6u);
    assert_int_equal(blk_download(r, g_img, 1500u, &o), RB_SDO_AB_CRC);
    assert_int_equal(boundary(r), 0xEEu);
    assert_int_equal(read_u32(r, 0x1F56u), DEFAULT_FP);
    boot(r);
    assert_int_equal(r->store.active, RB_KB_SLOT_DEFAULT);
}

static void test_toggle_error_aborts(void **state)
{
    (void)state;
    rig_t *r = fresh(4u);
    make_image(g_img, 300u, 0x53u, ROBOT_ID, 7u);
    assert_int_equal(seg_download(r, g_img, 300u, 3u), RB_SDO_AB_TOGGLE);
    assert_int_equal(r->srv.state, RB_SDO_SRV_IDLE);
    assert_int_equal(r->dl.in_progress, 0u);
    assert_int_equal(boundary(r), 0xEEu);
    /* the next download is fine */
    assert_int_equal(seg_download(r, g_img, 300u, 0u), 0u);
    assert_int_equal(boundary(r), RB_KB_SLOT_A);
}

static void test_bad_image_and_other_robot_refused(void **state)
{
    (void)state;
    rig_t *r = fresh(4u);
    make_image(g_img, 800u, 0x60u, ROBOT_ID, 8u);
    assert_int_equal(seg_download(r, g_img, 800u, 0u), 0u);
    assert_int_equal(boundary(r), RB_KB_SLOT_A);
    /* a corrupted image: the image CRC fails after the transfer */
    make_image(g_img2, 800u, 0x61u, ROBOT_ID, 9u);
    g_img2[400] ^= 0x10u;
    assert_int_equal(seg_download(r, g_img2, 800u, 0u), RB_SDO_AB_STORE);
    assert_int_equal(read_u32(r, 0x1F57u), (RB_KB_FLASH_FORMAT << 1) | ((uint32_t)RB_ERR_KB << 8));
    assert_int_equal(boundary(r), 0xEEu);
    assert_int_equal(read_u32(r, 0x1F56u), 0x60u);
    /* another robot's image */
    make_image(g_img2, 800u, 0x62u, ROBOT_ID + 1u, 9u);
    blk_opts_t o = { 0 };
    assert_int_equal(blk_download(r, g_img2, 800u, &o), RB_SDO_AB_INCOMPATIBLE);
    assert_int_equal(read_u32(r, 0x1F57u) >> 1 & 0x7Fu, RB_KB_FLASH_ROBOT);
    assert_int_equal(read_u32(r, 0x1F56u), 0x60u);
    /* longer than a slot: refused at the initiate */
    uint8_t q[8] = { 0x21u, 0x50u, 0x1Fu, 1u, 0, 0, 0, 0 };
    rb_can_frame_t a;
    put32(&q[4], SLOT_SIZE);
    assert_true(xchg(r, q, &a));
    assert_int_equal(abort_code(&a), RB_SDO_AB_TOO_LONG);
    /* reboot: still A */
    boot(r);
    assert_int_equal(r->store.active, RB_KB_SLOT_A);
    assert_int_equal(read_u32(r, 0x1F56u), 0x60u);
}

static void test_client_abort_and_timeout(void **state)
{
    (void)state;
    rig_t *r = fresh(4u);
    make_image(g_img, 3000u, 0x70u, ROBOT_ID, 10u);
    /* the client stops in the middle of a sub-block: the server waits (in a
     * sub-block every frame is a segment, so only silence ends it), then
     * aborts with 0x05040000 TIMEOUT_MS after the last segment, not before */
    blk_opts_t o = { .stop_after = 50u };
    assert_int_equal(blk_download(r, g_img, 3000u, &o), 0xFFFFFFFFu);
    assert_int_equal(r->srv.state, RB_SDO_SRV_BLOCK);
    assert_int_equal(r->dl.in_progress, 1u);
    assert_int_equal(read_u32_raw_bits(r), 1u);
    uint32_t last = r->now - 1u;
    rb_can_frame_t a;
    while (r->now <= last + TIMEOUT_MS) {
        tick(r);
        assert_false(fault_port_take(&r->fp, &a));
    }
    tick(r); /* last + TIMEOUT_MS + 1 */
    assert_true(fault_port_take(&r->fp, &a));
    assert_memory_equal(a.data, ((uint8_t[8]){ 0x80u, 0x50u, 0x1Fu, 1u, 0x00u, 0x00u, 0x04u, 0x05u }), 8u);
    assert_int_equal(r->srv.cnt.timeouts, 1u);
    assert_int_equal(r->dl.in_progress, 0u);
    assert_int_equal(boundary(r), 0xEEu);
    /* a client abort mid-segmented transfer: no answer, nothing committed */
    uint8_t q[8] = { 0x21u, 0x50u, 0x1Fu, 1u, 0, 0, 0, 0 };
    put32(&q[4], 3000u);
    assert_true(xchg(r, q, &a));
    uint8_t seg[8] = { 0x00u, 1, 2, 3, 4, 5, 6, 7 };
    assert_true(xchg(r, seg, &a));
    uint8_t ab[8] = { 0x80u, 0x50u, 0x1Fu, 1u, 0x00u, 0x00u, 0x00u, 0x08u };
    assert_false(xchg(r, ab, &a));
    assert_int_equal(r->srv.state, RB_SDO_SRV_IDLE);
    assert_int_equal(r->srv.cnt.aborts_rcvd, 1u);
    /* a segment with no transfer open: command specifier abort */
    assert_true(xchg(r, seg, &a));
    assert_int_equal(abort_code(&a), RB_SDO_AB_CMD);
    assert_int_equal(read_u32(r, 0x1F56u), DEFAULT_FP);
}

static void test_program_control(void **state)
{
    (void)state;
    rig_t *r = fresh(4u);
    assert_int_equal(write_u8(r, 0x1F51u, 1u, RB_KB_CTRL_STOP), RB_SDO_AB_LOCAL);
    assert_int_equal(write_u8(r, 0x1F51u, 1u, RB_KB_CTRL_START), 0u);
    assert_int_equal(boundary(r), 0xEEu);
    assert_int_equal(write_u8(r, 0x1F51u, 1u, RB_KB_CTRL_RESET), 0u);
    assert_int_equal(boundary(r), RB_KB_SLOT_DEFAULT); /* re-init, same knowledge */
    assert_int_equal(boundary(r), 0xEEu);
    assert_int_equal(write_u8(r, 0x1F51u, 1u, 7u), RB_SDO_AB_VALUE);
    assert_int_equal(write_u8(r, 0x1F56u, 1u, 7u), RB_SDO_AB_READ_ONLY);
    assert_int_equal(write_u8(r, 0x1F51u, 2u, 1u), RB_SDO_AB_NO_SUB);
    /* clear: erases the free slot (A, 4 sectors of 4 KiB) */
    r->ff.mem[100] = 0x00u;
    uint32_t erases = r->ff.erases;
    assert_int_equal(write_u8(r, 0x1F51u, 1u, RB_KB_CTRL_CLEAR), 0u);
    assert_int_equal(r->ff.erases - erases, SLOT_SIZE / FAKE_FLASH_SECTOR);
    assert_int_equal(r->ff.mem[100], 0xFFu);
    /* a download right after a clear does not erase again */
    make_image(g_img, 100u, 0x80u, ROBOT_ID, 11u);
    assert_int_equal(seg_download(r, g_img, 100u, 0u), 0u);
    assert_int_equal(r->ff.erases - erases, SLOT_SIZE / FAKE_FLASH_SECTOR);
    /* before the step boundary, a second download or a clear must wait */
    assert_int_equal(seg_download(r, g_img, 100u, 0u), RB_SDO_AB_DEVICE_STATE);
    assert_int_equal(write_u8(r, 0x1F51u, 1u, RB_KB_CTRL_CLEAR), RB_SDO_AB_DEVICE_STATE);
    assert_int_equal(boundary(r), RB_KB_SLOT_A);
    /* clear now erases B, never the active A */
    assert_int_equal(write_u8(r, 0x1F51u, 1u, RB_KB_CTRL_CLEAR), 0u);
    assert_memory_equal(&r->ff.mem[RB_KB_SLOT_RECORD], g_img, 100u);
    assert_int_equal(read_u32(r, 0x1F56u), 0x80u);
}

/* A single-bank part (erase stalls the CPU): no erase while driving; a
 * slot cleared while stopped takes a download while driving. */
static void test_no_stalling_erase_while_driving(void **state)
{
    (void)state;
    rig_t *r = fresh(4u);
    r->flash.erase_stalls_cpu = 1u;
    r->dl.driving = 1u;
    make_image(g_img, 400u, 0x99u, ROBOT_ID, 16u);
    uint32_t erases = r->ff.erases;
    assert_int_equal(seg_download(r, g_img, 400u, 0u), RB_SDO_AB_DEVICE_STATE);
    assert_int_equal(write_u8(r, 0x1F51u, 1u, RB_KB_CTRL_CLEAR), RB_SDO_AB_DEVICE_STATE);
    assert_int_equal(r->ff.erases, erases);
    r->dl.driving = 0u;
    assert_int_equal(write_u8(r, 0x1F51u, 1u, RB_KB_CTRL_CLEAR), 0u);
    r->dl.driving = 1u;
    assert_int_equal(seg_download(r, g_img, 400u, 0u), 0u);
    assert_int_equal(boundary(r), RB_KB_SLOT_A);
    assert_int_equal(read_u32(r, 0x1F56u), 0x99u);
}

static void test_busy_port_answer_sent_later(void **state)
{
    (void)state;
    rig_t *r = fresh(4u);
    r->fp.busy_sends = 2u;
    uint8_t q[8] = { 0x40u, 0x56u, 0x1Fu, 1u, 0, 0, 0, 0 };
    rb_can_frame_t a;
    assert_false(xchg(r, q, &a)); /* refused by the port, and again in the same ms's process */
    tick(r);
    assert_true(fault_port_take(&r->fp, &a));
    assert_int_equal(a.data[0], 0x43u);
    assert_int_equal(r->srv.cnt.tx_busy, 2u);
}

/*
 * A power cut at every KiB of programming (and in the record, and in an
 * erase): after the reboot the old image is the active one, byte for byte,
 * and a cut after the record's last byte leaves the new one active.
 */
static void test_power_cut_every_kib(void **state)
{
    (void)state;
    const uint32_t len = 5000u;
    make_image(g_img, 1200u, 0x01D0u, ROBOT_ID, 12u);
    make_image(g_img2, len, 0x0E30u, ROBOT_ID, 13u);
    uint32_t cuts = 0u;
    /* bytes programmed: the image (a multiple of 4 here), then the 16-byte record */
    const uint32_t total = len + 16u;
    for (uint32_t cut = 0u;; cut = cut + 1024u < total ? cut + 1024u : total) {
        rig_t *r = fresh(4u);
        assert_int_equal(seg_download(r, g_img, 1200u, 0u), 0u);
        assert_int_equal(boundary(r), RB_KB_SLOT_A);
        /* the power goes `cut` bytes into the new image's programming */
        fake_flash_cut_after(&r->ff, cut);
        blk_opts_t o = { 0 };
        uint32_t ab = blk_download(r, g_img2, len, &o);
        fake_flash_power_on(&r->ff);
        boot(r);
        cuts++;
        if (cut < total) {
            assert_int_equal(ab, RB_SDO_AB_HARDWARE);
            assert_int_equal(r->store.active, RB_KB_SLOT_A);
            assert_int_equal(read_u32(r, 0x1F56u), 0x01D0u);
            assert_memory_equal(&r->ff.mem[RB_KB_SLOT_RECORD], g_img, 1200u);
        } else {
            assert_int_equal(ab, 0u);
            assert_int_equal(r->store.active, RB_KB_SLOT_B);
            assert_int_equal(read_u32(r, 0x1F56u), 0x0E30u);
            break;
        }
    }
    assert_int_equal(cuts, 6u); /* 0, 1, 2, 3, 4 KiB and the whole */
    /* in the record itself: each of its 16 bytes */
    for (uint32_t k = 0u; k < 16u; k++) {
        rig_t *r = fresh(1u);
        assert_int_equal(seg_download(r, g_img, 1200u, 0u), 0u);
        assert_int_equal(boundary(r), RB_KB_SLOT_A);
        fake_flash_cut_after(&r->ff, len + k);
        assert_int_equal(seg_download(r, g_img2, len, 0u), RB_SDO_AB_HARDWARE);
        fake_flash_power_on(&r->ff);
        boot(r);
        assert_int_equal(r->store.active, RB_KB_SLOT_A);
    }
    /* in the erase of the free slot */
    rig_t *r = fresh(4u);
    assert_int_equal(seg_download(r, g_img, 1200u, 0u), 0u);
    assert_int_equal(boundary(r), RB_KB_SLOT_A);
    r->ff.cut_erase = 1u;
    assert_int_equal(seg_download(r, g_img2, len, 0u), RB_SDO_AB_HARDWARE);
    fake_flash_power_on(&r->ff);
    boot(r);
    assert_int_equal(r->store.active, RB_KB_SLOT_A);
    assert_int_equal(read_u32(r, 0x1F56u), 0x01D0u);
}

static void test_sequence_wraps(void **state)
{
    (void)state;
    rig_t *r = fresh(4u);
    make_image(g_img, 64u, 0x91u, ROBOT_ID, 14u);
    assert_int_equal(seg_download(r, g_img, 64u, 0u), 0u);
    assert_int_equal(boundary(r), RB_KB_SLOT_A);
    /* pretend A's sequence is 0xFFFFFFFF: rewrite its record by hand */
    uint8_t rec[16];
    put32(rec, RB_KB_SLOT_MAGIC);
    put32(rec + 4, 0xFFFFFFFFu);
    put32(rec + 8, 64u);
    put32(rec + 12, rb_crc16_update(0u, rec, 12u));
    memcpy(r->ff.mem, rec, 16u);
    boot(r);
    assert_int_equal(r->store.active_seq, 0xFFFFFFFFu);
    make_image(g_img2, 64u, 0x92u, ROBOT_ID, 15u);
    assert_int_equal(seg_download(r, g_img2, 64u, 0u), 0u);
    assert_int_equal(r->store.seq[1], 0u); /* wrapped, and newer than 0xFFFFFFFF */
    boot(r);
    assert_int_equal(r->store.active, RB_KB_SLOT_B);
    assert_int_equal(read_u32(r, 0x1F56u), 0x92u);
    /* a record with a bad CRC does not count */
    r->ff.mem[SLOT_SIZE + 13u] ^= 1u;
    boot(r);
    assert_int_equal(r->store.active, RB_KB_SLOT_A);
}

static void test_config_checks(void **state)
{
    (void)state;
    rig_t *r = fresh(4u);
    rb_kb_store_cfg_t bad = r->scfg;
    rb_kb_store_t st;
    bad.slot_size = 1000u; /* not a multiple of the sector */
    assert_int_equal(rb_kb_store_init(&st, &bad), RB_ERR_ARG);
    bad.slot_size = FAKE_FLASH_SIZE; /* two do not fit */
    assert_int_equal(rb_kb_store_init(&st, &bad), RB_ERR_ARG);
    bad = r->scfg;
    bad.bind = NULL;
    assert_int_equal(rb_kb_store_init(&st, &bad), RB_ERR_NULL);
    rb_co_sdo_server_cfg_t c = r->cfg;
    rb_co_sdo_server_t s;
    c.blksize = 0u;
    assert_int_equal(rb_co_sdo_server_init(&s, &c), RB_ERR_ARG);
    c.blksize = 128u;
    assert_int_equal(rb_co_sdo_server_init(&s, &c), RB_ERR_ARG);
    c = r->cfg;
    c.node_id = 0u;
    assert_int_equal(rb_co_sdo_server_init(&s, &c), RB_ERR_ARG);
    assert_int_equal(rb_kb_store_write(&r->store, g_img, 1u), RB_ERR_STATE);
    assert_int_equal(rb_kb_store_finish(&r->store), RB_ERR_STATE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_boot_default_and_reads),
        cmocka_unit_test(test_segmented_download_activates_at_boundary),
        cmocka_unit_test(test_block_download_and_alternation),
        cmocka_unit_test(test_block_lost_segment_is_sent_again),
        cmocka_unit_test(test_block_crc_error_keeps_old),
        cmocka_unit_test(test_toggle_error_aborts),
        cmocka_unit_test(test_bad_image_and_other_robot_refused),
        cmocka_unit_test(test_client_abort_and_timeout),
        cmocka_unit_test(test_program_control),
        cmocka_unit_test(test_no_stalling_erase_while_driving),
        cmocka_unit_test(test_busy_port_answer_sent_later),
        cmocka_unit_test(test_power_cut_every_kib),
        cmocka_unit_test(test_sequence_wraps),
        cmocka_unit_test(test_config_checks),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
