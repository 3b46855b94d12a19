/*
 * rb_kb_node.c - the controller's knowledge node wired once (rb_kb_node.h).
 */
#include "rb_kb_node.h"

#include <stddef.h>

rb_status_t rb_kb_node_init(rb_kb_node_t *n, rb_kb_store_t *store, uint32_t default_fp,
                            const rb_can_port_t *port, uint8_t node_id, uint8_t blksize,
                            uint16_t timeout_ms)
{
    if (n == NULL) {
        return RB_ERR_NULL;
    }
    rb_status_t st = rb_kb_download_init(&n->objects, store, default_fp);
    if (st != RB_OK) {
        return st;
    }
    rb_kb_download_od(&n->objects, &n->od);
    n->cfg = (rb_co_sdo_server_cfg_t){ port, &n->od, node_id, blksize, timeout_ms };
    return rb_co_sdo_server_init(&n->server, &n->cfg);
}
