#!/usr/bin/env bash
# Hostile and mistyped inputs against the povscan program (issue #19): every value that would
# make the work huge, every non-number, non-finite, denormal or extreme value of a key that
# drives the size of a plan, and files that are not what they claim. Each must end in exit 2 with
# ONE line on stderr that names the key, within a generous 5 s of CPU (the wall and CPU times are
# printed; speed belongs in docs/reliability.md, not in this bound: a wall bound failed in CI
# beside a loaded build). A second list of extreme but valid
# values must plan, quickly, with exit 0.
# Usage: bad_input_test.sh POVSCAN SOURCE_DIR
set -uo pipefail
POVSCAN=$1
SRC=$2
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
FAILED=0
fail() { echo "FAIL: $*"; FAILED=1; }

# The step block (examples/step_block.yaml) with every size-driving key written out, one per line.
base() {
  cat <<EOF
workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-60, -40, 0], max: [60, 40, 10] }
    - box: { min: [-20, -40, 10], max: [60, 40, 50] }
probe: $SRC/examples/probes/paper_probe.yaml
scan:
  pattern: raster
  region: { min: [-30, -40], max: [60, 40] }
  standoff: 150
  speed: 50
  transit_speed: 150
  acceleration: 1000
  frame_rate: 100
  pass_overlap: 0.2
EOF
}
TABLE='table: { center: [0, 0], top: 0, radius: 150, thickness: 20, speed: 45, acceleration: 90 }'

# scene NAME SED [EXTRA_YAML...]: the base scene changed by SED, with EXTRA blocks appended.
scene() {
  local name=$1 expr=$2
  shift 2
  { base | sed "$expr"; for extra in "$@"; do echo "$extra"; done; } >"$TMP/$name.yaml"
  echo "$TMP/$name.yaml"
}

# timed COMMAND...: runs it with stdout/stderr to $TMP/out and $TMP/err; sets rc, ms (wall) and
# cpu_ms (user + sys, children included). The bound is on CPU, the work spent: wall time also
# counts the other jobs of a loaded machine. A generous wall bound still catches a hang.
timed() {
  local TIMEFORMAT='%R %U %S' wall user sys
  { time "$@" >"$TMP/out" 2>"$TMP/err"; } 2>"$TMP/time"
  rc=$?
  read -r wall user sys <"$TMP/time"
  ms=$(awk -v w="$wall" 'BEGIN { printf "%d", 1000 * w }')
  cpu_ms=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%d", 1000 * (u + s) }')
}

# within LABEL: the last timed command spent under 5 s of CPU (the sanitizer build runs this too)
# and ended within 60 s.
within() {
  [ "$cpu_ms" -lt 5000 ] || fail "$1: spent $cpu_ms ms of CPU"
  [ "$ms" -lt 60000 ] || fail "$1: took $ms ms"
}

# refused LABEL KEY COMMAND...: exit 2, one line, the key named, under 5 s of CPU.
refused() {
  local label=$1 key=$2 lines
  shift 2
  timed "$@"
  lines=$(wc -l <"$TMP/err")
  printf '%6d ms %6d ms CPU  %-34s %s\n' "$ms" "$cpu_ms" "$label" "$(head -c 300 "$TMP/err")"
  [ $rc -eq 2 ] || fail "$label: exit $rc (expected 2): $(head -c 400 "$TMP/err")"
  [ "$lines" -eq 1 ] || fail "$label: $lines lines on stderr (expected 1)"
  grep -qF -- "$key" "$TMP/err" || fail "$label: the message does not name $key"
  within "$label"
}

echo "== sharded sweeps and calibrations: --tasks, --shard and render flags"
VAL=$SRC/tests/pipeline/data/validate_small.yaml
refused "slurm validate --tasks 9 of 2" "--tasks" \
  "$POVSCAN" slurm "$VAL" -o "$TMP/sv" --job validate --tasks 9
refused "slurm validate --max-frames" "--job" \
  "$POVSCAN" slurm "$VAL" -o "$TMP/sv" --job validate --tasks 2 --max-frames 3
refused "slurm validate --tasks 1e12" "--tasks" \
  "$POVSCAN" slurm "$VAL" -o "$TMP/sv" --job validate --tasks 1000000000000
refused "validate --shard 5/3" "--shard" "$POVSCAN" validate "$VAL" -o "$TMP/sv" --shard 5/3
refused "slurm dataset --no-truth" "--no-truth" \
  "$POVSCAN" slurm "$SRC/tests/pipeline/data/small_step.yaml" -o "$TMP/sd" --job dataset \
  --tasks 2 --no-truth

# planned LABEL FILE STRATEGY [FLAGS...]: an extreme but valid value plans (exit 0), under 5 s of
# CPU.
planned() {
  local label=$1 file=$2 strategy=$3
  shift 3
  timed "$POVSCAN" plan "$file" --strategy "$strategy" -o "$TMP/plan" "$@"
  printf '%6d ms %6d ms CPU  %-34s plans (exit %d)\n' "$ms" "$cpu_ms" "$label" $rc
  [ $rc -eq 0 ] || fail "$label: exit $rc: $(head -c 400 "$TMP/err")"
  within "$label"
}

scan_q() { "$POVSCAN" scan "$1" -o "$TMP/o" --max-frames 2 -q; }
plan_q() { "$POVSCAN" plan "$1" --strategy "$2" -o "$TMP/p"; }
set_key() { echo "s|^  $1: .*|  $1: $2|"; }
REGION='s|^  region: .*|  region: { min: [-1e7, -1e7], max: [1e7, 1e7] }|'

echo "== the issue's four cases (povscan scan FILE -o DIR --max-frames 2)"
refused "frame_rate: 1e9" "key 'scan.frame_rate'" scan_q "$(scene fr "$(set_key frame_rate 1e9)")"
refused "speed: 1e-9" "key 'scan.speed'" scan_q "$(scene sp "$(set_key speed 1e-9)")"
refused "pass_overlap: 0.999999" "key 'scan.pass_overlap'" \
  scan_q "$(scene po "$(set_key pass_overlap 0.999999)")"
refused "region +-1e7" "key 'scan.region'" scan_q "$(scene rg "$REGION")"
refused "region +-1e7 (plan raster)" "key 'scan.region'" plan_q "$TMP/rg.yaml" raster
refused "region +-1e7 (plan adaptive)" "key 'scan.region'" plan_q "$TMP/rg.yaml" adaptive

echo "== every value type of a size-driving scan key"
for v in 1e-9 5e-324 0x1p-1074 1e-300; do
  refused "speed: $v" "key 'scan.speed'" scan_q "$(scene s "$(set_key speed "$v")")"
done
for v in 1e9 1e308 1.7976931348623157e308; do
  refused "frame_rate: $v" "key 'scan.frame_rate'" scan_q "$(scene s "$(set_key frame_rate "$v")")"
done
for v in .nan .inf -.inf nan inf 1e400 -0 -1 abc "[1, 2]"; do
  refused "speed: $v" "key 'scan.speed'" scan_q "$(scene s "$(set_key speed "$v")")"
done
for v in 0.9999999999999999 1 1.5 -0.1 .nan; do
  refused "pass_overlap: $v" "key 'scan.pass_overlap'" \
    scan_q "$(scene s "$(set_key pass_overlap "$v")")"
done
for v in 1e-12 5e-324 -1 .inf; do
  refused "acceleration: $v" "key 'scan.acceleration'" \
    scan_q "$(scene s "$(set_key acceleration "$v")")"
done
for v in 1e-9 5e-324 0 -0; do
  refused "transit_speed: $v" "key 'scan.transit_speed'" \
    scan_q "$(scene s "$(set_key transit_speed "$v")")"
done
refused "region +-1e308" "key 'scan.region'" \
  scan_q "$(scene s 's|^  region: .*|  region: { min: [-1e308, -1e308], max: [1e308, 1e308] }|')"
refused "region 1e-300 wide" "key 'scan.region'" \
  scan_q "$(scene s 's|^  region: .*|  region: { min: [0, -40], max: [1e-300, 40] }|')"
refused "region 2 km long" "key 'scan.region'" \
  scan_q "$(scene s 's|^  region: .*|  region: { min: [-1e6, -40], max: [1e6, 40] }|')"
for p in spiral; do
  refused "$p, pass_overlap 0.999999" "key 'scan.pass_overlap'" \
    scan_q "$(scene s "$(set_key pattern $p); $(set_key pass_overlap 0.999999)")"
  refused "$p, speed 1e-9" "key 'scan.speed'" \
    scan_q "$(scene s "$(set_key pattern $p); $(set_key speed 1e-9)")"
  refused "$p, frame_rate 1e9" "key 'scan.frame_rate'" \
    scan_q "$(scene s "$(set_key pattern $p); $(set_key frame_rate 1e9)")"
  refused "$p, region +-1e7" "key 'scan.region'" \
    scan_q "$(scene s "$(set_key pattern $p); $REGION")"
done

echo "== the table and its angles"
ANGLES_20000="  table_angles: [$(printf '0,%.0s' $(seq 19999))0]"
refused "table_angles: [0, 1e300]" "key 'scan.table_angles'" \
  scan_q "$(scene s '/^  pass_overlap/a\  table_angles: [0, 1e300]' "$TABLE")"
refused "table_angles: 20000 angles" "key 'scan.table_angles'" \
  scan_q "$(scene s "/^  pass_overlap/a\\$ANGLES_20000" "$TABLE")"
refused "table speed 1e-9" "key 'table.speed'" \
  scan_q "$(scene s '/^  pass_overlap/a\  table_angles: [0, 90]' \
    'table: { center: [0, 0], top: 0, radius: 150, thickness: 20, speed: 1e-9 }')"
refused "table acceleration 1e-12" "key 'table.acceleration'" \
  scan_q "$(scene s '/^  pass_overlap/a\  table_angles: [0, 90]' \
    'table: { center: [0, 0], top: 0, radius: 150, thickness: 20, acceleration: 1e-12 }')"
refused "table center 1e300" "key 'table.center'" \
  scan_q "$(scene s '' 'table: { center: [1e300, 0], top: 0, radius: 150 }')"
refused "table angles without a table" "key 'scan.table_angles'" \
  scan_q "$(scene s '/^  pass_overlap/a\  table_angles: [0, 90]')"

echo "== the adaptive strategy (povscan plan --strategy adaptive)"
adaptive() { scene "$1" "$(set_key pattern adaptive)" "adaptive: { $2 }"; }
refused "adaptive.tilt_step_deg 1e-9" "key 'adaptive.tilt_step_deg'" \
  plan_q "$(adaptive a 'tilt_step_deg: 1e-9')" adaptive
refused "adaptive.tilt_step_deg 5e-324" "key 'adaptive.tilt_step_deg'" \
  plan_q "$(adaptive a 'tilt_step_deg: 5e-324')" adaptive
refused "adaptive.offset_step_mm 1e-7" "key 'adaptive.offset_step_mm'" \
  plan_q "$(adaptive a 'offset_step_mm: 1e-7')" adaptive
refused "adaptive.cell_mm 1e-4" "key 'adaptive.cell_mm'" \
  plan_q "$(adaptive a 'cell_mm: 1e-4')" adaptive
refused "adaptive.cell_mm 0.05" "key 'adaptive.cell_mm'" \
  plan_q "$(adaptive a 'cell_mm: 0.05')" adaptive
refused "adaptive.stage2_model mesh" "key 'adaptive.stage2_model'" \
  plan_q "$(adaptive a 'stage2_model: mesh')" adaptive
refused "adaptive.stage1_speed 1e-9" "key 'adaptive.stage1_speed'" \
  plan_q "$(adaptive a 'stage1_speed: 1e-9')" adaptive
refused "adaptive.stage1_frame_rate 1e9" "key 'adaptive.stage1_frame_rate'" \
  plan_q "$(adaptive a 'stage1_frame_rate: 1e9')" adaptive
refused "adaptive.stage2_speed 1e-9" "key 'adaptive.stage2_speed'" \
  plan_q "$(adaptive a 'stage2_speed: 1e-9')" adaptive
refused "adaptive.stage2_frame_rate 1e9" "key 'adaptive.stage2_frame_rate'" \
  plan_q "$(adaptive a 'stage2_frame_rate: 1e9')" adaptive
refused "adaptive, scan.speed 1e-9" "key 'scan.speed'" \
  plan_q "$(scene a "$(set_key pattern adaptive); $(set_key speed 1e-9)")" adaptive
STANDOFFS="standoffs: [$(printf '150,%.0s' $(seq 29999))150]"
refused "adaptive.standoffs x 30000" "key 'adaptive.standoffs'" \
  plan_q "$(adaptive a "$STANDOFFS")" adaptive
refused "adaptive scan, tilt_step 1e-9" "key 'adaptive.tilt_step_deg'" \
  "$POVSCAN" scan "$(adaptive as 'tilt_step_deg: 1e-9')" -o "$TMP/o" -q
refused "adaptive.plan_choice cheapest" "key 'adaptive.plan_choice'" \
  plan_q "$(adaptive a 'plan_choice: cheapest')" adaptive

echo "== the coverage measure and the sensor model"
refused "coverage.sample_step_mm 1e-5" "key 'coverage.sample_step_mm'" \
  scan_q "$(scene s '' 'coverage: { sample_step_mm: 1e-5 }')"
refused "coverage.tilt_step_deg 1e-9" "key 'coverage.tilt_step_deg'" \
  scan_q "$(scene s '' 'coverage: { tilt_step_deg: 1e-9 }')"
refused "coverage.tolerance_mm 1e300" "key 'coverage.tolerance_mm'" \
  scan_q "$(scene s '' 'coverage: { tolerance_mm: 1e300 }')"
refused "sensor.psf_sigma_px 1e6" "key 'sensor.psf_sigma_px'" \
  scan_q "$(scene s '' 'sensor: { psf_sigma_px: 1e6 }')"
refused "sensor.speckle_grain_px 1e300" "key 'sensor.speckle_grain_px'" \
  scan_q "$(scene s '' 'sensor: { speckle_contrast: 0.5, speckle_grain_px: 1e300 }')"
refused "sensor.seed -1" "key 'sensor.seed': value -1 is not a seed" \
  scan_q "$(scene s '' 'sensor: { seed: -1 }')"
refused "texture contrast past full scale" "reaches 1.2" \
  scan_q "$(scene s 's|^  albedo: .*|  material: { albedo: 0.8, texture: { pattern: stripes } }|')"
refused "texture keys without a pattern" "key 'period_mm': has no effect with texture pattern none" \
  scan_q "$(scene s 's|^  albedo: .*|  material: { albedo: 0.5, texture: { period_mm: 2 } }|')"
# 400 002 frames: 800 004 images fit the render limit, one overview picture per frame does not.
refused "overview.every 1 (400 002 frames)" "key 'overview.every'" \
  "$POVSCAN" scan "$(scene s "$(set_key speed 0.04)" 'overview: { every: 1 }')" -o "$TMP/o" -q

echo "== the part and its files"
cp "$SRC/tests/fuzz/corpus/stl/tetra_binary.stl" "$TMP/tetra.stl"
refused "box at 1e300" "key 'workpiece.parts[2].box.max'" \
  scan_q "$(scene s '/^    - box: { min: \[-20/a\    - box: { min: [0, 0, 0], max: [1, 1, 1e300] }')"
refused "sphere radius 1e300" "key 'workpiece.parts[2].sphere.radius'" \
  scan_q "$(scene s '/^    - box: { min: \[-20/a\    - sphere: { center: [0, 0, 0], radius: 1e300 }')"
refused "mesh file /dev/zero" "key 'workpiece.parts[2].mesh.file'" \
  scan_q "$(scene s '/^    - box: { min: \[-20/a\    - mesh: { file: /dev/zero }')"
# A path too long for the file system (ENAMETOOLONG): the fuzzer's scene target found that the
# probe's path threw std::filesystem's own exception past every catch (exit 3).
LONG_NAME=$(printf 'x%.0s' $(seq 5000))
refused "probe path of 5000 chars" "probe" \
  scan_q "$(scene s "s|^probe: .*|probe: $LONG_NAME.yaml|")"
refused "mesh path of 5000 chars" "key 'workpiece.parts[2].mesh.file'" \
  scan_q "$(scene s "/^    - box: { min: \\[-20/a\\    - mesh: { file: $LONG_NAME.stl }")"
refused "mesh scaled to 1e300" "key 'workpiece.parts[2].mesh'" \
  scan_q "$(scene s "/^    - box: { min: \\[-20/a\\    - mesh: { file: $TMP/tetra.stl, scale: 1e300 }")"
# Materials (docs/materials.md): each key's range, NaN and unknown keys, per part and for all.
PART_MAT='/^    - box: { min: \[-20/a\    - box: { min: [0, 0, 0], max: [1, 1, 1], material: '
refused "material specular -1" "key 'workpiece.parts[2].box.material.specular'" \
  scan_q "$(scene s "$PART_MAT"'{ specular: -1 } }')"
refused "material reflection 1.5" "key 'workpiece.parts[2].box.material.reflection'" \
  scan_q "$(scene s "$PART_MAT"'{ reflection: 1.5 } }')"
refused "material roughness NaN" "key 'workpiece.parts[2].box.material.roughness'" \
  scan_q "$(scene s "$PART_MAT"'{ roughness: .nan } }')"
refused "material unknown key" "unknown key 'shininess'" \
  scan_q "$(scene s "$PART_MAT"'{ shininess: 3 } }')"
refused "workpiece material reflection 2" "key 'workpiece.material.reflection'" \
  scan_q "$(scene s 's|^  albedo: 0.6|  material: { reflection: 2 }|')"
refused "probe file /dev/zero" "key 'probe'" scan_q "$(scene s 's|^probe: .*|probe: /dev/zero|')"
python_free_deep() { printf 'a: '; printf '[%.0s' $(seq 3000); printf ']%.0s' $(seq 3000); echo; }
python_free_deep >"$TMP/deep.yaml"
refused "YAML nested 3000 deep" "nested more than" scan_q "$TMP/deep.yaml"

echo "== validate sweeps"
# sweep A B [GRID]: a validation file sweeping skew_deg over A values and albedo over B.
sweep() {
  echo "validate:"
  echo "  probe: $SRC/examples/probes/paper_probe.yaml"
  echo "  sweeps:"
  echo "    skew_deg: [$(seq -s, 0 "$1" 40)]"
  echo "    albedo: [$(seq -s, 0.1 "$2" 1)]"
  [ -n "${3:-}" ] && echo "  grid: [skew_deg, albedo]"
}
sweep 0.1 0.01 grid >"$TMP/v.yaml"   # 401 x 91: the grid makes it large, the sweeps alone fit
refused "validate grid 401 x 91" "key 'validate.grid'" "$POVSCAN" validate "$TMP/v.yaml" -o "$TMP/vo" -q
sweep 0.01 0.001 grid >"$TMP/v.yaml"  # 4001 x 901: the sweep alone is too long
refused "validate sweep of 4001 values" "key 'validate.sweeps.skew_deg'" \
  "$POVSCAN" validate "$TMP/v.yaml" -o "$TMP/vo" -q
{
  echo "validate:"
  echo "  probe: $SRC/examples/probes/paper_probe.yaml"
  echo "  sweeps: { albedo: [0.5] }"
  echo "  repeats: 100"
  echo "  extractors: [$(printf 'cog,%.0s' $(seq 999))cog]"
} >"$TMP/v2.yaml"
refused "validate 1000 extractors" "key 'validate.extractors'" \
  "$POVSCAN" validate "$TMP/v2.yaml" -o "$TMP/vo" -q

echo "== material studies"
# study LINES...: a material-study file on the paper probe with LINES under material_study:.
study() {
  echo "material_study:"
  echo "  probe: $SRC/examples/probes/paper_probe.yaml"
  for line in "$@"; do echo "  $line"; done
}
study "sweeps: { specular: [$(seq -s, 0 0.01 90)] }" >"$TMP/m.yaml"   # 9001 values
refused "material-study sweep of 9001 values" "key 'material_study.sweeps.specular'" \
  "$POVSCAN" material-study "$TMP/m.yaml" -o "$TMP/mo" -q
study "extractors: [$(printf 'cog,%.0s' $(seq 999))cog]" >"$TMP/m.yaml"
refused "material-study cog 1000 times" "listed twice" \
  "$POVSCAN" material-study "$TMP/m.yaml" -o "$TMP/mo" -q
study "frames: 1000" "sweeps: { specular: [0, 1, 2, 3, 4] }" >"$TMP/m.yaml"   # 168 000 extractions
refused "material-study 1000 frames x 6 conditions" "key 'material_study.frames'" \
  "$POVSCAN" material-study "$TMP/m.yaml" -o "$TMP/mo" -q
study "frames: 1e9" >"$TMP/m.yaml"
refused "material-study frames: 1e9" "frames" "$POVSCAN" material-study "$TMP/m.yaml" -o "$TMP/mo" -q
study "base: { reflection: .nan }" >"$TMP/m.yaml"
refused "material-study reflection NaN" "reflection" \
  "$POVSCAN" material-study "$TMP/m.yaml" -o "$TMP/mo" -q
study "target: { wall_height_mm: 1e300 }" >"$TMP/m.yaml"
refused "material-study wall 1e300 mm" "wall_height_mm" \
  "$POVSCAN" material-study "$TMP/m.yaml" -o "$TMP/mo" -q

echo "== calibration targets (povscan calibrate)"
# calib NAME EXAMPLE SED: examples/EXAMPLE changed by SED, its scene path made absolute.
calib() {
  sed "s|^scene: |scene: $SRC/examples/|; $3" "$SRC/examples/$2" >"$TMP/$1.yaml"
  echo "$TMP/$1.yaml"
}
calibrate_q() { "$POVSCAN" calibrate "$1" -o "$TMP/c" -q; }
for v in 1e9 2001 1e308 .nan -1; do
  refused "plate_length_mm: $v" "key 'sheet_of_light.target.plate_length_mm'" \
    calibrate_q "$(calib h calibrate_halcon.yaml "s|plate_length_mm: 70|plate_length_mm: $v|")"
done
refused "sheet-of-light target at 2 km" "key 'sheet_of_light.target.pose'" \
  calibrate_q "$(calib h calibrate_halcon.yaml 's|xyz: \[20, 0, 0\]|xyz: [2e6, 0, 0]|')"
for v in 1e308 1e5; do
  refused "chessboard pitch_mm: $v" "key 'targets[0].pitch_mm'" \
    calibrate_q "$(calib c calibrate.yaml "s|pitch_mm: 4,|pitch_mm: $v,|")"
done
refused "chessboard of 300 mm squares" "key 'targets[0]'" \
  calibrate_q "$(calib c calibrate.yaml 's|pitch_mm: 4,|pitch_mm: 300,|')"
refused "chessboard at -2e9 mm" "key 'targets[0].pose'" \
  calibrate_q "$(calib c calibrate.yaml 's|xyz: \[-20, -14, 0\]|xyz: [-2e9, -14, 0]|')"
refused "corner_refinement: saddle" "key 'corner_refinement'" \
  calibrate_q "$(calib c calibrate.yaml '$ a corner_refinement: saddle')"
refused "the distorted probe's calibration at 1e9 samples" "key 'render.supersample'" \
  calibrate_q "$(calib d calibrate_distorted.yaml 's|supersample: 2,|supersample: 1e9,|')"

echo "== paths the file system refuses (flags)"
SB=$SRC/examples/step_block.yaml
refused "scan of an empty path" "an empty path" "$POVSCAN" scan "" -o "$TMP/o" --max-frames 1 -q
refused "-o under /proc" "/proc/povscan_x" "$POVSCAN" scan "$SB" -o /proc/povscan_x --max-frames 1 -q
refused "-o of a 300-character name" "File name too long" \
  "$POVSCAN" scan "$SB" -o "$TMP/$(printf 'y%.0s' $(seq 300))" --max-frames 1 -q
refused "reconstruct a 300-character name" "no session.json here" \
  "$POVSCAN" reconstruct "$TMP/$(printf 'y%.0s' $(seq 300))"

echo "== --limit itself"
refused "--limit frame=5" "--limit" "$POVSCAN" plan "$TMP/sp.yaml" --strategy raster -o "$TMP/p" \
  --limit frame=5
refused "--limit frames=-1" "--limit" "$POVSCAN" plan "$TMP/sp.yaml" --strategy raster -o "$TMP/p" \
  --limit frames=-1
refused "--limit frames=300 (step block)" "key 'scan." \
  "$POVSCAN" plan "$SRC/examples/step_block.yaml" --strategy raster -o "$TMP/p" --limit frames=300

echo "== extreme but valid values plan quickly"
planned "speed 1e308" "$(scene e "$(set_key speed 1e308)")" raster
planned "frame_rate 1e-300" "$(scene e "$(set_key frame_rate 1e-300)")" raster
planned "acceleration 1e308" "$(scene e "$(set_key acceleration 1e308)")" raster
planned "acceleration -0 (none)" "$(scene e "$(set_key acceleration -0)")" raster
planned "pass_overlap -0" "$(scene e "$(set_key pass_overlap -0)")" raster
# 81 frames a pass, 8e16 s apart: the clearance check's transit samples on that clock.
planned "speed, rate 1e-15: a long clock" \
  "$(scene e "$(set_key speed 1e-15); $(set_key frame_rate 1e-15)")" raster
planned "spiral, acceleration 1e-3" "$(scene e "$(set_key pattern spiral); $(set_key acceleration 1e-3)")" \
  spiral
planned "--limit frames=332 (step block)" "$SRC/examples/step_block.yaml" raster --limit frames=332

echo "== random moulds (make-parts, parts-study)"
parts_file() {  # parts_file NAME RANGES [SCENE-EXTRA]: a parts file over the paper probe
  printf 'random_moulds: { %s }\nscene:\n  probe: %s\n  scan: { pattern: raster, standoff: 140%s }\n' \
    "$2" "$SRC/examples/probes/paper_probe.yaml" "${3:-}" >"$TMP/$1.yaml"
  echo "$TMP/$1.yaml"
}
refused "count 1e9 parts" "count" "$POVSCAN" make-parts "$(parts_file pc 'count: 1000000000')" -o "$TMP/mp"
refused "features [0, 1e6]" "features" "$POVSCAN" make-parts "$(parts_file pf 'features: [0, 1000000]')" \
  -o "$TMP/mp"
refused "size_mm [nan, 80]" "size_mm" "$POVSCAN" make-parts "$(parts_file ps 'size_mm: [.nan, 80]')" -o "$TMP/mp"
refused "kinds [hole]" "kinds" "$POVSCAN" make-parts "$(parts_file pk 'kinds: [hole]')" -o "$TMP/mp"
refused "scene sets scan.region" "scan.region" "$POVSCAN" make-parts \
  "$(parts_file pr 'count: 1' ', region: { min: [0, 0], max: [9, 9] }')" -o "$TMP/mp"
refused "parts-study, huge raster" "key 'scan." "$POVSCAN" parts-study \
  "$(parts_file pl 'count: 2, size_mm: [1000, 1000]' ', speed: 1e-3')" -o "$TMP/mp" --predict
refused "parts-study --predict --tabulate" "--tabulate" "$POVSCAN" parts-study "$(parts_file pt 'count: 1')" \
  -o "$TMP/mp" --predict --tabulate
refused "parts-study --tabulate, no parts" "no such part" "$POVSCAN" parts-study \
  "$(parts_file pn 'count: 1')" -o "$TMP/mp_none" --tabulate
[ -e "$TMP/mp_none" ] && fail "parts-study --tabulate wrote $TMP/mp_none"
printf 'random_moulds: { count: 1 }\nscene:\n  probe: %s\n' "$SRC/examples/probes/paper_probe.yaml" \
  >"$TMP/noscan.yaml"
refused "scene: without scan:" "needs a 'scan:' map" "$POVSCAN" make-parts "$TMP/noscan.yaml" -o "$TMP/mp"
refused "parts-study --predict -j 0" "--processes" "$POVSCAN" parts-study "$(parts_file pj 'count: 1')" -o "$TMP/mp" \
  --predict -j 0

echo "== the robust reconstruction's cross-camera keys"
refused "shadow_margin_mm: -1" "shadow_margin_mm" \
  scan_q "$(scene sm 's|^x||' 'robust: { two_camera: { shadow_margin_mm: -1 } }')"
refused "shadow_margin_mm: 1e300" "shadow_margin_mm" \
  scan_q "$(scene sh 's|^x||' 'robust: { two_camera: { shadow_margin_mm: 1e300 } }')"
refused "reselect: maybe" "reselect" \
  scan_q "$(scene rs 's|^x||' 'robust: { two_camera: { reselect: maybe } }')"

echo "== the free-space check's keys (robust.free_space)"
refused "bracket_mm: 1e300" "key 'robust.free_space.bracket_mm'" \
  scan_q "$(scene fb 's|^x||' 'robust: { free_space: { bracket_mm: 1e300 } }')"
refused "continuity_mm: .nan" "key 'robust.free_space.continuity_mm'" \
  scan_q "$(scene fc 's|^x||' 'robust: { free_space: { continuity_mm: .nan } }')"
refused "min_votes: 0" "key 'robust.free_space.min_votes'" \
  scan_q "$(scene fv 's|^x||' 'robust: { free_space: { min_votes: 0 } }')"
refused "free_space: { bracket: 1 }" "unknown key 'bracket'" \
  scan_q "$(scene fu 's|^x||' 'robust: { free_space: { bracket: 1 } }')"
refused "max_foreshortening: 0.5" "key 'robust.quality.max_foreshortening'" \
  scan_q "$(scene mf 's|^x||' 'robust: { quality: { max_foreshortening: 0.5 } }')"
refused "max_foreshortening: 1e300" "key 'robust.quality.max_foreshortening'" \
  scan_q "$(scene mh 's|^x||' 'robust: { quality: { max_foreshortening: 1e300 } }')"
refused "max_foreshortening: .nan" "key 'robust.quality.max_foreshortening'" \
  scan_q "$(scene mn 's|^x||' 'robust: { quality: { max_foreshortening: .nan } }')"
refused "max_shoulder: 2" "key 'robust.quality.max_shoulder'" \
  scan_q "$(scene qs 's|^x||' 'robust: { quality: { max_shoulder: 2 } }')"
refused "max_shoulder: .nan" "key 'robust.quality.max_shoulder'" \
  scan_q "$(scene qn 's|^x||' 'robust: { quality: { max_shoulder: .nan } }')"

echo "== a key given twice (yaml-cpp would silently read the first)"
refused "scan.speed given twice" \
  "step.yaml:12 key 'scan.speed': duplicate key 'speed' (first at line 11)" \
  scan_q "$(scene step 's|^  speed: 50|  speed: 50\n  speed: 20|')"
# scene: in a parts file is no YamlMap's until each part's scene is written: refused on loading.
refused "scene.scan.standoff twice (make-parts)" \
  "pd.yaml:4 key 'scene.scan.standoff': duplicate key 'standoff'" \
  "$POVSCAN" make-parts "$(parts_file pd 'count: 1' ', standoff: 150')" -o "$TMP/mp"

[ $FAILED -eq 0 ] || exit 1
echo "bad_input_test: all checks passed"
