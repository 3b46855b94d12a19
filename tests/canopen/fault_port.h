/*
 * fault_port.h - a fault-injecting rb_can_port_t for tests (and for
 * host_sim, which may reuse it). Host code: it may use libc, but no OS.
 *
 * One side is the device under test, which sees an ordinary rb_can_port_t
 * (fault_port_init fills it in). The other side is the test (or a model of
 * the other nodes), which takes what the device sent with fault_port_take
 * and gives it frames with fault_port_inject. Time is the test's: set it
 * with fault_port_set_time before each call of the device.
 *
 * Faults, as rules matched on (id & mask) == match, per direction:
 *   FP_DROP     the frame is lost (TX: the sender still sees RB_OK)
 *   FP_DELAY    an injected frame reaches the device delay_ms later
 *   FP_CORRUPT  data[byte] ^= xor_mask (the CRC "missed" it)
 *   FP_BAD_DLC  dlc is replaced by `dlc`
 * each for `count` frames (0 = for ever). Plus bus-off (send fails with
 * RB_ERR_IO, bus_state says RB_BUS_OFF, injected frames are lost) and a
 * number of sends answered RB_ERR_BUSY (full mailboxes).
 *
 * Every frame is also kept in a bus log, in bus order, with time and
 * direction, for frame-by-frame assertions.
 */
#ifndef FAULT_PORT_H
#define FAULT_PORT_H

#include <stdint.h>
#include "rb_can_port.h"

#define FP_LOG_LEN 8192u
#define FP_QUEUE_LEN 512u
#define FP_RULES 8u

typedef enum { FP_TX = 0, FP_RX = 1 } fp_dir_t;               /* seen from the device */
typedef enum { FP_DROP = 0, FP_DELAY = 1, FP_CORRUPT = 2, FP_BAD_DLC = 3 } fp_action_t;

typedef struct {
    uint8_t used;
    uint8_t dir;       /* fp_dir_t */
    uint8_t action;    /* fp_action_t */
    uint8_t byte;      /* FP_CORRUPT */
    uint8_t xor_mask;  /* FP_CORRUPT */
    uint8_t dlc;       /* FP_BAD_DLC */
    uint16_t reserved;
    uint32_t match, mask;
    uint32_t count;    /* frames left; 0 = unlimited */
    uint32_t delay_ms; /* FP_DELAY */
    uint32_t hits;
} fp_rule_t;

typedef struct {
    uint32_t t_ms;
    uint8_t dir;       /* fp_dir_t */
    uint8_t lost;      /* 1: dropped by a rule or by bus-off */
    uint8_t reserved[2];
    rb_can_frame_t f;
} fp_log_t;

typedef struct {
    uint32_t ready_ms;
    rb_can_frame_t f;
} fp_slot_t;

typedef struct {
    uint32_t now_ms;
    uint8_t bus_off;
    uint8_t reserved[3];
    uint32_t busy_sends;   /* the next N sends return RB_ERR_BUSY */
    uint32_t recover_calls;
    fp_rule_t rule[FP_RULES];
    /* device -> test */
    rb_can_frame_t out[FP_QUEUE_LEN];
    uint32_t out_head, out_len;
    /* test -> device (kept sorted by ready time, stable) */
    fp_slot_t in[FP_QUEUE_LEN];
    uint32_t in_len;
    fp_log_t log[FP_LOG_LEN];
    uint32_t n_log;
    uint32_t overflow;     /* queue or log full (a test bug) */
} fault_port_t;

void fault_port_init(fault_port_t *fp, rb_can_port_t *port);
void fault_port_set_time(fault_port_t *fp, uint32_t now_ms);
void fault_port_set_bus_off(fault_port_t *fp, int on);

/* Add a rule; returns its index or -1 when all FP_RULES are used. */
int fault_port_rule(fault_port_t *fp, fp_dir_t dir, fp_action_t action, uint32_t match, uint32_t mask,
                    uint32_t count);
void fault_port_clear_rules(fault_port_t *fp);

/* Give the device a frame (rx rules apply). */
void fault_port_inject(fault_port_t *fp, const rb_can_frame_t *f);

/* Take the next frame the device sent. 1 if one was taken, else 0. */
int fault_port_take(fault_port_t *fp, rb_can_frame_t *f);

/* "ID#DATA" (candump style) of a frame into buf (>= 24 bytes). */
const char *fault_port_fmt(const rb_can_frame_t *f, char *buf, unsigned len);

#endif /* FAULT_PORT_H */
