/*
 * rb_kb_image.c - check a knowledge image and bind an rb_kb_t to it
 * (rb_kb_image.h; the format: docs/knowledge-image.md).
 *
 * Order of the checks: nothing is read through a header field before the
 * field has been checked against the bytes there are. Sums of offsets and
 * sizes are done in 64 bits, so no count can wrap them.
 */
#include <stddef.h>

#include "rb_kb_image.h"

/* ---- The layout is the C records' own: pin it ------------------------- */

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "knowledge images are little-endian and bound in place: this target is not"
#endif

#define RB_PIN(type, size) _Static_assert(sizeof(type) == (size), #type " is not the size docs/knowledge-image.md gives")
#define RB_AT(type, field, off) _Static_assert(offsetof(type, field) == (off), #type "." #field " moved (docs/knowledge-image.md)")

RB_PIN(rb_kb_image_header_t, 96);
RB_AT(rb_kb_image_header_t, length, 8);
RB_AT(rb_kb_image_header_t, crc32, 12);
RB_AT(rb_kb_image_header_t, kb_format, 16);
RB_AT(rb_kb_image_header_t, fingerprint, 24);
RB_AT(rb_kb_image_header_t, n_sections, 28);
RB_AT(rb_kb_image_header_t, hash, 32);
RB_AT(rb_kb_image_header_t, name, 64);
RB_PIN(rb_kb_image_section_t, 16);
RB_AT(rb_kb_image_section_t, offset, 4);
RB_AT(rb_kb_image_section_t, count, 8);
RB_PIN(rb_kb_image_params_t, 12);
RB_AT(rb_kb_image_params_t, min_activation, 4);
RB_AT(rb_kb_image_params_t, role_speed, 6);
RB_AT(rb_kb_image_params_t, max_objects, 10);

RB_PIN(rb_invar_t, 24);
RB_AT(rb_invar_t, min, 4);
RB_AT(rb_invar_t, max, 8);
RB_AT(rb_invar_t, first_knot, 12);
RB_AT(rb_invar_t, first_mask, 14);
RB_AT(rb_invar_t, first_bucket, 16);
RB_AT(rb_invar_t, last_bucket, 18);
RB_AT(rb_invar_t, bucket_shift, 20);
RB_AT(rb_invar_t, n_mfs, 23);
RB_PIN(rb_rset_t, 4);
RB_AT(rb_rset_t, mul, 2);
RB_AT(rb_rset_t, slot, 3);
RB_PIN(rb_mf_t, 16);
RB_AT(rb_mf_t, n, 4);
RB_AT(rb_mf_t, below, 6);
RB_AT(rb_mf_t, above, 8);
RB_AT(rb_mf_t, var, 10);
RB_AT(rb_mf_t, shift, 11);
RB_AT(rb_mf_t, offset, 12);
RB_PIN(rb_class_t, 56);
RB_AT(rb_class_t, gate_lo, 8);
RB_AT(rb_class_t, gate_hi, 12);
RB_AT(rb_class_t, first_cell, 16);
RB_AT(rb_class_t, n_cells, 18);
RB_AT(rb_class_t, first_grid, 20);
RB_AT(rb_class_t, first_rset_a, 22);
RB_AT(rb_class_t, first_rset_b, 24);
RB_AT(rb_class_t, k_a, 26);
RB_AT(rb_class_t, map, 28);
RB_AT(rb_class_t, var_a, 29);
RB_AT(rb_class_t, var_b, 30);
RB_AT(rb_class_t, fast, 31);
RB_AT(rb_class_t, kinds, 32);
RB_AT(rb_class_t, step_lo_a, 36);
RB_AT(rb_class_t, step_lo_b, 40);
RB_AT(rb_class_t, first_step_a, 44);
RB_AT(rb_class_t, n_steps_a, 46);
RB_AT(rb_class_t, first_step_b, 48);
RB_AT(rb_class_t, n_steps_b, 50);
RB_PIN(rb_map_step_t, 20);
RB_AT(rb_map_step_t, d, 8);
RB_AT(rb_map_step_t, at, 16);
RB_PIN(rb_cell_t, 12);
RB_AT(rb_cell_t, n_terms, 1);
RB_AT(rb_cell_t, mf, 2);
RB_AT(rb_cell_t, run_end, 10);
RB_PIN(rb_program_t, 4);
RB_PIN(rb_rule_t, 12);
RB_AT(rb_rule_t, first_cons, 4);
RB_AT(rb_rule_t, n_cons, 6);
RB_AT(rb_rule_t, guard, 8);
RB_AT(rb_rule_t, flat, 10);
RB_AT(rb_rule_t, beh, 11);
RB_PIN(rb_guarded_t, 8);
RB_AT(rb_guarded_t, other, 2);
RB_AT(rb_guarded_t, first_cons, 4);
RB_AT(rb_guarded_t, n_cons, 6);
RB_AT(rb_guarded_t, beh, 7);
RB_PIN(rb_behaviour_t, 16);
RB_AT(rb_behaviour_t, threshold, 4);
RB_AT(rb_behaviour_t, hysteresis, 6);
RB_AT(rb_behaviour_t, weight, 8);
RB_AT(rb_behaviour_t, tnorm, 10);
RB_AT(rb_behaviour_t, tconorm, 11);
RB_AT(rb_behaviour_t, first_rule, 12);
RB_AT(rb_behaviour_t, n_rules, 14);
RB_PIN(rb_outvar_t, 20);
RB_AT(rb_outvar_t, default_value, 8);
RB_AT(rb_outvar_t, first_set, 12);
RB_AT(rb_outvar_t, n_sets, 14);
RB_AT(rb_outvar_t, circular, 15);
RB_AT(rb_outvar_t, defuzz, 16);
RB_PIN(rb_outset_t, 48);
RB_AT(rb_outset_t, centre, 16);
RB_AT(rb_outset_t, cos_q15, 20);
RB_AT(rb_outset_t, sin_q15, 22);
RB_AT(rb_outset_t, c3, 24);
RB_AT(rb_outset_t, len, 32);
RB_AT(rb_outset_t, rf, 36);
RB_AT(rb_outset_t, f, 40);
RB_AT(rb_outset_t, sym, 44);

RB_PIN(rb_wheel_t, 16);
RB_AT(rb_wheel_t, angle_deg, 2);
RB_AT(rb_wheel_t, inv_fwd, 4);
RB_PIN(rb_pdo_map_t, 4);
RB_PIN(rb_pdo_t, 24);
RB_AT(rb_pdo_t, trans_type, 4);
RB_AT(rb_pdo_t, map, 8);
RB_PIN(rb_sdo_entry_t, 12);
RB_AT(rb_sdo_entry_t, value, 4);
RB_AT(rb_sdo_entry_t, add_node_id, 8);
RB_PIN(rb_envelope_cfg_t, 24);
RB_AT(rb_envelope_cfg_t, classes, 4);
RB_PIN(rb_robot_t, 700);
RB_AT(rb_robot_t, wheel, 8);
RB_AT(rb_robot_t, fwd, 56);
RB_AT(rb_robot_t, max_wheel_vel, 92);
RB_AT(rb_robot_t, control_period_ms, 116);
RB_AT(rb_robot_t, sdo_retries, 128);
RB_AT(rb_robot_t, boot_timeout_ms, 130);
RB_AT(rb_robot_t, fault_reset, 138);
RB_AT(rb_robot_t, rpdo, 140);
RB_AT(rb_robot_t, tpdo, 164);
RB_AT(rb_robot_t, rpdo_cw_off, 188);
RB_AT(rb_robot_t, n_sdo, 192);
RB_AT(rb_robot_t, sdo, 196);
RB_AT(rb_robot_t, envelope, 676);

/* ---- The section table ------------------------------------------------ */

enum {
    SEC_PARAMS,
    SEC_ROBOT,
    SEC_NAMES,
    SEC_RULE_LINES,
#define RB_SEC_ENUM(id, name, type, least) SEC_##name,
    RB_KB_IMAGE_ARRAYS(RB_SEC_ENUM)
#undef RB_SEC_ENUM
    SEC_COUNT
};

typedef struct {
    uint16_t id;
    uint16_t size;   /* record size */
    uint32_t least;  /* fewest records */
    uint32_t most;   /* most records */
} sec_kind_t;

static const sec_kind_t sec_kinds[SEC_COUNT] = {
    { RB_KB_SEC_PARAMS, (uint16_t)sizeof(rb_kb_image_params_t), 1u, 1u },
    { RB_KB_SEC_ROBOT, (uint16_t)sizeof(rb_robot_t), 0u, 1u },
    { RB_KB_SEC_NAMES, 1u, 1u, 0xFFFFu },
    { RB_KB_SEC_RULE_LINES, (uint16_t)sizeof(uint32_t), 1u, 0xFFFFu },
#define RB_SEC_KIND(id, name, type, least) { (id), (uint16_t)sizeof(type), (least), 0xFFFFu },
    RB_KB_IMAGE_ARRAYS(RB_SEC_KIND)
#undef RB_SEC_KIND
};

/* ---- CRC-32 ------------------------------------------------------------ */

/* Four bits at a time from a 16-entry table (64 B of flash, not the 1 KiB
 * of a byte table): about a quarter of the bitwise loop's instructions. */
static const uint32_t crc_nibble[16] = {
    0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u, 0x4DB26158u, 0x5005713Cu,
    0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu, 0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu,
};

uint32_t rb_kb_image_crc32(uint32_t crc, const uint8_t *data, uint32_t n)
{
    crc = ~crc;
    for (uint32_t i = 0; i < n; i++) {
        crc ^= data[i];
        crc = (crc >> 4) ^ crc_nibble[crc & 15u];
        crc = (crc >> 4) ^ crc_nibble[crc & 15u];
    }
    return ~crc;
}

/* ---- Reading little-endian fields byte by byte --------------------------
 * The header is read with explicit byte loads: it is checked before the
 * image is known to be an image at all. */

static uint16_t le16(const uint8_t *p)
{
    return (uint16_t)(p[0] | (uint16_t)(p[1] << 8));
}

static uint32_t le32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* The strings of the names section: count NUL-terminated strings from
 * *at, each pointer into dst (dst may be NULL to skip). RB_ERR_IMG_NAMES
 * if one runs past end. */
static rb_status_t take_names(const char *base, uint32_t end, uint32_t *at, const char **dst, uint32_t count)
{
    for (uint32_t i = 0; i < count; i++) {
        uint32_t p = *at;
        while (p < end && base[p] != '\0') { /* bounded by end */
            p++;
        }
        if (p >= end) {
            return RB_ERR_IMG_NAMES;
        }
        if (dst != NULL) {
            dst[i] = &base[*at];
        }
        *at = p + 1u;
    }
    return RB_OK;
}

/* Walk the names section: every string where rb_kb_names_t says, each
 * stored in *dst unless dst is NULL (bind only checks the section: the
 * board never prints a name, and keeping the pointers would take 108 B of
 * its RAM; the host asks for them with rb_kb_image_names). */
static rb_status_t walk_names(rb_kb_names_t *dst, const rb_kb_t *kb, const char *names, uint32_t n)
{
    uint32_t at = 0u;
    rb_status_t st = take_names(names, n, &at, dst != NULL ? &dst->robot : NULL, 1u);
    if (st == RB_OK) {
        st = take_names(names, n, &at, dst != NULL ? &dst->rules_file : NULL, 1u);
    }
    if (st == RB_OK) {
        st = take_names(names, n, &at, dst != NULL ? dst->cls : NULL, kb->n_classes);
    }
    if (st == RB_OK) {
        st = take_names(names, n, &at, dst != NULL ? dst->input : NULL, kb->n_invars);
    }
    if (st == RB_OK) {
        st = take_names(names, n, &at, dst != NULL ? dst->output : NULL, kb->n_outvars);
    }
    if (st == RB_OK) {
        st = take_names(names, n, &at, dst != NULL ? dst->unit : NULL, kb->n_outvars);
    }
    if (st == RB_OK) {
        st = take_names(names, n, &at, dst != NULL ? dst->behaviour : NULL, kb->n_behaviours);
    }
    if (st == RB_OK) {
        st = take_names(names, n, &at, dst != NULL ? dst->set : NULL, kb->n_mfs);
    }
    if (st == RB_OK && at != n) {
        st = RB_ERR_IMG_NAMES; /* nothing may follow the last name */
    }
    return st;
}

rb_status_t rb_kb_image_names(const rb_kb_image_t *img, rb_kb_names_t *names)
{
    if (img == NULL || names == NULL || img->names_sec == NULL) {
        return RB_ERR_NULL;
    }
    return walk_names(names, &img->kb, img->names_sec, img->names_len);
}

static void zero(rb_kb_image_t *out)
{
    uint8_t *p = (uint8_t *)out;
    for (size_t i = 0; i < sizeof *out; i++) {
        p[i] = 0u;
    }
}

/* The header and the section table: where each section is and how many
 * records it holds. Reads only inside [image, image + length). */
static rb_status_t check_container(const uint8_t *image, uint32_t length, uint32_t sec_off[SEC_COUNT],
                                   uint32_t sec_count[SEC_COUNT])
{
    const uint32_t hsize = (uint32_t)sizeof(rb_kb_image_header_t);
    if (length < hsize) {
        return RB_ERR_IMG_TRUNCATED;
    }
    if (le32(image) != RB_KB_IMAGE_MAGIC) {
        return RB_ERR_IMG_MAGIC;
    }
    if (le16(image + 4) != RB_KB_IMAGE_VERSION || le16(image + 6) != hsize ||
        le16(image + 30) != (uint16_t)sizeof(rb_kb_image_section_t)) {
        return RB_ERR_IMG_VERSION;
    }
    const uint32_t n_sec = le16(image + 28);
    const uint32_t total = le32(image + 8);
    const uint64_t table_end = (uint64_t)hsize + (uint64_t)n_sec * sizeof(rb_kb_image_section_t);
    if (total < table_end || total % RB_KB_IMAGE_ALIGN != 0u) {
        return RB_ERR_IMG_LENGTH;
    }
    if (total > length) {
        return RB_ERR_IMG_TRUNCATED;
    }
    if (rb_kb_image_crc32(0u, image + RB_KB_IMAGE_CRC_FROM, total - RB_KB_IMAGE_CRC_FROM) != le32(image + 12)) {
        return RB_ERR_IMG_CRC;
    }
    if (le32(image + 16) != RB_KB_FORMAT_VERSION || le32(image + 20) != RB_ROBOT_FORMAT_VERSION) {
        return RB_ERR_IMG_KB_FORMAT;
    }
    /* the 32-bit fingerprint is the hash's first 4 bytes, big-endian */
    const uint32_t head = ((uint32_t)image[32] << 24) | ((uint32_t)image[33] << 16) | ((uint32_t)image[34] << 8) | image[35];
    if (le32(image + 24) != head) {
        return RB_ERR_IMG_FINGERPRINT;
    }
    if (n_sec != SEC_COUNT) {
        return RB_ERR_IMG_SECTIONS;
    }
    uint64_t prev_end = table_end;
    for (uint32_t i = 0; i < SEC_COUNT; i++) {
        const uint8_t *e = image + (size_t)hsize + (size_t)i * sizeof(rb_kb_image_section_t);
        const sec_kind_t *k = &sec_kinds[i];
        if (le16(e) != k->id || le32(e + 12) != 0u) {
            return RB_ERR_IMG_SECTIONS;
        }
        if (le16(e + 2) != k->size) {
            return RB_ERR_IMG_RECORD;
        }
        const uint32_t off = le32(e + 4);
        const uint32_t count = le32(e + 8);
        if (off % RB_KB_IMAGE_ALIGN != 0u) {
            return RB_ERR_IMG_ALIGN;
        }
        /* sections follow the table and each other, in id order, and end
         * inside the image: 64-bit sums, so no count wraps them */
        const uint64_t end = (uint64_t)off + (uint64_t)count * k->size;
        if (off < prev_end || end > total) {
            return RB_ERR_IMG_RANGE;
        }
        if (count < k->least || count > k->most) {
            return RB_ERR_IMG_COUNT;
        }
        prev_end = end;
        sec_off[i] = off;
        sec_count[i] = count;
    }
    return RB_OK;
}

rb_status_t rb_kb_bind(const uint8_t *image, uint32_t length, rb_kb_image_t *out)
{
    if (out == NULL) {
        return RB_ERR_NULL;
    }
    zero(out);
    if (image == NULL) {
        return RB_ERR_NULL;
    }
    if (((uintptr_t)image % RB_KB_IMAGE_ALIGN) != 0u) {
        return RB_ERR_IMG_ALIGN;
    }
    uint32_t off[SEC_COUNT];
    uint32_t n[SEC_COUNT];
    rb_status_t st = check_container(image, length, off, n);
    if (st != RB_OK) {
        return st;
    }
    /* From here every section is known to be inside the image, aligned to
     * 8 (so to its record's alignment) and of its record's size: the
     * records may be read in place. */
    const rb_kb_image_header_t *h = (const rb_kb_image_header_t *)(const void *)image;
    out->header = h;
    out->fingerprint = h->fingerprint;
    /* a name of 1 to 32 bytes, NUL-padded: nothing after the first NUL */
    uint8_t ended = 0u;
    for (uint32_t i = 0; i < RB_KB_IMAGE_NAME_LEN; i++) {
        if ((ended != 0u && h->name[i] != '\0') || (i == 0u && h->name[0] == '\0')) {
            zero(out);
            return RB_ERR_IMG_NAMES;
        }
        ended |= (uint8_t)(h->name[i] == '\0');
        out->name[i] = h->name[i];
    }

    rb_kb_t *kb = &out->kb;
    const rb_kb_image_params_t *par = (const rb_kb_image_params_t *)(const void *)(image + off[SEC_PARAMS]);
    kb->format = h->kb_format;
    kb->fingerprint = h->fingerprint;
    kb->tnorm = par->tnorm;
    kb->tconorm = par->tconorm;
    kb->desirability = par->desirability;
    kb->arbitration = par->arbitration;
    kb->min_activation = par->min_activation;
    kb->role_speed = par->role_speed;
    kb->role_direction = par->role_direction;
    kb->role_rotation = par->role_rotation;
    kb->max_objects = par->max_objects;
#define RB_SEC_BIND(id, name, type, least) kb->name = (const type *)(const void *)(image + off[SEC_##name]);
    RB_KB_IMAGE_ARRAYS(RB_SEC_BIND)
#undef RB_SEC_BIND
    kb->n_classes = (uint16_t)n[SEC_classes];
    kb->n_invars = (uint16_t)n[SEC_invars];
    kb->n_mfs = (uint16_t)n[SEC_mfs];
    kb->n_cells = (uint16_t)n[SEC_cells];
    kb->n_rules = (uint16_t)n[SEC_rules];
    kb->n_behaviours = (uint16_t)n[SEC_behaviours];
    kb->n_outvars = (uint16_t)n[SEC_outvars];
    kb->n_outsets = (uint16_t)n[SEC_outsets];
    kb->n_knots = (uint16_t)n[SEC_knots];
    kb->n_masks = (uint16_t)n[SEC_masks];
    kb->n_buckets = (uint16_t)n[SEC_buckets];
    kb->n_grid = (uint16_t)n[SEC_grid];
    kb->n_rsets = (uint16_t)n[SEC_rsets];
    kb->n_code = (uint16_t)n[SEC_code];
    kb->n_cons = (uint16_t)n[SEC_cons];
    kb->n_guarded = (uint16_t)n[SEC_guarded];
    kb->n_steps = (uint16_t)n[SEC_steps];

    /* The arrays without a count of their own in rb_kb_t follow from the
     * others; the engine reads them up to those. */
    if (n[SEC_guard_first] != (uint32_t)kb->n_cells + 1u || n[SEC_unguarded] != ((uint32_t)kb->n_rules + 31u) / 32u ||
        n[SEC_RULE_LINES] != kb->n_rules) {
        st = RB_ERR_IMG_COUNT;
    }
    kb->n_mf_points = (uint16_t)n[SEC_mf_points];
    /* The engine's state is sized by this build's maxima: a base within
     * them binds, whatever its shape (the names section is walked by the
     * counts, so they come first). */
    if (st == RB_OK) {
        st = rb_engine_check_max(kb);
    }
    if (st == RB_OK && n[SEC_ROBOT] == 1u) {
        const rb_robot_t *robot = (const rb_robot_t *)(const void *)(image + off[SEC_ROBOT]);
        if (robot->format != RB_ROBOT_FORMAT_VERSION || robot->fingerprint != h->fingerprint) {
            st = RB_ERR_IMG_ROBOT;
        }
        out->robot = robot;
    }
    if (st == RB_OK) {
        out->names_sec = (const char *)(image + off[SEC_NAMES]);
        out->names_len = n[SEC_NAMES];
        st = walk_names(NULL, kb, out->names_sec, out->names_len);
    }
    /* the robot's name is the first string */
    if (st == RB_OK && (out->robot == NULL) != (out->names_sec[0] == '\0')) {
        st = RB_ERR_IMG_NAMES; /* a robot has a name, and only a robot */
    }
    out->rule_lines = (const uint32_t *)(const void *)(image + off[SEC_RULE_LINES]);
    if (st == RB_OK) {
        st = rb_engine_check_kb(kb);
        /* a program deeper than the stack is a base too large, the rest bad tables */
        st = st == RB_OK || st == RB_ERR_IMG_MAX_STACK ? st : RB_ERR_IMG_TABLES;
    }
    if (st != RB_OK) {
        zero(out);
    }
    return st;
}

uint8_t rb_kb_image_same_robot(const rb_kb_image_t *a, const rb_kb_image_t *b)
{
    if (a == NULL || b == NULL) {
        return 0u;
    }
    if (a->robot == NULL || b->robot == NULL) {
        return (uint8_t)(a->robot == b->robot);
    }
    /* everything but the fingerprint, which names the knowledge base */
    const uint8_t *pa = (const uint8_t *)a->robot;
    const uint8_t *pb = (const uint8_t *)b->robot;
    const size_t skip_from = offsetof(rb_robot_t, fingerprint);
    const size_t skip_to = skip_from + sizeof a->robot->fingerprint;
    for (size_t i = 0; i < sizeof(rb_robot_t); i++) {
        if ((i < skip_from || i >= skip_to) && pa[i] != pb[i]) {
            return 0u;
        }
    }
    return 1u;
}

const char *rb_kb_image_strerror(rb_status_t st)
{
    /* the texts robutt-sim prints after "not a usable knowledge image: "
     * (docs/errors.md) */
    const char *msg = "refused";
    switch (st) {
    case RB_ERR_NULL:
        msg = "no image";
        break;
    case RB_ERR_IMG_ALIGN:
        msg = "the image or one of its sections is not 8-byte aligned";
        break;
    case RB_ERR_IMG_TRUNCATED:
        msg = "truncated: fewer bytes than the image header says";
        break;
    case RB_ERR_IMG_MAGIC:
        msg = "not a knowledge image (bad magic)";
        break;
    case RB_ERR_IMG_VERSION:
        msg = "another image container version";
        break;
    case RB_ERR_IMG_LENGTH:
        msg = "the length field is inconsistent";
        break;
    case RB_ERR_IMG_CRC:
        msg = "CRC-32 mismatch: the image is corrupted";
        break;
    case RB_ERR_IMG_KB_FORMAT:
        msg = "tables of another format version: pack it again with this robutt-gen";
        break;
    case RB_ERR_IMG_SECTIONS:
        msg = "a section is missing, repeated, unknown or out of order";
        break;
    case RB_ERR_IMG_RECORD:
        msg = "a section's record size is not this runtime's";
        break;
    case RB_ERR_IMG_RANGE:
        msg = "a section reaches outside the image or overlaps another";
        break;
    case RB_ERR_IMG_COUNT:
        msg = "a section's record count is out of range or inconsistent";
        break;
    case RB_ERR_IMG_NAMES:
        msg = "the knowledge base name or the names section is malformed";
        break;
    case RB_ERR_IMG_ROBOT:
        msg = "the robot section is of another format or knowledge base";
        break;
    case RB_ERR_IMG_MAX_CLASSES:
        msg = "more object classes than this runtime's maximum, RB_CFG_MAX_CLASSES";
        break;
    case RB_ERR_IMG_MAX_INVARS:
        msg = "more input variables than this runtime's maximum, RB_CFG_MAX_INVARS";
        break;
    case RB_ERR_IMG_MAX_SETS:
        msg = "more input sets than this runtime's maximum, RB_CFG_MAX_SETS";
        break;
    case RB_ERR_IMG_MAX_CELLS:
        msg = "more object-map cells than this runtime's maximum, RB_CFG_MAX_CELLS";
        break;
    case RB_ERR_IMG_MAX_RULES:
        msg = "more rules than this runtime's maximum, RB_CFG_MAX_RULES";
        break;
    case RB_ERR_IMG_MAX_BEHAVIOURS:
        msg = "more behaviours than this runtime's maximum, RB_CFG_MAX_BEHAVIOURS";
        break;
    case RB_ERR_IMG_MAX_OUTPUTS:
        msg = "more outputs than this runtime's maximum, RB_CFG_MAX_OUTPUTS";
        break;
    case RB_ERR_IMG_MAX_OUTSETS:
        msg = "more output sets than this runtime's maximum, RB_CFG_MAX_OUTSETS";
        break;
    case RB_ERR_IMG_MAX_OBJECTS:
        msg = "more objects per snapshot than this runtime's maximum, RB_CFG_MAX_OBJECTS";
        break;
    case RB_ERR_IMG_MAX_REGION_SETS:
        msg = "more input sets in one region than this runtime's maximum, RB_CFG_MAX_REGION_SETS";
        break;
    case RB_ERR_IMG_MAX_STACK:
        msg = "rules nested deeper than this runtime's maximum, RB_CFG_MAX_STACK";
        break;
    case RB_ERR_IMG_TABLES:
        msg = "the tables fail the engine's checks";
        break;
    case RB_ERR_IMG_FINGERPRINT:
        msg = "the header's fingerprint is not its hash's";
        break;
    default:
        break;
    }
    return msg;
}
