/*
 * rb_program.c - antecedent programs: nested AND / OR / NOT compiled by the
 * generator into postfix code (rb_kb_format.h). No recursion: a small
 * fixed stack whose depth the generator proved and init re-checks.
 */
#include "rb_engine_internal.h"
#include "rb_q15.h"

/* The value an operand (CELL or CONST) pushes. */
static inline rb_q15_t operand(const rb_engine_t *eng, uint16_t insn)
{
    const uint16_t arg = RB_OP_ARG(insn);
    return RB_OP_CODE(insn) == RB_OP_CELL ? eng->cell[arg] : (arg != 0u ? RB_Q15_ONE : 0u);
}

/* AND (the T-norm) or OR (the T-conorm) of two values: one copy of the
 * operators' code for both paths below (flash is the board's budget). */
RB_COLD_PATH rb_q15_t fold2(uint16_t op, rb_q15_t a, rb_q15_t b, uint8_t tnorm, uint8_t tconorm)
{
    return op == RB_OP_AND ? rb_q15_tnorm(tnorm, a, b) : rb_q15_tconorm(tconorm, a, b);
}

/* A program of any length, on the fixed stack. Out of line, so that the
 * short programs of rb_program_run (most conditions) do not pay for the
 * registers this loop saves and restores. */
RB_COLD_PATH rb_q15_t run_postfix(const rb_engine_t *eng, const uint16_t *code, uint16_t len, uint8_t tnorm,
                                  uint8_t tconorm)
{
    rb_q15_t st[RB_CFG_MAX_STACK] = { 0u };
    uint16_t sp = 0;
    for (uint32_t pc = 0; pc < len; pc++) {
        uint16_t insn = code[pc];
        uint16_t arg = RB_OP_ARG(insn);
        switch (RB_OP_CODE(insn)) {
        case RB_OP_CELL:
        case RB_OP_CONST:
            st[sp++] = operand(eng, insn);
            break;
        case RB_OP_NOT:
            st[sp - 1u] = (rb_q15_t)(RB_Q15_ONE - st[sp - 1u]);
            break;
        case RB_OP_AND:
        case RB_OP_OR: {
            uint16_t base = (uint16_t)(sp - arg);
            rb_q15_t v = st[base];
            for (uint32_t j = 1; j < arg; j++) {
                v = fold2(RB_OP_CODE(insn), v, st[base + j], tnorm, tconorm);
            }
            st[base] = v;
            sp = (uint16_t)(base + 1u);
            break;
        }
        default:
            return 0u; /* unreachable: rb_program_verify rejected it */
        }
    }
    return st[0];
}

rb_q15_t rb_program_run(const rb_engine_t *eng, const rb_program_t *prog, uint8_t tnorm, uint8_t tconorm)
{
    const uint16_t *code = &eng->kb->code[prog->code];
    if (prog->len <= 2u) {
        /* a verified program this short is one operand, or its NOT (AND
         * and OR take two): most triggering conditions are */
        const rb_q15_t v = operand(eng, code[0]);
        return prog->len == 2u ? (rb_q15_t)(RB_Q15_ONE - v) : v;
    }
    if (prog->len == 3u && RB_OP_CODE(code[2]) != RB_OP_NOT) {
        /* verified and three long, with no NOT at the end: two operands
         * and their AND or OR (NOT takes one operand, so no NOT can come
         * earlier either). The commonest longer condition: "a or b". */
        const rb_q15_t a = operand(eng, code[0]);
        const rb_q15_t b = operand(eng, code[1]);
        return fold2(RB_OP_CODE(code[2]), a, b, tnorm, tconorm);
    }
    return run_postfix(eng, code, prog->len, tnorm, tconorm);
}

rb_status_t rb_program_verify(const rb_kb_t *kb, const rb_program_t *prog)
{
    if ((uint32_t)prog->code + prog->len > kb->n_code || prog->len == 0u) {
        return RB_ERR_KB;
    }
    int32_t sp = 0;
    for (uint16_t pc = 0; pc < prog->len; pc++) {
        uint16_t insn = kb->code[prog->code + pc];
        uint16_t arg = RB_OP_ARG(insn);
        switch (RB_OP_CODE(insn)) {
        case RB_OP_CELL:
            if (arg >= kb->n_cells) {
                return RB_ERR_KB;
            }
            sp++;
            break;
        case RB_OP_CONST:
            sp++;
            break;
        case RB_OP_NOT:
            if (sp < 1) {
                return RB_ERR_KB;
            }
            break;
        case RB_OP_AND:
        case RB_OP_OR:
            if (arg < 2u || sp < (int32_t)arg) {
                return RB_ERR_KB;
            }
            sp -= (int32_t)arg - 1;
            break;
        default:
            return RB_ERR_KB;
        }
        if (sp > RB_CFG_MAX_STACK) {
            return RB_ERR_IMG_MAX_STACK; /* with a stack of its own depth it may be fine */
        }
    }
    return sp == 1 ? RB_OK : RB_ERR_KB;
}
