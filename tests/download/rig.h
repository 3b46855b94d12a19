/*
 * rig.h - the download path of one node on a test bus, and a CiA 301 SDO
 * client written for the tests (every answer checked on the way): the
 * fake flash, the two slots, the CiA 302-3 objects and the SDO server,
 * reached only through the fault-injecting CAN port (fault_port.h).
 * The test picks the bind callback (rig_t.bind, .bind_ctx) before rig_boot.
 */
#ifndef RIG_H
#define RIG_H

#include <stdint.h>

#include "fake_flash.h"
#include "fault_port.h"
#include "rb_kb_node.h"
#include "rb_kb_store.h"

#define NODE 0x7Fu
#define REQ (0x600u + NODE)
#define ANS (0x580u + NODE)
#define TIMEOUT_MS 500u
#define BLKSIZE 127u

typedef struct {
    fake_flash_t ff;
    rb_flash_port_t flash;
    rb_status_t (*bind)(void *ctx, uint8_t slot, const uint8_t *image, uint32_t length, uint32_t *fp);
    void *bind_ctx;
    uint32_t slot_size;
    uint32_t default_fp;
    rb_kb_store_cfg_t scfg;
    rb_kb_store_t store;
    rb_kb_node_t kbn;       /* the objects and their server, as the board wires them */
    fault_port_t fp;
    rb_can_port_t port;
    uint32_t now;
    /* NULL: tick services the rig's own server. Else a whole controller
     * (rb_app) on r->port, run for one ms by this call. */
    void (*node)(void *r);
    void *node_ctx;
    uint32_t other_frames;  /* frames of the node that were not SDO answers */
    uint8_t blksize;        /* the node's sub-block size, 0: BLKSIZE */
} rig_t;

typedef struct {
    uint8_t drop_seq;     /* this sequence number of the first sub-block is lost once (0: none) */
    uint8_t bad_crc;      /* the end request carries a wrong CRC */
    uint8_t stop_after;   /* give up silently after this many segments (0: no) */
    uint32_t subblocks;   /* out: acknowledgements received */
    uint32_t resent;      /* out: segments sent again */
} blk_opts_t;

void put32(uint8_t *p, uint32_t v);
uint32_t get32(const uint8_t *p);

/* Empty flash (prog_size bytes a unit), then rig_boot. The caller has set
 * bind, bind_ctx, slot_size and default_fp in *r (the rest is cleared). */
void rig_fresh(rig_t *r, uint32_t prog_size);
/* Store, objects and server on the flash as it is (a reboot). */
void rig_boot(rig_t *r);
/* One ms of the node: read the bus, service the server (or r->node). */
void tick(rig_t *r);
void inject(rig_t *r, const uint8_t d[8]);
/* Send a request, run a ms; 1 and the answer if the node sent one. */
int xchg(rig_t *r, const uint8_t d[8], rb_can_frame_t *ans);
uint32_t abort_code(const rb_can_frame_t *a);
/* Expedited upload: the value, or 0 with *abort_out set. */
uint32_t upload(rig_t *r, uint16_t index, uint8_t sub, uint32_t *abort_out);
uint32_t read_u32(rig_t *r, uint16_t index);
/* Expedited download of one byte: 0 or the abort code. */
uint32_t write_u8(rig_t *r, uint16_t index, uint8_t sub, uint8_t v);
/* Segmented download to 0x1F50 sub 1: 0 or the abort code.
 * toggle_error_at: the segment (1-based) that carries the wrong toggle. */
uint32_t seg_download(rig_t *r, const uint8_t *data, uint32_t len, uint32_t toggle_error_at);
/* Block download (with CRC) to 0x1F50 sub 1: 0, the abort code, or
 * 0xFFFFFFFF when o->stop_after made the client go silent. */
uint32_t blk_download(rig_t *r, const uint8_t *data, uint32_t len, blk_opts_t *o);
/* Activation as the app does it, between two steps: the slot, or 0xEE. */
uint8_t boundary(rig_t *r);

#endif /* RIG_H */
