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

#include "rb_crc16.h"
#include "rig.h"

#define ROBOT_ID 0x0B07u
#define DEFAULT_FP 0xDEFA0001u
#define SLOT_SIZE 16384u

/* ---- Fake images ------------------------------------------------------ */

#define FAKE_MAGIC 0x494B4146u /* "FAKI" */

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

/* 0x1F57's value as the objects hold it (no request: inside a sub-block
 * every frame is taken as a segment). */
static uint32_t read_u32_raw_bits(rig_t *r)
{
    return rb_kb_download_flash_status(&r->kbn.objects) & 1u;
}

static rig_t g_rig; /* large (the port's log): static */

static rig_t *fresh(uint32_t prog_size)
{
    static fake_bind_t fb;
    rig_t *r = &g_rig;
    fb = (fake_bind_t){0};
    r->bind = fake_bind;
    r->bind_ctx = &fb;
    r->slot_size = SLOT_SIZE;
    r->default_fp = DEFAULT_FP;
    rig_fresh(r, prog_size);
    return r;
}

static void boot(rig_t *r)
{
    rig_boot(r);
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
    assert_int_equal(rb_co_sdo_server_rx(&r->kbn.server, &other, r->now), RB_NO_DATA);
}

static void test_segmented_download_activates_at_boundary(void **state)
{
    (void)state;
    rig_t *r = fresh(4u);
    make_image(g_img, 3001u, 0x11112222u, ROBOT_ID, 1u);
    assert_int_equal(seg_download(r, g_img, 3001u, 0u), 0u);
    /* 3001 bytes = 428 full segments + 5: 429 segments, 430 answers */
    assert_int_equal(r->kbn.server.cnt.requests, 430u);
    assert_int_equal(r->kbn.server.cnt.downloads, 1u);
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
    assert_int_equal(r->kbn.server.cnt.resent_segments, 127u - 5u);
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
    assert_int_equal(r->kbn.server.state, RB_SDO_SRV_IDLE);
    assert_int_equal(r->kbn.objects.in_progress, 0u);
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
    assert_int_equal(r->kbn.server.state, RB_SDO_SRV_BLOCK);
    assert_int_equal(r->kbn.objects.in_progress, 1u);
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
    assert_int_equal(r->kbn.server.cnt.timeouts, 1u);
    assert_int_equal(r->kbn.objects.in_progress, 0u);
    assert_int_equal(boundary(r), 0xEEu);
    /* a client abort mid-segmented transfer: no answer, nothing committed */
    uint8_t q[8] = { 0x21u, 0x50u, 0x1Fu, 1u, 0, 0, 0, 0 };
    put32(&q[4], 3000u);
    assert_true(xchg(r, q, &a));
    uint8_t seg[8] = { 0x00u, 1, 2, 3, 4, 5, 6, 7 };
    assert_true(xchg(r, seg, &a));
    uint8_t ab[8] = { 0x80u, 0x50u, 0x1Fu, 1u, 0x00u, 0x00u, 0x00u, 0x08u };
    assert_false(xchg(r, ab, &a));
    assert_int_equal(r->kbn.server.state, RB_SDO_SRV_IDLE);
    assert_int_equal(r->kbn.server.cnt.aborts_rcvd, 1u);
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
    r->kbn.objects.driving = 1u;
    make_image(g_img, 400u, 0x99u, ROBOT_ID, 16u);
    uint32_t erases = r->ff.erases;
    assert_int_equal(seg_download(r, g_img, 400u, 0u), RB_SDO_AB_DEVICE_STATE);
    assert_int_equal(write_u8(r, 0x1F51u, 1u, RB_KB_CTRL_CLEAR), RB_SDO_AB_DEVICE_STATE);
    assert_int_equal(r->ff.erases, erases);
    r->kbn.objects.driving = 0u;
    assert_int_equal(write_u8(r, 0x1F51u, 1u, RB_KB_CTRL_CLEAR), 0u);
    r->kbn.objects.driving = 1u;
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
    assert_int_equal(r->kbn.server.cnt.tx_busy, 2u);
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
    rb_co_sdo_server_cfg_t c = r->kbn.cfg;
    rb_co_sdo_server_t s;
    c.blksize = 0u;
    assert_int_equal(rb_co_sdo_server_init(&s, &c), RB_ERR_ARG);
    c.blksize = 128u;
    assert_int_equal(rb_co_sdo_server_init(&s, &c), RB_ERR_ARG);
    c = r->kbn.cfg;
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
