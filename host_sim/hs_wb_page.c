/* hs_wb_page.c - see hs_wb_page.h. */
#include "hs_wb_page.h"

#include "hs_wb_assets.h" /* generated: hs_wb_head[], hs_wb_tail[] */

int hs_wb_page_head(FILE *f)
{
    return fwrite(hs_wb_head, 1, sizeof hs_wb_head, f) == sizeof hs_wb_head ? 0 : -1;
}

int hs_wb_page_tail(FILE *f)
{
    return fwrite(hs_wb_tail, 1, sizeof hs_wb_tail, f) == sizeof hs_wb_tail ? 0 : -1;
}
