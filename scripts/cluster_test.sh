#!/usr/bin/env bash
# Shards on real engines (issue #16 s.4): starts a one-node Slurm cluster (scripts/slurm_local.sh:
# munged, slurmctld -i, slurmd on 127.0.0.1), runs `povscan slurm --tasks 4 --submit` on a small
# scan (a 4-task job array and the merge as a dependent job), checks that the merged cloud and the
# other deterministic outputs are byte-identical to a local `povscan scan`, checks that a failing
# task makes --submit fail naming it (no hang), that Ctrl-C cancels the jobs, runs compare-strategies as one strategy a task and
# checks its tables and clouds against a local run, writes a labelled dataset from shards and
# checks its files against a local `povscan dataset`, runs a validation sweep as shards of its
# renders and checks its table, does the same for a calibration, and shuts the cluster down. Then the same shards
# through GNU parallel with --joblog and --resume (the README's recipe).
# Usage: scripts/cluster_test.sh POVSCAN [SOURCE_DIR]      (root: the Slurm daemons run as root)
# Exit 77 (ctest: skipped) when not root.
set -uo pipefail
POVSCAN=$(realpath "$1")
SRC=$(realpath "${2:-$(dirname "$0")/..}")
CONFIG=$SRC/tests/apps/data/cluster_scan.yaml
[ "$(id -u)" -eq 0 ] || { echo "cluster_test: needs root for the Slurm daemons; skipped"; exit 77; }
TMP=$(mktemp -d /tmp/povscan-cluster-test.XXXXXX)
export POVSCAN_SLURM_DIR=$TMP/slurm-state
# A port pair of its own, so that the test never meets another one-node cluster on this machine.
export POVSCAN_SLURM_PORT=${POVSCAN_SLURM_PORT:-$((20000 + $$ % 20000 * 2))}
export SLURM_CONF=$POVSCAN_SLURM_DIR/slurm.conf
cleanup() {
  [ -f "$SLURM_CONF" ] && "$SRC/scripts/slurm_local.sh" stop >/dev/null 2>&1
  rm -rf "$TMP"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }
for tool in jq parallel; do
  command -v $tool >/dev/null || fail "$tool is not installed (scripts/setup.sh installs it)"
done

# The deterministic outputs of folder $1 equal those of $2: cloud, outliers, coverage, frames and
# report.json without its timings and process counts.
same_outputs() {
  for f in cloud.ply outliers.csv coverage.png frames.csv profiles.csv point_errors.f32; do
    cmp -s "$1/$f" "$2/$f" || fail "$1/$f differs from $2/$f"
  done
  local drop='del(.render_seconds, .reconstruct_seconds, .wall_seconds, .frames_per_second,
                  .render, .scan.render_processes, .scan.povray_cpu_utilisation)'
  diff <(jq -S "$drop" "$1/report.json") <(jq -S "$drop" "$2/report.json") >"$TMP/report.diff" ||
    fail "$1/report.json differs from $2/report.json: $(head -20 "$TMP/report.diff")"
}

"$POVSCAN" scan "$CONFIG" -o "$TMP/local" -q >"$TMP/local.out" || fail "local scan: $(cat "$TMP/local.out")"
frames=$(jq .frames "$TMP/local/report.json")
points=$(jq .points "$TMP/local/report.json")
[ "$frames" -ge 8 ] && [ "$points" -gt 1000 ] || fail "local scan: $frames frames, $points points"

# --- Slurm -------------------------------------------------------------------------------------
"$SRC/scripts/slurm_local.sh" start || fail "the one-node cluster did not start"
t0=$(date +%s.%N)
timeout 600 "$POVSCAN" slurm "$CONFIG" -o "$TMP/slurm" --tasks 4 --throttle 2 --submit \
  >"$TMP/slurm.out" 2>&1 || fail "povscan slurm --submit: $(cat "$TMP/slurm.out")"
t1=$(date +%s.%N)
grep -q -- "--array=0-3%2" "$TMP/slurm/slurm/render.sbatch" || fail "render.sbatch: no --array=0-3%2"
grep -q -- "--kill-on-invalid-dep=yes" "$TMP/slurm/slurm/merge.sbatch" || fail "merge.sbatch"
for k in 0 1 2 3; do
  ls "$TMP"/slurm/slurm/render-*_$k.out >/dev/null 2>&1 || fail "no log of task $k"
  [ "$(jq -r '.shard.index' "$TMP/slurm/shards/$k/session.json")" = "$k" ] || fail "shard $k"
done
same_outputs "$TMP/slurm" "$TMP/local"
printf 'cluster_test: Slurm: 4-task array (throttle 2) + merge of %s frames, wall %.1f s, cloud byte-identical\n' \
  "$frames" "$(awk "BEGIN { print $t1 - $t0 }")"

# A task that fails (no POV-Ray) makes --submit fail, naming the task, instead of waiting forever
# for a merge whose dependency can never be satisfied.
POVSCAN_POVRAY=/bin/false timeout 300 "$POVSCAN" slurm "$CONFIG" -o "$TMP/slurm_bad" --tasks 2 --submit \
  >"$TMP/bad.out" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "a failing task: exit $rc: $(cat "$TMP/bad.out")"
grep -q "the render array task [01] (job [0-9]*) ended FAILED" "$TMP/bad.out" ||
  fail "a failing task: $(cat "$TMP/bad.out")"

# Ctrl-C while --submit waits cancels the array and the merge (scancel): nothing stays queued.
# The previous case's cancelled jobs may still be listed for a while on a busy machine: wait for
# an empty queue first, then press Ctrl-C as a user does, once povscan says it has submitted.
for _ in $(seq 300); do [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break; sleep 0.1; done
[ -z "$(squeue -h -o %i)" ] || fail "Ctrl-C: the previous jobs are still queued: $(squeue)"
set -m  # povscan in its own process group, SIGINT not ignored (as in a terminal)
"$POVSCAN" slurm "$CONFIG" -o "$TMP/slurm_int" --tasks 4 --throttle 1 --submit >"$TMP/int.out" 2>&1 &
pid=$!
for _ in $(seq 600); do
  grep -q "submitted the render array as job" "$TMP/int.out" && break
  sleep 0.1
done
grep -q "submitted the render array as job" "$TMP/int.out" ||
  fail "Ctrl-C: nothing was submitted: $(cat "$TMP/int.out")"
kill -INT $pid
for _ in $(seq 100); do kill -0 $pid 2>/dev/null || break; sleep 0.1; done
kill -0 $pid 2>/dev/null && { kill -KILL $pid; fail "Ctrl-C: povscan slurm --submit did not stop within 10 s"; }
wait $pid; rc=$?
set +m
[ $rc -eq 130 ] || fail "Ctrl-C: exit $rc: $(cat "$TMP/int.out")"
# (The merge is submitted right after the message; a Ctrl-C before it names the array alone.)
grep -Eq "interrupted by SIGINT: cancelled job [0-9]+( and [0-9]+)?;" "$TMP/int.out" ||
  fail "Ctrl-C: $(cat "$TMP/int.out")"
for _ in $(seq 100); do [ -z "$(squeue -h -o %i)" ] && break; sleep 0.1; done
[ -z "$(squeue -h -o %i)" ] || fail "Ctrl-C: jobs still queued: $(squeue)"
echo "cluster_test: Slurm: Ctrl-C during --submit cancelled the jobs ($(grep -Eo 'cancelled job [0-9]+( and [0-9]+)?' "$TMP/int.out"))"

# compare-strategies, one strategy a task, tabulated by the merge: the same table as a local run.
CMP=$SRC/tests/pipeline/data/tiny_compare.yaml
"$POVSCAN" compare-strategies "$CMP" -o "$TMP/cmp_local" -q >/dev/null 2>"$TMP/cmp.err" ||
  fail "local compare-strategies: $(cat "$TMP/cmp.err")"
t0=$(date +%s.%N)
timeout 600 "$POVSCAN" slurm "$CMP" -o "$TMP/cmp_slurm" --job compare-strategies --submit \
  >"$TMP/cmp_slurm.out" 2>&1 || fail "povscan slurm --job compare-strategies: $(cat "$TMP/cmp_slurm.out")"
t1=$(date +%s.%N)
grep -q -- "--array=0-7$" "$TMP/cmp_slurm/slurm/render.sbatch" || fail "compare: not 8 tasks"
for f in strategies.csv strategies.md; do
  cmp -s "$TMP/cmp_slurm/$f" "$TMP/cmp_local/$f" || fail "compare on Slurm: $f differs from the local one"
done
for s in $(cut -d, -f1 "$TMP/cmp_local/strategies.csv" | tail -n +2); do
  cmp -s "$TMP/cmp_slurm/$s/cloud.ply" "$TMP/cmp_local/$s/cloud.ply" || fail "compare on Slurm: $s/cloud.ply differs"
done
printf 'cluster_test: Slurm: compare-strategies as 8 tasks + tabulation, wall %.1f s, tables and clouds byte-identical\n' \
  "$(awk "BEGIN { print $t1 - $t0 }")"

# A labelled dataset: the scan's shards, merged, then `povscan dataset` on the merge, which reuses
# every image: the same answer key, byte for byte, as a local `povscan dataset`.
"$POVSCAN" dataset "$CONFIG" -o "$TMP/ds_local" -q >/dev/null 2>"$TMP/ds.err" ||
  fail "local dataset: $(cat "$TMP/ds.err")"
t0=$(date +%s.%N)
timeout 600 "$POVSCAN" slurm "$CONFIG" -o "$TMP/ds_slurm" --job dataset --tasks 3 --submit \
  >"$TMP/ds_slurm.out" 2>&1 || fail "povscan slurm --job dataset: $(cat "$TMP/ds_slurm.out")"
t1=$(date +%s.%N)
for f in dataset.yaml images.csv poses.csv calibration.yaml truth.csv crossings.csv \
  extractor_profiles.csv cloud.ply; do
  cmp -s "$TMP/ds_slurm/$f" "$TMP/ds_local/$f" || fail "dataset on Slurm: $f differs from the local one"
done
[ "$(jq .render.rendered "$TMP/ds_slurm/report.json")" = 0 ] &&
  [ "$(jq .render.reused "$TMP/ds_slurm/report.json")" = "$(jq .images "$TMP/ds_local/report.json")" ] ||
  fail "the dataset step rendered again: $(jq -c .render "$TMP/ds_slurm/report.json")"
printf 'cluster_test: Slurm: dataset as 3 shards + merge + answer key, wall %.1f s, every file byte-identical\n' \
  "$(awk "BEGIN { print $t1 - $t0 }")"

# A validation sweep: shards of its renders, then the scoring: the same table as a local run.
VAL=$SRC/tests/pipeline/data/validate_small.yaml
"$POVSCAN" validate "$VAL" -o "$TMP/val_local" -q >/dev/null 2>"$TMP/val.err" ||
  fail "local validate: $(cat "$TMP/val.err")"
t0=$(date +%s.%N)
timeout 600 "$POVSCAN" slurm "$VAL" -o "$TMP/val_slurm" --job validate --tasks 2 --submit \
  >"$TMP/val_slurm.out" 2>&1 || fail "povscan slurm --job validate: $(cat "$TMP/val_slurm.out")"
t1=$(date +%s.%N)
cmp -s "$TMP/val_slurm/validation.csv" "$TMP/val_local/validation.csv" ||
  fail "validate on Slurm: validation.csv differs from the local one"
grep -q -- '--shard "$K/2"' "$TMP/val_slurm/slurm/render.sbatch" || fail "validate: no --shard in the array"
[ "$(ls "$TMP"/val_slurm/renders/*/frame.png | wc -l)" -eq 2 ] || fail "validate: not 2 renders"
printf 'cluster_test: Slurm: validate as 2 shards of renders + scoring, wall %.1f s, validation.csv byte-identical\n' \
  "$(awk "BEGIN { print $t1 - $t0 }")"

# A calibration: shards of its target images, then the estimation: the same files as a local run.
printf 'scene: %s\ntargets: [ { pattern: chessboard, cols: 11, rows: 8, pitch_mm: 4, pose: { xyz: [-20, -14, 0] } } ]\nviews: { depths_mm: [-20, 20], tilts_deg: [0, 20], azimuths: 3 }\n' \
  "$SRC/examples/step_block.yaml" >"$TMP/calibrate.yaml"
"$POVSCAN" calibrate "$TMP/calibrate.yaml" -o "$TMP/cal_local" -q >/dev/null 2>"$TMP/cal.err" ||
  fail "local calibrate: $(cat "$TMP/cal.err")"
t0=$(date +%s.%N)
timeout 600 "$POVSCAN" slurm "$TMP/calibrate.yaml" -o "$TMP/cal_slurm" --job calibrate --tasks 3 \
  --submit >"$TMP/cal_slurm.out" 2>&1 || fail "povscan slurm --job calibrate: $(cat "$TMP/cal_slurm.out")"
t1=$(date +%s.%N)
for f in calibration.yaml calibration.json calibration.md; do
  cmp -s "$TMP/cal_slurm/$f" "$TMP/cal_local/$f" || fail "calibrate on Slurm: $f differs from the local one"
done
printf 'cluster_test: Slurm: calibrate as 3 shards of 32 images + estimation, wall %.1f s, calibration files byte-identical\n' \
  "$(awk "BEGIN { print $t1 - $t0 }")"
"$SRC/scripts/slurm_local.sh" stop >/dev/null

# --- GNU parallel: the README's recipe ---------------------------------------------------------
OUT=$TMP/par
mkdir -p "$OUT"
recipe() {
  seq 0 3 | parallel --will-cite -j 2 --joblog "$OUT/joblog" --resume \
    "$POVSCAN" render "$CONFIG" -o "$OUT/shards/{}" --shard {}/4 -q
}
recipe >"$TMP/par.out" 2>&1 || fail "parallel: $(cat "$TMP/par.out")"
[ "$(tail -n +2 "$OUT/joblog" | awk '$7 == 0' | wc -l)" -eq 4 ] || fail "joblog: $(cat "$OUT/joblog")"
"$POVSCAN" reconstruct "$OUT"/shards/{0,1,2,3} -o "$OUT" -q >"$TMP/merge.out" ||
  fail "merge: $(cat "$TMP/merge.out")"
same_outputs "$OUT" "$TMP/local"
# --resume: a rerun starts none of the shards the joblog has as done.
recipe >"$TMP/par2.out" 2>&1 || fail "parallel --resume: $(cat "$TMP/par2.out")"
[ "$(tail -n +2 "$OUT/joblog" | wc -l)" -eq 4 ] || fail "--resume ran shards again: $(cat "$OUT/joblog")"
# A lost shard is rendered again once its joblog line is gone (or with --resume-failed).
rm -rf "$OUT/shards/2"
sed -i '/--shard 2\/4/d' "$OUT/joblog"
recipe >"$TMP/par3.out" 2>&1 || fail "parallel rerun of shard 2: $(cat "$TMP/par3.out")"
"$POVSCAN" reconstruct "$OUT"/shards/{0,1,2,3} -o "$OUT" -q >"$TMP/merge.out" ||
  fail "merge after the rerun: $(cat "$TMP/merge.out")"
same_outputs "$OUT" "$TMP/local"
echo "cluster_test: GNU parallel: 4 shards, --joblog/--resume, cloud byte-identical"
echo "cluster_test: OK"
