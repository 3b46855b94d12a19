/*
 * hs_files.h - how robutt-sim opens files, so that bad paths never hang it
 * and a failed run never destroys or half-writes a file.
 *
 *  - inputs must be regular files: a directory reads "is a directory", a
 *    device or FIFO (/dev/zero, /dev/urandom, a pipe) "is not a regular
 *    file", so no read can run forever;
 *  - an output that names an input (or another output) is refused before
 *    anything is opened;
 *  - outputs are written to a temporary file next to the target and renamed
 *    over it only when the whole run succeeded (hs_out_commit): a start-up
 *    failure or a write error leaves the old file, or none, never an empty
 *    or partial one. A target that already exists and is not a regular file
 *    (/dev/full, /dev/stdout, a FIFO) is written in place;
 *  - every write failure is one `file: error: cannot write: ...` message.
 */
#ifndef HS_FILES_H
#define HS_FILES_H

#include <stdio.h>

#include "rb_status.h"

/* fopen(path, "rb") of a regular file, else NULL with the message printed. */
FILE *hs_open_input(const char *path);

/* 0 if path is absent, a regular file or (dirs_ok) a folder; else -1 with
 * "is a directory" / "is not a regular file" printed. */
int hs_check_input(const char *path, int dirs_ok);

/* 1 if a and b name the same existing file (device and inode). */
int hs_same_file(const char *a, const char *b);

typedef struct {
    const char *path;   /* the target */
    char tmp[4096];     /* the temporary next to it; "" when written in place */
    FILE *f;
    int failed;         /* a write failed (message already printed) */
} hs_out_t;

/* Open an output (message printed on failure). */
rb_status_t hs_out_open(hs_out_t *o, const char *path);

/* Flush and close; on success rename the temporary over the target. Any
 * write error gives `path: error: cannot write: ...` and RB_ERR_IO; the
 * temporary is then removed. Safe on an unopened hs_out_t. */
rb_status_t hs_out_commit(hs_out_t *o);

/* Close and remove the temporary (the run failed): the target is untouched. */
void hs_out_abort(hs_out_t *o);

/* Write buf to path through hs_out_open / hs_out_commit. */
rb_status_t hs_write_file(const char *path, const void *buf, size_t len);

/* Flush a stream that is not an hs_out_t (stdout for `--out -`): RB_ERR_IO
 * with `name: error: cannot write: ...` if anything written to it failed. */
rb_status_t hs_flush_stream(FILE *f, const char *name);

#endif /* HS_FILES_H */
