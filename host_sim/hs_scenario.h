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
 *     <goal object="T1" task="reach"/>      (optional; follow: min, max [mm],
 *                                             distance [mm], settle [s])
 *     <time_slice>0.01</time_slice>
 *     <timeout_loops>600</timeout_loops>
 *     <reach_distance>50</reach_distance>
 *   </scenario>
 *
 * World frame in mm: x east, y north. Headings in degrees clockwise from
 * north. Object elements are named after the KB's object classes. The goal
 * is the object <goal object="..."> names, with its task (reach, follow,
 * survive: docs/scenario-format.md); without a <goal>, it is the one object
 * of class "target" and the task is reach (the format before issue 22).
 * Which objects are obstacles (collisions, clearance) is the robot
 * description's list (robot.xml <envelope><obstacle_class>), passed in as a
 * class mask: no class name is built in. Every error is reported
 * (`file:line: error:`), then loading fails.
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
    uint8_t is_goal;      /* the goal object (reach or follow) */
    uint8_t is_obstacle;  /* its class is an obstacle class (never the goal of a reach) */
    uint8_t has_velocity; /* vx or vy given */
    uint16_t n_wp;
    uint32_t line;
    double x, y;        /* position at t = 0 [mm] */
    double radius;      /* [mm] */
    double vx, vy;      /* constant velocity [mm/s] (no waypoints) */
    hs_waypoint_t wp[HS_MAX_WAYPOINTS]; /* then linear between them, held after the last */
} hs_sc_obj_t;

typedef enum { HS_TASK_REACH = 0, HS_TASK_FOLLOW, HS_TASK_SURVIVE } hs_task_t;

#define HS_NO_GOAL 0xFFFFu /* sc->target of a survive task: no goal object */

/* The task (<goal>). follow: the goal gap (robot centre to the goal's edge,
 * as the target gap of a reach) must stay in [band_min, band_max] from
 * settle_s on; the error is |gap - set_point|. */
typedef struct {
    hs_task_t task;
    uint8_t given;           /* a <goal> element was written (not the default) */
    double band_min, band_max; /* [mm] follow */
    double set_point;        /* [mm] follow: default the band's middle */
    double settle_s;         /* [s] follow: time to get into the band, not judged */
} hs_goal_t;

typedef struct {
    char name[HS_SCENARIO_NAME_MAX];
    double robot_x, robot_y, robot_heading, robot_radius;
    uint16_t n_obj;
    uint16_t target;         /* index of the goal object in obj[]; HS_NO_GOAL: none (survive) */
    hs_goal_t goal;
    double time_slice;       /* [s] */
    uint32_t timeout_loops;
    double reach_distance;   /* [mm], robot centre to target edge */
    hs_sc_obj_t obj[HS_MAX_OBJECTS];
} hs_scenario_t;

/* Defaults when the element is left out. */
#define HS_SC_DEFAULT_TIME_SLICE 0.01
#define HS_SC_DEFAULT_TIMEOUT 600u
#define HS_SC_DEFAULT_REACH 50.0

/* Load and validate. obstacle_classes: bit c set = objects of class c are
 * obstacles (rb_robot.envelope.classes). RB_OK, RB_ERR_ARG (errors
 * reported), RB_ERR_IO. */
rb_status_t hs_scenario_load(const char *path, const hs_classes_t *classes, uint32_t obstacle_classes,
                             hs_scenario_t *sc);

/* "reach", "follow" or "survive". */
const char *hs_task_name(hs_task_t task);

/* Position of an object at time t (constant velocity or waypoints). */
void hs_scenario_position(const hs_sc_obj_t *o, double t, double *x, double *y);

#endif /* HS_SCENARIO_H */
