/* hs_wb_rec.c - see hs_wb_rec.h. */
#define _POSIX_C_SOURCE 200809L
#include "hs_wb_rec.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "hs_diag.h"
#include "hs_wb_page.h"

rb_status_t hs_wb_rec_open(hs_wb_rec_t *r, const char *path, const char *mode, const hs_scenario_t *sc,
                           const char *scenario_path, const hs_world_t *w)
{
    memset(r, 0, sizeof *r);
    if (path == NULL)
        return RB_OK;
    r->path = path;
    r->sc = sc;
    if (w != NULL) {
        r->pose = w->pose;
        r->t = w->t;
    }
    if ((size_t)snprintf(r->tmp, sizeof r->tmp, "%s.tmp", path) >= sizeof r->tmp) {
        hs_diag_error(path, 0, "cannot write: %s", strerror(ENAMETOOLONG));
        return RB_ERR_IO;
    }
    r->f = fopen(r->tmp, "w");
    if (r->f == NULL) {
        hs_diag_error(path, 0, "cannot write: %s", strerror(errno));
        return RB_ERR_IO;
    }
    (void)hs_wb_page_head(r->f); /* write errors: seen by ferror at close */
    hs_wb_json_head(r->f, mode, sc, scenario_path);
    return RB_OK;
}

void hs_wb_rec_step(hs_wb_rec_t *r, const hs_step_out_t *so, const rb_engine_t *eng, const rb_snapshot_t *snap,
                    const rb_co_master_t *master, const hs_world_t *w)
{
    if (r->f == NULL)
        return;
    hs_wb_step_t s = { so, eng, snap, master, r->sc != NULL ? &r->pose : NULL, r->sc, r->t };
    if (r->n > 0u)
        fputc(',', r->f);
    fputc('\n', r->f);
    hs_wb_json_step(r->f, &s);
    r->n++;
    if (w != NULL) {
        r->pose = w->pose;
        r->t = w->t;
    }
}

rb_status_t hs_wb_rec_close(hs_wb_rec_t *r, const char *outcome, const char *hit)
{
    if (r->f == NULL)
        return RB_OK;
    hs_wb_json_tail(r->f, outcome, hit, r->sc != NULL ? &r->pose : NULL, r->n);
    errno = 0;
    int bad = hs_wb_page_tail(r->f) != 0;
    bad |= ferror(r->f) != 0;
    bad |= fclose(r->f) != 0;
    r->f = NULL;
    if (!bad && rename(r->tmp, r->path) == 0)
        return RB_OK;
    hs_diag_error(r->path, 0, "cannot write: %s", strerror(errno != 0 ? errno : EIO));
    (void)remove(r->tmp);
    return RB_ERR_IO;
}
