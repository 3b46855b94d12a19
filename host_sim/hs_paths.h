/*
 * hs_paths.h - the paths of one robutt-sim command line, checked before
 * anything is opened: an output that names an input (the scenario, a replay
 * input, the --can-in log) or another output would destroy it, so the run is
 * refused; an output folder that exists as a file is refused too.
 */
#ifndef HS_PATHS_H
#define HS_PATHS_H

#include "hs_app.h"

/* 0, or -1 with one `path: error: ...` per clash printed. */
int hs_paths_check(const hs_opts_t *o, const char *const *inputs, int n_inputs);

#endif /* HS_PATHS_H */
