/* hs_wb_live.c - see hs_wb_live.h. */
#include "hs_wb_live.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hs_kb.h"
#include "hs_wb_json.h"
#include "rb_kin.h"
#include "robutt_robot.h"

#define LIVE_COORD_MAX 1.0e6 /* the scenario format's bound */
#define LIVE_T_MAX 1.0e5

typedef struct {
    const char *p;
} cur_t;

static void ws(cur_t *c)
{
    while (*c->p == ' ' || *c->p == '\t' || *c->p == '\r' || *c->p == '\n')
        c->p++;
}

static int lit(cur_t *c, char ch)
{
    ws(c);
    if (*c->p != ch)
        return -1;
    c->p++;
    return 0;
}

static int number(cur_t *c, double *v)
{
    ws(c);
    const char *s = c->p;
    /* JSON numbers only: no hex, inf or nan for strtod to accept */
    size_t n = strspn(s, "+-0123456789.eE");
    if (n == 0 || n > 40)
        return -1;
    char buf[48];
    memcpy(buf, s, n);
    buf[n] = '\0';
    char *end = NULL;
    *v = strtod(buf, &end);
    if (end != buf + n || !isfinite(*v))
        return -1;
    c->p += n;
    return 0;
}

static int key(cur_t *c, char *out, size_t size)
{
    if (lit(c, '"') != 0)
        return -1;
    size_t k = 0;
    while (*c->p && *c->p != '"') {
        if (k + 1 >= size)
            return -1;
        out[k++] = *c->p++;
    }
    out[k] = '\0';
    if (*c->p != '"')
        return -1;
    c->p++;
    return lit(c, ':');
}

static int numbers(cur_t *c, double *v, int n)
{
    if (lit(c, '[') != 0)
        return -1;
    for (int i = 0; i < n; i++)
        if ((i > 0 && lit(c, ',') != 0) || number(c, &v[i]) != 0)
            return -1;
    return lit(c, ']');
}

int hs_live_parse(const char *body, const hs_scenario_t *sc, hs_live_req_t *req, const char **why)
{
    memset(req, 0, sizeof *req);
    req->pose.x = sc->robot_x;
    req->pose.y = sc->robot_y;
    req->pose.heading = sc->robot_heading;
    cur_t c = { body };
    uint8_t seen[HS_MAX_OBJECTS];
    memset(seen, 0, sizeof seen);
    *why = "the body is not the JSON object live mode takes";
    if (lit(&c, '{') != 0)
        return -1;
    ws(&c);
    if (*c.p == '}') {
        c.p++;
    } else {
        for (int guard = 0; guard < 8; guard++) {
            char k[16];
            if (key(&c, k, sizeof k) != 0)
                return -1;
            if (strcmp(k, "pose") == 0) {
                double v[3];
                if (numbers(&c, v, 3) != 0)
                    return -1;
                if (fabs(v[0]) > LIVE_COORD_MAX || fabs(v[1]) > LIVE_COORD_MAX) {
                    *why = "pose: x and y must be within 1000000 mm";
                    return -1;
                }
                req->pose.x = v[0];
                req->pose.y = v[1];
                req->pose.heading = hs_wrap360(v[2]);
            } else if (strcmp(k, "t") == 0) {
                if (number(&c, &req->t) != 0)
                    return -1;
                if (req->t < 0.0 || req->t > LIVE_T_MAX) {
                    *why = "t must be in [0, 100000] s";
                    return -1;
                }
            } else if (strcmp(k, "objects") == 0) {
                if (lit(&c, '[') != 0)
                    return -1;
                ws(&c);
                if (*c.p == ']') {
                    c.p++;
                } else {
                    for (;;) {
                        double v[3];
                        if (numbers(&c, v, 3) != 0)
                            return -1;
                        if (v[0] < 0.0 || v[0] >= (double)sc->n_obj || v[0] != floor(v[0])) {
                            *why = "objects: an index is not one of the scenario's objects";
                            return -1;
                        }
                        uint16_t i = (uint16_t)v[0];
                        if (seen[i]) {
                            *why = "objects: an object is given twice";
                            return -1;
                        }
                        if (fabs(v[1]) > LIVE_COORD_MAX || fabs(v[2]) > LIVE_COORD_MAX) {
                            *why = "objects: x and y must be within 1000000 mm";
                            return -1;
                        }
                        seen[i] = 1;
                        req->index[req->n] = i;
                        req->x[req->n] = v[1];
                        req->y[req->n] = v[2];
                        req->n++;
                        if (lit(&c, ',') != 0)
                            break;
                    }
                    if (lit(&c, ']') != 0)
                        return -1;
                }
            } else {
                *why = "unknown key (pose, t and objects are taken)";
                return -1;
            }
            if (lit(&c, ',') != 0)
                break;
        }
        if (lit(&c, '}') != 0)
            return -1;
    }
    ws(&c);
    if (*c.p != '\0')
        return -1;
    *why = NULL;
    return 0;
}

void hs_live_scenario(const hs_scenario_t *sc, const hs_live_req_t *req, hs_scenario_t *out)
{
    *out = *sc;
    out->robot_x = req->pose.x;
    out->robot_y = req->pose.y;
    out->robot_heading = req->pose.heading;
    for (uint16_t i = 0; i < out->n_obj; i++) {
        hs_sc_obj_t *o = &out->obj[i];
        double x, y;
        hs_scenario_position(&sc->obj[i], req->t, &x, &y);
        double nx = x, ny = y;
        for (uint16_t k = 0; k < req->n; k++)
            if (req->index[k] == i) {
                nx = req->x[k];
                ny = req->y[k];
            }
        /* waypoints: the ones still ahead, from now, moved with the object */
        uint16_t n = 0;
        for (uint16_t w = 0; w < o->n_wp; w++) {
            if (o->wp[w].t <= req->t)
                continue;
            o->wp[n].t = o->wp[w].t - req->t;
            o->wp[n].x = o->wp[w].x + nx - x;
            o->wp[n].y = o->wp[w].y + ny - y;
            n++;
        }
        if (o->n_wp > 0u && n == 0u)
            o->vx = o->vy = 0.0; /* past its last waypoint: it stays */
        o->n_wp = n;
        o->x = nx;
        o->y = ny;
    }
}

static hs_scenario_t g_live_sc;
static hs_env_t g_live_env;
static rb_snapshot_t g_live_snap;
static rb_engine_t g_live_eng;

int hs_live_eval(FILE *f, const hs_scenario_t *sc, const hs_live_req_t *req, const char **why)
{
    hs_live_scenario(sc, req, &g_live_sc);
    hs_world_t w;
    hs_world_init(&w, &g_live_sc); /* t = 0: the objects are where the request has them */
    hs_world_snapshot(&w, &g_live_env);
    if (hs_kb_snapshot(&g_live_env, 0, &g_live_snap) != RB_OK) {
        *why = "the snapshot does not fit the knowledge base (too many objects or an unknown class)";
        return -1;
    }
    if (rb_engine_init(&g_live_eng, &rb_kb) != RB_OK) {
        *why = "the knowledge tables fail their self-check";
        return -1;
    }
    rb_output_t out;
    rb_status_t est = rb_engine_step(&g_live_eng, &g_live_snap, &out);
    int valid = est == RB_OK || est == RB_DEFAULTED;
    if (!valid)
        hs_kb_safe_output(&out);
    /* the wheels as replay writes them (no ramp, no bus) */
    int32_t wheel[RB_ROBOT_N_WHEELS];
    int32_t speed = out.value[RB_KB_ROLE_SPEED];
    if (rb_kin_inverse(&rb_robot, speed < 0 ? 0 : speed, out.value[RB_KB_ROLE_DIRECTION], out.value[RB_KB_ROLE_ROTATION],
                       wheel) != RB_OK)
        memset(wheel, 0, sizeof wheel);
    static uint8_t nodes[RB_ROBOT_N_WHEELS];
    for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++)
        nodes[i] = rb_robot.wheel[i].node_id;
    hs_step_out_t so = { 0, req->t, valid ? est : RB_ERR_ARG, valid ? NULL : "snapshot rejected by the engine", &out,
                         wheel, nodes };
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
    fprintf(f, "  <reach_distance>%.6f</reach_distance>\n</scenario>\n", sc->reach_distance);
    return ferror(f) ? -1 : 0;
}
