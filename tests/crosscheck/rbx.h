/*
 * rbx.h - a KB-independent face of Robutt's host build, so that one C++
 * driver (crosscheck.cpp, bench/bench_fl.cpp) links against engines built
 * for different generated tables. Values are Q4, as in rb_engine.h.
 */
#ifndef RBX_H
#define RBX_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    uint8_t cls;
    int32_t distance; /* Q4 */
    int32_t heading;  /* Q4 */
    int32_t radius;   /* Q4 */
} rbx_obj_t;

/* 0 on success. */
int rbx_init(void);
int rbx_n_outputs(void);
int rbx_max_objects(void);
/* One engine step from a fresh (reset) state. Returns the rb_status_t.
 * values[o] in Q4, fired[o] = 1 when rules fired (RB_OUT_FIRED). */
int rbx_step(const rbx_obj_t *objs, int n, int32_t *values, uint8_t *fired, uint16_t *rules_evaluated);
/* Output indices of the speed and direction roles, -1 if none. Robutt
 * forces the speed to its default when the direction defaulted; fuzzylite
 * cannot express that, so the driver applies it to fuzzylite's answer. */
int rbx_role_speed(void);
int rbx_role_direction(void);

#ifdef __cplusplus
}
#endif

#endif /* RBX_H */
