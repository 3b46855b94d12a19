/*
 * hs_world.h - the simulated world of a scenario, in double precision (host
 * only: the firmware never sees a float, it sees the Q4 snapshot built here).
 *
 * Frames: world x east, y north [mm]; robot heading clockwise from north
 * [deg]. A robot-centred object has a heading clockwise from the robot's
 * front and a distance from the robot's centre to the object's centre (the
 * KB's clearance source subtracts the object radius; the robot's own radius
 * is part of the KB's set breakpoints, knowledge/marmot/kb.xml).
 *
 * Collision: robot disc (scenario radius) overlaps the disc of an obstacle
 * (an object of a class robot.xml lists: hs_sc_obj_t.is_obstacle).
 * Reached (task reach): robot centre within reach_distance of the goal's edge.
 * Both are checked along the whole step (swept segment), so a long time
 * slice cannot jump over an obstacle or past the target.
 */
#ifndef HS_WORLD_H
#define HS_WORLD_H

#include <stdint.h>
#include "hs_env.h"
#include "hs_scenario.h"

typedef struct {
    double x, y;        /* [mm] */
    double heading;     /* [deg] clockwise from north, kept in [0, 360) */
} hs_pose_t;

/* Body motion in the robot frame. */
typedef struct {
    double fwd, right;  /* [mm/s] */
    double jog;         /* [deg/s], clockwise */
} hs_body_t;

/* How a run ended. The last three are judged at the timeout of a follow or
 * survive task (hs_task.h); the world itself gives RUNNING, REACHED (reach
 * only) or COLLISION. */
typedef enum {
    HS_RUNNING = 0, HS_REACHED, HS_COLLISION, HS_TIMEOUT, HS_IN_BAND, HS_OUT_OF_BAND, HS_SURVIVED
} hs_outcome_t;

typedef struct {
    const hs_scenario_t *sc;
    hs_pose_t pose;
    double t;                   /* [s] */
    double path_length;         /* [mm] */
    double min_clearance;       /* [mm] robot rim to the nearest obstacle edge, ever */
    double target_gap;          /* [mm] robot centre to the goal's edge, now; NAN: no goal */
    int32_t hit;                /* index of the obstacle hit, -1 */
} hs_world_t;

/* Start at the scenario's robot pose, t = 0. */
void hs_world_init(hs_world_t *w, const hs_scenario_t *sc);

/* The robot-centred snapshot now (all objects, scenario order). */
void hs_world_snapshot(const hs_world_t *w, hs_env_t *env);

/* Integrate a constant body motion over dt seconds (exact arc), checking
 * clearance along the swept segment. Returns HS_REACHED, HS_COLLISION or
 * HS_RUNNING. */
hs_outcome_t hs_world_advance(hs_world_t *w, const hs_body_t *body, double dt);

/* Relative geometry helpers (also used by the tests). */
double hs_wrap360(double deg);
/* Distance from the origin to the segment a-b. */
double hs_segment_distance(double ax, double ay, double bx, double by);

#endif /* HS_WORLD_H */
