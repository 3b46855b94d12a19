/*
 * hs_wb_live.h - what live mode computes: the page's request body (a pose,
 * a time and moved objects), the engine's answer for that snapshot, and
 * the scenario to run from there.
 *
 *   {"pose": [x, y, heading], "t": 1.25, "objects": [[index, x, y], ...]}
 *
 * World frame of docs/scenario-format.md: mm, degrees clockwise from north.
 * Objects not listed stay where the scenario has them at t.
 */
#ifndef HS_WB_LIVE_H
#define HS_WB_LIVE_H

#include <stdio.h>

#include "hs_scenario.h"
#include "hs_world.h"

typedef struct {
    hs_pose_t pose;
    double t;
    uint16_t n;
    uint16_t index[HS_MAX_OBJECTS];
    double x[HS_MAX_OBJECTS], y[HS_MAX_OBJECTS];
} hs_live_req_t;

/* Parse and check a body against the scenario. 0, or -1 with answer set. */
int hs_live_parse(const char *body, const hs_scenario_t *sc, hs_live_req_t *req, const char **answer);

/* The scenario as the request has it at its t: every object where it is
 * (moved ones where the request puts them), moving ones going on from
 * there (waypoints shifted to start at 0), the robot at the request's pose. */
void hs_live_scenario(const hs_scenario_t *sc, const hs_live_req_t *req, hs_scenario_t *out);

/* One engine step (fresh engine, as `robutt-sim replay` of that one
 * snapshot) as a step object of the run JSON. 0, or -1 if the snapshot
 * does not fit the engine (answer set). */
int hs_live_eval(FILE *f, const hs_scenario_t *sc, const hs_live_req_t *req, const char **answer);

/* Write a scenario file that hs_scenario_load reads back as sc. 0 or -1. */
int hs_live_write_scenario(FILE *f, const hs_scenario_t *sc);

#endif /* HS_WB_LIVE_H */
