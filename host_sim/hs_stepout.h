/*
 * hs_stepout.h - where the step outputs of `run` and `replay` go (--out,
 * --format, docs/output-format.md):
 *
 *   --out DIR, xml:    DIR/step-NNNNNN.xml, one XML document per step
 *   --out DIR, jsonl:  DIR/step-NNNNNN.json, one JSON object per step
 *   --out -,   xml:    stdout, one document: <outputs kb=".." fingerprint="..">
 *                      holding every step's <output>, closed by hs_stepout_close
 *   --out -,   jsonl:  stdout, JSON Lines: one object a line, one line a step
 */
#ifndef HS_STEPOUT_H
#define HS_STEPOUT_H

#include <stdint.h>

#include "hs_output.h"

#define HS_FORMAT_XML 0u
#define HS_FORMAT_JSONL 1u

typedef struct {
    const char *out;     /* the folder, "-" (stdout) or NULL (no output) */
    uint8_t format;      /* HS_FORMAT_* */
    uint8_t to_stdout;
    uint8_t started;     /* stdout xml: the root is open */
} hs_stepout_t;

void hs_stepout_init(hs_stepout_t *so, const char *out, uint8_t format);

/* Write one step. RB_ERR_IO once a write failed (the message is printed). */
rb_status_t hs_stepout_write(hs_stepout_t *so, const hs_step_out_t *s);

/* The end of the steps: on stdout in xml, the root's end tag (or an empty
 * root when no step was written). */
rb_status_t hs_stepout_close(hs_stepout_t *so);

#endif /* HS_STEPOUT_H */
