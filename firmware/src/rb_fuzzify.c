/*
 * rb_fuzzify.c - fuzzification through the generated lookup tables, and the
 * object maps of paper section IV: for each class, a cell is the AND of one
 * object's degrees, then the OR over every object of that class.
 */
#include "rb_engine_internal.h"
#include "rb_q15.h"

#define HEADING_TURN ((int32_t)360 * RB_FIXED_ONE)

rb_q15_t rb_fuzzify_degree(const rb_kb_t *kb, uint16_t mf, int32_t x)
{
    const rb_mf_t *m = &kb->mfs[mf];
    const rb_q15_t *p = &kb->mf_points[m->offset];
    uint8_t shift = kb->invars[m->var].shift;
    if (x < m->lo) {
        return m->below;
    }
    uint32_t off = (uint32_t)(x - m->lo);
    uint32_t i = off >> shift;
    uint32_t f = off & ((1u << shift) - 1u);
    uint32_t last = (uint32_t)m->n - 1u;
    if (i >= last) {
        /* exactly on the last entry (this is how a singleton matches) */
        return (i == last && f == 0u) ? p[last] : m->above;
    }
    uint32_t p0 = p[i];
    uint32_t p1 = p[i + 1u];
    /* Interpolate with unsigned arithmetic: no implementation-defined
     * shifts of negative numbers, so every target rounds alike. */
    if (p1 >= p0) {
        return (rb_q15_t)(p0 + (((p1 - p0) * f) >> shift));
    }
    return (rb_q15_t)(p0 - (((p0 - p1) * f) >> shift));
}

int32_t rb_fuzzify_source(const rb_invar_t *var, const rb_object_t *obj)
{
    int32_t x;
    switch (var->source) {
    case RB_SRC_CLEARANCE:
        x = obj->distance - obj->radius;
        if (x < 0) {
            x = 0;
        }
        break;
    case RB_SRC_DISTANCE:
        x = obj->distance;
        break;
    case RB_SRC_HEADING:
        x = obj->heading % HEADING_TURN;
        if (x < 0) {
            x += HEADING_TURN;
        }
        return x;
    default:
        x = obj->radius;
        break;
    }
    if (x < var->min) {
        x = var->min;
    }
    if (x > var->max) {
        x = var->max;
    }
    return x;
}

void rb_fuzzify_cells(rb_engine_t *eng, const rb_snapshot_t *snap)
{
    const rb_kb_t *kb = eng->kb;
    for (uint16_t c = 0; c < RB_KB_N_CELLS; c++) {
        eng->cell[c] = 0u; /* OR over no object is 0 */
    }
    for (uint16_t k = 0; k < snap->count; k++) {
        const rb_object_t *obj = &snap->obj[k];
        const rb_class_t *cls = &kb->classes[obj->cls];
        /* degrees of the membership functions this class's cells read */
        for (uint16_t u = 0; u < cls->n_mf_uses; u++) {
            uint16_t mf = kb->mf_uses[cls->first_mf_use + u];
            int32_t x = rb_fuzzify_source(&kb->invars[kb->mfs[mf].var], obj);
            eng->deg[mf] = rb_fuzzify_degree(kb, mf, x);
        }
        for (uint16_t c = 0; c < cls->n_cells; c++) {
            uint16_t ci = (uint16_t)(cls->first_cell + c);
            const rb_cell_t *cell = &kb->cells[ci];
            rb_q15_t v = eng->deg[cell->mf[0]];
            for (uint8_t t = 1; t < cell->n_terms && v != 0u; t++) {
                v = rb_q15_tnorm(kb->tnorm, v, eng->deg[cell->mf[t]]);
            }
            if (v != 0u) { /* x OR 0 == x for every T-conorm */
                eng->cell[ci] = rb_q15_tconorm(kb->tconorm, eng->cell[ci], v);
            }
        }
    }
}
