/*
 * hs_wb_page.h - the workbench page (host_sim/workbench/page.html, .css,
 * .js), embedded at build time by host_sim/tools/embed_workbench.py into
 * the generated hs_wb_assets.h. A page is
 *
 *   head  <script type="application/json" id="robutt-run">  JSON  </script>  tail
 *
 * so any writer puts the run JSON between the two.
 */
#ifndef HS_WB_PAGE_H
#define HS_WB_PAGE_H

#include <stddef.h>
#include <stdio.h>

/* Write the part before / after the run JSON. 0, or -1 on a write error. */
int hs_wb_page_head(FILE *f);
int hs_wb_page_tail(FILE *f);

#endif /* HS_WB_PAGE_H */
