/* hs_paths.c - see hs_paths.h. */
#define _POSIX_C_SOURCE 200809L
#include "hs_paths.h"

#include <string.h>
#include <sys/stat.h>

#include "hs_diag.h"
#include "hs_files.h"

/* --emit-env writes a file only when its argument looks like one (hs_app.c) */
static const char *emit_file(const char *t)
{
    size_t n = t ? strlen(t) : 0u;
    if (t != NULL && (strchr(t, '/') != NULL || (n > 4u && strcmp(t + n - 4, ".log") == 0)))
        return t;
    return NULL;
}

static int folder_ok(const char *opt, const char *path)
{
    struct stat st;
    if (path == NULL || strcmp(path, "-") == 0 || stat(path, &st) != 0 || S_ISDIR(st.st_mode))
        return 0;
    hs_diag_error(path, 0, "%s needs a folder, and this is a file", opt);
    return -1;
}

int hs_paths_check(const hs_opts_t *o, const char *const *inputs, int n_inputs)
{
    const char *out_names[] = { "--trace", "--result", "--can-log", "--emit-env" };
    const char *outs[] = { o->trace, o->result, o->can_log, emit_file(o->emit_env) };
    enum { N_OUT = sizeof outs / sizeof outs[0] };
    int bad = 0;
    for (int i = 0; i < N_OUT; i++) {
        if (outs[i] == NULL)
            continue;
        for (int k = 0; k < n_inputs; k++)
            if (hs_same_file(outs[i], inputs[k])) {
                hs_diag_error(outs[i], 0, "%s would overwrite the input %s; choose another file", out_names[i],
                              inputs[k]);
                bad = 1;
            }
        if (o->can_in != NULL && hs_same_file(outs[i], o->can_in)) {
            hs_diag_error(outs[i], 0, "%s would overwrite the input %s; choose another file", out_names[i],
                          o->can_in);
            bad = 1;
        }
        if (o->kb != NULL && hs_same_file(outs[i], o->kb)) {
            hs_diag_error(outs[i], 0, "%s would overwrite the input %s; choose another file", out_names[i], o->kb);
            bad = 1;
        }
        for (int j = 0; j < i; j++)
            if (outs[j] != NULL && hs_same_file(outs[i], outs[j])) {
                hs_diag_error(outs[i], 0, "%s and %s name the same file; choose two", out_names[j], out_names[i]);
                bad = 1;
            }
    }
    /* --flash is written too (the knowledge slots): never over an input or an output */
    if (o->flash != NULL) {
        const char *ins[] = { o->can_in, o->kb };
        for (int k = 0; k < n_inputs + 2; k++) {
            const char *in = k < n_inputs ? inputs[k] : ins[k - n_inputs];
            if (in != NULL && hs_same_file(o->flash, in)) {
                hs_diag_error(o->flash, 0, "%s would overwrite the input %s; choose another file", "--flash", in);
                bad = 1;
            }
        }
        for (int i = 0; i < N_OUT; i++)
            if (outs[i] != NULL && hs_same_file(o->flash, outs[i])) {
                hs_diag_error(o->flash, 0, "%s and %s name the same file; choose two", out_names[i], "--flash");
                bad = 1;
            }
    }
    if (folder_ok("--out", o->out) != 0 || folder_ok("--env-out", o->env_out) != 0)
        bad = 1;
    return bad ? -1 : 0;
}
