/*
 * test_canlog.c - the candump -L format both ways (exact strings, checked
 * against what can-utils' candump prints), the writer and reader ports.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "hs_canlog.h"
#include "hs_diag.h"
#include "hs_socketcan.h"

static rb_can_frame_t frame(uint32_t id, uint8_t flags, uint8_t dlc, const char *hex)
{
    rb_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.flags = flags;
    f.dlc = dlc;
    for (uint8_t i = 0; i < dlc && hex != NULL; i++) {
        unsigned v = 0;
        (void)sscanf(hex + 2 * i, "%2x", &v);
        f.data[i] = (uint8_t)v;
    }
    return f;
}

static void fmt(const rb_can_frame_t *f, uint64_t t_us, char *buf)
{
    hs_canlog_rec_t r;
    memset(&r, 0, sizeof r);
    r.t_us = t_us;
    strcpy(r.iface, "can0");
    r.frame = *f;
    assert_int_equal(hs_canlog_format(&r, buf, HS_CANLOG_LINE_MAX), RB_OK);
}

static void formats_like_candump(void **state)
{
    (void)state;
    char b[HS_CANLOG_LINE_MAX];
    rb_can_frame_t f = frame(0x201, 0, 6, "0F00E8030000");
    fmt(&f, 1000000u, b);
    assert_string_equal(b, "(0000000001.000000) can0 201#0F00E8030000");
    f = frame(0x080, 0, 0, NULL); /* SYNC: no data */
    fmt(&f, 1234567u, b);
    assert_string_equal(b, "(0000000001.234567) can0 080#");
    f = frame(0x1E00FF00u, RB_CAN_FLAG_EFF, 2, "ABCD");
    fmt(&f, 0, b);
    assert_string_equal(b, "(0000000000.000000) can0 1E00FF00#ABCD");
    f = frame(0x123, RB_CAN_FLAG_RTR, 0, NULL);
    fmt(&f, 5u, b);
    assert_string_equal(b, "(0000000000.000005) can0 123#R");
    f = frame(0x123, RB_CAN_FLAG_RTR, 8, NULL);
    fmt(&f, 5u, b);
    assert_string_equal(b, "(0000000000.000005) can0 123#R8");
    f = frame(0x4, RB_CAN_FLAG_ERR, 8, "0000000000000000");
    fmt(&f, 0, b);
    assert_string_equal(b, "(0000000000.000000) can0 20000004#0000000000000000");
    /* out of range */
    hs_canlog_rec_t r;
    memset(&r, 0, sizeof r);
    strcpy(r.iface, "can0");
    r.frame = frame(0x800, 0, 0, NULL);
    assert_int_equal(hs_canlog_format(&r, b, sizeof b), RB_ERR_ARG);
    r.frame = frame(0x100, 0, 9, NULL);
    assert_int_equal(hs_canlog_format(&r, b, sizeof b), RB_ERR_ARG);
}

static void parses_and_round_trips(void **state)
{
    (void)state;
    hs_canlog_rec_t r;
    const char *why = NULL;
    assert_int_equal(hs_canlog_parse("(0000000001.000000) can0 201#0F00E8030000\n", &r, &why), 0);
    assert_int_equal(r.t_us, 1000000u);
    assert_string_equal(r.iface, "can0");
    assert_int_equal(r.frame.id, 0x201);
    assert_int_equal(r.frame.dlc, 6);
    assert_int_equal(r.frame.flags, 0);
    assert_int_equal(r.frame.data[2], 0xE8);
    assert_int_equal(r.frame.data[3], 0x03);
    assert_int_equal(hs_canlog_parse("(1700000000.500000) vcan1 1E000100#01.02.03", &r, &why), 0);
    assert_int_equal(r.frame.flags, RB_CAN_FLAG_EFF);
    assert_int_equal(r.frame.dlc, 3);
    assert_int_equal(r.t_us, 1700000000500000u);
    assert_int_equal(hs_canlog_parse("(0.00001) can0 7FF#r", &r, &why), -1); /* 6 digits needed */
    assert_int_equal(hs_canlog_parse("(0000000000.000001) can0 7FF#R", &r, &why), 0);
    assert_int_equal(r.frame.flags, RB_CAN_FLAG_RTR);
    assert_int_equal(hs_canlog_parse("(0000000000.000001) can0 20000040#0000000000000000", &r, &why), 0);
    assert_int_equal(r.frame.flags, RB_CAN_FLAG_ERR);
    assert_int_equal(r.frame.id, 0x40);
    /* every formatted line parses back to the same frame */
    static const char *const lines[] = {
        "(0000000000.010000) can0 000#8101",
        "(0000000000.010000) can0 601#2B17100032000000",
        "(0000000123.456789) can0 1FFFFFFF#0102030405060708",
        "(0000000000.000000) can0 080#",
    };
    for (size_t i = 0; i < sizeof lines / sizeof lines[0]; i++) {
        char b[HS_CANLOG_LINE_MAX];
        assert_int_equal(hs_canlog_parse(lines[i], &r, &why), 0);
        assert_int_equal(hs_canlog_format(&r, b, sizeof b), RB_OK);
        assert_string_equal(b, lines[i]);
    }
}

static void rejects_bad_lines_with_a_reason(void **state)
{
    (void)state;
    static const struct {
        const char *line, *why;
    } bad[] = {
        { "0000000001.000000 can0 201#00", "expected '(seconds.microseconds)' at the start of the line" },
        { "(1.0) can0 201#00", "bad time stamp (expected 6 digits of microseconds and ')')" },
        { "(0000000001.000000)can0 201#00", "expected a space after the time stamp" },
        { "(0000000001.000000) can0 20#00", "expected a 3- or 8-digit hex identifier and '#'" },
        { "(0000000001.000000) can0 800#00", "11-bit identifier above 7FF" },
        { "(0000000001.000000) can0 201##100", "CAN FD frames are not supported" },
        { "(0000000001.000000) can0 201#000", "odd number of hex digits in the data" },
        { "(0000000001.000000) can0 201#000102030405060708", "more than 8 data bytes" },
        { "(0000000001.000000) can0 201#00 extra", "unexpected text after the frame" },
        { "(0000000001.000000) can0 123#R9", "remote frame DLC above 8" },
        { "(0000000001.000000) can0 40000000#00", "29-bit identifier out of range" },
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        hs_canlog_rec_t r;
        const char *why = NULL;
        assert_int_equal(hs_canlog_parse(bad[i].line, &r, &why), -1);
        assert_string_equal(why, bad[i].why);
    }
}

static int g_inner_sent;
static rb_status_t inner_send(void *ctx, const rb_can_frame_t *f)
{
    (void)ctx;
    (void)f;
    g_inner_sent++;
    return g_inner_sent == 2 ? RB_ERR_BUSY : RB_OK;
}
static rb_status_t inner_recv(void *ctx, rb_can_frame_t *f)
{
    (void)ctx;
    *f = frame(0x181, 0, 2, "3706");
    return RB_OK;
}

static void writer_logs_what_reached_the_bus(void **state)
{
    (void)state;
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    assert_non_null(f);
    uint64_t now = 10000u;
    rb_can_port_t inner = { NULL, inner_send, inner_recv, NULL, NULL };
    hs_canlog_writer_t w;
    rb_can_port_t port;
    assert_int_equal(hs_canlog_writer_init(&w, f, "can0", &now, &inner, &port), RB_OK);
    w.log_rx = 1;
    rb_can_frame_t a = frame(0x080, 0, 0, NULL);
    assert_int_equal(port.send(port.ctx, &a), RB_OK);
    now = 20000u;
    assert_int_equal(port.send(port.ctx, &a), RB_ERR_BUSY); /* not on the bus: not logged */
    rb_can_frame_t got;
    assert_int_equal(port.recv(port.ctx, &got), RB_OK);
    rb_bus_state_t bs = RB_BUS_OFF;
    assert_int_equal(port.bus_state(port.ctx, &bs), RB_OK);
    assert_int_equal(bs, RB_BUS_ACTIVE);
    fclose(f);
    assert_string_equal(buf, "(0000000000.010000) can0 080#\n(0000000000.020000) can0 181#3706\n");
    assert_int_equal(w.n_logged, 2);
    free(buf);
}

static void reader_hands_out_frames_at_their_time(void **state)
{
    (void)state;
    const char *path = "build/host-test/reader.log";
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("# comment\n(0000000000.010000) can0 181#3706\n\ngarbage\n(0000000000.030000) can0 701#05\n"
          "(0000000000.030000) can0 080#\n",
          f);
    fclose(f);
    uint64_t now = 0;
    hs_canlog_reader_t r;
    rb_can_port_t port;
    assert_int_equal(hs_canlog_reader_open(&r, path, &now, &port), RB_OK);
    rb_can_frame_t got;
    char msg[256];
    hs_diag_capture(msg, sizeof msg);
    assert_int_equal(port.recv(port.ctx, &got), RB_NO_DATA); /* t = 0 < 10 ms */
    now = 10000u;
    assert_int_equal(port.recv(port.ctx, &got), RB_OK);
    assert_int_equal(got.id, 0x181);
    assert_int_equal(port.recv(port.ctx, &got), RB_NO_DATA); /* garbage skipped, next at 30 ms */
    hs_diag_capture(NULL, 0);
    assert_string_equal(msg, "build/host-test/reader.log:4: error: expected '(seconds.microseconds)' at the start of the line");
    uint64_t t = 0;
    assert_int_equal(hs_canlog_reader_peek(&r, &t), RB_OK);
    assert_int_equal(t, 30000u);
    now = 40000u;
    assert_int_equal(port.recv(port.ctx, &got), RB_OK);
    assert_int_equal(got.id, 0x701);
    r.keep = NULL;
    assert_int_equal(port.recv(port.ctx, &got), RB_OK);
    assert_int_equal(got.id, 0x080);
    assert_int_equal(port.recv(port.ctx, &got), RB_NO_DATA);
    assert_int_equal(hs_canlog_reader_peek(&r, &t), RB_NO_DATA);
    assert_int_equal(r.n_frames, 3);
    assert_int_equal(r.n_errors, 1);
    hs_canlog_reader_close(&r);
}

static void socketcan_fails_cleanly_without_can(void **state)
{
    (void)state;
    /* On a kernel without CAN (this machine) or without the interface, open
     * reports an error and leaves no port behind; never crashes. */
    hs_socketcan_t s;
    rb_can_port_t port;
    memset(&port, 0, sizeof port);
    char msg[256];
    hs_diag_capture(msg, sizeof msg);
    rb_status_t st = hs_socketcan_open(&s, "robutt-no-such0", &port);
    hs_diag_capture(NULL, 0);
    assert_int_equal(st, RB_ERR_IO);
    assert_null(port.send);
    assert_true(strncmp(msg, "robutt-no-such0: error: ", 24) == 0);
    assert_int_equal(hs_socketcan_open(&s, "", &port), RB_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(formats_like_candump),
        cmocka_unit_test(parses_and_round_trips),
        cmocka_unit_test(rejects_bad_lines_with_a_reason),
        cmocka_unit_test(writer_logs_what_reached_the_bus),
        cmocka_unit_test(reader_hands_out_frames_at_their_time),
        cmocka_unit_test(socketcan_fails_cleanly_without_can),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
