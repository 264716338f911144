#!/bin/sh
# A walking scenario (runs inside the VM, from the repository root): the
# controller and the plant as two host_sim processes talking over vcan0, the
# real candump -l capturing the bus.
#
#   tests/vcan/guest/walk.sh OUTDIR NAME MACHINE GAIT [SECONDS]
#
# guest.sh runs it as scenario "crawl" (--machine quadruped --gait crawl) and
# scenario "hexapod" (--machine hexapod --gait hexapod_ripple).
# Order: candump first, then the plant (host_sim --role plant: the ODE machine
# and its leg nodes, one per leg), then, once the plant's sockets are bound, the
# controller (host_sim --role controller), both walking GAIT for SECONDS
# of simulated time (default 13: one complete cycle of the feet at the 6 s cycle
# plus the partial ones at the ends; --role implies --realtime, paced to the
# guest's instruction-count clock), at the simulator's default physics step.
# Everything lands in OUTDIR/NAME/: candump's own candump-*.log, each
# process's --json summary and stderr.  tests/vcan/host/check_vcan.py analyzes the
# log on the host with `locomata analyze`.
. tests/vcan/guest/lib.sh
[ $# -ge 4 ] || { echo "usage: walk.sh OUTDIR NAME MACHINE GAIT [SECONDS]" >&2; exit 2; }
out=$1
name=$2
machine=$3
gait=$4
seconds=${5:-13}
dir="$out/$name"
sim=${HOST_SIM:-host_sim/host_sim}   # HOST_SIM: try another build
rm -rf "$dir" && mkdir -p "$dir" || fail "cannot create $dir"
[ -x "$sim" ] || fail "$sim missing: run 'make sim' on the host first"
# SIM_OPTS: more host_sim options for both processes (later ones win).
common="--can vcan0 --machine $machine --gait $gait --cycle-time 6 --duration $seconds --no-progress --json ${SIM_OPTS:-}"

(cd "$dir" && exec candump -l vcan0) >"$dir/candump.out" 2>&1 &
candump_pid=$!; bg_pids="$bg_pids $!"
wait_receivers vcan0 1 60 "candump" "$candump_pid" "$dir/candump.out"

# shellcheck disable=SC2086 # $common is a list of options
"$sim" --role plant $common >"$dir/plant.json" 2>"$dir/plant.err" &
plant_pid=$!; bg_pids="$bg_pids $!"
wait_receivers vcan0 2 120 "host_sim --role plant" "$plant_pid" "$dir/plant.err"
alive "$plant_pid" "host_sim --role plant" "$dir/plant.err"
say "candump and the plant listening on vcan0; starting the controller ($seconds s of $gait on the $machine)"

# shellcheck disable=SC2086
"$sim" --role controller $common >"$dir/controller.json" 2>"$dir/controller.err" &
ctrl_pid=$!; bg_pids="$bg_pids $!"
limit=$((${seconds%.*} + 120))
wait_exit "$ctrl_pid" "$limit" "host_sim --role controller"; ctrl_rc=$?
wait_exit "$plant_pid" 60 "host_sim --role plant"; plant_rc=$?
sleep 0.3   # the last frames reach candump's socket
stop "$candump_pid" TERM "candump"; candump_rc=$?
check_rc() {
    [ "$2" -eq 0 ] && return 0
    sed 's/^/    /' "$dir/$1.err"
    fail "host_sim --role $1 exited with status $2"
}
check_rc controller "$ctrl_rc"
check_rc plant "$plant_rc"
[ "$candump_rc" -eq 0 ] || { sed 's/^/    /' "$dir/candump.out"; fail "candump exited with $candump_rc"; }
say "$name: $(cat "$dir"/candump-*.log | wc -l) frames captured by candump in $dir"
