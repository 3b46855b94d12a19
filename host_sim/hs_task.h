/*
 * hs_task.h - judging a closed-loop run by its task (the scenario's <goal>,
 * docs/scenario-format.md "Tasks"): how it ended, and what a follow run
 * measured on the way.
 *
 *   reach:   reached (the world says so along the step), collision, timeout;
 *   follow:  collision, else at the timeout in_band (the goal gap stayed in
 *            [min, max] at the end of every loop after `settle`) or
 *            out_of_band; the error |gap - set point|, mean and max, and
 *            the time inside the band are measured on the judged loops;
 *   survive: collision, else survived at the timeout.
 *
 * The world (hs_world.c) finds contacts and reaching; this file only reads
 * its goal gap once per loop.
 */
#ifndef HS_TASK_H
#define HS_TASK_H

#include <stdint.h>
#include <stdio.h>

#include "hs_scenario.h"
#include "hs_world.h"

typedef struct {
    const hs_scenario_t *sc;
    uint32_t judged;          /* follow: loops that ended after settle_s */
    uint32_t in_band;         /* follow: of those, the ones with the gap in the band */
    double judged_s;          /* their simulated time [s] */
    double in_band_s;
    double err_sum, err_max;  /* |gap - set_point| over the judged loops [mm] */
} hs_judge_t;

void hs_judge_init(hs_judge_t *j, const hs_scenario_t *sc);

/* After a loop of dt seconds that ended at w->t. */
void hs_judge_loop(hs_judge_t *j, const hs_world_t *w, double dt);

/* The run's outcome: the world's (HS_REACHED, HS_COLLISION) as it is;
 * HS_RUNNING at the end of the loops becomes the task's verdict. */
hs_outcome_t hs_judge_end(const hs_judge_t *j, hs_outcome_t world);

/* "running", "reached", "collision", "timeout", "in_band", "out_of_band", "survived". */
const char *hs_outcome_name(hs_outcome_t o);

/* 1: the task was done (reached, in_band, survived). */
int hs_outcome_success(hs_outcome_t o);

/* The result table's task lines (after the outcome line). */
void hs_judge_print(FILE *f, const hs_judge_t *j);

/* The result JSON's task fields: "task", "goal" (null: none) and "follow"
 * ({...} for a follow task, else null). */
void hs_judge_json(FILE *f, const hs_judge_t *j);

#endif /* HS_TASK_H */
