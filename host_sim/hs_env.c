/*
 * hs_env.c - libexpat reader of Table I environment files and <recording>s.
 * See hs_env.h. One error per snapshot: after the first problem the rest of
 * that snapshot is skipped silently, then it is delivered with its status.
 */
#include "hs_env.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <float.h>
#include <expat.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hs_diag.h"
#include "hs_files.h"
#include "hs_xmlraw.h"
#include "rb_config.h"
#include "rb_fixed.h"

#define FIELD_TEXT_MAX 64

enum { F_NAME = 0, F_DISTANCE, F_HEADING, F_RADIUS, F_COUNT };
static const char *const k_fields[F_COUNT] = { "name", "distance", "heading", "radius" };

/* Where in the document the parser is. */
typedef enum {
    L_TOP = 0,     /* before the root */
    L_RECORDING,   /* inside <recording> */
    L_OBJECT,      /* inside <object> */
    L_CLASS,       /* inside <target> etc. */
    L_FIELD,       /* inside <distance> etc. */
    L_DONE         /* after the root */
} level_t;

typedef struct {
    const char *file;
    const hs_classes_t *classes;
    hs_env_cb_t cb;
    void *ctx;
    XML_Parser xp;
    level_t level;
    int is_recording;
    uint32_t n_snapshots;
    int stopped;           /* callback asked to stop */
    int any_error;
    int snap_bad;          /* current snapshot already reported */
    int in_snapshot;
    uint32_t skip_depth;   /* >0: inside an element being skipped */
    /* current object */
    uint32_t class_line;
    char class_name[HS_NAME_MAX];
    uint8_t have[F_COUNT];
    double value[F_COUNT];
    /* current field */
    int field;
    uint32_t field_line;
    char text[FIELD_TEXT_MAX + 1];
    size_t text_len;
    int text_overflow;
    int text_ref;          /* the value was written with a character or entity reference */
    hs_env_t env;
} reader_t;

static uint32_t cur_line(const reader_t *r)
{
    return (uint32_t)XML_GetCurrentLineNumber(r->xp);
}

/* Report the first problem of the current snapshot (or of the file when no
 * snapshot is open). */
static void fail(reader_t *r, uint32_t line, const char *fmt, const char *a, const char *b)
{
    r->any_error = 1;
    if (r->snap_bad)
        return;
    r->snap_bad = 1;
    hs_diag_error(r->file, line, fmt, a, b);
}

static void begin_snapshot(reader_t *r, uint32_t line)
{
    memset(&r->env, 0, sizeof r->env);
    r->env.file = r->file;
    r->env.line = line;
    r->env.index = r->n_snapshots;
    r->in_snapshot = 1;
    r->snap_bad = 0;
}

static void deliver(reader_t *r)
{
    rb_status_t st = r->snap_bad ? RB_ERR_ARG : RB_OK;
    if (r->snap_bad) {
        uint32_t line = r->env.line, index = r->env.index;
        int has_t = r->env.has_t;
        double t = r->env.t;
        memset(&r->env, 0, sizeof r->env);
        r->env.file = r->file;
        r->env.line = line;
        r->env.index = index;
        r->env.has_t = (uint8_t)has_t;
        r->env.t = t;
    }
    r->n_snapshots++;
    r->in_snapshot = 0;
    if (r->cb != NULL && r->cb(r->ctx, &r->env, st) != 0) {
        r->stopped = 1;
        XML_StopParser(r->xp, XML_FALSE);
    }
    r->snap_bad = 0;
}

int hs_parse_decimal(const char *text, double *out, const char **why)
{
    const char *p = text;
    size_t digits = 0;
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')
        p++;
    const char *start = p;
    if (*p == '\0') {
        *why = "expected a number, found nothing";
        return -1;
    }
    if (*p == '+' || *p == '-')
        p++;
    while (isdigit((unsigned char)*p)) {
        p++;
        digits++;
    }
    if (*p == '.') {
        p++;
        while (isdigit((unsigned char)*p)) {
            p++;
            digits++;
        }
    }
    if (digits > 0u && (*p == 'e' || *p == 'E')) {
        size_t exp_digits = 0;
        p++;
        if (*p == '+' || *p == '-')
            p++;
        while (isdigit((unsigned char)*p)) {
            p++;
            exp_digits++;
        }
        if (exp_digits == 0u)
            digits = 0;
    }
    const char *end = p;
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')
        p++;
    if (digits == 0u || *p != '\0') {
        const char *s = start;
        if (*s == '+' || *s == '-')
            s++;
        if (strncasecmp(s, "inf", 3) == 0 || strncasecmp(s, "nan", 3) == 0)
            *why = "is not a finite number";
        else
            *why = "is not a number";
        return -1;
    }
    (void)end;
    errno = 0;
    double v = strtod(start, NULL);
    if (errno == ERANGE && isfinite(v) && fabs(v) <= DBL_MIN)
        errno = 0; /* underflow (1e-400): a tiny finite number, rounded to 0 or a subnormal */
    if (!isfinite(v) || errno == ERANGE) {
        *why = "is not a finite number";
        return -1;
    }
    *out = v;
    return 0;
}

static int class_index(const reader_t *r, const char *name)
{
    for (uint16_t i = 0; i < r->classes->n && i < HS_MAX_CLASSES; i++)
        if (strcmp(r->classes->names[i], name) == 0)
            return (int)i;
    return -1;
}

static void class_list(const reader_t *r, char *buf, size_t size)
{
    size_t used = 0;
    buf[0] = '\0';
    for (uint16_t i = 0; i < r->classes->n && i < HS_MAX_CLASSES; i++) {
        int n = snprintf(buf + used, size - used, "%s<%s>", i ? ", " : "", r->classes->names[i]);
        if (n < 0 || (size_t)n >= size - used)
            break;
        used += (size_t)n;
    }
}

static void skip_element(reader_t *r)
{
    r->skip_depth = 1;
}

static int has_text(const char *s, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (s[i] != ' ' && s[i] != '\t' && s[i] != '\n' && s[i] != '\r')
            return 1;
    return 0;
}

static int no_attributes(reader_t *r, const char *el, const char **attr)
{
    if (attr[0] != NULL) {
        fail(r, cur_line(r), "<%s> takes no attribute '%s'", el, attr[0]);
        return 0;
    }
    return 1;
}

static void start_object(reader_t *r, const char **attr)
{
    begin_snapshot(r, cur_line(r));
    if (attr[0] != NULL && hs_xml_raw_has_ref(r->xp))
        fail(r, cur_line(r), "<%s>: attribute values are written out, not with character or entity references%s",
             "object", "");
    for (size_t i = 0; attr[i] != NULL; i += 2) {
        if (strcmp(attr[i], "t") == 0) {
            double t;
            const char *why;
            if (hs_parse_decimal(attr[i + 1], &t, &why) != 0) {
                fail(r, cur_line(r), "<object> attribute t='%s' %s", attr[i + 1], why);
            } else if (t < 0.0 || t > 1.0e6) {
                fail(r, cur_line(r), "<object> attribute t='%s' %s", attr[i + 1],
                     "is out of range [0, 1000000] s");
            } else {
                r->env.t = t;
                r->env.has_t = 1;
            }
        } else {
            fail(r, cur_line(r), "<%s> takes no attribute '%s' (only 't')", "object", attr[i]);
        }
    }
    r->level = L_OBJECT;
}

static void XMLCALL on_start(void *ud, const XML_Char *el, const XML_Char **attr)
{
    reader_t *r = ud;
    if (r->skip_depth > 0u) {
        r->skip_depth++;
        return;
    }
    switch (r->level) {
    case L_TOP:
        if (strcmp(el, "object") == 0) {
            start_object(r, attr);
        } else if (strcmp(el, "recording") == 0) {
            r->is_recording = 1;
            r->level = L_RECORDING;
            if (attr[0] != NULL) {
                begin_snapshot(r, cur_line(r));
                fail(r, cur_line(r), "<%s> takes no attribute '%s'", el, attr[0]);
                deliver(r);
            }
        } else {
            begin_snapshot(r, cur_line(r));
            fail(r, cur_line(r), "unknown root element <%s> (expected <object> or <recording>)%s", el, "");
            deliver(r);
            skip_element(r);
            r->level = L_DONE;
        }
        return;
    case L_RECORDING:
        if (strcmp(el, "object") == 0) {
            start_object(r, attr);
        } else {
            begin_snapshot(r, cur_line(r));
            fail(r, cur_line(r), "unknown element <%s> in <recording> (expected <object>)%s", el, "");
            deliver(r);
            skip_element(r);
        }
        return;
    case L_OBJECT: {
        int cls = class_index(r, el);
        if (cls < 0) {
            char known[256];
            class_list(r, known, sizeof known);
            fail(r, cur_line(r), "unknown element <%s> in <object> (object classes: %s)", el, known);
            skip_element(r);
            return;
        }
        (void)no_attributes(r, el, attr);
        if (r->env.count >= r->classes->max_objects || r->env.count >= HS_MAX_OBJECTS) {
            char lim[16];
            (void)snprintf(lim, sizeof lim, "%u", (unsigned)r->classes->max_objects);
            fail(r, cur_line(r), "too many objects: the knowledge base takes at most %s per snapshot%s",
                 lim, "");
        }
        r->level = L_CLASS;
        r->class_line = cur_line(r);
        (void)snprintf(r->class_name, sizeof r->class_name, "%s", el);
        memset(r->have, 0, sizeof r->have);
        r->env.obj[r->env.count < HS_MAX_OBJECTS ? r->env.count : 0].cls = (uint8_t)cls;
        return;
    }
    case L_CLASS: {
        int f = -1;
        for (int i = 0; i < F_COUNT; i++)
            if (strcmp(el, k_fields[i]) == 0)
                f = i;
        if (f < 0) {
            fail(r, cur_line(r), "unknown element <%s> in <%s> (expected <name>, <distance>, <heading>, <radius>)",
                 el, r->class_name);
            skip_element(r);
            return;
        }
        (void)no_attributes(r, el, attr);
        if (r->have[f])
            fail(r, cur_line(r), "duplicate <%s> in <%s>", el, r->class_name);
        r->field = f;
        r->field_line = cur_line(r);
        r->text_len = 0;
        r->text_overflow = 0;
        r->text_ref = 0;
        r->level = L_FIELD;
        return;
    }
    case L_FIELD:
        fail(r, cur_line(r), "<%s> holds a value, not an element <%s>", k_fields[r->field], el);
        skip_element(r);
        return;
    case L_DONE:
    default:
        skip_element(r);
        return;
    }
}

static void end_field(reader_t *r)
{
    const char *el = k_fields[r->field];
    r->text[r->text_len] = '\0';
    r->level = L_CLASS;
    if (r->text_overflow) {
        fail(r, r->field_line, "<%s> value is longer than %s characters", el, "64");
        return;
    }
    if (r->text_ref && r->field != F_NAME) {
        fail(r, r->field_line, "<%s>: a number is written in digits, not with character or entity references%s",
             el, "");
        return;
    }
    if (r->field == F_NAME) {
        const char *s = r->text;
        while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r')
            s++;
        size_t n = strlen(s);
        while (n > 0u && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\n' || s[n - 1] == '\r'))
            n--;
        if (n == 0u) {
            fail(r, r->field_line, "<%s> is empty%s", el, "");
            return;
        }
        if (n >= HS_NAME_MAX) {
            fail(r, r->field_line, "<%s> is longer than %s characters", el, "31");
            return;
        }
        if (r->env.count < HS_MAX_OBJECTS) {
            memcpy(r->env.obj[r->env.count].name, s, n);
            r->env.obj[r->env.count].name[n] = '\0';
        }
        r->have[F_NAME] = 1;
        return;
    }
    double v;
    const char *why;
    if (hs_parse_decimal(r->text, &v, &why) != 0) {
        char quoted[FIELD_TEXT_MAX + 8];
        const char *s = r->text;
        while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r')
            s++;
        if (*s == '\0') {
            fail(r, r->field_line, "<%s>: %s", el, why);
        } else {
            (void)snprintf(quoted, sizeof quoted, "'%s'", s);
            size_t q = strlen(quoted);
            while (q > 2u && (quoted[q - 2] == ' ' || quoted[q - 2] == '\n' || quoted[q - 2] == '\t' ||
                              quoted[q - 2] == '\r')) {
                quoted[q - 2] = '\'';
                quoted[q - 1] = '\0';
                q--;
            }
            char msg[128];
            (void)snprintf(msg, sizeof msg, "%s %s", quoted, why);
            fail(r, r->field_line, "<%s>: %s", el, msg);
        }
        return;
    }
    double lo = 0.0, hi = (double)RB_CFG_MAX_DISTANCE_MM;
    const char *unit = "mm";
    if (r->field == F_HEADING) {
        lo = -(double)RB_CFG_MAX_HEADING_DEG;
        hi = (double)RB_CFG_MAX_HEADING_DEG;
        unit = "deg";
    }
    if (!(v >= lo && v <= hi)) {
        char msg[160];
        const char *s = r->text;
        while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r')
            s++;
        size_t n = strcspn(s, " \t\r\n");
        (void)snprintf(msg, sizeof msg, "%.*s is out of range [%g, %g] %s", (int)n, s, lo, hi, unit);
        fail(r, r->field_line, "<%s>: %s", el, msg);
        return;
    }
    r->have[r->field] = 1;
    r->value[r->field] = v;
}

static int32_t to_q4(double v)
{
    return (int32_t)lround(v * (double)RB_FIXED_ONE);
}

static void end_class(reader_t *r)
{
    r->level = L_OBJECT;
    for (int f = F_DISTANCE; f < F_RADIUS; f++) { /* radius is optional: 0 */
        if (!r->have[f]) {
            fail(r, r->class_line, "<%s> has no <%s>", r->class_name, k_fields[f]);
            return;
        }
    }
    if (r->snap_bad || r->env.count >= HS_MAX_OBJECTS)
        return;
    hs_obj_t *o = &r->env.obj[r->env.count];
    o->distance = to_q4(r->value[F_DISTANCE]);
    o->heading = to_q4(r->value[F_HEADING]);
    o->radius = r->have[F_RADIUS] ? to_q4(r->value[F_RADIUS]) : 0;
    r->env.count++;
}

static void XMLCALL on_end(void *ud, const XML_Char *el)
{
    reader_t *r = ud;
    (void)el;
    if (r->skip_depth > 0u) {
        r->skip_depth--;
        return;
    }
    switch (r->level) {
    case L_FIELD:
        end_field(r);
        return;
    case L_CLASS:
        end_class(r);
        return;
    case L_OBJECT:
        deliver(r);
        r->level = r->is_recording ? L_RECORDING : L_DONE;
        return;
    case L_RECORDING:
        r->level = L_DONE;
        if (r->n_snapshots == 0u && !r->stopped) {
            begin_snapshot(r, cur_line(r));
            fail(r, cur_line(r), "<%s> holds no <object> snapshot%s", "recording", "");
            deliver(r);
        }
        return;
    default:
        return;
    }
}

static void XMLCALL on_text(void *ud, const XML_Char *s, int len)
{
    reader_t *r = ud;
    if (r->skip_depth > 0u || len <= 0)
        return;
    if (r->level == L_FIELD) {
        size_t n = (size_t)len;
        if (hs_xml_raw_has_ref(r->xp))
            r->text_ref = 1;
        if (r->text_len + n > FIELD_TEXT_MAX) {
            r->text_overflow = 1;
            n = FIELD_TEXT_MAX - r->text_len;
        }
        memcpy(r->text + r->text_len, s, n);
        r->text_len += n;
        return;
    }
    if (has_text(s, (size_t)len)) {
        static const char *const where[] = { "", "recording", "object", "", "", "" };
        const char *w = r->level == L_CLASS ? r->class_name : where[r->level];
        if (r->level == L_TOP || r->level == L_DONE)
            return; /* expat itself rejects text outside the root */
        if (!r->in_snapshot) {
            begin_snapshot(r, cur_line(r));
            fail(r, cur_line(r), "unexpected text in <%s>%s", w, "");
            deliver(r);
            return;
        }
        fail(r, cur_line(r), "unexpected text in <%s>%s", w, "");
    }
}

static void XMLCALL on_doctype(void *ud, const XML_Char *name, const XML_Char *sysid,
                               const XML_Char *pubid, int has_internal)
{
    reader_t *r = ud;
    (void)name;
    (void)sysid;
    (void)pubid;
    (void)has_internal;
    begin_snapshot(r, cur_line(r));
    fail(r, cur_line(r), "DOCTYPE is not allowed: environment files never use DTDs or entities%s%s", "", "");
    deliver(r);
    r->level = L_DONE;
    XML_StopParser(r->xp, XML_FALSE);
}

static XML_Parser make_parser(reader_t *r)
{
    XML_Parser xp = XML_ParserCreate(NULL);
    if (xp == NULL)
        return NULL;
    XML_SetUserData(xp, r);
    XML_SetElementHandler(xp, on_start, on_end);
    XML_SetCharacterDataHandler(xp, on_text);
    XML_SetStartDoctypeDeclHandler(xp, on_doctype);
    XML_SetParamEntityParsing(xp, XML_PARAM_ENTITY_PARSING_NEVER);
    r->xp = xp;
    return xp;
}

static void init_reader(reader_t *r, const char *display, const hs_classes_t *classes,
                        hs_env_cb_t cb, void *ctx)
{
    memset(r, 0, sizeof *r);
    r->file = display;
    r->classes = classes;
    r->cb = cb;
    r->ctx = ctx;
}

/* After a syntax error or a premature end: close the open snapshot. */
static void finish_bad(reader_t *r)
{
    if (r->stopped)
        return;
    enum XML_Error code = XML_GetErrorCode(r->xp);
    if (code == XML_ERROR_ABORTED)
        return;
    if (!r->in_snapshot)
        begin_snapshot(r, (uint32_t)XML_GetCurrentLineNumber(r->xp));
    r->snap_bad = 0; /* the syntax error is the one message of this step */
    fail(r, (uint32_t)XML_GetCurrentLineNumber(r->xp), "malformed XML: %s%s", XML_ErrorString(code), "");
    deliver(r);
}

static rb_status_t result(const reader_t *r)
{
    if (r->stopped)
        return RB_ERR_STATE;
    return r->any_error ? RB_ERR_ARG : RB_OK;
}

/* The reader state is large (a whole snapshot): keep it off the stack. */
static reader_t g_reader;

rb_status_t hs_env_read_buffer(const char *display, const char *buf, size_t len,
                               const hs_classes_t *classes, hs_env_cb_t cb, void *ctx)
{
    reader_t *r = &g_reader;
    if (display == NULL || classes == NULL || (buf == NULL && len > 0u))
        return RB_ERR_NULL;
    init_reader(r, display, classes, cb, ctx);
    if (make_parser(r) == NULL)
        return RB_ERR_IO;
    if (len > (size_t)INT32_MAX) {
        hs_diag_error(display, 0, "file is too large");
        XML_ParserFree(r->xp);
        return RB_ERR_ARG;
    }
    if (XML_Parse(r->xp, buf, (int)len, XML_TRUE) == XML_STATUS_ERROR)
        finish_bad(r);
    XML_ParserFree(r->xp);
    return result(r);
}

rb_status_t hs_env_read_file(const char *path, const hs_classes_t *classes,
                             hs_env_cb_t cb, void *ctx)
{
    reader_t *r = &g_reader;
    if (path == NULL || classes == NULL)
        return RB_ERR_NULL;
    FILE *f = hs_open_input(path); /* a device or FIFO (/dev/zero) would never end */
    if (f == NULL)
        return RB_ERR_IO;
    init_reader(r, path, classes, cb, ctx);
    if (make_parser(r) == NULL) {
        fclose(f);
        return RB_ERR_IO;
    }
    char chunk[8192];
    int done = 0;
    while (!done) { /* bounded by the file size */
        size_t n = fread(chunk, 1, sizeof chunk, f);
        if (ferror(f)) {
            hs_diag_error(path, 0, "read error");
            r->any_error = 1;
            break;
        }
        done = feof(f) != 0;
        if (XML_Parse(r->xp, chunk, (int)n, done ? XML_TRUE : XML_FALSE) == XML_STATUS_ERROR) {
            finish_bad(r);
            break;
        }
    }
    XML_ParserFree(r->xp);
    fclose(f);
    return result(r);
}

static int cmp_names(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

#define HS_DIR_MAX_FILES 100000

rb_status_t hs_env_read_path(const char *path, const hs_classes_t *classes,
                             hs_env_cb_t cb, void *ctx)
{
    DIR *d = opendir(path);
    if (d == NULL) {
        if (errno == ENOTDIR || errno == ENOENT)
            return hs_env_read_file(path, classes, cb, ctx);
        hs_diag_error(path, 0, "cannot open: %s", strerror(errno));
        return RB_ERR_IO;
    }
    char **names = NULL;
    size_t n = 0, cap = 0;
    rb_status_t st = RB_OK;
    for (struct dirent *e = readdir(d); e != NULL && n < HS_DIR_MAX_FILES; e = readdir(d)) {
        size_t len = strlen(e->d_name);
        if (len < 5u || strcmp(e->d_name + len - 4, ".xml") != 0 || e->d_name[0] == '.')
            continue;
        if (n == cap) {
            size_t ncap = cap ? cap * 2u : 64u;
            char **nn = realloc(names, ncap * sizeof *nn);
            if (nn == NULL) {
                st = RB_ERR_IO;
                break;
            }
            names = nn;
            cap = ncap;
        }
        size_t plen = strlen(path) + 1u + len + 1u;
        names[n] = malloc(plen);
        if (names[n] == NULL) {
            st = RB_ERR_IO;
            break;
        }
        (void)snprintf(names[n], plen, "%s/%s", path, e->d_name);
        n++;
    }
    closedir(d);
    if (st == RB_OK && n == 0u) {
        hs_diag_error(path, 0, "folder holds no .xml environment file");
        st = RB_ERR_ARG;
    }
    if (st == RB_OK) {
        qsort(names, n, sizeof *names, cmp_names);
        for (size_t i = 0; i < n; i++) {
            rb_status_t s = hs_env_read_file(names[i], classes, cb, ctx);
            if (s == RB_ERR_STATE) {
                st = s;
                break;
            }
            if (s != RB_OK)
                st = RB_ERR_ARG;
        }
    }
    for (size_t i = 0; i < n; i++)
        free(names[i]);
    free(names);
    return st;
}
