/*
 * rb_kb_format.h - the layout of the knowledge tables that robutt-gen emits.
 *
 * This header is the contract between the generator (generator/robutt_gen,
 * templates kb.c.j2 / kb.h.j2) and the inference runtime (rb_engine.c). The
 * generated robutt_kb.h defines RB_KB_GEN_FORMAT; it must equal
 * RB_KB_FORMAT_VERSION below or the build stops with #error. Bump the version
 * whenever a struct here changes meaning.
 *
 * All tables are const and live in flash on the target.
 */
#ifndef RB_KB_FORMAT_H
#define RB_KB_FORMAT_H

#include <stdint.h>
#include "rb_fixed.h"

#define RB_KB_FORMAT_VERSION 4

/* ---- Operators ------------------------------------------------------- */
typedef enum { RB_TNORM_MIN = 0, RB_TNORM_PRODUCT = 1, RB_TNORM_LUKASIEWICZ = 2 } rb_tnorm_t;
typedef enum { RB_TCONORM_MAX = 0, RB_TCONORM_PROBSUM = 1, RB_TCONORM_BOUNDED = 2 } rb_tconorm_t;

/* ---- Object fields an input variable can read -------------------------- */
typedef enum {
    RB_SRC_CLEARANCE = 0, /* distance - radius, clamped at 0 (see docs/knowledge-format.md) */
    RB_SRC_DISTANCE = 1,  /* centre distance as given */
    RB_SRC_HEADING = 2,   /* heading, normalised into [0, 360) deg */
    RB_SRC_RADIUS = 3
} rb_source_t;

/*
 * One membership function of an input variable, as an interpolated lookup
 * table. Entry i is the degree at x = lo + (i << shift) (Q4 raw units);
 * between entries the runtime interpolates linearly. Below lo the degree is
 * `below`; at or above lo + ((n - 1) << shift) it is `above`. The table only
 * spans the part of the domain where the set is not constant.
 */
typedef struct {
    int32_t lo;
    uint16_t n;       /* number of entries, >= 2 */
    rb_q15_t below;
    rb_q15_t above;
    uint8_t var;      /* index into rb_kb_t.invars */
    uint8_t shift;    /* the variable's table step, copied here for speed */
    uint16_t offset;  /* first entry in rb_kb_t.mf_points */
    uint16_t reserved;
} rb_mf_t;

/*
 * Regions: the sorted, distinct breakpoints ("knots") of all of a
 * variable's sets, and the ends of each set's table, cut its domain into
 * regions where the set of non-zero sets does not change: region 2i is
 * strictly between knot i-1 and knot i, region 2i+1 is knot i itself.
 * masks[first_mask + region] has bit m set for every membership function m
 * (a global rb_kb_t.mfs index) above 0 there, so the runtime looks up only
 * the sets that can matter (usually two per variable). Hence the limit of
 * 64 input sets per knowledge base. The knots of a variable are framed by
 * INT32_MIN and INT32_MAX (knots[first_knot - 1] and knots[first_knot +
 * n_knots]) so that the region search needs no bounds tests.
 */
#define RB_KB_MAX_MFS 64

/* Input domains lie within +-RB_KB_MAX_IN_Q4 (rb_engine_check_kb). */
#define RB_KB_MAX_IN_Q4 (1 << 30)

/*
 * One set above 0 in one region, and how to read its degree there without
 * degree()'s tests: the entries are p0 = mf_points[base + g * mul] and
 * p1 = mf_points[base + g * mul + mul], interpolated at f, where
 * g = (x - min) >> shift and f = (x - min) & (step - 1). mul = 1 reads the
 * set's table (a region never straddles a table's ends); mul = 0 reads a
 * constant (below or beyond the table, or the exact degree at a knot).
 * Bit for bit what degree() gives.
 *
 * Four bytes, not eight (format 4): a base of 16 bits (robutt-gen refuses
 * tables of more than 32,767 entries in all, and one that starts more than
 * 32,768 steps into its domain), and no set index, since the slot says
 * which set it is. Region sets are the largest table of a base
 * with many wide sets (the most sets above 0 in any region, times every
 * region, per class: 14.5 KB of a navigation base's 38.9 in format 3).
 */
typedef struct {
    int16_t base;
    uint8_t mul;   /* 1: table, 0: constant */
    uint8_t slot;  /* the set's index within its variable + 1 (mf - first_mf
                      + 1): its grid row or column; n_mfs + 1, the pad slot,
                      for padding */
} rb_rset_t;

typedef struct {
    uint8_t source;   /* rb_source_t */
    uint8_t circular; /* 1: values are taken modulo the domain (heading) */
    uint8_t shift;    /* table step is (1 << shift) raw units */
    uint8_t n_knots;
    int32_t min;      /* domain, Q4 */
    int32_t max;
    uint16_t first_knot; /* into rb_kb_t.knots */
    uint16_t first_mask; /* into rb_kb_t.masks: 2 * n_knots + 1 entries */
    /* Buckets find x's region without a binary search: bucket i covers
     * [min + (i << bucket_shift), min + ((i + 1) << bucket_shift)) and
     * rb_kb_t.buckets[first_bucket + i] counts the knots below its start,
     * so the runtime steps over at most bucket_knots knots (the generator
     * makes buckets no wider than the closest two knots, so that is at
     * most one, unless that would take more than 256 buckets). */
    uint16_t first_bucket;
    uint16_t last_bucket;  /* bucket count - 1; x beyond max uses the last */
    uint8_t bucket_shift;
    uint8_t bucket_knots;
    uint8_t first_mf;      /* the variable's sets are mfs[first_mf ...] */
    uint8_t n_mfs;
} rb_invar_t;

/*
 * A map cell: the AND (KB t-norm) of up to RB_KB_MAX_CELL_TERMS membership
 * degrees of ONE object, then the OR (KB t-conorm) over every object of the
 * cell's class. A lone predicate is a cell with one term.
 */
#define RB_KB_MAX_CELL_TERMS 4
typedef struct {
    uint8_t cls;
    uint8_t n_terms;
    uint16_t mf[RB_KB_MAX_CELL_TERMS]; /* indices into rb_kb_t.mfs, by variable */
    /* Cells of a class are sorted by their first term (the "lead"); run_end
     * is the index of the first later cell with another lead. When an
     * object's lead degree is 0 every cell of the run is 0 for it (x AND 0
     * is 0 for every T-norm), so the runtime jumps to run_end. */
    uint16_t run_end;
} rb_cell_t;

/*
 * Per object class: which membership functions and which cells to compute.
 *
 * Most classes are a "grid": every cell is one set of variable A, one set
 * of variable B, or the AND of one of each (A < B). Their cells are then
 * found by table, grid[first_grid + (a + 1) * stride + (b + 1)] with
 * stride = n_b + 2 (1 when the class has no var_b), a and b the sets'
 * indices within their variables, -1 for "no term" and n for the pad slot
 * (rb_rset_t): an object only visits the cells of its sets above 0. Where
 * the base has no such cell, and in the pad slots, the grid names the
 * sink, cell n_cells: a scratch cell that nothing reads, so the runtime
 * needs no test there. Any other class
 * (three-term cells, more variables, two sets of one variable in a cell) is
 * mapped by the generic walk over its cell runs.
 */
typedef enum { RB_MAP_GENERIC = 0, RB_MAP_GRID = 1 } rb_map_t;

/*
 * One table step of one variable of a grid class, resolved by the
 * generator (rb_class_t.first_step_a / _b): inside the open step
 * step_lo + g * 2^shift < x < step_lo + (g + 1) * 2^shift no knot lies,
 * so the variable's two region sets there, and their table entries, are
 * the same for every x, and the degrees are two multiply-adds: set i's
 * degree at fraction f of the step is (k[i] + d[i] * f) >> 16 in 32-bit
 * unsigned arithmetic, bit for bit what interpolating its table gives
 * (d[i] is negative, as two's complement, on a falling edge; k[i] holds
 * the rounding that makes it round down like the table's interpolation).
 * `at` holds both sets' grid offsets, the first in bits 0-14, the second
 * in bits 16-31; bit 15 (RB_STEP_START) says that the entry also holds at
 * the step's first value (f = 0), where a knot may list other sets.
 * Outside the steps, and at a step's start without that bit, the runtime
 * finds the region sets by its region search instead.
 */
#define RB_STEP_START 0x8000u
typedef struct {
    uint32_t k[2];
    uint32_t d[2];
    uint32_t at;
} rb_map_step_t;
#define RB_CELLS_B 1u  /* cells of one var_b set alone (grid row 0) */
#define RB_CELLS_A 2u  /* cells of one var_a set alone (grid column 0) */
#define RB_CELLS_AB 4u /* cells of one of each */
#define RB_NO_VAR 0xFFu
typedef struct {
    uint64_t uses;         /* bit m: the class's cells read membership function m */
    /* grid: when every cell reads var_a, an object whose var_a value is
     * outside [gate_lo, gate_hi] (Q4) has no used set above 0 and adds
     * nothing: most obstacles are beyond every distance set. Otherwise the
     * whole int32 range. */
    int32_t gate_lo, gate_hi;
    uint16_t first_cell;   /* cells of one class are contiguous */
    uint16_t n_cells;
    uint16_t first_grid;   /* grid: into rb_kb_t.grid */
    /* fast grid: region r of var_a has exactly k_a of the class's sets,
     * rsets[first_rset_a + r * k_a ...] (likewise var_b), padded with 0s,
     * and degrees are read from them; otherwise from the region masks */
    uint16_t first_rset_a, first_rset_b;
    uint8_t k_a, k_b;
    uint8_t map;           /* rb_map_t */
    uint8_t var_a, var_b;  /* grid: its variables (var_b RB_NO_VAR: one only) */
    uint8_t fast;
    uint8_t kinds;         /* grid: RB_CELLS_* bits, the kinds of cell it has */
    uint8_t reserved;
    /* fast grid with two region sets per region of each variable: the
     * variables' table steps inside the values the class can see
     * (rb_map_step_t), steps[first_step_a ...] from step_lo_a (likewise
     * var_b); n_steps_a = n_steps_b = 0 when the generator gave it none */
    int32_t step_lo_a, step_lo_b;
    uint16_t first_step_a, n_steps_a;
    uint16_t first_step_b, n_steps_b;
} rb_class_t;

/*
 * Antecedent programs: postfix code, one uint16_t per instruction,
 * op in the top 4 bits, argument in the low 12 bits.
 *   CELL k   push cell value k
 *   AND n    pop n values, push their t-norm      (n >= 2)
 *   OR n     pop n values, push their t-conorm    (n >= 2)
 *   NOT      pop x, push 1 - x
 *   CONST b  push 0 (b = 0) or 1 (b = 1)
 * The generator proves that the stack never exceeds RB_KB_MAX_STACK.
 */
#define RB_OP_CELL 0u
#define RB_OP_AND 1u
#define RB_OP_OR 2u
#define RB_OP_NOT 3u
#define RB_OP_CONST 4u
#define RB_OP(op, arg) ((uint16_t)(((op) << 12) | ((arg) & 0x0FFFu)))
#define RB_OP_CODE(insn) ((uint16_t)((insn) >> 12))
#define RB_OP_ARG(insn) ((uint16_t)((insn) & 0x0FFFu))

typedef struct {
    uint16_t code;   /* first instruction in rb_kb_t.code */
    uint16_t len;
} rb_program_t;

#define RB_NO_ROLE 0xFFu

/* No guard cell: the rule's program always runs. */
#define RB_NO_GUARD 0xFFFFu

typedef struct {
    rb_program_t ante;
    uint16_t first_cons; /* into rb_kb_t.cons: output-set indices */
    uint16_t n_cons;
    /* A cell that bounds the rule from above (a direct operand of its top
     * AND, or the rule's only cell): when it is 0 the rule is 0 and its
     * program is not run. Most rules of a behaviour are 0 at any step, so
     * the runtime only visits the rules of the cells above 0
     * (rb_kb_t.guard_first / guarded) and the unguarded ones. */
    uint16_t guard;
    /* k > 0: the program is CELL c1 ... CELL ck (then AND k), the plain AND
     * of k cells, which the runtime folds without the interpreter. */
    uint8_t flat;
    uint8_t beh;     /* the behaviour the rule belongs to */
} rb_rule_t;

/*
 * A rule as its guard cell lists it. A flat rule of one or two cells whose
 * first cell is the guard is all here: its strength is the T-norm of the
 * guard and `other` (the cell that is always 1, n_cells + 1, for a rule of
 * one cell). Any other rule has other = RB_GUARDED_PROGRAM and its program
 * runs.
 */
#define RB_GUARDED_PROGRAM 0xFFFFu
typedef struct {
    uint16_t rule;
    uint16_t other;
    uint16_t first_cons; /* the rule's consequents, as in rb_rule_t */
    uint8_t n_cons;
    uint8_t beh;         /* the rule's behaviour */
} rb_guarded_t;

/* Blending forms of paper section V.B (docs/knowledge-format.md). */
typedef enum {
    RB_DES_SCALE = 0, /* rule strength * desirability (first form) */
    RB_DES_CLIP = 1   /* min(rule strength, desirability) (second form) */
} rb_desirability_t;

typedef enum { RB_ARB_COOPERATIVE = 0, RB_ARB_COMPETITIVE = 1 } rb_arbitration_t;

typedef struct {
    rb_program_t trigger; /* context antecedent */
    rb_q15_t threshold;   /* behaviour runs when trigger >= threshold */
    rb_q15_t hysteresis;  /* once on, it stays on while trigger >= threshold - hysteresis */
    rb_q15_t weight;      /* desirability weight d */
    uint8_t tnorm;        /* rb_tnorm_t for this behaviour's rules */
    uint8_t tconorm;      /* rb_tconorm_t for this behaviour's rules and aggregation */
    uint16_t first_rule;
    uint16_t n_rules;
} rb_behaviour_t;

/*
 * Output set: a trapezoid (a <= b <= c <= d, Q4) or a singleton (a = b = c = d).
 * On a circular output the trapezoid may reach outside [min, max); the
 * runtime unwraps it. `centre` is the set's own centroid (height method).
 * c3 = (f^2 - r^2) / 6 with r = b - a, f = d - c, precomputed so that the
 * runtime needs no 64-bit division. On a circular output, cos/sin (Q15) of
 * the centre let the runtime find the mean direction without trigonometry.
 */
typedef struct {
    int32_t a, b, c, d;
    int32_t centre;
    int16_t cos_q15, sin_q15;
    int64_t c3;
    /* precomputed for the centroid: L = d - a, rf = r + f, f = d - c, and
     * sym = 1 when r == f and c3 == 0 (the moment is then L * area / 2) */
    int32_t len, rf, f;
    uint8_t sym;
    uint8_t reserved[3];
} rb_outset_t;

typedef enum { RB_DEFUZZ_CENTROID = 0, RB_DEFUZZ_HEIGHT = 1 } rb_defuzz_t;

/* Output domains lie within +-RB_KB_MAX_OUT_Q4 (Q4: +-65536 units), and
 * every set within a span of its domain, so that the defuzzifier's 64-bit
 * moments never overflow (rb_engine_check_kb refuses other tables; the
 * generator refuses such a base, docs/knowledge-format.md). */
#define RB_KB_MAX_OUT_Q4 (65536 * 16)

typedef struct {
    int32_t min, max;     /* domain, Q4 */
    int32_t default_value;/* taken when no rule names this output */
    uint16_t first_set;   /* into rb_kb_t.outsets */
    uint8_t n_sets;
    uint8_t circular;
    uint8_t defuzz;       /* rb_defuzz_t */
    uint8_t reserved[3];
} rb_outvar_t;

typedef struct {
    uint32_t format;          /* RB_KB_FORMAT_VERSION, checked again at init */
    uint32_t fingerprint;     /* low 32 bits of the canonical KB hash */
    uint8_t tnorm;            /* KB-level t-norm: map cells, blending */
    uint8_t tconorm;          /* KB-level t-conorm: map cells, blending */
    uint8_t desirability;     /* rb_desirability_t */
    uint8_t arbitration;      /* rb_arbitration_t */
    rb_q15_t min_activation;  /* an output whose strongest set is below this
                                 counts as "no rule fired": the engine is unsure */
    /* Output indices of the motion roles, RB_NO_ROLE if the KB has none. A
     * defaulted direction forces the speed to its default too: a robot
     * must never move in a direction nobody chose. */
    uint8_t role_speed, role_direction, role_rotation;
    uint16_t n_classes, n_invars, n_mfs, n_cells;
    uint16_t n_rules, n_behaviours, n_outvars, n_outsets;
    uint16_t max_objects;
    const rb_invar_t *invars;
    const int32_t *knots;
    const uint64_t *masks;
    const uint8_t *buckets;
    const rb_rset_t *rsets;
    uint16_t n_knots, n_masks, n_buckets, n_grid, n_rsets;
    const rb_mf_t *mfs;
    const rb_q15_t *mf_points;
    const rb_class_t *classes;
    const rb_cell_t *cells;
    const uint16_t *grid;
    const uint16_t *code;
    uint16_t n_code;
    uint16_t n_cons;
    const rb_rule_t *rules;
    const uint16_t *guard_first; /* n_cells + 1 offsets into guarded */
    const rb_guarded_t *guarded; /* grouped by guard cell, rules ascending */
    const uint32_t *unguarded;   /* bit r: rule r has no guard (always run) */
    uint16_t n_guarded;
    const uint16_t *cons;
    const rb_behaviour_t *behaviours;
    const rb_outvar_t *outvars;
    const rb_outset_t *outsets;
    const rb_map_step_t *steps;  /* the grid classes' table steps (rb_class_t) */
    uint16_t n_steps;
    uint16_t n_mf_points;        /* entries of mf_points */
} rb_kb_t;

#endif /* RB_KB_FORMAT_H */
