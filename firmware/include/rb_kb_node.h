/*
 * rb_kb_node.h - the controller's knowledge node: the CiA 302-3 program
 * download objects over the slot store (rb_kb_download.h), their object
 * dictionary, and the SDO server that carries them (rb_co_sdo_server.h).
 *
 * One wiring for the board (rb_app), robutt-sim (host_sim/hs_download.c)
 * and the tests' rig, so that what the tests drive frame by frame is the
 * very object graph the board runs. The callers keep what differs: which
 * port the server answers on, its block size and its timeout.
 */
#ifndef RB_KB_NODE_H
#define RB_KB_NODE_H

#include <stdint.h>

#include "rb_can_port.h"
#include "rb_co_sdo_server.h"
#include "rb_kb_download.h"
#include "rb_kb_store.h"
#include "rb_status.h"

typedef struct {
    rb_kb_download_t objects;    /* 0x1F50 / 51 / 56 / 57 over the store */
    rb_co_od_t od;               /* the objects' callbacks, ctx = &objects */
    rb_co_sdo_server_cfg_t cfg;  /* the server keeps a pointer to it */
    rb_co_sdo_server_t server;
} rb_kb_node_t;

/*
 * Wire n: the objects on store (rb_kb_store_init done), the server for
 * node_id answering on port, offering blksize segments per sub-block and
 * aborting a transfer after timeout_ms of silence. default_fp is the
 * compiled-in knowledge's fingerprint (0x1F56 while it runs). RB_OK, or
 * the refusal of rb_kb_download_init / rb_co_sdo_server_init (RB_ERR_NULL,
 * RB_ERR_ARG); n is then unusable.
 */
rb_status_t rb_kb_node_init(rb_kb_node_t *n, rb_kb_store_t *store, uint32_t default_fp,
                            const rb_can_port_t *port, uint8_t node_id, uint8_t blksize,
                            uint16_t timeout_ms);

#endif /* RB_KB_NODE_H */
