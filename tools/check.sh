#!/bin/sh
# check.sh NAME COMMAND [ARG...] - run one step that is a single check and
# say so in the line tools/run_suites.py counts: `check passed: NAME` or
# `check failed: NAME (exit N)`. For steps with no test count of their own
# (a lint pass, a fuzz run, a QEMU comparison); the exit status is passed on.
name=$1
shift
"$@"
rc=$?
if [ "$rc" = 0 ]; then
    echo "check passed: $name"
else
    echo "check failed: $name (exit $rc)"
fi
exit "$rc"
