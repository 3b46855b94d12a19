/*
 * fuzz_livebody.c - libFuzzer harness: the workbench live mode's request
 * body (host_sim/hs_wb_body.c, hs_live_parse) on arbitrary bytes, against
 * a scenario of 51 objects.
 *
 * Invariants: a body is accepted or rejected with a reason; an accepted
 * one has a finite pose within the scenario format's bounds, its heading
 * in [0, 360), t in [0, 100000] s, at most one entry per object, every
 * index one of the scenario's objects, every position finite and within
 * bounds; hs_live_scenario of it keeps the scenario's object count.
 */
#include <math.h>
#include <string.h>

#include "fuzz_common.h"
#include "hs_wb_live.h"

#define N_OBJ 51u

static hs_scenario_t g_sc, g_out;
static hs_live_req_t g_req;
static char g_body[8193];

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (g_sc.n_obj == 0u) {
        g_sc.n_obj = N_OBJ;
        g_sc.robot_radius = 250.0;
        g_sc.time_slice = 0.01;
        for (unsigned i = 0; i < N_OBJ; i++) {
            g_sc.obj[i].x = 100.0 * i;
            g_sc.obj[i].radius = 10.0;
        }
        g_sc.obj[3].vx = 20.0;
        g_sc.obj[4].n_wp = 2;
        g_sc.obj[4].wp[0].t = 1.0;
        g_sc.obj[4].wp[1].t = 2.0;
    }
    if (size >= sizeof g_body)
        size = sizeof g_body - 1u;
    memcpy(g_body, data, size);
    g_body[size] = '\0'; /* the server hands the parser a NUL-terminated body */
    const char *why = NULL;
    int rc = hs_live_parse(g_body, &g_sc, &g_req, &why);
    if (rc != 0) {
        FZ_CHECK(rc == -1 && why != NULL && why[0] != '\0');
        return 0;
    }
    FZ_CHECK(why == NULL);
    FZ_CHECK(isfinite(g_req.pose.x) && fabs(g_req.pose.x) <= 1e6);
    FZ_CHECK(isfinite(g_req.pose.y) && fabs(g_req.pose.y) <= 1e6);
    FZ_CHECK(g_req.pose.heading >= 0.0 && g_req.pose.heading < 360.0);
    FZ_CHECK(g_req.t >= 0.0 && g_req.t <= 1e5);
    FZ_CHECK(g_req.n <= N_OBJ);
    uint8_t seen[N_OBJ];
    memset(seen, 0, sizeof seen);
    for (unsigned k = 0; k < g_req.n; k++) {
        FZ_CHECK(g_req.index[k] < N_OBJ && !seen[g_req.index[k]]);
        seen[g_req.index[k]] = 1;
        FZ_CHECK(isfinite(g_req.x[k]) && fabs(g_req.x[k]) <= 1e6);
        FZ_CHECK(isfinite(g_req.y[k]) && fabs(g_req.y[k]) <= 1e6);
    }
    hs_live_scenario(&g_sc, &g_req, &g_out);
    FZ_CHECK(g_out.n_obj == N_OBJ);
    FZ_CHECK(g_out.obj[4].n_wp <= 2u);
    return 0;
}
