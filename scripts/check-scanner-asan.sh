#!/bin/sh
# make scanner-asan: build the C candump scanner (tools/locomata/_candump.c) with
# AddressSanitizer and UndefinedBehaviorSanitizer and fuzz it against its numpy oracle
# (tests/fuzz/candump_scanner.py, run as a module from the repository root, and
# tests/fuzz/candump_numpy.py).
# Usage: check-scanner-asan.sh PYTHON OUTDIR CFLAGS...
set -eu
py=$1; out=$2; shift 2
mkdir -p "$out"
inc=$("$py" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')
so="$out/_candump_asan.so"
${CC:-gcc} "$@" -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined \
    -fno-sanitize-recover=all -fPIC -shared -I"$inc" tools/locomata/_candump.c -o "$so"
asan=$(${CC:-gcc} -print-file-name=libasan.so)
ubsan=$(${CC:-gcc} -print-file-name=libubsan.so)
PYTHONMALLOC=malloc ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 \
    LD_PRELOAD="$asan:$ubsan" "$py" -m tests.fuzz.candump_scanner "$so"
