/*
 * rb_engine.h - the fuzzy inference engine: one control step from an
 * environment snapshot to crisp outputs (paper sections II, IV and V).
 *
 *   snapshot -> fuzzify -> object maps -> triggering -> rules -> blending
 *            -> defuzzify -> rb_output_t
 *
 * No heap, no floating point, no recursion; every loop runs over the bound
 * base's own counts (rb_kb_t), each bounded by its maximum (rb_config.h,
 * RB_CFG_MAX_*), which sizes the state. All state is in the caller-owned rb_engine_t, so the
 * engine is reentrant. Time is not needed by inference.
 */
#ifndef RB_ENGINE_H
#define RB_ENGINE_H

#include <stdint.h>
#include "rb_config.h"
#include "rb_fixed.h"
#include "rb_kb_format.h"
#include "rb_status.h"
#include "robutt_kb.h" /* generated: RB_KB_* counts and the rb_kb tables */

#if RB_KB_GEN_FORMAT != RB_KB_FORMAT_VERSION
#error "robutt_kb.h was generated for another table format: rebuild it with this robutt-gen"
#endif

/* The compiled-in base must fit the maxima (its image binds at boot), and
 * the maxima what the engine's types hold. */
#if RB_CFG_MAX_CLASSES < RB_KB_N_CLASSES || RB_CFG_MAX_INVARS < RB_KB_N_INVARS || RB_CFG_MAX_SETS < RB_KB_N_MFS || \
    RB_CFG_MAX_CELLS < RB_KB_N_CELLS || RB_CFG_MAX_RULES < RB_KB_N_RULES || RB_CFG_MAX_BEHAVIOURS < RB_KB_N_BEHAVIOURS || \
    RB_CFG_MAX_OUTPUTS < RB_KB_N_OUTPUTS || RB_CFG_MAX_OUTSETS < RB_KB_N_OUTSETS || \
    RB_CFG_MAX_OBJECTS < RB_KB_MAX_OBJECTS || RB_CFG_MAX_REGION_SETS < RB_KB_MAX_REGION_SETS || \
    RB_CFG_MAX_STACK < RB_KB_MAX_STACK
#error "an RB_CFG_MAX_* maximum is below the compiled-in knowledge base's count"
#endif
#if RB_CFG_MAX_CLASSES > 32 || RB_CFG_MAX_SETS > RB_KB_MAX_MFS || RB_CFG_MAX_OBJECTS > 255 || RB_CFG_MAX_CELLS > 65533 || \
    RB_CFG_MAX_BEHAVIOURS > 255 || RB_CFG_MAX_OUTSETS > 255 || RB_CFG_MAX_RULES > 65535
#error "an RB_CFG_MAX_* maximum is above what the engine's types hold (rb_config.h)"
#endif

/* One object seen by perception, robot-centred. Q4 fixed point. */
typedef struct {
    uint8_t cls;        /* object class index (RB_KB_CLASS_*) */
    uint8_t reserved[3];
    int32_t distance;   /* centre distance [mm * 16], >= 0 */
    int32_t heading;    /* [deg * 16], clockwise from the robot's front */
    int32_t radius;     /* [mm * 16], >= 0 */
} rb_object_t;

typedef struct {
    uint16_t count;     /* objects used in obj[]; <= the bound base's max_objects */
    uint16_t reserved;
    uint32_t seq;       /* producer's sequence number, for logs */
    rb_object_t obj[RB_CFG_MAX_OBJECTS];
} rb_snapshot_t;

/* Per-output status in rb_output_t.out_status. */
#define RB_OUT_FIRED 0u    /* computed from fired rules */
#define RB_OUT_DEFAULT 1u  /* no rule fired: KB default taken */

/* The step's outputs: the first n_outvars, n_behaviours, n_rules entries of
 * the bound base are written (the rest are left as they were). */
typedef struct {
    int32_t value[RB_CFG_MAX_OUTPUTS];          /* crisp outputs, Q4, index RB_KB_OUT_* */
    uint8_t out_status[RB_CFG_MAX_OUTPUTS];     /* RB_OUT_FIRED / RB_OUT_DEFAULT */
    rb_q15_t activation[RB_CFG_MAX_BEHAVIOURS]; /* trigger degree of each behaviour */
    uint8_t active[RB_CFG_MAX_BEHAVIOURS];      /* 1: above threshold, rules ran */
    uint16_t rules_evaluated;
#if RB_CFG_TRACE
    rb_q15_t rule_strength[RB_CFG_MAX_RULES];   /* 0 for rules not evaluated */
    rb_q15_t rule_alpha[RB_CFG_MAX_RULES];      /* the strength after the behaviour's
                                                desirability (paper V.B): what the
                                                rule put into its output sets */
#endif
} rb_output_t;

/* Per object class, set at init from its tables: whether the object maps
 * need an object at all. x = distance - (radius & rmask) (the clearance
 * or the distance, before clamping), and the object is mapped when
 * lo <= x <= hi: the class's gate (rb_class_t) moved before the clamp,
 * the whole range when the class has none. */
typedef struct {
    int32_t lo, hi;
    uint32_t span;  /* hi - lo, 0 when the gate is empty (lo is INT32_MAX
                       then, which no x reaches): lo <= x <= hi exactly when
                       (uint32_t)x - lo <= span, one compare */
    int32_t rmask;  /* -1: clearance, 0: distance */
} rb_gate_t;


/* One variable of a grid class as the object maps read it (rb_fuzzify.c),
 * set at init from the tables: 32-bit fields and pointers, which the maps'
 * stores into the cells cannot alias, so a class's loop keeps them in
 * registers. */
typedef struct {
    const rb_invar_t *var;
    const rb_map_step_t *steps; /* the class's table steps of the variable (n_steps) */
    uint32_t step_lo;
    uint32_t n_steps;
    uint32_t shift;             /* the variable's table step */
    uint32_t scale;             /* grid offset of one set: the stride on var_a, 1 on var_b */
    uint32_t first_rset;        /* fast: the class's region sets of the variable */
    uint64_t uses;              /* not fast: the class's sets, to mask the regions with */
} rb_map_axis_t;

/* A grid class as the object maps read it (set at init). */
typedef struct {
    rb_map_axis_t a, b;
    const uint16_t *grid;       /* the class's grid */
    uint32_t shape;             /* rb_fuzzify.c: SHAPE_* */
} rb_map_class_t;

typedef struct {
    const rb_kb_t *kb;
    uint8_t active[RB_CFG_MAX_BEHAVIOURS];      /* hysteresis state */
    rb_q15_t deg[RB_CFG_MAX_SETS];              /* scratch: one object's degrees */
    union {                                     /* object-map cells, the grid's sink, a 1:
                                                   cell[n_cells] and cell[n_cells + 1] */
        rb_q15_t cell[RB_CFG_MAX_CELLS + 2];
        uint64_t cell4[(RB_CFG_MAX_CELLS + 5) / 4]; /* the same, four at a time: cleared and
                                                       scanned with one access per four */
    };
    uint32_t live_rules[RB_CFG_MAX_RULE_WORDS]; /* bit r: rule r's guard is above 0 (or it has none) */
    uint8_t direct;                             /* every behaviour aggregates by the KB's own
                                                   order-free T-conorm (set at init): 1, 2 if
                                                   with min in every behaviour, max and the
                                                   scale form (DIRECT_MIN_MAX_SCALE) */
    union {                                     /* aggregated output-set activation */
        rb_q15_t alpha[RB_CFG_MAX_OUTSETS];
        uint64_t alpha4[(RB_CFG_MAX_OUTSETS + 3) / 4]; /* the same, four at a time, to clear */
    };
    rb_q15_t beh_alpha[RB_CFG_MAX_OUTSETS];     /* scratch: one behaviour's aggregation */
    uint8_t div_bits[RB_CFG_MAX_OUTPUTS];       /* defuzzifier quotient precision */
    uint8_t own_window[RB_CFG_MAX_OUTSETS];     /* circular output set alone: its own unwrap window
                                                   (rb_defuzz.c, set at init) */
    rb_gate_t gate[RB_CFG_MAX_CLASSES];         /* set at init */
    rb_map_class_t map[RB_CFG_MAX_CLASSES];     /* grid classes, set at init */
} rb_engine_t;

/* Bind the engine to a table set and clear its state. RB_ERR_KB if the
 * tables fail rb_engine_check_kb (an RB_ERR_IMG_MAX_* if they exceed a
 * maximum). */
rb_status_t rb_engine_init(rb_engine_t *eng, const rb_kb_t *kb);

/* The table checks of rb_engine_init alone, with no engine state: every
 * index inside its table, the counts within this build's maxima, the
 * programs within the stack. RB_OK, RB_ERR_KB, RB_ERR_NULL, or the
 * RB_ERR_IMG_MAX_* of the first count above its maximum (rb_engine_check_max).
 * rb_kb_bind runs them on a knowledge image before anything steps on it. */
rb_status_t rb_engine_check_kb(const rb_kb_t *kb);

/* The first of those checks: the counts within this build's maxima
 * (rb_config.h), the masks' and region sets' sets within
 * RB_CFG_MAX_REGION_SETS. RB_OK or the RB_ERR_IMG_MAX_* of the first count
 * above its maximum. The tables must hold their counts' records. */
rb_status_t rb_engine_check_max(const rb_kb_t *kb);

/* The maximum an RB_ERR_IMG_MAX_* status names (RB_CFG_MAX_*, of this
 * build), 0 for any other status: for "N above the maximum M" messages. */
uint32_t rb_engine_maximum(rb_status_t st);

/* Forget hysteresis state (all behaviours off). */
rb_status_t rb_engine_reset(rb_engine_t *eng);

/*
 * One inference step. On RB_OK or RB_DEFAULTED, `out` holds valid outputs.
 * On any error (bad snapshot), `out` holds every output's KB default (the
 * safe stop), all behaviours are reported inactive, and the hysteresis
 * state is left untouched.
 */
rb_status_t rb_engine_step(rb_engine_t *eng, const rb_snapshot_t *snap, rb_output_t *out);

/* The crisp value of a motion role (kb->role_speed, _direction, _rotation:
 * an output index of this base, which a downloaded base may order otherwise
 * than the compiled-in one), 0 for a role the base has not (RB_NO_ROLE). */
static inline int32_t rb_output_role(const rb_kb_t *kb, const rb_output_t *out, uint8_t role)
{
    return role < kb->n_outvars ? out->value[role] : 0;
}

#endif /* RB_ENGINE_H */
