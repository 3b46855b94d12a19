/*
 * rb_co_sdo.c - the boot of each drive: NMT reset, boot-up, the start-up
 * SDO list (expedited downloads, one outstanding request per drive, the
 * three drives in parallel), then NMT start.
 *
 * An abort is a definite answer and latches RB_CO_FAULT_SDO_ABORT at once;
 * a missing answer is retried robot->sdo_retries times, then the master
 * aborts the transfer itself (0x05040000, as CiA 301 asks of a client)
 * and latches RB_CO_FAULT_SDO_TIMEOUT.
 */
#include "rb_co_internal.h"

#include <stddef.h>

#define SDO_CCS_DOWNLOAD_1 0x2Fu /* initiate download, expedited, 1 byte */
#define SDO_CCS_DOWNLOAD_2 0x2Bu
#define SDO_CCS_DOWNLOAD_4 0x23u

static uint8_t download_cmd(uint8_t size)
{
    return size == 1u ? SDO_CCS_DOWNLOAD_1 : (size == 2u ? SDO_CCS_DOWNLOAD_2 : SDO_CCS_DOWNLOAD_4);
}

static void send_request(rb_co_master_t *m, rb_co_node_t *n, uint32_t now_ms)
{
    const rb_sdo_entry_t *e = &m->robot->sdo[n->sdo_step];
    uint32_t value = e->value + (e->add_node_id ? (uint32_t)n->node_id : 0u);
    rb_can_frame_t f;
    if (e->size < 4u) {
        value &= (1u << (8u * e->size)) - 1u; /* unused bytes stay zero */
    }
    rb_co_sdo_frame(RB_CO_COB_SDO_RX + n->node_id, download_cmd(e->size), e->index, e->subindex, value,
                    &f);
    rb_co_send(m, &f, now_ms);
    n->sdo_pending = 1u;
    n->sdo_sent_ms = now_ms;
    n->sdo_tries++;
}

static void fail(rb_co_master_t *m, rb_co_node_t *n, rb_co_fault_t code, uint32_t detail, uint32_t now_ms)
{
    n->sdo_pending = 0u;
    rb_co_node_enter(n, RB_CO_NODE_FAILED, now_ms);
    rb_co_latch(m, code, n->node_id, detail, now_ms);
}

void rb_co_on_bootup(rb_co_master_t *m, rb_co_node_t *n, uint32_t now_ms)
{
    if (n->state == (uint8_t)RB_CO_NODE_CONFIG || n->state == (uint8_t)RB_CO_NODE_STARTED) {
        /* it lost everything we wrote: configure again, but motion only
         * comes back with an explicit fault reset */
        rb_co_latch(m, RB_CO_FAULT_REBOOT, n->node_id, n->state, now_ms);
    }
    rb_co_node_enter(n, RB_CO_NODE_CONFIG, now_ms);
    n->nmt = RB_NMT_PREOP;
    n->ds402 = (uint8_t)RB_DS402_UNKNOWN;
    n->statusword = 0u;
    n->vel_actual = 0;
    n->sdo_step = 0u;
    n->sdo_pending = 0u;
    n->sdo_tries = 0u;
    n->last_hb_ms = now_ms;
}

void rb_co_on_sdo(rb_co_master_t *m, rb_co_node_t *n, const rb_can_frame_t *f, uint32_t now_ms)
{
    const rb_sdo_entry_t *e;
    uint8_t cmd;
    if (f->dlc != 8u) {
        m->cnt.malformed++;
        return;
    }
    if (n->state != (uint8_t)RB_CO_NODE_CONFIG || !n->sdo_pending) {
        m->cnt.unexpected++;
        return;
    }
    e = &m->robot->sdo[n->sdo_step];
    if (rb_co_get_u16(f->data, 1u) != e->index || f->data[3] != e->subindex) {
        m->cnt.unexpected++; /* an answer to something we did not ask (now) */
        return;
    }
    cmd = f->data[0];
    if (cmd == RB_CO_SDO_SCS_DOWNLOAD_OK) {
        n->sdo_pending = 0u;
        n->sdo_tries = 0u;
        n->sdo_step++;
    } else if (cmd == RB_CO_SDO_ABORT) {
        n->sdo_abort = rb_co_get_u32(f->data, 4u);
        fail(m, n, RB_CO_FAULT_SDO_ABORT, n->sdo_abort, now_ms);
    } else {
        m->cnt.malformed++; /* wrong server command: the timeout decides */
    }
}

void rb_co_boot_service(rb_co_master_t *m, uint32_t now_ms)
{
    const rb_robot_t *r = m->robot;
    unsigned i;
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        rb_co_node_t *n = &m->node[i];
        switch ((rb_co_node_state_t)n->state) {
        case RB_CO_NODE_RESET:
            rb_co_nmt(m, RB_NMT_CMD_RESET_NODE, n->node_id, now_ms);
            rb_co_node_enter(n, RB_CO_NODE_WAIT_BOOT, now_ms);
            break;
        case RB_CO_NODE_WAIT_BOOT:
            if (rb_co_elapsed(now_ms, n->t_state_ms) > (int32_t)r->boot_timeout_ms) {
                fail(m, n, RB_CO_FAULT_BOOT_TIMEOUT, 0u, now_ms);
            }
            break;
        case RB_CO_NODE_CONFIG:
            if (n->sdo_pending) {
                if (rb_co_elapsed(now_ms, n->sdo_sent_ms) < (int32_t)r->sdo_timeout_ms) {
                    break;
                }
                if (n->sdo_tries <= r->sdo_retries) {
                    m->cnt.sdo_retries++;
                    send_request(m, n, now_ms);
                } else {
                    const rb_sdo_entry_t *e = &r->sdo[n->sdo_step];
                    rb_can_frame_t f;
                    rb_co_sdo_frame(RB_CO_COB_SDO_RX + n->node_id, RB_CO_SDO_ABORT, e->index, e->subindex,
                                    RB_SDO_ABORT_TIMEOUT, &f);
                    rb_co_send(m, &f, now_ms);
                    fail(m, n, RB_CO_FAULT_SDO_TIMEOUT,
                         ((uint32_t)e->index << 8) | e->subindex, now_ms);
                }
            } else if (n->sdo_step < r->n_sdo) {
                send_request(m, n, now_ms);
            } else {
                rb_co_nmt(m, RB_NMT_CMD_START, n->node_id, now_ms);
                rb_co_node_enter(n, RB_CO_NODE_STARTED, now_ms);
                n->nmt = 0xFFu; /* only heartbeats after the start count */
                n->last_hb_ms = now_ms;
                n->last_tpdo_ms = now_ms;
            }
            break;
        default:
            break;
        }
    }
}
