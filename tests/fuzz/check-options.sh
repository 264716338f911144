#!/bin/sh
# Part of suite fuzz-short: the harnesses' environment options of docs/fuzzing.md do what it
# says, with the real (sanitized) binaries in DIR.  FUZZ_TRACE=1 prints how a node run ended;
# FUZZ_MAX_STEPS=N ends a node run after N steps (1..1024 controller, 1..2048 leg) and any
# other value is refused by name.
#   check-options.sh DIR
set -u
dir=$1
unset FUZZ_TRACE FUZZ_MAX_STEPS
fail=0
ck() { # what, expected (grep -E), command...
    what=$1; want=$2; shift 2
    out=$("$@" 2>&1); rc=$?
    if ! printf '%s\n' "$out" | grep -Eq "$want"; then
        echo "check-options: $what: expected /$want/, got (exit $rc):" >&2
        printf '%s\n' "$out" | tail -5 >&2
        fail=1
    fi
    last_rc=$rc
}
# ctrlnode: the seed that walks the crawl for 896 steps under the sync controller
c=tests/fuzz/corpus/ctrlnode/seed-2121db1092b103dd
ck "ctrlnode FUZZ_TRACE" '^ctrlnode: 896 steps, ' env FUZZ_TRACE=1 "$dir/fuzz_ctrlnode" "$c"
ck "ctrlnode FUZZ_MAX_STEPS=100" '^ctrlnode: 100 steps, ' \
    env FUZZ_TRACE=1 FUZZ_MAX_STEPS=100 "$dir/fuzz_ctrlnode" "$c"
ck "ctrlnode FUZZ_MAX_STEPS=1024" '^ctrlnode: 896 steps, ' \
    env FUZZ_TRACE=1 FUZZ_MAX_STEPS=1024 "$dir/fuzz_ctrlnode" "$c"
for bad in 0 1025 12x ""; do
    ck "ctrlnode FUZZ_MAX_STEPS='$bad'" "FUZZ_MAX_STEPS: '$bad' is not a whole number from 1 to 1024" \
        env FUZZ_MAX_STEPS="$bad" "$dir/fuzz_ctrlnode" "$c"
    [ "$last_rc" -ne 0 ] || { echo "check-options: FUZZ_MAX_STEPS='$bad' exited 0" >&2; fail=1; }
done
# legnode: a seed of 395 steps
l=tests/fuzz/corpus/legnode/seed-560a0fcd47edf346
ck "legnode FUZZ_TRACE" '^legnode: leg 1, 395 steps, ' env FUZZ_TRACE=1 "$dir/fuzz_legnode" "$l"
ck "legnode FUZZ_MAX_STEPS=256" '^legnode: leg 1, 256 steps, ' \
    env FUZZ_TRACE=1 FUZZ_MAX_STEPS=256 "$dir/fuzz_legnode" "$l"
ck "legnode FUZZ_MAX_STEPS=2049" "FUZZ_MAX_STEPS: '2049' is not a whole number from 1 to 2048" \
    env FUZZ_MAX_STEPS=2049 "$dir/fuzz_legnode" "$l"
[ "$last_rc" -ne 0 ] || { echo "check-options: FUZZ_MAX_STEPS=2049 exited 0" >&2; fail=1; }
[ "$fail" -eq 0 ] || { echo "fuzz options: FAILED"; exit 1; }
echo "fuzz options: FUZZ_TRACE and FUZZ_MAX_STEPS do what docs/fuzzing.md says"
