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
    RB_ERR_TOO_MANY_OBJECTS = 20, /* snapshot count above the base's max_objects */
    RB_ERR_BAD_CLASS = 21,     /* object class index not declared by the KB */
    RB_ERR_RANGE = 22,         /* a distance, heading or radius outside its limits */
    /* Knowledge tables */
    RB_ERR_KB = 30,            /* tables fail their self-check (corrupt or mismatched) */
    /* Motion / CAN (issue 4 and later) */
    RB_ERR_BUSY = 40,          /* resource busy (e.g. CAN TX mailbox full); try again */
    RB_ERR_IO = 41,            /* port failure */
    RB_ERR_TIMEOUT = 42,
    RB_ERR_STATE = 43,         /* call not valid in the current state */
    RB_ERR_FAULT = 44,         /* a latched fault stops motion; see the module's fault code */
    /* Knowledge images (rb_kb_bind, docs/knowledge-image.md): why one was refused */
    RB_ERR_IMG_ALIGN = 50,     /* the image or a section is not 8-byte aligned */
    RB_ERR_IMG_TRUNCATED = 51, /* fewer bytes than the header or its length field says */
    RB_ERR_IMG_MAGIC = 52,     /* not a knowledge image (magic) */
    RB_ERR_IMG_VERSION = 53,   /* another container version, header or table entry size */
    RB_ERR_IMG_LENGTH = 54,    /* the length field cannot hold the header and section table */
    RB_ERR_IMG_CRC = 55,       /* CRC-32 mismatch: corrupted */
    RB_ERR_IMG_KB_FORMAT = 56, /* records of another RB_KB_FORMAT_VERSION / RB_ROBOT_FORMAT_VERSION */
    RB_ERR_IMG_SECTIONS = 57,  /* a section missing, repeated, unknown or out of order */
    RB_ERR_IMG_RECORD = 58,    /* a section's record size is not its C record's */
    RB_ERR_IMG_RANGE = 59,     /* a section reaches outside the image or overlaps another */
    RB_ERR_IMG_COUNT = 60,     /* a record count too small, too large or inconsistent */
    RB_ERR_IMG_NAMES = 61,     /* the name field or the names section is malformed */
    RB_ERR_IMG_ROBOT = 62,     /* the robot section is of another format or knowledge base */
    /* 63: no longer used (a base of another shape than the compiled-in one) */
    RB_ERR_IMG_TABLES = 64,    /* the tables fail the engine's checks (rb_engine_check_kb) */
    RB_ERR_IMG_FINGERPRINT = 65, /* the header's 32-bit fingerprint is not its hash's first 4 bytes */
    /* A base larger than this runtime holds: the count above its maximum
     * (rb_config.h, RB_CFG_MAX_*) */
    RB_ERR_IMG_MAX_CLASSES = 66,     /* object classes > RB_CFG_MAX_CLASSES */
    RB_ERR_IMG_MAX_INVARS = 67,      /* input variables > RB_CFG_MAX_INVARS */
    RB_ERR_IMG_MAX_SETS = 68,        /* input sets > RB_CFG_MAX_SETS */
    RB_ERR_IMG_MAX_CELLS = 69,       /* object-map cells > RB_CFG_MAX_CELLS */
    RB_ERR_IMG_MAX_RULES = 70,       /* rules > RB_CFG_MAX_RULES */
    RB_ERR_IMG_MAX_BEHAVIOURS = 71,  /* behaviours > RB_CFG_MAX_BEHAVIOURS */
    RB_ERR_IMG_MAX_OUTPUTS = 72,     /* output variables > RB_CFG_MAX_OUTPUTS */
    RB_ERR_IMG_MAX_OUTSETS = 73,     /* output sets > RB_CFG_MAX_OUTSETS */
    RB_ERR_IMG_MAX_OBJECTS = 74,     /* max_objects > RB_CFG_MAX_OBJECTS */
    RB_ERR_IMG_MAX_REGION_SETS = 75, /* sets in one region > RB_CFG_MAX_REGION_SETS */
    RB_ERR_IMG_MAX_STACK = 76        /* program stack depth > RB_CFG_MAX_STACK */
} rb_status_t;

#endif /* RB_STATUS_H */
