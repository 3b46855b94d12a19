/*
 * smoke_main.c - proves the QEMU harness itself: semihosting output, the
 * exit status, and 64-bit / signed arithmetic that differs between ARM and
 * x86 if a flag is wrong (plain char signedness is not relied on anywhere).
 * run_smoke.sh expects exactly the line below and exit status 7.
 */
#include <inttypes.h>
#include <stdio.h>

int main(void)
{
    volatile int64_t a = -1234567890123LL;
    volatile int32_t b = -7;
    int64_t q = a / 1000; /* truncates towards zero: -1234567890 */
    int32_t r = b >> 1;   /* arithmetic shift on both gcc targets: -4 */
    /* newlib-nano printf has no 64-bit conversions: q fits 32 bits */
    printf("smoke q=%" PRId32 " r=%" PRId32 " mod=%" PRId32 "\n", (int32_t)q, r, (int32_t)(b % 4));
    return 7;
}
