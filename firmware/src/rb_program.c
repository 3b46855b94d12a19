/*
 * rb_program.c - antecedent programs: nested AND / OR / NOT compiled by the
 * generator into postfix code (rb_kb_format.h). No recursion: a small
 * fixed stack whose depth the generator proved and init re-checks.
 */
#include "rb_engine_internal.h"
#include "rb_q15.h"

/* A program of any length, on the fixed stack (rb_program_run answers the
 * short ones inline, rb_engine_internal.h). Flattened, so that the
 * operators stay inline in its loop: -Os calls helpers it sees used more
 * than once, about 1,000 instructions a step on the board for a base with
 * long conditions (knowledge/marmot). */
RB_FLATTEN rb_q15_t rb_program_postfix(const rb_engine_t *eng, const uint16_t *code, uint16_t len, uint8_t tnorm,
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
            st[sp++] = rb_program_operand(eng, insn);
            break;
        case RB_OP_NOT:
            st[sp - 1u] = (rb_q15_t)(RB_Q15_ONE - st[sp - 1u]);
            break;
        case RB_OP_AND:
        case RB_OP_OR: {
            uint16_t base = (uint16_t)(sp - arg);
            rb_q15_t v = st[base];
            for (uint32_t j = 1; j < arg; j++) {
                v = RB_OP_CODE(insn) == RB_OP_AND ? rb_q15_tnorm(tnorm, v, st[base + j])
                                                  : rb_q15_tconorm(tconorm, v, st[base + j]);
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
