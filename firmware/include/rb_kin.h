/*
 * rb_kin.h - kinematics of a three-omniwheel holonomic base (paper
 * section III), in fixed point: body motion <-> wheel velocities, the
 * saturation that keeps the direction of motion, and acceleration ramps.
 *
 * Units (rb_fixed.h, Q4 = value * 16):
 *   speed   mm/s Q4, magnitude of the body velocity (a negative speed moves
 *           opposite to phy: the engine's speed domain may dip below 0)
 *   phy     deg Q4, direction of motion, clockwise from the robot's front
 *           (N = 0, E = 90, S = 180, W = 270); any value, taken modulo 360
 *   jog     deg/s Q4, yaw rate, positive clockwise (seen from above)
 *   twist   the same motion in the robot frame: fwd (towards the front)
 *           and right (towards E), mm/s Q4, plus jog
 *   wheel_vel[i]  velocity of wheel i in the drive's unit (what goes into
 *           0x60FF target velocity, e.g. rpm of the motor shaft), index i
 *           is the i-th <wheel> of robot.xml (rb_robot_t.wheel[i])
 *
 * Typical control step:
 *   rb_kin_body(speed, phy, jog, &t)      polar -> twist
 *   rb_kin_limit(robot, &t)               scale into what the wheels can do
 *   rb_ramp_step(&ramp, &t, now_ms, &t)   acceleration limits
 *   rb_kin_wheels(robot, &t, wheel_vel)   inverse kinematics (+ saturation)
 *   rb_co_master_set_velocity(&master, wheel_vel)
 * rb_kin_inverse() does body + wheels in one call (no ramp).
 *
 * No float, no division on the inverse path except one 32-bit division in
 * saturation; no 64-bit division anywhere. All coefficients come from the
 * generated rb_robot (rb_robot.h).
 */
#ifndef RB_KIN_H
#define RB_KIN_H

#include <stdint.h>
#include "rb_robot.h"
#include "rb_status.h"

typedef struct {
    int32_t fwd;   /* mm/s Q4, towards the robot's front */
    int32_t right; /* mm/s Q4, towards the robot's right (E) */
    int32_t jog;   /* deg/s Q4, clockwise */
} rb_twist_t;

/* Polar body command -> twist. RB_ERR_NULL. (Range checks: rb_kin_wheels.) */
rb_status_t rb_kin_body(int32_t speed, int32_t phy, int32_t jog, rb_twist_t *out);

/*
 * Twist -> wheel velocities in drive units, rounded to nearest. When any
 * wheel would exceed robot->max_wheel_vel all three are scaled by the same
 * factor (direction of motion and the ratio to jog are kept); *scaled (may
 * be NULL) is set to 1 then, else 0.
 * RB_ERR_ARG if |fwd|, |right| > max_speed or |jog| > max_jog: wheel_vel
 * is then all zero (the safe value). RB_ERR_NULL, RB_ERR_KB (format).
 */
rb_status_t rb_kin_wheels(const rb_robot_t *robot, const rb_twist_t *twist,
                          int32_t wheel_vel[RB_ROBOT_N_WHEELS], uint8_t *scaled);

/* rb_kin_body + rb_kin_wheels. Same errors; wheel_vel all zero on error. */
rb_status_t rb_kin_inverse(const rb_robot_t *robot, int32_t speed, int32_t phy, int32_t jog,
                           int32_t wheel_vel[RB_ROBOT_N_WHEELS]);

/*
 * Scale a twist (all three components together) so that its wheel
 * velocities stay within max_wheel_vel. Use it on the target before the
 * ramp, so that the ramp only moves between reachable motions.
 * *scaled as in rb_kin_wheels. RB_ERR_ARG as in rb_kin_wheels (twist zeroed).
 */
rb_status_t rb_kin_limit(const rb_robot_t *robot, rb_twist_t *twist, uint8_t *scaled);

/*
 * Wheel velocities (drive units) -> body twist: the simulator integrates
 * this, the tests close the loop with it. RB_ERR_ARG if any
 * |wheel_vel| > 4 * max_wheel_vel (a unit error). RB_ERR_NULL.
 */
rb_status_t rb_kin_forward(const rb_robot_t *robot, const int32_t wheel_vel[RB_ROBOT_N_WHEELS],
                           rb_twist_t *out);

/* Scale three wheel velocities together into +-max_wheel_vel (in place). */
rb_status_t rb_kin_saturate(const rb_robot_t *robot, int32_t wheel_vel[RB_ROBOT_N_WHEELS],
                            uint8_t *scaled);

/*
 * Acceleration ramp on the body twist. The linear part (fwd, right) moves
 * towards the target along a straight line at most lin_accel * dt (or
 * lin_decel * dt when the target speed is lower than the current one); jog
 * moves at most ang_accel * dt. dt = now_ms - last call (wraps safely),
 * capped at 2 control periods, so a stalled loop never allows a jump.
 */
typedef struct {
    const rb_robot_t *robot;
    rb_twist_t cur;     /* last output */
    uint32_t last_ms;
    uint8_t started;    /* 0 until the first step after init/reset */
    uint8_t reserved[3];
} rb_ramp_t;

/* Bind to a robot, current motion zero. RB_ERR_NULL, RB_ERR_KB. */
rb_status_t rb_ramp_init(rb_ramp_t *r, const rb_robot_t *robot);

/* Set the current motion (e.g. zero after a stop: the drives stopped). NULL = zero. */
rb_status_t rb_ramp_reset(rb_ramp_t *r, const rb_twist_t *cur);

/*
 * One step towards target at time now_ms; *out (may alias target) gets the
 * limited twist, which is also the new current state. The first call after
 * init/reset takes dt = one control period.
 */
rb_status_t rb_ramp_step(rb_ramp_t *r, const rb_twist_t *target, uint32_t now_ms, rb_twist_t *out);

#endif /* RB_KIN_H */
