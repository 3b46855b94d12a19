#!/bin/sh
# check_noheap.sh NM ELF - fail if the firmware links any heap function.
set -u
nm=$1; elf=$2
[ -f "$elf" ] || { echo "tests/target/check_noheap.sh:1: error: $elf missing" >&2; exit 1; }
n=$($nm "$elf" | wc -l)
[ "$n" -gt 10 ] || { echo "tests/target/check_noheap.sh:1: error: $elf has no symbols" >&2; exit 1; }
hits=$($nm "$elf" | awk '{print $NF}' | grep -E '^(_?malloc|_?free|_?calloc|_?realloc|_sbrk|_sbrk_r|_malloc_r|_free_r|_calloc_r|_realloc_r|__malloc_.*)$' || true)
if [ -n "$hits" ]; then
    for h in $hits; do echo "$elf:1: error: heap function $h is linked in" >&2; done
    exit 1
fi
echo "target-noheap: no malloc/free/_sbrk in $elf ($n symbols checked)"
