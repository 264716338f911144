#!/bin/sh
# `make test-vcan`: real SocketCAN, end to end, in a throwaway VM.
#
# 0. On the host (a kernel without CAN): host_sim --can vcan0 must fail with a
#    clear message (tests/vcan/host/check_vcan.py nocan).
# 1. Boots the vcan test VM once (tests/vcan/host/run-vm.sh) and runs every scenario
#    in tests/vcan/guest/ inside it (tests/vcan/guest/guest.sh); results come back through
#    the writable share VMDIR/out/.
# 2. Checks on the host what came back (tests/vcan/host/check_vcan.py).
# Exit status 0 only if the VM booted, every scenario passed inside it and every
# host-side check passed; otherwise 1 with a "FAIL:" line saying what failed.
# See docs/vcan.md.
set -u
start=$(date +%s)
vmdir=${VMDIR:-build/vm}
out="$vmdir/out"
py=.venv/bin/python
fail() { echo "test-vcan: FAIL: $*" >&2; exit 1; }
[ -x "$py" ] || fail "$py missing: run 'make venv' first"

[ -x host_sim/host_sim ] || fail "host_sim/host_sim missing: run 'make sim' first"
"$py" tests/vcan/host/check_vcan.py nocan host_sim/host_sim || fail "host_sim --can on this kernel (see above)"

# The guest sees the repository read-only and cannot cache compiled Python;
# compile the project's modules here so `locomata record` starts faster there.
"$py" -m compileall -q tools/locomata >/dev/null || fail "cannot compile tools/locomata"

rm -rf "$out" && mkdir -p "$out" || fail "cannot create $out"
VMDIR=$vmdir tests/vcan/host/run-vm.sh -t "${VCAN_TIMEOUT:-420}" "$out" sh tests/vcan/guest/guest.sh "$out"
vm_rc=$?

failed=""
for status in "$out"/*.status; do
    [ -f "$status" ] || fail "the VM ran no scenario (no $out/*.status; see the console output above)"
    scenario=$(basename "$status" .status)
    if [ "$(cat "$status")" != pass ]; then
        failed="$failed $scenario(in the VM)"
        continue
    fi
    "$py" tests/vcan/host/check_vcan.py "$scenario" "$out" || failed="$failed $scenario(host check)"
done
[ "$vm_rc" -eq 0 ] || [ -n "$failed" ] || failed="the VM job (status $vm_rc)"
secs=$(( $(date +%s) - start ))
[ -z "$failed" ] || fail "failed:$failed (after ${secs} s; guest files in $out)"
if [ "$secs" -gt 180 ]; then
    echo "test-vcan: WARNING: took ${secs} s, over the 3-minute target (a busy host? docs/vcan.md, Timing)"
fi
echo "test-vcan: all vcan scenarios passed in ${secs} s"
