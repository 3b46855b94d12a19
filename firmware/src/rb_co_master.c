/*
 * rb_co_master.c - CANopen master: phases, supervision, safe stop
 * (rb_co_master.h). Frame encoding helpers are in rb_co_frames.c; the SDO
 * client and the boot of one drive are in rb_co_sdo.c.
 *
 * Safety rules kept here, in one place:
 *  - a non-zero target velocity is only ever encoded by rpdo_frame() for a
 *    drive whose last statusword says operation enabled, in RUN, no fault;
 *  - every fault goes through latch(), which keeps the first cause and
 *    moves the phase to STOP; only rb_co_master_fault_reset() leaves STOP.
 */
#include "rb_co_master.h"

#include <stddef.h>

#include "rb_co_internal.h"

/* ---- small helpers ----------------------------------------------------- */

/* a - b for wrapping millisecond clocks: >= 0 when a is at or after b. */
int32_t rb_co_elapsed(uint32_t a, uint32_t b)
{
    uint32_t d = a - b;
    return d <= 0x7FFFFFFFu ? (int32_t)d : -(int32_t)(0xFFFFFFFFu - d) - 1;
}

rb_ds402_t rb_co_ds402_state(uint16_t sw)
{
    if ((sw & 0x004Fu) == 0x0000u) {
        return RB_DS402_NOT_READY;
    }
    if ((sw & 0x004Fu) == 0x0040u) {
        return RB_DS402_SWITCH_ON_DISABLED;
    }
    if ((sw & 0x006Fu) == 0x0021u) {
        return RB_DS402_READY;
    }
    if ((sw & 0x006Fu) == 0x0023u) {
        return RB_DS402_SWITCHED_ON;
    }
    if ((sw & 0x006Fu) == 0x0027u) {
        return RB_DS402_OP_ENABLED;
    }
    if ((sw & 0x006Fu) == 0x0007u) {
        return RB_DS402_QUICK_STOP;
    }
    if ((sw & 0x004Fu) == 0x000Fu) {
        return RB_DS402_FAULT_REACTION;
    }
    if ((sw & 0x004Fu) == 0x0008u) {
        return RB_DS402_FAULT;
    }
    return RB_DS402_UNKNOWN;
}

/* Frames still queued when a fault latches carry setpoints chosen before
 * it. They still go out, in order, but with zero target velocity: a stop
 * must never be followed by a stale command to move. */
static void scrub_queued_setpoints(rb_co_master_t *m)
{
    const rb_robot_t *r = m->robot;
    unsigned k;
    unsigned i;
    for (k = 0u; k < m->txq_len && k < RB_CO_TXQ_LEN; k++) {
        rb_can_frame_t *f = &m->txq[(m->txq_head + k) % RB_CO_TXQ_LEN];
        for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
            if (f->id == (uint32_t)r->rpdo.cob_base + r->wheel[i].node_id && f->dlc == r->rpdo.dlc) {
                rb_co_put_u32(f->data, r->rpdo_vel_off, 0u);
            }
        }
    }
}

void rb_co_latch(rb_co_master_t *m, rb_co_fault_t code, uint8_t node_id, uint32_t detail,
                 uint32_t now_ms)
{
    if (m->fault != (uint8_t)RB_CO_FAULT_NONE) {
        return; /* the first cause is the one worth reporting */
    }
    m->fault = (uint8_t)code;
    m->fault_node = node_id;
    m->fault_detail = detail;
    m->fault_ms = now_ms;
    m->phase = (uint8_t)RB_CO_PHASE_STOP;
    m->stop_step = 0u;
    scrub_queued_setpoints(m);
    {
        unsigned i;
        for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
            m->setpoint[i] = 0;
        }
    }
}

void rb_co_node_enter(rb_co_node_t *n, rb_co_node_state_t st, uint32_t now_ms)
{
    n->state = (uint8_t)st;
    n->t_state_ms = now_ms;
}

/* ---- transmit queue ------------------------------------------------------- */

void rb_co_send(rb_co_master_t *m, const rb_can_frame_t *f, uint32_t now_ms)
{
    uint8_t slot;
    if (m->bus_off) {
        return; /* nothing can go out; stale frames are not kept for later */
    }
    if (m->txq_len >= RB_CO_TXQ_LEN) {
        m->cnt.tx_dropped++;
        rb_co_latch(m, RB_CO_FAULT_TX, 0u, 0u, now_ms);
        return;
    }
    slot = (uint8_t)((m->txq_head + m->txq_len) % RB_CO_TXQ_LEN);
    m->txq[slot] = *f;
    m->txq_len++;
}

static void flush(rb_co_master_t *m, uint32_t now_ms)
{
    unsigned i;
    for (i = 0u; i < RB_CO_TXQ_LEN && m->txq_len > 0u; i++) {
        rb_can_frame_t *q = &m->txq[m->txq_head];
        rb_status_t st;
        if (q->id == RB_CO_COB_HB + m->robot->master_node_id && q->data[0] != RB_NMT_BOOTUP) {
            /* a heartbeat held back by busy mailboxes tells the state it
             * goes out in (CiA 301), not the one it was queued in */
            q->data[0] = m->nmt;
        }
        st = m->port->send(m->port->ctx, q);
        if (st == RB_ERR_BUSY) {
            m->cnt.tx_busy++;
            return; /* keep order: retry this frame on the next call */
        }
        m->txq_head = (uint8_t)((m->txq_head + 1u) % RB_CO_TXQ_LEN);
        m->txq_len--;
        if (st == RB_OK) {
            m->cnt.tx_frames++;
        } else {
            m->cnt.tx_dropped++;
            rb_co_latch(m, RB_CO_FAULT_TX, 0u, (uint32_t)st, now_ms);
        }
    }
}

/* ---- receive ----------------------------------------------------------------- */

static rb_co_node_t *node_by_id(rb_co_master_t *m, uint32_t id)
{
    unsigned i;
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        if ((uint32_t)m->node[i].node_id == id) {
            return &m->node[i];
        }
    }
    return NULL;
}

static void on_heartbeat(rb_co_master_t *m, rb_co_node_t *n, const rb_can_frame_t *f, uint32_t now_ms)
{
    uint8_t state = (uint8_t)(f->data[0] & 0x7Fu); /* bit 7 is the toggle of node guarding */
    if (f->dlc != 1u) {
        m->cnt.malformed++;
        return;
    }
    if (state == RB_NMT_BOOTUP) {
        rb_co_on_bootup(m, n, now_ms);
        return;
    }
    if (state != RB_NMT_OPERATIONAL && state != RB_NMT_PREOP && state != RB_NMT_STOPPED) {
        m->cnt.malformed++;
        return;
    }
    n->nmt = state;
    n->last_hb_ms = now_ms;
}

static void on_emcy(rb_co_master_t *m, rb_co_node_t *n, const rb_can_frame_t *f, uint32_t now_ms)
{
    uint16_t code;
    if (f->dlc != 8u) {
        m->cnt.malformed++;
        return;
    }
    code = rb_co_get_u16(f->data, 0u);
    if (code == 0x0000u) {
        return; /* "error reset or no error": information only */
    }
    rb_co_latch(m, RB_CO_FAULT_EMCY, n->node_id, (uint32_t)code | ((uint32_t)f->data[2] << 16), now_ms);
}

static void on_tpdo(rb_co_master_t *m, rb_co_node_t *n, const rb_can_frame_t *f, uint32_t now_ms)
{
    const rb_robot_t *r = m->robot;
    if (f->dlc != r->tpdo.dlc) {
        m->cnt.malformed++;
        return;
    }
    if (n->state != (uint8_t)RB_CO_NODE_STARTED) {
        m->cnt.unexpected++; /* PDOs before NMT start: not ours to trust */
        return;
    }
    n->statusword = rb_co_get_u16(f->data, r->tpdo_sw_off);
    n->ds402 = (uint8_t)rb_co_ds402_state(n->statusword);
    n->vel_actual = r->tpdo_vel_off != 0xFFu ? (int32_t)rb_co_get_u32(f->data, r->tpdo_vel_off) : 0;
    n->last_tpdo_ms = now_ms;
}

static void dispatch(rb_co_master_t *m, const rb_can_frame_t *f, uint32_t now_ms)
{
    const rb_robot_t *r = m->robot;
    uint32_t id = f->id;
    uint32_t fc = id & 0x780u;
    rb_co_node_t *n = node_by_id(m, id & 0x7Fu);

    m->cnt.rx_frames++;
    if ((f->flags & RB_CAN_FLAG_ERR) != 0u) {
        m->cnt.error_frames++;
        return;
    }
    if ((f->flags & RB_CAN_FLAG_EFF) != 0u || id > 0x7FFu || f->dlc > 8u) {
        m->cnt.unexpected++;
        return;
    }
    if (n != NULL && (f->flags & RB_CAN_FLAG_RTR) != 0u) {
        m->cnt.malformed++; /* nobody should ask the master for remote frames */
        return;
    }
    if (n != NULL && id == (uint32_t)r->tpdo.cob_base + n->node_id) {
        on_tpdo(m, n, f, now_ms);
    } else if (n != NULL && fc == RB_CO_COB_HB) {
        on_heartbeat(m, n, f, now_ms);
    } else if (n != NULL && fc == RB_CO_COB_EMCY) {
        on_emcy(m, n, f, now_ms);
    } else if (n != NULL && fc == RB_CO_COB_SDO_TX) {
        rb_co_on_sdo(m, n, f, now_ms);
    } else {
        /* another master's SYNC or NMT, our own RPDO COB-IDs, other nodes */
        m->cnt.unexpected++;
    }
}

/* ---- supervision ------------------------------------------------------------- */

static void supervise(rb_co_master_t *m, uint32_t now_ms)
{
    const rb_robot_t *r = m->robot;
    unsigned i;
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        rb_co_node_t *n = &m->node[i];
        int32_t since;
        if (n->state != (uint8_t)RB_CO_NODE_STARTED) {
            continue;
        }
        since = rb_co_elapsed(now_ms, n->last_hb_ms);
        if (since > (int32_t)r->drive_hb_timeout_ms) {
            rb_co_latch(m, RB_CO_FAULT_HEARTBEAT, n->node_id, (uint32_t)since, now_ms);
        }
        /* one heartbeat period of grace after NMT start for the state to show */
        if (n->nmt != RB_NMT_OPERATIONAL && n->nmt != 0xFFu &&
            rb_co_elapsed(now_ms, n->t_state_ms) > (int32_t)r->drive_hb_timeout_ms) {
            rb_co_latch(m, RB_CO_FAULT_NMT_STATE, n->node_id, n->nmt, now_ms);
        }
        if (m->phase == (uint8_t)RB_CO_PHASE_ENABLE || m->phase == (uint8_t)RB_CO_PHASE_RUN) {
            since = rb_co_elapsed(now_ms, n->last_tpdo_ms);
            if (since > (int32_t)r->tpdo_timeout_ms) {
                rb_co_latch(m, RB_CO_FAULT_PDO_TIMEOUT, n->node_id, (uint32_t)since, now_ms);
            }
        }
    }
    if (m->phase == (uint8_t)RB_CO_PHASE_RUN) {
        int32_t since = rb_co_elapsed(now_ms, m->last_env_ms);
        if (since > (int32_t)r->env_timeout_ms) {
            rb_co_latch(m, RB_CO_FAULT_ENV_STALE, 0u, (uint32_t)since, now_ms);
        }
    }
}

static void check_bus(rb_co_master_t *m, uint32_t now_ms)
{
    rb_bus_state_t bs = RB_BUS_ACTIVE;
    if (m->port->bus_state == NULL || m->port->bus_state(m->port->ctx, &bs) != RB_OK) {
        return;
    }
    if (bs == RB_BUS_OFF) {
        if (!m->bus_off) {
            m->bus_off = 1u;
            m->cnt.bus_off++;
            m->txq_len = 0u; /* frames queued before bus-off are stale by now */
            rb_co_latch(m, RB_CO_FAULT_BUS_OFF, 0u, 0u, now_ms);
        }
        if (m->port->recover != NULL) {
            (void)m->port->recover(m->port->ctx);
        }
    } else if (m->bus_off) {
        m->bus_off = 0u;
        m->cnt.recoveries++;
    }
}

/* ---- period work ----------------------------------------------------------------- */

/* The controlword that walks a drive towards operation enabled. */
static uint16_t enable_cw(const rb_co_node_t *n)
{
    switch ((rb_ds402_t)n->ds402) {
    case RB_DS402_SWITCH_ON_DISABLED:
        return RB_CW_SHUTDOWN;
    case RB_DS402_READY:
        return RB_CW_SWITCH_ON;
    case RB_DS402_SWITCHED_ON:
    case RB_DS402_OP_ENABLED:
        return RB_CW_ENABLE_OP;
    case RB_DS402_FAULT:
        /* only reached after an explicit fault reset (ENABLE never starts
         * while a fault is latched): a rising edge of bit 7 */
        return n->controlword == RB_CW_FAULT_RESET ? RB_CW_DISABLE_VOLTAGE : RB_CW_FAULT_RESET;
    default:
        return RB_CW_DISABLE_VOLTAGE;
    }
}

static void period_enable(rb_co_master_t *m, uint32_t now_ms)
{
    unsigned i, ready = 0u;
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        rb_co_node_t *n = &m->node[i];
        if (n->ds402 == (uint8_t)RB_DS402_FAULT_REACTION ||
            (n->ds402 == (uint8_t)RB_DS402_FAULT && !m->resetting)) {
            rb_co_latch(m, RB_CO_FAULT_DRIVE, n->node_id, n->statusword, now_ms);
            return;
        }
        if (n->ds402 == (uint8_t)RB_DS402_OP_ENABLED) {
            ready++;
        }
    }
    if (ready == RB_ROBOT_N_WHEELS) {
        m->phase = (uint8_t)RB_CO_PHASE_RUN;
        m->resetting = 0u;
        m->phase_ms = now_ms;
        if (!m->env_seen) {
            m->last_env_ms = now_ms; /* the environment timeout runs from here */
        }
        return;
    }
    if (rb_co_elapsed(now_ms, m->phase_ms) > (int32_t)m->robot->enable_timeout_ms) {
        for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
            if (m->node[i].ds402 != (uint8_t)RB_DS402_OP_ENABLED) {
                rb_co_latch(m, RB_CO_FAULT_ENABLE_TIMEOUT, m->node[i].node_id,
                            m->node[i].statusword, now_ms);
                return;
            }
        }
    }
}

static void period_run(rb_co_master_t *m, uint32_t now_ms)
{
    unsigned i;
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        rb_co_node_t *n = &m->node[i];
        if (n->ds402 != (uint8_t)RB_DS402_OP_ENABLED) {
            rb_co_latch(m, RB_CO_FAULT_DRIVE, n->node_id, n->statusword, now_ms);
            return;
        }
    }
}

static void send_process_data(rb_co_master_t *m, uint32_t now_ms)
{
    rb_can_frame_t f;
    unsigned i;
    uint8_t stop = m->phase == (uint8_t)RB_CO_PHASE_STOP;
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        rb_co_node_t *n = &m->node[i];
        uint16_t cw;
        int32_t vel = 0;
        if (m->phase == (uint8_t)RB_CO_PHASE_BOOT) {
            /* partial re-boot after a fault reset: a drive still booting is
             * pre-operational and takes no PDO; a started one is held
             * stopped until all three can be enabled together */
            if (n->state != (uint8_t)RB_CO_NODE_STARTED) {
                continue;
            }
            cw = RB_CW_QUICK_STOP;
        } else if (stop) {
            /* period 1: velocity 0 while still enabled, so the drive ramps on
             * its profile deceleration; then quick stop. Never 0x000F to a
             * drive that is not already enabled. */
            cw = (m->stop_step == 0u && n->ds402 == (uint8_t)RB_DS402_OP_ENABLED) ? RB_CW_ENABLE_OP
                                                                                   : RB_CW_QUICK_STOP;
        } else if (m->phase == (uint8_t)RB_CO_PHASE_RUN) {
            cw = RB_CW_ENABLE_OP;
            if (n->ds402 == (uint8_t)RB_DS402_OP_ENABLED) {
                vel = m->setpoint[i];
            }
        } else {
            cw = enable_cw(n);
        }
        rb_co_rpdo_frame(m->robot, n->node_id, cw, vel, &f);
        n->controlword = cw;
        n->vel_sent = vel;
        rb_co_send(m, &f, now_ms);
    }
    if (stop && m->stop_step < 2u) {
        m->stop_step++;
    }
    f.id = RB_CO_COB_SYNC;
    f.dlc = 0u;
    f.flags = 0u;
    rb_co_send(m, &f, now_ms);
}

/* Every drive is started: walk them to operation enabled. The master is
 * operational from the first time this happens (its NMT start-up done). */
static void enter_enable(rb_co_master_t *m, uint32_t now_ms)
{
    unsigned i;
    m->phase = (uint8_t)RB_CO_PHASE_ENABLE;
    m->phase_ms = now_ms;
    m->nmt = RB_NMT_OPERATIONAL;
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        m->node[i].last_tpdo_ms = now_ms; /* first TPDO follows the next SYNC */
    }
}

static unsigned started_count(const rb_co_master_t *m)
{
    unsigned i, started = 0u;
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        if (m->node[i].state == (uint8_t)RB_CO_NODE_STARTED) {
            started++;
        }
    }
    return started;
}

static void period(rb_co_master_t *m, uint32_t now_ms)
{
    m->cnt.periods++;
    if (m->phase == (uint8_t)RB_CO_PHASE_BOOT && m->fault == (uint8_t)RB_CO_FAULT_NONE &&
        started_count(m) == RB_ROBOT_N_WHEELS) {
        enter_enable(m, now_ms);
    }
    if (m->phase == (uint8_t)RB_CO_PHASE_ENABLE) {
        period_enable(m, now_ms);
    } else if (m->phase == (uint8_t)RB_CO_PHASE_RUN) {
        period_run(m, now_ms);
    }
    /* SYNC and PDOs only from an operational master: not during the first
     * start-up nor after it failed, but through a later partial re-boot */
    if (m->nmt == RB_NMT_OPERATIONAL) {
        send_process_data(m, now_ms);
    }
}

/* ---- public API ----------------------------------------------------------------- */

static rb_status_t check_robot(const rb_robot_t *r)
{
    unsigned i, j;
    if (r->format != RB_ROBOT_FORMAT_VERSION || r->control_period_ms == 0u || r->master_hb_ms == 0u ||
        r->n_sdo > RB_ROBOT_MAX_SDO || r->master_node_id == 0u || r->master_node_id > 127u ||
        r->rpdo.dlc > 8u || r->tpdo.dlc > 8u || r->rpdo_cw_off + 2u > r->rpdo.dlc ||
        r->rpdo_vel_off + 4u > r->rpdo.dlc || r->tpdo_sw_off + 2u > r->tpdo.dlc ||
        (r->tpdo_vel_off != 0xFFu && r->tpdo_vel_off + 4u > r->tpdo.dlc)) {
        return RB_ERR_KB;
    }
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        uint8_t id = r->wheel[i].node_id;
        if (id == 0u || id > 127u || id == r->master_node_id) {
            return RB_ERR_KB;
        }
        for (j = 0u; j < i; j++) {
            if (r->wheel[j].node_id == id) {
                return RB_ERR_KB;
            }
        }
    }
    for (i = 0u; i < r->n_sdo; i++) {
        uint8_t sz = r->sdo[i].size;
        if (sz != 1u && sz != 2u && sz != 4u) {
            return RB_ERR_KB;
        }
    }
    return RB_OK;
}

rb_status_t rb_co_master_init(rb_co_master_t *m, const rb_robot_t *robot, const rb_can_port_t *port)
{
    unsigned i;
    rb_status_t st;
    if (m == NULL || robot == NULL || port == NULL || port->send == NULL || port->recv == NULL) {
        return RB_ERR_NULL;
    }
    st = check_robot(robot);
    if (st != RB_OK) {
        return st;
    }
    {
        /* clear every byte (a plain loop: the core includes no libc header) */
        uint8_t *p = (uint8_t *)m;
        size_t k;
        for (k = 0u; k < sizeof *m; k++) {
            p[k] = 0u;
        }
    }
    m->robot = robot;
    m->port = port;
    m->phase = (uint8_t)RB_CO_PHASE_BOOT;
    m->nmt = RB_NMT_PREOP; /* after the boot-up message (CiA 301 initialisation -> pre-operational) */
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        m->node[i].node_id = robot->wheel[i].node_id;
        m->node[i].nmt = 0xFFu;
        m->node[i].state = (uint8_t)RB_CO_NODE_RESET;
    }
    return RB_OK;
}

rb_status_t rb_co_master_process(rb_co_master_t *m, uint32_t now_ms)
{
    rb_can_frame_t f;
    unsigned i;
    if (m == NULL || m->robot == NULL) {
        return RB_ERR_NULL;
    }
    if (!m->begun) {
        m->begun = 1u;
        m->next_period_ms = now_ms;
        m->next_hb_ms = now_ms;
        /* our own boot-up first, so that the drives' consumers see us */
        f.id = RB_CO_COB_HB + m->robot->master_node_id;
        f.dlc = 1u;
        f.flags = 0u;
        f.data[0] = RB_NMT_BOOTUP;
        rb_co_send(m, &f, now_ms);
        m->next_hb_ms = now_ms + m->robot->master_hb_ms;
    }
    check_bus(m, now_ms);
    for (i = 0u; i < RB_CO_RX_PER_CALL; i++) {
        rb_status_t st = m->port->recv(m->port->ctx, &f);
        if (st != RB_OK) {
            break;
        }
        dispatch(m, &f, now_ms);
    }
    rb_co_boot_service(m, now_ms);
    supervise(m, now_ms);
    if (rb_co_elapsed(now_ms, m->next_period_ms) >= 0) {
        period(m, now_ms);
        m->next_period_ms += m->robot->control_period_ms;
        if (rb_co_elapsed(now_ms, m->next_period_ms) >= 0) {
            m->cnt.overruns++; /* late by a period or more: restart the grid */
            m->next_period_ms = now_ms + m->robot->control_period_ms;
        }
    }
    if (rb_co_elapsed(now_ms, m->next_hb_ms) >= 0) {
        f.id = RB_CO_COB_HB + m->robot->master_node_id;
        f.dlc = 1u;
        f.flags = 0u;
        f.data[0] = m->nmt;
        rb_co_send(m, &f, now_ms);
        m->next_hb_ms += m->robot->master_hb_ms;
        if (rb_co_elapsed(now_ms, m->next_hb_ms) >= 0) {
            m->next_hb_ms = now_ms + m->robot->master_hb_ms;
        }
    }
    if (!m->bus_off) {
        flush(m, now_ms);
    }
    return m->fault != (uint8_t)RB_CO_FAULT_NONE ? RB_ERR_FAULT : RB_OK;
}

rb_status_t rb_co_master_set_velocity(rb_co_master_t *m, const int32_t wheel_vel[RB_ROBOT_N_WHEELS])
{
    unsigned i;
    if (m == NULL || wheel_vel == NULL || m->robot == NULL) {
        return RB_ERR_NULL;
    }
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        m->setpoint[i] = 0;
    }
    if (m->fault != (uint8_t)RB_CO_FAULT_NONE) {
        return RB_ERR_FAULT;
    }
    if (m->phase != (uint8_t)RB_CO_PHASE_RUN) {
        return RB_ERR_STATE;
    }
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        if (wheel_vel[i] > m->robot->max_wheel_vel || wheel_vel[i] < -m->robot->max_wheel_vel) {
            return RB_ERR_ARG;
        }
    }
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        m->setpoint[i] = wheel_vel[i];
    }
    return RB_OK;
}

rb_status_t rb_co_master_env_fresh(rb_co_master_t *m, uint32_t now_ms)
{
    if (m == NULL) {
        return RB_ERR_NULL;
    }
    m->last_env_ms = now_ms;
    m->env_seen = 1u;
    return RB_OK;
}

rb_status_t rb_co_master_stop(rb_co_master_t *m, uint32_t reason, uint32_t now_ms)
{
    if (m == NULL) {
        return RB_ERR_NULL;
    }
    rb_co_latch(m, RB_CO_FAULT_APP, 0u, reason, now_ms);
    return RB_OK;
}

rb_status_t rb_co_master_fault_reset(rb_co_master_t *m, uint32_t now_ms)
{
    unsigned i;
    if (m == NULL || m->robot == NULL) {
        return RB_ERR_NULL;
    }
    if (m->robot->fault_reset != (uint8_t)RB_FAULT_RESET_MANUAL ||
        m->fault == (uint8_t)RB_CO_FAULT_NONE || m->bus_off) {
        return RB_ERR_STATE;
    }
    m->fault = (uint8_t)RB_CO_FAULT_NONE;
    m->fault_node = 0u;
    m->fault_detail = 0u;
    m->stop_step = 0u;
    m->env_seen = 0u;
    m->resetting = 1u;
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        rb_co_node_t *n = &m->node[i];
        m->setpoint[i] = 0;
        if (n->state == (uint8_t)RB_CO_NODE_STARTED) {
            /* 0x1029 may have put it in pre-operational: start it again */
            rb_co_nmt(m, RB_NMT_CMD_START, n->node_id, now_ms);
            n->t_state_ms = now_ms;
            n->last_hb_ms = now_ms;
        } else if (n->state == (uint8_t)RB_CO_NODE_FAILED) {
            rb_co_node_enter(n, RB_CO_NODE_RESET, now_ms);
        }
    }
    if (m->fault != (uint8_t)RB_CO_FAULT_NONE) {
        /* a send of the reset itself failed and latched a fault (that
         * latch set the phase to STOP): the reset did not happen */
        m->resetting = 0u;
        return RB_ERR_FAULT;
    }
    if (started_count(m) == RB_ROBOT_N_WHEELS) {
        enter_enable(m, now_ms);
    } else {
        m->phase = (uint8_t)RB_CO_PHASE_BOOT; /* the master's own NMT state is unchanged */
        m->phase_ms = now_ms;
    }
    return RB_OK;
}

rb_status_t rb_co_master_status(const rb_co_master_t *m, rb_co_status_t *out)
{
    unsigned i;
    if (m == NULL || out == NULL) {
        return RB_ERR_NULL;
    }
    out->phase = m->phase;
    out->fault = m->fault;
    out->fault_node = m->fault_node;
    out->bus_off = m->bus_off;
    out->fault_detail = m->fault_detail;
    out->fault_ms = m->fault_ms;
    out->stop_step = m->stop_step;
    out->nmt = m->nmt;
    out->reserved[0] = 0u;
    out->reserved[1] = 0u;
    out->cnt = m->cnt;
    for (i = 0u; i < RB_ROBOT_N_WHEELS; i++) {
        out->node[i] = m->node[i];
    }
    return RB_OK;
}
