/*
 * fuzz_common.h - helpers shared by the libFuzzer harnesses of tests/fuzz/.
 *
 * A harness checks invariants as well as memory safety: a broken invariant
 * calls FZ_CHECK's abort path, which libFuzzer reports as a crash with the
 * input saved in build/fuzz/artifacts/.
 */
#ifndef FUZZ_COMMON_H
#define FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#define FZ_CHECK(cond)                                                                  \
    do {                                                                                \
        if (!(cond)) {                                                                  \
            fprintf(stderr, "%s:%d: error: invariant broken: %s\n", __FILE__, __LINE__, \
                    #cond);                                                             \
            abort();                                                                    \
        }                                                                               \
    } while (0)

/* A cursor over the fuzz input: reads past the end give zeros. */
typedef struct {
    const uint8_t *p;
    size_t n, at;
} fz_in_t;

static inline uint8_t fz_u8(fz_in_t *in)
{
    return in->at < in->n ? in->p[in->at++] : 0u;
}

static inline uint16_t fz_u16(fz_in_t *in)
{
    uint16_t lo = fz_u8(in);
    return (uint16_t)(lo | (uint16_t)(fz_u8(in) << 8));
}

static inline uint32_t fz_u32(fz_in_t *in)
{
    uint32_t lo = fz_u16(in);
    return lo | ((uint32_t)fz_u16(in) << 16);
}

static inline int fz_more(const fz_in_t *in)
{
    return in->at < in->n;
}

#endif /* FUZZ_COMMON_H */
