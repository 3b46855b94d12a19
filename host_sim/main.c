/*
 * main.c - robutt-sim, the software-in-the-loop host of the Robutt firmware.
 *
 *   robutt-sim --version
 *   robutt-sim replay INPUT... [--out DIR|-] [--format xml|jsonl] [--explain] [--can-log FILE] [--can IFACE]
 *                    [--can-in FILE] [--period-ms N] [--strict] [--emit-env IFACE|FILE.log]
 *   robutt-sim run SCENARIO.xml [--time-slice S] [--timeout-loops N] [--trace FILE.csv]
 *                    [--result FILE.json] [--env-out DIR] [--out DIR|-] [--format xml|jsonl]
 *                    [--explain] [--can-log FILE]
 *                    [--can IFACE] [--can-in FILE] [--via-xml] [--quiet] [--planner kb|vfh]
 *   both: [--envelope on|off] (the safety envelope, overriding robot.xml)
 *         [--kb FILE.rbk|KB_DIR] (another knowledge base, bound from its image)
 *         [--flash FILE] (knowledge slots in FILE, downloadable over CAN: hs_download.h)
 *   robutt-sim serve SCENARIO.xml [--port N] [--kb DIR]      (hs_wb_serve.h)
 *
 * docs/host-sim.md describes every option and exit code.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hs_kb.h"
#include "hs_app.h"
#include "hs_diag.h"
#include "hs_env.h"
#include "hs_files.h"
#include "hs_kb.h"
#include "hs_kbload.h"
#include "hs_stepout.h"
#include "hs_wb_serve.h"
#include "robutt_kb.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: robutt-sim --version\n"
            "       robutt-sim replay INPUT... [--out DIR|-] [--can-log FILE] [--can IFACE] [--can-in FILE]\n"
            "                  [--can-log-rx] [--period-ms N] [--strict] [--emit-env IFACE|FILE.log] [--quiet]\n"
            "                  [--fault-reset-at MS] [--envelope on|off] [--html FILE] [--kb FILE.rbk|KB_DIR]\n"
            "                  [--flash FILE] [--format xml|jsonl] [--explain]\n"
            "       robutt-sim run SCENARIO.xml [--time-slice S] [--timeout-loops N] [--trace FILE.csv]\n"
            "                  [--result FILE.json] [--env-out DIR] [--out DIR|-] [--can-log FILE]\n"
            "                  [--can-log-rx] [--can IFACE] [--can-in FILE] [--via-xml] [--quiet]\n"
            "                  [--fault-reset-at MS] [--envelope on|off] [--planner kb|vfh]\n"
            "                  [--html FILE] [--kb FILE.rbk|KB_DIR] [--flash FILE]\n"
            "                  [--format xml|jsonl] [--explain]\n"
            "       robutt-sim serve SCENARIO.xml [--port N] [--kb DIR]\n");
}

static int parse_u32(const char *opt, const char *s, uint32_t lo, uint32_t hi, uint32_t *out)
{
    char *end = NULL;
    unsigned long v = strtoul(s, &end, 10);
    if (s[0] == '\0' || s[0] == '-' || *end != '\0' || v < lo || v > hi) {
        hs_diag_error("robutt-sim", 0, "%s: '%s' is not a whole number in [%u, %u]", opt, s, (unsigned)lo,
                      (unsigned)hi);
        return -1;
    }
    *out = (uint32_t)v;
    return 0;
}

int main(int argc, char **argv)
{
    if (argc >= 2 && strcmp(argv[1], "--version") == 0) {
        printf("robutt-sim kb %s fingerprint %s (table format %d)\n", hs_kb_image()->name, hs_kb_fingerprint(),
               RB_KB_GEN_FORMAT);
        return 0;
    }
    if (argc >= 2 && (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)) {
        usage(stdout);
        return 0;
    }
    if (argc >= 2 && strcmp(argv[1], "serve") == 0)
        return hs_wb_serve(argc - 1, argv + 1); /* the workbench's live mode */
    if (argc < 3 || (strcmp(argv[1], "replay") != 0 && strcmp(argv[1], "run") != 0)) {
        usage(stderr);
        return HS_EXIT_USAGE;
    }
    int is_run = strcmp(argv[1], "run") == 0;
    hs_opts_t o;
    memset(&o, 0, sizeof o);
    o.period_ms = 100u;
    static const char *inputs[4096];
    int n_inputs = 0;
    int has_format = 0;
    const char *kb = NULL;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
#define NEED_VALUE()                                                          \
    do {                                                                      \
        if (v == NULL) {                                                      \
            hs_diag_error("robutt-sim", 0, "%s needs a value", a);            \
            return HS_EXIT_USAGE;                                             \
        }                                                                     \
        i++;                                                                  \
    } while (0)
        if (strcmp(a, "--out") == 0) {
            NEED_VALUE();
            o.out = v;
        } else if (strcmp(a, "--can-log") == 0) {
            NEED_VALUE();
            o.can_log = v;
        } else if (strcmp(a, "--can-log-rx") == 0) {
            o.can_log_rx = 1;
        } else if (strcmp(a, "--can") == 0) {
            NEED_VALUE();
            o.can_iface = v;
        } else if (strcmp(a, "--can-in") == 0) {
            NEED_VALUE();
            o.can_in = v;
        } else if (strcmp(a, "--html") == 0) {
            NEED_VALUE();
            o.html = v;
        } else if (strcmp(a, "--format") == 0) {
            NEED_VALUE();
            if (strcmp(v, "xml") != 0 && strcmp(v, "jsonl") != 0) {
                hs_diag_error("robutt-sim", 0, "--format: '%s' is neither xml nor jsonl", v);
                return HS_EXIT_USAGE;
            }
            o.format = strcmp(v, "jsonl") == 0 ? HS_FORMAT_JSONL : HS_FORMAT_XML;
            has_format = 1;
        } else if (strcmp(a, "--explain") == 0) {
            o.explain = 1;
        } else if (strcmp(a, "--kb") == 0) {
            NEED_VALUE();
            kb = v;
            o.kb = v;
        } else if (strcmp(a, "--flash") == 0) {
            NEED_VALUE();
            o.flash = v;
        } else if (strcmp(a, "--quiet") == 0) {
            o.quiet = 1;
        } else if (strcmp(a, "--fault-reset-at") == 0) {
            NEED_VALUE();
            if (parse_u32(a, v, 1u, 86400000u, &o.fault_reset_at_ms) != 0)
                return HS_EXIT_USAGE;
        } else if (strcmp(a, "--envelope") == 0) {
            NEED_VALUE();
            if (strcmp(v, "on") != 0 && strcmp(v, "off") != 0) {
                hs_diag_error("robutt-sim", 0, "--envelope: '%s' is neither on nor off", v);
                return HS_EXIT_USAGE;
            }
            o.envelope = strcmp(v, "on") == 0 ? 1u : 2u; /* HS_ENVELOPE_ON / _OFF */
        } else if (!is_run && strcmp(a, "--strict") == 0) {
            o.strict = 1;
        } else if (!is_run && strcmp(a, "--emit-env") == 0) {
            NEED_VALUE();
            o.emit_env = v;
        } else if (!is_run && strcmp(a, "--period-ms") == 0) {
            NEED_VALUE();
            if (parse_u32(a, v, 1u, 60000u, &o.period_ms) != 0)
                return HS_EXIT_USAGE;
        } else if (is_run && strcmp(a, "--time-slice") == 0) {
            NEED_VALUE();
            double s;
            const char *why;
            if (hs_parse_decimal(v, &s, &why) != 0 || s <= 0.0) {
                hs_diag_error("robutt-sim", 0, "--time-slice: '%s' is not a positive number of seconds", v);
                return HS_EXIT_USAGE;
            }
            o.time_slice = s;
        } else if (is_run && strcmp(a, "--timeout-loops") == 0) {
            NEED_VALUE();
            if (parse_u32(a, v, 1u, 1000000u, &o.timeout_loops) != 0)
                return HS_EXIT_USAGE;
        } else if (is_run && strcmp(a, "--trace") == 0) {
            NEED_VALUE();
            o.trace = v;
        } else if (is_run && strcmp(a, "--result") == 0) {
            NEED_VALUE();
            o.result = v;
        } else if (is_run && strcmp(a, "--env-out") == 0) {
            NEED_VALUE();
            o.env_out = v;
        } else if (is_run && strcmp(a, "--via-xml") == 0) {
            o.via_xml = 1;
        } else if (is_run && strcmp(a, "--planner") == 0) {
            NEED_VALUE();
            if (strcmp(v, "kb") != 0 && strcmp(v, "vfh") != 0) {
                hs_diag_error("robutt-sim", 0, "--planner: '%s' is not kb or vfh", v);
                return HS_EXIT_USAGE;
            }
            o.planner_vfh = strcmp(v, "vfh") == 0;
        } else if (a[0] == '-' && a[1] == '-') {
            hs_diag_error("robutt-sim", 0, "unknown option '%s' for '%s'", a, argv[1]);
            usage(stderr);
            return HS_EXIT_USAGE;
        } else {
            if (n_inputs >= (int)(sizeof inputs / sizeof inputs[0])) {
                hs_diag_error("robutt-sim", 0, "too many inputs");
                return HS_EXIT_USAGE;
            }
            inputs[n_inputs++] = a;
        }
#undef NEED_VALUE
    }
    if (o.can_iface != NULL && o.can_in != NULL) {
        hs_diag_error("robutt-sim", 0, "--can and --can-in exclude each other");
        return HS_EXIT_USAGE;
    }
    if ((has_format || o.explain) && o.out == NULL) {
        hs_diag_error("robutt-sim", 0, "%s shapes the step outputs: it needs --out DIR or --out -",
                      has_format ? "--format" : "--explain");
        return HS_EXIT_USAGE;
    }
    if (n_inputs == 0 || (is_run && n_inputs != 1)) {
        hs_diag_error("robutt-sim", 0, is_run ? "run takes one scenario file" : "replay needs an input");
        return HS_EXIT_USAGE;
    }
    /* another knowledge base: bound before anything starts, so a bad one
     * exits 2 with the robot never moving (no CAN frame sent) */
    if (kb != NULL) {
        if (hs_kbload(kb) != 0)
            return HS_EXIT_INPUT;
        if (o.html != NULL && hs_kb_image()->fingerprint != RB_KB_FINGERPRINT32) {
            hs_diag_error("robutt-sim", 0, "--html describes the compiled-in knowledge base only; drop --html or --kb");
            return HS_EXIT_USAGE;
        }
    }
    int rc = is_run ? hs_run(&o, inputs[0]) : hs_replay(&o, inputs, n_inputs);
    /* the result table (and --out -) on a full or closed stdout is a write
     * failure like any other: one message, exit 1 */
    if (hs_flush_stream(stdout, "stdout") != RB_OK)
        rc = HS_EXIT_USAGE;
    return rc;
}
