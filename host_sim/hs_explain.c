/* hs_explain.c - see hs_explain.h. */
#include "hs_explain.h"

#include <stdio.h>
#include <string.h>

static rb_engine_t g_scratch; /* about as large as the engine: not on the stack */
static rb_snapshot_t g_one;
static rb_output_t g_out;
static uint8_t g_ready;

rb_status_t hs_explain_cells(const rb_engine_t *eng, const rb_snapshot_t *snap, const hs_env_t *env,
                             hs_explain_t *x)
{
    x->n = 0u;
    if (eng == NULL || snap == NULL || eng->kb == NULL)
        return RB_ERR_NULL;
    if (!g_ready) {
        if (rb_engine_init(&g_scratch, eng->kb) != RB_OK)
            return RB_ERR_KB;
        g_ready = 1u;
    }
    for (uint16_t c = 0; c < eng->kb->n_cells; c++) {
        if (eng->cell[c] == 0u)
            continue;
        hs_explain_cell_t *e = &x->cell[x->n++];
        e->cell = c;
        e->degree = eng->cell[c];
        e->object = 0u;
        e->name[0] = '\0';
    }
    if (x->n == 0u)
        return RB_OK;
    rb_q15_t best[RB_CFG_MAX_CELLS];
    memset(best, 0, sizeof best);
    for (uint16_t k = 0; k < snap->count; k++) {
        memset(&g_one, 0, sizeof g_one);
        g_one.count = 1u;
        g_one.obj[0] = snap->obj[k];
        /* the cells are a function of the snapshot alone: the scratch
         * engine's hysteresis state does not reach them */
        rb_status_t st = rb_engine_step(&g_scratch, &g_one, &g_out);
        if (st != RB_OK && st != RB_DEFAULTED)
            continue;
        for (uint16_t i = 0; i < x->n; i++) {
            hs_explain_cell_t *e = &x->cell[i];
            rb_q15_t d = g_scratch.cell[e->cell];
            if (d > best[i]) {
                best[i] = d;
                e->object = k;
            }
        }
    }
    for (uint16_t i = 0; i < x->n; i++) {
        hs_explain_cell_t *e = &x->cell[i];
        if (env != NULL && e->object < env->count)
            (void)snprintf(e->name, sizeof e->name, "%s", env->obj[e->object].name);
    }
    return RB_OK;
}
