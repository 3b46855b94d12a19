/*
 * rb_co_sdo_server.c - the CiA 301 SDO server of the controller's own node
 * (rb_co_sdo_server.h). Command bytes, as CiA 301 lays them out:
 *
 *   client -> server                      server -> client
 *   001 - n n e s   initiate download     011 0 0000  (0x60)
 *   000 t n n n c   download segment      001 t 0000  (0x20 | t << 4)
 *   010 0 0000      initiate upload       010 0 nn 1 1 (expedited, 4 - n bytes)
 *   110 0 0 cc s 0  initiate block dl.    101 0 0 sc 00 + blksize in byte 4 (0xA4)
 *   c seqno(7)      block segment         101 000 10 + ackseq, blksize (0xA2), per sub-block
 *   110 nnn 0 1     end block download    101 000 01 (0xA1), after the CRC checks
 *   100 0 0000      abort (either side), code in bytes 4..7
 */
#include "rb_co_sdo_server.h"

#include <stddef.h>

#include "rb_co_internal.h"
#include "rb_crc16.h"

#define CCS_SEGMENT 0u
#define CCS_DOWNLOAD 1u
#define CCS_UPLOAD 2u
#define CCS_BLOCK_DOWNLOAD 6u
#define SCS_SEGMENT_OK 0x20u
#define SCS_UPLOAD_EXPEDITED 0x43u /* | (4 - size) << 2 */
#define SCS_BLOCK_INIT_OK 0xA4u    /* sc = 1: the server checks the CRC */
#define SCS_BLOCK_ACK 0xA2u
#define SCS_BLOCK_END_OK 0xA1u
#define SEG_DATA 7u

static void answer(rb_co_sdo_server_t *s, const rb_can_frame_t *f)
{
    const rb_can_port_t *p = s->cfg->port;
    if (s->tx_pending) {
        s->cnt.tx_dropped++; /* a client waits for each answer: should not happen */
    }
    s->tx = *f;
    s->tx_pending = 1u;
    rb_status_t st = p->send(p->ctx, &s->tx);
    if (st == RB_ERR_BUSY) {
        s->cnt.tx_busy++;
        return; /* process() tries again */
    }
    s->tx_pending = 0u; /* sent, or the port is failing: the client's timeout decides */
}

static void answer_cmd(rb_co_sdo_server_t *s, uint8_t cmd, uint16_t index, uint8_t sub, uint32_t value)
{
    rb_can_frame_t f;
    rb_co_sdo_frame(RB_CO_COB_SDO_TX + s->cfg->node_id, cmd, index, sub, value, &f);
    answer(s, &f);
}

/* End the transfer in progress without telling the client (its abort, or
 * a new request that replaces it). */
static void drop_transfer(rb_co_sdo_server_t *s)
{
    if (s->state != (uint8_t)RB_SDO_SRV_IDLE) {
        s->cfg->od->write_abort(s->cfg->od->ctx);
    }
    s->state = (uint8_t)RB_SDO_SRV_IDLE;
}

/* Abort: tell the client (index/subindex of the transfer or request). */
static void abort_with(rb_co_sdo_server_t *s, uint16_t index, uint8_t sub, uint32_t code)
{
    drop_transfer(s);
    s->cnt.aborts_sent++;
    answer_cmd(s, RB_CO_SDO_ABORT, index, sub, code);
}

static void abort_transfer(rb_co_sdo_server_t *s, uint32_t code)
{
    abort_with(s, s->index, s->sub, code);
}

rb_status_t rb_co_sdo_server_init(rb_co_sdo_server_t *s, const rb_co_sdo_server_cfg_t *cfg)
{
    if (s == NULL || cfg == NULL || cfg->port == NULL || cfg->port->send == NULL || cfg->od == NULL ||
        cfg->od->read == NULL || cfg->od->write_begin == NULL || cfg->od->write_data == NULL ||
        cfg->od->write_end == NULL || cfg->od->write_abort == NULL) {
        return RB_ERR_NULL;
    }
    if (cfg->node_id < 1u || cfg->node_id > 127u || cfg->blksize < 1u ||
        cfg->blksize > RB_SDO_BLKSIZE_MAX || cfg->timeout_ms == 0u) {
        return RB_ERR_ARG;
    }
    *s = (rb_co_sdo_server_t){0};
    s->cfg = cfg;
    s->state = (uint8_t)RB_SDO_SRV_IDLE;
    return RB_OK;
}

/* Hand data to the object; 0 or the abort code (announced size enforced). */
static uint32_t take_data(rb_co_sdo_server_t *s, const uint8_t *data, uint8_t len)
{
    if (s->size != 0u && (uint32_t)len > s->size - s->taken) {
        return RB_SDO_AB_TOO_LONG;
    }
    uint32_t ab = len != 0u ? s->cfg->od->write_data(s->cfg->od->ctx, data, len) : 0u;
    s->taken += len;
    s->crc = rb_crc16_update(s->crc, data, len);
    return ab;
}

/* Close a download: the announced length, then the object's verdict. */
static void finish_download(rb_co_sdo_server_t *s, uint8_t ok_cmd, uint32_t now_ms)
{
    if (s->size != 0u && s->taken != s->size) {
        abort_transfer(s, RB_SDO_AB_LENGTH);
        return;
    }
    uint32_t ab = s->cfg->od->write_end(s->cfg->od->ctx, now_ms);
    s->state = (uint8_t)RB_SDO_SRV_IDLE;
    if (ab != 0u) {
        s->cnt.aborts_sent++;
        answer_cmd(s, RB_CO_SDO_ABORT, s->index, s->sub, ab); /* write_end closed it already */
        return;
    }
    s->cnt.downloads++;
    if (ok_cmd == RB_CO_SDO_SCS_DOWNLOAD_OK) {
        answer_cmd(s, ok_cmd, s->index, s->sub, 0u);
    } else {
        answer_cmd(s, ok_cmd, 0u, 0u, 0u); /* segment and block-end answers: bytes 1..7 reserved */
    }
}

/* The last data of a download is in: abort with ab, or close it. */
static void finish_unless(rb_co_sdo_server_t *s, uint32_t ab, uint8_t ok_cmd, uint32_t now_ms)
{
    if (ab != 0u) {
        abort_transfer(s, ab);
    } else {
        finish_download(s, ok_cmd, now_ms);
    }
}

static void begin_download(rb_co_sdo_server_t *s, const rb_can_frame_t *f, uint32_t size, uint32_t now_ms)
{
    drop_transfer(s);
    s->index = rb_co_get_u16(f->data, 1u);
    s->sub = f->data[3];
    s->size = size;
    s->taken = 0u;
    s->crc = 0u;
    s->toggle = 0u;
    s->seqno = 0u;
    s->held_len = 0u;
    s->last_ms = now_ms;
    uint32_t ab = s->cfg->od->write_begin(s->cfg->od->ctx, s->index, s->sub, size, now_ms);
    if (ab != 0u) {
        s->cnt.aborts_sent++;
        answer_cmd(s, RB_CO_SDO_ABORT, s->index, s->sub, ab); /* nothing opened: nothing to abort */
    }
    s->state = ab != 0u ? (uint8_t)RB_SDO_SRV_IDLE : (uint8_t)RB_SDO_SRV_SEGMENT;
}

static void on_initiate_download(rb_co_sdo_server_t *s, const rb_can_frame_t *f, uint32_t now_ms)
{
    uint8_t cmd = f->data[0];
    uint8_t expedited = (uint8_t)((cmd >> 1) & 1u);
    uint8_t sized = (uint8_t)(cmd & 1u);
    if (!expedited) {
        begin_download(s, f, sized ? rb_co_get_u32(f->data, 4u) : 0u, now_ms);
        if (s->state == (uint8_t)RB_SDO_SRV_SEGMENT) {
            answer_cmd(s, RB_CO_SDO_SCS_DOWNLOAD_OK, s->index, s->sub, 0u);
        }
        return;
    }
    uint8_t len = sized ? (uint8_t)(4u - ((cmd >> 2) & 3u)) : 4u;
    begin_download(s, f, len, now_ms);
    if (s->state != (uint8_t)RB_SDO_SRV_SEGMENT) {
        return; /* refused by write_begin, abort sent */
    }
    finish_unless(s, take_data(s, &f->data[4], len), RB_CO_SDO_SCS_DOWNLOAD_OK, now_ms);
}

static void on_segment(rb_co_sdo_server_t *s, const rb_can_frame_t *f, uint32_t now_ms)
{
    uint8_t cmd = f->data[0];
    if (s->state != (uint8_t)RB_SDO_SRV_SEGMENT) {
        abort_with(s, s->index, s->sub, RB_SDO_AB_CMD);
        return;
    }
    uint8_t t = (uint8_t)((cmd >> 4) & 1u);
    if (t != s->toggle) {
        abort_transfer(s, RB_SDO_AB_TOGGLE);
        return;
    }
    s->last_ms = now_ms;
    uint32_t ab = take_data(s, &f->data[1], (uint8_t)(SEG_DATA - ((cmd >> 1) & 7u)));
    if (ab != 0u) {
        abort_transfer(s, ab);
        return;
    }
    s->toggle ^= 1u;
    if ((cmd & 1u) != 0u) {
        finish_download(s, (uint8_t)(SCS_SEGMENT_OK | ((uint32_t)t << 4)), now_ms);
    } else {
        answer_cmd(s, (uint8_t)(SCS_SEGMENT_OK | ((uint32_t)t << 4)), 0u, 0u, 0u);
    }
}

static void on_upload(rb_co_sdo_server_t *s, const rb_can_frame_t *f)
{
    drop_transfer(s);
    uint16_t index = rb_co_get_u16(f->data, 1u);
    uint8_t sub = f->data[3];
    uint32_t value = 0u;
    uint8_t size = 0u;
    uint32_t ab = s->cfg->od->read(s->cfg->od->ctx, index, sub, &value, &size);
    if (ab == 0u && (size < 1u || size > 4u)) {
        ab = RB_SDO_AB_GENERAL; /* the object dictionary's bug: never a malformed answer */
    }
    if (ab != 0u) {
        abort_with(s, index, sub, ab);
        return;
    }
    if (size < 4u) {
        value &= (1u << (8u * size)) - 1u;
    }
    s->cnt.uploads++;
    answer_cmd(s, (uint8_t)(SCS_UPLOAD_EXPEDITED | ((4u - size) << 2)), index, sub, value);
}

static void on_block(rb_co_sdo_server_t *s, const rb_can_frame_t *f, uint32_t now_ms)
{
    uint8_t cmd = f->data[0];
    if ((cmd & 1u) == 0u) { /* initiate */
        if ((cmd & 0x18u) != 0u) {
            abort_with(s, rb_co_get_u16(f->data, 1u), f->data[3], RB_SDO_AB_CMD);
            return;
        }
        begin_download(s, f, (cmd & 2u) != 0u ? rb_co_get_u32(f->data, 4u) : 0u, now_ms);
        if (s->state != (uint8_t)RB_SDO_SRV_SEGMENT) {
            return;
        }
        s->state = (uint8_t)RB_SDO_SRV_BLOCK;
        s->client_crc = (uint8_t)((cmd >> 2) & 1u);
        answer_cmd(s, SCS_BLOCK_INIT_OK, s->index, s->sub, s->cfg->blksize);
        return;
    }
    /* end of block download: 110 nnn 0 1 */
    if (s->state != (uint8_t)RB_SDO_SRV_BLOCK_END) {
        abort_with(s, s->index, s->sub, RB_SDO_AB_CMD);
        return;
    }
    s->last_ms = now_ms;
    uint8_t unused = (uint8_t)((cmd >> 2) & 7u);
    uint32_t ab = take_data(s, s->held, (uint8_t)(s->held_len - unused));
    if (ab == 0u && s->client_crc && s->crc != rb_co_get_u16(f->data, 1u)) {
        ab = RB_SDO_AB_CRC;
    }
    finish_unless(s, ab, SCS_BLOCK_END_OK, now_ms);
}

/* One segment of a sub-block: in sequence it is taken (the one with c = 1
 * is held back until the end request says how many of its bytes count);
 * out of sequence it is dropped and the acknowledgement names the last
 * good one, so the client sends again from there (CiA 301 7.2.4.3.10). */
static void on_block_segment(rb_co_sdo_server_t *s, const rb_can_frame_t *f, uint32_t now_ms)
{
    uint8_t cmd = f->data[0];
    uint8_t seq = (uint8_t)(cmd & 0x7Fu);
    uint8_t last = (uint8_t)(cmd >> 7);
    if (seq == 0u || seq > s->cfg->blksize) {
        abort_transfer(s, RB_SDO_AB_SEQNO);
        return;
    }
    s->last_ms = now_ms;
    uint8_t in_order = (uint8_t)(seq == (uint8_t)(s->seqno + 1u));
    if (in_order) {
        s->seqno = seq;
        if (last) {
            for (uint8_t i = 0u; i < SEG_DATA; i++) {
                s->held[i] = f->data[1u + i];
            }
            s->held_len = SEG_DATA;
        } else {
            uint32_t ab = take_data(s, &f->data[1], SEG_DATA);
            if (ab != 0u) {
                abort_transfer(s, ab);
                return;
            }
        }
    } else {
        s->cnt.resent_segments++;
    }
    if (seq == s->cfg->blksize || last) {
        rb_can_frame_t ack;
        rb_co_sdo_frame(RB_CO_COB_SDO_TX + s->cfg->node_id, SCS_BLOCK_ACK, 0u, 0u, 0u, &ack);
        ack.data[1] = s->seqno;        /* ackseq: the last segment taken */
        ack.data[2] = s->cfg->blksize; /* the next sub-block's size */
        answer(s, &ack);
        if (last && in_order) {
            s->state = (uint8_t)RB_SDO_SRV_BLOCK_END;
        }
        s->seqno = 0u;
    }
}

rb_status_t rb_co_sdo_server_rx(rb_co_sdo_server_t *s, const rb_can_frame_t *f, uint32_t now_ms)
{
    if (s == NULL || s->cfg == NULL || f == NULL) {
        return RB_ERR_NULL;
    }
    if (f->id != RB_CO_COB_SDO_RX + s->cfg->node_id || (f->flags & RB_CAN_FLAG_EFF) != 0u) {
        return RB_NO_DATA;
    }
    s->cnt.requests++;
    if (f->dlc != 8u || (f->flags & (RB_CAN_FLAG_RTR | RB_CAN_FLAG_ERR)) != 0u) {
        return RB_OK; /* CiA 301: an SDO is 8 bytes; anything else is not a request */
    }
    uint8_t cmd = f->data[0];
    if (cmd == RB_CO_SDO_ABORT) { /* in a sub-block too: sequence number 0 does not exist */
        s->cnt.aborts_rcvd++;
        drop_transfer(s);
        return RB_OK;
    }
    if (s->state == (uint8_t)RB_SDO_SRV_BLOCK) {
        on_block_segment(s, f, now_ms); /* every frame of a sub-block is a segment */
        return RB_OK;
    }
    switch (cmd >> 5) {
    case CCS_SEGMENT:
        on_segment(s, f, now_ms);
        break;
    case CCS_DOWNLOAD:
        on_initiate_download(s, f, now_ms);
        break;
    case CCS_UPLOAD:
        on_upload(s, f);
        break;
    case CCS_BLOCK_DOWNLOAD:
        on_block(s, f, now_ms);
        break;
    default: /* upload segment without an upload, block upload, ... */
        abort_with(s, rb_co_get_u16(f->data, 1u), f->data[3], RB_SDO_AB_CMD);
        break;
    }
    return RB_OK;
}

rb_status_t rb_co_sdo_server_process(rb_co_sdo_server_t *s, uint32_t now_ms)
{
    if (s == NULL || s->cfg == NULL) {
        return RB_ERR_NULL;
    }
    if (s->tx_pending) {
        const rb_can_port_t *p = s->cfg->port;
        rb_status_t st = p->send(p->ctx, &s->tx);
        if (st == RB_ERR_BUSY) {
            s->cnt.tx_busy++;
        } else {
            s->tx_pending = 0u;
        }
    }
    if (s->state != (uint8_t)RB_SDO_SRV_IDLE &&
        rb_co_elapsed(now_ms, s->last_ms) > (int32_t)s->cfg->timeout_ms) {
        s->cnt.timeouts++;
        abort_transfer(s, RB_SDO_AB_TIMEOUT);
    }
    return RB_OK;
}
