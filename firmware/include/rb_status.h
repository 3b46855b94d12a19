/*
 * rb_status.h - status codes shared by every Robutt runtime module.
 *
 * Every public function returns an rb_status_t and callers check it. A value
 * of RB_OK means "done, outputs valid". Anything else means the caller must
 * take its safe path (for motion: stop).
 */
#ifndef RB_STATUS_H
#define RB_STATUS_H

typedef enum {
    RB_OK = 0,
    /* Inference: some output had no rule fire and took its KB default. */
    RB_DEFAULTED = 1,
    /* Non-blocking I/O: nothing to read right now (not an error). */
    RB_NO_DATA = 2,
    /* Arguments */
    RB_ERR_NULL = 10,          /* a required pointer was NULL */
    RB_ERR_ARG = 11,           /* an argument is outside its documented range */
    /* Environment snapshot */
    RB_ERR_TOO_MANY_OBJECTS = 20, /* snapshot count above RB_KB_MAX_OBJECTS */
    RB_ERR_BAD_CLASS = 21,     /* object class index not declared by the KB */
    RB_ERR_RANGE = 22,         /* a distance, heading or radius outside its limits */
    /* Knowledge tables */
    RB_ERR_KB = 30,            /* tables fail their self-check (corrupt or mismatched) */
    /* Motion / CAN (issue 4 and later) */
    RB_ERR_BUSY = 40,          /* resource busy (e.g. CAN TX mailbox full); try again */
    RB_ERR_IO = 41,            /* port failure */
    RB_ERR_TIMEOUT = 42,
    RB_ERR_STATE = 43,         /* call not valid in the current state */
    RB_ERR_FAULT = 44          /* a latched fault stops motion; see the module's fault code */
} rb_status_t;

#endif /* RB_STATUS_H */
