/* hs_canlog.c - see hs_canlog.h. */
#include "hs_canlog.h"

#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <string.h>

#include "hs_diag.h"
#include "hs_files.h"

static const char k_hex[] = "0123456789ABCDEF";

rb_status_t hs_canlog_format(const hs_canlog_rec_t *rec, char *buf, size_t size)
{
    if (rec == NULL || buf == NULL)
        return RB_ERR_NULL;
    const rb_can_frame_t *f = &rec->frame;
    if (f->dlc > 8u || size < HS_CANLOG_LINE_MAX)
        return RB_ERR_ARG;
    int eff = (f->flags & (RB_CAN_FLAG_EFF | RB_CAN_FLAG_ERR)) != 0u;
    uint32_t id = f->id;
    if (f->flags & RB_CAN_FLAG_ERR)
        id = (id & 0x1FFFFFFFu) | HS_CAN_ERR_FLAG;
    else if ((eff && id > 0x1FFFFFFFu) || (!eff && id > 0x7FFu))
        return RB_ERR_ARG;
    uint64_t sec = rec->t_us / 1000000u, usec = rec->t_us % 1000000u;
    int n = snprintf(buf, size, eff ? "(%010" PRIu64 ".%06" PRIu64 ") %s %08" PRIX32 "#"
                                    : "(%010" PRIu64 ".%06" PRIu64 ") %s %03" PRIX32 "#",
                     sec, usec, rec->iface, id);
    if (n < 0 || (size_t)n + 20u > size)
        return RB_ERR_ARG;
    size_t p = (size_t)n;
    if (f->flags & RB_CAN_FLAG_RTR) {
        buf[p++] = 'R';
        if (f->dlc > 0u)
            buf[p++] = k_hex[f->dlc];
    } else {
        for (uint8_t i = 0; i < f->dlc; i++) {
            buf[p++] = k_hex[f->data[i] >> 4];
            buf[p++] = k_hex[f->data[i] & 0x0Fu];
        }
    }
    buf[p] = '\0';
    return RB_OK;
}

static int hexval(char c)
{
    if (c >= '0' && c <= '9')
        return c - '0';
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    if (c >= 'A' && c <= 'F')
        return c - 'A' + 10;
    return -1;
}

int hs_canlog_parse(const char *line, hs_canlog_rec_t *rec, const char **why)
{
    const char *p = line;
    memset(rec, 0, sizeof *rec);
    if (*p != '(') {
        *why = "expected '(seconds.microseconds)' at the start of the line";
        return -1;
    }
    p++;
    uint64_t sec = 0, usec = 0;
    int nd = 0;
    while (isdigit((unsigned char)*p)) {
        if (nd >= 12) {
            *why = "time stamp is too large";
            return -1;
        }
        sec = sec * 10u + (uint64_t)(*p - '0');
        p++;
        nd++;
    }
    if (nd == 0 || *p != '.') {
        *why = "bad time stamp (expected seconds.microseconds)";
        return -1;
    }
    p++;
    nd = 0;
    while (isdigit((unsigned char)*p)) {
        if (nd >= 6) {
            *why = "bad time stamp (more than 6 digits after the point)";
            return -1;
        }
        usec = usec * 10u + (uint64_t)(*p - '0');
        p++;
        nd++;
    }
    if (nd != 6 || *p != ')') {
        *why = "bad time stamp (expected 6 digits of microseconds and ')')";
        return -1;
    }
    p++;
    if (*p != ' ') {
        *why = "expected a space after the time stamp";
        return -1;
    }
    p++;
    size_t il = 0;
    while (*p != '\0' && *p != ' ' && *p != '\t' && *p != '\n') {
        if (il + 1u >= HS_CANLOG_IFACE_MAX) {
            *why = "interface name is too long";
            return -1;
        }
        rec->iface[il++] = *p++;
    }
    if (il == 0u || *p != ' ') {
        *why = "expected an interface name and a space";
        return -1;
    }
    p++;
    uint32_t id = 0;
    int idn = 0;
    while (hexval(*p) >= 0) {
        if (idn >= 8) {
            *why = "identifier has more than 8 hex digits";
            return -1;
        }
        id = (id << 4) | (uint32_t)hexval(*p);
        p++;
        idn++;
    }
    if (*p != '#' || (idn != 3 && idn != 8)) {
        *why = "expected a 3- or 8-digit hex identifier and '#'";
        return -1;
    }
    p++;
    if (*p == '#') {
        *why = "CAN FD frames are not supported";
        return -1;
    }
    rb_can_frame_t *f = &rec->frame;
    if (idn == 8) {
        if (id & HS_CAN_ERR_FLAG) {
            f->flags |= RB_CAN_FLAG_ERR;
            id &= ~HS_CAN_ERR_FLAG;
        } else {
            f->flags |= RB_CAN_FLAG_EFF;
        }
        if (id > 0x1FFFFFFFu) {
            *why = "29-bit identifier out of range";
            return -1;
        }
    } else if (id > 0x7FFu) {
        *why = "11-bit identifier above 7FF";
        return -1;
    }
    f->id = id;
    if (*p == 'R' || *p == 'r') {
        f->flags |= RB_CAN_FLAG_RTR;
        p++;
        if (hexval(*p) >= 0) {
            int d = hexval(*p);
            if (d > 8) {
                *why = "remote frame DLC above 8";
                return -1;
            }
            f->dlc = (uint8_t)d;
            p++;
        }
    } else {
        uint8_t n = 0;
        for (int guard = 0; guard < 32; guard++) {
            if (*p == '.') {
                p++;
                continue;
            }
            int hi = hexval(*p);
            if (hi < 0)
                break;
            int lo = hexval(p[1]);
            if (lo < 0) {
                *why = "odd number of hex digits in the data";
                return -1;
            }
            if (n >= 8u) {
                *why = "more than 8 data bytes";
                return -1;
            }
            f->data[n++] = (uint8_t)((hi << 4) | lo);
            p += 2;
        }
        f->dlc = n;
    }
    while (*p == ' ' || *p == '\t')
        p++;
    if (*p == '\r')
        p++;
    if (*p == '\n')
        p++;
    if (*p != '\0') {
        *why = "unexpected text after the frame";
        return -1;
    }
    rec->t_us = sec * 1000000u + usec;
    return 0;
}

/* ---- writer port ---------------------------------------------------- */

static void log_rec(hs_canlog_writer_t *w, const rb_can_frame_t *frame)
{
    hs_canlog_rec_t rec;
    char line[HS_CANLOG_LINE_MAX];
    rec.t_us = *w->now_us;
    (void)snprintf(rec.iface, sizeof rec.iface, "%s", w->iface);
    rec.frame = *frame;
    rb_status_t st = hs_canlog_format(&rec, line, sizeof line);
    if (st != RB_OK) {
        if (w->last_error == RB_OK)
            w->last_error = st;
        return;
    }
    if (fprintf(w->f, "%s\n", line) < 0 && w->last_error == RB_OK)
        w->last_error = RB_ERR_IO;
    w->n_logged++;
}

static rb_status_t writer_send(void *ctx, const rb_can_frame_t *frame)
{
    hs_canlog_writer_t *w = ctx;
    if (frame == NULL)
        return RB_ERR_NULL;
    if (frame->dlc > 8u)
        return RB_ERR_ARG;
    if (w->inner != NULL) {
        rb_status_t st = w->inner->send(w->inner->ctx, frame);
        if (st != RB_OK)
            return st; /* not on the bus: not in the log */
    }
    log_rec(w, frame);
    return RB_OK;
}

static rb_status_t writer_recv(void *ctx, rb_can_frame_t *frame)
{
    hs_canlog_writer_t *w = ctx;
    if (w->inner == NULL)
        return RB_NO_DATA;
    rb_status_t st = w->inner->recv(w->inner->ctx, frame);
    if (st == RB_OK && w->log_rx)
        log_rec(w, frame);
    return st;
}

static rb_status_t writer_bus_state(void *ctx, rb_bus_state_t *state)
{
    hs_canlog_writer_t *w = ctx;
    if (state == NULL)
        return RB_ERR_NULL;
    if (w->inner != NULL && w->inner->bus_state != NULL)
        return w->inner->bus_state(w->inner->ctx, state);
    *state = RB_BUS_ACTIVE;
    return RB_OK;
}

static rb_status_t writer_recover(void *ctx)
{
    hs_canlog_writer_t *w = ctx;
    if (w->inner != NULL && w->inner->recover != NULL)
        return w->inner->recover(w->inner->ctx);
    return RB_OK;
}

rb_status_t hs_canlog_writer_init(hs_canlog_writer_t *w, FILE *f, const char *iface,
                                  const uint64_t *now_us, const rb_can_port_t *inner,
                                  rb_can_port_t *port)
{
    if (w == NULL || f == NULL || iface == NULL || now_us == NULL || port == NULL)
        return RB_ERR_NULL;
    if (strlen(iface) == 0u || strlen(iface) >= HS_CANLOG_IFACE_MAX)
        return RB_ERR_ARG;
    memset(w, 0, sizeof *w);
    w->f = f;
    w->iface = iface;
    w->now_us = now_us;
    w->inner = inner;
    w->last_error = RB_OK;
    port->ctx = w;
    port->send = writer_send;
    port->recv = writer_recv;
    port->bus_state = writer_bus_state;
    port->recover = writer_recover;
    return RB_OK;
}

/* ---- reader port ---------------------------------------------------- */

#define HS_CANLOG_MAX_SKIP 1000000u /* lines scanned per call at most */

/* One line of the log without its '\n' (and '\r'), at most
 * HS_CANLOG_IN_MAX characters kept. Returns 0 at the end of the file with
 * nothing read. *too_long: the line had more characters (the rest is read
 * and dropped, so the next call starts on the next line); *nul: it holds a
 * NUL byte. Bounded by the file's size (the reader only opens regular files). */
static int read_line(FILE *f, char *buf, size_t *len, int *too_long, int *nul)
{
    size_t n = 0;
    int c, any = 0;
    *too_long = 0;
    *nul = 0;
    while ((c = fgetc(f)) != EOF) {
        any = 1;
        if (c == '\n')
            break;
        if (c == '\0')
            *nul = 1;
        if (n < HS_CANLOG_IN_MAX)
            buf[n++] = (char)c;
        else
            *too_long = 1;
    }
    if (n > 0u && buf[n - 1u] == '\r' && !*too_long)
        n--;
    buf[n] = '\0';
    *len = n;
    return any;
}

/* Load the next good frame into r->next. */
static void reader_fill(hs_canlog_reader_t *r)
{
    static char line[HS_CANLOG_IN_MAX + 1u];
    for (uint32_t guard = 0; !r->have_next && !r->at_end && guard < HS_CANLOG_MAX_SKIP; guard++) {
        size_t len = 0;
        int too_long = 0, nul = 0;
        if (!read_line(r->f, line, &len, &too_long, &nul)) {
            if (ferror(r->f)) {
                hs_diag_error(r->path, r->line + 1u, "read error");
                r->n_errors++;
            }
            r->at_end = 1;
            return;
        }
        r->line++;
        if (too_long) {
            hs_diag_error(r->path, r->line, "line is too long (more than %u characters)",
                          (unsigned)HS_CANLOG_IN_MAX);
            r->n_errors++;
            continue;
        }
        if (nul) {
            hs_diag_error(r->path, r->line, "line holds a NUL byte (not a text log)");
            r->n_errors++;
            continue;
        }
        const char *s = line;
        while (*s == ' ' || *s == '\t')
            s++;
        if (*s == '\0' || *s == '#')
            continue; /* blank lines and comments */
        const char *why = NULL;
        if (hs_canlog_parse(line, &r->next, &why) != 0) {
            hs_diag_error(r->path, r->line, "%s", why);
            r->n_errors++;
            continue;
        }
        if (r->keep != NULL && !r->keep(r->keep_ctx, &r->next.frame))
            continue;
        r->have_next = 1;
    }
}

static rb_status_t reader_recv(void *ctx, rb_can_frame_t *frame)
{
    hs_canlog_reader_t *r = ctx;
    if (frame == NULL)
        return RB_ERR_NULL;
    reader_fill(r);
    if (!r->have_next || r->next.t_us > *r->now_us)
        return RB_NO_DATA;
    *frame = r->next.frame;
    r->have_next = 0;
    r->n_frames++;
    return RB_OK;
}

static rb_status_t reader_send(void *ctx, const rb_can_frame_t *frame)
{
    hs_canlog_reader_t *r = ctx;
    if (frame == NULL)
        return RB_ERR_NULL;
    r->n_sent++;
    return RB_OK;
}

static rb_status_t reader_bus_state(void *ctx, rb_bus_state_t *state)
{
    (void)ctx;
    if (state == NULL)
        return RB_ERR_NULL;
    *state = RB_BUS_ACTIVE;
    return RB_OK;
}

rb_status_t hs_canlog_reader_open(hs_canlog_reader_t *r, const char *path,
                                  const uint64_t *now_us, rb_can_port_t *port)
{
    if (r == NULL || path == NULL || now_us == NULL || port == NULL)
        return RB_ERR_NULL;
    memset(r, 0, sizeof *r);
    r->f = hs_open_input(path); /* a device or FIFO (/dev/zero) would never end */
    if (r->f == NULL)
        return RB_ERR_IO;
    r->path = path;
    r->now_us = now_us;
    port->ctx = r;
    port->send = reader_send;
    port->recv = reader_recv;
    port->bus_state = reader_bus_state;
    port->recover = NULL;
    return RB_OK;
}

void hs_canlog_reader_close(hs_canlog_reader_t *r)
{
    if (r != NULL && r->f != NULL) {
        fclose(r->f);
        r->f = NULL;
    }
}

rb_status_t hs_canlog_reader_peek(hs_canlog_reader_t *r, uint64_t *t_us)
{
    if (r == NULL || t_us == NULL)
        return RB_ERR_NULL;
    reader_fill(r);
    if (!r->have_next)
        return RB_NO_DATA;
    *t_us = r->next.t_us;
    return RB_OK;
}
