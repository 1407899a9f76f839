#!/usr/bin/env bash
# `povscan calibrate` with method: sheet_of_light end to end on real renders (a coarse scan of the
# ramp-and-pyramid target: a profile per 2 mm, every 4th column), then its refusals: each bad
# input ends in exit 2 with one line on stderr naming where.
# Usage: sheet_of_light_cli_test.sh POVSCAN SOURCE_DIR
set -uo pipefail
POVSCAN=$1
SRC=$(cd "$2" && pwd)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
FAILED=0
fail() { echo "FAIL: $*"; FAILED=1; }

# config NAME [SHEET_OF_LIGHT_KEYS...]: a sheet-of-light calibration of the step block's scanner.
config() {
  local name=$1
  shift
  {
    echo "scene: $SRC/examples/step_block.yaml"
    echo "method: sheet_of_light"
    echo "sheet_of_light:"
    echo "  profile_step_mm: 2"
    echo "  column_step: 4"
    for line in "$@"; do echo "  $line"; done
  } >"$TMP/$name.yaml"
}

config run "target: { pose: { xyz: [20, 0, 0] } }"
"$POVSCAN" calibrate "$TMP/run.yaml" -o "$TMP/run" -q >"$TMP/out" 2>"$TMP/err" ||
  fail "run: exit $? $(cat "$TMP/err")"
for f in calibration_sheet_of_light.yaml calibration.json calibration.md sheet_of_light/cloud.ply; do
  [ -s "$TMP/run/$f" ] || fail "run: no $f"
done
[ -e "$TMP/run/calibration.yaml" ] && fail "run: a chessboard calibration.yaml without the chessboard"
# The figures against the truth (the design start is 0.25 deg / 0.25 mm off).
python3 - "$TMP/run/calibration.json" <<'PY' || FAILED=1
import json, sys
j = json.load(open(sys.argv[1]))
f = {x["name"]: x for x in j["figures"]}
def check(name, bound):
    e = f[name]["error"]
    print(f"{name}: {e:.4g} {f[name]['unit']} (bound {bound})")
    if not e < bound:
        print(f"FAIL: {name} {e} >= {bound}")
        sys.exit(1)
assert j["method"] == "sheet_of_light"
assert f["sheet_of_light.samples"]["estimate"] > 1000
check("sheet_of_light.rms", 5)                       # um
check("sheet_of_light.start.hand_eye.rotation", 1)  # the start is off...
if f["sheet_of_light.start.hand_eye.rotation"]["error"] < 0.2:
    print("FAIL: the start is not perturbed"); sys.exit(1)
check("sheet_of_light.hand_eye.rotation", 0.02)     # ...the estimate within #13's targets
check("sheet_of_light.laser_plane.normal", 0.01)
check("sheet_of_light.tool.X_FP.translation", 0.05)
PY
# The estimate reads back as a calibration of this probe: a scan can use it.
grep -q 'schema: "povscan.probe_calibration"' "$TMP/run/calibration_sheet_of_light.yaml" ||
  fail "calibration_sheet_of_light.yaml: not the calibration schema"

# refuse NAME PATTERN: exit 2, one line on stderr matching PATTERN.
refuse() {
  local name=$1 pattern=$2
  "$POVSCAN" calibrate "$TMP/$name.yaml" -o "$TMP/$name" -q >/dev/null 2>"$TMP/err"
  local rc=$?
  [ $rc -eq 2 ] || fail "$name: exit $rc, expected 2 ($(cat "$TMP/err"))"
  [ "$(wc -l <"$TMP/err")" -eq 1 ] || fail "$name: not one line: $(cat "$TMP/err")"
  grep -q -- "$pattern" "$TMP/err" || fail "$name: '$(cat "$TMP/err")' lacks '$pattern'"
}
# The target out of view: the laser origin 300 mm above it, beyond the probe's 242 mm range.
config far "standoff_mm: 300"
refuse far "key 'sheet_of_light': too few stripe samples on the target's faces"
# Too few samples: a profile per 20 mm (4 frames), every 64th column.
config sparse "profile_step_mm: 20" "column_step: 64"
sed -i '/profile_step_mm: 2$/d; /column_step: 4$/d' "$TMP/sparse.yaml"
refuse sparse "too few stripe samples"
# A degenerate target: a flat ramp.
config flat "target: { ramp_low_mm: 5, ramp_high_mm: 5 }"
refuse flat "ramp_high_mm must exceed ramp_low_mm"
# Out of the robot's reach.
config reach "target: { pose: { xyz: [2000, 0, 0] } }"
refuse reach "sheet_of_light\|reach\|robot"
# Strict YAML and enums.
config typo "colum_step: 3"
refuse typo "colum_step"
config enum "estimation: { intrinsics: all }"
refuse enum "fixed | focal"
config start "start: chessboard"
refuse start "needs method: both"
printf 'scene: %s\nmethod: sheet_of_light\n' "$SRC/examples/step_block.yaml" >"$TMP/missing.yaml"
refuse missing "key 'sheet_of_light'.*required by method sheet_of_light"
printf 'scene: %s\ntargets: [ { pattern: chessboard } ]\nsheet_of_light: {}\n' \
  "$SRC/examples/step_block.yaml" >"$TMP/unused.yaml"
refuse unused "is not used by method chessboard"

# A Slurm calibrate job shards the chessboard's renders only.
"$POVSCAN" slurm "$TMP/run.yaml" -o "$TMP/slurm" --job calibrate --tasks 2 >/dev/null 2>"$TMP/err"
rc=$?
[ $rc -eq 2 ] || fail "slurm: exit $rc ($(cat "$TMP/err"))"
grep -q "key 'method': only method chessboard renders in shards" "$TMP/err" ||
  fail "slurm: $(cat "$TMP/err")"
[ "$(wc -l <"$TMP/err")" -eq 1 ] || fail "slurm: not one line"

[ $FAILED -eq 0 ] && echo "sheet_of_light_cli_test: all passed"
exit $FAILED
