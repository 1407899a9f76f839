#!/usr/bin/env bash
# End-to-end checks of the povscan program itself: exit codes and messages on bad input, the
# latch-server / controller-sim pair talking over loopback, plan and compare-strategies' outputs.
# Usage: cli_test.sh POVSCAN SOURCE_DIR
set -uo pipefail
POVSCAN=$1
SRC=$2
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"; kill $(jobs -p) 2>/dev/null' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# Bad input: exit code 2 and one line naming the problem.
"$POVSCAN" scan "$SRC/examples/step_block.yaml" 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "missing --out: exit $rc"
grep -q -- "--out is required" "$TMP/err" || fail "missing --out: $(cat "$TMP/err")"
"$POVSCAN" scan --help >/dev/null; rc=$?
[ $rc -eq 0 ] || fail "--help: exit $rc"
"$POVSCAN" scan "$TMP/none.yaml" -o "$TMP/o" 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "missing config: exit $rc"
grep -q "none.yaml: no such file" "$TMP/err" || fail "missing config message: $(cat "$TMP/err")"
printf 'workpiece: { parts: [ { box: { min: [0,0,0], max: [1,1,1] } } ] }\nprobe: %s\nscan: { region: { min: [0,0], max: [1,1] }, standoff: 100, sped: 3 }\n' \
  "$SRC/examples/probes/paper_probe.yaml" > "$TMP/bad.yaml"
"$POVSCAN" render "$TMP/bad.yaml" -o "$TMP/o" 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "unknown key: exit $rc"
grep -q "bad.yaml:3 key 'scan.sped': unknown key 'sped'" "$TMP/err" || fail "unknown key message: $(cat "$TMP/err")"
"$POVSCAN" scan "$SRC/examples/step_block.yaml" -o "$TMP/o" --extractor sobel 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "bad extractor: exit $rc"
grep -q "unknown extractor 'sobel'" "$TMP/err" || fail "bad extractor message"
# Calibration (issue #13): a config without targets, and a calibration file of another schema.
printf 'scene: %s\nviews: {}\n' "$SRC/examples/step_block.yaml" > "$TMP/cal.yaml"
"$POVSCAN" calibrate "$TMP/cal.yaml" -o "$TMP/c" 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "calibrate without targets: exit $rc"
grep -q "missing required key 'targets'" "$TMP/err" || fail "calibrate without targets: $(cat "$TMP/err")"
printf '%%YAML:1.0\n---\nschema: "opencv.stereo"\nschema_version: 1\n' > "$TMP/other_cal.yaml"
"$POVSCAN" scan "$SRC/examples/step_block.yaml" -o "$TMP/cs" --max-frames 1 -q \
  --calibration "$TMP/other_cal.yaml" 2>"$TMP/err" >/dev/null; rc=$?
[ $rc -eq 2 ] || fail "calibration of another schema: exit $rc"
grep -q "not a povscan probe calibration" "$TMP/err" || fail "calibration schema: $(cat "$TMP/err")"
"$POVSCAN" controller-sim "$SRC/examples/step_block.yaml" --port 1 --time-scale 0 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "no server: exit $rc"
grep -q "cannot connect to the latching server" "$TMP/err" || fail "no server message: $(cat "$TMP/err")"
"$POVSCAN" --help >/dev/null || fail "--help"

# latch-server + controller-sim over loopback.
"$POVSCAN" latch-server --port 0 --out "$TMP/latched.csv" --once >"$TMP/server.out" 2>"$TMP/server.err" &
server=$!
for _ in $(seq 50); do grep -q listening "$TMP/server.err" && break; sleep 0.1; done
port=$(sed -n 's/.*listening on 127.0.0.1:\([0-9]*\).*/\1/p' "$TMP/server.err")
[ -n "$port" ] || fail "server did not report its port: $(cat "$TMP/server.err")"
"$POVSCAN" controller-sim "$SRC/tests/pipeline/data/small_sync.yaml" --port "$port" --time-scale 0 \
  --latch-mode interrupt >"$TMP/sim.out" || fail "controller-sim failed"
wait $server || fail "server exit code"
# Two 40 mm passes at 50 mm/s with 1000 mm/s^2 ramps: 0.85 s each, 86 frames at 100 Hz.
grep -q "172 pulses, 172 latched, 0 dropped" "$TMP/sim.out" || fail "sim summary: $(cat "$TMP/sim.out")"
grep -q "172 packets, 0 gaps, 0 duplicates, 0 bytes skipped, 0 truncated, 0 non-finite, FIN received" \
  "$TMP/server.out" || fail "server summary: $(cat "$TMP/server.out")"
rows=$(($(wc -l < "$TMP/latched.csv") - 1))
[ $rows -eq 172 ] || fail "CSV has $rows rows"
head -1 "$TMP/latched.csv" | grep -qx "index,timestamp_s,x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg" || fail "CSV header"
# plan: a plan and its predicted coverage without rendering; bad strategy and overview values.
"$POVSCAN" plan "$SRC/tests/pipeline/data/small_adaptive.yaml" --strategy raster -o "$TMP/plan" \
  >"$TMP/plan.out" || fail "plan failed"
grep -q '"predicted_coverage"' "$TMP/plan/plan_report.json" || fail "plan_report.json"
grep -q '^passes:' "$TMP/plan/plan.yaml" || fail "plan.yaml"
"$POVSCAN" plan "$SRC/tests/pipeline/data/small_adaptive.yaml" --strategy zigzag -o "$TMP/p2" \
  2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "bad strategy: exit $rc"
grep -q "unknown strategy 'zigzag'" "$TMP/err" || fail "bad strategy message: $(cat "$TMP/err")"
"$POVSCAN" scan "$SRC/tests/pipeline/data/small_step.yaml" -o "$TMP/o" --overview -3 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "bad overview: exit $rc"
grep -q "\-\-overview" "$TMP/err" || fail "bad overview message: $(cat "$TMP/err")"
"$POVSCAN" render "$SRC/tests/pipeline/data/small_adaptive.yaml" -o "$TMP/o" 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "render adaptive: exit $rc"
grep -q "povscan scan runs both stages" "$TMP/err" || fail "render adaptive message: $(cat "$TMP/err")"
"$POVSCAN" plan "$SRC/examples/teaching_overview.yaml" --strategy adaptive -o "$TMP/p3" 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "adaptive with table angles: exit $rc"
grep -q "key 'scan.table_angles': the adaptive strategy plans at table angle 0 only" "$TMP/err" \
  || fail "adaptive with table angles message: $(cat "$TMP/err")"

# compare-strategies: the table (CSV and Markdown, with both verdicts) and a coverage map for each
# of the six rasters, the spiral and the adaptive scan.
"$POVSCAN" compare-strategies "$SRC/tests/pipeline/data/tiny_compare.yaml" -o "$TMP/cmp" \
  >"$TMP/cmp.out" 2>"$TMP/cmp.err" || fail "compare-strategies failed: $(tail -3 "$TMP/cmp.err")"
[ "$(wc -l < "$TMP/cmp/strategies.csv")" -eq 9 ] || fail "strategies.csv: $(cat "$TMP/cmp/strategies.csv")"
grep -q '^Rasters along y: ' "$TMP/cmp/strategies.md" || fail "strategies.md: no verdict along y"
grep -q '^Rasters in either direction: ' "$TMP/cmp/strategies.md" || fail "strategies.md: no verdict"
for s in raster_y_o20 raster_y_o40 raster_y_o60 raster_x_o20 raster_x_o40 raster_x_o60 spiral adaptive; do
  grep -q "^$s," "$TMP/cmp/strategies.csv" || fail "strategies.csv: no $s"
  [ -s "$TMP/cmp/coverage_$s.png" ] || fail "no coverage_$s.png"
  # Every strategy's own report.html, linked from the comparison's.
  [ -s "$TMP/cmp/$s/report.html" ] || fail "no $s/report.html"
  grep -q "href=\"$s/report.html\"" "$TMP/cmp/report.html" || fail "report.html: no link to $s"
done
grep -q "<th>strategy</th>" "$TMP/cmp/report.html" || fail "report.html: no strategies table"
grep -q "Rasters in either direction" "$TMP/cmp/report.html" || fail "report.html: no verdicts"
# --tabulate alone rebuilds the same tables from the strategies' rows (what a Slurm merge does);
# --only refuses an unknown strategy, --tabulate one that has not been run, each with exit 2.
cp "$TMP/cmp/strategies.csv" "$TMP/cmp_first.csv"
"$POVSCAN" compare-strategies "$SRC/tests/pipeline/data/tiny_compare.yaml" -o "$TMP/cmp" --tabulate \
  >/dev/null 2>"$TMP/err" || fail "--tabulate: $(cat "$TMP/err")"
cmp -s "$TMP/cmp/strategies.csv" "$TMP/cmp_first.csv" || fail "--tabulate: another table"
"$POVSCAN" compare-strategies "$SRC/tests/pipeline/data/tiny_compare.yaml" -o "$TMP/cmp" --only nope \
  2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] && grep -q -- "--only: no strategy 'nope': the strategies are raster_y_o20, " "$TMP/err" \
  || fail "--only nope: exit $rc: $(cat "$TMP/err")"
"$POVSCAN" compare-strategies "$SRC/tests/pipeline/data/tiny_compare.yaml" -o "$TMP/cmp_none" --tabulate \
  2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] && grep -q "strategy 'raster_y_o20' has not been run" "$TMP/err" \
  || fail "--tabulate of nothing: exit $rc: $(cat "$TMP/err")"
# compare-strategies --predict: the same table without renders (coverage of the scannable cells,
# no RMS); --predict and --only together are refused.
"$POVSCAN" compare-strategies "$SRC/tests/pipeline/data/tiny_compare.yaml" -o "$TMP/cmp_pred" \
  --predict >"$TMP/pred.out" 2>"$TMP/err" || fail "compare-strategies --predict: $(cat "$TMP/err")"
[ "$(wc -l < "$TMP/cmp_pred/strategies.csv")" -eq 9 ] || fail "--predict: $(cat "$TMP/cmp_pred/strategies.csv")"
grep -q "^Predicted on the scene's exact geometry" "$TMP/cmp_pred/strategies.md" \
  || fail "--predict: strategies.md does not say it is predicted"
grep -q '^Rasters in either direction: ' "$TMP/pred.out" || fail "--predict: no verdict printed"
"$POVSCAN" compare-strategies "$SRC/tests/pipeline/data/tiny_compare.yaml" -o "$TMP/cmp_pred" \
  --predict --only spiral 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "--predict --only: exit $rc: $(cat "$TMP/err")"
# make-parts and parts-study --predict on two small random moulds: scene files that plan like any
# other, and the study's table against #18's targets.
printf 'random_moulds: { count: 2, seed: 5, size_mm: [50, 60], features: [2, 3] }\nscene:\n  probe: %s\n  scan: { pattern: raster, standoff: 140, speed: 50, frame_rate: 100 }\n' \
  "$SRC/examples/probes/paper_probe.yaml" >"$TMP/parts.yaml"
"$POVSCAN" make-parts "$TMP/parts.yaml" -o "$TMP/parts" >"$TMP/out" 2>"$TMP/err" \
  || fail "make-parts: $(cat "$TMP/err")"
grep -q "wrote 2 parts" "$TMP/out" || fail "make-parts: $(cat "$TMP/out")"
grep -q "^## part_01 (seed 6)" "$TMP/parts/parts.md" || fail "parts.md: $(head -5 "$TMP/parts/parts.md")"
"$POVSCAN" plan "$TMP/parts/part_01/scene.yaml" --strategy raster -o "$TMP/parts_plan" >/dev/null \
  2>"$TMP/err" || fail "plan of a generated part: $(cat "$TMP/err")"
"$POVSCAN" parts-study "$TMP/parts.yaml" -o "$TMP/parts" --predict -q >"$TMP/out" 2>"$TMP/err" \
  || fail "parts-study --predict: $(cat "$TMP/err")"
[ "$(wc -l < "$TMP/parts/parts_study.csv")" -eq 3 ] || fail "parts_study.csv: $(cat "$TMP/parts/parts_study.csv")"
grep -q "^Targets (#18), held on: C coverage" "$TMP/parts/parts_study.md" || fail "parts_study.md: no targets"
[ -s "$TMP/parts/part_00/compare/strategies.csv" ] || fail "parts-study: no per-part table"
# machine: bad flags, an empty scan, and a tool too large for the slot (exit 2, left unmachined).
"$POVSCAN" machine "$TMP/none" -o "$TMP/m0" --step-over -0.5 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "negative step-over: exit $rc"
grep -q -- "--step-over: finishing.step_over must be > 0, got -0.5" "$TMP/err" \
  || fail "negative step-over message: $(cat "$TMP/err")"
"$POVSCAN" machine "$TMP/none" -o "$TMP/m0" --tool drill:3 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "bad tool: exit $rc"
grep -q "unknown tool type 'drill'; expected ball | flat" "$TMP/err" || fail "bad tool: $(cat "$TMP/err")"
"$POVSCAN" machine "$TMP/none" -o "$TMP/m0" 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "no scan folder: exit $rc"
grep -q "no session.json here" "$TMP/err" || fail "no scan folder: $(cat "$TMP/err")"
"$POVSCAN" scan "$SRC/tests/pipeline/data/small_pocket.yaml" -o "$TMP/pocket" -q >/dev/null \
  || fail "scan of the slot failed"
"$POVSCAN" machine "$TMP/pocket" -o "$TMP/m1" --tool ball:3 --step-over 0.5 --cell 0.5 --no-truth -q \
  >"$TMP/m1.out" || fail "machine failed: $(cat "$TMP/m1.out")"
mkdir -p "$TMP/empty"
cp "$TMP/pocket/session.json" "$TMP/empty/session.json"
printf 'ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nproperty uint frame\nproperty uchar camera\nproperty ushort column\nproperty float row\nproperty float intensity\nend_header\n' \
  > "$TMP/empty/cloud.ply"
"$POVSCAN" machine "$TMP/empty" -o "$TMP/m0" 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "empty scan: exit $rc"
grep -q "the scan has no points" "$TMP/err" || fail "empty scan: $(cat "$TMP/err")"
grep -q "finishing: .* moves, rs274: exit 0, moves as intended" "$TMP/m1.out" || fail "machine: $(cat "$TMP/m1.out")"
for f in roughing.ngc finishing.ngc report.json report.md depth_map.png toolpath.png depth/depth.tif; do
  [ -s "$TMP/m1/$f" ] || fail "machine wrote no $f"
done
"$POVSCAN" machine "$TMP/pocket" -o "$TMP/m2" --tool flat:18 --roughing-tool flat:18 --cell 0.5 \
  --no-truth -q >/dev/null 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "tool too large: exit $rc"
grep -q "the 18 mm flat does not fit the pocket at x .*: left unmachined" "$TMP/err" \
  || fail "tool too large: $(cat "$TMP/err")"
[ -s "$TMP/m2/finishing.ngc" ] || fail "tool too large: no program written"
"$POVSCAN" machine "$TMP/pocket" -o "$TMP/m2" --tool flat:18 --roughing-tool flat:18 --cell 0.5 \
  --no-truth -q --allow-unmachined >/dev/null || fail "--allow-unmachined"
"$POVSCAN" depthmap "$TMP/pocket" -o "$TMP/d" --cell 0.5 >"$TMP/d.out" || fail "depthmap failed"
grep -q "depth map against the truth: RMS" "$TMP/d.out" || fail "depthmap: $(cat "$TMP/d.out")"
[ -s "$TMP/d/depth.png" ] && [ -s "$TMP/d/depth_report.json" ] || fail "depthmap outputs"
# Shards and the Slurm job: bad values are refused with the flag and the value (exit 2); the
# scripts name one shard a task and the merge of all of them (the cluster run itself:
# scripts/cluster_test.sh).
SMALL=$SRC/tests/pipeline/data/small_step.yaml
expect_error() {  # expect_error MESSAGE ARGS...: exit 2 and MESSAGE on stderr
  local msg=$1; shift
  "$POVSCAN" "$@" >/dev/null 2>"$TMP/err"; local rc=$?
  [ $rc -eq 2 ] || fail "$*: exit $rc"
  grep -qF -- "$msg" "$TMP/err" || fail "$*: $(cat "$TMP/err")"
}
expect_error "--shard: K must be in 0..3 (shards count from 0), got 5/4" render "$SMALL" -o "$TMP/s" --shard 5/4
expect_error "--shard: expected K/N" render "$SMALL" -o "$TMP/s" --shard 2
expect_error "--shard: shard 6/7 has no frames: the scan has only 6 frames" render "$SMALL" -o "$TMP/s" --shard 6/7
expect_error "--tasks: 7 tasks for a scan of 6 frames" slurm "$SMALL" -o "$TMP/sl" --tasks 7
expect_error "--tasks: must be >= 1, got 0" slurm "$SMALL" -o "$TMP/sl" --tasks 0
expect_error "--out: merging 2 shard folders needs -o DIR" reconstruct "$TMP/a" "$TMP/b"
"$POVSCAN" slurm "$SMALL" -o "$TMP/sl" --tasks 3 --throttle 2 --max-frames 5 --sbatch=--partition=debug \
  --extractor peak >"$TMP/sl.out" || fail "slurm: $(cat "$TMP/sl.out")"
grep -q "^#SBATCH --array=0-2%2$" "$TMP/sl/slurm/render.sbatch" || fail "render.sbatch: $(cat "$TMP/sl/slurm/render.sbatch")"
grep -q "^#SBATCH --partition=debug$" "$TMP/sl/slurm/render.sbatch" || fail "render.sbatch: no --partition"
grep -q -- "--shard \"\$K/3\" -q '--max-frames' '5'$" "$TMP/sl/slurm/render.sbatch" || fail "render.sbatch: $(cat "$TMP/sl/slurm/render.sbatch")"
grep -q "reconstruct '$TMP/sl/shards/0' '$TMP/sl/shards/1' '$TMP/sl/shards/2' -o '$TMP/sl' -q '--extractor' 'peak'$" \
  "$TMP/sl/slurm/merge.sbatch" || fail "merge.sbatch: $(cat "$TMP/sl/slurm/merge.sbatch")"
grep -q "dependency=afterok" "$TMP/sl/slurm/submit.sh" || fail "submit.sh"
bash -n "$TMP/sl/slurm/render.sbatch" && bash -n "$TMP/sl/slurm/merge.sbatch" || fail "scripts do not parse"
expect_error "--tasks: is required for a scan" slurm "$SMALL" -o "$TMP/sl"
expect_error "--job: unknown work 'nope'; expected scan | compare-strategies" slurm "$SMALL" -o "$TMP/sl" --job nope
TINY=$SRC/tests/pipeline/data/tiny_compare.yaml
expect_error "--tasks: 3: a comparison has one task per strategy, 8" slurm "$TINY" -o "$TMP/sc" \
  --job compare-strategies --tasks 3
expect_error "--job: compare-strategies takes only" slurm "$TINY" -o "$TMP/sc" --job compare-strategies --max-frames 2
"$POVSCAN" slurm "$TINY" -o "$TMP/sc" --job compare-strategies -j 2 --throttle 3 >"$TMP/sc.out" \
  || fail "slurm --job compare-strategies: $(cat "$TMP/sc.out")"
grep -q "^#SBATCH --array=0-7%3$" "$TMP/sc/slurm/render.sbatch" || fail "compare render.sbatch: $(cat "$TMP/sc/slurm/render.sbatch")"
grep -q "^NAMES=( 'raster_y_o20' .* 'spiral' 'adaptive' )$" "$TMP/sc/slurm/render.sbatch" \
  || fail "compare render.sbatch: $(cat "$TMP/sc/slurm/render.sbatch")"
grep -q -- "compare-strategies '$TINY' -o '$TMP/sc' --only \"\${NAMES\[\$K\]}\" -q '-j' '2'$" \
  "$TMP/sc/slurm/render.sbatch" || fail "compare render.sbatch: $(cat "$TMP/sc/slurm/render.sbatch")"
grep -q -- "compare-strategies '$TINY' -o '$TMP/sc' --tabulate -q$" "$TMP/sc/slurm/merge.sbatch" \
  || fail "compare merge.sbatch: $(cat "$TMP/sc/slurm/merge.sbatch")"
bash -n "$TMP/sc/slurm/render.sbatch" && bash -n "$TMP/sc/slurm/merge.sbatch" || fail "compare scripts do not parse"
echo "cli_test: all checks passed"
