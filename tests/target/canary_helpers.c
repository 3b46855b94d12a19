/*
 * canary_helpers.c - compiled for Cortex-M0+ by `make target-m0plus` and fed
 * to check_helpers.sh, which must reject it: proof that the check can fail.
 * Each function needs one of the forbidden helper families.
 */
#include <stdint.h>

int64_t canary_ldiv(int64_t a, int64_t b);
float canary_fdiv(float a, float b);
double canary_dmul(double a, double b);

int64_t canary_ldiv(int64_t a, int64_t b)
{
    return a / b; /* __aeabi_ldivmod */
}

float canary_fdiv(float a, float b)
{
    return a / b; /* __aeabi_fdiv */
}

double canary_dmul(double a, double b)
{
    return a * b; /* __aeabi_dmul */
}
