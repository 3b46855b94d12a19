/*
 * kb_strings.c - prints every string the generated header defines, one a
 * line, so that a test can compare them with the XML they came from (a
 * quote, backslash or non-ASCII character in a unit must read back
 * unchanged, not end the literal or form an escape).
 */
#include <stdio.h>

#include "robutt_kb.h"

int main(void)
{
    static const char *const units[RB_KB_N_OUTPUTS] = RB_KB_OUT_UNITS;
    static const char *const outs[RB_KB_N_OUTPUTS] = RB_KB_OUT_NAMES;
    for (unsigned i = 0; i < (unsigned)RB_KB_N_OUTPUTS; i++)
        printf("unit %s=%s\n", outs[i], units[i]);
    printf("name %s\nrules %s\n", RB_KB_NAME, RB_KB_RULES_FILE);
    return 0;
}
