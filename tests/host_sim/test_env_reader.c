/*
 * test_env_reader.c - the Table I / <recording> reader: hand-computed Q4
 * values for the paper's own snapshot, and the bad-input corpus, each file
 * with its one exact message (run under ASan + UBSan by `make test-host`).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "hs_diag.h"
#include "hs_env.h"
#include "hs_env_write.h"

#ifndef HS_CORPUS_DIR
#error "HS_CORPUS_DIR must name tests/host_sim/corpus"
#endif

static const char *const k_names[] = { "target", "obstacle" };
static const hs_classes_t k_classes = { k_names, 2, 4 };

#define MAX_SNAPS 8
typedef struct {
    uint32_t n;
    rb_status_t st[MAX_SNAPS];
    hs_env_t env[MAX_SNAPS];
} got_t;

static got_t g_got;

static int collect(void *ctx, const hs_env_t *env, rb_status_t st)
{
    got_t *g = ctx;
    if (g->n < MAX_SNAPS) {
        g->st[g->n] = st;
        g->env[g->n] = *env;
    }
    g->n++;
    return 0;
}

static rb_status_t read_corpus(const char *name, char *msg, size_t size)
{
    char path[512];
    (void)snprintf(path, sizeof path, "%s/env/%s", HS_CORPUS_DIR, name);
    memset(&g_got, 0, sizeof g_got);
    hs_diag_reset();
    hs_diag_capture(msg, size);
    rb_status_t st = hs_env_read_file(path, &k_classes, collect, &g_got);
    hs_diag_capture(NULL, 0);
    return st;
}

static void paper_table1_converts_exactly(void **state)
{
    (void)state;
    char msg[512];
    assert_int_equal(read_corpus("good_table1.xml", msg, sizeof msg), RB_OK);
    assert_int_equal(hs_diag_count(), 0);
    assert_int_equal(g_got.n, 1);
    assert_int_equal(g_got.st[0], RB_OK);
    const hs_env_t *e = &g_got.env[0];
    assert_int_equal(e->count, 3);
    assert_int_equal(e->line, 2);
    /* T1: 350.5 mm * 16 = 5608, 0 deg, 5 mm * 16 = 80 */
    assert_string_equal(e->obj[0].name, "T1");
    assert_int_equal(e->obj[0].cls, 0);
    assert_int_equal(e->obj[0].distance, 5608);
    assert_int_equal(e->obj[0].heading, 0);
    assert_int_equal(e->obj[0].radius, 80);
    /* O1: 230.5 -> 3688, 3 deg -> 48 */
    assert_string_equal(e->obj[1].name, "O1");
    assert_int_equal(e->obj[1].cls, 1);
    assert_int_equal(e->obj[1].distance, 3688);
    assert_int_equal(e->obj[1].heading, 48);
    /* O2: 130.5 -> 2088, 40 deg -> 640 */
    assert_int_equal(e->obj[2].distance, 2088);
    assert_int_equal(e->obj[2].heading, 640);
    assert_int_equal(e->obj[2].radius, 80);
}

static void recording_goes_on_after_a_bad_snapshot(void **state)
{
    (void)state;
    char msg[512];
    assert_int_equal(read_corpus("recording_mixed.xml", msg, sizeof msg), RB_ERR_ARG);
    assert_non_null(strstr(msg, "recording_mixed.xml:4: error: <distance>: 'oops' is not a number"));
    assert_int_equal(g_got.n, 3);
    assert_int_equal(g_got.st[0], RB_OK);
    assert_int_equal(g_got.st[1], RB_ERR_ARG);
    assert_int_equal(g_got.st[2], RB_OK);
    assert_int_equal(g_got.env[1].count, 0); /* a bad step drives nothing */
    assert_true(g_got.env[1].has_t);
    assert_true(g_got.env[1].t > 0.0099 && g_got.env[1].t < 0.0101);
    assert_int_equal(g_got.env[0].obj[0].distance, 999 * 16);
    assert_int_equal(g_got.env[2].obj[0].distance, 15928); /* 995.5 * 16 */
    assert_int_equal(g_got.env[2].obj[0].heading, -160);   /* -10 * 16 */
}

/* The bad-input corpus: file, line, exact message text. */
typedef struct {
    const char *file;
    const char *message;
} bad_case_t;

static const bad_case_t k_bad[] = {
    { "absurd_distance.xml", "absurd_distance.xml:4: error: <distance>: 1000000 is out of range [0, 100000] mm" },
    { "absurd_heading.xml", "absurd_heading.xml:5: error: <heading>: 721 is out of range [-720, 720] deg" },
    { "attribute_on_class.xml", "attribute_on_class.xml:3: error: <target> takes no attribute 'id'" },
    { "bad_t.xml", "bad_t.xml:3: error: <object> attribute t='soon' is not a number" },
    { "empty_name.xml", "empty_name.xml:3: error: <name> is empty" },
    { "char_ref.xml", "char_ref.xml:3: error: <distance>: a number is written in digits, not with character or entity references" },
    { "char_ref_t.xml", "char_ref_t.xml:3: error: <object>: attribute values are written out, not with character or entity references" },
    { "doctype.xml", "doctype.xml:2: error: DOCTYPE is not allowed: environment files never use DTDs or entities" },
    { "duplicate_field.xml", "duplicate_field.xml:5: error: duplicate <distance> in <target>" },
    { "empty_file.xml", "empty_file.xml:1: error: malformed XML: no element found" },
    { "empty_recording.xml", "empty_recording.xml:3: error: <recording> holds no <object> snapshot" },
    { "empty_value.xml", "empty_value.xml:5: error: <heading>: expected a number, found nothing" },
    { "hex_value.xml", "hex_value.xml:4: error: <distance>: '0x10' is not a number" },
    { "inf_value.xml", "inf_value.xml:4: error: <distance>: '-inf' is not a finite number" },
    { "long_name.xml", "long_name.xml:4: error: <name> is longer than 31 characters" },
    { "long_value.xml", "long_value.xml:4: error: <distance> value is longer than 64 characters" },
    { "malformed_mismatch.xml", "malformed_mismatch.xml:4: error: malformed XML: mismatched tag" },
    { "malformed_unclosed.xml", "malformed_unclosed.xml:9: error: malformed XML: no element found" },
    { "missing_distance.xml", "missing_distance.xml:3: error: <target> has no <distance>" },
    { "missing_heading.xml", "missing_heading.xml:3: error: <obstacle> has no <heading>" },
    { "nan_value.xml", "nan_value.xml:5: error: <heading>: 'NaN' is not a finite number" },
    { "negative_distance.xml", "negative_distance.xml:4: error: <distance>: -1 is out of range [0, 100000] mm" },
    { "negative_radius.xml", "negative_radius.xml:6: error: <radius>: -0.5 is out of range [0, 100000] mm" },
    { "nested_in_field.xml", "nested_in_field.xml:4: error: <distance> holds a value, not an element <value>" },
    { "non_numeric.xml", "non_numeric.xml:4: error: <distance>: 'far' is not a number" },
    { "nul_byte.xml", "nul_byte.xml:3: error: malformed XML: not well-formed (invalid token)" },
    { "overflow_value.xml", "overflow_value.xml:4: error: <distance>: '1e999' is not a finite number" },
    { "stray_text.xml", "stray_text.xml:3: error: unexpected text in <object>" },
    { "too_many_objects.xml", "too_many_objects.xml:7: error: too many objects: the knowledge base takes at most 4 per snapshot" },
    { "unknown_class.xml", "unknown_class.xml:4: error: unknown element <wall> in <object> (object classes: <target>, <obstacle>)" },
    { "unknown_field.xml", "unknown_field.xml:7: error: unknown element <speed> in <target> (expected <name>, <distance>, <heading>, <radius>)" },
    { "unknown_root.xml", "unknown_root.xml:2: error: unknown root element <objects> (expected <object> or <recording>)" },
};

static void bad_inputs_give_one_exact_message_and_a_safe_step(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof k_bad / sizeof k_bad[0]; i++) {
        char msg[512];
        char want[512];
        /* messages name the file as given; the corpus is read by full path */
        (void)snprintf(want, sizeof want, "%s/env/%s", HS_CORPUS_DIR, k_bad[i].message);
        rb_status_t st = read_corpus(k_bad[i].file, msg, sizeof msg);
        if (strcmp(msg, want) != 0)
            print_error("case %s\n  got:  %s\n  want: %s\n", k_bad[i].file, msg, want);
        assert_string_equal(msg, want);
        assert_int_equal(st, RB_ERR_ARG);
        assert_int_equal(hs_diag_count(), 1);    /* one message, not a cascade */
        assert_int_equal(g_got.n, 1);             /* the step is still delivered ... */
        assert_int_equal(g_got.st[0], RB_ERR_ARG); /* ... as an error: safe stop */
        assert_int_equal(g_got.env[0].count, 0);
    }
}

static void decimal_parser_is_strict(void **state)
{
    (void)state;
    double v = 0.0;
    const char *why = NULL;
    assert_int_equal(hs_parse_decimal(" 350.5 ", &v, &why), 0);
    assert_true(v == 350.5);
    assert_int_equal(hs_parse_decimal("-.5", &v, &why), 0);
    assert_true(v == -0.5);
    assert_int_equal(hs_parse_decimal("1e3", &v, &why), 0);
    assert_true(v == 1000.0);
    assert_int_equal(hs_parse_decimal("5.", &v, &why), 0);
    assert_true(v == 5.0);
    /* issue 21: an underflow is a tiny finite number, not "not a finite number" */
    assert_int_equal(hs_parse_decimal("1e-400", &v, &why), 0);
    assert_true(v == 0.0);
    assert_int_equal(hs_parse_decimal("-2.5e-320", &v, &why), 0);
    assert_true(v < 0.0 && v > -1e-300);
    static const char *const bad[] = { "", ".", "+", "1e", "1.2.3", "1,5", "0x1p3", "infinity", "12abc", "- 1" };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        assert_int_equal(hs_parse_decimal(bad[i], &v, &why), -1);
}

static void q4_prints_exactly(void **state)
{
    (void)state;
    char b[24];
    hs_q4_format(5608, b, sizeof b);
    assert_string_equal(b, "350.5");
    hs_q4_format(-49, b, sizeof b);
    assert_string_equal(b, "-3.0625");
    hs_q4_format(1, b, sizeof b);
    assert_string_equal(b, "0.0625");
    hs_q4_format(0, b, sizeof b);
    assert_string_equal(b, "0");
    hs_q4_format(-16, b, sizeof b);
    assert_string_equal(b, "-1");
    hs_q4_format(INT32_MIN, b, sizeof b);
    assert_string_equal(b, "-134217728");
}

static void writer_and_reader_round_trip(void **state)
{
    (void)state;
    char msg[512];
    assert_int_equal(read_corpus("good_table1.xml", msg, sizeof msg), RB_OK);
    hs_env_t first = g_got.env[0];
    first.obj[1].heading = -49; /* -3.0625 deg */
    char buf[4096];
    size_t len = 0;
    assert_int_equal(hs_env_write_buffer(buf, sizeof buf, &len, &first, &k_classes, 0), RB_OK);
    assert_non_null(strstr(buf, "<distance>350.5</distance>"));
    memset(&g_got, 0, sizeof g_got);
    assert_int_equal(hs_env_read_buffer("mem", buf, len, &k_classes, collect, &g_got), RB_OK);
    assert_int_equal(g_got.n, 1);
    assert_int_equal(g_got.env[0].count, 3);
    for (int i = 0; i < 3; i++) {
        assert_string_equal(g_got.env[0].obj[i].name, first.obj[i].name);
        assert_int_equal(g_got.env[0].obj[i].cls, first.obj[i].cls);
        assert_int_equal(g_got.env[0].obj[i].distance, first.obj[i].distance);
        assert_int_equal(g_got.env[0].obj[i].heading, first.obj[i].heading);
        assert_int_equal(g_got.env[0].obj[i].radius, first.obj[i].radius);
    }
    /* too small a buffer is an error, never a truncated document */
    assert_int_equal(hs_env_write_buffer(buf, 40, &len, &first, &k_classes, 0), RB_ERR_ARG);
}

static void radius_is_optional_as_in_robutt_gen_eval(void **state)
{
    (void)state;
    char msg[512];
    assert_int_equal(read_corpus("no_radius_ok.xml", msg, sizeof msg), RB_OK);
    assert_int_equal(g_got.env[0].count, 1);
    assert_int_equal(g_got.env[0].obj[0].radius, 0);
    assert_int_equal(g_got.env[0].obj[0].heading, 90 * 16);
}

static int stop_after_first(void *ctx, const hs_env_t *env, rb_status_t st)
{
    (void)env;
    (void)st;
    (*(int *)ctx)++;
    return 1;
}

static void callback_can_stop_a_recording(void **state)
{
    (void)state;
    char path[512];
    int calls = 0;
    (void)snprintf(path, sizeof path, "%s/env/recording_mixed.xml", HS_CORPUS_DIR);
    assert_int_equal(hs_env_read_file(path, &k_classes, stop_after_first, &calls), RB_ERR_STATE);
    assert_int_equal(calls, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(paper_table1_converts_exactly),
        cmocka_unit_test(recording_goes_on_after_a_bad_snapshot),
        cmocka_unit_test(bad_inputs_give_one_exact_message_and_a_safe_step),
        cmocka_unit_test(decimal_parser_is_strict),
        cmocka_unit_test(q4_prints_exactly),
        cmocka_unit_test(writer_and_reader_round_trip),
        cmocka_unit_test(callback_can_stop_a_recording),
        cmocka_unit_test(radius_is_optional_as_in_robutt_gen_eval),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
