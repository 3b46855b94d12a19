/*
 * hs_envgate.h - the board's perception gate on the host.
 *
 * On the board (firmware/app/rb_app.c) a snapshot counts from its arrival:
 * each control period takes the newest one with rb_envlink_rx_peek, and once
 * it is older than robot->env_timeout_ms the period sends wheels 0 and does
 * not call rb_co_master_env_fresh, so the master latches ENV_STALE. The host
 * does not re-implement that rule: every snapshot it accepts goes through
 * the firmware's own encoder and decoder (rb_envlink_encode ->
 * rb_envlink_rx_frame, stamped with its arrival time), and every period asks
 * the same rb_envlink_rx_peek. A snapshot the link cannot carry never
 * reaches the board, so it never refreshes the gate here either.
 */
#ifndef HS_ENVGATE_H
#define HS_ENVGATE_H

#include <stdint.h>

#include "rb_envlink.h"

typedef struct {
    rb_envlink_rx_t rx;
    uint32_t refused; /* snapshots the link could not carry (counted, not fresh) */
} hs_envgate_t;

/* Empty gate (nothing fresh); stale_ms = robot->env_timeout_ms (> 0). */
rb_status_t hs_envgate_init(hs_envgate_t *g, uint32_t stale_ms);

/* A snapshot arrives at now_ms. RB_OK once it is the newest; else the
 * encoder's or decoder's status (the gate keeps the previous newest). */
rb_status_t hs_envgate_arrive(hs_envgate_t *g, const rb_snapshot_t *snap, uint32_t now_ms);

/* 1 if the newest snapshot is fresh at now_ms (rb_envlink_rx_peek), with its
 * arrival time in *arrival_ms; 0 if there is none or it is stale. */
int hs_envgate_fresh(const hs_envgate_t *g, uint32_t now_ms, uint32_t *arrival_ms);

#endif /* HS_ENVGATE_H */
