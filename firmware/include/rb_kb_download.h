/*
 * rb_kb_download.h - the CiA 302-3 program download objects of the
 * controller's node, over the knowledge slots (rb_kb_store.h): the object
 * dictionary the SDO server (rb_co_sdo_server.h) serves.
 *
 *   0x1F50 sub 1  program data, DOMAIN, write only: a knowledge image
 *                 (docs/knowledge-image.md) into the free slot. The last
 *                 answer (segment / block end) comes after the image was
 *                 programmed, read back, bound and committed: an abort
 *                 there means nothing changed.
 *   0x1F51 sub 1  program control, UNSIGNED8: write 1 start (the knowledge
 *                 always runs: accepted, nothing to do), 2 reset (re-init
 *                 the engine at the next step boundary: hysteresis reset),
 *                 3 clear (erase the free slot), 0 stop: refused with
 *                 0x08000021 (a controller without knowledge cannot drive;
 *                 stopping the robot is the CANopen master's safe stop).
 *                 Read: 1 (program started).
 *   0x1F56 sub 1  program software identification, UNSIGNED32, read only:
 *                 the fingerprint of the knowledge the engine runs now.
 *   0x1F57 sub 1  flash status identification, UNSIGNED32, read only:
 *                 bit 0 download in progress, bits 1..7 the CiA 302-3 code
 *                 (RB_KB_FLASH_*), bits 8..15 the rb_status_t behind it,
 *                 bits 16..23 the active slot (0 A, 1 B, 0xFF default).
 *   sub 0 of each reads 1 (highest sub-index).
 *
 * Abort codes of a download that fails (docs/knowledge-download.md):
 *   0x08000020  not a valid image (header, CRC, version, offsets, tables)
 *   0x06040043  a valid image of a different robot description
 *   0x06040047  a valid image of a base above this build's maxima
 *               (RB_CFG_MAX_*, rb_config.h; 0x1F57 bits 8..15 say which)
 *   0x08000022  an activation is still pending (try again after a step), or
 *               the free slot needs an erase that would stall the CPU
 *               (flash->erase_stalls_cpu) while the robot drives: clear it
 *               (0x1F51 = 3) with the robot stopped, then download at will
 *   0x06070012  longer than a slot;  0x06070010  length not as announced
 *   0x06060000  the flash failed (erase, program or read back)
 *
 * Activation: rb_kb_download_boundary(), called by the app between two
 * control steps, says when to re-init the engine and with which slot.
 */
#ifndef RB_KB_DOWNLOAD_H
#define RB_KB_DOWNLOAD_H

#include <stdint.h>
#include "rb_co_sdo_server.h"
#include "rb_kb_store.h"
#include "rb_status.h"

#define RB_KB_OBJ_PROGRAM_DATA 0x1F50u
#define RB_KB_OBJ_PROGRAM_CONTROL 0x1F51u
#define RB_KB_OBJ_SOFTWARE_ID 0x1F56u
#define RB_KB_OBJ_FLASH_STATUS 0x1F57u

/* 0x1F51 commands (CiA 302-3). */
#define RB_KB_CTRL_STOP 0u
#define RB_KB_CTRL_START 1u
#define RB_KB_CTRL_RESET 2u
#define RB_KB_CTRL_CLEAR 3u

/* 0x1F57 bits 1..7 (CiA 302-3; 64.. manufacturer-specific). */
#define RB_KB_FLASH_OK 0u
#define RB_KB_FLASH_NO_PROGRAM 1u   /* nothing valid in flash: the default runs */
#define RB_KB_FLASH_FORMAT 3u       /* data format error (bad image, CRC) */
#define RB_KB_FLASH_WRITE 5u        /* flash erase / program / read-back error */
#define RB_KB_FLASH_ADDRESS 6u      /* does not fit the slot */
#define RB_KB_FLASH_ROBOT 64u       /* image for a different robot description */
#define RB_KB_FLASH_BUSY 65u        /* activation pending */
#define RB_KB_FLASH_TOO_LARGE 66u   /* a valid image of a base larger than this firmware's
                                       maxima (rb_config.h): bits 8..15 say which count */

/* The SDO abort for a base larger than the firmware's maxima (CiA 301:
 * "general internal incompatibility in the device"): the image is fine,
 * this build cannot hold it; a firmware built with larger maxima can. */
#define RB_KB_AB_TOO_LARGE 0x06040047u

typedef struct {
    rb_kb_store_t *store;
    uint32_t default_fp;     /* fingerprint of the compiled-in knowledge */
    uint16_t index;          /* object of the open write, 0: none */
    uint8_t sub;
    uint8_t small_len;
    uint8_t small[4];        /* 0x1F51 value */
    uint8_t reset_request;   /* 0x1F51 = 2 seen: re-init at the next boundary */
    uint8_t in_progress;
    uint8_t code;            /* RB_KB_FLASH_* of the last download or clear */
    uint8_t status;          /* rb_status_t behind it */
    uint8_t driving;         /* set by the app each step: 1 while the drives are enabled */
    uint8_t reserved[3];
    uint32_t activations;    /* images made active at a step boundary */
    uint32_t refused;        /* downloads answered with an abort */
} rb_kb_download_t;

/* RB_OK; RB_ERR_NULL. The store must have been through rb_kb_store_init. */
rb_status_t rb_kb_download_init(rb_kb_download_t *dl, rb_kb_store_t *store, uint32_t default_fp);

/* Fill od with this module's callbacks (ctx = dl). */
void rb_kb_download_od(rb_kb_download_t *dl, rb_co_od_t *od);

/* Between two control steps. RB_OK: re-init the engine now with *slot
 * (RB_KB_SLOT_A / _B / _DEFAULT): a committed image became active, or a
 * reset was asked for. RB_NO_DATA: keep going. RB_ERR_NULL. */
rb_status_t rb_kb_download_boundary(rb_kb_download_t *dl, uint8_t *slot);

/* The value 0x1F57 reads. */
uint32_t rb_kb_download_flash_status(const rb_kb_download_t *dl);

#endif /* RB_KB_DOWNLOAD_H */
