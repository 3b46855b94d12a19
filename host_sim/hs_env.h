/*
 * hs_env.h - environment snapshots on the host: the paper's Table I files.
 *
 *   <object>                          one snapshot (Table I), or
 *   <recording> <object t="0.0">...   a sequence of them, t in seconds.
 *
 * Each child of <object> is named after an object class of the knowledge base
 * (<target>, <obstacle>, ...) and holds <name> (optional), <distance> [mm],
 * <heading> [deg, clockwise from the robot's front] and <radius> [mm,
 * optional, default 0, as robutt-gen eval reads it].
 * Values are decimal text, converted to Q4 (value * 16) with range checks
 * (docs/scenario-format.md lists every rule and message).
 *
 * The reader is libexpat, streaming. A problem gives exactly one
 * `file:line: error: ...` per snapshot; the snapshot is then delivered with
 * an error status so that the caller takes its safe path (stop) for that
 * step, and the rest of a recording is still read.
 */
#ifndef HS_ENV_H
#define HS_ENV_H

#include <stddef.h>
#include <stdint.h>
#include "rb_status.h"

#define HS_NAME_MAX 32      /* object name, with its terminator */
#define HS_MAX_OBJECTS 256  /* host bound; the KB's own limit is passed in */
#define HS_MAX_CLASSES 32

typedef struct {
    uint8_t cls;            /* index into the class-name list */
    char name[HS_NAME_MAX];
    int32_t distance;       /* Q4 mm */
    int32_t heading;        /* Q4 deg, as given (not normalised) */
    int32_t radius;         /* Q4 mm */
} hs_obj_t;

typedef struct {
    uint16_t count;
    uint8_t has_t;          /* 1: t came from the `t` attribute */
    const char *file;       /* the file it came from (for messages) */
    uint32_t line;          /* line of the <object> element (0: none) */
    uint32_t index;         /* 0-based position in its file */
    double t;               /* [s] */
    hs_obj_t obj[HS_MAX_OBJECTS];
} hs_env_t;

/* The object classes a file may name, in KB order (RB_KB_CLASS_NAMES), and
 * the KB's object limit (RB_KB_MAX_OBJECTS). */
typedef struct {
    const char *const *names;
    uint16_t n;
    uint16_t max_objects;
} hs_classes_t;

/* One snapshot read. st is RB_OK, or the error already reported (the env is
 * then empty and must not drive the robot). Return 0 to go on, nonzero to
 * stop reading. */
typedef int (*hs_env_cb_t)(void *ctx, const hs_env_t *env, rb_status_t st);

/* Read a file (display name = path). RB_OK if every snapshot was good,
 * RB_ERR_ARG if any error was reported, RB_ERR_IO if it cannot be opened,
 * RB_ERR_STATE if the callback asked to stop. */
rb_status_t hs_env_read_file(const char *path, const hs_classes_t *classes,
                             hs_env_cb_t cb, void *ctx);

/* Same, from memory. */
rb_status_t hs_env_read_buffer(const char *display, const char *buf, size_t len,
                               const hs_classes_t *classes, hs_env_cb_t cb, void *ctx);

/* Read a file, or every *.xml of a folder in name (strcmp) order. */
rb_status_t hs_env_read_path(const char *path, const hs_classes_t *classes,
                             hs_env_cb_t cb, void *ctx);

/* Strict decimal number: [+-]digits[.digits][e[+-]digits], finite.
 * Returns 0 and *out, or -1 with a reason in *why ("not a number", ...). */
int hs_parse_decimal(const char *text, double *out, const char **why);

#endif /* HS_ENV_H */
