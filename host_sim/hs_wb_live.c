/* hs_wb_live.c - see hs_wb_live.h. */
#include "hs_wb_live.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hs_kb.h"
#include "hs_wb_json.h"
#include "rb_kin.h"
#include "robutt_robot.h"

static hs_scenario_t g_live_sc;
static hs_env_t g_live_env;
static rb_snapshot_t g_live_snap;
static rb_engine_t g_live_eng;

int hs_live_eval(FILE *f, const hs_scenario_t *sc, const hs_live_req_t *req, const char **answer)
{
    hs_live_scenario(sc, req, &g_live_sc);
    hs_world_t w;
    hs_world_init(&w, &g_live_sc); /* t = 0: the objects are where the request has them */
    hs_world_snapshot(&w, &g_live_env);
    if (hs_kb_snapshot(&g_live_env, 0, &g_live_snap) != RB_OK) {
        *answer = "the snapshot does not fit the knowledge base (too many objects or an unknown class)";
        return -1;
    }
    if (rb_engine_init(&g_live_eng, hs_kb_tables()) != RB_OK) {
        *answer = "the knowledge tables fail their self-check";
        return -1;
    }
    rb_output_t out;
    rb_status_t est = rb_engine_step(&g_live_eng, &g_live_snap, &out);
    int valid = est == RB_OK || est == RB_DEFAULTED;
    if (!valid)
        hs_kb_safe_output(&out);
    /* the wheel setpoints of this answer (no ramp, no bus): what replay's
     * bus reaches once the snapshot is held (docs/workbench.md) */
    int32_t wheel[RB_ROBOT_N_WHEELS];
    int32_t speed = hs_kb_role(&out, hs_kb_tables()->role_speed);
    if (rb_kin_inverse(hs_kb_robot(), speed < 0 ? 0 : speed, hs_kb_role(&out, hs_kb_tables()->role_direction), hs_kb_role(&out, hs_kb_tables()->role_rotation),
                       wheel) != RB_OK)
        memset(wheel, 0, sizeof wheel);
    static uint8_t nodes[RB_ROBOT_N_WHEELS];
    for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++)
        nodes[i] = hs_kb_robot()->wheel[i].node_id;
    hs_step_out_t so = { 0, req->t, valid ? est : RB_ERR_ARG, valid ? NULL : "snapshot rejected by the engine", &out,
                         wheel, nodes, NULL, { NULL, 0.0 }, NULL };
    hs_wb_step_t s = { &so, &g_live_eng, valid ? &g_live_snap : NULL, NULL, &req->pose, NULL, req->t };
    hs_wb_json_step(f, &s);
    return 0;
}

static void attr_num(FILE *f, const char *name, double v)
{
    fprintf(f, " %s=\"%.6f\"", name, v);
}

int hs_live_write_scenario(FILE *f, const hs_scenario_t *sc)
{
    fprintf(f, "<?xml version=\"1.0\"?>\n<scenario name=\"%s\">\n  <robot", sc->name);
    attr_num(f, "x", sc->robot_x);
    attr_num(f, "y", sc->robot_y);
    attr_num(f, "heading", sc->robot_heading);
    attr_num(f, "radius", sc->robot_radius);
    fprintf(f, "/>\n");
    for (uint16_t i = 0; i < sc->n_obj; i++) {
        const hs_sc_obj_t *o = &sc->obj[i];
        fprintf(f, "  <%s name=\"%s\"", hs_kb_class_names[o->cls], o->name);
        attr_num(f, "x", o->x);
        attr_num(f, "y", o->y);
        attr_num(f, "radius", o->radius);
        if (o->n_wp == 0u && (o->vx != 0.0 || o->vy != 0.0)) {
            attr_num(f, "vx", o->vx);
            attr_num(f, "vy", o->vy);
        }
        if (o->n_wp == 0u) {
            fprintf(f, "/>\n");
            continue;
        }
        fprintf(f, ">\n");
        for (uint16_t w = 0; w < o->n_wp; w++) {
            fprintf(f, "    <waypoint");
            attr_num(f, "t", o->wp[w].t);
            attr_num(f, "x", o->wp[w].x);
            attr_num(f, "y", o->wp[w].y);
            fprintf(f, "/>\n");
        }
        fprintf(f, "  </%s>\n", hs_kb_class_names[o->cls]);
    }
    fprintf(f, "  <time_slice>%.3f</time_slice>\n  <timeout_loops>%u</timeout_loops>\n", sc->time_slice,
            (unsigned)sc->timeout_loops);
    const hs_goal_t *g = &sc->goal;
    if (!g->given) {
        /* the scenario named no goal: neither does its copy (same meaning) */
        fprintf(f, "  <reach_distance>%.6f</reach_distance>\n</scenario>\n", sc->reach_distance);
        return ferror(f) ? -1 : 0;
    }
    fprintf(f, "  <goal task=\"%s\"", hs_task_name(g->task));
    if (sc->target != HS_NO_GOAL)
        fprintf(f, " object=\"%s\"", sc->obj[sc->target].name);
    if (g->task == HS_TASK_FOLLOW) {
        attr_num(f, "min", g->band_min);
        attr_num(f, "max", g->band_max);
        attr_num(f, "distance", g->set_point);
        attr_num(f, "settle", g->settle_s);
    }
    fprintf(f, "/>\n");
    if (g->task == HS_TASK_REACH)
        fprintf(f, "  <reach_distance>%.6f</reach_distance>\n", sc->reach_distance);
    fprintf(f, "</scenario>\n");
    return ferror(f) ? -1 : 0;
}
