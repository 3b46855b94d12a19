/*
 * hs_env_write.h - write a snapshot as a Table I environment file (the
 * inverse of hs_env.h). Values are Q4, so four decimals print them exactly.
 */
#ifndef HS_ENV_WRITE_H
#define HS_ENV_WRITE_H

#include <stddef.h>
#include <stdio.h>
#include "hs_env.h"

/* Format a Q4 value exactly ("350.5", "-3.0625", "0"). buf >= 16 bytes. */
void hs_q4_format(int32_t q4, char *buf, size_t size);

/* Write one <object> document. with_t: add the t attribute. */
rb_status_t hs_env_write(FILE *f, const hs_env_t *env, const hs_classes_t *classes, int with_t);

/* Same into a memory buffer; *len gets the length. RB_ERR_ARG if too small. */
rb_status_t hs_env_write_buffer(char *buf, size_t size, size_t *len, const hs_env_t *env,
                                const hs_classes_t *classes, int with_t);

#endif /* HS_ENV_WRITE_H */
