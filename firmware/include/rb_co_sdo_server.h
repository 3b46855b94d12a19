/*
 * rb_co_sdo_server.h - a CiA 301 SDO server for the controller's own
 * CANopen node (the master's node id: requests on 0x600 + id, answers on
 * 0x580 + id), so that a tool on the bus can write and read its objects
 * while the robot drives (issue 18 part 3: CiA 302-3 program download).
 *
 * Transfers:
 *   download (write)  expedited, segmented (toggle bit checked) and block
 *                     (sub-blocks of cfg->blksize segments, sequence
 *                     numbers, CRC-16 of the whole data checked at the end)
 *   upload (read)     expedited only (objects of at most 4 bytes)
 * One transfer at a time. A transfer that hears nothing from the client for
 * cfg->timeout_ms is aborted with 0x05040000 (rb_co_sdo_server_process).
 * Every abort the server sends is in docs/knowledge-download.md.
 *
 * What the objects mean is not this module's: it hands every access to an
 * object dictionary of callbacks (rb_co_od_t, littlefs-style: callbacks +
 * ctx). Each callback returns 0 (done) or the SDO abort code to send.
 * A download is always begin, data..., end (an expedited one too); abort
 * is called instead of end when the transfer dies (either side's abort,
 * timeout, a protocol error).
 *
 * Portable: no OS, no heap, no float; time is passed in. Frames reach the
 * server from whoever reads the bus (rb_co_sdo_server_rx) and leave
 * through cfg->port; an answer the port refuses (RB_ERR_BUSY) is kept and
 * sent again by rb_co_sdo_server_process.
 */
#ifndef RB_CO_SDO_SERVER_H
#define RB_CO_SDO_SERVER_H

#include <stdint.h>
#include "rb_can_port.h"
#include "rb_status.h"

/* SDO abort codes (CiA 301 table 22) this server and its objects send. */
#define RB_SDO_AB_TOGGLE 0x05030000u      /* toggle bit not alternated */
#define RB_SDO_AB_TIMEOUT 0x05040000u     /* SDO protocol timed out */
#define RB_SDO_AB_CMD 0x05040001u         /* command specifier not valid or unknown */
#define RB_SDO_AB_BLKSIZE 0x05040002u     /* invalid block size */
#define RB_SDO_AB_SEQNO 0x05040003u       /* invalid sequence number */
#define RB_SDO_AB_CRC 0x05040004u         /* CRC error (block mode) */
#define RB_SDO_AB_ACCESS 0x06010000u      /* unsupported access to an object */
#define RB_SDO_AB_WRITE_ONLY 0x06010001u  /* read of a write-only object */
#define RB_SDO_AB_READ_ONLY 0x06010002u   /* write of a read-only object */
#define RB_SDO_AB_NO_OBJECT 0x06020000u   /* object does not exist */
#define RB_SDO_AB_INCOMPATIBLE 0x06040043u/* general parameter incompatibility */
#define RB_SDO_AB_HARDWARE 0x06060000u    /* access failed due to a hardware error */
#define RB_SDO_AB_LENGTH 0x06070010u      /* length of service parameter does not match */
#define RB_SDO_AB_TOO_LONG 0x06070012u    /* ... too high */
#define RB_SDO_AB_NO_SUB 0x06090011u      /* sub-index does not exist */
#define RB_SDO_AB_VALUE 0x06090030u       /* invalid value for parameter */
#define RB_SDO_AB_GENERAL 0x08000000u     /* general error */
#define RB_SDO_AB_STORE 0x08000020u       /* data cannot be transferred or stored to the application */
#define RB_SDO_AB_LOCAL 0x08000021u       /* ... because of local control */
#define RB_SDO_AB_DEVICE_STATE 0x08000022u/* ... because of the present device state */

#define RB_SDO_BLKSIZE_MAX 127u

typedef struct {
    void *ctx;
    /* Upload: the value (little-endian in the low *size bytes, 1..4). */
    uint32_t (*read)(void *ctx, uint16_t index, uint8_t sub, uint32_t *value, uint8_t *size);
    /* Download: size is the total the client announced, 0 if it did not. */
    uint32_t (*write_begin)(void *ctx, uint16_t index, uint8_t sub, uint32_t size, uint32_t now_ms);
    uint32_t (*write_data)(void *ctx, const uint8_t *data, uint8_t len);
    uint32_t (*write_end)(void *ctx, uint32_t now_ms);
    void (*write_abort)(void *ctx);
} rb_co_od_t;

typedef struct {
    const rb_can_port_t *port; /* answers go out here */
    const rb_co_od_t *od;
    uint8_t node_id;           /* 1..127 */
    uint8_t blksize;           /* segments per sub-block offered to a block client, 1..127 */
    uint16_t timeout_ms;       /* silence that aborts a transfer in progress, > 0 */
} rb_co_sdo_server_cfg_t;

typedef enum {
    RB_SDO_SRV_IDLE = 0,
    RB_SDO_SRV_SEGMENT = 1,    /* segmented download: segments awaited */
    RB_SDO_SRV_BLOCK = 2,      /* block download: segments of a sub-block */
    RB_SDO_SRV_BLOCK_END = 3   /* block download: the end request awaited */
} rb_sdo_srv_state_t;

/* wrapping 16-bit counters (RAM: the board has 8 KiB) */
typedef struct {
    uint16_t requests;   /* frames taken */
    uint16_t downloads;  /* downloads completed */
    uint16_t uploads;
    uint16_t aborts_sent;
    uint16_t aborts_rcvd;
    uint16_t timeouts;
    uint16_t resent_segments; /* block segments out of sequence (the client repeats them) */
    uint16_t tx_busy;
    uint16_t tx_dropped; /* an answer replaced before the port took it */
} rb_co_sdo_server_counters_t;

typedef struct {
    const rb_co_sdo_server_cfg_t *cfg;
    uint8_t state;        /* rb_sdo_srv_state_t */
    uint8_t toggle;       /* segmented: the toggle bit the next segment must carry */
    uint8_t seqno;        /* block: last segment accepted in this sub-block */
    uint8_t held_len;     /* block: bytes held back from the last segment (c = 1) */
    uint8_t client_crc;   /* block: the client computes the CRC */
    uint8_t sub;
    uint16_t index;
    uint16_t crc;         /* block: CRC-16 of the data taken */
    uint8_t tx_pending;   /* 1: tx waits for the port */
    uint8_t reserved;
    uint32_t size;        /* announced, 0 if not */
    uint32_t taken;       /* bytes handed to write_data */
    uint32_t last_ms;     /* last frame of the transfer */
    uint8_t held[7];      /* block: the last segment's data */
    uint8_t reserved2;
    rb_can_frame_t tx;
    rb_co_sdo_server_counters_t cnt;
} rb_co_sdo_server_t;

/* RB_OK; RB_ERR_NULL; RB_ERR_ARG (node id, blksize or timeout out of range). */
rb_status_t rb_co_sdo_server_init(rb_co_sdo_server_t *s, const rb_co_sdo_server_cfg_t *cfg);

/* One received frame: RB_OK if it was a request to this server (taken,
 * answered or ignored as the protocol says), RB_NO_DATA if not ours. */
rb_status_t rb_co_sdo_server_rx(rb_co_sdo_server_t *s, const rb_can_frame_t *f, uint32_t now_ms);

/* Timeouts and the answer the port refused before. RB_OK, RB_ERR_NULL. */
rb_status_t rb_co_sdo_server_process(rb_co_sdo_server_t *s, uint32_t now_ms);

#endif /* RB_CO_SDO_SERVER_H */
