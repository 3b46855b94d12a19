/*
 * rb_kb_image.h - a compiled knowledge base as one binary image, bound at
 * run time (docs/knowledge-image.md is the byte-by-byte specification).
 *
 * `robutt-gen pack KB_DIR -o FILE.rbk` writes the image; the build places
 * the default base's image in flash (rb_kb_default_image, generated into
 * build/); a downloaded image lives in a flash slot. rb_kb_bind() checks an
 * image and points an rb_kb_t into it: zero-copy, the sections are arrays
 * of the very records of rb_kb_format.h and rb_robot.h, so the step reads
 * the same tables through the same pointers whichever way they came.
 *
 * bind reads nothing outside [image, image + length): every offset and
 * count is checked, with 64-bit sums, before anything is read through it,
 * and then the engine's own table checks (rb_engine_check_kb) run on the
 * bound tables. No heap, no recursion, bounded loops (by length).
 */
#ifndef RB_KB_IMAGE_H
#define RB_KB_IMAGE_H

#include <stdint.h>
#include "rb_engine.h"
#include "rb_kb_format.h"
#include "rb_robot.h"
#include "rb_status.h"

#define RB_KB_IMAGE_MAGIC 0x494B4252u   /* "RBKI" as bytes 52 42 4B 49 */
#define RB_KB_IMAGE_VERSION 1u          /* of the container: header, section table */
#define RB_KB_IMAGE_ALIGN 8u            /* image start and every section offset */
#define RB_KB_IMAGE_NAME_LEN 32u        /* header name field, NUL-padded */
#define RB_KB_IMAGE_HASH_LEN 32u        /* the full sha256 fingerprint */
#define RB_KB_IMAGE_CRC_FROM 16u        /* the CRC covers [16, length) */

/* The header, at offset 0 (96 bytes, little-endian). */
typedef struct {
    uint32_t magic;          /* RB_KB_IMAGE_MAGIC */
    uint16_t version;        /* RB_KB_IMAGE_VERSION */
    uint16_t header_size;    /* sizeof(rb_kb_image_header_t) */
    uint32_t length;         /* of the whole image, bytes */
    uint32_t crc32;          /* CRC-32 (IEEE 802.3, reflected 0xEDB88320) of [16, length) */
    uint32_t kb_format;      /* RB_KB_FORMAT_VERSION of the records */
    uint32_t robot_format;   /* RB_ROBOT_FORMAT_VERSION of the robot section */
    uint32_t fingerprint;    /* low 32 bits of the sha256 fingerprint (rb_kb_t.fingerprint) */
    uint16_t n_sections;     /* entries of the section table that follows the header */
    uint16_t section_size;   /* sizeof(rb_kb_image_section_t) */
    uint8_t hash[RB_KB_IMAGE_HASH_LEN]; /* the sha256 fingerprint, as bytes */
    char name[RB_KB_IMAGE_NAME_LEN];    /* KB name, ASCII, NUL-padded (no NUL at 32 bytes) */
} rb_kb_image_header_t;

/* One section table entry (16 bytes). */
typedef struct {
    uint16_t id;             /* RB_KB_SEC_* */
    uint16_t record_size;    /* sizeof the section's C record */
    uint32_t offset;         /* from the image start, a multiple of 8 */
    uint32_t count;          /* records */
    uint32_t reserved;       /* 0 */
} rb_kb_image_section_t;

/* The KB's scalar parameters (section RB_KB_SEC_PARAMS, one record). */
typedef struct {
    uint8_t tnorm, tconorm, desirability, arbitration;
    rb_q15_t min_activation;
    uint8_t role_speed, role_direction, role_rotation;
    uint8_t reserved;
    uint16_t max_objects;
} rb_kb_image_params_t;

/*
 * The sections, in the order they must appear (ids ascending, each once):
 *   X(id, name, record type, least count)
 * One more table is one line here and one in generator/robutt_gen/image.py.
 * The array sections' pointers go to the rb_kb_t member of the same name.
 */
#define RB_KB_IMAGE_ARRAYS(X)                 \
    X(16, invars, rb_invar_t, 1)              \
    X(17, knots, int32_t, 2)                  \
    X(18, masks, uint64_t, 1)                 \
    X(19, buckets, uint8_t, 1)                \
    X(20, rsets, rb_rset_t, 1)                \
    X(21, mfs, rb_mf_t, 1)                    \
    X(22, mf_points, rb_q15_t, 1)             \
    X(23, classes, rb_class_t, 1)             \
    X(24, cells, rb_cell_t, 1)                \
    X(25, grid, uint16_t, 1)                  \
    X(26, code, uint16_t, 1)                  \
    X(27, rules, rb_rule_t, 1)                \
    X(28, guard_first, uint16_t, 2)           \
    X(29, guarded, rb_guarded_t, 1)           \
    X(30, unguarded, uint32_t, 1)             \
    X(31, cons, uint16_t, 1)                  \
    X(32, behaviours, rb_behaviour_t, 1)      \
    X(33, outvars, rb_outvar_t, 1)            \
    X(34, outsets, rb_outset_t, 1)            \
    X(35, steps, rb_map_step_t, 0)

/* The other sections: parameters, robot (0 or 1 record), host names and
 * rules.xml lines (read by robutt-sim, not by the engine). */
#define RB_KB_SEC_PARAMS 1u
#define RB_KB_SEC_ROBOT 2u
#define RB_KB_SEC_NAMES 3u
#define RB_KB_SEC_RULE_LINES 4u

/*
 * Names (section RB_KB_SEC_NAMES, bytes): NUL-terminated UTF-8 strings,
 * one after the other, in this order: the robot's name (empty without a
 * robot), the rules file name, the classes, the input variables, the
 * outputs, the outputs' units, the behaviours, the input sets (by
 * rb_kb_t.mfs index, their names within their variables). Nothing may follow.
 */
typedef struct {
    const char *robot;
    const char *rules_file;
    const char *cls[RB_CFG_MAX_CLASSES];     /* the first n_classes, and so on */
    const char *input[RB_CFG_MAX_INVARS];
    const char *output[RB_CFG_MAX_OUTPUTS];
    const char *unit[RB_CFG_MAX_OUTPUTS];
    const char *behaviour[RB_CFG_MAX_BEHAVIOURS];
    const char *set[RB_CFG_MAX_SETS];        /* input sets, by rb_kb_t.mfs index */
} rb_kb_names_t;

/* A bound image. Every pointer points into the image, which must outlive
 * it and not change. */
typedef struct {
    rb_kb_t kb;                       /* the tables, for rb_engine_init */
    const rb_robot_t *robot;          /* NULL when the image has no robot */
    const rb_kb_image_header_t *header;
    uint32_t fingerprint;             /* = kb.fingerprint = header->fingerprint */
    char name[RB_KB_IMAGE_NAME_LEN + 1u]; /* KB name, NUL-terminated */
    const char *names_sec;            /* the names section (rb_kb_image_names) */
    uint32_t names_len;
    const uint32_t *rule_lines;       /* rules.xml line of each rule */
} rb_kb_image_t;

/* The compiled-in default: the build's knowledge base packed into flash
 * (generated build/gen/robutt_kb_image.c, 8-aligned). */
extern const uint8_t rb_kb_default_image[];
extern const uint32_t rb_kb_default_image_len;

/*
 * Check image[0, length) and bind out to it. length may exceed the
 * image's own (a flash slot): the bytes past header->length are ignored.
 * RB_OK, or one refusal: RB_ERR_NULL, RB_ERR_IMG_ALIGN (image or a section
 * not 8-aligned), RB_ERR_IMG_TRUNCATED, RB_ERR_IMG_MAGIC,
 * RB_ERR_IMG_VERSION, RB_ERR_IMG_LENGTH, RB_ERR_IMG_CRC,
 * RB_ERR_IMG_KB_FORMAT, RB_ERR_IMG_FINGERPRINT, RB_ERR_IMG_SECTIONS, RB_ERR_IMG_RECORD,
 * RB_ERR_IMG_RANGE, RB_ERR_IMG_COUNT, RB_ERR_IMG_NAMES, RB_ERR_IMG_ROBOT,
 * RB_ERR_IMG_TABLES, or an RB_ERR_IMG_MAX_* (a base larger than this
 * runtime's maxima, rb_config.h: which count). Any base within the maxima
 * binds, of whatever shape. On a refusal *out is zeroed (its kb fails
 * rb_engine_init).
 */
rb_status_t rb_kb_bind(const uint8_t *image, uint32_t length, rb_kb_image_t *out);

/* 1 when a and b describe the same robot: their robot sections are equal
 * byte for byte except the fingerprint (which names the knowledge), or
 * both have none. 0 otherwise or on NULL. */
uint8_t rb_kb_image_same_robot(const rb_kb_image_t *a, const rb_kb_image_t *b);

/* The names of a bound image (pointers into it), for tools that print
 * them: bind has checked the section but keeps no pointers, so that the
 * board, which prints nothing, spends no RAM on them. RB_OK, RB_ERR_NULL
 * (nothing bound), RB_ERR_IMG_NAMES (cannot happen after a bind). */
rb_status_t rb_kb_image_names(const rb_kb_image_t *img, rb_kb_names_t *names);

/* CRC-32 as the header's (reflected 0xEDB88320, init and final xor
 * 0xFFFFFFFF; "123456789" gives 0xCBF43926). crc is the value so far (0 to
 * start), so a long image can be summed in pieces. */
uint32_t rb_kb_image_crc32(uint32_t crc, const uint8_t *data, uint32_t n);

/* One line of text for a status from rb_kb_bind ("bad magic ..."),
 * for tools' "FILE: error: ..." messages; never NULL. */
const char *rb_kb_image_strerror(rb_status_t st);

#endif /* RB_KB_IMAGE_H */
