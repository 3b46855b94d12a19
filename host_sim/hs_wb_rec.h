/*
 * hs_wb_rec.h - `--html FILE` of replay and run: the recorded run as one
 * self-contained page (docs/workbench.md). Steps are streamed into
 * FILE.tmp as they happen; closing renames it into place, so a failed run
 * never leaves a half-written page.
 */
#ifndef HS_WB_REC_H
#define HS_WB_REC_H

#include <stdio.h>

#include "hs_wb_json.h"

typedef struct {
    FILE *f;                 /* NULL: not recording */
    const char *path;
    char tmp[4096];
    const hs_scenario_t *sc; /* NULL in replay */
    hs_pose_t pose;          /* pose the next snapshot is taken at (run) */
    double t;
    unsigned n;
} hs_wb_rec_t;

/* path NULL: a no-op recorder. w: the world at t = 0 (run), NULL in replay.
 * RB_OK, or RB_ERR_IO with the message printed. */
rb_status_t hs_wb_rec_open(hs_wb_rec_t *r, const char *path, const char *mode, const hs_scenario_t *sc,
                           const char *scenario_path, const hs_world_t *w);

/* One step; w: the world after it (run), NULL in replay. */
void hs_wb_rec_step(hs_wb_rec_t *r, const hs_step_out_t *so, const rb_engine_t *eng, const rb_snapshot_t *snap,
                    const rb_co_master_t *master, const hs_world_t *w);

/* Finish and rename into place. RB_OK, or RB_ERR_IO (printed; no page). */
rb_status_t hs_wb_rec_close(hs_wb_rec_t *r, const char *outcome, const char *hit);

#endif /* HS_WB_REC_H */
