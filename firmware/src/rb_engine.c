/*
 * rb_engine.c - one inference step (paper sections II, IV and V):
 * validate the snapshot, build the object maps, evaluate each behaviour's
 * triggering condition first and skip behaviours below threshold (V.A),
 * run the rules of the rest, blend them by desirability (V.B), defuzzify.
 */
#include <stddef.h>

#include "rb_engine_internal.h"
#include "rb_q15.h"

/* eng->direct: order-free aggregation (1), and with the operators of
 * run_direct_max_scale (2) */
#define DIRECT_MIN_MAX_SCALE 2u

static uint8_t bits_of(uint32_t v)
{
    uint8_t n = 0;
    for (uint8_t i = 0; i < 32u && v != 0u; i++) {
        v >>= 1;
        n++;
    }
    return n;
}

/* A variable's region tables must be what the fuzzifier assumes: knots
 * ascending inside their sentinels, and each bucket counting the knots
 * below it and holding no more than bucket_knots of them. */
static rb_status_t check_regions(const rb_kb_t *kb, const rb_invar_t *iv)
{
    const int32_t *k = &kb->knots[iv->first_knot];
    const uint32_t n = iv->n_knots;
    if (k[-1] != INT32_MIN || k[n] != INT32_MAX) {
        return RB_ERR_KB;
    }
    uint32_t below_min = 0u;
    for (uint32_t i = 0; i < n; i++) {
        if ((i > 0u && k[i] <= k[i - 1u]) || k[i] == INT32_MIN || k[i] == INT32_MAX) {
            return RB_ERR_KB;
        }
        below_min += (uint32_t)(k[i] < iv->min);
    }
    if (below_min + 1u > iv->bucket_knots) {
        return RB_ERR_KB;
    }
    uint32_t lo = 0u;
    for (uint32_t b = 0; b <= iv->last_bucket; b++) {
        int64_t start = (int64_t)iv->min + ((int64_t)b << iv->bucket_shift);
        while (lo < n && k[lo] < start) { /* bounded: lo only grows, to n */
            lo++;
        }
        if (kb->buckets[iv->first_bucket + b] != lo) {
            return RB_ERR_KB;
        }
        int64_t next = b == iv->last_bucket ? INT64_MAX : start + ((int64_t)1 << iv->bucket_shift);
        uint32_t in = 0u;
        while (lo + in < n && k[lo + in] < next) {
            in++;
        }
        if (in > iv->bucket_knots) {
            return RB_ERR_KB;
        }
    }
    return RB_OK;
}

/* A class's region sets for one variable (rb_class_t): k per region, in
 * range, of the variable's own sets (or its pad slot), reading inside
 * mf_points. */
static rb_status_t check_region_sets(const rb_kb_t *kb, const rb_invar_t *iv, uint16_t first_rset, uint8_t k)
{
    const int32_t *kn = &kb->knots[iv->first_knot];
    const uint32_t n = iv->n_knots;
    if (k == 0u || k > RB_CFG_MAX_REGION_SETS || (uint32_t)first_rset + (2u * n + 1u) * k > kb->n_rsets) {
        return RB_ERR_KB;
    }
    for (uint32_t r = 0; r < 2u * n + 1u; r++) {
        for (uint32_t i = 0; i < k; i++) {
            const rb_rset_t *rs = &kb->rsets[first_rset + r * k + i];
            /* the slot names the set (1 to n_mfs) or the pad (n_mfs + 1) */
            if (rs->slot == 0u || rs->slot > (uint32_t)iv->n_mfs + 1u || rs->mul > 1u) {
                return RB_ERR_KB;
            }
            int64_t g_lo = 0;
            int64_t g_hi = 0;
            if (rs->mul != 0u) {
                /* a table read: only in an open region with both knots in
                 * the domain, over the grid steps that region covers */
                if (r % 2u != 0u || r == 0u || r == 2u * n || kn[r / 2u - 1u] < iv->min) {
                    return RB_ERR_KB;
                }
                g_lo = ((int64_t)kn[r / 2u - 1u] + 1 - iv->min) >> iv->shift;
                g_hi = ((int64_t)kn[r / 2u] - 1 - iv->min) >> iv->shift;
            }
            if ((int64_t)rs->base + g_lo < 0 || (int64_t)rs->base + g_hi + rs->mul >= kb->n_mf_points) {
                return RB_ERR_KB;
            }
        }
    }
    return RB_OK;
}

/* One axis's table steps (rb_map_step_t), n of them from first: in the
 * step pool, on a variable whose step leaves both lanes a fraction (1 <=
 * shift <= 16), each lane in [0, 2^32) and at most 1.0 at both ends of the
 * step, and so at every fraction between (k + d * f is linear in f), and
 * both grid offsets a row or column of the class's grid: a multiple of
 * unit (the stride on var_a, 1 on var_b) below unit * slots. */
static rb_status_t check_steps(const rb_kb_t *kb, const rb_invar_t *iv, uint16_t first, uint16_t n, uint32_t unit,
                               uint32_t slots)
{
    if ((uint32_t)first + n > kb->n_steps || (n != 0u && (iv->shift < 1u || iv->shift > 16u))) {
        return RB_ERR_KB;
    }
    const int64_t top = (int64_t)(RB_Q15_ONE + 1u) << 16;
    const int64_t f_max = ((int64_t)1 << iv->shift) - 1;
    for (uint32_t g = first; g < (uint32_t)first + n; g++) {
        const rb_map_step_t *st = &kb->steps[g];
        for (uint32_t i = 0; i < 2u; i++) {
            const int64_t lo = (int64_t)st->k[i];
            const int64_t hi = lo + (int64_t)(int32_t)st->d[i] * f_max;
            if (hi < 0 || hi >= top || lo >= top) {
                return RB_ERR_KB;
            }
        }
        const uint32_t at[2] = {st->at & (RB_STEP_START - 1u), st->at >> 16};
        for (uint32_t i = 0; i < 2u; i++) {
            if (at[i] % unit != 0u || at[i] / unit >= slots) {
                return RB_ERR_KB;
            }
        }
    }
    return RB_OK;
}

/* Input sets above 0 in one region of a variable: a region mask's bits. */
static uint32_t sets_in(uint64_t m)
{
    uint32_t n = 0u;
    for (uint32_t i = 0; i < 64u && m != 0u; i++) {
        m &= m - 1u;
        n++;
    }
    return n;
}

/* The build's maxima by status, from RB_ERR_IMG_MAX_CLASSES on in
 * rb_status.h's order (that of rb_config.h): the one list both the check
 * and rb_engine_maximum read. */
static const uint16_t k_maxima[] = {
    RB_CFG_MAX_CLASSES, RB_CFG_MAX_INVARS, RB_CFG_MAX_SETS,    RB_CFG_MAX_CELLS,
    RB_CFG_MAX_RULES,   RB_CFG_MAX_BEHAVIOURS, RB_CFG_MAX_OUTPUTS, RB_CFG_MAX_OUTSETS,
    RB_CFG_MAX_OBJECTS, RB_CFG_MAX_REGION_SETS, RB_CFG_MAX_STACK,
};

uint32_t rb_engine_maximum(rb_status_t st)
{
    const uint32_t i = (uint32_t)st - (uint32_t)RB_ERR_IMG_MAX_CLASSES; /* below: wraps past the table */
    return i < sizeof k_maxima / sizeof k_maxima[0] ? k_maxima[i] : 0u;
}

rb_status_t rb_engine_check_max(const rb_kb_t *kb)
{
    /* the first nine maxima against the counts (the records are all in
     * their tables: the compiled-in ones, or rb_kb_bind checked the
     * image's sections) */
    const uint16_t count[] = { kb->n_classes, kb->n_invars, kb->n_mfs, kb->n_cells, kb->n_rules,
                               kb->n_behaviours, kb->n_outvars, kb->n_outsets, kb->max_objects };
    for (uint32_t i = 0; i < sizeof count / sizeof count[0]; i++) {
        if (count[i] > k_maxima[i]) {
            return (rb_status_t)((uint32_t)RB_ERR_IMG_MAX_CLASSES + i);
        }
    }
    /* the object maps hold one region's sets (and a fast class's region
     * sets) in arrays of RB_CFG_MAX_REGION_SETS */
    for (uint32_t i = 0; i < kb->n_masks; i++) {
        if (sets_in(kb->masks[i]) > RB_CFG_MAX_REGION_SETS) {
            return RB_ERR_IMG_MAX_REGION_SETS;
        }
    }
    for (uint32_t c = 0; c < kb->n_classes; c++) {
        const rb_class_t *cls = &kb->classes[c];
        if (cls->map == (uint8_t)RB_MAP_GRID && cls->fast != 0u &&
            (cls->k_a > RB_CFG_MAX_REGION_SETS || cls->k_b > RB_CFG_MAX_REGION_SETS)) {
            return RB_ERR_IMG_MAX_REGION_SETS;
        }
    }
    return RB_OK;
}

rb_status_t rb_engine_check_kb(const rb_kb_t *kb)
{
    if (kb == NULL) {
        return RB_ERR_NULL;
    }
    /* The counts within this build's maxima (which size the state), the
     * roles outputs of the base. */
    rb_status_t st = rb_engine_check_max(kb);
    if (st != RB_OK) {
        return st;
    }
    const uint32_t n_outvars = kb->n_outvars;
    if (kb->format != RB_KB_FORMAT_VERSION || (kb->role_speed != RB_NO_ROLE && kb->role_speed >= n_outvars) ||
        (kb->role_direction != RB_NO_ROLE && kb->role_direction >= n_outvars) ||
        (kb->role_rotation != RB_NO_ROLE && kb->role_rotation >= n_outvars)) {
        return RB_ERR_KB;
    }
    for (uint16_t b = 0; b < kb->n_behaviours; b++) {
        const rb_behaviour_t *beh = &kb->behaviours[b];
        st = rb_program_verify(kb, &beh->trigger);
        if (st != RB_OK) {
            return st; /* RB_ERR_KB, or RB_ERR_IMG_MAX_STACK */
        }
        if ((uint32_t)beh->first_rule + beh->n_rules > kb->n_rules) {
            return RB_ERR_KB;
        }
        for (uint16_t r = 0; r < beh->n_rules; r++) {
            if (kb->rules[beh->first_rule + r].beh != b) {
                return RB_ERR_KB;
            }
        }
    }
    for (uint16_t r = 0; r < kb->n_rules; r++) {
        const rb_rule_t *rule = &kb->rules[r];
        st = rb_program_verify(kb, &rule->ante);
        if (st != RB_OK) {
            return st;
        }
        if ((uint32_t)rule->first_cons + rule->n_cons > kb->n_cons ||
            (rule->guard != RB_NO_GUARD && rule->guard >= kb->n_cells) || rule->flat > rule->ante.len ||
            rule->beh >= kb->n_behaviours) {
            return RB_ERR_KB;
        }
        /* a flat rule's first instructions are its cells (verified above) */
        for (uint16_t j = 0; j < rule->flat; j++) {
            if (RB_OP_CODE(kb->code[rule->ante.code + j]) != RB_OP_CELL) {
                return RB_ERR_KB;
            }
        }
        for (uint16_t c = 0; c < rule->n_cons; c++) {
            if (kb->cons[rule->first_cons + c] >= kb->n_outsets) {
                return RB_ERR_KB;
            }
        }
        /* the bitmap of unguarded rules says what the rule says */
        uint32_t unguarded = (kb->unguarded[r / 32u] >> (r % 32u)) & 1u;
        if (unguarded != (rule->guard == RB_NO_GUARD ? 1u : 0u)) {
            return RB_ERR_KB;
        }
    }
    if (kb->guard_first[0] != 0u || kb->guard_first[kb->n_cells] > kb->n_guarded) {
        return RB_ERR_KB;
    }
    for (uint16_t c = 0; c < kb->n_cells; c++) {
        if (kb->guard_first[c + 1u] < kb->guard_first[c]) {
            return RB_ERR_KB;
        }
        /* a cell only lists rules that it guards: so a rule is visited only
         * when its guard is above 0, and never twice */
        for (uint16_t g = kb->guard_first[c]; g < kb->guard_first[c + 1u]; g++) {
            const rb_guarded_t *e = &kb->guarded[g];
            if (e->rule >= kb->n_rules) {
                return RB_ERR_KB;
            }
            const rb_rule_t *rule = &kb->rules[e->rule];
            if (rule->guard != c || e->beh != rule->beh || e->first_cons != rule->first_cons ||
                (e->n_cons != rule->n_cons && e->other != RB_GUARDED_PROGRAM)) {
                return RB_ERR_KB;
            }
            /* the shortcut must say what the program says */
            const uint16_t *code = &kb->code[rule->ante.code];
            if (e->other != RB_GUARDED_PROGRAM &&
                !(rule->flat == 1u && RB_OP_ARG(code[0]) == c && e->other == kb->n_cells + 1u) &&
                !(rule->flat == 2u && RB_OP_ARG(code[0]) == c && RB_OP_ARG(code[1]) == e->other)) {
                return RB_ERR_KB;
            }
        }
    }
    for (uint16_t c = 0; c < kb->n_cells; c++) {
        const rb_cell_t *cell = &kb->cells[c];
        if (cell->cls >= kb->n_classes || cell->n_terms == 0u || cell->n_terms > RB_KB_MAX_CELL_TERMS ||
            cell->run_end > kb->n_cells) {
            return RB_ERR_KB;
        }
        for (uint8_t t = 0; t < cell->n_terms; t++) {
            if (cell->mf[t] >= kb->n_mfs) {
                return RB_ERR_KB;
            }
        }
    }
    for (uint16_t v = 0; v < kb->n_invars; v++) {
        const rb_invar_t *iv = &kb->invars[v];
        if (iv->first_knot == 0u || (uint32_t)iv->first_knot + iv->n_knots >= kb->n_knots ||
            (uint32_t)iv->first_mask + 2u * iv->n_knots + 1u > kb->n_masks ||
            (uint32_t)iv->first_bucket + iv->last_bucket >= kb->n_buckets || iv->bucket_shift > 30u ||
            iv->n_mfs == 0u || (uint32_t)iv->first_mf + iv->n_mfs > kb->n_mfs || iv->shift > 15u ||
            iv->source > (uint8_t)RB_SRC_RADIUS || iv->circular > 1u) {
            return RB_ERR_KB;
        }
        /* a domain of at most +-2^30 (Q4: 67 km, 4 million turns): a value
         * minus the domain's min then fits in 32 bits, as the fuzzifier
         * computes it (a knowledge image may hold any value) */
        if (iv->min >= iv->max || iv->min < -RB_KB_MAX_IN_Q4 || iv->max > RB_KB_MAX_IN_Q4) {
            return RB_ERR_KB;
        }
        if (check_regions(kb, iv) != RB_OK) {
            return RB_ERR_KB;
        }
        /* a region may only name the variable's own sets: the grid path
         * indexes its tables by them */
        uint64_t own = (iv->n_mfs >= 64u ? ~(uint64_t)0 : (((uint64_t)1 << iv->n_mfs) - 1u)) << iv->first_mf;
        for (uint32_t r = 0; r < 2u * iv->n_knots + 1u; r++) {
            if ((kb->masks[iv->first_mask + r] & ~own) != 0u) {
                return RB_ERR_KB;
            }
        }
    }
    for (uint16_t c = 0; c < kb->n_classes; c++) {
        const rb_class_t *cls = &kb->classes[c];
        if ((uint32_t)cls->first_cell + cls->n_cells > kb->n_cells) {
            return RB_ERR_KB;
        }
        if (cls->map != (uint8_t)RB_MAP_GRID) {
            continue;
        }
        if (cls->var_a >= kb->n_invars ||
            (cls->var_b != RB_NO_VAR && (cls->var_b >= kb->n_invars || cls->var_b == cls->var_a))) {
            return RB_ERR_KB;
        }
        if (cls->fast != 0u &&
            (check_region_sets(kb, &kb->invars[cls->var_a], cls->first_rset_a, cls->k_a) != RB_OK ||
             (cls->var_b != RB_NO_VAR &&
              check_region_sets(kb, &kb->invars[cls->var_b], cls->first_rset_b, cls->k_b) != RB_OK))) {
            return RB_ERR_KB;
        }
        /* rows and columns: no term, each set, the pad slot */
        uint32_t rows = (uint32_t)kb->invars[cls->var_a].n_mfs + 2u;
        uint32_t cols = cls->var_b == RB_NO_VAR ? 1u : (uint32_t)kb->invars[cls->var_b].n_mfs + 2u;
        if ((uint32_t)cls->first_grid + rows * cols > kb->n_grid) {
            return RB_ERR_KB;
        }
        for (uint32_t g = 0; g < rows * cols; g++) {
            uint16_t cell = kb->grid[cls->first_grid + g];
            if (cell > kb->n_cells) { /* n_cells itself is the sink */
                return RB_ERR_KB;
            }
        }
        /* table steps only for a fast class of two sets per region on
         * each axis, which is what they give */
        if ((cls->n_steps_a != 0u || cls->n_steps_b != 0u) &&
            (cls->fast == 0u || cls->var_b == RB_NO_VAR || cls->k_a != 2u || cls->k_b != 2u)) {
            return RB_ERR_KB;
        }
        if (check_steps(kb, &kb->invars[cls->var_a], cls->first_step_a, cls->n_steps_a, cols, rows) != RB_OK ||
            (cls->var_b != RB_NO_VAR &&
             check_steps(kb, &kb->invars[cls->var_b], cls->first_step_b, cls->n_steps_b, 1u, cols) != RB_OK)) {
            return RB_ERR_KB;
        }
    }
    for (uint16_t m = 0; m < kb->n_mfs; m++) {
        const rb_mf_t *mf = &kb->mfs[m];

        if (mf->n == 0u || mf->var >= kb->n_invars || mf->shift != kb->invars[mf->var].shift || (uint32_t)mf->offset + mf->n > kb->n_mf_points ||
            mf->below > RB_Q15_ONE || mf->above > RB_Q15_ONE) {
            return RB_ERR_KB;
        }
    }
    /* Every degree of truth in [0, 1]: the operators and the defuzzifier's
     * moments are sized for it (a knowledge image may hold any value). */
    for (uint16_t i = 0; i < kb->n_mf_points; i++) {
        if (kb->mf_points[i] > RB_Q15_ONE) {
            return RB_ERR_KB;
        }
    }
    if (kb->min_activation > RB_Q15_ONE) {
        return RB_ERR_KB;
    }
    for (uint16_t b = 0; b < kb->n_behaviours; b++) {
        const rb_behaviour_t *beh = &kb->behaviours[b];
        if (beh->threshold > RB_Q15_ONE || beh->hysteresis > beh->threshold || beh->weight > RB_Q15_ONE) {
            return RB_ERR_KB;
        }
    }
    for (uint16_t o = 0; o < kb->n_outvars; o++) {
        const rb_outvar_t *ov = &kb->outvars[o];
        if (ov->n_sets == 0u || (uint32_t)ov->first_set + ov->n_sets > kb->n_outsets || ov->max <= ov->min ||
            ov->min < -RB_KB_MAX_OUT_Q4 || ov->max > RB_KB_MAX_OUT_Q4 || ov->default_value < ov->min ||
            ov->default_value > ov->max) {
            return RB_ERR_KB;
        }
        /* Each set within a turn (the span) of the domain, a <= b <= c <=
         * d, and what the generator precomputed the set's own: with the
         * bound above, the defuzzifier's 64-bit moments cannot overflow,
         * whatever a knowledge image holds. */
        const int64_t span = (int64_t)ov->max - ov->min;
        for (uint16_t j = 0; j < ov->n_sets; j++) {
            const rb_outset_t *os = &kb->outsets[ov->first_set + j];
            const int64_t a = os->a, b = os->b, c = os->c, d = os->d;
            if (a < ov->min - span || d > ov->max + span || a > b || b > c || c > d) {
                return RB_ERR_KB;
            }
            const int64_t r = b - a, f = d - c; /* each below 2^23 now */
            /* c3 = (f^2 - r^2) / 6 rounded half away from 0: q = |c3| with
             * 6q - 3 <= |f^2 - r^2| < 6q + 3 and the same sign; checked by
             * multiplying, as the M0+ has no 64-bit divide (no helper) */
            if (os->c3 <= -((int64_t)1 << 47) || os->c3 >= ((int64_t)1 << 47)) {
                return RB_ERR_KB; /* first, so that it can be negated */
            }
            const int64_t x = f * f - r * r;
            const int64_t ax = x < 0 ? -x : x;
            const int64_t q = os->c3 < 0 ? -os->c3 : os->c3;
            if (6 * q - 3 > ax || ax >= 6 * q + 3 || (q != 0 && (x < 0) != (os->c3 < 0))) {
                return RB_ERR_KB;
            }
            if (os->centre < a || os->centre > d || os->len != d - a || os->rf != r + f || os->f != f ||
                os->sym != (r == f && os->c3 == 0 ? 1u : 0u) || os->cos_q15 < -32767 || os->sin_q15 < -32767) {
                return RB_ERR_KB;
            }
        }
    }
    return RB_OK;
}

rb_status_t rb_engine_init(rb_engine_t *eng, const rb_kb_t *kb)
{
    if (eng == NULL || kb == NULL) {
        return RB_ERR_NULL;
    }
    eng->kb = NULL; /* set only once every check has passed */
    rb_status_t st = rb_engine_check_kb(kb);
    if (st != RB_OK) {
        return st;
    }
    uint8_t direct = 1u;
    for (uint16_t b = 0; b < kb->n_behaviours; b++) {
        /* max or bounded sum inside the behaviour and across behaviours are
         * order-free: each rule may then go straight into alpha, in any
         * order, with the same bits as aggregating behaviour by behaviour */
        if (kb->behaviours[b].tconorm != kb->tconorm || kb->tconorm == (uint8_t)RB_TCONORM_PROBSUM) {
            direct = 0u;
        }
    }
    for (uint16_t o = 0; o < kb->n_outvars; o++) {
        const rb_outvar_t *ov = &kb->outvars[o];
        /* largest quotient: the span, or two turns for a circular output */
        uint32_t qmax = (uint32_t)(ov->max - ov->min) * (ov->circular ? 2u : 1u);
        eng->div_bits[o] = (uint8_t)(31u - bits_of(qmax + 1u));
    }
    /* the operators of run_direct_max_scale: min in every behaviour */
    uint8_t all_min = kb->tconorm == (uint8_t)RB_TCONORM_MAX && kb->desirability == (uint8_t)RB_DES_SCALE;
    for (uint16_t b = 0; b < kb->n_behaviours; b++) {
        all_min = kb->behaviours[b].tnorm == (uint8_t)RB_TNORM_MIN ? all_min : 0u;
    }
    eng->direct = direct != 0u && all_min != 0u ? DIRECT_MIN_MAX_SCALE : direct;
    eng->kb = kb;
    rb_fuzzify_plan(eng);
    rb_defuzz_plan(eng);
    return rb_engine_reset(eng);
}

rb_status_t rb_engine_reset(rb_engine_t *eng)
{
    if (eng == NULL || eng->kb == NULL) {
        return RB_ERR_NULL;
    }
    for (uint16_t b = 0; b < eng->kb->n_behaviours; b++) {
        eng->active[b] = 0u;
    }
    return RB_OK;
}

static void output_defaults(const rb_kb_t *kb, rb_output_t *out)
{
    const uint32_t n_outvars = kb->n_outvars;
    for (uint32_t o = 0; o < n_outvars; o++) {
        out->value[o] = kb->outvars[o].default_value;
        out->out_status[o] = RB_OUT_DEFAULT;
    }
    const uint32_t n_beh = kb->n_behaviours;
    for (uint32_t b = 0; b < n_beh; b++) {
        out->activation[b] = 0u;
        out->active[b] = 0u;
    }
    out->rules_evaluated = 0u;
}

#if RB_CFG_TRACE
static void trace_clear(const rb_kb_t *kb, rb_output_t *out)
{
    for (uint16_t r = 0; r < kb->n_rules; r++) {
        out->rule_strength[r] = 0u;
        out->rule_alpha[r] = 0u;
    }
}
#endif

/* One rule's strength: a flat rule folds its cells, left to right as the
 * interpreter would (x AND 0 is 0, so it may stop at a 0). */
static inline rb_q15_t rule_strength(const rb_engine_t *eng, const rb_rule_t *rule, uint8_t tnorm, uint8_t tconorm)
{
    if (rule->flat == 0u) {
        /* nested: the stack machine at once (the short forms that
         * rb_program_run answers inline are triggers, seldom rules) */
        return rb_program_postfix(eng, &eng->kb->code[rule->ante.code], rule->ante.len, tnorm, tconorm);
    }
    const uint16_t *code = &eng->kb->code[rule->ante.code];
    rb_q15_t w = eng->cell[RB_OP_ARG(code[0])];
    for (uint32_t j = 1; j < rule->flat && w != 0u; j++) {
        w = rb_q15_tnorm(tnorm, w, eng->cell[RB_OP_ARG(code[j])]);
    }
    return w;
}

/* Fold a rule of strength w, from a running behaviour (desirability des),
 * into agg with the T-conorm tc. */
RB_HOT_INLINE void fold_rule(const rb_kb_t *kb, uint16_t ri, rb_q15_t w, uint16_t first_cons, uint16_t n_cons, rb_q15_t des,
                             uint8_t des_form, rb_q15_t *agg, uint8_t tc, rb_output_t *out)
{
#if RB_CFG_TRACE
    out->rule_strength[ri] = w;
#endif
    (void)out;
    (void)ri;
    /* desirability: paper V.B, first form (scale) or second (clip). A rule
     * at 0 is folded too, without a branch here: x OR 0 == x for every
     * T-conorm. (run_direct_with tests the two-cell rules before folding
     * them: there the test measured cheaper than the fold.) */
    w = des_form == (uint8_t)RB_DES_SCALE ? rb_q15_mul(w, des) : rb_q15_min(w, des);
#if RB_CFG_TRACE
    out->rule_alpha[ri] = w;
#endif
    const uint16_t *cons = &kb->cons[first_cons];
    const uint16_t *cons_end = cons + n_cons;
    for (; cons != cons_end; cons++) {
        agg[*cons] = rb_q15_tconorm(tc, agg[*cons], w);
    }
}

/* The T-norm of every behaviour's rules, when run_direct_with is not
 * given one (each behaviour's own, from the tables). */
#define TNORM_OWN 0xFFu

/* Run rule ri of a running behaviour and fold it into agg; tn: the
 * behaviours' T-norm, or TNORM_OWN for the rule's behaviour's own. */
static inline void run_rule(rb_engine_t *eng, uint16_t ri, rb_q15_t des, uint8_t des_form, rb_q15_t *agg, uint8_t tc,
                            uint8_t tn, rb_output_t *out)
{
    const rb_kb_t *kb = eng->kb;
    const rb_rule_t *rule = &kb->rules[ri];
    const rb_behaviour_t *beh = &kb->behaviours[rule->beh];
    rb_q15_t w = rule_strength(eng, rule, tn != TNORM_OWN ? tn : beh->tnorm, beh->tconorm);
    fold_rule(kb, ri, w, rule->first_cons, rule->n_cons, des, des_form, agg, tc, out);
}

/* The cells above 0 this step, in index order; returns how many. A scan
 * of the cells, four at a time (most are 0), costs less than marking each
 * cell as the objects are mapped; a cell at 0 has nothing for its rules
 * (they would be 0). */
static inline uint32_t live_cells(const rb_engine_t *eng, uint16_t *out)
{
    /* 32-bit counters: 16-bit ones cost a zero-extension per use on the
     * Cortex-M4 */
    const rb_q15_t *cell = eng->cell;
    const uint32_t n_cells = eng->kb->n_cells; /* <= RB_CFG_MAX_CELLS */
    const uint32_t n_words = n_cells / 4u;     /* by words, which cannot wrap */
    uint32_t n = 0u;
    for (uint32_t w = 0; w < n_words; w++) {
        if (eng->cell4[w] == 0u) { /* cells 4w .. 4w + 3, one load */
            continue;
        }
        /* the four cells unrolled: gcc keeps the loop of four at -O2 and -Os */
        const uint32_t c = 4u * w;
        out[n] = (uint16_t)c;
        n += cell[c] != 0u ? 1u : 0u;
        out[n] = (uint16_t)(c + 1u);
        n += cell[c + 1u] != 0u ? 1u : 0u;
        out[n] = (uint16_t)(c + 2u);
        n += cell[c + 2u] != 0u ? 1u : 0u;
        out[n] = (uint16_t)(c + 3u);
        n += cell[c + 3u] != 0u ? 1u : 0u;
    }
    for (uint32_t c = 4u * n_words; c < n_cells; c++) {
        out[n] = (uint16_t)c;
        n += cell[c] != 0u ? 1u : 0u;
    }
    return n;
}

/* The rules that can be above 0 are those guarded by a cell above 0 and
 * those with no guard; every other rule is 0 and is not run. Order-free
 * aggregation (eng->direct): run them as they are found, straight into
 * alpha. The T-conorm and the desirability form are parameters so that
 * run_direct can pass constants. */
RB_HOT_INLINE void run_direct_with(rb_engine_t *eng, const uint8_t *running, const rb_q15_t *des, rb_output_t *out,
                                   uint8_t tc, uint8_t des_form, uint8_t tn)
{
    const rb_kb_t *kb = eng->kb;
    uint8_t tnorm[RB_CFG_MAX_BEHAVIOURS] = { 0u }; /* past n_behaviours never read (the
                                                     guarded rules' behaviours are checked
                                                     at init), which gcc cannot see */
    if (tn == TNORM_OWN) {
        const uint32_t n_beh = kb->n_behaviours;
        for (uint32_t b = 0; b < n_beh; b++) {
            tnorm[b] = kb->behaviours[b].tnorm;
        }
    }
    const uint32_t n_words = ((uint32_t)kb->n_rules + 31u) / 32u;
    for (uint32_t w = 0; w < n_words; w++) {
        uint32_t bits = kb->unguarded[w];
        for (uint32_t n = 0; n < 32u && bits != 0u; n++) {
            uint16_t ri = (uint16_t)(w * 32u + (uint32_t)__builtin_ctz(bits));
            bits &= bits - 1u;
            uint8_t b = kb->rules[ri].beh;
            if (running[b] != 0u) {
                run_rule(eng, ri, des[b], des_form, eng->alpha, tc, tn, out);
            }
        }
    }
    uint16_t live[RB_CFG_MAX_CELLS];
    const uint32_t n_live = live_cells(eng, live);
    for (uint32_t i = 0; i < n_live; i++) {
        const uint32_t c = live[i];
        const rb_q15_t vc = eng->cell[c];
        const rb_guarded_t *e_end = &kb->guarded[kb->guard_first[c + 1u]];
        for (const rb_guarded_t *e = &kb->guarded[kb->guard_first[c]]; e < e_end; e++) {
            uint8_t b = e->beh;
            if (running[b] == 0u) {
                continue;
            }
            if (e->other == RB_GUARDED_PROGRAM) {
                run_rule(eng, e->rule, des[b], des_form, eng->alpha, tc, tn, out);
            } else { /* the guard AND the other cell: all the rule is */
                rb_q15_t mu = rb_q15_tnorm(tn != TNORM_OWN ? tn : tnorm[b], vc, eng->cell[e->other]);
                /* most such rules are 0 here (the other cell is empty), and
                 * a rule at 0 adds nothing: skipping it saves more than
                 * the branch costs (about 6 % of a step at target + 9) */
                if (mu != 0u) {
                    fold_rule(kb, e->rule, mu, e->first_cons, e->n_cons, des[b], des_form, eng->alpha, tc, out);
                }
            }
        }
    }
}

/* Any other order-free aggregation, or the clip form: one copy, with the
 * operators read from the knowledge base. */
RB_COLD_PATH void run_direct_any(rb_engine_t *eng, const uint8_t *running, const rb_q15_t *des, rb_output_t *out)
{
    run_direct_with(eng, running, des, out, eng->kb->tconorm, eng->kb->desirability, TNORM_OWN);
}

/* min in every behaviour, max with the first desirability form (scale),
 * the usual operators (the paper's, MARMOT's), in a copy of its own
 * inlined here: with them as constants, each rule's fold is a max and a
 * multiply, without the operators' tests (gcc's one shared clone kept
 * them as parameters: 10 % of x86's instructions at target + 9; the
 * T-norm as a constant too: 2 % more on x86, make bench, 2026-12-17). */
RB_COLD_PATH void run_direct_max_scale(rb_engine_t *eng, const uint8_t *running, const rb_q15_t *des,
                                       rb_output_t *out)
{
    run_direct_with(eng, running, des, out, (uint8_t)RB_TCONORM_MAX, (uint8_t)RB_DES_SCALE, (uint8_t)RB_TNORM_MIN);
}

static void run_direct(rb_engine_t *eng, const uint8_t *running, const rb_q15_t *des, rb_output_t *out)
{
    if (eng->direct == DIRECT_MIN_MAX_SCALE) {
        run_direct_max_scale(eng, running, des, out);
    } else {
        run_direct_any(eng, running, des, out);
    }
}

/* Any other aggregation: each behaviour's rules in their order (probsum
 * rounds differently in another order), aggregated, then blended. */
static void run_ordered(rb_engine_t *eng, const uint8_t *running, const rb_q15_t *des, rb_output_t *out)
{
    const rb_kb_t *kb = eng->kb;
    const uint32_t n_words = ((uint32_t)kb->n_rules + 31u) / 32u;
    for (uint32_t w = 0; w < n_words; w++) {
        eng->live_rules[w] = kb->unguarded[w];
    }
    uint16_t live[RB_CFG_MAX_CELLS];
    const uint32_t n_live = live_cells(eng, live);
    for (uint32_t i = 0; i < n_live; i++) {
        const uint32_t c = live[i];
        for (uint32_t g = kb->guard_first[c]; g < kb->guard_first[c + 1u]; g++) {
            uint16_t r = kb->guarded[g].rule;
            eng->live_rules[r / 32u] |= (uint32_t)1 << (r % 32u);
        }
    }
    for (uint16_t b = 0; b < kb->n_behaviours; b++) {
        const rb_behaviour_t *beh = &kb->behaviours[b];
        /* running[0, n_behaviours) is written by rb_engine_step */
        if (running[b] == 0u || beh->n_rules == 0u) { /* NOLINT(clang-analyzer-core.UndefinedBinaryOperatorResult) */
            continue;
        }
        for (uint16_t s = 0; s < kb->n_outsets; s++) {
            eng->beh_alpha[s] = 0u;
        }
        const uint32_t first = beh->first_rule;
        const uint32_t end = first + beh->n_rules; /* <= n_rules, checked at init */
        for (uint32_t wi = first / 32u; wi <= (end - 1u) / 32u; wi++) {
            uint32_t bits = eng->live_rules[wi];
            if (wi == first / 32u) {
                bits &= ~(uint32_t)0 << (first % 32u);
            }
            if (wi == (end - 1u) / 32u && end % 32u != 0u) {
                bits &= ~(~(uint32_t)0 << (end % 32u));
            }
            for (uint8_t n = 0; n < 32u && bits != 0u; n++) {
                uint16_t ri = (uint16_t)(wi * 32u + (uint32_t)__builtin_ctz(bits));
                bits &= bits - 1u;
                run_rule(eng, ri, des[b], kb->desirability, eng->beh_alpha, beh->tconorm, TNORM_OWN, out);
            }
        }
        for (uint16_t s = 0; s < kb->n_outsets; s++) {
            eng->alpha[s] = rb_q15_tconorm(kb->tconorm, eng->alpha[s], eng->beh_alpha[s]);
        }
    }
}

rb_status_t rb_engine_step(rb_engine_t *eng, const rb_snapshot_t *snap, rb_output_t *out)
{
    if (eng == NULL || snap == NULL || out == NULL) {
        return RB_ERR_NULL;
    }
    const rb_kb_t *kb = eng->kb;
    if (kb == NULL) {
        return RB_ERR_NULL;
    }
    /* A step that runs writes every output, activation and flag below:
     * the defaults are written only for a step that fails (and the trace
     * cleared for the rules not evaluated). */
#if RB_CFG_TRACE
    trace_clear(kb, out);
#endif
    rb_status_t st = rb_fuzzify_cells(eng, snap);
    if (st != RB_OK) {
        output_defaults(kb, out);
        return st; /* outputs are the defaults: the safe stop */
    }

    /* Triggering first (V.A): a behaviour below threshold is skipped whole. */
    const uint32_t n_beh = kb->n_behaviours; /* <= RB_CFG_MAX_BEHAVIOURS */
    rb_q15_t des[RB_CFG_MAX_BEHAVIOURS];
    uint32_t winner = n_beh;
    for (uint32_t b = 0; b < n_beh; b++) {
        const rb_behaviour_t *beh = &kb->behaviours[b];
        rb_q15_t mu = rb_program_run(eng, &beh->trigger, beh->tnorm, beh->tconorm);
        rb_q15_t th = beh->threshold;
        if (eng->active[b] != 0u) { /* hysteresis: stay on a little below */
            th = (rb_q15_t)(th > beh->hysteresis ? (uint32_t)th - beh->hysteresis : 0u);
        }
        eng->active[b] = mu >= th ? 1u : 0u;
        out->activation[b] = mu;
        des[b] = rb_q15_mul(beh->weight, mu);
        if (eng->active[b] != 0u && (winner == n_beh || des[b] > des[winner])) {
            winner = b;
        }
    }
    /* all of alpha, to its maximum: a constant count, which the board's
     * -Os stores straight (by the base's count it cost 17 instructions a
     * step more on the Cortex-M4); the sets past the base's are never read */
    rb_clear64(eng->alpha4, sizeof eng->alpha4 / sizeof eng->alpha4[0]);
    uint32_t evaluated = 0u;
    uint8_t running[RB_CFG_MAX_BEHAVIOURS];
    for (uint32_t b = 0; b < n_beh; b++) {
        /* winner takes all: the losers' rules are not evaluated */
        running[b] = (uint8_t)(eng->active[b] != 0u &&
                               (kb->arbitration != (uint8_t)RB_ARB_COMPETITIVE || b == winner));
        out->active[b] = running[b];
        if (running[b] != 0u) {
            evaluated += kb->behaviours[b].n_rules;
        }
    }
    if (eng->direct != 0u) {
        run_direct(eng, running, des, out);
    } else {
        run_ordered(eng, running, des, out);
    }
    out->rules_evaluated = (uint16_t)evaluated;

    st = RB_OK;
    const uint32_t n_outvars = kb->n_outvars;
    for (uint32_t o = 0; o < n_outvars; o++) {
        out->out_status[o] = rb_defuzz_output(eng, (uint16_t)o, &out->value[o]);
        if (out->out_status[o] != RB_OUT_FIRED) {
            st = RB_DEFAULTED;
        }
    }
    /* unsure of the direction: then the speed is the safe default too */
    if (kb->role_direction < n_outvars && kb->role_speed < n_outvars &&
        out->out_status[kb->role_direction] != RB_OUT_FIRED) {
        out->value[kb->role_speed] = kb->outvars[kb->role_speed].default_value;
        out->out_status[kb->role_speed] = RB_OUT_DEFAULT;
    }
    return st;
}
