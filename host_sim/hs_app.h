/*
 * hs_app.h - the two jobs of robutt-sim (main.c parses the command line):
 *
 *   replay: recorded snapshots (Table I files, folders, <recording>s) in,
 *           one output per step out (XML or JSON Lines), CAN frames to a log or a bus;
 *   run:    the closed loop of the paper's section VI on a scenario.
 */
#ifndef HS_APP_H
#define HS_APP_H

#include <stdint.h>

typedef struct {
    /* common */
    const char *out;          /* folder for step-NNNNNN.xml|json, "-" = stdout, NULL = none */
    uint8_t format;           /* --format: HS_FORMAT_XML or _JSONL (hs_stepout.h) */
    uint8_t explain;          /* --explain: map cells and rule alphas in every step */
    const char *can_log;      /* candump -L file */
    const char *can_iface;    /* SocketCAN interface */
    const char *can_in;       /* recorded drive frames */
    const char *kb;           /* --kb FILE.rbk|KB_DIR: an input too (outputs may not name it) */
    const char *emit_env;     /* replay: perception frames to IFACE or a .log */
    uint8_t can_log_rx;       /* log received frames too */
    uint8_t strict;
    uint8_t quiet;            /* no result table */
    uint32_t fault_reset_at_ms; /* 0: never; else the operator's fault reset at this time */
    uint32_t max_sim_ms;      /* simulated time a run or replay may span; 0: 3600 s (tests lower it) */
    uint8_t envelope;         /* --envelope: HS_ENVELOPE_ROBOT (robot.xml), _ON, _OFF */
    /* replay */
    uint32_t period_ms;       /* step spacing when a snapshot has no t */
    /* run */
    double time_slice;        /* 0: the scenario's */
    uint32_t timeout_loops;   /* 0: the scenario's */
    const char *trace;        /* CSV */
    const char *result;       /* JSON */
    const char *env_out;      /* folder for env-NNNNNN.xml */
    uint8_t via_xml;          /* round-trip every snapshot through Table I text */
    uint8_t planner_vfh;      /* --planner vfh: the sweep's baseline drives, not the KB */
    /* replay and run */
    const char *html;         /* the workbench page (hs_wb_rec.h), NULL = none */
    const char *flash;        /* --flash FILE: knowledge slots + SDO server (hs_download.h) */
} hs_opts_t;

/* Exit codes. */
#define HS_EXIT_OK 0
#define HS_EXIT_USAGE 1       /* usage, I/O, CANopen start-up */
#define HS_EXIT_INPUT 2       /* bad input (some step took the safe stop) */
#define HS_EXIT_COLLISION 3
#define HS_EXIT_TIMEOUT 4
#define HS_EXIT_STOPPED 5     /* the CANopen master ended in a latched stop (ENV_STALE, PDO timeout, ...) */
#define HS_EXIT_OUT_OF_BAND 6 /* follow: the goal gap left its band (docs/host-sim.md, exit codes) */

int hs_replay(const hs_opts_t *o, const char *const *inputs, int n_inputs);
int hs_run(const hs_opts_t *o, const char *scenario);

#endif /* HS_APP_H */
