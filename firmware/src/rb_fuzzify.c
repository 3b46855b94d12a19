/*
 * rb_fuzzify.c - fuzzification through the generated lookup tables, and the
 * object maps of paper section IV: for each class, a cell is the AND of one
 * object's degrees, then the OR over every object of that class.
 *
 * One pass checks the snapshot and lists the objects inside their class's
 * gate (eng->gate): an obstacle beyond every distance set costs no more.
 * The maps then run class by class. Degrees are computed lazily, per
 * object, and only for sets that the variable's region says are above 0
 * there. A grid class (rb_class_t) visits only the cells of those sets,
 * found by table, in straight-line code when each region has two sets of
 * each variable (map_grid_2x2, the usual case, with RB_CFG_SPEED_COPIES:
 * eng->plan). Other classes walk their
 * cell runs, skipping a run whose lead degree is 0 whole (x AND 0 is 0 for
 * every T-norm).
 */
#include <stddef.h>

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

/* What an input variable reads from an object (rb_insrc_t), clamped to
 * [min, max]; headings are normalised to [0, 360) and not clamped. */
RB_HOT_INLINE int32_t source_value(uint8_t source, int32_t min, int32_t max, const rb_object_t *obj)
{
    int32_t x;
    switch (source) {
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
    if (x < min) {
        x = min;
    }
    if (x > max) {
        x = max;
    }
    return x;
}

RB_HOT_INLINE int32_t source_of(const rb_invar_t *var, const rb_object_t *obj)
{
    return source_value(var->source, var->min, var->max, obj);
}

int32_t rb_fuzzify_source(const rb_invar_t *var, const rb_object_t *obj)
{
    return source_of(var, obj);
}

/* x's region (see rb_invar_t): x's bucket gives the knots below it, then
 * a fixed number of steps over the knots inside the bucket; the sentinel
 * knots make every step and the final test safe without bounds tests. */
RB_HOT_INLINE uint32_t region_in(const int32_t *k, const uint8_t *buckets, int32_t min, uint32_t last_bucket,
                                 uint32_t bucket_shift, uint32_t steps, int32_t x)
{
    uint32_t lo = 0u;
    if (x > min) {
        uint32_t b = (uint32_t)(x - min) >> bucket_shift;
        lo = buckets[b < last_bucket ? b : last_bucket];
    }
    for (uint32_t step = 0; step < steps; step++) {
        lo += (uint32_t)(k[lo] <= x); /* k[n_knots] is INT32_MAX: stops there */
    }
    /* lo = number of knots <= x; on a knot, its own region. k[-1] is
     * INT32_MIN, never a clamped value. */
    return 2u * lo - (uint32_t)(k[(int32_t)lo - 1] == x);
}

RB_HOT_INLINE uint32_t region_of(const rb_kb_t *kb, const rb_invar_t *var, int32_t x)
{
    return region_in(&kb->knots[var->first_knot], &kb->buckets[var->first_bucket], var->min, var->last_bucket,
                     var->bucket_shift, var->bucket_knots, x);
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
 * max, the usual T-conorm. The rules find the cells above 0 by a scan
 * after the maps (rb_engine.c: live_cells). */
RB_HOT_INLINE void cell_or(rb_engine_t *eng, uint8_t tconorm, uint32_t c, rb_q15_t v)
{
    eng->cell[c] = rb_q15_tconorm(tconorm, eng->cell[c], v);
}

/* One set of a grid variable above 0 for an object: its degree, and where
 * its row (var_a) or column (var_b) starts in the class's grid. */
typedef struct {
    rb_q15_t d;
    uint16_t at;
} grid_term_t;

/* One region set's degree at x (rb_rset_t), g and f x's table step and
 * fraction. */
RB_HOT_INLINE rb_q15_t rset_degree(const rb_q15_t *points, const rb_rset_t *e, uint32_t g, uint32_t f, uint32_t shift)
{
    const rb_q15_t *p = &points[e->base + (int32_t)(g * e->mul)];
    return interp(p[0], p[e->mul], f, shift);
}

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
        out[i].d = rset_degree(kb->mf_points, &e[i], g, f, var->shift);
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
 * value: only the cells of its sets above 0 are visited, found by table.
 * The operators are parameters so that map_class can pass constants. */
RB_HOT_INLINE void map_grid(rb_engine_t *eng, const rb_class_t *cls, const rb_invar_t *va, const rb_invar_t *vb,
                            uint8_t has_b, const rb_object_t *obj, int32_t xa, uint8_t tnorm, uint8_t tconorm)
{
    const rb_kb_t *kb = eng->kb;
    grid_term_t ta[RB_KB_MAX_REGION_SETS];
    grid_term_t tb[RB_KB_MAX_REGION_SETS];
    uint32_t nb = 0u;
    uint32_t na;
    uint32_t stride = 1u; /* n_b + 2 */
    if (has_b != 0u) {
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

#if RB_CFG_SPEED_COPIES
/* The straight-line copy of the maps (RB_CFG_SPEED_COPIES), for the grid
 * classes with two sets per region of each variable. It reads each class
 * from eng->plan, resolved from the tables at init: table pointers and
 * 32-bit fields that its stores into eng->cell cannot alias, so they stay
 * in registers instead of being read again for every object. */
#define RB_PLAN_GENERIC 0u /* map_grid, as without the copies */
#define RB_PLAN_2X2 1u     /* map_grid_2x2 */
#define RB_PLAN_PAPER 2u   /* map_grid_2x2 with the paper's shape as constants */

static void axis_init(rb_grid_axis_t *ax, const rb_kb_t *kb, const rb_invar_t *var, uint16_t first_rset)
{
    ax->knots = &kb->knots[var->first_knot];
    ax->buckets = &kb->buckets[var->first_bucket];
    ax->rsets = &kb->rsets[first_rset];
    ax->min = var->min;
    ax->max = var->max;
    ax->last_bucket = var->last_bucket;
    ax->shift = var->shift;
    ax->bucket_shift = var->bucket_shift;
    ax->bucket_knots = var->bucket_knots;
    ax->source = var->source;
}

/* region_of() on an axis: the first of x's k region sets. steps is
 * ax->bucket_knots, or that as a constant. */
RB_HOT_INLINE const rb_rset_t *axis_sets(const rb_grid_axis_t *ax, int32_t x, uint32_t k, uint32_t steps)
{
    const uint32_t r = region_in(ax->knots, ax->buckets, ax->min, ax->last_bucket, ax->bucket_shift, steps, x);
    return &ax->rsets[(size_t)r * k];
}

/* x's two region sets on the axis of a 2x2 class, and their degrees into
 * d[0] and d[1]. steps as for axis_sets. */
RB_HOT_INLINE const rb_rset_t *axis_pair(const rb_q15_t *points, const rb_grid_axis_t *ax, int32_t x, uint32_t steps,
                                         rb_q15_t *d)
{
    const rb_rset_t *e = axis_sets(ax, x, 2u, steps);
    const uint32_t off = (uint32_t)(x - ax->min);
    const uint32_t g = off >> ax->shift;
    const uint32_t f = off & ((1u << ax->shift) - 1u);
    d[0] = rset_degree(points, &e[0], g, f, ax->shift);
    d[1] = rset_degree(points, &e[1], g, f, ax->shift);
    return e;
}

/* The shape of a 2x2 class that map_class gives a copy of its own: the
 * paper's (clearance and heading, one knot per bucket at most). */
typedef struct {
    uint8_t src_a, src_b;     /* the variables' sources */
    uint32_t steps_a, steps_b; /* their bucket_knots */
} grid_shape_t;
static const grid_shape_t PAPER_SHAPE = {(uint8_t)RB_SRC_CLEARANCE, (uint8_t)RB_SRC_HEADING, 1u, 1u};

/* A fast grid class with two region sets per region of each variable (sets
 * that overlap pairwise, as most partitions do), one object inside the
 * gate: straight-line code. The cells and their order are map_grid's. */
RB_HOT_INLINE void map_grid_2x2(rb_engine_t *eng, const rb_grid_plan_t *plan, grid_shape_t sh, const rb_object_t *obj,
                                uint8_t tnorm, uint8_t tconorm)
{
    const rb_grid_axis_t *a = &plan->a;
    const rb_grid_axis_t *b = &plan->b;
    const uint16_t *grid = plan->grid;
    const uint32_t stride = plan->stride;
    const uint32_t kinds = plan->kinds;
    const rb_q15_t *points = eng->kb->mf_points;
    rb_q15_t db[2];
    rb_q15_t da[2];
    const rb_rset_t *eb = axis_pair(points, b, source_value(sh.src_b, b->min, b->max, obj), sh.steps_b, db);
    const rb_rset_t *ea = axis_pair(points, a, source_value(sh.src_a, a->min, a->max, obj), sh.steps_a, da);
    const rb_q15_t db0 = db[0];
    const rb_q15_t db1 = db[1];
    const rb_q15_t da0 = da[0];
    const rb_q15_t da1 = da[1];
    const uint32_t sb0 = eb[0].slot;
    const uint32_t sb1 = eb[1].slot;
    const uint16_t *row0 = &grid[(size_t)ea[0].slot * stride];
    const uint16_t *row1 = &grid[(size_t)ea[1].slot * stride];
    if ((kinds & RB_CELLS_B) != 0u) {
        cell_or(eng, tconorm, grid[sb0], db0);
        cell_or(eng, tconorm, grid[sb1], db1);
    }
    if ((kinds & RB_CELLS_A) != 0u) {
        cell_or(eng, tconorm, row0[0], da0);
    }
    if ((kinds & RB_CELLS_AB) != 0u) {
        cell_or(eng, tconorm, row0[sb0], rb_q15_tnorm(tnorm, da0, db0));
        cell_or(eng, tconorm, row0[sb1], rb_q15_tnorm(tnorm, da0, db1));
    }
    if ((kinds & RB_CELLS_A) != 0u) {
        cell_or(eng, tconorm, row1[0], da1);
    }
    if ((kinds & RB_CELLS_AB) != 0u) {
        cell_or(eng, tconorm, row1[sb0], rb_q15_tnorm(tnorm, da1, db0));
        cell_or(eng, tconorm, row1[sb1], rb_q15_tnorm(tnorm, da1, db1));
    }
}

/* map_grid_2x2 over the listed objects of class c; sh constant or not. */
RB_HOT_INLINE void map_list_2x2(rb_engine_t *eng, uint8_t c, const rb_snapshot_t *snap, const uint16_t *todo,
                                uint16_t n_todo, const rb_grid_plan_t *plan, grid_shape_t sh, uint8_t tnorm,
                                uint8_t tconorm)
{
    for (uint16_t i = 0; i < n_todo; i++) {
        const rb_object_t *obj = &snap->obj[todo[i]];
        if (obj->cls == c) {
            map_grid_2x2(eng, plan, sh, obj, tnorm, tconorm);
        }
    }
}

#endif /* RB_CFG_SPEED_COPIES */

/* Every object of grid class c inside its gate (todo: the snapshot's
 * objects inside their gates, in snapshot order, so that a cell's OR sees
 * its objects in that order: probsum rounds by it). */
RB_HOT_INLINE void map_class(rb_engine_t *eng, uint8_t c, const rb_snapshot_t *snap, const uint16_t *todo,
                             uint16_t n_todo, uint8_t tnorm, uint8_t tconorm)
{
#if RB_CFG_SPEED_COPIES
    const rb_grid_plan_t *plan = &eng->plan[c];
    if (plan->shape == RB_PLAN_PAPER) {
        map_list_2x2(eng, c, snap, todo, n_todo, plan, PAPER_SHAPE, tnorm, tconorm);
        return;
    }
    if (plan->shape == RB_PLAN_2X2) {
        const grid_shape_t any = {(uint8_t)plan->a.source, (uint8_t)plan->b.source, plan->a.bucket_knots,
                                  plan->b.bucket_knots};
        map_list_2x2(eng, c, snap, todo, n_todo, plan, any, tnorm, tconorm);
        return;
    }
#endif
    const rb_kb_t *kb = eng->kb;
    const rb_class_t *cls = &kb->classes[c];
    const rb_invar_t *va = &kb->invars[cls->var_a];
    const uint8_t has_b = cls->var_b != RB_NO_VAR ? 1u : 0u;
    const rb_invar_t *vb = &kb->invars[has_b != 0u ? cls->var_b : cls->var_a]; /* read only if has_b */
    for (uint16_t i = 0; i < n_todo; i++) {
        const rb_object_t *obj = &snap->obj[todo[i]];
        if (obj->cls == c) {
            map_grid(eng, cls, va, vb, has_b, obj, source_of(va, obj), tnorm, tconorm);
        }
    }
}

/* min and max, most bases' operators, get a copy of their own in which
 * the operators are constants; any other pair shares one. */
RB_COLD_PATH void map_class_min_max(rb_engine_t *eng, uint8_t c, const rb_snapshot_t *snap, const uint16_t *todo,
                                    uint16_t n_todo)
{
    map_class(eng, c, snap, todo, n_todo, (uint8_t)RB_TNORM_MIN, (uint8_t)RB_TCONORM_MAX);
}

RB_COLD_PATH void map_class_any(rb_engine_t *eng, uint8_t c, const rb_snapshot_t *snap, const uint16_t *todo,
                                uint16_t n_todo)
{
    map_class(eng, c, snap, todo, n_todo, eng->kb->tnorm, eng->kb->tconorm);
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

void rb_fuzzify_plan(rb_engine_t *eng)
{
    const rb_kb_t *kb = eng->kb;
#if RB_CFG_SPEED_COPIES
    for (uint16_t c = 0; c < RB_KB_N_CLASSES; c++) {
        const rb_class_t *cls = &kb->classes[c];
        rb_grid_plan_t *p = &eng->plan[c];
        p->shape = RB_PLAN_GENERIC;
        if (cls->map != (uint8_t)RB_MAP_GRID || cls->var_b == RB_NO_VAR || cls->fast == 0u || cls->k_a != 2u ||
            cls->k_b != 2u) {
            continue;
        }
        const rb_invar_t *va = &kb->invars[cls->var_a];
        const rb_invar_t *vb = &kb->invars[cls->var_b];
        axis_init(&p->a, kb, va, cls->first_rset_a);
        axis_init(&p->b, kb, vb, cls->first_rset_b);
        p->grid = &kb->grid[cls->first_grid];
        p->stride = (uint32_t)vb->n_mfs + 2u;
        p->kinds = cls->kinds;
        p->shape = (p->a.source == PAPER_SHAPE.src_a && p->b.source == PAPER_SHAPE.src_b &&
                    p->a.bucket_knots == PAPER_SHAPE.steps_a && p->b.bucket_knots == PAPER_SHAPE.steps_b)
                       ? RB_PLAN_PAPER
                       : RB_PLAN_2X2;
    }
#endif
    for (uint16_t c = 0; c < RB_KB_N_CLASSES; c++) {
        const rb_class_t *cls = &kb->classes[c];
        rb_gate_t *g = &eng->gate[c];
        g->lo = INT32_MIN; /* mapped whatever its values */
        g->hi = INT32_MAX;
        g->rmask = 0;
        if (cls->map != (uint8_t)RB_MAP_GRID) {
            if (cls->n_cells == 0u) {
                g->lo = INT32_MAX; /* never: x <= RB_CFG_MAX_DISTANCE_MM */
                g->hi = INT32_MIN;
            }
            continue;
        }
        const rb_invar_t *va = &kb->invars[cls->var_a];
        if (va->source != (uint8_t)RB_SRC_CLEARANCE && va->source != (uint8_t)RB_SRC_DISTANCE) {
            continue;
        }
        /* source_of clamps the clearance at 0, then both to [min, max] */
        int32_t mn = va->min;
        const int32_t mx = va->max;
        if (va->source == (uint8_t)RB_SRC_CLEARANCE) {
            g->rmask = -1;
            mn = mn > 0 ? mn : 0;
        }
        if (mn > mx) {
            continue; /* the clamp gives one value: map the object, as is safe */
        }
        if (cls->gate_lo > cls->gate_hi || cls->gate_lo > mx || cls->gate_hi < mn) {
            g->lo = INT32_MAX; /* no clamped value is inside the gate */
            g->hi = INT32_MIN;
            continue;
        }
        /* clamp(x) >= gate_lo exactly when x >= gate_lo, or always when
         * gate_lo <= mn; likewise at the top */
        g->lo = cls->gate_lo <= mn ? INT32_MIN : cls->gate_lo;
        g->hi = cls->gate_hi >= mx ? INT32_MAX : cls->gate_hi;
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

    /* One pass checks every object before any is mapped (a bad object
     * anywhere makes the step fail: the caller then outputs the defaults)
     * and lists those inside their class's gate (eng->gate); most
     * obstacles are beyond every distance set and cost no more than this. */
    uint16_t todo[RB_KB_MAX_OBJECTS];
    uint16_t n_todo = 0u;
    for (uint16_t k = 0; k < snap->count; k++) {
        const rb_object_t *obj = &snap->obj[k];
        if (obj->cls >= RB_KB_N_CLASSES) {
            return RB_ERR_BAD_CLASS;
        }
        if ((uint32_t)obj->distance > MAX_DISTANCE || (uint32_t)obj->radius > MAX_DISTANCE ||
            (uint32_t)obj->heading + MAX_HEADING > 2u * MAX_HEADING) {
            return RB_ERR_RANGE;
        }
        const rb_gate_t *g = &eng->gate[obj->cls];
        const int32_t x = obj->distance - (obj->radius & g->rmask);
        const uint32_t in = (uint32_t)(x >= g->lo) & (uint32_t)(x <= g->hi);
        todo[n_todo] = k;
        n_todo = (uint16_t)(n_todo + in);
    }
    /* Then class by class, so that each class's loop keeps its tables in
     * registers. */
    const uint8_t min_max = (uint8_t)(RB_CFG_SPEED_COPIES != 0 && kb->tnorm == (uint8_t)RB_TNORM_MIN &&
                                      kb->tconorm == (uint8_t)RB_TCONORM_MAX);
    for (uint8_t c = 0; c < RB_KB_N_CLASSES; c++) {
        const rb_class_t *cls = &kb->classes[c];
        if (cls->map == (uint8_t)RB_MAP_GRID) {
            if (min_max != 0u) {
                map_class_min_max(eng, c, snap, todo, n_todo);
            } else {
                map_class_any(eng, c, snap, todo, n_todo);
            }
        } else {
            for (uint16_t i = 0; i < n_todo; i++) {
                if (snap->obj[todo[i]].cls == c) {
                    map_generic(eng, cls, &snap->obj[todo[i]]);
                }
            }
        }
    }
    return RB_OK;
}
