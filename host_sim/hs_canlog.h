/*
 * hs_canlog.h - the candump `-L` log format (can-utils), both ways, and two
 * rb_can_port_t back ends built on it.
 *
 *   (0000000001.000000) can0 201#0F00E8030000
 *   (seconds.micro)     iface id#data        3 hex digits: 11-bit id
 *                                            8 hex digits: 29-bit id
 *   123#R  123#R8       remote frame (DLC printed when not 0)
 *   20000004#...        error frame (CAN_ERR_FLAG bit 29 in an 8-digit id)
 *
 * Data is upper-case hex, two digits a byte, 0..8 bytes; the reader also
 * takes lower case and '.' separators as canplayer does. CAN FD (`##`) is
 * refused. Time stamps are simulated time, never the wall clock, so a log is
 * reproducible byte for byte.
 */
#ifndef HS_CANLOG_H
#define HS_CANLOG_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include "rb_can_port.h"
#include "rb_status.h"

#define HS_CANLOG_IFACE_MAX 16
#define HS_CANLOG_LINE_MAX 128
/* Longest line the reader takes, without its newline (docs/errors.md). */
#define HS_CANLOG_IN_MAX 511u
#define HS_CAN_ERR_FLAG 0x20000000u /* Linux CAN_ERR_FLAG */

typedef struct {
    uint64_t t_us;
    char iface[HS_CANLOG_IFACE_MAX];
    rb_can_frame_t frame;
} hs_canlog_rec_t;

/* Format one record (no newline). RB_ERR_ARG for a bad frame (dlc > 8, id
 * out of range), RB_ERR_NULL. buf >= HS_CANLOG_LINE_MAX. */
rb_status_t hs_canlog_format(const hs_canlog_rec_t *rec, char *buf, size_t size);

/* Parse one line (a trailing newline is allowed). 0 on success; -1 with a
 * reason in *why. */
int hs_canlog_parse(const char *line, hs_canlog_rec_t *rec, const char **why);

/* ---- Writer port: logs every frame sent, then hands it to `inner`
 * (the simulated drives, or NULL for a pure log). recv/bus_state come
 * from inner; with log_rx set the frames received are logged too. */
typedef struct {
    FILE *f;
    const char *iface;           /* "can0" */
    const uint64_t *now_us;      /* the simulated clock */
    const rb_can_port_t *inner;  /* may be NULL */
    uint8_t log_rx;
    uint32_t n_logged;
    rb_status_t last_error;      /* first write error, RB_OK if none */
} hs_canlog_writer_t;

rb_status_t hs_canlog_writer_init(hs_canlog_writer_t *w, FILE *f, const char *iface,
                                  const uint64_t *now_us, const rb_can_port_t *inner,
                                  rb_can_port_t *port);

/* ---- Reader port: replays a log into a receive path. A frame is handed
 * out by recv once the simulated clock has reached its time stamp; send
 * only counts (nothing is on the other side). Lines that fail to parse
 * are reported `file:line: error: ...` and skipped. */
typedef struct {
    FILE *f;
    const char *path;
    const uint64_t *now_us;
    uint32_t line;
    uint8_t have_next;
    uint8_t at_end;
    hs_canlog_rec_t next;
    uint32_t n_frames, n_errors, n_sent;
    /* optional filter: return 0 to skip a frame (e.g. the master's own) */
    int (*keep)(void *keep_ctx, const rb_can_frame_t *frame);
    void *keep_ctx;
} hs_canlog_reader_t;

rb_status_t hs_canlog_reader_open(hs_canlog_reader_t *r, const char *path,
                                  const uint64_t *now_us, rb_can_port_t *port);
void hs_canlog_reader_close(hs_canlog_reader_t *r);

/* Time stamp of the next frame the reader will hand out, RB_NO_DATA at
 * the end of the log. */
rb_status_t hs_canlog_reader_peek(hs_canlog_reader_t *r, uint64_t *t_us);

#endif /* HS_CANLOG_H */
