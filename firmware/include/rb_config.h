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

#endif /* RB_CONFIG_H */
