/*
 * rb_envelope.h - the safety envelope between inference and the wheels
 * (issue 15, docs/safety.md "The safety envelope").
 *
 * The fuzzy layer proposes a motion and the envelope disposes: for every
 * object of a class that robot.xml marks as an obstacle
 * (rb_robot_t.envelope.classes) it caps the component of the body
 * velocity towards the object's centre, so that the robot can still stop
 * before the margin with the envelope's deceleration, after one control
 * period of latency. The component across the line of sight is kept, so
 * the robot slides past instead of freezing.
 *
 * For an obstacle at usable gap x (centre distance - object radius -
 * robot radius - margin - drift - the way the robot goes towards it in
 * the period before the command acts), the cap is
 *
 *   W(x) = sqrt(K^2 + A x) - K   (x > 0),   0 otherwise
 *
 * with K = deceleration * period and A = 2 * deceleration: the largest
 * speed w with w^2 / (2 a) + w T <= x, the one from which braking at a
 * after one more period at w stops within x (docs/safety.md shows why that
 * suffices period after period).
 *
 * One control step (rb_app.c and host_sim/hs_motion.c run exactly this):
 *   rb_kin_body, rb_kin_limit                        the fuzzy command
 *   rb_envelope_command(&e, snap, &ramp.cur, robot, &target)
 *                  = rb_envelope_prepare (caps of this snapshot, moving =
 *                    the twist the wheels do now) + rb_envelope_limit on
 *                    the ramp's target (+ rb_kin_limit again if it cut)
 *   rb_ramp_step(&ramp, &target, now, &tw)
 *   rb_envelope_output(&e, &ramp, &tw)               what the wheels get; the
 *                                                    ramp goes on from it
 *   rb_kin_wheels
 *
 * Fixed point (mm, mm/s in Q4, unit vectors in Q15), no heap; every loop
 * is bounded by RB_CFG_MAX_OBJECTS or 16. Cost: an obstacle farther than
 * the stopping distance of this step's speed costs one compare; a nearer
 * one a sine, a cosine and a dot product per twist; only one that a twist
 * approaches faster than its cap costs a square root and a cut.
 */
#ifndef RB_ENVELOPE_H
#define RB_ENVELOPE_H

#include <stdint.h>
#include "rb_engine.h"
#include "rb_kin.h"
#include "rb_robot.h"
#include "rb_status.h"

/* One obstacle close enough to bind, as rb_envelope_prepare left it. */
typedef struct {
    int32_t ux, uy;     /* unit vector towards its centre (fwd, right), Q15 */
    int32_t gap;        /* usable gap x, mm Q4 (<= 0: inside the reserve) */
    int32_t cap;        /* W(gap), mm/s Q4, >= 0; -1 until a twist needs it
                           (the square root is taken only for an obstacle
                           that some twist approaches faster than W) */
    uint16_t obj;       /* its index in the snapshot */
    uint16_t reserved;
} rb_envelope_near_t;

typedef struct {
    const rb_robot_t *robot;
    uint8_t enabled;        /* rb_envelope_enable; starts as robot.xml says */
    uint8_t limited;        /* the current step was limited */
    uint16_t n_near;        /* entries of near[] this step */
    int32_t vlim;           /* |twist| bound rb_envelope_limit accepts this step, mm/s Q4 */
    /* report of the current step: the object that cut the most, and how
     * much approach speed it removed (mm/s Q4; 0: not limited) */
    uint16_t worst_obj;
    uint8_t moving_over;    /* the motion of now exceeds a cap of this step */
    uint8_t reserved;
    int32_t worst_cut;
    uint32_t limited_steps; /* steps limited since init (the firmware's counter) */
    rb_envelope_near_t near[RB_CFG_MAX_OBJECTS];
} rb_envelope_t;

/* Bind to a robot (its envelope configuration); counter 0. RB_ERR_NULL,
 * RB_ERR_KB (format, or a configuration the arithmetic cannot hold). */
rb_status_t rb_envelope_init(rb_envelope_t *e, const rb_robot_t *robot);

/* Switch it on (1) or off (0), overriding robot.xml. RB_ERR_NULL. */
rb_status_t rb_envelope_enable(rb_envelope_t *e, uint8_t on);

/*
 * Start a step: the caps of every obstacle of snap (one rb_engine_step
 * accepted: distances, radii and classes within their bounds) that could bind a
 * twist no faster than max(|moving|, |target|). moving: the twist the
 * wheels do until the new command acts (its approach shortens each gap by
 * one period). Clears the step's report. Off: nothing is kept, RB_OK.
 * RB_ERR_NULL; RB_ERR_ARG if a twist is beyond the robot's max_speed or
 * snap has more than RB_CFG_MAX_OBJECTS objects (nothing then binds: the
 * caller must stop).
 */
rb_status_t rb_envelope_prepare(rb_envelope_t *e, const rb_snapshot_t *snap, const rb_twist_t *moving,
                                const rb_twist_t *target);

/*
 * Cap tw's approach to every prepared obstacle (in place): first the
 * excess towards each obstacle is removed along its line of sight, then
 * any cap still exceeded scales (fwd, right) down. jog is not touched.
 * RB_ERR_NULL; RB_ERR_ARG if |tw| is above what prepare was told (tw is
 * then zeroed: the caller's safe path).
 */
rb_status_t rb_envelope_limit(rb_envelope_t *e, rb_twist_t *tw);

/* prepare(snap, moving, target) + limit(target), then rb_kin_limit(robot,
 * target) when it cut (a cut may raise one wheel above its limit). Errors
 * of those; on any, target is zeroed and the caller stops. */
rb_status_t rb_envelope_command(rb_envelope_t *e, const rb_snapshot_t *snap, const rb_twist_t *moving,
                                const rb_robot_t *robot, rb_twist_t *target);

/* limit(tw) on the ramp's output, which then becomes the ramp's current
 * motion (the wheels do tw, not what the ramp proposed). The ramp's output
 * lies between its current motion and the (capped) target, and the caps
 * are half-planes: when the current motion keeps every cap of this step
 * (moving_over 0) the output does too, but for the ramp's rounding (2 LSB,
 * within the drift of the reserve), and the limit is skipped. */
rb_status_t rb_envelope_output(rb_envelope_t *e, rb_ramp_t *ramp, rb_twist_t *tw);

/* W(x) above, exposed for the tests: mm Q4 -> mm/s Q4. */
int32_t rb_envelope_cap(const rb_robot_t *robot, int32_t gap_q4);

#endif /* RB_ENVELOPE_H */
