/*
 * hs_diag.h - diagnostics of the host tools: `file:line: error: text`.
 *
 * Every reader reports through hs_diag_error() so that tests can capture the
 * exact message (hs_diag_capture) instead of scraping stderr.
 */
#ifndef HS_DIAG_H
#define HS_DIAG_H

#include <stddef.h>
#include <stdint.h>

#if defined(__GNUC__)
#define HS_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define HS_PRINTF(a, b)
#endif

/* Print `file:line: error: ...` (line 0 is left out) and count it. */
void hs_diag_error(const char *file, uint32_t line, const char *fmt, ...) HS_PRINTF(3, 4);

/* Errors reported since the last hs_diag_reset(). */
uint32_t hs_diag_count(void);
void hs_diag_reset(void);

/* Tests: keep the text of the last message in buf instead of printing
 * (buf NULL restores stderr). */
void hs_diag_capture(char *buf, size_t size);

#endif /* HS_DIAG_H */
