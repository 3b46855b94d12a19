/*
 * rb_drive_sim.c - a simulated CiA 402 drive in profile velocity mode
 * (rb_drive_sim.h). Small on purpose: enough of CiA 301 and CiA 402 for the
 * master to boot it, enable it, drive it and lose it.
 */
#include "rb_drive_sim.h"

#include <stddef.h>

#include "rb_co_master.h" /* COB-IDs, NMT and controlword constants, rb_ds402_t */

#define DEFAULT_BOOT_DELAY_MS 5u
#define DEFAULT_ACCEL 10000 /* drive units per second, until 0x6083 is written */

#define ABORT_BAD_COMMAND 0x05040001u
#define ABORT_NO_OBJECT 0x06020000u
#define ABORT_OUT_OF_MEMORY 0x05040005u

#define EMCY_HEARTBEAT 0x8130u /* life guard / heartbeat error */

static uint16_t get16(const uint8_t *p, unsigned off)
{
    return (uint16_t)((uint16_t)p[off] | (uint16_t)((uint16_t)p[off + 1u] << 8));
}

static uint32_t get32(const uint8_t *p, unsigned off)
{
    return (uint32_t)p[off] | ((uint32_t)p[off + 1u] << 8) | ((uint32_t)p[off + 2u] << 16) |
           ((uint32_t)p[off + 3u] << 24);
}

static void put16(uint8_t *p, unsigned off, uint16_t v)
{
    p[off] = (uint8_t)(v & 0xFFu);
    p[off + 1u] = (uint8_t)(v >> 8);
}

static void put32(uint8_t *p, unsigned off, uint32_t v)
{
    p[off] = (uint8_t)(v & 0xFFu);
    p[off + 1u] = (uint8_t)((v >> 8) & 0xFFu);
    p[off + 2u] = (uint8_t)((v >> 16) & 0xFFu);
    p[off + 3u] = (uint8_t)(v >> 24);
}

static int32_t elapsed(uint32_t a, uint32_t b)
{
    uint32_t d = a - b;
    return d <= 0x7FFFFFFFu ? (int32_t)d : -(int32_t)(0xFFFFFFFFu - d) - 1;
}

static rb_can_frame_t *emit(rb_drive_sim_t *d, rb_can_frame_t *out, uint8_t max, uint8_t *n_out,
                            uint32_t id, uint8_t dlc)
{
    rb_can_frame_t *f;
    unsigned i;
    if (*n_out >= max) {
        d->dropped++;
        return NULL;
    }
    f = &out[*n_out];
    (*n_out)++;
    f->id = id;
    f->dlc = dlc;
    f->flags = 0u;
    for (i = 0u; i < 8u; i++) {
        f->data[i] = 0u;
    }
    return f;
}

static const rb_drive_sim_obj_t *find(const rb_drive_sim_t *d, uint16_t index, uint8_t sub)
{
    unsigned i;
    for (i = 0u; i < d->n_obj && i < RB_DRIVE_SIM_OD_LEN; i++) {
        if (d->od[i].index == index && d->od[i].subindex == sub) {
            return &d->od[i];
        }
    }
    return NULL;
}

static uint32_t od_value(const rb_drive_sim_t *d, uint16_t index, uint8_t sub, uint32_t dflt)
{
    const rb_drive_sim_obj_t *o = find(d, index, sub);
    return o != NULL ? o->value : dflt;
}

static int store(rb_drive_sim_t *d, uint16_t index, uint8_t sub, uint8_t size, uint32_t value)
{
    rb_drive_sim_obj_t *o = (rb_drive_sim_obj_t *)find(d, index, sub);
    if (o == NULL) {
        if (d->n_obj >= RB_DRIVE_SIM_OD_LEN) {
            return 0;
        }
        o = &d->od[d->n_obj];
        d->n_obj++;
        o->index = index;
        o->subindex = sub;
    }
    o->size = size;
    o->value = value;
    return 1;
}

static uint16_t statusword_of(uint8_t st)
{
    /* bit 9 remote, bit 4 voltage enabled, bit 5 quick stop (1 = not active) */
    switch ((rb_ds402_t)st) {
    case RB_DS402_SWITCH_ON_DISABLED:
        return 0x0240u;
    case RB_DS402_READY:
        return 0x0231u;
    case RB_DS402_SWITCHED_ON:
        return 0x0233u;
    case RB_DS402_OP_ENABLED:
        return 0x0237u;
    case RB_DS402_QUICK_STOP:
        return 0x0217u;
    case RB_DS402_FAULT_REACTION:
        return 0x021Fu;
    case RB_DS402_FAULT:
        return 0x0218u;
    default:
        return 0x0000u;
    }
}

static void set_state(rb_drive_sim_t *d, rb_ds402_t st)
{
    d->ds402 = (uint8_t)st;
    d->statusword = statusword_of(d->ds402);
    if (st != RB_DS402_OP_ENABLED) {
        d->target_vel = 0;
    }
}

static void power_on(rb_drive_sim_t *d, uint32_t now_ms)
{
    d->nmt = 0u;
    d->booting = 1u;
    d->boot_at_ms = now_ms + d->boot_delay_ms;
    d->controlword = 0u;
    d->target_vel = 0;
    d->vel_actual = 0;
    d->vel_rem = 0;
    d->master_hb_seen = 0u;
    d->hb_error = 0u;
    d->n_obj = 0u; /* a reset forgets every SDO written (no saved parameters) */
    set_state(d, RB_DS402_NOT_READY);
}

rb_status_t rb_drive_sim_init(rb_drive_sim_t *d, const rb_robot_t *robot, uint8_t node_id, uint32_t now_ms)
{
    uint8_t *p;
    size_t k;
    if (d == NULL || robot == NULL) {
        return RB_ERR_NULL;
    }
    if (node_id == 0u || node_id > 127u) {
        return RB_ERR_ARG;
    }
    p = (uint8_t *)d;
    for (k = 0u; k < sizeof *d; k++) {
        p[k] = 0u;
    }
    d->robot = robot;
    d->node_id = node_id;
    d->boot_delay_ms = DEFAULT_BOOT_DELAY_MS;
    d->last_tick_ms = now_ms;
    power_on(d, now_ms);
    return RB_OK;
}

/* The reaction to a lost master (0x6007) and the NMT change (0x1029). */
static void master_lost(rb_drive_sim_t *d, uint32_t now_ms, rb_can_frame_t *out, uint8_t max,
                        uint8_t *n_out)
{
    uint32_t action = od_value(d, 0x6007u, 0u, 1u);
    uint32_t nmt = od_value(d, 0x1029u, 1u, 0u);
    rb_can_frame_t *f;
    (void)now_ms;
    d->hb_error = 1u;
    f = emit(d, out, max, n_out, RB_CO_COB_EMCY + d->node_id, 8u);
    if (f != NULL) {
        put16(f->data, 0u, EMCY_HEARTBEAT);
        f->data[2] = 0x11u; /* error register: generic + communication */
    }
    if (d->ds402 == (uint8_t)RB_DS402_OP_ENABLED) {
        if (action == 1u) {
            set_state(d, RB_DS402_FAULT_REACTION);
        } else if (action == 2u) {
            set_state(d, RB_DS402_SWITCH_ON_DISABLED);
        } else if (action == 3u) {
            set_state(d, RB_DS402_QUICK_STOP);
        }
    }
    if (nmt == 0u && d->nmt == RB_NMT_OPERATIONAL) {
        d->nmt = RB_NMT_PREOP;
    } else if (nmt == 2u) {
        d->nmt = RB_NMT_STOPPED;
    }
}

/* Quick stop option code (0x605A, CiA 402), 2 until written (the
 * profile's default): 0 power stage off at once; 1 / 5 ramp on the profile
 * deceleration (0x6084), 2 / 6 on the quick stop deceleration (0x6085),
 * 3, 4 / 7, 8 (current and voltage limit) modelled as 2 / 6; 1-4 then
 * switch on disabled, 5-8 stay in quick stop active. */
static uint32_t quick_stop_option(const rb_drive_sim_t *d)
{
    uint32_t o = od_value(d, 0x605Au, 0u, 2u);
    return o <= 8u ? o : 2u; /* a manufacturer-specific code: the default */
}

static void on_controlword(rb_drive_sim_t *d, uint16_t cw)
{
    uint16_t prev = d->controlword;
    rb_ds402_t st = (rb_ds402_t)d->ds402;
    uint8_t disable_voltage = (cw & 0x0002u) == 0u;
    uint8_t quick_stop = (cw & 0x0006u) == 0x0002u;
    uint8_t shutdown = (cw & 0x0087u) == 0x0006u;
    uint8_t switch_on = (cw & 0x008Fu) == 0x0007u;
    uint8_t enable = (cw & 0x008Fu) == 0x000Fu;
    d->controlword = cw;
    if (st == RB_DS402_FAULT) {
        if ((cw & 0x0080u) != 0u && (prev & 0x0080u) == 0u) {
            set_state(d, RB_DS402_SWITCH_ON_DISABLED);
            d->hb_error = 0u;
        }
        return;
    }
    if (st == RB_DS402_FAULT_REACTION || st == RB_DS402_NOT_READY) {
        return;
    }
    if (disable_voltage) {
        set_state(d, RB_DS402_SWITCH_ON_DISABLED);
        return;
    }
    switch (st) {
    case RB_DS402_SWITCH_ON_DISABLED:
        if (shutdown) {
            set_state(d, RB_DS402_READY);
        }
        break;
    case RB_DS402_READY:
        if (quick_stop) {
            set_state(d, RB_DS402_SWITCH_ON_DISABLED);
        } else if (switch_on) {
            set_state(d, RB_DS402_SWITCHED_ON);
        } else if (enable) {
            set_state(d, RB_DS402_OP_ENABLED); /* transitions 3 + 4 at once */
        }
        break;
    case RB_DS402_SWITCHED_ON:
        if (quick_stop) {
            set_state(d, RB_DS402_SWITCH_ON_DISABLED);
        } else if (shutdown) {
            set_state(d, RB_DS402_READY);
        } else if (enable) {
            set_state(d, RB_DS402_OP_ENABLED);
        }
        break;
    case RB_DS402_OP_ENABLED:
        if (quick_stop) {
            /* transition 11; option 0 goes on to switch on disabled at once */
            set_state(d, quick_stop_option(d) == 0u ? RB_DS402_SWITCH_ON_DISABLED : RB_DS402_QUICK_STOP);
        } else if (shutdown) {
            set_state(d, RB_DS402_READY);
        } else if (switch_on) {
            set_state(d, RB_DS402_SWITCHED_ON);
        }
        break;
    case RB_DS402_QUICK_STOP:
        if (enable && d->vel_actual == 0 && quick_stop_option(d) >= 5u) {
            set_state(d, RB_DS402_OP_ENABLED); /* transition 16: options 5-8, once stopped */
        }
        break;
    default:
        break;
    }
}

static void on_sdo(rb_drive_sim_t *d, const rb_can_frame_t *in, rb_can_frame_t *out, uint8_t max,
                   uint8_t *n_out)
{
    uint8_t cmd = in->data[0];
    uint16_t index = get16(in->data, 1u);
    uint8_t sub = in->data[3];
    uint32_t abort = 0u;
    rb_can_frame_t *f;
    if (d->sdo_mute || in->dlc != 8u) {
        return;
    }
    if (cmd == 0x80u) {
        return; /* the client aborted: nothing to answer */
    }
    if ((cmd & 0xE0u) == 0x20u && (cmd & 0x02u) != 0u) {
        /* expedited download; size from n when s = 1, else 4 bytes */
        uint8_t size = (cmd & 0x01u) ? (uint8_t)(4u - ((cmd >> 2) & 3u)) : 4u;
        uint32_t v = get32(in->data, 4u);
        if (size < 4u) {
            v &= (1u << (8u * size)) - 1u;
        }
        if (d->abort_index != 0u && index == d->abort_index && sub == d->abort_subindex) {
            abort = d->abort_code;
        } else if (!store(d, index, sub, size, v)) {
            abort = ABORT_OUT_OF_MEMORY;
        }
        f = emit(d, out, max, n_out, RB_CO_COB_SDO_TX + d->node_id, 8u);
        if (f == NULL) {
            return;
        }
        f->data[0] = abort != 0u ? 0x80u : 0x60u;
        put16(f->data, 1u, index);
        f->data[3] = sub;
        put32(f->data, 4u, abort);
        return;
    }
    f = emit(d, out, max, n_out, RB_CO_COB_SDO_TX + d->node_id, 8u);
    if (f == NULL) {
        return;
    }
    put16(f->data, 1u, index);
    f->data[3] = sub;
    if (cmd == 0x40u) {
        const rb_drive_sim_obj_t *o = find(d, index, sub);
        if (o != NULL) {
            f->data[0] = (uint8_t)(0x43u | ((4u - o->size) << 2));
            put32(f->data, 4u, o->value);
            return;
        }
        abort = ABORT_NO_OBJECT;
    } else {
        abort = ABORT_BAD_COMMAND;
    }
    f->data[0] = 0x80u;
    put32(f->data, 4u, abort);
}

rb_status_t rb_drive_sim_rx(rb_drive_sim_t *d, const rb_can_frame_t *in, uint32_t now_ms,
                            rb_can_frame_t *out, uint8_t max, uint8_t *n_out)
{
    const rb_robot_t *r;
    uint32_t id;
    if (d == NULL || in == NULL || out == NULL || n_out == NULL) {
        return RB_ERR_NULL;
    }
    if (d->mute || d->booting || (in->flags & (RB_CAN_FLAG_EFF | RB_CAN_FLAG_RTR | RB_CAN_FLAG_ERR)) != 0u) {
        return RB_OK;
    }
    d->rx_frames++;
    r = d->robot;
    id = in->id;
    if (id == RB_CO_COB_NMT) {
        if (in->dlc == 2u && (in->data[1] == 0u || in->data[1] == d->node_id)) {
            switch (in->data[0]) {
            case RB_NMT_CMD_START:
                d->nmt = RB_NMT_OPERATIONAL;
                break;
            case RB_NMT_CMD_STOP:
                d->nmt = RB_NMT_STOPPED;
                break;
            case RB_NMT_CMD_PREOP:
                d->nmt = RB_NMT_PREOP;
                break;
            case RB_NMT_CMD_RESET_NODE:
            case RB_NMT_CMD_RESET_COMM:
                power_on(d, now_ms);
                break;
            default:
                break;
            }
        }
    } else if (id == RB_CO_COB_SDO_RX + d->node_id) {
        if (d->nmt != RB_NMT_STOPPED) {
            on_sdo(d, in, out, max, n_out);
        }
    } else if (id == RB_CO_COB_SYNC && in->dlc == 0u) {
        if (d->nmt == RB_NMT_OPERATIONAL) {
            rb_can_frame_t *f = emit(d, out, max, n_out, (uint32_t)r->tpdo.cob_base + d->node_id, r->tpdo.dlc);
            d->syncs++;
            if (f != NULL) {
                put16(f->data, r->tpdo_sw_off, d->statusword);
                if (r->tpdo_vel_off != 0xFFu) {
                    put32(f->data, r->tpdo_vel_off, (uint32_t)d->vel_actual);
                }
            }
        }
    } else if (id == (uint32_t)r->rpdo.cob_base + d->node_id) {
        if (d->nmt == RB_NMT_OPERATIONAL && in->dlc == r->rpdo.dlc) {
            d->rpdos++;
            on_controlword(d, get16(in->data, r->rpdo_cw_off));
            if (d->ds402 == (uint8_t)RB_DS402_OP_ENABLED && (d->controlword & 0x0100u) == 0u) {
                d->target_vel = (int32_t)get32(in->data, r->rpdo_vel_off);
            }
        }
    } else if (id == RB_CO_COB_HB + r->master_node_id && in->dlc == 1u) {
        d->master_hb_ms = now_ms;
        d->master_hb_seen = 1u;
    }
    return RB_OK;
}

/* Move velocity actual towards `target` at `rate` units/s over dt ms. */
static void ramp(rb_drive_sim_t *d, int32_t target, int32_t rate, int32_t dt)
{
    int64_t budget = (int64_t)rate * dt + d->vel_rem; /* units * ms */
    int64_t step = budget / 1000;
    int64_t diff = (int64_t)target - d->vel_actual;
    d->vel_rem = (int32_t)(budget - step * 1000);
    if (diff > step) {
        d->vel_actual += (int32_t)step;
    } else if (diff < -step) {
        d->vel_actual -= (int32_t)step;
    } else {
        d->vel_actual = target;
        d->vel_rem = 0;
    }
}

rb_status_t rb_drive_sim_tick(rb_drive_sim_t *d, uint32_t now_ms, rb_can_frame_t *out, uint8_t max,
                              uint8_t *n_out)
{
    int32_t dt;
    uint32_t hb_ms, consumer, consumer_ms;
    if (d == NULL || out == NULL || n_out == NULL) {
        return RB_ERR_NULL;
    }
    dt = elapsed(now_ms, d->last_tick_ms);
    d->last_tick_ms = now_ms;
    if (dt < 0) {
        dt = 0;
    }
    if (d->mute) {
        return RB_OK;
    }
    if (d->booting) {
        if (elapsed(now_ms, d->boot_at_ms) >= 0) {
            rb_can_frame_t *f = emit(d, out, max, n_out, RB_CO_COB_HB + d->node_id, 1u);
            if (f != NULL) {
                f->data[0] = RB_NMT_BOOTUP;
            }
            d->booting = 0u;
            d->nmt = RB_NMT_PREOP;
            d->last_hb_ms = now_ms;
            set_state(d, RB_DS402_SWITCH_ON_DISABLED);
        }
        return RB_OK;
    }
    hb_ms = od_value(d, 0x1017u, 0u, 0u);
    if (hb_ms != 0u && elapsed(now_ms, d->last_hb_ms) >= (int32_t)hb_ms) {
        rb_can_frame_t *f = emit(d, out, max, n_out, RB_CO_COB_HB + d->node_id, 1u);
        if (f != NULL) {
            f->data[0] = d->nmt;
        }
        d->last_hb_ms = now_ms;
    }
    consumer = od_value(d, 0x1016u, 1u, 0u);
    consumer_ms = consumer & 0xFFFFu;
    if (consumer_ms != 0u && ((consumer >> 16) & 0x7Fu) == d->robot->master_node_id &&
        d->master_hb_seen && !d->hb_error &&
        elapsed(now_ms, d->master_hb_ms) > (int32_t)consumer_ms) {
        master_lost(d, now_ms, out, max, n_out);
    }
    switch ((rb_ds402_t)d->ds402) {
    case RB_DS402_OP_ENABLED:
        ramp(d, d->target_vel, (int32_t)od_value(d, 0x6083u, 0u, DEFAULT_ACCEL), dt);
        break;
    case RB_DS402_QUICK_STOP: {
        uint32_t opt = quick_stop_option(d);
        uint16_t decel = (opt == 1u || opt == 5u) ? 0x6084u : 0x6085u;
        ramp(d, 0, (int32_t)od_value(d, decel, 0u, DEFAULT_ACCEL), dt);
        if (d->vel_actual == 0 && opt <= 4u) {
            set_state(d, RB_DS402_SWITCH_ON_DISABLED); /* transition 12 */
        }
        break;
    }
    case RB_DS402_FAULT_REACTION:
        ramp(d, 0, (int32_t)od_value(d, 0x6085u, 0u, DEFAULT_ACCEL), dt);
        if (d->vel_actual == 0) {
            set_state(d, RB_DS402_FAULT);
        }
        break;
    default:
        d->vel_actual = 0; /* power stage off: the wheel coasts, modelled as stopped */
        d->vel_rem = 0;
        break;
    }
    return RB_OK;
}

rb_status_t rb_drive_sim_fault(rb_drive_sim_t *d, uint16_t code, uint32_t now_ms, rb_can_frame_t *out,
                               uint8_t max, uint8_t *n_out)
{
    rb_can_frame_t *f;
    (void)now_ms;
    if (d == NULL || out == NULL || n_out == NULL) {
        return RB_ERR_NULL;
    }
    set_state(d, RB_DS402_FAULT_REACTION);
    f = emit(d, out, max, n_out, RB_CO_COB_EMCY + d->node_id, 8u);
    if (f != NULL) {
        put16(f->data, 0u, code);
        f->data[2] = 0x01u; /* error register: generic error */
    }
    return RB_OK;
}

rb_status_t rb_drive_sim_get(const rb_drive_sim_t *d, uint16_t index, uint8_t subindex, uint32_t *value)
{
    const rb_drive_sim_obj_t *o;
    if (d == NULL || value == NULL) {
        return RB_ERR_NULL;
    }
    o = find(d, index, subindex);
    if (o == NULL) {
        return RB_NO_DATA;
    }
    *value = o->value;
    return RB_OK;
}
