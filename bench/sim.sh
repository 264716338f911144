#!/bin/sh
# make bench-sim: measure host_sim (a measurement, not a test).
#  1. the default run, headless: ./host_sim --gait crawl --duration 60 (sync controller,
#     the machine's default step (sim_step_s: 10 ms, 2 ms control tick), dWorldStep) with --bench, which afterwards rebuilds the same ODE world and replays the
#     recorded leg commands with no firmware and no bus: real-time factor of the whole loop,
#     share of time in ODE / firmware / bus, and the bare-ODE real-time factor;
#  2. the accuracy check for the step: the same run at a 0.5 ms reference step; distance and
#     observed row durations must stay within 5 %;
#  3. the hexapod (--machine hexapod, its default gait hexapod_ripple) the same way: its
#     real-time factor and whole loop / bare ODE (target <= 1.25, as for the quadruped), and
#     its 0.5 ms reference run;
#  4. where the time goes (docs/simulator.md): each machine's step split into collision,
#     solver, model, firmware, bus, other (host_sim times every step: --time-every 1), and
#     the solver's time by the number of feet in contact and the constraint rows, from the
#     runs above and from the hexapod's tripod and wave (3 and 6 feet down), with the
#     exponent k of solver time ~ rows^k fitted over them.
# Prints tables; writes the raw JSON to build/bench/host_sim-*.json.
set -eu
sim=${HOST_SIM:-host_sim/host_sim}
out=${BENCH_OUT:-build/bench}
mkdir -p "$out"
py=${PYTHON:-python3}
echo "bench-sim: $sim --gait crawl --duration 60 --bench (the machine's default step)"
"$sim" --gait crawl --duration 60 --bench --json --no-progress > "$out/host_sim-default.json"
echo "bench-sim: the same at the 0.5 ms reference step"
"$sim" --gait crawl --duration 60 --step 0.0005 --control-period 0.0005 --json --no-progress > "$out/host_sim-ref.json"
report() {
"$py" - "$1" "$2" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
r = json.load(open(sys.argv[2]))
print()
print(f"  machine, gait            {d['machine']} ({d['legs']} legs), {d['gait']}, {d['controller']} controller")
b = d["bench"]
ts = d["time_share"]
def pct(a, ref):
    return 100.0 * (a - ref) / ref if ref else float("nan")
print()
print(f"  sim time                 {d['sim_total_s']:.1f} s ({d['steps'] if 'steps' in d else b['steps']:.0f} steps of {d['step_s']*1000:.1f} ms, control tick {d['control_period_s']*1000:.2f} ms)")
print(f"  whole loop               {d['wall_time_s']:.3f} s wall = {d['realtime_factor']:.1f}x real time; CPU {d['cpu_time_s']:.3f} s = {d['cpu_realtime_factor']:.1f}x")
print(f"  time share               ODE {100*ts['ode']:.1f} % (collision {100*ts['collision']:.1f} %, solver {100*ts['solver']:.1f} %, model {100*ts['model']:.1f} %), firmware {100*ts['firmware']:.1f} %, bus {100*ts['bus']:.1f} %, other {100*ts['other']:.1f} %")
print(f"  bare ODE (same model)    {b['bare_wall_s']:.3f} s wall = {b['bare_realtime_factor']:.1f}x real time; CPU {b['bare_cpu_s']:.3f} s = {b['bare_cpu_realtime_factor']:.1f}x; replay reproduces the run: {b['replay_reproduces_run']}")
print(f"  whole loop / bare ODE    {b['loop_over_bare']:.3f} wall, {b['cpu_loop_over_bare']:.3f} CPU   (target <= 1.25)")
if d["machine"] == "quadruped":
    print(f"  realtime factor target   >= 100x: wall {'met' if d['realtime_factor'] >= 100 else 'NOT met'}, CPU {'met' if d['cpu_realtime_factor'] >= 100 else 'NOT met'}")
else:
    print("  realtime factor target   none (issue 11: whole loop / bare ODE as the quadruped's, <= 1.25)")
print("  (wall time includes whatever else runs on the machine; CPU time is this process alone)")
print()
dd = pct(d['distance_m'], r['distance_m'])
print(f"  accuracy vs 0.5 ms       distance {d['distance_m']:.3f} m vs {r['distance_m']:.3f} m ({dd:+.1f} %, limit 5 %: {'met' if abs(dd) <= 5 else 'NOT met'})")
od, orf = d["observed_durations_s"] or [], r["observed_durations_s"] or []
if len(od) == len(orf) and od:
    worst = max(abs(pct(a, b2)) for a, b2 in zip(od, orf))
    print(f"  observed row durations   worst row {worst:.1f} % off the reference (limit 5 %): {'met' if worst <= 5 else 'NOT met'}")
    print(f"    {'row':<6} {'G':<6} {'default s':>10} {'0.5 ms s':>10} {'diff':>8}")
    for k, (a, b2) in enumerate(zip(od, orf)):
        print(f"    {k:<6} {d['observed_matrix'][k]:<6} {a:10.3f} {b2:10.3f} {pct(a, b2):+7.1f} %")
else:
    print("  observed row durations   not comparable (different matrices)")
print(f"  observed matrix          default step: {d['observed_matches_commanded']}, 0.5 ms: {r['observed_matches_commanded']}")
print(f"  0.5 ms reference run     {r['wall_time_s']:.3f} s wall = {r['realtime_factor']:.1f}x real time")
PY
}
report "$out/host_sim-default.json" "$out/host_sim-ref.json"
echo
echo "bench-sim: $sim --machine hexapod --duration 60 --bench (its default gait hexapod_ripple)"
"$sim" --machine hexapod --duration 60 --bench --json --no-progress > "$out/host_sim-hexapod.json"
echo "bench-sim: the same at the 0.5 ms reference step"
"$sim" --machine hexapod --duration 60 --step 0.0005 --control-period 0.0005 --json --no-progress > "$out/host_sim-hexapod-ref.json"
report "$out/host_sim-hexapod.json" "$out/host_sim-hexapod-ref.json"
echo
echo "bench-sim: where the time goes: the hexapod's tripod and wave for 3 and 6 feet down"
"$sim" --machine hexapod --gait hexapod_tripod --duration 30 --json --no-progress > "$out/host_sim-hexapod-tripod.json"
"$sim" --machine hexapod --gait hexapod_wave --duration 30 --json --no-progress > "$out/host_sim-hexapod-wave.json"
"$py" - "$out/host_sim-default.json" "$out/host_sim-hexapod.json" "$out/host_sim-hexapod-tripod.json" "$out/host_sim-hexapod-wave.json" <<'PY'
import json, math, sys
runs = [json.load(open(f)) for f in sys.argv[1:]]
parts = ["collision", "solver", "model", "firmware", "bus", "other"]
print()
print("  where the time goes, per step (every step timed; median and mean us, share of the loop)")
print(f"    {'part':<10}" + "".join(f" {r['machine'] + ' ' + r['gait']:>34}" for r in runs[:2]))
for k in parts + ["total"]:
    cells = []
    for r in runs[:2]:
        md, mu = r["step_median_us"][k], r["step_us"][k]
        sh = 100 * (r["time_share"][k] if k != "total" else 1.0)
        cells.append(f"{md:9.2f} {mu:9.2f} us {sh:6.1f} %")
    print(f"    {k:<10}" + "".join(f" {c:>34}" for c in cells))
t = runs[0]["timing"]
print(f"    timing: {t['clock_read_us'] * 1000:.0f} ns a clock read, 9-11 reads a timed step = {100 * t['overhead']:.2f} % of the quadruped's loop CPU time, {100 * runs[1]['timing']['overhead']:.2f} % of the hexapod's")
print()
print("  solver time by feet in contact (bins of >= 50 steps).  Rows m: a powered hinge 6 (5 unbounded + 1 motor/limit),")
print("  a contact 3 (normal + 2 friction, bounded); nb = the bounded rows (hinges + 3 x contacts), which dLCP adds one at a time")
pts = []
for r in runs:
    hinges = 2 * r["legs"]
    for b in r["solver_by_contacts"]:
        if b["steps"] < 50:
            continue
        nb = hinges + 3 * b["contacts"]
        pts.append((r, b, b["rows"], nb, b["solver_median_us"]))
def lsq(xs, ys):
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    beta = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx else float("nan")
    return my - beta * mx, beta
# cost model: the unbounded rows are factored once (O(nub^3), small here), each bounded row
# costs O(m^2) (solving with the factor and updating it): T = a + b * nb * m^2
a, bb = lsq([p[3] * p[2] ** 2 for p in pts], [p[4] for p in pts]) if len(pts) > 1 else (float("nan"), float("nan"))
print(f"    {'machine':<10} {'gait':<16} {'feet':>4} {'rows m':>6} {'nb':>3} {'steps':>6} {'solver median us':>17} {'mean us':>8} {'a + b nb m^2':>13}")
for r, b, m, nb, t in pts:
    print(f"    {r['machine']:<10} {r['gait']:<16} {b['contacts']:>4} {m:>6.0f} {nb:>3} {b['steps']:>6.0f} {t:>17.1f} {b['solver_us']:>8.1f} {a + bb * nb * m * m:>13.1f}")
print(f"  fit over the {len(pts)} bins: solver median = {a:.1f} us + {bb * 1000:.3f} ns x nb x m^2")
for name, sel in [("both machines", pts), ("quadruped", [p for p in pts if p[0]["machine"] == "quadruped"]), ("hexapod", [p for p in pts if p[0]["machine"] == "hexapod"])]:
    if len(sel) > 1:
        k = lsq([math.log(p[2]) for p in sel], [math.log(p[4]) for p in sel])[1]
        print(f"  solver median ~ m^k, {name:<14} k = {k:.2f} ({len(sel)} bins)")
q, h = runs[0]["step_median_us"]["total"], runs[1]["step_median_us"]["total"]
print(f"  hexapod / quadruped, median step: {h / q:.2f} (rows with the most feet down: {runs[1]['solver_by_contacts'][-1]['rows']:.0f} / {runs[0]['solver_by_contacts'][-1]['rows']:.0f})")
PY
