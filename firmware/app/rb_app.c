/*
 * rb_app.c - the portable main loop of the onboard controller (rb_app.h).
 */
#include "rb_app.h"

#include <stddef.h>

#if !defined(RB_KB_ROLE_SPEED) || !defined(RB_KB_ROLE_DIRECTION) || !defined(RB_KB_ROLE_ROTATION)
#error "robutt_kb.h must name the motion roles RB_KB_ROLE_SPEED / _DIRECTION / _ROTATION"
#endif

/* ---- The tap: perception frames to the decoder, the rest to the master - */

static rb_status_t tap_recv(void *ctx, rb_can_frame_t *frame)
{
    rb_app_t *app = (rb_app_t *)ctx;
    if (app == NULL || frame == NULL) {
        return RB_ERR_NULL;
    }
    for (uint16_t i = 0; i < RB_APP_TAP_SCAN; i++) {
        rb_status_t st = app->bus->recv(app->bus->ctx, frame);
        if (st != RB_OK) {
            return st; /* RB_NO_DATA or a port error: the master handles it */
        }
        if (app->dl != NULL && rb_co_sdo_server_rx(&app->dl->node.server, frame, app->now_ms) == RB_OK) {
            continue; /* a request to the controller's own SDO server */
        }
        st = rb_envlink_rx_frame(&app->link, frame, app->now_ms);
        if (st == RB_NO_DATA) {
            return RB_OK; /* not a perception frame: the master's */
        }
        if (st != RB_OK) {
            app->cnt.link_errors++;
        }
    }
    return RB_NO_DATA; /* scan bound reached; the rest waits for the next call */
}

static rb_status_t tap_send(void *ctx, const rb_can_frame_t *frame)
{
    rb_app_t *app = (rb_app_t *)ctx;
    if (app == NULL) {
        return RB_ERR_NULL;
    }
    return app->bus->send(app->bus->ctx, frame);
}

static rb_status_t tap_bus_state(void *ctx, rb_bus_state_t *state)
{
    rb_app_t *app = (rb_app_t *)ctx;
    if (app == NULL) {
        return RB_ERR_NULL;
    }
    return app->bus->bus_state(app->bus->ctx, state);
}

static rb_status_t tap_recover(void *ctx)
{
    rb_app_t *app = (rb_app_t *)ctx;
    if (app == NULL) {
        return RB_ERR_NULL;
    }
    if (app->bus->recover == NULL) {
        return RB_OK; /* the controller recovers by itself */
    }
    return app->bus->recover(app->bus->ctx);
}

/* ---- Init ----------------------------------------------------------------- */

rb_status_t rb_app_init(rb_app_t *app, const rb_kb_t *kb, const rb_robot_t *robot,
                        const rb_can_port_t *bus, uint8_t after_watchdog, uint32_t now_ms)
{
    if (app == NULL || kb == NULL || robot == NULL || bus == NULL || bus->send == NULL ||
        bus->recv == NULL || bus->bus_state == NULL) {
        return RB_ERR_NULL;
    }
    app->fatal = 1; /* until everything below succeeded */
    app->robot = robot;
    app->bus = bus;
    app->dl = NULL;
    app->tap.ctx = app;
    app->tap.send = tap_send;
    app->tap.recv = tap_recv;
    app->tap.bus_state = tap_bus_state;
    app->tap.recover = tap_recover;
    app->now_ms = now_ms;
    app->started = 0;
    app->last_snapshot_ok = 0;
    app->reserved = 0;
    app->last_status = RB_OK;
    app->cnt = (rb_app_counters_t){0};
    for (uint16_t i = 0; i < RB_ROBOT_N_WHEELS; i++) {
        app->wheel_vel[i] = 0;
    }
    if (robot->control_period_ms == 0u || robot->env_timeout_ms == 0u) {
        return RB_ERR_ARG;
    }
    rb_status_t st = rb_envlink_rx_init(&app->link, robot->env_timeout_ms);
    if (st == RB_OK) {
        st = rb_engine_init(&app->eng, kb);
    }
    if (st == RB_OK) {
        st = rb_ramp_init(&app->ramp, robot);
    }
    if (st == RB_OK) {
        st = rb_envelope_init(&app->env, robot);
    }
    if (st == RB_OK) {
        st = rb_co_master_init(&app->master, robot, &app->tap);
    }
    if (st != RB_OK) {
        return st;
    }
    if (after_watchdog != 0u) {
        (void)rb_co_master_stop(&app->master, RB_APP_STOP_WATCHDOG, now_ms);
    }
    app->next_step_ms = now_ms;
    app->last_step_ms = now_ms;
    app->fatal = 0;
    return RB_OK;
}

/* ---- Knowledge download ------------------------------------------------------ */

/* The engine on a slot's tables (bound again from the slot); if they do
 * not bind or the engine refuses them, the default. */
static rb_status_t engine_to(rb_app_t *app, uint8_t slot)
{
    rb_app_download_t *dl = app->dl;
    const rb_kb_t *kb = rb_kb_binder_activate(dl->binder, dl->store, slot, dl->default_kb);
    rb_status_t st = kb != NULL ? rb_engine_init(&app->eng, kb) : RB_ERR_KB;
    if (st != RB_OK) {
        dl->refused_tables++;
        (void)rb_engine_init(&app->eng, dl->default_kb); /* checked at boot: the safe fallback */
        return st;
    }
    dl->activations++;
    return RB_OK;
}

rb_status_t rb_app_attach_download(rb_app_t *app, rb_app_download_t *dl, rb_kb_store_t *store,
                                   rb_kb_binder_t *binder, const rb_kb_t *default_kb)
{
    if (app == NULL || dl == NULL || store == NULL || binder == NULL || default_kb == NULL) {
        return RB_ERR_NULL;
    }
    dl->store = store;
    dl->binder = binder;
    dl->default_kb = default_kb;
    dl->activations = 0u;
    dl->refused_tables = 0u;
    rb_status_t st = rb_kb_node_init(&dl->node, store, default_kb->fingerprint, app->bus,
                                     app->robot->master_node_id, RB_APP_SDO_BLKSIZE, RB_APP_SDO_TIMEOUT_MS);
    if (st != RB_OK) {
        return st;
    }
    app->dl = dl;
    return store->active == RB_KB_SLOT_DEFAULT ? RB_OK : engine_to(app, store->active);
}

/* Between two control steps: a committed image becomes the engine's (or
 * 0x1F51 = 2 asked for a reset); the drives' state for the next erase. */
static void download_boundary(rb_app_t *app)
{
    uint8_t slot = RB_KB_SLOT_DEFAULT;
    app->dl->node.objects.driving = (uint8_t)(app->master.phase == (uint8_t)RB_CO_PHASE_RUN);
    if (rb_kb_download_boundary(&app->dl->node.objects, &slot) == RB_OK) {
        (void)engine_to(app, slot);
    }
}

/* ---- One control step ----------------------------------------------------- */

static void zero_wheels(rb_app_t *app)
{
    for (uint16_t i = 0; i < RB_ROBOT_N_WHEELS; i++) {
        app->wheel_vel[i] = 0;
    }
    (void)rb_ramp_reset(&app->ramp, NULL); /* the next start ramps up from rest */
}

static rb_status_t control_step(rb_app_t *app, uint32_t now_ms)
{
    /* 1. newest snapshot */
    const rb_snapshot_t *snap = NULL;
    rb_status_t st = rb_envlink_rx_peek(&app->link, now_ms, &snap);
    app->cnt.steps++;
    if (st != RB_OK) {
        app->cnt.stale++;
        app->last_snapshot_ok = 0;
        zero_wheels(app);
        return st;
    }
    /* 2. inference */
    st = rb_engine_step(&app->eng, snap, &app->out);
    if (st != RB_OK && st != RB_DEFAULTED) {
        if (st == RB_ERR_NULL || st == RB_ERR_KB) {
            app->fatal = 1; /* our own state is broken, not the world */
        }
        app->cnt.engine_errors++;
        app->last_snapshot_ok = 0;
        zero_wheels(app);
        return st;
    }
    /* 3. kinematics: polar command -> reachable twist -> ramp -> wheels */
    rb_twist_t tw;
    st = rb_kin_body(rb_output_role(app->eng.kb, &app->out, app->eng.kb->role_speed),
                     rb_output_role(app->eng.kb, &app->out, app->eng.kb->role_direction),
                     rb_output_role(app->eng.kb, &app->out, app->eng.kb->role_rotation), &tw);
    if (st == RB_OK) {
        st = rb_kin_limit(app->robot, &tw, NULL);
    }
    if (st == RB_OK && app->master.phase != (uint8_t)RB_CO_PHASE_RUN) {
        /* the drives are not running: when they are enabled again, motion
         * starts from rest through the ramp, not at the speed from before */
        rb_twist_t rest = { 0, 0, 0 };
        st = rb_ramp_reset(&app->ramp, &rest);
    }
    /* the safety envelope caps the approach to every obstacle, on the
     * ramp's target and on what the ramp lets through (rb_envelope.h) */
    if (st == RB_OK) {
        st = rb_envelope_command(&app->env, snap, &app->ramp.cur, app->robot, &tw);
    }
    if (st == RB_OK) {
        st = rb_ramp_step(&app->ramp, &tw, now_ms, &tw);
    }
    if (st == RB_OK) {
        st = rb_envelope_output(&app->env, &app->ramp, &tw);
    }
    if (st == RB_OK) {
        st = rb_kin_wheels(app->robot, &tw, app->wheel_vel, NULL);
    }
    if (st != RB_OK) {
        app->cnt.kin_errors++;
        app->last_snapshot_ok = 0;
        zero_wheels(app);
        return st;
    }
    /* 4. the master sends them with the next RPDOs */
    app->cnt.fresh++;
    app->cnt.limited = app->env.limited_steps;
    app->last_snapshot_ok = 1;
    /* freshness is the snapshot's arrival, not this period's: a silent
     * perception node then stops the robot env_timeout_ms after its last word */
    (void)rb_co_master_env_fresh(&app->master, app->link.newest_ms);
    return RB_OK;
}

rb_status_t rb_app_run(rb_app_t *app, uint32_t now_ms)
{
    if (app == NULL) {
        return RB_ERR_NULL;
    }
    if (app->fatal != 0u) {
        return RB_ERR_STATE;
    }
    app->now_ms = now_ms;
    /* wrap-safe "now >= next_step" */
    if ((int32_t)(now_ms - app->next_step_ms) >= 0) {
        uint32_t period = app->robot->control_period_ms;
        if (app->started != 0u && (uint32_t)(now_ms - app->next_step_ms) >= period) {
            app->cnt.late++;
            app->next_step_ms = now_ms; /* skip the missed periods, do not catch up */
        }
        if (app->dl != NULL) {
            download_boundary(app);
        }
        app->last_status = control_step(app, now_ms);
        app->started = 1;
        app->last_step_ms = now_ms;
        app->next_step_ms += period;
        /* RB_ERR_STATE before RUN (zero is sent anyway), RB_ERR_FAULT after a
         * fault, RB_ERR_ARG if over the limit (zero stored): all safe. */
        (void)rb_co_master_set_velocity(&app->master, app->wheel_vel);
    }
    rb_status_t st = rb_co_master_process(&app->master, now_ms);
    if (app->dl != NULL) {
        (void)rb_co_sdo_server_process(&app->dl->node.server, now_ms); /* timeouts, a refused answer */
    }
    if (st == RB_ERR_NULL) {
        app->fatal = 1;
        return RB_ERR_STATE;
    }
    return st;
}

uint8_t rb_app_healthy(const rb_app_t *app, uint32_t now_ms)
{
    if (app == NULL || app->fatal != 0u || app->started == 0u) {
        return 0;
    }
    uint32_t since = now_ms - app->last_step_ms;
    return (uint8_t)(since <= 2u * (uint32_t)app->robot->control_period_ms);
}
