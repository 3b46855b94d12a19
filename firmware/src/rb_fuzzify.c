/*
 * rb_fuzzify.c - fuzzification through the generated lookup tables, and the
 * object maps of paper section IV: for each class, a cell is the AND of one
 * object's degrees, then the OR over every object of that class.
 *
 * Degrees are computed lazily, per object, and only for sets that the
 * variable's region mask says are above 0 there. A grid class (rb_class_t)
 * then visits only the cells of those sets, found by table; an obstacle
 * beyond every distance set costs one comparison with its class's gate.
 * Other classes walk their cell runs, skipping a run whose lead degree is
 * 0 whole (x AND 0 is 0 for every T-norm).
 */
#include "rb_engine_internal.h"
#include "rb_q15.h"

#define HEADING_TURN ((int32_t)360 * RB_FIXED_ONE)
#define BIT(m) ((uint64_t)1 << (m))

/* Interpolate between two table entries with unsigned arithmetic (no
 * implementation-defined shifts of negative numbers, so every target rounds
 * alike), without branches: rising and falling edges come in no order.
 * p0 + t on a rising edge, p0 - t on a falling one, t rounded down. */
RB_HOT_INLINE rb_q15_t interp(uint32_t p0, uint32_t p1, uint32_t f, uint32_t shift)
{
    uint32_t neg = 0u - (uint32_t)(p1 < p0);  /* all ones on a falling edge */
    uint32_t mag = ((p1 - p0) ^ neg) - neg;   /* |p1 - p0| */
    uint32_t t = (mag * f) >> shift;
    return (rb_q15_t)(p0 + ((t ^ neg) - neg)); /* p0 + t, or p0 - t */
}

RB_HOT_INLINE rb_q15_t degree(const rb_kb_t *kb, uint16_t mf, int32_t x)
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
    return interp(p[i], p[i + 1u], f, shift);
}

rb_q15_t rb_fuzzify_degree(const rb_kb_t *kb, uint16_t mf, int32_t x)
{
    return degree(kb, mf, x);
}

RB_HOT_INLINE int32_t source_of(const rb_invar_t *var, const rb_object_t *obj)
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
        /* validated to +-RB_CFG_MAX_HEADING_DEG (two turns by default):
         * a turn or two added or taken, as selects, then a division only
         * beyond that */
        x += x < 0 ? HEADING_TURN : 0;
        x += x < 0 ? HEADING_TURN : 0;
        x -= x >= HEADING_TURN ? HEADING_TURN : 0;
        x -= x >= HEADING_TURN ? HEADING_TURN : 0;
        if (x < 0 || x >= HEADING_TURN) {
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

int32_t rb_fuzzify_source(const rb_invar_t *var, const rb_object_t *obj)
{
    return source_of(var, obj);
}

/* x's region (see rb_invar_t): x's bucket gives the knots below it, then
 * a fixed number of steps over the knots inside the bucket; the sentinel
 * knots make every step and the final test safe without bounds tests. */
RB_HOT_INLINE uint32_t region_of(const rb_kb_t *kb, const rb_invar_t *var, int32_t x)
{
    const int32_t *k = &kb->knots[var->first_knot];
    uint32_t lo = 0u;
    if (x > var->min) {
        uint32_t b = (uint32_t)(x - var->min) >> var->bucket_shift;
        lo = kb->buckets[var->first_bucket + (b < var->last_bucket ? b : var->last_bucket)];
    }
    for (uint8_t step = 0; step < var->bucket_knots; step++) {
        lo += (uint32_t)(k[lo] <= x); /* k[n_knots] is INT32_MAX: stops there */
    }
    /* lo = number of knots <= x; on a knot, its own region. k[-1] is
     * INT32_MIN, never a clamped value. */
    return 2u * lo - (uint32_t)(k[(int32_t)lo - 1] == x);
}

/* Which of a variable's sets are above 0 at x. */
RB_HOT_INLINE uint64_t region_mask(const rb_kb_t *kb, const rb_invar_t *var, int32_t x)
{
    return kb->masks[var->first_mask + region_of(kb, var, x)];
}

/* Degrees of the sets in m at x, into deg[]; returns m without the sets
 * whose table rounds to 0 there (treated as 0, as everywhere). */
static inline uint64_t degrees(const rb_kb_t *kb, rb_q15_t *restrict deg, uint64_t m, int32_t x)
{
    uint64_t left = m;
    for (uint8_t n = 0; n < RB_KB_MAX_MFS && left != 0u; n++) { /* one pass per set bit */
        uint16_t mf = (uint16_t)__builtin_ctzll(left);
        left &= left - 1u;
        deg[mf] = degree(kb, mf, x);
        if (deg[mf] == 0u) {
            m &= ~BIT(mf);
        }
    }
    return m;
}

/* OR one object's value into a cell. 0 OR v == v and x OR 0 == x for every
 * T-conorm, so there is nothing to test: this runs without a branch for
 * max, the usual T-conorm. The cell is marked in eng->cell_live, which is
 * how the rules guarded by it are found; a cell marked but left at 0 (a
 * value that rounded to 0) only makes its rules run to 0. */
RB_HOT_INLINE void cell_or(rb_engine_t *eng, uint8_t tconorm, uint32_t c, rb_q15_t v)
{
    eng->cell[c] = rb_q15_tconorm(tconorm, eng->cell[c], v);
    eng->cell_live[c / 32u] |= (uint32_t)1 << (c % 32u);
}

/* One set of a grid variable above 0 for an object: its degree, and where
 * its row (var_a) or column (var_b) starts in the class's grid. */
typedef struct {
    rb_q15_t d;
    uint16_t at;
} grid_term_t;

/* The class's region sets of `var` at x, exactly k of them (rb_class_t:
 * padded with 0s), without degree()'s tests: a fixed-count loop. */
RB_HOT_INLINE uint32_t grid_terms_fast(const rb_kb_t *kb, const rb_invar_t *var, int32_t x, uint16_t first_rset, uint32_t k,
                                       uint32_t scale, grid_term_t *out)
{
    const uint32_t off = (uint32_t)(x - var->min);
    const uint32_t g = off >> var->shift;
    const uint32_t f = off & ((1u << var->shift) - 1u);
    const rb_rset_t *e = &kb->rsets[first_rset + region_of(kb, var, x) * k];
    for (uint32_t i = 0; i < k; i++) {
        const rb_q15_t *p = &kb->mf_points[e[i].base + (int32_t)(g * e[i].mul)];
        out[i].d = interp(p[0], p[e[i].mul], f, var->shift);
        out[i].at = (uint16_t)(e[i].slot * scale);
    }
    return k;
}

/* The sets of `var` in `uses` above 0 at x, from the region masks; returns
 * how many. */
RB_HOT_INLINE uint32_t grid_terms(const rb_kb_t *kb, const rb_invar_t *var, int32_t x, uint64_t uses, uint32_t scale,
                                  grid_term_t *out)
{
    uint64_t m = region_mask(kb, var, x) & uses;
    uint32_t n = 0u;
    for (uint8_t k = 0; k < RB_KB_MAX_REGION_SETS && m != 0u; k++) { /* one pass per set bit */
        uint32_t mf = (uint32_t)__builtin_ctzll(m);
        m &= m - 1u;
        rb_q15_t d = degree(kb, (uint16_t)mf, x);
        out[n].d = d;
        out[n].at = (uint16_t)((mf - var->first_mf + 1u) * scale);
        n += d != 0u ? 1u : 0u; /* a table that rounds to 0 there: the set is 0 */
    }
    return n;
}

/* An object of a grid class (rb_class_t) inside its gate, xa its var_a
 * value: only the cells of its sets above 0 are visited, found by table. */
RB_COLD_PATH void map_grid(rb_engine_t *eng, const rb_class_t *cls, const rb_object_t *obj, int32_t xa)
{
    const rb_kb_t *kb = eng->kb;
    const rb_invar_t *va = &kb->invars[cls->var_a];
    const uint8_t tnorm = kb->tnorm;
    const uint8_t tconorm = kb->tconorm;
    grid_term_t ta[RB_KB_MAX_REGION_SETS];
    grid_term_t tb[RB_KB_MAX_REGION_SETS];
    uint32_t nb = 0u;
    uint32_t na;
    uint32_t stride = 1u; /* n_b + 2 */
    if (cls->var_b != RB_NO_VAR) {
        const rb_invar_t *vb = &kb->invars[cls->var_b];
        int32_t xb = source_of(vb, obj);
        stride = (uint32_t)vb->n_mfs + 2u;
        nb = cls->fast != 0u ? grid_terms_fast(kb, vb, xb, cls->first_rset_b, cls->k_b, 1u, tb)
                             : grid_terms(kb, vb, xb, cls->uses, 1u, tb);
    }
    na = cls->fast != 0u ? grid_terms_fast(kb, va, xa, cls->first_rset_a, cls->k_a, stride, ta)
                         : grid_terms(kb, va, xa, cls->uses, stride, ta);
    const uint16_t *grid = &kb->grid[cls->first_grid];
    /* the kinds of cell the class has not are skipped: their grid entries
     * are all the sink */
    const uint32_t nb_alone = (cls->kinds & RB_CELLS_B) != 0u ? nb : 0u;
    const uint32_t nb_pair = (cls->kinds & RB_CELLS_AB) != 0u ? nb : 0u;
    const uint8_t a_alone = (uint8_t)(cls->kinds & RB_CELLS_A);
    for (uint32_t j = 0; j < nb_alone; j++) { /* row 0: one set of var_b alone */
        cell_or(eng, tconorm, grid[tb[j].at], tb[j].d);
    }
    for (uint32_t i = 0; i < na; i++) {
        const uint16_t *row = &grid[ta[i].at];
        rb_q15_t di = ta[i].d;
        if (a_alone != 0u) {
            cell_or(eng, tconorm, row[0], di); /* one set of var_a alone */
        }
        for (uint32_t j = 0; j < nb_pair; j++) {
            cell_or(eng, tconorm, row[tb[j].at], rb_q15_tnorm(tnorm, di, tb[j].d));
        }
    }
}

/* Any other class: every variable's sets, then a walk over the class's
 * cell runs. */
static void map_generic(rb_engine_t *eng, const rb_class_t *cls, const rb_object_t *obj)
{
    const rb_kb_t *kb = eng->kb;
    rb_q15_t *restrict deg = eng->deg;
    const rb_cell_t *restrict cells = kb->cells;
    const uint8_t tnorm = kb->tnorm;
    const uint8_t tconorm = kb->tconorm;
    /* which sets are above 0 for this object, and their degrees */
    uint64_t nz = 0u;
    for (uint16_t v = 0; v < RB_KB_N_INVARS; v++) {
        const rb_invar_t *var = &kb->invars[v];
        int32_t x = source_of(var, obj);
        nz |= degrees(kb, deg, region_mask(kb, var, x) & cls->uses, x);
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
        cell_or(eng, tconorm, ci, v);
        ci++;
    }
}

/* The snapshot's limits (rb_engine.h): unsigned compares catch negatives. */
#define MAX_DISTANCE ((uint32_t)RB_CFG_MAX_DISTANCE_MM * RB_FIXED_ONE)
#define MAX_HEADING ((uint32_t)RB_CFG_MAX_HEADING_DEG * RB_FIXED_ONE)

rb_status_t rb_fuzzify_cells(rb_engine_t *eng, const rb_snapshot_t *snap)
{
    const rb_kb_t *kb = eng->kb;
    if (snap->count > RB_KB_MAX_OBJECTS) {
        return RB_ERR_TOO_MANY_OBJECTS;
    }
    for (uint16_t c = 0; c <= RB_KB_N_CELLS; c++) {
        eng->cell[c] = 0u; /* OR over no object is 0 */
    }
    eng->cell[RB_KB_N_CELLS + 1u] = RB_Q15_ONE; /* x AND 1 == x: one-cell rules (rb_guarded_t) */
    for (uint16_t w = 0; w < RB_KB_N_CELL_WORDS; w++) {
        eng->cell_live[w] = 0u;
    }

    /* One pass checks each object and maps it: a bad object anywhere makes
     * the step fail (the caller then outputs the defaults), so what the
     * objects before it left in the cells is never read. */
    for (uint16_t k = 0; k < snap->count; k++) {
        const rb_object_t *obj = &snap->obj[k];
        if (obj->cls >= RB_KB_N_CLASSES) {
            return RB_ERR_BAD_CLASS;
        }
        if ((uint32_t)obj->distance > MAX_DISTANCE || (uint32_t)obj->radius > MAX_DISTANCE ||
            (uint32_t)obj->heading + MAX_HEADING > 2u * MAX_HEADING) {
            return RB_ERR_RANGE;
        }
        const rb_class_t *cls = &kb->classes[obj->cls];
        if (cls->map == (uint8_t)RB_MAP_GRID) {
            int32_t xa = source_of(&kb->invars[cls->var_a], obj);
            if (xa >= cls->gate_lo && xa <= cls->gate_hi) { /* most obstacles are beyond every distance set */
                map_grid(eng, cls, obj, xa);
            }
        } else if (cls->n_cells != 0u) {
            map_generic(eng, cls, obj);
        }
    }
    return RB_OK;
}
