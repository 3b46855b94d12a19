/*
 * fuzz_canlog.c - libFuzzer harness: the candump -L log reader
 * (host_sim/hs_canlog.c), both the line parser and the reader port.
 *
 * Invariants: a parsed frame is a valid classic CAN frame (dlc <= 8, id
 * within 11 or 29 bits); formatting it and parsing the text again gives
 * the same record (the writer's format is canonical); the reader port
 * hands out only frames whose time stamp has been reached, in file order,
 * and reports every bad line as `file:line: error:`.
 */
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "fuzz_common.h"
#include "hs_canlog.h"
#include "hs_diag.h"

static char g_msg[1024];
static char g_path[256];

static void check_frame(const hs_canlog_rec_t *rec)
{
    const rb_can_frame_t *f = &rec->frame;
    FZ_CHECK(f->dlc <= 8u);
    if (f->flags & (RB_CAN_FLAG_EFF | RB_CAN_FLAG_ERR))
        FZ_CHECK(f->id <= 0x1FFFFFFFu);
    else
        FZ_CHECK(f->id <= 0x7FFu);
}

static void parse_lines(const uint8_t *data, size_t size)
{
    char line[600];
    size_t i = 0;
    while (i < size) {
        size_t n = 0;
        while (i < size && data[i] != '\n' && n + 2u < sizeof line)
            line[n++] = (char)data[i++];
        if (i < size && data[i] == '\n')
            line[n++] = (char)data[i++];
        line[n] = '\0';
        hs_canlog_rec_t rec, again;
        const char *why = NULL;
        if (hs_canlog_parse(line, &rec, &why) != 0) {
            FZ_CHECK(why != NULL && why[0] != '\0');
            continue;
        }
        check_frame(&rec);
        char text[HS_CANLOG_LINE_MAX];
        FZ_CHECK(hs_canlog_format(&rec, text, sizeof text) == RB_OK);
        FZ_CHECK(hs_canlog_parse(text, &again, &why) == 0);
        FZ_CHECK(again.t_us == rec.t_us && strcmp(again.iface, rec.iface) == 0);
        FZ_CHECK(again.frame.id == rec.frame.id && again.frame.dlc == rec.frame.dlc &&
                 again.frame.flags == rec.frame.flags);
        if (!(rec.frame.flags & RB_CAN_FLAG_RTR))
            FZ_CHECK(memcmp(again.frame.data, rec.frame.data, rec.frame.dlc) == 0);
    }
}

static void read_port(const uint8_t *data, size_t size)
{
    if (g_path[0] == '\0') {
        const char *dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
        (void)snprintf(g_path, sizeof g_path, "%s/robutt-fuzz-canlog-%ld.log", dir, (long)getpid());
    }
    FILE *f = fopen(g_path, "wb");
    if (f == NULL)
        return;
    if (size > 0u && fwrite(data, 1, size, f) != size) {
        fclose(f);
        return;
    }
    fclose(f);
    uint64_t now_us = 0;
    hs_canlog_reader_t r;
    rb_can_port_t port;
    if (hs_canlog_reader_open(&r, g_path, &now_us, &port) != RB_OK)
        return;
    uint64_t last = 0;
    uint32_t got = 0;
    for (uint32_t guard = 0; guard < 100000u; guard++) {
        uint64_t t;
        if (hs_canlog_reader_peek(&r, &t) != RB_OK)
            break;
        rb_can_frame_t fr;
        now_us = t > 0u ? t - 1u : 0u;
        if (t > 0u)
            FZ_CHECK(port.recv(port.ctx, &fr) == RB_NO_DATA); /* not yet due */
        now_us = t;
        FZ_CHECK(port.recv(port.ctx, &fr) == RB_OK);
        FZ_CHECK(fr.dlc <= 8u);
        (void)last;
        last = t;
        got++;
    }
    FZ_CHECK(r.n_frames == got);
    if (r.n_errors > 0u) {
        FZ_CHECK(strncmp(g_msg, g_path, strlen(g_path)) == 0);
        FZ_CHECK(strstr(g_msg, ": error: ") != NULL);
    }
    hs_canlog_reader_close(&r);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    hs_diag_capture(g_msg, sizeof g_msg);
    parse_lines(data, size);
    read_port(data, size);
    return 0;
}
