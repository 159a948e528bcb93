#!/bin/bash
# The seven cases on the longer flat beds (case 1: 10 m, cases 2-4: 14 m, 5-7: 25 m), where the gauge array
# spans 0.25 L: frictionless and with column friction f = 0.04 and 0.05 (and 0.02, 0.08 for case 1; 0.06 for
# each first wave alone), into
# $Q/<case>_<variant>/, two runs at a time on one thread each, snapshots every 0.2 s (for
# mean_level.py).  Run from the repository root, or from a worktree at a fixed commit:
#   (MAIN: the main checkout, so a worktree writes its runs there)
#   Q=$MAIN/renders/i18L TSPH="python3 -m tsph.cli" PYTHONPATH=$PWD queue_long.sh
# stepped and smoothed: c<case>r_ste<f> / c<case>r_smo<f> (f 010 = 0.10, 0075 = 0.075).
# ONLY="c4_none c4_col004" runs those jobs alone, in that order; THREADS=2 gives each run two threads (one by
# default); SUFFIX=_drift1 appends to the run names
# (the runs of 2026-12-17 on the absorber's drift control over 1 period: SUFFIX=_drift1).
Q=${Q:-renders/i18L}
mkdir -p $Q
col="--set friction.method=column --set friction.f=0.04"
jobs=("c4_none runup_case4" "c1_col004 runup_case1 $col" "c2_col004 runup_case2 $col" "c1_none runup_case1"
      "c4_col004 runup_case4 $col")
for f in 002 008; do jobs+=("c1_col$f runup_case1 --set friction.method=column --set friction.f=0.${f#0}"); done
jobs+=("c2_none runup_case2" "c3_col004 runup_case3 $col" "c3_none runup_case3")
for c in 5 6 7; do jobs+=("c${c}_col004 runup_case$c $col"); done
for c in 5 6 7; do jobs+=("c${c}_none runup_case$c"); done
for f in 001 002; do jobs+=("c2_col$f runup_case2 --set friction.method=column --set friction.f=0.${f#0}"); done
jobs+=("c2_col004_d30 runup_case2 $col --set numerics.dp=0.0666667")  # d/30: does R move with dp?
jobs+=("c1_col004_a0005 runup_case1 $col --set physics.alpha=0.005")  # half the artificial viscosity
jobs+=("c2r_col005_d60 runup_case2 --set friction.method=column --set friction.f=0.05 --set end_time=20.5 --set numerics.dp=0.0333333")  # d/60
for f in 002 008; do  # case 2's first wave alone (to 21 s) for the friction sweep
  jobs+=("c2r_col$f runup_case2 --set friction.method=column --set friction.f=0.${f#0} --set end_time=21"); done
firsts=("2 20.5" "5 27.5" "1 16.5" "6 22.5" "3 17" "7 19.5" "4 15")  # each case's first wave alone, to just after its peak
for f in 006 005; do
  for job in "${firsts[@]}"; do
    read -r c end <<< "$job"
    jobs+=("c${c}r_col$f runup_case$c --set friction.method=column --set friction.f=0.${f#0} --set end_time=$end"); done
done
for method in stepped smoothed; do  # the paper's near-bed variants, each first wave alone (Figs 6-8): f = 0.05 to 0.2
  for f in 010 005 015 020 0075 0125; do
    for job in "${firsts[@]}"; do
      read -r c end <<< "$job"
      jobs+=("c${c}r_${method:0:3}$f runup_case$c --set friction.method=$method --set friction.f=0.${f#0} --set end_time=$end"); done
  done
done
end_of() { sed -n 's/^end_time = \([0-9.]*\).*/\1/p' tsph/cases/runup_case$1.toml; }  # the case file's end time
for c in 4 7 3 6 1 5 2; do  # the full runs at f = 0.05: a copy of the first wave's run, continued to the case's end
  jobs+=("c${c}_col005 extend c${c}r_col005 $(end_of $c)"); done
for c in 1 4; do  # stepped at the paper's f = 0.1 to the case's end: the developed waves
  jobs+=("c${c}_ste010 extend c${c}r_ste010 $(end_of $c)"); done
jobs+=("c2_col005_d60 extend c2r_col005_d60 56")  # case 2 at d/60 to its end (run with THREADS=2 WORKERS=1)
if [ -n "$ONLY" ]; then
  picked=()
  for want in $ONLY; do for job in "${jobs[@]}"; do [ "${job%% *}" = "$want" ] && picked+=("$job"); done; done
  jobs=("${picked[@]}")
fi
worker() {
  for job in "${jobs[@]}"; do
    read -r name args <<< "$job"
    name=$name$SUFFIX
    mkdir "$Q/lock_$name" 2>/dev/null || continue  # taken by the other worker
    if [ "${args%% *}" = extend ]; then  # "extend <run> <end time>": that run, copied, continued to its end
      read -r _ from end <<< "$args"
      while [ -d "$Q/lock_$from$SUFFIX" ] && [ ! -f "$Q/$from$SUFFIX/summary.json" ]; do sleep 20; done  # still running
      cp -r "$Q/$from$SUFFIX" "$Q/$name" && rm "$Q/$name/summary.json" && ${TSPH:-tsph} run --resume "$Q/$name" --set end_time=$end --no-render \
          --quiet --threads ${THREADS:-1} > "$Q/log_$name.txt" 2>&1
    else
      ${TSPH:-tsph} run $args --set output.snapshot_interval=0.2 --no-render --quiet --threads ${THREADS:-1} --checkpoint-every 5 \
          --out "$Q/$name" > "$Q/log_$name.txt" 2>&1
    fi
    echo "$name rc=$? $(date +%T)" >> "$Q/done.txt"
  done
}
for ((w = 0; w < ${WORKERS:-2}; w++)); do worker & sleep 5; done; wait
