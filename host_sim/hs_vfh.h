/*
 * hs_vfh.h - the comparison planner of robutt-sweep (issue 16): a plain
 * VFH-style holonomic planner, host only (`robutt-sim run --planner vfh`).
 *
 * A documented baseline, not a product: it reads the same robot-centred
 * snapshot as the knowledge base and its command goes through the same
 * motion chain (kinematics, ramp, CANopen, drives) and the same world, so
 * the two are compared on equal terms. docs/sweep.md describes it.
 */
#ifndef HS_VFH_H
#define HS_VFH_H

#include "hs_env.h"
#include "hs_scenario.h"
#include "rb_engine.h"

/* One step: out->value[speed, direction, rotation roles] in Q4 (mm/s, deg
 * clockwise from the robot's front, deg/s), everything else zero. RB_OK, or
 * RB_DEFAULTED when every direction is blocked (the command is then a stop). */
rb_status_t hs_vfh_step(const hs_env_t *env, const hs_scenario_t *sc, rb_output_t *out);

#endif /* HS_VFH_H */
