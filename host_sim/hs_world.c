/* hs_world.c - see hs_world.h. */
#include "hs_world.h"

#include <math.h>
#include <string.h>

#include "rb_config.h"
#include "rb_fixed.h"

#define HS_PI 3.14159265358979323846
#define DEG2RAD (HS_PI / 180.0)

double hs_wrap360(double deg)
{
    double r = fmod(deg, 360.0);
    if (r < 0.0)
        r += 360.0;
    if (r >= 360.0)
        r -= 360.0;
    return r;
}

double hs_segment_distance(double ax, double ay, double bx, double by)
{
    double dx = bx - ax, dy = by - ay;
    double len2 = dx * dx + dy * dy;
    double u = 0.0;
    if (len2 > 0.0) {
        u = -(ax * dx + ay * dy) / len2;
        if (u < 0.0)
            u = 0.0;
        if (u > 1.0)
            u = 1.0;
    }
    return hypot(ax + u * dx, ay + u * dy);
}

/* Centre distance d to the object -> its gap. Goal: robot centre to the
 * goal's edge (the KB's clearance of it). Obstacle (rim = 1): robot rim to
 * its edge. */
static double gap_of(const hs_world_t *w, const hs_sc_obj_t *o, double d, int rim)
{
    return d - (rim ? w->sc->robot_radius : 0.0) - o->radius;
}

static double centre_distance(const hs_sc_obj_t *o, double px, double py, double t)
{
    double ox, oy;
    hs_scenario_position(o, t, &ox, &oy);
    return hypot(ox - px, oy - py);
}

void hs_world_init(hs_world_t *w, const hs_scenario_t *sc)
{
    memset(w, 0, sizeof *w);
    w->sc = sc;
    w->pose.x = sc->robot_x;
    w->pose.y = sc->robot_y;
    w->pose.heading = hs_wrap360(sc->robot_heading);
    w->hit = -1;
    w->min_clearance = INFINITY;
    w->target_gap = NAN; /* no goal object (survive) */
    for (uint16_t i = 0; i < sc->n_obj; i++) {
        const hs_sc_obj_t *o = &sc->obj[i];
        double d = centre_distance(o, w->pose.x, w->pose.y, 0.0);
        if (o->is_goal)
            w->target_gap = gap_of(w, o, d, 0);
        if (o->is_obstacle && gap_of(w, o, d, 1) < w->min_clearance)
            w->min_clearance = gap_of(w, o, d, 1);
    }
}

static int32_t q4(double v)
{
    return (int32_t)lround(v * (double)RB_FIXED_ONE);
}

void hs_world_snapshot(const hs_world_t *w, hs_env_t *env)
{
    const hs_scenario_t *sc = w->sc;
    env->count = 0;
    env->has_t = 1;
    env->t = w->t;
    for (uint16_t i = 0; i < sc->n_obj && i < HS_MAX_OBJECTS; i++) {
        const hs_sc_obj_t *o = &sc->obj[i];
        double ox, oy;
        hs_scenario_position(o, w->t, &ox, &oy);
        double dx = ox - w->pose.x, dy = oy - w->pose.y;
        double d = hypot(dx, dy); /* centre to centre, as the KB expects */
        if (d > (double)RB_CFG_MAX_DISTANCE_MM)
            d = (double)RB_CFG_MAX_DISTANCE_MM;
        double bearing = atan2(dx, dy) / DEG2RAD; /* clockwise from north */
        double rel = hs_wrap360(bearing - w->pose.heading);
        hs_obj_t *e = &env->obj[env->count++];
        e->cls = o->cls;
        memcpy(e->name, o->name, sizeof e->name);
        e->distance = q4(d);
        e->heading = q4(rel);
        if (e->heading >= 360 * RB_FIXED_ONE)
            e->heading -= 360 * RB_FIXED_ONE;
        e->radius = q4(o->radius);
    }
}

hs_outcome_t hs_world_advance(hs_world_t *w, const hs_body_t *body, double dt)
{
    const hs_scenario_t *sc = w->sc;
    double h0 = w->pose.heading * DEG2RAD;
    double om = body->jog * DEG2RAD;
    double h1 = h0 + om * dt;
    double dx, dy;
    if (fabs(om * dt) < 1e-9) {
        double hm = h0 + 0.5 * om * dt;
        dx = (body->fwd * sin(hm) + body->right * cos(hm)) * dt;
        dy = (body->fwd * cos(hm) - body->right * sin(hm)) * dt;
    } else {
        /* velocity in the world rotates with the heading: integrate exactly */
        double ic = (cos(h0) - cos(h1)) / om; /* integral of sin h */
        double is = (sin(h1) - sin(h0)) / om; /* integral of cos h */
        dx = body->fwd * ic + body->right * is;
        dy = body->fwd * is - body->right * ic;
    }
    double x0 = w->pose.x, y0 = w->pose.y;
    double t0 = w->t, t1 = w->t + dt;
    w->pose.x = x0 + dx;
    w->pose.y = y0 + dy;
    w->pose.heading = hs_wrap360(w->pose.heading + body->jog * dt);
    w->t = t1;
    w->path_length += hypot(dx, dy);
    hs_outcome_t out = HS_RUNNING;
    for (uint16_t i = 0; i < sc->n_obj; i++) {
        const hs_sc_obj_t *o = &sc->obj[i];
        double ax, ay, bx, by;
        hs_scenario_position(o, t0, &ax, &ay);
        hs_scenario_position(o, t1, &bx, &by);
        /* robot relative to the object over the step, as a straight segment */
        double d = hs_segment_distance(x0 - ax, y0 - ay, w->pose.x - bx, w->pose.y - by);
        if (o->is_goal) {
            w->target_gap = gap_of(w, o, centre_distance(o, w->pose.x, w->pose.y, t1), 0);
            if (sc->goal.task == HS_TASK_REACH && gap_of(w, o, d, 0) <= sc->reach_distance && out == HS_RUNNING)
                out = HS_REACHED;
        }
        if (!o->is_obstacle)
            continue; /* neither the reach goal nor a class robot.xml lists */
        double g = gap_of(w, o, d, 1);
        if (g < w->min_clearance)
            w->min_clearance = g;
        if (g < 0.0 && w->hit < 0) {
            w->hit = (int32_t)i;
            out = HS_COLLISION;
        }
    }
    if (w->hit >= 0)
        out = HS_COLLISION; /* a collision outranks reaching in the same step */
    return out;
}
