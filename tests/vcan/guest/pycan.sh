#!/bin/sh
# Scenario "pycan" (runs inside the VM, from the repository root):
# python-can's real socketcan interface (through `locomata record`) against
# can-utils on vcan0.
#
#   tests/vcan/guest/pycan.sh OUTDIR [FRAMES]
#
# candump -l and `locomata record --interface socketcan --channel vcan0` listen
# on vcan0; cansend sends five
# hand-picked frames (classic 8-byte, empty, highest standard id, extended id,
# remote request) and cangen FRAMES random classic frames.  Both captures land
# in OUTDIR/pycan/; tests/vcan/host/check_vcan.py compares them on the host.
. tests/vcan/guest/lib.sh
out=$1
frames=${2:-500}
dir="$out/pycan"
rm -rf "$dir" && mkdir -p "$dir" || fail "cannot create $dir"
locomata=.venv/bin/locomata
[ -x "$locomata" ] || fail "$locomata missing: run 'make tools' on the host first"

(cd "$dir" && exec candump -l vcan0) >"$dir/candump.out" 2>&1 &
candump_pid=$!; bg_pids="$bg_pids $!"
wait_receivers vcan0 1 60 "candump" "$candump_pid" "$dir/candump.out"
say "candump listening"
"$locomata" record --interface socketcan --channel vcan0 --output "$dir/locomata-record.log" \
    --progress never --json >"$dir/record.json" 2>"$dir/record.err" &
rec_pid=$!; bg_pids="$bg_pids $!"
wait_receivers vcan0 2 300 "locomata record" "$rec_pid" "$dir/record.err"
alive "$rec_pid" "locomata record" "$dir/record.err"
say "candump and locomata record listening on vcan0; sending $((frames + 5)) frames"

for f in 123#DEADBEEF 000# 7FF#0102030405060708 1ABCDEF0#CAFE 321#R; do
    cansend vcan0 "$f" || fail "cansend vcan0 $f failed"
done
say "cansend done"
cangen vcan0 -n "$frames" -g 2 -I r -L r -D r -p 100 || fail "cangen vcan0 failed"
printf '%s\n' "$((frames + 5))" >"$dir/sent-count"
say "cangen done"
sleep 1   # let both captures drain their sockets

stop "$rec_pid" INT "locomata record"; rec_rc=$?
stop "$candump_pid" TERM "candump"; candump_rc=$?
[ "$rec_rc" -eq 0 ] || { sed 's/^/    /' "$dir/record.err"; fail "locomata record exited with $rec_rc"; }
[ "$candump_rc" -eq 0 ] || { sed 's/^/    /' "$dir/candump.out"; fail "candump exited with $candump_rc"; }
say "pycan: captures written to $dir"
