# Helpers for the vcan scenarios (sourced by tests/vcan/guest/*.sh inside the VM).
# Every helper prints "vcan-test: ..." lines; fail() exits the scenario with 1.

say() { echo "vcan-test: [$(cut -d" " -f1 /proc/uptime) s] $*"; }

# Background processes a scenario starts go in $bg_pids: whatever way the
# scenario ends, none of them outlives it (the next scenario counts sockets).
bg_pids=""
cleanup() { for _p in $bg_pids; do kill -KILL "$_p" 2>/dev/null; done; }
trap cleanup EXIT
fail() { echo "vcan-test: FAIL: $*"; exit 1; }

# can_receivers IFACE: how many CAN_RAW sockets receive everything on IFACE
# (each candump or python-can bus bound to it adds one line to rx_all).
can_receivers() {
    grep -c "^ *$1 .* raw\$" /proc/net/can/rcvlist_all 2>/dev/null || true
}

# wait_receivers IFACE N SECONDS WHAT [PID LOG]: wait until N sockets listen on
# IFACE, so no frame is sent before every capture is ready; with PID, fail at
# once (showing LOG) if that process exits meanwhile.
# Deadlines are in guest seconds, counted with date (a loop turn takes far
# longer than its sleep under emulation), and generous: the guest's clock counts
# instructions and runs ahead while the guest idles waiting for the host's disk
# (9p), so e.g. Python starting over 9p can take tens of guest seconds.  The
# host's timeout (tests/vcan/host/run-vm.sh -t) is the real limit.
wait_receivers() {
    _end=$(($(date +%s) + $3))
    while [ "$(can_receivers "$1")" -lt "$2" ]; do
        [ -z "${5:-}" ] || alive "$5" "$4" "$6"
        [ "$(date +%s)" -le "$_end" ] || fail "$4 not listening on $1 after $3 s ($(can_receivers "$1") of $2 sockets)"
        sleep 0.1
    done
}

# running PID: whether PID is a live process (not gone, not a zombie waiting to
# be reaped: kill -0 succeeds on zombies).
running() {
    read -r _stat 2>/dev/null <"/proc/$1/stat" || return 1
    _state=${_stat##*) }
    [ "${_state%% *}" != Z ]
}

# alive PID WHAT LOG: fail with the tail of LOG unless PID still runs.
alive() {
    running "$1" && return 0
    tail -n 20 "$3" 2>/dev/null | sed 's/^/    /'
    fail "$2 exited early (log: $3)"
}

# stop PID SIGNAL WHAT: send SIGNAL, wait up to 60 s, return the exit status.
stop() {
    kill "-$2" "$1" 2>/dev/null
    _end=$(($(date +%s) + 60))
    while running "$1"; do
        if [ "$(date +%s)" -gt "$_end" ]; then kill -KILL "$1" 2>/dev/null; fail "$3 ignored SIG$2 for 60 s"; fi
        sleep 0.1
    done
    wait "$1"
}

# wait_exit PID SECONDS WHAT: wait up to SECONDS for PID to exit by itself and
# return its exit status; fail (after killing it) if it does not.
wait_exit() {
    _end=$(($(date +%s) + $2))
    while running "$1"; do
        if [ "$(date +%s)" -gt "$_end" ]; then kill -KILL "$1" 2>/dev/null; fail "$3 still running after $2 s"; fi
        sleep 0.1
    done
    wait "$1"
}
