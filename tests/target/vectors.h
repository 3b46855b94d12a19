/*
 * vectors.h - deterministic environment snapshots for the bit-exact test.
 * The same source is compiled for the host and for the Cortex-M4 image;
 * it uses only 32-bit integer arithmetic (xorshift32), so both produce the
 * same snapshots, and any difference in output is the engine's.
 */
#ifndef RB_TEST_VECTORS_H
#define RB_TEST_VECTORS_H

#include <stdint.h>
#include "rb_engine.h"

/* Vectors 0 .. vec_n_edge()-1 are hand-picked edge cases, the rest random. */
uint32_t vec_n_edge(const rb_kb_t *kb);

/* Fill snapshot number i (any i). */
void vec_make(const rb_kb_t *kb, uint32_t i, rb_snapshot_t *s);

/* The paper's four cases (Table IV): 0 = target alone, 1 = +5 obstacles,
 * 2 = +9 obstacles, 3 = +50 obstacles (clamped to RB_KB_MAX_OBJECTS). */
void vec_paper_case(uint32_t which, rb_snapshot_t *s);

#endif
