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

#define RB_KB_FORMAT_VERSION 1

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
 * variable's sets cut its domain into regions where the set of non-zero
 * sets does not change: region 2i is strictly between knot i-1 and knot i,
 * region 2i+1 is knot i itself. masks[first_mask + region] has bit m set
 * for every membership function m (a global rb_kb_t.mfs index) above 0
 * there, so the runtime looks up only the sets that can matter (usually two
 * per variable). Hence the limit of 64 input sets per knowledge base.
 */
#define RB_KB_MAX_MFS 64
typedef struct {
    uint8_t source;   /* rb_source_t */
    uint8_t circular; /* 1: values are taken modulo the domain (heading) */
    uint8_t shift;    /* table step is (1 << shift) raw units */
    uint8_t n_knots;
    int32_t min;      /* domain, Q4 */
    int32_t max;
    uint16_t first_knot; /* into rb_kb_t.knots */
    uint16_t first_mask; /* into rb_kb_t.masks: 2 * n_knots + 1 entries */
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

/* Per object class: which membership functions and which cells to compute. */
typedef struct {
    uint64_t uses;         /* bit m: the class's cells read membership function m */
    uint16_t first_mf_use; /* into rb_kb_t.mf_uses: mf indices the class needs */
    uint16_t n_mf_uses;
    uint16_t first_cell;   /* cells of one class are contiguous */
    uint16_t n_cells;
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
     * program is not run. Most rules of a behaviour are 0 at any step. */
    uint16_t guard;
} rb_rule_t;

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
} rb_outset_t;

typedef enum { RB_DEFUZZ_CENTROID = 0, RB_DEFUZZ_HEIGHT = 1 } rb_defuzz_t;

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
    uint16_t n_classes, n_invars, n_mfs, n_mf_uses, n_cells;
    uint16_t n_rules, n_behaviours, n_outvars, n_outsets;
    uint16_t max_objects;
    const rb_invar_t *invars;
    const int32_t *knots;
    const uint64_t *masks;
    uint16_t n_knots, n_masks;
    const rb_mf_t *mfs;
    const rb_q15_t *mf_points;
    const uint16_t *mf_uses;
    const rb_class_t *classes;
    const rb_cell_t *cells;
    const uint16_t *code;
    uint16_t n_code;
    uint16_t n_cons;
    const rb_rule_t *rules;
    const uint16_t *cons;
    const rb_behaviour_t *behaviours;
    const rb_outvar_t *outvars;
    const rb_outset_t *outsets;
} rb_kb_t;

#endif /* RB_KB_FORMAT_H */
