/* hs_wb_body.c - the live request (hs_wb_live.h): hs_live_parse of its body
 * and hs_live_scenario, the scenario it describes. Kept apart from the
 * engine so that tests/fuzz/fuzz_livebody.c links it alone.
 * A flat parser of the one shape it takes; input bounded by the server
 * (64 KiB), every loop bounded by the input or HS_MAX_OBJECTS. */
#include "hs_wb_live.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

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

int hs_live_parse(const char *body, const hs_scenario_t *sc, hs_live_req_t *req, const char **answer)
{
    memset(req, 0, sizeof *req);
    req->pose.x = sc->robot_x;
    req->pose.y = sc->robot_y;
    req->pose.heading = sc->robot_heading;
    cur_t c = { body };
    uint8_t seen[HS_MAX_OBJECTS];
    memset(seen, 0, sizeof seen);
    *answer = "the body is not the JSON object live mode takes";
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
                    *answer = "pose: x and y must be within 1000000 mm";
                    return -1;
                }
                req->pose.x = v[0];
                req->pose.y = v[1];
                req->pose.heading = hs_wrap360(v[2]);
            } else if (strcmp(k, "t") == 0) {
                if (number(&c, &req->t) != 0)
                    return -1;
                if (req->t < 0.0 || req->t > LIVE_T_MAX) {
                    *answer = "t must be in [0, 100000] s";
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
                            *answer = "objects: an index is not one of the scenario's objects";
                            return -1;
                        }
                        uint16_t i = (uint16_t)v[0];
                        if (seen[i]) {
                            *answer = "objects: an object is given twice";
                            return -1;
                        }
                        if (fabs(v[1]) > LIVE_COORD_MAX || fabs(v[2]) > LIVE_COORD_MAX) {
                            *answer = "objects: x and y must be within 1000000 mm";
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
                *answer = "unknown key (pose, t and objects are taken)";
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
    *answer = NULL;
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
