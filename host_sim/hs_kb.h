/*
 * hs_kb.h - the generated knowledge base as the host sees it: names of the
 * classes, outputs, behaviours and input sets (from robutt_kb.h), the conversion of a
 * host snapshot into the engine's rb_snapshot_t, and the safe-stop output.
 */
#ifndef HS_KB_H
#define HS_KB_H

#include "hs_env.h"
#include "rb_engine.h"

extern const char *const hs_kb_class_names[RB_KB_N_CLASSES];
extern const char *const hs_kb_out_names[RB_KB_N_OUTPUTS];
extern const char *const hs_kb_behaviour_names[RB_KB_N_BEHAVIOURS];
extern const char *const hs_kb_set_names[RB_KB_N_MFS]; /* input sets, by rb_kb_t.mfs index */
extern const hs_classes_t hs_kb_classes;

/* Copy a host snapshot into the engine's (the paper's "memory lists").
 * RB_ERR_TOO_MANY_OBJECTS, RB_ERR_BAD_CLASS. */
rb_status_t hs_kb_snapshot(const hs_env_t *env, uint32_t seq, rb_snapshot_t *snap);

/* Every output at its KB default, every behaviour off: the safe stop. */
void hs_kb_safe_output(rb_output_t *out);

/* The motion roles RB_KB_ROLE_SPEED / _DIRECTION / _ROTATION are output
 * indices: out->value[RB_KB_ROLE_SPEED] is the crisp speed, Q4. */

#endif /* HS_KB_H */
