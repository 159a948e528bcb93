#!/bin/bash
# Issue 18's seven-case table and friction sweep at d/40 on the committed defaults (absorbing paddle),
# run from the worktree /work/runs_tree (a fixed commit) so edits in /work/main cannot reach them.
# Two workers pull jobs from jobs.txt; a job is taken by creating its folder's lock.
Q=/work/main/renders/i18t
cd /work/runs_tree
export PYTHONPATH=/work/runs_tree
worker() {
  while read -r name args; do
    mkdir "$Q/lock_$name" 2>/dev/null || continue
    start=$(date +%s)
    nice -n 5 python3 -m tsph.cli run $args --set output.snapshot_interval=0.2 --no-render --quiet --threads 1 \
        --out "$Q/$name" > "$Q/log_$name.txt" 2>&1
    echo "$name rc=$? wall=$(( $(date +%s) - start )) s $(date +%H:%M)" >> "$Q/done.txt"
  done < "$Q/jobs.txt"
}
# wait for the d/100 convergence run to end
while pgrep -f "resume renders/i17p/c2_d100_f01" > /dev/null; do sleep 15; done
worker & sleep 5; worker & wait
