/*
 * rb_inline.h - the inlining decisions the runtime makes itself.
 *
 * RB_HOT_INLINE: a helper of a few instructions on a per-object or
 * per-rule path that gcc keeps out of line (it is called from two or
 * three places, at -O2 as at -Os): the call costs more than the work.
 * RB_COLD_PATH: a loop or a rare heavy path kept in a function of its own,
 * so that the loop around it keeps its values in registers.
 * RB_FLATTEN: a function whose own helpers are all inlined into it (gcc's
 * flatten), for a loop whose helpers are used elsewhere too, which -Os
 * would then call from the loop. Where each is
 * used and what it measured is said at the use (rb_engine_internal.h,
 * rb_envelope.c, rb_trig.h, rb_defuzz.c, rb_program.c). The runtime is
 * built with gcc or clang; another compiler gets plain functions.
 */
#ifndef RB_INLINE_H
#define RB_INLINE_H

#if defined(__GNUC__)
#define RB_HOT_INLINE static inline __attribute__((always_inline))
#define RB_COLD_PATH static __attribute__((noinline))
#define RB_FLATTEN __attribute__((flatten))
#else
#define RB_HOT_INLINE static inline
#define RB_COLD_PATH static
#define RB_FLATTEN
#endif

#endif /* RB_INLINE_H */
