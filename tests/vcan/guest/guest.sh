#!/bin/sh
# Entry point of the vcan test inside the VM (tests/vcan/host/test-vcan.sh boots the
# VM with: tests/vcan/host/run-vm.sh OUTDIR sh tests/vcan/guest/guest.sh OUTDIR).
# Runs every scenario in turn; exit status 1 if any failed.
out=$1
status=0
# scenario name -> the command running it (walk.sh OUTDIR NAME MACHINE GAIT)
run_scenario() {
    case $1 in
    pycan) sh tests/vcan/guest/pycan.sh "$out" ;;
    crawl) sh tests/vcan/guest/walk.sh "$out" crawl quadruped crawl ;;
    hexapod) sh tests/vcan/guest/walk.sh "$out" hexapod hexapod hexapod_ripple ;;
    esac
}
for scenario in pycan crawl hexapod; do
    echo "vcan-test: === scenario $scenario ($(cut -d' ' -f1 /proc/uptime) s since boot)"
    if run_scenario "$scenario"; then
        echo pass >"$out/$scenario.status"
    else
        echo fail >"$out/$scenario.status"
        status=1
    fi
done
exit $status
