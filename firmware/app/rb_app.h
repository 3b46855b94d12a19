/*
 * rb_app.h - the portable main-loop logic of the onboard controller.
 *
 * Each control period (rb_robot.control_period_ms):
 *   1. take the newest environment snapshot (rb_envlink, frames from CAN)
 *   2. step the inference (rb_engine)
 *   3. run the kinematics (rb_kin: body -> limit -> envelope -> ramp ->
 *      envelope -> wheels; rb_envelope caps the approach to obstacles)
 *   4. hand the wheel velocities to the CANopen master (rb_co_master)
 * and on every call (the board calls rb_app_run about once per ms) the
 * CANopen master is serviced. The master reads the bus through a tap port
 * that this module puts in front of the board's port: perception frames are
 * taken out of the stream and fed to the snapshot decoder, everything else
 * reaches the master unchanged. So one receive path serves both.
 *
 * Safety: a missing, stale or rejected snapshot gives zero wheel velocity
 * for that period and no rb_co_master_env_fresh() call; the master latches
 * RB_CO_FAULT_ENV_STALE after robot->env_timeout_ms. After a watchdog reset
 * the app latches a stop at once (RB_APP_STOP_WATCHDOG): a reset never
 * re-enables a robot by itself.
 *
 * Board specifics (clock, time base, watchdog register, CAN controller)
 * stay in firmware/port/<board>/; this file only decides whether the
 * watchdog may be fed (rb_app_healthy).
 */
#ifndef RB_APP_H
#define RB_APP_H

#include <stdint.h>
#include "rb_can_port.h"
#include "rb_co_master.h"
#include "rb_engine.h"
#include "rb_envelope.h"
#include "rb_envlink.h"
#include "rb_kb_binder.h"
#include "rb_kb_node.h"
#include "rb_kb_store.h"
#include "rb_kin.h"
#include "rb_robot.h"
#include "rb_status.h"

/* Frames the tap may swallow (perception) in one recv call: the bound of
 * its scan loop. A whole snapshot of the largest KB fits. */
#define RB_APP_TAP_SCAN (RB_KB_MAX_OBJECTS + 2)

/* rb_co_master_stop() reasons used by the app (RB_CO_FAULT_APP detail). */
#define RB_APP_STOP_WATCHDOG 0x57440001u /* "WD": reset by the watchdog */

typedef struct {
    uint32_t steps;          /* control steps run */
    uint32_t fresh;          /* ... with a fresh, accepted snapshot */
    uint32_t stale;          /* ... without one (zero velocity) */
    uint32_t engine_errors;  /* rb_engine_step rejected the snapshot */
    uint32_t kin_errors;     /* kinematics refused the outputs */
    uint32_t late;           /* a step started more than one period late */
    uint32_t link_errors;    /* perception frames that discarded a snapshot */
    uint32_t limited;        /* steps whose motion the safety envelope capped */
} rb_app_counters_t;

/* Segments per sub-block the board offers a block-transfer client: two
 * sub-blocks fit the bxCAN receive ring (64 frames) with room to spare. */
#define RB_APP_SDO_BLKSIZE 32u
#define RB_APP_SDO_TIMEOUT_MS 1000u

/*
 * Knowledge download (issue 18, docs/knowledge-download.md), attached by
 * the board with rb_app_attach_download: the SDO server of the
 * controller's own node (robot->master_node_id) takes its requests out of
 * the tap, the CiA 302-3 objects write the free flash slot, and a
 * committed image becomes the engine's between two control steps.
 */
typedef struct {
    rb_kb_store_t *store;       /* the board's slots (rb_kb_store_init done) */
    rb_kb_binder_t *binder;     /* the store's bind ctx: the active slot's tables */
    const rb_kb_t *default_kb;  /* the compiled-in knowledge */
    rb_kb_node_t node;          /* the 302-3 objects and their SDO server */
    uint32_t activations;       /* engine re-inits on a new image or a reset */
    uint32_t refused_tables;    /* an image that bound, but rb_engine_init refused */
} rb_app_download_t;

typedef struct {
    const rb_robot_t *robot;
    const rb_can_port_t *bus;   /* the board's CAN port */
    rb_app_download_t *dl;      /* NULL: no knowledge download */
    rb_can_port_t tap;          /* what the master sees */
    rb_envlink_rx_t link;
    rb_engine_t eng;
    rb_output_t out;
    rb_ramp_t ramp;
    rb_envelope_t env;          /* the safety envelope (on as robot.xml says) */
    rb_co_master_t master;
    int32_t wheel_vel[RB_ROBOT_N_WHEELS];
    uint32_t now_ms;            /* of the current rb_app_run call, for the tap */
    uint32_t next_step_ms;
    uint32_t last_step_ms;
    uint8_t started;            /* first step done */
    uint8_t fatal;              /* an internal error: never feed the watchdog again */
    uint8_t last_snapshot_ok;
    uint8_t reserved;
    rb_status_t last_status;    /* of the last step, for the debugger */
    rb_app_counters_t cnt;
} rb_app_t;

/*
 * Bind everything: engine to kb, kinematics and master to robot, the master
 * to a tap in front of bus. after_watchdog = 1 latches a stop at once.
 * RB_ERR_NULL, RB_ERR_KB (tables and robot description disagree with this
 * build), RB_ERR_ARG (robot periods).
 */
rb_status_t rb_app_init(rb_app_t *app, const rb_kb_t *kb, const rb_robot_t *robot,
                        const rb_can_port_t *bus, uint8_t after_watchdog, uint32_t now_ms);

/*
 * Attach the knowledge download path (after rb_app_init): the engine is
 * re-initialised at once with the store's active slot (the boot slot),
 * and from then on SDO requests to the master's node id are served.
 * RB_OK; RB_ERR_NULL; RB_ERR_ARG (node id); RB_ERR_KB (the engine refused
 * the boot slot's tables: the default runs).
 */
rb_status_t rb_app_attach_download(rb_app_t *app, rb_app_download_t *dl, rb_kb_store_t *store,
                                   rb_kb_binder_t *binder, const rb_kb_t *default_kb);

/*
 * Service the CANopen master (and, through the tap, the perception link);
 * run the control step when a period boundary has been reached. Call it
 * at least once per period, ideally every ms. RB_OK; RB_ERR_FAULT while
 * the master holds a latched fault (the robot is being / has been
 * stopped: not a loop failure); RB_ERR_NULL; RB_ERR_STATE after a fatal
 * internal error.
 */
rb_status_t rb_app_run(rb_app_t *app, uint32_t now_ms);

/*
 * 1 while the loop is healthy: initialised, no internal error, and the
 * control step ran within the last two periods. A latched CANopen fault is
 * healthy (the loop is carrying out the stop it decided); resetting the
 * board then would only re-enable the drives. The board feeds its watchdog
 * only while this is 1.
 */
uint8_t rb_app_healthy(const rb_app_t *app, uint32_t now_ms);

#endif /* RB_APP_H */
