#!/bin/bash
# The seven cases with no friction, smoothed and stepped f = 0.1, at the case files' defaults
# (d/40, absorbing paddle), into renders/i18t/<case>_<variant>/, two runs at a time on one
# thread each.  Run from the repository root.
Q=renders/i18t
mkdir -p $Q
jobs=()
for c in 1 4 2 3 7 6 5; do
  jobs+=("c${c}_none runup_case$c")
  jobs+=("c${c}_smoothed runup_case$c --set friction.method=smoothed --set friction.f=0.1")
  jobs+=("c${c}_stepped runup_case$c --set friction.method=stepped --set friction.f=0.1")
done
worker() {
  for job in "${jobs[@]}"; do
    read -r name args <<< "$job"
    mkdir "$Q/lock_$name" 2>/dev/null || continue  # taken by the other worker
    tsph run $args --set output.snapshot_interval=0.2 --no-render --quiet --threads 1 --out "$Q/$name" \
        > "$Q/log_$name.txt" 2>&1
    echo "$name rc=$?" >> "$Q/done.txt"
  done
}
worker & sleep 5; worker & wait
