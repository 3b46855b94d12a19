/*
 * rb_engine_internal.h - the engine's stages, private to firmware/src.
 * Split by job: fuzzify + object maps (rb_fuzzify.c), antecedent programs
 * (rb_program.c), defuzzification (rb_defuzz.c), orchestration (rb_engine.c).
 */
#ifndef RB_ENGINE_INTERNAL_H
#define RB_ENGINE_INTERNAL_H

#include "rb_engine.h"
#include "rb_inline.h"
#include "rb_q15.h"

/* The step's hot helpers are called from two or three places each, which
 * is enough for gcc to keep them out of line, at -O2 as at -Os (the
 * board's): the call costs more than the work, so they are always inlined
 * (the engine is built with gcc or clang: __builtin_ctz too). Only the
 * object maps' inner helpers are: every one of them is copied into each
 * specialised map loop, so forcing the rest too (the rule stage of
 * rb_engine.c, the maps' region search and generic paths) cost 4.7 KB of
 * the board's flash, which the knowledge download needs, for 3 % of the
 * instructions at target + 9 (measured with make bench-target and make
 * size, 2026-12-17); gcc decides for those, but for fold_rule in the
 * rule stage's max + scale copy (rb_engine.c: run_direct_max_scale),
 * which measured 130 instructions fewer at target + 9 for 330 B. */
/* (RB_HOT_INLINE, rb_inline.h) ... and the object loops keep their one
 * rare heavy path out of line (RB_COLD_PATH), so that the loops themselves
 * keep their values in registers. */

/* Set n 64-bit words to 0: the cells and the activations, four at a time
 * (rb_engine_t). The zero is hidden from the optimiser (an empty asm),
 * which would turn a loop of known zeros into a call of memset, whose
 * newlib-nano version takes 150 instructions for MARMOT's 106 bytes of
 * cells on the Cortex-M4, where this takes about 40. */
RB_HOT_INLINE void rb_clear64(uint64_t *w, uint32_t n)
{
    uint64_t zero = 0u;
#if defined(__GNUC__)
    __asm__("" : "+r"(zero));
#endif
    for (uint32_t i = 0; i < n; i++) {
        w[i] = zero;
    }
}

/* Degree of one membership function at crisp x (Q4, already normalised). */
rb_q15_t rb_fuzzify_degree(const rb_kb_t *kb, uint16_t mf, int32_t x);

/* The crisp value an input variable reads from an object (clearance,
 * distance, heading normalised to [0, 360), radius), clamped to the domain. */
int32_t rb_fuzzify_source(const rb_invar_t *var, const rb_object_t *obj);

/* Set eng->gate and eng->map from the verified tables (at init). */
void rb_fuzzify_plan(rb_engine_t *eng);

/* Check the snapshot and fill eng->cell from it. Any status
 * but RB_OK leaves the cells unusable: the step outputs its defaults. */
rb_status_t rb_fuzzify_cells(rb_engine_t *eng, const rb_snapshot_t *snap);

/* The value an operand (CELL or CONST) of a program pushes. */
RB_HOT_INLINE rb_q15_t rb_program_operand(const rb_engine_t *eng, uint16_t insn)
{
    const uint16_t arg = RB_OP_ARG(insn);
    return RB_OP_CODE(insn) == RB_OP_CELL ? eng->cell[arg] : (arg != 0u ? RB_Q15_ONE : 0u);
}

/* Run a verified program of any length on eng->cell (rb_program.c). */
rb_q15_t rb_program_postfix(const rb_engine_t *eng, const uint16_t *code, uint16_t len, uint8_t tnorm,
                            uint8_t tconorm);

/* Run one antecedent program on eng->cell with the given operators. The
 * program was verified by rb_program_verify at init. Inline, with the
 * short programs (most triggering conditions) answered here: one operand,
 * its NOT, or two operands and their AND or OR ("close or near"); a
 * verified program of three with no NOT at its end is the last, since NOT
 * takes one operand and AND and OR two. Longer ones run the stack machine,
 * one call as before: a call for every program cost x86 its goal. */
RB_HOT_INLINE rb_q15_t rb_program_run(const rb_engine_t *eng, const rb_program_t *prog, uint8_t tnorm,
                                      uint8_t tconorm)
{
    const uint16_t *code = &eng->kb->code[prog->code];
    if (prog->len <= 2u) {
        const rb_q15_t v = rb_program_operand(eng, code[0]);
        return prog->len == 2u ? (rb_q15_t)(RB_Q15_ONE - v) : v;
    }
    if (prog->len == 3u && RB_OP_CODE(code[2]) != RB_OP_NOT) {
        const rb_q15_t a = rb_program_operand(eng, code[0]);
        const rb_q15_t b = rb_program_operand(eng, code[1]);
        return RB_OP_CODE(code[2]) == RB_OP_AND ? rb_q15_tnorm(tnorm, a, b) : rb_q15_tconorm(tconorm, a, b);
    }
    return rb_program_postfix(eng, code, prog->len, tnorm, tconorm);
}

/* Check once, at init, that a program only reads existing cells and never
 * over- or underflows the RB_CFG_MAX_STACK stack: RB_OK, RB_ERR_KB, or
 * RB_ERR_IMG_MAX_STACK for a well-formed program deeper than that. */
rb_status_t rb_program_verify(const rb_kb_t *kb, const rb_program_t *prog);

/* Set eng->own_window from the verified tables (at init). */
void rb_defuzz_plan(rb_engine_t *eng);

/* Defuzzify output o from eng->alpha. Returns RB_OUT_FIRED or RB_OUT_DEFAULT. */
uint8_t rb_defuzz_output(const rb_engine_t *eng, uint16_t o, int32_t *value);

#endif /* RB_ENGINE_INTERNAL_H */
