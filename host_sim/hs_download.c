/* hs_download.c - see hs_download.h. */
#include "hs_download.h"

#include <stddef.h>
#include <string.h>

#include "hs_diag.h"

rb_status_t hs_download_open(hs_download_t *d, const char *flash_path, const rb_robot_t *robot,
                             const rb_kb_t *default_kb)
{
    memset(d, 0, sizeof *d);
    d->file.fd = -1;
    d->default_kb = default_kb;
    rb_status_t st = hs_flash_file_open(&d->file, flash_path, &d->flash);
    if (st != RB_OK)
        return st;
    st = rb_kb_binder_init(&d->binder, robot);
    if (st != RB_OK)
        return st;
    /* one slot per sector, as on the STM32F4 */
    d->scfg = (rb_kb_store_cfg_t){ &d->flash, HS_FLASH_SECTOR, rb_kb_binder_bind, &d->binder };
    st = rb_kb_store_init(&d->store, &d->scfg);
    if (st != RB_OK) {
        hs_diag_error(flash_path, 0, "cannot read the knowledge slots: status %d", (int)st);
        return RB_ERR_IO;
    }
    return RB_OK;
}

void hs_download_close(hs_download_t *d)
{
    hs_flash_file_close(&d->file);
}

const rb_kb_t *hs_download_boot_kb(hs_download_t *d)
{
    const rb_kb_t *kb = rb_kb_binder_activate(&d->binder, &d->store, d->store.active, d->default_kb);
    return kb != NULL ? kb : d->default_kb; /* bound a moment ago: cannot fail */
}

static rb_status_t tap_recv(void *ctx, rb_can_frame_t *frame)
{
    hs_download_t *d = ctx;
    uint32_t now = *d->now_ms;
    (void)rb_co_sdo_server_process(&d->node.server, now); /* timeouts, a refused answer */
    for (unsigned i = 0; i < HS_DL_TAP_SCAN; i++) {
        rb_status_t st = d->bus.recv(d->bus.ctx, frame);
        if (st != RB_OK)
            return st;
        if (rb_co_sdo_server_rx(&d->node.server, frame, now) == RB_NO_DATA)
            return RB_OK; /* the master's */
    }
    return RB_NO_DATA; /* the rest waits for the next call */
}

static rb_status_t tap_send(void *ctx, const rb_can_frame_t *frame)
{
    hs_download_t *d = ctx;
    return d->bus.send(d->bus.ctx, frame);
}

static rb_status_t tap_bus_state(void *ctx, rb_bus_state_t *state)
{
    hs_download_t *d = ctx;
    return d->bus.bus_state(d->bus.ctx, state);
}

static rb_status_t tap_recover(void *ctx)
{
    hs_download_t *d = ctx;
    return d->bus.recover != NULL ? d->bus.recover(d->bus.ctx) : RB_OK;
}

rb_status_t hs_download_tap(hs_download_t *d, rb_can_port_t *port, const uint32_t *now_ms, uint8_t node_id)
{
    d->bus = *port;
    d->now_ms = now_ms;
    /* as patient as robutt-gen upload (5 s): a host, or an emulated guest, may stall a client for
     * longer than a board's bus would */
    rb_status_t st = rb_kb_node_init(&d->node, &d->store, d->default_kb->fingerprint, &d->bus, node_id,
                                     RB_SDO_BLKSIZE_MAX, HS_DL_SDO_TIMEOUT_MS);
    if (st != RB_OK)
        return st;
    port->ctx = d;
    port->send = tap_send;
    port->recv = tap_recv;
    port->bus_state = tap_bus_state;
    port->recover = tap_recover;
    return RB_OK;
}

rb_status_t hs_download_step(hs_download_t *d, rb_engine_t *eng, uint8_t driving, uint32_t step)
{
    d->node.objects.driving = driving;
    uint8_t slot = RB_KB_SLOT_DEFAULT;
    if (rb_kb_download_boundary(&d->node.objects, &slot) != RB_OK)
        return RB_OK;
    const rb_kb_t *kb = rb_kb_binder_activate(&d->binder, &d->store, slot, d->default_kb);
    if (kb == NULL || rb_engine_init(eng, kb) != RB_OK) {
        (void)rb_engine_init(eng, d->default_kb); /* bound and checked, yet refused: the default */
        return RB_ERR_KB;
    }
    d->activations++;
    d->last_activation_step = step;
    return RB_OK;
}
