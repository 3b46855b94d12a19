/*
 * rb_fuzzify.c - fuzzification through the generated lookup tables, and the
 * object maps of paper section IV: for each class, a cell is the AND of one
 * object's degrees, then the OR over every object of that class.
 *
 * Degrees are computed lazily, per object, and only for sets that the
 * variable's region mask says are above 0 there; a cell run whose lead
 * degree is 0 is skipped whole (x AND 0 is 0 for every T-norm). An obstacle
 * far away costs two binary searches, not one table lookup per set.
 */
#include "rb_engine_internal.h"
#include "rb_q15.h"

#define HEADING_TURN ((int32_t)360 * RB_FIXED_ONE)

static inline rb_q15_t degree(const rb_kb_t *kb, uint16_t mf, int32_t x)
{
    const rb_mf_t *m = &kb->mfs[mf];
    if (x < m->lo) {
        return m->below;
    }
    const rb_q15_t *p = &kb->mf_points[m->offset];
    uint8_t shift = m->shift;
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

rb_q15_t rb_fuzzify_degree(const rb_kb_t *kb, uint16_t mf, int32_t x)
{
    return degree(kb, mf, x);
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
        x = obj->heading;
        if (x < 0 || x >= HEADING_TURN) { /* the common case needs no division */
            x %= HEADING_TURN;
            if (x < 0) {
                x += HEADING_TURN;
            }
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

/* Which of a variable's sets are above 0 at x (see rb_invar_t). A binary
 * search over the knots: at most 8 steps for the 255 knots a variable can
 * have. */
static uint64_t region_mask(const rb_kb_t *kb, const rb_invar_t *var, int32_t x)
{
    const int32_t *k = &kb->knots[var->first_knot];
    uint32_t lo = 0u;
    uint32_t hi = var->n_knots;
    for (uint8_t step = 0; step < 9u && lo < hi; step++) {
        uint32_t mid = (lo + hi) / 2u;
        if (k[mid] <= x) {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    /* lo = number of knots <= x */
    uint32_t region = (lo > 0u && k[lo - 1u] == x) ? 2u * lo - 1u : 2u * lo;
    return kb->masks[var->first_mask + region];
}

#define BIT(m) ((uint64_t)1 << (m))

void rb_fuzzify_cells(rb_engine_t *eng, const rb_snapshot_t *snap)
{
    const rb_kb_t *kb = eng->kb;
    /* restrict: the scratch arrays never alias the (uint16_t) tables, so
     * stores to them need not reload every table field */
    rb_q15_t *restrict deg = eng->deg;
    rb_q15_t *restrict cellv = eng->cell;
    const rb_cell_t *restrict cells = kb->cells;
    const uint8_t tnorm = kb->tnorm;
    const uint8_t tconorm = kb->tconorm;
    for (uint16_t c = 0; c < RB_KB_N_CELLS; c++) {
        cellv[c] = 0u; /* OR over no object is 0 */
    }
    for (uint16_t k = 0; k < snap->count; k++) {
        const rb_object_t *obj = &snap->obj[k];
        const rb_class_t *cls = &kb->classes[obj->cls];
        if (cls->n_cells == 0u) {
            continue;
        }
        /* which sets are above 0 for this object, and their degrees */
        uint64_t nz = 0u;
        for (uint16_t v = 0; v < RB_KB_N_INVARS; v++) {
            int32_t x = rb_fuzzify_source(&kb->invars[v], obj);
            uint64_t m = region_mask(kb, &kb->invars[v], x) & cls->uses;
            nz |= m;
            /* one pass per set bit: at most RB_KB_MAX_MFS */
            for (uint8_t n = 0; n < RB_KB_MAX_MFS && m != 0u; n++) {
                uint16_t mf = (uint16_t)__builtin_ctzll(m);
                m &= m - 1u;
                deg[mf] = degree(kb, mf, x);
                if (deg[mf] == 0u) { /* a table rounds to 0: treat as 0 */
                    nz &= ~BIT(mf);
                }
            }
        }
        uint16_t end = (uint16_t)(cls->first_cell + cls->n_cells);
        uint16_t ci = cls->first_cell;
        while (ci < end) { /* bounded: every pass moves ci forward */
            const rb_cell_t *cell = &cells[ci];
            if ((nz & BIT(cell->mf[0])) == 0u) {
                ci = cell->run_end > ci ? cell->run_end : (uint16_t)(ci + 1u);
                continue;
            }
            rb_q15_t v = deg[cell->mf[0]];
            for (uint8_t t = 1; t < cell->n_terms && v != 0u; t++) {
                uint16_t mf = cell->mf[t];
                v = (nz & BIT(mf)) != 0u ? rb_q15_tnorm(tnorm, v, deg[mf]) : 0u;
            }
            if (v != 0u) { /* x OR 0 == x for every T-conorm */
                cellv[ci] = rb_q15_tconorm(tconorm, cellv[ci], v);
            }
            ci++;
        }
    }
}
