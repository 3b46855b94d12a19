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
 * The engine's maxima: what one knowledge base may hold. They size the
 * engine's state (rb_engine_t, rb_output_t, rb_snapshot_t, the step's
 * stack arrays); the step itself loops over the bound base's own counts
 * (rb_kb_t), so a smaller base costs no more than its own size.
 * rb_kb_bind refuses a base above any of them, with a status naming the
 * count (RB_ERR_IMG_MAX_*, docs/knowledge-image.md); any base within them
 * binds, whatever base the runtime was compiled with.
 *
 * Each defaults to the compiled-in base's count (robutt_kb.h, RB_KB_*),
 * which is what the board does: its RAM has no room for more, so it takes
 * a downloaded base no larger than its default. The host build
 * (mk/50-host.mk, HOST_MAXIMA) sets generous ones with -D, so that
 * robutt-sim --kb runs any base of the project. The defaults are macros
 * of robutt_kb.h, so they are read where that is included (rb_engine.h).
 *
 *   RB_CFG_MAX_CLASSES      object classes            (at most 32: the
 *                           envelope's class mask)
 *   RB_CFG_MAX_INVARS       input variables
 *   RB_CFG_MAX_SETS         input sets                (at most 64:
 *                           RB_KB_MAX_MFS, the 64-bit region masks)
 *   RB_CFG_MAX_CELLS        object-map cells
 *   RB_CFG_MAX_RULES        rules
 *   RB_CFG_MAX_BEHAVIOURS   behaviours
 *   RB_CFG_MAX_OUTPUTS      output variables
 *   RB_CFG_MAX_OUTSETS      output sets, of all outputs
 *   RB_CFG_MAX_OBJECTS      objects per snapshot      (at most 255: the
 *                           object list holds indices in a byte)
 *   RB_CFG_MAX_REGION_SETS  input sets above 0 in one region of a grid
 *                           class's variable (the object maps' terms)
 *   RB_CFG_MAX_STACK        depth of the antecedent programs' stack
 */
#ifndef RB_CFG_MAX_CLASSES
#define RB_CFG_MAX_CLASSES RB_KB_N_CLASSES
#endif
#ifndef RB_CFG_MAX_INVARS
#define RB_CFG_MAX_INVARS RB_KB_N_INVARS
#endif
#ifndef RB_CFG_MAX_SETS
#define RB_CFG_MAX_SETS RB_KB_N_MFS
#endif
#ifndef RB_CFG_MAX_CELLS
#define RB_CFG_MAX_CELLS RB_KB_N_CELLS
#endif
#ifndef RB_CFG_MAX_RULES
#define RB_CFG_MAX_RULES RB_KB_N_RULES
#endif
#ifndef RB_CFG_MAX_BEHAVIOURS
#define RB_CFG_MAX_BEHAVIOURS RB_KB_N_BEHAVIOURS
#endif
#ifndef RB_CFG_MAX_OUTPUTS
#define RB_CFG_MAX_OUTPUTS RB_KB_N_OUTPUTS
#endif
#ifndef RB_CFG_MAX_OUTSETS
#define RB_CFG_MAX_OUTSETS RB_KB_N_OUTSETS
#endif
#ifndef RB_CFG_MAX_OBJECTS
#define RB_CFG_MAX_OBJECTS RB_KB_MAX_OBJECTS
#endif
#ifndef RB_CFG_MAX_REGION_SETS
#define RB_CFG_MAX_REGION_SETS RB_KB_MAX_REGION_SETS
#endif
#ifndef RB_CFG_MAX_STACK
#define RB_CFG_MAX_STACK RB_KB_MAX_STACK
#endif

/* 32-bit words of a bitmap of RB_CFG_MAX_RULES rules. */
#define RB_CFG_MAX_RULE_WORDS ((RB_CFG_MAX_RULES + 31) / 32)

#endif /* RB_CONFIG_H */
