#!/bin/bash
# DualSPHysics 5.4 (CPU, OpenMP) and tsph on the 2-D dam break, one after the other on one
# machine: tsph at h/dp sqrt(2), DualSPHysics, tsph at sqrt(2) again, tsph at 1.7.
#   DSPH=/path/to/DualSPHysics/tree bash docs/results/dualsphysics/side_by_side.sh > side_by_side.log 2>&1
# DSPH: a tree holding src/ and examples/main/01_DamBreak of the DualSPHysics repository
# (`git archive` of its snapshot leaving out the blobs of 4 MiB and more), GenCase_linux64 v5.0 at
# its top (`git show 1dfd0cd:bin/linux/GenCase_linux64`), and the solver built in src/source with
#   make -f Makefile_cpu -j2 COMPILE_CHRONO=NO COMPILE_MOORDYNPLUS=NO COMPILE_WAVEGEN=YES
set -e
ROOT=$(cd "$(dirname "$0")/../../.." && pwd)
CASE=$DSPH/examples/main/01_DamBreak
grep -m1 "model name" /proc/cpuinfo; grep -m2 -E "cpu family|^model\s" /proc/cpuinfo; nproc
tsph_run() { echo "== tsph, h/dp $1 ($(date -u +%H:%M:%S))"; /usr/bin/time -f "wall %e s, CPU %P" python "$ROOT/docs/results/dualsphysics/tsph_dambreak.py" 2 "$1" 2>&1 | grep -E "^tsph:|^wall"; }
tsph_run 1.41421356
echo "== DualSPHysics 5.4 CPU, 2 OpenMP threads ($(date -u +%H:%M:%S))"
cd "$CASE"
rm -rf side_by_side_out
"$DSPH/GenCase_linux64" CaseDambreakVal2D_Def side_by_side_out/CaseDambreakVal2D -save:all | grep "Total particles"
/usr/bin/time -f "wall %e s, CPU %P" "$DSPH/bin/linux/DualSPHysics5.4CPU_linux64" side_by_side_out/CaseDambreakVal2D \
    side_by_side_out -ompthreads:2 -tmax:1 -tout:0.5 -sv:none 2>&1 | grep -E "Particles of simulation|Total Runtime|Steps per second|wall |Nstep|TimeMax" || true
cd "$ROOT"
tsph_run 1.41421356
tsph_run 1.7
