/*
 * rb_fuzzify.c - fuzzification through the generated lookup tables, and the
 * object maps of paper section IV: for each class, a cell is the AND of one
 * object's degrees, then the OR over every object of that class.
 *
 * Read from the bottom up, as a step runs (rb_fuzzify_cells):
 *  1. one pass checks the snapshot and lists the objects inside their
 *     class's gate (eng->gate): an obstacle beyond every distance set costs
 *     no more than that;
 *  2. then class by class, each listed object of a grid class (rb_class_t:
 *     every cell is one set of var_a, of var_b, or one of each) reads its
 *     two values (source_value), finds the sets above 0 on each axis
 *     (axis_terms) and ORs into the cells of those sets only (map_grid);
 *  3. an axis finds its sets, in this order, from the generator's table
 *     steps (rb_map_step_t: two multiply-adds, most objects of the classes
 *     that have them), the class's region sets (a region search, then the
 *     tables), or the region masks; any other class walks its cell runs
 *     (map_generic).
 * At init (rb_fuzzify_plan) each class gets its gate and, if a grid, its
 * axes and shape (eng->map). The Cortex-M4 image is the performance
 * target: what is here is what
 * measured fastest there (make bench-target), and the host runs the same.
 */
#include <stddef.h>

#include "rb_engine_internal.h"
#include "rb_q15.h"

#define HEADING_TURN ((int32_t)360 * RB_FIXED_ONE)
#define BIT(m) ((uint64_t)1 << (m))

/* ---- Degrees ----------------------------------------------------------- */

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

/* One set's degree at x from its table (rb_mf_t), with its ends. */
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
    return interp(p[i], p[i + 1u], f, shift);
}

rb_q15_t rb_fuzzify_degree(const rb_kb_t *kb, uint16_t mf, int32_t x)
{
    return degree(kb, mf, x);
}

/* ---- What a variable reads from an object --------------------------------- */

/* What an input variable reads from an object (rb_insrc_t), clamped to
 * [min, max]; headings are normalised to [0, 360) and not clamped. */
static inline int32_t source_value(uint8_t source, int32_t min, int32_t max, const rb_object_t *obj)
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
        /* validated to +-RB_CFG_MAX_HEADING_DEG: a turn or two added or
         * taken, as selects (conditional instructions on the Cortex-M4),
         * then a division only beyond that */
        x = obj->heading;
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

/* The values source_value can give for var, [*mn, *mx] (*mn > *mx: the
 * clamp gives one value, max). The generator's table steps cover the same
 * range (mapsteps.py: _source_range). */
static void source_range(const rb_invar_t *var, int32_t *mn, int32_t *mx)
{
    *mn = var->min;
    *mx = var->max;
    if (var->source == (uint8_t)RB_SRC_HEADING) {
        *mn = 0; /* normalised, not clamped */
        *mx = HEADING_TURN - 1;
    } else if (var->source == (uint8_t)RB_SRC_CLEARANCE && *mn < 0) {
        *mn = 0; /* clamped at 0 first */
    }
}

int32_t rb_fuzzify_source(const rb_invar_t *var, const rb_object_t *obj)
{
    return source_of(var, obj);
}

/* ---- Regions: which sets are above 0 at x ----------------------------------- */

/* x's region (see rb_invar_t): x's bucket gives the knots below it, then
 * a fixed number of steps over the knots inside the bucket; the sentinel
 * knots make every step and the final test safe without bounds tests. */
static inline uint32_t region_of(const rb_kb_t *kb, const rb_invar_t *var, int32_t x)
{
    const int32_t *k = &kb->knots[var->first_knot];
    uint32_t lo = 0u;
    if (x > var->min) {
        uint32_t b = (uint32_t)(x - var->min) >> var->bucket_shift;
        lo = kb->buckets[var->first_bucket + (b < var->last_bucket ? b : var->last_bucket)];
    }
    for (uint32_t step = 0; step < var->bucket_knots; step++) {
        lo += (uint32_t)(k[lo] <= x); /* k[n_knots] is INT32_MAX: stops there */
    }
    /* lo = number of knots <= x; on a knot, its own region. k[-1] is
     * INT32_MIN, never a clamped value. */
    return 2u * lo - (uint32_t)(k[(int32_t)lo - 1] == x);
}

/* Which of a variable's sets are above 0 at x. */
static inline uint64_t region_mask(const rb_kb_t *kb, const rb_invar_t *var, int32_t x)
{
    return kb->masks[var->first_mask + region_of(kb, var, x)];
}

/* OR one object's value into a cell. 0 OR v == v and x OR 0 == x for every
 * T-conorm, so there is nothing to test: this runs without a branch for
 * max, the usual T-conorm. The rules find the cells above 0 by a scan
 * after the maps (rb_engine.c: live_cells). */
RB_HOT_INLINE void cell_or(rb_engine_t *eng, uint8_t tconorm, uint32_t c, rb_q15_t v)
{
    eng->cell[c] = rb_q15_tconorm(tconorm, eng->cell[c], v);
}

/* ---- Grid classes ------------------------------------------------------- */

/* One set of a grid variable for an object: its degree (0 for padding),
 * and where its row (var_a) or column (var_b) starts in the class's grid. */
typedef struct {
    rb_q15_t d;
    uint16_t at;
} grid_term_t;

/* One axis of a grid class (rb_map_axis_t, set at init). */
typedef rb_map_axis_t axis_t;

/* The class's region sets of the axis at x, exactly k of them (rb_class_t:
 * padded with 0s), without degree()'s tests: a fixed-count loop. Set i's
 * entries are mf_points[base + g * mul] and the next (mul 0: a constant). */
RB_HOT_INLINE uint32_t terms_by_region(const rb_kb_t *kb, const axis_t *ax, uint32_t k, int32_t x, grid_term_t *out)
{
    const rb_invar_t *var = ax->var;
    const uint32_t off = (uint32_t)(x - var->min);
    const uint32_t g = off >> ax->shift;
    const uint32_t f = off & ((1u << ax->shift) - 1u);
    const rb_rset_t *e = &kb->rsets[ax->first_rset + region_of(kb, var, x) * k];
#pragma GCC unroll 4
    for (uint32_t i = 0; i < k; i++) {
        const rb_q15_t *p = &kb->mf_points[e[i].base + (int32_t)(g * e[i].mul)];
        out[i].d = interp(p[0], p[e[i].mul], f, ax->shift);
        out[i].at = (uint16_t)(e[i].slot * ax->scale);
    }
    return k;
}

/* The sets of the axis's variable that the class uses above 0 at x, from
 * the region masks (a class the generator found no region sets for). */
static inline uint32_t terms_by_mask(const rb_kb_t *kb, const axis_t *ax, int32_t x, grid_term_t *out)
{
    uint64_t m = region_mask(kb, ax->var, x) & ax->uses;
    uint32_t n = 0u;
    for (uint8_t k = 0; k < RB_CFG_MAX_REGION_SETS && m != 0u; k++) { /* one pass per set bit */
        uint32_t mf = (uint32_t)__builtin_ctzll(m);
        m &= m - 1u;
        rb_q15_t d = degree(kb, (uint16_t)mf, x);
        out[n].d = d;
        out[n].at = (uint16_t)((mf - ax->var->first_mf + 1u) * ax->scale);
        n += d != 0u ? 1u : 0u; /* a table that rounds to 0 there: the set is 0 */
    }
    return n;
}

/* The axis's sets for an object at x, into out[]; returns how many. Inside
 * one of the axis's table steps (and at its first value when the step says
 * it holds there) both degrees are (k + d * f) >> 16, bit for bit what the
 * region sets give; elsewhere, the region search. k: the class's region
 * sets per region (a constant 2 for the usual shape), 0 if it has none. */
RB_HOT_INLINE uint32_t axis_terms(const rb_kb_t *kb, const axis_t *ax, uint32_t k, int32_t x, grid_term_t *out)
{
    const uint32_t off = (uint32_t)x - ax->step_lo; /* below step_lo: wraps past n_steps */
    const uint32_t g = off >> ax->shift;
    const uint32_t f = off & ((1u << ax->shift) - 1u);
    if (g < ax->n_steps) {
        const rb_map_step_t *st = &ax->steps[g];
        if ((f | (st->at & RB_STEP_START)) != 0u) {
            out[0].d = (rb_q15_t)((st->k[0] + st->d[0] * f) >> 16);
            out[1].d = (rb_q15_t)((st->k[1] + st->d[1] * f) >> 16);
            out[0].at = (uint16_t)(st->at & (RB_STEP_START - 1u));
            out[1].at = (uint16_t)(st->at >> 16);
            return 2u; /* steps exist only where k is 2 */
        }
    }
    return k != 0u ? terms_by_region(kb, ax, k, x, out) : terms_by_mask(kb, ax, x, out);
}

/* An object of a grid class inside its gate: only the cells of its sets
 * above 0 are visited, found by table (grid). The kinds of cell the class
 * has not are skipped: their grid entries are all the sink. The shape
 * (k_a, k_b: sets per region, src_a, src_b: the variables' sources) and
 * the operators are parameters so that map_class can pass constants for
 * the usual ones: the loops then run straight. */
RB_HOT_INLINE void map_grid(rb_engine_t *eng, const uint16_t *grid, uint32_t kinds, const axis_t *a, const axis_t *b,
                            const rb_object_t *obj, uint32_t k_a, uint32_t k_b, uint8_t src_a, uint8_t src_b,
                            uint8_t tnorm, uint8_t tconorm)
{
    const rb_kb_t *kb = eng->kb;
    grid_term_t ta[RB_CFG_MAX_REGION_SETS];
    grid_term_t tb[RB_CFG_MAX_REGION_SETS];
    uint32_t nb = 0u;
    if (b != NULL) {
        nb = axis_terms(kb, b, k_b, source_value(src_b, b->var->min, b->var->max, obj), tb);
    }
    const uint32_t na = axis_terms(kb, a, k_a, source_value(src_a, a->var->min, a->var->max, obj), ta);
    /* with the counts constant (the usual shape), the loops are unrolled:
     * straight-line code with the terms in registers */
    if ((kinds & RB_CELLS_B) != 0u) {
#pragma GCC unroll 4
        for (uint32_t j = 0; j < nb; j++) { /* row 0: one set of var_b alone */
            cell_or(eng, tconorm, grid[tb[j].at], tb[j].d);
        }
    }
#pragma GCC unroll 4
    for (uint32_t i = 0; i < na; i++) {
        const uint16_t *row = &grid[ta[i].at];
        const rb_q15_t di = ta[i].d;
        if ((kinds & RB_CELLS_A) != 0u) {
            cell_or(eng, tconorm, row[0], di); /* column 0: one set of var_a alone */
        }
        if ((kinds & RB_CELLS_AB) != 0u) {
#pragma GCC unroll 4
            for (uint32_t j = 0; j < nb; j++) {
                cell_or(eng, tconorm, row[tb[j].at], rb_q15_tnorm(tnorm, di, tb[j].d));
            }
        }
    }
}

/* The objects of grid class c in todo[0, n) (the snapshot's objects inside
 * their gates, in snapshot order, so that a cell's OR sees its objects in
 * that order: probsum rounds by it), with the class's shape as given. */
RB_HOT_INLINE void map_objects(rb_engine_t *eng, uint8_t c, const rb_snapshot_t *snap, const uint8_t *todo, uint32_t n,
                               const rb_map_class_t *m, const axis_t *b, uint32_t kinds, uint32_t k_a, uint32_t k_b,
                               uint8_t src_a, uint8_t src_b, uint8_t tnorm, uint8_t tconorm)
{
    const uint16_t *grid = m->grid;
    /* the axes as locals: they then stay in registers (or the stack) for
     * the whole loop, where from eng->map they are read for every object */
    const axis_t la = m->a;
    const axis_t lb = *(b != NULL ? b : &m->a);
    const axis_t *a = &la;
    b = b != NULL ? &lb : NULL;
    for (uint32_t i = 0; i < n; i++) {
        /* todo[0, n) is written (rb_fuzzify_cells) */
        const rb_object_t *obj = &snap->obj[todo[i]]; /* NOLINT(clang-analyzer-core.uninitialized.ArraySubscript) */
        if (obj->cls == c) {
            map_grid(eng, grid, kinds, a, b, obj, k_a, k_b, src_a, src_b, tnorm, tconorm);
        }
    }
}

/* How a grid class's objects are mapped (rb_map_class_t.shape, set at
 * init): with the usual operators, the paper's shape, two sets per region
 * of a clearance and a heading (MARMOT's classes, and most bases'), runs
 * with that shape as constants: straight-line code, without the loops'
 * counters or the sources' switch (make bench-target: 40 % fewer
 * instructions per obstacle on the Cortex-M4); the paper's obstacles,
 * with the sets of distance alone and with a heading, have their kinds of
 * cell as constants too. */
#define SHAPE_ANY 0u
#define SHAPE_PAPER 1u
#define SHAPE_PAPER_A_AB 2u

/* Every listed object of grid class c; paper: the operators are min and
 * max (the paper's shapes get their constants only there). */
RB_HOT_INLINE void map_class(rb_engine_t *eng, uint8_t c, const rb_snapshot_t *snap, const uint8_t *todo,
                             uint32_t n_todo, uint8_t tnorm, uint8_t tconorm, uint8_t paper)
{
    const rb_class_t *cls = &eng->kb->classes[c];
    const rb_map_class_t *m = &eng->map[c];
    const uint32_t kinds = cls->kinds;
    if (paper != 0u && m->shape == SHAPE_PAPER_A_AB) {
        map_objects(eng, c, snap, todo, n_todo, m, &m->b, RB_CELLS_A | RB_CELLS_AB, 2u, 2u,
                    (uint8_t)RB_SRC_CLEARANCE, (uint8_t)RB_SRC_HEADING, tnorm, tconorm);
    } else if (paper != 0u && m->shape == SHAPE_PAPER) {
        map_objects(eng, c, snap, todo, n_todo, m, &m->b, kinds, 2u, 2u, (uint8_t)RB_SRC_CLEARANCE,
                    (uint8_t)RB_SRC_HEADING, tnorm, tconorm);
    } else {
        map_objects(eng, c, snap, todo, n_todo, m, cls->var_b != RB_NO_VAR ? &m->b : NULL, kinds,
                    cls->fast != 0u ? cls->k_a : 0u, cls->fast != 0u ? cls->k_b : 0u, m->a.var->source,
                    m->b.var->source, tnorm, tconorm);
    }
}

/* min and max, most bases' operators, get a copy of their own in which
 * the operators are constants (a compare and a select per cell, where the
 * general T-norm is a switch), with the paper's shape; any other pair
 * shares one, with the loops. */
RB_COLD_PATH void map_class_min_max(rb_engine_t *eng, uint8_t c, const rb_snapshot_t *snap, const uint8_t *todo,
                                    uint32_t n_todo)
{
    map_class(eng, c, snap, todo, n_todo, (uint8_t)RB_TNORM_MIN, (uint8_t)RB_TCONORM_MAX, 1u);
}

RB_COLD_PATH void map_class_any(rb_engine_t *eng, uint8_t c, const rb_snapshot_t *snap, const uint8_t *todo,
                                uint32_t n_todo)
{
    map_class(eng, c, snap, todo, n_todo, eng->kb->tnorm, eng->kb->tconorm, 0u);
}

/* ---- Any other class ---------------------------------------------------- */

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

/* Every variable's sets, then a walk over the class's cell runs, skipping
 * a run whose lead degree is 0 whole (x AND 0 is 0 for every T-norm). */
static void map_generic(rb_engine_t *eng, const rb_class_t *cls, const rb_object_t *obj)
{
    const rb_kb_t *kb = eng->kb;
    rb_q15_t *restrict deg = eng->deg;
    const rb_cell_t *restrict cells = kb->cells;
    const uint8_t tnorm = kb->tnorm;
    const uint8_t tconorm = kb->tconorm;
    /* which sets are above 0 for this object, and their degrees */
    uint64_t nz = 0u;
    for (uint16_t v = 0; v < kb->n_invars; v++) {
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

/* ---- At init: the gates --------------------------------------------------- */

static void axis_plan(axis_t *ax, const rb_kb_t *kb, const rb_class_t *cls, uint8_t v, uint16_t first_rset,
                      int32_t step_lo, uint16_t first_step, uint16_t n_steps, uint32_t scale)
{
    ax->var = &kb->invars[v];
    ax->steps = &kb->steps[first_step];
    ax->step_lo = (uint32_t)step_lo;
    ax->n_steps = n_steps;
    ax->shift = ax->var->shift;
    ax->scale = scale;
    ax->first_rset = first_rset;
    ax->uses = cls->uses;
}

/* eng->map: each grid class's axes and shape, from the verified tables. */
static void map_plan(rb_engine_t *eng)
{
    const rb_kb_t *kb = eng->kb;
    for (uint16_t c = 0; c < kb->n_classes; c++) {
        const rb_class_t *cls = &kb->classes[c];
        rb_map_class_t *m = &eng->map[c];
        if (cls->map != (uint8_t)RB_MAP_GRID) {
            continue; /* never read */
        }
        const uint8_t has_b = cls->var_b != RB_NO_VAR ? 1u : 0u;
        axis_plan(&m->a, kb, cls, cls->var_a, cls->first_rset_a, cls->step_lo_a, cls->first_step_a, cls->n_steps_a,
                  has_b != 0u ? (uint32_t)kb->invars[cls->var_b].n_mfs + 2u : 1u);
        axis_plan(&m->b, kb, cls, has_b != 0u ? cls->var_b : cls->var_a, cls->first_rset_b, cls->step_lo_b,
                  cls->first_step_b, cls->n_steps_b, 1u);
        m->grid = &kb->grid[cls->first_grid];
        m->shape = SHAPE_ANY;
        if (has_b != 0u && cls->fast != 0u && cls->k_a == 2u && cls->k_b == 2u &&
            m->a.var->source == (uint8_t)RB_SRC_CLEARANCE && m->b.var->source == (uint8_t)RB_SRC_HEADING) {
            m->shape = cls->kinds == (RB_CELLS_A | RB_CELLS_AB) ? SHAPE_PAPER_A_AB : SHAPE_PAPER;
        }
    }
}

void rb_fuzzify_plan(rb_engine_t *eng)
{
    const rb_kb_t *kb = eng->kb;
    map_plan(eng);
    for (uint16_t c = 0; c < kb->n_classes; c++) {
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
        int32_t mn;
        int32_t mx;
        source_range(va, &mn, &mx);
        g->rmask = va->source == (uint8_t)RB_SRC_CLEARANCE ? -1 : 0;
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
    for (uint16_t c = 0; c < kb->n_classes; c++) {
        rb_gate_t *g = &eng->gate[c];
        g->span = g->lo <= g->hi ? (uint32_t)g->hi - (uint32_t)g->lo : 0u;
    }
    /* the classes the base has not: every object listed, so that
     * rb_fuzzify_cells finds it (and refuses the snapshot) */
    for (uint32_t c = kb->n_classes; c < RB_CFG_MAX_CLASSES; c++) {
        rb_gate_t *g = &eng->gate[c];
        g->lo = 0;
        g->hi = -1;
        g->span = UINT32_MAX;
        g->rmask = 0;
    }
}

/* ---- The step: snapshot to cells ----------------------------------------- */

/* The snapshot's limits (rb_engine.h): unsigned compares catch negatives. */
#define MAX_DISTANCE ((uint32_t)RB_CFG_MAX_DISTANCE_MM * RB_FIXED_ONE)
#define MAX_HEADING ((uint32_t)RB_CFG_MAX_HEADING_DEG * RB_FIXED_ONE)
/* The largest 2^k - 1 <= MAX_DISTANCE (MAX_DISTANCE's bits smeared right,
 * then halved): a | b <= it exactly when both a and b are. */
#define SMEAR1(x) ((x) | ((x) >> 1) | ((x) >> 2) | ((x) >> 3))
#define SMEAR2(x) (SMEAR1(x) | (SMEAR1(x) >> 4))
#define SMEAR3(x) (SMEAR2(x) | (SMEAR2(x) >> 8))
#define DISTANCE_BOUND ((SMEAR3(MAX_DISTANCE) | (SMEAR3(MAX_DISTANCE) >> 16)) >> 1)

/* The object list (rb_fuzzify_cells: todo) holds snapshot indices in 8
 * bits: RB_CFG_MAX_OBJECTS <= 255 (rb_engine.h). */

/* The status of a snapshot that may hold a bad object: as if each object
 * were checked in turn, class first (RB_ERR_BAD_CLASS for a class the base
 * has not, then RB_ERR_RANGE for a distance, radius or heading out of
 * range); RB_OK when none is bad. rb_fuzzify_cells calls it only when its
 * one pass has seen a sign of trouble, so the common step pays nothing. */
RB_COLD_PATH rb_status_t first_bad_object(const rb_kb_t *kb, const rb_snapshot_t *snap)
{
    for (uint32_t i = 0; i < snap->count; i++) {
        const rb_object_t *obj = &snap->obj[i];
        if (obj->cls >= kb->n_classes) {
            return RB_ERR_BAD_CLASS;
        }
        if ((uint32_t)obj->distance > MAX_DISTANCE || (uint32_t)obj->radius > MAX_DISTANCE ||
            (uint32_t)obj->heading + MAX_HEADING > 2u * MAX_HEADING) {
            return RB_ERR_RANGE;
        }
    }
    return RB_OK;
}

/* The cells before any object: 0 (OR over no object), the sink, and the
 * constant 1 (x AND 1 == x: one-cell rules, rb_guarded_t). */
static void cells_clear(rb_engine_t *eng, uint32_t n_cells)
{
    /* the words of cell[0, n_cells + 2): a smaller base's cells past them
     * are never read (clearing to the maximum would save 2 instructions a
     * step on the board, and cost robutt-sim, whose maximum is 512, 120
     * stores a step) */
    rb_clear64(eng->cell4, (n_cells + 5u) / 4u);
    eng->cell[n_cells + 1u] = RB_Q15_ONE;
}

rb_status_t rb_fuzzify_cells(rb_engine_t *eng, const rb_snapshot_t *snap)
{
    const rb_kb_t *kb = eng->kb;
    if (snap->count > kb->max_objects) { /* <= RB_CFG_MAX_OBJECTS */
        return RB_ERR_TOO_MANY_OBJECTS;
    }
    cells_clear(eng, kb->n_cells);

    /* One pass checks every object before any is mapped (a bad object
     * anywhere makes the step fail: the caller then outputs the defaults)
     * and lists those inside their class's gate (eng->gate) by snapshot
     * index (a byte each: the stack is the board's scarcest resource). */
    uint8_t todo[RB_CFG_MAX_OBJECTS];
    size_t n_todo = 0u; /* an index as wide as a pointer: no widening per object */
    /* end[c]: class c's listed objects are all in todo[0, end[c]): its
     * loop stops there, not at the end of the list */
    uint8_t end[RB_CFG_MAX_CLASSES];
    for (uint32_t c = 0; c < RB_CFG_MAX_CLASSES; c++) {
        end[c] = 0u;
    }
    /* A class the base has not, below RB_CFG_MAX_CLASSES, has a gate that
     * lists every object (rb_fuzzify_plan): such an object is found after
     * the loop by its end[]. So the loop compares with a constant and keeps
     * the base's class count out of its registers. */
    /* The limits are gathered over the pass and tested once after it, with
     * no branch per object: distance and radius OR-ed into `wide` (all are
     * within DISTANCE_BOUND, so in range, unless the OR is above it), the
     * largest heading + MAX_HEADING in `turns`. An object out of range is
     * listed like any other (unsigned arithmetic, nothing indexed by it)
     * before the step fails; only a class beyond the arrays stops the
     * pass. Either way first_bad_object gives the status, in order. */
    const uint32_t count = snap->count;
    uint32_t wide = 0u;
    uint32_t turns = 0u;
    for (uint32_t k = 0; k < count; k++) {
        const rb_object_t *obj = &snap->obj[k];
        if (obj->cls >= RB_CFG_MAX_CLASSES) {
            return first_bad_object(kb, snap); /* RB_ERR_BAD_CLASS, or an earlier RB_ERR_RANGE */
        }
        const uint32_t d = (uint32_t)obj->distance;
        const uint32_t r = (uint32_t)obj->radius;
        wide |= d | r;
        const uint32_t t = (uint32_t)obj->heading + MAX_HEADING; /* in range: <= 2 MAX_HEADING */
        turns = t > turns ? t : turns;
        /* inside the gate: lo <= x <= hi as one unsigned compare */
        const rb_gate_t *g = &eng->gate[obj->cls];
        const uint32_t x = d - (r & (uint32_t)g->rmask);
        todo[n_todo] = (uint8_t)k;
        n_todo += (size_t)(x - (uint32_t)g->lo <= g->span);
        end[obj->cls] = (uint8_t)n_todo; /* past its last listed object, or later */
    }
    if ((wide > DISTANCE_BOUND) | (turns > 2u * MAX_HEADING)) {
        /* the exact limits (a distance beyond 65 m, by default, is still in
         * range), and the first bad object's status */
        const rb_status_t st = first_bad_object(kb, snap);
        if (st != RB_OK) {
            return st;
        }
    }
    const uint32_t n_classes = kb->n_classes; /* <= RB_CFG_MAX_CLASSES */
    for (uint32_t c = n_classes; c < RB_CFG_MAX_CLASSES; c++) {
        if (end[c] != 0u) {
            return RB_ERR_BAD_CLASS; /* an object of class c, listed */
        }
    }
    /* Then class by class, so that each class's loop keeps its tables in
     * registers. */
    const uint8_t min_max =
        (uint8_t)(kb->tnorm == (uint8_t)RB_TNORM_MIN && kb->tconorm == (uint8_t)RB_TCONORM_MAX);
    for (uint32_t c = 0; c < n_classes; c++) { /* 32 bits: an 8-bit counter is
                                                   kept on the stack at -Os */
        const rb_class_t *cls = &kb->classes[c];
        /* end[] is cleared to RB_CFG_MAX_CLASSES >= n_classes above */
        const uint32_t n = end[c]; /* NOLINT(clang-analyzer-core.uninitialized.Assign) */
        if (n == 0u) {
            continue; /* nothing listed: not even the class's set-up */
        }
        if (cls->map == (uint8_t)RB_MAP_GRID) {
            if (min_max != 0u) {
                map_class_min_max(eng, (uint8_t)c, snap, todo, n);
            } else {
                map_class_any(eng, (uint8_t)c, snap, todo, n);
            }
        } else {
            for (uint32_t i = 0; i < n; i++) {
                /* todo[0, n_todo) is written above, and n <= n_todo */
                const rb_object_t *obj = &snap->obj[todo[i]]; /* NOLINT(clang-analyzer-core.uninitialized.ArraySubscript) */
                if (obj->cls == c) {
                    map_generic(eng, cls, obj);
                }
            }
        }
    }
    return RB_OK;
}
