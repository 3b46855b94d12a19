/*
 * test_envgate.c - host_sim/hs_envgate.c, the board's freshness rule on the
 * host: a snapshot is fresh from its arrival for env_timeout_ms (inclusive),
 * as rb_envlink_rx_peek decides on the board (firmware/app/rb_app.c), and a
 * snapshot the link cannot carry never refreshes it. Values by hand for a
 * 100 ms timeout.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "hs_envgate.h"

static hs_envgate_t g_gate;
static rb_snapshot_t g_snap;

static void snapshot(uint32_t seq, uint16_t count)
{
    memset(&g_snap, 0, sizeof g_snap);
    g_snap.seq = seq;
    g_snap.count = count;
    for (uint16_t i = 0; i < count && i < RB_KB_MAX_OBJECTS; i++) {
        g_snap.obj[i].cls = 0;
        g_snap.obj[i].distance = 999 * 16;
        g_snap.obj[i].heading = 10 * 16;
    }
}

static void fresh_from_arrival_for_the_timeout(void **state)
{
    (void)state;
    uint32_t at = 0;
    assert_int_equal(hs_envgate_init(&g_gate, 100u), RB_OK);
    assert_int_equal(hs_envgate_fresh(&g_gate, 0u, &at), 0); /* nothing yet */
    snapshot(1u, 1u);
    assert_int_equal(hs_envgate_arrive(&g_gate, &g_snap, 170u), RB_OK);
    assert_int_equal(hs_envgate_fresh(&g_gate, 170u, &at), 1);
    assert_int_equal(at, 170u);
    assert_int_equal(hs_envgate_fresh(&g_gate, 270u, &at), 1); /* 100 ms old: still fresh */
    assert_int_equal(hs_envgate_fresh(&g_gate, 271u, &at), 0); /* 101 ms: stale */
    assert_int_equal(hs_envgate_fresh(&g_gate, 280u, &at), 0);
    /* a new one, 2.9 s later, counts from its own arrival */
    snapshot(2u, 0u);
    assert_int_equal(hs_envgate_arrive(&g_gate, &g_snap, 3070u), RB_OK);
    assert_int_equal(hs_envgate_fresh(&g_gate, 3080u, &at), 1);
    assert_int_equal(at, 3070u);
}

static void a_snapshot_the_link_cannot_carry_does_not_refresh(void **state)
{
    (void)state;
    uint32_t at = 0;
    assert_int_equal(hs_envgate_init(&g_gate, 100u), RB_OK);
    snapshot(1u, 1u);
    assert_int_equal(hs_envgate_arrive(&g_gate, &g_snap, 100u), RB_OK);
    snapshot(2u, 1u);
    g_snap.obj[0].distance = -16; /* negative: rb_envlink_encode refuses it */
    assert_int_not_equal(hs_envgate_arrive(&g_gate, &g_snap, 150u), RB_OK);
    assert_int_equal(g_gate.refused, 1u);
    assert_int_equal(hs_envgate_fresh(&g_gate, 200u, &at), 1);
    assert_int_equal(at, 100u); /* the old one, from its own arrival */
    assert_int_equal(hs_envgate_fresh(&g_gate, 201u, &at), 0);
    /* a repeated sequence number is an old snapshot for the decoder */
    snapshot(1u, 1u);
    assert_int_not_equal(hs_envgate_arrive(&g_gate, &g_snap, 190u), RB_OK);
    assert_int_equal(hs_envgate_fresh(&g_gate, 201u, &at), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(fresh_from_arrival_for_the_timeout),
        cmocka_unit_test(a_snapshot_the_link_cannot_carry_does_not_refresh),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
