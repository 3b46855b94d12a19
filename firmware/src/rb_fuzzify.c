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
 * eng->plan, and with RB_CFG_MAP_STEPS the variables' table steps resolved
 * at init, so that most objects need no region search: axis_pair_at).
 * Other classes walk their cell runs, skipping a run whose lead degree is
 * 0 whole (x AND 0 is 0 for every T-norm).
 */
#include <stddef.h>

#include "rb_engine_internal.h"
#include "rb_q15.h"

#define HEADING_TURN ((int32_t)360 * RB_FIXED_ONE)
/* whole turns that make any validated heading positive */
#define HEADING_UP (((int32_t)RB_CFG_MAX_HEADING_DEG + 359) / 360 * HEADING_TURN)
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
#if RB_CFG_SPEED_COPIES
        /* validated to +-RB_CFG_MAX_HEADING_DEG: made positive by whole
         * turns, then reduced by a constant divisor, which compilers turn
         * into multiplies. Headings come in any quadrant, so the selects
         * below are compiled to branches that miss for one object in
         * four on the host. */
        if (x >= -HEADING_UP && x <= INT32_MAX - HEADING_UP) {
            return (int32_t)((uint32_t)(x + HEADING_UP) % (uint32_t)HEADING_TURN);
        }
#endif
        /* a turn or two added or taken, as selects, then a division only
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

/* The values source_value can give for var, [*mn, *mx] (*mn > *mx: the
 * clamp gives one value, max). */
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

/* The objects the maps need (rb_fuzzify_cells lists them): pointers with
 * the speed copies (a load fewer per object in the maps' loops), snapshot
 * indices without (half the stack, on the target). */
#if RB_CFG_SPEED_COPIES
typedef const rb_object_t *todo_t;
#define TODO_ENTRY(obj, k) (obj)
#define TODO_OBJ(snap, t) (t)
#else
typedef uint16_t todo_t;
#define TODO_ENTRY(obj, k) ((uint16_t)(k))
#define TODO_OBJ(snap, t) (&(snap)->obj[t])
#endif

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
    ax->steps = NULL;
    ax->step_at = NULL;
    ax->step_lo = var->min;
    ax->n_steps = 0u;
    ax->step_mask = (1u << var->shift) - 1u;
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
    const uint32_t f = off & ax->step_mask;
    d[0] = rset_degree(points, &e[0], g, f, ax->shift);
    d[1] = rset_degree(points, &e[1], g, f, ax->shift);
    return e;
}

/* In rb_grid_axis_t.step_at: the step's entry holds at its first value
 * too (f = 0), where a knot may list other sets (grid offsets are below
 * 2^15). */
#define STEP_START 0x8000u
#define STEP_AT(at) ((at) & 0x7FFFu)

/* The two degrees a table step's lanes hold for t = k + d * f
 * (rb_map_step_t): each lane's top 16 bits. */
RB_HOT_INLINE void step_degrees(uint64_t t, rb_q15_t *d)
{
    d[0] = (rb_q15_t)((uint32_t)t >> 16);
    d[1] = (rb_q15_t)(t >> 48);
}

/* axis_pair, with its grid offsets packed (rb_grid_axis_t.step_at) and
 * scale the axis's (stride for var_a, 1 for var_b): from the axis's table
 * steps when x is inside one (most objects: two loads and one multiply for
 * both degrees), else as axis_pair finds them (x on a step's end, where a
 * knot may change the sets, or outside the steps). */
RB_HOT_INLINE uint32_t axis_pair_at(const rb_engine_t *eng, const rb_grid_axis_t *ax, int32_t x, uint32_t steps,
                                    uint32_t scale, rb_q15_t *d)
{
    const uint32_t off = (uint32_t)x - (uint32_t)ax->step_lo;
    const uint32_t g = off >> ax->shift;
    const uint32_t f = off & ax->step_mask;
    if (g < ax->n_steps) {
        const uint32_t at = ax->step_at[g];
        if ((f | (at & STEP_START)) != 0u) {
            const rb_map_step_t *st = &ax->steps[g];
            step_degrees(st->k + st->d * f, d);
            return at;
        }
    }
    const rb_rset_t *e = axis_pair(eng->kb->mf_points, ax, x, steps, d);
    return (uint32_t)e[0].slot * scale | ((uint32_t)e[1].slot * scale) << 16;
}

#if RB_CFG_MAP_STEPS > 0
/* The values of an axis's variable that the maps may read for a listed
 * object, [*lo, *hi]: what source_value gives, var_a's inside the class's
 * gate, and within the domain. Returns 0 when there are none. */
static uint32_t axis_range(const rb_class_t *cls, const rb_invar_t *var, uint32_t is_a, int32_t *lo, int32_t *hi)
{
    int32_t mn;
    int32_t mx;
    source_range(var, &mn, &mx);
    if (is_a != 0u && (var->source == (uint8_t)RB_SRC_CLEARANCE || var->source == (uint8_t)RB_SRC_DISTANCE)) {
        mn = cls->gate_lo > mn ? cls->gate_lo : mn;
        mx = cls->gate_hi < mx ? cls->gate_hi : mx;
    }
    /* a heading is not clamped; and a step is only built where its open
     * inside starts below max: that is where the tables are read from */
    mn = mn > var->min ? mn : var->min;
    mx = mx < var->max - 1 ? mx : var->max - 1;
    *lo = mn;
    *hi = mx;
    return mn <= mx ? 1u : 0u;
}

/* How many table steps cover [lo, hi], the first at *step_lo; 0 if the
 * axis cannot have them: a step of one raw unit has no inside, one above
 * 2^16 would overflow a lane (rb_map_step_t), and a knot inside a step
 * would change the region sets within it. */
static uint32_t axis_steps_needed(const rb_grid_axis_t *ax, const rb_invar_t *var, int32_t lo, int32_t hi,
                                  int32_t *step_lo)
{
    const uint32_t s = ax->shift;
    if (s < 1u || s > 16u) {
        return 0u;
    }
    const uint32_t mask = (1u << s) - 1u;
    const uint32_t first = ((uint32_t)lo - (uint32_t)ax->min) & ~mask;
    const uint32_t n = (((uint32_t)hi - (uint32_t)ax->min - first) >> s) + 1u;
    for (uint16_t i = 0; i < var->n_knots; i++) {
        const uint32_t k = (uint32_t)ax->knots[i] - (uint32_t)ax->min; /* one below min wraps: never inside */
        if (k > first && k - first < (n << s) && (k & mask) != 0u) {
            return 0u;
        }
    }
    *step_lo = (int32_t)((uint32_t)ax->min + first);
    return n;
}

/* Whether both region sets at e read inside the tables at table step g. */
static uint32_t rsets_in_tables(const rb_rset_t *e, uint32_t g)
{
    for (uint32_t i = 0; i < 2u; i++) {
        const int64_t at = (int64_t)e[i].base + (int64_t)g * e[i].mul;
        if (at < 0 || at + e[i].mul >= RB_KB_N_MF_POINTS) {
            return 0u;
        }
    }
    return 1u;
}

/* Resolve n table steps of an axis from step_lo into st[] and at[]
 * (rb_map_step_t), scale as for axis_pair_at. In each open step the region
 * is one (no knot inside), so its two sets and table entries are those of
 * the step's first value inside. Returns 0 if a read would leave the
 * tables. */
static uint32_t axis_steps_fill(rb_grid_axis_t *ax, const rb_q15_t *points, rb_map_step_t *st, uint32_t *at,
                                int32_t step_lo, uint32_t n, uint32_t scale)
{
    const uint32_t s = ax->shift;
    for (uint32_t g = 0; g < n; g++) {
        const int32_t x = (int32_t)((uint32_t)step_lo + (g << s) + 1u);
        const rb_rset_t *e = axis_sets(ax, x, 2u, ax->bucket_knots);
        const rb_rset_t *et = axis_sets(ax, x - 1, 2u, ax->bucket_knots); /* at the step's first value */
        const uint32_t tg = ((uint32_t)x - (uint32_t)ax->min) >> s; /* that value's too */
        /* what the maps would read for both: rb_engine_init has checked
         * that it lies in the tables, and this checks it again, since it
         * is read here for every step in range, not only for the objects
         * that come */
        if (rsets_in_tables(e, tg) == 0u || rsets_in_tables(et, tg) == 0u) {
            return 0u;
        }
        uint64_t lane[2][2]; /* k, d of each set */
        for (uint32_t i = 0; i < 2u; i++) {
            const rb_q15_t *p = &points[e[i].base + (int32_t)(tg * e[i].mul)];
            const uint32_t p0 = p[0];
            const uint32_t p1 = p[e[i].mul];
            if (p1 >= p0) { /* p0 + floor((p1 - p0) f / 2^s) */
                lane[i][0] = (uint64_t)p0 << s;
                lane[i][1] = (uint64_t)(p1 - p0);
            } else { /* p0 - floor(m f / 2^s) == p1 + ceil(m (2^s - f) / 2^s), m = p0 - p1 */
                lane[i][0] = ((uint64_t)p0 << s) + ((1u << s) - 1u);
                lane[i][1] = 0u - (uint64_t)(p0 - p1);
            }
        }
        /* lane 1's d is shifted as an integer: k + d * f is linear, so each
         * lane comes out exact as long as its own value stays in
         * [0, 2^32), which p <= 2^15 and s <= 16 make sure. Both are scaled
         * by 2^(16 - s), so that the degrees are each lane's top 16 bits
         * whatever the step: floor(v 2^(16 - s) / 2^16) = floor(v / 2^s). */
        st[g].k = (lane[0][0] + (lane[1][0] << 32)) << (16u - s);
        st[g].d = (lane[0][1] + (lane[1][1] << 32)) << (16u - s);
        at[g] = (uint32_t)e[0].slot * scale | ((uint32_t)e[1].slot * scale) << 16;
        /* At the step's first value (f = 0) the entry gives its sets'
         * table values there. Where that value is a knot, its region may
         * list other sets. It is still exact when both give the same sets
         * above 0 with the same degrees: a set at 0 adds nothing to any
         * cell (x AND 0 is 0, y OR 0 is y, for every operator), and an
         * object ORs into each cell once, so the order does not matter. */
        const rb_q15_t dt[2] = {rset_degree(points, &et[0], tg, 0u, s), rset_degree(points, &et[1], tg, 0u, s)};
        rb_q15_t de[2];
        step_degrees(st[g].k, de);
        uint32_t same = 1u;
        for (uint32_t i = 0; i < 2u; i++) { /* each set above 0 on one side is on the other, alike */
            const uint32_t in_e =
                (de[0] == dt[i] && e[0].slot == et[i].slot) || (de[1] == dt[i] && e[1].slot == et[i].slot);
            const uint32_t in_t =
                (dt[0] == de[i] && et[0].slot == e[i].slot) || (dt[1] == de[i] && et[1].slot == e[i].slot);
            same &= (dt[i] == 0u || in_e != 0u) && (de[i] == 0u || in_t != 0u) ? 1u : 0u;
        }
        at[g] |= same != 0u ? STEP_START : 0u;
    }
    return 1u;
}

/* Give a 2x2 class's two axes their table steps, if both fit in the
 * RB_CFG_MAP_STEPS - *used left; returns the steps taken. */
static uint32_t plan_steps(rb_engine_t *eng, rb_grid_plan_t *p, const rb_class_t *cls, uint32_t used)
{
    const rb_kb_t *kb = eng->kb;
    const rb_invar_t *va = &kb->invars[cls->var_a];
    const rb_invar_t *vb = &kb->invars[cls->var_b];
    int32_t lo_a, hi_a, lo_b, hi_b, at_a = 0, at_b = 0;
    if (axis_range(cls, va, 1u, &lo_a, &hi_a) == 0u || axis_range(cls, vb, 0u, &lo_b, &hi_b) == 0u) {
        return 0u;
    }
    const uint32_t na = axis_steps_needed(&p->a, va, lo_a, hi_a, &at_a);
    const uint32_t nb = axis_steps_needed(&p->b, vb, lo_b, hi_b, &at_b);
    if (na == 0u || nb == 0u || na > (uint32_t)RB_CFG_MAP_STEPS - used ||
        nb > (uint32_t)RB_CFG_MAP_STEPS - used - na) {
        return 0u;
    }
    if (axis_steps_fill(&p->a, kb->mf_points, &eng->step[used], &eng->step_at[used], at_a, na, p->stride) == 0u ||
        axis_steps_fill(&p->b, kb->mf_points, &eng->step[used + na], &eng->step_at[used + na], at_b, nb, 1u) == 0u) {
        return 0u; /* what was written there is free again */
    }
    p->a.steps = &eng->step[used];
    p->a.step_at = &eng->step_at[used];
    p->a.step_lo = at_a;
    p->a.n_steps = na;
    p->b.steps = &eng->step[used + na];
    p->b.step_at = &eng->step_at[used + na];
    p->b.step_lo = at_b;
    p->b.n_steps = nb;
    return na + nb;
}
#endif /* RB_CFG_MAP_STEPS > 0 */

/* The shape of a 2x2 class that map_class gives a copy of its own: the
 * paper's (clearance and heading, one knot per bucket at most), with the
 * kinds of cell of its target (all three) and of its obstacles (the
 * distance sets alone and with a heading) as constants too. */
typedef struct {
    uint8_t src_a, src_b;     /* the variables' sources */
    uint32_t steps_a, steps_b; /* their bucket_knots */
    uint32_t kinds;           /* RB_CELLS_* */
} grid_shape_t;
static const grid_shape_t PAPER_SHAPE = {(uint8_t)RB_SRC_CLEARANCE, (uint8_t)RB_SRC_HEADING, 1u, 1u, 0u};
#define KINDS_ALL (RB_CELLS_A | RB_CELLS_B | RB_CELLS_AB)
#define KINDS_A_AB (RB_CELLS_A | RB_CELLS_AB)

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
    const uint32_t kinds = sh.kinds;
    rb_q15_t db[2];
    rb_q15_t da[2];
    const uint32_t atb = axis_pair_at(eng, b, source_value(sh.src_b, b->min, b->max, obj), sh.steps_b, 1u, db);
    const uint32_t ata = axis_pair_at(eng, a, source_value(sh.src_a, a->min, a->max, obj), sh.steps_a, stride, da);
    const rb_q15_t db0 = db[0];
    const rb_q15_t db1 = db[1];
    const rb_q15_t da0 = da[0];
    const rb_q15_t da1 = da[1];
    const uint32_t sb0 = STEP_AT(atb);
    const uint32_t sb1 = atb >> 16;
    const uint16_t *row0 = &grid[STEP_AT(ata)];
    const uint16_t *row1 = &grid[ata >> 16];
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
RB_HOT_INLINE void map_list_2x2(rb_engine_t *eng, uint8_t c, const rb_snapshot_t *snap, const todo_t *todo,
                                uint16_t n_todo, const rb_grid_plan_t *plan, grid_shape_t sh, uint8_t tnorm,
                                uint8_t tconorm)
{
    (void)snap;
    for (uint16_t i = 0; i < n_todo; i++) {
        const rb_object_t *obj = TODO_OBJ(snap, todo[i]);
        if (obj->cls == c) {
            map_grid_2x2(eng, plan, sh, obj, tnorm, tconorm);
        }
    }
}

#endif /* RB_CFG_SPEED_COPIES */

/* Every object of grid class c inside its gate (todo: the snapshot's
 * objects inside their gates, in snapshot order, so that a cell's OR sees
 * its objects in that order: probsum rounds by it). */
RB_HOT_INLINE void map_class(rb_engine_t *eng, uint8_t c, const rb_snapshot_t *snap, const todo_t *todo,
                             uint16_t n_todo, uint8_t tnorm, uint8_t tconorm)
{
#if RB_CFG_SPEED_COPIES
    const rb_grid_plan_t *plan = &eng->plan[c];
    if (plan->shape == RB_PLAN_PAPER) {
        grid_shape_t sh = PAPER_SHAPE;
        if (plan->kinds == KINDS_A_AB) {
            sh.kinds = KINDS_A_AB;
            map_list_2x2(eng, c, snap, todo, n_todo, plan, sh, tnorm, tconorm);
        } else if (plan->kinds == KINDS_ALL) {
            sh.kinds = KINDS_ALL;
            map_list_2x2(eng, c, snap, todo, n_todo, plan, sh, tnorm, tconorm);
        } else {
            sh.kinds = plan->kinds;
            map_list_2x2(eng, c, snap, todo, n_todo, plan, sh, tnorm, tconorm);
        }
        return;
    }
    if (plan->shape == RB_PLAN_2X2) {
        const grid_shape_t any = {(uint8_t)plan->a.source, (uint8_t)plan->b.source, plan->a.bucket_knots,
                                  plan->b.bucket_knots, plan->kinds};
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
        const rb_object_t *obj = TODO_OBJ(snap, todo[i]);
        if (obj->cls == c) {
            map_grid(eng, cls, va, vb, has_b, obj, source_of(va, obj), tnorm, tconorm);
        }
    }
}

/* min and max, most bases' operators, get a copy of their own in which
 * the operators are constants; any other pair shares one. */
RB_COLD_PATH void map_class_min_max(rb_engine_t *eng, uint8_t c, const rb_snapshot_t *snap, const todo_t *todo,
                                    uint16_t n_todo)
{
    map_class(eng, c, snap, todo, n_todo, (uint8_t)RB_TNORM_MIN, (uint8_t)RB_TCONORM_MAX);
}

RB_COLD_PATH void map_class_any(rb_engine_t *eng, uint8_t c, const rb_snapshot_t *snap, const todo_t *todo,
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
    uint32_t used = 0u; /* of eng->step */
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
#if RB_CFG_MAP_STEPS > 0
        used += plan_steps(eng, p, cls, used);
#endif
    }
    (void)used;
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
    for (uint16_t c = 0; c < RB_KB_N_CLASSES; c++) {
        rb_gate_t *g = &eng->gate[c];
        g->span = g->lo <= g->hi ? (uint32_t)g->hi - (uint32_t)g->lo : 0u;
    }
}

#if RB_CFG_SPEED_COPIES
/* The cells before any object: 0 (OR over no object), the sink, and the
 * constant 1 (x AND 1 == x: one-cell rules, rb_guarded_t). Copied from
 * a constant, the compiler writes it as wide stores of known values,
 * where a loop of zeros becomes a string instruction with a slow start
 * (x86-64); the plain runtime saves the constant's flash. */
static const rb_q15_t CELLS_EMPTY[RB_KB_N_CELLS + 2u] = {[RB_KB_N_CELLS + 1u] = RB_Q15_ONE};
#endif

/* The snapshot's limits (rb_engine.h): unsigned compares catch negatives. */
#define MAX_DISTANCE ((uint32_t)RB_CFG_MAX_DISTANCE_MM * RB_FIXED_ONE)
#define MAX_HEADING ((uint32_t)RB_CFG_MAX_HEADING_DEG * RB_FIXED_ONE)
/* The largest 2^k - 1 <= MAX_DISTANCE (MAX_DISTANCE's bits smeared right,
 * then halved): a | b <= it exactly when both a and b are. */
#define SMEAR1(x) ((x) | ((x) >> 1) | ((x) >> 2) | ((x) >> 3))
#define SMEAR2(x) (SMEAR1(x) | (SMEAR1(x) >> 4))
#define SMEAR3(x) (SMEAR2(x) | (SMEAR2(x) >> 8))
#define DISTANCE_BOUND ((SMEAR3(MAX_DISTANCE) | (SMEAR3(MAX_DISTANCE) >> 16)) >> 1)

rb_status_t rb_fuzzify_cells(rb_engine_t *eng, const rb_snapshot_t *snap)
{
    const rb_kb_t *kb = eng->kb;
    if (snap->count > RB_KB_MAX_OBJECTS) {
        return RB_ERR_TOO_MANY_OBJECTS;
    }
#if RB_CFG_SPEED_COPIES
    for (uint16_t c = 0; c < RB_KB_N_CELLS + 2u; c++) {
        eng->cell[c] = CELLS_EMPTY[c];
    }
#else
    for (uint16_t c = 0; c <= RB_KB_N_CELLS; c++) {
        eng->cell[c] = 0u; /* OR over no object is 0 */
    }
    eng->cell[RB_KB_N_CELLS + 1u] = RB_Q15_ONE; /* x AND 1 == x: one-cell rules (rb_guarded_t) */
#endif

    /* One pass checks every object before any is mapped (a bad object
     * anywhere makes the step fail: the caller then outputs the defaults)
     * and lists those inside their class's gate (eng->gate); most
     * obstacles are beyond every distance set and cost no more than this. */
    todo_t todo[RB_KB_MAX_OBJECTS];
    uint32_t n_todo = 0u;
    /* end[c]: class c's listed objects are all in todo[0, end[c]): its
     * loop stops there, not at the end of the list */
    uint16_t end[RB_KB_N_CLASSES];
    for (uint16_t c = 0; c < RB_KB_N_CLASSES; c++) {
        end[c] = 0u;
    }
    const uint32_t count = snap->count;
    for (uint32_t k = 0; k < count; k++) {
        const rb_object_t *obj = &snap->obj[k];
        if (obj->cls >= RB_KB_N_CLASSES) {
            return RB_ERR_BAD_CLASS;
        }
        /* One test for the three limits (the step fails whichever it is):
         * distance and radius are both within DISTANCE_BOUND, so in range,
         * unless their OR is above it; only then are the exact limits
         * needed (a distance beyond 65 m, by default). */
        const uint32_t d = (uint32_t)obj->distance;
        const uint32_t r = (uint32_t)obj->radius;
        if (((d | r) > DISTANCE_BOUND) | ((uint32_t)obj->heading + MAX_HEADING > 2u * MAX_HEADING)) {
            if (d > MAX_DISTANCE || r > MAX_DISTANCE || (uint32_t)obj->heading + MAX_HEADING > 2u * MAX_HEADING) {
                return RB_ERR_RANGE;
            }
        }
        const rb_gate_t *g = &eng->gate[obj->cls];
        const uint32_t x = (uint32_t)obj->distance - ((uint32_t)obj->radius & (uint32_t)g->rmask);
        todo[n_todo] = TODO_ENTRY(obj, k);
        n_todo += (uint32_t)(x - (uint32_t)g->lo <= g->span);
        end[obj->cls] = (uint16_t)n_todo; /* past its last listed object, or later */
    }
    /* Then class by class, so that each class's loop keeps its tables in
     * registers. */
    const uint8_t min_max = (uint8_t)(RB_CFG_SPEED_COPIES != 0 && kb->tnorm == (uint8_t)RB_TNORM_MIN &&
                                      kb->tconorm == (uint8_t)RB_TCONORM_MAX);
    for (uint8_t c = 0; c < RB_KB_N_CLASSES; c++) {
        const rb_class_t *cls = &kb->classes[c];
        if (cls->map == (uint8_t)RB_MAP_GRID) {
            if (min_max != 0u) {
                map_class_min_max(eng, c, snap, todo, end[c]);
            } else {
                map_class_any(eng, c, snap, todo, end[c]);
            }
        } else {
            for (uint32_t i = 0; i < end[c]; i++) {
                if (TODO_OBJ(snap, todo[i])->cls == c) {
                    map_generic(eng, cls, TODO_OBJ(snap, todo[i]));
                }
            }
        }
    }
    return RB_OK;
}
