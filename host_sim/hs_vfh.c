/*
 * hs_vfh.c - the VFH-style baseline planner (see hs_vfh.h).
 *
 *  1. Polar histogram: 72 sectors of 5 deg around the robot. Every obstacle
 *     whose clearance (centre distance - its radius - the robot radius) is
 *     under LOOKAHEAD_MM blocks the sectors its disc, enlarged by the robot
 *     radius plus SAFETY_MM, covers as seen from the robot centre.
 *  2. Direction: of the free sectors, the one nearest the target bearing
 *     (the exact bearing when its sector is free).
 *  3. Speed: proportional to the free distance along that direction (ray to
 *     the nearest enlarged disc) and to the nearest obstacle's clearance
 *     (the ramp turns the velocity vector slowly: fast only in the open),
 *     capped at MAX_SPEED and slowed on the final approach to the target.
 *     No rotation: the robot is holonomic.
 * Untuned on purpose: the numbers below are round values, not fitted.
 */
#include "hs_vfh.h"

#include <math.h>
#include <string.h>

#include "robutt_kb.h"

#define SECTORS 72
#define SECTOR_DEG (360.0 / SECTORS)
#define LOOKAHEAD_MM 1000.0  /* obstacles farther than this (clearance) do not block */
#define SAFETY_MM 80.0       /* added to the robot radius when enlarging an obstacle */
#define MAX_SPEED 600.0      /* mm/s: the default knowledge base's top speed */
#define SPEED_PER_MM 0.8     /* mm/s of speed per mm of free distance */
#define APPROACH_GAIN 1.5    /* mm/s per mm to the target on the final approach */
#define CLEAR_GAIN 4.0       /* mm/s per mm of the nearest obstacle's clearance: the ramp
                              * turns the velocity slowly, so slow down near anything */

static double wrap180(double d)
{
    d = fmod(d, 360.0);
    if (d > 180.0)
        d -= 360.0;
    if (d <= -180.0)
        d += 360.0;
    return d;
}

/* Distance along the ray at bearing b [deg] to the disc at (dist, head)
 * of radius r, or INFINITY when the ray misses it. */
static double ray_hit(double b, double dist, double head, double r)
{
    double a = (head - b) * M_PI / 180.0;
    double along = dist * cos(a), off = dist * sin(a);
    if (fabs(off) >= r || along + sqrt(r * r - off * off) < 0.0)
        return INFINITY;
    double t = along - sqrt(r * r - off * off);
    return t > 0.0 ? t : 0.0;
}

rb_status_t hs_vfh_step(const hs_env_t *env, const hs_scenario_t *sc, rb_output_t *out)
{
    uint8_t blocked[SECTORS];
    memset(blocked, 0, sizeof blocked);
    memset(out, 0, sizeof *out);
    double rr = sc->robot_radius, enlarge = rr + SAFETY_MM;
    if (sc->target >= env->count)
        return RB_DEFAULTED; /* no target in view (or none: survive): stop */
    double tdist = (env->obj[sc->target].distance - env->obj[sc->target].radius) / 16.0;
    double thead = env->obj[sc->target].heading / 16.0;
    for (uint16_t i = 0; i < env->count && i < sc->n_obj; i++) {
        double d = env->obj[i].distance / 16.0, h = env->obj[i].heading / 16.0, r = env->obj[i].radius / 16.0;
        /* only obstacles (robot.xml's classes) block; far ones, and those beyond the target, do not */
        if (i == sc->target || !sc->obj[i].is_obstacle || d - r - rr > LOOKAHEAD_MM || d - r - rr > tdist)
            continue;
        double half = d > r + enlarge ? asin((r + enlarge) / d) * 180.0 / M_PI : 90.0;
        for (int s = 0; s < SECTORS; s++)
            if (fabs(wrap180(s * SECTOR_DEG - h)) <= half + SECTOR_DEG / 2.0)
                blocked[s] = 1;
    }
    int ts = (int)lround(fmod(fmod(thead, 360.0) + 360.0, 360.0) / SECTOR_DEG) % SECTORS;
    double best = INFINITY, dir = 0.0;
    if (!blocked[ts]) {
        best = 0.0;
        dir = thead;
    }
    for (int s = 0; s < SECTORS && best > 0.0; s++) {
        double dev = fabs(wrap180(s * SECTOR_DEG - thead));
        if (!blocked[s] && dev < best) {
            best = dev;
            dir = s * SECTOR_DEG;
        }
    }
    if (!isfinite(best))
        return RB_DEFAULTED; /* boxed in: stop */
    double free_mm = LOOKAHEAD_MM + rr, nearest = INFINITY;
    for (uint16_t i = 0; i < env->count && i < sc->n_obj; i++) {
        if (i == sc->target || !sc->obj[i].is_obstacle)
            continue;
        nearest = fmin(nearest, (env->obj[i].distance - env->obj[i].radius) / 16.0 - rr);
        double t = ray_hit(dir, env->obj[i].distance / 16.0, env->obj[i].heading / 16.0,
                           env->obj[i].radius / 16.0 + rr);
        if (t < free_mm)
            free_mm = t;
    }
    double v = fmin(MAX_SPEED, fmin(SPEED_PER_MM * free_mm, CLEAR_GAIN * fmax(nearest, 0.0) + 20.0));
    v = fmin(v, APPROACH_GAIN * fmax(tdist, 0.0) + 20.0);
    double phy = fmod(fmod(dir, 360.0) + 360.0, 360.0);
    out->value[RB_KB_ROLE_SPEED] = (int32_t)lround(v * 16.0);
    out->value[RB_KB_ROLE_DIRECTION] = (int32_t)lround(phy * 16.0);
    out->value[RB_KB_ROLE_ROTATION] = 0;
    return RB_OK;
}
