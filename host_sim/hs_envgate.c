/* hs_envgate.c - see hs_envgate.h. */
#include "hs_envgate.h"

#include <stddef.h>
#include <string.h>

rb_status_t hs_envgate_init(hs_envgate_t *g, uint32_t stale_ms)
{
    if (g == NULL)
        return RB_ERR_NULL;
    memset(g, 0, sizeof *g);
    return rb_envlink_rx_init(&g->rx, stale_ms);
}

rb_status_t hs_envgate_arrive(hs_envgate_t *g, const rb_snapshot_t *snap, uint32_t now_ms)
{
    static rb_can_frame_t frames[RB_ENVLINK_MAX_FRAMES];
    uint16_t n = 0;
    if (g == NULL || snap == NULL)
        return RB_ERR_NULL;
    rb_status_t st = rb_envlink_encode(snap, NULL, frames, RB_ENVLINK_MAX_FRAMES, &n);
    for (uint16_t i = 0; st == RB_OK && i < n; i++)
        st = rb_envlink_rx_frame(&g->rx, &frames[i], now_ms);
    if (st == RB_OK && !(g->rx.have_newest && g->rx.newest_ms == now_ms && g->rx.newest.seq == snap->seq))
        st = RB_ERR_STATE; /* the end frame did not publish it */
    if (st != RB_OK)
        g->refused++;
    return st;
}

int hs_envgate_fresh(const hs_envgate_t *g, uint32_t now_ms, uint32_t *arrival_ms)
{
    const rb_snapshot_t *snap = NULL;
    if (g == NULL || rb_envlink_rx_peek(&g->rx, now_ms, &snap) != RB_OK)
        return 0;
    if (arrival_ms != NULL)
        *arrival_ms = g->rx.newest_ms;
    return 1;
}
