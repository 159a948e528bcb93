#!/bin/bash
# The column-friction runs of README.md ("Column friction"), into renders/i17c/: case 2's ramp wave
# (to 20.5 s) and case 4 (to 22 s), no absorption (as the smoothed series in renders/i17p), one
# thread per run.  Then: python docs/results/runup_convergence/analyse.py renders/i17c > runup_column.csv
Q=renders/i17c
run() {  # case, d/dp, f, end
  dp=$(python3 -c "print(2/$2)"); tag=$(python3 -c "print(str($3).replace('.', ''))")
  tsph run runup_case$1 --set numerics.dp=$dp --set end_time=$4 --set output.snapshot_interval=0.1 \
     --set friction.method=column --set friction.f=$3 --set wavemaker.absorption=false \
     --no-render --quiet --threads 1 --out $Q/c$1_d$2_col$tag > $Q/log_c$1_d$2_col$tag.txt 2>&1
}
mkdir -p $Q
(run 2 80 0.1 20.5) & (run 2 60 0.1 20.5; run 2 40 0.1 20.5; run 4 40 0.1 22; run 4 60 0.1 22) & wait
(run 2 40 0.03 20.5; run 2 40 0.02 20.5) & (run 2 40 0.05 20.5; run 2 40 0.04 20.5) & wait
(run 2 60 0.05 20.5; run 2 60 0.04 20.5) & (run 4 80 0.1 22) & wait
