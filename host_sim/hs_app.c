/*
 * hs_app.c - replay and closed-loop run (see hs_app.h). Timing is split like
 * the paper's Tables IV and V:
 *   parse   input parsing (replay) or snapshot building (run; with
 *           --via-xml also writing and parsing the Table I text)
 *   lists   the engine's object list (hs_kb_snapshot)
 *   infer   rb_engine_step
 *   kincan  kinematics, ramp, CANopen master and the CAN port
 */
#define _POSIX_C_SOURCE 200809L
#include "hs_app.h"
#include "hs_download.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "hs_diag.h"
#include "hs_env.h"
#include "hs_env_write.h"
#include "hs_explain.h"
#include "hs_files.h"
#include "hs_kb.h"
#include "hs_motion.h"
#include "hs_output.h"
#include "hs_paths.h"
#include "hs_scenario.h"
#include "hs_sent.h"
#include "hs_stepout.h"
#include "hs_task.h"
#include "hs_vfh.h"
#include "hs_wb_rec.h"
#include "hs_world.h"
#include "rb_envlink.h"
#include "robutt_robot.h"

#define STARTUP_LIMIT_MS 20000u
/* Simulated time a run or a replay may span (docs/host-sim.md, "Limits"). */
#define HS_RUN_MAX_SIM_MS 3600000u

static uint32_t max_sim_ms(const hs_opts_t *o)
{
    return o->max_sim_ms != 0u && o->max_sim_ms < HS_RUN_MAX_SIM_MS ? o->max_sim_ms : HS_RUN_MAX_SIM_MS;
}

/* ---- timing ------------------------------------------------------------ */

enum { TM_PARSE = 0, TM_LISTS, TM_INFER, TM_KINCAN, TM_COUNT };
static const char *const k_tm_names[TM_COUNT] = { "parse", "lists", "inference", "kin_can" };

typedef struct {
    double sum[TM_COUNT + 1], max[TM_COUNT + 1]; /* [ns]; last = total */
    double cur[TM_COUNT];
    uint32_t n;
} timing_t;

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static void tm_close_step(timing_t *t)
{
    double total = 0.0;
    for (int i = 0; i < TM_COUNT; i++) {
        t->sum[i] += t->cur[i];
        if (t->cur[i] > t->max[i])
            t->max[i] = t->cur[i];
        total += t->cur[i];
        t->cur[i] = 0.0;
    }
    t->sum[TM_COUNT] += total;
    if (total > t->max[TM_COUNT])
        t->max[TM_COUNT] = total;
    t->n++;
}

static void tm_print(FILE *f, const timing_t *t, const char *parse_label)
{
    static const char *const label[TM_COUNT + 1] = { NULL, "list creation", "inference",
                                                     "kinematics + CAN", "total" };
    double n = t->n ? (double)t->n : 1.0;
    fprintf(f, "time per step [us]         mean       max\n");
    for (int i = 0; i <= TM_COUNT; i++)
        fprintf(f, "  %-22s %8.3f  %8.3f\n", i == 0 ? parse_label : label[i], t->sum[i] / n / 1e3,
                t->max[i] / 1e3);
}

static void tm_json(FILE *f, const timing_t *t)
{
    double n = t->n ? (double)t->n : 1.0;
    fprintf(f, "  \"time_us\": {");
    for (int i = 0; i <= TM_COUNT; i++)
        fprintf(f, "%s\"%s\": {\"mean\": %.3f, \"max\": %.3f, \"sum\": %.3f}", i ? ", " : "",
                i < TM_COUNT ? k_tm_names[i] : "total", t->sum[i] / n / 1e3, t->max[i] / 1e3, t->sum[i] / 1e3);
    fprintf(f, "}");
}

/* ---- helpers ---------------------------------------------------------- */

static int ensure_dir(const char *path)
{
    struct stat st;
    if (mkdir(path, 0777) == 0 || (errno == EEXIST && stat(path, &st) == 0 && S_ISDIR(st.st_mode)))
        return 0;
    hs_diag_error(path, 0, "cannot create folder: %s", strerror(errno == EEXIST ? ENOTDIR : errno));
    return -1;
}

static uint8_t g_node_ids[RB_ROBOT_N_WHEELS];

static hs_stepout_t g_steps; /* --out, --format (hs_stepout.h) */
static hs_explain_t g_explain; /* --explain */

static rb_status_t write_step(const hs_opts_t *o, const hs_step_out_t *s)
{
    (void)o;
    return hs_stepout_write(&g_steps, s);
}

/* --flash: the knowledge slots and the controller's SDO server (hs_download.h) */
static hs_download_t g_dl;
static uint8_t g_dl_open;

/* The engine on the knowledge it boots with: with --flash the newest slot
 * of the file that binds, else (and without --flash) the default (the
 * compiled-in image or --kb's, hs_kb.h). */
static int start_engine(const hs_opts_t *o, rb_engine_t *eng)
{
    const rb_kb_t *kb = hs_kb_tables();
    g_dl_open = 0;
    if (o->flash != NULL) {
        if (hs_download_open(&g_dl, o->flash, hs_kb_robot(), hs_kb_tables()) != RB_OK)
            return -1;
        g_dl_open = 1;
        kb = hs_download_boot_kb(&g_dl);
    }
    if (rb_engine_init(eng, kb) != RB_OK) {
        hs_diag_error("robutt-sim", 0, "the knowledge tables fail their self-check");
        return -1;
    }
    return 0;
}

/* Between two control steps: a downloaded image becomes the engine's. */
static void step_download(rb_engine_t *eng, const hs_motion_t *m, uint32_t step)
{
    if (g_dl_open && hs_download_step(&g_dl, eng, m->master.phase == (uint8_t)RB_CO_PHASE_RUN, step) != RB_OK)
        hs_diag_error("robutt-sim", 0, "step %u: a downloaded knowledge base no longer binds or the engine refused it; the default drives on",
                      (unsigned)step);
}

static int setup_motion(const hs_opts_t *o, hs_motion_t *m, hs_out_t *can_log)
{
    hs_motion_cfg_t cfg;
    memset(&cfg, 0, sizeof cfg);
    cfg.kind = HS_BUS_SIM;
    if (o->can_iface != NULL) {
        cfg.kind = HS_BUS_SOCKETCAN;
        cfg.iface = o->can_iface;
    } else if (o->can_in != NULL) {
        cfg.kind = HS_BUS_REPLAY;
        cfg.can_in = o->can_in;
    }
    memset(can_log, 0, sizeof *can_log);
    if (o->can_log != NULL && hs_out_open(can_log, o->can_log) != RB_OK)
        return -1;
    cfg.can_log = can_log->f;
    cfg.log_rx = o->can_log_rx;
    cfg.fault_reset_at_ms = o->fault_reset_at_ms;
    cfg.envelope = o->envelope;
    cfg.download = g_dl_open ? &g_dl : NULL;
    for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++)
        g_node_ids[i] = hs_kb_robot()->wheel[i].node_id;
    if (hs_motion_init(m, hs_kb_robot(), &cfg) != RB_OK) {
        hs_diag_error("robutt-sim", 0, "cannot set up the motion chain (robot table or CAN port)");
        return -1;
    }
    if (hs_motion_startup(m, STARTUP_LIMIT_MS) != RB_OK) {
        /* the bus was up and the master sent frames: the CAN log is the
         * record of the failed start-up, so it is kept (a set-up failure
         * above leaves no file) */
        (void)hs_out_commit(can_log);
        return -1;
    }
    return 0;
}

/* Run the motion chain until the clock reaches target_ms. */
static void motion_until(hs_motion_t *m, uint32_t target_ms, timing_t *tm)
{
    for (uint32_t guard = 0; m->now_ms < target_ms && guard < 100000000u; guard++) {
        uint32_t chunk = hs_motion_chunk_ms(m, target_ms - m->now_ms);
        double t0 = now_ns();
        (void)hs_motion_advance(m, chunk);
        tm->cur[TM_KINCAN] += now_ns() - t0;
    }
}

/* ---- replay ----------------------------------------------------------- */

typedef struct {
    const hs_opts_t *o;
    hs_motion_t *m;
    rb_engine_t eng;
    timing_t tm;
    uint32_t step, n_bad, n_defaulted;
    uint32_t t0_ms;          /* clock at the end of start-up */
    uint32_t last_ms;
    const char *input;       /* the file being read, for messages */
    double parse_start;
    int io_error;
    /* --emit-env */
    rb_can_port_t env_port;
    hs_canlog_writer_t env_log;
    hs_socketcan_t env_sc;
    hs_out_t env_file;
    uint64_t env_us;
    uint8_t emit;
    /* the step whose report waits for the bus: it is written once the next
     * step arrives (or the replay ends), with what the master sent meanwhile */
    uint8_t have_pending;
    hs_step_out_t pending;
    rb_output_t pending_out;
    char pending_limit_name[HS_NAME_MAX]; /* the envelope's object: env is gone when the step is written */
    uint8_t pending_valid;                /* g_snap holds the pending step's snapshot */
    hs_explain_t pending_explain;         /* --explain: the pending step's cells, with the objects' names */
} replay_t;

static rb_snapshot_t g_snap;
static replay_t g_rp;
static hs_wb_rec_t g_wb; /* --html */

/* A step's outputs to the motion chain (replay and closed loop alike): the
 * snapshot the envelope reads, then the roles' speed, direction and
 * rotation (hs_motion_command stops the robot on an invalid step). */
static void drive_step(hs_motion_t *m, const rb_output_t *out, int valid)
{
    const rb_kb_t *kb = hs_kb_tables();
    if (valid)
        (void)hs_motion_snapshot(m, &g_snap);
    (void)hs_motion_command(m, hs_kb_role(out, kb->role_speed), hs_kb_role(out, kb->role_direction),
                            hs_kb_role(out, kb->role_rotation), valid, &g_snap);
}

static void emit_env(replay_t *r, const rb_snapshot_t *snap, uint32_t at_ms)
{
    rb_can_frame_t frames[RB_ENVLINK_MAX_FRAMES];
    uint16_t n = 0;
    r->env_us = (uint64_t)at_ms * 1000u;
    rb_status_t st = rb_envlink_encode(snap, NULL, frames, RB_ENVLINK_MAX_FRAMES, &n);
    if (st != RB_OK) {
        hs_diag_error("emit-env", 0, "step %u: snapshot cannot be encoded (status %d)", (unsigned)r->step, (int)st);
        return;
    }
    for (uint16_t i = 0; i < n; i++) {
        for (int tries = 0; tries < 1000; tries++) {
            st = r->env_port.send(r->env_port.ctx, &frames[i]);
            if (st != RB_ERR_BUSY)
                break;
            struct timespec ts = { 0, 100000L };
            (void)nanosleep(&ts, NULL);
        }
        if (st != RB_OK) {
            hs_diag_error("emit-env", 0, "step %u: send failed (status %d)", (unsigned)r->step, (int)st);
            return;
        }
    }
}

/* Write the pending step with what the bus carries now: the velocities the
 * master last sent and, once it latched a stop, status stop and why. */
static rb_status_t flush_step(replay_t *r)
{
    if (!r->have_pending)
        return RB_OK;
    r->have_pending = 0;
    hs_sent_t sent;
    hs_sent_read(r->m, &sent);
    hs_step_out_t so = r->pending;
    if (sent.stopped) {
        so.engine = RB_ERR_FAULT;
        if (so.reason == NULL)
            so.reason = sent.reason;
    }
    so.wheel = sent.wheel;
    so.master = sent.master;
    /* the engine and g_snap still hold this step's state: the next step's
     * snapshot is built after the flush */
    hs_wb_rec_step(&g_wb, &so, &r->eng, r->pending_valid ? &g_snap : NULL, &r->m->master, NULL);
    return write_step(r->o, &so);
}

static int on_snapshot(void *ctx, const hs_env_t *env, rb_status_t st)
{
    replay_t *r = ctx;
    hs_motion_t *m = r->m;
    rb_output_t out;
    double t1 = now_ns();
    r->tm.cur[TM_PARSE] += t1 - r->parse_start;
    /* time of this step: the recording's t, or step * period */
    uint64_t rel64 = env->has_t ? (uint64_t)llround(env->t * 1000.0) : (uint64_t)r->step * r->o->period_ms;
    uint32_t limit_ms = max_sim_ms(r->o);
    if (rel64 > limit_ms && st == RB_OK) {
        /* every simulated ms costs a period of work and of CAN log: a replay
         * spans at most limit_ms, so its run time stays bounded */
        hs_diag_error(env->file != NULL ? env->file : r->input, env->line, "step %u at %.3f s is past the replay limit of %u s of simulated time",
                      (unsigned)r->step, (double)rel64 / 1000.0, (unsigned)(limit_ms / 1000u));
        st = RB_ERR_RANGE;
    }
    if (rel64 > limit_ms)
        rel64 = (uint64_t)(r->last_ms - r->t0_ms); /* the clock stays where it is */
    uint32_t rel_ms = (uint32_t)rel64;
    uint32_t at_ms = r->t0_ms + rel_ms;
    if (at_ms < r->last_ms)
        at_ms = r->last_ms; /* time never runs backwards */
    motion_until(m, at_ms, &r->tm);
    r->last_ms = at_ms;
    if (flush_step(r) != RB_OK)
        r->io_error = 1;
    rb_status_t est = st;
    const char *reason = NULL;
    double t2 = now_ns();
    if (st == RB_OK)
        est = hs_kb_snapshot(env, r->step, &g_snap);
    double t3 = now_ns();
    step_download(&r->eng, m, r->step);
    if (est == RB_OK) {
        est = rb_engine_step(&r->eng, &g_snap, &out);
        if (est != RB_OK && est != RB_DEFAULTED)
            reason = "snapshot rejected by the engine";
    } else {
        hs_kb_safe_output(&out);
        reason = "input error";
    }
    if (est == RB_DEFAULTED)
        r->n_defaulted++;
    double t4 = now_ns();
    r->tm.cur[TM_LISTS] += t3 - t2;
    r->tm.cur[TM_INFER] += t4 - t3;
    int valid = est == RB_OK || est == RB_DEFAULTED;
    if (!valid)
        r->n_bad++;
    drive_step(m, &out, valid);
    r->tm.cur[TM_KINCAN] += now_ns() - t4;
    tm_close_step(&r->tm);
    if (r->emit && valid)
        emit_env(r, &g_snap, rel_ms);
    hs_step_out_t so = { r->step, (double)rel_ms / 1000.0, valid ? est : RB_ERR_ARG, reason, NULL, NULL, g_node_ids,
                         NULL, hs_output_limit(&m->env, env), NULL };
    r->pending = so;
    r->pending_out = out;
    r->pending.out = &r->pending_out;
    if (so.limit.object != NULL) {
        (void)snprintf(r->pending_limit_name, sizeof r->pending_limit_name, "%s", so.limit.object);
        r->pending.limit.object = r->pending_limit_name;
    }
    r->pending_valid = (uint8_t)valid;
    if (r->o->explain) {
        r->pending_explain.n = 0u;
        if (valid)
            (void)hs_explain_cells(&r->eng, &g_snap, env, &r->pending_explain);
        r->pending.explain = &r->pending_explain;
    }
    r->have_pending = 1;
    r->step++;
    r->parse_start = now_ns();
    if (!valid && r->o->strict)
        return 1;
    return r->io_error;
}

static int open_emit(replay_t *r, const char *target)
{
    size_t n = strlen(target);
    if (strchr(target, '/') != NULL || (n > 4u && strcmp(target + n - 4, ".log") == 0)) {
        if (hs_out_open(&r->env_file, target) != RB_OK)
            return -1;
        if (hs_canlog_writer_init(&r->env_log, r->env_file.f, "can0", &r->env_us, NULL, &r->env_port) != RB_OK)
            return -1;
    } else if (hs_socketcan_open(&r->env_sc, target, &r->env_port) != RB_OK) {
        return -1;
    }
    r->emit = 1;
    return 0;
}

int hs_replay(const hs_opts_t *o, const char *const *inputs, int n_inputs)
{
    static hs_motion_t m;
    replay_t *r = &g_rp;
    memset(r, 0, sizeof *r);
    r->o = o;
    r->m = &m;
    hs_out_t can_log;
    memset(&can_log, 0, sizeof can_log);
    int rc = HS_EXIT_OK;
    if (hs_paths_check(o, inputs, n_inputs) != 0)
        return HS_EXIT_USAGE;
    if (o->out != NULL && strcmp(o->out, "-") != 0 && ensure_dir(o->out) != 0)
        return HS_EXIT_USAGE;
    hs_stepout_init(&g_steps, o->out, o->format);
    if (start_engine(o, &r->eng) != 0)
        return HS_EXIT_USAGE;
    if (o->emit_env != NULL && open_emit(r, o->emit_env) != 0) {
        rc = HS_EXIT_USAGE;
        goto done;
    }
    if (setup_motion(o, &m, &can_log) != 0) {
        rc = HS_EXIT_USAGE;
        goto done;
    }
    r->t0_ms = m.now_ms;
    r->last_ms = m.now_ms;
    if (hs_wb_rec_open(&g_wb, o->html, "replay", NULL, NULL, NULL) != RB_OK) {
        rc = HS_EXIT_USAGE;
        goto done;
    }
    for (int i = 0; i < n_inputs; i++) {
        r->parse_start = now_ns();
        r->input = inputs[i];
        rb_status_t st = hs_env_read_path(inputs[i], &hs_kb_classes, on_snapshot, r);
        if (st == RB_ERR_STATE || (st != RB_OK && o->strict)) {
            /* the callback stops after the bad step, which is then counted */
            if (!r->io_error && o->strict && st == RB_ERR_STATE && r->step > 0u)
                fprintf(stderr, "robutt-sim: --strict: stopped at the bad step %u\n", (unsigned)(r->step - 1u));
            else if (!r->io_error && o->strict)
                fprintf(stderr, "robutt-sim: --strict: stopped at %s\n", inputs[i]);
            rc = r->io_error ? HS_EXIT_USAGE : HS_EXIT_INPUT;
            break;
        }
        if (st == RB_ERR_IO)
            rc = HS_EXIT_USAGE;
        else if (st != RB_OK && rc == HS_EXIT_OK)
            rc = HS_EXIT_INPUT;
    }
    /* let the last command reach the bus */
    motion_until(&m, r->last_ms + 2u * hs_kb_robot()->control_period_ms, &r->tm);
    if (flush_step(r) != RB_OK || hs_stepout_close(&g_steps) != RB_OK)
        rc = HS_EXIT_USAGE;
    if (r->n_bad > 0u && rc == HS_EXIT_OK)
        rc = HS_EXIT_INPUT;
    hs_sent_t sent;
    hs_sent_read(&m, &sent);
    if (hs_sent_report_stop(&sent) && rc == HS_EXIT_OK)
        rc = HS_EXIT_STOPPED;
    if (hs_wb_rec_close(&g_wb, NULL, NULL) != RB_OK)
        rc = HS_EXIT_USAGE;
    if (!o->quiet) {
        FILE *f = (o->out != NULL && strcmp(o->out, "-") == 0) ? stderr : stdout;
        char ms[96];
        hs_motion_describe(&m, ms, sizeof ms);
        fprintf(f, "replay: %u steps, %u safe stops (input errors), %u with defaulted outputs\n",
                (unsigned)r->step, (unsigned)r->n_bad, (unsigned)r->n_defaulted);
        fprintf(f, "CANopen: start-up %u ms (simulated), master %s\n", (unsigned)m.startup_ms, ms);
        tm_print(f, &r->tm, "parsing");
    }
    if (o->out != NULL && strcmp(o->out, "-") == 0 && hs_flush_stream(stdout, "stdout") != RB_OK)
        rc = HS_EXIT_USAGE;
    if (hs_out_commit(&can_log) != RB_OK || hs_out_commit(&r->env_file) != RB_OK)
        rc = HS_EXIT_USAGE;
done:
    hs_motion_close(&m);
    if (g_dl_open)
        hs_download_close(&g_dl);
    /* a failed start-up (or anything above that jumped here) leaves no file */
    hs_out_abort(&can_log);
    hs_out_abort(&r->env_file);
    if (r->emit && r->env_file.path == NULL)
        hs_socketcan_close(&r->env_sc);
    return rc;
}

/* ---- closed loop ------------------------------------------------------ */

typedef struct {
    hs_env_t env;
    int ok;
} capture_t;

static int capture_env(void *ctx, const hs_env_t *env, rb_status_t st)
{
    capture_t *c = ctx;
    c->ok = st == RB_OK;
    if (c->ok)
        c->env = *env;
    return 0;
}

static void json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"' || *s == '\\')
            fputc('\\', f);
        if ((unsigned char)*s >= 0x20u)
            fputc(*s, f);
    }
    fputc('"', f);
}

static hs_scenario_t g_sc;
static hs_world_t g_world;
static hs_judge_t g_judge;
static capture_t g_cap;
static char g_xml[1u << 16];

int hs_run(const hs_opts_t *o, const char *scenario)
{
    static hs_motion_t m;
    static rb_engine_t eng;
    hs_scenario_t *sc = &g_sc;
    hs_world_t *w = &g_world;
    timing_t tm;
    memset(&tm, 0, sizeof tm);
    const char *const inputs[1] = { scenario };
    if (hs_paths_check(o, inputs, 1) != 0)
        return HS_EXIT_USAGE;
    /* obstacles are the classes the robot description lists (robot.xml <envelope>) */
    if (hs_scenario_load(scenario, &hs_kb_classes, hs_kb_robot()->envelope.classes, sc) != RB_OK)
        return HS_EXIT_INPUT;
    if (o->time_slice > 0.0) {
        if (!(o->time_slice >= 0.001 && o->time_slice <= 1.0) ||
            fabs(o->time_slice * 1000.0 - round(o->time_slice * 1000.0)) > 1e-9) {
            hs_diag_error("robutt-sim", 0, "--time-slice: %g is not a whole number of ms in [0.001, 1] s",
                          o->time_slice);
            return HS_EXIT_USAGE;
        }
        sc->time_slice = o->time_slice;
    }
    if (o->timeout_loops > 0u)
        sc->timeout_loops = o->timeout_loops;
    uint32_t slice_ms = (uint32_t)llround(sc->time_slice * 1000.0);
    if ((double)sc->timeout_loops * (double)slice_ms > max_sim_ms(o)) {
        /* the run's cost is its simulated time (one control period at a
         * time): bounded so that every run ends within docs/host-sim.md's
         * stated worst case */
        hs_diag_error(scenario, 0, "%u loops of %u ms are %.0f s of simulated time, above the limit of %u s",
                      (unsigned)sc->timeout_loops, (unsigned)slice_ms,
                      (double)sc->timeout_loops * (double)slice_ms / 1000.0, (unsigned)(max_sim_ms(o) / 1000u));
        return HS_EXIT_INPUT;
    }
    if (start_engine(o, &eng) != 0)
        return HS_EXIT_USAGE;
    if (o->env_out != NULL && ensure_dir(o->env_out) != 0)
        return HS_EXIT_USAGE;
    if (o->out != NULL && strcmp(o->out, "-") != 0 && ensure_dir(o->out) != 0)
        return HS_EXIT_USAGE;
    hs_stepout_init(&g_steps, o->out, o->format);
    hs_out_t trace_out, can_log;
    memset(&trace_out, 0, sizeof trace_out);
    FILE *trace = NULL;
    int rc = HS_EXIT_OK;
    if (setup_motion(o, &m, &can_log) != 0) {
        rc = HS_EXIT_USAGE;
        goto done;
    }
    /* outputs only once the start-up succeeded */
    if (o->trace != NULL) {
        if (hs_out_open(&trace_out, o->trace) != RB_OK) {
            rc = HS_EXIT_USAGE;
            goto done;
        }
        trace = trace_out.f;
    }
    hs_world_init(w, sc);
    hs_judge_init(&g_judge, sc);
    if (hs_wb_rec_open(&g_wb, o->html, "run", sc, scenario, w) != RB_OK) {
        rc = HS_EXIT_USAGE;
        goto done;
    }
    if (trace != NULL) {
        fprintf(trace, "loop,t,x,y,heading");
        for (int i = 0; i < hs_kb_tables()->n_outvars; i++)
            fprintf(trace, ",%s", hs_kb_out_names[i]);
        for (int i = 0; i < RB_ROBOT_N_WHEELS; i++)
            fprintf(trace, ",wheel%d", i);
        fprintf(trace, ",status,clearance,target_gap,envelope_cut");
        for (int i = 0; i < hs_kb_tables()->n_behaviours; i++)
            fprintf(trace, ",%s", hs_kb_behaviour_names[i]);
        fprintf(trace, ",canopen\n0,0.000000,%.3f,%.3f,%.3f", w->pose.x, w->pose.y, w->pose.heading);
        for (int i = 0; i < hs_kb_tables()->n_outvars + RB_ROBOT_N_WHEELS; i++)
            fprintf(trace, ",0");
        fprintf(trace, ",start,%.3f,%.3f,0", w->min_clearance, w->target_gap);
        for (int i = 0; i < hs_kb_tables()->n_behaviours; i++)
            fprintf(trace, ",0");
        fprintf(trace, ",RUN\n");
    }
    hs_outcome_t outcome = HS_RUNNING;
    uint32_t loops = 0, n_bad = 0;
    for (uint32_t loop = 0; loop < sc->timeout_loops && outcome == HS_RUNNING; loop++) {
        rb_output_t out;
        const char *reason = NULL;
        /* 1. the robot-centred snapshot */
        double t0 = now_ns();
        static hs_env_t env;
        hs_world_snapshot(w, &env);
        int env_ok = 1;
        if (o->via_xml || o->env_out != NULL) {
            size_t len = 0;
            if (hs_env_write_buffer(g_xml, sizeof g_xml, &len, &env, &hs_kb_classes, 1) != RB_OK) {
                hs_diag_error(scenario, 0, "loop %u: snapshot does not fit the text buffer", (unsigned)loop);
                env_ok = 0;
            } else {
                if (o->env_out != NULL) {
                    char path[4096];
                    (void)snprintf(path, sizeof path, "%s/env-%06u.xml", o->env_out, (unsigned)loop);
                    if (hs_write_file(path, g_xml, len) != RB_OK) {
                        rc = HS_EXIT_USAGE; /* the message is printed; the run ends here */
                        break;
                    }
                }
                if (o->via_xml) {
                    (void)hs_env_read_buffer("snapshot", g_xml, len, &hs_kb_classes, capture_env, &g_cap);
                    env_ok = g_cap.ok;
                    if (env_ok)
                        env = g_cap.env;
                }
            }
        }
        double t1 = now_ns();
        /* 2. the engine's list, 3. inference */
        rb_status_t est = env_ok ? hs_kb_snapshot(&env, loop, &g_snap) : RB_ERR_ARG;
        double t2 = now_ns();
        step_download(&eng, &m, loop);
        if (est == RB_OK) {
            /* --planner vfh: the sweep's comparison planner instead of the KB (hs_vfh.h) */
            est = o->planner_vfh ? hs_vfh_step(&env, sc, &out) : rb_engine_step(&eng, &g_snap, &out);
            if (est != RB_OK && est != RB_DEFAULTED)
                reason = "snapshot rejected by the engine";
        } else {
            hs_kb_safe_output(&out);
            reason = "input error";
        }
        double t3 = now_ns();
        int valid = est == RB_OK || est == RB_DEFAULTED;
        if (!valid)
            n_bad++;
        tm.cur[TM_PARSE] += t1 - t0;
        tm.cur[TM_LISTS] += t2 - t1;
        tm.cur[TM_INFER] += t3 - t2;
        /* 4. kinematics + CAN, while the world moves */
        drive_step(&m, &out, valid);
        tm.cur[TM_KINCAN] += now_ns() - t3;
        int32_t wheel[RB_ROBOT_N_WHEELS] = { 0, 0, 0 };
        double loop_t0 = w->t;
        for (uint32_t left = slice_ms; left > 0u && outcome == HS_RUNNING;) {
            uint32_t chunk = hs_motion_chunk_ms(&m, left);
            hs_body_t body;
            (void)hs_motion_body(&m, &body, wheel);
            outcome = hs_world_advance(w, &body, (double)chunk / 1000.0);
            double t4 = now_ns();
            (void)hs_motion_advance(&m, chunk);
            tm.cur[TM_KINCAN] += now_ns() - t4;
            left -= chunk;
        }
        tm_close_step(&tm);
        hs_judge_loop(&g_judge, w, w->t - loop_t0);
        loops = loop + 1u;
        /* every report shows what the bus carried at the end of the loop */
        hs_sent_t sent;
        hs_sent_read(&m, &sent);
        hs_step_out_t so = { loop, w->t, valid ? est : RB_ERR_ARG, reason, &out, sent.wheel, g_node_ids, sent.master,
                             hs_output_limit(&m.env, &env), NULL };
        if (sent.stopped) {
            so.engine = RB_ERR_FAULT;
            if (so.reason == NULL)
                so.reason = sent.reason;
        }
        if (o->explain) {
            g_explain.n = 0u;
            if (valid && !o->planner_vfh)
                (void)hs_explain_cells(&eng, &g_snap, &env, &g_explain);
            so.explain = &g_explain;
        }
        if (write_step(o, &so) != RB_OK) {
            rc = HS_EXIT_USAGE;
            break;
        }
        hs_wb_rec_step(&g_wb, &so, &eng, valid ? &g_snap : NULL, &m.master, w);
        if (trace != NULL) {
            fprintf(trace, "%u,%.6f,%.3f,%.3f,%.3f", (unsigned)loops, w->t, w->pose.x, w->pose.y, w->pose.heading);
            for (int i = 0; i < hs_kb_tables()->n_outvars; i++)
                fprintf(trace, ",%.4f", (double)out.value[i] / 16.0);
            for (int i = 0; i < RB_ROBOT_N_WHEELS; i++)
                fprintf(trace, ",%d", (int)sent.wheel[i]);
            fprintf(trace, ",%s,%.3f,%.3f,%.4f", hs_output_status(so.engine), w->min_clearance, w->target_gap,
                    so.limit.cut);
            for (int i = 0; i < hs_kb_tables()->n_behaviours; i++)
                fprintf(trace, ",%.6f", (double)out.activation[i] / 32768.0);
            fprintf(trace, ",%s\n", sent.stopped ? "STOP" : "RUN");
        }
    }
    if (hs_stepout_close(&g_steps) != RB_OK)
        rc = HS_EXIT_USAGE;
    outcome = hs_judge_end(&g_judge, outcome);
    hs_sent_t end;
    hs_sent_read(&m, &end);
    if (rc == HS_EXIT_OK)
        rc = hs_outcome_success(outcome) ? HS_EXIT_OK
             : outcome == HS_COLLISION   ? HS_EXIT_COLLISION
             : outcome == HS_OUT_OF_BAND ? HS_EXIT_OUT_OF_BAND
                                         : HS_EXIT_TIMEOUT;
    /* it did not run out of time or out of its band: the master stopped it.
     * follow and survive are judged at the timeout, so a robot the master
     * stopped has done neither, whatever the verdict says */
    if (hs_sent_report_stop(&end) &&
        (rc == HS_EXIT_TIMEOUT || rc == HS_EXIT_OUT_OF_BAND || outcome == HS_IN_BAND || outcome == HS_SURVIVED))
        rc = HS_EXIT_STOPPED;
    char master[96];
    hs_motion_describe(&m, master, sizeof master);
    const char *hit = w->hit >= 0 ? sc->obj[w->hit].name : NULL;
    if (hs_wb_rec_close(&g_wb, hs_outcome_name(outcome), hit) != RB_OK)
        rc = HS_EXIT_USAGE;
    if (!o->quiet) {
        FILE *f = (o->out != NULL && strcmp(o->out, "-") == 0) ? stderr : stdout;
        fprintf(f, "scenario %s (%u objects; kb %s %.16s; time slice %.3f s)\n", sc->name, (unsigned)sc->n_obj,
                hs_kb_image()->name, hs_kb_fingerprint(), sc->time_slice);
        fprintf(f, "  outcome            %s%s%s\n", hs_outcome_name(outcome), hit ? " with " : "", hit ? hit : "");
        hs_judge_print(f, &g_judge);
        fprintf(f, "  loops              %u\n", (unsigned)loops);
        fprintf(f, "  simulated time     %.3f s\n", w->t);
        fprintf(f, "  path length        %.1f mm\n", w->path_length);
        if (isfinite(w->min_clearance))
            fprintf(f, "  min clearance      %.1f mm\n", w->min_clearance);
        else
            fprintf(f, "  min clearance      - (no obstacles)\n");
        fprintf(f, "  final pose         x %.1f mm, y %.1f mm, heading %.1f deg\n", w->pose.x, w->pose.y,
                w->pose.heading);
        fprintf(f, "  safe stops         %u\n", (unsigned)n_bad);
        fprintf(f, "  envelope           %s, %u limited steps\n", m.env.enabled ? "on" : "off",
                (unsigned)m.env.limited_steps);
        fprintf(f, "  CANopen            start-up %u ms (simulated), master %s\n", (unsigned)m.startup_ms, master);
        tm_print(f, &tm, "snapshot building");
    }
    if (o->result != NULL) {
        hs_out_t res;
        if (hs_out_open(&res, o->result) != RB_OK) {
            rc = HS_EXIT_USAGE;
        } else {
            FILE *f = res.f;
            fprintf(f, "{\n  \"scenario\": ");
            json_string(f, sc->name);
            fprintf(f, ",\n  \"kb\": ");
            json_string(f, hs_kb_image()->name);
            fprintf(f, ",\n  \"kb_fingerprint\": \"%s\",\n", hs_kb_fingerprint());
            fprintf(f, "  \"outcome\": \"%s\",\n", hs_outcome_name(outcome));
            fprintf(f, "  \"hit\": ");
            if (hit)
                json_string(f, hit);
            else
                fprintf(f, "null");
            fprintf(f, ",\n  \"loops\": %u,\n  \"time_slice_s\": %.3f,\n  \"sim_time_s\": %.6f,\n", (unsigned)loops,
                    sc->time_slice, w->t);
            fprintf(f, "  \"path_length_mm\": %.3f,\n", w->path_length);
            if (isfinite(w->min_clearance))
                fprintf(f, "  \"min_clearance_mm\": %.3f,\n", w->min_clearance);
            else
                fprintf(f, "  \"min_clearance_mm\": null,\n"); /* no obstacles */
            if (isfinite(w->target_gap))
                fprintf(f, "  \"target_gap_mm\": %.3f,\n", w->target_gap);
            else
                fprintf(f, "  \"target_gap_mm\": null,\n"); /* no goal object (survive) */
            hs_judge_json(f, &g_judge);
            fprintf(f, "  \"final_pose\": {\"x\": %.3f, \"y\": %.3f, \"heading\": %.3f},\n", w->pose.x, w->pose.y,
                    w->pose.heading);
            fprintf(f, "  \"safe_stops\": %u,\n  \"startup_ms\": %u,\n  \"master\": ", (unsigned)n_bad,
                    (unsigned)m.startup_ms);
            json_string(f, master);
            fprintf(f, ",\n  \"stopped\": %s,\n  \"stop_reason\": ", end.stopped ? "true" : "false");
            if (end.stopped)
                json_string(f, end.reason);
            else
                fprintf(f, "null");
            fprintf(f, ",\n  \"wheels_sent\": [");
            for (unsigned i = 0; i < RB_ROBOT_N_WHEELS; i++)
                fprintf(f, "%s%d", i ? ", " : "", (int)end.wheel[i]);
            fprintf(f, "]");
            fprintf(f, ",\n  \"envelope\": %s,\n  \"limited_steps\": %u", m.env.enabled ? "true" : "false",
                    (unsigned)m.env.limited_steps);
            fprintf(f, ",\n");
            tm_json(f, &tm);
            fprintf(f, "\n}\n");
            if (hs_out_commit(&res) != RB_OK)
                rc = HS_EXIT_USAGE;
        }
    }
    if (o->out != NULL && strcmp(o->out, "-") == 0 && hs_flush_stream(stdout, "stdout") != RB_OK)
        rc = HS_EXIT_USAGE;
    if (hs_out_commit(&trace_out) != RB_OK || hs_out_commit(&can_log) != RB_OK)
        rc = HS_EXIT_USAGE;
done:
    hs_motion_close(&m);
    if (g_dl_open)
        hs_download_close(&g_dl);
    hs_out_abort(&trace_out); /* only after a failure: the commits above cleared them */
    hs_out_abort(&can_log);
    return rc;
}
