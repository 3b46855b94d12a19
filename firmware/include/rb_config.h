/*
 * rb_config.h - build-time configuration of the portable runtime.
 *
 * One commented block, littlefs style: every knob has a default here and
 * may be overridden with -D on the compiler command line (the Makefile's
 * host build turns the trace on; the Cortex-M image leaves it off).
 */
#ifndef RB_CONFIG_H
#define RB_CONFIG_H

/*
 * RB_CFG_TRACE - 1: rb_output_t carries the firing strength of every rule
 * and its strength after the behaviour's desirability (the explanation
 * trace: why was the output what it was). Costs 4 bytes per rule of RAM
 * per output struct and two stores per rule.
 * 0: compiled out (the default on the target).
 */
#ifndef RB_CFG_TRACE
#define RB_CFG_TRACE 0
#endif

/*
 * RB_CFG_MAX_DISTANCE_MM - largest distance or radius a snapshot may carry,
 * in whole mm. Larger values are rejected with RB_ERR_RANGE rather than
 * clamped, because a perception node that reports 1000 km is broken.
 */
#ifndef RB_CFG_MAX_DISTANCE_MM
#define RB_CFG_MAX_DISTANCE_MM 100000
#endif

/*
 * RB_CFG_MAX_HEADING_DEG - |heading| limit before normalisation, whole deg.
 * Headings are normalised modulo 360; anything beyond +-720 is a sign of a
 * unit error upstream and is rejected.
 */
#ifndef RB_CFG_MAX_HEADING_DEG
#define RB_CFG_MAX_HEADING_DEG 720
#endif

/*
 * RB_CFG_SPEED_COPIES - 1: the hottest loops (object maps, rule folding)
 * get copies of their own for the usual operators (min and max) and table
 * shapes (two sets per region, clearance and heading), in which those are
 * constants, and each grid class is resolved at init into
 * rb_engine_t.plan (with its table steps: RB_CFG_MAP_STEPS below). On the
 * default base, host gcc -O2: 30 % fewer instructions per step at
 * target + 9 and 47 % at target + 50 (39 % and 52 % less time), for about
 * 2.4 KB more code (Cortex-M4 -Os; 1.3 KB without the table steps) and
 * 20 KB of RAM (about 100 B per object class without the table steps).
 * 0: one generic copy of each, bit for bit the same outputs (make
 * test-engine checks that on seven bases, and at every raw value of one
 * obstacle). Default: 1; the firmware image sets 0 (mk/70-target.mk:
 * FW_CONFIG), where flash and RAM count more (its 8 KB of RAM would not
 * hold the table steps). Like RB_CFG_TRACE it changes rb_engine_t: every file that
 * includes rb_engine.h must be built with the same value.
 */
#ifndef RB_CFG_SPEED_COPIES
#define RB_CFG_SPEED_COPIES 1
#endif

/*
 * RB_CFG_MAP_STEPS - with RB_CFG_SPEED_COPIES, how many table steps the
 * object maps may resolve at init (rb_engine_t.step and step_at: 20 B
 * each, 20 KB at the default). A grid class of the usual shape whose two
 * variables' steps inside the range it can see fit in what is left
 * (classes in order) reads each object's four degrees with two multiplies
 * and no region search (rb_fuzzify.c: axis_pair_at). The paper's obstacle
 * class takes 860 of them (500 two-millimetre steps of clearance up to
 * the end of "near", 360 one-degree steps of heading); its target class,
 * one object per step, would take 2,360 and keeps the region search.
 * 0: none, and rb_engine_t is 20 KB smaller.
 */
#ifndef RB_CFG_MAP_STEPS
#define RB_CFG_MAP_STEPS 1024
#endif

#endif /* RB_CONFIG_H */
