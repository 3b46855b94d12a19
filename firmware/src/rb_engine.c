/*
 * rb_engine.c - one inference step (paper sections II, IV and V):
 * validate the snapshot, build the object maps, evaluate each behaviour's
 * triggering condition first and skip behaviours below threshold (V.A),
 * run the rules of the rest, blend them by desirability (V.B), defuzzify.
 */
#include <stddef.h>

#include "rb_engine_internal.h"
#include "rb_q15.h"

#define MAX_DISTANCE ((int32_t)RB_CFG_MAX_DISTANCE_MM * RB_FIXED_ONE)
#define MAX_HEADING ((int32_t)RB_CFG_MAX_HEADING_DEG * RB_FIXED_ONE)

static uint8_t bits_of(uint32_t v)
{
    uint8_t n = 0;
    for (uint8_t i = 0; i < 32u && v != 0u; i++) {
        v >>= 1;
        n++;
    }
    return n;
}

rb_status_t rb_engine_init(rb_engine_t *eng, const rb_kb_t *kb)
{
    if (eng == NULL || kb == NULL) {
        return RB_ERR_NULL;
    }
    eng->kb = NULL; /* set only once every check below has passed */
    /* The tables must be the ones this runtime was compiled against. */
#if RB_KB_N_MFS > RB_KB_MAX_MFS
#error "more input sets than the runtime's 64-bit region masks hold"
#endif
    if (kb->format != RB_KB_FORMAT_VERSION || kb->n_classes != RB_KB_N_CLASSES ||
        kb->n_mfs != RB_KB_N_MFS || kb->n_invars != RB_KB_N_INVARS || kb->n_cells != RB_KB_N_CELLS || kb->n_rules != RB_KB_N_RULES ||
        kb->n_behaviours != RB_KB_N_BEHAVIOURS || kb->n_outvars != RB_KB_N_OUTPUTS ||
        kb->n_outsets != RB_KB_N_OUTSETS || kb->max_objects != RB_KB_MAX_OBJECTS ||
        (kb->role_speed != RB_NO_ROLE && kb->role_speed >= RB_KB_N_OUTPUTS) ||
        (kb->role_direction != RB_NO_ROLE && kb->role_direction >= RB_KB_N_OUTPUTS) ||
        (kb->role_rotation != RB_NO_ROLE && kb->role_rotation >= RB_KB_N_OUTPUTS)) {
        return RB_ERR_KB;
    }
    for (uint16_t b = 0; b < RB_KB_N_BEHAVIOURS; b++) {
        const rb_behaviour_t *beh = &kb->behaviours[b];
        if (rb_program_verify(kb, &beh->trigger) != RB_OK ||
            (uint32_t)beh->first_rule + beh->n_rules > RB_KB_N_RULES) {
            return RB_ERR_KB;
        }
    }
    for (uint16_t r = 0; r < RB_KB_N_RULES; r++) {
        const rb_rule_t *rule = &kb->rules[r];
        if (rb_program_verify(kb, &rule->ante) != RB_OK ||
            (uint32_t)rule->first_cons + rule->n_cons > kb->n_cons ||
            (rule->guard != RB_NO_GUARD && rule->guard >= RB_KB_N_CELLS)) {
            return RB_ERR_KB;
        }
        for (uint16_t c = 0; c < rule->n_cons; c++) {
            if (kb->cons[rule->first_cons + c] >= RB_KB_N_OUTSETS) {
                return RB_ERR_KB;
            }
        }
    }
    for (uint16_t c = 0; c < RB_KB_N_CELLS; c++) {
        const rb_cell_t *cell = &kb->cells[c];
        if (cell->cls >= RB_KB_N_CLASSES || cell->n_terms == 0u || cell->n_terms > RB_KB_MAX_CELL_TERMS ||
            cell->run_end > RB_KB_N_CELLS) {
            return RB_ERR_KB;
        }
        for (uint8_t t = 0; t < cell->n_terms; t++) {
            if (cell->mf[t] >= RB_KB_N_MFS) {
                return RB_ERR_KB;
            }
        }
    }
    for (uint16_t v = 0; v < RB_KB_N_INVARS; v++) {
        const rb_invar_t *iv = &kb->invars[v];
        if ((uint32_t)iv->first_knot + iv->n_knots > kb->n_knots ||
            (uint32_t)iv->first_mask + 2u * iv->n_knots + 1u > kb->n_masks) {
            return RB_ERR_KB;
        }
    }
    for (uint16_t m = 0; m < RB_KB_N_MFS; m++) {
        const rb_mf_t *mf = &kb->mfs[m];

        if (mf->n == 0u || mf->var >= kb->n_invars || mf->shift != kb->invars[mf->var].shift || (uint32_t)mf->offset + mf->n > RB_KB_N_MF_POINTS) {
            return RB_ERR_KB;
        }
    }
    for (uint16_t o = 0; o < RB_KB_N_OUTPUTS; o++) {
        const rb_outvar_t *ov = &kb->outvars[o];
        if (ov->n_sets == 0u || (uint32_t)ov->first_set + ov->n_sets > RB_KB_N_OUTSETS || ov->max <= ov->min) {
            return RB_ERR_KB;
        }
        /* largest quotient: the span, or two turns for a circular output */
        uint32_t qmax = (uint32_t)(ov->max - ov->min) * (ov->circular ? 2u : 1u);
        eng->div_bits[o] = (uint8_t)(31u - bits_of(qmax + 1u));
    }
    eng->kb = kb;
    return rb_engine_reset(eng);
}

rb_status_t rb_engine_reset(rb_engine_t *eng)
{
    if (eng == NULL || eng->kb == NULL) {
        return RB_ERR_NULL;
    }
    for (uint16_t b = 0; b < RB_KB_N_BEHAVIOURS; b++) {
        eng->active[b] = 0u;
    }
    return RB_OK;
}

static rb_status_t check_snapshot(const rb_kb_t *kb, const rb_snapshot_t *snap)
{
    if (snap->count > RB_KB_MAX_OBJECTS) {
        return RB_ERR_TOO_MANY_OBJECTS;
    }
    for (uint16_t k = 0; k < snap->count; k++) {
        const rb_object_t *o = &snap->obj[k];
        if (o->cls >= kb->n_classes) {
            return RB_ERR_BAD_CLASS;
        }
        if (o->distance < 0 || o->distance > MAX_DISTANCE || o->radius < 0 || o->radius > MAX_DISTANCE ||
            o->heading < -MAX_HEADING || o->heading > MAX_HEADING) {
            return RB_ERR_RANGE;
        }
    }
    return RB_OK;
}

static void output_defaults(const rb_kb_t *kb, rb_output_t *out)
{
    for (uint16_t o = 0; o < RB_KB_N_OUTPUTS; o++) {
        out->value[o] = kb->outvars[o].default_value;
        out->out_status[o] = RB_OUT_DEFAULT;
    }
    for (uint16_t b = 0; b < RB_KB_N_BEHAVIOURS; b++) {
        out->activation[b] = 0u;
        out->active[b] = 0u;
    }
    out->rules_evaluated = 0u;
#if RB_CFG_TRACE
    for (uint16_t r = 0; r < RB_KB_N_RULES; r++) {
        out->rule_strength[r] = 0u;
    }
#endif
}

/* Run one behaviour's rules and fold its aggregation into eng->alpha. */
static uint16_t run_behaviour(rb_engine_t *eng, uint16_t b, rb_q15_t des, rb_output_t *out)
{
    const rb_kb_t *kb = eng->kb;
    const rb_behaviour_t *beh = &kb->behaviours[b];
    for (uint16_t s = 0; s < RB_KB_N_OUTSETS; s++) {
        eng->beh_alpha[s] = 0u;
    }
    for (uint16_t r = 0; r < beh->n_rules; r++) {
        uint16_t ri = (uint16_t)(beh->first_rule + r);
        const rb_rule_t *rule = &kb->rules[ri];
        if (rule->guard != RB_NO_GUARD && eng->cell[rule->guard] == 0u) {
            continue; /* its guard bounds it: the rule is 0 (trace stays 0) */
        }
        rb_q15_t w = rb_program_run(eng, &rule->ante, beh->tnorm, beh->tconorm);
#if RB_CFG_TRACE
        out->rule_strength[ri] = w;
#endif
        /* desirability: paper V.B, first form (scale) or second (clip) */
        w = kb->desirability == (uint8_t)RB_DES_SCALE ? rb_q15_mul(w, des) : rb_q15_min(w, des);
        if (w == 0u) {
            continue;
        }
        for (uint16_t c = 0; c < rule->n_cons; c++) {
            uint16_t s = kb->cons[rule->first_cons + c];
            eng->beh_alpha[s] = rb_q15_tconorm(beh->tconorm, eng->beh_alpha[s], w);
        }
    }
    for (uint16_t s = 0; s < RB_KB_N_OUTSETS; s++) {
        eng->alpha[s] = rb_q15_tconorm(kb->tconorm, eng->alpha[s], eng->beh_alpha[s]);
    }
    (void)out;
    return beh->n_rules;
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
    output_defaults(kb, out);
    rb_status_t st = check_snapshot(kb, snap);
    if (st != RB_OK) {
        return st; /* outputs are the defaults: the safe stop */
    }
    rb_fuzzify_cells(eng, snap);

    /* Triggering first (V.A): a behaviour below threshold is skipped whole. */
    rb_q15_t des[RB_KB_N_BEHAVIOURS];
    uint16_t winner = RB_KB_N_BEHAVIOURS;
    for (uint16_t b = 0; b < RB_KB_N_BEHAVIOURS; b++) {
        const rb_behaviour_t *beh = &kb->behaviours[b];
        rb_q15_t mu = rb_program_run(eng, &beh->trigger, beh->tnorm, beh->tconorm);
        rb_q15_t th = beh->threshold;
        if (eng->active[b] != 0u) { /* hysteresis: stay on a little below */
            th = (rb_q15_t)(th > beh->hysteresis ? (uint32_t)th - beh->hysteresis : 0u);
        }
        eng->active[b] = mu >= th ? 1u : 0u;
        out->activation[b] = mu;
        des[b] = rb_q15_mul(beh->weight, mu);
        if (eng->active[b] != 0u && (winner == RB_KB_N_BEHAVIOURS || des[b] > des[winner])) {
            winner = b;
        }
    }
    for (uint16_t s = 0; s < RB_KB_N_OUTSETS; s++) {
        eng->alpha[s] = 0u;
    }
    uint16_t evaluated = 0u;
    for (uint16_t b = 0; b < RB_KB_N_BEHAVIOURS; b++) {
        if (eng->active[b] == 0u) {
            continue;
        }
        if (kb->arbitration == (uint8_t)RB_ARB_COMPETITIVE && b != winner) {
            continue; /* winner takes all: the losers' rules are not evaluated */
        }
        out->active[b] = 1u;
        evaluated = (uint16_t)(evaluated + run_behaviour(eng, b, des[b], out));
    }
    out->rules_evaluated = evaluated;

    st = RB_OK;
    for (uint16_t o = 0; o < RB_KB_N_OUTPUTS; o++) {
        out->out_status[o] = rb_defuzz_output(eng, o, &out->value[o]);
        if (out->out_status[o] != RB_OUT_FIRED) {
            st = RB_DEFAULTED;
        }
    }
    /* unsure of the direction: then the speed is the safe default too */
    if (kb->role_direction < RB_KB_N_OUTPUTS && kb->role_speed < RB_KB_N_OUTPUTS &&
        out->out_status[kb->role_direction] != RB_OUT_FIRED) {
        out->value[kb->role_speed] = kb->outvars[kb->role_speed].default_value;
        out->out_status[kb->role_speed] = RB_OUT_DEFAULT;
    }
    return st;
}
