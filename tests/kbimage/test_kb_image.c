/*
 * test_kb_image.c - rb_kb_bind on the default base's packed image
 * (build/gen/robutt_kb_image.c) against the compiled-in tables of the same
 * base (robutt_kb.c, robutt_robot.c).
 *
 *   - the bound tables are the compiled-in ones byte for byte, array by
 *     array, and the robot section is rb_robot;
 *   - every header field and every field of every section table entry,
 *     corrupted in turn (CRC recomputed, so that the field's own check is
 *     the one that refuses), gives its own status; so do hostile counts
 *     (sums past 2^32) and a corrupted record inside a section;
 *   - every truncation and every single-bit flip is refused;
 *   - an image at an odd address is refused;
 *   - rb_kb_image_same_robot tells a retuned robot from the same one.
 * Runs plain and under ASan + UBSan (mk/27-kbimage.mk).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "rb_kb_image.h"
#include "robutt_robot.h"

extern const uint8_t rb_kb_default_image[];
extern const uint32_t rb_kb_default_image_len;

#define MAX_IMAGE 65536u
static _Alignas(8) uint8_t g_img[MAX_IMAGE + 8u];
static uint32_t g_len;
static rb_kb_image_t g_out;

#define HSIZE ((uint32_t)sizeof(rb_kb_image_header_t))
#define ESIZE ((uint32_t)sizeof(rb_kb_image_section_t))

static uint32_t rd32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

static void wr32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static void wr16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

static void fresh(void)
{
    g_len = rb_kb_default_image_len;
    assert_true(g_len <= MAX_IMAGE);
    memcpy(g_img, rb_kb_default_image, g_len);
}

/* Recompute the CRC over [16, length field) as a forger would. */
static void fix_crc(void)
{
    uint32_t n = rd32(g_img + 8);
    if (n > g_len || n < 16u) {
        n = g_len;
    }
    wr32(g_img + 12, rb_kb_image_crc32(0u, g_img + 16, n - 16u));
}

static rb_status_t bind_now(void)
{
    return rb_kb_bind(g_img, g_len, &g_out);
}

static uint8_t *entry(uint32_t i)
{
    return g_img + HSIZE + i * ESIZE;
}

static uint32_t n_entries(void)
{
    return (uint32_t)(g_img[28] | (g_img[29] << 8));
}

/* The entry of section id, or fail. */
static uint32_t find(uint16_t id)
{
    for (uint32_t i = 0; i < n_entries(); i++) {
        if ((uint16_t)(entry(i)[0] | (entry(i)[1] << 8)) == id) {
            return i;
        }
    }
    fail_msg("no section %u", (unsigned)id);
    return 0;
}

static void crc_reference(void **state)
{
    (void)state;
    const uint8_t check[] = "123456789";
    assert_int_equal(rb_kb_image_crc32(0u, check, 9u), 0xCBF43926u);
    /* in pieces: the same */
    assert_int_equal(rb_kb_image_crc32(rb_kb_image_crc32(0u, check, 4u), check + 4, 5u), 0xCBF43926u);
}

#define SAME_ARRAY(field, count)                                                                    \
    do {                                                                                            \
        assert_true(g_out.kb.field != rb_kb.field);                                                 \
        assert_memory_equal(g_out.kb.field, rb_kb.field, (size_t)(count) * sizeof rb_kb.field[0]); \
    } while (0)

static void bound_equals_compiled(void **state)
{
    (void)state;
    fresh();
    assert_int_equal(bind_now(), RB_OK);
    const rb_kb_t *a = &g_out.kb;
    /* pointers into the image: zero-copy */
    assert_ptr_equal((const void *)g_out.header, (const void *)g_img);
    assert_true((const uint8_t *)(const void *)a->outsets > g_img && (const uint8_t *)(const void *)a->outsets < g_img + g_len);
    assert_int_equal(a->format, rb_kb.format);
    assert_int_equal(a->fingerprint, rb_kb.fingerprint);
    assert_int_equal(g_out.fingerprint, RB_KB_FINGERPRINT32);
    assert_int_equal(a->tnorm, rb_kb.tnorm);
    assert_int_equal(a->tconorm, rb_kb.tconorm);
    assert_int_equal(a->desirability, rb_kb.desirability);
    assert_int_equal(a->arbitration, rb_kb.arbitration);
    assert_int_equal(a->min_activation, rb_kb.min_activation);
    assert_int_equal(a->role_speed, rb_kb.role_speed);
    assert_int_equal(a->role_direction, rb_kb.role_direction);
    assert_int_equal(a->role_rotation, rb_kb.role_rotation);
    assert_int_equal(a->max_objects, rb_kb.max_objects);
#define SAME_COUNT(f) assert_int_equal(a->f, rb_kb.f)
    SAME_COUNT(n_classes); SAME_COUNT(n_invars); SAME_COUNT(n_mfs); SAME_COUNT(n_cells);
    SAME_COUNT(n_rules); SAME_COUNT(n_behaviours); SAME_COUNT(n_outvars); SAME_COUNT(n_outsets);
    SAME_COUNT(n_knots); SAME_COUNT(n_masks); SAME_COUNT(n_buckets); SAME_COUNT(n_grid);
    SAME_COUNT(n_rsets); SAME_COUNT(n_code); SAME_COUNT(n_cons); SAME_COUNT(n_guarded);
    SAME_COUNT(n_steps); SAME_COUNT(n_mf_points);
#undef SAME_COUNT
    SAME_ARRAY(invars, RB_KB_N_INVARS);
    SAME_ARRAY(knots, RB_KB_N_KNOTS);
    SAME_ARRAY(masks, RB_KB_N_MASKS);
    SAME_ARRAY(buckets, RB_KB_N_BUCKETS);
    SAME_ARRAY(rsets, RB_KB_N_RSETS);
    SAME_ARRAY(mfs, RB_KB_N_MFS);
    SAME_ARRAY(mf_points, RB_KB_N_MF_POINTS);
    SAME_ARRAY(classes, RB_KB_N_CLASSES);
    SAME_ARRAY(cells, RB_KB_N_CELLS);
    SAME_ARRAY(grid, RB_KB_N_GRID);
    SAME_ARRAY(code, RB_KB_N_CODE);
    SAME_ARRAY(rules, RB_KB_N_RULES);
    SAME_ARRAY(guard_first, RB_KB_N_CELLS + 1);
    SAME_ARRAY(guarded, RB_KB_N_GUARDED);
    SAME_ARRAY(unguarded, RB_KB_N_RULE_WORDS);
    SAME_ARRAY(cons, RB_KB_N_CONS);
    SAME_ARRAY(behaviours, RB_KB_N_BEHAVIOURS);
    SAME_ARRAY(outvars, RB_KB_N_OUTPUTS);
    SAME_ARRAY(outsets, RB_KB_N_OUTSETS);
    assert_true(rb_kb.n_steps > 0u); /* MARMOT's obstacle class has table steps (issue 20) */
    SAME_ARRAY(steps, rb_kb.n_steps);
    assert_non_null(g_out.robot);
    assert_memory_equal(g_out.robot, &rb_robot, sizeof rb_robot);
    /* names: the generated header's */
    rb_kb_names_t names;
    assert_int_equal(rb_kb_image_names(&g_out, &names), RB_OK);
    assert_string_equal(g_out.name, RB_KB_NAME);
    assert_string_equal(names.robot, RB_ROBOT_NAME);
    assert_string_equal(names.rules_file, RB_KB_RULES_FILE);
    static const char *const cls[] = RB_KB_CLASS_NAMES;
    static const char *const outn[] = RB_KB_OUT_NAMES;
    static const char *const units[] = RB_KB_OUT_UNITS;
    static const char *const beh[] = RB_KB_BEHAVIOUR_NAMES;
    static const unsigned lines[] = RB_KB_RULE_LINES;
    for (unsigned i = 0; i < RB_KB_N_CLASSES; i++) {
        assert_string_equal(names.cls[i], cls[i]);
    }
    for (unsigned i = 0; i < RB_KB_N_OUTPUTS; i++) {
        assert_string_equal(names.output[i], outn[i]);
        assert_string_equal(names.unit[i], units[i]);
    }
    for (unsigned i = 0; i < RB_KB_N_BEHAVIOURS; i++) {
        assert_string_equal(names.behaviour[i], beh[i]);
    }
    static const char *const sets[] = RB_KB_SET_NAMES;
    for (unsigned i = 0; i < RB_KB_N_MFS; i++) {
        assert_string_equal(names.set[i], sets[i]);
    }
    for (unsigned i = 0; i < RB_KB_N_RULES; i++) {
        assert_int_equal(g_out.rule_lines[i], lines[i]);
    }
    /* the engine takes it */
    static rb_engine_t eng;
    assert_int_equal(rb_engine_init(&eng, &g_out.kb), RB_OK);
}

/* A refusal leaves nothing bound: the engine refuses the zeroed kb. */
#define expect(want) expect_at((want), __LINE__)
static void expect_at(rb_status_t want, int line)
{
    rb_status_t st = bind_now();
    if (st != want) {
        fail_msg("line %d: status %d, want %d", line, (int)st, (int)want);
    }
    assert_null(g_out.robot);
    assert_null(g_out.kb.invars);
    static rb_engine_t eng;
    assert_int_not_equal(rb_engine_init(&eng, &g_out.kb), RB_OK);
}

static void header_fields(void **state)
{
    (void)state;
    /* each field of the header in turn, the CRC made right again */
    fresh(); g_img[0] ^= 0x01u; fix_crc(); expect(RB_ERR_IMG_MAGIC);
    fresh(); g_img[3] = 'J'; fix_crc(); expect(RB_ERR_IMG_MAGIC);
    fresh(); wr16(g_img + 4, 2u); fix_crc(); expect(RB_ERR_IMG_VERSION);
    fresh(); wr16(g_img + 6, 95u); fix_crc(); expect(RB_ERR_IMG_VERSION);
    fresh(); wr16(g_img + 30, 12u); fix_crc(); expect(RB_ERR_IMG_VERSION);
    fresh(); wr32(g_img + 8, g_len + 8u); fix_crc(); expect(RB_ERR_IMG_TRUNCATED);
    fresh(); wr32(g_img + 8, 0xFFFFFFF8u); fix_crc(); expect(RB_ERR_IMG_TRUNCATED);
    fresh(); wr32(g_img + 8, g_len - 4u); fix_crc(); expect(RB_ERR_IMG_LENGTH);   /* not a multiple of 8 */
    fresh(); wr32(g_img + 8, 64u); fix_crc(); expect(RB_ERR_IMG_LENGTH);          /* shorter than the header */
    fresh(); wr32(g_img + 8, g_len - 8u); fix_crc(); expect(RB_ERR_IMG_RANGE);    /* the last section sticks out */
    fresh(); g_img[12] ^= 0x80u; expect(RB_ERR_IMG_CRC);
    fresh(); wr32(g_img + 16, RB_KB_FORMAT_VERSION + 1u); fix_crc(); expect(RB_ERR_IMG_KB_FORMAT);
    fresh(); wr32(g_img + 20, RB_ROBOT_FORMAT_VERSION + 1u); fix_crc(); expect(RB_ERR_IMG_KB_FORMAT);
    fresh(); wr32(g_img + 24, rd32(g_img + 24) ^ 1u); fix_crc(); expect(RB_ERR_IMG_FINGERPRINT); /* not the hash's */
    /* fingerprint and hash changed together: the robot section names another KB */
    fresh(); g_img[32] ^= 0x80u; wr32(g_img + 24, rd32(g_img + 24) ^ 0x80000000u); fix_crc(); expect(RB_ERR_IMG_ROBOT);
    fresh(); wr16(g_img + 28, (uint16_t)(n_entries() - 1u)); fix_crc(); expect(RB_ERR_IMG_SECTIONS);
    fresh(); wr16(g_img + 28, (uint16_t)(n_entries() + 1u)); fix_crc(); expect(RB_ERR_IMG_SECTIONS);
    fresh(); wr16(g_img + 28, 0xFFFFu); fix_crc(); expect(RB_ERR_IMG_LENGTH);     /* the table would pass the end */
    /* the hash's first 4 bytes are the fingerprint; the rest is carried */
    fresh(); g_img[33] ^= 0x01u; fix_crc(); expect(RB_ERR_IMG_FINGERPRINT);
    fresh(); g_img[40] ^= 0xFFu; fix_crc(); assert_int_equal(bind_now(), RB_OK);
    fresh(); g_img[64] = 0u; fix_crc(); expect(RB_ERR_IMG_NAMES);                  /* empty name */
    fresh(); g_img[64 + 31] = 'x'; fix_crc(); expect(RB_ERR_IMG_NAMES);            /* text after the NUL */
    /* a 32-byte name without NUL is a good one */
    fresh(); memset(g_img + 64, 'n', 32u); fix_crc(); assert_int_equal(bind_now(), RB_OK);
    assert_int_equal(strlen(g_out.name), 32u);
}

static void section_fields(void **state)
{
    (void)state;
    fresh();
    const uint32_t n = n_entries();
    for (uint32_t i = 0; i < n; i++) {
        /* id: another section's, and one nobody knows */
        fresh(); wr16(entry(i), (uint16_t)(rd32(entry(i)) + 1u)); fix_crc(); expect(RB_ERR_IMG_SECTIONS);
        fresh(); wr16(entry(i), 999u); fix_crc(); expect(RB_ERR_IMG_SECTIONS);
        /* record size */
        fresh(); wr16(entry(i) + 2, (uint16_t)(entry(i)[2] + 1u)); fix_crc(); expect(RB_ERR_IMG_RECORD);
        /* offset: misaligned, past the end, wrapped, into the table */
        fresh(); wr32(entry(i) + 4, rd32(entry(i) + 4) + 4u); fix_crc(); expect(RB_ERR_IMG_ALIGN);
        fresh(); wr32(entry(i) + 4, g_len + 8u); fix_crc(); expect(RB_ERR_IMG_RANGE);
        fresh(); wr32(entry(i) + 4, 0xFFFFFFF8u); fix_crc(); expect(RB_ERR_IMG_RANGE);
        fresh(); wr32(entry(i) + 4, 8u); fix_crc(); expect(RB_ERR_IMG_RANGE);
        /* count: an overflowing one (count * size past 2^32 wraps in 32 bits) */
        fresh(); wr32(entry(i) + 8, 0xFFFFFFFFu); fix_crc(); expect(RB_ERR_IMG_RANGE);
        fresh(); wr32(entry(i) + 8, 0x80000001u); fix_crc(); expect(RB_ERR_IMG_RANGE);
        /* reserved */
        fresh(); wr32(entry(i) + 12, 1u); fix_crc(); expect(RB_ERR_IMG_SECTIONS);
        /* one record fewer: refused (overlap is impossible, the counts tie) */
        fresh();
        uint32_t c = rd32(entry(i) + 8);
        if (c > 0u) {
            wr32(entry(i) + 8, c - 1u); fix_crc();
            assert_int_not_equal(bind_now(), RB_OK);
        }
    }
    /* two sections swapped in the table: out of order */
    fresh();
    uint8_t tmp[16];
    memcpy(tmp, entry(4), 16u); memcpy(entry(4), entry(5), 16u); memcpy(entry(5), tmp, 16u); fix_crc();
    expect(RB_ERR_IMG_SECTIONS);
    /* overlap: a section starting inside the previous one */
    fresh();
    uint32_t k = find(17); /* knots follow invars */
    wr32(entry(k) + 4, rd32(entry(k - 1u) + 4)); fix_crc(); expect(RB_ERR_IMG_RANGE);
    /* the params section with two records */
    fresh(); wr32(entry(find(RB_KB_SEC_PARAMS)) + 8, 2u); fix_crc(); expect(RB_ERR_IMG_COUNT);
    /* counts that disagree: guard_first one short of n_cells + 1 */
    fresh(); k = find(28); wr32(entry(k) + 8, rd32(entry(k) + 8) - 1u); fix_crc(); expect(RB_ERR_IMG_COUNT);
    /* a class fewer: within the maxima (no shape is refused), but then the
     * names section has a name too many */
    fresh(); k = find(23); wr32(entry(k) + 8, rd32(entry(k) + 8) - 1u); fix_crc(); expect(RB_ERR_IMG_NAMES);
    /* no robot: a name that says there is one */
    fresh(); wr32(entry(find(RB_KB_SEC_ROBOT)) + 8, 0u); fix_crc(); expect(RB_ERR_IMG_NAMES);
    /* empty names section */
    fresh(); wr32(entry(find(RB_KB_SEC_NAMES)) + 8, 0u); fix_crc(); expect(RB_ERR_IMG_COUNT);
}

static void section_contents(void **state)
{
    (void)state;
    /* inside a section, with a right CRC: the engine's checks refuse */
    fresh();
    uint32_t off = rd32(entry(find(24)) + 4); /* cells */
    g_img[off] = 0xEEu;                        /* cell 0's class */
    fix_crc(); expect(RB_ERR_IMG_TABLES);
    fresh();
    off = rd32(entry(find(17)) + 4);           /* knots: the INT32_MIN sentinel */
    wr32(g_img + off, 0u); fix_crc(); expect(RB_ERR_IMG_TABLES);
    fresh();
    off = rd32(entry(find(26)) + 4);           /* code: CELL past the cells */
    wr16(g_img + off, (uint16_t)RB_OP(RB_OP_CELL, 0xFFFu)); fix_crc(); expect(RB_ERR_IMG_TABLES);
    fresh();
    off = rd32(entry(find(RB_KB_SEC_ROBOT)) + 4); /* robot format */
    wr32(g_img + off, RB_ROBOT_FORMAT_VERSION + 1u); fix_crc(); expect(RB_ERR_IMG_ROBOT);
    fresh();
    {
        uint32_t e = find(RB_KB_SEC_NAMES);
        off = rd32(entry(e) + 4);
        uint32_t n = rd32(entry(e) + 8);
        g_img[off + n - 1u] = 'x'; /* the last name loses its NUL */
        fix_crc(); expect(RB_ERR_IMG_NAMES);
    }
    fresh();
    {
        uint32_t e = find(RB_KB_SEC_NAMES);
        off = rd32(entry(e) + 4);
        g_img[off + 1u] = 0u; /* one name more than the counts */
        fix_crc();
        assert_int_equal(bind_now(), RB_ERR_IMG_NAMES);
    }
}

static void truncations_and_flips(void **state)
{
    (void)state;
    fresh();
    const uint32_t len = g_len;
    for (uint32_t n = 0; n < len; n++) {
        g_len = n;
        rb_status_t st = bind_now();
        assert_true(st == RB_ERR_IMG_TRUNCATED);
    }
    /* a longer buffer (a flash slot): the tail is ignored */
    fresh();
    memset(g_img + g_len, 0xFF, 64u);
    g_len += 64u;
    assert_int_equal(bind_now(), RB_OK);
    /* every single bit flipped after the CRC field: the CRC catches it,
     * except in the section count and entry size, which are checked
     * before the CRC is computed (they say where the table ends) */
    for (uint32_t i = 16u; i < len; i++) {
        fresh();
        g_img[i] ^= (uint8_t)(1u << (i % 8u));
        rb_status_t st = bind_now();
        if (i >= 28u && i < 32u) {
            assert_true(st == RB_ERR_IMG_LENGTH || st == RB_ERR_IMG_VERSION || st == RB_ERR_IMG_CRC);
        } else {
            assert_int_equal(st, RB_ERR_IMG_CRC);
        }
    }
}

static void alignment(void **state)
{
    (void)state;
    memcpy(g_img + 4, rb_kb_default_image, rb_kb_default_image_len);
    assert_int_equal(rb_kb_bind(g_img + 4, rb_kb_default_image_len, &g_out), RB_ERR_IMG_ALIGN);
    assert_int_equal(rb_kb_bind(NULL, 100u, &g_out), RB_ERR_NULL);
    assert_int_equal(rb_kb_bind(g_img, 100u, NULL), RB_ERR_NULL);
}

static void same_robot(void **state)
{
    (void)state;
    static _Alignas(8) uint8_t other[MAX_IMAGE];
    static rb_kb_image_t a, b;
    assert_int_equal(rb_kb_bind(rb_kb_default_image, rb_kb_default_image_len, &a), RB_OK);
    memcpy(other, rb_kb_default_image, rb_kb_default_image_len);
    assert_int_equal(rb_kb_bind(other, rb_kb_default_image_len, &b), RB_OK);
    assert_int_equal(rb_kb_image_same_robot(&a, &b), 1u);
    /* another knowledge base on the same robot: another fingerprint, same robot */
    const uint32_t off = rd32(other + HSIZE + 1u * ESIZE + 4u); /* the robot section: second entry */
    wr32(other + 24, 0x12345678u);
    other[32] = 0x12u; other[33] = 0x34u; other[34] = 0x56u; other[35] = 0x78u; /* the hash's head, big-endian */
    wr32(other + off + 4u, 0x12345678u);
    wr32(other + 12, rb_kb_image_crc32(0u, other + 16, rb_kb_default_image_len - 16u));
    assert_int_equal(rb_kb_bind(other, rb_kb_default_image_len, &b), RB_OK);
    assert_int_equal(rb_kb_image_same_robot(&a, &b), 1u);
    /* a robot with another wheel node id */
    other[off + offsetof(rb_robot_t, wheel)] ^= 0x01u;
    wr32(other + 12, rb_kb_image_crc32(0u, other + 16, rb_kb_default_image_len - 16u));
    assert_int_equal(rb_kb_bind(other, rb_kb_default_image_len, &b), RB_OK);
    assert_int_equal(rb_kb_image_same_robot(&a, &b), 0u);
    assert_int_equal(rb_kb_image_same_robot(&a, NULL), 0u);
}

/* The maxima (rb_config.h; here the board's: the compiled-in base's
 * counts): each count one above its maximum is refused with its own
 * status, which names the maximum; at the maximum it passes. */
static void maxima(void **state)
{
    (void)state;
    rb_kb_t kb = rb_kb;
    assert_int_equal(rb_engine_check_max(&kb), RB_OK);
    assert_int_equal(rb_engine_check_kb(&kb), RB_OK);
#define OVER(field, most, status)                                                  \
    do {                                                                         \
        kb = rb_kb;                                                              \
        kb.field = (uint16_t)((most) + 1);                                       \
        assert_int_equal(rb_engine_check_max(&kb), (status));                    \
        assert_int_equal(rb_engine_check_kb(&kb), (status));                     \
        assert_int_equal(rb_engine_maximum(status), (most));                   \
        assert_non_null(strstr(rb_kb_image_strerror(status), #most));            \
    } while (0)
    OVER(n_classes, RB_CFG_MAX_CLASSES, RB_ERR_IMG_MAX_CLASSES);
    OVER(n_invars, RB_CFG_MAX_INVARS, RB_ERR_IMG_MAX_INVARS);
    OVER(n_mfs, RB_CFG_MAX_SETS, RB_ERR_IMG_MAX_SETS);
    OVER(n_cells, RB_CFG_MAX_CELLS, RB_ERR_IMG_MAX_CELLS);
    OVER(n_rules, RB_CFG_MAX_RULES, RB_ERR_IMG_MAX_RULES);
    OVER(n_behaviours, RB_CFG_MAX_BEHAVIOURS, RB_ERR_IMG_MAX_BEHAVIOURS);
    OVER(n_outvars, RB_CFG_MAX_OUTPUTS, RB_ERR_IMG_MAX_OUTPUTS);
    OVER(n_outsets, RB_CFG_MAX_OUTSETS, RB_ERR_IMG_MAX_OUTSETS);
    OVER(max_objects, RB_CFG_MAX_OBJECTS, RB_ERR_IMG_MAX_OBJECTS);
#undef OVER
    /* a region with one set more than any of the base's */
    static uint64_t masks[RB_KB_N_MASKS];
    memcpy(masks, rb_kb.masks, sizeof masks);
    masks[0] = ((uint64_t)1 << (RB_CFG_MAX_REGION_SETS + 1)) - 1u;
    kb = rb_kb;
    kb.masks = masks;
    assert_int_equal(rb_engine_check_max(&kb), RB_ERR_IMG_MAX_REGION_SETS);
    masks[0] >>= 1; /* RB_CFG_MAX_REGION_SETS sets: fits */
    assert_int_equal(rb_engine_check_max(&kb), RB_OK);
    /* a fast class with more region sets per region */
    static rb_class_t classes[RB_KB_N_CLASSES];
    memcpy(classes, rb_kb.classes, sizeof classes);
    kb = rb_kb;
    kb.classes = classes;
    for (unsigned c = 0; c < RB_KB_N_CLASSES; c++) {
        if (classes[c].map == (uint8_t)RB_MAP_GRID && classes[c].fast != 0u) {
            classes[c].k_a = (uint8_t)(RB_CFG_MAX_REGION_SETS + 1);
            assert_int_equal(rb_engine_check_max(&kb), RB_ERR_IMG_MAX_REGION_SETS);
            classes[c].k_a = rb_kb.classes[c].k_a;
        }
    }
    assert_int_equal(rb_engine_check_max(&kb), RB_OK);
    /* a triggering condition one deeper than the stack: cells 0 .. MAX
     * pushed, then one AND of them all */
    static uint16_t code[RB_KB_N_CODE + RB_CFG_MAX_STACK + 2];
    memcpy(code, rb_kb.code, sizeof rb_kb.code[0] * RB_KB_N_CODE);
    static rb_behaviour_t beh[RB_KB_N_BEHAVIOURS];
    memcpy(beh, rb_kb.behaviours, sizeof beh);
    for (unsigned i = 0; i <= RB_CFG_MAX_STACK; i++) {
        code[RB_KB_N_CODE + i] = RB_OP(RB_OP_CELL, i);
    }
    code[RB_KB_N_CODE + RB_CFG_MAX_STACK + 1] = RB_OP(RB_OP_AND, RB_CFG_MAX_STACK + 1);
    beh[0].trigger.code = RB_KB_N_CODE;
    beh[0].trigger.len = RB_CFG_MAX_STACK + 2;
    kb = rb_kb;
    kb.code = code;
    kb.n_code = RB_KB_N_CODE + RB_CFG_MAX_STACK + 2;
    kb.behaviours = beh;
    assert_int_equal(rb_engine_check_kb(&kb), RB_ERR_IMG_MAX_STACK);
    assert_int_equal(rb_engine_maximum(RB_ERR_IMG_MAX_STACK), RB_CFG_MAX_STACK);
    /* any other status names no maximum */
    assert_int_equal(rb_engine_maximum(RB_ERR_IMG_CRC), 0u);
    assert_int_equal(rb_engine_maximum(RB_OK), 0u);
}

static void messages(void **state)
{
    (void)state;
    for (int s = 0; s < 80; s++) {
        const char *m = rb_kb_image_strerror((rb_status_t)s);
        assert_non_null(m);
        assert_true(strlen(m) > 0u);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(crc_reference),
        cmocka_unit_test(bound_equals_compiled),
        cmocka_unit_test(header_fields),
        cmocka_unit_test(section_fields),
        cmocka_unit_test(section_contents),
        cmocka_unit_test(truncations_and_flips),
        cmocka_unit_test(alignment),
        cmocka_unit_test(same_robot),
        cmocka_unit_test(maxima),
        cmocka_unit_test(messages),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
