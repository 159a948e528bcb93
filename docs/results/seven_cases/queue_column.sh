#!/bin/bash
# The seven cases with column friction at f = 0.04 (case 2's best from the ramp-wave sweep in
# docs/results/runup_convergence), the frictionless runs not yet in renders/i18t (and case 4 again: it
# ran with the absorber held at its old limit), then the friction
# sweep of cases 1 and 2 (the paper's Fig. 6) around it, at the case files' defaults (d/40,
# absorbing paddle), into renders/i18c/<case>_<variant>/, two runs at a time on one thread each.
# Run from the repository root; from a worktree at a fixed commit, e.g.
#   Q=$MAIN/renders/i18c TSPH="python3 -m tsph.cli" PYTHONPATH=$PWD WORKERS=1 queue_column.sh
Q=${Q:-renders/i18c}
mkdir -p $Q
jobs=()
for c in 2 4 1 3 5 6 7; do jobs+=("c${c}_col004 runup_case$c --set friction.method=column --set friction.f=0.04"); done
jobs=("${jobs[@]:0:1}" "c4_none runup_case4" "${jobs[@]:1}")  # the frictionless 1:3 slope second
for c in 2 1; do jobs+=("c${c}_col003 runup_case$c --set friction.method=column --set friction.f=0.03"); done
for c in 2 3 7 5 6; do jobs+=("c${c}_none runup_case$c"); done
for f in 006 01; do
  for c in 1 2; do jobs+=("c${c}_col$f runup_case$c --set friction.method=column --set friction.f=0.${f#0}"); done
done
worker() {
  for job in "${jobs[@]}"; do
    read -r name args <<< "$job"
    mkdir "$Q/lock_$name" 2>/dev/null || continue  # taken by the other worker
    ${TSPH:-tsph} run $args --set output.snapshot_interval=0.2 --no-render --quiet --threads 1 --out "$Q/$name" \
        > "$Q/log_$name.txt" 2>&1
    echo "$name rc=$? $(date +%T)" >> "$Q/done.txt"
  done
}
for ((w = 0; w < ${WORKERS:-2}; w++)); do worker & sleep 5; done; wait
