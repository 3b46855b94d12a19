/*
 * rig.c - the download path on a test bus and the tests' SDO client (rig.h).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "rb_crc16.h"
#include "rig.h"

void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}


void rig_boot(rig_t *r)
{
    r->scfg = (rb_kb_store_cfg_t){ &r->flash, r->slot_size, r->bind, r->bind_ctx };
    assert_int_equal(rb_kb_store_init(&r->store, &r->scfg), RB_OK);
    fault_port_init(&r->fp, &r->port);
    assert_int_equal(rb_kb_node_init(&r->kbn, &r->store, r->default_fp, &r->port, NODE, BLKSIZE, TIMEOUT_MS),
                     RB_OK);
}

void rig_fresh(rig_t *r, uint32_t prog_size)
{
    rig_t keep = { .bind = r->bind, .bind_ctx = r->bind_ctx, .slot_size = r->slot_size,
                   .default_fp = r->default_fp };
    memset(r, 0, sizeof *r);
    r->bind = keep.bind;
    r->bind_ctx = keep.bind_ctx;
    r->slot_size = keep.slot_size;
    r->default_fp = keep.default_fp;
    fake_flash_init(&r->ff, &r->flash, prog_size);
    r->now = 1000u;
    rig_boot(r);
}

/* What the node does in one ms: read the bus, service the server. */
/* The next frame the node sent on the answer COB-ID (a whole node also
 * sends heartbeats, NMT, ...: skipped). */
static int take_answer(rig_t *r, rb_can_frame_t *a)
{
    while (fault_port_take(&r->fp, a)) {
        if (a->id == ANS) {
            return 1;
        }
        r->other_frames++;
    }
    return 0;
}

/* What the node offers block clients: the rig's server, or r->blksize. */
static uint8_t rig_blksize(const rig_t *r)
{
    return r->blksize != 0u ? r->blksize : (uint8_t)BLKSIZE;
}

void tick(rig_t *r)
{
    rb_can_frame_t f;
    fault_port_set_time(&r->fp, r->now);
    if (r->node != NULL) {
        r->node(r); /* a whole controller reads the bus itself */
        r->now++;
        return;
    }
    while (r->port.recv(r->port.ctx, &f) == RB_OK) {
        rb_status_t st = rb_co_sdo_server_rx(&r->kbn.server, &f, r->now);
        assert_true(st == RB_OK || st == RB_NO_DATA);
    }
    assert_int_equal(rb_co_sdo_server_process(&r->kbn.server, r->now), RB_OK);
    r->now++;
}

void inject(rig_t *r, const uint8_t d[8])
{
    rb_can_frame_t f = { REQ, 8u, 0u, { 0 } };
    memcpy(f.data, d, 8u);
    fault_port_inject(&r->fp, &f);
}

/* Send a request, run a ms; 1 and the answer if the node sent one. */
int xchg(rig_t *r, const uint8_t d[8], rb_can_frame_t *ans)
{
    inject(r, d);
    tick(r);
    if (!take_answer(r, ans)) {
        return 0;
    }
    assert_int_equal(ans->id, ANS);
    assert_int_equal(ans->dlc, 8u);
    rb_can_frame_t extra;
    assert_false(take_answer(r, &extra)); /* one answer per request */
    return 1;
}

uint32_t abort_code(const rb_can_frame_t *a)
{
    return a->data[0] == 0x80u ? get32(&a->data[4]) : 0u;
}

/* Expedited upload: the value, or fail with the abort. */
uint32_t upload(rig_t *r, uint16_t index, uint8_t sub, uint32_t *abort_out)
{
    uint8_t q[8] = { 0x40u, (uint8_t)index, (uint8_t)(index >> 8), sub, 0, 0, 0, 0 };
    rb_can_frame_t a;
    assert_true(xchg(r, q, &a));
    assert_int_equal(a.data[1] | (a.data[2] << 8), index);
    assert_int_equal(a.data[3], sub);
    *abort_out = abort_code(&a);
    return *abort_out != 0u ? 0u : get32(&a.data[4]);
}

uint32_t read_u32(rig_t *r, uint16_t index)
{
    uint32_t ab = 1u;
    uint32_t v = upload(r, index, 1u, &ab);
    assert_int_equal(ab, 0u);
    return v;
}

/* Expedited download of one byte: 0 or the abort code. */
uint32_t write_u8(rig_t *r, uint16_t index, uint8_t sub, uint8_t v)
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
uint32_t seg_download(rig_t *r, const uint8_t *data, uint32_t len, uint32_t toggle_error_at)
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

/* Block download (CiA 301 7.2.4.3.10, with CRC) of data to 0x1F50 sub 1:
 * 0 or the abort code; every acknowledgement checked. */
uint32_t blk_download(rig_t *r, const uint8_t *data, uint32_t len, blk_opts_t *o)
{
    uint8_t q[8] = { 0xC6u, 0x50u, 0x1Fu, 1u, 0, 0, 0, 0 }; /* cc = 1, s = 1 */
    rb_can_frame_t a;
    put32(&q[4], len);
    assert_true(xchg(r, q, &a));
    if (a.data[0] == 0x80u) {
        return abort_code(&a);
    }
    assert_memory_equal(a.data, ((uint8_t[8]){ 0xA4u, 0x50u, 0x1Fu, 1u, rig_blksize(r), 0, 0, 0 }), 8u);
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
                assert_false(take_answer(r, &a));
            } else {
                inject(r, q);
                tick(r);
                answered = take_answer(r, &a);
            }
            if (answered || last) {
                break;
            }
        }
        if (!answered) {
            tick(r);
            answered = take_answer(r, &a);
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
        assert_int_equal(blksize, rig_blksize(r));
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
uint8_t boundary(rig_t *r)
{
    uint8_t slot = 0xEEu;
    rb_status_t st = rb_kb_download_boundary(&r->kbn.objects, &slot);
    assert_true(st == RB_OK || st == RB_NO_DATA);
    return st == RB_OK ? slot : 0xEEu;
}

