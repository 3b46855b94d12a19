/*
 * rb_robot.h - the layout of the robot description that robutt-gen emits
 * from knowledge/<kb>/robot.xml (templates robot.h.j2 / robot.c.j2).
 *
 * Contract between the generator (generator/robutt_gen/robot.py) and the
 * motion / CANopen runtime (rb_kin.c, rb_co_master.c). The generated
 * robutt_robot.h defines RB_ROBOT_GEN_FORMAT; rb_kin.h and rb_co_master.h
 * stop the build if it differs from RB_ROBOT_FORMAT_VERSION below. Bump
 * the version whenever a struct here changes meaning.
 *
 * Everything the firmware needs from trigonometry of the fixed wheel
 * geometry is precomputed by the generator (exact in Python, then rounded),
 * so the runtime needs no floating point. Format: docs/robot-format.md.
 */
#ifndef RB_ROBOT_H
#define RB_ROBOT_H

#include <stdint.h>

#define RB_ROBOT_FORMAT_VERSION 2

#define RB_ROBOT_N_WHEELS 3       /* a three-omniwheel base, one drive each */
#define RB_ROBOT_MAX_SDO 40       /* start-up SDO entries per drive (generated list) */
#define RB_ROBOT_MAX_PDO_MAP 4    /* mapped objects per PDO */

/* Fixed-point scale of the kinematics coefficients (see rb_kin.h). */
#define RB_KIN_INV_SHIFT 16       /* inverse: drive units per (mm/s Q4 or deg/s Q4), Q16 */
#define RB_KIN_FWD_SHIFT 24       /* forward: (mm/s Q4 or deg/s Q4) per drive unit, Q24 */

/* Fault-reset policy (robot.xml <fault_reset>). */
typedef enum {
    RB_FAULT_RESET_NEVER = 0,  /* a latched fault stays until the master is initialised again */
    RB_FAULT_RESET_MANUAL = 1  /* rb_co_master_fault_reset() may clear it (and CiA 402 faults) */
} rb_fault_reset_t;

/*
 * One expedited SDO download of the start-up sequence. When add_node_id is
 * 1 the drive's node id is added to value (COB-IDs such as 0x200 + node).
 */
typedef struct {
    uint16_t index;
    uint8_t subindex;
    uint8_t size;        /* 1, 2 or 4 bytes */
    uint32_t value;
    uint8_t add_node_id; /* 0 or 1 */
    uint8_t reserved[3];
} rb_sdo_entry_t;

/* One mapped object of a PDO, in transmission order (little-endian). */
typedef struct {
    uint16_t index;
    uint8_t subindex;
    uint8_t bits;        /* 8, 16 or 32 */
} rb_pdo_map_t;

typedef struct {
    uint16_t cob_base;   /* COB-ID = cob_base + node id (0x200 RPDO1, 0x180 TPDO1) */
    uint8_t n_map;
    uint8_t dlc;         /* sum of the mapped sizes, bytes */
    uint8_t trans_type;  /* CiA 301 transmission type (1 = every SYNC, 255 = event) */
    uint8_t reserved[3];
    rb_pdo_map_t map[RB_ROBOT_MAX_PDO_MAP];
} rb_pdo_t;

/*
 * One wheel. Its rim speed along the drive direction is
 *   v = -sin(angle) * v_fwd + cos(angle) * v_right + dist * omega
 * (angle clockwise from the front, omega clockwise), times polarity; the
 * coefficients below already hold polarity, radius, gear, unit and scale.
 *   wheel_vel = (inv_fwd * v_fwd + inv_right * v_right + inv_jog * jog) >> RB_KIN_INV_SHIFT
 * with v_* in mm/s Q4 and jog in deg/s Q4, rounded to nearest.
 */
typedef struct {
    uint8_t node_id;     /* CANopen node id of this wheel's drive, 1..127 */
    int8_t polarity;     /* +1: positive drive velocity turns the robot clockwise */
    int16_t angle_deg;   /* mounting angle, whole deg clockwise from the front (docs only) */
    int32_t inv_fwd;     /* Q16 */
    int32_t inv_right;   /* Q16 */
    int32_t inv_jog;     /* Q16 */
} rb_wheel_t;

/*
 * The safety envelope (robot.xml <envelope>, rb_envelope.h, docs/safety.md).
 * Lengths mm Q4, speeds mm/s Q4; every value is rounded by the generator in
 * the direction that keeps the robot farther from an obstacle.
 */
typedef struct {
    uint8_t enabled;             /* 1: on unless overridden (rb_envelope_enable) */
    uint8_t reserved[3];
    uint32_t classes;            /* bit c: objects of KB class c are obstacles */
    int32_t reserve;             /* robot radius + margin + drift: subtracted from
                                    centre distance - object radius, mm Q4 */
    int32_t brake;               /* K = deceleration * control period, mm/s Q4, rounded up */
    int32_t brake2;              /* 2 * deceleration, mm/s Q4 per s (the A of W(x)) */
    int32_t vmax;                /* largest |(fwd, right)| rb_kin_limit lets through, mm/s Q4 */
} rb_envelope_cfg_t;

typedef struct {
    uint32_t format;             /* RB_ROBOT_FORMAT_VERSION, checked again at init */
    uint32_t fingerprint;        /* low 32 bits of the canonical KB hash */

    /* ---- Geometry and limits -------------------------------------- */
    rb_wheel_t wheel[RB_ROBOT_N_WHEELS];
    /* forward kinematics: row 0 v_fwd, row 1 v_right (mm/s Q4), row 2 jog
     * (deg/s Q4) = sum_j (fwd[row][j] * wheel_vel[j]) >> RB_KIN_FWD_SHIFT */
    int32_t fwd[3][RB_ROBOT_N_WHEELS];
    int32_t max_wheel_vel;       /* |drive velocity| limit, drive units (saturation) */
    int32_t max_speed;           /* |body speed| accepted, mm/s Q4 (larger is RB_ERR_ARG) */
    int32_t max_jog;             /* |jog| accepted, deg/s Q4 */
    int32_t lin_accel;           /* body acceleration limit, mm/s Q4 per second */
    int32_t lin_decel;           /* body deceleration limit, mm/s Q4 per second */
    int32_t ang_accel;           /* yaw acceleration limit, deg/s Q4 per second */

    /* ---- Timing (ms) ---------------------------------------------- */
    uint16_t control_period_ms;  /* SYNC, RPDOs, supervision: one control step */
    uint16_t master_hb_ms;       /* heartbeat produced by the master */
    uint16_t drive_hb_ms;        /* heartbeat producer time written to each drive's 0x1017 */
    uint16_t drive_hb_timeout_ms;/* master's consumer: drive heartbeat lost after this */
    uint16_t master_hb_timeout_ms;/* drives' consumer (0x1016): master lost after this */
    uint16_t sdo_timeout_ms;     /* one SDO request without an answer */
    uint8_t sdo_retries;         /* further tries after a timeout (not after an abort) */
    uint8_t master_node_id;      /* node id of the master's heartbeat (0x700 + id) */
    uint16_t boot_timeout_ms;    /* NMT reset -> boot-up message */
    uint16_t enable_timeout_ms;  /* NMT start -> all drives in operation enabled */
    uint16_t tpdo_timeout_ms;    /* no TPDO1 from a started drive for this long is a fault */
    uint16_t env_timeout_ms;     /* no fresh environment snapshot for this long stops the robot */
    uint8_t fault_reset;         /* rb_fault_reset_t */
    uint8_t reserved;

    /* ---- CANopen process data and start-up --------------------------- */
    rb_pdo_t rpdo;               /* setpoints: must map 0x6040 and 0x60FF */
    rb_pdo_t tpdo;               /* feedback: must map 0x6041 (0x606C optional) */
    uint8_t rpdo_cw_off;         /* byte offset of the controlword in the RPDO */
    uint8_t rpdo_vel_off;        /* byte offset of the target velocity in the RPDO */
    uint8_t tpdo_sw_off;         /* byte offset of the statusword in the TPDO */
    uint8_t tpdo_vel_off;        /* byte offset of velocity actual, 0xFF when not mapped */
    uint16_t n_sdo;
    uint16_t reserved2;
    rb_sdo_entry_t sdo[RB_ROBOT_MAX_SDO]; /* written to every drive after boot-up, in order */

    /* ---- Safety envelope ---------------------------------------------- */
    rb_envelope_cfg_t envelope;
} rb_robot_t;

#endif /* RB_ROBOT_H */
