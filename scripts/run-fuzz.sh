#!/bin/sh
# Run the libFuzzer harnesses built by the Makefile (docs/fuzzing.md).
#   run-fuzz.sh long  DIR NAME...   each harness FUZZ_SECONDS seconds (default 60) or FUZZ_RUNS
#                                   executions (no time limit unless FUZZ_SECONDS is given too:
#                                   then whichever comes first) on its working corpus
#                                   DIR/corpus/NAME (kept between runs; the committed seeds
#                                   tests/fuzz/corpus/NAME are read, never written).
#                                   FUZZ_FLAVOUR=asan (default: DIR/fuzz_NAME, ASan + UBSan) or
#                                   fast (DIR/fast/fuzz_NAME, UBSan, -O2; the working corpus is
#                                   then replayed once through DIR/fuzz_NAME, so every input
#                                   kept also runs under ASan, LeakSanitizer and every oracle)
#   run-fuzz.sh short DIR NAME...   suite fuzz-short: each harness replays its seeds and its
#                                   regression inputs (tests/fuzz/regress/NAME), then makes a fixed
#                                   number of runs (seed 1) from a fresh copy of the seeds
# Prints one line per harness: executions, exec/s, edge coverage, features, corpus size, and
# the result; a crash leaves its input in DIR/artifacts/NAME/ and fails the run (exit 1).
set -u
mode=$1; dir=$2; shift 2
runs=${FUZZ_RUNS:-}
flavour=${FUZZ_FLAVOUR:-asan}
seconds=${FUZZ_SECONDS:-}
if [ "$mode" = short ]; then
    # the suite of make test: always the sanitized build, the default step limits, and none
    # of the long runs' settings
    bindir=$dir
    unset FUZZ_MAX_STEPS
else
    case $runs in
        '') seconds=${seconds:-60}; runs=-1 ;;
        *[!0-9]*) echo "run-fuzz: FUZZ_RUNS must be a number of executions, not '$runs'" >&2; exit 2 ;;
        *) seconds=${seconds:-0} ;;
    esac
    case $seconds in
        *[!0-9]*) echo "run-fuzz: FUZZ_SECONDS must be a whole number of seconds, not '$seconds'" >&2; exit 2 ;;
    esac
    case $flavour in
        asan) bindir=$dir ;;
        fast) bindir=$dir/fast ;;
        *) echo "run-fuzz: FUZZ_FLAVOUR must be asan or fast, not '$flavour'" >&2; exit 2 ;;
    esac
fi
# Runs of each harness in the short suite (together about 30 s on the development machine).
short_runs() {
    case $1 in
        can_codec) echo "${FUZZ_SHORT_RUNS_can_codec:-300000}" ;;
        ctrlnode)  echo "${FUZZ_SHORT_RUNS_ctrlnode:-20000}" ;;
        legnode)   echo "${FUZZ_SHORT_RUNS_legnode:-40000}" ;;
        gaitfile)  echo "${FUZZ_SHORT_RUNS_gaitfile:-40000}" ;;
        candump)   echo "${FUZZ_SHORT_RUNS_candump:-15000}" ;;
        *)         echo 10000 ;;
    esac
}
export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_stack_use_after_return=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
failed=0
table=""
for name in "$@"; do
    bin=$bindir/fuzz_$name
    seeds=tests/fuzz/corpus/$name
    regress=tests/fuzz/regress/$name
    work=$dir/corpus/$name
    art=$dir/artifacts/$name/
    log=$dir/$name.$mode.log
    [ -x "$bin" ] || { echo "run-fuzz: no harness $bin (make fuzz-build or fuzz-build-fast)" >&2; exit 2; }
    [ -d "$seeds" ] || { echo "run-fuzz: no seed corpus $seeds" >&2; exit 2; }
    dict=""
    [ -f "tests/fuzz/$name.dict" ] && dict="-dict=tests/fuzz/$name.dict"
    mkdir -p "$art"
    status=ok
    faillog=$log
    if [ "$mode" = short ]; then
        # 1. every seed and every regression input, once
        replay=$seeds
        [ -d "$regress" ] && replay="$seeds $regress"
        # shellcheck disable=SC2086
        if ! "$bin" -runs=0 -artifact_prefix="$art" $replay >"$log" 2>&1; then
            status="FAIL (replay; see $log)"
        fi
        # 2. a fixed number of runs from a fresh copy of the seeds
        rm -rf "$work"; mkdir -p "$work"; cp "$seeds"/* "$work"/
        if [ "$status" = ok ]; then
            # shellcheck disable=SC2086
            if ! "$bin" -seed=1 -runs="$(short_runs "$name")" -max_len=4096 -timeout=10 \
                 -print_final_stats=1 -artifact_prefix="$art" $dict "$work" >>"$log" 2>&1; then
                status="FAIL (see $log)"
            fi
        fi
    else
        mkdir -p "$work"
        # shellcheck disable=SC2086
        start=$(date +%s)
        if ! "$bin" -max_total_time="$seconds" -runs="$runs" -timeout=10 -print_final_stats=1 \
             -artifact_prefix="$art" $dict "$work" "$seeds" >"$log" 2>&1; then
            status="FAIL (see $log)"
        fi
        wall=$(( $(date +%s) - start ))
        if [ "$flavour" = fast ] && [ "$status" = ok ]; then
            # every input the fast run kept, once through the sanitized build and every oracle
            asan=$dir/fuzz_$name
            [ -x "$asan" ] || { echo "run-fuzz: no harness $asan (make fuzz-build)" >&2; exit 2; }
            if ! "$asan" -runs=0 -artifact_prefix="$art" "$work" >"$dir/$name.replay.log" 2>&1; then
                status="FAIL (ASan replay of the corpus; see $dir/$name.replay.log)"
                faillog=$dir/$name.replay.log
            fi
        fi
    fi
    case $status in FAIL*) failed=1; grep -E "^\*\*\*|ERROR|SUMMARY|Test unit written" "$faillog" | head -5 >&2 ;; esac
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
    cov=$(grep -E '^#[0-9]+.*cov: ' "$log" | tail -1 | sed -E 's/.*cov: ([0-9]+) ft: ([0-9]+) corp: ([0-9]+).*/\1 \2 \3/')
    edges=$(echo "$cov" | cut -s -d' ' -f1); ft=$(echo "$cov" | cut -s -d' ' -f2)
    units=$(echo "$cov" | cut -s -d' ' -f3)
    line=$(printf '  %-10s %12s execs %9s exec/s   cov %5s  ft %6s  corpus %5s   %s' "$name" \
        "${execs:-?}" "${rate:-?}" "${edges:-?}" "${ft:-?}" "${units:-?}" "$status")
    [ "$mode" = long ] && line="$line   ($flavour, ${wall}s)"
    echo "$line"
    table="$table$line
"
done
echo
echo "=== fuzz ($mode) ==="
printf '%s' "$table"
[ "$failed" -eq 0 ] || { echo "fuzz: FAILED (inputs in $dir/artifacts/)"; exit 1; }
echo "fuzz: no crash, no sanitizer report, every invariant held"
