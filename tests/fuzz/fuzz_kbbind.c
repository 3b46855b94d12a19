/*
 * fuzz_kbbind.c - libFuzzer harness: rb_kb_bind on arbitrary bytes.
 *
 * Input: one mode byte, then the image. Mode bit 0: recompute the CRC over
 * [16, the length field) first (or the whole input when that field is
 * past it), as a hostile sender would, so that the fuzzer gets past the
 * CRC to the section table, the counts and the engine's table checks.
 * The image is copied into a buffer of exactly its size (malloc: 16-byte
 * aligned), so ASan reports any read past the end.
 *
 * Invariants: bind never reads outside the image; RB_OK only when the
 * length field fits the input and every bound array lies inside the image;
 * a bound image initialises the engine and steps on an empty and a full
 * snapshot; a refusal leaves a kb that rb_engine_init refuses too.
 * The seed corpus: tests/fuzz/corpus/kbbind, and the default base's image
 * that the make rule drops into the work folder.
 */
#include <string.h>

#include "fuzz_common.h"
#include "rb_kb_image.h"

static rb_kb_image_t g_img;
static rb_engine_t g_eng;
static rb_snapshot_t g_snap;
static rb_output_t g_out;

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static int inside(const void *p, size_t bytes, const uint8_t *img, size_t n)
{
    const uint8_t *q = (const uint8_t *)p;
    return q >= img && bytes <= n && (size_t)(q - img) <= n - bytes;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1u || size > (1u << 20)) {
        return 0;
    }
    const uint8_t mode = data[0];
    const size_t n = size - 1u;
    uint8_t *img = (uint8_t *)malloc(n > 0u ? n : 1u);
    FZ_CHECK(img != NULL);
    memcpy(img, data + 1, n);
    if ((mode & 1u) != 0u && n >= 16u) {
        uint32_t len = (uint32_t)img[8] | ((uint32_t)img[9] << 8) | ((uint32_t)img[10] << 16) | ((uint32_t)img[11] << 24);
        if (len < 16u || len > n) {
            len = (uint32_t)n;
        }
        put32(img + 12, rb_kb_image_crc32(0u, img + 16, len - 16u));
    }
    rb_status_t st = rb_kb_bind(img, (uint32_t)n, &g_img);
    if (st == RB_OK) {
        const rb_kb_t *kb = &g_img.kb;
        FZ_CHECK(g_img.header != NULL && g_img.header->length <= n);
        FZ_CHECK(inside(kb->invars, kb->n_invars * sizeof kb->invars[0], img, n));
        FZ_CHECK(inside(kb->outsets, kb->n_outsets * sizeof kb->outsets[0], img, n));
        FZ_CHECK(inside(kb->mf_points, kb->n_mf_points * sizeof kb->mf_points[0], img, n));
        /* a base of any shape binds, within the maxima */
        FZ_CHECK(kb->n_classes <= RB_CFG_MAX_CLASSES && kb->n_invars <= RB_CFG_MAX_INVARS &&
                 kb->n_mfs <= RB_CFG_MAX_SETS && kb->n_cells <= RB_CFG_MAX_CELLS && kb->n_rules <= RB_CFG_MAX_RULES &&
                 kb->n_behaviours <= RB_CFG_MAX_BEHAVIOURS && kb->n_outvars <= RB_CFG_MAX_OUTPUTS &&
                 kb->n_outsets <= RB_CFG_MAX_OUTSETS && kb->max_objects <= RB_CFG_MAX_OBJECTS);
        FZ_CHECK(g_img.robot == NULL || inside(g_img.robot, sizeof *g_img.robot, img, n));
        FZ_CHECK(rb_engine_init(&g_eng, kb) == RB_OK);
        memset(&g_snap, 0, sizeof g_snap);
        rb_status_t s1 = rb_engine_step(&g_eng, &g_snap, &g_out);
        FZ_CHECK(s1 == RB_OK || s1 == RB_DEFAULTED);
        g_snap.count = kb->max_objects;
        for (uint16_t k = 0; k < kb->max_objects; k++) {
            g_snap.obj[k].cls = (uint8_t)(k % kb->n_classes);
            g_snap.obj[k].distance = (int32_t)(k * 997 % 40000);
            g_snap.obj[k].heading = (int32_t)(k * 331 % 5760);
            g_snap.obj[k].radius = (int32_t)(k * 13 % 2000);
        }
        s1 = rb_engine_step(&g_eng, &g_snap, &g_out);
        FZ_CHECK(s1 == RB_OK || s1 == RB_DEFAULTED);
        rb_kb_names_t names;
        FZ_CHECK(rb_kb_image_names(&g_img, &names) == RB_OK);
        for (uint16_t i = 0; i < kb->n_classes; i++) {
            FZ_CHECK(names.cls[i] != NULL && inside(names.cls[i], strlen(names.cls[i]) + 1u, img, n));
        }
        for (uint16_t i = 0; i < kb->n_mfs; i++) {
            FZ_CHECK(names.set[i] != NULL && inside(names.set[i], strlen(names.set[i]) + 1u, img, n));
        }
    } else {
        FZ_CHECK(g_img.robot == NULL && g_img.kb.invars == NULL);
        FZ_CHECK(rb_engine_init(&g_eng, &g_img.kb) != RB_OK);
    }
    free(img);
    return 0;
}
