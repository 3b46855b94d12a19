/*
 * test_envlink.c - the perception snapshot protocol (rb_envlink), on the host.
 *
 * Byte layouts are checked against values worked out by hand from the
 * protocol table in rb_envlink.h; the CRC reference value 0x29B1 is the
 * published check value of CRC-16/CCITT-FALSE for "123456789". Built against
 * tests/target/fixture/robutt_kb.h (RB_KB_MAX_OBJECTS = 8).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "rb_envlink.h"

#define STALE_MS 100u

static rb_envlink_rx_t rx;
static rb_snapshot_t snap;
static rb_can_frame_t fr[RB_ENVLINK_MAX_FRAMES];

/* Paper Table I: target T1 and obstacles O1, O2 (Q4 units). */
static void table1(rb_snapshot_t *s, uint32_t seq)
{
    memset(s, 0, sizeof *s);
    s->count = 3;
    s->seq = seq;
    s->obj[0] = (rb_object_t){.cls = 0, .distance = 5608, .heading = 0, .radius = 80};
    s->obj[1] = (rb_object_t){.cls = 1, .distance = 3688, .heading = 48, .radius = 80};
    s->obj[2] = (rb_object_t){.cls = 1, .distance = 2088, .heading = 640, .radius = 80};
}

static uint16_t encode(const rb_snapshot_t *s)
{
    uint16_t n = 0;
    assert_int_equal(rb_envlink_encode(s, NULL, fr, RB_ENVLINK_MAX_FRAMES, &n), RB_OK);
    return n;
}

/* Feed frames[0..n-1]; return the status of the last one. */
static rb_status_t feed(const rb_can_frame_t *f, uint16_t n, uint32_t now)
{
    rb_status_t st = RB_OK;
    for (uint16_t i = 0; i < n; i++) {
        st = rb_envlink_rx_frame(&rx, &f[i], now);
    }
    return st;
}

static int setup(void **state)
{
    (void)state;
    memset(fr, 0, sizeof fr);
    return rb_envlink_rx_init(&rx, STALE_MS) == RB_OK ? 0 : -1;
}

static void crc_matches_published_check_value(void **state)
{
    (void)state;
    uint16_t crc = RB_ENVLINK_CRC_INIT;
    assert_int_equal(rb_envlink_crc16(&crc, (const uint8_t *)"123456789", 9), RB_OK);
    assert_int_equal(crc, 0x29B1);
    /* in two pieces gives the same */
    crc = RB_ENVLINK_CRC_INIT;
    (void)rb_envlink_crc16(&crc, (const uint8_t *)"1234", 4);
    (void)rb_envlink_crc16(&crc, (const uint8_t *)"56789", 5);
    assert_int_equal(crc, 0x29B1);
    assert_int_equal(rb_envlink_crc16(NULL, (const uint8_t *)"1", 1), RB_ERR_NULL);
}

static void encoder_lays_out_frames_as_documented(void **state)
{
    (void)state;
    table1(&snap, 0x01020304u);
    snap.obj[1].heading = -48; /* -3 deg: two's complement 0xFFD0 */
    const uint8_t ids[3] = {7, 1, 2};
    uint16_t n = 0;
    assert_int_equal(rb_envlink_encode(&snap, ids, fr, RB_ENVLINK_MAX_FRAMES, &n), RB_OK);
    assert_int_equal(n, 4);

    /* T1: 350.5 mm = 5608 = 0x0015E8, radius 5 mm = 0x50, heading 0 */
    assert_int_equal(fr[0].id, 0x1E000007u);
    assert_int_equal(fr[0].flags, RB_CAN_FLAG_EFF);
    assert_int_equal(fr[0].dlc, 8);
    const uint8_t d0[8] = {0xE8, 0x15, 0x00, 0x50, 0x00, 0x00, 0x00, 0x00};
    assert_memory_equal(fr[0].data, d0, 8);
    /* O1: index 1, class 1, id 1; 230.5 mm = 3688 = 0x000E68; -3 deg */
    assert_int_equal(fr[1].id, 0x1E010101u);
    const uint8_t d1[8] = {0x68, 0x0E, 0x00, 0x50, 0x00, 0x00, 0xD0, 0xFF};
    assert_memory_equal(fr[1].data, d1, 8);
    /* O2: index 2, class 1, id 2; 130.5 mm = 0x000828; 40 deg = 640 = 0x0280 */
    assert_int_equal(fr[2].id, 0x1E020102u);
    const uint8_t d2[8] = {0x28, 0x08, 0x00, 0x50, 0x00, 0x00, 0x80, 0x02};
    assert_memory_equal(fr[2].data, d2, 8);

    /* end: seq LE, count 3, version 1, CRC over the three frames */
    assert_int_equal(fr[3].id, 0x1EFF0000u);
    assert_int_equal(fr[3].flags, RB_CAN_FLAG_EFF);
    uint16_t crc = RB_ENVLINK_CRC_INIT;
    for (int i = 0; i < 3; i++) {
        const uint8_t idb[4] = {(uint8_t)fr[i].id, (uint8_t)(fr[i].id >> 8),
                                (uint8_t)(fr[i].id >> 16), (uint8_t)(fr[i].id >> 24)};
        (void)rb_envlink_crc16(&crc, idb, 4);
        (void)rb_envlink_crc16(&crc, fr[i].data, 8);
    }
    const uint8_t de[8] = {0x04, 0x03, 0x02, 0x01, 3, 1, (uint8_t)crc, (uint8_t)(crc >> 8)};
    assert_memory_equal(fr[3].data, de, 8);
}

static void encoder_rejects_what_does_not_fit(void **state)
{
    (void)state;
    uint16_t n = 99;
    table1(&snap, 1);
    snap.obj[2].distance = -1;
    assert_int_equal(rb_envlink_encode(&snap, NULL, fr, RB_ENVLINK_MAX_FRAMES, &n), RB_ERR_RANGE);
    assert_int_equal(n, 0);
    table1(&snap, 1);
    snap.obj[0].radius = 0x01000000; /* 25 bits */
    assert_int_equal(rb_envlink_encode(&snap, NULL, fr, RB_ENVLINK_MAX_FRAMES, &n), RB_ERR_RANGE);
    table1(&snap, 1);
    snap.obj[0].radius = 0x00FFFFFF; /* largest that fits */
    snap.obj[1].heading = -32768;
    snap.obj[2].heading = 32767;
    assert_int_equal(rb_envlink_encode(&snap, NULL, fr, RB_ENVLINK_MAX_FRAMES, &n), RB_OK);
    snap.obj[2].heading = 32768;
    assert_int_equal(rb_envlink_encode(&snap, NULL, fr, RB_ENVLINK_MAX_FRAMES, &n), RB_ERR_RANGE);
    table1(&snap, 1);
    assert_int_equal(rb_envlink_encode(&snap, NULL, fr, 3, &n), RB_ERR_ARG); /* needs 4 */
    snap.count = RB_KB_MAX_OBJECTS + 1;
    assert_int_equal(rb_envlink_encode(&snap, NULL, fr, RB_ENVLINK_MAX_FRAMES, &n),
                     RB_ERR_TOO_MANY_OBJECTS);
    assert_int_equal(rb_envlink_encode(NULL, NULL, fr, RB_ENVLINK_MAX_FRAMES, &n), RB_ERR_NULL);
    assert_int_equal(rb_envlink_encode(&snap, NULL, fr, RB_ENVLINK_MAX_FRAMES, NULL), RB_ERR_NULL);
}

static void round_trip_gives_back_the_same_snapshot(void **state)
{
    (void)state;
    table1(&snap, 42);
    snap.obj[0].heading = -11520; /* -720 deg: passed through, not normalised */
    snap.obj[1].radius = 0x00FFFFFF;
    const uint8_t ids[3] = {200, 201, 202};
    uint16_t n = 0;
    assert_int_equal(rb_envlink_encode(&snap, ids, fr, RB_ENVLINK_MAX_FRAMES, &n), RB_OK);
    assert_int_equal(feed(fr, n, 1000), RB_OK);
    assert_int_equal(rx.stats.accepted, 1);
    assert_int_equal(rx.stats.discarded, 0);

    rb_snapshot_t out;
    uint8_t got_ids[RB_KB_MAX_OBJECTS];
    memset(&out, 0xA5, sizeof out);
    assert_int_equal(rb_envlink_rx_take(&rx, 1000, &out, got_ids), RB_OK);
    assert_int_equal(out.count, 3);
    assert_int_equal(out.seq, 42);
    for (int i = 0; i < 3; i++) {
        assert_int_equal(out.obj[i].cls, snap.obj[i].cls);
        assert_int_equal(out.obj[i].distance, snap.obj[i].distance);
        assert_int_equal(out.obj[i].heading, snap.obj[i].heading);
        assert_int_equal(out.obj[i].radius, snap.obj[i].radius);
        assert_int_equal(got_ids[i], ids[i]);
    }
}

static void empty_and_full_snapshots_are_valid(void **state)
{
    (void)state;
    memset(&snap, 0, sizeof snap);
    snap.seq = 1;
    assert_int_equal(encode(&snap), 1); /* end frame only */
    assert_int_equal(feed(fr, 1, 0), RB_OK);
    rb_snapshot_t out;
    assert_int_equal(rb_envlink_rx_take(&rx, 0, &out, NULL), RB_OK);
    assert_int_equal(out.count, 0);

    snap.seq = 2;
    snap.count = RB_KB_MAX_OBJECTS;
    for (int i = 0; i < RB_KB_MAX_OBJECTS; i++) {
        snap.obj[i] = (rb_object_t){.cls = 1, .distance = 16 * (i + 1), .heading = i, .radius = 0};
    }
    assert_int_equal(encode(&snap), RB_KB_MAX_OBJECTS + 1);
    assert_int_equal(feed(fr, RB_KB_MAX_OBJECTS + 1, 5), RB_OK);
    assert_int_equal(rb_envlink_rx_take(&rx, 5, &out, NULL), RB_OK);
    assert_int_equal(out.count, RB_KB_MAX_OBJECTS);
    assert_int_equal(out.obj[RB_KB_MAX_OBJECTS - 1].distance, 16 * RB_KB_MAX_OBJECTS);
    assert_int_equal(rx.stats.accepted, 2);
}

/* Publish Table I as seq 10 at t = 0, the baseline for the discard tests. */
static void publish_baseline(void)
{
    table1(&snap, 10);
    assert_int_equal(feed(fr, encode(&snap), 0), RB_OK);
    assert_int_equal(rx.stats.accepted, 1);
}

static void assert_newest_is_baseline(uint32_t now)
{
    rb_snapshot_t out;
    assert_int_equal(rb_envlink_rx_take(&rx, now, &out, NULL), RB_OK);
    assert_int_equal(out.seq, 10);
    assert_int_equal(out.count, 3);
    assert_int_equal(out.obj[2].distance, 2088);
}

static void missing_object_frame_discards_the_snapshot(void **state)
{
    (void)state;
    publish_baseline();
    table1(&snap, 11);
    snap.obj[2].distance = 1;
    (void)encode(&snap);
    assert_int_equal(rb_envlink_rx_frame(&rx, &fr[0], 10), RB_OK);
    /* fr[1] lost */
    assert_int_equal(rb_envlink_rx_frame(&rx, &fr[2], 10), RB_ERR_STATE);
    assert_int_equal(rb_envlink_rx_frame(&rx, &fr[3], 10), RB_ERR_STATE);
    assert_int_equal(rx.stats.discarded, 1);
    assert_int_equal(rx.stats.bad_order, 1);
    assert_int_equal(rx.stats.accepted, 1);
    assert_newest_is_baseline(10);
}

static void swapped_frames_discard_the_snapshot(void **state)
{
    (void)state;
    publish_baseline();
    table1(&snap, 11);
    (void)encode(&snap);
    const rb_can_frame_t order[4] = {fr[0], fr[2], fr[1], fr[3]};
    assert_int_equal(feed(order, 4, 10), RB_ERR_STATE);
    assert_int_equal(rx.stats.discarded, 1);
    assert_newest_is_baseline(10);
}

static void lost_end_frame_costs_only_that_snapshot(void **state)
{
    (void)state;
    publish_baseline();
    table1(&snap, 11);
    (void)encode(&snap);
    (void)feed(fr, 3, 10); /* objects of seq 11, end frame lost */
    table1(&snap, 12);
    snap.obj[0].distance = 4000;
    assert_int_equal(feed(fr, encode(&snap), 20), RB_OK);
    assert_int_equal(rx.stats.discarded, 1);
    assert_int_equal(rx.stats.accepted, 2);
    rb_snapshot_t out;
    assert_int_equal(rb_envlink_rx_take(&rx, 20, &out, NULL), RB_OK);
    assert_int_equal(out.seq, 12);
    assert_int_equal(out.obj[0].distance, 4000);
}

static void end_frame_must_match_count_crc_and_version(void **state)
{
    (void)state;
    publish_baseline();
    table1(&snap, 11);
    (void)encode(&snap);
    rb_can_frame_t e = fr[3];
    e.data[4] = 2; /* count */
    assert_int_equal(feed(fr, 3, 10), RB_OK);
    assert_int_equal(rb_envlink_rx_frame(&rx, &e, 10), RB_ERR_ARG);
    e = fr[3];
    e.data[5] = 2; /* version */
    (void)feed(fr, 3, 10);
    assert_int_equal(rb_envlink_rx_frame(&rx, &e, 10), RB_ERR_ARG);
    /* one bit flipped in an object (as if a frame from elsewhere slipped in) */
    rb_can_frame_t bad[4] = {fr[0], fr[1], fr[2], fr[3]};
    bad[1].data[0] ^= 0x01u;
    assert_int_equal(feed(bad, 4, 10), RB_ERR_ARG);
    bad[1] = fr[1];
    bad[2].id ^= 0x00000100u; /* class changed */
    assert_int_equal(feed(bad, 4, 10), RB_ERR_ARG);
    assert_int_equal(rx.stats.bad_end, 4);
    assert_int_equal(rx.stats.discarded, 4);
    assert_newest_is_baseline(10);
    /* the untouched frames still go through */
    assert_int_equal(feed(fr, 4, 10), RB_OK);
    assert_int_equal(rx.stats.accepted, 2);
}

static void old_or_repeated_sequence_is_discarded(void **state)
{
    (void)state;
    publish_baseline();
    table1(&snap, 9);
    assert_int_equal(feed(fr, encode(&snap), 10), RB_ERR_STATE);
    table1(&snap, 10);
    assert_int_equal(feed(fr, encode(&snap), 10), RB_ERR_STATE);
    assert_int_equal(rx.stats.old_seq, 2);
    assert_newest_is_baseline(10);
    table1(&snap, 11);
    assert_int_equal(feed(fr, encode(&snap), 10), RB_OK);
}

static void sequence_number_wraps(void **state)
{
    (void)state;
    table1(&snap, 0xFFFFFFFFu);
    assert_int_equal(feed(fr, encode(&snap), 0), RB_OK);
    table1(&snap, 0);
    assert_int_equal(feed(fr, encode(&snap), 10), RB_OK);
    /* 2^31 ahead counts as behind */
    table1(&snap, 0x80000000u);
    assert_int_equal(feed(fr, encode(&snap), 20), RB_ERR_STATE);
    assert_int_equal(rx.stats.accepted, 2);
}

static void staleness_is_judged_with_the_time_passed_in(void **state)
{
    (void)state;
    rb_snapshot_t out;
    assert_int_equal(rb_envlink_rx_take(&rx, 0, &out, NULL), RB_ERR_TIMEOUT); /* none yet */
    assert_int_equal(out.count, 0);
    table1(&snap, 10);
    assert_int_equal(feed(fr, encode(&snap), 500), RB_OK);
    assert_int_equal(rb_envlink_rx_take(&rx, 500 + STALE_MS, &out, NULL), RB_OK);
    assert_int_equal(out.count, 3);
    assert_int_equal(rb_envlink_rx_take(&rx, 500 + STALE_MS + 1, &out, NULL), RB_ERR_TIMEOUT);
    assert_int_equal(out.count, 0); /* an empty world, never the stale one */
}

static void staleness_survives_the_clock_wrap(void **state)
{
    (void)state;
    rb_snapshot_t out;
    table1(&snap, 10);
    assert_int_equal(feed(fr, encode(&snap), 0xFFFFFFF0u), RB_OK);
    assert_int_equal(rb_envlink_rx_take(&rx, 0x00000010u, &out, NULL), RB_OK); /* 32 ms */
    assert_int_equal(rb_envlink_rx_take(&rx, 0x00000060u, &out, NULL), RB_ERR_TIMEOUT); /* 112 */
}

static void restarted_producer_resyncs_after_staleness(void **state)
{
    (void)state;
    table1(&snap, 1000);
    assert_int_equal(feed(fr, encode(&snap), 0), RB_OK);
    table1(&snap, 0); /* producer rebooted */
    assert_int_equal(feed(fr, encode(&snap), 50), RB_ERR_STATE); /* still fresh: old seq */
    assert_int_equal(feed(fr, encode(&snap), 50 + STALE_MS + 1), RB_OK); /* stale: resync */
    rb_snapshot_t out;
    assert_int_equal(rb_envlink_rx_take(&rx, 50 + STALE_MS + 1, &out, NULL), RB_OK);
    assert_int_equal(out.seq, 0);
}

static void too_many_objects_are_discarded(void **state)
{
    (void)state;
    publish_baseline();
    rb_can_frame_t f = {.id = 0, .dlc = 8, .flags = RB_CAN_FLAG_EFF, .data = {0}};
    for (uint32_t i = 0; i < RB_KB_MAX_OBJECTS; i++) {
        f.id = RB_ENVLINK_ID(i, 1u, i);
        assert_int_equal(rb_envlink_rx_frame(&rx, &f, 10), RB_OK);
    }
    f.id = RB_ENVLINK_ID(RB_KB_MAX_OBJECTS, 1u, 0u);
    assert_int_equal(rb_envlink_rx_frame(&rx, &f, 10), RB_ERR_TOO_MANY_OBJECTS);
    assert_int_equal(rx.stats.too_many, 1);
    f.id = RB_ENVLINK_ID_END;
    assert_int_equal(rb_envlink_rx_frame(&rx, &f, 10), RB_ERR_STATE);
    assert_int_equal(rx.stats.discarded, 1);
    assert_newest_is_baseline(10);
}

static void foreign_frames_are_left_alone(void **state)
{
    (void)state;
    publish_baseline();
    table1(&snap, 11);
    (void)encode(&snap);
    assert_int_equal(rb_envlink_rx_frame(&rx, &fr[0], 10), RB_OK);
    /* CANopen heartbeat, an 11-bit frame with the link's low bits, other prefix, error frame */
    const rb_can_frame_t other[4] = {
        {.id = 0x701, .dlc = 1, .flags = 0, .data = {5}},
        {.id = 0x1E010101u & 0x7FFu, .dlc = 8, .flags = 0, .data = {0}},
        {.id = 0x1D010101u, .dlc = 8, .flags = RB_CAN_FLAG_EFF, .data = {0}},
        {.id = 0x1E010101u, .dlc = 8, .flags = RB_CAN_FLAG_EFF | RB_CAN_FLAG_ERR, .data = {0}},
    };
    for (int i = 0; i < 4; i++) {
        assert_int_equal(rb_envlink_rx_frame(&rx, &other[i], 10), RB_NO_DATA);
    }
    assert_int_equal(feed(&fr[1], 3, 10), RB_OK); /* the snapshot still completes */
    assert_int_equal(rx.stats.accepted, 2);
    assert_int_equal(rx.stats.discarded, 0);
}

static void malformed_frames_discard_the_snapshot(void **state)
{
    (void)state;
    publish_baseline();
    table1(&snap, 11);
    (void)encode(&snap);
    rb_can_frame_t f = fr[1];
    f.dlc = 7;
    assert_int_equal(rb_envlink_rx_frame(&rx, &fr[0], 10), RB_OK);
    assert_int_equal(rb_envlink_rx_frame(&rx, &f, 10), RB_ERR_ARG);
    assert_int_equal(feed(&fr[2], 2, 10), RB_ERR_STATE);
    f = fr[1];
    f.flags |= RB_CAN_FLAG_RTR;
    assert_int_equal(rb_envlink_rx_frame(&rx, &fr[0], 10), RB_OK);
    assert_int_equal(rb_envlink_rx_frame(&rx, &f, 10), RB_ERR_ARG);
    assert_int_equal(feed(&fr[2], 2, 10), RB_ERR_STATE);
    f = fr[3];
    f.dlc = 5;
    assert_int_equal(feed(fr, 3, 10), RB_OK);
    assert_int_equal(rb_envlink_rx_frame(&rx, &f, 10), RB_ERR_ARG);
    assert_int_equal(rx.stats.bad_frame, 3);
    assert_int_equal(rx.stats.discarded, 3);
    assert_newest_is_baseline(10);
}

static void peek_shows_the_newest_without_copying(void **state)
{
    (void)state;
    const rb_snapshot_t *p = NULL;
    p = &snap; /* a stale pointer must not survive the call */
    assert_int_equal(rb_envlink_rx_peek(&rx, 0, &p), RB_ERR_TIMEOUT);
    assert_null(p);
    table1(&snap, 10);
    assert_int_equal(feed(fr, encode(&snap), 0), RB_OK);
    assert_int_equal(rb_envlink_rx_peek(&rx, STALE_MS, &p), RB_OK);
    assert_ptr_equal(p, &rx.newest);
    assert_int_equal(p->count, 3);
    assert_int_equal(p->obj[1].distance, 3688);
    assert_int_equal(rb_envlink_rx_peek(&rx, STALE_MS + 1, &p), RB_ERR_TIMEOUT);
    assert_null(p);
    assert_int_equal(rb_envlink_rx_peek(&rx, 0, NULL), RB_ERR_NULL);
}

static void null_and_bad_arguments(void **state)
{
    (void)state;
    rb_snapshot_t out;
    assert_int_equal(rb_envlink_rx_init(NULL, 10), RB_ERR_NULL);
    assert_int_equal(rb_envlink_rx_init(&rx, 0), RB_ERR_ARG);
    assert_int_equal(rb_envlink_rx_frame(NULL, &fr[0], 0), RB_ERR_NULL);
    assert_int_equal(rb_envlink_rx_frame(&rx, NULL, 0), RB_ERR_NULL);
    assert_int_equal(rb_envlink_rx_take(NULL, 0, &out, NULL), RB_ERR_NULL);
    assert_int_equal(rb_envlink_rx_take(&rx, 0, NULL, NULL), RB_ERR_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(crc_matches_published_check_value, setup),
        cmocka_unit_test_setup(encoder_lays_out_frames_as_documented, setup),
        cmocka_unit_test_setup(encoder_rejects_what_does_not_fit, setup),
        cmocka_unit_test_setup(round_trip_gives_back_the_same_snapshot, setup),
        cmocka_unit_test_setup(empty_and_full_snapshots_are_valid, setup),
        cmocka_unit_test_setup(missing_object_frame_discards_the_snapshot, setup),
        cmocka_unit_test_setup(swapped_frames_discard_the_snapshot, setup),
        cmocka_unit_test_setup(lost_end_frame_costs_only_that_snapshot, setup),
        cmocka_unit_test_setup(end_frame_must_match_count_crc_and_version, setup),
        cmocka_unit_test_setup(old_or_repeated_sequence_is_discarded, setup),
        cmocka_unit_test_setup(sequence_number_wraps, setup),
        cmocka_unit_test_setup(staleness_is_judged_with_the_time_passed_in, setup),
        cmocka_unit_test_setup(staleness_survives_the_clock_wrap, setup),
        cmocka_unit_test_setup(restarted_producer_resyncs_after_staleness, setup),
        cmocka_unit_test_setup(too_many_objects_are_discarded, setup),
        cmocka_unit_test_setup(foreign_frames_are_left_alone, setup),
        cmocka_unit_test_setup(malformed_frames_discard_the_snapshot, setup),
        cmocka_unit_test_setup(peek_shows_the_newest_without_copying, setup),
        cmocka_unit_test_setup(null_and_bad_arguments, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
