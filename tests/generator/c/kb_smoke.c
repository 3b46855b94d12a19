/*
 * kb_smoke.c - links the generated tables with the engine and checks what
 * the generator promises about them, independently of any KB:
 *   - the fingerprint macro is the 64-hex-digit sha256, and its low word
 *     is the one stored in the tables;
 *   - rb_engine_init accepts the tables (counts match the macros);
 *   - an empty scene is the safe stop: every output takes the KB default.
 * Expected defaults come in on the command line (Q4 integers, in output
 * order), so the test states them by hand. Prints "ok" and exits 0.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rb_engine.h"

static int fail(const char *what)
{
    printf("FAIL: %s\n", what);
    return 1;
}

int main(int argc, char **argv)
{
    static rb_engine_t eng;
    static rb_snapshot_t snap;
    static rb_output_t out;
    const char *fp = RB_KB_FINGERPRINT;
    size_t i;

    if (argc != 1 + RB_KB_N_OUTPUTS) {
        return fail("usage: kb_smoke DEFAULT_Q4...");
    }
    if (strlen(fp) != 64u || strspn(fp, "0123456789abcdef") != 64u) {
        return fail("fingerprint is not 64 hex digits");
    }
    if (rb_kb.fingerprint != RB_KB_FINGERPRINT32 || rb_kb.format != RB_KB_FORMAT_VERSION) {
        return fail("table header does not match the macros");
    }
    if (rb_engine_init(&eng, &rb_kb) != RB_OK) {
        return fail("rb_engine_init rejected the generated tables");
    }
    memset(&snap, 0, sizeof snap);
    if (rb_engine_step(&eng, &snap, &out) != RB_DEFAULTED) {
        return fail("an empty scene did not default");
    }
    for (i = 0; i < (size_t)RB_KB_N_OUTPUTS; i++) {
        long want = strtol(argv[1 + i], NULL, 10);
        if ((long)out.value[i] != want || out.out_status[i] != RB_OUT_DEFAULT) {
            printf("FAIL: output %u is %ld, status %u; want default %ld\n", (unsigned)i,
                   (long)out.value[i], (unsigned)out.out_status[i], want);
            return 1;
        }
    }
    printf("ok\n");
    return 0;
}
