#!/usr/bin/env bash
# expect.sh EXIT REGEX CMD ARGS...: runs CMD, passes if it exits with EXIT and its
# combined output matches the extended regex REGEX (empty REGEX: any output).
set -u
want=$1; regex=$2; shift 2
out=$("$@" 2>&1); rc=$?
echo "$out"
if [ "$rc" -ne "$want" ]; then echo "FAIL: exit $rc, expected $want"; exit 1; fi
if [ -n "$regex" ] && ! grep -Eq -- "$regex" <<<"$out"; then echo "FAIL: output does not match /$regex/"; exit 1; fi
echo "OK: exit $rc"
