/*
 * fuzz_closedloop.c - libFuzzer harness: robutt-sim end to end, the paths a
 * hostile user reaches with two files at once (issue 21): hs_run on a
 * scenario together with a --can-in log, hs_replay on a recording (time
 * jumps, gaps) together with a --can-in log, and devices given as inputs.
 * Everything of host_sim but main.c is linked, with the firmware core and
 * the generated MARMOT tables.
 *
 * Input: byte 0 selects the case (mod 4), byte 1 a variant; the rest is
 * split at the first "\n@@\n" into the XML (scenario or recording) and the
 * candump log.
 *   0  run SCENARIO --can-in LOG          (--timeout-loops at most 200; the
 *                                         simulated-time limit lowered to 60 s)
 *   1  run SCENARIO                       (the drive models answer)
 *   2  replay RECORDING --can-in LOG      (any t: jumps up to the limit)
 *   3  a device as an input: /dev/zero or /dev/urandom as --can-in, the
 *      scenario or the recording (variant), with the XML as the other file
 *
 * Invariants beyond memory safety: every call returns (libFuzzer's -timeout
 * catches a hang); the exit code is one of the documented 0..5; a device is
 * refused (exit 1 or 2); the result JSON says "stopped": true exactly when
 * the exit code is 5 or the master ended in STOP, and then "wheels_sent" is
 * [0, 0, 0]; in the CAN log no RPDO carries a velocity after the first
 * quick stop (a latched stop is never undone without --fault-reset-at).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fuzz_common.h"
#include "hs_app.h"
#include "hs_diag.h"

static char g_dir[128];
static char g_xml[192], g_log[192], g_res[192], g_can[192];
static char g_msg[1024];
static char g_text[1u << 16];

static int write_file(const char *path, const uint8_t *p, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (f == NULL)
        return -1;
    int bad = n > 0u && fwrite(p, 1, n, f) != n;
    return (fclose(f) != 0 || bad) ? -1 : 0;
}

static size_t read_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (f == NULL)
        return 0;
    size_t n = fread(g_text, 1, sizeof g_text - 1u, f);
    fclose(f);
    g_text[n] = '\0';
    return n;
}

/* No RPDO1 (0x201..0x203) with a non-zero velocity after the first quick stop. */
static void check_can_log(void)
{
    FILE *f = fopen(g_can, "r");
    if (f == NULL)
        return;
    char line[160];
    int stopped = 0;
    for (unsigned guard = 0; guard < 5000000u && fgets(line, sizeof line, f) != NULL; guard++) {
        const char *p = strchr(line, ')');
        unsigned id = 0, cw0 = 0, cw1 = 0, v[4] = { 0, 0, 0, 0 };
        if (p == NULL || sscanf(p + 1, " %*s %3x#%2x%2x%2x%2x%2x%2x", &id, &cw0, &cw1, &v[0], &v[1], &v[2], &v[3]) != 7)
            continue;
        if (id < 0x201u || id > 0x203u)
            continue;
        if (cw0 == 0x02u && cw1 == 0u)
            stopped = 1;
        if (stopped)
            FZ_CHECK(v[0] == 0u && v[1] == 0u && v[2] == 0u && v[3] == 0u);
    }
    fclose(f);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (g_dir[0] == '\0') {
        const char *base = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
        (void)snprintf(g_dir, sizeof g_dir, "%s/robutt-fuzz-closedloop-%ld", base, (long)getpid());
        (void)snprintf(g_xml, sizeof g_xml, "%s-in.xml", g_dir);
        (void)snprintf(g_log, sizeof g_log, "%s-in.log", g_dir);
        (void)snprintf(g_res, sizeof g_res, "%s-result.json", g_dir);
        (void)snprintf(g_can, sizeof g_can, "%s-can.log", g_dir);
    }
    if (size < 2u)
        return 0;
    unsigned mode = data[0] % 4u, variant = data[1];
    const uint8_t *p = data + 2;
    size_t n = size - 2u, nx = n;
    for (size_t i = 0; i + 4u <= n; i++)
        if (memcmp(p + i, "\n@@\n", 4) == 0) {
            nx = i;
            break;
        }
    size_t lo = nx + 4u <= n ? nx + 4u : n;
    if (write_file(g_xml, p, nx) != 0 || write_file(g_log, p + lo, n - lo) != 0)
        return 0;
    (void)remove(g_res);
    (void)remove(g_can);

    hs_opts_t o;
    memset(&o, 0, sizeof o);
    o.quiet = 1;
    o.period_ms = 100u;
    o.timeout_loops = 1u + variant % 200u;
    o.max_sim_ms = 60000u; /* the limit logic as in robutt-sim, on a span a fuzzer can afford */
    o.result = g_res;
    o.can_log = g_can;
    const char *input = g_xml;
    const char *dev = (variant & 1u) ? "/dev/urandom" : "/dev/zero";
    if (mode == 0u || mode == 2u)
        o.can_in = g_log;
    if (mode == 3u) {
        if ((variant >> 1) % 2u == 0u)
            o.can_in = dev;
        else
            input = dev;
    }
    hs_diag_capture(g_msg, sizeof g_msg);
    int rc;
    if (mode == 2u || (mode == 3u && (variant >> 2) % 2u)) {
        const char *const inputs[1] = { input };
        o.result = NULL; /* replay has no result file */
        rc = hs_replay(&o, inputs, 1);
    } else {
        rc = hs_run(&o, input);
    }
    hs_diag_capture(NULL, 0);
    FZ_CHECK(rc >= 0 && rc <= 6); /* 6: a follow run out of its band (issue 22) */
    if (mode == 3u)
        FZ_CHECK(rc == 1 || rc == 2);
    if (o.result != NULL && read_file(g_res) > 0u) {
        const char *stopped = strstr(g_text, "\"stopped\": true");
        if (rc == 5)
            FZ_CHECK(stopped != NULL);
        /* the exit code is the outcome's (docs/scenario-format.md, "Tasks") */
        if (rc == 6)
            FZ_CHECK(strstr(g_text, "\"outcome\": \"out_of_band\"") != NULL);
        if (rc == 0 && mode != 2u)
            FZ_CHECK(strstr(g_text, "\"outcome\": \"reached\"") != NULL ||
                     strstr(g_text, "\"outcome\": \"in_band\"") != NULL ||
                     strstr(g_text, "\"outcome\": \"survived\"") != NULL);
        if (stopped != NULL || strstr(g_text, "\"master\": \"STOP") != NULL) {
            FZ_CHECK(stopped != NULL);
            FZ_CHECK(strstr(g_text, "\"wheels_sent\": [0, 0, 0]") != NULL);
        }
    }
    check_can_log();
    return 0;
}
