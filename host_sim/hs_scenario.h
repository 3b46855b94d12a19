/*
 * hs_scenario.h - closed-loop scenarios (docs/scenario-format.md).
 *
 *   <scenario name="paper-T50">
 *     <robot x="0" y="0" heading="0" radius="250"/>
 *     <target name="T1" x="0" y="999" radius="5"/>
 *     <obstacle name="O1" x="300" y="400" radius="60" vx="0" vy="-50"/>
 *     <obstacle name="O2" x="-500" y="600" radius="80">
 *       <waypoint t="2.0" x="500" y="600"/>
 *     </obstacle>
 *     <time_slice>0.01</time_slice>
 *     <timeout_loops>600</timeout_loops>
 *     <reach_distance>50</reach_distance>
 *   </scenario>
 *
 * World frame in mm: x east, y north. Headings in degrees clockwise from
 * north. Object elements are named after the KB's object classes; exactly
 * one object of class "target" is the goal, every other object is an
 * obstacle for collisions. Every error is reported (`file:line: error:`),
 * then loading fails.
 */
#ifndef HS_SCENARIO_H
#define HS_SCENARIO_H

#include <stdint.h>
#include "hs_env.h"
#include "rb_status.h"

#define HS_MAX_WAYPOINTS 64
#define HS_SCENARIO_NAME_MAX 64

typedef struct {
    double t, x, y;     /* [s], [mm] */
} hs_waypoint_t;

typedef struct {
    char name[HS_NAME_MAX];
    uint8_t cls;
    uint8_t is_target;
    uint8_t has_velocity; /* vx or vy given */
    uint16_t n_wp;
    uint32_t line;
    double x, y;        /* position at t = 0 [mm] */
    double radius;      /* [mm] */
    double vx, vy;      /* constant velocity [mm/s] (no waypoints) */
    hs_waypoint_t wp[HS_MAX_WAYPOINTS]; /* then linear between them, held after the last */
} hs_sc_obj_t;

typedef struct {
    char name[HS_SCENARIO_NAME_MAX];
    double robot_x, robot_y, robot_heading, robot_radius;
    uint16_t n_obj;
    uint16_t target;         /* index of the target in obj[] */
    double time_slice;       /* [s] */
    uint32_t timeout_loops;
    double reach_distance;   /* [mm], robot centre to target edge */
    hs_sc_obj_t obj[HS_MAX_OBJECTS];
} hs_scenario_t;

/* Defaults when the element is left out. */
#define HS_SC_DEFAULT_TIME_SLICE 0.01
#define HS_SC_DEFAULT_TIMEOUT 600u
#define HS_SC_DEFAULT_REACH 50.0

/* Load and validate. RB_OK, RB_ERR_ARG (errors reported), RB_ERR_IO. */
rb_status_t hs_scenario_load(const char *path, const hs_classes_t *classes, hs_scenario_t *sc);

/* Position of an object at time t (constant velocity or waypoints). */
void hs_scenario_position(const hs_sc_obj_t *o, double t, double *x, double *y);

#endif /* HS_SCENARIO_H */
