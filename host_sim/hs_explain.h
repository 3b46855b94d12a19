/*
 * hs_explain.h - robutt-sim --explain: which map cells were above 0 in a
 * step and which object gave each its degree (docs/output-format.md).
 *
 * The engine keeps only each cell's degree, the T-conorm over the objects
 * of its class (paper section IV). Which object gave it is found again
 * here, on the host, by the engine itself: the same snapshot's objects one
 * at a time through a scratch engine. The object named is the one whose
 * own degree is the largest (the first on a tie): with max, the usual
 * T-conorm, exactly the one whose degree the cell holds. Nothing of this
 * is in the runtime, so the board's build is unchanged.
 */
#ifndef HS_EXPLAIN_H
#define HS_EXPLAIN_H

#include "hs_env.h"
#include "hs_output.h"
#include "rb_engine.h"

/* eng: after rb_engine_step on snap (its cells are that step's); env: the
 * objects' names, in snapshot order (NULL: no names). RB_ERR_KB when the
 * scratch engine cannot bind the tables. */
rb_status_t hs_explain_cells(const rb_engine_t *eng, const rb_snapshot_t *snap, const hs_env_t *env,
                             hs_explain_t *x);

#endif /* HS_EXPLAIN_H */
