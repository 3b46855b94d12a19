/*
 * fuzz_master.c - libFuzzer harness: the CANopen master's receive path
 * (firmware/src/rb_co_*.c), any frame at any time in any drive state.
 *
 * The master runs through its public API on the bench of tests/canopen
 * (fault_port.c + three rb_drive_sim drives, reused unchanged), so it boots,
 * enables and runs as on a real bus; the fuzz input decides how long it
 * runs honestly first (BOOT, ENABLE or RUN), then interleaves:
 *   - arbitrary frames (11/29-bit, RTR, error flag, DLC 0..15) injected
 *     into its receive path, steered half the time to its own COB-IDs;
 *   - time advancing 1..32 ms (the bench steps 1 ms at a time);
 *   - bus-off on / off, busy mailboxes, a drive going mute or faulting,
 *     setpoints (also out of range), the app's stop and a fault reset.
 *
 * Invariants checked on every frame the master sends: no RPDO ever carries
 * a target velocity above max_wheel_vel; none carries a non-zero velocity
 * while a fault is latched or outside RUN; once a fault is latched the
 * phase is STOP until an explicit fault reset; process() returns only
 * RB_OK or RB_ERR_FAULT.
 */
#include <string.h>

#include "bench.h"
#include "fuzz_common.h"
#include "robutt_robot.h"

static bench_t g_b;

static int32_t rpdo_velocity(const rb_robot_t *r, const rb_can_frame_t *f)
{
    const uint8_t *p = &f->data[r->rpdo_vel_off];
    return (int32_t)((uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) |
                     ((uint32_t)p[3] << 24));
}

static int is_rpdo(const rb_robot_t *r, const rb_can_frame_t *f)
{
    if (f->flags & (RB_CAN_FLAG_EFF | RB_CAN_FLAG_ERR | RB_CAN_FLAG_RTR))
        return 0;
    for (unsigned k = 0; k < RB_ROBOT_N_WHEELS; k++)
        if (f->id == (uint32_t)r->rpdo.cob_base + r->wheel[k].node_id)
            return 1;
    return 0;
}

static int g_was_operational; /* the master's heartbeat said 05 in this run */

/* One bench millisecond with the invariants on what the master sent. */
static void step(bench_t *b)
{
    const rb_robot_t *r = b->robot;
    uint32_t from = b->fp.n_log;
    int faulted = b->m.fault != RB_CO_FAULT_NONE;
    int running = b->m.phase == RB_CO_PHASE_RUN;
    bench_step(b);
    FZ_CHECK(b->last == RB_OK || b->last == RB_ERR_FAULT);
    if (b->m.fault != RB_CO_FAULT_NONE)
        FZ_CHECK(b->m.phase == RB_CO_PHASE_STOP);
    if (faulted)
        FZ_CHECK(b->m.fault != RB_CO_FAULT_NONE); /* latched: nothing clears it by itself */
    for (uint32_t i = from; i < b->fp.n_log; i++) {
        const fp_log_t *e = &b->fp.log[i];
        if (e->dir == FP_TX && e->f.id == RB_CO_COB_HB + r->master_node_id && e->f.data[0] != RB_NMT_BOOTUP) {
            /* its own NMT state: pre-operational, then operational for good */
            FZ_CHECK(e->f.data[0] == b->m.nmt);
            FZ_CHECK(e->f.data[0] == RB_NMT_OPERATIONAL || !g_was_operational);
            g_was_operational |= e->f.data[0] == RB_NMT_OPERATIONAL;
        }
        if (e->dir == FP_TX && (e->f.id == RB_CO_COB_SYNC || is_rpdo(r, &e->f)))
            FZ_CHECK(b->m.nmt == RB_NMT_OPERATIONAL); /* no SYNC, no PDO while pre-operational */
        if (e->dir != FP_TX || !is_rpdo(r, &e->f))
            continue;
        FZ_CHECK(e->f.dlc == r->rpdo.dlc);
        int32_t v = rpdo_velocity(r, &e->f);
        FZ_CHECK(v >= -r->max_wheel_vel && v <= r->max_wheel_vel);
        if (faulted || !running)
            FZ_CHECK(v == 0);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    bench_t *b = &g_b;
    fz_in_t in = { data, size, 0 };
    const rb_robot_t *r = &rb_robot;
    bench_init(b, r);
    g_was_operational = 0;
    /* honest warm-up: 0 .. 1020 ms reaches BOOT, ENABLE or RUN */
    uint32_t warm = (uint32_t)fz_u8(&in) * 4u;
    for (uint32_t i = 0; i < warm; i++)
        step(b);
    for (uint32_t guard = 0; guard < 2048u && fz_more(&in); guard++) {
        if (b->fp.n_log + 256u > FP_LOG_LEN || b->fp.in_len + 16u > FP_QUEUE_LEN)
            break; /* the bench's log is full: stop before it stops recording */
        uint8_t op = fz_u8(&in);
        switch (op & 7u) {
        case 0:
        case 1:
        case 2: { /* a frame into the receive path */
            rb_can_frame_t f;
            memset(&f, 0, sizeof f);
            uint8_t sel = fz_u8(&in);
            f.flags = (uint8_t)((op >> 3) & 0x07u);
            if (sel & 0x80u) { /* one of ours: function code + a node id */
                static const uint32_t fc[] = { 0x000u, 0x080u, 0x180u, 0x200u, 0x580u, 0x600u, 0x700u, 0x280u };
                f.id = fc[sel & 7u] + ((sel >> 3) & 0x0Fu) % 5u;
                f.flags &= (uint8_t)~RB_CAN_FLAG_EFF;
            } else {
                f.id = fz_u32(&in);
            }
            f.id &= (f.flags & RB_CAN_FLAG_EFF) ? 0x1FFFFFFFu : 0x7FFu;
            f.dlc = (uint8_t)(fz_u8(&in) & 0x0Fu);
            for (unsigned k = 0; k < 8u; k++)
                f.data[k] = fz_u8(&in);
            fault_port_inject(&b->fp, &f);
            break;
        }
        case 3: { /* time passes */
            uint32_t ms = (uint32_t)(op >> 3) + 1u;
            for (uint32_t i = 0; i < ms; i++)
                step(b);
            break;
        }
        case 4: /* bus state, busy mailboxes */
            if (op & 0x08u)
                fault_port_set_bus_off(&b->fp, (op & 0x10u) != 0u);
            else
                b->fp.busy_sends = (uint32_t)(op >> 4);
            break;
        case 5: { /* setpoints, also out of range */
            int32_t w[RB_ROBOT_N_WHEELS];
            for (unsigned k = 0; k < RB_ROBOT_N_WHEELS; k++)
                w[k] = (op & 0x08u) ? (int32_t)fz_u32(&in) : (int32_t)(int16_t)fz_u16(&in) % (r->max_wheel_vel + 1);
            rb_status_t st = rb_co_master_set_velocity(&b->m, w);
            FZ_CHECK(st == RB_OK || st == RB_ERR_STATE || st == RB_ERR_FAULT || st == RB_ERR_ARG);
            break;
        }
        case 6: /* the app: environment feed on/off, stop, fault reset */
            switch ((op >> 3) & 3u) {
            case 0: b->feed_env = (uint8_t)!b->feed_env; break;
            case 1: (void)rb_co_master_stop(&b->m, op, b->now); break;
            default: {
                rb_status_t st = rb_co_master_fault_reset(&b->m, b->now);
                FZ_CHECK(st == RB_OK || st == RB_ERR_STATE || st == RB_ERR_FAULT);
                FZ_CHECK(st != RB_ERR_FAULT || b->m.phase == RB_CO_PHASE_STOP);
                break;
            }
            }
            break;
        default: { /* a drive misbehaves */
            unsigned k = (unsigned)(op >> 3) % RB_ROBOT_N_WHEELS;
            if (op & 0x40u) {
                b->d[k].mute = (uint8_t)!b->d[k].mute;
            } else {
                rb_can_frame_t out[4];
                uint8_t n = 0;
                fault_port_set_time(&b->fp, b->now);
                (void)rb_drive_sim_fault(&b->d[k], fz_u16(&in), b->now, out, 4u, &n);
                for (uint8_t i = 0; i < n; i++)
                    fault_port_inject(&b->fp, &out[i]);
            }
            break;
        }
        }
    }
    for (uint32_t i = 0; i < 100u && b->fp.n_log + 64u < FP_LOG_LEN; i++)
        step(b);
    rb_co_status_t st;
    FZ_CHECK(rb_co_master_status(&b->m, &st) == RB_OK);
    FZ_CHECK(st.phase <= RB_CO_PHASE_STOP);
    if (getenv("FUZZ_MASTER_TRACE") != NULL) /* to see which states an input reaches */
        fprintf(stderr, "master: warm-up %u ms, end %u ms, phase %u, fault %u node %u, rx %u malformed %u unexpected %u\n",
                (unsigned)warm, (unsigned)b->now, (unsigned)st.phase, (unsigned)st.fault, (unsigned)st.fault_node,
                (unsigned)st.cnt.rx_frames, (unsigned)st.cnt.malformed, (unsigned)st.cnt.unexpected);
    return 0;
}
