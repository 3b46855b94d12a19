/*
 * fuzz_scenario.c - libFuzzer harness: the scenario reader
 * (host_sim/hs_scenario.c). hs_scenario_load reads a path, so each input is
 * written to one file in memory-backed /dev/shm (or $TMPDIR) first.
 *
 * Invariants: RB_OK only with no message, one target, counts within bounds
 * and every value inside the documented ranges; otherwise RB_ERR_ARG with
 * at least one `file:line: error:` message.
 */
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "fuzz_common.h"
#include "hs_diag.h"
#include "hs_scenario.h"

static const char *const k_classes[] = { "target", "obstacle" };
static const hs_classes_t k_cls = { k_classes, 2u, 64u };
static hs_scenario_t g_sc;
static char g_msg[1024];
static char g_path[256];

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (g_path[0] == '\0') {
        const char *dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
        (void)snprintf(g_path, sizeof g_path, "%s/robutt-fuzz-scenario-%ld.xml", dir, (long)getpid());
    }
    FILE *f = fopen(g_path, "wb");
    if (f == NULL)
        return 0;
    if (size > 0u && fwrite(data, 1, size, f) != size) {
        fclose(f);
        return 0;
    }
    fclose(f);
    hs_diag_capture(g_msg, sizeof g_msg);
    hs_diag_reset();
    rb_status_t st = hs_scenario_load(g_path, &k_cls, 0x2u /* obstacle */, &g_sc);
    FZ_CHECK(st == RB_OK || st == RB_ERR_ARG);
    if (st != RB_OK) {
        FZ_CHECK(hs_diag_count() > 0u);
        FZ_CHECK(strncmp(g_msg, g_path, strlen(g_path)) == 0);
        FZ_CHECK(strstr(g_msg, ": error: ") != NULL);
        return 0;
    }
    FZ_CHECK(hs_diag_count() == 0u);
    FZ_CHECK(g_sc.n_obj <= 64u);
    /* a goal object unless the task is survive, and exactly that one marked */
    if (g_sc.goal.task == HS_TASK_SURVIVE)
        FZ_CHECK(g_sc.target == HS_NO_GOAL);
    else
        FZ_CHECK(g_sc.target < g_sc.n_obj && g_sc.obj[g_sc.target].is_goal);
    for (uint16_t i = 0; i < g_sc.n_obj; i++)
        FZ_CHECK(g_sc.obj[i].is_goal == (i == g_sc.target));
    if (g_sc.goal.task == HS_TASK_FOLLOW)
        FZ_CHECK(g_sc.goal.band_min < g_sc.goal.band_max && g_sc.goal.set_point >= g_sc.goal.band_min &&
                 g_sc.goal.set_point <= g_sc.goal.band_max);
    FZ_CHECK(g_sc.robot_radius >= 1.0 && g_sc.robot_radius <= 10000.0);
    FZ_CHECK(g_sc.time_slice >= 0.001 && g_sc.time_slice <= 1.0);
    FZ_CHECK(g_sc.timeout_loops >= 1u && g_sc.timeout_loops <= 1000000u);
    for (uint16_t i = 0; i < g_sc.n_obj; i++) {
        const hs_sc_obj_t *o = &g_sc.obj[i];
        FZ_CHECK(o->n_wp <= HS_MAX_WAYPOINTS);
        FZ_CHECK(o->radius >= 0.0 && o->radius <= 1.0e5);
        FZ_CHECK(o->x >= -1.0e6 && o->x <= 1.0e6 && o->y >= -1.0e6 && o->y <= 1.0e6);
        for (uint16_t k = 1; k < o->n_wp; k++)
            FZ_CHECK(o->wp[k].t > o->wp[k - 1].t);
        double x, y;
        hs_scenario_position(o, 1.0e5, &x, &y);
        FZ_CHECK(x == x && y == y); /* not NaN */
    }
    return 0;
}
