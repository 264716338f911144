#!/bin/sh
# Boot the throwaway vcan test VM once and run one command inside it.
#
#   tests/vcan/host/run-vm.sh [-t SECONDS] OUTDIR COMMAND [ARG...]
#
# The guest (Debian's kernel under qemu-system-x86_64, software emulation) sees
# the host's whole filesystem read-only and OUTDIR writable at the same path,
# loads the CAN modules, brings up vcan0, then runs COMMAND from the current
# directory as root inside `chroot` of the host's / (so the project's binaries,
# .venv and can-utils run unchanged).  COMMAND's output is in
# OUTDIR/console.log (the serial console) and is printed afterwards.
#
# Exit status: COMMAND's status inside the guest; 1 with a message saying why
# if the VM could not be built, did not boot, or did not finish within SECONDS
# (default 100; qemu is killed).  Fetching the kernel and building the
# initramfs are cached in VMDIR (default build/vm; env VMDIR).
set -eu
timeout_s=100
if [ "${1:-}" = -t ]; then timeout_s=$2; shift 2; fi
[ $# -ge 2 ] || { sed -n '2,17s/^# \{0,1\}//p' "$0" >&2; exit 2; }
out=$1; shift
here=$(cd "$(dirname "$0")" && pwd)
vmdir=${VMDIR:-build/vm}
say() { echo "vm: $*"; }
die() { echo "vm: FAIL: $*" >&2; exit 1; }

command -v qemu-system-x86_64 >/dev/null 2>&1 || die "qemu-system-x86_64 not found (Debian package qemu-system-x86; 'make apt' installs it)"
"$here/fetch-kernel.sh" "$vmdir" || die "could not fetch the kernel"
python3 "$here/initramfs.py" "$vmdir" || die "could not build the initramfs"
vmdir=$(cd "$vmdir" && pwd)
release=$(sed -n 's/^release=//p' "$vmdir/kernel.lock")
kernel="$vmdir/vmlinux"   # unpacked from the bzImage by initramfs.py; booted via PVH

mkdir -p "$out"
out=$(cd "$out" && pwd)
repo=$(pwd)
case "$out$repo" in
    *[!A-Za-z0-9._/+-]*) die "paths must be plain (letters, digits, . _ / + -): '$out', '$repo'";;
esac
rm -f "$out/guest-exit" "$out/guest-failure" "$out/console.log"
# The guest's job: run COMMAND from this directory; the env file tells /init
# where the results folder is and how long the job may take.
# The guest's own limit for the job, in guest seconds: generous, because the
# guest clock runs ahead of the wall clock while the guest waits for 9p I/O
# (-icount sleep=off); the host's timeout below is the real limit.
guest_timeout=$((timeout_s * 5))
printf "VM_OUT='%s'\nVM_REPO='%s'\nVM_TIMEOUT=%s\n" "$out" "$repo" "$guest_timeout" >"$out/job.env"
{
    echo "cd '$repo' || exit 1"
    printf 'exec'
    for a in "$@"; do printf " '%s'" "$(printf '%s' "$a" | sed "s/'/'\\\\''/g")"; done
    echo
} >"$out/job.sh"

# Software emulation (a KVM boot hangs on these machines, themselves virtual),
# with the guest's clock driven by its instruction count: -icount shift=0 makes
# one instruction last 1 ns of guest time (a 1 GHz CPU), however slowly the
# host emulates it, and sleep=off skips the time the guest spends idle.
# Programs pacing themselves to the clock (host_sim --role controller|plant)
# then never fall behind each other because the host is slow or busy: guest
# time stretches instead, and their sleeps cost no wall time.  icount needs
# single-threaded TCG, the guest hangs bringing up a second CPU under it (hence
# -smp 1), and with sleep=off the tickless idle kernel never wakes from a
# sleep (hence nohz=off).
say "booting $release (qemu TCG, icount, timeout ${timeout_s} s): $*"
start=$(date +%s)
set +e
timeout -k 5 "$timeout_s" qemu-system-x86_64 \
    -machine q35 -accel tcg,thread=single -icount shift=0,sleep=off -cpu max -smp 1 -m 1024 \
    -nodefaults -no-user-config -display none -monitor none -no-reboot \
    -serial "file:$out/console.log" \
    -kernel "$kernel" -initrd "$vmdir/initramfs.cpio.gz" \
    -append "console=ttyS0 panic=-1 quiet loglevel=4 nohz=off rdinit=/init" \
    -virtfs "local,path=/,mount_tag=host,security_model=none,readonly=on,multidevs=remap" \
    -virtfs "local,path=$out,mount_tag=out,security_model=none" \
    >"$out/qemu.log" 2>&1
qrc=$?
set -e
secs=$(( $(date +%s) - start ))
cat "$out/console.log" 2>/dev/null | sed 's/^/  guest| /'
if [ "$qrc" -eq 124 ] || [ "$qrc" -eq 137 ]; then
    die "the VM did not finish within $timeout_s s (killed); console above, qemu output in $out/qemu.log"
fi
if [ "$qrc" -ne 0 ]; then
    sed 's/^/  qemu| /' "$out/qemu.log" >&2
    die "qemu exited with status $qrc"
fi
if [ -f "$out/guest-failure" ]; then
    die "the VM's setup failed: $(cat "$out/guest-failure")"
fi
if [ ! -f "$out/guest-exit" ]; then
    die "the VM stopped without running the job (kernel panic or /init crash?); console above"
fi
rc=$(cat "$out/guest-exit")
if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then
    die "the job did not finish within $guest_timeout s of guest time (killed inside the VM; the VM ran ${secs} s)"
fi
say "guest job exited with status $rc (VM ran ${secs} s)"
exit "$rc"
