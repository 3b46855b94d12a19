/* hs_env_write.c - see hs_env_write.h. */
#include "hs_env_write.h"

#include <stdarg.h>
#include <string.h>

#include "rb_fixed.h"

void hs_q4_format(int32_t q4, char *buf, size_t size)
{
    int64_t v = q4;
    const char *sign = "";
    if (v < 0) {
        sign = "-";
        v = -v;
    }
    int64_t whole = v >> RB_FRAC_BITS;
    int64_t frac = (v & (RB_FIXED_ONE - 1)) * 625; /* 1/16 = 0.0625 */
    if (frac == 0) {
        (void)snprintf(buf, size, "%s%lld", sign, (long long)whole);
        return;
    }
    char digits[8];
    (void)snprintf(digits, sizeof digits, "%04lld", (long long)frac);
    size_t n = strlen(digits);
    while (n > 1u && digits[n - 1] == '0')
        digits[--n] = '\0';
    (void)snprintf(buf, size, "%s%lld.%s", sign, (long long)whole, digits);
}

typedef struct {
    FILE *f;
    char *buf;
    size_t size, len;
    int overflow;
} sink_t;

static void put(sink_t *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void put(sink_t *s, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (s->f != NULL) {
        if (vfprintf(s->f, fmt, ap) < 0)
            s->overflow = 1;
    } else {
        int n = vsnprintf(s->buf + s->len, s->size - s->len, fmt, ap);
        if (n < 0 || (size_t)n >= s->size - s->len)
            s->overflow = 1;
        else
            s->len += (size_t)n;
    }
    va_end(ap);
}

static void write_xml_text(sink_t *s, const char *text)
{
    for (const char *p = text; *p != '\0'; p++) {
        switch (*p) {
        case '<': put(s, "&lt;"); break;
        case '>': put(s, "&gt;"); break;
        case '&': put(s, "&amp;"); break;
        default: put(s, "%c", *p); break;
        }
    }
}

static rb_status_t write_env(sink_t *s, const hs_env_t *env, const hs_classes_t *classes, int with_t)
{
    char d[24], h[24], r[24];
    put(s, "<?xml version=\"1.0\"?>\n");
    if (with_t)
        put(s, "<object t=\"%.6f\">\n", env->t);
    else
        put(s, "<object>\n");
    for (uint16_t i = 0; i < env->count && i < HS_MAX_OBJECTS; i++) {
        const hs_obj_t *o = &env->obj[i];
        if (o->cls >= classes->n)
            return RB_ERR_BAD_CLASS;
        const char *cls = classes->names[o->cls];
        hs_q4_format(o->distance, d, sizeof d);
        hs_q4_format(o->heading, h, sizeof h);
        hs_q4_format(o->radius, r, sizeof r);
        put(s, "  <%s>\n", cls);
        if (o->name[0] != '\0') {
            put(s, "    <name>");
            write_xml_text(s, o->name);
            put(s, "</name>\n");
        }
        put(s, "    <distance>%s</distance>\n    <heading>%s</heading>\n    <radius>%s</radius>\n  </%s>\n",
            d, h, r, cls);
    }
    put(s, "</object>\n");
    return s->overflow ? (s->f ? RB_ERR_IO : RB_ERR_ARG) : RB_OK;
}

rb_status_t hs_env_write(FILE *f, const hs_env_t *env, const hs_classes_t *classes, int with_t)
{
    if (f == NULL || env == NULL || classes == NULL)
        return RB_ERR_NULL;
    sink_t s = { f, NULL, 0, 0, 0 };
    return write_env(&s, env, classes, with_t);
}

rb_status_t hs_env_write_buffer(char *buf, size_t size, size_t *len, const hs_env_t *env,
                                const hs_classes_t *classes, int with_t)
{
    if (buf == NULL || len == NULL || env == NULL || classes == NULL || size == 0u)
        return RB_ERR_NULL;
    sink_t s = { NULL, buf, size, 0, 0 };
    rb_status_t st = write_env(&s, env, classes, with_t);
    *len = s.len;
    return st;
}
