#!/bin/sh
# Entry point of the vcan test inside the VM (tests/vcan/host/test-vcan.sh boots the
# VM with: tests/vcan/host/run-vm.sh OUTDIR sh tests/vcan/guest/guest.sh OUTDIR).
# Runs every scenario in turn; exit status 1 if any failed.
out=$1
status=0
for scenario in pycan crawl; do
    echo "vcan-test: === scenario $scenario ($(cut -d' ' -f1 /proc/uptime) s since boot)"
    if sh "tests/vcan/guest/$scenario.sh" "$out"; then
        echo pass >"$out/$scenario.status"
    else
        echo fail >"$out/$scenario.status"
        status=1
    fi
done
exit $status
