/* hs_diag.c - see hs_diag.h. */
#include "hs_diag.h"

#include <stdarg.h>
#include <stdio.h>

static uint32_t g_count;
static char *g_buf;
static size_t g_size;

void hs_diag_error(const char *file, uint32_t line, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    (void)vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    g_count++;
    if (g_buf != NULL) {
        if (line > 0u)
            (void)snprintf(g_buf, g_size, "%s:%u: error: %s", file, (unsigned)line, msg);
        else
            (void)snprintf(g_buf, g_size, "%s: error: %s", file, msg);
        return;
    }
    if (line > 0u)
        fprintf(stderr, "%s:%u: error: %s\n", file, (unsigned)line, msg);
    else
        fprintf(stderr, "%s: error: %s\n", file, msg);
}

uint32_t hs_diag_count(void) { return g_count; }

void hs_diag_reset(void) { g_count = 0u; }

void hs_diag_capture(char *buf, size_t size)
{
    g_buf = buf;
    g_size = size;
    if (buf != NULL && size > 0u)
        buf[0] = '\0';
}
