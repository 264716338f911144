#!/bin/sh
# snapshot.sh ROOT OUT: the outputs of a fixed set of runs of the tree ROOT (host_sim built, .venv
# installed) written to OUT, for tests/regress/compare.py: 5 catalog gaits x 4 controllers x 2
# seeds of host_sim (summary JSON, candump log, trace, analyze --json of the log), hip-speed and
# cycle-time variants, analyze of every tests/data fixture, and the theory commands' JSON.
set -u
ROOT=$1; OUT=$2
mkdir -p "$OUT"
HS=$ROOT/host_sim/host_sim
LM=$ROOT/.venv/bin/locomata
n=0
for g in crawl walk trot rs_walk_lateral_43 rs_walk_diagonal_32; do
  for c in sync combinational async async_robust; do
    for s in 1 2; do
      id="$g-$c-$s"
      $HS --gait $g --controller $c --seed $s --duration 20 --no-progress --json \
          --log "$OUT/$id.log" --trace "$OUT/$id.trace.csv" > "$OUT/$id.json" 2> "$OUT/$id.err"
      echo $? > "$OUT/$id.rc"
      if [ -s "$OUT/$id.log" ]; then
        $LM analyze --json "$OUT/$id.log" > "$OUT/$id.analyze.json" 2> "$OUT/$id.analyze.err"
        echo $? > "$OUT/$id.analyze.rc"
      fi
      n=$((n+1))
    done
  done
done
# speed scale and cycle-time variants
for c in sync async; do
  id="crawl-$c-scale"
  $HS --gait crawl --controller $c --hip-speed-scale 1:0.7,3:1.3 --duration 20 --no-progress --json \
      --log "$OUT/$id.log" > "$OUT/$id.json" 2>"$OUT/$id.err"; echo $? > "$OUT/$id.rc"
  $LM analyze --json "$OUT/$id.log" > "$OUT/$id.analyze.json" 2>/dev/null; echo $? > "$OUT/$id.analyze.rc"
  id="crawl-$c-tau3"
  $HS --gait crawl --controller $c --cycle-time 3 --duration 20 --no-progress --json \
      --log "$OUT/$id.log" > "$OUT/$id.json" 2>"$OUT/$id.err"; echo $? > "$OUT/$id.rc"
  $LM analyze --json "$OUT/$id.log" > "$OUT/$id.analyze.json" 2>/dev/null; echo $? > "$OUT/$id.analyze.rc"
done
# fixtures
for f in $ROOT/tests/data/*.log $ROOT/tests/data/*.csv; do
  b=$(basename $f)
  $LM analyze --json "$f" > "$OUT/fixture-$b.analyze.json" 2>"$OUT/fixture-$b.analyze.err"; echo $? > "$OUT/fixture-$b.analyze.rc"
done
# theory
T() { id=$1; shift; $LM theory "$@" --json > "$OUT/theory-$id.json" 2>"$OUT/theory-$id.err"; echo $? > "$OUT/theory-$id.rc"; }
T convert1 convert --matrix 0000,0001,0000,0100,0000,0010,0000,1000 --durations 2,1,2,1,2,1,2,1
T convert2 convert --beta 3/4,3/4,3/4,3/4 --phi 1/2,1/4,3/4
T convert3 convert --beta 3/4,3/4,3/4,3/4 --phi 1/2,1/4,3/4 --tau 8
T classify1 classify --matrix 01,11,00
T classify2 classify --matrix 0000,0001,0000,0100,0000,0010,0000,1000
T classify3 classify --matrix 0000,0001,0000,0100,0000,0010,0000,1000 --durations 2,1,2,1,2,1,2,1
T classify4 classify --matrix 0110,1001
T hildebrand hildebrand
T catalog catalog
T enumerate3 enumerate --legs 3
echo "$n host_sim runs"
