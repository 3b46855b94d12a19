/* hs_stepout.c - see hs_stepout.h. */
#include "hs_stepout.h"

#include <stdio.h>
#include <string.h>

#include "hs_files.h"
#include "hs_kb.h"
#include "robutt_kb.h"

void hs_stepout_init(hs_stepout_t *so, const char *out, uint8_t format)
{
    memset(so, 0, sizeof *so);
    so->out = out;
    so->format = format;
    so->to_stdout = (uint8_t)(out != NULL && strcmp(out, "-") == 0);
}

static void root_open(hs_stepout_t *so)
{
    if (so->started)
        return;
    so->started = 1u;
    /* the KB's name is an identifier ([A-Za-z_][A-Za-z0-9_]*), the fingerprint hex */
    printf("<?xml version=\"1.0\"?>\n<outputs kb=\"%s\" fingerprint=\"%s\">\n", hs_kb_image()->name, hs_kb_fingerprint());
}

static rb_status_t write_to(FILE *f, uint8_t format, const hs_step_out_t *s)
{
    return format == HS_FORMAT_JSONL ? hs_output_write_json(f, s) : hs_output_write(f, s);
}

rb_status_t hs_stepout_write(hs_stepout_t *so, const hs_step_out_t *s)
{
    if (so->out == NULL)
        return RB_OK;
    if (so->to_stdout) {
        if (so->format == HS_FORMAT_XML)
            root_open(so);
        (void)write_to(stdout, so->format, s);
        return ferror(stdout) ? hs_flush_stream(stdout, "stdout") : RB_OK;
    }
    char path[4096];
    (void)snprintf(path, sizeof path, "%s/step-%06u.%s", so->out, (unsigned)s->step,
                   so->format == HS_FORMAT_JSONL ? "json" : "xml");
    hs_out_t f;
    if (hs_out_open(&f, path) != RB_OK)
        return RB_ERR_IO;
    if (so->format == HS_FORMAT_XML)
        fputs("<?xml version=\"1.0\"?>\n", f.f);
    (void)write_to(f.f, so->format, s); /* a failed write sets the stream's error: the commit reports it */
    return hs_out_commit(&f);
}

rb_status_t hs_stepout_close(hs_stepout_t *so)
{
    if (!so->to_stdout || so->format != HS_FORMAT_XML)
        return RB_OK;
    root_open(so);
    fputs("</outputs>\n", stdout);
    so->started = 0u;
    return ferror(stdout) ? hs_flush_stream(stdout, "stdout") : RB_OK;
}
