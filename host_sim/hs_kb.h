/*
 * hs_kb.h - the knowledge base robutt-sim runs, as the host sees it.
 *
 * One path: the knowledge always comes from a knowledge image bound with
 * rb_kb_bind (docs/knowledge-image.md): the compiled-in default's image
 * (rb_kb_default_image), or the one `--kb FILE.rbk|KB_DIR` names (a folder
 * is packed first by robutt-gen, hs_kbload.c). The names of the classes,
 * outputs and behaviours come from the image's names section, so that a
 * base the simulator was not built with prints its own names.
 *
 * Also: the conversion of a host snapshot into the engine's rb_snapshot_t,
 * and the safe-stop output.
 */
#ifndef HS_KB_H
#define HS_KB_H

#include "hs_env.h"
#include "rb_engine.h"
#include "rb_kb_image.h"

/* The bound knowledge: the default until hs_kb_use() binds another. The
 * default is bound on first use; a default that does not bind (a broken
 * build) gives a zeroed image, which rb_engine_init refuses. */
const rb_kb_image_t *hs_kb_image(void);

/* The tables (for rb_engine_init) and the robot of hs_kb_image(). */
const rb_kb_t *hs_kb_tables(void);
const rb_robot_t *hs_kb_robot(void);

/* Bind image[0, len) (which must stay valid and unchanged, 8-aligned) in
 * place of the default; what = the file name for messages. RB_OK, or the
 * rb_kb_bind refusal with `what: error: ...` printed (also when the image
 * has no robot description: RB_ERR_IMG_ROBOT). */
rb_status_t hs_kb_use(const uint8_t *image, uint32_t len, const char *what);

/* The fingerprint as 64 hex digits (the image header's hash). */
const char *hs_kb_fingerprint(void);

/* Names of the bound knowledge (from its image; binding the default
 * first if nothing is bound yet). */
#define hs_kb_class_names (hs_kb_names()->cls)
#define hs_kb_out_names (hs_kb_names()->output)
#define hs_kb_behaviour_names (hs_kb_names()->behaviour)
#define hs_kb_set_names (hs_kb_names()->set) /* input sets, by rb_kb_t.mfs index */
#define hs_kb_classes (*hs_kb_class_set())
const hs_classes_t *hs_kb_class_set(void);
const rb_kb_names_t *hs_kb_names(void);

/* Copy a host snapshot into the engine's (the paper's "memory lists").
 * RB_ERR_TOO_MANY_OBJECTS, RB_ERR_BAD_CLASS. */
rb_status_t hs_kb_snapshot(const hs_env_t *env, uint32_t seq, rb_snapshot_t *snap);

/* Every output at its KB default, every behaviour off: the safe stop. */
void hs_kb_safe_output(rb_output_t *out);

/* The motion roles (rb_kb_t.role_speed, role_direction, role_rotation)
 * are output indices of the bound base: hs_kb_role(out, role_speed) is
 * the crisp speed, Q4; 0 for a role the base has not (RB_NO_ROLE).
 * hs_kb_role_set writes one (nothing for a role the base has not). */
int32_t hs_kb_role(const rb_output_t *out, uint8_t role);
void hs_kb_role_set(rb_output_t *out, uint8_t role, int32_t value);

#endif /* HS_KB_H */
