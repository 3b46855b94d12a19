/*
 * motion_chain.h - the motion side of a control step as rb_app runs it
 * (kinematics, the safety envelope, the ramp, the wheels), without the
 * CANopen master: the bit-exact test and the instruction count run it on
 * the host and on the Cortex-M4 after each rb_engine_step.
 */
#ifndef RB_TEST_MOTION_CHAIN_H
#define RB_TEST_MOTION_CHAIN_H

#include <stdint.h>
#include "rb_engine.h"
#include "rb_envelope.h"
#include "rb_kin.h"

typedef struct {
    rb_ramp_t ramp;
    rb_envelope_t env;
    rb_twist_t tw;                       /* what the wheels get */
    int32_t wheel[RB_ROBOT_N_WHEELS];
    uint32_t now_ms;
} motion_chain_t;

rb_status_t motion_chain_init(motion_chain_t *c);

/* One period: speed / phy / jog (Q4) -> envelope -> ramp -> envelope -> wheels. */
rb_status_t motion_chain_step(motion_chain_t *c, const rb_snapshot_t *snap, int32_t speed, int32_t phy,
                              int32_t jog);

#endif
