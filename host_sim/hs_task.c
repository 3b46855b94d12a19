/* hs_task.c - see hs_task.h. */
#include "hs_task.h"

#include <math.h>
#include <string.h>

void hs_judge_init(hs_judge_t *j, const hs_scenario_t *sc)
{
    memset(j, 0, sizeof *j);
    j->sc = sc;
}

void hs_judge_loop(hs_judge_t *j, const hs_world_t *w, double dt)
{
    const hs_goal_t *g = &j->sc->goal;
    if (g->task != HS_TASK_FOLLOW || !(w->t > g->settle_s) || !isfinite(w->target_gap))
        return;
    double gap = w->target_gap;
    double err = fabs(gap - g->set_point);
    j->judged++;
    j->judged_s += dt;
    j->err_sum += err;
    if (err > j->err_max)
        j->err_max = err;
    if (gap >= g->band_min && gap <= g->band_max) {
        j->in_band++;
        j->in_band_s += dt;
    }
}

hs_outcome_t hs_judge_end(const hs_judge_t *j, hs_outcome_t world)
{
    if (world != HS_RUNNING && world != HS_TIMEOUT)
        return world;
    switch (j->sc->goal.task) {
    case HS_TASK_FOLLOW:
        /* nothing judged (settle_s at least the run) is no evidence of following */
        return j->judged > 0u && j->in_band == j->judged ? HS_IN_BAND : HS_OUT_OF_BAND;
    case HS_TASK_SURVIVE:
        return HS_SURVIVED;
    default:
        return HS_TIMEOUT;
    }
}

static const char *const k_outcome[] = { "running", "reached", "collision", "timeout",
                                         "in_band", "out_of_band", "survived" };

const char *hs_outcome_name(hs_outcome_t o)
{
    return (unsigned)o < sizeof k_outcome / sizeof k_outcome[0] ? k_outcome[o] : "?";
}

int hs_outcome_success(hs_outcome_t o)
{
    return o == HS_REACHED || o == HS_IN_BAND || o == HS_SURVIVED;
}

static double err_mean(const hs_judge_t *j)
{
    return j->judged ? j->err_sum / (double)j->judged : 0.0;
}

void hs_judge_print(FILE *f, const hs_judge_t *j)
{
    const hs_scenario_t *sc = j->sc;
    const hs_goal_t *g = &sc->goal;
    fprintf(f, "  task               %s%s%s\n", hs_task_name(g->task), sc->target != HS_NO_GOAL ? " " : "",
            sc->target != HS_NO_GOAL ? sc->obj[sc->target].name : "");
    if (g->task != HS_TASK_FOLLOW)
        return;
    fprintf(f, "  band               %.1f .. %.1f mm (set point %.1f mm) from %.3f s\n", g->band_min, g->band_max,
            g->set_point, g->settle_s);
    fprintf(f, "  distance error     mean %.1f mm, max %.1f mm\n", err_mean(j), j->err_max);
    fprintf(f, "  time in band       %.3f s of %.3f s judged\n", j->in_band_s, j->judged_s);
}

void hs_judge_json(FILE *f, const hs_judge_t *j)
{
    const hs_scenario_t *sc = j->sc;
    const hs_goal_t *g = &sc->goal;
    fprintf(f, "  \"task\": \"%s\",\n  \"goal\": ", hs_task_name(g->task));
    if (sc->target != HS_NO_GOAL)
        fprintf(f, "\"%s\"", sc->obj[sc->target].name); /* names are [A-Za-z0-9_.-]: no escaping */
    else
        fprintf(f, "null");
    fprintf(f, ",\n");
    if (g->task != HS_TASK_FOLLOW) {
        fprintf(f, "  \"follow\": null,\n"); /* every result has the same fields */
        return;
    }
    fprintf(f,
            "  \"follow\": {\"band_min_mm\": %.3f, \"band_max_mm\": %.3f, \"set_point_mm\": %.3f, "
            "\"settle_s\": %.3f, \"judged_loops\": %u, \"judged_s\": %.6f, \"in_band_s\": %.6f, "
            "\"error_mean_mm\": %.3f, \"error_max_mm\": %.3f},\n",
            g->band_min, g->band_max, g->set_point, g->settle_s, (unsigned)j->judged, j->judged_s, j->in_band_s,
            err_mean(j), j->err_max);
}
