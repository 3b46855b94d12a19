/*
 * hs_download.h - knowledge download in robutt-sim (--flash FILE), as on
 * the board: the controller's SDO server on the bus (0x600 / 0x580 + the
 * master's node id), the CiA 302-3 objects over two slots in a
 * file-backed flash (hs_flash_file.h), and activation between two steps.
 *
 *   bus port -> [tap: SDO requests to the server] -> the CANopen master
 *
 * Boot takes the newest slot of the file that binds, else the default
 * knowledge; `robutt-gen upload FILE.rbk --can IFACE` then changes it while
 * the robot drives (docs/knowledge-download.md).
 */
#ifndef HS_DOWNLOAD_H
#define HS_DOWNLOAD_H

#include <stdint.h>

#include "hs_flash_file.h"
#include "rb_engine.h"
#include "rb_kb_binder.h"
#include "rb_kb_node.h"
#include "rb_kb_store.h"
#include "rb_robot.h"

#define HS_DL_TAP_SCAN 512u /* frames the tap may take in one recv: a few sub-blocks */
#define HS_DL_SDO_TIMEOUT_MS 5000u /* silence that aborts a transfer (0x05040000) */

typedef struct {
    hs_flash_file_t file;
    rb_flash_port_t flash;
    rb_kb_binder_t binder;
    rb_kb_store_cfg_t scfg;
    rb_kb_store_t store;
    rb_kb_node_t node;        /* the objects and their SDO server (wired by the tap) */
    const rb_kb_t *default_kb;
    rb_can_port_t bus;        /* the port the tap reads and answers through */
    const uint32_t *now_ms;   /* the host's simulated clock */
    uint32_t activations;     /* engine re-inits at a step boundary */
    uint32_t last_activation_step;
} hs_download_t;

/* Open the flash file, pick the boot slot. RB_OK; RB_ERR_IO (message
 * printed); RB_ERR_ARG. */
rb_status_t hs_download_open(hs_download_t *d, const char *flash_path, const rb_robot_t *robot,
                             const rb_kb_t *default_kb);
void hs_download_close(hs_download_t *d);

/* The knowledge to start with: the boot slot's, or the default. */
const rb_kb_t *hs_download_boot_kb(hs_download_t *d);

/* Put the tap in front of *port (which becomes the tap); the server
 * answers for node_id (the master's). */
rb_status_t hs_download_tap(hs_download_t *d, rb_can_port_t *port, const uint32_t *now_ms, uint8_t node_id);

/* Between two control steps (before step `step`): re-init eng when an
 * image became active or a reset was asked for. driving: the drives are
 * enabled (the master is in RUN). RB_OK (nothing or done), RB_ERR_KB (the
 * image no longer binds or the engine refused it: the default drives). */
rb_status_t hs_download_step(hs_download_t *d, rb_engine_t *eng, uint8_t driving, uint32_t step);

#endif /* HS_DOWNLOAD_H */
