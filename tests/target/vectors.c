/*
 * vectors.c - see vectors.h. Edge cases: empty world, full world, more than
 * fits, headings at 0 / 359.9375 / 360 / -0.0625 / +-720 / beyond, distances
 * at every breakpoint of every distance-like membership table (and one Q4
 * step either side), radius larger than distance, the largest radius, the
 * largest distance and one beyond, an undeclared class.
 */
#include "vectors.h"

#define MAXD ((int32_t)RB_CFG_MAX_DISTANCE_MM * RB_FIXED_ONE)
#define MAXH ((int32_t)RB_CFG_MAX_HEADING_DEG * RB_FIXED_ONE)

static uint32_t xs(uint32_t *st)
{
    uint32_t x = *st;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    *st = x;
    return x;
}

static void put(rb_snapshot_t *s, uint16_t k, uint8_t cls, int32_t d, int32_t h, int32_t r)
{
    s->obj[k].cls = cls;
    s->obj[k].reserved[0] = s->obj[k].reserved[1] = s->obj[k].reserved[2] = 0;
    s->obj[k].distance = d;
    s->obj[k].heading = h;
    s->obj[k].radius = r;
}

static void clear(rb_snapshot_t *s, uint32_t seq)
{
    s->count = 0;
    s->reserved = 0;
    s->seq = seq;
    for (uint16_t k = 0; k < RB_KB_MAX_OBJECTS; k++) {
        put(s, k, 0, 0, 0, 0);
    }
}

/* Breakpoint j (0 .. 2 * n_mfs - 1) of the distance-like tables: the first
 * and last table entry of each membership function. -1 if not distance. */
static int32_t breakpoint(const rb_kb_t *kb, uint32_t j)
{
    const rb_mf_t *mf = &kb->mfs[(j / 2u) % kb->n_mfs];
    const rb_invar_t *v = &kb->invars[mf->var];
    if (v->source == (uint8_t)RB_SRC_HEADING) {
        return -1;
    }
    int32_t span = (int32_t)((uint32_t)(mf->n - 1u) << v->shift);
    return (j % 2u == 0u) ? mf->lo : mf->lo + span;
}

static const int32_t edge_headings[] = {0, 5759, 5760, -1, -16, 16, 2880, -11520, 11520, 11521, -11521, 5761};
#define N_EDGE_HEADINGS ((uint32_t)(sizeof edge_headings / sizeof edge_headings[0]))
#define N_FIXED_EDGES 12u

uint32_t vec_n_edge(const rb_kb_t *kb)
{
    return N_FIXED_EDGES + N_EDGE_HEADINGS + 6u * kb->n_mfs;
}

static void edge(const rb_kb_t *kb, uint32_t i, rb_snapshot_t *s)
{
    uint8_t obst = (uint8_t)(kb->n_classes > 1u ? 1u : 0u);
    switch (i) {
    case 0: /* nothing at all */
        break;
    case 1: /* target only, straight ahead */
        s->count = 1;
        put(s, 0, 0, RB_FX(999), 0, RB_FX(5));
        break;
    case 2: /* every slot used */
    case 3: /* one more than fits: RB_ERR_TOO_MANY_OBJECTS */
        s->count = (uint16_t)(RB_KB_MAX_OBJECTS + (i == 3u ? 1 : 0));
        if (s->count > RB_KB_MAX_OBJECTS) {
            s->count = RB_KB_MAX_OBJECTS; /* storage bound; count set below */
        }
        put(s, 0, 0, RB_FX(800), RB_FX(10), RB_FX(5));
        for (uint16_t k = 1; k < RB_KB_MAX_OBJECTS; k++) {
            put(s, k, obst, RB_FX(200) + (int32_t)k * 37, (int32_t)k * 90, RB_FX(5));
        }
        if (i == 3u) {
            s->count = (uint16_t)(RB_KB_MAX_OBJECTS + 1);
        }
        break;
    case 4: /* radius larger than distance: clearance 0 */
        s->count = 2;
        put(s, 0, 0, RB_FX(500), 0, RB_FX(5));
        put(s, 1, obst, RB_FX(100), RB_FX(5), RB_FX(300));
        break;
    case 5: /* the largest radius */
        s->count = 2;
        put(s, 0, 0, RB_FX(500), 0, RB_FX(5));
        put(s, 1, obst, MAXD, RB_FX(90), MAXD);
        break;
    case 6: /* largest distance */
        s->count = 1;
        put(s, 0, 0, MAXD, RB_FX(180), 0);
        break;
    case 7: /* one Q4 step beyond: RB_ERR_RANGE */
        s->count = 1;
        put(s, 0, 0, MAXD + 1, 0, 0);
        break;
    case 8: /* negative distance: RB_ERR_RANGE */
        s->count = 1;
        put(s, 0, 0, -1, 0, 0);
        break;
    case 9: /* undeclared class: RB_ERR_BAD_CLASS */
        s->count = 2;
        put(s, 0, 0, RB_FX(500), 0, 0);
        put(s, 1, (uint8_t)kb->n_classes, RB_FX(100), 0, 0);
        break;
    case 10: /* obstacles only, no target */
        s->count = 3;
        put(s, 0, obst, RB_FX(150), 0, RB_FX(5));
        put(s, 1, obst, RB_FX(150), RB_FX(120), RB_FX(5));
        put(s, 2, obst, RB_FX(150), RB_FX(240), RB_FX(5));
        break;
    case 11: /* zero distance, zero radius */
        s->count = 2;
        put(s, 0, 0, 0, 0, 0);
        put(s, 1, obst, 0, 0, 0);
        break;
    default:
        break;
    }
}

void vec_make(const rb_kb_t *kb, uint32_t i, rb_snapshot_t *s)
{
    clear(s, i);
    uint8_t obst = (uint8_t)(kb->n_classes > 1u ? 1u : 0u);
    if (i < N_FIXED_EDGES) {
        edge(kb, i, s);
        return;
    }
    uint32_t j = i - N_FIXED_EDGES;
    if (j < N_EDGE_HEADINGS) { /* one target and one obstacle at an edge heading */
        s->count = 2;
        put(s, 0, 0, RB_FX(400), edge_headings[j], RB_FX(5));
        put(s, 1, obst, RB_FX(200), edge_headings[j], RB_FX(5));
        return;
    }
    j -= N_EDGE_HEADINGS;
    if (j < 6u * kb->n_mfs) { /* breakpoints, and one Q4 step either side */
        int32_t b = breakpoint(kb, j / 3u);
        int32_t d = (b < 0 ? RB_FX(300) : b) + (int32_t)(j % 3u) - 1;
        if (d < 0) {
            d = 0;
        }
        s->count = 2;
        put(s, 0, 0, d, RB_FX(30), 0);
        put(s, 1, obst, d, RB_FX(330), 0);
        return;
    }
    /* random worlds */
    uint32_t st = i * 2654435761u + 0x9E3779B9u;
    if (st == 0u) {
        st = 1u;
    }
    (void)xs(&st);
    uint32_t r = xs(&st);
    uint16_t n;
    switch (r % 8u) {
    case 0: n = 0; break;
    case 1: n = 1; break;
    case 2: n = 6; break;
    case 3: n = 10; break;
    case 4: n = (uint16_t)(RB_KB_MAX_OBJECTS < 51 ? RB_KB_MAX_OBJECTS : 51); break;
    default: n = (uint16_t)(xs(&st) % (RB_KB_MAX_OBJECTS + 1u)); break;
    }
    s->count = n;
    for (uint16_t k = 0; k < n; k++) {
        uint32_t a = xs(&st);
        uint8_t cls = (uint8_t)(k == 0u ? 0u : obst);
        if ((a & 0xFFu) == 0u) {
            cls = (uint8_t)(xs(&st) % kb->n_classes);
        }
        int32_t d = (int32_t)(xs(&st) % (uint32_t)RB_FX(2000));
        if ((a & 0xF00u) == 0u) {
            d = (int32_t)(xs(&st) % (uint32_t)(MAXD + 1));
        }
        int32_t h = (int32_t)(xs(&st) % (uint32_t)(2 * MAXH + 1)) - MAXH;
        int32_t rad = (int32_t)(xs(&st) % (uint32_t)RB_FX(200));
        if ((a & 0xF000u) == 0u) {
            rad = (int32_t)(xs(&st) % (uint32_t)(MAXD + 1));
        }
        put(s, k, cls, d, h, rad);
    }
    /* about one world in 200: one bad field, so the error path is compared too */
    if (n > 0u && (r >> 8) % 200u == 0u) {
        s->obj[n - 1u].heading = MAXH + 1;
    }
}

void vec_paper_case(uint32_t which, rb_snapshot_t *s)
{
    static const uint16_t obstacles[4] = {0, 5, 9, 50};
    clear(s, which);
    uint16_t n = (uint16_t)(1u + obstacles[which & 3u]);
    if (n > RB_KB_MAX_OBJECTS) {
        n = RB_KB_MAX_OBJECTS;
    }
    s->count = n;
    /* target 999 mm ahead (the paper's initial condition) */
    put(s, 0, 0, RB_FX(999), 0, RB_FX(5));
    uint32_t st = 0x12345678u;
    for (uint16_t k = 1; k < n; k++) {
        int32_t d = RB_FX(150) + (int32_t)(xs(&st) % (uint32_t)RB_FX(1500));
        int32_t h = (int32_t)(xs(&st) % (uint32_t)RB_FX(360));
        put(s, k, RB_KB_N_CLASSES > 1 ? 1u : 0u, d, h, RB_FX(5));
    }
}
