/* hs_motion.c - see hs_motion.h. */
#define _POSIX_C_SOURCE 200809L
#include "hs_motion.h"

#include <string.h>
#include <time.h>

#include "hs_diag.h"

/* ---- the simulated bus: frames sent reach every drive model at once;
 * what they answer waits in a queue for the master's recv. ------------- */

static void enqueue(hs_motion_t *m, const rb_can_frame_t *f, uint8_t n)
{
    for (uint8_t i = 0; i < n; i++) {
        if (m->q_len >= HS_BUS_QUEUE) {
            m->q_dropped++;
            continue;
        }
        m->q[(m->q_head + m->q_len) % HS_BUS_QUEUE] = f[i];
        m->q_len++;
    }
}

static rb_status_t bus_send(void *ctx, const rb_can_frame_t *frame)
{
    hs_motion_t *m = ctx;
    if (frame == NULL)
        return RB_ERR_NULL;
    for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++) {
        rb_can_frame_t out[8];
        uint8_t n = 0;
        (void)rb_drive_sim_rx(&m->drive[i], frame, m->now_ms, out, 8, &n);
        enqueue(m, out, n);
    }
    return RB_OK;
}

static rb_status_t bus_recv(void *ctx, rb_can_frame_t *frame)
{
    hs_motion_t *m = ctx;
    if (frame == NULL)
        return RB_ERR_NULL;
    if (m->q_len == 0u)
        return RB_NO_DATA;
    *frame = m->q[m->q_head];
    m->q_head = (uint16_t)((m->q_head + 1u) % HS_BUS_QUEUE);
    m->q_len--;
    return RB_OK;
}

static rb_status_t bus_state(void *ctx, rb_bus_state_t *state)
{
    (void)ctx;
    if (state == NULL)
        return RB_ERR_NULL;
    *state = RB_BUS_ACTIVE;
    return RB_OK;
}

static void drives_tick(hs_motion_t *m)
{
    if (m->cfg.kind != HS_BUS_SIM)
        return;
    for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++) {
        rb_can_frame_t out[8];
        uint8_t n = 0;
        (void)rb_drive_sim_tick(&m->drive[i], m->now_ms, out, 8, &n);
        enqueue(m, out, n);
    }
}

/* --can-in: the master's own frames in a full bus log are not fed back. */
static int keep_drive_frames(void *ctx, const rb_can_frame_t *f)
{
    const hs_motion_t *m = ctx;
    if (f->flags & (RB_CAN_FLAG_EFF | RB_CAN_FLAG_ERR))
        return 1;
    uint32_t fc = f->id & 0x780u, node = f->id & 0x7Fu;
    if (f->id == RB_CO_COB_NMT || f->id == RB_CO_COB_SYNC)
        return 0;
    if (fc == RB_CO_COB_SDO_RX || fc == m->robot->rpdo.cob_base)
        return 0;
    if (fc == RB_CO_COB_HB && node == m->robot->master_node_id)
        return 0;
    return 1;
}

rb_status_t hs_motion_init(hs_motion_t *m, const rb_robot_t *robot, const hs_motion_cfg_t *cfg)
{
    if (m == NULL || robot == NULL || cfg == NULL)
        return RB_ERR_NULL;
    memset(m, 0, sizeof *m);
    m->robot = robot;
    m->cfg = *cfg;
    m->sc.fd = -1;
    rb_status_t st = RB_OK;
    switch (cfg->kind) {
    case HS_BUS_SIM:
        for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++) {
            st = rb_drive_sim_init(&m->drive[i], robot, robot->wheel[i].node_id, 0);
            if (st != RB_OK)
                return st;
        }
        m->inner_port.ctx = m;
        m->inner_port.send = bus_send;
        m->inner_port.recv = bus_recv;
        m->inner_port.bus_state = bus_state;
        m->inner_port.recover = NULL;
        break;
    case HS_BUS_SOCKETCAN:
        st = hs_socketcan_open(&m->sc, cfg->iface, &m->inner_port);
        break;
    case HS_BUS_REPLAY:
        st = hs_canlog_reader_open(&m->replay, cfg->can_in, &m->now_us, &m->inner_port);
        m->replay.keep = keep_drive_frames;
        m->replay.keep_ctx = m;
        break;
    default:
        return RB_ERR_ARG;
    }
    if (st != RB_OK)
        return st;
    if (cfg->can_log != NULL) {
        st = hs_canlog_writer_init(&m->logw, cfg->can_log, "can0", &m->now_us, &m->inner_port, &m->port);
        if (st != RB_OK)
            return st;
        m->logw.log_rx = cfg->log_rx;
    } else {
        m->port = m->inner_port;
    }
    if (cfg->download != NULL) {
        /* behind the log writer, so that the server's answers are logged */
        st = hs_download_tap(cfg->download, &m->port, &m->now_ms, robot->master_node_id);
        if (st != RB_OK)
            return st;
    }
    st = rb_ramp_init(&m->ramp, robot);
    if (st == RB_OK)
        st = hs_envgate_init(&m->gate, robot->env_timeout_ms);
    if (st == RB_OK)
        st = rb_envelope_init(&m->env, robot);
    if (st == RB_OK && cfg->envelope != HS_ENVELOPE_ROBOT)
        st = rb_envelope_enable(&m->env, cfg->envelope == HS_ENVELOPE_ON);
    if (st != RB_OK)
        return st;
    return rb_co_master_init(&m->master, robot, &m->port);
}

void hs_motion_close(hs_motion_t *m)
{
    if (m == NULL)
        return;
    if (m->cfg.kind == HS_BUS_SOCKETCAN)
        hs_socketcan_close(&m->sc);
    if (m->cfg.kind == HS_BUS_REPLAY)
        hs_canlog_reader_close(&m->replay);
}

/* Real drives live in real time: pace the simulated clock to the wall. */
static void pace(hs_motion_t *m)
{
    static struct timespec start;
    static int started;
    if (m->cfg.kind != HS_BUS_SOCKETCAN)
        return;
    if (!started) {
        clock_gettime(CLOCK_MONOTONIC, &start);
        started = 1;
    }
    struct timespec due = start;
    due.tv_sec += (time_t)(m->now_ms / 1000u);
    due.tv_nsec += (long)(m->now_ms % 1000u) * 1000000L;
    if (due.tv_nsec >= 1000000000L) {
        due.tv_sec++;
        due.tv_nsec -= 1000000000L;
    }
    /* Fallen behind the wall by more than a control period (the process
     * was not scheduled): re-anchor the simulated clock instead of running
     * the missed periods back to back, which would put SYNCs a fraction of
     * a millisecond apart on the bus and starve the drives. */
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    long long behind_ns = (long long)(now.tv_sec - due.tv_sec) * 1000000000LL + (now.tv_nsec - due.tv_nsec);
    long long period_ns = (long long)(m->robot->control_period_ms ? m->robot->control_period_ms : 1u) * 1000000LL;
    if (behind_ns > period_ns) {
        long long shift = start.tv_nsec + behind_ns;
        start.tv_sec += (time_t)(shift / 1000000000LL);
        start.tv_nsec = (long)(shift % 1000000000LL);
        m->reanchored++;
        return;
    }
    (void)clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &due, NULL);
}

static int at_boundary(const hs_motion_t *m)
{
    uint32_t p = m->robot->control_period_ms ? m->robot->control_period_ms : 1u;
    return m->now_ms % p == 0u;
}

static void period_work(hs_motion_t *m)
{
    uint32_t arrival_ms = 0;
    /* the operator's explicit fault reset (--fault-reset-at): nothing else
     * ever brings motion back after a fault */
    if (m->cfg.fault_reset_at_ms != 0u && !m->fault_reset_done && m->now_ms >= m->cfg.fault_reset_at_ms) {
        m->fault_reset_done = 1u;
        m->fault_reset_status = rb_co_master_fault_reset(&m->master, m->now_ms);
    }
    if (m->master.phase != RB_CO_PHASE_RUN) {
        /* the drives are stopped: once motion is allowed again it starts
         * from rest, through the ramp, not at the speed from before */
        rb_twist_t rest;
        memset(&rest, 0, sizeof rest);
        (void)rb_ramp_reset(&m->ramp, &rest);
    } else if (m->env_fresh && hs_envgate_fresh(&m->gate, m->now_ms, &arrival_ms)) {
        rb_twist_t tw;
        uint8_t scaled = 0;
        (void)rb_ramp_step(&m->ramp, &m->target, m->now_ms, &tw);
        /* as rb_app: what the ramp lets through is capped again, and the
         * ramp goes on from what the wheels get (an error zeroes tw) */
        (void)rb_envelope_output(&m->env, &m->ramp, &tw);
        m->twist = tw;
        m->last_kin = rb_kin_wheels(m->robot, &tw, m->wheel_cmd, &scaled);
        (void)rb_co_master_set_velocity(&m->master, m->wheel_cmd);
        /* as rb_app: freshness is the snapshot's arrival, not this period's */
        (void)rb_co_master_env_fresh(&m->master, arrival_ms);
    } else {
        /* as rb_app's control step without a fresh, valid snapshot: wheels 0
         * at once, the next start from rest, no env_fresh (the master latches
         * ENV_STALE once the newest is older than env_timeout_ms) */
        memset(&m->twist, 0, sizeof m->twist);
        memset(m->wheel_cmd, 0, sizeof m->wheel_cmd);
        (void)rb_ramp_reset(&m->ramp, &m->twist);
        (void)rb_co_master_set_velocity(&m->master, m->wheel_cmd);
    }
    drives_tick(m);
    (void)rb_co_master_process(&m->master, m->now_ms);
    m->periods++;
}

rb_status_t hs_motion_startup(hs_motion_t *m, uint32_t limit_ms)
{
    for (uint32_t i = 0; i < limit_ms; i++) {
        if (i > 0u) {
            m->now_ms++;
            m->now_us = (uint64_t)m->now_ms * 1000u;
        }
        pace(m);
        drives_tick(m);
        (void)rb_co_master_process(&m->master, m->now_ms);
        if (m->master.phase == RB_CO_PHASE_RUN) {
            m->startup_ms = m->now_ms;
            /* the first control step starts at the next period boundary */
            while (!at_boundary(m)) {
                m->now_ms++;
                m->now_us = (uint64_t)m->now_ms * 1000u;
                drives_tick(m);
                (void)rb_co_master_process(&m->master, m->now_ms);
            }
            (void)rb_co_master_env_fresh(&m->master, m->now_ms);
            return RB_OK;
        }
        if (m->master.phase == RB_CO_PHASE_STOP) {
            char why[96];
            hs_motion_describe(m, why, sizeof why);
            hs_diag_error("canopen", 0, "start-up failed at %u ms: %s", (unsigned)m->now_ms, why);
            return RB_ERR_FAULT;
        }
    }
    hs_diag_error("canopen", 0, "start-up did not complete within %u ms", (unsigned)limit_ms);
    return RB_ERR_TIMEOUT;
}

rb_status_t hs_motion_command(hs_motion_t *m, int32_t speed, int32_t phy, int32_t jog, int valid,
                              const rb_snapshot_t *snap)
{
    static const rb_snapshot_t none;
    rb_twist_t t;
    uint8_t scaled = 0;
    rb_status_t st = rb_kin_body(speed < 0 ? 0 : speed, phy, jog, &t);
    if (st == RB_OK)
        st = rb_kin_limit(m->robot, &t, &scaled);
    /* the envelope, as rb_app does it: caps of this snapshot, on the target */
    if (st == RB_OK)
        st = rb_envelope_command(&m->env, valid && snap != NULL ? snap : &none, &m->ramp.cur, m->robot, &t);
    if (st != RB_OK) {
        memset(&t, 0, sizeof t); /* unsure: stop */
        valid = 0;
    }
    m->target = t;
    m->scaled = scaled;
    m->env_fresh = (uint8_t)(valid != 0);
    if (!valid) {
        /* as on the board (rb_app): a rejected step zeroes the wheels at
         * once, it does not ramp down */
        memset(&t, 0, sizeof t);
        m->target = t;
        (void)rb_ramp_reset(&m->ramp, &t);
    }
    m->last_kin = st;
    return st;
}

rb_status_t hs_motion_snapshot(hs_motion_t *m, const rb_snapshot_t *snap)
{
    if (m == NULL || snap == NULL)
        return RB_ERR_NULL;
    return hs_envgate_arrive(&m->gate, snap, m->now_ms);
}

uint32_t hs_motion_chunk_ms(const hs_motion_t *m, uint32_t max_ms)
{
    uint32_t p = m->robot->control_period_ms ? m->robot->control_period_ms : 1u;
    uint32_t to_next = p - (m->now_ms % p);
    if (to_next > max_ms)
        to_next = max_ms;
    return to_next ? to_next : 1u;
}

rb_status_t hs_motion_advance(hs_motion_t *m, uint32_t ms)
{
    m->now_ms += ms;
    m->now_us = (uint64_t)m->now_ms * 1000u;
    pace(m);
    if (at_boundary(m))
        period_work(m);
    return m->master.phase == RB_CO_PHASE_STOP ? RB_ERR_FAULT : RB_OK;
}

rb_status_t hs_motion_body(const hs_motion_t *m, hs_body_t *body, int32_t wheel[RB_ROBOT_N_WHEELS])
{
    int32_t w[RB_ROBOT_N_WHEELS];
    for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++)
        w[i] = m->master.node[i].vel_sent;
    if (wheel != NULL)
        memcpy(wheel, w, sizeof w);
    rb_twist_t t;
    rb_status_t st = rb_kin_forward(m->robot, w, &t);
    if (st != RB_OK) {
        memset(body, 0, sizeof *body);
        return st;
    }
    body->fwd = (double)t.fwd / 16.0;
    body->right = (double)t.right / 16.0;
    body->jog = (double)t.jog / 16.0;
    return RB_OK;
}

void hs_motion_describe(const hs_motion_t *m, char *buf, size_t size)
{
    static const char *const phase[] = { "BOOT", "ENABLE", "RUN", "STOP" };
    const rb_co_master_t *c = &m->master;
    const char *p = c->phase < 4u ? phase[c->phase] : "?";
    if (c->fault)
        (void)snprintf(buf, size, "%s (fault %u node %u detail 0x%X)", p, (unsigned)c->fault,
                       (unsigned)c->fault_node, (unsigned)c->fault_detail);
    else
        (void)snprintf(buf, size, "%s", p);
}
