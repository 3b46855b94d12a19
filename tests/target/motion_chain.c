/* motion_chain.c - see motion_chain.h; the order of rb_app.c's control_step. */
#include "motion_chain.h"

#include <stddef.h>

#include "robutt_robot.h"

rb_status_t motion_chain_init(motion_chain_t *c)
{
    rb_status_t st = rb_ramp_init(&c->ramp, &rb_robot);
    if (st == RB_OK) {
        st = rb_envelope_init(&c->env, &rb_robot);
    }
    c->tw = (rb_twist_t){ 0, 0, 0 };
    c->now_ms = 0u;
    for (uint16_t i = 0; i < RB_ROBOT_N_WHEELS; i++) {
        c->wheel[i] = 0;
    }
    return st;
}

rb_status_t motion_chain_step(motion_chain_t *c, const rb_snapshot_t *snap, int32_t speed, int32_t phy,
                              int32_t jog)
{
    c->now_ms += rb_robot.control_period_ms;
    rb_status_t st = rb_kin_body(speed, phy, jog, &c->tw);
    if (st == RB_OK) {
        st = rb_kin_limit(&rb_robot, &c->tw, NULL);
    }
    if (st == RB_OK) {
        st = rb_envelope_command(&c->env, snap, &c->ramp.cur, &rb_robot, &c->tw);
    }
    if (st == RB_OK) {
        st = rb_ramp_step(&c->ramp, &c->tw, c->now_ms, &c->tw);
    }
    if (st == RB_OK) {
        st = rb_envelope_output(&c->env, &c->ramp, &c->tw);
    }
    if (st == RB_OK) {
        st = rb_kin_wheels(&rb_robot, &c->tw, c->wheel, NULL);
    }
    if (st != RB_OK) { /* as rb_app's zero_wheels */
        c->tw = (rb_twist_t){ 0, 0, 0 };
        for (uint16_t i = 0; i < RB_ROBOT_N_WHEELS; i++) {
            c->wheel[i] = 0;
        }
        (void)rb_ramp_reset(&c->ramp, NULL);
    }
    return st;
}
