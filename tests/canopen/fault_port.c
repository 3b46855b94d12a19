/*
 * fault_port.c - the fault-injecting test port (fault_port.h).
 */
#include "fault_port.h"

#include <stdio.h>
#include <string.h>

static void log_frame(fault_port_t *fp, fp_dir_t dir, const rb_can_frame_t *f, int lost)
{
    fp_log_t *e;
    if (fp->n_log >= FP_LOG_LEN) {
        fp->overflow++;
        return;
    }
    e = &fp->log[fp->n_log++];
    memset(e, 0, sizeof *e);
    e->t_ms = fp->now_ms;
    e->dir = (uint8_t)dir;
    e->lost = (uint8_t)lost;
    e->f = *f;
}

/* Apply the rules of one direction; returns 0 if the frame is dropped. */
static int apply(fault_port_t *fp, fp_dir_t dir, rb_can_frame_t *f, uint32_t *delay)
{
    unsigned i;
    *delay = 0u;
    for (i = 0u; i < FP_RULES; i++) {
        fp_rule_t *r = &fp->rule[i];
        if (!r->used || r->dir != (uint8_t)dir || (f->id & r->mask) != r->match) {
            continue;
        }
        r->hits++;
        if (r->count == 1u) {
            r->used = 0u;
        } else if (r->count > 1u) {
            r->count--;
        }
        switch ((fp_action_t)r->action) {
        case FP_DROP:
            return 0;
        case FP_DELAY:
            *delay += r->delay_ms;
            break;
        case FP_CORRUPT:
            f->data[r->byte & 7u] ^= r->xor_mask;
            break;
        case FP_BAD_DLC:
            f->dlc = r->dlc;
            break;
        }
    }
    return 1;
}

static rb_status_t port_send(void *ctx, const rb_can_frame_t *frame)
{
    fault_port_t *fp = ctx;
    rb_can_frame_t f = *frame;
    uint32_t delay;
    if (fp->bus_off) {
        return RB_ERR_IO;
    }
    if (fp->busy_sends > 0u) {
        fp->busy_sends--;
        return RB_ERR_BUSY;
    }
    if (!apply(fp, FP_TX, &f, &delay)) {
        log_frame(fp, FP_TX, &f, 1);
        return RB_OK; /* lost on the wire: the sender cannot tell */
    }
    log_frame(fp, FP_TX, &f, 0);
    if (fp->out_len >= FP_QUEUE_LEN) {
        fp->overflow++;
        return RB_OK;
    }
    fp->out[(fp->out_head + fp->out_len) % FP_QUEUE_LEN] = f;
    fp->out_len++;
    return RB_OK;
}

static rb_status_t port_recv(void *ctx, rb_can_frame_t *frame)
{
    fault_port_t *fp = ctx;
    if (fp->in_len == 0u || (int32_t)(fp->now_ms - fp->in[0].ready_ms) < 0) {
        return RB_NO_DATA;
    }
    *frame = fp->in[0].f;
    memmove(&fp->in[0], &fp->in[1], (fp->in_len - 1u) * sizeof fp->in[0]);
    fp->in_len--;
    return RB_OK;
}

static rb_status_t port_bus_state(void *ctx, rb_bus_state_t *state)
{
    fault_port_t *fp = ctx;
    *state = fp->bus_off ? RB_BUS_OFF : RB_BUS_ACTIVE;
    return RB_OK;
}

static rb_status_t port_recover(void *ctx)
{
    fault_port_t *fp = ctx;
    fp->recover_calls++;
    return RB_OK;
}

void fault_port_init(fault_port_t *fp, rb_can_port_t *port)
{
    memset(fp, 0, sizeof *fp);
    port->ctx = fp;
    port->send = port_send;
    port->recv = port_recv;
    port->bus_state = port_bus_state;
    port->recover = port_recover;
}

void fault_port_set_time(fault_port_t *fp, uint32_t now_ms)
{
    fp->now_ms = now_ms;
}

void fault_port_set_bus_off(fault_port_t *fp, int on)
{
    fp->bus_off = (uint8_t)(on != 0);
}

int fault_port_rule(fault_port_t *fp, fp_dir_t dir, fp_action_t action, uint32_t match, uint32_t mask,
                    uint32_t count)
{
    unsigned i;
    for (i = 0u; i < FP_RULES; i++) {
        if (!fp->rule[i].used) {
            memset(&fp->rule[i], 0, sizeof fp->rule[i]);
            fp->rule[i].used = 1u;
            fp->rule[i].dir = (uint8_t)dir;
            fp->rule[i].action = (uint8_t)action;
            fp->rule[i].match = match;
            fp->rule[i].mask = mask;
            fp->rule[i].count = count;
            return (int)i;
        }
    }
    return -1;
}

void fault_port_clear_rules(fault_port_t *fp)
{
    memset(fp->rule, 0, sizeof fp->rule);
}

void fault_port_inject(fault_port_t *fp, const rb_can_frame_t *frame)
{
    rb_can_frame_t f = *frame;
    uint32_t delay, ready;
    uint32_t pos;
    if (fp->bus_off) {
        log_frame(fp, FP_RX, &f, 1);
        return;
    }
    if (!apply(fp, FP_RX, &f, &delay)) {
        log_frame(fp, FP_RX, &f, 1);
        return;
    }
    log_frame(fp, FP_RX, &f, 0);
    if (fp->in_len >= FP_QUEUE_LEN) {
        fp->overflow++;
        return;
    }
    ready = fp->now_ms + delay;
    pos = fp->in_len;
    while (pos > 0u && (int32_t)(fp->in[pos - 1u].ready_ms - ready) > 0) {
        pos--;
    }
    memmove(&fp->in[pos + 1u], &fp->in[pos], (fp->in_len - pos) * sizeof fp->in[0]);
    fp->in[pos].ready_ms = ready;
    fp->in[pos].f = f;
    fp->in_len++;
}

int fault_port_take(fault_port_t *fp, rb_can_frame_t *f)
{
    if (fp->out_len == 0u) {
        return 0;
    }
    *f = fp->out[fp->out_head];
    fp->out_head = (fp->out_head + 1u) % FP_QUEUE_LEN;
    fp->out_len--;
    return 1;
}

const char *fault_port_fmt(const rb_can_frame_t *f, char *buf, unsigned len)
{
    int n = snprintf(buf, len, "%03X#", (unsigned)f->id);
    unsigned i;
    for (i = 0u; i < f->dlc && i < 8u && n > 0 && (unsigned)n + 3u <= len; i++) {
        n += snprintf(buf + n, len - (unsigned)n, "%02X", f->data[i]);
    }
    return buf;
}
