/*
 * hs_wb_json.h - the workbench page's run JSON (docs/workbench.md), written
 * piece by piece: the header (format, mode, the KB's description compiled
 * in from robutt_kb_desc.h, the robot, the scenario), one object per step,
 * the result. Shared by the recorded page (hs_wb_rec.c) and live mode
 * (hs_wb_serve.c). Host only; reads the engine's trace (RB_CFG_TRACE) and
 * its aggregated output-set activations, changes nothing in the runtime.
 */
#ifndef HS_WB_JSON_H
#define HS_WB_JSON_H

#include <stdio.h>

#include "hs_output.h"
#include "hs_scenario.h"
#include "hs_world.h"
#include "rb_co_master.h"
#include "rb_engine.h"

/* One step as the page shows it. */
typedef struct {
    const hs_step_out_t *so;       /* what the output XML of this step holds */
    const rb_engine_t *eng;        /* after the step: eng->alpha, the clipped sets */
    const rb_snapshot_t *snap;     /* the engine's input, NULL if the step had none (safe stop) */
    const rb_co_master_t *master;  /* NULL: no CANopen (live mode) */
    const hs_pose_t *pose;         /* pose the snapshot was taken at; NULL in replay */
    const hs_scenario_t *sc;       /* moving objects drawn at t_pose; NULL in replay */
    double t_pose;
} hs_wb_step_t;

/* A JSON string, with '<', '>' and '&' escaped so that it can stand in a
 * <script> element. NULL writes null. */
void hs_wb_json_str(FILE *f, const char *s);

/* A number printed with %.{decimals}f, trailing zeros cut. */
void hs_wb_json_num(FILE *f, double v, int decimals);

/* '{' and every field before "steps", then `"steps":[`. mode: "run",
 * "replay" or "live". sc and scenario_path may be NULL (replay). */
void hs_wb_json_head(FILE *f, const char *mode, const hs_scenario_t *sc, const char *scenario_path);

/* One step object (no separator). */
void hs_wb_json_step(FILE *f, const hs_wb_step_t *s);

/* `],"result":{...}}`: the run's outcome ("reached", ...; NULL in replay),
 * the object hit (NULL for none) and the final pose (NULL in replay). */
void hs_wb_json_tail(FILE *f, const char *outcome, const char *hit, const hs_pose_t *final_pose,
                     unsigned n_steps);

#endif /* HS_WB_JSON_H */
